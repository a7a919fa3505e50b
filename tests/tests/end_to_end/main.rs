//! End-to-end tests, one binary: real `popsynth` and `popsynth-worker` processes, SQLite,
//! PostgreSQL and Slurm. Every test takes `e2e::serial()`: they share the PostgreSQL server
//! (one stops it), the Slurm node and the two cores.

mod admin;
mod bad_input;
mod concurrency;
mod demo;
mod golden;
mod impacts;
mod outputs;
mod pg_outage;
mod population;
mod signals;
mod slurm;
