//! The job store: one code path over SQLite and PostgreSQL (sqlx `Any`, runtime queries).
//!
//! Dialect differences are confined to a few SQL fragments in [`Dialect`]: the clock, the
//! transaction opener (`BEGIN IMMEDIATE` on SQLite, so every read-then-write transaction takes
//! the write lock up front and cannot deadlock on lock upgrade) and `FOR UPDATE SKIP LOCKED`
//! on PostgreSQL claims. All times are Unix epoch milliseconds taken from the database clock,
//! so nodes with skewed clocks agree on lease expiry.

use std::time::Duration;

use sqlx::any::{AnyPoolOptions, AnyRow};
use sqlx::{Any, AnyPool, AssertSqlSafe, Row, Transaction};

use crate::error::StoreError;
use crate::formation::{FormationRows, SampledIc};
use crate::impacts::ImpactCompletion;
use crate::migrate;

/// Which database a URL names.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Backend {
    Sqlite,
    Postgres,
}

impl Backend {
    /// Back-end from the URL scheme: `sqlite:` or `postgres://` / `postgresql://`.
    pub fn from_url(url: &str) -> Result<Backend, StoreError> {
        if let Some(rest) = url.strip_prefix("sqlite:") {
            let path = rest.trim_start_matches("//");
            let path = path.split('?').next().unwrap_or("");
            if path.is_empty() {
                return Err(StoreError::BadUrl {
                    url: url.into(),
                    reason: "no file path after `sqlite:`".into(),
                });
            }
            Ok(Backend::Sqlite)
        } else if url.starts_with("postgres://") || url.starts_with("postgresql://") {
            Ok(Backend::Postgres)
        } else {
            Err(StoreError::BadUrl {
                url: url.into(),
                reason: "unknown scheme".into(),
            })
        }
    }
}

/// How [`Store::open`] treats the database.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OpenMode {
    /// Create the SQLite file if missing, apply migrations (`popsynth submit`).
    Create,
    /// The database must exist; apply missing migrations (workers, requeue, cancel).
    Migrate,
    /// Only check the schema version; never write (status, export).
    ReadOnly,
}

/// SQL fragments that differ between back-ends.
#[derive(Clone, Debug)]
struct Dialect {
    now: &'static str,
    begin: &'static str,
    skip_locked: &'static str,
}

impl Dialect {
    fn of(b: Backend) -> Dialect {
        match b {
            Backend::Sqlite => Dialect {
                now: "CAST((julianday('now') - 2440587.5) * 86400000.0 AS INTEGER)",
                begin: "BEGIN IMMEDIATE",
                skip_locked: "",
            },
            Backend::Postgres => Dialect {
                now: "CAST(EXTRACT(EPOCH FROM clock_timestamp()) * 1000 AS BIGINT)",
                begin: "BEGIN",
                skip_locked: "FOR UPDATE SKIP LOCKED",
            },
        }
    }
}

/// A held lease: every write a worker makes carries it (fencing).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Lease {
    pub job_id: i64,
    pub lease_id: String,
    pub owner: String,
    /// Lease length, ms.
    pub lease_ms: i64,
}

/// A claimed job.
#[derive(Clone, Debug)]
pub struct Claim {
    pub lease: Lease,
    pub kind: String,
    pub system_id: Option<i64>,
    /// Scene TOML of the system (exact `Scene::to_toml_string`).
    pub scene: Option<String>,
    /// Attempts including this one.
    pub attempts: i64,
    pub max_attempts: i64,
}

/// One stored checkpoint.
#[derive(Clone, Debug)]
pub struct Checkpoint {
    pub seq: i64,
    /// Simulated time at the checkpoint, yr.
    pub sim_time: f64,
    pub bytes: Vec<u8>,
    pub checksum: String,
    /// Compute wall time summed over all slices up to this checkpoint, s.
    pub wall_seconds: f64,
    /// Compute CPU time summed up to this checkpoint, s.
    pub cpu_seconds: f64,
}

/// A checkpoint to store: the run's bytes and where it stands.
#[derive(Clone, Copy, Debug)]
pub struct CheckpointData<'a> {
    /// Simulated time, yr.
    pub sim_time: f64,
    /// serde_json of the resumable run.
    pub bytes: &'a [u8],
    /// Compute wall and CPU time summed up to here, s.
    pub wall_seconds: f64,
    pub cpu_seconds: f64,
    /// Progress, 0..1.
    pub progress: f64,
}

/// A population to submit.
#[derive(Clone, Debug)]
pub struct NewPopulation {
    pub name: String,
    pub spec: String,
    pub spec_hash: String,
    pub seed: i64,
    pub max_attempts: i64,
    /// Systems are a prefix-stable sequence (a population spec: system i depends only on the
    /// seed and i), so a resubmission with the same hash and more systems appends the new
    /// ones. The hash must then leave the system count out.
    pub extend: bool,
}

/// One system to submit: one system row and one job row.
#[derive(Clone, Debug)]
pub struct NewSystem {
    /// Scene kind, also the job kind.
    pub kind: String,
    /// Exact scene TOML.
    pub scene: String,
    /// The scene as JSON.
    pub initial: String,
    /// Sampled initial conditions (population specs), stored as `systems` columns.
    pub sampled: Option<SampledIc>,
}

/// What `submit` did.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum SubmitOutcome {
    Created {
        population_id: i64,
        systems: u64,
    },
    /// Same name and same spec hash: nothing was written.
    AlreadyPresent {
        population_id: i64,
    },
    /// Same name and hash, more systems: `added` systems were appended (`systems` in all).
    Extended {
        population_id: i64,
        added: u64,
        systems: u64,
    },
}

/// Final body row (normalised result table).
#[derive(Clone, Debug, Default)]
pub struct BodyRow {
    pub name: String,
    /// M_sun.
    pub mass: Option<f64>,
    /// AU.
    pub radius: Option<f64>,
    /// Position, AU.
    pub x: [Option<f64>; 3],
    /// Velocity, AU/yr.
    pub v: [Option<f64>; 3],
    /// Semi-major axis, AU.
    pub a: Option<f64>,
    pub e: Option<f64>,
    /// Inclination, deg.
    pub inc: Option<f64>,
}

/// Event row (normalised result table).
#[derive(Clone, Debug)]
pub struct EventRow {
    /// yr.
    pub t: Option<f64>,
    pub kind: String,
    /// JSON array of the body names involved.
    pub bodies: String,
}

/// Everything written with the `done` transition, in one fenced transaction.
#[derive(Clone, Debug)]
pub struct Completion {
    /// `serde_json::to_string(&run.result())`, stored byte-exact.
    pub result: String,
    pub summary: String,
    pub bodies: Vec<BodyRow>,
    pub events: Vec<EventRow>,
    pub code_version: String,
    pub host: String,
    pub worker_id: String,
    /// Compute wall time over all attempts, s.
    pub wall_seconds: f64,
    /// Compute CPU time over all attempts, s.
    pub cpu_seconds: f64,
    /// Files the run wrote under the data directory.
    pub outputs: Vec<OutputRow>,
    /// Planets, collisions and outcome columns of a formation run.
    pub formation: Option<FormationRows>,
    /// The outcome of an SPH child (its `impacts` row).
    pub impact: Option<ImpactCompletion>,
}

/// One file a finished system wrote (table `outputs`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct OutputRow {
    /// What the file holds ("profiles", "track", ...).
    pub name: String,
    /// Path relative to the data directory.
    pub path: String,
    /// CRC-32 (IEEE) of the file's bytes, 8 hex digits.
    pub checksum: String,
    /// File size in bytes.
    pub bytes: i64,
}

/// State after a failed attempt.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AfterFailure {
    Requeued,
    Failed,
}

/// Counts by state plus recent throughput.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StatusReport {
    pub queued: i64,
    pub running: i64,
    pub waiting: i64,
    pub done: i64,
    pub failed: i64,
    pub cancelled: i64,
    /// Jobs finished `done` in the last [`THROUGHPUT_WINDOW_MS`].
    pub done_recent: i64,
    /// Length of the window actually used, ms (shorter when the run is younger).
    pub window_ms: i64,
}

impl StatusReport {
    pub fn total(&self) -> i64 {
        self.queued + self.running + self.waiting + self.done + self.failed + self.cancelled
    }
    /// Jobs per second over the window.
    pub fn throughput(&self) -> f64 {
        if self.window_ms <= 0 {
            0.0
        } else {
            self.done_recent as f64 / (self.window_ms as f64 / 1000.0)
        }
    }
    /// Seconds until queued + running + waiting are done at the current throughput.
    pub fn eta_seconds(&self) -> Option<f64> {
        let left = (self.queued + self.running + self.waiting) as f64;
        let tp = self.throughput();
        if left == 0.0 {
            Some(0.0)
        } else if tp > 0.0 {
            Some(left / tp)
        } else {
            None
        }
    }
}

/// Throughput window for `status`, ms.
pub const THROUGHPUT_WINDOW_MS: i64 = 300_000;

/// Which jobs `requeue` resets.
#[derive(Clone, Debug, Default)]
pub struct RequeueFilter {
    pub job: Option<i64>,
    pub population: Option<String>,
    pub failed: bool,
    pub expired: bool,
}

/// The store.
#[derive(Clone, Debug)]
pub struct Store {
    pool: AnyPool,
    backend: Backend,
    d: Dialect,
}

/// Systems per multi-row INSERT in `submit` (18 parameters each, far under both back-ends'
/// parameter limits).
const SUBMIT_CHUNK: usize = 200;

/// `systems` columns written at submission, after `population_id` (bound once per chunk).
const SYSTEM_COLUMNS: [&str; 17] = [
    "idx",
    "kind",
    "scene",
    "initial",
    "feh",
    "dust_to_gas",
    "disc_row",
    "disc_name",
    "disc_mass",
    "sigma0",
    "r_cutoff",
    "beta",
    "lifetime_target",
    "wind_rate",
    "lifetime_expected",
    "wind_clamp",
    "n_embryos",
];

impl Store {
    /// Open a store by URL. `max_connections` should be small for workers (see deploy notes).
    pub async fn open(
        url: &str,
        mode: OpenMode,
        max_connections: u32,
    ) -> Result<Store, StoreError> {
        let backend = Backend::from_url(url)?;
        sqlx::any::install_default_drivers();
        let mut full = url.to_string();
        if backend == Backend::Sqlite && mode == OpenMode::Create && !url.contains("mode=") {
            full.push(if url.contains('?') { '&' } else { '?' });
            full.push_str("mode=rwc");
        }
        if backend == Backend::Sqlite {
            let path = sqlite_path(url);
            if mode != OpenMode::Create && !std::path::Path::new(&path).exists() {
                return Err(StoreError::BadUrl {
                    url: url.into(),
                    reason: format!(
                        "SQLite file {path:?} does not exist (`popsynth submit` creates it)"
                    ),
                });
            }
        }
        let sqlite = backend == Backend::Sqlite;
        if !sqlite {
            // One direct attempt first: an unreachable server fails now, not after the pool's
            // acquire timeout.
            let c = <sqlx::AnyConnection as sqlx::Connection>::connect(&full)
                .await
                .map_err(|source| StoreError::Connect {
                    url: redact(url),
                    source,
                })?;
            sqlx::Connection::close(c).await.ok();
        }
        let pool = AnyPoolOptions::new()
            .max_connections(max_connections.max(1))
            .acquire_timeout(Duration::from_secs(60))
            .after_connect(move |conn, _| {
                Box::pin(async move {
                    if sqlite {
                        // Busy timeout first: the WAL switch itself may have to wait.
                        sqlx::query("PRAGMA busy_timeout = 30000")
                            .execute(&mut *conn)
                            .await?;
                        sqlx::query("PRAGMA journal_mode = WAL")
                            .fetch_all(&mut *conn)
                            .await?;
                        sqlx::query("PRAGMA synchronous = NORMAL")
                            .execute(&mut *conn)
                            .await?;
                        sqlx::query("PRAGMA foreign_keys = ON")
                            .execute(&mut *conn)
                            .await?;
                    }
                    Ok(())
                })
            })
            .connect(&full)
            .await
            .map_err(|source| StoreError::Connect {
                url: redact(url),
                source,
            })?;
        let store = Store {
            pool,
            backend,
            d: Dialect::of(backend),
        };
        match mode {
            OpenMode::ReadOnly => {
                store.check_version().await?;
            }
            _ => migrate::apply(&store).await?,
        }
        Ok(store)
    }

    pub fn backend(&self) -> Backend {
        self.backend
    }

    pub fn pool(&self) -> &AnyPool {
        &self.pool
    }

    pub async fn close(&self) {
        self.pool.close().await
    }

    /// SQL with `{NOW}` and `{SKIP}` filled in for this back-end.
    pub(crate) fn sql(&self, template: &str) -> AssertSqlSafe<String> {
        AssertSqlSafe(
            template
                .replace("{NOW}", self.d.now)
                .replace("{SKIP}", self.d.skip_locked),
        )
    }

    /// A write transaction (`BEGIN IMMEDIATE` on SQLite).
    pub(crate) async fn begin(&self) -> Result<Transaction<'static, Any>, StoreError> {
        Ok(self.pool.begin_with(self.d.begin).await?)
    }

    /// Current schema version; errors if newer than this binary or absent.
    pub async fn check_version(&self) -> Result<i64, StoreError> {
        let exists: i64 = match self.backend {
            Backend::Sqlite => sqlx::query(
                "SELECT COUNT(*) FROM sqlite_master WHERE type = 'table' AND name = 'schema_migrations'",
            ),
            Backend::Postgres => {
                sqlx::query("SELECT COUNT(*) FROM pg_tables WHERE tablename = 'schema_migrations'")
            }
        }
        .fetch_one(&self.pool)
        .await?
        .try_get(0)?;
        if exists == 0 {
            return Err(StoreError::NoSchema);
        }
        let v: i64 = sqlx::query("SELECT COALESCE(MAX(version), 0) FROM schema_migrations")
            .fetch_one(&self.pool)
            .await?
            .try_get(0)?;
        if v > migrate::latest() {
            return Err(StoreError::SchemaTooNew {
                db: v,
                binary: migrate::latest(),
            });
        }
        Ok(v)
    }

    // ----------------------------------------------------------------- submit

    /// Insert a population with one system and one job per scene, in one transaction.
    /// Same name + same hash: no-op, or with [`NewPopulation::extend`] and more systems, the
    /// new systems appended (existing ones untouched); same name + different hash: refused.
    pub async fn submit(
        &self,
        pop: &NewPopulation,
        systems: &[NewSystem],
    ) -> Result<SubmitOutcome, StoreError> {
        if pop.max_attempts < 1 {
            return Err(StoreError::Invalid {
                field: "max_attempts",
                value: pop.max_attempts.to_string(),
                allowed: ">= 1",
            });
        }
        let mut tx = self.begin().await?;
        if let Some(row) = sqlx::query("SELECT id, spec_hash FROM populations WHERE name = $1")
            .bind(&pop.name)
            .fetch_optional(&mut *tx)
            .await?
        {
            let id: i64 = row.try_get(0)?;
            let stored: String = row.try_get(1)?;
            if stored != pop.spec_hash {
                tx.rollback().await?;
                return Err(StoreError::PopulationConflict {
                    name: pop.name.clone(),
                    stored,
                    new: pop.spec_hash.clone(),
                });
            }
            let have: i64 = sqlx::query("SELECT COUNT(*) FROM systems WHERE population_id = $1")
                .bind(id)
                .fetch_one(&mut *tx)
                .await?
                .try_get(0)?;
            let have = have as usize;
            if !pop.extend || systems.len() <= have {
                tx.rollback().await?;
                return Ok(SubmitOutcome::AlreadyPresent { population_id: id });
            }
            self.insert_systems(&mut tx, id, have, &systems[have..], pop.max_attempts)
                .await?;
            sqlx::query("UPDATE populations SET spec = $2 WHERE id = $1")
                .bind(id)
                .bind(&pop.spec)
                .execute(&mut *tx)
                .await?;
            tx.commit().await?;
            return Ok(SubmitOutcome::Extended {
                population_id: id,
                added: (systems.len() - have) as u64,
                systems: systems.len() as u64,
            });
        }
        let pid: i64 = sqlx::query(self.sql(
            "INSERT INTO populations (name, spec, spec_hash, seed, created_at) \
             VALUES ($1, $2, $3, $4, {NOW}) RETURNING id",
        ))
        .bind(&pop.name)
        .bind(&pop.spec)
        .bind(&pop.spec_hash)
        .bind(pop.seed)
        .fetch_one(&mut *tx)
        .await?
        .try_get(0)?;
        self.insert_systems(&mut tx, pid, 0, systems, pop.max_attempts)
            .await?;
        tx.commit().await?;
        Ok(SubmitOutcome::Created {
            population_id: pid,
            systems: systems.len() as u64,
        })
    }

    /// Inserts `systems` as indices `first..` of population `pid`, with one queued job each.
    async fn insert_systems(
        &self,
        tx: &mut Transaction<'static, Any>,
        pid: i64,
        first: usize,
        systems: &[NewSystem],
        max_attempts: i64,
    ) -> Result<(), StoreError> {
        let width = SYSTEM_COLUMNS.len();
        for (c, chunk) in systems.chunks(SUBMIT_CHUNK).enumerate() {
            let mut sql = format!(
                "INSERT INTO systems (population_id, {}) VALUES ",
                SYSTEM_COLUMNS.join(", ")
            );
            for i in 0..chunk.len() {
                if i > 0 {
                    sql.push(',');
                }
                let params: Vec<String> = (0..width)
                    .map(|k| format!("${}", 2 + i * width + k))
                    .collect();
                sql.push_str(&format!("($1, {})", params.join(", ")));
            }
            let mut q = sqlx::query(AssertSqlSafe(sql)).bind(pid);
            for (i, s) in chunk.iter().enumerate() {
                let ic = s.sampled.as_ref();
                let f = |g: fn(&SampledIc) -> f64| ic.map(g);
                q = q
                    .bind((first + c * SUBMIT_CHUNK + i) as i64)
                    .bind(&s.kind)
                    .bind(&s.scene)
                    .bind(&s.initial)
                    .bind(f(|x| x.feh))
                    .bind(f(|x| x.dust_to_gas))
                    .bind(ic.map(|x| x.disc_row))
                    .bind(ic.map(|x| x.disc_name.clone()))
                    .bind(f(|x| x.disc_mass))
                    .bind(f(|x| x.sigma0))
                    .bind(f(|x| x.r_cutoff))
                    .bind(f(|x| x.beta))
                    .bind(f(|x| x.lifetime_target))
                    .bind(f(|x| x.wind_rate))
                    .bind(f(|x| x.lifetime_expected))
                    .bind(ic.map(|x| x.wind_clamp.clone()))
                    .bind(ic.map(|x| x.n_embryos));
            }
            q.execute(&mut **tx).await?;
        }
        sqlx::query(self.sql(
            "INSERT INTO jobs (kind, population_id, system_id, state, max_attempts, created_at) \
             SELECT kind, population_id, id, 'queued', $2, {NOW} FROM systems \
             WHERE population_id = $1 AND idx >= $3 ORDER BY idx",
        ))
        .bind(pid)
        .bind(max_attempts)
        .bind(first as i64)
        .execute(&mut **tx)
        .await?;
        Ok(())
    }

    // ----------------------------------------------------------------- worker side

    /// Reclaim expired leases (attempt stays counted; out of attempts → failed), then claim the
    /// highest-priority queued job of the given kinds (all kinds when empty).
    pub async fn claim(
        &self,
        owner: &str,
        lease_id: &str,
        lease_ms: i64,
        kinds: &[String],
    ) -> Result<Option<Claim>, StoreError> {
        if lease_ms < 1000 {
            return Err(StoreError::Invalid {
                field: "lease",
                value: format!("{lease_ms} ms"),
                allowed: ">= 1 s",
            });
        }
        let mut tx = self.begin().await?;
        self.reclaim_expired(&mut tx).await?;
        let mut kind_filter = String::new();
        if !kinds.is_empty() {
            kind_filter.push_str(" AND kind IN (");
            for i in 0..kinds.len() {
                if i > 0 {
                    kind_filter.push(',');
                }
                kind_filter.push_str(&format!("${}", i + 4));
            }
            kind_filter.push(')');
        }
        let sql = format!(
            "UPDATE jobs SET state = 'running', lease_owner = $1, lease_id = $2, \
             lease_expires_at = {{NOW}} + $3, heartbeat_at = {{NOW}}, attempts = attempts + 1, \
             started_at = COALESCE(started_at, {{NOW}}) \
             WHERE id = (SELECT id FROM jobs WHERE state = 'queued'{kind_filter} \
                         ORDER BY priority DESC, id LIMIT 1 {{SKIP}}) AND state = 'queued' \
             RETURNING id, kind, system_id, attempts, max_attempts"
        );
        let mut q = sqlx::query(self.sql(&sql))
            .bind(owner)
            .bind(lease_id)
            .bind(lease_ms);
        for k in kinds {
            q = q.bind(k);
        }
        let Some(row) = q.fetch_optional(&mut *tx).await? else {
            tx.commit().await?;
            return Ok(None);
        };
        let job_id: i64 = row.try_get(0)?;
        let kind: String = row.try_get(1)?;
        let system_id: Option<i64> = row.try_get(2)?;
        let attempts: i64 = row.try_get(3)?;
        let max_attempts: i64 = row.try_get(4)?;
        let scene: Option<String> = match system_id {
            Some(s) => sqlx::query("SELECT scene FROM systems WHERE id = $1")
                .bind(s)
                .fetch_optional(&mut *tx)
                .await?
                .map(|r| r.try_get(0))
                .transpose()?,
            // An SPH child carries its scene in its `impacts` row.
            None => self.impact_scene(&mut tx, job_id).await?,
        };
        self.event(
            &mut tx,
            job_id,
            "claimed",
            &format!("owner={owner} lease={lease_id} attempt={attempts}"),
        )
        .await?;
        tx.commit().await?;
        Ok(Some(Claim {
            lease: Lease {
                job_id,
                lease_id: lease_id.into(),
                owner: owner.into(),
                lease_ms,
            },
            kind,
            system_id,
            scene,
            attempts,
            max_attempts,
        }))
    }

    /// Expired leases back to `queued` (or `failed` when out of attempts). Returns how many.
    async fn reclaim_expired(&self, tx: &mut Transaction<'static, Any>) -> Result<u64, StoreError> {
        let rows: Vec<AnyRow> = sqlx::query(self.sql(
            "UPDATE jobs SET \
               state = CASE WHEN attempts >= max_attempts THEN 'failed' ELSE 'queued' END, \
               last_error = 'lease expired (owner ' || COALESCE(lease_owner, '?') || ')', \
               finished_at = CASE WHEN attempts >= max_attempts THEN {NOW} ELSE NULL END, \
               lease_owner = NULL, lease_id = NULL, lease_expires_at = NULL \
             WHERE id IN (SELECT id FROM jobs WHERE state = 'running' AND lease_expires_at < {NOW} \
                          LIMIT 100 {SKIP}) \
             RETURNING id, state, last_error",
        ))
        .fetch_all(&mut **tx)
        .await?;
        for r in &rows {
            let id: i64 = r.try_get(0)?;
            let state: String = r.try_get(1)?;
            let err: String = r.try_get(2)?;
            self.event(tx, id, "lease_expired", &format!("{err}; now {state}"))
                .await?;
            if state == "failed" {
                self.mark_system(tx, id, "failed").await?;
                self.child_ended(tx, id, "failed", Some(&err)).await?;
            }
        }
        Ok(rows.len() as u64)
    }

    async fn mark_system(
        &self,
        tx: &mut Transaction<'static, Any>,
        job_id: i64,
        status: &str,
    ) -> Result<(), StoreError> {
        sqlx::query(
            "UPDATE systems SET status = $1 WHERE id = (SELECT system_id FROM jobs WHERE id = $2)",
        )
        .bind(status)
        .bind(job_id)
        .execute(&mut **tx)
        .await?;
        Ok(())
    }

    pub(crate) async fn event(
        &self,
        tx: &mut Transaction<'static, Any>,
        job_id: i64,
        event: &str,
        detail: &str,
    ) -> Result<(), StoreError> {
        sqlx::query(
            self.sql(
                "INSERT INTO job_events (job_id, at, event, detail) VALUES ($1, {NOW}, $2, $3)",
            ),
        )
        .bind(job_id)
        .bind(event)
        .bind(detail)
        .execute(&mut **tx)
        .await?;
        Ok(())
    }

    /// Record a history event for a job under its lease (e.g. a corrupt checkpoint skipped).
    pub async fn record_event(
        &self,
        lease: &Lease,
        event: &str,
        detail: &str,
    ) -> Result<(), StoreError> {
        let mut tx = self.begin().await?;
        self.fence(&mut tx, lease).await?;
        self.event(&mut tx, lease.job_id, event, detail).await?;
        tx.commit().await?;
        Ok(())
    }

    /// Lock the job row under the lease inside `tx`, or fail with `LeaseLost`.
    pub(crate) async fn fence(
        &self,
        tx: &mut Transaction<'static, Any>,
        lease: &Lease,
    ) -> Result<(), StoreError> {
        let n = sqlx::query(self.sql(
            "UPDATE jobs SET heartbeat_at = {NOW}, lease_expires_at = {NOW} + $3 \
             WHERE id = $1 AND lease_id = $2 AND state = 'running'",
        ))
        .bind(lease.job_id)
        .bind(&lease.lease_id)
        .bind(lease.lease_ms)
        .execute(&mut **tx)
        .await?
        .rows_affected();
        if n == 1 {
            Ok(())
        } else {
            Err(StoreError::LeaseLost {
                job_id: lease.job_id,
                lease_id: lease.lease_id.clone(),
            })
        }
    }

    /// Extend the lease and record progress (0..1). `LeaseLost` when the job was reclaimed,
    /// cancelled or finished elsewhere: the worker must stop without writing.
    pub async fn heartbeat(&self, lease: &Lease, progress: f64) -> Result<(), StoreError> {
        let n = sqlx::query(self.sql(
            "UPDATE jobs SET heartbeat_at = {NOW}, lease_expires_at = {NOW} + $3, progress = $4 \
             WHERE id = $1 AND lease_id = $2 AND state = 'running'",
        ))
        .bind(lease.job_id)
        .bind(&lease.lease_id)
        .bind(lease.lease_ms)
        .bind(progress)
        .execute(&self.pool)
        .await?
        .rows_affected();
        if n == 1 {
            Ok(())
        } else {
            Err(StoreError::LeaseLost {
                job_id: lease.job_id,
                lease_id: lease.lease_id.clone(),
            })
        }
    }

    /// Checkpoints of a job, newest first (at most two are kept).
    pub async fn checkpoints(&self, job_id: i64) -> Result<Vec<Checkpoint>, StoreError> {
        let rows = sqlx::query(
            "SELECT seq, sim_time, bytes, checksum, wall_seconds, cpu_seconds FROM checkpoints \
             WHERE job_id = $1 ORDER BY seq DESC",
        )
        .bind(job_id)
        .fetch_all(&self.pool)
        .await?;
        rows.iter()
            .map(|r| {
                Ok(Checkpoint {
                    seq: r.try_get(0)?,
                    sim_time: r.try_get(1)?,
                    bytes: r.try_get(2)?,
                    checksum: r.try_get(3)?,
                    wall_seconds: r.try_get(4)?,
                    cpu_seconds: r.try_get(5)?,
                })
            })
            .collect()
    }

    /// Store a checkpoint under the lease and keep only the newest two. Returns its sequence.
    pub async fn save_checkpoint(
        &self,
        lease: &Lease,
        sim_time: f64,
        bytes: &[u8],
        wall_seconds: f64,
        cpu_seconds: f64,
        progress: f64,
    ) -> Result<i64, StoreError> {
        let mut tx = self.begin().await?;
        self.fence(&mut tx, lease).await?;
        let seq = self
            .insert_checkpoint(
                &mut tx,
                lease,
                &CheckpointData {
                    sim_time,
                    bytes,
                    wall_seconds,
                    cpu_seconds,
                    progress,
                },
            )
            .await?;
        tx.commit().await?;
        Ok(seq)
    }

    /// Inserts a checkpoint inside `tx` (the caller has fenced the lease) and keeps the newest
    /// two. Returns its sequence.
    pub(crate) async fn insert_checkpoint(
        &self,
        tx: &mut Transaction<'static, Any>,
        lease: &Lease,
        cp: &CheckpointData<'_>,
    ) -> Result<i64, StoreError> {
        let checksum = crate::checksum::crc32_hex(cp.bytes);
        let seq: i64 =
            sqlx::query("SELECT COALESCE(MAX(seq), 0) + 1 FROM checkpoints WHERE job_id = $1")
                .bind(lease.job_id)
                .fetch_one(&mut **tx)
                .await?
                .try_get(0)?;
        sqlx::query(self.sql(
            "INSERT INTO checkpoints (job_id, seq, sim_time, bytes, checksum, lease_id, wall_seconds, \
             cpu_seconds, created_at) VALUES ($1, $2, $3, $4, $5, $6, $7, $8, {NOW})",
        ))
        .bind(lease.job_id)
        .bind(seq)
        .bind(cp.sim_time)
        .bind(cp.bytes.to_vec())
        .bind(&checksum)
        .bind(&lease.lease_id)
        .bind(cp.wall_seconds)
        .bind(cp.cpu_seconds)
        .execute(&mut **tx)
        .await?;
        sqlx::query("DELETE FROM checkpoints WHERE job_id = $1 AND seq <= $2")
            .bind(lease.job_id)
            .bind(seq - 2)
            .execute(&mut **tx)
            .await?;
        sqlx::query("UPDATE jobs SET progress = $2 WHERE id = $1")
            .bind(lease.job_id)
            .bind(cp.progress)
            .execute(&mut **tx)
            .await?;
        self.event(
            tx,
            lease.job_id,
            "checkpoint",
            &format!("seq={seq} t={}", cp.sim_time),
        )
        .await?;
        Ok(seq)
    }

    /// Give the job back to the queue without counting the attempt (signals).
    pub async fn release(&self, lease: &Lease, reason: &str) -> Result<(), StoreError> {
        let mut tx = self.begin().await?;
        self.fence(&mut tx, lease).await?;
        sqlx::query(
            "UPDATE jobs SET state = 'queued', attempts = attempts - 1, lease_owner = NULL, \
             lease_id = NULL, lease_expires_at = NULL WHERE id = $1",
        )
        .bind(lease.job_id)
        .execute(&mut *tx)
        .await?;
        self.event(&mut tx, lease.job_id, "released", reason)
            .await?;
        tx.commit().await?;
        Ok(())
    }

    /// Record a failed attempt: requeued while attempts remain, else `failed` with the message.
    pub async fn fail(&self, lease: &Lease, message: &str) -> Result<AfterFailure, StoreError> {
        let mut tx = self.begin().await?;
        let parent = self.parent_of(&mut tx, lease.job_id).await?;
        self.lock_family(&mut tx, parent).await?;
        self.fence(&mut tx, lease).await?;
        let state: String = sqlx::query(self.sql(
            "UPDATE jobs SET \
               state = CASE WHEN attempts >= max_attempts THEN 'failed' ELSE 'queued' END, \
               finished_at = CASE WHEN attempts >= max_attempts THEN {NOW} ELSE NULL END, \
               last_error = $2, lease_owner = NULL, lease_id = NULL, lease_expires_at = NULL \
             WHERE id = $1 RETURNING state",
        ))
        .bind(lease.job_id)
        .bind(message)
        .fetch_one(&mut *tx)
        .await?
        .try_get(0)?;
        self.event(&mut tx, lease.job_id, "error", message).await?;
        let after = if state == "failed" {
            self.mark_system(&mut tx, lease.job_id, "failed").await?;
            self.child_ended(&mut tx, lease.job_id, "failed", Some(message))
                .await?;
            AfterFailure::Failed
        } else {
            AfterFailure::Requeued
        };
        tx.commit().await?;
        Ok(after)
    }

    /// Results, provenance and the `done` transition in one transaction under the lease.
    /// A retry after a lost acknowledgement is recognised (job done under this same lease).
    pub async fn complete(&self, lease: &Lease, c: &Completion) -> Result<(), StoreError> {
        let mut tx = self.begin().await?;
        if c.impact.is_some() {
            let parent = self.parent_of(&mut tx, lease.job_id).await?;
            self.lock_family(&mut tx, parent).await?;
        }
        if let Err(e) = self.fence(&mut tx, lease).await {
            let row = sqlx::query("SELECT state, lease_id FROM jobs WHERE id = $1")
                .bind(lease.job_id)
                .fetch_optional(&mut *tx)
                .await?;
            tx.rollback().await?;
            if let Some(r) = row {
                let state: String = r.try_get(0)?;
                let lid: Option<String> = r.try_get(1)?;
                if state == "done" && lid.as_deref() == Some(lease.lease_id.as_str()) {
                    return Ok(());
                }
            }
            return Err(e);
        }
        let row = sqlx::query(self.sql(
            "UPDATE jobs SET state = 'done', finished_at = {NOW}, progress = 1.0, \
             lease_expires_at = NULL, last_error = NULL WHERE id = $1 \
             RETURNING system_id, attempts",
        ))
        .bind(lease.job_id)
        .fetch_one(&mut *tx)
        .await?;
        let system_id: Option<i64> = row.try_get(0)?;
        let attempts: i64 = row.try_get(1)?;
        if let Some(ic) = &c.impact {
            self.complete_impact(
                &mut tx,
                lease.job_id,
                ic,
                &c.result,
                c.wall_seconds,
                c.cpu_seconds,
            )
            .await?;
        }
        if let Some(sid) = system_id {
            sqlx::query(
                "UPDATE systems SET status = 'done', result = $2, summary = $3 WHERE id = $1",
            )
            .bind(sid)
            .bind(&c.result)
            .bind(&c.summary)
            .execute(&mut *tx)
            .await?;
            for (i, b) in c.bodies.iter().enumerate() {
                sqlx::query(
                    "INSERT INTO bodies (system_id, idx, name, mass, radius, x, y, z, vx, vy, vz, a, e, inc) \
                     VALUES ($1, $2, $3, $4, $5, $6, $7, $8, $9, $10, $11, $12, $13, $14)",
                )
                .bind(sid)
                .bind(i as i64)
                .bind(&b.name)
                .bind(b.mass)
                .bind(b.radius)
                .bind(b.x[0])
                .bind(b.x[1])
                .bind(b.x[2])
                .bind(b.v[0])
                .bind(b.v[1])
                .bind(b.v[2])
                .bind(b.a)
                .bind(b.e)
                .bind(b.inc)
                .execute(&mut *tx)
                .await?;
            }
            for (i, ev) in c.events.iter().enumerate() {
                sqlx::query("INSERT INTO events (system_id, idx, t, kind, bodies) VALUES ($1, $2, $3, $4, $5)")
                    .bind(sid)
                    .bind(i as i64)
                    .bind(ev.t)
                    .bind(&ev.kind)
                    .bind(&ev.bodies)
                    .execute(&mut *tx)
                    .await?;
            }
            if let Some(f) = &c.formation {
                f.insert(&mut tx, sid, c.wall_seconds).await?;
            }
            for o in &c.outputs {
                sqlx::query(
                    "INSERT INTO outputs (system_id, name, path, checksum, bytes) \
                     VALUES ($1, $2, $3, $4, $5)",
                )
                .bind(sid)
                .bind(&o.name)
                .bind(&o.path)
                .bind(&o.checksum)
                .bind(o.bytes)
                .execute(&mut *tx)
                .await?;
            }
            sqlx::query(self.sql(
                "INSERT INTO provenance (system_id, job_id, code_version, host, worker_id, attempts, \
                 wall_seconds, cpu_seconds, finished_at) VALUES ($1, $2, $3, $4, $5, $6, $7, $8, {NOW})",
            ))
            .bind(sid)
            .bind(lease.job_id)
            .bind(&c.code_version)
            .bind(&c.host)
            .bind(&c.worker_id)
            .bind(attempts)
            .bind(c.wall_seconds)
            .bind(c.cpu_seconds)
            .execute(&mut *tx)
            .await?;
        }
        sqlx::query("DELETE FROM checkpoints WHERE job_id = $1")
            .bind(lease.job_id)
            .execute(&mut *tx)
            .await?;
        self.event(
            &mut tx,
            lease.job_id,
            "done",
            &format!("worker={}", c.worker_id),
        )
        .await?;
        tx.commit().await?;
        Ok(())
    }

    // ----------------------------------------------------------------- coordinator side

    /// Counts by state and recent throughput, for all jobs or one population.
    pub async fn status(&self, population: Option<&str>) -> Result<StatusReport, StoreError> {
        let pid = match population {
            Some(name) => Some(self.population_id(name).await?),
            None => None,
        };
        let (filter, filter_and) = if pid.is_some() {
            (" WHERE population_id = $1", " AND population_id = $1")
        } else {
            ("", "")
        };
        let mut q = sqlx::query(AssertSqlSafe(format!(
            "SELECT state, COUNT(*) FROM jobs{filter} GROUP BY state"
        )));
        if let Some(p) = pid {
            q = q.bind(p);
        }
        let mut rep = StatusReport::default();
        for r in q.fetch_all(&self.pool).await? {
            let state: String = r.try_get(0)?;
            let n: i64 = r.try_get(1)?;
            match state.as_str() {
                "queued" => rep.queued = n,
                "running" => rep.running = n,
                "waiting" => rep.waiting = n,
                "done" => rep.done = n,
                "failed" => rep.failed = n,
                _ => rep.cancelled += n,
            }
        }
        // Window: the last THROUGHPUT_WINDOW_MS, or since the first job finished if later.
        let sql = format!(
            "SELECT COUNT(*), COALESCE(MIN(finished_at), {{NOW}}), {{NOW}} FROM jobs \
             WHERE state = 'done' AND finished_at >= {{NOW}} - {THROUGHPUT_WINDOW_MS}{filter_and}"
        );
        let mut q = sqlx::query(self.sql(&sql));
        if let Some(p) = pid {
            q = q.bind(p);
        }
        let r = q.fetch_one(&self.pool).await?;
        rep.done_recent = r.try_get(0)?;
        let first: i64 = r.try_get(1)?;
        let now: i64 = r.try_get(2)?;
        rep.window_ms = if rep.done_recent > 0 {
            (now - first).max(1000)
        } else {
            0
        };
        Ok(rep)
    }

    pub async fn population_id(&self, name: &str) -> Result<i64, StoreError> {
        sqlx::query("SELECT id FROM populations WHERE name = $1")
            .bind(name)
            .fetch_optional(&self.pool)
            .await?
            .map(|r| r.try_get(0))
            .transpose()?
            .ok_or_else(|| StoreError::NotFound {
                what: "population",
                id: name.into(),
            })
    }

    /// Reset failed and/or expired jobs to `queued` with a fresh attempt count.
    pub async fn requeue(&self, f: &RequeueFilter) -> Result<u64, StoreError> {
        if !f.failed && !f.expired {
            return Err(StoreError::Invalid {
                field: "states",
                value: "none".into(),
                allowed: "--failed and/or --expired",
            });
        }
        let mut tx = self.begin().await?;
        let mut conds = Vec::new();
        if f.failed {
            conds.push("state = 'failed'".to_string());
        }
        if f.expired {
            conds.push("(state = 'running' AND lease_expires_at < {NOW})".to_string());
        }
        let mut sql = format!(
            "UPDATE jobs SET state = 'queued', attempts = 0, lease_owner = NULL, lease_id = NULL, \
             lease_expires_at = NULL, finished_at = NULL WHERE ({})",
            conds.join(" OR ")
        );
        let pid = match &f.population {
            Some(n) => Some(self.population_id(n).await?),
            None => None,
        };
        if pid.is_some() {
            sql.push_str(" AND population_id = $1");
        }
        if f.job.is_some() {
            sql.push_str(if pid.is_some() {
                " AND id = $2"
            } else {
                " AND id = $1"
            });
        }
        sql.push_str(" RETURNING id, system_id");
        let mut q = sqlx::query(self.sql(&sql));
        if let Some(p) = pid {
            q = q.bind(p);
        }
        if let Some(j) = f.job {
            q = q.bind(j);
        }
        let rows = q.fetch_all(&mut *tx).await?;
        for r in &rows {
            let id: i64 = r.try_get(0)?;
            let sid: Option<i64> = r.try_get(1)?;
            self.event(&mut tx, id, "requeued", "popsynth requeue")
                .await?;
            if let Some(s) = sid {
                sqlx::query("UPDATE systems SET status = 'pending' WHERE id = $1")
                    .bind(s)
                    .execute(&mut *tx)
                    .await?;
            }
        }
        tx.commit().await?;
        Ok(rows.len() as u64)
    }

    /// Cancel one job and all its descendants (not yet finished). Returns how many changed.
    pub async fn cancel_job(&self, job_id: i64) -> Result<u64, StoreError> {
        let mut tx = self.begin().await?;
        let exists = sqlx::query("SELECT id FROM jobs WHERE id = $1")
            .bind(job_id)
            .fetch_optional(&mut *tx)
            .await?;
        if exists.is_none() {
            return Err(StoreError::NotFound {
                what: "job",
                id: job_id.to_string(),
            });
        }
        let n = self
            .cancel_where(
                &mut tx,
                "WITH RECURSIVE tree(id) AS (SELECT id FROM jobs WHERE id = $1 \
                 UNION ALL SELECT j.id FROM jobs j JOIN tree t ON j.parent_id = t.id) ",
                "id IN (SELECT id FROM tree)",
                job_id,
            )
            .await?;
        tx.commit().await?;
        Ok(n)
    }

    /// Cancel every unfinished job of a population.
    pub async fn cancel_population(&self, name: &str) -> Result<u64, StoreError> {
        let pid = self.population_id(name).await?;
        let mut tx = self.begin().await?;
        let n = self
            .cancel_where(&mut tx, "", "population_id = $1", pid)
            .await?;
        tx.commit().await?;
        Ok(n)
    }

    async fn cancel_where(
        &self,
        tx: &mut Transaction<'static, Any>,
        with: &str,
        cond: &str,
        arg: i64,
    ) -> Result<u64, StoreError> {
        let sql = format!(
            "{with}UPDATE jobs SET state = 'cancelled', finished_at = {{NOW}}, lease_expires_at = NULL \
             WHERE {cond} AND state IN ('queued', 'running', 'waiting') RETURNING id, system_id"
        );
        let rows = sqlx::query(self.sql(&sql))
            .bind(arg)
            .fetch_all(&mut **tx)
            .await?;
        for r in &rows {
            let id: i64 = r.try_get(0)?;
            let sid: Option<i64> = r.try_get(1)?;
            self.event(tx, id, "cancelled", "popsynth cancel").await?;
            self.child_ended(tx, id, "cancelled", None).await?;
            if let Some(s) = sid {
                sqlx::query(
                    "UPDATE systems SET status = 'cancelled' WHERE id = $1 AND status = 'pending'",
                )
                .bind(s)
                .execute(&mut **tx)
                .await?;
            }
        }
        Ok(rows.len() as u64)
    }

    /// The exact scene TOML of a system.
    pub async fn system_scene(&self, system_id: i64) -> Result<String, StoreError> {
        sqlx::query("SELECT scene FROM systems WHERE id = $1")
            .bind(system_id)
            .fetch_optional(&self.pool)
            .await?
            .map(|r| r.try_get(0))
            .transpose()?
            .ok_or_else(|| StoreError::NotFound {
                what: "system",
                id: system_id.to_string(),
            })
    }
}

/// File path of a `sqlite:` URL (without query parameters).
pub fn sqlite_path(url: &str) -> String {
    let rest = url.strip_prefix("sqlite:").unwrap_or(url);
    let rest = rest.strip_prefix("//").unwrap_or(rest);
    rest.split('?').next().unwrap_or("").to_string()
}

/// URL without its password, for messages.
pub fn redact(url: &str) -> String {
    if let Some((scheme, rest)) = url.split_once("://") {
        if let Some((auth, host)) = rest.split_once('@') {
            if let Some((user, _)) = auth.split_once(':') {
                return format!("{scheme}://{user}:***@{host}");
            }
        }
    }
    url.to_string()
}
