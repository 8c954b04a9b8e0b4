//! Every integration test of `flexarm-dynamics` in one binary: one link instead of one per file
//! (`cargo test -p flexarm-dynamics --test dynamics NAME` runs the tests whose path contains NAME).

mod common;
mod lagrange;
mod limits;
mod link_point;
mod parameters;
mod structure;
mod wrapper;
