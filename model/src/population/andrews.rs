//! The Andrews et al. disc table (`model/data/andrews2010.csv`, sources in its header).

use serde::{Deserialize, Serialize};
use std::sync::OnceLock;

/// One observed disc.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AndrewsDisc {
    /// Disc name as in Andrews et al. (2009).
    pub name: String,
    /// Total disc mass M_d, M_sun (used as the gas mass).
    pub mass: f64,
    /// Surface-density index γ (β of [E17 (3.1)]).
    pub gamma: f64,
    /// Characteristic radius R_c (r_cutoff of (3.1)), AU.
    pub r_c: f64,
    /// Transition disc (inner cavity).
    pub transition: bool,
}

const TABLE: &str = include_str!("../../data/andrews2010.csv");

/// Parses the table text: `#` comment lines, one header line, then one row per disc.
pub fn parse(text: &str) -> Result<Vec<AndrewsDisc>, String> {
    let mut lines = text
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'));
    let header = lines.next().ok_or("andrews table: no header")?;
    if header != "name,mass,gamma,r_c,h100,psi,transition" {
        return Err(format!("andrews table: unexpected header {header:?}"));
    }
    let mut rows = Vec::new();
    for (k, line) in lines.enumerate() {
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != 7 {
            return Err(format!("andrews table row {k}: {} fields, want 7", f.len()));
        }
        let num = |i: usize| {
            f[i].parse::<f64>()
                .map_err(|e| format!("andrews table row {k} field {i}: {e}"))
        };
        rows.push(AndrewsDisc {
            name: f[0].to_string(),
            mass: num(1)?,
            gamma: num(2)?,
            r_c: num(3)?,
            transition: match f[6] {
                "0" => false,
                "1" => true,
                other => return Err(format!("andrews table row {k}: transition {other:?}")),
            },
        });
    }
    if rows.is_empty() {
        return Err("andrews table: no rows".into());
    }
    Ok(rows)
}

/// The shipped table, parsed once.
pub fn table() -> &'static [AndrewsDisc] {
    static T: OnceLock<Vec<AndrewsDisc>> = OnceLock::new();
    // The shipped file is checked by a unit test; a parse failure is a build defect.
    T.get_or_init(|| parse(TABLE).expect("model/data/andrews2010.csv parses"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::disc::DiscParams;

    #[test]
    fn shipped_table_parses_and_reproduces_the_digest_sigma0() {
        let t = table();
        assert_eq!(t.len(), 9);
        assert_eq!(t.iter().filter(|d| d.transition).count(), 3);
        // Σ0(5.2 AU) from Paper I rows (4 digits) through DiscParams::sigma0, [E17 (3.2)].
        let want = [151.6, 85.7, 14.3, 386.9, 136.9, 198.2, 78.2, 154.7, 57.8];
        for (d, w) in t.iter().zip(want) {
            let p = DiscParams {
                mass: d.mass,
                beta: d.gamma,
                r_cutoff: d.r_c,
                ..DiscParams::default()
            };
            assert!(
                (p.sigma0() / w - 1.0).abs() < 2e-3,
                "{} {}",
                d.name,
                p.sigma0()
            );
        }
        assert!(parse("name,mass\n").is_err());
        assert!(parse(&TABLE.replace("AS 205,0.029", "AS 205,x")).is_err());
    }
}
