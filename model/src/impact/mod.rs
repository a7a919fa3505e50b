//! Giant impacts handed from the formation run to SPH and back: which collisions qualify
//! ([`policy`]), what the SPH child gets ([`ImpactRequest`]), and how its result becomes
//! N-body bodies again ([`outcome`]).

mod handoff;
pub mod outcome;
pub mod policy;
pub mod sph_run;

pub use handoff::{SphHandOff, MIN_ENVELOPE_PARTICLES};

pub use outcome::{RemnantOutcome, SphOutcome};
pub use policy::{SphMode, SphPolicy};

use serde::{Deserialize, Serialize};
use sph_run::SphScene;

/// The relative state of a colliding pair at contact, in the N-body frame (AU, AU yr⁻¹, M_sun).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Contact {
    /// Target position and velocity.
    pub x_target: [f64; 3],
    pub v_target: [f64; 3],
    /// Impactor position and velocity.
    pub x_impactor: [f64; 3],
    pub v_impactor: [f64; 3],
    /// Masses, M_sun.
    pub m_target: f64,
    pub m_impactor: f64,
    /// N-body radii, AU.
    pub r_target: f64,
    pub r_impactor: f64,
}

/// The scaling-law prediction for the same impact (masses M⊕).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Prediction {
    /// Regime name of the collision model.
    pub regime: String,
    pub m_largest: f64,
    pub m_second: f64,
    pub debris: f64,
}

/// One impact handed to SPH: everything the child job needs, plus what the formation run
/// needs to map the answer back. Masses in M⊕, time in yr.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ImpactRequest {
    /// Index of the collision among the system's N-body events (unique in the system).
    pub key: u64,
    /// `record` or `resolve`.
    pub mode: SphMode,
    /// Time of contact, yr.
    pub t: f64,
    pub target: String,
    pub impactor: String,
    /// Total masses, M⊕ (envelopes included).
    pub m_target: f64,
    pub m_impactor: f64,
    /// Envelope masses, M⊕.
    pub env_target: f64,
    pub env_impactor: f64,
    /// v_imp/v_esc, impact angle (degrees) and γ at contact.
    pub v_ratio: f64,
    pub angle: f64,
    pub gamma: f64,
    /// The SPH child's scene.
    pub scene: SphScene,
    /// The collision model's outcome for the same impact.
    pub predicted: Prediction,
    /// State at contact.
    pub contact: Contact,
    /// Largest number of SPH jobs the population may queue.
    pub max_jobs: u64,
}

/// How a parked impact is settled.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Resolution {
    /// The SPH child's outcome.
    Sph(Box<SphOutcome>),
    /// The scaling laws decide, for the reason given (child failed, job limit, ...).
    Fallback(String),
}
