//! ode_solvers' Dormand–Prince 8(5,3) ([`Solver::Dop853`]) as an [`Integrator`].

use super::{Held, Integrator, Segment, Stats};
use crate::{SimError, Solver};
use flexarm_dynamics::{Scalar, cast, to_f64};
use nalgebra::DVector;
use ode_solvers::{OutputType, System};
use std::cell::RefCell;

/// ode_solvers' adaptive Dormand–Prince 8(5,3) ([`Solver::Dop853`]), one solver object per
/// segment (its API integrates one interval per object), on f64 vectors: the state is copied
/// into T buffers for the plant (an exact copy when T is f64, the only scalar the simulator
/// runs it with).
///
/// ```
/// use flexarm_sim::Dop853;
/// let dop853 = Dop853::<f64>::new(1e-9, 1e-12)?;
/// # let _ = dop853;
/// # Ok::<(), flexarm_sim::SimError>(())
/// ```
#[derive(Debug, Clone)]
pub struct Dop853<T> {
    rtol: f64,
    atol: f64,
    /// Buffers for the f64 ↔ T conversion.
    buffers: RefCell<(Vec<T>, Vec<T>)>,
}

impl<T: Scalar> Dop853<T> {
    /// Dop853 at relative tolerance `rtol` and absolute tolerance `atol`.
    ///
    /// # Errors
    /// [`SimError::InvalidSetting`] if rtol is outside [1e-14, 1] or atol is not finite and
    /// positive.
    pub fn new(rtol: f64, atol: f64) -> Result<Self, SimError> {
        Solver::Dop853 { rtol, atol }.validate()?;
        Ok(Self {
            rtol,
            atol,
            buffers: RefCell::new((Vec::new(), Vec::new())),
        })
    }
}

/// The held plant as ode_solvers' system, through the conversion buffers.
struct System64<'h, 'a, T: Scalar> {
    held: &'h Held<'a, T>,
    buffers: &'h RefCell<(Vec<T>, Vec<T>)>,
}

impl<T: Scalar> System<f64, DVector<f64>> for System64<'_, '_, T> {
    fn system(&self, t: f64, y: &DVector<f64>, dy: &mut DVector<f64>) {
        let mut b = self.buffers.borrow_mut();
        let (x, dx) = &mut *b;
        for (xi, yi) in x.iter_mut().zip(y.iter()) {
            *xi = cast(*yi);
        }
        self.held.rhs(t, x, dx);
        for (o, d) in dy.iter_mut().zip(dx.iter()) {
            *o = to_f64(*d);
        }
    }
}

/// END_STATE — why the adaptive solvers run with `OutputType::Sparse`. The state at b is the
/// last entry of `y_out()`. With ode_solvers 0.6.2's default Dense output and the output
/// increment dx = b − a (one output point, at b), that entry is *not* y(b) as soon as a period
/// takes more than one accepted step (Dopri5) or more than two (Dop853): after every accepted
/// step `solution_output` checks `|xd − x_end| < 1e-9` ("ensure the last point is added"), and
/// with dx = b − a the next output abscissa xd equals x_end right after the first output has
/// been written. So it pushes (x_end, dense polynomial of the *current* step evaluated at
/// θ = (x_end − x_old)/h), an extrapolation far outside the step [x_old, x_old + h], and then
/// moves xd past x_end, so the true end of the last step is never written. Dopri5 does this
/// after step 1 (step 1 of length h writes x = a, then the end point at θ = (b − a)/h);
/// Dop853, whose first call writes the initial point in its own branch (with the state already
/// advanced by step 1), after step 2. The quartic (Dopri5) / degree-7 (Dop853) interpolant
/// extrapolated by θ ≫ 1 is accurate for the slow modes but amplifies the fast ones, so the
/// per-period map becomes unstable on the highest modes. On y' = iωy with T_s = 1 ms, the
/// Dopri5 step map has |R| = 1.0000 for every step taken here, but the extrapolated end value
/// has modulus 4.3 (first step h = 2.5e-4 s), 5.6 (1e-4 s), 7.2 (1e-5 s) at ω_10 = 3975 rad/s,
/// and 0.74 / 1.43 / 2.06 at ω_9 = 3168 rad/s (below 1 for h ≳ 1.8e-4 s: m = 9 survived as
/// its first step is 3.1e-4 s on average, shorter than 1.8e-4 s in 2 of 4000 periods); a single 1 ms step is no way out either (|R| = 3.5 at ω_10, rejected). Measured on the paper's PD scenario
/// with Dopri5 at rtol 1e-9 (end state from Dense vs Sparse output over the same steps):
/// m = 2 takes 1 step in 3993 of 4000 periods, where both agree to 9e-16 (2e-13 in the 2-step
/// periods); m = 9 takes 2…6 steps in every period, they differ by up to 5e-8 and the run
/// stays stable; m = 10 takes 4…5 steps per period from the start (first step 1e-4…2.6e-4 s,
/// θ ≈ 4…10), the difference grows about ×10 per period, 4e-9 at t = 2 ms to 2e5 at 19 ms
/// (δ_10-dot at 2 ms: −4.5e-9 Dense, −7.8e-10 true; then the step count climbs to 78 and
/// θ to ~90 as the corrupted state grows), and the run stops as diverged at 19 ms. Dop853 and
/// rtol 1e-12 fail the same way; RK4 (no output interpolation) is fine. The step sizes,
/// `hinit`, the error norm and the stiffness test are not at fault: with the true end state
/// the same solvers run m = 10 to 4 s (0.058336 deg, as RK4). Sparse output pushes (x, y)
/// after every accepted step, so its last entry is the end of the last step, which lands on
/// x_end; every other parameter stays `new`'s default. (Dopri5 now runs on our own
/// [`crate::Dopri5`], which has no output interpolation: its end state is the end of its last
/// step.)
impl<T: Scalar> Integrator<T> for Dop853<T> {
    fn advance(
        &mut self,
        held: &Held<'_, T>,
        x: &mut [T],
        segment: Segment,
        stats: &mut Stats,
    ) -> Result<(), String> {
        let n = x.len();
        {
            let mut b = self.buffers.borrow_mut();
            if b.0.len() != n {
                *b = (vec![T::zero(); n], vec![T::zero(); n]);
            }
        }
        let (a, b) = (segment.start, segment.end);
        let y0 = DVector::from_iterator(n, x.iter().map(|v| to_f64(*v)));
        let system = System64 {
            held,
            buffers: &self.buffers,
        };
        let mut s = ode_solvers::Dop853::new(
            system,
            a,
            b,
            segment.length(held.period()),
            y0,
            self.rtol,
            self.atol,
        );
        // Sparse, not Dense: see END_STATE above (and Sparse skips the 3 extra RHS
        // evaluations per step of Dop853's dense output, which nothing here uses).
        s.set_output(OutputType::Sparse);
        let st = s.integrate().map_err(super::solver_message)?;
        stats.solver_steps += st.accepted_steps as u64;
        stats.rejected_steps += st.rejected_steps as u64;
        if let Some(y) = s.y_out().last() {
            for (xi, yi) in x.iter_mut().zip(y.iter()) {
                *xi = cast(*yi);
            }
        }
        Ok(())
    }

    fn solver(&self) -> Option<Solver> {
        Some(Solver::Dop853 {
            rtol: self.rtol,
            atol: self.atol,
        })
    }
}
