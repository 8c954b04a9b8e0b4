//! Every shipped scenario file parses and validates: the one-link scenarios as `Scenario`s,
//! the chains (`[[link]]` tables) as `ChainScenario`s.

use flexarm::sim::Scenario;
use flexarm::sim::scenario::{is_chain_text, read, read_chain};

#[test]
fn shipped_scenarios_validate() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let (mut n, mut chains) = (0, 0);
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let text = read(&path).unwrap();
            if is_chain_text(&text) {
                read_chain(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
                chains += 1;
            } else {
                Scenario::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
                n += 1;
            }
        }
    }
    assert_eq!(
        n, 11,
        "the paper's nine simulation runs, the estimated joint inversion and LQG"
    );
    assert_eq!(chains, 1, "the two-link benchmark");
}
