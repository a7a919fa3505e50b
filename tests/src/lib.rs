//! Helpers for popsynth's end-to-end tests: real `popsynth` / `popsynth-worker` processes,
//! real SQLite files and a real PostgreSQL server (tests/services.sh), real signals.
//!
//! Binaries come from the target profile directory these tests were built into (a
//! `cargo test --workspace` builds them there), or from `POPSYNTH_BIN_DIR` when it is set.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::{Duration, Instant};

use serde_json::Value;

static COUNTER: AtomicU32 = AtomicU32::new(0);

static SERIAL: std::sync::RwLock<()> = std::sync::RwLock::new(());

/// Hold the end-to-end binary alone: for tests that time signals, leases or checkpoints, stop
/// the PostgreSQL server, use the Slurm node, or need both cores (CI has 2).
pub fn serial() -> std::sync::RwLockWriteGuard<'static, ()> {
    SERIAL.write().unwrap_or_else(|e| e.into_inner())
}

/// Run beside other `shared` tests (never beside a `serial` one): for tests whose assertions
/// hold whatever the load, so a second test can use the time this one waits on processes.
pub fn shared() -> std::sync::RwLockReadGuard<'static, ()> {
    SERIAL.read().unwrap_or_else(|e| e.into_inner())
}

/// Directory holding `popsynth` and `popsynth-worker`: `POPSYNTH_BIN_DIR`, else the target
/// profile directory this test binary was built into (`target/<profile>/deps/..`).
pub fn bin_dir() -> PathBuf {
    let d = match std::env::var("POPSYNTH_BIN_DIR") {
        Ok(d) => PathBuf::from(d),
        Err(_) => std::env::current_exe()
            .ok()
            .and_then(|e| e.parent().and_then(Path::parent).map(Path::to_path_buf))
            .expect("test executable location"),
    };
    assert!(
        d.join("popsynth").exists() && d.join("popsynth-worker").exists(),
        "popsynth and popsynth-worker not found in {}: build them (cargo build -p coordinator -p worker) \
         and set POPSYNTH_BIN_DIR",
        d.display()
    );
    d
}

pub fn popsynth() -> Command {
    Command::new(bin_dir().join("popsynth"))
}

pub fn worker_cmd() -> Command {
    Command::new(bin_dir().join("popsynth-worker"))
}

/// A fresh scratch directory.
pub fn scratch(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!(
        "popsynth-e2e-{tag}-{}-{}",
        std::process::id(),
        COUNTER.fetch_add(1, Ordering::SeqCst)
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A fresh empty PostgreSQL database URL, from `POPSYNTH_PG_URL` (server URL, no database).
pub fn pg_database(tag: &str) -> String {
    let server = std::env::var("POPSYNTH_PG_URL").expect(
        "POPSYNTH_PG_URL must be set (source tests/services.sh, which starts PostgreSQL 15)",
    );
    let name = format!(
        "e2e_{tag}_{}_{}",
        std::process::id(),
        COUNTER.fetch_add(1, Ordering::SeqCst)
    );
    let out = Command::new("psql")
        .arg(format!("{server}/postgres"))
        .args([
            "-v",
            "ON_ERROR_STOP=1",
            "-qc",
            &format!("CREATE DATABASE {name}"),
        ])
        .output()
        .expect("psql");
    assert!(
        out.status.success(),
        "CREATE DATABASE failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    format!("{server}/{name}")
}

/// Run a command to completion, capturing output.
pub fn run(cmd: &mut Command) -> Output {
    cmd.stdin(Stdio::null()).output().expect("spawn")
}

/// Run and require success; returns stdout.
pub fn ok(cmd: &mut Command) -> String {
    let o = run(cmd);
    assert!(
        o.status.success(),
        "{:?} failed ({}):\nstdout: {}\nstderr: {}",
        cmd,
        o.status,
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).unwrap()
}

/// `popsynth query SQL --json` → rows.
pub fn query(db: &str, sql: &str) -> Vec<Value> {
    let out = ok(popsynth().args(["query", sql, "--db", db, "--json"]));
    match serde_json::from_str(out.trim()).expect("query JSON") {
        Value::Array(a) => a,
        other => panic!("not an array: {other}"),
    }
}

/// First column of the first row as i64.
pub fn scalar(db: &str, sql: &str) -> i64 {
    let rows = query(db, sql);
    let row = rows.first().and_then(Value::as_object).expect("one row");
    row.values()
        .next()
        .and_then(Value::as_i64)
        .expect("integer")
}

/// Outer Solar System scene (the shipped one) with a given end time, yr.
pub fn outer_solar_system(t_end: f64) -> String {
    let text = include_str!("../scenes/outer-solar-system.toml");
    let mut out = String::new();
    for line in text.lines() {
        if line.starts_with("t_end") {
            out.push_str(&format!("t_end = {t_end:?}\n"));
        } else {
            out.push_str(line);
            out.push('\n');
        }
    }
    out
}

/// A small real two-planet scene, varied by `i` (initial phase and end time).
pub fn small_scene(i: usize) -> String {
    let phase = i as f64 * 0.01;
    let (s, c) = phase.sin_cos();
    let r = 1.0 + 0.001 * i as f64;
    let v = 2.0 * std::f64::consts::PI / r.sqrt();
    format!(
        "kind = \"nbody\"\nt_end = {t:?}\n[nbody]\nintegrator = \"ias15\"\n[star]\nmass = 1.0\nradius = 0.005\n\n\
         [[body]]\nname = \"p{i}a\"\nmass = 3.0e-6\nradius = 4.26e-5\nx = [{x:?}, {y:?}, 0.0]\nv = [{vx:?}, {vy:?}, 0.0]\n\n\
         [[body]]\nname = \"p{i}b\"\nmass = 1.0e-3\nradius = 4.7e-4\nx = [-5.2, 0.0, 0.0]\nv = [0.0, {vj:?}, 0.0]\n",
        t = 2.0 + (i % 5) as f64,
        x = r * c,
        y = r * s,
        vx = -v * s,
        vy = v * c,
        vj = -2.0 * std::f64::consts::PI / 5.2f64.sqrt(),
    )
}

/// Write scenes into `dir/scenes/` and a spec listing them; returns the spec path.
pub fn write_population(dir: &Path, name: &str, scenes: &[String]) -> PathBuf {
    let sd = dir.join("scenes");
    std::fs::create_dir_all(&sd).unwrap();
    for (i, s) in scenes.iter().enumerate() {
        std::fs::write(sd.join(format!("s{i:04}.toml")), s).unwrap();
    }
    let spec = dir.join("spec.toml");
    std::fs::write(
        &spec,
        format!("name = {name:?}\nscenes = [\"scenes/*.toml\"]\n"),
    )
    .unwrap();
    spec
}

/// The stored result the reference way: `scene run --json` without `wall_seconds` and the
/// `NAME_file` paths of the files it wrote locally.
pub fn reference_result(scene_file: &Path) -> String {
    let out = ok(popsynth()
        .args(["scene", "run"])
        .arg(scene_file)
        .arg("--json"));
    let mut v: Value = serde_json::from_str(out.trim()).unwrap();
    let obj = v.as_object_mut().unwrap();
    obj.remove("wall_seconds").expect("wall_seconds present");
    obj.retain(|k, _| !k.ends_with("_file"));
    serde_json::to_string(&v).unwrap()
}

/// Wall seconds of `scene run` for a scene text (to size long-running test jobs).
pub fn wall_seconds(dir: &Path, scene: &str) -> f64 {
    let f = dir.join("calibrate.toml");
    std::fs::write(&f, scene).unwrap();
    let out = ok(popsynth().args(["scene", "run"]).arg(&f).arg("--json"));
    let v: Value = serde_json::from_str(out.trim()).unwrap();
    v["wall_seconds"].as_f64().unwrap()
}

/// Outer Solar System end time (yr) that takes about `target` s to run here.
pub fn sized_t_end(dir: &Path, target: f64) -> f64 {
    let t0 = 500.0;
    let w = wall_seconds(dir, &outer_solar_system(t0)).max(1e-3);
    (t0 * target / w).clamp(500.0, 2.0e6).round()
}

/// A spawned worker with its stderr captured to a file.
pub struct Worker {
    pub child: Child,
    pub log: PathBuf,
}

impl Worker {
    pub fn spawn(dir: &Path, db: &str, args: &[&str]) -> Worker {
        let log = dir.join(format!(
            "worker-{}.log",
            COUNTER.fetch_add(1, Ordering::SeqCst)
        ));
        let f = std::fs::File::create(&log).unwrap();
        let child = worker_cmd()
            .args(["--db", db])
            .args(args)
            .env("RUST_LOG", "info,sqlx=warn")
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(f)
            .spawn()
            .expect("spawn worker");
        Worker { child, log }
    }

    pub fn pid(&self) -> u32 {
        self.child.id()
    }

    pub fn signal(&self, sig: &str) {
        let s = Command::new("kill")
            .args([&format!("-{sig}"), &self.pid().to_string()])
            .status()
            .unwrap();
        assert!(s.success(), "kill -{sig}");
    }

    /// Wait for exit up to `timeout`; returns the exit status code (None if killed by signal).
    pub fn wait_timeout(&mut self, timeout: Duration) -> Option<Option<i32>> {
        let start = Instant::now();
        loop {
            if let Some(st) = self.child.try_wait().unwrap() {
                return Some(st.code());
            }
            if start.elapsed() > timeout {
                return None;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    pub fn log_text(&self) -> String {
        std::fs::read_to_string(&self.log).unwrap_or_default()
    }
}

impl Drop for Worker {
    fn drop(&mut self) {
        if self.child.try_wait().ok().flatten().is_none() {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}

/// The rows of each of `sqls`, as JSON text comparable across databases and back-ends: row
/// ids (`system_id`) removed, and every number as a double (PostgreSQL's JSON prints an
/// integral double as 200, SQLite as 200.0).
pub fn comparable_rows(db: &str, sqls: &[&str]) -> Vec<String> {
    let mut out = Vec::new();
    for sql in sqls {
        for mut row in query(db, sql) {
            if let Some(o) = row.as_object_mut() {
                o.remove("system_id");
                for v in o.values_mut() {
                    if let Some(x) = v.as_f64() {
                        *v = serde_json::json!(x);
                    }
                }
            }
            out.push(row.to_string());
        }
    }
    out
}

/// Poll `f` every 50 ms until it returns Some, or panic after `timeout`.
pub fn wait_for<T>(what: &str, timeout: Duration, mut f: impl FnMut() -> Option<T>) -> T {
    let start = Instant::now();
    loop {
        if let Some(v) = f() {
            return v;
        }
        assert!(
            start.elapsed() < timeout,
            "timed out after {timeout:?} waiting for {what}"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// Execute one write statement directly (test set-up only: corrupting rows, faking a newer
/// schema), bypassing popsynth's read-only query path.
pub fn exec(db: &str, sql: &str) -> u64 {
    let rt = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .unwrap();
    rt.block_on(async {
        sqlx::any::install_default_drivers();
        let mut c = <sqlx::AnyConnection as sqlx::Connection>::connect(db)
            .await
            .expect("connect");
        sqlx::query(sqlx::AssertSqlSafe(sql.to_string()))
            .execute(&mut c)
            .await
            .expect("exec")
            .rows_affected()
    })
}

/// Row counts of every popsynth table, to prove that refused input changed nothing.
pub fn table_counts(db: &str) -> Vec<(String, i64)> {
    [
        "populations",
        "systems",
        "jobs",
        "checkpoints",
        "job_events",
        "provenance",
        "bodies",
        "events",
        "outputs",
        "planets",
        "collisions",
        "impacts",
        "schema_migrations",
    ]
    .iter()
    .map(|t| {
        (
            t.to_string(),
            scalar(db, &format!("SELECT COUNT(*) AS n FROM {t}")),
        )
    })
    .collect()
}
