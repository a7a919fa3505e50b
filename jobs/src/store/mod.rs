//! The job store: one code path over SQLite and PostgreSQL (sqlx `Any`, runtime queries;
//! what differs between them is in [`crate::backend`]).
//!
//! By concern: `types` (the values taken and given), `open` (URL, pool, schema version),
//! `submit`, `lease` (claim, reclaim of expired leases, fencing, heartbeat, release,
//! failure), `family` (parent and child jobs: the family lock, waking a parent, the hook the
//! child layer plugs into), `checkpoints`, `completion` and `admin` (status, requeue,
//! cancel, look-ups).

mod admin;
mod checkpoints;
mod completion;
mod family;
mod lease;
mod open;
mod submit;
mod types;

pub(crate) use family::ChildRows;
pub use open::{redact, sqlite_path, OpenMode};
pub use types::{
    AfterFailure, BodyRow, Checkpoint, CheckpointData, Claim, Completion, EventRow, Lease,
    NewPopulation, NewSystem, OutputRow, RequeueFilter, StatusReport, SubmitOutcome,
    THROUGHPUT_WINDOW_MS,
};

use sqlx::{Any, AnyPool, AssertSqlSafe, Transaction};

use crate::backend::{Backend, Dialect};
use crate::error::StoreError;

/// The store.
#[derive(Clone, Debug)]
pub struct Store {
    pool: AnyPool,
    backend: Backend,
    d: Dialect,
}

impl Store {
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
        self.d.sql(template)
    }

    /// A write transaction (`BEGIN IMMEDIATE` on SQLite).
    pub(crate) async fn begin(&self) -> Result<Transaction<'static, Any>, StoreError> {
        self.d.begin(&self.pool).await
    }

    /// Appends to a job's history (`job_events`).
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
}
