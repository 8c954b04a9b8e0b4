//! Sets of mode shapes (a modal basis) and their dimensionless modal integrals.

use crate::error::non_finite;
use crate::{Beam, ModeShape, ModesError, Scalar, ShapeValues, frequency_roots, lift_root, to_f64};
use std::fmt;
use std::str::FromStr;

/// Which boundary conditions the assumed modes satisfy (paper §2: clamped-free modes "in the
/// presence of a tip payload", or the clamped-mass modes of the frequency equation).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum ModeBasis {
    /// Payload in the boundary conditions: the shapes solve the frequency equation with the
    /// beam's own M and J. With the beam's payload, B22 is diagonal (orthogonality).
    #[default]
    ClampedMass,
    /// The M = J = 0 (cantilever) shapes, with the payload entering the model only through B;
    /// B22 then has off-diagonal payload terms.
    ClampedFree,
}

impl ModeBasis {
    /// The TOML / CLI spelling: `"clamped-mass"` or `"clamped-free"`.
    pub fn as_str(&self) -> &'static str {
        match self {
            ModeBasis::ClampedMass => "clamped-mass",
            ModeBasis::ClampedFree => "clamped-free",
        }
    }
}

impl fmt::Display for ModeBasis {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Error of parsing a [`ModeBasis`] from a string other than the two spellings.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown mode basis `{0}` (expected `clamped-mass` or `clamped-free`)")]
pub struct UnknownBasis(pub String);

impl FromStr for ModeBasis {
    type Err = UnknownBasis;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "clamped-mass" => Ok(ModeBasis::ClampedMass),
            "clamped-free" => Ok(ModeBasis::ClampedFree),
            other => Err(UnknownBasis(other.to_string())),
        }
    }
}

/// The first n normalized shapes of one clamped-mass eigenproblem (dimensionless payload
/// M₀, J₀) with their tip values and modal integrals, all in closed form.
///
/// The integrals use only φ'''' = β⁴φ and the clamp φ(0) = φ'(0) = 0 (integration by parts),
/// never the tip conditions, so they are the exact integrals of the evaluated shapes and the
/// orthogonality relations remain a genuine check (tip values at ξ = 1):
/// * ∫₀¹ φ_i² dξ = 1 (normalization),
/// * ∫₀¹ φ_iφ_j dξ = (φ_i'''φ_j − φ_i''φ_j' − φ_j'''φ_i + φ_j''φ_i')/(β_i⁴ − β_j⁴), i ≠ j;
///   with the tip conditions this is −(M₀ φ_ie φ_je + J₀ φ'_ie φ'_je),
/// * ∫₀¹ (φ_i'')² dξ = β_i⁴ − φ_i'''φ_i + φ_i''φ_i' (and ∫φ_i''φ_j'' = 0 for i ≠ j by
///   orthogonality),
/// * ∫₀¹ ξ φ_i dξ = (φ_i'''(1) − φ_i''(1) + φ_i''(0))/β_i⁴.
///
/// Generic over the scalar (f64 by default). Built from payload ratios in a dual-number type,
/// the roots are found in f64 and lifted ([`crate::lift_root`]) and every shape, tip value and
/// integral carries its derivatives with respect to whatever the ratios were seeded with (the
/// formulas above are differentiated exactly, no finite differences).
#[derive(Debug, Clone, PartialEq)]
pub struct ModeShapes<T = f64> {
    mass_ratio: T,
    inertia_ratio: T,
    shapes: Vec<ModeShape<T>>,
    tips: Vec<ShapeValues<T>>,
    first_moments: Vec<T>,
    curvature_integrals: Vec<T>,
}

impl ModeShapes<f64> {
    /// The first `n` shapes for dimensionless payload M₀ = `mass_ratio`, J₀ = `inertia_ratio`
    /// (`n = 0` gives an empty set: the rigid arm).
    ///
    /// # Errors
    /// Those of [`frequency_roots`] ([`ModesError::TooManyModes`] beyond
    /// [`crate::MAX_MODES`], before any allocation), and [`ModesError::NonFinite`] naming the
    /// mode and quantity if any β, shape coefficient, tip or clamp value, first moment or
    /// curvature integral is not finite (payload ratios too extreme for f64).
    pub fn new(n: usize, mass_ratio: f64, inertia_ratio: f64) -> Result<Self, ModesError> {
        Self::lifted(n, mass_ratio, inertia_ratio)
    }
}

impl<T: Scalar> ModeShapes<T> {
    /// [`ModeShapes::new`] for payload ratios in any scalar type: the roots are those of
    /// [`frequency_roots`] for the real parts of the ratios, lifted to `T` by
    /// [`crate::lift_root`], and the shapes and integrals are computed in `T` (for f64 this is
    /// [`ModeShapes::new`]).
    ///
    /// # Errors
    /// Those of [`frequency_roots`] ([`ModesError::TooManyModes`] beyond
    /// [`crate::MAX_MODES`], before any allocation), and [`ModesError::NonFinite`] naming the
    /// mode and quantity if any β, shape coefficient, tip or clamp value, first moment or
    /// curvature integral is not finite (payload ratios too extreme for f64).
    ///
    /// ```
    /// use flexarm_modes::ModeShapes;
    /// use num_dual::Dual64;
    /// // dβ₁/dM at M = 1, J = 0 (seed the mass ratio), against a central difference.
    /// let dual = ModeShapes::lifted(1, Dual64::new(1.0, 1.0), Dual64::from(0.0))?;
    /// let beta = |m: f64| ModeShapes::new(1, m, 0.0).map(|s| s.betas()[0]);
    /// let fd = (beta(1.0 + 1e-6)? - beta(1.0 - 1e-6)?) / 2e-6;
    /// assert!((dual.betas()[0].eps - fd).abs() < 1e-8);
    /// # Ok::<(), flexarm_modes::ModesError>(())
    /// ```
    pub fn lifted(n: usize, mass_ratio: T, inertia_ratio: T) -> Result<Self, ModesError> {
        let (m, j) = (to_f64(mass_ratio), to_f64(inertia_ratio));
        let betas = frequency_roots(n, m, j)?;
        let mut shapes = Vec::with_capacity(n);
        let mut tips = Vec::with_capacity(n);
        let mut first_moments = Vec::with_capacity(n);
        let mut curvature_integrals = Vec::with_capacity(n);
        for (i, &b) in betas.iter().enumerate() {
            let which = || format!("mode {}", i + 1);
            if !b.is_finite() {
                return Err(non_finite(format!("beta of {}", which()), b, m, j));
            }
            let beta = lift_root(b, mass_ratio, inertia_ratio);
            let s = ModeShape::from_root(beta, mass_ratio, inertia_ratio);
            s.check_finite(&which(), m, j)?;
            let t = s.tip();
            let b4 = s.beta().powi(4);
            let first_moment = (t.shear - t.curvature + s.root().curvature) / b4;
            let curvature_integral = b4 - t.shear * t.value + t.curvature * t.slope;
            for (what, v) in [
                ("first moment", first_moment),
                ("curvature integral", curvature_integral),
            ] {
                if !(to_f64(v).is_finite() && nalgebra::ComplexField::is_finite(&v)) {
                    return Err(non_finite(
                        format!("{what} of {}", which()),
                        to_f64(v),
                        m,
                        j,
                    ));
                }
            }
            shapes.push(s);
            tips.push(t);
            first_moments.push(first_moment);
            curvature_integrals.push(curvature_integral);
        }
        Ok(Self {
            mass_ratio,
            inertia_ratio,
            shapes,
            tips,
            first_moments,
            curvature_integrals,
        })
    }

    /// The set with every stored number converted by `f`: an f64 set in another scalar type
    /// (`cast`, e.g. a model in f32 or a dual model whose basis does not depend on the
    /// parameters), or a dual set's real parts (`to_f64`).
    pub fn map<S: Scalar>(&self, f: impl Fn(T) -> S + Copy) -> ModeShapes<S> {
        ModeShapes {
            mass_ratio: f(self.mass_ratio),
            inertia_ratio: f(self.inertia_ratio),
            shapes: self.shapes.iter().map(|s| s.map(f)).collect(),
            tips: self.tips.iter().map(|t| t.map(f)).collect(),
            first_moments: self.first_moments.iter().map(|&x| f(x)).collect(),
            curvature_integrals: self.curvature_integrals.iter().map(|&x| f(x)).collect(),
        }
    }

    /// Number of shapes.
    pub fn len(&self) -> usize {
        self.shapes.len()
    }
    /// True for the empty (rigid-arm) set.
    pub fn is_empty(&self) -> bool {
        self.shapes.is_empty()
    }
    /// The dimensionless payload mass M₀ the shapes were computed for.
    pub fn mass_ratio(&self) -> T {
        self.mass_ratio
    }
    /// The dimensionless payload inertia J₀ the shapes were computed for.
    pub fn inertia_ratio(&self) -> T {
        self.inertia_ratio
    }
    /// The shapes, in increasing β.
    pub fn shapes(&self) -> &[ModeShape<T>] {
        &self.shapes
    }
    /// The roots β_i.
    pub fn betas(&self) -> Vec<T> {
        self.shapes.iter().map(ModeShape::beta).collect()
    }
    /// φ_ie = φ_i(1) (paper §2, Φ_e).
    pub fn tip_values(&self) -> Vec<T> {
        self.tips.iter().map(|t| t.value).collect()
    }
    /// φ'_ie = dφ_i/dξ at ξ = 1 (paper §2, Φ'_e; the physical slope is φ'_ie/L).
    pub fn tip_slopes(&self) -> Vec<T> {
        self.tips.iter().map(|t| t.slope).collect()
    }
    /// ∫₀¹ ξ φ_i dξ (so that σ_i = ρAL² times this, paper §2).
    pub fn first_moments(&self) -> &[T] {
        &self.first_moments
    }
    /// ∫₀¹ (φ_i'')² dξ (so that k_i = EI/L³ times this, paper §2).
    pub fn curvature_integrals(&self) -> &[T] {
        &self.curvature_integrals
    }
    /// ∫₀¹ φ_iφ_j dξ for zero-based indices below [`ModeShapes::len`].
    ///
    /// # Panics
    /// If an index is out of range, like slice indexing.
    pub fn mass_integral(&self, i: usize, j: usize) -> T {
        let (a, b) = (self.tips[i], self.tips[j]);
        if i == j {
            return T::one();
        }
        let (bi, bj) = (self.shapes[i].beta().powi(4), self.shapes[j].beta().powi(4));
        (a.shear * b.value - a.curvature * b.slope - b.shear * a.value + b.curvature * a.slope)
            / (bi - bj)
    }
    /// ∫₀¹ φ_i''φ_j'' dξ for zero-based indices below [`ModeShapes::len`]: diagonal by
    /// orthogonality.
    ///
    /// # Panics
    /// If an index is out of range, like slice indexing.
    pub fn stiffness_integral(&self, i: usize, j: usize) -> T {
        let n = self.len();
        assert!(
            i < n && j < n,
            "mode index ({i}, {j}) out of range for {n} modes"
        );
        if i == j {
            self.curvature_integrals[i]
        } else {
            T::zero()
        }
    }
    /// Deflection Σ φ_i(ξ) δ_i and its ξ-derivatives at ξ ∈ [0, 1] for modal amplitudes
    /// `delta` (which must have [`ModeShapes::len`] entries).
    ///
    /// # Errors
    /// [`ModesError::InvalidParameter`] if `delta` does not have [`ModeShapes::len`] entries,
    /// [`ModesError::PositionOutOfRange`] for ξ outside [0, 1].
    pub fn deflection(&self, xi: f64, delta: &[T]) -> Result<ShapeValues<T>, ModesError> {
        if delta.len() != self.len() {
            return Err(ModesError::InvalidParameter {
                field: "delta.len",
                value: delta.len() as f64,
                reason: "must equal the number of modes",
            });
        }
        if !(0.0..=1.0).contains(&xi) {
            return Err(ModesError::PositionOutOfRange { xi });
        }
        let zero = T::zero();
        let mut w = ShapeValues {
            value: zero,
            slope: zero,
            curvature: zero,
            shear: zero,
        };
        for (s, &d) in self.shapes.iter().zip(delta) {
            let v = s.eval_unchecked(xi);
            w.value += v.value * d;
            w.slope += v.slope * d;
            w.curvature += v.curvature * d;
            w.shear += v.shear * d;
        }
        Ok(w)
    }
}

impl ModeShapes<f64> {
    /// The first `n` shapes of `basis` for `beam`: clamped-mass uses the beam's M and J,
    /// clamped-free uses M = J = 0.
    ///
    /// # Errors
    /// As [`ModeShapes::new`].
    pub fn for_beam(beam: &Beam, basis: ModeBasis, n: usize) -> Result<Self, ModesError> {
        match basis {
            ModeBasis::ClampedMass => Self::new(n, beam.mass_ratio(), beam.inertia_ratio()),
            ModeBasis::ClampedFree => Self::new(n, 0.0, 0.0),
        }
    }
}
