//! `cargo bench --bench impacts`: the scaling-law against SPH impact grid in quick mode (the
//! same code as `popsynth bench impacts --quick`: 1000 particles, 2 h after contact), written
//! to target/bench-out.

use bench::impacts::{run, ImpactArgs};
use bench::BenchOptions;

fn main() -> anyhow::Result<()> {
    // `cargo test --all-targets` runs bench targets without `--bench`: do nothing then.
    if !std::env::args().any(|a| a == "--bench") {
        return Ok(());
    }
    let out = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/bench-out");
    std::fs::create_dir_all(&out)?;
    run(&BenchOptions { out, quick: true }, &ImpactArgs::default())
}
