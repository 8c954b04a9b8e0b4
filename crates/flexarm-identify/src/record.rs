//! A recorded response of the arm: time, applied torque, joint angle and (optionally) tip
//! deflection, read from and written to CSV.

use crate::IdentifyError;
use csv::{ByteRecord, ReaderBuilder, Trim};
use flexarm_sim::scenario::{MAX_DATA_BYTES, ScenarioError, read_bytes};
use std::fmt::Write as _;
use std::path::Path;

/// The fewest samples a record may have.
pub const MIN_ROWS: usize = 3;

/// The largest relative deviation |Δt_k − Δt̄| / Δt̄ of any time step from the mean step that
/// still counts as uniform sampling.
pub const TIME_UNIFORMITY: f64 = 1e-6;

/// The longest field text quoted in an error message (longer texts are cut, with `…`).
const QUOTE_CHARS: usize = 60;

/// A recorded response of the arm, sampled uniformly in time.
///
/// Units are the caller's, consistent with the model (the paper's arm: s, ft·lb, rad, ft).
/// The torque is the input *held over each interval* [t_k, t_k+1) (a zero-order hold, as the
/// sampled-data controller of `flexarm-sim` applies it); θ and the tip deflection are the
/// measured outputs at t_k.
///
/// The fields are public; [`Record::validate`] checks a record built by hand the way
/// [`Record::parse_csv`] checks a file.
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    /// Sample times t_k (s): finite, strictly increasing and uniform.
    pub t: Vec<f64>,
    /// Joint torque u_k (ft·lb) held over [t_k, t_k+1).
    pub torque: Vec<f64>,
    /// Joint angle θ(t_k) (rad).
    pub theta: Vec<f64>,
    /// Tip deflection w(L, t_k) (ft), when it was measured.
    pub tip_deflection: Option<Vec<f64>>,
}

/// The columns a record reads, in the order of [`Record::to_csv`].
const COLUMNS: [&str; 4] = ["t", "torque", "theta", "tip_deflection"];

impl Record {
    /// Reads a record from a CSV file (see [`Record::parse_csv`] for the format); errors name
    /// the file as `path` displays.
    ///
    /// At most [`MAX_DATA_BYTES`] are read, and only from a regular file (or `/dev/null`):
    /// a directory, a FIFO or a device such as `/dev/zero` is refused before reading (see
    /// [`flexarm_sim::scenario::read_bytes`]).
    ///
    /// # Errors
    ///
    /// [`IdentifyError::Io`] when the file cannot be read, is not a regular file or is larger
    /// than the limit; those of [`Record::parse_csv`].
    pub fn read_csv(path: impl AsRef<Path>) -> Result<Record, IdentifyError> {
        let path = path.as_ref();
        let name = path.display().to_string();
        let bytes = read_bytes(path, MAX_DATA_BYTES).map_err(|e| IdentifyError::Io {
            path: name.clone(),
            message: match e {
                ScenarioError::Io { source, .. } => format!("cannot read it: {source}"),
                ScenarioError::NotAFile { kind, .. } => {
                    format!("cannot read it: it is {kind}, not a regular file")
                }
                ScenarioError::TooLarge { limit, .. } => {
                    format!("larger than the limit of {limit} bytes for a record")
                }
                other => other.to_string(),
            },
        })?;
        Self::parse_csv(bytes, &name)
    }

    /// Parses the CSV text of a record; `source_name` names it in errors.
    ///
    /// The first line is a header. Columns are found by name: `t` (s, uniform), `torque`
    /// (ft·lb, held over each interval), `theta` (rad) and, optionally, `tip_deflection` (ft).
    /// Other columns are ignored, so the `trajectory.csv` of a `flexarm run` is read as it is.
    /// Fields may be quoted and are trimmed of surrounding spaces.
    ///
    /// Every row must have as many fields as the header, every used field must be a finite
    /// number, there must be at least [`MIN_ROWS`] rows, and t must increase with steps that
    /// deviate from the mean step by at most [`TIME_UNIFORMITY`] (relative). Each error names
    /// the source, the line, the column and the offending text or value. No input panics.
    ///
    /// ```
    /// use flexarm_identify::Record;
    /// let csv = "t,theta,torque,note\n0,0,1,a\n0.001,0.1,1,b\n0.002,0.2,0.5,c\n";
    /// let r = Record::parse_csv(csv, "run.csv")?;
    /// assert_eq!(r.theta, [0.0, 0.1, 0.2]);
    /// assert!(r.tip_deflection.is_none());
    ///
    /// let bad = "t,theta,torque\n0,0,1\n0.001,x,1\n0.002,0.2,1\n";
    /// let e = Record::parse_csv(bad, "run.csv").unwrap_err().to_string();
    /// assert!(e.contains("run.csv: line 3, column `theta`: `x` is not a number"), "{e}");
    /// # Ok::<(), flexarm_identify::IdentifyError>(())
    /// ```
    ///
    /// # Errors
    /// [`IdentifyError::Csv`], [`IdentifyError::MissingColumn`],
    /// [`IdentifyError::DuplicateColumn`], [`IdentifyError::FieldCount`],
    /// [`IdentifyError::InvalidNumber`], [`IdentifyError::NonFinite`],
    /// [`IdentifyError::TooFewRows`], [`IdentifyError::TimeNotIncreasing`] and
    /// [`IdentifyError::TimeNotUniform`], as above.
    pub fn parse_csv(text: impl AsRef<[u8]>, source_name: &str) -> Result<Record, IdentifyError> {
        parse(text.as_ref(), source_name)
    }

    /// The CSV text of the record: header `t,torque,theta[,tip_deflection]`, one row per
    /// sample, numbers in shortest round-trip form (so [`Record::parse_csv`] gives the record
    /// back exactly).
    pub fn to_csv(&self) -> String {
        let columns = if self.tip_deflection.is_some() { 4 } else { 3 };
        let mut out = COLUMNS[..columns].join(",");
        out.push('\n');
        for k in 0..self.len() {
            let _ = write!(
                out,
                "{:?},{:?},{:?}",
                self.t[k], self.torque[k], self.theta[k]
            );
            if let Some(tip) = &self.tip_deflection {
                let _ = write!(out, ",{:?}", tip.get(k).copied().unwrap_or(f64::NAN));
            }
            out.push('\n');
        }
        out
    }

    /// Writes [`Record::to_csv`] to `path`.
    ///
    /// # Errors
    /// [`IdentifyError::Io`] if the file cannot be written.
    pub fn write_csv(&self, path: impl AsRef<Path>) -> Result<(), IdentifyError> {
        let path = path.as_ref();
        std::fs::write(path, self.to_csv()).map_err(|e| IdentifyError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })
    }

    /// Checks what [`Record::parse_csv`] checks of a file: equal lengths, finite values, at
    /// least [`MIN_ROWS`] samples, strictly increasing and uniform t. Errors name the source
    /// `record` and the line each sample would have in [`Record::to_csv`] (sample k on line
    /// k + 2).
    ///
    /// # Errors
    /// As [`Record::parse_csv`] for the checks above (not the parsing ones).
    pub fn validate(&self) -> Result<(), IdentifyError> {
        let n = self.t.len();
        let mut channels: Vec<(&'static str, &[f64])> = vec![
            ("t", &self.t),
            ("torque", &self.torque),
            ("theta", &self.theta),
        ];
        if let Some(tip) = &self.tip_deflection {
            channels.push(("tip_deflection", tip));
        }
        for &(name, x) in &channels[1..] {
            if x.len() != n {
                return Err(IdentifyError::DimensionMismatch {
                    what: name,
                    expected: n,
                    got: x.len(),
                });
            }
        }
        let source = "record";
        for (name, x) in channels {
            if let Some(k) = x.iter().position(|v| !v.is_finite()) {
                return Err(IdentifyError::NonFinite {
                    source_name: source.to_string(),
                    line: k as u64 + 2,
                    column: name,
                    text: format!("{:?}", x[k]),
                });
            }
        }
        check_time(&self.t, source, |k| k as u64 + 2, n as u64 + 1)
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether the record has no samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// The mean sampling interval (t_last − t_first) / (len − 1); NaN for fewer than 2 samples.
    pub fn dt(&self) -> f64 {
        match (self.t.first(), self.t.last()) {
            (Some(a), Some(b)) if self.t.len() >= 2 => (b - a) / (self.t.len() - 1) as f64,
            _ => f64::NAN,
        }
    }
}

fn parse(bytes: &[u8], source: &str) -> Result<Record, IdentifyError> {
    let mut reader = ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .trim(Trim::All)
        .from_reader(bytes);
    let csv_error = |e: csv::Error, line: u64| IdentifyError::Csv {
        source_name: source.to_string(),
        line: e.position().map_or(line, |p| p.line()),
        message: e.to_string(),
    };
    let mut row = ByteRecord::new();
    let header_found = reader
        .read_byte_record(&mut row)
        .map_err(|e| csv_error(e, 1))?;
    let header_line = row.position().map_or(1, |p| p.line());
    let names: Vec<String> = if header_found {
        row.iter()
            .enumerate()
            .map(|(i, f)| {
                let name = String::from_utf8_lossy(f);
                let name = if i == 0 {
                    name.trim_start_matches('\u{feff}')
                } else {
                    &name
                };
                name.trim().to_string()
            })
            .collect()
    } else {
        Vec::new()
    };
    let find = |column: &'static str| -> Result<Option<usize>, IdentifyError> {
        let mut at = names.iter().enumerate().filter(|(_, n)| *n == column);
        match (at.next(), at.next()) {
            (Some(_), Some(_)) => Err(IdentifyError::DuplicateColumn {
                source_name: source.to_string(),
                line: header_line,
                column,
            }),
            (first, _) => Ok(first.map(|(i, _)| i)),
        }
    };
    let require = |column: &'static str| -> Result<usize, IdentifyError> {
        find(column)?.ok_or_else(|| IdentifyError::MissingColumn {
            source_name: source.to_string(),
            line: header_line,
            column,
            found: names.clone(),
        })
    };
    let columns = [require("t")?, require("torque")?, require("theta")?];
    let tip_column = find("tip_deflection")?;

    let mut data: [Vec<f64>; 4] = Default::default();
    let mut lines: Vec<u64> = Vec::new();
    let mut last_line = header_line;
    loop {
        match reader.read_byte_record(&mut row) {
            Ok(true) => {}
            Ok(false) => break,
            Err(e) => return Err(csv_error(e, last_line + 1)),
        }
        let line = row.position().map_or(last_line + 1, |p| p.line());
        last_line = line;
        if row.len() != names.len() {
            return Err(IdentifyError::FieldCount {
                source_name: source.to_string(),
                line,
                expected: names.len(),
                got: row.len(),
            });
        }
        let used = columns.iter().copied().map(Some).chain([tip_column]);
        for ((name, column), values) in COLUMNS.iter().zip(used).zip(data.iter_mut()) {
            if let Some(c) = column {
                values.push(number(row.get(c).unwrap_or_default(), source, line, name)?);
            }
        }
        lines.push(line);
    }
    let [t, torque, theta, tip] = data;
    check_time(
        &t,
        source,
        |k| lines.get(k).copied().unwrap_or(0),
        last_line,
    )?;
    Ok(Record {
        t,
        torque,
        theta,
        tip_deflection: tip_column.map(|_| tip),
    })
}

/// Parses one field as a finite number.
fn number(
    field: &[u8],
    source: &str,
    line: u64,
    column: &'static str,
) -> Result<f64, IdentifyError> {
    let text = String::from_utf8_lossy(field);
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(IdentifyError::NonFinite {
            source_name: source.to_string(),
            line,
            column,
            text: quote(&text),
        }),
        Err(_) => Err(IdentifyError::InvalidNumber {
            source_name: source.to_string(),
            line,
            column,
            text: quote(&text),
        }),
    }
}

/// The text of a field for an error message, cut to [`QUOTE_CHARS`] characters.
fn quote(text: &str) -> String {
    match text.char_indices().nth(QUOTE_CHARS) {
        Some((end, _)) => format!("{}…", &text[..end]),
        None => text.to_string(),
    }
}

/// Checks that there are at least [`MIN_ROWS`] finite samples of t, strictly increasing and
/// uniform to [`TIME_UNIFORMITY`]; `line_of(k)` is the line of sample k, `last_line` the line
/// the data ends on.
fn check_time(
    t: &[f64],
    source: &str,
    line_of: impl Fn(usize) -> u64,
    last_line: u64,
) -> Result<(), IdentifyError> {
    if t.len() < MIN_ROWS {
        return Err(IdentifyError::TooFewRows {
            source_name: source.to_string(),
            line: last_line,
            rows: t.len(),
            minimum: MIN_ROWS,
        });
    }
    for k in 1..t.len() {
        // Not `t[k] <= t[k - 1]`: a NaN must not pass.
        if t[k].partial_cmp(&t[k - 1]) != Some(std::cmp::Ordering::Greater) {
            return Err(IdentifyError::TimeNotIncreasing {
                source_name: source.to_string(),
                line: line_of(k),
                row: k,
                previous: t[k - 1],
                value: t[k],
            });
        }
    }
    let mean_step = (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64;
    for k in 1..t.len() {
        let step = t[k] - t[k - 1];
        let deviation = (step - mean_step).abs() / mean_step;
        // A non-finite step or mean (t spanning more than f64::MAX) fails here too.
        if deviation.is_nan() || deviation > TIME_UNIFORMITY {
            return Err(IdentifyError::TimeNotUniform {
                source_name: source.to_string(),
                line: line_of(k),
                row: k,
                value: t[k],
                step,
                mean_step,
                deviation,
                tolerance: TIME_UNIFORMITY,
            });
        }
    }
    Ok(())
}
