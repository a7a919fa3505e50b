//! popsynth's physics. Pure and deterministic: no I/O, no async, no databases.
//!
//! N-body quantities use AU, M_sun and the Gaussian year with G = 4π² exactly
//! (see [`units`]); other parts convert at their boundary.

// Numerical kernels index several parallel arrays by body and coordinate; iterator
// rewrites of those loops obscure the formulas without making them safer.
#![allow(clippy::needless_range_loop)]

pub mod collision;
pub mod disc;
pub mod impact;
pub mod migration;
pub mod nbody;
pub mod planet;
pub mod population;
pub mod run;
pub mod scene;
pub mod sph;
pub mod system;
pub mod units;
pub mod validation;
pub mod vec3;
