//! The TOML tables of scenario, arm and sweep files, and reading them with errors that name the
//! file, the `table.key`, the value and the line the user wrote.

use super::ScenarioError;
use flexarm_dynamics::modes::{Beam, BeamParameters, ModeBasis, ModesError};
use flexarm_dynamics::{Arm, DynamicsError};
use serde::Deserialize;
use std::io::Read as _;
use std::path::Path;

/// The largest scenario, arm, sweep or shard file read (4 MiB; the paper's files are a few
/// hundred bytes).
pub const MAX_INPUT_BYTES: u64 = 4 * 1024 * 1024;

/// The largest CSV data file read (1 GiB, about 4·10⁷ numbers): a run's `trajectory.csv` (for
/// plots, animations and records), a record to identify from, a shard's `sweep.csv`. A longer
/// run can be recorded sparser with `simulation.record_every`.
pub const MAX_DATA_BYTES: u64 = 1024 * 1024 * 1024;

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
    pub torque_noise_std: Option<f64>,
    pub torque_noise_seed: Option<i64>,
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
    pub q: Option<Vec<f64>>,
    pub r: Option<f64>,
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

/// One `[[measurement]]` entry: a reading of a rig's sensor.
#[derive(Debug, Clone, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub(crate) struct MeasurementTable {
    pub kind: Option<String>,
    pub noise_std: Option<f64>,
    pub noise_seed: Option<i64>,
    pub delay_samples: Option<i64>,
    pub every: Option<i64>,
    pub counts_per_rev: Option<i64>,
    pub position: Option<f64>,
}

/// The `[estimator]` table.
#[derive(Debug, Clone, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub(crate) struct EstimatorTable {
    pub kind: Option<String>,
    pub process_noise: Option<f64>,
    pub radius: Option<f64>,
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
    pub measurement: Option<Vec<MeasurementTable>>,
    pub estimator: Option<EstimatorTable>,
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

/// A decoder message on one line (the TOML parser puts its expectations on a second one),
/// each `quoted` name in it (an unknown key echoed back) cut to 80 characters as values are.
fn clean_message(message: &str) -> String {
    let one_line = message
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect::<Vec<_>>()
        .join("; ");
    one_line
        .split('`')
        .enumerate()
        .map(|(i, part)| {
            if i % 2 == 1 {
                shorten(part, 80)
            } else {
                part.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("`")
}

/// The `table.key` that line `line` (1-based) of the TOML `text` assigns, read from the text
/// itself: the last `[table]` or `[[table]]` header above it and the key before its `=`
/// (bare, dotted or quoted). `None` when the line is not a `key = value` line.
///
/// Used for the parser's own errors, which carry a position but no key.
pub(crate) fn key_at_line(text: &str, line: usize) -> Option<String> {
    let mut table = String::new();
    for (i, raw) in text.lines().enumerate() {
        let l = raw.trim();
        if i + 1 == line {
            let (key, _) = l.split_once('=')?;
            let key = toml_key(key)?;
            return Some(if table.is_empty() {
                key
            } else {
                format!("{table}.{key}")
            });
        }
        if let Some(header) = l.strip_prefix('[') {
            let header = header.strip_prefix('[').unwrap_or(header);
            if let Some((name, _)) = header.split_once(']') {
                table = toml_key(name).unwrap_or_default();
            }
        }
    }
    None
}

/// A TOML key as written (`a`, `a.b`, `"a b"`, `'a'`), its parts joined by `.`; `None` if the
/// text is not a key.
fn toml_key(text: &str) -> Option<String> {
    let parts: Vec<String> = text
        .split('.')
        .map(|p| {
            let p = p.trim();
            let unquoted = p
                .strip_prefix('"')
                .and_then(|q| q.strip_suffix('"'))
                .or_else(|| p.strip_prefix('\'').and_then(|q| q.strip_suffix('\'')));
            match unquoted {
                Some(q) => Some(q.to_string()),
                None if !p.is_empty()
                    && p.chars()
                        .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-') =>
                {
                    Some(p.to_string())
                }
                None => None,
            }
        })
        .collect::<Option<_>>()?;
    Some(parts.join("."))
}

/// Error context: the file being read.
pub(crate) struct Ctx<'a> {
    pub path: &'a str,
}

impl Ctx<'_> {
    /// An error naming `link` for a chain file (`[[link]]` tables) given where a one-link file
    /// is read (a scenario, an arm or a sweep file), which serde would report as "unknown
    /// field `link`, expected `arm`".
    pub fn one_link_only(&self, text: &str) -> Result<(), ScenarioError> {
        if super::is_chain_text(text) {
            return Err(self.invalid(
                "link",
                "[[link]] tables",
                "a chain file, where this command reads a one-link file (an [arm] table); chain files are read by flexarm run, flexarm modes --arm, and the run directories they write by plot and animate",
            ));
        }
        Ok(())
    }

    pub fn invalid(&self, key: &str, value: impl ToString, reason: impl ToString) -> ScenarioError {
        let value = value.to_string();
        // A number in a fixed form of hundreds of digits (1e300, 5e-324) in scientific notation.
        let value = match value.parse::<f64>() {
            Ok(v) if value.len() > 20 => flexarm_dynamics::modes::shown(v),
            _ => value,
        };
        ScenarioError::Invalid {
            path: self.path.into(),
            key: key.into(),
            value: shorten(&value, 80),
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

    /// `Ok` if every entry of the array `v` at `key` passes `ok`, else the error naming the
    /// first that does not as `key[i]`, with its value and `reason` (the one check of the
    /// entries of a number array).
    pub fn entries(
        &self,
        key: &str,
        v: &[f64],
        ok: impl Fn(f64) -> bool,
        reason: &str,
    ) -> Result<(), ScenarioError> {
        match v.iter().position(|&x| !ok(x)) {
            Some(i) => Err(self.invalid(&format!("{key}[{i}]"), v[i], reason)),
            None => Ok(()),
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
                // Errors of the TOML syntax (a number out of range, the nesting limit) come
                // before any key is decoded: name the key the line assigns, when it has one.
                line.and_then(|l| key_at_line(text, l))
            } else {
                Some(path)
            };
            ScenarioError::Parse {
                path: self.path.into(),
                key: key.map(|k| shorten(&k, 80)),
                line,
                message: shorten(&clean_message(inner.message().trim()), 300),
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
                let values: Vec<String> = parameters
                    .iter()
                    .map(|(_, v)| flexarm_dynamics::modes::shown(*v))
                    .collect();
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
///
/// # Errors
///
/// [`ScenarioError::Parse`] when `text` is not valid TOML, has no `[arm]` table or anything besides
/// it, or an `arm` key that is unknown, missing (`length`, `mass_per_length` and
/// `flexural_rigidity` are required) or of the wrong type; [`ScenarioError::Invalid`], naming the
/// `arm.*` keys to blame, when a value is out of range (a length, mass per length or flexural
/// rigidity that is not finite and > 0, a negative payload, `modes` outside
/// 0..=[`MAX_TABLE_MODES`], an unknown `mode_basis`, ...) or the parameters give no usable model.
/// Both name `path`.
pub fn parse_arm(text: &str, path: &str) -> Result<Arm, ScenarioError> {
    let ctx = Ctx { path };
    ctx.one_link_only(text)?;
    let file: ArmOnlyFile = ctx.parse(text)?;
    file.arm.validate(&ctx)
}

/// Reads, parses and validates an arm file.
///
/// # Errors
///
/// Those of [`read`] ([`ScenarioError::Io`], [`ScenarioError::NotAFile`],
/// [`ScenarioError::TooLarge`], and [`ScenarioError::Parse`] for text that is not UTF-8), then
/// those of [`parse_arm`].
pub fn read_arm(path: &Path) -> Result<Arm, ScenarioError> {
    let shown = path.display().to_string();
    let text = read(path)?;
    parse_arm(&text, &shown)
}

/// Reads an input file of at most [`MAX_INPUT_BYTES`] bytes of UTF-8 text (a scenario, arm,
/// sweep or shard file); see [`read_text`].
///
/// # Errors
///
/// Those of [`read_text`]: [`ScenarioError::Io`] when the file cannot be opened or read,
/// [`ScenarioError::NotAFile`] for a directory, a FIFO, a socket or a device other than
/// `/dev/null`, [`ScenarioError::TooLarge`] beyond [`MAX_INPUT_BYTES`], and
/// [`ScenarioError::Parse`] for text that is not UTF-8.
pub fn read(path: &Path) -> Result<String, ScenarioError> {
    read_text(path, MAX_INPUT_BYTES)
}

/// Reads the bytes of the regular file `path`, of at most `limit` bytes.
///
/// Refused at once, before anything is read: a directory, a FIFO (opening one would wait for a
/// writer), a socket, a block device and every character device but `/dev/null` (which reads as
/// an empty file; `/dev/zero` or `/dev/urandom` would never end), and a regular file whose size
/// exceeds `limit`. A file that grows past `limit` while it is read is refused too (at most
/// `limit + 1` bytes are ever read).
///
/// # Errors
///
/// [`ScenarioError::Io`] when the file cannot be opened or read, [`ScenarioError::NotAFile`]
/// for the kinds above and [`ScenarioError::TooLarge`] beyond `limit`; each names `path` as it
/// displays.
///
/// ```
/// use flexarm_sim::scenario::{read_bytes, ScenarioError, MAX_INPUT_BYTES};
/// let e = read_bytes(std::path::Path::new("/dev/zero"), MAX_INPUT_BYTES).unwrap_err();
/// assert!(matches!(e, ScenarioError::NotAFile { .. }), "{e}");
/// assert!(read_bytes(std::path::Path::new("/dev/null"), MAX_INPUT_BYTES)?.is_empty());
/// # Ok::<(), ScenarioError>(())
/// ```
pub fn read_bytes(path: &Path, limit: u64) -> Result<Vec<u8>, ScenarioError> {
    let shown = path.display().to_string();
    let io = |source| ScenarioError::Io {
        path: shown.clone(),
        source,
    };
    // Decided on the metadata (symbolic links followed) before opening: opening a FIFO blocks.
    let meta = std::fs::metadata(path).map_err(io)?;
    if let Some(kind) = not_a_file(&meta) {
        return Err(ScenarioError::NotAFile { path: shown, kind });
    }
    let too_large = || ScenarioError::TooLarge {
        path: shown.clone(),
        limit,
    };
    if meta.is_file() && meta.len() > limit {
        return Err(too_large());
    }
    let file = std::fs::File::open(path).map_err(io)?;
    let mut bytes = Vec::new();
    file.take(limit.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(io)?;
    if bytes.len() as u64 > limit {
        return Err(too_large());
    }
    Ok(bytes)
}

/// What a path that is not a regular file is, for [`read_bytes`]; `None` for a regular file
/// and for `/dev/null`.
fn not_a_file(meta: &std::fs::Metadata) -> Option<&'static str> {
    let t = meta.file_type();
    if t.is_file() {
        return None;
    }
    if t.is_dir() {
        return Some("a directory");
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::{FileTypeExt as _, MetadataExt as _};
        if t.is_fifo() {
            return Some("a FIFO (named pipe)");
        }
        if t.is_socket() {
            return Some("a socket");
        }
        if t.is_block_device() {
            return Some("a block device");
        }
        if t.is_char_device() {
            let null = std::fs::metadata("/dev/null").ok();
            if null.is_some_and(|n| n.file_type().is_char_device() && n.rdev() == meta.rdev()) {
                return None;
            }
            return Some("a character device");
        }
    }
    Some("not a regular file")
}

/// Reads the UTF-8 text of the regular file `path`, of at most `limit` bytes (see
/// [`read_bytes`] for what is refused).
///
/// # Errors
///
/// Those of [`read_bytes`], and [`ScenarioError::Parse`] for text that is not UTF-8 (naming
/// the offset of the first invalid byte).
pub fn read_text(path: &Path, limit: u64) -> Result<String, ScenarioError> {
    let bytes = read_bytes(path, limit)?;
    String::from_utf8(bytes).map_err(|e| ScenarioError::Parse {
        path: path.display().to_string(),
        key: None,
        line: None,
        message: format!(
            "not UTF-8 text (invalid byte at offset {})",
            e.utf8_error().valid_up_to()
        ),
    })
}
