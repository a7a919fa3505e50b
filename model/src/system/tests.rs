//! Formation driver tests: mass budget, bit-identical restart, collisions feeding back into
//! the planets, and the skips.

use super::*;
use crate::nbody::hybrid::Hybrid;
use crate::nbody::ias15::{self, Ias15};

fn embryo(name: &str, a: f64, mean_anomaly: f64) -> Embryo {
    Embryo {
        name: name.into(),
        mass: 0.0123,
        a,
        e: 0.0,
        inc: 1e-3,
        node: 0.0,
        peri: 0.0,
        mean_anomaly,
    }
}

/// A formation run of `embryos` to `t_end` yr on a coarse disc (120 cells), hybrid at a fixed
/// 0.2-yr step.
pub(super) fn config(t_end: f64, embryos: Vec<Embryo>) -> Config {
    Config {
        t_end: Some(t_end),
        continuation: 0.0,
        skips: true,
        star_radius: 0.005,
        disc: DiscParams {
            n_cells: 120,
            ..DiscParams::default()
        },
        growth: GrowthParams::default(),
        migration: migration::Params::default(),
        physics: Physics::default(),
        steps: StepControl::default(),
        nbody: NbodyConfig {
            integrator: Integrator::Hybrid(Hybrid::new(0.2, ias15::DEFAULT_EPSILON)),
            collision_model: CollisionModel::Ls2012,
            r_eject: 100.0,
            detection_radius: DetectionRadius::default(),
            dt_fraction: None,
            sph: None,
        },
        embryos,
    }
}

fn three() -> Vec<Embryo> {
    vec![
        embryo("e0", 2.0, 0.0),
        embryo("e1", 3.0, 2.0),
        embryo("e2", 4.5, 4.0),
    ]
}

fn run_to_end(run: &mut SystemRun, slice: u64) {
    while !run.advance(slice).unwrap().done {}
}

#[test]
fn mass_budget_closes_while_embryos_grow() {
    let mut run = SystemRun::new(config(3e4, three())).unwrap();
    run_to_end(&mut run, 1_000_000);
    let b = run.budget();
    assert!(b.relative_error < 1e-10, "{b:?}");
    assert!(
        b.planets > 3.0 * 0.0123 * crate::units::M_EARTH_MSUN,
        "embryos grew: {b:?}"
    );
    for r in run.records() {
        assert!(
            r.m_core > 0.0123 && r.m_core.is_finite() && r.m_env >= 0.0,
            "{r:?}"
        );
        assert!((r.t - 3e4).abs() < 1e-9);
    }
    let dt_mean = 3e4 / run.steps() as f64;
    assert!((10.0..=1e4).contains(&dt_mean), "mean step {dt_mean} yr");
}

#[test]
fn restart_from_serialised_slices_is_bit_identical() {
    let cfg = config(5e3, three());
    let mut whole = SystemRun::new(cfg.clone()).unwrap();
    run_to_end(&mut whole, 1_000_000);
    let mut sliced = SystemRun::new(cfg).unwrap();
    loop {
        let done = sliced.advance(37).unwrap().done;
        let bytes = serde_json::to_string(&sliced).unwrap();
        sliced = serde_json::from_str(&bytes).unwrap();
        if done {
            break;
        }
    }
    assert_eq!(
        serde_json::to_string(&whole.result()).unwrap(),
        serde_json::to_string(&sliced.result()).unwrap()
    );
}

#[test]
fn a_collision_updates_the_planets_and_keeps_the_budget() {
    // Two embryos on crossing orbits: an eccentric one through a circular one.
    // A prograde and a retrograde embryo on the same circle meet head-on after a quarter orbit.
    let mut a = embryo("pro", 1.0, 0.0);
    let mut b = embryo("retro", 1.0, std::f64::consts::PI);
    a.mass = 0.5;
    b.mass = 0.3;
    a.inc = 0.0;
    b.inc = std::f64::consts::PI;
    let mut cfg = config(100.0, vec![a, b]);
    cfg.physics.migration = false;
    cfg.physics.damping = false;
    cfg.nbody.integrator = Integrator::Ias15(Ias15::new(2, ias15::DEFAULT_EPSILON, 0.01));
    let mut run = SystemRun::new(cfg).unwrap();
    run_to_end(&mut run, 1_000_000);
    assert!(!run.collisions().is_empty(), "{:?}", run.result());
    let c = &run.collisions()[0];
    let total: f64 = c.remnant_masses.iter().sum::<f64>() + c.debris;
    assert!(
        (total - (c.m_target + c.m_impactor)).abs() < 1e-9 * total,
        "{c:?}"
    );
    // Survivors are exactly the remnants, with the remnants' masses.
    let survivors: Vec<&PlanetRecord> = run
        .records()
        .iter()
        .filter(|r| r.fate == Fate::Survived)
        .collect();
    assert_eq!(
        survivors.len(),
        c.remnant_masses.len(),
        "{:?}",
        run.result()
    );
    for r in &survivors {
        assert_eq!(r.from_collision, Some(0));
        assert!(c
            .remnant_masses
            .iter()
            .any(|m| (m - r.m_core - r.m_env).abs() < 1e-6 * m));
    }
    let gone = if c.remnant_masses.is_empty() {
        Fate::Destroyed
    } else {
        Fate::Merged
    };
    assert_eq!(
        run.records().iter().filter(|r| r.fate == gone).count(),
        2 - survivors.len()
    );
    // The impact geometry: head-on (same circle, opposite directions), v_imp ≈ 2 v_K > v_esc,
    // γ the mass ratio of the pair at impact.
    let (v, angle, gamma) = (c.v_ratio.unwrap(), c.angle.unwrap(), c.gamma.unwrap());
    assert!(v > 3.0 && v.is_finite(), "{c:?}");
    assert!((0.0..5.0).contains(&angle), "{c:?}");
    assert!((gamma - c.m_impactor / c.m_target).abs() < 1e-9, "{c:?}");
    assert!(gamma > 0.0 && gamma <= 1.0);
    let json = serde_json::to_string(&run.result().collisions[0]).unwrap();
    for key in ["\"v_ratio\":", "\"angle\":", "\"gamma\":"] {
        assert!(json.contains(key), "{key} in {json}");
    }
    assert!(run.budget().relative_error < 1e-10, "{:?}", run.budget());
}

#[test]
fn collisions_off_lets_bodies_pass_through() {
    // Opposite directions on circles 5e-6 AU apart: closer than the sum of the radii
    // (2e-5 AU), so they hit with collisions on and pass with them off.
    let mut a = embryo("pro", 1.0, 0.0);
    let mut b = embryo("retro", 1.000005, std::f64::consts::PI);
    a.inc = 0.0;
    b.inc = std::f64::consts::PI;
    let mut cfg = config(1.0, vec![a, b]);
    cfg.physics = no_disc_physics();
    cfg.physics.collisions = true;
    cfg.nbody.integrator = Integrator::Ias15(Ias15::new(2, ias15::DEFAULT_EPSILON, 0.01));
    let mut run = SystemRun::new(cfg.clone()).unwrap();
    run_to_end(&mut run, 1_000_000);
    assert_eq!(run.collisions().len(), 1, "{:?}", run.result());
    cfg.physics.collisions = false;
    let mut run = SystemRun::new(cfg).unwrap();
    run_to_end(&mut run, 1_000_000);
    assert!(run.collisions().is_empty(), "{:?}", run.result());
    assert!(run.records().iter().all(|r| r.fate == Fate::Survived));
    assert!(run.nbody.sim.bodies.iter().all(|b| b.radius == 0.0));
}

#[test]
fn after_dispersal_only_the_nbody_runs() {
    let mut cfg = config(2e4, vec![embryo("e0", 2.0, 0.0), embryo("e1", 3.0, 2.0)]);
    cfg.disc.mass = 1e-5;
    cfg.disc.wind_sigma_dot = 2.83e-5;
    let mut run = SystemRun::new(cfg).unwrap();
    run_to_end(&mut run, 1_000_000);
    let lifetime = run.result().disc_lifetime.expect("dispersed");
    assert!(lifetime < 2e4);
    assert!(run.skips().after_dispersal > 0);
    assert!(run.budget().relative_error < 1e-10);
}

#[test]
fn a_single_body_without_disc_forces_drifts_on_its_kepler_orbit() {
    let mut cfg = config(1e3, vec![embryo("only", 2.0, 0.0)]);
    cfg.physics.migration = false;
    cfg.physics.damping = false;
    let mut run = SystemRun::new(cfg).unwrap();
    run_to_end(&mut run, 1_000_000);
    assert_eq!(run.skips().single_body, run.steps(), "{:?}", run.result());
    let r = &run.records()[0];
    // a moves only through μ = G(M★ + m) as the embryo grows (Δm/M★ ~ 3e-8).
    assert!((r.a - 2.0).abs() < 1e-6, "{r:?}");
}

#[test]
fn a_single_body_on_a_star_grazing_orbit_is_not_skipped() {
    let mut only = embryo("plunger", 1.0, std::f64::consts::PI);
    only.e = 0.999; // pericentre 1e-3 AU, inside the 0.005 AU star
    let mut cfg = config(100.0, vec![only]);
    cfg.physics = no_disc_physics();
    cfg.physics.collisions = true;
    let mut run = SystemRun::new(cfg).unwrap();
    run_to_end(&mut run, 1_000_000);
    assert_eq!(
        run.records()[0].fate,
        Fate::CollidedWithStar,
        "{:?}",
        run.result()
    );
    assert!(run.budget().relative_error < 1e-10);
    assert!(run.budget().bodies_to_star > 0.0);
}

fn no_disc_physics() -> Physics {
    Physics {
        migration: false,
        damping: false,
        solid_accretion: false,
        gas_accretion: false,
        collisions: false,
    }
}

#[test]
fn parts_switched_off_are_never_built() {
    let mut cfg = config(3e3, three());
    cfg.physics = no_disc_physics();
    let mut run = SystemRun::new(cfg).unwrap();
    run_to_end(&mut run, 1_000_000);
    assert_eq!(
        run.skips().parts_not_built,
        [
            "migration",
            "damping",
            "solid_accretion",
            "gas_accretion",
            "collisions"
        ]
    );
    for (_, p) in &run.planets {
        // No growth step ever ran: the embryo's own step counters are untouched.
        assert_eq!(p.steps, (0, 0));
        assert_eq!(p.m_core, 0.0123 * M_EARTH_G);
        assert!(p.structure.is_none() && p.m_env == 0.0);
    }
    assert!(run.nbody.sim.bodies.iter().all(|b| b.damping.is_none()));
    assert_eq!(run.timing().growth, 0.0);
    assert_eq!(run.timing().migration, 0.0);

    // Only gas accretion off: cores grow, no envelope is ever solved.
    let mut cfg = config(3e3, three());
    cfg.physics.gas_accretion = false;
    cfg.embryos[0].mass = 1.0; // above the 0.1 M_earth envelope switch-on
    let mut run = SystemRun::new(cfg).unwrap();
    run_to_end(&mut run, 1_000_000);
    for (_, p) in &run.planets {
        assert!(p.m_core > 0.0123 * M_EARTH_G);
        assert!(p.structure.is_none() && p.m_env == 0.0, "{p:?}");
    }
    // Only solid accretion off: the planets step, their cores keep their mass.
    let mut cfg = config(3e3, three());
    cfg.physics.solid_accretion = false;
    let mut run = SystemRun::new(cfg).unwrap();
    run_to_end(&mut run, 1_000_000);
    for (_, p) in &run.planets {
        assert!(p.steps.0 > 0);
        assert_eq!(p.m_core, 0.0123 * M_EARTH_G);
        assert_eq!(p.rates.mdot_core, 0.0);
    }
    assert!(run.budget().relative_error < 1e-10);

    // Migration off, damping on: τ_e, τ_i act, τ_a does not.
    let mut cfg = config(100.0, three());
    cfg.physics.migration = false;
    let mut run = SystemRun::new(cfg).unwrap();
    run.advance(1).unwrap();
    for b in &run.nbody.sim.bodies {
        assert!(
            b.damping.tau_a.is_none() && b.damping.tau_e.is_some() && b.damping.tau_i.is_some()
        );
    }
}

#[test]
fn without_t_end_the_run_ends_at_dispersal_plus_continuation() {
    let mut cfg = config(1.0, vec![embryo("e0", 2.0, 0.0), embryo("e1", 3.0, 2.0)]);
    cfg.t_end = None;
    cfg.continuation = 3e3;
    cfg.disc.mass = 1e-5;
    cfg.disc.wind_sigma_dot = 2.83e-5;
    let mut run = SystemRun::new(cfg).unwrap();
    let first = run.advance(1).unwrap();
    assert!(first.t_end.is_finite() && first.t_end > first.t && first.t_end <= T_MAX);
    let mut last = first;
    while !last.done {
        last = run.advance(50).unwrap();
        assert!(last.t_end.is_finite() && last.t_end >= last.t);
    }
    assert_eq!(run.end_reason(), Some("dispersal+continuation"));
    let td = run.t_dispersed.unwrap();
    assert!(td < 2e4 && run.disc_lifetime().unwrap() <= td);
    assert_eq!(run.time(), td + 3e3);
    assert_eq!(last.t_end, run.time());
    assert!(run.skips().after_dispersal > 0);
    // The default continuation stops at dispersal.
    let mut cfg = run.config().clone();
    cfg.continuation = DEFAULT_CONTINUATION;
    let mut run = SystemRun::new(cfg).unwrap();
    run_to_end(&mut run, 1_000_000);
    assert_eq!(Some(run.time()), run.t_dispersed);
    assert_eq!(
        run.result().end_reason.as_deref(),
        Some("dispersal+continuation")
    );
}

#[test]
fn skips_are_counted_and_can_be_switched_off() {
    let cfg = config(2e3, three());
    let mut on = SystemRun::new(cfg.clone()).unwrap();
    run_to_end(&mut on, 1_000_000);
    let s = on.skips();
    // Three embryos ~1 AU apart: every hybrid step spares most of the 3 pair searches.
    assert!(s.far_pairs > on.nbody.sim.steps, "{s:?}");
    assert!(s.enabled && s.far_pairs_missed == 0);
    let mut off_cfg = cfg;
    off_cfg.skips = false;
    let mut off = SystemRun::new(off_cfg).unwrap();
    run_to_end(&mut off, 1_000_000);
    let s = off.skips();
    assert_eq!((s.far_pairs, s.far_pairs_missed, s.enabled), (0, 0, false));
    // The skip changes no result: same bodies, same states, to the bit.
    assert_eq!(
        serde_json::to_string(&on.records()).unwrap(),
        serde_json::to_string(&off.records()).unwrap()
    );

    // One body: Kepler steps with skips, the N-body without.
    let mut cfg = config(1e3, vec![embryo("only", 2.0, 0.0)]);
    cfg.physics.migration = false;
    cfg.physics.damping = false;
    let mut run = SystemRun::new(cfg.clone()).unwrap();
    run_to_end(&mut run, 1_000_000);
    let h = match &cfg.nbody.integrator {
        Integrator::Hybrid(hy) => hy.dt,
        _ => unreachable!(),
    };
    let s = run.skips();
    let saved = s.single_body_steps_saved as f64;
    assert!(
        saved >= 1e3 / h && saved <= 1e3 / h + s.single_body as f64,
        "{s:?}"
    );
    cfg.skips = false;
    let mut run = SystemRun::new(cfg).unwrap();
    run_to_end(&mut run, 1_000_000);
    assert_eq!(run.skips().single_body, 0);
    assert!(run.nbody.sim.steps as f64 >= 1e3 / h);

    // After dispersal without skips the disc stays and nothing counts as skipped.
    let mut cfg = config(2e4, vec![embryo("e0", 2.0, 0.0), embryo("e1", 3.0, 2.0)]);
    cfg.disc.mass = 1e-5;
    cfg.disc.wind_sigma_dot = 2.83e-5;
    cfg.skips = false;
    let mut run = SystemRun::new(cfg).unwrap();
    run_to_end(&mut run, 1_000_000);
    assert!(run.disc_lifetime().is_some() && run.disc.is_some());
    assert_eq!(run.skips().after_dispersal, 0);
    assert!(run.budget().relative_error < 1e-10);
}

#[test]
fn tracks_follow_the_cadence_and_restart_bit_identically() {
    let cfg = config(5e3, three());
    let mut whole = SystemRun::new(cfg.clone()).unwrap();
    run_to_end(&mut whole, 1_000_000);
    let mut sliced = SystemRun::new(cfg).unwrap();
    loop {
        let done = sliced.advance(23).unwrap().done;
        sliced = serde_json::from_str(&serde_json::to_string(&sliced).unwrap()).unwrap();
        if done {
            break;
        }
    }
    let (a, b) = (whole.tracks(), sliced.tracks());
    assert_eq!(
        serde_json::to_string(a).unwrap(),
        serde_json::to_string(b).unwrap()
    );
    assert_eq!(a.planets.len(), 3);
    for p in &a.planets {
        let t: Vec<f64> = p.samples.iter().map(|s| s.t).collect();
        assert_eq!((t[0], *t.last().unwrap()), (0.0, 5e3));
        assert!(t.windows(2).all(|w| w[0] < w[1]), "{t:?}");
        // 100 yr to 5e3 yr at 20 per decade: about 34 marks, one sample per mark at most.
        assert!((30..=40).contains(&t.len()), "{}", t.len());
        assert!(p.samples.last().unwrap().m_core > 0.0123);
    }
    let td: Vec<f64> = a.disc.iter().map(|d| d.t).collect();
    // 0, the marks 1e3·10^(k/5) up to 5e3 (4 of them), and the end.
    assert_eq!(td.len(), 6, "{td:?}");
    assert_eq!((td[0], td[5]), (0.0, 5e3));
    // Wall time never enters the serialised state.
    assert!(whole.timing().total() > 0.0);
    assert!(!serde_json::to_string(&whole).unwrap().contains("timing"));
}

/// A detached giant hit by an embryo at the escape speed keeps its envelope (less what the
/// outcome model strips) and its phase through the collision, and the next steps never hand
/// it back to the disc (G14). On the code before G14 the remnant was made `Solid`, its
/// structure re-solved attached, and the envelope returned to the disc.
#[test]
fn a_detached_giant_keeps_its_envelope_through_a_collision() {
    let m_e = M_EARTH_G;
    let (m_core, m_env) = (10.0 * m_e, 290.0 * m_e);
    let mut giant = embryo("giant", 5.0, 0.0);
    giant.mass = (m_core + m_env) / m_e;
    giant.inc = 0.0;
    let mut small = embryo("small", 5.6, std::f64::consts::PI);
    small.mass = 0.1;
    small.inc = 0.0;
    let mut cfg = config(40.0, vec![giant, small]);
    cfg.nbody.integrator = Integrator::Ias15(Ias15::new(2, ias15::DEFAULT_EPSILON, 0.01));
    let mut run = SystemRun::new(cfg.clone()).unwrap();
    // The giant: a 10 M⊕ core under a detached 290 M⊕ envelope (total mass unchanged, so
    // the budget set at the start still holds).
    let disc = run.disc.as_deref().unwrap();
    let local = disc.local(5.0).unwrap();
    let g = &mut run.planets[0].1;
    g.m_core = m_core;
    g.m_env = m_env;
    g.r_core = crate::planet::core::core_radius(m_core, 0.0, cfg.growth.core_pressure_unit);
    let planet = crate::planet::envelope::Planet {
        core_mass: m_core,
        core_radius: g.r_core,
        star_mass: M_SUN_G,
        a: 5.0 * AU_CM,
    };
    let mdot = 1e-3 * m_e / crate::units::YEAR_S;
    let s = crate::planet::envelope::solve_detached(
        &cfg.growth.envelope,
        &planet,
        &local,
        m_env,
        mdot,
        1e27,
    )
    .expect("a detached 290 M_earth envelope on a 10 M_earth core");
    g.structure = Some(s);
    g.phase = Phase::Detached;
    // The embryo falls radially onto the giant from 0.01 AU and hits at v_esc.
    let detection = cfg.nbody.detection_radius;
    let r_sum = (detection.radius(&run.planets[0].1) + detection.radius(&run.planets[1].1)) / AU_CM;
    let gm = G_AU_MSUN_YR * (m_core + m_env + 0.1 * m_e) / M_SUN_G;
    let d = 0.01;
    let v_esc2 = 2.0 * gm / r_sum;
    let v_rel = (v_esc2 - 2.0 * gm * (1.0 / r_sum - 1.0 / d)).sqrt();
    let bodies = &mut run.nbody.sim.bodies;
    let (gx, gv) = (bodies[0].x, bodies[0].v);
    let u = crate::vec3::scale(gv, 1.0 / crate::vec3::norm(gv));
    bodies[1].x = crate::vec3::add(gx, crate::vec3::scale(u, d));
    bodies[1].v = crate::vec3::sub(gv, crate::vec3::scale(u, v_rel));
    let gas0 = run.disc.as_ref().unwrap().gas_mass();
    // The collision happens within the first formation step (after 0.0025 yr).
    while run.collisions().is_empty() {
        run.advance(1).unwrap();
        assert!(run.time() < 40.0, "no collision: {:?}", run.result());
    }
    let c = run.collisions()[0].clone();
    assert!((c.v_ratio.unwrap() - 1.0).abs() < 0.05, "{c:?}");
    assert_eq!(c.target, "giant");
    let lost = c.envelope_lost * m_e;
    let g = &run.planets.iter().find(|(n, _)| n == "giant").unwrap().1;
    assert_eq!(g.phase, Phase::Detached, "{g:?}");
    assert!(
        g.m_env >= m_env - lost - 1e-9 * m_env,
        "envelope {} M_earth after the collision, {} lost",
        g.m_env / m_e,
        c.envelope_lost
    );
    // The following steps: detached growth at the gas limit, nothing returned.
    let (env1, gas1) = (g.m_env, run.disc.as_ref().unwrap().gas_mass());
    run_to_end(&mut run, 1_000_000);
    let g = &run.planets.iter().find(|(n, _)| n == "giant").unwrap().1;
    assert_eq!(g.phase, Phase::Detached);
    assert!(
        g.m_env >= env1,
        "{} < {} M_earth",
        g.m_env / m_e,
        env1 / m_e
    );
    let gas2 = run.disc.as_ref().unwrap().gas_mass();
    // The disc's gas only falls (accretion, wind, the star): no envelope came back.
    assert!(
        gas1 <= gas0 && gas2 <= gas1,
        "disc gas {gas0:e} -> {gas1:e} -> {gas2:e} M_sun (envelope {:e} M_sun)",
        m_env / M_SUN_G
    );
    assert!(run.budget().relative_error < 1e-10, "{:?}", run.budget());
}

/// The N-body detection radius is (4.4) by default, r_c (m_t/m_c)^{1/3}, not the bare core
/// radius (N14), and the result records the choice.
#[test]
fn nbody_radii_follow_the_detection_radius() {
    let mut em = embryo("e0", 2.0, 0.0);
    em.mass = 1.0;
    let mut run = SystemRun::new(config(200.0, vec![em, embryo("e1", 3.0, 2.0)])).unwrap();
    run_to_end(&mut run, 1_000_000);
    let (_, p) = &run.planets[0];
    assert!(p.m_env > 0.0, "{p:?}");
    for ((_, p), b) in run.planets.iter().zip(&run.nbody.sim.bodies) {
        let r = p.r_core * libm::cbrt(p.m_total() / p.m_core) / AU_CM;
        assert!(
            (b.radius - r).abs() <= 1e-14 * r,
            "{}: radius {} AU, (4.4) gives {r} AU, the core {} AU",
            b.name,
            b.radius,
            p.r_core / AU_CM
        );
    }
    assert_eq!(run.result().detection_radius, DetectionRadius::CoreDensity);
}

/// One planet of fixed mass (M⊕) from `a0` (AU), migrating alone to `t_end` (yr) at `f_mig`:
/// its final a (AU) and the formation steps taken.
fn migrate_alone(mass: f64, a0: f64, t_end: f64, f_mig: f64) -> (f64, u64) {
    let mut em = embryo("p", a0, 0.0);
    em.mass = mass;
    let mut cfg = config(t_end, vec![em]);
    cfg.physics.solid_accretion = false;
    cfg.physics.gas_accretion = false;
    cfg.physics.collisions = false;
    cfg.steps.f_mig = f_mig;
    let mut run = SystemRun::new(cfg).unwrap();
    run_to_end(&mut run, 1_000_000);
    (run.records()[0].a, run.steps())
}

/// Migration limits the formation step (F18). A 10 M⊕ planet of fixed mass from 3 AU in the
/// default disc (on the thermal table its torque takes it outward, to 4.97 AU at 5e4 yr): with
/// the default f_mig its final a is within 1 % of a run with f_mig = 1/1600 (measured 0.03 %
/// at 1/50). Before F18 the step was 1e4 yr with τ_a frozen over it (2.6 % off).
#[test]
fn migration_limits_the_formation_step() {
    let (a, steps) = migrate_alone(10.0, 3.0, 5e4, StepControl::default().f_mig);
    let (a_ref, steps_ref) = migrate_alone(10.0, 3.0, 5e4, 1.0 / 1600.0);
    assert!(
        (a - a_ref).abs() < 1e-2 * a_ref,
        "a = {a} AU in {steps} steps, reference {a_ref} AU in {steps_ref} steps"
    );
}

/// F19: the step's migration update is second order (Heun: the mean of the rates at the
/// start and at the predicted end) and the step is halved while the two stages' Δ ln a differ
/// by more than f_mig². At the default f_mig (1/50) the final a is within 1 % of the
/// f_mig = 1/1600 run for a 20 M⊕ free migrator from 3 AU over 2e4 yr (measured 0.03 %) and
/// for a 10 M⊕ planet from 1 AU next to a zero-torque point (0.974 AU at 5e4 yr, with an
/// outer one near 1.5 AU that coarse steps jump to; measured 0.15 %). Main's update (τ_a of
/// the step's start, sign-only halving) at 1/50: 1.13 % and 60.8 % off (the second also
/// left the disc behind, see `the_disc_keeps_the_run_s_time_without_growth`); with only the
/// disc fixed, 2.1 % and 5.1 %.
#[test]
fn the_migration_update_is_second_order_and_error_controlled() {
    for (mass, a0, t_end) in [(20.0, 3.0, 2e4), (10.0, 1.0, 5e4)] {
        let (a, steps) = migrate_alone(mass, a0, t_end, StepControl::default().f_mig);
        let (a_ref, steps_ref) = migrate_alone(mass, a0, t_end, 1.0 / 1600.0);
        assert!(
            (a - a_ref).abs() < 1e-2 * a_ref,
            "{mass} M_earth from {a0} AU: a = {a} AU in {steps} steps, reference {a_ref} AU in {steps_ref} steps"
        );
    }
}

/// Without growth the disc advances over the whole formation step in its own sub-steps, so
/// its time is the run's (before, one disc sub-step per formation step: after 2e4 yr of a
/// lone migrator's 1e4-yr steps the disc had reached only a fraction of it).
#[test]
fn the_disc_keeps_the_run_s_time_without_growth() {
    let mut em = embryo("p", 3.0, 0.0);
    em.mass = 20.0;
    let mut cfg = config(2e4, vec![em]);
    cfg.physics.solid_accretion = false;
    cfg.physics.gas_accretion = false;
    cfg.steps.f_mig = f64::INFINITY;
    let mut run = SystemRun::new(cfg).unwrap();
    run_to_end(&mut run, 1_000_000);
    let t_disc = run.disc.as_ref().unwrap().time();
    assert!(
        (t_disc - run.time()).abs() < 1e-9 * run.time(),
        "disc at {t_disc} yr, run at {} yr",
        run.time()
    );
}
