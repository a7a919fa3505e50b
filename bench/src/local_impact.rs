//! A giant-impact SPH scene run locally (`popsynth scene run` for `kind = "sph"`, and the
//! SPH benchmarks): model's impact scene plus the local run's directories, relaxed bodies
//! cached on disk, HDF5 snapshots in SWIFT planetary layout with restart data
//! (`<out>/snap_NNNN.h5`) and a JSON summary of the final analysis and run statistics.
//! SI units inside; masses in Earth masses, times in hours in the scene file.
//!
//! Signals: USR1 saves and continues, TERM saves and exits, USR2 exits after the next
//! scheduled save. `resume = "<snapshot>"` continues bit-identically from a save.

use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use jobs::h5::swift;
use model::impact::sph_run::{SphRun, SphScene};
use model::scene::SceneKind;
use model::sph::analysis::Analysis;
use model::sph::setup::{build_body, BodySpec, Relaxed};
use model::units::{G_SI, M_EARTH_KG};
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU8, Ordering};
use std::sync::Arc;
use std::time::Instant;

/// An SPH scene file run locally: the impact (model's scene, run the same way by a worker)
/// plus the keys of a local run's files.
#[derive(Debug, Clone, PartialEq)]
pub struct LocalImpactScene {
    /// The impact.
    pub impact: SphScene,
    /// Output directory for snapshots (default: next to the scene file).
    pub out_dir: Option<PathBuf>,
    /// Cache directory for relaxed bodies (default: `<out_dir>/bodies`).
    pub cache_dir: Option<PathBuf>,
    /// Resume from this snapshot instead of setting up.
    pub resume: Option<PathBuf>,
}

impl LocalImpactScene {
    /// Parse and validate; errors name the field, value and allowed range.
    pub fn from_toml_str(text: &str) -> Result<LocalImpactScene> {
        let mut t: toml::Table = text.parse().context("parsing sph scene")?;
        let mut path = |key: &str| -> Result<Option<PathBuf>> {
            match t.remove(key) {
                None => Ok(None),
                Some(toml::Value::String(s)) => Ok(Some(PathBuf::from(s))),
                Some(v) => anyhow::bail!("invalid `{key}` = {v} (allowed: a path string)"),
            }
        };
        let (out_dir, cache_dir, resume) = (path("out_dir")?, path("cache_dir")?, path("resume")?);
        let impact = SphScene::from_table(t)?;
        Ok(LocalImpactScene {
            impact,
            out_dir,
            cache_dir,
            resume,
        })
    }
}

/// Relaxed body from the cache (JSON keyed by the spec's cache key), or build and store it.
pub fn cached_body(spec: &BodySpec, dir: &Path) -> Result<Relaxed> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let path = dir.join(format!("{}.json", spec.cache_key()));
    if let Ok(text) = std::fs::read_to_string(&path) {
        if let Ok(b) = serde_json::from_str::<Relaxed>(&text) {
            return Ok(b);
        }
    }
    let b = build_body(spec).map_err(|e| anyhow::anyhow!("building body: {e}"))?;
    let tmp = path.with_extension("json.tmp");
    std::fs::write(&tmp, serde_json::to_string(&b)?)?;
    std::fs::rename(&tmp, &path)?;
    Ok(b)
}

/// Run statistics in the summary.
#[derive(Debug, Clone, Serialize)]
pub struct RunStats {
    /// Steps taken.
    pub steps: u64,
    /// Derivative evaluations.
    pub evaluations: u64,
    /// Particle updates (evaluations × N) per wall second.
    pub particle_updates_per_s: f64,
    /// Wall time (s).
    pub wall_s: f64,
    /// Snapshots written.
    pub snapshots: Vec<PathBuf>,
    /// Particles removed as escaping.
    pub removed: usize,
    /// Why the run stopped: "done", "term", "usr2".
    pub stop: String,
}

const SIG_NONE: u8 = 0;
const SIG_USR1: u8 = 1;
const SIG_TERM: u8 = 2;
const SIG_USR2: u8 = 3;

fn install_signals() -> Arc<AtomicU8> {
    let flag = Arc::new(AtomicU8::new(SIG_NONE));
    let f = flag.clone();
    std::thread::spawn(move || {
        use tokio::signal::unix::{signal, SignalKind};
        let Ok(rt) = tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()
        else {
            return;
        };
        rt.block_on(async move {
            let (Ok(mut u1), Ok(mut t), Ok(mut u2)) = (
                signal(SignalKind::user_defined1()),
                signal(SignalKind::terminate()),
                signal(SignalKind::user_defined2()),
            ) else {
                return;
            };
            loop {
                let v = tokio::select! {
                    _ = u1.recv() => SIG_USR1,
                    _ = t.recv() => SIG_TERM,
                    _ = u2.recv() => SIG_USR2,
                };
                // TERM wins over a pending USR1/USR2.
                let _ = f.fetch_update(Ordering::SeqCst, Ordering::SeqCst, |old| {
                    Some(if old == SIG_TERM { old } else { v })
                });
            }
        });
    });
    flag
}

/// Set up (or resume) and run; returns the summary JSON.
pub fn run_scene(
    scene: &LocalImpactScene,
    base: &Path,
    progress: bool,
) -> Result<serde_json::Value> {
    run_scene_observed(scene, base, progress, &mut |_| {})
}

/// [`run_scene`], calling `on_output` with the analysis at every scheduled
/// output (before escaping particles are removed), e.g. to follow the bound
/// mass in time.
pub fn run_scene_observed(
    scene: &LocalImpactScene,
    base: &Path,
    mut progress: bool,
    on_output: &mut dyn FnMut(&Analysis),
) -> Result<serde_json::Value> {
    let imp = &scene.impact;
    let out = scene
        .out_dir
        .clone()
        .unwrap_or_else(|| base.join("sph-out"));
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    let cache = scene
        .cache_dir
        .clone()
        .unwrap_or_else(|| out.join("bodies"));
    let [spec_t, spec_i] = imp.body_specs();
    let bt = cached_body(&spec_t, &cache)?;
    let mut run = if let Some(r) = &scene.resume {
        let (cfg, st) =
            swift::read_snapshot(r).with_context(|| format!("reading {}", r.display()))?;
        // Target particle ids are 0..n_target: recover n_target from the cached body.
        let bi = cached_body(&spec_i, &cache)?;
        let start = imp
            .geometry(bt.radius, bi.radius)
            .start(G_SI)
            .map_err(|e| anyhow::anyhow!("{e}"))?;
        SphRun::from_state(imp, cfg, st, start, bt.particles.len() as u64)?
    } else {
        let bi = cached_body(&spec_i, &cache)?;
        let mut run = SphRun::with_bodies(imp, bt, bi);
        run.step()?; // assemble the impact
        run
    };
    fn stage(run: &SphRun) -> &model::impact::sph_run::ImpactStage {
        run.impact().expect("assembled above")
    }
    let (t_start, t_end, evals0, updates0) = {
        let s = stage(&run);
        (s.sim.state.t, s.t_end, s.sim.state.evaluations, s.updates)
    };
    let sig = install_signals();
    let wall = Instant::now();
    let mut snaps = Vec::new();
    if !std::io::IsTerminal::is_terminal(&std::io::stderr()) {
        progress = false;
    }
    let bar = if progress {
        let b = ProgressBar::new(((t_end - t_start).max(0.0) / 60.0).ceil() as u64);
        b.set_style(
            ProgressStyle::with_template(
                "{bar:40} {pos}/{len} sim-min  elapsed {elapsed}  ETA {eta}  {msg}",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        b
    } else {
        ProgressBar::hidden()
    };
    let save = |run: &SphRun, k: usize, a: Option<&Analysis>| -> Result<PathBuf> {
        let s = stage(run);
        let path = out.join(format!("snap_{k:04}.h5"));
        let aj = a.map(serde_json::to_string).transpose()?;
        swift::write_state(&path, &s.sim.cfg, &s.sim.state, aj.as_deref())
            .with_context(|| format!("writing {}", path.display()))?;
        Ok(path)
    };
    let mut stop = "done".to_string();
    let mut exit_after_save = false;
    while !run.done() {
        let reached = run.step()?;
        bar.set_position(((stage(&run).sim.state.t - t_start) / 60.0) as u64);
        match sig.swap(SIG_NONE, Ordering::SeqCst) {
            SIG_USR1 => {
                // Off-schedule save: no post-processing (thesis line 2030).
                snaps.push(save(&run, 9000 + snaps.len(), None)?);
            }
            SIG_TERM => {
                snaps.push(save(&run, 9000 + snaps.len(), None)?);
                stop = "term".into();
                break;
            }
            SIG_USR2 => exit_after_save = true,
            _ => {}
        }
        if let Some(a) = reached {
            on_output(&a);
            let k = stage(&run).k_out as usize;
            snaps.push(save(&run, k, Some(&a))?);
            bar.set_message(format!("M_lr = {:.3} M_E", a.largest.mass / M_EARTH_KG));
            if exit_after_save {
                stop = "usr2".into();
                break;
            }
        }
    }
    bar.finish_and_clear();
    let wall_s = wall.elapsed().as_secs_f64();
    let s = stage(&run);
    let stats = RunStats {
        steps: s.sim.state.step,
        evaluations: s.sim.state.evaluations - evals0,
        particle_updates_per_s: (s.updates - updates0) / wall_s.max(1e-9),
        wall_s,
        snapshots: snaps,
        removed: s.removed as usize,
        stop,
    };
    let mut v = serde_json::to_value(run.result())?;
    v["stats"] = serde_json::to_value(&stats)?;
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = r#"
kind = "sph"
n_particles = 400
v_over_vesc = 1.1
angle_deg = 45.0
separation = 1.5
duration_h = 0.5
output_every_h = 0.25
[target]
mass_earth = 0.1
core_fraction = 0.3
[impactor]
mass_earth = 0.02
core_fraction = 0.3
"#;

    #[test]
    fn bad_input_names_the_field() {
        let e = format!(
            "{:#}",
            LocalImpactScene::from_toml_str(&GOOD.replace("angle_deg = 45.0", "angle_deg = 120.0"))
                .unwrap_err()
        );
        assert!(e.contains("angle_deg") && e.contains("120"), "{e}");
        let e = format!(
            "{:#}",
            LocalImpactScene::from_toml_str(&GOOD.replace("n_particles = 400", "n_particles = 10"))
                .unwrap_err()
        );
        assert!(e.contains("n_particles"), "{e}");
        let e = format!(
            "{:#}",
            LocalImpactScene::from_toml_str(&GOOD.replace(
                "core_fraction = 0.3\n[impactor]",
                "core_fraction = 1.3\n[impactor]"
            ))
            .unwrap_err()
        );
        assert!(e.contains("core_fraction"), "{e}");
        assert!(LocalImpactScene::from_toml_str(GOOD).is_ok());
    }

    /// End-to-end: set up, run, snapshot, resume from the first save and
    /// reach the same final state.
    #[test]
    fn scene_runs_and_resumes_identically() {
        let dir = std::env::temp_dir().join(format!("popsynth-sphcmd-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let mut s = LocalImpactScene::from_toml_str(GOOD).unwrap();
        s.out_dir = Some(dir.join("a"));
        s.cache_dir = Some(dir.join("cache"));
        let v = run_scene(&s, &dir, false).unwrap();
        let snaps: Vec<PathBuf> = serde_json::from_value(v["stats"]["snapshots"].clone()).unwrap();
        assert_eq!(snaps.len(), 2);
        assert!(v["largest_mass_earth"].as_f64().unwrap() > 0.05);
        let mut r = s.clone();
        r.out_dir = Some(dir.join("b"));
        r.resume = Some(snaps[0].clone());
        let w = run_scene(&r, &dir, false).unwrap();
        let a = swift::read_snapshot(&snaps[1]).unwrap().1;
        let wb: Vec<PathBuf> = serde_json::from_value(w["stats"]["snapshots"].clone()).unwrap();
        let b = swift::read_snapshot(&wb[0]).unwrap().1;
        assert_eq!(a, b, "resumed run differs");
        std::fs::remove_dir_all(&dir).ok();
    }
}
