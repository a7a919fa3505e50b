//! The gas and planetesimal disc ([E17 §3.1, App. A], issue 5).
//!
//! - Gas: [E17 (2.8)] on a log grid, implicit TR-BDF2 in flux form ([`viscous`]), with sinks
//!   for external and internal photo-evaporation ([`photoevap`]) and planet accretion.
//! - Thermal structure: the vertical structure of Appendix A with Bell & Lin (1994)
//!   opacities ([`vertical`], [`opacity`]), looked up in a shipped (r, Σ) table
//!   ([`vertical_table`]) or solved directly; the one-zone closure ([`thermal`]) stays as
//!   an option.
//! - Solids: Σ_s from (3.3)–(3.4), RMS e and i of the planetesimals from (3.5)–(3.6)
//!   ([`solids`]).
//! - Mass bookkeeping with compensated sums: star, photo-evaporation, planets, outer edge
//!   and disc add up to the initial mass at every step.
//!
//! Units: parameters and the public API use AU, M_sun, yr (the Gaussian year of
//! [`crate::units::YEAR_S`]), K; local conditions are cgs. Internally everything is cgs.
//!
//! Layout: `params` and `validate` hold the configuration, `state` the [`Disc`] and its
//! construction, `evolve` the time step with its `sinks` and planetesimal
//! `random_velocities`, `local` the conditions at one radius, `budget` the mass
//! accounting and `forcing` what planets exchange with the disc.

mod budget;
mod evolve;
mod forcing;
pub mod grid;
pub mod lbp;
mod local;
pub mod opacity;
mod params;
pub mod photoevap;
mod random_velocities;
mod sinks;
pub mod solids;
mod state;
pub mod steffen;
pub mod sum;
pub mod thermal;
mod validate;
pub mod vertical;
pub mod vertical_table;
pub mod viscous;

pub use budget::{MassBudget, SolidsBudget};
pub use forcing::{Forcing, GasSink, SolidSink, Stirrer, Taken};
pub use local::{Local, Profile};
pub use params::{DiscParams, ThermalMode, R0_AU};
pub use state::{Disc, DISPERSAL_MASS};

#[cfg(test)]
mod tests;
