//! Per-system tracks: a time series per planet and disc snapshots at a coarse, log-spaced
//! cadence (decision F13). They live in the run's serialised state,
//! so a resumed run has the same tracks as an uninterrupted one.
//!
//! Cadence: planets at t = 0 and then whenever a formation step ends past the next mark of a
//! grid of [`PLANET_PER_DECADE`] marks per decade from [`PLANET_FIRST`] yr; disc profiles at
//! t = 0, on a grid of [`DISC_PER_DECADE`] marks per decade from [`DISC_FIRST`] yr, and the last
//! state before the dispersed disc is dropped. Both also at the end of the run; a planet gets
//! one last sample when it leaves (merged, destroyed, ejected, into the star).

use super::{Fate, PlanetRecord};
use crate::disc::Profile;
use crate::planet::track::Phase;
use serde::{Deserialize, Serialize};

/// Planet samples per decade of time.
pub const PLANET_PER_DECADE: f64 = 20.0;
/// First planet mark after t = 0, yr.
pub const PLANET_FIRST: f64 = 100.0;
/// Disc snapshots per decade of time.
pub const DISC_PER_DECADE: f64 = 5.0;
/// First disc mark after t = 0, yr.
pub const DISC_FIRST: f64 = 1e3;

/// One planet sample. Masses M⊕, a AU, inclination rad, t yr.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrackSample {
    pub t: f64,
    pub m_core: f64,
    pub m_env: f64,
    pub a: f64,
    pub e: f64,
    pub inc: f64,
    pub phase: Phase,
    pub fate: Fate,
}

/// The samples of one body (remnants continue the track of the body whose name they take).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlanetTrack {
    pub name: String,
    pub samples: Vec<TrackSample>,
}

/// All tracks of a run and the next cadence marks.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Tracks {
    pub planets: Vec<PlanetTrack>,
    /// Disc profiles (t yr, r AU, Σ g cm⁻², T K).
    pub disc: Vec<Profile>,
    next_planet: f64,
    next_disc: f64,
}

/// The first mark of a log grid with `per_decade` marks per decade that lies after `t`.
fn next_mark(mut mark: f64, t: f64, per_decade: f64) -> f64 {
    let factor = libm::pow(10.0, 1.0 / per_decade);
    while mark <= t {
        mark *= factor;
    }
    mark
}

impl Tracks {
    /// Empty tracks whose first marks are [`PLANET_FIRST`] and [`DISC_FIRST`].
    pub fn new() -> Tracks {
        Tracks {
            planets: Vec::new(),
            disc: Vec::new(),
            next_planet: PLANET_FIRST,
            next_disc: DISC_FIRST,
        }
    }

    /// Appends `r` as a sample at `r.t` to its body's track.
    pub fn push(&mut self, r: &PlanetRecord) {
        let s = TrackSample {
            t: r.t,
            m_core: r.m_core,
            m_env: r.m_env,
            a: r.a,
            e: r.e,
            inc: r.inc,
            phase: r.phase,
            fate: r.fate,
        };
        match self.planets.iter_mut().find(|p| p.name == r.name) {
            Some(p) => {
                // One sample per time (the end-of-run sample may coincide with a mark).
                if p.samples
                    .last()
                    .is_some_and(|l| l.t == s.t && l.fate == s.fate)
                {
                    *p.samples.last_mut().expect("checked") = s;
                } else {
                    p.samples.push(s);
                }
            }
            None => self.planets.push(PlanetTrack {
                name: r.name.clone(),
                samples: vec![s],
            }),
        }
    }

    /// Samples every surviving body when `t` (yr) has passed the next planet mark, or always
    /// with `force`.
    pub fn sample_planets(&mut self, t: f64, records: &[PlanetRecord], force: bool) {
        if force || t >= self.next_planet {
            for r in records.iter().filter(|r| r.fate.is_present()) {
                self.push(r);
            }
            self.next_planet = next_mark(self.next_planet, t, PLANET_PER_DECADE);
        }
    }

    /// Keeps `profile` when its time has passed the next disc mark, or always with `force`,
    /// stamped with the run's time `t` (yr): the disc's own clock sums its steps in seconds
    /// and can differ from it in the last bit.
    pub fn sample_disc(&mut self, profile: impl FnOnce() -> Profile, t: f64, force: bool) {
        if force || t >= self.next_disc {
            let mut p = profile();
            p.t = t;
            if self.disc.last().is_some_and(|l| l.t == p.t) {
                *self.disc.last_mut().expect("checked") = p;
            } else {
                self.disc.push(p);
            }
            self.next_disc = next_mark(self.next_disc, t, DISC_PER_DECADE);
        }
    }
}
