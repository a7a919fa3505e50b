//! The coordinator's side: status, requeue, cancel and look-ups by name or id.

use sqlx::{Any, AssertSqlSafe, Row, Transaction};

use super::{RequeueFilter, StatusReport, Store, THROUGHPUT_WINDOW_MS};
use crate::error::StoreError;

impl Store {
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
            self.job_ended(tx, id, "cancelled", None).await?;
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
