//! # flexarm-plot
//!
//! The figures of flexarm, as SVG text and a self-contained HTML page: the paper-style line
//! figures ([`figures`]), the sampled-data stability heat maps ([`heatmap`]), the figures of a
//! run from its `trajectory.csv` ([`plot`]), Bode plots ([`bode`]) and the animation page of a
//! run ([`animate`]). The command line (`flexarm-cli`) writes them to files; the library
//! crates never depend on this one, so a user of the `flexarm` facade does not compile
//! plotters.

pub mod animate;
pub mod bode;
pub mod figures;
pub mod heatmap;
pub mod plot;
