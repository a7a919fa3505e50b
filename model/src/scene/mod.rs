//! Scenes: one system's configuration (which physics is on, its parameters, its initial
//! state), read from TOML, and the resumable run that a local `scene run` and a worker's
//! job both drive through the same code.
//!
//! A scene's `kind` key names its kind; it may be omitted where the tables present make the
//! kind unambiguous. Times in yr (Gaussian year, G = 4π² in AU, M_sun, yr).

pub mod disc;
pub mod formation;
pub mod nbody;
pub mod planet;
pub mod sph;

use crate::run::{Progress, RunError};
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// A scene that failed validation: what is wrong, where.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SceneError {
    /// Not valid TOML, an unknown or missing field, or a value of the wrong type.
    #[error("scene: {0}")]
    Parse(String),
    /// A value outside its allowed range.
    #[error("scene: invalid `{field}` = {value} (allowed: {allowed})")]
    Invalid {
        field: String,
        value: String,
        allowed: String,
    },
}

impl SceneError {
    /// An out-of-range value of `field`.
    pub fn invalid(
        field: impl Into<String>,
        value: impl std::fmt::Display,
        allowed: impl Into<String>,
    ) -> Self {
        SceneError::Invalid {
            field: field.into(),
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }
}

/// Any scene kind.
#[derive(Debug, Clone, PartialEq)]
// Parsed once per run: the size difference between variants costs nothing.
#[allow(clippy::large_enum_variant)]
pub enum Scene {
    /// Star plus bodies under gravity and disc forces.
    Nbody(nbody::NbodyScene),
    /// A gas and planetesimal disc alone (no bodies).
    Disc(disc::DiscScene),
    /// One growing, migrating planet in a disc.
    Planet(planet::PlanetScene),
    /// A planetary system formed by the full model.
    Formation(formation::FormationScene),
    /// A giant impact in SPH.
    Sph(sph::SphScene),
}

/// The whole resumable state of a scene's run. Serialising it (e.g. with serde_json,
/// whose `float_roundtrip` keeps every bit) and resuming continues bit-identically.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
// One run per process or job, long-lived: the size difference between variants costs nothing.
#[allow(clippy::large_enum_variant)]
pub enum SceneRun {
    Nbody(crate::nbody::NbodyRun),
    Disc(disc::DiscRun),
    Planet(planet::PlanetRun),
    Formation(formation::FormationRun),
    Sph(sph::SphRun),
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
        let kind = match table.get("kind") {
            Some(toml::Value::String(k)) => k.clone(),
            Some(other) => {
                return Err(SceneError::invalid(
                    "kind",
                    other,
                    "a string: nbody, disc, planet, formation, sph",
                ))
            }
            None if table.contains_key("planet") => "planet".to_string(),
            None if table.contains_key("body") || table.contains_key("nbody") => {
                "nbody".to_string()
            }
            None if table.contains_key("disc") => "disc".to_string(),
            None => {
                return Err(SceneError::Parse(
                    "missing field `kind` (allowed: nbody, disc, planet, formation, sph)".into(),
                ))
            }
        };
        match kind.as_str() {
            "nbody" => Ok(Scene::Nbody(nbody::NbodyScene::from_table(table)?)),
            "disc" => Ok(Scene::Disc(disc::DiscScene::from_table(table)?)),
            "planet" => Ok(Scene::Planet(planet::PlanetScene::from_table(table)?)),
            "formation" => Ok(Scene::Formation(formation::FormationScene::from_table(
                table,
            )?)),
            "sph" => Ok(Scene::Sph(sph::SphScene::from_table(table)?)),
            other => Err(SceneError::invalid(
                "kind",
                format!("{other:?}"),
                "nbody, disc, planet, formation, sph",
            )),
        }
    }

    /// The scene as TOML; [`Scene::from_toml_str`] of it gives back an equal scene, with
    /// every float exact.
    pub fn to_toml_string(&self) -> String {
        match self {
            Scene::Nbody(s) => s.to_toml_string(),
            Scene::Disc(s) => s.to_toml_string(),
            Scene::Planet(s) => s.to_toml_string(),
            Scene::Formation(s) => s.to_toml_string(),
            Scene::Sph(s) => s.to_toml_string(),
        }
    }

    /// The scene's kind, as written in its `kind` key.
    pub fn kind(&self) -> &'static str {
        match self {
            Scene::Nbody(_) => "nbody",
            Scene::Disc(_) => "disc",
            Scene::Planet(_) => "planet",
            Scene::Formation(_) => "formation",
            Scene::Sph(_) => "sph",
        }
    }

    /// Simulated end time, yr.
    pub fn t_end(&self) -> f64 {
        match self {
            Scene::Nbody(s) => s.t_end,
            Scene::Disc(s) => s.t_end,
            Scene::Planet(s) => s.t_end,
            Scene::Formation(s) => s.t_end(),
            Scene::Sph(s) => s.duration_h * 3600.0 / crate::units::YEAR_S,
        }
    }

    /// Build the initial state of a run.
    pub fn start(&self) -> SceneRun {
        match self {
            Scene::Nbody(s) => SceneRun::Nbody(s.start()),
            Scene::Disc(s) => SceneRun::Disc(s.start()),
            Scene::Planet(s) => SceneRun::Planet(s.start()),
            Scene::Formation(s) => SceneRun::Formation(s.start()),
            Scene::Sph(s) => SceneRun::Sph(s.start()),
        }
    }
}

impl SceneRun {
    /// Advance by at most `max_steps` steps; a slice never reshapes a step, so where a run
    /// is cut into slices does not change its result.
    pub fn advance(&mut self, max_steps: u64) -> Result<Progress, RunError> {
        match self {
            SceneRun::Nbody(r) => r.advance(max_steps),
            SceneRun::Disc(r) => r.advance(max_steps),
            SceneRun::Planet(r) => r.advance(max_steps),
            SceneRun::Formation(r) => r.advance(max_steps),
            SceneRun::Sph(r) => r.advance(max_steps),
        }
    }

    /// The collision a formation run is parked on until its SPH outcome arrives.
    pub fn pending_impact(&self) -> Option<&crate::impact::ImpactRequest> {
        match self {
            SceneRun::Formation(r) => r.pending_impact(),
            _ => None,
        }
    }

    /// Every SPH request the run has made so far (record and resolve mode).
    pub fn impact_requests(&self) -> &[crate::impact::ImpactRequest] {
        match self {
            SceneRun::Formation(r) => r.impact_requests(),
            _ => &[],
        }
    }

    /// Settles the parked collision (see [`SceneRun::pending_impact`]).
    pub fn resolve_impact(&mut self, r: crate::impact::Resolution) -> Result<(), RunError> {
        match self {
            SceneRun::Formation(f) => f.resolve_impact(r),
            _ => Err(RunError::Numerical(
                "only a formation run parks on an SPH impact".into(),
            )),
        }
    }

    /// The deterministic result object: no wall-clock fields and no output paths.
    pub fn result(&self) -> serde_json::Value {
        match self {
            SceneRun::Nbody(r) => r.result(),
            SceneRun::Disc(r) => r.result(),
            SceneRun::Planet(r) => r.result(),
            SceneRun::Formation(r) => r.result(),
            SceneRun::Sph(r) => r.result(),
        }
    }
}

/// `Ok` when `ok` holds and `value` is finite, else the [`SceneError`] naming `field`.
pub(crate) fn check(field: &str, value: f64, ok: bool, allowed: &str) -> Result<(), SceneError> {
    if ok && value.is_finite() {
        Ok(())
    } else {
        Err(SceneError::invalid(field, value, allowed))
    }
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
