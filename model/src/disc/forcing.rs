//! What planets do to the disc (sinks, stirrers) and what the disc gives them back.

use serde::{Deserialize, Serialize};

/// A planet's gas sink, spread uniformly per unit area over its feeding zone.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GasSink {
    /// Centre of the zone, AU.
    pub r: f64,
    /// Half-width of the zone, AU.
    pub half_width: f64,
    /// Demanded accretion rate, M_sun/yr (the disc gives at most what is there); negative:
    /// gas the planet returns (an attached envelope shrinking below its booked mass).
    pub rate: f64,
}

/// A planet's solids sink (accretion and ejection), spread like [`GasSink`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SolidSink {
    /// Centre of the feeding zone, AU.
    pub r: f64,
    /// Half-width of the feeding zone, AU.
    pub half_width: f64,
    /// Demanded accretion rate, M_sun/yr.
    pub accretion_rate: f64,
    /// Demanded ejection rate, M_sun/yr.
    pub ejection_rate: f64,
}

/// An embryo stirring the planetesimals within `half_width_hill` Hill radii.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Stirrer {
    /// Semi-major axis, AU.
    pub a: f64,
    /// Mass, M_sun.
    pub mass: f64,
    /// Half-width of the stirred annulus in Hill radii (feeding zone of (3.8)).
    pub half_width_hill: f64,
}

/// What planets do to the disc during one call of [`Disc::advance`](super::Disc::advance).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Forcing {
    /// Gas sinks.
    pub gas: Vec<GasSink>,
    /// Solids sinks.
    pub solids: Vec<SolidSink>,
    /// Stirring embryos.
    pub stirrers: Vec<Stirrer>,
}

/// What the disc actually gave each sink, M_sun (same order as the [`Forcing`] lists).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Taken {
    /// Gas given to each gas sink, M_sun.
    pub gas: Vec<f64>,
    /// Solids accreted by each solids sink, M_sun.
    pub solids_accreted: Vec<f64>,
    /// Solids ejected by each solids sink, M_sun.
    pub solids_ejected: Vec<f64>,
}
