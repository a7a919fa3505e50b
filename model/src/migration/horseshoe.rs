//! Horseshoe-region time scales for the saturation and the isothermal/adiabatic blend
//! ([E17 (3.30)–(3.32)], "according to Dittkrist et al. 2014"; the formulas are the standard
//! ones of the saturation literature, decision M5). Everything here is cgs:
//! lengths in cm, times in s, ν and χ in cm² s⁻¹.

use crate::units::SIGMA_SB_CGS;

/// Horseshoe half-width coefficient for softening b/h = 0.4 (Paardekooper et al. 2011).
pub const XS_COEFF: f64 = 1.1;

/// Local state the time scales need (cgs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Site {
    /// Orbital radius a, cm.
    pub a: f64,
    /// Keplerian angular frequency Ω_k, s⁻¹.
    pub omega: f64,
    /// Planet/star mass ratio q.
    pub q: f64,
    /// Aspect ratio h = H/a.
    pub h: f64,
    /// Kinematic viscosity ν, cm² s⁻¹.
    pub nu: f64,
    /// Gas surface density Σ_g, g cm⁻².
    pub sigma: f64,
    /// Midplane temperature, K.
    pub t: f64,
    /// Midplane density, g cm⁻³.
    pub rho: f64,
    /// Isothermal sound speed, cm s⁻¹.
    pub c_s: f64,
    /// Rosseland opacity at the midplane, cm² g⁻¹.
    pub kappa: f64,
    /// Adiabatic index γ.
    pub gamma: f64,
}

impl Site {
    /// Horseshoe half-width x_s = 1.1 a √(q/h), cm.
    pub fn x_s(&self) -> f64 {
        XS_COEFF * self.a * libm::sqrt(self.q / self.h)
    }

    /// Libration time τ_lib = 8π a/(3 Ω x_s), s: the horseshoe period at the separatrix.
    pub fn tau_lib(&self) -> f64 {
        8.0 * std::f64::consts::PI * self.a / (3.0 * self.omega * self.x_s())
    }

    /// U-turn time τ_uturn ≈ h τ_lib, s (Baruteau & Masset 2008).
    pub fn tau_uturn(&self) -> f64 {
        self.h * self.tau_lib()
    }

    /// Viscous diffusion time across the horseshoe, τ_visc = x_s²/ν, s (∞ for ν = 0).
    pub fn tau_visc(&self) -> f64 {
        let xs = self.x_s();
        xs * xs / self.nu
    }

    /// Radiative thermal diffusivity χ = 16 γ(γ−1) σ T⁴/(3 κ ρ² H² Ω²), cm² s⁻¹; the
    /// factor 16 (not PBK11's printed 4) after Bitsch & Kley (2011).
    pub fn chi(&self) -> f64 {
        let g = self.gamma;
        let t2 = self.t * self.t;
        let hw = self.c_s; // H Ω = c_s
        16.0 * g * (g - 1.0) * SIGMA_SB_CGS * t2 * t2
            / (3.0 * self.kappa * self.rho * self.rho * hw * hw)
    }

    /// Thermal diffusion time across the horseshoe, x_s²/χ, s.
    pub fn tau_cool_diffusion(&self) -> f64 {
        let xs = self.x_s();
        xs * xs / self.chi()
    }

    /// Radiative cooling time of the gas column, Σ c_v T τ_eff/(2σT⁴), s, with
    /// τ_eff = 3τ/8 + √3/4 + 1/(4τ) and τ = κΣ/2 (Hubeny 1990), which holds in both the
    /// optically thick and thin limits. c_v = c_s²/((γ−1)T) per unit mass.
    pub fn tau_cool_radiative(&self) -> f64 {
        let tau = 0.5 * self.kappa * self.sigma;
        let tau_eff = 0.375 * tau + 0.25 * libm::sqrt(3.0) + 0.25 / tau;
        let cv_t = self.c_s * self.c_s / (self.gamma - 1.0); // c_v T
        let t2 = self.t * self.t;
        self.sigma * cv_t * tau_eff / (2.0 * SIGMA_SB_CGS * t2 * t2)
    }

    /// PBK11 Q = 2χ/(3 h³ a² Ω).
    pub fn q_thermal(&self) -> f64 {
        2.0 * self.chi() / (3.0 * self.h * self.h * self.h * self.a * self.a * self.omega)
    }
}

/// Effective adiabatic index of PBK11 (their eq. 45) for thermal
/// parameter Q ≥ 0: γ at Q = 0, 1 as Q → ∞. The inner root is written as
/// 2(A−1)/(√A+1), with A−1 expanded, to avoid cancellation at small Q.
pub fn gamma_eff(gamma: f64, q: f64) -> f64 {
    if q == 0.0 {
        return gamma;
    }
    if q.is_infinite() {
        return 1.0;
    }
    let gq = gamma * q;
    // A − 1 = (γ²Q² + 1)² − 1 − 16Q²(γ−1), expanded so that it is exact at small Q.
    let g2 = gamma * gamma;
    let a_minus_1 = q * q * (g2 * g2 * q * q + 2.0 * g2 - 16.0 * (gamma - 1.0));
    // 2√A + 2γ²Q² − 2 = 2(√A − 1) + 2γ²Q², with √A − 1 = (A − 1)/(√A + 1).
    let root_a = libm::sqrt(1.0 + a_minus_1);
    let inner = (2.0 * a_minus_1 / (root_a + 1.0) + 2.0 * gq * gq).max(0.0);
    2.0 * q * gamma / (gq + 0.5 * libm::sqrt(inner))
}

/// PBK11 diffusion parameters (p_ν, p_χ) with the γ_eff-dependent half-width
/// x_s/a = 1.1 γ_eff^(−1/4) √(q/h).
pub fn pbk11_p(site: &Site, gamma_eff: f64) -> (f64, f64) {
    let xs = XS_COEFF / libm::sqrt(libm::sqrt(gamma_eff)) * libm::sqrt(site.q / site.h);
    let num = site.a * site.a * site.omega * xs * xs * xs / (2.0 * std::f64::consts::PI);
    let p_nu = 2.0 / 3.0 * libm::sqrt(num / site.nu);
    let p_chi = libm::sqrt(num / site.chi());
    (p_nu, p_chi)
}
