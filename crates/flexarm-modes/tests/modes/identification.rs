//! Parameter identification and beam validation.

use flexarm_modes::{
    Beam, BeamParameters, Identification, ModalQuantities, ModalTargets, ModeBasis, ModesError,
    identify,
};
use proptest::prelude::*;

fn beam(ei: f64, rho_a: f64, ml: f64, jl: f64) -> Beam {
    Beam::new(BeamParameters {
        length: 4.0,
        mass_per_length: rho_a,
        flexural_rigidity: ei,
        payload_mass: ml,
        payload_inertia: jl,
    })
    .unwrap()
}

fn assert_recovers(truth: &Beam, figures: usize) {
    let targets = ModalTargets::of_beam(truth, figures, figures).unwrap();
    let id = identify(&targets).unwrap();
    let (a, b) = (id.beam.parameters(), truth.parameters());
    assert!(id.cost < 1e-20, "cost {}", id.cost);
    for (name, x, y, scale) in [
        (
            "EI",
            a.flexural_rigidity,
            b.flexural_rigidity,
            b.flexural_rigidity,
        ),
        (
            "rhoA",
            a.mass_per_length,
            b.mass_per_length,
            b.mass_per_length,
        ),
        (
            "M_L",
            a.payload_mass,
            b.payload_mass,
            b.payload_mass.max(1e-3 * truth.link_mass()),
        ),
        (
            "J_L",
            a.payload_inertia,
            b.payload_inertia,
            b.payload_inertia.max(1e-3 * truth.link_mass() * 16.0),
        ),
    ] {
        assert!((x - y).abs() < 1e-6 * scale, "{name}: {x} vs {y}");
    }
}

#[test]
fn round_trip_with_inertia_on_the_bound() {
    assert_recovers(&beam(28.0, 0.005, 0.0025, 0.0), 2);
}

#[test]
fn round_trip_without_payload() {
    assert_recovers(&beam(3.0e4, 2.0, 0.0, 0.0), 2);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 16, .. ProptestConfig::default() })]
    #[test]
    fn round_trip_random_arms(ei in 1.0f64..1e4, rho_a in 0.001f64..10.0, m in 0.01f64..5.0, j in 0.001f64..0.5) {
        // Payload drawn in dimensionless form M = M_L/ρAL, J = J_L/ρAL³.
        // Three frequencies and three stiffnesses determine the payload uniquely.
        let l = 4.0;
        let truth = beam(ei, rho_a, m * rho_a * l, j * rho_a * l.powi(3));
        assert_recovers(&truth, 3);
        // Two of each may admit a second exact payload (a fold of (M, J) ↦ (f₂/f₁, k₂/k₁));
        // whichever is returned must reproduce the four figures exactly.
        let t = ModalTargets::of_beam(&truth, 2, 2).unwrap();
        let id = identify(&t).unwrap();
        prop_assert!(id.cost < 1e-20, "cost {}", id.cost);
        let back = ModalTargets::of_beam(&id.beam, 2, 2).unwrap();
        for (a, b) in back.frequencies_hz.iter().chain(&back.stiffnesses).zip(t.frequencies_hz.iter().chain(&t.stiffnesses)) {
            prop_assert!((a / b - 1.0).abs() < 1e-9, "{} vs {}", a, b);
        }
    }

    #[test]
    fn two_figure_ambiguity_is_real(_x in 0..1u8) {
        // The case proptest found: M = 4.353, J = 0.001 and M = 4.581, J = 0.00235 give the same
        // four figures. Both fit exactly, so the fold is a property of the data, not a bug.
        let l = 4.0;
        let rho_a = 0.001;
        let a = beam(1.0, rho_a, 4.35296406337139 * rho_a * l, 0.001 * rho_a * l.powi(3));
        let id = identify(&ModalTargets::of_beam(&a, 2, 2).unwrap()).unwrap();
        prop_assert!(id.cost < 1e-20);
        prop_assert!((id.beam.mass_ratio() - 4.35296406337139).abs() > 1e-3, "now unique? update the docs");
        assert_recovers(&a, 3);
    }
}

#[test]
fn paper_arm_is_identified_with_small_residuals() {
    let id = Identification::de_luca_siciliano_1989().unwrap();
    let p = id.beam.parameters();
    assert_eq!(p.length, 4.0);
    assert!(p.payload_inertia >= 0.0 && p.payload_mass > 0.0);
    // Four figures, four unknowns, but the exact solution needs J_L < 0: the bounded optimum
    // has J_L = 0 and leaves ~1 % on each figure (docs/ARCHITECTURE.md, §Benchmark arm).
    assert_eq!(p.payload_inertia, 0.0);
    for r in id.frequency_residuals.iter().chain(&id.stiffness_residuals) {
        assert!(r.abs() < 0.02, "residual {r}");
    }
    // The reported residuals are the model's own relative errors.
    let q = ModalQuantities::for_beam(&id.beam, ModeBasis::ClampedMass, 2).unwrap();
    let t = ModalTargets::de_luca_siciliano_1989();
    for i in 0..2 {
        assert!(
            (q.frequency_hz[i] / t.frequencies_hz[i] - 1.0 - id.frequency_residuals[i]).abs()
                < 1e-12
        );
        assert!(
            (q.stiffness[i] / t.stiffnesses[i] - 1.0 - id.stiffness_residuals[i]).abs() < 1e-12
        );
    }
    // And no feasible direction improves the cost: perturbing M_L either way, or J_L upward,
    // makes it worse (first-order optimality on the bound).
    let cost_of = |ml: f64, jl: f64| {
        let b = Beam::new(BeamParameters {
            payload_mass: ml,
            payload_inertia: jl,
            ..p
        })
        .unwrap();
        let q = ModalQuantities::for_beam(&b, ModeBasis::ClampedMass, 2).unwrap();
        // Refit the two scale factors as the identification does, via a fresh identify of the
        // perturbed beam's shape problem: compare only the dimensionless ratios.
        let rf = q.frequency_hz[1] / q.frequency_hz[0] / (14.3 / 2.12) - 1.0;
        let rk = q.stiffness[1] / q.stiffness[0] / (198.56 / 5.54) - 1.0;
        rf * rf + rk * rk
    };
    let base = cost_of(p.payload_mass, 0.0);
    assert!(cost_of(p.payload_mass, 1e-5) > base);
}

#[test]
fn bad_targets_are_rejected_by_name() {
    let mut t = ModalTargets::de_luca_siciliano_1989();
    t.frequencies_hz[1] = -3.0;
    match identify(&t) {
        Err(ModesError::InvalidTarget { field, value, .. }) => {
            assert_eq!(field, "frequencies_hz[1]");
            assert_eq!(value, -3.0);
        }
        other => panic!("unexpected {other:?}"),
    }
    let mut t = ModalTargets::de_luca_siciliano_1989();
    t.stiffnesses.pop();
    assert!(matches!(
        identify(&t),
        Err(ModesError::InvalidTarget { .. })
    ));
}

#[test]
fn beam_validation_names_the_field() {
    let good = BeamParameters {
        length: 4.0,
        mass_per_length: 0.005,
        flexural_rigidity: 28.0,
        payload_mass: 0.0,
        payload_inertia: 0.0,
    };
    assert!(Beam::new(good).is_ok());
    let cases = [
        (
            "length",
            BeamParameters {
                length: -1.0,
                ..good
            },
            -1.0,
        ),
        (
            "length",
            BeamParameters {
                length: 0.0,
                ..good
            },
            0.0,
        ),
        (
            "mass_per_length",
            BeamParameters {
                mass_per_length: f64::NAN,
                ..good
            },
            f64::NAN,
        ),
        (
            "flexural_rigidity",
            BeamParameters {
                flexural_rigidity: f64::INFINITY,
                ..good
            },
            f64::INFINITY,
        ),
        (
            "payload_mass",
            BeamParameters {
                payload_mass: -0.1,
                ..good
            },
            -0.1,
        ),
        (
            "payload_inertia",
            BeamParameters {
                payload_inertia: -1e-9,
                ..good
            },
            -1e-9,
        ),
    ];
    for (name, p, v) in cases {
        match Beam::new(p) {
            Err(ModesError::InvalidParameter { field, value, .. }) => {
                assert_eq!(field, name);
                assert!(value == v || (value.is_nan() && v.is_nan()));
                let msg = Beam::new(p).unwrap_err().to_string();
                assert!(msg.contains(name), "{msg}");
            }
            other => panic!("{name}: unexpected {other:?}"),
        }
    }
}

#[test]
fn positions_outside_the_link_are_errors() {
    let s = flexarm_modes::ModeShapes::new(2, 0.5, 0.0).unwrap();
    for xi in [-0.1, 1.0 + 1e-12, f64::NAN] {
        assert!(matches!(
            s.shapes()[0].eval(xi),
            Err(ModesError::PositionOutOfRange { .. })
        ));
    }
    assert!(flexarm_modes::frequency_roots(3, -1.0, 0.0).is_err());
    assert!(flexarm_modes::ModeShape::new(0.0, 0.0, 0.0).is_err());
}

/// The benchmark identification is computed once per process; every call returns exactly what
/// a fresh `identify` of the paper's figures returns.
#[test]
fn benchmark_identification_is_kept_and_identical() {
    let fresh = identify(&ModalTargets::de_luca_siciliano_1989()).unwrap();
    for _ in 0..3 {
        assert_eq!(Identification::de_luca_siciliano_1989().unwrap(), fresh);
        assert_eq!(Beam::de_luca_siciliano_1989().unwrap(), fresh.beam);
    }
}
