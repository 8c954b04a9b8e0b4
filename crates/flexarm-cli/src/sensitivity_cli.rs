//! `flexarm sensitivity`: derivatives of a scenario's metrics with respect to the plant's
//! physical parameters (forward-mode dual numbers through the run).

use super::{AnyResult, in_file};
use flexarm::sim::{Scenario, Solver};
use std::path::PathBuf;

/// Options of `flexarm sensitivity`.
#[derive(clap::Args)]
pub(crate) struct SensitivityArgs {
    /// The scenario (TOML).
    scenario: PathBuf,
    /// The plant parameters, comma-separated: length, mass_per_length, flexural_rigidity,
    /// payload_mass, payload_inertia, hub_inertia, modal_damping.
    #[arg(long, value_delimiter = ',', required = true)]
    wrt: Vec<String>,
    /// Print one JSON object `{"<metric>": {"value": v, "d_<param>": dv, ..., "at_time": t}}`.
    #[arg(long)]
    json: bool,
}

pub(crate) fn run_sensitivity(a: &SensitivityArgs) -> AnyResult<()> {
    let scenario = Scenario::read(&a.scenario)?;
    let wrt = crate::identify_cli::parse_parameters("--wrt", &a.wrt)?;
    let s = scenario
        .sensitivity(&wrt)
        .map_err(|e| in_file(&a.scenario.display().to_string(), e))?;
    let substeps = match s.solver {
        Solver::Rk4 { substeps } => substeps,
        _ => 0,
    };
    if a.json {
        let mut out = serde_json::Map::new();
        for m in &s.metrics {
            let mut entry = serde_json::Map::new();
            entry.insert("value".into(), serde_json::json!(m.value));
            for (p, d) in wrt.iter().zip(&m.derivatives) {
                entry.insert(format!("d_{}", p.key()), serde_json::json!(d));
            }
            entry.insert("at_time".into(), serde_json::json!(m.at_time));
            out.insert(m.name.into(), serde_json::Value::Object(entry));
        }
        let text = serde_json::to_string_pretty(&serde_json::Value::Object(out))?;
        say!("{text}");
    } else {
        say!(
            "{}: derivatives of the metrics with respect to the plant's parameters \
             (controller fixed at the nominal arm; RK4, {substeps} substeps per sample; a \
             maximum's derivative is that of its maximising sample)",
            a.scenario.display()
        );
        for m in &s.metrics {
            let ds: Vec<String> = wrt
                .iter()
                .zip(&m.derivatives)
                .map(|(p, d)| format!("d/d{} = {d:.6e}", p.key()))
                .collect();
            say!(
                "  {:<20} {:>13.6e} (at t = {:.3} s)  {}",
                m.name,
                m.value,
                m.at_time,
                ds.join(", ")
            );
        }
    }
    Ok(())
}
