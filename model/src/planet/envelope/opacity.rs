//! Envelope opacity: Bell & Lin (1994) with a grain reduction factor, or a constant.
//!
//! Bell & Lin is the disc's law ([`crate::disc::opacity`]); envelopes are thought to hold
//! fewer, larger grains than the disc, so the grain regimes are scaled by `f_grain`
//! (decision E3; Pollack et al. (1996) and Hubickyj et al. (2005) used factors 0.02–0.01).
//! The constant law is the grain opacity of Ikoma, Nakazawa & Emori (2000)'s scaling tests.

use crate::disc::opacity::{ln_kappa_gas, ln_kappa_grains_scaled};
use serde::{Deserialize, Serialize};

/// Rosseland mean opacity law of the envelope gas.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "law", rename_all = "snake_case")]
pub enum Opacity {
    /// Bell & Lin (1994) with the four grain regimes multiplied by `f_grain` (dimensionless,
    /// 0 < f_grain ≤ 1 typically).
    BellLin {
        /// Grain opacity reduction factor (dimensionless).
        f_grain: f64,
    },
    /// A constant grain opacity below the grain evaporation temperature, falling as
    /// (T/T_evap)⁻²⁴ above it (Bell & Lin's metal-grain evaporation slope), plus the gas part
    /// of Bell & Lin: the form of Ikoma, Nakazawa & Emori (2000)'s κ_gr scaling runs.
    GrainGas {
        /// Grain opacity κ_gr, cm² g⁻¹.
        kappa_grain: f64,
        /// Grain evaporation temperature, K.
        t_evap: f64,
    },
    /// A constant opacity, cm² g⁻¹.
    Constant {
        /// κ in cm² g⁻¹.
        kappa: f64,
    },
}

impl Default for Opacity {
    fn default() -> Self {
        Opacity::BellLin { f_grain: 0.01 }
    }
}

impl Opacity {
    /// ln κ (κ in cm² g⁻¹) from ln ρ (g cm⁻³) and ln T (K). Linear in the logs: no
    /// transcendental call for Bell & Lin after the factor's log is taken once.
    #[inline]
    pub fn ln_kappa(&self, ln_f_or_k: f64, ln_rho: f64, ln_t: f64) -> f64 {
        match self {
            Opacity::BellLin { .. } => ln_kappa_grains_scaled(ln_rho, ln_t, ln_f_or_k),
            Opacity::GrainGas { t_evap, .. } => {
                let grain = ln_f_or_k - 24.0 * (ln_t - libm::log(*t_evap)).max(0.0);
                let gas = ln_kappa_gas(ln_rho, ln_t);
                // ln(e^grain + e^gas) without overflow.
                let (hi, lo) = if grain > gas {
                    (grain, gas)
                } else {
                    (gas, grain)
                };
                hi + libm::log1p(libm::exp(lo - hi))
            }
            Opacity::Constant { .. } => ln_f_or_k,
        }
    }

    /// The log of the law's parameter (ln f_grain or ln κ), computed once per solve.
    pub fn ln_parameter(&self) -> f64 {
        match self {
            Opacity::BellLin { f_grain } => libm::log(*f_grain),
            Opacity::GrainGas { kappa_grain, .. } => libm::log(*kappa_grain),
            Opacity::Constant { kappa } => libm::log(*kappa),
        }
    }

    /// κ in cm² g⁻¹ at ρ (g cm⁻³) and T (K).
    pub fn kappa(&self, rho: f64, t: f64) -> f64 {
        libm::exp(self.ln_kappa(self.ln_parameter(), libm::log(rho), libm::log(t)))
    }
}
