//! One interface for the four N-body integrators ([`Integrate`]), the enum a
//! [`super::Simulation`] holds them in ([`Integrator`], the one place that lists them), and
//! their names in scenes ([`IntegratorName`], the one place that builds them).
//!
//! Units: AU, M_sun, Gaussian year (G = 4π²); velocities AU/yr.

use super::bs::{self, Bs};
use super::events::{EventKind, Targets};
use super::forces::Forces;
use super::hybrid::Hybrid;
use super::ias15::{self, Ias15};
use super::whfast::WhFast;
use crate::vec3::Vec3;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

/// What one step did.
#[derive(Debug, Clone, PartialEq)]
pub struct Step {
    /// Time advanced, yr.
    pub dt: f64,
    /// The event (kind, body indices) that ended the step early, if any.
    pub event: Option<(EventKind, Vec<usize>)>,
}

/// An N-body integrator as the driver sees it. Its state serialises, and a run resumed from
/// it continues bit-identically.
pub trait Integrate: Clone + std::fmt::Debug + Serialize + DeserializeOwned {
    /// One step of at most `dt_max` yr on heliocentric positions `x` (AU) and velocities `v`
    /// (AU/yr), in place, under `forces`. A step in which an event among `targets` happens
    /// ends at the event, with the state of that moment.
    fn step(
        &mut self,
        forces: &Forces,
        targets: &Targets<'_>,
        x: &mut [Vec3],
        v: &mut [Vec3],
        dt_max: f64,
    ) -> Step;

    /// The step, yr: fixed (WHFast, hybrid) or the next one to try (IAS15, Bulirsch–Stoer).
    fn dt(&self) -> f64;

    /// Sets [`Integrate::dt`], yr.
    fn set_dt(&mut self, dt: f64);

    /// Forgets state that assumed the old bodies, after the body set changed (to `n` bodies).
    fn reset(&mut self, n: usize);

    /// Brings `x` and `v` to the physical state at the current time; the driver calls it
    /// before it reads them. Every integrator leaves them synchronised after each step
    /// today, so by default there is nothing to do.
    fn synchronise(&mut self, _forces: &Forces, _x: &mut [Vec3], _v: &mut [Vec3]) {}
}

/// One of the four integrators, with its state.
// One per simulation: the size difference between variants costs nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(tag = "name", rename_all = "lowercase")]
pub enum Integrator {
    Ias15(Ias15),
    Whfast(WhFast),
    Hybrid(Hybrid),
    Bs(Bs),
}

/// `$body` with `$i` bound to the integrator inside `$integrator`: the one dispatch over
/// the variants (a match, so the per-step call stays static).
macro_rules! each {
    ($integrator:expr, $i:ident => $body:expr) => {
        match $integrator {
            Integrator::Ias15($i) => $body,
            Integrator::Whfast($i) => $body,
            Integrator::Hybrid($i) => $body,
            Integrator::Bs($i) => $body,
        }
    };
}

impl Integrate for Integrator {
    fn step(
        &mut self,
        forces: &Forces,
        targets: &Targets<'_>,
        x: &mut [Vec3],
        v: &mut [Vec3],
        dt_max: f64,
    ) -> Step {
        each!(self, i => i.step(forces, targets, x, v, dt_max))
    }

    fn dt(&self) -> f64 {
        each!(self, i => i.dt())
    }

    fn set_dt(&mut self, dt: f64) {
        each!(self, i => i.set_dt(dt))
    }

    fn reset(&mut self, n: usize) {
        each!(self, i => i.reset(n))
    }

    fn synchronise(&mut self, forces: &Forces, x: &mut [Vec3], v: &mut [Vec3]) {
        each!(self, i => i.synchronise(forces, x, v))
    }
}

/// An integrator's name, as a scene's `nbody.integrator` writes it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum IntegratorName {
    Ias15,
    Whfast,
    Hybrid,
    Bs,
}

/// What building an integrator needs besides its name.
#[derive(Debug, Clone, PartialEq)]
pub struct Setup {
    /// Number of bodies.
    pub bodies: usize,
    /// Accuracy parameter ε (IAS15, Bulirsch–Stoer, the hybrid's IAS15; dimensionless);
    /// None: [`IntegratorName::default_epsilon`].
    pub epsilon: Option<f64>,
    /// Fixed step of WHFast and the hybrid, yr.
    pub dt: f64,
    /// First trial step of IAS15 and Bulirsch–Stoer, yr.
    pub dt_first: f64,
    /// Hybrid switching radius in Hill radii; None: [`super::hybrid::DEFAULT_HILL_FACTOR`].
    pub hill_factor: Option<f64>,
}

impl IntegratorName {
    /// The default accuracy parameter ε: 1e-14 for Bulirsch–Stoer (a relative error per
    /// step), 1e-9 (IAS15's) otherwise.
    pub fn default_epsilon(self) -> f64 {
        match self {
            IntegratorName::Bs => bs::DEFAULT_EPSILON,
            IntegratorName::Ias15 | IntegratorName::Whfast | IntegratorName::Hybrid => {
                ias15::DEFAULT_EPSILON
            }
        }
    }

    /// A fresh integrator of this name.
    pub fn build(self, s: &Setup) -> Integrator {
        let epsilon = s.epsilon.unwrap_or(self.default_epsilon());
        match self {
            IntegratorName::Ias15 => Integrator::Ias15(Ias15::new(s.bodies, epsilon, s.dt_first)),
            IntegratorName::Whfast => Integrator::Whfast(WhFast::new(s.dt)),
            IntegratorName::Hybrid => {
                let mut h = Hybrid::new(s.dt, epsilon);
                if let Some(f) = s.hill_factor {
                    h.hill_factor = f;
                }
                Integrator::Hybrid(h)
            }
            IntegratorName::Bs => Integrator::Bs(Bs::new(epsilon, s.dt_first)),
        }
    }
}
