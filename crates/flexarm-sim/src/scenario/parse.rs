//! Validation of a parsed scenario file: every value is checked and every error names its
//! `table.key`.

use super::file::{NoiseStd, PlantTable, SimulationTable, finite_non_negative};
use super::{
    ControllerKind, Ctx, MAX_SIMULATION_MODES, PlantOptions, Scenario, ScenarioError, ScenarioFile,
    ScenarioTrajectory, SensorOptions,
};
use crate::{SimError, Solver};
use flexarm_control::{ControlError, Cycloidal, Gains, InversionOptions, RestToRest};
use flexarm_dynamics::Arm;
use flexarm_dynamics::modes::{Beam, BeamParameters};

impl Scenario {
    pub(crate) fn from_file(file: ScenarioFile, ctx: &Ctx<'_>) -> Result<Self, ScenarioError> {
        let nominal = match &file.arm {
            Some(a) => a.validate(ctx)?,
            None => Arm::de_luca_siciliano_1989().map_err(|e| ctx.dynamics("arm", e))?,
        };
        if nominal.modes() > MAX_SIMULATION_MODES {
            return Err(ctx.invalid(
                "arm.modes",
                nominal.modes(),
                format!("a simulated model has at most {MAX_SIMULATION_MODES} modes"),
            ));
        }
        let (plant_arm, plant_options) = apply_plant(ctx, &nominal, file.plant.as_ref())?;
        let lengths = [
            nominal.beam().parameters().length,
            plant_arm.beam().parameters().length,
        ];
        let estimation = super::estimation::estimation(ctx, &file, lengths)?;
        let torque_noise = super::estimation::torque_noise(ctx, file.plant.as_ref())?;
        let t = file.trajectory.unwrap_or_default();
        let start = t.start_deg.unwrap_or(0.0);
        let end = t.end_deg.unwrap_or(90.0);
        let duration = t.duration.unwrap_or(2.0);
        for (key, v) in [("trajectory.start_deg", start), ("trajectory.end_deg", end)] {
            if !(v.is_finite() && v.abs() <= 1e9) {
                return Err(ctx.invalid(key, v, "must be finite, at most 1e9 deg in magnitude"));
            }
        }
        if !(duration.is_finite() && duration > 0.0) {
            return Err(ctx.invalid("trajectory.duration", duration, "must be finite and > 0"));
        }
        let trajectory = match t.kind.as_deref().unwrap_or("cycloidal") {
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
                        .map_err(|e| ctx.invalid("trajectory", "(its parameters)", e))?,
                )
            }
            "polynomial" => {
                let k = ctx.int_in(
                    "trajectory.smoothness",
                    t.smoothness.unwrap_or(2),
                    1..=8,
                    "1..=8",
                )?;
                ScenarioTrajectory::Polynomial(
                    RestToRest::new(start.to_radians(), end.to_radians(), duration, k as usize)
                        .map_err(|e| ctx.invalid("trajectory", "(its parameters)", e))?,
                )
            }
            other => {
                return Err(ctx.invalid(
                    "trajectory.kind",
                    format!("{other:?}"),
                    "expected \"cycloidal\" or \"polynomial\"",
                ));
            }
        };
        let c = file.controller.unwrap_or_default();
        let gains = controller_gains(ctx, c.kp, c.kv)?;
        let options = InversionOptions {
            compensate_damping: c.compensate_damping.unwrap_or(false),
            allow_unstable: c.allow_unstable.unwrap_or(false),
        };
        let controller_kind = match c.kind.as_deref().unwrap_or("joint-inversion") {
            "none" => ControllerKind::None,
            "pd" => ControllerKind::Pd,
            "pd-feedforward" => ControllerKind::PdFeedforward,
            "joint-inversion" => ControllerKind::JointInversion,
            "joint-inversion-open-loop" => ControllerKind::JointInversionOpenLoop,
            "lqr" => ControllerKind::Lqr,
            "point-inversion" => {
                let eta = c.eta.ok_or_else(|| {
                    ctx.invalid(
                        "controller.eta",
                        "(missing)",
                        "required for kind = \"point-inversion\"",
                    )
                })?;
                ControllerKind::PointInversion { eta }
            }
            "stable-inversion" => {
                let eta = c.eta.ok_or_else(|| {
                    ctx.invalid(
                        "controller.eta",
                        "(missing)",
                        "required for kind = \"stable-inversion\"",
                    )
                })?;
                for (key, v) in [
                    ("controller.preactuation", c.preactuation),
                    ("controller.postactuation", c.postactuation),
                ] {
                    if let Some(v) = v {
                        if !(v.is_finite() && (0.0..=1e3).contains(&v)) {
                            return Err(ctx.invalid(key, v, "must be finite, in [0, 1000] s"));
                        }
                    }
                }
                ControllerKind::StableInversion {
                    eta,
                    preactuation: c.preactuation,
                    postactuation: c.postactuation,
                }
            }
            other => {
                return Err(ctx.invalid(
                    "controller.kind",
                    format!("{other:?}"),
                    "expected \"none\", \"pd\", \"pd-feedforward\", \"joint-inversion\", \"joint-inversion-open-loop\", \"point-inversion\", \"stable-inversion\" or \"lqr\"",
                ))
            }
        };
        if !controller_kind.has_joint_pd() {
            refuse_unused_gains(ctx, (c.kp, c.kv), controller_kind.as_str())?;
        }
        if let Some(eta) = c.eta {
            if !matches!(
                controller_kind,
                ControllerKind::PointInversion { .. } | ControllerKind::StableInversion { .. }
            ) {
                return Err(ctx.invalid(
                    "controller.eta",
                    eta,
                    "only for kind = \"point-inversion\" or \"stable-inversion\"",
                ));
            }
        }
        for (key, set) in [
            ("controller.preactuation", c.preactuation),
            ("controller.postactuation", c.postactuation),
        ] {
            if let (Some(v), false) = (
                set,
                matches!(controller_kind, ControllerKind::StableInversion { .. }),
            ) {
                return Err(ctx.invalid(key, v, "only for kind = \"stable-inversion\""));
            }
        }
        let lqr = super::estimation::lqr_weights(
            ctx,
            &c,
            controller_kind == ControllerKind::Lqr,
            &nominal,
        )?;
        let shaper = super::shaping::shaper(ctx, &t, &nominal, &controller_kind, gains)?;
        let trajectory = super::shaping::apply(trajectory, shaper);
        let settings = simulation_settings(ctx, file.simulation.unwrap_or_default())?;
        let mut initial_state = initial_state(ctx, &file.initial, &nominal, &plant_arm, start)?;
        // The actuator's torque state starts at 0.
        if plant_options.actuator_time_constant.is_some() {
            initial_state.push(0.0);
        }
        let sensor = sensor_options(ctx, &file.sensor, nominal.modes())?;

        settings
            .validate_for(initial_state.len())
            .map_err(|e| setting_error(ctx, &settings, e))?;
        let scenario = Self {
            path: ctx.path.into(),
            nominal,
            plant_arm,
            plant_options,
            sensor,
            estimation,
            torque_noise,
            lqr,
            controller_kind,
            gains,
            options,
            trajectory,
            start: start.to_radians(),
            initial_state,
            settings,
            payload_scale: file.plant.as_ref().and_then(|p| p.payload_scale),
        };
        scenario.check_buildable(ctx, file.plant.is_some())?;
        Ok(scenario)
    }
}

/// `controller.kp` and `controller.kv` (default 2500 and 100, the paper's), validated, an error
/// naming the key; for one link and for chains.
pub(crate) fn controller_gains(
    ctx: &Ctx<'_>,
    kp: Option<f64>,
    kv: Option<f64>,
) -> Result<Gains, ScenarioError> {
    let d = Gains::de_luca_siciliano_1989();
    Gains::new(kp.unwrap_or(d.kp()), kv.unwrap_or(d.kv())).map_err(|e| match e {
        ControlError::InvalidParameter {
            name,
            value,
            reason,
        } => ctx.invalid(&format!("controller.{name}"), value, reason),
        other => ctx.invalid("controller", "(its gains)", other),
    })
}

/// `controller.kp` or `controller.kv` given to a law without a joint PD (`"none"`, `"lqr"`,
/// whose gain comes from its weights): refused naming the key, as `q` and `r` are for the laws
/// that are not `"lqr"`, instead of being ignored.
pub(crate) fn refuse_unused_gains(
    ctx: &Ctx<'_>,
    (kp, kv): (Option<f64>, Option<f64>),
    kind: &str,
) -> Result<(), ScenarioError> {
    for (key, v) in [("controller.kp", kp), ("controller.kv", kv)] {
        if let Some(v) = v {
            return Err(ctx.invalid(
                key,
                v,
                format!("kind = {kind:?} has no joint PD: only for the laws that have one"),
            ));
        }
    }
    Ok(())
}

/// The key of a settings error.
fn setting_error(ctx: &Ctx<'_>, s: &crate::Settings, e: SimError) -> ScenarioError {
    match e {
        // The one check that involves two keys: said with both.
        SimError::InvalidSetting {
            name: "sample_time",
            value,
            ..
        } if value > s.duration => ctx.invalid(
            "simulation.sample_time, simulation.duration",
            format!(
                "{} / {}",
                flexarm_dynamics::modes::shown(value),
                flexarm_dynamics::modes::shown(s.duration)
            ),
            "the sample time must not exceed the duration",
        ),
        SimError::InvalidSetting {
            name,
            value,
            reason,
        } => ctx.invalid(&format!("simulation.{name}"), value, reason),
        SimError::Budget {
            setting,
            what,
            requested,
            limit,
            hint,
        } => {
            let (key, value) = match setting {
                "duration" => {
                    // Both keys make the count; tiny and huge values in scientific notation
                    // (a sample time of 5e-324 in fixed notation is 324 characters).
                    let show = flexarm_dynamics::modes::shown;
                    return ctx.invalid(
                        "simulation.duration, simulation.sample_time",
                        format!("{} / {}", show(s.duration), show(s.sample_time)),
                        format!("simulation.duration / simulation.sample_time = {requested:e} samples exceeds the limit of {limit:e}; {hint}"),
                    );
                }
                "record_every" => ("simulation.record_every".to_string(), s.record_every as f64),
                "substeps" => ("simulation.substeps".to_string(), requested),
                other => (format!("simulation.{other}"), requested),
            };
            ctx.invalid(
                &key,
                value,
                format!("{what} = {requested:e} exceeds the limit of {limit:e}; {hint}"),
            )
        }
        other => ctx.invalid("simulation", "(its keys)", other),
    }
}

/// The plant's arm and wrappers from `[plant]`.
fn apply_plant(
    ctx: &Ctx<'_>,
    nominal: &Arm,
    plant: Option<&PlantTable>,
) -> Result<(Arm, PlantOptions), ScenarioError> {
    let Some(p) = plant else {
        return Ok((*nominal, PlantOptions::default()));
    };
    if p.mode_basis.is_some() {
        return Err(ctx.invalid(
            "plant.mode_basis",
            "(given)",
            "cannot be overridden: the plant uses the controller's mode basis",
        ));
    }
    let modes = match p.modes {
        None => nominal.modes(),
        Some(mm) => {
            let m = nominal.modes() as i64;
            if !(m..=MAX_SIMULATION_MODES as i64).contains(&mm) {
                return Err(ctx.invalid(
                    "plant.modes",
                    mm,
                    format!("must be an integer from the controller's arm.modes = {m} to {MAX_SIMULATION_MODES}"),
                ));
            }
            mm as usize
        }
    };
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
    let arm = Arm::new(
        beam,
        p.hub_inertia.unwrap_or(nominal.hub_inertia()),
        modes,
        nominal.basis(),
        p.modal_damping.unwrap_or(nominal.modal_damping()),
    )
    .map_err(|e| ctx.dynamics("plant", e))?;
    let positive = |key: &str, v: Option<f64>| match v {
        Some(v) if !(v.is_finite() && v > 0.0) => {
            Err(ctx.invalid(key, v, "must be finite and > 0"))
        }
        v => Ok(v),
    };
    let torque_limit = positive("plant.torque_limit", p.torque_limit)?;
    let actuator_time_constant =
        positive("plant.actuator_time_constant", p.actuator_time_constant)?;
    let velocity = positive("plant.hub_friction_velocity", p.hub_friction_velocity)?;
    let viscous = p
        .hub_viscous_friction
        .map(|v| finite_non_negative(ctx, "plant.hub_viscous_friction", v))
        .transpose()?;
    let coulomb = p
        .hub_coulomb_friction
        .map(|v| finite_non_negative(ctx, "plant.hub_coulomb_friction", v))
        .transpose()?;
    let friction = if viscous.is_some() || coulomb.is_some() {
        Some((
            viscous.unwrap_or(0.0),
            coulomb.unwrap_or(0.0),
            velocity.unwrap_or(1e-3),
        ))
    } else {
        if velocity.is_some() {
            return Err(ctx.invalid(
                "plant.hub_friction_velocity",
                velocity.unwrap_or_default(),
                "only with hub_viscous_friction or hub_coulomb_friction",
            ));
        }
        None
    };
    Ok((
        arm,
        PlantOptions {
            torque_limit,
            friction,
            actuator_time_constant,
        },
    ))
}

/// The plant's initial state from `[initial]` (θ defaults to the start angle, the rest to 0).
fn initial_state(
    ctx: &Ctx<'_>,
    table: &Option<super::file::InitialTable>,
    nominal: &Arm,
    plant: &Arm,
    start_deg: f64,
) -> Result<Vec<f64>, ScenarioError> {
    let (m, mm) = (nominal.modes(), plant.modes());
    let mut x = vec![0.0; 2 * mm + 2];
    x[0] = start_deg.to_radians();
    let Some(t) = table else {
        return Ok(x);
    };
    for (key, v, i) in [
        ("initial.theta", t.theta, 0),
        ("initial.theta_dot", t.theta_dot, mm + 1),
    ] {
        if let Some(v) = v {
            if !(v.is_finite() && v.abs() <= 1e9) {
                return Err(ctx.invalid(key, v, "must be finite, at most 1e9 in magnitude"));
            }
            x[i] = v;
        }
    }
    for (key, v, offset) in [
        ("initial.delta", &t.delta, 1),
        ("initial.delta_dot", &t.delta_dot, mm + 2),
    ] {
        if let Some(v) = v {
            if v.len() != m && v.len() != mm {
                return Err(ctx.invalid(
                    key,
                    format!("an array of {} entries", v.len()),
                    if m == mm {
                        format!("needs arm.modes = {m} entries")
                    } else {
                        format!("needs arm.modes = {m} or plant.modes = {mm} entries")
                    },
                ));
            }
            ctx.entries(
                key,
                v,
                |d| d.is_finite() && d.abs() <= 1e9,
                "entries must be finite, at most 1e9 in magnitude",
            )?;
            x[offset..offset + v.len()].copy_from_slice(v);
        }
    }
    Ok(x)
}

fn sensor_options(
    ctx: &Ctx<'_>,
    table: &Option<super::file::SensorTable>,
    modes: usize,
) -> Result<SensorOptions, ScenarioError> {
    let Some(t) = table else {
        return Ok(SensorOptions::default());
    };
    let encoder_counts_per_rev = t
        .encoder_counts_per_rev
        .map(|c| ctx.int_in("sensor.encoder_counts_per_rev", c, 1..=1 << 48, "1..=2^48"))
        .transpose()?
        .map(|c| c as u64);
    let channels = 2 * modes + 2;
    let noise = match &t.noise_std {
        None => {
            if let Some(s) = t.noise_seed {
                return Err(ctx.invalid("sensor.noise_seed", s, "only with noise_std"));
            }
            None
        }
        Some(std) => {
            let std = match std {
                NoiseStd::One(s) => vec![*s],
                NoiseStd::PerChannel(v) => {
                    if v.len() != channels {
                        return Err(ctx.invalid(
                            "sensor.noise_std",
                            format!("an array of {} entries", v.len()),
                            format!("needs one number, or one per measured channel (2 arm.modes + 2 = {channels})"),
                        ));
                    }
                    v.clone()
                }
            };
            if let Some(bad) = std.iter().find(|s| !(s.is_finite() && **s >= 0.0)) {
                return Err(ctx.invalid("sensor.noise_std", bad, "must be finite and >= 0"));
            }
            let seed = t.noise_seed.unwrap_or(0);
            if seed < 0 {
                return Err(ctx.invalid("sensor.noise_seed", seed, "must be an integer >= 0"));
            }
            Some((std, seed as u64))
        }
    };
    let delay_samples = match t.delay_samples {
        None => 0,
        Some(d) => ctx.int_in("sensor.delay_samples", d, 0..=1_000_000, "0..=1000000")? as usize,
    };
    Ok(SensorOptions {
        encoder_counts_per_rev,
        noise,
        delay_samples,
    })
}

pub(crate) fn simulation_settings(
    ctx: &Ctx<'_>,
    s: SimulationTable,
) -> Result<crate::Settings, ScenarioError> {
    let d = crate::Settings::default();
    let rtol = s.rtol.unwrap_or(1e-9);
    let atol = s.atol.unwrap_or(1e-12);
    // Without `solver`: "auto", or "dopri5" when tolerances are given (as before "auto" was
    // the default). `substeps` and `nodes` need their solver named.
    let implied = if s.rtol.is_some() || s.atol.is_some() {
        "dopri5"
    } else {
        "auto"
    };
    let solver_name = s.solver.as_deref().unwrap_or(implied);
    if let Some(n) = s.substeps {
        if !matches!(solver_name, "rk4" | "exponential") {
            return Err(ctx.invalid(
                "simulation.substeps",
                n,
                "only for solver = \"rk4\" or \"exponential\"",
            ));
        }
    }
    if let Some(n) = s.nodes {
        if solver_name != "exponential" {
            return Err(ctx.invalid("simulation.nodes", n, "only for solver = \"exponential\""));
        }
    }
    for (key, v) in [("simulation.rtol", s.rtol), ("simulation.atol", s.atol)] {
        if let (Some(v), "rk4" | "exponential" | "auto") = (v, solver_name) {
            return Err(ctx.invalid(
                key,
                v,
                "only for the adaptive solvers \"dopri5\" and \"dop853\"",
            ));
        }
    }
    let substeps = |ctx: &Ctx<'_>| {
        ctx.int_in(
            "simulation.substeps",
            s.substeps.unwrap_or(1),
            1..=1_000_000,
            "1..=1000000",
        )
        .map(|n| n as usize)
    };
    let solver = match solver_name {
        "auto" => Solver::Auto,
        "dopri5" => Solver::Dopri5 { rtol, atol },
        "dop853" => Solver::Dop853 { rtol, atol },
        "rk4" => Solver::Rk4 {
            substeps: substeps(ctx)?,
        },
        "exponential" => Solver::Exponential {
            nodes: ctx.int_in("simulation.nodes", s.nodes.unwrap_or(3), 1..=6, "1..=6")? as usize,
            substeps: substeps(ctx)?,
        },
        other => {
            return Err(ctx.invalid(
                "simulation.solver",
                format!("{other:?}"),
                "expected \"auto\", \"dopri5\", \"dop853\", \"rk4\" or \"exponential\"",
            ));
        }
    };
    let record_every = match s.record_every {
        None => 1,
        Some(k) => ctx.int_in("simulation.record_every", k, 1..=1_000_000_000, "1..=1e9")? as usize,
    };
    let limit = crate::settings::MAX_RHS_EVALUATIONS_LIMIT as i64;
    let max_rhs_evaluations = s
        .max_rhs_evaluations
        .map(|k| ctx.int_in("simulation.max_rhs_evaluations", k, 1..=limit, "1..=1e12"))
        .transpose()?
        .map(|k| k as u64);
    let settings = crate::Settings {
        duration: s.duration.unwrap_or(d.duration),
        sample_time: s.sample_time.unwrap_or(d.sample_time),
        solver,
        max_state_norm: s.max_state_norm.unwrap_or(d.max_state_norm),
        record_every,
        max_rhs_evaluations,
        ..d
    };
    settings
        .validate()
        .map_err(|e| setting_error(ctx, &settings, e))?;
    Ok(settings)
}
