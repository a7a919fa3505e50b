//! Lynden-Bell & Pringle (1974) similarity solution for ν = ν₁ (r/r₁)^γ
//! (their similarity solution), the analytic test of the viscous solver. Any consistent units.

/// Parameters of the similarity solution.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lbp {
    /// Scale radius r₁.
    pub r1: f64,
    /// Viscosity at r₁, ν₁.
    pub nu1: f64,
    /// Viscosity power-law index γ (< 2).
    pub gamma: f64,
    /// Initial disc mass M₀.
    pub m0: f64,
}

impl Lbp {
    /// Viscous scaling time t_s = r₁² / (3 (2 − γ)² ν₁).
    pub fn t_s(&self) -> f64 {
        self.r1 * self.r1 / (3.0 * (2.0 - self.gamma) * (2.0 - self.gamma) * self.nu1)
    }

    /// Viscosity at radius r.
    pub fn nu(&self, r: f64) -> f64 {
        self.nu1 * libm::pow(r / self.r1, self.gamma)
    }

    /// Surface density at radius r and time t.
    pub fn sigma(&self, r: f64, t: f64) -> f64 {
        let g = self.gamma;
        let x = r / self.r1;
        let tt = 1.0 + t / self.t_s();
        let c = 3.0 * self.nu1 * self.m0 / (2.0 * self.r1 * self.r1 * (2.0 - g));
        c / (3.0 * std::f64::consts::PI * self.nu1 * libm::pow(x, g))
            * libm::pow(tt, -(2.5 - g) / (2.0 - g))
            * libm::exp(-libm::pow(x, 2.0 - g) / tt)
    }

    /// Disc mass at time t, M₀ T^(−1/(2(2−γ))).
    pub fn mass(&self, t: f64) -> f64 {
        self.m0 * libm::pow(1.0 + t / self.t_s(), -1.0 / (2.0 * (2.0 - self.gamma)))
    }
}

/// Inner edge of the LBP test grid in units of r₁. The zero-torque inner boundary
/// depletes Σ by a factor (1 − √(r_in/r)) near r_in, which adds a relative L1 error of
/// about √(π r_in/r₁)/2; at 1e-10 r₁ that floor (≈1e-5) sits below the discretisation
/// errors being measured.
pub const LBP_R_IN: f64 = 1e-10;
/// Outer edge of the LBP test grid in units of r₁ (Σ ∝ e^(−1000) there).
pub const LBP_R_OUT: f64 = 1e3;

/// Runs the γ = 1 similarity solution from t = 0 with `per_decade` cells per decade and
/// `steps_per_ts` equal steps per t_s, and returns the relative, mass-weighted L1 error
/// Σ|Σ_num − Σ_exact| A / M_exact at each of `times` (in units of t_s, increasing).
pub fn l1_errors(
    per_decade: usize,
    steps_per_ts: usize,
    times: &[f64],
    scheme: super::viscous::Scheme,
) -> Vec<f64> {
    use super::grid::Grid;
    use super::viscous::{step, Workspace};
    let l = Lbp {
        r1: 1.0,
        nu1: 1.0,
        gamma: 1.0,
        m0: 1.0,
    };
    let decades = libm::log10(LBP_R_OUT / LBP_R_IN);
    let n = (decades * per_decade as f64).round() as usize;
    let g = Grid::log(LBP_R_IN * l.r1, LBP_R_OUT * l.r1, n);
    let nu: Vec<f64> = g.r.iter().map(|&r| l.nu(r)).collect();
    let mut m: Vec<f64> = (0..n).map(|i| l.sigma(g.r[i], 0.0) * g.area[i]).collect();
    let dt = l.t_s() / steps_per_ts as f64;
    let mut ws = Workspace::default();
    let mut out = Vec::with_capacity(times.len());
    let mut k = 0usize;
    for &t in times {
        let target = (t * steps_per_ts as f64).round() as usize;
        while k < target {
            step(&g, &nu, None, &mut m, dt, scheme, &mut ws);
            k += 1;
        }
        let tt = k as f64 * dt;
        let mut err = super::sum::Neumaier::default();
        let mut tot = super::sum::Neumaier::default();
        for i in 0..n {
            let exact = l.sigma(g.r[i], tt) * g.area[i];
            err.add((m[i] - exact).abs());
            tot.add(exact);
        }
        out.push(err.value() / tot.value());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mass_integral_and_published_values() {
        let l = Lbp {
            r1: 1.0,
            nu1: 1.0,
            gamma: 1.0,
            m0: 1.0,
        };
        // Lynden-Bell & Pringle (1974), γ = 1: 0.70711 M₀ at t_s, 0.30151 M₀ at 10 t_s.
        assert!((l.mass(l.t_s()) - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-12);
        assert!((l.mass(10.0 * l.t_s()) - 0.30151).abs() < 1e-5);
        for &t in &[0.0, 1.0, 10.0] {
            // ∫ 2πrΣ dr in ln r, trapezoid on a fine grid.
            let n = 20000;
            let (a, b) = (libm::log(1e-6), libm::log(1e3));
            let h = (b - a) / n as f64;
            let mut s = 0.0;
            for k in 0..=n {
                let r = libm::exp(a + h * k as f64);
                let wgt = if k == 0 || k == n { 0.5 } else { 1.0 };
                s += wgt * 2.0 * std::f64::consts::PI * r * r * l.sigma(r, t * l.t_s());
            }
            s *= h;
            assert!((s / l.mass(t * l.t_s()) - 1.0).abs() < 1e-6, "t={t}: {s}");
        }
    }
}
