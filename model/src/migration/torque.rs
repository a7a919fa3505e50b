//! Type I torques in units of Γ₀ = (q/h)² Σ_g a⁴ Ω_k² [E17 (3.26)], as pure functions
//! of the local slopes α = −d ln Σ/d ln r, β = −d ln T/d ln r (3.28), the adiabatic index γ
//! and the dimensionless time-scale ratios. No units enter here.
//!
//! Three forms:
//! - [`thesis`]: Paardekooper et al. (2010) isothermal and adiabatic totals (3.29)–(3.34),
//!   blended by z(s₁) (3.31)–(3.32) and saturated by s₂ (3.30), as in Dittkrist et al. (2014);
//! - [`pbk11`]: Paardekooper, Baruteau & Kley (2011) with the F, G, K saturation functions
//!   (decision M7);
//! - [`tanaka2002`]: the linear isothermal 3D torque of Tanaka, Takeuchi & Ward (2002),
//!   the validation limit (decision M8).

use serde::{Deserialize, Serialize};

/// Entropy slope ξ = β − (γ − 1) α (thesis, after 3.34). Dimensionless.
#[inline]
pub fn entropy_slope(alpha: f64, beta: f64, gamma: f64) -> f64 {
    beta - (gamma - 1.0) * alpha
}

/// Adiabatic Lindblad torque Γ_L/Γ₀ = (−2.5 − 1.7β + 0.1α)/γ (3.29).
#[inline]
pub fn lindblad(alpha: f64, beta: f64, gamma: f64) -> f64 {
    (-2.5 - 1.7 * beta + 0.1 * alpha) / gamma
}

/// Isothermal total Γ_isoth/Γ₀ (3.33) as printed; equal to −0.85 − α − 0.9β.
#[inline]
pub fn isothermal(alpha: f64, beta: f64) -> f64 {
    -2.5 + 0.5 * beta + 0.1 * alpha - 1.4 * beta + 1.1 * (1.5 - alpha)
}

/// Isothermal Lindblad part of (3.33): (3.29) with γ = 1.
#[inline]
pub fn lindblad_isothermal(alpha: f64, beta: f64) -> f64 {
    lindblad(alpha, beta, 1.0)
}

/// Adiabatic total Γ_adia/Γ₀ (3.34): [−2.5 − 1.7β + 0.1α + 1.1(3/2 − α) + 7.9 ξ/γ]/γ.
#[inline]
pub fn adiabatic(alpha: f64, beta: f64, gamma: f64) -> f64 {
    let xi = entropy_slope(alpha, beta, gamma);
    (-2.5 - 1.7 * beta + 0.1 * alpha + 1.1 * (1.5 - alpha) + 7.9 * xi / gamma) / gamma
}

/// Isothermal weight z = 1 − s₁⁴/(1 + s₁⁴) of (3.32), s₁ = τ_cool/τ_uturn ≥ 0.
/// Written as 1/(1 + s₁⁴), the same number without the cancellation at large s₁.
#[inline]
pub fn isothermal_weight(s1: f64) -> f64 {
    let s4 = s1 * s1 * s1 * s1;
    if s4.is_infinite() {
        0.0
    } else {
        1.0 / (1.0 + s4)
    }
}

/// The parts of the thesis type I torque, all in units of Γ₀ except the ratios.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ThesisTorque {
    /// Isothermal weight z (3.32).
    pub z: f64,
    /// Lindblad torque of the blend, z Γ_L,iso + (1 − z) Γ_L,adia (see [`thesis`]).
    pub lindblad: f64,
    /// Unsaturated total Γ_unsat (3.31).
    pub unsaturated: f64,
    /// Final torque Γ after saturation (3.30).
    pub total: f64,
}

/// Thesis type I torque Γ/Γ₀ for time-scale ratios s₁ = τ_cool/τ_uturn and
/// s₂ = τ_visc/τ_lib (both ≥ 0, may be +∞).
///
/// Saturation (3.30) acts only for s₂ > 1 [E17 §3.3], so Γ is continuous at s₂ = 1.
/// The Lindblad part that (3.30) keeps is blended with the same z as the totals, so
/// that a fully saturated isothermal planet keeps the isothermal Lindblad torque
/// (decision M4).
pub fn thesis(alpha: f64, beta: f64, gamma: f64, s1: f64, s2: f64) -> ThesisTorque {
    let z = isothermal_weight(s1);
    let unsaturated = z * isothermal(alpha, beta) + (1.0 - z) * adiabatic(alpha, beta, gamma);
    let lindblad = z * lindblad_isothermal(alpha, beta) + (1.0 - z) * lindblad(alpha, beta, gamma);
    let total = if s2 > 1.0 {
        // s₂ = ∞ leaves only the Lindblad torque (full saturation).
        (unsaturated - lindblad) / s2 + lindblad
    } else {
        unsaturated
    };
    ThesisTorque {
        z,
        lindblad,
        unsaturated,
        total,
    }
}

/// Linear isothermal 3D torque of Tanaka, Takeuchi & Ward (2002, eq. 70):
/// Γ/Γ₀ = −(1.364 + 0.541α).
#[inline]
pub fn tanaka2002(alpha: f64) -> f64 {
    -(1.364 + 0.541 * alpha)
}

/// PBK11 horseshoe-drag saturation function F(p) = 1/(1 + (p/1.3)²).
#[inline]
pub fn pbk_f(p: f64) -> f64 {
    let x = p / 1.3;
    1.0 / (1.0 + x * x)
}

/// PBK11 G(p) (`k` = 8) and K(p) (`k` = 28), the weights between the linear and
/// horseshoe regimes; both are 16/25 at their break point.
fn pbk_gk(p: f64, k: f64) -> f64 {
    let c = k / (45.0 * std::f64::consts::PI);
    if p < libm::sqrt(c) {
        16.0 / 25.0 * libm::pow(1.0 / c, 0.75) * libm::pow(p, 1.5)
    } else {
        1.0 - 9.0 / 25.0 * libm::pow(c, 4.0 / 3.0) * libm::pow(p, -8.0 / 3.0)
    }
}

/// PBK11 G(p).
#[inline]
pub fn pbk_g(p: f64) -> f64 {
    pbk_gk(p, 8.0)
}

/// PBK11 K(p).
#[inline]
pub fn pbk_k(p: f64) -> f64 {
    pbk_gk(p, 28.0)
}

/// Paardekooper, Baruteau & Kley (2011) total torque Γ/Γ₀ for diffusion parameters
/// p_ν (viscous) and p_χ (thermal), both ≥ 0, and effective index γ_eff ∈ [1, γ]
/// (components in units of Γ₀/γ_eff).
pub fn pbk11(alpha: f64, beta: f64, gamma: f64, gamma_eff: f64, p_nu: f64, p_chi: f64) -> f64 {
    let xi = entropy_slope(alpha, beta, gamma);
    let l = -2.5 - 1.7 * beta + 0.1 * alpha;
    let hs_baro = 1.1 * (1.5 - alpha);
    let lin_baro = 0.7 * (1.5 - alpha);
    let hs_ent = 7.9 * xi / gamma_eff;
    let lin_ent = (2.2 - 1.4 / gamma_eff) * xi;
    let (f_nu, g_nu, k_nu) = (pbk_f(p_nu), pbk_g(p_nu), pbk_k(p_nu));
    let (f_chi, g_chi, k_chi) = (pbk_f(p_chi), pbk_g(p_chi), pbk_k(p_chi));
    let g = l
        + hs_baro * f_nu * g_nu
        + lin_baro * (1.0 - k_nu)
        + hs_ent * f_nu * f_chi * libm::sqrt(g_nu * g_chi)
        + lin_ent * libm::sqrt((1.0 - k_nu) * (1.0 - k_chi));
    g / gamma_eff
}
