//! `popsynth report --db URL --population NAME --out DIR [--json]`: plots, CSV tables and a
//! summary of one population's formation results (`systems`, `planets` and `collisions`,
//! schema v3; units as in `migrations/*/0003_formation.sql`: M⊕, AU, degrees, years) and of
//! its SPH impacts (`impacts`, schema v4): SPH against collision-model largest remnants and
//! regime agreement.
//!
//! Everything is read before anything is written, so an unknown population or an unreachable
//! database leaves `DIR` untouched.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use jobs::{OpenMode, Store};
use serde_json::{json, Value};
use sqlx::{AssertSqlSafe, Row};

use plot::{self, ColorPoint, Scale, Stack};

/// Planet classes by total mass m, M⊕: (name, lo, hi) with lo < m ≤ hi. Giants are above
/// 100 M⊕, super-Earths 1–10 M⊕ (the README's SQL uses the same bounds).
pub const CLASSES: [(&str, f64, f64); 4] = [
    ("giants", 100.0, f64::INFINITY),
    ("intermediate", 10.0, 100.0),
    ("super_earths", 1.0, 10.0),
    ("sub_earths", f64::NEG_INFINITY, 1.0),
];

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
    fn csv(&self) -> String {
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

    fn write_csv(&self, path: &Path) -> Result<()> {
        let header: Vec<&str> = self.columns.iter().map(String::as_str).collect();
        let rows: Vec<Vec<String>> = self
            .rows
            .iter()
            .map(|r| r.iter().map(Cell::csv).collect())
            .collect();
        plot::write_csv(path, &header, &rows)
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

/// Counts that summarise a population.
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    pub population: String,
    /// Systems by `systems.status` (pending, done, failed, cancelled).
    pub systems: BTreeMap<String, u64>,
    /// Latest end time over finished systems, yr (0 if none).
    pub t_max: f64,
    /// Surviving planets by class ([`CLASSES`]).
    pub classes: BTreeMap<String, u64>,
    /// Every body by fate.
    pub fates: BTreeMap<String, u64>,
    /// Collisions by regime.
    pub regimes: BTreeMap<String, u64>,
    /// Surviving planets.
    pub survivors: u64,
    /// Collisions.
    pub collisions: u64,
    /// Compute time summed over systems, s.
    pub wall_seconds: f64,
    /// SPH jobs by status (queued, done, failed, cancelled).
    pub impacts: BTreeMap<String, u64>,
    /// Done SPH jobs whose regime class is the collision model's.
    pub impacts_agree: u64,
    /// Done SPH jobs by "collision-model regime → SPH regime".
    pub impact_pairs: BTreeMap<String, u64>,
}

/// Class of a planet of `m` M⊕.
pub fn class_of(m: f64) -> &'static str {
    CLASSES
        .iter()
        .find(|(_, lo, hi)| m > *lo && m <= *hi)
        .map_or("sub_earths", |c| c.0)
}

fn count<'a>(keys: impl Iterator<Item = &'a str>) -> BTreeMap<String, u64> {
    let mut m = BTreeMap::new();
    for k in keys {
        *m.entry(k.to_string()).or_insert(0) += 1;
    }
    m
}

/// Summary counts of `d`.
pub fn summarise(d: &Data) -> Summary {
    let status = d.systems.texts("status");
    let t_max = d
        .systems
        .reals("t_end")
        .iter()
        .zip(&status)
        .filter(|(t, s)| s.as_str() == "done" && t.is_finite())
        .map(|(t, _)| *t)
        .fold(0.0, f64::max);
    let mut systems = count(status.iter().map(String::as_str));
    for s in ["pending", "done", "failed"] {
        systems.entry(s.to_string()).or_insert(0);
    }
    let fate = d.planets.texts("fate");
    let mass = d.planets.reals("m_total");
    let mut classes: BTreeMap<String, u64> = CLASSES.iter().map(|c| (c.0.into(), 0)).collect();
    for (m, _) in mass
        .iter()
        .zip(&fate)
        .filter(|(_, f)| f.as_str() == "survived")
    {
        *classes.entry(class_of(*m).into()).or_insert(0) += 1;
    }
    let survivors = fate.iter().filter(|f| f.as_str() == "survived").count() as u64;
    let regimes = count(d.collisions.texts("regime").iter().map(String::as_str));
    let (st, pred, sph) = (
        d.impacts.texts("status"),
        d.impacts.texts("pred_regime"),
        d.impacts.texts("regime"),
    );
    let done: Vec<usize> = (0..st.len()).filter(|&i| st[i] == "done").collect();
    let pairs: Vec<String> = done
        .iter()
        .map(|&i| format!("{} → {}", pred[i], sph[i]))
        .collect();
    Summary {
        impacts: count(st.iter().map(String::as_str)),
        impacts_agree: done.iter().filter(|&&i| pred[i] == sph[i]).count() as u64,
        impact_pairs: count(pairs.iter().map(String::as_str)),
        population: d.population.clone(),
        systems,
        t_max,
        classes,
        fates: count(fate.iter().map(String::as_str)),
        regimes,
        survivors,
        collisions: d.collisions.rows.len() as u64,
        wall_seconds: d
            .systems
            .reals("wall_seconds")
            .iter()
            .filter(|v| v.is_finite())
            .fold(0.0, |a, b| a + b),
    }
}

/// Time span for plot messages: `0–2e4 yr`.
pub fn span(t: f64) -> String {
    let t = if t >= 1e4 {
        let s = format!("{t:.2e}");
        // 2.00e4 → 2e4, 1.50e5 → 1.5e5
        match s.split_once('e') {
            Some((m, e)) => format!("{}e{e}", m.trim_end_matches('0').trim_end_matches('.')),
            None => s,
        }
    } else {
        format!("{}", t.round())
    };
    format!("0–{t} yr")
}

impl Summary {
    /// JSON form (`--json`).
    pub fn to_json(&self, files: &[PathBuf]) -> Value {
        json!({
            "population": self.population,
            "systems": self.systems,
            "t_max": self.t_max,
            "survivors": self.survivors,
            "classes": self.classes,
            "class_bounds_m_earth": CLASSES
                .iter()
                .map(|(n, lo, hi)| {
                    let b = |v: &f64| if v.is_finite() { json!(v) } else { Value::Null };
                    json!({"class": n, "above": b(lo), "up_to": b(hi)})
                })
                .collect::<Vec<_>>(),
            "fates": self.fates,
            "collisions": self.collisions,
            "regimes": self.regimes,
            "wall_seconds": self.wall_seconds,
            "impacts": self.impacts,
            "impacts_done": self.impact_pairs.values().sum::<u64>(),
            "impacts_regimes_agree": self.impacts_agree,
            "impact_regime_pairs": self.impact_pairs,
            "files": files.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
        })
    }

    /// A few lines for people.
    pub fn render(&self) -> String {
        let list = |m: &BTreeMap<String, u64>| {
            if m.is_empty() {
                "none".to_string()
            } else {
                m.iter()
                    .map(|(k, v)| format!("{k} {v}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            }
        };
        let total: u64 = self.systems.values().sum();
        let c = |k: &str| self.classes.get(k).copied().unwrap_or(0);
        format!(
            "population {:?}: {total} systems ({}), finished systems span {}, compute {:.1} s\n\
             surviving planets {}: giants (> 100 M⊕) {}, 10–100 M⊕ {}, super-Earths (1–10 M⊕) {}, \
             up to 1 M⊕ {}\n\
             bodies by fate: {}\n\
             collisions {}: {}\n\
             SPH impacts: {}; regimes agree with the collision model in {} of {} done ({})",
            self.population,
            list(&self.systems),
            span(self.t_max),
            self.wall_seconds,
            self.survivors,
            c("giants"),
            c("intermediate"),
            c("super_earths"),
            c("sub_earths"),
            list(&self.fates),
            self.collisions,
            list(&self.regimes),
            list(&self.impacts),
            self.impacts_agree,
            self.impact_pairs.values().sum::<u64>(),
            list(&self.impact_pairs),
        )
    }

    fn csv_rows(&self) -> Vec<Vec<String>> {
        let mut rows = Vec::new();
        let mut push = |k: String, v: String| rows.push(vec![k, v]);
        push(
            "systems".into(),
            self.systems.values().sum::<u64>().to_string(),
        );
        for (k, v) in &self.systems {
            push(format!("systems_{k}"), v.to_string());
        }
        push("t_max_yr".into(), format!("{:?}", self.t_max));
        push("planets_survived".into(), self.survivors.to_string());
        for (n, _, _) in CLASSES {
            push(format!("planets_{n}"), self.classes[n].to_string());
        }
        for (k, v) in &self.fates {
            push(format!("bodies_{k}"), v.to_string());
        }
        push("collisions".into(), self.collisions.to_string());
        for (k, v) in &self.regimes {
            push(format!("collisions_{k}"), v.to_string());
        }
        push("wall_seconds".into(), format!("{:?}", self.wall_seconds));
        for (k, v) in &self.impacts {
            push(format!("impacts_{k}"), v.to_string());
        }
        push(
            "impacts_regimes_agree".into(),
            self.impacts_agree.to_string(),
        );
        rows
    }
}

/// Decade bins of target mass, M⊕: labels and the bin of each collision.
fn mass_bins(m: &[f64]) -> (Vec<String>, Vec<usize>) {
    let finite: Vec<f64> = m
        .iter()
        .copied()
        .filter(|v| *v > 0.0 && v.is_finite())
        .collect();
    if finite.is_empty() {
        return (Vec::new(), Vec::new());
    }
    let lo = finite
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min)
        .log10()
        .floor() as i32;
    let hi = finite.iter().copied().fold(0.0, f64::max).log10().floor() as i32;
    let label = |e: i32| {
        let f = |e: i32| plot_number(10f64.powi(e));
        format!("{}–{}", f(e), f(e + 1))
    };
    let labels = (lo..=hi).map(label).collect();
    let bins = m
        .iter()
        .map(|v| {
            let e = if *v > 0.0 && v.is_finite() {
                v.log10().floor() as i32
            } else {
                lo
            };
            (e.clamp(lo, hi) - lo) as usize
        })
        .collect();
    (labels, bins)
}

fn plot_number(v: f64) -> String {
    if (1e-3..1e5).contains(&v) {
        let s = format!("{v:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        format!("{v:.0e}")
    }
}

/// What a plot with nothing to show says: `no collisions in 0–1e5 yr`, or that no system
/// has finished.
pub fn empty_message(done: u64, what: &str, t_max: f64) -> String {
    if done == 0 {
        "no finished systems yet".to_string()
    } else {
        format!("no {what} in {}", span(t_max))
    }
}

/// Regimes in a fixed order (the collision model's), then any others by name.
const REGIME_ORDER: [&str; 6] = [
    "perfect_merge",
    "graze_and_merge",
    "hit_and_run",
    "disruption",
    "super_catastrophic",
    "envelope_merge",
];

/// Write the plots and tables of `d` into `out` (created if missing); returns the files.
pub fn write(d: &Data, s: &Summary, out: &Path) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let mut files = Vec::new();
    let done = s.systems.get("done").copied().unwrap_or(0);
    let nothing = |what: &str| empty_message(done, what, s.t_max);

    // Mass against semi-major axis of the survivors, coloured by envelope fraction.
    let fate = d.planets.texts("fate");
    let (m, a, env) = (
        d.planets.reals("m_total"),
        d.planets.reals("a"),
        d.planets.reals("m_env"),
    );
    let points: Vec<ColorPoint> = (0..fate.len())
        .filter(|&i| fate[i] == "survived")
        .map(|i| ColorPoint {
            x: a[i],
            y: m[i],
            c: if m[i] > 0.0 { env[i] / m[i] } else { f64::NAN },
        })
        .collect();
    let p = out.join("mass_a.png");
    plot::scatter_plot(
        &p,
        &if done == 0 {
            format!("{}: surviving planets", d.population)
        } else {
            format!(
                "{}: {} surviving planets of {} systems, {}",
                d.population,
                points.len(),
                done,
                span(s.t_max)
            )
        },
        "semi-major axis a (AU)",
        "total mass (M⊕)",
        (Scale::Log, Scale::Log),
        &points,
        "envelope fraction M_env / M_total",
        (0.0, 1.0),
        &nothing("surviving planets"),
    )?;
    files.push(p);

    // Collision regimes by target mass.
    let (labels, bins) = mass_bins(&d.collisions.reals("m_target"));
    let regime = d.collisions.texts("regime");
    let mut names: Vec<String> = REGIME_ORDER
        .iter()
        .filter(|r| regime.iter().any(|x| x == *r))
        .map(|r| r.to_string())
        .collect();
    for r in &regime {
        if !names.contains(r) {
            names.push(r.clone());
        }
    }
    let stacks: Vec<Stack> = names
        .iter()
        .map(|n| {
            let mut values = vec![0.0; labels.len()];
            for (r, b) in regime.iter().zip(&bins) {
                if r == n {
                    values[*b] += 1.0;
                }
            }
            Stack {
                name: n.clone(),
                values,
            }
        })
        .collect();
    let p = out.join("collision_regimes.png");
    plot::stacked_bar_chart(
        &p,
        &if done == 0 {
            format!("{}: collision regimes by target mass", d.population)
        } else {
            format!(
                "{}: {} collision{} by regime and target mass, {}",
                d.population,
                regime.len(),
                if regime.len() == 1 { "" } else { "s" },
                span(s.t_max)
            )
        },
        "target mass (M⊕)",
        "collisions",
        &labels,
        &stacks,
        &nothing("collisions"),
    )?;
    files.push(p);
    let p = out.join("collision_regimes.csv");
    let mut header = vec!["target_mass_m_earth"];
    header.extend(names.iter().map(String::as_str));
    let rows: Vec<Vec<String>> = labels
        .iter()
        .enumerate()
        .map(|(i, l)| {
            let mut r = vec![l.replace('–', "-")];
            r.extend(stacks.iter().map(|s| format!("{}", s.values[i])));
            r
        })
        .collect();
    plot::write_csv(&p, &header, &rows)?;
    files.push(p);

    // SPH against the collision model: largest remnants of the done SPH jobs.
    let (st, v) = (d.impacts.texts("status"), d.impacts.reals("v_ratio"));
    let (pred, lr) = (
        d.impacts.reals("pred_m_largest"),
        d.impacts.reals("m_largest"),
    );
    let points: Vec<ColorPoint> = (0..st.len())
        .filter(|&i| st[i] == "done")
        .map(|i| ColorPoint {
            x: pred[i],
            y: lr[i],
            c: v[i],
        })
        .collect();
    let p = out.join("impacts_m_largest.png");
    plot::scatter_plot(
        &p,
        &format!(
            "{}: largest remnant, SPH against the collision model ({} impacts, regimes agree in {})",
            d.population,
            points.len(),
            s.impacts_agree
        ),
        "collision model M_lr (M⊕)",
        "SPH M_lr (M⊕)",
        (Scale::Log, Scale::Log),
        &points,
        "v_imp / v_esc",
        (1.0, 3.0),
        &if s.impacts.is_empty() {
            "no SPH impact: the population's [sph] mode is off or no collision qualified".into()
        } else {
            "no SPH job done yet".to_string()
        },
    )?;
    files.push(p);
    let p = out.join("impacts.csv");
    d.impacts.write_csv(&p)?;
    files.push(p);

    let p = out.join("systems.csv");
    d.systems.write_csv(&p)?;
    files.push(p);
    let survivors = Table {
        columns: d.planets.columns.clone(),
        rows: d
            .planets
            .rows
            .iter()
            .zip(&fate)
            .filter(|(_, f)| f.as_str() == "survived")
            .map(|(r, _)| r.clone())
            .collect(),
    };
    let p = out.join("planets.csv");
    survivors.write_csv(&p)?;
    files.push(p);
    let p = out.join("collisions.csv");
    d.collisions.write_csv(&p)?;
    files.push(p);
    let p = out.join("summary.csv");
    plot::write_csv(&p, &["quantity", "value"], &s.csv_rows())?;
    files.push(p);
    Ok(files)
}

/// Load, write and summarise; returns the summary and the files written.
pub async fn report(db: &str, population: &str, out: &Path) -> Result<(Summary, Vec<PathBuf>)> {
    let store = Store::open(db, OpenMode::ReadOnly, 1).await?;
    let data = load(&store, population).await;
    store.close().await;
    let data = data?;
    let summary = summarise(&data);
    let files = write(&data, &summary, out)?;
    Ok((summary, files))
}

/// `popsynth report`.
pub fn run(db: &str, population: &str, out: &Path, json: bool) -> Result<()> {
    let rt = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()?;
    let (summary, files) = rt.block_on(report(db, population, out))?;
    if json {
        println!("{}", summary.to_json(&files));
    } else {
        println!("{}", summary.render());
        println!("wrote {} files to {}", files.len(), out.display());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn classes_and_spans() {
        assert_eq!(class_of(318.0), "giants");
        assert_eq!(class_of(100.0), "intermediate");
        assert_eq!(class_of(17.0), "intermediate");
        assert_eq!(class_of(1.0), "sub_earths");
        assert_eq!(class_of(10.0), "super_earths");
        assert_eq!(class_of(1.01), "super_earths");
        assert_eq!(class_of(0.0123), "sub_earths");
        assert_eq!(span(2e4), "0–2e4 yr");
        assert_eq!(span(1.5e5), "0–1.5e5 yr");
        assert_eq!(span(3000.0), "0–3000 yr");
        assert_eq!(
            empty_message(3, "collisions", 1e5),
            "no collisions in 0–1e5 yr"
        );
        assert_eq!(
            empty_message(0, "collisions", 0.0),
            "no finished systems yet"
        );
    }

    #[test]
    fn decade_bins() {
        let (l, b) = mass_bins(&[0.0123, 0.05, 2.0, 150.0]);
        assert_eq!(l, ["0.01–0.1", "0.1–1", "1–10", "10–100", "100–1000"]);
        assert_eq!(b, [0, 0, 2, 4]);
        assert!(mass_bins(&[]).0.is_empty());
    }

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
