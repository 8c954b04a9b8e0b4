//! Validation of the output-feedback tables of a scenario: `[[measurement]]`, `[estimator]`,
//! the LQR weights of `[controller]` and the torque disturbance of `[plant]` (every key in the
//! README, "Output feedback").

use super::file::{ControllerTable, MeasurementTable, PlantTable, finite_non_negative};
use super::{Ctx, Estimation, EstimatorKind, LqrWeights, ScenarioError, ScenarioFile};
use flexarm_dynamics::Arm;
use flexarm_estimate::{LqrLaw, Measurement, MeasurementKind};

/// σ_w of `estimator.process_noise` when not given (ft·lb): a thirtieth of the paper's peak
/// torque of about 3 ft·lb, enough that the filter follows a plant that is not its model.
pub const DEFAULT_PROCESS_NOISE: f64 = 0.1;

/// `estimator.radius` of a Luenberger observer when not given: every eigenvalue of its error
/// dynamics inside |λ| ≤ 0.99 (at 1 kHz an error decaying at least as e^(−10 t)).
pub const DEFAULT_OBSERVER_RADIUS: f64 = 0.99;

/// The largest `measurement.noise_std` (its square must be a finite variance).
pub const MAX_NOISE_STD: f64 = 1e100;

/// The `[[measurement]]` entries and the `[estimator]` of `file`, checked against the arms
/// (`lengths`: the controller's and the plant's L; a gauge must lie on both).
pub(crate) fn estimation(
    ctx: &Ctx<'_>,
    file: &ScenarioFile,
    lengths: [f64; 2],
) -> Result<Option<Estimation>, ScenarioError> {
    let (tables, estimator) = match (&file.measurement, &file.estimator) {
        (None, None) => return Ok(None),
        (Some(m), Some(e)) => (m, e),
        (Some(_), None) => {
            return Err(ctx.invalid(
                "measurement",
                "(given)",
                "readings need an [estimator] table (kind = \"kalman\", \"ekf\" or \"luenberger\"): the laws read a state",
            ))
        }
        (None, Some(_)) => {
            return Err(ctx.invalid(
                "estimator",
                "(given)",
                "an estimator needs at least one [[measurement]] entry",
            ))
        }
    };
    if tables.is_empty() {
        return Err(ctx.invalid(
            "measurement",
            "(an empty array)",
            "an estimator needs at least one [[measurement]] entry",
        ));
    }
    if file.sensor.is_some() {
        return Err(ctx.invalid(
            "sensor",
            "(a table)",
            "the [sensor] table (a noisy state) cannot be combined with [[measurement]]: give each reading its noise_std, delay_samples and counts_per_rev there",
        ));
    }
    let kind = match estimator.kind.as_deref().unwrap_or("kalman") {
        k @ ("kalman" | "ekf") => {
            if let Some(r) = estimator.radius {
                return Err(ctx.invalid("estimator.radius", r, "only for kind = \"luenberger\""));
            }
            let process_noise = estimator.process_noise.unwrap_or(DEFAULT_PROCESS_NOISE);
            if !(process_noise.is_finite() && process_noise > 0.0) {
                return Err(ctx.invalid(
                    "estimator.process_noise",
                    process_noise,
                    "must be finite and > 0 (ft·lb)",
                ));
            }
            if k == "kalman" {
                EstimatorKind::Kalman { process_noise }
            } else {
                EstimatorKind::Ekf { process_noise }
            }
        }
        "luenberger" => {
            if let Some(p) = estimator.process_noise {
                return Err(ctx.invalid(
                    "estimator.process_noise",
                    p,
                    "only for kind = \"kalman\" or \"ekf\"",
                ));
            }
            let radius = estimator.radius.unwrap_or(DEFAULT_OBSERVER_RADIUS);
            if !(radius > 0.0 && radius <= 1.0) {
                return Err(ctx.invalid("estimator.radius", radius, "must lie in (0, 1]"));
            }
            EstimatorKind::Luenberger { radius }
        }
        other => {
            return Err(ctx.invalid(
                "estimator.kind",
                format!("{other:?}"),
                "expected \"kalman\", \"ekf\" or \"luenberger\"",
            ));
        }
    };
    let mut measurements = Vec::with_capacity(tables.len());
    let mut noise_seeds = Vec::with_capacity(tables.len());
    for (i, t) in tables.iter().enumerate() {
        let (m, seed) = measurement(ctx, i, t, lengths)?;
        // A Kalman filter divides by each reading's variance.
        if !matches!(kind, EstimatorKind::Luenberger { .. }) && m.variance() == 0.0 {
            return Err(ctx.invalid(
                &format!("measurement[{i}].noise_std"),
                m.noise_std,
                "must be > 0 for a Kalman filter or an EKF (R = diag(noise_std² + q²/12) must be positive definite; an encoder's counts_per_rev gives q)",
            ));
        }
        measurements.push(m);
        noise_seeds.push(seed);
    }
    Ok(Some(Estimation {
        measurements,
        noise_seeds,
        estimator: kind,
    }))
}

/// Entry `i` of `[[measurement]]` and its noise seed (default: i).
fn measurement(
    ctx: &Ctx<'_>,
    i: usize,
    t: &MeasurementTable,
    lengths: [f64; 2],
) -> Result<(Measurement, u64), ScenarioError> {
    let key = |k: &str| format!("measurement[{i}].{k}");
    const KINDS: &str =
        "\"encoder\", \"tachometer\", \"strain\", \"tip-accelerometer\" or \"tip-angle\"";
    let name = t
        .kind
        .as_deref()
        .ok_or_else(|| ctx.invalid(&key("kind"), "(missing)", format!("required: {KINDS}")))?;
    // The kind first: the other keys' checks depend on it.
    let kind = match name {
        "encoder" => MeasurementKind::Encoder {
            counts_per_rev: t
                .counts_per_rev
                .map(|c| ctx.int_in(&key("counts_per_rev"), c, 1..=1 << 48, "1..=2^48"))
                .transpose()?
                .map(|c| c as u64),
        },
        "tachometer" => MeasurementKind::Tachometer,
        "strain" => {
            let x = t.position.ok_or_else(|| {
                ctx.invalid(
                    &key("position"),
                    "(missing)",
                    "required for kind = \"strain\" (length from the hub)",
                )
            })?;
            let l = lengths[0].min(lengths[1]);
            if !(x.is_finite() && x >= 0.0 && x < l) {
                return Err(ctx.invalid(
                    &key("position"),
                    x,
                    format!(
                        "must lie in [0, L) = [0, {l}) (on the controller's and the plant's link)"
                    ),
                ));
            }
            MeasurementKind::Strain { position: x }
        }
        "tip-accelerometer" => MeasurementKind::TipAccelerometer,
        "tip-angle" => MeasurementKind::TipAngle,
        other => {
            return Err(ctx.invalid(
                &key("kind"),
                format!("{other:?}"),
                format!("expected {KINDS}"),
            ));
        }
    };
    if let (Some(c), false) = (t.counts_per_rev, name == "encoder") {
        return Err(ctx.invalid(&key("counts_per_rev"), c, "only for kind = \"encoder\""));
    }
    if let (Some(x), false) = (t.position, name == "strain") {
        return Err(ctx.invalid(&key("position"), x, "only for kind = \"strain\""));
    }
    let mut m = Measurement::new(kind);
    if let Some(s) = t.noise_std {
        m.noise_std = finite_non_negative(ctx, &key("noise_std"), s)?;
        // Its square is the filter's R: it must be finite too.
        if s > MAX_NOISE_STD {
            return Err(ctx.invalid(
                &key("noise_std"),
                s,
                format!("must be at most {MAX_NOISE_STD:e} (its square is the filter's measurement variance)"),
            ));
        }
    }
    if let Some(d) = t.delay_samples {
        m.delay_samples =
            ctx.int_in(&key("delay_samples"), d, 0..=1_000_000, "0..=1000000")? as usize;
    }
    if let Some(k) = t.every {
        m.every = ctx.int_in(&key("every"), k, 1..=1_000_000, "1..=1000000")? as usize;
    }
    let seed = match t.noise_seed {
        None => i as u64,
        Some(s) => ctx.int_in(&key("noise_seed"), s, 0..=i64::MAX, "0..=2^63-1")? as u64,
    };
    Ok((m, seed))
}

/// The LQR weights of `[controller]` for `kind = "lqr"` on an arm of `arm.modes()` modes
/// (defaults [`LqrLaw::default_q`] and [`LqrLaw::DEFAULT_R`]); `None`, and `q`, `r` refused,
/// for the other laws.
pub(crate) fn lqr_weights(
    ctx: &Ctx<'_>,
    c: &ControllerTable,
    is_lqr: bool,
    arm: &Arm,
) -> Result<Option<LqrWeights>, ScenarioError> {
    if !is_lqr {
        if c.q.is_some() {
            return Err(ctx.invalid("controller.q", "(given)", "only for kind = \"lqr\""));
        }
        if let Some(r) = c.r {
            return Err(ctx.invalid("controller.r", r, "only for kind = \"lqr\""));
        }
        return Ok(None);
    }
    let n = 2 * arm.modes() + 2;
    let q = match &c.q {
        None => LqrLaw::default_q(arm.modes()),
        Some(q) => {
            if q.len() != n {
                return Err(ctx.invalid(
                    "controller.q",
                    format!("an array of {} entries", q.len()),
                    format!("needs 2 arm.modes + 2 = {n} weights, in the state order (theta, delta_1.., theta_dot, delta_dot_1..)"),
                ));
            }
            ctx.entries(
                "controller.q",
                q,
                |v| v.is_finite() && v >= 0.0,
                "every weight must be finite and >= 0",
            )?;
            q.clone()
        }
    };
    let r = c.r.unwrap_or(LqrLaw::DEFAULT_R);
    if !(r.is_finite() && r > 0.0) {
        return Err(ctx.invalid("controller.r", r, "must be finite and > 0"));
    }
    Ok(Some(LqrWeights { q, r }))
}

/// The torque disturbance of `[plant]`: (σ, seed) when `torque_noise_std` is given.
pub(crate) fn torque_noise(
    ctx: &Ctx<'_>,
    plant: Option<&PlantTable>,
) -> Result<Option<(f64, u64)>, ScenarioError> {
    let Some(p) = plant else {
        return Ok(None);
    };
    match (p.torque_noise_std, p.torque_noise_seed) {
        (None, None) => Ok(None),
        (None, Some(s)) => Err(ctx.invalid(
            "plant.torque_noise_seed",
            s,
            "only with plant.torque_noise_std",
        )),
        (Some(std), seed) => {
            let std = finite_non_negative(ctx, "plant.torque_noise_std", std)?;
            let seed = match seed {
                None => 0,
                Some(s) => {
                    ctx.int_in("plant.torque_noise_seed", s, 0..=i64::MAX, "0..=2^63-1")? as u64
                }
            };
            Ok(Some((std, seed)))
        }
    }
}
