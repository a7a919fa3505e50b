//! The public `popsynth scene run` interface, run as a real process.

use std::process::Command;

fn popsynth() -> Command {
    Command::new(env!("CARGO_BIN_EXE_popsynth"))
}

fn write(name: &str, text: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("popsynth-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

const TWO_BODY: &str = r#"
kind = "nbody"
t_end = 10.0
[nbody]
integrator = "ias15"
[star]
mass = 1.0
[[body]]
name = "earth"
mass = 3e-6
radius = 4.3e-5
a = 1.0
e = 0.0167
"#;

#[test]
fn json_output_has_the_documented_fields() {
    let out = popsynth()
        .args(["scene", "run", "--json"])
        .arg(write("two.toml", TWO_BODY))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["t"].as_f64(), Some(10.0));
    assert!(v["energy_error"].as_f64().unwrap() < 1e-13);
    assert!(v["steps"].as_u64().unwrap() > 100);
    assert!(v["wall_seconds"].as_f64().unwrap() >= 0.0);
    let b = &v["bodies"][0];
    assert_eq!(b["name"], "earth");
    assert!((b["a"].as_f64().unwrap() - 1.0).abs() < 1e-9);
    assert!((b["e"].as_f64().unwrap() - 0.0167).abs() < 1e-9);
    for k in ["mass", "radius", "x", "v", "inc"] {
        assert!(!b[k].is_null(), "missing {k}");
    }
    assert_eq!(v["events"].as_array().unwrap().len(), 0);
}

#[test]
fn same_scene_gives_the_same_bytes() {
    let path = write("det.toml", TWO_BODY);
    let strip = |o: std::process::Output| {
        let mut v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        v.as_object_mut().unwrap().remove("wall_seconds");
        serde_json::to_string(&v).unwrap()
    };
    let a = strip(
        popsynth()
            .args(["scene", "run", "--json"])
            .arg(&path)
            .output()
            .unwrap(),
    );
    let b = strip(
        popsynth()
            .args(["scene", "run", "--json"])
            .arg(&path)
            .output()
            .unwrap(),
    );
    assert_eq!(a, b);
}

#[test]
fn bad_scene_is_refused_with_the_field_named() {
    let out = popsynth()
        .args(["scene", "run", "--json"])
        .arg(write(
            "bad.toml",
            &TWO_BODY.replace("e = 0.0167", "e = -0.5"),
        ))
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(out.stdout.is_empty(), "no run may start");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("body[0].e") && err.contains("-0.5"), "{err}");
}
