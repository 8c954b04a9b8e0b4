//! A progress bar for long runs, as a simulation observer.

use flexarm::sim::{Flow, Observer, Sample};

/// Shows the simulated time against the final time on an [`indicatif`] bar, updated every
/// `every` samples; hidden (no output at all) when `visible` is false, e.g. when stderr is not
/// a terminal.
pub struct ProgressObserver {
    bar: indicatif::ProgressBar,
    every: usize,
}

impl ProgressObserver {
    /// A bar for a run of `samples` sample instants; drawn only if `visible`.
    pub fn new(samples: usize, visible: bool) -> Self {
        let bar = if visible {
            indicatif::ProgressBar::new(samples as u64)
        } else {
            indicatif::ProgressBar::hidden()
        };
        Self {
            bar,
            every: (samples / 200).max(1),
        }
    }
    /// Removes the bar from the terminal.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

impl Observer<f64> for ProgressObserver {
    fn observe(&mut self, sample: &Sample<'_, f64>) -> Flow {
        if sample.k % self.every == 0 {
            self.bar.set_position(sample.k as u64);
        }
        Flow::Continue
    }
}
