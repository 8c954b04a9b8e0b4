//! `flexarm design kalman|lqr SCENARIO`: the steady-state Kalman filter and the LQR gain of a
//! scenario, with the matrices they come from (for a check with another library).

use super::{AnyResult, in_file};
use flexarm::estimate::SampledModel;
use flexarm::sim::Scenario;
use serde_json::{Value, json};
use std::path::PathBuf;

/// What to design.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum DesignKind {
    /// The steady-state Kalman filter of the scenario's [[measurement]] entries.
    Kalman,
    /// The LQR gain of the scenario's [controller] weights.
    Lqr,
}

/// Options of `flexarm design`.
#[derive(clap::Args)]
pub(crate) struct DesignArgs {
    /// `kalman` or `lqr`.
    #[arg(value_enum)]
    kind: DesignKind,
    /// The scenario (TOML).
    scenario: PathBuf,
    /// Print one JSON object (matrices as arrays of rows, in the state order theta,
    /// delta_1..m, theta_dot, delta_dot_1..m) instead of a summary.
    #[arg(long)]
    json: bool,
}

/// A matrix of `rows` × `cols` as an array of rows.
fn matrix(rows: usize, cols: usize, at: impl Fn(usize, usize) -> f64) -> Value {
    Value::Array(
        (0..rows)
            .map(|i| Value::Array((0..cols).map(|j| json!(at(i, j))).collect()))
            .collect(),
    )
}

/// Complex numbers as [re, im] pairs.
fn pairs(v: impl IntoIterator<Item = (f64, f64)>) -> Value {
    Value::Array(v.into_iter().map(|(re, im)| json!([re, im])).collect())
}

/// The state names in the order of the matrices.
fn state_order(n: usize) -> Vec<String> {
    flexarm::sim::io::state_names(n / 2 - 1)
}

/// Φ, Γ (as a column), C and D of a sampled model.
fn model_json(m: &SampledModel) -> [(&'static str, Value); 5] {
    let n = m.state_dim();
    [
        ("sample_time", json!(m.sample_time)),
        ("phi", matrix(n, n, |i, j| m.phi[(i, j)])),
        ("gamma", matrix(n, 1, |i, _| m.gamma[i])),
        ("c", matrix(m.c.nrows(), n, |i, j| m.c[(i, j)])),
        ("d", matrix(m.d.len(), 1, |i, _| m.d[i])),
    ]
}

pub(crate) fn run_design(a: &DesignArgs) -> AnyResult<()> {
    let label = a.scenario.display().to_string();
    let scenario = Scenario::read(&a.scenario)?;
    let mut out = serde_json::Map::new();
    match a.kind {
        DesignKind::Kalman => {
            let k = scenario.kalman_design().map_err(|e| in_file(&label, e))?;
            let m = k.model();
            let n = m.state_dim();
            let p = m.c.nrows();
            out.insert("state_order".into(), json!(state_order(n)));
            out.insert(
                "measurements".into(),
                json!(m.measurements.iter().map(|x| x.name()).collect::<Vec<_>>()),
            );
            out.insert("process_noise".into(), json!(k.process_noise()));
            for (key, v) in model_json(m) {
                out.insert(key.into(), v);
            }
            let q = k.process_covariance();
            let r = k.measurement_covariance();
            let pr = k.prior_covariance();
            let g = k.gain();
            out.insert("q".into(), matrix(n, n, |i, j| q[(i, j)]));
            out.insert("r".into(), matrix(p, p, |i, j| r[(i, j)]));
            out.insert("p".into(), matrix(n, n, |i, j| pr[(i, j)]));
            out.insert("k".into(), matrix(n, p, |i, j| g[(i, j)]));
            out.insert(
                "estimator_eigenvalues".into(),
                pairs(
                    k.estimator_eigenvalues()
                        .map_err(|e| in_file(&label, e))?
                        .iter()
                        .map(|z| (z.re, z.im)),
                ),
            );
            if !a.json {
                let radius = largest_modulus(&out["estimator_eigenvalues"]);
                say!(
                    "{label}: steady-state Kalman filter, {n} states, {p} readings ({}), T_s = {} s, sigma_w = {} ft·lb",
                    m.measurements
                        .iter()
                        .map(|x| x.name())
                        .collect::<Vec<_>>()
                        .join(", "),
                    m.sample_time,
                    k.process_noise()
                );
                say!("  largest |eigenvalue| of (I - K C) Phi: {radius:.9}");
                for (i, name) in state_order(n).iter().enumerate() {
                    let row: Vec<String> =
                        (0..p).map(|j| format!("{:>13.6e}", g[(i, j)])).collect();
                    say!("  K[{name:<12}] {}", row.join(" "));
                }
            }
        }
        DesignKind::Lqr => {
            let (m, lqr) = scenario.lqr_design().map_err(|e| in_file(&label, e))?;
            let n = m.state_dim();
            out.insert("state_order".into(), json!(state_order(n)));
            let [ts, phi, gamma, _, _] = model_json(&m);
            for (key, v) in [ts, phi, gamma] {
                out.insert(key.into(), v);
            }
            let (q, s, k) = (lqr.q(), lqr.s(), lqr.gain());
            out.insert("q".into(), matrix(n, n, |i, j| q[(i, j)]));
            out.insert("r".into(), json!(lqr.r()));
            out.insert("s".into(), matrix(n, n, |i, j| s[(i, j)]));
            out.insert("k".into(), matrix(1, n, |_, j| k[j]));
            out.insert(
                "closed_loop_eigenvalues".into(),
                pairs(
                    lqr.closed_loop_eigenvalues()
                        .map_err(|e| in_file(&label, e))?
                        .iter()
                        .map(|z| (z.re, z.im)),
                ),
            );
            if !a.json {
                let radius = largest_modulus(&out["closed_loop_eigenvalues"]);
                say!(
                    "{label}: discrete LQR, {n} states, T_s = {} s, r = {}",
                    m.sample_time,
                    lqr.r()
                );
                say!("  largest |eigenvalue| of Phi - Gamma K: {radius:.9}");
                for (j, name) in state_order(n).iter().enumerate() {
                    say!("  K[{name:<12}] {:>13.6e}", k[j]);
                }
            }
        }
    }
    if a.json {
        let text = serde_json::to_string_pretty(&Value::Object(out))?;
        say!("{text}");
    }
    Ok(())
}

/// The largest |λ| of eigenvalues printed as [re, im] pairs.
fn largest_modulus(pairs: &Value) -> f64 {
    pairs
        .as_array()
        .into_iter()
        .flatten()
        .filter_map(|z| Some(z[0].as_f64()?.hypot(z[1].as_f64()?)))
        .fold(0.0, f64::max)
}
