//! The worker loop: claim, resume, advance in slices, heartbeat, checkpoint, complete.

use std::future::Future;
use std::panic::AssertUnwindSafe;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use anyhow::{anyhow, Context, Result};
use jobs::{
    AfterFailure, CheckpointData, Claim, Completion, Lease, OpenMode, Queued, Store, StoreError,
};
use model::impact::{Resolution, SphMode, SphOutcome};
use model::scene::{RunKind, Scene, SceneRun};

use crate::{Args, Control};
use jobs::sys;

/// Shared by all slots of one worker process.
pub struct Ctx {
    pub store: Store,
    pub args: Args,
    pub control: Arc<Control>,
    pub worker_id: String,
    pub host: String,
    /// Claims made so far (for --max-jobs).
    pub claims: AtomicU64,
    pub lease_counter: AtomicU64,
}

/// Give up on a busy or unreachable database after this long (the job's lease then expires
/// and another worker resumes it from its checkpoint).
const RETRY_BUDGET: Duration = Duration::from_secs(600);

/// Retry `f` with exponential backoff while the error is transient (busy or unreachable DB).
pub async fn retry<T, F, Fut>(what: &str, mut f: F) -> Result<T, StoreError>
where
    F: FnMut() -> Fut,
    Fut: Future<Output = Result<T, StoreError>>,
{
    let start = Instant::now();
    let mut delay = Duration::from_millis(50);
    let mut n = 0u32;
    loop {
        match f().await {
            Ok(v) => return Ok(v),
            Err(e) if e.is_transient() && start.elapsed() < RETRY_BUDGET => {
                n += 1;
                if n == 1 || n.is_multiple_of(10) {
                    tracing::warn!("{what}: {e}; retrying (attempt {n})");
                }
                // Spread retries of many workers: a jitter from the clock's sub-second part.
                let jitter = Duration::from_millis(
                    (std::time::SystemTime::now()
                        .duration_since(std::time::UNIX_EPOCH)
                        .map(|d| d.subsec_nanos())
                        .unwrap_or(0)
                        % 50) as u64,
                );
                tokio::time::sleep(delay + jitter).await;
                delay = (delay * 2).min(Duration::from_secs(5));
            }
            Err(e) => return Err(e),
        }
    }
}

/// Open the store, waiting out a briefly unreachable database.
pub async fn open_with_retry(url: &str, conns: u32, control: &Control) -> Result<Store> {
    let r = retry("open database", || async {
        if control.stop.load(Ordering::SeqCst) {
            return Err(StoreError::NotFound {
                what: "database (stopped while waiting for)",
                id: jobs::store::redact(url),
            });
        }
        Store::open(url, OpenMode::Migrate, conns).await
    })
    .await?;
    Ok(r)
}

/// One job slot: claim and run jobs until told to stop, idle too long, or --max-jobs reached.
pub async fn slot_loop(ctx: Arc<Ctx>, slot: usize) -> Result<()> {
    let mut idle_since = Instant::now();
    loop {
        let c = &ctx.control;
        if c.stop.load(Ordering::SeqCst) || c.exit_after_checkpoint.load(Ordering::SeqCst) {
            return Ok(());
        }
        if let Some(max) = ctx.args.max_jobs {
            if ctx.claims.fetch_add(1, Ordering::SeqCst) >= max {
                return Ok(());
            }
        }
        let lease_id = format!(
            "{}-{}-{:x}",
            ctx.worker_id,
            ctx.lease_counter.fetch_add(1, Ordering::SeqCst),
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map(|d| d.as_nanos())
                .unwrap_or(0)
        );
        let lease_ms = ctx.args.lease.as_millis() as i64;
        let claim = retry("claim", || {
            ctx.store
                .claim(&ctx.worker_id, &lease_id, lease_ms, &ctx.args.kinds)
        })
        .await?;
        match claim {
            None => {
                if ctx.args.max_jobs.is_some() {
                    ctx.claims.fetch_sub(1, Ordering::SeqCst);
                }
                if !ctx.args.idle_exit.is_zero() && idle_since.elapsed() >= ctx.args.idle_exit {
                    tracing::info!(
                        slot,
                        "no claimable job for {:?}; slot exits",
                        ctx.args.idle_exit
                    );
                    return Ok(());
                }
                tokio::select! {
                    _ = tokio::time::sleep(ctx.args.poll) => {}
                    _ = c.wake.notified() => {}
                }
            }
            Some(claim) => {
                tracing::info!(slot, job = claim.lease.job_id, attempt = claim.attempts, kind = %claim.kind, "claimed");
                let job = claim.lease.job_id;
                match run_job(&ctx, claim).await {
                    Ok(outcome) => tracing::info!(slot, job, ?outcome, "job slot finished"),
                    Err(e) => tracing::error!(slot, job, "job abandoned: {e:#}"),
                }
                idle_since = Instant::now();
            }
        }
    }
}

/// How a job ended in this worker.
#[derive(Debug)]
pub enum Outcome {
    Done,
    Released,
    Requeued,
    Failed,
    /// The lease was lost (reclaimed, cancelled): nothing more was written.
    LeaseLost,
    /// Parked in `waiting` on its SPH child (resolve mode).
    Waiting,
}

struct Resume {
    run: SceneRun,
    wall: f64,
    cpu: f64,
}

/// Load the newest good checkpoint (checksum and decode verified); corrupt ones are skipped
/// and recorded in the job's history; none good → the scene's initial state.
async fn resume(ctx: &Ctx, lease: &Lease, scene: &Scene) -> Result<Resume, StoreError> {
    let cps = retry("load checkpoints", || ctx.store.checkpoints(lease.job_id)).await?;
    let had = !cps.is_empty();
    for cp in cps {
        let sum = jobs::checksum::crc32_hex(&cp.bytes);
        let problem = if sum != cp.checksum {
            Some(format!(
                "seq={} checksum mismatch (stored {}, computed {sum})",
                cp.seq, cp.checksum
            ))
        } else {
            match serde_json::from_slice::<SceneRun>(&cp.bytes) {
                Ok(run) => {
                    let msg = format!("from checkpoint seq={} t={}", cp.seq, cp.sim_time);
                    retry("record resume", || {
                        ctx.store.record_event(lease, "resumed", &msg)
                    })
                    .await?;
                    tracing::info!(
                        job = lease.job_id,
                        seq = cp.seq,
                        t = cp.sim_time,
                        "resumed from checkpoint"
                    );
                    return Ok(Resume {
                        run,
                        wall: cp.wall_seconds,
                        cpu: cp.cpu_seconds,
                    });
                }
                Err(e) => Some(format!("seq={} does not decode: {e}", cp.seq)),
            }
        };
        if let Some(p) = problem {
            tracing::warn!(job = lease.job_id, "corrupt checkpoint skipped: {p}");
            retry("record corrupt checkpoint", || {
                ctx.store.record_event(lease, "checkpoint_corrupt", &p)
            })
            .await?;
        }
    }
    if had {
        retry("record restart", || {
            ctx.store
                .record_event(lease, "restart_from_initial", "no good checkpoint left")
        })
        .await?;
    }
    Ok(Resume {
        run: scene.start(),
        wall: 0.0,
        cpu: 0.0,
    })
}

/// Heartbeat task: extends the lease every third of its length until dropped; flags loss.
fn spawn_heartbeat(
    ctx: &Arc<Ctx>,
    lease: Lease,
    progress: Arc<Mutex<f64>>,
    lost: Arc<AtomicBool>,
) -> tokio::task::JoinHandle<()> {
    let ctx = ctx.clone();
    tokio::spawn(async move {
        let every = ctx.args.lease / 3;
        loop {
            tokio::time::sleep(every).await;
            let p = *progress.lock().unwrap();
            match ctx.store.heartbeat(&lease, p).await {
                Ok(()) => {}
                Err(StoreError::LeaseLost { .. }) => {
                    lost.store(true, Ordering::SeqCst);
                    return;
                }
                // Busy or unreachable: try again next beat; the lease has two beats of slack.
                Err(e) => tracing::warn!(job = lease.job_id, "heartbeat failed: {e}"),
            }
        }
    })
}

fn panic_message(p: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        s.to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic payload".into()
    }
}

async fn run_job(ctx: &Arc<Ctx>, claim: Claim) -> Result<Outcome> {
    let lease = claim.lease.clone();
    let scene = match claim.scene.as_deref().map(Scene::from_toml_str) {
        Some(Ok(s)) => s,
        Some(Err(e)) => return fail(ctx, &lease, &format!("invalid scene: {e}")).await,
        None => {
            return fail(
                ctx,
                &lease,
                &format!("job kind {:?} has no scene to run", claim.kind),
            )
            .await
        }
    };
    let Resume {
        run,
        mut wall,
        mut cpu,
    } = match resume(ctx, &lease, &scene).await {
        Ok(r) => r,
        Err(StoreError::LeaseLost { .. }) => return Ok(Outcome::LeaseLost),
        Err(e) => return Err(e.into()),
    };
    let progress = Arc::new(Mutex::new(0.0f64));
    let lost = Arc::new(AtomicBool::new(false));
    let hb = spawn_heartbeat(ctx, lease.clone(), progress.clone(), lost.clone());
    let out = drive(
        ctx,
        &lease,
        claim.system_id,
        run,
        &mut wall,
        &mut cpu,
        &progress,
        &lost,
    )
    .await;
    hb.abort();
    match out {
        Err(e)
            if matches!(
                e.downcast_ref::<StoreError>(),
                Some(StoreError::LeaseLost { .. })
            ) =>
        {
            tracing::warn!(job = lease.job_id, "lease lost; stopping without writing");
            Ok(Outcome::LeaseLost)
        }
        other => other,
    }
}

#[allow(clippy::too_many_arguments)]
async fn drive(
    ctx: &Arc<Ctx>,
    lease: &Lease,
    system_id: Option<i64>,
    mut run: SceneRun,
    wall: &mut f64,
    cpu: &mut f64,
    progress: &Arc<Mutex<f64>>,
    lost: &Arc<AtomicBool>,
) -> Result<Outcome> {
    let c = &ctx.control;
    let mut steps: u64 = 16;
    let mut last_cp = Instant::now();
    let mut usr1_seen = c.usr1.load(Ordering::SeqCst);
    let mut t_now = 0.0;
    // Requests already handed to the store by this claim (record mode is idempotent anyway).
    let mut handed = 0usize;
    let mut finished = false;
    loop {
        if let Some(sid) = system_id {
            let cp = Cp {
                t: t_now,
                wall: *wall,
                cpu: *cpu,
                progress: *progress.lock().unwrap(),
            };
            if let Some(out) = impacts(ctx, lease, sid, &mut run, &mut handed, cp).await? {
                return Ok(out);
            }
        }
        // Requests of the last slice are handed over above before the results go in.
        if finished {
            return complete(ctx, lease, system_id, &run, *wall, *cpu).await;
        }
        if lost.load(Ordering::SeqCst) {
            return Err(StoreError::LeaseLost {
                job_id: lease.job_id,
                lease_id: lease.lease_id.clone(),
            }
            .into());
        }
        if c.stop.load(Ordering::SeqCst) {
            checkpoint(ctx, lease, &run, t_now, *wall, *cpu, progress, "signal").await?;
            retry("release", || ctx.store.release(lease, "signal TERM/INT")).await?;
            return Ok(Outcome::Released);
        }
        let gen = c.usr1.load(Ordering::SeqCst);
        if gen != usr1_seen {
            usr1_seen = gen;
            checkpoint(ctx, lease, &run, t_now, *wall, *cpu, progress, "SIGUSR1").await?;
        }
        // One slice on a blocking thread; the model is only ever cut at its step boundaries.
        let n = steps;
        let mut owned = run;
        let (back, res, dt, dcpu) = tokio::task::spawn_blocking(move || {
            let t0 = Instant::now();
            let c0 = sys::thread_cpu_seconds();
            let r = std::panic::catch_unwind(AssertUnwindSafe(|| owned.advance(n)));
            (owned, r, t0.elapsed(), sys::thread_cpu_seconds() - c0)
        })
        .await
        .map_err(|e| anyhow!("slice thread failed: {e}"))?;
        run = back;
        *wall += dt.as_secs_f64();
        *cpu += dcpu.max(0.0);
        let p = match res {
            Err(panic) => {
                return fail(ctx, lease, &format!("panic: {}", panic_message(&*panic))).await
            }
            Ok(Err(e)) => return fail(ctx, lease, &e.to_string()).await,
            Ok(Ok(p)) => p,
        };
        t_now = p.t;
        let frac = if p.t_end > 0.0 {
            (p.t / p.t_end).clamp(0.0, 1.0)
        } else {
            1.0
        };
        *progress.lock().unwrap() = frac;
        let target = ctx.args.slice_target;
        if dt < target / 2 {
            steps = (steps * 2).min(1 << 24);
        } else if dt > target * 2 {
            steps = (steps / 2).max(1);
        }
        if p.done {
            finished = true;
            continue;
        }
        let every = ctx.args.checkpoint_every;
        if !every.is_zero() && last_cp.elapsed() >= every {
            checkpoint(ctx, lease, &run, t_now, *wall, *cpu, progress, "interval").await?;
            last_cp = Instant::now();
            if c.exit_after_checkpoint.load(Ordering::SeqCst) {
                retry("release", || {
                    ctx.store.release(lease, "signal USR2 after checkpoint")
                })
                .await?;
                return Ok(Outcome::Released);
            }
        }
    }
}

#[allow(clippy::too_many_arguments)]
async fn checkpoint(
    ctx: &Ctx,
    lease: &Lease,
    run: &SceneRun,
    t: f64,
    wall: f64,
    cpu: f64,
    progress: &Arc<Mutex<f64>>,
    why: &str,
) -> Result<()> {
    let bytes = serde_json::to_vec(run)?;
    let p = *progress.lock().unwrap();
    let seq = retry("checkpoint", || {
        ctx.store.save_checkpoint(lease, t, &bytes, wall, cpu, p)
    })
    .await?;
    tracing::info!(
        job = lease.job_id,
        seq,
        t,
        bytes = bytes.len(),
        why,
        "checkpoint"
    );
    Ok(())
}

async fn complete(
    ctx: &Ctx,
    lease: &Lease,
    system_id: Option<i64>,
    run: &SceneRun,
    wall: f64,
    cpu: f64,
) -> Result<Outcome> {
    let value = run.result();
    let result = serde_json::to_string(&value)?;
    let (bodies, events, summary) = jobs::ingest::tables(run, &value);
    let formation = match run {
        SceneRun::Formation(f) => Some(jobs::FormationRows::from_result(&f.result())),
        _ => None,
    };
    let impact = match run {
        SceneRun::Sph(r) => match (r.outcome(), r.impact()) {
            (Some(outcome), Some(stage)) => {
                let (run, dir, tag, stem) = (
                    run.clone(),
                    ctx.args.data_dir.clone(),
                    lease.lease_id.clone(),
                    format!("impacts/{}", lease.job_id),
                );
                let rows = tokio::task::spawn_blocking(move || {
                    jobs::outputs::write(&run, &dir, &stem, &tag)
                })
                .await
                .map_err(|e| anyhow!("output thread failed: {e}"))?
                .with_context(|| {
                    format!("writing the snapshot under {}", ctx.args.data_dir.display())
                })?;
                Some(jobs::ImpactCompletion {
                    outcome,
                    n_particles_end: stage.sim.state.particles.len() as i64,
                    steps: stage.sim.state.step as i64,
                    particle_updates: stage.updates,
                    snapshot: rows.into_iter().next().map(|o| (o.path, o.checksum)),
                })
            }
            _ => return fail(ctx, lease, "sph run ended without an impact stage").await,
        },
        _ => None,
    };
    // Files go in place before the fenced commit; see jobs::outputs for why that is safe.
    let outputs = match system_id {
        Some(sid) => {
            let (run, dir, tag) = (
                run.clone(),
                ctx.args.data_dir.clone(),
                lease.lease_id.clone(),
            );
            tokio::task::spawn_blocking(move || {
                jobs::outputs::write(&run, &dir, &format!("systems/{sid}"), &tag)
            })
            .await
            .map_err(|e| anyhow!("output thread failed: {e}"))?
            .with_context(|| format!("writing outputs under {}", ctx.args.data_dir.display()))?
        }
        None => Vec::new(),
    };
    let c = Completion {
        result,
        summary,
        bodies,
        events,
        code_version: env!("POPSYNTH_GIT_HASH").to_string(),
        host: ctx.host.clone(),
        worker_id: ctx.worker_id.clone(),
        wall_seconds: wall,
        cpu_seconds: cpu,
        outputs,
        formation,
    };
    retry("complete", || async {
        match &impact {
            Some(ic) => ctx.store.complete_impact(lease, &c, ic).await,
            None => ctx.store.complete(lease, &c).await,
        }
    })
    .await?;
    tracing::info!(job = lease.job_id, wall, cpu, "done");
    Ok(Outcome::Done)
}

/// Where the run stands, for a checkpoint taken while parking.
#[derive(Clone, Copy)]
struct Cp {
    t: f64,
    wall: f64,
    cpu: f64,
    progress: f64,
}

/// Hands the run's SPH requests to the store: record-mode requests become SPH jobs; a parked
/// (resolve-mode) collision is settled from its child when that has ended, falls back when the
/// population's job limit is reached, and otherwise parks the job (`Some(Waiting)`).
async fn impacts(
    ctx: &Ctx,
    lease: &Lease,
    sid: i64,
    run: &mut SceneRun,
    handed: &mut usize,
    cp: Cp,
) -> Result<Option<Outcome>> {
    let requests = run.impact_requests();
    for req in &requests[(*handed).min(requests.len())..] {
        if req.mode == SphMode::Record {
            let q = retry("queue sph job", || {
                ctx.store.queue_impact(lease, sid, req, None)
            })
            .await?;
            tracing::info!(job = lease.job_id, key = req.key, ?q, "sph record request");
        }
    }
    *handed = requests.len();
    let Some(req) = run.pending_impact().cloned() else {
        return Ok(None);
    };
    let state = retry("impact state", || ctx.store.impact_state(sid, req.key)).await?;
    let resolution = match state {
        Some(st) if st.job_state == "done" => {
            let outcome = st
                .result
                .as_deref()
                .and_then(|r| serde_json::from_str::<serde_json::Value>(r).ok())
                .and_then(|v| serde_json::from_value::<SphOutcome>(v["outcome"].clone()).ok());
            match outcome {
                Some(o) => Resolution::Sph(Box::new(o)),
                None => Resolution::Fallback(format!(
                    "sph job {} is done but its result has no outcome",
                    st.job_id
                )),
            }
        }
        Some(st) if st.job_state == "failed" || st.job_state == "cancelled" => {
            Resolution::Fallback(format!(
                "sph job {} {} after {} attempt(s): {}",
                st.job_id,
                st.job_state,
                st.attempts,
                st.error.as_deref().unwrap_or("no error recorded")
            ))
        }
        _ => {
            let bytes = serde_json::to_vec(&*run)?;
            let park = CheckpointData {
                sim_time: cp.t,
                bytes: &bytes,
                wall_seconds: cp.wall,
                cpu_seconds: cp.cpu,
                progress: cp.progress,
            };
            let q = retry("park on sph job", || {
                ctx.store.queue_impact(lease, sid, &req, Some(park))
            })
            .await?;
            match q {
                Queued::New { job_id } | Queued::Exists { job_id } => {
                    tracing::info!(
                        job = lease.job_id,
                        sph_job = job_id,
                        key = req.key,
                        "waiting on sph job"
                    );
                    return Ok(Some(Outcome::Waiting));
                }
                Queued::LimitReached { count } => Resolution::Fallback(format!(
                    "sph.max_jobs = {} reached ({count} sph jobs in the population)",
                    req.max_jobs
                )),
            }
        }
    };
    let applied = match &resolution {
        Resolution::Sph(_) => "sph".to_string(),
        Resolution::Fallback(why) => format!("fallback: {why}"),
    };
    run.resolve_impact(resolution)
        .map_err(|e| anyhow!("applying the sph outcome: {e}"))?;
    retry("mark impact", || {
        ctx.store.mark_impact_applied(lease, sid, req.key, &applied)
    })
    .await?;
    tracing::info!(job = lease.job_id, key = req.key, %applied, "impact settled");
    Ok(None)
}

async fn fail(ctx: &Ctx, lease: &Lease, msg: &str) -> Result<Outcome> {
    tracing::error!(job = lease.job_id, "attempt failed: {msg}");
    match retry("fail", || ctx.store.fail(lease, msg)).await {
        Ok(AfterFailure::Failed) => Ok(Outcome::Failed),
        Ok(AfterFailure::Requeued) => Ok(Outcome::Requeued),
        Err(StoreError::LeaseLost { .. }) => Ok(Outcome::LeaseLost),
        Err(e) => Err(e.into()),
    }
}
