//! `popsynth scene run impact.toml [--json]` for `kind = "sph"`: a giant impact between two
//! differentiated bodies, run by [`bench::local_impact`] (snapshots, body cache, resume,
//! signals).

use anyhow::{Context, Result};
use bench::local_impact::{run_scene, LocalImpactScene};
use std::path::Path;

/// True if the TOML file declares `kind = "sph"`.
pub fn is_sph_scene(path: &Path) -> Result<bool> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("reading scene {}", path.display()))?;
    let t: toml::Table = text
        .parse()
        .with_context(|| format!("parsing {}", path.display()))?;
    Ok(t.get("kind").and_then(|k| k.as_str()) == Some("sph"))
}

/// `scene run` for an SPH scene.
pub fn run(path: &Path, json: bool) -> Result<()> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("reading scene {}", path.display()))?;
    let scene = LocalImpactScene::from_toml_str(&text)
        .with_context(|| format!("in scene {}", path.display()))?;
    let base = path.parent().unwrap_or(Path::new("."));
    let v = run_scene(&scene, base, !json)?;
    if json {
        println!("{}", serde_json::to_string(&v)?);
    } else {
        let f = |k: &str| v.get(k).and_then(|x| x.as_f64()).unwrap_or(f64::NAN);
        println!("t = {:.1} h after start", f("t_s") / 3600.0);
        println!(
            "largest remnant = {:.4} M_E, second = {:.4} M_E",
            f("largest_mass_earth"),
            f("second_mass_earth")
        );
        println!(
            "disc = {:.4} M_E, escaping = {:.4} M_E",
            f("disc_mass_earth"),
            f("escaping_mass_earth")
        );
        println!("stats: {}", v["stats"]);
    }
    Ok(())
}
