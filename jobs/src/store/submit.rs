//! Submission: a population with one system row and one queued job per scene.

use sqlx::{Any, AssertSqlSafe, Row, Transaction};

use super::{NewPopulation, NewSystem, Store, SubmitOutcome};
use crate::error::StoreError;
use crate::formation::SampledIc;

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
}
