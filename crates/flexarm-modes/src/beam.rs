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
/// Built only through [`Beam::new`], which checks every field — all finite, L, ρA, EI > 0,
/// M_L, J_L ≥ 0 — and every derived quantity the eigenproblem and the model use (ρAL, ρAL³/3,
/// ρAL², M, J, √(EI/(ρAL⁴)), EI/L³ finite, and positive where they must be).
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

/// A derived quantity must be finite (and > 0 if `positive`); the error lists the `[arm]`
/// keys it is computed from.
fn derived(
    quantity: &'static str,
    value: f64,
    positive: bool,
    parameters: &[(&'static str, f64)],
) -> Result<(), ModesError> {
    let ok = value.is_finite() && (!positive || value > 0.0);
    if ok {
        Ok(())
    } else {
        Err(ModesError::DegenerateParameters {
            quantity,
            value,
            requirement: if positive { "finite and > 0" } else { "finite" },
            parameters: parameters.to_vec(),
        })
    }
}

impl Beam {
    /// Validates `p` and builds the beam. The error names the first offending field and value
    /// (field names as in the `[arm]` table: `length`, `mass_per_length`, `flexural_rigidity`,
    /// `payload_mass`, `payload_inertia`).
    ///
    /// Admissible fields can still combine into a derived quantity that over- or underflows
    /// f64 (e.g. `length` = 1e300 gives ρAL³ = ∞); that is a
    /// [`ModesError::DegenerateParameters`] listing the keys it is computed from, with their
    /// values. Checked, with the exact expressions the accessors use: ρAL, ρAL³/3 and ρAL²
    /// (finite, > 0), M = M_L/(ρAL) and J = J_L/(ρAL³) (finite), √(EI/(ρAL⁴)) and EI/L³
    /// (finite, > 0).
    ///
    /// # Errors
    /// [`ModesError::InvalidParameter`] for a field out of range (L, ρA, EI finite and > 0; M_L,
    /// J_L finite and ≥ 0), [`ModesError::DegenerateParameters`] for a derived quantity that is not
    /// finite or not positive (above).
    pub fn new(p: BeamParameters) -> Result<Self, ModesError> {
        positive("length", p.length)?;
        positive("mass_per_length", p.mass_per_length)?;
        positive("flexural_rigidity", p.flexural_rigidity)?;
        non_negative("payload_mass", p.payload_mass)?;
        non_negative("payload_inertia", p.payload_inertia)?;
        let beam = Self { p };
        let l = ("length", p.length);
        let rho_a = ("mass_per_length", p.mass_per_length);
        let ei = ("flexural_rigidity", p.flexural_rigidity);
        let ml = ("payload_mass", p.payload_mass);
        let jl = ("payload_inertia", p.payload_inertia);
        derived("the link mass rho_A L", beam.link_mass(), true, &[rho_a, l])?;
        derived(
            "the link inertia rho_A L^3 / 3",
            beam.link_inertia(),
            true,
            &[rho_a, l],
        )?;
        derived(
            "the first-moment scale rho_A L^2",
            p.mass_per_length * p.length * p.length,
            true,
            &[rho_a, l],
        )?;
        derived(
            "the mass ratio M_L / (rho_A L)",
            beam.mass_ratio(),
            false,
            &[ml, rho_a, l],
        )?;
        derived(
            "the inertia ratio J_L / (rho_A L^3)",
            beam.inertia_ratio(),
            false,
            &[jl, rho_a, l],
        )?;
        derived(
            "the frequency scale sqrt(EI / (rho_A L^4))",
            beam.frequency_scale(),
            true,
            &[ei, rho_a, l],
        )?;
        derived(
            "the stiffness scale EI / L^3",
            beam.stiffness_scale(),
            true,
            &[ei, l],
        )?;
        Ok(beam)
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
    /// Link inertia about the joint J_0 = ρAL³/3 (docs/ARCHITECTURE.md, §Conventions).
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
    /// The factor EI/L³ (force/length) with which k_i = EI/L³ ∫(φ_i'')² dξ (paper §2).
    pub fn stiffness_scale(&self) -> f64 {
        self.p.flexural_rigidity / self.p.length.powi(3)
    }
    /// A copy with the payload mass and inertia multiplied by `factor` (the paper's "double
    /// load" runs use `factor = 2`).
    ///
    /// # Errors
    /// [`ModesError::InvalidParameter`] for a negative or non-finite `factor`, and those of
    /// [`Beam::new`] for the scaled payload.
    pub fn with_payload_scaled(&self, factor: f64) -> Result<Self, ModesError> {
        non_negative("payload_scale", factor)?;
        Self::new(BeamParameters {
            payload_mass: self.p.payload_mass * factor,
            payload_inertia: self.p.payload_inertia * factor,
            ..self.p
        })
    }
}
