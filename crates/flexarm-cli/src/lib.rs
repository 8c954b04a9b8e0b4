//! # flexarm-cli
//!
//! The `flexarm` command line (the binary in `src/main.rs`) and the applications it runs,
//! exposed as a small library for its tests: exit codes ([`exit`]), output directories that
//! never mix two runs ([`outdir`]), the progress bar ([`progress`]), the paper reproduction
//! ([`paper`]), the comparison of every law ([`compare`]) and the report's section beyond the
//! paper ([`beyond`]), its sections "From measurements" ([`measurements`]) and "Two links"
//! ([`two_link`]). The numerics live in the library crates (re-exported by the `flexarm`
//! facade); the figures in `flexarm-plot`.

pub mod beyond;
pub mod compare;
pub mod exit;
pub mod measurements;
pub mod outdir;
pub mod paper;
pub mod progress;
pub mod two_link;
