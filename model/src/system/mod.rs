//! The formation driver: one planetary system through time. The gas and planetesimal disc,
//! every planet's growth, migration and damping, and the N-body with collisions are coupled
//! in formation steps ([E17 §2.1, ch. 3]; order and criteria: decisions F1–F3):
//!
//! 1. choose the step Δt (10–1e4 yr, [`steps`]);
//! 2. grow every planet over Δt in the disc as it is at t (solids, envelope, gas limit);
//! 3. advance the disc over Δt with the planets' sinks, and give each planet exactly what the
//!    disc gave (so the mass budget closes);
//! 4. compute τ_mig, τ_e, τ_i, held fixed over the step: the mean of their rates at the
//!    start and at the predicted end (new masses, new disc), second order in Δt (F19);
//! 5. run the N-body over Δt at those fixed masses, resolving collisions with the chosen
//!    outcome model; remnants update the planets' cores and envelopes;
//! 6. hand the osculating a, e, i back to the planets.
//!
//! The driver advances in bounded slices (the N-body part can be cut anywhere between its own
//! steps), and its whole state serialises, so a resumed run is bit-identical.

pub mod budget;
mod collisions;
mod config;
mod detection;
#[cfg(test)]
mod edge_tests;
mod grow;
mod physics;
mod records;
mod result;
pub mod steps;
#[cfg(test)]
mod tests;
pub mod tracks;

use crate::collision::CollisionModel;
use crate::disc::{Disc, DiscParams, Forcing};
use crate::impact::{ImpactRequest, Resolution, SphHandOff, SphPolicy};
use crate::migration;
use crate::nbody::elements::{self, Elements};
use crate::nbody::simulation::Simulation;
use crate::nbody::{averaged, inner_edge, kepler};
use crate::nbody::{
    Body, Damping, Envelope, EventKind, Integrate, Integrator, NbodyRun, SphNote, Star,
};
use crate::planet::growth::{Params as GrowthParams, Planet, M_EARTH_G};
use crate::planet::track::Phase;
use crate::run::{Progress, RunError};
use crate::units::{AU_CM, G_AU_MSUN_YR, M_SUN_G};
use budget::Budget;
use serde::{Deserialize, Serialize};
use std::time::Instant;
use steps::StepControl;
use tracks::Tracks;

pub use config::{
    Config, Embryo, NbodyConfig, DEFAULT_CONTINUATION, DEFAULT_DT_FRACTION, LIFETIME_GUESS, T_MAX,
};
pub use detection::DetectionRadius;
/// Which parts run: the population spec's toggles, one type for both (a part switched off is
/// never built or evaluated).
pub use physics::Physics;
pub use records::{CollisionRecord, Fate, PlanetRecord, Skips, Timing};
pub use result::FormationResult;

use collisions::record;
use grow::grow;

/// Where the current formation step stands (a slice may end inside the N-body part).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
enum StepState {
    /// Between steps.
    Idle,
    /// Growth and disc done; the bodies move to `t_target` yr along `path`.
    Nbody {
        t_target: f64,
        #[serde(default)]
        path: Path,
    },
}

/// How the bodies move over one formation step: chosen once at the step's start from the
/// state then, so that where a slice ends (a checkpoint, an SPH hand-off) never changes the
/// arithmetic (decision N17).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
enum Path {
    /// The N-body integrator.
    #[default]
    Nbody,
    /// One body without disc forces: its Kepler orbit.
    Kepler,
    /// One body under disc forces: the orbit-averaged laws of the forces.
    Averaged,
}

/// A resumable formation run.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SystemRun {
    config: Config,
    /// Time, yr.
    t: f64,
    /// The disc; None once dispersed (dropped then, nothing evolves it any more).
    disc: Option<Box<Disc>>,
    /// Disc lifetime, yr (set at dispersal).
    disc_lifetime: Option<f64>,
    /// Live planets, in the N-body's body order by name.
    planets: Vec<(String, Planet)>,
    nbody: NbodyRun<SphHandOff>,
    /// Collision events of `nbody` already handled.
    events_seen: usize,
    records: Vec<PlanetRecord>,
    collisions: Vec<CollisionRecord>,
    budget: Budget,
    skips: Skips,
    steps: u64,
    state: StepState,
    stop: Option<String>,
    /// |d ln M_gas/dt| over the last step, yr⁻¹ (for the step control).
    gas_rate: Option<f64>,
    /// Time the disc was found dispersed, yr.
    t_dispersed: Option<f64>,
    tracks: Tracks,
    #[serde(skip)]
    timing: Timing,
    /// Tests only: disc forces prescribed in place of the migration model's (a set-up
    /// without the disc's own torque structure).
    #[cfg(test)]
    #[serde(skip)]
    prescribed: Option<Damping>,
}

/// The disc's time scales of planet `p` placed at `a` AU (None outside the disc grid), for
/// the N-body's disc forces and the migration step limit.
fn timescales_at(
    disc: &Disc,
    params: &migration::Params,
    m_star: f64,
    p: &Planet,
    a: f64,
) -> Result<Option<migration::Timescales>, crate::validation::Invalid> {
    let Some(local) = disc.local(a) else {
        return Ok(None);
    };
    let input = migration::Input {
        m_planet: p.m_total() / M_SUN_G,
        m_star,
        a,
        e: p.e,
        i: p.i,
        local,
    };
    migration::timescales(&input, params).map(Some)
}

fn numerical(e: impl std::fmt::Display) -> RunError {
    RunError::Numerical(e.to_string())
}

impl SystemRun {
    /// The initial run of `config`. Errors when an embryo lies outside the disc grid.
    pub fn new(mut config: Config) -> Result<SystemRun, RunError> {
        let ph = config.physics.clone();
        config.growth.solid_accretion = ph.solid_accretion;
        config.growth.gas_accretion = ph.gas_accretion;
        let disc = Disc::new(config.disc.clone()).map_err(numerical)?;
        let m_star = config.disc.m_star;
        let mut planets = Vec::new();
        let mut bodies = Vec::new();
        let mut records = Vec::new();
        for em in &config.embryos {
            let planet = Planet::new(
                &config.growth,
                &disc,
                em.mass * M_EARTH_G,
                em.a,
                em.e,
                em.inc,
                false,
            )
            .map_err(|e| numerical(format!("embryo {}: {e}", em.name)))?;
            let m = planet.m_total() / M_SUN_G;
            let el = Elements {
                a: em.a,
                e: em.e,
                inc: em.inc,
                omega_node: em.node,
                omega_peri: em.peri,
                mean_anomaly: em.mean_anomaly,
            };
            let (x, v) = elements::to_cartesian(G_AU_MSUN_YR * (m_star + m), &el);
            bodies.push(Body {
                name: em.name.clone(),
                mass: m,
                // Collisions off: point masses, which the contact search never looks at.
                radius: if ph.collisions {
                    config.nbody.detection_radius.radius(&planet) / AU_CM
                } else {
                    0.0
                },
                x,
                v,
                damping: Damping::default(),
            });
            records.push(record(&em.name, &planet, 0.0, None));
            planets.push((em.name.clone(), planet));
        }
        let star = Star {
            mass: m_star,
            radius: config.star_radius,
        };
        let mut sim = Simulation::new(
            star,
            bodies,
            config.nbody.integrator.clone(),
            config.nbody.r_eject,
            0.0,
        );
        sim.broad_phase = config.skips;
        let parts_not_built = [
            ("migration", ph.migration),
            ("damping", ph.damping),
            ("solid_accretion", ph.solid_accretion),
            ("gas_accretion", ph.gas_accretion),
            ("collisions", ph.collisions),
        ]
        .iter()
        .filter(|(_, on)| !on)
        .map(|(name, _)| name.to_string())
        .collect();
        let skips = Skips {
            enabled: config.skips,
            parts_not_built,
            ..Skips::default()
        };
        let mut tracks = Tracks::new();
        for r in &records {
            tracks.push(r);
        }
        tracks.sample_disc(|| disc.profile(), 0.0, true);
        let embryo_mass: f64 = planets.iter().map(|(_, p)| p.m_total() / M_SUN_G).sum();
        let budget = Budget::new(&disc, embryo_mass);
        Ok(SystemRun {
            nbody: NbodyRun {
                t_end: 0.0,
                sim,
                events: Vec::new(),
                collision_model: config.nbody.collision_model,
                envelopes: Default::default(),
                collide_seconds: 0.0,
                hook: SphHandOff {
                    sph: config.nbody.sph.clone(),
                    pending: None,
                    impacts: Vec::new(),
                },
            },
            config,
            t: 0.0,
            disc: Some(Box::new(disc)),
            disc_lifetime: None,
            planets,
            events_seen: 0,
            records,
            collisions: Vec::new(),
            budget,
            skips,
            steps: 0,
            state: StepState::Idle,
            stop: None,
            gas_rate: None,
            t_dispersed: None,
            tracks,
            timing: Timing::default(),
            #[cfg(test)]
            prescribed: None,
        })
    }

    /// The run's configuration (physics toggles folded into the growth parameters).
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// The planets' tracks and the disc snapshots so far.
    pub fn tracks(&self) -> &Tracks {
        &self.tracks
    }

    /// The N-body integrator with its counters (benchmarks).
    pub fn integrator(&self) -> &Integrator {
        &self.nbody.sim.integrator
    }

    /// Wall time by component since this value was built or deserialised, s.
    pub fn timing(&self) -> &Timing {
        &self.timing
    }

    /// Why the run ended (None while running): "t_end", "dispersal+continuation", "t_max".
    pub fn end_reason(&self) -> Option<&str> {
        self.stop.as_deref()
    }

    /// Disc lifetime, yr (None while the disc lasts).
    pub fn disc_lifetime(&self) -> Option<f64> {
        self.disc_lifetime
    }

    /// The end time and its reason, once known: `t_end`, dispersal + continuation, or
    /// [`T_MAX`] while the disc lasts and no `t_end` is set.
    fn end(&self) -> (f64, &'static str) {
        match (self.config.t_end, self.t_dispersed) {
            (Some(t), _) => (t, "t_end"),
            (None, Some(td)) => (
                (td + self.config.continuation).min(T_MAX),
                "dispersal+continuation",
            ),
            (None, None) => (T_MAX, "t_max"),
        }
    }

    /// The end time for progress bars, yr: the end once known, otherwise the time the gas
    /// mass reaches 1e-6 M_sun at the last step's loss rate (before any step:
    /// [`LIFETIME_GUESS`]) plus the continuation; finite, ≥ t.
    pub fn t_end_estimate(&self) -> f64 {
        if self.config.t_end.is_some() || self.t_dispersed.is_some() {
            return self.end().0;
        }
        let to_go = match (&self.disc, self.gas_rate) {
            (Some(d), Some(rate)) if rate > 0.0 && d.gas_mass() > 0.0 => {
                libm::log(d.gas_mass() / crate::disc::DISPERSAL_MASS).max(0.0) / rate
            }
            _ => (LIFETIME_GUESS - self.t).max(0.0),
        };
        (self.t + to_go + self.config.continuation).min(T_MAX)
    }

    /// Time, yr.
    pub fn time(&self) -> f64 {
        self.t
    }

    /// Formation steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Every body that ever existed, with its last state and fate.
    pub fn records(&self) -> &[PlanetRecord] {
        &self.records
    }

    /// The collisions so far.
    pub fn collisions(&self) -> &[CollisionRecord] {
        &self.collisions
    }

    /// The mass budget now, M_sun.
    pub fn budget(&self) -> budget::Report {
        let planets: Vec<f64> = self
            .planets
            .iter()
            .map(|(_, p)| p.m_total() / M_SUN_G)
            .collect();
        self.budget.report(self.disc.as_deref(), &planets)
    }

    /// What was skipped.
    pub fn skips(&self) -> Skips {
        let mut s = self.skips.clone();
        s.far_pairs = self.nbody.sim.narrow_phase_skipped;
        s.far_pairs_missed = self.nbody.sim.contacts_missed;
        s
    }

    /// Advances by at most `max_steps` units of work (formation steps plus N-body steps);
    /// done at `t_end`.
    pub fn advance(&mut self, max_steps: u64) -> Result<Progress, RunError> {
        let start = Instant::now();
        let parts = self.timing.total();
        let mut budget = max_steps.max(1);
        // A collision parked for SPH stops all work until it is resolved.
        while self.stop.is_none() && budget > 0 && self.nbody.hook.pending.is_none() {
            match self.state {
                StepState::Idle => {
                    let (t_end, reason) = self.end();
                    if self.t >= t_end {
                        self.stop = Some(reason.into());
                        self.tracks.sample_planets(self.t, &self.records, true);
                        if let Some(d) = &self.disc {
                            self.tracks.sample_disc(|| d.profile(), self.t, true);
                        }
                        break;
                    }
                    self.begin_step(t_end)?;
                    budget -= 1;
                }
                StepState::Nbody { t_target, path } => {
                    let used = self.run_nbody(t_target, path, budget)?;
                    budget -= used.min(budget);
                }
            }
        }
        let measured = self.timing.total() - parts;
        self.timing.other += (start.elapsed().as_secs_f64() - measured).max(0.0);
        Ok(Progress {
            t: self.t,
            t_end: self.t_end_estimate(),
            done: self.stop.is_some(),
        })
    }

    /// Steps 1–4: growth, disc and time scales; leaves the N-body part pending.
    fn begin_step(&mut self, t_end: f64) -> Result<(), RunError> {
        let ph = self.config.physics.clone();
        let growing = ph.solid_accretion || ph.gas_accretion;
        let gas_before = self.disc.as_ref().map(|d| d.gas_mass());
        let dt = self.config.steps.choose(
            self.t,
            t_end,
            self.disc.is_some() && growing,
            self.gas_rate,
            &self.planets,
            &self.nbody.sim,
        );
        let m_star = self.config.disc.m_star;
        let dt = match &self.disc {
            // f_mig = ∞ (benchmarks only; scenes take (0, 1]): no migration limit at all.
            Some(disc) if ph.migration && self.config.steps.f_mig.is_finite() => {
                let start = Instant::now();
                let (planets, params) = (&self.planets, &self.config.migration);
                let r_in = self.config.disc.r_in;
                let dt = self.config.steps.migration_limit(dt, planets, |k, a| {
                    // The time scale the forces apply: τ_a / s(a) in the taper zone, none
                    // inside r_in (F19), so a planet parked at the edge is not pinned.
                    let s = inner_edge::taper(a, r_in);
                    let ts = timescales_at(disc, params, m_star, &planets[k].1, a);
                    ts.map(|ts| ts.map(|ts| ts.tau_a / s).filter(|_| s > 0.0))
                        .map_err(|e| numerical(format!("migration of {}: {e}", planets[k].0)))
                })?;
                self.timing.migration += start.elapsed().as_secs_f64();
                dt
            }
            _ => dt,
        };
        // The disc forces at the step's start (planets and disc at t): the first stage of
        // the step's second-order update (F19).
        let forces0 = self.disc_forces(|_, p| p.a)?;
        let dt = match self.disc.as_deref_mut() {
            Some(disc) if growing => grow(
                &self.config.growth,
                disc,
                &mut self.planets,
                dt,
                &mut self.timing,
            )?,
            Some(disc) => {
                // The whole step in the disc's own sub-steps (one `step_until` call takes only
                // one of them, which left the disc behind the run's time).
                let start = Instant::now();
                disc.advance(dt, &Forcing::default());
                self.timing.disc += start.elapsed().as_secs_f64();
                dt
            }
            None => {
                self.skips.after_dispersal += 1;
                dt
            }
        };
        // A step to the end lands on it exactly (t + (t_end − t) may miss it by an ulp).
        let t_target = if dt >= t_end - self.t {
            t_end
        } else {
            self.t + dt
        };
        if let (Some(m0), Some(disc)) = (gas_before, &self.disc) {
            self.gas_rate = Some(((m0 - disc.gas_mass()) / (m0 * dt)).abs());
        }
        // The second stage at the predicted end (planets and disc at t + Δt, the orbit moved
        // by the start's forces), and the forces held over the step: the mean of the two stages' rates
        // (Heun), so the step's migration is second order in Δt (F19). The N-body and the
        // lone-body laws both apply these.
        let dt_step = t_target - self.t;
        let damping: Vec<Damping> = match forces0 {
            Some(forces0) => {
                // The predictor: the start's forces over the whole step by the lone-body
                // laws (the taper zone included).
                let predicted = |k: usize, p: &Planet| {
                    let mu = G_AU_MSUN_YR * (m_star + p.m_total() / M_SUN_G);
                    let orbit = averaged::Orbit {
                        a: p.a,
                        e: p.e,
                        inc: p.i,
                    };
                    averaged::evolve(orbit, &forces0[k], mu, dt_step).0.a
                };
                let forces1 = self
                    .disc_forces(predicted)?
                    .expect("the disc was there at the step's start");
                forces0
                    .iter()
                    .zip(&forces1)
                    .map(|(d0, d1)| steps::mean_forces(d0, d1))
                    .collect()
            }
            None => vec![Damping::default(); self.planets.len()],
        };
        let collisions = ph.collisions;
        let detection = self.config.nbody.detection_radius;
        // Masses, radii and disc forces are fixed over the N-body part [E17 §4.1].
        let planets = &self.planets;
        self.nbody.sim.update_bodies(|bodies| {
            for (b, ((_, p), d)) in bodies.iter_mut().zip(planets.iter().zip(&damping)) {
                b.mass = p.m_total() / M_SUN_G;
                b.radius = if collisions {
                    detection.radius(p) / AU_CM
                } else {
                    0.0
                };
                b.damping = *d;
            }
        });
        self.nbody.envelopes = self
            .planets
            .iter()
            .filter(|(_, p)| p.m_env > 0.0)
            .map(|(name, p)| {
                (
                    name.clone(),
                    Envelope {
                        mass: p.m_env / M_SUN_G,
                        binding_energy: p.structure.as_ref().map(|s| {
                            // erg → M_sun AU² yr⁻².
                            let unit = M_SUN_G * AU_CM * AU_CM
                                / (crate::units::YEAR_S * crate::units::YEAR_S);
                            s.binding_energy / unit
                        }),
                    },
                )
            })
            .collect();
        self.set_hybrid_step();
        let path = self.choose_path(t_target);
        self.state = StepState::Nbody { t_target, path };
        Ok(())
    }

    /// Each planet's disc forces with the disc and planets as they are now, at the a (AU)
    /// that `at` gives planet k (None without a disc or with migration and damping off).
    fn disc_forces(
        &mut self,
        at: impl Fn(usize, &Planet) -> f64,
    ) -> Result<Option<Vec<Damping>>, RunError> {
        let ph = &self.config.physics;
        let (mig, damp) = (ph.migration, ph.damping);
        let Some(disc) = self.disc.as_deref().filter(|_| mig || damp) else {
            return Ok(None);
        };
        let start = Instant::now();
        let (m_star, r_in) = (self.config.disc.m_star, self.config.disc.r_in);
        let forces = self
            .planets
            .iter()
            .enumerate()
            .map(|(k, (name, p))| {
                let a = at(k, p);
                // Tests may prescribe the forces; inside the inner edge there are none.
                #[cfg(test)]
                if let (Some(d), Some(_)) = (self.prescribed, disc.local(a)) {
                    return Ok(d);
                }
                timescales_at(disc, &self.config.migration, m_star, p, a)
                    .map(|ts| {
                        let d = ts.map(|ts| ts.damping()).unwrap_or_default();
                        Damping {
                            tau_a: d.tau_a.filter(|_| mig),
                            tau_e: d.tau_e.filter(|_| damp),
                            tau_i: d.tau_i.filter(|_| damp),
                            inner_edge: Some(r_in),
                        }
                    })
                    .map_err(|e| numerical(format!("migration of {name}: {e}")))
            })
            .collect::<Result<Vec<_>, _>>()?;
        self.timing.migration += start.elapsed().as_secs_f64();
        Ok(Some(forces))
    }

    /// The hybrid step for this formation step: `dt_fraction` of the shortest current
    /// pericentre passage time 2π √(q³/μ) (q = a(1 − e); |r| for an unbound body), fixed
    /// within the step (decision N13).
    fn set_hybrid_step(&mut self) {
        let Some(f) = self.config.nbody.dt_fraction else {
            return;
        };
        let sim = &mut self.nbody.sim;
        let Integrator::Hybrid(h) = &mut sim.integrator else {
            return;
        };
        let m_star = sim.star.mass;
        let shortest = sim
            .bodies
            .iter()
            .map(|b| passage_time(G_AU_MSUN_YR * (m_star + b.mass), b.x, b.v))
            .fold(f64::INFINITY, f64::min);
        if shortest.is_finite() && shortest > 0.0 {
            h.dt = f * shortest;
        }
    }

    /// How the bodies move over the step to `t_target` (decided here, at its start).
    fn choose_path(&self, t_target: f64) -> Path {
        let sim = &self.nbody.sim;
        if !self.config.skips || sim.bodies.len() != 1 {
            return Path::Nbody;
        }
        if sim.bodies[0].damping.is_none() {
            if self.kepler_safe() {
                return Path::Kepler;
            }
            return Path::Nbody;
        }
        match self.averaged_end(t_target) {
            Some(_) => Path::Averaged,
            None => Path::Nbody,
        }
    }

    /// The lone body's state at `t_target` by the orbit-averaged laws of its disc forces,
    /// when its orbit stays between the star and the ejection distance; None otherwise.
    fn averaged_end(&self, t_target: f64) -> Option<(crate::vec3::Vec3, crate::vec3::Vec3)> {
        let sim = &self.nbody.sim;
        let b = &sim.bodies[0];
        let mu = G_AU_MSUN_YR * (sim.star.mass + b.mass);
        let el = elements::from_cartesian(mu, b.x, b.v);
        let start = averaged::Orbit {
            a: el.a,
            e: el.e,
            inc: el.inc,
        };
        if !(el.e < 1.0 && el.a > 0.0) {
            return None;
        }
        let (end, phase) = averaged::evolve(start, &b.damping, mu, t_target - sim.t);
        let safe = |o: &averaged::Orbit| {
            o.e < 1.0 && o.a * (1.0 - o.e) > sim.star.radius && o.a * (1.0 + o.e) < sim.r_eject
        };
        if !(safe(&start) && safe(&end)) {
            return None;
        }
        let el = Elements {
            a: end.a,
            e: end.e,
            inc: end.inc,
            mean_anomaly: libm::fmod(el.mean_anomaly + phase, std::f64::consts::TAU),
            ..el
        };
        Some(elements::to_cartesian(mu, &el))
    }

    /// Step 5–6: the bodies to `t_target` along `path`, the N-body within `budget` steps;
    /// returns the steps used.
    fn run_nbody(&mut self, t_target: f64, path: Path, budget: u64) -> Result<u64, RunError> {
        let n = self.nbody.sim.bodies.len();
        let used = if n == 0 {
            self.skips.no_bodies += 1;
            self.nbody.sim.t = t_target;
            1
        } else if path != Path::Nbody {
            let h = self.nbody.sim.integrator.dt();
            if h > 0.0 {
                self.skips.single_body_steps_saved +=
                    libm::ceil((t_target - self.nbody.sim.t) / h) as u64;
            }
            let end = if path == Path::Kepler {
                // One body, no disc force, an orbit that neither reaches the star nor the
                // ejection distance: the Kepler orbit is exact.
                self.skips.single_body += 1;
                let sim = &self.nbody.sim;
                let b = &sim.bodies[0];
                let mu = G_AU_MSUN_YR * (sim.star.mass + b.mass);
                kepler::propagate(mu, b.x, b.v, t_target - sim.t)
            } else {
                self.skips.single_body_averaged += 1;
                self.averaged_end(t_target)
                    .expect("the averaged path was chosen from this state")
            };
            let sim = &mut self.nbody.sim;
            (sim.bodies[0].x, sim.bodies[0].v) = end;
            sim.t = t_target;
            1
        } else {
            self.nbody.t_end = t_target;
            let before = self.nbody.sim.steps;
            let start = Instant::now();
            let collide0 = self.nbody.collide_seconds;
            let p = self.nbody.advance(budget)?;
            let collide = self.nbody.collide_seconds - collide0;
            self.timing.nbody += start.elapsed().as_secs_f64() - collide;
            let start = Instant::now();
            self.handle_events();
            self.timing.collisions += collide + start.elapsed().as_secs_f64();
            let used = (self.nbody.sim.steps - before).max(1);
            if !p.done || self.nbody.hook.pending.is_some() {
                return Ok(used);
            }
            used
        };
        self.finish_step(t_target);
        Ok(used)
    }

    /// True when the single body's Kepler orbit stays between the star and the ejection
    /// distance, so no event can happen on it.
    fn kepler_safe(&self) -> bool {
        let sim = &self.nbody.sim;
        let b = &sim.bodies[0];
        let el = elements::from_cartesian(G_AU_MSUN_YR * (sim.star.mass + b.mass), b.x, b.v);
        el.e < 1.0 && el.a * (1.0 - el.e) > sim.star.radius && el.a * (1.0 + el.e) < sim.r_eject
    }

    /// The end of a step: osculating elements back to the planets, dispersal check.
    fn finish_step(&mut self, t_target: f64) {
        let m_star = self.config.disc.m_star;
        for b in &self.nbody.sim.bodies {
            if let Some((_, p)) = self.planets.iter_mut().find(|(n, _)| *n == b.name) {
                let el = elements::from_cartesian(G_AU_MSUN_YR * (m_star + b.mass), b.x, b.v);
                if el.e < 1.0 && el.a > 0.0 {
                    p.a = el.a;
                    p.e = el.e;
                    p.i = el.inc;
                }
                p.t = t_target;
            }
        }
        self.t = t_target;
        self.steps += 1;
        self.state = StepState::Idle;
        let close_in = inner_edge::zone_outer(self.config.disc.r_in);
        for (name, p) in self.planets.clone() {
            let fate = if p.a <= close_in {
                Fate::CloseIn
            } else {
                Fate::Survived
            };
            self.update_record(&name, &p, t_target, fate);
        }
        self.tracks.sample_planets(self.t, &self.records, false);
        if let Some(disc) = &self.disc {
            self.tracks.sample_disc(|| disc.profile(), self.t, false);
            if disc.dispersed() && self.t_dispersed.is_none() {
                self.disc_lifetime = disc.lifetime().or(Some(self.t));
                self.t_dispersed = Some(self.t);
                if self.config.skips {
                    // The last disc state, then the disc is dropped: nothing evolves it.
                    self.tracks.sample_disc(|| disc.profile(), self.t, true);
                    self.budget.freeze_disc(disc);
                    self.disc = None;
                }
            }
        }
    }

    /// The deterministic result.
    pub fn result(&self) -> FormationResult {
        FormationResult {
            kind: "formation".into(),
            t: self.t,
            t_end: self.config.t_end,
            continuation: self.config.continuation,
            end_reason: self.stop.clone(),
            steps: self.steps,
            disc_lifetime: self.disc_lifetime,
            planets: self.records.clone(),
            collisions: self.collisions.clone(),
            budget: self.budget(),
            skips: self.skips(),
            nbody_steps: self.nbody.sim.steps,
            detection_radius: self.config.nbody.detection_radius,
        }
    }
}

/// The time scale of a body's closest approach to the star, yr: 2π √(q³/μ) at its pericentre
/// q = a(1 − e) (the period for a circular orbit), or at its distance now when unbound;
/// `mu` = G(M_* + m) in AU³ yr⁻².
fn passage_time(mu: f64, x: crate::vec3::Vec3, v: crate::vec3::Vec3) -> f64 {
    let el = elements::from_cartesian(mu, x, v);
    let r = if el.e < 1.0 && el.a > 0.0 {
        el.a * (1.0 - el.e)
    } else {
        crate::vec3::norm(x)
    };
    std::f64::consts::TAU * libm::sqrt(r * r * r / mu)
}
