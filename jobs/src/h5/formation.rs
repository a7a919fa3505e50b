//! A formation run's tracks in HDF5: one group per planet (a table of equal-length columns)
//! and the disc snapshots in the disc-profiles layout, units as attributes, readable by h5py.
//! Cadence: `model::system::tracks`.
//!
//! Layout:
//! ```text
//! /                   attrs: format = "popsynth.formation_tracks", version = 1,
//!                            n_planets, n_disc_outputs
//! /planets            attrs: phase_codes = "0 solid, 1 attached, 2 detached",
//!                            fate_codes = "0 survived, 1 merged, 2 destroyed,
//!                                          3 collided_with_star, 4 ejected, 5 close_in"
//! /planets/<name>     attrs: n_points
//!     t       [n] f64  units = "yr"
//!     m_core  [n] f64  units = "M_earth"
//!     m_env   [n] f64  units = "M_earth"
//!     a       [n] f64  units = "AU"
//!     e       [n] f64  units = "1"
//!     inc     [n] f64  units = "rad"
//!     phase   [n] u8   units = "1"
//!     fate    [n] u8   units = "1"
//! /disc/output_0000   as in the disc-profiles layout (t attr; r, sigma_g, sigma_s, t_mid)
//! ```

use super::profiles::{read_outputs, write_outputs};
use super::{
    attr_f64, attr_str, column, create_layout, group, open_layout, read_attr_f64, read_column, Ctx,
    H5Error, Result,
};
use model::disc::Profile;
use model::planet::track::Phase;
use model::system::tracks::{PlanetTrack, TrackSample};
use model::system::Fate;
use std::path::Path;

/// Value of the root `format` attribute.
pub const FORMAT: &str = "popsynth.formation_tracks";
/// Layout version.
pub const VERSION: f64 = 1.0;

type Column = (&'static str, &'static str, fn(&TrackSample) -> f64);

const COLUMNS: [Column; 6] = [
    ("t", "yr", |s| s.t),
    ("m_core", "M_earth", |s| s.m_core),
    ("m_env", "M_earth", |s| s.m_env),
    ("a", "AU", |s| s.a),
    ("e", "1", |s| s.e),
    ("inc", "rad", |s| s.inc),
];

fn fate_codes() -> String {
    Fate::ALL
        .iter()
        .map(|f| {
            let name = serde_json::to_value(f).expect("a fate serialises");
            format!("{} {}", f.code(), name.as_str().unwrap_or_default())
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// Writes the planets' tracks and the disc snapshots to a new file at `path`, replacing any
/// file there.
pub fn write(path: &Path, planets: &[PlanetTrack], disc: &[Profile]) -> Result<()> {
    let f = create_layout(path, FORMAT, VERSION)?;
    attr_f64(&f, "n_planets", planets.len() as f64)?;
    attr_f64(&f, "n_disc_outputs", disc.len() as f64)?;
    let pg = group(&f, "planets")?;
    attr_str(&pg, "phase_codes", "0 solid, 1 attached, 2 detached")?;
    attr_str(&pg, "fate_codes", &fate_codes())?;
    for p in planets {
        let g = group(&pg, &p.name)?;
        attr_f64(&g, "n_points", p.samples.len() as f64)?;
        for (name, units, get) in COLUMNS {
            let data: Vec<f64> = p.samples.iter().map(get).collect();
            column(&g, name, &data, units)?;
        }
        let phase: Vec<u8> = p.samples.iter().map(|s| s.phase.code()).collect();
        column(&g, "phase", &phase, "1")?;
        let fate: Vec<u8> = p.samples.iter().map(|s| s.fate.code()).collect();
        column(&g, "fate", &fate, "1")?;
    }
    let dg = group(&f, "disc")?;
    write_outputs(&dg, disc)?;
    f.flush().ctx("flush")
}

/// Reads a file written by [`write`] (planets in name order); checks format and units.
pub fn read(path: &Path) -> Result<(Vec<PlanetTrack>, Vec<Profile>)> {
    let f = open_layout(path, FORMAT)?;
    let pg = f.group("planets").ctx("planets")?;
    let mut names = pg.member_names().ctx("planets")?;
    names.sort();
    let mut planets = Vec::new();
    for name in names {
        let g = pg.group(&name).ctx(&name)?;
        let n = read_attr_f64(&g, "n_points")? as usize;
        let cols: Vec<Vec<f64>> = COLUMNS
            .iter()
            .map(|(c, units, _)| read_column(&g, c, units))
            .collect::<Result<_>>()?;
        let phase: Vec<u8> = super::read(&g, "phase")?;
        let fate: Vec<u8> = super::read(&g, "fate")?;
        if cols.iter().any(|c| c.len() != n) || phase.len() != n || fate.len() != n {
            return Err(H5Error::Format(format!(
                "{name}: columns of unequal length"
            )));
        }
        let samples = (0..n)
            .map(|k| {
                Ok(TrackSample {
                    t: cols[0][k],
                    m_core: cols[1][k],
                    m_env: cols[2][k],
                    a: cols[3][k],
                    e: cols[4][k],
                    inc: cols[5][k],
                    phase: Phase::from_code(phase[k])
                        .ok_or_else(|| H5Error::Format(format!("phase code {}", phase[k])))?,
                    fate: Fate::from_code(fate[k])
                        .ok_or_else(|| H5Error::Format(format!("fate code {}", fate[k])))?,
                })
            })
            .collect::<Result<_>>()?;
        planets.push(PlanetTrack { name, samples });
    }
    let n_disc = read_attr_f64(&f, "n_disc_outputs")? as usize;
    let disc = read_outputs(&f.group("disc").ctx("disc")?, n_disc)?;
    Ok((planets, disc))
}

#[cfg(test)]
mod tests {
    use super::*;
    use model::scene::{Scene, SceneRun};

    #[test]
    fn a_formation_run_round_trips_and_h5py_reads_it() {
        let text = include_str!("../../../deploy/scenes/formation.toml")
            .replace("t_end = 2.0e4", "t_end = 2.0e3");
        let scene = Scene::from_toml_str(&text).unwrap();
        let mut run = scene.start();
        while !run.advance(1 << 40).unwrap().done {}
        let SceneRun::Formation(f) = &run else {
            panic!("not a formation run")
        };
        let tracks = f.tracks();
        let dir = std::env::temp_dir().join(format!("popsynth-ftracks-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("f.h5");
        write(&path, &tracks.planets, &tracks.disc).unwrap();
        let (planets, disc) = read(&path).unwrap();
        let mut want = tracks.planets.clone();
        want.sort_by(|a, b| a.name.cmp(&b.name));
        assert_eq!(planets, want);
        assert_eq!(disc, tracks.disc);
        assert_eq!(planets.len(), 4);
        let script = r#"
import sys, h5py
f = h5py.File(sys.argv[1], "r")
assert f.attrs["format"] == "popsynth.formation_tracks"
g = f["planets/e0"]
assert g["m_core"].attrs["units"] == "M_earth" and g["inc"].attrs["units"] == "rad"
assert g["t"].shape == g["fate"].shape
assert f["disc/output_0000/sigma_g"].attrs["units"] == "g cm^-2"
print(int(g.attrs["n_points"]), int(f.attrs["n_disc_outputs"]))
"#;
        if let Some(text) = super::super::h5py(script, &path) {
            let e0 = &want.iter().find(|p| p.name == "e0").unwrap().samples;
            assert_eq!(text.trim(), format!("{} {}", e0.len(), disc.len()));
        }
        std::fs::remove_dir_all(&dir).ok();
    }
}
