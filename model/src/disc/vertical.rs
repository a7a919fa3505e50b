//! Full vertical structure of Appendix A at one (r, Σ), after Papaloizou & Terquem (1999):
//! the source of the evolution's midplane-temperature table ([`super::vertical_table`]).
//!
//! Shooting from the surface z = H to the midplane (stable, unlike shooting outwards),
//! cgs: dp/dz = −ρΩ²z, dF/dz = 9/4 ρνΩ² (A.1), dT/dz = −3κρF/(16σT³) (A.2 without the π),
//! column above z growing as ρ per half, with ρ = μ m_H p/(kT) and ν = α c_s²/Ω at the
//! local isothermal c_s. Surface (z = H): F_s = L_s = 3/(8π) Ṁ Ω² (A.5),
//! p_s = Ω² H τ_s/κ_s (A.4) and T_s from (A.7) with the irradiation of (A.8) added in
//! T⁴, H/r in (A.8) being the structure's own surface height (decision DI24); p_s and
//! T_s are solved together by fixed-point iteration.
//!
//! Two nested one-dimensional roots: for given Ṁ, H such that F(0) = 0 (A.6); then Ṁ such
//! that the total column is Σ. Each is bracketed by stepping out from a warm start and
//! refined by Illinois regula falsi, and each shot is [`STEPS`] RK4 steps in z; ≈ 1 ms per
//! column (decision DI25).

use super::opacity::ln_kappa;
use super::thermal::ThermalParams;
use crate::units::{K_B_CGS, M_H_CGS, SIGMA_SB_CGS};
use std::f64::consts::PI;

/// Optical depth above the surface in (A.4); the thesis does not give it. Small, so the
/// surface is the τ → 0 boundary of the Eddington relation 2σT_s⁴ = F that (A.7) uses.
/// A column thinner than 8 τ_s/κ_s uses τ_s = κ_s Σ/8 instead, so the surface layer never
/// holds more than a quarter of the column (decision DI24).
pub const TAU_S: f64 = 0.01;
/// RK4 steps per shot (T_mid converged to ~1e-5 against 16× more, decision DI25).
pub const STEPS: usize = 50;

/// Result of a vertical-structure solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Vertical {
    /// Midplane temperature, K.
    pub t_c: f64,
    /// Midplane density, g cm⁻³.
    pub rho_c: f64,
    /// Surface height H, cm.
    pub h: f64,
    /// Steady accretion rate Ṁ = 3π ν̃ Σ of the structure, g s⁻¹.
    pub mdot: f64,
}

/// One shot's outcome at the midplane.
#[derive(Clone, Copy, Debug)]
struct Shot {
    /// F(0) / F_s (dimensionless; > 0 when H is too small).
    f0: f64,
    /// Total column (both halves), g cm⁻².
    col: f64,
    t_c: f64,
    rho_c: f64,
}

/// Integrates from z = h to 0 for accretion rate `mdot` (g s⁻¹) at a disc of total
/// column `sigma` (only for the surface optical depth); None on a non-physical state.
fn shoot(p: &ThermalParams, r: f64, sigma: f64, mdot: f64, h: f64, steps: usize) -> Option<Shot> {
    let om = p.omega(r);
    let kmu = K_B_CGS / (p.mu * M_H_CGS);
    let kap = |rho: f64, t: f64| libm::exp(ln_kappa(libm::log(rho), libm::log(t)));
    let f_s = 3.0 / (8.0 * PI) * mdot * om * om;
    let tb4 = p.t_background * p.t_background * p.t_background * p.t_background;
    let irr4 = p.t_irr4(r, h / r);
    let mut t_s = libm::sqrt(libm::sqrt(tb4 + irr4 + f_s / (2.0 * SIGMA_SB_CGS)));
    let mut k_s = kap(1e-12, t_s);
    let mut tau_s = TAU_S;
    for _ in 0..30 {
        tau_s = TAU_S.min(0.125 * k_s * sigma);
        let p_s = om * om * h * tau_s / k_s;
        k_s = kap(p_s / (kmu * t_s), t_s);
        let nu_s = p.alpha * kmu * t_s / om;
        let q = f_s + 9.0 / 8.0 * nu_s * om * om / k_s;
        t_s = libm::sqrt(libm::sqrt(tb4 + irr4 + q / (2.0 * SIGMA_SB_CGS)));
    }
    let a_om = p.alpha * kmu * om;
    let rhs = |z: f64, y: [f64; 4]| -> Option<[f64; 4]> {
        let [pr, f, t, _] = y;
        if !(pr > 0.0 && t > 0.0 && t < 1e7) {
            return None;
        }
        let rho = pr / (kmu * t);
        Some([
            -rho * om * om * z,
            // 9/4 ρ ν Ω² with ν = α kT/(μ m_H Ω).
            2.25 * a_om * rho * t,
            -3.0 * kap(rho, t) * rho * f / (16.0 * SIGMA_SB_CGS * t * t * t),
            // Column above z (both halves): grows downwards.
            -2.0 * rho,
        ])
    };
    let dz = -h / steps as f64;
    let mut y = [om * om * h * tau_s / k_s, f_s, t_s, 2.0 * tau_s / k_s];
    let mut z = h;
    for _ in 0..steps {
        let k1 = rhs(z, y)?;
        let k2 = rhs(
            z + 0.5 * dz,
            std::array::from_fn(|i| y[i] + 0.5 * dz * k1[i]),
        )?;
        let k3 = rhs(
            z + 0.5 * dz,
            std::array::from_fn(|i| y[i] + 0.5 * dz * k2[i]),
        )?;
        let k4 = rhs(z + dz, std::array::from_fn(|i| y[i] + dz * k3[i]))?;
        for i in 0..4 {
            y[i] += dz / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        z += dz;
    }
    let [pr, f, t, col] = y;
    if !(pr > 0.0 && t > 0.0 && col.is_finite()) {
        return None;
    }
    Some(Shot {
        f0: f / f_s,
        col,
        t_c: t,
        rho_c: pr / (kmu * t),
    })
}

/// Root of a function of x that is positive below the root and negative (or `None`, an
/// unphysical state that counts as negative) above it: bracketed by stepping out from
/// `x0` by `step` within [lo, hi], then refined by Illinois regula falsi until the bracket
/// is narrower than `tol`. Returns the root and the evaluation at the accepted point.
fn falling_root<T: Copy>(
    mut f: impl FnMut(f64) -> Option<(f64, T)>,
    x0: f64,
    step: f64,
    (lo, hi): (f64, f64),
    tol: f64,
) -> Option<(f64, T)> {
    let val = |v: &Option<(f64, T)>| v.map_or(f64::NEG_INFINITY, |x| x.0);
    let x0 = x0.clamp(lo, hi);
    let v0 = f(x0);
    // (a, fa) positive side, (b, fb) negative side.
    let (mut a, mut fa, mut va, mut b, mut fb);
    if val(&v0) > 0.0 {
        (a, fa, va) = (x0, val(&v0), v0);
        let mut x = x0;
        loop {
            if x >= hi {
                return None;
            }
            x = (x + step).min(hi);
            let v = f(x);
            if val(&v) > 0.0 {
                (a, fa, va) = (x, val(&v), v);
            } else {
                (b, fb) = (x, val(&v));
                break;
            }
        }
    } else {
        (b, fb) = (x0, val(&v0));
        let mut x = x0;
        loop {
            if x <= lo {
                return None;
            }
            x = (x - step).max(lo);
            let v = f(x);
            if val(&v) > 0.0 {
                (a, fa, va) = (x, val(&v), v);
                break;
            }
            (b, fb) = (x, val(&v));
        }
    }
    let mut side = 0i8;
    for _ in 0..200 {
        if (b - a).abs() < tol {
            break;
        }
        // A failed shot on the negative side has no value: bisect.
        let x = if fb.is_finite() {
            let x = (a * fb - b * fa) / (fb - fa);
            if x.is_finite() && (x - a) * (x - b) < 0.0 {
                x
            } else {
                0.5 * (a + b)
            }
        } else {
            0.5 * (a + b)
        };
        let v = f(x);
        let fx = val(&v);
        if fx > 0.0 {
            (a, fa, va) = (x, fx, v);
            if side == 1 {
                fb *= 0.5;
            }
            side = 1;
        } else {
            (b, fb) = (x, fx);
            if side == -1 {
                fa *= 0.5;
            }
            side = -1;
        }
    }
    // The positive side always holds a physical shot.
    va.map(|(_, t)| (a, t))
}

/// H (cm) with F(0) = 0 for accretion rate `mdot`, from a warm start `ln_h0` (ln cm).
fn height(
    p: &ThermalParams,
    r: f64,
    sigma: f64,
    mdot: f64,
    ln_h0: f64,
    steps: usize,
) -> Option<(f64, Shot)> {
    let shot = |x: f64| shoot(p, r, sigma, mdot, libm::exp(x), steps).map(|s| (s.f0, s));
    let range = (libm::log(1e-4 * r), libm::log(r));
    falling_root(shot, ln_h0, 0.1, range, 1e-11)
}

/// A converged structure's unknowns, for warm-starting a neighbouring (r, Σ).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Start {
    /// ln H, H in cm.
    pub ln_h: f64,
    /// ln(Ṁ / 3πν₁Σ), ν₁ the viscosity at the one-zone midplane temperature.
    pub ln_mdot_ratio: f64,
}

/// Solves the vertical structure at r (cm) for a total column Σ (g cm⁻²), with the
/// irradiation of `p` if any, from a warm start (`None`: from the one-zone structure);
/// returns the structure and the warm start it ends at, or None if none is found.
pub fn solve_from(
    p: &ThermalParams,
    r: f64,
    sigma: f64,
    start: Option<Start>,
) -> Option<(Vertical, Start)> {
    solve_steps(p, r, sigma, start, STEPS)
}

/// [`solve_from`] without a warm start.
pub fn solve(p: &ThermalParams, r: f64, sigma: f64) -> Option<Vertical> {
    solve_from(p, r, sigma, None).map(|x| x.0)
}

/// [`solve_from`] with `steps` RK4 steps per shot instead of [`STEPS`] (the discretisation
/// check of decision DI25).
pub fn solve_steps(
    p: &ThermalParams,
    r: f64,
    sigma: f64,
    start: Option<Start>,
    steps: usize,
) -> Option<(Vertical, Start)> {
    let m = p.midplane_at(r, sigma, p.solve_t(r, sigma));
    let ln_mdot1 = libm::log(3.0 * PI * m.nu * sigma);
    let st = start.unwrap_or(Start {
        ln_h: libm::log(3.0 * m.h),
        ln_mdot_ratio: 0.0,
    });
    let mut ln_h = st.ln_h;
    let ln_sigma = libm::log(sigma);
    // The column rises with Ṁ: ln Σ − ln col falls through the root.
    let col = |x: f64| {
        let (lh, s) = height(p, r, sigma, libm::exp(x), ln_h, steps)?;
        ln_h = lh;
        Some((ln_sigma - libm::log(s.col), (lh, s)))
    };
    let range = (ln_mdot1 - 25.0, ln_mdot1 + 25.0);
    let (x, (lh, s)) = falling_root(col, ln_mdot1 + st.ln_mdot_ratio, 0.7, range, 1e-10)?;
    Some((
        Vertical {
            t_c: s.t_c,
            rho_c: s.rho_c,
            h: libm::exp(lh),
            mdot: libm::exp(x),
        },
        Start {
            ln_h: lh,
            ln_mdot_ratio: x - ln_mdot1,
        },
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::disc::thermal::Irradiation;
    use crate::units::{AU_CM, M_SUN_G, R_SUN_CM};

    fn params(irr: bool) -> ThermalParams {
        ThermalParams {
            alpha: 2e-3,
            m_star: M_SUN_G,
            mu: 2.34,
            t_background: 10.0,
            irradiation: irr.then(|| Irradiation {
                t_star: 4000.0,
                r_star: 2.0 * R_SUN_CM,
                flaring: 9.0 / 7.0,
            }),
        }
    }

    #[test]
    fn one_zone_closure_agrees_with_the_vertical_integration() {
        // The one-zone law (thermal.rs) against the full Appendix-A structure: thick
        // viscous interior (1 AU, 0.3 AU), ice-line region (5 AU), thin cold disc (20 AU,
        // 1 AU at Σ = 10). They differ by up to ~25 %: the vertical structure spreads the
        // heating over layers of different opacity, which one zone cannot.
        let p = params(false);
        for &(r_au, s) in &[
            (1.0, 1700.0),
            (5.0, 150.0),
            (0.3, 3000.0),
            (20.0, 20.0),
            (1.0, 10.0),
        ] {
            let r = r_au * AU_CM;
            let v = solve(&p, r, s).expect("converges");
            let t1 = p.solve_t(r, s);
            let rel = v.t_c / t1 - 1.0;
            assert!(
                rel.abs() < 0.25,
                "r = {r_au} AU, Σ = {s}: vertical {} K, one-zone {t1} K",
                v.t_c
            );
            // Surface several gas scale heights up, accretion rate close to 3πνΣ.
            let m = p.midplane_at(r, s, t1);
            assert!(v.h > 1.5 * m.h && v.h < 5.0 * m.h, "H_s/H = {}", v.h / m.h);
            let ratio = v.mdot / (3.0 * PI * m.nu * s);
            assert!(ratio > 0.5 && ratio < 1.5, "Ṁ/3πνΣ = {ratio}");
        }
    }

    #[test]
    fn the_structure_closes_its_own_conditions() {
        // (A.6) F(0) = 0 and the column equal Σ, with irradiation, and the discretisation:
        // 50 RK4 steps against 800 (decision DI25).
        let p = params(true);
        for &(r_au, s) in &[
            (0.3, 3000.0),
            (1.0, 100.0),
            (5.0, 30.0),
            (50.0, 1.0),
            (300.0, 1e-3),
        ] {
            let r = r_au * AU_CM;
            let (v, st) = solve_from(&p, r, s, None).expect("converges");
            let shot = shoot(&p, r, s, v.mdot, libm::exp(st.ln_h), STEPS).unwrap();
            assert!(
                shot.f0.abs() < 1e-6,
                "{r_au} AU Σ {s}: F(0)/F_s = {}",
                shot.f0
            );
            assert!(
                (shot.col / s - 1.0).abs() < 1e-8,
                "{r_au} AU Σ {s}: col {}",
                shot.col
            );
            let fine = solve_steps(&p, r, s, None, 800).unwrap().0.t_c;
            assert!(
                (v.t_c / fine - 1.0).abs() < 1e-4,
                "{r_au} AU Σ {s}: {} vs {fine}",
                v.t_c
            );
            // Irradiation only heats.
            let cold = solve(&params(false), r, s).unwrap();
            assert!(v.t_c >= cold.t_c * (1.0 - 1e-9), "{} < {}", v.t_c, cold.t_c);
        }
    }
}
