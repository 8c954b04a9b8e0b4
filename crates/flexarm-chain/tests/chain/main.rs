//! The chain crate's integration tests (one binary, a module per concern).

mod common;
mod energy;
mod frequencies;
mod inverse;
mod kinetic;
mod reduction;
mod rigid;
