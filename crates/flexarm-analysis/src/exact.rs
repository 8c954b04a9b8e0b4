//! The exact transfer functions of the linearized Euler–Bernoulli link (see the crate docs
//! for the derivation).

use crate::AnalysisError;
use flexarm_modes::{Beam, find_root_bracketed, frequency_equation_scaled};
use nalgebra::{Complex, Matrix4, Vector4};

type C = Complex<f64>;

/// |λ| below which the Krylov–Duncan power series form is used (above it the bounded
/// exponential form); see [`ExactArm`].
pub const SERIES_FORM_MAX_LAMBDA: f64 = 2.0;

/// The step (in λ = βL, or in k = |λ| on the real axis) of the sign scans of
/// [`ExactArm::poles`] and [`ExactArm::zeros`]. Roots of the scanned functions are
/// asymptotically π (poles, imaginary-axis zeros) or √2·π·L/η (real-axis zeros) apart.
pub const SCAN_STEP: f64 = std::f64::consts::PI / 128.0;

/// The first scan point (λ, or k): every scanned function is bounded away from zero below it.
const SCAN_START: f64 = 1e-3;

/// The largest λ = √(ω/Ω₀) (or k = √(σ/Ω₀)) the scans of [`ExactArm::poles`] and
/// [`ExactArm::zeros`] accept: 4·10⁴, about 1.6·10⁶ grid points of [`SCAN_STEP`] and 1.3·10⁴
/// roots per axis (a few seconds). A bound above it is refused
/// ([`AnalysisError::ScanRange`]) instead of a scan that would not end (a bound of 1e308
/// rad/s, or ρA = 1e300, asked for λ ≈ 1e154). Against an independent evaluation of the
/// characteristic determinants in 60 and more digits (`scripts/exact_zeros/`), the tests
/// check every pole and zero of the benchmark at η = 0.9 ft up to λ ≈ 4300
/// (`tests/analysis/fixtures/exact_zeros.json`, 1e−13 relative); a one-off run of the same
/// scripts found the poles and imaginary-axis zeros exact to 7e−16 up to λ = 8000 and in
/// windows near λ = 1.5·10⁴ and 4.6·10⁴ (the f64 scans do not lose accuracy with λ there).
pub const MAX_SCAN_LAMBDA: f64 = 4.0e4;

/// The largest decay exponent k·ξ/√2 (ξ = η/L) up to which [`ExactArm::zeros`] scans the real
/// axis: 690. There φ(ξ) ~ e^{−kξ/√2}, and beyond about 708 that value is no longer a normal
/// f64, so the scanned function turns into rounding noise: in a one-off run of the independent
/// evaluation of `scripts/exact_zeros/` (the arms of its `arms.py`) the benchmark's real-axis
/// zeros at η = 0.9 ft were exact up to k ≈ 4460 (kξ/√2 = 710), off by 5e−8 relative at 726
/// and followed by hundreds of spurious roots per true one; the same held at k·ξ/√2 ≈ 725 for
/// ξ = 0.45 and ξ = 1 and for a ten times heavier payload. A bound whose real-axis scan would
/// pass 690 is refused ([`AnalysisError::ScanRange`]); the tests check every real-axis zero up
/// to it at η = 0.9 ft.
pub const MAX_REAL_AXIS_DECAY: f64 = 690.0;

/// An output of the linearized arm, driven by the hub torque τ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Output {
    /// The hub angle θ: G_θ(s) = θ/τ.
    Hub,
    /// The angle y(η) = θ + w(η)/η of the link point at distance η, 0 < η ≤ L, seen from the
    /// hub: G_y(s; η).
    Point(f64),
    /// The tip displacement L·θ + w(L): G_tip(s) = L·G_y(s; L).
    Tip,
}

impl Output {
    /// The output y(η) of the link point η ≥ 0: [`Output::Hub`] at η = 0 (where y = θ),
    /// [`Output::Point`] otherwise.
    pub fn link_point(eta: f64) -> Self {
        if eta == 0.0 {
            Output::Hub
        } else {
            Output::Point(eta)
        }
    }
}

/// Zeros of a transfer function on the two axes (the zeros are symmetric: each ω gives the
/// pair ±iω, each σ the pair ±σ).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Zeros {
    /// ω > 0 (rad/s) with G(±iω) = 0, increasing.
    pub imaginary_axis: Vec<f64>,
    /// σ > 0 (1/s) with G(±σ) = 0, increasing.
    pub real_axis: Vec<f64>,
}

impl Zeros {
    /// The zeros in the closed upper-right quadrant as complex numbers: iω for every
    /// imaginary-axis zero, then σ for every real-axis zero (their mirror images −iω, −σ are
    /// zeros too).
    pub fn as_complex(&self) -> Vec<Complex<f64>> {
        self.imaginary_axis
            .iter()
            .map(|&w| Complex::new(0.0, w))
            .chain(self.real_axis.iter().map(|&s| Complex::new(s, 0.0)))
            .collect()
    }
}

/// The solution φ(ξ; λ) of the hub-driven boundary-value problem (crate docs, eq. (3)).
#[derive(Debug, Clone, Copy)]
enum Solution {
    /// φ = g₁ + a g₂ + b g₃ (Krylov–Duncan series, |λ| < [`SERIES_FORM_MAX_LAMBDA`]), with
    /// a = a_num/det, b = b_num/det kept as fractions so that the transfer functions stay
    /// finite where the clamped-mass determinant det vanishes (the zeros of G_θ); the
    /// quotients are taken only where φ itself is wanted.
    Series { z: C, det: C, a_num: C, b_num: C },
    /// φ = Σ c_j v_j(ξ) with the bounded exponentials v_j.
    Exponential {
        m1: C,
        m2: C,
        lambda: C,
        c: Vector4<C>,
    },
}

/// g_r(ξ; z) = Σ_k z^k ξ^{4k+r}/(4k+r)!, r = 0..3 (entire in z, real for real z).
fn g_series(z: C, xi: f64) -> [C; 4] {
    let w = z * xi.powi(4);
    let mut out = [C::new(0.0, 0.0); 4];
    for (r, o) in out.iter_mut().enumerate() {
        let mut fact = 1.0;
        for i in 1..=r {
            fact *= i as f64;
        }
        let mut term = C::new(xi.powi(r as i32) / fact, 0.0);
        let mut sum = term;
        for k in 0..40 {
            let n = (4 * k + r) as f64;
            term *= w / ((n + 1.0) * (n + 2.0) * (n + 3.0) * (n + 4.0));
            sum += term;
            if term.norm() < 1e-18 * sum.norm() {
                break;
            }
        }
        *o = sum;
    }
    out
}

/// The bounded exponential basis at ξ: values v_j(ξ) and derivative factors d_j (so that
/// v_j^{(k)} = λ^k d_j^k v_j): v = (e^{−m₁ξ}, e^{−m₁(1−ξ)}, e^{−m₂ξ}, e^{−m₂(1−ξ)}).
fn exp_basis(m1: C, m2: C, lambda: C, xi: f64) -> ([C; 4], [C; 4]) {
    let v = [
        (-m1 * xi).exp(),
        (-m1 * (1.0 - xi)).exp(),
        (-m2 * xi).exp(),
        (-m2 * (1.0 - xi)).exp(),
    ];
    let d = [-m1 / lambda, m1 / lambda, -m2 / lambda, m2 / lambda];
    (v, d)
}

impl Solution {
    fn new(lambda: C, mass: f64, inertia: f64) -> Self {
        let z = lambda * lambda * lambda * lambda;
        if lambda.norm() < SERIES_FORM_MAX_LAMBDA {
            let [g0, g1, g2, g3] = g_series(z, 1.0);
            let (m, j) = (mass, inertia);
            let q11 = g0 - z * j * g1;
            let q12 = g1 - z * j * g2;
            let q21 = z * (g3 + g2 * m);
            let q22 = g0 + z * m * g3;
            let r2 = z * (g3 - g0 * j);
            let r3 = z * (g2 + g1 * m);
            let det = q11 * q22 - q12 * q21;
            let a_num = -r2 * q22 + r3 * q12;
            let b_num = -q11 * r3 + q21 * r2;
            return Self::Series {
                z,
                det,
                a_num,
                b_num,
            };
        }
        let flip = |mu: C| if mu.re >= 0.0 { mu } else { -mu };
        let m1 = flip(lambda);
        let m2 = flip(C::new(0.0, 1.0) * lambda);
        let (v0, d0) = exp_basis(m1, m2, lambda, 0.0);
        let (v1, d1) = exp_basis(m1, m2, lambda, 1.0);
        let l3 = lambda * lambda * lambda;
        let mut mat = Matrix4::<C>::zeros();
        for jj in 0..4 {
            mat[(0, jj)] = v0[jj];
            mat[(1, jj)] = d0[jj] * v0[jj];
            mat[(2, jj)] = (d1[jj] * d1[jj] - l3 * inertia * d1[jj]) * v1[jj];
            mat[(3, jj)] = (d1[jj] * d1[jj] * d1[jj] + lambda * mass) * v1[jj];
        }
        let rhs = Vector4::new(
            C::new(0.0, 0.0),
            lambda.inv(),
            C::new(0.0, 0.0),
            C::new(0.0, 0.0),
        );
        let c = mat
            .lu()
            .solve(&rhs)
            .unwrap_or_else(|| Vector4::from_element(C::new(f64::NAN, f64::NAN)));
        Self::Exponential { m1, m2, lambda, c }
    }

    /// φ''(0)/λ⁴ (= a/z).
    fn curvature_over_z(&self) -> C {
        match *self {
            Self::Series { z, det, a_num, .. } => {
                if z.norm() == 0.0 {
                    // The limit z → 0 of a/z (crate docs).
                    C::new(f64::NAN, 0.0)
                } else {
                    a_num / det / z
                }
            }
            Self::Exponential { m1, m2, lambda, c } => {
                let (v, d) = exp_basis(m1, m2, lambda, 0.0);
                let s: C = (0..4).map(|j| c[j] * d[j] * d[j] * v[j]).sum();
                s / (lambda * lambda)
            }
        }
    }

    /// (N, D) with 1/(λ⁴(ι + φ''(0)/λ⁴)) = N/D and, for a point ξ, φ(ξ)/(λ⁴(ι + φ''(0)/λ⁴))
    /// = N/D: the factors of the transfer functions without a division by the clamped-mass
    /// determinant in the series form (at its zeros, the clamped-mass frequencies, G_θ is 0
    /// and G_y finite; dividing first would give 0/0 there).
    fn transfer_ratio(&self, iota: f64, xi: Option<f64>) -> (C, C) {
        match *self {
            Self::Series {
                z,
                det,
                a_num,
                b_num,
                ..
            } => {
                let num = match xi {
                    None => det,
                    Some(xi) => {
                        let g = g_series(z, xi);
                        det * g[1] + a_num * g[2] + b_num * g[3]
                    }
                };
                (num, a_num + z * iota * det)
            }
            Self::Exponential { lambda, .. } => {
                let z = lambda * lambda * lambda * lambda;
                let den = z * (self.curvature_over_z() + iota);
                (xi.map_or(C::new(1.0, 0.0), |xi| self.value(xi)), den)
            }
        }
    }

    /// φ(ξ).
    fn value(&self, xi: f64) -> C {
        match *self {
            Self::Series {
                z,
                det,
                a_num,
                b_num,
            } => {
                let g = g_series(z, xi);
                g[1] + a_num / det * g[2] + b_num / det * g[3]
            }
            Self::Exponential { m1, m2, lambda, c } if lambda.norm() * xi < 1.0 => {
                // Near the hub Σ c_j v_j(ξ) = O(ξ) would cancel terms of order 1/|λ|; the
                // same φ is g₁ + φ''(0) g₂ + φ'''(0) g₃ exactly (the solution with φ(0) = 0,
                // φ'(0) = 1 is fixed by φ''(0), φ'''(0)), with the series for |λ|ξ < 1.
                let (v, d) = exp_basis(m1, m2, lambda, 0.0);
                let l2 = lambda * lambda;
                let a: C = (0..4).map(|j| c[j] * d[j] * d[j] * v[j]).sum::<C>() * l2;
                let b: C =
                    (0..4).map(|j| c[j] * d[j] * d[j] * d[j] * v[j]).sum::<C>() * l2 * lambda;
                let g = g_series(l2 * l2, xi);
                g[1] + a * g[2] + b * g[3]
            }
            Self::Exponential { m1, m2, lambda, c } => {
                let (v, _) = exp_basis(m1, m2, lambda, xi);
                (0..4).map(|j| c[j] * v[j]).sum()
            }
        }
    }
}

/// The exact (infinite-dimensional) linearized one-link flexible arm: a uniform
/// Euler–Bernoulli link (EI, ρA, L) clamped to a hub of inertia I₀ and carrying a tip payload
/// (M_L, J_L), driven by the hub torque τ.
///
/// Equations (w is the deflection in the rotating frame, w(0) = w'(0) = 0; ' = ∂/∂x):
///
/// * hub: I₀ θ̈ = τ + EI w''(0, t);
/// * link: ρA (x θ̈ + ẅ) + EI w'''' = 0 on 0 < x < L;
/// * tip: EI w'''(L) = M_L (L θ̈ + ẅ(L)), −EI w''(L) = J_L (θ̈ + ẇ'(L)).
///
/// In the Laplace domain the absolute displacement u = xθ + w solves EI u'''' + ρA s² u = 0
/// with u(0) = 0, u'(0) = θ, so u(x) = θ·L·φ(x/L; λ) with λ⁴ = −ρA s² L⁴/EI and φ the
/// solution of φ'''' = λ⁴φ, φ(0) = 0, φ'(0) = 1, φ''(1) = Jλ⁴φ'(1), φ'''(1) = −Mλ⁴φ(1)
/// (M = M_L/(ρAL), J = J_L/(ρAL³), the ratios of the clamped-mass frequency equation of
/// `flexarm-modes`). The transfer functions are
///
/// G_θ(s) = −(L/EI) / (λ⁴ (ι + φ''(0)/λ⁴)), ι = I₀/(ρAL³),
/// G_y(s; η) = G_θ(s) · φ(η/L)/(η/L), G_tip(s) = L · φ(1) · G_θ(s).
///
/// φ is evaluated in one of two exact, stable forms: for |λ| < [`SERIES_FORM_MAX_LAMBDA`]
/// φ = g₁ + a g₂ + b g₃ with the Krylov–Duncan series g_r(ξ) = Σ z^k ξ^{4k+r}/(4k+r)!
/// (z = λ⁴); otherwise φ = Σ c_j v_j with the bounded exponentials e^{−m ξ}, e^{−m(1−ξ)}
/// (m = ±λ, ±iλ with Re m ≥ 0), whose coefficients solve a 4 × 4 complex system (no cosh of
/// a large argument ever appears).
///
/// **Structural damping** ([`ExactArm::with_kelvin_voigt`]): a Kelvin–Voigt link, bending
/// moment EI(w'' + c ẇ''), replaces EI by EI(1 + c s) in all of the above (λ⁴ = −ρA s² L⁴ /
/// (EI(1 + cs)), the hub and tip conditions unchanged in form), so the same formulas hold with
/// a complex rigidity. Its assumed-mode equivalent is the stiffness-proportional damping
/// F = cK (modal damping ratios ζ_i = cω_i/2), not the f_i = c√k_i of
/// `flexarm_dynamics::Arm::modal_damping`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExactArm {
    beam: Beam,
    hub_inertia: f64,
    iota: f64,
    /// Kelvin–Voigt coefficient c (s); 0 for the undamped link.
    kelvin_voigt: f64,
}

impl ExactArm {
    /// The arm with link `beam` and hub inertia I₀ = `hub_inertia` ≥ 0 (I₀ = 0 gives the
    /// pinned-free link).
    ///
    /// # Errors
    /// [`AnalysisError::HubInertia`] for negative or non-finite I₀,
    /// [`AnalysisError::HubInertiaRatio`] if I₀/(ρAL³) overflows.
    pub fn new(beam: Beam, hub_inertia: f64) -> Result<Self, AnalysisError> {
        if !(hub_inertia.is_finite() && hub_inertia >= 0.0) {
            return Err(AnalysisError::HubInertia { value: hub_inertia });
        }
        let iota = hub_inertia / (3.0 * beam.link_inertia());
        if !iota.is_finite() {
            return Err(AnalysisError::HubInertiaRatio { value: iota });
        }
        Ok(Self {
            beam,
            hub_inertia,
            iota,
            kelvin_voigt: 0.0,
        })
    }

    /// A copy with Kelvin–Voigt structural damping of coefficient `c` (s, ≥ 0; see
    /// [`ExactArm`]): the bending moment is EI(w'' + c ẇ''). The poles and zeros then leave the
    /// axes: see [`ExactArm::damped_poles`] and [`ExactArm::damped_zeros`].
    ///
    /// ```
    /// use flexarm_analysis::{ExactArm, Output};
    /// let arm = ExactArm::de_luca_siciliano_1989()?.with_kelvin_voigt(1e-3)?;
    /// // The tip's real zero pair ±52.2 1/s becomes +53.59 and −50.86 1/s.
    /// let zeros = arm.damped_zeros(Output::Tip, 100.0)?;
    /// assert_eq!(zeros.len(), 2);
    /// assert!((zeros[0].re + 50.862).abs() < 1e-3 && (zeros[1].re - 53.588).abs() < 1e-3);
    /// # Ok::<(), flexarm_analysis::AnalysisError>(())
    /// ```
    ///
    /// # Errors
    /// [`AnalysisError::KelvinVoigt`] for negative or non-finite `c`.
    pub fn with_kelvin_voigt(&self, c: f64) -> Result<Self, AnalysisError> {
        if !(c.is_finite() && c >= 0.0) {
            return Err(AnalysisError::KelvinVoigt { value: c });
        }
        Ok(Self {
            kelvin_voigt: c,
            ..*self
        })
    }

    /// The Kelvin–Voigt coefficient c (s); 0 for the undamped link.
    pub fn kelvin_voigt(&self) -> f64 {
        self.kelvin_voigt
    }

    /// [`ExactArm::new`] from raw beam parameters (validated by [`Beam::new`]).
    ///
    /// # Errors
    /// [`AnalysisError::Beam`] from [`Beam::new`], and those of [`ExactArm::new`].
    pub fn from_parameters(
        parameters: flexarm_modes::BeamParameters,
        hub_inertia: f64,
    ) -> Result<Self, AnalysisError> {
        Self::new(Beam::new(parameters)?, hub_inertia)
    }

    /// The paper's benchmark arm: [`Beam::de_luca_siciliano_1989`] with I₀ = 1 slug·ft².
    ///
    /// # Errors
    /// Those of [`Beam::de_luca_siciliano_1989`] and [`ExactArm::new`] (none for these values).
    pub fn de_luca_siciliano_1989() -> Result<Self, AnalysisError> {
        Self::new(Beam::de_luca_siciliano_1989()?, 1.0)
    }

    /// The link.
    pub fn beam(&self) -> &Beam {
        &self.beam
    }

    /// The hub inertia I₀.
    pub fn hub_inertia(&self) -> f64 {
        self.hub_inertia
    }

    /// The total inertia about the hub J_tot = I₀ + ρAL³/3 + M_L L² + J_L, with which
    /// G_θ(s) ≈ 1/(J_tot s²) as s → 0.
    pub fn total_inertia(&self) -> f64 {
        let b = &self.beam;
        self.hub_inertia
            + b.link_inertia()
            + b.payload_mass() * b.length().powi(2)
            + b.payload_inertia()
    }

    /// λ with λ⁴ = −ρA s² L⁴/EI: λ = √(−i s/Ω₀), Ω₀ = √(EI/(ρAL⁴)) (so λ = βL = √(ω/Ω₀)
    /// on s = iω, ω > 0).
    /// With Kelvin–Voigt damping λ⁴ = −(s/Ω₀)²/(1 + cs), λ = (λ⁴)^{1/4} (any fourth root:
    /// φ depends on λ⁴ only).
    fn lambda(&self, s: C) -> C {
        let undamped = (C::new(0.0, -1.0) * s / self.beam.frequency_scale()).sqrt();
        if self.kelvin_voigt == 0.0 {
            undamped
        } else {
            let z = undamped * undamped * undamped * undamped / (1.0 + self.kelvin_voigt * s);
            z.sqrt().sqrt()
        }
    }

    fn solve(&self, lambda: C) -> Solution {
        Solution::new(lambda, self.beam.mass_ratio(), self.beam.inertia_ratio())
    }

    /// ξ = η/L of an output (None for the hub), checked.
    fn point(&self, output: Output) -> Result<Option<f64>, AnalysisError> {
        let l = self.beam.length();
        match output {
            Output::Hub => Ok(None),
            Output::Tip => Ok(Some(1.0)),
            Output::Point(eta) => {
                if eta.is_finite() && eta > 0.0 && eta <= l {
                    Ok(Some(eta / l))
                } else {
                    Err(AnalysisError::Point { eta, length: l })
                }
            }
        }
    }

    /// The transfer function from τ to `output` at the Laplace variable `s` (see
    /// [`ExactArm`] for the formulas). s = 0 is the double rigid-body pole (the value is not
    /// finite there).
    ///
    /// # Errors
    /// [`AnalysisError::Point`] for η outside (0, L], [`AnalysisError::NonFiniteS`].
    pub fn transfer(&self, output: Output, s: Complex<f64>) -> Result<Complex<f64>, AnalysisError> {
        if !(s.re.is_finite() && s.im.is_finite()) {
            return Err(AnalysisError::NonFiniteS { re: s.re, im: s.im });
        }
        let xi = self.point(output)?;
        let b = &self.beam;
        let lambda = self.lambda(s);
        let sol = self.solve(lambda);
        let (num, den) = sol.transfer_ratio(self.iota, xi);
        let rigidity = b.flexural_rigidity() * (1.0 + self.kelvin_voigt * s);
        let g = -b.length() / rigidity * num / den;
        Ok(match (output, xi) {
            (Output::Tip, _) => g * b.length(),
            (_, Some(xi)) => g / xi,
            (_, None) => g,
        })
    }

    /// The real characteristic function of the poles on s = iω, as a function of λ = βL > 0:
    /// p(λ) = (ι + φ''(0)/λ⁴) · F̂(λ), with F̂ the scaled clamped-mass frequency equation
    /// [`frequency_equation_scaled`] (F̂ = 2Δ_c/(cosh λ (1 + Mλ + Jλ³ + MJλ⁴)), Δ_c the
    /// determinant of the tip conditions, so F̂ cancels the poles of φ''(0) and p is a
    /// positive multiple of the entire denominator of G_θ).
    pub fn pole_function(&self, lambda: f64) -> f64 {
        let sol = self.solve(C::new(lambda, 0.0));
        let f =
            frequency_equation_scaled(lambda, self.beam.mass_ratio(), self.beam.inertia_ratio());
        (sol.curvature_over_z().re + self.iota) * f
    }

    /// The real function whose sign changes are the imaginary-axis zeros s = ±iω of the
    /// numerator of G_y(·; η = ξL), as a function of λ = √(ω/Ω₀): λ·φ(ξ; λ)/ξ·F̂(λ) (F̂ as in
    /// [`ExactArm::pole_function`]). For `xi` = None (the hub output) it is F̂ alone: the
    /// zeros of G_θ are the clamped-mass natural frequencies.
    pub fn zero_function_imaginary(&self, xi: Option<f64>, lambda: f64) -> f64 {
        let f =
            frequency_equation_scaled(lambda, self.beam.mass_ratio(), self.beam.inertia_ratio());
        match xi {
            None => f,
            Some(xi) => lambda * self.solve(C::new(lambda, 0.0)).value(xi).re / xi * f,
        }
    }

    /// The real function whose sign changes are the real-axis zeros s = ±σ of G_y(·; η = ξL),
    /// as a function of k = √(σ/Ω₀) (λ = k e^{−iπ/4}): k·φ(ξ)/ξ·e^{kξ/√2} (φ decays like
    /// e^{−kξ/√2} from the hub; the positive factor keeps the function of order one). On the
    /// real axis the clamped-mass determinant has no zero (no real eigenvalue s of a
    /// conservative system), so no F̂ factor is needed.
    pub fn zero_function_real(&self, xi: f64, k: f64) -> f64 {
        let lambda = C::from_polar(k, -std::f64::consts::FRAC_PI_4);
        let phi = self.solve(lambda).value(xi).re;
        let grow = (k * xi * std::f64::consts::FRAC_1_SQRT_2).min(700.0).exp();
        k * phi / xi * grow
    }

    /// The axis scans assume the undamped (conservative) link.
    fn check_undamped(&self, what: &'static str) -> Result<(), AnalysisError> {
        if self.kelvin_voigt == 0.0 {
            Ok(())
        } else {
            Err(AnalysisError::Damped {
                what,
                kelvin_voigt: self.kelvin_voigt,
            })
        }
    }

    /// The scans' top λ = √(ω/Ω₀) for a bound `max_frequency` (checked finite and > 0),
    /// refused beyond [`MAX_SCAN_LAMBDA`].
    fn scan_top(&self, max_frequency: f64) -> Result<f64, AnalysisError> {
        let w0 = self.beam.frequency_scale();
        let top = (max_frequency / w0).sqrt();
        if top.is_finite() && top <= MAX_SCAN_LAMBDA {
            Ok(top)
        } else {
            Err(AnalysisError::ScanRange {
                value: max_frequency,
                limit: MAX_SCAN_LAMBDA * MAX_SCAN_LAMBDA * w0,
                what: "pole and zero scans",
            })
        }
    }

    pub(crate) fn check_bound(max_frequency: f64) -> Result<(), AnalysisError> {
        if max_frequency.is_finite() && max_frequency > 0.0 {
            Ok(())
        } else {
            Err(AnalysisError::FrequencyBound {
                value: max_frequency,
            })
        }
    }

    /// The free-hub natural frequencies ω_i (rad/s), 0 < ω_i ≤ `max_frequency`, increasing:
    /// the undamped poles ±iω_i of G_θ besides the double rigid pole at s = 0.
    ///
    /// Method: [`ExactArm::pole_function`] is scanned in λ = √(ω/Ω₀) from 10⁻³ with step
    /// [`SCAN_STEP`] and every sign change refined by Brent's method (a root of even
    /// multiplicity would not be found).
    ///
    /// # Errors
    /// [`AnalysisError::FrequencyBound`] for a bound that is not finite and > 0,
    /// [`AnalysisError::ScanRange`] for one with λ beyond [`MAX_SCAN_LAMBDA`],
    /// [`AnalysisError::Damped`] for a Kelvin–Voigt-damped arm (see [`ExactArm::damped_poles`]).
    pub fn poles(&self, max_frequency: f64) -> Result<Vec<f64>, AnalysisError> {
        Self::check_bound(max_frequency)?;
        self.check_undamped("poles")?;
        let w0 = self.beam.frequency_scale();
        let top = self.scan_top(max_frequency)?;
        let roots = scan_roots(|l| self.pole_function(l), top, SCAN_STEP);
        Ok(roots.into_iter().map(|l| l * l * w0).collect())
    }

    /// The zeros of the transfer function to `output` with |s| ≤ `max_frequency`: on the
    /// imaginary axis (ω, scanned in λ = √(ω/Ω₀) with [`ExactArm::zero_function_imaginary`])
    /// and on the real axis (σ, scanned in k = √(σ/Ω₀) with [`ExactArm::zero_function_real`]),
    /// with the same step and refinement as [`ExactArm::poles`]. G_θ has no real-axis zero
    /// (its numerator is the clamped-mass determinant); G_tip has the zeros of G_y(·; L).
    ///
    /// # Errors
    /// [`AnalysisError::Point`], [`AnalysisError::FrequencyBound`],
    /// [`AnalysisError::ScanRange`] for a bound with λ beyond [`MAX_SCAN_LAMBDA`] or, for a
    /// link point, a real-axis scan beyond [`MAX_REAL_AXIS_DECAY`].
    pub fn zeros(&self, output: Output, max_frequency: f64) -> Result<Zeros, AnalysisError> {
        self.zeros_to(output, max_frequency, max_frequency)
    }

    /// [`ExactArm::zeros`] with the imaginary axis scanned to `imaginary` (ω, rad/s) and the
    /// real axis to `real` (σ, rad/s); the errors name the bound that is out of range.
    pub(crate) fn zeros_to(
        &self,
        output: Output,
        imaginary: f64,
        real: f64,
    ) -> Result<Zeros, AnalysisError> {
        Self::check_bound(imaginary)?;
        Self::check_bound(real)?;
        self.check_undamped("zeros")?;
        let xi = self.point(output)?;
        let w0 = self.beam.frequency_scale();
        let top = self.scan_top(imaginary)?;
        let imaginary_axis = scan_roots(|l| self.zero_function_imaginary(xi, l), top, SCAN_STEP)
            .into_iter()
            .map(|l| l * l * w0)
            .collect();
        let real_axis = match xi {
            None => Vec::new(),
            Some(xi) => {
                let top = self.scan_top(real)?;
                let k_max = MAX_REAL_AXIS_DECAY * std::f64::consts::SQRT_2 / xi;
                if top > k_max {
                    return Err(AnalysisError::ScanRange {
                        value: real,
                        limit: k_max * k_max * w0,
                        what: "real-axis zero scan",
                    });
                }
                scan_roots(|k| self.zero_function_real(xi, k), top, SCAN_STEP)
                    .into_iter()
                    .map(|k| k * k * w0)
                    .collect()
            }
        };
        Ok(Zeros {
            imaginary_axis,
            real_axis,
        })
    }
}

/// The sign changes of `f` on the grid SCAN_START, SCAN_START + h, … ≤ `top`, each refined by
/// Brent's method (a grid value exactly 0 is a root).
pub(crate) fn scan_roots(f: impl Fn(f64) -> f64, top: f64, h: f64) -> Vec<f64> {
    let mut roots = Vec::new();
    let mut a = SCAN_START;
    let mut fa = f(a);
    let mut k = 1usize;
    while a < top {
        let b = (SCAN_START + k as f64 * h).min(top);
        k += 1;
        let fb = f(b);
        if fb == 0.0 {
            roots.push(b);
        } else if fa != 0.0 && fa.signum() != fb.signum() && !fa.is_nan() && !fb.is_nan() {
            if let Some(r) = find_root_bracketed(&f, a, b) {
                roots.push(r);
            }
        }
        a = b;
        fa = fb;
    }
    roots
}
