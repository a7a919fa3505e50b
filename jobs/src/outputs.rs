//! Files a finished scene writes beside its result: the one place that decides which HDF5
//! files a run produces, used by `popsynth scene run` and by the worker.
//!
//! A file is written to `STEM.NAME.h5.part-TAG`, synced and renamed to `STEM.NAME.h5`, so a
//! reader never sees a partial file. Results are deterministic, so two workers that both
//! finish one job (a stale lease and its successor) write identical bytes: the rename is
//! idempotent, and only the fenced database commit decides which completion counts.

use std::path::{Path, PathBuf};

use model::scene::{OutputData, SceneRun};

use crate::checksum::crc32_hex;
use crate::h5::{self, H5Error};
use crate::store::OutputRow;

/// Errors while writing output files.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// HDF5 layer error.
    #[error(transparent)]
    H5(#[from] H5Error),
    /// File system error.
    #[error("{what} {path}: {source}")]
    Io {
        /// What was being done.
        what: &'static str,
        /// File concerned.
        path: PathBuf,
        /// OS error.
        #[source]
        source: std::io::Error,
    },
}

fn io<'a>(what: &'static str, path: &'a Path) -> impl FnOnce(std::io::Error) -> OutputError + 'a {
    move |source| OutputError::Io {
        what,
        path: path.to_path_buf(),
        source,
    }
}

/// Writes every file `run` produces as `dir/STEM.NAME.h5` (directories created as needed) and
/// returns one row per file, with `path` relative to `dir`. `tag` makes the temporary name
/// unique to the writer (a lease id). A run kind without files returns no rows.
pub fn write(
    run: &SceneRun,
    dir: &Path,
    stem: &str,
    tag: &str,
) -> Result<Vec<OutputRow>, OutputError> {
    run.outputs()
        .into_iter()
        .map(|o| match o.data {
            OutputData::DiscProfiles(p) => {
                write_one(dir, stem, o.name, tag, |f| h5::profiles::write(f, p))
            }
            OutputData::PlanetTrack(t) => {
                write_one(dir, stem, o.name, tag, |f| h5::track::write(f, t))
            }
            OutputData::FormationTracks(t) => write_one(dir, stem, o.name, tag, |f| {
                h5::formation::write(f, &t.planets, &t.disc)
            }),
            OutputData::SphSnapshot(s) => {
                let analysis = serde_json::to_string(&s.last).ok();
                write_one(dir, stem, o.name, tag, |f| {
                    h5::swift::write_state(f, &s.sim.cfg, &s.sim.state, analysis.as_deref())
                })
            }
        })
        .collect()
}

fn write_one(
    dir: &Path,
    stem: &str,
    name: &str,
    tag: &str,
    writer: impl FnOnce(&Path) -> h5::Result<()>,
) -> Result<OutputRow, OutputError> {
    let rel = format!("{stem}.{name}.h5");
    let path = dir.join(&rel);
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent).map_err(io("creating", parent))?;
    }
    let part = dir.join(format!("{rel}.part-{tag}"));
    writer(&part)?;
    let bytes = std::fs::read(&part).map_err(io("reading back", &part))?;
    std::fs::File::open(&part)
        .and_then(|f| f.sync_all())
        .map_err(io("syncing", &part))?;
    std::fs::rename(&part, &path).map_err(io("renaming into place", &path))?;
    Ok(OutputRow {
        name: name.to_string(),
        path: rel,
        checksum: crc32_hex(&bytes),
        bytes: bytes.len() as i64,
    })
}
