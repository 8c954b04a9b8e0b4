//! The exit codes of the `flexarm` command (also listed in the README).

use flexarm::sim::sweep::SweepRow;

/// Everything went as expected.
pub const OK: u8 = 0;
/// Invalid input (a scenario, arm or sweep file, an output directory) or an I/O error.
pub const INVALID_INPUT: u8 = 1;
/// Command-line usage error (clap's code).
pub const USAGE: u8 = 2;
/// The simulation diverged or the solver failed; the outputs were still written, with the
/// partial trajectory.
pub const DIVERGED: u8 = 3;
/// `flexarm paper` finished, but one of its runs ended unexpectedly.
pub const PAPER_UNEXPECTED: u8 = 4;
/// An internal error (a panic, which is a bug).
pub const INTERNAL: u8 = 70;
/// Interrupted by SIGINT, SIGTERM or SIGHUP; temporary output was removed.
pub const INTERRUPTED: u8 = 130;

/// The exit code of a sweep whose outputs were written: [`INVALID_INPUT`] when every run was
/// refused (none could start), [`DIVERGED`] when every run that started diverged or failed and
/// none completed, [`OK`] otherwise (also for an empty sweep).
pub fn sweep(rows: &[SweepRow]) -> u8 {
    let started = rows.iter().filter(|r| r.metrics.is_some()).count();
    let completed = rows
        .iter()
        .filter(|r| r.metrics.is_some() && r.error.is_none() && !r.diverged)
        .count();
    if rows.is_empty() || completed > 0 {
        OK
    } else if started == 0 {
        INVALID_INPUT
    } else {
        DIVERGED
    }
}

/// The exit code of `flexarm paper` given the number of runs that ended unexpectedly.
pub fn paper(unexpected: usize) -> u8 {
    if unexpected == 0 {
        OK
    } else {
        PAPER_UNEXPECTED
    }
}
