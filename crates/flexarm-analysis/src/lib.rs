//! # flexarm-analysis
//!
//! Exact linear analysis of the one-link flexible arm of De Luca & Siciliano (1989): the
//! closed-form (infinite-dimensional) transfer functions of the linearized Euler–Bernoulli link
//! from the hub torque τ to the hub angle θ, to the angle y(η) = θ + w(η)/η of a link point,
//! and to the tip displacement Lθ + w(L), with their poles and zeros ([`ExactArm`]).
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

mod error;
mod exact;

pub use error::AnalysisError;
pub use exact::{ExactArm, Output, Zeros, SCAN_STEP, SERIES_FORM_MAX_LAMBDA};
