//! End-to-end tests of the `mca` program: the quick verification suite, the bundled
//! examples, and clear errors for bad scenes.

use std::path::PathBuf;
use std::process::Command;

fn mca() -> Command {
    Command::new(env!("CARGO_BIN_EXE_mca"))
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

#[test]
fn quick_verification_passes() {
    let json = std::env::temp_dir().join(format!("mca-verify-{}.json", std::process::id()));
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

#[test]
fn bundled_examples_run() {
    for ex in [
        "tension-3d-fcc",
        "compression-3d-fcc",
        "tension-2d-hex",
        "shear-2d-hex",
    ] {
        let dir = std::env::temp_dir().join(format!("mca-ex-{ex}-{}", std::process::id()));
        let out = mca()
            .args(["run", "--quiet", "--out"])
            .arg(&dir)
            .arg(root().join("examples").join(format!("{ex}.toml")))
            .output()
            .unwrap();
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

#[test]
fn bad_scenes_give_clear_errors() {
    let cases = [
        ("[scene]\ndimension = 3\n", "missing field"),
        ("[scene]\ndimension = 3\nbogus = 1\n", "unknown field"),
    ];
    for (text, expect) in cases {
        let path = std::env::temp_dir().join(format!("mca-bad-{}.toml", std::process::id()));
        std::fs::write(&path, text).unwrap();
        let out = mca().arg("check").arg(&path).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success());
        assert!(err.contains(expect), "{err}");
    }
    // Physically impossible values.
    let good = std::fs::read_to_string(root().join("examples/tension-3d-fcc.toml")).unwrap();
    for (from, to, expect) in [
        ("young = 70e9", "young = -70e9", "young"),
        ("poisson = 0.3", "poisson = 0.7", "poisson"),
        ("density = 2700.0", "density = 0.0", "density"),
        ("time_step = \"auto\"", "time_step = 1e-6", "stable limit"),
        ("kind = \"fcc\"", "kind = \"hex\"", "2D lattice"),
    ] {
        let path = std::env::temp_dir().join(format!("mca-bad2-{}.toml", std::process::id()));
        std::fs::write(&path, good.replace(from, to)).unwrap();
        let out = mca().arg("check").arg(&path).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{to} accepted");
        assert!(err.contains(expect), "{to}: {err}");
    }
}
