//! Scaling laws against SPH over a grid of giant impacts (`popsynth bench impacts`): each
//! impact runs as the SPH scene a formation run hands to an SPH job (duration counted from
//! contact), and the collision model (LS12) resolves the same impact at the SPH bodies'
//! radii. Output: `impacts.csv` (one row per impact: inputs, both outcomes, cost) and
//! `impacts.png` (SPH against scaling-law largest-remnant mass). `--quick`: 1000 particles,
//! 2 h after contact.

use crate::local_impact::cached_body;
use crate::BenchOptions;
use anyhow::{Context, Result};
use model::collision::{setup_pair, setup_relative, CollisionModel, Regime, Resolver, Units};
use model::impact::outcome::regime_class;
use model::impact::sph_run::{BodyInput, SphRun, SphScene};
use model::units::{G_SI, M_EARTH_KG};
use plot::{self, ColorPoint, Scale};
use std::time::Instant;

/// Grid and resolution of the comparison.
#[derive(clap::Args, Debug, Clone)]
pub struct ImpactArgs {
    /// Particles per impact.
    #[arg(long, default_value_t = 4000)]
    pub n: usize,
    /// Simulated hours after first contact.
    #[arg(long, default_value_t = 24.0)]
    pub hours: f64,
    /// Target mass, M_earth.
    #[arg(long, default_value_t = 0.5)]
    pub target: f64,
    /// Mass ratios γ of the grid.
    #[arg(long, value_delimiter = ',', default_values_t = [0.25, 0.7])]
    pub gamma: Vec<f64>,
    /// v_imp/v_esc of the grid.
    #[arg(long, value_delimiter = ',', default_values_t = [1.1, 1.5, 2.5])]
    pub v: Vec<f64>,
    /// Impact angles of the grid, degrees.
    #[arg(long, value_delimiter = ',', default_values_t = [30.0, 60.0])]
    pub angle: Vec<f64>,
}

impl Default for ImpactArgs {
    fn default() -> Self {
        ImpactArgs {
            n: 4000,
            hours: 24.0,
            target: 0.5,
            gamma: vec![0.25, 0.7],
            v: vec![1.1, 1.5, 2.5],
            angle: vec![30.0, 60.0],
        }
    }
}

/// One impact of the grid: inputs, the two outcomes (M⊕) and the SPH cost.
struct Row {
    gamma: f64,
    v: f64,
    angle: f64,
    ls_regime: String,
    ls_lr: f64,
    ls_slr: f64,
    sph_regime: String,
    sph_lr: f64,
    sph_slr: f64,
    disc: f64,
    escaping: f64,
    steps: u64,
    wall_s: f64,
    cpu_s: f64,
    updates_per_s: f64,
}

pub fn run(opts: &BenchOptions, args: &ImpactArgs) -> Result<()> {
    anyhow::ensure!(
        (200..=2_000_000).contains(&args.n),
        "invalid --n {} (allowed: 200 ..= 2e6)",
        args.n
    );
    anyhow::ensure!(
        args.hours > 0.0 && args.hours <= 200.0,
        "invalid --hours {} (allowed: 0 < h <= 200)",
        args.hours
    );
    std::fs::create_dir_all(&opts.out)?;
    let cache = opts.out.join("impact-bodies");
    // Quick: the same grid, 1000 particles and 2 h after contact (about 2 min).
    let hours = if opts.quick {
        args.hours.min(2.0)
    } else {
        args.hours
    };
    let n_particles = if opts.quick { args.n.min(1000) } else { args.n };
    let mut rows = Vec::new();
    let total = Instant::now();
    for &gamma in &args.gamma {
        for &v in &args.v {
            for &angle in &args.angle {
                let scene = SphScene {
                    kind: "sph".into(),
                    target: BodyInput::new(args.target, 0.3),
                    impactor: BodyInput::new(args.target * gamma, 0.3),
                    n_particles,
                    v_over_vesc: v,
                    angle_deg: angle,
                    separation: 2.0,
                    duration_h: hours,
                    after_contact: true,
                    output_every_h: hours / 4.0,
                    remove_beyond_radii: 20.0,
                };
                let [st, si] = scene.body_specs();
                let (bt, bi) = (cached_body(&st, &cache)?, cached_body(&si, &cache)?);
                let (ls_regime, ls_lr, ls_slr) = scaling_law(&scene, bt.radius, bi.radius)?;
                let ls_regime = regime_class(ls_regime).to_string();
                let mut run = SphRun::with_bodies(&scene, bt, bi);
                let wall = Instant::now();
                let cpu0 = jobs::sys::process_cpu_seconds();
                while !run.done() {
                    run.step()
                        .with_context(|| format!("impact γ={gamma} v={v} θ={angle}"))?;
                }
                let wall_s = wall.elapsed().as_secs_f64();
                let cpu_s = jobs::sys::process_cpu_seconds() - cpu0;
                let out = run.outcome().context("impact assembled")?;
                let s = run.impact().context("impact assembled")?;
                let row = Row {
                    gamma,
                    v,
                    angle,
                    ls_regime,
                    ls_lr,
                    ls_slr,
                    sph_regime: regime_class(out.regime).into(),
                    sph_lr: out.largest.mass,
                    sph_slr: out.second.as_ref().map_or(0.0, |r| r.mass),
                    disc: out.disc_mass,
                    escaping: out.escaping_mass,
                    steps: s.sim.state.step,
                    wall_s,
                    cpu_s,
                    updates_per_s: s.updates / wall_s.max(1e-9),
                };
                eprintln!(
                    "γ = {gamma}, v = {v} v_esc, θ = {angle}°: SPH {} M_lr = {:.4} M_slr = {:.4}; LS12 {} M_lr = {:.4} M_slr = {:.4}; {} steps, {:.0} s wall (total {:.0} s)",
                    row.sph_regime, row.sph_lr, row.sph_slr, row.ls_regime, row.ls_lr, row.ls_slr,
                    row.steps, wall_s, total.elapsed().as_secs_f64()
                );
                rows.push(row);
                write(opts, &rows, args.target)?;
            }
        }
    }
    let agree = rows.iter().filter(|r| r.sph_regime == r.ls_regime).count();
    let rel: Vec<f64> = rows.iter().map(|r| r.sph_lr / r.ls_lr - 1.0).collect();
    let mean_abs = rel.iter().map(|x| x.abs()).sum::<f64>() / rel.len().max(1) as f64;
    println!(
        "{} impacts at N = {}, {hours} h after contact: regimes agree in {agree}; mean |M_lr,SPH/M_lr,LS12 − 1| = {mean_abs:.3}; total {:.0} s wall",
        rows.len(),
        n_particles,
        total.elapsed().as_secs_f64()
    );
    Ok(())
}

/// The LS12 outcome of `scene` at contact for body radii `rt`, `ri` (m): regime, M_lr and
/// M_slr (M⊕).
pub(crate) fn scaling_law(scene: &SphScene, rt: f64, ri: f64) -> Result<(Regime, f64, f64)> {
    let (mt, mi) = (
        scene.target.mass_earth * M_EARTH_KG,
        scene.impactor.mass_earth * M_EARTH_KG,
    );
    let r_coll = rt + ri;
    let mu = G_SI * (mt + mi);
    let v_esc = (2.0 * mu / r_coll).sqrt();
    let b = scene.angle_deg.to_radians().sin();
    let rel = setup_relative(mu, r_coll, scene.v_over_vesc * v_esc, b, r_coll)
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    let (t, i) = setup_pair((mt, rt), (mi, ri), rel, [0.0; 3], [0.0; 3]);
    let out = Resolver::new(CollisionModel::Ls2012, Units::Si)
        .resolve(&t, &i)
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    let m = |k: usize| out.remnants.get(k).map_or(0.0, |r| r.mass / M_EARTH_KG);
    Ok((out.regime, m(0), m(1)))
}

fn write(opts: &BenchOptions, rows: &[Row], target: f64) -> Result<()> {
    let table: Vec<Vec<String>> = rows
        .iter()
        .map(|r| {
            vec![
                r.gamma.to_string(),
                r.v.to_string(),
                r.angle.to_string(),
                r.ls_regime.clone(),
                format!("{:.6}", r.ls_lr),
                format!("{:.6}", r.ls_slr),
                r.sph_regime.clone(),
                format!("{:.6}", r.sph_lr),
                format!("{:.6}", r.sph_slr),
                format!("{:.6}", r.disc),
                format!("{:.6}", r.escaping),
                r.steps.to_string(),
                format!("{:.2}", r.wall_s),
                format!("{:.2}", r.cpu_s),
                format!("{:.4e}", r.updates_per_s),
            ]
        })
        .collect();
    plot::write_csv(
        &opts.out.join("impacts.csv"),
        &[
            "gamma",
            "v_over_vesc",
            "angle_deg",
            "ls12_regime",
            "ls12_m_lr_earth",
            "ls12_m_slr_earth",
            "sph_regime",
            "sph_m_lr_earth",
            "sph_m_slr_earth",
            "sph_disc_earth",
            "sph_escaping_earth",
            "steps",
            "wall_s",
            "cpu_s",
            "particle_updates_per_s",
        ],
        &table,
    )?;
    let points: Vec<ColorPoint> = rows
        .iter()
        .map(|r| ColorPoint {
            x: r.ls_lr / target,
            y: r.sph_lr / target,
            c: r.v,
        })
        .collect();
    plot::scatter_plot(
        &opts.out.join("impacts.png"),
        "Largest remnant: SPH against LS12 (over the target mass)",
        "LS12 M_lr / M_target",
        "SPH M_lr / M_target",
        (Scale::Linear, Scale::Linear),
        &points,
        "v_imp / v_esc",
        (1.0, 3.0),
        "no impact finished",
    )
}
