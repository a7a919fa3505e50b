//! Opening a store by URL (pool, SQLite pragmas, migrations) and the schema version check.

use std::time::Duration;

use sqlx::any::AnyPoolOptions;
use sqlx::Row;

use super::Store;
use crate::backend::{Backend, Dialect};
use crate::error::StoreError;
use crate::migrate;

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
            _ => migrate::apply(&store.pool, backend).await?,
        }
        Ok(store)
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
