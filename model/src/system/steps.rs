//! The formation step Δt (thesis: "typically 10 to 1e4 yr", [E17 §4.1]; the criteria are a
//! gap of the thesis, chosen here and recorded as decision F3):
//! - each planet's own step control (relative change of core, total mass and a, see
//!   `planet::growth`);
//! - the disc: Δt ≤ `rel_change` / |d ln M_gas/dt| of the last step;
//! - encounters: Δt ≤ `encounter_dt` while any pair is within `encounter_hill` mutual Hill
//!   radii, so masses and τ's are refreshed often while the N-body resolves the encounter;
//! - migration (decisions F18, F19): Δt ≤ `f_mig`·|τ_a| at the step start (τ_a/s(a) in the
//!   inner edge's taper zone) bounds each step's |Δa|/a, and a step is halved while its
//!   frozen-τ_a end point lies past a zero-torque point (τ_a of the other sign there) or the
//!   embedded error estimate of the step's two-stage update, ½Δt|1/τ₀ − 1/τ₁|, exceeds
//!   f_mig², so a planet converges onto a trap instead of jumping it. A planet sitting at a
//!   trap has |τ_a| → ∞ and is not pinned by the first rule; the second allows steps up to
//!   the trap's own relaxation time;
//! - clamped to [dt_min, dt_max] and to the end time. Planets' own step control may still
//!   cut a step below dt_min (their rejection halves it).

use crate::nbody::simulation::Simulation;
use crate::nbody::Damping;
use crate::planet::growth::Planet;
use crate::vec3;
use serde::{Deserialize, Serialize};

/// Formation-step criteria. Times in yr.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StepControl {
    /// Smallest formation step, yr.
    pub dt_min: f64,
    /// Largest formation step, yr.
    pub dt_max: f64,
    /// Largest relative change of the disc's gas mass in one step.
    pub rel_change: f64,
    /// Mutual Hill radii within which a pair counts as an encounter.
    pub encounter_hill: f64,
    /// Largest step during an encounter, yr.
    pub encounter_dt: f64,
    /// Largest step as a fraction of each planet's |τ_a| (f_mig, decision F18); ∞ switches
    /// the whole migration limit off (benchmarks; scenes take (0, 1]).
    #[serde(default = "default_f_mig")]
    pub f_mig: f64,
}

/// Default f_mig: with the two-stage update of decision F19, the coarsest fraction of those
/// measured at which, and at every finer one, the final a is within 1 % of the f_mig → 0
/// limit in every case of the convergence measurement (F18, F19: 0.03–0.15 % at 1/50).
pub const DEFAULT_F_MIG: f64 = 1.0 / 50.0;

fn default_f_mig() -> f64 {
    DEFAULT_F_MIG
}

impl Default for StepControl {
    fn default() -> Self {
        StepControl {
            dt_min: 10.0,
            dt_max: 1e4,
            rel_change: 0.02,
            encounter_hill: 5.0,
            encounter_dt: 100.0,
            f_mig: DEFAULT_F_MIG,
        }
    }
}

/// The disc forces held over a formation step from those at its two stages, `d0` at the start
/// and `d1` at the predicted end (F19): each time scale by the mean of the two rates,
/// 1/τ = (1/τ₀ + 1/τ₁)/2 (Heun's predictor–corrector, second order in Δt). A time scale
/// present at one stage only (the predicted end inside the inner edge, where there is none)
/// is that stage's; rates that cancel exactly leave no force.
pub fn mean_forces(d0: &Damping, d1: &Damping) -> Damping {
    let mean = |t0: Option<f64>, t1: Option<f64>| {
        let ok = |t: Option<f64>| t.filter(|x| x.is_finite() && *x != 0.0);
        match (ok(t0), ok(t1)) {
            (Some(a), Some(b)) if a == b => Some(a),
            (Some(a), Some(b)) => {
                let rate = 0.5 * (1.0 / a + 1.0 / b);
                (rate != 0.0).then(|| 1.0 / rate)
            }
            (Some(a), None) | (None, Some(a)) => Some(a),
            (None, None) => None,
        }
    };
    Damping {
        tau_a: mean(d0.tau_a, d1.tau_a),
        tau_e: mean(d0.tau_e, d1.tau_e),
        tau_i: mean(d0.tau_i, d1.tau_i),
        inner_edge: d0.inner_edge.or(d1.inner_edge),
    }
}

impl StepControl {
    /// The next step from time `t` (yr) towards `t_end`. `growing` says whether planets grow
    /// (their own step proposals count), `gas_rate` is |d ln M_gas/dt| (yr⁻¹).
    pub fn choose(
        &self,
        t: f64,
        t_end: f64,
        growing: bool,
        gas_rate: Option<f64>,
        planets: &[(String, Planet)],
        sim: &Simulation,
    ) -> f64 {
        let mut dt = self.dt_max;
        if growing {
            for (_, p) in planets {
                dt = dt.min(p.dt_next);
            }
            if let Some(rate) = gas_rate.filter(|r| *r > 0.0) {
                dt = dt.min(self.rel_change / rate);
            }
        }
        if self.in_encounter(sim) {
            dt = dt.min(self.encounter_dt);
        }
        dt.max(self.dt_min).min(t_end - t)
    }

    /// `dt` (yr) cut by migration (F18, F19): for each planet k with a migration time scale
    /// `tau_a(k, a)` at its semi-major axis (yr, > 0 inward; None where none acts),
    /// Δt ≤ f_mig·|τ_a|, then halved while the frozen-τ_a end point a·exp(−Δt/τ_a) has τ_a of
    /// the opposite sign (a zero-torque point inside the step) or the two stages' Δ ln a
    /// differ by more than f_mig². Never below `dt_min` (nor
    /// above the given `dt`), so a step the other criteria chose is only ever shortened.
    pub fn migration_limit<E>(
        &self,
        dt: f64,
        planets: &[(String, Planet)],
        mut tau_a: impl FnMut(usize, f64) -> Result<Option<f64>, E>,
    ) -> Result<f64, E> {
        let floor = self.dt_min.min(dt);
        let mut dt = dt;
        for (k, (_, p)) in planets.iter().enumerate() {
            let Some(tau0) = tau_a(k, p.a)?.filter(|t| t.is_finite() && *t != 0.0) else {
                continue;
            };
            dt = dt.min(self.f_mig * tau0.abs()).max(floor);
            let tol = self.f_mig * self.f_mig;
            while dt > floor {
                let a1 = p.a * libm::exp(-dt / tau0);
                let Some(tau1) = tau_a(k, a1)?.filter(|t| *t != 0.0) else {
                    break;
                };
                // The two stages' Δ ln a differ by Δt |1/τ₀ − 1/τ₁| / 2: the embedded error
                // estimate of the step's update (1/∞ = 0: a zero-torque point).
                let err = 0.5 * dt * (1.0 / tau0 - 1.0 / tau1).abs();
                if tau1.signum() != tau0.signum() || err > tol {
                    dt = (0.5 * dt).max(floor);
                } else {
                    break;
                }
            }
        }
        Ok(dt)
    }

    /// True when two bodies are within `encounter_hill` mutual Hill radii.
    pub fn in_encounter(&self, sim: &Simulation) -> bool {
        let b = &sim.bodies;
        let m_star = sim.star.mass;
        for i in 0..b.len() {
            for j in i + 1..b.len() {
                let (ri, rj) = (vec3::norm(b[i].x), vec3::norm(b[j].x));
                let r_h = 0.5 * (ri + rj) * libm::cbrt((b[i].mass + b[j].mass) / (3.0 * m_star));
                let d = vec3::norm(vec3::sub(b[i].x, b[j].x));
                if d < self.encounter_hill * r_h {
                    return true;
                }
            }
        }
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn d(tau_a: Option<f64>, tau_e: Option<f64>) -> Damping {
        Damping {
            tau_a,
            tau_e,
            tau_i: tau_e,
            inner_edge: Some(0.1),
        }
    }

    /// The held time scale is the harmonic mean (the mean rate), exact where both agree,
    /// one-sided where one stage has none, and none where the rates cancel.
    #[test]
    fn mean_forces_average_the_rates() {
        let m = mean_forces(&d(Some(100.0), Some(300.0)), &d(Some(300.0), Some(300.0)));
        assert!((m.tau_a.unwrap() - 150.0).abs() < 1e-12, "{m:?}");
        assert_eq!(m.tau_e, Some(300.0));
        assert_eq!(m.inner_edge, Some(0.1));
        let m = mean_forces(&d(Some(-200.0), None), &d(None, Some(50.0)));
        assert_eq!((m.tau_a, m.tau_e), (Some(-200.0), Some(50.0)));
        let m = mean_forces(&d(Some(-200.0), None), &d(Some(200.0), None));
        assert_eq!(m.tau_a, None);
        assert!(mean_forces(&d(None, None), &d(Some(f64::INFINITY), None)).is_none());
    }
}
