//! Envelope unit tests (fast). Critical core mass and robustness grid: model/tests.

use super::*;
use crate::units::{AU_CM, G_CGS, M_EARTH_KG, M_SUN_G, YEAR_S};

const M_E: f64 = M_EARTH_KG * 1000.0;

/// Core of density 5.5 g cm⁻³ (Ikoma et al. 2000's value) at 5.2 AU.
fn planet(m_earth: f64) -> Planet {
    let m = m_earth * M_E;
    Planet {
        core_mass: m,
        core_radius: libm::cbrt(3.0 * m / (4.0 * std::f64::consts::PI * 5.5)),
        star_mass: M_SUN_G,
        a: 5.2 * AU_CM,
    }
}

/// MMSN-like disc at 5.2 AU (Hayashi 1981: Σ = 1700 (a/AU)^-1.5, T = 280 (a/AU)^-0.5).
fn mmsn() -> crate::disc::Local {
    let a: f64 = 5.2;
    prescribed_disc(
        1700.0 * a.powf(-1.5),
        280.0 * a.powf(-0.5),
        a * AU_CM,
        M_SUN_G,
        &IdealGas::default(),
    )
}

fn static_l(p: &Planet, mdot_earth_per_yr: f64) -> f64 {
    G_CGS * p.core_mass * (mdot_earth_per_yr * M_E / YEAR_S) / p.core_radius
}

fn m_crit(opacity: Opacity, mdot_earth_per_yr: f64) -> f64 {
    let params = Params {
        opacity,
        ..Params::default()
    };
    critical_core_mass(
        &params,
        &mmsn(),
        5.5,
        M_SUN_G,
        5.2 * AU_CM,
        mdot_earth_per_yr * M_E / YEAR_S,
        1.0 * M_E,
        300.0 * M_E,
        2e-3,
    )
    .unwrap()
        / M_E
}

/// Ikoma, Nakazawa & Emori (2000): M_crit ∝ ṁ_c^0.25 κ^0.25 for static envelopes at 5.2 AU
/// with L = G m_c ṁ_c / r_c. With one opacity for the whole envelope ṁ_c and κ enter only
/// as κ L, so both exponents are the slope in ṁ_c; the κ runs check that too.
#[test]
fn critical_core_mass_scaling_matches_ikoma_2000() {
    let k1 = Opacity::Constant { kappa: 1.0 };
    let m7 = m_crit(k1, 1e-7);
    let m6 = m_crit(k1, 1e-6);
    let m5 = m_crit(k1, 1e-5);
    let slope_mdot = libm::log(m5 / m7) / libm::log(100.0);
    let mk01 = m_crit(Opacity::Constant { kappa: 0.1 }, 1e-6);
    let mk10 = m_crit(Opacity::Constant { kappa: 10.0 }, 1e-6);
    let slope_kappa = libm::log(mk10 / mk01) / libm::log(100.0);
    eprintln!("M_crit(κ=1) at 1e-7, 1e-6, 1e-5 M_E/yr: {m7:.3} {m6:.3} {m5:.3}; slopes ṁ {slope_mdot:.3} κ {slope_kappa:.3}");
    assert!((slope_mdot - 0.25).abs() < 0.05, "ṁ exponent {slope_mdot}");
    assert!(
        (slope_kappa - 0.25).abs() < 0.05,
        "κ exponent {slope_kappa}"
    );
    // Prefactor: Ikoma et al.'s ≈ 12 M_E at 1e-6 M_E/yr, κ_gr = 1 cm² g⁻¹, where κ_gr is a
    // grain opacity that evaporates and leaves gas opacity deeper in (our GrainGas law).
    let grain = m_crit(
        Opacity::GrainGas {
            kappa_grain: 1.0,
            t_evap: 1500.0,
        },
        1e-6,
    );
    eprintln!("M_crit(GrainGas κ_gr=1, 1e-6) = {grain:.3} M_E");
    assert!((grain / 12.0 - 1.0).abs() < 0.3, "prefactor {grain}");
}

#[test]
fn isothermal_envelope_matches_quadrature() {
    // L = 0 makes every layer radiative with ∇ = 0: an isothermal envelope. With a fixed-μ
    // gas and an envelope far lighter than the core, ρ = ρ_out exp[G m_c/c² (1/r − 1/r_out)]
    // (self-gravity ~1e-9 relative), whose mass we integrate by Simpson's rule.
    let gas = IdealGas::default();
    let params = Params {
        eos: EnvelopeEos::Ideal(gas),
        opacity: Opacity::Constant { kappa: 1.0 },
        rtol: 1e-10,
        ..Params::default()
    };
    let p = planet(0.01);
    let disc = mmsn();
    let s = solve_attached(&params, &p, &disc, 0.0).unwrap();
    assert!(s.t_core == disc.t_mid || (s.t_core / disc.t_mid - 1.0).abs() < 1e-9);
    let c2 = gas.cs2(disc.t_mid);
    let rho_out = gas.rho(disc.p_mid, disc.t_mid);
    let (r_c, r_o) = (p.core_radius, s.outer_radius);
    let k = G_CGS * s.total_mass / c2;
    let n = 200_000;
    let (a, b) = (r_c.ln(), r_o.ln());
    let h = (b - a) / n as f64;
    let f = |x: f64| {
        let r = x.exp();
        4.0 * std::f64::consts::PI * r * r * r * rho_out * (k * (1.0 / r - 1.0 / r_o)).exp()
    };
    let mut sum = f(a) + f(b);
    for i in 1..n {
        sum += f(a + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    let m_ref = sum * h / 3.0;
    let rel = s.envelope_mass / m_ref - 1.0;
    assert!(
        rel.abs() < 1e-6,
        "m_env {} vs {m_ref}: {rel:e}",
        s.envelope_mass
    );
}

#[test]
fn energies_agree_with_shell_sums_and_bound_the_core() {
    let params = Params::default();
    let p = planet(5.0);
    let s = solve_attached(&params, &p, &mmsn(), static_l(&p, 1e-6)).unwrap();
    // The quadratures are the continuum limit of the printed sums (3.14) and (4.5); the
    // trapezoid sums over the integrator's own steps agree to a few 1e-3.
    let e_sum = s.total_energy_shell_sum(&params.eos);
    let b_sum = s.binding_energy_shell_sum();
    let e_env = s.total_energy + 0.6 * G_CGS * p.core_mass * p.core_mass / p.core_radius;
    let e_env_sum = e_sum + 0.6 * G_CGS * p.core_mass * p.core_mass / p.core_radius;
    assert!(
        (e_env_sum / e_env - 1.0).abs() < 5e-3,
        "{e_env_sum} {e_env}"
    );
    assert!(
        (b_sum / s.binding_energy - 1.0).abs() < 5e-3,
        "{b_sum} {}",
        s.binding_energy
    );
    // Bound, and more bound than a point-core estimate at r_out, less than at r_c.
    let m_e = s.envelope_mass;
    assert!(s.binding_energy < -G_CGS * p.core_mass * m_e / s.outer_radius);
    assert!(s.binding_energy > -G_CGS * s.total_mass * m_e / p.core_radius);
    assert!(s.binding_energy_joule() == s.binding_energy * 1e-7);
    // Shells run outward → inward and end on the core.
    let last = s.shells.last().unwrap();
    assert!((last.r / p.core_radius - 1.0).abs() < 1e-12);
    assert!(
        (last.m / p.core_mass - 1.0).abs() < 1e-5,
        "{}",
        last.m / p.core_mass
    );
    assert!(s
        .shells
        .windows(2)
        .all(|w| w[1].r < w[0].r && w[1].p > w[0].p));
}

#[test]
fn detached_envelope_contracts_and_meets_its_boundary() {
    let params = Params::default();
    let p = planet(8.0);
    let disc = mmsn();
    let l = static_l(&p, 1e-6);
    let att = solve_attached(&params, &p, &disc, l).unwrap();
    let m_env = 0.5 * att.envelope_mass;
    let mdot = 1e-5 * M_E / YEAR_S;
    let det = solve_detached(&params, &p, &disc, m_env, mdot, l).unwrap();
    assert_eq!(det.phase, Phase::Detached);
    assert!(det.outer_radius < att.outer_radius);
    assert!(det.p_out > disc.p_mid);
    assert_eq!(det.envelope_mass, m_env);
    let last = det.shells.last().unwrap();
    assert!((last.m / p.core_mass - 1.0).abs() < 1e-5 * m_env / p.core_mass + 1e-9);
    // Too much mass for the radius (3.10): it would not detach.
    let big = solve_detached(&params, &p, &disc, 2.0 * att.envelope_mass, mdot, l);
    assert!(
        matches!(big, Err(EnvelopeError::NoDetachedRadius { .. })),
        "{big:?}"
    );
}

#[test]
fn evolve_gives_the_true_energy_change() {
    let params = Params::default();
    let disc = mmsn();
    let p0 = planet(5.0);
    let s0 = solve_attached(&params, &p0, &disc, static_l(&p0, 1e-6)).unwrap();
    let dt = 1e3 * YEAR_S;
    let p1 = planet(5.0 + 1e-6 * 1e3);
    let step = evolve(&params, &s0, &p1, &disc, dt, None).unwrap();
    let s1 = &step.structure;
    let l_true = -(s1.total_energy - s0.total_energy) / dt;
    assert!(s1.luminosity > 0.0);
    assert!(
        (s1.luminosity / l_true - 1.0).abs() < 1e-3,
        "{} {l_true}",
        s1.luminosity
    );
    // The energy-derived L differs from the static one, so the envelope may shrink or grow.
    let mdot = (s1.envelope_mass - s0.envelope_mass) / dt;
    assert!(step.mdot_env == mdot && mdot.is_finite());
    assert!(step.iterations >= 1 && step.iterations <= 31);
    let l_core = core_luminosity(
        p0.core_mass,
        p0.core_radius,
        p1.core_mass,
        p1.core_radius,
        dt,
    );
    let l_acc = G_CGS * p1.core_mass * (p1.core_mass - p0.core_mass) / dt / p1.core_radius;
    // Constant core density: the contraction term is (3/5)G m²(1/r − 1/r') with r = r' → 0.
    assert!((l_core / l_acc - 1.0).abs() < 1e-9);
    // Restart: the serialised structure gives the identical step.
    let back: Structure = serde_json::from_str(&serde_json::to_string(&s0).unwrap()).unwrap();
    let again = evolve(&params, &back, &p1, &disc, dt, None).unwrap();
    assert_eq!(again, step);
}

#[test]
fn failures_are_typed() {
    let params = Params::default();
    // A 0.01 M_E core in a 2000 K disc: Bondi radius below the core radius.
    let mut p = planet(0.01);
    let hot = prescribed_disc(10.0, 2000.0, 0.1 * AU_CM, M_SUN_G, &IdealGas::default());
    p.a = 0.1 * AU_CM;
    let e = solve_attached(&params, &p, &hot, 1e20).unwrap_err();
    assert!(
        matches!(e, EnvelopeError::CoreAboveOuterRadius { .. }),
        "{e}"
    );
    // Above the critical mass.
    let big = planet(60.0);
    let e = solve_attached(&params, &big, &mmsn(), static_l(&big, 1e-6)).unwrap_err();
    assert!(matches!(e, EnvelopeError::Supercritical { .. }), "{e}");
    // Bad inputs name the field.
    let mut bad = planet(1.0);
    bad.core_radius = f64::NAN;
    let e = solve_attached(&params, &bad, &mmsn(), 1e20).unwrap_err();
    assert!(e.to_string().contains("core_radius"), "{e}");
    let e = solve_attached(&params, &planet(1.0), &mmsn(), -1.0).unwrap_err();
    assert!(e.to_string().contains("luminosity"), "{e}");
}

/// Coarse version of the robustness grid (the full one is `popsynth bench planet`): core
/// mass × Σ × a × T, static L with ṁ_c = 1e-6 M_E/yr. Every case either solves with finite
/// numbers or returns a typed error; only the physical reasons may occur.
#[test]
fn robustness_grid_coarse() {
    let params = Params::default();
    let mut counts = std::collections::BTreeMap::new();
    let mut n = 0;
    for &mc in &[0.01, 0.1, 1.0, 10.0, 100.0] {
        for &sigma in &[1e-4, 1e0, 1e4] {
            for &a_au in &[0.1, 5.0, 50.0] {
                for &t in &[10.0, 150.0, 2000.0] {
                    n += 1;
                    let a = a_au * AU_CM;
                    let disc = prescribed_disc(sigma, t, a, M_SUN_G, &IdealGas::default());
                    let mut p = planet(mc);
                    p.a = a;
                    let reason = match solve_attached(&params, &p, &disc, static_l(&p, 1e-6)) {
                        Ok(s) => {
                            for v in [
                                s.envelope_mass,
                                s.outer_radius,
                                s.total_energy,
                                s.binding_energy,
                                s.p_core,
                                s.t_core,
                                s.xi,
                            ] {
                                assert!(
                                    v.is_finite(),
                                    "non-finite for {mc} {sigma} {a_au} {t}: {s:?}"
                                );
                            }
                            assert!(s.envelope_mass > 0.0);
                            "ok"
                        }
                        Err(e) => e.reason(),
                    };
                    *counts.entry(reason).or_insert(0) += 1;
                }
            }
        }
    }
    eprintln!("{n} cases: {counts:?}");
    for k in counts.keys() {
        assert!(
            ["ok", "supercritical", "core_above_outer_radius"].contains(k),
            "unexpected failure reason {k}: {counts:?}"
        );
    }
    assert!(counts["ok"] > n / 2);
}
