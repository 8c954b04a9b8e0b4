//! Uncertainty of fitted parameters: covariance, standard deviations, correlations and
//! identifiability, from the Jacobian at the optimum.

use crate::{Fit, IdentifyError};
use nalgebra::DMatrix;

/// The default [`UncertaintyOptions::max_relative_std`]: a parameter whose standard deviation
/// exceeds its magnitude is not identifiable.
pub const DEFAULT_MAX_RELATIVE_STD: f64 = 1.0;

/// The default [`UncertaintyOptions::rank_tolerance`]: singular values of the column-scaled
/// Jacobian below 10⁻⁸ × the largest count as zero.
pub const DEFAULT_RANK_TOLERANCE: f64 = 1e-8;

/// A parameter *loads on* a singular direction when its entry in that right singular vector
/// (unit length) exceeds this in magnitude; rounding leaves entries of about 10⁻¹⁶ in the
/// directions a parameter has no part in.
pub const LOADING_TOLERANCE: f64 = 1e-6;

/// The variance factor s² that scales (JᵀJ)⁻¹ into a covariance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Variance {
    /// The reduced chi-square s² = 2 C / (N − P) = Σ r_k² / (N − P) of the fit. It estimates
    /// the variance of the weighted residuals; when they are already divided by the true noise
    /// standard deviation, s² ≈ 1 for a model that fits, and a value well above 1 signals a
    /// model error or underestimated noise.
    ReducedChiSquare,
    /// A known variance factor: `Known(1.0)` when the residuals are divided by a noise
    /// standard deviation the caller trusts (then the covariance does not depend on how well
    /// this one record happened to fit).
    Known(f64),
}

/// Why a parameter is not identifiable.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum NotIdentifiable {
    /// Its Jacobian column is zero: the residuals do not depend on it.
    NoEffect,
    /// It loads on a direction of (near) zero singular value of the column-scaled Jacobian:
    /// a combination of it and others leaves the residuals unchanged (to first order).
    NullSpace,
    /// Its standard deviation is not finite.
    NonFiniteStd,
    /// Its standard deviation relative to its value (or the standard deviation itself when
    /// the value is 0) exceeds [`UncertaintyOptions::max_relative_std`].
    LargeRelativeStd {
        /// std / |value| (or std when the value is 0).
        relative_std: f64,
    },
}

/// How to compute an [`Uncertainty`]: the variance factor and the identifiability thresholds.
///
/// ```
/// use flexarm_identify::{FiniteDifferences, LevenbergMarquardt, UncertaintyOptions, Variance};
/// use nalgebra::DVector;
/// // y = a + b x on three points, residuals divided by a noise std of 0.1.
/// let (x, y) = ([0.0, 1.0, 2.0], [1.05, 2.9, 5.02]);
/// let mut line = FiniteDifferences::new(2, move |p: &[f64]| {
///     Ok(DVector::from_iterator(3, x.iter().zip(&y).map(|(x, y)| (p[0] + p[1] * x - y) / 0.1)))
/// });
/// let fit = LevenbergMarquardt::new().minimize(&mut line, &[0.0, 0.0])?;
/// let u = UncertaintyOptions::new().variance(Variance::Known(1.0)).analyze(&fit)?;
/// // Closed form for a straight line: var(b) = σ² / Σ (x − x̄)² = 0.01 / 2.
/// assert!((u.std[1].unwrap() - (0.01f64 / 2.0).sqrt()).abs() < 1e-6);
/// assert!(u.identifiable.iter().all(|&i| i));
/// # Ok::<(), flexarm_identify::IdentifyError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UncertaintyOptions {
    variance: Variance,
    max_relative_std: f64,
    rank_tolerance: f64,
}

impl Default for UncertaintyOptions {
    fn default() -> Self {
        Self::new()
    }
}

/// The uncertainty of fitted parameters (see [`UncertaintyOptions::analyze`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Uncertainty {
    /// The variance factor s² used.
    pub variance_factor: f64,
    /// The covariance s² (JᵀJ)⁻¹ (a generalized inverse when J is rank deficient). Rows and
    /// columns of parameters with no effect or in the null space are NaN.
    pub covariance: DMatrix<f64>,
    /// Standard deviations √cov_ii of the identifiable parameters; `None` for the others.
    pub std: Vec<Option<f64>>,
    /// Whether each parameter is identifiable.
    pub identifiable: Vec<bool>,
    /// For each parameter that is not identifiable, why.
    pub reasons: Vec<Option<NotIdentifiable>>,
    /// The correlation matrix cov_ij / √(cov_ii cov_jj). Entries of parameters with no effect
    /// or in the null space are NaN; those of parameters whose relative std is merely too
    /// large are kept, since a correlation near ±1 explains why.
    pub correlation: DMatrix<f64>,
    /// The singular values of the Jacobian with its columns scaled to unit norm, largest
    /// first: their spread is the conditioning of the problem independent of parameter units.
    pub singular_values: Vec<f64>,
}

impl UncertaintyOptions {
    /// The reduced chi-square, [`DEFAULT_MAX_RELATIVE_STD`] and [`DEFAULT_RANK_TOLERANCE`].
    pub fn new() -> Self {
        Self {
            variance: Variance::ReducedChiSquare,
            max_relative_std: DEFAULT_MAX_RELATIVE_STD,
            rank_tolerance: DEFAULT_RANK_TOLERANCE,
        }
    }

    /// The variance factor s² (default [`Variance::ReducedChiSquare`]).
    pub fn variance(mut self, variance: Variance) -> Self {
        self.variance = variance;
        self
    }

    /// The largest relative standard deviation std / |value| of an identifiable parameter
    /// (default 1).
    pub fn max_relative_std(mut self, max: f64) -> Self {
        self.max_relative_std = max;
        self
    }

    /// Singular values of the column-scaled Jacobian below `tolerance` × the largest count
    /// as zero (default 10⁻⁸).
    pub fn rank_tolerance(mut self, tolerance: f64) -> Self {
        self.rank_tolerance = tolerance;
        self
    }

    /// The uncertainty of a fit's parameters, from its Jacobian and cost.
    ///
    /// # Errors
    /// As [`UncertaintyOptions::analyze_jacobian`] with the fit's Jacobian.
    pub fn analyze(&self, fit: &Fit) -> Result<Uncertainty, IdentifyError> {
        self.analyze_jacobian(&fit.parameters, &fit.jacobian, fit.cost)
    }

    /// The uncertainty of parameters `values` with residual Jacobian `jacobian` (N × P) and
    /// cost ½ ‖r‖² = `cost` at them.
    ///
    /// The Jacobian's columns are scaled to unit norm, J = J_s C with C = diag(‖J_i‖), which
    /// makes the analysis independent of the parameters' units. The SVD J_s = U Σ Vᵀ (of the
    /// R factor of its QR factorization) gives the identifiability: singular values below the
    /// rank tolerance span the null space, and a parameter with an entry above
    /// [`LOADING_TOLERANCE`] in one of those singular vectors is not identifiable. The
    /// covariance is s² C⁻¹ (Σ_k v_k v_kᵀ / σ_k²) C⁻¹ over the other singular values —
    /// s² (JᵀJ)⁻¹ when J has full rank, and otherwise a generalized inverse that gives the
    /// right variance for every parameter outside the null space. A parameter is then also not
    /// identifiable when its std is not finite or its relative std exceeds the threshold.
    ///
    /// # Errors
    /// [`IdentifyError::DimensionMismatch`] for a Jacobian that does not match `values`,
    /// [`IdentifyError::InvalidParameter`] for a non-finite cost or tolerance, or (naming
    /// `jacobian`) when the singular value decomposition does not converge in f64,
    /// [`IdentifyError::NonFiniteResidual`] for a non-finite Jacobian,
    /// [`IdentifyError::TooFewResiduals`] for no more residuals than parameters.
    pub fn analyze_jacobian(
        &self,
        values: &[f64],
        jacobian: &DMatrix<f64>,
        cost: f64,
    ) -> Result<Uncertainty, IdentifyError> {
        let (n, p) = jacobian.shape();
        if values.len() != p {
            return Err(IdentifyError::DimensionMismatch {
                what: "parameter values (the Jacobian's columns)",
                expected: p,
                got: values.len(),
            });
        }
        let variance_factor = self.variance_factor(n, p, cost)?;
        if !(self.max_relative_std.is_finite() && self.max_relative_std > 0.0) {
            return Err(IdentifyError::InvalidParameter {
                name: "max_relative_std",
                value: self.max_relative_std,
                reason: "must be finite and > 0",
            });
        }
        if !(self.rank_tolerance.is_finite() && self.rank_tolerance >= 0.0) {
            return Err(IdentifyError::InvalidParameter {
                name: "rank_tolerance",
                value: self.rank_tolerance,
                reason: "must be finite and >= 0",
            });
        }
        if let Some(&v) = jacobian.iter().find(|v| !v.is_finite()) {
            return Err(IdentifyError::NonFiniteResidual {
                what: "jacobian",
                index: jacobian.iter().position(|x| !x.is_finite()).unwrap_or(0),
                value: v,
            });
        }

        let mut reasons: Vec<Option<NotIdentifiable>> = vec![None; p];
        let mut scale = vec![1.0; p];
        let mut scaled = jacobian.clone();
        for i in 0..p {
            let norm = jacobian.column(i).norm();
            if norm > 0.0 {
                scale[i] = norm;
                scaled.column_mut(i).unscale_mut(norm);
            } else {
                reasons[i] = Some(NotIdentifiable::NoEffect);
            }
        }
        // The SVD of R (P × P, or N × P when N < P) equals that of J_s in Σ and V.
        let r = scaled.qr().r();
        // Bounded work (nalgebra's unbounded SVD never returns on what it cannot converge on).
        let svd = flexarm_dynamics::linalg::svd(r, false, true).ok_or(
            IdentifyError::InvalidParameter {
                name: "jacobian",
                value: f64::NAN,
                reason: "its singular value decomposition does not converge in f64 (the scaled Jacobian's entries are too extreme)",
            },
        )?;
        let v_t = svd.v_t.unwrap_or_else(|| DMatrix::zeros(0, p));
        let sigma = svd.singular_values;
        let largest = sigma.iter().copied().fold(0.0, f64::max);
        let threshold = self.rank_tolerance * largest;
        let mut kept = DMatrix::zeros(p, p);
        for (k, &s) in sigma.iter().enumerate() {
            let v = v_t.row(k).transpose();
            if s > threshold && s > 0.0 {
                kept += &v * v.transpose() / (s * s);
            } else {
                for i in 0..p {
                    if v[i].abs() > LOADING_TOLERANCE && reasons[i].is_none() {
                        reasons[i] = Some(NotIdentifiable::NullSpace);
                    }
                }
            }
        }
        // Fewer singular values than parameters (N < P): the missing ones are zero, and the
        // null space is what the rows of Vᵀ do not span.
        if sigma.len() < p {
            let projector = v_t.transpose() * &v_t;
            for i in 0..p {
                if (1.0 - projector[(i, i)]).abs() > LOADING_TOLERANCE && reasons[i].is_none() {
                    reasons[i] = Some(NotIdentifiable::NullSpace);
                }
            }
        }
        let undefined = |i: usize| {
            matches!(
                reasons[i],
                Some(NotIdentifiable::NoEffect | NotIdentifiable::NullSpace)
            )
        };
        let mut covariance = DMatrix::from_fn(p, p, |i, j| {
            if undefined(i) || undefined(j) {
                f64::NAN
            } else {
                variance_factor * kept[(i, j)] / (scale[i] * scale[j])
            }
        });
        covariance.fill_lower_triangle_with_upper_triangle();
        let raw_std: Vec<f64> = (0..p).map(|i| covariance[(i, i)].sqrt()).collect();
        for i in 0..p {
            if reasons[i].is_some() {
                continue;
            }
            let std = raw_std[i];
            let relative_std = if values[i] == 0.0 {
                std
            } else {
                std / values[i].abs()
            };
            if !std.is_finite() {
                reasons[i] = Some(NotIdentifiable::NonFiniteStd);
            } else if relative_std.is_nan() || relative_std > self.max_relative_std {
                reasons[i] = Some(NotIdentifiable::LargeRelativeStd { relative_std });
            }
        }
        let correlation = DMatrix::from_fn(p, p, |i, j| {
            if i == j && raw_std[i].is_finite() && raw_std[i] > 0.0 {
                1.0
            } else {
                covariance[(i, j)] / (raw_std[i] * raw_std[j])
            }
        });
        let identifiable: Vec<bool> = reasons.iter().map(Option::is_none).collect();
        let std = (0..p)
            .map(|i| identifiable[i].then_some(raw_std[i]))
            .collect();
        let mut singular_values: Vec<f64> = sigma.iter().copied().collect();
        singular_values.sort_by(|a, b| b.total_cmp(a));
        Ok(Uncertainty {
            variance_factor,
            covariance,
            std,
            identifiable,
            reasons,
            correlation,
            singular_values,
        })
    }

    fn variance_factor(&self, n: usize, p: usize, cost: f64) -> Result<f64, IdentifyError> {
        match self.variance {
            Variance::ReducedChiSquare => {
                if n <= p {
                    return Err(IdentifyError::TooFewResiduals {
                        residuals: n,
                        parameters: p,
                    });
                }
                if !(cost.is_finite() && cost >= 0.0) {
                    return Err(IdentifyError::InvalidParameter {
                        name: "cost",
                        value: cost,
                        reason: "must be finite and >= 0",
                    });
                }
                Ok(2.0 * cost / (n - p) as f64)
            }
            Variance::Known(s2) if s2.is_finite() && s2 > 0.0 => Ok(s2),
            Variance::Known(s2) => Err(IdentifyError::InvalidParameter {
                name: "variance",
                value: s2,
                reason: "a known variance factor must be finite and > 0",
            }),
        }
    }
}
