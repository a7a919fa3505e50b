//! `popsynth bench migration-step`: the formation step's migration limit (decision F18).
//!
//! 1. Convergence. One planet of fixed mass (growth off, so only the orbit changes) migrates
//!    in the default disc for `t_end` yr; its final a against f_mig, relative to the finest
//!    f_mig run (the f_mig → 0 limit). Cases: a planet migrating freely (no zero-torque point
//!    on its way) and one that runs into a zero-torque point. `off` is the step without any
//!    migration limit (1e4-yr steps; since F19 still with the two-stage update).
//! 2. Cost. Formation runs with growth on (the `bench formation` 10-embryo system with the
//!    thesis placement, and the first two compact-ensemble systems) to `t_end`: thread CPU
//!    time and formation steps against f_mig.
//!
//! Units: a in AU, times in yr, CPU in s.

use crate::BenchOptions;
use anyhow::{Context, Result};
use model::disc::DiscParams;
use model::migration;
use model::nbody::hybrid::Hybrid;
use model::nbody::ias15;
use model::nbody::simulation::DEFAULT_R_EJECT;
use model::nbody::Integrator;
use model::planet::growth::Params as GrowthParams;
use model::system::steps::StepControl;
use model::system::{Config, Embryo, NbodyConfig, Physics, SystemRun};
use model::units::G_AU_MSUN_YR;
use plot::{self, Scale, Series};

/// The f_mig values measured; ∞ is `off`.
const F_MIG: [f64; 11] = [
    f64::INFINITY,
    0.2,
    0.1,
    1.0 / 20.0,
    1.0 / 50.0,
    1.0 / 100.0,
    1.0 / 200.0,
    1.0 / 400.0,
    1.0 / 800.0,
    1.0 / 1600.0,
    1.0 / 6400.0,
];

/// One convergence case: a planet of `mass` M⊕ starting at `a` AU, for `t_end` yr.
struct Case {
    name: &'static str,
    mass: f64,
    a: f64,
    t_end: f64,
}

fn label(f: f64) -> String {
    if f.is_finite() {
        format!("1/{:.0}", 1.0 / f)
    } else {
        "off".into()
    }
}

/// A formation run of `embryos` in the default disc (`n_cells` 120) with hybrid P/30.
fn config(embryos: Vec<Embryo>, t_end: f64, f_mig: f64, physics: Physics) -> Config {
    let a_min = embryos.iter().map(|e| e.a).fold(f64::INFINITY, f64::min);
    let period = std::f64::consts::TAU * (a_min.powi(3) / G_AU_MSUN_YR).sqrt();
    Config {
        t_end: Some(t_end),
        continuation: 0.0,
        skips: true,
        star_radius: 0.005,
        disc: DiscParams {
            n_cells: 120,
            ..DiscParams::default()
        },
        growth: GrowthParams::default(),
        migration: migration::Params::default(),
        physics,
        steps: StepControl {
            f_mig,
            ..StepControl::default()
        },
        nbody: NbodyConfig {
            integrator: Integrator::Hybrid(Hybrid::new(period / 30.0, ias15::DEFAULT_EPSILON)),
            collision_model: Default::default(),
            r_eject: DEFAULT_R_EJECT,
            detection_radius: Default::default(),
            dt_fraction: Some(model::system::DEFAULT_DT_FRACTION),
            sph: None,
        },
        embryos,
    }
}

fn embryo(name: String, mass: f64, a: f64, mean_anomaly: f64) -> Embryo {
    Embryo {
        name,
        mass,
        a,
        e: 0.0,
        inc: 1e-3,
        node: 0.0,
        peri: 0.0,
        mean_anomaly,
    }
}

/// Runs `cfg` to its end: (final a of each survivor, formation steps, thread CPU s).
fn run(cfg: Config) -> Result<(Vec<f64>, u64, f64)> {
    let cpu0 = jobs::sys::thread_cpu_seconds();
    let mut run = SystemRun::new(cfg).context("building the formation run")?;
    while !run.advance(1 << 20)?.done {}
    let cpu = jobs::sys::thread_cpu_seconds() - cpu0;
    let a = run
        .records()
        .iter()
        .filter(|r| r.fate == model::system::Fate::Survived)
        .map(|r| r.a)
        .collect();
    Ok((a, run.steps(), cpu))
}

/// `popsynth bench migration-step`.
pub fn run_bench(opts: &BenchOptions) -> Result<()> {
    std::fs::create_dir_all(&opts.out)?;
    let scale = if opts.quick { 0.1 } else { 1.0 };
    // Zero-torque points of the default disc at t = 0 (`bench migration`'s map): 10 M⊕ has a
    // convergent one near 1.9 AU (outward inside it, inward outside); 20 M⊕ migrates inward
    // from 3 AU with none down to the inner edge.
    let cases = [
        Case {
            name: "free",
            mass: 20.0,
            a: 3.0,
            t_end: 2e4 * scale,
        },
        Case {
            name: "trap from outside",
            mass: 10.0,
            a: 3.0,
            t_end: 5e4 * scale,
        },
        Case {
            name: "trap from inside",
            mass: 10.0,
            a: 1.0,
            t_end: 5e4 * scale,
        },
    ];
    let orbit_only = Physics {
        solid_accretion: false,
        gas_accretion: false,
        collisions: false,
        ..Physics::default()
    };
    let mut rows = Vec::new();
    let mut series = Vec::new();
    for case in &cases {
        let mut results = Vec::new();
        for &f in &F_MIG {
            let em = embryo("p".into(), case.mass, case.a, 0.0);
            let (a, steps, cpu) = run(config(vec![em], case.t_end, f, orbit_only.clone()))?;
            eprintln!(
                "  {} f_mig {}: a = {:.6} AU, {steps} steps, cpu {cpu:.2} s",
                case.name,
                label(f),
                a[0]
            );
            results.push((f, a[0], steps, cpu));
        }
        let a_ref = results.last().expect("F_MIG is not empty").1;
        let mut points = Vec::new();
        for &(f, a, steps, cpu) in &results {
            let err = (a - a_ref).abs() / a_ref;
            println!(
                "migration-step {} ({} M_earth from {} AU, {:e} yr): f_mig {}: a = {a:.6} AU, |a - a_ref|/a_ref = {err:.2e}, {steps} formation steps, cpu {cpu:.2} s",
                case.name,
                case.mass,
                case.a,
                case.t_end,
                label(f)
            );
            rows.push(vec![
                case.name.to_string(),
                label(f),
                format!("{a:.8}"),
                format!("{err:.3e}"),
                steps.to_string(),
                format!("{cpu:.3}"),
            ]);
            if f.is_finite() && f != F_MIG[F_MIG.len() - 1] {
                points.push((f, err.max(1e-12)));
            }
        }
        series.push(Series {
            name: format!("{} ({} M⊕ from {} AU)", case.name, case.mass, case.a),
            points,
        });
    }
    plot::write_csv(
        &opts.out.join("migration_step_convergence.csv"),
        &[
            "case",
            "f_mig",
            "a_final_au",
            "rel_error",
            "formation_steps",
            "cpu_s",
        ],
        &rows,
    )?;
    plot::line_plot(
        &opts.out.join("migration_step_convergence.png"),
        "final a against f_mig (relative to the finest)",
        "f_mig",
        "|a - a_ref| / a_ref",
        (Scale::Log, Scale::Log),
        &series,
    )?;

    // 2. Cost on formation runs with growth on.
    let t_cost = if opts.quick { 2e3 } else { 1e5 };
    let spec = model::population::PopulationSpec::new("bench-migration-step", 2, 1);
    let mut compact = spec.clone();
    compact.embryos.a_min = 1.0;
    compact.embryos.a_max = 2.0;
    compact.validate()?;
    let systems = [
        (
            "thesis placement, system 0",
            model::population::sample_system(&spec, 0)?,
        ),
        (
            "compact, system 0",
            model::population::sample_system(&compact, 0)?,
        ),
        (
            "compact, system 1",
            model::population::sample_system(&compact, 1)?,
        ),
    ];
    let mut cost_rows = Vec::new();
    for (name, draw) in &systems {
        for f in [f64::INFINITY, 1.0 / 50.0, 1.0 / 400.0] {
            let embryos = draw
                .embryos
                .iter()
                .enumerate()
                .map(|(k, e)| {
                    embryo(
                        format!("e{k}"),
                        e.mass / model::units::M_EARTH_MSUN,
                        e.a,
                        e.mean_anomaly,
                    )
                })
                .collect();
            let mut cfg = config(embryos, t_cost, f, Physics::default());
            cfg.disc = draw.disc.clone();
            cfg.growth.planetesimal.radius = cfg.disc.planetesimal_radius * 100.0;
            cfg.growth.planetesimal.density = cfg.disc.planetesimal_density;
            let (_, steps, cpu) = run(cfg)?;
            println!(
                "migration-step cost {name} to {t_cost:e} yr: f_mig {}: {steps} formation steps, cpu {cpu:.2} s",
                label(f)
            );
            cost_rows.push(vec![
                name.to_string(),
                label(f),
                steps.to_string(),
                format!("{cpu:.3}"),
            ]);
        }
    }
    plot::write_csv(
        &opts.out.join("migration_step_cost.csv"),
        &["system", "f_mig", "formation_steps", "cpu_s"],
        &cost_rows,
    )?;
    println!(
        "wrote migration_step_convergence.csv, migration_step_convergence.png, migration_step_cost.csv to {}",
        opts.out.display()
    );
    Ok(())
}
