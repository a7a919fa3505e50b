//! The `popsynth` command line, one binary.

mod planet_scene_cli;
mod report_cli;
mod scene_cli;
mod toy_scene;
