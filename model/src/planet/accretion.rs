//! Solid accretion: [E17 (3.7)] with the Inaba et al. (2001) collision probability, the
//! feeding zone (3.8), the envelope-enhanced capture radius and planetesimal ejection.
//! Lengths in cm, masses in g, rates in g s⁻¹ (cgs, like `disc::Local`).

use crate::units::G_CGS;
use std::f64::consts::PI;

/// Feeding-zone half-width over the Hill radius at ẽ_p = 0, C = 2√3 ([E17 (2.14)], [E17 (3.8)]).
pub const FEEDING_C: f64 = 3.464_101_615_137_754_6;

/// Smallest Hill-scaled ẽ, ĩ used in P_coll: e, i → 0 would give 0/0 in the regime blend.
const MIN_HILL_EI: f64 = 1e-8;

/// Chambers (2006) fit of Inaba et al. (2001)'s I_F(β), 0 < β ≤ 1.
fn i_f(beta: f64) -> f64 {
    (1.0 + 0.95925 * beta + 0.77251 * beta * beta) / (beta * (0.13142 + 0.12295 * beta))
}

/// Chambers (2006) fit of Inaba et al. (2001)'s I_G(β), 0 < β ≤ 1.
fn i_g(beta: f64) -> f64 {
    (1.0 + 0.3996 * beta) / (beta * (0.0369 + 0.048333 * beta + 0.006874 * beta * beta))
}

/// The three regimes of Inaba et al. (2001), dimensionless (exposed for tests and plots).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PcollParts {
    /// Dispersion-dominated (ẽ, ĩ ≳ 2).
    pub high: f64,
    /// Intermediate (0.2 ≲ ẽ, ĩ ≲ 2).
    pub medium: f64,
    /// Shear-dominated (ẽ, ĩ ≲ 0.2).
    pub low: f64,
    /// The combination min{P_med, (P_high⁻² + P_low⁻²)^−½}.
    pub combined: f64,
}

/// Collision probability P_coll of [E17 (3.7)] for collision radius `r_coll` = r_C + r_p (cm),
/// Hill radius `r_h` (cm) and Hill-scaled planetesimal eccentricity ẽ = a e_p / r_H and
/// inclination ĩ = a i_p / r_H (the printed a_p/r_H is an erratum). Dimensionless.
pub fn p_coll_parts(r_coll: f64, r_h: f64, e_t: f64, i_t: f64) -> PcollParts {
    let e_t = e_t.max(MIN_HILL_EI);
    let i_t = i_t.max(MIN_HILL_EI);
    // The Chambers fits hold for 0 < β ≤ 1; the drag/stirring equilibrium has β ≈ ½.
    let beta = (i_t / e_t).min(1.0);
    let rr = r_coll / r_h;
    // Focusing: v_esc²/v² = 6 r_H/(R ẽ²) in Hill units (G m = 3 Ω² r_H³), not the R² of public codes.
    let high = rr * rr / (2.0 * PI) * (i_f(beta) + 6.0 * i_g(beta) / (rr * e_t * e_t));
    let medium = rr * rr / (4.0 * PI * i_t) * (17.3 + 232.0 / rr);
    let low = 11.3 * libm::sqrt(rr);
    let blend = 1.0 / libm::sqrt(1.0 / (high * high) + 1.0 / (low * low));
    PcollParts {
        high,
        medium,
        low,
        combined: medium.min(blend),
    }
}

/// P_coll of (3.7), dimensionless; see [`p_coll_parts`].
pub fn p_coll(r_coll: f64, r_h: f64, e_t: f64, i_t: f64) -> f64 {
    p_coll_parts(r_coll, r_h, e_t, i_t).combined
}

/// Solid accretion rate (3.7), g s⁻¹: (2π Σ_s r_H²/P) P_coll = Σ_s Ω r_H² P_coll, for the
/// feeding-zone mean `sigma_s` (g cm⁻²), Hill radius `r_h` (cm), orbital frequency `omega`
/// (s⁻¹) and `p_coll` from [`p_coll`].
pub fn solid_rate(sigma_s: f64, r_h: f64, omega: f64, p_coll: f64) -> f64 {
    (sigma_s * omega * r_h * r_h * p_coll).max(0.0)
}

/// Hill radius a (m/3M⋆)^⅓, in the unit of `a`, for planet mass `m` and star mass `m_star`
/// in the same unit.
pub fn hill_radius(a: f64, m: f64, m_star: f64) -> f64 {
    a * libm::cbrt(m / (3.0 * m_star))
}

/// Feeding-zone half-width [E17 (3.8)] over r_H: √(C² + ẽ_p²). The thesis prints ẽ_p
/// unsquared; ẽ_p² (decision G3) gives the large-ẽ limit r_F → a e_p.
pub fn feeding_half_width_hill(e_t: f64) -> f64 {
    libm::sqrt(FEEDING_C * FEEDING_C + e_t * e_t)
}

/// Feeding zone [a(1−e) − r_F, a(1+e) + r_F], in the unit of `a` and `r_f`, for planet
/// eccentricity `e`: the planet's radial excursion widens the zone [E17 §3.2].
pub fn feeding_zone(a: f64, e: f64, r_f: f64) -> (f64, f64) {
    ((a * (1.0 - e) - r_f).max(0.0), a * (1.0 + e) + r_f)
}

/// Capture radius r_C (cm) of a planetesimal of radius `r_p` (cm) and density `rho_p`
/// (g cm⁻³) arriving at `v_inf` (cm s⁻¹) by a planet of total mass `m_t` (g) and Hill
/// radius `r_h` (cm), from the envelope density profile `shells` = (r cm, ρ g cm⁻³),
/// ordered from the outer edge inwards. Inaba & Ikoma (2003): captured at closest
/// approach R when r_p < (3/2)(ρ(R)/ρ_p) R (v∞² + 2Gm/R)/(v∞² + 2Gm/r_H); r_C is the
/// largest such R (log-interpolated between shells), never below `r_core` (cm).
pub fn capture_radius(
    shells: &[(f64, f64)],
    r_core: f64,
    m_t: f64,
    r_h: f64,
    r_p: f64,
    rho_p: f64,
    v_inf: f64,
) -> f64 {
    let v2 = v_inf * v_inf;
    let margin = |r: f64, rho: f64| {
        let focus = (v2 + 2.0 * G_CGS * m_t / r) / (v2 + 2.0 * G_CGS * m_t / r_h);
        1.5 * rho / rho_p * r * focus / r_p
    };
    let mut prev: Option<(f64, f64)> = None;
    for &(r, rho) in shells {
        // Also stops on NaN radii.
        if r.partial_cmp(&r_core) != Some(std::cmp::Ordering::Greater) {
            break;
        }
        let m = margin(r, rho);
        if m >= 1.0 {
            return match prev {
                // Margin m(r) crosses 1 between the previous (outer) shell and this one.
                Some((r0, m0)) if m0 > 0.0 && m > m0 => {
                    let f = (-libm::log(m0)) / (libm::log(m) - libm::log(m0));
                    let lr = libm::log(r0) + f * (libm::log(r) - libm::log(r0));
                    libm::exp(lr).max(r_core)
                }
                _ => r,
            };
        }
        prev = Some((r, m));
    }
    r_core
}

/// Ejection over accretion rate ratio (v_esc,p / v_esc,⋆)⁴ (Ida & Lin (2004); decision
/// G5) for planet mass `m` (g) and radius `r` (cm) at distance `a` (cm) from a star of
/// mass `m_star` (g). Dimensionless.
pub fn ejection_ratio(m: f64, r: f64, a: f64, m_star: f64) -> f64 {
    let x = (m / r) / (m_star / a);
    x * x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shear_dominated_limit_is_inaba_low() {
        // ẽ, ĩ → 0: P_coll → P_low = 11.3 √(R/r_H) (P_high grows without bound).
        let (r, rh) = (1e8, 1e10);
        let p = p_coll(r, rh, 1e-6, 5e-7);
        let want = 11.3 * (r / rh).sqrt();
        assert!((p / want - 1.0).abs() < 1e-6, "{p} {want}");
        // e = i = 0 exactly stays finite.
        assert!(p_coll(r, rh, 0.0, 0.0).is_finite());
    }

    #[test]
    fn chambers_fits_match_the_medium_regime_constants_at_beta_half() {
        // Inaba et al. (2001): I_F(½) ≈ 17.3 and 6 I_G(½) ≈ 232 (P_med's constants), 2 %.
        assert!((i_f(0.5) / 17.3 - 1.0).abs() < 0.02, "{}", i_f(0.5));
        assert!(
            (6.0 * i_g(0.5) / 232.0 - 1.0).abs() < 0.02,
            "{}",
            6.0 * i_g(0.5)
        );
    }

    #[test]
    fn dispersion_dominated_focused_regime_is_p_high() {
        let (r, rh) = (1e7, 1e10);
        // ẽ = 10, ĩ = 5: focusing dominates (ẽ² ≪ 6 I_G r_H/(I_F R)); P_coll = P_high to
        // 1 % (P_low ≫ P_high) and P ∝ ẽ⁻² at fixed β to 3 % (the geometric part).
        let p = p_coll_parts(r, rh, 10.0, 5.0);
        assert!(
            p.medium > p.high && (p.combined / p.high - 1.0).abs() < 0.01,
            "{p:?}"
        );
        let b = p_coll_parts(r, rh, 20.0, 10.0).high;
        assert!((p.high / b / 4.0 - 1.0).abs() < 0.03, "{}", p.high / b);
        // Pure focusing term 6 I_G(β) R/(2π r_H ẽ²).
        let focus = 6.0 * i_g(0.5) * (r / rh) / (2.0 * PI * 100.0);
        assert!((p.high / focus - 1.0).abs() < 0.02, "{} {focus}", p.high);
    }

    #[test]
    fn rate_falls_monotonically_with_random_velocity() {
        let (r, rh) = (2e8, 1e10);
        let mut last = f64::INFINITY;
        for k in 0..60 {
            let e = 1e-3 * 10f64.powf(k as f64 / 10.0);
            let p = p_coll(r, rh, e, 0.5 * e);
            assert!(p <= last * (1.0 + 1e-12), "ẽ = {e}: {p} > {last}");
            last = p;
        }
    }

    #[test]
    fn feeding_zone_widens_with_both_eccentricities() {
        assert!((feeding_half_width_hill(0.0) - 2.0 * 3f64.sqrt()).abs() < 1e-15);
        // Large ẽ_p: r_F → a e_p = ẽ_p r_H.
        assert!((feeding_half_width_hill(1e4) / 1e4 - 1.0).abs() < 1e-6);
        let (lo, hi) = feeding_zone(5.2, 0.1, 0.3);
        assert!((lo - (4.68 - 0.3)).abs() < 1e-12 && (hi - (5.72 + 0.3)).abs() < 1e-12);
    }

    #[test]
    fn capture_radius_without_envelope_is_the_core_and_grows_with_density() {
        let (rc, m, rh, rp, rhop, v) = (2e8, 6e27, 5e11, 1e7, 3.2, 1e5);
        assert_eq!(capture_radius(&[], rc, m, rh, rp, rhop, v), rc);
        // ρ ∝ r⁻³ from the outer edge: the threshold ρ(R) R ∝ R⁻² (no focusing limit).
        let shells = |rho0: f64| -> Vec<(f64, f64)> {
            (0..200)
                .map(|k| {
                    let r = 5e10 * (rc / 5e10f64).powf(k as f64 / 199.0);
                    (r, rho0 * (5e10 / r).powi(3))
                })
                .collect()
        };
        let a = capture_radius(&shells(1e-10), rc, m, rh, rp, rhop, v);
        let b = capture_radius(&shells(1e-8), rc, m, rh, rp, rhop, v);
        assert!(a > rc && b > a, "{a} {b}");
        // Check the condition holds at r_C to 1 % (interpolated between shells).
        let rho_at = 1e-8 * (5e10 / b).powi(3);
        let f = (v * v + 2.0 * G_CGS * m / b) / (v * v + 2.0 * G_CGS * m / rh);
        let margin = 1.5 * rho_at / rhop * b * f / rp;
        assert!((margin - 1.0).abs() < 0.01, "{margin}");
    }

    #[test]
    fn ejection_ratio_is_one_at_equal_escape_speeds() {
        assert!((ejection_ratio(1.0, 2.0, 4.0, 2.0) - 1.0).abs() < 1e-15);
        assert!(ejection_ratio(1e-3, 1e-3, 1.0, 1.0) == 1.0);
    }
}
