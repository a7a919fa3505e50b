//! The model's acceptance tests, one binary (one link of the model; the files are the areas).

mod collision_scenes;
mod common;
mod formation_scene;
mod impact_handoff;
mod layering;
mod migration;
mod nbody_collisions;
mod nbody_disc_forces;
mod nbody_kepler;
mod nbody_restart;
mod nbody_solar_system;
mod nbody_stress;
mod planet_pollack;
mod population;
