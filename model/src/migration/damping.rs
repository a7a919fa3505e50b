//! Eccentricity and inclination damping time scales ([E17 §3.3], [E17 (3.38)–(3.42)]).
//! All times in the unit of the `t_wave` or `tau_mig` passed in.

use serde::{Deserialize, Serialize};

/// Type I damping prescription. Type II always uses (3.42): the Cresswell & Nelson fits
/// are not meant for gap-opening planets and their short τ_e there causes the spurious
/// outward migration of [E17 §4.3–4.4].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DampingModel {
    /// Cresswell & Nelson (2008) fits (3.40)–(3.41): the thesis' adopted fix (default).
    #[default]
    #[serde(rename = "cresswell_nelson_2008")]
    CresswellNelson2008,
    /// Fogg & Nelson (2007) (3.38) with efficiency Q_e: the thesis' "nominal" model.
    #[serde(rename = "fogg_nelson_2007")]
    FoggNelson2007,
}

/// Tanaka & Ward (2004) wave time t_wave = (M⋆/m)(M⋆/(Σ a²)) h⁴ Ω⁻¹ (3.39), in the unit
/// of `inv_omega`. `mass_ratio` = m/M⋆, `disc_ratio` = Σ a²/M⋆ (dimensionless).
#[inline]
pub fn t_wave(mass_ratio: f64, disc_ratio: f64, h: f64, inv_omega: f64) -> f64 {
    let h2 = h * h;
    h2 * h2 / (mass_ratio * disc_ratio) * inv_omega
}

/// Cresswell & Nelson (2008) (τ_e, τ_i) from t_wave (3.40)–(3.41), with ẽ = e/h and
/// ĩ = i/h. At e = i = 0 they are t_wave/0.780 and t_wave/0.544 (Tanaka & Ward 2004).
/// The cubic fits stay ≥ 0.88 for all ẽ, ĩ ≥ 0, so the time scales stay positive.
pub fn cresswell_nelson(t_wave: f64, e: f64, i: f64, h: f64) -> (f64, f64) {
    let (et, it) = (e / h, i / h);
    let fe = 1.0 - 0.14 * et * et + 0.06 * et * et * et + 0.18 * et * it * it;
    let fi = 1.0 - 0.30 * it * it + 0.24 * it * it * it + 0.14 * it * et * et;
    (t_wave / 0.780 * fe, t_wave / 0.544 * fi)
}

/// Fogg & Nelson (2007) τ_e = τ_i = (Q_e/0.78) t_wave (1 + ¼ (e/h)³) (3.38).
pub fn fogg_nelson(t_wave: f64, e: f64, h: f64, q_e: f64) -> f64 {
    let et = e / h;
    q_e / 0.78 * t_wave * (1.0 + 0.25 * et * et * et)
}

/// Type II damping τ_e = τ_i = |τ_mig|/10 (3.42).
#[inline]
pub fn type2(tau_mig: f64) -> f64 {
    tau_mig.abs() / TYPE2_RATIO
}

/// Ratio |τ_mig|/τ_e in type II (3.42).
pub const TYPE2_RATIO: f64 = 10.0;
