//! The validated description of an arm: beam, hub, number of modes, basis and damping.

use crate::{DynamicsError, Scalar};
use flexarm_modes::{Beam, ModeBasis};

/// A one-link flexible arm as the paper's model sees it (§2): the link (a [`Beam`] with tip
/// payload), the joint actuator inertia I_0, the number m of assumed modes, the modal basis and
/// the modal damping coefficient c of F = diag(c·√k_i) (§5 uses c = 0.2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Arm {
    beam: Beam,
    hub_inertia: f64,
    modes: usize,
    basis: ModeBasis,
    modal_damping: f64,
}

/// `value` if it is finite and ≥ 0, else the error naming `field`.
pub(crate) fn non_negative(field: &'static str, value: f64) -> Result<f64, DynamicsError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(DynamicsError::InvalidParameter {
            field,
            value,
            reason: "must be finite and >= 0",
        })
    }
}

impl Arm {
    /// Validates and builds an arm. `hub_inertia` (I_0) and `modal_damping` (c) must be finite
    /// and ≥ 0; `modes = 0` is the rigid arm.
    ///
    /// # Errors
    /// [`DynamicsError::InvalidParameter`] for a negative or non-finite `hub_inertia` or
    /// `modal_damping`.
    pub fn new(
        beam: Beam,
        hub_inertia: f64,
        modes: usize,
        basis: ModeBasis,
        modal_damping: f64,
    ) -> Result<Self, DynamicsError> {
        non_negative("hub_inertia", hub_inertia)?;
        non_negative("modal_damping", modal_damping)?;
        Ok(Self {
            beam,
            hub_inertia,
            modes,
            basis,
            modal_damping,
        })
    }

    /// The benchmark arm of §5 of the paper: the beam identified from L = 4 ft,
    /// f = (2.12, 14.3) Hz, k = (5.54, 198.56) lbf/ft ([`Beam::de_luca_siciliano_1989`]),
    /// I_0 = 1 slug·ft² (not stated in the paper; the value of a public reproduction of it),
    /// m = 2 clamped-mass modes, no damping.
    ///
    /// # Errors
    /// Those of [`Beam::de_luca_siciliano_1989`] and [`Arm::new`] (none for these values).
    pub fn de_luca_siciliano_1989() -> Result<Self, DynamicsError> {
        Self::new(
            Beam::de_luca_siciliano_1989()?,
            1.0,
            2,
            ModeBasis::ClampedMass,
            0.0,
        )
    }

    /// The link.
    pub fn beam(&self) -> &Beam {
        &self.beam
    }
    /// Joint actuator inertia I_0.
    pub fn hub_inertia(&self) -> f64 {
        self.hub_inertia
    }
    /// Number of assumed modes m.
    pub fn modes(&self) -> usize {
        self.modes
    }
    /// The modal basis.
    pub fn basis(&self) -> ModeBasis {
        self.basis
    }
    /// c in f_i = c·√k_i.
    pub fn modal_damping(&self) -> f64 {
        self.modal_damping
    }
    /// A copy with another beam (e.g. a doubled payload), everything else unchanged.
    pub fn with_beam(&self, beam: Beam) -> Self {
        Self { beam, ..*self }
    }
    /// A copy with another number of modes.
    pub fn with_modes(&self, modes: usize) -> Self {
        Self { modes, ..*self }
    }
    /// A copy with another basis.
    pub fn with_basis(&self, basis: ModeBasis) -> Self {
        Self { basis, ..*self }
    }
    /// A copy with another damping coefficient c (validated).
    ///
    /// # Errors
    /// [`DynamicsError::InvalidParameter`] for a negative or non-finite `c`.
    pub fn with_modal_damping(&self, c: f64) -> Result<Self, DynamicsError> {
        non_negative("modal_damping", c)?;
        Ok(Self {
            modal_damping: c,
            ..*self
        })
    }
}

/// One physical parameter of an arm, named as the key of the `[arm]` table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Parameter {
    /// L (length).
    Length,
    /// ρA (mass / length).
    MassPerLength,
    /// EI (force · length²).
    FlexuralRigidity,
    /// M_L (mass).
    PayloadMass,
    /// J_L (mass · length²).
    PayloadInertia,
    /// I₀ (mass · length²).
    HubInertia,
    /// c of f_i = c·√k_i (√(mass), per the paper's §5 F = diag(c√k_i)).
    ModalDamping,
}

impl Parameter {
    /// Every parameter, in the order of [`ArmParameters`]' fields.
    pub const ALL: [Parameter; 7] = [
        Parameter::Length,
        Parameter::MassPerLength,
        Parameter::FlexuralRigidity,
        Parameter::PayloadMass,
        Parameter::PayloadInertia,
        Parameter::HubInertia,
        Parameter::ModalDamping,
    ];

    /// The `[arm]` key: `length`, `mass_per_length`, `flexural_rigidity`, `payload_mass`,
    /// `payload_inertia`, `hub_inertia` or `modal_damping`.
    pub fn key(&self) -> &'static str {
        match self {
            Parameter::Length => "length",
            Parameter::MassPerLength => "mass_per_length",
            Parameter::FlexuralRigidity => "flexural_rigidity",
            Parameter::PayloadMass => "payload_mass",
            Parameter::PayloadInertia => "payload_inertia",
            Parameter::HubInertia => "hub_inertia",
            Parameter::ModalDamping => "modal_damping",
        }
    }

    /// True for the parameters that must be > 0 (L, ρA, EI); the others must be ≥ 0.
    pub fn must_be_positive(&self) -> bool {
        matches!(
            self,
            Parameter::Length | Parameter::MassPerLength | Parameter::FlexuralRigidity
        )
    }
}

impl std::fmt::Display for Parameter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.key())
    }
}

impl std::str::FromStr for Parameter {
    type Err = DynamicsError;
    /// The parameter of an `[arm]` key; [`DynamicsError::UnknownParameter`] lists the keys.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Parameter::ALL
            .into_iter()
            .find(|p| p.key() == s)
            .ok_or_else(|| DynamicsError::UnknownParameter {
                name: s.to_string(),
                expected: Parameter::ALL.map(|p| p.key()).join(", "),
            })
    }
}

/// The seven physical parameters of an arm in any scalar type — the input of
/// [`crate::FlexibleArm::from_parameters`], which computes every modal constant in that type, so
/// that dual numbers seeded in some of these fields give the derivatives of the model with
/// respect to them.
///
/// ```
/// use flexarm_dynamics::{Arm, ArmParameters, FlexibleArm, Parameter};
/// use num_dual::Dual64;
/// let arm = Arm::de_luca_siciliano_1989()?;
/// // Seed dM_L = 1: the model's dual parts are ∂/∂M_L.
/// let p = ArmParameters::of(&arm).map(Dual64::from).seeded(Parameter::PayloadMass);
/// let model = FlexibleArm::from_parameters(&p, arm.modes(), arm.basis())?;
/// // ω₁² = k₁/(B₂₂)₁₁, the first clamped frequency squared (own basis: B₂₂ diagonal), falls
/// // as the payload grows; against a central difference of the f64 model:
/// let w2 = model.stiffness()[0] / model.b22()[(0, 0)];
/// let f64_w2 = |ml: f64| -> Result<f64, flexarm_dynamics::DynamicsError> {
///     let mut q = ArmParameters::of(&arm);
///     q.payload_mass = ml;
///     let m = FlexibleArm::<f64>::from_parameters(&q, arm.modes(), arm.basis())?;
///     Ok(m.stiffness()[0] / m.b22()[(0, 0)])
/// };
/// let ml = arm.beam().payload_mass();
/// let fd = (f64_w2(ml * (1.0 + 1e-6))? - f64_w2(ml * (1.0 - 1e-6))?) / (2e-6 * ml);
/// assert!(w2.eps < 0.0 && (w2.eps - fd).abs() < 1e-6 * fd.abs());
/// # Ok::<(), flexarm_dynamics::DynamicsError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmParameters<T = f64> {
    /// L (length).
    pub length: T,
    /// ρA (mass / length).
    pub mass_per_length: T,
    /// EI (force · length²).
    pub flexural_rigidity: T,
    /// M_L (mass).
    pub payload_mass: T,
    /// J_L (mass · length²).
    pub payload_inertia: T,
    /// I₀ (mass · length²).
    pub hub_inertia: T,
    /// c of f_i = c·√k_i.
    pub modal_damping: T,
}

impl ArmParameters<f64> {
    /// The parameters of `arm`.
    pub fn of(arm: &Arm) -> Self {
        let b = arm.beam();
        Self {
            length: b.length(),
            mass_per_length: b.mass_per_length(),
            flexural_rigidity: b.flexural_rigidity(),
            payload_mass: b.payload_mass(),
            payload_inertia: b.payload_inertia(),
            hub_inertia: arm.hub_inertia(),
            modal_damping: arm.modal_damping(),
        }
    }
}

impl<T: Scalar> ArmParameters<T> {
    /// Every field converted by `f` (e.g. `Dual64::from` to start seeding, or
    /// [`crate::to_f64`] for the real parts).
    pub fn map<S>(&self, f: impl Fn(T) -> S) -> ArmParameters<S> {
        ArmParameters {
            length: f(self.length),
            mass_per_length: f(self.mass_per_length),
            flexural_rigidity: f(self.flexural_rigidity),
            payload_mass: f(self.payload_mass),
            payload_inertia: f(self.payload_inertia),
            hub_inertia: f(self.hub_inertia),
            modal_damping: f(self.modal_damping),
        }
    }

    /// The value of `p`.
    pub fn get(&self, p: Parameter) -> T {
        match p {
            Parameter::Length => self.length,
            Parameter::MassPerLength => self.mass_per_length,
            Parameter::FlexuralRigidity => self.flexural_rigidity,
            Parameter::PayloadMass => self.payload_mass,
            Parameter::PayloadInertia => self.payload_inertia,
            Parameter::HubInertia => self.hub_inertia,
            Parameter::ModalDamping => self.modal_damping,
        }
    }

    /// Sets `p` to `value`.
    pub fn set(&mut self, p: Parameter, value: T) {
        *match p {
            Parameter::Length => &mut self.length,
            Parameter::MassPerLength => &mut self.mass_per_length,
            Parameter::FlexuralRigidity => &mut self.flexural_rigidity,
            Parameter::PayloadMass => &mut self.payload_mass,
            Parameter::PayloadInertia => &mut self.payload_inertia,
            Parameter::HubInertia => &mut self.hub_inertia,
            Parameter::ModalDamping => &mut self.modal_damping,
        } = value;
    }

    /// The real parts.
    pub fn real_parts(&self) -> ArmParameters<f64> {
        self.map(crate::to_f64)
    }

    /// The validated f64 [`Arm`] of the real parts, with `modes` modes in `basis` (errors of
    /// [`Beam::new`] and [`Arm::new`], naming the `[arm]` key).
    ///
    /// # Errors
    /// As above: [`DynamicsError::Modes`] from [`Beam::new`], [`DynamicsError::InvalidParameter`]
    /// from [`Arm::new`].
    pub fn arm(&self, modes: usize, basis: ModeBasis) -> Result<Arm, DynamicsError> {
        let p = self.real_parts();
        let beam = Beam::new(flexarm_modes::BeamParameters {
            length: p.length,
            mass_per_length: p.mass_per_length,
            flexural_rigidity: p.flexural_rigidity,
            payload_mass: p.payload_mass,
            payload_inertia: p.payload_inertia,
        })?;
        Arm::new(beam, p.hub_inertia, modes, basis, p.modal_damping)
    }

    /// Link mass m_b = ρAL.
    pub fn link_mass(&self) -> T {
        self.mass_per_length * self.length
    }
    /// Dimensionless payload mass M = M_L/(ρAL) of the frequency equation (paper §2).
    pub fn mass_ratio(&self) -> T {
        self.payload_mass / self.link_mass()
    }
    /// Dimensionless payload inertia J = J_L/(ρAL³) of the frequency equation (paper §2).
    pub fn inertia_ratio(&self) -> T {
        self.payload_inertia / (self.link_mass() * self.length * self.length)
    }
}

impl ArmParameters<num_dual::Dual64> {
    /// A copy whose `p` has derivative part one (the others unchanged): with fields that were
    /// all real, the dual parts of a model built from it are then ∂/∂p.
    pub fn seeded(mut self, p: Parameter) -> Self {
        let v = self.get(p);
        self.set(p, num_dual::Dual64::new(v.re, 1.0));
        self
    }
}

impl<const N: usize> ArmParameters<num_dual::DualSVec64<N>> {
    /// The real parameters `p` with `directions[k]` seeded in derivative slot k: the slots of
    /// a model built from it are ∂/∂`directions[k]`, all N in one pass (forward mode).
    pub fn seeded_directions(p: &ArmParameters<f64>, directions: [Parameter; N]) -> Self {
        let mut out = p.map(num_dual::DualSVec64::<N>::from_re);
        for (k, d) in directions.into_iter().enumerate() {
            let mut eps = nalgebra::SVector::<f64, N>::zeros();
            eps[k] = 1.0;
            let v = out.get(d);
            out.set(
                d,
                num_dual::DualSVec64::new(v.re, num_dual::Derivative::some(eps)),
            );
        }
        out
    }
}
