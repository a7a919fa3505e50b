//! Versioned schema migrations, embedded in every binary and applied on open.
//!
//! A database whose newest applied version is above [`latest`] was written by a newer binary:
//! opening it fails instead of guessing at a schema this code does not know.

use sqlx::{AnyPool, AssertSqlSafe, Row};

use crate::backend::{Backend, Dialect};
use crate::error::StoreError;

struct Migration {
    version: i64,
    name: &'static str,
    sqlite: &'static str,
    postgres: &'static str,
}

const MIGRATIONS: &[Migration] = &[
    Migration {
        version: 1,
        name: "0001_jobs",
        sqlite: include_str!("../../migrations/sqlite/0001_jobs.sql"),
        postgres: include_str!("../../migrations/postgres/0001_jobs.sql"),
    },
    Migration {
        version: 2,
        name: "0002_outputs",
        sqlite: include_str!("../../migrations/sqlite/0002_outputs.sql"),
        postgres: include_str!("../../migrations/postgres/0002_outputs.sql"),
    },
    Migration {
        version: 3,
        name: "0003_formation",
        sqlite: include_str!("../../migrations/sqlite/0003_formation.sql"),
        postgres: include_str!("../../migrations/postgres/0003_formation.sql"),
    },
    Migration {
        version: 4,
        name: "0004_impacts",
        sqlite: include_str!("../../migrations/sqlite/0004_impacts.sql"),
        postgres: include_str!("../../migrations/postgres/0004_impacts.sql"),
    },
];

/// Newest schema version this binary knows.
pub fn latest() -> i64 {
    MIGRATIONS.last().map(|m| m.version).unwrap_or(0)
}

/// Apply missing migrations in one write transaction (serialised between processes by
/// `BEGIN IMMEDIATE` on SQLite and an advisory lock on PostgreSQL).
pub(crate) async fn apply(pool: &AnyPool, backend: Backend) -> Result<(), StoreError> {
    let d = Dialect::of(backend);
    let mut tx = d.begin(pool).await?;
    if backend == Backend::Postgres {
        sqlx::query("SELECT COUNT(*) FROM (SELECT pg_advisory_xact_lock(7415201)) AS l")
            .fetch_one(&mut *tx)
            .await?;
    }
    sqlx::query(
        "CREATE TABLE IF NOT EXISTS schema_migrations (version BIGINT PRIMARY KEY, \
         name TEXT NOT NULL, applied_at BIGINT NOT NULL)",
    )
    .execute(&mut *tx)
    .await?;
    let current: i64 = sqlx::query("SELECT COALESCE(MAX(version), 0) FROM schema_migrations")
        .fetch_one(&mut *tx)
        .await?
        .try_get(0)?;
    if current > latest() {
        tx.rollback().await?;
        return Err(StoreError::SchemaTooNew {
            db: current,
            binary: latest(),
        });
    }
    for m in MIGRATIONS.iter().filter(|m| m.version > current) {
        let text = match backend {
            Backend::Sqlite => m.sqlite,
            Backend::Postgres => m.postgres,
        };
        sqlx::raw_sql(AssertSqlSafe(text)).execute(&mut *tx).await?;
        sqlx::query(d.sql(
            "INSERT INTO schema_migrations (version, name, applied_at) VALUES ($1, $2, {NOW})",
        ))
        .bind(m.version)
        .bind(m.name)
        .execute(&mut *tx)
        .await?;
        tracing::info!(version = m.version, name = m.name, "applied migration");
    }
    tx.commit().await?;
    Ok(())
}
