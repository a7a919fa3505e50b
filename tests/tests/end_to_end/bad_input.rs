//! Bad input gets a clear message and changes nothing: malformed specs, bad database URLs,
//! a schema newer than the binary, and writes through `popsynth query`. Also: a corrupt
//! checkpoint falls back to the previous one, recorded in the job's history.

use std::path::Path;
use std::time::Duration;

use e2e::*;

fn fails_with(cmd: &mut std::process::Command, needles: &[&str]) -> String {
    let o = run(cmd);
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(
        !o.status.success(),
        "{cmd:?} should fail; stdout: {}",
        String::from_utf8_lossy(&o.stdout)
    );
    for n in needles {
        assert!(
            err.contains(n),
            "{cmd:?}: message should mention {n:?}:\n{err}"
        );
    }
    err
}

fn populated(dir: &Path) -> String {
    let db = format!("sqlite:{}", dir.join("pop.db").display());
    let spec = write_population(dir, "good", &[small_scene(1), small_scene(2)]);
    ok(popsynth().arg("submit").arg(&spec).args(["--db", &db]));
    db
}

#[test]
fn malformed_specs_are_refused_and_change_nothing() {
    let _g = shared();
    let dir = scratch("badspec");
    let db = populated(&dir);
    let before = table_counts(&db);
    let good_scene = small_scene(3);
    std::fs::write(dir.join("ok.toml"), &good_scene).unwrap();
    std::fs::write(
        dir.join("neg.toml"),
        good_scene.replacen("mass = 3.0e-6", "mass = -3.0e-6", 1),
    )
    .unwrap();
    std::fs::write(
        dir.join("typo.toml"),
        good_scene.replacen("radius = 0.005", "radius = 0.005\nradiuss = 1", 1),
    )
    .unwrap();
    let cases: &[(&str, &[&str])] = &[
        (
            "name = \"bad\"\nscenes = [\"ok.toml\"]\ncolour = 1\n",
            &["colour"],
        ),
        ("name = 7\nscenes = [\"ok.toml\"]\n", &["name"]),
        ("name = \"bad\"\nscenes = \"ok.toml\"\n", &["scenes"]),
        (
            "name = \"bad\"\nscenes = [\"ok.toml\"]\nmax_attempts = 0\n",
            &["max_attempts", "0", "1 ..= 100"],
        ),
        (
            "name = \"bad\"\nscenes = [\"ok.toml\", \"neg.toml\"]\n",
            &["neg.toml", "mass"],
        ),
        (
            "name = \"bad\"\nscenes = [\"typo.toml\"]\n",
            &["typo.toml", "radiuss"],
        ),
        (
            "name = \"bad\"\nscenes = [\"missing-*.toml\"]\n",
            &["missing-*.toml", "matches no file"],
        ),
        (
            "name = \"bad\"\nn_systems = 2\nseed = 1\n[sph]\nmode = \"resolve\"\ngamma_min = 2.0\n",
            &["sph.gamma_min", "2", "[0, 1]"],
        ),
        (
            "name = \"bad\"\nn_systems = 2\nseed = 1\n[sph]\nmode = \"sometimes\"\n",
            &["sometimes", "off", "record", "resolve"],
        ),
        (
            "name = \"good\"\nscenes = [\"ok.toml\"]\n",
            &["already exists with a different spec"],
        ),
    ];
    for (i, (text, needles)) in cases.iter().enumerate() {
        let spec = dir.join(format!("bad{i}.toml"));
        std::fs::write(&spec, text).unwrap();
        fails_with(
            popsynth().arg("submit").arg(&spec).args(["--db", &db]),
            needles,
        );
        // A fresh database is not even created.
        let fresh = dir.join(format!("fresh{i}.db"));
        if i + 1 < cases.len() {
            fails_with(
                popsynth()
                    .arg("submit")
                    .arg(&spec)
                    .arg("--db")
                    .arg(format!("sqlite:{}", fresh.display())),
                needles,
            );
            assert!(!fresh.exists(), "case {i} created {}", fresh.display());
        }
    }
    assert_eq!(table_counts(&db), before);
    // Resubmitting the same spec is a no-op.
    let out = ok(popsynth()
        .arg("submit")
        .arg(dir.join("spec.toml"))
        .args(["--db", &db]));
    assert!(out.contains("nothing changed"), "{out}");
    assert_eq!(table_counts(&db), before);
}

#[test]
fn bad_database_urls_are_refused() {
    let _g = shared();
    let dir = scratch("badurl");
    let spec = write_population(&dir, "u", &[small_scene(0)]);
    for (url, submit_msg, worker_msg) in [
        ("mysql://localhost/pop", "unknown scheme", "unknown scheme"),
        ("pop.db", "unknown scheme", "unknown scheme"),
        ("sqlite:", "no file path", "no file path"),
        (
            "sqlite:/nonexistent-popsynth-dir/pop.db",
            "cannot open database",
            "does not exist",
        ),
    ] {
        fails_with(
            popsynth().arg("submit").arg(&spec).args(["--db", url]),
            &["bad database URL", submit_msg]
                .into_iter()
                .filter(|m| !(url.contains("nonexistent") && *m == "bad database URL"))
                .collect::<Vec<_>>(),
        );
        fails_with(
            worker_cmd().args(["--db", url, "--idle-exit", "1s"]),
            &[worker_msg],
        );
    }
    assert!(!Path::new("/nonexistent-popsynth-dir").exists());
    // A worker pointed at a missing SQLite file does not create it.
    let missing = dir.join("missing.db");
    fails_with(
        worker_cmd()
            .arg("--db")
            .arg(format!("sqlite:{}", missing.display())),
        &["does not exist"],
    );
    assert!(!missing.exists());
    // PostgreSQL: unreachable port, clear message.
    let e = run(popsynth().args(["status", "--db", "postgres://nobody@127.0.0.1:1/none"]));
    assert!(!e.status.success());
    assert!(String::from_utf8_lossy(&e.stderr).contains("cannot open database"));
}

#[test]
fn newer_schema_is_refused_by_every_binary() {
    let _g = shared();
    let dir = scratch("newer");
    let db = populated(&dir);
    let before = table_counts(&db);
    exec(&db, "INSERT INTO schema_migrations (version, name, applied_at) VALUES (99, 'from the future', 0)");
    let msg = ["schema version 99 is newer than this binary"];
    fails_with(worker_cmd().args(["--db", &db, "--idle-exit", "1s"]), &msg);
    fails_with(
        popsynth()
            .arg("submit")
            .arg(dir.join("spec.toml"))
            .args(["--db", &db]),
        &msg,
    );
    fails_with(popsynth().args(["status", "--db", &db]), &msg);
    fails_with(popsynth().args(["query", "SELECT 1", "--db", &db]), &msg);
    fails_with(popsynth().args(["requeue", "--db", &db]), &msg);
    fails_with(popsynth().args(["scene", "export", "1", "--db", &db]), &msg);
    exec(&db, "DELETE FROM schema_migrations WHERE version = 99");
    assert_eq!(table_counts(&db), before);
}

fn query_refusals(db: &str, dir: &Path) {
    let before = table_counts(db);
    let vac = dir.join("copy.db");
    let attached = dir.join("attached.db");
    let cases = [
        format!("VACUUM INTO '{}'", vac.display()),
        format!("ATTACH DATABASE '{}' AS x", attached.display()),
        format!(
            "ATTACH '{}' AS x; INSERT INTO x.t VALUES (1)",
            attached.display()
        ),
        "INSERT INTO populations (name, spec, spec_hash, seed, created_at) VALUES ('x','','',0,0)"
            .into(),
        "SELECT 1; DELETE FROM jobs".into(),
        "WITH d AS (DELETE FROM jobs RETURNING id) SELECT * FROM d".into(),
        "UPDATE jobs SET state = 'done'".into(),
        "DROP TABLE jobs".into(),
        "PRAGMA journal_mode = DELETE".into(),
        "SELECT * FROM jobs FOR UPDATE".into(),
    ];
    for sql in &cases {
        fails_with(popsynth().args(["query", sql, "--db", db]), &["refused"]);
    }
    assert!(!vac.exists() && !attached.exists(), "no file created");
    assert_eq!(table_counts(db), before);
    // And reads work, in every format, columns in order.
    let out = ok(popsynth().args([
        "query",
        "SELECT idx, kind FROM systems ORDER BY idx",
        "--db",
        db,
        "--json",
    ]));
    assert_eq!(
        out.trim(),
        r#"[{"idx":0,"kind":"nbody"},{"idx":1,"kind":"nbody"}]"#
    );
    let out = ok(popsynth().args([
        "query",
        "SELECT idx, kind FROM systems ORDER BY idx",
        "--db",
        db,
        "--csv",
    ]));
    assert_eq!(out, "idx,kind\n0,nbody\n1,nbody\n");
    let out = ok(popsynth().args(["query", "SELECT COUNT(*) AS n FROM jobs", "--db", db]));
    assert!(out.contains("(1 rows)") && out.contains('2'), "{out}");
    // A statement that opens with a comment line is SQL, not a command-line flag.
    let out = ok(popsynth().args([
        "query",
        "-- systems per kind\nSELECT kind, COUNT(*) AS n FROM systems GROUP BY kind",
        "--db",
        db,
        "--csv",
    ]));
    assert_eq!(out, "kind,n\nnbody,2\n");
}

#[test]
fn query_refuses_writes_sqlite() {
    let _g = shared();
    let dir = scratch("q-sqlite");
    let db = populated(&dir);
    query_refusals(&db, &dir);
    // No database file is created by a query against a missing one.
    let missing = dir.join("nope.db");
    fails_with(
        popsynth()
            .args(["query", "SELECT 1", "--db"])
            .arg(format!("sqlite:{}", missing.display())),
        &["does not exist"],
    );
    assert!(!missing.exists());
}

#[test]
fn query_refuses_writes_postgres() {
    let _g = shared();
    let dir = scratch("q-pg");
    let db = pg_database("query");
    let spec = write_population(&dir, "good", &[small_scene(1), small_scene(2)]);
    ok(popsynth().arg("submit").arg(&spec).args(["--db", &db]));
    query_refusals(&db, &dir);
    // The statement timeout applies.
    fails_with(
        popsynth().args([
            "query",
            "SELECT pg_sleep(5)",
            "--db",
            &db,
            "--timeout",
            "0.5",
        ]),
        &["statement timeout"],
    );
}

#[test]
fn corrupt_checkpoint_falls_back_to_the_previous_one() {
    let _g = serial();
    let dir = scratch("corrupt");
    let db = format!("sqlite:{}", dir.join("pop.db").display());
    let t_end = sized_t_end(&dir, 3.0);
    let spec = write_population(&dir, "c", &[outer_solar_system(t_end)]);
    ok(popsynth().arg("submit").arg(&spec).args(["--db", &db]));
    let reference = reference_result(&dir.join("scenes/s0000.toml"));
    let mut a = Worker::spawn(
        &dir,
        &db,
        &["--checkpoint-every", "200ms", "--idle-exit", "1s"],
    );
    wait_for("two checkpoints", Duration::from_secs(30), || {
        (scalar(&db, "SELECT COUNT(*) AS n FROM checkpoints") >= 2).then_some(())
    });
    a.signal("TERM");
    assert_eq!(a.wait_timeout(Duration::from_secs(5)).unwrap(), Some(0));
    let newest = scalar(&db, "SELECT MAX(seq) AS n FROM checkpoints");
    assert_eq!(
        exec(
            &db,
            &format!("UPDATE checkpoints SET bytes = X'7B7D' WHERE seq = {newest}")
        ),
        1
    );
    let mut b = Worker::spawn(
        &dir,
        &db,
        &["--checkpoint-every", "60s", "--idle-exit", "1s"],
    );
    assert_eq!(b.wait_timeout(Duration::from_secs(90)).unwrap(), Some(0));
    let rows = query(&db, "SELECT event, detail FROM job_events WHERE event IN ('checkpoint_corrupt', 'resumed') ORDER BY id");
    assert_eq!(rows.len(), 2, "{rows:?}");
    assert_eq!(rows[0]["event"], "checkpoint_corrupt");
    assert!(rows[0]["detail"]
        .as_str()
        .unwrap()
        .contains("checksum mismatch"));
    assert!(
        rows[1]["detail"]
            .as_str()
            .unwrap()
            .contains(&format!("seq={}", newest - 1)),
        "{rows:?}"
    );
    let stored = query(&db, "SELECT result FROM systems")[0]["result"]
        .as_str()
        .unwrap()
        .to_string();
    assert_eq!(stored, reference);
}
