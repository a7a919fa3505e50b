//! `popsynth scene run planet.toml [--json]` (issue 6), run as a real process.

use std::process::Command;

fn popsynth() -> Command {
    Command::new(env!("CARGO_BIN_EXE_popsynth"))
}

fn dir() -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("popsynth-planet-cli-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The shipped scene, shortened to 2e5 yr on a coarse disc grid.
fn scene() -> String {
    include_str!("../../../deploy/scenes/planet.toml")
        .replace("t_end = 2.0e7", "t_end = 2.0e5")
        .replace(
            "wind_sigma_dot = 2.83e-7",
            "wind_sigma_dot = 2.83e-7\nn_cells = 60",
        )
}

#[test]
fn json_summary_and_track_file() {
    let d = dir();
    let path = d.join("short.toml");
    std::fs::write(&path, scene()).unwrap();
    let out = popsynth()
        .args(["scene", "run", "--json", "--out"])
        .arg(d.join("out"))
        .arg(&path)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let fin = &v["final"];
    assert!(fin["core_mass"].as_f64().unwrap() > 0.0123);
    assert!(fin["envelope_mass"].as_f64().unwrap() >= 0.0);
    assert!(fin["a"].as_f64().unwrap() > 0.1);
    assert!(["solid", "attached", "detached"].contains(&fin["phase"].as_str().unwrap()));
    // 2e5 yr is far too short for crossover: null, not a missing key.
    assert!(v.as_object().unwrap().contains_key("crossover"));
    assert!(v["crossover"].is_null());
    assert!(v["wall_seconds"].as_f64().unwrap() >= 0.0);
    let track =
        jobs::h5::track::read(std::path::Path::new(v["track_file"].as_str().unwrap())).unwrap();
    let last = track.last().unwrap();
    assert_eq!(last.t, 2.0e5);
    assert_eq!(last.m_core, fin["core_mass"].as_f64().unwrap());
    assert_eq!(last.a, fin["a"].as_f64().unwrap());
    assert!(last.tau_mig.is_some());
    // Same input, same bytes (wall time and paths aside).
    let again = popsynth()
        .args(["scene", "run", "--json", "--out"])
        .arg(d.join("out2"))
        .arg(&path)
        .output()
        .unwrap();
    let strip = |b: &[u8]| {
        let mut v: serde_json::Value = serde_json::from_slice(b).unwrap();
        let o = v.as_object_mut().unwrap();
        o.remove("wall_seconds");
        o.remove("track_file");
        serde_json::to_string(&v).unwrap()
    };
    assert_eq!(strip(&out.stdout), strip(&again.stdout));
}

#[test]
fn bad_planet_scene_is_refused_with_the_field_named() {
    let d = dir();
    let path = d.join("bad.toml");
    std::fs::write(
        &path,
        scene().replace("core_mass = 0.0123", "core_mass = 5e3"),
    )
    .unwrap();
    let out = popsynth()
        .args(["scene", "run", "--json", "--out"])
        .arg(d.join("bad-out"))
        .arg(&path)
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(out.stdout.is_empty(), "no run may start");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("planet.core_mass") && err.contains("5000") && err.contains("M_earth"),
        "{err}"
    );
    assert!(!d.join("bad-out").exists(), "nothing written");
}
