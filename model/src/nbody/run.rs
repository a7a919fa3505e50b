//! The resumable N-body run: a [`Simulation`] advanced to its end time in slices, with every
//! event resolved on the way (collisions by the run's collision model, removals otherwise)
//! and recorded by body names.
//!
//! Units: AU, M_sun, Gaussian year (G = 4π²); velocities AU/yr; angles in degrees.

use super::elements;
use super::event_log::EventRecord;
use super::simulation::{Simulation, Stop};
use super::EventKind;
use crate::collision::CollisionModel;
use crate::run::{Progress, RunError};
use crate::units::G_AU_MSUN_YR;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The units of every number in an N-body result.
pub const UNITS: &str = "AU, M_sun, yr (Gaussian year, G = 4 pi^2); velocities AU/yr; angles deg";

/// The gas envelope a body carries into collisions, M_sun and M_sun AU² yr⁻².
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Envelope {
    /// Envelope mass, M_sun (part of the body's mass).
    pub mass: f64,
    /// Binding energy (eq. 4.5), M_sun AU² yr⁻²; None: estimated by the collision model.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub binding_energy: Option<f64>,
}

/// What a run does with a contact before its collision model settles it. The SPH hand-off
/// hooks in here from the layer above, so the engine never names it; the hook's state is
/// serialised inside the run, beside the run's own fields.
pub trait ContactHook: Sized {
    /// Decides on the contact of bodies `i` and `j` of `run`, noting the decision in
    /// `record`. True parks the run on the contact: nothing advances until the hook has
    /// settled it.
    fn contact(
        run: &mut NbodyRun<Self>,
        i: usize,
        j: usize,
        record: &mut EventRecord,
    ) -> Result<bool, RunError>;

    /// True while a contact is parked.
    fn parked(&self) -> bool;
}

/// No hook: the collision model settles every contact.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ModelOnly {}

impl ContactHook for ModelOnly {
    fn contact(
        _run: &mut NbodyRun<Self>,
        _i: usize,
        _j: usize,
        _record: &mut EventRecord,
    ) -> Result<bool, RunError> {
        Ok(false)
    }

    fn parked(&self) -> bool {
        false
    }
}

/// A contact parked until its hook settles it: the pair's body indices (unchanged while
/// parked), the event's record so far, and the hook's key for it.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Pending {
    pub i: usize,
    pub j: usize,
    pub record: EventRecord,
    /// The hook's key of the contact (the SPH request's).
    pub key: u64,
}

/// The result of an N-body run (AU, M_sun, yr, angles in degrees).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NbodyResult {
    /// The unit system, in words.
    pub units: String,
    /// Time reached, yr.
    pub t: f64,
    /// |E − E0|/|E0| now, merger offsets included (`None` when not finite).
    pub energy_error: Option<f64>,
    /// Largest sampled energy error (`None` when not finite).
    pub max_energy_error: Option<f64>,
    /// Integrator steps.
    pub steps: u64,
    /// The bodies at the end.
    pub bodies: Vec<FinalBody>,
    /// Every event, in order.
    pub events: Vec<EventRecord>,
}

/// One body at the end of an N-body run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FinalBody {
    pub name: String,
    /// M_sun.
    pub mass: f64,
    /// Collision radius, AU.
    pub radius: f64,
    /// Heliocentric position, AU.
    pub x: [f64; 3],
    /// Heliocentric velocity, AU/yr.
    pub v: [f64; 3],
    /// Osculating semi-major axis, AU (`None` when not finite).
    pub a: Option<f64>,
    /// Eccentricity (`None` when not finite).
    pub e: Option<f64>,
    /// Inclination, degrees (`None` when not finite).
    pub inc: Option<f64>,
    /// Envelope mass, M_sun.
    pub envelope_mass: f64,
}

/// The resumable state of an N-body run, with its contact hook's state.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct NbodyRun<H = ModelOnly> {
    /// yr.
    pub t_end: f64,
    pub sim: Simulation,
    pub events: Vec<EventRecord>,
    /// How collisions are resolved.
    #[serde(default)]
    pub collision_model: CollisionModel,
    /// Envelopes by body name; bodies without one are solid.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub envelopes: BTreeMap<String, Envelope>,
    /// Wall time spent resolving collisions, s (benchmark only: never serialised, so results
    /// and checkpoints stay deterministic).
    #[serde(skip)]
    pub collide_seconds: f64,
    /// The contact hook's state; its fields are serialised beside the run's.
    #[serde(flatten)]
    pub hook: H,
}

impl<H: ContactHook> NbodyRun<H> {
    /// Advance by at most `max_steps` steps, resolving events on the way.
    pub fn advance(&mut self, max_steps: u64) -> Result<Progress, RunError> {
        let mut budget = max_steps;
        loop {
            if self.hook.parked() {
                return Ok(self.progress(false));
            }
            let before = self.sim.steps;
            let stop = self.sim.advance(self.t_end, budget);
            budget -= (self.sim.steps - before).min(budget);
            if let Some(b) = self
                .sim
                .bodies
                .iter()
                .find(|b| !(b.x.iter().chain(&b.v).all(|c| c.is_finite())))
            {
                return Err(RunError::Numerical(format!(
                    "body {} has a non-finite state at t = {} yr",
                    b.name, self.sim.t
                )));
            }
            match stop {
                Stop::End => return Ok(self.progress(true)),
                Stop::Slice => return Ok(self.progress(false)),
                Stop::Event(ev) => {
                    let names = ev
                        .bodies
                        .iter()
                        .map(|&i| self.sim.bodies[i].name.clone())
                        .collect();
                    let mut record = EventRecord::new(ev.t, ev.kind, names);
                    match ev.kind {
                        EventKind::Collision => {
                            let start = std::time::Instant::now();
                            let (i, j) = (ev.bodies[0], ev.bodies[1]);
                            if H::contact(self, i, j, &mut record)? {
                                self.collide_seconds += start.elapsed().as_secs_f64();
                                continue;
                            }
                            self.collide(i, j)?.fill(&mut record);
                            self.collide_seconds += start.elapsed().as_secs_f64();
                        }
                        EventKind::Ejection | EventKind::Star => {
                            self.sim.remove(ev.bodies[0]);
                        }
                    }
                    self.events.push(record);
                    if budget == 0 {
                        return Ok(self.progress(self.sim.t >= self.t_end));
                    }
                }
            }
        }
    }
}

impl<H> NbodyRun<H> {
    fn progress(&self, done: bool) -> Progress {
        Progress {
            t: self.sim.t,
            t_end: self.t_end,
            done,
        }
    }

    /// The result: t, energy errors, steps, final bodies with elements, events.
    pub fn result(&self) -> NbodyResult {
        let sim = &self.sim;
        let bodies = sim
            .bodies
            .iter()
            .map(|b| {
                let el =
                    elements::from_cartesian(G_AU_MSUN_YR * (sim.star.mass + b.mass), b.x, b.v);
                FinalBody {
                    name: b.name.clone(),
                    mass: b.mass,
                    radius: b.radius,
                    x: b.x,
                    v: b.v,
                    a: Some(el.a),
                    e: Some(el.e),
                    inc: Some(el.inc.to_degrees()),
                    envelope_mass: self.envelopes.get(&b.name).map_or(0.0, |e| e.mass),
                }
            })
            .collect();
        NbodyResult {
            units: UNITS.into(),
            t: sim.t,
            energy_error: Some(sim.energy_error()),
            max_energy_error: Some(sim.max_energy_error.max(sim.energy_error())),
            steps: sim.steps,
            bodies,
            events: self.events.clone(),
        }
    }
}
