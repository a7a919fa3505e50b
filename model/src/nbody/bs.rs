//! Bulirsch–Stoer: Gragg's modified midpoint rule with polynomial extrapolation in h² and
//! adaptive step and order (Hairer, Nørsett & Wanner, *Solving ODEs I*, §II.9). The thesis'
//! own N-body method, kept as the baseline of every comparison.
//! Time in yr; positions AU; velocities AU/yr.

use super::events::Targets;
use super::forces::{Acceleration, Forces};
use super::ias15::add_compensated;
use super::integrator::{Integrate, Step};
use super::landing::{hermite_event, Start};
use crate::vec3::{self, Vec3};
use serde::{Deserialize, Serialize};

/// Default relative accuracy per step.
pub const DEFAULT_EPSILON: f64 = 1e-14;
/// Substep sequence n_k = 2, 4, 6, … (Deuflhard).
const KMAX: usize = 9;
fn substeps(k: usize) -> usize {
    2 * (k + 1)
}

/// Integrator state: the next step and the extrapolation column to aim for.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Bs {
    /// Relative accuracy per step (dimensionless).
    pub epsilon: f64,
    /// Next step to try, yr.
    pub dt: f64,
    /// Compensated-summation residuals of positions and velocities.
    #[serde(default)]
    csx: Vec<f64>,
    #[serde(default)]
    csv: Vec<f64>,
    #[serde(skip)]
    start: Start,
}

type State = (Vec<Vec3>, Vec<Vec3>);

impl Bs {
    /// A Bulirsch–Stoer integrator with accuracy `epsilon` and first trial step `dt` (yr).
    pub fn new(epsilon: f64, dt: f64) -> Self {
        Bs {
            epsilon,
            dt,
            csx: Vec::new(),
            csv: Vec::new(),
            start: Start::default(),
        }
    }

    /// One modified-midpoint sweep over `h` with `n` substeps, in increment form: it returns
    /// (Δx, Δv) from the step start, so extrapolation works on small numbers and the final
    /// addition can be compensated.
    fn midpoint(
        f: &impl Acceleration,
        x0: &[Vec3],
        v0: &[Vec3],
        a0: &[Vec3],
        h: f64,
        n: usize,
    ) -> State {
        let hs = h / n as f64;
        let nb = x0.len();
        let mut a = vec![[0.0; 3]; nb];
        let mut xs = vec![[0.0; 3]; nb];
        let mut vs = vec![[0.0; 3]; nb];
        let mut dxp = vec![[0.0; 3]; nb];
        let mut dvp = vec![[0.0; 3]; nb];
        let mut dxc: Vec<Vec3> = (0..nb).map(|i| vec3::scale(v0[i], hs)).collect();
        let mut dvc: Vec<Vec3> = (0..nb).map(|i| vec3::scale(a0[i], hs)).collect();
        let mut eval = |dx: &[Vec3], dv: &[Vec3], a: &mut [Vec3]| {
            for i in 0..nb {
                xs[i] = vec3::add(x0[i], dx[i]);
                vs[i] = vec3::add(v0[i], dv[i]);
            }
            f.eval(&xs, &vs, a);
        };
        for _ in 1..n {
            eval(&dxc, &dvc, &mut a);
            for i in 0..nb {
                let xn = vec3::axpy(dxp[i], 2.0 * hs, vec3::add(v0[i], dvc[i]));
                let vn = vec3::axpy(dvp[i], 2.0 * hs, a[i]);
                dxp[i] = dxc[i];
                dvp[i] = dvc[i];
                dxc[i] = xn;
                dvc[i] = vn;
            }
        }
        eval(&dxc, &dvc, &mut a);
        let dx = (0..nb)
            .map(|i| {
                vec3::scale(
                    vec3::add(
                        vec3::add(dxc[i], dxp[i]),
                        vec3::scale(vec3::add(v0[i], dvc[i]), hs),
                    ),
                    0.5,
                )
            })
            .collect();
        let dv = (0..nb)
            .map(|i| {
                vec3::scale(
                    vec3::add(vec3::add(dvc[i], dvp[i]), vec3::scale(a[i], hs)),
                    0.5,
                )
            })
            .collect();
        (dx, dv)
    }

    /// Scaled error between two extrapolated increments: per body, relative to |x| and |v|
    /// at the step start.
    fn error(&self, x0: &[Vec3], v0: &[Vec3], a: &State, b: &State) -> f64 {
        let mut err: f64 = 0.0;
        for i in 0..a.0.len() {
            let sx = self.epsilon * vec3::norm(x0[i]).max(f64::MIN_POSITIVE);
            let sv = self.epsilon
                * vec3::norm(v0[i])
                    .max(vec3::norm(vec3::add(v0[i], a.1[i])))
                    .max(f64::MIN_POSITIVE);
            err = err.max(vec3::norm(vec3::sub(a.0[i], b.0[i])) / sx);
            err = err.max(vec3::norm(vec3::sub(a.1[i], b.1[i])) / sv);
        }
        err
    }

    /// One adaptive step of at most `dt_max` (yr), with `x`, `v` updated in place. Returns
    /// the step taken, in yr.
    pub fn adaptive_step(
        &mut self,
        f: &impl Acceleration,
        x: &mut [Vec3],
        v: &mut [Vec3],
        dt_max: f64,
    ) -> f64 {
        self.adaptive(f, x, v, dt_max)
    }

    /// Lands exactly on `dt` (yr) with as many adaptive steps as its accuracy needs, keeping
    /// the next trial step.
    pub fn step_exact(&mut self, f: &impl Acceleration, x: &mut [Vec3], v: &mut [Vec3], dt: f64) {
        let keep = self.dt;
        let mut done = 0.0;
        while done < dt {
            let left = dt - done;
            let h = self.adaptive(f, x, v, left);
            done = if h == left { dt } else { done + h };
        }
        self.dt = keep;
    }

    fn adaptive(
        &mut self,
        f: &impl Acceleration,
        x: &mut [Vec3],
        v: &mut [Vec3],
        dt_max: f64,
    ) -> f64 {
        let nb = x.len();
        if self.csx.len() != 3 * nb {
            self.csx = vec![0.0; 3 * nb];
            self.csv = vec![0.0; 3 * nb];
        }
        let mut a0 = vec![[0.0; 3]; nb];
        f.eval(x, v, &mut a0);
        let mut h = self.dt.min(dt_max);
        loop {
            // prev[j] is T_{k−1, j+1}; row[j] becomes T_{k, j+1}.
            let mut prev: Vec<State> = Vec::new();
            let mut last_err = f64::INFINITY;
            for k in 0..KMAX {
                let nk = substeps(k);
                let mut row: Vec<State> = vec![Self::midpoint(f, x, v, &a0, h, nk)];
                for j in 1..=k {
                    let ratio = nk as f64 / substeps(k - j) as f64;
                    let inv = 1.0 / (ratio * ratio - 1.0);
                    let (cur, lower) = (&row[j - 1], &prev[j - 1]);
                    let ext_x = (0..nb)
                        .map(|i| vec3::axpy(cur.0[i], inv, vec3::sub(cur.0[i], lower.0[i])))
                        .collect();
                    let ext_v = (0..nb)
                        .map(|i| vec3::axpy(cur.1[i], inv, vec3::sub(cur.1[i], lower.1[i])))
                        .collect();
                    row.push((ext_x, ext_v));
                }
                if k >= 2 {
                    let err = self.error(x, v, &row[k], &row[k - 1]);
                    last_err = err;
                    if err <= 1.0 {
                        let (dx, dv) = row.swap_remove(k);
                        for i in 0..nb {
                            for c in 0..3 {
                                add_compensated(&mut x[i][c], &mut self.csx[3 * i + c], dx[i][c]);
                                add_compensated(&mut v[i][c], &mut self.csv[3 * i + c], dv[i][c]);
                            }
                        }
                        // Step-size estimate of the converged column (HNW II.9, eq. 9.25).
                        let fac = 0.94 * libm::pow(0.65 / err.max(1e-12), 1.0 / (2 * k + 1) as f64);
                        self.dt = h * fac.clamp(0.2, 4.0);
                        return h;
                    }
                }
                prev = row;
            }
            // No column converged: shrink and retry.
            let fac = if last_err.is_finite() {
                0.94 * libm::pow(0.65 / last_err, 1.0 / (2 * KMAX - 1) as f64)
            } else {
                0.1
            };
            h *= fac.clamp(0.05, 0.5);
        }
    }
}

impl Integrate for Bs {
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
        let found = hermite_event(&start.x0, &start.v0, x, v, dt, targets);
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

    /// Forgets the compensated-summation residuals.
    fn reset(&mut self, _n: usize) {
        self.csx.clear();
        self.csv.clear();
    }
}
