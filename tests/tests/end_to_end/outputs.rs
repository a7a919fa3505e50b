//! Files of finished systems: a disc job's HDF5 profiles land under the worker's data
//! directory, recorded in `outputs` with their checksum, byte-identical to `scene run`.

use std::time::Duration;

use e2e::*;

/// The shipped disc scene, ended early so the test stays short.
fn short_disc_scene(t_end: f64) -> String {
    include_str!("../../../deploy/scenes/disc.toml")
        .lines()
        .map(|l| {
            if l.starts_with("t_end") {
                format!("t_end = {t_end:?}")
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn disc_job_profiles_are_recorded_and_match_a_local_run() {
    let _g = shared();
    let dir = scratch("outputs");
    let db = format!("sqlite:{}", dir.join("pop.db").display());
    let data = dir.join("data");
    let scenes = vec![short_disc_scene(2.0e5), short_disc_scene(3.0e5)];
    let spec = write_population(&dir, "discs", &scenes);
    ok(popsynth().arg("submit").arg(&spec).args(["--db", &db]));
    let data_arg = data.display().to_string();
    let mut w = Worker::spawn(&dir, &db, &["--idle-exit", "1s", "--data-dir", &data_arg]);
    assert_eq!(
        w.wait_timeout(Duration::from_secs(120)).unwrap(),
        Some(0),
        "{}",
        w.log_text()
    );
    let rows = query(
        &db,
        "SELECT s.idx, o.name, o.path, o.checksum, o.bytes FROM outputs o \
         JOIN systems s ON s.id = o.system_id ORDER BY s.idx",
    );
    assert_eq!(rows.len(), 2, "{rows:?}");
    for (i, row) in rows.iter().enumerate() {
        assert_eq!(row["name"], "profiles");
        let file = data.join(row["path"].as_str().unwrap());
        let bytes = std::fs::read(&file).unwrap();
        assert_eq!(bytes.len() as i64, row["bytes"].as_i64().unwrap());
        assert_eq!(
            jobs::checksum::crc32_hex(&bytes),
            row["checksum"].as_str().unwrap()
        );
        // The same scene run locally writes the same bytes.
        let local = dir.join(format!("local{i}"));
        let scene = dir.join(format!("local{i}.toml"));
        std::fs::write(&scene, &scenes[i]).unwrap();
        let out = ok(popsynth()
            .args(["scene", "run"])
            .arg(&scene)
            .arg("--json")
            .arg("--out")
            .arg(&local));
        let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
        let local_file = v["profiles_file"].as_str().unwrap();
        assert_eq!(std::fs::read(local_file).unwrap(), bytes, "system {i}");
    }
    // No temporary files are left behind.
    let leftovers: Vec<_> = std::fs::read_dir(data.join("systems"))
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".part-"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}
