//! Leinhardt & Stewart (2012) scaling laws as adapted in [E17 §5.5], the
//! LS12 pieces the thesis uses without printing, and the graze-and-merge criterion
//! of Genda, Kokubo & Ida (2012) used by Stewart & Leinhardt (2012).
//!
//! Energies per unit mass (Q) are in the caller's units: J kg⁻¹ or AU² yr⁻².

use serde::{Deserialize, Serialize};

use super::{geometry::ImpactQuantities, Body, Params, Regime};
use std::f64::consts::PI;

/// Scaling-law diagnostics of one collision (Q in J kg⁻¹ or AU² yr⁻²).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ScalingResult {
    /// Interacting fraction of the impactor, [E17 (5.15)]/[E17 (5.16)].
    pub alpha: f64,
    /// Critical impact parameter r_tar/r_coll, [E17 (5.17)].
    pub b_crit: f64,
    /// b > b_crit.
    pub grazing: bool,
    /// Escape speed of the interacting mass, LS12 eq. 55 (D3: R′ at the target's density).
    pub v_esc_prime: f64,
    /// Q_R, [E17 (5.14)].
    pub q_r: f64,
    /// Q*_RD for γ = 1, [E17 (5.18)] with π (D1).
    pub q_rd_star_gamma1: f64,
    /// Q*_RD for this γ, [E17 (5.19)].
    pub q_rd_star: f64,
    /// Q*′_RD, [E17 (5.20)]; absent when nothing of the impactor interacts (b = 1).
    pub q_rd_star_prime: Option<f64>,
    /// Erosion onset Q_RE ([E17 (5.22)] generalised to any s); absent when Q*′ is.
    pub q_re: Option<f64>,
    /// Super-catastrophic onset Q_RS (1.8 Q*′ for the defaults); absent when Q*′ is.
    pub q_rs: Option<f64>,
    /// Q_R / Q*′_RD (0 when nothing interacts).
    pub q_ratio: f64,
    /// Genda et al. (2012) v_cr/v_esc, when the `sl2012` graze-and-merge test ran.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub v_cr_over_v_esc: Option<f64>,
    /// Reverse-impact quantities of the hit-and-run second remnant.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reverse: Option<ReverseImpact>,
    /// Largest-remnant mass from the regime's law, before the minimum-mass cut.
    pub m_lr_law: f64,
    /// Second-remnant mass from the regime's law, before the minimum-mass cut.
    pub m_slr_law: f64,
}

/// The hit-and-run reverse impact (LS12 eqs. 46–50, decision D10): the impactor is hit by the
/// target material that intersects its path.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ReverseImpact {
    /// Target mass in the impactor's path, ρ_tar A_int L_int (kg or M_sun).
    pub m_interact: f64,
    /// γ_rev = m_interact / m_imp.
    pub gamma: f64,
    /// Q_R of the reverse impact.
    pub q_r: f64,
    /// Q*′_RD of the reverse impact (head-on: α_rev = 1).
    pub q_rd_star_prime: f64,
    /// Q_R / Q*′_RD of the reverse impact.
    pub q_ratio: f64,
}

/// How the largest remnant's radius is set (D5).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum LrRadius {
    /// Bulk density of both bodies together, M/(V_tar + V_imp).
    Combined,
    /// The target, unchanged (hit-and-run).
    Target,
}

/// What the placement step builds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Plan {
    pub regime: Regime,
    /// Largest-remnant mass; `None` means "all the mass" (exact, no round-off).
    pub m_lr: Option<f64>,
    pub m_slr: f64,
    pub lr_radius: LrRadius,
}

impl Plan {
    pub(crate) fn merge() -> Self {
        Plan {
            regime: Regime::PerfectMerge,
            m_lr: None,
            m_slr: 0.0,
            lr_radius: LrRadius::Combined,
        }
    }
}

pub(crate) struct Evaluation {
    pub result: ScalingResult,
    pub plan: Plan,
}

/// α of [E17 (5.15)] with the full-interaction branch of [E17 (5.16)] (l ≥ 2 r_imp), in [0, 1].
pub fn interacting_fraction(r_coll: f64, r_imp: f64, b: f64) -> f64 {
    let l = r_coll * (1.0 - b);
    if l >= 2.0 * r_imp {
        return 1.0;
    }
    (l * l * (3.0 * r_imp - l) / (4.0 * r_imp * r_imp * r_imp)).clamp(0.0, 1.0)
}

/// Q*_RD for an equal-mass head-on impact, [E17 (5.18)] with π (D1, LS12 eq. 28):
/// c* (4/5) π ρ₁ G R_C1², R_C1 the radius of `m_tot` at density ρ₁.
pub fn q_rd_star_gamma1(m_tot: f64, rho1: f64, g: f64, c_star: f64) -> f64 {
    let r_c1 = libm::cbrt(3.0 * m_tot / (4.0 * PI * rho1));
    c_star * 0.8 * PI * rho1 * g * r_c1 * r_c1
}

/// The γ factor of [E17 (5.19)], ((γ+1)²/(4γ))^(2/(3μ̄) − 1); symmetric in γ ↔ 1/γ.
pub fn gamma_factor(gamma: f64, mu_bar: f64) -> f64 {
    if gamma == 1.0 {
        return 1.0;
    }
    libm::pow(
        (gamma + 1.0) * (gamma + 1.0) / (4.0 * gamma),
        2.0 / (3.0 * mu_bar) - 1.0,
    )
}

/// (m′_r/m_r)^(2 − 3μ̄/2), the inverse of the oblique factor of [E17 (5.20)], so that
/// Q_R/Q*′_RD = (Q_R/Q*_RD) × this, finite (zero) when nothing interacts.
pub fn inverse_angle_factor(m_r: f64, m_r_prime: f64, mu_bar: f64) -> f64 {
    if m_r_prime == m_r {
        return 1.0; // α = 1: skips the pow on the common non-grazing path.
    }
    libm::pow(m_r_prime / m_r, 2.0 - 1.5 * mu_bar)
}

/// M_lr/M_tot of the universal law, [E17 (5.21)]: −s (q − 1) + ½, q = Q_R/Q*′_RD.
pub fn universal_lr_fraction(q: f64, s: f64) -> f64 {
    -s * (q - 1.0) + 0.5
}

/// q = Q_R/Q*′_RD where [E17 (5.21)] gives M_lr/M_tot = `fraction` ([E17 (5.22)] at m_tar/M, the
/// super-catastrophic onset at 0.1).
pub fn q_at_lr_fraction(fraction: f64, s: f64) -> f64 {
    1.0 + (0.5 - fraction) / s
}

/// q = Q_RE/Q*′_RD, the erosion onset where [E17 (5.21)] gives M_lr = m_tar ([E17 (5.22)] for s = ½:
/// 2γ/(γ+1)). Written as ((2s−1) m_tar + (2s+1) m_imp)/(2s M) to avoid cancellation at small γ.
pub fn q_erosion(m_tar: f64, m_imp: f64, s: f64) -> f64 {
    ((2.0 * s - 1.0) * m_tar + (2.0 * s + 1.0) * m_imp) / (2.0 * s * (m_tar + m_imp))
}

/// M_lr/M_tot of the super-catastrophic power law, LS12 eq. 44: f_sc (q/q_S)^η.
pub fn supercat_lr_fraction(q: f64, q_s: f64, f_sc: f64, eta: f64) -> f64 {
    f_sc * libm::pow(q / q_s, eta)
}

/// M_slr/M_tot of [E17 (5.23)] (thesis form): (3 − β)(1 − N_lr M_lr/M_tot)/(N_slr β).
pub fn slr_fraction(lr_fraction: f64, p: &Params) -> f64 {
    (3.0 - p.beta) * (1.0 - p.n_lr * lr_fraction) / (p.n_slr * p.beta)
}

/// Genda et al. (2012) critical speed v_cr/v_esc for graze-and-merge (decision D13):
/// c₁ΓΘ^{5/2} + c₂Γ + c₃Θ^{5/2} + c₄, Γ = ((M₁−M₂)/(M₁+M₂))², Θ = 1 − b.
pub fn graze_merge_critical_velocity(m_tar: f64, m_imp: f64, b: f64) -> f64 {
    const C1: f64 = 2.43;
    const C2: f64 = -0.0408;
    const C3: f64 = 1.86;
    const C4: f64 = 1.08;
    let big_gamma = ((m_tar - m_imp) / (m_tar + m_imp)).powi(2);
    let theta = 1.0 - b;
    let t52 = theta * theta * theta.sqrt();
    C1 * big_gamma * t52 + C2 * big_gamma + C3 * t52 + C4
}

/// Mass of the target in the impactor's path (LS12 eqs. 46–50, decision D10) with the
/// density factor the dimensions need: ρ_tar A_int L_int, capped at the target mass.
pub fn interacting_target_mass(m_tar: f64, r_tar: f64, r_imp: f64, b: f64) -> f64 {
    let r_coll = r_tar + r_imp;
    let l = (r_coll * (1.0 - b)).clamp(0.0, 2.0 * r_imp.min(r_tar));
    let phi = 2.0 * libm::acos(((l - r_imp) / r_imp).clamp(-1.0, 1.0));
    let a_int = r_imp * r_imp * (PI - (phi - libm::sin(phi)) / 2.0);
    let chord_sq = r_tar * r_tar - (r_tar - l / 2.0) * (r_tar - l / 2.0);
    let l_int = 2.0 * chord_sq.max(0.0).sqrt();
    let rho_tar = m_tar / (4.0 / 3.0 * PI * r_tar * r_tar * r_tar);
    (rho_tar * a_int.max(0.0) * l_int).min(m_tar)
}

/// Evaluates the LS12 regime and the remnant masses [E17 §5.5]. `rho1` and `g` in the call's
/// units; `graze_merge` enables the `sl2012` regime.
pub(crate) fn evaluate(
    target: &Body,
    impactor: &Body,
    iq: &ImpactQuantities,
    g: f64,
    rho1: f64,
    p: &Params,
    graze_merge: bool,
) -> Evaluation {
    let (mt, mi) = (target.mass, impactor.mass);
    let (rt, ri) = (target.radius, impactor.radius);
    let m_tot = mt + mi;
    let gamma = mi / mt;
    let b = iq.b;
    let v = iq.v_coll;

    let alpha = interacting_fraction(iq.r_coll, ri, b);
    let m_imp_prime = alpha * mi;
    let m_r = mt * mi / m_tot;
    let m_r_prime = mt * m_imp_prime / (mt + m_imp_prime);
    // D3 (LS12 eq. 55): R′ is the radius of M′ at the target's bulk density (or at ρ₁).
    let m_prime = mt + m_imp_prime;
    let r_prime = match p.v_esc_prime_density {
        super::VEscPrimeDensity::Target => rt * libm::cbrt(m_prime / mt),
        super::VEscPrimeDensity::Rho1 => libm::cbrt(3.0 * m_prime / (4.0 * PI * rho1)),
    };
    let v_esc_prime = (2.0 * g * m_prime / r_prime).sqrt();
    let b_crit = rt / iq.r_coll;
    let grazing = b > b_crit;

    let q_r = 0.5 * m_r * v * v / m_tot;
    let q1 = q_rd_star_gamma1(m_tot, rho1, g, p.c_star);
    let q_star = q1 * gamma_factor(gamma, p.mu_bar);
    let inv_angle = inverse_angle_factor(m_r, m_r_prime, p.mu_bar);
    let q_ratio = q_r / q_star * inv_angle;
    let q_prime = if inv_angle > 0.0 {
        Some(q_star / inv_angle)
    } else {
        None
    };
    let q_e = q_erosion(mt, mi, p.s);
    let q_s = q_at_lr_fraction(p.supercat_lr_fraction, p.s);

    let mut result = ScalingResult {
        alpha,
        b_crit,
        grazing,
        v_esc_prime,
        q_r,
        q_rd_star_gamma1: q1,
        q_rd_star: q_star,
        q_rd_star_prime: q_prime,
        q_re: q_prime.map(|q| q * q_e),
        q_rs: q_prime.map(|q| q * q_s),
        q_ratio,
        v_cr_over_v_esc: None,
        reverse: None,
        m_lr_law: m_tot,
        m_slr_law: 0.0,
    };

    let plan = if v < v_esc_prime {
        Plan::merge()
    } else if q_ratio > q_s {
        let m_lr = m_tot * supercat_lr_fraction(q_ratio, q_s, p.supercat_lr_fraction, p.eta);
        Plan {
            regime: Regime::SuperCatastrophic,
            m_lr: Some(m_lr),
            m_slr: 0.0,
            lr_radius: LrRadius::Combined,
        }
    } else if q_ratio < q_e && grazing {
        let v_cr = if graze_merge {
            Some(graze_merge_critical_velocity(mt, mi, b))
        } else {
            None
        };
        result.v_cr_over_v_esc = v_cr;
        match v_cr {
            Some(vc) if v / iq.v_esc < vc => Plan {
                regime: Regime::GrazeAndMerge,
                m_lr: None,
                m_slr: 0.0,
                lr_radius: LrRadius::Combined,
            },
            _ => {
                let (m_slr, rev) = hit_and_run_slr(target, impactor, b, v, g, rho1, p);
                result.reverse = rev;
                Plan {
                    regime: Regime::HitAndRun,
                    m_lr: Some(mt),
                    m_slr,
                    lr_radius: LrRadius::Target,
                }
            }
        }
    } else {
        let f_lr = universal_lr_fraction(q_ratio, p.s).min(1.0);
        let m_lr = m_tot * f_lr;
        let m_slr = (m_tot * slr_fraction(f_lr, p)).clamp(0.0, m_tot - m_lr);
        Plan {
            regime: Regime::Disruption,
            m_lr: Some(m_lr),
            m_slr,
            lr_radius: LrRadius::Combined,
        }
    };
    result.m_lr_law = plan.m_lr.unwrap_or(m_tot);
    result.m_slr_law = plan.m_slr;
    Evaluation { result, plan }
}

/// Second remnant of a hit-and-run from the LS12 reverse impact (decision D10), capped at m_imp.
/// Decision: the reverse impact is head-on (α_rev = 1), because the interacting mass already
/// encodes the geometry; Q*_RD of [E17 (5.18)] uses the reverse pair's total mass.
fn hit_and_run_slr(
    target: &Body,
    impactor: &Body,
    b: f64,
    v: f64,
    g: f64,
    rho1: f64,
    p: &Params,
) -> (f64, Option<ReverseImpact>) {
    let mi = impactor.mass;
    let m_int = interacting_target_mass(target.mass, target.radius, impactor.radius, b);
    if m_int <= 0.0 {
        return (mi, None);
    }
    let m_tot = mi + m_int;
    let gamma = m_int / mi;
    let mu_rev = m_int * mi / m_tot;
    let q_r = 0.5 * mu_rev * v * v / m_tot;
    let q_star = q_rd_star_gamma1(m_tot, rho1, g, p.c_star) * gamma_factor(gamma, p.mu_bar);
    let q = q_r / q_star;
    let q_s = q_at_lr_fraction(p.supercat_lr_fraction, p.s);
    let frac = if q > q_s {
        supercat_lr_fraction(q, q_s, p.supercat_lr_fraction, p.eta)
    } else {
        universal_lr_fraction(q, p.s)
    };
    let m_slr = (m_tot * frac).clamp(0.0, mi);
    let rev = ReverseImpact {
        m_interact: m_int,
        gamma,
        q_r,
        q_rd_star_prime: q_star,
        q_ratio: q,
    };
    (m_slr, Some(rev))
}
