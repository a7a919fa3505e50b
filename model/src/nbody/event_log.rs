//! The record of resolved events a run keeps and reports, by body names.
//!
//! Units: yr, M_sun, degrees.

use super::EventKind;
use crate::collision::{EnvelopeOutcome, Regime};
use serde::{Deserialize, Serialize};

/// One resolved event, by body names.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EventRecord {
    /// yr.
    pub t: f64,
    pub kind: EventKind,
    pub bodies: Vec<String>,
    /// Collision regime (collisions only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub regime: Option<Regime>,
    /// Masses of the bodies a collision left, M_sun, largest first (collisions only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub remnant_masses: Option<Vec<f64>>,
    /// Mass a collision turned into untracked debris, M_sun (collisions only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub debris_mass: Option<f64>,
    /// Envelope-model details (regime `envelope_merge` only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub envelope: Option<EnvelopeOutcome>,
    /// v_imp/v_esc at contact (two-body corrected; collisions of massive bodies only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub v_ratio: Option<f64>,
    /// Impact angle at contact, degrees (0 = head-on; collisions of massive bodies only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub angle: Option<f64>,
    /// γ = m_impactor/m_target ≤ 1 (collisions of massive bodies only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gamma: Option<f64>,
    /// What the SPH policy did with the collision (policy on only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sph: Option<SphNote>,
}

impl EventRecord {
    /// The record of an event before it is resolved: when, what, and who.
    pub fn new(t: f64, kind: EventKind, bodies: Vec<String>) -> Self {
        EventRecord {
            t,
            kind,
            bodies,
            regime: None,
            remnant_masses: None,
            debris_mass: None,
            envelope: None,
            v_ratio: None,
            angle: None,
            gamma: None,
            sph: None,
        }
    }
}

/// What happened to a collision with SPH on: the part of its record the policy writes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SphNote {
    /// The request's key, when one was made.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub key: Option<u64>,
    /// `resolved` (SPH outcome applied), `recorded` (scaling laws applied, SPH queued for
    /// comparison), `fallback` (SPH wanted, scaling laws applied) or `not_qualified`.
    pub decision: String,
    /// Why, in words (criteria, failures, limits).
    pub reason: String,
    /// Simulated SPH time after contact that the N-body time skips, h (resolved only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time_offset_h: Option<f64>,
}
