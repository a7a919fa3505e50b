//! Disc–planet interaction: migration and damping time scales for one planet
//! ([E17 §3.3], [E17 (3.25)–(3.42)], issue 6).
//!
//! [`timescales`] returns τ_mig (= τ_a), τ_e and τ_i in yr for the N-body forces
//! ([`crate::nbody::Damping`] convention: τ_a > 0 inward, a ∝ e^(−t/τ); +∞ = no force):
//! - type I ([`torque`]): Paardekooper torques with the thesis' isothermal/adiabatic blend
//!   and saturation driven by the horseshoe time scales of [`horseshoe`] (default), or
//!   the full PBK11 formula, or the Tanaka et al. (2002) isothermal limit;
//! - gap opening by Crida et al. (2006) ([`gap`]) switches to type II ([`type2`]);
//! - damping ([`damping`]): Cresswell & Nelson (2008) in type I by default, Fogg & Nelson
//!   (2007) as an option, and |τ_mig|/10 in type II (the thesis' fix [E17 §4.4]).
//!
//! Units: the API takes AU, M_sun and the disc's cgs [`crate::disc::Local`]; internally
//! cgs; times are returned in Gaussian years ([`crate::units::YEAR_S`]). Stateless: the
//! regime is decided afresh at every call (no hysteresis, decision M9).

pub mod damping;
pub mod gap;
pub mod horseshoe;
pub mod torque;
pub mod type2;

#[cfg(test)]
mod tests;

use crate::disc::{opacity, Local};
use crate::units::{AU_CM, G_CGS, M_SUN_G, YEAR_S};
use crate::validation::{check, Invalid};
pub use damping::DampingModel;
pub use gap::GapCoefficient;
use horseshoe::Site;
use serde::{Deserialize, Serialize};

/// Which type I torque formula is used.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TorqueModel {
    /// Thesis (3.29)–(3.34): Paardekooper et al. (2010) totals, blended by
    /// z(τ_cool/τ_uturn) and saturated by τ_visc/τ_lib (Dittkrist et al. 2014). Default.
    #[default]
    Thesis,
    /// Paardekooper, Baruteau & Kley (2011) with F, G, K saturation functions.
    Pbk11,
    /// Linear isothermal 3D torque of Tanaka, Takeuchi & Ward (2002), no corotation
    /// saturation: the validation limit.
    #[serde(rename = "tanaka_2002")]
    Tanaka2002,
}

/// Which cooling time enters s₁ = τ_cool/τ_uturn of the thesis blend.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CoolingModel {
    /// Radiative diffusion across the horseshoe, x_s²/χ (PBK11's thermal time). Default.
    #[default]
    Diffusion,
    /// Radiative cooling of the gas column, Σ c_v T τ_eff/(2σT⁴).
    Radiative,
}

/// Migration parameters.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Params {
    /// Adiabatic index γ of the disc gas (dimensionless), in (1, 5/3]; 1.4 for H₂.
    pub gamma: f64,
    /// Type I torque formula.
    pub torque: TorqueModel,
    /// Cooling time of the blend (only for [`TorqueModel::Thesis`]).
    pub cooling: CoolingModel,
    /// Coefficient of the gap criterion's first term.
    pub gap: GapCoefficient,
    /// Type I damping prescription.
    pub damping: DampingModel,
    /// Fogg & Nelson efficiency Q_e (dimensionless), in (0, 10]; thesis 0.1.
    pub q_e: f64,
}

impl Default for Params {
    fn default() -> Self {
        Params {
            gamma: 1.4,
            torque: TorqueModel::Thesis,
            cooling: CoolingModel::Diffusion,
            gap: GapCoefficient::Crida2006,
            damping: DampingModel::CresswellNelson2008,
            q_e: 0.1,
        }
    }
}

impl Params {
    /// Checks every parameter against its allowed range.
    pub fn validate(&self) -> Result<(), Invalid> {
        check(
            "migration.gamma",
            self.gamma,
            self.gamma > 1.0 && self.gamma <= 5.0 / 3.0,
            "(1, 5/3]",
        )?;
        check(
            "migration.q_e",
            self.q_e,
            self.q_e > 0.0 && self.q_e <= 10.0,
            "(0, 10]",
        )
    }
}

/// One planet and the disc at its position.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Input {
    /// Planet total mass m_t (core + envelope), M_sun.
    pub m_planet: f64,
    /// Stellar mass, M_sun.
    pub m_star: f64,
    /// Semi-major axis, AU.
    pub a: f64,
    /// Eccentricity.
    pub e: f64,
    /// Inclination to the disc midplane, rad.
    pub i: f64,
    /// Disc conditions at `a` (cgs; the viscosity ν there is the one used throughout).
    pub local: Local,
}

impl Input {
    /// Checks the planet and disc values.
    pub fn validate(&self) -> Result<(), Invalid> {
        let l = &self.local;
        check(
            "planet.mass",
            self.m_planet,
            self.m_planet > 0.0 && self.m_planet <= 0.1,
            "(0, 0.1] M_sun",
        )?;
        check(
            "star.mass",
            self.m_star,
            self.m_star > 0.0 && self.m_star <= 100.0,
            "(0, 100] M_sun",
        )?;
        check(
            "planet.a",
            self.a,
            self.a > 0.0 && self.a <= 1e5,
            "(0, 1e5] AU",
        )?;
        check("planet.e", self.e, self.e >= 0.0 && self.e < 1.0, "[0, 1)")?;
        check(
            "planet.i",
            self.i,
            self.i >= 0.0 && self.i <= std::f64::consts::PI,
            "[0, π] rad",
        )?;
        check(
            "disc.sigma_g",
            l.sigma_g,
            l.sigma_g >= 0.0,
            "[0, ∞) g cm^-2",
        )?;
        check("disc.t_mid", l.t_mid, l.t_mid > 0.0, "(0, ∞) K")?;
        check("disc.h", l.h, l.h > 0.0, "(0, ∞) cm")?;
        check("disc.c_s", l.c_s, l.c_s > 0.0, "(0, ∞) cm s^-1")?;
        check("disc.nu", l.nu, l.nu >= 0.0, "[0, ∞) cm^2 s^-1")?;
        check(
            "disc.rho_mid",
            l.rho_mid,
            l.rho_mid >= 0.0,
            "[0, ∞) g cm^-3",
        )?;
        check("disc.dlnsigma_dlnr", l.dlnsigma_dlnr, true, "finite")?;
        check("disc.dlnt_dlnr", l.dlnt_dlnr, true, "finite")
    }
}

/// Migration regime.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Regime {
    /// Embedded planet, torque-driven (Crida P ≥ 1).
    TypeI,
    /// Gap opened (Crida P < 1), locked to the viscous inflow.
    TypeII,
}

/// Result of [`timescales`]. Times in yr; +∞ means no migration/damping (JSON cannot
/// hold ∞: serialise [`Timescales::damping`] there instead).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Timescales {
    /// τ_mig = −a/ȧ, yr; > 0 inward, < 0 outward (3.25).
    pub tau_a: f64,
    /// τ_e = −e/ė, yr (> 0).
    pub tau_e: f64,
    /// τ_i = −i/i̇, yr (> 0).
    pub tau_i: f64,
    /// Regime the planet is in.
    pub regime: Regime,
    /// Crida gap parameter P (dimensionless); type II when P < 1.
    pub gap_parameter: f64,
    /// Type I torque Γ/Γ₀ (dimensionless); 0 in type II or without gas.
    pub torque: f64,
}

impl Timescales {
    /// The N-body disc-force time scales (infinite ones switched off).
    pub fn damping(&self) -> crate::nbody::Damping {
        let some = |t: f64| t.is_finite().then_some(t);
        crate::nbody::Damping {
            tau_a: some(self.tau_a),
            tau_e: some(self.tau_e),
            tau_i: some(self.tau_i),
            inner_edge: None,
        }
    }
}

/// Dimensionless and cgs quantities at the planet shared by all parts.
struct Local0 {
    site: Site,
    /// M⋆ in g.
    m_star: f64,
    /// −d ln Σ/d ln r and −d ln T/d ln r (3.28).
    alpha: f64,
    beta: f64,
}

fn local0(input: &Input, params: &Params) -> Local0 {
    let l = &input.local;
    let a = input.a * AU_CM;
    let m_star = input.m_star * M_SUN_G;
    let omega = libm::sqrt(G_CGS * m_star / (a * a * a));
    let kappa = if l.rho_mid > 0.0 {
        opacity::kappa(l.rho_mid, l.t_mid)
    } else {
        f64::INFINITY
    };
    Local0 {
        site: Site {
            a,
            omega,
            q: input.m_planet / input.m_star,
            h: l.h / a,
            nu: l.nu,
            sigma: l.sigma_g,
            t: l.t_mid,
            rho: l.rho_mid,
            c_s: l.c_s,
            kappa,
            gamma: params.gamma,
        },
        m_star,
        alpha: -l.dlnsigma_dlnr,
        beta: -l.dlnt_dlnr,
    }
}

/// The dimensionless ratios behind the type I torque, for diagnostics and track output.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Type1Details {
    /// s₁ = τ_cool/τ_uturn of the thesis blend (selected [`CoolingModel`]).
    pub s1: f64,
    /// s₂ = τ_visc/τ_lib of the thesis saturation.
    pub s2: f64,
    /// Isothermal weight z (3.32).
    pub z: f64,
    /// PBK11 effective adiabatic index γ_eff (dimensionless).
    pub gamma_eff: f64,
    /// PBK11 viscous diffusion parameter p_ν (dimensionless).
    pub p_nu: f64,
    /// PBK11 thermal diffusion parameter p_χ (dimensionless).
    pub p_chi: f64,
    /// Horseshoe half-width x_s = 1.1 a √(q/h), AU.
    pub x_s: f64,
}

/// The saturation and blend ratios at the planet (dimensionless, x_s in AU); needs Σ_g > 0.
pub fn type1_details(input: &Input, params: &Params) -> Result<Type1Details, Invalid> {
    params.validate()?;
    input.validate()?;
    let l0 = local0(input, params);
    let s = &l0.site;
    let (s1, s2) = thesis_ratios(s, params);
    let gamma_eff = horseshoe::gamma_eff(params.gamma, s.q_thermal());
    let (p_nu, p_chi) = horseshoe::pbk11_p(s, gamma_eff);
    Ok(Type1Details {
        s1,
        s2,
        z: torque::isothermal_weight(s1),
        gamma_eff,
        p_nu,
        p_chi,
        x_s: s.x_s() / AU_CM,
    })
}

fn thesis_ratios(s: &Site, params: &Params) -> (f64, f64) {
    let tau_cool = match params.cooling {
        CoolingModel::Radiative => s.tau_cool_radiative(),
        CoolingModel::Diffusion => s.tau_cool_diffusion(),
    };
    (tau_cool / s.tau_uturn(), s.tau_visc() / s.tau_lib())
}

/// Type I torque Γ/Γ₀ (dimensionless) at the planet for the selected [`TorqueModel`].
/// Needs Σ_g > 0 (the thermal time scales divide by ρ).
pub fn type1_torque(input: &Input, params: &Params) -> Result<f64, Invalid> {
    params.validate()?;
    input.validate()?;
    let l0 = local0(input, params);
    Ok(type1_torque_at(&l0, params))
}

fn type1_torque_at(l0: &Local0, params: &Params) -> f64 {
    let s = &l0.site;
    match params.torque {
        TorqueModel::Tanaka2002 => torque::tanaka2002(l0.alpha),
        TorqueModel::Thesis => {
            let (s1, s2) = thesis_ratios(s, params);
            torque::thesis(l0.alpha, l0.beta, params.gamma, s1, s2).total
        }
        TorqueModel::Pbk11 => {
            let g_eff = horseshoe::gamma_eff(params.gamma, s.q_thermal());
            let (p_nu, p_chi) = horseshoe::pbk11_p(s, g_eff);
            torque::pbk11(l0.alpha, l0.beta, params.gamma, g_eff, p_nu, p_chi)
        }
    }
}

/// Migration and damping time scales of one planet (yr).
///
/// Errors name the first out-of-range field of `params` or `input`. At Σ_g = 0 (and in
/// the limit Σ_g → 0) every time scale is +∞; the result is never NaN.
pub fn timescales(input: &Input, params: &Params) -> Result<Timescales, Invalid> {
    params.validate()?;
    input.validate()?;
    let l0 = local0(input, params);
    let s = &l0.site;
    let gap_parameter = gap::crida_parameter(params.gap, s.h, s.q, s.nu / (s.a * s.a * s.omega));
    let regime = if gap_parameter < 1.0 {
        Regime::TypeII
    } else {
        Regime::TypeI
    };
    let none = Timescales {
        tau_a: f64::INFINITY,
        tau_e: f64::INFINITY,
        tau_i: f64::INFINITY,
        regime,
        gap_parameter,
        torque: 0.0,
    };
    if s.sigma <= 0.0 || s.rho <= 0.0 {
        return Ok(none);
    }
    Ok(match regime {
        Regime::TypeII => {
            let m_t = input.m_planet * M_SUN_G;
            let tau = type2::tau_mig(s.a, s.nu, s.sigma, m_t) / YEAR_S;
            let d = damping::type2(tau);
            Timescales {
                tau_a: tau,
                tau_e: d,
                tau_i: d,
                ..none
            }
        }
        Regime::TypeI => {
            let g = type1_torque_at(&l0, params);
            // (3.27): τ_mig,0 = −½ (h²/q)(M⋆/(Σa²)) Ω⁻¹ and τ_mig,1 = τ_mig,0 Γ₀/Γ.
            let disc_ratio = s.sigma * s.a * s.a / l0.m_star;
            let inv_omega_yr = 1.0 / (s.omega * YEAR_S);
            let tau0 = -0.5 * s.h * s.h / (s.q * disc_ratio) * inv_omega_yr;
            let tau_a = if g == 0.0 || !tau0.is_finite() {
                f64::INFINITY
            } else {
                tau0 / g
            };
            let tw = damping::t_wave(s.q, disc_ratio, s.h, inv_omega_yr);
            let (tau_e, tau_i) = match params.damping {
                DampingModel::CresswellNelson2008 => {
                    damping::cresswell_nelson(tw, input.e, input.i, s.h)
                }
                DampingModel::FoggNelson2007 => {
                    let t = damping::fogg_nelson(tw, input.e, s.h, params.q_e);
                    (t, t)
                }
            };
            Timescales {
                tau_a,
                tau_e,
                tau_i,
                torque: g,
                ..none
            }
        }
    })
}
