//! Every integration test of `flexarm-sim` in one binary: one link instead of one per file
//! (`cargo test -p flexarm-sim --test sim NAME` runs the tests whose path contains NAME).

mod chain;
mod common;
mod compose;
mod csv;
mod decimal;
mod dopri;
mod engine;
mod estimated_scenarios;
mod exponential;
mod feedback;
mod integrator;
mod limits;
mod many_modes;
mod metrics;
mod scenarios;
mod sensitivity;
mod shaping;
mod stable_inversion;
mod sweeps;
