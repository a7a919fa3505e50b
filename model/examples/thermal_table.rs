//! Writes `model/data/thermal_vertical.csv`: the vertical-structure T_mid table for the
//! default disc parameters (decision DI26). Run with
//! `cargo run --release -p model --example thermal_table`.

use model::disc::vertical_table::VerticalTable;
use model::disc::DiscParams;
use std::time::Instant;

fn main() -> std::io::Result<()> {
    let p = DiscParams::default().thermal_params();
    let t0 = Instant::now();
    let tab = VerticalTable::build(&p);
    let dt = t0.elapsed().as_secs_f64();
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/data/thermal_vertical.csv");
    std::fs::write(path, tab.to_csv())?;
    eprintln!(
        "{path}: {} nodes in {dt:.2} s ({:.2} ms per column), {} failed solves",
        model::disc::vertical_table::N_R * model::disc::vertical_table::N_SIGMA,
        1e3 * dt / (model::disc::vertical_table::N_R * model::disc::vertical_table::N_SIGMA) as f64,
        tab.failed()
    );
    Ok(())
}
