//! popsynth jobs library: the job store (populations, systems, jobs, checkpoints, results
//! and provenance in SQLite or PostgreSQL, chosen by URL; leases with fencing make results
//! exactly-once) and the one HDF5 module used by both binaries.

pub mod backend;
pub mod checksum;
pub mod error;
pub mod formation;
pub mod h5;
pub mod impacts;
pub mod ingest;
pub mod migrate;
pub mod outputs;
pub mod query;
pub mod store;
pub mod sys;

pub use backend::Backend;
pub use error::StoreError;
pub use formation::{CollisionRow, FormationRows, PlanetRow, SampledIc};
pub use impacts::{ImpactCompletion, ImpactState, Queued};
pub use store::{
    AfterFailure, BodyRow, Checkpoint, CheckpointData, Claim, Completion, EventRow, Lease,
    NewPopulation, NewSystem, OpenMode, OutputRow, RequeueFilter, StatusReport, Store,
    SubmitOutcome,
};
