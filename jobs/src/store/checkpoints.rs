//! Checkpoints: the serialised run under the lease, the newest two kept.

use sqlx::{Any, Row, Transaction};

use super::{Checkpoint, CheckpointData, Lease, Store};
use crate::error::StoreError;

impl Store {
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
}
