//! End-to-end tests of the `mca` program: the quick verification suite, the bundled
//! examples, clear errors for bad scenes, restarts, VTU frames and starter scenes.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn mca() -> Command {
    Command::new(env!("CARGO_BIN_EXE_mca"))
}

/// `mca run --quiet --out OUT SCENE EXTRA...`.
fn run_quiet(scene: &Path, out: &Path, extra: &[&str]) -> Output {
    mca()
        .args(["run", "--quiet", "--out"])
        .arg(out)
        .arg(scene)
        .args(extra)
        .output()
        .unwrap()
}

/// A path in the temporary folder, unique to this test process, that is removed (file
/// or folder) when the guard drops, unless the test failed (then it is kept to look at).
struct Scratch(PathBuf);

impl Scratch {
    /// `TMP/{name}-{pid}{suffix}`.
    fn new(name: &str, suffix: &str) -> Scratch {
        let path = std::env::temp_dir().join(format!("{name}-{}{suffix}", std::process::id()));
        Scratch(path)
    }
}

impl std::ops::Deref for Scratch {
    type Target = PathBuf;
    fn deref(&self) -> &PathBuf {
        &self.0
    }
}

impl AsRef<std::ffi::OsStr> for Scratch {
    fn as_ref(&self) -> &std::ffi::OsStr {
        self.0.as_os_str()
    }
}

impl AsRef<Path> for Scratch {
    fn as_ref(&self) -> &Path {
        &self.0
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        if std::thread::panicking() {
            return;
        }
        if self.0.is_dir() {
            std::fs::remove_dir_all(&self.0).ok();
        } else {
            std::fs::remove_file(&self.0).ok();
        }
    }
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

#[test]
fn quick_verification_passes() {
    let json = Scratch::new("mca-verify", ".json");
    let out = mca()
        .args(["verify", "--quick", "--json"])
        .arg(&json)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    let cases = doc["cases"].as_array().unwrap();
    assert!(cases.len() >= 20);
    for c in cases {
        for key in [
            "name",
            "dimension",
            "lattice",
            "quantity",
            "expected",
            "measured",
            "rel_error",
            "tolerance",
            "passed",
            "automata",
            "wall_s",
        ] {
            assert!(c.get(key).is_some(), "missing {key} in {c}");
        }
        assert!(c["passed"].as_bool().unwrap(), "{c}");
    }
}

/// Every scene in `examples/` runs to its end and writes its series and summary.
#[test]
fn bundled_examples_run() {
    let mut scenes: Vec<String> = std::fs::read_dir(root().join("examples"))
        .unwrap()
        .filter_map(|e| {
            let name = e.unwrap().file_name().to_string_lossy().into_owned();
            name.strip_suffix(".toml").map(str::to_string)
        })
        .collect();
    scenes.sort();
    assert!(scenes.len() >= 6, "{scenes:?}");
    for ex in &scenes {
        let dir = Scratch::new(&format!("mca-ex-{ex}"), "");
        let out = run_quiet(
            &root().join("examples").join(format!("{ex}.toml")),
            &dir,
            &[],
        );
        assert!(
            out.status.success(),
            "{ex}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let summary: serde_json::Value =
            serde_json::from_slice(&std::fs::read(dir.join("summary.json")).unwrap()).unwrap();
        assert!(summary["automaton_steps_per_s"].as_f64().unwrap() > 0.0);
        let csv = std::fs::read_to_string(dir.join("series.csv")).unwrap();
        assert!(csv.lines().count() > 2, "{ex}: series too short");
    }
}

/// Every scene in `tests/bad-scenes` names what it expects in its first line
/// (`# expect: ...`); `mca check` must refuse it with that message, the file and a
/// line number, a non-zero exit code and no panic.
#[test]
fn bad_scene_corpus_gives_located_errors() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/bad-scenes");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let text = std::fs::read_to_string(&path).unwrap();
        let expect = text
            .lines()
            .next()
            .and_then(|l| l.strip_prefix("# expect: "))
            .unwrap_or_else(|| panic!("{}: no `# expect:` line", path.display()));
        let out = mca().arg("check").arg(&path).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        let name = path.file_name().unwrap().to_string_lossy();
        assert_eq!(out.status.code(), Some(1), "{name}: {err}");
        assert!(!err.contains("panicked"), "{name}: {err}");
        assert!(
            err.contains(expect),
            "{name}: expected `{expect}` in\n{err}"
        );
        let located = format!("{name}:");
        assert!(
            err.lines().next().is_some_and(|l| l.contains(&located)
                && l[l.find(&located).unwrap() + located.len()..]
                    .starts_with(|c: char| c.is_ascii_digit())),
            "{name}: no file:line in\n{err}"
        );
        n += 1;
    }
    assert!(n >= 20, "only {n} bad scenes");
}

/// A run stopped half-way and restarted from its checkpoint ends bit-identical to the
/// uninterrupted run.
#[test]
fn restart_is_bit_identical() {
    let scene = root().join("examples/seed-plastic-3d-fcc.toml");
    let base = Scratch::new("mca-restart", "");
    let (full, split) = (base.join("full"), base.join("split"));
    let run = |out: &PathBuf, extra: &[&str]| {
        let o = run_quiet(&scene, out, extra);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    run(&full, &["--stop-at", "1600"]);
    run(&split, &["--stop-at", "800", "--checkpoint-every", "800"]);
    let ck = split.join("checkpoints");
    run(
        &split,
        &["--stop-at", "1600", "--restart", ck.to_str().unwrap()],
    );
    let a = std::fs::read_to_string(full.join("series.csv")).unwrap();
    let b = std::fs::read_to_string(split.join("series.csv")).unwrap();
    assert!(a.lines().count() > 10);
    assert_eq!(a, b, "the restarted series differs");
    let frame = "frames/automata_000001600.vtu";
    assert_eq!(
        std::fs::read(full.join(frame)).unwrap(),
        std::fs::read(split.join(frame)).unwrap(),
        "the restarted final frame differs"
    );
}

/// The VTU frames and their PVD collection parse with a VTK reader, with the fields
/// ParaView users expect.
#[test]
fn vtu_frames_parse() {
    let scene = root().join("examples/tension-2d-hex.toml");
    let out = Scratch::new("mca-vtu", "");
    let o = run_quiet(&scene, &out, &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let pvd = std::fs::read_to_string(out.join("frames.pvd")).unwrap();
    let files: Vec<&str> = pvd
        .split("file=\"")
        .skip(1)
        .map(|s| &s[..s.find('"').unwrap()])
        .collect();
    assert!(files.len() >= 2, "{pvd}");
    for f in files {
        let vtk = vtkio::Vtk::import(out.join(f)).unwrap_or_else(|e| panic!("{f}: {e:?}"));
        let vtkio::model::DataSet::UnstructuredGrid { pieces, .. } = vtk.data else {
            panic!("{f}: not an unstructured grid");
        };
        let piece = match &pieces[0] {
            vtkio::model::Piece::Inline(p) => p,
            _ => panic!("{f}: piece not inline"),
        };
        let names: Vec<String> = piece
            .data
            .point
            .iter()
            .map(|a| match a {
                vtkio::model::Attribute::DataArray(d) => d.name.clone(),
                vtkio::model::Attribute::Field { name, .. } => name.clone(),
            })
            .collect();
        for want in [
            "displacement",
            "velocity",
            "stress",
            "mean_stress",
            "von_mises",
            "material",
        ] {
            assert!(
                names.iter().any(|n| n == want),
                "{f}: no {want} in {names:?}"
            );
        }
        assert!(piece.num_points() > 100);
    }
}

/// The pair frames of a fracture run carry every pair as a line with its state: the
/// Brazilian disc splits, so its last pair frame has linked pairs (0) and broken ones
/// (1 unlinked, 2 sliding), each with a normal force and a gap.
#[test]
fn vtu_pairs_carry_their_state() {
    let scene = root().join("examples/brazilian-disc-3d.toml");
    let out = Scratch::new("mca-vtu-pairs", "");
    let o = run_quiet(&scene, &out, &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let pvd = std::fs::read_to_string(out.join("pairs.pvd")).unwrap();
    let last = pvd
        .split("file=\"")
        .skip(1)
        .map(|s| &s[..s.find('"').unwrap()])
        .last()
        .expect("no pair frame");
    let vtk = vtkio::Vtk::import(out.join(last)).unwrap_or_else(|e| panic!("{last}: {e:?}"));
    let vtkio::model::DataSet::UnstructuredGrid { pieces, .. } = vtk.data else {
        panic!("{last}: not an unstructured grid");
    };
    let vtkio::model::Piece::Inline(piece) = &pieces[0] else {
        panic!("{last}: piece not inline");
    };
    let cells = piece.cells.types.len();
    let array = |name: &str| -> Vec<f64> {
        let a = piece
            .data
            .cell
            .iter()
            .find_map(|a| match a {
                vtkio::model::Attribute::DataArray(d) if d.name == name => Some(d),
                _ => None,
            })
            .unwrap_or_else(|| panic!("{last}: no cell array {name}"));
        let v: Vec<f64> = a.data.cast_into().expect("numeric array");
        assert_eq!(v.len(), cells, "{name}: one value per pair");
        v
    };
    let state = array("state");
    let gap = array("gap");
    array("normal_force");
    let linked = state.iter().filter(|&&s| s == 0.0).count();
    let broken = state.iter().filter(|&&s| s == 1.0 || s == 2.0).count();
    assert_eq!(linked + broken, cells, "states other than 0, 1, 2");
    assert!(linked > cells / 2, "{linked} linked of {cells}");
    assert!(broken > 20, "only {broken} broken pairs of {cells}");
    // Only unlinked pairs have a gap.
    for (s, g) in state.iter().zip(&gap) {
        assert!(*g >= 0.0 && (*s != 0.0 || *g == 0.0), "state {s} gap {g}");
    }
    let series = std::fs::read_to_string(out.join("series.csv")).unwrap();
    let head: Vec<&str> = series.lines().next().unwrap().split(',').collect();
    let k = head.iter().position(|h| *h == "broken_pairs").unwrap();
    let last_broken: f64 = series
        .lines()
        .last()
        .unwrap()
        .split(',')
        .nth(k)
        .unwrap()
        .parse()
        .unwrap();
    assert_eq!(broken as f64, last_broken, "pair frame and series disagree");
}

/// `mca new` writes a starter scene that `mca check` accepts, and does not overwrite.
#[test]
fn new_writes_a_valid_scene() {
    let path = Scratch::new("mca-new", ".toml");
    let o = mca()
        .args(["new", "tension-2d", "--out"])
        .arg(&path)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let c = mca().arg("check").arg(&path).output().unwrap();
    assert!(c.status.success(), "{}", String::from_utf8_lossy(&c.stderr));
    let again = mca()
        .args(["new", "tension-2d", "--out"])
        .arg(&path)
        .output()
        .unwrap();
    assert!(!again.status.success());
}

/// A run that blows up stops with an error naming the step and the automaton, keeps
/// its series and frames, and leaves the last good state as a checkpoint.
#[test]
fn failed_run_keeps_outputs_and_last_good_state() {
    let good = std::fs::read_to_string(root().join("examples/tension-2d-hex.toml")).unwrap();
    let from = "[[0.0, 0.0], [4e-5, 0.05], [1.2e-4, 0.05], [1.6e-4, 0.0]]";
    assert!(good.contains(from));
    let scene = Scratch::new("mca-blow", ".toml");
    std::fs::write(&scene, good.replace(from, "[[0.0, 0.0], [2e-5, -3000.0]]")).unwrap();
    let out = Scratch::new("mca-blow", "");
    let o = run_quiet(&scene, &out, &[]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(
        err.contains("at step") && err.contains("automaton"),
        "{err}"
    );
    let csv = std::fs::read_to_string(out.join("series.csv")).unwrap();
    assert!(csv.lines().count() > 2, "series lost");
    assert!(out.join("frames.pvd").exists());
    let kept: Vec<_> = std::fs::read_dir(out.join("checkpoints"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("last_good_step_"))
        .collect();
    assert_eq!(kept.len(), 1, "{kept:?}");
}

/// A scene with rigid bodies (contact histories sticking and sliding at the split)
/// restarts bit-identical and gives the same series on one and two threads.
#[test]
fn rigid_bodies_restart_and_threads_are_bit_identical() {
    let scene = root().join("examples/indentation-2d-hex.toml");
    let base = Scratch::new("mca-rigid", "");
    let run = |out: &PathBuf, extra: &[&str]| {
        let o = run_quiet(&scene, out, extra);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        std::fs::read_to_string(out.join("series.csv")).unwrap()
    };
    let full = run(&base.join("full"), &["--stop-at", "1800", "--threads", "1"]);
    let split = base.join("split");
    run(
        &split,
        &[
            "--stop-at",
            "1300",
            "--checkpoint-every",
            "1300",
            "--threads",
            "2",
        ],
    );
    let ck = split.join("checkpoints");
    let restarted = run(
        &split,
        &[
            "--stop-at",
            "1800",
            "--restart",
            ck.to_str().unwrap(),
            "--threads",
            "2",
        ],
    );
    assert!(full.lines().count() > 10 && full.contains("body_indenter_fy"));
    assert_eq!(
        full, restarted,
        "restarted (2 threads) and full (1 thread) series differ"
    );
}

/// `[run] plastic_max_passes` reaches the solver: the single corrector pass (1) and the
/// consistent return (default) give different loading curves once the specimen yields,
/// and the same curve before.
#[test]
fn plastic_return_keys_reach_the_solver() {
    let example = root().join("examples/seed-plastic-3d-fcc.toml");
    let text = std::fs::read_to_string(&example).unwrap();
    let base = Scratch::new("mca-plastic-keys", "");
    std::fs::create_dir_all(&base).unwrap();
    let single = base.join("single.toml");
    std::fs::write(
        &single,
        text.replacen("[run]\n", "[run]\nplastic_max_passes = 1\n", 1),
    )
    .unwrap();
    let run = |scene: &Path, out: &Path| {
        let o = run_quiet(scene, out, &["--stop-at", "1600"]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        std::fs::read_to_string(out.join("series.csv")).unwrap()
    };
    let a = run(&example, &base.join("consistent"));
    let b = run(&single, &base.join("single"));
    let (a, b): (Vec<&str>, Vec<&str>) = (a.lines().collect(), b.lines().collect());
    assert_eq!(a.len(), b.len());
    assert!(a.len() > 10);
    assert_eq!(a[1], b[1], "the elastic start differs");
    assert_ne!(a.last(), b.last(), "plastic_max_passes = 1 changed nothing");
}
