//! IAS15: 15th-order Gauss–Radau predictor–corrector with adaptive steps
//! (Everhart 1985; Rein & Spiegel 2015), step control of Pham, Rein & Spiegel (2024),
//! and compensated (Kahan) summation of positions and velocities so round-off grows as a
//! random walk (Brouwer's law).
//!
//! Positions in AU, velocities in AU/yr, time in yr; it integrates whatever accelerations
//! the [`Acceleration`] gives, including the velocity-dependent disc forces.

use super::events::{self, StepSpan, Targets};
use super::forces::{Acceleration, Forces};
use super::integrator::{Integrate, Step};
use super::landing::Start;
use super::radau::{tables, NODES};
use crate::vec3::Vec3;
use serde::{Deserialize, Serialize};

/// Default accuracy parameter, as in REBOUND.
pub const DEFAULT_EPSILON: f64 = 1e-9;
/// A step whose successor would be shorter than this fraction of it is redone.
const SAFETY: f64 = 0.25;
/// Predictor–corrector iterations are stopped once the last b₆ change is below this.
const CONVERGED: f64 = 1e-16;
const MAX_ITERATIONS: usize = 12;

/// Integrator state. Everything needed to continue bit-identically is serialised.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Ias15 {
    /// Accuracy parameter ε (dimensionless); 0 means fixed steps of `dt`.
    pub epsilon: f64,
    /// Next step to try, in yr.
    pub dt: f64,
    /// Last completed step, in yr (0 before the first).
    dt_done: f64,
    /// Power-form coefficients b_k of the acceleration polynomial, per coordinate.
    b: Vec<[f64; 7]>,
    /// The prediction of b made for the current step.
    e: Vec<[f64; 7]>,
    /// Converged minus predicted b of the last step, added to the next prediction.
    br: Vec<[f64; 7]>,
    /// Compensated-summation residuals of positions and velocities.
    csx: Vec<f64>,
    csv: Vec<f64>,
    /// Dense output of the last completed step (start state, a0, b, dt); not needed to
    /// continue, so not serialised.
    #[serde(skip)]
    last: Dense,
    #[serde(skip)]
    work: Work,
    #[serde(skip)]
    start: Start,
}

/// Scratch arrays of one step, kept to avoid allocating per step.
#[derive(Debug, Clone, Default)]
struct Work {
    xs: Vec<Vec3>,
    vs: Vec<Vec3>,
    at: Vec<Vec3>,
    g: Vec<[f64; 7]>,
}

/// The last step's polynomial, for event location inside the step.
#[derive(Debug, Clone, Default)]
pub struct Dense {
    x0: Vec<f64>,
    v0: Vec<f64>,
    a0: Vec<f64>,
    b: Vec<[f64; 7]>,
    /// Step length in yr.
    pub dt: f64,
}

impl Dense {
    /// Position of body `i` (AU) at fraction `h` ∈ [0, 1] of the step.
    pub fn position(&self, i: usize, h: f64) -> Vec3 {
        let mut out = [0.0; 3];
        for (c, o) in out.iter_mut().enumerate() {
            let q = 3 * i + c;
            *o = predict_x(self.x0[q], self.v0[q], self.a0[q], &self.b[q], h, self.dt);
        }
        out
    }
}

#[inline]
fn predict_x(x0: f64, v0: f64, a0: f64, b: &[f64; 7], h: f64, dt: f64) -> f64 {
    let inner = a0 / 2.0
        + h * (b[0] / 6.0
            + h * (b[1] / 12.0
                + h * (b[2] / 20.0
                    + h * (b[3] / 30.0
                        + h * (b[4] / 42.0 + h * (b[5] / 56.0 + h * b[6] / 72.0))))));
    let hd = h * dt;
    x0 + hd * (v0 + hd * inner)
}

#[inline]
fn predict_v(v0: f64, a0: f64, b: &[f64; 7], h: f64, dt: f64) -> f64 {
    let inner = a0
        + h * (b[0] / 2.0
            + h * (b[1] / 3.0
                + h * (b[2] / 4.0
                    + h * (b[3] / 5.0 + h * (b[4] / 6.0 + h * (b[5] / 7.0 + h * b[6] / 8.0))))));
    v0 + h * dt * inner
}

/// Kahan-add `add` to `x`, carrying the residual in `cs`.
#[inline]
pub(crate) fn add_compensated(x: &mut f64, cs: &mut f64, add: f64) {
    let y = add - *cs;
    let t = *x + y;
    *cs = (t - *x) - y;
    *x = t;
}

fn flatten(v: &[Vec3], out: &mut Vec<f64>) {
    out.clear();
    out.extend(v.iter().flatten());
}

impl Ias15 {
    /// A fresh integrator for `n` bodies with accuracy `epsilon` and first trial step `dt` (yr).
    pub fn new(n: usize, epsilon: f64, dt: f64) -> Self {
        Ias15 {
            epsilon,
            dt,
            dt_done: 0.0,
            b: vec![[0.0; 7]; 3 * n],
            e: vec![[0.0; 7]; 3 * n],
            br: vec![[0.0; 7]; 3 * n],
            csx: vec![0.0; 3 * n],
            csv: vec![0.0; 3 * n],
            last: Dense::default(),
            work: Work::default(),
            start: Start::default(),
        }
    }

    /// Dense output of the last completed step.
    pub fn dense(&self) -> &Dense {
        &self.last
    }

    /// Take one adaptive step of at most `dt_max` (yr), updating `x` (AU) and `v` (AU/yr)
    /// in place. Returns the step taken, in yr.
    pub fn adaptive_step(
        &mut self,
        forces: &impl Acceleration,
        x: &mut [Vec3],
        v: &mut [Vec3],
        dt_max: f64,
    ) -> f64 {
        self.advance(forces, x, v, dt_max, true)
    }

    /// Take exactly one step of `dt` (yr) without step-size control, from a fresh predictor.
    /// Used to land on an event time inside a step.
    pub fn step_exact(
        &mut self,
        forces: &impl Acceleration,
        x: &mut [Vec3],
        v: &mut [Vec3],
        dt: f64,
    ) {
        let keep = self.dt;
        self.reset(x.len());
        self.advance(forces, x, v, dt, false);
        self.dt = keep;
    }

    fn advance(
        &mut self,
        forces: &impl Acceleration,
        x: &mut [Vec3],
        v: &mut [Vec3],
        dt_max: f64,
        adaptive: bool,
    ) -> f64 {
        let n = x.len();
        let n3 = 3 * n;
        let t = tables();
        // Reuse the buffers of the previous step: no allocation per step.
        let Dense {
            mut x0,
            mut v0,
            mut a0,
            b: mut last_b,
            ..
        } = std::mem::take(&mut self.last);
        let Work {
            mut xs,
            mut vs,
            mut at,
            mut g,
        } = std::mem::take(&mut self.work);
        flatten(x, &mut x0);
        flatten(v, &mut v0);
        xs.resize(n, [0.0; 3]);
        vs.resize(n, [0.0; 3]);
        at.resize(n, [0.0; 3]);
        g.resize(n3, [0.0; 7]);
        forces.eval(x, v, &mut at);
        flatten(&at, &mut a0);
        loop {
            let dt = if adaptive {
                self.dt.min(dt_max)
            } else {
                dt_max
            };
            for q in 0..n3 {
                for k in 0..7 {
                    g[q][k] = (k..7).map(|m| t.d[k][m] * self.b[q][m]).sum();
                }
            }
            let mut last_error = f64::INFINITY;
            for iteration in 0..MAX_ITERATIONS {
                let mut max_db6: f64 = 0.0;
                let mut max_a: f64 = 0.0;
                for s in 1..8 {
                    let h = NODES[s];
                    for i in 0..n {
                        for c in 0..3 {
                            let q = 3 * i + c;
                            xs[i][c] = predict_x(x0[q], v0[q], a0[q], &self.b[q], h, dt);
                            if forces.velocity_dependent() {
                                vs[i][c] = predict_v(v0[q], a0[q], &self.b[q], h, dt);
                            }
                        }
                    }
                    forces.eval(&xs, &vs, &mut at);
                    // Newton divided difference of substep s updates g_{s−1}; b follows.
                    let k = s - 1;
                    let inv = &t.inv_diff[s];
                    for i in 0..n {
                        for c in 0..3 {
                            let q = 3 * i + c;
                            let mut gk = (at[i][c] - a0[q]) * inv[0];
                            for m in 0..k {
                                gk = (gk - g[q][m]) * inv[m + 1];
                            }
                            let dg = gk - g[q][k];
                            g[q][k] = gk;
                            for (j, bj) in self.b[q].iter_mut().enumerate().take(k + 1) {
                                *bj += t.c[j][k] * dg;
                            }
                            if s == 7 {
                                max_db6 = max_db6.max((t.c[6][6] * dg).abs());
                                max_a = max_a.max(at[i][c].abs());
                            }
                        }
                    }
                }
                let error = if max_a > 0.0 { max_db6 / max_a } else { 0.0 };
                if error < CONVERGED || (iteration > 2 && error > last_error) {
                    break;
                }
                last_error = error;
            }
            let dt_new = if adaptive && self.epsilon > 0.0 {
                self.next_dt(&a0, dt)
            } else {
                dt
            };
            if adaptive && dt_new.abs() < SAFETY * dt.abs() {
                // Too long a step for the dynamics: redo it shorter, from a rescaled predictor.
                let q = dt_new / dt;
                for bq in self.b.iter_mut().chain(self.e.iter_mut()) {
                    let mut f = q;
                    for bk in bq.iter_mut() {
                        *bk *= f;
                        f *= q;
                    }
                }
                self.dt = dt_new;
                continue;
            }
            // Accept: advance with compensated summation.
            for i in 0..n {
                for c in 0..3 {
                    let q = 3 * i + c;
                    let b = &self.b[q];
                    let dx = dt * v0[q]
                        + dt * dt
                            * (a0[q] / 2.0
                                + b[0] / 6.0
                                + b[1] / 12.0
                                + b[2] / 20.0
                                + b[3] / 30.0
                                + b[4] / 42.0
                                + b[5] / 56.0
                                + b[6] / 72.0);
                    let dv = dt
                        * (a0[q]
                            + b[0] / 2.0
                            + b[1] / 3.0
                            + b[2] / 4.0
                            + b[3] / 5.0
                            + b[4] / 6.0
                            + b[5] / 7.0
                            + b[6] / 8.0);
                    add_compensated(&mut x[i][c], &mut self.csx[q], dx);
                    add_compensated(&mut v[i][c], &mut self.csv[q], dv);
                }
            }
            last_b.clone_from(&self.b);
            self.last = Dense {
                x0,
                v0,
                a0,
                b: last_b,
                dt,
            };
            self.work = Work { xs, vs, at, g };
            self.dt_done = dt;
            let growth = if dt_new.abs() > dt.abs() / SAFETY {
                dt / SAFETY
            } else {
                dt_new
            };
            if adaptive {
                self.dt = growth;
            }
            self.predict_next(self.dt / dt);
            return dt;
        }
    }

    /// PRS24: the shortest of the per-body time scales sqrt(2 y2 / (y3 + sqrt(y2 y4))) from
    /// acceleration, jerk and snap at the step end, times (7! ε)^(1/7).
    fn next_dt(&self, a0: &[f64], dt: f64) -> f64 {
        let n = a0.len() / 3;
        let mut min_tau2 = f64::INFINITY;
        for i in 0..n {
            let (mut y2, mut y3, mut y4) = (0.0, 0.0, 0.0);
            for c in 0..3 {
                let q = 3 * i + c;
                let b = &self.b[q];
                let a1 = a0[q] + b[0] + b[1] + b[2] + b[3] + b[4] + b[5] + b[6];
                let j1 = b[0]
                    + 2.0 * b[1]
                    + 3.0 * b[2]
                    + 4.0 * b[3]
                    + 5.0 * b[4]
                    + 6.0 * b[5]
                    + 7.0 * b[6];
                let s1 =
                    2.0 * b[1] + 6.0 * b[2] + 12.0 * b[3] + 20.0 * b[4] + 30.0 * b[5] + 42.0 * b[6];
                y2 += a1 * a1;
                y3 += j1 * j1;
                y4 += s1 * s1;
            }
            let denom = y3 + libm::sqrt(y2 * y4);
            if denom > 0.0 && y2 > 0.0 {
                min_tau2 = min_tau2.min(2.0 * y2 / denom);
            }
        }
        if !min_tau2.is_finite() {
            // No body accelerates: the dynamics set no time scale; grow the step.
            return dt / SAFETY;
        }
        libm::sqrt(min_tau2) * dt.abs() * libm::pow(5040.0 * self.epsilon, 1.0 / 7.0)
    }

    /// Re-expand the converged polynomial about the next step start for ratio q = dt'/dt.
    fn predict_next(&mut self, q: f64) {
        const BINOM: [[f64; 7]; 7] = [
            [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0],
            [0.0, 1.0, 3.0, 6.0, 10.0, 15.0, 21.0],
            [0.0, 0.0, 1.0, 4.0, 10.0, 20.0, 35.0],
            [0.0, 0.0, 0.0, 1.0, 5.0, 15.0, 35.0],
            [0.0, 0.0, 0.0, 0.0, 1.0, 6.0, 21.0],
            [0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 7.0],
            [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0],
        ];
        let first = self.e.iter().all(|e| e.iter().all(|&x| x == 0.0))
            && self.br.iter().all(|e| e.iter().all(|&x| x == 0.0));
        for qi in 0..self.b.len() {
            let b = self.b[qi];
            let mut next = [0.0; 7];
            let mut f = q;
            for k in 0..7 {
                next[k] = f * (k..7).map(|m| BINOM[k][m] * b[m]).sum::<f64>();
                f *= q;
            }
            if !first {
                for k in 0..7 {
                    self.br[qi][k] = b[k] - self.e[qi][k];
                }
            }
            self.e[qi] = next;
            for k in 0..7 {
                self.b[qi][k] = next[k] + self.br[qi][k];
            }
        }
    }
}

impl Integrate for Ias15 {
    fn step(
        &mut self,
        forces: &Forces,
        targets: &Targets<'_>,
        x: &mut [Vec3],
        v: &mut [Vec3],
        dt_max: f64,
    ) -> Step {
        let mut start = std::mem::take(&mut self.start);
        start.record(x, v);
        let dt = self.adaptive_step(forces, x, v, dt_max);
        let span = StepSpan {
            x0: &start.x0,
            v0: &start.v0,
            x1: x,
            v1: v,
            dt,
            path: self.dense(),
        };
        let found = events::find_first(&span, targets);
        let taken = start.land_on(found, dt, targets, x, v, |x, v, tau| {
            self.step_exact(forces, x, v, tau)
        });
        self.start = start;
        taken
    }

    fn dt(&self) -> f64 {
        self.dt
    }

    fn set_dt(&mut self, dt: f64) {
        self.dt = dt;
    }

    /// Forgets the predictor history.
    fn reset(&mut self, n: usize) {
        *self = Ias15::new(n, self.epsilon, self.dt);
    }
}
