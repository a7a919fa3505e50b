//! Disc radial profiles Σ_g(r, t), Σ_s(r, t) (and T_mid) in HDF5: one group per output
//! time, units as attributes, readable by h5py.
//!
//! Layout:
//! ```text
//! /                       attrs: format = "popsynth.disc_profiles", version = 1, n_outputs
//! /output_0000            attrs: t (f64), t_units = "yr"
//!     r        [n] f64    attrs: units = "AU"
//!     sigma_g  [n] f64    attrs: units = "g cm^-2"
//!     sigma_s  [n] f64    attrs: units = "g cm^-2"
//!     t_mid    [n] f64    attrs: units = "K"
//! /output_0001 …
//! ```

use super::{
    attr_f64, attr_str, column, create_layout, group, open_layout, read_attr_f64, read_column, Ctx,
    Result,
};
use model::disc::Profile;
use std::path::Path;

/// Value of the root `format` attribute.
pub const FORMAT: &str = "popsynth.disc_profiles";
/// Layout version.
pub const VERSION: f64 = 1.0;

/// Group name of output `k`.
pub fn group_name(k: usize) -> String {
    format!("output_{k:04}")
}

/// Writes `profiles` (times in yr, r in AU, Σ in g cm⁻², T in K) to a new file at `path`,
/// replacing any file there.
pub fn write(path: &Path, profiles: &[Profile]) -> Result<()> {
    let f = create_layout(path, FORMAT, VERSION)?;
    attr_f64(&f, "n_outputs", profiles.len() as f64)?;
    write_outputs(&f, profiles)?;
    f.flush().ctx("flush")
}

/// Writes `profiles` as groups `output_0000`, … under `parent` (also used by the formation
/// tracks' `/disc`).
pub fn write_outputs(parent: &hdf5::Group, profiles: &[Profile]) -> Result<()> {
    for (k, p) in profiles.iter().enumerate() {
        let g = group(parent, &group_name(k))?;
        attr_f64(&g, "t", p.t)?;
        attr_str(&g, "t_units", "yr")?;
        column(&g, "r", &p.r, "AU")?;
        column(&g, "sigma_g", &p.sigma_g, "g cm^-2")?;
        column(&g, "sigma_s", &p.sigma_s, "g cm^-2")?;
        column(&g, "t_mid", &p.t_mid, "K")?;
    }
    Ok(())
}

/// Reads `n` groups written by [`write_outputs`] under `parent`.
pub fn read_outputs(parent: &hdf5::Group, n: usize) -> Result<Vec<Profile>> {
    let mut out = Vec::with_capacity(n);
    for k in 0..n {
        let g = parent.group(&group_name(k)).ctx(&group_name(k))?;
        out.push(Profile {
            t: read_attr_f64(&g, "t")?,
            r: read_column(&g, "r", "AU")?,
            sigma_g: read_column(&g, "sigma_g", "g cm^-2")?,
            sigma_s: read_column(&g, "sigma_s", "g cm^-2")?,
            t_mid: read_column(&g, "t_mid", "K")?,
        });
    }
    Ok(out)
}

/// Reads a file written by [`write`]; checks the format attribute and every unit.
pub fn read(path: &Path) -> Result<Vec<Profile>> {
    let f = open_layout(path, FORMAT)?;
    let n = read_attr_f64(&f, "n_outputs")? as usize;
    read_outputs(&f, n)
}

#[cfg(test)]
mod tests {
    use super::*;
    use model::disc::{Disc, DiscParams, Forcing};

    fn profiles() -> Vec<Profile> {
        let mut d = Disc::new(DiscParams {
            n_cells: 40,
            ..DiscParams::default()
        })
        .unwrap();
        let mut v = vec![d.profile()];
        for _ in 0..3 {
            d.advance(1e4, &Forcing::default());
            v.push(d.profile());
        }
        v
    }

    fn tmp(name: &str) -> std::path::PathBuf {
        std::env::temp_dir().join(format!("popsynth-{}-{name}", std::process::id()))
    }

    #[test]
    fn round_trip_is_exact() {
        let p = profiles();
        let path = tmp("profiles.h5");
        write(&path, &p).unwrap();
        assert_eq!(read(&path).unwrap(), p);
        std::fs::remove_file(&path).unwrap();
    }

    #[test]
    fn readable_by_h5py_with_units() {
        let p = profiles();
        let path = tmp("h5py.h5");
        write(&path, &p).unwrap();
        let script = r#"
import sys, h5py
f = h5py.File(sys.argv[1], "r")
assert f.attrs["format"] == "popsynth.disc_profiles", f.attrs["format"]
n = int(f.attrs["n_outputs"])
for k in range(n):
    g = f["output_%04d" % k]
    assert g.attrs["t_units"] == "yr"
    assert g["r"].attrs["units"] == "AU"
    assert g["sigma_g"].attrs["units"] == "g cm^-2"
    assert g["sigma_s"].attrs["units"] == "g cm^-2"
    assert g["t_mid"].attrs["units"] == "K"
    assert g["sigma_g"].shape == g["r"].shape
print(n, repr(float(f["output_%04d" % (n - 1)].attrs["t"])), repr(float(f["output_0000"]["sigma_g"][5])))
"#;
        let Some(text) = super::super::h5py(script, &path) else {
            return;
        };
        let fields: Vec<&str> = text.split_whitespace().collect();
        assert_eq!(fields[0], p.len().to_string());
        assert_eq!(fields[1].parse::<f64>().unwrap(), p.last().unwrap().t);
        assert_eq!(fields[2].parse::<f64>().unwrap(), p[0].sigma_g[5]);
        std::fs::remove_file(&path).unwrap();
    }
}
