//! Cartesian states ↔ osculating orbital elements for every conic.
//!
//! Angles in radians here (scenes convert degrees at their boundary); lengths in AU,
//! velocities in AU/yr, μ = G(M★ + m) in AU³/yr². Hyperbolic orbits have a < 0 (e > 1).
//! Undefined angles are set to 0: Ω when i = 0 or π, ω when e = 0; the anomaly then counts
//! from the reference direction, so the state still round-trips.

use super::kepler;
use crate::vec3::{self, Vec3};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Osculating elements. Units: AU and radians.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Elements {
    /// Semi-major axis in AU; negative for hyperbolic orbits.
    pub a: f64,
    /// Eccentricity (≥ 0; 1 is not representable with a finite a).
    pub e: f64,
    /// Inclination in rad, in [0, π].
    pub inc: f64,
    /// Longitude of the ascending node in rad, in [0, 2π).
    pub omega_node: f64,
    /// Argument of pericentre in rad, in [0, 2π).
    pub omega_peri: f64,
    /// Mean anomaly in rad: in [0, 2π) for ellipses, unbounded for hyperbolae.
    pub mean_anomaly: f64,
}

fn wrap(angle: f64) -> f64 {
    let w = angle.rem_euclid(2.0 * PI);
    if w >= 2.0 * PI {
        0.0
    } else {
        w
    }
}

/// Rotate a perifocal vector into the reference frame: R_z(Ω) R_x(i) R_z(ω).
fn to_reference(p: Vec3, el: &Elements) -> Vec3 {
    let (so, co) = libm::sincos(el.omega_peri);
    let (si, ci) = libm::sincos(el.inc);
    let (sn, cn) = libm::sincos(el.omega_node);
    let x1 = co * p[0] - so * p[1];
    let y1 = so * p[0] + co * p[1];
    let z1 = p[2];
    let y2 = ci * y1 - si * z1;
    let z2 = si * y1 + ci * z1;
    [cn * x1 - sn * y2, sn * x1 + cn * y2, z2]
}

/// Inverse of the node-and-inclination part: R_x(−i) R_z(−Ω).
fn to_orbit_plane(p: Vec3, inc: f64, node: f64) -> Vec3 {
    let (si, ci) = libm::sincos(inc);
    let (sn, cn) = libm::sincos(node);
    let x1 = cn * p[0] + sn * p[1];
    let y1 = -sn * p[0] + cn * p[1];
    [x1, ci * y1 + si * p[2], -si * y1 + ci * p[2]]
}

/// Cartesian state (x in AU, v in AU/yr) of `el` for gravitational parameter `mu`.
///
/// The body is put at pericentre and propagated by the universal-variable solver through
/// t = M/n, so ellipses of any eccentricity and hyperbolae share one robust path.
pub fn to_cartesian(mu: f64, el: &Elements) -> (Vec3, Vec3) {
    let q = el.a * (1.0 - el.e);
    let vq = libm::sqrt(mu * (1.0 + el.e) / q);
    let n = libm::sqrt(mu / el.a.abs().powi(3));
    let (xp, vp) = kepler::propagate(mu, [q, 0.0, 0.0], [0.0, vq, 0.0], el.mean_anomaly / n);
    (to_reference(xp, el), to_reference(vp, el))
}

/// Osculating elements of heliocentric state (`x` AU, `v` AU/yr) for parameter `mu`.
pub fn from_cartesian(mu: f64, x: Vec3, v: Vec3) -> Elements {
    let r = vec3::norm(x);
    let v2 = vec3::norm2(v);
    let h = vec3::cross(x, v);
    let hxy = libm::hypot(h[0], h[1]);
    let inc = libm::atan2(hxy, h[2]);
    // The node is undefined for planar orbits; 0 by convention.
    let node = if hxy > 1e-15 * vec3::norm(h) {
        wrap(libm::atan2(h[0], -h[1]))
    } else {
        0.0
    };
    let rv = vec3::dot(x, v);
    let evec = vec3::scale(
        vec3::sub(vec3::scale(x, v2 - mu / r), vec3::scale(v, rv)),
        1.0 / mu,
    );
    let e = vec3::norm(evec);
    let inv_a = 2.0 / r - v2 / mu;
    let a = 1.0 / inv_a;
    let xo = to_orbit_plane(x, inc, node);
    let eo = to_orbit_plane(evec, inc, node);
    let omega_peri = if e > 1e-13 {
        wrap(libm::atan2(eo[1], eo[0]))
    } else {
        0.0
    };
    let true_anom = libm::atan2(xo[1], xo[0]) - omega_peri;
    let mean_anomaly = if e < 1.0 {
        // E from (r·v, 1 − r/a) stays accurate as e → 1, unlike the tan(f/2) form.
        // Near circular, E from the true anomaly keeps ω + M consistent with the position
        // (ω itself is ill-determined); towards e → 1 the (r·v, r/a) form is the accurate one.
        let big_e = if e < 0.1 {
            let (sf, cf) = libm::sincos(true_anom);
            libm::atan2(libm::sqrt(1.0 - e * e) * sf, e + cf)
        } else {
            libm::atan2(rv / libm::sqrt(mu * a), 1.0 - r / a)
        };
        wrap(big_e - e * libm::sin(big_e))
    } else {
        let sinh_f = rv / (e * libm::sqrt(-mu * a));
        let f = libm::asinh(sinh_f);
        e * sinh_f - f
    };
    Elements {
        a,
        e,
        inc,
        omega_node: node,
        omega_peri,
        mean_anomaly,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::units::G_AU_MSUN_YR;

    fn roundtrip(el: Elements) {
        let mu = G_AU_MSUN_YR;
        let (x, v) = to_cartesian(mu, &el);
        let back = from_cartesian(mu, x, v);
        let (x2, v2) = to_cartesian(mu, &back);
        let scale = vec3::norm(x);
        let dx = vec3::norm(vec3::sub(x, x2)) / scale;
        let dv = vec3::norm(vec3::sub(v, v2)) / vec3::norm(v);
        // a from v² at pericentre of an e → 1 orbit is conditioned like 1/(1 − e).
        let tol = 1e-12 / (1.0 - el.e).abs().min(1.0);
        assert!(
            dx < tol && dv < tol,
            "{el:?} -> {back:?}: dx {dx:e} dv {dv:e}"
        );
        assert!(
            (back.a - el.a).abs() <= 1e-9 * el.a.abs(),
            "a: {} vs {}",
            back.a,
            el.a
        );
        assert!((back.e - el.e).abs() <= 1e-9, "e: {} vs {}", back.e, el.e);
        assert!(
            (back.inc - el.inc).abs() <= 1e-9,
            "inc: {} vs {}",
            back.inc,
            el.inc
        );
    }

    #[test]
    fn every_conic_round_trips() {
        for &e in &[
            0.0, 1e-12, 0.1, 0.5, 0.9, 0.999, 0.999_999, 1.000_001, 1.5, 10.0,
        ] {
            for &inc in &[0.0, 1e-9, 0.3, PI / 2.0, PI - 1e-9, PI] {
                for &m in &[0.0, 0.7, 3.0, 5.9] {
                    let a = if e < 1.0 { 1.3 } else { -1.3 };
                    // Hyperbolic mean anomalies are unbounded; keep them moderate.
                    let mean_anomaly = if e < 1.0 { m } else { m - 3.0 };
                    roundtrip(Elements {
                        a,
                        e,
                        inc,
                        omega_node: 1.1,
                        omega_peri: 2.2,
                        mean_anomaly,
                    });
                }
            }
        }
    }

    #[test]
    fn circular_equatorial_orbit_has_zero_angles() {
        let mu = G_AU_MSUN_YR;
        let el = from_cartesian(mu, [1.0, 0.0, 0.0], [0.0, mu.sqrt(), 0.0]);
        assert!((el.a - 1.0).abs() < 1e-15 && el.e < 1e-15);
        assert_eq!((el.inc, el.omega_node, el.omega_peri), (0.0, 0.0, 0.0));
        assert!(el.mean_anomaly.abs() < 1e-15);
    }
}
