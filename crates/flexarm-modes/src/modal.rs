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
    ///
    /// With an extreme beam and many modes ω_i = β_i²√(EI/(ρAL⁴)) or k_i = EI/L³∫(φ_i'')² can
    /// overflow f64 here; [`ModalQuantities::try_new`] (used by
    /// [`ModalQuantities::for_beam`]) refuses that instead.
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

    /// [`ModalQuantities::new`], or [`ModesError::NonFinite`] naming the first quantity (and
    /// mode) that is not finite and the `[arm]` keys it is computed from. The values are those
    /// of [`ModalQuantities::new`].
    ///
    /// # Errors
    /// [`ModesError::NonFinite`] as above.
    pub fn try_new(beam: &Beam, shapes: &ModeShapes) -> Result<Self, ModesError> {
        let q = Self::new(beam, shapes);
        let columns: [(&str, &[f64], &[&'static str]); 6] = [
            ("beta", &q.beta, &[]),
            (
                "angular frequency",
                &q.angular_frequency,
                &["flexural_rigidity", "mass_per_length", "length"],
            ),
            (
                "modal stiffness",
                &q.stiffness,
                &["flexural_rigidity", "length"],
            ),
            ("sigma", &q.sigma, &["mass_per_length", "length"]),
            ("tip value", &q.tip_value, &[]),
            ("tip slope", &q.tip_slope, &[]),
        ];
        for (what, values, keys) in columns {
            if let Some((i, &v)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                let (m, j) = (shapes.mass_ratio(), shapes.inertia_ratio());
                return Err(ModesError::NonFinite {
                    quantity: format!("{what} of mode {}", i + 1),
                    value: v,
                    mass_ratio: m,
                    inertia_ratio: j,
                    keys: if keys.is_empty() {
                        crate::error::payload_keys(m, j)
                    } else {
                        keys.to_vec()
                    },
                });
            }
        }
        Ok(q)
    }

    /// The first `n` modal quantities of `beam` in `basis` (errors as
    /// [`ModeShapes::for_beam`] and [`ModalQuantities::try_new`]).
    ///
    /// # Errors
    /// As [`ModeShapes::for_beam`] and [`ModalQuantities::try_new`].
    pub fn for_beam(beam: &Beam, basis: ModeBasis, n: usize) -> Result<Self, ModesError> {
        Self::try_new(beam, &ModeShapes::for_beam(beam, basis, n)?)
    }
}
