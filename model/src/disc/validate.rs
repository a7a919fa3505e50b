//! Range checks of the disc parameters.

use super::DiscParams;
use crate::validation::{check, Invalid};

impl DiscParams {
    /// Checks every parameter against its allowed range.
    pub fn validate(&self) -> Result<(), Invalid> {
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
            "disc.wind_sigma_dot",
            p.wind_sigma_dot,
            p.wind_sigma_dot >= 0.0 && p.wind_sigma_dot <= 10.0,
            "[0, 10] g cm^-2 yr^-1",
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
}
