//! Identities of the printed formulas (decisions M3, M7).

use super::damping;
use super::horseshoe::gamma_eff;
use super::torque::*;

const SLOPES: [(f64, f64); 5] = [(0.0, 0.0), (1.5, 1.0), (0.5, 0.5), (-0.5, 2.0), (2.0, -0.3)];

#[test]
fn printed_torques_simplify_to_the_paardekooper_totals() {
    for gamma in [1.1, 1.4, 5.0 / 3.0] {
        for (a, b) in SLOPES {
            let iso = -0.85 - a - 0.9 * b;
            assert!((isothermal(a, b) - iso).abs() < 1e-14, "iso {a} {b}");
            let xi = b - (gamma - 1.0) * a;
            let ad = (-0.85 - a - 1.7 * b + 7.9 * xi / gamma) / gamma;
            assert!((adiabatic(a, b, gamma) - ad).abs() < 1e-14, "adia {a} {b}");
        }
    }
}

#[test]
fn blend_and_saturation_limits() {
    let (a, b, g) = (1.5, 1.0, 1.4);
    assert_eq!(isothermal_weight(0.0), 1.0);
    assert_eq!(isothermal_weight(f64::INFINITY), 0.0);
    assert!((isothermal_weight(1.0) - 0.5).abs() < 1e-15);
    // (3.30) is the identity at s₂ = 1 and leaves Γ_L at s₂ = ∞.
    for s1 in [0.0, 0.3, 1.0, 3.0, f64::INFINITY] {
        let at1 = thesis(a, b, g, s1, 1.0);
        assert_eq!(at1.total, at1.unsaturated);
        let sat = thesis(a, b, g, s1, f64::INFINITY);
        assert_eq!(sat.total, sat.lindblad);
    }
    // Isothermal limit keeps the isothermal Lindblad torque, adiabatic the adiabatic one.
    assert_eq!(
        thesis(a, b, g, 0.0, f64::INFINITY).total,
        lindblad(a, b, 1.0)
    );
    assert_eq!(
        thesis(a, b, g, f64::INFINITY, f64::INFINITY).total,
        lindblad(a, b, g)
    );
}

#[test]
fn pbk11_functions_are_continuous_and_have_their_limits() {
    for k in [8.0f64, 28.0] {
        let pc = (k / (45.0 * std::f64::consts::PI)).sqrt();
        let f = if k == 8.0 { pbk_g } else { pbk_k };
        let (lo, hi) = (f(pc * (1.0 - 1e-12)), f(pc * (1.0 + 1e-12)));
        assert!(
            (lo - 0.64).abs() < 1e-10 && (hi - 0.64).abs() < 1e-10,
            "{lo} {hi}"
        );
    }
    for g in [1.1, 1.4, 5.0 / 3.0] {
        assert_eq!(gamma_eff(g, 0.0), g);
        assert!((gamma_eff(g, 1e-9) / g - 1.0).abs() < 1e-8);
        assert!((gamma_eff(g, 1e9) - 1.0).abs() < 1e-8);
        // Monotone in between.
        let mut prev = g;
        for k in -60..=60 {
            let ge = gamma_eff(g, libm::pow(10.0, k as f64 / 10.0));
            assert!(ge <= prev + 1e-14 && ge >= 1.0 - 1e-14, "γ_eff({k}) = {ge}");
            prev = ge;
        }
    }
    let (a, b, g) = (0.5, 1.0, 1.4);
    let xi = b - (g - 1.0) * a;
    // p → 0: Lindblad plus linear corotation torque; p → ∞: Lindblad only.
    let lin = (-2.5 - 1.7 * b + 0.1 * a + 0.7 * (1.5 - a) + (2.2 - 1.4 / g) * xi) / g;
    assert!((pbk11(a, b, g, g, 1e-12, 1e-12) - lin).abs() < 1e-10);
    let l = (-2.5 - 1.7 * b + 0.1 * a) / g;
    assert!((pbk11(a, b, g, g, 1e9, 1e9) - l).abs() < 1e-9);
}

#[test]
fn damping_identities() {
    // (3.38)–(3.39) against τ_mig,0 = −½ (h²/q)(M⋆/(Σa²))/Ω, with q = 3e-6, Σa²/M⋆ = 2e-4.
    let (q, d, h, w) = (3e-6, 2e-4, 0.05, 0.159);
    let tau0 = -0.5 * h * h / (q * d) * w;
    let tw = damping::t_wave(q, d, h, w);
    assert!((tw / (-2.0 * h * h * tau0) - 1.0).abs() < 1e-14);
    let e = 0.02;
    let fn07 = damping::fogg_nelson(tw, e, h, 0.1);
    let rhs = -0.1 / 0.39 * (h * h + 0.25 * e * e * e / h) * tau0;
    assert!((fn07 / rhs - 1.0).abs() < 1e-13);
    // CN08 cubic fits are positive for all scaled e, i.
    for k in 0..400 {
        for j in 0..400 {
            let (te, ti) =
                damping::cresswell_nelson(1.0, k as f64 * 0.01 * h, j as f64 * 0.01 * h, h);
            assert!(te > 0.88 / 0.78 && ti > 0.88 / 0.544, "{k} {j}");
        }
    }
}
