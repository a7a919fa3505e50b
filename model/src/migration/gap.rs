//! Gap opening: the Crida, Morbidelli & Masset (2006) criterion [E17 (3.35)].
//!
//! Crida's form is P = ¾ H/r_H + 50/(q ℛ) ≤ 1 with ℛ = a²Ω/ν. With r_H = a (q/3)^⅓ the
//! first term is ¾·3^⅓ h q^−⅓ ≈ 1.0817 h q^−⅓; the thesis prints it without the 1.0817
//! (decision M9). [`GapCoefficient`] selects which.

use serde::{Deserialize, Serialize};

/// Coefficient of the pressure term h q^−⅓ in the gap criterion.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GapCoefficient {
    /// ¾·3^⅓ ≈ 1.0817, Crida et al. (2006) as published (default).
    #[default]
    #[serde(rename = "crida_2006")]
    Crida2006,
    /// 1, the thesis' printed (3.35).
    ThesisPrinted,
}

impl GapCoefficient {
    /// The numerical coefficient (dimensionless).
    pub fn value(self) -> f64 {
        match self {
            GapCoefficient::Crida2006 => 0.75 * libm::cbrt(3.0),
            GapCoefficient::ThesisPrinted => 1.0,
        }
    }
}

/// Crida parameter P = c h q^−⅓ + 50 ν/(q a² Ω) (dimensionless) for aspect ratio h,
/// mass ratio q > 0 and the inverse Reynolds number ν/(a²Ω) (= α_vis h² for an α disc).
/// A gap opens (type II) when P < 1.
pub fn crida_parameter(c: GapCoefficient, h: f64, q: f64, inv_reynolds: f64) -> f64 {
    c.value() * h / libm::cbrt(q) + 50.0 * inv_reynolds / q
}
