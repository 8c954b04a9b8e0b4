//! Every integration test of `flexarm-modes` in one binary: one link instead of one per file
//! (`cargo test -p flexarm-modes --test modes NAME` runs the tests whose path contains NAME).

mod eigen;
mod identification;
mod lifted;
mod limits;
mod reference;
