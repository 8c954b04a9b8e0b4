//! `[trajectory] shaper = "zv" | "zvd" | "ei"`: the reference convolved with an input shaper
//! designed on the vibration the scenario's law leaves in its controller model.
//!
//! Which modes: for the inversion laws, the zero dynamics of their output (for the joint laws
//! y = θ, whose zero dynamics are the clamped-mass modes; for point inversion y(η)); for PD
//! and PD + feedforward, the flexible pairs of the linearized closed loop A + BK, K the PD
//! gain b̂(k_p, k_v) on (θ, θ̇). The `shaper_modes` lowest oscillatory pairs (ζ < 0.9, which
//! leaves out PD's critically damped rigid pair) are shaped, each by its ω = |λ| and
//! ζ = −Re λ/|λ|.

use super::file::{Ctx, TrajectoryTable};
use super::{ControllerKind, ScenarioError, ScenarioTrajectory};
use flexarm_control::{ControlError, Gains, Shaper, ShaperKind};
use flexarm_dynamics::nalgebra::Complex;
use flexarm_dynamics::{Arm, FlexibleArm};

/// The shaper of the `[trajectory]` table, if any, for `kind` on the controller model `nominal`.
pub(super) fn shaper(
    ctx: &Ctx<'_>,
    t: &TrajectoryTable,
    nominal: &Arm,
    kind: &ControllerKind,
    gains: Gains,
) -> Result<Option<Shaper>, ScenarioError> {
    let Some(name) = t.shaper.as_deref() else {
        for (key, set) in [
            ("trajectory.shaper_modes", t.shaper_modes.is_some()),
            ("trajectory.shaper_vtol", t.shaper_vtol.is_some()),
        ] {
            if set {
                return Err(ctx.invalid(key, "(given)", "only with trajectory.shaper"));
            }
        }
        return Ok(None);
    };
    let shaper_kind = match name {
        "zv" => ShaperKind::Zv,
        "zvd" => ShaperKind::Zvd,
        "ei" => ShaperKind::Ei {
            vtol: t.shaper_vtol.unwrap_or(0.05),
        },
        other => {
            return Err(ctx.invalid(
                "trajectory.shaper",
                format!("{other:?}"),
                "expected \"zv\", \"zvd\" or \"ei\"",
            ));
        }
    };
    if let (Some(v), false) = (t.shaper_vtol, matches!(shaper_kind, ShaperKind::Ei { .. })) {
        return Err(ctx.invalid("trajectory.shaper_vtol", v, "only for shaper = \"ei\""));
    }
    let count = ctx.int_in(
        "trajectory.shaper_modes",
        t.shaper_modes.unwrap_or(1),
        1..=8,
        "1..=8",
    )? as usize;
    let model = FlexibleArm::<f64>::new(nominal)
        .map_err(|e| ctx.invalid("trajectory.shaper", format!("{name:?}"), e))?;
    let eigenvalues = vibration(&model, kind, gains)
        .map_err(|e| ctx.invalid("trajectory.shaper", format!("{name:?}"), e))?;
    let mut pairs: Vec<(f64, f64)> = eigenvalues
        .iter()
        .filter(|l| l.im > 0.0)
        .map(|l| (l.norm(), -l.re / l.norm()))
        // An undamped model's eigenvalues carry real parts of round-off size and either sign.
        .map(|(w, zeta)| (w, if zeta.abs() < 1e-9 { 0.0 } else { zeta }))
        .filter(|&(_, zeta)| zeta < 0.9)
        .collect();
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
    if pairs.len() < count {
        return Err(ctx.invalid(
            "trajectory.shaper_modes",
            count,
            format!(
                "the law leaves {} oscillatory mode(s) in its {}-mode model",
                pairs.len(),
                model.modes()
            ),
        ));
    }
    Shaper::for_modes(shaper_kind, &pairs[..count])
        .map(Some)
        .map_err(|e| match e {
            // The one parameter of the design the file gives itself; the frequencies and
            // damping ratios come from the model, so the shaper as a whole is to blame for them.
            ControlError::InvalidParameter {
                name: "shaper vtol",
                value,
                reason,
            } => ctx.invalid("trajectory.shaper_vtol", value, reason),
            other => ctx.invalid("trajectory.shaper", format!("{name:?}"), other),
        })
}

/// The eigenvalues of the vibration `kind` leaves in `model` (see the module docs).
fn vibration(
    model: &FlexibleArm<f64>,
    kind: &ControllerKind,
    gains: Gains,
) -> Result<Vec<Complex<f64>>, String> {
    let zeros = |eta: f64| {
        model
            .zero_dynamics(eta)
            .map(|z| z.eigenvalues)
            .map_err(|e| e.to_string())
    };
    match kind {
        ControllerKind::JointInversion | ControllerKind::JointInversionOpenLoop => zeros(0.0),
        ControllerKind::PointInversion { eta } | ControllerKind::StableInversion { eta, .. } => {
            zeros(*eta)
        }
        ControllerKind::Pd | ControllerKind::PdFeedforward => {
            let lin = model.linearize(0.0).map_err(|e| e.to_string())?;
            let n = lin.a.nrows();
            let m = n / 2 - 1;
            let b_hat = model.b11(&vec![0.0; m]);
            let mut a = lin.a.clone();
            // u = −b̂(k_p θ + k_v θ̇) at rest.
            for i in 0..n {
                a[(i, 0)] -= lin.b[i] * b_hat * gains.kp();
                a[(i, m + 1)] -= lin.b[i] * b_hat * gains.kv();
            }
            flexarm_dynamics::linalg::complex_eigenvalues(&a).ok_or_else(|| {
                "the closed loop's eigenvalues cannot be computed in f64 (an entry is not finite or the QR iteration does not converge: the arm's parameters are too extreme)".into()
            })
        }
        ControllerKind::None => Err("no law to shape for (controller kind \"none\")".into()),
        ControllerKind::Lqr => Err(
            "no shaper design for kind \"lqr\" (its closed loop is set by the weights q and r)"
                .into(),
        ),
    }
}

/// The scenario's reference, shaped if a shaper is given.
pub(super) fn apply(trajectory: ScenarioTrajectory, shaper: Option<Shaper>) -> ScenarioTrajectory {
    match shaper {
        Some(s) => ScenarioTrajectory::Shaped(Box::new(s.shape(trajectory))),
        None => trajectory,
    }
}
