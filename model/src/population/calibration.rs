//! Disc lifetime ↔ external-wind calibration with this project's own disc
//! (`model/data/lifetime_wind.csv`, written by `popsynth bench population --calibrate`).
//!
//! The grid holds, for every Andrews disc, disc-only runs at a ladder of wind rates
//! Σ̇_wind (g cm⁻² yr⁻¹ beyond the population's wind radius, internal EUV on as in the
//! population) and the measured [`Disc::lifetime`]. Per disc, ln τ is interpolated
//! linearly in ln Σ̇ between grid nodes, and the sampler inverts that interpolant; outside
//! the grid it clamps to the end nodes (see [`Curve::wind_for`]). A global power law of
//! the Bern form, τ = τ₀ (Σ₀/100 g cm⁻²)^a (Σ̇/[`WIND_REF`])^b, is fitted to the same data
//! ([`power_law_fit`]) and shipped in the file header for comparison.

use crate::disc::{Disc, DiscParams, Forcing, Taken};
use serde::{Deserialize, Serialize};
use std::sync::OnceLock;

/// End time of every calibration run, yr: twice the 15 Myr lifetime cap.
pub const CALIBRATION_T_END: f64 = 3.0e7;

/// Wind rates Σ̇_wind of the calibration grid, g cm⁻² yr⁻¹ (half-decade steps, decision
/// P14; the disc accepts up to 10).
pub const WIND_GRID: [f64; 19] = [
    1e-9, 3e-9, 1e-8, 3e-8, 1e-7, 3e-7, 1e-6, 3e-6, 1e-5, 3e-5, 1e-4, 3e-4, 1e-3, 3e-3, 1e-2, 3e-2,
    1e-1, 3e-1, 1.0,
];

/// Reference Σ̇_wind of the power-law fit, g cm⁻² yr⁻¹.
pub const WIND_REF: f64 = 1e-5;

/// Evolves a disc alone (no planets) until it disperses or `t_end` (yr); returns the
/// lifetime in yr (None if it has not dispersed by `t_end`) and the number of steps.
pub fn disc_lifetime(params: &DiscParams, t_end: f64) -> Result<(Option<f64>, u64), String> {
    let mut disc = Disc::new(params.clone()).map_err(|e| e.to_string())?;
    let none = Forcing::default();
    let mut taken = Taken::default();
    while !disc.dispersed() && !disc.step_until(t_end, &none, &mut taken) {}
    Ok((disc.lifetime(), disc.step_counts().0))
}

/// One calibration run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GridPoint {
    /// Andrews table row (0-based).
    pub row: usize,
    /// Disc name.
    pub name: String,
    /// Initial gas mass, M_sun.
    pub mass: f64,
    /// Σ₀ at 5.2 AU, g cm⁻².
    pub sigma0: f64,
    /// Cut-off radius, AU.
    pub r_cutoff: f64,
    /// Power-law index β.
    pub beta: f64,
    /// Inner edge, AU.
    pub r_in: f64,
    /// α_vis.
    pub alpha: f64,
    /// Stellar mass, M_sun.
    pub m_star: f64,
    /// Radius beyond which the wind acts, AU.
    pub wind_radius: f64,
    /// Internal EUV ionising photon rate, s⁻¹.
    pub euv_photon_rate: f64,
    /// External wind Σ̇_wind, g cm⁻² yr⁻¹.
    pub wind_sigma_dot: f64,
    /// Measured lifetime, yr (None: not dispersed by [`CALIBRATION_T_END`]).
    pub lifetime: Option<f64>,
}

/// CSV header of the grid file.
pub const HEADER: &str = "row,name,mass,sigma0,r_cutoff,beta,r_in,alpha,m_star,wind_radius,\
                          euv_photon_rate,wind_sigma_dot,lifetime";

impl GridPoint {
    /// The CSV fields (lifetime empty when not dispersed); floats in shortest round-trip form.
    pub fn csv_fields(&self) -> Vec<String> {
        vec![
            self.row.to_string(),
            self.name.clone(),
            format!("{:?}", self.mass),
            format!("{:?}", self.sigma0),
            format!("{:?}", self.r_cutoff),
            format!("{:?}", self.beta),
            format!("{:?}", self.r_in),
            format!("{:?}", self.alpha),
            format!("{:?}", self.m_star),
            format!("{:?}", self.wind_radius),
            format!("{:?}", self.euv_photon_rate),
            format!("{:?}", self.wind_sigma_dot),
            self.lifetime.map(|t| format!("{t:?}")).unwrap_or_default(),
        ]
    }
}

/// Parses the grid file: `#` comments, the [`HEADER`] line, one [`GridPoint`] per line.
pub fn parse(text: &str) -> Result<Vec<GridPoint>, String> {
    let mut lines = text
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'));
    let header = lines.next().ok_or("lifetime_wind: no header")?;
    if header != HEADER {
        return Err(format!("lifetime_wind: unexpected header {header:?}"));
    }
    let mut out = Vec::new();
    for (k, line) in lines.enumerate() {
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != 13 {
            return Err(format!(
                "lifetime_wind row {k}: {} fields, want 13",
                f.len()
            ));
        }
        let num = |i: usize| {
            f[i].parse::<f64>()
                .map_err(|e| format!("lifetime_wind row {k} field {i}: {e}"))
        };
        out.push(GridPoint {
            row: f[0]
                .parse()
                .map_err(|e| format!("lifetime_wind row {k} field 0: {e}"))?,
            name: f[1].to_string(),
            mass: num(2)?,
            sigma0: num(3)?,
            r_cutoff: num(4)?,
            beta: num(5)?,
            r_in: num(6)?,
            alpha: num(7)?,
            m_star: num(8)?,
            wind_radius: num(9)?,
            euv_photon_rate: num(10)?,
            wind_sigma_dot: num(11)?,
            lifetime: if f[12].is_empty() {
                None
            } else {
                Some(num(12)?)
            },
        });
    }
    Ok(out)
}

const SHIPPED: &str = include_str!("../../data/lifetime_wind.csv");

/// The shipped calibration grid, parsed once.
pub fn shipped() -> &'static [GridPoint] {
    static G: OnceLock<Vec<GridPoint>> = OnceLock::new();
    // Checked by a unit test; a parse failure is a build defect.
    G.get_or_init(|| parse(SHIPPED).expect("model/data/lifetime_wind.csv parses"))
}

/// Lifetime against wind rate for one disc: nodes in increasing Σ̇_wind with strictly
/// decreasing τ.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Curve {
    /// Σ̇_wind at the nodes, g cm⁻² yr⁻¹, increasing.
    pub wind: Vec<f64>,
    /// τ at the nodes, yr, strictly decreasing.
    pub lifetime: Vec<f64>,
}

/// Where a target lifetime fell on a [`Curve`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Clamp {
    /// Inside the grid: interpolated.
    None,
    /// Longer than the lifetime at the weakest grid wind: the weakest wind is used.
    Long,
    /// Shorter than the lifetime at the strongest grid wind: the strongest wind is used.
    Short,
}

impl Curve {
    /// Builds the curve of one disc from its grid points (any order). Runs that did not
    /// disperse are dropped; a node is kept only if its lifetime is below the previous kept
    /// one by more than 0.1 %, so the curve is invertible (a wind too strong to shorten the
    /// life further adds nothing). None if fewer than two nodes remain.
    pub fn from_points<'a>(points: impl IntoIterator<Item = &'a GridPoint>) -> Option<Curve> {
        let mut p: Vec<(f64, f64)> = points
            .into_iter()
            .filter_map(|g| g.lifetime.map(|t| (g.wind_sigma_dot, t)))
            .filter(|&(w, t)| w > 0.0 && t > 0.0)
            .collect();
        p.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut c = Curve {
            wind: Vec::new(),
            lifetime: Vec::new(),
        };
        for (w, t) in p {
            if let Some(&last) = c.lifetime.last() {
                if t >= last * (1.0 - 1e-3) {
                    continue;
                }
            }
            c.wind.push(w);
            c.lifetime.push(t);
        }
        (c.wind.len() >= 2).then_some(c)
    }

    /// Lifetime (yr) the grid predicts at wind rate `wind` (g cm⁻² yr⁻¹), interpolating
    /// ln τ linearly in ln Ṁ and clamping to the end nodes outside them.
    pub fn lifetime_at(&self, wind: f64) -> f64 {
        let n = self.wind.len();
        if wind <= self.wind[0] {
            return self.lifetime[0];
        }
        if wind >= self.wind[n - 1] {
            return self.lifetime[n - 1];
        }
        let j = self.wind.partition_point(|&w| w <= wind) - 1;
        let ln = libm::log;
        let s = (ln(wind) - ln(self.wind[j])) / (ln(self.wind[j + 1]) - ln(self.wind[j]));
        libm::exp(ln(self.lifetime[j]) + s * (ln(self.lifetime[j + 1]) - ln(self.lifetime[j])))
    }

    /// Wind rate (g cm⁻² yr⁻¹) giving lifetime `tau` (yr): the inverse of
    /// [`Curve::lifetime_at`] inside the grid; outside it, the end node exactly (weakest
    /// wind for lifetimes longer than the grid reaches, strongest for shorter ones) and
    /// which end.
    pub fn wind_for(&self, tau: f64) -> (f64, Clamp) {
        let n = self.wind.len();
        if tau >= self.lifetime[0] {
            return (self.wind[0], Clamp::Long);
        }
        if tau <= self.lifetime[n - 1] {
            return (self.wind[n - 1], Clamp::Short);
        }
        // Lifetimes decrease: the first node at or below tau closes the bracket.
        let j = self.lifetime.partition_point(|&l| l > tau) - 1;
        let ln = libm::log;
        let s =
            (ln(tau) - ln(self.lifetime[j])) / (ln(self.lifetime[j + 1]) - ln(self.lifetime[j]));
        let w = libm::exp(ln(self.wind[j]) + s * (ln(self.wind[j + 1]) - ln(self.wind[j])));
        // Rounding must not leave the bracket (the disc rejects winds above the top node).
        (w.clamp(self.wind[j], self.wind[j + 1]), Clamp::None)
    }
}

/// Least-squares fit of ln τ = ln τ₀ + a ln(Σ₀/100) + b ln(Σ̇/[`WIND_REF`]) (the Bern form).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PowerLawFit {
    /// τ₀, yr.
    pub tau0: f64,
    /// Exponent of Σ₀/100 g cm⁻².
    pub a: f64,
    /// Exponent of Σ̇_wind/[`WIND_REF`].
    pub b: f64,
    /// RMS residual of log₁₀ τ, dex.
    pub rms_dex: f64,
    /// Points used.
    pub n: usize,
}

/// Fits [`PowerLawFit`] to the dispersed points of `curves` (the nodes of each disc's
/// curve, so plateau points are excluded); `sigma0` per curve in g cm⁻². None with fewer
/// than 4 points or a singular system.
pub fn power_law_fit(curves: &[(f64, &Curve)]) -> Option<PowerLawFit> {
    let mut pts = Vec::new();
    for (s0, c) in curves {
        for (w, t) in c.wind.iter().zip(&c.lifetime) {
            pts.push((
                libm::log(s0 / 100.0),
                libm::log(w / WIND_REF),
                libm::log(*t),
            ));
        }
    }
    if pts.len() < 4 {
        return None;
    }
    // Normal equations for [1, x, y].
    let mut m = [[0.0f64; 3]; 3];
    let mut r = [0.0f64; 3];
    for &(x, y, z) in &pts {
        let v = [1.0, x, y];
        for i in 0..3 {
            for j in 0..3 {
                m[i][j] += v[i] * v[j];
            }
            r[i] += v[i] * z;
        }
    }
    let c = solve3(m, r)?;
    let ss: f64 = pts
        .iter()
        .map(|&(x, y, z)| {
            let d = (z - (c[0] + c[1] * x + c[2] * y)) / std::f64::consts::LN_10;
            d * d
        })
        .sum();
    Some(PowerLawFit {
        tau0: libm::exp(c[0]),
        a: c[1],
        b: c[2],
        rms_dex: libm::sqrt(ss / pts.len() as f64),
        n: pts.len(),
    })
}

fn solve3(mut m: [[f64; 3]; 3], mut r: [f64; 3]) -> Option<[f64; 3]> {
    for k in 0..3 {
        let p = (k..3).max_by(|&a, &b| m[a][k].abs().total_cmp(&m[b][k].abs()))?;
        if m[p][k].abs() < 1e-300 {
            return None;
        }
        m.swap(k, p);
        r.swap(k, p);
        for i in k + 1..3 {
            let f = m[i][k] / m[k][k];
            for j in k..3 {
                m[i][j] -= f * m[k][j];
            }
            r[i] -= f * r[k];
        }
    }
    let mut x = [0.0; 3];
    for k in (0..3).rev() {
        let s: f64 = (k + 1..3).map(|j| m[k][j] * x[j]).sum();
        x[k] = (r[k] - s) / m[k][k];
    }
    Some(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pt(w: f64, t: Option<f64>) -> GridPoint {
        GridPoint {
            row: 0,
            name: "x".into(),
            mass: 0.01,
            sigma0: 100.0,
            r_cutoff: 50.0,
            beta: 0.9,
            r_in: 0.1,
            alpha: 2e-3,
            m_star: 1.0,
            wind_radius: 1.0,
            euv_photon_rate: 1e41,
            wind_sigma_dot: w,
            lifetime: t,
        }
    }

    #[test]
    fn curve_inverts_and_clamps() {
        let pts = [
            pt(1e-6, Some(2e6)),
            pt(1e-8, None),
            pt(1e-7, Some(5e6)),
            pt(1e-5, Some(1e6)),
            pt(1e-4, Some(1e6)), // plateau: dropped
        ];
        let c = Curve::from_points(&pts).unwrap();
        assert_eq!(c.wind.len(), 3);
        for &t in &[1.1e6, 2e6, 3e6, 4.9e6] {
            let (w, clamp) = c.wind_for(t);
            assert_eq!(clamp, Clamp::None);
            assert!((c.lifetime_at(w) / t - 1.0).abs() < 1e-12, "{t}");
        }
        // Geometric midpoint in lifetime maps to the geometric midpoint in wind.
        let (w, _) = c.wind_for(libm::sqrt(2e6 * 5e6));
        assert!((w / libm::sqrt(1e-7 * 1e-6) - 1.0).abs() < 1e-12);
        assert_eq!(c.wind_for(9e6), (1e-7, Clamp::Long));
        assert_eq!(c.wind_for(5e5), (1e-5, Clamp::Short));
        assert!(Curve::from_points(&pts[..2]).is_none());
    }

    #[test]
    fn power_law_fit_recovers_exact_exponents() {
        let law = |s0: f64, w: f64| 1.78e6 * (s0 / 100.0).powf(0.4) * (w / WIND_REF).powf(-2.5);
        let mut curves = Vec::new();
        for s0 in [20.0, 100.0, 400.0] {
            let pts: Vec<GridPoint> = [1e-8, 1e-7, 1e-6]
                .iter()
                .map(|&w| pt(w, Some(law(s0, w))))
                .collect();
            curves.push((s0, Curve::from_points(&pts).unwrap()));
        }
        let refs: Vec<(f64, &Curve)> = curves.iter().map(|(s, c)| (*s, c)).collect();
        let f = power_law_fit(&refs).unwrap();
        assert!((f.tau0 / 1.78e6 - 1.0).abs() < 1e-9);
        assert!((f.a - 0.4).abs() < 1e-9 && (f.b + 2.5).abs() < 1e-9);
        assert!(f.rms_dex < 1e-9 && f.n == 9);
    }

    #[test]
    fn shipped_grid_parses_and_round_trips() {
        let g = shipped();
        assert!(!g.is_empty());
        let text: String = std::iter::once(HEADER.to_string())
            .chain(g.iter().map(|p| p.csv_fields().join(",")))
            .collect::<Vec<_>>()
            .join("\n");
        assert_eq!(parse(&text).unwrap(), g);
    }
}
