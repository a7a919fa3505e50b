//! Remnant placement [E17 §5.5] with the improvement the thesis names there (decision D9): the remnants'
//! relative state follows the pre-impact two-body orbit out to a separation beyond contact,
//! and remnants plus debris keep the pair's centre-of-mass position and momentum.

use super::scaling::{LrRadius, Plan};
use super::{geometry::ImpactQuantities, Body, Diagnostics, Outcome, Regime, Remnant};
use crate::vec3::{add, cross, dot, norm, scale, sub};

/// Relative state (slr − lr) at separation `r0` on the outgoing branch of the two-body orbit
/// through `(r, v)` with gravitational parameter `mu` (units of the call). `None` when the
/// orbit cannot reach `r0` (bound, apocentre inside it).
///
/// Equivalent to [E17 (5.24)–(5.28)] with the corrected eccentricity vector ([E17 (5.25)] erratum), but
/// written with (e cos f, e sin f) = (p/r − 1, (h/μ) ṙ) at both points and the rotation between
/// them, so it stays accurate for nearly head-on (e → 1, p → 0) and nearly circular (e → 0)
/// orbits and needs no trigonometric call.
pub fn outgoing_state(r: [f64; 3], v: [f64; 3], mu: f64, r0: f64) -> Option<([f64; 3], [f64; 3])> {
    let d = norm(r);
    let hv = cross(r, v);
    let h = norm(hv);
    let v2 = dot(v, v);
    let eps = if d > 0.0 { 0.5 * v2 - mu / d } else { 0.5 * v2 };
    let vr0_sq = 2.0 * (eps + mu / r0) - (h / r0) * (h / r0);
    if vr0_sq.is_nan() || vr0_sq < 0.0 {
        return None;
    }
    let vr0 = vr0_sq.sqrt();
    let vmag = v2.sqrt();
    let u = if d > 0.0 {
        scale(r, 1.0 / d)
    } else if vmag > 0.0 {
        scale(v, 1.0 / vmag)
    } else {
        [1.0, 0.0, 0.0]
    };
    // Head-on (h = 0 to round-off): radial placement, speed from energy conservation.
    if h.is_nan() || h <= 1e-12 * d * vmag {
        return Some((scale(u, r0), scale(u, vr0)));
    }
    let hh = scale(hv, 1.0 / h);
    let w = cross(hh, u);
    let p = h * h / mu;
    // (e cos f, e sin f) at detection and at r0; the rotation f0 − f_d follows from the
    // angle-difference identities, with no trigonometric call.
    let (ec_d, es_d) = (p / d - 1.0, h / mu * dot(r, v) / d);
    let (ec_0, es_0) = (p / r0 - 1.0, h / mu * vr0);
    let e_sq = ec_0 * ec_0 + es_0 * es_0;
    let (c, s) = if e_sq > 0.0 {
        // Both pairs have magnitude e (same orbit); normalise by their own norms.
        let n = (e_sq * (ec_d * ec_d + es_d * es_d)).sqrt();
        (
            (ec_0 * ec_d + es_0 * es_d) / n,
            (es_0 * ec_d - ec_0 * es_d) / n,
        )
    } else {
        (1.0, 0.0) // circular orbit, r0 = d: no rotation
    };
    let rhat = add(scale(u, c), scale(w, s));
    let that = cross(hh, rhat);
    Some((scale(rhat, r0), add(scale(rhat, vr0), scale(that, h / r0))))
}

/// Radius of mass `m` at the density `rho_m3` expressed as r³/m (m³ kg⁻¹ or AU³ M_sun⁻¹).
fn radius_at(m: f64, r3_per_m: f64) -> f64 {
    libm::cbrt(m * r3_per_m)
}

/// Builds remnants, debris and placement from a regime plan.
pub(crate) fn build(
    target: &Body,
    impactor: &Body,
    iq: &ImpactQuantities,
    plan: &Plan,
    min_mass: f64,
    separation_factor: f64,
    diagnostics: Diagnostics,
) -> Outcome {
    let (mt, mi) = (target.mass, impactor.mass);
    let m_tot = mt + mi;
    // Centre of mass from the target plus a small offset: accurate for heliocentric states.
    let x_cm = add(target.x, scale(iq.r, mi / m_tot));
    let v_cm = add(target.v, scale(iq.v, mi / m_tot));
    // r³/m of the combined material (volumes add), of the target and of the impactor.
    let (rt, ri) = (target.radius, impactor.radius);
    let combined = (rt * rt * rt + ri * ri * ri) / m_tot;
    let lr_density = match plan.lr_radius {
        LrRadius::Combined => combined,
        LrRadius::Target => rt * rt * rt / mt,
    };
    let imp_density = ri * ri * ri / mi;

    let mut m_lr = plan.m_lr.unwrap_or(m_tot);
    let mut m_slr = plan.m_slr;
    if m_lr < min_mass {
        m_lr = 0.0;
    }
    if m_slr < min_mass || m_lr == 0.0 {
        m_slr = 0.0;
    }
    let mut remnants = Vec::with_capacity(2);
    let mut merged_bound_pair = false;
    if m_slr > 0.0 {
        // An intact body keeps its radius exactly (and skips a cube root).
        let r_lr = if plan.lr_radius == LrRadius::Target && m_lr == mt {
            rt
        } else {
            radius_at(m_lr, lr_density)
        };
        let r_slr = if m_slr == mi {
            ri
        } else {
            radius_at(m_slr, imp_density)
        };
        let r0 = separation_factor * iq.r_coll.max(r_lr + r_slr);
        match outgoing_state(iq.r, iq.v, iq.mu, r0) {
            Some((rp, vp)) => {
                let m_pair = m_lr + m_slr;
                let (f_lr, f_slr) = (m_slr / m_pair, m_lr / m_pair);
                remnants.push(Remnant {
                    mass: m_lr,
                    radius: r_lr,
                    x: sub(x_cm, scale(rp, f_lr)),
                    v: sub(v_cm, scale(vp, f_lr)),
                    envelope_mass: 0.0,
                });
                remnants.push(Remnant {
                    mass: m_slr,
                    radius: r_slr,
                    x: add(x_cm, scale(rp, f_slr)),
                    v: add(v_cm, scale(vp, f_slr)),
                    envelope_mass: 0.0,
                });
            }
            None => {
                // D7: the pair cannot separate beyond contact on its orbit; it merges.
                merged_bound_pair = true;
                m_lr += m_slr;
                m_slr = 0.0;
            }
        }
    }
    if m_lr > 0.0 && m_slr == 0.0 {
        let radius = match (plan.lr_radius, plan.regime, merged_bound_pair) {
            (LrRadius::Target, Regime::HitAndRun, false) => rt,
            _ => radius_at(
                m_lr,
                if merged_bound_pair {
                    combined
                } else {
                    lr_density
                },
            ),
        };
        remnants.push(Remnant {
            mass: m_lr,
            radius,
            x: x_cm,
            v: v_cm,
            envelope_mass: 0.0,
        });
    }
    let debris = if plan.m_lr.is_none() && m_lr > 0.0 {
        0.0
    } else {
        (m_tot - m_lr - m_slr).max(0.0)
    };
    Outcome {
        regime: plan.regime,
        target_index: 0,
        diagnostics,
        remnants,
        debris_mass: debris,
        debris_momentum: scale(v_cm, debris),
        debris_x: x_cm,
        merged_bound_pair,
        envelope: None,
    }
}
