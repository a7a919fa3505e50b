//! What every resumable run reports: where it stands after a slice, and why it failed.
//! Times in yr (Gaussian year).

use thiserror::Error;

/// A run failed after it started (a numerical breakdown, never bad input).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum RunError {
    #[error("run: {0}")]
    Numerical(String),
}

/// Where a run stands after a slice.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// Simulated time reached, yr.
    pub t: f64,
    /// Simulated end time, yr.
    pub t_end: f64,
    /// True once the run is complete.
    pub done: bool,
}
