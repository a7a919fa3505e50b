//! WHFast-class Wisdom–Holman integrator in democratic-heliocentric coordinates, with the
//! universal-variable Kepler solver and the disc forces as operator-split kicks:
//! D(h/2) · [K(h/2) J(h/2) Kepler(h) J(h/2) K(h/2)] · D(h/2), second order and symmetric.
//! Time in yr; positions AU; velocities AU/yr.

use super::events::Targets;
use super::forces::Forces;
use super::integrator::{Integrate, Step};
use super::landing::{hermite_event, Start};
use super::splitting::{self, KickCache};
use crate::vec3::Vec3;
use serde::{Deserialize, Serialize};

/// Integrator state: the fixed step. The kick cache and the step start only save work.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct WhFast {
    /// Step in yr.
    pub dt: f64,
    #[serde(skip)]
    cache: KickCache,
    #[serde(skip)]
    start: Start,
}

impl WhFast {
    /// A WHFast integrator with step `dt` (yr).
    pub fn new(dt: f64) -> Self {
        WhFast {
            dt,
            cache: KickCache::default(),
            start: Start::default(),
        }
    }

    /// One step of exactly `h` yr on heliocentric positions `x` and velocities `v`, in place.
    pub fn step_exact(&mut self, f: &Forces, x: &mut [Vec3], v: &mut [Vec3], h: f64) {
        f.disc_kick(x, v, 0.5 * h);
        let mut u = Vec::with_capacity(x.len());
        splitting::to_barycentric(f, v, &mut u);
        splitting::kick(&mut u, self.cache.accel(f, x, &[]), 0.5 * h);
        splitting::jump(f, x, &u, 0.5 * h);
        splitting::kepler_drift(f, x, &mut u, h, |_| true);
        splitting::jump(f, x, &u, 0.5 * h);
        splitting::kick(&mut u, self.cache.accel(f, x, &[]), 0.5 * h);
        splitting::to_heliocentric(f, &u, v);
        f.disc_kick(x, v, 0.5 * h);
    }
}

impl Integrate for WhFast {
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
        let dt = self.dt.min(dt_max);
        self.step_exact(forces, x, v, dt);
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

    /// Nothing to forget: the kick cache checks the positions it was made for.
    fn reset(&mut self, _n: usize) {}
}
