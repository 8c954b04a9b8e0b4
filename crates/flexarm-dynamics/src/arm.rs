//! The validated description of an arm: beam, hub, number of modes, basis and damping.

use crate::DynamicsError;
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
    pub fn with_modal_damping(&self, c: f64) -> Result<Self, DynamicsError> {
        non_negative("modal_damping", c)?;
        Ok(Self {
            modal_damping: c,
            ..*self
        })
    }
}
