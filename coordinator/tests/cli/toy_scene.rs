//! A scene kind added in one file plus one registration line (`kind = "toy"`, feature
//! `toy-scene`, on in this test build only) runs through `popsynth scene run` like any
//! shipped kind, and its name joins the list of known kinds in error messages.

use std::process::Command;
use std::sync::atomic::{AtomicU32, Ordering};

const TOY: &str = "kind = \"toy\"\nt_end = 10.0\nrate = 0.1\nx0 = 2.0\ndt = 0.5\n";

fn scene_run(text: &str, json: bool) -> std::process::Output {
    static N: AtomicU32 = AtomicU32::new(0);
    let dir = std::env::temp_dir().join(format!("popsynth-toy-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join(format!("toy-{}.toml", N.fetch_add(1, Ordering::SeqCst)));
    std::fs::write(&f, text).unwrap();
    let mut c = Command::new(env!("CARGO_BIN_EXE_popsynth"));
    c.args(["scene", "run"]).arg(&f).arg("--out").arg(&dir);
    if json {
        c.arg("--json");
    }
    c.output().unwrap()
}

#[test]
fn toy_kind_runs_through_scene_run() {
    let out = scene_run(TOY, true);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["kind"], "toy");
    assert_eq!(v["t"].as_f64(), Some(10.0));
    assert_eq!(v["steps"].as_u64(), Some(20));
    // 20 exact steps of exp(−0.05): 2 e^{−1} to round-off.
    let x = v["x"].as_f64().unwrap();
    assert!((x - 2.0 * (-1.0f64).exp()).abs() < 1e-14, "{x}");
    let out = scene_run(TOY, false);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.starts_with("t = 10 yr, x = "), "{text}");
}

#[test]
fn toy_kind_is_listed_and_validated() {
    let out = scene_run("kind = \"nope\"\n", true);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("nbody, disc, planet, formation, sph, toy"),
        "{err}"
    );
    let out = scene_run(&TOY.replace("dt = 0.5", "dt = -1.0"), true);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("invalid `dt` = -1 (allowed: > 0 yr)"), "{err}");
}
