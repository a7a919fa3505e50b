//! Events inside a step: first contact between two bodies, a body entering the star, and a
//! body leaving through r_eject unbound. They are located on the step's dense output, so a
//! pass-through faster than one step is still found.
//!
//! Units: AU, yr, M_sun (G = 4π²).

use crate::units::G_AU_MSUN_YR;
use crate::vec3::{self, Vec3};
use serde::{Deserialize, Serialize};
use std::cell::Cell;

/// What happened.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum EventKind {
    /// Two bodies touch: separation ≤ sum of collision radii.
    Collision,
    /// A body beyond `r_eject` on an unbound orbit.
    Ejection,
    /// A body closer to the star than the star's radius.
    Star,
}

impl EventKind {
    /// The kind as written in results and tables.
    pub fn name(self) -> &'static str {
        match self {
            EventKind::Collision => "collision",
            EventKind::Ejection => "ejection",
            EventKind::Star => "star",
        }
    }
}

/// A located event: the integration stops at `t` with the state of that moment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Event {
    /// Time in yr.
    pub t: f64,
    /// Kind of event.
    pub kind: EventKind,
    /// Indices of the bodies involved (two for a collision, one otherwise), at the time of
    /// the event.
    pub bodies: Vec<usize>,
}

/// Positions of the bodies along one step, h ∈ [0, 1].
pub trait Path {
    /// Heliocentric position of body `i` at fraction `h` of the step, in AU.
    fn position(&self, i: usize, h: f64) -> Vec3;
}

impl Path for super::ias15::Dense {
    fn position(&self, i: usize, h: f64) -> Vec3 {
        super::ias15::Dense::position(self, i, h)
    }
}

/// Cubic Hermite interpolation from the step's end states, for integrators without a dense
/// output of their own (WHFast, Bulirsch–Stoer).
pub struct Hermite<'a> {
    /// Positions (AU) and velocities (AU/yr) at the step start and end.
    pub x0: &'a [Vec3],
    pub v0: &'a [Vec3],
    pub x1: &'a [Vec3],
    pub v1: &'a [Vec3],
    /// Step length in yr.
    pub dt: f64,
}

impl Path for Hermite<'_> {
    fn position(&self, i: usize, h: f64) -> Vec3 {
        let h2 = h * h;
        let h3 = h2 * h;
        let c00 = 2.0 * h3 - 3.0 * h2 + 1.0;
        let c10 = (h3 - 2.0 * h2 + h) * self.dt;
        let c01 = -2.0 * h3 + 3.0 * h2;
        let c11 = (h3 - h2) * self.dt;
        let mut out = [0.0; 3];
        for (c, o) in out.iter_mut().enumerate() {
            *o = c00 * self.x0[i][c]
                + c10 * self.v0[i][c]
                + c01 * self.x1[i][c]
                + c11 * self.v1[i][c];
        }
        out
    }
}

/// The step to search: start and end states plus the path between them.
pub struct StepSpan<'a, P: Path> {
    pub x0: &'a [Vec3],
    pub v0: &'a [Vec3],
    pub x1: &'a [Vec3],
    pub v1: &'a [Vec3],
    pub dt: f64,
    pub path: &'a P,
}

/// Where to look: radii, the star and the ejection sphere.
pub struct Targets<'a> {
    /// Collision radii in AU.
    pub radii: &'a [f64],
    /// Masses in M_sun.
    pub masses: &'a [f64],
    /// Star mass in M_sun.
    pub star_mass: f64,
    /// Star radius in AU (0: never).
    pub star_radius: f64,
    /// Ejection distance in AU.
    pub r_eject: f64,
    /// Restrict pair checks to these pairs (None: all pairs).
    pub pairs: Option<&'a [(usize, usize)]>,
    /// Broad phase on: a pair whose swept bounds cannot reach contact in the step gets no
    /// narrow-phase root search. Off (benchmarks): every pair is searched.
    pub broad_phase: bool,
    /// Pairs the broad phase spared a narrow-phase search so far (a count, not state).
    pub skipped: Cell<u64>,
    /// With the broad phase off: contacts an exhaustive search found that the integrator's
    /// own search did not, so far (a count, not state; the hybrid only, expected 0).
    pub missed: Cell<u64>,
}

impl Targets<'_> {
    /// True if body `i` at heliocentric `x` (AU), `v` (AU/yr) is beyond `r_eject` on an
    /// unbound orbit: the ejection criterion.
    pub fn escaping(&self, i: usize, x: Vec3, v: Vec3) -> bool {
        let r = vec3::norm(x);
        let mu = G_AU_MSUN_YR * (self.star_mass + self.masses[i]);
        r > self.r_eject && 0.5 * vec3::norm2(v) - mu / r > 0.0
    }
}

/// Lower bound test: can |d(h)| fall to `reach` during the step? From the end states
/// (d0, w0) and (d1, w1), the cubic Hermite path departs from the chord d0 + h(d1 − d0) by
/// at most ¼ max(|w0 dt − Δd|, |w1 dt − Δd|); twice that margin covers a dense output
/// that is not exactly cubic. A pair far from contact costs a few dot products.
fn may_reach(d0: Vec3, w0: Vec3, d1: Vec3, w1: Vec3, dt: f64, reach: f64) -> bool {
    // Squared distances throughout: one square root per pair (this runs for every pair of
    // every step of the integrators without an encounter list).
    let chord = vec3::sub(d1, d0);
    let cc = vec3::norm2(chord);
    let t = -vec3::dot(d0, chord);
    let closest2 = if t <= 0.0 {
        vec3::norm2(d0)
    } else if t >= cc {
        vec3::norm2(d1)
    } else {
        (vec3::norm2(d0) - t * t / cc).max(0.0)
    };
    let bow2 = vec3::norm2(vec3::sub(vec3::scale(w0, dt), chord))
        .max(vec3::norm2(vec3::sub(vec3::scale(w1, dt), chord)));
    let limit = reach + 0.5 * libm::sqrt(bow2);
    closest2 <= limit * limit
}

/// First h ∈ (0, 1] where g(h) ≤ 0, given g(0) > 0: sampled, then bisected to round-off.
/// Sampling plus a golden-section search around the smallest sample catches a dip of g
/// below zero between samples (a graze or a fast pass-through).
fn first_root(g: impl Fn(f64) -> f64) -> Option<f64> {
    const SAMPLES: usize = 16;
    let mut prev_h = 0.0;
    let mut best = (f64::INFINITY, 0.0);
    let mut hit = None;
    for k in 1..=SAMPLES {
        let h = k as f64 / SAMPLES as f64;
        let gh = g(h);
        if gh <= 0.0 {
            hit = Some((prev_h, h));
            break;
        }
        if gh < best.0 {
            best = (gh, h);
        }
        prev_h = h;
    }
    if hit.is_none() {
        // Golden-section search for a minimum near the smallest sample.
        let step = 1.0 / SAMPLES as f64;
        let (mut a, mut b) = ((best.1 - step).max(0.0), (best.1 + step).min(1.0));
        let r = 0.5 * (libm::sqrt(5.0) - 1.0);
        let mut c = b - r * (b - a);
        let mut d = a + r * (b - a);
        let (mut gc, mut gd) = (g(c), g(d));
        for _ in 0..60 {
            if gc <= 0.0 {
                hit = Some((a, c));
                break;
            }
            if gd <= 0.0 {
                hit = Some((a, d));
                break;
            }
            if gc < gd {
                b = d;
                d = c;
                gd = gc;
                c = b - r * (b - a);
                gc = g(c);
            } else {
                a = c;
                c = d;
                gc = gd;
                d = a + r * (b - a);
                gd = g(d);
            }
            if b - a < 1e-15 {
                break;
            }
        }
    }
    let (mut lo, mut hi) = hit?;
    // g(lo) > 0 ≥ g(hi) holds for the sampled bracket; golden-section brackets start at a
    // point with g > 0 by construction (g(0) > 0 or a sample above zero).
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if g(mid) <= 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Some(hi)
}

/// The earliest event inside the step, as (fraction h of the step, event kind, bodies).
pub fn find_first<P: Path>(
    span: &StepSpan<'_, P>,
    tg: &Targets<'_>,
) -> Option<(f64, EventKind, Vec<usize>)> {
    let n = span.x0.len();
    let mut best: Option<(f64, EventKind, Vec<usize>)> = None;
    let mut consider = |h: f64, kind: EventKind, bodies: Vec<usize>| {
        if best.as_ref().is_none_or(|b| h < b.0) {
            best = Some((h, kind, bodies));
        }
    };
    let mut pair = |i: usize, j: usize| {
        let reach = tg.radii[i] + tg.radii[j];
        let d0 = vec3::sub(span.x0[i], span.x0[j]);
        if reach <= 0.0 || vec3::norm(d0) <= reach {
            // Point masses never touch; bodies already overlapping at the step start were
            // resolved by the caller and are not an event again.
            return;
        }
        let w0 = vec3::sub(span.v0[i], span.v0[j]);
        let d1 = vec3::sub(span.x1[i], span.x1[j]);
        let w1 = vec3::sub(span.v1[i], span.v1[j]);
        if tg.broad_phase && !may_reach(d0, w0, d1, w1, span.dt, reach) {
            tg.skipped.set(tg.skipped.get() + 1);
            return;
        }
        let g = |h: f64| {
            vec3::norm2(vec3::sub(
                span.path.position(i, h),
                span.path.position(j, h),
            )) - reach * reach
        };
        if let Some(h) = first_root(g) {
            consider(h, EventKind::Collision, vec![i, j]);
        }
    };
    match tg.pairs {
        Some(list) => list.iter().for_each(|&(i, j)| pair(i, j)),
        None => (0..n).for_each(|i| ((i + 1)..n).for_each(|j| pair(i, j))),
    }
    for i in 0..n {
        let r0 = vec3::norm(span.x0[i]);
        if tg.star_radius > 0.0
            && r0 > tg.star_radius
            && may_reach(
                span.x0[i],
                span.v0[i],
                span.x1[i],
                span.v1[i],
                span.dt,
                tg.star_radius,
            )
        {
            let g =
                |h: f64| vec3::norm2(span.path.position(i, h)) - tg.star_radius * tg.star_radius;
            if let Some(h) = first_root(g) {
                consider(h, EventKind::Star, vec![i]);
            }
        }
        if tg.escaping(i, span.x1[i], span.v1[i]) {
            // Locate the crossing of r_eject; a body that was already outside and has just
            // become unbound leaves at the step end.
            let h = if r0 <= tg.r_eject {
                first_root(|h: f64| tg.r_eject * tg.r_eject - vec3::norm2(span.path.position(i, h)))
            } else {
                Some(1.0)
            };
            if let Some(h) = h {
                consider(h, EventKind::Ejection, vec![i]);
            }
        }
    }
    best
}
