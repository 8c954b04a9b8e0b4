//! Every integration test of `flexarm-control` in one binary: one link instead of one per file
//! (`cargo test -p flexarm-control --test control NAME` runs the tests whose path contains NAME).

// The dynamics tests' helpers (random arms and states), shared rather than copied.
#[path = "../../../flexarm-dynamics/tests/dynamics/common/mod.rs"]
mod common;
mod laws;
mod limits;
mod shaping;
mod tip_line;
mod trajectories;
