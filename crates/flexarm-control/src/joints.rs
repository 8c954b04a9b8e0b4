//! Several joints: the reference of n joint angles ([`JointReference`], [`JointTrajectory`],
//! [`JointCycloidal`]) and laws with n torques ([`MultiController`]).

use crate::{ControlError, Controller, Cycloidal, Reference, Trajectory};
use flexarm_dynamics::Scalar;

/// The desired joint angles θ_d (rad), rates θ̇_d (rad/s) and accelerations θ̈_d (rad/s²) of n
/// joints at one instant.
#[derive(Debug, Clone, PartialEq)]
pub struct JointReference<T> {
    /// θ_d.
    pub theta: Vec<T>,
    /// θ̇_d.
    pub theta_dot: Vec<T>,
    /// θ̈_d.
    pub theta_ddot: Vec<T>,
}

impl<T: Scalar> JointReference<T> {
    /// n joints at zero.
    pub fn zeros(n: usize) -> Self {
        Self {
            theta: vec![T::zero(); n],
            theta_dot: vec![T::zero(); n],
            theta_ddot: vec![T::zero(); n],
        }
    }
    /// Joint i's reference as a one-joint [`Reference`].
    ///
    /// # Panics
    /// If `i` is not below the number of joints.
    #[track_caller]
    pub fn joint(&self, i: usize) -> Reference<T> {
        Reference {
            y: self.theta[i],
            y_dot: self.theta_dot[i],
            y_ddot: self.theta_ddot[i],
        }
    }
}

/// A desired motion of n joints. Two required methods; a one-joint [`Trajectory`] is one
/// through [`OneJoint`].
pub trait JointTrajectory<T: Scalar> {
    /// Number of joints n.
    fn joints(&self) -> usize;
    /// The reference at t (s) into `r` (n entries in each vector).
    ///
    /// # Panics
    /// Implementations may panic if `r` does not have n entries (the simulator sizes it).
    fn sample_joints(&self, t: T, r: &mut JointReference<T>);
    /// Duration of the motion, after which the references are held (None if it never ends).
    fn duration(&self) -> Option<f64> {
        None
    }
}

/// Each joint on the cycloidal profile of the paper (§5) from its start to its end angle, all
/// in the same duration T: θ_d,i(t) = θ_i0 + Δ_i (t/T − sin(2πt/T)/(2π)) ([`Cycloidal`]).
///
/// ```
/// use flexarm_control::{JointCycloidal, JointReference, JointTrajectory};
/// let both = JointCycloidal::new(&[0.0, 0.0], &[1.0, -0.5], 2.0)?;
/// let mut r = JointReference::<f64>::zeros(2);
/// both.sample_joints(1.0, &mut r);
/// assert!((r.theta[0] - 0.5).abs() < 1e-15 && (r.theta[1] + 0.25).abs() < 1e-15);
/// # Ok::<(), flexarm_control::ControlError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct JointCycloidal {
    joints: Vec<Cycloidal>,
    duration: f64,
}

impl JointCycloidal {
    /// From the angles `start` to `end` (rad, one per joint) in `duration` (s).
    ///
    /// # Errors
    /// [`ControlError::DimensionMismatch`] for arrays of different lengths or empty ones, and
    /// those of [`Cycloidal::new`].
    pub fn new(start: &[f64], end: &[f64], duration: f64) -> Result<Self, ControlError> {
        if start.len() != end.len() || start.is_empty() {
            return Err(ControlError::DimensionMismatch {
                what: "end",
                expected: start.len().max(1),
                got: end.len(),
            });
        }
        let joints = start
            .iter()
            .zip(end)
            .map(|(&a, &b)| Cycloidal::new(a, b, duration))
            .collect::<Result<_, _>>()?;
        Ok(Self { joints, duration })
    }
    /// The joints' profiles.
    pub fn profiles(&self) -> &[Cycloidal] {
        &self.joints
    }
}

impl<T: Scalar> JointTrajectory<T> for JointCycloidal {
    fn joints(&self) -> usize {
        self.joints.len()
    }
    /// # Panics
    /// If `r` does not have one entry per joint.
    #[track_caller]
    fn sample_joints(&self, t: T, r: &mut JointReference<T>) {
        for (i, c) in self.joints.iter().enumerate() {
            let s = c.sample(t);
            r.theta[i] = s.y;
            r.theta_dot[i] = s.y_dot;
            r.theta_ddot[i] = s.y_ddot;
        }
    }
    fn duration(&self) -> Option<f64> {
        Some(self.duration)
    }
}

/// A one-joint [`Trajectory`] (or [`Controller`]) used where n joints are asked for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OneJoint<X>(pub X);

impl<T: Scalar, Tr: Trajectory<T>> JointTrajectory<T> for OneJoint<Tr> {
    fn joints(&self) -> usize {
        1
    }
    /// # Panics
    /// If `r` has no entry.
    #[track_caller]
    fn sample_joints(&self, t: T, r: &mut JointReference<T>) {
        let s = self.0.sample(t);
        r.theta[0] = s.y;
        r.theta_dot[0] = s.y_dot;
        r.theta_ddot[0] = s.y_ddot;
    }
    fn duration(&self) -> Option<f64> {
        self.0.duration()
    }
}

/// A control law with n torques, evaluated once per sample: the torques u_k to hold over
/// [t_k, t_{k+1}) from the time, the measured state and the joints' reference. One required
/// method; a one-joint [`Controller`] is one through [`OneJoint`].
pub trait MultiController<T: Scalar> {
    /// The torques into `u` (n entries).
    ///
    /// # Panics
    /// Implementations may panic if `x` or `u` do not have the sizes the law was built for
    /// (the simulator checks them before the run).
    fn torques(&mut self, t: T, x: &[T], reference: &JointReference<T>, u: &mut [T]);
    /// Clears internal state before a new run (default: nothing).
    fn reset(&mut self) {}
    /// The state size the law reads, if it has one (checked against the plant before a run).
    fn state_dim(&self) -> Option<usize> {
        None
    }
}

impl<T: Scalar, C: Controller<T>> MultiController<T> for OneJoint<C> {
    /// # Panics
    /// If `u` or the reference has no entry.
    #[track_caller]
    fn torques(&mut self, t: T, x: &[T], reference: &JointReference<T>, u: &mut [T]) {
        u[0] = self.0.torque(t, x, &reference.joint(0));
    }
    fn reset(&mut self) {
        self.0.reset();
    }
    fn state_dim(&self) -> Option<usize> {
        self.0.state_dim()
    }
}
