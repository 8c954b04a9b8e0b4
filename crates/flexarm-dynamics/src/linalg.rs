//! Dense iterative decompositions with a bounded amount of work.
//!
//! nalgebra's `Matrix::complex_eigenvalues`, `Matrix::svd` and `SymmetricEigen::new` iterate
//! until they converge, with no limit. On a matrix with a NaN or an infinite entry, one whose
//! entries overflow f64 in the iteration (an arm with EI or ρA near 10³⁰⁰), or even a finite one
//! whose eigenvalues the shifts do not separate (the 4 × 4 cyclic permutation: a test), the
//! convergence test never passes and the call never returns. The functions here refuse
//! non-finite entries at once and run the same algorithms with the unbounded calls' ε under
//! iteration limits after LAPACK's (xLAHQR's ITMAX = 30·max(10, n) for the Hessenberg QR of the
//! Schur form, as of LAPACK 3.1; xBDSQR's MAXITR·n² = 6n² for the bidiagonal SVD; xSTEQR's 30·n
//! for the symmetric tridiagonal QR), counted in nalgebra's sweeps, returning `None` where
//! those would report a failure.
//! Where the unbounded calls converge, the results are theirs bit for bit (the same code path
//! with the same ε); the tests check this and the refusals.

use nalgebra::{Complex, ComplexField, DMatrix, DVector, Dyn, SVD, Schur, SymmetricEigen};

/// The Schur form's limit: 30·max(10, n) QR sweeps in all (LAPACK xLAHQR's ITMAX).
fn schur_limit(n: usize) -> usize {
    30 * n.max(10)
}

/// Whether every entry is finite (real and imaginary parts).
fn finite<T: ComplexField>(m: &DMatrix<T>) -> bool {
    m.iter().all(|x| x.clone().is_finite())
}

/// The eigenvalues of the real square matrix `a` (in the order of its real Schur form), from
/// the Hessenberg QR iteration of `Schur::try_new` with nalgebra's default ε, at most
/// 30·max(10, n) sweeps. `None` if an entry is not finite, the iteration does not converge
/// within that limit, or an eigenvalue comes out non-finite. A 0 × 0 matrix has none.
///
/// ```
/// use flexarm_dynamics::{linalg, nalgebra::DMatrix};
/// // A harmonic oscillator of 2 rad/s: ±2i.
/// let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -4.0, 0.0]);
/// let ev = linalg::complex_eigenvalues(&a).expect("converges");
/// assert!(ev.iter().all(|l| l.re.abs() < 1e-12 && (l.im.abs() - 2.0).abs() < 1e-12));
/// assert!(linalg::complex_eigenvalues(&DMatrix::from_element(2, 2, f64::NAN)).is_none());
/// ```
///
/// # Panics
/// If `a` is not square.
#[track_caller]
pub fn complex_eigenvalues(a: &DMatrix<f64>) -> Option<Vec<Complex<f64>>> {
    let n = a.nrows();
    assert_eq!(a.ncols(), n, "complex_eigenvalues: a square matrix");
    if n == 0 {
        return Some(Vec::new());
    }
    if !finite(a) {
        return None;
    }
    let schur = Schur::try_new(a.clone(), f64::EPSILON, schur_limit(n))?;
    let ev: Vec<Complex<f64>> = schur.complex_eigenvalues().iter().copied().collect();
    ev.iter()
        .all(|l| l.re.is_finite() && l.im.is_finite())
        .then_some(ev)
}

/// The singular value decomposition of `m` (singular values decreasing, as `Matrix::svd`), with
/// U and Vᵀ as asked, from `SVD::try_new` with the ε of `Matrix::svd` (5 f64::EPSILON) and at
/// most 6·k² sweeps, k = min(rows, columns) (after LAPACK xBDSQR's 6k², which counts
/// rotations where nalgebra counts sweeps: a looser bound, still finite). `None` for an empty
/// matrix (nalgebra's SVD needs one row and one column), an entry that is not finite, or an
/// iteration that does not converge within that limit.
///
/// ```
/// use flexarm_dynamics::{linalg, nalgebra::DMatrix};
/// let m = DMatrix::from_row_slice(2, 2, &[3.0, 0.0, 0.0, -5.0]);
/// let svd = linalg::svd(m, false, true).expect("converges");
/// assert_eq!(svd.singular_values.as_slice(), &[5.0, 3.0]);
/// ```
pub fn svd<T: ComplexField<RealField = f64>>(
    m: DMatrix<T>,
    compute_u: bool,
    compute_v: bool,
) -> Option<SVD<T, Dyn, Dyn>> {
    let k = m.nrows().min(m.ncols());
    if k == 0 || !finite(&m) {
        return None;
    }
    SVD::try_new(m, compute_u, compute_v, 5.0 * f64::EPSILON, 6 * k * k)
}

/// The eigenvalues of the real symmetric matrix `m` (unordered, as `SymmetricEigen::new`), from
/// `SymmetricEigen::try_new` with nalgebra's default ε and at most 30·max(10, n) implicit QR
/// steps (LAPACK xSTEQR's limit is 30·n). `None` if an entry is not finite or the iteration does
/// not converge within that limit. Only the lower triangle is read; a 0 × 0 matrix has none.
///
/// ```
/// use flexarm_dynamics::{linalg, nalgebra::DMatrix};
/// let m = DMatrix::from_row_slice(2, 2, &[2.0, 1.0, 1.0, 2.0]);
/// let mut ev: Vec<f64> = linalg::symmetric_eigenvalues(m).expect("converges").iter().copied().collect();
/// ev.sort_by(f64::total_cmp);
/// assert!((ev[0] - 1.0).abs() < 1e-14 && (ev[1] - 3.0).abs() < 1e-14);
/// ```
///
/// # Panics
/// If `m` is not square.
#[track_caller]
pub fn symmetric_eigenvalues(m: DMatrix<f64>) -> Option<DVector<f64>> {
    let n = m.nrows();
    assert_eq!(m.ncols(), n, "symmetric_eigenvalues: a square matrix");
    if n == 0 {
        return Some(DVector::zeros(0));
    }
    if !finite(&m) {
        return None;
    }
    SymmetricEigen::try_new(m, f64::EPSILON, schur_limit(n)).map(|e| e.eigenvalues)
}

#[cfg(test)]
mod tests {
    use super::{complex_eigenvalues, svd, symmetric_eigenvalues};
    use nalgebra::{Complex, DMatrix, SymmetricEigen};

    /// Deterministic entries in (−1, 1).
    fn matrix(n: usize, seed: usize) -> DMatrix<f64> {
        DMatrix::from_fn(n, n, |i, j| {
            (1.0 + ((seed * 31 + i * 7 + j * 13) as f64) * 0.618_033_988_749_895).sin()
        })
    }

    /// Where nalgebra's unbounded calls converge, the bounded ones give their results bit for
    /// bit (the same algorithm and ε): eigenvalues of non-symmetric matrices, singular values
    /// and Vᵀ, symmetric eigenvalues, for n = 1 … 40.
    #[test]
    fn converged_results_are_the_unbounded_calls_bit_for_bit() {
        for n in 1..=40 {
            let a = matrix(n, n);
            let ours = complex_eigenvalues(&a).expect("converges");
            let theirs: Vec<Complex<f64>> = a.complex_eigenvalues().iter().copied().collect();
            assert_eq!(ours, theirs, "n = {n}");
            let s = svd(a.clone(), false, true).expect("converges");
            let t = a.clone().svd(false, true);
            assert_eq!(s.singular_values, t.singular_values, "n = {n}");
            assert_eq!(s.v_t, t.v_t, "n = {n}");
            let sym = &a + a.transpose();
            let e = symmetric_eigenvalues(sym.clone()).expect("converges");
            assert_eq!(e, SymmetricEigen::new(sym).eigenvalues, "n = {n}");
        }
    }

    /// The eigenvalues against a second method: the characteristic polynomial's roots of a
    /// companion matrix, here (s − 1)(s − 2)(s − 3) = s³ − 6s² + 11s − 6.
    #[test]
    fn eigenvalues_of_a_companion_matrix_are_its_polynomials_roots() {
        let a = DMatrix::from_row_slice(3, 3, &[6.0, -11.0, 6.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]);
        let mut ev: Vec<f64> = complex_eigenvalues(&a)
            .expect("converges")
            .iter()
            .map(|l| {
                assert!(l.im.abs() < 1e-12, "{l}");
                l.re
            })
            .collect();
        ev.sort_by(f64::total_cmp);
        for (l, r) in ev.iter().zip([1.0, 2.0, 3.0]) {
            assert!((l - r).abs() < 1e-12, "{ev:?}");
        }
    }

    /// Non-finite entries end with `None` at once (the unbounded calls do not return on
    /// them); empty matrices as documented.
    #[test]
    fn what_cannot_converge_is_refused_and_returns() {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let mut a = matrix(5, 1);
            a[(2, 3)] = bad;
            assert!(complex_eigenvalues(&a).is_none(), "{bad}");
            assert!(svd(a.clone(), true, true).is_none(), "{bad}");
            assert!(symmetric_eigenvalues(a).is_none(), "{bad}");
        }
        assert!(complex_eigenvalues(&DMatrix::zeros(0, 0)) == Some(Vec::new()));
        assert_eq!(
            symmetric_eigenvalues(DMatrix::zeros(0, 0)).map(|e| e.len()),
            Some(0)
        );
        assert!(svd(DMatrix::<f64>::zeros(0, 3), false, true).is_none());
    }

    /// Finite input on which nalgebra's QR iteration stalls: the 4 × 4 and 8 × 8 cyclic
    /// permutations (eigenvalues the 4th and 8th roots of unity, all of modulus one, which
    /// its shifts do not separate). The unbounded `complex_eigenvalues` never returns on them
    /// (nor does `Schur::try_new` within 10⁵ sweeps); the bounded one ends with `None` after
    /// its 30·max(10, n) sweeps. The 5 × 5 one converges, to the 5th roots of unity.
    #[test]
    fn a_stalling_iteration_ends_at_the_limit() {
        let cyclic =
            |n: usize| DMatrix::from_fn(n, n, |i, j| f64::from(u8::from((i + 1) % n == j)));
        for n in [4, 8] {
            assert!(complex_eigenvalues(&cyclic(n)).is_none(), "n = {n}");
            assert!(nalgebra::Schur::try_new(cyclic(n), f64::EPSILON, 100_000).is_none());
        }
        let ev = complex_eigenvalues(&cyclic(5)).expect("converges");
        assert!(ev.iter().all(|l| (l.norm() - 1.0).abs() < 1e-12), "{ev:?}");
        let one = ev
            .iter()
            .filter(|l| (*l - Complex::new(1.0, 0.0)).norm() < 1e-12)
            .count();
        assert_eq!(one, 1, "{ev:?}");
    }
}
