//! Which parts of the formation model a system runs: the driver reads these toggles, the
//! population spec and the formation scene carry them.

use serde::{Deserialize, Serialize};

/// Which parts of the formation model run (all on by default). The sampler does not read
/// them; the formation driver does.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Physics {
    /// Type I/II migration (τ_a in the N-body).
    pub migration: bool,
    /// Eccentricity and inclination damping by the gas (τ_e, τ_i).
    pub damping: bool,
    /// Planetesimal accretion onto the cores.
    pub solid_accretion: bool,
    /// Envelope structure and gas accretion.
    pub gas_accretion: bool,
    /// Collision detection between bodies (off: bodies pass through each other).
    pub collisions: bool,
}

impl Default for Physics {
    fn default() -> Self {
        Physics {
            migration: true,
            damping: true,
            solid_accretion: true,
            gas_accretion: true,
            collisions: true,
        }
    }
}
