//! The deflection generator of the open-loop joint inversion (paper §3.1).

use crate::{ControlError, Trajectory};
use flexarm_dynamics::{FlexibleArm, Scalar};
use nalgebra::DVector;
use ode_solvers::continuous_output_model::ContinuousOutputModel;
use ode_solvers::{Dopri5, OutputType, System};

/// Memory the generator's dense output may take, which bounds its step budget (see
/// [`DeflectionGenerator::max_steps`]).
const DENSE_OUTPUT_BUDGET_BYTES: f64 = 1024.0 * 1024.0 * 1024.0;

/// Approximate heap bytes of one step of ode_solvers' continuous output for m modes: five
/// vectors of 2m f64 plus their headers and the interval record.
fn dense_bytes_per_step(m: usize) -> f64 {
    300.0 + 80.0 * m as f64
}

/// Integrated offline: the linear time-varying system
/// δ̈ = −B₂₂⁻¹[B₁₂ θ̈_d + n₂(θ̇_d, δ) + Kδ + F̃δ̇] (paper §3.1, F̃ = F if damping is compensated,
/// else 0), i.e. [δ̇; δ̈] = [0 I; A₂₁(θ̇_d) A₂₂][δ; δ̇] + [0; b₂(θ̈_d)] with
/// A₂₁ = −B₂₂⁻¹[K − M_L θ̇_d² Φ_eΦ_eᵀ], A₂₂ = −B₂₂⁻¹F̃, b₂ = −B₂₂⁻¹B₁₂θ̈_d — by ode_solvers'
/// Dopri5 (rtol 1e-10, atol 1e-12, otherwise the solver's default parameters) with its
/// continuous output, so (δ_d(t), δ̇_d(t)) can be read at any sample time. The solver's step
/// budget grows with the horizon and the model's fastest mode (see
/// [`DeflectionGenerator::max_steps`]), so horizons of many minutes integrate; the dense
/// output takes about (300 + 80m) bytes per step (≈ 300 MB for 600 s of the paper's arm).
///
/// Refused as unstable when, anywhere on the horizon, centrifugal softening makes
/// K − M_L θ̇_d² Φ_eΦ_eᵀ indefinite (1 − M_L θ̇_d² Φ_eᵀK⁻¹Φ_e ≤ 0: the frozen-time generator has
/// a real positive eigenvalue), or when the integrated tip deflection Φ_eᵀδ_d exceeds L.
#[derive(Debug, Clone)]
pub struct DeflectionGenerator {
    m: usize,
    horizon: f64,
    dense: ContinuousOutputModel<f64, DVector<f64>>,
    first: DVector<f64>,
    last: DVector<f64>,
    /// Right-hand-side evaluations used.
    pub rhs_evaluations: u32,
    /// Accepted solver steps.
    pub steps: u32,
}

struct GeneratorSystem<'a> {
    model: &'a FlexibleArm<f64>,
    trajectory: &'a dyn Trajectory<f64>,
    damping: DVector<f64>,
}

impl System<f64, DVector<f64>> for GeneratorSystem<'_> {
    fn system(&self, t: f64, y: &DVector<f64>, dy: &mut DVector<f64>) {
        let m = self.model.modes();
        let r = self.trajectory.sample(t);
        let phi = self.model.tip_values();
        let k = self.model.stiffness();
        let ml = self.model.arm().beam().payload_mass();
        let w: f64 = (0..m).map(|i| phi[i] * y[i]).sum();
        let v: Vec<f64> = (0..m)
            .map(|i| {
                -ml * r.y_dot * r.y_dot * w * phi[i] + k[i] * y[i] + self.damping[i] * y[m + i]
            })
            .collect();
        let s = self.model.b22_solve(&v);
        let g = self.model.b22_inv_b12();
        for i in 0..m {
            dy[i] = y[m + i];
            dy[m + i] = -g[i] * r.y_ddot - s[i];
        }
    }
}

impl DeflectionGenerator {
    /// The step budget of the integration on [0, `horizon`] for `model`:
    /// ⌈horizon · 5000 · max(1, ω_max/100)⌉, capped so that the dense output stays within
    /// 1 GiB (≈ (300 + 80m) bytes per step), but never below ode_solvers' default of 100 000.
    ///
    /// Dopri5 at rtol 1e-10 takes about 12 steps per radian of the fastest mode (≈ 1100 steps
    /// per second for the paper's arm, ω₂ ≈ 90 rad/s); 5000 steps per second per 100 rad/s is
    /// a fourfold margin. ω_max = max_i (√(k_i/B₂₂,ii) + f_i/B₂₂,ii) is the Rayleigh-quotient
    /// estimate of the fastest frozen-time eigenvalue (centrifugal softening only lowers it).
    /// 100 000 is ode_solvers' default, so short horizons integrate exactly as before.
    pub fn max_steps(model: &FlexibleArm<f64>, horizon: f64) -> u32 {
        let (k, f, b22) = (model.stiffness(), model.damping(), model.b22());
        let omega_max = (0..model.modes())
            .map(|i| (k[i] / b22[(i, i)]).sqrt() + f[i] / b22[(i, i)])
            .filter(|w| w.is_finite())
            .fold(0.0f64, f64::max);
        let wanted = (horizon * 5000.0 * (omega_max / 100.0).max(1.0)).ceil();
        let cap = (DENSE_OUTPUT_BUDGET_BYTES / dense_bytes_per_step(model.modes())).floor();
        // Never below ode_solvers' default, so that no model integrates less than before.
        let steps = wanted.min(cap).max(100_000.0).min(u32::MAX as f64);
        if steps.is_nan() {
            100_000
        } else {
            steps as u32
        }
    }

    /// Integrates the generator for `trajectory` on [0, `horizon`] from (δ(0), δ̇(0)).
    ///
    /// # Errors
    /// [`ControlError::DimensionMismatch`] / [`ControlError::InvalidParameter`] for
    /// inconsistent or non-finite initial values and horizons,
    /// [`ControlError::UnstableGenerator`] (see the type's docs), and
    /// [`ControlError::GeneratorFailed`] with the horizon and step budget when the solver does
    /// not reach the horizon within [`DeflectionGenerator::max_steps`] steps.
    pub fn new(
        model: &FlexibleArm<f64>,
        trajectory: &dyn Trajectory<f64>,
        delta0: &[f64],
        delta_dot0: &[f64],
        horizon: f64,
        compensate_damping: bool,
    ) -> Result<Self, ControlError> {
        let m = model.modes();
        for (what, v) in [("delta0", delta0.len()), ("delta_dot0", delta_dot0.len())] {
            if v != m {
                return Err(ControlError::DimensionMismatch {
                    what,
                    expected: m,
                    got: v,
                });
            }
        }
        if !(horizon.is_finite() && horizon > 0.0) {
            return Err(ControlError::InvalidParameter {
                name: "horizon",
                value: horizon,
                reason: "must be finite and > 0",
            });
        }
        for (i, v) in delta0.iter().chain(delta_dot0).enumerate() {
            if !v.is_finite() {
                return Err(ControlError::InvalidParameter {
                    name: if i < m { "delta0" } else { "delta_dot0" },
                    value: *v,
                    reason: "must be finite",
                });
            }
        }
        let phi = model.tip_values();
        let k = model.stiffness();
        let ml = model.arm().beam().payload_mass();
        let flex: f64 = (0..m).map(|i| phi[i] * phi[i] / k[i]).sum();
        // The checks look at the trajectory and at δ_d every millisecond (at least 4000 points,
        // at most 10⁶): negligible next to the integration, which needs ~1000 steps per second.
        let samples = ((horizon * 1000.0).ceil() as usize).clamp(4000, 1_000_000);
        for s in 0..=samples {
            let t = horizon * s as f64 / samples as f64;
            let td = trajectory.sample(t).y_dot;
            if 1.0 - ml * td * td * flex <= 0.0 {
                return Err(ControlError::UnstableGenerator {
                    t,
                    reason: format!(
                        "centrifugal softening: K - M_L theta_dot_d^2 Phi_e Phi_e^T is indefinite at theta_dot_d = {td}"
                    ),
                });
            }
        }
        let damping = if compensate_damping {
            model.damping().clone()
        } else {
            DVector::zeros(m)
        };
        let mut y0 = DVector::zeros(2 * m);
        for i in 0..m {
            y0[i] = delta0[i];
            y0[m + i] = delta_dot0[i];
        }
        let first = y0.clone();
        if m == 0 {
            return Ok(Self {
                m,
                horizon,
                dense: ContinuousOutputModel::default(),
                last: first.clone(),
                first,
                rhs_evaluations: 0,
                steps: 0,
            });
        }
        let system = GeneratorSystem {
            model,
            trajectory,
            damping,
        };
        let max_steps = Self::max_steps(model, horizon);
        // Exactly the parameters of `Dopri5::new` (safety factor 0.9, β = 0.04, step factors
        // in [0.2, 10], h_max = the horizon, automatic initial step, stiffness test every 1000
        // steps, dense output), except the step budget.
        let mut solver = Dopri5::from_param(
            system,
            0.0,
            horizon,
            horizon / 1000.0,
            y0,
            1e-10,
            1e-12,
            0.9,
            0.04,
            0.2,
            10.0,
            horizon,
            0.0,
            max_steps,
            1000,
            OutputType::Dense,
        );
        let mut dense = ContinuousOutputModel::default();
        let failed = |stopped_at: Option<f64>, reason: String| ControlError::GeneratorFailed {
            horizon,
            max_steps,
            stopped_at,
            reason,
        };
        let stats = solver
            .integrate_with_continuous_output_model(&mut dense)
            .map_err(|e| {
                use ode_solvers::dop_shared::IntegrationError as E;
                let at = match &e {
                    E::MaxNumStepReached { x, .. }
                    | E::StepSizeUnderflow { x }
                    | E::StiffnessDetected { x } => Some(*x),
                };
                failed(at, e.to_string())
            })?;
        let length = model.arm().beam().length();
        let mut last = first.clone();
        for s in 0..=samples {
            // The held final state is read at horizon · 4000 / 4000, the time it has always
            // been read at (equal to the horizon up to an ulp), whatever the sample count.
            let t = if s == samples {
                horizon * 4000.0 / 4000.0
            } else {
                horizon * s as f64 / samples as f64
            };
            let y = dense
                .evaluate(t)
                .ok_or_else(|| failed(None, format!("no dense output at t = {t}")))?;
            let w: f64 = (0..m).map(|i| phi[i] * y[i]).sum();
            if !w.is_finite() || w.abs() > length || y.iter().any(|v| !v.is_finite()) {
                return Err(ControlError::UnstableGenerator {
                    t,
                    reason: format!(
                        "tip deflection Phi_e^T delta_d = {w} exceeds the link length {length}"
                    ),
                });
            }
            last = y;
        }
        Ok(Self {
            m,
            horizon,
            dense,
            first,
            last,
            rhs_evaluations: stats.num_eval,
            steps: stats.accepted_steps,
        })
    }

    /// (δ_d(t), δ̇_d(t)); the initial state before 0, the last one after the horizon.
    ///
    /// # Errors
    /// [`ControlError::InvalidParameter`] (`t`) for a non-finite t.
    pub fn sample(&self, t: f64) -> Result<(Vec<f64>, Vec<f64>), ControlError> {
        if !t.is_finite() {
            return Err(ControlError::InvalidParameter {
                name: "t",
                value: t,
                reason: "must be finite",
            });
        }
        let (mut d, mut dd) = (vec![0.0; self.m], vec![0.0; self.m]);
        self.sample_into(t, &mut d, &mut dd);
        Ok((d, dd))
    }

    /// Writes (δ_d(t), δ̇_d(t)) into the buffers (m entries each); NaN for a non-finite t
    /// (never a panic: the hot path of the open-loop law). Evaluating ode_solvers'
    /// continuous output allocates one vector per call (the crate returns an owned vector);
    /// nothing else here allocates.
    pub(crate) fn sample_into<T: Scalar>(&self, t: T, delta: &mut [T], delta_dot: &mut [T]) {
        let tf: f64 = t.to_subset_unchecked();
        let m = self.m;
        if !tf.is_finite() {
            let nan = flexarm_dynamics::cast::<T>(f64::NAN);
            delta[..m].fill(nan);
            delta_dot[..m].fill(nan);
            return;
        }
        let write = |y: &DVector<f64>, delta: &mut [T], delta_dot: &mut [T]| {
            for i in 0..m {
                delta[i] = flexarm_dynamics::cast::<T>(y[i]);
                delta_dot[i] = flexarm_dynamics::cast::<T>(y[m + i]);
            }
        };
        if m == 0 || tf <= 0.0 {
            write(&self.first, delta, delta_dot);
        } else if tf >= self.horizon {
            write(&self.last, delta, delta_dot);
        } else {
            match self.dense.evaluate(tf) {
                Some(y) => write(&y, delta, delta_dot),
                None => write(&self.last, delta, delta_dot),
            }
        }
    }

    /// The integration horizon (s).
    pub fn horizon(&self) -> f64 {
        self.horizon
    }
}
