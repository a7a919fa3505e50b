//! A planet's track (t, M_core, M_env, a, e, τ_mig, phase, accretion rates, radii) in
//! HDF5: one table of equal-length columns, units as attributes, readable by h5py.
//!
//! Layout:
//! ```text
//! /                      attrs: format = "popsynth.planet_track", version = 1, n_points
//! /track                 attrs: phase_codes = "0 solid, 1 attached, 2 detached"
//!     t            [n] f64   units = "yr"
//!     m_core       [n] f64   units = "M_earth"
//!     m_env        [n] f64   units = "M_earth"
//!     a            [n] f64   units = "AU"
//!     e            [n] f64   units = "1"
//!     tau_mig      [n] f64   units = "yr"   (+inf: no migration)
//!     phase        [n] u8    units = "1"
//!     mdot_core    [n] f64   units = "M_earth yr^-1"
//!     mdot_env     [n] f64   units = "M_earth yr^-1"
//!     mdot_env_max [n] f64   units = "M_earth yr^-1"
//!     r_core       [n] f64   units = "km"
//!     r_capture    [n] f64   units = "km"
//!     sigma_s      [n] f64   units = "g cm^-2"
//! ```

use super::{
    attr_f64, attr_str, column, create_layout, open_layout, read_attr_f64, read_column, Ctx,
    H5Error, Result,
};
use model::planet::track::{Phase, TrackPoint};
use std::path::Path;

/// Value of the root `format` attribute.
pub const FORMAT: &str = "popsynth.planet_track";
/// Layout version.
pub const VERSION: f64 = 1.0;

type Column = (&'static str, &'static str, fn(&TrackPoint) -> f64);

const COLUMNS: [Column; 12] = [
    ("t", "yr", |p| p.t),
    ("m_core", "M_earth", |p| p.m_core),
    ("m_env", "M_earth", |p| p.m_env),
    ("a", "AU", |p| p.a),
    ("e", "1", |p| p.e),
    ("tau_mig", "yr", |p| p.tau_mig.unwrap_or(f64::INFINITY)),
    ("mdot_core", "M_earth yr^-1", |p| p.mdot_core),
    ("mdot_env", "M_earth yr^-1", |p| p.mdot_env),
    ("mdot_env_max", "M_earth yr^-1", |p| p.mdot_env_max),
    ("r_core", "km", |p| p.r_core),
    ("r_capture", "km", |p| p.r_capture),
    ("sigma_s", "g cm^-2", |p| p.sigma_s),
];

/// Writes `track` to a new file at `path`, replacing any file there.
pub fn write(path: &Path, track: &[TrackPoint]) -> Result<()> {
    let f = create_layout(path, FORMAT, VERSION)?;
    attr_f64(&f, "n_points", track.len() as f64)?;
    let g = super::group(&f, "track")?;
    attr_str(&g, "phase_codes", "0 solid, 1 attached, 2 detached")?;
    for (name, units, get) in COLUMNS {
        let data: Vec<f64> = track.iter().map(get).collect();
        column(&g, name, &data, units)?;
    }
    let phase: Vec<u8> = track.iter().map(|p| p.phase.code()).collect();
    column(&g, "phase", &phase, "1")?;
    f.flush().ctx("flush")
}

/// Reads a file written by [`write`]; checks the format attribute and every unit.
pub fn read(path: &Path) -> Result<Vec<TrackPoint>> {
    let f = open_layout(path, FORMAT)?;
    let n = read_attr_f64(&f, "n_points")? as usize;
    let g = f.group("track").ctx("track")?;
    let get = |name: &str, units: &str| -> Result<Vec<f64>> {
        let v = read_column(&g, name, units)?;
        if v.len() != n {
            return Err(H5Error::Format(format!(
                "{name}: {} rows, expected {n}",
                v.len()
            )));
        }
        Ok(v)
    };
    let cols: Vec<Vec<f64>> = COLUMNS
        .iter()
        .map(|(name, units, _)| get(name, units))
        .collect::<Result<_>>()?;
    let phase: Vec<u8> = super::read(&g, "phase")?;
    if phase.len() != n {
        return Err(H5Error::Format(format!(
            "phase: {} rows, expected {n}",
            phase.len()
        )));
    }
    (0..n)
        .map(|k| {
            let c = |j: usize| cols[j][k];
            Ok(TrackPoint {
                t: c(0),
                m_core: c(1),
                m_env: c(2),
                a: c(3),
                e: c(4),
                tau_mig: Some(c(5)).filter(|x| x.is_finite()),
                mdot_core: c(6),
                mdot_env: c(7),
                mdot_env_max: c(8),
                r_core: c(9),
                r_capture: c(10),
                sigma_s: c(11),
                phase: Phase::from_code(phase[k])
                    .ok_or_else(|| H5Error::Format(format!("phase code {}", phase[k])))?,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn track_round_trips_with_units() {
        let dir = std::env::temp_dir().join(format!("popsynth-track-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("t.h5");
        let pt = |k: usize, phase| TrackPoint {
            t: k as f64 * 1e3,
            m_core: 0.1 + k as f64,
            m_env: 0.01 * k as f64,
            a: 5.2,
            e: 0.01,
            tau_mig: if k == 0 { None } else { Some(1e5) },
            phase,
            mdot_core: 1e-6,
            mdot_env: 2e-7,
            mdot_env_max: 1e-2,
            r_core: 5000.0,
            r_capture: 7000.0,
            sigma_s: 9.5,
        };
        let track = vec![
            pt(0, Phase::Solid),
            pt(1, Phase::Attached),
            pt(2, Phase::Detached),
        ];
        write(&path, &track).unwrap();
        assert_eq!(read(&path).unwrap(), track);
        std::fs::remove_dir_all(&dir).ok();
    }
}
