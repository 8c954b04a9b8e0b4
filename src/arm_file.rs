//! The `[arm]` table shared by every flexarm input file.
//!
//! ```toml
//! [arm]
//! length = 4.0             # L                       (required)
//! mass_per_length = 0.0053 # rho*A                   (required)
//! flexural_rigidity = 28.6 # E*I                     (required)
//! payload_mass = 0.0025    # M_L                     (default 0)
//! payload_inertia = 0.0    # J_L                     (default 0)
//! hub_inertia = 1.0        # I_0, used by the dynamics (default 0)
//! modes = 2                # m                       (default 2)
//! mode_basis = "clamped-mass"   # or "clamped-free"  (default "clamped-mass")
//! modal_damping = 0.0      # c in f_i = c*sqrt(k_i)  (default 0)
//! ```
//!
//! Unknown keys, wrong types and invalid values are errors naming the key.

use flexarm_dynamics::Arm;
use flexarm_modes::{Beam, BeamParameters, ModeBasis};
use serde::Deserialize;
use std::path::Path;

/// Errors of reading an input file.
#[derive(Debug, thiserror::Error)]
pub enum InputError {
    /// The file could not be read.
    #[error("cannot read `{path}`: {source}")]
    Io {
        /// The file.
        path: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// TOML syntax, unknown key, missing key or wrong type (the message names the key).
    #[error("{path}: {message}")]
    Parse {
        /// The file.
        path: String,
        /// What the TOML decoder reported.
        message: String,
    },
    /// A key has a value outside its admissible range.
    #[error("{path}: invalid value for `{key}` = {value}: {reason}")]
    Invalid {
        /// The file.
        path: String,
        /// The offending key, e.g. `arm.length`.
        key: String,
        /// The rejected value, as written.
        value: String,
        /// What it must satisfy.
        reason: String,
    },
}

/// The `[arm]` table as written in the file (see the module docs for keys and defaults).
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ArmTable {
    /// L.
    pub length: f64,
    /// ρA.
    pub mass_per_length: f64,
    /// EI.
    pub flexural_rigidity: f64,
    /// M_L.
    #[serde(default)]
    pub payload_mass: f64,
    /// J_L.
    #[serde(default)]
    pub payload_inertia: f64,
    /// I_0.
    #[serde(default)]
    pub hub_inertia: f64,
    /// m (number of assumed modes).
    #[serde(default = "default_modes")]
    pub modes: i64,
    /// `"clamped-mass"` or `"clamped-free"`.
    #[serde(default = "default_basis")]
    pub mode_basis: String,
    /// c in f_i = c·√k_i.
    #[serde(default)]
    pub modal_damping: f64,
}

fn default_modes() -> i64 {
    2
}
fn default_basis() -> String {
    "clamped-mass".into()
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ArmFile {
    arm: ArmTable,
}

impl ArmTable {
    /// Validates the table into an [`Arm`]; `path` is used in error messages.
    pub fn validate(&self, path: &str) -> Result<Arm, InputError> {
        let invalid = |key: &str, value: String, reason: &str| InputError::Invalid {
            path: path.into(),
            key: format!("arm.{key}"),
            value,
            reason: reason.into(),
        };
        let beam = Beam::new(BeamParameters {
            length: self.length,
            mass_per_length: self.mass_per_length,
            flexural_rigidity: self.flexural_rigidity,
            payload_mass: self.payload_mass,
            payload_inertia: self.payload_inertia,
        })
        .map_err(|e| match e {
            flexarm_modes::ModesError::InvalidParameter {
                field,
                value,
                reason,
            } => invalid(field, value.to_string(), reason),
            other => invalid("?", String::new(), &other.to_string()),
        })?;
        for (key, v) in [
            ("hub_inertia", self.hub_inertia),
            ("modal_damping", self.modal_damping),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(invalid(key, v.to_string(), "must be finite and >= 0"));
            }
        }
        if !(0..=100_000).contains(&self.modes) {
            return Err(invalid(
                "modes",
                self.modes.to_string(),
                "must be an integer in 0..=100000",
            ));
        }
        let basis = self.mode_basis.parse::<ModeBasis>().map_err(|e| {
            invalid(
                "mode_basis",
                format!("{:?}", self.mode_basis),
                &e.to_string(),
            )
        })?;
        Arm::new(
            beam,
            self.hub_inertia,
            self.modes as usize,
            basis,
            self.modal_damping,
        )
        .map_err(|e| invalid("?", String::new(), &e.to_string()))
    }
}

/// Parses and validates the `[arm]` table of TOML text (a file holding only `[arm]`).
pub fn parse_arm(text: &str, path: &str) -> Result<Arm, InputError> {
    let file: ArmFile = toml::from_str(text).map_err(|e| InputError::Parse {
        path: path.into(),
        message: e.message().to_string() + &span_hint(text, e.span()),
    })?;
    file.arm.validate(path)
}

/// Reads, parses and validates an arm file.
pub fn read_arm(path: &Path) -> Result<Arm, InputError> {
    let shown = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| InputError::Io {
        path: shown.clone(),
        source,
    })?;
    parse_arm(&text, &shown)
}

/// " (at `table.key`, line N)" for a TOML error span, so the user finds the key even where the
/// decoder's message (e.g. a wrong type) does not name it.
pub(crate) fn span_hint(text: &str, span: Option<std::ops::Range<usize>>) -> String {
    let Some(r) = span else {
        return String::new();
    };
    let start = r.start.min(text.len());
    let line_no = text[..start].matches('\n').count() + 1;
    let line_start = text[..start].rfind('\n').map_or(0, |i| i + 1);
    let line = text[line_start..].lines().next().unwrap_or("");
    let key = line
        .split_once('=')
        .map(|(k, _)| k.trim().trim_matches('"').to_string());
    let table = text[..line_start]
        .lines()
        .rev()
        .map(str::trim)
        .find(|l| l.starts_with('[') && l.ends_with(']'))
        .map(|l| l.trim_matches(|c| c == '[' || c == ']').trim().to_string());
    match (table, key) {
        (Some(t), Some(k)) => format!(" (at `{t}.{k}`, line {line_no})"),
        (None, Some(k)) => format!(" (at `{k}`, line {line_no})"),
        _ => format!(" (line {line_no})"),
    }
}
