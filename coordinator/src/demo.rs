//! `popsynth demo [--out DIR]`: the README's main job. Submits the shipped demo population
//! (`deploy/populations/demo.toml`) to `sqlite:DIR/popsynth.db`, works it with two local
//! `popsynth-worker` processes under a progress bar, then writes the report (plots, CSV,
//! summary) into DIR.
//!
//! Rerunning with the same DIR resumes: the submit is a no-op for the same spec, and the
//! workers continue interrupted jobs from their checkpoints.

use std::fs::OpenOptions;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};
use tokio::signal::unix::{signal, SignalKind};

use anyhow::{bail, Context, Result};
use jobs::{OpenMode, Store};
use model::population::PopulationSpec;
use sqlx::Row;

/// The shipped demo population spec.
pub const DEMO_SPEC: &str = include_str!("../../deploy/populations/demo.toml");

/// Local worker processes (one job each: the demo is sized for 2 cores).
pub const WORKERS: usize = 2;

/// Lease of the demo's workers: short, so that jobs of a killed earlier run are reclaimed
/// soon after a rerun starts (heartbeats run every third of it).
const LEASE: &str = "20s";

/// Worker restarts allowed over one demo (a crashing worker must not loop forever).
const MAX_RESTARTS: usize = 20;

/// Options of `popsynth demo`.
#[derive(Clone, Debug)]
pub struct DemoOptions {
    /// Output directory: database, spec, worker logs, data files, plots and tables.
    pub out: PathBuf,
    /// Override of the spec's `n_systems` (tests).
    pub n_systems: Option<u64>,
    /// Override of the spec's `t_end`, yr (tests).
    pub t_end: Option<f64>,
}

/// The demo spec with the overrides applied (the shipped text, comments included, without).
pub fn spec_text(opts: &DemoOptions) -> Result<String> {
    if opts.n_systems.is_none() && opts.t_end.is_none() {
        return Ok(DEMO_SPEC.to_string());
    }
    let mut t: toml::Table = toml::from_str(DEMO_SPEC).context("parsing the embedded demo spec")?;
    if let Some(n) = opts.n_systems {
        let n = i64::try_from(n).context("--n-systems")?;
        t.insert("n_systems".into(), toml::Value::Integer(n));
    }
    if let Some(te) = opts.t_end {
        t.insert("t_end".into(), toml::Value::Float(te));
    }
    Ok(toml::to_string(&t)?)
}

/// The population spec of a spec text (`max_attempts` is a job setting beside its keys).
fn parse_spec(text: &str) -> Result<PopulationSpec> {
    let mut t: toml::Table = toml::from_str(text).context("parsing the demo spec")?;
    t.remove("max_attempts");
    PopulationSpec::from_toml_str(&toml::to_string(&t)?).context("the demo spec")
}

/// `popsynth-worker` beside the running `popsynth`.
fn worker_exe() -> Result<PathBuf> {
    let me = std::env::current_exe().context("locating the popsynth executable")?;
    let w = me.with_file_name("popsynth-worker");
    if !w.is_file() {
        bail!(
            "popsynth-worker not found at {} (beside popsynth); build it with \
             `cargo build --release -p worker`",
            w.display()
        );
    }
    Ok(w)
}

fn spawn_worker(exe: &Path, db: &str, out: &Path, k: usize) -> Result<Child> {
    let log_path = out.join(format!("worker-{k}.log"));
    let log = OpenOptions::new()
        .create(true)
        .append(true)
        .open(&log_path)
        .with_context(|| format!("opening {}", log_path.display()))?;
    Command::new(exe)
        .args(["--db", db, "--concurrency", "1", "--idle-exit", "2s"])
        .args(["--lease", LEASE, "--checkpoint-every", "30s"])
        .arg("--data-dir")
        .arg(out.join("data"))
        .stdin(Stdio::null())
        .stdout(log.try_clone()?)
        .stderr(log)
        .spawn()
        .with_context(|| format!("starting {}", exe.display()))
}

/// Jobs of population `pid` that a worker could claim now: queued, or running under an
/// expired lease (a worker of an interrupted earlier run).
async fn claimable(store: &Store, pid: i64) -> Result<i64> {
    let now = "CAST((julianday('now') - 2440587.5) * 86400000.0 AS INTEGER)";
    let sql = format!(
        "SELECT COUNT(*) FROM jobs WHERE population_id = $1 AND (state = 'queued' \
         OR (state = 'running' AND lease_expires_at < {now}))"
    );
    Ok(sqlx::query(sqlx::AssertSqlSafe(sql))
        .bind(pid)
        .fetch_one(store.pool())
        .await?
        .try_get(0)?)
}

/// Summed `progress` (0..1 each) of the population's running jobs.
async fn running_progress(store: &Store, pid: i64) -> Result<f64> {
    Ok(sqlx::query(
        "SELECT CAST(COALESCE(SUM(progress), 0) AS DOUBLE PRECISION) FROM jobs \
         WHERE population_id = $1 AND state = 'running'",
    )
    .bind(pid)
    .fetch_one(store.pool())
    .await?
    .try_get(0)?)
}

/// Work the population with local workers until no job is left to run.
async fn work(db: &str, name: &str, out: &Path, exe: &Path) -> Result<()> {
    let store = Store::open(db, OpenMode::ReadOnly, 1).await?;
    let pid = store.population_id(name).await?;
    let bar = indicatif::ProgressBar::new(0);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{elapsed_precise} {bar:40.green/white} {percent:>3}%  {msg}",
        )?
        .progress_chars("=> "),
    );
    let mut workers: Vec<Option<Child>> = (0..WORKERS).map(|_| None).collect();
    // Handled, not left to the default: a demo started in the background inherits SIGINT
    // ignored and would otherwise keep respawning workers after an interrupt.
    let mut interrupt = signal(SignalKind::interrupt())?;
    let mut terminate = signal(SignalKind::terminate())?;
    let mut restarts = 0usize;
    let mut started = 0usize;
    let result = loop {
        let r = store.status(Some(name)).await?;
        let running = running_progress(&store, pid).await?;
        let finished = (r.done + r.failed + r.cancelled) as f64;
        bar.set_length(100 * r.total().max(1) as u64);
        bar.set_position((100.0 * (finished + running)).round() as u64);
        bar.set_message(format!(
            "systems: {} done, {} running, {} queued, {} failed",
            r.done, r.running, r.queued, r.failed
        ));
        if r.queued + r.running + r.waiting == 0 {
            break Ok(());
        }
        let work_left = claimable(&store, pid).await?;
        for (k, slot) in workers.iter_mut().enumerate() {
            if let Some(c) = slot {
                if let Some(status) = c.try_wait()? {
                    if !status.success() {
                        bar.println(format!(
                            "worker {k} exited with {status}; log: {}",
                            out.join(format!("worker-{k}.log")).display()
                        ));
                    }
                    *slot = None;
                }
            }
            if slot.is_none() && work_left > 0 {
                if started >= WORKERS {
                    restarts += 1;
                }
                if restarts > MAX_RESTARTS {
                    break;
                }
                *slot = Some(spawn_worker(exe, db, out, k)?);
                started += 1;
            }
        }
        if restarts > MAX_RESTARTS {
            break Err(anyhow::anyhow!(
                "workers restarted {MAX_RESTARTS} times with jobs left; see {}/worker-*.log",
                out.display()
            ));
        }
        tokio::select! {
            _ = tokio::time::sleep(Duration::from_millis(500)) => {}
            _ = interrupt.recv() => break Err(stop_workers(&mut workers, out)),
            _ = terminate.recv() => break Err(stop_workers(&mut workers, out)),
        }
    };
    bar.finish();
    store.close().await;
    // Idle workers exit by themselves (--idle-exit 2s).
    for c in workers.iter_mut().flatten() {
        c.wait()?;
    }
    result
}

/// Asks every worker to checkpoint, release its job and exit (TERM: a Ctrl-C has already sent
/// them INT, and a second INT would make them exit at once), waits for them, and says how to
/// resume.
fn stop_workers(workers: &mut [Option<Child>], out: &Path) -> anyhow::Error {
    for c in workers.iter_mut().flatten() {
        let _ = Command::new("kill")
            .args(["-TERM", &c.id().to_string()])
            .status();
    }
    for c in workers.iter_mut().flatten() {
        let _ = c.wait();
    }
    anyhow::anyhow!(
        "interrupted: the workers checkpointed and released their jobs; rerun `popsynth demo --out {}` to resume",
        out.display()
    )
}

/// `popsynth demo`.
pub fn run(opts: &DemoOptions) -> Result<()> {
    let text = spec_text(opts)?;
    let spec = parse_spec(&text)?;
    let exe = worker_exe()?;
    std::fs::create_dir_all(&opts.out)
        .with_context(|| format!("creating {}", opts.out.display()))?;
    let out = opts
        .out
        .canonicalize()
        .with_context(|| format!("resolving {}", opts.out.display()))?;
    let spec_path = out.join("demo.toml");
    std::fs::write(&spec_path, &text)
        .with_context(|| format!("writing {}", spec_path.display()))?;
    let db = format!("sqlite:{}", out.join("popsynth.db").display());
    let t0 = Instant::now();
    crate::submit::run(&spec_path, &db)?;
    let rt = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()?;
    rt.block_on(work(&db, &spec.name, &out, &exe))?;
    let worked = t0.elapsed().as_secs_f64();
    let (summary, files) = rt.block_on(crate::report::report(&db, &spec.name, &out))?;
    println!("{}", summary.render());
    println!(
        "{} systems × {} embryos worked by {WORKERS} workers in {worked:.1} s (wall)",
        spec.n_systems, spec.n_embryos
    );
    println!("wrote {} files to {}:", files.len(), out.display());
    for f in &files {
        println!("  {}", f.file_name().unwrap_or_default().to_string_lossy());
    }
    println!(
        "database: {db}  (try: popsynth query --db {db} \"SELECT * FROM planets WHERE fate = 'survived'\")"
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shipped_spec_is_valid_and_overrides_apply() {
        let d = DemoOptions {
            out: PathBuf::from("x"),
            n_systems: None,
            t_end: None,
        };
        let s = parse_spec(&spec_text(&d).unwrap()).unwrap();
        assert_eq!((s.n_systems, s.n_embryos), (20, 10));
        assert!(s.embryos.a_min >= 0.5, "demo embryos start beyond 0.5 AU");
        let d = DemoOptions {
            n_systems: Some(3),
            t_end: Some(500.0),
            ..d
        };
        let s = parse_spec(&spec_text(&d).unwrap()).unwrap();
        assert_eq!((s.n_systems, s.t_end), (3, Some(500.0)));
    }
}
