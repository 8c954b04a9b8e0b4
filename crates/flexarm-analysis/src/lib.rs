//! # flexarm-analysis
//!
//! Exact linear analysis of the one-link flexible arm of De Luca & Siciliano (1989): the
//! closed-form (infinite-dimensional) transfer functions of the linearized Euler–Bernoulli link
//! from the hub torque τ to the hub angle θ, to the angle y(η) = θ + w(η)/η of a link point,
//! and to the tip displacement Lθ + w(L), with their poles and zeros ([`ExactArm`]; with
//! Kelvin–Voigt structural damping, [`ExactArm::with_kelvin_voigt`], in the complex plane:
//! [`ExactArm::damped_poles`], [`ExactArm::damped_zeros`]); and the
//! sampled-data (zero-order-hold) stability of the linearized m-mode closed loops
//! ([`SampledLoop`], module [`sampled`]), mapped over the output point and the sample time, with
//! the zeros of the sampled model that an inversion designed on it would make closed-loop poles
//! ([`StabilityMap`], [`sampled_zeros`], module [`map`]).
//!
//! ```
//! use flexarm_analysis::{ExactArm, Output};
//! use nalgebra::Complex;
//! let arm = ExactArm::de_luca_siciliano_1989()?;
//! let poles = arm.poles(100.0)?; // free-hub natural frequencies below 100 rad/s
//! assert_eq!(poles.len(), 2);
//! let zeros = arm.zeros(Output::Tip, 100.0)?; // the tip has a real zero pair ±52.2 1/s
//! assert_eq!(zeros.real_axis.len(), 1);
//! let g = arm.transfer(Output::Hub, Complex::new(0.0, 1e-3))?; // ≈ 1/(J_tot s²)
//! assert!((g * arm.total_inertia() * Complex::new(0.0, 1e-3).powi(2) - 1.0).norm() < 1e-6);
//! # Ok::<(), flexarm_analysis::AnalysisError>(())
//! ```
//!
//! ## Derivation
//!
//! With w(x, t) the deflection in the rotating frame (w(0) = w'(0) = 0), the linearized
//! equations are I₀θ̈ = τ + EI w''(0), ρA(xθ̈ + ẅ) + EI w'''' = 0, EI w'''(L) = M_L(Lθ̈ + ẅ(L)),
//! −EI w''(L) = J_L(θ̈ + ẇ'(L)). The hub sign is fixed by angular momentum: d/dt of
//! I₀θ̇ + ∫ρA x u̇ dx + M_L L u̇(L) + J_L u̇'(L) (u = xθ + w) equals τ exactly when
//! I₀θ̈ = τ + EI w''(0).
//!
//! (1) Laplace transform: EI w'''' + ρA s² w = −ρA s² x θ. The particular solution is
//! w_p = −xθ (w_p'''' = 0), so u = xθ + w solves the homogeneous equation
//! EI u'''' + ρA s² u = 0 with u(0) = 0, u'(0) = θ, EI u''(L) = −J_L s² u'(L),
//! EI u'''(L) = M_L s² u(L).
//!
//! (2) In ξ = x/L with λ⁴ = −ρA s² L⁴/EI (λ = βL; on s = iω, λ⁴ = ρAω²L⁴/EI > 0) and
//! u = θ L φ(ξ): φ'''' = λ⁴φ, φ(0) = 0, φ'(0) = 1, φ''(1) = Jλ⁴φ'(1), φ'''(1) = −Mλ⁴φ(1),
//! M = M_L/(ρAL), J = J_L/(ρAL³) — the tip conditions of the clamped-mass eigenproblem.
//!
//! (3) With the Krylov–Duncan functions g_r(ξ) = Σ_k z^k ξ^{4k+r}/(4k+r)! (z = λ⁴;
//! g₃' = g₂, g₂' = g₁, g₁' = g₀, g₀' = z g₃) φ = g₁ + a g₂ + b g₃ and a = φ''(0), b = φ'''(0)
//! solve the 2 × 2 system of the tip conditions, whose determinant Δ_c is half the paper's
//! frequency equation (Δ_c = (1 + cos λ cosh λ)/2 without payload).
//!
//! (4) The hub equation gives τ/θ = I₀s² − (EI/L)φ''(0) = −(EI/L)(ιλ⁴ + a), ι = I₀/(ρAL³):
//!
//! G_θ = −(L/EI)/(ιλ⁴ + a), G_y(s; η) = G_θ·φ(η/L)/(η/L), G_tip = L φ(1) G_θ.
//!
//! As s → 0, a ≈ (1/3 + M + J)λ⁴ and G_θ ≈ 1/(J_tot s²), J_tot = I₀ + ρAL³/3 + M_L L² + J_L.
//! As η → 0, φ(ξ)/ξ → φ'(0) = 1 and G_y → G_θ. The zeros of G_θ are the clamped-mass
//! frequencies (Δ_c = 0); for I₀ → ∞ the poles tend to them, for I₀ = 0 (no payload) to the
//! pinned-free frequencies tan λ = tanh λ. On the real axis s = σ, λ = k e^{−iπ/4},
//! k⁴ = ρAσ²L⁴/EI, and for a point far from the tip φ(ξ) ≈ e^{−kξ/√2} sin(kξ/√2)·√2/k: the
//! zeros of G_y(·; η) approach σ_n = 2n²π²√(EI/ρA)/η².
//!
//! For large |λ| cosh and sinh never appear: φ is expanded on e^{−mξ}, e^{−m(1−ξ)}
//! (m = ±λ, ±iλ, Re m ≥ 0), all bounded by 1 on [0, 1].
//!
//! ## The benchmark arm
//!
//! [`ExactArm::de_luca_siciliano_1989`]: the beam of `Beam::de_luca_siciliano_1989()`
//! (L = 4 ft, ρA = 0.005157 slug/ft, EI = 28.752353 lbf·ft², M_L = 0.002485 slug, J_L = 0)
//! and I₀ = 1 slug·ft². Printed by `cargo run -p flexarm-analysis --example exact_table`;
//! the values below are checked by the test `doc_table_values` (tests/analysis/exact.rs).
//!
//! Free-hub natural frequencies (poles ±iω of every transfer function):
//!
//! | pole | ω (rad/s) | f (Hz) |
//! |---|---|---|
//! | 1 | 14.400334 | 2.291884 |
//! | 2 | 89.062029 | 14.174662 |
//! | 3 | 256.561765 | 40.833073 |
//! | 4 | 513.223581 | 81.682070 |
//! | 5 | 860.879177 | 137.013176 |
//!
//! Smallest zeros of G_y(s; η) on each axis (pairs ±σ and ±iω; searched up to
//! |s| = 3·2π²√(EI/ρA)/η²; "none" means none below that bound):
//!
//! | η (ft) | smallest real zero σ (1/s) | σ η² / (2π²√(EI/ρA)) | smallest imaginary zero ω (rad/s) |
//! |---|---|---|---|
//! | 0.5 | 5895.725460 | 1.000000 | 15.197581 |
//! | 0.9 | 1819.668352 | 1.000000 | 16.947854 |
//! | 1.885 | 414.761825 | 0.999872 | 23.730120 |
//! | 3.64 | 78.747279 | 0.707882 | 193.113495 |
//! | 4 (tip) | 52.206828 | 0.566722 | none below 276 rad/s |
//!
//! The smallest real zero times η² tends to 2π²√(EI/ρA) = 1473.931365 s⁻¹·ft² as η → 0
//! (ratio 0.999051 at η = 2 ft, 1.000000 to 8 digits for η ≤ 1 ft; test
//! `smallest_real_zero_scales_like_one_over_eta_squared`). An argument-principle count on
//! |s| = 100, 700, 1500 rad/s (test `no_zeros_off_the_axes`) finds no zero off the two axes.
//!
//! ## What this says about η* and minimum phase
//!
//! Every link point η > 0 has a real zero pair ±σ(η) in the exact model, so **no point but the
//! hub is minimum phase**; σ(η) η² → 2π²√(EI/ρA) as η → 0 and σ falls towards the tip (the
//! tip's is the smallest, 52.2 1/s). The assumed-mode model (zero dynamics of
//! `flexarm_dynamics::FlexibleArm::zero_dynamics`, M(η)δ̈ = −Kδ) reproduces that zero only once
//! its highest mode reaches σ; below, it looks minimum phase. At the paper's η = 0.9 ft the 2-
//! and 4-mode models have no real zero (σ = 1820 1/s lies above their 89 and 513 rad/s), so
//! their η* exceeds 0.9 ft, while the arm itself is non-minimum phase there: η* is a property of
//! the truncation. Zeros of y(η) of the m-mode model against the exact ones (test
//! `truncated_zeros_converge_to_the_exact_ones` in tests/analysis/truncation.rs, which prints this):
//!
//! | η (ft) | m | real zero, m modes | exact | lowest imaginary zero, m modes | exact |
//! |---|---|---|---|---|---|
//! | 0.9 | 2 | none | 1819.6684 | 16.952907 | 16.947854 |
//! | 0.9 | 4 | none | 1819.6684 | 16.947948 | 16.947854 |
//! | 0.9 | 8 | 1610.3972 | 1819.6684 | 16.947852 | 16.947854 |
//! | 0.9 | 16 | 1808.3671 | 1819.6684 | 16.947854 | 16.947854 |
//! | 0.9 | 32 | 1819.4790 | 1819.6684 | 16.947854 | 16.947854 |
//! | 2 | 2 | 368.1207 | 368.1330 | 24.922532 | 24.919264 |
//! | 2 | 8 | 368.3620 | 368.1330 | 24.919265 | 24.919264 |
//! | 2 | 32 | 368.1332 | 368.1330 | 24.919263 | 24.919264 |
//! | 3 | 2 | 122.3381 | 166.0991 | 47.118881 | 47.458378 |
//! | 3 | 8 | 166.1122 | 166.0991 | 47.458402 | 47.458378 |
//! | 3 | 32 | 166.0991 | 166.0991 | 47.458377 | 47.458378 |
//!
//! Two independent computations agree here: the m-mode eigenproblem (faer, in the assumed-mode
//! basis) and the closed-form boundary-value problem (this crate); the relative differences at
//! m = 32 are 1e-4 … 5e-8 for the real zero and ≤ 6e-8 for the imaginary one.

#![warn(clippy::missing_errors_doc, clippy::missing_panics_doc)]

pub mod along;
pub mod damped;
mod error;
mod exact;
pub mod map;
pub mod response;
pub mod sampled;

pub use error::AnalysisError;
pub use exact::{
    ExactArm, MAX_REAL_AXIS_DECAY, MAX_SCAN_LAMBDA, Output, SCAN_STEP, SERIES_FORM_MAX_LAMBDA,
    Zeros,
};
pub use map::{StabilityMap, sampled_zeros};
pub use sampled::{SampledLoop, zero_order_hold};
