//! `popsynth scene run FILE.toml [--json]`: run one scene locally through the same code a
//! worker uses.

use anyhow::{Context, Result};
use model::scene::{drive, Scene, SceneRun};
use std::path::Path;
use std::time::Instant;

/// Read and validate a scene file.
pub fn load_scene(path: &Path) -> Result<Scene> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("reading scene {}", path.display()))?;
    Scene::from_toml_str(&text).with_context(|| format!("in scene {}", path.display()))
}

/// The result object with the wall-clock field added, as `scene run --json` prints it.
pub fn result_with_wall(run: &SceneRun, wall_seconds: f64) -> serde_json::Value {
    let mut v = run.result();
    if let Some(obj) = v.as_object_mut() {
        obj.insert("wall_seconds".into(), serde_json::json!(wall_seconds));
    }
    v
}

/// `scene run`.
pub fn run(path: &Path, json: bool, out_dir: &Path) -> Result<()> {
    let scene = load_scene(path)?;
    let start = Instant::now();
    let run = drive::run_to_end(&scene)?;
    let wall = start.elapsed().as_secs_f64();
    let mut out = result_with_wall(&run, wall);
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("scene");
    let files = jobs::outputs::write(&run, out_dir, stem, &std::process::id().to_string())
        .with_context(|| format!("writing outputs under {}", out_dir.display()))?;
    for f in files {
        // "profiles_file" (disc: Σ_g, Σ_s, T per output time), "track_file" (planet track).
        out[format!("{}_file", f.name)] =
            serde_json::json!(out_dir.join(&f.path).display().to_string());
    }
    if json {
        println!("{}", serde_json::to_string(&out)?);
        return Ok(());
    }
    println!("{}", run.summary(wall));
    for (k, v) in out.as_object().into_iter().flatten() {
        if let Some(name) = k.strip_suffix("_file") {
            println!("{name}: {}", v.as_str().unwrap_or_default());
        }
    }
    Ok(())
}
