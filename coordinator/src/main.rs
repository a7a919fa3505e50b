//! `popsynth`: run scenes, benchmarks and (in later issues) populations.

use anyhow::Result;
use bench::BenchOptions;
use clap::{Parser, Subcommand};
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
        area: bench::Area,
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
            bench::run(area, &BenchOptions { out, quick })
        }
    }
}
