//! The formation scene of one sampled system: a population is many formation scenes, and a
//! job runs its system through the same scene code as `popsynth scene run`.

use super::{PopulationSpec, SystemDraw};
use crate::units::M_EARTH_MSUN;
use toml::{Table, Value};

fn table(pairs: impl IntoIterator<Item = (&'static str, Value)>) -> Table {
    pairs.into_iter().map(|(k, v)| (k.to_string(), v)).collect()
}

/// The `kind = "formation"` scene table of `draw` under `spec`: the star, the sampled disc
/// (profile, dust-to-gas ratio and ice-line factors, wind and EUV), the embryos (masses in M⊕, angles in degrees)
/// and the run settings of the spec. The spec's `[solids]`, `[nbody]`, `[steps]` and `[sph]`
/// override tables are copied as given; the scene parser validates them.
pub fn formation_table(spec: &PopulationSpec, draw: &SystemDraw) -> Table {
    let d = &draw.disc;
    let mut scene = table([
        ("kind", Value::from("formation")),
        (
            "star",
            Value::Table(table([
                ("mass", Value::from(d.m_star)),
                ("euv_photon_rate", Value::from(d.euv_photon_rate)),
            ])),
        ),
        (
            "disc",
            Value::Table(table([
                ("mass", Value::from(d.mass)),
                ("r_cutoff", Value::from(d.r_cutoff)),
                ("beta", Value::from(d.beta)),
                ("r_in", Value::from(d.r_in)),
                ("alpha", Value::from(d.alpha)),
                ("dust_to_gas", Value::from(d.dust_to_gas)),
                ("ice_factor_inside", Value::from(d.ice_factor_inside)),
                ("ice_factor_outside", Value::from(d.ice_factor_outside)),
                ("wind_sigma_dot", Value::from(d.wind_sigma_dot)),
                ("wind_radius", Value::from(d.wind_radius)),
            ])),
        ),
    ]);
    if let Some(t) = spec.t_end {
        scene.insert("t_end".into(), Value::from(t));
    }
    // DiscParams holds m; the scene takes km.
    let mut solids = table([(
        "planetesimal_radius",
        Value::from(d.planetesimal_radius / 1e3),
    )]);
    solids.extend(spec.solids.clone());
    scene.insert("solids".into(), Value::Table(solids));
    let p = &spec.physics;
    scene.insert(
        "physics".into(),
        Value::Table(table([
            ("migration", Value::from(p.migration)),
            ("damping", Value::from(p.damping)),
            ("solid_accretion", Value::from(p.solid_accretion)),
            ("gas_accretion", Value::from(p.gas_accretion)),
            ("collisions", Value::from(p.collisions)),
        ])),
    );
    let mut nbody = table([(
        "collision_model",
        Value::try_from(spec.collision_model).expect("a unit enum serialises to a string"),
    )]);
    nbody.extend(spec.nbody.clone());
    scene.insert("nbody".into(), Value::Table(nbody));
    if !spec.steps.is_empty() {
        scene.insert("steps".into(), Value::Table(spec.steps.clone()));
    }
    if !spec.sph.is_empty() {
        scene.insert("sph".into(), Value::Table(spec.sph.clone()));
    }
    let deg = f64::to_degrees;
    let embryos = draw
        .embryos
        .iter()
        .map(|e| {
            Value::Table(table([
                ("mass", Value::from(e.mass / M_EARTH_MSUN)),
                ("a", Value::from(e.a)),
                ("e", Value::from(e.e)),
                ("inc", Value::from(deg(e.inc))),
                ("Omega", Value::from(deg(e.node))),
                ("omega", Value::from(deg(e.peri))),
                ("M", Value::from(deg(e.mean_anomaly))),
            ]))
        })
        .collect();
    scene.insert("embryo".into(), Value::Array(embryos));
    scene
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::collision::CollisionModel;
    use crate::population::Population;
    use crate::scene::Scene;

    #[test]
    fn a_draw_becomes_a_formation_scene_with_the_sampled_disc_and_embryos() {
        let mut spec = PopulationSpec::new("t", 3, 7);
        spec.t_end = Some(1.0e3);
        spec.nbody.insert("integrator".into(), Value::from("ias15"));
        let pop = Population::new(&spec).unwrap();
        for i in 0..3 {
            let draw = pop.sample(i).unwrap();
            let scene = Scene::from_toml_value(formation_table(&spec, &draw)).unwrap();
            let Scene::Formation(f) = &scene else {
                panic!("not a formation scene");
            };
            let c = f.config().unwrap();
            assert_eq!(
                c.disc, draw.disc,
                "system {i}: the scene's disc is the sampled one"
            );
            assert_eq!(c.embryos.len(), draw.embryos.len());
            for (a, b) in c.embryos.iter().zip(&draw.embryos) {
                assert_eq!(a.a, b.a);
                assert!((a.mass * M_EARTH_MSUN / b.mass - 1.0).abs() < 1e-14);
                assert!(
                    (a.inc - b.inc).abs() < 1e-15
                        && (a.mean_anomaly - b.mean_anomaly).abs() < 1e-14
                );
            }
            assert_eq!(c.t_end, Some(1.0e3));
            // Canonical text reads back to the same scene.
            assert_eq!(
                Scene::from_toml_str(&scene.to_toml_string()).unwrap(),
                scene
            );
        }
    }

    #[test]
    fn a_bad_override_is_refused_by_the_scene_parser_naming_the_key() {
        let mut spec = PopulationSpec::new("t", 1, 7);
        spec.nbody.insert("dt".into(), Value::from(-1.0));
        let draw = Population::new(&spec).unwrap().sample(0).unwrap();
        let e = Scene::from_toml_value(formation_table(&spec, &draw))
            .unwrap_err()
            .to_string();
        assert!(e.contains("dt"), "{e}");
    }

    /// One default per concept (N15): a spec without `collision_model` runs `ls2012`, as a
    /// formation scene without it does, and both eject at 1000 AU.
    #[test]
    fn specs_and_scenes_share_the_collision_model_and_r_eject_defaults() {
        let spec =
            PopulationSpec::from_toml_str("name = \"d\"\nn_systems = 1\nseed = 7\n").unwrap();
        let draw = Population::new(&spec).unwrap().sample(0).unwrap();
        let mut table = formation_table(&spec, &draw);
        let Scene::Formation(f) = Scene::from_toml_value(table.clone()).unwrap() else {
            panic!("not a formation scene");
        };
        let from_spec = f.config().unwrap().nbody;
        // The same scene without the key the spec wrote: the scene's own default.
        table.remove("nbody");
        let Scene::Formation(f) = Scene::from_toml_value(table).unwrap() else {
            panic!("not a formation scene");
        };
        let own = f.config().unwrap().nbody;
        assert_eq!(from_spec.collision_model, CollisionModel::Ls2012);
        assert_eq!(own.collision_model, from_spec.collision_model);
        assert_eq!((own.r_eject, from_spec.r_eject), (1000.0, 1000.0));
    }
}
