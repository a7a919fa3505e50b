//! Outer radius (3.10) and the outer boundary conditions of both phases, cgs.

use super::{IdealGas, Params, Planet};
use crate::disc::Local;
use crate::units::{G_CGS, SIGMA_SB_CGS};
use std::f64::consts::PI;

/// Hill radius a (m_t / 3M_⋆)^{1/3} in cm, for m_t in g.
pub fn hill_radius(planet: &Planet, m_t: f64) -> f64 {
    planet.a * libm::cbrt(m_t / (3.0 * planet.star_mass))
}

/// Outer radius (3.10), cm: 1 / (1/(k₁ r_acc) + 1/(k₂ r_H)) with the Bondi radius
/// r_acc = G m_t / c_s² (2.16) from the disc's isothermal sound speed.
pub fn outer_radius(params: &Params, planet: &Planet, disc: &Local, m_t: f64) -> f64 {
    let r_acc = G_CGS * m_t / (disc.c_s * disc.c_s);
    let r_h = hill_radius(planet, m_t);
    1.0 / (1.0 / (params.k1 * r_acc) + 1.0 / (params.k2 * r_h))
}

/// Outer pressure and temperature, (dyn cm⁻², K).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OuterState {
    /// Pressure, dyn cm⁻².
    pub p: f64,
    /// Temperature, K.
    pub t: f64,
}

/// Attached phase, (3.11)–(3.12): p_out = p_disc and
/// T_out⁴ = T_disc⁴ + 3 τ_out L / (8 π σ r_out²). τ_out is not given by the thesis; we take
/// the optical depth of disc gas across the outer radius, τ_out = κ(ρ_disc, T_disc) ρ_disc
/// r_out (Papaloizou & Terquem (1999); decision E6).
pub fn attached(params: &Params, disc: &Local, r_out: f64, luminosity: f64) -> OuterState {
    let kappa = params.opacity.kappa(disc.rho_mid, disc.t_mid);
    let tau = kappa * disc.rho_mid * r_out;
    let t4 = libm::pow(disc.t_mid, 4.0)
        + 3.0 * tau * luminosity / (8.0 * PI * SIGMA_SB_CGS * r_out * r_out);
    OuterState {
        p: disc.p_mid,
        t: libm::sqrt(libm::sqrt(t4)),
    }
}

/// Detached phase, [E17 (3.23)–(3.24)] corrected (decision E6): the free-fall speed from the
/// Hill radius carries its factor 2, v_ff = √(2 G m_t (1/r_out − 1/r_H));
/// the outer radius is the photosphere, τ_out = 2/3, so the radiative term is L/(4πσr²);
/// the photospheric opacity is taken at (ρ_disc, T_out).
pub fn detached(
    params: &Params,
    planet: &Planet,
    disc: &Local,
    m_t: f64,
    r_out: f64,
    mdot_env: f64,
    luminosity: f64,
) -> OuterState {
    let t4 = (1.0 - params.albedo) * libm::pow(disc.t_mid, 4.0)
        + luminosity / (4.0 * PI * SIGMA_SB_CGS * r_out * r_out);
    let t = libm::sqrt(libm::sqrt(t4));
    let r_h = hill_radius(planet, m_t);
    let v_ff = libm::sqrt((2.0 * G_CGS * m_t * (1.0 / r_out - 1.0 / r_h)).max(0.0));
    let g = G_CGS * m_t / (r_out * r_out);
    let kappa = params.opacity.kappa(disc.rho_mid, t);
    let p = disc.p_mid
        + mdot_env.max(0.0) * v_ff / (4.0 * PI * r_out * r_out)
        + 2.0 * g / (3.0 * kappa);
    OuterState { p, t }
}

/// A vertically isothermal disc at one radius as a [`Local`], for tests and benchmarks:
/// Σ_g in g cm⁻², T in K, a in cm, M_⋆ in g. c_s² = kT/(μ m_H), H = c_s/Ω_K,
/// ρ_mid = Σ_g / (√(2π) H), p_mid = ρ_mid c_s², ν from α = 2e-3 [E17 §3.4]; the slopes
/// are those of the MMSN (Σ ∝ r^{-3/2}, T ∝ r^{-1/2}); no planetesimals.
pub fn prescribed_disc(sigma_g: f64, t_mid: f64, a: f64, star_mass: f64, eos: &IdealGas) -> Local {
    let cs2 = eos.cs2(t_mid);
    let c_s = libm::sqrt(cs2);
    let omega = libm::sqrt(G_CGS * star_mass / (a * a * a));
    let h = c_s / omega;
    let rho = sigma_g / (libm::sqrt(2.0 * PI) * h);
    Local {
        sigma_g,
        t_mid,
        p_mid: rho * cs2,
        rho_mid: rho,
        h,
        c_s,
        nu: 2e-3 * c_s * h,
        dlnp_dlnr: -3.25,
        dlnsigma_dlnr: -1.5,
        dlnt_dlnr: -0.5,
        sigma_s: 0.0,
        e_p: 0.0,
        i_p: 0.0,
    }
}
