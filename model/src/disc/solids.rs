//! Planetesimal random velocities, [E17 (3.5)–(3.6)] in the Fortier et al. (2013) forms
//! (Ohtsuki et al. (2002) stirring with the Chambers (2006) fits, Adachi et al. (1976) drag; cgs; rates in s⁻¹ on e² and i²).
//!
//! - Stirring by an embryo of mass M (Ohtsuki et al. 2002 with the Chambers 2006 fits):
//!   de²/dt = M/(3 b M⋆ P) P_VS, di²/dt = M/(3 b M⋆ P) Q_VS, for planetesimals within b
//!   Hill radii of the embryo.
//! - Planetesimal self-stirring: the same law with M → m_p, summed over the swarm. With
//!   N = Σ_s 2πa (2b r_H) / m_p stirrers in the annulus the width b cancels:
//!   de²/dt = 4π a r_H(m_p) Σ_s P_VS / (3 M⋆ P).
//! - Quadratic gas drag (Adachi et al. 1976): de/dt = −(e/τ₀) √(η² + 5/8 e² + 1/2 i²),
//!   di/dt = −(i/2τ₀) √(…), 1/τ₀ = 3 C_D ρ_g v_K / (8 ρ_p r_p).
//!
//! Time integration is semi-implicit in the drag (e²_new = (e² + Δt S)/(1 + Δt D)), so
//! steps far longer than the drag time are stable and e², i² stay positive.

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Planetesimal properties.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlanetesimalParams {
    /// Radius r_p in cm (thesis: 300 m).
    pub radius: f64,
    /// Bulk density ρ_p in g cm⁻³.
    pub density: f64,
    /// Drag coefficient C_D (dimensionless).
    pub drag_coefficient: f64,
}

impl PlanetesimalParams {
    /// Planetesimal mass m_p in g.
    pub fn mass(&self) -> f64 {
        4.0 / 3.0 * PI * self.density * self.radius * self.radius * self.radius
    }
}

fn i_pvs(beta: f64) -> f64 {
    (beta - 0.36251) / (0.061547 + 0.16112 * beta + 0.054473 * beta * beta)
}

fn i_qvs(beta: f64) -> f64 {
    (0.71946 - beta) / (0.21239 + 0.49764 * beta + 0.14369 * beta * beta)
}

/// The Chambers (2006) fits P_VS and Q_VS at Hill-scaled ẽ, ĩ (both > 0).
pub fn pq_vs(et: f64, it: f64) -> (f64, f64) {
    let lam = it * (et * et + it * it) / 12.0;
    let l2 = lam * lam;
    let beta = it / et;
    let log_l = libm::log1p(l2);
    // ln(1 + x)/x → 1 for x → 0: log1p keeps the shear-dominated limit (ẽ, ĩ → 0) finite.
    // First term 73 ẽ²/(10Λ²) ln(1 + 10Λ²/ẽ²) = 73 ln(1 + x)/x with x = 10Λ²/ẽ².
    let x1 = 10.0 * l2 / (et * et);
    let t1 = if x1 > 1e-12 {
        73.0 * libm::log1p(x1) / x1
    } else {
        73.0
    };
    let p = t1 + 72.0 * i_pvs(beta) / (PI * et * it) * log_l;
    let x2 = 10.0 * l2 * et;
    let q1 = if x2 > 0.0 {
        (4.0 * it * it + 0.2 * it * et * et * et) / (10.0 * l2 * et) * libm::log1p(x2)
    } else {
        0.0
    };
    let q = q1 + 72.0 * i_qvs(beta) / (PI * et * it) * log_l;
    (p, q)
}

/// Stirring rates (de²/dt, di²/dt) in s⁻¹ on planetesimals with RMS e, i at orbital
/// period `period` (s) by a body of mass ratio `q = M/M⋆`, annulus half-width `b` Hill
/// radii.
pub fn embryo_stirring(q: f64, b: f64, e: f64, i: f64, period: f64) -> (f64, f64) {
    let hill = libm::cbrt(q / 3.0);
    let (p, qv) = pq_vs((e / hill).max(1e-12), (i / hill).max(1e-12));
    let pre = q / (3.0 * b * period);
    ((pre * p).max(0.0), (pre * qv).max(0.0))
}

/// Self-stirring rates (de²/dt, di²/dt) in s⁻¹ of a planetesimal swarm of surface density
/// `sigma_s` (g cm⁻²) at radius `a` (cm) around a star of mass `m_star` (g); `h` is the
/// planetesimals' reduced Hill radius (m_p / 3M⋆)^⅓.
pub fn self_stirring(
    sigma_s: f64,
    a: f64,
    m_star: f64,
    h: f64,
    e: f64,
    i: f64,
    period: f64,
) -> (f64, f64) {
    let (p, q) = pq_vs((e / h).max(1e-12), (i / h).max(1e-12));
    let pre = 4.0 * PI * a * (a * h) * sigma_s / (3.0 * m_star * period);
    ((pre * p).max(0.0), (pre * q).max(0.0))
}

/// Gas-drag damping coefficients (D_e, D_i) in s⁻¹ such that de²/dt = −D_e e² and
/// di²/dt = −D_i i², for gas density `rho_g` (g cm⁻³), Kepler speed `v_k` (cm s⁻¹) and
/// head-wind parameter `eta` (dimensionless).
pub fn drag(pp: &PlanetesimalParams, rho_g: f64, v_k: f64, eta: f64, e: f64, i: f64) -> (f64, f64) {
    let inv_tau0 = 3.0 * pp.drag_coefficient * rho_g * v_k / (8.0 * pp.density * pp.radius);
    let s = libm::sqrt(eta * eta + 0.625 * e * e + 0.5 * i * i);
    (2.0 * inv_tau0 * s, inv_tau0 * s)
}

/// One semi-implicit step of e², i² (dimensionless) over `dt` (s) with sources
/// (s_e, s_i) in s⁻¹ and drag coefficients (d_e, d_i) in s⁻¹.
pub fn update(e2: f64, i2: f64, src: (f64, f64), damp: (f64, f64), dt: f64) -> (f64, f64) {
    (
        (e2 + dt * src.0) / (1.0 + dt * damp.0),
        (i2 + dt * src.1) / (1.0 + dt * damp.1),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shear_dominated_limit_is_finite_and_positive() {
        let (p, q) = pq_vs(1e-6, 5e-7);
        assert!((p - 73.0).abs() < 1e-3 && p.is_finite(), "{p}");
        assert!(q.is_finite());
    }

    #[test]
    fn drag_damps_to_equilibrium_with_a_constant_source() {
        // With a constant source S and drag D(e), the update converges to S = D(e) e².
        let pp = PlanetesimalParams {
            radius: 3e4,
            density: 3.2,
            drag_coefficient: 1.0,
        };
        let (rho, vk, eta) = (1e-9, 3e6, 3e-3);
        let src = (1e-16, 0.5e-16);
        let (mut e2, mut i2): (f64, f64) = (1e-4, 1e-4);
        for _ in 0..2000 {
            let d = drag(&pp, rho, vk, eta, e2.sqrt(), i2.sqrt());
            (e2, i2) = update(e2, i2, src, d, 3e9);
        }
        let d = drag(&pp, rho, vk, eta, e2.sqrt(), i2.sqrt());
        assert!((d.0 * e2 / src.0 - 1.0).abs() < 1e-9);
        assert!((d.1 * i2 / src.1 - 1.0).abs() < 1e-9);
    }

    #[test]
    fn a_heavier_embryo_stirs_harder_in_the_dispersion_dominated_regime() {
        let period = 3.15e7;
        let (a, _) = embryo_stirring(3e-6, 2.0 * 3f64.sqrt(), 0.05, 0.025, period);
        let (b, _) = embryo_stirring(3e-5, 2.0 * 3f64.sqrt(), 0.05, 0.025, period);
        assert!(a > 0.0 && b > 3.0 * a, "{a} {b}");
    }
}
