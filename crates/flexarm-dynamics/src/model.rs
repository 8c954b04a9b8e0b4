//! The non-linear m-mode model of §2 of the paper:
//! B(δ) [θ̈; δ̈] + [n₁; n₂] + [0; Kδ + Fδ̇] = [u; 0].

use crate::{Arm, ArmParameters, DynamicsError, Scalar, to_f64};
use flexarm_modes::{ModeBasis, ModeShapes};
use nalgebra::{DMatrix, DVector};

/// The largest number of modes m a [`FlexibleArm`] accepts ([`DynamicsError::TooManyModes`]
/// beyond it). Construction allocates the dense m × m B₂₂ and [`FlexibleArm::gamma_zeros`] /
/// [`FlexibleArm::eta_star`] scan Γ on 400(m + 1) points (O(m²) work). At m = 1000, in
/// release on a shared 2-core machine: building the model of the benchmark arm takes 0.015 s,
/// η* 0.002 s (the scan stops at the first zero) and the full scan of `gamma_zeros` (the worst
/// case of η*, 1000 zeros refined) 1.5 s — so every one-off call on the model stays within a
/// few seconds. Assumed-mode models of practical use have m ≤ 20.
pub const MAX_MODEL_MODES: usize = 1000;

const PAYLOAD_KEYS: [&str; 4] = [
    "payload_mass",
    "payload_inertia",
    "length",
    "mass_per_length",
];

/// Every `[arm]` parameter of `arm` with its value.
fn arm_parameters(arm: &Arm) -> Vec<(&'static str, f64)> {
    let b = arm.beam();
    vec![
        ("length", b.length()),
        ("mass_per_length", b.mass_per_length()),
        ("flexural_rigidity", b.flexural_rigidity()),
        ("payload_mass", b.payload_mass()),
        ("payload_inertia", b.payload_inertia()),
        ("hub_inertia", arm.hub_inertia()),
        ("modal_damping", arm.modal_damping()),
    ]
}

/// True if `v` is finite in every part (real and dual).
fn finite<S: Scalar>(v: S) -> bool {
    to_f64(v).is_finite() && nalgebra::ComplexField::is_finite(&v)
}

/// [`DynamicsError::NonFinite`] for the first entry of `values` that is not finite (in the
/// computing type `S`, or after conversion to the model's type by `conv`); `quantity` is
/// suffixed with the index when there are several.
fn check_finite<S: Scalar, T: Scalar>(
    arm: &Arm,
    quantity: &str,
    values: &[S],
    keys: &[&'static str],
    conv: impl Fn(S) -> T,
) -> Result<(), DynamicsError> {
    let bad = values.iter().position(|&v| !finite(v) || !finite(conv(v)));
    match bad {
        None => Ok(()),
        Some(i) => Err(DynamicsError::NonFinite {
            quantity: if values.len() > 1 {
                format!("{quantity}[{i}]")
            } else {
                quantity.to_string()
            },
            value: to_f64(values[i]),
            requirement: "finite",
            keys: keys.to_vec(),
            parameters: arm_parameters(arm),
        }),
    }
}

/// The crate-wide conversion [`crate::cast`] under a short name for the formulas.
pub(crate) use crate::cast as c;

/// The assumed-mode model of a one-link flexible arm, generic over the scalar type (f32, f64,
/// dual numbers, …).
///
/// Generalized coordinates q = (θ, δ₁ … δ_m); the state is x = (θ, δ, θ̇, δ̇), 2m + 2 entries
/// in that order. Built by [`FlexibleArm::new`] or [`FlexibleArm::with_shapes`], the modes and
/// modal constants are computed in f64 and converted (a dual model then has zero derivative
/// parts in its constants); built by [`FlexibleArm::from_parameters`], every constant is computed
/// in the scalar type from the parameters, so a dual model carries its derivatives with respect
/// to them.
///
/// Inertia matrix (paper §2; φ' = dφ/dξ, tip slope φ'_e/L: docs/ARCHITECTURE.md, §Conventions):
/// * b₁₁(δ) = J₀ + J_L + M_L L² + I₀ + M_L (Φ_eᵀδ)², J₀ = ρAL³/3,
/// * b₁ⱼ = M_L L φ_je + J_L φ'_je/L + σ_j,
/// * B₂₂ = ρAL ∫φφᵀ dξ + M_L Φ_eΦ_eᵀ + J_L Φ'_eΦ'_eᵀ/L²  (in full; diagonal for the arm's own
///   clamped-mass modes by orthogonality).
///
/// B₁₂ and B₂₂ are constant and B₂₂ = D₀ + U C Uᵀ is diagonal plus rank two (U = [Φ_e, Φ'_e/L]),
/// so every solve with B costs O(m): see [`FlexibleArm::forward_dynamics`].
#[derive(Debug, Clone)]
pub struct FlexibleArm<T: Scalar> {
    arm: Arm,
    parameters: ArmParameters<T>,
    /// The f64 shapes (the real parts of `shapes_t` when that is present).
    shapes: ModeShapes,
    /// The shapes in `T`, when they depend on the parameters ([`FlexibleArm::from_parameters`]
    /// in the arm's own clamped-mass basis).
    shapes_t: Option<ModeShapes<T>>,
    pub(crate) m: usize,
    pub(crate) length: T,
    /// J₀ + J_L + M_L L² + I₀.
    pub(crate) b11_rigid: T,
    pub(crate) payload_mass: T,
    pub(crate) phi_e: DVector<T>,
    pub(crate) b12: DVector<T>,
    /// B₂₂ = D₀ + U C Uᵀ in parts, for O(m) solves.
    pub(crate) b22_parts: B22Parts<T>,
    /// g = B₂₂⁻¹B₁₂.
    pub(crate) g: DVector<T>,
    /// B₁₂ᵀB₂₂⁻¹B₁₂.
    pub(crate) b12_g: T,
    pub(crate) k: DVector<T>,
    pub(crate) f: DVector<T>,
    b22: DMatrix<T>,
}

/// [`DynamicsError::TooManyModes`] beyond [`MAX_MODEL_MODES`].
fn check_size(m: usize) -> Result<(), DynamicsError> {
    if m > MAX_MODEL_MODES {
        Err(DynamicsError::TooManyModes {
            requested: m,
            limit: MAX_MODEL_MODES,
        })
    } else {
        Ok(())
    }
}

impl<T: Scalar> FlexibleArm<T> {
    /// The model of `arm` in its own basis (clamped-mass modes of its own payload, or
    /// clamped-free modes).
    ///
    /// # Errors
    /// [`DynamicsError::TooManyModes`] beyond [`MAX_MODEL_MODES`] (before any
    /// allocation), those of the eigenproblem (`Modes`), and those of
    /// [`FlexibleArm::with_shapes`].
    pub fn new(arm: &Arm) -> Result<Self, DynamicsError> {
        check_size(arm.modes())?;
        let shapes = ModeShapes::for_beam(arm.beam(), arm.basis(), arm.modes())?;
        Self::with_shapes(arm, shapes)
    }

    /// The model of the physical `arm` expressed in given assumed-mode `shapes` — e.g. the
    /// shapes of a nominal arm, so that a plant with a different payload keeps the controller's
    /// meaning of δ (the paper's "mismatch between the actual and the assumed boundary
    /// conditions"). `shapes.len()` must equal `arm.modes()`.
    ///
    /// The constants are computed in f64 and then converted, so that low-precision scalars get
    /// the correctly rounded constants and the positive-definiteness test is exact.
    ///
    /// # Errors
    /// [`DynamicsError::TooManyModes`] beyond [`MAX_MODEL_MODES`],
    /// [`DynamicsError::DimensionMismatch`] for a basis of another size,
    /// [`DynamicsError::NonFinite`] naming the constant (Φ_e, Φ'_e/L, B₁₂, D₀, UᵀD₀⁻¹U, W, k,
    /// f, the dense B₂₂, b₁₁, g = B₂₂⁻¹B₁₂, B₁₂ᵀg) and the arm's parameters if any is not
    /// finite in f64 or in `T`, and [`DynamicsError::NotPositiveDefinite`] for a non-physical
    /// inertia matrix.
    pub fn with_shapes(arm: &Arm, shapes: ModeShapes) -> Result<Self, DynamicsError> {
        let shapes_s = shapes.clone();
        Self::build(&ArmParameters::of(arm), arm, shapes, shapes_s, None, c::<T>)
    }

    /// The model of the arm with parameters `p` (in the scalar type) and `modes` modes in
    /// `basis`, every modal constant computed in `T`: in the arm's own clamped-mass basis the
    /// roots β_i are found for the real parts and lifted ([`flexarm_modes::lift_root`]), and
    /// the shapes, their integrals, B₁₂, B₂₂, K, F, g = B₂₂⁻¹B₁₂ and everything derived from
    /// them (Γ(η), η*, the zero dynamics, the linearization) carry the derivatives of a dual
    /// `T`. In the clamped-free basis the shapes do not depend on the parameters. For f64 this
    /// is [`FlexibleArm::new`] of [`ArmParameters::arm`], bit for bit.
    ///
    /// # Errors
    /// Those of [`ArmParameters::arm`] (validation of the real parts, naming the
    /// `[arm]` key), and those of [`FlexibleArm::with_shapes`] (non-finite constants in any
    /// part of `T`).
    pub fn from_parameters(
        p: &ArmParameters<T>,
        modes: usize,
        basis: ModeBasis,
    ) -> Result<Self, DynamicsError> {
        check_size(modes)?;
        let arm = p.arm(modes, basis)?;
        match basis {
            ModeBasis::ClampedMass => {
                let shapes_t = ModeShapes::lifted(modes, p.mass_ratio(), p.inertia_ratio())?;
                let shapes = shapes_t.map(to_f64);
                Self::build(p, &arm, shapes, shapes_t.clone(), Some(shapes_t), |x| x)
            }
            ModeBasis::ClampedFree => {
                Self::with_parameters_in_shapes(p, basis, ModeShapes::new(modes, 0.0, 0.0)?)
            }
        }
    }

    /// The arm with parameters `p` (in the scalar type) expressed in fixed f64 `shapes` (a
    /// nominal arm's basis, as in [`FlexibleArm::with_shapes`]), every constant computed in
    /// `T`, so that a dual `T` gives the derivatives of the model with respect to the
    /// parameters with the basis held fixed. `shapes.len()` is the number of modes; `basis`
    /// only labels the arm ([`FlexibleArm::arm`]).
    ///
    /// # Errors
    /// As [`FlexibleArm::from_parameters`].
    pub fn with_parameters_in_shapes(
        p: &ArmParameters<T>,
        basis: ModeBasis,
        shapes: ModeShapes,
    ) -> Result<Self, DynamicsError> {
        let m = shapes.len();
        check_size(m)?;
        let arm = p.arm(m, basis)?;
        let shapes_t = shapes.map(c::<T>);
        Self::build(p, &arm, shapes, shapes_t.clone(), Some(shapes_t), |x| x)
    }

    /// The constants of the model computed in `S` from the parameters `p` and the shapes
    /// `shapes_s` (`shapes` in `S`), and stored in `T` through `conv`; `shapes_t` is kept for
    /// evaluations of the shapes in `T` (see [`FlexibleArm::shapes_in_scalar`]).
    fn build<S: Scalar>(
        p: &ArmParameters<S>,
        arm: &Arm,
        shapes: ModeShapes,
        shapes_s: ModeShapes<S>,
        shapes_t: Option<ModeShapes<T>>,
        conv: impl Fn(S) -> T + Copy,
    ) -> Result<Self, DynamicsError> {
        let m = arm.modes();
        check_size(m)?;
        if shapes.len() != m {
            return Err(DynamicsError::DimensionMismatch {
                what: "shapes",
                expected: m,
                got: shapes.len(),
            });
        }
        let (l, rho_a) = (p.length, p.mass_per_length);
        let (ml, jl) = (p.payload_mass, p.payload_inertia);
        let mb = p.link_mass();
        let (one, three): (S, S) = (c(1.0), c(3.0));
        let phi = shapes_s.tip_values();
        let dphi = shapes_s.tip_slopes();
        let slope: Vec<S> = dphi.iter().map(|&d| d / l).collect();
        let sigma: Vec<S> = shapes_s
            .first_moments()
            .iter()
            .map(|&x| rho_a * l * l * x)
            .collect();
        let b12: Vec<S> = (0..m)
            .map(|i| ml * l * phi[i] + jl * slope[i] + sigma[i])
            .collect();
        let fin = |quantity: &str, values: &[S], keys: &[&'static str]| {
            check_finite(arm, quantity, values, keys, conv)
        };
        fin("Phi_e", &phi, &PAYLOAD_KEYS)?;
        fin("Phi'_e / L", &slope, &PAYLOAD_KEYS)?;
        fin("sigma", &sigma, &["mass_per_length", "length"])?;
        fin("B12", &b12, &PAYLOAD_KEYS)?;
        // B₂₂ = ρAL G + M_L ΦΦᵀ + J_L Φ'Φ'ᵀ/L², with the Gram matrix of the shapes written as
        // G = diag(1 + M₀φ_i² + J₀φ'_i²) − M₀ΦΦᵀ − J₀Φ'Φ'ᵀ (their orthogonality relation).
        let (m0, j0) = (shapes_s.mass_ratio(), shapes_s.inertia_ratio());
        let d0: Vec<S> = (0..m)
            .map(|i| mb * (one + m0 * phi[i] * phi[i] + j0 * dphi[i] * dphi[i]))
            .collect();
        let cm = ml - mb * m0;
        let cj = jl - mb * l * l * j0;
        fin("D0", &d0, &PAYLOAD_KEYS)?;
        fin("C", &[cm, cj], &PAYLOAD_KEYS)?;
        // X = UᵀD₀⁻¹U, W = C (I + X C)⁻¹.
        let mut x = [[S::zero(); 2]; 2];
        for i in 0..m {
            let u = [phi[i], slope[i]];
            for a in 0..2 {
                for b in 0..2 {
                    x[a][b] += u[a] * u[b] / d0[i];
                }
            }
        }
        fin("U^T D0^-1 U", &[x[0][0], x[0][1], x[1][1]], &PAYLOAD_KEYS)?;
        let cc = [cm, cj];
        let s = [
            [one + x[0][0] * cc[0], x[0][1] * cc[1]],
            [x[1][0] * cc[0], one + x[1][1] * cc[1]],
        ];
        fin(
            "I + U^T D0^-1 U C",
            &[s[0][0], s[0][1], s[1][0], s[1][1]],
            &PAYLOAD_KEYS,
        )?;
        let det = s[0][0] * s[1][1] - s[0][1] * s[1][0];
        fin("det(I + U^T D0^-1 U C)", &[det], &PAYLOAD_KEYS)?;
        if to_f64(det).is_nan() || to_f64(det) <= 0.0 {
            return Err(DynamicsError::NotPositiveDefinite);
        }
        let sinv = [
            [s[1][1] / det, -s[0][1] / det],
            [-s[1][0] / det, s[0][0] / det],
        ];
        let w = [
            [cc[0] * sinv[0][0], cc[0] * sinv[0][1]],
            [cc[1] * sinv[1][0], cc[1] * sinv[1][1]],
        ];
        fin("W", &[w[0][0], w[0][1], w[1][0], w[1][1]], &PAYLOAD_KEYS)?;
        let stiffness: Vec<S> = shapes_s
            .curvature_integrals()
            .iter()
            .map(|&ci| p.flexural_rigidity / l.powi(3) * ci)
            .collect();
        let damping: Vec<S> = stiffness
            .iter()
            .map(|&k| p.modal_damping * k.sqrt())
            .collect();
        fin("k", &stiffness, &["flexural_rigidity", "length"])?;
        fin(
            "f",
            &damping,
            &["modal_damping", "flexural_rigidity", "length"],
        )?;
        // Dense B₂₂ in full from the shapes' own integrals (independent of the low-rank form).
        let b22 = DMatrix::from_fn(m, m, |i, j| {
            mb * shapes_s.mass_integral(i, j) + ml * phi[i] * phi[j] + jl * slope[i] * slope[j]
        });
        fin("B22", b22.as_slice(), &PAYLOAD_KEYS)?;
        let b11_rigid = mb * l * l / three + jl + ml * l * l + p.hub_inertia;
        fin(
            "b11(0)",
            &[b11_rigid],
            &[
                "payload_mass",
                "payload_inertia",
                "length",
                "mass_per_length",
                "hub_inertia",
            ],
        )?;
        // g = B₂₂⁻¹B₁₂ and B₁₂ᵀg in the computing type (then converted), so that low-precision
        // scalars get the correctly rounded constants and the positive-definiteness test is
        // exact.
        let inv_d0: Vec<S> = d0.iter().map(|&d| one / d).collect();
        // Woodbury cancels when the rank-two update dominates D₀ (large payload in a basis that
        // does not contain it): refine once then (see `B22Parts::solve`).
        let amplification = to_f64(x[0][0] * cm).abs().max(to_f64(x[1][1] * cj).abs());
        let parts_s = B22Parts {
            d0: d0.clone(),
            inv_d0: inv_d0.clone(),
            u1: phi.clone(),
            u2: slope.clone(),
            c: cc,
            w,
            refine: true,
        };
        let mut g = vec![S::zero(); m];
        parts_s.solve(|i| b12[i], &mut g);
        let b12_g: S = b12
            .iter()
            .zip(&g)
            .fold(S::zero(), |sum, (&a, &b)| sum + a * b);
        fin("g = B22^-1 B12", &g, &PAYLOAD_KEYS)?;
        fin("B12^T B22^-1 B12", &[b12_g], &PAYLOAD_KEYS)?;
        let schur = to_f64(b11_rigid - b12_g);
        if schur.is_nan() || schur <= 0.0 {
            return Err(DynamicsError::NotPositiveDefinite);
        }
        // In a low-precision scalar type the Schur complement b₁₁(0) − B₁₂ᵀg can cancel (a
        // payload of ~10⁹ link masses in f32): refuse a model whose d₁₁ would be ∞ or negative.
        let schur_t = conv(b11_rigid) - conv(b12_g);
        if !(finite(schur_t) && to_f64(schur_t) > 0.0) {
            return Err(DynamicsError::NonFinite {
                quantity: "b11(0) - B12^T B22^-1 B12 (1/d11 at rest) in the model's scalar type"
                    .to_string(),
                value: to_f64(schur_t),
                requirement: "finite and > 0 in the model's scalar type",
                keys: vec![
                    "payload_mass",
                    "payload_inertia",
                    "length",
                    "mass_per_length",
                ],
                parameters: arm_parameters(arm),
            });
        }
        let conv_v = |v: &[S]| DVector::from_iterator(v.len(), v.iter().map(|&x| conv(x)));
        let conv_l = |v: &[S]| v.iter().map(|&x| conv(x)).collect::<Vec<T>>();
        Ok(Self {
            arm: *arm,
            parameters: p.map(conv),
            m,
            length: conv(l),
            b11_rigid: conv(b11_rigid),
            payload_mass: conv(ml),
            phi_e: conv_v(&phi),
            b12: conv_v(&b12),
            b22_parts: B22Parts {
                d0: conv_l(&d0),
                inv_d0: conv_l(&inv_d0),
                u1: conv_l(&phi),
                u2: conv_l(&slope),
                c: [conv(cc[0]), conv(cc[1])],
                w: [
                    [conv(w[0][0]), conv(w[0][1])],
                    [conv(w[1][0]), conv(w[1][1])],
                ],
                refine: amplification > 100.0,
            },
            g: conv_v(&g),
            b12_g: conv(b12_g),
            k: conv_v(&stiffness),
            f: conv_v(&damping),
            b22: b22.map(conv),
            shapes,
            shapes_t,
        })
    }
    /// The model with every constant converted by `f` (its real parts with
    /// [`crate::to_f64`], or an f64 model in a dual type with `Dual64::from`, whose constants
    /// then have zero derivative parts).
    pub fn map<S: Scalar>(&self, f: impl Fn(T) -> S + Copy) -> FlexibleArm<S> {
        let v = |x: &DVector<T>| x.map(f);
        let l = |x: &[T]| x.iter().map(|&y| f(y)).collect::<Vec<S>>();
        let p = &self.b22_parts;
        FlexibleArm {
            arm: self.arm,
            parameters: self.parameters.map(f),
            shapes: self.shapes.clone(),
            shapes_t: self.shapes_t.as_ref().map(|s| s.map(f)),
            m: self.m,
            length: f(self.length),
            b11_rigid: f(self.b11_rigid),
            payload_mass: f(self.payload_mass),
            phi_e: v(&self.phi_e),
            b12: v(&self.b12),
            b22_parts: B22Parts {
                d0: l(&p.d0),
                inv_d0: l(&p.inv_d0),
                u1: l(&p.u1),
                u2: l(&p.u2),
                c: p.c.map(f),
                w: p.w.map(|r| r.map(f)),
                refine: p.refine,
            },
            g: v(&self.g),
            b12_g: f(self.b12_g),
            k: v(&self.k),
            f: v(&self.f),
            b22: self.b22.map(f),
        }
    }

    /// The model of the real parts (for a dual model; a copy for f64).
    pub fn real_parts(&self) -> FlexibleArm<f64> {
        self.map(to_f64)
    }

    /// The arm this model describes.
    pub fn arm(&self) -> &Arm {
        &self.arm
    }
    /// The assumed-mode shapes (f64; the real parts of [`FlexibleArm::shapes_in_scalar`]).
    pub fn shapes(&self) -> &ModeShapes {
        &self.shapes
    }
    /// The shapes in the model's scalar type, when the model was built from parameters in it
    /// ([`FlexibleArm::from_parameters`], [`FlexibleArm::with_parameters_in_shapes`]); `None`
    /// for a model whose constants were computed in f64 and converted. Evaluations along the
    /// link (Γ(η), the link-point outputs) use these when present.
    pub fn shapes_in_scalar(&self) -> Option<&ModeShapes<T>> {
        self.shapes_t.as_ref()
    }
    /// The physical parameters the model was built from, in its scalar type.
    pub fn parameters(&self) -> &ArmParameters<T> {
        &self.parameters
    }
    /// Number of modes m.
    pub fn modes(&self) -> usize {
        self.m
    }
    /// Size of the state x = (θ, δ, θ̇, δ̇): 2m + 2.
    pub fn state_dim(&self) -> usize {
        2 * self.m + 2
    }
    /// Link length L.
    pub fn length(&self) -> T {
        self.length
    }

    /// Panics unless `got == expected`, with the message of
    /// [`DynamicsError::DimensionMismatch`] (a size the caller's own code fixes).
    #[track_caller]
    pub(crate) fn assert_len(what: &'static str, got: usize, expected: usize) {
        assert!(
            got == expected,
            "`{what}` has {got} entries, expected {expected}"
        );
    }

    /// Φ_eᵀδ, the tip deflection w(L) (length).
    pub(crate) fn tip_deflection_unchecked(&self, delta: &[T]) -> T {
        let mut w = T::zero();
        for (p, d) in self.phi_e.iter().zip(delta) {
            w += *p * *d;
        }
        w
    }

    /// b₁₁(δ) = J₀ + J_L + M_L L² + I₀ + M_L (Φ_eᵀδ)² (paper §2).
    ///
    /// ```
    /// use flexarm_dynamics::{Arm, FlexibleArm};
    /// let model = FlexibleArm::<f64>::new(&Arm::de_luca_siciliano_1989()?)?;
    /// assert!(model.b11(&[0.01, 0.0]) > model.b11(&[0.0, 0.0]));
    /// # Ok::<(), flexarm_dynamics::DynamicsError>(())
    /// ```
    ///
    /// # Panics
    /// If `delta` does not have m entries.
    #[track_caller]
    pub fn b11(&self, delta: &[T]) -> T {
        Self::assert_len("delta", delta.len(), self.m);
        let w = self.tip_deflection_unchecked(delta);
        self.b11_rigid + self.payload_mass * w * w
    }
    /// B₁₂ with entries b₁ⱼ = M_L L φ_je + J_L φ'_je/L + σ_j (paper §2).
    pub fn b12(&self) -> &DVector<T> {
        &self.b12
    }
    /// B₂₂ in full (paper §2; docs/ARCHITECTURE.md, §Conventions).
    pub fn b22(&self) -> &DMatrix<T> {
        &self.b22
    }
    /// The whole inertia matrix B(δ) = [b₁₁(δ) B₁₂ᵀ; B₁₂ B₂₂] (dense, (m+1)²).
    ///
    /// # Panics
    /// If `delta` does not have m entries.
    #[track_caller]
    pub fn inertia(&self, delta: &[T]) -> DMatrix<T> {
        let b11 = self.b11(delta);
        let m = self.m;
        DMatrix::from_fn(m + 1, m + 1, |i, j| match (i, j) {
            (0, 0) => b11,
            (0, j) => self.b12[j - 1],
            (i, 0) => self.b12[i - 1],
            (i, j) => self.b22[(i - 1, j - 1)],
        })
    }
    /// K = diag(k_i), k_i = EI/L³ ∫(φ_i'')² dξ (paper §2), as the vector of k_i.
    pub fn stiffness(&self) -> &DVector<T> {
        &self.k
    }
    /// F = diag(f_i), f_i = c·√k_i (paper §5), as the vector of f_i.
    pub fn damping(&self) -> &DVector<T> {
        &self.f
    }
    /// Tip values Φ_e = (φ_1e … φ_me).
    pub fn tip_values(&self) -> &DVector<T> {
        &self.phi_e
    }
    /// n₁(θ̇, δ, δ̇) = 2 M_L θ̇ (Φ_eᵀδ)(Φ_eᵀδ̇) (paper §2).
    ///
    /// # Panics
    /// If `delta` or `delta_dot` does not have m entries.
    #[track_caller]
    pub fn n1(&self, theta_dot: T, delta: &[T], delta_dot: &[T]) -> T {
        Self::assert_len("delta", delta.len(), self.m);
        Self::assert_len("delta_dot", delta_dot.len(), self.m);
        self.n1_unchecked(theta_dot, delta, delta_dot)
    }
    pub(crate) fn n1_unchecked(&self, theta_dot: T, delta: &[T], delta_dot: &[T]) -> T {
        let two: T = c(2.0);
        two * self.payload_mass
            * theta_dot
            * self.tip_deflection_unchecked(delta)
            * self.tip_deflection_unchecked(delta_dot)
    }
    /// n₂(θ̇, δ) = −M_L θ̇² Φ_eΦ_eᵀ δ (paper §2).
    ///
    /// # Panics
    /// If `delta` does not have m entries.
    #[track_caller]
    pub fn n2(&self, theta_dot: T, delta: &[T]) -> DVector<T> {
        Self::assert_len("delta", delta.len(), self.m);
        let s = -self.payload_mass * theta_dot * theta_dot * self.tip_deflection_unchecked(delta);
        self.phi_e.map(|p| p * s)
    }

    /// out ← B₂₂⁻¹ rhs in O(m) without allocation (see [`B22Parts::solve`]); `rhs(i)` is the
    /// i-th entry of the right-hand side and may be called several times.
    pub(crate) fn b22_solve_with(&self, rhs: impl Fn(usize) -> T, out: &mut [T]) {
        self.b22_parts.solve(rhs, out);
    }

    /// B₂₂⁻¹ v in O(m) (structured path; B₂₂ is factored once, at construction, which
    /// returns the error if it is not invertible).
    ///
    /// # Panics
    /// If `v` does not have m entries.
    #[track_caller]
    pub fn b22_solve(&self, v: &[T]) -> DVector<T> {
        Self::assert_len("v", v.len(), self.m);
        let mut out = DVector::zeros(self.m);
        self.b22_solve_with(|i| v[i], out.as_mut_slice());
        out
    }

    /// B₂₂⁻¹B₁₂ (constant; O(1) after construction).
    pub fn b22_inv_b12(&self) -> &DVector<T> {
        &self.g
    }

    /// The fastest assumed mode's frequency with the hub clamped, max_i √(k_i / (B₂₂)_ii)
    /// (rad/s; 0 without modes): exact for the arm's own clamped-mass modes, where B₂₂ is
    /// diagonal, and close to the fastest free-hub frequency. O(m). What limits the step of an
    /// explicit integrator (h ω_max ≲ 3 for Dopri5).
    pub fn fastest_mode_frequency(&self) -> f64 {
        self.k
            .iter()
            .enumerate()
            .map(|(i, k)| (crate::to_f64(*k) / crate::to_f64(self.b22[(i, i)])).sqrt())
            .filter(|w| w.is_finite())
            .fold(0.0, f64::max)
    }
}

/// B₂₂ = D₀ + U C Uᵀ with D₀ diagonal, U = [u₁ u₂] = [Φ_e, Φ'_e/L] and C = diag(c₁, c₂),
/// plus W = C(I + UᵀD₀⁻¹UC)⁻¹ for the Woodbury identity.
#[derive(Debug, Clone)]
pub(crate) struct B22Parts<S> {
    d0: Vec<S>,
    inv_d0: Vec<S>,
    u1: Vec<S>,
    u2: Vec<S>,
    c: [S; 2],
    w: [[S; 2]; 2],
    /// Apply one step of iterative refinement.
    refine: bool,
}

// The loops walk five parallel arrays by index; iterator zips would obscure the formulas.
#[allow(clippy::needless_range_loop)]
impl<S: Scalar> B22Parts<S> {
    /// out ← B₂₂⁻¹ rhs by (D₀ + UCUᵀ)⁻¹ = D₀⁻¹ − D₀⁻¹U W UᵀD₀⁻¹ (Woodbury), O(m), no
    /// allocation. When the update dominates D₀ (UᵀD₀⁻¹U·C ≫ 1) the subtraction cancels and
    /// loses about log₁₀ of that factor in digits, so one [`B22Parts::refine_step`] follows.
    fn solve(&self, rhs: impl Fn(usize) -> S, out: &mut [S]) {
        for (i, o) in out.iter_mut().enumerate() {
            *o = rhs(i);
        }
        self.solve_in_place(out);
        if self.refine {
            self.refine_step(&rhs, out);
        }
    }

    /// One step of iterative refinement of out ≈ B₂₂⁻¹ rhs: out += B₂₂⁻¹(rhs − B₂₂ out), the
    /// residual recomputed entry by entry from `rhs` so that no buffer is needed.
    pub(crate) fn refine_step(&self, rhs: &impl Fn(usize) -> S, out: &mut [S]) {
        // p = Uᵀ out, then residual_i = rhs_i − (d0_i out_i + u1_i c₁ p₁ + u2_i c₂ p₂).
        let (mut p1, mut p2) = (S::zero(), S::zero());
        for i in 0..out.len() {
            p1 += self.u1[i] * out[i];
            p2 += self.u2[i] * out[i];
        }
        let (a1, a2) = (self.c[0] * p1, self.c[1] * p2);
        let residual =
            |y: &[S], i: usize| rhs(i) - (self.d0[i] * y[i] + self.u1[i] * a1 + self.u2[i] * a2);
        let corr = self.correction(&|i| residual(out, i));
        for i in 0..out.len() {
            let r = residual(out, i);
            out[i] += (r - self.u1[i] * corr[0] - self.u2[i] * corr[1]) * self.inv_d0[i];
        }
    }

    /// True when [`B22Parts::solve`] refines (the update dominates D₀).
    pub(crate) fn refines(&self) -> bool {
        self.refine
    }

    /// v ← B₂₂⁻¹ v in place by the Woodbury identity alone (the fast path when no refinement
    /// is needed).
    pub(crate) fn solve_in_place(&self, v: &mut [S]) {
        let mut z = [S::zero(); 2];
        for i in 0..v.len() {
            v[i] *= self.inv_d0[i];
            z[0] += self.u1[i] * v[i];
            z[1] += self.u2[i] * v[i];
        }
        let w = &self.w;
        let corr = [
            w[0][0] * z[0] + w[0][1] * z[1],
            w[1][0] * z[0] + w[1][1] * z[1],
        ];
        for i in 0..v.len() {
            v[i] -= (self.u1[i] * corr[0] + self.u2[i] * corr[1]) * self.inv_d0[i];
        }
    }

    /// W UᵀD₀⁻¹ v for v given entry by entry.
    fn correction(&self, v: &impl Fn(usize) -> S) -> [S; 2] {
        let mut z = [S::zero(); 2];
        for i in 0..self.d0.len() {
            let t = v(i) * self.inv_d0[i];
            z[0] += self.u1[i] * t;
            z[1] += self.u2[i] * t;
        }
        let w = &self.w;
        [
            w[0][0] * z[0] + w[0][1] * z[1],
            w[1][0] * z[0] + w[1][1] * z[1],
        ]
    }
}
