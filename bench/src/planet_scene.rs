//! Single-planet scene benchmark (issue 6), written to `<out>/planet_scene.csv` and `.png`:
//! the scene of `deploy/scenes/planet.toml` run to its end (disc dispersal, t_end or the
//! disc's inner edge), and the same scene without migration (which runs to dispersal), at
//! several step controls `rel_change`: wall time against the relative error of the final
//! planet mass and a, against a run at a quarter of the smallest `rel_change`.

use crate::BenchOptions;
use crate::{shipped_scene, timed_run};
use anyhow::Result;
use model::scene::planet::PlanetScene;
use model::scene::Scene;
use plot::{self, Scale, Series};

fn run(s: &PlanetScene) -> Result<(f64, serde_json::Value)> {
    let (r, wall) = timed_run(&Scene::Planet(s.clone()))?;
    Ok((wall, r.result()))
}

fn mass(v: &serde_json::Value) -> f64 {
    let f = &v["final"];
    f["core_mass"].as_f64().unwrap_or(f64::NAN) + f["envelope_mass"].as_f64().unwrap_or(f64::NAN)
}

/// `popsynth bench planet-scene`.
pub fn run_bench(opts: &BenchOptions) -> Result<()> {
    let shipped = match shipped_scene("planet.toml")? {
        Scene::Planet(s) => s,
        other => anyhow::bail!("planet.toml is a {} scene", other.kind()),
    };
    let fixed_a = PlanetScene {
        migration: false,
        ..shipped.clone()
    };
    let rels: &[f64] = if opts.quick {
        &[0.01, 0.04]
    } else {
        &[0.005, 0.01, 0.02, 0.04, 0.08]
    };
    let mut rows = Vec::new();
    let mut series = Vec::new();
    for (name, base) in [("shipped", &shipped), ("no migration", &fixed_a)] {
        let with = |r: f64| {
            let mut s = base.clone();
            s.growth.rel_change = r;
            s
        };
        let (_, reference) = run(&with(0.25 * rels[0]))?;
        let (m_ref, a_ref) = (
            mass(&reference),
            reference["final"]["a"].as_f64().unwrap_or(1.0),
        );
        let mut pts = Vec::new();
        for &r in rels {
            let (wall, v) = run(&with(r))?;
            let err_m = (mass(&v) / m_ref - 1.0).abs();
            let err_a = (v["final"]["a"].as_f64().unwrap_or(f64::NAN) / a_ref - 1.0).abs();
            println!(
                "planet scene ({name}) rel_change {r}: wall {wall:.3} s, {} steps, t = {} yr ({}), final mass {:.4} M_earth (error {err_m:.2e}), a {} AU (error {err_a:.2e})",
                v["steps"], v["t"], v["stop"], mass(&v), v["final"]["a"]
            );
            rows.push(vec![
                name.to_string(),
                r.to_string(),
                format!("{wall:.4}"),
                v["steps"].to_string(),
                v["t"].to_string(),
                v["stop"].to_string(),
                format!("{:.8e}", mass(&v)),
                format!("{err_m:.4e}"),
                format!("{err_a:.4e}"),
            ]);
            pts.push((wall, err_m.max(err_a)));
        }
        series.push(Series {
            name: name.to_string(),
            points: pts,
        });
    }
    plot::write_csv(
        &opts.out.join("planet_scene.csv"),
        &[
            "case",
            "rel_change",
            "wall_s",
            "steps",
            "t_final_yr",
            "stop",
            "final_mass_mearth",
            "rel_error_mass",
            "rel_error_a",
        ],
        &rows,
    )?;
    plot::line_plot(
        &opts.out.join("planet_scene.png"),
        "Single-planet scene to its end: wall time vs final mass / a error",
        "wall time [s]",
        "max relative error (mass, a) vs rel_change/4 reference",
        (Scale::Log, Scale::Log),
        &series,
    )?;
    println!("planet scene benchmark written to {}", opts.out.display());
    Ok(())
}
