//! Job-system benchmarks (`popsynth bench jobs`): claim + complete overhead per job on
//! SQLite and PostgreSQL against the number of concurrent claimers, `submit` time against
//! population size (target: 100 000 systems in < 10 s on SQLite), and `status` time against
//! database size (target: < 1 s at 1e6 jobs). CSV + PNG into the output directory.
//!
//! PostgreSQL runs when `POPSYNTH_PG_URL` names a server (no database part; a scratch
//! database is created and dropped), as tests/services.sh exports it.

use std::path::Path;
use std::time::Instant;

use anyhow::{Context, Result};
use jobs::{BodyRow, Completion, OpenMode, Store};
use sqlx::AssertSqlSafe;

use crate::submit_spec;
use crate::BenchOptions;
use plot::{self, Scale, Series};

/// A small two-body scene as an inline `[[scene]]` table, varied by `i`.
fn inline_scene(i: usize) -> String {
    let phase = i as f64 * 1e-4;
    let (s, c) = phase.sin_cos();
    format!(
        "[[scene]]\nkind = \"nbody\"\nt_end = 1.0\n[scene.star]\nmass = 1.0\nradius = 0.005\n\
         [[scene.body]]\nname = \"b\"\nmass = 3.0e-6\nradius = 4.26e-5\nx = [{:?}, {:?}, 0.0]\nv = [{:?}, {:?}, 0.0]\n",
        c,
        s,
        -std::f64::consts::TAU * s,
        std::f64::consts::TAU * c
    )
}

struct Db {
    url: String,
    backend: &'static str,
    drop: Option<(String, String)>,
    dir: Option<std::path::PathBuf>,
}

impl Db {
    async fn sqlite(tag: &str) -> Result<Db> {
        let dir = std::env::temp_dir().join(format!("popsynth-bench-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir)?;
        Ok(Db {
            url: format!("sqlite:{}", dir.join("bench.db").display()),
            backend: "sqlite",
            drop: None,
            dir: Some(dir),
        })
    }

    async fn postgres(server: &str, tag: &str) -> Result<Db> {
        sqlx::any::install_default_drivers();
        let name = format!("popsynth_bench_{tag}_{}", std::process::id());
        let admin = format!("{server}/postgres");
        let mut c = <sqlx::AnyConnection as sqlx::Connection>::connect(&admin)
            .await
            .with_context(|| format!("connecting to {admin}"))?;
        sqlx::query(AssertSqlSafe(format!("DROP DATABASE IF EXISTS {name}")))
            .execute(&mut c)
            .await?;
        sqlx::query(AssertSqlSafe(format!("CREATE DATABASE {name}")))
            .execute(&mut c)
            .await?;
        Ok(Db {
            url: format!("{server}/{name}"),
            backend: "postgres",
            drop: Some((admin, name)),
            dir: None,
        })
    }

    async fn cleanup(self) -> Result<()> {
        if let Some((admin, name)) = self.drop {
            let mut c = <sqlx::AnyConnection as sqlx::Connection>::connect(&admin).await?;
            sqlx::query(AssertSqlSafe(format!(
                "DROP DATABASE IF EXISTS {name} WITH (FORCE)"
            )))
            .execute(&mut c)
            .await?;
        }
        if let Some(d) = self.dir {
            let _ = std::fs::remove_dir_all(d);
        }
        Ok(())
    }
}

async fn dbs(tag: &str) -> Result<Vec<Db>> {
    let mut v = vec![Db::sqlite(tag).await?];
    match std::env::var("POPSYNTH_PG_URL") {
        Ok(server) => v.push(Db::postgres(&server, tag).await?),
        Err(_) => {
            eprintln!("POPSYNTH_PG_URL not set: PostgreSQL skipped (source tests/services.sh)")
        }
    }
    Ok(v)
}

/// Claim + complete `n` jobs with `conc` concurrent claimers; returns seconds per job.
async fn claim_complete(db: &Db, n: usize, conc: usize) -> Result<f64> {
    let spec: String = format!(
        "name = \"overhead\"\n{}",
        (0..n).map(inline_scene).collect::<String>()
    );
    let r = submit_spec::resolve_text(&spec, Path::new("."))?;
    let store = Store::open(&db.url, OpenMode::Create, conc as u32 + 1).await?;
    store.submit(&r.population, &r.systems).await?;
    let start = Instant::now();
    let mut tasks = Vec::new();
    for w in 0..conc {
        let store = store.clone();
        tasks.push(tokio::spawn(async move {
            let c = Completion {
                result: "{\"t\":1.0}".into(),
                summary: "{}".into(),
                bodies: vec![BodyRow {
                    name: "b".into(),
                    ..Default::default()
                }],
                events: vec![],
                code_version: "bench".into(),
                host: "bench".into(),
                worker_id: format!("w{w}"),
                wall_seconds: 0.0,
                cpu_seconds: 0.0,
                outputs: vec![],
                formation: None,
            };
            let mut k = 0u64;
            loop {
                let lease = format!("w{w}-{k}");
                k += 1;
                match store.claim(&format!("w{w}"), &lease, 60_000, &[]).await {
                    Ok(Some(cl)) => store.complete(&cl.lease, &c).await?,
                    Ok(None) => return Ok::<_, jobs::StoreError>(()),
                    // Busy under contention: the worker's backoff would retry; so do we.
                    Err(e) if e.is_transient() => continue,
                    Err(e) => return Err(e),
                }
            }
        }));
    }
    for t in tasks {
        t.await??;
    }
    let per_job = start.elapsed().as_secs_f64() / n as f64;
    store.close().await;
    Ok(per_job)
}

/// Time `resolve` (parse + validate + canonicalise) and the one-transaction insert.
async fn submit_time(db: &Db, n: usize) -> Result<(f64, f64)> {
    let spec: String = format!(
        "name = \"submit\"\n{}",
        (0..n).map(inline_scene).collect::<String>()
    );
    let t0 = Instant::now();
    let r = submit_spec::resolve_text(&spec, Path::new("."))?;
    let t_resolve = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let store = Store::open(&db.url, OpenMode::Create, 1).await?;
    store.submit(&r.population, &r.systems).await?;
    let t_insert = t1.elapsed().as_secs_f64();
    store.close().await;
    Ok((t_resolve, t_insert))
}

/// Fill a database with `n` jobs in mixed states (bulk SQL, not the benchmark itself), then
/// time `status` for all jobs and for one population (best of 3).
async fn status_time(db: &Db, n: usize) -> Result<(f64, f64)> {
    let store = Store::open(&db.url, OpenMode::Create, 1).await?;
    let pool = store.pool();
    sqlx::query("INSERT INTO populations (name, spec, spec_hash, seed, created_at) VALUES ('big', '', '', 0, 0)")
        .execute(pool)
        .await?;
    let gen = format!(
        "WITH RECURSIVE g(i) AS (SELECT 1 UNION ALL SELECT i + 1 FROM g WHERE i < {n}) \
         INSERT INTO systems (population_id, idx, kind, scene, initial) \
         SELECT 1, i, 'nbody', '', '{{}}' FROM g"
    );
    sqlx::query(AssertSqlSafe(gen)).execute(pool).await?;
    sqlx::query(
        "INSERT INTO jobs (kind, population_id, system_id, state, attempts, finished_at, created_at) \
         SELECT 'nbody', 1, id, \
           CASE WHEN idx % 10 < 6 THEN 'done' WHEN idx % 10 < 8 THEN 'queued' \
                WHEN idx % 10 = 8 THEN 'running' ELSE 'failed' END, 1, \
           CASE WHEN idx % 10 < 6 THEN 1000 * idx ELSE NULL END, 0 FROM systems",
    )
    .execute(pool)
    .await?;
    sqlx::query("ANALYZE").execute(pool).await?;
    let mut best = (f64::INFINITY, f64::INFINITY);
    for _ in 0..3 {
        let t = Instant::now();
        let r = store.status(None).await?;
        best.0 = best.0.min(t.elapsed().as_secs_f64());
        anyhow::ensure!(r.total() == n as i64, "status counted {} of {n}", r.total());
        let t = Instant::now();
        store.status(Some("big")).await?;
        best.1 = best.1.min(t.elapsed().as_secs_f64());
    }
    store.close().await;
    Ok(best)
}

/// `popsynth bench jobs`.
pub fn run(opts: &BenchOptions) -> Result<()> {
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()?;
    rt.block_on(run_async(opts))
}

async fn run_async(opts: &BenchOptions) -> Result<()> {
    let out = &opts.out;
    // 1. Claim + complete overhead.
    let n = if opts.quick { 300 } else { 2000 };
    let mut rows = Vec::new();
    let mut series = Vec::new();
    for conc in [1usize, 2, 4, 8] {
        for db in dbs(&format!("oh{conc}")).await? {
            let per = claim_complete(&db, n, conc).await?;
            eprintln!(
                "claim+complete {:<8} concurrency {conc}: {:.3} ms/job",
                db.backend,
                per * 1e3
            );
            rows.push(vec![
                db.backend.to_string(),
                conc.to_string(),
                n.to_string(),
                format!("{:e}", per),
            ]);
            let name = db.backend.to_string();
            match series.iter_mut().find(|s: &&mut Series| s.name == name) {
                Some(s) => s.points.push((conc as f64, per * 1e3)),
                None => series.push(Series {
                    name,
                    points: vec![(conc as f64, per * 1e3)],
                }),
            }
            db.cleanup().await?;
        }
    }
    plot::write_csv(
        &out.join("jobs-overhead.csv"),
        &["backend", "claimers", "jobs", "seconds_per_job"],
        &rows,
    )?;
    plot::line_plot(
        &out.join("jobs-overhead.png"),
        "claim + complete overhead per job",
        "concurrent claimers",
        "wall time per job [ms]",
        (Scale::Linear, Scale::Log),
        &series,
    )?;
    // 2. Submit.
    let sizes: &[usize] = if opts.quick {
        &[1000, 10_000]
    } else {
        &[1000, 10_000, 100_000]
    };
    let mut rows = Vec::new();
    let mut series: Vec<Series> = Vec::new();
    for &m in sizes {
        for db in dbs(&format!("sub{m}")).await? {
            let (tr, ti) = submit_time(&db, m).await?;
            eprintln!(
                "submit {:<8} {m:>7} systems: resolve {tr:.2} s + insert {ti:.2} s = {:.2} s",
                db.backend,
                tr + ti
            );
            rows.push(vec![
                db.backend.to_string(),
                m.to_string(),
                format!("{tr:e}"),
                format!("{ti:e}"),
                format!("{:e}", tr + ti),
            ]);
            let name = format!("{} total", db.backend);
            match series.iter_mut().find(|s| s.name == name) {
                Some(s) => s.points.push((m as f64, tr + ti)),
                None => series.push(Series {
                    name,
                    points: vec![(m as f64, tr + ti)],
                }),
            }
            db.cleanup().await?;
        }
    }
    plot::write_csv(
        &out.join("jobs-submit.csv"),
        &[
            "backend",
            "systems",
            "resolve_seconds",
            "insert_seconds",
            "total_seconds",
        ],
        &rows,
    )?;
    plot::line_plot(
        &out.join("jobs-submit.png"),
        "popsynth submit (one transaction)",
        "systems",
        "wall time [s]",
        (Scale::Log, Scale::Log),
        &series,
    )?;
    // 3. Status.
    let sizes: &[usize] = if opts.quick {
        &[10_000, 100_000]
    } else {
        &[10_000, 100_000, 1_000_000]
    };
    let mut rows = Vec::new();
    let mut series: Vec<Series> = Vec::new();
    for &m in sizes {
        for db in dbs(&format!("st{m}")).await? {
            let (all, pop) = status_time(&db, m).await?;
            eprintln!(
                "status {:<8} {m:>8} jobs: all {:.1} ms, one population {:.1} ms",
                db.backend,
                all * 1e3,
                pop * 1e3
            );
            rows.push(vec![
                db.backend.to_string(),
                m.to_string(),
                format!("{all:e}"),
                format!("{pop:e}"),
            ]);
            for (label, v) in [("all", all), ("population", pop)] {
                let name = format!("{} {label}", db.backend);
                match series.iter_mut().find(|s| s.name == name) {
                    Some(s) => s.points.push((m as f64, v)),
                    None => series.push(Series {
                        name,
                        points: vec![(m as f64, v)],
                    }),
                }
            }
            db.cleanup().await?;
        }
    }
    plot::write_csv(
        &out.join("jobs-status.csv"),
        &[
            "backend",
            "jobs",
            "status_all_seconds",
            "status_population_seconds",
        ],
        &rows,
    )?;
    plot::line_plot(
        &out.join("jobs-status.png"),
        "popsynth status",
        "jobs in database",
        "wall time [s]",
        (Scale::Log, Scale::Log),
        &series,
    )?;
    eprintln!(
        "wrote {}/jobs-{{overhead,submit,status}}.{{csv,png}}",
        out.display()
    );
    Ok(())
}
