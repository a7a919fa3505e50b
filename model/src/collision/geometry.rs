//! Impact geometry from N-body states with the two-body correction [E17 §5.5], and the
//! inverse problem: a pair set up at a distance for a given impact speed and angle (§6.6.3,
//! [E17 (6.79)–(6.101)] with the errata of decisions § Collisions).

use serde::{Deserialize, Serialize};

use super::{Body, CollisionError};
use crate::vec3::{add, cross, dot, norm, scale, sub};

/// Impact quantities at contact, consistent with the scaling laws (units of the call).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ImpactQuantities {
    /// Relative position impactor − target at the call (m or AU).
    pub r: [f64; 3],
    /// Relative velocity impactor − target at the call (m s⁻¹ or AU yr⁻¹).
    pub v: [f64; 3],
    /// |r| at the call.
    pub separation: f64,
    /// Contact distance r_tar + r_imp [E17 (5.2)].
    pub r_coll: f64,
    /// μ = G (m_tar + m_imp) [E17 (5.4)], m³ s⁻² or AU³ yr⁻².
    pub mu: f64,
    /// Impact speed at r_coll from two-body energy conservation.
    pub v_coll: f64,
    /// Mutual escape speed at contact, [E17 (5.3)].
    pub v_esc: f64,
    /// v∞² = |v|² − 2μ/|r| [E17 (5.6)]; negative for a bound pair.
    pub v_inf_sq: f64,
    /// b = |r × v| / (r_coll v_coll), clamped to [0, 1].
    pub b: f64,
    /// θ = asin b (rad).
    pub theta: f64,
    /// False when the pair overlaps and its bound orbit never gets out to r_coll.
    pub reaches_contact: bool,
}

/// Impact quantities of `target` and `impactor` with gravitational constant `g`. Bodies need not
/// be at exact contact: the relative two-body orbit is followed to r_coll [E17 §5.5].
///
/// Errors with [`CollisionError::NoContact`] when the bodies are apart and the orbit never
/// reaches contact (b > 1).
pub fn impact_quantities(
    target: &Body,
    impactor: &Body,
    g: f64,
) -> Result<ImpactQuantities, CollisionError> {
    let r = sub(impactor.x, target.x);
    let v = sub(impactor.v, target.v);
    let d = norm(r);
    let r_coll = target.radius + impactor.radius;
    let mu = g * (target.mass + impactor.mass);
    let v2 = dot(v, v);
    let h = norm(cross(r, v));
    let v_esc = (2.0 * mu / r_coll).sqrt();
    let v_inf_sq = if d > 0.0 {
        v2 - 2.0 * mu / d
    } else {
        f64::NEG_INFINITY
    };
    // Energy conservation to r_coll; at d = 0 the bodies coincide and the state is taken as
    // the contact state (nothing better is defined).
    let v_coll_sq = if d > 0.0 {
        v2 + 2.0 * mu * (1.0 / r_coll - 1.0 / d)
    } else {
        v2
    };
    let v_coll_sq = if v_inf_sq.is_finite() { v_coll_sq } else { v2 };
    let tangential_sq = h * h / (r_coll * r_coll);
    // b up to 1 + 1e-9 counts as grazing contact: exact-contact states carry round-off.
    let reaches = v_coll_sq * (1.0 + 2e-9) >= tangential_sq && v_coll_sq > 0.0;
    if !reaches && d > r_coll {
        let b = if v_coll_sq > 0.0 {
            h / (r_coll * v_coll_sq.sqrt())
        } else {
            f64::INFINITY
        };
        return Err(CollisionError::NoContact {
            separation: d,
            r_coll,
            b,
        });
    }
    let (v_coll, b) = if reaches {
        let vc = v_coll_sq.sqrt();
        (vc, (h / (r_coll * vc)).min(1.0))
    } else {
        // Overlapping pair whose bound orbit stays inside contact: it can only merge. Report
        // the speed it has and the angle of its motion relative to the line of centres.
        let vc = v2.sqrt();
        let b = if vc > 0.0 && d > 0.0 {
            (h / (d * vc)).min(1.0)
        } else {
            0.0
        };
        (vc, b)
    };
    Ok(ImpactQuantities {
        r,
        v,
        separation: d,
        r_coll,
        mu,
        v_coll,
        v_esc,
        v_inf_sq: if v_inf_sq.is_finite() {
            v_inf_sq
        } else {
            -v_esc * v_esc
        },
        b,
        theta: libm::asin(b),
        reaches_contact: reaches,
    })
}

/// Relative state (impactor − target) at distance `r0` on the incoming branch of the two-body
/// orbit that reaches contact `r_coll` with speed `v_coll` and impact parameter `b = sin θ`.
/// [E17 §6.6.3], [E17 (6.80)–(6.97)] with the errata: h = r_coll v_coll b (6.82/6.85), e² = 1 + 2εh²/μ²
/// (6.87); the orbit lies in the x–y plane with h along −z. Units: those of `mu` (G M).
pub fn setup_relative(
    mu: f64,
    r_coll: f64,
    v_coll: f64,
    b: f64,
    r0: f64,
) -> Result<([f64; 3], [f64; 3]), CollisionError> {
    let bad = |field: &str, value: f64, allowed: &'static str| CollisionError::InvalidInput {
        field: field.to_string(),
        value,
        allowed,
    };
    if !(mu.is_finite() && mu > 0.0) {
        return Err(bad("mu", mu, "finite and > 0"));
    }
    if !(r_coll.is_finite() && r_coll > 0.0) {
        return Err(bad("r_coll", r_coll, "finite and > 0"));
    }
    if !(v_coll.is_finite() && v_coll >= 0.0) {
        return Err(bad("v_coll", v_coll, "finite and >= 0"));
    }
    if !(0.0..=1.0).contains(&b) {
        return Err(bad("b", b, "[0, 1]"));
    }
    if !(r0.is_finite() && r0 >= r_coll) {
        return Err(bad("r0", r0, ">= r_coll"));
    }
    let eps = 0.5 * v_coll * v_coll - mu / r_coll; // 6.80
    let h = v_coll * r_coll * b; // 6.81, 6.82 with b = sin θ
    let v0_sq = 2.0 * (eps + mu / r0); // 6.84
    if v0_sq < 0.0 || v0_sq < (h / r0) * (h / r0) {
        // A bound orbit whose apocentre lies inside r0 cannot start there.
        return Err(bad("r0", r0, "<= apocentre of the bound orbit"));
    }
    let v0 = v0_sq.sqrt();
    if h == 0.0 {
        // Head-on [E17 §6.6.3]: along the principal axis, moving towards the target.
        return Ok(([r0, 0.0, 0.0], [-v0, 0.0, 0.0]));
    }
    // β0: flight-path angle from the local horizontal, cos β0 = h/(r0 v0) ([E17 (6.82)], [E17 (6.85)] errata).
    let beta0 = libm::acos((h / (r0 * v0)).min(1.0));
    let p = h * h / mu; // 6.86
    let e = (1.0 + 2.0 * eps * h * h / (mu * mu)).max(0.0).sqrt(); // 6.87 corrected
    let f_ref = if e > 1.0 {
        libm::acos(-1.0 / e)
    } else {
        std::f64::consts::PI
    }; // 6.91, 6.92
    let f0 = if e > 0.0 {
        libm::acos(((p / r0 - 1.0) / e).clamp(-1.0, 1.0))
    } else {
        0.0
    }; // 6.93
    let mut alpha = f0 - f_ref; // 6.94
    let mut gam = alpha - (std::f64::consts::FRAC_PI_2 + beta0); // 6.95
    if alpha < 0.0 {
        // [E17 §6.6.3]: reverse the sign of both angles.
        alpha = -alpha;
        gam = -gam;
    }
    let r = [r0 * libm::cos(alpha), r0 * libm::sin(alpha), 0.0]; // 6.96
    let v = [v0 * libm::cos(gam), v0 * libm::sin(gam), 0.0]; // 6.97
                                                             // r·v = −r0 v0 sin β0 ≤ 0 with or without the sign flip: the state is incoming.
    Ok((r, v))
}

/// A target–impactor pair about a centre of mass at `x_cm` moving with `v_cm`, with relative
/// state `(r, v)` (impactor − target), using the corrected factors of [E17 (6.98)–(6.101)]:
/// x_tar = x_cm − (m_imp/M) r, x_imp = x_cm + (m_tar/M) r.
pub fn setup_pair(
    target: (f64, f64),
    impactor: (f64, f64),
    rel: ([f64; 3], [f64; 3]),
    x_cm: [f64; 3],
    v_cm: [f64; 3],
) -> (Body, Body) {
    let (mt, rt) = target;
    let (mi, ri) = impactor;
    let m = mt + mi;
    let (r, v) = rel;
    let t = Body::new(
        mt,
        rt,
        sub(x_cm, scale(r, mi / m)),
        sub(v_cm, scale(v, mi / m)),
    );
    let i = Body::new(
        mi,
        ri,
        add(x_cm, scale(r, mt / m)),
        add(v_cm, scale(v, mt / m)),
    );
    (t, i)
}
