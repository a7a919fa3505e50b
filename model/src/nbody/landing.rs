//! Landing on an event inside a step: the first event located on the step's path, and the
//! step redone from its start so it ends at the event time, for integrators that step by a
//! length they are given (IAS15, WHFast, Bulirsch–Stoer).
//!
//! Units: AU, yr, M_sun (G = 4π²).

use super::events::{self, EventKind, Hermite, StepSpan, Targets};
use super::integrator::Step;
use crate::vec3::{self, Vec3};

/// The state at the start of the step in progress (AU, AU/yr), kept to locate an event on
/// the step and to redo it up to the event. Scratch: not serialised.
#[derive(Debug, Clone, Default)]
pub(crate) struct Start {
    pub(crate) x0: Vec<Vec3>,
    pub(crate) v0: Vec<Vec3>,
}

impl Start {
    /// Remembers `x`, `v` as the step start, reusing the buffers.
    pub(crate) fn record(&mut self, x: &[Vec3], v: &[Vec3]) {
        self.x0.clear();
        self.x0.extend_from_slice(x);
        self.v0.clear();
        self.v0.extend_from_slice(v);
    }
}

impl Start {
    /// The step actually taken from this start: the full step `dt` (yr) when nothing happened
    /// in it, or a redo from (x0, v0) that lands on the event found at fraction h of the step.
    pub(crate) fn land_on(
        &self,
        found: Option<(f64, EventKind, Vec<usize>)>,
        dt: f64,
        tg: &Targets<'_>,
        x: &mut [Vec3],
        v: &mut [Vec3],
        step: impl FnMut(&mut [Vec3], &mut [Vec3], f64),
    ) -> Step {
        match found {
            Some((h, kind, bodies)) => Step {
                dt: land(tg, kind, &bodies, h * dt, &self.x0, &self.v0, x, v, step),
                event: Some((kind, bodies)),
            },
            None => Step { dt, event: None },
        }
    }
}

/// Redo the step from (x0, v0) to land on an event located at `tau` (yr) on the dense
/// output, then polish the landing time with Newton steps on the event function of the
/// integrated flow itself (|d| − R for a contact), so the event time is as accurate as
/// the integrator, not as the interpolant. Returns the landing time.
#[allow(clippy::too_many_arguments)]
fn land(
    tg: &Targets<'_>,
    kind: EventKind,
    bodies: &[usize],
    mut tau: f64,
    x0: &[Vec3],
    v0: &[Vec3],
    x: &mut [Vec3],
    v: &mut [Vec3],
    mut step: impl FnMut(&mut [Vec3], &mut [Vec3], f64),
) -> f64 {
    let event_fn = |x: &[Vec3], v: &[Vec3]| -> Option<(f64, f64)> {
        let (d, w, reach) = match kind {
            EventKind::Collision => {
                let (i, j) = (bodies[0], bodies[1]);
                (
                    vec3::sub(x[i], x[j]),
                    vec3::sub(v[i], v[j]),
                    tg.radii[i] + tg.radii[j],
                )
            }
            EventKind::Star => (x[bodies[0]], v[bodies[0]], tg.star_radius),
            EventKind::Ejection => return None,
        };
        let r = vec3::norm(d);
        Some((r - reach, vec3::dot(d, w) / r))
    };
    for iteration in 0..4 {
        x.copy_from_slice(x0);
        v.copy_from_slice(v0);
        step(x, v, tau);
        let Some((f, fdot)) = event_fn(x, v) else {
            break;
        };
        if iteration == 3 || fdot >= 0.0 || f.abs() <= 1e-15 * (vec3::norm(x[bodies[0]]) + 1.0) {
            break;
        }
        let next = tau - f / fdot;
        if next.is_nan() || next <= 0.0 || next == tau {
            break;
        }
        tau = next;
    }
    tau
}

/// The first event in a step without a dense output of its own, on the cubic Hermite path
/// between its end states.
pub(crate) fn hermite_event(
    x0: &[Vec3],
    v0: &[Vec3],
    x1: &[Vec3],
    v1: &[Vec3],
    dt: f64,
    tg: &Targets<'_>,
) -> Option<(f64, EventKind, Vec<usize>)> {
    let path = Hermite { x0, v0, x1, v1, dt };
    events::find_first(
        &StepSpan {
            x0,
            v0,
            x1,
            v1,
            dt,
            path: &path,
        },
        tg,
    )
}
