//! The clamped-mass frequency equation of §2 of the paper and its roots β_1 < β_2 < ….

use crate::ModesError;
use crate::error::non_finite;
use std::f64::consts::PI;

/// The largest basis the eigenproblem accepts: [`frequency_roots`], [`crate::ModeShapes`] and
/// [`crate::ModalQuantities`] refuse more modes with [`ModesError::TooManyModes`] before
/// allocating anything. At the limit the root search scans about 64·10⁶ grid points (a couple
/// of seconds) and the shapes take a few tens of MB; far beyond any assumed-mode model.
pub const MAX_MODES: usize = 1_000_000;

/// The frequency equation exactly as printed in §2 of the paper:
///
/// (1 + cos β cosh β) − Mβ (sin β cosh β − cos β sinh β) − Jβ³ (sin β cosh β + cos β sinh β)
/// + MJβ⁴ (1 − cos β cosh β),
///
/// with M = M_L/(ρAL) and J = J_L/(ρAL³). It overflows f64 for β ≳ 710 (cosh β); root
/// finding uses [`frequency_equation_scaled`] instead.
pub fn frequency_equation(beta: f64, mass_ratio: f64, inertia_ratio: f64) -> f64 {
    let (s, c) = beta.sin_cos();
    let (sh, ch) = (beta.sinh(), beta.cosh());
    let (m, j) = (mass_ratio, inertia_ratio);
    (1.0 + c * ch) - m * beta * (s * ch - c * sh) - j * beta.powi(3) * (s * ch + c * sh)
        + m * j * beta.powi(4) * (1.0 - c * ch)
}

/// The frequency equation divided by the positive factor cosh β · (1 + Mβ + Jβ³ + MJβ⁴):
///
/// [(sech β + cos β) − Mβ (sin β − cos β tanh β) − Jβ³ (sin β + cos β tanh β)
///  + MJβ⁴ (sech β − cos β)] / (1 + Mβ + Jβ³ + MJβ⁴).
///
/// It has the same roots and signs as [`frequency_equation`], stays of order one for every β
/// (no overflow for any finite β), and is what the root search evaluates.
pub fn frequency_equation_scaled(beta: f64, mass_ratio: f64, inertia_ratio: f64) -> f64 {
    BetaTerms::new(beta).eval(mass_ratio, inertia_ratio)
}

/// The parts of [`frequency_equation_scaled`] that depend on β alone (sin, cos, sech, tanh,
/// β³, β⁴): computed once, they serve every payload (M, J). [`BetaTerms::eval`] finishes the
/// evaluation with exactly the operations of the one-shot function, so the value is the same
/// to the last bit.
#[derive(Debug, Clone, Copy)]
pub(crate) struct BetaTerms {
    beta: f64,
    /// sech β + cos β, sin β − cos β tanh β, sin β + cos β tanh β, sech β − cos β.
    t: [f64; 4],
    b3: f64,
    b4: f64,
}

/// β below which [`BetaTerms`] takes its four terms from the Krylov–Duncan series.
const SERIES_MAX_BETA: f64 = 1.0;

impl BetaTerms {
    pub(crate) fn new(beta: f64) -> Self {
        let t = if beta < SERIES_MAX_BETA {
            Self::series_terms(beta)
        } else {
            let (s, c) = beta.sin_cos();
            // sech and tanh from e^{-2β}, which underflows gracefully to 0 for large β.
            let e2 = (-2.0 * beta).exp();
            let sech = 2.0 * (-beta).exp() / (1.0 + e2);
            let tanh = (1.0 - e2) / (1.0 + e2);
            [sech + c, s - c * tanh, s + c * tanh, sech - c]
        };
        let b3 = beta * beta * beta;
        let b4 = b3 * beta;
        Self { beta, t, b3, b4 }
    }

    /// The four terms for small β without cancellation. With the Krylov–Duncan functions
    /// S, T, U, V (cosh = S + U, cos = S − U, sinh = T + V, sin = T − V):
    /// sech + cos = (2 + (S − 1)(S + 1) − U²)/cosh, sin − cos tanh = 2(TU − SV)/cosh,
    /// sin + cos tanh = 2(ST − UV)/cosh, sech − cos = (U² − (S − 1)(S + 1))/cosh. The direct
    /// forms lose digits like 1/β² (sin β − cos β tanh β = 2β³/3 + … is a difference of two
    /// numbers ≈ β), so the first root of a heavy payload, β₁ ≈ (3/M)^{1/4}, lost digits like
    /// √M: relative errors 4·10⁻¹², 3·10⁻⁶ and 10⁻³ at M = 10⁸, 10¹⁶ and 10²⁰, and no root at
    /// all from about M = 10²⁴ on.
    fn series_terms(beta: f64) -> [f64; 4] {
        let (sm1, t, u, v) = krylov_duncan_small(beta);
        let s = 1.0 + sm1;
        let cosh = s + u;
        let ss = sm1 * (s + 1.0); // S² − 1
        [
            (2.0 + ss - u * u) / cosh,
            2.0 * (t * u - s * v) / cosh,
            2.0 * (s * t - u * v) / cosh,
            (u * u - ss) / cosh,
        ]
    }

    /// (sech β + cos β, sin β − cos β tanh β, sin β + cos β tanh β, sech β − cos β).
    pub(crate) fn terms(&self) -> [f64; 4] {
        self.t
    }

    fn eval(&self, m: f64, j: f64) -> f64 {
        let Self { beta, t, b3, b4 } = *self;
        let num = t[0] - m * beta * t[1] - j * b3 * t[2] + m * j * b4 * t[3];
        num / (1.0 + m * beta + j * b3 + m * j * b4)
    }
}

/// (S − 1, T, U, V)(x) for 0 ≤ x < 1, S = Σ x^{4k}/(4k)!, T = Σ x^{4k+1}/(4k+1)!, … (all terms
/// positive, each sum to full relative precision: the series stops when every sum has its
/// leading term and the next term is below 10⁻¹⁸ of the smallest sum, S − 1 ≈ x⁴/24).
fn krylov_duncan_small(x: f64) -> (f64, f64, f64, f64) {
    let mut sums = [0.0; 4];
    let mut term = x;
    for n in 1..64usize {
        sums[n % 4] += term;
        term *= x / (n as f64 + 1.0);
        if n >= 4 && term <= 1e-18 * sums[0] {
            break;
        }
    }
    (sums[0], sums[1], sums[2], sums[3])
}

/// The β-only terms at the scan points of [`frequency_roots`] that start at β = 1/4, kept
/// across calls: the scan grid depends on (M, J) only through its start
/// 0.25·min(1, (M/3 + J)^{−1/4}), which is the same 1/4 for every payload with M/3 + J ≤ 1, so
/// a search over payloads (the identification) evaluates sin, cos and the exponentials of that
/// scan once instead of at every payload. The roots are bit-for-bit those of
/// [`frequency_roots`].
#[derive(Debug, Clone, Default)]
pub(crate) struct ScanCache {
    points: Vec<BetaTerms>,
}

impl ScanCache {
    /// The most scan points kept (the first 1024 reach β ≈ 50, about 15 modes).
    const MAX_POINTS: usize = 1024;

    /// [`frequency_roots`] with the scan's β-only terms taken from (and added to) the cache.
    pub(crate) fn frequency_roots(
        &mut self,
        n: usize,
        mass_ratio: f64,
        inertia_ratio: f64,
    ) -> Result<Vec<f64>, ModesError> {
        let mut common = false;
        roots_with(n, mass_ratio, inertia_ratio, |k, beta| {
            if k == 0 {
                common = beta == COMMON_START;
            }
            if !common {
                return None;
            }
            if let Some(t) = self.points.get(k) {
                debug_assert_eq!(t.beta.to_bits(), beta.to_bits());
                return Some(*t);
            }
            let t = BetaTerms::new(beta);
            if k == self.points.len() && k < Self::MAX_POINTS {
                self.points.push(t);
            }
            Some(t)
        })
    }
}

/// The scan's start for every payload with M/3 + J ≤ 1.
const COMMON_START: f64 = 0.25;

/// Certain signs of the frequency equation along the scan's constant-step part (step π/64),
/// without sin, cos or exp at most points.
///
/// sin β, cos β and e^{−β} are carried from one scan point to the next by the rotation and
/// the factor of one step (and recomputed with libm every [`FastSign::RESEED`] steps); the
/// equation's numerator is then evaluated from them with a rigorous bound on its difference
/// from the numerator that [`frequency_equation_scaled`] computes at the same β. Where the
/// value exceeds the bound its sign is the sign of the exact evaluation (which is then finite
/// and neither zero nor subnormal); elsewhere the scan evaluates exactly. The scan's decisions,
/// and so its brackets and roots, are therefore those of the exact scan, bit for bit.
///
/// Bound (u = 2⁻⁵³, j steps since the last libm values, B ≥ β): libm's sin, cos, exp are
/// within 1 ulp; each rotation adds at most 10u; the scan points β_{i+1} = fl(β_i + h) drift
/// from β_r + jh by at most j·u·B. So |Δsin|, |Δcos| ≤ (4 + j(12 + B))u, the relative error of
/// e^{−β} is η ≤ (4 + j(3 + B))u, and sech, tanh (from e^{−β} and its square) are within
/// 4η + 9u. With Δ the largest of these, the numerator moves by at most 3.01·Δ·D, and the
/// rounding of the two evaluations adds at most 40u·D, D = 1 + Mβ + Jβ³ + MJβ⁴. The
/// threshold is four times that plus D·10⁻²⁹⁰ (against underflow of num/D).
struct FastSign {
    m: f64,
    j: f64,
    /// cos h, sin h, e^{−h} of the step h = π/64.
    ch: f64,
    sh: f64,
    eh: f64,
    s: f64,
    c: f64,
    e: f64,
    /// Steps since the last libm values (`usize::MAX`: none yet).
    steps: usize,
}

impl FastSign {
    /// libm values at least every this many steps.
    const RESEED: usize = 16;
    /// The scan's constant step.
    const STEP: f64 = PI / 64.0;

    /// `None` unless every term of the numerator stays far from overflow up to `beta_max`
    /// (then the exact evaluation cannot be NaN anywhere in the scan).
    fn new(m: f64, j: f64, beta_max: f64) -> Option<Self> {
        let bm = beta_max + 1.0;
        let d_max = 1.0 + m * bm + j * bm * bm * bm + m * j * bm * bm * bm * bm;
        if d_max.is_nan() || d_max >= 1e300 {
            return None;
        }
        let (sh, ch) = Self::STEP.sin_cos();
        Some(Self {
            m,
            j,
            ch,
            sh,
            eh: (-Self::STEP).exp(),
            s: 0.0,
            c: 0.0,
            e: 0.0,
            steps: usize::MAX,
        })
    }

    /// Advances to the scan point `beta` reached by the step `h` (called at every scan point,
    /// in order); the sign of the exact scaled equation at `beta` if it is certain.
    fn sign(&mut self, beta: f64, h: f64) -> Option<f64> {
        if h != Self::STEP {
            self.steps = usize::MAX;
            return None;
        }
        if self.steps >= Self::RESEED {
            (self.s, self.c) = beta.sin_cos();
            self.e = (-beta).exp();
            self.steps = 0;
        } else {
            let (s, c) = (self.s, self.c);
            self.s = s * self.ch + c * self.sh;
            self.c = c * self.ch - s * self.sh;
            self.e *= self.eh;
            self.steps += 1;
        }
        let (m, j, s, c, e) = (self.m, self.j, self.s, self.c, self.e);
        let e2 = e * e;
        let r = 1.0 / (1.0 + e2);
        let sech = 2.0 * e * r;
        let tanh = (1.0 - e2) * r;
        let b3 = beta * beta * beta;
        let b4 = b3 * beta;
        let num = (sech + c) - m * beta * (s - c * tanh) - j * b3 * (s + c * tanh)
            + m * j * b4 * (sech - c);
        let d = 1.0 + m * beta + j * b3 + m * j * b4;
        const U: f64 = f64::EPSILON / 2.0;
        let steps = self.steps as f64;
        let trig = (4.0 + steps * (12.0 + beta)) * U;
        let eta = (4.0 + steps * (3.0 + beta)) * U;
        let delta = trig.max(4.0 * eta + 9.0 * U) + 1e-300;
        let threshold = 4.0 * ((3.01 * delta + 40.0 * U) * d + 1e-290 * d);
        (num.abs() > threshold).then(|| num.signum())
    }
}

fn check_ratio(field: &'static str, value: f64) -> Result<(), ModesError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(ModesError::InvalidParameter {
            field,
            value,
            reason: "must be finite and >= 0",
        })
    }
}

/// The first `n` positive roots β_1 < … < β_n of the frequency equation for dimensionless
/// payload M = `mass_ratio`, J = `inertia_ratio` (paper §2).
///
/// Method: [`frequency_equation_scaled`] is scanned on a grid whose step never exceeds π/64
/// (the roots are asymptotically π apart for every M, J) and is finer near β = 0, where large
/// payloads push the first roots; each sign change is refined by Brent's method to full
/// precision. A root that falls exactly on a grid point is taken once.
///
/// # Errors
/// [`ModesError::TooManyModes`] for `n` > [`MAX_MODES`] (checked before any
/// allocation), [`ModesError::InvalidParameter`] for negative or non-finite ratios,
/// [`ModesError::NonFinite`] if the equation evaluates to NaN (ratios so large that
/// MJβ⁴ overflows), [`ModesError::RootSearch`] if fewer than `n` roots are found.
pub fn frequency_roots(
    n: usize,
    mass_ratio: f64,
    inertia_ratio: f64,
) -> Result<Vec<f64>, ModesError> {
    roots_with(n, mass_ratio, inertia_ratio, |_, _| None)
}

/// The scan of [`frequency_roots`]. `cached(k, β)` may give the β-only terms at the k-th scan
/// point β (k = 0 is the start); where it does not, the scan asks [`FastSign`] for a certain
/// sign and evaluates [`frequency_equation_scaled`] only where the sign is not certain or a
/// bracket needs the values. Every value the scan uses is the exact one.
fn roots_with(
    n: usize,
    mass_ratio: f64,
    inertia_ratio: f64,
    mut cached: impl FnMut(usize, f64) -> Option<BetaTerms>,
) -> Result<Vec<f64>, ModesError> {
    if n > MAX_MODES {
        return Err(ModesError::TooManyModes {
            requested: n,
            limit: MAX_MODES,
        });
    }
    check_ratio("mass_ratio", mass_ratio)?;
    check_ratio("inertia_ratio", inertia_ratio)?;
    let f = |b: f64| frequency_equation_scaled(b, mass_ratio, inertia_ratio);
    let nan = |b: f64, v: f64| {
        non_finite(
            format!("the frequency equation at beta = {b:e}"),
            v,
            mass_ratio,
            inertia_ratio,
        )
    };
    let mut roots = Vec::with_capacity(n);
    // Near 0 the equation is 2 − (2M/3 + 2J) β⁴ + …, so no root lies below
    // (3/(M + 3J))^{1/4}/2; start well under it.
    let small = (1.0 / (mass_ratio / 3.0 + inertia_ratio + 1e-300)).powf(0.25);
    let mut a = 0.25 * small.min(1.0);
    let first = cached(0, a);
    let fa0 = match first {
        Some(t) => t.eval(mass_ratio, inertia_ratio),
        None => f(a),
    };
    if fa0.is_nan() {
        return Err(nan(a, fa0));
    }
    // The exact value at a, or (None) only its certain, nonzero sign `sa`.
    let mut fa = Some(fa0);
    let mut sa = fa0.signum();
    // Asymptotically β_n ≈ (n − 1/2)π; leave generous headroom before giving up.
    let beta_max = (n as f64 + 2.0) * PI + 10.0;
    // A cached scan has every value at hand; the others take certain signs where they can.
    let mut fast = match first {
        Some(_) => None,
        None => FastSign::new(mass_ratio, inertia_ratio, beta_max),
    };
    let mut k = 0;
    while roots.len() < n && a < beta_max {
        let h = (a / 8.0).min(PI / 64.0);
        let b = a + h;
        k += 1;
        let sign = fast.as_mut().and_then(|s| s.sign(b, h));
        let fb = match cached(k, b) {
            Some(t) => t.eval(mass_ratio, inertia_ratio),
            None => match sign {
                // f(b) ≠ 0 with the sign of f(a) (or f(a) = 0): no root in (a, b].
                Some(sb) if fa == Some(0.0) || (fa != Some(0.0) && sa == sb) => {
                    a = b;
                    fa = None;
                    sa = sb;
                    continue;
                }
                _ => f(b),
            },
        };
        if fb.is_nan() {
            return Err(nan(b, fb));
        }
        if fb == 0.0 {
            roots.push(b);
        } else {
            let fa = fa.unwrap_or_else(|| f(a));
            if fa != 0.0 && fa.signum() != fb.signum() {
                roots.push(brent(&f, a, b, fa, fb));
            }
        }
        a = b;
        fa = Some(fb);
        sa = fb.signum();
    }
    if roots.len() < n {
        return Err(ModesError::RootSearch {
            found: roots.len(),
            requested: n,
            beta_max: a,
        });
    }
    Ok(roots)
}

/// A root of `f` in the bracket [a, b] by Brent's method, to a few ulps, or `None` if
/// f(a) and f(b) have the same sign (or either is NaN).
pub fn find_root_bracketed(f: impl Fn(f64) -> f64, a: f64, b: f64) -> Option<f64> {
    let (fa, fb) = (f(a), f(b));
    if fa == 0.0 {
        return Some(a);
    }
    if fb == 0.0 {
        return Some(b);
    }
    if fa.signum() == fb.signum() || fa.is_nan() || fb.is_nan() {
        return None;
    }
    Some(brent(&f, a, b, fa, fb))
}

/// Brent's method on a bracket [a, b] with f(a)·f(b) < 0, to a tolerance of a few ulps.
///
/// Written out here (≈40 lines, the classical algorithm of Brent 1973) rather than pulled in as
/// a dependency: the bracket is always valid by construction, so no general solver API is
/// needed.
fn brent(f: &impl Fn(f64) -> f64, mut a: f64, mut b: f64, mut fa: f64, mut fb: f64) -> f64 {
    let mut c = a;
    let mut fc = fa;
    let mut d = b - a;
    let mut e = d;
    for _ in 0..200 {
        if fb.signum() == fc.signum() {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol = 2.0 * f64::EPSILON * b.abs() + 1e-300;
        let m = 0.5 * (c - b);
        if m.abs() <= tol || fb == 0.0 {
            return b;
        }
        if e.abs() >= tol && fa.abs() > fb.abs() {
            let s = fb / fa;
            let (mut p, mut q);
            if a == c {
                p = 2.0 * m * s;
                q = 1.0 - s;
            } else {
                let qq = fa / fc;
                let r = fb / fc;
                p = s * (2.0 * m * qq * (qq - r) - (b - a) * (r - 1.0));
                q = (qq - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * m * q - (tol * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = m;
                e = m;
            }
        } else {
            d = m;
            e = m;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol { d } else { tol.copysign(m) };
        fb = f(b);
    }
    b
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The scan as it was before the cache and the certain signs: every scan point evaluated
    /// by [`frequency_equation_scaled`].
    fn reference_roots(n: usize, m: f64, j: f64) -> Result<Vec<f64>, ModesError> {
        if n > MAX_MODES {
            return Err(ModesError::TooManyModes {
                requested: n,
                limit: MAX_MODES,
            });
        }
        check_ratio("mass_ratio", m)?;
        check_ratio("inertia_ratio", j)?;
        let f = |b: f64| frequency_equation_scaled(b, m, j);
        let mut roots = Vec::with_capacity(n);
        let small = (1.0 / (m / 3.0 + j + 1e-300)).powf(0.25);
        let mut a = 0.25 * small.min(1.0);
        let mut fa = f(a);
        if fa.is_nan() {
            return Err(non_finite(
                format!("the frequency equation at beta = {a:e}"),
                fa,
                m,
                j,
            ));
        }
        let beta_max = (n as f64 + 2.0) * PI + 10.0;
        while roots.len() < n && a < beta_max {
            let h = (a / 8.0).min(PI / 64.0);
            let b = a + h;
            let fb = f(b);
            if fb.is_nan() {
                return Err(non_finite(
                    format!("the frequency equation at beta = {b:e}"),
                    fb,
                    m,
                    j,
                ));
            }
            if fb == 0.0 {
                roots.push(b);
            } else if fa != 0.0 && fa.signum() != fb.signum() {
                roots.push(brent(&f, a, b, fa, fb));
            }
            a = b;
            fa = fb;
        }
        if roots.len() < n {
            return Err(ModesError::RootSearch {
                found: roots.len(),
                requested: n,
                beta_max: a,
            });
        }
        Ok(roots)
    }

    fn bits(r: Result<Vec<f64>, ModesError>) -> Result<Vec<u64>, String> {
        r.map(|v| v.iter().map(|b| b.to_bits()).collect())
            .map_err(|e| format!("{e:?}"))
    }

    /// The plain and the cached scan return the roots (and errors) of the reference scan to
    /// the last bit: payloads on and off the common start, extreme ratios, up to 300 modes,
    /// and a full cache.
    #[test]
    fn scans_are_bit_identical_to_the_reference() {
        let mut cache = ScanCache::default();
        let ratios = [
            0.0, 1e-9, 1e-3, 0.0317, 0.120486, 0.5, 1.0, 2.9, 3.0, 7.5, 100.0, 1e4, 1e8, 1e40,
            1e150,
        ];
        for n in [1, 2, 3, 7, 20, 300] {
            for &m in &ratios {
                for &j in &ratios {
                    let want = bits(reference_roots(n, m, j));
                    assert_eq!(
                        bits(frequency_roots(n, m, j)),
                        want,
                        "n = {n}, M = {m}, J = {j}"
                    );
                    let cached = bits(cache.frequency_roots(n, m, j));
                    assert_eq!(cached, want, "cached, n = {n}, M = {m}, J = {j}");
                }
            }
        }
        assert_eq!(cache.points.len(), ScanCache::MAX_POINTS);
        for (m, j) in [(-1.0, 0.0), (0.0, f64::NAN), (f64::INFINITY, 0.0)] {
            let want = bits(reference_roots(2, m, j));
            assert!(want.is_err());
            assert_eq!(bits(frequency_roots(2, m, j)), want);
            assert_eq!(bits(cache.frequency_roots(2, m, j)), want);
        }
    }

    /// The same on pseudo-random payloads over twenty decades (log-uniform, and exact zeros).
    #[test]
    fn scans_are_bit_identical_on_random_payloads() {
        let mut cache = ScanCache::default();
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        let mut uniform = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for i in 0..3000 {
            let (u1, u2, u3, u4) = (uniform(), uniform(), uniform(), uniform());
            let ratio = |u: f64, v: f64| {
                if u < 0.1 {
                    0.0
                } else {
                    10f64.powf(-10.0 + 20.0 * v)
                }
            };
            let (m, j) = (ratio(u1, u2), ratio(u3, u4));
            let n = [1, 2, 2, 2, 3, 5, 12][i % 7];
            let want = bits(reference_roots(n, m, j));
            assert_eq!(
                bits(frequency_roots(n, m, j)),
                want,
                "n = {n}, M = {m}, J = {j}"
            );
            assert_eq!(
                bits(cache.frequency_roots(n, m, j)),
                want,
                "n = {n}, M = {m}, J = {j}"
            );
        }
    }

    /// [`BetaTerms::eval`] is [`frequency_equation_scaled`] as it was written before the
    /// split, to the last bit, from β = 1 on (below, the series form of `series_terms`).
    #[test]
    fn split_evaluation_is_bit_identical() {
        for i in 0..2000 {
            let beta = 1.0 + 0.0173 * i as f64;
            for (m, j) in [
                (0.0, 0.0),
                (0.12, 0.0),
                (3.0, 0.5),
                (0.0, 40.0),
                (1e3, 1e-2),
            ] {
                let t = BetaTerms::new(beta);
                let (s, c) = beta.sin_cos();
                let e2 = (-2.0 * beta).exp();
                let sech = 2.0 * (-beta).exp() / (1.0 + e2);
                let tanh = (1.0 - e2) / (1.0 + e2);
                let b3 = beta * beta * beta;
                let b4 = b3 * beta;
                let num = (sech + c) - m * beta * (s - c * tanh) - j * b3 * (s + c * tanh)
                    + m * j * b4 * (sech - c);
                let direct = num / (1.0 + m * beta + j * b3 + m * j * b4);
                assert_eq!(t.eval(m, j).to_bits(), direct.to_bits(), "{beta} {m} {j}");
            }
        }
    }

    /// Below β = 1 the series terms agree with the direct trigonometric ones where those are
    /// accurate (β ≥ 0.1: within a few ulps times the cancellation factor 1/β²), and with the
    /// leading Taylor terms where they are not (β ≤ 10⁻⁴: sech + cos = 2 − β⁴/6,
    /// sin − cos tanh = 2β³/3, sin + cos tanh = 2β, sech − cos = β⁴/6, each to O(β⁴) relative).
    #[test]
    fn series_terms_are_accurate_for_small_beta() {
        for i in 0..=90 {
            let beta = 0.1 + 0.01 * i as f64;
            let (s, c) = beta.sin_cos();
            let (sech, tanh) = (1.0 / beta.cosh(), beta.tanh());
            let direct = [sech + c, s - c * tanh, s + c * tanh, sech - c];
            let series = BetaTerms::series_terms(beta);
            for k in 0..4 {
                let tol = 64.0 * f64::EPSILON / (beta * beta) * direct[k].abs().max(1.0);
                assert!(
                    (series[k] - direct[k]).abs() <= tol,
                    "β = {beta}, term {k}: {} vs {}",
                    series[k],
                    direct[k]
                );
            }
        }
        for beta in [1e-4, 1e-8, 1e-20, 1e-75] {
            let b4: f64 = beta * beta * beta * beta;
            let want = [
                2.0 - b4 / 6.0,
                2.0 * beta * beta * beta / 3.0,
                2.0 * beta,
                b4 / 6.0,
            ];
            let series = BetaTerms::series_terms(beta);
            for k in 0..4 {
                let rel = (series[k] - want[k]).abs() / want[k];
                assert!(
                    rel <= 1e-7 * (beta / 1e-4).powi(2) + 4.0 * f64::EPSILON,
                    "β = {beta}, term {k}: {} vs {}",
                    series[k],
                    want[k]
                );
            }
        }
    }

    /// A heavy tip mass on a light beam: the first root approaches the spring-mass value of
    /// Rayleigh's quotient with the static deflection shape, β₁⁴ = 3/(M + 33/140), whose
    /// relative error is O(M⁻²). The direct trigonometric form of the equation was off by
    /// 4·10⁻¹² at M = 10⁸ and 10⁻³ at 10²⁰, and lost the root from about 10²⁴ on.
    #[test]
    fn heavy_payload_first_root_is_the_spring_mass_one() {
        for m in [1e8, 1e12, 1e20, 1e40, 1e100, 1e200] {
            let beta = frequency_roots(1, m, 0.0).unwrap()[0];
            let want = (3.0 / (m + 33.0 / 140.0)).powf(0.25);
            assert!(
                (beta / want - 1.0).abs() < 1e-13,
                "M = {m}: β₁ = {beta:e}, spring-mass {want:e}"
            );
        }
    }
}
