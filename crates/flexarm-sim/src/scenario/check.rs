//! The checks of a validated scenario that need its models: everything a run builds is built
//! once ([`Scenario::check_buildable`]), and a design or work error is blamed on its `table.key`.

use super::{Ctx, Scenario, ScenarioError};
use crate::{SimError, Solver};
use flexarm_control::ControlError;
use flexarm_dynamics::FlexibleArm;

impl Scenario {
    /// Builds the models, the plant, the sensor and the controller once, so that design errors
    /// (η beyond η*, an unstable generator, a non-finite model) are reported here by key.
    pub(crate) fn check_buildable(
        &self,
        ctx: &Ctx<'_>,
        has_plant_table: bool,
    ) -> Result<(), ScenarioError> {
        let model = FlexibleArm::<f64>::new(&self.nominal).map_err(|e| ctx.dynamics("arm", e))?;
        // Plant errors concern the [plant] table only if the file has one.
        let table = if has_plant_table { "plant" } else { "arm" };
        let plant = self.plant_model(&model).map_err(|e| {
            let mut err = match e {
                SimError::Dynamics(d) => ctx.dynamics(table, d),
                other => ctx.invalid(table, "(its parameters)", other),
            };
            // A payload scale multiplies the payload keys: name it too.
            if let (ScenarioError::Invalid { key, .. }, Some(_)) = (&mut err, self.payload_scale) {
                key.push_str(", plant.payload_scale");
            }
            err
        })?;
        solver_work(ctx, &self.settings, &plant, table, self.initial_state.len())?;
        self.measurement_sensor(&plant)
            .map_err(|e| ctx.invalid("measurement", "(its entries)", e))?;
        self.estimator_on(&model).map_err(|e| {
            use super::EstimatorKind::{Ekf, Kalman, Luenberger};
            // Numbers as error messages print them (1e-300, not 300 zeros cut at 80 characters).
            let shown = flexarm_dynamics::modes::shown;
            let (key, value) = match self.estimation.as_ref().map(|e| e.estimator) {
                Some(Luenberger { radius }) => (
                    "estimator.kind, estimator.radius",
                    format!("\"luenberger\", {}", shown(radius)),
                ),
                Some(Ekf { process_noise }) => (
                    "estimator.kind, estimator.process_noise",
                    format!("\"ekf\", {}", shown(process_noise)),
                ),
                Some(Kalman { process_noise }) => (
                    "estimator.kind, estimator.process_noise",
                    format!("\"kalman\", {}", shown(process_noise)),
                ),
                _ => ("estimator", "(its keys)".to_string()),
            };
            // The design rests on the readings' variances too: name them.
            let mut key = key.to_string();
            let mut value = value;
            for (i, m) in self.estimation.iter().flat_map(|e| e.measurements.iter().enumerate()) {
                key.push_str(&format!(", measurement[{i}].noise_std"));
                value.push_str(&format!(", {}", shown(m.noise_std)));
            }
            ctx.invalid(
                &key,
                value,
                format!("the estimator cannot be designed for these [[measurement]] entries (is every state seen? θ needs an encoder or a tip-angle sensor): {e}"),
            )
        })?;
        self.plant_on(plant)
            .map_err(|e| ctx.invalid("plant", "(its wrappers)", e))?;
        self.sensor_chain()
            .map_err(|e| ctx.invalid("sensor", "(its keys)", e))?;
        if let Err(e) = self.check_controller(&model) {
            return Err(match e {
                SimError::Control(ControlError::InvalidEta { eta, length }) => ctx.invalid(
                    "controller.eta",
                    eta,
                    format!("must lie in (0, L] = (0, {length}]"),
                ),
                SimError::Control(ControlError::UnstableDesign { eta, eta_star }) => ctx.invalid(
                    "controller.eta",
                    eta,
                    format!("at or beyond eta* = {eta_star} the inversion is unstable; set allow_unstable = true to run it anyway"),
                ),
                SimError::Control(ControlError::InvalidParameter {
                    name: "eta",
                    value,
                    reason,
                }) => ctx.invalid("controller.eta", value, reason),
                SimError::Control(ControlError::GeneratorFailed {
                    max_steps, reason, ..
                }) => ctx.invalid(
                    "simulation.duration",
                    self.settings.duration,
                    format!("the open-loop deflection generator cannot integrate this horizon within its limit of {max_steps} steps: {reason}"),
                ),
                SimError::Control(e @ ControlError::UnstableGenerator { .. }) => {
                    ctx.invalid("controller.kind", "\"joint-inversion-open-loop\"", e)
                }
                SimError::Estimate(e) if self.controller_kind == super::ControllerKind::Lqr => {
                    ctx.invalid(
                        "controller.q, controller.r",
                        "(the weights)",
                        format!("the LQR design fails: {e}"),
                    )
                }
                other => ctx.invalid("controller", "(its design)", other),
            });
        }
        Ok(())
    }
}

/// Refuses a run whose least work ([`crate::Settings::plan`], the simulator's own estimate, on
/// the plant model `plant` as the run builds it) exceeds the budget: an adaptive explicit
/// solver whose stability limit alone (h ω_max ≲ 3.3 for Dopri5, ≲ 6 for Dop853) would take
/// more plant evaluations than the budget (with many modes the fastest one forces tiny steps
/// whatever the tolerance: a run of 1000 modes would otherwise take hours before the budget
/// stops it), and the exponential integrator's up-front work. RK4's exact count is checked
/// with the settings.
fn solver_work(
    ctx: &Ctx<'_>,
    settings: &crate::Settings,
    plant: &FlexibleArm<f64>,
    table: &str,
    state_dim: usize,
) -> Result<(), ScenarioError> {
    // An arm plus other states (an actuator) is not a hub-driven arm: the exponential
    // integrator refuses it and `auto` falls back to Dopri5.
    let arm_only = state_dim == plant.state_dim();
    let m = plant.modes();
    if m == 0 {
        return Ok(());
    }
    let omega = plant.fastest_mode_frequency();
    let plan = settings.plan(Some(omega), arm_only, state_dim);
    let budget = settings.rhs_budget(state_dim) as f64;
    let evals = plan.evaluations;
    let name = match (settings.solver, plan.solver) {
        (Solver::Exponential { .. }, _) if !arm_only => {
            return Err(ctx.invalid(
                "simulation.solver",
                "\"exponential\"",
                "the exponential integrator needs the arm alone: it cannot be combined with plant.actuator_time_constant (an actuator state); use \"dopri5\" or \"rk4\"",
            ));
        }
        _ if evals <= budget => return Ok(()),
        (_, Solver::Exponential { .. }) => {
            return Err(ctx.invalid(
                "simulation.solver",
                format!("{:?}", settings.solver.name()),
                format!(
                    "with {m} modes the exponential integrator's work (a {n} x {n} eigendecomposition, then one such product per sample) is about {evals:.2e} plant-evaluation equivalents, beyond the budget of {budget:.2e} (simulation.max_rhs_evaluations); use fewer modes, a shorter run, or raise the budget",
                    n = state_dim - 2
                ),
            ));
        }
        (_, Solver::Rk4 { .. }) => return Ok(()),
        (Solver::Auto, _) => "auto (here dopri5)",
        (s, _) => s.name(),
    };
    let p = plant.parameters();
    let steps = plan.steps_per_sample;
    Err(ctx.invalid(
        "simulation.solver",
        format!("{name:?}"),
        format!(
            "with {m} modes the fastest mode (about {omega:.3e} rad/s, set by {table}.flexural_rigidity = {}, {table}.mass_per_length = {}, {table}.length = {} and the modes) needs at least {steps:.3e} steps per sample, about {evals:.2e} plant evaluations in all, beyond the budget of {budget:.2e} (simulation.max_rhs_evaluations); use fewer modes, a shorter run, or raise the budget",
            p.flexural_rigidity, p.mass_per_length, p.length
        ),
    ))
}
