//! The exponential integrator for many modes (`Solver::Exponential`): the linear modal part of
//! the arm propagated exactly, the non-linear hub terms by exponential Gauss collocation.
//!
//! With the modal form of [`modal`], the arm is the linear system
//! ż = Λ z + β s₁(t) + ε s₂(t), b₁₁(0) ψ̈ = a(t) (s₁ = −a/b₁₁(0), s₂ = M_L θ̇² w) driven by
//! two *scalar* signals. Over a step [t₀, t₀ + h] they are replaced by their interpolation
//! polynomial at the p Gauss–Legendre nodes c_i (an exponential collocation method,
//! Hochbruck & Ostermann, Acta Numerica 19, 2010, §2.3), and the variation-of-constants
//! formula is evaluated exactly:
//!
//! z(t₀ + c h) = e^{Λch} z₀ + h Σ_j ∫₀^c e^{Λh(c−σ)} ℓ_j(σ) dσ (β s₁_j + ε s₂_j),
//!
//! with the same for ψ (μ = 0). The node values s_j depend on the state at the nodes only
//! through θ, θ̇, w, ẇ and one more functional ([`modal::ModalForm::gamma`]), so the
//! collocation equations are a fixed point in 2p scalars: each iteration costs O(p²) and a
//! step O(p·m) (the functionals of e^{Λc_i h}z₀ and the final update). The iteration contracts
//! at the rate of the weak non-linear coupling (M_L w², M_L θ̇ w ẇ, hub friction); a step whose
//! iteration does not converge is halved.
//!
//! Properties (tested): exact, for any step, on the linear arm (no payload, no friction): a free
//! vibration or a constant torque is reproduced to round-off; no numerical damping of the
//! undamped modes (the energy of the undamped linear arm is conserved to round-off over any
//! number of steps); the collocation error of the non-linear terms falls with the step size at
//! the method's order.

pub(crate) mod collocation;
pub(crate) mod modal;

use crate::integrator::{Held, Integrator, Segment, Stats};
use crate::{SimError, Solver};
use collocation::{basis_integrals, gauss_nodes, lagrange_coefficients, rigid_integrals};
use flexarm_dynamics::{FlexibleArm, Scalar, cast, to_f64};
use modal::ModalForm;
use nalgebra::Complex;

type C64 = Complex<f64>;

/// The largest number of collocation nodes.
const MAX_NODES: usize = crate::settings::MAX_EXPONENTIAL_NODES;

/// The work of an exponential run of an arm with n = 2m + 2 states over `periods` samples, in
/// the unit of [`crate::Settings::max_rhs_evaluations`] (one evaluation of that arm's
/// right-hand side, about 4.4 ns × n on the benchmark machine): the modal form (a dense
/// eigendecomposition and inverse, measured ≈ 1 ns × n³) plus, per sample, the product with
/// the modal matrix (≈ 0.1 ns × n²) and the steps (≈ 0.1 µs). At m = 200 a 4 s run at 1 ms is
/// about 0.13 s (7·10⁴ evaluation equivalents, within the default budget of 6·10⁵); at
/// m = 1000 the eigendecomposition alone is about 8 s (10⁶ equivalents, beyond the default
/// 1.2·10⁵).
pub(crate) fn work_estimate(n: usize, periods: usize) -> f64 {
    let n = n as f64;
    let seconds = 1e-9 * n.powi(3) + periods as f64 * (1e-10 * n * n + 1e-7);
    seconds / (4.4e-9 * n)
}

/// Fixed-point iterations per step before the step is halved.
const MAX_ITERATIONS: usize = 40;
/// Step sizes whose coefficients are kept per model (the first one, the nominal step, stays).
const MAX_CACHED_STEPS: usize = 16;
/// The deepest halving of a step.
const MAX_HALVINGS: u32 = 30;

/// The coefficients of one step size h.
#[derive(Debug, Clone)]
struct StepCoefficients {
    h: f64,
    /// The free functionals at node i: Re(free[q][i] · z₀), row-major (5·p rows of n_r).
    free: Vec<C64>,
    /// Coefficient of a_j in functional q at node i: g_a[(q·p + i)·p + j]; of s₂_j: g_b.
    g_a: Vec<f64>,
    g_b: Vec<f64>,
    /// e^{λ_k h}.
    e: Vec<C64>,
    /// The end update: z_k += Σ_j pa[k·p + j] a_j + pb[k·p + j] s₂_j.
    pa: Vec<C64>,
    pb: Vec<C64>,
}

/// The collocation rule: nodes, Lagrange basis and the rigid mode's integrals.
#[derive(Debug, Clone)]
struct Rule {
    nodes: Vec<f64>,
    lagrange: Vec<Vec<f64>>,
    /// ∫₀^{c_i} ℓ_j and ∫₀^{c_i} (c_i − σ) ℓ_j, row i; then the same at c = 1 (last row).
    single: Vec<Vec<f64>>,
    double: Vec<Vec<f64>>,
}

impl Rule {
    fn new(p: usize) -> Self {
        let nodes = gauss_nodes(p);
        let lagrange = lagrange_coefficients(&nodes);
        let (mut single, mut double) = (Vec::new(), Vec::new());
        for &c in nodes.iter().chain(std::iter::once(&1.0)) {
            let (s, d) = rigid_integrals(c, &lagrange);
            single.push(s);
            double.push(d);
        }
        Self {
            nodes,
            lagrange,
            single,
            double,
        }
    }
}

/// A model's modal form and the coefficients of the step sizes used with it.
struct ModelCache {
    /// The address of the model it belongs to.
    key: usize,
    form: ModalForm,
    steps: Vec<StepCoefficients>,
}

/// The exponential integrator ([`Solver::Exponential`]; the crate's `exponential` module
/// explains the method): the linear modal part of an arm driven at the hub
/// ([`flexarm_dynamics::Plant::hub_driven_arm`]) propagated exactly, the non-linear hub terms by
/// exponential Gauss collocation at `nodes` nodes, `substeps` equal steps per hold interval.
/// Computes in f64 (other scalars are converted to f64 and back).
///
/// ```
/// use flexarm_sim::Exponential;
/// let exponential = Exponential::new(3, 1)?;
/// # let _ = exponential;
/// # Ok::<(), flexarm_sim::SimError>(())
/// ```
pub struct Exponential {
    nodes: usize,
    substeps: usize,
    rule: Rule,
    models: Vec<ModelCache>,
    active: usize,
    /// (ψ, ψ̇) and z of the current state.
    psi: (f64, f64),
    z: Vec<C64>,
    /// The state last written, to notice a state set from outside.
    last: Vec<f64>,
    /// Work buffers.
    x64: Vec<f64>,
    r: faer::Mat<f64>,
    y: faer::Mat<f64>,
}

impl std::fmt::Debug for Exponential {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Exponential")
            .field("nodes", &self.nodes)
            .field("substeps", &self.substeps)
            .finish_non_exhaustive()
    }
}

impl Exponential {
    /// The integrator with `nodes` Gauss–Legendre collocation nodes (1 ..= 6) and `substeps`
    /// equal steps per hold interval (≥ 1).
    ///
    /// # Errors
    /// [`SimError::InvalidSetting`] for a value out of range.
    pub fn new(nodes: usize, substeps: usize) -> Result<Self, SimError> {
        Solver::Exponential { nodes, substeps }.validate()?;
        Ok(Self {
            nodes,
            substeps,
            rule: Rule::new(nodes),
            models: Vec::new(),
            active: usize::MAX,
            psi: (0.0, 0.0),
            z: Vec::new(),
            last: Vec::new(),
            x64: Vec::new(),
            r: faer::Mat::zeros(0, 2),
            y: faer::Mat::zeros(0, 2),
        })
    }

    /// The modal form of `arm`, built on first use.
    pub(crate) fn select<T: Scalar>(&mut self, arm: &FlexibleArm<T>) -> Result<bool, String> {
        let key = arm as *const FlexibleArm<T> as usize;
        if self.active < self.models.len() && self.models[self.active].key == key {
            return Ok(false);
        }
        self.active = match self.models.iter().position(|c| c.key == key) {
            Some(i) => i,
            None => {
                let form = ModalForm::new(arm)?;
                self.models.push(ModelCache {
                    key,
                    form,
                    steps: Vec::new(),
                });
                self.models.len() - 1
            }
        };
        let form = &self.models[self.active].form;
        self.z = vec![C64::new(0.0, 0.0); form.len()];
        self.r = faer::Mat::zeros(2 * form.len(), 2);
        self.y = faer::Mat::zeros(form.m, 2);
        Ok(true)
    }

    /// Integrates the held plant over the segment in place.
    fn integrate<T: Scalar>(
        &mut self,
        sys: &Held<'_, T>,
        x: &mut [T],
        segment: Segment,
        stats: &mut Stats,
    ) -> Result<(), String> {
        let a = segment.start;
        let arm = sys.plant().hub_driven_arm().ok_or(
            "the exponential integrator needs a plant that is an m-mode arm driven at the hub (Plant::hub_driven_arm)",
        )?;
        let switched = self.select(arm)?;
        self.x64.clear();
        self.x64.extend(x.iter().map(|v| to_f64(*v)));
        if switched || self.x64 != self.last {
            let form = &self.models[self.active].form;
            self.psi = form.project(&self.x64, &mut self.z);
        }
        // A whole period uses the nominal T_s (b − a differs from it in the last bits from one
        // sample to the next, and each distinct h has its own coefficients).
        let h = segment.length(sys.period()) / self.substeps as f64;
        for s in 0..self.substeps {
            let t0 = a + s as f64 * h;
            self.step_halving(sys, t0, h, 0, stats)?;
        }
        let form = &self.models[self.active].form;
        form.state(self.psi, &self.z, &mut self.r, &mut self.y, &mut self.x64);
        for (xi, v) in x.iter_mut().zip(&self.x64) {
            *xi = cast(*v);
        }
        self.last.clone_from(&self.x64);
        Ok(())
    }

    /// One step of size h, or two of h/2 (recursively) if its collocation does not converge.
    fn step_halving<T: Scalar>(
        &mut self,
        sys: &Held<'_, T>,
        t0: f64,
        h: f64,
        depth: u32,
        stats: &mut Stats,
    ) -> Result<(), String> {
        if self.step(sys, t0, h) {
            stats.solver_steps += 1;
            return Ok(());
        }
        stats.rejected_steps += 1;
        if depth >= MAX_HALVINGS {
            return Err(format!(
                "exponential collocation did not converge at t = {t0} even with steps of {h:e} s (a hub torque that varies too fast with theta_dot?)"
            ));
        }
        self.step_halving(sys, t0, 0.5 * h, depth + 1, stats)?;
        self.step_halving(sys, t0 + 0.5 * h, 0.5 * h, depth + 1, stats)
    }

    /// The coefficients of step size h for the active model (computed on first use).
    fn coefficients(&mut self, h: f64) -> usize {
        let cache = &mut self.models[self.active];
        if let Some(i) = cache.steps.iter().position(|c| c.h == h) {
            return i;
        }
        // Whole periods reuse one entry; a part of a period (a breakpoint) or a halved step
        // adds one, and the cache keeps the most recent few.
        if cache.steps.len() >= MAX_CACHED_STEPS {
            cache.steps.remove(1);
        }
        let c = build_coefficients(&cache.form, &self.rule, h);
        cache.steps.push(c);
        cache.steps.len() - 1
    }

    /// One collocation step; false (state untouched) if the fixed point does not converge.
    // The node loops index several coefficient arrays by the same (i, j); zips would hide the
    // formulas.
    #[allow(clippy::needless_range_loop)]
    fn step<T: Scalar>(&mut self, sys: &Held<'_, T>, t0: f64, h: f64) -> bool {
        let ci = self.coefficients(h);
        let cache = &self.models[self.active];
        let (form, co, rule) = (&cache.form, &cache.steps[ci], &self.rule);
        let p = rule.nodes.len();
        let nr = form.len();
        // The free functionals at the nodes.
        let mut free = [[0.0; MAX_NODES]; 5];
        for (q, fq) in free.iter_mut().enumerate() {
            for (i, f) in fq.iter_mut().enumerate().take(p) {
                let row = &co.free[(q * p + i) * nr..(q * p + i + 1) * nr];
                *f = row
                    .iter()
                    .zip(&self.z)
                    .map(|(g, v)| g.re * v.re - g.im * v.im)
                    .sum();
            }
        }
        let (psi0, psi_dot0) = self.psi;
        let b = form.b;
        let ml = form.payload_mass;
        let mut a = [0.0; MAX_NODES];
        let mut s2 = [0.0; MAX_NODES];
        let mut converged = false;
        let mut last_change = f64::INFINITY;
        for _ in 0..MAX_ITERATIONS {
            let mut na = [0.0; MAX_NODES];
            let mut ns2 = [0.0; MAX_NODES];
            for i in 0..p {
                let mut fun = [0.0; 5];
                for (q, fv) in fun.iter_mut().enumerate() {
                    let base = (q * p + i) * p;
                    let mut v = free[q][i];
                    for j in 0..p {
                        v += co.g_a[base + j] * a[j] + co.g_b[base + j] * s2[j];
                    }
                    *fv = v;
                }
                let (mut ps, mut pd) = (0.0, 0.0);
                for j in 0..p {
                    ps += rule.double[i][j] * a[j];
                    pd += rule.single[i][j] * a[j];
                }
                let c = rule.nodes[i];
                let psi = psi0 + c * h * psi_dot0 + h * h * ps / b;
                let psi_dot = psi_dot0 + h * pd / b;
                let theta = psi - fun[0] / b;
                let theta_dot = psi_dot - fun[1] / b;
                let (w, w_dot, g) = (fun[2], fun[3], fun[4]);
                let tau = to_f64(sys.hub_torque(t0 + c * h, cast(theta), cast(theta_dot)));
                let mu = ml * w * w;
                let bb = ml * theta_dot * theta_dot * w;
                let n1 = 2.0 * ml * theta_dot * w * w_dot;
                let theta_ddot =
                    (form.d11 * (tau - n1) + (g - bb * form.kappa_e) / b) / (1.0 + form.d11 * mu);
                na[i] = tau - n1 - mu * theta_ddot;
                ns2[i] = bb;
            }
            let scale_a = na[..p].iter().fold(0.0f64, |s, v| s.max(v.abs()));
            let scale_b = ns2[..p].iter().fold(0.0f64, |s, v| s.max(v.abs()));
            let mut change = 0.0f64;
            for i in 0..p {
                change = change
                    .max((na[i] - a[i]).abs() / scale_a.max(f64::MIN_POSITIVE))
                    .max((ns2[i] - s2[i]).abs() / scale_b.max(f64::MIN_POSITIVE));
            }
            a = na;
            s2 = ns2;
            if !change.is_finite() {
                break;
            }
            // Converged to round-off, or stalled there.
            if change <= 4.0 * f64::EPSILON || (change <= 1e-12 && change >= 0.5 * last_change) {
                converged = true;
                break;
            }
            last_change = change;
        }
        if !converged {
            return false;
        }
        // The end of the step.
        for (k, zk) in self.z.iter_mut().enumerate() {
            let mut v = co.e[k] * *zk;
            for j in 0..p {
                v += co.pa[k * p + j] * a[j] + co.pb[k * p + j] * s2[j];
            }
            *zk = v;
        }
        let (mut ps, mut pd) = (0.0, 0.0);
        for j in 0..p {
            ps += rule.double[p][j] * a[j];
            pd += rule.single[p][j] * a[j];
        }
        self.psi = (psi0 + h * psi_dot0 + h * h * ps / b, psi_dot0 + h * pd / b);
        true
    }
}

impl<T: Scalar> Integrator<T> for Exponential {
    fn advance(
        &mut self,
        held: &Held<'_, T>,
        x: &mut [T],
        segment: Segment,
        stats: &mut Stats,
    ) -> Result<(), String> {
        self.integrate(held, x, segment, stats)
    }

    /// Forgets the modal forms of the previous run's plants (they are keyed by address).
    fn reset(&mut self) {
        self.models.clear();
        self.active = usize::MAX;
        self.last.clear();
    }

    fn solver(&self) -> Option<Solver> {
        Some(Solver::Exponential {
            nodes: self.nodes,
            substeps: self.substeps,
        })
    }
}

/// The step coefficients of step size h (see [`StepCoefficients`]).
fn build_coefficients(form: &ModalForm, rule: &Rule, h: f64) -> StepCoefficients {
    let p = rule.nodes.len();
    let nr = form.len();
    let mut free = vec![C64::new(0.0, 0.0); 5 * p * nr];
    let mut g_a = vec![0.0; 5 * p * p];
    let mut g_b = vec![0.0; 5 * p * p];
    let mut e = Vec::with_capacity(nr);
    let mut pa = Vec::with_capacity(nr * p);
    let mut pb = Vec::with_capacity(nr * p);
    let mut ints = [C64::new(0.0, 0.0); MAX_NODES];
    for k in 0..nr {
        let lam = form.lambda[k];
        let mu = lam * h;
        let (beta, eps) = (form.beta[k], form.eps[k]);
        for (i, &c) in rule.nodes.iter().enumerate() {
            let ec = (mu * c).exp();
            basis_integrals(mu, c, &rule.lagrange, &mut ints[..p]);
            for q in 0..5 {
                let g = form.gamma[q][k];
                free[(q * p + i) * nr + k] = g * ec;
                let base = (q * p + i) * p;
                for j in 0..p {
                    // a_j enters as s₁ = −a/b.
                    g_a[base + j] -= (g * ints[j] * beta).re * h / form.b;
                    g_b[base + j] += (g * ints[j] * eps).re * h;
                }
            }
        }
        e.push(mu.exp());
        basis_integrals(mu, 1.0, &rule.lagrange, &mut ints[..p]);
        for int in &ints[..p] {
            pa.push(-*int * beta * (h / form.b));
            pb.push(*int * eps * h);
        }
    }
    StepCoefficients {
        h,
        free,
        g_a,
        g_b,
        e,
        pa,
        pb,
    }
}
