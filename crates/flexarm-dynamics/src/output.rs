//! The link-point output y(η) of §4 of the paper, Γ(η), its zeros and η*.

use crate::model::c;
use crate::{DynamicsError, FlexibleArm, Scalar, to_f64};
use flexarm_modes::find_root_bracketed;
use nalgebra::DVector;

/// A point η along the link, with the precomputed row Φᵀ(η/L)/η (1/length) of the output
/// y(η) = θ + Φᵀ(η/L)δ/η (paper §4). At η = 0 the row is zero (the clamp), so y(0) = θ.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkPoint<T: Scalar> {
    eta: f64,
    phi_over_eta: DVector<T>,
}

impl<T: Scalar> LinkPoint<T> {
    /// η (length).
    pub fn eta(&self) -> f64 {
        self.eta
    }
    /// Φ(η/L)/η (m entries, 1/length).
    pub fn phi_over_eta(&self) -> &DVector<T> {
        &self.phi_over_eta
    }
}

/// φ(ξ)/η for one mode, accurate down to η → 0 (limit 0), in the shape's scalar type.
///
/// For βξ < 0.05 the direct quotient would lose digits (φ ≈ φ''(0)ξ²/2 is computed from O(1)
/// terms), so the Taylor series about the clamp is used instead. With φ(0) = φ'(0) = 0 and
/// φ'''' = β⁴φ, the only non-zero derivatives up to the 7th are φ'', φ''', φ⁽⁶⁾ = β⁴φ''(0) and
/// φ⁽⁷⁾ = β⁴φ'''(0); the first neglected term is (βξ)⁸/8! ≈ 1e-15 relative at βξ = 0.05. The
/// branch is chosen on the real parts; the series also serves ξ = 0 when ξ carries a
/// derivative (its η-derivative there is φ''(0)/(2L²)).
fn phi_over_eta<T: Scalar>(shape: &flexarm_modes::ModeShape<T>, xi: T, length: T) -> T {
    let b = shape.beta();
    if to_f64(b) * to_f64(xi) < 0.05 {
        let r = shape.root();
        let b4 = b.powi(4);
        let k = |x: f64| c::<T>(x);
        (r.curvature * xi / k(2.0)
            + r.shear * xi * xi / k(6.0)
            + b4 * (r.curvature * xi.powi(5) / k(720.0) + r.shear * xi.powi(6) / k(5040.0)))
            / length
    } else {
        shape.eval_at(xi).value / (xi * length)
    }
}

impl<T: Scalar> FlexibleArm<T> {
    /// The link point at η ∈ [0, L] (length units). The row Φᵀ(η/L)/η is evaluated in `T`
    /// from [`FlexibleArm::shapes_in_scalar`] when the model has them (so a dual model carries
    /// its parameter derivatives), else in f64 and converted.
    ///
    /// # Errors
    /// [`DynamicsError::PositionOutOfRange`] for η outside [0, L] (or NaN).
    pub fn link_point(&self, eta: f64) -> Result<LinkPoint<T>, DynamicsError> {
        let l = self.arm().beam().length();
        if !(0.0..=l).contains(&eta) {
            return Err(DynamicsError::PositionOutOfRange {
                eta,
                length: l,
                range: "[0, L]",
            });
        }
        let xi = (eta / l).min(1.0);
        let row = if xi == 0.0 {
            DVector::zeros(self.m)
        } else if self.shapes_in_scalar().is_some() {
            // ξ = η/L in T, so that a dual length carries dξ/dL at fixed η (also at η = L,
            // whose real part η/L is exactly 1: the shape forms are smooth there).
            self.row_in_scalar(c::<T>(eta) / self.length)
        } else {
            let row = self
                .shapes()
                .shapes()
                .iter()
                .map(|s| c::<T>(phi_over_eta(s, xi, l)));
            DVector::from_iterator(self.m, row)
        };
        Ok(LinkPoint {
            eta,
            phi_over_eta: row,
        })
    }

    /// Φᵀ(ξ)/η evaluated in `T` (the shapes in `T`, or the f64 shapes converted).
    fn row_in_scalar(&self, xi: T) -> DVector<T> {
        let length = self.length;
        match self.shapes_in_scalar() {
            Some(shapes) => DVector::from_iterator(
                self.m,
                shapes.shapes().iter().map(|s| phi_over_eta(s, xi, length)),
            ),
            None => DVector::from_iterator(
                self.m,
                self.shapes()
                    .shapes()
                    .iter()
                    .map(|s| phi_over_eta(&s.map(c::<T>), xi, length)),
            ),
        }
    }

    /// Γ(η) = 1 − Φᵀ(η/L) B₂₂⁻¹B₁₂ / η (paper §4) at a position η given in the scalar type, so
    /// that a dual η carries dΓ/dη (and a multi-dual both dΓ/dη and the parameter derivatives).
    /// The shapes are evaluated in `T` (those of [`FlexibleArm::shapes_in_scalar`], or the f64
    /// shapes converted). Errors unless the real part of η lies in [0, L].
    ///
    /// # Errors
    /// [`DynamicsError::PositionOutOfRange`] unless the real part of η lies in [0, L].
    pub fn gamma_at(&self, eta: T) -> Result<T, DynamicsError> {
        Ok(T::one() - self.row_at(eta)?.dot(&self.g))
    }

    /// The row Φᵀ(η/L)/η at a position η in the scalar type (see [`FlexibleArm::gamma_at`]).
    pub(crate) fn row_at(&self, eta: T) -> Result<DVector<T>, DynamicsError> {
        let l = self.arm().beam().length();
        let e = to_f64(eta);
        if !(0.0..=l).contains(&e) {
            return Err(DynamicsError::PositionOutOfRange {
                eta: e,
                length: l,
                range: "[0, L]",
            });
        }
        // e ≤ L, so the real part of η/L is at most 1 (correctly rounded division), and η's
        // dual part is kept at the tip too.
        Ok(self.row_in_scalar(eta / self.length))
    }

    /// A simple zero `eta0` of the real model's Γ lifted to `T` by one Newton step in `T`:
    /// η₀ − [Γ_T(η₀) − Γ(η₀)]/Γ'(η₀), Γ' from a dual evaluation of the real model. The dual
    /// parts are dη₀ = −(∂Γ/∂p dp)/(∂Γ/∂η), the implicit-function theorem.
    fn lift_gamma_zero(&self, real: &FlexibleArm<f64>, eta0: f64) -> Result<T, DynamicsError> {
        let g = self.gamma(eta0)?;
        let tangent = g - c::<T>(to_f64(g));
        let slope = real
            .map(num_dual::Dual64::from)
            .gamma_at(num_dual::Dual64::new(eta0, 1.0))?
            .eps;
        Ok(if slope.is_finite() && slope != 0.0 {
            c::<T>(eta0) - tangent / c::<T>(slope)
        } else {
            c::<T>(eta0)
        })
    }

    /// Every zero of Γ on (0, L] ([`FlexibleArm::gamma_zeros`] of the real parts), lifted to
    /// the scalar type: with a dual model built by [`FlexibleArm::from_parameters`] the dual
    /// parts are the zeros' derivatives with respect to the parameters.
    ///
    /// # Errors
    /// Those of [`FlexibleArm::gamma`] and [`FlexibleArm::gamma_at`] at the zeros (none for zeros
    /// on the link).
    pub fn gamma_zeros_lifted(&self) -> Result<Vec<T>, DynamicsError> {
        let real = self.real_parts();
        real.gamma_zeros()?
            .into_iter()
            .map(|z| self.lift_gamma_zero(&real, z))
            .collect()
    }

    /// η* ([`FlexibleArm::eta_star`] of the real parts), lifted to the scalar type like
    /// [`FlexibleArm::gamma_zeros_lifted`]: dη*/dp = −(∂Γ/∂p)/(∂Γ/∂η) at η*.
    ///
    /// ```
    /// use flexarm_dynamics::{Arm, ArmParameters, FlexibleArm, Parameter};
    /// use num_dual::Dual64;
    /// let arm = Arm::de_luca_siciliano_1989()?;
    /// let p = ArmParameters::of(&arm).map(Dual64::from).seeded(Parameter::PayloadMass);
    /// let model = FlexibleArm::from_parameters(&p, 2, arm.basis())?;
    /// let eta_star = model.eta_star_lifted()?.expect("a zero on the link");
    /// println!("eta* = {} ft, d eta*/d M_L = {} ft/slug", eta_star.re, eta_star.eps);
    /// # Ok::<(), flexarm_dynamics::DynamicsError>(())
    /// ```
    ///
    /// # Errors
    /// As [`FlexibleArm::gamma_zeros_lifted`].
    pub fn eta_star_lifted(&self) -> Result<Option<T>, DynamicsError> {
        let real = self.real_parts();
        match real.eta_star()? {
            None => Ok(None),
            Some(z) => self.lift_gamma_zero(&real, z).map(Some),
        }
    }

    /// y(η) = θ + Φᵀ(η/L)δ/η (rad) at state x (paper §4).
    ///
    /// # Panics
    /// If `x` does not have 2m + 2 entries or `point` (of a model with another m) m.
    #[track_caller]
    pub fn output(&self, point: &LinkPoint<T>, x: &[T]) -> T {
        Self::assert_len("state", x.len(), self.state_dim());
        Self::assert_len("link point", point.phi_over_eta.len(), self.m);
        let m = self.m;
        x[0] + point
            .phi_over_eta
            .iter()
            .zip(&x[1..m + 1])
            .fold(T::zero(), |s, (p, d)| s + *p * *d)
    }

    /// ẏ(η) = θ̇ + Φᵀ(η/L)δ̇/η (rad/s) at state x.
    ///
    /// # Panics
    /// If `x` does not have 2m + 2 entries or `point` (of a model with another m) m.
    #[track_caller]
    pub fn output_rate(&self, point: &LinkPoint<T>, x: &[T]) -> T {
        Self::assert_len("state", x.len(), self.state_dim());
        Self::assert_len("link point", point.phi_over_eta.len(), self.m);
        let m = self.m;
        x[m + 1]
            + point
                .phi_over_eta
                .iter()
                .zip(&x[m + 2..])
                .fold(T::zero(), |s, (p, d)| s + *p * *d)
    }

    /// Γ(η) = 1 − Φᵀ(η/L) B₂₂⁻¹B₁₂ / η (paper §4) — also the determinant of the zero-dynamics
    /// inertia factor I − B₂₂⁻¹B₁₂Φᵀ/η (matrix determinant lemma). Γ(0) = 1.
    ///
    /// # Errors
    /// [`DynamicsError::PositionOutOfRange`] for η outside [0, L].
    pub fn gamma(&self, eta: f64) -> Result<T, DynamicsError> {
        let p = self.link_point(eta)?;
        Ok(T::one() - p.phi_over_eta.dot(&self.g))
    }

    /// End-point position p = R(θ)·[L, w(L)]ᵀ = (L cos θ − w_e sin θ, L sin θ + w_e cos θ)
    /// with w_e = Φ_eᵀδ (docs/ARCHITECTURE.md, §Conventions), at state x.
    ///
    /// # Panics
    /// If `x` does not have 2m + 2 entries.
    #[track_caller]
    pub fn tip_position(&self, x: &[T]) -> (T, T) {
        Self::assert_len("state", x.len(), self.state_dim());
        let w = self.tip_deflection_unchecked(&x[1..self.m + 1]);
        let (s, co) = (x[0].sin(), x[0].cos());
        (self.length * co - w * s, self.length * s + w * co)
    }

    /// Angular accelerations ÿ(η) = θ̈ + Φᵀ(η/L)δ̈/η of the points `etas` when the torque u is
    /// applied to the arm at rest (paper Fig. 14), from the forward dynamics. They equal
    /// u·d₁₁(0)·Γ(η), so they change sign exactly at the zeros of Γ.
    ///
    /// # Errors
    /// [`DynamicsError::PositionOutOfRange`] for an η outside [0, L].
    pub fn angular_acceleration_distribution(
        &self,
        u: T,
        etas: &[f64],
    ) -> Result<Vec<T>, DynamicsError> {
        let rest = vec![T::zero(); self.state_dim()];
        let acc = self.forward_dynamics(&rest, u);
        etas.iter()
            .map(|&eta| {
                let p = self.link_point(eta)?;
                Ok(acc.theta_ddot + p.phi_over_eta.dot(&acc.delta_ddot))
            })
            .collect()
    }
}

/// Grid steps between exact evaluations of the shapes in [`GammaScan`].
const SCAN_BLOCK: usize = 32;

/// Γ(η_i) at the grid points η_i = L·i/n of [`FlexibleArm::gamma_zeros`], in increasing i,
/// for its sign scan — with exactly the signs (and exact zeros) of [`FlexibleArm::gamma`] at
/// O(m) multiply-adds per point instead of m shape evaluations.
///
/// Every [`SCAN_BLOCK`] points the shapes are evaluated exactly (the anchor ξ_a); in between,
/// each φ_j solves φ⁗ = β_j⁴φ, so with x = β_j(ξ − ξ_a) ∈ [0, ~0.26],
/// φ_j = α cos x + b sin x + γ eˣ + δ e⁻ˣ, where α = (y₀ − y₂)/2, b = (y₁ − y₃)/2,
/// γ = (y₀ + y₁ + y₂ + y₃)/4, δ = (y₀ − y₁ + y₂ − y₃)/4 and y_k = φ_j⁽ᵏ⁾(ξ_a)/β_jᵏ (all O(1)),
/// with cos, sin, e^{±x} tabulated once per mode and offset. Relative to the scale
/// A = Σ_j |g_j|·4 max_k |y_k| / η of the terms of Σ_j g_jφ_j/η, this differs from the value
/// [`FlexibleArm::gamma`] computes by at most ~(10 + 2m + β_m/4)ε: a few ulps per shape
/// evaluation and per propagation, m ulps of summation order in each, and the ulp by which
/// η/L differs from i/n times φ' ≤ β_m max|y|. Wherever the approximation is within
/// (10⁻¹⁰ + 32(m + β_m)ε)(1 + A) of zero (or not finite) — more than ten times that bound —
/// Γ is recomputed exactly by [`FlexibleArm::gamma`].
/// Elsewhere the exact Γ has the approximation's sign and is not zero, so the scan takes the
/// same branches, and the roots are refined on exact Γ: the zeros are bit-identical.
struct GammaScan<'a> {
    model: &'a FlexibleArm<f64>,
    n: usize,
    /// cos x, sin x, eˣ, e⁻ˣ at x = kβ_j/n, index k·m + j, k < SCAN_BLOCK.
    tables: [Vec<f64>; 4],
    /// g_j·(α, b, γ, δ) of the current block.
    coef: [Vec<f64>; 4],
    /// Σ_j |g_j| · 4 max_k |y_k| of the current block (bounds every term of Σ g_j φ_j).
    bound: f64,
    /// Grid index of the current anchor (`usize::MAX` before the first).
    anchor: usize,
    /// Relative margin of the sign test (see [`GammaScan`]).
    tolerance: f64,
}

impl<'a> GammaScan<'a> {
    fn new(model: &'a FlexibleArm<f64>, n: usize) -> Self {
        let m = model.m;
        let betas: Vec<f64> = model.shapes().shapes().iter().map(|s| s.beta()).collect();
        let beta_max = betas.last().copied().unwrap_or(0.0);
        let mut tables = [(); 4].map(|_| Vec::with_capacity(SCAN_BLOCK * m));
        for k in 0..SCAN_BLOCK {
            for &b in &betas {
                let x = k as f64 * b / n as f64;
                let (sn, cs) = x.sin_cos();
                let e = x.exp();
                tables[0].push(cs);
                tables[1].push(sn);
                tables[2].push(e);
                tables[3].push(1.0 / e);
            }
        }
        Self {
            model,
            n,
            tables,
            coef: [(); 4].map(|_| vec![0.0; m]),
            bound: 0.0,
            anchor: usize::MAX,
            tolerance: 1e-10 + 32.0 * (m as f64 + beta_max) * f64::EPSILON,
        }
    }

    fn set_anchor(&mut self, a: usize) {
        let xi = a as f64 / self.n as f64;
        let g = &self.model.g;
        let mut bound = 0.0;
        for (j, shape) in self.model.shapes().shapes().iter().enumerate() {
            let b = shape.beta();
            let v = shape.eval(xi).expect("ξ = a/n lies in [0, 1]");
            let y = [
                v.value,
                v.slope / b,
                v.curvature / (b * b),
                v.shear / (b * b * b),
            ];
            let gj = g[j];
            self.coef[0][j] = gj * 0.5 * (y[0] - y[2]);
            self.coef[1][j] = gj * 0.5 * (y[1] - y[3]);
            self.coef[2][j] = gj * 0.25 * (y[0] + y[1] + y[2] + y[3]);
            self.coef[3][j] = gj * 0.25 * (y[0] - y[1] + y[2] - y[3]);
            let ymax = y.iter().fold(0.0f64, |s, v| s.max(v.abs()));
            bound += gj.abs() * 4.0 * ymax;
        }
        self.bound = bound;
        self.anchor = a;
    }

    /// Γ at grid index `i` ≥ 1 (η = `eta` = L·i/n), exact wherever its sign could be in
    /// doubt.
    fn value(&mut self, i: usize, eta: f64) -> f64 {
        let a = i - i % SCAN_BLOCK;
        if a != self.anchor {
            self.set_anchor(a);
        }
        let m = self.model.m;
        let row = (i - a) * m;
        let [c0, c1, c2, c3] = &self.coef;
        let [t0, t1, t2, t3] = &self.tables;
        let (t0, t1, t2, t3) = (
            &t0[row..row + m],
            &t1[row..row + m],
            &t2[row..row + m],
            &t3[row..row + m],
        );
        let mut sum = 0.0;
        for j in 0..m {
            sum += c0[j] * t0[j] + c1[j] * t1[j] + c2[j] * t2[j] + c3[j] * t3[j];
        }
        let approx = 1.0 - sum / eta;
        let tol = self.tolerance * (1.0 + self.bound / eta);
        if approx.is_finite() && approx.abs() >= tol {
            approx
        } else {
            self.model.gamma(eta).unwrap_or(f64::NAN)
        }
    }
}

impl FlexibleArm<f64> {
    /// All zeros of Γ(η) on (0, L] (length units), increasing: sign changes of Γ on a grid of
    /// 400(m + 1) points (Γ has at most ~m oscillations), each refined by Brent's method, plus
    /// η = L if Γ(L) = 0 exactly.
    ///
    /// The grid signs are those of [`FlexibleArm::gamma`], obtained at O(m) multiply-adds per
    /// point (the shapes are evaluated exactly every 32 points, see the source), and the roots
    /// are refined on [`FlexibleArm::gamma`] itself.
    ///
    /// # Errors
    /// None: the scan cannot fail (the `Result` is kept in the signature).
    pub fn gamma_zeros(&self) -> Result<Vec<f64>, DynamicsError> {
        Ok(self.scan_zeros(false))
    }

    /// The zeros of [`FlexibleArm::gamma_zeros`], or only the first one.
    fn scan_zeros(&self, first_only: bool) -> Vec<f64> {
        let l = self.arm().beam().length();
        let n = 400 * (self.m + 1);
        // NaN, not a panic, if rounding puts a grid point a hair beyond L: the sign test then
        // skips that point.
        let gamma = |eta: f64| self.gamma(eta).unwrap_or(f64::NAN);
        let mut scan = GammaScan::new(self, n);
        let mut zeros = Vec::new();
        let mut a = 0.0;
        let mut ga: f64 = 1.0;
        for i in 1..=n {
            let b = l * i as f64 / n as f64;
            let gb = scan.value(i, b);
            if gb == 0.0 {
                zeros.push(b);
            } else if ga != 0.0 && ga.signum() != gb.signum() {
                if let Some(z) = find_root_bracketed(gamma, a, b) {
                    zeros.push(z);
                }
            }
            if first_only && !zeros.is_empty() {
                break;
            }
            a = b;
            ga = gb;
        }
        zeros
    }

    /// η*: the first zero of Γ on (0, L] (paper §4), `None` if Γ has none. Inversion for
    /// points η ∈ [0, η*) has stable zero dynamics. The scan of [`FlexibleArm::gamma_zeros`]
    /// stops at the first zero.
    ///
    /// # Errors
    /// None, as [`FlexibleArm::gamma_zeros`].
    pub fn eta_star(&self) -> Result<Option<f64>, DynamicsError> {
        Ok(self.scan_zeros(true).first().copied())
    }
}
