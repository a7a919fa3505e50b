//! Local conditions at one radius, radial profiles and the ice line.

use super::Disc;
use crate::units::AU_CM;
use serde::{Deserialize, Serialize};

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

impl Disc {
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
}
