//! Bad and extreme inputs: huge mode counts are refused before any allocation, and extreme
//! (finite) beam parameters give either finite modal quantities or an error naming the
//! `[arm]` keys to blame — never NaN, ∞ or a panic.

use flexarm_modes::{
    Beam, BeamParameters, MAX_MODES, ModalQuantities, ModeBasis, ModeShape, ModeShapes, ModesError,
    frequency_roots,
};

const KEYS: [&str; 5] = [
    "length",
    "mass_per_length",
    "flexural_rigidity",
    "payload_mass",
    "payload_inertia",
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

fn paper() -> BeamParameters {
    Beam::de_luca_siciliano_1989().unwrap().parameters()
}

fn set(p: &mut BeamParameters, key: &str, v: f64) {
    match key {
        "length" => p.length = v,
        "mass_per_length" => p.mass_per_length = v,
        "flexural_rigidity" => p.flexural_rigidity = v,
        "payload_mass" => p.payload_mass = v,
        "payload_inertia" => p.payload_inertia = v,
        _ => unreachable!(),
    }
}

/// Every key any error names must be an `[arm]` key (never `mass_ratio`), and the message
/// must mention it.
fn named_keys(e: &ModesError) -> Vec<&'static str> {
    let keys: Vec<&'static str> = match e {
        ModesError::InvalidParameter { field, .. } => vec![*field],
        ModesError::DegenerateParameters { parameters, .. } => {
            parameters.iter().map(|(k, _)| *k).collect()
        }
        ModesError::NonFinite { keys, .. } => keys.clone(),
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

/// Builds the beam and its first `n` modal quantities in both bases: Ok only with every
/// quantity finite; otherwise the error's keys.
fn outcome(p: BeamParameters, n: usize) -> Result<(), Vec<&'static str>> {
    let beam = Beam::new(p).map_err(|e| named_keys(&e))?;
    for basis in [ModeBasis::ClampedMass, ModeBasis::ClampedFree] {
        let q = ModalQuantities::for_beam(&beam, basis, n).map_err(|e| named_keys(&e))?;
        for v in [
            &q.beta,
            &q.angular_frequency,
            &q.frequency_hz,
            &q.stiffness,
            &q.sigma,
            &q.tip_value,
            &q.tip_slope,
        ] {
            assert_eq!(v.len(), n);
            assert!(v.iter().all(|x| x.is_finite()), "{p:?}: {q:?}");
        }
        assert!(q.beta.iter().all(|&b| b > 0.0));
        assert!(q.stiffness.iter().all(|&k| k >= 0.0));
    }
    Ok(())
}

#[test]
fn huge_mode_counts_are_refused_without_allocating() {
    for n in [usize::MAX, usize::MAX / 2, 1_000_000_000, MAX_MODES + 1] {
        let want = ModesError::TooManyModes {
            requested: n,
            limit: MAX_MODES,
        };
        assert_eq!(frequency_roots(n, 0.3, 0.01), Err(want.clone()));
        assert_eq!(ModeShapes::new(n, 0.3, 0.01), Err(want.clone()));
        let beam = Beam::de_luca_siciliano_1989().unwrap();
        for basis in [ModeBasis::ClampedMass, ModeBasis::ClampedFree] {
            assert_eq!(ModeShapes::for_beam(&beam, basis, n), Err(want.clone()));
            assert_eq!(
                ModalQuantities::for_beam(&beam, basis, n),
                Err(want.clone())
            );
        }
        assert!(want.to_string().contains(&n.to_string()));
    }
    assert_eq!(MAX_MODES, 1_000_000);
}

#[test]
fn many_modes_still_work() {
    // 20 000 modes (100 000 are timed in release, see the report); the last root is within
    // the asymptote (n − 1/2)π of the clamped-free equation to 1e-9.
    let n = 20_000;
    let s = ModeShapes::new(n, 0.0, 0.0).unwrap();
    let b = s.betas();
    assert_eq!(b.len(), n);
    let asymptote = (n as f64 - 0.5) * std::f64::consts::PI;
    assert!((b[n - 1] - asymptote).abs() < 1e-9 * asymptote);
    assert!(s.curvature_integrals().iter().all(|c| c.is_finite()));
}

#[test]
fn every_single_extreme_key_gives_a_finite_basis_or_a_named_error() {
    for key in KEYS {
        for v in EXTREMES {
            let mut p = paper();
            set(&mut p, key, v);
            if let Err(keys) = outcome(p, 3) {
                // A single changed key is to blame: it must be among the named ones.
                assert!(keys.contains(&key), "{key} = {v:e}: named {keys:?}");
            }
        }
    }
}

#[test]
fn every_pair_of_extreme_keys_gives_a_finite_basis_or_a_named_error() {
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
fn derived_quantities_that_overflow_name_their_keys() {
    let mut p = paper();
    p.length = 1e300;
    match Beam::new(p) {
        Err(ModesError::DegenerateParameters {
            quantity,
            value,
            parameters,
            ..
        }) => {
            assert!(quantity.contains("rho_A L^3"), "{quantity}");
            assert!(value.is_infinite());
            assert!(parameters.contains(&("length", 1e300)), "{parameters:?}");
        }
        other => panic!("{other:?}"),
    }
    // Underflow: M_L/(ρAL) is fine, but ρAL = 1e-300 · 1e-300 is zero.
    let mut p = paper();
    p.mass_per_length = 1e-300;
    p.length = 1e-300;
    let e = Beam::new(p).unwrap_err();
    assert!(
        matches!(&e, ModesError::DegenerateParameters { quantity, value, .. }
            if quantity.contains("link mass") && *value == 0.0),
        "{e}"
    );
    // A payload far heavier than the link: M = 1e300/(ρAL) overflows.
    let mut p = paper();
    p.payload_mass = f64::MAX;
    p.mass_per_length = 1e-10;
    let e = Beam::new(p).unwrap_err();
    let keys = named_keys(&e);
    assert_eq!(keys[0], "payload_mass", "{e}");
}

#[test]
fn non_finite_shapes_name_the_payload() {
    // M and J both huge: MJβ⁴ overflows in the frequency equation.
    let e = ModeShapes::new(2, 1e300, 1e300).unwrap_err();
    match &e {
        ModesError::NonFinite {
            mass_ratio,
            inertia_ratio,
            keys,
            ..
        } => {
            assert_eq!((*mass_ratio, *inertia_ratio), (1e300, 1e300));
            assert!(keys.contains(&"payload_mass") && keys.contains(&"payload_inertia"));
        }
        other => panic!("{other:?}"),
    }
    assert!(!e.to_string().contains("mass_ratio"), "{e}");
    // A single mode shape for an absurd payload is refused the same way, or is finite.
    match ModeShape::new(1.0, 1e300, 1e300) {
        Ok(s) => {
            let t = s.tip();
            assert!(t.value.is_finite() && t.slope.is_finite() && t.shear.is_finite());
        }
        Err(e) => {
            named_keys(&e);
        }
    }
}
