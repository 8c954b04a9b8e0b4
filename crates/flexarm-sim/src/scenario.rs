//! Scenario files: the `[arm]` table (the controller's model) and optional `[plant]`,
//! `[trajectory]`, `[controller]` and `[simulation]` tables. Every key and default is listed in
//! the README; the defaults are the paper's §5 set-up.
//!
//! ```toml
//! [arm]                      # optional: the benchmark arm if absent
//! length = 4.0
//! mass_per_length = 0.0053
//! flexural_rigidity = 28.6
//! [plant]                    # optional overrides for the true plant
//! payload_scale = 2.0
//! [trajectory]
//! kind = "cycloidal"         # or "polynomial"
//! [controller]
//! kind = "point-inversion"
//! eta = 0.9
//! [simulation]
//! solver = "dop853"
//! ```

use crate::{simulate, Settings, SimError, Simulation, Solver};
use flexarm_control::{
    ControlError, Controller, Cycloidal, Gains, InversionOptions, JointInversion, Pd,
    PointInversion, RestToRest, Trajectory,
};
use flexarm_dynamics::modes::{Beam, BeamParameters, ModeBasis, ModesError};
use flexarm_dynamics::{Arm, DynamicsError, FlexibleArm};
use serde::Deserialize;
use std::path::Path;

/// Errors of reading a scenario or arm file; each names the file and the key.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("cannot read `{path}`: {source}")]
    Io {
        /// The file.
        path: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// TOML syntax, unknown key, missing key or wrong type.
    #[error("{path}: {message}")]
    Parse {
        /// The file.
        path: String,
        /// What the decoder reported, with the key and line.
        message: String,
    },
    /// A key has a value outside its admissible range.
    #[error("{path}: invalid value for `{key}` = {value}: {reason}")]
    Invalid {
        /// The file.
        path: String,
        /// The key, e.g. `controller.eta`.
        key: String,
        /// The value as given.
        value: String,
        /// What it must satisfy.
        reason: String,
    },
}

/// The `[arm]` table (see the module docs).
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

/// `[plant]`: overrides of physical keys for the true plant, which keeps the controller's mode
/// shapes (so δ means the same in both).
#[derive(Debug, Clone, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PlantTable {
    length: Option<f64>,
    mass_per_length: Option<f64>,
    flexural_rigidity: Option<f64>,
    payload_mass: Option<f64>,
    payload_inertia: Option<f64>,
    hub_inertia: Option<f64>,
    modal_damping: Option<f64>,
    /// Multiplies M_L and J_L after the overrides (2 = the paper's double load).
    payload_scale: Option<f64>,
    modes: Option<toml::Value>,
    mode_basis: Option<toml::Value>,
}

#[derive(Debug, Clone, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
struct TrajectoryTable {
    kind: Option<String>,
    start_deg: Option<f64>,
    end_deg: Option<f64>,
    duration: Option<f64>,
    smoothness: Option<i64>,
}

#[derive(Debug, Clone, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
struct ControllerTable {
    kind: Option<String>,
    kp: Option<f64>,
    kv: Option<f64>,
    eta: Option<f64>,
    compensate_damping: Option<bool>,
    allow_unstable: Option<bool>,
}

#[derive(Debug, Clone, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
struct SimulationTable {
    duration: Option<f64>,
    sample_time: Option<f64>,
    solver: Option<String>,
    rtol: Option<f64>,
    atol: Option<f64>,
    substeps: Option<i64>,
    max_state_norm: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ScenarioFile {
    arm: Option<ArmTable>,
    plant: Option<PlantTable>,
    trajectory: Option<TrajectoryTable>,
    controller: Option<ControllerTable>,
    simulation: Option<SimulationTable>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ArmOnlyFile {
    arm: ArmTable,
}

struct Ctx<'a> {
    path: &'a str,
}

impl Ctx<'_> {
    fn invalid(&self, key: &str, value: impl ToString, reason: impl ToString) -> ScenarioError {
        ScenarioError::Invalid {
            path: self.path.into(),
            key: key.into(),
            value: value.to_string(),
            reason: reason.to_string(),
        }
    }
    fn parse<T: serde::de::DeserializeOwned>(&self, text: &str) -> Result<T, ScenarioError> {
        toml::from_str(text).map_err(|e| ScenarioError::Parse {
            path: self.path.into(),
            message: e.message().to_string() + &span_hint(text, e.span()),
        })
    }
    /// Maps a model error to the key of `table` it concerns.
    fn model(&self, table: &str, e: ModesError) -> ScenarioError {
        match e {
            ModesError::InvalidParameter {
                field,
                value,
                reason,
            } => self.invalid(&format!("{table}.{field}"), value, reason),
            other => self.invalid(table, "", other),
        }
    }
    fn dynamics(&self, table: &str, e: DynamicsError) -> ScenarioError {
        match e {
            DynamicsError::InvalidParameter {
                field,
                value,
                reason,
            } => self.invalid(&format!("{table}.{field}"), value, reason),
            DynamicsError::Modes(m) => self.model(table, m),
            other => self.invalid(table, "", other),
        }
    }
}

fn finite_non_negative(ctx: &Ctx<'_>, key: &str, v: f64) -> Result<f64, ScenarioError> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(ctx.invalid(key, v, "must be finite and >= 0"))
    }
}

impl ArmTable {
    fn validate(&self, ctx: &Ctx<'_>) -> Result<Arm, ScenarioError> {
        let beam = Beam::new(BeamParameters {
            length: self.length,
            mass_per_length: self.mass_per_length,
            flexural_rigidity: self.flexural_rigidity,
            payload_mass: self.payload_mass,
            payload_inertia: self.payload_inertia,
        })
        .map_err(|e| ctx.model("arm", e))?;
        if !(0..=100_000).contains(&self.modes) {
            return Err(ctx.invalid("arm.modes", self.modes, "must be an integer in 0..=100000"));
        }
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

fn read(path: &Path) -> Result<String, ScenarioError> {
    std::fs::read_to_string(path).map_err(|source| ScenarioError::Io {
        path: path.display().to_string(),
        source,
    })
}

/// " (at `table.key`, line N)" for a TOML error span, so the user finds the key even where the
/// decoder's message (e.g. a wrong type) does not name it.
fn span_hint(text: &str, span: Option<std::ops::Range<usize>>) -> String {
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

/// The control law of a scenario.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ControllerKind {
    /// `pd`.
    Pd,
    /// `pd-feedforward`.
    PdFeedforward,
    /// `joint-inversion` (closed loop).
    JointInversion,
    /// `joint-inversion-open-loop`.
    JointInversionOpenLoop,
    /// `point-inversion` at η.
    PointInversion {
        /// The output point.
        eta: f64,
    },
}

impl ControllerKind {
    /// The TOML spelling.
    pub fn as_str(&self) -> &'static str {
        match self {
            ControllerKind::Pd => "pd",
            ControllerKind::PdFeedforward => "pd-feedforward",
            ControllerKind::JointInversion => "joint-inversion",
            ControllerKind::JointInversionOpenLoop => "joint-inversion-open-loop",
            ControllerKind::PointInversion { .. } => "point-inversion",
        }
    }
}

/// The reference of a scenario.
#[derive(Debug, Clone, PartialEq)]
pub enum ScenarioTrajectory {
    /// `kind = "cycloidal"`.
    Cycloidal(Cycloidal),
    /// `kind = "polynomial"`.
    Polynomial(RestToRest),
}

impl Trajectory<f64> for ScenarioTrajectory {
    fn sample(&self, t: f64) -> flexarm_control::Reference<f64> {
        match self {
            ScenarioTrajectory::Cycloidal(c) => c.sample(t),
            ScenarioTrajectory::Polynomial(p) => p.sample(t),
        }
    }
    fn duration(&self) -> Option<f64> {
        match self {
            ScenarioTrajectory::Cycloidal(c) => Trajectory::<f64>::duration(c),
            ScenarioTrajectory::Polynomial(p) => Trajectory::<f64>::duration(p),
        }
    }
}

/// A validated scenario: the controller's model, the plant, the reference, the law and the
/// settings, ready to [`Scenario::run`].
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// The file it came from (for messages).
    pub path: String,
    /// The controller's arm.
    pub nominal: Arm,
    /// The true plant's arm (physical overrides applied; the controller's shapes are kept).
    pub plant_arm: Arm,
    /// The law.
    pub controller_kind: ControllerKind,
    /// Gains.
    pub gains: Gains,
    /// Options of the inversion laws.
    pub options: InversionOptions,
    /// The reference trajectory.
    pub trajectory: ScenarioTrajectory,
    /// Start angle (rad): the arm starts at rest there.
    pub start: f64,
    /// Simulation settings.
    pub settings: Settings,
}

impl Scenario {
    /// Reads and validates a scenario file.
    pub fn read(path: &Path) -> Result<Self, ScenarioError> {
        let text = read(path)?;
        Self::from_toml(&text, &path.display().to_string())
    }

    /// Parses and validates scenario text; `path` is used in messages. Builds the models and
    /// the controller once, so that an η beyond η* or an unstable open-loop generator is
    /// reported here, naming the key.
    pub fn from_toml(text: &str, path: &str) -> Result<Self, ScenarioError> {
        let ctx = Ctx { path };
        let file: ScenarioFile = ctx.parse(text)?;
        let nominal = match &file.arm {
            Some(a) => a.validate(&ctx)?,
            None => Arm::de_luca_siciliano_1989().map_err(|e| ctx.dynamics("arm", e))?,
        };
        let plant_arm = apply_plant(&ctx, &nominal, file.plant.as_ref())?;
        let t = file.trajectory.unwrap_or_default();
        let start = t.start_deg.unwrap_or(0.0);
        let end = t.end_deg.unwrap_or(90.0);
        let duration = t.duration.unwrap_or(2.0);
        for (key, v) in [("trajectory.start_deg", start), ("trajectory.end_deg", end)] {
            if !v.is_finite() {
                return Err(ctx.invalid(key, v, "must be finite"));
            }
        }
        if !(duration.is_finite() && duration > 0.0) {
            return Err(ctx.invalid("trajectory.duration", duration, "must be finite and > 0"));
        }
        let kind = t.kind.as_deref().unwrap_or("cycloidal");
        let trajectory = match kind {
            "cycloidal" => {
                if let Some(s) = t.smoothness {
                    return Err(ctx.invalid(
                        "trajectory.smoothness",
                        s,
                        "only for kind = \"polynomial\"",
                    ));
                }
                ScenarioTrajectory::Cycloidal(
                    Cycloidal::new(start.to_radians(), end.to_radians(), duration)
                        .map_err(|e| ctx.invalid("trajectory", "", e))?,
                )
            }
            "polynomial" => {
                let k = t.smoothness.unwrap_or(2);
                if !(1..=8).contains(&k) {
                    return Err(ctx.invalid(
                        "trajectory.smoothness",
                        k,
                        "must be an integer in 1..=8",
                    ));
                }
                ScenarioTrajectory::Polynomial(
                    RestToRest::new(start.to_radians(), end.to_radians(), duration, k as usize)
                        .map_err(|e| ctx.invalid("trajectory", "", e))?,
                )
            }
            other => {
                return Err(ctx.invalid(
                    "trajectory.kind",
                    format!("{other:?}"),
                    "expected \"cycloidal\" or \"polynomial\"",
                ))
            }
        };
        let c = file.controller.unwrap_or_default();
        let kp = c.kp.unwrap_or(2500.0);
        let kv = c.kv.unwrap_or(100.0);
        let gains = Gains::new(kp, kv).map_err(|e| match e {
            ControlError::InvalidParameter {
                name,
                value,
                reason,
            } => ctx.invalid(&format!("controller.{name}"), value, reason),
            other => ctx.invalid("controller", "", other),
        })?;
        let options = InversionOptions {
            compensate_damping: c.compensate_damping.unwrap_or(false),
            allow_unstable: c.allow_unstable.unwrap_or(false),
        };
        let kind_name = c.kind.as_deref().unwrap_or("joint-inversion");
        let controller_kind = match kind_name {
            "pd" => ControllerKind::Pd,
            "pd-feedforward" => ControllerKind::PdFeedforward,
            "joint-inversion" => ControllerKind::JointInversion,
            "joint-inversion-open-loop" => ControllerKind::JointInversionOpenLoop,
            "point-inversion" => {
                let eta = c.eta.ok_or_else(|| ctx.invalid("controller.eta", "(missing)", "required for kind = \"point-inversion\""))?;
                ControllerKind::PointInversion { eta }
            }
            other => {
                return Err(ctx.invalid(
                    "controller.kind",
                    format!("{other:?}"),
                    "expected \"pd\", \"pd-feedforward\", \"joint-inversion\", \"joint-inversion-open-loop\" or \"point-inversion\"",
                ))
            }
        };
        if c.eta.is_some() && !matches!(controller_kind, ControllerKind::PointInversion { .. }) {
            return Err(ctx.invalid(
                "controller.eta",
                c.eta.unwrap_or_default(),
                "only for kind = \"point-inversion\"",
            ));
        }
        let settings = simulation_settings(&ctx, file.simulation.unwrap_or_default())?;
        let scenario = Self {
            path: path.into(),
            nominal,
            plant_arm,
            controller_kind,
            gains,
            options,
            trajectory,
            start: start.to_radians(),
            settings,
        };
        // Build once to report design errors (η beyond η*, unstable generator) by key.
        let (model, _) = scenario.models().map_err(|e| ctx.invalid("plant", "", e))?;
        if let Err(e) = scenario.controller_on(&model) {
            return Err(match e {
                SimError::Control(ControlError::InvalidEta { eta, length }) => {
                    ctx.invalid("controller.eta", eta, format!("must lie in (0, L] = (0, {length}]"))
                }
                SimError::Control(ControlError::UnstableDesign { eta, eta_star }) => ctx.invalid(
                    "controller.eta",
                    eta,
                    format!("at or beyond eta* = {eta_star} the inversion is unstable; set allow_unstable = true to run it anyway"),
                ),
                SimError::Control(ControlError::InvalidParameter { name: "eta", value, reason }) => ctx.invalid("controller.eta", value, reason),
                other => ctx.invalid("controller", "", other),
            });
        }
        Ok(scenario)
    }

    /// The controller's model and the plant model (in the controller's shapes).
    pub fn models(&self) -> Result<(FlexibleArm<f64>, FlexibleArm<f64>), SimError> {
        let model = FlexibleArm::<f64>::new(&self.nominal)?;
        let plant = FlexibleArm::<f64>::with_shapes(&self.plant_arm, model.shapes().clone())?;
        Ok((model, plant))
    }

    /// η of the controlled output (0 for the joint laws).
    pub fn output_eta(&self) -> f64 {
        match self.controller_kind {
            ControllerKind::PointInversion { eta } => eta,
            _ => 0.0,
        }
    }

    /// A fresh controller for this scenario, on the controller's model.
    pub fn controller(&self) -> Result<Box<dyn Controller<f64> + Send>, SimError> {
        self.controller_on(&FlexibleArm::<f64>::new(&self.nominal)?)
    }

    /// A fresh controller on an already built controller's `model`.
    fn controller_on(
        &self,
        model: &FlexibleArm<f64>,
    ) -> Result<Box<dyn Controller<f64> + Send>, SimError> {
        let m = model.modes();
        Ok(match self.controller_kind {
            ControllerKind::Pd => Box::new(Pd::new(model, self.gains)),
            ControllerKind::PdFeedforward => Box::new(Pd::with_feedforward(model, self.gains)),
            ControllerKind::JointInversion => Box::new(JointInversion::closed_loop(
                model,
                self.gains,
                self.options,
            )?),
            ControllerKind::JointInversionOpenLoop => Box::new(JointInversion::open_loop(
                model,
                self.gains,
                &self.trajectory,
                &vec![0.0; m],
                &vec![0.0; m],
                self.settings.duration,
                self.options,
            )?),
            ControllerKind::PointInversion { eta } => {
                Box::new(PointInversion::new(model, eta, self.gains, self.options)?)
            }
        })
    }

    /// Runs the scenario from rest at the start angle.
    pub fn run(&self) -> Result<Simulation, SimError> {
        let (model, plant) = self.models()?;
        let mut controller = self.controller_on(&model)?;
        let mut x0 = vec![0.0; plant.state_dim()];
        x0[0] = self.start;
        simulate(
            &plant,
            controller.as_mut(),
            &self.trajectory,
            &x0,
            self.output_eta(),
            &self.settings,
        )
    }
}

fn apply_plant(
    ctx: &Ctx<'_>,
    nominal: &Arm,
    plant: Option<&PlantTable>,
) -> Result<Arm, ScenarioError> {
    let Some(p) = plant else {
        return Ok(*nominal);
    };
    if p.modes.is_some() {
        return Err(ctx.invalid(
            "plant.modes",
            "",
            "cannot be overridden: the plant uses the controller's mode shapes",
        ));
    }
    if p.mode_basis.is_some() {
        return Err(ctx.invalid(
            "plant.mode_basis",
            "",
            "cannot be overridden: the plant uses the controller's mode shapes",
        ));
    }
    let b = nominal.beam().parameters();
    let scale = match p.payload_scale {
        Some(s) => finite_non_negative(ctx, "plant.payload_scale", s)?,
        None => 1.0,
    };
    let beam = Beam::new(BeamParameters {
        length: p.length.unwrap_or(b.length),
        mass_per_length: p.mass_per_length.unwrap_or(b.mass_per_length),
        flexural_rigidity: p.flexural_rigidity.unwrap_or(b.flexural_rigidity),
        payload_mass: p.payload_mass.unwrap_or(b.payload_mass) * scale,
        payload_inertia: p.payload_inertia.unwrap_or(b.payload_inertia) * scale,
    })
    .map_err(|e| ctx.model("plant", e))?;
    Arm::new(
        beam,
        p.hub_inertia.unwrap_or(nominal.hub_inertia()),
        nominal.modes(),
        nominal.basis(),
        p.modal_damping.unwrap_or(nominal.modal_damping()),
    )
    .map_err(|e| ctx.dynamics("plant", e))
}

fn simulation_settings(ctx: &Ctx<'_>, s: SimulationTable) -> Result<Settings, ScenarioError> {
    let d = Settings::default();
    let rtol = s.rtol.unwrap_or(1e-9);
    let atol = s.atol.unwrap_or(1e-12);
    let solver_name = s.solver.as_deref().unwrap_or("dopri5");
    if s.substeps.is_some() && solver_name != "rk4" {
        return Err(ctx.invalid(
            "simulation.substeps",
            s.substeps.unwrap_or_default(),
            "only for solver = \"rk4\"",
        ));
    }
    let solver = match solver_name {
        "dopri5" => Solver::Dopri5 { rtol, atol },
        "dop853" => Solver::Dop853 { rtol, atol },
        "rk4" => {
            let n = s.substeps.unwrap_or(1);
            if !(1..=1_000_000).contains(&n) {
                return Err(ctx.invalid(
                    "simulation.substeps",
                    n,
                    "must be an integer in 1..=1000000",
                ));
            }
            Solver::Rk4 {
                substeps: n as usize,
            }
        }
        other => {
            return Err(ctx.invalid(
                "simulation.solver",
                format!("{other:?}"),
                "expected \"dopri5\", \"dop853\" or \"rk4\"",
            ))
        }
    };
    let settings = Settings {
        duration: s.duration.unwrap_or(d.duration),
        sample_time: s.sample_time.unwrap_or(d.sample_time),
        solver,
        max_state_norm: s.max_state_norm.unwrap_or(d.max_state_norm),
        ..d
    };
    settings.validate().map_err(|e| match e {
        SimError::InvalidSetting {
            name,
            value,
            reason,
        } => ctx.invalid(&format!("simulation.{name}"), value, reason),
        other => ctx.invalid("simulation", "", other),
    })?;
    Ok(settings)
}
