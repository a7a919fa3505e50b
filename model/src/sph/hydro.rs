//! One derivative evaluation: tree build, self-gravity, density, SPH sums,
//! time-step criteria (thesis Fig. 6.12 order). Sign conventions are the
//! corrected ones of [E17 §6.2.3–6.2.4] (decisions, SPH) with v_ij = v_i − v_j:
//!   a_i  = −Σ m_j (p_i/ρ_i² + p_j/ρ_j² + Π_ij) ∇W̄_ij
//!   du_i = Σ m_j (p_i/ρ_i² + ½Π_ij) v_ij·∇W̄_ij
//! The energy equation is the asymmetric form (Monaghan (1992) eq. 2.23), not
//! the symmetric (6.28): both conserve total energy with this momentum
//! equation, but (6.28) lets a p = 0 particle lose energy to its neighbours'
//! pressure and drive u below zero (decision S3).
//! with the kernel-averaged gradient ∇W̄_ij = ½[∇W(r_ij,h_i) + ∇W(r_ij,h_j)]
//! (Hernquist & Katz 1989), antisymmetric in i↔j, so pair forces cancel.
//!
//! Units follow the particle arrays; `g` is G in those units.

use super::eos::EosTable;
use super::kernel::Kernel;
use super::tree::{direct_gravity_at, Tree};
use super::{Particles, SphError};
use crate::vec3::*;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// How density is obtained [E17 §6.2.3].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum DensityMode {
    /// ρ_i = Σ_j m_j W(r_ij, h_i) (6.22), recomputed every evaluation.
    #[default]
    Summation,
    /// dρ_i/dt = Σ_j m_j v_ij·∇W̄_ij (6.23 with the 6.26 sign fix), integrated.
    Integration,
}

/// Self-gravity solver.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Gravity {
    /// No self-gravity.
    #[default]
    None,
    /// Barnes–Hut tree with quadrupoles and opening angle `theta`.
    Tree {
        /// Opening angle (cell side / distance), thesis 0.7.
        theta: f64,
    },
    /// Direct O(N²) summation (tests, small N).
    Direct,
}

/// Hydro and gravity parameters for one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HydroConfig {
    /// Smoothing kernel.
    pub kernel: Kernel,
    /// Density by summation or integration.
    pub density: DensityMode,
    /// Monaghan AV α (thesis 1).
    pub alpha: f64,
    /// Monaghan AV β (thesis 2).
    pub beta: f64,
    /// Balsara (1995) shear limiter on the AV.
    pub balsara: bool,
    /// Self-gravity.
    pub gravity: Gravity,
    /// Gravitational constant in the run's units (L³ M⁻¹ T⁻²).
    pub g: f64,
    /// Fixed gravitational softening length (L, M4-spline support 2ε);
    /// `None` softens each pair with h_ij (adaptive: not energy-consistent
    /// when h changes, decision S6).
    pub softening: Option<f64>,
    /// Target neighbour count within 2h (thesis ≈ 50).
    pub n_neigh: f64,
    /// Smoothing-length floor (L).
    pub h_min: f64,
    /// Smoothing-length cap (L); also bounds isolated particles' h.
    pub h_max: f64,
    /// Solve the energy equation (off during relaxation, [E17 §6.6.2]).
    pub energy_equation: bool,
    /// Damping time t_fric for relaxation (T); `None` = no damping (6.78).
    pub t_fric: Option<f64>,
    /// Periodic box lengths (L) with the box at [0, L) on each axis.
    pub periodic: Option<[f64; 3]>,
    /// Floor B_min of u for the u/|u̇| step criterion (L² T⁻²): the
    /// criterion is skipped below u_min (1 + C_B) [E17 §6.2.8].
    pub u_min: f64,
}

impl Default for HydroConfig {
    fn default() -> Self {
        Self {
            kernel: Kernel::CubicSpline,
            density: DensityMode::Summation,
            alpha: 1.0,
            beta: 2.0,
            balsara: false,
            gravity: Gravity::None,
            g: 1.0,
            softening: None,
            n_neigh: 50.0,
            h_min: 0.0,
            h_max: f64::MAX,
            energy_equation: true,
            t_fric: None,
            periodic: None,
            u_min: 0.0,
        }
    }
}

impl HydroConfig {
    /// Validate ranges; errors name the field.
    pub fn validate(&self) -> Result<(), SphError> {
        if !(self.alpha >= 0.0 && self.alpha <= 10.0) {
            return Err(SphError::invalid("alpha", self.alpha, "0 <= alpha <= 10"));
        }
        if !(self.beta >= 0.0 && self.beta <= 20.0) {
            return Err(SphError::invalid("beta", self.beta, "0 <= beta <= 20"));
        }
        if !(self.n_neigh >= 8.0 && self.n_neigh <= 400.0) {
            return Err(SphError::invalid(
                "n_neigh",
                self.n_neigh,
                "8 <= n_neigh <= 400",
            ));
        }
        if !(self.g >= 0.0 && self.g.is_finite()) {
            return Err(SphError::invalid("g", self.g, "finite >= 0"));
        }
        if !(self.h_min >= 0.0 && self.h_max > self.h_min) {
            return Err(SphError::invalid("h_max", self.h_max, "h_max > h_min >= 0"));
        }
        if let Gravity::Tree { theta } = self.gravity {
            if !(theta > 0.0 && theta <= 1.2) {
                return Err(SphError::invalid("theta", theta, "0 < theta <= 1.2"));
            }
        }
        if let Some(e) = self.softening {
            if !(e > 0.0 && e.is_finite()) {
                return Err(SphError::invalid("softening", e, "finite > 0"));
            }
        }
        if let Some(t) = self.t_fric {
            if t.is_nan() || t <= 0.0 {
                return Err(SphError::invalid("t_fric", t, "> 0"));
            }
        }
        if let Some(b) = self.periodic {
            for l in b {
                if !(l > 0.0 && l.is_finite()) {
                    return Err(SphError::invalid("periodic", l, "finite box lengths > 0"));
                }
            }
            if self.gravity != Gravity::None {
                return Err(SphError::State(
                    "periodic boxes do not support self-gravity".into(),
                ));
            }
        }
        Ok(())
    }

    /// η in h = η (m/ρ)^{1/3}: the h that puts `n_neigh` neighbours inside 2h
    /// for a uniform medium, N = (4π/3)(2h)³ ρ/m.
    pub fn eta(&self) -> f64 {
        0.5 * libm::cbrt(3.0 * self.n_neigh / (4.0 * std::f64::consts::PI))
    }
}

/// Everything one derivative evaluation produces, per particle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct Derivs {
    /// Acceleration (L T⁻²).
    pub acc: Vec<[f64; 3]>,
    /// du/dt (L² T⁻³).
    pub du: Vec<f64>,
    /// dρ/dt (M L⁻³ T⁻¹); used in density integration.
    pub drho: Vec<f64>,
    /// Density at this evaluation (M L⁻³): summed, or the integrated state.
    pub rho: Vec<f64>,
    /// Pressure (M L⁻¹ T⁻²).
    pub p: Vec<f64>,
    /// Sound speed (L T⁻¹).
    pub c: Vec<f64>,
    /// Velocity divergence (T⁻¹), gather form with the 6.26 sign fix.
    pub divv: Vec<f64>,
    /// Gravitational potential per unit mass (L² T⁻²), including G.
    pub pot: Vec<f64>,
    /// Neighbours within 2h_i.
    pub nneigh: Vec<u32>,
    /// Largest stable global step (T) from CFL, acceleration and energy limits.
    pub dt: f64,
    /// The three limits separately (T): CFL, acceleration, energy.
    pub dt_parts: [f64; 3],
}

/// Time-step constants [E17 §6.2.8].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StepLimits {
    /// C_CFL (thesis 0.4).
    pub c_cfl: f64,
    /// C_A for √(h/|a|) (thesis 0.25).
    pub c_acc: f64,
    /// C_B for u/|u̇| when u decreases (thesis 0.1–0.3).
    pub c_u: f64,
}

impl Default for StepLimits {
    fn default() -> Self {
        Self {
            c_cfl: 0.4,
            c_acc: 0.25,
            c_u: 0.2,
        }
    }
}

struct Ghosts {
    pos: Vec<[f64; 3]>,
    src: Vec<u32>,
}

/// Periodic images within `w` of the box faces (source index, shifted
/// position). Both sides are imaged when w > L/2; h must stay below L/2.
fn make_ghosts(p: &Particles, box_l: [f64; 3], w: f64) -> Ghosts {
    let mut pos = p.pos.clone();
    let mut src: Vec<u32> = (0..p.len() as u32).collect();
    for i in 0..p.len() {
        let x = p.pos[i];
        let mut opts = [[0.0f64; 3]; 3];
        let mut nopt = [1usize; 3];
        for k in 0..3 {
            if x[k] < w {
                opts[k][nopt[k]] = box_l[k];
                nopt[k] += 1;
            }
            if x[k] > box_l[k] - w {
                opts[k][nopt[k]] = -box_l[k];
                nopt[k] += 1;
            }
        }
        for a in 0..nopt[0] {
            for b in 0..nopt[1] {
                for c in 0..nopt[2] {
                    if a + b + c == 0 {
                        continue;
                    }
                    pos.push([x[0] + opts[0][a], x[1] + opts[1][b], x[2] + opts[2][c]]);
                    src.push(i as u32);
                }
            }
        }
    }
    Ghosts { pos, src }
}

/// Evaluate all derivatives for particle state `p` (its `rho` is used only in
/// density-integration mode).
pub fn derivatives(p: &Particles, cfg: &HydroConfig, eos: &EosTable, lim: &StepLimits) -> Derivs {
    let n = p.len();
    let kern = cfg.kernel;
    // Extended arrays: real particles first, then periodic images.
    let ghosts = cfg.periodic.map(|b| {
        let hmax = p.h.iter().fold(0.0f64, |a, &b| a.max(b));
        make_ghosts(p, b, 2.0 * hmax * 1.0001)
    });
    let (xpos, src): (&[[f64; 3]], Option<&[u32]>) = match &ghosts {
        Some(g) => (&g.pos, Some(&g.src)),
        None => (&p.pos, None),
    };
    let s = |j: usize| -> usize { src.map_or(j, |s| s[j] as usize) };
    let xh: Vec<f64> = (0..xpos.len()).map(|j| p.h[s(j)]).collect();
    let xm: Vec<f64> = (0..xpos.len()).map(|j| p.mass[s(j)]).collect();
    let tree = Tree::build(xpos, &xm, &xh);

    // Neighbour lists (symmetric criterion r < 2 max(h_i, h_j)).
    let nbrs: Vec<Vec<u32>> = (0..n)
        .into_par_iter()
        .map(|i| {
            let mut v = Vec::with_capacity(64);
            tree.neighbours(xpos[i], 2.0 * p.h[i], xpos, &xh, i, |j, _| v.push(j as u32));
            v
        })
        .collect();

    // Density (gather, h_i), divergence and curl of v.
    let dens: Vec<(f64, f64, f64, u32)> = (0..n)
        .into_par_iter()
        .map(|i| {
            let hi = p.h[i];
            let mut rho = p.mass[i] * kern.w(0.0, hi);
            let mut div = 0.0;
            let mut curl = [0.0; 3];
            let mut nn = 0u32;
            for &j in &nbrs[i] {
                let j = j as usize;
                let d = sub(p.pos[i], xpos[j]);
                let r = norm(d);
                if r >= 2.0 * hi || r == 0.0 {
                    continue;
                }
                nn += 1;
                let sj = s(j);
                rho += p.mass[sj] * kern.w(r, hi);
                let gw = scale(d, kern.dw_dr(r, hi) / r);
                let vij = sub(p.vel[i], p.vel[sj]);
                div += p.mass[sj] * dot(vij, gw);
                curl = axpy(curl, p.mass[sj], cross(vij, gw));
            }
            let rho_use = match cfg.density {
                DensityMode::Summation => rho,
                DensityMode::Integration => p.rho[i],
            };
            (rho, -div / rho_use, norm(curl) / rho_use, nn)
        })
        .collect();
    let rho: Vec<f64> = match cfg.density {
        DensityMode::Summation => dens.iter().map(|d| d.0).collect(),
        DensityMode::Integration => p.rho.clone(),
    };
    let divv: Vec<f64> = dens.iter().map(|d| d.1).collect();
    let st: Vec<(f64, f64)> = (0..n)
        .into_par_iter()
        .map(|i| {
            let e = eos.get(p.mat[i]).state(rho[i], p.u[i]);
            (e.p, e.c)
        })
        .collect();
    let pres: Vec<f64> = st.iter().map(|x| x.0).collect();
    let cs: Vec<f64> = st.iter().map(|x| x.1).collect();
    let balsara: Vec<f64> = (0..n)
        .map(|i| {
            if cfg.balsara {
                let a = divv[i].abs();
                let b = dens[i].2;
                a / (a + b + 1e-4 * cs[i] / p.h[i]).max(f64::MIN_POSITIVE)
            } else {
                1.0
            }
        })
        .collect();

    // SPH sums.
    let forces: Vec<([f64; 3], f64, f64, f64)> = (0..n)
        .into_par_iter()
        .map(|i| {
            let hi = p.h[i];
            let pi = pres[i] / (rho[i] * rho[i]);
            let mut acc = [0.0; 3];
            let mut du = 0.0;
            let mut drho = 0.0;
            let mut vsig = cs[i];
            for &j in &nbrs[i] {
                let j = j as usize;
                let sj = s(j);
                let d = sub(p.pos[i], xpos[j]);
                let r = norm(d);
                if r == 0.0 {
                    continue;
                }
                let hj = p.h[sj];
                let gw = scale(d, 0.5 * (kern.dw_dr(r, hi) + kern.dw_dr(r, hj)) / r);
                let vij = sub(p.vel[i], p.vel[sj]);
                let rv = dot(d, vij);
                let mut visc = 0.0;
                let cij = 0.5 * (cs[i] + cs[sj]);
                if rv < 0.0 {
                    let hij = 0.5 * (hi + hj);
                    let mu = hij * rv / (r * r + 0.01 * hij * hij);
                    let rhoij = 0.5 * (rho[i] + rho[sj]);
                    visc = (-cfg.alpha * cij * mu + cfg.beta * mu * mu) / rhoij;
                    visc *= 0.5 * (balsara[i] + balsara[sj]);
                    vsig = vsig.max(cij - 2.0 * rv / r);
                }
                let term = pi + pres[sj] / (rho[sj] * rho[sj]) + visc;
                acc = axpy(acc, -p.mass[sj] * term, gw);
                let vg = dot(vij, gw);
                du += p.mass[sj] * (pi + 0.5 * visc) * vg;
                drho += p.mass[sj] * vg;
            }
            (acc, du, drho, vsig)
        })
        .collect();

    // Self-gravity.
    let grav: Vec<([f64; 3], f64)> = match cfg.gravity {
        Gravity::None => vec![([0.0; 3], 0.0); n],
        Gravity::Tree { theta } => (0..n)
            .into_par_iter()
            .map(|i| tree.gravity_at(i, theta, xpos, &xm, &xh, cfg.softening))
            .collect(),
        Gravity::Direct => (0..n)
            .into_par_iter()
            .map(|i| direct_gravity_at(i, &p.pos, &p.mass, &p.h, cfg.softening))
            .collect(),
    };

    let mut out = Derivs {
        acc: Vec::with_capacity(n),
        du: Vec::with_capacity(n),
        drho: Vec::with_capacity(n),
        rho,
        p: pres,
        c: cs,
        divv,
        pot: Vec::with_capacity(n),
        nneigh: dens.iter().map(|d| d.3).collect(),
        dt: f64::MAX,
        dt_parts: [f64::MAX; 3],
    };
    for i in 0..n {
        let mut a = axpy(forces[i].0, cfg.g, grav[i].0);
        if let Some(tf) = cfg.t_fric {
            a = axpy(a, -1.0 / tf, p.vel[i]);
        }
        out.acc.push(a);
        out.du.push(if cfg.energy_equation {
            forces[i].1
        } else {
            0.0
        });
        out.drho.push(forces[i].2);
        out.pot.push(cfg.g * grav[i].1);
        // Step criteria (min is order-independent, so this reduction is exact).
        let h = p.h[i];
        let dt_c = lim.c_cfl * h / forces[i].3.max(f64::MIN_POSITIVE);
        let am = norm(a);
        let dt_a = if am > 0.0 {
            lim.c_acc * libm::sqrt(h / am)
        } else {
            f64::MAX
        };
        let du = out.du[i];
        let dt_u = if du < 0.0 && p.u[i] > cfg.u_min * (1.0 + lim.c_u) {
            lim.c_u * p.u[i] / -du
        } else {
            f64::MAX
        };
        out.dt_parts[0] = out.dt_parts[0].min(dt_c);
        out.dt_parts[1] = out.dt_parts[1].min(dt_a);
        out.dt_parts[2] = out.dt_parts[2].min(dt_u);
        out.dt = out.dt.min(dt_c.min(dt_a).min(dt_u));
    }
    out
}

/// Kinetic, thermal and potential energy (M L² T⁻²) of a state with its derivs.
pub fn energies(p: &Particles, d: &Derivs) -> (f64, f64, f64) {
    let mut ek = 0.0;
    let mut eu = 0.0;
    let mut ep = 0.0;
    for i in 0..p.len() {
        ek += 0.5 * p.mass[i] * dot(p.vel[i], p.vel[i]);
        eu += p.mass[i] * p.u[i];
        ep += 0.5 * p.mass[i] * d.pot[i];
    }
    (ek, eu, ep)
}
