//! Block identities of the inertia and its inverse, structured vs dense paths, for f32, f64 and
//! dual numbers (one macro), over random arms.

use crate::common::{ArmDraw, arm_draw, state};
use flexarm_dynamics::{FlexibleArm, Scalar};
use nalgebra::{DMatrix, DVector};
use num_dual::Dual64;
use proptest::prelude::*;

/// Largest |entry| of a matrix of scalars mapped to f64 by `part`.
fn max_abs<T: Scalar>(a: &DMatrix<T>, part: impl Fn(T) -> f64) -> f64 {
    a.iter().map(|x| part(*x).abs()).fold(0.0, f64::max)
}

fn rel_diff<T: Scalar>(a: &DMatrix<T>, b: &DMatrix<T>, part: impl Fn(T) -> f64 + Copy) -> f64 {
    let scale = max_abs(a, part).max(max_abs(b, part)).max(1e-300);
    max_abs(&(a - b), part) / scale
}

fn col<T: Scalar>(v: &DVector<T>) -> DMatrix<T> {
    DMatrix::from_column_slice(v.len(), 1, v.as_slice())
}

/// The core identities, checked for scalar type `T`: `part` extracts one real component
/// (the value, or a dual number's derivative), `tol` is the relative tolerance.
///
/// Block inversion through the Schur complement b₁₁ − B₁₂ᵀB₂₂⁻¹B₁₂ loses the digits of its
/// cancellation, κ = b₁₁/(b₁₁ − B₁₂ᵀB₂₂⁻¹B₁₂) (large for a light hub), so the tolerance is
/// `tol`·κ: a genuine error of the structured path would be far above it.
fn check_core<T: Scalar>(
    draw: &ArmDraw,
    seed: &[f64],
    lift: impl Fn(f64, usize) -> T,
    value: impl Fn(T) -> f64 + Copy,
    part: impl Fn(T) -> f64 + Copy,
    tol: f64,
) {
    let model: FlexibleArm<T> = draw.model();
    let m = model.modes();
    let x64 = state(m, draw.length, seed);
    let x: Vec<T> = x64.iter().enumerate().map(|(i, &v)| lift(v, i)).collect();
    let delta = &x[1..m + 1];
    let b = model.inertia(delta);
    let b11v = value(model.b11(delta));
    let kappa = b11v * value(model.d11(delta));
    let tol = tol * kappa.max(1.0);
    if tol > 1e-3 {
        return; // f32 cannot resolve such an ill-conditioned arm; f64 and duals still check it
    }
    // Symmetric.
    assert!(rel_diff(&b, &b.transpose(), part) <= tol, "B not symmetric");
    let dense = model.inverse_inertia_blocks_dense(delta).unwrap();
    let fast = model.inverse_inertia_blocks(delta);
    // Assemble D from the structured blocks and check B·D = I.
    let mut d = DMatrix::zeros(m + 1, m + 1);
    d[(0, 0)] = fast.d11;
    for i in 0..m {
        d[(0, i + 1)] = fast.d12[i];
        d[(i + 1, 0)] = fast.d12[i];
        for j in 0..m {
            d[(i + 1, j + 1)] = fast.d22[(i, j)];
        }
    }
    let eye = DMatrix::<T>::identity(m + 1, m + 1);
    let bd = &b * &d;
    // (B·D − I) in this component, against the size of the products that form it.
    let scale = max_abs(&b, value) * max_abs(&d, part) + max_abs(&b, part) * max_abs(&d, value);
    let err = max_abs(&(&bd - &eye), part) / scale.max(1e-300);
    assert!(err <= tol, "B·D ≠ I: {err}");
    // Structured = dense, block by block.
    let one = |v: T| DMatrix::from_element(1, 1, v);
    assert!(
        rel_diff(&one(fast.d11), &one(dense.d11), part) <= tol,
        "d11"
    );
    assert!(
        rel_diff(&col(&fast.d12), &col(&dense.d12), part) <= tol,
        "D12"
    );
    assert!(rel_diff(&fast.d22, &dense.d22, part) <= tol, "D22");
    // The paper's formulas, each from dense pieces: d11 = 1/(b11 − B12ᵀB22⁻¹B12),
    // D12 = −Δ⁻¹B12/b11, D22 = Δ⁻¹.
    if m == 0 {
        return; // the rigid arm has no B22 blocks (nalgebra's LU rejects 0 × 0)
    }
    // Dense inversions of B22 and Δ lose the digits of their condition number, which for
    // clamped-free modes under a heavy payload exceeds κ: scale by cond(B) (from an f64 twin).
    let twin: FlexibleArm<f64> = draw.model();
    let sv = twin
        .inertia(&x64[1..m + 1])
        .svd(false, false)
        .singular_values;
    let tol = tol * (sv.max() / sv.min()).max(1.0);
    if tol > 1e-3 {
        return; // this scalar type cannot resolve the dense formulas here; f64 still checks them
    }
    let b22 = model.b22().clone();
    let b12 = model.b12().clone();
    let b11 = model.b11(delta);
    let b22_inv_b12 = b22.clone().lu().solve(&b12).unwrap();
    let d11_formula = T::one() / (b11 - b12.dot(&b22_inv_b12));
    assert!(
        rel_diff(&one(d11_formula), &one(dense.d11), part) <= tol,
        "d11 formula"
    );
    let delta_inv = dense.delta_matrix.clone().try_inverse().unwrap();
    let d12_formula = (&delta_inv * &b12).map(|v| -v / b11);
    assert!(
        rel_diff(&col(&d12_formula), &col(&dense.d12), part) <= tol,
        "D12 = −Δ⁻¹B12/b11"
    );
    let d12_alt = b22_inv_b12.map(|v| -dense.d11 * v);
    assert!(
        rel_diff(&col(&d12_alt), &col(&dense.d12), part) <= tol,
        "D12 = −d11 B22⁻¹B12"
    );
    assert!(rel_diff(&delta_inv, &dense.d22, part) <= tol, "D22 = Δ⁻¹");
    // Forward dynamics, structured = dense.
    let u = lift(1.7 * seed[0], 2 * m + 2);
    let a = model.forward_dynamics(&x, u);
    let ad = model.forward_dynamics_dense(&x, u).unwrap();
    let mut va = vec![a.theta_ddot];
    va.extend(a.delta_ddot.iter());
    let mut vd = vec![ad.theta_ddot];
    vd.extend(ad.delta_ddot.iter());
    let va = DMatrix::from_column_slice(m + 1, 1, &va);
    let vd = DMatrix::from_column_slice(m + 1, 1, &vd);
    assert!(
        rel_diff(&va, &vd, part) <= tol,
        "forward dynamics: {}",
        rel_diff(&va, &vd, part)
    );
}

macro_rules! core_tests {
    ($name:ident, $t:ty, $lift:expr, $value:expr, $part:expr, $tol:expr) => {
        proptest! {
            #![proptest_config(ProptestConfig { cases: 64, .. ProptestConfig::default() })]
            #[test]
            fn $name(draw in arm_draw(8), seed in proptest::collection::vec(-1.0f64..1.0, 4)) {
                check_core::<$t>(&draw, &seed, $lift, $value, $part, $tol);
            }
        }
    };
}

core_tests!(
    core_identities_f64,
    f64,
    |v, _| v,
    |x: f64| x,
    |x: f64| x,
    1e-12
);
core_tests!(
    core_identities_f32,
    f32,
    |v, _| v as f32,
    |x: f32| x as f64,
    |x: f32| x as f64,
    1e-4
);
// Dual numbers: values and derivatives (seeded along a state-dependent direction) both satisfy
// the identities, since both paths differentiate the same function.
core_tests!(
    core_identities_dual_value,
    Dual64,
    |v, i| Dual64::new(v, (0.3 * i as f64).cos()),
    |x: Dual64| x.re,
    |x: Dual64| x.re,
    1e-12
);
core_tests!(
    core_identities_dual_derivative,
    Dual64,
    |v, i| Dual64::new(v, (0.3 * i as f64).cos()),
    |x: Dual64| x.re,
    |x: Dual64| x.eps,
    1e-10
);

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, .. ProptestConfig::default() })]
    #[test]
    fn inertia_is_positive_definite(draw in arm_draw(8), seed in proptest::collection::vec(-1.0f64..1.0, 4)) {
        let model: FlexibleArm<f64> = draw.model();
        let m = model.modes();
        let x = state(m, draw.length, &seed);
        let b = model.inertia(&x[1..m + 1]);
        prop_assert!(b.clone().cholesky().is_some(), "B not positive definite:\n{}", b);
    }
}

#[test]
fn b22_is_diagonal_only_in_the_arms_own_clamped_mass_basis() {
    use flexarm_dynamics::Arm;
    use flexarm_dynamics::modes::ModeBasis;
    let arm = Arm::de_luca_siciliano_1989().unwrap().with_modes(6);
    let own = FlexibleArm::<f64>::new(&arm).unwrap();
    let free = FlexibleArm::<f64>::new(&arm.with_basis(ModeBasis::ClampedFree)).unwrap();
    let off = |b: &DMatrix<f64>| {
        let mut worst: f64 = 0.0;
        for i in 0..b.nrows() {
            for j in 0..b.ncols() {
                if i != j {
                    worst = worst.max(b[(i, j)].abs() / (b[(i, i)] * b[(j, j)]).sqrt());
                }
            }
        }
        worst
    };
    // B22 is assembled from the shapes' own integrals (not from the orthogonality relation),
    // so its diagonality is a genuine check of the boundary conditions.
    assert!(off(own.b22()) < 1e-12, "clamped-mass: {}", off(own.b22()));
    assert!(
        off(free.b22()) > 1e-3,
        "clamped-free with payload should couple modes"
    );
    // The printed diagonal b_ii = m_b + M_L φ_ie² + J_L φ'_ie²/L².
    let beam = arm.beam();
    for i in 0..6 {
        let phi = own.shapes().tip_values()[i];
        let dphi = own.shapes().tip_slopes()[i] / beam.length();
        let printed = beam.link_mass()
            + beam.payload_mass() * phi * phi
            + beam.payload_inertia() * dphi * dphi;
        assert!((own.b22()[(i, i)] / printed - 1.0).abs() < 1e-12);
    }
}

#[test]
fn rigid_arm_has_no_modes() {
    use flexarm_dynamics::Arm;
    let arm = Arm::de_luca_siciliano_1989().unwrap().with_modes(0);
    let model = FlexibleArm::<f64>::new(&arm).unwrap();
    assert_eq!(model.state_dim(), 2);
    let beam = arm.beam();
    let b11 = beam.link_inertia() + beam.payload_inertia() + beam.payload_mass() * 16.0 + 1.0;
    let a = model.forward_dynamics(&[0.3, 2.0], 5.0);
    assert!((a.theta_ddot - 5.0 / b11).abs() < 1e-14);
    assert_eq!(model.eta_star().unwrap(), None);
}
