//! The formation scene (`kind = "formation"`): parsing with every default written out, the
//! TOML round trip, located errors for bad input, and a sliced, serialised run that is
//! bit-identical to an uninterrupted one.

use model::scene::{Scene, SceneRun};

const EXAMPLE: &str = include_str!("../../../deploy/scenes/formation.toml");

fn with_t_end(t_end: f64) -> String {
    EXAMPLE.replace("t_end = 2.0e4", &format!("t_end = {t_end:?}"))
}

#[test]
fn example_round_trips_with_defaults_explicit() {
    let scene = Scene::from_toml_str(EXAMPLE).unwrap();
    assert_eq!(scene.kind(), "formation");
    let text = scene.to_toml_string();
    for key in [
        "dt_max",
        "dt_fraction",
        "encounter_hill",
        "name = \"e3\"",
        "r_eject",
        "solid_accretion = true",
        "collisions = true",
        "skips = true",
        "continuation = 0.0",
    ] {
        assert!(text.contains(key), "{key} missing in\n{text}");
    }
    assert_eq!(Scene::from_toml_str(&text).unwrap(), scene);
    // [solids] reaches the disc and the planets (km → m → cm).
    let Scene::Formation(f) =
        Scene::from_toml_str(&EXAMPLE.replace("= 0.3  # km", "= 1.5  # km")).unwrap()
    else {
        panic!("not a formation scene")
    };
    let c = f.config().unwrap();
    assert_eq!(c.disc.planetesimal_radius, 1500.0);
    assert_eq!(c.growth.planetesimal.radius, 1.5e5);
}

#[test]
fn bad_input_names_the_field() {
    for (from, to, needle) in [
        ("a = 5.8", "a = 5000.0", "embryo[3].a"),
        ("a = 2.9\n", "a = 2.9\nname = \"e0\"\n", "embryo[1].name"),
        ("a = 2.9\n", "a = 2.9\ne = 0.95\n", "embryo[1].e"),
        ("kind = \"formation\"", "kind = \"formatoin\"", "formatoin"),
        (
            "integrator = \"hybrid\"",
            "integrator = \"whfast\"",
            "whfast",
        ),
        ("t_end = 2.0e4", "t_end = -1.0", "t_end"),
        (
            "integrator = \"hybrid\"",
            "integrator = \"hybrid\"\ndt_fraction = 2.0",
            "nbody.dt_fraction",
        ),
        (
            "integrator = \"hybrid\"",
            "integrator = \"hybrid\"\ndt = 0.1\ndt_fraction = 0.01",
            "nbody.dt_fraction",
        ),
        (
            "integrator = \"hybrid\"",
            "integrator = \"ias15\"\ndt_fraction = 0.01",
            "nbody.dt_fraction",
        ),
        ("continuation = 0.0", "continuation = -5.0", "continuation"),
        ("damping = true", "growth = true", "growth"),
        (
            "planetesimal_radius = 0.3",
            "planetesimal_radius = 0.0",
            "solids.planetesimal_radius",
        ),
    ] {
        assert!(EXAMPLE.contains(from), "{from}");
        let err = Scene::from_toml_str(&EXAMPLE.replacen(from, to, 1))
            .unwrap_err()
            .to_string();
        assert!(err.contains(needle), "{to}: {err}");
    }
    let no_embryos: String = EXAMPLE.split("[[embryo]]").next().unwrap().to_string();
    let err = Scene::from_toml_str(&no_embryos).unwrap_err().to_string();
    assert!(err.contains("embryo"), "{err}");
}

#[test]
fn sliced_serialised_run_is_bit_identical() {
    let scene = Scene::from_toml_str(&with_t_end(2e3)).unwrap();
    let mut whole = scene.start();
    while !whole.advance(1 << 40).unwrap().done {}
    let mut run = scene.start();
    loop {
        let done = run.advance(500).unwrap().done;
        let state = serde_json::to_string(&run).unwrap();
        run = serde_json::from_str::<SceneRun>(&state).unwrap();
        if done {
            break;
        }
    }
    let (a, b) = (whole.result(), run.result());
    assert_eq!(
        serde_json::to_string(&a).unwrap(),
        serde_json::to_string(&b).unwrap()
    );
    assert!(a["budget"]["relative_error"].as_f64().unwrap() < 1e-10);
    assert_eq!(a["planets"].as_array().unwrap().len(), 4);
}

#[test]
fn physics_toggles_and_the_default_end_reach_the_config() {
    let text = EXAMPLE
        .replace("gas_accretion = true", "gas_accretion = false")
        .replace("collisions = true ", "collisions = false ")
        .replacen("t_end = 2.0e4", "skips = false", 1)
        .replace("continuation = 0.0", "continuation = 1.0e5");
    let Scene::Formation(f) = Scene::from_toml_str(&text).unwrap() else {
        panic!("not a formation scene")
    };
    let c = f.config().unwrap();
    assert_eq!(c.t_end, None);
    assert_eq!(c.continuation, 1e5);
    assert!(!c.skips);
    assert!(!c.physics.gas_accretion && !c.physics.collisions);
    assert!(c.physics.migration && c.physics.damping && c.physics.solid_accretion);
    // No [physics] at all: everything on.
    let start = EXAMPLE.find("[physics]").unwrap();
    let end = EXAMPLE.find("[nbody]").unwrap();
    let bare = format!("{}{}", &EXAMPLE[..start], &EXAMPLE[end..]);
    let Scene::Formation(f) = Scene::from_toml_str(&bare).unwrap() else {
        panic!("not a formation scene")
    };
    assert_eq!(
        f.config().unwrap().physics,
        model::system::Physics::default()
    );
}

/// One default per concept (N15): a formation scene without `collision_model` and a
/// population spec without it both resolve collisions with `ls2012`; the ejection distance
/// is 1000 AU in formation scenes as in N-body scenes; a sampled system's scene carries the
/// spec's `[nbody]` and `[steps]` keys (the detection radius and f_mig among them).
#[test]
fn one_default_per_concept_in_scenes_and_populations() {
    use model::collision::CollisionModel;
    use model::population::{scene::formation_table, PopulationSpec};
    let bare = EXAMPLE.replace("collision_model = \"ls2012\"", "");
    assert!(!bare.contains("collision_model") && !bare.contains("\nr_eject"));
    let Scene::Formation(f) = Scene::from_toml_str(&bare).unwrap() else {
        panic!("not a formation scene")
    };
    let c = f.config().unwrap();
    let spec = PopulationSpec::from_toml_str("name = \"d\"\nn_systems = 1\nseed = 1\n").unwrap();
    assert_eq!(spec.collision_model, CollisionModel::Ls2012);
    assert_eq!(c.nbody.collision_model, spec.collision_model);
    assert_eq!(c.nbody.r_eject, model::nbody::simulation::DEFAULT_R_EJECT);
    assert_eq!(c.nbody.r_eject, 1000.0);
    let mut spec = spec;
    spec.t_end = Some(1e3);
    spec.nbody
        .insert("detection_radius".into(), toml::Value::from("capture"));
    spec.steps.insert("f_mig".into(), toml::Value::from(0.01));
    let draw = model::population::sample_system(&spec, 0).unwrap();
    let Scene::Formation(f) = Scene::from_toml_value(formation_table(&spec, &draw)).unwrap() else {
        panic!("not a formation scene")
    };
    let c = f.config().unwrap();
    assert_eq!(c.nbody.collision_model, CollisionModel::Ls2012);
    assert_eq!(c.nbody.r_eject, 1000.0);
    assert_eq!(
        c.nbody.detection_radius,
        model::system::DetectionRadius::Capture
    );
    assert_eq!(c.steps.f_mig, 0.01);
}

/// `[nbody] detection_radius` and `[steps] f_mig`: defaults written out, values checked with
/// the field named, and the choice recorded in the result (N14, F18).
#[test]
fn detection_radius_and_f_mig_reach_the_config_and_the_result() {
    let text = Scene::from_toml_str(EXAMPLE).unwrap().to_toml_string();
    assert!(
        text.contains("detection_radius = \"core_density\""),
        "{text}"
    );
    assert!(text.contains("f_mig = 0.02"), "{text}");
    let capture = EXAMPLE.replace(
        "integrator = \"hybrid\"",
        "integrator = \"hybrid\"\ndetection_radius = \"capture\"",
    );
    let scene = Scene::from_toml_str(&capture.replace("t_end = 2.0e4", "t_end = 10.0")).unwrap();
    let mut run = scene.start();
    while !run.advance(1 << 40).unwrap().done {}
    assert_eq!(run.result()["detection_radius"], "capture");
    for (from, to, needle) in [
        (
            "integrator = \"hybrid\"",
            "integrator = \"hybrid\"\ndetection_radius = \"skin\"",
            "skin",
        ),
        ("[nbody]", "[steps]\nf_mig = 0.0\n[nbody]", "steps.f_mig"),
        ("[nbody]", "[steps]\nf_mig = 2.0\n[nbody]", "steps.f_mig"),
    ] {
        let err = Scene::from_toml_str(&EXAMPLE.replacen(from, to, 1))
            .unwrap_err()
            .to_string();
        assert!(err.contains(needle), "{to}: {err}");
    }
}
