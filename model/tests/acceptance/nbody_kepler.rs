//! Two-body orbits against the analytic Kepler solution (Kepler's equation solved by Newton
//! here, independently of the engine's universal-variable solver).
use crate::common;

use model::nbody::bs::Bs;
use model::nbody::ias15::Ias15;
use model::nbody::{Integrator, Simulation};
use model::units::G_AU_MSUN_YR;
use model::vec3;
use std::f64::consts::PI;

/// Analytic state (x, v) at time t for a body at pericentre on the x axis at t = 0, moving
/// +y: Kepler's equation by Newton, E − e sin E = M or e sinh F − F = M (a < 0).
fn analytic(a: f64, e: f64, mu: f64, t: f64) -> ([f64; 3], [f64; 3]) {
    let n = (mu / a.abs().powi(3)).sqrt();
    let m = n * t;
    let aa = a.abs();
    if e < 1.0 {
        let m = m.rem_euclid(2.0 * PI);
        let mut big_e = if e > 0.8 { PI } else { m };
        for _ in 0..100 {
            let d = (big_e - e * big_e.sin() - m) / (1.0 - e * big_e.cos());
            big_e -= d;
            if d.abs() < 1e-16 {
                break;
            }
        }
        let edot = n / (1.0 - e * big_e.cos());
        let b = aa * (1.0 - e * e).sqrt();
        (
            [aa * (big_e.cos() - e), b * big_e.sin(), 0.0],
            [-aa * big_e.sin() * edot, b * big_e.cos() * edot, 0.0],
        )
    } else {
        let mut f = (m / e).asinh();
        for _ in 0..200 {
            let d = (e * f.sinh() - f - m) / (e * f.cosh() - 1.0);
            f -= d;
            if d.abs() < 1e-16 {
                break;
            }
        }
        let fdot = n / (e * f.cosh() - 1.0);
        let b = aa * (e * e - 1.0).sqrt();
        (
            [aa * (e - f.cosh()), b * f.sinh(), 0.0],
            [-aa * f.sinh() * fdot, b * f.cosh() * fdot, 0.0],
        )
    }
}

/// Start on the analytic orbit at time `t0` and compare at `times` (absolute, > t0):
/// max |Δr|/|a|, skipping samples within r < 2q for eccentric orbits.
fn worst_error(integrator: Integrator, a: f64, e: f64, t0: f64, times: &[f64]) -> f64 {
    let mu = G_AU_MSUN_YR;
    let q = a.abs() * (1.0 - e).abs();
    let (x, v) = analytic(a, e, mu, t0);
    let body = model::nbody::Body {
        name: "p".into(),
        mass: 0.0,
        radius: 0.0,
        x,
        v,
        damping: Default::default(),
    };
    let mut sim = Simulation::new(common::star(1.0, 0.0), vec![body], integrator, 1e9, 0.0);
    let mut worst: f64 = 0.0;
    for &t in times {
        common::advance_to(&mut sim, t - t0);
        let (want, _) = analytic(a, e, mu, t);
        let got = sim.bodies[0].x;
        if e > 0.0 && vec3::norm(got) < 2.0 * q {
            continue;
        }
        worst = worst.max(vec3::norm(vec3::sub(got, want)) / a.abs());
    }
    worst
}

/// 100 orbits sampled 1000 times, from pericentre.
fn elliptic_times(a: f64, orbits: f64) -> Vec<f64> {
    let p = a.powf(1.5);
    (1..=1000).map(|k| orbits * p * k as f64 / 1000.0).collect()
}

/// Time from pericentre at which a hyperbolic orbit reaches r = 10|a|.
fn hyperbolic_leg(a: f64, e: f64) -> f64 {
    let aa = a.abs();
    let f = (11.0 / e).acosh();
    (e * f.sinh() - f) / (G_AU_MSUN_YR / aa.powi(3)).sqrt()
}

#[test]
fn ias15_two_body_orbits() {
    for e in [0.0, 0.5, 0.99] {
        let err = worst_error(
            Integrator::Ias15(Ias15::new(1, 1e-9, 1e-3)),
            1.0,
            e,
            0.0,
            &elliptic_times(1.0, 100.0),
        );
        eprintln!("ias15 e = {e}: max |dr|/a = {err:e}");
        assert!(err < 1e-10, "ias15 e = {e}: |dr|/a = {err:e}");
    }
    let err = worst_error(
        Integrator::Ias15(Ias15::new(1, 1e-9, 1e-3)),
        -1.0,
        1.5,
        -hyperbolic_leg(-1.0, 1.5),
        &(1..=400)
            .map(|k| hyperbolic_leg(-1.0, 1.5) * (2.0 * k as f64 / 400.0 - 1.0))
            .collect::<Vec<_>>(),
    );
    eprintln!("ias15 e = 1.5: max |dr|/a = {err:e}");
    assert!(err < 1e-10, "ias15 e = 1.5: |dr|/a = {err:e}");
}

#[test]
fn bs_two_body_orbits() {
    for e in [0.0, 0.5, 0.99] {
        let err = worst_error(
            Integrator::Bs(Bs::new(1e-14, 1e-3)),
            1.0,
            e,
            0.0,
            &elliptic_times(1.0, 100.0),
        );
        eprintln!("bs e = {e}: max |dr|/a = {err:e}");
        assert!(err < 1e-8, "bs e = {e}: |dr|/a = {err:e}");
    }
    let err = worst_error(
        Integrator::Bs(Bs::new(1e-14, 1e-3)),
        -1.0,
        1.5,
        -hyperbolic_leg(-1.0, 1.5),
        &(1..=400)
            .map(|k| hyperbolic_leg(-1.0, 1.5) * (2.0 * k as f64 / 400.0 - 1.0))
            .collect::<Vec<_>>(),
    );
    eprintln!("bs e = 1.5: max |dr|/a = {err:e}");
    assert!(err < 1e-8, "bs e = 1.5: |dr|/a = {err:e}");
}
