//! `popsynth`: run scenes, benchmarks and (in later issues) populations.

use anyhow::Result;
use clap::{Parser, Subcommand};
use coordinator::bench::{self, BenchOptions};
use coordinator::collide_cmd::{self, CollideArgs};
use coordinator::scene_cmd;
use coordinator::{demo, export, query, report, requeue_cancel, status, submit};
use std::path::PathBuf;

/// Planet-formation population synthesis. Units: AU, M_sun and the Gaussian year
/// (365.2568983 d), with G = 4π² exactly, for every N-body time and velocity.
#[derive(Parser)]
#[command(name = "popsynth", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Scenes: one system's configuration, run locally.
    Scene {
        #[command(subcommand)]
        action: SceneAction,
    },
    /// Queue a population: one system and one job per scene, in one transaction.
    ///
    /// Example: popsynth submit sweep.toml --db sqlite:pop.db
    ///
    /// Either a list of scenes: name = "sweep-1"; scenes = ["scenes/*.toml"] (relative to the
    /// spec) and/or [[scene]] tables; optional seed, max_attempts (default 3). Or a population
    /// spec (name, n_systems, seed, ...: see deploy/populations/example.toml), sampled into one
    /// formation system per index. Resubmitting the same spec is a no-op; a population spec
    /// with a larger n_systems appends the new systems; the same name with a different spec
    /// is refused.
    Submit {
        /// Population spec (TOML).
        spec: PathBuf,
        #[command(flatten)]
        db: DbArg,
    },
    /// Job counts by state, throughput and ETA.
    ///
    /// Example: popsynth status --db sqlite:pop.db --watch
    Status {
        #[command(flatten)]
        db: DbArg,
        /// Only this population.
        #[arg(long)]
        population: Option<String>,
        /// Redraw a live progress bar until no job is left to run.
        #[arg(long)]
        watch: bool,
        /// Seconds between redraws with --watch.
        #[arg(long, default_value_t = 2.0)]
        interval: f64,
        /// Print one JSON object.
        #[arg(long)]
        json: bool,
    },
    /// Run exactly one read-only SQL statement (SELECT, WITH or VALUES).
    ///
    /// Example: popsynth query "SELECT name, a, e FROM bodies WHERE system_id = 1" --db sqlite:pop.db --csv
    ///
    /// Writes (INSERT, ATTACH, VACUUM INTO, several statements, ...) are refused.
    /// Tables: populations, systems (result = JSON text), jobs, checkpoints, job_events,
    /// bodies (M_sun, AU, AU/yr, deg), events (yr), provenance.
    Query {
        /// The SQL statement. It may start with a `--` comment line.
        #[arg(allow_hyphen_values = true)]
        sql: String,
        #[command(flatten)]
        db: DbArg,
        /// CSV output.
        #[arg(long, conflicts_with = "json")]
        csv: bool,
        /// JSON array, one object per row.
        #[arg(long)]
        json: bool,
        /// Statement timeout in seconds.
        #[arg(long, default_value_t = 30.0)]
        timeout: f64,
    },
    /// Put failed and/or expired jobs back in the queue with fresh attempts.
    ///
    /// Example: popsynth requeue --db sqlite:pop.db --failed --population sweep-1
    Requeue {
        #[command(flatten)]
        db: DbArg,
        /// Only this job.
        #[arg(long)]
        job: Option<i64>,
        /// Only this population.
        #[arg(long)]
        population: Option<String>,
        /// Failed jobs (default: failed and expired).
        #[arg(long)]
        failed: bool,
        /// Running jobs whose lease has expired.
        #[arg(long)]
        expired: bool,
    },
    /// Cancel a job and all its children, or every unfinished job of a population.
    ///
    /// Example: popsynth cancel --db sqlite:pop.db --job 17
    Cancel {
        #[command(flatten)]
        db: DbArg,
        #[arg(long, conflicts_with = "population")]
        job: Option<i64>,
        #[arg(long)]
        population: Option<String>,
    },
    /// The main job: submit the demo population (20 systems × 10 embryos) to
    /// sqlite:DIR/popsynth.db, work it with 2 local workers, then write the report into DIR.
    ///
    /// Example: popsynth demo --out popsynth-demo
    ///
    /// Rerunning with the same DIR resumes an interrupted demo.
    Demo {
        /// Output directory (database, plots, CSV tables, worker logs).
        #[arg(long, default_value = "popsynth-demo")]
        out: PathBuf,
        /// Number of systems instead of the spec's (tests).
        #[arg(long, hide = true)]
        n_systems: Option<u64>,
        /// End time in yr instead of the spec's (tests).
        #[arg(long, hide = true)]
        t_end: Option<f64>,
    },
    /// Plots (mass–a coloured by envelope fraction, collision regimes by target mass), CSV
    /// tables (systems, planets, collisions, summary) and a summary of one population.
    ///
    /// Example: popsynth report --db sqlite:pop.db --population demo --out report-demo
    ///
    /// Units: masses M_earth, a AU, times yr. Nothing is written if the population or the
    /// database cannot be read.
    Report {
        #[command(flatten)]
        db: DbArg,
        /// Population name.
        #[arg(long)]
        population: String,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
        /// Print the summary as one JSON object.
        #[arg(long)]
        json: bool,
    },
    /// Resolve one collision read as a JSON object on stdin (model, units, target, impactor).
    ///
    /// Example: popsynth collide --json < pair.json
    Collide(CollideArgs),
    /// Work–precision benchmarks (CSV + PNG).
    ///
    /// Example: popsynth bench nbody --out bench-out
    Bench {
        #[command(subcommand)]
        area: BenchArea,
        /// Output directory.
        #[arg(long, default_value = "bench-out", global = true)]
        out: PathBuf,
        /// Shorter runs.
        #[arg(long, global = true)]
        quick: bool,
    },
}

/// Database URL flag shared by the job commands.
#[derive(clap::Args, Clone)]
struct DbArg {
    /// Database URL: sqlite:PATH (a local file) or postgres://USER@HOST[:PORT]/DB.
    #[arg(long)]
    db: String,
}

#[derive(Subcommand)]
enum SceneAction {
    /// Run a scene file to its end and print the result.
    ///
    /// Example: popsynth scene run outer-solar-system.toml --json
    ///
    /// Times are in years (Gaussian year, G = 4π²), positions in AU, velocities in AU/yr.
    Run {
        /// Scene file (TOML).
        file: PathBuf,
        /// Print one JSON object instead of a table.
        #[arg(long)]
        json: bool,
        /// Directory for output files (disc profiles as HDF5; SPH scenes set theirs in the
        /// scene).
        #[arg(long, default_value = ".")]
        out: PathBuf,
    },
    /// Print the exact scene of one stored system (TOML), to rerun it with `scene run`.
    ///
    /// Example: popsynth scene export 42 --db sqlite:pop.db > system42.toml
    Export {
        /// systems.id
        system_id: i64,
        #[command(flatten)]
        db: DbArg,
    },
}

#[derive(Subcommand)]
enum BenchArea {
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
    Sph(bench::sph::SphArgs),
    /// Scaling laws against SPH over a grid of giant impacts (γ × v/v_esc × angle), each run
    /// as the SPH scene a formation run would hand to an SPH job: regimes, largest-remnant
    /// masses and cost, in impacts.csv and impacts.png.
    ///
    /// Example: popsynth bench impacts --n 4000 --hours 24 --out bench-out
    Impacts(bench::impacts::ImpactArgs),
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
    Formation(bench::formation::FormationArgs),

    /// Migration: cost of one time-scale evaluation per torque model, and a migration map
    /// (Γ/Γ₀, τ_a, τ_e against mass at 1, 5.2 and 10 AU) in the default disc.
    Migration,
}

fn main() -> Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Command::Scene {
            action: SceneAction::Run { file, json, .. },
        } if coordinator::sph_cmd::is_sph_scene(&file)? => coordinator::sph_cmd::run(&file, json),
        Command::Scene {
            action: SceneAction::Run { file, json, out },
        } => scene_cmd::run(&file, json, &out),
        Command::Scene {
            action: SceneAction::Export { system_id, db },
        } => export::run(&db.db, system_id),
        Command::Submit { spec, db } => submit::run(&spec, &db.db),
        Command::Status {
            db,
            population,
            watch,
            interval,
            json,
        } => {
            anyhow::ensure!(
                interval > 0.0 && interval.is_finite(),
                "--interval {interval} must be > 0 s"
            );
            status::run(
                &db.db,
                population.as_deref(),
                watch,
                std::time::Duration::from_secs_f64(interval),
                json,
            )
        }
        Command::Query {
            sql,
            db,
            csv,
            json,
            timeout,
        } => {
            anyhow::ensure!(
                timeout > 0.0 && timeout.is_finite(),
                "--timeout {timeout} must be > 0 s"
            );
            let format = if csv {
                query::Format::Csv
            } else if json {
                query::Format::Json
            } else {
                query::Format::Table
            };
            query::run(
                &db.db,
                &sql,
                format,
                std::time::Duration::from_secs_f64(timeout),
            )
        }
        Command::Requeue {
            db,
            job,
            population,
            failed,
            expired,
        } => requeue_cancel::requeue(&db.db, job, population, failed, expired),
        Command::Cancel {
            db,
            job,
            population,
        } => requeue_cancel::cancel(&db.db, job, population),
        Command::Demo {
            out,
            n_systems,
            t_end,
        } => demo::run(&demo::DemoOptions {
            out,
            n_systems,
            t_end,
        }),
        Command::Report {
            db,
            population,
            out,
            json,
        } => report::run(&db.db, &population, &out, json),
        Command::Collide(args) => collide_cmd::run(&args),
        Command::Bench { area, out, quick } => {
            std::fs::create_dir_all(&out)?;
            let opts = BenchOptions { out, quick };
            match area {
                BenchArea::Nbody { no_rebound } => bench::nbody::run(&opts, !no_rebound),
                BenchArea::Jobs => bench::jobs::run(&opts),
                BenchArea::Sph(args) => bench::sph::run(&opts, &args),
                BenchArea::Impacts(args) => bench::impacts::run(&opts, &args),
                BenchArea::Collision => bench::collision::run(&opts),
                BenchArea::Disc => bench::disc::run(&opts),
                BenchArea::Population { calibrate, n_discs } => {
                    bench::population::run(&opts, calibrate, n_discs)
                }
                BenchArea::PlanetScene => bench::planet_scene::run_bench(&opts),
                BenchArea::Planet => bench::planet::run(&opts),
                BenchArea::Migration => bench::migration::run(&opts),
                BenchArea::Formation(args) => bench::formation::run_bench(&opts, &args),
            }
        }
    }
}
