//! Planet envelope structure [E17 §2.4, §3.2], cgs throughout.
//!
//! A spherical, hydrostatic envelope on a solid core: (2.18)–(2.20) at constant luminosity
//! ([`structure`]), an ideal H₂/H/H⁺/He mixture in chemical equilibrium ([`eos`]), Bell & Lin grains with a reduction factor
//! ([`opacity`]). The outer radius is (3.10); boundary conditions (3.11)–(3.12) in the
//! attached phase and (3.23)–(3.24) in the detached phase ([`boundary`]). Shooting:
//! bracketing plus Brent on the envelope mass (attached) or on the outer radius (detached)
//! ([`shooting`]). The luminosity from the energy change (3.13)–(3.17) is found
//! self-consistently by [`luminosity::evolve`]. Every failure is a typed [`EnvelopeError`].

pub mod boundary;
pub mod critical;
pub mod eos;
pub mod luminosity;
pub mod opacity;
mod roots;
pub mod shooting;
pub mod structure;
#[cfg(test)]
mod tests;

pub use boundary::prescribed_disc;
pub use critical::{core_with_density, critical_core_mass};
pub use eos::{EnvelopeEos, IdealGas};
pub use luminosity::{core_luminosity, evolve, Step};
pub use opacity::Opacity;
pub use shooting::{
    solve_attached, solve_attached_near, solve_attached_with, solve_detached, solve_detached_with,
};
pub use structure::{IntegrationFailure, Shell};

use crate::disc::Local;
use crate::validation::Invalid;
use serde::{Deserialize, Serialize};

/// Envelope model parameters.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Params {
    /// Equation of state.
    pub eos: EnvelopeEos,
    /// Opacity law.
    pub opacity: Opacity,
    /// k₁ of (3.10) (dimensionless; thesis 1).
    pub k1: f64,
    /// k₂ of (3.10) (dimensionless; thesis 1/4, Lissauer et al. 2009).
    pub k2: f64,
    /// Albedo A of (3.24) (dimensionless; not given by the thesis, 0 by default).
    pub albedo: f64,
    /// Relative tolerance of the ODE integrator (dimensionless); the shooting converges to
    /// a tenth of it.
    pub rtol: f64,
    /// Step limit of one integration.
    pub max_steps: u32,
}

impl Default for Params {
    fn default() -> Self {
        Params {
            eos: EnvelopeEos::default(),
            opacity: Opacity::default(),
            k1: 1.0,
            k2: 0.25,
            albedo: 0.0,
            rtol: 1e-7,
            max_steps: 20_000,
        }
    }
}

/// Core and orbit of the planet, cgs.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Planet {
    /// Core mass m_c, g.
    pub core_mass: f64,
    /// Core radius r_c, cm.
    pub core_radius: f64,
    /// Stellar mass M_⋆, g.
    pub star_mass: f64,
    /// Semi-major axis a, cm.
    pub a: f64,
}

/// Which boundary conditions the envelope satisfies.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    /// In pressure equilibrium with the disc at r_out (3.10)–(3.12); m_t is solved for.
    Attached,
    /// Contracted inside r_out with an accretion shock (3.23)–(3.24); r_out is solved for.
    Detached,
}

/// A solved envelope, cgs. Everything the next time step and the collision model need.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Structure {
    /// Phase whose boundary conditions were used.
    pub phase: Phase,
    /// Core mass, g.
    pub core_mass: f64,
    /// Core radius, cm.
    pub core_radius: f64,
    /// Envelope mass m_e = m_t − m_c, g.
    pub envelope_mass: f64,
    /// Total mass m_t, g.
    pub total_mass: f64,
    /// Outer radius r_out, cm.
    pub outer_radius: f64,
    /// Pressure at r_out, dyn cm⁻².
    pub p_out: f64,
    /// Temperature at r_out, K.
    pub t_out: f64,
    /// Pressure at the core boundary, dyn cm⁻².
    pub p_core: f64,
    /// Temperature at the core boundary, K.
    pub t_core: f64,
    /// Luminosity used throughout the envelope, erg s⁻¹.
    pub luminosity: f64,
    /// Total energy E_tot of (3.14), core binding energy included, erg.
    pub total_energy: f64,
    /// Envelope binding energy (4.5), erg (negative): −∫ G m / r dm over the envelope.
    pub binding_energy: f64,
    /// ξ of (3.15): E_tot / (G m_t² / r_out) (dimensionless).
    pub xi: f64,
    /// Accepted integrator points from r_out (first) to r_c (last).
    pub shells: Vec<Shell>,
    /// Cost of the solve.
    pub stats: Stats,
}

impl Structure {
    /// Binding energy (4.5) in J, the unit `collision::Body::envelope_binding_energy`
    /// takes in SI (negative).
    pub fn binding_energy_joule(&self) -> f64 {
        self.binding_energy * 1e-7
    }

    /// (3.14) evaluated as the printed trapezoidal sum over [`Structure::shells`] (erg), a
    /// check on the quadrature in [`Structure::total_energy`].
    pub fn total_energy_shell_sum(&self, eos: &EnvelopeEos) -> f64 {
        let g = crate::units::G_CGS;
        let mut e = -0.6 * g * self.core_mass * self.core_mass / self.core_radius;
        for w in self.shells.windows(2) {
            let (o, i) = (&w[0], &w[1]);
            let u = |sh: &Shell| eos.state(libm::log(sh.p), libm::log(sh.t)).u;
            e += 0.5 * (o.m - i.m) * (u(o) + u(i) - g * (o.m / o.r + i.m / i.r));
        }
        e
    }

    /// (4.5) as the printed shell sum, −G Σ (M_{i−1} + ΔM_i/2) ΔM_i / R_i (erg), with R_i
    /// the shell's mid radius.
    pub fn binding_energy_shell_sum(&self) -> f64 {
        let g = crate::units::G_CGS;
        let mut e = 0.0;
        for w in self.shells.windows(2) {
            let (o, i) = (&w[0], &w[1]);
            let dm = o.m - i.m;
            e -= g * (i.m + 0.5 * dm) * dm / (0.5 * (o.r + i.r));
        }
        e
    }
}

/// Cost counters of a solve.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Stats {
    /// Structure integrations (shooting evaluations).
    pub integrations: u32,
    /// Accepted integrator steps over all integrations.
    pub steps: u32,
}

/// Why no envelope was returned.
#[derive(Clone, Debug, PartialEq, thiserror::Error, Serialize, Deserialize)]
pub enum EnvelopeError {
    /// An input is outside its allowed range.
    #[error("envelope input: {0}")]
    InvalidInput(#[from] Invalid),
    /// The core is larger than the outer radius (3.10): no envelope can exist (cm).
    #[error("core radius {core_radius:e} cm is not inside the outer radius {outer_radius:e} cm")]
    CoreAboveOuterRadius {
        /// Core radius, cm.
        core_radius: f64,
        /// Outer radius at m_t = m_c, cm.
        outer_radius: f64,
    },
    /// No hydrostatic envelope reaches the core with the core's mass: the core is above the
    /// critical core mass for this luminosity and disc. `best_residual` is the maximum of the
    /// shooting residual 1 − q(r_c)/m_e found (negative).
    #[error("no static envelope: core above the critical mass (best residual {best_residual:e})")]
    Supercritical {
        /// Largest shooting residual found (dimensionless, < 0).
        best_residual: f64,
    },
    /// Detached phase: even at the largest allowed outer radius the given envelope mass is
    /// smaller than the hydrostatic one at the photosphere pressure — the envelope does not
    /// need to detach, or the radius lies below the core radius.
    #[error(
        "detached envelope: no outer radius between r_c and (3.10) holds m_e = {envelope_mass:e} g"
    )]
    NoDetachedRadius {
        /// Envelope mass asked for, g.
        envelope_mass: f64,
    },
    /// The ODE integrator stopped.
    #[error("structure integration failed: {0:?}")]
    Integration(IntegrationFailure),
    /// The root finder did not converge within its iteration limit.
    #[error("shooting did not converge")]
    ShootingNotConverged,
    /// The self-consistent luminosity iteration of [`evolve`] did not converge.
    #[error("luminosity iteration did not converge after {iterations} solves (last ξ change {last_change:e})")]
    LuminosityNotConverged {
        /// Structure solves done.
        iterations: u32,
        /// Last relative change of ξ.
        last_change: f64,
    },
}

impl EnvelopeError {
    /// Short reason name for counting failures.
    pub fn reason(&self) -> &'static str {
        match self {
            EnvelopeError::InvalidInput(_) => "invalid_input",
            EnvelopeError::CoreAboveOuterRadius { .. } => "core_above_outer_radius",
            EnvelopeError::Supercritical { .. } => "supercritical",
            EnvelopeError::NoDetachedRadius { .. } => "no_detached_radius",
            EnvelopeError::Integration(IntegrationFailure::StepLimit) => "step_limit",
            EnvelopeError::Integration(IntegrationFailure::StepUnderflow) => "step_underflow",
            EnvelopeError::ShootingNotConverged => "shooting_not_converged",
            EnvelopeError::LuminosityNotConverged { .. } => "luminosity_not_converged",
        }
    }
}

pub(crate) fn check(field: &str, value: f64, ok: bool, allowed: &str) -> Result<(), EnvelopeError> {
    Ok(crate::validation::check(field, value, ok, allowed)?)
}

/// Validates parameters, planet and disc conditions.
pub(crate) fn validate(
    params: &Params,
    planet: &Planet,
    disc: &Local,
) -> Result<(), EnvelopeError> {
    let pos = "finite and > 0";
    if let EnvelopeEos::Ideal(g) = params.eos {
        check("eos.mu", g.mu, g.mu > 0.0, pos)?;
        check("eos.gamma", g.gamma, g.gamma > 1.0, "finite and > 1")?;
    }
    match params.opacity {
        Opacity::BellLin { f_grain } => check("opacity.f_grain", f_grain, f_grain > 0.0, pos)?,
        Opacity::Constant { kappa } => check("opacity.kappa", kappa, kappa > 0.0, pos)?,
        Opacity::GrainGas {
            kappa_grain,
            t_evap,
        } => {
            check("opacity.kappa_grain", kappa_grain, kappa_grain > 0.0, pos)?;
            check("opacity.t_evap", t_evap, t_evap > 0.0, pos)?;
        }
    }
    check("k1", params.k1, params.k1 > 0.0, pos)?;
    check("k2", params.k2, params.k2 > 0.0, pos)?;
    check(
        "albedo",
        params.albedo,
        (0.0..1.0).contains(&params.albedo),
        "in [0, 1)",
    )?;
    check(
        "rtol",
        params.rtol,
        params.rtol >= 1e-13 && params.rtol <= 1e-2,
        "in [1e-13, 1e-2]",
    )?;
    check("core_mass", planet.core_mass, planet.core_mass > 0.0, pos)?;
    check(
        "core_radius",
        planet.core_radius,
        planet.core_radius > 0.0,
        pos,
    )?;
    check("star_mass", planet.star_mass, planet.star_mass > 0.0, pos)?;
    check("a", planet.a, planet.a > 0.0, pos)?;
    check("disc.t_mid", disc.t_mid, disc.t_mid > 0.0, pos)?;
    check("disc.p_mid", disc.p_mid, disc.p_mid > 0.0, pos)?;
    check("disc.rho_mid", disc.rho_mid, disc.rho_mid > 0.0, pos)?;
    check("disc.c_s", disc.c_s, disc.c_s > 0.0, pos)?;
    Ok(())
}
