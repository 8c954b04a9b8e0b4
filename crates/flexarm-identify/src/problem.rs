//! The least-squares problem the solver minimizes: the [`LeastSquares`] trait, what an
//! evaluation returns, and a finite-difference adapter for residual functions without a
//! Jacobian.

use crate::IdentifyError;
use nalgebra::{DMatrix, DVector};

/// A nonlinear least-squares problem: minimize the cost ½ ‖r(p)‖² over the parameters p.
///
/// The residuals are *weighted*: each is a measurement error divided by that measurement's
/// noise standard deviation (or by another scale the caller chooses), so that channels of
/// different units and noise levels count alike and the covariance of
/// [`crate::UncertaintyOptions`] has its statistical meaning.
///
/// One required method evaluates both the residuals and, when asked, the Jacobian — a
/// dual-number simulation computes them in one pass. An evaluation may fail (a simulation
/// diverges, p leaves the model's domain): return an error, [`IdentifyError::evaluation`] for
/// instance, and the solver rejects that step and takes a shorter one.
///
/// ```
/// use flexarm_identify::{Evaluation, IdentifyError, LeastSquares};
/// use nalgebra::{DMatrix, DVector};
///
/// /// Fits y ≈ a·x through the points (x_k, y_k).
/// struct Line { x: Vec<f64>, y: Vec<f64> }
///
/// impl LeastSquares for Line {
///     fn parameters(&self) -> usize { 1 }
///     fn evaluate(&mut self, p: &[f64], jacobian: bool) -> Result<Evaluation, IdentifyError> {
///         let r = DVector::from_iterator(self.x.len(), self.x.iter().zip(&self.y).map(|(x, y)| p[0] * x - y));
///         let j = jacobian.then(|| DMatrix::from_column_slice(self.x.len(), 1, &self.x));
///         Ok(Evaluation::new(r, j))
///     }
/// }
/// ```
pub trait LeastSquares {
    /// The number of parameters P (the length of every `p` given to [`Self::evaluate`]).
    fn parameters(&self) -> usize;

    /// The weighted residuals r(p) (N of them, the same N at every p) and, if `jacobian`,
    /// their Jacobian ∂r/∂p (N rows, P columns).
    ///
    /// # Errors
    /// Whatever the problem reports: the simulator cannot evaluate the model
    /// ([`IdentifyError::Evaluation`]), a non-finite residual
    /// ([`IdentifyError::NonFiniteResidual`]), a missing Jacobian
    /// ([`IdentifyError::MissingJacobian`]).
    fn evaluate(&mut self, p: &[f64], jacobian: bool) -> Result<Evaluation, IdentifyError>;
}

/// What one evaluation of a [`LeastSquares`] problem returns.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// The weighted residuals r(p).
    pub residuals: DVector<f64>,
    /// Their Jacobian ∂r/∂p (N × P), when it was asked for.
    pub jacobian: Option<DMatrix<f64>>,
}

impl Evaluation {
    /// Residuals and, optionally, their Jacobian.
    pub fn new(residuals: DVector<f64>, jacobian: Option<DMatrix<f64>>) -> Self {
        Self {
            residuals,
            jacobian,
        }
    }
}

/// A [`LeastSquares`] problem from a residual function alone, its Jacobian by central
/// differences: column i is (r(p + h_i e_i) − r(p − h_i e_i)) / (2 h_i) with
/// h_i = `relative_step` · |p_i| (`relative_step` itself when p_i = 0), which suits parameters
/// whose magnitude is their scale. The default relative step ∛ε ≈ 6·10⁻⁶ balances truncation
/// and rounding for central differences.
///
/// Use it for problems without a hand-written or dual-number Jacobian, and to check one. The
/// differences evaluate r at p ± h_i e_i, which may lie a little outside the solver's bounds.
///
/// ```
/// use flexarm_identify::{FiniteDifferences, LevenbergMarquardt};
/// use nalgebra::DVector;
/// // Minimize (p0 − 3)² + (p0 p1 − 6)²: p = (3, 2).
/// let mut problem = FiniteDifferences::new(2, |p: &[f64]| {
///     Ok(DVector::from_vec(vec![p[0] - 3.0, p[0] * p[1] - 6.0]))
/// });
/// let fit = LevenbergMarquardt::new().minimize(&mut problem, &[1.0, 1.0])?;
/// assert!((fit.parameters[0] - 3.0).abs() < 1e-8 && (fit.parameters[1] - 2.0).abs() < 1e-8);
/// # Ok::<(), flexarm_identify::IdentifyError>(())
/// ```
pub struct FiniteDifferences<F> {
    parameters: usize,
    residuals: F,
    relative_step: f64,
}

impl<F> FiniteDifferences<F>
where
    F: FnMut(&[f64]) -> Result<DVector<f64>, IdentifyError>,
{
    /// A problem of `parameters` parameters with residual function `residuals`.
    pub fn new(parameters: usize, residuals: F) -> Self {
        Self {
            parameters,
            residuals,
            relative_step: f64::EPSILON.cbrt(),
        }
    }

    /// Sets the relative step of the differences (default ∛ε ≈ 6·10⁻⁶); a non-finite or
    /// non-positive value keeps the default.
    pub fn relative_step(mut self, step: f64) -> Self {
        if step.is_finite() && step > 0.0 {
            self.relative_step = step;
        }
        self
    }
}

impl<F> LeastSquares for FiniteDifferences<F>
where
    F: FnMut(&[f64]) -> Result<DVector<f64>, IdentifyError>,
{
    fn parameters(&self) -> usize {
        self.parameters
    }

    fn evaluate(&mut self, p: &[f64], jacobian: bool) -> Result<Evaluation, IdentifyError> {
        let r = (self.residuals)(p)?;
        if !jacobian {
            return Ok(Evaluation::new(r, None));
        }
        let mut j = DMatrix::zeros(r.len(), p.len());
        let mut q = p.to_vec();
        for i in 0..p.len() {
            let h = if p[i] == 0.0 {
                self.relative_step
            } else {
                self.relative_step * p[i].abs()
            };
            q[i] = p[i] + h;
            let plus = (self.residuals)(&q)?;
            q[i] = p[i] - h;
            let minus = (self.residuals)(&q)?;
            q[i] = p[i];
            if plus.len() != r.len() || minus.len() != r.len() {
                return Err(IdentifyError::DimensionMismatch {
                    what: "residuals",
                    expected: r.len(),
                    got: if plus.len() != r.len() {
                        plus.len()
                    } else {
                        minus.len()
                    },
                });
            }
            // The step actually taken, (p + h) − (p − h), which rounding makes differ from 2h.
            let width = (p[i] + h) - (p[i] - h);
            j.set_column(i, &((plus - minus) / width));
        }
        Ok(Evaluation::new(r, Some(j)))
    }
}
