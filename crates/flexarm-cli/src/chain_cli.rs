//! Chain files on the command line: `flexarm modes --arm CHAIN.toml` (each link's clamped-mass
//! problem and the natural frequencies of the linearized chain at its initial configuration)
//! and `flexarm run CHAIN.toml` (the run directory of a chain).

use super::{AnyResult, in_file, summary_number};
use flexarm::chain::{Chain, MAX_LINK_MODES, natural_frequencies};
use flexarm::sim::scenario::ChainScenario;
use serde_json::json;
use std::path::Path;

/// The largest link-tip deflection (relative to its link) a chain run ends without a warning.
const DEFLECTION_WARNING: f64 = 0.1;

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
    Ok(chain.with_modes(m as usize)?)
}

/// Prints the modes of the chain read from `path` (a table, or one JSON object with `--json`).
pub(crate) fn run_chain_modes(
    path: &Path,
    arm: ChainScenario,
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
        links.push((q, tip_mass, tip_inertia, chain.links()[i].basis()));
    }
    let f = natural_frequencies(&chain, theta).map_err(|e| in_file(&label, e))?;
    if json {
        let links: Vec<_> = links
            .iter()
            .map(|(q, m, j, basis)| {
                json!({
                    "mode_basis": basis.to_string(),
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
    for (i, ((q, m, j, _), l)) in links.iter().zip(chain.links()).enumerate() {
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

/// `flexarm run` of a chain file: runs it, writes `trajectory.csv`, `summary.json`, the
/// scenario and with `animate` the animation page into the output directory (published whole),
/// prints a summary line; the exit code as for one link.
pub(crate) fn run_chain(
    path: &Path,
    text: &str,
    out: &Path,
    policy: flexarm_cli::outdir::Policy,
    animate: bool,
) -> AnyResult<u8> {
    let label = path.display().to_string();
    let scenario = flexarm::sim::scenario::parse_chain(text, &label)?;
    let dir = flexarm_cli::outdir::OutputDir::prepare_keeping(out, policy, &[path])?;
    let sim = scenario.run().map_err(|e| in_file(&label, e))?;
    let cannot_write = |e: std::io::Error| format!("cannot write into `{}`: {e}", out.display());
    let modes: Vec<usize> = scenario.chain.links().iter().map(|l| l.modes()).collect();
    flexarm::sim::chain::write_chain_run(dir.path(), &sim, &modes).map_err(cannot_write)?;
    dir.write("scenario.toml", text).map_err(cannot_write)?;
    if animate {
        let html = flexarm_plot::animate::animation_html(dir.path(), &out.display().to_string())?;
        dir.write("animation.html", &html).map_err(cannot_write)?;
    }
    dir.publish()?;
    let m = sim.metrics();
    let per_joint = |v: &[f64]| {
        v.iter()
            .map(|&e| summary_number(e))
            .collect::<Vec<_>>()
            .join(", ")
    };
    // A phase the run did not reach (it stopped before the move ended) has no value: "none",
    // as `summary.json`'s null.
    let optional = |v: Option<f64>| v.map_or_else(|| "none".to_string(), summary_number);
    say!(
        "{label}: {} samples, {}, joint errors ({}) deg, max tip error during {}, after {}, max |u| ({}), solver {}",
        sim.stats.samples,
        scenario.controller.as_str(),
        per_joint(&m.joint_error_deg),
        optional(m.max_tip_error_during),
        optional(m.max_tip_error_after),
        per_joint(&m.abs_torque),
        sim.solver.map_or("custom", |s| s.name())
    );
    if let Some(r) = m.max_deflection_ratio.filter(|&r| r > DEFLECTION_WARNING) {
        eprintln!(
            "{label}: warning: a link's tip deflected to {:.0} % of its length; the model rests on small deflections (tip slopes turn the next link's frame), so beyond about {:.0} % its numbers are the model's, not an arm's",
            100.0 * r,
            100.0 * DEFLECTION_WARNING
        );
    }
    let (Some(reason), Some(time)) = (sim.termination.reason(), sim.termination.time()) else {
        return Ok(flexarm_cli::exit::OK);
    };
    let what = if matches!(sim.termination, flexarm::sim::Termination::Diverged { .. }) {
        "diverged"
    } else {
        "solver failed"
    };
    eprintln!("{label}: {what} at t = {time} s: {reason}");
    Ok(flexarm_cli::exit::DIVERGED)
}
