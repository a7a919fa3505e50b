//! Time integration with one global step [E17 §6.2.8]: KDK leapfrog or
//! the thesis' predictor–corrector [E17 (6.59)–(6.60)] with variable-step
//! Adams–Bashforth predictor weights. The whole state, including the
//! derivatives the next step needs, is serialisable, so a restart from a
//! saved state is bit-identical to an uninterrupted run.
//!
//! Units follow the particle arrays (T for times).

use super::eos::{EosTable, MaterialSpec};
use super::hydro::{derivatives, energies, DensityMode, Derivs, HydroConfig, StepLimits};
use super::{Particles, SphError};
use crate::vec3::*;
use serde::{Deserialize, Serialize};

/// Integrator choice.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Integrator {
    /// Kick–drift–kick leapfrog, one derivative evaluation per step.
    #[default]
    Leapfrog,
    /// Thesis predictor–corrector, two evaluations per step.
    PredictorCorrector,
}

/// Complete run configuration (serialised with the state).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimConfig {
    /// Hydro/gravity parameters.
    pub hydro: HydroConfig,
    /// Step constants.
    pub limits: StepLimits,
    /// Integrator.
    pub integrator: Integrator,
    /// Materials present (SWIFT ids must cover all particles).
    pub materials: Vec<MaterialSpec>,
    /// Largest allowed step (T).
    pub dt_max: f64,
}

/// Integrator memory for the predictor–corrector: previous derivatives.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct Previous {
    /// a at the previous step (L T⁻²).
    pub acc: Vec<[f64; 3]>,
    /// v at the previous step (L T⁻¹) — the derivative of x.
    pub vel: Vec<[f64; 3]>,
    /// du/dt at the previous step.
    pub du: Vec<f64>,
    /// dρ/dt at the previous step.
    pub drho: Vec<f64>,
    /// Previous step length (T).
    pub dt: f64,
}

/// The full, restartable simulation state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct SimState {
    /// Time (T).
    pub t: f64,
    /// Steps taken.
    pub step: u64,
    /// Derivative evaluations performed.
    pub evaluations: u64,
    /// Particles at time t.
    pub particles: Particles,
    /// Derivatives at time t.
    pub derivs: Derivs,
    /// Predictor–corrector memory (empty for leapfrog).
    pub prev: Previous,
}

/// A simulation: configuration, EOS table and state. It serialises as its configuration and
/// state (the EOS table is rebuilt from the configuration), so a saved simulation resumes
/// bit-identically.
#[derive(Debug)]
pub struct Sim {
    /// Configuration.
    pub cfg: SimConfig,
    /// EOS lookup.
    pub eos: EosTable,
    /// State.
    pub state: SimState,
}

#[derive(Serialize)]
struct SimRef<'a> {
    cfg: &'a SimConfig,
    state: &'a SimState,
}

#[derive(Deserialize)]
struct SimData {
    cfg: SimConfig,
    state: SimState,
}

impl Serialize for Sim {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        SimRef {
            cfg: &self.cfg,
            state: &self.state,
        }
        .serialize(s)
    }
}

impl<'de> Deserialize<'de> for Sim {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let data = SimData::deserialize(d)?;
        Sim::resume(data.cfg, data.state).map_err(serde::de::Error::custom)
    }
}

impl Clone for Sim {
    fn clone(&self) -> Self {
        Sim {
            cfg: self.cfg.clone(),
            eos: EosTable::new(&self.cfg.materials).expect("the table was built from this config"),
            state: self.state.clone(),
        }
    }
}

impl Sim {
    /// Validate and bootstrap: one derivative evaluation at t (the initial
    /// density is summed and, in summation mode, h is iterated to the target
    /// neighbour number).
    pub fn new(cfg: SimConfig, mut particles: Particles, t0: f64) -> Result<Sim, SphError> {
        cfg.hydro.validate()?;
        if cfg.dt_max.is_nan() || cfg.dt_max <= 0.0 {
            return Err(SphError::invalid("dt_max", cfg.dt_max, "> 0"));
        }
        particles.validate()?;
        let eos = EosTable::new(&cfg.materials)?;
        if let Some(&bad) = particles.mat.iter().find(|&&m| !eos.contains(m)) {
            return Err(SphError::invalid(
                "material id",
                bad as f64,
                "one of the configured materials",
            ));
        }
        // Settle h on the initial state: h = η (m/ρ)^{1/3} by fixed-point iteration.
        let eta = cfg.hydro.eta();
        for _ in 0..6 {
            let d = derivatives(&particles, &cfg.hydro, &eos, &cfg.limits);
            for i in 0..particles.len() {
                let h = eta * libm::cbrt(particles.mass[i] / d.rho[i]);
                particles.h[i] = h.clamp(cfg.hydro.h_min.max(f64::MIN_POSITIVE), cfg.hydro.h_max);
                if cfg.hydro.density == DensityMode::Summation {
                    particles.rho[i] = d.rho[i];
                }
            }
        }
        let derivs = derivatives(&particles, &cfg.hydro, &eos, &cfg.limits);
        if cfg.hydro.density == DensityMode::Summation {
            particles.rho.clone_from(&derivs.rho);
        }
        let prev = Previous {
            acc: derivs.acc.clone(),
            vel: particles.vel.clone(),
            du: derivs.du.clone(),
            drho: derivs.drho.clone(),
            dt: 0.0,
        };
        let state = SimState {
            t: t0,
            step: 0,
            evaluations: 7,
            particles,
            derivs,
            prev,
        };
        Ok(Sim { cfg, eos, state })
    }

    /// Continue from a saved state (no evaluation: derivatives are in it).
    pub fn resume(cfg: SimConfig, state: SimState) -> Result<Sim, SphError> {
        cfg.hydro.validate()?;
        state.particles.validate()?;
        let eos = EosTable::new(&cfg.materials)?;
        if state.derivs.acc.len() != state.particles.len() {
            return Err(SphError::State("derivatives do not match particles".into()));
        }
        Ok(Sim { cfg, eos, state })
    }

    /// Next step length: the stability limit, capped by `dt_max` and by `until`.
    pub fn next_dt(&self, until: f64) -> f64 {
        let dt = self.state.derivs.dt.min(self.cfg.dt_max);
        let rest = until - self.state.t;
        if rest <= dt * (1.0 + 1e-9) {
            rest
        } else {
            dt
        }
    }

    fn eval(&mut self, p: &Particles) -> Derivs {
        self.state.evaluations += 1;
        derivatives(p, &self.cfg.hydro, &self.eos, &self.cfg.limits)
    }

    /// New smoothing lengths: target η(m/ρ)^{1/3}, advanced by ḣ = (h/3)∇·v
    /// over `dt` (6.58), limited to ×1.25 per step and to [h_min, h_max].
    fn update_h(&self, p: &mut Particles, dt: f64) {
        let eta = self.cfg.hydro.eta();
        let d = &self.state.derivs;
        for i in 0..p.len() {
            let target = eta * libm::cbrt(p.mass[i] / d.rho[i]) * libm::exp(d.divv[i] * dt / 3.0);
            let h0 = p.h[i];
            let h = target.clamp(h0 / 1.25, h0 * 1.25);
            p.h[i] = h.clamp(
                self.cfg.hydro.h_min.max(f64::MIN_POSITIVE),
                self.cfg.hydro.h_max,
            );
        }
    }

    fn wrap(&self, p: &mut Particles) {
        if let Some(b) = self.cfg.hydro.periodic {
            for x in &mut p.pos {
                for k in 0..3 {
                    x[k] -= b[k] * libm::floor(x[k] / b[k]);
                    if x[k] >= b[k] {
                        x[k] -= b[k];
                    }
                }
            }
        }
    }

    /// Advance one step, never beyond `until`. Returns the step length.
    pub fn step(&mut self, until: f64) -> f64 {
        let dt = self.next_dt(until);
        match self.cfg.integrator {
            Integrator::Leapfrog => self.step_kdk(dt),
            Integrator::PredictorCorrector => self.step_pc(dt),
        }
        self.state.step += 1;
        // Land exactly on a finite `until`; an unbounded step just advances by dt.
        let lands =
            until.is_finite() && (until - self.state.t - dt).abs() <= 1e-12 * until.abs().max(dt);
        self.state.t = if lands { until } else { self.state.t + dt };
        dt
    }

    fn step_kdk(&mut self, dt: f64) {
        let integ = self.cfg.hydro.density == DensityMode::Integration;
        let mut p = self.state.particles.clone();
        let d0 = &self.state.derivs;
        let hdt = 0.5 * dt;
        for i in 0..p.len() {
            p.vel[i] = axpy(p.vel[i], hdt, d0.acc[i]);
            p.u[i] = (p.u[i] + hdt * d0.du[i]).max(0.0);
            if integ {
                p.rho[i] += hdt * d0.drho[i];
            }
            p.pos[i] = axpy(p.pos[i], dt, p.vel[i]);
        }
        self.wrap(&mut p);
        self.update_h(&mut p, dt);
        // Evaluate at the predicted end-of-step v, u, ρ.
        let mut pred = p.clone();
        for i in 0..p.len() {
            pred.vel[i] = axpy(p.vel[i], hdt, d0.acc[i]);
            pred.u[i] = (p.u[i] + hdt * d0.du[i]).max(0.0);
            if integ {
                pred.rho[i] = p.rho[i] + hdt * d0.drho[i];
            }
        }
        let d1 = self.eval(&pred);
        for i in 0..p.len() {
            p.vel[i] = axpy(p.vel[i], hdt, d1.acc[i]);
            p.u[i] = (p.u[i] + hdt * d1.du[i]).max(0.0);
            if integ {
                p.rho[i] += hdt * d1.drho[i];
            } else {
                p.rho[i] = d1.rho[i];
            }
        }
        self.state.particles = p;
        self.state.derivs = d1;
    }

    fn step_pc(&mut self, dt: f64) {
        let integ = self.cfg.hydro.density == DensityMode::Integration;
        let p0 = self.state.particles.clone();
        let d0 = self.state.derivs.clone();
        let pv = &self.state.prev;
        // Variable-step AB2 weights; equal steps give the thesis' (3, −1)/2.
        let (w0, w1) = if pv.dt > 0.0 {
            let r = dt / pv.dt;
            (1.0 + 0.5 * r, -0.5 * r)
        } else {
            (1.0, 0.0)
        };
        let mut ps = p0.clone();
        for i in 0..ps.len() {
            ps.vel[i] = axpy(axpy(p0.vel[i], dt * w0, d0.acc[i]), dt * w1, pv.acc[i]);
            ps.pos[i] = axpy(axpy(p0.pos[i], dt * w0, p0.vel[i]), dt * w1, pv.vel[i]);
            ps.u[i] = (p0.u[i] + dt * (w0 * d0.du[i] + w1 * pv.du[i])).max(0.0);
            if integ {
                ps.rho[i] = p0.rho[i] + dt * (w0 * d0.drho[i] + w1 * pv.drho[i]);
            }
        }
        self.wrap(&mut ps);
        self.update_h(&mut ps, dt);
        let ds = self.eval(&ps);
        let mut p1 = ps.clone();
        for i in 0..p1.len() {
            p1.vel[i] = axpy(p0.vel[i], 0.5 * dt, add(d0.acc[i], ds.acc[i]));
            p1.pos[i] = axpy(p0.pos[i], 0.5 * dt, add(p0.vel[i], ps.vel[i]));
            p1.u[i] = (p0.u[i] + 0.5 * dt * (d0.du[i] + ds.du[i])).max(0.0);
            if integ {
                p1.rho[i] = p0.rho[i] + 0.5 * dt * (d0.drho[i] + ds.drho[i]);
            }
        }
        self.wrap(&mut p1);
        let d1 = self.eval(&p1);
        if !integ {
            p1.rho.clone_from(&d1.rho);
        }
        self.state.prev = Previous {
            acc: d0.acc,
            vel: p0.vel,
            du: d0.du,
            drho: d0.drho,
            dt,
        };
        self.state.particles = p1;
        self.state.derivs = d1;
    }

    /// Run until time `until` (T), calling `each` after every step.
    pub fn run_until(&mut self, until: f64, mut each: impl FnMut(&Sim)) {
        while self.state.t < until {
            self.step(until);
            each(self);
        }
    }

    /// (kinetic, thermal, potential) energy of the current state (M L² T⁻²).
    pub fn energies(&self) -> (f64, f64, f64) {
        energies(&self.state.particles, &self.state.derivs)
    }

    /// Remove particles where `keep[i]` is false and re-evaluate derivatives
    /// (used for escaping-particle removal at save points).
    pub fn remove(&mut self, keep: &[bool]) {
        if keep.iter().all(|&k| k) {
            return;
        }
        self.state.particles.retain(keep);
        let mut k = keep.iter();
        self.state.prev.acc.retain(|_| *k.next().unwrap());
        let mut k = keep.iter();
        self.state.prev.vel.retain(|_| *k.next().unwrap());
        let mut k = keep.iter();
        self.state.prev.du.retain(|_| *k.next().unwrap());
        let mut k = keep.iter();
        self.state.prev.drho.retain(|_| *k.next().unwrap());
        let p = self.state.particles.clone();
        self.state.derivs = self.eval(&p);
    }
}

/// Total linear momentum (M L T⁻¹) and angular momentum about the origin (M L² T⁻¹).
pub fn momenta(p: &Particles) -> ([f64; 3], [f64; 3]) {
    let mut lin = [0.0; 3];
    let mut ang = [0.0; 3];
    for i in 0..p.len() {
        let mv = scale(p.vel[i], p.mass[i]);
        lin = add(lin, mv);
        ang = add(ang, cross(p.pos[i], mv));
    }
    (lin, ang)
}
