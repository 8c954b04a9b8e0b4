//! The TOML tables of scenario, arm and sweep files, and reading them with errors that name the
//! file, the `table.key`, the value and the line the user wrote.

use super::ScenarioError;
use flexarm_dynamics::modes::{Beam, BeamParameters, ModeBasis, ModesError};
use flexarm_dynamics::{Arm, DynamicsError};
use serde::Deserialize;
use std::io::Read as _;
use std::path::Path;

/// The largest scenario, arm or sweep file read (4 MiB; the paper's files are a few hundred
/// bytes).
pub const MAX_INPUT_BYTES: u64 = 4 * 1024 * 1024;

/// The most modes the `[arm]` table accepts (the `flexarm modes` table; models for simulation
/// and analysis have a lower limit).
pub const MAX_TABLE_MODES: i64 = 100_000;

/// The `[arm]` table (see the README).
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ArmTable {
    /// L (required).
    pub length: f64,
    /// ρA (required).
    pub mass_per_length: f64,
    /// EI (required).
    pub flexural_rigidity: f64,
    /// M_L (default 0).
    #[serde(default)]
    pub payload_mass: f64,
    /// J_L (default 0).
    #[serde(default)]
    pub payload_inertia: f64,
    /// I_0 (default 0).
    #[serde(default)]
    pub hub_inertia: f64,
    /// m (default 2).
    #[serde(default = "default_modes")]
    pub modes: i64,
    /// `"clamped-mass"` (default) or `"clamped-free"`.
    #[serde(default = "default_basis")]
    pub mode_basis: String,
    /// c in f_i = c·√k_i (default 0).
    #[serde(default)]
    pub modal_damping: f64,
}

fn default_modes() -> i64 {
    2
}
fn default_basis() -> String {
    "clamped-mass".into()
}

/// `[plant]`: overrides of physical keys for the true plant (which keeps the controller's mode
/// shapes, extended to `modes` ≥ the controller's), and the plant wrappers.
#[derive(Debug, Clone, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub(crate) struct PlantTable {
    pub length: Option<f64>,
    pub mass_per_length: Option<f64>,
    pub flexural_rigidity: Option<f64>,
    pub payload_mass: Option<f64>,
    pub payload_inertia: Option<f64>,
    pub hub_inertia: Option<f64>,
    pub modal_damping: Option<f64>,
    pub payload_scale: Option<f64>,
    pub modes: Option<i64>,
    pub mode_basis: Option<toml::Value>,
    pub torque_limit: Option<f64>,
    pub hub_viscous_friction: Option<f64>,
    pub hub_coulomb_friction: Option<f64>,
    pub hub_friction_velocity: Option<f64>,
    pub actuator_time_constant: Option<f64>,
}

#[derive(Debug, Clone, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub(crate) struct TrajectoryTable {
    pub kind: Option<String>,
    pub start_deg: Option<f64>,
    pub end_deg: Option<f64>,
    pub duration: Option<f64>,
    pub smoothness: Option<i64>,
    pub shaper: Option<String>,
    pub shaper_modes: Option<i64>,
    pub shaper_vtol: Option<f64>,
}

#[derive(Debug, Clone, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub(crate) struct ControllerTable {
    pub kind: Option<String>,
    pub kp: Option<f64>,
    pub kv: Option<f64>,
    pub eta: Option<f64>,
    pub compensate_damping: Option<bool>,
    pub allow_unstable: Option<bool>,
    pub preactuation: Option<f64>,
    pub postactuation: Option<f64>,
}

#[derive(Debug, Clone, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub(crate) struct SimulationTable {
    pub duration: Option<f64>,
    pub sample_time: Option<f64>,
    pub solver: Option<String>,
    pub rtol: Option<f64>,
    pub atol: Option<f64>,
    pub substeps: Option<i64>,
    pub nodes: Option<i64>,
    pub max_state_norm: Option<f64>,
    pub record_every: Option<i64>,
    pub max_rhs_evaluations: Option<i64>,
}

#[derive(Debug, Clone, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub(crate) struct InitialTable {
    pub theta: Option<f64>,
    pub theta_dot: Option<f64>,
    pub delta: Option<Vec<f64>>,
    pub delta_dot: Option<Vec<f64>>,
}

/// `noise_std`: one σ for every channel, or one per channel.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(untagged)]
pub(crate) enum NoiseStd {
    One(f64),
    PerChannel(Vec<f64>),
}

#[derive(Debug, Clone, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub(crate) struct SensorTable {
    pub encoder_counts_per_rev: Option<i64>,
    pub noise_std: Option<NoiseStd>,
    pub noise_seed: Option<i64>,
    pub delay_samples: Option<i64>,
}

/// The `[sweep]` table of a sweep file.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub(crate) struct SweepTable {
    pub parameter: String,
    pub from: f64,
    pub to: f64,
    pub count: i64,
    pub draws: Option<String>,
    pub seed: Option<i64>,
    pub metric: Option<String>,
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ScenarioFile {
    pub arm: Option<ArmTable>,
    pub plant: Option<PlantTable>,
    pub trajectory: Option<TrajectoryTable>,
    pub controller: Option<ControllerTable>,
    pub simulation: Option<SimulationTable>,
    pub initial: Option<InitialTable>,
    pub sensor: Option<SensorTable>,
    pub sweep: Option<SweepTable>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ArmOnlyFile {
    arm: ArmTable,
}

/// The physical keys of an arm table, for errors that all of them may have caused.
const PHYSICAL_KEYS: [&str; 6] = [
    "length",
    "mass_per_length",
    "flexural_rigidity",
    "payload_mass",
    "payload_inertia",
    "hub_inertia",
];

/// At most `max` characters of `s`, with "…" when cut (messages never echo huge inputs).
pub fn shorten(s: &str, max: usize) -> String {
    if s.chars().count() <= max {
        s.to_string()
    } else {
        let mut t: String = s.chars().take(max).collect();
        t.push('…');
        t
    }
}

/// Error context: the file being read.
pub(crate) struct Ctx<'a> {
    pub path: &'a str,
}

impl Ctx<'_> {
    pub fn invalid(&self, key: &str, value: impl ToString, reason: impl ToString) -> ScenarioError {
        ScenarioError::Invalid {
            path: self.path.into(),
            key: key.into(),
            value: shorten(&value.to_string(), 80),
            reason: shorten(&reason.to_string(), 400),
        }
    }

    /// `v` if it lies in `range`, else the error "must be an integer in `shown`" naming `key`
    /// (the one check of every bounded integer key).
    pub fn int_in(
        &self,
        key: &str,
        v: i64,
        range: std::ops::RangeInclusive<i64>,
        shown: &str,
    ) -> Result<i64, ScenarioError> {
        if range.contains(&v) {
            Ok(v)
        } else {
            Err(self.invalid(key, v, format!("must be an integer in {shown}")))
        }
    }

    /// Deserializes `text`, reporting the `table.key` path, the line and the decoder's message.
    pub fn parse<T: serde::de::DeserializeOwned>(&self, text: &str) -> Result<T, ScenarioError> {
        let de = toml::Deserializer::new(text);
        serde_path_to_error::deserialize(de).map_err(|e| {
            let path = e.path().to_string();
            let inner = e.into_inner();
            let line = inner
                .span()
                .map(|r| text[..r.start.min(text.len())].matches('\n').count() + 1);
            let key = if path.is_empty() || path == "." {
                None
            } else {
                Some(path)
            };
            ScenarioError::Parse {
                path: self.path.into(),
                key,
                line,
                message: shorten(inner.message().trim(), 300),
            }
        })
    }

    /// Maps a model error to the key of `table` it concerns.
    pub fn model(&self, table: &str, e: ModesError) -> ScenarioError {
        match e {
            ModesError::InvalidParameter {
                field,
                value,
                reason,
            } => self.invalid(&format!("{table}.{field}"), value, reason),
            ModesError::DegenerateParameters { ref parameters, .. } => {
                let keys: Vec<&str> = parameters.iter().map(|(k, _)| *k).collect();
                let values: Vec<String> = parameters.iter().map(|(_, v)| v.to_string()).collect();
                self.invalid(&self.keys(table, &keys), values.join(", "), &e)
            }
            ModesError::NonFinite { ref keys, .. } => {
                self.invalid(&self.keys(table, keys), "(as given)", &e)
            }
            ModesError::TooManyModes { requested, .. } => {
                self.invalid(&format!("{table}.modes"), requested, &e)
            }
            other => self.invalid(table, "(its parameters)", other),
        }
    }

    /// `table.a, table.b` for the keys `a`, `b` (or the table alone without keys).
    fn keys(&self, table: &str, keys: &[&str]) -> String {
        if keys.is_empty() {
            return table.to_string();
        }
        keys.iter()
            .map(|k| format!("{table}.{k}"))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// Maps a dynamics error to the key of `table` it concerns.
    pub fn dynamics(&self, table: &str, e: DynamicsError) -> ScenarioError {
        match e {
            DynamicsError::InvalidParameter {
                field,
                value,
                reason,
            } => self.invalid(&format!("{table}.{field}"), value, reason),
            DynamicsError::Modes(m) => self.model(table, m),
            DynamicsError::NonFinite { ref keys, .. } => {
                self.invalid(&self.keys(table, keys), "(as given)", &e)
            }
            DynamicsError::TooManyModes { requested, .. } => {
                self.invalid(&format!("{table}.modes"), requested, &e)
            }
            DynamicsError::NotPositiveDefinite => self.invalid(
                &self.keys(table, &PHYSICAL_KEYS),
                "(as given)",
                "the inertia matrix is numerically not positive definite: the parameters are too extreme for f64",
            ),
            other => self.invalid(table, "(its parameters)", other),
        }
    }
}

pub(crate) fn finite_non_negative(ctx: &Ctx<'_>, key: &str, v: f64) -> Result<f64, ScenarioError> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(ctx.invalid(key, v, "must be finite and >= 0"))
    }
}

impl ArmTable {
    pub(crate) fn validate(&self, ctx: &Ctx<'_>) -> Result<Arm, ScenarioError> {
        let beam = Beam::new(BeamParameters {
            length: self.length,
            mass_per_length: self.mass_per_length,
            flexural_rigidity: self.flexural_rigidity,
            payload_mass: self.payload_mass,
            payload_inertia: self.payload_inertia,
        })
        .map_err(|e| ctx.model("arm", e))?;
        ctx.int_in(
            "arm.modes",
            self.modes,
            0..=MAX_TABLE_MODES,
            &format!("0..={MAX_TABLE_MODES}"),
        )?;
        let basis = self
            .mode_basis
            .parse::<ModeBasis>()
            .map_err(|e| ctx.invalid("arm.mode_basis", format!("{:?}", self.mode_basis), e))?;
        Arm::new(
            beam,
            self.hub_inertia,
            self.modes as usize,
            basis,
            self.modal_damping,
        )
        .map_err(|e| ctx.dynamics("arm", e))
    }
}

/// Parses and validates a file holding an `[arm]` table only.
pub fn parse_arm(text: &str, path: &str) -> Result<Arm, ScenarioError> {
    let ctx = Ctx { path };
    let file: ArmOnlyFile = ctx.parse(text)?;
    file.arm.validate(&ctx)
}

/// Reads, parses and validates an arm file.
pub fn read_arm(path: &Path) -> Result<Arm, ScenarioError> {
    let shown = path.display().to_string();
    let text = read(path)?;
    parse_arm(&text, &shown)
}

/// Reads an input file of at most [`MAX_INPUT_BYTES`] bytes of UTF-8 text.
pub fn read(path: &Path) -> Result<String, ScenarioError> {
    let shown = path.display().to_string();
    let io = |source| ScenarioError::Io {
        path: shown.clone(),
        source,
    };
    let file = std::fs::File::open(path).map_err(io)?;
    if file.metadata().map_err(io)?.is_dir() {
        return Err(io(std::io::Error::other("is a directory")));
    }
    let mut bytes = Vec::new();
    file.take(MAX_INPUT_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(io)?;
    if bytes.len() as u64 > MAX_INPUT_BYTES {
        return Err(ScenarioError::TooLarge {
            path: shown,
            limit: MAX_INPUT_BYTES,
        });
    }
    String::from_utf8(bytes).map_err(|e| ScenarioError::Parse {
        path: shown,
        key: None,
        line: None,
        message: format!(
            "not UTF-8 text (invalid byte at offset {})",
            e.utf8_error().valid_up_to()
        ),
    })
}
