//! Completion: results, provenance and the `done` transition in one fenced transaction.

use sqlx::{Any, Row, Transaction};

use super::{Completion, Lease, Store};
use crate::error::StoreError;

impl Store {
    /// Results, provenance and the `done` transition in one transaction under the lease.
    /// A retry after a lost acknowledgement is recognised (job done under this same lease).
    pub async fn complete(&self, lease: &Lease, c: &Completion) -> Result<(), StoreError> {
        if let Some(tx) = self.finish(lease, c).await? {
            tx.commit().await?;
        }
        Ok(())
    }

    /// The writes of [`Store::complete`] in a transaction left open for the caller's own rows
    /// of the job (an SPH child's outcome); `None` when this lease has completed the job
    /// already (a retry: nothing to write).
    pub(crate) async fn finish(
        &self,
        lease: &Lease,
        c: &Completion,
    ) -> Result<Option<Transaction<'static, Any>>, StoreError> {
        let mut tx = self.begin().await?;
        let parent = self.parent_of(&mut tx, lease.job_id).await?;
        self.lock_family(&mut tx, parent).await?;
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
                    return Ok(None);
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
        self.wake_parent(&mut tx, lease.job_id).await?;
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
        Ok(Some(tx))
    }
}
