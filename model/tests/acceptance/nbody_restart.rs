//! Restart: integrate to t1, serialise, resume to t2; bitwise equal to the uninterrupted
//! run, and independent of how the run is cut into slices, for every integrator.
use crate::common;

use model::nbody::Simulation;

fn bits(sim: &Simulation) -> Vec<u64> {
    sim.bodies
        .iter()
        .flat_map(|b| b.x.iter().chain(&b.v).map(|c| c.to_bits()))
        .chain([sim.t.to_bits()])
        .collect()
}

fn system() -> (model::nbody::Star, Vec<model::nbody::Body>) {
    let scene = common::shipped_scene("compact-embryos.toml");
    let s = scene;
    (
        model::nbody::Star {
            mass: s.star.mass,
            radius: s.star.radius.unwrap_or(0.005),
        },
        s.bodies().into_iter().take(6).collect(),
    )
}

use model::scene::Scene;

#[test]
fn serialised_resume_is_bit_identical() {
    let (star, bodies) = system();
    for (name, integ) in common::integrators(bodies.len(), 0.35) {
        let mut straight =
            Simulation::new(star.clone(), bodies.clone(), integ.clone(), 1000.0, 0.5);
        common::advance_resolving(&mut straight, 20.0);

        // Stop at a slice boundary part-way (t1 ≈ a third of the run), not at an exact time:
        // only t_end and events stop exactly at a time.
        let mut first = Simulation::new(star.clone(), bodies.clone(), integ, 1000.0, 0.5);
        let mut budget = straight.steps / 3;
        while budget > 0 {
            let before = first.steps;
            match first.advance(20.0, budget) {
                model::nbody::Stop::Event(e) if e.kind == model::nbody::EventKind::Collision => {
                    first.merge(e.bodies[0], e.bodies[1])
                }
                model::nbody::Stop::Event(e) => {
                    first.remove(e.bodies[0]);
                }
                _ => {}
            }
            budget -= (first.steps - before).min(budget);
        }
        assert!(first.t > 1.0 && first.t < 19.0, "{name}: t1 = {}", first.t);
        let text = serde_json::to_string(&first).unwrap();
        drop(first);
        let mut resumed: Simulation = serde_json::from_str(&text).unwrap();
        common::advance_resolving(&mut resumed, 20.0);
        assert_eq!(bits(&straight), bits(&resumed), "{name}: resume differs");
        assert_eq!(straight.steps, resumed.steps, "{name}: step count differs");
        assert_eq!(
            straight.max_energy_error.to_bits(),
            resumed.max_energy_error.to_bits()
        );
    }
}

#[test]
fn slices_do_not_change_the_result() {
    let mut scene = common::shipped_scene("compact-embryos.toml");
    scene.t_end = 30.0;
    for integrator in ["ias15", "whfast", "hybrid", "bs"] {
        scene.nbody.integrator = serde_json::from_str(&format!("\"{integrator}\"")).unwrap();
        let whole = common::run_scene(&scene).result();
        let mut run = Scene::Nbody(scene.clone()).start();
        let mut slices = 0;
        loop {
            let bytes = serde_json::to_vec(&run).unwrap();
            run = serde_json::from_slice(&bytes).unwrap();
            slices += 1;
            if run.advance(37).unwrap().done {
                break;
            }
        }
        assert!(slices > 3, "{integrator}: only {slices} slices");
        assert_eq!(
            serde_json::to_string(&whole).unwrap(),
            serde_json::to_string(&run.result()).unwrap(),
            "{integrator}"
        );
    }
}
