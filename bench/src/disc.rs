//! Disc work–precision (issue 5), written to `<out>/disc_*.csv` and `.png`:
//!
//! 1. Lynden-Bell & Pringle (ν ∝ r): wall time against relative L1 error for TR-BDF2 and
//!    backward Euler over grid resolutions and time steps, and the measured convergence
//!    orders in space (fine steps) and time (self-convergence on a fixed grid).
//! 2. Thermal structure: the one-zone law's direct root solve against its cell table
//!    (`disc_thermal.csv`), and the shipped vertical-structure table against the direct
//!    vertical solve with irradiation, the one-zone law alongside (`disc_vertical.csv`).
//! 3. The full disc of `deploy/scenes/disc.toml` evolved to dispersal at the default
//!    resolution: wall time (target < 1 s) and lifetime against the largest step.

use crate::BenchOptions;
use crate::{shipped_scene, timed_run};
use anyhow::{Context, Result};
use model::disc::lbp::l1_errors;
use model::disc::thermal::ThermalTable;
use model::disc::viscous::Scheme;
use model::disc::{Disc, DiscParams};
use model::scene::{Scene, SceneRun};
use model::units::AU_CM;
use plot::{self, Scale, Series};
use std::time::Instant;

/// LBP comparison times, in units of the viscous time t_s.
const TIMES: [f64; 3] = [1.0, 4.0, 16.0];

fn lbp(opts: &BenchOptions) -> Result<()> {
    let res: &[usize] = if opts.quick {
        &[10, 20, 40]
    } else {
        &[10, 20, 40, 80]
    };
    let steps: &[usize] = if opts.quick {
        &[10, 40, 160]
    } else {
        &[10, 40, 160, 640]
    };
    let mut rows = Vec::new();
    let mut series = Vec::new();
    for (scheme, name) in [
        (Scheme::TrBdf2, "TR-BDF2"),
        (Scheme::BackwardEuler, "backward Euler"),
    ] {
        for &s in steps {
            let mut pts = Vec::new();
            for &n in res {
                let t0 = Instant::now();
                let e = l1_errors(n, s, &TIMES, scheme);
                let wall = t0.elapsed().as_secs_f64();
                rows.push(vec![
                    name.to_string(),
                    n.to_string(),
                    s.to_string(),
                    format!("{wall:.6}"),
                    format!("{:.6e}", e[0]),
                    format!("{:.6e}", e[1]),
                    format!("{:.6e}", e[2]),
                ]);
                pts.push((wall, e[1]));
            }
            series.push(Series {
                name: format!("{name}, {s} steps/t_s"),
                points: pts,
            });
        }
    }
    plot::write_csv(
        &opts.out.join("disc_lbp.csv"),
        &[
            "scheme",
            "cells_per_decade",
            "steps_per_ts",
            "wall_s",
            "l1_t1",
            "l1_t4",
            "l1_t16",
        ],
        &rows,
    )?;
    plot::line_plot(
        &opts.out.join("disc_lbp.png"),
        "Lynden-Bell & Pringle: wall time vs L1 error at t = 4 t_s",
        "wall time [s]",
        "relative L1 error",
        (Scale::Log, Scale::Log),
        &series,
    )?;

    // Convergence orders.
    let mut orows = Vec::new();
    let fine = *steps.last().expect("non-empty");
    let es: Vec<Vec<f64>> = res
        .iter()
        .map(|&n| l1_errors(n, fine, &TIMES, Scheme::TrBdf2))
        .collect();
    for k in 1..res.len() {
        for (j, t) in TIMES.iter().enumerate() {
            let order =
                (es[k - 1][j] / es[k][j]).log2() / (res[k] as f64 / res[k - 1] as f64).log2();
            orows.push(vec![
                "space".into(),
                format!("{}->{}", res[k - 1], res[k]),
                t.to_string(),
                format!("{order:.3}"),
            ]);
            println!(
                "disc LBP space order {}→{} cells/decade at t = {t} t_s: {order:.2}",
                res[k - 1],
                res[k]
            );
        }
    }
    let grid = 20;
    let time_steps = [5usize, 10, 20, 40];
    for (scheme, name) in [
        (Scheme::TrBdf2, "TR-BDF2"),
        (Scheme::BackwardEuler, "backward Euler"),
    ] {
        let reference = l1_errors(grid, 2560, &TIMES, scheme);
        let runs: Vec<Vec<f64>> = time_steps
            .iter()
            .map(|&s| l1_errors(grid, s, &TIMES, scheme))
            .collect();
        for k in 1..time_steps.len() {
            for (j, t) in TIMES.iter().enumerate() {
                let d0 = (runs[k - 1][j] - reference[j]).abs();
                let d1 = (runs[k][j] - reference[j]).abs();
                let order = (d0 / d1).log2();
                orows.push(vec![
                    format!("time {name}"),
                    format!("{}->{}", time_steps[k - 1], time_steps[k]),
                    t.to_string(),
                    format!("{order:.3}"),
                ]);
                println!(
                    "disc LBP time order ({name}) {}→{} steps/t_s at t = {t} t_s: {order:.2}",
                    time_steps[k - 1],
                    time_steps[k]
                );
            }
        }
    }
    plot::write_csv(
        &opts.out.join("disc_lbp_orders.csv"),
        &["kind", "refinement", "t_over_ts", "order"],
        &orows,
    )?;
    Ok(())
}

fn thermal(opts: &BenchOptions) -> Result<()> {
    let disc = Disc::new(DiscParams::default()).map_err(anyhow::Error::msg)?;
    let prof = disc.profile();
    let r: Vec<f64> = prof.r.iter().map(|x| x * AU_CM).collect();
    let params = disc_thermal(&disc);
    let mut rows = Vec::new();
    let mut series = Vec::new();
    let n_sigma = if opts.quick { 50 } else { 200 };
    let sig = |k: usize| 10f64.powf(-6.0 + 11.0 * (k as f64 + 0.31) / n_sigma as f64);
    // Direct: the reference and its cost.
    let t0 = Instant::now();
    let mut direct = Vec::with_capacity(r.len() * n_sigma);
    for &ri in &r {
        for k in 0..n_sigma {
            direct.push(params.solve_t(ri, sig(k)));
        }
    }
    let per_direct = t0.elapsed().as_secs_f64() / direct.len() as f64;
    rows.push(vec![
        "direct".into(),
        "-".into(),
        "0".into(),
        format!("{per_direct:.3e}"),
        "0".into(),
        "0".into(),
    ]);
    let mut pts = Vec::new();
    for per in [4usize, 8, 12, 16, 32] {
        let t0 = Instant::now();
        let tab = ThermalTable::build(&params, &r, per);
        let build = t0.elapsed().as_secs_f64();
        let t0 = Instant::now();
        let mut worst: f64 = 0.0;
        let mut mean = 0.0;
        let mut idx = 0;
        for (i, &ri) in r.iter().enumerate() {
            for k in 0..n_sigma {
                let t = match tab.t(i, sig(k)) {
                    Some((t, _)) => t,
                    None => params.solve_t(ri, sig(k)),
                };
                let e = (t / direct[idx] - 1.0).abs();
                worst = worst.max(e);
                mean += e;
                idx += 1;
            }
        }
        let per_lookup = t0.elapsed().as_secs_f64() / idx as f64;
        mean /= idx as f64;
        rows.push(vec![
            "table".into(),
            per.to_string(),
            format!("{build:.4}"),
            format!("{per_lookup:.3e}"),
            format!("{worst:.4e}"),
            format!("{mean:.4e}"),
        ]);
        pts.push((per_lookup, mean));
        println!("disc thermal table {per}/decade: build {build:.3} s, {per_lookup:.2e} s/lookup, max err {worst:.2e}, mean {mean:.2e}; direct {per_direct:.2e} s/solve");
    }
    series.push(Series {
        name: "table (4..32 nodes/decade), mean error".into(),
        points: pts,
    });
    plot::write_csv(
        &opts.out.join("disc_thermal.csv"),
        &[
            "method",
            "nodes_per_decade",
            "build_s",
            "s_per_eval",
            "max_rel_err",
            "mean_rel_err",
        ],
        &rows,
    )?;
    plot::line_plot(
        &opts.out.join("disc_thermal.png"),
        &format!("Thermal structure: table lookup vs direct solve ({per_direct:.1e} s per solve)"),
        "time per evaluation [s]",
        "mean relative T error vs direct",
        (Scale::Log, Scale::Log),
        &series,
    )?;
    Ok(())
}

/// Issue 17 item 9: the shipped vertical-structure table against the direct vertical
/// solve of Appendix A (irradiation on, the populations' thermal parameters), off-node over
/// the populations' grid (0.1–1000 AU, Σ = 1e-4 … 1e5 g cm⁻²), with the one-zone law
/// alongside; and the cost of one column. Points whose table cell spans an opacity-regime
/// jump (neighbouring nodes > 30 % apart in T) are reported apart.
fn vertical(opts: &BenchOptions) -> Result<()> {
    use model::disc::vertical;
    use model::disc::vertical_table::{self as vt, VerticalTable};
    let params = DiscParams::default().thermal_params();
    let tab = VerticalTable::shipped();
    anyhow::ensure!(
        tab.params() == &params,
        "shipped table is for other parameters"
    );
    // Cost per column: cold starts, then one warm-started sweep (as the table build does).
    let t0 = Instant::now();
    let n_cold = if opts.quick { 20 } else { 200 };
    for k in 0..n_cold {
        let r = AU_CM * 10f64.powf(-1.0 + 4.0 * (k as f64 + 0.5) / n_cold as f64);
        let _ = vertical::solve(&params, r, 100.0);
    }
    let per_cold = t0.elapsed().as_secs_f64() / n_cold as f64;
    let t0 = Instant::now();
    let _ = vt::row(&params, AU_CM);
    let per_warm = t0.elapsed().as_secs_f64() / vt::N_SIGMA as f64;
    let (r_step, s_step) = if opts.quick { (8, 8) } else { (1, 1) };
    let jump = (1.3f64).ln();
    let mut rows = Vec::new();
    let mut worst_by_sigma: Vec<(f64, f64, f64)> = Vec::new();
    let (mut n_ok, mut n_jump, mut n_fail) = (0usize, 0usize, 0usize);
    let (mut max_ok, mut mean_ok, mut max_jump, mut max_jump_lo) = (0.0f64, 0.0, 0.0f64, 0.0f64);
    let (mut n_jump_lo, mut max_one_zone, mut mean_one_zone) = (0usize, 0.0f64, 0.0);
    let (mut worst_at, mut t_direct) = ((0.0, 0.0), 0.0);
    // Σ nodes 0 … 108 are 1e-4 … 1e5 g cm⁻².
    for k in (0..108).step_by(s_step) {
        let s = vt::sigma_node(k) * 10f64.powf(0.5 / vt::SIGMA_PER_DECADE as f64);
        let (mut w_tab, mut w_one) = (0.0f64, 0.0f64);
        for j in (0..vt::N_R - 1).step_by(r_step) {
            let r_au = vt::r_node(j) * 10f64.powf(0.5 / vt::R_PER_DECADE as f64);
            let r = r_au * AU_CM;
            let t = Instant::now();
            let direct = vertical::solve(&params, r, s);
            t_direct += t.elapsed().as_secs_f64();
            let Some(direct) = direct else {
                n_fail += 1;
                continue;
            };
            let t_tab = tab.t(r, s);
            let t_one = params.solve_t(r, s);
            let e = (t_tab / direct.t_c - 1.0).abs();
            let e1 = (t_one / direct.t_c - 1.0).abs();
            // The four nodes around the point and their neighbours in Σ.
            let cell: Vec<f64> = [j, j + 1]
                .iter()
                .flat_map(|&jj| {
                    (k.saturating_sub(1)..=(k + 2).min(vt::N_SIGMA - 1)).map(move |kk| (jj, kk))
                })
                .map(|(jj, kk)| tab.node(jj, kk).ln())
                .collect();
            let span = cell.iter().copied().fold(f64::NEG_INFINITY, f64::max)
                - cell.iter().copied().fold(f64::INFINITY, f64::min);
            let near_jump = [j, j + 1].iter().any(|&jj| {
                (k.saturating_sub(1)..(k + 2).min(vt::N_SIGMA - 1))
                    .any(|kk| (tab.node(jj, kk + 1) / tab.node(jj, kk)).ln().abs() > jump)
            }) || (k..=k + 1)
                .any(|kk| (tab.node(j + 1, kk) / tab.node(j, kk)).ln().abs() > jump);
            if near_jump {
                n_jump += 1;
                max_jump = max_jump.max(e);
                if s < 3e4 {
                    n_jump_lo += 1;
                    max_jump_lo = max_jump_lo.max(e);
                }
            } else {
                n_ok += 1;
                if e > max_ok {
                    max_ok = e;
                    worst_at = (r_au, s);
                }
                mean_ok += e;
                w_tab = w_tab.max(e);
            }
            max_one_zone = max_one_zone.max(e1);
            mean_one_zone += e1;
            w_one = w_one.max(e1);
            rows.push(vec![
                format!("{r_au:.4}"),
                format!("{s:.4e}"),
                format!("{:.6e}", direct.t_c),
                format!("{:.3e}", t_tab / direct.t_c - 1.0),
                format!("{:.3e}", t_one / direct.t_c - 1.0),
                (near_jump as u8).to_string(),
                format!("{span:.3}"),
            ]);
        }
        worst_by_sigma.push((s, w_tab.max(1e-8), w_one.max(1e-8)));
    }
    let n_all = n_ok + n_jump;
    println!(
        "disc vertical table vs direct vertical solve (irradiation on, off-node, 0.1–1000 AU, \
         Σ 1e-4–1e5): {n_all} points ({n_fail} direct solves failed); away from regime jumps \
         {n_ok} points, max |ΔT/T| {max_ok:.4} (at {:.3} AU, Σ {:.3e}), mean {:.2e}; {n_jump} \
         points next to a jump excluded, max {max_jump:.3} ({n_jump_lo} of them at Σ < 3e4: \
         max {max_jump_lo:.4}); one-zone vs vertical: mean {:.3}, max {max_one_zone:.3}; \
         {:.2} ms per column cold, {:.2} ms warm-started, {:.2} ms mean over the comparison",
        worst_at.0,
        worst_at.1,
        mean_ok / n_ok.max(1) as f64,
        mean_one_zone / n_all.max(1) as f64,
        per_cold * 1e3,
        per_warm * 1e3,
        1e3 * t_direct / (n_all + n_fail).max(1) as f64,
    );
    plot::write_csv(
        &opts.out.join("disc_vertical.csv"),
        &[
            "r_au",
            "sigma_g_cm2",
            "t_direct_k",
            "rel_table",
            "rel_one_zone",
            "near_jump",
            "ln_t_span_of_cell",
        ],
        &rows,
    )?;
    plot::line_plot(
        &opts.out.join("disc_vertical.png"),
        "T_mid vs the direct vertical solve: worst over r (table: away from jumps)",
        "Σ [g cm^-2]",
        "max |ΔT/T|",
        (Scale::Log, Scale::Log),
        &[
            Series {
                name: "vertical table".into(),
                points: worst_by_sigma.iter().map(|x| (x.0, x.1)).collect(),
            },
            Series {
                name: "one-zone law".into(),
                points: worst_by_sigma.iter().map(|x| (x.0, x.2)).collect(),
            },
        ],
    )?;
    Ok(())
}

fn disc_thermal(d: &Disc) -> model::disc::thermal::ThermalParams {
    // Same parameters the disc uses (irradiation and μ included).
    d.params().thermal_params()
}

fn evolution(opts: &BenchOptions) -> Result<()> {
    let scene = match shipped_scene("disc.toml")? {
        Scene::Disc(s) => s,
        other => anyhow::bail!("disc.toml is a {} scene", other.kind()),
    };
    let run = |s: &model::scene::disc::DiscScene| -> Result<(f64, serde_json::Value)> {
        let (r, wall) = timed_run(&Scene::Disc(s.clone()))?;
        let SceneRun::Disc(_) = &r else {
            anyhow::bail!("not a disc run")
        };
        Ok((wall, r.result()))
    };
    // Default resolution, three repetitions (best of three against machine noise).
    let mut walls = Vec::new();
    let mut res = serde_json::Value::Null;
    for _ in 0..3 {
        let (w, r) = run(&scene)?;
        walls.push(w);
        res = r;
    }
    let best = walls.iter().copied().fold(f64::INFINITY, f64::min);
    println!(
        "disc full evolution (deploy/scenes/disc.toml, default resolution): best wall {best:.3} s of {walls:?}; lifetime {} yr; budget error {}",
        res["lifetime"], res["budget_error"]
    );
    let dts: &[f64] = if opts.quick {
        &[500.0, 2000.0, 8000.0]
    } else {
        &[250.0, 500.0, 1000.0, 2000.0, 4000.0, 8000.0]
    };
    let reference = {
        let s = scene.with_params(DiscParams {
            dt_max: 100.0,
            ..scene.params.clone()
        })?;
        run(&s)?.1["lifetime"]
            .as_f64()
            .context("reference disc did not disperse")?
    };
    let mut rows = vec![vec![
        "default".to_string(),
        scene.params.dt_max.to_string(),
        format!("{best:.4}"),
        res["lifetime"].to_string(),
        res["steps"].to_string(),
        res["budget_error"].to_string(),
    ]];
    let mut pts = Vec::new();
    for &dt in dts {
        let s = scene.with_params(DiscParams {
            dt_max: dt,
            ..scene.params.clone()
        })?;
        let (w, r) = run(&s)?;
        let life = r["lifetime"].as_f64().unwrap_or(f64::NAN);
        let err = (life / reference - 1.0).abs();
        rows.push(vec![
            "dt_max".into(),
            dt.to_string(),
            format!("{w:.4}"),
            life.to_string(),
            r["steps"].to_string(),
            r["budget_error"].to_string(),
        ]);
        pts.push((w, err));
    }
    plot::write_csv(
        &opts.out.join("disc_evolution.csv"),
        &[
            "case",
            "dt_max_yr",
            "wall_s",
            "lifetime_yr",
            "steps",
            "budget_error",
        ],
        &rows,
    )?;
    plot::line_plot(
        &opts.out.join("disc_evolution.png"),
        &format!("Full disc to dispersal: wall time vs lifetime error (default: {best:.2} s)"),
        "wall time [s]",
        "relative lifetime error vs dt_max = 100 yr",
        (Scale::Log, Scale::Log),
        &[Series {
            name: "dt_max 250..8000 yr".into(),
            points: pts,
        }],
    )?;
    Ok(())
}

/// `popsynth bench disc`.
pub fn run(opts: &BenchOptions) -> Result<()> {
    lbp(opts)?;
    thermal(opts)?;
    vertical(opts)?;
    evolution(opts)?;
    println!("disc benchmark written to {}", opts.out.display());
    Ok(())
}
