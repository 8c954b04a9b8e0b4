//! Plants with several inputs: [`MultiPlant`], and [`SingleInput`], a one-input [`Plant`] as one.

use crate::{Plant, Scalar};

/// A continuous-time plant ẋ = f(t, x, u) with n inputs u = (u₁ … u_n) (the joint torques of a
/// chain of links), integrated by the simulator between two samples with u held constant.
///
/// A plant with several inputs (`flexarm-chain`'s `FlexibleChain`) implements this trait; a
/// one-input [`Plant`] is written as before and is a `MultiPlant` with one input through
/// [`SingleInput`] (the m-mode [`crate::FlexibleArm`] is one directly). Three required methods,
/// the two sizes (neither has a safe default) and the right-hand side; breakpoints as
/// [`Plant::breakpoints`] and [`Plant::enter_segment`].
///
/// (A blanket implementation for every `Plant` is not possible: a downstream crate could
/// implement `Plant` for a multi-input plant's type with its own scalar, and the two
/// implementations would overlap.)
///
/// ```
/// use flexarm_dynamics::MultiPlant;
/// /// Two decoupled rigid hubs J θ̈_i = u_i (state (θ₁, θ₂, θ̇₁, θ̇₂)).
/// struct Hubs { inertia: f64 }
/// impl MultiPlant<f64> for Hubs {
///     fn state_dim(&self) -> usize { 4 }
///     fn inputs(&self) -> usize { 2 }
///     fn rhs_inputs(&self, _t: f64, x: &[f64], u: &[f64], dx: &mut [f64]) {
///         dx[..2].copy_from_slice(&x[2..]);
///         dx[2] = u[0] / self.inertia;
///         dx[3] = u[1] / self.inertia;
///     }
/// }
/// let mut dx = [0.0; 4];
/// Hubs { inertia: 2.0 }.rhs_inputs(0.0, &[0.0, 0.0, 1.0, 0.0], &[1.0, -4.0], &mut dx);
/// assert_eq!(dx, [1.0, 0.0, 0.5, -2.0]);
/// ```
pub trait MultiPlant<T: Scalar> {
    /// Number of states.
    fn state_dim(&self) -> usize;

    /// Number of inputs n.
    fn inputs(&self) -> usize;

    /// Writes f(t, x, u) into `dx`.
    ///
    /// # Panics
    /// Implementations may panic when `x`, `dx` or `u` do not have [`MultiPlant::state_dim`]
    /// and [`MultiPlant::inputs`] entries (the simulator guarantees they do).
    fn rhs_inputs(&self, t: T, x: &[T], u: &[T], dx: &mut [T]);

    /// Instants (s) at which f is discontinuous in t, increasing (as [`Plant::breakpoints`]).
    /// Default none.
    fn breakpoints(&self) -> &[f64] {
        &[]
    }

    /// Called before the simulator integrates a segment starting at `t` (s), as
    /// [`Plant::enter_segment`]. Default: nothing.
    fn enter_segment(&self, _t: f64) {}

    /// The work of one evaluation of f in the unit of the simulator's work budget (plant
    /// evaluations × state size: the default budget, 2.5·10⁸, is a few seconds on one core),
    /// so that a plant whose evaluation costs more than a pass over its state gets
    /// proportionally fewer evaluations before a run stops with its budget spent. Default: the
    /// state size (a right-hand side linear in it, as the one-link arm's).
    fn evaluation_work(&self) -> f64 {
        self.state_dim() as f64
    }

    /// The chain layout of the state, if the plant is a planar chain of links (see
    /// [`ChainKinematics`]); the simulator then records the tip and stops a run whose link
    /// deflects beyond its length. Default `None`.
    fn kinematics(&self) -> Option<&dyn ChainKinematics<T>> {
        None
    }
}

/// What the simulator needs from a plant whose state is a planar chain's
/// x = (θ₁ … θ_n, δ…, θ̇₁ … θ̇_n, δ̇…) (the layout of `flexarm-chain`'s `FlexibleChain`): the
/// link lengths, the joint and tip positions and each link's tip deflection.
pub trait ChainKinematics<T: Scalar> {
    /// l₁ … l_n (length).
    fn link_lengths(&self) -> Vec<f64>;
    /// The joints r₁ = 0 … r_n and the tip r_{n+1} in the base frame (n + 1 points) at the
    /// state x.
    fn joint_positions(&self, x: &[T]) -> Vec<[T; 2]>;
    /// Each link's tip deflection w_i(l_i) in its own frame at the state x (n entries).
    fn tip_deflections(&self, x: &[T]) -> Vec<T>;
    /// The tip r_{n+1} in the base frame at the state x: by default the last point of
    /// [`ChainKinematics::joint_positions`]. The simulator calls this once per recorded sample;
    /// override it to skip the joints and the allocation.
    ///
    /// # Panics
    /// If `joint_positions` returns no point (its contract is n + 1).
    #[track_caller]
    fn tip_position(&self, x: &[T]) -> [T; 2] {
        *self
            .joint_positions(x)
            .last()
            .expect("joint_positions returns n + 1 points")
    }
    /// [`ChainKinematics::tip_deflections`] written into `out` (n entries). The simulator calls
    /// this once per sample; override it to skip the allocation.
    ///
    /// # Panics
    /// If `out` does not have as many entries as `tip_deflections` returns.
    #[track_caller]
    fn tip_deflections_into(&self, x: &[T], out: &mut [T]) {
        out.copy_from_slice(&self.tip_deflections(x));
    }
}

/// A one-input [`Plant`] seen as a [`MultiPlant`] with one input.
///
/// ```
/// use flexarm_dynamics::{MultiPlant, Plant, SingleInput};
/// struct Hub;
/// impl Plant<f64> for Hub {
///     fn state_dim(&self) -> usize { 2 }
///     fn rhs(&self, _t: f64, x: &[f64], u: f64, dx: &mut [f64]) { dx[0] = x[1]; dx[1] = u; }
/// }
/// let plant = SingleInput(Hub);
/// let mut dx = [0.0; 2];
/// plant.rhs_inputs(0.0, &[0.0, 1.0], &[3.0], &mut dx);
/// assert_eq!((plant.inputs(), dx), (1, [1.0, 3.0]));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SingleInput<P>(pub P);

impl<T: Scalar, P: Plant<T>> MultiPlant<T> for SingleInput<P> {
    fn state_dim(&self) -> usize {
        self.0.state_dim()
    }
    fn inputs(&self) -> usize {
        1
    }
    /// [`Plant::rhs`] with u = `u[0]`.
    ///
    /// # Panics
    /// If `u` is empty.
    #[track_caller]
    fn rhs_inputs(&self, t: T, x: &[T], u: &[T], dx: &mut [T]) {
        self.0.rhs(t, x, u[0], dx);
    }
    fn breakpoints(&self) -> &[f64] {
        self.0.breakpoints()
    }
    fn enter_segment(&self, t: f64) {
        self.0.enter_segment(t);
    }
}

/// The m-mode arm: one input, the hub torque.
impl<T: Scalar> MultiPlant<T> for crate::FlexibleArm<T> {
    fn state_dim(&self) -> usize {
        crate::FlexibleArm::state_dim(self)
    }
    fn inputs(&self) -> usize {
        1
    }
    /// [`Plant::rhs`] with u = `u[0]`.
    ///
    /// # Panics
    /// If `u` is empty.
    #[track_caller]
    fn rhs_inputs(&self, t: T, x: &[T], u: &[T], dx: &mut [T]) {
        self.rhs(t, x, u[0], dx);
    }
}
