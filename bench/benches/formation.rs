//! `cargo bench --bench formation`: the formation-driver benchmark in quick mode (the same
//! code as `popsynth bench formation --quick`), written to target/bench-out.

use bench::formation::{run_bench, FormationArgs};
use bench::BenchOptions;

fn main() -> anyhow::Result<()> {
    // `cargo test --all-targets` runs bench targets without `--bench`: do nothing then.
    if !std::env::args().any(|a| a == "--bench") {
        return Ok(());
    }
    let out = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/bench-out");
    std::fs::create_dir_all(&out)?;
    run_bench(
        &BenchOptions { out, quick: true },
        &FormationArgs::default(),
    )
}
