//! Every integration test of `flexarm-analysis` in one binary: one link instead of one per file
//! (`cargo test -p flexarm-analysis --test analysis NAME` runs the tests whose path contains NAME).

mod along;
mod common;
mod damped;
mod exact;
mod map;
mod restore;
mod sampled;
mod truncation;
