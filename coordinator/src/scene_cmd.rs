//! `popsynth scene run FILE.toml [--json]`: run one scene locally through the same code a
//! worker uses.

use anyhow::{Context, Result};
use model::impact::{Resolution, SphOutcome};
use model::scene::{Scene, SceneRun};
use std::path::Path;
use std::time::Instant;

/// Steps per slice when running locally (slices do not change results).
const SLICE_STEPS: u64 = 100_000;

/// Read and validate a scene file.
pub fn load_scene(path: &Path) -> Result<Scene> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("reading scene {}", path.display()))?;
    Scene::from_toml_str(&text).with_context(|| format!("in scene {}", path.display()))
}

/// Run a scene to its end; returns the final run state and the wall time in s. A formation
/// run parked on a giant impact (SPH resolve mode) gets its SPH child run here, in process,
/// as a worker would run the child job; record-mode requests have no table to go to locally
/// and are not run.
pub fn run_to_end(scene: &Scene) -> Result<(SceneRun, f64)> {
    let start = Instant::now();
    let mut run = scene.start();
    while !run.advance(SLICE_STEPS)?.done {
        if let Some(req) = run.pending_impact() {
            let resolution = match sph_child(&req.scene) {
                Ok(out) => Resolution::Sph(Box::new(out)),
                Err(e) => Resolution::Fallback(format!("sph run failed: {e}")),
            };
            run.resolve_impact(resolution)?;
        }
    }
    Ok((run, start.elapsed().as_secs_f64()))
}

/// The outcome of an SPH impact scene run to its end.
fn sph_child(scene: &model::impact::sph_run::SphScene) -> Result<SphOutcome> {
    let mut child = Scene::Sph(scene.clone()).start();
    while !child.advance(SLICE_STEPS)?.done {}
    match &child {
        SceneRun::Sph(r) => r.outcome().context("the SPH run has no impact stage"),
        _ => unreachable!("an SPH scene starts an SPH run"),
    }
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
    let (run, wall) = run_to_end(&scene)?;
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
