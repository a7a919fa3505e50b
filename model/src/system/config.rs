//! What a formation run is given: its configuration, the embryos and the N-body set-up.

use super::*;

/// Default N-body continuation after disc dispersal, yr: none. The thesis' formation model
/// follows a system until the gas disc's mass falls below 1e-6 M_sun and stops there
/// [E17 §5.2]; long-term evolution is a separate study there.
pub const DEFAULT_CONTINUATION: f64 = 0.0;

/// Default hybrid step as a fraction of the shortest current pericentre passage time.
pub const DEFAULT_DT_FRACTION: f64 = 1.0 / 30.0;

/// Hard end of a run without `t_end` whose disc never disperses, yr.
pub const T_MAX: f64 = 1e8;

/// Progress-bar estimate of the disc lifetime before the gas loss rate is known, yr (observed
/// τ_disc ≈ 2.7–3.3 Myr, [E17 ch. 2]).
pub const LIFETIME_GUESS: f64 = 3e6;

/// One embryo's initial state. Angles in rad.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Embryo {
    /// Unique name.
    pub name: String,
    /// Core mass, M⊕.
    pub mass: f64,
    /// Semi-major axis, AU.
    pub a: f64,
    /// Eccentricity.
    pub e: f64,
    /// Inclination, rad.
    pub inc: f64,
    /// Longitude of the ascending node, rad.
    pub node: f64,
    /// Argument of pericentre, rad.
    pub peri: f64,
    /// Mean anomaly, rad.
    pub mean_anomaly: f64,
}

/// N-body settings of a formation run.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct NbodyConfig {
    /// The integrator, built with its step or tolerance.
    pub integrator: Integrator,
    /// Collision outcome model.
    pub collision_model: CollisionModel,
    /// Ejection distance, AU.
    pub r_eject: f64,
    /// How the bodies' detection radii follow from the planets (N14).
    #[serde(default)]
    pub detection_radius: DetectionRadius,
    /// Hybrid step as a fraction of the shortest current pericentre passage time, set at
    /// every formation step (decision N13); None: the integrator's own fixed step.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dt_fraction: Option<f64>,
    /// SPH hand-off policy (None or mode off: the collision model settles every collision).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sph: Option<SphPolicy>,
}

/// Everything one formation run needs (a formation scene, validated).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Config {
    /// End time, yr; None: disc dispersal plus `continuation`.
    pub t_end: Option<f64>,
    /// N-body continuation after disc dispersal when `t_end` is None, yr.
    pub continuation: f64,
    /// Skips on (default). Off, for benchmarks: the disc and planets keep being stepped after
    /// dispersal, a single body stays in the N-body, and every pair gets the narrow-phase
    /// contact search.
    pub skips: bool,
    /// Star radius for N-body accretion, AU.
    pub star_radius: f64,
    /// Disc parameters (star mass included).
    pub disc: DiscParams,
    /// Growth parameters of every planet.
    pub growth: GrowthParams,
    /// Migration parameters.
    pub migration: migration::Params,
    /// Parts switched on.
    pub physics: Physics,
    /// Formation-step control.
    pub steps: StepControl,
    /// N-body settings.
    pub nbody: NbodyConfig,
    /// Initial embryos.
    pub embryos: Vec<Embryo>,
}
