//! The planet's state and its adaptive time stepping: solid accretion from the feeding
//! zone, the envelope solve, the gas-accretion limit with the attached → detached switch,
//! and the analytic orbit evolution from the migration and damping time scales.
//!
//! A step is computed on a copy and committed only when accepted, so a rejected step
//! leaves no trace and a run restarted from the serialised state is bit-identical.

use super::accretion::{self, capture_radius, ejection_ratio, hill_radius, p_coll, solid_rate};
use super::core::{core_radius, CORE_PRESSURE_UNIT};
use super::envelope::luminosity::Detached;
use super::envelope::{self, EnvelopeError, Structure};
use super::feeding::{zone_mass_area, FrozenSolids};
use super::gas;
use super::track::{Phase, TrackPoint};
use crate::disc::solids::PlanetesimalParams;
use crate::disc::{Disc, Local};
use crate::nbody::{averaged, Damping};
use crate::units::{AU_CM, G_AU_MSUN_YR, G_CGS, M_EARTH_KG, M_SUN_G, YEAR_S};
use serde::{Deserialize, Serialize};

/// One Earth mass in g.
pub const M_EARTH_G: f64 = M_EARTH_KG * 1000.0;

/// Growth parameters. Units per field.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Params {
    /// Envelope model.
    pub envelope: envelope::Params,
    /// Planetesimals (radius cm, density g cm⁻³, drag coefficient).
    pub planetesimal: PlanetesimalParams,
    /// Core mass above which the envelope is computed, g (thesis: 0.1 M⊕ [E17 §5.1.3]).
    pub envelope_on_mass: f64,
    /// Pressure unit of p_c in (3.9), dyn cm⁻².
    pub core_pressure_unit: f64,
    /// Largest relative change of m_c and of m_t in one step (dimensionless).
    pub rel_change: f64,
    /// First step, yr.
    pub dt_initial: f64,
    /// Smallest step, yr: a step that fails there stops the run.
    pub dt_min: f64,
    /// Largest step, yr.
    pub dt_max: f64,
    /// Hill-scaled planetesimal eccentricity ẽ held fixed (ĩ = ẽ/2), in place of the
    /// evolving e_p, i_p (3.5)–(3.6); None uses the evolving ones. For comparisons with
    /// models that prescribe the random velocity (Pollack et al. 1996).
    pub fixed_hill_e: Option<f64>,
    /// Planetesimal ejection (Ida & Lin 2004) on or off.
    pub ejection: bool,
    /// Planetesimal accretion onto the core; off: no feeding-zone or P_coll work at all.
    #[serde(default = "yes")]
    pub solid_accretion: bool,
    /// Envelope structure and gas accretion; off: no envelope solve and no gas limit.
    #[serde(default = "yes")]
    pub gas_accretion: bool,
}

fn yes() -> bool {
    true
}

impl Default for Params {
    fn default() -> Self {
        Params {
            envelope: envelope::Params::default(),
            planetesimal: PlanetesimalParams {
                radius: 3e4,
                density: 3.2,
                drag_coefficient: 1.0,
            },
            envelope_on_mass: 0.1 * M_EARTH_G,
            core_pressure_unit: CORE_PRESSURE_UNIT,
            rel_change: 0.02,
            dt_initial: 10.0,
            dt_min: 1e-3,
            dt_max: 1e4,
            fixed_hill_e: None,
            ejection: true,
            solid_accretion: true,
            gas_accretion: true,
        }
    }
}

/// Migration and damping time scales held constant over a step, yr (τ_a > 0 inward, the
/// convention of `nbody::Damping`; infinite = none).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrbitTimescales {
    /// τ_mig = −a/ȧ, yr.
    pub tau_a: f64,
    /// τ_e = −e/ė, yr.
    pub tau_e: f64,
    /// τ_i = −i/i̇, yr.
    pub tau_i: f64,
}

/// Why a step failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum GrowthError {
    /// The planet left the disc grid.
    #[error("planet at a = {a} AU is outside the disc grid")]
    OutsideDisc {
        /// Semi-major axis, AU.
        a: f64,
    },
    /// The envelope had no solution even at the smallest step.
    #[error("envelope at t = {t} yr, m_c = {m_core} M_earth: {source}")]
    Envelope {
        /// Time, yr.
        t: f64,
        /// Core mass, M⊕.
        m_core: f64,
        /// The envelope solver's reason.
        source: EnvelopeError,
    },
}

/// Rates of the last accepted step (g s⁻¹) and the feeding zone they came from (AU).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Rates {
    /// Solid accretion, g s⁻¹.
    pub mdot_core: f64,
    /// Planetesimal ejection, g s⁻¹.
    pub mdot_ejected: f64,
    /// Gas accretion, g s⁻¹.
    pub mdot_env: f64,
    /// Gas accretion limit (3.22), g s⁻¹.
    pub mdot_env_max: f64,
    /// Feeding-zone inner edge, AU.
    pub zone_lo: f64,
    /// Feeding-zone outer edge, AU.
    pub zone_hi: f64,
    /// Feeding-zone half-width in Hill radii of (3.8).
    pub zone_hill: f64,
    /// Feeding-zone mean Σ_s, g cm⁻².
    pub sigma_s: f64,
}

/// The full, serialisable planet state.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Planet {
    /// Time, yr.
    pub t: f64,
    /// Core mass, g.
    pub m_core: f64,
    /// Envelope mass, g.
    pub m_env: f64,
    /// Core radius (3.9), cm.
    pub r_core: f64,
    /// Capture radius for planetesimals, cm.
    pub r_capture: f64,
    /// Semi-major axis, AU.
    pub a: f64,
    /// Eccentricity.
    pub e: f64,
    /// Inclination, rad.
    pub i: f64,
    /// Accretion phase.
    pub phase: Phase,
    /// Last envelope solution (None before switch-on).
    pub structure: Option<Structure>,
    /// Next step to try, yr.
    pub dt_next: f64,
    /// Rates of the last accepted step.
    pub rates: Rates,
    /// Planetesimals when the disc is held fixed (None: they come from the disc).
    pub frozen: Option<FrozenSolids>,
    /// Accepted and rejected steps.
    pub steps: (u64, u64),
    /// Detached steps whose structure could not be solved (m_e still follows (3.22)).
    pub detached_unsolved: u64,
}

impl Planet {
    /// A bare embryo of core mass `m_core` (g) at `a` (AU), eccentricity `e`, inclination
    /// `i` (rad), in `disc`; with `frozen_disc` the planet keeps its own record of the
    /// planetesimals (the disc is then never advanced).
    pub fn new(
        params: &Params,
        disc: &Disc,
        m_core: f64,
        a: f64,
        e: f64,
        i: f64,
        frozen_disc: bool,
    ) -> Result<Planet, GrowthError> {
        let local = disc.local(a).ok_or(GrowthError::OutsideDisc { a })?;
        let r_core = core_radius(m_core, 0.0, params.core_pressure_unit);
        let frozen = frozen_disc.then(|| {
            let p = disc.profile();
            FrozenSolids {
                r: p.r,
                sigma0: p.sigma_s,
                removed: 0.0,
                e2: local.e_p * local.e_p,
                i2: local.i_p * local.i_p,
            }
        });
        Ok(Planet {
            t: disc.time(),
            m_core,
            m_env: 0.0,
            r_core,
            r_capture: r_core,
            a,
            e,
            i,
            phase: Phase::Solid,
            structure: None,
            dt_next: params.dt_initial,
            rates: Rates::default(),
            frozen,
            steps: (0, 0),
            detached_unsolved: 0,
        })
    }

    /// Total mass, g.
    pub fn m_total(&self) -> f64 {
        self.m_core + self.m_env
    }

    /// The track record now (`tau_mig` in yr, None without migration).
    pub fn track_point(&self, tau_mig: Option<f64>) -> TrackPoint {
        let me = M_EARTH_G;
        let per_yr = YEAR_S / me;
        TrackPoint {
            t: self.t,
            m_core: self.m_core / me,
            m_env: self.m_env / me,
            a: self.a,
            e: self.e,
            tau_mig,
            phase: self.phase,
            mdot_core: self.rates.mdot_core * per_yr,
            mdot_env: self.rates.mdot_env * per_yr,
            mdot_env_max: self.rates.mdot_env_max * per_yr,
            r_core: self.r_core / 1e5,
            r_capture: self.r_capture / 1e5,
            sigma_s: self.rates.sigma_s,
        }
    }

    /// Advances by one accepted step of at most `dt_limit` yr in `disc` (read only: the
    /// caller advances an evolving disc with [`Planet::forcing`]); returns the step in yr.
    /// Steps whose mass change exceeds twice `rel_change`, or whose envelope has no
    /// solution, are halved and retried down to `dt_min`.
    pub fn step(
        &mut self,
        params: &Params,
        disc: &Disc,
        orbit: Option<OrbitTimescales>,
        dt_limit: f64,
    ) -> Result<f64, GrowthError> {
        let mut dt = self.dt_next.min(dt_limit).max(params.dt_min.min(dt_limit));
        loop {
            match self.try_step(params, disc, orbit, dt) {
                Ok((next, change)) => {
                    let limit = 2.0 * params.rel_change;
                    if change > limit && dt > params.dt_min {
                        self.steps.1 += 1;
                        dt = (0.5 * dt).max(params.dt_min);
                        continue;
                    }
                    let grow = (params.rel_change / change.max(1e-300)).clamp(0.5, 1.25);
                    let steps = (self.steps.0 + 1, self.steps.1);
                    *self = next;
                    self.steps = steps;
                    self.dt_next = (dt * grow).clamp(params.dt_min, params.dt_max);
                    return Ok(dt);
                }
                Err(e) => {
                    if dt <= params.dt_min {
                        return Err(e);
                    }
                    self.steps.1 += 1;
                    dt = (0.5 * dt).max(params.dt_min);
                }
            }
        }
    }

    /// What this planet does to an evolving disc at the rates of its last step; `m_star`
    /// in M_sun.
    pub fn forcing(&self, m_star: f64) -> crate::disc::Forcing {
        let to = YEAR_S / M_SUN_G;
        let r = &self.rates;
        let r_h = hill_radius(self.a, self.m_total(), m_star * M_SUN_G);
        crate::disc::Forcing {
            gas: vec![crate::disc::GasSink {
                r: self.a,
                half_width: r_h,
                // Negative: an attached envelope returns gas to the disc.
                rate: r.mdot_env * to,
            }],
            solids: vec![crate::disc::SolidSink {
                r: 0.5 * (r.zone_lo + r.zone_hi),
                half_width: 0.5 * (r.zone_hi - r.zone_lo),
                accretion_rate: r.mdot_core * to,
                ejection_rate: r.mdot_ejected * to,
            }],
            stirrers: vec![crate::disc::Stirrer {
                a: self.a,
                mass: self.m_total() / M_SUN_G,
                half_width_hill: if r.zone_hill > 0.0 {
                    r.zone_hill
                } else {
                    accretion::FEEDING_C
                },
            }],
        }
    }

    /// One trial step of `dt` yr from this state: the new state and the relative mass
    /// change that decides acceptance.
    fn try_step(
        &self,
        params: &Params,
        disc: &Disc,
        orbit: Option<OrbitTimescales>,
        dt: f64,
    ) -> Result<(Planet, f64), GrowthError> {
        let mut next = self.clone();
        let dts = dt * YEAR_S;
        let m_star = disc.params().m_star * M_SUN_G;
        let Some(local) = disc.local(self.a) else {
            if self.a < disc.params().r_in {
                return Ok((self.inside_inner_edge(dt), 0.0));
            }
            return Err(GrowthError::OutsideDisc { a: self.a });
        };
        let a_cm = self.a * AU_CM;
        let omega = libm::sqrt(G_CGS * m_star / (a_cm * a_cm * a_cm));
        let m_t = self.m_total();
        let r_h = hill_radius(a_cm, m_t, m_star);

        // Solids (3.7)–(3.8) at the start-of-step state.
        let (e_p, i_p) = match &self.frozen {
            Some(f) => (libm::sqrt(f.e2), libm::sqrt(f.i2)),
            None => (local.e_p, local.i_p),
        };
        let (e_t, i_t) = match params.fixed_hill_e {
            Some(et) => (et, 0.5 * et),
            None => (a_cm * e_p / r_h, a_cm * i_p / r_h),
        };
        let (e_p, i_p) = (e_t * r_h / a_cm, i_t * r_h / a_cm);
        let zone_hill = accretion::feeding_half_width_hill(e_t);
        let (lo, hi) = accretion::feeding_zone(self.a, self.e, zone_hill * r_h / AU_CM);
        let (sigma_s, available) = match &self.frozen {
            // Solid accretion off: no zone mass, no P_coll, no ejection (nothing is taken).
            _ if !params.solid_accretion => (0.0, 0.0),
            Some(f) => (f.mean_sigma(lo, hi), f.available(lo, hi)),
            None => {
                let p = disc.profile();
                let (m, area) = zone_mass_area(&p.r, &p.sigma_s, lo, hi);
                (if area > 0.0 { m / area } else { 0.0 }, m)
            }
        };
        let r_p = params.planetesimal.radius;
        let mut mdot_c = if params.solid_accretion {
            solid_rate(
                sigma_s,
                r_h,
                omega,
                p_coll(self.r_capture + r_p, r_h, e_t, i_t),
            )
        } else {
            0.0
        };
        let mut mdot_ej = if params.ejection && params.solid_accretion {
            mdot_c * ejection_ratio(m_t, self.r_capture, a_cm, m_star)
        } else {
            0.0
        };
        let demand = (mdot_c + mdot_ej) * dts;
        if demand > available {
            let f = if demand > 0.0 {
                available / demand
            } else {
                0.0
            };
            mdot_c *= f;
            mdot_ej *= f;
        }
        next.m_core = self.m_core + mdot_c * dts;
        let p_c = self.structure.as_ref().map_or(0.0, |s| s.p_core);
        next.r_core = core_radius(next.m_core, p_c, params.core_pressure_unit);

        let env_planet = |m_c: f64, r_c: f64| envelope::Planet {
            core_mass: m_c,
            core_radius: r_c,
            star_mass: m_star,
            a: a_cm,
        };
        // Gas limit (3.19)–(3.22) at the start-of-step state (not evaluated without gas
        // accretion).
        let mdot_max = if params.gas_accretion {
            let half = 0.5 * r_h / AU_CM;
            let flow = |r: f64| disc.local(r).map_or(0.0, |l| gas::disc_flow(&l));
            let flow_lim = gas::flow_limit(flow(self.a - half), flow(self.a + half));
            let r_out = match &self.structure {
                Some(s) => s.outer_radius,
                None => envelope::boundary::outer_radius(
                    &params.envelope,
                    &env_planet(self.m_core, self.r_core),
                    &local,
                    m_t,
                ),
            };
            let v_rel = gas::relative_speed(local.c_s, omega, r_out);
            gas::max_rate(gas::bondi_limit(r_out, local.rho_mid, v_rel), flow_lim)
        } else {
            0.0
        };

        // Envelope.
        let planet_new = env_planet(next.m_core, next.r_core);
        let fail = |source: EnvelopeError| GrowthError::Envelope {
            t: self.t,
            m_core: next.m_core / M_EARTH_G,
            source,
        };
        let mut mdot_env = 0.0;
        // The jump from the booked envelope mass to the structure's when they differ (a fresh
        // structure at switch-on or after a collision; a disc that ran short): a change of
        // state, not a rate, so halving the step would not shrink it and the step control
        // does not count it.
        let mut reset = 0.0;
        // Detached growth at the gas limit with no structure to evolve.
        let at_gas_limit = |m_env: f64| (mdot_max, m_env + mdot_max * dts);
        // Gas gone at the planet (accreted or dispersed): no envelope can attach and none is
        // accreted; an existing envelope keeps its mass and counts as detached.
        let gas_here = local.p_mid > 0.0 && local.rho_mid > 0.0 && local.c_s > 0.0;
        if !gas_here && self.structure.is_some() {
            next.phase = Phase::Detached;
        }
        if params.gas_accretion && next.m_core >= params.envelope_on_mass && gas_here {
            // The structure to detach from, when the demand exceeds the supply.
            let mut detach_from = None;
            match (&self.structure, self.phase) {
                (None, Phase::Detached) => {
                    // A detached remnant without a structure (see above).
                    (mdot_env, next.m_env) = at_gas_limit(self.m_env);
                    next.detached_unsolved += 1;
                }
                (None, _) => {
                    // Switch-on, or a collision remnant: the static envelope at
                    // L = G m_c ṁ_c / r_c (2.23). A remnant keeping more envelope than that
                    // returns the excess to the disc (ṁ_e < 0). Without a static solution
                    // (a remnant core above the critical mass) the envelope it has is kept
                    // and it is detached: runaway accretion at the gas limit.
                    let lum = G_CGS * next.m_core * mdot_c / next.r_core;
                    match envelope::solve_attached(&params.envelope, &planet_new, &local, lum) {
                        Ok(s) => {
                            mdot_env = (s.envelope_mass - self.m_env) / dts;
                            reset = s.envelope_mass - self.m_env;
                            next.m_env = s.envelope_mass;
                            next.phase = Phase::Attached;
                            next.structure = Some(s);
                        }
                        Err(EnvelopeError::Supercritical { .. }) => {
                            next.phase = Phase::Detached;
                            (mdot_env, next.m_env) = at_gas_limit(self.m_env);
                            next.detached_unsolved += 1;
                        }
                        Err(e) => return Err(fail(e)),
                    }
                }
                (Some(prev), Phase::Attached) => {
                    let res =
                        envelope::evolve(&params.envelope, prev, &planet_new, &local, dts, None);
                    let attached_ok = match &res {
                        Ok(st) => st.mdot_env <= mdot_max,
                        Err(EnvelopeError::Supercritical { .. }) => false,
                        Err(e) => return Err(fail(e.clone())),
                    };
                    if attached_ok {
                        let st = res.expect("checked above");
                        // The disc's gas decides the booked mass (it may have run short, or
                        // the gas returned may differ by round-off): the demand closes the gap
                        // to the structure, and the gap is not counted as this step's change.
                        mdot_env = (st.structure.envelope_mass - self.m_env) / dts;
                        reset = prev.envelope_mass - self.m_env;
                        next.m_env = st.structure.envelope_mass;
                        next.structure = Some(st.structure);
                    } else {
                        next.phase = Phase::Detached;
                        detach_from = Some(prev);
                    }
                }
                (Some(prev), _) => detach_from = Some(prev),
            }
            if let Some(prev) = detach_from {
                // Demand above supply (or no static envelope): detach (3.22).
                let m_e = self.m_env + mdot_max * dts;
                mdot_env = mdot_max;
                next.m_env = m_e;
                let d = Detached {
                    envelope_mass: m_e,
                    mdot_env: mdot_max,
                };
                match envelope::evolve(&params.envelope, prev, &planet_new, &local, dts, Some(d)) {
                    Ok(st) => next.structure = Some(st.structure),
                    Err(_) => next.detached_unsolved += 1,
                }
            }
        }
        next.r_capture = match (&next.structure, next.phase) {
            (Some(s), Phase::Attached | Phase::Detached) => {
                let eos = &params.envelope.eos;
                let shells: Vec<(f64, f64)> = s
                    .shells
                    .iter()
                    .map(|sh| {
                        let st = eos.state(libm::log(sh.p), libm::log(sh.t));
                        (sh.r, libm::exp(st.ln_rho))
                    })
                    .collect();
                let v_inf = libm::sqrt(e_p * e_p + i_p * i_p) * omega * a_cm;
                let r_h_new = hill_radius(a_cm, next.m_total(), m_star);
                capture_radius(
                    &shells,
                    next.r_core,
                    next.m_total(),
                    r_h_new,
                    r_p,
                    params.planetesimal.density,
                    v_inf,
                )
            }
            _ => next.r_core,
        };

        // Planetesimals of a fixed disc: removal and stirring by this planet.
        if let Some(f) = next.frozen.as_mut() {
            f.removed += (mdot_c + mdot_ej) * dts;
            let h = local.h / a_cm;
            let eta = -0.5 * h * h * local.dlnp_dlnr;
            f.stir(
                m_t / m_star,
                zone_hill,
                sigma_s,
                local.rho_mid,
                eta,
                a_cm,
                omega,
                m_star,
                &params.planetesimal,
                dts,
            );
        }

        // Orbit: the orbit-averaged laws of the disc forces, tapered at the inner edge, so
        // an inward migrator parks there (a ∝ exp(−t/τ_a) away from it).
        if let Some(o) = orbit {
            let some = |t: f64| (t.is_finite() && t != 0.0).then_some(t);
            let d = Damping {
                tau_a: some(o.tau_a),
                tau_e: some(o.tau_e),
                tau_i: some(o.tau_i),
                inner_edge: Some(disc.params().r_in),
            };
            let start = averaged::Orbit {
                a: self.a,
                e: self.e,
                inc: self.i,
            };
            let mu = G_AU_MSUN_YR * (disc.params().m_star + m_t / M_SUN_G);
            let (end, _) = averaged::evolve(start, &d, mu, dt);
            (next.a, next.e, next.i) = (end.a, end.e, end.inc);
        }

        next.t = self.t + dt;
        next.rates = Rates {
            mdot_core: mdot_c,
            mdot_ejected: mdot_ej,
            mdot_env,
            mdot_env_max: mdot_max,
            zone_lo: lo,
            zone_hi: hi,
            zone_hill,
            sigma_s,
        };
        let change = ((next.m_core - self.m_core) / self.m_core)
            .max((next.m_total() - m_t - reset).abs() / m_t)
            .max((next.a - self.a).abs() / self.a);
        Ok((next, change))
    }
}

impl Planet {
    /// A step of `dt` yr inside the disc's inner edge: no gas and no planetesimals there, so
    /// nothing is accreted and nothing migrates [E17 §5.2]; an envelope keeps its mass and
    /// counts as detached (as where the gas is gone).
    fn inside_inner_edge(&self, dt: f64) -> Planet {
        let mut next = self.clone();
        next.t = self.t + dt;
        next.rates = Rates {
            zone_lo: self.a,
            zone_hi: self.a,
            ..Rates::default()
        };
        if self.structure.is_some() {
            next.phase = Phase::Detached;
        }
        next
    }
}

/// Local conditions at `a` (AU) in `disc`, for callers that need them alongside a step.
pub fn local_at(disc: &Disc, a: f64) -> Result<Local, GrowthError> {
    disc.local(a).ok_or(GrowthError::OutsideDisc { a })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::disc::DiscParams;

    /// A collision remnant keeps more envelope than its core can hold attached (the case that
    /// pinned the formation step at 1e-3 yr): the next step resets the envelope to the static
    /// solution, returns the excess to the disc, and is not cut for it.
    #[test]
    fn a_remnant_envelope_above_the_static_one_returns_to_the_disc() {
        let params = Params::default();
        let mut disc = Disc::new(DiscParams {
            n_cells: 120,
            ..DiscParams::default()
        })
        .unwrap();
        let mut p = Planet::new(&params, &disc, 0.3 * M_EARTH_G, 1.5, 0.0, 0.0, false).unwrap();
        // What the formation driver does: the planet holds what the disc gave.
        let step = |p: &mut Planet, disc: &mut Disc| {
            let (core0, env0) = (p.m_core, p.m_env);
            let dt = p.step(&params, disc, None, 10.0).unwrap();
            let taken = disc.advance(dt, &p.forcing(1.0));
            p.m_core = core0 + taken.solids_accreted[0] * M_SUN_G;
            p.m_env = env0 + taken.gas[0] * M_SUN_G;
            (dt, taken.gas[0] * M_SUN_G)
        };
        // Grow an attached envelope first.
        while p.structure.is_none() || p.t < 100.0 {
            step(&mut p, &mut disc);
        }
        assert_eq!(p.phase, Phase::Attached);
        // The remnant: 10 % of the core mass as envelope, structure to be solved afresh.
        let excess = 0.1 * p.m_core;
        p.m_env += excess;
        p.structure = None;
        p.phase = Phase::Solid;
        let (env0, acc0) = (p.m_env, disc.budget().accreted_by_planets);
        let (dt, gas) = step(&mut p, &mut disc);
        assert_eq!(dt, 10.0, "the reset must not cut the step");
        assert_eq!(p.phase, Phase::Attached);
        let s_env = p.structure.as_ref().unwrap().envelope_mass;
        assert!(s_env < env0 - 0.9 * excess, "static envelope {s_env} g");
        let back = -gas;
        // The disc got the excess (to round-off), and its books still close.
        assert!(
            (p.m_env - s_env).abs() <= 1e-9 * env0,
            "booked {} g against the structure's {s_env} g",
            p.m_env
        );
        let booked = (acc0 - disc.budget().accreted_by_planets) * M_SUN_G;
        assert!(
            (booked - back).abs() <= 1e-9 * back,
            "booked {booked} g of {back} g"
        );
        assert!(disc.budget().relative_error() < 1e-12);
        // The following steps grow again instead of staying pinned.
        for _ in 0..5 {
            step(&mut p, &mut disc);
        }
        assert!(p.dt_next >= 5.0, "dt_next = {} yr", p.dt_next);
    }

    /// A bare remnant core above the critical mass has no static envelope: it detaches and
    /// accretes at the gas limit instead of stopping the run.
    #[test]
    fn a_remnant_core_above_the_critical_mass_detaches() {
        // No solids: the switch-on luminosity G m_c ṁ_c / r_c is 0, as searched below.
        let params = Params {
            solid_accretion: false,
            ..Params::default()
        };
        let disc = Disc::new(DiscParams {
            n_cells: 120,
            ..DiscParams::default()
        })
        .unwrap();
        let local = disc.local(1.5).unwrap();
        let supercritical = [10.0, 20.0, 40.0, 80.0].into_iter().find_map(|m| {
            let p = Planet::new(&params, &disc, m * M_EARTH_G, 1.5, 0.0, 0.0, false).unwrap();
            let planet = envelope::Planet {
                core_mass: p.m_core,
                core_radius: p.r_core,
                star_mass: M_SUN_G,
                a: 1.5 * AU_CM,
            };
            // The switch-on luminosity of a core that accretes nothing.
            let res = envelope::solve_attached(&params.envelope, &planet, &local, 0.0);
            matches!(res, Err(EnvelopeError::Supercritical { .. })).then_some(p)
        });
        let mut p = supercritical.expect("a supercritical core below 80 M_earth");
        let dt = p.step(&params, &disc, None, 10.0).unwrap();
        assert_eq!(p.phase, Phase::Detached);
        assert!(p.structure.is_none());
        assert!(p.m_env > 0.0 && p.rates.mdot_env == p.rates.mdot_env_max);
        assert_eq!(dt, 10.0);
    }
}
