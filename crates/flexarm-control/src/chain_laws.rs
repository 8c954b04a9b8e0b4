//! The joint laws of a planar flexible chain (`flexarm-chain`): joint PD with gravity
//! compensation, PD plus the rigid chain's computed torque, and joint inversion, the paper's
//! §3 for n joints.

use crate::{ControlError, Gains, JointReference, MultiController};
use flexarm_chain::{Chain, FlexibleChain};
use flexarm_dynamics::{Scalar, cast};
use nalgebra::{DMatrix, DVector};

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

/// k_p e + k_v ė per joint, e = θ_d − θ.
fn feedback<T: Scalar>(g: &Gains, r: &JointReference<T>, th: &[T], thd: &[T]) -> Vec<T> {
    (0..th.len())
        .map(|i| g.feedback(r.theta[i] - th[i], r.theta_dot[i] - thd[i]))
        .collect()
}

/// The rigid chain's B(θ) and h(θ, θ̇) (Coriolis, centrifugal and gravity terms).
fn rigid_terms<T: Scalar>(
    rigid: &FlexibleChain<T>,
    th: &[T],
    thd: &[T],
) -> (DMatrix<T>, DVector<T>) {
    let t = rigid
        .terms(th, thd)
        .expect("the rigid model has one coordinate per joint");
    (t.inertia, t.bias)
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
        })
    }
    /// The joint inertias B̂ that scale the gains.
    pub fn scale(&self) -> &[T] {
        &self.scale
    }
    /// g_r(θ): the rigid chain's gravity torques.
    fn gravity(&self, th: &[T]) -> DVector<T> {
        rigid_terms(&self.rigid, th, &vec![T::zero(); th.len()]).1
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
        let fb = feedback(&self.gains, r, th, thd);
        let g = self.gravity(th);
        for i in 0..n {
            u[i] = self.scale[i] * fb[i] + g[i];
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
        })
    }
}

impl<T: Scalar> MultiController<T> for ChainPdFeedforward<T> {
    /// # Panics
    /// As [`ChainPd`]'s.
    #[track_caller]
    fn torques(&mut self, _t: T, x: &[T], r: &JointReference<T>, u: &mut [T]) {
        let n = self.rigid.links();
        let (th, thd) = joints(x, n);
        let fb = feedback(&self.gains, r, th, thd);
        let (b, h) = rigid_terms(&self.rigid, &r.theta, &r.theta_dot);
        let a = DVector::from_iterator(n, (0..n).map(|i| r.theta_ddot[i] + fb[i]));
        let tau = b * a + h;
        u.copy_from_slice(tau.as_slice());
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
}

impl<T: Scalar> ChainJointInversion<T> {
    /// The law on the controller's model `model`.
    pub fn new(model: FlexibleChain<T>, gains: Gains) -> Self {
        Self { model, gains }
    }
    /// The controller's model.
    pub fn model(&self) -> &FlexibleChain<T> {
        &self.model
    }
}

impl<T: Scalar> MultiController<T> for ChainJointInversion<T> {
    /// # Panics
    /// If `x` does not have the model's 2N entries or `u` n (the simulator checks the state
    /// size through [`MultiController::state_dim`]). A configuration whose B_δδ is not positive
    /// definite (far outside the small-deflection range) gives NaN torques, which the simulator
    /// reports as a divergence.
    #[track_caller]
    fn torques(&mut self, _t: T, x: &[T], r: &JointReference<T>, u: &mut [T]) {
        let (n, dof) = (self.model.links(), self.model.dof());
        assert_eq!(x.len(), 2 * dof, "joint inversion reads its model's state");
        let (q, qd) = x.split_at(dof);
        let terms = self
            .model
            .terms(q, qd)
            .expect("the state has the model's size");
        let (b, h) = (terms.inertia, terms.bias);
        let (th, thd) = (&q[..n], &qd[..n]);
        let fb = feedback(&self.gains, r, th, thd);
        let a = DVector::from_iterator(n, (0..n).map(|i| r.theta_ddot[i] + fb[i]));
        let flex = dof - n;
        let mut delta_ddot = DVector::zeros(flex);
        if flex > 0 {
            let bdd = b.view((n, n), (flex, flex)).into_owned();
            let rhs = -(b.view((n, 0), (flex, n)) * &a + h.rows(n, flex));
            match bdd.cholesky() {
                Some(c) => delta_ddot = c.solve(&rhs),
                None => {
                    u.fill(cast(f64::NAN));
                    return;
                }
            }
        }
        let tau =
            b.view((0, 0), (n, n)) * &a + b.view((0, n), (n, flex)) * &delta_ddot + h.rows(0, n);
        u.copy_from_slice(tau.as_slice());
    }
    fn state_dim(&self) -> Option<usize> {
        Some(self.model.state_dim())
    }
}
