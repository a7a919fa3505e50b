//! The gas and planetesimal disc ([E17 §3.1, App. A], issue 5).
//!
//! - Gas: [E17 (2.8)] on a log grid, implicit TR-BDF2 in flux form ([`viscous`]), with sinks
//!   for external and internal photo-evaporation ([`photoevap`]) and planet accretion.
//! - Thermal structure: one-zone closure of Appendix A with Bell & Lin (1994) opacities
//!   ([`thermal`], [`opacity`]), looked up in a pre-computed (r, Σ) table or solved directly.
//! - Solids: Σ_s from (3.3)–(3.4), RMS e and i of the planetesimals from (3.5)–(3.6)
//!   ([`solids`]).
//! - Mass bookkeeping with compensated sums: star, photo-evaporation, planets, outer edge
//!   and disc add up to the initial mass at every step.
//!
//! Units: parameters and the public API use AU, M_sun, yr (the Gaussian year of
//! [`crate::units::YEAR_S`]), K; local conditions are cgs. Internally everything is cgs.

pub mod grid;
pub mod lbp;
pub mod opacity;
pub mod photoevap;
pub mod solids;
pub mod sum;
pub mod thermal;
pub mod vertical;
pub mod viscous;

use crate::units::{AU_CM, M_SUN_G, R_SUN_CM, YEAR_S};
use grid::Grid;
use serde::{Deserialize, Serialize};
use solids::PlanetesimalParams;
use std::f64::consts::PI;
use sum::Neumaier;
use thermal::{Irradiation, ThermalParams, ThermalTable};

/// Gas mass below which the disc counts as dispersed, M_sun [E17 §5.2].
pub const DISPERSAL_MASS: f64 = 1e-6;
/// Reference radius r₀ of (3.1), AU.
pub const R0_AU: f64 = 5.2;

/// How midplane temperatures are obtained during the evolution.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ThermalMode {
    /// Pre-computed (r, Σ) table at the cell centres, interpolated in ln Σ (thesis method).
    Table,
    /// Root solve in every cell at every step.
    Direct,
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
    /// Dust-to-gas ratio f_D/G of (3.3).
    pub dust_to_gas: f64,
    /// Solids enhancement f_R/I inside the ice line, (3.4).
    pub ice_factor_inside: f64,
    /// Solids enhancement f_R/I outside the ice line, (3.4).
    pub ice_factor_outside: f64,
    /// Water condensation temperature for the ice line, K.
    pub t_ice: f64,
    /// Total external photo-evaporation rate Ṁ_wind, M_sun/yr.
    pub wind_rate: f64,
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
    /// Table nodes per decade in Σ (for [`ThermalMode::Table`]).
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
            dust_to_gas: 0.0149,
            ice_factor_inside: 1.0,
            ice_factor_outside: 4.0,
            t_ice: 160.0,
            wind_rate: 1e-7,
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

/// A parameter outside its allowed range.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{field} = {value} is out of range: allowed {range}")]
pub struct ParamError {
    /// Field name as written in the scene file.
    pub field: &'static str,
    /// The offending value.
    pub value: f64,
    /// The allowed range, human-readable.
    pub range: &'static str,
}

/// `Ok` when `ok` holds and `value` is finite, else the [`ParamError`] naming `field`.
pub(crate) fn check(
    field: &'static str,
    value: f64,
    ok: bool,
    range: &'static str,
) -> Result<(), ParamError> {
    if ok && value.is_finite() {
        Ok(())
    } else {
        Err(ParamError {
            field,
            value,
            range,
        })
    }
}

impl DiscParams {
    /// Checks every parameter against its allowed range.
    pub fn validate(&self) -> Result<(), ParamError> {
        let p = self;
        check(
            "star.mass",
            p.m_star,
            p.m_star > 0.01 && p.m_star <= 10.0,
            "(0.01, 10] M_sun",
        )?;
        check(
            "disc.mass",
            p.mass,
            p.mass > 0.0 && p.mass <= 0.5 * p.m_star,
            "(0, 0.5 M_star] M_sun",
        )?;
        check(
            "disc.r_cutoff",
            p.r_cutoff,
            p.r_cutoff > 0.1 && p.r_cutoff <= 1000.0,
            "(0.1, 1000] AU",
        )?;
        check("disc.beta", p.beta, p.beta >= 0.0 && p.beta < 2.0, "[0, 2)")?;
        check(
            "disc.r_in",
            p.r_in,
            p.r_in >= 1e-3 && p.r_in <= 10.0,
            "[0.001, 10] AU",
        )?;
        check(
            "disc.r_out",
            p.r_out,
            p.r_out >= 10.0 * p.r_in && p.r_out <= 1e5,
            "[10 r_in, 1e5] AU",
        )?;
        check(
            "disc.n_cells",
            p.n_cells as f64,
            p.n_cells >= 16 && p.n_cells <= 100_000,
            "[16, 100000]",
        )?;
        check(
            "disc.alpha",
            p.alpha,
            p.alpha >= 1e-6 && p.alpha <= 0.1,
            "[1e-6, 0.1]",
        )?;
        check(
            "disc.dust_to_gas",
            p.dust_to_gas,
            p.dust_to_gas >= 0.0 && p.dust_to_gas <= 0.2,
            "[0, 0.2]",
        )?;
        check(
            "disc.ice_factor_inside",
            p.ice_factor_inside,
            p.ice_factor_inside >= 0.0 && p.ice_factor_inside <= 10.0,
            "[0, 10]",
        )?;
        check(
            "disc.ice_factor_outside",
            p.ice_factor_outside,
            p.ice_factor_outside >= 0.0 && p.ice_factor_outside <= 10.0,
            "[0, 10]",
        )?;
        check(
            "disc.t_ice",
            p.t_ice,
            p.t_ice >= 50.0 && p.t_ice <= 300.0,
            "[50, 300] K",
        )?;
        check(
            "disc.wind_rate",
            p.wind_rate,
            p.wind_rate >= 0.0 && p.wind_rate <= 1e-4,
            "[0, 1e-4] M_sun/yr",
        )?;
        check(
            "disc.wind_radius",
            p.wind_radius,
            p.wind_radius >= 0.0 && p.wind_radius <= 1e4,
            "[0, 1e4] AU",
        )?;
        check(
            "disc.euv_photon_rate",
            p.euv_photon_rate,
            p.euv_photon_rate >= 0.0 && p.euv_photon_rate <= 1e46,
            "[0, 1e46] s^-1",
        )?;
        check(
            "star.temperature",
            p.t_star,
            p.t_star >= 1000.0 && p.t_star <= 50_000.0,
            "[1000, 50000] K",
        )?;
        check(
            "star.radius",
            p.r_star,
            p.r_star > 0.05 && p.r_star <= 100.0,
            "(0.05, 100] R_sun",
        )?;
        check("disc.mu", p.mu, p.mu >= 0.5 && p.mu <= 5.0, "[0.5, 5]")?;
        check(
            "disc.t_background",
            p.t_background,
            p.t_background >= 1.0 && p.t_background <= 100.0,
            "[1, 100] K",
        )?;
        check(
            "disc.table_per_decade",
            p.table_per_decade as f64,
            p.table_per_decade >= 2 && p.table_per_decade <= 200,
            "[2, 200]",
        )?;
        check(
            "disc.dt_max",
            p.dt_max,
            p.dt_max > 0.0 && p.dt_max <= 1e5,
            "(0, 1e5] yr",
        )?;
        check(
            "disc.dt_initial",
            p.dt_initial,
            p.dt_initial > 0.0 && p.dt_initial <= p.dt_max,
            "(0, dt_max] yr",
        )?;
        check(
            "disc.planetesimal_radius",
            p.planetesimal_radius,
            p.planetesimal_radius >= 1.0 && p.planetesimal_radius <= 1e6,
            "[1, 1e6] m",
        )?;
        check(
            "disc.planetesimal_density",
            p.planetesimal_density,
            p.planetesimal_density >= 0.1 && p.planetesimal_density <= 10.0,
            "[0.1, 10] g cm^-3",
        )?;
        Ok(())
    }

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

    fn thermal_params(&self) -> ThermalParams {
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

/// A planet's gas sink, spread uniformly per unit area over its feeding zone.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GasSink {
    /// Centre of the zone, AU.
    pub r: f64,
    /// Half-width of the zone, AU.
    pub half_width: f64,
    /// Demanded accretion rate, M_sun/yr (the disc gives at most what is there); negative:
    /// gas the planet returns (an attached envelope shrinking below its booked mass).
    pub rate: f64,
}

/// A planet's solids sink (accretion and ejection), spread like [`GasSink`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SolidSink {
    /// Centre of the feeding zone, AU.
    pub r: f64,
    /// Half-width of the feeding zone, AU.
    pub half_width: f64,
    /// Demanded accretion rate, M_sun/yr.
    pub accretion_rate: f64,
    /// Demanded ejection rate, M_sun/yr.
    pub ejection_rate: f64,
}

/// An embryo stirring the planetesimals within `half_width_hill` Hill radii.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Stirrer {
    /// Semi-major axis, AU.
    pub a: f64,
    /// Mass, M_sun.
    pub mass: f64,
    /// Half-width of the stirred annulus in Hill radii (feeding zone of (3.8)).
    pub half_width_hill: f64,
}

/// What planets do to the disc during one call of [`Disc::advance`].
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Forcing {
    /// Gas sinks.
    pub gas: Vec<GasSink>,
    /// Solids sinks.
    pub solids: Vec<SolidSink>,
    /// Stirring embryos.
    pub stirrers: Vec<Stirrer>,
}

/// What the disc actually gave each sink, M_sun (same order as the [`Forcing`] lists).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Taken {
    /// Gas given to each gas sink, M_sun.
    pub gas: Vec<f64>,
    /// Solids accreted by each solids sink, M_sun.
    pub solids_accreted: Vec<f64>,
    /// Solids ejected by each solids sink, M_sun.
    pub solids_ejected: Vec<f64>,
}

/// Gas mass budget, M_sun.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MassBudget {
    /// Initial gas mass on the grid.
    pub initial: f64,
    /// Gas now in the disc.
    pub disc: f64,
    /// Accreted onto the star through the inner edge.
    pub accreted_by_star: f64,
    /// Removed by photo-evaporation (external + internal).
    pub photoevaporated: f64,
    /// Of which by the external wind.
    pub photoevaporated_external: f64,
    /// Of which by internal EUV.
    pub photoevaporated_internal: f64,
    /// Accreted by planets, net of the gas they returned.
    pub accreted_by_planets: f64,
    /// Left through the open outer edge.
    pub outflow_outer_edge: f64,
}

impl MassBudget {
    /// |disc + sinks − initial| / initial.
    pub fn relative_error(&self) -> f64 {
        let mut s = Neumaier::default();
        for x in [
            self.disc,
            self.accreted_by_star,
            self.photoevaporated_external,
            self.photoevaporated_internal,
            self.accreted_by_planets,
            self.outflow_outer_edge,
            -self.initial,
        ] {
            s.add(x);
        }
        s.value().abs() / self.initial
    }
}

/// Solids mass budget, M_sun.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SolidsBudget {
    /// Initial solids on the grid.
    pub initial: f64,
    /// Solids now in the disc.
    pub disc: f64,
    /// Accreted by planets.
    pub accreted_by_planets: f64,
    /// Ejected by planets.
    pub ejected: f64,
}

/// Local disc conditions at one radius (cgs unless stated).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Local {
    /// Gas surface density Σ_g, g cm⁻².
    pub sigma_g: f64,
    /// Midplane temperature, K.
    pub t_mid: f64,
    /// Midplane pressure, dyn cm⁻².
    pub p_mid: f64,
    /// Midplane density, g cm⁻³.
    pub rho_mid: f64,
    /// Scale height, cm.
    pub h: f64,
    /// Isothermal sound speed, cm s⁻¹.
    pub c_s: f64,
    /// Effective viscosity ν̃, cm² s⁻¹.
    pub nu: f64,
    /// ∂ln p_mid/∂ln r.
    pub dlnp_dlnr: f64,
    /// ∂ln Σ_g/∂ln r.
    pub dlnsigma_dlnr: f64,
    /// ∂ln T_mid/∂ln r.
    pub dlnt_dlnr: f64,
    /// Planetesimal surface density Σ_s, g cm⁻².
    pub sigma_s: f64,
    /// Planetesimal RMS eccentricity.
    pub e_p: f64,
    /// Planetesimal RMS inclination, rad.
    pub i_p: f64,
}

/// Radial profiles at one time (plain data for output).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Profile {
    /// Time, yr.
    pub t: f64,
    /// Cell centres, AU.
    pub r: Vec<f64>,
    /// Gas surface density, g cm⁻².
    pub sigma_g: Vec<f64>,
    /// Planetesimal surface density, g cm⁻².
    pub sigma_s: Vec<f64>,
    /// Midplane temperature, K.
    pub t_mid: Vec<f64>,
}

/// Full, serialisable disc state.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Disc {
    params: DiscParams,
    thermal: ThermalParams,
    planetesimals: PlanetesimalParams,
    grid: Grid,
    /// Time since t = 0, s.
    t: f64,
    /// Gas mass per cell, g.
    m_gas: Vec<f64>,
    /// Solids mass per cell, g.
    m_solid: Vec<f64>,
    /// Planetesimal e² and i² per cell.
    e2: Vec<f64>,
    i2: Vec<f64>,
    /// Midplane temperature per cell, K (kept consistent with m_gas).
    t_mid: Vec<f64>,
    /// ∂ln T/∂ln Σ per cell (= ∂ln ν/∂ln Σ at fixed r), for the linearised viscous step.
    t_slope: Vec<f64>,
    /// Static photo-evaporation rates per cell, g cm⁻² s⁻¹.
    wind: Vec<f64>,
    euv: Vec<f64>,
    initial_gas: f64,
    initial_solids: f64,
    star: Neumaier,
    pe_ext: Neumaier,
    pe_int: Neumaier,
    planets: Neumaier,
    outer: Neumaier,
    solids_accreted: Neumaier,
    solids_ejected: Neumaier,
    /// Planetesimal reduced Hill radius (m_p / 3M⋆)^⅓.
    hill_p: f64,
    ice_line0: Option<f64>,
    lifetime: Option<f64>,
    dt_next: f64,
    steps: u64,
    fallbacks: u64,
    #[serde(skip)]
    table: Option<ThermalTable>,
    #[serde(skip)]
    ws: viscous::Workspace,
}

impl Disc {
    /// Builds the initial disc: gas from (3.1)–(3.2), thermal structure, ice line, solids
    /// from (3.3)–(3.4), planetesimal e, i at their drag/self-stirring equilibrium.
    pub fn new(params: DiscParams) -> Result<Disc, ParamError> {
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
            params.wind_rate * M_SUN_G / YEAR_S,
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

    /// Current gas mass in the disc, M_sun.
    pub fn gas_mass(&self) -> f64 {
        sum::sum(&self.m_gas) / M_SUN_G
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

    /// Innermost radius where the midplane cools below `t_ice`, AU (interpolated in ln r);
    /// r_in if the disc is colder everywhere, None if warmer everywhere.
    pub fn ice_line(&self) -> Option<f64> {
        let ti = self.params.t_ice;
        if self.t_mid[0] < ti {
            return Some(self.params.r_in);
        }
        for i in 0..self.grid.len() - 1 {
            let (a, b) = (self.t_mid[i], self.t_mid[i + 1]);
            if a >= ti && b < ti {
                let (la, lb) = (libm::log(a), libm::log(b));
                let w = (la - libm::log(ti)) / (la - lb);
                let (ra, rb) = (libm::log(self.grid.r[i]), libm::log(self.grid.r[i + 1]));
                return Some(libm::exp(ra + w * (rb - ra)) / AU_CM);
            }
        }
        None
    }

    /// Gas mass budget, M_sun.
    pub fn budget(&self) -> MassBudget {
        let ext = self.pe_ext.value() / M_SUN_G;
        let int = self.pe_int.value() / M_SUN_G;
        MassBudget {
            initial: self.initial_gas / M_SUN_G,
            disc: sum::sum(&self.m_gas) / M_SUN_G,
            accreted_by_star: self.star.value() / M_SUN_G,
            photoevaporated: ext + int,
            photoevaporated_external: ext,
            photoevaporated_internal: int,
            accreted_by_planets: self.planets.value() / M_SUN_G,
            outflow_outer_edge: self.outer.value() / M_SUN_G,
        }
    }

    /// Solids mass budget, M_sun.
    pub fn solids_budget(&self) -> SolidsBudget {
        SolidsBudget {
            initial: self.initial_solids / M_SUN_G,
            disc: sum::sum(&self.m_solid) / M_SUN_G,
            accreted_by_planets: self.solids_accreted.value() / M_SUN_G,
            ejected: self.solids_ejected.value() / M_SUN_G,
        }
    }

    /// Radial profiles now.
    pub fn profile(&self) -> Profile {
        let n = self.grid.len();
        Profile {
            t: self.time(),
            r: self.grid.r.iter().map(|r| r / AU_CM).collect(),
            sigma_g: (0..n).map(|i| self.m_gas[i] / self.grid.area[i]).collect(),
            sigma_s: (0..n)
                .map(|i| self.m_solid[i] / self.grid.area[i])
                .collect(),
            t_mid: self.t_mid.clone(),
        }
    }

    /// Local conditions at radius `r_au` (AU), interpolated linearly in ln r between cell
    /// centres; None outside [r_in, r_out].
    pub fn local(&self, r_au: f64) -> Option<Local> {
        let r = r_au * AU_CM;
        let g = &self.grid;
        let n = g.len();
        if !(r >= g.edges[0] && r <= g.edges[n]) {
            return None;
        }
        // Bracketing centres j, j+1 (clamped at the ends).
        let i = g.cell_of(r)?;
        let j = if r < g.r[i] {
            i.saturating_sub(1)
        } else {
            i.min(n - 2)
        };
        let j = j.min(n - 2);
        let (l0, l1) = (libm::log(g.r[j]), libm::log(g.r[j + 1]));
        let w = ((libm::log(r) - l0) / (l1 - l0)).clamp(0.0, 1.0);
        let lerp = |a: f64, b: f64| a + w * (b - a);
        let sg = |k: usize| self.m_gas[k] / g.area[k];
        let ss = |k: usize| self.m_solid[k] / g.area[k];
        let sigma_g = lerp(sg(j), sg(j + 1));
        let t_mid = libm::exp(lerp(libm::log(self.t_mid[j]), libm::log(self.t_mid[j + 1])));
        let mid = self.thermal.midplane_at(r, sigma_g, t_mid);
        let slope = |a: f64, b: f64| {
            if a > 0.0 && b > 0.0 {
                (libm::log(b) - libm::log(a)) / (l1 - l0)
            } else {
                0.0
            }
        };
        let dlnsigma = slope(sg(j), sg(j + 1));
        let dlnt = slope(self.t_mid[j], self.t_mid[j + 1]);
        Some(Local {
            sigma_g,
            t_mid,
            p_mid: mid.p,
            rho_mid: mid.rho,
            h: mid.h,
            c_s: mid.c_s,
            nu: mid.nu,
            // p = ρ c_s² with ρ = Σ/(√(2π) H), H ∝ T^½ r^{3/2}.
            dlnp_dlnr: dlnsigma + 0.5 * dlnt - 1.5,
            dlnsigma_dlnr: dlnsigma,
            dlnt_dlnr: dlnt,
            sigma_s: lerp(ss(j), ss(j + 1)),
            e_p: libm::sqrt(lerp(self.e2[j], self.e2[j + 1])),
            i_p: libm::sqrt(lerp(self.i2[j], self.i2[j + 1])),
        })
    }

    /// The next step the disc would take on its own, yr (ramp-up then `dt_max`).
    pub fn next_dt(&self) -> f64 {
        self.dt_next / YEAR_S
    }

    /// Advances by `dt` yr in sub-steps no longer than the internal step, applying
    /// `forcing` throughout; returns what each sink received.
    pub fn advance(&mut self, dt: f64, forcing: &Forcing) -> Taken {
        let mut taken = Taken {
            gas: vec![0.0; forcing.gas.len()],
            solids_accreted: vec![0.0; forcing.solids.len()],
            solids_ejected: vec![0.0; forcing.solids.len()],
        };
        let end = self.t + dt * YEAR_S;
        while self.t < end {
            let h = self.dt_next.min(end - self.t);
            let last = h >= end - self.t;
            self.step_seconds(h, forcing, &mut taken);
            if last {
                self.t = end;
            }
        }
        taken
    }

    /// One step of at most `dt_limit` yr (the disc's own step otherwise); returns the
    /// step taken in yr. Used by drivers that advance in bounded slices.
    pub fn step(&mut self, dt_limit: f64, forcing: &Forcing, taken: &mut Taken) -> f64 {
        taken.gas.resize(forcing.gas.len(), 0.0);
        taken.solids_accreted.resize(forcing.solids.len(), 0.0);
        taken.solids_ejected.resize(forcing.solids.len(), 0.0);
        let h = self.dt_next.min(dt_limit * YEAR_S);
        self.step_seconds(h, forcing, taken);
        h / YEAR_S
    }

    /// One step towards `target` (yr, absolute time), never past it; returns true when
    /// the disc time now equals `target` exactly.
    pub fn step_until(&mut self, target: f64, forcing: &Forcing, taken: &mut Taken) -> bool {
        taken.gas.resize(forcing.gas.len(), 0.0);
        taken.solids_accreted.resize(forcing.solids.len(), 0.0);
        taken.solids_ejected.resize(forcing.solids.len(), 0.0);
        let target_s = target * YEAR_S;
        let left = target_s - self.t;
        if left <= 0.0 {
            return true;
        }
        let h = self.dt_next.min(left);
        self.step_seconds(h, forcing, taken);
        if h >= left {
            self.t = target_s;
            return true;
        }
        false
    }

    fn step_seconds(&mut self, dt: f64, forcing: &Forcing, taken: &mut Taken) {
        if self.lifetime.is_none() {
            let m_before = sum::sum(&self.m_gas);
            let nu: Vec<f64> = (0..self.grid.len())
                .map(|i| {
                    let r = self.grid.r[i];
                    let om = self.thermal.omega(r);
                    self.thermal.alpha * crate::units::K_B_CGS * self.t_mid[i]
                        / (self.thermal.mu * crate::units::M_H_CGS)
                        / om
                })
                .collect();
            let loss = viscous::step(
                &self.grid,
                &nu,
                Some(&self.t_slope),
                &mut self.m_gas,
                dt,
                viscous::Scheme::TrBdf2,
                &mut self.ws,
            );
            self.star.add(loss.inner);
            self.outer.add(loss.outer);
            if loss.fallback {
                self.fallbacks += 1;
            }
            self.gas_sinks(dt, forcing, taken);
            self.update_thermal();
            let m_after = sum::sum(&self.m_gas);
            let thr = DISPERSAL_MASS * M_SUN_G;
            if m_after < thr {
                // Linear in mass within the step: deterministic and step-size consistent.
                let f = if m_before > m_after {
                    ((m_before - thr) / (m_before - m_after)).clamp(0.0, 1.0)
                } else {
                    1.0
                };
                self.lifetime = Some((self.t + f * dt) / YEAR_S);
            }
        }
        self.solids_step(dt, forcing, taken);
        self.t += dt;
        self.steps += 1;
        self.dt_next = (self.dt_next * 1.25).min(self.params.dt_max * YEAR_S);
    }

    /// Applies photo-evaporation and planet gas sinks over `dt` (s), each cell giving at
    /// most what it holds; competing demands in a cell are scaled down in proportion. Gas
    /// returned by planets (negative rates) goes into the cells first, so it is available to
    /// the sinks of the same step.
    fn gas_sinks(&mut self, dt: f64, forcing: &Forcing, taken: &mut Taken) {
        let n = self.grid.len();
        for (k, s) in forcing.gas.iter().enumerate().filter(|(_, s)| s.rate < 0.0) {
            let total = -s.rate * M_SUN_G / YEAR_S * dt;
            let mut back = Neumaier::default();
            for (i, w) in self.zone_weights(s.r, s.half_width) {
                let d = total * w;
                self.m_gas[i] += d;
                back.add(d);
            }
            self.planets.add(-back.value());
            taken.gas[k] -= back.value() / M_SUN_G;
        }
        // Planet demand per cell: uniform per unit area over the zone's part on the grid.
        let mut planet_cells: Vec<Vec<(usize, f64)>> = Vec::with_capacity(forcing.gas.len());
        for s in &forcing.gas {
            let total = s.rate.max(0.0) * M_SUN_G / YEAR_S * dt;
            let cells = self.zone_weights(s.r, s.half_width);
            planet_cells.push(cells.into_iter().map(|(i, w)| (i, total * w)).collect());
        }
        let mut planet_demand = vec![0.0; n];
        for cells in &planet_cells {
            for &(i, d) in cells {
                planet_demand[i] += d;
            }
        }
        let mut scale = vec![1.0; n];
        for i in 0..n {
            let a = self.grid.area[i];
            let dw = self.wind[i] * a * dt;
            let de = self.euv[i] * a * dt;
            let demand = dw + de + planet_demand[i];
            if demand <= 0.0 {
                continue;
            }
            let have = self.m_gas[i];
            let s = if demand <= have { 1.0 } else { have / demand };
            scale[i] = s;
            let (mut gw, mut ge, mut gp) = (dw * s, de * s, planet_demand[i] * s);
            // The cell keeps what was not booked; when it is emptied, the rounding
            // remainder (|rest| ~ ulp) is charged to the largest share, so the cell and the
            // books change by exactly the same amount.
            let rest = have - gw - ge - gp;
            if demand > have || rest < 0.0 {
                if gw >= ge && gw >= gp {
                    gw += rest;
                } else if ge >= gp {
                    ge += rest;
                } else {
                    gp += rest;
                }
                self.m_gas[i] = 0.0;
            } else {
                self.m_gas[i] = rest;
            }
            self.pe_ext.add(gw);
            self.pe_int.add(ge);
            self.planets.add(gp);
        }
        for (k, cells) in planet_cells.iter().enumerate() {
            let mut s = Neumaier::default();
            for &(i, d) in cells {
                s.add(d * scale[i]);
            }
            taken.gas[k] += s.value() / M_SUN_G;
        }
    }

    /// The cells of the zone `r` ± `half_width` (AU) on the grid with their weights, uniform
    /// per unit area and summing to 1 (none when the zone misses the grid).
    fn zone_weights(&self, r: f64, half_width: f64) -> Vec<(usize, f64)> {
        let ov = self
            .grid
            .overlap((r - half_width) * AU_CM, (r + half_width) * AU_CM);
        let zone: f64 = ov.iter().map(|&(i, f)| f * self.grid.area[i]).sum();
        if zone <= 0.0 {
            return Vec::new();
        }
        ov.into_iter()
            .map(|(i, f)| (i, f * self.grid.area[i] / zone))
            .collect()
    }

    /// Solids sinks and the planetesimal e, i update over `dt` (s).
    fn solids_step(&mut self, dt: f64, forcing: &Forcing, taken: &mut Taken) {
        let n = self.grid.len();
        for (k, s) in forcing.solids.iter().enumerate() {
            let acc = s.accretion_rate.max(0.0) * M_SUN_G / YEAR_S * dt;
            let ej = s.ejection_rate.max(0.0) * M_SUN_G / YEAR_S * dt;
            for (i, w) in self.zone_weights(s.r, s.half_width) {
                let (da, de) = (acc * w, ej * w);
                let have = self.m_solid[i];
                let sc = if da + de <= have {
                    1.0
                } else {
                    have / (da + de)
                };
                let (ga, ge) = (da * sc, de * sc);
                self.m_solid[i] = if sc < 1.0 { 0.0 } else { have - (ga + ge) };
                self.solids_accreted.add(ga);
                self.solids_ejected.add(ge);
                taken.solids_accreted[k] += ga / M_SUN_G;
                taken.solids_ejected[k] += ge / M_SUN_G;
            }
        }
        let eta = self.eta();
        for i in 0..n {
            let (src, damp) = self.ei_rates(i, eta[i], forcing);
            (self.e2[i], self.i2[i]) = solids::update(self.e2[i], self.i2[i], src, damp, dt);
        }
    }

    /// Head-wind parameter η = −½ h² ∂ln p/∂ln r per cell (0 where there is no gas).
    fn eta(&self) -> Vec<f64> {
        let n = self.grid.len();
        let lnp: Vec<Option<f64>> = (0..n)
            .map(|i| {
                let s = self.m_gas[i] / self.grid.area[i];
                (s > 0.0).then(|| libm::log(s) + 0.5 * libm::log(self.t_mid[i]))
            })
            .collect();
        (0..n)
            .map(|i| {
                let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
                match (lnp[a], lnp[b]) {
                    (Some(pa), Some(pb)) => {
                        let dl = libm::log(self.grid.r[b] / self.grid.r[a]);
                        let slope = (pb - pa) / dl - 1.5;
                        let r = self.grid.r[i];
                        let om = self.thermal.omega(r);
                        let h = self.thermal.h_rho(om, 0.0, self.t_mid[i]).0 / r;
                        -0.5 * h * h * slope
                    }
                    _ => 0.0,
                }
            })
            .collect()
    }

    /// (sources, damping) for e², i² in cell i, s⁻¹.
    fn ei_rates(&self, i: usize, eta: f64, forcing: &Forcing) -> ((f64, f64), (f64, f64)) {
        let r = self.grid.r[i];
        let om = self.thermal.omega(r);
        let period = 2.0 * PI / om;
        let (e, inc) = (libm::sqrt(self.e2[i]), libm::sqrt(self.i2[i]));
        let sigma_s = self.m_solid[i] / self.grid.area[i];
        let mut src = if sigma_s > 0.0 {
            solids::self_stirring(sigma_s, r, self.thermal.m_star, self.hill_p, e, inc, period)
        } else {
            (0.0, 0.0)
        };
        for st in &forcing.stirrers {
            let q = st.mass * M_SUN_G / self.thermal.m_star;
            let a = st.a * AU_CM;
            let r_h = a * libm::cbrt(q / 3.0);
            if (r - a).abs() <= st.half_width_hill * r_h {
                let (se, si) = solids::embryo_stirring(q, st.half_width_hill, e, inc, period);
                src.0 += se;
                src.1 += si;
            }
        }
        let sigma_g = self.m_gas[i] / self.grid.area[i];
        let (_, rho) = self.thermal.h_rho(om, sigma_g, self.t_mid[i]);
        let damp = solids::drag(&self.planetesimals, rho, om * r, eta, e, inc);
        (src, damp)
    }

    /// Initial e, i: equilibrium between gas drag and self-stirring, by fixed-point
    /// iteration of the semi-implicit update with a long step, from e = 2i = 1e-3.
    fn init_random_velocities(&mut self) {
        let n = self.grid.len();
        let none = Forcing::default();
        self.e2 = vec![1e-6; n];
        self.i2 = vec![0.25e-6; n];
        let eta = self.eta();
        for _ in 0..60 {
            for i in 0..n {
                let (src, damp) = self.ei_rates(i, eta[i], &none);
                (self.e2[i], self.i2[i]) =
                    solids::update(self.e2[i], self.i2[i], src, damp, 1e6 * YEAR_S);
            }
        }
    }

    /// Recomputes the midplane temperature (and its Σ-slope) of every cell from its Σ.
    fn update_thermal(&mut self) {
        let n = self.grid.len();
        if self.params.thermal == ThermalMode::Table && self.table.is_none() {
            self.table = Some(ThermalTable::build(
                &self.thermal,
                &self.grid.r,
                self.params.table_per_decade,
            ));
        }
        for i in 0..n {
            let s = self.m_gas[i] / self.grid.area[i];
            let (t, slope) = match self.table.as_ref().and_then(|tab| tab.t(i, s)) {
                Some(x) => x,
                None => self.thermal.solve_t_slope(self.grid.r[i], s),
            };
            self.t_mid[i] = t;
            self.t_slope[i] = slope;
        }
    }
}

#[cfg(test)]
mod tests;
