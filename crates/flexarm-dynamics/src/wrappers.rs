//! Plant wrappers that compose around any [`Plant`]: torque saturation, hub friction, a
//! first-order actuator and a payload change at a given time (a grasp).
//!
//! Each keeps the inner plant's [`ArmKinematics`](crate::ArmKinematics) (the arm's states stay first), so the
//! simulator still records the link's output and tip. They nest:
//!
//! ```
//! use flexarm_dynamics::wrappers::{FirstOrderActuator, HubFriction, TorqueSaturation};
//! use flexarm_dynamics::{Arm, FlexibleArm, Plant};
//! let arm = FlexibleArm::<f64>::new(&Arm::de_luca_siciliano_1989()?)?;
//! // command → saturation at 2 ft·lb → motor lag of 5 ms → hub with friction → the arm.
//! let plant = TorqueSaturation::new(
//!     FirstOrderActuator::new(HubFriction::new(arm, 0.05, 0.02, 1e-3)?, 0.005)?,
//!     2.0,
//! )?;
//! assert_eq!(plant.state_dim(), 7); // (θ, δ₁, δ₂, θ̇, δ̇₁, δ̇₂) and the motor torque
//! assert_eq!(plant.applied_torque(0.0, &[0.0; 7], 5.0), 0.0); // the motor starts at rest
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use crate::arm::non_negative;
use crate::{DynamicsError, FlexibleArm, Plant, PlantWrapper, Scalar, cast, to_f64};
use std::cell::Cell;

fn positive(field: &'static str, value: f64) -> Result<f64, DynamicsError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(DynamicsError::InvalidParameter {
            field,
            value,
            reason: "must be finite and > 0",
        })
    }
}

/// Torque saturation: the plant receives u_a = clamp(u, −u_max, u_max) (ft·lb, or the caller's
/// units) for a commanded u.
#[derive(Debug, Clone)]
pub struct TorqueSaturation<P> {
    inner: P,
    limit: f64,
}

impl<P> TorqueSaturation<P> {
    /// `limit` = u_max > 0.
    ///
    /// # Errors
    /// [`DynamicsError::InvalidParameter`] unless `limit` is finite and > 0.
    pub fn new(inner: P, limit: f64) -> Result<Self, DynamicsError> {
        Ok(Self {
            inner,
            limit: positive("torque_limit", limit)?,
        })
    }
    /// u_max.
    pub fn limit(&self) -> f64 {
        self.limit
    }
    /// The wrapped plant.
    pub fn inner(&self) -> &P {
        &self.inner
    }
    fn clamp<T: Scalar>(&self, u: T) -> T {
        let l: T = cast(self.limit);
        if u > l {
            l
        } else if u < -l {
            -l
        } else {
            u
        }
    }
}

impl<P> PlantWrapper for TorqueSaturation<P> {
    type Inner = P;
    fn inner(&self) -> &P {
        &self.inner
    }
    /// The inner plant's at the saturated command.
    fn rhs<T: Scalar>(&self, t: T, x: &[T], u: T, dx: &mut [T])
    where
        P: Plant<T>,
    {
        self.inner.rhs(t, x, self.clamp(u), dx)
    }
    /// The inner plant's at the saturated command.
    fn applied_torque<T: Scalar>(&self, t: T, x: &[T], u: T) -> T
    where
        P: Plant<T>,
    {
        self.inner.applied_torque(t, x, self.clamp(u))
    }
    fn transforms_torque<T: Scalar>(&self) -> bool
    where
        P: Plant<T>,
    {
        true
    }
    /// The inner plant's hub torque at the saturated command.
    fn hub_torque<T: Scalar>(&self, t: T, theta: T, theta_dot: T, u: T) -> T
    where
        P: Plant<T>,
    {
        self.inner.hub_torque(t, theta, theta_dot, self.clamp(u))
    }
}

/// Hub friction, viscous plus Coulomb, as a torque opposing the joint's motion:
/// τ_f(θ̇) = b θ̇ + τ_c tanh(θ̇ / v_s), so the arm receives u − τ_f(θ̇).
///
/// The Coulomb part is the smooth (regularized) model: tanh replaces sign(θ̇) within about
/// ±v_s (rad/s) of rest, which keeps f Lipschitz for the integrators; there is no stiction
/// (no stick-slip state). The friction power τ_f θ̇ ≥ 0 is dissipated:
/// dE/dt = u θ̇ − τ_f(θ̇) θ̇ − δ̇ᵀFδ̇ for the arm.
#[derive(Debug, Clone)]
pub struct HubFriction<P> {
    inner: P,
    viscous: f64,
    coulomb: f64,
    velocity: f64,
    theta_dot: usize,
}

impl<P> HubFriction<P> {
    /// b (`viscous`, ft·lb·s/rad) ≥ 0, τ_c (`coulomb`, ft·lb) ≥ 0 and the regularization
    /// velocity v_s > 0 (rad/s) around an arm plant (one with [`Plant::kinematics`]).
    ///
    /// # Errors
    /// [`DynamicsError::InvalidParameter`] for a plant that is not an arm, a negative or
    /// non-finite b or τ_c, or a v_s that is not finite and > 0.
    pub fn new<T: Scalar>(
        inner: P,
        viscous: f64,
        coulomb: f64,
        velocity: f64,
    ) -> Result<Self, DynamicsError>
    where
        P: Plant<T>,
    {
        let m = inner
            .kinematics()
            .map(|k| k.modes())
            .ok_or(DynamicsError::InvalidParameter {
                field: "hub_viscous_friction",
                value: viscous,
                reason: "hub friction needs an arm plant (theta_dot at index m + 1)",
            })?;
        Ok(Self {
            inner,
            viscous: non_negative("hub_viscous_friction", viscous)?,
            coulomb: non_negative("hub_coulomb_friction", coulomb)?,
            velocity: positive("hub_friction_velocity", velocity)?,
            theta_dot: m + 1,
        })
    }
    /// τ_f(θ̇) = b θ̇ + τ_c tanh(θ̇/v_s).
    pub fn friction_torque<T: Scalar>(&self, theta_dot: T) -> T {
        let z = theta_dot / cast::<T>(self.velocity);
        // tanh z is ±1 in f64 beyond |z| ≈ 19.1 (so this is bit-identical for f64), and a
        // dual number's tanh may be evaluated as sinh/cosh, which overflow to ∞/∞ there.
        let tanh = if to_f64(z).abs() > 20.0 {
            cast::<T>(to_f64(z).signum())
        } else {
            z.tanh()
        };
        cast::<T>(self.viscous) * theta_dot + cast::<T>(self.coulomb) * tanh
    }
    /// The wrapped plant.
    pub fn inner(&self) -> &P {
        &self.inner
    }
}

impl<P> PlantWrapper for HubFriction<P> {
    type Inner = P;
    fn inner(&self) -> &P {
        &self.inner
    }
    /// The inner plant's at u − τ_f(θ̇).
    ///
    /// # Panics
    /// If `x` has no entry m + 1 (θ̇).
    #[track_caller]
    fn rhs<T: Scalar>(&self, t: T, x: &[T], u: T, dx: &mut [T])
    where
        P: Plant<T>,
    {
        let tf = self.friction_torque(x[self.theta_dot]);
        self.inner.rhs(t, x, u - tf, dx)
    }
    /// The inner plant's hub torque at u − τ_f(θ̇).
    fn hub_torque<T: Scalar>(&self, t: T, theta: T, theta_dot: T, u: T) -> T
    where
        P: Plant<T>,
    {
        self.inner
            .hub_torque(t, theta, theta_dot, u - self.friction_torque(theta_dot))
    }
}

/// A first-order actuator (motor with current loop): the torque τ reaching the plant follows
/// the command with time constant T_a, τ̇ = (u − τ)/T_a. It adds one state, appended after
/// the inner plant's: x = (x_inner, τ); τ(0) is part of the initial state (0 by default).
#[derive(Debug, Clone)]
pub struct FirstOrderActuator<P> {
    inner: P,
    time_constant: f64,
}

impl<P> FirstOrderActuator<P> {
    /// T_a > 0 (s).
    ///
    /// # Errors
    /// [`DynamicsError::InvalidParameter`] unless T_a is finite and > 0.
    pub fn new(inner: P, time_constant: f64) -> Result<Self, DynamicsError> {
        Ok(Self {
            inner,
            time_constant: positive("actuator_time_constant", time_constant)?,
        })
    }
    /// T_a (s).
    pub fn time_constant(&self) -> f64 {
        self.time_constant
    }
    /// The wrapped plant.
    pub fn inner(&self) -> &P {
        &self.inner
    }
}

impl<P> PlantWrapper for FirstOrderActuator<P> {
    type Inner = P;
    fn inner(&self) -> &P {
        &self.inner
    }
    /// The inner plant's states and τ.
    fn state_dim<T: Scalar>(&self) -> usize
    where
        P: Plant<T>,
    {
        self.inner.state_dim() + 1
    }
    /// The inner plant's at the torque state τ, then τ̇ = (u − τ)/T_a.
    ///
    /// # Panics
    /// If `x` or `dx` has fewer than n + 1 entries, n the inner plant's states.
    #[track_caller]
    fn rhs<T: Scalar>(&self, t: T, x: &[T], u: T, dx: &mut [T])
    where
        P: Plant<T>,
    {
        let n = self.inner.state_dim();
        let tau = x[n];
        self.inner.rhs(t, &x[..n], tau, &mut dx[..n]);
        dx[n] = (u - tau) / cast::<T>(self.time_constant);
    }
    /// The inner plant's at the torque state τ.
    ///
    /// # Panics
    /// If `x` has fewer than n + 1 entries.
    #[track_caller]
    fn applied_torque<T: Scalar>(&self, t: T, x: &[T], _u: T) -> T
    where
        P: Plant<T>,
    {
        let n = self.inner.state_dim();
        self.inner.applied_torque(t, &x[..n], x[n])
    }
    fn transforms_torque<T: Scalar>(&self) -> bool
    where
        P: Plant<T>,
    {
        true
    }
    /// `None`: the torque state is not the arm's.
    fn hub_driven_arm<T: Scalar>(&self) -> Option<&FlexibleArm<T>>
    where
        P: Plant<T>,
    {
        None
    }
    /// u (unused: there is no hub-driven arm).
    fn hub_torque<T: Scalar>(&self, _t: T, _theta: T, _theta_dot: T, u: T) -> T
    where
        P: Plant<T>,
    {
        u
    }
}

/// A payload change at time t_g (a grasp or a release): the plant follows `before` for
/// t < t_g and `after` from t_g on, with the state continuous across t_g (no impact is
/// modelled: the new payload moves with the tip). Both plants must have the same state layout
/// — for arms, the same mode shapes, e.g. `FlexibleArm::with_shapes(&heavier, light.shapes()
/// .clone())`, so that δ keeps its meaning. The simulator integrates up to t_g exactly (it is a
/// [`Plant::breakpoints`] entry) and switches in [`Plant::enter_segment`].
#[derive(Debug)]
pub struct PayloadChange<P> {
    before: P,
    after: P,
    time: [f64; 1],
    switched: Cell<bool>,
}

impl<P> PayloadChange<P> {
    /// `before` until `time` (s, finite), `after` from then on.
    ///
    /// # Errors
    /// [`DynamicsError::InvalidParameter`] for a non-finite `time`,
    /// [`DynamicsError::DimensionMismatch`] if the two plants have different state sizes.
    pub fn new<T: Scalar>(before: P, after: P, time: f64) -> Result<Self, DynamicsError>
    where
        P: Plant<T>,
    {
        if !time.is_finite() {
            return Err(DynamicsError::InvalidParameter {
                field: "payload_change_time",
                value: time,
                reason: "must be finite",
            });
        }
        if before.state_dim() != after.state_dim() {
            return Err(DynamicsError::DimensionMismatch {
                what: "plant after the payload change",
                expected: before.state_dim(),
                got: after.state_dim(),
            });
        }
        Ok(Self {
            before,
            after,
            time: [time],
            switched: Cell::new(false),
        })
    }
    /// t_g (s).
    pub fn time(&self) -> f64 {
        self.time[0]
    }
    fn active(&self) -> &P {
        if self.switched.get() {
            &self.after
        } else {
            &self.before
        }
    }
}

/// The inner plant is the active one: `before` until t_g, `after` from then on.
impl<P> PlantWrapper for PayloadChange<P> {
    type Inner = P;
    fn inner(&self) -> &P {
        self.active()
    }
    fn transforms_torque<T: Scalar>(&self) -> bool
    where
        P: Plant<T>,
    {
        self.before.transforms_torque() || self.after.transforms_torque()
    }
    /// Only the switch time t_g.
    fn breakpoints<T: Scalar>(&self) -> &[f64]
    where
        P: Plant<T>,
    {
        &self.time
    }
    /// Selects `before` or `after` for the segment starting at `t`, then the active plant's.
    fn enter_segment<T: Scalar>(&self, t: f64)
    where
        P: Plant<T>,
    {
        self.switched.set(t >= self.time[0]);
        self.active().enter_segment(t)
    }
}
