#!/bin/sh
# Time to the elastic answer, static against explicit, on the uniaxial tension scenes of
# `mca verify` refined by a smaller lattice spacing (same specimen, more automata).
# Static: a full `mca run` with solver = "static". Explicit: `mca check` (the measured
# rate of a short burst times the scene's step count).
#
# Usage: examples/bench/static-vs-explicit.sh [path/to/mca]   (results in ./bench-out)
# Spacings: hex 3.3e-4 (8.5e3 automata), 9.6e-5 (1.0e5); fcc 5e-4 (1.1e4), 3.47e-4 (3.3e4).
set -e
MCA=${1:-target/release/mca}
OUT=bench-out
mkdir -p "$OUT"
"$MCA" verify --quick --dump-scenes "$OUT/scenes"
run() { # case spacing
    base="$OUT/scenes/$1.toml"
    tag="$1-$2"
    sed "s/^spacing = 1e-3/spacing = $2/; s/^\[run\]/[run]\nsolver = \"static\"/" "$base" >"$OUT/$tag-static.toml"
    sed "s/^spacing = 1e-3/spacing = $2/" "$base" >"$OUT/$tag-explicit.toml"
    "$MCA" run "$OUT/$tag-static.toml" --out "$OUT/$tag-static" | grep -E "static solve|assembly|Static solution"
    "$MCA" check "$OUT/$tag-explicit.toml" | grep -E '"automata"|"steps"|run_wall_s'
}
run tension-hex-ps 3.3e-4
run tension-hex-ps 9.6e-5
run tension-fcc 5e-4
run tension-fcc 3.47e-4
