//! Giant impacts handed to SPH jobs, end to end with real workers: two embryos on crossing
//! orbits meet at t ≈ 0.013 yr. In resolve mode the formation job parks in `waiting`, its
//! SPH child runs (killed with SIGKILL midway and resumed from its checkpoint), the parent is
//! re-queued by the child's end and finishes with the SPH remnant: byte-identical to a run
//! without interruptions. Record mode never waits; a failing child falls back to the scaling
//! laws; cancelling the waiting parent cancels the child.

use std::path::Path;
use std::time::Duration;

use e2e::*;

const SCENE: &str = include_str!("../../scenes/crossing-embryos.toml");

fn scene(mode: &str, particles: u64, hours: f64) -> String {
    format!("{SCENE}[sph]\nmode = \"{mode}\"\nparticles = {particles}\nduration = {hours}\n")
}

fn submit(dir: &Path, db: &str, scene: &str) {
    let spec = write_population(dir, "impacts", &[scene.to_string()]);
    ok(popsynth().arg("submit").arg(spec).args(["--db", db]));
}

fn worker(dir: &Path, db: &str, kinds: &str, idle: &str) -> Worker {
    let data = dir.join("data");
    Worker::spawn(
        dir,
        db,
        &[
            "--kinds",
            kinds,
            "--data-dir",
            data.to_str().unwrap(),
            "--lease",
            "2s",
            "--checkpoint-every",
            "200ms",
            "--idle-exit",
            idle,
        ],
    )
}

fn finish(mut w: Worker) {
    let code = w
        .wait_timeout(Duration::from_secs(300))
        .expect("worker exits when the queue is empty");
    assert_eq!(code, Some(0), "{}", w.log_text());
}

fn job_state(db: &str, kind: &str) -> String {
    query(db, &format!("SELECT state FROM jobs WHERE kind = '{kind}'"))
        .first()
        .and_then(|r| r["state"].as_str().map(str::to_string))
        .unwrap_or_default()
}

/// Everything the run stored that must not depend on interruptions or the back-end.
fn results(db: &str) -> Vec<String> {
    comparable_rows(
        db,
        &[
            "SELECT idx, status, result, n_planets, n_collisions, budget_error FROM systems",
            "SELECT p.* FROM planets p ORDER BY p.idx",
            "SELECT c.* FROM collisions c ORDER BY c.idx",
            "SELECT collision_key, mode, t, target, impactor, m_target, m_impactor, gamma, v_ratio, \
             angle, particles, scene, request, pred_regime, pred_m_largest, status, regime, \
             m_largest, m_second, core_fraction_largest, spin_period_largest_h, disc_mass, \
             escaping_mass, debris, time_after_contact_h, n_particles_end, steps, \
             particle_updates, result, snapshot_checksum, applied FROM impacts",
        ],
    )
}

#[test]
fn resolve_mode_parks_the_parent_and_a_killed_sph_child_resumes_byte_identically() {
    let _g = serial();
    let text = scene("resolve", 600, 0.5);
    // Reference: SQLite, one worker for both kinds, no interruption.
    let da = scratch("impact-ref");
    let a = format!("sqlite:{}", da.join("pop.db").display());
    submit(&da, &a, &text);
    finish(worker(&da, &a, "formation,sph", "3s"));
    let reference = results(&a);
    assert_eq!(job_state(&a, "formation"), "done");
    assert_eq!(job_state(&a, "sph"), "done");

    // PostgreSQL, separate formation and SPH workers; the SPH worker is killed mid-impact.
    let db_dir = scratch("impact-kill");
    let b = pg_database("impact_kill");
    submit(&db_dir, &b, &text);
    // The parent's worker lives until the test stops it: it must outlast the SPH child,
    // however long the child takes on this machine.
    let parent = worker(&db_dir, &b, "formation", "900s");
    wait_for("the parent waiting", Duration::from_secs(60), || {
        (job_state(&b, "formation") == "waiting").then_some(())
    });
    let sph = worker(&db_dir, &b, "sph", "60s");
    wait_for(
        "an SPH checkpoint inside the impact",
        Duration::from_secs(120),
        || {
            let n = scalar(
                &b,
                "SELECT COUNT(*) AS n FROM checkpoints c JOIN jobs j ON j.id = c.job_id \
                 WHERE j.kind = 'sph' AND c.sim_time > 0",
            );
            (n >= 1).then_some(())
        },
    );
    sph.signal("KILL");
    drop(sph);
    assert_eq!(job_state(&b, "sph"), "running", "killed while running");
    assert_eq!(
        job_state(&b, "formation"),
        "waiting",
        "the parent still waits"
    );
    finish(worker(&db_dir, &b, "sph", "3s"));
    wait_for("the parent done", Duration::from_secs(60), || {
        (job_state(&b, "formation") == "done").then_some(())
    });
    parent.signal("TERM");
    finish(parent);
    let events = |kind: &str, event: &str| {
        scalar(
            &b,
            &format!(
                "SELECT COUNT(*) AS n FROM job_events e JOIN jobs j ON j.id = e.job_id \
                 WHERE j.kind = '{kind}' AND e.event = '{event}'"
            ),
        )
    };
    assert!(
        events("sph", "resumed") >= 1,
        "the SPH child resumed from a checkpoint"
    );
    assert_eq!(events("formation", "waiting"), 1);
    assert_eq!(
        events("formation", "requeued"),
        1,
        "re-queued by its child, once"
    );
    let got = results(&b);
    assert_eq!(got.len(), reference.len());
    for (x, y) in got.iter().zip(&reference) {
        assert_eq!(x, y, "interrupted run differs");
    }

    // The final planet is the SPH remnant, side by side with the scaling-law prediction.
    let i = &query(
        &a,
        "SELECT m_largest, pred_m_largest, m_target + m_impactor - m_largest - m_second AS lost, \
         debris, applied, regime, pred_regime, wall_seconds, updates_per_second FROM impacts",
    )[0];
    assert_eq!(i["applied"], "sph");
    assert!(i["wall_seconds"].as_f64().unwrap() > 0.0);
    assert!(i["updates_per_second"].as_f64().unwrap() > 0.0);
    let m_sph = i["m_largest"].as_f64().unwrap();
    let p = &query(
        &a,
        "SELECT m_core + m_env AS m, fate, from_collision FROM planets WHERE name = 'a'",
    )[0];
    assert_eq!(p["fate"], "survived");
    assert_eq!(p["from_collision"].as_i64(), Some(0));
    let c = &query(
        &a,
        "SELECT model, sph_decision, m_largest, debris FROM collisions",
    )[0];
    assert_eq!(c["model"], "sph");
    assert_eq!(c["sph_decision"], "resolved");
    assert!((c["m_largest"].as_f64().unwrap() / m_sph - 1.0).abs() < 1e-12);
    assert!(
        (i["debris"].as_f64().unwrap() - c["debris"].as_f64().unwrap()).abs() < 1e-9,
        "the remnant's debris is booked"
    );
    assert!(
        scalar(
            &a,
            "SELECT COUNT(*) AS n FROM systems WHERE budget_error < 1e-12"
        ) == 1
    );
}

#[test]
fn record_mode_finishes_without_waiting_and_its_impact_row_follows() {
    let _g = serial();
    let dir = scratch("impact-record");
    let db = format!("sqlite:{}", dir.join("pop.db").display());
    submit(&dir, &db, &scene("record", 600, 0.5));
    finish(worker(&dir, &db, "formation", "2s"));
    assert_eq!(
        job_state(&db, "formation"),
        "done",
        "finished without its child"
    );
    assert_eq!(job_state(&db, "sph"), "queued");
    let status = |db: &str| query(db, "SELECT status, m_largest FROM impacts")[0].clone();
    assert_eq!(status(&db)["status"], "queued");
    assert!(status(&db)["m_largest"].is_null());
    finish(worker(&dir, &db, "sph", "2s"));
    let row = status(&db);
    assert_eq!(row["status"], "done");
    assert!(row["m_largest"].as_f64().unwrap() > 0.5);
    assert_eq!(
        scalar(
            &db,
            "SELECT COUNT(*) AS n FROM job_events WHERE event = 'waiting'"
        ),
        0
    );
    let c = &query(&db, "SELECT model, sph_decision FROM collisions")[0];
    assert_eq!(
        (c["model"].as_str(), c["sph_decision"].as_str()),
        (Some("ls2012"), Some("recorded"))
    );
}

#[test]
fn a_failing_sph_child_falls_back_to_the_scaling_laws() {
    let _g = serial();
    let dir = scratch("impact-fail");
    let db = format!("sqlite:{}", dir.join("pop.db").display());
    let text = scene("resolve", 600, 0.5);
    submit(&dir, &db, &text);
    let parent = worker(&dir, &db, "formation", "900s");
    wait_for("the parent waiting", Duration::from_secs(60), || {
        (job_state(&db, "formation") == "waiting").then_some(())
    });
    // The child's material is made invalid: every attempt fails on it.
    exec(
        &db,
        "UPDATE impacts SET scene = replace(scene, 'dunite', 'unobtainium')",
    );
    finish(worker(&dir, &db, "sph", "3s"));
    assert_eq!(job_state(&db, "sph"), "failed");
    wait_for("the parent done", Duration::from_secs(60), || {
        (job_state(&db, "formation") == "done").then_some(())
    });
    parent.signal("TERM");
    finish(parent);
    let i = &query(&db, "SELECT status, error, applied FROM impacts")[0];
    assert_eq!(i["status"], "failed");
    assert!(i["error"].as_str().unwrap().contains("unobtainium"), "{i}");
    assert!(
        i["applied"]
            .as_str()
            .unwrap()
            .starts_with("fallback: sph job"),
        "{i}"
    );
    let c = &query(
        &db,
        "SELECT model, sph_decision, sph_reason FROM collisions",
    )[0];
    assert_eq!(c["sph_decision"], "fallback");
    assert_eq!(c["model"], "ls2012");
    assert!(
        c["sph_reason"]
            .as_str()
            .unwrap()
            .contains("failed after 3 attempt(s)"),
        "{c}"
    );
    // The final state is the scaling laws' one: the same planets as the scene with SPH off.
    let off = dir.join("off.toml");
    std::fs::write(&off, SCENE).unwrap();
    let local: serde_json::Value = serde_json::from_str(&reference_result(&off)).unwrap();
    let stored: serde_json::Value = serde_json::from_str(
        query(&db, "SELECT result FROM systems")[0]["result"]
            .as_str()
            .unwrap(),
    )
    .unwrap();
    assert_eq!(stored["planets"], local["planets"]);
    assert_eq!(stored["budget"], local["budget"]);
}

#[test]
fn cancelling_a_waiting_parent_cancels_its_sph_child() {
    let _g = serial();
    let dir = scratch("impact-cancel");
    let db = format!("sqlite:{}", dir.join("pop.db").display());
    submit(&dir, &db, &scene("resolve", 600, 0.5));
    let parent = worker(&dir, &db, "formation", "3s");
    wait_for("the parent waiting", Duration::from_secs(60), || {
        (job_state(&db, "formation") == "waiting").then_some(())
    });
    let id = query(&db, "SELECT id FROM jobs WHERE kind = 'formation'")[0]["id"]
        .as_i64()
        .unwrap();
    let out = ok(popsynth()
        .args(["cancel", "--db", &db, "--job"])
        .arg(id.to_string()));
    assert!(out.contains('2'), "parent and child cancelled: {out}");
    finish(parent);
    assert_eq!(job_state(&db, "formation"), "cancelled");
    assert_eq!(job_state(&db, "sph"), "cancelled");
    assert_eq!(
        query(&db, "SELECT status FROM impacts")[0]["status"],
        "cancelled"
    );
    // A worker finds nothing to do.
    finish(worker(&dir, &db, "formation,sph", "1s"));
    assert_eq!(
        scalar(&db, "SELECT COUNT(*) AS n FROM jobs WHERE state = 'done'"),
        0
    );
}
