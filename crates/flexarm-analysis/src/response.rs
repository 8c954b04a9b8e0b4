//! Frequency responses: magnitude (dB) and continuously unwrapped phase (degrees) of a transfer
//! function on s = iω, for the exact model ([`crate::ExactArm::transfer`]) and for the m-mode
//! linearization of flexarm-dynamics ([`modal_transfer`]).

use crate::AnalysisError;
use flexarm_dynamics::LinearModel;
use nalgebra::{Complex, DMatrix, DVector};

/// One point of a frequency response.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResponsePoint {
    /// ω (rad/s).
    pub omega: f64,
    /// 20 log₁₀ |G(iω)| (dB; −∞ at a zero, +∞ at an undamped pole).
    pub magnitude_db: f64,
    /// arg G(iω) in degrees, unwrapped: each value differs from the previous one by less than
    /// 180° (the principal value at the first frequency).
    pub phase_deg: f64,
}

/// `points` frequencies spaced evenly in log ω from `min` to `max` (rad/s), both included.
///
/// # Errors
/// [`AnalysisError::FrequencyBound`] unless 0 < min < max are finite, and for fewer
/// than 2 points.
pub fn log_grid(min: f64, max: f64, points: usize) -> Result<Vec<f64>, AnalysisError> {
    for v in [min, max] {
        if !(v.is_finite() && v > 0.0) {
            return Err(AnalysisError::FrequencyBound { value: v });
        }
    }
    if min >= max || points < 2 {
        return Err(AnalysisError::FrequencyBound { value: max });
    }
    let (a, b) = (min.ln(), max.ln());
    Ok((0..points)
        .map(|k| {
            if k + 1 == points {
                max
            } else {
                (a + (b - a) * k as f64 / (points - 1) as f64).exp()
            }
        })
        .collect())
}

/// The response of G on s = iω at each ω of `omegas`, the phase unwrapped continuously (a jump
/// of more than 180° between neighbouring frequencies is taken as a wrap of ±360°).
///
/// # Errors
/// The first error of `g`.
pub fn frequency_response(
    omegas: &[f64],
    mut g: impl FnMut(Complex<f64>) -> Result<Complex<f64>, AnalysisError>,
) -> Result<Vec<ResponsePoint>, AnalysisError> {
    let mut out: Vec<ResponsePoint> = Vec::with_capacity(omegas.len());
    for &omega in omegas {
        let v = g(Complex::new(0.0, omega))?;
        let mut phase = v.im.atan2(v.re).to_degrees();
        if let Some(prev) = out.last() {
            phase += 360.0 * ((prev.phase_deg - phase) / 360.0).round();
        }
        out.push(ResponsePoint {
            omega,
            magnitude_db: 20.0 * v.norm().log10(),
            phase_deg: phase,
        });
    }
    Ok(out)
}

/// G(s) = C (sI − A)⁻¹ B of the m-mode linearization (flexarm-dynamics'
/// `FlexibleArm::linearize`, output y(η)), by a dense complex LU solve (O(m³) per frequency,
/// meant for the m ≲ 100 of a Bode plot). Errors when s is an eigenvalue of A (a pole): then
/// [`AnalysisError::NonFiniteS`] names s.
///
/// # Errors
/// [`AnalysisError::NonFiniteS`] for a non-finite s or a pole of G.
pub fn modal_transfer(model: &LinearModel, s: Complex<f64>) -> Result<Complex<f64>, AnalysisError> {
    let n = model.a.nrows();
    let m = DMatrix::from_fn(n, n, |i, j| {
        let a = Complex::new(model.a[(i, j)], 0.0);
        if i == j { s - a } else { -a }
    });
    let b = DVector::from_fn(n, |i, _| Complex::new(model.b[i], 0.0));
    let x = m
        .lu()
        .solve(&b)
        .ok_or(AnalysisError::NonFiniteS { re: s.re, im: s.im })?;
    Ok((0..n).map(|i| x[i] * model.c[i]).sum())
}
