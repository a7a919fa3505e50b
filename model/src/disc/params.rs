//! Disc parameters, their defaults and the initial gas profile (3.1)–(3.2).

use super::thermal::{Irradiation, ThermalParams};
use crate::units::{AU_CM, M_SUN_G, R_SUN_CM};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Reference radius r₀ of (3.1), AU.
pub const R0_AU: f64 = 5.2;

/// How midplane temperatures are obtained during the evolution.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ThermalMode {
    /// The vertical structure of [E17 App. A] tabulated in (r, Σ) and interpolated
    /// (the thesis' method; decision DI26).
    Table,
    /// The vertical structure solved in every cell at every step (slow: for checks).
    Direct,
    /// The one-zone closure (decision DI8), tabulated at the cell centres (DI13).
    OneZone,
}

/// Disc parameters. Units are given per field.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DiscParams {
    /// Stellar mass, M_sun.
    pub m_star: f64,
    /// Initial gas mass used in (3.2) to fix Σ₀, M_sun.
    pub mass: f64,
    /// Exponential cut-off radius of (3.1), AU.
    pub r_cutoff: f64,
    /// Power-law index β of (3.1) (dimensionless, < 2).
    pub beta: f64,
    /// Inner edge of the gas disc and of the grid, AU.
    pub r_in: f64,
    /// Outer edge of the grid, AU.
    pub r_out: f64,
    /// Number of grid cells.
    pub n_cells: usize,
    /// Viscosity parameter α_vis.
    pub alpha: f64,
    /// Dust-to-gas ratio f_D/G of (3.3) (thesis pair: 0.01 with ×1 / ×4, decision DI30).
    pub dust_to_gas: f64,
    /// Solids enhancement f_R/I inside the ice line, (3.4).
    pub ice_factor_inside: f64,
    /// Solids enhancement f_R/I outside the ice line, (3.4).
    pub ice_factor_outside: f64,
    /// Water condensation temperature for the ice line, K.
    pub t_ice: f64,
    /// External photo-evaporation Σ̇_wind per unit area beyond `wind_radius`,
    /// g cm⁻² yr⁻¹ (decision DI28).
    pub wind_sigma_dot: f64,
    /// Radius beyond which the external wind acts (gravitational radius R_g), AU.
    pub wind_radius: f64,
    /// Ionising photon rate of the star for internal EUV photo-evaporation, s⁻¹ (0 = off).
    pub euv_photon_rate: f64,
    /// Stellar irradiation (A.8) on or off.
    pub irradiation: bool,
    /// Stellar effective temperature for (A.8), K.
    pub t_star: f64,
    /// Stellar radius for (A.8), R_sun.
    pub r_star: f64,
    /// Mean molecular weight μ.
    pub mu: f64,
    /// Background temperature T_b, K.
    pub t_background: f64,
    /// Thermal-structure method.
    pub thermal: ThermalMode,
    /// One-zone table nodes per decade in Σ (for [`ThermalMode::OneZone`]).
    pub table_per_decade: usize,
    /// Largest time step, yr.
    pub dt_max: f64,
    /// First time step, yr (steps then grow by 25 % per step up to `dt_max`).
    pub dt_initial: f64,
    /// Planetesimal radius, m.
    pub planetesimal_radius: f64,
    /// Planetesimal bulk density, g cm⁻³.
    pub planetesimal_density: f64,
}

impl Default for DiscParams {
    /// The issue-5 example disc with the documented defaults (decisions DI1–DI23).
    fn default() -> Self {
        DiscParams {
            m_star: 1.0,
            mass: 0.05,
            r_cutoff: 50.0,
            beta: 0.9,
            r_in: 0.1,
            r_out: 1000.0,
            n_cells: 200,
            alpha: 2e-3,
            dust_to_gas: 0.01,
            ice_factor_inside: 1.0,
            ice_factor_outside: 4.0,
            t_ice: 160.0,
            wind_sigma_dot: 2.83e-7,
            wind_radius: 5.0,
            euv_photon_rate: 0.0,
            irradiation: true,
            t_star: 4000.0,
            r_star: 2.0,
            mu: 2.34,
            t_background: 10.0,
            thermal: ThermalMode::Table,
            table_per_decade: 12,
            dt_max: 2000.0,
            dt_initial: 1.0,
            planetesimal_radius: 300.0,
            planetesimal_density: 3.2,
        }
    }
}

impl DiscParams {
    /// Σ₀ of (3.1) from the gas mass by inverting (3.2), g cm⁻².
    pub fn sigma0(&self) -> f64 {
        let m = self.mass * M_SUN_G;
        let r0 = R0_AU * AU_CM;
        let rc = self.r_cutoff * AU_CM;
        (2.0 - self.beta) * m
            / (2.0 * PI * libm::pow(r0, self.beta) * libm::pow(rc, 2.0 - self.beta))
    }

    /// Initial gas surface density (3.1) at r (AU), g cm⁻².
    pub fn sigma_initial(&self, r_au: f64) -> f64 {
        self.sigma0()
            * libm::pow(r_au / R0_AU, -self.beta)
            * libm::exp(-libm::pow(r_au / self.r_cutoff, 2.0 - self.beta))
    }

    /// The thermal-structure parameters of this disc (cgs).
    pub fn thermal_params(&self) -> ThermalParams {
        ThermalParams {
            alpha: self.alpha,
            m_star: self.m_star * M_SUN_G,
            mu: self.mu,
            t_background: self.t_background,
            irradiation: self.irradiation.then(|| Irradiation {
                t_star: self.t_star,
                r_star: self.r_star * R_SUN_CM,
                flaring: 9.0 / 7.0,
            }),
        }
    }
}
