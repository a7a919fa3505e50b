//! What a formation run records: every body that ever existed with its fate, every
//! collision, what was skipped and where the wall time went.

use super::*;

/// How a body ended (or that it is still there).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Fate {
    /// Still orbiting at the end.
    Survived,
    /// Absorbed by another body in a collision.
    Merged,
    /// Destroyed in a collision (all of it went to debris).
    Destroyed,
    /// Fell into the star.
    CollidedWithStar,
    /// Left the system.
    Ejected,
    /// Still orbiting at the end, at or inside the disc's inner edge (a ≤ r_in (1 + w), w
    /// the taper width of the disc forces): the thesis' "close-in (inside the disc)" planets
    /// [E17 Table 5.1] (decision F17).
    CloseIn,
}

impl Fate {
    /// The fate as written in results and tables (snake case).
    pub fn name(self) -> &'static str {
        match self {
            Fate::Survived => "survived",
            Fate::Merged => "merged",
            Fate::Destroyed => "destroyed",
            Fate::CollidedWithStar => "collided_with_star",
            Fate::Ejected => "ejected",
            Fate::CloseIn => "close_in",
        }
    }

    /// True for the fates of a body still in the system at the end (survived, close_in).
    pub fn is_present(self) -> bool {
        matches!(self, Fate::Survived | Fate::CloseIn)
    }

    /// [`Fate::is_present`] of a fate as written in tables ([`Fate::name`]).
    pub fn name_is_present(name: &str) -> bool {
        Fate::ALL.iter().any(|f| f.name() == name && f.is_present())
    }

    /// Every fate, in code order.
    pub const ALL: [Fate; 6] = [
        Fate::Survived,
        Fate::Merged,
        Fate::Destroyed,
        Fate::CollidedWithStar,
        Fate::Ejected,
        Fate::CloseIn,
    ];

    /// Small integer code for tables (HDF5 tracks): the index in [`Fate::ALL`].
    pub fn code(self) -> u8 {
        Fate::ALL.iter().position(|f| *f == self).expect("listed") as u8
    }

    /// The fate of `code`, if it is one.
    pub fn from_code(code: u8) -> Option<Fate> {
        Fate::ALL.get(code as usize).copied()
    }
}

/// One body that ever existed, with its last state. Masses M⊕, a AU, angles rad.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlanetRecord {
    pub name: String,
    /// Time of formation (embryo placement or the collision that made it), yr.
    pub t_formed: f64,
    /// Time of the last update, yr.
    pub t: f64,
    pub m_core: f64,
    pub m_env: f64,
    pub a: f64,
    pub e: f64,
    pub inc: f64,
    /// Core radius, km.
    pub radius: f64,
    pub phase: Phase,
    pub fate: Fate,
    /// For remnants: the collision (index into the run's collisions) that formed it.
    pub from_collision: Option<usize>,
}

/// One collision, as the outcome model resolved it. Masses M⊕.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CollisionRecord {
    /// yr.
    pub t: f64,
    pub target: String,
    pub impactor: String,
    pub m_target: f64,
    pub m_impactor: f64,
    /// Regime name of the outcome model.
    pub regime: String,
    pub remnant_masses: Vec<f64>,
    pub debris: f64,
    /// Envelope mass lost to debris, M⊕.
    pub envelope_lost: f64,
    pub model: CollisionModel,
    /// v_imp/v_esc at contact (two-body corrected).
    pub v_ratio: Option<f64>,
    /// Impact angle, degrees (0 = head-on, 90 = grazing).
    pub angle: Option<f64>,
    /// γ = m_impactor/m_target, in (0, 1].
    pub gamma: Option<f64>,
    /// What the SPH policy did with it (policy on only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sph: Option<SphNote>,
}

/// What the run skipped, and how often (counts of formation steps unless stated).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Skips {
    /// Skips on (the config's `skips`).
    pub enabled: bool,
    /// Parts switched off and never built: "migration", "damping", "solid_accretion",
    /// "gas_accretion", "collisions".
    pub parts_not_built: Vec<String>,
    /// Steps after disc dispersal: no disc, envelope, gas or migration work.
    pub after_dispersal: u64,
    /// Steps with a single body left: Kepler drift instead of the N-body.
    pub single_body: u64,
    /// N-body steps the single-body skips replaced (step-count estimate: the skipped time over
    /// the integrator's step then).
    pub single_body_steps_saved: u64,
    /// Steps with a single body under disc forces: the orbit-averaged laws of the forces
    /// instead of the N-body (`nbody::averaged`).
    #[serde(default)]
    pub single_body_averaged: u64,
    /// Steps with no body left: no N-body at all.
    pub no_bodies: u64,
    /// Pair checks in the N-body where the two bodies were too far apart to touch within the
    /// step: no narrow-phase contact search (hybrid: pairs outside the encounter list).
    pub far_pairs: u64,
    /// With skips off: contacts the exhaustive search found that the skipping search missed
    /// (a check of the far-pair skip; 0 expected).
    pub far_pairs_missed: u64,
}

/// Wall time by component, s (benchmarks; never serialised, so results and checkpoints do
/// not depend on it).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Timing {
    /// Disc evolution (`Disc::advance` with the planets' sinks).
    pub disc: f64,
    /// Planet growth: solids, envelope structure, gas limit.
    pub growth: f64,
    /// Migration and damping time scales.
    pub migration: f64,
    /// N-body integration (collisions excluded).
    pub nbody: f64,
    /// Collision outcome model and the planets' update from it.
    pub collisions: f64,
    /// Everything else in `advance` (step choice, bookkeeping, tracks).
    pub other: f64,
}

impl Timing {
    /// Sum of the components, s.
    pub fn total(&self) -> f64 {
        self.disc + self.growth + self.migration + self.nbody + self.collisions + self.other
    }
}
