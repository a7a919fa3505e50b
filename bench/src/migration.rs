//! `popsynth bench migration`: the migration time scales are closed-form, so there is no
//! work–precision trade-off; this reports
//!
//! 1. the cost of one `migration::timescales` call per torque model and in type II
//!    (best of several repeats, wall time);
//! 2. a migration map in the default disc at its initial state: Γ/Γ₀, τ_a and τ_e against
//!    planet mass at 1, 5.2 and 10 AU for the three type I torque models (CSV + PNG), to
//!    show the saturation, the adiabatic outward zones and the type I → II switch.
//!
//! Units: masses M⊕ on the axes, times yr (Gaussian).

use crate::BenchOptions;
use anyhow::{anyhow, Result};
use model::disc::{Disc, DiscParams};
use model::migration::{timescales, Input, Params, Regime, TorqueModel};
use model::units::M_EARTH_MSUN;
use plot::{self, Scale, Series};
use std::hint::black_box;
use std::time::Instant;

const MODELS: [(&str, TorqueModel); 3] = [
    ("thesis", TorqueModel::Thesis),
    ("pbk11", TorqueModel::Pbk11),
    ("tanaka_2002", TorqueModel::Tanaka2002),
];

fn best_ns(n: usize, repeats: usize, mut f: impl FnMut()) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..repeats {
        let t = Instant::now();
        for _ in 0..n {
            f();
        }
        best = best.min(t.elapsed().as_secs_f64() / n as f64);
    }
    best * 1e9
}

/// Run the benchmark and write `migration_cost.csv`, `migration_map.csv`,
/// `migration_torque.png` and `migration_timescales.png` into `opts.out`.
pub fn run(opts: &BenchOptions) -> Result<()> {
    let disc = Disc::new(DiscParams::default())?;
    let local = |a: f64| {
        disc.local(a)
            .ok_or_else(|| anyhow!("{a} AU is outside the disc"))
    };
    let input = |m_earth: f64, a: f64| -> Result<Input> {
        Ok(Input {
            m_planet: m_earth * M_EARTH_MSUN,
            m_star: disc.params().m_star,
            a,
            e: 0.01,
            i: 0.005,
            local: local(a)?,
        })
    };

    // 1. Cost per call.
    let (n, repeats) = if opts.quick {
        (20_000, 3)
    } else {
        (500_000, 5)
    };
    let mut cost_rows = Vec::new();
    for (name, model) in MODELS {
        let p = Params {
            torque: model,
            ..Params::default()
        };
        for (regime, m) in [("type_i", 5.0), ("type_ii", 1000.0)] {
            let inp = input(m, 5.2)?;
            let t = timescales(&inp, &p)?;
            let ns = best_ns(n, repeats, || {
                let _ = black_box(timescales(black_box(&inp), black_box(&p)));
            });
            println!(
                "timescales {name:<12} {regime:<8} {ns:7.1} ns/call (τ_a = {:.3e} yr)",
                t.tau_a
            );
            cost_rows.push(vec![
                name.to_string(),
                regime.to_string(),
                format!("{ns:e}"),
            ]);
        }
    }
    let out = &opts.out;
    plot::write_csv(
        &out.join("migration_cost.csv"),
        &["torque_model", "regime", "ns_per_call"],
        &cost_rows,
    )?;

    // 2. Migration map.
    let n_m = if opts.quick { 25 } else { 81 };
    let masses: Vec<f64> = (0..n_m)
        .map(|k| 10f64.powf(-2.0 + 5.0 * k as f64 / (n_m - 1) as f64))
        .collect();
    let mut rows = Vec::new();
    let mut torque_series = Vec::new();
    let mut time_series = Vec::new();
    for a in [1.0, 5.2, 10.0] {
        for (name, model) in MODELS {
            let p = Params {
                torque: model,
                ..Params::default()
            };
            let mut torque = Vec::new();
            let (mut inward, mut outward, mut tau_e) = (Vec::new(), Vec::new(), Vec::new());
            for &m in &masses {
                let t = timescales(&input(m, a)?, &p)?;
                rows.push(vec![
                    format!("{a}"),
                    name.to_string(),
                    format!("{m:e}"),
                    match t.regime {
                        Regime::TypeI => "type_i".into(),
                        Regime::TypeII => "type_ii".into(),
                    },
                    format!("{:e}", t.torque),
                    format!("{:e}", t.gap_parameter),
                    format!("{:e}", t.tau_a),
                    format!("{:e}", t.tau_e),
                    format!("{:e}", t.tau_i),
                ]);
                if t.regime == Regime::TypeI {
                    torque.push((m, t.torque));
                }
                if t.tau_a > 0.0 {
                    inward.push((m, t.tau_a));
                } else {
                    outward.push((m, -t.tau_a));
                }
                tau_e.push((m, t.tau_e));
            }
            if model != TorqueModel::Tanaka2002 || a == 5.2 {
                torque_series.push(Series {
                    name: format!("{name}, {a} AU"),
                    points: torque,
                });
            }
            if a == 5.2 {
                time_series.push(Series {
                    name: format!("τ_a inward, {name}"),
                    points: inward,
                });
                if !outward.is_empty() {
                    time_series.push(Series {
                        name: format!("|τ_a| outward, {name}"),
                        points: outward,
                    });
                }
                if model == TorqueModel::Thesis {
                    time_series.push(Series {
                        name: "τ_e (CN08 / type II)".into(),
                        points: tau_e,
                    });
                }
            }
        }
    }
    plot::write_csv(
        &out.join("migration_map.csv"),
        &[
            "a_au",
            "torque_model",
            "mass_earth",
            "regime",
            "torque_over_gamma0",
            "crida_p",
            "tau_a_yr",
            "tau_e_yr",
            "tau_i_yr",
        ],
        &rows,
    )?;
    plot::line_plot(
        &out.join("migration_torque.png"),
        "Type I torque in the default disc (t = 0)",
        "planet mass (M_earth)",
        "Γ/Γ₀ (type I only)",
        (Scale::Log, Scale::Linear),
        &torque_series,
    )?;
    plot::line_plot(
        &out.join("migration_timescales.png"),
        "Migration and damping at 5.2 AU (default disc, t = 0)",
        "planet mass (M_earth)",
        "time scale (yr)",
        (Scale::Log, Scale::Log),
        &time_series,
    )?;
    println!(
        "wrote migration_cost.csv, migration_map.csv, migration_torque.png, \
         migration_timescales.png to {}",
        out.display()
    );
    Ok(())
}
