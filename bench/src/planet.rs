//! Planet envelope benchmark (issue 6), written to `<out>/planet_*.csv` and `.png`:
//!
//! 1. Cost of one attached envelope solve (static L = G m_c ṁ_c / r_c, MMSN at 5.2 AU) for
//!    several core masses: median wall time (target < 1 ms), integrations and steps.
//! 2. Work–precision: ODE tolerance → relative envelope-mass error against rtol = 1e-12,
//!    with the wall time per solve.
//! 3. Robustness grid: core mass 0.01–100 M_E (50 values) × Σ_g 1e-4–1e4 g cm⁻² × a
//!    0.1–50 AU × T 10–2000 K; failures counted by reason.
//! 4. Critical core mass against ṁ_c and κ (Ikoma et al. 2000 scaling).

use crate::BenchOptions;
use anyhow::{bail, Result};
use model::disc::Local;
use model::planet::envelope::{
    core_with_density, critical_core_mass, prescribed_disc, solve_attached, solve_attached_near,
    IdealGas, Opacity, Params, Planet,
};
use model::units::{AU_CM, G_CGS, M_EARTH_KG, M_SUN_G, YEAR_S};
use plot::{self, Scale, Series};
use std::collections::BTreeMap;
use std::time::Instant;

const M_E: f64 = M_EARTH_KG * 1000.0;
/// Core density, g cm⁻³ (Ikoma et al. 2000).
const RHO_CORE: f64 = 5.5;
/// Core accretion rate of the static luminosity, M_E yr⁻¹.
const MDOT: f64 = 1e-6;

fn mmsn(a_au: f64) -> Local {
    prescribed_disc(
        1700.0 * a_au.powf(-1.5),
        280.0 * a_au.powf(-0.5),
        a_au * AU_CM,
        M_SUN_G,
        &IdealGas::default(),
    )
}

fn planet(m_earth: f64, a_au: f64) -> Planet {
    core_with_density(m_earth * M_E, RHO_CORE, M_SUN_G, a_au * AU_CM)
}

fn static_l(p: &Planet, mdot: f64) -> f64 {
    G_CGS * p.core_mass * (mdot * M_E / YEAR_S) / p.core_radius
}

fn logspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| a * (b / a).powf(i as f64 / (n - 1).max(1) as f64))
        .collect()
}

fn cost(opts: &BenchOptions) -> Result<()> {
    let params = Params::default();
    let disc = mmsn(5.2);
    let reps = if opts.quick { 5 } else { 31 };
    let mut rows = Vec::new();
    // Timings on a shared machine are only meaningful with the load next to them.
    let load = std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "unknown".into());
    println!(
        "one envelope solve (MMSN 5.2 AU, static L with ṁ_c = {MDOT:e} M_E/yr, rtol {:e}; load average {load}):",
        params.rtol
    );
    for m in [0.1, 1.0, 3.0, 8.0] {
        let p = planet(m, 5.2);
        let l = static_l(&p, MDOT);
        let mut times = Vec::with_capacity(reps);
        let mut last = None;
        for _ in 0..reps {
            let t0 = Instant::now();
            let s = solve_attached(&params, &p, &disc, l)?;
            times.push(t0.elapsed().as_secs_f64());
            last = Some(s);
        }
        times.sort_by(f64::total_cmp);
        let med = times[reps / 2];
        let s = last.expect("reps > 0");
        // Warm start as in a time step: guess 1 % off the solution.
        let guess = Some(1.01 * s.envelope_mass);
        let mut warm = Vec::with_capacity(reps);
        let mut w = None;
        for _ in 0..reps {
            let t0 = Instant::now();
            w = Some(solve_attached_near(&params, &p, &disc, &|_, _| l, guess)?);
            warm.push(t0.elapsed().as_secs_f64());
        }
        warm.sort_by(f64::total_cmp);
        let wmed = warm[reps / 2];
        let w = w.expect("reps > 0");
        println!(
            "  m_c = {m:5.1} M_E: {:.3} ms median ({} integrations, {} steps); warm start {:.3} ms ({} integrations); m_env = {:.4e} M_E",
            med * 1e3,
            s.stats.integrations,
            s.stats.steps,
            wmed * 1e3,
            w.stats.integrations,
            s.envelope_mass / M_E,
        );
        rows.push(vec![
            format!("{m}"),
            format!("{med:.6e}"),
            format!("{wmed:.6e}"),
            format!("{:.6e}", s.envelope_mass / M_E),
            s.stats.integrations.to_string(),
            w.stats.integrations.to_string(),
            s.stats.steps.to_string(),
        ]);
    }
    plot::write_csv(
        &opts.out.join("planet_cost.csv"),
        &[
            "core_mass_earth",
            "wall_s_median",
            "wall_s_median_warm",
            "m_env_earth",
            "integrations",
            "integrations_warm",
            "steps",
        ],
        &rows,
    )
}

fn work_precision(opts: &BenchOptions) -> Result<()> {
    let disc = mmsn(5.2);
    let tols: &[f64] = if opts.quick {
        &[1e-4, 1e-6, 1e-8]
    } else {
        &[1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10]
    };
    let reps = if opts.quick { 3 } else { 11 };
    let mut rows = Vec::new();
    let mut series = Vec::new();
    for m in [1.0, 3.0, 8.0] {
        let p = planet(m, 5.2);
        let l = static_l(&p, MDOT);
        let reference = solve_attached(
            &Params {
                rtol: 1e-12,
                ..Params::default()
            },
            &p,
            &disc,
            l,
        )?;
        let mut pts = Vec::new();
        for &rtol in tols {
            let params = Params {
                rtol,
                ..Params::default()
            };
            let mut times = Vec::new();
            let mut s = None;
            for _ in 0..reps {
                let t0 = Instant::now();
                s = Some(solve_attached(&params, &p, &disc, l)?);
                times.push(t0.elapsed().as_secs_f64());
            }
            times.sort_by(f64::total_cmp);
            let s = s.expect("reps > 0");
            let err = (s.envelope_mass / reference.envelope_mass - 1.0).abs();
            let e_err = (s.total_energy / reference.total_energy - 1.0).abs();
            let wall = times[reps / 2];
            rows.push(vec![
                format!("{m}"),
                format!("{rtol:e}"),
                format!("{wall:.6e}"),
                format!("{err:.6e}"),
                format!("{e_err:.6e}"),
                s.stats.steps.to_string(),
            ]);
            pts.push((wall, err.max(1e-16)));
        }
        series.push(Series {
            name: format!("m_c = {m} M_E"),
            points: pts,
        });
    }
    plot::write_csv(
        &opts.out.join("planet_work_precision.csv"),
        &[
            "core_mass_earth",
            "rtol",
            "wall_s",
            "m_env_rel_error",
            "e_tot_rel_error",
            "steps",
        ],
        &rows,
    )?;
    plot::line_plot(
        &opts.out.join("planet_work_precision.png"),
        "Envelope solve: wall time vs M_env error (ref. rtol 1e-12)",
        "wall time per solve (s)",
        "relative M_env error",
        (Scale::Log, Scale::Log),
        &series,
    )
}

fn robustness(opts: &BenchOptions) -> Result<()> {
    let params = Params::default();
    let (nm, sig, aa, tt) = if opts.quick {
        (
            12,
            logspace(1e-4, 1e4, 5),
            vec![0.1, 5.0, 50.0],
            logspace(10.0, 2000.0, 4),
        )
    } else {
        (
            50,
            logspace(1e-4, 1e4, 9),
            logspace(0.1, 50.0, 5),
            logspace(10.0, 2000.0, 6),
        )
    };
    let masses = logspace(0.01, 100.0, nm);
    let mut counts: BTreeMap<&'static str, usize> = BTreeMap::new();
    let mut n = 0usize;
    let mut worst = 0.0f64;
    let t0 = Instant::now();
    for &a in &aa {
        for &s in &sig {
            for &t in &tt {
                let disc = prescribed_disc(s, t, a * AU_CM, M_SUN_G, &IdealGas::default());
                for &m in &masses {
                    let p = planet(m, a);
                    let t1 = Instant::now();
                    let r = solve_attached(&params, &p, &disc, static_l(&p, MDOT));
                    worst = worst.max(t1.elapsed().as_secs_f64());
                    n += 1;
                    let reason = match r {
                        Ok(st) => {
                            let fin = [
                                st.envelope_mass,
                                st.total_energy,
                                st.binding_energy,
                                st.p_core,
                                st.t_core,
                            ]
                            .iter()
                            .all(|v| v.is_finite());
                            if !fin {
                                bail!("non-finite solution at m={m} Σ={s} a={a} T={t}");
                            }
                            "ok"
                        }
                        Err(e) => e.reason(),
                    };
                    *counts.entry(reason).or_default() += 1;
                }
            }
        }
    }
    let wall = t0.elapsed().as_secs_f64();
    println!(
        "robustness grid: {n} solves in {wall:.1} s ({:.3} ms mean, {:.1} ms worst): {counts:?}",
        wall / n as f64 * 1e3,
        worst * 1e3
    );
    let rows: Vec<Vec<String>> = counts
        .iter()
        .map(|(k, v)| vec![k.to_string(), v.to_string()])
        .collect();
    plot::write_csv(
        &opts.out.join("planet_robustness.csv"),
        &["outcome", "count"],
        &rows,
    )
}

fn critical(opts: &BenchOptions) -> Result<()> {
    let disc = mmsn(5.2);
    let mdots = if opts.quick {
        vec![1e-7, 1e-5]
    } else {
        logspace(1e-7, 1e-5, 5)
    };
    let mut rows = Vec::new();
    let mut series = Vec::new();
    for kappa in [0.1, 1.0, 10.0] {
        let params = Params {
            opacity: Opacity::Constant { kappa },
            ..Params::default()
        };
        let mut pts = Vec::new();
        for &md in &mdots {
            let m = critical_core_mass(
                &params,
                &disc,
                RHO_CORE,
                M_SUN_G,
                5.2 * AU_CM,
                md * M_E / YEAR_S,
                0.5 * M_E,
                500.0 * M_E,
                1e-3,
            )? / M_E;
            rows.push(vec![
                format!("{kappa}"),
                format!("{md:e}"),
                format!("{m:.5}"),
            ]);
            pts.push((md, m));
        }
        let slope =
            (pts.last().unwrap().1 / pts[0].1).ln() / (pts.last().unwrap().0 / pts[0].0).ln();
        println!("M_crit, κ = {kappa}: {pts:?} (M_E); exponent in ṁ_c {slope:.3}");
        series.push(Series {
            name: format!("kappa = {kappa} cm2/g"),
            points: pts,
        });
    }
    plot::write_csv(
        &opts.out.join("planet_critical_mass.csv"),
        &["kappa_cm2_g", "mdot_core_earth_per_yr", "m_crit_earth"],
        &rows,
    )?;
    plot::line_plot(
        &opts.out.join("planet_critical_mass.png"),
        "Critical core mass at 5.2 AU (static L = G m_c mdot_c / r_c)",
        "core accretion rate (M_E/yr)",
        "M_crit (M_E)",
        (Scale::Log, Scale::Log),
        &series,
    )
}

/// Runs all planet benchmarks.
pub fn run(opts: &BenchOptions) -> Result<()> {
    cost(opts)?;
    work_precision(opts)?;
    robustness(opts)?;
    critical(opts)?;
    println!("planet benchmark written to {}", opts.out.display());
    Ok(())
}
