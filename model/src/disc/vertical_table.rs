//! The midplane-temperature table of [E17 App. A]: T_mid of the full vertical structure
//! ([`super::vertical`]) on a log grid in (r, Σ), interpolated by monotone cubics
//! (Steffen 1990) in ln T over ln r and ln Σ (decisions DI26–DI27).
//!
//! The table for the default thermal parameters (those of every population) is shipped as
//! `model/data/thermal_vertical.csv`, written by `cargo run --release -p model --example
//! thermal_table`; a disc with other thermal parameters builds its own once per process
//! (≈ 5 s) and shares it. A disc evaluates the table at its cell centres once
//! ([`CellTable`]), so a step interpolates in ln Σ only.

use super::steffen;
use super::thermal::{Irradiation, ThermalParams};
use super::vertical::{solve_from, Start};
use crate::units::AU_CM;
use std::sync::{Arc, Mutex, OnceLock};

/// Innermost table radius, AU.
pub const R_MIN_AU: f64 = 0.1;
/// Radial nodes per decade.
pub const R_PER_DECADE: usize = 10;
/// Radial nodes (0.1 … 1000 AU).
pub const N_R: usize = 41;
/// Lowest table Σ, g cm⁻²; below it T is the node value (the thin limit, independent
/// of Σ).
pub const SIGMA_MIN: f64 = 1e-4;
/// Σ nodes per decade.
pub const SIGMA_PER_DECADE: usize = 12;
/// Σ nodes (1e-4 … 1e6 g cm⁻²).
pub const N_SIGMA: usize = 121;

const D_LN_R: f64 = std::f64::consts::LN_10 / R_PER_DECADE as f64;
const D_LN_SIGMA: f64 = std::f64::consts::LN_10 / SIGMA_PER_DECADE as f64;

/// Radius of radial node `j`, AU.
pub fn r_node(j: usize) -> f64 {
    R_MIN_AU * libm::pow(10.0, j as f64 / R_PER_DECADE as f64)
}

/// Σ of node `k`, g cm⁻².
pub fn sigma_node(k: usize) -> f64 {
    SIGMA_MIN * libm::pow(10.0, k as f64 / SIGMA_PER_DECADE as f64)
}

/// ln T_mid (T in K) at every Σ node for radius `r` (cm): the vertical structure swept
/// upwards in Σ, each solve warm-started from the last. A node whose solve fails (none
/// does on the shipped grid) takes its lower neighbour's value; the count is returned.
pub fn row(p: &ThermalParams, r: f64) -> (Vec<f64>, usize) {
    let mut out = Vec::with_capacity(N_SIGMA);
    let mut start: Option<Start> = None;
    let mut failed = 0;
    for k in 0..N_SIGMA {
        let s = sigma_node(k);
        let v = solve_from(p, r, s, start).or_else(|| solve_from(p, r, s, None));
        match v {
            Some((v, st)) => {
                out.push(libm::log(v.t_c));
                start = Some(st);
            }
            None => {
                failed += 1;
                let prev = out.last().copied();
                out.push(prev.unwrap_or_else(|| libm::log(p.solve_t(r, s))));
            }
        }
    }
    (out, failed)
}

/// T_mid table on the (r, Σ) grid for one set of thermal parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct VerticalTable {
    params: ThermalParams,
    /// ln T (K), row-major: radius j, then Σ node k.
    ln_t: Vec<f64>,
    /// Nodes whose solve failed when the table was built.
    failed: usize,
}

impl VerticalTable {
    /// Builds the table by [`row`] at every radial node (≈ 5 s).
    pub fn build(p: &ThermalParams) -> VerticalTable {
        let mut ln_t = Vec::with_capacity(N_R * N_SIGMA);
        let mut failed = 0;
        for j in 0..N_R {
            let (r, f) = row(p, r_node(j) * AU_CM);
            ln_t.extend(r);
            failed += f;
        }
        VerticalTable {
            params: p.clone(),
            ln_t,
            failed,
        }
    }

    /// The thermal parameters the table was built for.
    pub fn params(&self) -> &ThermalParams {
        &self.params
    }

    /// Nodes whose solve failed at build time.
    pub fn failed(&self) -> usize {
        self.failed
    }

    /// T_mid at node (j, k), K.
    pub fn node(&self, j: usize, k: usize) -> f64 {
        libm::exp(self.ln_t[j * N_SIGMA + k])
    }

    /// The table as the shipped CSV text: comment lines, a parameter line, then one line
    /// per radial node with T_mid (K, 9 significant digits) at every Σ node.
    pub fn to_csv(&self) -> String {
        let p = &self.params;
        let ir = p.irradiation.as_ref();
        let mut s = String::new();
        s.push_str(
            "# Midplane temperature T_mid (K) of the vertical structure of Appendix A\n\
             # (model::disc::vertical), irradiation (A.8) included, for the parameters below\n\
             # (cgs; the DiscParams defaults). Rows: r = 0.1 AU * 10^(j/10), j = 0..40;\n\
             # columns: Sigma = 1e-4 g cm^-2 * 10^(k/12), k = 0..120.\n\
             # Written by `cargo run --release -p model --example thermal_table`.\n",
        );
        s.push_str(&format!(
            "alpha={:?},m_star={:?},mu={:?},t_background={:?},t_star={:?},r_star={:?},flaring={:?},failed={}\n",
            p.alpha,
            p.m_star,
            p.mu,
            p.t_background,
            ir.map_or(0.0, |i| i.t_star),
            ir.map_or(0.0, |i| i.r_star),
            ir.map_or(0.0, |i| i.flaring),
            self.failed
        ));
        for j in 0..N_R {
            let line: Vec<String> = (0..N_SIGMA)
                .map(|k| format!("{:.8e}", self.node(j, k)))
                .collect();
            s.push_str(&line.join(","));
            s.push('\n');
        }
        s
    }

    /// Parses [`VerticalTable::to_csv`] text.
    pub fn parse(text: &str) -> Result<VerticalTable, String> {
        let mut lines = text
            .lines()
            .map(str::trim)
            .filter(|l| !l.is_empty() && !l.starts_with('#'));
        let head = lines.next().ok_or("thermal table: no parameter line")?;
        let mut kv = std::collections::BTreeMap::new();
        for f in head.split(',') {
            let (k, v) = f
                .split_once('=')
                .ok_or_else(|| format!("thermal table: bad parameter {f:?}"))?;
            let v: f64 = v
                .parse()
                .map_err(|e| format!("thermal table: parameter {k}: {e}"))?;
            kv.insert(k.to_string(), v);
        }
        let get = |k: &str| {
            kv.get(k)
                .copied()
                .ok_or_else(|| format!("thermal table: parameter {k} missing"))
        };
        let t_star = get("t_star")?;
        let params = ThermalParams {
            alpha: get("alpha")?,
            m_star: get("m_star")?,
            mu: get("mu")?,
            t_background: get("t_background")?,
            irradiation: (t_star > 0.0).then_some(Irradiation {
                t_star,
                r_star: get("r_star")?,
                flaring: get("flaring")?,
            }),
        };
        let mut ln_t = Vec::with_capacity(N_R * N_SIGMA);
        for (j, l) in lines.enumerate() {
            for v in l.split(',') {
                let t: f64 = v
                    .parse()
                    .map_err(|e| format!("thermal table row {j}: {e}"))?;
                ln_t.push(libm::log(t));
            }
        }
        if ln_t.len() != N_R * N_SIGMA {
            return Err(format!(
                "thermal table: {} values, want {}",
                ln_t.len(),
                N_R * N_SIGMA
            ));
        }
        Ok(VerticalTable {
            params,
            ln_t,
            failed: get("failed")? as usize,
        })
    }

    /// The shipped table, parsed once.
    pub fn shipped() -> &'static VerticalTable {
        static T: OnceLock<VerticalTable> = OnceLock::new();
        // Checked by a unit test; a parse failure is a build defect.
        T.get_or_init(|| {
            VerticalTable::parse(include_str!("../../data/thermal_vertical.csv"))
                .expect("model/data/thermal_vertical.csv parses")
        })
    }

    /// The table for `p`: the shipped one if its parameters are `p` exactly, else one
    /// built in this process (once per parameter set).
    pub fn for_params(p: &ThermalParams) -> Arc<VerticalTable> {
        static SHIPPED: OnceLock<Arc<VerticalTable>> = OnceLock::new();
        let shipped = SHIPPED.get_or_init(|| Arc::new(VerticalTable::shipped().clone()));
        if shipped.params == *p {
            return shipped.clone();
        }
        static BUILT: Mutex<Vec<Arc<VerticalTable>>> = Mutex::new(Vec::new());
        let mut built = BUILT.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(t) = built.iter().find(|t| t.params == *p) {
            return t.clone();
        }
        let t = Arc::new(VerticalTable::build(p));
        built.push(t.clone());
        t
    }

    /// The table evaluated at radii `r` (cm): a Steffen cubic in ln r at every Σ node
    /// inside the table's radii; outside them, the cell's own [`row`] from the solver.
    pub fn at_cells(&self, r: &[f64]) -> CellTable {
        // Radial derivatives of every Σ column.
        let mut dr = vec![0.0; N_R * N_SIGMA];
        for k in 0..N_SIGMA {
            let col: Vec<f64> = (0..N_R).map(|j| self.ln_t[j * N_SIGMA + k]).collect();
            for (j, d) in steffen::derivatives(&col, D_LN_R).into_iter().enumerate() {
                dr[j * N_SIGMA + k] = d;
            }
        }
        let ln_r0 = libm::log(R_MIN_AU * AU_CM);
        let mut ln_t = Vec::with_capacity(r.len() * N_SIGMA);
        for &ri in r {
            let x = (libm::log(ri) - ln_r0) / D_LN_R;
            // Outside by more than rounding: solve the cell's own row.
            if !(-1e-9..=(N_R - 1) as f64 + 1e-9).contains(&x) {
                ln_t.extend(row(&self.params, ri).0);
                continue;
            }
            let x = x.clamp(0.0, (N_R - 1) as f64);
            let j = (x as usize).min(N_R - 2);
            let w = x - j as f64;
            for k in 0..N_SIGMA {
                let (a, b) = (j * N_SIGMA + k, (j + 1) * N_SIGMA + k);
                let (v, _) = steffen::hermite(self.ln_t[a], self.ln_t[b], dr[a], dr[b], D_LN_R, w);
                ln_t.push(v);
            }
        }
        let mut d = Vec::with_capacity(ln_t.len());
        for i in 0..r.len() {
            d.extend(steffen::derivatives(
                &ln_t[i * N_SIGMA..(i + 1) * N_SIGMA],
                D_LN_SIGMA,
            ));
        }
        CellTable { ln_t, d }
    }

    /// T_mid (K) at r (cm) and Σ (g cm⁻²) by the same two-stage interpolation a disc uses.
    pub fn t(&self, r: f64, sigma: f64) -> f64 {
        self.at_cells(&[r]).t(0, sigma).0
    }
}

/// A [`VerticalTable`] evaluated at a disc's cell centres: ln T over the Σ nodes per cell,
/// with Steffen derivatives in ln Σ.
#[derive(Clone, Debug, PartialEq)]
pub struct CellTable {
    ln_t: Vec<f64>,
    d: Vec<f64>,
}

/// Largest |∂ln T/∂ln Σ| handed to the linearised viscous step; a steeper slope is an
/// opacity-regime jump, not a slope to linearise about (as in direct mode).
const MAX_SLOPE: f64 = 5.0;

impl CellTable {
    /// Midplane temperature (K) and ∂ln T/∂ln Σ at cell `i` for Σ (g cm⁻²). Below the
    /// table, the first node (thin limit, slope 0); above it, the last node (slope 0).
    #[inline]
    pub fn t(&self, i: usize, sigma: f64) -> (f64, f64) {
        let y = &self.ln_t[i * N_SIGMA..(i + 1) * N_SIGMA];
        let d = &self.d[i * N_SIGMA..(i + 1) * N_SIGMA];
        if sigma.is_nan() || sigma <= SIGMA_MIN {
            return (libm::exp(y[0]), 0.0);
        }
        let x = libm::log(sigma / SIGMA_MIN) / D_LN_SIGMA;
        let (v, dv) = steffen::eval(y, d, D_LN_SIGMA, x);
        (libm::exp(v), if dv.abs() < MAX_SLOPE { dv } else { 0.0 })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shipped_table_is_the_solver_of_today() {
        // Stale data guard: a few nodes re-solved with today's code and parameters.
        let tab = VerticalTable::shipped();
        assert_eq!(
            tab.params(),
            &crate::disc::DiscParams::default().thermal_params()
        );
        assert_eq!(tab.failed(), 0);
        for &(j, k) in &[(0usize, 90usize), (10, 72), (17, 60), (25, 50), (40, 10)] {
            let r = r_node(j) * AU_CM;
            let (row, _) = row_from(tab.params(), r, k);
            assert!(
                (row / tab.node(j, k) - 1.0).abs() < 1e-6,
                "node ({j}, {k}): {row} vs shipped {}",
                tab.node(j, k)
            );
        }
        let text = tab.to_csv();
        assert_eq!(VerticalTable::parse(&text).unwrap().to_csv(), text);
        assert!(text.len() < 100_000, "{} bytes", text.len());
    }

    /// T at Σ node k of the sweep at r, by the same warm-started sweep as [`row`].
    fn row_from(p: &ThermalParams, r: f64, k: usize) -> (f64, usize) {
        let (v, f) = row(p, r);
        (libm::exp(v[k]), f)
    }
}
