//! Shared by the CLI test files: run the built `flexarm` binary.

use std::process::{Command, Stdio};

/// The workspace root: the binary runs there, so that the repository's relative paths
/// (`scenarios/…`, `examples/…`) resolve as they do for a user in a checkout.
const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");

/// Runs `flexarm ARGS` with no stdin: (exit code, or −1 if killed by a signal; stdout; stderr).
pub fn flexarm(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_flexarm"))
        .current_dir(ROOT)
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

/// A test's scratch directory, removed with everything in it when the value is dropped (at
/// the end of the test, passed or failed); a [`Path`](std::path::Path) through `Deref`.
#[allow(dead_code)] // not every test file uses it
pub struct Scratch(std::path::PathBuf);

impl std::ops::Deref for Scratch {
    type Target = std::path::Path;
    fn deref(&self) -> &std::path::Path {
        &self.0
    }
}

impl AsRef<std::path::Path> for Scratch {
    fn as_ref(&self) -> &std::path::Path {
        &self.0
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// A fresh, empty scratch directory for one test (`name` and the process id in its name),
/// removed when the returned value is dropped: bind it for the whole test.
#[allow(dead_code)] // not every test file uses it
pub fn scratch(name: &str) -> Scratch {
    let root = std::env::temp_dir().join(format!("flexarm-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    std::fs::create_dir_all(&root).expect("a scratch directory");
    Scratch(root)
}

/// The text of `scenarios/two_link.toml`, the two-link benchmark chain file.
#[allow(dead_code)] // not every test file uses it
pub fn two_link_text() -> String {
    std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/two_link.toml"
    ))
    .expect("scenarios/two_link.toml")
}

/// Runs `flexarm run SCENARIO --out OUT EXTRA…`: (exit code, stdout, stderr) as [`flexarm`].
#[allow(dead_code)] // not every test file uses it
pub fn flexarm_run(
    scenario: impl AsRef<std::path::Path>,
    out: &std::path::Path,
    extra: &[&str],
) -> (i32, String, String) {
    let scenario = scenario.as_ref();
    let mut args = vec![
        "run",
        scenario.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    flexarm(&args)
}

/// Writes the scenario `toml` into `root/s.toml` and runs `flexarm run` on it into
/// `root/run` with the `extra` arguments; panics unless it succeeds. Returns the run directory.
#[allow(dead_code)] // not every test file uses it
pub fn run_scenario(root: &std::path::Path, toml: &str, extra: &[&str]) -> std::path::PathBuf {
    let scenario = root.join("s.toml");
    std::fs::write(&scenario, toml).expect("the scenario is written");
    let run = root.join("run");
    let (code, _, err) = flexarm_run(&scenario, &run, extra);
    assert_eq!(code, 0, "{err}");
    run
}
