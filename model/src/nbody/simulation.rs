//! The N-body driver: advances any integrator in bounded slices, locates events inside
//! steps and stops on them, and resolves them by perfect merging or removal while booking
//! the energy they change.
//!
//! Units: AU, M_sun, Gaussian year (G = 4π²); velocities AU/yr.

use super::body::{Body, Star};
use super::events::{Event, Targets};
use super::forces::{energy_of, Forces};
use super::integrator::{Integrate, Integrator, Step};
use crate::vec3::{self, Vec3};
use serde::{Deserialize, Serialize};
use std::cell::Cell;

/// Default ejection distance in AU.
pub const DEFAULT_R_EJECT: f64 = 1000.0;

/// Why [`Simulation::advance`] returned.
#[derive(Debug, Clone, PartialEq)]
pub enum Stop {
    /// The step budget of this slice is used up; call again to continue.
    Slice,
    /// `t_end` reached exactly.
    End,
    /// An event; the state is that at the event time. Resolve it and call again.
    Event(Event),
}

/// A whole N-body integration, serialisable at any slice boundary.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Simulation {
    /// Time in yr.
    pub t: f64,
    pub star: Star,
    pub bodies: Vec<Body>,
    pub integrator: Integrator,
    /// Ejection distance in AU.
    pub r_eject: f64,
    /// Steps taken so far.
    pub steps: u64,
    /// Energy at t = 0, M_sun AU²/yr².
    pub energy_initial: f64,
    /// Energy removed by resolved events (before − after), so E + offset stays E0.
    pub energy_offset: f64,
    /// Interval between energy-error samples, yr (0: never sampled during the run).
    pub energy_sample_interval: f64,
    next_energy_sample: f64,
    /// Largest sampled |ΔE/E0|.
    pub max_energy_error: f64,
    /// Broad phase of the contact search on (default). Off, for benchmarks: every pair gets
    /// the narrow-phase search every step (with `hybrid`, on the step's Hermite path too).
    #[serde(default = "yes")]
    pub broad_phase: bool,
    /// Pair checks the broad phase spared a narrow-phase search (with `hybrid`, pairs outside
    /// the encounter list).
    #[serde(default)]
    pub narrow_phase_skipped: u64,
    /// With the broad phase off and `hybrid`: contacts the exhaustive search found that the
    /// integrator's own search did not (a check of the skip; expected 0).
    #[serde(default)]
    pub contacts_missed: u64,
}

fn yes() -> bool {
    true
}

impl Simulation {
    /// A simulation of `bodies` around `star` from time 0, sampling the energy error every
    /// `energy_sample_interval` yr.
    pub fn new(
        star: Star,
        bodies: Vec<Body>,
        integrator: Integrator,
        r_eject: f64,
        energy_sample_interval: f64,
    ) -> Self {
        let energy_initial = super::forces::energy(&star, &bodies);
        Simulation {
            t: 0.0,
            star,
            bodies,
            integrator,
            r_eject,
            steps: 0,
            energy_initial,
            energy_offset: 0.0,
            energy_sample_interval,
            next_energy_sample: energy_sample_interval,
            max_energy_error: 0.0,
            broad_phase: true,
            narrow_phase_skipped: 0,
            contacts_missed: 0,
        }
    }

    /// Current total energy, M_sun AU²/yr².
    pub fn energy(&self) -> f64 {
        super::forces::energy(&self.star, &self.bodies)
    }

    /// |E + offset − E0| / |E0| now (the absolute difference if E0 = 0, as for test
    /// particles only).
    pub fn energy_error(&self) -> f64 {
        relative_energy_error(self.energy() + self.energy_offset, self.energy_initial)
    }

    /// Advance towards `t_end` (yr) by at most `max_steps` steps. Stops exactly at `t_end`
    /// or at an event; a slice boundary never changes a step.
    pub fn advance(&mut self, t_end: f64, max_steps: u64) -> Stop {
        let forces = Forces::new(&self.star, &self.bodies);
        let radii: Vec<f64> = self.bodies.iter().map(|b| b.radius).collect();
        let masses: Vec<f64> = self.bodies.iter().map(|b| b.mass).collect();
        let targets = Targets {
            radii: &radii,
            masses: &masses,
            star_mass: self.star.mass,
            star_radius: self.star.radius,
            r_eject: self.r_eject,
            pairs: None,
            broad_phase: self.broad_phase,
            skipped: Cell::new(0),
            missed: Cell::new(0),
        };
        let mut x: Vec<Vec3> = self.bodies.iter().map(|b| b.x).collect();
        let mut v: Vec<Vec3> = self.bodies.iter().map(|b| b.v).collect();
        let mut taken = 0;
        let mut stop = Stop::End;
        while self.t < t_end {
            if taken >= max_steps {
                stop = Stop::Slice;
                break;
            }
            if x.is_empty() {
                self.t = t_end;
                break;
            }
            let left = t_end - self.t;
            let Step { dt, event } = self
                .integrator
                .step(&forces, &targets, &mut x, &mut v, left);
            self.t = if dt == left && event.is_none() {
                t_end
            } else {
                self.t + dt
            };
            taken += 1;
            self.steps += 1;
            if self.energy_sample_interval > 0.0 && self.t >= self.next_energy_sample {
                self.integrator.synchronise(&forces, &mut x, &mut v);
                let e = energy_of(self.star.mass, &masses, &x, &v);
                let err =
                    ((e + self.energy_offset - self.energy_initial) / self.energy_initial).abs();
                self.max_energy_error = self.max_energy_error.max(err);
                while self.next_energy_sample <= self.t {
                    self.next_energy_sample += self.energy_sample_interval;
                }
            }
            if let Some((kind, bodies)) = event {
                stop = Stop::Event(Event {
                    t: self.t,
                    kind,
                    bodies,
                });
                break;
            }
        }
        self.integrator.synchronise(&forces, &mut x, &mut v);
        for (b, (xi, vi)) in self.bodies.iter_mut().zip(x.iter().zip(&v)) {
            b.x = *xi;
            b.v = *vi;
        }
        self.narrow_phase_skipped += targets.skipped.get();
        self.contacts_missed += targets.missed.get();
        stop
    }

    /// Perfect merging of bodies `i` and `j`: mass exact, momentum and centre of mass kept,
    /// volume added; the merged body keeps the name and disc forces of the heavier (of `i`
    /// on a tie) and takes its index. The energy change is booked in `energy_offset`.
    pub fn merge(&mut self, i: usize, j: usize) {
        let before = self.energy();
        let (keep, gone) = if self.bodies[j].mass > self.bodies[i].mass {
            (j, i)
        } else {
            (i, j)
        };
        let a = self.bodies[keep].clone();
        let b = self.bodies[gone].clone();
        let m = a.mass + b.mass;
        let (wa, wb) = if m > 0.0 {
            (a.mass / m, b.mass / m)
        } else {
            (0.5, 0.5)
        };
        let merged = &mut self.bodies[keep];
        merged.mass = m;
        merged.x = vec3::add(vec3::scale(a.x, wa), vec3::scale(b.x, wb));
        merged.v = vec3::add(vec3::scale(a.v, wa), vec3::scale(b.v, wb));
        merged.radius = libm::cbrt(a.radius.powi(3) + b.radius.powi(3));
        self.bodies.remove(gone);
        self.energy_offset += before - self.energy();
        self.bodies_changed();
    }

    /// Remove body `i` (ejected or accreted by the star), booking its energy.
    pub fn remove(&mut self, i: usize) -> Body {
        let before = self.energy();
        let body = self.bodies.remove(i);
        self.energy_offset += before - self.energy();
        self.bodies_changed();
        body
    }

    /// Replace the bodies at `indices` by `remnants` (an external collision model's outcome), booking the
    /// energy change.
    pub fn replace(&mut self, indices: &[usize], remnants: Vec<Body>) {
        let before = self.energy();
        let mut idx = indices.to_vec();
        idx.sort_unstable();
        for &i in idx.iter().rev() {
            self.bodies.remove(i);
        }
        self.bodies.extend(remnants);
        self.energy_offset += before - self.energy();
        self.bodies_changed();
    }

    /// Change bodies in place between integration calls (masses, radii, disc forces), booking
    /// the energy change as for a collision, and resetting integrator state that assumed the
    /// old bodies. Bodies may not be added or removed here.
    pub fn update_bodies(&mut self, f: impl FnOnce(&mut [Body])) {
        let before = self.energy();
        f(&mut self.bodies);
        self.energy_offset += before - self.energy();
        self.bodies_changed();
    }

    fn bodies_changed(&mut self) {
        self.integrator.reset(self.bodies.len());
    }
}

fn relative_energy_error(e: f64, e0: f64) -> f64 {
    if e0 == 0.0 {
        (e - e0).abs()
    } else {
        ((e - e0) / e0).abs()
    }
}
