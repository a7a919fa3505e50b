//! Crash (kill -9) and lease reclaim, SIGTERM, SIGUSR1, SIGUSR2, double SIGINT and a stale
//! lease (SIGSTOP past expiry): each ends with the stored result byte-identical to an
//! uninterrupted `popsynth scene run` of the same scene.

use std::path::Path;
use std::time::{Duration, Instant};

use e2e::*;

/// One long-running job (about `secs` s here); returns (db URL, reference result).
fn one_long_job(dir: &Path, db: &str, secs: f64) -> String {
    let t_end = sized_t_end(dir, secs);
    let scene = outer_solar_system(t_end);
    let spec = write_population(dir, "long", &[scene]);
    ok(popsynth().arg("submit").arg(&spec).args(["--db", db]));
    reference_result(&dir.join("scenes/s0000.toml"))
}

fn stored_result(db: &str) -> String {
    let rows = query(db, "SELECT result FROM systems");
    rows[0]["result"]
        .as_str()
        .expect("result stored")
        .to_string()
}

fn checkpoints(db: &str) -> i64 {
    scalar(
        db,
        "SELECT COUNT(*) AS n FROM job_events WHERE event = 'checkpoint'",
    )
}

fn job_state(db: &str) -> String {
    query(db, "SELECT state FROM jobs")[0]["state"]
        .as_str()
        .unwrap()
        .to_string()
}

/// A worker with a 2 s lease and a checkpoint every 300 ms, exiting after `idle` without work.
fn short_lease_worker(dir: &Path, db: &str, idle: &str) -> Worker {
    Worker::spawn(
        dir,
        db,
        &[
            "--lease",
            "2s",
            "--checkpoint-every",
            "300ms",
            "--idle-exit",
            idle,
        ],
    )
}

fn events(db: &str) -> Vec<String> {
    query(db, "SELECT event FROM job_events ORDER BY id")
        .iter()
        .map(|r| r["event"].as_str().unwrap().to_string())
        .collect()
}

#[test]
fn kill_9_then_lease_reclaim_gives_byte_identical_result() {
    let _g = serial();
    let dir = scratch("kill9");
    let db = format!("sqlite:{}", dir.join("pop.db").display());
    let reference = one_long_job(&dir, &db, 4.0);
    let mut a = short_lease_worker(&dir, &db, "1s");
    wait_for("a checkpoint", Duration::from_secs(30), || {
        (checkpoints(&db) >= 2).then_some(())
    });
    a.signal("KILL");
    a.wait_timeout(Duration::from_secs(5)).expect("killed");
    assert_eq!(
        job_state(&db),
        "running",
        "the dead worker still holds the lease"
    );
    // A new worker reclaims the job once the lease has expired and resumes the checkpoint.
    let mut b = short_lease_worker(&dir, &db, "3s");
    let code = b
        .wait_timeout(Duration::from_secs(90))
        .expect("worker b exits");
    assert_eq!(code, Some(0), "{}", b.log_text());
    assert_eq!(job_state(&db), "done");
    assert_eq!(
        stored_result(&db),
        reference,
        "result after crash + resume differs"
    );
    assert_eq!(
        scalar(&db, "SELECT attempts FROM jobs"),
        2,
        "the crashed attempt is counted"
    );
    let ev = events(&db);
    assert!(ev.contains(&"lease_expired".to_string()), "{ev:?}");
    assert!(ev.contains(&"resumed".to_string()), "{ev:?}");
    assert_eq!(
        scalar(
            &db,
            "SELECT COUNT(*) AS n FROM provenance WHERE attempts = 2"
        ),
        1
    );
}

#[test]
fn sigterm_checkpoints_and_releases_within_5s_and_resumes_identically() {
    let _g = serial();
    let dir = scratch("term");
    let db = format!("sqlite:{}", dir.join("pop.db").display());
    let reference = one_long_job(&dir, &db, 4.0);
    let mut a = Worker::spawn(
        &dir,
        &db,
        &["--checkpoint-every", "60s", "--idle-exit", "1s"],
    );
    wait_for("job running", Duration::from_secs(30), || {
        (job_state(&db) == "running").then_some(())
    });
    std::thread::sleep(Duration::from_millis(800));
    let before = checkpoints(&db);
    let t0 = Instant::now();
    a.signal("TERM");
    let code = a
        .wait_timeout(Duration::from_secs(5))
        .expect("exit within 5 s of SIGTERM");
    let took = t0.elapsed();
    assert_eq!(code, Some(0), "{}", a.log_text());
    assert!(took < Duration::from_secs(5), "{took:?}");
    assert_eq!(job_state(&db), "queued", "released");
    assert_eq!(checkpoints(&db), before + 1, "checkpoint taken on SIGTERM");
    assert_eq!(
        scalar(&db, "SELECT attempts FROM jobs"),
        0,
        "a release is not an attempt"
    );
    let mut b = Worker::spawn(&dir, &db, &["--idle-exit", "1s"]);
    assert_eq!(
        b.wait_timeout(Duration::from_secs(90)).expect("exit"),
        Some(0)
    );
    assert_eq!(stored_result(&db), reference);
    assert!(events(&db).contains(&"resumed".to_string()));
}

#[test]
fn sigusr1_checkpoints_and_continues() {
    let _g = serial();
    let dir = scratch("usr1");
    let db = format!("sqlite:{}", dir.join("pop.db").display());
    let reference = one_long_job(&dir, &db, 3.0);
    // Cadence 0: checkpoints come only from signals.
    let mut a = Worker::spawn(&dir, &db, &["--checkpoint-every", "0", "--idle-exit", "1s"]);
    wait_for("job running", Duration::from_secs(30), || {
        (job_state(&db) == "running").then_some(())
    });
    std::thread::sleep(Duration::from_millis(500));
    assert_eq!(checkpoints(&db), 0);
    a.signal("USR1");
    wait_for("USR1 checkpoint", Duration::from_secs(5), || {
        (checkpoints(&db) == 1).then_some(())
    });
    assert_eq!(job_state(&db), "running", "the run continues after USR1");
    assert!(a.child.try_wait().unwrap().is_none(), "worker still alive");
    assert_eq!(
        a.wait_timeout(Duration::from_secs(90)).expect("exit"),
        Some(0)
    );
    assert_eq!(job_state(&db), "done");
    assert_eq!(scalar(&db, "SELECT attempts FROM jobs"), 1);
    assert_eq!(
        stored_result(&db),
        reference,
        "a USR1 checkpoint changes nothing"
    );
}

#[test]
fn sigusr2_exits_after_next_regular_checkpoint_and_double_sigint_exits_at_once() {
    let _g = serial();
    let dir = scratch("usr2");
    let db = format!("sqlite:{}", dir.join("pop.db").display());
    // Long enough that the job is still running when the second worker gets its two INTs
    // (with 5 s of work the first INT sometimes went unseen in CI).
    let reference = one_long_job(&dir, &db, 10.0);
    let mut a = Worker::spawn(
        &dir,
        &db,
        &["--checkpoint-every", "1s", "--idle-exit", "1s"],
    );
    wait_for("first regular checkpoint", Duration::from_secs(30), || {
        (checkpoints(&db) >= 1).then_some(())
    });
    let before = checkpoints(&db);
    a.signal("USR2");
    let code = a
        .wait_timeout(Duration::from_secs(5))
        .expect("exit after the next checkpoint");
    assert_eq!(code, Some(0), "{}", a.log_text());
    assert_eq!(
        checkpoints(&db),
        before + 1,
        "exactly one more (regular) checkpoint"
    );
    assert_eq!(job_state(&db), "queued");
    // Two SIGINTs: the second exits at once, without releasing (the lease just expires).
    let mut b = Worker::spawn(
        &dir,
        &db,
        &[
            "--checkpoint-every",
            "60s",
            "--lease",
            "2s",
            "--idle-exit",
            "1s",
            "--slice-target",
            "2s",
        ],
    );
    wait_for("job running again", Duration::from_secs(30), || {
        (job_state(&db) == "running").then_some(())
    });
    // Long slices keep the graceful shutdown of the first INT waiting for the slice to end;
    // the second INT, sent as soon as the first was seen, must cut it short. (Slices grow
    // to the target within the first second.)
    std::thread::sleep(Duration::from_millis(1500));
    b.signal("INT");
    wait_for("first SIGINT seen", Duration::from_secs(5), || {
        b.log_text().contains("SIGINT").then_some(())
    });
    b.signal("INT");
    let code = b
        .wait_timeout(Duration::from_secs(2))
        .expect("second INT exits at once");
    assert_eq!(code, Some(130));
    // Whatever the first INT managed, a later worker finishes the job identically.
    let mut c = Worker::spawn(&dir, &db, &["--lease", "2s", "--idle-exit", "4s"]);
    assert_eq!(
        c.wait_timeout(Duration::from_secs(90)).expect("exit"),
        Some(0)
    );
    assert_eq!(job_state(&db), "done");
    assert_eq!(stored_result(&db), reference);
}

#[test]
fn stale_lease_completion_is_rejected_after_sigstop() {
    let _g = serial();
    let dir = scratch("stale");
    let db = format!("sqlite:{}", dir.join("pop.db").display());
    let reference = one_long_job(&dir, &db, 2.0);
    let mut a = short_lease_worker(&dir, &db, "1s");
    wait_for("a checkpoint", Duration::from_secs(30), || {
        (checkpoints(&db) >= 1).then_some(())
    });
    a.signal("STOP"); // presumed dead: no heartbeats
    let mut b = short_lease_worker(&dir, &db, "2s");
    assert_eq!(
        b.wait_timeout(Duration::from_secs(90)).expect("b exits"),
        Some(0),
        "{}",
        b.log_text()
    );
    assert_eq!(job_state(&db), "done");
    a.signal("CONT"); // the stale worker wakes up and tries to go on under its old lease
    assert_eq!(
        a.wait_timeout(Duration::from_secs(60)).expect("a exits"),
        Some(0),
        "{}",
        a.log_text()
    );
    assert!(
        a.log_text().contains("lease lost"),
        "stale worker noticed: {}",
        a.log_text()
    );
    assert_eq!(stored_result(&db), reference);
    assert_eq!(
        scalar(
            &db,
            "SELECT COUNT(*) AS n FROM job_events WHERE event = 'done'"
        ),
        1
    );
    assert_eq!(scalar(&db, "SELECT COUNT(*) AS n FROM provenance"), 1);
}
