//! Numerically stable clamped-mass mode shapes φ(ξ) and their derivatives.
//!
//! The textbook form φ = C₁(sin βξ − sinh βξ) + C₂(cos βξ − cosh βξ) needs C₁ ≈ −C₂ to
//! cancel a growing cosh βξ ≈ e^{βξ}/2, and loses about β/ln 10 digits: every digit is gone by
//! β ≈ 35 in f64. We therefore evaluate one of two exact rewritings of the same function:
//!
//! * β ≥ [`EXPONENTIAL_FORM_MIN_BETA`]: φ = a·u(ξ) + d·v(ξ) with the bounded functions
//!   u = sin βξ − cos βξ + e^{−βξ} and v = e^{−β(1−ξ)} + e^{−β} e^{−βξ} − 2e^{−β} cos βξ,
//!   which satisfy φ(0) = φ'(0) = 0 identically; no term exceeds a few units for any β, so mode
//!   100 is evaluated as accurately as mode 1.
//! * small β: φ = A·U(βξ) + B·V(βξ) with the Krylov–Duncan functions U = (cosh − cos)/2,
//!   V = (sinh − sin)/2 summed from their all-positive Taylor series (no cancellation, exact
//!   for tiny β where the exponential form would lose ~2 log₁₀(1/β) digits).
//!
//! In both forms the coefficients come from the two tip conditions of §2 of the paper,
//! φ''(1) = Jβ⁴ φ'(1) and φ'''(1) = −Mβ⁴ φ(1), written as the 2 × 2 system Q(β)·c = 0.

use crate::error::non_finite;
use crate::{ModesError, Scalar, cast, to_f64};

/// β below which the Krylov–Duncan series form is used (see the module docs).
pub const EXPONENTIAL_FORM_MIN_BETA: f64 = 2.0;

/// φ and its first three derivatives with respect to ξ = η/L at one point, in the scalar type
/// `T` (f64 by default; dual numbers carry the derivatives with respect to the parameters).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ShapeValues<T = f64> {
    /// φ(ξ).
    pub value: T,
    /// dφ/dξ (the physical slope is this divided by L).
    pub slope: T,
    /// d²φ/dξ².
    pub curvature: T,
    /// d³φ/dξ³.
    pub shear: T,
}

impl<T: Copy> ShapeValues<T> {
    /// The values converted entry by entry with `f` (e.g. [`crate::to_f64`] or
    /// [`crate::cast`]).
    pub fn map<S>(&self, f: impl Fn(T) -> S) -> ShapeValues<S> {
        ShapeValues {
            value: f(self.value),
            slope: f(self.slope),
            curvature: f(self.curvature),
            shear: f(self.shear),
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Form<T> {
    /// φ = A U(βξ) + B V(βξ).
    KrylovDuncan { a: T, b: T },
    /// φ = a u(ξ) + d v(ξ).
    Exponential { a: T, d: T },
}

impl<T: Copy> Form<T> {
    fn coefficients(&self) -> (T, T) {
        match *self {
            Form::KrylovDuncan { a, b } => (a, b),
            Form::Exponential { a, d } => (a, d),
        }
    }
}

/// One normalized mode shape of the clamped-mass beam: φ'''' = β⁴φ on (0, 1) with
/// φ(0) = φ'(0) = 0, φ''(1) = Jβ⁴φ'(1), φ'''(1) = −Mβ⁴φ(1) (paper §2).
///
/// Normalization: ∫₀¹ φ² dξ = 1. Sign convention: φ(1) > 0 (the tip moves in the positive
/// direction); in the degenerate case φ(1) = 0 to round-off, φ'(1) > 0.
///
/// Generic over the scalar (f64 by default): a shape in a dual-number type (built by
/// [`crate::ModeShapes::new`] from dual payload ratios, its β lifted by [`crate::lift_root`])
/// carries the derivatives of its coefficients, values and integrals with respect to the
/// parameters. Which of the two evaluation forms is used, where a series stops and the sign
/// convention are decided on the real parts, so the real part of a dual shape is the f64 shape
/// to round-off (not bit for bit: a dual type may evaluate e.g. βⁿ by another sequence of
/// operations).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModeShape<T = f64> {
    beta: T,
    form: Form<T>,
}

/// Krylov–Duncan functions (S, T, U, V)(x) = ((cosh+cos)/2, (sinh+sin)/2, (cosh−cos)/2,
/// (sinh−sin)/2) from their Taylor series Σ x^{4k+r}/(4k+r)!, r = 0..3 (all terms positive for
/// x ≥ 0, so no cancellation; used for 0 ≤ x ≤ 2). Each sum is accurate to full relative
/// precision: the series stops only once every function has its leading term and the next term
/// is below 10⁻¹⁸ of the smallest sum, V ≈ x³/6 (stopping relative to S ≈ 1 instead, as this
/// did before, dropped U and V entirely for x ≲ 10⁻⁹, i.e. payload ratios M ≳ 10³⁶).
fn krylov_duncan<T: Scalar>(x: T) -> [T; 4] {
    let mut sums = [T::zero(); 4];
    let mut term = T::one();
    for n in 0..64usize {
        sums[n % 4] += term;
        term *= x / cast::<T>(n as f64 + 1.0);
        if n >= 3 && to_f64(term) <= 1e-18 * to_f64(sums[3]) {
            break;
        }
    }
    sums
}

/// ∫₀¹ φ(ξ)² dξ for φ = c₁U(βξ) + c₂V(βξ), β < [`EXPONENTIAL_FORM_MIN_BETA`], from the power
/// series φ = Σ aₙξⁿ with aₙ = c₁βⁿ/n! (n ≡ 2 mod 4) and c₂βⁿ/n! (n ≡ 3 mod 4), integrated term
/// by term: ∫φ² = Σ_s (Σ_{i+j=s} aᵢaⱼ)/(s + 1).
///
/// Exact to round-off (the series is truncated where βⁿ/n! < 10⁻¹⁹ of its leading term, n ≤ 31
/// for β < 2) and some forty times cheaper than the Gauss–Legendre rule it replaces, which
/// evaluated the Krylov–Duncan series at 40 nodes: this norm is evaluated for every candidate
/// payload of the benchmark identification.
fn krylov_duncan_norm2<T: Scalar>(beta: T, c1: T, c2: T) -> T {
    // The non-zero coefficients (n, aₙ), n = 2, 3, 6, 7, …
    let mut a = [(0usize, T::zero()); 20];
    let mut count = 0;
    let mut term = T::one(); // βⁿ/n!
    let b2 = to_f64(beta) * to_f64(beta);
    for n in 0..4 * a.len() / 2 {
        match n % 4 {
            2 => a[count] = (n, c1 * term),
            3 => a[count] = (n, c2 * term),
            _ => {}
        }
        if n % 4 >= 2 {
            count += 1;
            if n % 4 == 3 && to_f64(term) < 1e-19 * b2 {
                break;
            }
        }
        term *= beta / cast::<T>(n as f64 + 1.0);
    }
    let a = &a[..count];
    // Σᵢⱼ aᵢaⱼ/(nᵢ + nⱼ + 1), gathered by power nᵢ + nⱼ so each power is divided once.
    let mut by_power = [T::zero(); 80];
    let two: T = cast(2.0);
    for (k, &(ni, ai)) in a.iter().enumerate() {
        by_power[2 * ni] += ai * ai;
        for &(nj, aj) in &a[..k] {
            by_power[ni + nj] += two * ai * aj;
        }
    }
    let top = 2 * a.last().map_or(0, |x| x.0);
    let mut sum = T::zero();
    for (s, &p) in by_power.iter().enumerate().take(top + 1).skip(4) {
        sum += p / cast::<T>(s as f64 + 1.0);
    }
    sum
}

/// (u_k, v_k)(ξ) = (d^k u/dξ^k, d^k v/dξ^k)/β^k, k = 0..3, of the exponential form.
fn exponential_basis<T: Scalar>(beta: T, xi: T) -> ([T; 4], [T; 4]) {
    let x = beta * xi;
    let (s, c) = x.sin_cos();
    let em = (-x).exp(); // e^{−βξ}
    let e1 = (-beta).exp(); // e^{−β}
    let ep = (-(beta - x)).exp(); // e^{−β(1−ξ)}
    let two: T = cast(2.0);
    let u = [s - c + em, c + s - em, c - s + em, -c - s - em];
    let v = [
        ep + e1 * em - two * e1 * c,
        ep - e1 * em + two * e1 * s,
        ep + e1 * em + two * e1 * c,
        ep - e1 * em - two * e1 * s,
    ];
    (u, v)
}

/// The scaled derivatives (φ_k = φ^{(k)}/β^k) of the two basis functions of the chosen form.
fn basis<T: Scalar>(beta: T, xi: T) -> ([T; 4], [T; 4]) {
    if to_f64(beta) >= EXPONENTIAL_FORM_MIN_BETA {
        exponential_basis(beta, xi)
    } else {
        // φ = A U + B V; U' = T, T' = S, S' = V, V' = U (derivatives in x = βξ).
        let [s, t, u, v] = krylov_duncan(beta * xi);
        ([u, t, s, v], [v, u, t, s])
    }
}

/// Null vector (c₁, c₂) of the (numerically) singular 2 × 2 tip-condition matrix.
///
/// Each row is scaled to unit length (so both boundary conditions count equally) and the null
/// vector is taken orthogonal to their signed mean: the residual of the root's last ulps is then
/// shared between the two conditions instead of landing on one. With a lifted root the matrix
/// is singular to first order in the dual parts too, so the dual parts of the result are those
/// of a null vector.
fn null_vector<T: Scalar>(row1: [T; 2], row2: [T; 2]) -> (T, T) {
    let unit = |r: [T; 2]| {
        let n = r[0].hypot(r[1]);
        if to_f64(n) > 0.0 {
            [r[0] / n, r[1] / n]
        } else {
            [T::zero(), T::zero()]
        }
    };
    let (u1, u2) = (unit(row1), unit(row2));
    let s = if to_f64(u1[0] * u2[0] + u1[1] * u2[1]) >= 0.0 {
        T::one()
    } else {
        -T::one()
    };
    let w = [u1[0] + s * u2[0], u1[1] + s * u2[1]];
    if to_f64(w[0]) == 0.0 && to_f64(w[1]) == 0.0 {
        (T::one(), T::zero())
    } else {
        (w[1], -w[0])
    }
}

impl ModeShape<f64> {
    /// The mode shape for a root `beta` of the frequency equation with dimensionless payload
    /// M = `mass_ratio`, J = `inertia_ratio` (see [`crate::frequency_roots`]).
    ///
    /// `beta` must be a root for the result to satisfy all four boundary conditions; the tip
    /// conditions then hold to round-off. Errors on non-finite or non-positive `beta`, or
    /// negative / non-finite ratios, and with [`ModesError::NonFinite`] if the shape's
    /// coefficients or its tip or clamp values are not finite (ratios too extreme for f64).
    ///
    /// # Errors
    /// [`ModesError::InvalidParameter`] for a non-finite or non-positive `beta` or a negative or
    /// non-finite ratio, [`ModesError::NonFinite`] as above.
    pub fn new(beta: f64, mass_ratio: f64, inertia_ratio: f64) -> Result<Self, ModesError> {
        if !(beta.is_finite() && beta > 0.0) {
            return Err(ModesError::InvalidParameter {
                field: "beta",
                value: beta,
                reason: "must be finite and > 0",
            });
        }
        for (field, value) in [("mass_ratio", mass_ratio), ("inertia_ratio", inertia_ratio)] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(ModesError::InvalidParameter {
                    field,
                    value,
                    reason: "must be finite and >= 0",
                });
            }
        }
        let shape = Self::from_root(beta, mass_ratio, inertia_ratio);
        shape.check_finite("mode", mass_ratio, inertia_ratio)?;
        Ok(shape)
    }
}

impl<T: Scalar> ModeShape<T> {
    /// [`ModesError::NonFinite`] unless the coefficients and the tip and clamp values are all
    /// finite (every part of a dual number); `which` names the mode in the message
    /// (e.g. `mode 3`).
    pub(crate) fn check_finite(&self, which: &str, m: f64, j: f64) -> Result<(), ModesError> {
        let (c1, c2) = self.form.coefficients();
        let (tip, root) = (self.tip(), self.root());
        for (what, v) in [
            ("shape coefficient", c1),
            ("shape coefficient", c2),
            ("tip value", tip.value),
            ("tip slope", tip.slope),
            ("tip curvature", tip.curvature),
            ("tip shear", tip.shear),
            ("root curvature", root.curvature),
            ("root shear", root.shear),
        ] {
            if !(to_f64(v).is_finite() && nalgebra::ComplexField::is_finite(&v)) {
                return Err(non_finite(format!("{what} of {which}"), to_f64(v), m, j));
            }
        }
        Ok(())
    }

    /// The normalized shape of the root `beta` (lifted to `T`, see [`crate::lift_root`]) for
    /// the payload ratios `m`, `j`; unchecked.
    pub(crate) fn from_root(beta: T, m: T, j: T) -> Self {
        let (p, q) = basis(beta, T::one());
        let jb3 = j * beta.powi(3);
        let mb = m * beta;
        // φ''(1) − Jβ⁴φ'(1) = 0 and φ'''(1) + Mβ⁴φ(1) = 0, divided by β² and β³.
        let row1 = [p[2] - jb3 * p[1], q[2] - jb3 * q[1]];
        let row2 = [p[3] + mb * p[0], q[3] + mb * q[0]];
        let (c1, c2) = null_vector(row1, row2);
        let tip = |k: usize| c1 * p[k] + c2 * q[k];
        let exponential = to_f64(beta) >= EXPONENTIAL_FORM_MIN_BETA;
        let norm2 = if exponential {
            // ∫₀¹ φ² dξ in closed form, from d/dξ[ξ(β⁴φ² − 2φ'φ''' + φ''²) + 3φφ''' − φ'φ''] = 4β⁴φ²
            // and φ(0) = φ'(0) = 0; all terms are bounded in the exponential form.
            let (two, three, four): (T, T, T) = (cast(2.0), cast(3.0), cast(4.0));
            (tip(0).powi(2) - two * tip(1) * tip(3) + tip(2).powi(2)) / four
                + (three * tip(0) * tip(3) - tip(1) * tip(2)) / (four * beta)
        } else {
            // Small β: the closed form cancels (terms O(1), result O(β⁴)); the power series
            // of φ² integrates term by term instead.
            krylov_duncan_norm2(beta, c1, c2)
        };
        let tip_value = to_f64(tip(0));
        let tip_slope = to_f64(tip(1));
        let scale_sign = if tip_value.abs() > 1e-12 * tip_slope.abs() {
            tip_value.signum()
        } else {
            tip_slope.signum()
        };
        let s = cast::<T>(scale_sign) / norm2.sqrt();
        let form = if exponential {
            Form::Exponential {
                a: s * c1,
                d: s * c2,
            }
        } else {
            Form::KrylovDuncan {
                a: s * c1,
                b: s * c2,
            }
        };
        Self { beta, form }
    }

    /// The frequency-equation root β of this mode.
    pub fn beta(&self) -> T {
        self.beta
    }

    /// φ, φ', φ'', φ''' (derivatives in ξ) at ξ ∈ [0, 1]; errors outside [0, 1].
    ///
    /// # Errors
    /// [`ModesError::PositionOutOfRange`] for ξ outside [0, 1].
    pub fn eval(&self, xi: f64) -> Result<ShapeValues<T>, ModesError> {
        if !(0.0..=1.0).contains(&xi) {
            return Err(ModesError::PositionOutOfRange { xi });
        }
        Ok(self.eval_unchecked(xi))
    }

    /// φ(ξ) at ξ ∈ [0, 1]; errors outside [0, 1].
    ///
    /// # Errors
    /// [`ModesError::PositionOutOfRange`] for ξ outside [0, 1].
    pub fn value(&self, xi: f64) -> Result<T, ModesError> {
        self.eval(xi).map(|v| v.value)
    }

    /// [`ModeShape::eval`] without the range check, for callers that validated ξ once.
    pub(crate) fn eval_unchecked(&self, xi: f64) -> ShapeValues<T> {
        self.eval_at(cast(xi))
    }

    /// φ, φ', φ'', φ''' at a position ξ given in the scalar type, so that a dual ξ carries the
    /// derivative with respect to the position (φ' is then the ξ-derivative of φ, which a
    /// test checks). ξ should lie in [0, 1]; it is not checked (the forms stay bounded there
    /// and grow outside).
    pub fn eval_at(&self, xi: T) -> ShapeValues<T> {
        let (p, q) = basis(self.beta, xi);
        let (c1, c2) = self.form.coefficients();
        let b = self.beta;
        ShapeValues {
            value: c1 * p[0] + c2 * q[0],
            slope: b * (c1 * p[1] + c2 * q[1]),
            curvature: b * b * (c1 * p[2] + c2 * q[2]),
            shear: b * b * b * (c1 * p[3] + c2 * q[3]),
        }
    }

    /// Values at the tip ξ = 1: φ_e = φ(1), φ'_e = dφ/dξ(1), … (paper §2).
    pub fn tip(&self) -> ShapeValues<T> {
        self.eval_unchecked(1.0)
    }

    /// Values at the clamp ξ = 0 (φ and φ' vanish; φ''(0) is the root curvature).
    pub fn root(&self) -> ShapeValues<T> {
        self.eval_unchecked(0.0)
    }

    /// The shape with its β and coefficients converted by `f` (a dual shape's real part with
    /// [`crate::to_f64`], or an f64 shape in another scalar type with [`crate::cast`]).
    pub fn map<S: Scalar>(&self, f: impl Fn(T) -> S) -> ModeShape<S> {
        ModeShape {
            beta: f(self.beta),
            form: match self.form {
                Form::KrylovDuncan { a, b } => Form::KrylovDuncan { a: f(a), b: f(b) },
                Form::Exponential { a, d } => Form::Exponential { a: f(a), d: f(d) },
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::quadrature;

    /// The term-by-term series norm against composite Gauss–Legendre quadrature of φ² (four
    /// 20-point panels, exact to round-off for these shapes), for β over the whole small-β
    /// range and coefficient pairs of both signs, including the near-cancelling combination
    /// of a heavy tip inertia (φ ∝ 3ξ² − 2ξ³).
    #[test]
    fn series_norm_matches_quadrature() {
        for &beta in &[1e-3, 0.05, 0.3, 0.9, 1.3, 1.875, 1.99] {
            let b = beta * beta * beta;
            let pairs = [
                (1.0, 0.0),
                (0.0, 1.0),
                (1.0, -1.0),
                (-0.7, 2.3),
                (3.0 / (beta * beta) * 2.0, -2.0 * 6.0 / b),
            ];
            for (c1, c2) in pairs {
                let series = krylov_duncan_norm2(beta, c1, c2);
                let quad = quadrature::integrate(
                    |xi| {
                        let [_, _, u, v] = krylov_duncan(beta * xi);
                        (c1 * u + c2 * v).powi(2)
                    },
                    0.0,
                    1.0,
                    4,
                );
                let rel = (series - quad).abs() / quad;
                assert!(
                    rel < 2e-14,
                    "β = {beta}, c = ({c1}, {c2}): {series} vs {quad}"
                );
            }
        }
    }
}
