//! The `popsynth` command's library: one module per command (the benchmarks are the
//! `bench` crate, the plots the `plot` crate).

pub mod collide_cmd;
pub mod demo;
pub mod export;
pub mod query;
pub mod report;
pub mod requeue_cancel;
pub mod scene_cmd;
pub mod sph_cmd;
pub mod status;
pub mod submit;
