//! Our Dormand–Prince 5(4) integrator, kept across the hold intervals, in any scalar.

use super::{Held, Integrator, Segment, Stats};
use crate::{SimError, Solver};
use flexarm_dynamics::{Scalar, cast, to_f64};

/// The Dormand–Prince 5(4) coefficients of ode_solvers 0.6.2's `Dopri5` (copied from its
/// `butcher_tableau::dopri54`, which is private to the crate): the stage matrix (row s gives
/// stage s + 2; the last row is the 5th-order solution, FSAL), the nodes and the error weights
/// (5th- minus 4th-order weights).
const DP_A: [[f64; 6]; 6] = [
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
const DP_C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
const DP_E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];

/// The PI step-size controller of ode_solvers' `Dopri5::new`: α = 0.2 − 0.04·0.75, β = 0.04,
/// safety factor 0.9, step ratio between 1/5 (facc1 = 1/fac_min, fac_min = 0.2) and 10
/// (facc2 = 1/fac_max, fac_max = 10).
const PI_ALPHA: f64 = 0.2 - 0.04 * 0.75;
const PI_BETA: f64 = 0.04;
const PI_SAFETY: f64 = 0.9;
const PI_FACC1: f64 = 1.0 / 0.2;
const PI_FACC2: f64 = 1.0 / 10.0;
/// ode_solvers' limits: at most this many step attempts in one call (one period here), and
/// its stiffness test every this many accepted steps of a call, with its threshold on h·λ,
/// the number of consecutive stiff tests that fail and of non-stiff ones that reset the count.
const MAX_STEPS: u32 = 100_000;
const STIFF_EVERY: u32 = 1000;
const STIFF_THRESHOLD: f64 = 3.25;
const STIFF_MAX: u32 = 15;
const NON_STIFF_RESET: u32 = 6;
/// How far the steps that cover the rest of a hold interval may exceed the controller's
/// proposal ([`landing_step`]): 1.1, just below 1 / [`PI_SAFETY`]. The proposal aims, by the
/// h⁵ law of the error estimate, at an error of about 0.9⁵ ≈ 0.6 (the safety factor keeps
/// rejections rare), so a step up to 1/0.9 times as long is predicted to pass (error ≤ 1).
/// After a rejected step ode_solvers' (and Hairer's DOPRI5's) 1 %: a rejection shrinks the
/// step by at least the safety factor, and a stretch of 1/0.9 could undo that and retry the
/// same step forever.
const LANDING_STRETCH: f64 = 1.1;
const LANDING_STRETCH_AFTER_REJECTION: f64 = 1.01;
// Even the normal stretch could not undo a rejection's shrink (barely).
const _: () = assert!(LANDING_STRETCH * PI_SAFETY < 1.0);

/// Our own Dormand–Prince 5(4) integrator ([`Solver::Dopri5`]), kept across the hold intervals.
///
/// Why not ode_solvers' `Dopri5`: its API integrates one interval per solver object, so the
/// simulator had to build a new solver every sample period (1 ms): every period paid `hinit`
/// (2 RHS evaluations plus the start-up of the step size from scratch), the allocation of its
/// stage vectors and its output vectors. On the paper's 4 s run (m = 2, rtol 1e-9,
/// atol 1e-12) that was 6.4 ms of which the 37 980 RHS evaluations took ~1.5 ms: about 3/4
/// of the run time was that overhead. This stepper is the same method — the same tableau, the
/// same error norm sqrt(mean((errᵢ / (atol + rtol·max(|y0ᵢ|, |y1ᵢ|)))²)), the same PI
/// controller and rejection logic, the same `hinit` and the same failure limits — but it
/// lands on each interval's end by its own rule (below) and keeps its step size, the
/// controller's memory and its workspace from one period to the next. The held torque u
/// jumps at every sample, so the FSAL stage k1 = f(t_k, x_k) is recomputed at the start of
/// every call (the last stage of the previous period used the old u); `hinit` runs only at
/// the very first call. Generic over the scalar like the RK4 path (the stages in T, the error
/// norm and the step-size logic on the f64 values), and allocation-free per period: the 7
/// stage vectors and the temporaries are allocated once.
///
/// How the steps meet the interval's end, where ode_solvers' code (which has a single end)
/// has no rule to copy (it stretches a step by up to 1 % to land on its end). A step never
/// crosses the end: the n = ⌈rest / (1.1·proposal)⌉ steps that cover the rest of the interval
/// are taken equal (`landing_step`; 1.01 instead of 1.1 right after a rejection), and an
/// accepted step so shortened is judged by the controller as the step it proposed
/// (`Dopri5::control`).
/// The next period starts with the proposal the controller made after the first accepted step
/// of this one: every period begins just after a jump of the held input, where the local error
/// is larger than in the rest of the period (for a mode much faster than the input changes,
/// its acceleration about its quasi-static deflection is the held input's ripple, largest at
/// the ends of the period), so the proposal made at the period's start is the one that fits
/// the next start.
///
/// What the rules did (RHS evaluations at rtol 1e-9, atol 1e-12). An earlier version cut the
/// last step of each period to land on its end and started the next period with the proposal
/// that step was cut from: on the paper's 4 s joint-inversion run 44 039 evaluations (6673
/// steps for 4000 periods, none rejected; the carried proposal settled just below T_s, so
/// each period took a ~0.97 ms step and a short remainder). The start rule: the paper's
/// one-link runs 323 818 → 329 008 in all (joint inversion 44 039 → 44 693), the two-link
/// benchmark under joint inversion 94 877 → 88 427 for the 2 s move (2 445 → 34 rejected
/// steps: the earlier proposal failed at the start of nearly every period) and 65 405 →
/// 51 137 for the first 4 s of the 8 s move. Equal steps with the shortened ones judged as
/// the proposal (before, the last step of a period was cut short and its small error entered
/// the controller's memory): joint inversion 44 693 → 39 107, PD 40 871 → 35 903, the
/// two-link 2 s move 88 427 → 82 091, the 8 s move's first 4 s 51 137 → 50 393. Up to 1.1
/// times the proposal instead of 1.01 (the proposal is 0.9 times the step predicted to meet
/// the tolerance exactly): joint inversion 39 107 → 31 349 (the proposal had settled at
/// 0.92–0.99 T_s, so most periods took two steps where one passes; still none rejected), PD
/// 35 903 → 28 457, the 2 s move 82 091 → 77 399 (63 → 114 rejected steps), the 8 s move
/// 50 393 → 49 199; 1/0.9 itself and 1.15 saved a few per cent more evaluations but tripled
/// the rejections on some runs, 1.2 quintupled them. Two more
/// deviations from ode_solvers are deliberate: the controller's memory (fac_old, the
/// rejection flag) is carried over instead of reset at every period, and every rejected step
/// is counted (ode_solvers does not count those before the first accepted step of a call).
///
/// ```
/// use flexarm_sim::Dopri5;
/// let dopri5 = Dopri5::<f64>::new(1e-9, 1e-12)?;
/// # let _ = dopri5;
/// # Ok::<(), flexarm_sim::SimError>(())
/// ```
#[derive(Debug, Clone)]
pub struct Dopri5<T> {
    rtol: f64,
    atol: f64,
    /// The stages k1 … k7 (k7 = f at the 5th-order solution: the next step's k1 within a
    /// period, FSAL).
    k: [Vec<T>; 7],
    /// The argument of the current stage; after the last stage, the 5th-order solution.
    y1: Vec<T>,
    /// The argument of stage 6, for the stiffness test.
    y_stiff: Vec<T>,
    /// The error estimate's components Σ_j e_j k_j (f64).
    err: Vec<f64>,
    /// `DP_A` in T.
    a: [[T; 6]; 6],
    /// The step size proposed for the next step; 0 before the first call (→ `hinit`).
    h: f64,
    /// The PI controller's memory: the error of the last accepted step (≥ 1e-4).
    fac_old: f64,
    /// fac_old^(−β), set with it ([`Dopri5::set_fac_old`]).
    fac_old_pow: f64,
    /// Whether the last step was rejected (the next accepted one may not grow the step).
    reject: bool,
    /// Whether k1 holds f at the start of the coming segment ([`Integrator::restart`] ran).
    restarted: bool,
}

impl<T: Scalar> Dopri5<T> {
    /// Dormand–Prince 5(4) at relative tolerance `rtol` and absolute tolerance `atol`.
    ///
    /// # Errors
    /// [`SimError::InvalidSetting`] if rtol is outside [1e-14, 1] or atol is not finite and
    /// positive.
    pub fn new(rtol: f64, atol: f64) -> Result<Self, SimError> {
        Solver::Dopri5 { rtol, atol }.validate()?;
        Ok(Self {
            rtol,
            atol,
            k: Default::default(),
            y1: Vec::new(),
            y_stiff: Vec::new(),
            err: Vec::new(),
            a: DP_A.map(|row| row.map(cast)),
            h: 0.0,
            fac_old: 1e-4,
            fac_old_pow: 1e-4_f64.powf(-PI_BETA),
            reject: false,
            restarted: false,
        })
    }

    /// The workspace for an n-dimensional state (allocated on the first segment of a run).
    fn size(&mut self, n: usize) {
        if self.y1.len() != n {
            self.k = std::array::from_fn(|_| vec![T::zero(); n]);
            self.y1 = vec![T::zero(); n];
            self.y_stiff = vec![T::zero(); n];
            self.err = vec![0.0; n];
        }
    }

    /// The PI controller's memory of the last accepted error, with its power fac_old^(−β).
    fn set_fac_old(&mut self, fac_old: f64) {
        self.fac_old = fac_old;
        self.fac_old_pow = fac_old.powf(-PI_BETA);
    }

    /// The error scale atol + rtol·|y| of a component of magnitude |y|.
    fn scale(&self, y: f64) -> f64 {
        self.atol + y.abs() * self.rtol
    }

    /// ode_solvers' `Dopri5::hinit` (Hairer's initial step): the initial step size at (t, x),
    /// bounded by h_max. Leaves f(t, x) in k1.
    fn hinit(&mut self, sys: &Held<'_, T>, t: f64, x: &[T], h_max: f64) -> f64 {
        sys.rhs(t, x, &mut self.k[0]);
        let (mut d0, mut d1) = (0.0, 0.0);
        for (xi, fi) in x.iter().zip(&self.k[0]) {
            let y = to_f64(*xi);
            let sc = self.scale(y);
            d0 += (y / sc) * (y / sc);
            let f = to_f64(*fi);
            d1 += (f / sc) * (f / sc);
        }
        let mut h0 = if d0 < 1e-10 || d1 < 1e-10 {
            1e-6
        } else {
            0.01 * (d0 / d1).sqrt()
        };
        h0 = h0.min(h_max);
        let hh: T = cast(h0);
        for ((y1, xi), fi) in self.y1.iter_mut().zip(x).zip(&self.k[0]) {
            *y1 = *xi + *fi * hh;
        }
        sys.rhs(t + h0, &self.y1, &mut self.k[1]);
        let mut d2 = 0.0;
        for ((xi, f0), f1) in x.iter().zip(&self.k[0]).zip(&self.k[1]) {
            let sc = self.scale(to_f64(*xi));
            let df = (to_f64(*f1) - to_f64(*f0)) / sc;
            d2 += df * df;
        }
        d2 = d2.sqrt() / h0;
        let h1 = if d1.sqrt().max(d2.abs()) <= 1e-15 {
            1e-6_f64.max(h0.abs() * 1e-3)
        } else {
            (0.01 / d1.sqrt().max(d2)).powf(1.0 / 5.0)
        };
        (100.0 * h0.abs()).min(h1.min(h_max))
    }

    /// Stages 2 … 7 of a step of size h from (t, x), k1 given: leaves the 5th-order solution
    /// in y1 and f there in k7.
    fn stages(&mut self, sys: &Held<'_, T>, x: &[T], t: f64, h: f64) {
        let hh: T = cast(h);
        // A range, not an iterator over DP_C: the compiler unrolls it, so that each stage's
        // arm below is chosen at compile time (with `enumerate().skip(1)` it did not, and the
        // run executed about 40 % more instructions).
        #[allow(clippy::needless_range_loop)]
        for s in 1..7 {
            let (done, rest) = self.k.split_at_mut(s);
            let row = &self.a[s - 1];
            // y1 = x + h Σ_j a_sj k_j in one pass over the components, the stage count a
            // constant in each arm (so the sum unrolls and the pass vectorizes), each
            // component summed in the order j = 1, 2, …
            let y1 = &mut self.y1;
            match s {
                1 => stage_argument::<T, 1>(y1, x, done, row, hh),
                2 => stage_argument::<T, 2>(y1, x, done, row, hh),
                3 => stage_argument::<T, 3>(y1, x, done, row, hh),
                4 => stage_argument::<T, 4>(y1, x, done, row, hh),
                5 => stage_argument::<T, 5>(y1, x, done, row, hh),
                _ => stage_argument::<T, 6>(y1, x, done, row, hh),
            }
            sys.rhs(t + h * DP_C[s], &self.y1, &mut rest[0]);
            if s == 5 {
                self.y_stiff.copy_from_slice(&self.y1);
            }
        }
    }

    /// The error norm of the step of size h from x to y1 (ode_solvers' formula, on the f64
    /// values).
    fn error_norm(&mut self, x: &[T], h: f64) -> f64 {
        let n = x.len();
        // Σ_j e_j k_j in one pass over the components, each summed from 0 in the order
        // j = 1, 2, … (the zero weight e_2 included, as before).
        let k: [&[T]; 7] = std::array::from_fn(|j| &self.k[j][..n]);
        for (i, e) in self.err[..n].iter_mut().enumerate() {
            let mut s = 0.0;
            for (&ej, kj) in DP_E.iter().zip(&k) {
                s += ej * to_f64(kj[i]);
            }
            *e = s;
        }
        let mut sum = 0.0;
        for (i, &e) in self.err.iter().enumerate() {
            let e = e * h;
            let sc = self.scale(to_f64(x[i]).abs().max(to_f64(self.y1[i]).abs()));
            sum += (e / sc) * (e / sc);
        }
        (sum / n as f64).sqrt()
    }

    /// ode_solvers' `Controller::accept`: whether the step of size h with error `err` is
    /// accepted, and the next step size; h was shortened from the controller's `proposal` to
    /// land on the interval's end ([`landing_step`]) when h < proposal.
    ///
    /// One deviation: an accepted step shortened to no less than half the proposal is judged
    /// as the proposal, with the error min(1, err·(proposal/h)⁵) the proposal would have had
    /// by the h⁵ law the controller's own proposals assume (the error estimate of a 5(4) pair
    /// is O(h⁵)), capped at 1 because the step was accepted: an extrapolation alone does not
    /// shrink the next proposal below what an error of 1 at the proposal asks for (uncapped,
    /// the two-link benchmark's 2 s move took 85 823 evaluations instead of 82 091). An
    /// accepted step shorter than half the proposal (a short piece between breakpoints)
    /// leaves the proposal and the controller's memory as they were. Without this the
    /// shortened steps' small errors enter the PI controller's memory (fac_old, whose power
    /// −β damps the next step's growth) and the next steps come out shorter than the error
    /// allows; keeping the memory of full steps only did less (42 893 evaluations on the
    /// paper's joint-inversion run against 39 107 this way, 44 693 before either).
    fn control(&mut self, err: f64, (h, proposal): (f64, f64), h_max: f64) -> (bool, f64) {
        let (err, h) = if err <= 1.0 && h < proposal {
            if 2.0 * h < proposal {
                self.reject = false;
                return (true, proposal);
            }
            ((err * (proposal / h).powi(5)).min(1.0), proposal)
        } else {
            (err, h)
        };
        let fac11 = err.powf(PI_ALPHA);
        // fac_old^(−β) is computed when fac_old changes (one `powf` per step fewer).
        let mut fac = fac11 * self.fac_old_pow;
        fac = PI_FACC2.max(PI_FACC1.min(fac / PI_SAFETY));
        let mut h_new = h / fac;
        if err <= 1.0 {
            self.set_fac_old(err.max(1e-4));
            if h_new.abs() > h_max {
                h_new = h_max;
            }
            if self.reject {
                h_new = h_new.abs().min(h.abs());
            }
            self.reject = false;
            (true, h_new)
        } else {
            h_new = h / PI_FACC1.min(fac11 / PI_SAFETY);
            self.reject = true;
            (false, h_new)
        }
    }

    /// ode_solvers' stiffness test h·|k7 − k6| / |y1 − y_stiff| (on the f64 values).
    fn h_lambda(&self, h: f64) -> f64 {
        let (mut num, mut den) = (0.0, 0.0);
        for i in 0..self.y1.len() {
            let dk = to_f64(self.k[6][i]) - to_f64(self.k[5][i]);
            let dy = to_f64(self.y1[i]) - to_f64(self.y_stiff[i]);
            num += dk * dk;
            den += dy * dy;
        }
        if den > 0.0 {
            h * (num / den).sqrt()
        } else {
            0.0
        }
    }

    /// Integrates the held plant from (a, x) to b in place, k1 = f(a, x) given. The step-count
    /// and step-size limits and the stiffness test are ode_solvers', per call (per segment),
    /// with its error messages.
    fn integrate(
        &mut self,
        sys: &Held<'_, T>,
        x: &mut [T],
        (a, b): (f64, f64),
        stats: &mut Stats,
    ) -> Result<(), String> {
        // ode_solvers' h_max is the length of its interval, here the period (the steps are
        // shortened to the end of a shorter interval anyway).
        let h_max = sys.period();
        let mut t = a;
        use ode_solvers::dop_shared::IntegrationError as E;
        let (mut attempts, mut accepted, mut stiff, mut non_stiff) = (0u32, 0u32, 0u32, 0u32);
        // The controller's proposal after the first accepted step of this interval: the step
        // size its error asks for at the interval's start, where the next interval starts too.
        let mut start_proposal = None;
        loop {
            if attempts > MAX_STEPS {
                return Err(super::solver_message(E::MaxNumStepReached {
                    x: t,
                    n_step: attempts,
                }));
            }
            if 0.1 * self.h.abs() <= f64::EPSILON * t.abs() {
                return Err(super::solver_message(E::StepSizeUnderflow { x: t }));
            }
            let proposal = self.h;
            let stretch = if self.reject {
                LANDING_STRETCH_AFTER_REJECTION
            } else {
                LANDING_STRETCH
            };
            let (h, last) = landing_step(b - t, proposal, stretch);
            attempts += 1;
            self.stages(sys, x, t, h);
            let err = self.error_norm(x, h);
            let (ok, h_new) = self.control(err, (h, proposal), h_max);
            if ok {
                accepted += 1;
                stats.solver_steps += 1;
                if accepted % STIFF_EVERY == 0 || stiff > 0 {
                    if self.h_lambda(h) > STIFF_THRESHOLD {
                        stiff += 1;
                        non_stiff = 0;
                        if stiff == STIFF_MAX {
                            return Err(super::solver_message(E::StiffnessDetected { x: t }));
                        }
                    } else {
                        non_stiff += 1;
                        if non_stiff == NON_STIFF_RESET {
                            stiff = 0;
                        }
                    }
                }
                x.copy_from_slice(&self.y1);
                self.k.swap(0, 6);
                t += h;
                let start = *start_proposal.get_or_insert(h_new);
                if last {
                    // The next interval starts where this one did, just after a jump of the
                    // held input: with the proposal made at this interval's start, not with
                    // the last step's, made where the error is smaller (see the type's docs).
                    self.h = start.min(h_max);
                    return Ok(());
                }
            } else {
                stats.rejected_steps += 1;
            }
            self.h = h_new;
        }
    }
}

/// The next step from t towards the interval's end, `rest` = b − t ahead, the controller
/// proposing `proposal`: (h, whether it lands on b). A step that would end within
/// `stretch`·proposal of b is stretched to b (ode_solvers' rule with its 1 % widened, see
/// [`LANDING_STRETCH`]); otherwise the n = ⌈rest / (stretch·proposal)⌉ steps that cover the
/// rest are taken equal, h = rest / n, instead of n − 1 proposals and a short remainder
/// (which costs the same number of steps, and whose small error misled the controller: see
/// [`Dopri5::control`]).
fn landing_step(rest: f64, proposal: f64, stretch: f64) -> (f64, bool) {
    if stretch * proposal - rest > 0.0 {
        (rest, true)
    } else {
        (rest / (rest / (stretch * proposal)).ceil(), false)
    }
}

/// y1 = x + hh Σ_{j<S} row_j k_j, component by component, the sum in the order j = 1, 2, …
#[inline(always)]
fn stage_argument<T: Scalar, const S: usize>(
    y1: &mut [T],
    x: &[T],
    k: &[Vec<T>],
    row: &[T; 6],
    hh: T,
) {
    let n = y1.len();
    let x = &x[..n];
    let k: [&[T]; S] = std::array::from_fn(|j| &k[j][..n]);
    for (i, (y, &xi)) in y1.iter_mut().zip(x).enumerate() {
        let mut s = row[0] * k[0][i];
        for j in 1..S {
            s += row[j] * k[j][i];
        }
        *y = xi + hh * s;
    }
}

impl<T: Scalar> Integrator<T> for Dopri5<T> {
    fn advance(
        &mut self,
        held: &Held<'_, T>,
        x: &mut [T],
        segment: Segment,
        stats: &mut Stats,
    ) -> Result<(), String> {
        if !self.restarted {
            self.restart(held, segment.start, x)?;
        }
        self.restarted = false;
        self.integrate(held, x, (segment.start, segment.end), stats)
    }

    /// k1 = f(t, x) under the new input (the FSAL stage of the last step used the old one);
    /// at the first segment of a run, ode_solvers' `hinit` (which leaves f(t, x) in k1).
    fn restart(&mut self, held: &Held<'_, T>, t: f64, x: &[T]) -> Result<(), String> {
        self.size(x.len());
        if self.h > 0.0 && self.h.is_finite() {
            held.rhs(t, x, &mut self.k[0]);
        } else {
            self.h = self.hinit(held, t, x, held.period());
        }
        self.restarted = true;
        Ok(())
    }

    fn reset(&mut self) {
        self.h = 0.0;
        self.set_fac_old(1e-4);
        self.reject = false;
        self.restarted = false;
    }

    fn solver(&self) -> Option<Solver> {
        Some(Solver::Dopri5 {
            rtol: self.rtol,
            atol: self.atol,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::{Dopri5, LANDING_STRETCH, LANDING_STRETCH_AFTER_REJECTION, landing_step};

    /// The steps cover the rest exactly in n equal pieces, none longer than stretch ×
    /// proposal, and n is the fewest that do (n − 1 pieces would each be longer).
    #[test]
    fn landing_steps_are_the_fewest_equal_ones_within_the_stretch() {
        for stretch in [LANDING_STRETCH, LANDING_STRETCH_AFTER_REJECTION] {
            for i in 1..400 {
                let rest = 1e-3;
                let proposal = rest * (0.003 * i as f64);
                let (h, last) = landing_step(rest, proposal, stretch);
                let n = (rest / h).round();
                assert!((n * h - rest).abs() <= 1e-12 * rest, "{rest} / {h} = {n}?");
                assert!(
                    h <= stretch * proposal * (1.0 + 1e-12),
                    "{h} > {stretch} {proposal}"
                );
                assert_eq!(last, n == 1.0);
                if n > 1.0 {
                    assert!(rest / (n - 1.0) > stretch * proposal, "{n} steps, n − 1 do");
                }
            }
        }
    }

    /// A rejected step is retried shorter: the controller shrinks it by at least its safety
    /// factor, more than the stretch after a rejection can undo, so a step whose error stays
    /// just above 1 cannot be retried at the same size forever (with the stretch of 1/0.9 or
    /// more it could: the interval's rest would be taken again and again).
    #[test]
    fn a_rejected_step_is_retried_shorter() {
        for err in [1.0 + 1e-12, 1.001, 1.5, 10.0, 1e6] {
            for rest in [1e-3, 3.7e-4] {
                let mut d = Dopri5::<f64>::new(1e-9, 1e-12).expect("valid tolerances");
                let (ok, h_new) = d.control(err, (rest, rest), 1e-3);
                assert!(!ok && d.reject, "err {err} accepted");
                let (h, _) = landing_step(rest, h_new, LANDING_STRETCH_AFTER_REJECTION);
                assert!(h < rest * (1.0 - 1e-3), "err {err}: retried {h} of {rest}");
            }
        }
    }
}
