//! `popsynth report --db URL --population NAME --out DIR [--json]`: plots, CSV tables and a
//! summary of one population's formation results (`systems`, `planets` and `collisions`,
//! schema v3; units as in `migrations/*/0003_formation.sql`: M⊕, AU, degrees, years) and of
//! its SPH impacts (`impacts`, schema v4): SPH against collision-model largest remnants and
//! regime agreement.
//!
//! Everything is read before anything is written, so an unknown population or an unreachable
//! database leaves `DIR` untouched.

pub mod load;
pub mod render;
pub mod summarise;

use std::path::{Path, PathBuf};

use anyhow::Result;
use jobs::{OpenMode, Store};

use summarise::Summary;

/// Load, write and summarise; returns the summary and the files written.
pub async fn report(db: &str, population: &str, out: &Path) -> Result<(Summary, Vec<PathBuf>)> {
    let store = Store::open(db, OpenMode::ReadOnly, 1).await?;
    let data = load::load(&store, population).await;
    store.close().await;
    let data = data?;
    let summary = summarise::summarise(&data);
    let files = render::write(&data, &summary, out)?;
    Ok((summary, files))
}

/// `popsynth report`.
pub fn run(db: &str, population: &str, out: &Path, json: bool) -> Result<()> {
    let rt = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()?;
    let (summary, files) = rt.block_on(report(db, population, out))?;
    if json {
        println!("{}", summary.to_json(&files));
    } else {
        println!("{}", summary.render());
        println!("wrote {} files to {}", files.len(), out.display());
    }
    Ok(())
}
