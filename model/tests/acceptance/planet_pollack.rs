//! Pollack et al. (1996) case J1: a 5.2 AU embryo in a disc held fixed, Σ_solid =
//! 10 g cm⁻², 100 km planetesimals, no migration. Three phases; crossover mass within
//! 25 % of 16 M⊕ and crossover time within a factor 1.5 of 7.6 Myr.
//!
//! Method differences (decision G13): the J1 nebula (T = 150 K,
//! ρ = 5e-11 g cm⁻³) is approximated by the model disc with T_b = 100 K (its allowed
//! maximum) and a gas mass that gives ρ_mid ≈ 5e-11 at 5.2 AU; no ice step; planetesimal
//! random velocities prescribed at ẽ = 2, ĩ = 1 (Pollack et al. prescribe them, the Fortier
//! model would stir 100 km bodies to ẽ ≈ 10); no ejection (J1 has none); full grain
//! opacity (f_grain = 1).

use model::disc::{Disc, DiscParams};
use model::planet::envelope::Opacity;
use model::planet::growth::{Params, Planet, M_EARTH_G};
use model::planet::track::TrackPoint;

/// The J1 disc: T_b = 100 K, the gas mass for ρ_mid ≈ 5e-11 g cm⁻³ at 5.2 AU, and the
/// dust-to-gas ratio scaled so that Σ_s(5.2 AU) = 10 g cm⁻² (Σ_s is linear in f_D/G).
fn j1_disc() -> Disc {
    let mut p = DiscParams {
        planetesimal_radius: 1e5,
        t_background: 100.0,
        ice_factor_outside: 1.0,
        mass: 0.101,
        ..DiscParams::default()
    };
    let s = Disc::new(p.clone()).unwrap().local(5.2).unwrap().sigma_s;
    p.dust_to_gas *= 10.0 / s;
    Disc::new(p).unwrap()
}

fn j1_params() -> Params {
    let mut p = Params::default();
    p.planetesimal.radius = 1e7;
    p.envelope.opacity = Opacity::BellLin { f_grain: 1.0 };
    p.rel_change = 0.05;
    p.dt_max = 2e4;
    p.fixed_hill_e = Some(2.0);
    p.ejection = false;
    p
}

/// Runs J1 until 300 M⊕ of gas or `t_end` yr; the track, one point per step.
fn run(t_end: f64) -> Vec<TrackPoint> {
    let disc = j1_disc();
    let l = disc.local(5.2).unwrap();
    assert!((l.sigma_s - 10.0).abs() < 1e-9);
    eprintln!(
        "J1 disc at 5.2 AU: T = {:.1} K, rho = {:.3e} g/cm3, Sigma_g = {:.1} g/cm2",
        l.t_mid, l.rho_mid, l.sigma_g
    );
    let params = j1_params();
    let mut planet = Planet::new(&params, &disc, 0.0123 * M_EARTH_G, 5.2, 0.0, 0.0, true).unwrap();
    let mut track = vec![planet.track_point(None)];
    while planet.t < t_end && planet.m_env < 300.0 * M_EARTH_G {
        planet.step(&params, &disc, None, t_end - planet.t).unwrap();
        track.push(planet.track_point(None));
    }
    track
}

#[test]
fn pollack_j1_three_phases_and_crossover() {
    let track = run(2e7);
    let k_cross = track
        .iter()
        .position(|p| p.m_env >= p.m_core)
        .expect("crossover within 20 Myr");
    let cross = &track[k_cross];
    eprintln!(
        "J1 crossover: t = {:.3e} yr (Pollack 7.6e6), M_core = {:.2} M_earth (Pollack ~16)",
        cross.t, cross.m_core
    );
    // Phase 1: solid-dominated accretion up to near isolation.
    let peak = track[..k_cross]
        .iter()
        .map(|p| p.mdot_core)
        .fold(0.0, f64::max);
    let k_peak = track.iter().position(|p| p.mdot_core == peak).unwrap();
    let p1 = &track[k_peak];
    assert!(
        p1.mdot_core > 10.0 * p1.mdot_env,
        "phase 1 solid dominated: {p1:?}"
    );
    // Phase 1 ends near isolation: with ẽ = 2 the zone half-width is 4 r_H, so
    // M_iso = (16π a² Σ_s)^{3/2}/(3 M⋆)^{1/2} ≈ 11.5 M⊕; within 20 % where ṁ_c has
    // fallen to a tenth of its peak.
    let end1 = track[k_peak..]
        .iter()
        .find(|p| p.mdot_core < 0.1 * peak)
        .expect("phase 1 ends");
    let a = 5.2 * model::units::AU_CM;
    let m_iso = (16.0 * std::f64::consts::PI * a * a * 10.0f64).powf(1.5)
        / (3.0 * model::units::M_SUN_G).sqrt()
        / M_EARTH_G;
    eprintln!(
        "J1 end of phase 1: t = {:.3e} yr, core {:.2} M_earth (M_iso {m_iso:.2})",
        end1.t, end1.m_core
    );
    assert!(
        (end1.m_core / m_iso - 1.0).abs() < 0.2,
        "{} vs {m_iso}",
        end1.m_core
    );
    // Phase 2: a slow phase before crossover in which the gas rate exceeds the solid rate
    // and both are far below the phase-1 peak.
    let slow = track[k_peak..k_cross]
        .iter()
        .filter(|p| p.mdot_env > p.mdot_core && p.mdot_env + p.mdot_core < 0.2 * peak)
        .count();
    assert!(slow > 10, "phase 2 present: {slow} points");
    // Phase 3: runaway gas accretion after crossover.
    let max_gas = track[k_cross..]
        .iter()
        .map(|p| p.mdot_env)
        .fold(0.0, f64::max);
    assert!(
        max_gas > 10.0 * cross.mdot_env.max(1e-12),
        "runaway: {max_gas}"
    );
    assert!((cross.m_core / 16.0 - 1.0).abs() < 0.25, "{}", cross.m_core);
    assert!(
        cross.t > 7.6e6 / 1.5 && cross.t < 7.6e6 * 1.5,
        "{}",
        cross.t
    );
}
