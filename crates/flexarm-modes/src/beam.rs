//! The validated clamped-mass beam of §2 of the paper.

use crate::ModesError;

/// Raw, unvalidated physical parameters of a link with a tip payload.
///
/// Units are the caller's, as long as they are consistent (the paper uses ft, slug, s, lbf).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BeamParameters {
    /// Link length L (length).
    pub length: f64,
    /// Mass per unit length ρA (mass / length).
    pub mass_per_length: f64,
    /// Flexural rigidity EI (force · length²).
    pub flexural_rigidity: f64,
    /// Tip payload mass M_L (mass).
    pub payload_mass: f64,
    /// Tip payload moment of inertia J_L about the tip (mass · length²).
    pub payload_inertia: f64,
}

/// A uniform Euler–Bernoulli link, clamped at the hub (ξ = 0) and carrying a payload of mass
/// M_L and inertia J_L at the tip (ξ = 1) — the beam of §2 of the paper.
///
/// Built only through [`Beam::new`], which checks every field: all finite, L, ρA, EI > 0,
/// M_L, J_L ≥ 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Beam {
    p: BeamParameters,
}

fn positive(field: &'static str, value: f64) -> Result<f64, ModesError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(ModesError::InvalidParameter {
            field,
            value,
            reason: "must be finite and > 0",
        })
    }
}

fn non_negative(field: &'static str, value: f64) -> Result<f64, ModesError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(ModesError::InvalidParameter {
            field,
            value,
            reason: "must be finite and >= 0",
        })
    }
}

impl Beam {
    /// Validates `p` and builds the beam. The error names the first offending field and value
    /// (field names as in the `[arm]` table: `length`, `mass_per_length`, `flexural_rigidity`,
    /// `payload_mass`, `payload_inertia`).
    pub fn new(p: BeamParameters) -> Result<Self, ModesError> {
        positive("length", p.length)?;
        positive("mass_per_length", p.mass_per_length)?;
        positive("flexural_rigidity", p.flexural_rigidity)?;
        non_negative("payload_mass", p.payload_mass)?;
        non_negative("payload_inertia", p.payload_inertia)?;
        Ok(Self { p })
    }

    /// The validated parameters.
    pub fn parameters(&self) -> BeamParameters {
        self.p
    }
    /// Link length L.
    pub fn length(&self) -> f64 {
        self.p.length
    }
    /// Mass per unit length ρA.
    pub fn mass_per_length(&self) -> f64 {
        self.p.mass_per_length
    }
    /// Flexural rigidity EI.
    pub fn flexural_rigidity(&self) -> f64 {
        self.p.flexural_rigidity
    }
    /// Tip payload mass M_L.
    pub fn payload_mass(&self) -> f64 {
        self.p.payload_mass
    }
    /// Tip payload inertia J_L.
    pub fn payload_inertia(&self) -> f64 {
        self.p.payload_inertia
    }
    /// Link mass m_b = ρAL (paper §2, after the b_ij).
    pub fn link_mass(&self) -> f64 {
        self.p.mass_per_length * self.p.length
    }
    /// Link inertia about the joint J_0 = ρAL³/3 (DESIGN §3).
    pub fn link_inertia(&self) -> f64 {
        self.link_mass() * self.p.length * self.p.length / 3.0
    }
    /// Dimensionless payload mass M = M_L/(ρAL) of the frequency equation (paper §2).
    pub fn mass_ratio(&self) -> f64 {
        self.p.payload_mass / self.link_mass()
    }
    /// Dimensionless payload inertia J = J_L/(ρAL³) of the frequency equation (paper §2).
    pub fn inertia_ratio(&self) -> f64 {
        self.p.payload_inertia / (self.link_mass() * self.p.length * self.p.length)
    }
    /// The factor √(EI/(ρAL⁴)) (rad/s) with which ω = β² √(EI/(ρAL⁴)) (paper §2).
    pub fn frequency_scale(&self) -> f64 {
        let l2 = self.p.length * self.p.length;
        (self.p.flexural_rigidity / self.p.mass_per_length).sqrt() / l2
    }
    /// A copy with the payload mass and inertia multiplied by `factor` (the paper's "double
    /// load" runs use `factor = 2`).
    pub fn with_payload_scaled(&self, factor: f64) -> Result<Self, ModesError> {
        non_negative("payload_scale", factor)?;
        Self::new(BeamParameters {
            payload_mass: self.p.payload_mass * factor,
            payload_inertia: self.p.payload_inertia * factor,
            ..self.p
        })
    }
}
