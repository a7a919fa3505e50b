//! Parent and child jobs. A parent parks in `waiting` on a child; the child's end (done,
//! failed, cancelled) re-queues a waiting parent in the transaction that ends the child, so
//! nothing polls. The layer that creates children keeps rows of its own for them and plugs
//! them in through [`ChildRows`]; the generic lease code knows nothing else about it.

use sqlx::{Any, Row, Transaction};

use super::Store;
use crate::backend::Backend;
use crate::error::StoreError;

/// Rows the child layer keeps per child job (giant impacts: the `impacts` table). Implemented
/// for [`Store`] by that layer; called inside the transaction that claims or ends the job.
pub(crate) trait ChildRows {
    /// Scene TOML of a job without a system of its own, if the child layer holds one.
    async fn child_scene(
        &self,
        tx: &mut Transaction<'static, Any>,
        job_id: i64,
    ) -> Result<Option<String>, StoreError>;

    /// `job_id` ended without a result: `state` is `failed` (with its error) or `cancelled`.
    /// A no-op for a job that is not a child.
    async fn child_ended(
        &self,
        tx: &mut Transaction<'static, Any>,
        job_id: i64,
        state: &str,
        error: Option<&str>,
    ) -> Result<(), StoreError>;
}

impl Store {
    /// `job_id` ended `failed` or `cancelled` in `tx`: the child layer's rows follow and a
    /// parent waiting on it is re-queued, in the same transaction.
    pub(crate) async fn job_ended(
        &self,
        tx: &mut Transaction<'static, Any>,
        job_id: i64,
        state: &str,
        error: Option<&str>,
    ) -> Result<(), StoreError> {
        self.child_ended(tx, job_id, state, error).await?;
        self.wake_parent(tx, job_id).await
    }

    /// Serialises a parent parking with its children ending (PostgreSQL; SQLite's
    /// `BEGIN IMMEDIATE` already serialises every write transaction). Without it, under READ
    /// COMMITTED, a child ending while its parent parks could see the parent still running
    /// while the parent sees the child unfinished, and nobody would wake the parent. Taken
    /// first in the transaction, before any row lock, so it cannot deadlock with them.
    pub(crate) async fn lock_family(
        &self,
        tx: &mut Transaction<'static, Any>,
        parent: Option<i64>,
    ) -> Result<(), StoreError> {
        if let (Backend::Postgres, Some(p)) = (self.backend(), parent) {
            sqlx::query("SELECT COUNT(*) FROM (SELECT pg_advisory_xact_lock(7415202, CAST($1 AS INTEGER))) AS l")
                .bind(p)
                .fetch_one(&mut **tx)
                .await?;
        }
        Ok(())
    }

    /// The parent of `job_id`, if it has one.
    pub(crate) async fn parent_of(
        &self,
        tx: &mut Transaction<'static, Any>,
        job_id: i64,
    ) -> Result<Option<i64>, StoreError> {
        Ok(sqlx::query("SELECT parent_id FROM jobs WHERE id = $1")
            .bind(job_id)
            .fetch_optional(&mut **tx)
            .await?
            .map(|r| r.try_get::<Option<i64>, _>(0))
            .transpose()?
            .flatten())
    }

    /// Re-queues the waiting parent of an ended child (no-op otherwise).
    pub(crate) async fn wake_parent(
        &self,
        tx: &mut Transaction<'static, Any>,
        child: i64,
    ) -> Result<(), StoreError> {
        let woken = sqlx::query(
            "UPDATE jobs SET state = 'queued' WHERE state = 'waiting' AND id = \
             (SELECT parent_id FROM jobs WHERE id = $1 AND state IN ('done', 'failed', 'cancelled')) \
             RETURNING id, (SELECT kind FROM jobs WHERE id = $1)",
        )
        .bind(child)
        .fetch_optional(&mut **tx)
        .await?;
        let Some(r) = woken else {
            return Ok(());
        };
        let parent: i64 = r.try_get(0)?;
        let kind: String = r.try_get(1)?;
        self.event(tx, parent, "requeued", &format!("{kind} job {child} ended"))
            .await
    }
}
