//! Planetesimal random velocities (RMS e and i, (3.5)–(3.6)): stirring by the
//! planetesimals and the embryos against gas drag.

use super::solids;
use super::{Disc, Forcing};
use crate::units::{AU_CM, M_SUN_G, YEAR_S};
use std::f64::consts::PI;

impl Disc {
    /// The planetesimal e, i update over `dt` (s).
    pub(super) fn update_random_velocities(&mut self, dt: f64, forcing: &Forcing) {
        let n = self.grid.len();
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
    pub(super) fn init_random_velocities(&mut self) {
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
}
