//! The integrators between two samples: the held-torque plant, the allocation-free RK4 stepper
//! (generic over the scalar) and ode_solvers' Dopri5 and Dop853 (f64).

use crate::engine::Stats;
use flexarm_dynamics::{cast, to_f64, Plant, Scalar};
use nalgebra::DVector;
use ode_solvers::{Dop853, Dopri5, OutputType, System};
use std::cell::{Cell, RefCell};

/// The plant with the torque held at `u` (the zero-order hold), counting its evaluations.
#[derive(Clone, Copy)]
pub(crate) struct Held<'a, T: Scalar> {
    pub(crate) plant: &'a dyn Plant<T>,
    pub(crate) u: T,
    pub(crate) evals: &'a Cell<u64>,
    pub(crate) log: Option<&'a RefCell<Vec<(f64, f64)>>>,
    /// Buffers for the f64 ↔ T conversion of the adaptive solvers.
    pub(crate) buffers: &'a RefCell<(Vec<T>, Vec<T>)>,
    /// T_s (s).
    pub(crate) period: f64,
}

impl<T: Scalar> Held<'_, T> {
    fn eval(&self, t: f64, x: &[T], dx: &mut [T]) {
        self.evals.set(self.evals.get() + 1);
        if let Some(log) = self.log {
            log.borrow_mut().push((t, to_f64(self.u)));
        }
        self.plant.rhs(cast(t), x, self.u, dx);
    }
}

/// ode_solvers works on f64 vectors: the state is copied into T buffers (an exact copy when T
/// is f64, the only scalar the adaptive solvers are allowed with).
impl<T: Scalar> System<f64, DVector<f64>> for Held<'_, T> {
    fn system(&self, t: f64, y: &DVector<f64>, dy: &mut DVector<f64>) {
        let mut b = self.buffers.borrow_mut();
        let (x, dx) = &mut *b;
        for (xi, yi) in x.iter_mut().zip(y.iter()) {
            *xi = cast(*yi);
        }
        self.eval(t, x, dx);
        for (o, d) in dy.iter_mut().zip(dx.iter()) {
            *o = to_f64(*d);
        }
    }
}

/// Preallocated buffers of the RK4 stepper, and the compensation of its summation.
pub(crate) struct Rk4Work<T> {
    pub(crate) k: [Vec<T>; 4],
    pub(crate) tmp: Vec<T>,
    /// Kahan compensation of x += Δx, carried over the whole run: in f32 the increments of a
    /// slowly moving angle near π/2 fall below half an ulp and would be lost (the state
    /// stagnates); the compensated sum keeps them.
    pub(crate) carry: Vec<T>,
}

/// `steps` classical RK4 steps of size h on the held-torque plant, in place, no allocation.
pub(crate) fn rk4_steps<T: Scalar>(
    sys: &Held<'_, T>,
    x: &mut [T],
    t0: f64,
    h: f64,
    steps: usize,
    w: &mut Rk4Work<T>,
) {
    let n = x.len();
    let (half, sixth, two): (T, T, T) = (cast(0.5 * h), cast(h / 6.0), cast(2.0));
    let hh: T = cast(h);
    for s in 0..steps {
        let t = t0 + s as f64 * h;
        let [k1, k2, k3, k4] = &mut w.k;
        sys.eval(t, x, k1);
        for i in 0..n {
            w.tmp[i] = x[i] + half * k1[i];
        }
        sys.eval(t + 0.5 * h, &w.tmp, k2);
        for i in 0..n {
            w.tmp[i] = x[i] + half * k2[i];
        }
        sys.eval(t + 0.5 * h, &w.tmp, k3);
        for i in 0..n {
            w.tmp[i] = x[i] + hh * k3[i];
        }
        sys.eval(t + h, &w.tmp, k4);
        for i in 0..n {
            // Kahan summation: x += Δx with the rounding error of the last update fed back.
            let dx = sixth * (k1[i] + two * k2[i] + two * k3[i] + k4[i]) - w.carry[i];
            let sum = x[i] + dx;
            w.carry[i] = (sum - x[i]) - dx;
            x[i] = sum;
        }
    }
}

pub(crate) enum Stepper<T> {
    Rk4 { substeps: usize, work: Rk4Work<T> },
    Dopri5 { rtol: f64, atol: f64 },
    Dop853 { rtol: f64, atol: f64 },
}

/// Integrates the held plant over [a, b], a whole sample period of length `whole` = Some(T_s)
/// or a part of one (split at a breakpoint).
///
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
/// x_end; every other parameter stays `new`'s default.
pub(crate) fn advance<T: Scalar>(
    stepper: &mut Stepper<T>,
    held: Held<'_, T>,
    x: &mut [T],
    (a, b): (f64, f64),
    whole: Option<f64>,
    stats: &mut Stats,
) -> Result<(), String> {
    let to_vec = |x: &[T]| DVector::from_iterator(x.len(), x.iter().map(|v| to_f64(*v)));
    let back = |x: &mut [T], y: &DVector<f64>| {
        for (xi, yi) in x.iter_mut().zip(y.iter()) {
            *xi = cast(*yi);
        }
    };
    match stepper {
        Stepper::Rk4 { substeps, work } => {
            // `substeps` steps of T_s/substeps over a whole period; over a part of one, equal
            // steps of about that size.
            let (steps, h) = match whole {
                Some(ts) => (*substeps, ts / *substeps as f64),
                None => {
                    let n = (*substeps as f64 * (b - a) / held.period).ceil().max(1.0);
                    (n as usize, (b - a) / n)
                }
            };
            rk4_steps(&held, x, a, h, steps, work);
            stats.solver_steps += steps as u64;
            Ok(())
        }
        Stepper::Dopri5 { rtol, atol } => {
            let mut s = Dopri5::new(held, a, b, whole.unwrap_or(b - a), to_vec(x), *rtol, *atol);
            // Sparse, not Dense: see END_STATE above.
            s.set_output(OutputType::Sparse);
            let st = s.integrate().map_err(|e| e.to_string())?;
            stats.solver_steps += st.accepted_steps as u64;
            stats.rejected_steps += st.rejected_steps as u64;
            if let Some(y) = s.y_out().last() {
                back(x, y);
            }
            Ok(())
        }
        Stepper::Dop853 { rtol, atol } => {
            let mut s = Dop853::new(held, a, b, whole.unwrap_or(b - a), to_vec(x), *rtol, *atol);
            // Sparse, not Dense: see END_STATE above (and Sparse skips the 3 extra RHS
            // evaluations per step of Dop853's dense output, which nothing here uses).
            s.set_output(OutputType::Sparse);
            let st = s.integrate().map_err(|e| e.to_string())?;
            stats.solver_steps += st.accepted_steps as u64;
            stats.rejected_steps += st.rejected_steps as u64;
            if let Some(y) = s.y_out().last() {
                back(x, y);
            }
            Ok(())
        }
    }
}
