//! `popsynth submit SPEC.toml --db URL`: one system and one job per scene, in one
//! transaction (the spec kinds: [`bench::submit_spec`]). Everything is read and validated
//! before the database is opened, so bad input changes nothing.

use std::path::Path;

use anyhow::Result;
use bench::submit_spec::resolve;
use jobs::{OpenMode, Store, SubmitOutcome};

/// `popsynth submit`.
pub fn run(spec: &Path, db: &str) -> Result<()> {
    let r = resolve(spec)?;
    // URL syntax is checked before anything touches the disk.
    jobs::Backend::from_url(db)?;
    let rt = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()?;
    rt.block_on(async {
        let store = Store::open(db, OpenMode::Create, 1).await?;
        let out = store.submit(&r.population, &r.systems).await?;
        store.close().await;
        match out {
            SubmitOutcome::Created { population_id, systems } => println!(
                "population {:?} (id {population_id}): {systems} systems queued, spec hash {}",
                r.population.name, r.population.spec_hash
            ),
            SubmitOutcome::Extended { population_id, added, systems } => println!(
                "population {:?} (id {population_id}) extended: {added} systems queued, {systems} in all",
                r.population.name
            ),
            SubmitOutcome::AlreadyPresent { population_id } => println!(
                "population {:?} (id {population_id}) is already present with the same spec; nothing changed",
                r.population.name
            ),
        }
        Ok(())
    })
}
