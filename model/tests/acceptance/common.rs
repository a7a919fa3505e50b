//! Shared helpers for the N-body acceptance tests.
#![allow(dead_code)]

use model::nbody::elements::{self, Elements};
use model::nbody::{Body, Damping, Integrator, Simulation, Star, Stop};
use model::scene::nbody::NbodyScene;
use model::scene::{Scene, SceneRun};
use model::units::G_AU_MSUN_YR;
use std::path::Path;

/// A shipped example scene.
pub fn shipped_scene(name: &str) -> NbodyScene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../deploy/scenes")
        .join(name);
    let text = std::fs::read_to_string(&path).unwrap();
    match Scene::from_toml_str(&text).unwrap() {
        Scene::Nbody(s) => s,
        other => panic!("{name} is a {} scene, not nbody", other.kind()),
    }
}

/// Run a scene to its end and return the run.
pub fn run_scene(scene: &NbodyScene) -> SceneRun {
    let mut run = Scene::Nbody(scene.clone()).start();
    while !run.advance(1_000_000).unwrap().done {}
    run
}

/// A body from elements (degrees) around a star of mass `m0`.
pub fn body_el(name: &str, m0: f64, mass: f64, radius: f64, el: [f64; 6]) -> Body {
    let d = std::f64::consts::PI / 180.0;
    let e = Elements {
        a: el[0],
        e: el[1],
        inc: el[2] * d,
        omega_node: el[3] * d,
        omega_peri: el[4] * d,
        mean_anomaly: el[5] * d,
    };
    let (x, v) = elements::to_cartesian(G_AU_MSUN_YR * (m0 + mass), &e);
    Body {
        name: name.into(),
        mass,
        radius,
        x,
        v,
        damping: Damping::default(),
    }
}

/// Advance to `t`, resolving nothing: panics on an event.
pub fn advance_to(sim: &mut Simulation, t: f64) {
    loop {
        match sim.advance(t, u64::MAX) {
            Stop::End => return,
            Stop::Slice => continue,
            Stop::Event(e) => panic!("unexpected event {e:?}"),
        }
    }
}

/// Advance to `t_end`, resolving collisions by merging and removing ejected/star bodies;
/// returns the number of events.
pub fn advance_resolving(sim: &mut Simulation, t_end: f64) -> usize {
    let mut n = 0;
    loop {
        match sim.advance(t_end, u64::MAX) {
            Stop::End => return n,
            Stop::Slice => continue,
            Stop::Event(e) => {
                n += 1;
                match e.kind {
                    model::nbody::EventKind::Collision => sim.merge(e.bodies[0], e.bodies[1]),
                    _ => {
                        sim.remove(e.bodies[0]);
                    }
                }
            }
        }
    }
}

pub fn star(mass: f64, radius: f64) -> Star {
    Star { mass, radius }
}

/// Largest |ΔE/E0| (with event offsets) sampled at `samples` times up to `t_end`.
pub fn max_energy_error(sim: &mut Simulation, t_end: f64, samples: usize) -> f64 {
    let mut worst: f64 = 0.0;
    for k in 1..=samples {
        let t = t_end * k as f64 / samples as f64;
        advance_resolving(sim, t);
        worst = worst.max(sim.energy_error());
        assert!(
            sim.bodies
                .iter()
                .all(|b| b.x.iter().chain(&b.v).all(|c| c.is_finite())),
            "non-finite state at t = {t}"
        );
    }
    worst
}

/// The integrators under test, by name, configured for a problem with shortest period `p`.
pub fn integrators(n: usize, p: f64) -> Vec<(&'static str, Integrator)> {
    use model::nbody::{bs::Bs, hybrid::Hybrid, ias15::Ias15, whfast::WhFast};
    vec![
        ("ias15", Integrator::Ias15(Ias15::new(n, 1e-9, p / 100.0))),
        ("whfast", Integrator::Whfast(WhFast::new(p / 50.0))),
        ("hybrid", Integrator::Hybrid(Hybrid::new(p / 50.0, 1e-9))),
        ("bs", Integrator::Bs(Bs::new(1e-14, p / 100.0))),
    ]
}
