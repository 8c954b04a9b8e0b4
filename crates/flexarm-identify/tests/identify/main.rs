//! Every integration test of `flexarm-identify` in one binary: one link instead of one per file
//! (`cargo test -p flexarm-identify --test identify NAME` runs the tests whose path contains NAME).

mod arm;
mod lm;
mod record;
mod stats;
