//! Work–precision benchmarks: run time against error, written as CSV plus a PNG plot.
//! `popsynth bench <area>` and `cargo bench` both call these.

pub mod collision;
pub mod disc;
pub mod formation;
pub mod impacts;
pub mod jobs;
pub mod migration;
pub mod nbody;
pub mod population;

pub mod planet;
pub mod planet_scene;
pub mod sph;

use std::path::PathBuf;

/// Where and how thoroughly to benchmark.
#[derive(Debug, Clone)]
pub struct BenchOptions {
    /// Output directory for CSV and PNG files.
    pub out: PathBuf,
    /// Shorter runs for a quick look (the figures in notes come from full runs).
    pub quick: bool,
}
