//! Fits from several start points: the best one, and how many starts reached it.

use crate::{Fit, IdentifyError, LeastSquares, LevenbergMarquardt};

/// Two fits reach the same minimum when their costs agree to this relative tolerance …
pub const SAME_COST: f64 = 1e-6;

/// … and each parameter agrees to this relative tolerance (|a − b| ≤ tol · max(|a|, |b|), or
/// |a − b| ≤ tol² for parameters near zero).
pub const SAME_PARAMETER: f64 = 1e-4;

/// The result of [`LevenbergMarquardt::minimize_multistart`].
#[derive(Debug, Clone, PartialEq)]
pub struct MultiStart {
    /// The best fit: the converged fit of lowest cost or, when none converged, the fit of
    /// lowest cost.
    pub best: Fit,
    /// The index of the start it came from.
    pub best_start: usize,
    /// How many starts converged to the best fit's minimum (itself included, if converged):
    /// costs within [`SAME_COST`] and parameters within [`SAME_PARAMETER`], both relative.
    pub agreeing: usize,
    /// How many starts converged (to any minimum).
    pub converged: usize,
    /// Every start's outcome, in the order of the starts.
    pub fits: Vec<Result<Fit, IdentifyError>>,
}

impl LevenbergMarquardt {
    /// Minimizes from each start point in turn (see [`LevenbergMarquardt::minimize`]) and
    /// returns the best fit, how many starts agree with it and every outcome. A start that
    /// fails (for instance one where the residuals cannot be evaluated) is kept in
    /// [`MultiStart::fits`]; only when every start fails is the first start's error returned.
    ///
    /// ```
    /// use flexarm_identify::{FiniteDifferences, LevenbergMarquardt};
    /// use nalgebra::DVector;
    /// // r = (p² − 1, 0.3 (p − 1)): a global minimum at p = 1, a local one near p = −1.
    /// let mut problem = FiniteDifferences::new(1, |p: &[f64]| {
    ///     Ok(DVector::from_vec(vec![p[0] * p[0] - 1.0, 0.3 * (p[0] - 1.0)]))
    /// });
    /// let starts = [vec![-3.0], vec![-0.5], vec![0.5], vec![3.0]];
    /// let multi = LevenbergMarquardt::new().minimize_multistart(&mut problem, &starts)?;
    /// assert!((multi.best.parameters[0] - 1.0).abs() < 1e-8);
    /// assert_eq!(multi.agreeing, 2);
    /// # Ok::<(), flexarm_identify::IdentifyError>(())
    /// ```
    ///
    /// # Errors
    /// [`IdentifyError::NoStarts`] for no start, and the first start's error when every start
    /// fails.
    pub fn minimize_multistart<P: LeastSquares + ?Sized>(
        &self,
        problem: &mut P,
        starts: &[Vec<f64>],
    ) -> Result<MultiStart, IdentifyError> {
        if starts.is_empty() {
            return Err(IdentifyError::NoStarts);
        }
        let fits: Vec<Result<Fit, IdentifyError>> =
            starts.iter().map(|p0| self.minimize(problem, p0)).collect();
        let lowest = |converged_only: bool| {
            fits.iter()
                .enumerate()
                .filter_map(|(i, f)| f.as_ref().ok().map(|f| (i, f)))
                .filter(|(_, f)| f.converged || !converged_only)
                .min_by(|a, b| a.1.cost.total_cmp(&b.1.cost))
        };
        let Some((best_start, best)) = lowest(true).or_else(|| lowest(false)) else {
            return match fits.into_iter().next() {
                Some(Err(e)) => Err(e),
                _ => Err(IdentifyError::NoStarts),
            };
        };
        let best = best.clone();
        let converged = fits
            .iter()
            .filter(|f| f.as_ref().is_ok_and(|f| f.converged))
            .count();
        let agreeing = fits
            .iter()
            .filter(|f| {
                f.as_ref()
                    .is_ok_and(|f| f.converged && same_minimum(f, &best))
            })
            .count();
        Ok(MultiStart {
            best,
            best_start,
            agreeing,
            converged,
            fits,
        })
    }
}

/// Whether two fits reached the same minimum (see [`MultiStart::agreeing`]).
fn same_minimum(a: &Fit, b: &Fit) -> bool {
    let close = |x: f64, y: f64, tol: f64| {
        let diff = (x - y).abs();
        diff <= tol * x.abs().max(y.abs()) || diff <= tol * tol
    };
    close(a.cost, b.cost, SAME_COST)
        && a.parameters.len() == b.parameters.len()
        && a.parameters
            .iter()
            .zip(&b.parameters)
            .all(|(x, y)| close(*x, *y, SAME_PARAMETER))
}
