//! Orbit-averaged evolution of one body under the disc forces (4.7)–(4.9) with constant time
//! scales, in closed form (decision N16). Each force's orbit average is exact on its own:
//! - migration, a = −v/(2τ_a): the torque is −L/(2τ_a), so the angular-momentum vector
//!   scales by e^(−t/(2τ_a)); the averaged energy loss is ⟨v²⟩/(2τ_a) = μ/(2aτ_a), so
//!   ⟨ȧ⟩ = −a/τ_a and e is unchanged;
//! - eccentricity damping, a = −2(v·r) r/(r²τ_e): radial, so L is kept; the energy loss
//!   2⟨v_r²⟩/τ_e = 2μ(1 − q)/(aτ_e) with q = √(1 − e²) gives q̇ = 2q(1 − q)/τ_e, solved by
//!   q/(1 − q) ∝ e^(2t/τ_e) (ė = −e/τ_e for small e);
//! - inclination damping, a_z = −2v_z/τ_i: its torque has no z part, so L_z is kept; on a
//!   circular orbit the energy loss gives d(tan i)/dt = −tan i/τ_i.
//!
//! Combined: L_z ∝ e^(−t/(2τ_a)), q and tan i as above, and a = L_z²/(μ q² cos² i). At the
//! disc's inner edge every force carries the taper s(a) of [`super::inner_edge`] (of the
//! osculating a, as in the N-body); the tapered migration integrates to
//! Φ(a₁) = Φ(a₀) − t/τ_a, and the effective time ∫s dt = τ_a ln(a₀/a₁) replaces t in the
//! other laws.
//!
//! Units: AU, yr, rad.

use super::body::Damping;
use super::inner_edge;

/// A body's a (AU), e and i (rad) before or after [`evolve`] (which returns the mean-anomaly
/// advance beside it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Orbit {
    /// Semi-major axis, AU.
    pub a: f64,
    /// Eccentricity.
    pub e: f64,
    /// Inclination, rad.
    pub inc: f64,
}

/// The orbit after `t` yr under the disc forces `d` (τ's in yr; `d.inner_edge` the taper's
/// r_in, AU), and ∫ n dt over it (rad) for `mu` = G(M_* + m) (AU³ yr⁻²). Time scales that are
/// None or infinite are off.
pub fn evolve(orbit: Orbit, d: &Damping, mu: f64, t: f64) -> (Orbit, f64) {
    let inv = |tau: Option<f64>| tau.filter(|x| x.is_finite() && *x != 0.0).map(|x| 1.0 / x);
    let (ia, ie, ii) = (inv(d.tau_a), inv(d.tau_e), inv(d.tau_i));
    let n0 = libm::sqrt(mu / (orbit.a * orbit.a * orbit.a));
    // The migration path a_m(t) (no damping factors) and the effective time ∫s dt.
    let (a_m, t_eff) = match d.inner_edge {
        Some(r_in)
            if orbit.a < inner_edge::zone_outer(r_in) || path_enters(orbit.a, ia, t, r_in) =>
        {
            match ia {
                Some(ia) if orbit.a > r_in => {
                    let phi = inner_edge::potential(orbit.a, r_in) - t * ia;
                    let a1 = inner_edge::from_potential(phi, r_in);
                    (a1, libm::log(orbit.a / a1) / ia)
                }
                _ => (orbit.a, inner_edge::taper(orbit.a, r_in) * t),
            }
        }
        _ => (orbit.a * ia.map_or(1.0, |ia| libm::exp(-t * ia)), t),
    };
    let q0 = libm::sqrt((1.0 - orbit.e) * (1.0 + orbit.e));
    let (e, q) = match ie {
        Some(ie) if orbit.e > 0.0 => {
            // u = 1 − q, without cancellation at small e.
            let u0 = orbit.e * orbit.e / (1.0 + q0);
            let u = u0 / (u0 + q0 * libm::exp(2.0 * t_eff * ie));
            (libm::sqrt(u * (2.0 - u)), 1.0 - u)
        }
        _ => (orbit.e, q0),
    };
    let inc = match ii {
        Some(ii) if orbit.inc != 0.0 => libm::atan2(
            libm::sin(orbit.inc) * libm::exp(-t_eff * ii),
            libm::cos(orbit.inc),
        ),
        _ => orbit.inc,
    };
    let cos_ratio = if libm::cos(inc) != 0.0 {
        libm::cos(orbit.inc) / libm::cos(inc)
    } else {
        1.0
    };
    let a = a_m * (q0 / q) * (q0 / q) * cos_ratio * cos_ratio;
    // ∫ n dt: exact along a_m = a₀ e^(−t/τ_a) outside the zone, the mean of the end rates
    // inside it (where a changes by less than w).
    let n1 = libm::sqrt(mu / (a * a * a));
    let phase = match (ia, d.inner_edge) {
        (Some(_), Some(r_in)) if a_m < inner_edge::zone_outer(r_in) => 0.5 * (n0 + n1) * t,
        (Some(ia), _) => {
            let k = 1.5 * ia;
            n0 * libm::expm1(k * t) / k
        }
        (None, _) => n0 * t,
    };
    (Orbit { a, e, inc }, phase)
}

/// True when a migration from `a` at rate `ia` (1/τ_a, yr⁻¹) enters the taper zone of `r_in`
/// within `t`.
fn path_enters(a: f64, ia: Option<f64>, t: f64, r_in: f64) -> bool {
    ia.is_some_and(|ia| ia > 0.0 && a * libm::exp(-t * ia) < inner_edge::zone_outer(r_in))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nbody::elements::{self, Elements};
    use crate::nbody::ias15::{Ias15, DEFAULT_EPSILON};
    use crate::nbody::inner_edge::TAPER_WIDTH;
    use crate::nbody::{Body, Integrator, Simulation, Star};
    use crate::units::G_AU_MSUN_YR;

    /// One 1e-6 M_sun body on `el` under `d`, by IAS15 to `t` yr: its a, e, i then.
    fn nbody(el: Elements, d: Damping, t: f64) -> Orbit {
        let mu = G_AU_MSUN_YR * (1.0 + 1e-6);
        let (x, v) = elements::to_cartesian(mu, &el);
        let body = Body {
            name: "p".into(),
            mass: 1e-6,
            radius: 0.0,
            x,
            v,
            damping: d,
        };
        let star = Star {
            mass: 1.0,
            radius: 0.0,
        };
        let ias = Integrator::Ias15(Ias15::new(1, DEFAULT_EPSILON, 1e-3));
        let mut sim = Simulation::new(star, vec![body], ias, 1e9, 0.0);
        while !matches!(sim.advance(t, u64::MAX), crate::nbody::Stop::End) {}
        let b = &sim.bodies[0];
        let el = elements::from_cartesian(mu, b.x, b.v);
        Orbit {
            a: el.a,
            e: el.e,
            inc: el.inc,
        }
    }

    fn start(a: f64, e: f64, inc: f64) -> Elements {
        Elements {
            a,
            e,
            inc,
            omega_node: 0.3,
            omega_peri: 1.1,
            mean_anomaly: 0.0,
        }
    }

    /// Every force together on an eccentric, inclined orbit (e = 0.1, i = 0.05, 600 orbits):
    /// the laws against the N-body of the same forces.
    #[test]
    fn the_laws_follow_the_nbody_of_the_forces() {
        let d = Damping {
            tau_a: Some(2e4),
            tau_e: Some(300.0),
            tau_i: Some(300.0),
            inner_edge: None,
        };
        let el = start(1.0, 0.1, 0.05);
        let o = Orbit {
            a: 1.0,
            e: 0.1,
            inc: 0.05,
        };
        let (law, _) = evolve(o, &d, G_AU_MSUN_YR * (1.0 + 1e-6), 600.0);
        let nb = nbody(el, d, 600.0);
        // Measured: 1.5e-9, 1.9e-6 and 2.4e-5.
        assert!((law.a / nb.a - 1.0).abs() < 1e-7, "a {} vs {}", law.a, nb.a);
        assert!((law.e / nb.e - 1.0).abs() < 1e-4, "e {} vs {}", law.e, nb.e);
        assert!(
            (law.inc / nb.inc - 1.0).abs() < 1e-3,
            "i {} vs {}",
            law.inc,
            nb.inc
        );
        // The damping has acted: e and i fell by e², a by the migration.
        assert!(nb.e < 0.02 && nb.inc < 0.01 && nb.a < 0.975, "{nb:?}");
    }

    /// The tapered laws: an inward migrator parks just outside r_in, in the N-body and by the
    /// laws alike, and never crosses it.
    #[test]
    fn a_migrator_parks_at_the_inner_edge_in_the_nbody_and_the_laws() {
        let d = Damping {
            tau_a: Some(100.0),
            tau_e: Some(5.0),
            tau_i: Some(5.0),
            inner_edge: Some(0.1),
        };
        let o = Orbit {
            a: 0.115,
            e: 0.0,
            inc: 0.0,
        };
        let mu = G_AU_MSUN_YR * (1.0 + 1e-6);
        for t in [50.0, 200.0] {
            let (law, _) = evolve(o, &d, mu, t);
            let nb = nbody(start(0.115, 0.0, 0.0), d, t);
            let x = |a: f64| (a / 0.1 - 1.0) / TAPER_WIDTH;
            assert!(x(law.a) > 0.0 && x(law.a) < 1.0, "t = {t}: {law:?}");
            assert!(x(nb.a) > 0.0 && x(nb.a) < 1.0, "t = {t}: {nb:?}");
            // Measured: 7e-9.
            assert!(
                (x(law.a) / x(nb.a) - 1.0).abs() < 1e-6,
                "t = {t}: {law:?} vs {nb:?}"
            );
        }
        // Deep in the zone the laws keep approaching r_in without reaching it.
        let (far, _) = evolve(o, &d, mu, 1e7);
        assert!(far.a > 0.1 && far.a < 0.1 * (1.0 + 1e-4), "{far:?}");
    }
}
