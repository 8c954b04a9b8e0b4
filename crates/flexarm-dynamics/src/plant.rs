//! The `Plant` trait (a continuous system ẋ = f(t, x, u) with a scalar input), its companion
//! [`ArmKinematics`] for plants whose state is laid out like an arm's, and the state view
//! [`ArmState`].

use crate::{DynamicsError, FlexibleArm, Scalar};
use nalgebra::DVector;

/// A continuous-time plant ẋ = f(t, x, u) with one input (the joint torque u), integrated by
/// the simulator (`flexarm-sim`) between two samples with u held constant.
///
/// Two required methods ([`Plant::state_dim`], [`Plant::rhs`]); the rest have defaults:
/// * [`Plant::kinematics`]: `Some` when the first 2m + 2 states are an arm's
///   (θ, δ₁ … δ_m, θ̇, δ̇₁ … δ̇_m); the simulator then records the link output y(η), the tip
///   position and the deflections, and stops a run whose tip deflection exceeds L. A plant that
///   is not an arm returns `None` (the default) and still simulates and records its state.
/// * [`Plant::applied_torque`] and [`Plant::transforms_torque`]: the torque the plant actually
///   receives for a commanded u (a saturation, a motor lag); by default u itself.
/// * [`Plant::breakpoints`] and [`Plant::enter_segment`]: instants where f is discontinuous
///   in t (a payload grasped at t_g); the simulator integrates up to each one and restarts there.
///
/// The m-mode [`FlexibleArm`] implements it; the wrappers of [`crate::wrappers`] compose around
/// any plant. A user's own plant:
///
/// ```
/// use flexarm_dynamics::Plant;
/// /// A rigid hub J θ̈ = u − b θ̇ (state x = (θ, θ̇)).
/// struct Hub { inertia: f64, friction: f64 }
/// impl Plant<f64> for Hub {
///     fn state_dim(&self) -> usize { 2 }
///     fn rhs(&self, _t: f64, x: &[f64], u: f64, dx: &mut [f64]) {
///         dx[0] = x[1];
///         dx[1] = (u - self.friction * x[1]) / self.inertia;
///     }
/// }
/// let mut dx = [0.0; 2];
/// Hub { inertia: 2.0, friction: 0.5 }.rhs(0.0, &[0.0, 1.0], 1.0, &mut dx);
/// assert_eq!(dx, [1.0, 0.25]);
/// ```
pub trait Plant<T: Scalar> {
    /// Number of states n.
    fn state_dim(&self) -> usize;

    /// Writes f(t, x, u) into `dx`.
    ///
    /// # Panics
    /// Implementations may panic when `x` or `dx` do not have [`Plant::state_dim`] entries (the
    /// simulator guarantees they do).
    fn rhs(&self, t: T, x: &[T], u: T, dx: &mut [T]);

    /// The arm layout of the state, if the plant is an arm (see the trait docs). Default `None`.
    fn kinematics(&self) -> Option<&dyn ArmKinematics<T>> {
        None
    }

    /// The torque the plant receives at state x when the controller commands u (e.g. a
    /// saturated or lagged torque), for the record. Default: u.
    fn applied_torque(&self, _t: T, _x: &[T], u: T) -> T {
        u
    }

    /// True if [`Plant::applied_torque`] can differ from the command (the record then keeps
    /// both). Default false.
    fn transforms_torque(&self) -> bool {
        false
    }

    /// Instants (s) at which f is discontinuous in t, increasing. The simulator never steps
    /// across one: it integrates up to it and calls [`Plant::enter_segment`] there. Default none.
    fn breakpoints(&self) -> &[f64] {
        &[]
    }

    /// Called by the simulator before it integrates a segment starting at `t` (s): at every
    /// sample instant and at every breakpoint. Plants that switch their dynamics at a breakpoint
    /// (see [`crate::wrappers::PayloadChange`]) select the regime here, so that the stage
    /// evaluations at the segment's ends belong to the right side. Default: nothing.
    fn enter_segment(&self, _t: f64) {}
    /// The m-mode arm this plant integrates, when its right-hand side is exactly that arm's
    /// driven at the hub by [`Plant::hub_torque`]:
    /// `rhs(t, x, u) = arm.rhs(t, x, hub_torque(t, x[0], x[m + 1], u))`, with the state being
    /// the arm's 2m + 2 entries and nothing else. The simulator's exponential integrator
    /// (`flexarm-sim`'s `Solver::Exponential`) needs this structure: it propagates the linear
    /// part of that arm exactly and only the non-linear hub terms numerically. Default `None`
    /// (a plant with more states, e.g. a motor lag, or a plant that is not an arm).
    fn hub_driven_arm(&self) -> Option<&FlexibleArm<T>> {
        None
    }

    /// The torque τ(t, θ, θ̇, u) that drives [`Plant::hub_driven_arm`] at the hub when the
    /// controller commands u (a saturation, hub friction); it may depend on the hub angle θ
    /// (rad) and rate θ̇ (rad/s) only. Default: u.
    fn hub_torque(&self, _t: T, _theta: T, _theta_dot: T, u: T) -> T {
        u
    }
}

/// What the simulator and the metrics need from a plant whose state starts with an arm's
/// (θ, δ₁ … δ_m, θ̇, δ̇₁ … δ̇_m) (further states, e.g. a motor's, may follow): the link length
/// and the deflection w(η) = Σ φ_i(η/L) δ_i as a row acting on δ.
///
/// Two required methods; [`ArmKinematics::modes`] defaults to the length of the tip row. With
/// them the simulator records y(η) = θ + w(η)/η (paper §4), the end point
/// p = R(θ)[L, w(L)]ᵀ (docs/ARCHITECTURE.md, §Conventions) and w(L).
pub trait ArmKinematics<T: Scalar> {
    /// Link length L (length units).
    fn length(&self) -> f64;

    /// L in the scalar type (default: [`ArmKinematics::length`] converted). A model built from
    /// dual parameters returns its dual length, so that the tip position L cos θ − w sin θ
    /// carries ∂/∂L.
    fn length_in_scalar(&self) -> T {
        crate::cast(self.length())
    }

    /// The row r(η) with w(η) = r(η)·δ (m entries) for η ∈ [0, L].
    ///
    /// # Errors
    /// [`DynamicsError::PositionOutOfRange`] (for the arm) for η outside [0, L].
    fn deflection_row(&self, eta: f64) -> Result<DVector<T>, DynamicsError>;

    /// Number m of modal (or other generalized) deflection coordinates.
    fn modes(&self) -> usize {
        self.deflection_row(self.length()).map_or(0, |r| r.len())
    }

    /// The row r(η)/η of the angular output y(η) = θ + r(η)·δ/η (1/length; zero at η = 0,
    /// where y = θ). Default: from [`ArmKinematics::deflection_row`].
    ///
    /// # Errors
    /// As [`ArmKinematics::deflection_row`].
    fn output_row(&self, eta: f64) -> Result<DVector<T>, DynamicsError> {
        let r = self.deflection_row(eta)?;
        Ok(if eta == 0.0 {
            r.map(|_| T::zero())
        } else {
            r.map(|v| v / crate::cast::<T>(eta))
        })
    }
}

impl<T: Scalar> ArmKinematics<T> for FlexibleArm<T> {
    fn length(&self) -> f64 {
        self.arm().beam().length()
    }
    fn length_in_scalar(&self) -> T {
        self.length
    }
    /// Φᵀ(η/L) (the mode shapes at ξ = η/L); Φ_e itself at the tip.
    fn deflection_row(&self, eta: f64) -> Result<DVector<T>, DynamicsError> {
        if eta == self.length_f64() {
            return Ok(self.tip_values().clone());
        }
        let p = self.link_point(eta)?;
        // φ(η/L)/η · η; at η = 0 the row is zero (the clamp).
        Ok(p.phi_over_eta().map(|v| v * crate::cast::<T>(eta)))
    }
    /// Φᵀ(η/L)/η of [`FlexibleArm::link_point`].
    fn output_row(&self, eta: f64) -> Result<DVector<T>, DynamicsError> {
        Ok(self.link_point(eta)?.phi_over_eta().clone())
    }
    fn modes(&self) -> usize {
        self.modes()
    }
}

impl<T: Scalar> FlexibleArm<T> {
    fn length_f64(&self) -> f64 {
        self.arm().beam().length()
    }
}

impl<T: Scalar> Plant<T> for FlexibleArm<T> {
    fn state_dim(&self) -> usize {
        FlexibleArm::state_dim(self)
    }

    /// ẋ = (θ̇, δ̇, θ̈, δ̈) with the accelerations of [`FlexibleArm::forward_dynamics_into`]
    /// (O(m), no allocation).
    ///
    /// # Panics
    /// If `x` or `dx` does not have 2m + 2 entries.
    #[track_caller]
    fn rhs(&self, _t: T, x: &[T], u: T, dx: &mut [T]) {
        let m = self.m;
        assert!(
            x.len() == 2 * m + 2 && dx.len() == 2 * m + 2,
            "state has {} entries and derivative {}, expected {}",
            x.len(),
            dx.len(),
            2 * m + 2
        );
        dx[..m + 1].copy_from_slice(&x[m + 1..]);
        let (head, delta_ddot) = dx.split_at_mut(m + 2);
        head[m + 1] = self.forward_dynamics_unchecked(x, u, delta_ddot);
    }

    fn kinematics(&self) -> Option<&dyn ArmKinematics<T>> {
        Some(self)
    }

    fn hub_driven_arm(&self) -> Option<&FlexibleArm<T>> {
        Some(self)
    }
}

/// A plant built around another one (a saturation, friction, a payload switch, a user's
/// disturbance or logger) that forwards to it everything it does not change.
///
/// One required method, [`PlantWrapper::inner`]; every other method defaults to the inner
/// plant's, so a wrapper overrides only what it changes and cannot drop the kinematics, the
/// breakpoints or the exponential integrator's data ([`Plant::hub_driven_arm`],
/// [`Plant::hub_torque`]) by forgetting to forward them. Every `PlantWrapper` is a [`Plant`]
/// (a blanket impl calls these methods) for every scalar `T` its inner plant is one for; the
/// methods are therefore generic in `T` with the bound `Self::Inner: Plant<T>`, and time is
/// `T` where [`Plant`] has it in `T` (`rhs`, `applied_torque`, `hub_torque`) and `f64` (s)
/// for the breakpoints. The wrappers of [`crate::wrappers`] and `Box<P>` are built on it.
///
/// The contract a wrapper keeps: the defaults assume that the wrapper's state is the inner
/// plant's and that its [`Plant::rhs`] is the inner plant's up to what the overridden methods
/// say. In particular, while [`PlantWrapper::hub_driven_arm`] forwards the inner arm, the
/// simulator's exponential integrator integrates `arm.rhs(t, x, hub_torque(t, θ, θ̇, u))`
/// and never calls [`PlantWrapper::rhs`]: a wrapper whose `rhs` changes the torque must
/// change [`PlantWrapper::hub_torque`] the same way (as [`crate::wrappers::TorqueSaturation`]
/// does), and one whose `rhs` is not the arm's driven at the hub (extra states, a
/// disturbance that is not a hub torque) must return `None` from `hub_driven_arm` (as
/// [`crate::wrappers::FirstOrderActuator`] does).
///
/// Where both traits are in scope, call a wrapper's plant methods through [`Plant`]
/// (`Plant::rhs(&w, ..)`): the method names are the same.
///
/// ```
/// use flexarm_dynamics::{Arm, FlexibleArm, Plant, PlantWrapper, Scalar};
/// use std::cell::Cell;
///
/// /// Counts the right-hand side evaluations; everything else is the inner plant's.
/// struct Counting<P> { inner: P, calls: Cell<usize> }
/// impl<P> PlantWrapper for Counting<P> {
///     type Inner = P;
///     fn inner(&self) -> &P { &self.inner }
///     fn rhs<T: Scalar>(&self, t: T, x: &[T], u: T, dx: &mut [T]) where P: Plant<T> {
///         self.calls.set(self.calls.get() + 1);
///         self.inner.rhs(t, x, u, dx)
///     }
/// }
/// let arm = FlexibleArm::<f64>::new(&Arm::de_luca_siciliano_1989()?)?;
/// let plant = Counting { inner: arm, calls: Cell::new(0) };
/// let mut dx = [0.0; 6];
/// Plant::rhs(&plant, 0.0, &[0.0; 6], 1.0, &mut dx);
/// assert_eq!(plant.calls.get(), 1);
/// assert!(Plant::<f64>::kinematics(&plant).is_some()); // forwarded, not dropped
/// assert!(Plant::<f64>::hub_driven_arm(&plant).is_some());
/// # Ok::<(), flexarm_dynamics::DynamicsError>(())
/// ```
pub trait PlantWrapper {
    /// The wrapped plant's type (unsized allowed: `Box<dyn Plant<T>>` wraps `dyn Plant<T>`).
    type Inner: ?Sized;

    /// The wrapped plant, to which every method not overridden forwards.
    fn inner(&self) -> &Self::Inner;

    /// [`Plant::state_dim`]; default: the inner plant's.
    fn state_dim<T: Scalar>(&self) -> usize
    where
        Self::Inner: Plant<T>,
    {
        self.inner().state_dim()
    }

    /// [`Plant::rhs`]; default: the inner plant's. See the trait docs for what an override
    /// must keep consistent.
    ///
    /// # Panics
    /// As the inner plant's, when `x` or `dx` do not have [`Plant::state_dim`] entries.
    #[track_caller]
    fn rhs<T: Scalar>(&self, t: T, x: &[T], u: T, dx: &mut [T])
    where
        Self::Inner: Plant<T>,
    {
        self.inner().rhs(t, x, u, dx)
    }

    /// [`Plant::kinematics`]; default: the inner plant's.
    fn kinematics<T: Scalar>(&self) -> Option<&dyn ArmKinematics<T>>
    where
        Self::Inner: Plant<T>,
    {
        self.inner().kinematics()
    }

    /// [`Plant::applied_torque`]; default: the inner plant's.
    fn applied_torque<T: Scalar>(&self, t: T, x: &[T], u: T) -> T
    where
        Self::Inner: Plant<T>,
    {
        self.inner().applied_torque(t, x, u)
    }

    /// [`Plant::transforms_torque`]; default: the inner plant's.
    fn transforms_torque<T: Scalar>(&self) -> bool
    where
        Self::Inner: Plant<T>,
    {
        self.inner().transforms_torque()
    }

    /// [`Plant::breakpoints`]; default: the inner plant's.
    fn breakpoints<T: Scalar>(&self) -> &[f64]
    where
        Self::Inner: Plant<T>,
    {
        self.inner().breakpoints()
    }

    /// [`Plant::enter_segment`]; default: the inner plant's.
    fn enter_segment<T: Scalar>(&self, t: f64)
    where
        Self::Inner: Plant<T>,
    {
        self.inner().enter_segment(t)
    }

    /// [`Plant::hub_driven_arm`]; default: the inner plant's (see the trait docs for when a
    /// wrapper must return `None` instead).
    fn hub_driven_arm<T: Scalar>(&self) -> Option<&FlexibleArm<T>>
    where
        Self::Inner: Plant<T>,
    {
        self.inner().hub_driven_arm()
    }

    /// [`Plant::hub_torque`]; default: the inner plant's.
    fn hub_torque<T: Scalar>(&self, t: T, theta: T, theta_dot: T, u: T) -> T
    where
        Self::Inner: Plant<T>,
    {
        self.inner().hub_torque(t, theta, theta_dot, u)
    }
}

/// Every [`PlantWrapper`] is a plant: each method calls the wrapper's (overridden or
/// forwarding) method of the same name.
impl<T: Scalar, W: PlantWrapper> Plant<T> for W
where
    W::Inner: Plant<T>,
{
    fn state_dim(&self) -> usize {
        PlantWrapper::state_dim::<T>(self)
    }
    #[track_caller]
    fn rhs(&self, t: T, x: &[T], u: T, dx: &mut [T]) {
        PlantWrapper::rhs(self, t, x, u, dx)
    }
    fn kinematics(&self) -> Option<&dyn ArmKinematics<T>> {
        PlantWrapper::kinematics::<T>(self)
    }
    fn applied_torque(&self, t: T, x: &[T], u: T) -> T {
        PlantWrapper::applied_torque(self, t, x, u)
    }
    fn transforms_torque(&self) -> bool {
        PlantWrapper::transforms_torque::<T>(self)
    }
    fn breakpoints(&self) -> &[f64] {
        PlantWrapper::breakpoints::<T>(self)
    }
    fn enter_segment(&self, t: f64) {
        PlantWrapper::enter_segment::<T>(self, t)
    }
    fn hub_driven_arm(&self) -> Option<&FlexibleArm<T>> {
        PlantWrapper::hub_driven_arm::<T>(self)
    }
    fn hub_torque(&self, t: T, theta: T, theta_dot: T, u: T) -> T {
        PlantWrapper::hub_torque(self, t, theta, theta_dot, u)
    }
}

/// A boxed plant (e.g. `Box<dyn Plant<T>>`) is its content.
impl<P: ?Sized> PlantWrapper for Box<P> {
    type Inner = P;
    fn inner(&self) -> &P {
        self
    }
}

/// A read-only view of an arm state x = (θ, δ₁ … δ_m, θ̇, δ̇₁ … δ̇_m) (2m + 2 entries), for
/// user control laws and observers.
///
/// ```
/// use flexarm_dynamics::ArmState;
/// let x = [0.1, 0.01, 0.02, 1.0, 0.3, 0.4];
/// let s = ArmState::new(&x);
/// assert_eq!((s.modes(), s.theta(), s.theta_dot()), (2, 0.1, 1.0));
/// assert_eq!((s.delta(), s.delta_dot()), (&x[1..3], &x[4..6]));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmState<'a, T> {
    x: &'a [T],
    m: usize,
}

impl<'a, T: Copy> ArmState<'a, T> {
    /// The view of `x`, with m = len/2 − 1 modes.
    ///
    /// # Panics
    /// If `x` has an odd number of entries or fewer than 2.
    #[track_caller]
    pub fn new(x: &'a [T]) -> Self {
        assert!(
            x.len() >= 2 && x.len() % 2 == 0,
            "an arm state (theta, delta, theta_dot, delta_dot) has 2m + 2 entries, got {}",
            x.len()
        );
        Self {
            x,
            m: x.len() / 2 - 1,
        }
    }
    /// The view of the first 2m + 2 entries of a longer plant state (e.g. an arm with a
    /// motor state), or `None` if `x` is shorter.
    pub fn with_modes(x: &'a [T], m: usize) -> Option<Self> {
        (x.len() >= 2 * m + 2).then(|| Self {
            x: &x[..2 * m + 2],
            m,
        })
    }
    /// m.
    pub fn modes(&self) -> usize {
        self.m
    }
    /// θ (rad).
    pub fn theta(&self) -> T {
        self.x[0]
    }
    /// δ (m entries).
    pub fn delta(&self) -> &'a [T] {
        &self.x[1..self.m + 1]
    }
    /// θ̇ (rad/s).
    pub fn theta_dot(&self) -> T {
        self.x[self.m + 1]
    }
    /// δ̇ (m entries).
    pub fn delta_dot(&self) -> &'a [T] {
        &self.x[self.m + 2..2 * self.m + 2]
    }
    /// The whole 2m + 2 slice.
    pub fn as_slice(&self) -> &'a [T] {
        self.x
    }
}
