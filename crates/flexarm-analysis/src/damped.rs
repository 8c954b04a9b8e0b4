//! Poles and zeros of the Kelvin–Voigt-damped exact link in the complex plane.
//!
//! Kelvin–Voigt damping is proportional to the stiffness: the dissipation c∫EI ẇ''² dx is c
//! times the rate of the strain energy, for the free-hub arm (the poles) and equally for the
//! arm constrained to y(η) ≡ 0 (its zero dynamics, whose eigenvalues are the zeros of G_y:
//! the constraint θ = −w(η)/η is linear and does not involve the damping). The undamped modes
//! of either problem therefore decouple the damped one (Rayleigh's classical damping): a mode
//! of eigenvalue μ of the undamped problem (μ = ω² for a root pair ±iω, μ = −σ² for a real
//! pair ±σ) obeys q̈ + cμ q̇ + μ q = 0, so its two damped roots solve
//!
//! s² + cμ s + μ = 0.
//!
//! [`ExactArm::damped_poles`] and [`ExactArm::damped_zeros`] map the axis roots of the
//! undamped link this way; tests/analysis/damped.rs checks every mapped root against the damped
//! transfer function itself (|G| collapses at a zero, |1/G| at a pole) and checks by the
//! argument principle that none is missing.
//!
//! The spectrum of a Kelvin–Voigt beam accumulates at s = −1/c (for μ → ∞ one root of each
//! pair tends to −1/c, the other to −∞): a disk |s| ≤ R contains finitely many roots only for
//! R < 1/c, and the functions refuse larger bounds. Within such a disk only underdamped modes
//! with ω ≤ R and real pairs with σ ≤ R/√(1 − cR) contribute (their roots have |s| = ω, and
//! the stable real root of a pair has |s| ≤ R exactly for σ ≤ R/√(1 − cR)).

use crate::AnalysisError;
use crate::exact::{ExactArm, Output};
use nalgebra::Complex;

type C = Complex<f64>;

/// The two roots of s² + cμ s + μ = 0, the one with the smaller imaginary part (or, real, the
/// smaller value) first.
fn damped_pair(c: f64, mu: f64) -> [C; 2] {
    let b = c * mu;
    let disc = b * b - 4.0 * mu;
    if disc < 0.0 {
        let (re, im) = (-b / 2.0, (-disc).sqrt() / 2.0);
        [C::new(re, -im), C::new(re, im)]
    } else {
        // The root of larger modulus without cancellation, the other from the product μ.
        let big = -(b + b.signum() * disc.sqrt()) / 2.0;
        let small = if big != 0.0 { mu / big } else { 0.0 };
        let (lo, hi) = if big < small {
            (big, small)
        } else {
            (small, big)
        };
        [C::new(lo, 0.0), C::new(hi, 0.0)]
    }
}

impl ExactArm {
    /// The largest bound the damped root maps accept: just below 1/c.
    fn check_damped_bound(&self, max_frequency: f64) -> Result<(), AnalysisError> {
        Self::check_bound(max_frequency)?;
        let c = self.kelvin_voigt();
        if c > 0.0 && max_frequency * c >= 1.0 {
            return Err(AnalysisError::AccumulationPoint {
                max_frequency,
                kelvin_voigt: c,
            });
        }
        Ok(())
    }

    /// The poles of the Kelvin–Voigt-damped link with |s| ≤ `max_frequency` (rad/s), besides
    /// the double rigid-body pole at s = 0 (undamped: rigid motion strains nothing), sorted by
    /// modulus (a pair: Im s < 0 first). Each free-hub frequency ω_i gives
    /// s = −cω_i²/2 ± iω_i√(1 − (cω_i/2)²) (see the [module docs](self)); undamped, ±iω_i of
    /// [`ExactArm::poles`].
    ///
    /// # Errors
    /// [`AnalysisError::FrequencyBound`], [`AnalysisError::AccumulationPoint`] for a
    /// bound at or beyond 1/c, [`AnalysisError::ScanRange`] beyond the range of the undamped
    /// scans ([`crate::MAX_SCAN_LAMBDA`]).
    pub fn damped_poles(&self, max_frequency: f64) -> Result<Vec<C>, AnalysisError> {
        self.check_damped_bound(max_frequency)?;
        let undamped = self.with_kelvin_voigt(0.0)?;
        let c = self.kelvin_voigt();
        let mut out: Vec<C> = undamped
            .poles(max_frequency)?
            .into_iter()
            .flat_map(|w| damped_pair(c, w * w))
            .filter(|s| s.norm() <= max_frequency)
            .collect();
        sort(&mut out);
        Ok(out)
    }

    /// The zeros of the transfer function to `output` of the Kelvin–Voigt-damped link with
    /// |s| ≤ `max_frequency` (rad/s), sorted by modulus: each undamped imaginary pair ±iω maps
    /// to the roots of s² + cω²s + ω², each real pair ±σ to those of s² − cσ²s − σ² (one
    /// positive, σ + cσ²/2 + …, one negative, −σ + cσ²/2 + …). Undamped, the axis zeros of
    /// [`ExactArm::zeros`], each pair as two numbers.
    ///
    /// # Errors
    /// As [`ExactArm::damped_poles`], and [`AnalysisError::Point`]; for a link point also
    /// [`AnalysisError::ScanRange`] where the real pairs the bound reaches, up to
    /// σ = R/√(1 − cR), pass the real-axis scan's range ([`crate::MAX_REAL_AXIS_DECAY`]); the
    /// error then gives the largest R accepted.
    pub fn damped_zeros(
        &self,
        output: Output,
        max_frequency: f64,
    ) -> Result<Vec<C>, AnalysisError> {
        self.check_damped_bound(max_frequency)?;
        let undamped = self.with_kelvin_voigt(0.0)?;
        let c = self.kelvin_voigt();
        // Real pairs up to σ = R/√(1 − cR) can have a root inside |s| ≤ R; imaginary pairs
        // only up to ω = R (|s| ≥ ω).
        let reach = max_frequency / (1.0 - c * max_frequency).sqrt();
        let z = undamped
            .zeros_to(output, max_frequency, reach)
            .map_err(|e| match e {
                // The real-axis limit L as a bound on R: the R whose reach is L, the positive
                // root of R² + cL²R − L² = 0, 2L/(√(c²L² + 4) + cL) (without cancellation).
                AnalysisError::ScanRange {
                    limit,
                    what: what @ "real-axis zero scan",
                    ..
                } => AnalysisError::ScanRange {
                    value: max_frequency,
                    limit: 2.0 * limit / ((c * c * limit * limit + 4.0).sqrt() + c * limit),
                    what,
                },
                e => e,
            })?;
        let imaginary = z
            .imaginary_axis
            .iter()
            .filter(|&&w| w <= max_frequency)
            .map(|&w| w * w);
        let real = z.real_axis.iter().map(|&sigma| -sigma * sigma);
        let mut out: Vec<C> = imaginary
            .chain(real)
            .flat_map(|mu| damped_pair(c, mu))
            .filter(|s| s.norm() <= max_frequency)
            .collect();
        sort(&mut out);
        Ok(out)
    }
}

fn sort(v: &mut [C]) {
    v.sort_by(|a, b| a.norm().total_cmp(&b.norm()).then(a.im.total_cmp(&b.im)));
}
