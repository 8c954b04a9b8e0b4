//! Chain files: a planar chain of flexible links as `[[link]]` tables, a `[payload]` and an
//! optional `gravity`, with the joint angles of `[initial]` and `[trajectory]` as arrays, a
//! `[controller]` and a `[simulation]` (see the README, "Chains").

use super::file::SimulationTable;
use super::{Ctx, ScenarioError};
use crate::chain::ChainSimulation;
use crate::{Settings, SimError, Solver};
use flexarm_chain::{Chain, ChainError, FlexibleChain, Link, ModeBasis, Payload};
use flexarm_control::{
    ChainJointInversion, ChainPd, ChainPdFeedforward, Elbow, Gains, JointCycloidal, JointReference,
    JointTrajectory, MultiController, TipLine,
};
use flexarm_dynamics::modes::ModesError;
use serde::Deserialize;
use std::path::Path;

/// One `[[link]]` table (see the README).
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
struct LinkTable {
    length: f64,
    mass_per_length: f64,
    flexural_rigidity: f64,
    #[serde(default = "default_modes")]
    modes: i64,
    #[serde(default = "default_basis")]
    mode_basis: String,
    #[serde(default)]
    modal_damping: f64,
    #[serde(default)]
    hub_inertia: f64,
    hub_mass: Option<f64>,
}

fn default_modes() -> i64 {
    2
}
fn default_basis() -> String {
    "clamped-mass".into()
}

#[derive(Debug, Clone, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
struct PayloadTable {
    #[serde(default)]
    mass: f64,
    #[serde(default)]
    inertia: f64,
}

#[derive(Debug, Clone, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
struct ChainInitialTable {
    theta: Option<Vec<f64>>,
    theta_dot: Option<Vec<f64>>,
}

#[derive(Debug, Clone, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
struct ChainTrajectoryTable {
    kind: Option<String>,
    start_deg: Option<Vec<f64>>,
    end_deg: Option<Vec<f64>>,
    duration: Option<f64>,
    start_xy: Option<Vec<f64>>,
    end_xy: Option<Vec<f64>>,
    elbow: Option<String>,
}

#[derive(Debug, Clone, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
struct ChainControllerTable {
    kind: Option<String>,
    kp: Option<f64>,
    kv: Option<f64>,
}

/// A chain file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct ChainFile {
    link: Vec<LinkTable>,
    payload: Option<PayloadTable>,
    gravity: Option<f64>,
    initial: Option<ChainInitialTable>,
    trajectory: Option<ChainTrajectoryTable>,
    controller: Option<ChainControllerTable>,
    simulation: Option<SimulationTable>,
}

/// The law of a chain scenario (`controller.kind`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ChainControllerKind {
    /// `"none"`: no torque (free motion).
    None,
    /// `"pd"`: [`ChainPd`], the rigid-design joint PD with gravity compensation.
    Pd,
    /// `"pd-feedforward"`: [`ChainPdFeedforward`], PD plus the rigid chain's computed torque.
    PdFeedforward,
    /// `"joint-inversion"` (the default): [`ChainJointInversion`].
    JointInversion,
}

impl ChainControllerKind {
    /// The TOML spelling.
    pub fn as_str(&self) -> &'static str {
        match self {
            Self::None => "none",
            Self::Pd => "pd",
            Self::PdFeedforward => "pd-feedforward",
            Self::JointInversion => "joint-inversion",
        }
    }
}

/// A chain scenario read from a file (see the README, "Chains"): the chain, where it starts,
/// the joints' cycloidal motion, the law and the simulation settings.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainScenario {
    /// The chain (the plant, and the model of the laws that use one).
    pub chain: Chain,
    /// θ(0) (rad): `initial.theta`, or else the motion's start.
    pub initial_theta: Vec<f64>,
    /// θ̇(0) (rad/s): `initial.theta_dot`, or else zeros.
    pub initial_theta_dot: Vec<f64>,
    /// Every joint from `trajectory.start_deg` (default 0) to `trajectory.end_deg` (default 90)
    /// in `trajectory.duration` (default 2 s), or with `kind = "tip-line"` the rigid tip on a
    /// line.
    pub motion: ChainMotion,
    /// `controller.kind`.
    pub controller: ChainControllerKind,
    /// `controller.kp`, `controller.kv` (default 2500, 100).
    pub gains: Gains,
    /// `[simulation]`, as for one link (the exponential integrator excluded).
    pub settings: Settings,
}

impl ChainScenario {
    /// The initial state x₀ = (θ(0), 0, θ̇(0), 0) of the chain's 2N states.
    pub fn initial_state(&self) -> Vec<f64> {
        let (n, dof) = (self.chain.len(), self.chain.dof());
        let mut x = vec![0.0; 2 * dof];
        x[..n].copy_from_slice(&self.initial_theta);
        x[dof..dof + n].copy_from_slice(&self.initial_theta_dot);
        x
    }

    /// The scenario's law on its chain.
    ///
    /// # Errors
    /// [`SimError::Control`] if the law's model cannot be built.
    pub fn law(&self) -> Result<Box<dyn MultiController<f64> + Send>, SimError> {
        Ok(match self.controller {
            ChainControllerKind::None => Box::new(NoTorque),
            ChainControllerKind::Pd => Box::new(ChainPd::new(&self.chain, self.gains)?),
            ChainControllerKind::PdFeedforward => {
                Box::new(ChainPdFeedforward::new(&self.chain, self.gains)?)
            }
            ChainControllerKind::JointInversion => Box::new(ChainJointInversion::new(
                FlexibleChain::new(&self.chain).map_err(flexarm_control::ControlError::from)?,
                self.gains,
            )),
        })
    }

    /// Runs the scenario.
    ///
    /// # Errors
    /// Those of [`ChainScenario::law`] and of the run's set-up
    /// ([`crate::chain::ChainSimulationBuilder::run`]).
    pub fn run(&self) -> Result<ChainSimulation<f64>, SimError> {
        let plant =
            FlexibleChain::<f64>::new(&self.chain).map_err(flexarm_control::ControlError::from)?;
        let mut law = self.law()?;
        ChainSimulation::builder(&plant, law.as_mut(), &self.motion)
            .initial_state(&self.initial_state())
            .settings(self.settings)
            .run()
    }
}

/// The motion of a chain scenario.
#[derive(Debug, Clone, PartialEq)]
pub enum ChainMotion {
    /// `kind = "cycloidal"`: every joint on its own cycloid.
    Joints(JointCycloidal),
    /// `kind = "tip-line"` (two links): the rigid chain's tip on a straight line, the joints
    /// from its inverse kinematics.
    TipLine(TipLine),
}

impl JointTrajectory<f64> for ChainMotion {
    fn joints(&self) -> usize {
        match self {
            Self::Joints(j) => JointTrajectory::<f64>::joints(j),
            Self::TipLine(l) => JointTrajectory::<f64>::joints(l),
        }
    }
    fn sample_joints(&self, t: f64, r: &mut JointReference<f64>) {
        match self {
            Self::Joints(j) => j.sample_joints(t, r),
            Self::TipLine(l) => l.sample_joints(t, r),
        }
    }
    fn duration(&self) -> Option<f64> {
        match self {
            Self::Joints(j) => JointTrajectory::<f64>::duration(j),
            Self::TipLine(l) => JointTrajectory::<f64>::duration(l),
        }
    }
}

/// `controller.kind = "none"`.
struct NoTorque;

impl MultiController<f64> for NoTorque {
    fn torques(&mut self, _t: f64, _x: &[f64], _r: &JointReference<f64>, u: &mut [f64]) {
        u.fill(0.0);
    }
}

/// True if `text` is a chain file: TOML with a top-level `link` key (`[[link]]` tables). Text
/// that is not TOML is not a chain file (its reader reports the syntax error).
pub fn is_chain_text(text: &str) -> bool {
    text.parse::<toml::Table>()
        .is_ok_and(|t| t.contains_key("link"))
}

/// The keys link i's clamped-mass problem and modal constants depend on, with their values:
/// its own, and those of everything it carries (the links and hubs beyond it, the payload).
fn link_inputs(i: usize, links: &[LinkTable], payload: &PayloadTable) -> Vec<(String, f64)> {
    let l = &links[i];
    let mut inputs: Vec<(String, f64)> = [
        ("length", l.length),
        ("mass_per_length", l.mass_per_length),
        ("flexural_rigidity", l.flexural_rigidity),
        ("modes", l.modes as f64),
        ("modal_damping", l.modal_damping),
    ]
    .iter()
    .map(|(k, v)| (format!("link[{i}].{k}"), *v))
    .collect();
    for (j, b) in links.iter().enumerate().skip(i + 1) {
        for (k, v) in [
            ("length", b.length),
            ("mass_per_length", b.mass_per_length),
            ("hub_mass", b.hub_mass.unwrap_or(0.0)),
            ("hub_inertia", b.hub_inertia),
        ] {
            inputs.push((format!("link[{j}].{k}"), v));
        }
    }
    inputs.push(("payload.mass".into(), payload.mass));
    inputs.push(("payload.inertia".into(), payload.inertia));
    inputs
}

/// The error for a quantity computed from `inputs` that came out unusable: naming the one
/// input whose magnitude is farthest from 1 when it lies beyond 1e15 or below 1e-15 (a value
/// like `link[1].length = 1e300` among ordinary ones is the likely cause), the others listed
/// in the reason; otherwise every input, as given.
fn derived_error(
    ctx: &Ctx<'_>,
    inputs: &[(String, f64)],
    reason: impl std::fmt::Display,
) -> ScenarioError {
    let extreme = inputs
        .iter()
        .filter(|(_, v)| *v != 0.0 && v.is_finite())
        .map(|(k, v)| (k, *v, v.abs().log10().abs()))
        .filter(|(_, _, decades)| *decades > 15.0)
        .max_by(|a, b| a.2.total_cmp(&b.2));
    let all = inputs
        .iter()
        .map(|(k, _)| k.as_str())
        .collect::<Vec<_>>()
        .join(", ");
    match extreme {
        Some((key, value, _)) => ctx.invalid(
            key,
            flexarm_dynamics::modes::shown(value),
            format!("{reason} (computed from {all}; this one is the most extreme)"),
        ),
        None => ctx.invalid(&all, "(as given)", reason),
    }
}

/// The key a chain-model error concerns (`link[i].key`, `payload.key`, `gravity`), with its
/// value and reason; an error of a link's eigenproblem or constants names every key they are
/// computed from.
fn chain_error(
    ctx: &Ctx<'_>,
    e: ChainError,
    links: &[LinkTable],
    payload: &PayloadTable,
) -> ScenarioError {
    match e {
        ChainError::InvalidParameter { key, value, reason } => ctx.invalid(&key, value, reason),
        ChainError::NoLinks => ctx.invalid("link", "[]", "a chain needs at least one [[link]]"),
        ChainError::TooManyLinks { requested, .. } => ctx.invalid("link", requested, &e),
        // Derived only from the link's own length, ρA and EI: those keys alone.
        ChainError::Modes {
            link,
            source: ModesError::DegenerateParameters { ref parameters, .. },
            ..
        } if parameters.iter().all(|(k, _)| !k.starts_with("payload")) => {
            let keys: Vec<String> = parameters
                .iter()
                .map(|(k, _)| format!("link[{link}].{k}"))
                .collect();
            ctx.invalid(&keys.join(", "), "(as given)", &e)
        }
        ChainError::Modes { link, .. } | ChainError::NonFinite { link, .. } => {
            derived_error(ctx, &link_inputs(link, links, payload), &e)
        }
        ChainError::NotPositiveDefinite => derived_error(
            ctx,
            // Everything beyond the base, and the first rotor.
            &[
                link_inputs(0, links, payload),
                vec![("link[0].hub_inertia".into(), links[0].hub_inertia)],
            ]
            .concat(),
            "the chain's inertia matrix is numerically not positive definite: its parameters are too extreme for f64",
        ),
        other => ctx.invalid("link", "(as given)", other),
    }
}

/// Parses and validates a chain file (see the README, "Chains").
///
/// # Errors
///
/// [`ScenarioError::Parse`] for text that is not TOML, an unknown key or table, a missing
/// `link.length`, `link.mass_per_length` or `link.flexural_rigidity`, or a wrong type;
/// [`ScenarioError::Invalid`] naming the `link[i].key`, `payload.key`, `gravity`,
/// `initial.theta` or `trajectory.start_deg` and its value: l, ρA, EI finite and > 0, `modes`
/// in 0..=50, `mode_basis` `"clamped-mass"` or `"clamped-free"`, damping, hub inertia, hub mass
/// and payload finite and ≥ 0, no `hub_mass` on the first link (it sits on the fixed base),
/// angle arrays of one finite entry per link, and a link whose eigenproblem fails.
///
/// ```
/// let text = "[[link]]\nlength = 0.5\nmass_per_length = 0.2\nflexural_rigidity = 1.0\n";
/// let arm = flexarm_sim::scenario::parse_chain(text, "one.toml")?;
/// assert_eq!((arm.chain.len(), arm.initial_theta.clone()), (1, vec![0.0]));
/// # Ok::<(), flexarm_sim::scenario::ScenarioError>(())
/// ```
pub fn parse_chain(text: &str, path: &str) -> Result<ChainScenario, ScenarioError> {
    let ctx = Ctx { path };
    let file: ChainFile = ctx.parse(text)?;
    let mut builder = Chain::builder();
    for (i, l) in file.link.iter().enumerate() {
        let key = |k: &str| format!("link[{i}].{k}");
        let modes = ctx.int_in(&key("modes"), l.modes, 0..=50, "0..=50")? as usize;
        let basis = l
            .mode_basis
            .parse::<ModeBasis>()
            .map_err(|e| ctx.invalid(&key("mode_basis"), format!("{:?}", l.mode_basis), e))?;
        if i == 0 && l.hub_mass.is_some() {
            return Err(ctx.invalid(
                &key("hub_mass"),
                l.hub_mass.unwrap_or_default(),
                "the first hub sits on the fixed base: give hub_mass from the second link on",
            ));
        }
        builder = builder.link(
            Link::new(l.length, l.mass_per_length, l.flexural_rigidity)
                .with_modes(modes)
                .with_basis(basis)
                .with_modal_damping(l.modal_damping)
                .with_hub_inertia(l.hub_inertia)
                .with_hub_mass(l.hub_mass.unwrap_or(0.0)),
        );
    }
    let payload = file.payload.unwrap_or_default();
    let chain = builder
        .payload(Payload {
            mass: payload.mass,
            inertia: payload.inertia,
        })
        .gravity(file.gravity.unwrap_or(0.0))
        .build()
        .map_err(|e| chain_error(&ctx, e, &file.link, &payload))?;
    // Every link's eigenproblem, so that a file is refused here rather than by a later command.
    for i in 0..chain.len() {
        chain
            .link_modes(i)
            .map_err(|e| chain_error(&ctx, e, &file.link, &payload))?;
    }
    // The model's constants and its inertia matrix in the straight configuration (what every
    // command of a chain builds first).
    flexarm_chain::natural_frequencies(&chain, &vec![0.0; chain.len()])
        .map_err(|e| chain_error(&ctx, e, &file.link, &payload))?;
    let n = chain.len();
    // Angles and rates as one link's (`initial.theta`, `trajectory.start_deg`, …): finite and
    // at most 1e9 (deg for the trajectory's) in magnitude, so that a run starts from a state
    // whose torques are finite (`initial.theta_dot = [0, 1e300]` gave a NaN torque at t = 0).
    let angles = |key: &str, v: &[f64], scale: f64| -> Result<Vec<f64>, ScenarioError> {
        if v.len() != n {
            return Err(ctx.invalid(
                key,
                format!("{v:?}"),
                format!("must have one entry per link ({n})"),
            ));
        }
        let unit = if scale == 1.0 { "" } else { " deg" };
        ctx.entries(
            key,
            v,
            |a| a.is_finite() && a.abs() <= 1e9,
            &format!("must be finite, at most 1e9{unit} in magnitude"),
        )?;
        Ok(v.iter().map(|a| a * scale).collect())
    };
    let initial = file.initial.unwrap_or_default();
    let trajectory = file.trajectory.unwrap_or_default();
    let deg = std::f64::consts::PI / 180.0;
    let start = match trajectory.start_deg.as_deref() {
        Some(v) => angles("trajectory.start_deg", v, deg)?,
        None => vec![0.0; n],
    };
    let end = match trajectory.end_deg.as_deref() {
        Some(v) => angles("trajectory.end_deg", v, deg)?,
        None => vec![90.0 * deg; n],
    };
    let initial_theta_dot = match initial.theta_dot.as_deref() {
        Some(v) => angles("initial.theta_dot", v, 1.0)?,
        None => vec![0.0; n],
    };
    let duration = trajectory.duration.unwrap_or(2.0);
    if !(duration.is_finite() && duration > 0.0) {
        return Err(ctx.invalid("trajectory.duration", duration, "must be finite and > 0"));
    }
    let kind = trajectory.kind.as_deref().unwrap_or("cycloidal");
    let motion = match kind {
        "cycloidal" => {
            for (key, v) in [
                ("trajectory.start_xy", &trajectory.start_xy),
                ("trajectory.end_xy", &trajectory.end_xy),
            ] {
                if let Some(v) = v {
                    return Err(ctx.invalid(key, format!("{v:?}"), "only for kind = \"tip-line\""));
                }
            }
            if let Some(e) = &trajectory.elbow {
                return Err(ctx.invalid(
                    "trajectory.elbow",
                    format!("{e:?}"),
                    "only for kind = \"tip-line\"",
                ));
            }
            ChainMotion::Joints(
                JointCycloidal::new(&start, &end, duration)
                    .map_err(|e| ctx.invalid("trajectory", "(its angles)", e))?,
            )
        }
        "tip-line" => {
            if n != 2 {
                return Err(ctx.invalid(
                    "trajectory.kind",
                    "\"tip-line\"",
                    format!(
                        "the tip line's inverse kinematics is that of two links; this chain has {n}"
                    ),
                ));
            }
            for (key, v) in [
                ("trajectory.start_deg", &trajectory.start_deg),
                ("trajectory.end_deg", &trajectory.end_deg),
            ] {
                if let Some(v) = v {
                    return Err(ctx.invalid(
                        key,
                        format!("{v:?}"),
                        "not for kind = \"tip-line\" (give start_xy and end_xy)",
                    ));
                }
            }
            let point = |key: &str, v: &Option<Vec<f64>>| -> Result<[f64; 2], ScenarioError> {
                match v.as_deref() {
                    Some([x, y]) if x.is_finite() && y.is_finite() => Ok([*x, *y]),
                    Some(other) => Err(ctx.invalid(
                        key,
                        format!("{other:?}"),
                        "must be two finite numbers [x, y] (length)",
                    )),
                    None => Err(ctx.invalid(key, "(missing)", "required for kind = \"tip-line\"")),
                }
            };
            let (a, b) = (
                point("trajectory.start_xy", &trajectory.start_xy)?,
                point("trajectory.end_xy", &trajectory.end_xy)?,
            );
            let elbow = match trajectory.elbow.as_deref().unwrap_or("left") {
                "left" => Elbow::Left,
                "right" => Elbow::Right,
                other => {
                    return Err(ctx.invalid(
                        "trajectory.elbow",
                        format!("{other:?}"),
                        "expected \"left\" (θ₂ > 0) or \"right\"",
                    ));
                }
            };
            ChainMotion::TipLine(TipLine::for_chain(&chain, a, b, duration, elbow).map_err(
                |e| {
                    ctx.invalid(
                        "trajectory.start_xy, trajectory.end_xy",
                        format!("{a:?} → {b:?}"),
                        e,
                    )
                },
            )?)
        }
        other => {
            return Err(ctx.invalid(
                "trajectory.kind",
                format!("{other:?}"),
                "a chain's joints follow \"cycloidal\" references, or its tip a \"tip-line\" (two links)",
            ));
        }
    };
    let initial_theta = match initial.theta.as_deref() {
        Some(v) => angles("initial.theta", v, 1.0)?,
        None => {
            let mut r = JointReference::zeros(n);
            motion.sample_joints(0.0, &mut r);
            r.theta
        }
    };
    let c = file.controller.unwrap_or_default();
    let controller = match c.kind.as_deref().unwrap_or("joint-inversion") {
        "none" => ChainControllerKind::None,
        "pd" => ChainControllerKind::Pd,
        "pd-feedforward" => ChainControllerKind::PdFeedforward,
        "joint-inversion" => ChainControllerKind::JointInversion,
        other => {
            return Err(ctx.invalid(
                "controller.kind",
                format!("{other:?}"),
                "a chain's law is \"none\", \"pd\", \"pd-feedforward\" or \"joint-inversion\"",
            ));
        }
    };
    if controller == ChainControllerKind::None {
        super::parse::refuse_unused_gains(&ctx, (c.kp, c.kv), "none")?;
    }
    let gains = super::parse::controller_gains(&ctx, c.kp, c.kv)?;
    let settings = super::parse::simulation_settings(&ctx, file.simulation.unwrap_or_default())?;
    if let Solver::Exponential { .. } = settings.solver {
        return Err(ctx.invalid(
            "simulation.solver",
            "\"exponential\"",
            "the exponential integrator propagates a one-link arm; a chain runs with \"auto\", \"dopri5\", \"dop853\" or \"rk4\"",
        ));
    }
    settings
        .validate_for_work(2 * chain.dof(), chain.evaluation_work())
        .map_err(|e| ctx.invalid("simulation", "(its keys)", e))?;
    Ok(ChainScenario {
        chain,
        initial_theta,
        initial_theta_dot,
        motion,
        controller,
        gains,
        settings,
    })
}

/// Reads, parses and validates a chain file.
///
/// # Errors
///
/// Those of [`super::read`], then those of [`parse_chain`].
pub fn read_chain(path: &Path) -> Result<ChainScenario, ScenarioError> {
    let text = super::read(path)?;
    parse_chain(&text, &path.display().to_string())
}
