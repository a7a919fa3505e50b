//! Midplane thermal structure of an α-disc [E17 App. A], cgs throughout.
//!
//! One-zone closure of (A.1)–(A.7): viscous heating (A.1) distributed like the column,
//! radiative diffusion (A.2) *without* the printed factor π (decision DI9), the
//! Eddington surface condition and the optically thin dissipation term of (A.7), and the
//! irradiation floor (A.8). Integrating (A.2) from the surface down through half the
//! column with F growing linearly in column mass gives
//!
//!   2σ (T⁴ − T_b⁴ − T_irr⁴) = ν Ω² [ 27/64 κ Σ² + 9/8 Σ + 9/8 κ⁻¹ ],
//!
//! the three terms being the optically thick interior (3τ/8 · Ė with τ = κΣ/2), the surface
//! flux L_s = 3/(8π) Ṁ Ω² = 9/8 νΣΩ² of (A.5) and the thin term 9/8 νΩ²/κ_s of (A.7).
//! κ_s is taken at midplane conditions (one zone). Sound speed is isothermal,
//! c_s² = kT/(μ m_H), for H = c_s/Ω and ν = α c_s²/Ω (decision DI10; the printed [E17 (A.3)] is
//! adiabatic). ρ_mid = Σ/(√(2π) H), p_mid = ρ_mid c_s².
//!
//! The root in T is found by scanning up from T_b in factors of 1.4 to the first sign
//! change and refining by Illinois regula falsi in ln T: always bracketed, so any Σ ≥ 0
//! and any r give a finite answer, and the lowest (cold-branch) root is chosen
//! deterministically where opacity gaps allow several.

use super::opacity::ln_kappa;
use crate::units::{G_CGS, K_B_CGS, M_H_CGS, SIGMA_SB_CGS};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Parameters of the thermal model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ThermalParams {
    /// Viscosity parameter α_vis (dimensionless).
    pub alpha: f64,
    /// Stellar mass in g.
    pub m_star: f64,
    /// Mean molecular weight μ (dimensionless).
    pub mu: f64,
    /// Background temperature T_b in K (thesis: 10 K).
    pub t_background: f64,
    /// Stellar irradiation (A.8), or None.
    pub irradiation: Option<Irradiation>,
}

/// Stellar irradiation parameters for (A.8).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Irradiation {
    /// Stellar effective temperature T⋆ in K.
    pub t_star: f64,
    /// Stellar radius R⋆ in cm.
    pub r_star: f64,
    /// Flaring slope ∂ln H/∂ln r used in (A.8) (dimensionless; 9/7 for a passive disc).
    pub flaring: f64,
}

/// Midplane state at one (r, Σ), cgs.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Midplane {
    /// Midplane temperature, K.
    pub t: f64,
    /// Isothermal sound speed, cm s⁻¹.
    pub c_s: f64,
    /// Scale height H = c_s/Ω, cm.
    pub h: f64,
    /// Midplane density, g cm⁻³.
    pub rho: f64,
    /// Midplane pressure, dyn cm⁻².
    pub p: f64,
    /// Effective kinematic viscosity ν = α c_s H, cm² s⁻¹.
    pub nu: f64,
    /// Rosseland opacity at midplane, cm² g⁻¹.
    pub kappa: f64,
}

/// Bracket-scan factor of the root search: roots closer than this in T to another root
/// of the same balance may be missed (only in the thermal-instability range).
const SCAN_FACTOR: f64 = 1.4;

/// Upper temperature bound of the root search, K; above it the law is capped (no disc
/// state of interest gets near it; it only guards against runaway inputs).
pub const T_MAX: f64 = 1.0e6;

impl ThermalParams {
    /// Keplerian angular frequency at r (cm), s⁻¹.
    #[inline]
    pub fn omega(&self, r: f64) -> f64 {
        libm::sqrt(G_CGS * self.m_star / (r * r * r))
    }

    /// c_s² / T for this μ, cm² s⁻² K⁻¹.
    #[inline]
    fn cs2_per_t(&self) -> f64 {
        K_B_CGS / (self.mu * M_H_CGS)
    }

    /// T_irr⁴ of (A.8) at r (cm) for aspect ratio h = H/r, K⁴ (0 without irradiation).
    #[inline]
    pub(crate) fn t_irr4(&self, r: f64, h: f64) -> f64 {
        match &self.irradiation {
            None => 0.0,
            Some(ir) => {
                let x = ir.r_star / r;
                let t4 = ir.t_star * ir.t_star * ir.t_star * ir.t_star;
                let flat = 2.0 / (3.0 * PI) * x * x * x;
                let flare = 0.5 * x * x * h * (ir.flaring - 1.0);
                t4 * (flat + flare.max(0.0))
            }
        }
    }

    /// Energy-balance residual at ln T, scaled by 2σT⁴ (dimensionless, increasing through
    /// a root from below).
    #[inline]
    fn residual(&self, r: f64, omega: f64, sigma: f64, ln_t: f64) -> f64 {
        let t = libm::exp(ln_t);
        let cs2 = self.cs2_per_t() * t;
        let cs = libm::sqrt(cs2);
        let h = cs / omega;
        let rho = sigma / ((2.0 * PI).sqrt() * h);
        // Σ = 0 is allowed: only the thin term survives, and it does not need ρ.
        let lnk = ln_kappa(libm::log(rho.max(1e-300)), ln_t);
        let kap = libm::exp(lnk);
        let nu_om2 = self.alpha * cs2 * omega;
        let heat =
            nu_om2 * (27.0 / 64.0 * kap * sigma * sigma + 9.0 / 8.0 * sigma + 9.0 / 8.0 / kap);
        let t4 = t * t * t * t;
        let tb4 = self.t_background * self.t_background * self.t_background * self.t_background;
        1.0 - (tb4 + self.t_irr4(r, h / r)) / t4 - heat / (2.0 * SIGMA_SB_CGS * t4)
    }

    /// Scale height H (cm) and midplane density (g cm⁻³) from T (K) at angular frequency
    /// `omega` (s⁻¹) and Σ (g cm⁻²): the cheap subset of [`ThermalParams::midplane_at`].
    #[inline]
    pub fn h_rho(&self, omega: f64, sigma: f64, t: f64) -> (f64, f64) {
        let h = libm::sqrt(self.cs2_per_t() * t) / omega;
        (h, sigma / ((2.0 * PI).sqrt() * h))
    }

    /// Midplane state from a known temperature T (K) at r (cm) and Σ (g cm⁻²).
    pub fn midplane_at(&self, r: f64, sigma: f64, t: f64) -> Midplane {
        let omega = self.omega(r);
        let cs2 = self.cs2_per_t() * t;
        let c_s = libm::sqrt(cs2);
        let h = c_s / omega;
        let rho = sigma / ((2.0 * PI).sqrt() * h);
        let kappa = libm::exp(ln_kappa(libm::log(rho.max(1e-300)), libm::log(t)));
        Midplane {
            t,
            c_s,
            h,
            rho,
            p: rho * cs2,
            nu: self.alpha * c_s * h,
            kappa,
        }
    }

    /// Midplane temperature (K) at r (cm) for Σ (g cm⁻², ≥ 0) by the bracketed root
    /// search described in the module docs.
    pub fn solve_t(&self, r: f64, sigma: f64) -> f64 {
        let omega = self.omega(r);
        let f = |x: f64| self.residual(r, omega, sigma, x);
        // Heating is ≥ 0 and T_irr grows with T (through H), so the balance is negative at
        // T_lo = (T_b⁴ + T_irr⁴(T_b))^¼: the scan may start there.
        let tb = self.t_background;
        let h_b = libm::sqrt(self.cs2_per_t() * tb) / omega / r;
        let t_lo = libm::sqrt(libm::sqrt(tb * tb * tb * tb + self.t_irr4(r, h_b)));
        let mut a = libm::log(t_lo);
        let mut fa = f(a);
        if fa >= 0.0 {
            return t_lo;
        }
        let step = libm::log(SCAN_FACTOR);
        let x_max = libm::log(T_MAX);
        let mut b = a + step;
        let mut fb = f(b);
        while fb < 0.0 {
            if b >= x_max {
                return T_MAX;
            }
            a = b;
            fa = fb;
            b = (b + step).min(x_max);
            fb = f(b);
        }
        // Illinois regula falsi: superlinear, never leaves the bracket.
        let mut side = 0i8;
        for _ in 0..100 {
            let x = (a * fb - b * fa) / (fb - fa);
            if !(x > a && x < b) || (b - a) < 1e-13 {
                break;
            }
            let fx = f(x);
            if fx == 0.0 {
                return libm::exp(x);
            }
            if (fx < 0.0) == (fa < 0.0) {
                a = x;
                fa = fx;
                if side == -1 {
                    fb *= 0.5;
                }
                side = -1;
            } else {
                b = x;
                fb = fx;
                if side == 1 {
                    fa *= 0.5;
                }
                side = 1;
            }
            if (b - a) < 1e-12 {
                break;
            }
        }
        libm::exp(0.5 * (a + b))
    }

    /// Full midplane state at r (cm) and Σ (g cm⁻²) by direct solution.
    pub fn solve(&self, r: f64, sigma: f64) -> Midplane {
        self.midplane_at(r, sigma, self.solve_t(r, sigma))
    }
}

/// The thesis' pre-computed (r, Σ) table [E17 App. A]: ln T_mid on a grid of radii
/// (the disc cell centres) × log-spaced Σ, linear interpolation in ln Σ within a radius.
#[derive(Clone, Debug, PartialEq)]
pub struct ThermalTable {
    ln_sigma_min: f64,
    d_ln_sigma: f64,
    n_sigma: usize,
    ln_t: Vec<f64>,
}

/// Lowest Σ of the table, g cm⁻²; below it T is the thin-disc limit, which no longer
/// depends on Σ (the Σ-terms of the balance are ~κΣ ≲ 1e-8 of the thin term there).
pub const TABLE_SIGMA_MIN: f64 = 1e-8;
/// Highest Σ of the table, g cm⁻²; above it the direct solver is used.
pub const TABLE_SIGMA_MAX: f64 = 1e6;

impl ThermalTable {
    /// Builds the table at radii `r` (cm) with `per_decade` Σ nodes per decade.
    pub fn build(params: &ThermalParams, r: &[f64], per_decade: usize) -> ThermalTable {
        let ln_sigma_min = libm::log(TABLE_SIGMA_MIN);
        let decades = libm::log10(TABLE_SIGMA_MAX / TABLE_SIGMA_MIN);
        let n_sigma = (decades * per_decade as f64).round() as usize + 1;
        let d_ln_sigma = (libm::log(TABLE_SIGMA_MAX) - ln_sigma_min) / (n_sigma - 1) as f64;
        let mut ln_t = Vec::with_capacity(r.len() * n_sigma);
        for &ri in r {
            for k in 0..n_sigma {
                let s = libm::exp(ln_sigma_min + d_ln_sigma * k as f64);
                ln_t.push(libm::log(params.solve_t(ri, s)));
            }
        }
        ThermalTable {
            ln_sigma_min,
            d_ln_sigma,
            n_sigma,
            ln_t,
        }
    }

    /// Midplane temperature (K) and its slope ∂ln T/∂ln Σ at radius node `i` and Σ
    /// (g cm⁻²). `None` above the table range, and where two neighbouring nodes differ by
    /// more than a factor 1.3 in T (a thermal-instability jump that linear interpolation
    /// would smear): the caller then solves directly.
    #[inline]
    pub fn t(&self, i: usize, sigma: f64) -> Option<(f64, f64)> {
        let row = &self.ln_t[i * self.n_sigma..(i + 1) * self.n_sigma];
        if sigma <= TABLE_SIGMA_MIN {
            return Some((libm::exp(row[0]), 0.0));
        }
        if sigma > TABLE_SIGMA_MAX {
            return None;
        }
        let x = (libm::log(sigma) - self.ln_sigma_min) / self.d_ln_sigma;
        let k = (x as usize).min(self.n_sigma - 2);
        let d = row[k + 1] - row[k];
        if d.abs() > JUMP {
            return None;
        }
        let w = x - k as f64;
        Some((libm::exp(row[k] + w * d), d / self.d_ln_sigma))
    }
}

/// Largest ln T step between table nodes that is interpolated (ln 1.3).
const JUMP: f64 = 0.262_364_264_467_491_1;

impl ThermalParams {
    /// Midplane temperature (K) and ∂ln T/∂ln Σ by direct solution (the slope by a
    /// one-sided difference over 1 % in Σ).
    pub fn solve_t_slope(&self, r: f64, sigma: f64) -> (f64, f64) {
        let t = self.solve_t(r, sigma);
        if sigma <= 0.0 {
            return (t, 0.0);
        }
        let t2 = self.solve_t(r, sigma * 1.01);
        let s = libm::log(t2 / t) / libm::log(1.01);
        // A jump between branches is not a slope the linearisation should follow.
        (t, if s.abs() < 5.0 { s } else { 0.0 })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::units::{AU_CM, M_SUN_G};

    fn params(irr: bool) -> ThermalParams {
        ThermalParams {
            alpha: 2e-3,
            m_star: M_SUN_G,
            mu: 2.34,
            t_background: 10.0,
            irradiation: irr.then(|| Irradiation {
                t_star: 4000.0,
                r_star: 2.0 * crate::units::R_SUN_CM,
                flaring: 9.0 / 7.0,
            }),
        }
    }

    #[test]
    fn solution_satisfies_the_energy_balance() {
        let p = params(false);
        for &r_au in &[0.1, 1.0, 5.0, 30.0, 300.0] {
            for &s in &[1e-10, 1e-3, 1.0, 100.0, 1e4, 1e5] {
                let r = r_au * AU_CM;
                let t = p.solve_t(r, s);
                let res = p.residual(r, p.omega(r), s, libm::log(t));
                assert!(t >= 10.0 && t.is_finite(), "r={r_au} Σ={s}: T={t}");
                if t > 10.0 && t < T_MAX {
                    assert!(res.abs() < 1e-6, "r={r_au} Σ={s}: residual {res}");
                }
            }
        }
    }

    #[test]
    fn optically_thick_limit_matches_the_closed_form() {
        // τ ≫ 1: T⁴ = 27/(128σ) κ Σ² ν Ω² (one-zone thick limit). In the metal-grain regime
        // κ = 0.1 T^½ and ν ∝ T this gives T^2.5 = 27/(128σ) 0.1 Σ² α (k/μm_H) Ω.
        let p = params(false);
        let r = 1.0 * AU_CM;
        let s = 1700.0;
        let om = p.omega(r);
        let c = 27.0 / (128.0 * SIGMA_SB_CGS) * 0.1 * s * s * p.alpha * p.cs2_per_t() * om;
        let t_closed = libm::pow(c, 1.0 / 2.5);
        let t = p.solve_t(r, s);
        assert!(
            t > 203.0 && t < 981.0,
            "metal-grain regime expected, T = {t}"
        );
        // The surface and thin terms add 4/(3τ) ≈ 1e-4 relative to T⁴.
        assert!((t / t_closed - 1.0).abs() < 1e-3, "{t} vs {t_closed}");
    }

    #[test]
    fn handles_extreme_surface_densities_and_temperatures() {
        // Issue 5 stress: Σ from 1e-10 to 1e5 g cm⁻², T from 10 to 3000 K and beyond.
        for irr in [false, true] {
            let p = params(irr);
            let mut tmax: f64 = 0.0;
            let mut tmin: f64 = 1e9;
            for i in 0..=60 {
                let r = 0.05 * AU_CM * libm::pow(10.0, i as f64 / 15.0);
                for k in 0..=75 {
                    let s = libm::pow(10.0, -10.0 + k as f64 / 5.0);
                    let m = p.solve(r, s);
                    assert!(m.t.is_finite() && m.t >= 10.0, "r={r} Σ={s}");
                    assert!(m.nu > 0.0 && m.h > 0.0 && m.rho >= 0.0 && m.kappa > 0.0);
                    tmax = tmax.max(m.t);
                    tmin = tmin.min(m.t);
                }
            }
            assert!(
                tmin <= 10.5 && tmax >= 3000.0,
                "range covered: {tmin}..{tmax}"
            );
        }
    }

    #[test]
    fn irradiation_raises_the_floor() {
        let (p0, p1) = (params(false), params(true));
        let r = 10.0 * AU_CM;
        let (a, b) = (p0.solve_t(r, 1e-3), p1.solve_t(r, 1e-3));
        assert!(b > a && b > 20.0, "{a} {b}");
    }

    #[test]
    fn table_matches_direct_solution() {
        // Linear interpolation in ln Σ: the error is largest at the opacity-regime kinks
        // (first order there), small elsewhere (second order).
        let p = params(false);
        let r: Vec<f64> = (0..20)
            .map(|i| 0.1 * AU_CM * libm::pow(10.0, i as f64 / 5.0))
            .collect();
        let mut worst = [0.0f64; 2];
        let mut mean = [0.0f64; 2];
        for (m, per) in [16usize, 32].into_iter().enumerate() {
            let tab = ThermalTable::build(&p, &r, per);
            let mut cnt = 0.0;
            for (i, &ri) in r.iter().enumerate() {
                for k in 0..400 {
                    let s = libm::pow(10.0, -11.0 + 16.0 * (k as f64 + 0.37) / 400.0);
                    let t_dir = p.solve_t(ri, s);
                    let t_tab = tab.t(i, s).map_or(t_dir, |x| x.0);
                    let e = (t_tab / t_dir - 1.0).abs();
                    worst[m] = worst[m].max(e);
                    mean[m] += e;
                    cnt += 1.0;
                }
            }
            mean[m] /= cnt;
        }
        println!(
            "table error 16/dec: max {} mean {}; 32/dec: max {} mean {}",
            worst[0], mean[0], worst[1], mean[1]
        );
        assert!(worst[0] < 0.06 && mean[0] < 2e-3, "{worst:?} {mean:?}");
        assert!(
            worst[1] < 0.6 * worst[0] && mean[1] < 0.6 * mean[0],
            "{worst:?} {mean:?}"
        );
        assert!(ThermalTable::build(&p, &r[..1], 4).t(0, 2e6).is_none());
    }
}
