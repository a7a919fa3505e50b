//! Formation scene: one planetary system formed by the full model (issue 7): the disc, the
//! embryos' growth and migration, and the N-body with collisions, coupled by
//! [`crate::system`].
//!
//! ```toml
//! kind = "formation"
//! t_end = 1.0e5             # yr; absent: disc dispersal + `continuation`
//! continuation = 0.0        # yr of N-body after dispersal when t_end is absent (default 0)
//! skips = true              # false: no skip at all (benchmarks)
//! [star]                    # as in the disc scene
//! mass = 1.0
//! [disc]                    # as in the disc scene
//! mass = 0.05
//! r_cutoff = 50.0
//! beta = 0.9
//! r_in = 0.1
//! alpha = 2e-3
//! dust_to_gas = 0.01
//! wind_sigma_dot = 2.83e-7
//! [solids]
//! planetesimal_radius = 0.3 # km
//! [physics]                 # the population spec's toggles, each default true
//! migration = true          # τ_a
//! damping = true            # τ_e, τ_i
//! solid_accretion = true
//! gas_accretion = true
//! collisions = true         # false: bodies pass through each other
//! [nbody]
//! integrator = "hybrid"     # hybrid | ias15 | bs
//! collision_model = "ls2012" # merge | ls2012 | sl2012 (default ls2012, as populations)
//! [[embryo]]
//! a = 2.0                   # AU
//! [[embryo]]
//! a = 3.1
//! M = 120.0                 # mean anomaly, degrees
//! ```
//!
//! Optional keys: `[solids]` `planetesimal_density` (g cm⁻³); `[nbody]` `dt_fraction`
//! (hybrid: its step as a fraction of the shortest current pericentre passage time, set at
//! every formation step; default 1/30), `dt` (yr; hybrid: a fixed step instead; ias15, bs:
//! the first trial step, default 1/30 of the innermost initial period), `epsilon` (ias15,
//! bs), `r_eject` (AU, 1000, the N-body scenes' default too), `star_radius` (AU, 0.005),
//! `detection_radius` (`"core_density"`, the default: r_c (m_t/m_c)^{1/3} [E17 (4.4)];
//! `"capture"`: the planetesimal capture radius while detached); `[steps]` `dt_min`,
//! `dt_max`, `encounter_dt` (yr), `rel_change`, `encounter_hill`, `f_mig` (largest step as a
//! fraction of |τ_a|, default 1/50); `[[embryo]]` `name` (default `e<k>`), `mass` (M⊕, 0.0123),
//! `e`, `inc`, `Omega`, `omega`, `M` (degrees); `[sph]` the SPH hand-off policy
//! ([`crate::impact::SphPolicy`]: `mode` off | record | resolve, `min_total_mass`, `gamma_min`,
//! `max_envelope_fraction`, `particles`, `duration`, `max_jobs`, ...).

use super::disc::{params_with_solids, tables, DiscToml, StarToml};
use super::{check, from_table, Output, OutputData, RunKind, SceneError, SceneKind};
use crate::collision::CollisionModel;
use crate::impact::{ImpactRequest, Resolution, SphMode, SphPolicy};
use crate::migration;
use crate::nbody::integrator::Setup;
use crate::nbody::simulation::DEFAULT_R_EJECT;
use crate::nbody::IntegratorName;
use crate::planet::growth::Params as GrowthParams;
use crate::run::{Progress, RunError};
use crate::system::steps::StepControl;
use crate::system::{
    Config, DetectionRadius, Embryo, FormationResult, NbodyConfig, Physics, SystemRun,
    DEFAULT_CONTINUATION, DEFAULT_DT_FRACTION,
};
use crate::units::G_AU_MSUN_YR;
use serde::de::{Error as _, IntoDeserializer};
use serde::{Deserialize, Deserializer, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct SolidsToml {
    planetesimal_radius: f64,
    planetesimal_density: Option<f64>,
}

/// The integrators a formation run may use (WHFast has no close-encounter handling).
const INTEGRATORS: &[&str] = &["hybrid", "ias15", "bs"];

/// `nbody.integrator`: one of [`INTEGRATORS`], anything else refused with serde's
/// unknown-variant message (the value, where it stands, and the allowed names).
fn formation_integrator<'de, D: Deserializer<'de>>(
    d: D,
) -> Result<Option<IntegratorName>, D::Error> {
    let name = String::deserialize(d)?;
    if !INTEGRATORS.contains(&name.as_str()) {
        return Err(D::Error::unknown_variant(&name, INTEGRATORS));
    }
    IntegratorName::deserialize(IntoDeserializer::<D::Error>::into_deserializer(name)).map(Some)
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct NbodyToml {
    #[serde(default, deserialize_with = "formation_integrator")]
    integrator: Option<IntegratorName>,
    collision_model: Option<CollisionModel>,
    dt: Option<f64>,
    dt_fraction: Option<f64>,
    epsilon: Option<f64>,
    r_eject: Option<f64>,
    star_radius: Option<f64>,
    detection_radius: Option<DetectionRadius>,
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct StepsToml {
    dt_min: Option<f64>,
    dt_max: Option<f64>,
    rel_change: Option<f64>,
    encounter_hill: Option<f64>,
    encounter_dt: Option<f64>,
    f_mig: Option<f64>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct EmbryoToml {
    name: Option<String>,
    mass: Option<f64>,
    a: f64,
    e: Option<f64>,
    inc: Option<f64>,
    #[serde(rename = "Omega")]
    node: Option<f64>,
    omega: Option<f64>,
    #[serde(rename = "M")]
    mean_anomaly: Option<f64>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneToml {
    kind: Option<String>,
    t_end: Option<f64>,
    continuation: Option<f64>,
    skips: Option<bool>,
    star: StarToml,
    disc: DiscToml,
    solids: SolidsToml,
    physics: Option<Physics>,
    nbody: Option<NbodyToml>,
    steps: Option<StepsToml>,
    sph: Option<SphPolicy>,
    embryo: Vec<EmbryoToml>,
}

/// A validated formation scene: the canonical TOML it came from and the run configuration.
#[derive(Clone, Debug, PartialEq)]
pub struct FormationScene {
    raw: SceneToml,
}

impl FormationScene {
    /// The run configuration, validated (embryos inside the disc, no two at one place).
    pub fn config(&self) -> Result<Config, SceneError> {
        let r = &self.raw;
        if let Some(t_end) = r.t_end {
            check("t_end", t_end, t_end > 0.0 && t_end <= 1e10, "(0, 1e10] yr")?;
        }
        let continuation = r.continuation.expect("canonical");
        check(
            "continuation",
            continuation,
            (0.0..=1e10).contains(&continuation),
            "[0, 1e10] yr",
        )?;
        let disc = disc_params(r)?;
        let mut growth = GrowthParams::default();
        growth.planetesimal.radius = disc.planetesimal_radius * 100.0;
        growth.planetesimal.density = disc.planetesimal_density;
        let n = r.nbody.as_ref().expect("canonical");
        let st = r.steps.as_ref().expect("canonical");
        let steps = StepControl {
            dt_min: st.dt_min.expect("canonical"),
            dt_max: st.dt_max.expect("canonical"),
            rel_change: st.rel_change.expect("canonical"),
            encounter_hill: st.encounter_hill.expect("canonical"),
            encounter_dt: st.encounter_dt.expect("canonical"),
            f_mig: st.f_mig.expect("canonical"),
        };
        check(
            "steps.dt_min",
            steps.dt_min,
            steps.dt_min > 0.0 && steps.dt_min <= steps.dt_max,
            "(0, steps.dt_max] yr",
        )?;
        check(
            "steps.dt_max",
            steps.dt_max,
            steps.dt_max > 0.0 && steps.dt_max <= 1e6,
            "(0, 1e6] yr",
        )?;
        check(
            "steps.rel_change",
            steps.rel_change,
            steps.rel_change > 0.0 && steps.rel_change <= 0.5,
            "(0, 0.5]",
        )?;
        check(
            "steps.encounter_hill",
            steps.encounter_hill,
            steps.encounter_hill >= 0.0 && steps.encounter_hill <= 100.0,
            "[0, 100]",
        )?;
        check(
            "steps.encounter_dt",
            steps.encounter_dt,
            steps.encounter_dt > 0.0,
            "> 0 yr",
        )?;
        check(
            "steps.f_mig",
            steps.f_mig,
            steps.f_mig > 0.0 && steps.f_mig <= 1.0,
            "(0, 1]",
        )?;
        let deg = std::f64::consts::PI / 180.0;
        let mut embryos = Vec::new();
        for (k, e) in r.embryo.iter().enumerate() {
            let f = |name: &str| format!("embryo[{k}].{name}");
            check(
                &f("a"),
                e.a,
                e.a > disc.r_in && e.a < disc.r_out,
                &format!("({}, {}) AU, inside the disc grid", disc.r_in, disc.r_out),
            )?;
            let mass = e.mass.expect("canonical");
            check(
                &f("mass"),
                mass,
                mass > 0.0 && mass <= 1e4,
                "(0, 1e4] M_earth",
            )?;
            let ecc = e.e.expect("canonical");
            check(&f("e"), ecc, (0.0..0.9).contains(&ecc), "[0, 0.9)")?;
            let inc = e.inc.expect("canonical");
            check(
                &f("inc"),
                inc,
                (0.0..=180.0).contains(&inc),
                "[0, 180] degrees",
            )?;
            for (key, v) in [("Omega", e.node), ("omega", e.omega), ("M", e.mean_anomaly)] {
                check(
                    &f(key),
                    v.expect("canonical"),
                    true,
                    "a finite angle in degrees",
                )?;
            }
            let name = e.name.clone().expect("canonical");
            if name.is_empty() || embryos.iter().any(|x: &Embryo| x.name == name) {
                return Err(SceneError::invalid(
                    f("name"),
                    format!("{name:?}"),
                    "a non-empty name no other embryo has",
                ));
            }
            embryos.push(Embryo {
                name,
                mass,
                a: e.a,
                e: ecc,
                inc: inc * deg,
                node: e.node.expect("canonical") * deg,
                peri: e.omega.expect("canonical") * deg,
                mean_anomaly: e.mean_anomaly.expect("canonical") * deg,
            });
        }
        let eps = n.epsilon.expect("canonical");
        check("nbody.epsilon", eps, eps > 0.0 && eps < 1.0, "(0, 1)")?;
        let name = n.integrator.expect("canonical");
        let hybrid = name == IntegratorName::Hybrid;
        let dt_fraction = match (n.dt, n.dt_fraction) {
            (Some(_), Some(f)) => {
                return Err(SceneError::invalid(
                    "nbody.dt_fraction",
                    f.to_string(),
                    "absent when nbody.dt is given (a fixed step)",
                ))
            }
            (None, Some(f)) if !hybrid => {
                return Err(SceneError::invalid(
                    "nbody.dt_fraction",
                    f.to_string(),
                    "absent unless nbody.integrator = \"hybrid\"",
                ))
            }
            (_, f) => f,
        };
        if let Some(f) = dt_fraction {
            check("nbody.dt_fraction", f, f > 0.0 && f <= 1.0, "(0, 1]")?;
        }
        // The first step (the hybrid's is set afresh at every formation step).
        let dt = n.dt.unwrap_or_else(|| {
            dt_fraction.unwrap_or(DEFAULT_DT_FRACTION) * shortest_period(r, disc.m_star)
        });
        check("nbody.dt", dt, dt > 0.0, "> 0 yr")?;
        let r_eject = n.r_eject.expect("canonical");
        check(
            "nbody.r_eject",
            r_eject,
            r_eject > disc.r_in,
            "> disc.r_in AU",
        )?;
        let star_radius = n.star_radius.expect("canonical");
        check(
            "nbody.star_radius",
            star_radius,
            star_radius >= 0.0 && star_radius < disc.r_in,
            "[0, disc.r_in) AU",
        )?;
        let integrator = name.build(&Setup {
            bodies: embryos.len(),
            epsilon: Some(eps),
            dt,
            dt_first: dt,
            hill_factor: None,
        });
        Ok(Config {
            t_end: r.t_end,
            continuation,
            skips: r.skips.expect("canonical"),
            star_radius,
            disc,
            growth,
            migration: migration::Params::default(),
            physics: r.physics.clone().expect("canonical"),
            steps,
            nbody: NbodyConfig {
                integrator,
                collision_model: n.collision_model.expect("canonical"),
                r_eject,
                detection_radius: n.detection_radius.expect("canonical"),
                dt_fraction,
                sph: match &r.sph {
                    Some(p) => {
                        p.validate()?;
                        Some(p.clone()).filter(|p| p.mode != SphMode::Off)
                    }
                    None => None,
                },
            },
            embryos,
        })
    }
}

impl SceneKind for FormationScene {
    const KIND: &'static str = "formation";
    type Run = FormationRun;

    /// Parses and validates a formation scene from a TOML table; nothing runs on error.
    fn from_table(table: toml::Table) -> Result<FormationScene, SceneError> {
        let raw: SceneToml = from_table(table)?;
        let scene = FormationScene {
            raw: canonical(raw)?,
        };
        scene.config()?;
        Ok(scene)
    }

    /// End time, yr: `t_end`, or without it an estimate (a typical disc lifetime plus the
    /// continuation; the run itself ends at the actual dispersal).
    fn t_end(&self) -> f64 {
        self.raw.t_end.unwrap_or(
            crate::system::LIFETIME_GUESS + self.raw.continuation.unwrap_or(DEFAULT_CONTINUATION),
        )
    }

    /// The scene as TOML text (every default written out); parsing it gives an equal scene.
    fn to_toml_string(&self) -> String {
        toml::to_string(&self.raw).expect("a formation scene always serialises")
    }

    /// The initial run.
    fn start(&self) -> FormationRun {
        let config = self.config().expect("validated when parsed");
        FormationRun(SystemRun::new(config).expect("embryos are validated to lie on the disc"))
    }
}

/// The disc parameters, planetesimals from `[solids]` (radius km → m).
fn disc_params(r: &SceneToml) -> Result<crate::disc::DiscParams, SceneError> {
    params_with_solids(
        "formation",
        &r.star,
        &r.disc,
        r.solids.planetesimal_radius,
        r.solids.planetesimal_density,
    )
}

/// Fills every default in, so the stored scene says exactly what runs.
fn canonical(mut r: SceneToml) -> Result<SceneToml, SceneError> {
    if let Some(k) = &r.kind {
        if k != "formation" {
            return Err(SceneError::invalid(
                "kind",
                format!("{k:?}"),
                "\"formation\"",
            ));
        }
    }
    r.kind = Some("formation".into());
    r.continuation.get_or_insert(DEFAULT_CONTINUATION);
    r.skips.get_or_insert(true);
    r.physics.get_or_insert_with(Physics::default);
    if r.embryo.is_empty() {
        return Err(SceneError::Parse(
            "a formation scene needs at least one [[embryo]]".into(),
        ));
    }
    // The disc's own parsing fills its defaults; written back as tables they are explicit.
    let params = disc_params(&r)?;
    let (star, mut disc) = tables(&params);
    disc.planetesimal_radius = None;
    disc.planetesimal_density = None;
    r.star = star;
    r.disc = disc;
    r.solids.planetesimal_density = Some(params.planetesimal_density);
    for (k, e) in r.embryo.iter_mut().enumerate() {
        e.name.get_or_insert_with(|| format!("e{k}"));
        e.mass.get_or_insert(0.0123);
        e.e.get_or_insert(0.0);
        e.inc.get_or_insert(0.0);
        e.node.get_or_insert(0.0);
        e.omega.get_or_insert(0.0);
        e.mean_anomaly.get_or_insert(0.0);
    }
    let period = shortest_period(&r, params.m_star);
    let n = r.nbody.get_or_insert(NbodyToml {
        integrator: None,
        collision_model: None,
        dt: None,
        dt_fraction: None,
        epsilon: None,
        r_eject: None,
        star_radius: None,
        detection_radius: None,
    });
    let integrator = *n.integrator.get_or_insert(IntegratorName::Hybrid);
    n.collision_model.get_or_insert(CollisionModel::default());
    if integrator == IntegratorName::Hybrid {
        // The hybrid follows the system: a fraction of the shortest current pericentre
        // passage time, unless a fixed step is given.
        if n.dt.is_none() {
            n.dt_fraction.get_or_insert(DEFAULT_DT_FRACTION);
        }
    } else if n.dt_fraction.is_none() {
        // The first trial step of the adaptive integrators.
        n.dt.get_or_insert(DEFAULT_DT_FRACTION * period);
    }
    n.epsilon.get_or_insert(integrator.default_epsilon());
    n.r_eject.get_or_insert(DEFAULT_R_EJECT);
    n.star_radius.get_or_insert(0.005);
    n.detection_radius
        .get_or_insert_with(DetectionRadius::default);
    let d = StepControl::default();
    let s = r.steps.get_or_insert_with(StepsToml::default);
    s.dt_min.get_or_insert(d.dt_min);
    s.dt_max.get_or_insert(d.dt_max);
    s.rel_change.get_or_insert(d.rel_change);
    s.encounter_hill.get_or_insert(d.encounter_hill);
    s.encounter_dt.get_or_insert(d.encounter_dt);
    s.f_mig.get_or_insert(d.f_mig);
    Ok(r)
}

/// The shortest initial orbital period of the embryos, yr (1 without a finite one).
fn shortest_period(r: &SceneToml, m_star: f64) -> f64 {
    let a_min = r.embryo.iter().map(|e| e.a).fold(f64::INFINITY, f64::min);
    if a_min > 0.0 && a_min.is_finite() && m_star > 0.0 {
        std::f64::consts::TAU * libm::sqrt(a_min * a_min * a_min / (G_AU_MSUN_YR * m_star))
    } else {
        1.0
    }
}

/// A resumable formation run (the scene layer's wrapper of [`SystemRun`]).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct FormationRun(pub SystemRun);

impl FormationRun {
    /// The planets' tracks and disc snapshots.
    pub fn tracks(&self) -> &crate::system::tracks::Tracks {
        self.0.tracks()
    }
}

impl RunKind for FormationRun {
    type Result = FormationResult;

    /// Advances by at most `max_steps` units of work.
    fn advance(&mut self, max_steps: u64) -> Result<Progress, RunError> {
        self.0.advance(max_steps)
    }

    fn result(&self) -> FormationResult {
        self.0.result()
    }

    fn outputs(&self) -> Vec<Output<'_>> {
        vec![Output {
            name: "tracks",
            data: OutputData::FormationTracks(self.0.tracks()),
        }]
    }

    fn summary(r: &FormationResult, wall_seconds: f64) -> String {
        r.summary(wall_seconds)
    }

    fn pending_impact(&self) -> Option<&ImpactRequest> {
        self.0.pending_impact()
    }

    fn impact_requests(&self) -> &[ImpactRequest] {
        self.0.impact_requests()
    }

    fn resolve_impact(&mut self, resolution: Resolution) -> Result<(), RunError> {
        self.0.resolve_impact(resolution)
    }
}
