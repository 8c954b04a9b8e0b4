//! The error type of `flexarm-identify`.

/// Everything that can go wrong when reading a record, fitting parameters or computing their
/// uncertainty.
///
/// The errors about a CSV file name the file (`source_name`), the 1-based line, the column and
/// the offending text or value, so that a message alone lets a person fix the file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum IdentifyError {
    /// A file could not be read or written.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// The operating system's message.
        message: String,
    },
    /// The CSV reader itself rejected the text (for instance an unterminated quote).
    #[error("{source_name}: line {line}: malformed CSV: {message}")]
    Csv {
        /// The file (or the name given to [`crate::Record::parse_csv`]).
        source_name: String,
        /// The line at which the reader stopped.
        line: u64,
        /// The reader's message.
        message: String,
    },
    /// A required column is not in the header.
    #[error(
        "{source_name}: line {line}: missing column `{column}` ({})",
        header_list(found)
    )]
    MissingColumn {
        /// The file.
        source_name: String,
        /// The header's line (1).
        line: u64,
        /// The missing column.
        column: &'static str,
        /// The columns the header has.
        found: Vec<String>,
    },
    /// A column the record uses appears twice in the header, so which to read is ambiguous.
    #[error("{source_name}: line {line}: column `{column}` appears more than once in the header")]
    DuplicateColumn {
        /// The file.
        source_name: String,
        /// The header's line.
        line: u64,
        /// The repeated column.
        column: &'static str,
    },
    /// A data row has a different number of fields from the header.
    #[error("{source_name}: line {line}: {got} fields, the header has {expected}")]
    FieldCount {
        /// The file.
        source_name: String,
        /// The row's line.
        line: u64,
        /// Fields in the header.
        expected: usize,
        /// Fields in this row.
        got: usize,
    },
    /// A field of a used column is not a number.
    #[error("{source_name}: line {line}, column `{column}`: `{text}` is not a number")]
    InvalidNumber {
        /// The file.
        source_name: String,
        /// The row's line.
        line: u64,
        /// The column.
        column: &'static str,
        /// The field's text.
        text: String,
    },
    /// A field of a used column is a number but not a finite one (`inf`, `NaN`, 1e999).
    #[error("{source_name}: line {line}, column `{column}`: `{text}` is not a finite number")]
    NonFinite {
        /// The file.
        source_name: String,
        /// The row's line.
        line: u64,
        /// The column.
        column: &'static str,
        /// The field's text.
        text: String,
    },
    /// Fewer data rows than a record needs.
    #[error(
        "{source_name}: line {line}: the file ends after {rows} data rows; \
         a record needs at least {minimum}"
    )]
    TooFewRows {
        /// The file.
        source_name: String,
        /// The last line read.
        line: u64,
        /// Data rows found.
        rows: usize,
        /// Rows needed.
        minimum: usize,
    },
    /// Time does not strictly increase from one row to the next.
    #[error(
        "{source_name}: line {line}, column `t`: t = {value} (row {row}) does not increase \
         from the previous row's t = {previous}; t must be strictly increasing"
    )]
    TimeNotIncreasing {
        /// The file.
        source_name: String,
        /// The row's line.
        line: u64,
        /// The 0-based data row (sample index).
        row: usize,
        /// t of the previous row.
        previous: f64,
        /// t of this row.
        value: f64,
    },
    /// Time is not uniformly sampled: a step differs from the mean step by more than the
    /// tolerance (relative).
    #[error(
        "{source_name}: line {line}, column `t`: the step into row {row} (t = {value}) is \
         {step} s, which differs from the mean step {mean_step} s by a relative {deviation:e} \
         (at most {tolerance:e}); t must be uniformly sampled"
    )]
    TimeNotUniform {
        /// The file.
        source_name: String,
        /// The row's line.
        line: u64,
        /// The 0-based data row (sample index) the step leads into.
        row: usize,
        /// t of this row.
        value: f64,
        /// `t[row] − t[row − 1]`.
        step: f64,
        /// (t_last − t_first) / (rows − 1).
        mean_step: f64,
        /// |step − mean_step| / mean_step.
        deviation: f64,
        /// The largest deviation allowed.
        tolerance: f64,
    },
    /// A numeric setting is non-finite or out of range.
    #[error("invalid parameter `{name}` = {value}: {reason}")]
    InvalidParameter {
        /// Its name.
        name: &'static str,
        /// The rejected value.
        value: f64,
        /// What it must satisfy.
        reason: &'static str,
    },
    /// Sizes that must agree do not.
    #[error("`{what}` has {got} entries, expected {expected}")]
    DimensionMismatch {
        /// Which quantity.
        what: &'static str,
        /// Expected size.
        expected: usize,
        /// Given size.
        got: usize,
    },
    /// A lower bound exceeds its upper bound, or a bound is NaN.
    #[error("bounds of parameter {index} are infeasible: lower = {lower}, upper = {upper}")]
    InfeasibleBounds {
        /// The parameter.
        index: usize,
        /// Its lower bound.
        lower: f64,
        /// Its upper bound.
        upper: f64,
    },
    /// A residual function could not be evaluated (a simulation diverged, a parameter left the
    /// model's domain, …). Returned by implementations of [`crate::LeastSquares`]; the solver
    /// treats it as a rejected step except at the start point.
    #[error("the residuals could not be evaluated: {message}")]
    Evaluation {
        /// What went wrong.
        message: String,
    },
    /// A residual or Jacobian entry is not finite.
    #[error("{what} entry {index} is not finite ({value})")]
    NonFiniteResidual {
        /// `residual` or `jacobian`.
        what: &'static str,
        /// The entry (for the Jacobian, column-major).
        index: usize,
        /// Its value.
        value: f64,
    },
    /// The residuals are finite but the sum of their squares overflows f64 (the cost ½Σr² would
    /// be infinite): the data are too large for the model.
    #[error(
        "the sum of squared residuals overflows f64 (the largest, entry {index}, is {}): the data are too large for the model",
        flexarm_dynamics::modes::shown(*value)
    )]
    CostOverflow {
        /// The residual of largest magnitude.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// The residual function returned no Jacobian although one was asked for.
    #[error("the residual function returned no Jacobian although one was asked for")]
    MissingJacobian,
    /// The residuals cannot be evaluated at the start point, so there is nothing to improve.
    #[error("at the start point {start:?}: {source}")]
    StartFailed {
        /// The (projected) start point.
        start: Vec<f64>,
        /// Why.
        source: Box<IdentifyError>,
    },
    /// A multi-start fit was given no start points.
    #[error("a multi-start fit needs at least one start point")]
    NoStarts,
    /// The reduced chi-square needs more residuals than parameters.
    #[error(
        "{residuals} residuals for {parameters} parameters: the reduced chi-square \
         needs more residuals than parameters"
    )]
    TooFewResiduals {
        /// Residuals.
        residuals: usize,
        /// Parameters.
        parameters: usize,
    },
}

impl IdentifyError {
    /// An [`IdentifyError::Evaluation`] with this message: for residual functions.
    pub fn evaluation(message: impl Into<String>) -> Self {
        Self::Evaluation {
            message: message.into(),
        }
    }
}

fn header_list(found: &[String]) -> String {
    if found.is_empty() || found.iter().all(String::is_empty) {
        "the file has no header".to_string()
    } else {
        let names: Vec<String> = found.iter().map(|n| format!("`{n}`")).collect();
        format!("the header has {}", names.join(", "))
    }
}

pub(crate) fn check_finite_nonnegative(
    name: &'static str,
    value: f64,
) -> Result<f64, IdentifyError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(IdentifyError::InvalidParameter {
            name,
            value,
            reason: "must be finite and >= 0",
        })
    }
}
