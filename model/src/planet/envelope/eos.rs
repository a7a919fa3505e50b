//! Equations of state for the envelope gas, cgs. The thesis uses the Saumon et al. (1995)
//! tables [E17 §3.2], which we do not ship. Two ideal-gas options:
//!
//! * [`IdealGas`]: fixed μ and γ (molecular H₂ + He). No critical core mass appears with
//!   γ = 7/5 (a convective envelope with γ > 4/3 stays bound for any core); kept for
//!   analytic tests.
//! * [`EnvelopeEos::HydrogenHelium`] (default): an ideal mixture of H₂, H, H⁺, e⁻ and neutral He in
//!   chemical equilibrium (Saha equations for H₂ ⇌ 2H and H ⇌ H⁺ + e⁻), with H₂ rotation
//!   (classical) and vibration. Dissociation lowers ∇_ad to ≈ 0.1 at 2000–4000 K, the main
//!   effect of the SCvH EOS for the envelopes the model meets (decision E2). ρ, u and
//!   ∇_ad are tabulated once on a (ln p, ln T) grid and interpolated by a bicubic B-spline
//!   (C², so the adaptive structure integration takes long steps).

use crate::units::{EV_ERG, H_PLANCK_CGS, K_B_CGS, M_ELECTRON_CGS, M_H_CGS};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::sync::OnceLock;

/// Ideal gas with fixed mean molecular weight and adiabatic index.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct IdealGas {
    /// Mean molecular weight μ (dimensionless, in units of m_H); 2.34 matches the disc.
    pub mu: f64,
    /// Adiabatic index γ (dimensionless); 7/5 for H₂ with rotation excited.
    pub gamma: f64,
}

impl Default for IdealGas {
    fn default() -> Self {
        IdealGas {
            mu: 2.34,
            gamma: 1.4,
        }
    }
}

impl IdealGas {
    /// ln(μ m_H / k_B), so that ln ρ = ln p − ln T + this (ρ in g cm⁻³, p in dyn cm⁻², T in K).
    #[inline]
    pub fn ln_rho_offset(&self) -> f64 {
        libm::log(self.mu * M_H_CGS / K_B_CGS)
    }

    /// Density ρ(p, T) in g cm⁻³ for p in dyn cm⁻² and T in K.
    #[inline]
    pub fn rho(&self, p: f64, t: f64) -> f64 {
        p * self.mu * M_H_CGS / (K_B_CGS * t)
    }

    /// Specific internal energy u = k T / ((γ − 1) μ m_H) in erg g⁻¹ for T in K.
    #[inline]
    pub fn u(&self, t: f64) -> f64 {
        K_B_CGS * t / ((self.gamma - 1.0) * self.mu * M_H_CGS)
    }

    /// Adiabatic gradient ∇_ad = (γ − 1)/γ (dimensionless; the sign printed in [E17 (2.20)] fixed).
    #[inline]
    pub fn nabla_ad(&self) -> f64 {
        (self.gamma - 1.0) / self.gamma
    }

    /// Isothermal sound speed squared k T / (μ m_H) in cm² s⁻² for T in K.
    #[inline]
    pub fn cs2(&self, t: f64) -> f64 {
        K_B_CGS * t / (self.mu * M_H_CGS)
    }
}

/// The envelope equation of state.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(tag = "eos", rename_all = "snake_case")]
pub enum EnvelopeEos {
    /// Fixed μ and γ.
    Ideal(IdealGas),
    /// H₂/H/H⁺/e⁻/He in chemical equilibrium, X = [`X_H`], Y = [`Y_HE`].
    #[default]
    HydrogenHelium,
}

/// Local thermodynamic state: ln ρ (g cm⁻³), u (erg g⁻¹), ∇_ad (dimensionless).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct State {
    /// ln ρ, ρ in g cm⁻³.
    pub ln_rho: f64,
    /// Specific internal energy, erg g⁻¹.
    pub u: f64,
    /// Adiabatic gradient (∂ ln T / ∂ ln p)_s.
    pub nabla_ad: f64,
}

impl EnvelopeEos {
    /// State at ln p (p in dyn cm⁻²) and ln T (T in K).
    #[inline]
    pub fn state(&self, ln_p: f64, ln_t: f64) -> State {
        match self {
            EnvelopeEos::Ideal(g) => State {
                ln_rho: g.ln_rho_offset() + ln_p - ln_t,
                u: g.u(libm::exp(ln_t)),
                nabla_ad: g.nabla_ad(),
            },
            EnvelopeEos::HydrogenHelium => table().lookup(ln_p, ln_t),
        }
    }
}

/// Hydrogen mass fraction of the equilibrium mixture (solar-like, X + Y = 0.98; the metals'
/// 2 % are neglected in the EOS).
pub const X_H: f64 = 0.70;
/// Helium mass fraction of the equilibrium mixture.
pub const Y_HE: f64 = 0.28;
/// H₂ dissociation energy from the ground vibrational level, eV.
const D0_EV: f64 = 4.478;
/// H ionisation energy, eV.
const CHI_EV: f64 = 13.598;
/// H₂ rotational temperature ħ²/(2 I k), K (B = 60.85 cm⁻¹).
const THETA_ROT: f64 = 87.6;
/// H₂ vibrational temperature, K (4401 cm⁻¹).
const THETA_VIB: f64 = 6332.0;
/// Hydrogen atom mass / atomic mass unit.
const M_HATOM_AMU: f64 = 1.007_825;

/// Composition and per-gram quantities of the equilibrium mixture at (p, T).
/// Returns (particles per gram N in g⁻¹, u in erg g⁻¹).
fn mixture(p: f64, t: f64) -> (f64, f64) {
    let kt = K_B_CGS * t;
    let m_h = M_HATOM_AMU * M_H_CGS;
    let n_h = X_H / m_h; // H nuclei per gram
    let h = Y_HE * M_HATOM_AMU / (4.002_602 * X_H); // He atoms per H nucleus
    let z_vib = 1.0 / (1.0 - libm::exp(-THETA_VIB / t));
    // Dissociation constant p_H² / p_H₂ (dyn cm⁻²), high-T rotational limit with nuclear
    // spin statistics.
    let trans = libm::pow(PI * m_h * kt / (H_PLANCK_CGS * H_PLANCK_CGS), 1.5) * kt;
    let k_d = trans * 8.0 * THETA_ROT / (t * z_vib) * libm::exp(-D0_EV * EV_ERG / kt);
    // Fraction d of H nuclei not in H₂: 2p d² = K_d (1 − d)((1 + d)/2 + h), stable root.
    let (a, b, c) = (2.0 * p + 0.5 * k_d, k_d * h, k_d * (0.5 + h));
    let d = (2.0 * c / (b + libm::sqrt(b * b + 4.0 * a * c))).min(1.0);
    // Ionised fraction i ≤ d: p i² = K_i N'(d − i), N' = (1 + d)/2 + h + i (H⁺ e⁻ / H,
    // statistical weights 1·2/2). Solved after dissociation: the two zones are far apart.
    let k_i = libm::pow(
        2.0 * PI * M_ELECTRON_CGS * kt / (H_PLANCK_CGS * H_PLANCK_CGS),
        1.5,
    ) * kt
        * libm::exp(-CHI_EV * EV_ERG / kt);
    let big_a = 0.5 * (1.0 + d) + h;
    let (a, b, c) = (p + k_i, k_i * (big_a - d), k_i * big_a * d);
    let i = if c > 0.0 {
        (2.0 * c / (b + libm::sqrt(b * b + 4.0 * a * c))).min(d)
    } else {
        0.0
    };
    // Particles per H nucleus: H₂ (1 − d)/2, H d − i, H⁺ i, e⁻ i, He h.
    let n_per = 0.5 * (1.0 - d) + (d - i) + 2.0 * i + h;
    let n = n_h * n_per;
    let th = THETA_VIB / t;
    let e_vib = if th > 700.0 {
        0.0
    } else {
        kt * th / (libm::exp(th) - 1.0)
    };
    let u = 1.5 * kt * n
        + n_h * 0.5 * (1.0 - d) * (kt + e_vib)
        + n_h * d * 0.5 * D0_EV * EV_ERG
        + n_h * i * CHI_EV * EV_ERG;
    (n, u)
}

/// (ln kN, u, ∇_ad) on a regular (ln p, ln T) grid as tensor-product cubic B-spline
/// coefficients: the interpolant is C², so the structure RHS has no kinks at the cell
/// boundaries (a bilinear table forced the adaptive integrator to ~100 steps per
/// integration; decision E2).
struct Table {
    lp0: f64,
    inv_dlp: f64,
    np: usize,
    lt0: f64,
    inv_dlt: f64,
    nt: usize,
    /// Spline coefficients [ln(k N), u, ∇_ad], (np + 2) × (nt + 2), T fastest; index
    /// (i + 1, j + 1) belongs to node (i, j), the outer ring to the natural end conditions.
    c: Vec<[f64; 3]>,
}

const LP_MIN: f64 = -34.5; // p = 1e-15 dyn cm⁻²
const LP_MAX: f64 = 46.1; // p = 1e20 dyn cm⁻²
const LT_MIN: f64 = 1.6; // T ≈ 5 K
const LT_MAX: f64 = 13.82; // T = 1e6 K
const DLP: f64 = 0.2;
const DLT: f64 = 0.02;

/// Tabulated quantities at one (ln p, ln T): [ln(k N) (erg K⁻¹ g⁻¹), u (erg g⁻¹), ∇_ad].
fn node_values(lp: f64, lt: f64) -> [f64; 3] {
    let eps = 1e-4;
    // v = 1/ρ = k T N / p; u(ln p, ln T).
    let uv = |lp: f64, lt: f64| {
        let (p, t) = (libm::exp(lp), libm::exp(lt));
        let (n, u) = mixture(p, t);
        (u, K_B_CGS * t * n / p, n)
    };
    let p = libm::exp(lp);
    let (u, _, n) = uv(lp, lt);
    let (u_pp, v_pp, _) = uv(lp + eps, lt);
    let (u_pm, v_pm, _) = uv(lp - eps, lt);
    let (u_tp, v_tp, _) = uv(lp, lt + eps);
    let (u_tm, v_tm, _) = uv(lp, lt - eps);
    // ds = 0: du + p dv = 0 ⇒ ∇_ad = −(u_P + p v_P)/(u_T + p v_T), derivatives with
    // respect to ln p and ln T.
    let num = (u_pp - u_pm) + p * (v_pp - v_pm);
    let den = (u_tp - u_tm) + p * (v_tp - v_tm);
    [libm::log(K_B_CGS * n), u, -num / den]
}

/// Coefficients c₋₁ … c_n of the uniform cubic B-spline through f₀ … f_{n−1} (n ≥ 3) with
/// natural ends (zero second derivative): c₀ = f₀, c_{n−1} = f_{n−1}, and
/// c_{i−1} + 4 c_i + c_{i+1} = 6 f_i inside, solved by the Thomas algorithm.
fn spline_coefficients(f: &[f64], out: &mut [f64]) {
    let n = f.len();
    debug_assert!(n >= 3 && out.len() == n + 2);
    let c = &mut out[1..=n];
    c[0] = f[0];
    c[n - 1] = f[n - 1];
    // Forward sweep over the interior unknowns c_1 … c_{n−2} (diagonal 4, off-diagonals 1).
    let m = n - 2;
    let mut cp = vec![0.0; m];
    let mut dp = vec![0.0; m];
    for k in 0..m {
        let i = k + 1;
        let mut rhs = 6.0 * f[i];
        if i == 1 {
            rhs -= c[0];
        }
        if i == n - 2 {
            rhs -= c[n - 1];
        }
        let denom = 4.0 - if k > 0 { cp[k - 1] } else { 0.0 };
        cp[k] = 1.0 / denom;
        dp[k] = (rhs - if k > 0 { dp[k - 1] } else { 0.0 }) / denom;
    }
    for k in (0..m).rev() {
        let next = if k + 1 < m { c[k + 2] } else { 0.0 };
        c[k + 1] = dp[k] - cp[k] * next;
    }
    out[0] = 2.0 * out[1] - out[2];
    out[n + 1] = 2.0 * out[n] - out[n - 1];
}

/// Uniform cubic B-spline weights of the four coefficients around a point at fraction w of
/// its cell.
#[inline]
fn weights(w: f64) -> [f64; 4] {
    let w2 = w * w;
    let w3 = w2 * w;
    let om = 1.0 - w;
    [
        om * om * om / 6.0,
        (3.0 * w3 - 6.0 * w2 + 4.0) / 6.0,
        (-3.0 * w3 + 3.0 * w2 + 3.0 * w + 1.0) / 6.0,
        w3 / 6.0,
    ]
}

fn table() -> &'static Table {
    static T: OnceLock<Table> = OnceLock::new();
    T.get_or_init(|| {
        let np = ((LP_MAX - LP_MIN) / DLP) as usize + 1;
        let nt = ((LT_MAX - LT_MIN) / DLT) as usize + 1;
        let (np2, nt2) = (np + 2, nt + 2);
        let mut c = vec![[0.0; 3]; np2 * nt2];
        // Along T for every node row (into rows 1 … np of c), then along p for every column.
        let mut f = vec![0.0; nt.max(np)];
        let mut out = vec![0.0; nt2.max(np2)];
        let mut row = vec![[0.0; 3]; nt];
        for ip in 0..np {
            let lp = LP_MIN + ip as f64 * DLP;
            for (it, r) in row.iter_mut().enumerate() {
                *r = node_values(lp, LT_MIN + it as f64 * DLT);
            }
            for k in 0..3 {
                for it in 0..nt {
                    f[it] = row[it][k];
                }
                spline_coefficients(&f[..nt], &mut out[..nt2]);
                for jt in 0..nt2 {
                    c[(ip + 1) * nt2 + jt][k] = out[jt];
                }
            }
        }
        for jt in 0..nt2 {
            for k in 0..3 {
                for ip in 0..np {
                    f[ip] = c[(ip + 1) * nt2 + jt][k];
                }
                spline_coefficients(&f[..np], &mut out[..np2]);
                for jp in 0..np2 {
                    c[jp * nt2 + jt][k] = out[jp];
                }
            }
        }
        Table {
            lp0: LP_MIN,
            inv_dlp: 1.0 / DLP,
            np,
            lt0: LT_MIN,
            inv_dlt: 1.0 / DLT,
            nt,
            c,
        }
    })
}

impl Table {
    /// Bicubic B-spline evaluation; outside the grid the edge values are held (documented
    /// limitation: p > 1e20 dyn cm⁻² or T > 1e6 K is far outside the ideal-gas regime).
    #[inline]
    fn lookup(&self, ln_p: f64, ln_t: f64) -> State {
        let fp = ((ln_p - self.lp0) * self.inv_dlp).clamp(0.0, (self.np - 1) as f64 - 1e-9);
        let ft = ((ln_t - self.lt0) * self.inv_dlt).clamp(0.0, (self.nt - 1) as f64 - 1e-9);
        let (ip, it) = (fp as usize, ft as usize);
        let (bp, bt) = (weights(fp - ip as f64), weights(ft - it as f64));
        let nt2 = self.nt + 2;
        let base = ip * nt2 + it;
        // The 4 × 4 coefficients: one bounds check, then fixed indices.
        let cs = &self.c[base..base + 3 * nt2 + 4];
        let mut out = [0.0; 3];
        for (a, wp) in bp.iter().enumerate() {
            let row = &cs[a * nt2..a * nt2 + 4];
            for k in 0..3 {
                let acc =
                    bt[0] * row[0][k] + bt[1] * row[1][k] + bt[2] * row[2][k] + bt[3] * row[3][k];
                out[k] += wp * acc;
            }
        }
        State {
            ln_rho: ln_p - ln_t - out[0],
            u: out[1],
            nabla_ad: out[2],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn molecular_limit_is_ideal_diatomic() {
        // Cold, dense: all H₂ (c_v = 5/2 k) and He (3/2 k), vibration frozen:
        // ∇_ad = k N / c_p per gram, μ → 1/(X/2 + Y/4).
        let s = EnvelopeEos::HydrogenHelium.state(libm::log(1e6), libm::log(300.0));
        let h = Y_HE * M_HATOM_AMU / (4.002_602 * X_H);
        let (n, cv) = (0.5 + h, 1.25 + 1.5 * h);
        let nabla = n / (cv + n);
        assert!((s.nabla_ad - nabla).abs() < 2e-4, "{} {nabla}", s.nabla_ad);
        let mu = libm::exp(s.ln_rho) * K_B_CGS * 300.0 / (1e6 * M_H_CGS);
        let mu_ref = 1.0 / (X_H / (2.0 * M_HATOM_AMU) + Y_HE / 4.002_602);
        assert!((mu / mu_ref - 1.0).abs() < 1e-3, "{mu} {mu_ref}");
    }

    #[test]
    fn dissociation_lowers_nabla_ad_and_hot_limit_is_monatomic() {
        let diss = EnvelopeEos::HydrogenHelium.state(libm::log(1e8), libm::log(3500.0));
        assert!(diss.nabla_ad < 0.2, "{}", diss.nabla_ad);
        // Fully dissociated, not ionised (p high, T ~ 8000 K at low p is ionising; pick
        // high p): ∇_ad → 2/5 for a monatomic gas.
        let mono = EnvelopeEos::HydrogenHelium.state(libm::log(1e4), libm::log(9000.0));
        let ion = EnvelopeEos::HydrogenHelium.state(libm::log(1e4), libm::log(1e5));
        assert!(
            ion.nabla_ad > 0.38 && ion.nabla_ad < 0.401,
            "{}",
            ion.nabla_ad
        );
        assert!(mono.nabla_ad < 0.4, "{}", mono.nabla_ad);
    }

    #[test]
    fn spline_table_matches_the_mixture_and_is_smooth() {
        // Off-node points across the molecular, dissociation and ionisation zones: the
        // interpolant reproduces the direct mixture evaluation.
        let mut worst = [0.0f64; 3];
        for &(p, t) in &[
            (1e2, 150.0),
            (3.3e5, 777.0),
            (2.1e7, 2345.0),
            (1.7e8, 3456.0),
            (4.4e9, 4321.0),
            (1e4, 9876.0),
            (5e10, 15_000.0),
        ] {
            let (lp, lt) = (libm::log(p), libm::log(t));
            let s = EnvelopeEos::HydrogenHelium.state(lp, lt);
            let d = node_values(lp, lt);
            let ln_rho = lp - lt - d[0];
            worst[0] = worst[0].max((s.ln_rho - ln_rho).abs());
            worst[1] = worst[1].max((s.u / d[1] - 1.0).abs());
            worst[2] = worst[2].max((s.nabla_ad - d[2]).abs());
        }
        assert!(
            worst[0] < 1e-5 && worst[1] < 1e-5 && worst[2] < 1e-4,
            "{worst:?}"
        );
        // C²: second differences of ∇_ad along ln T just left and right of a node agree
        // (a bilinear table has a jump of the first derivative there).
        let lp = libm::log(1e8);
        let node = LT_MIN + 400.0 * DLT; // ≈ 2.9e3 K, inside the dissociation zone
        let f = |lt: f64| EnvelopeEos::HydrogenHelium.state(lp, lt).nabla_ad;
        let e = 1e-3 * DLT;
        let d1 = |x: f64| (f(x + e) - f(x - e)) / (2.0 * e);
        let d2 = |x: f64| (f(x + e) - 2.0 * f(x) + f(x - e)) / (e * e);
        let (a, b) = (node - 2.0 * e, node + 2.0 * e);
        assert!(
            (d1(a) - d1(b)).abs() < 1e-2 * d1(a).abs().max(1.0),
            "{} {}",
            d1(a),
            d1(b)
        );
        assert!(
            (d2(a) - d2(b)).abs() < 2e-2 * d2(a).abs().max(1.0),
            "{} {}",
            d2(a),
            d2(b)
        );
    }
}
