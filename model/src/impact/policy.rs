//! The `[sph]` policy of a population spec or formation scene: which collisions go to SPH.

use crate::sph::eos::TillotsonMaterial;
use crate::validation::{check, Invalid};
use serde::{Deserialize, Serialize};

/// What a qualifying collision does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum SphMode {
    /// Scaling laws only.
    #[default]
    Off,
    /// Scaling laws settle it; an SPH job of the same impact is queued for comparison.
    Record,
    /// The run parks until its SPH child is done and applies the SPH outcome.
    Resolve,
}

fn d_min_total() -> f64 {
    0.1
}
fn d_gamma_min() -> f64 {
    0.05
}
fn d_max_env() -> f64 {
    0.1
}
fn d_particles() -> u64 {
    20_000
}
fn d_duration() -> f64 {
    24.0
}
fn d_max_jobs() -> u64 {
    100
}
fn d_core_fraction() -> f64 {
    0.3
}
fn d_iron() -> TillotsonMaterial {
    TillotsonMaterial::Iron
}
fn d_dunite() -> TillotsonMaterial {
    TillotsonMaterial::Dunite
}

/// The `[sph]` table. Masses in M⊕, times in hours.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SphPolicy {
    #[serde(default)]
    pub mode: SphMode,
    /// Smallest m_target + m_impactor that goes to SPH, M⊕.
    #[serde(default = "d_min_total")]
    pub min_total_mass: f64,
    /// Smallest γ = m_impactor/m_target that goes to SPH.
    #[serde(default = "d_gamma_min")]
    pub gamma_min: f64,
    /// Largest envelope mass fraction of either body that goes to SPH; above it the
    /// envelope-rich scaling model decides.
    #[serde(default = "d_max_env")]
    pub max_envelope_fraction: f64,
    /// SPH particles per impact.
    #[serde(default = "d_particles")]
    pub particles: u64,
    /// Simulated hours after contact.
    #[serde(default = "d_duration")]
    pub duration: f64,
    /// Analysis and escaping-particle removal cadence, h (default: duration / 4).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub output_every: Option<f64>,
    /// SPH jobs per population; beyond this the scaling laws decide.
    #[serde(default = "d_max_jobs")]
    pub max_jobs: u64,
    /// Core mass fraction of every body handed to SPH (the N-body tracks no composition).
    #[serde(default = "d_core_fraction")]
    pub core_fraction: f64,
    /// Core material.
    #[serde(default = "d_iron")]
    pub core: TillotsonMaterial,
    /// Mantle material.
    #[serde(default = "d_dunite")]
    pub mantle: TillotsonMaterial,
}

impl Default for SphPolicy {
    fn default() -> Self {
        SphPolicy {
            mode: SphMode::Off,
            min_total_mass: d_min_total(),
            gamma_min: d_gamma_min(),
            max_envelope_fraction: d_max_env(),
            particles: d_particles(),
            duration: d_duration(),
            output_every: None,
            max_jobs: d_max_jobs(),
            core_fraction: d_core_fraction(),
            core: d_iron(),
            mantle: d_dunite(),
        }
    }
}

impl SphPolicy {
    /// Checks every value; errors name `sph.<field>`, the value and the allowed range.
    pub fn validate(&self) -> Result<(), Invalid> {
        let f = |name: &str, v: f64, ok: bool, allowed: &str| {
            check(&format!("sph.{name}"), v, ok, allowed)
        };
        f(
            "min_total_mass",
            self.min_total_mass,
            self.min_total_mass >= 0.0,
            ">= 0 M_earth",
        )?;
        f(
            "gamma_min",
            self.gamma_min,
            (0.0..=1.0).contains(&self.gamma_min),
            "[0, 1]",
        )?;
        f(
            "max_envelope_fraction",
            self.max_envelope_fraction,
            (0.0..0.5).contains(&self.max_envelope_fraction),
            "[0, 0.5)",
        )?;
        if !(200..=20_000_000).contains(&self.particles) {
            return Err(Invalid::new("sph.particles", self.particles, "200 ..= 2e7"));
        }
        f(
            "duration",
            self.duration,
            self.duration > 0.0 && self.duration <= 1000.0,
            "(0, 1000] h",
        )?;
        let every = self.output_every();
        f(
            "output_every",
            every,
            every > 0.0 && every <= self.duration,
            "(0, sph.duration] h",
        )?;
        f(
            "core_fraction",
            self.core_fraction,
            (0.0..0.9).contains(&self.core_fraction),
            "[0, 0.9)",
        )?;
        Ok(())
    }

    /// Output cadence, h.
    pub fn output_every(&self) -> f64 {
        self.output_every.unwrap_or(self.duration / 4.0)
    }

    /// Whether an impact of bodies with total masses `m_t` ≥ `m_i` and envelope masses
    /// `env_t`, `env_i` (all M⊕) goes to SPH; `Err` carries the reason it does not.
    pub fn qualifies(&self, m_t: f64, m_i: f64, env_t: f64, env_i: f64) -> Result<(), String> {
        let total = m_t + m_i;
        if total < self.min_total_mass {
            return Err(format!(
                "total mass {total:.4e} M_earth < sph.min_total_mass = {}",
                self.min_total_mass
            ));
        }
        let gamma = m_i / m_t;
        if gamma < self.gamma_min {
            return Err(format!(
                "gamma {gamma:.4e} < sph.gamma_min = {}",
                self.gamma_min
            ));
        }
        let f_env = (env_t / m_t).max(env_i / m_i);
        if f_env > self.max_envelope_fraction {
            return Err(format!(
                "envelope fraction {f_env:.4e} > sph.max_envelope_fraction = {}: envelope-rich scaling model",
                self.max_envelope_fraction
            ));
        }
        Ok(())
    }
}
