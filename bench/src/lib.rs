//! Work–precision benchmarks: run time against error, written as CSV plus a PNG plot.
//! `popsynth bench <area>` (through [`run`]) and `cargo bench` both call these.
//!
//! Two pieces of the `popsynth` command live here too, because benchmarks time or drive
//! them and this crate cannot depend on the command's: spec resolution
//! ([`submit_spec`], timed by the job-system benchmark) and the local SPH impact run
//! ([`local_impact`], driven by the SPH benchmarks).

pub mod collision;
pub mod disc;
pub mod formation;
pub mod formation_single;
pub mod impacts;
pub mod jobs;
pub mod local_impact;
pub mod migration;
pub mod migration_step;
pub mod nbody;
pub mod planet;
pub mod planet_scene;
pub mod population;
pub mod sph;
pub mod submit_spec;

use anyhow::{Context, Result};
use model::scene::{drive, Scene, SceneRun};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Where and how thoroughly to benchmark.
#[derive(Debug, Clone)]
pub struct BenchOptions {
    /// Output directory for CSV and PNG files.
    pub out: PathBuf,
    /// Shorter runs for a quick look (the figures in notes come from full runs).
    pub quick: bool,
}

/// The benchmark areas of `popsynth bench AREA`.
#[derive(clap::Subcommand)]
pub enum Area {
    /// N-body integrators: wall time against energy error, with REBOUND alongside if it is
    /// installed (python3 -m pip install rebound reboundx).
    Nbody {
        /// Skip the REBOUND comparison.
        #[arg(long)]
        no_rebound: bool,
    },
    /// Job system: claim + complete overhead per job (SQLite, and PostgreSQL when
    /// POPSYNTH_PG_URL names a server), submit time vs population size, status time vs
    /// database size (up to 1e6 jobs).
    ///
    /// Example: POPSYNTH_PG_URL=postgres://postgres@127.0.0.1:54329 popsynth bench jobs
    Jobs,
    /// SPH: particle-updates per second (hydro, gravity) at N = 1e4, 1e5 on 1 and 2
    /// threads, wall time per simulated hour of an Earth-mass impact, tree opening angle
    /// against force error, the 1-D profile CSV for the WoMa comparison; `--convergence`
    /// runs the largest-remnant study against Leinhardt & Stewart (2012).
    ///
    /// Example: popsynth bench sph --scaling --out bench-out
    Sph(sph::SphArgs),
    /// Scaling laws against SPH over a grid of giant impacts (γ × v/v_esc × angle), each run
    /// as the SPH scene a formation run would hand to an SPH job: regimes, largest-remnant
    /// masses and cost, in impacts.csv and impacts.png.
    ///
    /// Example: popsynth bench impacts --n 4000 --hours 24 --out bench-out
    Impacts(impacts::ImpactArgs),
    /// Collision outcome model: cost of one resolve per regime, and the two-body remnant
    /// placement against integrating the relative orbit (wall time against error).
    Collision,
    /// Gas disc: LBP run time vs L1 error (TR-BDF2, backward Euler), thermal table vs
    /// direct solve, and the full disc evolution to dispersal (target < 1 s).
    ///
    /// Example: popsynth bench disc --out bench-out
    Disc,
    /// Population initial conditions: sampler cost, and the lifetimes of sampled discs run
    /// disc-only (median, range, against the sampled targets). `--calibrate` instead runs
    /// the lifetime ↔ wind grid and writes lifetime_wind.csv (shipped in model/data/).
    ///
    /// Example: nice popsynth bench population --calibrate --out bench-out
    Population {
        /// Run the lifetime ↔ wind calibration grid.
        #[arg(long)]
        calibrate: bool,
        /// Number of sampled discs to run (default 1000, --quick 40).
        #[arg(long)]
        n_discs: Option<usize>,
    },

    /// Single-planet scene (deploy/scenes/planet.toml) to its end, with and without
    /// migration: wall time against final-mass error over the step control.
    ///
    /// Example: popsynth bench planet-scene --out bench-out
    PlanetScene,
    /// Planet envelope: cost of one solve (target < 1 ms), ODE tolerance vs M_env error,
    /// the robustness grid (failures counted by reason) and the critical core mass scaling.
    ///
    /// Example: popsynth bench planet --out bench-out
    Planet,

    /// Formation driver: one 10-embryo system (thesis placement 0.2–20 AU) with the wall
    /// time split by component and extrapolated to 10 Myr, the same without skips, and
    /// work against precision over an ensemble at two accuracies (KS of final masses, a,
    /// collision counts).
    ///
    /// Example: nice popsynth bench formation --quick --out bench-out
    Formation(formation::FormationArgs),

    /// Migration: cost of one time-scale evaluation per torque model, and a migration map
    /// (Γ/Γ₀, τ_a, τ_e against mass at 1, 5.2 and 10 AU) in the default disc.
    Migration,

    /// Formation step's migration limit (decision F18): final a of a migrating planet
    /// against f_mig (free migrator and zero-torque point), and the cost of formation runs
    /// against f_mig.
    ///
    /// Example: nice popsynth bench migration-step --out bench-out
    MigrationStep,
}

/// Run the benchmarks of `area`.
pub fn run(area: Area, opts: &BenchOptions) -> Result<()> {
    match area {
        Area::Nbody { no_rebound } => nbody::run(opts, !no_rebound),
        Area::Jobs => jobs::run(opts),
        Area::Sph(args) => sph::run(opts, &args),
        Area::Impacts(args) => impacts::run(opts, &args),
        Area::Collision => collision::run(opts),
        Area::Disc => disc::run(opts),
        Area::Population { calibrate, n_discs } => population::run(opts, calibrate, n_discs),
        Area::PlanetScene => planet_scene::run_bench(opts),
        Area::Planet => planet::run(opts),
        Area::Migration => migration::run(opts),
        Area::MigrationStep => migration_step::run_bench(opts),
        Area::Formation(args) => formation::run_bench(opts, &args),
    }
}

/// The shipped scenes, `deploy/scenes/`.
fn scenes_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../deploy/scenes")
}

/// The shipped scene `deploy/scenes/<file>`, read and validated.
fn shipped_scene(file: &str) -> Result<Scene> {
    let path = scenes_dir().join(file);
    let text = std::fs::read_to_string(&path)
        .with_context(|| format!("reading scene {}", path.display()))?;
    Scene::from_toml_str(&text).with_context(|| format!("in scene {}", path.display()))
}

/// `scene` run to its end, and the wall time of the run, s.
fn timed_run(scene: &Scene) -> Result<(SceneRun, f64)> {
    let start = Instant::now();
    let run = drive::run_to_end(scene)?;
    Ok((run, start.elapsed().as_secs_f64()))
}
