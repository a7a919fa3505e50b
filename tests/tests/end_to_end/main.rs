//! End-to-end tests, one binary: real `popsynth` and `popsynth-worker` processes, SQLite,
//! PostgreSQL and Slurm. Every test takes `e2e::serial()` (alone: it times signals, leases or
//! checkpoints, stops the PostgreSQL server, uses the Slurm node or needs both cores) or
//! `e2e::shared()` (beside other shared tests only: its assertions hold whatever the load).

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
