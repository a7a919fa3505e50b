//! HDF5 output: the generic layer (file, one group per output, datasets with
//! SWIFT-style unit attributes) and, in [`swift`], the SWIFT planetary
//! snapshot layout with restart data.
//!
//! Units: every dataset carries the SWIFT unit attributes (exponents of
//! length, mass, time, temperature and the factor to CGS), so readers that
//! understand SWIFT (swiftsimio, h5py scripts) can convert it.

pub mod formation;
pub mod profiles;
pub mod swift;
pub mod track;

use hdf5::types::VarLenUnicode;
use std::path::Path;
use std::str::FromStr;

/// Errors from the HDF5 layer.
#[derive(Debug, thiserror::Error)]
pub enum H5Error {
    /// The HDF5 library reported an error.
    #[error("hdf5 {context}: {source}")]
    Hdf5 {
        /// What was being done.
        context: String,
        /// Library error.
        #[source]
        source: hdf5::Error,
    },
    /// Content is missing or malformed.
    #[error("malformed file: {0}")]
    Format(String),
}

/// Result alias.
pub type Result<T> = std::result::Result<T, H5Error>;

pub(crate) trait Ctx<T> {
    fn ctx(self, what: &str) -> Result<T>;
}

impl<T> Ctx<T> for hdf5::Result<T> {
    fn ctx(self, what: &str) -> Result<T> {
        self.map_err(|source| H5Error::Hdf5 {
            context: what.to_string(),
            source,
        })
    }
}

/// A unit system: the CGS value of one internal unit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UnitSystem {
    /// One length unit in cm.
    pub length_cgs: f64,
    /// One mass unit in g.
    pub mass_cgs: f64,
    /// One time unit in s.
    pub time_cgs: f64,
    /// One temperature unit in K.
    pub temperature_cgs: f64,
}

impl UnitSystem {
    /// SI (m, kg, s, K).
    pub const SI: UnitSystem = UnitSystem {
        length_cgs: 100.0,
        mass_cgs: 1000.0,
        time_cgs: 1.0,
        temperature_cgs: 1.0,
    };
}

/// Dimension of a quantity as exponents of (length, mass, time, temperature).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dim {
    /// Length exponent.
    pub l: f64,
    /// Mass exponent.
    pub m: f64,
    /// Time exponent.
    pub t: f64,
    /// Temperature exponent.
    pub temp: f64,
}

impl Dim {
    /// Dimensionless.
    pub const NONE: Dim = Dim {
        l: 0.0,
        m: 0.0,
        t: 0.0,
        temp: 0.0,
    };
    /// Length.
    pub const LENGTH: Dim = Dim {
        l: 1.0,
        m: 0.0,
        t: 0.0,
        temp: 0.0,
    };
    /// Mass.
    pub const MASS: Dim = Dim {
        l: 0.0,
        m: 1.0,
        t: 0.0,
        temp: 0.0,
    };
    /// Time.
    pub const TIME: Dim = Dim {
        l: 0.0,
        m: 0.0,
        t: 1.0,
        temp: 0.0,
    };
    /// Velocity.
    pub const VELOCITY: Dim = Dim {
        l: 1.0,
        m: 0.0,
        t: -1.0,
        temp: 0.0,
    };
    /// Acceleration.
    pub const ACCELERATION: Dim = Dim {
        l: 1.0,
        m: 0.0,
        t: -2.0,
        temp: 0.0,
    };
    /// Density.
    pub const DENSITY: Dim = Dim {
        l: -3.0,
        m: 1.0,
        t: 0.0,
        temp: 0.0,
    };
    /// Specific energy.
    pub const SPECIFIC_ENERGY: Dim = Dim {
        l: 2.0,
        m: 0.0,
        t: -2.0,
        temp: 0.0,
    };
    /// Pressure.
    pub const PRESSURE: Dim = Dim {
        l: -1.0,
        m: 1.0,
        t: -2.0,
        temp: 0.0,
    };

    fn to_cgs(self, u: &UnitSystem) -> f64 {
        u.length_cgs.powf(self.l)
            * u.mass_cgs.powf(self.m)
            * u.time_cgs.powf(self.t)
            * u.temperature_cgs.powf(self.temp)
    }
}

/// Create (truncate) an HDF5 file.
pub fn create(path: &Path) -> Result<hdf5::File> {
    hdf5::File::create(path).ctx(&format!("create {}", path.display()))
}

/// Open an HDF5 file read-only.
pub fn open(path: &Path) -> Result<hdf5::File> {
    hdf5::File::open(path).ctx(&format!("open {}", path.display()))
}

/// Open an HDF5 file read-write.
pub fn open_rw(path: &Path) -> Result<hdf5::File> {
    hdf5::File::open_rw(path).ctx(&format!("open {}", path.display()))
}

/// Create (truncate) a file of a popsynth layout: root attributes `format` (the layout's
/// name, which [`open_layout`] checks) and `version`.
pub fn create_layout(path: &Path, format: &str, version: f64) -> Result<hdf5::File> {
    let f = create(path)?;
    attr_str(&f, "format", format)?;
    attr_f64(&f, "version", version)?;
    Ok(f)
}

/// Open a file of the popsynth layout `format` read-only; a file whose root `format`
/// attribute names another layout is refused.
pub fn open_layout(path: &Path, format: &str) -> Result<hdf5::File> {
    let f = open(path)?;
    let found = read_attr_str(&f, "format")?;
    if found != format {
        return Err(H5Error::Format(format!(
            "{}: format {found:?}, expected {format:?}",
            path.display()
        )));
    }
    Ok(f)
}

/// Write the column `name` into `g` with its `units` attribute ("1" for pure numbers and
/// codes), as the popsynth layouts store physical values.
pub fn column<T: hdf5::H5Type>(g: &hdf5::Group, name: &str, data: &[T], units: &str) -> Result<()> {
    let ds = g
        .new_dataset_builder()
        .with_data(data)
        .create(name)
        .ctx(name)?;
    attr_str(&ds, "units", units)
}

/// Read the f64 column `name` of `g`, checking its `units` attribute.
pub fn read_column(g: &hdf5::Group, name: &str, units: &str) -> Result<Vec<f64>> {
    let ds = g.dataset(name).ctx(name)?;
    let u = read_attr_str(&ds, "units")?;
    if u != units {
        return Err(H5Error::Format(format!(
            "{name}: units {u:?}, expected {units:?}"
        )));
    }
    ds.read_raw::<f64>().ctx(name)
}

/// Get or create a group (nested paths "a/b" allowed).
pub fn group(parent: &hdf5::Group, name: &str) -> Result<hdf5::Group> {
    let mut g = parent.clone();
    for part in name.split('/').filter(|s| !s.is_empty()) {
        g = if g.link_exists(part) {
            g.group(part).ctx(part)?
        } else {
            g.create_group(part).ctx(part)?
        };
    }
    Ok(g)
}

/// Write the SWIFT `Units` group for a unit system.
pub fn write_unit_group(file: &hdf5::Group, u: &UnitSystem) -> Result<()> {
    let g = group(file, "Units")?;
    attr_f64(&g, "Unit length in cgs (U_L)", u.length_cgs)?;
    attr_f64(&g, "Unit mass in cgs (U_M)", u.mass_cgs)?;
    attr_f64(&g, "Unit time in cgs (U_t)", u.time_cgs)?;
    attr_f64(&g, "Unit current in cgs (U_I)", 1.0)?;
    attr_f64(&g, "Unit temperature in cgs (U_T)", u.temperature_cgs)?;
    Ok(())
}

fn unit_attrs(ds: &hdf5::Dataset, dim: Dim, u: &UnitSystem, desc: &str) -> Result<()> {
    attr_f64(ds, "U_L exponent", dim.l)?;
    attr_f64(ds, "U_M exponent", dim.m)?;
    attr_f64(ds, "U_t exponent", dim.t)?;
    attr_f64(ds, "U_I exponent", 0.0)?;
    attr_f64(ds, "U_T exponent", dim.temp)?;
    attr_f64(ds, "a-scale exponent", 0.0)?;
    attr_f64(ds, "h-scale exponent", 0.0)?;
    let f = dim.to_cgs(u);
    attr_f64(
        ds,
        "Conversion factor to CGS (not including cosmological corrections)",
        f,
    )?;
    attr_f64(
        ds,
        "Conversion factor to physical CGS (including cosmological corrections)",
        f,
    )?;
    attr_str(ds, "Description", desc)?;
    Ok(())
}

/// Write an f64 dataset of `shape` (row-major `data`) with unit attributes.
pub fn write_f64(
    g: &hdf5::Group,
    name: &str,
    data: &[f64],
    shape: &[usize],
    dim: Dim,
    u: &UnitSystem,
    desc: &str,
) -> Result<()> {
    let ds = g
        .new_dataset::<f64>()
        .shape(shape.to_vec())
        .create(name)
        .ctx(name)?;
    ds.write_raw(data).ctx(name)?;
    unit_attrs(&ds, dim, u, desc)
}

/// Write an N×3 f64 dataset from vectors.
pub fn write_vec3(
    g: &hdf5::Group,
    name: &str,
    data: &[[f64; 3]],
    dim: Dim,
    u: &UnitSystem,
    desc: &str,
) -> Result<()> {
    let flat: Vec<f64> = data.iter().flat_map(|v| v.iter().copied()).collect();
    write_f64(g, name, &flat, &[data.len(), 3], dim, u, desc)
}

/// Write an integer dataset (dimensionless).
pub fn write_int<T: hdf5::H5Type + Copy>(
    g: &hdf5::Group,
    name: &str,
    data: &[T],
    u: &UnitSystem,
    desc: &str,
) -> Result<()> {
    let ds = g
        .new_dataset::<T>()
        .shape(vec![data.len()])
        .create(name)
        .ctx(name)?;
    ds.write_raw(data).ctx(name)?;
    unit_attrs(&ds, Dim::NONE, u, desc)
}

/// Read a dataset as a flat vector.
pub fn read<T: hdf5::H5Type>(g: &hdf5::Group, name: &str) -> Result<Vec<T>> {
    g.dataset(name).ctx(name)?.read_raw::<T>().ctx(name)
}

/// Read an N×3 dataset.
pub fn read_vec3(g: &hdf5::Group, name: &str) -> Result<Vec<[f64; 3]>> {
    let flat: Vec<f64> = read(g, name)?;
    if !flat.chunks_exact(3).remainder().is_empty() {
        return Err(H5Error::Format(format!(
            "{name}: length {} not a multiple of 3",
            flat.len()
        )));
    }
    Ok(flat.chunks(3).map(|c| [c[0], c[1], c[2]]).collect())
}

/// Scalar f64 attribute.
pub fn attr_f64(loc: &hdf5::Location, name: &str, v: f64) -> Result<()> {
    let a = loc.new_attr::<f64>().shape(()).create(name).ctx(name)?;
    a.write_scalar(&v).ctx(name)
}

/// Array attribute of f64 or integers.
pub fn attr_slice<T: hdf5::H5Type + Copy>(loc: &hdf5::Location, name: &str, v: &[T]) -> Result<()> {
    let a = loc
        .new_attr::<T>()
        .shape(vec![v.len()])
        .create(name)
        .ctx(name)?;
    a.write_raw(v).ctx(name)
}

/// Scalar string attribute (UTF-8, variable length).
pub fn attr_str(loc: &hdf5::Location, name: &str, v: &str) -> Result<()> {
    let s = VarLenUnicode::from_str(v).map_err(|e| H5Error::Format(format!("{name}: {e}")))?;
    let a = loc
        .new_attr::<VarLenUnicode>()
        .shape(())
        .create(name)
        .ctx(name)?;
    a.write_scalar(&s).ctx(name)
}

/// Read a scalar f64 attribute.
pub fn read_attr_f64(loc: &hdf5::Location, name: &str) -> Result<f64> {
    loc.attr(name).ctx(name)?.read_scalar::<f64>().ctx(name)
}

/// Read a scalar string attribute.
pub fn read_attr_str(loc: &hdf5::Location, name: &str) -> Result<String> {
    let s: VarLenUnicode = loc.attr(name).ctx(name)?.read_scalar().ctx(name)?;
    Ok(s.as_str().to_string())
}

/// Read an array attribute.
pub fn read_attr_slice<T: hdf5::H5Type>(loc: &hdf5::Location, name: &str) -> Result<Vec<T>> {
    loc.attr(name).ctx(name)?.read_raw::<T>().ctx(name)
}

/// Runs a Python `script` with `path` as its argument and returns its stdout, or `None`
/// (with a note) when python3 + h5py, the field's reader, are absent. Panics if it fails.
#[cfg(test)]
pub(crate) fn h5py(script: &str, path: &Path) -> Option<String> {
    let present = std::process::Command::new("python3")
        .args(["-c", "import h5py"])
        .status()
        .is_ok_and(|s| s.success());
    if !present {
        eprintln!("h5py not installed (python3 -m pip install h5py): check skipped");
        return None;
    }
    let out = std::process::Command::new("python3")
        .arg("-c")
        .arg(script)
        .arg(path)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    Some(String::from_utf8(out.stdout).unwrap())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn generic_roundtrip_with_units() {
        let dir = std::env::temp_dir().join(format!("popsynth-h5-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("generic.h5");
        {
            let f = create(&path).unwrap();
            write_unit_group(&f, &UnitSystem::SI).unwrap();
            let g = group(&f, "Output/0001").unwrap();
            attr_f64(&g, "Time", 3.5).unwrap();
            write_f64(
                &g,
                "Sigma",
                &[1.0, 2.0, 3.0],
                &[3],
                Dim {
                    l: -2.0,
                    m: 1.0,
                    t: 0.0,
                    temp: 0.0,
                },
                &UnitSystem::SI,
                "surface density",
            )
            .unwrap();
            write_vec3(
                &g,
                "X",
                &[[1.0, 2.0, 3.0]],
                Dim::LENGTH,
                &UnitSystem::SI,
                "x",
            )
            .unwrap();
        }
        let f = open(&path).unwrap();
        let g = f.group("Output/0001").unwrap();
        assert_eq!(read_attr_f64(&g, "Time").unwrap(), 3.5);
        assert_eq!(read::<f64>(&g, "Sigma").unwrap(), vec![1.0, 2.0, 3.0]);
        let ds = g.dataset("Sigma").unwrap();
        let c = read_attr_f64(
            &ds,
            "Conversion factor to CGS (not including cosmological corrections)",
        )
        .unwrap();
        assert!((c - 1000.0 / 1e4).abs() < 1e-15, "kg/m² → g/cm² factor {c}");
        assert_eq!(
            read_attr_str(&ds, "Description").unwrap(),
            "surface density"
        );
        assert_eq!(read_vec3(&g, "X").unwrap(), vec![[1.0, 2.0, 3.0]]);
        std::fs::remove_dir_all(&dir).ok();
    }
}
