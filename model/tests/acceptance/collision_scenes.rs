//! Scene tests (issue 4): one N-body scene per collision regime runs end to end, and its event
//! record shows the expected regime, the remnant masses and the debris; names, body count and
//! the booked energy stay consistent. Bodies given an `envelope_mass` reach the envelope-rich
//! model [E17 §5.5] above 1 % of their mass.

use model::collision::{setup_pair, setup_relative, CollisionModel};
use model::scene::{Scene, SceneRun};
use model::units::{AU_M, G_AU_MSUN_YR, M_EARTH_MSUN, M_SUN_KG};
use serde_json::Value;

fn radius_au(m: f64, rho: f64) -> f64 {
    (3.0 * m * M_SUN_KG / (4.0 * std::f64::consts::PI * rho)).cbrt() / AU_M
}

/// A TOML scene: a pair at 3 r_coll approaching with contact speed `t` v_esc and impact
/// parameter `b`, its centre of mass on a circular orbit at 1 AU.
fn scene(model: &str, m_t_earth: f64, gamma: f64, t: f64, b: f64) -> (String, f64) {
    let mt = m_t_earth * M_EARTH_MSUN;
    let mi = gamma * mt;
    let (rt, ri) = (radius_au(mt, 4000.0), radius_au(mi, 4000.0));
    let mu = G_AU_MSUN_YR * (mt + mi);
    let rc = rt + ri;
    let v = t * (2.0 * mu / rc).sqrt();
    let rel = setup_relative(mu, rc, v, b, 3.0 * rc).unwrap();
    let v_circ = (G_AU_MSUN_YR * (1.0 + mt + mi)).sqrt();
    let (tb, ib) = setup_pair((mt, rt), (mi, ri), rel, [1.0, 0.0, 0.0], [0.0, v_circ, 0.0]);
    let body = |name: &str, b: &model::collision::Body| {
        format!(
            "[[body]]\nname = \"{name}\"\nmass = {:?}\nradius = {:?}\nx = [{:?}, {:?}, {:?}]\nv = [{:?}, {:?}, {:?}]\n",
            b.mass, b.radius, b.x[0], b.x[1], b.x[2], b.v[0], b.v[1], b.v[2]
        )
    };
    let text = format!(
        "kind = \"nbody\"\nt_end = 0.01\n\n[nbody]\nintegrator = \"ias15\"\ncollision_model = \"{model}\"\n\n[star]\nmass = 1.0\n\n{}\n{}",
        body("target", &tb),
        body("impactor", &ib)
    );
    (text, mt + mi)
}

fn run(text: &str) -> Value {
    let mut run: SceneRun = Scene::from_toml_str(text).unwrap().start();
    while !run.advance(100_000).unwrap().done {}
    run.result()
}

fn check(model: &str, m: f64, gamma: f64, t: f64, b: f64, regime: &str, n_remnants: usize) {
    let (text, m_tot) = scene(model, m, gamma, t, b);
    let res = run(&text);
    let events = res["events"].as_array().unwrap();
    assert_eq!(
        events.len(),
        1,
        "{regime}: exactly one event, no re-detection: {events:?}"
    );
    let ev = &events[0];
    assert_eq!(ev["kind"], "collision");
    assert_eq!(ev["regime"], regime, "{ev}");
    let masses: Vec<f64> = ev["remnant_masses"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(masses.len(), n_remnants, "{ev}");
    let debris = ev["debris_mass"].as_f64().unwrap();
    let sum: f64 = masses.iter().sum::<f64>() + debris;
    assert!(
        (sum - m_tot).abs() <= 1e-14 * m_tot,
        "{regime}: mass {sum} vs {m_tot}"
    );
    let bodies = res["bodies"].as_array().unwrap();
    assert_eq!(bodies.len(), n_remnants);
    if n_remnants > 0 {
        assert_eq!(
            bodies.iter().filter(|b| b["name"] == "target").count(),
            1,
            "lr keeps the target's name"
        );
        let lr = bodies.iter().find(|b| b["name"] == "target").unwrap();
        assert_eq!(lr["mass"].as_f64().unwrap(), masses[0]);
    }
    if n_remnants == 2 {
        assert!(bodies.iter().any(|b| b["name"] == "impactor"));
    }
    // The energy removed by the collision is booked, so the error stays at integrator level.
    let err = res["energy_error"].as_f64().unwrap();
    assert!(err < 1e-9, "{regime}: energy error {err}");
}

#[test]
fn perfect_merge_scene() {
    check("ls2012", 1.0, 0.5, 0.9, 0.3, "perfect_merge", 1);
}

#[test]
fn merge_model_scene() {
    check("merge", 1.0, 0.5, 2.5, 0.3, "perfect_merge", 1);
}

#[test]
fn graze_and_merge_scene() {
    check("sl2012", 1.0, 0.3, 1.24, 0.62, "graze_and_merge", 1);
}

#[test]
fn hit_and_run_scene() {
    check("ls2012", 1.0, 0.2, 1.6, 0.8, "hit_and_run", 2);
    // The same impact under sl2012 is fast enough to stay a hit-and-run.
    check("sl2012", 1.0, 0.2, 1.6, 0.8, "hit_and_run", 2);
}

#[test]
fn disruption_scene() {
    check("ls2012", 2.0, 0.5, 2.5, 0.3, "disruption", 2);
}

#[test]
fn super_catastrophic_scene() {
    check("ls2012", 3.0, 0.8, 4.5, 0.1, "super_catastrophic", 1);
    // Small bodies: the remnant falls below one Moon mass and everything becomes debris.
    check("ls2012", 0.05, 0.8, 8.0, 0.1, "super_catastrophic", 0);
}

#[test]
fn collision_model_key_defaults_to_merge_and_rejects_unknown_names() {
    let (text, _) = scene("ls2012", 1.0, 0.5, 0.9, 0.3);
    let default = text.replace("collision_model = \"ls2012\"\n", "");
    let Scene::Nbody(s) = Scene::from_toml_str(&default).unwrap() else {
        panic!("not an N-body scene")
    };
    assert_eq!(s.nbody.collision_model, CollisionModel::Merge);
    let bad = text.replace("\"ls2012\"", "\"ls2013\"");
    let err = Scene::from_toml_str(&bad).unwrap_err().to_string();
    assert!(err.contains("ls2013"), "{err}");
}

#[test]
fn restart_across_a_collision_is_bit_identical() {
    let (text, _) = scene("ls2012", 1.0, 0.2, 1.6, 0.8);
    let scene = Scene::from_toml_str(&text).unwrap();
    let whole = {
        let mut r = scene.start();
        while !r.advance(1_000_000).unwrap().done {}
        serde_json::to_string(&r.result()).unwrap()
    };
    // Slice finely, round-trip the state through JSON at every slice boundary.
    let mut r = scene.start();
    loop {
        let done = r.advance(3).unwrap().done;
        let state = serde_json::to_string(&r).unwrap();
        r = serde_json::from_str(&state).unwrap();
        if done {
            break;
        }
    }
    let resumed = serde_json::to_string(&r.result()).unwrap();
    assert_eq!(whole, resumed);
    assert!(resumed.contains("hit_and_run"));
}

/// The scene of [`scene`] with extra keys on the target's `[[body]]` table.
fn with_target_keys(text: &str, keys: &str) -> String {
    let anchor = "name = \"target\"\n";
    assert!(text.contains(anchor));
    text.replace(anchor, &format!("{anchor}{keys}"))
}

fn single_event(res: &Value) -> &Value {
    let events = res["events"].as_array().unwrap();
    assert_eq!(events.len(), 1, "{events:?}");
    &events[0]
}

/// An impact that LS12 calls a disruption becomes `envelope_merge` once the target carries a 5 %
/// envelope; whether the envelope survives follows the given binding energy.
#[test]
fn envelope_merge_scene_keeps_or_loses_the_envelope() {
    let m_earth = 10.0;
    let (text, m_tot) = scene("ls2012", m_earth, 0.5, 2.5, 0.3);
    let m_t = m_earth * M_EARTH_MSUN;
    let env = 0.05 * m_t;
    assert_eq!(single_event(&run(&text))["regime"], "disruption");
    for (binding, retained) in [(1.0, true), (1e-30, false)] {
        let keys = format!("envelope_mass = {env:?}\nenvelope_binding_energy = {binding:?}\n");
        let res = run(&with_target_keys(&text, &keys));
        let ev = single_event(&res);
        assert_eq!(ev["regime"], "envelope_merge", "{ev}");
        assert_eq!(ev["envelope"]["envelope_retained"], retained, "{ev}");
        assert_eq!(ev["envelope"]["binding_energy_estimated"], false, "{ev}");
        let masses = ev["remnant_masses"].as_array().unwrap();
        assert_eq!(masses.len(), 1);
        let (m_rem, debris) = (
            masses[0].as_f64().unwrap(),
            ev["debris_mass"].as_f64().unwrap(),
        );
        let lost = if retained { 0.0 } else { env };
        assert!((debris - lost).abs() <= 1e-15 * m_tot, "debris {debris}");
        assert!((m_rem + debris - m_tot).abs() <= 1e-15 * m_tot);
        let body = &res["bodies"].as_array().unwrap()[0];
        assert_eq!(body["name"], "target");
        let kept = body["envelope_mass"].as_f64().unwrap();
        assert_eq!(kept, if retained { env } else { 0.0 });
        assert!(res["energy_error"].as_f64().unwrap() < 1e-9);
    }
    // Without a binding energy the outcome says it used the estimate.
    let res = run(&with_target_keys(
        &text,
        &format!("envelope_mass = {env:?}\n"),
    ));
    assert_eq!(
        single_event(&res)["envelope"]["binding_energy_estimated"],
        true
    );
}

/// D8: an envelope at or below 1 % leaves the impact to the scaling laws, and the envelope then
/// counts as remnant mass; the `merge` model keeps it on the merged body.
#[test]
fn thin_envelopes_stay_with_the_scaling_laws() {
    let (text, _) = scene("ls2012", 10.0, 0.5, 2.5, 0.3);
    let env = 0.009 * 10.0 * M_EARTH_MSUN;
    let keys = format!("envelope_mass = {env:?}\n");
    let res = run(&with_target_keys(&text, &keys));
    assert_eq!(single_event(&res)["regime"], "disruption");
    assert!(res["bodies"]
        .as_array()
        .unwrap()
        .iter()
        .all(|b| b["envelope_mass"] == 0.0));
    let merged = text.replace("\"ls2012\"", "\"merge\"");
    let res = run(&with_target_keys(&merged, &keys));
    assert_eq!(single_event(&res)["regime"], "perfect_merge");
    assert_eq!(res["bodies"][0]["envelope_mass"].as_f64().unwrap(), env);
}

#[test]
fn envelope_keys_are_validated() {
    let (text, _) = scene("ls2012", 1.0, 0.5, 0.9, 0.3);
    let m = M_EARTH_MSUN;
    for (keys, field) in [
        (
            format!("envelope_mass = {:?}\n", 1.5 * m),
            "body[0].envelope_mass",
        ),
        (
            "envelope_mass = -1e-9\n".to_string(),
            "body[0].envelope_mass",
        ),
        (
            "envelope_binding_energy = 1.0\n".to_string(),
            "body[0].envelope_binding_energy",
        ),
    ] {
        let err = Scene::from_toml_str(&with_target_keys(&text, &keys))
            .unwrap_err()
            .to_string();
        assert!(err.contains(field), "{keys}: {err}");
    }
}
