//! The single-embryo formation scene of issue 17 item 3, written to
//! `<out>/formation_single_embryo.csv`: one embryo at 5 AU in the example disc
//! (`dust_to_gas = 0.01`), no `t_end`, run to dispersal at the default hybrid step fraction and
//! at a 4× smaller one. Reports the thread's CPU time and the relative change of the final
//! core, envelope and semi-major axis between the two.

use crate::BenchOptions;
use anyhow::{Context, Result};
use model::scene::Scene;
use model::nbody::{Integrate, Integrator};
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
wind_rate = 1e-6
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

fn run_single(fraction: f64) -> Result<Single> {
    let Scene::Formation(scene) = Scene::from_toml_str(SCENE)? else {
        anyhow::bail!("the single-embryo scene is not a formation scene");
    };
    let mut cfg = scene.config()?;
    cfg.nbody.dt_fraction = Some(fraction);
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
    let Scene::Formation(scene) = Scene::from_toml_str(SCENE)? else {
        anyhow::bail!("the single-embryo scene is not a formation scene");
    };
    let mut cfg = scene.config()?;
    let period = std::f64::consts::TAU * (125.0 / (G_AU_MSUN_YR * cfg.disc.m_star)).sqrt();
    cfg.nbody.dt_fraction = None;
    cfg.nbody.integrator.set_dt(DEFAULT_DT_FRACTION * period);
    cfg.skips = false;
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

/// Runs the scene at the default step fraction and at a quarter of it, after a profile of
/// the fixed-step set-up of before.
pub fn run_bench(opts: &BenchOptions) -> Result<()> {
    profile_fixed_step(60.0)?;
    let mut rows = Vec::new();
    let mut finals = Vec::new();
    for fraction in [DEFAULT_DT_FRACTION, 0.25 * DEFAULT_DT_FRACTION] {
        eprintln!("formation: single embryo, dt_fraction {fraction:.5}");
        let s = run_single(fraction)?;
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
    let rel = |x: f64, y: f64| if x != 0.0 { (y - x).abs() / x.abs() } else { (y - x).abs() };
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
