//! Running a scene to its end in one process: the loop a local `scene run` and the
//! benchmarks share. A worker drives the same runs in slices between checkpoints instead.

use super::{Scene, SceneKind, SceneRun};
use crate::impact::sph_run::SphScene;
use crate::impact::Resolution;
use crate::run::RunError;

/// Steps per slice (slices do not change results).
const SLICE_STEPS: u64 = 100_000;

/// Run `scene` to its end and return the final run state (callers time it). A formation run
/// parked on a giant impact (SPH resolve mode) gets its SPH child run here, in process, as a
/// worker would run the child job; record-mode requests have no table to go to locally and
/// are not run.
pub fn run_to_end(scene: &Scene) -> Result<SceneRun, RunError> {
    let mut run = scene.start();
    while !run.advance(SLICE_STEPS)?.done {
        if let Some(req) = run.pending_impact() {
            let resolution = sph_child(&req.scene);
            run.resolve_impact(resolution)?;
        }
    }
    Ok(run)
}

/// The SPH impact scene run to its end, as the parked formation run's resolution: its
/// outcome, or the scaling-law fallback naming why the SPH run failed.
fn sph_child(scene: &SphScene) -> Resolution {
    let failed =
        |why: &dyn std::fmt::Display| Resolution::Fallback(format!("sph run failed: {why}"));
    let mut child = scene.start();
    loop {
        match child.advance(SLICE_STEPS) {
            Ok(p) if p.done => break,
            Ok(_) => {}
            Err(e) => return failed(&e),
        }
    }
    match child.outcome() {
        Some(out) => Resolution::Sph(Box::new(out)),
        None => failed(&"the SPH run has no impact stage"),
    }
}
