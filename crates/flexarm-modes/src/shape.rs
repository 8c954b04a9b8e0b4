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
use crate::ModesError;

/// β below which the Krylov–Duncan series form is used (see the module docs).
pub const EXPONENTIAL_FORM_MIN_BETA: f64 = 2.0;

/// φ and its first three derivatives with respect to ξ = η/L at one point.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ShapeValues {
    /// φ(ξ).
    pub value: f64,
    /// dφ/dξ (the physical slope is this divided by L).
    pub slope: f64,
    /// d²φ/dξ².
    pub curvature: f64,
    /// d³φ/dξ³.
    pub shear: f64,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Form {
    /// φ = A U(βξ) + B V(βξ).
    KrylovDuncan { a: f64, b: f64 },
    /// φ = a u(ξ) + d v(ξ).
    Exponential { a: f64, d: f64 },
}

/// One normalized mode shape of the clamped-mass beam: φ'''' = β⁴φ on (0, 1) with
/// φ(0) = φ'(0) = 0, φ''(1) = Jβ⁴φ'(1), φ'''(1) = −Mβ⁴φ(1) (paper §2).
///
/// Normalization: ∫₀¹ φ² dξ = 1. Sign convention: φ(1) > 0 (the tip moves in the positive
/// direction); in the degenerate case φ(1) = 0 to round-off, φ'(1) > 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModeShape {
    beta: f64,
    form: Form,
}

/// Krylov–Duncan functions (S, T, U, V)(x) = ((cosh+cos)/2, (sinh+sin)/2, (cosh−cos)/2,
/// (sinh−sin)/2) from their Taylor series Σ x^{4k+r}/(4k+r)!, r = 0..3 (all terms positive for
/// x ≥ 0, so no cancellation; used for 0 ≤ x ≤ 2). Each sum is accurate to full relative
/// precision: the series stops only once every function has its leading term and the next term
/// is below 10⁻¹⁸ of the smallest sum, V ≈ x³/6 (stopping relative to S ≈ 1 instead, as this
/// did before, dropped U and V entirely for x ≲ 10⁻⁹, i.e. payload ratios M ≳ 10³⁶).
fn krylov_duncan(x: f64) -> [f64; 4] {
    let mut sums = [0.0; 4];
    let mut term = 1.0;
    for n in 0..64usize {
        sums[n % 4] += term;
        term *= x / (n as f64 + 1.0);
        if n >= 3 && term <= 1e-18 * sums[3] {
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
fn krylov_duncan_norm2(beta: f64, c1: f64, c2: f64) -> f64 {
    // The non-zero coefficients (n, aₙ), n = 2, 3, 6, 7, …
    let mut a = [(0usize, 0.0f64); 20];
    let mut count = 0;
    let mut term = 1.0; // βⁿ/n!
    for n in 0..4 * a.len() / 2 {
        match n % 4 {
            2 => a[count] = (n, c1 * term),
            3 => a[count] = (n, c2 * term),
            _ => {}
        }
        if n % 4 >= 2 {
            count += 1;
            if n % 4 == 3 && term < 1e-19 * beta * beta {
                break;
            }
        }
        term *= beta / (n as f64 + 1.0);
    }
    let a = &a[..count];
    // Σᵢⱼ aᵢaⱼ/(nᵢ + nⱼ + 1), gathered by power nᵢ + nⱼ so each power is divided once.
    let mut by_power = [0.0; 80];
    for (k, &(ni, ai)) in a.iter().enumerate() {
        by_power[2 * ni] += ai * ai;
        for &(nj, aj) in &a[..k] {
            by_power[ni + nj] += 2.0 * ai * aj;
        }
    }
    let top = 2 * a.last().map_or(0, |x| x.0);
    (4..=top).map(|s| by_power[s] / (s as f64 + 1.0)).sum()
}

/// (u_k, v_k)(ξ) = (d^k u/dξ^k, d^k v/dξ^k)/β^k, k = 0..3, of the exponential form.
fn exponential_basis(beta: f64, xi: f64) -> ([f64; 4], [f64; 4]) {
    let x = beta * xi;
    let (s, c) = x.sin_cos();
    let em = (-x).exp(); // e^{−βξ}
    let e1 = (-beta).exp(); // e^{−β}
    let ep = (-(beta - x)).exp(); // e^{−β(1−ξ)}
    let u = [s - c + em, c + s - em, c - s + em, -c - s - em];
    let v = [
        ep + e1 * em - 2.0 * e1 * c,
        ep - e1 * em + 2.0 * e1 * s,
        ep + e1 * em + 2.0 * e1 * c,
        ep - e1 * em - 2.0 * e1 * s,
    ];
    (u, v)
}

/// The scaled derivatives (φ_k = φ^{(k)}/β^k) of the two basis functions of the chosen form.
fn basis(beta: f64, xi: f64) -> ([f64; 4], [f64; 4]) {
    if beta >= EXPONENTIAL_FORM_MIN_BETA {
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
/// shared between the two conditions instead of landing on one.
fn null_vector(row1: [f64; 2], row2: [f64; 2]) -> (f64, f64) {
    let unit = |r: [f64; 2]| {
        let n = r[0].hypot(r[1]);
        if n > 0.0 {
            [r[0] / n, r[1] / n]
        } else {
            [0.0, 0.0]
        }
    };
    let (u1, u2) = (unit(row1), unit(row2));
    let s = if u1[0] * u2[0] + u1[1] * u2[1] >= 0.0 {
        1.0
    } else {
        -1.0
    };
    let w = [u1[0] + s * u2[0], u1[1] + s * u2[1]];
    if w[0] == 0.0 && w[1] == 0.0 {
        (1.0, 0.0)
    } else {
        (w[1], -w[0])
    }
}

impl ModeShape {
    /// The mode shape for a root `beta` of the frequency equation with dimensionless payload
    /// M = `mass_ratio`, J = `inertia_ratio` (see [`crate::frequency_roots`]).
    ///
    /// `beta` must be a root for the result to satisfy all four boundary conditions; the tip
    /// conditions then hold to round-off. Errors on non-finite or non-positive `beta`, or
    /// negative / non-finite ratios, and with [`ModesError::NonFinite`] if the shape's
    /// coefficients or its tip or clamp values are not finite (ratios too extreme for f64).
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

    /// [`ModesError::NonFinite`] unless the coefficients and the tip and clamp values are all
    /// finite; `which` names the mode in the message (e.g. `mode 3`).
    pub(crate) fn check_finite(&self, which: &str, m: f64, j: f64) -> Result<(), ModesError> {
        let (c1, c2) = match self.form {
            Form::KrylovDuncan { a, b } => (a, b),
            Form::Exponential { a, d } => (a, d),
        };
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
            if !v.is_finite() {
                return Err(non_finite(format!("{what} of {which}"), v, m, j));
            }
        }
        Ok(())
    }

    pub(crate) fn from_root(beta: f64, m: f64, j: f64) -> Self {
        let (p, q) = basis(beta, 1.0);
        let jb3 = j * beta.powi(3);
        let mb = m * beta;
        // φ''(1) − Jβ⁴φ'(1) = 0 and φ'''(1) + Mβ⁴φ(1) = 0, divided by β² and β³.
        let row1 = [p[2] - jb3 * p[1], q[2] - jb3 * q[1]];
        let row2 = [p[3] + mb * p[0], q[3] + mb * q[0]];
        let (c1, c2) = null_vector(row1, row2);
        let tip = |k: usize| c1 * p[k] + c2 * q[k];
        let norm2 = if beta >= EXPONENTIAL_FORM_MIN_BETA {
            // ∫₀¹ φ² dξ in closed form, from d/dξ[ξ(β⁴φ² − 2φ'φ''' + φ''²) + 3φφ''' − φ'φ''] = 4β⁴φ²
            // and φ(0) = φ'(0) = 0; all terms are bounded in the exponential form.
            (tip(0).powi(2) - 2.0 * tip(1) * tip(3) + tip(2).powi(2)) / 4.0
                + (3.0 * tip(0) * tip(3) - tip(1) * tip(2)) / (4.0 * beta)
        } else {
            // Small β: the closed form cancels (terms O(1), result O(β⁴)); the power series
            // of φ² integrates term by term instead.
            krylov_duncan_norm2(beta, c1, c2)
        };
        let tip_value = tip(0);
        let tip_slope = tip(1);
        let scale_sign = if tip_value.abs() > 1e-12 * tip_slope.abs() {
            tip_value.signum()
        } else {
            tip_slope.signum()
        };
        let s = scale_sign / norm2.sqrt();
        let form = if beta >= EXPONENTIAL_FORM_MIN_BETA {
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
    pub fn beta(&self) -> f64 {
        self.beta
    }

    /// φ, φ', φ'', φ''' (derivatives in ξ) at ξ ∈ [0, 1]; errors outside [0, 1].
    pub fn eval(&self, xi: f64) -> Result<ShapeValues, ModesError> {
        if !(0.0..=1.0).contains(&xi) {
            return Err(ModesError::PositionOutOfRange { xi });
        }
        Ok(self.eval_unchecked(xi))
    }

    /// φ(ξ) at ξ ∈ [0, 1]; errors outside [0, 1].
    pub fn value(&self, xi: f64) -> Result<f64, ModesError> {
        self.eval(xi).map(|v| v.value)
    }

    /// [`ModeShape::eval`] without the range check, for callers that validated ξ once.
    pub(crate) fn eval_unchecked(&self, xi: f64) -> ShapeValues {
        let (p, q) = basis(self.beta, xi);
        let (c1, c2) = match self.form {
            Form::KrylovDuncan { a, b } => (a, b),
            Form::Exponential { a, d } => (a, d),
        };
        let b = self.beta;
        ShapeValues {
            value: c1 * p[0] + c2 * q[0],
            slope: b * (c1 * p[1] + c2 * q[1]),
            curvature: b * b * (c1 * p[2] + c2 * q[2]),
            shear: b * b * b * (c1 * p[3] + c2 * q[3]),
        }
    }

    /// Values at the tip ξ = 1: φ_e = φ(1), φ'_e = dφ/dξ(1), … (paper §2).
    pub fn tip(&self) -> ShapeValues {
        self.eval_unchecked(1.0)
    }

    /// Values at the clamp ξ = 0 (φ and φ' vanish; φ''(0) is the root curvature).
    pub fn root(&self) -> ShapeValues {
        self.eval_unchecked(0.0)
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
