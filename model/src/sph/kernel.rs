//! Smoothing kernels in 3-D, both with compact support 2h (so the neighbour
//! criterion r < 2h is the same for either), and the spline-softened gravity.
//!
//! Units: r and h in any length unit L; W in L⁻³, ∇W in L⁻⁴.

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Kernel choice. The cubic spline is the thesis' kernel [E17 (6.17)];
/// Wendland C2 (Wendland 1995; Dehnen & Aly 2012) has no pairing instability.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Kernel {
    /// M4 cubic spline (Monaghan & Lattanzio 1985), support 2h.
    #[default]
    CubicSpline,
    /// Wendland C2 in 3-D with support radius H = 2h.
    WendlandC2,
}

impl Kernel {
    /// Kernel value W(r, h) in L⁻³.
    #[inline]
    pub fn w(self, r: f64, h: f64) -> f64 {
        let q = r / h;
        let h3 = h * h * h;
        match self {
            Kernel::CubicSpline => {
                let s = if q < 1.0 {
                    1.0 - 1.5 * q * q + 0.75 * q * q * q
                } else if q < 2.0 {
                    let t = 2.0 - q;
                    0.25 * t * t * t
                } else {
                    0.0
                };
                s / (PI * h3)
            }
            Kernel::WendlandC2 => {
                if q < 2.0 {
                    let t = 1.0 - 0.5 * q;
                    let t2 = t * t;
                    21.0 / (16.0 * PI * h3) * t2 * t2 * (1.0 + 2.0 * q)
                } else {
                    0.0
                }
            }
        }
    }

    /// Radial derivative dW/dr (L⁻⁴); ∇W = (r⃗/r)·dW/dr.
    #[inline]
    pub fn dw_dr(self, r: f64, h: f64) -> f64 {
        let q = r / h;
        let h4 = h * h * h * h;
        match self {
            Kernel::CubicSpline => {
                let s = if q < 1.0 {
                    -3.0 * q + 2.25 * q * q
                } else if q < 2.0 {
                    let t = 2.0 - q;
                    -0.75 * t * t
                } else {
                    0.0
                };
                s / (PI * h4)
            }
            Kernel::WendlandC2 => {
                if q < 2.0 {
                    // d/dq[(1-q/2)^4 (1+2q)] = -5 q (1-q/2)^3
                    let t = 1.0 - 0.5 * q;
                    -21.0 / (16.0 * PI * h4) * 5.0 * q * t * t * t
                } else {
                    0.0
                }
            }
        }
    }

    /// dW/dh at fixed r (L⁻⁴), used for the Balsara/h diagnostics and tests.
    #[inline]
    pub fn dw_dh(self, r: f64, h: f64) -> f64 {
        // W = h⁻³ f(r/h) ⇒ ∂W/∂h = -(3W + r dW/dr)/h.
        -(3.0 * self.w(r, h) + r * self.dw_dr(r, h)) / h
    }
}

/// Factor g such that the softened acceleration of a unit-G point mass m is
/// a = -m·g·r⃗, for the M4-spline mass distribution of smoothing length h
/// (Hernquist & Katz 1989, eq. A2). Units: L⁻³. Newtonian (1/r³) beyond 2h.
#[inline]
pub fn grav_force_factor(r: f64, h: f64) -> f64 {
    let q = r / h;
    if q >= 2.0 {
        return 1.0 / (r * r * r);
    }
    let h3 = h * h * h;
    if q < 1.0 {
        // dφ/dr / r  with  dφ/dr = (1/h²)(4/3 q − 6/5 q³ + 1/2 q⁴)
        (4.0 / 3.0 - 1.2 * q * q + 0.5 * q * q * q) / h3
    } else {
        let q2 = q * q;
        let q3 = q2 * q;
        (8.0 / 3.0 - 3.0 * q + 1.2 * q2 - q3 / 6.0 - 1.0 / (15.0 * q3)) / h3
    }
}

/// Softened potential per unit G·m (L⁻¹) for the same M4 distribution: φ = -m·p.
#[inline]
pub fn grav_potential(r: f64, h: f64) -> f64 {
    let q = r / h;
    if q >= 2.0 {
        return 1.0 / r;
    }
    let q2 = q * q;
    let q4 = q2 * q2;
    let q5 = q4 * q;
    if q < 1.0 {
        -(2.0 / 3.0 * q2 - 0.3 * q4 + 0.1 * q5 - 1.4) / h
    } else {
        -(4.0 / 3.0 * q2 - q2 * q + 0.3 * q4 - q5 / 30.0 - 1.6 + 1.0 / (15.0 * q)) / h
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn radial_integral(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
        // Composite Simpson.
        let dx = (b - a) / n as f64;
        let mut s = f(a) + f(b);
        for i in 1..n {
            let x = a + i as f64 * dx;
            s += if i % 2 == 1 { 4.0 } else { 2.0 } * f(x);
        }
        s * dx / 3.0
    }

    #[test]
    fn kernels_are_normalised() {
        for k in [Kernel::CubicSpline, Kernel::WendlandC2] {
            for h in [0.3, 1.0, 7.0] {
                let i = radial_integral(|r| 4.0 * PI * r * r * k.w(r, h), 0.0, 2.0 * h, 20_000);
                assert!((i - 1.0).abs() < 1e-10, "{k:?} h={h}: ∫W = {i}");
            }
        }
    }

    #[test]
    fn gradient_matches_finite_difference() {
        for k in [Kernel::CubicSpline, Kernel::WendlandC2] {
            let h = 0.8;
            for i in 1..40 {
                let r = i as f64 * 0.04;
                let e = 1e-6;
                let fd = (k.w(r + e, h) - k.w(r - e, h)) / (2.0 * e);
                assert!((fd - k.dw_dr(r, h)).abs() < 1e-7, "{k:?} r={r}");
                let fdh = (k.w(r, h + e) - k.w(r, h - e)) / (2.0 * e);
                assert!((fdh - k.dw_dh(r, h)).abs() < 1e-7, "{k:?} r={r} dh");
            }
        }
    }

    #[test]
    fn softened_gravity_is_the_enclosed_kernel_mass() {
        // Newton's shell theorem: g(r)·r = M(<r)/r² with M(<r) = ∫ 4πr²W.
        let h = 0.5;
        for i in 1..60 {
            let r = i as f64 * 0.02;
            let m = radial_integral(
                |s| 4.0 * PI * s * s * Kernel::CubicSpline.w(s, h),
                0.0,
                r,
                4000,
            );
            let g = grav_force_factor(r, h) * r;
            assert!(
                (g - m / (r * r)).abs() < 1e-9 * (1.0 + g),
                "r={r}: {g} vs {}",
                m / (r * r)
            );
            // The force magnitude is dφ/dr with φ = -p.
            let e = 1e-6;
            let dphi = -(grav_potential(r + e, h) - grav_potential(r - e, h)) / (2.0 * e);
            assert!((dphi - g).abs() < 1e-6, "r={r}");
        }
        assert!((grav_potential(2.0 * h, h) - 1.0 / (2.0 * h)).abs() < 1e-12);
    }
}
