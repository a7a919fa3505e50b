//! Smoothed-particle hydrodynamics for giant impacts ([E17 ch. 6] with
//! decisions S1–S19). Pure and deterministic: per-particle sums are gathered in tree
//! order by the particle that owns them, so results do not depend on the
//! number of rayon threads.
//!
//! Units: the engine is unit-agnostic given a gravitational constant `g`
//! in the config. Impacts run in SI (m, kg, s, J kg⁻¹, Pa) with
//! `g = units::G_SI`; analytic tests (Sod, Evrard) use code units with G = 1.

pub mod analysis;
pub mod eos;
pub mod hydro;
pub mod integrate;
pub mod kernel;
pub mod orbit;
pub mod setup;
pub mod tree;
// The N-body engine's 3-vector helpers serve SPH too: one set of them in the crate.

#[cfg(test)]
mod tests;

use serde::{Deserialize, Serialize};

/// Errors from SPH setup and configuration.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum SphError {
    /// A parameter is outside its allowed range.
    #[error("invalid {field} = {value}: allowed {allowed}")]
    Invalid {
        /// Field name as it appears in configs.
        field: String,
        /// Offending value.
        value: f64,
        /// Allowed range, human-readable.
        allowed: String,
    },
    /// Inconsistent state (array lengths, unknown material ids, …).
    #[error("inconsistent state: {0}")]
    State(String),
    /// An iterative setup procedure did not converge.
    #[error("{0} did not converge")]
    NoConvergence(String),
}

impl SphError {
    /// Build an [`SphError::Invalid`].
    pub fn invalid(field: &str, value: f64, allowed: &str) -> Self {
        SphError::Invalid {
            field: field.to_string(),
            value,
            allowed: allowed.to_string(),
        }
    }
}

/// The particle set. Arrays are indexed by particle; all are serialisable so
/// a state written and read back continues bit-identically.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct Particles {
    /// Positions (L).
    pub pos: Vec<[f64; 3]>,
    /// Velocities (L T⁻¹).
    pub vel: Vec<[f64; 3]>,
    /// Masses (M).
    pub mass: Vec<f64>,
    /// Smoothing lengths h (L); kernel support is 2h.
    pub h: Vec<f64>,
    /// Densities (M L⁻³): summed, or integrated in `DensityMode::Integration`.
    pub rho: Vec<f64>,
    /// Specific internal energy (L² T⁻²).
    pub u: Vec<f64>,
    /// SWIFT planetary material id.
    pub mat: Vec<u32>,
    /// Persistent particle id.
    pub id: Vec<u64>,
}

impl Particles {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    /// True if there are no particles.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// Check that all arrays have the same length and values are finite/positive.
    pub fn validate(&self) -> Result<(), SphError> {
        let n = self.len();
        let lens = [
            self.vel.len(),
            self.mass.len(),
            self.h.len(),
            self.rho.len(),
            self.u.len(),
            self.mat.len(),
            self.id.len(),
        ];
        if lens.iter().any(|&l| l != n) {
            return Err(SphError::State(format!(
                "array lengths {lens:?} differ from pos {n}"
            )));
        }
        for i in 0..n {
            if !self.mass[i].is_finite() || self.mass[i] <= 0.0 {
                return Err(SphError::invalid("mass", self.mass[i], "finite > 0"));
            }
            if !self.h[i].is_finite() || self.h[i] <= 0.0 {
                return Err(SphError::invalid("h", self.h[i], "finite > 0"));
            }
            if !self.u[i].is_finite() || self.u[i] < 0.0 {
                return Err(SphError::invalid("u", self.u[i], "finite >= 0"));
            }
            if self.pos[i]
                .iter()
                .chain(self.vel[i].iter())
                .any(|x| !x.is_finite())
            {
                return Err(SphError::State(format!(
                    "particle {i} has non-finite position/velocity"
                )));
            }
        }
        Ok(())
    }

    /// Append one particle.
    #[allow(clippy::too_many_arguments)]
    pub fn push(
        &mut self,
        pos: [f64; 3],
        vel: [f64; 3],
        mass: f64,
        h: f64,
        rho: f64,
        u: f64,
        mat: u32,
        id: u64,
    ) {
        self.pos.push(pos);
        self.vel.push(vel);
        self.mass.push(mass);
        self.h.push(h);
        self.rho.push(rho);
        self.u.push(u);
        self.mat.push(mat);
        self.id.push(id);
    }

    /// Keep only the particles for which `keep[i]` is true (order preserved).
    pub fn retain(&mut self, keep: &[bool]) {
        fn f<T: Copy>(v: &mut Vec<T>, keep: &[bool]) {
            let mut k = keep.iter();
            v.retain(|_| *k.next().unwrap());
        }
        f(&mut self.pos, keep);
        f(&mut self.vel, keep);
        f(&mut self.mass, keep);
        f(&mut self.h, keep);
        f(&mut self.rho, keep);
        f(&mut self.u, keep);
        f(&mut self.mat, keep);
        f(&mut self.id, keep);
    }

    /// Append all particles of `other`.
    pub fn extend(&mut self, other: &Particles) {
        self.pos.extend_from_slice(&other.pos);
        self.vel.extend_from_slice(&other.vel);
        self.mass.extend_from_slice(&other.mass);
        self.h.extend_from_slice(&other.h);
        self.rho.extend_from_slice(&other.rho);
        self.u.extend_from_slice(&other.u);
        self.mat.extend_from_slice(&other.mat);
        self.id.extend_from_slice(&other.id);
    }
}
