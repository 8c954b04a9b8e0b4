//! Shared helpers: random arms for proptest.
#![allow(dead_code)]

use flexarm_dynamics::modes::{Beam, BeamParameters, ModeBasis, ModeShapes};
use flexarm_dynamics::{Arm, FlexibleArm, Scalar};
use proptest::prelude::*;

/// Parameters of a random arm (dimensionless payload so that all ranges are meaningful).
#[derive(Debug, Clone)]
pub struct ArmDraw {
    pub length: f64,
    pub rho_a: f64,
    pub ei: f64,
    pub m_ratio: f64,
    pub j_ratio: f64,
    pub hub: f64,
    pub modes: usize,
    pub clamped_free: bool,
    pub damping: f64,
    /// Plant payload scale relative to the basis' payload (1 = matched boundary conditions).
    pub mismatch: f64,
}

pub fn arm_draw(max_modes: usize) -> impl Strategy<Value = ArmDraw> {
    (
        (0.5f64..5.0, 0.001f64..1.0, 1.0f64..1e3),
        (0.0f64..2.0, 0.0f64..0.3, 0.0f64..2.0),
        (
            0..=max_modes,
            proptest::bool::ANY,
            0.0f64..0.5,
            prop_oneof![Just(1.0), 0.3f64..3.0],
        ),
    )
        .prop_map(
            |(
                (length, rho_a, ei),
                (m_ratio, j_ratio, hub),
                (modes, clamped_free, damping, mismatch),
            )| ArmDraw {
                length,
                rho_a,
                ei,
                m_ratio,
                j_ratio,
                hub,
                modes,
                clamped_free,
                damping,
                mismatch,
            },
        )
}

impl ArmDraw {
    pub fn beam(&self, payload_scale: f64) -> Beam {
        let mb = self.rho_a * self.length;
        Beam::new(BeamParameters {
            length: self.length,
            mass_per_length: self.rho_a,
            flexural_rigidity: self.ei,
            payload_mass: payload_scale * self.m_ratio * mb,
            payload_inertia: payload_scale * self.j_ratio * mb * self.length * self.length,
        })
        .unwrap()
    }
    pub fn basis(&self) -> ModeBasis {
        if self.clamped_free {
            ModeBasis::ClampedFree
        } else {
            ModeBasis::ClampedMass
        }
    }
    /// The nominal arm.
    pub fn arm(&self) -> Arm {
        Arm::new(
            self.beam(1.0),
            self.hub,
            self.modes,
            self.basis(),
            self.damping,
        )
        .unwrap()
    }
    /// The plant: payload scaled by `mismatch`, expressed in the nominal arm's shapes.
    pub fn model<T: Scalar>(&self) -> FlexibleArm<T> {
        let nominal = self.arm();
        let shapes =
            ModeShapes::for_beam(nominal.beam(), nominal.basis(), nominal.modes()).unwrap();
        let plant = nominal.with_beam(self.beam(self.mismatch));
        FlexibleArm::with_shapes(&plant, shapes).unwrap()
    }
}

/// A random state (θ, δ, θ̇, δ̇) for `m` modes from `seed` values in [−1, 1], with deflections
/// scaled to a few per cent of L.
pub fn state(m: usize, length: f64, seed: &[f64]) -> Vec<f64> {
    let mut x = vec![0.0; 2 * m + 2];
    for (i, v) in x.iter_mut().enumerate() {
        let s = seed[i % seed.len()] * (1.0 + 0.37 * i as f64).sin();
        *v = if i == 0 {
            3.0 * s
        } else if i <= m {
            0.05 * length * s / (i as f64)
        } else if i == m + 1 {
            5.0 * s
        } else {
            length * s
        };
    }
    x
}
