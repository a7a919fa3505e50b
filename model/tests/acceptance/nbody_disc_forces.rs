//! Disc forces [E17 (4.7)–(4.9)] against their analytic decay laws, for every
//! integrator.
use crate::common;

use model::nbody::elements;
use model::nbody::{Damping, Simulation};
use model::units::G_AU_MSUN_YR;

/// One planet (1e-6 M_sun at 1 AU) with the given damping; returns elements sampled at
/// t/τ = 0.1 … 1 for integrator `name`.
fn track(name: &str, damping: Damping, el: [f64; 6], tau: f64) -> Vec<(f64, elements::Elements)> {
    let mut b = common::body_el("p", 1.0, 1e-6, 0.0, el);
    b.damping = damping;
    let (_, integ) = common::integrators(1, 1.0)
        .into_iter()
        .find(|(n, _)| *n == name)
        .unwrap();
    let mut sim = Simulation::new(common::star(1.0, 0.0), vec![b], integ, 1e9, 0.0);
    (1..=10)
        .map(|k| {
            let t = tau * k as f64 / 10.0;
            common::advance_to(&mut sim, t);
            let b = &sim.bodies[0];
            (
                t,
                elements::from_cartesian(G_AU_MSUN_YR * (1.0 + b.mass), b.x, b.v),
            )
        })
        .collect()
}

const INTEGRATORS: [&str; 4] = ["ias15", "whfast", "hybrid", "bs"];

#[test]
fn migration_follows_exponential_inward_and_outward() {
    let tau = 300.0;
    for name in INTEGRATORS {
        for sign in [1.0, -1.0] {
            let d = Damping {
                tau_a: Some(sign * tau),
                ..Default::default()
            };
            for (t, el) in track(name, d, [1.0, 0.0, 0.0, 0.0, 0.0, 0.0], tau) {
                let want = (-t / (sign * tau)).exp();
                let rel = (el.a - want).abs() / want;
                assert!(
                    rel < 1e-4,
                    "{name} tau_a = {}: a({t}) = {} vs {want}, rel {rel:e}",
                    sign * tau,
                    el.a
                );
            }
        }
    }
}

#[test]
fn eccentricity_damping_follows_exponential() {
    let tau = 200.0;
    for name in INTEGRATORS {
        let d = Damping {
            tau_e: Some(tau),
            ..Default::default()
        };
        for (t, el) in track(name, d, [1.0, 0.01, 0.0, 0.0, 0.0, 0.0], tau) {
            let want = 0.01 * (-t / tau).exp();
            let rel = (el.e - want).abs() / want;
            assert!(
                rel < 0.01,
                "{name}: e({t}) = {} vs {want}, rel {rel:e}",
                el.e
            );
        }
    }
}

#[test]
fn inclination_damping_follows_exponential() {
    let tau = 200.0;
    let i0 = 0.01f64.to_degrees();
    for name in INTEGRATORS {
        let d = Damping {
            tau_i: Some(tau),
            ..Default::default()
        };
        for (t, el) in track(name, d, [1.0, 0.0, i0, 30.0, 0.0, 0.0], tau) {
            let want = 0.01 * (-t / tau).exp();
            let rel = (el.inc - want).abs() / want;
            assert!(
                rel < 0.01,
                "{name}: i({t}) = {} vs {want}, rel {rel:e}",
                el.inc
            );
        }
    }
}
