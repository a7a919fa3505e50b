//! A PostgreSQL server that goes away for a few seconds mid-job is waited out with backoff:
//! the job is not failed, not retried, and its result is byte-identical. (Own test binary:
//! it restarts the shared test server.)

use std::process::Command;
use std::time::Duration;

use e2e::*;

fn pg_ctl(args: &str) {
    let bin = std::env::var("POPSYNTH_PG_BIN").expect("POPSYNTH_PG_BIN (tests/services.sh)");
    let data = std::env::var("POPSYNTH_PG_DATA").expect("POPSYNTH_PG_DATA (tests/services.sh)");
    let cmd = format!("{bin}/pg_ctl -D '{data}' {args}");
    let st = if Command::new("id")
        .arg("-u")
        .output()
        .map(|o| o.stdout == b"0\n")
        .unwrap_or(false)
    {
        Command::new("su")
            .args(["postgres", "-s", "/bin/sh", "-c", &cmd])
            .status()
    } else {
        Command::new("sh").args(["-c", &cmd]).status()
    }
    .unwrap();
    assert!(st.success(), "pg_ctl {args}");
}

#[test]
fn postgres_outage_mid_job_is_waited_out() {
    let _g = serial();
    let dir = scratch("outage");
    let db = pg_database("outage");
    let t_end = sized_t_end(&dir, 5.0);
    let spec = write_population(&dir, "outage", &[outer_solar_system(t_end)]);
    ok(popsynth().arg("submit").arg(&spec).args(["--db", &db]));
    let reference = reference_result(&dir.join("scenes/s0000.toml"));
    let mut w = Worker::spawn(
        &dir,
        &db,
        &[
            "--lease",
            "20s",
            "--checkpoint-every",
            "300ms",
            "--idle-exit",
            "2s",
        ],
    );
    wait_for("a checkpoint", Duration::from_secs(30), || {
        (scalar(
            &db,
            "SELECT COUNT(*) AS n FROM job_events WHERE event = 'checkpoint'",
        ) >= 1)
            .then_some(())
    });
    assert_eq!(query(&db, "SELECT state FROM jobs")[0]["state"], "running");
    pg_ctl("-m fast -w stop");
    std::thread::sleep(Duration::from_secs(3));
    let data = std::env::var("POPSYNTH_PG_DATA").unwrap();
    pg_ctl(&format!("-l '{data}/server.log' -w start"));
    let code = w
        .wait_timeout(Duration::from_secs(120))
        .expect("worker exits");
    let log = w.log_text();
    assert_eq!(code, Some(0), "{log}");
    // The outage surfaces either as retried errors or as waits inside the pool; either way
    // no attempt failed.
    assert!(!log.contains("attempt failed"), "{log}");
    assert_eq!(query(&db, "SELECT state FROM jobs")[0]["state"], "done");
    assert_eq!(
        scalar(&db, "SELECT attempts FROM jobs"),
        1,
        "not counted as a failed attempt"
    );
    assert_eq!(
        query(&db, "SELECT result FROM systems")[0]["result"]
            .as_str()
            .unwrap(),
        reference
    );
}
