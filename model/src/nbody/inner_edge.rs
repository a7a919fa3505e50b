//! The disc's inner edge r_in for the disc forces (4.7)–(4.9): inside it there is no gas, so
//! the forces vanish [E17 §5.2]. They are tapered to zero over a thin zone
//! r_in ≤ r ≤ r_in (1 + w) by a smoothstep s, so that the switch is continuous in value and
//! slope (decision F16). [`potential`] integrates the tapered migration law
//! da/dt = −a s(a)/τ_a in closed form, so a migrating orbit stops at r_in within a step and
//! never crosses it.
//!
//! Units: AU (radii), yr (times).

/// Width w of the taper zone as a fraction of r_in.
pub const TAPER_WIDTH: f64 = 0.005;

/// Position in the taper zone: x = (r/r_in − 1)/w (0 at r_in, 1 at its outer side).
fn zone_x(r: f64, r_in: f64) -> f64 {
    (r / r_in - 1.0) / TAPER_WIDTH
}

/// The taper s(r) ∈ [0, 1] of the disc forces at heliocentric distance `r` (AU) for an inner
/// edge at `r_in` (AU): 0 inside r_in, 1 beyond r_in (1 + w), 3x² − 2x³ between.
pub fn taper(r: f64, r_in: f64) -> f64 {
    let x = zone_x(r, r_in);
    if x <= 0.0 {
        0.0
    } else if x >= 1.0 {
        1.0
    } else {
        x * x * (3.0 - 2.0 * x)
    }
}

/// Outer side of the taper zone, r_in (1 + w), AU.
pub fn zone_outer(r_in: f64) -> f64 {
    r_in * (1.0 + TAPER_WIDTH)
}

/// An antiderivative of w/((1 + w x) x² (3 − 2x)) in x ∈ (0, 1], by partial fractions:
/// A/x + B/x² + C/(3 − 2x) + D/(1 + w x) with B = 1/3, A = (2 − 3w)/9, C = 4/(9 (1 + 3w/2)),
/// D = w³/(2 + 3w).
fn zone_integral(x: f64) -> f64 {
    let w = TAPER_WIDTH;
    let a = (2.0 - 3.0 * w) / 9.0;
    let b = 1.0 / 3.0;
    let c = 4.0 / (9.0 * (1.0 + 1.5 * w));
    let d = w * w * w / (2.0 + 3.0 * w);
    w * (a * libm::log(x) - b / x - 0.5 * c * libm::log(3.0 - 2.0 * x) + d / w * libm::log1p(w * x))
}

/// Φ(a) = ∫ da/(a s(a)), zero at r_in (1 + w), for `a` > r_in (AU): the tapered migration law
/// da/dt = −a s(a)/τ_a is dΦ/dt = −1/τ_a. Φ = ln(a/(r_in (1 + w))) outside the zone, and
/// Φ → −∞ as a → r_in (s ∝ x² there), so no finite time reaches r_in.
pub fn potential(a: f64, r_in: f64) -> f64 {
    let x = zone_x(a, r_in);
    if x >= 1.0 {
        libm::log(a / zone_outer(r_in))
    } else {
        zone_integral(x) - zone_integral(1.0)
    }
}

/// The semi-major axis (AU) where Φ = `phi` ([`potential`]), for an edge at `r_in` (AU).
pub fn from_potential(phi: f64, r_in: f64) -> f64 {
    if phi >= 0.0 {
        return zone_outer(r_in) * libm::exp(phi);
    }
    let w = TAPER_WIDTH;
    let f = |x: f64| zone_integral(x) - zone_integral(1.0) - phi;
    // Φ increases with x; near 0 it goes as −w/(3x), which gives the first guess.
    let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
    let mut x = (-w / (3.0 * phi)).min(0.5);
    for _ in 0..200 {
        let fx = f(x);
        if fx > 0.0 {
            hi = x;
        } else {
            lo = x;
        }
        let slope = w / ((1.0 + w * x) * x * x * (3.0 - 2.0 * x));
        let mut next = x - fx / slope;
        if !(next > lo && next < hi) {
            next = 0.5 * (lo + hi);
        }
        if (next - x).abs() <= 1e-15 * x || hi - lo <= 1e-16 * hi {
            x = next;
            break;
        }
        x = next;
    }
    r_in * (1.0 + w * x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_taper_is_smooth_and_bounded() {
        let r_in = 0.1;
        assert_eq!(taper(0.0999, r_in), 0.0);
        assert_eq!(taper(r_in, r_in), 0.0);
        assert_eq!(taper(zone_outer(r_in), r_in), 1.0);
        assert_eq!(taper(0.2, r_in), 1.0);
        let mid = taper(r_in * (1.0 + 0.5 * TAPER_WIDTH), r_in);
        assert!((mid - 0.5).abs() < 1e-12, "{mid}");
    }

    /// Φ' = 1/(a s(a)) by finite differences, Φ continuous at the zone's outer side, and the
    /// inversion returns the radius.
    #[test]
    fn the_potential_integrates_the_tapered_law_and_inverts() {
        let r_in = 0.1;
        for x in [1e-4, 1e-2, 0.3, 0.7, 0.99, 1.5] {
            let a = r_in * (1.0 + TAPER_WIDTH * x);
            let h = 1e-4 * (a - r_in);
            let d = (potential(a + h, r_in) - potential(a - h, r_in)) / (2.0 * h);
            let exact = 1.0 / (a * taper(a, r_in));
            assert!((d / exact - 1.0).abs() < 1e-6, "x = {x}: {d} vs {exact}");
            let back = from_potential(potential(a, r_in), r_in);
            assert!(
                ((back - r_in) / (a - r_in) - 1.0).abs() < 1e-9,
                "x = {x}: {back}"
            );
        }
        let below = potential(zone_outer(r_in) * (1.0 - 1e-12), r_in);
        assert!(below.abs() < 1e-10, "{below}");
        assert!(potential(r_in * (1.0 + 1e-12), r_in) < -1e6);
    }
}
