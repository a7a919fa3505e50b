//! Leases: claim (after reclaiming expired leases), fencing, heartbeat, release and failed
//! attempts. Every write a worker makes is fenced by its lease id.

use sqlx::any::AnyRow;
use sqlx::{Any, Row, Transaction};

use super::{AfterFailure, ChildRows, Claim, Lease, Store};
use crate::error::StoreError;

impl Store {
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
            // A child job's scene is in the child layer's rows.
            None => self.child_scene(&mut tx, job_id).await?,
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
                self.job_ended(tx, id, "failed", Some(&err)).await?;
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
            self.job_ended(&mut tx, lease.job_id, "failed", Some(message))
                .await?;
            AfterFailure::Failed
        } else {
            AfterFailure::Requeued
        };
        tx.commit().await?;
        Ok(after)
    }
}
