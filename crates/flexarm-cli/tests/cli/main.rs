//! Every integration test of `flexarm-cli` in one binary: one link instead of one per file
//! (`cargo test -p flexarm-cli --test cli NAME` runs the tests whose path contains NAME).

mod browser;
mod cli;
mod cli_analysis;
mod cli_animate;
mod cli_chain;
mod cli_compare;
mod cli_compose;
mod cli_design;
mod cli_identify;
mod cli_plot;
mod cli_progress;
mod cli_reliability;
mod cli_sampled;
mod cli_sensitivity;
mod cli_sweep_shards;
mod common;
mod hostile_inputs;
mod paper_claims;
