//! The disc state and its construction from [`DiscParams`].

use super::grid::Grid;
use super::solids::PlanetesimalParams;
use super::sum::{self, Neumaier};
use super::thermal::{ThermalParams, ThermalTable};
use super::vertical_table::CellTable;
use super::{photoevap, viscous, DiscParams};
use crate::units::{AU_CM, YEAR_S};
use crate::validation::Invalid;
use serde::{Deserialize, Serialize};

/// Gas mass below which the disc counts as dispersed, M_sun [E17 §5.2].
pub const DISPERSAL_MASS: f64 = 1e-6;

/// Full, serialisable disc state.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Disc {
    pub(super) params: DiscParams,
    pub(super) thermal: ThermalParams,
    pub(super) planetesimals: PlanetesimalParams,
    pub(super) grid: Grid,
    /// Time since t = 0, s.
    pub(super) t: f64,
    /// Gas mass per cell, g.
    pub(super) m_gas: Vec<f64>,
    /// Solids mass per cell, g.
    pub(super) m_solid: Vec<f64>,
    /// Planetesimal e² and i² per cell.
    pub(super) e2: Vec<f64>,
    pub(super) i2: Vec<f64>,
    /// Midplane temperature per cell, K (kept consistent with m_gas).
    pub(super) t_mid: Vec<f64>,
    /// ∂ln T/∂ln Σ per cell (= ∂ln ν/∂ln Σ at fixed r), for the linearised viscous step.
    pub(super) t_slope: Vec<f64>,
    /// Static photo-evaporation rates per cell, g cm⁻² s⁻¹.
    pub(super) wind: Vec<f64>,
    pub(super) euv: Vec<f64>,
    pub(super) initial_gas: f64,
    pub(super) initial_solids: f64,
    pub(super) star: Neumaier,
    pub(super) pe_ext: Neumaier,
    pub(super) pe_int: Neumaier,
    pub(super) planets: Neumaier,
    pub(super) outer: Neumaier,
    pub(super) solids_accreted: Neumaier,
    pub(super) solids_ejected: Neumaier,
    /// Planetesimal reduced Hill radius (m_p / 3M⋆)^⅓.
    pub(super) hill_p: f64,
    pub(super) ice_line0: Option<f64>,
    pub(super) lifetime: Option<f64>,
    pub(super) dt_next: f64,
    pub(super) steps: u64,
    pub(super) fallbacks: u64,
    /// One-zone table at the cell centres ([`ThermalMode::OneZone`]), built on first use.
    #[serde(skip)]
    pub(super) table: Option<ThermalTable>,
    /// Vertical-structure table at the cell centres ([`ThermalMode::Table`] and the
    /// fallback of `Direct`), built on first use.
    #[serde(skip)]
    pub(super) vtable: Option<CellTable>,
    #[serde(skip)]
    pub(super) ws: viscous::Workspace,
}

impl Disc {
    /// Builds the initial disc: gas from (3.1)–(3.2), thermal structure, ice line, solids
    /// from (3.3)–(3.4), planetesimal e, i at their drag/self-stirring equilibrium.
    pub fn new(params: DiscParams) -> Result<Disc, Invalid> {
        params.validate()?;
        let thermal = params.thermal_params();
        let grid = Grid::log(params.r_in * AU_CM, params.r_out * AU_CM, params.n_cells);
        let n = grid.len();
        let m_gas: Vec<f64> = (0..n)
            .map(|i| params.sigma_initial(grid.r[i] / AU_CM) * grid.area[i])
            .collect();
        let planetesimals = PlanetesimalParams {
            radius: params.planetesimal_radius * 100.0,
            density: params.planetesimal_density,
            drag_coefficient: 1.0,
        };
        let wind = photoevap::external_wind(
            &grid,
            params.wind_sigma_dot / YEAR_S,
            params.wind_radius * AU_CM,
        );
        let euv = photoevap::internal_euv(&grid, thermal.m_star, params.euv_photon_rate);
        let dt_next = params.dt_initial * YEAR_S;
        let hill_p = libm::cbrt(planetesimals.mass() / (3.0 * thermal.m_star));
        let mut d = Disc {
            params,
            thermal,
            planetesimals,
            grid,
            t: 0.0,
            m_gas,
            m_solid: vec![0.0; n],
            e2: vec![0.0; n],
            i2: vec![0.0; n],
            t_mid: vec![0.0; n],
            t_slope: vec![0.0; n],
            wind,
            euv,
            initial_gas: 0.0,
            initial_solids: 0.0,
            star: Neumaier::default(),
            pe_ext: Neumaier::default(),
            pe_int: Neumaier::default(),
            planets: Neumaier::default(),
            outer: Neumaier::default(),
            solids_accreted: Neumaier::default(),
            solids_ejected: Neumaier::default(),
            hill_p,
            ice_line0: None,
            lifetime: None,
            dt_next,
            steps: 0,
            fallbacks: 0,
            table: None,
            vtable: None,
            ws: viscous::Workspace::default(),
        };
        d.initial_gas = sum::sum(&d.m_gas);
        d.update_thermal();
        d.ice_line0 = d.ice_line();
        let a_ice = d.ice_line0.unwrap_or(f64::INFINITY);
        for i in 0..n {
            let f = if d.grid.r[i] / AU_CM < a_ice {
                d.params.ice_factor_inside
            } else {
                d.params.ice_factor_outside
            };
            d.m_solid[i] = d.m_gas[i] * d.params.dust_to_gas * f;
        }
        d.initial_solids = sum::sum(&d.m_solid);
        d.init_random_velocities();
        Ok(d)
    }

    /// The parameters this disc was built with.
    pub fn params(&self) -> &DiscParams {
        &self.params
    }

    /// Time since the start, yr.
    pub fn time(&self) -> f64 {
        self.t / YEAR_S
    }

    /// Number of steps taken, and of steps that fell back to backward Euler.
    pub fn step_counts(&self) -> (u64, u64) {
        (self.steps, self.fallbacks)
    }

    /// Time at which the gas mass fell below [`DISPERSAL_MASS`], yr (None while it has not).
    pub fn lifetime(&self) -> Option<f64> {
        self.lifetime
    }

    /// True once the disc has dispersed; the gas is then frozen.
    pub fn dispersed(&self) -> bool {
        self.lifetime.is_some()
    }

    /// Ice line at t = 0, AU (None if the whole disc is warmer than `t_ice`).
    pub fn ice_line_initial(&self) -> Option<f64> {
        self.ice_line0
    }
}
