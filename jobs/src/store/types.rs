//! The values the store takes and gives: leases, claims, checkpoints, submissions, results
//! and reports.

use crate::formation::{FormationRows, SampledIc};

/// A held lease: every write a worker makes carries it (fencing).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Lease {
    pub job_id: i64,
    pub lease_id: String,
    pub owner: String,
    /// Lease length, ms.
    pub lease_ms: i64,
}

/// A claimed job.
#[derive(Clone, Debug)]
pub struct Claim {
    pub lease: Lease,
    pub kind: String,
    pub system_id: Option<i64>,
    /// Scene TOML of the system (exact `Scene::to_toml_string`).
    pub scene: Option<String>,
    /// Attempts including this one.
    pub attempts: i64,
    pub max_attempts: i64,
}

/// One stored checkpoint.
#[derive(Clone, Debug)]
pub struct Checkpoint {
    pub seq: i64,
    /// Simulated time at the checkpoint, yr.
    pub sim_time: f64,
    pub bytes: Vec<u8>,
    pub checksum: String,
    /// Compute wall time summed over all slices up to this checkpoint, s.
    pub wall_seconds: f64,
    /// Compute CPU time summed up to this checkpoint, s.
    pub cpu_seconds: f64,
}

/// A checkpoint to store: the run's bytes and where it stands.
#[derive(Clone, Copy, Debug)]
pub struct CheckpointData<'a> {
    /// Simulated time, yr.
    pub sim_time: f64,
    /// serde_json of the resumable run.
    pub bytes: &'a [u8],
    /// Compute wall and CPU time summed up to here, s.
    pub wall_seconds: f64,
    pub cpu_seconds: f64,
    /// Progress, 0..1.
    pub progress: f64,
}

/// A population to submit.
#[derive(Clone, Debug)]
pub struct NewPopulation {
    pub name: String,
    pub spec: String,
    pub spec_hash: String,
    pub seed: i64,
    pub max_attempts: i64,
    /// Systems are a prefix-stable sequence (a population spec: system i depends only on the
    /// seed and i), so a resubmission with the same hash and more systems appends the new
    /// ones. The hash must then leave the system count out.
    pub extend: bool,
}

/// One system to submit: one system row and one job row.
#[derive(Clone, Debug)]
pub struct NewSystem {
    /// Scene kind, also the job kind.
    pub kind: String,
    /// Exact scene TOML.
    pub scene: String,
    /// The scene as JSON.
    pub initial: String,
    /// Sampled initial conditions (population specs), stored as `systems` columns.
    pub sampled: Option<SampledIc>,
}

/// What `submit` did.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum SubmitOutcome {
    Created {
        population_id: i64,
        systems: u64,
    },
    /// Same name and same spec hash: nothing was written.
    AlreadyPresent {
        population_id: i64,
    },
    /// Same name and hash, more systems: `added` systems were appended (`systems` in all).
    Extended {
        population_id: i64,
        added: u64,
        systems: u64,
    },
}

/// Final body row (normalised result table).
#[derive(Clone, Debug, Default)]
pub struct BodyRow {
    pub name: String,
    /// M_sun.
    pub mass: Option<f64>,
    /// AU.
    pub radius: Option<f64>,
    /// Position, AU.
    pub x: [Option<f64>; 3],
    /// Velocity, AU/yr.
    pub v: [Option<f64>; 3],
    /// Semi-major axis, AU.
    pub a: Option<f64>,
    pub e: Option<f64>,
    /// Inclination, deg.
    pub inc: Option<f64>,
}

/// Event row (normalised result table).
#[derive(Clone, Debug)]
pub struct EventRow {
    /// yr.
    pub t: Option<f64>,
    pub kind: String,
    /// JSON array of the body names involved.
    pub bodies: String,
}

/// Everything written with the `done` transition, in one fenced transaction (an SPH child's
/// outcome comes beside it, see `Store::complete_impact`).
#[derive(Clone, Debug)]
pub struct Completion {
    /// `serde_json::to_string(&run.result())`, stored byte-exact.
    pub result: String,
    pub summary: String,
    pub bodies: Vec<BodyRow>,
    pub events: Vec<EventRow>,
    pub code_version: String,
    pub host: String,
    pub worker_id: String,
    /// Compute wall time over all attempts, s.
    pub wall_seconds: f64,
    /// Compute CPU time over all attempts, s.
    pub cpu_seconds: f64,
    /// Files the run wrote under the data directory.
    pub outputs: Vec<OutputRow>,
    /// Planets, collisions and outcome columns of a formation run.
    pub formation: Option<FormationRows>,
}

/// One file a finished system wrote (table `outputs`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct OutputRow {
    /// What the file holds ("profiles", "track", ...).
    pub name: String,
    /// Path relative to the data directory.
    pub path: String,
    /// CRC-32 (IEEE) of the file's bytes, 8 hex digits.
    pub checksum: String,
    /// File size in bytes.
    pub bytes: i64,
}

/// State after a failed attempt.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AfterFailure {
    Requeued,
    Failed,
}

/// Counts by state plus recent throughput.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StatusReport {
    pub queued: i64,
    pub running: i64,
    pub waiting: i64,
    pub done: i64,
    pub failed: i64,
    pub cancelled: i64,
    /// Jobs finished `done` in the last [`THROUGHPUT_WINDOW_MS`].
    pub done_recent: i64,
    /// Length of the window actually used, ms (shorter when the run is younger).
    pub window_ms: i64,
}

impl StatusReport {
    pub fn total(&self) -> i64 {
        self.queued + self.running + self.waiting + self.done + self.failed + self.cancelled
    }
    /// Jobs per second over the window.
    pub fn throughput(&self) -> f64 {
        if self.window_ms <= 0 {
            0.0
        } else {
            self.done_recent as f64 / (self.window_ms as f64 / 1000.0)
        }
    }
    /// Seconds until queued + running + waiting are done at the current throughput.
    pub fn eta_seconds(&self) -> Option<f64> {
        let left = (self.queued + self.running + self.waiting) as f64;
        let tp = self.throughput();
        if left == 0.0 {
            Some(0.0)
        } else if tp > 0.0 {
            Some(left / tp)
        } else {
            None
        }
    }
}

/// Throughput window for `status`, ms.
pub const THROUGHPUT_WINDOW_MS: i64 = 300_000;

/// Which jobs `requeue` resets.
#[derive(Clone, Debug, Default)]
pub struct RequeueFilter {
    pub job: Option<i64>,
    pub population: Option<String>,
    pub failed: bool,
    pub expired: bool,
}
