//! Property tests over masses 1e-4–1e3 M⊕, γ 1e-3–1, v/v_esc 0.5–10 and b 0–1 (issue 4), in
//! the N-body units with heliocentric offsets, for every model.

use super::*;
use crate::units::{AU_M, G_AU_MSUN_YR, M_EARTH_MSUN, M_SUN_KG};
use crate::vec3::{add, dot, norm, scale, sub};
use proptest::prelude::*;
use std::f64::consts::PI;

fn ulp(x: f64) -> f64 {
    f64::from_bits(x.to_bits() + 1) - x
}

/// Radius in AU of mass `m` (M_sun) at density `rho` (kg m⁻³).
fn radius_au(m: f64, rho: f64) -> f64 {
    libm::cbrt(3.0 * m * M_SUN_KG / (4.0 * PI * rho)) / AU_M
}

/// A pair on the orbit with contact speed `t` v_esc and parameter `b`, at separation
/// `k` × r_coll (k < 1: overlapping, detected late), heliocentric at ~1 AU.
#[allow(clippy::too_many_arguments)]
fn pair(
    m_t_earth: f64,
    gamma: f64,
    rho_t: f64,
    rho_i: f64,
    t: f64,
    b: f64,
    k: f64,
    phase: f64,
) -> Option<(Body, Body)> {
    let mt = m_t_earth * M_EARTH_MSUN;
    let mi = gamma * mt;
    let (rt, ri) = (radius_au(mt, rho_t), radius_au(mi, rho_i));
    let rc = rt + ri;
    let mu = G_AU_MSUN_YR * (mt + mi);
    let v_c = t * (2.0 * mu / rc).sqrt();
    let d = k * rc;
    let h = rc * v_c * b;
    let v_sq = v_c * v_c + 2.0 * mu * (1.0 / d - 1.0 / rc);
    let vt = h / d;
    let vr_sq = v_sq - vt * vt;
    if vr_sq < 0.0 {
        return None;
    }
    // Relative state in a tilted plane: position along u, tangential along w.
    let (s, c) = (libm::sin(phase), libm::cos(phase));
    let u = [c, s * 0.6, s * 0.8];
    let w = [-s, c * 0.6, c * 0.8];
    let r = scale(u, d);
    let v = add(scale(u, -vr_sq.sqrt()), scale(w, vt));
    let x_cm = [libm::cos(3.0 * phase), libm::sin(3.0 * phase), 0.01];
    let v_cm = [-2.0 * PI * x_cm[1], 2.0 * PI * x_cm[0], 0.03];
    let (tb, ib) = setup_pair((mt, rt), (mi, ri), (r, v), x_cm, v_cm);
    Some((tb, ib))
}

fn check(model: CollisionModel, t: &Body, i: &Body) -> Result<(), TestCaseError> {
    let out = Resolver::new(model, Units::AuYrMsun)
        .resolve(t, i)
        .map_err(|e| TestCaseError::fail(e.to_string()))?;
    let m_tot = t.mass + i.mass;
    // No NaN or infinity anywhere in the outcome.
    let mut vals = vec![
        out.debris_mass,
        out.diagnostics.v_imp,
        out.diagnostics.b,
        out.diagnostics.v_esc,
    ];
    vals.extend(out.debris_momentum);
    vals.extend(out.debris_x);
    for r in &out.remnants {
        vals.extend([r.mass, r.radius]);
        vals.extend(r.x);
        vals.extend(r.v);
    }
    if let Some(s) = out.diagnostics.scaling {
        vals.extend([
            s.alpha,
            s.q_r,
            s.q_rd_star,
            s.q_ratio,
            s.v_esc_prime,
            s.m_lr_law,
            s.m_slr_law,
        ]);
        vals.extend(s.q_rd_star_prime);
    }
    prop_assert!(
        vals.iter().all(|v| v.is_finite()),
        "non-finite value in {out:?}"
    );
    prop_assert!(out.remnants.len() <= 2);

    // Mass: remnants plus debris close the budget to 4 ulp of the total.
    let m_sum: f64 = out.remnants.iter().map(|r| r.mass).sum::<f64>() + out.debris_mass;
    prop_assert!(
        (m_sum - m_tot).abs() <= 4.0 * ulp(m_tot),
        "mass {m_sum} vs {m_tot}"
    );
    prop_assert!(out.debris_mass >= 0.0);

    // Momentum and centre of mass, remnants plus debris, to 1e-12 relative.
    let p_in = add(scale(t.v, t.mass), scale(i.v, i.mass));
    let x_in = add(scale(t.x, t.mass), scale(i.x, i.mass));
    let p_scale = t.mass * norm(t.v) + i.mass * norm(i.v);
    let x_scale = t.mass * norm(t.x) + i.mass * norm(i.x);
    let mut p_out = out.debris_momentum;
    let mut x_out = scale(out.debris_x, out.debris_mass);
    for r in &out.remnants {
        p_out = add(p_out, scale(r.v, r.mass));
        x_out = add(x_out, scale(r.x, r.mass));
    }
    for k in 0..3 {
        prop_assert!(
            (p_out[k] - p_in[k]).abs() <= 1e-12 * p_scale,
            "momentum {p_out:?} {p_in:?}"
        );
        prop_assert!(
            (x_out[k] - x_in[k]).abs() <= 1e-12 * x_scale,
            "com {x_out:?} {x_in:?}"
        );
    }

    // No remnant pair overlapping, and a pair moves apart.
    if let [a, b] = out.remnants.as_slice() {
        let dx = sub(b.x, a.x);
        prop_assert!(
            norm(dx) > a.radius + b.radius,
            "overlap {} <= {}",
            norm(dx),
            a.radius + b.radius
        );
        prop_assert!(dot(dx, sub(b.v, a.v)) > 0.0, "not diverging");
    }
    let min = Params::default().min_remnant_mass_earth * M_EARTH_MSUN;
    if model != CollisionModel::Merge && out.regime != Regime::EnvelopeMerge {
        prop_assert!(out.remnants.iter().all(|r| r.mass >= min));
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn outcomes_are_finite_and_conserve_mass_momentum_and_centre_of_mass(
        log_m in -4.0f64..3.0,
        log_gamma in -3.0f64..0.0,
        t in 0.5f64..10.0,
        b in 0.0f64..=1.0,
        k in 0.9f64..1.1,
        rho_t in 1000.0f64..8000.0,
        rho_i in 1000.0f64..8000.0,
        phase in 0.0f64..std::f64::consts::TAU,
        envelope in prop::option::weighted(0.2, 0.0f64..0.05),
    ) {
        let m = libm::pow(10.0, log_m);
        let gamma = libm::pow(10.0, log_gamma);
        let Some((mut tb, ib)) = pair(m, gamma, rho_t, rho_i, t, b, k, phase) else {
            return Err(TestCaseError::reject("state not on an orbit at this separation"));
        };
        tb.envelope_mass = envelope.map(|f| f * tb.mass);
        for model in [CollisionModel::Merge, CollisionModel::Ls2012, CollisionModel::Sl2012] {
            check(model, &tb, &ib)?;
        }
    }

    #[test]
    fn exact_contact_and_extreme_geometries(
        log_m in -4.0f64..3.0,
        log_gamma in -3.0f64..0.0,
        t in prop::sample::select(vec![0.5, 0.999, 1.0, 1.001, 10.0]),
        b in prop::sample::select(vec![0.0, 1e-12, 0.5, 1.0 - 1e-12, 1.0]),
    ) {
        let m = libm::pow(10.0, log_m);
        let gamma = libm::pow(10.0, log_gamma);
        if let Some((tb, ib)) = pair(m, gamma, 3000.0, 3000.0, t, b, 1.0, 0.3) {
            for model in [CollisionModel::Merge, CollisionModel::Ls2012, CollisionModel::Sl2012] {
                check(model, &tb, &ib)?;
            }
        }
    }
}

/// The property domain reaches every regime (so the properties above are not vacuous), and a
/// deterministic grid over it passes the same checks.
#[test]
fn grid_over_the_domain_covers_every_regime() {
    use std::collections::BTreeMap;
    let mut seen: BTreeMap<String, usize> = BTreeMap::new();
    for &log_m in &[-4.0, -2.0, -1.0, 0.0, 1.0, 3.0] {
        for &log_g in &[-3.0, -1.5, -0.5, 0.0] {
            for &t in &[0.5, 0.9, 1.1, 1.3, 1.6, 2.0, 3.0, 5.0, 10.0] {
                for &b in &[0.0, 0.2, 0.5, 0.7, 0.8, 0.9, 0.99, 1.0] {
                    let (m, g) = (libm::pow(10.0, log_m), libm::pow(10.0, log_g));
                    let Some((mut tb, ib)) = pair(m, g, 3000.0, 5000.0, t, b, 0.98, 1.0) else {
                        continue;
                    };
                    for model in [CollisionModel::Ls2012, CollisionModel::Sl2012] {
                        check(model, &tb, &ib).unwrap();
                        let out = Resolver::new(model, Units::AuYrMsun)
                            .resolve(&tb, &ib)
                            .unwrap();
                        let key = serde_json::to_string(&out.regime).unwrap();
                        *seen.entry(key).or_default() += 1;
                    }
                    tb.envelope_mass = Some(0.02 * tb.mass);
                    check(CollisionModel::Ls2012, &tb, &ib).unwrap();
                    let out = Resolver::new(CollisionModel::Ls2012, Units::AuYrMsun)
                        .resolve(&tb, &ib)
                        .unwrap();
                    *seen
                        .entry(serde_json::to_string(&out.regime).unwrap())
                        .or_default() += 1;
                }
            }
        }
    }
    for regime in [
        Regime::PerfectMerge,
        Regime::GrazeAndMerge,
        Regime::HitAndRun,
        Regime::Disruption,
        Regime::SuperCatastrophic,
        Regime::EnvelopeMerge,
    ] {
        let key = serde_json::to_string(&regime).unwrap();
        assert!(
            seen.get(&key).copied().unwrap_or(0) > 0,
            "{key} never reached: {seen:?}"
        );
    }
    eprintln!("{seen:?}");
}
