//! The planet's track: one record per output (plain data for HDF5 and JSON).

use serde::{Deserialize, Serialize};

/// Accretion phase.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Phase {
    /// Core below the envelope switch-on mass: no envelope computed [E17 §5.1.3].
    Solid,
    /// Envelope in equilibrium with the disc out to r_out, (3.11)–(3.12).
    Attached,
    /// Gas demand above the disc's supply (3.22): the envelope contracts inside r_out.
    Detached,
}

impl Phase {
    /// All phases, in code order.
    pub const ALL: [Phase; 3] = [Phase::Solid, Phase::Attached, Phase::Detached];

    /// Integer code used in the HDF5 track (0 solid, 1 attached, 2 detached).
    pub fn code(self) -> u8 {
        match self {
            Phase::Solid => 0,
            Phase::Attached => 1,
            Phase::Detached => 2,
        }
    }

    /// Inverse of [`Phase::code`].
    pub fn from_code(c: u8) -> Option<Phase> {
        Phase::ALL.get(c as usize).copied()
    }

    /// Lower-case name, as in JSON.
    pub fn name(self) -> &'static str {
        match self {
            Phase::Solid => "solid",
            Phase::Attached => "attached",
            Phase::Detached => "detached",
        }
    }
}

/// One point of a planet's track.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrackPoint {
    /// Time, yr.
    pub t: f64,
    /// Core mass, M⊕.
    pub m_core: f64,
    /// Envelope mass, M⊕.
    pub m_env: f64,
    /// Semi-major axis, AU.
    pub a: f64,
    /// Eccentricity.
    pub e: f64,
    /// Migration time scale τ_mig = −a/ȧ, yr (> 0 inward); None without migration.
    pub tau_mig: Option<f64>,
    /// Accretion phase.
    pub phase: Phase,
    /// Solid accretion rate, M⊕/yr.
    pub mdot_core: f64,
    /// Gas accretion rate, M⊕/yr.
    pub mdot_env: f64,
    /// Maximum gas accretion rate (3.22), M⊕/yr.
    pub mdot_env_max: f64,
    /// Core radius (3.9), km.
    pub r_core: f64,
    /// Capture radius for planetesimals, km.
    pub r_capture: f64,
    /// Feeding-zone mean planetesimal surface density, g cm⁻².
    pub sigma_s: f64,
}
