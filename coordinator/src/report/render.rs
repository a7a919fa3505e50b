//! Render: the plots (mass–a, collision regimes by target mass, SPH against the collision
//! model), the CSV tables and the summary as text and JSON.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use model::system::Fate;
use plot::{self, ColorPoint, Scale, Stack};
use serde_json::{json, Value};

use super::load::{Cell, Data, Table};
use super::summarise::{Summary, CLASSES};

impl Table {
    /// Write the table as CSV, every cell in its [`Cell::csv`] form.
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
        .filter(|&i| Fate::name_is_present(&fate[i]))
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
            .filter(|(_, f)| Fate::name_is_present(f))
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spans() {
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
}
