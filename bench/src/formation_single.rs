//! The single-embryo formation scene of issue 17 item 3, written to
//! `<out>/formation_single_embryo.csv`: one embryo at 5 AU in the example disc
//! (`dust_to_gas = 0.01`), no `t_end`, run to dispersal at the default hybrid step fraction and
//! at a 4× smaller one. Reports the thread's CPU time and the relative change of the final
//! core, envelope and semi-major axis between the two.

use crate::BenchOptions;
use anyhow::{Context, Result};
use model::nbody::{Integrate, Integrator};
use model::scene::Scene;
use model::system::{SystemRun, DEFAULT_DT_FRACTION};
use model::units::G_AU_MSUN_YR;
use std::time::Instant;

/// The scene: the example disc of `deploy/scenes/formation.toml` with the thesis' solids and
/// the issue's wind, one embryo at 5 AU, run to dispersal.
pub const SCENE: &str = r#"
kind = "formation"
[star]
mass = 1.0
[disc]
mass = 0.05
r_cutoff = 50.0
beta = 0.9
r_in = 0.1
alpha = 2e-3
dust_to_gas = 0.01
wind_sigma_dot = 2.83e-6   # g cm⁻² yr⁻¹: the issue's 1e-6 M_sun/yr over 5–1000 AU (DI28)
[solids]
planetesimal_radius = 0.3
[[embryo]]
a = 5.0
"#;

/// One run's figures.
struct Single {
    fraction: f64,
    cpu: f64,
    wall: f64,
    run: SystemRun,
}

/// The scene's run configuration at hybrid step fraction `fraction`, to `t_end` yr (None:
/// dispersal), with or without skips (without: the lone body stays in the N-body).
fn config(fraction: f64, t_end: Option<f64>, skips: bool) -> Result<model::system::Config> {
    let Scene::Formation(scene) = Scene::from_toml_str(SCENE)? else {
        anyhow::bail!("the single-embryo scene is not a formation scene");
    };
    let mut cfg = scene.config()?;
    cfg.nbody.dt_fraction = Some(fraction);
    cfg.t_end = t_end;
    cfg.skips = skips;
    Ok(cfg)
}

fn run_single(cfg: model::system::Config) -> Result<Single> {
    let fraction = cfg.nbody.dt_fraction.unwrap_or(f64::NAN);
    let mut run = SystemRun::new(cfg).context("building the single-embryo run")?;
    let start = Instant::now();
    let cpu0 = jobs::sys::thread_cpu_seconds();
    while !run.advance(10_000)?.done {}
    Ok(Single {
        fraction,
        cpu: jobs::sys::thread_cpu_seconds() - cpu0,
        wall: start.elapsed().as_secs_f64(),
        run,
    })
}

/// The profile of the set-up before issue 17 item 3: the hybrid at a fixed 1/30 of the
/// embryo's initial period and the lone body in the N-body (skips off, which before
/// dispersal differs from the old driver in nothing else), for at most `cpu_max` s of CPU.
fn profile_fixed_step(cpu_max: f64) -> Result<()> {
    let mut cfg = config(DEFAULT_DT_FRACTION, None, false)?;
    let period = std::f64::consts::TAU * (125.0 / (G_AU_MSUN_YR * cfg.disc.m_star)).sqrt();
    cfg.nbody.dt_fraction = None;
    cfg.nbody.integrator.set_dt(DEFAULT_DT_FRACTION * period);
    let mut run = SystemRun::new(cfg)?;
    let cpu0 = jobs::sys::thread_cpu_seconds();
    while !run.advance(1000)?.done && jobs::sys::thread_cpu_seconds() - cpu0 < cpu_max {}
    let cpu = jobs::sys::thread_cpu_seconds() - cpu0;
    let t = run.timing();
    let whole = match run.integrator() {
        Integrator::Hybrid(h) => h.pericentre_steps,
        _ => 0,
    };
    let r = run.result();
    println!(
        "formation single embryo, fixed step P(5 AU)/30 and no skip (before): {cpu:.1} s CPU to t = {:.4e} yr, a = {:.4} AU, {} formation steps, {} N-body steps of which {whole} whole-IAS15 pericentre steps; wall by component: nbody {:.2} s, growth {:.2} s, disc {:.2} s, migration {:.2} s, other {:.2} s",
        r.t,
        r.planets[0].a,
        r.steps,
        r.nbody_steps,
        t.nbody,
        t.growth,
        t.disc,
        t.migration,
        t.other
    );
    Ok(())
}

/// The N-body path itself: the lone body kept in the N-body (skips off) to `t_end` yr at the
/// default step fraction and a quarter of it, against the averaged laws (skips on).
fn nbody_convergence(t_end: f64) -> Result<()> {
    let mut finals = Vec::new();
    for (fraction, skips) in [
        (DEFAULT_DT_FRACTION, true),
        (DEFAULT_DT_FRACTION, false),
        (0.25 * DEFAULT_DT_FRACTION, false),
    ] {
        let s = run_single(config(fraction, Some(t_end), skips)?)?;
        let r = s.run.result();
        let p = &r.planets[0];
        println!(
            "formation single embryo to {t_end:e} yr, {} (dt_fraction {fraction:.5}): cpu {:.2} s, {} N-body steps; core {:.6} M_earth, envelope {:.6} M_earth, a = {:.6} AU",
            if skips { "averaged laws" } else { "N-body" },
            s.cpu,
            r.nbody_steps,
            p.m_core,
            p.m_env,
            p.a
        );
        finals.push((p.m_core, p.m_env, p.a));
    }
    let rel = |x: f64, y: f64| (y - x).abs() / x.abs().max(1e-300);
    for (what, k) in [
        ("averaged laws against the N-body at 1/30", 1),
        ("N-body at 1/120 against 1/30", 2),
    ] {
        let (x, y) = (finals[if k == 1 { 0 } else { 1 }], finals[k]);
        println!(
            "formation single embryo to {t_end:e} yr, {what}: core {:.2e}, envelope {:.2e}, a {:.2e} (relative)",
            rel(y.0, x.0),
            rel(y.1, x.1),
            rel(y.2, x.2)
        );
    }
    Ok(())
}

/// Runs the scene at the default step fraction and at a quarter of it, after a profile of
/// the fixed-step set-up of before, and the N-body path's convergence over 2e5 yr.
pub fn run_bench(opts: &BenchOptions) -> Result<()> {
    profile_fixed_step(60.0)?;
    nbody_convergence(2e5)?;
    let mut rows = Vec::new();
    let mut finals = Vec::new();
    for fraction in [DEFAULT_DT_FRACTION, 0.25 * DEFAULT_DT_FRACTION] {
        eprintln!("formation: single embryo, dt_fraction {fraction:.5}");
        let s = run_single(config(fraction, None, true)?)?;
        let r = s.run.result();
        let p = &r.planets[0];
        let sk = &r.skips;
        println!(
            "formation single embryo (dt_fraction {:.5}): cpu {:.2} s, wall {:.2} s, end {} at t = {:.4e} yr, {} formation steps, {} N-body steps, skips single_body {} averaged {}; final core {:.4} M_earth, envelope {:.4} M_earth, a = {:.5} AU ({}), budget error {:.1e}",
            s.fraction,
            s.cpu,
            s.wall,
            r.end_reason.as_deref().unwrap_or("running"),
            r.t,
            r.steps,
            r.nbody_steps,
            sk.single_body,
            sk.single_body_averaged,
            p.m_core,
            p.m_env,
            p.a,
            p.fate.name(),
            r.budget.relative_error
        );
        let t = s.run.timing();
        rows.push(vec![
            format!("{:.6}", s.fraction),
            format!("{:.3}", s.cpu),
            format!("{:.3}", s.wall),
            format!("{:.4}", t.growth),
            format!("{:.4}", t.disc),
            format!("{:.4}", t.nbody),
            format!("{:.6e}", r.t),
            r.steps.to_string(),
            r.nbody_steps.to_string(),
            sk.single_body_averaged.to_string(),
            format!("{:.6}", p.m_core),
            format!("{:.6}", p.m_env),
            format!("{:.6}", p.a),
            p.fate.name().to_string(),
        ]);
        finals.push((p.m_core, p.m_env, p.a));
    }
    let rel = |x: f64, y: f64| {
        if x != 0.0 {
            (y - x).abs() / x.abs()
        } else {
            (y - x).abs()
        }
    };
    let (d, f) = (finals[0], finals[1]);
    println!(
        "formation single embryo, dt_fraction / 4: core changes by {:.2e}, envelope by {:.2e}, a by {:.2e} (relative)",
        rel(d.0, f.0),
        rel(d.1, f.1),
        rel(d.2, f.2)
    );
    plot::write_csv(
        &opts.out.join("formation_single_embryo.csv"),
        &[
            "dt_fraction",
            "cpu_s",
            "wall_s",
            "growth_s",
            "disc_s",
            "nbody_s",
            "t_yr",
            "formation_steps",
            "nbody_steps",
            "averaged_steps",
            "m_core",
            "m_env",
            "a_au",
            "fate",
        ],
        &rows,
    )?;
    Ok(())
}
