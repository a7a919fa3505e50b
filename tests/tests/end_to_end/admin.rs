//! `scene export` reproduces a stored result when rerun locally; `cancel`, `requeue` and
//! `status` through the CLI.

use std::time::Duration;

use e2e::*;

#[test]
fn export_rerun_cancel_requeue_status() {
    let _g = shared();
    let dir = scratch("admin");
    let db = format!("sqlite:{}", dir.join("pop.db").display());
    let spec = write_population(&dir, "admin", &(0..4).map(small_scene).collect::<Vec<_>>());
    ok(popsynth().arg("submit").arg(&spec).args(["--db", &db]));
    let out = ok(popsynth().args(["cancel", "--db", &db, "--job", "2"]));
    assert!(out.contains("cancelled 1 job"), "{out}");
    let mut w = Worker::spawn(&dir, &db, &["--idle-exit", "1s", "--max-jobs", "2"]);
    assert_eq!(
        w.wait_timeout(Duration::from_secs(60)).unwrap(),
        Some(0),
        "{}",
        w.log_text()
    );
    let status = ok(popsynth().args(["status", "--db", &db]));
    assert!(
        status.contains("queued 1") && status.contains("done 2") && status.contains("cancelled 1"),
        "{status}"
    );
    // Nothing failed or expired: requeue changes nothing.
    assert!(ok(popsynth().args(["requeue", "--db", &db])).contains("requeued 0"));
    // Export a finished system and rerun it locally: byte-identical to the stored result.
    let rows = query(
        &db,
        "SELECT id, result FROM systems WHERE status = 'done' ORDER BY id LIMIT 1",
    );
    let id = rows[0]["id"].as_i64().unwrap();
    let exported = ok(popsynth().args(["scene", "export", &id.to_string(), "--db", &db]));
    let f = dir.join("exported.toml");
    std::fs::write(&f, &exported).unwrap();
    assert_eq!(reference_result(&f), rows[0]["result"].as_str().unwrap());
    let e = run(popsynth().args(["scene", "export", "999", "--db", &db]));
    assert!(
        !e.status.success() && String::from_utf8_lossy(&e.stderr).contains("system 999 not found")
    );
    let out = ok(popsynth().args(["cancel", "--db", &db, "--population", "admin"]));
    assert!(out.contains("cancelled 1 job"), "{out}");
}
