//! Population specs end to end: `popsynth submit` samples formation systems into SQL, two
//! workers form them, and a run killed with SIGKILL midway and restarted stores the same
//! bytes, planets and collisions as an uninterrupted one. Extending a population appends
//! systems and leaves the others untouched; bad specs change nothing.

use std::path::{Path, PathBuf};
use std::time::Duration;

use e2e::*;

/// A 10-embryo population of `n` systems; embryos from 1 AU so the N-body step stays
/// large, and a short end time so CI stays fast.
fn write_spec(dir: &Path, name: &str, n: u64, t_end: f64) -> PathBuf {
    let path = dir.join(format!("{name}-{n}.toml"));
    std::fs::write(
        &path,
        format!(
            "name = {name:?}\nn_systems = {n}\nseed = 2017\nn_embryos = 10\nt_end = {t_end:e}\n\
             collision_model = \"ls2012\"\nmax_attempts = 5\n\
             [embryos]\na_min = 1.0\na_max = 20.0\n"
        ),
    )
    .unwrap();
    path
}

/// Everything a finished population stored, row by row, in a fixed order.
fn results(db: &str) -> Vec<String> {
    comparable_rows(
        db,
        &[
            "SELECT idx, status, result, t_end, end_reason, n_planets, n_collisions, feh, disc_row \
             FROM systems ORDER BY idx",
            "SELECT s.idx AS system, p.* FROM planets p JOIN systems s ON s.id = p.system_id \
             ORDER BY s.idx, p.idx",
            "SELECT s.idx AS system, c.* FROM collisions c JOIN systems s ON s.id = c.system_id \
             ORDER BY s.idx, c.idx",
            "SELECT s.idx AS system, o.name, o.checksum, o.bytes FROM outputs o \
             JOIN systems s ON s.id = o.system_id ORDER BY s.idx, o.name",
        ],
    )
}

fn workers(dir: &Path, db: &str, extra: &[&str]) -> Vec<Worker> {
    let data = dir.join("data");
    let data = data.to_str().unwrap();
    (0..2)
        .map(|_| {
            let mut args = vec!["--data-dir", data, "--lease", "2s"];
            args.extend_from_slice(extra);
            if !extra.contains(&"--idle-exit") {
                args.extend(["--idle-exit", "2s"]);
            }
            Worker::spawn(dir, db, &args)
        })
        .collect()
}

fn finish(ws: Vec<Worker>) {
    for mut w in ws {
        let code = w
            .wait_timeout(Duration::from_secs(240))
            .expect("worker exits when the queue is empty");
        assert_eq!(code, Some(0), "{}", w.log_text());
    }
}

#[test]
fn a_20x10_population_killed_midway_and_restarted_is_byte_identical() {
    let _g = serial();
    let (da, db_dir) = (scratch("pop-ref"), scratch("pop-kill"));
    let (a, b) = (
        format!("sqlite:{}", da.join("pop.db").display()),
        format!("sqlite:{}", db_dir.join("pop.db").display()),
    );
    let t_end = 3.0e3;
    for (dir, db) in [(&da, &a), (&db_dir, &b)] {
        let out = ok(popsynth()
            .arg("submit")
            .arg(write_spec(dir, "demo20", 20, t_end))
            .args(["--db", db]));
        assert!(out.contains("20 systems queued"), "{out}");
    }
    finish(workers(&da, &a, &[]));
    let reference = results(&a);

    let ws = workers(&db_dir, &b, &["--checkpoint-every", "150ms"]);
    wait_for(
        "a few systems done and a checkpoint",
        Duration::from_secs(120),
        || {
            // Checkpoints of finished jobs are deleted: any left belongs to a running job.
            let done = scalar(&b, "SELECT COUNT(*) AS n FROM jobs WHERE state = 'done'");
            let cps = scalar(&b, "SELECT COUNT(*) AS n FROM checkpoints");
            if done < 4 || cps < 1 {
                return None;
            }
            // Frozen, the workers cannot finish that job between this look and the kill.
            for w in &ws {
                w.signal("STOP");
            }
            if scalar(&b, "SELECT COUNT(*) AS n FROM checkpoints") >= 1 {
                return Some(());
            }
            for w in &ws {
                w.signal("CONT");
            }
            None
        },
    );
    for w in &ws {
        w.signal("KILL");
    }
    drop(ws);
    let done = scalar(&b, "SELECT COUNT(*) AS n FROM jobs WHERE state = 'done'");
    assert!(done < 20, "killed midway: {done} of 20 done");
    assert!(
        scalar(&b, "SELECT COUNT(*) AS n FROM checkpoints") >= 1,
        "a killed job left a checkpoint"
    );
    finish(workers(
        &db_dir,
        &b,
        &["--checkpoint-every", "150ms", "--idle-exit", "5s"],
    ));
    assert_eq!(
        scalar(&b, "SELECT COUNT(*) AS n FROM jobs WHERE state = 'done'"),
        20
    );
    assert!(
        scalar(
            &b,
            "SELECT COUNT(*) AS n FROM job_events WHERE event = 'resumed'"
        ) >= 1,
        "at least one system resumed from a checkpoint"
    );
    let got = results(&b);
    assert_eq!(got.len(), reference.len());
    for (x, y) in got.iter().zip(&reference) {
        assert_eq!(x, y, "killed + restarted population differs");
    }

    // The SQL holds what a user asks for.
    // A population's system is a scene: exported and rerun locally, it gives the stored bytes.
    let row = &query(&a, "SELECT id, result FROM systems WHERE idx = 3")[0];
    let id = row["id"].as_i64().unwrap().to_string();
    let exported = ok(popsynth().args(["scene", "export", &id, "--db", &a]));
    assert!(exported.contains("kind = \"formation\""), "{exported}");
    let f = da.join("exported.toml");
    std::fs::write(&f, &exported).unwrap();
    assert_eq!(reference_result(&f), row["result"].as_str().unwrap());

    // Remnants keep their bodies' names, so every embryo is one row for the whole run.
    assert_eq!(
        scalar(&a, "SELECT COUNT(*) AS n FROM planets"),
        scalar(&a, "SELECT SUM(n_embryos) AS n FROM systems"),
        "one row per body that ever existed"
    );
    for (what, sql) in [
        (
            "systems without sampled ICs or outcome",
            "SELECT COUNT(*) AS n FROM systems WHERE feh IS NULL OR dust_to_gas IS NULL \
             OR disc_mass IS NULL OR wind_rate IS NULL OR t_end IS NULL OR n_planets IS NULL \
             OR skips IS NULL OR wall_seconds IS NULL",
        ),
        (
            "systems whose mass budget misses 1e-10",
            "SELECT COUNT(*) AS n FROM systems WHERE NOT (budget_error <= 1e-10)",
        ),
        (
            "planets with negative mass",
            "SELECT COUNT(*) AS n FROM planets WHERE m_core < 0 OR m_env < 0",
        ),
        (
            "systems whose end time is not t_end",
            "SELECT COUNT(*) AS n FROM systems WHERE abs(t_end - 3000.0) > 1e-6",
        ),
        (
            "systems without a tracks file",
            "SELECT COUNT(*) AS n FROM systems s WHERE NOT EXISTS \
             (SELECT 1 FROM outputs o WHERE o.system_id = s.id AND o.name = 'tracks')",
        ),
    ] {
        assert_eq!(scalar(&a, sql), 0, "{what}");
    }
}

#[test]
fn a_larger_n_systems_extends_the_population_and_bad_specs_change_nothing() {
    let _g = shared();
    let dir = scratch("pop-extend");
    let db = format!("sqlite:{}", dir.join("pop.db").display());
    let fresh = format!("sqlite:{}", dir.join("fresh.db").display());
    ok(popsynth()
        .arg("submit")
        .arg(write_spec(&dir, "grow", 3, 100.0))
        .args(["--db", &db]));
    let out = ok(popsynth()
        .arg("submit")
        .arg(write_spec(&dir, "grow", 5, 100.0))
        .args(["--db", &db]));
    assert!(
        out.contains("extended: 2 systems queued, 5 in all"),
        "{out}"
    );
    let again = ok(popsynth()
        .arg("submit")
        .arg(write_spec(&dir, "grow", 5, 100.0))
        .args(["--db", &db]));
    assert!(again.contains("already present"), "{again}");
    // System i depends only on (seed, i): the extended population equals a fresh one.
    ok(popsynth()
        .arg("submit")
        .arg(write_spec(&dir, "grow", 5, 100.0))
        .args(["--db", &fresh]));
    let scenes = |db: &str| {
        query(
            db,
            "SELECT idx, scene, feh, disc_row FROM systems ORDER BY idx",
        )
    };
    assert_eq!(scenes(&db), scenes(&fresh));
    assert_eq!(scalar(&db, "SELECT COUNT(*) AS n FROM jobs"), 5);

    // A changed spec under the same name, and invalid values: refused, naming the field.
    let before = table_counts(&db);
    let changed = dir.join("changed.toml");
    std::fs::write(&changed, "name = \"grow\"\nn_systems = 6\nseed = 2018\n").unwrap();
    let bad = |text: &str, needle: &str| {
        let f = dir.join("bad.toml");
        std::fs::write(&f, text).unwrap();
        let o = run(popsynth().arg("submit").arg(&f).args(["--db", &db]));
        let err = String::from_utf8_lossy(&o.stderr).to_string();
        assert!(!o.status.success(), "accepted: {text}");
        assert!(err.contains(needle), "{needle:?} not in: {err}");
    };
    let o = run(popsynth().arg("submit").arg(&changed).args(["--db", &db]));
    assert!(!o.status.success());
    bad(
        "name = \"x\"\nn_systems = 2\nseed = 1\nn_embryos = 0\n",
        "n_embryos",
    );
    bad(
        "name = \"x\"\nn_systems = 2\nseed = 1\n[embryos]\na_min = -1.0\n",
        "a_min",
    );
    bad(
        "name = \"x\"\nn_systems = 2\nseed = 1\nmax_attempts = 0\n",
        "max_attempts",
    );
    bad(
        "name = \"x\"\nn_systems = 2\nseed = 1\n[nbody]\nintegrator = \"whfast\"\n",
        "integrator",
    );
    assert_eq!(
        table_counts(&db),
        before,
        "refused specs changed the database"
    );

    // The same population formed on PostgreSQL stores the same rows as on SQLite.
    let pg = pg_database("population");
    let small = write_spec(&dir, "both", 3, 200.0);
    let lite = format!("sqlite:{}", dir.join("both.db").display());
    for url in [&lite, &pg] {
        ok(popsynth().arg("submit").arg(&small).args(["--db", url]));
        finish(workers(&dir, url, &[]));
    }
    assert_eq!(results(&pg), results(&lite));
}
