//! Collisions: contact time, fast pass-through, and perfect-merger conservation.
use crate::common;

use model::nbody::ias15::Ias15;
use model::nbody::whfast::WhFast;
use model::nbody::{Body, EventKind, Integrator, Simulation, Stop};
use model::units::G_AU_MSUN_YR;
use model::vec3;

/// Two massless bodies on the same circular orbit at r = 1 AU, one prograde, one
/// retrograde, meeting head-on. Their separation is 2r|sin((φ − 2ωt)/2)|, so first contact
/// at separation R is at t = (φ − 2 asin(R/2r)) / (2ω).
fn head_on(radius: f64, phase: f64) -> (Vec<Body>, f64) {
    let w = G_AU_MSUN_YR.sqrt();
    let mk = |name: &str, angle: f64, dir: f64| Body {
        name: name.into(),
        mass: 0.0,
        radius,
        x: [angle.cos(), angle.sin(), 0.0],
        v: [-dir * w * angle.sin(), dir * w * angle.cos(), 0.0],
        damping: Default::default(),
    };
    let bodies = vec![mk("pro", 0.0, 1.0), mk("retro", phase, -1.0)];
    let t_contact = (phase - 2.0 * (radius).asin()) / (2.0 * w);
    (bodies, t_contact)
}

#[test]
fn head_on_contact_at_analytic_time_for_every_integrator() {
    let (bodies, t_contact) = head_on(1e-3, 1.0);
    let period = 1.0;
    for (name, integ) in common::integrators(2, period) {
        let mut sim = Simulation::new(common::star(1.0, 0.0), bodies.clone(), integ, 1e9, 0.0);
        let stop = sim.advance(10.0, u64::MAX);
        let Stop::Event(ev) = stop else {
            panic!("{name}: no collision, got {stop:?}")
        };
        assert_eq!(ev.kind, EventKind::Collision);
        let err = (ev.t - t_contact).abs() / period;
        assert!(
            err < 1e-9,
            "{name}: contact at {} vs {t_contact}: {err:e} of an orbit",
            ev.t
        );
        let sep = vec3::norm(vec3::sub(sim.bodies[0].x, sim.bodies[1].x));
        assert!(
            (sep - 2e-3).abs() < 1e-9,
            "{name}: separation at contact {sep}"
        );
    }
}

#[test]
fn pass_through_faster_than_one_step_is_detected() {
    // Relative speed 4π AU/yr across 2e-5 AU: contact lasts ~2e-6 yr, the step is 0.02 yr.
    let (bodies, t_contact) = {
        let (mut b, t) = head_on(1e-5, 1.0);
        for x in &mut b {
            x.radius = 1e-5;
        }
        (b, t)
    };
    let mut sim = Simulation::new(
        common::star(1.0, 0.0),
        bodies,
        Integrator::Whfast(WhFast::new(0.02)),
        1e9,
        0.0,
    );
    let Stop::Event(ev) = sim.advance(1.0, u64::MAX) else {
        panic!("pass-through missed")
    };
    assert_eq!(ev.kind, EventKind::Collision);
    assert!(
        (ev.t - t_contact).abs() < 1e-6,
        "contact at {} vs {t_contact}",
        ev.t
    );
}

#[test]
fn merger_conserves_mass_momentum_and_booked_energy() {
    // Two Mars-mass bodies meeting head-on at 1 AU (one retrograde), plus Jupiter.
    let m = 3.2e-7;
    let r = 1e-4;
    let mut bodies = vec![
        common::body_el("a", 1.0, m, r, [1.0, 0.0, 0.0, 0.0, 0.0, 0.0]),
        common::body_el("b", 1.0, m * 0.7, r, [1.0, 0.0, 180.0, 0.0, 0.0, -57.3]),
    ];
    bodies.push(common::body_el(
        "jupiter",
        1.0,
        9.5e-4,
        4.7e-4,
        [5.2, 0.05, 1.3, 100.0, 14.0, 33.0],
    ));
    let mut sim = Simulation::new(
        common::star(1.0, 0.005),
        bodies,
        Integrator::Ias15(Ias15::new(3, 1e-9, 1e-3)),
        1000.0,
        0.0,
    );
    let Stop::Event(ev) = sim.advance(100.0, u64::MAX) else {
        panic!("no collision")
    };
    assert_eq!(ev.kind, EventKind::Collision);
    let (i, j) = (ev.bodies[0], ev.bodies[1]);
    let (a, b) = (sim.bodies[i].clone(), sim.bodies[j].clone());
    let mass = a.mass + b.mass;
    let com_v = vec3::scale(
        vec3::add(vec3::scale(a.v, a.mass), vec3::scale(b.v, b.mass)),
        1.0 / mass,
    );
    sim.merge(i, j);
    let merged = sim.bodies.iter().find(|x| x.name == "a").unwrap();
    assert_eq!(merged.mass, mass, "mass exact");
    let dv = vec3::norm(vec3::sub(merged.v, com_v)) / vec3::norm(com_v);
    assert!(dv < 1e-15, "COM velocity kept to {dv:e}");
    let e = common::max_energy_error(&mut sim, 200.0, 100);
    assert!(e < 3e-9, "energy with merger offset: {e:e}");
    assert_eq!(sim.bodies.len(), 2);
}
