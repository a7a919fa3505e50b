//! The SPH hand-off of a formation run, in process: two embryos on crossing orbits meet at
//! t ≈ 0.013 yr (v_imp ≈ v_esc, nearly head-on). Resolve mode parks the run at contact; the SPH child's
//! outcome becomes the remnant; a parked run serialised and resumed gives the same bytes.

use model::impact::{Resolution, SphOutcome};
use model::scene::{Scene, SceneRun};
use serde_json::Value;

const SCENE: &str = include_str!("../../../tests/scenes/crossing-embryos.toml");

fn with_sph(mode: &str, extra: &str) -> String {
    format!("{SCENE}[sph]\nmode = \"{mode}\"\nparticles = 600\nduration = 0.5\n{extra}")
}

fn start(text: &str) -> SceneRun {
    Scene::from_toml_str(text).unwrap().start()
}

fn run_to_end(run: &mut SceneRun) {
    while !run.advance(1000).unwrap().done {
        assert!(run.pending_impact().is_none(), "parked unexpectedly");
    }
}

/// Advances until the run parks on its SPH impact.
fn run_to_pending(run: &mut SceneRun) {
    for _ in 0..10_000 {
        if run.pending_impact().is_some() {
            return;
        }
        assert!(
            !run.advance(1000).unwrap().done,
            "finished without an impact"
        );
    }
    panic!("no impact");
}

/// The SPH child of the parked request, run to its end: its outcome.
fn sph_outcome(run: &SceneRun) -> SphOutcome {
    let req = run.pending_impact().unwrap();
    let mut sph = Scene::Sph(req.scene.clone()).start();
    while !sph.advance(50).unwrap().done {}
    let SceneRun::Sph(s) = &sph else {
        unreachable!()
    };
    s.outcome().unwrap()
}

fn result(run: &SceneRun) -> Value {
    run.result()
}

#[test]
fn resolve_mode_parks_applies_the_sph_remnant_and_resumes_bit_identically() {
    let mut run = start(&with_sph("resolve", ""));
    run_to_pending(&mut run);
    let t_parked = run.advance(1000).unwrap().t;
    assert_eq!(
        run.advance(1000).unwrap().t,
        t_parked,
        "a parked run does not move"
    );
    let req = run.pending_impact().unwrap().clone();
    assert_eq!(
        (req.key, req.target.as_str(), req.impactor.as_str()),
        (0, "a", "b")
    );
    assert!(
        req.v_ratio > 0.9 && req.v_ratio < 1.1,
        "v/v_esc = {}",
        req.v_ratio
    );
    assert_eq!(req.scene.n_particles, 600);
    assert!(req.scene.after_contact && req.scene.duration_h == 0.5);
    assert_eq!(req.predicted.regime, "merge");
    // A checkpoint taken while parked resumes to the same bytes.
    let bytes = serde_json::to_vec(&run).unwrap();
    let mut resumed: SceneRun = serde_json::from_slice(&bytes).unwrap();
    let out = sph_outcome(&run);
    for r in [&mut run, &mut resumed] {
        r.resolve_impact(Resolution::Sph(Box::new(out.clone())))
            .unwrap();
        run_to_end(r);
    }
    let (a, b) = (result(&run), result(&resumed));
    assert_eq!(a.to_string(), b.to_string());
    let c = &a["collisions"][0];
    assert_eq!(c["sph"]["decision"], "resolved", "{c}");
    assert!(c["sph"]["time_offset_h"].as_f64().unwrap() > 0.49);
    // The surviving planet is the SPH largest remnant (mass to round-off of the unit change).
    let survivors: Vec<&Value> = a["planets"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|p| p["fate"] == "survived")
        .collect();
    let sph_masses: Vec<f64> = std::iter::once(out.largest.mass)
        .chain(out.second.iter().map(|s| s.mass))
        .collect();
    assert_eq!(survivors.len(), sph_masses.len(), "{survivors:?}");
    let m0 = c["remnant_masses"][0].as_f64().unwrap();
    assert!(
        (m0 / out.largest.mass - 1.0).abs() < 1e-12,
        "{m0} vs {}",
        out.largest.mass
    );
    let debris = c["debris"].as_f64().unwrap();
    let total = c["m_target"].as_f64().unwrap() + c["m_impactor"].as_f64().unwrap();
    assert!((debris - (total - sph_masses.iter().sum::<f64>())).abs() < 1e-9 * total);
    assert!(a["budget"]["relative_error"].as_f64().unwrap() < 1e-12);
}

#[test]
fn a_fallback_settles_the_parked_collision_as_the_scaling_laws_do() {
    let mut run = start(&with_sph("resolve", ""));
    run_to_pending(&mut run);
    run.resolve_impact(Resolution::Fallback("forced".into()))
        .unwrap();
    run_to_end(&mut run);
    let mut off = start(SCENE);
    run_to_end(&mut off);
    let (a, b) = (result(&run), result(&off));
    assert_eq!(a["collisions"][0]["sph"]["decision"], "fallback");
    assert_eq!(a["collisions"][0]["sph"]["reason"], "forced");
    assert_eq!(
        a["planets"], b["planets"],
        "fallback differs from the scaling laws"
    );
}

#[test]
fn record_mode_never_parks_and_keeps_the_scaling_law_outcome() {
    let mut run = start(&with_sph("record", ""));
    run_to_end(&mut run);
    let mut off = start(SCENE);
    run_to_end(&mut off);
    assert_eq!(run.impact_requests().len(), 1);
    assert_eq!(run.impact_requests()[0].key, 0);
    let (a, b) = (result(&run), result(&off));
    assert_eq!(a["collisions"][0]["sph"]["decision"], "recorded");
    assert_eq!(a["planets"], b["planets"]);
}

#[test]
fn a_collision_outside_the_criteria_is_recorded_with_its_reason() {
    let mut run = start(&with_sph("resolve", "min_total_mass = 5.0\n"));
    run_to_end(&mut run);
    let a = result(&run);
    let n = &a["collisions"][0]["sph"];
    assert_eq!(n["decision"], "not_qualified");
    assert!(
        n["reason"]
            .as_str()
            .unwrap()
            .contains("sph.min_total_mass = 5"),
        "{n}"
    );
    let mut run = start(&with_sph("resolve", "gamma_min = 0.9\n"));
    run_to_end(&mut run);
    let n = &result(&run)["collisions"][0]["sph"];
    assert!(
        n["reason"].as_str().unwrap().contains("sph.gamma_min"),
        "{n}"
    );
}

#[test]
fn a_bad_policy_names_the_field_value_and_range() {
    let e = Scene::from_toml_str(&with_sph("resolve", "gamma_min = 2.0\n"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("sph.gamma_min") && e.contains('2') && e.contains("[0, 1]"),
        "{e}"
    );
    let e = Scene::from_toml_str(&with_sph("maybe", ""))
        .unwrap_err()
        .to_string();
    assert!(e.contains("maybe") && e.contains("mode"), "{e}");
    let e =
        Scene::from_toml_str(&with_sph("resolve", "").replace("particles = 600", "particles = 10"))
            .unwrap_err()
            .to_string();
    assert!(e.contains("sph.particles"), "{e}");
}
