//! The result of a formation run: every body that ever existed with its fate, every
//! collision, the mass budget and what the run skipped. Stored as JSON (keys sorted) and read
//! back into this type by the jobs layer.

use serde::{Deserialize, Serialize};

use super::budget::Report;
use super::{CollisionRecord, PlanetRecord, Skips};

/// The deterministic result of a formation run (masses M⊕, a AU, times yr).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FormationResult {
    /// Always "formation".
    pub kind: String,
    /// Time reached, yr.
    pub t: f64,
    /// The scene's end time, yr (`None`: disc dispersal plus `continuation`).
    pub t_end: Option<f64>,
    /// N-body time after dispersal when `t_end` is absent, yr.
    pub continuation: f64,
    /// Why the run ended (`None` while it runs).
    pub end_reason: Option<String>,
    /// Formation steps taken.
    pub steps: u64,
    /// Time of disc dispersal, yr.
    pub disc_lifetime: Option<f64>,
    /// Every body that ever existed, with its last state and fate.
    pub planets: Vec<PlanetRecord>,
    /// Every collision, in order.
    pub collisions: Vec<CollisionRecord>,
    /// Where the mass is, M_sun.
    pub budget: Report,
    /// What the run skipped.
    pub skips: Skips,
    /// N-body steps taken.
    pub nbody_steps: u64,
    /// How the N-body detection radii were set (decision N14; read as the default where a
    /// result written before N14 lacks it).
    #[serde(default)]
    pub detection_radius: super::DetectionRadius,
}

impl FormationResult {
    /// A few lines for a person: the end, the planets, the collisions, the skips.
    pub fn summary(&self, wall_seconds: f64) -> String {
        let opt = |x: Option<f64>| x.map_or_else(|| "null".to_string(), |v| v.to_string());
        let mut out = format!(
            "t = {} yr ({}), {} formation steps, {} N-body steps, disc lifetime {} yr, \
             detection radius {}\n",
            self.t,
            self.end_reason.as_deref().unwrap_or("running"),
            self.steps,
            self.nbody_steps,
            opt(self.disc_lifetime),
            self.detection_radius.name()
        );
        out += &format!(
            "mass budget error = {:.3e}, wall time = {wall_seconds:.3} s\n",
            self.budget.relative_error
        );
        out += &format!(
            "{:<10} {:>12} {:>12} {:>10} {:>10} {:>9} {:>18}\n",
            "planet", "core [M_E]", "env [M_E]", "a [AU]", "e", "phase", "fate"
        );
        for p in &self.planets {
            out += &format!(
                "{:<10} {:>12.5} {:>12.5e} {:>10.4} {:>10.3e} {:>9} {:>18}\n",
                p.name,
                p.m_core,
                p.m_env,
                p.a,
                p.e,
                p.phase.name(),
                p.fate.name()
            );
        }
        for c in &self.collisions {
            out += &format!(
                "collision at t = {} yr: {} + {} -> {} {:?}, debris {} M_E\n",
                c.t, c.target, c.impactor, c.regime, c.remnant_masses, c.debris
            );
        }
        out += &format!(
            "skips: {}",
            serde_json::to_string(&self.skips).expect("skips serialise")
        );
        out
    }
}
