//! Load: one population's `systems`, `planets`, `collisions` and `impacts` rows, read with
//! every column cast to its kind, so both back-ends (SQLite, PostgreSQL) give the same tables.

use anyhow::Result;
use jobs::Store;
use sqlx::{AssertSqlSafe, Row};

/// Column type of a result table.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    Int,
    Real,
    Text,
}

/// One cell, as read from the database.
#[derive(Clone, Debug, PartialEq)]
pub enum Cell {
    Null,
    Int(i64),
    Real(f64),
    Text(String),
}

impl Cell {
    /// The cell as a CSV field (also the text form of a number in [`Table::texts`]).
    pub fn csv(&self) -> String {
        match self {
            Cell::Null => String::new(),
            Cell::Int(v) => v.to_string(),
            // `{:?}` is the shortest representation that reads back to the same f64.
            Cell::Real(v) => format!("{v:?}"),
            Cell::Text(s) if s.contains([',', '"', '\n', '\r']) => {
                format!("\"{}\"", s.replace('"', "\"\""))
            }
            Cell::Text(s) => s.clone(),
        }
    }
}

/// Rows of one table with named columns.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Table {
    pub columns: Vec<String>,
    pub rows: Vec<Vec<Cell>>,
}

impl Table {
    fn col(&self, name: &str) -> usize {
        self.columns
            .iter()
            .position(|c| c == name)
            .unwrap_or_else(|| panic!("report table has no column {name}"))
    }

    /// Column `name` of every row as f64 (NaN where NULL or not a number).
    pub fn reals(&self, name: &str) -> Vec<f64> {
        let k = self.col(name);
        self.rows
            .iter()
            .map(|r| match &r[k] {
                Cell::Real(v) => *v,
                Cell::Int(v) => *v as f64,
                _ => f64::NAN,
            })
            .collect()
    }

    /// Column `name` of every row as text (empty where NULL).
    pub fn texts(&self, name: &str) -> Vec<String> {
        let k = self.col(name);
        self.rows
            .iter()
            .map(|r| match &r[k] {
                Cell::Text(s) => s.clone(),
                Cell::Null => String::new(),
                other => other.csv(),
            })
            .collect()
    }
}

const SYSTEM_COLUMNS: &[(&str, Kind)] = &[
    ("s.id", Kind::Int),
    ("s.idx", Kind::Int),
    ("s.status", Kind::Text),
    ("s.feh", Kind::Real),
    ("s.dust_to_gas", Kind::Real),
    ("s.disc_row", Kind::Int),
    ("s.disc_name", Kind::Text),
    ("s.disc_mass", Kind::Real),
    ("s.sigma0", Kind::Real),
    ("s.r_cutoff", Kind::Real),
    ("s.beta", Kind::Real),
    ("s.lifetime_target", Kind::Real),
    ("s.wind_rate", Kind::Real),
    ("s.lifetime_expected", Kind::Real),
    ("s.wind_clamp", Kind::Text),
    ("s.n_embryos", Kind::Int),
    ("s.t_end", Kind::Real),
    ("s.end_reason", Kind::Text),
    ("s.disc_lifetime", Kind::Real),
    ("s.n_planets", Kind::Int),
    ("s.n_collisions", Kind::Int),
    ("s.n_ejections", Kind::Int),
    ("s.n_star", Kind::Int),
    ("s.budget_error", Kind::Real),
    ("s.wall_seconds", Kind::Real),
];

const PLANET_COLUMNS: &[(&str, Kind)] = &[
    ("p.system_id", Kind::Int),
    ("s.idx AS system_idx", Kind::Int),
    ("p.idx", Kind::Int),
    ("p.name", Kind::Text),
    ("p.t_formed", Kind::Real),
    ("p.t_last", Kind::Real),
    ("p.m_core", Kind::Real),
    ("p.m_env", Kind::Real),
    ("p.m_total", Kind::Real),
    ("p.a", Kind::Real),
    ("p.e", Kind::Real),
    ("p.inc", Kind::Real),
    ("p.radius", Kind::Real),
    ("p.phase", Kind::Text),
    ("p.fate", Kind::Text),
    ("p.from_collision", Kind::Int),
];

const COLLISION_COLUMNS: &[(&str, Kind)] = &[
    ("c.system_id", Kind::Int),
    ("s.idx AS system_idx", Kind::Int),
    ("c.idx", Kind::Int),
    ("c.t", Kind::Real),
    ("c.target", Kind::Text),
    ("c.impactor", Kind::Text),
    ("c.m_target", Kind::Real),
    ("c.m_impactor", Kind::Real),
    ("c.v_ratio", Kind::Real),
    ("c.angle", Kind::Real),
    ("c.gamma", Kind::Real),
    ("c.regime", Kind::Text),
    ("c.m_largest", Kind::Real),
    ("c.m_second", Kind::Real),
    ("c.remnants", Kind::Text),
    ("c.debris", Kind::Real),
    ("c.envelope_lost", Kind::Real),
    ("c.model", Kind::Text),
    ("c.sph_decision", Kind::Text),
    ("c.sph_reason", Kind::Text),
];

/// `impacts` columns of the report (schema v4): the SPH job beside the collision model.
const IMPACT_COLUMNS: &[(&str, Kind)] = &[
    ("s.idx AS system_idx", Kind::Int),
    ("i.collision_key", Kind::Int),
    ("i.job_id", Kind::Int),
    ("i.mode", Kind::Text),
    ("i.status", Kind::Text),
    ("i.t", Kind::Real),
    ("i.m_target", Kind::Real),
    ("i.m_impactor", Kind::Real),
    ("i.gamma", Kind::Real),
    ("i.v_ratio", Kind::Real),
    ("i.angle", Kind::Real),
    ("i.particles", Kind::Int),
    ("i.pred_regime", Kind::Text),
    ("i.pred_m_largest", Kind::Real),
    ("i.pred_m_second", Kind::Real),
    ("i.regime", Kind::Text),
    ("i.m_largest", Kind::Real),
    ("i.m_second", Kind::Real),
    ("i.disc_mass", Kind::Real),
    ("i.escaping_mass", Kind::Real),
    ("i.applied", Kind::Text),
    ("i.wall_seconds", Kind::Real),
    ("i.updates_per_second", Kind::Real),
];

/// Output name of a select-list entry: `s.idx AS system_idx` → `system_idx`, `p.a` → `a`.
fn out_name(expr: &str) -> &str {
    match expr.rsplit_once(" AS ") {
        Some((_, alias)) => alias,
        None => expr.rsplit('.').next().unwrap_or(expr),
    }
}

/// `SELECT` of `cols` (each cast to its kind, so both back-ends decode the same types).
async fn select(store: &Store, cols: &[(&str, Kind)], rest: &str, pid: i64) -> Result<Table> {
    let list: Vec<String> = cols
        .iter()
        .map(|(e, k)| {
            let expr = e.split(" AS ").next().unwrap_or(e);
            let ty = match k {
                Kind::Int => "BIGINT",
                Kind::Real => "DOUBLE PRECISION",
                Kind::Text => "TEXT",
            };
            format!("CAST({expr} AS {ty})")
        })
        .collect();
    let sql = format!("SELECT {} {rest}", list.join(", "));
    let rows = sqlx::query(AssertSqlSafe(sql))
        .bind(pid)
        .fetch_all(store.pool())
        .await?;
    let mut t = Table {
        columns: cols.iter().map(|(e, _)| out_name(e).to_string()).collect(),
        rows: Vec::with_capacity(rows.len()),
    };
    for r in rows {
        let mut row = Vec::with_capacity(cols.len());
        for (i, (_, k)) in cols.iter().enumerate() {
            row.push(match k {
                Kind::Int => r
                    .try_get::<Option<i64>, _>(i)?
                    .map_or(Cell::Null, Cell::Int),
                Kind::Real => r
                    .try_get::<Option<f64>, _>(i)?
                    .map_or(Cell::Null, Cell::Real),
                Kind::Text => r
                    .try_get::<Option<String>, _>(i)?
                    .map_or(Cell::Null, Cell::Text),
            });
        }
        t.rows.push(row);
    }
    Ok(t)
}

/// One population's results as read from the database.
#[derive(Clone, Debug, PartialEq)]
pub struct Data {
    pub population: String,
    /// One row per system (ICs, end state, counts), by `idx`.
    pub systems: Table,
    /// Every body that ever existed, by system and `idx`.
    pub planets: Table,
    /// Every collision, by system and `idx`.
    pub collisions: Table,
    /// Every SPH job's impact, by system and collision (empty before schema v4).
    pub impacts: Table,
}

/// Read `population`'s systems, planets and collisions. Errors name the population (listing
/// those present) or the database.
pub async fn load(store: &Store, population: &str) -> Result<Data> {
    let pid = match store.population_id(population).await {
        Ok(id) => id,
        Err(jobs::StoreError::NotFound { .. }) => {
            let names: Vec<String> = sqlx::query("SELECT name FROM populations ORDER BY name")
                .fetch_all(store.pool())
                .await?
                .iter()
                .map(|r| r.try_get::<String, _>(0))
                .collect::<Result<_, _>>()?;
            anyhow::bail!(
                "unknown population {population:?} (present: {})",
                if names.is_empty() {
                    "none".to_string()
                } else {
                    names.join(", ")
                }
            );
        }
        Err(e) => return Err(e.into()),
    };
    let systems = select(
        store,
        SYSTEM_COLUMNS,
        "FROM systems s WHERE s.population_id = $1 ORDER BY s.idx",
        pid,
    )
    .await?;
    let planets = select(
        store,
        PLANET_COLUMNS,
        "FROM planets p JOIN systems s ON s.id = p.system_id \
         WHERE s.population_id = $1 ORDER BY s.idx, p.idx",
        pid,
    )
    .await?;
    let collisions = select(
        store,
        COLLISION_COLUMNS,
        "FROM collisions c JOIN systems s ON s.id = c.system_id \
         WHERE s.population_id = $1 ORDER BY s.idx, c.idx",
        pid,
    )
    .await?;
    let impacts = if store.check_version().await? >= 4 {
        select(
            store,
            IMPACT_COLUMNS,
            "FROM impacts i JOIN systems s ON s.id = i.system_id \
             WHERE i.population_id = $1 ORDER BY s.idx, i.collision_key",
            pid,
        )
        .await?
    } else {
        Table {
            columns: IMPACT_COLUMNS
                .iter()
                .map(|(e, _)| out_name(e).to_string())
                .collect(),
            rows: Vec::new(),
        }
    };
    Ok(Data {
        population: population.to_string(),
        systems,
        planets,
        collisions,
        impacts,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_cells_round_trip() {
        assert_eq!(Cell::Real(0.1).csv(), "0.1");
        assert_eq!(Cell::Real(1e-300).csv(), "1e-300");
        assert_eq!(Cell::Text("[1.0,2.0]".into()).csv(), "\"[1.0,2.0]\"");
        assert_eq!(Cell::Null.csv(), "");
        assert_eq!(out_name("s.idx AS system_idx"), "system_idx");
        assert_eq!(out_name("p.m_total"), "m_total");
    }
}
