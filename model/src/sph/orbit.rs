//! Impact orbit setup ([E17 §6.6.3], [E17 (6.79)–(6.105)] corrected, decision S13), SI units.
//! Impact angle θ: 0 = head-on, 90° = grazing (Ch5/7/8 convention).

use super::SphError;
use crate::vec3::*;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Input of an impact setup.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ImpactGeometry {
    /// Target mass (kg).
    pub m_tar: f64,
    /// Impactor mass (kg).
    pub m_imp: f64,
    /// Target radius (m).
    pub r_tar: f64,
    /// Impactor radius (m).
    pub r_imp: f64,
    /// v_coll / v_esc (≥ 0; < 1 is a bound pair).
    pub v_over_vesc: f64,
    /// Impact angle θ_coll (degrees, 0 ≤ θ < 90).
    pub angle_deg: f64,
    /// Start separation in units of r_coll (6.83, s ∈ [1, 20]).
    pub separation: f64,
}

/// Initial relative and barycentric states.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ImpactStart {
    /// Impactor position relative to the target (m), in the x–y plane.
    pub r0: [f64; 3],
    /// Impactor velocity relative to the target (m s⁻¹).
    pub v0: [f64; 3],
    /// Target barycentric position (m).
    pub r_tar: [f64; 3],
    /// Target barycentric velocity (m s⁻¹).
    pub v_tar: [f64; 3],
    /// Impactor barycentric position (m).
    pub r_imp: [f64; 3],
    /// Impactor barycentric velocity (m s⁻¹).
    pub v_imp: [f64; 3],
    /// Start time relative to first contact (s, negative).
    pub t0: f64,
    /// Mutual escape velocity at contact (m s⁻¹).
    pub v_esc: f64,
    /// Contact distance r_coll (m).
    pub r_coll: f64,
}

/// Time since periapsis at true anomaly f for a conic with semi-latus rectum p
/// and eccentricity e (corrected 6.102), gravitational parameter mu.
pub fn time_since_periapsis(f: f64, p: f64, e: f64, mu: f64) -> f64 {
    let t2 = libm::tan(0.5 * f);
    if (e - 1.0).abs() < 1e-12 {
        0.5 * libm::sqrt(p * p * p / mu) * (t2 + t2 * t2 * t2 / 3.0)
    } else if e > 1.0 {
        let a = p / (e * e - 1.0);
        let s = libm::sqrt(e * e - 1.0);
        let big_f = libm::log((s + (e - 1.0) * t2) / (s - (e - 1.0) * t2));
        libm::sqrt(a * a * a / mu) * (e * s * libm::sin(f) / (1.0 + e * libm::cos(f)) - big_f)
    } else {
        let a = p / (1.0 - e * e);
        let s = libm::sqrt(1.0 - e * e);
        let big_e = 2.0 * libm::atan(libm::sqrt((1.0 - e) / (1.0 + e)) * t2);
        libm::sqrt(a * a * a / mu) * (big_e - e * s * libm::sin(f) / (1.0 + e * libm::cos(f)))
    }
}

/// Radial (head-on) time from r = 0 to r on an orbit of energy eps (6.105);
/// bound orbits by quadrature of dr/v.
fn radial_time(r: f64, eps: f64, mu: f64) -> f64 {
    if eps > 1e-14 * mu / r {
        let vinf = libm::sqrt(2.0 * eps);
        let v = libm::sqrt(2.0 * (eps + mu / r));
        r * v / (vinf * vinf)
            - mu / (vinf * vinf * vinf)
                * libm::log(2.0 * vinf * r * v + 2.0 * vinf * vinf * r + 2.0 * mu)
            + mu / (vinf * vinf * vinf) * libm::log(2.0 * mu)
    } else if eps.abs() <= 1e-14 * mu / r {
        libm::sqrt(2.0 * r * r * r / mu) / 3.0
    } else {
        // Substitute r = s² to remove the 1/√ singularity at 0; Simpson.
        let n = 4000;
        let smax = libm::sqrt(r);
        let g = |s: f64| {
            if s == 0.0 {
                0.0
            } else {
                2.0 * s / libm::sqrt(2.0 * (eps + mu / (s * s)))
            }
        };
        let ds = smax / n as f64;
        let mut acc = g(0.0) + g(smax);
        for k in 1..n {
            acc += if k % 2 == 1 { 4.0 } else { 2.0 } * g(k as f64 * ds);
        }
        acc * ds / 3.0
    }
}

impl ImpactGeometry {
    /// Validate ranges; errors name the field.
    pub fn validate(&self) -> Result<(), SphError> {
        for (f, v) in [
            ("m_tar", self.m_tar),
            ("m_imp", self.m_imp),
            ("r_tar", self.r_tar),
            ("r_imp", self.r_imp),
        ] {
            if !(v > 0.0 && v.is_finite()) {
                return Err(SphError::invalid(f, v, "finite > 0"));
            }
        }
        if !(self.v_over_vesc >= 0.0 && self.v_over_vesc <= 100.0) {
            return Err(SphError::invalid(
                "v_over_vesc",
                self.v_over_vesc,
                "0 <= v/v_esc <= 100",
            ));
        }
        if !(self.angle_deg >= 0.0 && self.angle_deg < 90.0) {
            return Err(SphError::invalid(
                "angle_deg",
                self.angle_deg,
                "0 <= angle < 90",
            ));
        }
        if !(self.separation >= 1.0 && self.separation <= 20.0) {
            return Err(SphError::invalid(
                "separation",
                self.separation,
                "1 <= s <= 20 (units of r_coll)",
            ));
        }
        Ok(())
    }

    /// Initial conditions ([E17 (6.79)–(6.105)] with the errata of decision S13 applied), G in SI.
    pub fn start(&self, g: f64) -> Result<ImpactStart, SphError> {
        self.validate()?;
        let mtot = self.m_tar + self.m_imp;
        let mu = g * mtot;
        let r_coll = self.r_tar + self.r_imp;
        let v_esc = libm::sqrt(2.0 * mu / r_coll);
        let v_coll = self.v_over_vesc * v_esc;
        let eps = 0.5 * v_coll * v_coll - mu / r_coll;
        let r0 = self.separation * r_coll;
        let v0sq = 2.0 * (eps + mu / r0);
        if v0sq.is_nan() || v0sq <= 0.0 {
            return Err(SphError::invalid(
                "separation",
                self.separation,
                "start distance reachable on the bound orbit",
            ));
        }
        let v0 = libm::sqrt(v0sq);
        let theta = self.angle_deg * PI / 180.0;
        let h = v_coll * r_coll * libm::sin(theta);
        let (rv, vv, t0) = if h <= 1e-12 * v_coll * r_coll {
            // Head-on: α = 0, γ = π.
            let t0 = radial_time(r_coll, eps, mu) - radial_time(r0, eps, mu);
            ([r0, 0.0, 0.0], [-v0, 0.0, 0.0], t0)
        } else {
            let p = h * h / mu;
            let e = libm::sqrt((1.0 + 2.0 * p * eps / mu).max(0.0));
            if e < 1.0 && r0 > p / (1.0 - e) {
                return Err(SphError::invalid(
                    "separation",
                    self.separation,
                    "below apoapsis of the bound orbit",
                ));
            }
            let fr = |r: f64| libm::acos(((p / r - 1.0) / e).clamp(-1.0, 1.0));
            // Incoming branch: negative true anomalies.
            let f0 = -fr(r0);
            let fc = -fr(r_coll);
            let cos_b0 = (h / (r0 * v0)).clamp(-1.0, 1.0);
            let beta0 = libm::acos(cos_b0);
            // Position from the true anomaly; velocity from the flight-path angle
            // (inbound: radial component negative).
            let rv = [r0 * libm::cos(f0), r0 * libm::sin(f0), 0.0];
            let rhat = scale(rv, 1.0 / r0);
            let that = [-rhat[1], rhat[0], 0.0];
            let vv = add(
                scale(rhat, -v0 * libm::sin(beta0)),
                scale(that, v0 * cos_b0),
            );
            let t0 = time_since_periapsis(fc, p, e, mu) - time_since_periapsis(f0, p, e, mu);
            (rv, vv, -t0.abs())
        };
        let (ft, fi) = (self.m_imp / mtot, self.m_tar / mtot);
        Ok(ImpactStart {
            r0: rv,
            v0: vv,
            r_tar: scale(rv, -ft),
            v_tar: scale(vv, -ft),
            r_imp: scale(rv, fi),
            v_imp: scale(vv, fi),
            t0: -t0.abs(),
            v_esc,
            r_coll,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Integrate the two-body problem from the start to contact (RK4) and
    /// check speed, angle and flight time against the inputs.
    fn check(geo: ImpactGeometry) {
        let g = crate::units::G_SI;
        let s = geo.start(g).unwrap();
        let mu = g * (geo.m_tar + geo.m_imp);
        // COM and momentum at the origin (corrected 6.98–6.101).
        let com = add(scale(s.r_tar, geo.m_tar), scale(s.r_imp, geo.m_imp));
        let mom = add(scale(s.v_tar, geo.m_tar), scale(s.v_imp, geo.m_imp));
        assert!(
            norm(com) < 1e-9 * norm(s.r0) * geo.m_tar && norm(mom) < 1e-9 * norm(s.v0) * geo.m_tar
        );
        let acc = |x: [f64; 3]| scale(x, -mu / norm(x).powi(3));
        let (mut x, mut v, mut t) = (s.r0, s.v0, 0.0);
        let dt = -s.t0 / 200_000.0;
        while norm(x) > s.r_coll {
            let k1v = acc(x);
            let k1x = v;
            let k2v = acc(axpy(x, 0.5 * dt, k1x));
            let k2x = axpy(v, 0.5 * dt, k1v);
            let k3v = acc(axpy(x, 0.5 * dt, k2x));
            let k3x = axpy(v, 0.5 * dt, k2v);
            let k4v = acc(axpy(x, dt, k3x));
            let k4x = axpy(v, dt, k3v);
            x = axpy(
                x,
                dt / 6.0,
                add(add(k1x, scale(k2x, 2.0)), add(scale(k3x, 2.0), k4x)),
            );
            v = axpy(
                v,
                dt / 6.0,
                add(add(k1v, scale(k2v, 2.0)), add(scale(k3v, 2.0), k4v)),
            );
            t += dt;
            assert!(t < -3.0 * s.t0, "no contact");
        }
        let vc = norm(v);
        assert!(
            (vc / s.v_esc - geo.v_over_vesc).abs() < 1e-4,
            "v {vc} vs {}",
            geo.v_over_vesc * s.v_esc
        );
        let sin_t = norm(cross(x, v)) / (norm(x) * vc);
        assert!(
            (sin_t - (geo.angle_deg * PI / 180.0).sin()).abs() < 1e-4,
            "sin θ {sin_t}"
        );
        assert!((t / -s.t0 - 1.0).abs() < 2e-3, "flight {t} vs {}", -s.t0);
    }

    #[test]
    fn orbit_setup_reaches_contact_with_requested_state() {
        let base = ImpactGeometry {
            m_tar: 5.97e24,
            m_imp: 6.4e23,
            r_tar: 6.4e6,
            r_imp: 3.4e6,
            v_over_vesc: 1.0,
            angle_deg: 45.0,
            separation: 3.0,
        };
        check(base);
        check(ImpactGeometry {
            v_over_vesc: 1.5,
            angle_deg: 30.0,
            ..base
        });
        check(ImpactGeometry {
            v_over_vesc: 0.9,
            angle_deg: 60.0,
            separation: 2.0,
            ..base
        });
        check(ImpactGeometry {
            v_over_vesc: 1.2,
            angle_deg: 0.0,
            ..base
        });
        check(ImpactGeometry {
            v_over_vesc: 0.95,
            angle_deg: 0.0,
            separation: 2.0,
            ..base
        });
        let e = ImpactGeometry {
            angle_deg: 95.0,
            ..base
        }
        .start(1.0)
        .unwrap_err()
        .to_string();
        assert!(e.contains("angle_deg"), "{e}");
    }

    #[test]
    fn corrected_kepler_times_match_quadrature() {
        let mu: f64 = 1.0;
        for (p, e) in [
            (1.0f64, 0.3f64),
            (1.0, 0.8),
            (2.0, 1.5),
            (1.0, 3.0),
            (1.0, 1.0),
        ] {
            let f1 = 1.0;
            let n = 20000;
            let h = (mu * p).sqrt();
            let mut q = 0.0;
            for k in 0..n {
                let f = (k as f64 + 0.5) * f1 / n as f64;
                let r = p / (1.0 + e * f.cos());
                q += r * r / h * f1 / n as f64;
            }
            let t = time_since_periapsis(f1, p, e, mu);
            assert!((t - q).abs() < 1e-7 * q, "p={p} e={e}: {t} vs {q}");
        }
    }
}
