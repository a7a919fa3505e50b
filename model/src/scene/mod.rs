//! Scenes: one system's configuration (which physics is on, its parameters, its initial
//! state), read from TOML, and the resumable run that a local `scene run` and a worker's
//! job both drive through the same code.
//!
//! A scene's `kind` key names its kind; it may be omitted where the tables present make the
//! kind unambiguous. Times in yr (Gaussian year, G = 4π² in AU, M_sun, yr).

pub mod disc;
pub mod drive;
pub mod formation;
pub mod nbody;
pub mod planet;
pub mod sph;
#[cfg(feature = "toy-scene")]
pub mod toy;

use crate::impact::sph_run::{ImpactStage, SphScene};
use crate::impact::{ImpactRequest, Resolution};
use crate::run::{Progress, RunError};
use crate::validation::Invalid;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// A scene that failed validation: what is wrong, where.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SceneError {
    /// Not valid TOML, an unknown or missing field, or a value of the wrong type.
    #[error("scene: {0}")]
    Parse(String),
    /// A value outside its allowed range.
    #[error("scene: {0}")]
    Invalid(#[from] Invalid),
}

impl SceneError {
    /// An out-of-range value of `field`.
    pub fn invalid(
        field: impl Into<String>,
        value: impl std::fmt::Display,
        allowed: impl Into<String>,
    ) -> Self {
        SceneError::Invalid(Invalid::new(field, value, allowed))
    }
}

/// What every scene kind provides. A new kind is one module that implements this trait and
/// [`RunKind`] for its run, plus one line in the [`scene_kinds!`] list below.
pub trait SceneKind: Clone + PartialEq + std::fmt::Debug {
    /// The value of the scene's `kind` key.
    const KIND: &'static str;
    /// The kind's resumable run.
    type Run: RunKind;
    /// Parse and validate from a TOML table; errors name the field, value and allowed range.
    fn from_table(table: toml::Table) -> Result<Self, SceneError>;
    /// The scene as TOML; parsing it gives back an equal scene, every float exact.
    fn to_toml_string(&self) -> String;
    /// Simulated end time, yr.
    fn t_end(&self) -> f64;
    /// The initial state of a run.
    fn start(&self) -> Self::Run;
}

/// What every scene kind's run provides: advancing in slices, its result, its files and its
/// summary, and (formation runs only) the SPH impacts it parks on.
pub trait RunKind: Sized {
    /// The deterministic result (no wall-clock fields, no output paths). It is stored as
    /// `serde_json::to_value` of it, so keys come out sorted.
    type Result: Serialize + serde::de::DeserializeOwned;
    /// Advance by at most `max_steps` steps; a slice never reshapes a step.
    fn advance(&mut self, max_steps: u64) -> Result<Progress, RunError>;
    /// The result so far.
    fn result(&self) -> Self::Result;
    /// The files the run produces beside its result (written by the jobs layer).
    fn outputs(&self) -> Vec<Output<'_>> {
        Vec::new()
    }
    /// A few human-readable lines on `result` (the text `scene run` prints without `--json`);
    /// `wall_seconds` is the run's wall time, s.
    fn summary(result: &Self::Result, wall_seconds: f64) -> String;
    /// The collision the run is parked on until its SPH outcome arrives.
    fn pending_impact(&self) -> Option<&ImpactRequest> {
        None
    }
    /// Every SPH request the run has made so far (record and resolve mode).
    fn impact_requests(&self) -> &[ImpactRequest] {
        &[]
    }
    /// Settles the parked collision (see [`RunKind::pending_impact`]).
    fn resolve_impact(&mut self, _resolution: Resolution) -> Result<(), RunError> {
        Err(RunError::Numerical(
            "only a formation run parks on an SPH impact".into(),
        ))
    }
}

/// One file a finished run produces: its name (`STEM.NAME.h5`) and the plain data in it.
#[derive(Debug)]
pub struct Output<'a> {
    /// What the file holds: "profiles", "track", "tracks", "snapshot".
    pub name: &'static str,
    /// The data to write.
    pub data: OutputData<'a>,
}

/// The data of an output file, by layout (the jobs layer has one writer for each).
#[derive(Debug)]
pub enum OutputData<'a> {
    /// Σ_g, Σ_s and T_mid profiles at each output time.
    DiscProfiles(&'a [crate::disc::Profile]),
    /// One planet's track.
    PlanetTrack(&'a [crate::planet::track::TrackPoint]),
    /// Every planet's track and the disc snapshots of a formation run.
    FormationTracks(&'a crate::system::tracks::Tracks),
    /// The final state of an SPH impact, with its remnant analysis (SWIFT layout).
    SphSnapshot(&'a ImpactStage),
}

/// Writes the [`Scene`] and [`SceneRun`] enums and their dispatch, once, from the list of
/// kinds: each `Variant(Type)` names a type implementing [`SceneKind`]. The serialised run's
/// `kind` tag is the variant name in lower case, which a test checks against `KIND`.
macro_rules! scene_kinds {
    ($($(#[doc = $doc:expr])* $(#[cfg($cfg:meta)])? $variant:ident($scene:ty),)+) => {
        /// Any scene kind.
        #[derive(Debug, Clone, PartialEq)]
        // Parsed once per run: the size difference between variants costs nothing.
        #[allow(clippy::large_enum_variant)]
        pub enum Scene {
            $($(#[doc = $doc])* $(#[cfg($cfg)])? $variant($scene),)+
        }

        /// The whole resumable state of a scene's run. Serialising it (e.g. with serde_json,
        /// whose `float_roundtrip` keeps every bit) and resuming continues bit-identically.
        #[derive(Debug, Clone, Serialize, Deserialize)]
        #[serde(tag = "kind", rename_all = "lowercase")]
        // One run per process or job, long-lived: the size difference costs nothing.
        #[allow(clippy::large_enum_variant)]
        pub enum SceneRun {
            $($(#[doc = $doc])* $(#[cfg($cfg)])? $variant(<$scene as SceneKind>::Run),)+
        }

        /// Every registered kind, as written in the `kind` key.
        pub const KINDS: &[&str] = &[$($(#[cfg($cfg)])? <$scene as SceneKind>::KIND,)+];

        impl Scene {
            fn parse_kind(kind: &str, table: toml::Table) -> Option<Result<Scene, SceneError>> {
                $($(#[cfg($cfg)])? if kind == <$scene as SceneKind>::KIND {
                    return Some(<$scene as SceneKind>::from_table(table).map(Scene::$variant));
                })+
                None
            }

            /// The scene as TOML; [`Scene::from_toml_str`] of it gives back an equal scene,
            /// with every float exact.
            pub fn to_toml_string(&self) -> String {
                match self { $($(#[cfg($cfg)])? Scene::$variant(s) => s.to_toml_string(),)+ }
            }

            /// The scene's kind, as written in its `kind` key.
            pub fn kind(&self) -> &'static str {
                match self { $($(#[cfg($cfg)])? Scene::$variant(_) => <$scene as SceneKind>::KIND,)+ }
            }

            /// Simulated end time, yr.
            pub fn t_end(&self) -> f64 {
                match self { $($(#[cfg($cfg)])? Scene::$variant(s) => s.t_end(),)+ }
            }

            /// Build the initial state of a run.
            pub fn start(&self) -> SceneRun {
                match self { $($(#[cfg($cfg)])? Scene::$variant(s) => SceneRun::$variant(s.start()),)+ }
            }
        }

        impl SceneRun {
            /// The run's kind, as written in its scene's `kind` key.
            pub fn kind(&self) -> &'static str {
                match self { $($(#[cfg($cfg)])? SceneRun::$variant(_) => <$scene as SceneKind>::KIND,)+ }
            }

            /// Advance by at most `max_steps` steps; a slice never reshapes a step, so where a
            /// run is cut into slices does not change its result.
            pub fn advance(&mut self, max_steps: u64) -> Result<Progress, RunError> {
                match self { $($(#[cfg($cfg)])? SceneRun::$variant(r) => r.advance(max_steps),)+ }
            }

            /// The deterministic result object (the kind's [`RunKind::Result`] as JSON, keys
            /// sorted): no wall-clock fields and no output paths.
            pub fn result(&self) -> serde_json::Value {
                match self {
                    $($(#[cfg($cfg)])? SceneRun::$variant(r) => serde_json::to_value(r.result())
                        .expect("a run's result always serialises"),)+
                }
            }

            /// The files the run produces beside its result.
            pub fn outputs(&self) -> Vec<Output<'_>> {
                match self { $($(#[cfg($cfg)])? SceneRun::$variant(r) => r.outputs(),)+ }
            }

            /// A few human-readable lines on the result; `wall_seconds` in s.
            pub fn summary(&self, wall_seconds: f64) -> String {
                match self {
                    $($(#[cfg($cfg)])? SceneRun::$variant(r) =>
                        <<$scene as SceneKind>::Run as RunKind>::summary(&r.result(), wall_seconds),)+
                }
            }

            /// The collision a formation run is parked on until its SPH outcome arrives.
            pub fn pending_impact(&self) -> Option<&ImpactRequest> {
                match self { $($(#[cfg($cfg)])? SceneRun::$variant(r) => r.pending_impact(),)+ }
            }

            /// Every SPH request the run has made so far (record and resolve mode).
            pub fn impact_requests(&self) -> &[ImpactRequest] {
                match self { $($(#[cfg($cfg)])? SceneRun::$variant(r) => r.impact_requests(),)+ }
            }

            /// Settles the parked collision (see [`SceneRun::pending_impact`]).
            pub fn resolve_impact(&mut self, resolution: Resolution) -> Result<(), RunError> {
                match self { $($(#[cfg($cfg)])? SceneRun::$variant(r) => r.resolve_impact(resolution),)+ }
            }
        }

        #[cfg(test)]
        #[test]
        fn serialised_run_tags_are_the_kind_names() {
            $($(#[cfg($cfg)])? assert_eq!(
                stringify!($variant).to_lowercase(),
                <$scene as SceneKind>::KIND
            );)+
        }
    };
}

scene_kinds! {
    /// Star plus bodies under gravity and disc forces.
    Nbody(nbody::NbodyScene),
    /// A gas and planetesimal disc alone (no bodies).
    Disc(disc::DiscScene),
    /// One growing, migrating planet in a disc.
    Planet(planet::PlanetScene),
    /// A planetary system formed by the full model.
    Formation(formation::FormationScene),
    /// A giant impact in SPH.
    Sph(SphScene),
    /// A minimal kind for the tests that adding a kind takes one file and this one line.
    #[cfg(feature = "toy-scene")]
    Toy(toy::ToyScene),
}

impl Scene {
    /// Parse and validate a scene from TOML text.
    pub fn from_toml_str(text: &str) -> Result<Scene, SceneError> {
        let table: toml::Table = text
            .parse()
            .map_err(|e: toml::de::Error| SceneError::Parse(e.message().to_string()))?;
        Scene::from_toml_value(table)
    }

    /// Parse and validate a scene from a TOML table (e.g. an inline `[[scene]]` of a spec).
    pub fn from_toml_value(table: toml::Table) -> Result<Scene, SceneError> {
        let known = KINDS.join(", ");
        let kind = match table.get("kind") {
            Some(toml::Value::String(k)) => k.clone(),
            Some(other) => {
                return Err(SceneError::invalid(
                    "kind",
                    other,
                    format!("a string: {known}"),
                ))
            }
            None if table.contains_key("planet") => "planet".to_string(),
            None if table.contains_key("body") || table.contains_key("nbody") => {
                "nbody".to_string()
            }
            None if table.contains_key("disc") => "disc".to_string(),
            None => {
                return Err(SceneError::Parse(format!(
                    "missing field `kind` (allowed: {known})"
                )))
            }
        };
        Scene::parse_kind(&kind, table)
            .unwrap_or_else(|| Err(SceneError::invalid("kind", format!("{kind:?}"), known)))
    }
}

/// `x` as a result's JSON shows it: the number, or `null`.
pub(crate) fn opt(x: Option<f64>) -> String {
    x.map_or_else(|| "null".into(), |v| v.to_string())
}

/// `Ok` when `ok` holds and `value` is finite, else the [`SceneError`] naming `field`.
pub(crate) fn check(field: &str, value: f64, ok: bool, allowed: &str) -> Result<(), SceneError> {
    Ok(crate::validation::check(field, value, ok, allowed)?)
}

/// Deserialize a TOML table into `T`, mapping serde's message into a [`SceneError`]. A type
/// error carries no key name, so the table is re-read as text to get the located message
/// (line, column and the offending `key = value` line).
pub(crate) fn from_table<T: serde::de::DeserializeOwned>(
    table: toml::Table,
) -> Result<T, SceneError> {
    match toml::Value::Table(table.clone()).try_into() {
        Ok(v) => Ok(v),
        Err(e) => {
            let e: toml::de::Error = e;
            let located = toml::to_string(&table)
                .ok()
                .and_then(|text| toml::from_str::<T>(&text).err());
            Err(SceneError::Parse(match located {
                Some(l) => l.to_string().trim_end().to_string(),
                None => e.message().to_string(),
            }))
        }
    }
}
