#!/bin/sh
# Time to the elastic answer, static (direct and iterative linear solver) against
# explicit, on the uniaxial tension scenes of `mca verify` refined by a smaller lattice
# spacing (same specimen, more automata).
# Static: a full `mca run` with solver = "static" and linear_solver = "direct" or
# "iterative". Explicit: `mca check` (the measured rate of a short burst times the
# scene's step count). Wall and CPU time, peak memory from /usr/bin/time.
#
# `mca check` of a static scene prints both estimates side by side (the static set-up
# and first two load steps timed, the explicit burst), for a quick look without a run.
#
# Usage: examples/bench/static-vs-explicit.sh [path/to/mca] [large]   (results in ./bench-out)
# Spacings: hex 3.3e-4 (8.5e3 automata), 9.6e-5 (1.0e5); fcc 1e-3 (1.4e3), 7e-4 (4.0e3),
# 5e-4 (1.1e4), 3.47e-4 (3.3e4), 2.39e-4 (1.0e5); with `large`: fcc 1.11e-4 (1.0e6,
# iterative only, peak 14 GB) and hex 3.04e-5 (1.0e6).
set -e
MCA=${1:-target/release/mca}
OUT=bench-out
mkdir -p "$OUT"
"$MCA" verify --quick --dump-scenes "$OUT/scenes"
timed() { /usr/bin/time -f "wall %e s, cpu %U + %S s, peak %M kB" "$@"; }
static() { # case spacing linear_solver
    tag="$1-$2-$3"
    sed "s/^spacing = 1e-3/spacing = $2/; s/^\[run\]/[run]\nsolver = \"static\"\nlinear_solver = \"$3\"/" \
        "$OUT/scenes/$1.toml" >"$OUT/$tag.toml"
    echo "== $1 spacing $2, static $3"
    timed "$MCA" run "$OUT/$tag.toml" --out "$OUT/$tag" 2>&1 | grep -E "static solve|assembly|phases|Static solution|wall"
}
explicit() { # case spacing
    tag="$1-$2-explicit"
    sed "s/^spacing = 1e-3/spacing = $2/" "$OUT/scenes/$1.toml" >"$OUT/$tag.toml"
    echo "== $1 spacing $2, explicit (estimate)"
    "$MCA" check "$OUT/$tag.toml" | grep -E '"automata"|"steps"|run_wall_s'
}
for sp in 3.3e-4 9.6e-5; do
    static tension-hex-ps $sp direct
    static tension-hex-ps $sp iterative
    explicit tension-hex-ps $sp
done
for sp in 1e-3 7e-4 5e-4 3.47e-4; do
    static tension-fcc $sp direct
    static tension-fcc $sp iterative
    explicit tension-fcc $sp
done
static tension-fcc 2.39e-4 iterative
explicit tension-fcc 2.39e-4
if [ "$2" = large ]; then
    static tension-hex-ps 3.04e-5 direct
    static tension-hex-ps 3.04e-5 iterative
    static tension-fcc 1.11e-4 iterative
    explicit tension-fcc 1.11e-4
fi
