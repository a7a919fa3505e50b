//! Bell & Lin (1994, ApJ 427, 987) Rosseland mean opacities, κ = κ_i ρ^a_i T^b_i (cgs).
//!
//! Coefficients of Bell & Lin (1994). The regimes are combined with nested min/max in
//! log space instead of fixed temperature intervals: that is continuous by construction
//! and skips regimes that do not exist at low density (at ρ = 1e-11 the
//! non-monotonic transitions), without any branch on precomputed transition temperatures.

/// ln κ_i for the eight regimes; κ_i in cgs (cm² g⁻¹ with ρ in g cm⁻³, T in K).
const LN_K: [f64; 8] = [
    -8.517_193_191_416_238,   // ln 2e-4    ice grains
    37.534_508_668_464_674,   // ln 2e16    evaporation of ice grains
    -2.302_585_092_994_045_5, // ln 0.1     metal grains
    187.202_539_713_077_64,   // ln 2e81    evaporation of metal grains
    -18.420_680_743_952_367,  // ln 1e-8    molecules
    -82.893_063_347_785_64,   // ln 1e-36   H⁻ scattering
    46.457_166_967_989_075,   // ln 1.5e20  bound–free / free–free
    -1.055_552_799_207_662_8, // ln 0.348   electron scattering
];
/// Density exponents a_i.
const A: [f64; 8] = [0.0, 0.0, 0.0, 1.0, 2.0 / 3.0, 1.0 / 3.0, 1.0, 0.0];
/// Temperature exponents b_i.
const B: [f64; 8] = [2.0, -7.0, 0.5, -24.0, 3.0, 10.0, -2.5, 0.0];

/// Natural log of the Bell & Lin (1994) opacity in cm² g⁻¹, from ln ρ (ρ in g cm⁻³) and
/// ln T (T in K). Linear in the logs, so no transcendental call is needed here.
#[inline]
pub fn ln_kappa(ln_rho: f64, ln_t: f64) -> f64 {
    ln_kappa_grains_scaled(ln_rho, ln_t, 0.0)
}

/// As [`ln_kappa`], with the four grain regimes (ice, ice evaporation, metal grains, metal
/// evaporation) multiplied by a reduction factor f = exp(`ln_f_grain`) (decision E3,
/// envelope grain depletion); the molecular and higher-temperature laws are unchanged.
#[inline]
pub fn ln_kappa_grains_scaled(ln_rho: f64, ln_t: f64, ln_f_grain: f64) -> f64 {
    let l = |i: usize| {
        let g = if i < 4 { ln_f_grain } else { 0.0 };
        LN_K[i] + g + A[i] * ln_rho + B[i] * ln_t
    };
    // A rising law followed by a falling one meets it from below (min); a falling law
    // followed by a rising one, or two rising laws, meet from above (max).
    let k78 = l(6).max(l(7));
    let k678 = l(5).min(k78);
    let k5 = l(4).max(k678);
    let k4 = l(3).max(k5);
    let k3 = l(2).min(k4);
    let k2 = l(1).max(k3);
    l(0).min(k2)
}

/// Natural log of the grain-free part of Bell & Lin (1994) (molecules, H⁻, bound–free /
/// free–free, electron scattering: rows 5–8 of Bell & Lin (1994)), κ in cm² g⁻¹.
#[inline]
pub fn ln_kappa_gas(ln_rho: f64, ln_t: f64) -> f64 {
    let l = |i: usize| LN_K[i] + A[i] * ln_rho + B[i] * ln_t;
    l(4).max(l(5).min(l(6).max(l(7))))
}

/// Bell & Lin (1994) opacity in cm² g⁻¹ for ρ in g cm⁻³ and T in K.
pub fn kappa(rho: f64, t: f64) -> f64 {
    libm::exp(ln_kappa(libm::log(rho), libm::log(t)))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn law(i: usize, rho: f64, t: f64) -> f64 {
        libm::exp(LN_K[i]) * libm::pow(rho, A[i]) * libm::pow(t, B[i])
    }

    #[test]
    fn coefficients_match_the_table() {
        let k = [2e-4, 2e16, 0.1, 2e81, 1e-8, 1e-36, 1.5e20, 0.348];
        for (i, &ki) in k.iter().enumerate() {
            assert!((libm::exp(LN_K[i]) / ki - 1.0).abs() < 1e-14, "regime {i}");
        }
    }

    #[test]
    fn regimes_and_transitions_at_rho_1e_9() {
        // Continuity of Bell & Lin (1994) at ρ = 1e-9: transitions at 167, 203, 981, 1572, 3728, 10330 K.
        let rho = 1e-9;
        let mid = [
            (100.0, 0),
            (185.0, 1),
            (500.0, 2),
            (1200.0, 3),
            (2500.0, 4),
            (6000.0, 5),
        ];
        for (t, i) in mid {
            let rel = kappa(rho, t) / law(i, rho, t) - 1.0;
            assert!(rel.abs() < 1e-12, "T = {t}: expected regime {i}, rel {rel}");
        }
        for t in [167.0_f64, 203.0, 981.0, 1572.0, 3728.0] {
            // continuity across each transition: values 0.1 % either side agree to a few %.
            let lo = kappa(rho, t * 0.999);
            let hi = kappa(rho, t * 1.001);
            assert!((lo / hi - 1.0).abs() < 0.05, "jump at {t}: {lo} {hi}");
        }
    }

    #[test]
    fn low_density_skips_the_missing_regime() {
        // At ρ = 1e-11 regime 7 does not exist (Bell & Lin (1994)); the law must stay
        // continuous and never exceed both neighbours.
        let rho = 1e-11;
        let mut prev = kappa(rho, 10.0);
        let mut t: f64 = 10.0;
        while t < 1e5 {
            t *= 1.001;
            let k = kappa(rho, t);
            assert!(k.is_finite() && k > 0.0);
            assert!((k / prev).ln().abs() < 0.03, "discontinuity at T = {t}");
            prev = k;
        }
    }
}
