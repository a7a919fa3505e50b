//! Single-planet scene: one embryo grows (and migrates) in a disc (issue 6). The N-body is
//! reduced to the analytic orbit evolution implied by the migration and damping time
//! scales, since one planet needs none.
//!
//! ```toml
//! kind = "planet"
//! t_end = 2.0e7            # yr; the run ends earlier when an evolving disc disperses
//! [star]                   # as in the disc scene
//! mass = 1.0
//! [disc]                   # as in the disc scene
//! mass = 0.05
//! r_cutoff = 50.0
//! beta = 0.9
//! r_in = 0.1
//! alpha = 2e-3
//! dust_to_gas = 0.01
//! wind_sigma_dot = 2.83e-7
//! [planet]
//! a = 5.2                  # AU
//! core_mass = 0.0123       # M_earth
//! [physics]
//! migration = true         # false keeps a fixed
//! disc_evolves = true      # false holds the disc at its initial state
//! [solids]
//! planetesimal_radius = 0.3   # km (thesis: 300 m)
//! ```
//!
//! Optional keys: `[planet]` `e`, `inc` (rad); `[solids]` `planetesimal_density`
//! (g cm⁻³), `ejection` (bool), `fixed_hill_e` (ẽ held fixed, ĩ = ẽ/2); `[envelope]`
//! `f_grain` (Bell & Lin grain factor), `switch_on_mass` (M⊕); `[steps]` `rel_change`,
//! `dt_initial`, `dt_min`, `dt_max` (yr). The `[disc]` keys `planetesimal_radius` and
//! `planetesimal_density` are set from `[solids]` and may not be given here.

use super::disc::{params_with_solids, tables, DiscToml, StarToml};
use super::{check, from_table, Output, OutputData, RunKind, SceneError, SceneKind};
use crate::disc::{Disc, DiscParams};
use crate::migration;
use crate::planet::envelope::Opacity;
use crate::planet::growth::{OrbitTimescales, Params, Planet, M_EARTH_G};
use crate::planet::track::TrackPoint;
use crate::run::{Progress, RunError};
use crate::units::M_SUN_G;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct PlanetToml {
    a: f64,
    core_mass: f64,
    e: Option<f64>,
    inc: Option<f64>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct PhysicsToml {
    migration: bool,
    disc_evolves: bool,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct SolidsToml {
    planetesimal_radius: f64,
    planetesimal_density: Option<f64>,
    ejection: Option<bool>,
    fixed_hill_e: Option<f64>,
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct EnvelopeToml {
    f_grain: Option<f64>,
    switch_on_mass: Option<f64>,
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct StepsToml {
    rel_change: Option<f64>,
    dt_initial: Option<f64>,
    dt_min: Option<f64>,
    dt_max: Option<f64>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneToml {
    kind: Option<String>,
    t_end: f64,
    star: StarToml,
    disc: DiscToml,
    planet: PlanetToml,
    physics: PhysicsToml,
    solids: SolidsToml,
    envelope: Option<EnvelopeToml>,
    steps: Option<StepsToml>,
}

/// A validated single-planet scene.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlanetScene {
    /// End time, yr.
    pub t_end: f64,
    /// Disc parameters (planetesimal radius and density from `[solids]`).
    pub disc: DiscParams,
    /// Initial semi-major axis, AU.
    pub a: f64,
    /// Initial core mass, M⊕.
    pub core_mass: f64,
    /// Initial eccentricity.
    pub e: f64,
    /// Initial inclination, rad.
    pub inc: f64,
    /// Planetesimal radius as written, km.
    pub planetesimal_radius_km: f64,
    /// Migration on (false keeps a, e, i fixed).
    pub migration: bool,
    /// Disc evolution on (false holds it at its initial state).
    pub disc_evolves: bool,
    /// Growth parameters.
    pub growth: Params,
    /// Migration parameters (defaults of `model::migration`).
    pub migration_params: migration::Params,
}

impl SceneKind for PlanetScene {
    const KIND: &'static str = "planet";
    type Run = PlanetRun;

    fn t_end(&self) -> f64 {
        self.t_end
    }

    /// Parses and validates a planet scene from a TOML table. Nothing runs on error.
    fn from_table(table: toml::Table) -> Result<PlanetScene, SceneError> {
        let raw: SceneToml = from_table(table)?;
        if let Some(k) = &raw.kind {
            if k != "planet" {
                return Err(SceneError::invalid("kind", format!("{k:?}"), "\"planet\""));
            }
        }
        check(
            "t_end",
            raw.t_end,
            raw.t_end > 0.0 && raw.t_end <= 1e9,
            "(0, 1e9] yr",
        )?;
        let s = &raw.solids;
        let disc = params_with_solids(
            "planet",
            &raw.star,
            &raw.disc,
            s.planetesimal_radius,
            s.planetesimal_density,
        )?;
        let p = &raw.planet;
        check(
            "planet.a",
            p.a,
            p.a > disc.r_in && p.a < disc.r_out,
            "(disc.r_in, disc.r_out) AU",
        )?;
        check(
            "planet.core_mass",
            p.core_mass,
            p.core_mass >= 1e-4 && p.core_mass <= 1e3,
            "[1e-4, 1e3] M_earth",
        )?;
        let e = p.e.unwrap_or(0.0);
        check("planet.e", e, (0.0..0.9).contains(&e), "[0, 0.9)")?;
        let inc = p.inc.unwrap_or(0.0);
        check("planet.inc", inc, (0.0..1.0).contains(&inc), "[0, 1) rad")?;
        let mut growth = Params::default();
        growth.planetesimal.radius = disc.planetesimal_radius * 100.0;
        growth.planetesimal.density = disc.planetesimal_density;
        growth.ejection = s.ejection.unwrap_or(growth.ejection);
        if let Some(et) = s.fixed_hill_e {
            check("solids.fixed_hill_e", et, et > 0.0 && et <= 1e3, "(0, 1e3]")?;
            growth.fixed_hill_e = Some(et);
        }
        let env = raw.envelope.clone().unwrap_or_default();
        if let Some(f) = env.f_grain {
            check("envelope.f_grain", f, f > 0.0 && f <= 10.0, "(0, 10]")?;
            growth.envelope.opacity = Opacity::BellLin { f_grain: f };
        }
        if let Some(m) = env.switch_on_mass {
            check(
                "envelope.switch_on_mass",
                m,
                m > 0.0 && m <= 10.0,
                "(0, 10] M_earth",
            )?;
            growth.envelope_on_mass = m * M_EARTH_G;
        }
        let st = raw.steps.clone().unwrap_or_default();
        if let Some(r) = st.rel_change {
            check("steps.rel_change", r, r > 0.0 && r <= 0.5, "(0, 0.5]")?;
            growth.rel_change = r;
        }
        growth.dt_initial = st.dt_initial.unwrap_or(growth.dt_initial);
        growth.dt_min = st.dt_min.unwrap_or(growth.dt_min);
        growth.dt_max = st.dt_max.unwrap_or(growth.dt_max);
        check(
            "steps.dt_min",
            growth.dt_min,
            growth.dt_min > 0.0 && growth.dt_min <= growth.dt_initial,
            "(0, steps.dt_initial] yr",
        )?;
        check(
            "steps.dt_initial",
            growth.dt_initial,
            growth.dt_initial <= growth.dt_max,
            "[steps.dt_min, steps.dt_max] yr",
        )?;
        check(
            "steps.dt_max",
            growth.dt_max,
            growth.dt_max > 0.0 && growth.dt_max <= 1e6,
            "(0, 1e6] yr",
        )?;
        Ok(PlanetScene {
            t_end: raw.t_end,
            disc,
            a: p.a,
            core_mass: p.core_mass,
            e,
            inc,
            planetesimal_radius_km: s.planetesimal_radius,
            migration: raw.physics.migration,
            disc_evolves: raw.physics.disc_evolves,
            growth,
            migration_params: migration::Params::default(),
        })
    }

    /// The scene as TOML text; parsing it gives back an equal scene.
    fn to_toml_string(&self) -> String {
        let (star, mut disc) = tables(&self.disc);
        disc.planetesimal_radius = None;
        disc.planetesimal_density = None;
        let g = &self.growth;
        let f_grain = match g.envelope.opacity {
            Opacity::BellLin { f_grain } => Some(f_grain),
            // Not settable from a scene file: from_table only builds BellLin.
            Opacity::GrainGas { .. } | Opacity::Constant { .. } => None,
        };
        let raw = SceneToml {
            kind: Some("planet".into()),
            t_end: self.t_end,
            star,
            disc,
            planet: PlanetToml {
                a: self.a,
                core_mass: self.core_mass,
                e: Some(self.e),
                inc: Some(self.inc),
            },
            physics: PhysicsToml {
                migration: self.migration,
                disc_evolves: self.disc_evolves,
            },
            solids: SolidsToml {
                planetesimal_radius: self.planetesimal_radius_km,
                planetesimal_density: Some(self.disc.planetesimal_density),
                ejection: Some(g.ejection),
                fixed_hill_e: g.fixed_hill_e,
            },
            envelope: Some(EnvelopeToml {
                f_grain,
                switch_on_mass: Some(g.envelope_on_mass / M_EARTH_G),
            }),
            steps: Some(StepsToml {
                rel_change: Some(g.rel_change),
                dt_initial: Some(g.dt_initial),
                dt_min: Some(g.dt_min),
                dt_max: Some(g.dt_max),
            }),
        };
        toml::to_string(&raw).expect("a planet scene always serialises")
    }

    /// Builds the initial run.
    fn start(&self) -> PlanetRun {
        // Parameters and the planet's place in the disc were validated by from_table.
        let disc = Disc::new(self.disc.clone()).expect("PlanetScene disc is validated");
        let planet = Planet::new(
            &self.growth,
            &disc,
            self.core_mass * M_EARTH_G,
            self.a,
            self.e,
            self.inc,
            !self.disc_evolves,
        )
        .expect("planet.a is validated to lie on the disc grid");
        PlanetRun {
            scene: self.clone(),
            track: vec![planet.track_point(None)],
            disc: Box::new(disc),
            planet,
            crossover: None,
            stop: None,
        }
    }
}

/// First time M_env ≥ M_core.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Crossover {
    /// Time, yr.
    pub time: f64,
    /// Core mass then, M⊕.
    pub mass: f64,
}

/// A planet's state at the end of its run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FinalPlanet {
    /// M⊕.
    pub core_mass: f64,
    /// M⊕.
    pub envelope_mass: f64,
    /// AU.
    pub a: f64,
    /// solid | attached | detached.
    pub phase: String,
}

/// The result of a planet run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlanetResult {
    /// Always "planet".
    pub kind: String,
    /// The planet at the end.
    #[serde(rename = "final")]
    pub final_state: FinalPlanet,
    /// First time M_env ≥ M_core, if reached.
    pub crossover: Option<Crossover>,
    /// Time reached, yr.
    pub t: f64,
    /// Why the run stopped: t_end | disc_dispersed (None while running).
    pub stop: Option<String>,
    /// Accepted planet steps.
    pub steps: u64,
    /// Rejected planet steps.
    pub rejected_steps: u64,
    /// Detached steps whose structure could not be solved.
    pub detached_unsolved: u64,
    /// Points in the track.
    pub track_points: usize,
    /// Time of disc dispersal, yr.
    pub disc_lifetime: Option<f64>,
}

/// A resumable single-planet run.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PlanetRun {
    scene: PlanetScene,
    // Boxed: the disc state is large and the run sits in the SceneRun enum.
    disc: Box<Disc>,
    planet: Planet,
    track: Vec<TrackPoint>,
    crossover: Option<Crossover>,
    stop: Option<String>,
}

impl PlanetRun {
    /// The track so far, one point per accepted step (t = 0 first).
    pub fn track(&self) -> &[TrackPoint] {
        &self.track
    }

    /// The planet state.
    pub fn planet(&self) -> &Planet {
        &self.planet
    }

    /// The disc state.
    pub fn disc(&self) -> &Disc {
        &self.disc
    }

    /// Crossover (first M_env ≥ M_core), if reached.
    pub fn crossover(&self) -> Option<Crossover> {
        self.crossover
    }
}

impl RunKind for PlanetRun {
    type Result = PlanetResult;

    /// Advances by at most `max_steps` planet steps; `done` at t_end or when an evolving
    /// disc has dispersed. A planet migrating inward parks at the disc's inner edge (the
    /// disc forces taper to zero there, `nbody::inner_edge`) and keeps growing.
    fn advance(&mut self, max_steps: u64) -> Result<Progress, RunError> {
        let mut steps = 0;
        while self.stop.is_none() && steps < max_steps {
            if self.planet.t >= self.scene.t_end {
                self.stop = Some("t_end".into());
                break;
            }
            if self.scene.disc_evolves && self.disc.dispersed() {
                self.stop = Some("disc_dispersed".into());
                break;
            }
            let (orbit, tau_mig) = if self.scene.migration {
                let local = self.disc.local(self.planet.a).ok_or_else(|| {
                    RunError::Numerical(format!("planet at {} AU left the disc", self.planet.a))
                })?;
                let input = migration::Input {
                    m_planet: self.planet.m_total() / M_SUN_G,
                    m_star: self.scene.disc.m_star,
                    a: self.planet.a,
                    e: self.planet.e,
                    i: self.planet.i,
                    local,
                };
                let ts = migration::timescales(&input, &self.scene.migration_params)
                    .map_err(|e| RunError::Numerical(format!("migration: {e}")))?;
                let o = OrbitTimescales {
                    tau_a: ts.tau_a,
                    tau_e: ts.tau_e,
                    tau_i: ts.tau_i,
                };
                (Some(o), ts.tau_a.is_finite().then_some(ts.tau_a))
            } else {
                (None, None)
            };
            let dt_limit = self.scene.t_end - self.planet.t;
            let before = self.planet.m_core;
            let dt = self
                .planet
                .step(&self.scene.growth, &self.disc, orbit, dt_limit)
                .map_err(|e| RunError::Numerical(e.to_string()))?;
            if self.scene.disc_evolves {
                let forcing = self.planet.forcing(self.scene.disc.m_star);
                let taken = self.disc.advance(dt, &forcing);
                // The disc gives at most what its cells hold: the core keeps what it got.
                let got = taken.solids_accreted[0] * M_SUN_G;
                if got < self.planet.m_core - before {
                    self.planet.m_core = before + got;
                }
            }
            self.track.push(self.planet.track_point(tau_mig));
            if self.crossover.is_none()
                && self.planet.m_env >= self.planet.m_core
                && self.planet.m_env > 0.0
            {
                self.crossover = Some(Crossover {
                    time: self.planet.t,
                    mass: self.planet.m_core / M_EARTH_G,
                });
            }
            steps += 1;
        }
        Ok(Progress {
            t: self.planet.t,
            t_end: self.scene.t_end,
            done: self.stop.is_some(),
        })
    }

    /// Final {core_mass, envelope_mass (M⊕), a (AU), phase}, crossover {time (yr), mass
    /// (M⊕)} or null, plus diagnostics.
    fn result(&self) -> PlanetResult {
        let p = &self.planet;
        PlanetResult {
            kind: "planet".into(),
            final_state: FinalPlanet {
                core_mass: p.m_core / M_EARTH_G,
                envelope_mass: p.m_env / M_EARTH_G,
                a: p.a,
                phase: p.phase.name().into(),
            },
            crossover: self.crossover,
            t: p.t,
            stop: self.stop.clone(),
            steps: p.steps.0,
            rejected_steps: p.steps.1,
            detached_unsolved: p.detached_unsolved,
            track_points: self.track.len(),
            disc_lifetime: self.disc.lifetime(),
        }
    }

    fn outputs(&self) -> Vec<Output<'_>> {
        vec![Output {
            name: "track",
            data: OutputData::PlanetTrack(&self.track),
        }]
    }

    fn summary(r: &PlanetResult, wall_seconds: f64) -> String {
        let f = &r.final_state;
        let crossover = match r.crossover {
            Some(c) => format!(
                "crossover at t = {:.4e} yr, M = {:.3} M_earth",
                c.time, c.mass
            ),
            None => "no crossover".into(),
        };
        format!(
            "t = {} yr, stop: {}\nfinal: core {:.4} M_earth, envelope {:.4} M_earth, a = {:.4} AU, \
             phase {}\n{crossover}\nsteps = {}, wall time = {wall_seconds:.3} s",
            r.t,
            r.stop.as_deref().unwrap_or("null"),
            f.core_mass,
            f.envelope_mass,
            f.a,
            f.phase,
            r.steps
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Scene, SceneRun};

    const EXAMPLE: &str = include_str!("../../../deploy/scenes/planet.toml");

    /// A short, cheap variant: coarse disc grid, 2e5 yr.
    fn short() -> String {
        EXAMPLE.replace("t_end = 2.0e7", "t_end = 2.0e5").replace(
            "wind_sigma_dot = 2.83e-7",
            "wind_sigma_dot = 2.83e-7\nn_cells = 60",
        )
    }

    #[test]
    fn shipped_scene_parses_and_round_trips_exactly() {
        let scene = Scene::from_toml_str(EXAMPLE).unwrap();
        assert_eq!(scene.kind(), "planet");
        assert_eq!(
            Scene::from_toml_str(&scene.to_toml_string()).unwrap(),
            scene
        );
        let Scene::Planet(p) = &scene else {
            panic!("not a planet scene")
        };
        assert_eq!(p.disc.planetesimal_radius, 300.0);
        assert!((p.growth.planetesimal.radius - 3e4).abs() < 1e-9);
        // Without `kind`, the [planet] table names the kind.
        let no_kind = EXAMPLE.replace("kind = \"planet\"\n", "");
        assert_eq!(Scene::from_toml_str(&no_kind).unwrap().kind(), "planet");
    }

    #[test]
    fn bad_input_names_field_value_and_range() {
        let cases = [
            ("a = 5.2 ", "a = 0.05 ", "planet.a"),
            ("core_mass = 0.0123", "core_mass = -1", "planet.core_mass"),
            (
                "planetesimal_radius = 0.3",
                "planetesimal_radius = 0",
                "solids.planetesimal_radius",
            ),
            ("migration = true", "migration = 3", "migration"),
            ("beta = 0.9", "beta = 2.5", "disc.beta"),
        ];
        for (from, to, field) in cases {
            let text = EXAMPLE.replace(from, to);
            assert_ne!(text, EXAMPLE, "{from}");
            let m = Scene::from_toml_str(&text).unwrap_err().to_string();
            assert!(m.contains(field), "{field}: {m}");
        }
        let m = Scene::from_toml_str(&EXAMPLE.replace("[solids]", "[solids]\nradius = 1.0"))
            .unwrap_err()
            .to_string();
        assert!(m.contains("radius"), "{m}");
        let m = Scene::from_toml_str(&EXAMPLE.replace("a = 5.2 ", "a = 0.05 "))
            .unwrap_err()
            .to_string();
        assert!(m.contains("0.05") && m.contains("disc.r_in"), "{m}");
        let m = Scene::from_toml_str(&EXAMPLE.replace(
            "dust_to_gas = 0.01",
            "dust_to_gas = 0.01\nplanetesimal_radius = 300.0",
        ))
        .unwrap_err()
        .to_string();
        assert!(m.contains("disc.planetesimal_radius"), "{m}");
    }

    #[test]
    fn sliced_and_resumed_run_is_bit_identical_to_a_straight_run() {
        let scene = Scene::from_toml_str(&short()).unwrap();
        let mut straight = scene.start();
        while !straight.advance(u64::MAX).unwrap().done {}
        let mut sliced = scene.start();
        let mut k = 0;
        while !sliced.advance(17).unwrap().done {
            let json = serde_json::to_string(&sliced).unwrap();
            sliced = serde_json::from_str(&json).unwrap();
            k += 1;
        }
        assert!(k > 3, "{k} slices");
        let (SceneRun::Planet(a), SceneRun::Planet(b)) = (&straight, &sliced) else {
            panic!("not planet runs")
        };
        assert_eq!(a.result(), b.result());
        assert_eq!(
            serde_json::to_string(a).unwrap(),
            serde_json::to_string(b).unwrap()
        );
        let r = a.result();
        assert_eq!(r.t, 2.0e5);
        // The embryo grew, migrated and took solids out of the disc.
        assert!(r.final_state.core_mass > 0.0123);
        assert_ne!(r.final_state.a, 5.2);
        let s = a.disc().solids_budget();
        assert!(s.accreted_by_planets > 0.0);
        let grown = (a.planet().m_core - 0.0123 * M_EARTH_G) / M_SUN_G;
        assert!(
            (s.accreted_by_planets / grown - 1.0).abs() < 1e-9,
            "disc books {} vs core growth {grown}",
            s.accreted_by_planets
        );
        // Track: t = 0 first, one point per accepted step, times increasing.
        let tr = a.track();
        assert_eq!(tr[0].t, 0.0);
        assert_eq!(tr.len() as u64, a.planet().steps.0 + 1);
        assert!(tr.windows(2).all(|w| w[1].t > w[0].t));
        assert!(tr[1..].iter().all(|p| p.tau_mig.is_some()));
    }

    /// Issue 17 item 1: on the initial disc profile (held fixed: no surface-density rise at
    /// the edge, hence no trap) an inward migrator parks at the inner edge within 1 % and the
    /// run goes on to its end.
    #[test]
    fn an_inward_migrator_parks_at_the_inner_edge_and_the_run_goes_on() {
        let text = short()
            .replace("a = 5.2 ", "a = 0.3 ")
            .replace("core_mass = 0.0123", "core_mass = 5.0")
            .replace("disc_evolves = true", "disc_evolves = false")
            .replace("t_end = 2.0e5", "t_end = 1.0e5");
        let scene = Scene::from_toml_str(&text).unwrap();
        let mut run = scene.start();
        while !run.advance(u64::MAX).unwrap().done {}
        let SceneRun::Planet(p) = &run else {
            panic!("not a planet run")
        };
        let r = p.result();
        assert_eq!(r.stop.as_deref(), Some("t_end"), "{r:?}");
        assert_eq!(r.t, 1.0e5);
        let a_min = p.track().iter().map(|x| x.a).fold(f64::INFINITY, f64::min);
        assert!(a_min >= 0.1, "{a_min}");
        assert!(r.final_state.a <= 0.101, "{r:?}");
    }

    #[test]
    fn fixed_disc_and_no_migration_keep_the_disc_and_the_orbit() {
        let text = short()
            .replace("migration = true", "migration = false")
            .replace("disc_evolves = true", "disc_evolves = false")
            .replace(
                "planetesimal_radius = 0.3",
                "planetesimal_radius = 0.3\nejection = false",
            );
        let Scene::Planet(scene) = Scene::from_toml_str(&text).unwrap() else {
            panic!()
        };
        let mut run = scene.start();
        let disc0 = serde_json::to_string(run.disc()).unwrap();
        while !run.advance(u64::MAX).unwrap().done {}
        assert_eq!(serde_json::to_string(run.disc()).unwrap(), disc0);
        assert_eq!(run.planet().a, 5.2);
        assert!(run.planet().m_core > 0.0123 * M_EARTH_G);
        let f = run.planet().frozen.as_ref().unwrap();
        assert!((f.removed - (run.planet().m_core - 0.0123 * M_EARTH_G)).abs() < 1e-6 * f.removed);
        assert!(run.track().iter().all(|p| p.tau_mig.is_none()));
    }
}
