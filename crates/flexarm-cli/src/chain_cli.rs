//! `flexarm modes --arm CHAIN.toml`: each link's clamped-mass problem and the natural
//! frequencies of the linearized chain at its initial configuration.

use super::{AnyResult, in_file};
use flexarm::chain::{Chain, MAX_LINK_MODES, natural_frequencies};
use flexarm::sim::scenario::ChainArm;
use serde_json::json;
use std::path::Path;

/// The chain with every link's number of modes replaced by `modes` (`--modes`), checked against
/// the chain's limit.
fn with_modes(chain: &Chain, modes: Option<u64>) -> AnyResult<Chain> {
    let Some(m) = modes else {
        return Ok(chain.clone());
    };
    if m > MAX_LINK_MODES as u64 {
        return Err(
            format!("--modes {m}: a chain's links take at most {MAX_LINK_MODES} modes").into(),
        );
    }
    let mut c = chain.clone();
    for (i, l) in chain.links().iter().enumerate() {
        c = c.with_link(i, l.with_modes(m as usize))?;
    }
    Ok(c)
}

/// Prints the modes of the chain read from `path` (a table, or one JSON object with `--json`).
pub(crate) fn run_chain_modes(
    path: &Path,
    arm: ChainArm,
    modes: Option<u64>,
    json: bool,
) -> AnyResult<()> {
    let label = path.display().to_string();
    let chain = with_modes(&arm.chain, modes)?;
    let theta = &arm.initial_theta;
    let mut links = Vec::new();
    for i in 0..chain.len() {
        let q = chain.link_modes(i).map_err(|e| in_file(&label, e))?;
        let (tip_mass, tip_inertia) = chain.tip_load(i);
        links.push((q, tip_mass, tip_inertia));
    }
    let f = natural_frequencies(&chain, theta).map_err(|e| in_file(&label, e))?;
    if json {
        let links: Vec<_> = links
            .iter()
            .map(|(q, m, j)| {
                json!({
                    "beta": q.beta,
                    "frequencies_hz": q.frequency_hz,
                    "stiffness": q.stiffness,
                    "tip_mass": m,
                    "tip_inertia": j,
                })
            })
            .collect();
        let value = json!({
            "links": links,
            "chain": {
                "theta": theta,
                "locked_frequencies_hz": f.locked_hz,
                "free_frequencies_hz": f.free_hz,
            },
        });
        let text = serde_json::to_string_pretty(&value)?;
        say!("{text}");
        return Ok(());
    }
    say!(
        "Chain from {label}: {} links, {} coordinates",
        chain.len(),
        chain.dof()
    );
    for (i, ((q, m, j), l)) in links.iter().zip(chain.links()).enumerate() {
        say!(
            "link {} (l = {}, rhoA = {}, EI = {}): {} basis carrying M = {m:.6}, J = {j:.6} at its tip",
            i + 1,
            l.length(),
            l.mass_per_length(),
            l.flexural_rigidity(),
            l.basis()
        );
        say!("{:>4} {:>16} {:>14}", "j", "beta_j", "f_j [Hz]");
        for (k, (b, fr)) in q.beta.iter().zip(&q.frequency_hz).enumerate() {
            say!("{:>4} {:>16.10} {:>14.6}", k + 1, b, fr);
        }
    }
    let deg: Vec<String> = theta
        .iter()
        .map(|t| format!("{:.4}", t.to_degrees()))
        .collect();
    say!(
        "linearized chain at theta = ({}) deg, no gravity:",
        deg.join(", ")
    );
    say!("{:>4} {:>14} {:>14}", "k", "locked [Hz]", "free [Hz]");
    for (k, (a, b)) in f.locked_hz.iter().zip(&f.free_hz).enumerate() {
        say!("{:>4} {:>14.6} {:>14.6}", k + 1, a, b);
    }
    Ok(())
}
