//! Roots of the frequency equation lifted to another scalar type by the implicit-function
//! theorem, so that dual numbers carry dβ/d(M, J).

use crate::frequency::BetaTerms;
use crate::{Scalar, cast, to_f64};

/// The four terms t = (sech β + cos β, sin β − cos β tanh β, sin β + cos β tanh β,
/// sech β − cos β) of the frequency equation divided by cosh β — those of the root search
/// ([`BetaTerms`], from the Krylov–Duncan series for small β, where the direct forms cancel) —
/// and their β-derivatives, likewise divided by cosh β: (−t₁, 2 sin β tanh β, 2 cos β, t₁).
fn terms(beta: f64) -> ([f64; 4], [f64; 4]) {
    let t = BetaTerms::new(beta).terms();
    let (s, c) = beta.sin_cos();
    (t, [-t[1], 2.0 * s * beta.tanh(), 2.0 * c, t[1]])
}

/// ∂F/∂β of the frequency equation F of [`crate::frequency_equation`], divided by cosh β
/// (finite for every β):
///
/// F_β / cosh β = d₀ − M(t₁ + βd₁) − J(3β²t₂ + β³d₂) + MJ(4β³t₃ + β⁴d₃),
///
/// with F/cosh β = t₀ − Mβt₁ − Jβ³t₂ + MJβ⁴t₃, t = (sech β + cos β, sin β − cos β tanh β,
/// sin β + cos β tanh β, sech β − cos β) and d = dt/dβ taken on the unscaled terms
/// (d(1 + cos β cosh β)/dβ = cos β sinh β − sin β cosh β, …) and divided by cosh β. A test
/// checks it against central differences of [`crate::frequency_equation`].
pub fn frequency_equation_beta_derivative(beta: f64, mass_ratio: f64, inertia_ratio: f64) -> f64 {
    let (t, d) = terms(beta);
    let (m, j) = (mass_ratio, inertia_ratio);
    let (b2, b3) = (beta * beta, beta * beta * beta);
    d[0] - m * (t[1] + beta * d[1]) - j * (3.0 * b2 * t[2] + b3 * d[2])
        + m * j * (4.0 * b3 * t[3] + b3 * beta * d[3])
}

/// A simple root `beta` (f64) of the frequency equation for the payload ratios whose real
/// parts are `mass_ratio`, `inertia_ratio`, lifted to their scalar type by one Newton step in
/// that type:
///
/// β_T = β − [F(β, M_T, J_T) − F(β, M, J)] / F_β(β, M, J)
///
/// (F divided by cosh β, see [`frequency_equation_beta_derivative`]). The real part is `beta`
/// exactly (the bracket's real part is zero); for a dual type the dual parts are
/// dβ = −(F_M dM + F_J dJ)/F_β, the implicit-function theorem, since F(β, ·) is evaluated at
/// fixed β and its dual parts are exactly F_M dM + F_J dJ. For f64 the root is returned
/// unchanged. At a root where F_β vanishes or is not finite (a double root, which the
/// frequency equation's simple roots never are) the root is returned without derivative.
pub fn lift_root<T: Scalar>(beta: f64, mass_ratio: T, inertia_ratio: T) -> T {
    let (t, _) = terms(beta);
    let b: T = cast(beta);
    let (m, j) = (mass_ratio, inertia_ratio);
    let f = cast::<T>(t[0]) - m * b * cast(t[1]) - j * b.powi(3) * cast(t[2])
        + m * j * b.powi(4) * cast(t[3]);
    // Real part exactly zero; for f64 the whole value is zero and β is returned unchanged.
    let tangent = f - cast::<T>(to_f64(f));
    let slope = frequency_equation_beta_derivative(beta, to_f64(m), to_f64(j));
    if slope.is_finite() && slope != 0.0 {
        b - tangent / cast::<T>(slope)
    } else {
        b
    }
}
