//! Stress: each case must complete with finite states and its maximum |ΔE/E| (sampled 100
//! times, merger offsets included) under the stated bound. An error or panic fails.
use crate::common;

use model::nbody::hybrid::Hybrid;
use model::nbody::ias15::Ias15;
use model::nbody::{Body, Integrator, Simulation};
use model::units::G_AU_MSUN_YR;

fn ias15(n: usize) -> Integrator {
    Integrator::Ias15(Ias15::new(n, 1e-9, 1e-3))
}

fn hybrid(dt: f64) -> Integrator {
    Integrator::Hybrid(Hybrid::new(dt, 1e-9))
}

fn check(
    label: &str,
    star_radius: f64,
    bodies: Vec<Body>,
    integ: Integrator,
    t_end: f64,
    bound: f64,
) {
    let mut sim = Simulation::new(common::star(1.0, star_radius), bodies, integ, 1000.0, 0.0);
    let e = common::max_energy_error(&mut sim, t_end, 100);
    eprintln!("{label}: max |dE/E| = {e:e}");
    assert!(e < bound, "{label}: max |dE/E| = {e:e} (bound {bound:e})");
}

#[test]
fn near_parabolic_orbit_around_point_mass() {
    // e = 0.999999: pericentre at 1e-6 a, ten orbits, with a second body to make it N-body.
    let bodies = || {
        vec![
            common::body_el(
                "comet",
                1.0,
                1e-6,
                0.0,
                [1.0, 0.999999, 10.0, 0.0, 0.0, 180.0],
            ),
            // A light perturber, so the comet's own energy dominates the total.
            common::body_el("planet", 1.0, 1e-6, 0.0, [5.2, 0.05, 1.3, 0.0, 0.0, 0.0]),
        ]
    };
    // At q = 1e-6 AU the kinetic energy is 2e6 |E|: round-off alone in x and v there is
    // ~1e-10 of E per passage, so the bound is set by conditioning, not by the integrator.
    check("ias15 e=0.999999", 0.0, bodies(), ias15(2), 10.0, 1e-9);
    check("hybrid e=0.999999", 0.0, bodies(), hybrid(0.01), 10.0, 1e-6);
}

#[test]
fn point_mass_encounter_at_1e_4_hill_radii() {
    // Two Earth-mass point masses at 1 AU; the second starts on a course that passes the
    // first at about 1e-4 of its Hill radius (r_H ≈ 0.01 AU), then they scatter.
    let m = 3.0e-6;
    let r_h = (m / 3.0f64).cbrt();
    let miss = 1e-4 * r_h;
    let w = G_AU_MSUN_YR.sqrt();
    let a = Body {
        name: "a".into(),
        mass: m,
        radius: 0.0,
        x: [1.0, 0.0, 0.0],
        v: [0.0, w, 0.0],
        damping: Default::default(),
    };
    // b approaches radially along x from outside, offset by `miss`, arriving after ~0.02 yr.
    let b = Body {
        name: "b".into(),
        mass: m,
        radius: 0.0,
        x: [1.1, miss, 0.0],
        v: [-5.0, w + 0.0, 0.0],
        damping: Default::default(),
    };
    check(
        "ias15 deep encounter",
        0.0,
        vec![a.clone(), b.clone()],
        ias15(2),
        1.0,
        1e-11,
    );
    // The bound is relative to a total energy smaller than the peak interaction energy
    // (G m²/d at 1e-4 r_H is ~6 |E|). The approach at 5 AU/yr covers 2.5 r_H per step, so the
    // far-field kicks before the switch dominate the error (3.4e-6 at dt = 0.005 yr).
    check(
        "hybrid deep encounter",
        0.0,
        vec![a, b],
        hybrid(0.005),
        1.0,
        1e-5,
    );
}

#[test]
fn hyperbolic_fly_by() {
    // A 1e-3 M_sun intruder on a hyperbolic orbit (e = 3) past Jupiter's orbit.
    let bodies = || {
        vec![
            common::body_el("jupiter", 1.0, 9.5e-4, 0.0, [5.2, 0.0, 0.0, 0.0, 0.0, 0.0]),
            common::body_el(
                "intruder",
                1.0,
                1e-3,
                0.0,
                [-3.0, 3.0, 20.0, 0.0, 0.0, -2.0],
            ),
        ]
    };
    check("ias15 fly-by", 0.0, bodies(), ias15(2), 40.0, 1e-12);
    check("hybrid fly-by", 0.0, bodies(), hybrid(0.02), 40.0, 1e-5);
}

#[test]
fn mass_ratio_1e_12() {
    let bodies = || {
        vec![
            common::body_el("jupiter", 1.0, 9.5e-4, 0.0, [5.2, 0.05, 0.0, 0.0, 0.0, 0.0]),
            common::body_el("dust", 1.0, 9.5e-16, 0.0, [5.3, 0.1, 1.0, 0.0, 0.0, 60.0]),
        ]
    };
    check("ias15 1e-12", 0.0, bodies(), ias15(2), 200.0, 1e-14);
    check("hybrid 1e-12", 0.0, bodies(), hybrid(0.05), 200.0, 1e-6);
}

#[test]
fn two_hundred_bodies() {
    let bodies: Vec<Body> = (0..200)
        .map(|k| {
            let f = k as f64;
            common::body_el(
                &format!("b{k}"),
                1.0,
                1e-9 * (1.0 + (f * 0.37).sin().abs()),
                1e-6,
                [
                    0.5 + 2.5 * f / 200.0,
                    0.02 * ((f * 0.7).sin().abs()),
                    0.5 * (f * 1.3).cos().abs(),
                    f * 37.0,
                    f * 71.0,
                    f * 113.0,
                ],
            )
        })
        .collect();
    check(
        "ias15 200 bodies",
        0.005,
        bodies.clone(),
        ias15(200),
        2.0,
        1e-12,
    );
    check("hybrid 200 bodies", 0.005, bodies, hybrid(0.01), 2.0, 1e-8);
}

#[test]
fn retrograde_and_polar_orbits() {
    let bodies = || {
        vec![
            common::body_el("pro", 1.0, 1e-5, 0.0, [1.0, 0.1, 0.0, 0.0, 0.0, 0.0]),
            common::body_el("retro", 1.0, 1e-5, 0.0, [1.6, 0.1, 180.0, 0.0, 0.0, 90.0]),
            common::body_el("polar", 1.0, 1e-5, 0.0, [2.5, 0.1, 90.0, 45.0, 30.0, 200.0]),
        ]
    };
    check("ias15 retro/polar", 0.0, bodies(), ias15(3), 100.0, 1e-13);
    check(
        "hybrid retro/polar",
        0.0,
        bodies(),
        hybrid(0.02),
        100.0,
        1e-6,
    );
}
