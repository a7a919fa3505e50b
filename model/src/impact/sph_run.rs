//! The SPH run of a giant impact: the two bodies are built and relaxed (one unit of work
//! each), then the impact runs step by step, with the remnant analysis and the removal of
//! escaping particles at every output time. SI inside; masses in Earth masses and times in
//! hours in the impact's description ([`SphScene`], read from TOML by `scene::sph`).

use super::SphOutcome;
use crate::run::{Progress, RunError};
use crate::sph::analysis::{analyse, escaping_mask, Analysis};
use crate::sph::eos::TillotsonMaterial;
use crate::sph::integrate::{Sim, SimConfig, SimState};
use crate::sph::orbit::{ImpactGeometry, ImpactStart};
use crate::sph::setup::{
    build_body, envelope_gas, planet_config, BodySpec, GasEnvelope, Relaxed, ThermalModel,
};
use crate::sph::SphError;
use crate::units::{G_SI, M_EARTH_KG, YEAR_S};
use crate::validation::Invalid;
use crate::vec3::add;
use serde::{Deserialize, Serialize};

/// One body of an impact.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyInput {
    /// Mass, M⊕ (envelope included).
    pub mass_earth: f64,
    /// Core mass fraction.
    pub core_fraction: f64,
    /// Core material (Tillotson name: iron, …).
    #[serde(default = "iron")]
    pub core: TillotsonMaterial,
    /// Mantle material (dunite, granite, basalt, …).
    #[serde(default = "dunite")]
    pub mantle: TillotsonMaterial,
    /// Core temperature, K.
    #[serde(default = "t_core")]
    pub t_core: f64,
    /// Mantle temperature, K.
    #[serde(default = "t_mantle")]
    pub t_mantle: f64,
    /// Layer energies: "constant_u" (u = c_p T, thesis) or "cold_curve"
    /// (u = u_cold(ρ) + c_p T, WoMa's Tillotson planets).
    #[serde(default)]
    pub thermal: ThermalModel,
    /// Mass fraction of an ideal H/He gas envelope on the mantle (0: none).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub envelope_fraction: f64,
    /// Temperature at the envelope's base, K.
    #[serde(default = "t_envelope")]
    pub t_envelope: f64,
}

impl BodyInput {
    /// A bare iron/dunite body of `mass_earth` M⊕ with core mass fraction `core_fraction`,
    /// every other key at the scene file's default.
    pub fn new(mass_earth: f64, core_fraction: f64) -> BodyInput {
        BodyInput {
            mass_earth,
            core_fraction,
            core: iron(),
            mantle: dunite(),
            t_core: t_core(),
            t_mantle: t_mantle(),
            thermal: ThermalModel::default(),
            envelope_fraction: 0.0,
            t_envelope: t_envelope(),
        }
    }
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}
fn iron() -> TillotsonMaterial {
    TillotsonMaterial::Iron
}
fn dunite() -> TillotsonMaterial {
    TillotsonMaterial::Dunite
}
fn t_core() -> f64 {
    1800.0
}
fn t_mantle() -> f64 {
    1500.0
}
fn t_envelope() -> f64 {
    2000.0
}
fn separation() -> f64 {
    3.0
}
fn remove_factor() -> f64 {
    20.0
}

/// An SPH impact scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SphScene {
    /// Must be "sph".
    pub kind: String,
    /// Target body.
    pub target: BodyInput,
    /// Impactor body.
    pub impactor: BodyInput,
    /// Total particle count; split between the bodies by mass (equal particle mass).
    pub n_particles: usize,
    /// Impact speed in units of the mutual escape speed.
    pub v_over_vesc: f64,
    /// Impact angle, degrees (0 = head-on).
    pub angle_deg: f64,
    /// Start separation in units of r_coll.
    #[serde(default = "separation")]
    pub separation: f64,
    /// Simulated duration, hours.
    pub duration_h: f64,
    /// True: `duration_h` counts from first contact, not from the start.
    #[serde(default)]
    pub after_contact: bool,
    /// Output cadence, hours.
    pub output_every_h: f64,
    /// Escaping particles beyond this many largest-remnant radii are removed.
    #[serde(default = "remove_factor")]
    pub remove_beyond_radii: f64,
}

/// An SPH set-up error as a validation error on `prefix.field`.
fn located(prefix: &str, e: SphError) -> Invalid {
    let key = |f: &str| {
        if prefix.is_empty() {
            f.to_string()
        } else {
            format!("{prefix}.{f}")
        }
    };
    match e {
        SphError::Invalid {
            field,
            value,
            allowed,
        } => Invalid::new(key(&field), value, allowed),
        other => Invalid::new(key("body"), other, "a body the set-up can build"),
    }
}

impl SphScene {
    /// Checks every value; errors name the field, the value and the allowed range.
    pub fn validate(&self) -> Result<(), Invalid> {
        if self.kind != "sph" {
            return Err(Invalid::new("kind", format!("{:?}", self.kind), "\"sph\""));
        }
        for (name, b) in [("target", &self.target), ("impactor", &self.impactor)] {
            if !(b.mass_earth > 1e-6 && b.mass_earth <= 1e3) {
                return Err(Invalid::new(
                    format!("{name}.mass_earth"),
                    b.mass_earth,
                    "1e-6 < m <= 1000",
                ));
            }
            self.body_spec(b, 100)
                .validate()
                .map_err(|e| located(name, e))?;
        }
        if self.impactor.mass_earth > self.target.mass_earth {
            return Err(Invalid::new(
                "impactor.mass_earth",
                self.impactor.mass_earth,
                format!("<= target.mass_earth = {}", self.target.mass_earth),
            ));
        }
        if !(200..=20_000_000).contains(&self.n_particles) {
            return Err(Invalid::new("n_particles", self.n_particles, "200 ..= 2e7"));
        }
        self.geometry(1.0, 1.0)
            .validate()
            .map_err(|e| located("", e))?;
        if !(self.duration_h > 0.0 && self.duration_h <= 1000.0) {
            return Err(Invalid::new("duration_h", self.duration_h, "0 < d <= 1000"));
        }
        if !(self.output_every_h > 0.0 && self.output_every_h <= self.duration_h) {
            return Err(Invalid::new(
                "output_every_h",
                self.output_every_h,
                "0 < o <= duration_h",
            ));
        }
        if self.remove_beyond_radii.is_nan() || self.remove_beyond_radii < 2.0 {
            return Err(Invalid::new(
                "remove_beyond_radii",
                self.remove_beyond_radii,
                ">= 2",
            ));
        }
        Ok(())
    }

    /// Particle counts (target, impactor): equal particle mass.
    pub fn n_split(&self) -> (usize, usize) {
        let f = self.target.mass_earth / (self.target.mass_earth + self.impactor.mass_earth);
        let nt = ((self.n_particles as f64) * f).round() as usize;
        (nt, (self.n_particles - nt).max(50))
    }

    /// The body spec (SI: kg, K) of `b` with `n` particles.
    pub fn body_spec(&self, b: &BodyInput, n: usize) -> BodySpec {
        BodySpec {
            mass: b.mass_earth * M_EARTH_KG,
            core_fraction: b.core_fraction,
            core: b.core,
            mantle: b.mantle,
            t_core: b.t_core,
            t_mantle: b.t_mantle,
            n_particles: n,
            thermal: b.thermal,
            envelope: (b.envelope_fraction > 0.0).then_some(GasEnvelope {
                fraction: b.envelope_fraction,
                t_base: b.t_envelope,
            }),
        }
    }

    /// Both body specs, at their particle counts.
    pub fn body_specs(&self) -> [BodySpec; 2] {
        let (nt, ni) = self.n_split();
        [
            self.body_spec(&self.target, nt),
            self.body_spec(&self.impactor, ni),
        ]
    }

    /// Impact geometry for body radii `r_tar`, `r_imp` (m).
    pub fn geometry(&self, r_tar: f64, r_imp: f64) -> ImpactGeometry {
        ImpactGeometry {
            m_tar: self.target.mass_earth * M_EARTH_KG,
            m_imp: self.impactor.mass_earth * M_EARTH_KG,
            r_tar,
            r_imp,
            v_over_vesc: self.v_over_vesc,
            angle_deg: self.angle_deg,
            separation: self.separation,
        }
    }
}

/// The result of an SPH run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum SphResult {
    /// The impact has started: remnants, outcome and work.
    Impact(Box<SphImpactResult>),
    /// Still building the bodies.
    Setup {
        /// Always "sph".
        kind: String,
        /// Always "setup".
        stage: String,
    },
}

/// The result of an SPH impact at its last output (masses M⊕, time s).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SphImpactResult {
    /// Always "sph".
    pub kind: String,
    /// Simulated time since the start, s.
    pub t_s: f64,
    /// Particles left (escapers far away are removed).
    pub n_particles: usize,
    /// Largest remnant, M⊕.
    pub largest_mass_earth: f64,
    /// Second remnant, M⊕.
    pub second_mass_earth: f64,
    /// Unbound mass, M⊕.
    pub escaping_mass_earth: f64,
    /// Disc around the largest remnant, M⊕.
    pub disc_mass_earth: f64,
    /// The remnant analysis (SI).
    pub analysis: Analysis,
    /// The outcome handed back to a formation run.
    pub outcome: Option<SphOutcome>,
    /// Work done.
    pub work: SphWork,
}

/// Work done by an SPH run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SphWork {
    /// Time steps.
    pub steps: u64,
    /// Derivative evaluations.
    pub evaluations: u64,
    /// Evaluations × particles.
    pub particle_updates: f64,
    /// Escaping particles removed.
    pub removed: u64,
}

/// The impact stage of a run: the simulation (SI) and bookkeeping, all serialisable.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ImpactStage {
    /// The simulation: configuration and state.
    pub sim: Sim,
    /// The start geometry (barycentric, SI).
    pub start: ImpactStart,
    /// Particles with id below this come from the target.
    pub n_target: u64,
    /// End time, s after the start.
    pub t_end: f64,
    /// Outputs done so far.
    pub k_out: u64,
    /// Particles removed as escaping.
    pub removed: u64,
    /// Particle updates so far (derivative evaluations × particles).
    pub updates: f64,
    /// Analysis at the last output.
    pub last: Analysis,
}

/// The resumable state of an SPH scene.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SphRun {
    scene: SphScene,
    /// Relaxed bodies so far (target, then impactor).
    bodies: Vec<Relaxed>,
    impact: Option<Box<ImpactStage>>,
}

fn sph_err(e: impl std::fmt::Display) -> RunError {
    RunError::Numerical(format!("sph: {e}"))
}

impl SphRun {
    /// The initial run of `scene` (bodies not yet built).
    pub fn new(scene: SphScene) -> SphRun {
        SphRun {
            scene,
            bodies: Vec::new(),
            impact: None,
        }
    }

    /// The run's scene.
    pub fn scene(&self) -> &SphScene {
        &self.scene
    }

    /// A run whose bodies are already relaxed (e.g. from a cache): target, impactor.
    pub fn with_bodies(scene: &SphScene, target: Relaxed, impactor: Relaxed) -> SphRun {
        SphRun {
            scene: scene.clone(),
            bodies: vec![target, impactor],
            impact: None,
        }
    }

    /// A run resumed from a saved simulation state (e.g. an HDF5 snapshot). The outputs
    /// already done follow from the state's time.
    pub fn from_state(
        scene: &SphScene,
        cfg: SimConfig,
        state: SimState,
        start: ImpactStart,
        n_target: u64,
    ) -> Result<SphRun, RunError> {
        let sim = Sim::resume(cfg, state).map_err(sph_err)?;
        let every = scene.output_every_h * 3600.0;
        let k_out = (sim.state.t / every + 1e-9).floor() as u64;
        let last = analysis_of(&sim, n_target);
        Ok(SphRun {
            scene: scene.clone(),
            bodies: Vec::new(),
            impact: Some(Box::new(ImpactStage {
                t_end: end_time(scene, &start),
                sim,
                start,
                n_target,
                k_out,
                removed: 0,
                updates: 0.0,
                last,
            })),
        })
    }

    /// The impact stage, once the bodies are built.
    pub fn impact(&self) -> Option<&ImpactStage> {
        self.impact.as_deref()
    }

    /// True once the end time is reached.
    pub fn done(&self) -> bool {
        self.impact
            .as_ref()
            .is_some_and(|s| s.sim.state.t >= s.t_end)
    }

    /// One unit of work: relax a body, assemble the impact, or take one SPH step. Returns the
    /// analysis when the step reached an output time (before escaping particles go).
    pub fn step(&mut self) -> Result<Option<Analysis>, RunError> {
        let Some(stage) = self.impact.as_deref_mut() else {
            if self.bodies.len() < 2 {
                let spec = &self.scene.body_specs()[self.bodies.len()];
                self.bodies.push(build_body(spec).map_err(sph_err)?);
            } else {
                self.impact = Some(Box::new(assemble(&self.scene, &self.bodies)?));
                self.bodies.clear();
            }
            return Ok(None);
        };
        if stage.sim.state.t >= stage.t_end {
            return Ok(None);
        }
        let every = self.scene.output_every_h * 3600.0;
        let next = ((stage.k_out + 1) as f64 * every).min(stage.t_end);
        let sim = &mut stage.sim;
        let n = sim.state.particles.len() as f64;
        let e0 = sim.state.evaluations;
        sim.step(next);
        stage.updates += (sim.state.evaluations - e0) as f64 * n;
        let mut out = None;
        if sim.state.t >= next {
            stage.k_out += 1;
            let a = analysis_of(sim, stage.n_target);
            let keep = escaping_mask(
                &sim.state.particles,
                &a,
                G_SI,
                self.scene.remove_beyond_radii,
            );
            let nrem = keep.iter().filter(|&&x| !x).count();
            if nrem > 0 {
                sim.remove(&keep);
                stage.removed += nrem as u64;
            }
            stage.last = a.clone();
            out = Some(a);
        }
        Ok(out)
    }

    /// Advance by at most `max_steps` units of work.
    pub fn advance(&mut self, max_steps: u64) -> Result<Progress, RunError> {
        for _ in 0..max_steps.max(1) {
            if self.done() {
                break;
            }
            self.step()?;
        }
        Ok(self.progress())
    }

    /// Where the run stands; times in yr (the scene-wide unit).
    pub fn progress(&self) -> Progress {
        match &self.impact {
            Some(s) => Progress {
                t: s.sim.state.t / YEAR_S,
                t_end: s.t_end / YEAR_S,
                done: s.sim.state.t >= s.t_end,
            },
            None => Progress {
                t: 0.0,
                t_end: self.scene.duration_h * 3600.0 / YEAR_S,
                done: false,
            },
        }
    }

    /// The outcome in formation terms (remnants in M⊕, the contact frame), once assembled.
    pub fn outcome(&self) -> Option<SphOutcome> {
        let s = self.impact.as_deref()?;
        Some(SphOutcome::from_analysis(&self.scene, s))
    }

    /// The result: the remnants at the last output, the outcome and the work done.
    pub fn result(&self) -> SphResult {
        let Some(s) = self.impact.as_deref() else {
            return SphResult::Setup {
                kind: "sph".into(),
                stage: "setup".into(),
            };
        };
        let a = &s.last;
        SphResult::Impact(Box::new(SphImpactResult {
            kind: "sph".into(),
            t_s: s.sim.state.t,
            n_particles: s.sim.state.particles.len(),
            largest_mass_earth: a.largest.mass / M_EARTH_KG,
            second_mass_earth: a.second.mass / M_EARTH_KG,
            escaping_mass_earth: a.escaping_mass / M_EARTH_KG,
            disc_mass_earth: a.largest.disc_mass / M_EARTH_KG,
            analysis: a.clone(),
            outcome: self.outcome(),
            work: SphWork {
                steps: s.sim.state.step,
                evaluations: s.sim.state.evaluations,
                particle_updates: s.updates,
                removed: s.removed,
            },
        }))
    }
}

/// End time of the run, s after the start.
fn end_time(scene: &SphScene, start: &ImpactStart) -> f64 {
    let d = scene.duration_h * 3600.0;
    if scene.after_contact {
        d - start.t0
    } else {
        d
    }
}

/// The two relaxed bodies on their incoming orbit, barycentric.
fn assemble(scene: &SphScene, bodies: &[Relaxed]) -> Result<ImpactStage, RunError> {
    let (bt, bi) = (&bodies[0], &bodies[1]);
    let st = scene
        .geometry(bt.radius, bi.radius)
        .start(G_SI)
        .map_err(sph_err)?;
    let mut p = bt.particles.clone();
    let n_tar = p.len() as u64;
    for i in 0..p.len() {
        p.pos[i] = add(p.pos[i], st.r_tar);
        p.vel[i] = add(p.vel[i], st.v_tar);
    }
    let mut q = bi.particles.clone();
    for i in 0..q.len() {
        q.pos[i] = add(q.pos[i], st.r_imp);
        q.vel[i] = add(q.vel[i], st.v_imp);
        q.id[i] += n_tar;
    }
    p.extend(&q);
    let mut cfg = planet_config(
        &[
            scene.target.core,
            scene.target.mantle,
            scene.impactor.core,
            scene.impactor.mantle,
        ],
        bt.softening.min(bi.softening),
    );
    if scene.target.envelope_fraction > 0.0 || scene.impactor.envelope_fraction > 0.0 {
        cfg.materials.push(envelope_gas());
    }
    // Cap h at the target radius so stray particles cannot make the neighbour search global
    // (the pathology of [E17 §6.2.7]).
    cfg.hydro.h_max = bt.radius;
    let sim = Sim::new(cfg, p, 0.0).map_err(sph_err)?;
    let last = analysis_of(&sim, n_tar);
    Ok(ImpactStage {
        t_end: end_time(scene, &st),
        sim,
        start: st,
        n_target: n_tar,
        k_out: 0,
        removed: 0,
        updates: 0.0,
        last,
    })
}

/// The remnant analysis of the current state.
pub fn analysis_of(sim: &Sim, n_target: u64) -> Analysis {
    let s = &sim.state;
    analyse(
        s.t,
        &s.particles,
        &s.derivs.pot,
        sim.energies(),
        &sim.eos,
        G_SI,
        n_target,
    )
}
