//! Which database a URL names, and the few SQL fragments that differ between the two: the
//! clock, the transaction opener (`BEGIN IMMEDIATE` on SQLite, so every read-then-write
//! transaction takes the write lock up front and cannot deadlock on lock upgrade) and
//! `FOR UPDATE SKIP LOCKED` on PostgreSQL claims. All times are Unix epoch milliseconds taken
//! from the database clock, so nodes with skewed clocks agree on lease expiry.

use sqlx::{Any, AnyPool, AssertSqlSafe, Transaction};

use crate::error::StoreError;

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

/// SQL fragments that differ between back-ends.
#[derive(Clone, Debug)]
pub(crate) struct Dialect {
    now: &'static str,
    begin: &'static str,
    skip_locked: &'static str,
}

impl Dialect {
    pub(crate) fn of(b: Backend) -> Dialect {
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

    /// SQL with `{NOW}` (database clock, epoch ms) and `{SKIP}` filled in.
    pub(crate) fn sql(&self, template: &str) -> AssertSqlSafe<String> {
        AssertSqlSafe(
            template
                .replace("{NOW}", self.now)
                .replace("{SKIP}", self.skip_locked),
        )
    }

    /// A write transaction (`BEGIN IMMEDIATE` on SQLite).
    pub(crate) async fn begin(
        &self,
        pool: &AnyPool,
    ) -> Result<Transaction<'static, Any>, StoreError> {
        Ok(pool.begin_with(self.begin).await?)
    }
}
