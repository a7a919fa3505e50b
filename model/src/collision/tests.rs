//! Unit tests: identities and limits of the [E17 §5.5] equations, regime-boundary continuity (jumps documented),
//! the equal-mass head-on closed form, placement, errors and serde names.

use super::scaling::*;
use super::*;
use crate::units::{M_EARTH_KG, M_EARTH_MSUN};
use crate::vec3::{add, cross, dot, norm, scale, sub};
use std::f64::consts::PI;

const RHO_ROCK: f64 = 3000.0; // kg m⁻³, a representative bulk density for tests.

fn radius_si(m: f64, rho: f64) -> f64 {
    libm::cbrt(3.0 * m / (4.0 * PI * rho))
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
}

/// A pair in SI at exact contact with impact speed `v_over_vesc` × v_esc and parameter `b`,
/// centre of mass at rest at the origin.
fn pair_si(m_t_earth: f64, gamma: f64, v_over_vesc: f64, b: f64) -> (Body, Body) {
    let mt = m_t_earth * M_EARTH_KG;
    let mi = gamma * mt;
    let (rt, ri) = (radius_si(mt, RHO_ROCK), radius_si(mi, RHO_ROCK));
    let mu = units::G_SI * (mt + mi);
    let r_coll = rt + ri;
    let v_esc = (2.0 * mu / r_coll).sqrt();
    let relst = setup_relative(mu, r_coll, v_over_vesc * v_esc, b, r_coll).unwrap();
    setup_pair((mt, rt), (mi, ri), relst, [0.0; 3], [0.0; 3])
}

fn resolver(model: CollisionModel) -> Resolver {
    Resolver::new(model, Units::Si)
}

// ---- §4.9 identities -------------------------------------------------------------------

#[test]
fn mu_bar_one_third_makes_exponents_one_and_three_halves() {
    for &g in &[1e-3, 0.1, 0.5, 1.0] {
        let expect = (g + 1.0) * (g + 1.0) / (4.0 * g);
        assert!(rel(gamma_factor(g, 1.0 / 3.0), expect) < 1e-14);
    }
    for &x in &[1e-3, 0.2, 0.9] {
        assert!(rel(inverse_angle_factor(1.0, x, 1.0 / 3.0), x * x.sqrt()) < 1e-14);
    }
    // The default μ̄ = 0.36 (D2) is not the thesis value.
    assert!(rel(gamma_factor(0.5, 0.36), 1.125) > 1e-3);
}

#[test]
fn universal_law_identities() {
    let s = 0.5;
    for &g in &[1e-3, 0.1, 0.3, 1.0] {
        let m_frac_tar = 1.0 / (1.0 + g);
        let q_e = q_erosion(1.0, g, s);
        assert!(rel(q_e, 2.0 * g / (g + 1.0)) < 1e-15, "eq. 5.22");
        assert!(rel(q_at_lr_fraction(m_frac_tar, s), q_e) < 1e-12);
        assert!(rel(universal_lr_fraction(q_e, s), m_frac_tar) < 1e-13);
    }
    assert!(rel(q_at_lr_fraction(0.1, s), 1.8) < 1e-15);
    assert!(rel(universal_lr_fraction(1.8, s), 0.1) < 1e-14);
    assert_eq!(universal_lr_fraction(0.0, s), 1.0);
    assert_eq!(universal_lr_fraction(1.0, s), 0.5);
    // Super-catastrophic law is continuous with the universal law at 1.8 (LS12 eq. 44).
    assert!(rel(supercat_lr_fraction(1.8, 1.8, 0.1, -1.5), 0.1) < 1e-15);
    assert!(supercat_lr_fraction(3.6, 1.8, 0.1, -1.5) < 0.1 / 2.8);
}

#[test]
fn interacting_fraction_limits() {
    let (rt, ri) = (2.0, 1.0);
    let rc = rt + ri;
    // l = 2 r_imp ⇔ b = (r_t − r_i)/(r_t + r_i): both branches give 1 ([E17 (5.16)] continuity).
    let b16 = (rt - ri) / (rt + ri);
    assert_eq!(interacting_fraction(rc, ri, b16), 1.0);
    let just_above = interacting_fraction(rc, ri, b16 + 1e-9);
    assert!((1.0 - just_above).abs() < 1e-8, "{just_above}");
    assert_eq!(interacting_fraction(rc, ri, 0.0), 1.0);
    assert_eq!(interacting_fraction(rc, ri, 1.0), 0.0);
    // Monotone in b.
    let mut last = 1.0;
    for k in 0..=100 {
        let a = interacting_fraction(rc, ri, k as f64 / 100.0);
        assert!(a <= last + 1e-15);
        last = a;
    }
    // m′_r = 0 at b = 1: the inverse oblique factor is 0, so Q_R/Q*′ = 0 (no infinity).
    assert_eq!(inverse_angle_factor(1.0, 0.0, 0.36), 0.0);
}

#[test]
fn bound_orbit_maximum_separation_eq_5_9() {
    let (mu, rc) = (1.0_f64, 1.0_f64);
    let v_esc = (2.0 * mu / rc).sqrt();
    for &(t, expect) in &[(0.95_f64, 10.256_41_f64), (0.9, 5.263_16)] {
        let r_max = rc / (1.0 - t * t);
        assert!((r_max - expect).abs() < 1e-4);
        // Head-on: the setup reaches r_max but not beyond it.
        assert!(setup_relative(mu, rc, t * v_esc, 0.0, r_max * (1.0 - 1e-9)).is_ok());
        assert!(setup_relative(mu, rc, t * v_esc, 0.0, r_max * (1.0 + 1e-6)).is_err());
    }
}

/// [E17 (5.24)–(5.28)] as printed, with the corrected eccentricity vector ([E17 (5.25)] erratum).
fn placement_eq_5_27(r: [f64; 3], v: [f64; 3], mu: f64, r0: f64) -> ([f64; 3], [f64; 3]) {
    let h = cross(r, v);
    let ev = sub(scale(cross(v, h), 1.0 / mu), scale(r, 1.0 / norm(r)));
    let e = norm(ev);
    let p = dot(h, h) / mu;
    let th0 = libm::acos((p / r0 - 1.0) / e);
    let eh = scale(ev, 1.0 / e);
    let q = cross(h, ev);
    let qh = scale(q, 1.0 / norm(q));
    let v0 = (mu / p).sqrt();
    let rp = scale(
        add(scale(eh, libm::cos(th0)), scale(qh, libm::sin(th0))),
        r0,
    );
    let vp = scale(
        add(scale(eh, -libm::sin(th0)), scale(qh, e + libm::cos(th0))),
        v0,
    );
    (rp, vp)
}

#[test]
fn placement_keeps_orbit_invariants_and_matches_eq_5_27() {
    let mu = 3.0;
    let cases: [([f64; 3], [f64; 3]); 5] = [
        ([1.0, 0.2, 0.1], [-2.0, 0.7, 0.3]),  // unbound, incoming
        ([0.9, -0.3, 0.0], [-0.5, 1.2, 0.4]), // bound
        ([1.0, 0.0, 0.0], [-3.0, 0.05, 0.0]), // nearly head-on
        ([0.5, 0.5, 0.5], [1.0, -0.2, 0.3]),  // outgoing already
        ([1.0, 0.0, 0.0], [-1.0, 2.4, 0.0]),  // grazing
    ];
    for (r, v) in cases {
        let r0 = 1.02 * norm(r);
        let (rp, vp) = outgoing_state(r, v, mu, r0).expect("reaches r0");
        assert!(rel(norm(rp), r0) < 1e-14);
        assert!(dot(rp, vp) > 0.0, "diverging");
        let e_in = 0.5 * dot(v, v) - mu / norm(r);
        let e_out = 0.5 * dot(vp, vp) - mu / r0;
        assert!(
            (e_in - e_out).abs() < 1e-13 * (mu / r0),
            "energy {e_in} {e_out}"
        );
        let (h_in, h_out) = (cross(r, v), cross(rp, vp));
        for k in 0..3 {
            assert!(
                (h_in[k] - h_out[k]).abs() < 1e-13 * norm(h_in).max(1e-300),
                "h"
            );
        }
        let (rq, vq) = placement_eq_5_27(r, v, mu, r0);
        for k in 0..3 {
            assert!(
                (rq[k] - rp[k]).abs() < 1e-9 * r0,
                "r' vs eq. 5.27: {rq:?} {rp:?}"
            );
            assert!(
                (vq[k] - vp[k]).abs() < 1e-9 * norm(vp),
                "v' vs eq. 5.28: {vq:?} {vp:?}"
            );
        }
    }
    // Exactly head-on: radial, with the energy-conservation speed.
    let (rp, vp) = outgoing_state([2.0, 0.0, 0.0], [-1.0, 0.0, 0.0], mu, 2.5).unwrap();
    assert_eq!(rp, [2.5, 0.0, 0.0]);
    let v_expect = (1.0 + 2.0 * mu * (1.0 / 2.5 - 1.0 / 2.0)).sqrt();
    assert!(rel(vp[0], v_expect) < 1e-15 && vp[1] == 0.0);
    // Bound with apocentre below r0: no placement.
    assert!(outgoing_state([1.0, 0.0, 0.0], [0.0, 0.5, 0.0], mu, 5.0).is_none());
}

#[test]
fn impact_helper_inverts_setup() {
    let (mt, mi) = (2.0, 0.7);
    let (rt, ri) = (1.0, 0.6);
    let g: f64 = 1.3;
    let mu = g * (mt + mi);
    let rc = rt + ri;
    let v_esc = (2.0 * mu / rc).sqrt();
    for &t in &[0.6, 0.95, 1.0, 1.4, 4.0] {
        for &theta in &[0.0, 0.3, PI / 4.0, 1.2, PI / 2.0 - 1e-6] {
            let b = libm::sin(theta);
            let d = if t < 1.0 { 1.05 * rc } else { 3.0 * rc };
            let Ok(relst) = setup_relative(mu, rc, t * v_esc, b, d) else {
                assert!(t < 1.0, "unbound setups always start");
                continue;
            };
            assert!(dot(relst.0, relst.1) <= 0.0, "incoming");
            let (tb, ib) = setup_pair((mt, rt), (mi, ri), relst, [5.0, -1.0, 2.0], [0.3, 0.1, 0.0]);
            let iq = impact_quantities(&tb, &ib, g).unwrap();
            assert!(rel(iq.v_coll, t * v_esc) < 1e-12, "v_coll t={t} θ={theta}");
            assert!(
                (iq.theta - theta).abs() < 2e-7,
                "θ t={t} θ={theta}: {}",
                iq.theta
            );
            // Corrected 6.98–6.101: centre of mass and its velocity where asked.
            let cm = add(scale(tb.x, mt / (mt + mi)), scale(ib.x, mi / (mt + mi)));
            assert!((cm[0] - 5.0).abs() < 1e-14 && (cm[1] + 1.0).abs() < 1e-14);
        }
    }
}

/// Integrates the relative two-body orbit from a §6.6.3 setup to contact with RK4 and checks
/// the speed and angle it arrives with (an independent check of the setup equations).
#[test]
fn setup_reaches_contact_with_requested_speed_and_angle() {
    let (mu, rc) = (1.0_f64, 1.0_f64);
    let v_esc = (2.0 * mu / rc).sqrt();
    for &(t, theta) in &[(1.5, 0.6), (0.9, 0.4), (3.0, 1.3), (1.0, 0.0)] {
        let b = libm::sin(theta);
        let (mut r, mut v) = setup_relative(mu, rc, t * v_esc, b, 2.0 * rc).unwrap();
        let acc = |r: [f64; 3]| scale(r, -mu / norm(r).powi(3));
        let dt = 2e-5;
        let mut prev = (r, v);
        while norm(r) > rc {
            prev = (r, v);
            let k1v = acc(r);
            let k1r = v;
            let k2v = acc(add(r, scale(k1r, dt / 2.0)));
            let k2r = add(v, scale(k1v, dt / 2.0));
            let k3v = acc(add(r, scale(k2r, dt / 2.0)));
            let k3r = add(v, scale(k2v, dt / 2.0));
            let k4v = acc(add(r, scale(k3r, dt)));
            let k4r = add(v, scale(k3v, dt));
            r = add(
                r,
                scale(
                    add(add(k1r, scale(k2r, 2.0)), add(scale(k3r, 2.0), k4r)),
                    dt / 6.0,
                ),
            );
            v = add(
                v,
                scale(
                    add(add(k1v, scale(k2v, 2.0)), add(scale(k3v, 2.0), k4v)),
                    dt / 6.0,
                ),
            );
        }
        // Linear interpolation to |r| = r_coll is enough at this step size.
        let (d0, d1) = (norm(prev.0) - rc, norm(r) - rc);
        let w = d0 / (d0 - d1);
        let rr = add(scale(prev.0, 1.0 - w), scale(r, w));
        let vv = add(scale(prev.1, 1.0 - w), scale(v, w));
        let speed = norm(vv);
        let b_got = norm(cross(rr, vv)) / (norm(rr) * speed);
        assert!(
            rel(speed, t * v_esc) < 1e-6,
            "speed {speed} vs {}",
            t * v_esc
        );
        assert!((b_got - b).abs() < 1e-6, "b {b_got} vs {b}");
    }
}

// ---- the equal-mass head-on closed form ------------------------------------------------

#[test]
fn equal_mass_head_on_matches_ls12_closed_form() {
    // γ = 1, b = 0: α = 1, the γ factor is 1, Q_R = v²/8, so with s = ½
    // M_lr/M_tot = 1 − v²/(16 Q*_RD,γ=1), Q*_RD,γ=1 = c* (4/5) π ρ₁ G R_C1².
    let r = resolver(CollisionModel::Ls2012);
    let m_earth = 0.5;
    for &vv in &[2.0, 3.0, 4.0] {
        let (t, i) = pair_si(m_earth, 1.0, vv, 0.0);
        let out = r.resolve(&t, &i).unwrap();
        let sc = out.diagnostics.scaling.unwrap();
        let m_tot = t.mass + i.mass;
        let r_c1 = libm::cbrt(3.0 * m_tot / (4.0 * PI * 1000.0));
        let q1 = 1.9 * 0.8 * PI * 1000.0 * units::G_SI * r_c1 * r_c1;
        assert!(rel(sc.q_rd_star_gamma1, q1) < 1e-14);
        assert_eq!(sc.alpha, 1.0);
        let v = out.diagnostics.v_imp;
        assert!(rel(sc.q_r, v * v / 8.0) < 1e-14);
        let f_closed = 1.0 - v * v / (16.0 * q1);
        if f_closed >= 0.1 {
            assert_eq!(out.regime, Regime::Disruption);
            assert!(
                rel(sc.m_lr_law / m_tot, f_closed) < 1e-12,
                "{vv}: {} vs {f_closed}",
                sc.m_lr_law / m_tot
            );
        } else {
            assert_eq!(out.regime, Regime::SuperCatastrophic);
            let q = v * v / (8.0 * q1);
            assert!(rel(sc.m_lr_law / m_tot, 0.1 * (q / 1.8).powf(-1.5)) < 1e-12);
        }
    }
    // Catastrophic disruption (half the mass) exactly at v² = 8 Q*_RD,γ=1.
    let (t, _) = pair_si(m_earth, 1.0, 1.0, 0.0);
    let m_tot = 2.0 * t.mass;
    let r_c1 = libm::cbrt(3.0 * m_tot / (4.0 * PI * 1000.0));
    let q1 = 1.9 * 0.8 * PI * 1000.0 * units::G_SI * r_c1 * r_c1;
    let v_star = (8.0 * q1).sqrt();
    let mu = units::G_SI * m_tot;
    let rc = 2.0 * t.radius;
    let relst = setup_relative(mu, rc, v_star, 0.0, rc).unwrap();
    let (t, i) = setup_pair(
        (t.mass, t.radius),
        (t.mass, t.radius),
        relst,
        [0.0; 3],
        [0.0; 3],
    );
    let out = r.resolve(&t, &i).unwrap();
    let f = out.remnants[0].mass / m_tot;
    assert!((f - 0.5).abs() < 1e-12, "{f}");
}

// ---- regime boundaries -----------------------------------------------------------------

/// Largest-remnant mass (law value, before the mass cut) for a speed factor.
fn lr_at(model: CollisionModel, m: f64, gamma: f64, v: f64, b: f64) -> (Regime, f64, f64) {
    let (t, i) = pair_si(m, gamma, v, b);
    let out = resolver(model).resolve(&t, &i).unwrap();
    let sc = out.diagnostics.scaling.unwrap();
    (
        out.regime,
        sc.m_lr_law / (t.mass + i.mass),
        sc.m_slr_law / (t.mass + i.mass),
    )
}

/// Bisects the speed factor where the regime changes from `lo_regime` to `hi_regime`.
fn bracket(
    model: CollisionModel,
    m: f64,
    gamma: f64,
    b: f64,
    mut lo: f64,
    mut hi: f64,
) -> (f64, f64) {
    let r_lo = lr_at(model, m, gamma, lo, b).0;
    let r_hi = lr_at(model, m, gamma, hi, b).0;
    assert_ne!(r_lo, r_hi, "no regime change in [{lo}, {hi}]");
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if lr_at(model, m, gamma, mid, b).0 == r_lo {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo < 1e-13 * hi {
            break;
        }
    }
    (lo, hi)
}

#[test]
fn supercatastrophic_boundary_is_continuous() {
    let (m, g, b) = (0.01, 0.8, 0.1);
    let (lo, hi) = bracket(CollisionModel::Ls2012, m, g, b, 2.0, 40.0);
    let (r1, f1, _) = lr_at(CollisionModel::Ls2012, m, g, lo, b);
    let (r2, f2, _) = lr_at(CollisionModel::Ls2012, m, g, hi, b);
    assert_eq!((r1, r2), (Regime::Disruption, Regime::SuperCatastrophic));
    assert!(
        (f1 - 0.1).abs() < 1e-9 && (f2 - 0.1).abs() < 1e-9,
        "{f1} {f2}"
    );
}

#[test]
fn erosion_boundary_of_grazing_impacts_is_continuous() {
    // Hit-and-run keeps the target (M_lr = m_tar); disruption at Q_RE gives m_tar too.
    let (m, g, b) = (0.1, 0.5, 0.8);
    let (lo, hi) = bracket(CollisionModel::Ls2012, m, g, b, 1.2, 60.0);
    let (r1, f1, _) = lr_at(CollisionModel::Ls2012, m, g, lo, b);
    let (r2, f2, _) = lr_at(CollisionModel::Ls2012, m, g, hi, b);
    assert_eq!((r1, r2), (Regime::HitAndRun, Regime::Disruption));
    let f_tar = 1.0 / (1.0 + g);
    assert!(
        (f1 - f_tar).abs() < 1e-12 && (f2 - f_tar).abs() < 1e-9,
        "{f1} {f2} {f_tar}"
    );
}

#[test]
fn documented_jumps_at_merge_grazing_and_graze_merge_boundaries() {
    // 1. v = v′_esc: perfect merging (M_lr = M) → disruption (M_lr = M (1 − q/2)): a jump of
    //    q/2 of the total mass, with q = Q_R/Q*′ at v′_esc (small for planets, not zero).
    let (m, g, b) = (1.0, 0.3, 0.2);
    let (lo, hi) = bracket(CollisionModel::Ls2012, m, g, b, 0.5, 1.5);
    let (r1, f1, _) = lr_at(CollisionModel::Ls2012, m, g, lo, b);
    let (r2, f2, _) = lr_at(CollisionModel::Ls2012, m, g, hi, b);
    assert_eq!((r1, r2), (Regime::PerfectMerge, Regime::Disruption));
    assert_eq!(f1, 1.0);
    assert!(f2 < 1.0 && f2 > 0.9, "jump {}", 1.0 - f2);

    // 2. b = b_crit below Q_RE: disruption (partial accretion, M_lr > m_tar) → hit-and-run
    //    (M_lr = m_tar): a jump of up to the impactor's mass.
    let (t, i) = pair_si(m, g, 2.0, 0.0);
    let b_crit = t.radius / (t.radius + i.radius);
    let (r1, f1, _) = lr_at(CollisionModel::Ls2012, m, g, 2.0, b_crit - 1e-9);
    let (r2, f2, _) = lr_at(CollisionModel::Ls2012, m, g, 2.0, b_crit + 1e-9);
    assert_eq!((r1, r2), (Regime::Disruption, Regime::HitAndRun));
    assert!(f1 > 1.0 / (1.0 + g) && (f2 - 1.0 / (1.0 + g)).abs() < 1e-12);

    // 3. sl2012 at v = v_cr: graze-and-merge (M_lr = M) → hit-and-run (M_lr = m_tar): a jump
    //    of the impactor mass.
    let bg = 0.62;
    let (t, i) = pair_si(m, g, 2.0, bg);
    let sc = resolver(CollisionModel::Sl2012)
        .resolve(&t, &i)
        .unwrap()
        .diagnostics;
    let v_prime = sc.scaling.unwrap().v_esc_prime / sc.v_esc;
    let (lo, hi) = bracket(
        CollisionModel::Sl2012,
        m,
        g,
        bg,
        v_prime * (1.0 + 1e-9),
        3.0,
    );
    let (r1, f1, _) = lr_at(CollisionModel::Sl2012, m, g, lo, bg);
    let (r2, f2, _) = lr_at(CollisionModel::Sl2012, m, g, hi, bg);
    assert_eq!((r1, r2), (Regime::GrazeAndMerge, Regime::HitAndRun));
    assert_eq!(f1, 1.0);
    assert!((f2 - 1.0 / (1.0 + g)).abs() < 1e-12);
    let vcr = graze_merge_critical_velocity(1.0, g, bg);
    // The boundary sits at v_cr/v_esc (the bisection is in units of v_esc).
    assert!((lo - vcr).abs() < 1e-9, "{lo} vs {vcr}");
}

#[test]
fn second_remnant_law_eq_5_23() {
    let p = Params::default();
    let k = 0.15 / 5.7;
    for &f in &[0.1, 0.4, 0.9, 1.0] {
        assert!((slr_fraction(f, &p) - k * (1.0 - f)).abs() < 1e-15);
    }
    let (reg, f_lr, f_slr) = lr_at(CollisionModel::Ls2012, 1.0, 0.5, 2.5, 0.3);
    assert_eq!(reg, Regime::Disruption);
    assert!((f_slr - k * (1.0 - f_lr)).abs() < 1e-14);
}

#[test]
fn hit_and_run_keeps_target_and_caps_second_remnant() {
    let (t, i) = pair_si(1.0, 0.2, 1.3, 0.8);
    let out = resolver(CollisionModel::Ls2012).resolve(&t, &i).unwrap();
    assert_eq!(out.regime, Regime::HitAndRun);
    let sc = out.diagnostics.scaling.unwrap();
    let rev = sc.reverse.unwrap();
    assert!(rev.m_interact > 0.0 && rev.m_interact < t.mass);
    assert_eq!(out.remnants[0].mass, t.mass);
    assert_eq!(out.remnants[0].radius, t.radius);
    assert!(out.remnants[1].mass <= i.mass);
    // Low-energy reverse impacts leave the impactor whole ([E17 §5.5.1] observation).
    assert!(rev.q_ratio < 1.0);
    // A faster hit-and-run strips the impactor.
    let (t, i) = pair_si(1.0, 0.2, 2.0, 0.9);
    let out = resolver(CollisionModel::Ls2012).resolve(&t, &i).unwrap();
    assert_eq!(out.regime, Regime::HitAndRun);
    let m_slr = out.remnants[1].mass;
    let rev = out.diagnostics.scaling.unwrap().reverse.unwrap();
    let expect = ((rev.m_interact + i.mass) * universal_lr_fraction(rev.q_ratio, 0.5)).min(i.mass);
    assert!(rel(m_slr, expect) < 1e-12);
}

#[test]
fn interacting_target_mass_limits() {
    let (mt, rt, ri) = (1.0, 2.0, 1.0);
    assert_eq!(interacting_target_mass(mt, rt, ri, 1.0), 0.0);
    let b_crit = rt / (rt + ri);
    let m_half = interacting_target_mass(mt, rt, ri, b_crit);
    // At b_crit the overlap depth is r_imp: half the impactor's cross-section meets the target.
    let rho = mt / (4.0 / 3.0 * PI * rt.powi(3));
    let l = ri;
    let chord = 2.0 * (rt * rt - (rt - l / 2.0).powi(2)).sqrt();
    assert!(rel(m_half, rho * 0.5 * PI * ri * ri * chord) < 1e-12);
}

// ---- models, placement, budget ---------------------------------------------------------

#[test]
fn merge_model_conserves_everything() {
    let (mut t, mut i) = pair_si(0.3, 0.4, 3.0, 0.5);
    t.x = add(t.x, [1.5e11, 2.0e9, 0.0]);
    i.x = add(i.x, [1.5e11, 2.0e9, 0.0]);
    t.v = add(t.v, [0.0, 3.0e4, 10.0]);
    i.v = add(i.v, [0.0, 3.0e4, 10.0]);
    let out = resolver(CollisionModel::Merge).resolve(&t, &i).unwrap();
    assert_eq!(out.regime, Regime::PerfectMerge);
    assert_eq!(out.remnants.len(), 1);
    let m = t.mass + i.mass;
    assert_eq!(out.remnants[0].mass, m);
    assert_eq!(out.debris_mass, 0.0);
    for k in 0..3 {
        let p = t.mass * t.v[k] + i.mass * i.v[k];
        assert!((out.remnants[0].mass * out.remnants[0].v[k] - p).abs() <= 1e-14 * m * 3.0e4);
    }
    let vol = t.radius.powi(3) + i.radius.powi(3);
    assert!(rel(out.remnants[0].radius.powi(3), vol) < 1e-12);
}

#[test]
fn pair_placement_is_outside_contact_diverging_and_conserving() {
    let (t, i) = pair_si(2.0, 0.1, 1.6, 0.85);
    let out = resolver(CollisionModel::Ls2012).resolve(&t, &i).unwrap();
    assert_eq!(out.regime, Regime::HitAndRun);
    let (a, b) = (&out.remnants[0], &out.remnants[1]);
    let dx = sub(b.x, a.x);
    let dv = sub(b.v, a.v);
    assert!(norm(dx) > 1.0 * (a.radius + b.radius));
    assert!(
        rel(
            norm(dx),
            1.01 * (t.radius + i.radius).max(a.radius + b.radius)
        ) < 1e-12
    );
    assert!(dot(dx, dv) > 0.0);
    // Same pair is not detected again: impact_quantities sees it moving apart.
    let ta = Body::new(a.mass, a.radius, a.x, a.v);
    let tb = Body::new(b.mass, b.radius, b.x, b.v);
    let iq = impact_quantities(&ta, &tb, units::G_SI).unwrap();
    assert!(dot(iq.r, iq.v) > 0.0);
}

#[test]
fn minimum_mass_cut_turns_small_remnants_into_debris() {
    // Two half-Moon embryos merging: below one Moon mass each is fine, the sum survives.
    let m_moon_earth = units::M_MOON_MSUN / M_EARTH_MSUN;
    let (t, i) = pair_si(0.6 * m_moon_earth, 0.5, 0.8, 0.0);
    let out = resolver(CollisionModel::Ls2012).resolve(&t, &i).unwrap();
    assert_eq!(out.regime, Regime::PerfectMerge);
    assert_eq!(out.remnants.len(), 0, "0.9 Moon masses is below the cut");
    assert_eq!(out.debris_mass, t.mass + i.mass);
    // The `merge` model has no cut.
    let out = resolver(CollisionModel::Merge).resolve(&t, &i).unwrap();
    assert_eq!(out.remnants.len(), 1);
}

#[test]
fn envelope_switch_and_old_model() {
    let (mut t, mut i) = pair_si(5.0, 0.1, 1.2, 0.3);
    let r = resolver(CollisionModel::Ls2012);
    // D8: exactly 1 % goes to LS12.
    t.envelope_mass = Some(0.01 * t.mass);
    assert_ne!(r.resolve(&t, &i).unwrap().regime, Regime::EnvelopeMerge);
    t.envelope_mass = Some(0.0101 * t.mass);
    let out = r.resolve(&t, &i).unwrap();
    assert_eq!(out.regime, Regime::EnvelopeMerge);
    let env = out.envelope.unwrap();
    assert!(env.binding_energy_estimated);
    let e_coll = 0.5 * i.mass * out.diagnostics.v_imp.powi(2);
    assert!(rel(env.impact_energy, e_coll) < 1e-14);
    // A strongly bound envelope is kept; a weakly bound one is lost.
    t.envelope_binding_energy = Some(-2.0 * e_coll);
    let out = r.resolve(&t, &i).unwrap();
    assert!(out.envelope.unwrap().envelope_retained);
    assert_eq!(out.remnants[0].mass, t.mass + i.mass);
    assert_eq!(out.debris_mass, 0.0);
    t.envelope_binding_energy = Some(-0.5 * e_coll);
    i.envelope_mass = Some(0.2 * i.mass);
    let out = r.resolve(&t, &i).unwrap();
    assert!(!out.envelope.unwrap().envelope_retained);
    let lost = t.envelope_mass.unwrap() + i.envelope_mass.unwrap();
    assert!(rel(out.debris_mass, lost) < 1e-12);
    assert_eq!(out.remnants[0].envelope_mass, 0.0);
    // The impactor's envelope alone above 1 % also switches.
    t.envelope_mass = None;
    assert_eq!(r.resolve(&t, &i).unwrap().regime, Regime::EnvelopeMerge);
}

#[test]
fn same_collision_in_both_unit_systems() {
    let (t, i) = pair_si(0.5, 0.3, 1.8, 0.6);
    let to_au = |b: &Body| {
        Body::new(
            b.mass / units::M_SUN_KG,
            b.radius / units::AU_M,
            scale(b.x, 1.0 / units::AU_M),
            scale(b.v, 1.0 / units::AU_PER_YR_M_S),
        )
    };
    for model in [CollisionModel::Ls2012, CollisionModel::Sl2012] {
        let si = Resolver::new(model, Units::Si).resolve(&t, &i).unwrap();
        let au = Resolver::new(model, Units::AuYrMsun)
            .resolve(&to_au(&t), &to_au(&i))
            .unwrap();
        assert_eq!(si.regime, au.regime);
        assert_eq!(si.remnants.len(), au.remnants.len());
        for (a, b) in si.remnants.iter().zip(&au.remnants) {
            assert!(rel(b.mass * units::M_SUN_KG, a.mass) < 1e-9);
        }
        let (qs, qa) = (
            si.diagnostics.scaling.unwrap(),
            au.diagnostics.scaling.unwrap(),
        );
        assert!(rel(qs.q_ratio, qa.q_ratio) < 1e-9);
    }
}

#[test]
fn bodies_not_at_contact_use_the_two_body_correction() {
    let (t, i) = pair_si(1.0, 0.5, 1.5, 0.4);
    let mu = units::G_SI * (t.mass + i.mass);
    let rc = t.radius + i.radius;
    let v_c = 1.5 * (2.0 * mu / rc).sqrt();
    let relst = setup_relative(mu, rc, v_c, 0.4, 1.7 * rc).unwrap();
    let (t2, i2) = setup_pair(
        (t.mass, t.radius),
        (i.mass, i.radius),
        relst,
        [0.0; 3],
        [0.0; 3],
    );
    let a = resolver(CollisionModel::Ls2012).resolve(&t, &i).unwrap();
    let b = resolver(CollisionModel::Ls2012).resolve(&t2, &i2).unwrap();
    assert_eq!(a.regime, b.regime);
    assert!(rel(a.diagnostics.v_imp, b.diagnostics.v_imp) < 1e-12);
    assert!((a.diagnostics.b - b.diagnostics.b).abs() < 1e-12);
    assert!(rel(a.remnants[0].mass, b.remnants[0].mass) < 1e-12);
}

#[test]
fn overlapping_bound_pair_that_never_reaches_contact_merges() {
    let (mt, mi) = (1.0e24, 1.0e23);
    let (rt, ri) = (radius_si(mt, RHO_ROCK), radius_si(mi, RHO_ROCK));
    let t = Body::new(mt, rt, [0.0; 3], [0.0; 3]);
    let i = Body::new(mi, ri, [0.5 * rt, 0.0, 0.0], [0.0, 1.0, 0.0]);
    let out = resolver(CollisionModel::Ls2012).resolve(&t, &i).unwrap();
    assert!(!out.diagnostics.reaches_contact);
    assert_eq!(out.regime, Regime::PerfectMerge);
    assert_eq!(out.remnants[0].mass, mt + mi);
}

#[test]
fn bad_input_is_rejected_naming_the_field() {
    let (t, i) = pair_si(1.0, 0.5, 1.5, 0.4);
    let r = resolver(CollisionModel::Ls2012);
    let cases: Vec<(Body, Body, &str)> = vec![
        (Body { mass: -1.0, ..t }, i, "target.mass"),
        (t, Body { radius: 0.0, ..i }, "impactor.radius"),
        (
            t,
            Body {
                x: [f64::NAN, 0.0, 0.0],
                ..i
            },
            "impactor.x[0]",
        ),
        (
            Body {
                v: [0.0, f64::INFINITY, 0.0],
                ..t
            },
            i,
            "target.v[1]",
        ),
        (
            Body {
                envelope_mass: Some(2.0 * t.mass),
                ..t
            },
            i,
            "target.envelope_mass",
        ),
    ];
    for (a, b, field) in cases {
        match r.resolve(&a, &b) {
            Err(CollisionError::InvalidInput { field: f, .. }) => assert_eq!(f, field),
            other => panic!("{field}: {other:?}"),
        }
    }
    // Moving apart, b > 1, no contact.
    let a = Body::new(1e24, 1e6, [0.0; 3], [0.0; 3]);
    let b = Body::new(1e23, 5e5, [3e6, 0.0, 0.0], [100.0, 5000.0, 0.0]);
    let err = r.resolve(&a, &b).unwrap_err();
    assert!(
        matches!(err, CollisionError::NoContact { b, .. } if b > 1.0),
        "{err}"
    );
    assert!(err.to_string().contains("b = "));
    let bad = Resolver {
        params: Params {
            mu_bar: 0.1,
            ..Params::default()
        },
        ..r
    };
    assert!(
        matches!(bad.resolve(&t, &i), Err(CollisionError::InvalidInput { field, .. }) if field == "params.mu_bar")
    );
}

#[test]
fn equal_masses_take_the_first_body_as_target() {
    let (t, i) = pair_si(1.0, 1.0, 1.5, 0.9);
    let a = resolver(CollisionModel::Ls2012).resolve(&t, &i).unwrap();
    let b = resolver(CollisionModel::Ls2012).resolve(&i, &t).unwrap();
    assert_eq!((a.target_index, b.target_index), (0, 0));
    let (t2, i2) = pair_si(1.0, 0.5, 1.5, 0.9);
    assert_eq!(
        resolver(CollisionModel::Ls2012)
            .resolve(&i2, &t2)
            .unwrap()
            .target_index,
        1
    );
}

#[test]
fn serde_names_and_determinism() {
    assert_eq!(
        serde_json::to_string(&CollisionModel::Ls2012).unwrap(),
        "\"ls2012\""
    );
    assert_eq!(
        serde_json::to_string(&CollisionModel::Sl2012).unwrap(),
        "\"sl2012\""
    );
    assert_eq!(
        serde_json::to_string(&CollisionModel::Merge).unwrap(),
        "\"merge\""
    );
    assert_eq!(
        serde_json::to_string(&Units::AuYrMsun).unwrap(),
        "\"au-yr-msun\""
    );
    assert_eq!(
        serde_json::to_string(&Regime::HitAndRun).unwrap(),
        "\"hit_and_run\""
    );
    assert_eq!(
        serde_json::to_string(&Regime::GrazeAndMerge).unwrap(),
        "\"graze_and_merge\""
    );
    let (t, i) = pair_si(1.0, 0.5, 2.5, 0.4);
    let r = resolver(CollisionModel::Sl2012);
    let a = serde_json::to_string(&r.resolve(&t, &i).unwrap()).unwrap();
    let b = serde_json::to_string(&r.resolve(&t, &i).unwrap()).unwrap();
    assert_eq!(a, b);
    let back: Outcome = serde_json::from_str(&a).unwrap();
    assert_eq!(serde_json::to_string(&back).unwrap(), a);
    let rs: Resolver = serde_json::from_str(&serde_json::to_string(&r).unwrap()).unwrap();
    assert_eq!(rs, r);
}

#[test]
fn v_esc_prime_density_choice_d3() {
    // SL12's canonical Moon-forming impact: γ ≈ 0.13, 45°, v_imp = v_esc.
    let (t, i) = pair_si(1.0, 0.13, 1.0, libm::sin(PI / 4.0));
    let target = resolver(CollisionModel::Sl2012).resolve(&t, &i).unwrap();
    let sc = target.diagnostics.scaling.unwrap();
    assert!(
        sc.v_esc_prime > target.diagnostics.v_esc,
        "D3 default: v'_esc >= v_esc"
    );
    assert_eq!(target.regime, Regime::PerfectMerge);
    let rho1 = Resolver {
        params: Params {
            v_esc_prime_density: VEscPrimeDensity::Rho1,
            ..Params::default()
        },
        ..resolver(CollisionModel::Sl2012)
    };
    let out = rho1.resolve(&t, &i).unwrap();
    let sc1 = out.diagnostics.scaling.unwrap();
    let m_prime = t.mass + sc1.alpha * i.mass;
    let r_prime = radius_si(m_prime, 1000.0);
    assert!(
        rel(
            sc1.v_esc_prime,
            (2.0 * units::G_SI * m_prime / r_prime).sqrt()
        ) < 1e-14
    );
    assert!(sc1.v_esc_prime < out.diagnostics.v_esc);
    assert_eq!(
        out.regime,
        Regime::GrazeAndMerge,
        "SL12's classification with R' at rho1"
    );
}
