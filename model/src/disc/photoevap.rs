//! Photo-evaporation sink rates per cell, g cm⁻² s⁻¹ (cgs).
//!
//! External (FUV) wind: Σ̇_wind [E17 (2.8)], a rate per unit area that is uniform beyond
//! the gravitational radius R_g (decision DI28). It is stated per unit area, not as a total
//! spread over the grid, so its meaning does not depend on the grid's outer edge; where the
//! gas is thinner than the demand the sink takes only what is there.
//!
//! Internal (EUV): Alexander & Armitage (2007) fit to Font et al. (2004) for a primordial
//! disc (decision DI16), off unless an ionising photon rate is given.

use super::grid::Grid;
use crate::units::{G_CGS, M_H_CGS};
use std::f64::consts::PI;

/// External-wind rate per cell (g cm⁻² s⁻¹): `sigma_dot` (g cm⁻² s⁻¹) over r ≥ `r_g` (cm);
/// the cell holding r_g gets its overlapping fraction. Zero everywhere if r_g is beyond the
/// grid.
pub fn external_wind(grid: &Grid, sigma_dot: f64, r_g: f64) -> Vec<f64> {
    let n = grid.len();
    let mut out = vec![0.0; n];
    let r_out = grid.edges[n];
    if r_g >= r_out || sigma_dot <= 0.0 {
        return out;
    }
    let lo = r_g.max(grid.edges[0]);
    let per_area = sigma_dot;
    for (i, f) in grid.overlap(lo, r_out) {
        out[i] = per_area * f;
    }
    out
}

/// Sound speed of the EUV-heated layer, cm s⁻¹ (10 km s⁻¹, Alexander & Armitage 2007).
const C_S_EUV: f64 = 1.0e6;
/// Case-B recombination coefficient α_B, cm³ s⁻¹.
const ALPHA_B: f64 = 2.6e-13;

/// Internal EUV rate per cell (g cm⁻² s⁻¹) for a star of mass `m_star` (g) emitting
/// `phi` ionising photons s⁻¹ (Alexander & Armitage 2007 eqs. A1–A5, primordial disc).
pub fn internal_euv(grid: &Grid, m_star: f64, phi: f64) -> Vec<f64> {
    let n = grid.len();
    if phi <= 0.0 {
        return vec![0.0; n];
    }
    let (c1, a, b, d, mu) = (0.14, 0.3423, -0.3612, 0.2457, 1.35);
    let r_grav = G_CGS * m_star / (C_S_EUV * C_S_EUV);
    let n_g = c1 * libm::sqrt(3.0 * phi / (4.0 * PI * r_grav * r_grav * r_grav * ALPHA_B));
    (0..n)
        .map(|i| {
            let x = grid.r[i] / r_grav;
            if x < 0.1 {
                return 0.0;
            }
            let n0 = n_g * libm::pow(2.0 / (libm::pow(x, 7.5) + libm::pow(x, 12.5)), 0.2);
            let u1 = C_S_EUV * a * libm::exp(b * (x - 0.1)) * libm::pow(x - 0.1, d);
            2.0 * mu * M_H_CGS * n0 * u1
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::units::{AU_CM, M_SUN_G, YEAR_S};

    #[test]
    fn wind_demand_is_the_stated_rate_per_area_whatever_the_outer_edge() {
        // Σ̇_wind per unit area beyond R_g: the demand of an annulus is Σ̇ π (r₂² − r₁²) on
        // any grid (the old total-rate form spread a fixed Ṁ over the grid's extent).
        let sd = 1e-6 / YEAR_S;
        for r_out in [100.0, 1000.0] {
            let g = Grid::log(0.1 * AU_CM, r_out * AU_CM, 200);
            let w = external_wind(&g, sd, 5.0 * AU_CM);
            let tot: f64 = w.iter().zip(&g.area).map(|(a, b)| a * b).sum();
            let want = sd * PI * ((r_out * AU_CM).powi(2) - (5.0 * AU_CM).powi(2));
            assert!(
                (tot / want - 1.0).abs() < 1e-12,
                "r_out {r_out}: {tot} vs {want}"
            );
            assert_eq!(w[g.cell_of(4.0 * AU_CM).unwrap()], 0.0);
            assert_eq!(w[g.cell_of(50.0 * AU_CM).unwrap()], sd);
        }
    }

    #[test]
    fn euv_rate_scales_as_sqrt_phi_and_has_the_published_magnitude() {
        let g = Grid::log(0.01 * AU_CM, 3000.0 * AU_CM, 2000);
        let total = |phi: f64| -> f64 {
            let s = internal_euv(&g, M_SUN_G, phi);
            s.iter().zip(&g.area).map(|(a, b)| a * b).sum::<f64>() * YEAR_S / M_SUN_G
        };
        let (a, b) = (total(1e41), total(4e41));
        assert!((b / a - 2.0).abs() < 1e-12);
        // Font et al. (2004) / Alexander & Armitage (2007): a few 1e-10 M_sun/yr at
        // Φ = 1e41 s⁻¹ for a solar-mass star.
        assert!(a > 1e-10 && a < 1e-9, "EUV rate {a} M_sun/yr");
    }
}
