//! `flexarm run` draws its progress bar only on a terminal: with stderr and stdout piped (as
//! here) a run long enough to get one on a terminal writes no bar.

use crate::common::{flexarm, scratch};

#[test]
fn no_progress_bar_when_not_a_terminal() {
    let root = scratch("progress");
    let scenario = root.join("long.toml");
    // 40 001 samples × (2 modes + 4) > 2e5: long enough for a bar on a terminal.
    std::fs::write(
        &scenario,
        "[simulation]\nduration = 40.0\nsolver = \"rk4\"\nrecord_every = 100\n",
    )
    .unwrap();
    let (code, out, err) = flexarm(&[
        "run",
        scenario.to_str().unwrap(),
        "--out",
        root.join("o").to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(err.is_empty(), "stderr: {err:?}");
    assert!(!out.contains('\r') && !out.contains('█'), "{out:?}");
    assert_eq!(out.lines().count(), 1, "{out}");
}
