//! 8 workers drain 200 small real scenes on SQLite and on PostgreSQL: every job done
//! exactly once, no "database is locked", and each stored result byte-identical to a
//! local run of its scene (checked on a sample, plus the whole set for uniqueness).

use std::time::Duration;

use e2e::*;

fn drain(db: &str, tag: &str) {
    let dir = scratch(tag);
    let scenes: Vec<String> = (0..200).map(small_scene).collect();
    let spec = write_population(&dir, tag, &scenes);
    let out = ok(popsynth().arg("submit").arg(&spec).args(["--db", db]));
    assert!(out.contains("200 systems queued"), "{out}");
    let mut workers: Vec<Worker> = (0..8)
        .map(|_| {
            Worker::spawn(
                &dir,
                db,
                &["--lease", "10s", "--idle-exit", "2s", "--poll", "100ms"],
            )
        })
        .collect();
    for w in workers.iter_mut() {
        let code = w
            .wait_timeout(Duration::from_secs(150))
            .expect("worker exits");
        let log = w.log_text();
        assert_eq!(code, Some(0), "{log}");
        assert!(!log.to_lowercase().contains("database is locked"), "{log}");
        assert!(!log.contains("ERROR"), "{log}");
    }
    assert_eq!(
        scalar(db, "SELECT COUNT(*) AS n FROM jobs WHERE state = 'done'"),
        200
    );
    assert_eq!(
        scalar(db, "SELECT COUNT(*) AS n FROM jobs WHERE attempts <> 1"),
        0
    );
    assert_eq!(
        scalar(
            db,
            "SELECT COUNT(*) AS n FROM job_events WHERE event = 'done'"
        ),
        200
    );
    assert_eq!(
        scalar(
            db,
            "SELECT COUNT(*) AS n FROM job_events WHERE event = 'claimed'"
        ),
        200
    );
    assert_eq!(scalar(db, "SELECT COUNT(*) AS n FROM provenance"), 200);
    assert_eq!(scalar(db, "SELECT COUNT(*) AS n FROM bodies"), 400);
    assert_eq!(
        scalar(db, "SELECT COUNT(DISTINCT result) AS n FROM systems"),
        200
    );
    let workers_used = scalar(db, "SELECT COUNT(DISTINCT worker_id) AS n FROM provenance");
    assert!(
        workers_used >= 2,
        "work was shared ({workers_used} workers)"
    );
    // Byte-identical to local runs, on a sample of systems.
    for idx in [0usize, 57, 199] {
        let rows = query(db, &format!("SELECT result FROM systems WHERE idx = {idx}"));
        let stored = rows[0]["result"].as_str().unwrap();
        assert_eq!(
            stored,
            reference_result(&dir.join(format!("scenes/s{idx:04}.toml"))),
            "system {idx}"
        );
    }
}

#[test]
fn eight_workers_sqlite_exactly_once() {
    let _g = shared();
    let dir = scratch("conc-sqlite-db");
    drain(
        &format!("sqlite:{}", dir.join("pop.db").display()),
        "conc-sqlite",
    );
}

#[test]
fn eight_workers_postgres_exactly_once() {
    let _g = shared();
    drain(&pg_database("conc"), "conc-pg");
}
