//! Chain files: a planar chain of flexible links as `[[link]]` tables, a `[payload]` and an
//! optional `gravity`, with the joint angles of `[initial]` and `[trajectory]` as arrays.

use super::{Ctx, ScenarioError};
use flexarm_chain::{Chain, ChainError, Link, ModeBasis, Payload};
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
}

/// A chain read from a file: the chain and its initial joint angles (rad): `initial.theta`, or
/// else `trajectory.start_deg`, or else zeros.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainArm {
    /// The chain.
    pub chain: Chain,
    /// θ(0), one angle per link (rad).
    pub initial_theta: Vec<f64>,
}

/// True if `text` is a chain file: TOML with a top-level `link` key (`[[link]]` tables). Text
/// that is not TOML is not a chain file (its reader reports the syntax error).
pub fn is_chain_text(text: &str) -> bool {
    text.parse::<toml::Table>()
        .is_ok_and(|t| t.contains_key("link"))
}

/// The key a chain-model error concerns (`link[i].key`, `payload.key`, `gravity`), with its
/// value and reason.
fn chain_error(ctx: &Ctx<'_>, e: ChainError) -> ScenarioError {
    match e {
        ChainError::InvalidParameter { key, value, reason } => ctx.invalid(&key, value, reason),
        ChainError::NoLinks => ctx.invalid("link", "[]", "a chain needs at least one [[link]]"),
        ChainError::TooManyLinks { requested, .. } => ctx.invalid("link", requested, &e),
        ChainError::Modes { link, .. } => ctx.invalid(
            &format!(
                "link[{link}].length, link[{link}].mass_per_length, link[{link}].flexural_rigidity"
            ),
            "(as given)",
            &e,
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
pub fn parse_chain(text: &str, path: &str) -> Result<ChainArm, ScenarioError> {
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
        .map_err(|e| chain_error(&ctx, e))?;
    // Every link's eigenproblem, so that a file is refused here rather than by a later command.
    for i in 0..chain.len() {
        chain.link_modes(i).map_err(|e| chain_error(&ctx, e))?;
    }
    let n = chain.len();
    let angles = |key: &str, v: &[f64], scale: f64| -> Result<Vec<f64>, ScenarioError> {
        if v.len() != n {
            return Err(ctx.invalid(
                key,
                format!("{v:?}"),
                format!("must have one entry per link ({n})"),
            ));
        }
        match v
            .iter()
            .find(|&&a| !(a.is_finite() && (a * scale).is_finite()))
        {
            Some(bad) => Err(ctx.invalid(key, bad, "must be finite")),
            None => Ok(v.iter().map(|a| a * scale).collect()),
        }
    };
    let initial = file.initial.unwrap_or_default();
    let trajectory = file.trajectory.unwrap_or_default();
    let start = trajectory
        .start_deg
        .as_deref()
        .map(|v| angles("trajectory.start_deg", v, std::f64::consts::PI / 180.0))
        .transpose()?;
    if let Some(v) = trajectory.end_deg.as_deref() {
        angles("trajectory.end_deg", v, 1.0)?;
    }
    if let Some(v) = initial.theta_dot.as_deref() {
        angles("initial.theta_dot", v, 1.0)?;
    }
    let initial_theta = match initial.theta.as_deref() {
        Some(v) => angles("initial.theta", v, 1.0)?,
        None => start.unwrap_or_else(|| vec![0.0; n]),
    };
    if let Some(kind) = trajectory.kind.as_deref()
        && kind != "cycloidal"
    {
        return Err(ctx.invalid(
            "trajectory.kind",
            format!("{kind:?}"),
            "a chain's joints follow \"cycloidal\" references",
        ));
    }
    if let Some(d) = trajectory.duration
        && !(d.is_finite() && d > 0.0)
    {
        return Err(ctx.invalid("trajectory.duration", d, "must be finite and > 0"));
    }
    Ok(ChainArm {
        chain,
        initial_theta,
    })
}

/// Reads, parses and validates a chain file.
///
/// # Errors
///
/// Those of [`super::read`], then those of [`parse_chain`].
pub fn read_chain(path: &Path) -> Result<ChainArm, ScenarioError> {
    let text = super::read(path)?;
    parse_chain(&text, &path.display().to_string())
}
