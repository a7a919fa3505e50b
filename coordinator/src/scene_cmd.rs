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
    print_summary(&out);
    Ok(())
}

fn print_summary(v: &serde_json::Value) {
    let f = |k: &str| v.get(k).and_then(|x| x.as_f64()).unwrap_or(f64::NAN);
    if v.get("kind").and_then(|k| k.as_str()) == Some("formation") {
        print_formation(v);
        return;
    }
    if v.get("kind").and_then(|k| k.as_str()) == Some("planet") {
        let fin = &v["final"];
        let g = |k: &str| fin[k].as_f64().unwrap_or(f64::NAN);
        println!("t = {} yr, stop: {}", f("t"), v["stop"]);
        println!(
            "final: core {:.4} M_earth, envelope {:.4} M_earth, a = {:.4} AU, phase {}",
            g("core_mass"),
            g("envelope_mass"),
            g("a"),
            fin["phase"]
        );
        match v["crossover"].as_object() {
            Some(c) => println!(
                "crossover at t = {:.4e} yr, M = {:.3} M_earth",
                c["time"].as_f64().unwrap_or(f64::NAN),
                c["mass"].as_f64().unwrap_or(f64::NAN)
            ),
            None => println!("no crossover"),
        }
        println!("track: {}", v["track_file"]);
        println!(
            "steps = {}, wall time = {:.3} s",
            v["steps"],
            f("wall_seconds")
        );
        return;
    }
    if v.get("kind").and_then(|k| k.as_str()) == Some("disc") {
        let b = &v["mass_budget"];
        println!("t = {} yr, lifetime = {} yr", f("t"), v["lifetime"]);
        println!("ice line at t = 0: {} AU", v["ice_line"]);
        for k in [
            "initial",
            "disc",
            "accreted_by_star",
            "photoevaporated",
            "accreted_by_planets",
            "outflow_outer_edge",
        ] {
            println!("{k:<20} {:>14.6e} M_sun", b[k].as_f64().unwrap_or(f64::NAN));
        }
        println!(
            "budget error = {:.3e}, steps = {}",
            f("budget_error"),
            v["steps"]
        );
        println!("wall time = {:.3} s", f("wall_seconds"));
        return;
    }
    println!(
        "t = {} yr (Gaussian years, G = 4π² AU³ M_sun⁻¹ yr⁻²)",
        f("t")
    );
    println!(
        "steps = {}",
        v.get("steps").and_then(|x| x.as_u64()).unwrap_or(0)
    );
    println!(
        "energy error |ΔE/E0| = {:.3e} (max sampled {:.3e})",
        f("energy_error"),
        f("max_energy_error")
    );
    println!("wall time = {:.3} s", f("wall_seconds"));
    if let Some(bodies) = v.get("bodies").and_then(|b| b.as_array()) {
        println!(
            "{:<12} {:>14} {:>14} {:>12} {:>10}",
            "body", "mass [M_sun]", "a [AU]", "e", "inc [deg]"
        );
        for b in bodies {
            let g = |k: &str| b.get(k).and_then(|x| x.as_f64()).unwrap_or(f64::NAN);
            println!(
                "{:<12} {:>14.6e} {:>14.8} {:>12.6e} {:>10.5}",
                b.get("name").and_then(|x| x.as_str()).unwrap_or("?"),
                g("mass"),
                g("a"),
                g("e"),
                g("inc")
            );
        }
    }
    if let Some(events) = v.get("events").and_then(|b| b.as_array()) {
        for e in events {
            print!("event at t = {} yr: {} {}", e["t"], e["kind"], e["bodies"]);
            if let Some(regime) = e.get("regime") {
                print!(
                    " {regime}, remnant masses {} M_sun, debris {} M_sun",
                    e["remnant_masses"], e["debris_mass"]
                );
            }
            println!();
        }
    }
}

fn print_formation(v: &serde_json::Value) {
    let num = |x: &serde_json::Value| x.as_f64().unwrap_or(f64::NAN);
    println!(
        "t = {} yr ({}), {} formation steps, {} N-body steps, disc lifetime {} yr",
        v["t"], v["end_reason"], v["steps"], v["nbody_steps"], v["disc_lifetime"]
    );
    println!(
        "mass budget error = {:.3e}, wall time = {:.3} s",
        num(&v["budget"]["relative_error"]),
        num(&v["wall_seconds"])
    );
    println!(
        "{:<10} {:>12} {:>12} {:>10} {:>10} {:>9} {:>18}",
        "planet", "core [M_E]", "env [M_E]", "a [AU]", "e", "phase", "fate"
    );
    for p in v["planets"].as_array().into_iter().flatten() {
        println!(
            "{:<10} {:>12.5} {:>12.5e} {:>10.4} {:>10.3e} {:>9} {:>18}",
            p["name"].as_str().unwrap_or("?"),
            num(&p["m_core"]),
            num(&p["m_env"]),
            num(&p["a"]),
            num(&p["e"]),
            p["phase"].as_str().unwrap_or("?"),
            p["fate"].as_str().unwrap_or("?")
        );
    }
    for c in v["collisions"].as_array().into_iter().flatten() {
        println!(
            "collision at t = {} yr: {} + {} -> {} {}, debris {} M_E",
            c["t"], c["target"], c["impactor"], c["regime"], c["remnant_masses"], c["debris"]
        );
    }
    println!("skips: {}", v["skips"]);
}
