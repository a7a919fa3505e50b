//! Formation-driver benchmark (issue 7), written to `<out>/formation_*.csv` and `.png`:
//!
//! 0. the single-embryo scene to dispersal at the default hybrid step fraction and a 4×
//!    smaller one ([`crate::formation_single`]);
//! 1. one 10-embryo system (system 0 of the thesis-default population spec, seed 1: placement
//!    0.2–20 AU) to `t_end` on one core, wall time split by component, extrapolated to 10 Myr;
//! 2. the same with every skip disabled (`skips = false`);
//! 3. work against precision for the coupled model: an ensemble of systems at two accuracy
//!    settings (hybrid step and IAS15 tolerance, formation-step criteria), compared by
//!    two-sample KS tests of final masses, semi-major axes and collision counts, with cost.
//!
//! Extrapolation to 10 Myr: the cost per simulated year of each component over the second
//! half of the run (when the embryos' growth has settled into its slow phase) is carried on
//! until the disc's dispersal — the measured one when it happened, otherwise the lifetime the
//! population's calibration predicts for the sampled wind — and after dispersal only the N-body
//! and collision rates (no disc, growth or migration work then). The N-body rate is per
//! simulated year at a fixed hybrid step, so bodies lost to collisions make this an upper bound.

use crate::BenchOptions;
use anyhow::{Context, Result};
use model::collision::CollisionModel;
use model::migration;
use model::nbody::hybrid::Hybrid;
use model::nbody::ias15;
use model::nbody::simulation::DEFAULT_R_EJECT;
use model::nbody::Integrator;
use model::planet::growth::{Params as GrowthParams, M_EARTH_G};
use model::population::{sample_system, stats, PopulationSpec, SystemDraw};
use model::system::steps::StepControl;
use model::system::{Config, Embryo, NbodyConfig, SystemRun, Timing};
use model::units::{G_AU_MSUN_YR, M_SUN_G};
use plot::{self, Scale, Series};
use rayon::prelude::*;
use std::time::Instant;

/// One ensemble's accuracy, CPU time (s), final masses (M⊕), a (AU), collision counts.
type Ensemble = (Accuracy, f64, Vec<f64>, Vec<f64>, Vec<f64>);

/// Simulated time to extrapolate to, yr.
const T_EXTRAPOLATE: f64 = 1e7;

/// The ensemble's embryo range (AU) and count. Compact, so that orbits cross and bodies
/// collide within the ensemble's run: with the thesis placement (0.2–20 AU) and a 1 AU inner
/// edge the first collisions come after 2–3e5 yr [E17 §5.2] and are few.
const ENSEMBLE_A_MIN: f64 = 1.0;
const ENSEMBLE_A_MAX: f64 = 2.0;
const ENSEMBLE_EMBRYOS: usize = 10;

/// Accuracy settings of one run.
#[derive(Clone, Copy, Debug)]
struct Accuracy {
    name: &'static str,
    /// Hybrid steps per shortest current pericentre passage time (the driver's
    /// `dt_fraction` is its inverse).
    steps_per_orbit: f64,
    /// IAS15 tolerance inside encounters.
    epsilon: f64,
    /// Formation-step gas criterion and the planets' relative change per step.
    rel_change: f64,
    /// Largest formation step during an encounter, yr.
    encounter_dt: f64,
}

const DEFAULT: Accuracy = Accuracy {
    name: "default",
    steps_per_orbit: 30.0,
    epsilon: ias15::DEFAULT_EPSILON,
    rel_change: 0.02,
    encounter_dt: 100.0,
};

const FINE: Accuracy = Accuracy {
    name: "fine",
    steps_per_orbit: 60.0,
    epsilon: 0.1 * ias15::DEFAULT_EPSILON,
    rel_change: 0.01,
    encounter_dt: 50.0,
};

/// The run configuration of one sampled system (the formation scene's defaults otherwise:
/// star radius 0.005 AU, r_eject 1000 AU, `ls2012`, detection radius (4.4)).
fn config(draw: &SystemDraw, t_end: f64, acc: Accuracy, skips: bool, fixed_step: bool) -> Config {
    let disc = draw.disc.clone();
    let mut growth = GrowthParams::default();
    growth.planetesimal.radius = disc.planetesimal_radius * 100.0;
    growth.planetesimal.density = disc.planetesimal_density;
    growth.rel_change = acc.rel_change;
    let a_min = draw
        .embryos
        .iter()
        .map(|e| e.a)
        .fold(f64::INFINITY, f64::min);
    let period = std::f64::consts::TAU * (a_min.powi(3) / (G_AU_MSUN_YR * disc.m_star)).sqrt();
    let steps = StepControl {
        rel_change: acc.rel_change,
        encounter_dt: acc.encounter_dt,
        ..StepControl::default()
    };
    let embryos = draw
        .embryos
        .iter()
        .enumerate()
        .map(|(k, e)| Embryo {
            name: format!("e{k}"),
            mass: e.mass * M_SUN_G / M_EARTH_G,
            a: e.a,
            e: e.e,
            inc: e.inc,
            node: e.node,
            peri: e.peri,
            mean_anomaly: e.mean_anomaly,
        })
        .collect();
    Config {
        t_end: Some(t_end),
        continuation: 0.0,
        skips,
        star_radius: 0.005,
        disc,
        growth,
        migration: migration::Params::default(),
        physics: Default::default(),
        steps,
        nbody: NbodyConfig {
            integrator: Integrator::Hybrid(Hybrid::new(period / acc.steps_per_orbit, acc.epsilon)),
            collision_model: CollisionModel::Ls2012,
            r_eject: DEFAULT_R_EJECT,
            detection_radius: Default::default(),
            dt_fraction: (!fixed_step).then_some(1.0 / acc.steps_per_orbit),
            sph: None,
        },
        embryos,
    }
}

/// One finished run: its state, the timing at the last slice end before half time (and that
/// time, yr), the wall time.
struct Finished {
    run: SystemRun,
    half: Timing,
    t_half: f64,
    wall: f64,
    /// CPU time of the run's thread, s: the one-core cost, whatever else loads the machine.
    cpu: f64,
}

fn run(cfg: Config, log_every: f64) -> Result<Finished> {
    let t_end = cfg.t_end.unwrap_or(f64::INFINITY);
    let mut run = SystemRun::new(cfg).context("building the formation run")?;
    let start = Instant::now();
    let cpu0 = jobs::sys::thread_cpu_seconds();
    let mut half = (Timing::default(), 0.0);
    let mut next_log = log_every;
    loop {
        // Small slices, so the half-time snapshot is close to t_end / 2.
        let p = run.advance(1000)?;
        if p.t <= 0.5 * t_end {
            half = (run.timing().clone(), p.t);
        }
        if log_every > 0.0 && start.elapsed().as_secs_f64() >= next_log {
            next_log += log_every;
            eprintln!(
                "  t = {:.4e} yr, {} bodies, {:.0} s",
                p.t,
                run.records().iter().filter(|r| r.fate.is_present()).count(),
                start.elapsed().as_secs_f64()
            );
        }
        if p.done {
            break;
        }
    }
    let wall = start.elapsed().as_secs_f64();
    Ok(Finished {
        run,
        half: half.0,
        t_half: half.1,
        wall,
        cpu: jobs::sys::thread_cpu_seconds() - cpu0,
    })
}

fn components(t: &Timing) -> [(&'static str, f64); 6] {
    [
        ("disc", t.disc),
        ("growth", t.growth),
        ("migration", t.migration),
        ("nbody", t.nbody),
        ("collisions", t.collisions),
        ("other", t.other),
    ]
}

/// Wall time to `target` yr (≥ the run's end) by the module's method, s; and the dispersal
/// time used.
fn extrapolate(f: &Finished, lifetime_expected: f64, target: f64) -> (f64, f64) {
    let t_end = f.run.time();
    let end = f.run.timing();
    let span = t_end - f.t_half;
    let rate = |now: f64, then: f64| (now - then) / span;
    let all = rate(end.total(), f.half.total());
    let nbody = rate(end.nbody + end.collisions, f.half.nbody + f.half.collisions);
    let t_disp = f.run.disc_lifetime().unwrap_or(lifetime_expected);
    let before = (t_disp.min(target) - t_end).max(0.0);
    let after = (target - t_disp.max(t_end)).max(0.0);
    (end.total() + all * before + nbody * after, t_disp)
}

/// Two-sample KS statistic D = sup |F₁ − F₂| and its asymptotic p-value
/// (`stats::ks_p_value` at the effective size n₁n₂/(n₁+n₂)).
pub(crate) fn ks2(a: &[f64], b: &[f64]) -> (f64, f64) {
    let mut a = a.to_vec();
    let mut b = b.to_vec();
    a.sort_by(f64::total_cmp);
    b.sort_by(f64::total_cmp);
    let (na, nb) = (a.len() as f64, b.len() as f64);
    if a.is_empty() || b.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let (mut i, mut j, mut d) = (0, 0, 0.0_f64);
    while i < a.len() && j < b.len() {
        let x = a[i].min(b[j]);
        while i < a.len() && a[i] <= x {
            i += 1;
        }
        while j < b.len() && b[j] <= x {
            j += 1;
        }
        d = d.max((i as f64 / na - j as f64 / nb).abs());
    }
    let n_eff = (na * nb / (na + nb)).round().max(1.0) as usize;
    (d, stats::ks_p_value(d, n_eff))
}

/// `popsynth bench formation`.
pub fn run_bench(opts: &BenchOptions, args: &FormationArgs) -> Result<()> {
    std::fs::create_dir_all(&opts.out)?;
    let t_single = args.t_end.unwrap_or(if opts.quick { 2e3 } else { 1e6 });
    let n_ens = args.n_systems.unwrap_or(if opts.quick { 4 } else { 20 });
    let t_ens = args
        .ensemble_t_end
        .unwrap_or(if opts.quick { 1e3 } else { 2e5 });
    let a_min_ens = args.ensemble_a_min.unwrap_or(ENSEMBLE_A_MIN);
    let a_max_ens = args.ensemble_a_max.unwrap_or(ENSEMBLE_A_MAX);
    let embryos_ens = args.ensemble_embryos.unwrap_or(ENSEMBLE_EMBRYOS);
    // Thesis defaults (placement 0.2–20 AU, 10 embryos), seed 1.
    let spec = PopulationSpec::new("bench-formation", n_ens.max(1) as u64, 1);
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!("load average at start: {}", load.trim());

    // 0: the single-embryo scene to dispersal at two hybrid step fractions.
    if args.single_embryo.unwrap_or(!opts.quick) {
        crate::formation_single::run_bench(opts)?;
    }

    // 1–2: one system, skips on and off.
    let draw = sample_system(&spec, 0)?;
    let mut rows = Vec::new();
    let mut bars = Vec::new();
    // Without skips the N-body is ~15x slower (measured to 2e5 yr): a shorter run gives its rate.
    let t_off = args
        .no_skips_t_end
        .unwrap_or(if opts.quick { 300.0 } else { t_single.min(2e5) });
    for (skips, t_single) in [(true, t_single), (false, t_off)] {
        if t_single <= 0.0 {
            continue;
        }
        let name = if skips { "skips on" } else { "skips off" };
        eprintln!("formation: system 0, {name}, to {t_single:e} yr");
        let f = run(
            config(
                &draw,
                t_single,
                DEFAULT,
                skips,
                args.fixed_step.unwrap_or(false),
            ),
            60.0,
        )?;
        let (t10, t_disp) = extrapolate(&f, draw.lifetime_expected, T_EXTRAPOLATE);
        let (t1, _) = extrapolate(&f, draw.lifetime_expected, 1e6_f64.max(t_single));
        let t = f.run.timing();
        let s = f.run.skips();
        let survivors = f
            .run
            .records()
            .iter()
            .filter(|r| r.fate.is_present())
            .count();
        println!(
            "formation system 0 ({name}) to {t_single:e} yr: wall {:.2} s, cpu {:.2} s (components {:.2} s: {}), {} formation steps, {} N-body steps, {} collisions, {survivors} bodies left, budget error {:.1e}; skips: after_dispersal {}, single_body {} (N-body steps saved {}), far_pairs {} (missed {}); extrapolated to 1e6 yr: {:.0} s, to 1e7 yr: {:.0} s (dispersal at {:.3e} yr{})",
            f.wall,
            f.cpu,
            t.total(),
            components(t)
                .iter()
                .map(|(k, v)| format!("{k} {v:.2}"))
                .collect::<Vec<_>>()
                .join(", "),
            f.run.steps(),
            f.run.result().nbody_steps,
            f.run.collisions().len(),
            f.run.budget().relative_error,
            s.after_dispersal,
            s.single_body,
            s.single_body_steps_saved,
            s.far_pairs,
            s.far_pairs_missed,
            t1,
            t10,
            t_disp,
            if f.run.disc_lifetime().is_some() {
                ", measured"
            } else {
                ", calibration's prediction"
            }
        );
        let mut row = vec![
            name.to_string(),
            t_single.to_string(),
            format!("{:.4}", f.wall),
            format!("{:.2}", f.cpu),
        ];
        row.extend(components(t).iter().map(|(_, v)| format!("{v:.4}")));
        row.extend([
            f.run.steps().to_string(),
            f.run.result().nbody_steps.to_string(),
            f.run.collisions().len().to_string(),
            survivors.to_string(),
            s.after_dispersal.to_string(),
            s.single_body.to_string(),
            s.far_pairs.to_string(),
            s.far_pairs_missed.to_string(),
            format!("{t_disp:.6e}"),
            format!("{t1:.1}"),
            format!("{t10:.1}"),
        ]);
        rows.push(row);
        bars.push(Series {
            name: name.to_string(),
            points: components(t)
                .iter()
                .enumerate()
                .map(|(k, (_, v))| (k as f64 + 1.0, *v))
                .collect(),
        });
    }
    let mut header = vec!["case", "t_end_yr", "wall_s", "cpu_s"];
    header.extend(components(&Timing::default()).iter().map(|(k, _)| *k));
    header.extend([
        "formation_steps",
        "nbody_steps",
        "n_collisions",
        "bodies_left",
        "skip_after_dispersal",
        "skip_single_body",
        "skip_far_pairs",
        "far_pairs_missed",
        "dispersal_yr",
        "extrapolated_1e6yr_s",
        "extrapolated_1e7yr_s",
    ]);
    plot::write_csv(&opts.out.join("formation_system.csv"), &header, &rows)?;
    plot::line_plot(
        &opts.out.join("formation_system.png"),
        "Wall time: 1 disc, 2 growth, 3 migr., 4 N-body, 5 coll., 6 other",
        "component",
        "wall time [s]",
        (Scale::Linear, Scale::Log),
        &bars,
    )?;

    // 3: work–precision over an ensemble.
    let mut ens_spec = spec.clone();
    ens_spec.embryos.a_min = a_min_ens;
    ens_spec.embryos.a_max = a_max_ens;
    ens_spec.n_embryos = embryos_ens;
    ens_spec.validate()?;
    let mut rows = Vec::new();
    let mut finals: Vec<Ensemble> = Vec::new();
    if n_ens == 0 {
        return Ok(());
    }
    // Systems run in parallel on the rayon pool (RAYON_NUM_THREADS); each run's CPU time is
    // its own thread's, so the cost figures do not depend on the parallelism. One system per
    // task: their costs differ by 10x (encounter phases), and a chunk would keep a thread
    // busy while the other idles.
    let jobs: Vec<(Accuracy, u64)> = [DEFAULT, FINE]
        .iter()
        .flat_map(|&acc| (0..n_ens as u64).map(move |i| (acc, i)))
        .filter(|&(_, i)| args.ensemble_system.is_none_or(|only| only == i))
        .collect();
    let done = jobs
        .par_iter()
        .with_max_len(1)
        .map(|&(acc, i)| -> Result<Finished> {
            let draw = sample_system(&ens_spec, i)?;
            let f = run(config(&draw, t_ens, acc, true, false), 0.0)?;
            eprintln!(
                "  ensemble ({}) system {i}: cpu {:.1} s, {} formation steps, {} collisions",
                acc.name,
                f.cpu,
                f.run.steps(),
                f.run.collisions().len()
            );
            Ok(f)
        })
        .collect::<Result<Vec<_>>>()?;
    for acc in [DEFAULT, FINE] {
        let (mut wall, mut cpu) = (0.0, 0.0);
        let (mut masses, mut axes, mut counts) = (Vec::new(), Vec::new(), Vec::new());
        let runs = jobs
            .iter()
            .zip(&done)
            .filter(|((a, _), _)| a.name == acc.name);
        for (&(_, i), f) in runs {
            wall += f.wall;
            cpu += f.cpu;
            for r in f.run.records().iter().filter(|r| r.fate.is_present()) {
                masses.push(r.m_core + r.m_env);
                axes.push(r.a);
            }
            counts.push(f.run.collisions().len() as f64);
            rows.push(vec![
                acc.name.to_string(),
                i.to_string(),
                format!("{:.4}", f.wall),
                format!("{:.2}", f.cpu),
                f.run.steps().to_string(),
                f.run.result().nbody_steps.to_string(),
                f.run.collisions().len().to_string(),
                f.run
                    .records()
                    .iter()
                    .filter(|r| r.fate.is_present())
                    .count()
                    .to_string(),
                format!("{:.3e}", f.run.budget().relative_error),
            ]);
        }
        println!(
            "formation ensemble ({}) {n_ens} systems of {embryos_ens} embryos in {a_min_ens}–{a_max_ens} AU, to {t_ens:e} yr: wall {wall:.2} s, cpu {cpu:.2} s, {} bodies left, {} collisions",
            acc.name,
            masses.len(),
            counts.iter().sum::<f64>()
        );
        finals.push((acc, cpu, masses, axes, counts));
    }
    plot::write_csv(
        &opts.out.join("formation_ensemble.csv"),
        &[
            "accuracy",
            "system",
            "wall_s",
            "cpu_s",
            "formation_steps",
            "nbody_steps",
            "collisions",
            "bodies_left",
            "budget_error",
        ],
        &rows,
    )?;
    let (d, f) = (&finals[0], &finals[1]);
    let mut ks_rows = Vec::new();
    let mut pts = Vec::new();
    for (k, (what, x, y)) in [
        ("final mass", &d.2, &f.2),
        ("final a", &d.3, &f.3),
        ("collision count", &d.4, &f.4),
    ]
    .iter()
    .enumerate()
    {
        let (dks, p) = ks2(x, y);
        println!(
            "formation KS {what}: D = {dks:.3}, p = {p:.3} (n = {}, {}); cpu default {:.2} s, fine {:.2} s",
            x.len(),
            y.len(),
            d.1,
            f.1
        );
        ks_rows.push(vec![
            what.to_string(),
            x.len().to_string(),
            y.len().to_string(),
            format!("{dks:.4}"),
            format!("{p:.4}"),
            format!("{:.3}", d.1),
            format!("{:.3}", f.1),
        ]);
        pts.push((k, dks));
    }
    plot::write_csv(
        &opts.out.join("formation_ks.csv"),
        &[
            "quantity",
            "n_default",
            "n_fine",
            "ks_d",
            "ks_p",
            "cpu_default_s",
            "cpu_fine_s",
        ],
        &ks_rows,
    )?;
    // The compared distributions themselves: empirical CDFs of the final masses.
    let ecdf = |v: &[f64]| {
        let mut v = v.to_vec();
        v.sort_by(f64::total_cmp);
        let n = v.len() as f64;
        v.iter()
            .enumerate()
            .map(|(k, &x)| (x, (k + 1) as f64 / n))
            .collect::<Vec<_>>()
    };
    let series = vec![
        Series {
            name: format!("default ({:.1} s)", d.1),
            points: ecdf(&d.2),
        },
        Series {
            name: format!("fine ({:.1} s)", f.1),
            points: ecdf(&f.2),
        },
    ];
    plot::line_plot(
        &opts.out.join("formation_ensemble.png"),
        &format!(
            "{n_ens} systems to {t_ens:e} yr at two accuracies: final masses (KS D = {:.3}, p = {:.3})",
            pts[0].1,
            ks2(&d.2, &f.2).1
        ),
        "final mass [M_earth]",
        "cumulative fraction of surviving bodies",
        (Scale::Log, Scale::Linear),
        &series,
    )?;
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!("load average at end: {}", load.trim());
    println!("formation benchmark written to {}", opts.out.display());
    Ok(())
}

/// Options of `popsynth bench formation`.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct FormationArgs {
    /// End time of the single-system runs, yr (default 1e6, --quick 2e3).
    #[arg(long)]
    pub t_end: Option<f64>,
    /// End time of the run with every skip off, yr (default min(t_end, 2e5), --quick 300;
    /// 0: not run).
    #[arg(long)]
    pub no_skips_t_end: Option<f64>,
    /// Systems in the work–precision ensemble (default 20, --quick 4; 0: no ensemble).
    #[arg(long)]
    pub n_systems: Option<usize>,
    /// End time of the ensemble runs, yr (default 2e5, --quick 1e3).
    #[arg(long)]
    pub ensemble_t_end: Option<f64>,
    /// Inner end of the ensemble's embryo range, AU (default 1): a larger inner edge makes the
    /// hybrid step longer.
    #[arg(long)]
    pub ensemble_a_min: Option<f64>,
    /// Outer end of the ensemble's embryo range, AU (default 2).
    #[arg(long)]
    pub ensemble_a_max: Option<f64>,
    /// Embryos per ensemble system (default 10; the spec's packing rule allows 12 in 1–2 AU,
    /// but 12 fail to place in some draws where the isolation mass excludes part of the range).
    #[arg(long)]
    pub ensemble_embryos: Option<usize>,
    /// Run only this ensemble system (at both accuracies), e.g. the step-collapse case of
    /// `docs/defects.md` (fine system 13).
    #[arg(long)]
    pub ensemble_system: Option<u64>,
    /// Run the single-embryo scene to dispersal at two hybrid step fractions (default true,
    /// --quick false).
    #[arg(long)]
    pub single_embryo: Option<bool>,
    /// The single-system runs at the hybrid step fixed at 1/30 of the innermost initial
    /// period (the set-up before decision N13), for comparison (default false).
    #[arg(long)]
    pub fixed_step: Option<bool>,
}

#[cfg(test)]
mod tests {
    use super::ks2;

    #[test]
    fn two_sample_ks_distance() {
        let (d, p) = ks2(&[1.0, 2.0, 3.0, 4.0], &[1.0, 2.0, 3.0, 4.0]);
        assert_eq!(d, 0.0);
        assert!(p > 0.99);
        let (d, _) = ks2(&[1.0, 2.0], &[3.0, 4.0]);
        assert_eq!(d, 1.0);
        let (d, _) = ks2(&[1.0, 3.0], &[2.0, 4.0]);
        assert!((d - 0.5).abs() < 1e-15);
    }
}
