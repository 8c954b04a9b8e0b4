//! Physical modal quantities of a beam in a modal basis (paper §2).

use crate::{Beam, ModeBasis, ModeShapes, ModesError};

/// The modal quantities the paper's model needs, for a physical beam and a set of shapes.
///
/// The shapes may belong to a different (assumed) beam than the physical one: the paper's
/// "mismatch between the actual and the assumed boundary conditions".
#[derive(Debug, Clone, PartialEq)]
pub struct ModalQuantities {
    /// β_i of the shapes.
    pub beta: Vec<f64>,
    /// ω_i = β_i² √(EI/(ρAL⁴)) (rad/s): the natural frequencies of the clamped beam when the
    /// shapes are its own clamped-mass modes.
    pub angular_frequency: Vec<f64>,
    /// f_i = ω_i/(2π) (Hz).
    pub frequency_hz: Vec<f64>,
    /// k_i = EI/L³ ∫₀¹ (φ_i'')² dξ (force/length; paper §2, K).
    pub stiffness: Vec<f64>,
    /// σ_i = ρAL² ∫₀¹ φ_i ξ dξ (mass·length; paper §2).
    pub sigma: Vec<f64>,
    /// φ_ie (dimensionless).
    pub tip_value: Vec<f64>,
    /// φ'_ie = dφ_i/dξ(1) (dimensionless; divide by L for the physical slope).
    pub tip_slope: Vec<f64>,
}

impl ModalQuantities {
    /// The modal quantities of `beam` in the basis `shapes`.
    pub fn new(beam: &Beam, shapes: &ModeShapes) -> Self {
        let l = beam.length();
        let scale = beam.frequency_scale();
        let beta = shapes.betas();
        let angular_frequency: Vec<f64> = beta.iter().map(|b| b * b * scale).collect();
        Self {
            frequency_hz: angular_frequency
                .iter()
                .map(|w| w / (2.0 * std::f64::consts::PI))
                .collect(),
            angular_frequency,
            stiffness: shapes
                .curvature_integrals()
                .iter()
                .map(|c| beam.flexural_rigidity() / l.powi(3) * c)
                .collect(),
            sigma: shapes
                .first_moments()
                .iter()
                .map(|f| beam.mass_per_length() * l * l * f)
                .collect(),
            tip_value: shapes.tip_values(),
            tip_slope: shapes.tip_slopes(),
            beta,
        }
    }

    /// The first `n` modal quantities of `beam` in `basis`.
    pub fn for_beam(beam: &Beam, basis: ModeBasis, n: usize) -> Result<Self, ModesError> {
        Ok(Self::new(beam, &ModeShapes::for_beam(beam, basis, n)?))
    }
}
