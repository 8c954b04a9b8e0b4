//! Every integration test of `flexarm` in one binary: one link instead of one per file
//! (`cargo test -p flexarm --test facade NAME` runs the tests whose path contains NAME).

mod extension_points;
mod scenario_files;
