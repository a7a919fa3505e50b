//! Hybrid integrator in the TRACE class (Lu, Hernandez & Rein 2024): Wisdom–Holman in
//! democratic-heliocentric coordinates in the far field; pairs that may come within
//! `hill_factor` Hill radii during a step have their mutual force moved from the kick into
//! the drift, which IAS15 then integrates for the encounter group (star plus the flagged
//! pair forces) while every other body follows its Kepler orbit. A step in which any body
//! may pass close to the star (too few steps per local dynamical time) is integrated
//! whole with IAS15 in heliocentric coordinates. The switch is decided once per step from
//! the state at its start, by the linear closest approach *within* the step.
//!
//! Units: AU, yr, M_sun (G = 4π²).

use super::events::{self, EventKind, StepSpan, Targets};
use super::forces::{hill_radius, Acceleration, Forces, GravityOnly};
use super::ias15::Ias15;
use super::integrator::{Integrate, Step};
use super::landing::{hermite_event, Start};
use super::splitting::{self, KickCache};
use crate::vec3::{self, Vec3};
use serde::{Deserialize, Serialize};
use std::cell::Cell;

/// Default switching radius in Hill radii.
pub const DEFAULT_HILL_FACTOR: f64 = 3.0;
/// Default velocity factor: a pair is also in encounter while its separation is within this
/// many times the relative distance it covers in one step, because a kick approximates the
/// mutual force poorly when that force changes much within the step (fast fly-bys).
pub const DEFAULT_VDT_FACTOR: f64 = 2.0;
/// Default minimum number of steps per local dynamical time 2π sqrt(r³/GM) at a body's
/// closest approach to the star within a step; fewer switches the step to IAS15.
pub const DEFAULT_PERI_STEPS: f64 = 16.0;

/// Integrator state and switching parameters.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Hybrid {
    /// Step in yr.
    pub dt: f64,
    /// Encounter switching radius in Hill radii.
    pub hill_factor: f64,
    /// Encounter radius in units of the relative distance covered per step.
    #[serde(default = "default_vdt")]
    pub vdt_factor: f64,
    /// Steps per local dynamical time below which a pericentre passage is integrated by IAS15.
    pub peri_steps: f64,
    /// IAS15 accuracy for encounters and pericentre passages.
    pub epsilon: f64,
    /// Steps with at least one encounter group.
    pub encounter_steps: u64,
    /// Steps integrated whole by IAS15 for a close pericentre passage.
    pub pericentre_steps: u64,
    #[serde(skip)]
    cache: KickCache,
    #[serde(skip)]
    start: Start,
}

/// Kepler motion about the star plus the flagged pair forces, for an encounter group in
/// democratic-heliocentric coordinates (local indices).
struct EncounterForces<'a> {
    gm0: f64,
    gm: &'a [f64],
    pairs: &'a [(usize, usize)],
}

impl Acceleration for EncounterForces<'_> {
    fn eval(&self, x: &[Vec3], _v: &[Vec3], a: &mut [Vec3]) {
        for (ai, xi) in a.iter_mut().zip(x) {
            let r2 = vec3::norm2(*xi);
            *ai = vec3::scale(*xi, -self.gm0 / (r2 * libm::sqrt(r2)));
        }
        for &(i, j) in self.pairs {
            let d = vec3::sub(x[i], x[j]);
            let r2 = vec3::norm2(d);
            let inv_r3 = 1.0 / (r2 * libm::sqrt(r2));
            a[i] = vec3::axpy(a[i], -self.gm[j] * inv_r3, d);
            a[j] = vec3::axpy(a[j], self.gm[i] * inv_r3, d);
        }
    }
    fn velocity_dependent(&self) -> bool {
        false
    }
}

fn default_vdt() -> f64 {
    DEFAULT_VDT_FACTOR
}

/// Closest distance of linear motion d + w t to the origin over t ∈ [0, h].
fn linear_closest(d: Vec3, w: Vec3, h: f64) -> f64 {
    let ww = vec3::norm2(w);
    let t = if ww > 0.0 {
        (-vec3::dot(d, w) / ww).clamp(0.0, h)
    } else {
        0.0
    };
    vec3::norm(vec3::axpy(d, t, w))
}

impl Hybrid {
    /// A hybrid integrator with step `dt` (yr) and IAS15 accuracy `epsilon`.
    pub fn new(dt: f64, epsilon: f64) -> Self {
        Hybrid {
            dt,
            hill_factor: DEFAULT_HILL_FACTOR,
            vdt_factor: DEFAULT_VDT_FACTOR,
            peri_steps: DEFAULT_PERI_STEPS,
            epsilon,
            encounter_steps: 0,
            pericentre_steps: 0,
            cache: KickCache::default(),
            start: Start::default(),
        }
    }

    /// Pairs (i < j, sorted) that may come within the switching radius during a step of `h`.
    fn encounter_pairs(
        &self,
        f: &Forces,
        tg: &Targets<'_>,
        x: &[Vec3],
        v: &[Vec3],
        h: f64,
    ) -> Vec<(usize, usize)> {
        let n = x.len();
        let rh: Vec<f64> = (0..n)
            .map(|i| hill_radius(tg.star_mass, tg.masses[i], vec3::norm(x[i])))
            .collect();
        let mut pairs = Vec::new();
        for i in 0..n {
            for j in (i + 1)..n {
                if f.gm[i] == 0.0 && f.gm[j] == 0.0 && tg.radii[i] + tg.radii[j] == 0.0 {
                    continue;
                }
                let d = vec3::sub(x[i], x[j]);
                let w = vec3::sub(v[i], v[j]);
                let crit = (self.hill_factor * rh[i].max(rh[j]))
                    .max(2.0 * (tg.radii[i] + tg.radii[j]))
                    .max(self.vdt_factor * vec3::norm(w) * h);
                let reach = crit + vec3::norm(w) * h;
                if vec3::norm2(d) > reach * reach {
                    continue;
                }
                if linear_closest(d, w, h) < crit {
                    pairs.push((i, j));
                }
            }
        }
        pairs
    }

    /// True if some body may pass the star too fast for the WH step, or touch it.
    fn close_to_star(&self, f: &Forces, tg: &Targets<'_>, x: &[Vec3], v: &[Vec3], h: f64) -> bool {
        let tau = h * self.peri_steps / (2.0 * std::f64::consts::PI);
        (0..x.len()).any(|i| {
            let rmin = linear_closest(x[i], v[i], h);
            rmin < 2.0 * tg.star_radius || rmin * rmin * rmin < f.gm0 * tau * tau
        })
    }

    /// One step of `h` yr on heliocentric `x` (AU), `v` (AU/yr), stopping early at an event.
    pub fn step_by(
        &mut self,
        f: &Forces,
        tg: &Targets<'_>,
        x: &mut [Vec3],
        v: &mut [Vec3],
        h: f64,
    ) -> Step {
        if self.close_to_star(f, tg, x, v, h) {
            self.pericentre_steps += 1;
            return self.ias15_whole(f, tg, x, v, h);
        }
        let pairs = self.encounter_pairs(f, tg, x, v, h);
        if tg.broad_phase {
            // Pairs outside the encounter list are far apart: no narrow-phase contact search.
            let n = x.len();
            let touching = |i: usize, j: usize| tg.radii[i] + tg.radii[j] > 0.0;
            let all = (0..n)
                .map(|i| ((i + 1)..n).filter(|&j| touching(i, j)).count() as u64)
                .sum::<u64>();
            let listed = pairs.iter().filter(|&&(i, j)| touching(i, j)).count() as u64;
            tg.skipped.set(tg.skipped.get() + all - listed);
        }
        f.disc_kick(x, v, 0.5 * h);
        let mut u = Vec::with_capacity(x.len());
        splitting::to_barycentric(f, v, &mut u);
        splitting::kick(&mut u, self.cache.accel(f, x, &pairs), 0.5 * h);
        splitting::jump(f, x, &u, 0.5 * h);
        let mut group = vec![false; x.len()];
        for &(i, j) in &pairs {
            group[i] = true;
            group[j] = true;
        }
        let mut taken = h;
        let mut event = None;
        if !pairs.is_empty() {
            self.encounter_steps += 1;
            let (t_reached, ev) = self.encounter_drift(f, tg, x, &mut u, &group, &pairs, h);
            taken = t_reached;
            event = ev;
        }
        splitting::kepler_drift(f, x, &mut u, taken, |i| !group[i]);
        splitting::jump(f, x, &u, 0.5 * taken);
        splitting::kick(&mut u, self.cache.accel(f, x, &pairs), 0.5 * taken);
        splitting::to_heliocentric(f, &u, v);
        f.disc_kick(x, v, 0.5 * taken);
        if event.is_none() {
            event = ejection(tg, x, v);
        }
        Step { dt: taken, event }
    }

    /// IAS15 over the encounter group for `h`; returns the time reached (h, or the time of
    /// a contact) and the contact.
    #[allow(clippy::too_many_arguments)]
    fn encounter_drift(
        &self,
        f: &Forces,
        tg: &Targets<'_>,
        x: &mut [Vec3],
        u: &mut [Vec3],
        group: &[bool],
        pairs: &[(usize, usize)],
        h: f64,
    ) -> (f64, Option<(EventKind, Vec<usize>)>) {
        let members: Vec<usize> = (0..x.len()).filter(|&i| group[i]).collect();
        let local = |g: usize| {
            members
                .binary_search(&g)
                .expect("pair member is in the group")
        };
        let lpairs: Vec<(usize, usize)> =
            pairs.iter().map(|&(i, j)| (local(i), local(j))).collect();
        let gm: Vec<f64> = members.iter().map(|&i| f.gm[i]).collect();
        let radii: Vec<f64> = members.iter().map(|&i| tg.radii[i]).collect();
        let masses: Vec<f64> = members.iter().map(|&i| tg.masses[i]).collect();
        let forces = EncounterForces {
            gm0: f.gm0,
            gm: &gm,
            pairs: &lpairs,
        };
        let mut xs: Vec<Vec3> = members.iter().map(|&i| x[i]).collect();
        let mut us: Vec<Vec3> = members.iter().map(|&i| u[i]).collect();
        let sub_targets = Targets {
            radii: &radii,
            masses: &masses,
            star_mass: tg.star_mass,
            star_radius: 0.0,
            r_eject: f64::INFINITY,
            pairs: Some(&lpairs),
            broad_phase: tg.broad_phase,
            skipped: Cell::new(0),
            missed: Cell::new(0),
        };
        let (reached, event) =
            ias15_until(&forces, &sub_targets, &mut xs, &mut us, h, self.epsilon);
        tg.skipped.set(tg.skipped.get() + sub_targets.skipped.get());
        for (k, &i) in members.iter().enumerate() {
            x[i] = xs[k];
            u[i] = us[k];
        }
        let event = event.map(|(kind, b)| (kind, b.iter().map(|&l| members[l]).collect()));
        (reached, event)
    }

    /// The whole system by IAS15 for `h` (heliocentric, disc forces included).
    fn ias15_whole(
        &mut self,
        f: &Forces,
        tg: &Targets<'_>,
        x: &mut [Vec3],
        v: &mut [Vec3],
        h: f64,
    ) -> Step {
        f.disc_kick(x, v, 0.5 * h);
        let (reached, mut event) = ias15_until(&GravityOnly(f), tg, x, v, h, self.epsilon);
        f.disc_kick(x, v, 0.5 * reached);
        if event.is_none() {
            event = ejection(tg, x, v);
        }
        Step { dt: reached, event }
    }
}

/// Integrate with a fresh IAS15 for `h` yr, stopping at the first event on its dense output.
fn ias15_until(
    f: &impl Acceleration,
    tg: &Targets<'_>,
    x: &mut [Vec3],
    v: &mut [Vec3],
    h: f64,
    epsilon: f64,
) -> (f64, Option<(EventKind, Vec<usize>)>) {
    let mut ias = Ias15::new(x.len(), epsilon, h);
    let mut t = 0.0;
    while t < h {
        let x0 = x.to_vec();
        let v0 = v.to_vec();
        let left = h - t;
        let dt = ias.adaptive_step(f, x, v, left);
        let span = StepSpan {
            x0: &x0,
            v0: &v0,
            x1: x,
            v1: v,
            dt,
            path: ias.dense(),
        };
        if let Some((frac, kind, bodies)) = events::find_first(&span, tg) {
            x.copy_from_slice(&x0);
            v.copy_from_slice(&v0);
            let part = frac * dt;
            ias.step_exact(f, x, v, part);
            return (t + part, Some((kind, bodies)));
        }
        t = if dt == left { h } else { t + dt };
    }
    (h, None)
}

/// A body beyond r_eject on an unbound heliocentric orbit, at the step end.
fn ejection(tg: &Targets<'_>, x: &[Vec3], v: &[Vec3]) -> Option<(EventKind, Vec<usize>)> {
    (0..x.len())
        .find(|&i| tg.escaping(i, x[i], v[i]))
        .map(|i| (EventKind::Ejection, vec![i]))
}

impl Integrate for Hybrid {
    fn step(
        &mut self,
        forces: &Forces,
        targets: &Targets<'_>,
        x: &mut [Vec3],
        v: &mut [Vec3],
        dt_max: f64,
    ) -> Step {
        // With the broad phase off, an exhaustive contact search checks the encounter list.
        let check = !targets.broad_phase && x.len() > 1;
        if check {
            self.start.record(x, v);
        }
        let out = self.step_by(forces, targets, x, v, self.dt.min(dt_max));
        if check {
            let pairs_only = Targets {
                star_radius: 0.0,
                r_eject: f64::INFINITY,
                skipped: Cell::new(0),
                missed: Cell::new(0),
                ..*targets
            };
            let (x0, v0) = (&self.start.x0, &self.start.v0);
            let found = hermite_event(x0, v0, x, v, out.dt, &pairs_only);
            if let Some((_, EventKind::Collision, pair)) = found {
                if out.event.as_ref().is_none_or(|(_, b)| *b != pair) {
                    targets.missed.set(targets.missed.get() + 1);
                }
            }
        }
        out
    }

    fn dt(&self) -> f64 {
        self.dt
    }

    fn set_dt(&mut self, dt: f64) {
        self.dt = dt;
    }

    /// Nothing to forget: encounters are decided afresh every step, and the kick cache
    /// checks the positions it was made for.
    fn reset(&mut self, _n: usize) {}
}
