//! `cargo bench --bench planet`: the envelope benchmark in quick mode (the same code as
//! `popsynth bench planet --quick`), written to target/bench-out.

use bench::{planet, BenchOptions};

fn main() -> anyhow::Result<()> {
    // `cargo test --all-targets` runs bench targets without `--bench`: do nothing then.
    if !std::env::args().any(|a| a == "--bench") {
        return Ok(());
    }
    let out = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/bench-out");
    std::fs::create_dir_all(&out)?;
    planet::run(&BenchOptions { out, quick: true })
}
