//! The `kind = "nbody"` scene: a star and bodies under gravity and optional disc forces,
//! with events resolved by perfect merging (collisions) or removal (ejection, star).
//!
//! Units: AU, M_sun, Gaussian year (G = 4π²); velocities AU/yr; angles in degrees.

use super::{from_table, RunKind, SceneError, SceneKind};
use crate::collision::CollisionModel;
use crate::nbody::elements::{self, Elements};
use crate::nbody::integrator::Setup;
use crate::nbody::run::NbodyResult;
use crate::nbody::simulation::{Simulation, DEFAULT_R_EJECT};
use crate::nbody::{Body, Damping, Envelope, IntegratorName, ModelOnly, NbodyRun, Star};
use crate::run::{Progress, RunError};
use crate::units::G_AU_MSUN_YR;
use crate::vec3;
use serde::{Deserialize, Serialize};

/// Default star radius, AU (the thesis' figures put star-accreted planets at 5e-3 AU).
pub const DEFAULT_STAR_RADIUS: f64 = 0.005;
/// Default number of energy-error samples over the run.
pub const DEFAULT_ENERGY_SAMPLES: u64 = 1000;
/// Default WHFast/hybrid step as a fraction of the shortest initial orbital period.
pub const DEFAULT_STEPS_PER_ORBIT: f64 = 30.0;

/// The `[nbody]` table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NbodySettings {
    /// Integrator (default ias15).
    #[serde(default = "default_integrator")]
    pub integrator: IntegratorName,
    /// IAS15 / Bulirsch–Stoer accuracy parameter (also the hybrid's IAS15); dimensionless.
    /// Defaults: 1e-9 (IAS15), 1e-14 (BS, a relative error per step in x and v).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub epsilon: Option<f64>,
    /// WHFast / hybrid step, yr; default 1/30 of the shortest initial orbital period.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dt: Option<f64>,
    /// Ejection distance, AU (default 1000).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub r_eject: Option<f64>,
    /// Hybrid switching radius in Hill radii (default 3).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hill_factor: Option<f64>,
    /// Number of energy-error samples over the run (default 1000).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub energy_samples: Option<u64>,
    /// Collision outcome model: "merge" (default here, D15), "ls2012" or "sl2012"
    /// (`model::collision`; formation scenes and populations default to ls2012, N15).
    #[serde(default = "merge")]
    pub collision_model: CollisionModel,
}

fn merge() -> CollisionModel {
    CollisionModel::Merge
}

fn default_integrator() -> IntegratorName {
    IntegratorName::Ias15
}

impl Default for NbodySettings {
    fn default() -> Self {
        NbodySettings {
            integrator: IntegratorName::Ias15,
            epsilon: None,
            dt: None,
            r_eject: None,
            hill_factor: None,
            energy_samples: None,
            collision_model: merge(),
        }
    }
}

/// The `[star]` table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StarSpec {
    /// M_sun.
    pub mass: f64,
    /// AU (default 0.005; 0 makes a point mass).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
}

/// One `[[body]]`: either `x` and `v`, or orbital elements (a required; the others
/// default to 0).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodySpec {
    pub name: String,
    /// M_sun.
    pub mass: f64,
    /// Collision radius, AU.
    pub radius: f64,
    /// Heliocentric position, AU.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub x: Option<[f64; 3]>,
    /// Heliocentric velocity, AU/yr.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub v: Option<[f64; 3]>,
    /// Semi-major axis, AU (negative for hyperbolic orbits).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub a: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub e: Option<f64>,
    /// Inclination, degrees.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inc: Option<f64>,
    /// Longitude of the ascending node, degrees.
    #[serde(rename = "Omega", default, skip_serializing_if = "Option::is_none")]
    pub node: Option<f64>,
    /// Argument of pericentre, degrees.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub omega: Option<f64>,
    /// Mean anomaly, degrees.
    #[serde(rename = "M", default, skip_serializing_if = "Option::is_none")]
    pub mean_anomaly: Option<f64>,
    /// Disc-force time scales, yr.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tau_a: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tau_e: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tau_i: Option<f64>,
    /// Envelope mass, M_sun, part of `mass`; it only selects and feeds the collision model.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub envelope_mass: Option<f64>,
    /// Envelope binding energy [E17 (4.5)], M_sun AU² yr⁻²; its magnitude is used. Absent: the
    /// collision model's one-shell estimate.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub envelope_binding_energy: Option<f64>,
}

/// A validated N-body scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NbodyScene {
    /// Always "nbody" once parsed.
    #[serde(default = "kind_nbody")]
    pub kind: String,
    /// End time, yr.
    pub t_end: f64,
    #[serde(default)]
    pub nbody: NbodySettings,
    pub star: StarSpec,
    #[serde(default)]
    pub body: Vec<BodySpec>,
}

fn kind_nbody() -> String {
    "nbody".to_string()
}

fn finite(field: &str, v: f64) -> Result<f64, SceneError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(SceneError::invalid(field, v, "a finite number"))
    }
}

fn positive(field: &str, v: f64) -> Result<f64, SceneError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(SceneError::invalid(field, v, "> 0 and finite"))
    }
}

fn non_negative(field: &str, v: f64) -> Result<f64, SceneError> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(SceneError::invalid(field, v, ">= 0 and finite"))
    }
}

impl NbodyScene {
    fn validate(&self) -> Result<(), SceneError> {
        positive("t_end", self.t_end)?;
        let s = &self.nbody;
        if let Some(eps) = s.epsilon {
            if !(eps.is_finite() && (0.0..1.0).contains(&eps)) {
                return Err(SceneError::invalid(
                    "nbody.epsilon",
                    eps,
                    "0 <= epsilon < 1",
                ));
            }
        }
        if let Some(dt) = s.dt {
            positive("nbody.dt", dt)?;
        }
        if let Some(r) = s.r_eject {
            positive("nbody.r_eject", r)?;
        }
        if let Some(h) = s.hill_factor {
            positive("nbody.hill_factor", h)?;
        }
        if let Some(n) = s.energy_samples {
            if n == 0 {
                return Err(SceneError::invalid("nbody.energy_samples", n, ">= 1"));
            }
        }
        positive("star.mass", self.star.mass)?;
        let star_radius = non_negative(
            "star.radius",
            self.star.radius.unwrap_or(DEFAULT_STAR_RADIUS),
        )?;
        let mut names = std::collections::BTreeSet::new();
        for (k, b) in self.body.iter().enumerate() {
            let f = |name: &str| format!("body[{k}].{name}");
            if b.name.is_empty() {
                return Err(SceneError::invalid(
                    f("name"),
                    "\"\"",
                    "a non-empty, unique name",
                ));
            }
            if !names.insert(b.name.as_str()) {
                return Err(SceneError::invalid(
                    f("name"),
                    format!("{:?}", b.name),
                    "a name not used by another body",
                ));
            }
            non_negative(&f("mass"), b.mass)?;
            non_negative(&f("radius"), b.radius)?;
            let has_elements = b.a.is_some()
                || b.e.is_some()
                || b.inc.is_some()
                || b.node.is_some()
                || b.omega.is_some()
                || b.mean_anomaly.is_some();
            match (b.x, b.v, has_elements) {
                (Some(x), Some(v), false) => {
                    for c in 0..3 {
                        finite(&f(&format!("x[{c}]")), x[c])?;
                        finite(&f(&format!("v[{c}]")), v[c])?;
                    }
                    let r = vec3::norm(x);
                    if r <= star_radius || r == 0.0 {
                        return Err(SceneError::invalid(
                            f("x"),
                            format!("{x:?} (r = {r})"),
                            format!("r > star radius {star_radius} AU"),
                        ));
                    }
                }
                (None, None, true) => {
                    let a = finite(
                        &f("a"),
                        b.a.ok_or_else(|| {
                            SceneError::Parse(format!(
                                "missing field `{}` (orbital elements need a)",
                                f("a")
                            ))
                        })?,
                    )?;
                    let e = non_negative(&f("e"), b.e.unwrap_or(0.0))?;
                    if e == 1.0 {
                        return Err(SceneError::invalid(
                            f("e"),
                            e,
                            "e != 1 (a parabola has no finite a; use x and v)",
                        ));
                    }
                    if e < 1.0 && a <= 0.0 {
                        return Err(SceneError::invalid(f("a"), a, "> 0 for e < 1"));
                    }
                    if e > 1.0 && a >= 0.0 {
                        return Err(SceneError::invalid(f("a"), a, "< 0 for e > 1 (hyperbolic)"));
                    }
                    let inc = finite(&f("inc"), b.inc.unwrap_or(0.0))?;
                    if !(0.0..=180.0).contains(&inc) {
                        return Err(SceneError::invalid(
                            f("inc"),
                            inc,
                            "0 <= inc <= 180 degrees",
                        ));
                    }
                    finite(&f("Omega"), b.node.unwrap_or(0.0))?;
                    finite(&f("omega"), b.omega.unwrap_or(0.0))?;
                    finite(&f("M"), b.mean_anomaly.unwrap_or(0.0))?;
                    let q = a * (1.0 - e);
                    if q <= star_radius {
                        // Allowed: the body may start outside and fall in; only the start
                        // position must be outside the star.
                        let (x, _) = self.body_state(b);
                        if vec3::norm(x) <= star_radius {
                            return Err(SceneError::invalid(
                                f("M"),
                                b.mean_anomaly.unwrap_or(0.0),
                                format!("a start outside the star radius {star_radius} AU"),
                            ));
                        }
                    }
                }
                (Some(_), None, false) => {
                    return Err(SceneError::Parse(format!(
                        "missing field `{}` (x needs v)",
                        f("v")
                    )))
                }
                (None, Some(_), false) => {
                    return Err(SceneError::Parse(format!(
                        "missing field `{}` (v needs x)",
                        f("x")
                    )))
                }
                (None, None, false) => {
                    return Err(SceneError::Parse(format!(
                        "missing field `{}`: give x and v, or orbital elements",
                        f("x")
                    )))
                }
                (_, _, true) => {
                    return Err(SceneError::invalid(
                        f("x"),
                        "given with orbital elements",
                        "either x and v, or orbital elements, not both",
                    ))
                }
            }
            if let Some(t) = b.tau_a {
                if !t.is_finite() || t == 0.0 {
                    return Err(SceneError::invalid(
                        f("tau_a"),
                        t,
                        "finite and non-zero (> 0 inward, < 0 outward)",
                    ));
                }
            }
            if let Some(t) = b.tau_e {
                positive(&f("tau_e"), t)?;
            }
            if let Some(t) = b.tau_i {
                positive(&f("tau_i"), t)?;
            }
            if let Some(m) = b.envelope_mass {
                if !(m.is_finite() && m >= 0.0 && m < b.mass) {
                    return Err(SceneError::invalid(
                        f("envelope_mass"),
                        m,
                        format!("0 <= envelope_mass < mass = {}", b.mass),
                    ));
                }
            }
            if let Some(e) = b.envelope_binding_energy {
                if b.envelope_mass.is_none() {
                    return Err(SceneError::invalid(
                        f("envelope_binding_energy"),
                        e,
                        "only together with envelope_mass",
                    ));
                }
                finite(&f("envelope_binding_energy"), e)?;
            }
        }
        Ok(())
    }

    fn star(&self) -> Star {
        Star {
            mass: self.star.mass,
            radius: self.star.radius.unwrap_or(DEFAULT_STAR_RADIUS),
        }
    }

    fn body_state(&self, b: &BodySpec) -> ([f64; 3], [f64; 3]) {
        if let (Some(x), Some(v)) = (b.x, b.v) {
            return (x, v);
        }
        let deg = std::f64::consts::PI / 180.0;
        let el = Elements {
            a: b.a.unwrap_or(1.0),
            e: b.e.unwrap_or(0.0),
            inc: b.inc.unwrap_or(0.0) * deg,
            omega_node: b.node.unwrap_or(0.0) * deg,
            omega_peri: b.omega.unwrap_or(0.0) * deg,
            mean_anomaly: b.mean_anomaly.unwrap_or(0.0) * deg,
        };
        elements::to_cartesian(G_AU_MSUN_YR * (self.star.mass + b.mass), &el)
    }

    /// The initial bodies.
    pub fn bodies(&self) -> Vec<Body> {
        self.body
            .iter()
            .map(|b| {
                let (x, v) = self.body_state(b);
                Body {
                    name: b.name.clone(),
                    mass: b.mass,
                    radius: b.radius,
                    x,
                    v,
                    damping: Damping {
                        tau_a: b.tau_a,
                        tau_e: b.tau_e,
                        tau_i: b.tau_i,
                        inner_edge: None,
                    },
                }
            })
            .collect()
    }

    /// Shortest initial orbital period among bound bodies, yr (None if none is bound).
    fn shortest_period(&self, bodies: &[Body]) -> Option<f64> {
        bodies
            .iter()
            .filter_map(|b| {
                let mu = G_AU_MSUN_YR * (self.star.mass + b.mass);
                let inv_a = 2.0 / vec3::norm(b.x) - vec3::norm2(b.v) / mu;
                (inv_a > 0.0).then(|| {
                    2.0 * std::f64::consts::PI * libm::sqrt(1.0 / (inv_a * inv_a * inv_a) / mu)
                })
            })
            .reduce(f64::min)
    }
}

impl SceneKind for NbodyScene {
    const KIND: &'static str = "nbody";
    type Run = NbodyRun;

    fn t_end(&self) -> f64 {
        self.t_end
    }

    /// Parse and validate from a TOML table.
    fn from_table(table: toml::Table) -> Result<Self, SceneError> {
        let scene: NbodyScene = from_table(table)?;
        scene.validate()?;
        Ok(scene)
    }

    /// The scene as TOML text (exact floats).
    fn to_toml_string(&self) -> String {
        toml::to_string(self).expect("an N-body scene always serialises to TOML")
    }

    /// The initial run state.
    fn start(&self) -> NbodyRun {
        let bodies = self.bodies();
        let s = &self.nbody;
        let period = self.shortest_period(&bodies).unwrap_or(self.t_end);
        let dt = s.dt.unwrap_or(period / DEFAULT_STEPS_PER_ORBIT);
        let integrator = s.integrator.build(&Setup {
            bodies: bodies.len(),
            epsilon: s.epsilon,
            dt,
            dt_first: period / 100.0,
            hill_factor: s.hill_factor,
        });
        let samples = s.energy_samples.unwrap_or(DEFAULT_ENERGY_SAMPLES);
        let sim = Simulation::new(
            self.star(),
            bodies,
            integrator,
            s.r_eject.unwrap_or(DEFAULT_R_EJECT),
            self.t_end / samples as f64,
        );
        let envelopes = self
            .body
            .iter()
            .filter_map(|b| {
                let mass = b.envelope_mass.filter(|&m| m > 0.0)?;
                Some((
                    b.name.clone(),
                    Envelope {
                        mass,
                        binding_energy: b.envelope_binding_energy,
                    },
                ))
            })
            .collect();
        NbodyRun {
            t_end: self.t_end,
            sim,
            events: Vec::new(),
            collision_model: s.collision_model,
            envelopes,
            collide_seconds: 0.0,
            hook: ModelOnly {},
        }
    }
}

impl RunKind for NbodyRun {
    type Result = NbodyResult;

    fn advance(&mut self, max_steps: u64) -> Result<Progress, RunError> {
        NbodyRun::advance(self, max_steps)
    }

    fn result(&self) -> NbodyResult {
        NbodyRun::result(self)
    }

    fn summary(r: &NbodyResult, wall_seconds: f64) -> String {
        let opt = |x: Option<f64>| x.unwrap_or(f64::NAN);
        let mut out = format!(
            "t = {} yr (Gaussian years, G = 4π² AU³ M_sun⁻¹ yr⁻²)\nsteps = {}\n\
             energy error |ΔE/E0| = {:.3e} (max sampled {:.3e})\nwall time = {wall_seconds:.3} s\n",
            r.t,
            r.steps,
            opt(r.energy_error),
            opt(r.max_energy_error)
        );
        out += &format!(
            "{:<12} {:>14} {:>14} {:>12} {:>10}",
            "body", "mass [M_sun]", "a [AU]", "e", "inc [deg]"
        );
        for b in &r.bodies {
            out += &format!(
                "\n{:<12} {:>14.6e} {:>14.8} {:>12.6e} {:>10.5}",
                b.name,
                b.mass,
                opt(b.a),
                opt(b.e),
                opt(b.inc)
            );
        }
        for e in &r.events {
            out += &format!("\nevent at t = {} yr: {:?} {:?}", e.t, e.kind, e.bodies);
            if let Some(regime) = e.regime {
                out += &format!(
                    " {regime:?}, remnant masses {:?} M_sun, debris {:?} M_sun",
                    e.remnant_masses.as_deref().unwrap_or(&[]),
                    e.debris_mass.unwrap_or(0.0)
                );
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use crate::scene::{Scene, SceneError};

    const GOOD: &str = r#"
kind = "nbody"
t_end = 10.0
[nbody]
integrator = "whfast"
dt = 0.01
[star]
mass = 1.0
[[body]]
name = "a"
mass = 1e-6
radius = 1e-5
a = 1.0
e = 0.1
inc = 2.0
[[body]]
name = "b"
mass = 1e-6
radius = 1e-5
x = [2.0, 0.0, 0.0]
v = [0.0, 4.4, 0.0]
tau_a = -1e5
"#;

    fn err(text: &str) -> String {
        Scene::from_toml_str(text)
            .expect_err("must be refused")
            .to_string()
    }

    #[test]
    fn good_scene_round_trips_through_toml() {
        let s = Scene::from_toml_str(GOOD).unwrap();
        let again = Scene::from_toml_str(&s.to_toml_string()).unwrap();
        assert_eq!(s, again);
        assert_eq!(s.kind(), "nbody");
    }

    #[test]
    fn kind_may_be_omitted_when_bodies_make_it_clear() {
        let s = Scene::from_toml_str(&GOOD.replace("kind = \"nbody\"\n", "")).unwrap();
        assert_eq!(s.kind(), "nbody");
    }

    #[test]
    fn bad_input_names_the_field() {
        let cases = [
            (
                GOOD.replace("t_end = 10.0", "t_end = 10.0\ncolour = 3"),
                "colour",
            ),
            (GOOD.replace("t_end = 10.0\n", ""), "t_end"),
            (
                GOOD.replace(
                    "mass = 1e-6\nradius = 1e-5\na = 1.0",
                    "mass = -1e-6\nradius = 1e-5\na = 1.0",
                ),
                "body[0].mass",
            ),
            (GOOD.replace("e = 0.1", "e = -0.1"), "body[0].e"),
            (GOOD.replace("e = 0.1", "e = nan"), "body[0].e"),
            (
                GOOD.replace("x = [2.0, 0.0, 0.0]", "x = [inf, 0.0, 0.0]"),
                "body[1].x[0]",
            ),
            (GOOD.replace("tau_a = -1e5", "tau_a = 0.0"), "body[1].tau_a"),
            (
                GOOD.replace("tau_a = -1e5", "tau_e = -3.0"),
                "body[1].tau_e",
            ),
            (
                GOOD.replace("integrator = \"whfast\"", "integrator = \"leapfrog\""),
                "leapfrog",
            ),
            (GOOD.replace("dt = 0.01", "dt = 0.0"), "nbody.dt"),
            (GOOD.replace("mass = 1.0", "mass = 0.0"), "star.mass"),
            (GOOD.replace("name = \"b\"", "name = \"a\""), "body[1].name"),
            (GOOD.replace("v = [0.0, 4.4, 0.0]\n", ""), "body[1].v"),
            (
                GOOD.replace("a = 1.0\ne = 0.1", "a = -1.0\ne = 0.1"),
                "body[0].a",
            ),
            (GOOD.replace("inc = 2.0", "inc = 200.0"), "body[0].inc"),
            (
                GOOD.replace("kind = \"nbody\"", "kind = \"galaxy\""),
                "kind",
            ),
            (
                GOOD.replace(
                    "mass = 1e-6\nradius = 1e-5\nx",
                    "mass = \"heavy\"\nradius = 1e-5\nx",
                ),
                "mass",
            ),
        ];
        for (text, field) in cases {
            let msg = err(&text);
            assert!(msg.contains(field), "message {msg:?} does not name {field}");
        }
    }

    #[test]
    fn out_of_range_error_states_value_and_range() {
        let msg = err(&GOOD.replace("e = 0.1", "e = -0.1"));
        assert!(msg.contains("-0.1") && msg.contains(">= 0"), "{msg}");
        assert!(matches!(
            Scene::from_toml_str(&GOOD.replace("e = 0.1", "e = -0.1")),
            Err(SceneError::Invalid { .. })
        ));
    }
}
