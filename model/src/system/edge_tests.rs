//! The disc's inner edge and the N-body step that follows the system (issue 17, items 1
//! and 3): bodies inside r_in, parking at r_in, the trap outside it, the hybrid step, the
//! lone-body laws and the slicing of a step after a merger.

use super::*;
use crate::nbody::hybrid::Hybrid;
use crate::nbody::ias15::{self, Ias15};

fn embryo(name: &str, a: f64, mass: f64) -> Embryo {
    Embryo {
        name: name.into(),
        mass,
        a,
        e: 0.0,
        inc: 1e-3,
        node: 0.0,
        peri: 0.0,
        mean_anomaly: 0.0,
    }
}

/// The driver tests' formation run, with the hybrid step following the system.
fn config(t_end: f64, embryos: Vec<Embryo>) -> Config {
    let mut c = super::tests::config(t_end, embryos);
    c.nbody.integrator = Integrator::Hybrid(Hybrid::new(0.01, ias15::DEFAULT_EPSILON));
    c.nbody.dt_fraction = Some(DEFAULT_DT_FRACTION);
    c
}

/// Puts body and planet `k` on a circular orbit of radius `a` (AU) in the reference plane.
fn place(run: &mut SystemRun, k: usize, a: f64) {
    let sim = &mut run.nbody.sim;
    let b = &mut sim.bodies[k];
    let mu = G_AU_MSUN_YR * (sim.star.mass + b.mass);
    let el = Elements {
        a,
        e: 0.0,
        inc: 0.0,
        omega_node: 0.0,
        omega_peri: 0.0,
        mean_anomaly: 0.0,
    };
    (b.x, b.v) = elements::to_cartesian(mu, &el);
    run.planets[k].1.a = a;
}

fn hybrid_dt(run: &SystemRun) -> f64 {
    match &run.nbody.sim.integrator {
        Integrator::Hybrid(h) => h.dt,
        _ => unreachable!(),
    }
}

/// Item 1 (a): a planet set inside r_in (as after a scattering) takes no gas, solids or
/// migration there, stays in the N-body and the run reaches its end with the budget closed.
#[test]
fn a_planet_inside_the_inner_edge_runs_to_the_end() {
    let mut run = SystemRun::new(config(
        100.0,
        vec![embryo("in", 0.2, 1.0), embryo("out", 2.0, 0.1)],
    ))
    .unwrap();
    place(&mut run, 0, 0.08);
    let m0 = run.planets[0].1.m_total();
    while !run.advance(100_000).unwrap().done {}
    assert_eq!(run.time(), 100.0);
    let r = run.records().iter().find(|r| r.name == "in").unwrap();
    assert_eq!(r.fate, Fate::CloseIn, "{r:?}");
    assert!((r.a - 0.08).abs() < 1e-3, "{r:?}");
    assert_eq!(
        run.planets[0].1.m_total(),
        m0,
        "nothing accreted inside r_in"
    );
    assert!(run.nbody.sim.bodies[0].damping.is_none());
    assert_eq!(run.records()[1].fate, Fate::Survived);
    let b = run.budget();
    assert!(b.relative_error < 1e-10, "{b:?}");
}

/// Item 1 (b): an inward migrator (a prescribed constant τ_a: no torque reversal near r_in)
/// parks at r_in within 1 %, in the N-body (two bodies) and by the lone-body laws, and the
/// run reaches its end with the budget closed (c).
#[test]
fn an_inward_migrator_parks_at_the_inner_edge() {
    let d = Damping {
        tau_a: Some(300.0),
        tau_e: Some(10.0),
        tau_i: Some(10.0),
        inner_edge: Some(0.1),
    };
    for embryos in [
        vec![embryo("in", 0.115, 0.1), embryo("out", 0.3, 0.1)],
        vec![embryo("in", 0.115, 0.1)],
    ] {
        let lone = embryos.len() == 1;
        let mut run = SystemRun::new(config(150.0, embryos)).unwrap();
        run.prescribed = Some(d);
        let mut a_min = f64::INFINITY;
        while !run.advance(10_000).unwrap().done {
            a_min = a_min.min(run.planets[0].1.a);
        }
        assert_eq!(run.time(), 150.0);
        let r = &run.records()[0];
        assert!(
            a_min >= 0.1 && r.a >= 0.1 && r.a <= 0.101,
            "lone {lone}: {r:?}, a_min {a_min}"
        );
        assert_eq!(r.fate, Fate::CloseIn);
        assert_eq!(
            run.skips().single_body_averaged > 0,
            lone,
            "{:?}",
            run.skips()
        );
        let b = run.budget();
        assert!(b.relative_error < 1e-10, "{b:?}");
    }
}

/// The disc's own torques: a 5 M⊕ planet migrating inward from 0.2 AU is held by the torque
/// reversal where Σ rises steeply outward just beyond r_in (Masset et al. 2006), about
/// 1.2 r_in, and never crosses r_in (decision F16).
#[test]
fn a_planet_held_by_the_edge_trap_never_crosses_the_inner_edge() {
    let mut run = SystemRun::new(config(2e5, vec![embryo("p", 0.2, 5.0)])).unwrap();
    let mut a_min = f64::INFINITY;
    while !run.advance(1).unwrap().done {
        a_min = a_min.min(run.planets[0].1.a);
    }
    let r = &run.records()[0];
    // Measured: a_min = 0.1165 AU, a = 0.1198 AU at 2e5 yr.
    assert!((0.1..0.13).contains(&a_min), "a_min = {a_min}, {r:?}");
    assert!(r.a > 0.1 && r.a < 0.13, "{r:?}");
    assert!(run.budget().relative_error < 1e-10);
}

/// Item 3: the hybrid step is `dt_fraction` of the shortest current pericentre passage time,
/// set at every formation step.
#[test]
fn the_hybrid_step_follows_the_innermost_pericentre() {
    let mut inner = embryo("a", 1.0, 0.1);
    inner.e = 0.3;
    let mut run = SystemRun::new(config(100.0, vec![inner, embryo("b", 3.0, 0.1)])).unwrap();
    run.advance(1).unwrap();
    let sim = &run.nbody.sim;
    let mu = G_AU_MSUN_YR * (sim.star.mass + sim.bodies[0].mass);
    let q: f64 = 0.7;
    let want = DEFAULT_DT_FRACTION * std::f64::consts::TAU * (q.powi(3) / mu).sqrt();
    assert!(
        (hybrid_dt(&run) / want - 1.0).abs() < 1e-6,
        "{} vs {want}",
        hybrid_dt(&run)
    );
    // The inner body moved in: the next step follows it.
    while run.state != StepState::Idle {
        run.advance(1).unwrap();
    }
    place(&mut run, 0, 0.5);
    run.advance(1).unwrap();
    let want = DEFAULT_DT_FRACTION * std::f64::consts::TAU * (0.125 / mu).sqrt();
    assert!(
        (hybrid_dt(&run) / want - 1.0).abs() < 1e-6,
        "{} vs {want}",
        hybrid_dt(&run)
    );
}

/// Item 3: a lone body under disc forces follows the orbit-averaged laws (a skip), and they
/// agree with the N-body of the same forces.
#[test]
fn a_lone_body_under_disc_forces_follows_the_averaged_laws() {
    let mut e = embryo("only", 1.0, 1.0);
    e.e = 0.05;
    e.inc = 0.02;
    let mut cfg = config(2e3, vec![e]);
    cfg.physics.solid_accretion = false;
    cfg.physics.gas_accretion = false;
    let mut skip = SystemRun::new(cfg.clone()).unwrap();
    while !skip.advance(1_000_000).unwrap().done {}
    assert_eq!(skip.skips().single_body_averaged, skip.steps());
    cfg.skips = false;
    cfg.nbody.integrator = Integrator::Ias15(Ias15::new(1, ias15::DEFAULT_EPSILON, 0.01));
    let mut full = SystemRun::new(cfg).unwrap();
    while !full.advance(1_000_000).unwrap().done {}
    let (s, f) = (&skip.records()[0], &full.records()[0]);
    assert!(
        f.a < 0.999 && f.e < 0.04 && f.inc < 0.015,
        "the forces acted: {f:?}"
    );
    assert!((s.a / f.a - 1.0).abs() < 1e-5, "a: {} vs {}", s.a, f.a);
    assert!((s.e / f.e - 1.0).abs() < 1e-3, "e: {} vs {}", s.e, f.e);
    assert!(
        (s.inc / f.inc - 1.0).abs() < 1e-3,
        "i: {} vs {}",
        s.inc,
        f.inc
    );
}

/// Item 3 and decision N17: after a merger leaves one body mid-step, the rest of that step
/// stays in the N-body wherever the slices end, so a run sliced into single steps and
/// restarted from its serialised state at every slice is bit-identical to a straight one.
#[test]
fn a_merger_mid_step_does_not_change_the_rest_of_the_step() {
    // Two orbits of 1 AU, one inclined by 0.01 rad, that meet at its node after a quarter
    // orbit at ~0.3 km/s: a merger into one near-circular body.
    let mut a = embryo("a", 1.0, 0.5);
    let mut b = embryo("b", 1.0, 0.3);
    a.inc = 0.0;
    a.mean_anomaly = 0.5 * std::f64::consts::PI;
    b.inc = 0.01;
    b.mean_anomaly = 0.5 * std::f64::consts::PI;
    let mut cfg = config(100.0, vec![a, b]);
    cfg.physics.migration = false;
    cfg.physics.damping = false;
    cfg.nbody.integrator = Integrator::Ias15(Ias15::new(2, ias15::DEFAULT_EPSILON, 0.01));
    let mut whole = SystemRun::new(cfg.clone()).unwrap();
    while !whole.advance(1_000_000).unwrap().done {}
    assert_eq!(whole.collisions().len(), 1, "{:?}", whole.result());
    assert!(whole.collisions()[0].t < 1.0);
    assert!(whole.skips().single_body > 0);
    let mut sliced = SystemRun::new(cfg).unwrap();
    loop {
        let done = sliced.advance(1).unwrap().done;
        sliced = serde_json::from_str(&serde_json::to_string(&sliced).unwrap()).unwrap();
        if done {
            break;
        }
    }
    assert_eq!(
        serde_json::to_string(&whole.result()).unwrap(),
        serde_json::to_string(&sliced.result()).unwrap()
    );
    assert!(whole.budget().relative_error < 1e-10);
}

/// F19: the migration limit bounds the step by the time scale the forces apply, τ_a / s(a)
/// in the taper zone, so a planet parked near r_in is not held at short steps by a torque
/// that the taper has all but switched off. A 10 M⊕ planet of fixed mass placed at
/// r_in (1 + 0.1 w) (s = 0.028) over 2000 yr. Before F19 the limit used the untapered
/// τ_a: steps of max(dt_min, f_mig |τ_a|).
#[test]
fn a_planet_in_the_taper_zone_is_not_pinned_by_the_untapered_torque() {
    let mut cfg = config(2000.0, vec![embryo("p", 0.2, 10.0)]);
    cfg.physics.solid_accretion = false;
    cfg.physics.gas_accretion = false;
    let (r_in, f_mig, dt_min) = (cfg.disc.r_in, cfg.steps.f_mig, cfg.steps.dt_min);
    let mut run = SystemRun::new(cfg).unwrap();
    let a0 = r_in * (1.0 + 0.1 * inner_edge::TAPER_WIDTH);
    place(&mut run, 0, a0);
    let disc = run.disc.as_deref().unwrap();
    let p = &run.planets[0].1;
    let tau = timescales_at(disc, &run.config.migration, 1.0, p, a0)
        .unwrap()
        .unwrap()
        .tau_a;
    let untapered_steps = 2000.0 / (f_mig * tau.abs()).max(dt_min);
    while !run.advance(100_000).unwrap().done {}
    let r = &run.records()[0];
    // τ_a is inward from r_in to beyond 0.114 AU here, so the planet may not move outward.
    // With short steps it did (main: 0.111 AU after 2000 yr of 10-yr steps; the untapered
    // limit with F19: 0.104 AU), a per-step drift in the taper zone not traced here.
    assert!(r.a >= r_in && r.a <= a0 * (1.0 + 1e-9), "{r:?}");
    assert!(
        (run.steps() as f64) < 0.25 * untapered_steps,
        "{} steps; the untapered limit (τ_a = {tau:.3e} yr) gives {untapered_steps:.0}",
        run.steps()
    );
}
