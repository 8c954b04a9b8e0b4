//! Measurement noise: adding it to a record ([`Record::with_noise`]) and estimating its level
//! from a signal ([`estimate_noise_std`]).

use crate::Record;
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use rand_distr::StandardNormal;

/// Φ⁻¹(3/4): the median of |Z| for a standard normal Z, so MAD / this is an unbiased
/// estimate of a Gaussian's standard deviation (asymptotically).
const MAD_TO_STD: f64 = 0.674_489_750_196_081_7;

/// The order k of the differences [`estimate_noise_std`] takes.
const ORDER: usize = 3;

/// C(2k, k) for k = [`ORDER`]: the variance of the k-th difference of unit white noise.
const DIFFERENCE_VARIANCE: f64 = 20.0;

impl Record {
    /// The record with independent Gaussian noise added to the measured channels: θ and, if
    /// present, the tip deflection. Each sample of a channel x gets noise of standard deviation
    /// |`relative`| · RMS(x), with RMS(x) = √(Σ x_k² / n) of that channel before the noise;
    /// t and the torque are unchanged.
    ///
    /// The noise is deterministic for a `seed` (a ChaCha8 generator, portable across platforms
    /// and `rand` versions; θ's noise is drawn first, then the tip deflection's).
    ///
    /// # Panics
    ///
    /// If `relative` is not finite.
    ///
    /// ```
    /// use flexarm_identify::Record;
    /// let r = Record::parse_csv("t,torque,theta\n0,1,1\n0.1,1,-1\n0.2,1,1\n", "r")?;
    /// let noisy = r.with_noise(0.01, 7);
    /// assert_eq!(noisy, r.with_noise(0.01, 7));
    /// assert_eq!(noisy.t, r.t);
    /// assert_ne!(noisy.theta, r.theta);
    /// # Ok::<(), flexarm_identify::IdentifyError>(())
    /// ```
    pub fn with_noise(&self, relative: f64, seed: u64) -> Record {
        assert!(
            relative.is_finite(),
            "Record::with_noise: relative noise level {relative} is not finite"
        );
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut out = self.clone();
        add_noise(&mut out.theta, relative.abs(), &mut rng);
        if let Some(tip) = out.tip_deflection.as_mut() {
            add_noise(tip, relative.abs(), &mut rng);
        }
        out
    }
}

fn add_noise(x: &mut [f64], relative: f64, rng: &mut ChaCha8Rng) {
    let std = relative * rms(x);
    for v in x {
        let z: f64 = rng.sample(StandardNormal);
        *v += std * z;
    }
}

/// The root mean square √(Σ x_k² / n); 0 for an empty slice.
pub fn rms(x: &[f64]) -> f64 {
    if x.is_empty() {
        0.0
    } else {
        (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
    }
}

/// Estimates the standard deviation σ of white noise on a smooth, finely sampled signal
/// x_k = s(t_k) + e_k, from the median absolute deviation of its third differences.
///
/// Derivation. The k-th difference Δᵏx_n = Σ_j (−1)ʲ C(k, j) x_{n+j} of the smooth part is
/// hᵏ s⁽ᵏ⁾ + O(hᵏ⁺¹), negligible when the sampling interval h is fine; of the noise it is a sum of
/// independent terms with variance σ² Σ_j C(k, j)² = C(2k, k) σ² (Vandermonde's identity),
/// 20 σ² for k = 3. For Gaussian noise Δᵏe is Gaussian, and the median absolute deviation
/// MAD = median |d − median d| of a Gaussian sample divided by Φ⁻¹(3/4) ≈ 0.6745 estimates its
/// standard deviation, so σ̂ = MAD / (0.6745 · √20). The median makes the estimate robust to the
/// few differences a kink or outlier spoils. Neighbouring differences are correlated, which
/// leaves the estimate consistent but makes it scatter somewhat more than for independent
/// samples.
///
/// Returns NaN for fewer than 4 samples or if any sample is not finite.
///
/// ```
/// use flexarm_identify::estimate_noise_std;
/// // A smooth signal alone has (almost) no noise.
/// let x: Vec<f64> = (0..1000).map(|k| (k as f64 * 1e-3).sin()).collect();
/// assert!(estimate_noise_std(&x) < 1e-9);
/// ```
pub fn estimate_noise_std(signal: &[f64]) -> f64 {
    if signal.len() <= ORDER || signal.iter().any(|v| !v.is_finite()) {
        return f64::NAN;
    }
    let mut d: Vec<f64> = signal
        .windows(ORDER + 1)
        .map(|w| w[3] - 3.0 * w[2] + 3.0 * w[1] - w[0])
        .collect();
    let center = median(&mut d);
    for v in &mut d {
        *v = (*v - center).abs();
    }
    median(&mut d) / MAD_TO_STD / DIFFERENCE_VARIANCE.sqrt()
}

/// The median of a non-empty slice of finite numbers (reorders it).
fn median(x: &mut [f64]) -> f64 {
    let n = x.len();
    let mid = n / 2;
    let (_, &mut upper, _) = x.select_nth_unstable_by(mid, f64::total_cmp);
    if n % 2 == 1 {
        upper
    } else {
        let lower = x[..mid].iter().copied().fold(f64::NEG_INFINITY, f64::max);
        0.5 * (lower + upper)
    }
}
