//! Shared by the CLI test files: run the built `flexarm` binary.

use std::process::{Command, Stdio};

/// Runs `flexarm ARGS` with no stdin: (exit code, or −1 if killed by a signal; stdout; stderr).
pub fn flexarm(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_flexarm"))
        .args(args)
        .stdin(Stdio::null())
        .output()
        .expect("the flexarm binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}
