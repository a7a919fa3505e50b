//! Result ingestion: the normalised `bodies` and `events` rows and the small summary that sit
//! beside the byte-exact `systems.result` text, read from the run's typed result.

use model::scene::SceneRun;
use serde_json::{json, Value};

use crate::store::{BodyRow, EventRow};

/// Final bodies (name, mass, radius, x, v, a, e, inc), events (t, kind, bodies) and a summary
/// object (`t` of the stored `result`, the counts) as JSON text. Run kinds without bodies give
/// empty tables.
pub fn tables(run: &SceneRun, result: &Value) -> (Vec<BodyRow>, Vec<EventRow>, String) {
    let (bodies, events) = match run {
        SceneRun::Nbody(r) => {
            let r = r.result();
            let bodies = r
                .bodies
                .iter()
                .map(|b| BodyRow {
                    name: b.name.clone(),
                    mass: Some(b.mass).filter(|x| x.is_finite()),
                    radius: Some(b.radius).filter(|x| x.is_finite()),
                    x: b.x.map(|c| Some(c).filter(|x| x.is_finite())),
                    v: b.v.map(|c| Some(c).filter(|x| x.is_finite())),
                    a: b.a.filter(|x| x.is_finite()),
                    e: b.e.filter(|x| x.is_finite()),
                    inc: b.inc.filter(|x| x.is_finite()),
                })
                .collect();
            let events = r
                .events
                .iter()
                .map(|e| EventRow {
                    t: Some(e.t).filter(|x| x.is_finite()),
                    kind: e.kind.name().into(),
                    bodies: serde_json::to_string(&e.bodies).expect("names serialise"),
                })
                .collect();
            (bodies, events)
        }
        _ => (Vec::new(), Vec::new()),
    };
    let summary = json!({
        "t": result.get("t"),
        "bodies": bodies.len(),
        "events": events.len(),
    })
    .to_string();
    (bodies, events, summary)
}

#[cfg(test)]
mod tests {
    use super::*;
    use model::scene::Scene;

    #[test]
    fn nbody_rows_follow_the_result() {
        let scene = Scene::from_toml_str(
            r#"
kind = "nbody"
t_end = 1.0
[nbody]
integrator = "ias15"
[star]
mass = 1.0
[[body]]
name = "p"
mass = 1e-3
radius = 4e-4
a = 5.2
e = 0.05
inc = 1.3
"#,
        )
        .unwrap();
        let mut run = scene.start();
        while !run.advance(1000).unwrap().done {}
        let (b, e, s) = tables(&run, &run.result());
        assert_eq!(b.len(), 1);
        assert_eq!(b[0].name, "p");
        assert!((b[0].a.unwrap() - 5.2).abs() < 1e-9);
        assert!((b[0].inc.unwrap() - 1.3).abs() < 1e-9);
        assert!(e.is_empty());
        assert_eq!(s, "{\"bodies\":1,\"events\":0,\"t\":1.0}");
    }
}
