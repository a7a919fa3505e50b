//! Core radius, [E17 (3.9)] ("Valencia et al. 2010"). cgs.

use crate::units::M_EARTH_KG;

/// Core mass normalisation of (3.9), 5 M⊕ in g.
const M5_G: f64 = 5.0 * M_EARTH_KG * 1000.0;
/// Radius of a 5 M⊕ core at p_c = 0, cm (9800 km).
const R5_CM: f64 = 9.8e8;

/// Default pressure unit of p_c in (3.9), dyn cm⁻² (1 TPa = 10 Mbar). The thesis gives
/// none; only a large unit keeps the compression factor sane, see
/// decision G7.
pub const CORE_PRESSURE_UNIT: f64 = 1e13;

/// Core radius (3.9), cm, for core mass `m_c` (g) and core–envelope boundary pressure
/// `p_c` (dyn cm⁻²), with p_c measured in `p_unit` (dyn cm⁻²) inside the formula.
pub fn core_radius(m_c: f64, p_c: f64, p_unit: f64) -> f64 {
    let x = m_c / M5_G;
    let sx = libm::sqrt(x);
    let expo = 0.28 + 0.02 * sx;
    let l = libm::log10(1.0 + (p_c / p_unit).max(0.0) * sx);
    R5_CM * libm::pow(x, expo) * libm::pow(10.0, -(l * l * l))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::units::M_EARTH_KG;

    #[test]
    fn digest_check_values_at_zero_pressure() {
        // [E17 (3.9)] at p_c = 0: 9800 km at 5 M⊕, ≈1812 km at 0.0123 M⊕ (p_c = 0).
        let me = M_EARTH_KG * 1000.0;
        assert!((core_radius(5.0 * me, 0.0, CORE_PRESSURE_UNIT) / 9.8e8 - 1.0).abs() < 1e-12);
        let r = core_radius(0.0123 * me, 0.0, CORE_PRESSURE_UNIT) / 1e5;
        assert!((r - 1811.8).abs() < 0.5, "{r} km");
    }

    #[test]
    fn envelope_pressure_compresses_the_core() {
        let m = 10.0 * M_EARTH_KG * 1000.0;
        let r0 = core_radius(m, 0.0, CORE_PRESSURE_UNIT);
        let r1 = core_radius(m, 1e12, CORE_PRESSURE_UNIT);
        let r2 = core_radius(m, 1e13, CORE_PRESSURE_UNIT);
        assert!(r2 < r1 && r1 < r0, "{r0} {r1} {r2}");
        // p_c √(m/5M⊕) = 1 unit: factor 10^−(log10 2)³ = 0.9384.
        let m5 = 5.0 * M_EARTH_KG * 1000.0;
        let f = core_radius(m5, CORE_PRESSURE_UNIT, CORE_PRESSURE_UNIT) / 9.8e8;
        assert!(
            (f - 10f64.powf(-(2f64.log10()).powi(3))).abs() < 1e-12,
            "{f}"
        );
    }
}
