//! Read-only SQL for users (`popsynth query`).
//!
//! Layers, each sufficient on its own for the common cases:
//! 1. a lexical check: exactly one statement, starting with SELECT, WITH or VALUES, and none
//!    of ATTACH, DETACH, VACUUM, PRAGMA or a data/schema-changing keyword outside literals;
//! 2. SQLite: opened `SQLITE_OPEN_READ_ONLY` (never creates a file) with `query_only`, and the
//!    prepared statement must satisfy `sqlite3_stmt_readonly` (rusqlite `Statement::readonly`),
//!    which `mode=ro` alone does not give: `VACUUM INTO` and `ATTACH` + `INSERT` still write;
//! 3. PostgreSQL: a `READ ONLY` transaction with a statement timeout, always rolled back, and
//!    the statement wrapped as a sub-select (which PostgreSQL refuses for anything but a query).

use std::time::Duration;

use serde_json::Value;
use sqlx::{AssertSqlSafe, Row};

use crate::backend::Backend;
use crate::error::StoreError;
use crate::store::{sqlite_path, OpenMode, Store};

/// Why a query was refused or failed.
#[derive(Debug, thiserror::Error)]
pub enum QueryError {
    #[error("refused: {0}; `popsynth query` runs exactly one read-only statement (SELECT, WITH or VALUES)")]
    Refused(String),
    #[error("SQLite file {0:?} does not exist")]
    NoFile(String),
    #[error("SQLite: {0}")]
    Sqlite(#[from] rusqlite::Error),
    #[error(transparent)]
    Store(#[from] StoreError),
}

/// Rows of a query result: column names and JSON values in column order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct QueryOutput {
    pub columns: Vec<String>,
    pub rows: Vec<Vec<Value>>,
}

const FORBIDDEN: &[&str] = &[
    "ATTACH",
    "DETACH",
    "VACUUM",
    "PRAGMA",
    "INSERT",
    "UPDATE",
    "DELETE",
    "REPLACE",
    "UPSERT",
    "CREATE",
    "DROP",
    "ALTER",
    "REINDEX",
    "TRUNCATE",
    "GRANT",
    "REVOKE",
    "COPY",
    "BEGIN",
    "COMMIT",
    "ROLLBACK",
    "SAVEPOINT",
    "RELEASE",
    "LOCK",
    "CALL",
    "DO",
    "SET",
    "RESET",
    "LISTEN",
    "NOTIFY",
    "PREPARE",
    "EXECUTE",
    "DEALLOCATE",
    "REFRESH",
    "CLUSTER",
    "COMMENT",
    "SECURITY",
    "LOAD",
    "IMPORT",
    "MERGE",
];

/// Lexical check; returns the statement without a trailing `;`.
pub fn check_sql(sql: &str) -> Result<String, QueryError> {
    let b = sql.as_bytes();
    let mut words: Vec<String> = Vec::new();
    let mut end_of_statement: Option<usize> = None;
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        if c == b'-' && b.get(i + 1) == Some(&b'-') {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
            continue;
        }
        if c == b'/' && b.get(i + 1) == Some(&b'*') {
            i += 2;
            while i + 1 < b.len() && !(b[i] == b'*' && b[i + 1] == b'/') {
                i += 1;
            }
            i += 2;
            continue;
        }
        if c.is_ascii_whitespace() {
            i += 1;
            continue;
        }
        if end_of_statement.is_some() {
            return Err(QueryError::Refused("more than one statement".into()));
        }
        match c {
            b'\'' | b'"' | b'`' | b'[' => {
                let close = if c == b'[' { b']' } else { c };
                i += 1;
                while i < b.len() {
                    if b[i] == close {
                        // A doubled quote is an escaped quote.
                        if close != b']' && b.get(i + 1) == Some(&close) {
                            i += 2;
                            continue;
                        }
                        break;
                    }
                    i += 1;
                }
                i += 1;
            }
            b';' => {
                end_of_statement = Some(i);
                i += 1;
            }
            c if c.is_ascii_alphabetic() || c == b'_' => {
                let s = i;
                while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_' || b[i] == b'$')
                {
                    i += 1;
                }
                words.push(sql[s..i].to_ascii_uppercase());
            }
            _ => i += 1,
        }
    }
    let first = words
        .first()
        .ok_or_else(|| QueryError::Refused("empty statement".into()))?;
    if !matches!(first.as_str(), "SELECT" | "WITH" | "VALUES") {
        return Err(QueryError::Refused(format!(
            "statement starts with {first}"
        )));
    }
    if let Some(w) = words.iter().find(|w| FORBIDDEN.contains(&w.as_str())) {
        return Err(QueryError::Refused(format!("{w} is not allowed")));
    }
    Ok(match end_of_statement {
        Some(e) => sql[..e].to_string(),
        None => sql.to_string(),
    })
}

/// Run one read-only statement against the database at `url`.
pub async fn run(url: &str, sql: &str, timeout: Duration) -> Result<QueryOutput, QueryError> {
    let stmt = check_sql(sql)?;
    match Backend::from_url(url)? {
        Backend::Sqlite => {
            let path = sqlite_path(url);
            let t = timeout;
            tokio::task::spawn_blocking(move || run_sqlite(&path, &stmt, t))
                .await
                .map_err(|e| QueryError::Refused(format!("query thread failed: {e}")))?
        }
        Backend::Postgres => run_postgres(url, &stmt, timeout).await,
    }
}

fn run_sqlite(path: &str, sql: &str, timeout: Duration) -> Result<QueryOutput, QueryError> {
    use rusqlite::{types::ValueRef, OpenFlags};
    if !std::path::Path::new(path).exists() {
        return Err(QueryError::NoFile(path.into()));
    }
    let conn = rusqlite::Connection::open_with_flags(
        path,
        OpenFlags::SQLITE_OPEN_READ_ONLY | OpenFlags::SQLITE_OPEN_NO_MUTEX,
    )?;
    conn.busy_timeout(timeout)?;
    conn.pragma_update(None, "query_only", true)?;
    let version: i64 = conn
        .query_row(
            "SELECT COALESCE(MAX(version), 0) FROM schema_migrations",
            [],
            |r| r.get(0),
        )
        .map_err(|_| StoreError::NoSchema)?;
    if version > crate::migrate::latest() {
        return Err(StoreError::SchemaTooNew {
            db: version,
            binary: crate::migrate::latest(),
        }
        .into());
    }
    let mut st = conn.prepare(sql)?;
    if !st.readonly() {
        return Err(QueryError::Refused(
            "SQLite reports the statement as writing".into(),
        ));
    }
    let columns: Vec<String> = st.column_names().map(|s| s.to_string()).collect();
    let n = columns.len();
    let mut rows = Vec::new();
    let mut q = st.query([])?;
    while let Some(r) = q.next()? {
        let mut row = Vec::with_capacity(n);
        for i in 0..n {
            row.push(match r.get_ref(i)? {
                ValueRef::Null => Value::Null,
                ValueRef::Integer(v) => Value::from(v),
                ValueRef::Real(v) => serde_json::Number::from_f64(v)
                    .map(Value::Number)
                    .unwrap_or(Value::Null),
                ValueRef::Text(t) => Value::String(String::from_utf8_lossy(t).into_owned()),
                ValueRef::Blob(b) => Value::String(format!("<{} bytes>", b.len())),
            });
        }
        rows.push(row);
    }
    Ok(QueryOutput { columns, rows })
}

async fn run_postgres(url: &str, sql: &str, timeout: Duration) -> Result<QueryOutput, QueryError> {
    let store = Store::open(url, OpenMode::ReadOnly, 1).await?;
    let mut tx = store.pool().begin().await.map_err(StoreError::from)?;
    sqlx::query("SET TRANSACTION READ ONLY")
        .execute(&mut *tx)
        .await
        .map_err(StoreError::from)?;
    sqlx::query(AssertSqlSafe(format!(
        "SET LOCAL statement_timeout = {}",
        timeout.as_millis().max(1)
    )))
    .execute(&mut *tx)
    .await
    .map_err(StoreError::from)?;
    // The wrapper turns every row into ordered JSON text, so any column type prints.
    let wrapped = format!("SELECT CAST(row_to_json(q) AS TEXT) FROM ({sql}\n) AS q");
    let rows = sqlx::query(AssertSqlSafe(wrapped))
        .fetch_all(&mut *tx)
        .await
        .map_err(StoreError::from)?;
    tx.rollback().await.map_err(StoreError::from)?;
    store.close().await;
    let mut out = QueryOutput::default();
    for r in rows {
        let text: String = r.try_get(0).map_err(StoreError::from)?;
        let obj: Ordered = serde_json::from_str(&text)
            .map_err(|e| QueryError::Refused(format!("unreadable row JSON: {e}")))?;
        if out.columns.is_empty() {
            out.columns = obj.0.iter().map(|(k, _)| k.clone()).collect();
        }
        out.rows.push(obj.0.into_iter().map(|(_, v)| v).collect());
    }
    Ok(out)
}

/// A JSON object with its key order kept (serde_json's map sorts keys).
struct Ordered(Vec<(String, Value)>);

impl<'de> serde::Deserialize<'de> for Ordered {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = Ordered;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a JSON object")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                mut m: A,
            ) -> Result<Ordered, A::Error> {
                let mut v = Vec::new();
                while let Some((k, val)) = m.next_entry::<String, Value>()? {
                    v.push((k, val));
                }
                Ok(Ordered(v))
            }
        }
        d.deserialize_map(V)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lexical_check() {
        assert_eq!(check_sql("SELECT 1;").unwrap(), "SELECT 1");
        assert!(check_sql("  -- c\n select 'a;b' /* ; */ ;  -- tail").is_ok());
        assert!(check_sql("WITH x AS (SELECT 1) SELECT * FROM x").is_ok());
        assert!(
            check_sql("SELECT \"update\" FROM t").is_ok(),
            "quoted identifiers are fine"
        );
        for bad in [
            "SELECT 1; SELECT 2",
            "SELECT 1; DROP TABLE jobs",
            "VACUUM INTO '/tmp/x.db'",
            "ATTACH DATABASE '/tmp/x.db' AS x",
            "DELETE FROM jobs",
            "WITH x AS (SELECT 1) DELETE FROM jobs",
            "PRAGMA journal_mode = DELETE",
            "",
            "  -- only a comment",
        ] {
            assert!(
                matches!(check_sql(bad), Err(QueryError::Refused(_))),
                "{bad:?}"
            );
        }
    }

    #[test]
    fn ordered_keys() {
        let o: Ordered = serde_json::from_str(r#"{"z":1,"a":[2],"m":null}"#).unwrap();
        assert_eq!(
            o.0.iter().map(|(k, _)| k.as_str()).collect::<Vec<_>>(),
            ["z", "a", "m"]
        );
    }
}
