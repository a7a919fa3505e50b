//! The bodies of an N-body problem: a central star and the bodies orbiting it.
//!
//! Units: AU, M_sun, Gaussian year (G = 4π²). Positions and velocities are
//! heliocentric (star at the origin), the frame of [E17 (4.2)].

use crate::vec3::Vec3;
use serde::{Deserialize, Serialize};

/// The central body. Its position is the origin of the heliocentric frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Star {
    /// Mass in M_sun.
    pub mass: f64,
    /// Radius in AU; a body closer than this is accreted by the star. 0 makes a point mass.
    pub radius: f64,
}

/// Disc-force time scales of one body [E17 (4.7)–(4.9)], fixed over one integration call.
///
/// `tau_a` > 0 is inward migration (a decays as e^(−t/τ)), `tau_a` < 0 outward. `tau_e` and
/// `tau_i` are positive. `None` switches that force off. Units: yr.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Damping {
    /// Migration time scale in yr (signed).
    pub tau_a: Option<f64>,
    /// Eccentricity damping time scale in yr (> 0).
    pub tau_e: Option<f64>,
    /// Inclination damping time scale in yr (> 0).
    pub tau_i: Option<f64>,
    /// The disc's inner edge r_in in AU: the forces are tapered to zero there
    /// ([`super::inner_edge`]); None: no taper.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inner_edge: Option<f64>,
}

impl Damping {
    /// True when no disc force acts.
    pub fn is_none(&self) -> bool {
        self.tau_a.is_none() && self.tau_e.is_none() && self.tau_i.is_none()
    }
}

/// One orbiting body.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Body {
    /// Unique name, used in events and results.
    pub name: String,
    /// Mass in M_sun (≥ 0; 0 is a test particle).
    pub mass: f64,
    /// Collision radius in AU (≥ 0).
    pub radius: f64,
    /// Heliocentric position in AU.
    pub x: Vec3,
    /// Heliocentric velocity in AU/yr (Gaussian year).
    pub v: Vec3,
    /// Disc forces acting on the body.
    #[serde(default, skip_serializing_if = "Damping::is_none")]
    pub damping: Damping,
}
