//! Stable (non-causal) inversion of y(η) for any η ∈ (0, L], the tip included (Bayo 1987;
//! Kwon & Book, ASME J. Dyn. Syst. Meas. Control 116, 1994; Devasia, Chen & Paden, IEEE TAC 41,
//! 1996).
//!
//! ## Equations
//!
//! With y(η) = θ + cᵀδ (c = Φ(η/L)/η), θ = y_d − cᵀδ eliminates θ from the flexible rows of
//! the model (paper §2; B₁₂, B₂₂ constant):
//!
//! M(η) δ̈ + F δ̇ + K δ = f(t) := −B₁₂ ÿ_d − n₂(θ̇, δ),  M(η) = B₂₂ − B₁₂cᵀ,
//!
//! the zero dynamics of y(η) driven by the desired motion. Written as ż = A z + [0; M⁻¹f] and
//! diagonalized, A = VΛV⁻¹, each mode w_i' = λ_i w_i + h_i(t) is integrated forward in time
//! when Re λ_i ≤ 0 and backward from the end when Re λ_i > 0: the unique solution bounded on
//! the whole line (the marginal modes of an undamped model take the causal one). The
//! integration is exact for a forcing linear between grid points (exponential integrator with
//! φ₁, φ₂). The non-linear n₂ is handled by Picard iteration: f is recomputed from the last
//! iterate until the internal trajectory changes by less than the tolerance. The feedforward is
//! u_ff = b₁₁(δ) θ̈ + B₁₂ᵀ δ̈ + n₁(θ̇, δ, δ̇) with θ̈ = ÿ_d − cᵀδ̈, the law
//!
//! u = u_ff(t) + b̂ (k_p (θ_d − θ) + k_v (θ̇_d − θ̇)),
//!
//! a joint PD around the desired hub trajectory (b̂ = b₁₁(0)) for robustness to model error
//! and sampling.
//!
//! The unstable modes need the future of y_d: the desired trajectory starts a pre-actuation
//! time before the motion (by default long enough for e^{−σ_min t_pre} ≤ 10⁻⁸, σ_min the
//! slowest unstable zero, rounded up to whole milliseconds) and the internal motion continues
//! after it (the post-actuation
//! window, by default as long; beyond it the forward modes continue freely). A run must start
//! at −t_pre ([`StableInversion::start_time`]).

use crate::{ControlError, Controller, Gains, Reference, Trajectory};
use flexarm_dynamics::FlexibleArm;
use nalgebra::{Complex, DMatrix, DVector};

type C = Complex<f64>;

/// Eigenvalues, eigenvectors (columns) and the inverse of the eigenvector matrix.
type Modes = (Vec<C>, DMatrix<C>, DMatrix<C>);

/// Options of [`StableInversion::new`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StableOptions {
    /// Pre-actuation time t_pre (s); None: from the slowest unstable zero.
    pub preactuation: Option<f64>,
    /// Post-actuation time (s) after the motion ends; None: as long as the pre-actuation.
    pub postactuation: Option<f64>,
    /// Grid step of the desired trajectory (s).
    pub step: f64,
    /// Picard tolerance on max |δ^{k+1} − δ^k| relative to max |δ|.
    pub tolerance: f64,
    /// The most Picard iterations.
    pub max_iterations: usize,
}

impl Default for StableOptions {
    fn default() -> Self {
        Self {
            preactuation: None,
            postactuation: None,
            step: 1e-4,
            tolerance: 1e-12,
            max_iterations: 30,
        }
    }
}

/// The stable-inversion law (see the [module docs](self)).
#[derive(Debug, Clone)]
pub struct StableInversion {
    model: FlexibleArm<f64>,
    eta: f64,
    minv: DMatrix<f64>,
    m: usize,
    start: f64,
    step: f64,
    /// Per grid point: θ_d, θ̇_d, u_ff, then δ (m), δ̇ (m).
    table: Vec<f64>,
    gains: Gains,
    b_hat: f64,
    /// The modes' eigenvalues and V, V⁻¹ for the free continuation after the window.
    lambda: Vec<C>,
    v: DMatrix<C>,
    w_end: DVector<C>,
    c: DVector<f64>,
    end_reference: Reference<f64>,
    iterations: usize,
    residual: f64,
}

impl StableInversion {
    /// The law for y(η) on `model` tracking `trajectory` (a rest-to-rest motion of duration
    /// [`Trajectory::duration`]), computed once.
    ///
    /// # Errors
    /// [`ControlError::InvalidEta`] for η outside (0, L], [`ControlError::InvalidParameter`]
    /// for a trajectory without a duration, bad options or a model of no modes,
    /// [`ControlError::Dynamics`] where the
    /// zero dynamics are singular (Γ(η) = 0), and [`ControlError::InvalidParameter`] naming
    /// `max_iterations` if the Picard iteration does not converge, `preactuation` if the grid
    /// from −t_pre to the end of the post-actuation at the law's step would hold more than 10⁷
    /// values (points × 2m), `modes` if its iterate or
    /// the feedforward is not finite (on an arm of the tests at the tip with 25 modes), or
    /// `zero dynamics` if their eigenvalues cannot be computed in f64.
    ///
    /// ```
    /// use flexarm_control::{Cycloidal, Gains, StableInversion, StableOptions};
    /// use flexarm_dynamics::{Arm, FlexibleArm};
    /// let arm = FlexibleArm::new(&Arm::de_luca_siciliano_1989()?)?;
    /// let law = StableInversion::new(&arm, 4.0, &Cycloidal::de_luca_siciliano_1989(),
    ///     Gains::de_luca_siciliano_1989(), StableOptions::default())?;
    /// // The tip's unstable zero (53 1/s) needs 0.348 s of pre-actuation.
    /// assert!((law.start_time() + 0.348).abs() < 1e-12);
    /// let (iterations, residual) = law.convergence();
    /// assert!(iterations < 10 && residual < 1e-12);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn new(
        model: &FlexibleArm<f64>,
        eta: f64,
        trajectory: &dyn Trajectory<f64>,
        gains: Gains,
        options: StableOptions,
    ) -> Result<Self, ControlError> {
        let (duration, minv) = Self::checked(model, eta, trajectory, &options)?;
        let m = model.modes();
        let c = model.link_point(eta)?.phi_over_eta().clone();
        let (k, f) = (model.stiffness().clone(), model.damping().clone());
        let n = 2 * m;
        let a = DMatrix::from_fn(n, n, |i, j| match (i < m, j < m) {
            (true, true) => 0.0,
            (true, false) => f64::from(u8::from(j - m == i)),
            (false, true) => -minv[(i - m, j)] * k[j],
            (false, false) => -minv[(i - m, j - m)] * f[j - m],
        });
        let (lambda, v, vinv) = eigen(&a)?;
        let scale = lambda.iter().map(|l| l.norm()).fold(1.0, f64::max);
        let unstable = |l: &C| l.re > 1e-9 * scale;
        let slowest = lambda
            .iter()
            .filter(|l| unstable(l))
            .map(|l| l.re)
            .fold(f64::INFINITY, f64::min);
        let pre = match options.preactuation {
            Some(p) => p,
            // Rounded up to whole milliseconds, so that runs sampled at 1 ms keep round times.
            None if slowest.is_finite() => ((1e8f64).ln() / slowest * 1e3).ceil() / 1e3,
            None => 0.0,
        };
        let post = options.postactuation.unwrap_or(pre);
        let h = options.step;
        let span = pre + duration + post;
        // The grid's arrays hold points × n complex values each (the forcing, the solution,
        // the table): bounded, so that a slow unstable zero (a soft or heavy arm) or a long
        // pre-actuation is refused instead of allocating terabytes or iterating for hours.
        let grid = (span / h).ceil() + 1.0;
        if grid * n as f64 > MAX_GRID_VALUES || grid.is_nan() {
            let name = if options.preactuation.is_none() {
                "preactuation (computed from the slowest unstable zero)"
            } else {
                "preactuation"
            };
            return Err(ControlError::InvalidParameter {
                name,
                value: pre,
                reason: "the grid from −t_pre to the end of the post-actuation, at the law's step, times the 2m states would pass 10⁷ values (a slow unstable zero or a long pre- or post-actuation: give a shorter one, or a longer step)",
            });
        }
        let points = grid as usize;
        let start = -pre;
        let refs: Vec<Reference<f64>> = (0..points)
            .map(|j| trajectory.sample(start + j as f64 * h))
            .collect();
        let b12 = model.b12().clone();
        // Picard iteration on the non-linear n₂.
        let mut delta = vec![DVector::<f64>::zeros(m); points];
        let mut delta_dot = vec![DVector::<f64>::zeros(m); points];
        let mut iterations = 0;
        let mut residual = f64::INFINITY;
        let mut w_end = DVector::zeros(n);
        while iterations < options.max_iterations {
            iterations += 1;
            let forcing: Vec<DVector<C>> = (0..points)
                .map(|j| {
                    let theta_dot = refs[j].y_dot - c.dot(&delta_dot[j]);
                    let n2 = model.n2(theta_dot, delta[j].as_slice());
                    let fj = -&b12 * refs[j].y_ddot - n2;
                    // M(η)⁻¹ f once per point (it was formed again for each of the n entries).
                    let mf = &minv * &fj;
                    let rhs = DVector::from_fn(n, |i, _| if i < m { 0.0 } else { mf[i - m] });
                    &vinv * rhs.map(|x| C::new(x, 0.0))
                })
                .collect();
            let w = integrate(&lambda, &forcing, h, &unstable);
            // A NaN would pass the convergence test below (f64::max drops it): refuse it.
            if !w
                .iter()
                .flatten()
                .all(|x| x.re.is_finite() && x.im.is_finite())
            {
                return Err(ControlError::InvalidParameter {
                    name: "modes",
                    value: m as f64,
                    reason: NOT_FINITE,
                });
            }
            let mut change: f64 = 0.0;
            let mut size: f64 = 0.0;
            for j in 0..points {
                let z = (&v * &w[j]).map(|x| x.re);
                let d = z.rows(0, m).into_owned();
                change = change.max((&d - &delta[j]).amax());
                size = size.max(d.amax());
                delta[j] = d;
                delta_dot[j] = z.rows(m, m).into_owned();
            }
            w_end = w[points - 1].clone();
            residual = change / size.max(1e-300);
            if residual <= options.tolerance {
                break;
            }
        }
        if residual > options.tolerance {
            return Err(ControlError::InvalidParameter {
                name: "max_iterations",
                value: options.max_iterations as f64,
                reason: "the Picard iteration of the stable inversion did not converge",
            });
        }
        let mut out = Self {
            model: model.clone(),
            eta,
            minv,
            m,
            start,
            step: h,
            table: Vec::with_capacity(points * (3 + 2 * m)),
            gains,
            b_hat: model.b11(&vec![0.0; m]),
            lambda,
            v,
            w_end,
            c,
            end_reference: refs[points - 1],
            iterations,
            residual,
        };
        for j in 0..points {
            let (theta, theta_dot, u) = out.feedforward(&refs[j], &delta[j], &delta_dot[j]);
            out.table.extend([theta, theta_dot, u]);
            out.table.extend(delta[j].iter());
            out.table.extend(delta_dot[j].iter());
        }
        if !out.table.iter().all(|v| v.is_finite()) {
            return Err(ControlError::InvalidParameter {
                name: "modes",
                value: m as f64,
                reason: NOT_FINITE,
            });
        }
        Ok(out)
    }

    /// (θ, θ̇, u_ff) for the reference `r` and the internal state (δ, δ̇) (see the
    /// [module docs](self)).
    fn feedforward(
        &self,
        r: &Reference<f64>,
        d: &DVector<f64>,
        dd: &DVector<f64>,
    ) -> (f64, f64, f64) {
        let model = &self.model;
        let theta_dot = r.y_dot - self.c.dot(dd);
        let n2 = model.n2(theta_dot, d.as_slice());
        let fj = -model.b12() * r.y_ddot - n2;
        let dd2 = &self.minv
            * (fj - model.stiffness().component_mul(d) - model.damping().component_mul(dd));
        let theta_ddot = r.y_ddot - self.c.dot(&dd2);
        let u = model.b11(d.as_slice()) * theta_ddot
            + model.b12().dot(&dd2)
            + model.n1(theta_dot, d.as_slice(), dd.as_slice());
        (r.y - self.c.dot(d), theta_dot, u)
    }
    /// The checks of [`StableInversion::new`] that need none of its work (η in (0, L], a
    /// trajectory of finite duration, valid options, an invertible zero-dynamics inertia M(η)),
    /// for validating a set-up before computing the law. Errors as [`StableInversion::new`].
    ///
    /// # Errors
    /// Those of [`StableInversion::new`] but the convergence of the iteration.
    pub fn check(
        model: &FlexibleArm<f64>,
        eta: f64,
        trajectory: &dyn Trajectory<f64>,
        options: &StableOptions,
    ) -> Result<(), ControlError> {
        Self::checked(model, eta, trajectory, options).map(|_| ())
    }

    /// [`StableInversion::check`], returning the motion's duration and M(η)⁻¹.
    fn checked(
        model: &FlexibleArm<f64>,
        eta: f64,
        trajectory: &dyn Trajectory<f64>,
        options: &StableOptions,
    ) -> Result<(f64, DMatrix<f64>), ControlError> {
        let length = model.arm().beam().length();
        if !(eta > 0.0 && eta <= length) {
            return Err(ControlError::InvalidEta { eta, length });
        }
        if model.modes() == 0 {
            // nalgebra's eigenvalues of the 0 × 0 zero-dynamics matrix index out of bounds.
            return Err(ControlError::InvalidParameter {
                name: "modes",
                value: 0.0,
                reason: "stable inversion needs at least one mode: a rigid model has no zero dynamics to split (its joint inversion is the exact inverse)",
            });
        }
        let duration = trajectory
            .duration()
            .ok_or(ControlError::InvalidParameter {
                name: "trajectory duration",
                value: f64::INFINITY,
                reason: "stable inversion needs a rest-to-rest motion of finite duration",
            })?;
        if !(options.step.is_finite() && options.step > 0.0) {
            return Err(ControlError::InvalidParameter {
                name: "step",
                value: options.step,
                reason: "must be finite and > 0",
            });
        }
        for (name, value) in [
            ("preactuation", options.preactuation),
            ("postactuation", options.postactuation),
        ] {
            if let Some(p) = value {
                if !(p.is_finite() && p >= 0.0) {
                    return Err(ControlError::InvalidParameter {
                        name,
                        value: p,
                        reason: "must be finite and >= 0",
                    });
                }
            }
        }
        let minv = model
            .zero_dynamics_inertia(eta)?
            .try_inverse()
            .ok_or(ControlError::InvalidEta { eta, length })?;
        Ok((duration, minv))
    }

    /// −t_pre (s): the time a run must start at.
    pub fn start_time(&self) -> f64 {
        self.start
    }

    /// The end of the computed window (s); beyond it the forward modes continue freely.
    pub fn end_time(&self) -> f64 {
        self.start + (self.points() - 1) as f64 * self.step
    }

    /// Picard iterations used and the last relative change of δ.
    pub fn convergence(&self) -> (usize, f64) {
        (self.iterations, self.residual)
    }

    fn points(&self) -> usize {
        self.table.len() / (3 + 2 * self.m)
    }

    /// The desired (θ, θ̇, u_ff, δ, δ̇) at t, linear between grid points; after the window the
    /// free continuation of the modes (u_ff from its linear part).
    pub fn desired(&self, t: f64) -> (f64, f64, f64, Vec<f64>, Vec<f64>) {
        let stride = 3 + 2 * self.m;
        let last = self.points() - 1;
        if t > self.end_time() {
            let dt = t - self.end_time();
            // The backward (unstable) modes vanish after the window; only the forward ones
            // continue (e^{λ dt} of an unstable λ would overflow against their exact 0).
            let w = DVector::from_fn(self.w_end.len(), |i, _| {
                if self.w_end[i] == C::new(0.0, 0.0) {
                    self.w_end[i]
                } else {
                    self.w_end[i] * (self.lambda[i] * dt).exp()
                }
            });
            let z = (&self.v * w).map(|x| x.re);
            let d = z.rows(0, self.m).into_owned();
            let dd = z.rows(self.m, self.m).into_owned();
            let (theta, theta_dot, u) = self.feedforward(&self.end_reference, &d, &dd);
            return (
                theta,
                theta_dot,
                u,
                d.iter().copied().collect(),
                dd.iter().copied().collect(),
            );
        }
        let s = ((t - self.start) / self.step).max(0.0);
        let j = (s.floor() as usize).min(last.saturating_sub(1));
        let frac = (s - j as f64).clamp(0.0, 1.0);
        let at = |i: usize| {
            let (a, b) = (
                self.table[j * stride + i],
                self.table[(j + 1).min(last) * stride + i],
            );
            a + frac * (b - a)
        };
        let d = (0..self.m).map(|i| at(3 + i)).collect();
        let dd = (0..self.m).map(|i| at(3 + self.m + i)).collect();
        (at(0), at(1), at(2), d, dd)
    }
}

impl Controller<f64> for StableInversion {
    /// u_ff(t) + b̂(k_p(θ_d − θ) + k_v(θ̇_d − θ̇)); the reference argument is not used (the
    /// law follows its own precomputed trajectory).
    ///
    /// # Panics
    /// If the state does not have 2m + 2 entries.
    #[track_caller]
    fn torque(&mut self, t: f64, x: &[f64], _reference: &Reference<f64>) -> f64 {
        let m = self.m;
        assert_eq!(x.len(), 2 * m + 2, "StableInversion::torque: state size");
        let (theta, theta_dot, u, _, _) = self.desired(t);
        u + self.b_hat * self.gains.feedback(theta - x[0], theta_dot - x[m + 1])
    }
    fn state_dim(&self) -> Option<usize> {
        Some(2 * self.m + 2)
    }
    fn output_eta(&self) -> f64 {
        self.eta
    }
}

/// The largest grid the law tabulates: points × 2m values (see [`StableInversion::new`]).
const MAX_GRID_VALUES: f64 = 1e7;

/// The reason of the error for a law that is not finite in f64.
const NOT_FINITE: &str = "the bounded solution of the zero dynamics or its feedforward is not finite in f64 (the Picard iteration diverged, or the eigenvector basis is too ill-conditioned; more modes make both likelier)";

/// Eigenvalues Λ and eigenvectors V of a real matrix (eigenvalues from nalgebra's Hessenberg
/// QR, each eigenvector the right singular vector of A − λI for its smallest singular value: a
/// few lines for the small matrices here, so no eigensolver is added; both iterations bounded
/// by [`flexarm_dynamics::linalg`], which refuses what they cannot converge on), and V⁻¹.
fn eigen(a: &DMatrix<f64>) -> Result<Modes, ControlError> {
    let n = a.nrows();
    let lambda = flexarm_dynamics::linalg::complex_eigenvalues(a).ok_or(
        ControlError::InvalidParameter {
            name: "zero dynamics",
            value: f64::NAN,
            reason: "eigenvalues not computed: a matrix entry is not finite or the QR iteration does not converge (the arm's parameters are too extreme for f64)",
        },
    )?;
    let ac = a.map(|x| C::new(x, 0.0));
    let mut v = DMatrix::<C>::zeros(n, n);
    for (i, &l) in lambda.iter().enumerate() {
        let shifted = &ac - DMatrix::<C>::identity(n, n) * l;
        let svd = flexarm_dynamics::linalg::svd(shifted, false, true);
        let vt = svd.and_then(|s| s.v_t.map(|v| (v, s.singular_values)));
        let (vt, singular_values) = vt.ok_or(ControlError::InvalidParameter {
            name: "zero dynamics",
            value: i as f64,
            reason: "eigenvector not computed (the SVD of A − λI does not converge)",
        })?;
        let (small, _) =
            singular_values
                .iter()
                .enumerate()
                .fold(
                    (0, f64::INFINITY),
                    |acc, (k, &s)| if s < acc.1 { (k, s) } else { acc },
                );
        for r in 0..n {
            v[(r, i)] = vt[(small, r)].conj();
        }
    }
    let vinv = v
        .clone()
        .try_inverse()
        .ok_or(ControlError::InvalidParameter {
            name: "zero dynamics",
            value: f64::NAN,
            reason: "defective (repeated eigenvalues without a full set of eigenvectors)",
        })?;
    Ok((lambda, v, vinv))
}

/// φ₁(z) = (e^z − 1)/z and φ₂(z) = (e^z − 1 − z)/z², by their series near 0.
fn phi12(z: C) -> (C, C) {
    if z.norm() < 1e-3 {
        let (z2, z3) = (z * z, z * z * z);
        (
            C::new(1.0, 0.0) + z / 2.0 + z2 / 6.0 + z3 / 24.0,
            C::new(0.5, 0.0) + z / 6.0 + z2 / 24.0 + z3 / 120.0,
        )
    } else {
        let e = z.exp();
        ((e - 1.0) / z, (e - 1.0 - z) / (z * z))
    }
}

/// The bounded solution of w_i' = λ_i w_i + h_i(t) on the grid (h linear between points):
/// forward from 0 for the modes with `unstable(λ)` false, backward from 0 at the end for the
/// others.
fn integrate(
    lambda: &[C],
    forcing: &[DVector<C>],
    h: f64,
    unstable: &impl Fn(&C) -> bool,
) -> Vec<DVector<C>> {
    let points = forcing.len();
    let n = lambda.len();
    let mut w = vec![DVector::<C>::zeros(n); points];
    for (i, &l) in lambda.iter().enumerate() {
        if unstable(&l) {
            let z = -l * h;
            let (e, (p1, p2)) = (z.exp(), phi12(z));
            for k in (0..points - 1).rev() {
                let (g0, g1) = (-forcing[k + 1][i], -forcing[k][i]);
                w[k][i] = e * w[k + 1][i] + (p1 * g0 + p2 * (g1 - g0)) * h;
            }
        } else {
            let z = l * h;
            let (e, (p1, p2)) = (z.exp(), phi12(z));
            for k in 0..points - 1 {
                let (g0, g1) = (forcing[k][i], forcing[k + 1][i]);
                w[k + 1][i] = e * w[k][i] + (p1 * g0 + p2 * (g1 - g0)) * h;
            }
        }
    }
    w
}
