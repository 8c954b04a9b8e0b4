//! Observers: anything that wants to watch a running simulation sample by sample, and may stop
//! it early.

use crate::sample::Sample;
use flexarm_dynamics::Scalar;

/// What an observer tells the simulator after seeing a sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Flow {
    /// Go on.
    Continue,
    /// Stop after this sample. The run ends normally (not as an error) with everything recorded
    /// so far; [`crate::Simulation::termination`] is
    /// [`crate::Termination::StoppedByObserver`] with the time.
    Stop,
}

/// Watches a run: called once per sample instant t_k, after the controller has computed u_k and
/// before the plant is integrated over [t_k, t_{k+1}). One required method; any
/// `FnMut(&Sample<T>) -> Flow` closure is an observer, and so is a [`crate::Record`].
///
/// ```
/// use flexarm_sim::{Flow, Observer, Sample};
/// // Stop as soon as the joint passes 45°.
/// let mut past_45 = |s: &Sample<'_, f64>| {
///     if s.state[0] > std::f64::consts::FRAC_PI_4 { Flow::Stop } else { Flow::Continue }
/// };
/// # let _ = &mut past_45 as &mut dyn Observer<f64>;
/// ```
pub trait Observer<T: Scalar> {
    /// Sees one sample; returns whether to go on.
    fn observe(&mut self, sample: &Sample<'_, T>) -> Flow;
}

impl<T: Scalar, F: FnMut(&Sample<'_, T>) -> Flow> Observer<T> for F {
    fn observe(&mut self, sample: &Sample<'_, T>) -> Flow {
        self(sample)
    }
}
