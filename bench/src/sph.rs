//! `popsynth bench sph`: SPH throughput and tree work–precision.
//!
//! - particle-updates per second (per core) for the hydro sums and for tree
//!   gravity at N = 1e4 and 1e5 (1e4 only with --quick), on 1 and 2 threads
//!   (strong scaling), for an Earth-mass Fe/dunite body placed on its 1-D
//!   profile;
//! - tree opening angle θ against the median and p99 relative force error
//!   (direct summation on a subsample) and gravity time: CSV + PNG;
//! - wall time per simulated hour of an Earth-mass impact, extrapolated from a
//!   short run of the impact at first contact (`--scaling` alone runs only
//!   this part and the throughput; `--million` adds N = 1e6);
//! - `--convergence`: the largest-remnant mass of one oblique impact at
//!   N = 2e3, 1e4, 5e4 (`--n`) against the Leinhardt & Stewart (2012)
//!   prediction of `model::collision` (`ls2012`) for the same impact;
//! - `--profile`: the 1-D hydrostatic profile of an Earth-mass Fe/granite body
//!   as CSV, for `scripts/woma_profile_compare.py` (WoMa oracle).
//!
//! The machine load average is written next to every timing.

use crate::local_impact::{run_scene_observed, LocalImpactScene};
use crate::BenchOptions;
use anyhow::{Context, Result};
use model::impact::sph_run::{BodyInput, SphScene};
use model::sph::eos::{EosTable, TillotsonMaterial};
use model::sph::hydro::{derivatives, Gravity};
use model::sph::integrate::Sim;
use model::sph::orbit::ImpactGeometry;
use model::sph::setup::{
    hydrostatic_profile, mean_h, place_particles, planet_config, BodySpec, Profile, ThermalModel,
};
use model::sph::tree::{direct_gravity_at, Tree};
use model::sph::Particles;
use model::units::G_SI;
use model::units::M_EARTH_KG;
use model::vec3::{add, norm, sub};
use plot::{self, Scale, Series};
use rayon::prelude::*;
use std::time::Instant;

/// Options of `popsynth bench sph` beyond `--out`/`--quick`.
#[derive(clap::Args, Debug, Clone)]
pub struct SphArgs {
    /// Only throughput and strong scaling (1 and 2 threads) plus the wall time
    /// per simulated hour of an Earth-mass impact (rerun this on a quiet machine).
    #[arg(long)]
    pub scaling: bool,
    /// Add N = 1e6 to the throughput (about 1 GB of memory, minutes per thread count).
    #[arg(long)]
    pub million: bool,
    /// Largest-remnant convergence study against Leinhardt & Stewart (2012).
    #[arg(long)]
    pub convergence: bool,
    /// Particle counts of the convergence study.
    #[arg(long, value_delimiter = ',', default_values_t = [2000usize, 10_000, 50_000])]
    pub n: Vec<usize>,
    /// Simulated hours after first contact in the convergence study.
    #[arg(long, default_value_t = 10.0)]
    pub hours_after_contact: f64,
    /// Particle count of the wall-time-per-simulated-hour impact run.
    #[arg(long, default_value_t = 100_000)]
    pub impact_n: usize,
    /// Only the impact wall-time measurement (time per step at `--impact-n`).
    #[arg(long)]
    pub impact_only: bool,
    /// Only write the 1-D profile CSV for the WoMa comparison.
    #[arg(long)]
    pub profile: bool,
}

impl Default for SphArgs {
    fn default() -> Self {
        SphArgs {
            scaling: false,
            million: false,
            convergence: false,
            n: vec![2000, 10_000, 50_000],
            hours_after_contact: 10.0,
            impact_n: 100_000,
            impact_only: false,
            profile: false,
        }
    }
}

/// 1-minute load average (from /proc/loadavg), NaN where unavailable.
fn load_avg() -> f64 {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|s| s.split_whitespace().next().and_then(|v| v.parse().ok()))
        .unwrap_or(f64::NAN)
}

fn profile_of(spec: &BodySpec) -> Result<Profile> {
    hydrostatic_profile(spec).map_err(|e| anyhow::anyhow!("{e}"))
}

fn earth(n: usize) -> Result<Particles> {
    let spec = BodySpec::earth_like(1.0, n);
    let prof = profile_of(&spec)?;
    Ok(place_particles(&spec, &prof, 1.1427, 0))
}

fn time<T>(f: impl FnOnce() -> T) -> (T, f64) {
    let t = Instant::now();
    let r = f();
    (r, t.elapsed().as_secs_f64())
}

/// Run the benchmark parts `args` selects: by default throughput + scaling,
/// impact wall time per simulated hour, tree θ and the profile CSV;
/// `--convergence`, `--scaling` and `--profile` run only their part.
pub fn run(opts: &BenchOptions, args: &SphArgs) -> Result<()> {
    if args.convergence {
        return convergence(opts, args);
    }
    if args.profile {
        return profile_csv(opts);
    }
    if args.impact_only {
        return impact_wall_time(opts, args);
    }
    throughput(opts, args)?;
    impact_wall_time(opts, args)?;
    if args.scaling {
        return Ok(());
    }
    tree_theta(opts)?;
    profile_csv(opts)
}

/// Particle-updates per second (per core) of the hydro sums and tree gravity on
/// 1 and 2 threads: `sph_throughput.csv`, `sph_scaling.png`.
fn throughput(opts: &BenchOptions, args: &SphArgs) -> Result<()> {
    let mut sizes: Vec<usize> = if opts.quick {
        vec![10_000]
    } else {
        vec![10_000, 100_000]
    };
    if args.million {
        sizes.push(1_000_000);
    }
    let mut rows = Vec::new();
    let mut scaling: Vec<Series> = Vec::new();
    for &n in &sizes {
        let p = earth(n)?;
        let np = p.len();
        let mut cfg = planet_config(
            &[TillotsonMaterial::Iron, TillotsonMaterial::Dunite],
            mean_h(&p),
        );
        let eos = EosTable::new(&cfg.materials).map_err(|e| anyhow::anyhow!("{e}"))?;
        let mut hydro_pts = Vec::new();
        let mut grav_pts = Vec::new();
        for threads in [1usize, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()?;
            let load = load_avg();
            let (hydro_s, grav_s) = pool.install(|| {
                cfg.hydro.gravity = Gravity::None;
                let (_, hydro_s) = time(|| derivatives(&p, &cfg.hydro, &eos, &cfg.limits));
                let (_, grav_s) = time(|| {
                    let t = Tree::build(&p.pos, &p.mass, &p.h);
                    (0..np)
                        .into_par_iter()
                        .map(|i| {
                            t.gravity_at(i, 0.7, &p.pos, &p.mass, &p.h, cfg.hydro.softening)
                                .0[0]
                        })
                        .sum::<f64>()
                });
                (hydro_s, grav_s)
            });
            let hu = np as f64 / hydro_s / threads as f64;
            let gu = np as f64 / grav_s / threads as f64;
            hydro_pts.push((threads as f64, np as f64 / hydro_s));
            grav_pts.push((threads as f64, np as f64 / grav_s));
            rows.push(vec![
                np.to_string(),
                threads.to_string(),
                format!("{hydro_s:.4}"),
                format!("{grav_s:.4}"),
                format!("{hu:.4e}"),
                format!("{gu:.4e}"),
                format!("{load:.2}"),
            ]);
            eprintln!(
                "N={np} threads={threads}: hydro {hydro_s:.3} s ({hu:.3e} upd/s/core), gravity {grav_s:.3} s ({gu:.3e} upd/s/core), load avg {load:.2}"
            );
        }
        scaling.push(Series {
            name: format!("hydro N={np}"),
            points: hydro_pts,
        });
        scaling.push(Series {
            name: format!("gravity N={np}"),
            points: grav_pts,
        });
    }
    plot::write_csv(
        &opts.out.join("sph_throughput.csv"),
        &[
            "n",
            "threads",
            "hydro_s",
            "gravity_s",
            "hydro_updates_per_s_per_core",
            "gravity_updates_per_s_per_core",
            "load_avg_1min",
        ],
        &rows,
    )?;
    plot::line_plot(
        &opts.out.join("sph_scaling.png"),
        "SPH strong scaling (Earth-mass body)",
        "threads",
        "particle updates per second",
        (Scale::Linear, Scale::Log),
        &scaling,
    )?;
    Ok(())
}

/// Tree work–precision: θ against force error and gravity time
/// (`sph_tree_theta.csv/png`).
fn tree_theta(opts: &BenchOptions) -> Result<()> {
    let p = earth(if opts.quick { 5_000 } else { 20_000 })?;
    let np = p.len();
    let sample: Vec<usize> = (0..np).step_by((np / 400).max(1)).collect();
    let exact: Vec<[f64; 3]> = sample
        .par_iter()
        .map(|&i| direct_gravity_at(i, &p.pos, &p.mass, &p.h, Some(mean_h(&p))).0)
        .collect();
    let mut trow = Vec::new();
    let (mut med_s, mut p99_s) = (Vec::new(), Vec::new());
    for theta in [0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 1.0] {
        let (acc, secs) = time(|| {
            let t = Tree::build(&p.pos, &p.mass, &p.h);
            (0..np)
                .into_par_iter()
                .map(|i| {
                    t.gravity_at(i, theta, &p.pos, &p.mass, &p.h, Some(mean_h(&p)))
                        .0
                })
                .collect::<Vec<_>>()
        });
        let mut err: Vec<f64> = sample
            .iter()
            .zip(&exact)
            .map(|(&i, b)| norm(sub(acc[i], *b)) / norm(*b))
            .collect();
        err.sort_by(f64::total_cmp);
        let med = err[err.len() / 2];
        let p99 = err[err.len() * 99 / 100];
        eprintln!("θ={theta}: gravity {secs:.3} s, median rel. error {med:.3e}, p99 {p99:.3e}");
        trow.push(vec![
            np.to_string(),
            format!("{theta}"),
            format!("{secs:.4}"),
            format!("{med:.4e}"),
            format!("{p99:.4e}"),
        ]);
        med_s.push((secs, med));
        p99_s.push((secs, p99));
    }
    plot::write_csv(
        &opts.out.join("sph_tree_theta.csv"),
        &["n", "theta", "gravity_s", "median_rel_err", "p99_rel_err"],
        &trow,
    )?;
    plot::line_plot(
        &opts.out.join("sph_tree_theta.png"),
        "Tree gravity work-precision (θ = 0.3 … 1.0)",
        "gravity wall time [s]",
        "relative force error",
        (Scale::Log, Scale::Log),
        &[
            Series {
                name: "median".into(),
                points: med_s,
            },
            Series {
                name: "p99".into(),
                points: p99_s,
            },
        ],
    )?;
    Ok(())
}

/// The benchmark impact: Earth-mass Fe/dunite target, a quarter-Earth-mass
/// impactor (γ = 0.25), v_imp = 1.7 v_esc, 45°.
const TARGET_EARTH: f64 = 1.0;
const IMPACTOR_EARTH: f64 = 0.25;
const V_OVER_VESC: f64 = 1.7;
const ANGLE_DEG: f64 = 45.0;

fn body_input(mass_earth: f64) -> BodyInput {
    BodyInput {
        thermal: ThermalModel::ColdCurve,
        ..BodyInput::new(mass_earth, 0.3)
    }
}

fn impact_scene(
    n: usize,
    separation: f64,
    duration_h: f64,
    out: &std::path::Path,
) -> LocalImpactScene {
    LocalImpactScene {
        impact: SphScene {
            kind: "sph".into(),
            target: body_input(TARGET_EARTH),
            impactor: body_input(IMPACTOR_EARTH),
            n_particles: n,
            v_over_vesc: V_OVER_VESC,
            angle_deg: ANGLE_DEG,
            separation,
            duration_h,
            after_contact: false,
            output_every_h: 0.25,
            remove_beyond_radii: 20.0,
        },
        out_dir: Some(out.to_path_buf()),
        cache_dir: Some(out.join("bodies")),
        resume: None,
    }
}

/// Wall time per simulated hour of the benchmark impact at `args.impact_n`
/// particles on 2 threads, extrapolated from a few steps at first contact.
/// The bodies sit on their 1-D profiles without relaxation (relaxing 1e5
/// particles costs more than the measurement); the step is set by the
/// contact shock, so the rate is representative of the impact phase.
fn impact_wall_time(opts: &BenchOptions, args: &SphArgs) -> Result<()> {
    let scene = impact_scene(args.impact_n, 1.0, 1.0, &opts.out).impact;
    let [st, si] = scene.body_specs();
    let (pt, pi) = (profile_of(&st)?, profile_of(&si)?);
    let mut p = place_particles(&st, &pt, 1.1427, 0);
    let mut q = place_particles(&si, &pi, 1.1427, p.len() as u64);
    let start = scene
        .geometry(pt.radius, pi.radius)
        .start(G_SI)
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    let soft = mean_h(&p).min(mean_h(&q));
    for i in 0..p.len() {
        p.pos[i] = add(p.pos[i], start.r_tar);
        p.vel[i] = add(p.vel[i], start.v_tar);
    }
    for i in 0..q.len() {
        q.pos[i] = add(q.pos[i], start.r_imp);
        q.vel[i] = add(q.vel[i], start.v_imp);
    }
    p.extend(&q);
    let np = p.len();
    let mut cfg = planet_config(&[TillotsonMaterial::Iron, TillotsonMaterial::Dunite], soft);
    cfg.hydro.h_max = pt.radius;
    let steps = if opts.quick { 2 } else { 5 };
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build()?;
    let (t_sim, wall, load) = pool.install(|| -> Result<(f64, f64, f64)> {
        let mut sim = Sim::new(cfg, p, 0.0).map_err(|e| anyhow::anyhow!("{e}"))?;
        let load = load_avg();
        let t0 = Instant::now();
        for _ in 0..steps {
            sim.step(f64::INFINITY);
        }
        Ok((sim.state.t, t0.elapsed().as_secs_f64(), load))
    })?;
    let per_hour = wall / t_sim * 3600.0;
    eprintln!(
        "impact N={np} (2 threads, KDK, unrelaxed bodies at contact): {steps} steps, mean dt {:.2} s, {:.1} s wall/step, wall per simulated hour {:.3e} s = {:.1} h (extrapolated), load avg {load:.2}",
        t_sim / steps as f64,
        wall / steps as f64,
        per_hour,
        per_hour / 3600.0
    );
    plot::write_csv(
        &opts
            .out
            .join(format!("sph_impact_wall_time_N{}.csv", args.impact_n)),
        &[
            "n",
            "threads",
            "steps",
            "mean_dt_s",
            "wall_s_per_step",
            "wall_s_per_sim_hour",
            "load_avg_1min",
        ],
        &[vec![
            np.to_string(),
            "2".into(),
            steps.to_string(),
            format!("{:.4e}", t_sim / steps as f64),
            format!("{:.4e}", wall / steps as f64),
            format!("{per_hour:.4e}"),
            format!("{load:.2}"),
        ]],
    )
}

/// The 1-D profile of an Earth-mass body, 30 % Tillotson iron core and
/// Tillotson granite mantle, both at 1500 K (u = c_p T), as
/// `sph_profile_fe_granite_<thermal>.csv` (r m, m kg, ρ kg m⁻³, p Pa, u J kg⁻¹,
/// id) with the spec and radii in `sph_profile_fe_granite_<thermal>.json`, for
/// both thermal models:
/// the body `scripts/woma_profile_compare.py` rebuilds with WoMa.
fn profile_csv(opts: &BenchOptions) -> Result<()> {
    for (thermal, tag) in [
        (ThermalModel::ConstantU, "constant_u"),
        (ThermalModel::ColdCurve, "cold_curve"),
    ] {
        profile_csv_one(opts, thermal, tag)?;
    }
    Ok(())
}

fn profile_csv_one(opts: &BenchOptions, thermal: ThermalModel, tag: &str) -> Result<()> {
    let spec = BodySpec {
        mantle: TillotsonMaterial::Granite,
        t_core: 1500.0,
        thermal,
        ..BodySpec::earth_like(1.0, 1000)
    };
    let prof = profile_of(&spec)?;
    let rows: Vec<Vec<String>> = (0..prof.r.len())
        .map(|k| {
            vec![
                format!("{:.9e}", prof.r[k]),
                format!("{:.9e}", prof.m[k]),
                format!("{:.9e}", prof.rho[k]),
                format!("{:.9e}", prof.p[k]),
                format!("{:.9e}", prof.u[k]),
                prof.mat[k].to_string(),
            ]
        })
        .collect();
    let path = opts.out.join(format!("sph_profile_fe_granite_{tag}.csv"));
    plot::write_csv(
        &path,
        &["r_m", "m_kg", "rho_kg_m3", "p_pa", "u_j_kg", "mat_id"],
        &rows,
    )?;
    // The body's parameters and results for the comparison script.
    std::fs::write(
        opts.out.join(format!("sph_profile_fe_granite_{tag}.json")),
        serde_json::to_string_pretty(&serde_json::json!({
            "spec": spec,
            "radius_m": prof.radius,
            "r_core_m": prof.r_core,
        }))?,
    )?;
    eprintln!(
        "profile (Earth mass, 0.3 Til. iron + Til. granite, 1500 K, {tag}): R = {:.1} km, R_core = {:.1} km, p_c = {:.1} GPa, rho_c = {:.0} kg/m3 -> {}",
        prof.radius / 1e3,
        prof.r_core / 1e3,
        prof.p[0] / 1e9,
        prof.rho[0],
        path.display()
    );
    Ok(())
}

/// One convergence run's result, stored as JSON next to its time series so
/// runs at different N (separate processes) combine into one table.
#[derive(serde::Serialize, serde::Deserialize)]
struct ConvRun {
    /// Requested particle count.
    n: usize,
    /// Particles left at the end (escaping ones are removed).
    n_final: usize,
    /// Whether the run reached `t_end_h` (false after TERM/USR2).
    complete: bool,
    t_contact_h: f64,
    t_end_h: f64,
    m_lr_earth: f64,
    m_slr_earth: f64,
    m_lr_2h_before_earth: f64,
    steps: u64,
    wall_s: f64,
    load_avg_start: f64,
    load_avg_end: f64,
    series: Vec<(f64, f64)>,
}

/// Largest-remnant convergence: the benchmark impact at each `args.n`, run
/// `args.hours_after_contact` past first contact with outputs every 15 min;
/// M_lr(t) in `sph_convergence_N<n>.csv`, the table of all runs found in the
/// output directory in `sph_convergence.csv`, M_lr(t) against the LS12 value
/// in `sph_convergence.png`. Settling is judged by the change of M_lr over
/// the last 2 simulated hours (column `drift_2h`).
fn convergence(opts: &BenchOptions, args: &SphArgs) -> Result<()> {
    anyhow::ensure!(
        args.hours_after_contact > 0.0 && args.hours_after_contact <= 200.0,
        "invalid --hours-after-contact {} (allowed: 0 < h <= 200)",
        args.hours_after_contact
    );
    let probe = impact_scene(1000, 2.0, 1.0, &opts.out).impact;
    let (rt, ri) = (
        profile_of(&probe.body_spec(&probe.target, 1000))?.radius,
        profile_of(&probe.body_spec(&probe.impactor, 1000))?.radius,
    );
    let geo: ImpactGeometry = probe.geometry(rt, ri);
    let t_contact_h = -geo.start(G_SI).map_err(|e| anyhow::anyhow!("{e}"))?.t0 / 3600.0;
    let (regime, ls_lr, ls_slr) = crate::impacts::scaling_law(&probe, rt, ri)?;
    let regime = serde_json::to_string(&regime)?;
    eprintln!(
        "LS2012 ({regime}): M_lr = {:.4} M_E, M_slr = {:.4} M_E; first contact {t_contact_h:.3} h after start",
        ls_lr, ls_slr
    );
    for &n in &args.n {
        let dir = opts.out.join(format!("sph-convergence-N{n}"));
        let t_end_h = t_contact_h + args.hours_after_contact;
        let mut scene = impact_scene(n, 2.0, t_end_h, &dir);
        scene.cache_dir = Some(opts.out.join("sph-bodies"));
        let mut series = Vec::new();
        let load0 = load_avg();
        let wall = Instant::now();
        let v = run_scene_observed(&scene, &dir, true, &mut |a| {
            let row = (a.t / 3600.0, a.largest.mass / M_EARTH_KG);
            eprintln!(
                "N={n} t = {:.2} h: M_lr = {:.4} M_E, M_slr = {:.4} M_E, wall {:.0} s, load {:.2}",
                row.0,
                row.1,
                a.second.mass / M_EARTH_KG,
                wall.elapsed().as_secs_f64(),
                load_avg()
            );
            series.push(row);
        })
        .with_context(|| format!("convergence run N = {n}"))?;
        let at = |t: f64| {
            series
                .iter()
                .rev()
                .find(|s| s.0 <= t + 1e-9)
                .map_or(f64::NAN, |s| s.1)
        };
        let t_reached_h = v["t_s"].as_f64().unwrap_or(f64::NAN) / 3600.0;
        let run = ConvRun {
            n,
            n_final: v["n_particles"].as_u64().unwrap_or(0) as usize,
            complete: v["stats"]["stop"].as_str() == Some("done"),
            t_contact_h,
            t_end_h: t_reached_h,
            m_lr_earth: v["largest_mass_earth"].as_f64().unwrap_or(f64::NAN),
            m_slr_earth: v["second_mass_earth"].as_f64().unwrap_or(f64::NAN),
            m_lr_2h_before_earth: at(t_reached_h - 2.0),
            steps: v["stats"]["steps"].as_u64().unwrap_or(0),
            wall_s: wall.elapsed().as_secs_f64(),
            load_avg_start: load0,
            load_avg_end: load_avg(),
            series: series.clone(),
        };
        let rows: Vec<Vec<String>> = series
            .iter()
            .map(|(t, m)| vec![format!("{t:.4}"), format!("{m:.6}")])
            .collect();
        plot::write_csv(
            &opts.out.join(format!("sph_convergence_N{n}.csv")),
            &["t_h", "m_lr_earth"],
            &rows,
        )?;
        std::fs::write(
            opts.out.join(format!("sph_convergence_N{n}.json")),
            serde_json::to_string(&run)?,
        )?;
    }
    // Combine every run in the output directory.
    let mut runs: Vec<ConvRun> = Vec::new();
    for e in std::fs::read_dir(&opts.out)? {
        let path = e?.path();
        let name = path.file_name().and_then(|s| s.to_str()).unwrap_or("");
        if name.starts_with("sph_convergence_N") && name.ends_with(".json") {
            let text = std::fs::read_to_string(&path)?;
            runs.push(
                serde_json::from_str(&text)
                    .with_context(|| format!("reading {}", path.display()))?,
            );
        }
    }
    runs.sort_by_key(|r| r.n);
    let ls = ls_lr;
    let rows: Vec<Vec<String>> = runs
        .iter()
        .map(|r| {
            vec![
                r.n.to_string(),
                r.n_final.to_string(),
                r.complete.to_string(),
                format!("{:.6}", r.m_lr_earth),
                format!("{:.6}", r.m_slr_earth),
                format!("{ls:.6}"),
                format!("{:.4e}", r.m_lr_earth / ls - 1.0),
                format!(
                    "{:.4e}",
                    (r.m_lr_earth / r.m_lr_2h_before_earth - 1.0).abs()
                ),
                format!("{:.3}", r.t_end_h),
                r.steps.to_string(),
                format!("{:.1}", r.wall_s),
                format!("{:.3}", r.wall_s / r.steps.max(1) as f64),
                format!("{:.2}", r.load_avg_start),
                format!("{:.2}", r.load_avg_end),
            ]
        })
        .collect();
    plot::write_csv(
        &opts.out.join("sph_convergence.csv"),
        &[
            "n",
            "n_final",
            "complete",
            "m_lr_earth",
            "m_slr_earth",
            "m_lr_ls2012_earth",
            "rel_diff_ls2012",
            "drift_2h",
            "t_end_h",
            "steps",
            "wall_s",
            "wall_s_per_step",
            "load_avg_start",
            "load_avg_end",
        ],
        &rows,
    )?;
    let t_max = runs.iter().map(|r| r.t_end_h).fold(0.0, f64::max);
    let mut series: Vec<Series> = runs
        .iter()
        .map(|r| Series {
            name: format!("SPH N={}", r.n),
            points: r.series.clone(),
        })
        .collect();
    series.push(Series {
        name: format!("LS2012 ({regime})"),
        points: vec![(0.0, ls), (t_max, ls)],
    });
    plot::line_plot(
        &opts.out.join("sph_convergence.png"),
        "Largest remnant: 1 + 0.25 M_E, 1.7 v_esc, 45 deg",
        "time since start [h]",
        "largest remnant mass [M_E]",
        (Scale::Linear, Scale::Linear),
        &series,
    )?;
    for r in &runs {
        eprintln!(
            "N={}: M_lr = {:.4} M_E (LS2012 {ls:.4}, rel. diff {:+.3e}), drift over last 2 h {:.2e}, {} steps, {:.1} s wall ({:.3} s/step)",
            r.n,
            r.m_lr_earth,
            r.m_lr_earth / ls - 1.0,
            (r.m_lr_earth / r.m_lr_2h_before_earth - 1.0).abs(),
            r.steps,
            r.wall_s,
            r.wall_s / r.steps.max(1) as f64
        );
    }
    Ok(())
}
