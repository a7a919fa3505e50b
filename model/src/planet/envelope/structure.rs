//! Structure equations (2.18)–(2.20) at constant luminosity (∇ = min(∇_rad, ∇_ad)), integrated inward in ln r with
//! an embedded Dormand–Prince 5(4) pair (adaptive, error-controlled).
//!
//! State along the integration (cgs):
//! `q` = envelope mass outside r (g), `ln p`, `ln T`, and two quadratures that ride along so
//! that the energies come out to integrator accuracy instead of a coarse shell sum:
//! `e_int` = ∫ u dm (erg) and `w` = ∫ G m / r dm (erg), both over the mass outside r.
//! Integrating q (not m) keeps the envelope mass accurate when it is 1e-20 of the core mass.

use super::eos::EnvelopeEos;
use super::opacity::Opacity;
use crate::units::{G_CGS, SIGMA_SB_CGS};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// One recorded point of a solved envelope (an accepted integrator step), cgs.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Shell {
    /// Radius, cm.
    pub r: f64,
    /// Enclosed mass (core included), g.
    pub m: f64,
    /// Pressure, dyn cm⁻².
    pub p: f64,
    /// Temperature, K.
    pub t: f64,
    /// Whether the Schwarzschild criterion picked the adiabatic gradient here.
    pub convective: bool,
}

/// Why an integration stopped before the core radius without a result.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum IntegrationFailure {
    /// More than the allowed number of steps.
    StepLimit,
    /// The step size fell below 1e-14 of the ln r range.
    StepUnderflow,
}

/// Fixed per-solve coefficients of the right-hand side.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Rhs {
    /// Total mass at the outer radius, g.
    pub m_t: f64,
    /// 3 L / (64 π σ G), so ∇_rad = this · κ p / (m T⁴).
    pub rad: f64,
    pub eos: EnvelopeEos,
    pub opacity: Opacity,
    pub ln_opa: f64,
}

impl Rhs {
    pub fn new(eos: EnvelopeEos, opacity: Opacity, m_t: f64, luminosity: f64) -> Self {
        Rhs {
            m_t,
            rad: 3.0 * luminosity / (64.0 * PI * SIGMA_SB_CGS * G_CGS),
            eos,
            opacity,
            ln_opa: opacity.ln_parameter(),
        }
    }

    /// Derivatives with respect to s = ln r, and whether the layer is convective.
    #[inline]
    fn eval(&self, s: f64, y: &[f64; 5]) -> ([f64; 5], bool) {
        let (q, ln_p, ln_t) = (y[0], y[1], y[2]);
        // Past mass exhaustion the caller stops; keep m positive so a trial stage stays finite.
        let m = (self.m_t - q).max(1e-30 * self.m_t);
        let st = self.eos.state(ln_p, ln_t);
        let ln_rho = st.ln_rho;
        // Four exponentials per evaluation: r, ρ, ρ/p and the radiative gradient.
        let r = libm::exp(s);
        let inv_r = 1.0 / r;
        let dm = 4.0 * PI * r * r * r * libm::exp(ln_rho);
        // dp/dr = −G m ρ / r²  ⇒  d ln p / d ln r = −G m ρ / (r p).
        let dlnp = -G_CGS * m * inv_r * libm::exp(ln_rho - ln_p);
        let ln_kap = self.opacity.ln_kappa(self.ln_opa, ln_rho, ln_t);
        let nabla_rad = self.rad * libm::exp(ln_kap + ln_p - 4.0 * ln_t) / m;
        // Schwarzschild: convective where ∇_rad > ∇_ad, and convection is efficient, so the
        // gradient is min(∇_rad, ∇_ad). The printed (2.20) "max" would force every layer to
        // be at least adiabatic (decision E1).
        let convective = nabla_rad > st.nabla_ad;
        let nabla = if convective { st.nabla_ad } else { nabla_rad };
        (
            [-dm, dlnp, nabla * dlnp, -st.u * dm, -G_CGS * m * inv_r * dm],
            convective,
        )
    }
}

/// Result of one inward integration from r_out.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Integration {
    /// Envelope mass between r_c and r_out (or r_z), g.
    pub q: f64,
    pub ln_p: f64,
    pub ln_t: f64,
    /// ∫ u dm over the envelope, erg.
    pub e_int: f64,
    /// ∫ G m / r dm over the envelope, erg.
    pub w: f64,
    /// ln of the radius where the enclosed mass reached zero before r_c, if it did.
    pub exhausted_at: Option<f64>,
    pub steps: u32,
    /// Largest embedded error estimate of the accepted steps, in units of the tolerance.
    pub max_err: f64,
}

/// Integrator settings.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Tolerance {
    pub rtol: f64,
    pub max_steps: u32,
}

// Dormand & Prince (1980) RK5(4)7M coefficients.
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const B1: f64 = 35.0 / 384.0;
const B3: f64 = 500.0 / 1113.0;
const B4: f64 = 125.0 / 192.0;
const B5: f64 = -2187.0 / 6784.0;
const B6: f64 = 11.0 / 84.0;
// Error coefficients b − b̂.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;

fn comb(y: &[f64; 5], h: f64, ks: &[(&[f64; 5], f64)]) -> [f64; 5] {
    let mut out = *y;
    for (k, a) in ks {
        for i in 0..5 {
            out[i] += h * a * k[i];
        }
    }
    out
}

/// One accepted point of an integration: [ln r, q (g), ln p, ln T, 1 if convective else 0].
/// Kept raw (no exponentials) so that every trial can record its path cheaply.
pub(crate) type Point = [f64; 5];

/// Converts a recorded path to shells (enclosed mass from the total mass `m_t`, g).
pub(crate) fn shells(path: &[Point], m_t: f64) -> Vec<Shell> {
    path.iter()
        .map(|p| Shell {
            r: libm::exp(p[0]),
            m: m_t - p[1],
            p: libm::exp(p[2]),
            t: libm::exp(p[3]),
            convective: p[4] != 0.0,
        })
        .collect()
}

/// Integrates from s_out = ln r_out (with p_out, T_out, q = 0) inward to s_c = ln r_c.
/// `refs` are the magnitudes against which the absolute parts of the mass and energy errors
/// are measured (the envelope mass guess and its energies).
///
/// With `mesh` = None the step is adaptive. With `mesh` = Some(τ), τ the fractions
/// (s_out − s)/(s_out − s_c) of the accepted points of an earlier integration (without the
/// start, ending at 1), the steps are those points mapped onto this trial's [s_c, s_out]: the
/// result is then a smooth function of the boundary values, which the shooting's root finder
/// needs (an adaptive step sequence changes discontinuously and leaves noise at ~10 rtol).
/// The embedded error is still measured; its maximum over the steps is returned, so the
/// caller can fall back to an adaptive run where the mesh does not fit. `path` is cleared and
/// receives every accepted point.
#[allow(clippy::too_many_arguments)]
pub(crate) fn integrate(
    rhs: &Rhs,
    s_out: f64,
    s_c: f64,
    ln_p_out: f64,
    ln_t_out: f64,
    refs: [f64; 3],
    tol: Tolerance,
    mesh: Option<&[f64]>,
    path: &mut Vec<Point>,
) -> Result<Integration, IntegrationFailure> {
    let span = s_out - s_c;
    let mut s = s_out;
    let mut y = [0.0, ln_p_out, ln_t_out, 0.0, 0.0];
    let (mut k1, conv0) = rhs.eval(s, &y);
    path.clear();
    let point = |s: f64, y: &[f64; 5], conv: bool| [s, y[0], y[1], y[2], f64::from(u8::from(conv))];
    path.push(point(s, &y, conv0));
    // First step: a small fraction of the range, refined by the controller.
    let mut h = -(span * 1e-3).max(1e-6 * span.max(1e-300));
    let mut steps = 0u32;
    let mut max_err = 0.0f64;
    let scale_abs = [refs[0], 0.0, 0.0, refs[1], refs[2]];
    let abs_log = 1.0; // ln p, ln T: absolute error tol · 1 (a relative error in p, T)
    while s > s_c {
        if steps >= tol.max_steps {
            return Err(IntegrationFailure::StepLimit);
        }
        let (last, s_new) = match mesh {
            Some(tau) => {
                let k = steps as usize;
                if k >= tau.len() {
                    return Err(IntegrationFailure::StepLimit);
                }
                let last = k + 1 == tau.len();
                let s_new = if last { s_c } else { s_out - tau[k] * span };
                h = s_new - s;
                (last, s_new)
            }
            None => {
                if -h < 1e-14 * span {
                    return Err(IntegrationFailure::StepUnderflow);
                }
                let last = s + h <= s_c;
                if last {
                    h = s_c - s;
                }
                (last, if last { s_c } else { s + h })
            }
        };
        let y2 = comb(&y, h, &[(&k1, A21)]);
        let (k2, _) = rhs.eval(s + C2 * h, &y2);
        let y3 = comb(&y, h, &[(&k1, A31), (&k2, A32)]);
        let (k3, _) = rhs.eval(s + C3 * h, &y3);
        let y4 = comb(&y, h, &[(&k1, A41), (&k2, A42), (&k3, A43)]);
        let (k4, _) = rhs.eval(s + C4 * h, &y4);
        let y5 = comb(&y, h, &[(&k1, A51), (&k2, A52), (&k3, A53), (&k4, A54)]);
        let (k5, _) = rhs.eval(s + C5 * h, &y5);
        let y6 = comb(
            &y,
            h,
            &[(&k1, A61), (&k2, A62), (&k3, A63), (&k4, A64), (&k5, A65)],
        );
        let (k6, _) = rhs.eval(s + h, &y6);
        let yn = comb(
            &y,
            h,
            &[(&k1, B1), (&k3, B3), (&k4, B4), (&k5, B5), (&k6, B6)],
        );
        let (k7, conv7) = rhs.eval(s_new, &yn);
        let mut err = 0.0f64;
        let mut finite = true;
        for i in 0..5 {
            let e =
                h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
            let sc = if i == 1 || i == 2 {
                tol.rtol * abs_log
            } else {
                tol.rtol * (y[i].abs().max(yn[i].abs()) + scale_abs[i])
            };
            let r = (e / sc).abs();
            finite &= r.is_finite() && yn[i].is_finite();
            err = err.max(r);
        }
        if !finite {
            if mesh.is_some() {
                // The mesh does not fit this trial: the caller integrates adaptively.
                max_err = f64::INFINITY;
                break;
            }
            h *= 0.25;
            continue;
        }
        let fac = if err == 0.0 {
            5.0
        } else {
            (0.9 * libm::pow(err, -0.2)).clamp(0.2, 5.0)
        };
        if err <= 1.0 || mesh.is_some() {
            steps += 1;
            max_err = max_err.max(err);
            // Enclosed mass ran out inside this step: locate the zero linearly in s.
            if rhs.m_t - yn[0] <= 0.0 {
                let theta = ((rhs.m_t - y[0]) / (yn[0] - y[0])).clamp(0.0, 1.0);
                let s_z = s + theta * (s_new - s);
                return Ok(Integration {
                    q: rhs.m_t,
                    ln_p: yn[1],
                    ln_t: yn[2],
                    e_int: yn[3],
                    w: yn[4],
                    exhausted_at: Some(s_z.max(s_c)),
                    steps,
                    max_err,
                });
            }
            s = s_new;
            y = yn;
            k1 = k7;
            path.push(point(s, &y, conv7));
            h *= fac;
            if last {
                break;
            }
        } else {
            h *= fac.min(1.0);
        }
    }
    Ok(Integration {
        q: y[0],
        ln_p: y[1],
        ln_t: y[2],
        e_int: y[3],
        w: y[4],
        exhausted_at: None,
        steps,
        max_err,
    })
}
