//! Verification runs at small N (CI budget): Sod shock tube against the exact
//! Riemann solution, Evrard collapse, conservation, restart and thread
//! independence. Code units (G = 1) unless stated.

use super::eos::MaterialSpec;
use super::hydro::{Gravity, HydroConfig, StepLimits};
use super::integrate::{momenta, Integrator, Sim, SimConfig, SimState};
use super::Particles;
use crate::vec3::*;

/// Exact solution of the Riemann problem for an ideal gas (Toro 2009, ch. 4).
pub struct Riemann {
    rl: f64,
    ul: f64,
    pl: f64,
    rr: f64,
    ur: f64,
    pr: f64,
    g: f64,
    ps: f64,
    us: f64,
}

impl Riemann {
    /// Solve for the star state by Newton iteration on p*.
    pub fn new(rl: f64, ul: f64, pl: f64, rr: f64, ur: f64, pr: f64, g: f64) -> Self {
        let f = |p: f64, rk: f64, pk: f64| -> (f64, f64) {
            let ck = (g * pk / rk).sqrt();
            if p > pk {
                let a = 2.0 / ((g + 1.0) * rk);
                let b = (g - 1.0) / (g + 1.0) * pk;
                let q = (a / (p + b)).sqrt();
                ((p - pk) * q, q * (1.0 - 0.5 * (p - pk) / (b + p)))
            } else {
                let e = (g - 1.0) / (2.0 * g);
                (
                    2.0 * ck / (g - 1.0) * ((p / pk).powf(e) - 1.0),
                    (p / pk).powf(-(g + 1.0) / (2.0 * g)) / (rk * ck),
                )
            }
        };
        let mut p = 0.5 * (pl + pr);
        for _ in 0..100 {
            let (fl, dl) = f(p, rl, pl);
            let (fr, dr) = f(p, rr, pr);
            let dp = (fl + fr + ur - ul) / (dl + dr);
            p = (p - dp).max(1e-12);
            if dp.abs() < 1e-14 * p {
                break;
            }
        }
        let us = 0.5 * (ul + ur) + 0.5 * (f(p, rr, pr).0 - f(p, rl, pl).0);
        Riemann {
            rl,
            ul,
            pl,
            rr,
            ur,
            pr,
            g,
            ps: p,
            us,
        }
    }

    /// (ρ, u, p) at similarity coordinate ξ = x/t.
    pub fn sample(&self, xi: f64) -> (f64, f64, f64) {
        let g = self.g;
        let gm = (g - 1.0) / (g + 1.0);
        if xi < self.us {
            let cl = (g * self.pl / self.rl).sqrt();
            if self.ps > self.pl {
                let sl = self.ul
                    - cl * ((g + 1.0) / (2.0 * g) * self.ps / self.pl + (g - 1.0) / (2.0 * g))
                        .sqrt();
                if xi < sl {
                    (self.rl, self.ul, self.pl)
                } else {
                    let r = self.rl * (self.ps / self.pl + gm) / (gm * self.ps / self.pl + 1.0);
                    (r, self.us, self.ps)
                }
            } else {
                let csl = cl * (self.ps / self.pl).powf((g - 1.0) / (2.0 * g));
                let head = self.ul - cl;
                let tail = self.us - csl;
                if xi < head {
                    (self.rl, self.ul, self.pl)
                } else if xi > tail {
                    (
                        self.rl * (self.ps / self.pl).powf(1.0 / g),
                        self.us,
                        self.ps,
                    )
                } else {
                    let c = 2.0 / (g + 1.0) * (cl + (g - 1.0) / 2.0 * (self.ul - xi));
                    let r = self.rl * (c / cl).powf(2.0 / (g - 1.0));
                    let u = 2.0 / (g + 1.0) * (cl + (g - 1.0) / 2.0 * self.ul + xi);
                    (r, u, self.pl * (c / cl).powf(2.0 * g / (g - 1.0)))
                }
            }
        } else {
            let cr = (g * self.pr / self.rr).sqrt();
            if self.ps > self.pr {
                let sr = self.ur
                    + cr * ((g + 1.0) / (2.0 * g) * self.ps / self.pr + (g - 1.0) / (2.0 * g))
                        .sqrt();
                if xi > sr {
                    (self.rr, self.ur, self.pr)
                } else {
                    (
                        self.rr * (self.ps / self.pr + gm) / (gm * self.ps / self.pr + 1.0),
                        self.us,
                        self.ps,
                    )
                }
            } else {
                let csr = cr * (self.ps / self.pr).powf((g - 1.0) / (2.0 * g));
                if xi > self.ur + cr {
                    (self.rr, self.ur, self.pr)
                } else if xi < self.us + csr {
                    (
                        self.rr * (self.ps / self.pr).powf(1.0 / g),
                        self.us,
                        self.ps,
                    )
                } else {
                    let c = 2.0 / (g + 1.0) * (cr - (g - 1.0) / 2.0 * (self.ur - xi));
                    let r = self.rr * (c / cr).powf(2.0 / (g - 1.0));
                    let u = 2.0 / (g + 1.0) * (-cr + (g - 1.0) / 2.0 * self.ur + xi);
                    (r, u, self.pr * (c / cr).powf(2.0 * g / (g - 1.0)))
                }
            }
        }
    }
}

fn gas_config(gravity: Gravity, periodic: Option<[f64; 3]>, gamma: f64) -> SimConfig {
    SimConfig {
        hydro: HydroConfig {
            gravity,
            periodic,
            ..HydroConfig::default()
        },
        limits: StepLimits::default(),
        integrator: Integrator::Leapfrog,
        materials: vec![MaterialSpec::IdealGas { gamma }],
        dt_max: 1.0,
    }
}

/// Sod (1978) tube in a periodic box [0,2)×[0,L)², interfaces at x = 1 and x = 0.
/// `nr` = right-state lattice cells per unit length; the left state has half
/// the spacing, so particle masses are equal. Returns (N, L1 ρ, L1 v, L1 p).
pub fn sod_run(nr: usize, n_neigh: f64) -> (usize, f64, f64, f64) {
    let g = 1.4;
    let dr = 1.0 / nr as f64;
    let dl = 0.5 * dr;
    let ncross = 4; // right-state cells across the tube
    let ly = ncross as f64 * dr;
    let mut p = Particles::default();
    let mass = 0.125 * dr * dr * dr;
    let mut id = 0;
    for (x0, x1, d, rho, pr) in [(0.0, 1.0, dl, 1.0, 1.0), (1.0, 2.0, dr, 0.125, 0.1)] {
        let nx = ((x1 - x0) / d).round() as usize;
        let ny = (ly / d).round() as usize;
        for i in 0..nx {
            for j in 0..ny {
                for k in 0..ny {
                    let x = [
                        x0 + (i as f64 + 0.5) * d,
                        (j as f64 + 0.5) * d,
                        (k as f64 + 0.5) * d,
                    ];
                    p.push(
                        x,
                        [0.0; 3],
                        mass,
                        1.2 * d,
                        rho,
                        pr / ((g - 1.0) * rho),
                        0,
                        id,
                    );
                    id += 1;
                }
            }
        }
    }
    let n = p.len();
    let mut cfg = gas_config(Gravity::None, Some([2.0, ly, ly]), g);
    // On a lattice the 1-D expansion doubles the x spacing only; with 50
    // neighbours 2h then spans ~1.5 spacings and the plateau converges to a
    // wrong state (p* ≈ 0.43); 100 neighbours fix it (decision S1).
    cfg.hydro.n_neigh = n_neigh;
    let mut sim = Sim::new(cfg, p, 0.0).unwrap();
    let t_end = 0.2;
    sim.run_until(t_end, |_| {});
    let ex = Riemann::new(1.0, 0.0, 1.0, 0.125, 0.0, 0.1, g);
    let (mut er, mut ev, mut ep, mut cnt) = (0.0, 0.0, 0.0, 0);
    let s = &sim.state;
    for i in 0..n {
        let x = s.particles.pos[i][0];
        if !(0.5..1.5).contains(&x) {
            continue;
        }
        let (r, v, pr) = ex.sample((x - 1.0) / t_end);
        er += (s.particles.rho[i] - r).abs();
        ev += (s.particles.vel[i][0] - v).abs();
        ep += (s.derivs.p[i] - pr).abs();
        cnt += 1;
    }
    let c = cnt as f64;
    (n, er / c, ev / c, ep / c)
}

#[test]
fn riemann_solver_reproduces_sod_star_state() {
    // Toro (2009) Table 4.2, test 1: p* = 0.30313, u* = 0.92745.
    let r = Riemann::new(1.0, 0.0, 1.0, 0.125, 0.0, 0.1, 1.4);
    assert!((r.ps - 0.30313).abs() < 1e-5, "{}", r.ps);
    assert!((r.us - 0.92745).abs() < 1e-5, "{}", r.us);
}

/// Acceptance: Sod L1 errors at three resolutions, decreasing.
#[test]
fn sod_shock_tube_converges() {
    let mut last = (f64::INFINITY, f64::INFINITY, f64::INFINITY);
    for nr in [10, 18, 32] {
        let (n, er, ev, ep) = sod_run(nr, 100.0);
        eprintln!("Sod nr={nr} N={n}: L1 rho {er:.4e} v {ev:.4e} p {ep:.4e}");
        assert!(n <= 5000);
        assert!(
            er < last.0 && ev < last.1 && ep < last.2,
            "no convergence at nr={nr}"
        );
        last = (er, ev, ep);
    }
    // Finest run: tolerances measured at N = 4608 (see decision S19).
    assert!(last.0 < 0.015 && last.1 < 0.03 && last.2 < 0.02, "{last:?}");
}

/// Evrard (1988) sphere: M = R = G = 1, ρ ∝ 1/r, u = 0.05, γ = 5/3, from a
/// cubic lattice stretched radially (r → r^{3/2} gives M(<r) ∝ r²).
pub fn evrard_particles(n_side: usize) -> Particles {
    let mut pos = Vec::new();
    let d = 2.0 / n_side as f64;
    for i in 0..n_side {
        for j in 0..n_side {
            for k in 0..n_side {
                let x = [
                    -1.0 + (i as f64 + 0.5) * d,
                    -1.0 + (j as f64 + 0.5) * d,
                    -1.0 + (k as f64 + 0.5) * d,
                ];
                let r = norm(x);
                if r < 1.0 {
                    pos.push(scale(x, libm::sqrt(r)));
                }
            }
        }
    }
    let n = pos.len();
    let mut p = Particles::default();
    for (i, x) in pos.into_iter().enumerate() {
        let r = norm(x).max(1e-3);
        let rho = 1.0 / (2.0 * std::f64::consts::PI * r);
        p.push(
            x,
            [0.0; 3],
            1.0 / n as f64,
            1.2 * libm::cbrt(1.0 / (n as f64 * rho)),
            rho,
            0.05,
            0,
            i as u64,
        );
    }
    p
}

/// Prints the energy curves of the Evrard collapse (every 0.1 up to t = 3; 20-cell lattice
/// side, tree gravity θ = 0.7, leapfrog, softening h_ij, c_CFL = 0.4) for inspection; no
/// assertions, hence ignored. `cargo test --release -p model --lib sph::tests::evrard_dump --
/// --ignored --nocapture`.
#[test]
#[ignore]
fn evrard_dump() {
    let cfg = gas_config(Gravity::Tree { theta: 0.7 }, None, 5.0 / 3.0);
    let tend = 3.0;
    let p = evrard_particles(20);
    let n = p.len();
    let mut sim = Sim::new(cfg, p, 0.0).unwrap();
    let e0 = sim.energies();
    let etot0 = e0.0 + e0.1 + e0.2;
    eprintln!("N {n} E0 {e0:?} total {etot0}");
    let t0 = std::time::Instant::now();
    let mut out = 0.1;
    while sim.state.t < tend - 1e-9 {
        sim.step(out);
        if sim.state.t >= out {
            let e = sim.energies();
            eprintln!(
                "t {:.2} steps {} ek {:.4} eu {:.4} ep {:.4} dE/E {:.2e} wall {:.1}",
                sim.state.t,
                sim.state.step,
                e.0,
                e.1,
                e.2,
                (e.0 + e.1 + e.2 - etot0) / etot0.abs(),
                t0.elapsed().as_secs_f64()
            );
            out += 0.1;
        }
    }
}

/// Time of maximum compression (minimum potential energy) of the Evrard
/// collapse in G = M = R = 1 units, t ≈ 1.1, as read from the energy curves
/// of Evrard (1988, MNRAS 235, 911) and Hernquist & Katz (1989, ApJS 70, 419,
/// adiabatic-collapse test). The figure could not be re-read from a primary
/// source in this project's reference corpus (decision S19);
/// it is consistent with the outer-shell free-fall time π/(2√2) = 1.11 of
/// the 1/r sphere, and the test also checks against the converged 1-D
/// Lagrangian solution of [`evrard_lagrangian_1d`] (t = 1.046).
pub const EVRARD_T_MAX_COMPRESSION: f64 = 1.1;

/// An independent reference for the Evrard collapse: the same sphere (M = R = G = 1,
/// ρ ∝ 1/r, u = 0.05, γ = 5/3) in 1-D spherical Lagrangian hydrodynamics with `n`
/// equal-mass shells. Staggered von Neumann–Richtmyer scheme (velocities at interfaces,
/// leapfrog in time, the internal energy updated with the time-centred pressure, solved
/// implicitly), quadratic plus linear artificial viscosity. SPH Evrard tests are commonly
/// compared with such a high-resolution 1-D solution (SWIFT's Evrard example uses one from
/// HydroCode1D). Returns (time of minimum potential energy, max |ΔE/E| up to `t_end`).
pub fn evrard_lagrangian_1d(n: usize, t_end: f64) -> (f64, f64) {
    use std::f64::consts::PI;
    let g = 5.0 / 3.0;
    let dm = 1.0 / n as f64;
    // Interfaces k = 0..=n enclose m_k = k/N; M(<r) = r² for ρ = 1/(2π r).
    let m_at = |k: usize| k as f64 * dm;
    let mut r: Vec<f64> = (0..=n).map(|k| libm::sqrt(m_at(k))).collect();
    let mut v = vec![0.0; n + 1];
    let mut u = vec![0.05; n];
    let vol = |r: &[f64], k: usize| 4.0 / 3.0 * PI * (r[k + 1].powi(3) - r[k].powi(3));
    let mut rho: Vec<f64> = (0..n).map(|k| dm / vol(&r, k)).collect();
    let pressure = |rho: f64, u: f64| (g - 1.0) * rho * u;
    // Interface mass for the momentum equation (half shells at the outer edge).
    let m_bar = |k: usize| if k == n { 0.5 * dm } else { dm };
    // W = −Σ m_k m̄_k / r_k, whose gradient is exactly the force −m_k m̄_k / r_k².
    let potential = |r: &[f64]| -> f64 { (1..=n).map(|k| -m_at(k) * m_bar(k) / r[k]).sum() };
    let accel = |r: &[f64], p: &[f64], q: &[f64], k: usize| -> f64 {
        let inner = p[k - 1] + q[k - 1];
        let outer = if k == n { 0.0 } else { p[k] + q[k] };
        -4.0 * PI * r[k] * r[k] * (outer - inner) / m_bar(k) - m_at(k) / (r[k] * r[k])
    };
    let viscosity = |rho: f64, u: f64, dv: f64| {
        if dv < 0.0 {
            let c = libm::sqrt(g * (g - 1.0) * u);
            rho * (2.0 * dv * dv + 0.5 * c * dv.abs())
        } else {
            0.0
        }
    };
    let energy = |r: &[f64], v: &[f64], u: &[f64]| -> f64 {
        let kin: f64 = (1..=n).map(|k| 0.5 * m_bar(k) * v[k] * v[k]).sum();
        kin + u.iter().sum::<f64>() * dm + potential(r)
    };
    let e0 = energy(&r, &v, &u);
    let (mut t, mut max_err) = (0.0, 0.0_f64);
    let (mut t_min, mut w_min) = (0.0, potential(&r));
    let mut p: Vec<f64> = (0..n).map(|k| pressure(rho[k], u[k])).collect();
    let mut q = vec![0.0; n];
    // Leapfrog: after each kick v holds the half-step velocity v^{n+1/2}.
    let mut dt_prev = 0.0;
    while t < t_end {
        let mut dt = f64::INFINITY;
        for k in 0..n {
            let c = libm::sqrt(g * (g - 1.0) * u[k]);
            let dv = (v[k + 1] - v[k]).abs();
            dt = dt.min(0.05 * (r[k + 1] - r[k]) / (c + 2.0 * dv + 1e-30));
        }
        // And a small fraction of each interface's free-fall time.
        for k in 1..=n {
            dt = dt.min(0.02 * libm::sqrt(r[k].powi(3) / m_at(k)));
        }
        dt = dt.min(t_end - t);
        // Kick to the half step (time-centred for a variable step), drift.
        let kick = if dt_prev == 0.0 {
            0.5 * dt
        } else {
            0.5 * (dt + dt_prev)
        };
        for k in 1..=n {
            v[k] += kick * accel(&r, &p, &q, k);
        }
        for k in 1..=n {
            r[k] += dt * v[k];
        }
        // Energy: u' = u − (p̄ + q) Δ(1/ρ), p̄ = (p + p')/2 with p' = (γ−1) ρ' u'.
        for k in 0..n {
            let rho_new = dm / vol(&r, k);
            let dvol = 1.0 / rho_new - 1.0 / rho[k];
            q[k] = viscosity(rho_new, u[k], v[k + 1] - v[k]);
            let a = 0.5 * (g - 1.0) * rho_new * dvol;
            u[k] = ((u[k] - (0.5 * p[k] + q[k]) * dvol) / (1.0 + a)).max(0.0);
            rho[k] = rho_new;
            p[k] = pressure(rho_new, u[k]);
        }
        t += dt;
        dt_prev = dt;
        let w = potential(&r);
        if w < w_min {
            w_min = w;
            t_min = t;
        }
        // Energy with velocities synchronised to t (half a kick on).
        let vs: Vec<f64> = (0..=n)
            .map(|k| {
                if k == 0 {
                    0.0
                } else {
                    v[k] + 0.5 * dt * accel(&r, &p, &q, k)
                }
            })
            .collect();
        max_err = max_err.max(((energy(&r, &vs, &u) - e0) / e0).abs());
    }
    (t_min, max_err)
}

#[test]
fn evrard_1d_reference_converges_and_conserves_energy() {
    let runs: Vec<(usize, f64, f64)> = [200, 400, 800]
        .iter()
        .map(|&n| {
            let (t, e) = evrard_lagrangian_1d(n, 1.5);
            eprintln!("Evrard 1-D N = {n}: t(min W) {t:.4}, max |dE/E| {e:.2e}");
            (n, t, e)
        })
        .collect();
    for w in runs.windows(2) {
        assert!((w[1].1 - w[0].1).abs() < 0.02 * w[1].1, "{runs:?}");
    }
    // First order in Δt (measured: 3.0e-3 at t = 0.9 with C = 0.2, 7.1e-4 with C = 0.05).
    assert!(runs.iter().all(|r| r.2 < 4e-3), "{runs:?}");
}

/// Run Evrard to `t_end`; returns (N, max |ΔE/E|, time of min potential, sim).
pub fn evrard_run(n_side: usize, t_end: f64, integ: Integrator) -> (usize, f64, f64, Sim) {
    let mut cfg = gas_config(Gravity::Tree { theta: 0.7 }, None, 5.0 / 3.0);
    cfg.integrator = integ;
    cfg.hydro.softening = Some(0.02);
    let p = evrard_particles(n_side);
    let n = p.len();
    let mut sim = Sim::new(cfg, p, 0.0).unwrap();
    let e0 = sim.energies();
    let etot0 = e0.0 + e0.1 + e0.2;
    let mut max_err: f64 = 0.0;
    let (mut tmin, mut epmin) = (0.0, f64::INFINITY);
    sim.run_until(t_end, |s| {
        let e = s.energies();
        max_err = max_err.max(((e.0 + e.1 + e.2 - etot0) / etot0).abs());
        if e.2 < epmin {
            epmin = e.2;
            tmin = s.state.t;
        }
    });
    (n, max_err, tmin, sim)
}

/// Acceptance: Evrard energy within 1 %, max compression within 10 % of t = 1.1 and of
/// the converged 1-D Lagrangian solution.
#[test]
fn evrard_collapse_energy_and_timing() {
    let (n, err, tmin, sim) = evrard_run(16, 1.5, Integrator::Leapfrog);
    let (t_1d, _) = evrard_lagrangian_1d(400, 1.5);
    eprintln!(
        "Evrard N={n} KDK: max |dE/E| {err:.3e}, t(min Ep) {tmin:.3} (1-D {t_1d:.4}), steps {}",
        sim.state.step
    );
    assert!(err < 0.01, "energy error {err}");
    for t_ref in [EVRARD_T_MAX_COMPRESSION, t_1d] {
        assert!(
            (tmin - t_ref).abs() < 0.1 * t_ref,
            "t_max {tmin} against {t_ref}"
        );
    }
    let (p, l) = momenta(&sim.state.particles);
    eprintln!("Evrard |P| {:.2e} |L| {:.2e}", norm(p), norm(l));
}

fn bits(s: &SimState) -> Vec<u64> {
    let p = &s.particles;
    let mut v = vec![s.t.to_bits()];
    for i in 0..p.len() {
        v.extend(p.pos[i].iter().chain(p.vel[i].iter()).map(|x| x.to_bits()));
        v.push(p.u[i].to_bits());
        v.push(p.h[i].to_bits());
        v.push(p.rho[i].to_bits());
    }
    v
}

/// Acceptance: restart from a serialised state is bit-identical, for both
/// integrators, also when the uninterrupted run uses 1 thread and the
/// resumed one 2.
#[test]
fn restart_is_bit_identical() {
    let pool = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
    };
    let (one, two) = (pool(1), pool(2));
    for integ in [Integrator::Leapfrog, Integrator::PredictorCorrector] {
        let mut cfg = gas_config(Gravity::Tree { theta: 0.7 }, None, 5.0 / 3.0);
        cfg.integrator = integ;
        cfg.hydro.softening = Some(0.02);
        let mut a = Sim::new(cfg.clone(), evrard_particles(12), 0.0).unwrap();
        one.install(|| a.run_until(0.2, |_| {}));
        let saved = serde_json::to_string(&a.state).unwrap();
        let saved_cfg = serde_json::to_string(&a.cfg).unwrap();
        one.install(|| a.run_until(0.4, |_| {}));
        let state: SimState = serde_json::from_str(&saved).unwrap();
        let cfg2: SimConfig = serde_json::from_str(&saved_cfg).unwrap();
        let mut b = Sim::resume(cfg2, state).unwrap();
        two.install(|| b.run_until(0.4, |_| {}));
        assert_eq!(a.state.step, b.state.step);
        assert!(
            bits(&a.state) == bits(&b.state),
            "{integ:?}: restart differs"
        );
    }
}

/// Acceptance: identical results with 1 and 2 threads.
#[test]
fn one_and_two_threads_agree_bitwise() {
    let run = |threads| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut cfg = gas_config(Gravity::Tree { theta: 0.7 }, None, 5.0 / 3.0);
            cfg.hydro.softening = Some(0.02);
            let mut s = Sim::new(cfg, evrard_particles(12), 0.0).unwrap();
            s.run_until(0.3, |_| {});
            bits(&s.state)
        })
    };
    assert!(run(1) == run(2));
}

/// A small two-body fluid impact between relaxed differentiated bodies
/// (0.1 and 0.025 M_Earth). Returns the sim, the number of target particles
/// and the time to first contact (s).
pub fn small_impact(n_tar: usize, n_imp: usize, gravity: Gravity) -> (Sim, usize, f64) {
    use super::eos::TillotsonMaterial as M;
    use super::orbit::ImpactGeometry;
    use super::setup::{build_body, planet_config, BodySpec};
    use crate::units::G_SI;
    let (bt, bi) = (
        BodySpec::earth_like(0.1, n_tar),
        BodySpec::earth_like(0.025, n_imp),
    );
    let (rt, ri) = (build_body(&bt).unwrap(), build_body(&bi).unwrap());
    let mut tar = rt.particles.clone();
    let nt = tar.len();
    let mut imp = ri.particles.clone();
    let geo = ImpactGeometry {
        m_tar: bt.mass,
        m_imp: bi.mass,
        r_tar: rt.radius,
        r_imp: ri.radius,
        v_over_vesc: 1.2,
        angle_deg: 45.0,
        separation: 1.3,
    };
    let st = geo.start(G_SI).unwrap();
    for i in 0..tar.len() {
        tar.pos[i] = add(tar.pos[i], st.r_tar);
        tar.vel[i] = add(tar.vel[i], st.v_tar);
    }
    for i in 0..imp.len() {
        imp.pos[i] = add(imp.pos[i], st.r_imp);
        imp.vel[i] = add(imp.vel[i], st.v_imp);
        imp.id[i] += nt as u64;
    }
    tar.extend(&imp);
    let mut cfg = planet_config(&[M::Iron, M::Dunite], rt.softening.min(ri.softening));
    cfg.hydro.gravity = gravity;
    (Sim::new(cfg, tar, st.t0).unwrap(), nt, -st.t0)
}

/// Acceptance: momentum and angular momentum in a fluid impact. With direct
/// gravity all forces are pairwise and central, so P holds to round-off; with
/// the tree, |ΔP| stays below p99 tree force error × ∫Σm|a|dt; |ΔL|/|L| < 1e-3.
#[test]
fn impact_conserves_momenta() {
    for (gravity, label) in [
        (Gravity::Direct, "direct"),
        (Gravity::Tree { theta: 0.7 }, "tree"),
    ] {
        let (mut sim, _nt, t_contact) = small_impact(1200, 300, gravity);
        let (p0, l0) = momenta(&sim.state.particles);
        let scale_p: f64 = (0..sim.state.particles.len())
            .map(|i| sim.state.particles.mass[i] * norm(sim.state.particles.vel[i]))
            .sum();
        let mut impulse = 0.0;
        let t_end = sim.state.t + t_contact + 1800.0;
        let mut last_t = sim.state.t;
        sim.run_until(t_end, |s| {
            let dt = s.state.t - last_t;
            last_t = s.state.t;
            impulse += dt
                * (0..s.state.particles.len())
                    .map(|i| s.state.particles.mass[i] * norm(s.state.derivs.acc[i]))
                    .sum::<f64>();
        });
        let (p1, l1) = momenta(&sim.state.particles);
        let dp = norm(sub(p1, p0));
        let dl = norm(sub(l1, l0)) / norm(l0);
        eprintln!(
            "impact ({label}) N={} steps {}: |ΔP|/Σm|v| {:.2e}, |ΔP|/∫Σm|a|dt {:.2e}, |ΔL|/|L| {:.2e}",
            sim.state.particles.len(),
            sim.state.step,
            dp / scale_p,
            dp / impulse,
            dl
        );
        match gravity {
            Gravity::Direct => assert!(dp / scale_p < 1e-12, "direct ΔP {}", dp / scale_p),
            _ => assert!(
                dp < 3.5e-3 * impulse,
                "tree ΔP {dp} vs bound {}",
                3.5e-3 * impulse
            ),
        }
        assert!(dl < 1e-3, "{label} ΔL/L = {dl}");
    }
}
