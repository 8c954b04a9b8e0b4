//! Bad and extreme inputs of the model: too many modes are refused before allocating, and
//! extreme (finite) arm parameters give either a finite model or an error naming the `[arm]`
//! keys — never NaN, ∞ or a panic.

use flexarm_dynamics::modes::{Beam, BeamParameters, ModeBasis, ModeShapes, ModesError};
use flexarm_dynamics::{Arm, DynamicsError, FlexibleArm, MAX_MODEL_MODES, Scalar};

const KEYS: [&str; 7] = [
    "length",
    "mass_per_length",
    "flexural_rigidity",
    "payload_mass",
    "payload_inertia",
    "hub_inertia",
    "modal_damping",
];

const EXTREMES: [f64; 7] = [
    1e300,
    1e-300,
    1e50,
    1e-50,
    f64::MAX,
    f64::MIN_POSITIVE,
    5e-324,
];

#[derive(Debug, Clone, Copy)]
struct Params {
    beam: BeamParameters,
    hub: f64,
    damping: f64,
}

fn paper() -> Params {
    let arm = Arm::de_luca_siciliano_1989().unwrap();
    Params {
        beam: arm.beam().parameters(),
        hub: arm.hub_inertia(),
        // The paper's runs with damping use c = 0.2.
        damping: 0.2,
    }
}

fn set(p: &mut Params, key: &str, v: f64) {
    match key {
        "length" => p.beam.length = v,
        "mass_per_length" => p.beam.mass_per_length = v,
        "flexural_rigidity" => p.beam.flexural_rigidity = v,
        "payload_mass" => p.beam.payload_mass = v,
        "payload_inertia" => p.beam.payload_inertia = v,
        "hub_inertia" => p.hub = v,
        "modal_damping" => p.damping = v,
        _ => unreachable!(),
    }
}

/// The `[arm]` keys an error names; every one must appear in its message, and no
/// dimensionless ratio may be named as if it were a key.
fn named_keys(e: &DynamicsError) -> Vec<&'static str> {
    let keys: Vec<&'static str> = match e {
        DynamicsError::InvalidParameter { field, .. } => vec![*field],
        DynamicsError::NonFinite { keys, .. } => keys.clone(),
        DynamicsError::NotPositiveDefinite => return vec![],
        DynamicsError::Modes(ModesError::InvalidParameter { field, .. }) => vec![*field],
        DynamicsError::Modes(ModesError::DegenerateParameters { parameters, .. }) => {
            parameters.iter().map(|(k, _)| *k).collect()
        }
        DynamicsError::Modes(ModesError::NonFinite { keys, .. }) => keys.clone(),
        other => panic!("unexpected error kind: {other}"),
    };
    let msg = e.to_string();
    assert!(!keys.is_empty(), "{msg}");
    for k in &keys {
        assert!(KEYS.contains(k), "`{k}` is not an [arm] key: {msg}");
        assert!(msg.contains(&format!("`{k}`")), "{msg} does not name `{k}`");
    }
    assert!(!msg.contains("mass_ratio"), "{msg}");
    keys
}

fn all_finite<T: Scalar>(v: impl IntoIterator<Item = T>) -> bool {
    v.into_iter().all(|x| x.is_finite())
}

/// A model of scalar type T: Ok only if every constant and the forward dynamics at rest are
/// finite; otherwise the keys its error names.
fn check_model<T: Scalar>(arm: &Arm) -> Result<(), Vec<&'static str>> {
    let model = FlexibleArm::<T>::new(arm).map_err(|e| named_keys(&e))?;
    let m = model.modes();
    assert!(all_finite(model.b12().iter().copied()), "{arm:?}");
    assert!(all_finite(model.b22().iter().copied()), "{arm:?}");
    assert!(all_finite(model.stiffness().iter().copied()), "{arm:?}");
    assert!(all_finite(model.damping().iter().copied()), "{arm:?}");
    assert!(all_finite(model.tip_values().iter().copied()), "{arm:?}");
    assert!(all_finite(model.b22_inv_b12().iter().copied()), "{arm:?}");
    let b11 = model.b11(&vec![T::zero(); m]);
    assert!(b11.is_finite() && b11 > T::zero(), "{arm:?}");
    // The joint's response to a unit torque at rest is finite too.
    let acc = model.forward_dynamics(&vec![T::zero(); 2 * m + 2], T::one());
    assert!(
        acc.theta_ddot.is_finite(),
        "{} {arm:?}",
        std::any::type_name::<T>()
    );
    assert!(all_finite(acc.delta_ddot.iter().copied()), "{arm:?}");
    Ok(())
}

fn outcome(p: Params, modes: usize) -> Result<(), Vec<&'static str>> {
    let beam = Beam::new(p.beam).map_err(|e| named_keys(&DynamicsError::Modes(e)))?;
    for basis in [ModeBasis::ClampedMass, ModeBasis::ClampedFree] {
        let arm = Arm::new(beam, p.hub, modes, basis, p.damping).map_err(|e| named_keys(&e))?;
        check_model::<f64>(&arm)?;
        // Γ's zeros of a finite model: no panic, finite zeros on (0, L].
        let model = FlexibleArm::<f64>::new(&arm).unwrap();
        let l = arm.beam().length();
        for z in model.gamma_zeros().unwrap() {
            assert!(z > 0.0 && z <= l, "{arm:?}: {z}");
        }
        // f32 may fail where f64 succeeds (smaller range), but also only with a named error.
        let _ = check_model::<f32>(&arm);
    }
    Ok(())
}

#[test]
fn too_many_modes_are_refused_before_allocating() {
    let arm = Arm::de_luca_siciliano_1989().unwrap();
    for n in [usize::MAX, 1_000_000_000, MAX_MODEL_MODES + 1] {
        let want = DynamicsError::TooManyModes {
            requested: n,
            limit: MAX_MODEL_MODES,
        };
        assert_eq!(
            FlexibleArm::<f64>::new(&arm.with_modes(n)).unwrap_err(),
            want
        );
        assert_eq!(
            FlexibleArm::<f32>::new(&arm.with_modes(n)).unwrap_err(),
            want
        );
    }
    // with_shapes: the limit is checked before the (consistent) basis is looked at.
    let n = MAX_MODEL_MODES + 1;
    let shapes = ModeShapes::new(n, 0.0, 0.0).unwrap();
    assert_eq!(
        FlexibleArm::<f64>::with_shapes(&arm.with_modes(n), shapes).unwrap_err(),
        DynamicsError::TooManyModes {
            requested: n,
            limit: MAX_MODEL_MODES,
        }
    );
    assert!((500..=1_000_000).contains(&MAX_MODEL_MODES));
}

#[test]
fn every_single_extreme_key_gives_a_finite_model_or_a_named_error() {
    let mut errors = 0;
    for key in KEYS {
        for v in EXTREMES {
            let mut p = paper();
            set(&mut p, key, v);
            let r = outcome(p, 2);
            println!("{key} = {v:e}: {r:?}");
            if let Err(keys) = r {
                errors += 1;
                if !keys.is_empty() {
                    assert!(keys.contains(&key), "{key} = {v:e}: named {keys:?}");
                }
            }
        }
    }
    // Some of them must be refused (e.g. length = 1e300 makes ρAL³ infinite).
    assert!(errors > 5, "{errors}");
}

#[test]
fn every_pair_of_extreme_keys_gives_a_finite_model_or_a_named_error() {
    for (i, k1) in KEYS.iter().enumerate() {
        for k2 in &KEYS[i + 1..] {
            for v1 in EXTREMES {
                for v2 in EXTREMES {
                    let mut p = paper();
                    set(&mut p, k1, v1);
                    set(&mut p, k2, v2);
                    let _ = outcome(p, 2);
                }
            }
        }
    }
}

#[test]
fn heavy_payload_errors_name_the_payload() {
    // M_L L² overflows in b₁₁ although every ratio of the eigenproblem is finite.
    let mut p = paper();
    p.beam.payload_mass = 1e300;
    p.beam.length = 1e10;
    p.beam.mass_per_length = 1e10;
    match outcome(p, 2) {
        Err(keys) => assert!(keys.contains(&"payload_mass"), "{keys:?}"),
        Ok(()) => panic!("M_L L^2 = 1e320 must be refused"),
    }
    // An arm whose payload is a billion link masses is still a valid, finite model.
    let mut p = paper();
    p.beam.payload_mass *= 1e9;
    assert_eq!(outcome(p, 2), Ok(()));
    // ... in f64. In f32 its b₁₁(0) − B₁₂ᵀB₂₂⁻¹B₁₂ (≈ I₀ + J₀ next to M_L L² ≈ 4·10⁷) cancels:
    // refused, naming the payload, instead of an infinite d₁₁.
    let arm = Arm::de_luca_siciliano_1989().unwrap();
    let arm = arm.with_beam(Beam::new(p.beam).unwrap());
    let m64 = FlexibleArm::<f64>::new(&arm).unwrap();
    let d11 = m64.d11(&[0.0, 0.0]);
    assert!(d11.is_finite() && d11 > 0.0);
    match FlexibleArm::<f32>::new(&arm).unwrap_err() {
        e @ DynamicsError::NonFinite { requirement, .. } => {
            assert!(requirement.contains("scalar type"), "{e}");
            assert!(named_keys(&e).contains(&"payload_mass"));
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn non_finite_model_errors_list_the_arm() {
    // In the clamped-free basis the eigenproblem does not see the payload, so a payload of
    // 10³⁰⁸ link masses reaches the model's constants (its W = C(I + UᵀD₀⁻¹UC)⁻¹ overflows).
    let arm = Arm::de_luca_siciliano_1989()
        .unwrap()
        .with_basis(ModeBasis::ClampedFree);
    let mut p = arm.beam().parameters();
    p.payload_mass = 1e306;
    let arm = arm.with_beam(Beam::new(p).unwrap());
    let e = FlexibleArm::<f64>::new(&arm).unwrap_err();
    match &e {
        DynamicsError::NonFinite {
            quantity,
            value,
            keys,
            parameters,
            ..
        } => {
            assert!(!value.is_finite(), "{e}");
            assert!(!quantity.is_empty(), "{e}");
            assert!(keys.contains(&"payload_mass"), "{e}");
            assert!(parameters.contains(&("payload_mass", 1e306)), "{e}");
            assert!(parameters.contains(&("length", 4.0)), "{e}");
        }
        other => panic!("{other:?}"),
    }
    assert!(e.to_string().contains("`payload_mass` = "), "{e}");
    // f32: the f64 constants are finite but J₀ + M_L L² + … = 1e39 is not an f32.
    let mut p = arm.beam().parameters();
    p.payload_mass = 1e38;
    let arm = arm.with_beam(Beam::new(p).unwrap());
    assert!(FlexibleArm::<f64>::new(&arm).is_ok());
    let e = FlexibleArm::<f32>::new(&arm).unwrap_err();
    assert!(matches!(e, DynamicsError::NonFinite { .. }), "{e}");
}

/// Prints the times of building the model at the limit and computing η* (a measurement, not a
/// check; ignored by default):
/// `cargo test --release -p flexarm-dynamics --test dynamics limits -- --ignored --nocapture`.
#[test]
#[ignore]
fn model_at_the_limit_is_fast() {
    let arm = Arm::de_luca_siciliano_1989().unwrap();
    for m in [100, 200, 500, MAX_MODEL_MODES] {
        let t = std::time::Instant::now();
        let model = FlexibleArm::<f64>::new(&arm.with_modes(m)).unwrap();
        let build = t.elapsed().as_secs_f64();
        let t = std::time::Instant::now();
        let eta_star = model.eta_star().unwrap();
        let first = t.elapsed().as_secs_f64();
        // The worst case of eta_star (no zero on the link) is the full scan.
        let t = std::time::Instant::now();
        let zeros = model.gamma_zeros().unwrap();
        let scan = t.elapsed().as_secs_f64();
        println!(
            "m = {m}: build {build:.3} s, eta_star {first:.3} s -> {eta_star:?}, \
             full scan {scan:.3} s ({} zeros)",
            zeros.len()
        );
        assert_eq!(zeros.first().copied(), eta_star);
        // Times are printed, never asserted (shared machines); measured 0.013 s + 1.5 s at
        // m = 1000 in release.
    }
}

/// The scan of `gamma_zeros` as it was written before its fast sign scan: Γ evaluated by
/// [`FlexibleArm::gamma`] at every grid point. The fast scan must give bit-identical zeros.
fn reference_gamma_zeros(model: &FlexibleArm<f64>) -> Vec<f64> {
    let l = model.arm().beam().length();
    let n = 400 * (model.modes() + 1);
    let gamma = |eta: f64| model.gamma(eta).unwrap();
    let mut zeros = Vec::new();
    let (mut a, mut ga) = (0.0, 1.0f64);
    for i in 1..=n {
        let b = l * i as f64 / n as f64;
        let gb = gamma(b);
        if gb == 0.0 {
            zeros.push(b);
        } else if ga != 0.0 && ga.signum() != gb.signum() {
            if let Some(z) = flexarm_dynamics::modes::find_root_bracketed(gamma, a, b) {
                zeros.push(z);
            }
        }
        a = b;
        ga = gb;
    }
    zeros
}

#[test]
fn fast_gamma_scan_gives_bit_identical_zeros() {
    let paper = Arm::de_luca_siciliano_1989().unwrap();
    let mut arms = vec![];
    for m in [0, 1, 2, 3, 5, 8, 13, 40, 200] {
        for basis in [ModeBasis::ClampedMass, ModeBasis::ClampedFree] {
            arms.push(paper.with_modes(m).with_basis(basis));
        }
    }
    // Heavier and lighter payloads, a long and a short link.
    for (ml, jl, l) in [
        (10.0, 0.5, 4.0),
        (0.0, 0.0, 4.0),
        (0.2, 0.0, 30.0),
        (1.0, 1e-3, 0.1),
    ] {
        let mut p = paper.beam().parameters();
        p.payload_mass *= ml;
        p.payload_inertia *= jl;
        p.length = l;
        arms.push(paper.with_beam(Beam::new(p).unwrap()).with_modes(6));
    }
    let mut total = 0;
    for arm in arms {
        let model = FlexibleArm::<f64>::new(&arm).unwrap();
        let want = reference_gamma_zeros(&model);
        let got = model.gamma_zeros().unwrap();
        assert_eq!(
            got.iter().map(|z| z.to_bits()).collect::<Vec<_>>(),
            want.iter().map(|z| z.to_bits()).collect::<Vec<_>>(),
            "{arm:?}"
        );
        assert_eq!(model.eta_star().unwrap(), want.first().copied());
        total += want.len();
    }
    assert!(
        total > 20,
        "{total} zeros: the comparison must be non-trivial"
    );
}
