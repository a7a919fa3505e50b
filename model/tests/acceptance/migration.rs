//! Migration and damping acceptance tests (issue 6, [E17 §3.3]).

use model::disc::Local;
use model::migration::{
    gap::GapCoefficient, timescales, torque, type1_details, type1_torque, CoolingModel,
    DampingModel, Input, Params, Regime, TorqueModel,
};
use model::units::{AU_CM, G_CGS, K_B_CGS, M_EARTH_MSUN, M_H_CGS, M_SUN_G, YEAR_S};
use std::f64::consts::PI;

/// An α disc at `a` AU around 1 M_sun: Σ (g cm⁻²), h = H/r, α_vis, Σ ∝ r^−alpha,
/// T ∝ r^−beta, μ = 2.34.
fn local(a: f64, sigma: f64, h: f64, alpha_vis: f64, alpha: f64, beta: f64) -> Local {
    let r = a * AU_CM;
    let omega = (G_CGS * M_SUN_G / (r * r * r)).sqrt();
    let hh = h * r;
    let c_s = hh * omega;
    let t = c_s * c_s * 2.34 * M_H_CGS / K_B_CGS;
    let rho = sigma / ((2.0 * PI).sqrt() * hh);
    Local {
        sigma_g: sigma,
        t_mid: t,
        p_mid: rho * c_s * c_s,
        rho_mid: rho,
        h: hh,
        c_s,
        nu: alpha_vis * c_s * hh,
        dlnp_dlnr: -alpha - 0.5 * beta - 1.5,
        dlnsigma_dlnr: -alpha,
        dlnt_dlnr: -beta,
        sigma_s: 0.0,
        e_p: 0.0,
        i_p: 0.0,
    }
}

fn input(m_earth: f64, a: f64, local: Local) -> Input {
    Input {
        m_planet: m_earth * M_EARTH_MSUN,
        m_star: 1.0,
        a,
        e: 0.0,
        i: 0.0,
        local,
    }
}

fn ttw02_input() -> Input {
    input(1.0, 1.0, local(1.0, 1700.0, 0.033, 1e-3, 1.5, 0.5))
}

/// Tanaka, Takeuchi & Ward (2002): τ_a = 6.93e4 yr for the MMSN-like case
/// (decision M8), through the same Γ₀ / τ_mig,0 path as the Paardekooper torques.
#[test]
fn tanaka_takeuchi_ward_2002_rate() {
    let p = Params {
        torque: TorqueModel::Tanaka2002,
        ..Params::default()
    };
    let t = timescales(&ttw02_input(), &p).unwrap();
    assert_eq!(t.regime, Regime::TypeI);
    assert!((t.tau_a / 6.93e4 - 1.0).abs() < 0.01, "tau_a = {}", t.tau_a);
    // Its τ form: τ_a = 2|τ_mig,0|/(2.7 + 1.1α), written out independently here.
    let q = M_EARTH_MSUN;
    let r = AU_CM;
    let omega = (G_CGS * M_SUN_G / (r * r * r)).sqrt();
    let tau0 = 0.5 * 0.033f64.powi(2) / q * M_SUN_G / (1700.0 * r * r) / omega / YEAR_S;
    let tau_form = 2.0 * tau0 / (2.7 + 1.1 * 1.5);
    assert!(
        (t.tau_a / tau_form - 1.0).abs() < 1e-3,
        "{} vs {tau_form}",
        t.tau_a
    );
    assert!((t.torque - torque::tanaka2002(1.5)).abs() < 1e-15);
}

/// The Paardekooper isothermal limit uses the same τ_mig,0: τ_a scales exactly as the
/// inverse torque, Γ_iso/Γ₀ = −0.85 − α − 0.9β, against the TTW02 one.
#[test]
fn paardekooper_isothermal_limit_against_tanaka() {
    let ttw = Params {
        torque: TorqueModel::Tanaka2002,
        ..Params::default()
    };
    // Fast thermal diffusion (low density) and large ν (no saturation) give the
    // unsaturated isothermal torque.
    let thesis = Params {
        cooling: CoolingModel::Diffusion,
        ..Params::default()
    };
    let (alpha, beta) = (1.5, 0.5);
    let inp = input(1.0, 1.0, local(1.0, 1e-2, 0.033, 0.3, alpha, beta));
    let g = type1_torque(&inp, &thesis).unwrap();
    let iso = -0.85 - alpha - 0.9 * beta;
    assert!((g / iso - 1.0).abs() < 1e-3, "Γ/Γ₀ = {g}, isothermal {iso}");
    let a = timescales(&inp, &thesis).unwrap().tau_a;
    let b = timescales(&inp, &ttw).unwrap().tau_a;
    let expect = torque::tanaka2002(alpha) / g;
    assert!((a / b / expect - 1.0).abs() < 1e-12);
}

/// Unsaturated → saturated and isothermal → adiabatic: monotone, continuous, reaching
/// the analytic limits, as the time-scale ratios move.
#[test]
fn thesis_torque_limits_are_reached_smoothly() {
    for (alpha, beta) in [(1.5, 1.0), (0.5, 1.0), (1.0, 0.5)] {
        let g = 1.4;
        let iso = torque::isothermal(alpha, beta);
        let adi = torque::adiabatic(alpha, beta, g);
        // s₁ from 1e-4 to 1e4 in steps of 0.01 dex, unsaturated (s₂ ≤ 1).
        let mut prev = torque::thesis(alpha, beta, g, 1e-4, 0.5).total;
        assert!((prev - iso).abs() < 1e-14 * iso.abs().max(1.0));
        let sign = (adi - iso).signum();
        for k in 1..=800 {
            let s1 = libm::pow(10.0, -4.0 + k as f64 * 0.01);
            let x = torque::thesis(alpha, beta, g, s1, 0.5).total;
            let step = (x - prev) * sign;
            // Monotone, and no step above 2 % of the full swing (max slope of z in log
            // s₁ is ln10 ≈ 2.3 per dex, so 0.01 dex moves ≤ 2.3 %).
            assert!(
                step >= -1e-15 && step <= 0.024 * (adi - iso).abs(),
                "s1 {s1}: {step}"
            );
            prev = x;
        }
        assert!(
            (prev - adi).abs() < 1e-14 * adi.abs().max(1.0),
            "{prev} vs {adi}"
        );

        // Saturation: s₂ from 1e-2 to 1e8 at an intermediate s₁.
        let s1 = 0.7;
        let t = torque::thesis(alpha, beta, g, s1, 1.0);
        let (unsat, lind) = (t.unsaturated, t.lindblad);
        let mut prev = unsat;
        for k in 0..=1000 {
            let s2 = libm::pow(10.0, -2.0 + k as f64 * 0.01);
            let x = torque::thesis(alpha, beta, g, s1, s2).total;
            if s2 <= 1.0 {
                assert_eq!(x, unsat, "no saturation below s₂ = 1");
            }
            let step = (x - prev) * (lind - unsat).signum();
            assert!(
                step >= -1e-15 && step <= 0.03 * (lind - unsat).abs(),
                "s2 {s2}"
            );
            prev = x;
        }
        assert!(
            (prev - lind).abs() < 1e-7 * lind.abs(),
            "{prev} vs Γ_L {lind}"
        );
        // Continuity across the switch at s₂ = 1.
        let above = torque::thesis(alpha, beta, g, s1, 1.0 + 1e-9).total;
        assert!((above - unsat).abs() < 1e-8);
    }
}

/// The same limits through the physical path: sweeping α_vis moves s₂ = τ_visc/τ_lib
/// (∝ 1/ν) only; the thesis torque goes from Γ_L (ν → 0) to Γ_unsat (large ν)
/// monotonically, PBK11 continuously.
#[test]
fn viscosity_sweep_desaturates_monotonically() {
    for model in [TorqueModel::Thesis, TorqueModel::Pbk11] {
        let p = Params {
            torque: model,
            ..Params::default()
        };
        let mut vals = Vec::new();
        for k in 0..=120 {
            let av = libm::pow(10.0, -8.0 + k as f64 * 0.05);
            let inp = input(5.0, 5.2, local(5.2, 100.0, 0.05, av, 1.0, 0.5));
            vals.push(type1_torque(&inp, &p).unwrap());
        }
        let (first, last) = (vals[0], vals[vals.len() - 1]);
        let swing = (last - first).abs();
        assert!(
            swing > 0.1,
            "{model:?}: torque should change: {first} → {last}"
        );
        let sign = (last - first).signum();
        let range = vals.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
            - vals.iter().cloned().fold(f64::INFINITY, f64::min);
        for w in vals.windows(2) {
            if model == TorqueModel::Pbk11 {
                // PBK11's horseshoe drag peaks at p_ν ~ 1 and gives way to the weaker linear
                // corotation torque at large ν: continuous, but not monotone.
                assert!((w[1] - w[0]).abs() <= 0.1 * range, "{model:?}: {w:?}");
                continue;
            }
            let step = (w[1] - w[0]) * sign;
            // (3.30) has Γ − Γ_L ∝ ν above s₂ = 1, so one 0.05-dex step can move at most
            // 1 − 10^−0.05 ≈ 10.9 % of the swing.
            assert!(step >= -1e-12 && step <= 0.115 * swing, "{model:?}: {w:?}");
        }
    }
    // ν → 0 fully saturates: only the Lindblad torque is left.
    let inp = input(5.0, 5.2, local(5.2, 100.0, 0.05, 0.0, 1.0, 0.5));
    let g = type1_torque(&inp, &Params::default()).unwrap();
    let z = {
        // The blend weight of this site, recomputed from the two torques.
        let li = torque::lindblad(1.0, 0.5, 1.0);
        let la = torque::lindblad(1.0, 0.5, 1.4);
        (g - la) / (li - la)
    };
    assert!(
        (-1e-9..=1.0 + 1e-9).contains(&z),
        "saturated torque {g} not a Lindblad blend"
    );
}

/// Isothermal → adiabatic through the physical path: at fixed T, h and large ν (no
/// saturation) raising Σ raises ρ and κ, slows thermal diffusion (χ ∝ 1/(κρ²)) and moves
/// s₁ = τ_cool/τ_uturn up; the torque goes from Γ_isoth to Γ_adia monotonically.
#[test]
fn density_sweep_moves_from_isothermal_to_adiabatic() {
    let (alpha, beta, g) = (0.5, 1.0, 1.4);
    let iso = torque::isothermal(alpha, beta);
    let adi = torque::adiabatic(alpha, beta, g);
    let p = Params::default();
    let vals: Vec<f64> = (0..=1400)
        .map(|k| {
            let sigma = libm::pow(10.0, -5.0 + k as f64 * 0.01);
            let inp = input(1.0, 5.2, local(5.2, sigma, 0.05, 0.5, alpha, beta));
            type1_torque(&inp, &p).unwrap()
        })
        .collect();
    let swing = adi - iso;
    assert!(
        (vals[0] - iso).abs() < 1e-3 * swing.abs(),
        "{} vs {iso}",
        vals[0]
    );
    let last = vals[vals.len() - 1];
    assert!((last - adi).abs() < 1e-3 * swing.abs(), "{last} vs {adi}");
    for w in vals.windows(2) {
        let step = (w[1] - w[0]) * swing.signum();
        // Here κ does not depend on ρ (ice grains), so s₁⁴ ∝ Σ⁸ grows by 10^0.08 per
        // 0.01 dex and z = 1/(1 + s₁⁴) moves by at most (√1.2 − 1)/(√1.2 + 1) ≈ 4.6 %.
        assert!(step >= -1e-12 && step <= 0.05 * swing.abs(), "{w:?}");
    }
}

/// Outward migration in an adiabatic, steep-temperature disc: τ_a < 0.
#[test]
fn adiabatic_corotation_torque_can_push_outward() {
    // Massive, optically thick inner disc: slow cooling, strong viscosity (unsaturated).
    let inp = input(5.0, 3.0, local(3.0, 3000.0, 0.05, 1e-2, 0.5, 1.0));
    let t = timescales(&inp, &Params::default()).unwrap();
    assert_eq!(t.regime, Regime::TypeI);
    assert!(t.torque > 0.0 && t.tau_a < 0.0, "{t:?}");
    assert!(t.tau_e > 0.0 && t.tau_i > 0.0);
}

/// P(q) = c h q^−⅓ + 50 α h²/q = 1 solved by bisection in log q.
fn crida_q(c: f64, h: f64, alpha_vis: f64) -> f64 {
    let p = |q: f64| c * h / q.cbrt() + 50.0 * alpha_vis * h * h / q;
    let (mut lo, mut hi) = (1e-12f64, 1.0f64);
    for _ in 0..200 {
        let mid = (lo * hi).sqrt();
        if p(mid) > 1.0 {
            lo = mid
        } else {
            hi = mid
        }
    }
    (lo * hi).sqrt()
}

#[test]
fn gap_criterion_switches_at_crida() {
    let crida = 0.75 * 3f64.cbrt();
    assert!((crida - 1.0817).abs() < 1e-4);
    for (h, av) in [(0.05, 2e-3), (0.03, 1e-4), (0.08, 1e-2), (0.04, 0.0)] {
        for (coef, c) in [
            (GapCoefficient::Crida2006, crida),
            (GapCoefficient::ThesisPrinted, 1.0),
        ] {
            let p = Params {
                gap: coef,
                ..Params::default()
            };
            let qs = crida_q(c, h, av);
            let at = |q: f64| {
                let mut inp = input(1.0, 5.2, local(5.2, 50.0, h, av, 1.0, 0.5));
                inp.m_planet = q;
                timescales(&inp, &p).unwrap()
            };
            let below = at(qs * (1.0 - 1e-6));
            let above = at(qs * (1.0 + 1e-6));
            assert_eq!(below.regime, Regime::TypeI, "h {h} α {av} {coef:?}");
            assert_eq!(above.regime, Regime::TypeII, "h {h} α {av} {coef:?}");
            assert!((below.gap_parameter - 1.0).abs() < 1e-5);
        }
        // The 1.08 factor raises the gap-opening mass.
        assert!(crida_q(crida, h, av) > crida_q(1.0, h, av) * 1.05);
    }
}

/// Type II: (3.36), the planet-dominated slow-down (3.37) and damping (3.42).
#[test]
fn type2_follows_the_viscous_inflow() {
    let (a, h, av) = (5.2, 0.05, 2e-3);
    let l = local(a, 100.0, h, av, 1.0, 0.5);
    let r = a * AU_CM;
    let tau_visc = 2.0 * r * r / (3.0 * l.nu) / YEAR_S;
    let disc_mass = 2.0 * PI * r * r * 100.0 / M_SUN_G; // M_sun
    for m in [300.0, 1000.0, 3000.0, 1e4] {
        let t = timescales(&input(m, a, l), &Params::default()).unwrap();
        assert_eq!(t.regime, Regime::TypeII, "{m} M_E");
        let mp = m * M_EARTH_MSUN;
        let expect = tau_visc / (disc_mass / mp).min(1.0);
        assert!(
            (t.tau_a / expect - 1.0).abs() < 1e-12,
            "{m}: {} vs {expect}",
            t.tau_a
        );
        assert_eq!(t.tau_e, t.tau_a / 10.0);
        assert_eq!(t.tau_i, t.tau_a / 10.0);
        assert_eq!(t.damping().tau_a, Some(t.tau_a));
    }
    // Damping in type II ignores the type I option (CN08 never applies there).
    let fn07 = Params {
        damping: DampingModel::FoggNelson2007,
        ..Params::default()
    };
    let a1 = timescales(&input(1000.0, a, l), &fn07).unwrap();
    let a2 = timescales(&input(1000.0, a, l), &Params::default()).unwrap();
    assert_eq!(a1, a2);
}

/// Cresswell & Nelson: e, i → 0 gives Tanaka & Ward (2004) t_wave/0.780 and t_wave/0.544;
/// Fogg & Nelson is Q_e times shorter there.
#[test]
fn damping_limits() {
    let (a, sigma, h) = (1.0, 1700.0, 0.033);
    let base = input(1.0, a, local(a, sigma, h, 1e-3, 1.5, 0.5));
    let r = a * AU_CM;
    let omega = (G_CGS * M_SUN_G / (r * r * r)).sqrt();
    let t_wave = (1.0 / M_EARTH_MSUN) * (M_SUN_G / (sigma * r * r)) * h.powi(4) / omega / YEAR_S;
    let t0 = timescales(&base, &Params::default()).unwrap();
    assert!((t0.tau_e / (t_wave / 0.780) - 1.0).abs() < 1e-12);
    assert!((t0.tau_i / (t_wave / 0.544) - 1.0).abs() < 1e-12);
    // Small e, i approach the limit quadratically.
    let mut prev = f64::INFINITY;
    for k in 1..=6 {
        let x = libm::pow(10.0, -(k as f64)) * h;
        let mut inp = base;
        inp.e = x;
        inp.i = x;
        let t = timescales(&inp, &Params::default()).unwrap();
        let dev = (t.tau_e / t0.tau_e - 1.0)
            .abs()
            .max((t.tau_i / t0.tau_i - 1.0).abs());
        assert!(
            dev <= 0.31 * (x / h).powi(2) + 1e-15 && dev < prev.max(1e-15) + 1e-15,
            "{k}"
        );
        prev = dev;
    }
    // At ẽ = 1 the fit is 1 − 0.14 + 0.06 = 0.92 of the limit.
    let mut inp = base;
    inp.e = h;
    let t = timescales(&inp, &Params::default()).unwrap();
    assert!((t.tau_e / t0.tau_e - 0.92).abs() < 1e-12);
    // FN07 / CN08 → Q_e at small e.
    let fn07 = Params {
        damping: DampingModel::FoggNelson2007,
        ..Params::default()
    };
    let f = timescales(&base, &fn07).unwrap();
    assert!((f.tau_e / t0.tau_e - 0.1).abs() < 1e-12);
    assert_eq!(f.tau_e, f.tau_i);
    // Damping is O(h²) faster than migration.
    assert!(t0.tau_e < 10.0 * h * h * t0.tau_a.abs());
}

/// Σ → 0: every time scale grows without bound and none is ever NaN.
#[test]
fn no_gas_means_no_migration() {
    for model in [
        TorqueModel::Thesis,
        TorqueModel::Pbk11,
        TorqueModel::Tanaka2002,
    ] {
        for cooling in [CoolingModel::Radiative, CoolingModel::Diffusion] {
            let p = Params {
                torque: model,
                cooling,
                ..Params::default()
            };
            let mut prev = 0.0;
            for sigma in [1e3, 1.0, 1e-3, 1e-30, 1e-100, 1e-300, 1e-310, 0.0] {
                for m in [0.1, 10.0, 1000.0] {
                    let t = timescales(&input(m, 5.2, local(5.2, sigma, 0.05, 2e-3, 1.0, 0.5)), &p)
                        .unwrap();
                    for x in [t.tau_a, t.tau_e, t.tau_i, t.torque, t.gap_parameter] {
                        assert!(!x.is_nan(), "{model:?} Σ {sigma} m {m}: {t:?}");
                    }
                    if sigma == 0.0 {
                        assert!(t.tau_a.is_infinite() && t.tau_e.is_infinite());
                        assert!(t.damping().is_none());
                    }
                    if m == 10.0 {
                        assert!(t.tau_e.abs() >= prev, "Σ {sigma}");
                        prev = t.tau_e.abs();
                    }
                }
            }
        }
    }
}

#[test]
fn bad_input_names_the_field() {
    let mut inp = ttw02_input();
    inp.e = 1.2;
    let err = timescales(&inp, &Params::default()).unwrap_err();
    assert_eq!(err.field, "planet.e");
    assert!(err.to_string().contains("1.2") && err.to_string().contains("[0, 1)"));
    let mut inp = ttw02_input();
    inp.local.sigma_g = f64::NAN;
    assert_eq!(
        timescales(&inp, &Params::default()).unwrap_err().field,
        "disc.sigma_g"
    );
    let p = Params {
        gamma: 1.0,
        ..Params::default()
    };
    assert_eq!(
        timescales(&ttw02_input(), &p).unwrap_err().field,
        "migration.gamma"
    );
}

#[test]
fn params_round_trip_through_toml() {
    let p = Params {
        torque: TorqueModel::Pbk11,
        damping: DampingModel::FoggNelson2007,
        gap: GapCoefficient::ThesisPrinted,
        ..Params::default()
    };
    let s = toml::to_string(&p).unwrap();
    assert_eq!(toml::from_str::<Params>(&s).unwrap(), p);
    let partial: Params = toml::from_str("damping = \"fogg_nelson_2007\"").unwrap();
    assert_eq!(partial.damping, DampingModel::FoggNelson2007);
    assert!(toml::from_str::<Params>("gama = 1.4").is_err());
}

/// The thesis saturation switch and PBK11 share one physical ratio:
/// s₂ = τ_visc/τ_lib = (27/16) p_ν² γ_eff^(3/4) (decision M5; the γ_eff factor from
/// PBK11's narrower horseshoe x_s ∝ γ_eff^(−1/4)).
#[test]
fn saturation_ratio_matches_pbk11_p_nu() {
    for (m, a, sigma) in [(0.5, 1.0, 1000.0), (5.0, 5.2, 200.0), (30.0, 10.0, 20.0)] {
        let inp = input(m, a, local(a, sigma, 0.05, 2e-3, 1.0, 0.5));
        let d = type1_details(&inp, &Params::default()).unwrap();
        let expect = 27.0 / 16.0 * d.p_nu * d.p_nu * d.gamma_eff.powf(0.75);
        assert!((d.s2 / expect - 1.0).abs() < 1e-12, "{d:?}");
        assert!((1.0..=1.4).contains(&d.gamma_eff));
        assert_eq!(d.z, torque::isothermal_weight(d.s1));
        // x_s = 1.1 a √(q/h).
        let xs = 1.1 * a * (m * M_EARTH_MSUN / 0.05).sqrt();
        assert!((d.x_s / xs - 1.0).abs() < 1e-12);
    }
}
