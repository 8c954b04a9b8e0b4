//! The joint laws of a planar flexible chain (`flexarm-chain`): joint PD with gravity
//! compensation, PD plus the rigid chain's computed torque, and joint inversion, the paper's
//! §3 for n joints.

use crate::{ControlError, Gains, JointReference, MultiController};
use flexarm_chain::{Chain, FlexibleChain};
use flexarm_dynamics::{Scalar, cast};

/// The joint angles θ (first n entries) and rates θ̇ (entries N … N + n − 1 of a state of 2N
/// entries) of a chain state of any number of modes.
///
/// # Panics
/// If `x` has an odd length or fewer than 2n entries.
#[track_caller]
fn joints<T: Scalar>(x: &[T], n: usize) -> (&[T], &[T]) {
    assert!(
        x.len() % 2 == 0 && x.len() >= 2 * n,
        "a chain state of {n} joints has an even number of at least {} entries, not {}",
        2 * n,
        x.len()
    );
    let half = x.len() / 2;
    (&x[..n], &x[half..half + n])
}

/// The rigid chain's computed torque B_r(θ) θ̈ + h_r(θ, θ̇) into `u`.
fn rigid_torque<T: Scalar>(rigid: &FlexibleChain<T>, th: &[T], thd: &[T], thdd: &[T], u: &mut [T]) {
    rigid
        .generalized_forces(th, thd, thdd, u)
        .expect("the rigid model has one coordinate per joint");
}

/// Joint PD designed on the rigid chain, with gravity compensation:
/// τ = B̂ (k_p (θ_d − θ) + k_v (θ̇_d − θ̇)) + g_r(θ), B̂ = diag B_r(0) the rigid chain's joint
/// inertias in the straight configuration and g_r the rigid chain's gravity torques (zero in
/// the horizontal plane). For one link this is the one-link [`crate::Pd`]
/// (u = b₁₁(0)(k_p e + k_v ė), paper §5). Reads θ and θ̇ only, so it runs on a chain of any
/// number of modes.
///
/// ```
/// use flexarm_chain::Chain;
/// use flexarm_control::{ChainPd, Gains, JointReference, MultiController};
/// let mut law = ChainPd::<f64>::new(&Chain::two_link_benchmark()?, Gains::de_luca_siciliano_1989())?;
/// let mut u = [0.0; 2];
/// let mut r = JointReference::zeros(2);
/// r.theta[1] = 0.01;
/// law.torques(0.0, &[0.0; 12], &r, &mut u);
/// assert!(u[0] == 0.0 && u[1] > 0.0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone)]
pub struct ChainPd<T: Scalar> {
    rigid: FlexibleChain<T>,
    gains: Gains,
    scale: Vec<T>,
    zero: Vec<T>,
}

impl<T: Scalar> ChainPd<T> {
    /// The law for `chain` (the controller's model) with gains k_p, k_v.
    ///
    /// # Errors
    /// [`ControlError::Chain`] if the rigid model cannot be built.
    pub fn new(chain: &Chain, gains: Gains) -> Result<Self, ControlError> {
        let rigid = FlexibleChain::new(&chain.rigid())?;
        let n = chain.len();
        let b0 = rigid.inertia(&vec![T::zero(); n])?;
        Ok(Self {
            rigid,
            gains,
            scale: (0..n).map(|i| b0[(i, i)]).collect(),
            zero: vec![T::zero(); n],
        })
    }
    /// The joint inertias B̂ that scale the gains.
    pub fn scale(&self) -> &[T] {
        &self.scale
    }
}

impl<T: Scalar> MultiController<T> for ChainPd<T> {
    /// # Panics
    /// If `x` is not a chain state of these joints (see the type) or `u` does not have n
    /// entries.
    #[track_caller]
    fn torques(&mut self, _t: T, x: &[T], r: &JointReference<T>, u: &mut [T]) {
        let n = self.scale.len();
        let (th, thd) = joints(x, n);
        // g_r(θ): the rigid chain's torques at rest, its gravity.
        rigid_torque(&self.rigid, th, &self.zero, &self.zero, u);
        for (i, ui) in u.iter_mut().enumerate() {
            *ui += self.scale[i]
                * self
                    .gains
                    .feedback(r.theta[i] - th[i], r.theta_dot[i] - thd[i]);
        }
    }
}

/// PD plus the rigid chain's computed torque (the rigid-model design of the paper's §5 for n
/// joints): τ = B_r(θ_d)(θ̈_d + k_p (θ_d − θ) + k_v (θ̇_d − θ̇)) + h_r(θ_d, θ̇_d), B_r and h_r
/// the rigid chain's inertia matrix and Coriolis, centrifugal and gravity terms. For one link
/// in the horizontal plane this is the one-link [`crate::PdFeedforward`]
/// (u = b₁₁(0)(ÿ_d + k_p e + k_v ė)). Reads θ and θ̇ only.
#[derive(Debug, Clone)]
pub struct ChainPdFeedforward<T: Scalar> {
    rigid: FlexibleChain<T>,
    gains: Gains,
    a: Vec<T>,
}

impl<T: Scalar> ChainPdFeedforward<T> {
    /// The law for `chain` (the controller's model) with gains k_p, k_v.
    ///
    /// # Errors
    /// [`ControlError::Chain`] if the rigid model cannot be built.
    pub fn new(chain: &Chain, gains: Gains) -> Result<Self, ControlError> {
        Ok(Self {
            rigid: FlexibleChain::new(&chain.rigid())?,
            gains,
            a: vec![T::zero(); chain.len()],
        })
    }
}

impl<T: Scalar> MultiController<T> for ChainPdFeedforward<T> {
    /// # Panics
    /// As [`ChainPd`]'s.
    #[track_caller]
    fn torques(&mut self, _t: T, x: &[T], r: &JointReference<T>, u: &mut [T]) {
        let n = self.a.len();
        let (th, thd) = joints(x, n);
        for i in 0..n {
            self.a[i] = r.theta_ddot[i]
                + self
                    .gains
                    .feedback(r.theta[i] - th[i], r.theta_dot[i] - thd[i]);
        }
        rigid_torque(&self.rigid, &r.theta, &r.theta_dot, &self.a, u);
    }
}

/// Joint inversion for n joints (the paper's §3.2, closed loop, generalized): the torques that
/// give θ̈ = a exactly in the controller's model, a = θ̈_d + k_v(θ̇_d − θ̇) + k_p(θ_d − θ).
///
/// With q = (θ, δ) and B q̈ + h = Sτ (`flexarm-chain`'s model, h the Coriolis, centrifugal,
/// elastic, damping and gravity terms), the δ rows give δ̈ = −B_δδ⁻¹(B_δθ a + h_δ) and the θ
/// rows τ = B_θθ a + B_θδ δ̈ + h_θ. The joint errors then obey ë + k_v ė + k_p e = 0 and the
/// deflections are the zero dynamics B_δδ δ̈ + h_δ = −B_δθ a, which at rest are the chain's
/// locked-joint vibration (`flexarm_chain::joint_zero_dynamics`): stable, as for one link
/// (paper §3), marginally without damping. For one link without damping this is the one-link
/// [`crate::JointInversion`] closed loop.
#[derive(Debug, Clone)]
pub struct ChainJointInversion<T: Scalar> {
    model: FlexibleChain<T>,
    gains: Gains,
    a: Vec<T>,
}

impl<T: Scalar> ChainJointInversion<T> {
    /// The law on the controller's model `model`.
    pub fn new(model: FlexibleChain<T>, gains: Gains) -> Self {
        let a = vec![T::zero(); model.links()];
        Self { model, gains, a }
    }
    /// The controller's model.
    pub fn model(&self) -> &FlexibleChain<T> {
        &self.model
    }
}

impl<T: Scalar> MultiController<T> for ChainJointInversion<T> {
    /// The torques of [`FlexibleChain::joint_inversion_torques`] for θ̈ = a (no allocation).
    ///
    /// # Panics
    /// If `x` does not have the model's 2N entries or `u` n (the simulator checks the state
    /// size through [`MultiController::state_dim`]). A configuration whose B_δδ is not positive
    /// definite (far outside the small-deflection range) gives NaN torques, which the simulator
    /// reports as a divergence.
    #[track_caller]
    fn torques(&mut self, _t: T, x: &[T], r: &JointReference<T>, u: &mut [T]) {
        let dof = self.model.dof();
        assert_eq!(x.len(), 2 * dof, "joint inversion reads its model's state");
        let (q, qd) = x.split_at(dof);
        for (i, a) in self.a.iter_mut().enumerate() {
            *a = r.theta_ddot[i]
                + self
                    .gains
                    .feedback(r.theta[i] - q[i], r.theta_dot[i] - qd[i]);
        }
        if self
            .model
            .joint_inversion_torques(q, qd, &self.a, u)
            .is_err()
        {
            u.fill(cast(f64::NAN));
        }
    }
    fn state_dim(&self) -> Option<usize> {
        Some(self.model.state_dim())
    }
}
