//! N-body work–precision: wall time against energy error for every integrator over a range
//! of accuracy settings, on the outer Solar System (1e5 yr) and a compact system of 20
//! embryos with disc forces (1e4 yr). REBOUND (IAS15, WHFast, TRACE) runs on the same
//! initial conditions through `scripts/rebound_nbody.py` when it is installed; it is
//! an external oracle only, never linked.
//!
//! Run time: best wall time of 3 runs, for both codes.
//! Error measure: the maximum sampled |ΔE/E0| over the run (1000 samples). Disc forces do
//! work, so for the embryo system it is |E_end − E_ref|/|E_ref| against an IAS15 run at
//! ε = 1e-11 instead.

use crate::BenchOptions;
use crate::{scenes_dir, shipped_scene, timed_run};
use anyhow::{Context, Result};
use model::nbody::IntegratorName;
use model::scene::nbody::NbodyScene;
use model::scene::{Scene, SceneRun};
use plot::{self, Scale, Series};
use std::path::Path;
use std::process::Command;

/// Each configuration runs this many times; the best wall time counts (the machine is
/// shared, so the minimum is the least disturbed measurement). REBOUND gets the same.
const REPEAT: usize = 3;

/// One measured point.
#[derive(Debug, Clone)]
pub struct Point {
    pub case: String,
    pub code: String,
    pub integrator: String,
    pub parameter: String,
    pub wall_seconds: f64,
    pub error: f64,
    pub steps: u64,
}

fn load(name: &str, t_end: f64) -> Result<NbodyScene> {
    let Scene::Nbody(mut s) = shipped_scene(name)? else {
        anyhow::bail!("{name} is not an N-body scene");
    };
    s.t_end = t_end;
    Ok(s)
}

fn final_energy(run: &SceneRun) -> f64 {
    let SceneRun::Nbody(r) = run else {
        return f64::NAN;
    };
    r.sim.energy() + r.sim.energy_offset
}

fn measure(
    case: &str,
    base: &NbodyScene,
    name: IntegratorName,
    eps: Option<f64>,
    dt: Option<f64>,
    reference: Option<f64>,
) -> Result<Point> {
    let mut s = base.clone();
    s.nbody.integrator = name;
    s.nbody.epsilon = eps;
    s.nbody.dt = dt;
    let scene = Scene::Nbody(s);
    let (run, mut wall) = timed_run(&scene)?;
    for _ in 1..REPEAT {
        wall = wall.min(timed_run(&scene)?.1);
    }
    let r = run.result();
    let error = match reference {
        Some(e_ref) => ((final_energy(&run) - e_ref) / e_ref).abs(),
        None => r["max_energy_error"].as_f64().unwrap_or(f64::NAN),
    };
    let parameter = match (eps, dt) {
        (Some(e), _) => format!("epsilon={e:e}"),
        (None, Some(d)) => format!("dt={d:e}"),
        _ => "default".into(),
    };
    let label = format!("{name:?}").to_lowercase();
    eprintln!(
        "{case:>22} {label:>7} {parameter:>18}  wall {wall:9.4} s  error {error:9.3e}  steps {}",
        r["steps"]
    );
    Ok(Point {
        case: case.into(),
        code: "popsynth".into(),
        integrator: label,
        parameter,
        wall_seconds: wall,
        error,
        steps: r["steps"].as_u64().unwrap_or(0),
    })
}

/// Sweep all four integrators on one case.
fn sweep(
    case: &str,
    scene: &NbodyScene,
    p_inner: f64,
    reference: Option<f64>,
) -> Result<Vec<Point>> {
    let mut pts = Vec::new();
    for eps in [1e-5, 1e-7, 1e-9] {
        pts.push(measure(
            case,
            scene,
            IntegratorName::Ias15,
            Some(eps),
            None,
            reference,
        )?);
    }
    for frac in [0.1, 0.05, 0.025, 0.0123] {
        pts.push(measure(
            case,
            scene,
            IntegratorName::Whfast,
            None,
            Some(frac * p_inner),
            reference,
        )?);
    }
    for frac in [0.05, 0.0123, 0.003, 0.001] {
        pts.push(measure(
            case,
            scene,
            IntegratorName::Hybrid,
            None,
            Some(frac * p_inner),
            reference,
        )?);
    }
    for eps in [1e-8, 1e-10, 1e-12] {
        pts.push(measure(
            case,
            scene,
            IntegratorName::Bs,
            Some(eps),
            None,
            reference,
        )?);
    }
    Ok(pts)
}

fn period(a: f64) -> f64 {
    a.powf(1.5)
}

/// Run the benchmark and write `nbody.csv` and one PNG per case into `opts.out`.
pub fn run(opts: &BenchOptions, with_rebound: bool) -> Result<()> {
    let (t_oss, t_compact) = if opts.quick {
        (1.0e4, 1.0e3)
    } else {
        (1.0e5, 1.0e4)
    };
    let oss = load("outer-solar-system.toml", t_oss)?;
    let compact = load("compact-embryos.toml", t_compact)?;
    let mut points = sweep("outer-solar-system", &oss, period(5.2), None)?;
    let mut reference = compact.clone();
    reference.nbody.epsilon = Some(1e-11);
    let (ref_run, _) = timed_run(&Scene::Nbody(reference))?;
    let e_ref = final_energy(&ref_run);
    points.extend(sweep(
        "compact-embryos",
        &compact,
        period(0.5),
        Some(e_ref),
    )?);
    if with_rebound {
        match rebound(
            opts,
            &[
                ("outer-solar-system", t_oss, period(5.2), false),
                ("compact-embryos", t_compact, period(0.5), true),
            ],
        ) {
            Ok(r) => points.extend(r),
            Err(e) => eprintln!("REBOUND comparison skipped: {e:#}"),
        }
    }
    let rows: Vec<Vec<String>> = points
        .iter()
        .map(|p| {
            vec![
                p.case.clone(),
                p.code.clone(),
                p.integrator.clone(),
                p.parameter.clone(),
                format!("{:e}", p.wall_seconds),
                format!("{:e}", p.error),
                p.steps.to_string(),
            ]
        })
        .collect();
    let csv = opts.out.join("nbody.csv");
    plot::write_csv(
        &csv,
        &[
            "case",
            "code",
            "integrator",
            "parameter",
            "wall_seconds",
            "error",
            "steps",
        ],
        &rows,
    )?;
    for case in ["outer-solar-system", "compact-embryos"] {
        let mut series: Vec<Series> = Vec::new();
        for p in points.iter().filter(|p| p.case == case) {
            let name = format!("{} {}", p.code, p.integrator);
            match series.iter_mut().find(|s| s.name == name) {
                Some(s) => s.points.push((p.error, p.wall_seconds)),
                None => series.push(Series {
                    name,
                    points: vec![(p.error, p.wall_seconds)],
                }),
            }
        }
        for s in &mut series {
            s.points.sort_by(|a, b| a.0.total_cmp(&b.0));
        }
        let png = opts.out.join(format!("nbody-{case}.png"));
        plot::line_plot(
            &png,
            &format!("N-body work-precision: {case}"),
            "relative energy error",
            "wall time [s]",
            (Scale::Log, Scale::Log),
            &series,
        )?;
        eprintln!("wrote {}", png.display());
    }
    eprintln!("wrote {}", csv.display());
    Ok(())
}

/// Run the REBOUND script on the same scenes (case, t_end, inner period, whether the error is
/// against its own reference run); its CSV has the same columns.
fn rebound(opts: &BenchOptions, cases: &[(&str, f64, f64, bool)]) -> Result<Vec<Point>> {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/rebound_nbody.py");
    let mut pts = Vec::new();
    for (case, t_end, p_inner, own_reference) in cases {
        let out = opts.out.join(format!("rebound-{case}.csv"));
        let mut cmd = Command::new("python3");
        cmd.arg(&script)
            .arg("--scene")
            .arg(scenes_dir().join(format!("{case}.toml")))
            .arg("--case")
            .arg(case)
            .arg("--t-end")
            .arg(t_end.to_string())
            .arg("--out")
            .arg(&out)
            .arg("--p-inner")
            .arg(p_inner.to_string())
            .arg("--repeat")
            .arg(REPEAT.to_string());
        if *own_reference {
            cmd.arg("--own-reference");
        }
        let status = cmd.status().context("running python3 for REBOUND")?;
        anyhow::ensure!(status.success(), "{} failed ({status})", script.display());
        let text = std::fs::read_to_string(&out)?;
        for line in text.lines().skip(1) {
            let c: Vec<&str> = line.split(',').collect();
            anyhow::ensure!(c.len() == 7, "bad REBOUND CSV line: {line}");
            pts.push(Point {
                case: c[0].into(),
                code: c[1].into(),
                integrator: c[2].into(),
                parameter: c[3].into(),
                wall_seconds: c[4].parse()?,
                error: c[5].parse()?,
                steps: c[6].parse()?,
            });
        }
    }
    Ok(pts)
}
