//! The stability map over (η, T_s) and the zeros of the sampled model (the closed-loop poles of
//! an inversion designed on it), against closed forms, a direct simulation of that inversion
//! and the continuous-time limit.

use flexarm_analysis::{SampledLoop, StabilityMap, sampled_zeros, zero_order_hold};
use flexarm_control::{Gains, InversionOptions, PointInversion};
use flexarm_dynamics::{Arm, FlexibleArm};
use nalgebra::{Complex, DMatrix, DVector, RowDVector};

type R = Result<(), Box<dyn std::error::Error>>;

fn benchmark() -> Result<FlexibleArm<f64>, Box<dyn std::error::Error>> {
    Ok(FlexibleArm::new(&Arm::de_luca_siciliano_1989()?)?)
}

#[test]
fn double_integrator_has_its_sampling_zero_at_minus_one() -> R {
    // ZOH of 1/s²: G(z) = T²(z + 1)/(2(z − 1)²) for every T.
    let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
    let b = DVector::from_vec(vec![0.0, 1.0]);
    let c = RowDVector::from_vec(vec![1.0, 0.0]);
    for ts in [1e-4, 1e-2, 0.5, 3.0] {
        let z = sampled_zeros(&a, &b, &c, ts)?;
        assert_eq!(z.len(), 1);
        assert!(
            (z[0] - Complex::new(-1.0, 0.0)).norm() < 1e-12,
            "{ts}: {:?}",
            z
        );
    }
    Ok(())
}

#[test]
fn first_order_zero_matches_the_z_transform() -> R {
    // G(s) = (s + 2)/((s + 1)(s + 3)) in controllable form; its ZOH zero from the partial
    // fractions of G(s)/s: G(z) = A + B(z − 1)/(z − p₁) + C(z − 1)/(z − p₃), A = 2/3,
    // B = −1/2, C = −1/6, p_k = e^{−kT}.
    let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -3.0, -4.0]);
    let b = DVector::from_vec(vec![0.0, 1.0]);
    let c = RowDVector::from_vec(vec![2.0, 1.0]);
    for ts in [1e-3f64, 0.1, 1.0] {
        let (p1, p3) = ((-ts).exp(), (-3.0 * ts).exp());
        let (ca, cb, cc) = (2.0 / 3.0, -0.5, -1.0 / 6.0);
        let lin = -ca * (p1 + p3) - cb * (1.0 + p3) - cc * (1.0 + p1);
        let constant = ca * p1 * p3 + cb * p3 + cc * p1;
        let want = -constant / lin;
        let z = sampled_zeros(&a, &b, &c, ts)?;
        assert_eq!(z.len(), 1);
        assert!(
            (z[0].re - want).abs() < 1e-10 * want.abs().max(1.0) && z[0].im.abs() < 1e-12,
            "T = {ts}: {:?} vs {want}",
            z[0]
        );
    }
    Ok(())
}

/// Simulates the inversion designed on the sampled model (deadbeat tracking of y_d = 0,
/// u_k = −(CΓ)⁻¹CΦx_k) on that model for `steps` samples; checks that the output vanishes at
/// every sample and returns the largest state norm of each tenth of the run.
fn simulate_sampled_inversion(
    plant: &FlexibleArm<f64>,
    eta: f64,
    ts: f64,
    steps: usize,
) -> Result<Vec<f64>, Box<dyn std::error::Error>> {
    let lin = plant.linearize(eta)?;
    let (phi, gamma) = zero_order_hold(&lin.a, &lin.b, ts)?;
    let cg = (&lin.c * &gamma)[(0, 0)];
    let n = lin.a.nrows();
    let mut x = DVector::from_fn(n, |i, _| 1e-3 * (1.0 + i as f64).sin());
    let mut windows = vec![0.0f64; 10];
    for k in 0..steps {
        let u = -(&lin.c * &phi * &x)[(0, 0)] / cg;
        x = &phi * &x + &gamma * u;
        let y = (&lin.c * &x)[(0, 0)];
        assert!(y.abs() < 1e-12 * x.norm().max(1e-300), "k = {k}: y = {y}");
        let w = &mut windows[k * 10 / steps];
        *w = w.max(x.norm());
    }
    Ok(windows)
}

/// Undamped arm: the sampled model's zeros (the closed-loop poles of the inversion designed on
/// it) lie on the unit circle — a lossless plant's sampled numerator is palindromic, so its
/// zeros come in pairs z, 1/z̄, and one is exactly −1 (odd degree). Simulated, that loop
/// neither decays nor grows.
#[test]
fn sampled_inversion_of_the_undamped_arm_is_marginal() -> R {
    let arm = benchmark()?;
    let ts = 1e-3;
    let lin = arm.linearize(0.9)?;
    let zeros = sampled_zeros(&lin.a, &lin.b, &lin.c, ts)?;
    assert_eq!(zeros.len(), lin.a.nrows() - 1);
    for z in &zeros {
        assert!((z.norm() - 1.0).abs() < 1e-9, "{z}");
    }
    assert!(zeros.iter().any(|z| (z + 1.0).norm() < 1e-6), "{zeros:?}");
    let windows = simulate_sampled_inversion(&arm, 0.9, ts, 20_000)?;
    let (lo, hi) = windows[1..]
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &w| (a.min(w), b.max(w)));
    eprintln!("undamped: window maxima of |x| from {lo:e} to {hi:e}");
    assert!(hi < 3.0 * lo, "{windows:?}");
    Ok(())
}

/// Damped plant (c = 0.02): the zeros of the flexible modes move inside the unit circle, but
/// the sampling zero moves outside it (measured −1.00369 at 1 ms), so the inversion designed on
/// the sampled model grows at the Nyquist frequency; the simulated state grows at the rate
/// that zero predicts.
#[test]
fn sampled_inversion_of_a_damped_arm_grows_at_the_nyquist_frequency() -> R {
    let base = Arm::de_luca_siciliano_1989()?;
    let plant = FlexibleArm::new(&base.with_modal_damping(0.02)?)?;
    let ts = 1e-3;
    let lin = plant.linearize(0.9)?;
    let zeros = sampled_zeros(&lin.a, &lin.b, &lin.c, ts)?;
    let dominant = zeros
        .iter()
        .copied()
        .max_by(|a, b| a.norm().total_cmp(&b.norm()))
        .ok_or("no zeros")?;
    assert!(dominant.re < -1.0 && dominant.im.abs() < 1e-12, "{zeros:?}");
    for z in zeros.iter().filter(|z| z.re > 0.0) {
        assert!(z.norm() < 1.0, "{z}");
    }
    let predicted = dominant.norm().ln() / ts;
    let steps = 4_000;
    let windows = simulate_sampled_inversion(&plant, 0.9, ts, steps)?;
    let span = 5.0 * steps as f64 / 10.0 * ts;
    let measured = (windows[9] / windows[4]).ln() / span;
    eprintln!(
        "c = 0.02: dominant zero {dominant:.6}, predicted {predicted:.5e} 1/s, simulated {measured:.5e} 1/s"
    );
    assert!(
        (measured - predicted).abs() < 0.02 * predicted,
        "{measured} vs {predicted}"
    );
    Ok(())
}

/// For small T_s the sampled zeros are e^{z T_s} of the continuous zeros (the zero dynamics'
/// eigenvalues) plus one sampling zero near −1 (relative degree 2).
#[test]
fn sampled_zeros_tend_to_the_continuous_ones() -> R {
    let arm = benchmark()?;
    let eta = 0.9;
    let ts = 1e-4;
    let lin = arm.linearize(eta)?;
    let mut zeros = sampled_zeros(&lin.a, &lin.b, &lin.c, ts)?;
    let continuous = arm.zero_dynamics(eta)?.eigenvalues;
    assert_eq!(zeros.len(), continuous.len() + 1);
    let sampling = zeros
        .iter()
        .position(|z| (z + 1.0).norm() < 0.01)
        .ok_or("no sampling zero near -1")?;
    zeros.remove(sampling);
    for zc in &continuous {
        let image = (zc * ts).exp();
        let nearest = zeros
            .iter()
            .map(|z| (z - image).norm())
            .fold(f64::INFINITY, f64::min);
        // The ZOH shifts each zero by O(T_s²) relative (the images differ from e^{zT} at
        // second order in T_s·|z|).
        assert!(
            nearest < 1e-4,
            "e^(zT) = {image}: nearest sampled zero {nearest:e} away"
        );
    }
    Ok(())
}

#[test]
fn map_agrees_with_sampled_loops_and_finds_the_continuous_boundary() -> R {
    let arm = benchmark()?;
    let map = StabilityMap::builder(&arm)
        .etas(vec![0.0, 0.5, 0.9, 1.5, 1.8, 1.9, 2.5])
        .sample_times(vec![1e-4, 1e-3, 5e-3])
        .compute()?;
    for (t, &ts) in map.sample_times().iter().enumerate() {
        for (e, &eta) in map.etas().iter().enumerate() {
            if eta == 0.0 {
                continue;
            }
            let mut law = PointInversion::new(
                &arm,
                eta,
                Gains::de_luca_siciliano_1989(),
                InversionOptions {
                    allow_unstable: true,
                    ..InversionOptions::default()
                },
            )?;
            let direct = SampledLoop::new(&arm, &mut law, ts)?.growth_rate();
            assert_eq!(map.growth_rate(t, e).to_bits(), direct.to_bits());
        }
    }
    // The paper's point: σ = 1.0915 1/s at η = 0.9 ft and 1 ms (simulated in sampled.rs).
    assert!((map.growth_rate(1, 2) - 1.0915).abs() < 1e-3);
    // Sampled, every η > 0 grows; the continuous loop is marginal below η* and unstable above.
    for t in 0..3 {
        for e in 1..map.etas().len() {
            assert!(map.growth_rate(t, e) > 0.0, "t {t}, e {e}");
        }
        assert_eq!(map.stable_up_to(t), None);
    }
    let eta_star = map.eta_star().ok_or("no eta*")?;
    assert!((1.8..1.9).contains(&eta_star), "{eta_star}");
    assert_eq!(map.continuous_boundary(), Some(1.9));
    Ok(())
}

#[test]
fn a_damped_plant_is_stable_over_part_of_the_map() -> R {
    let base = Arm::de_luca_siciliano_1989()?;
    let nominal = FlexibleArm::new(&base)?;
    let plant = FlexibleArm::new(&base.with_modal_damping(0.02)?)?;
    let map = StabilityMap::builder(&nominal)
        .plant(&plant)
        .etas(vec![0.0, 0.3, 0.6, 0.9, 1.2, 1.5, 1.8])
        .sample_times(vec![1e-3, 1e-2])
        .compute()?;
    // restore.rs: σ(0.9 ft, 1 ms, c = 0.02) = −1.2464 1/s.
    assert!((map.growth_rate(0, 3) + 1.2464).abs() < 1e-3);
    let limit = map.stable_up_to(0).ok_or("1 ms not stable at eta = 0")?;
    assert!(limit >= 0.9, "{limit}");
    // The damping moves the continuous loop off the imaginary axis below η*.
    assert!(map.continuous_max_real_part(3) < -1e-3);
    // A slower rate shrinks the stable range.
    assert!(map.stable_up_to(1).unwrap_or(-1.0) < limit);
    Ok(())
}

#[test]
fn bad_input_is_an_error() -> R {
    let arm = benchmark()?;
    assert!(
        StabilityMap::builder(&arm)
            .etas(vec![5.0])
            .sample_times(vec![1e-3])
            .compute()
            .is_err()
    );
    assert!(
        StabilityMap::builder(&arm)
            .etas(vec![0.5])
            .sample_times(vec![0.0])
            .compute()
            .is_err()
    );
    let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
    let b = DVector::from_vec(vec![1.0, 0.0]);
    let c = RowDVector::from_vec(vec![0.0, 1.0]); // CΓ = 0
    assert!(sampled_zeros(&a, &b, &c, 1e-3).is_err());
    Ok(())
}
