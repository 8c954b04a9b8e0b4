//! A Cartesian tip trajectory for two-link chains: the tip of the rigid chain on a straight line,
//! the joint references from its closed-form inverse kinematics.

use crate::{ControlError, Cycloidal, JointReference, JointTrajectory, Trajectory};
use flexarm_chain::Chain;
use flexarm_dynamics::{Scalar, cast};

/// Which of the two inverse-kinematics solutions of a planar two-link arm: the elbow angle θ₂
/// positive (`Left`, the elbow turned counter-clockwise) or negative (`Right`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Elbow {
    /// θ₂ ∈ (0, π).
    Left,
    /// θ₂ ∈ (−π, 0).
    Right,
}

/// The tip of a rigid two-link chain (lengths l₁, l₂) on the straight line from p₀ to p₁ with
/// the paper's cycloidal time law s(t) from 0 to 1 in T (p = p₀ + s (p₁ − p₀)), and the joint
/// references that put it there: the closed-form inverse kinematics
/// cos θ₂ = (|p|² − l₁² − l₂²)/(2 l₁ l₂), θ₁ = atan2(p_y, p_x) − atan2(l₂ sin θ₂, l₁ + l₂ cos θ₂)
/// (e.g. Siciliano et al., *Robotics*, §2.12; the direction of p unwrapped along the line, so
/// that θ₁ is continuous), θ̇ = J⁻¹ṗ and θ̈ = J⁻¹(p̈ − J̇θ̇) with the rigid
/// chain's Jacobian J(θ). The flexible chain's joints then follow the rigid chain's inverse
/// kinematics (its tip, deflected, does not follow the line exactly).
///
/// ```
/// use flexarm_control::{Elbow, JointReference, JointTrajectory, TipLine};
/// let line = TipLine::new([0.5, 0.5], [0.8, 0.2], [0.3, 0.7], 2.0, Elbow::Left)?;
/// let mut r = JointReference::<f64>::zeros(2);
/// line.sample_joints(1.0, &mut r);
/// // Forward kinematics of the references: the line's midpoint.
/// let (a, b) = (r.theta[0], r.theta[0] + r.theta[1]);
/// let tip = [0.5 * a.cos() + 0.5 * b.cos(), 0.5 * a.sin() + 0.5 * b.sin()];
/// assert!((tip[0] - 0.55).abs() < 1e-12 && (tip[1] - 0.45).abs() < 1e-12);
/// # Ok::<(), flexarm_control::ControlError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct TipLine {
    lengths: [f64; 2],
    start: [f64; 2],
    end: [f64; 2],
    profile: Cycloidal,
    elbow: Elbow,
}

/// How far inside the workspace (relative to l₁ + l₂) every point of the line must stay, so that
/// the Jacobian is invertible along it (cos θ₂ = ±1 is singular).
const MARGIN: f64 = 1e-3;

impl TipLine {
    /// The line from `start` to `end` (length units, base frame) in `duration` (s) for links of
    /// `lengths`.
    ///
    /// # Errors
    /// [`ControlError::InvalidParameter`] for lengths that are not finite and > 0, a
    /// non-finite point, a duration that is not finite and > 0, or a line that leaves the
    /// annulus |l₁ − l₂| < |p| < l₁ + l₂ (less a margin of 1e-3 (l₁ + l₂)), where the inverse
    /// kinematics is singular or has no solution.
    pub fn new(
        lengths: [f64; 2],
        start: [f64; 2],
        end: [f64; 2],
        duration: f64,
        elbow: Elbow,
    ) -> Result<Self, ControlError> {
        for l in lengths {
            if !(l.is_finite() && l > 0.0) {
                return Err(ControlError::InvalidParameter {
                    name: "length",
                    value: l,
                    reason: "must be finite and > 0",
                });
            }
        }
        for v in start.iter().chain(&end) {
            if !v.is_finite() {
                return Err(ControlError::InvalidParameter {
                    name: "tip point",
                    value: *v,
                    reason: "must be finite",
                });
            }
        }
        let profile = Cycloidal::new(0.0, 1.0, duration)?;
        // The farthest point of a segment from the base is an end; the nearest is an end or
        // the foot of the perpendicular.
        let d = [end[0] - start[0], end[1] - start[1]];
        let dd = d[0] * d[0] + d[1] * d[1];
        let s = if dd > 0.0 {
            (-(start[0] * d[0] + start[1] * d[1]) / dd).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let near = (start[0] + s * d[0]).hypot(start[1] + s * d[1]);
        let far = start[0].hypot(start[1]).max(end[0].hypot(end[1]));
        let reach = lengths[0] + lengths[1];
        let margin = MARGIN * reach;
        if far > reach - margin {
            return Err(ControlError::InvalidParameter {
                name: "farthest distance of the line from the base",
                value: far,
                reason: "the line leaves the workspace: every point must be within l1 + l2 of the base (less a margin of 1e-3 of it)",
            });
        }
        if near < (lengths[0] - lengths[1]).abs() + margin {
            return Err(ControlError::InvalidParameter {
                name: "nearest distance of the line from the base",
                value: near,
                reason: "the line comes closer to the base than |l1 - l2| (plus a margin of 1e-3 of l1 + l2)",
            });
        }
        Ok(Self {
            lengths,
            start,
            end,
            profile,
            elbow,
        })
    }

    /// The line for a two-link `chain`'s link lengths.
    ///
    /// # Errors
    /// [`ControlError::DimensionMismatch`] unless the chain has two links, and those of
    /// [`TipLine::new`].
    pub fn for_chain(
        chain: &Chain,
        start: [f64; 2],
        end: [f64; 2],
        duration: f64,
        elbow: Elbow,
    ) -> Result<Self, ControlError> {
        if chain.len() != 2 {
            return Err(ControlError::DimensionMismatch {
                what: "chain links",
                expected: 2,
                got: chain.len(),
            });
        }
        let l = chain.links();
        Self::new([l[0].length(), l[1].length()], start, end, duration, elbow)
    }
}

impl<T: Scalar> JointTrajectory<T> for TipLine {
    fn joints(&self) -> usize {
        2
    }

    /// # Panics
    /// If `r` does not have two entries.
    #[track_caller]
    fn sample_joints(&self, t: T, r: &mut JointReference<T>) {
        let s = self.profile.sample(t);
        let (l1, l2): (T, T) = (cast(self.lengths[0]), cast(self.lengths[1]));
        let d: [T; 2] = [
            cast(self.end[0] - self.start[0]),
            cast(self.end[1] - self.start[1]),
        ];
        let p = [
            cast::<T>(self.start[0]) + s.y * d[0],
            cast::<T>(self.start[1]) + s.y * d[1],
        ];
        let (pd, pdd) = (
            [s.y_dot * d[0], s.y_dot * d[1]],
            [s.y_ddot * d[0], s.y_ddot * d[1]],
        );
        let two: T = cast(2.0);
        let c2 = (p[0] * p[0] + p[1] * p[1] - l1 * l1 - l2 * l2) / (two * l1 * l2);
        let mut th2 = c2.acos();
        if self.elbow == Elbow::Right {
            th2 = -th2;
        }
        // The direction of p, continuous along the line: the start's, plus the signed angle
        // from the start to p (in (−π, π), the segment not passing through the base).
        let p0: [T; 2] = [cast(self.start[0]), cast(self.start[1])];
        let phi =
            p0[1].atan2(p0[0]) + (p0[0] * p[1] - p0[1] * p[0]).atan2(p0[0] * p[0] + p0[1] * p[1]);
        let th1 = phi - (l2 * th2.sin()).atan2(l1 + l2 * th2.cos());
        let (s1, c1) = th1.sin_cos();
        let (s12, c12) = (th1 + th2).sin_cos();
        // J = [[−l₁s₁ − l₂s₁₂, −l₂s₁₂], [l₁c₁ + l₂c₁₂, l₂c₁₂]], det J = l₁l₂ sin θ₂.
        let j = [
            [-l1 * s1 - l2 * s12, -l2 * s12],
            [l1 * c1 + l2 * c12, l2 * c12],
        ];
        let det = l1 * l2 * th2.sin();
        let solve = |b: [T; 2]| {
            [
                (j[1][1] * b[0] - j[0][1] * b[1]) / det,
                (j[0][0] * b[1] - j[1][0] * b[0]) / det,
            ]
        };
        let thd = solve(pd);
        let w1 = thd[0];
        let w12 = thd[0] + thd[1];
        // J̇θ̇ = −(l₁ w₁² (c₁, s₁) + l₂ w₁₂² (c₁₂, s₁₂)).
        let jdot_thd = [
            -(l1 * c1 * w1 * w1 + l2 * c12 * w12 * w12),
            -(l1 * s1 * w1 * w1 + l2 * s12 * w12 * w12),
        ];
        let thdd = solve([pdd[0] - jdot_thd[0], pdd[1] - jdot_thd[1]]);
        r.theta[0] = th1;
        r.theta[1] = th2;
        r.theta_dot.copy_from_slice(&thd);
        r.theta_ddot.copy_from_slice(&thdd);
    }

    fn duration(&self) -> Option<f64> {
        Trajectory::<f64>::duration(&self.profile)
    }
}
