//! The classical fourth-order Runge–Kutta integrator with fixed substeps, allocation-free after
//! its first hold interval, in any scalar.

use super::{Held, Integrator, Segment, Stats};
use crate::{SimError, Solver};
use flexarm_dynamics::{Scalar, cast};

/// Classical RK4 with `substeps` equal steps of T_s/substeps per hold interval ([`Solver::Rk4`]);
/// a piece of an interval (split at a plant breakpoint) takes equal steps of about that size.
/// Runs in any scalar; the update x += Δx is compensated (Kahan) over the whole run, so that in
/// f32 the increments of a slowly moving angle are not lost below half an ulp.
///
/// ```
/// use flexarm_sim::Rk4;
/// let rk4 = Rk4::<f64>::new(2)?;
/// # let _ = rk4;
/// # Ok::<(), flexarm_sim::SimError>(())
/// ```
#[derive(Debug, Clone)]
pub struct Rk4<T> {
    substeps: usize,
    k: [Vec<T>; 4],
    tmp: Vec<T>,
    /// Kahan compensation of x += Δx, carried over the whole run.
    carry: Vec<T>,
}

impl<T: Scalar> Rk4<T> {
    /// RK4 with `substeps` steps per hold interval.
    ///
    /// # Errors
    /// [`SimError::InvalidSetting`] if `substeps` is 0.
    pub fn new(substeps: usize) -> Result<Self, SimError> {
        Solver::Rk4 { substeps }.validate()?;
        Ok(Self {
            substeps,
            k: Default::default(),
            tmp: Vec::new(),
            carry: Vec::new(),
        })
    }

    /// The buffers for an n-dimensional state (allocated on the first interval of a run).
    fn size(&mut self, n: usize) {
        if self.tmp.len() != n {
            self.k = std::array::from_fn(|_| vec![T::zero(); n]);
            self.tmp = vec![T::zero(); n];
            self.carry = vec![T::zero(); n];
        }
    }

    /// `steps` classical RK4 steps of size h from (t0, x), in place.
    fn steps(&mut self, held: &Held<'_, T>, x: &mut [T], t0: f64, h: f64, steps: usize) {
        let n = x.len();
        let (half, sixth, two): (T, T, T) = (cast(0.5 * h), cast(h / 6.0), cast(2.0));
        let hh: T = cast(h);
        for s in 0..steps {
            let t = t0 + s as f64 * h;
            let [k1, k2, k3, k4] = &mut self.k;
            held.rhs(t, x, k1);
            for i in 0..n {
                self.tmp[i] = x[i] + half * k1[i];
            }
            held.rhs(t + 0.5 * h, &self.tmp, k2);
            for i in 0..n {
                self.tmp[i] = x[i] + half * k2[i];
            }
            held.rhs(t + 0.5 * h, &self.tmp, k3);
            for i in 0..n {
                self.tmp[i] = x[i] + hh * k3[i];
            }
            held.rhs(t + h, &self.tmp, k4);
            for i in 0..n {
                // Kahan summation: x += Δx with the rounding error of the last update fed back.
                let dx = sixth * (k1[i] + two * k2[i] + two * k3[i] + k4[i]) - self.carry[i];
                let sum = x[i] + dx;
                self.carry[i] = (sum - x[i]) - dx;
                x[i] = sum;
            }
        }
    }
}

impl<T: Scalar> Integrator<T> for Rk4<T> {
    fn advance(
        &mut self,
        held: &Held<'_, T>,
        x: &mut [T],
        segment: Segment,
        stats: &mut Stats,
    ) -> Result<(), String> {
        self.size(x.len());
        // `substeps` steps of T_s/substeps over a whole interval; over a part of one, equal
        // steps of about that size.
        let (steps, h) = if segment.whole {
            (self.substeps, held.period() / self.substeps as f64)
        } else {
            let (a, b) = (segment.start, segment.end);
            let n = (self.substeps as f64 * (b - a) / held.period())
                .ceil()
                .max(1.0);
            (n as usize, (b - a) / n)
        };
        self.steps(held, x, segment.start, h, steps);
        stats.solver_steps += steps as u64;
        Ok(())
    }

    fn reset(&mut self) {
        self.carry.iter_mut().for_each(|c| *c = T::zero());
    }

    fn solver(&self) -> Option<Solver> {
        Some(Solver::Rk4 {
            substeps: self.substeps,
        })
    }
}
