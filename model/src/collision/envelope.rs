//! Corrected old model for envelope-rich pairs ([E17 §4.1.1, §5.5]): the cores
//! merge perfectly; the smaller body's envelope is always lost; the bigger body keeps its
//! envelope when the impact energy does not exceed the envelope's binding energy.

use super::{
    geometry::ImpactQuantities, Body, Diagnostics, EnvelopeOutcome, Outcome, Regime, Remnant,
};
use crate::vec3::{add, scale};

/// One-shell estimate of [E17 (4.5)] when no binding energy is supplied: the envelope as a single
/// shell of mass m_env on the core at the body's radius, |E| = G (m_core + m_env/2) m_env / R.
/// The detection radius is smaller than the envelope's outer radius, so this overestimates
/// |E_bind| (the envelope is kept more readily); the outcome flags that it was estimated.
pub fn estimated_binding_energy(body: &Body, g: f64) -> f64 {
    let m_env = body.envelope_mass.unwrap_or(0.0);
    let m_core = body.mass - m_env;
    g * (m_core + 0.5 * m_env) * m_env / body.radius
}

pub(crate) fn resolve(
    target: &Body,
    impactor: &Body,
    iq: &ImpactQuantities,
    g: f64,
    diagnostics: Diagnostics,
) -> Outcome {
    let (mt, mi) = (target.mass, impactor.mass);
    let m_tot = mt + mi;
    let env_big = target.envelope_mass.unwrap_or(0.0);
    let env_small = impactor.envelope_mass.unwrap_or(0.0);
    // D4: E_coll = ½ m_small v_imp², the real (two-body corrected) impact speed.
    let impact_energy = 0.5 * mi * iq.v_coll * iq.v_coll;
    let (binding_energy, estimated) = match target.envelope_binding_energy {
        Some(e) => (e.abs(), false),
        None => (estimated_binding_energy(target, g), true),
    };
    let retained = impact_energy <= binding_energy;
    let kept_env = if retained { env_big } else { 0.0 };
    // Written as total − lost so that a kept envelope closes the budget exactly.
    let lost = env_small + (env_big - kept_env);
    let m_rem = m_tot - lost;
    let x_cm = add(target.x, scale(iq.r, mi / m_tot));
    let v_cm = add(target.v, scale(iq.v, mi / m_tot));
    let (rt, ri) = (target.radius, impactor.radius);
    let radius = libm::cbrt(m_rem * (rt * rt * rt + ri * ri * ri) / m_tot);
    let debris = (m_tot - m_rem).max(0.0);
    Outcome {
        regime: Regime::EnvelopeMerge,
        target_index: 0,
        diagnostics,
        remnants: vec![Remnant {
            mass: m_rem,
            radius,
            x: x_cm,
            v: v_cm,
            envelope_mass: kept_env,
        }],
        debris_mass: debris,
        debris_momentum: scale(v_cm, debris),
        debris_x: x_cm,
        merged_bound_pair: false,
        envelope: Some(EnvelopeOutcome {
            impact_energy,
            binding_energy,
            binding_energy_estimated: estimated,
            envelope_retained: retained,
        }),
    }
}
