//! The `Plant` trait: a continuous system ẋ = f(t, x, u) with a scalar input.

use crate::{FlexibleArm, Scalar};

/// A continuous-time plant ẋ = f(t, x, u) with one input (the joint torque), integrated by the
/// simulator. One required method; the flexible arm implements it.
pub trait Plant<T: Scalar> {
    /// Number of states.
    fn state_dim(&self) -> usize;

    /// Writes f(t, x, u) into `dx`. `x` and `dx` have [`Plant::state_dim`] entries (the
    /// simulator guarantees it; other sizes panic).
    fn rhs(&self, t: T, x: &[T], u: T, dx: &mut [T]);
}

impl<T: Scalar> Plant<T> for FlexibleArm<T> {
    fn state_dim(&self) -> usize {
        FlexibleArm::state_dim(self)
    }

    /// ẋ = (θ̇, δ̇, θ̈, δ̈) with the accelerations of [`FlexibleArm::forward_dynamics_into`]
    /// (O(m), no allocation).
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
}
