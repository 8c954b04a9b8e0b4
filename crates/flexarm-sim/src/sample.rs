//! One sample instant of a run ([`Sample`], with its arm quantities [`ArmSample`]): what the
//! observers see and what a [`crate::Record`] keeps. A leaf module: the simulator, the
//! observers and the record depend on it, it depends on none of them.

use flexarm_control::Reference;

/// The arm-specific quantities of one sample (plants with [`flexarm_dynamics::ArmKinematics`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmSample<T> {
    /// x-component of the end point, L cos θ − w(L) sin θ (length; the README's `trajectory.csv` columns).
    pub tip_x: T,
    /// Its reference L cos θ_d with θ_d = y_d (length).
    pub tip_x_ref: T,
    /// The tip deflection w(L) = Φ_eᵀδ (length, in the rotating frame).
    pub tip_deflection: T,
}

/// Everything known at one sample instant t_k: what observers see and what a [`crate::Record`] keeps.
/// Users running their own loop fill one in and [`crate::Record::push`] it.
#[derive(Debug, Clone, Copy)]
pub struct Sample<'a, T> {
    /// Sample index k.
    pub k: usize,
    /// t_k (s).
    pub t: f64,
    /// The plant state x(t_k) (all of it: for an arm (θ, δ, θ̇, δ̇, further states)).
    pub state: &'a [T],
    /// What the controller was given (after the sensors).
    pub measurement: &'a [T],
    /// The state estimate x̂_k the controller used ([`flexarm_control::Controller::estimate`]),
    /// for a law run from an estimator.
    pub estimate: Option<&'a [T]>,
    /// The reference (y_d, ẏ_d, ÿ_d) at t_k.
    pub reference: Reference<T>,
    /// The recorded output: y(η) = θ + w(η)/η for an arm (rad), x₀ for other plants.
    pub output: T,
    /// The torque u_k the controller commanded, held over [t_k, t_{k+1}).
    pub torque: T,
    /// The torque the plant received at t_k ([`flexarm_dynamics::Plant::applied_torque`]).
    pub torque_applied: T,
    /// Tip quantities for an arm plant.
    pub arm: Option<ArmSample<T>>,
}
