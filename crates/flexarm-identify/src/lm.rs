//! A Levenberg–Marquardt least-squares solver with box bounds.
//!
//! Written here rather than taken from a crate. argmin has no Levenberg–Marquardt solver
//! (Gauss–Newton only; a request for one is open there). The `levenberg-marquardt` crate (0.15, a
//! MINPACK port, on nalgebra 0.34 like the workspace) has no bounds, and it ends the whole
//! minimization when the residuals cannot be evaluated, where we need a rejected step (a
//! simulation that diverges for a trial point is routine in identification). Our problems
//! are small (P ≤ 6 parameters, N ≤ 20 000 residuals), so a MINPACK-style implementation is
//! short.
//!
//! `flexarm-modes` has a second Levenberg–Marquardt: the projected, two-parameter refinement in
//! its `identify`, which fits the payload (M, J) to the modal figures. It cannot use this one,
//! because the modes crate sits below this crate in the dependency graph. Moving this solver
//! down into the modes crate would not help either: that fit is a 2 × 2 problem with an active
//! set on J = 0, and its iteration fixes the reported identification of the benchmark arm.

use crate::error::check_finite_nonnegative;
use crate::{Evaluation, IdentifyError, LeastSquares};
use nalgebra::{DMatrix, DVector};

/// The smallest and largest damping λ. Below the floor a rank-deficient Jacobian would let
/// rounding send the step far along its null space; above the ceiling no step can help.
const LAMBDA_MIN: f64 = 1e-12;
const LAMBDA_MAX: f64 = 1e16;

/// A step is accepted when its actual cost reduction is at least this fraction of the
/// reduction the linear model predicts.
const ACCEPT_RATIO: f64 = 1e-4;

/// The stopping tolerances of [`LevenbergMarquardt`], all relative.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerances {
    /// Stop when an accepted step reduces the cost C by at most `cost` · C, and the linear
    /// model predicted no more (MINPACK's `ftol`).
    pub cost: f64,
    /// Stop when a step δ is small relative to the parameters, ‖δ‖_D ≤ step · (‖p‖_D + step),
    /// in the scaled norm ‖x‖_D = √(Σ d_i x_i²) with d_i = (JᵀJ)_ii (MINPACK's `xtol`).
    pub step: f64,
    /// Stop when the gradient is orthogonal to the residuals to within `gradient`: the largest
    /// |(Jᵀr)_i| / (‖J_i‖ ‖r‖) over the free parameters, the cosine of the angle between r and
    /// column i of J (MINPACK's `gtol`).
    pub gradient: f64,
}

impl Default for Tolerances {
    /// `cost` 10⁻¹², `step` 10⁻¹⁰, `gradient` 10⁻¹⁰.
    fn default() -> Self {
        Self {
            cost: 1e-12,
            step: 1e-10,
            gradient: 1e-10,
        }
    }
}

/// Why [`LevenbergMarquardt::minimize`] stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Termination {
    /// The cost fell by at most [`Tolerances::cost`] (relative) in the last step. Converged.
    CostReduction,
    /// The step was at most [`Tolerances::step`] (relative). Converged.
    StepSize,
    /// The gradient was orthogonal to the residuals to within [`Tolerances::gradient`], or every
    /// parameter sits at a bound the gradient pushes against. Converged.
    Gradient,
    /// The residuals are exactly zero. Converged.
    ZeroResidual,
    /// The iteration limit was reached. Not converged.
    MaxIterations,
    /// The damping reached its ceiling without a step reducing the cost (or evaluating): the
    /// residuals are too noisy or fail all around the point. Not converged.
    DampingLimit,
}

impl Termination {
    /// Whether this ends a converged fit.
    pub fn is_converged(self) -> bool {
        !matches!(self, Self::MaxIterations | Self::DampingLimit)
    }
}

impl std::fmt::Display for Termination {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::CostReduction => "relative cost reduction below tolerance",
            Self::StepSize => "relative step size below tolerance",
            Self::Gradient => "gradient orthogonal to the residuals within tolerance",
            Self::ZeroResidual => "residuals are zero",
            Self::MaxIterations => "iteration limit reached",
            Self::DampingLimit => "damping limit reached: no step reduced the cost",
        })
    }
}

/// The result of a fit.
#[derive(Debug, Clone, PartialEq)]
pub struct Fit {
    /// The parameters found.
    pub parameters: Vec<f64>,
    /// The cost ½ ‖r‖² there.
    pub cost: f64,
    /// The residuals r there.
    pub residuals: DVector<f64>,
    /// The Jacobian ∂r/∂p there (for [`crate::UncertaintyOptions::analyze`]).
    pub jacobian: DMatrix<f64>,
    /// For each parameter, whether it is at one of its bounds. The covariance of a parameter
    /// at an active bound describes the unconstrained problem only.
    pub at_bound: Vec<bool>,
    /// Iterations (Jacobians used to compute a step).
    pub iterations: usize,
    /// Evaluations of the residuals, failed ones included.
    pub evaluations: usize,
    /// Evaluations that failed (returned an error or non-finite values) and were rejected.
    pub failed_evaluations: usize,
    /// Whether the fit converged ([`Termination::is_converged`] of `termination`).
    pub converged: bool,
    /// Why it stopped.
    pub termination: Termination,
}

impl Fit {
    /// The RMS of the weighted residuals, √(2 C / N).
    pub fn residual_rms(&self) -> f64 {
        (2.0 * self.cost / self.residuals.len().max(1) as f64).sqrt()
    }
}

/// A Levenberg–Marquardt solver for box-bounded least squares, min ½ ‖r(p)‖² subject to
/// l ≤ p ≤ u.
///
/// Each iteration solves the damped Gauss–Newton system with Marquardt's diagonal scaling,
/// (JᵀJ + λ D) δ = −Jᵀr with D = diag(JᵀJ), not through the normal equations but as the
/// least-squares problem [J; √(λD)] δ ≈ [−r; 0], by a QR factorization of J (once per
/// iteration) and of the small stacked matrix [R; √(λD)] (once per λ). Parameters at a bound
/// that the gradient pushes against are held fixed for the step (the active set), the step is
/// projected onto the box, and it is accepted when the actual cost reduction is a fair share of
/// the reduction predicted by the linearization; λ then shrinks (Nielsen's rule), otherwise
/// it grows. A residual evaluation that fails counts as a rejected step, except at the start
/// point, where it is an error.
///
/// ```
/// use flexarm_identify::{FiniteDifferences, LevenbergMarquardt};
/// use nalgebra::DVector;
/// // Rosenbrock's function as residuals (10 (y − x²), 1 − x), minimum at (1, 1).
/// let mut rosenbrock = FiniteDifferences::new(2, |p: &[f64]| {
///     Ok(DVector::from_vec(vec![10.0 * (p[1] - p[0] * p[0]), 1.0 - p[0]]))
/// });
/// let fit = LevenbergMarquardt::new()
///     .max_iterations(200)
///     .upper_bounds(vec![0.5, f64::INFINITY])
///     .minimize(&mut rosenbrock, &[-1.2, 1.0])?;
/// assert!(fit.converged);
/// assert_eq!(fit.parameters[0], 0.5); // the bound x ≤ 0.5 is active
/// assert!((fit.parameters[1] - 0.25).abs() < 1e-8);
/// # Ok::<(), flexarm_identify::IdentifyError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct LevenbergMarquardt {
    max_iterations: usize,
    tolerances: Tolerances,
    lower: Option<Vec<f64>>,
    upper: Option<Vec<f64>>,
    initial_damping: f64,
    trial_jacobian: bool,
}

impl Default for LevenbergMarquardt {
    fn default() -> Self {
        Self::new()
    }
}

impl LevenbergMarquardt {
    /// A solver with 100 iterations at most, the default [`Tolerances`], no bounds and an
    /// initial damping λ₀ = 10⁻³.
    pub fn new() -> Self {
        Self {
            max_iterations: 100,
            tolerances: Tolerances::default(),
            lower: None,
            upper: None,
            initial_damping: 1e-3,
            trial_jacobian: true,
        }
    }

    /// The most iterations (Jacobian evaluations used for a step).
    pub fn max_iterations(mut self, iterations: usize) -> Self {
        self.max_iterations = iterations;
        self
    }

    /// The stopping tolerances.
    pub fn tolerances(mut self, tolerances: Tolerances) -> Self {
        self.tolerances = tolerances;
        self
    }

    /// Lower bounds l (one per parameter; −∞ for none).
    pub fn lower_bounds(mut self, lower: impl Into<Vec<f64>>) -> Self {
        self.lower = Some(lower.into());
        self
    }

    /// Upper bounds u (one per parameter; +∞ for none).
    pub fn upper_bounds(mut self, upper: impl Into<Vec<f64>>) -> Self {
        self.upper = Some(upper.into());
        self
    }

    /// The initial damping λ₀ (relative to diag(JᵀJ); default 10⁻³). Larger values start with
    /// shorter, gradient-like steps.
    pub fn initial_damping(mut self, lambda: f64) -> Self {
        self.initial_damping = lambda;
        self
    }

    /// Whether trial points are evaluated with their Jacobian (default `true`), which an
    /// accepted step then reuses. With `false` a trial evaluates the residuals only and an
    /// accepted step evaluates again with the Jacobian: cheaper when many steps are rejected.
    pub fn trial_jacobian(mut self, with_jacobian: bool) -> Self {
        self.trial_jacobian = with_jacobian;
        self
    }

    /// Minimizes ½ ‖r(p)‖² from `p0` (projected onto the bounds first).
    ///
    /// # Errors
    /// Invalid settings or bounds, `p0` of the wrong length or not finite, residuals
    /// that cannot be evaluated at the start point ([`IdentifyError::StartFailed`]), and a
    /// problem that returns residuals of varying length or no Jacobian when asked for one. A
    /// fit that stops without converging is not an error: see [`Fit::converged`].
    pub fn minimize<P: LeastSquares + ?Sized>(
        &self,
        problem: &mut P,
        p0: &[f64],
    ) -> Result<Fit, IdentifyError> {
        let n = problem.parameters();
        if n == 0 {
            return Err(IdentifyError::InvalidParameter {
                name: "parameters",
                value: 0.0,
                reason: "a problem needs at least one parameter",
            });
        }
        let (lower, upper) = self.validate(n, p0)?;
        let project = |q: &mut [f64]| {
            for ((v, lo), hi) in q.iter_mut().zip(&lower).zip(&upper) {
                *v = v.clamp(*lo, *hi);
            }
        };
        let mut p = p0.to_vec();
        project(&mut p);

        let mut work = Work {
            problem,
            n,
            m: None,
            evaluations: 0,
            failed: 0,
        };
        let (mut r, mut j) = match work.evaluate(&p, true)? {
            Ok((r, Some(j))) => (r, j),
            Ok((_, None)) => return Err(IdentifyError::MissingJacobian),
            Err(source) => {
                return Err(IdentifyError::StartFailed {
                    start: p,
                    source: Box::new(source),
                });
            }
        };
        let mut cost = 0.5 * r.norm_squared();
        let tol = self.tolerances;
        let mut lambda = self.initial_damping.max(LAMBDA_MIN);
        let mut nu = 2.0;
        let mut iterations = 0;

        let termination = 'outer: loop {
            if cost == 0.0 {
                break Termination::ZeroResidual;
            }
            let g = j.tr_mul(&r);
            let column_norms: Vec<f64> = j.column_iter().map(|c| c.norm()).collect();
            // The active set: parameters at a bound that −g pushes against stay put.
            let free: Vec<usize> = (0..n)
                .filter(|&i| {
                    lower[i] < upper[i]
                        && !(p[i] <= lower[i] && g[i] > 0.0)
                        && !(p[i] >= upper[i] && g[i] < 0.0)
                })
                .collect();
            let r_norm = r.norm();
            let cosine = free
                .iter()
                .filter(|&&i| column_norms[i] > 0.0)
                .map(|&i| g[i].abs() / (column_norms[i] * r_norm))
                .fold(0.0, f64::max);
            if free.is_empty() || cosine <= tol.gradient {
                break Termination::Gradient;
            }
            if iterations >= self.max_iterations {
                break Termination::MaxIterations;
            }
            iterations += 1;

            // Marquardt's scaling d_i = (JᵀJ)_ii, floored so that a column of zeros (a
            // parameter without effect) still gets a finite step.
            let largest = free
                .iter()
                .map(|&i| column_norms[i].powi(2))
                .fold(0.0, f64::max);
            let d: Vec<f64> = free
                .iter()
                .map(|&i| {
                    column_norms[i]
                        .powi(2)
                        .max(1e-12 * largest)
                        .max(f64::MIN_POSITIVE)
                })
                .collect();
            let scaled_p = free
                .iter()
                .zip(&d)
                .map(|(&i, di)| di * p[i] * p[i])
                .sum::<f64>()
                .sqrt();
            let (rf, qtr) = factor(&j, &free, &r);

            loop {
                let delta = damped_step(&rf, &qtr, &d, lambda);
                let mut trial = p.clone();
                for (&i, di) in free.iter().zip(delta.iter()) {
                    trial[i] += di;
                }
                project(&mut trial);
                let step: Vec<f64> = trial.iter().zip(&p).map(|(a, b)| a - b).collect();
                let scaled_step = free
                    .iter()
                    .zip(&d)
                    .map(|(&i, di)| di * step[i] * step[i])
                    .sum::<f64>()
                    .sqrt();
                let small_step = scaled_step <= tol.step * (scaled_p + tol.step);
                let predicted =
                    cost - 0.5 * (&r + &j * DVector::from_column_slice(&step)).norm_squared();

                let mut accepted = None;
                let mut evaluated = false;
                if let Ok((rt, jt)) = work.evaluate(&trial, self.trial_jacobian)? {
                    evaluated = true;
                    let trial_cost = 0.5 * rt.norm_squared();
                    let actual = cost - trial_cost;
                    if actual > 0.0 && (predicted <= 0.0 || actual > ACCEPT_RATIO * predicted) {
                        let jt = match jt {
                            Some(jt) => Some(jt),
                            None => match work.evaluate(&trial, true)? {
                                Ok((_, Some(jt))) => Some(jt),
                                Ok((_, None)) => return Err(IdentifyError::MissingJacobian),
                                Err(_) => None,
                            },
                        };
                        if let Some(jt) = jt {
                            accepted = Some((rt, jt, trial_cost, actual));
                        }
                    }
                }
                if let Some((rt, jt, trial_cost, actual)) = accepted {
                    let rho = if predicted > 0.0 {
                        actual / predicted
                    } else {
                        1.0
                    };
                    lambda = (lambda * (1.0f64 / 3.0).max(1.0 - (2.0 * rho - 1.0).powi(3)))
                        .max(LAMBDA_MIN);
                    nu = 2.0;
                    let previous = cost;
                    (p, r, j, cost) = (trial, rt, jt, trial_cost);
                    if small_step {
                        break 'outer Termination::StepSize;
                    }
                    if actual <= tol.cost * previous && predicted <= tol.cost * previous {
                        break 'outer Termination::CostReduction;
                    }
                    continue 'outer;
                }
                // Rejected. A negligible step that made the cost worse means the cost cannot
                // be improved at this resolution (converged, as MINPACK's `xtol`); one that
                // could not be evaluated proves nothing, so damp more, up to the limit.
                if small_step && evaluated {
                    break 'outer Termination::StepSize;
                }
                lambda *= nu;
                nu *= 2.0;
                if lambda > LAMBDA_MAX {
                    break 'outer Termination::DampingLimit;
                }
            }
        };
        let at_bound = (0..n)
            .map(|i| p[i] <= lower[i] || p[i] >= upper[i])
            .collect();
        Ok(Fit {
            parameters: p,
            cost,
            residuals: r,
            jacobian: j,
            at_bound,
            iterations,
            evaluations: work.evaluations,
            failed_evaluations: work.failed,
            converged: termination.is_converged(),
            termination,
        })
    }

    /// Checks the settings, the bounds and `p0`; returns the bounds (±∞ where none).
    fn validate(&self, n: usize, p0: &[f64]) -> Result<(Vec<f64>, Vec<f64>), IdentifyError> {
        let tol = self.tolerances;
        check_finite_nonnegative("tolerances.cost", tol.cost)?;
        check_finite_nonnegative("tolerances.step", tol.step)?;
        check_finite_nonnegative("tolerances.gradient", tol.gradient)?;
        if !(self.initial_damping.is_finite() && self.initial_damping > 0.0) {
            return Err(IdentifyError::InvalidParameter {
                name: "initial_damping",
                value: self.initial_damping,
                reason: "must be finite and > 0",
            });
        }
        if p0.len() != n {
            return Err(IdentifyError::DimensionMismatch {
                what: "p0",
                expected: n,
                got: p0.len(),
            });
        }
        if let Some(&v) = p0.iter().find(|v| !v.is_finite()) {
            return Err(IdentifyError::InvalidParameter {
                name: "p0",
                value: v,
                reason: "start values must be finite",
            });
        }
        let bound = |b: &Option<Vec<f64>>, what, none: f64| match b {
            None => Ok(vec![none; n]),
            Some(b) if b.len() == n => Ok(b.clone()),
            Some(b) => Err(IdentifyError::DimensionMismatch {
                what,
                expected: n,
                got: b.len(),
            }),
        };
        let lower = bound(&self.lower, "lower_bounds", f64::NEG_INFINITY)?;
        let upper = bound(&self.upper, "upper_bounds", f64::INFINITY)?;
        for (index, (&lo, &hi)) in lower.iter().zip(&upper).enumerate() {
            if lo.is_nan()
                || hi.is_nan()
                || lo > hi
                || lo == f64::INFINITY
                || hi == f64::NEG_INFINITY
            {
                return Err(IdentifyError::InfeasibleBounds {
                    index,
                    lower: lo,
                    upper: hi,
                });
            }
        }
        Ok((lower, upper))
    }
}

/// A problem with the bookkeeping of its evaluations.
struct Work<'a, P: ?Sized> {
    problem: &'a mut P,
    n: usize,
    /// The number of residuals, fixed by the first evaluation.
    m: Option<usize>,
    evaluations: usize,
    failed: usize,
}

type Evaluated = (DVector<f64>, Option<DMatrix<f64>>);

impl<P: LeastSquares + ?Sized> Work<'_, P> {
    /// Evaluates at `p`. The outer error is fatal (a broken problem: residuals of changing
    /// length, a Jacobian of the wrong shape or missing); the inner one is a failed evaluation
    /// (an error of the problem, or non-finite values), which the solver survives.
    fn evaluate(
        &mut self,
        p: &[f64],
        jacobian: bool,
    ) -> Result<Result<Evaluated, IdentifyError>, IdentifyError> {
        self.evaluations += 1;
        let outcome = self.problem.evaluate(p, jacobian);
        let Evaluation {
            residuals,
            jacobian: jac,
        } = match outcome {
            Ok(e) => e,
            Err(e) => {
                self.failed += 1;
                return Ok(Err(e));
            }
        };
        let m = *self.m.get_or_insert(residuals.len());
        if residuals.len() != m || m == 0 {
            return Err(IdentifyError::DimensionMismatch {
                what: "residuals",
                expected: m.max(1),
                got: residuals.len(),
            });
        }
        if jacobian && jac.is_none() {
            return Err(IdentifyError::MissingJacobian);
        }
        if let Some(jm) = &jac {
            if jm.nrows() != m || jm.ncols() != self.n {
                return Err(IdentifyError::DimensionMismatch {
                    what: "jacobian (rows × columns)",
                    expected: m * self.n,
                    got: jm.nrows() * jm.ncols(),
                });
            }
        }
        let bad = |what, x: &[f64]| {
            x.iter()
                .position(|v| !v.is_finite())
                .map(|index| IdentifyError::NonFiniteResidual {
                    what,
                    index,
                    value: x[index],
                })
        };
        // Finite entries whose squares overflow: the cost ½Σr² would be inf.
        let overflow = || {
            // The sum as the cost is formed (`norm_squared`), so that the two agree.
            let sum = residuals.norm_squared();
            (!sum.is_finite()).then(|| {
                let (index, value) = residuals
                    .iter()
                    .copied()
                    .enumerate()
                    .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
                    .unwrap_or((0, f64::NAN));
                IdentifyError::CostOverflow { index, value }
            })
        };
        let defect = bad("residual", residuals.as_slice())
            .or_else(overflow)
            .or_else(|| jac.as_ref().and_then(|jm| bad("jacobian", jm.as_slice())));
        if let Some(e) = defect {
            self.failed += 1;
            return Ok(Err(e));
        }
        Ok(Ok((residuals, jac)))
    }
}

/// The QR factorization of the free columns of J: R (min(N, F) × F) and the first min(N, F)
/// entries of Qᵀr.
fn factor(j: &DMatrix<f64>, free: &[usize], r: &DVector<f64>) -> (DMatrix<f64>, DVector<f64>) {
    let jf = j.select_columns(free);
    let k = jf.nrows().min(jf.ncols());
    let qr = jf.qr();
    let mut qtr = r.clone();
    qr.q_tr_mul(&mut qtr);
    (qr.r(), qtr.rows(0, k).into_owned())
}

/// The damped Gauss–Newton step: the least-squares solution of [R; √(λ d)] δ ≈ [−Qᵀr; 0],
/// which is (JᵀJ + λ diag(d)) δ = −Jᵀr for the free columns.
fn damped_step(rf: &DMatrix<f64>, qtr: &DVector<f64>, d: &[f64], lambda: f64) -> DVector<f64> {
    let (k, f) = rf.shape();
    let mut a = DMatrix::zeros(k + f, f);
    a.view_mut((0, 0), (k, f)).copy_from(rf);
    for (i, di) in d.iter().enumerate() {
        a[(k + i, i)] = (lambda * di).sqrt();
    }
    let mut b = DVector::zeros(k + f);
    b.rows_mut(0, k).copy_from(&(-qtr));
    let qr = a.qr();
    qr.q_tr_mul(&mut b);
    let r2 = qr.r();
    // R₂ is F × F, upper triangular with a non-zero diagonal since λ d_i > 0.
    r2.solve_upper_triangular(&b.rows(0, f).into_owned())
        .unwrap_or_else(|| DVector::zeros(f))
}
