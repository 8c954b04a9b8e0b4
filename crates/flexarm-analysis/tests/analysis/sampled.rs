//! Sampled-data stability of the linearized closed loops: the zero-order-hold discretization
//! against its series, the gain against a second step, the growth rate against a simulation.

use flexarm_analysis::{SampledLoop, zero_order_hold};
use flexarm_control::{
    Controller, Cycloidal, Gains, InversionOptions, JointInversion, Pd, PointInversion,
};
use flexarm_dynamics::{Arm, FlexibleArm};
use flexarm_sim::{Settings, Simulation, Solver};
use nalgebra::DMatrix;

type R = Result<(), Box<dyn std::error::Error>>;

fn benchmark() -> Result<FlexibleArm<f64>, Box<dyn std::error::Error>> {
    Ok(FlexibleArm::new(&Arm::de_luca_siciliano_1989()?)?)
}

fn point(
    arm: &FlexibleArm<f64>,
    eta: f64,
) -> Result<PointInversion<f64>, Box<dyn std::error::Error>> {
    Ok(PointInversion::new(
        arm,
        eta,
        Gains::de_luca_siciliano_1989(),
        InversionOptions {
            allow_unstable: true,
            ..InversionOptions::default()
        },
    )?)
}

fn joint(arm: &FlexibleArm<f64>) -> Result<JointInversion<f64>, Box<dyn std::error::Error>> {
    Ok(JointInversion::closed_loop(
        arm,
        Gains::de_luca_siciliano_1989(),
        InversionOptions::default(),
    )?)
}

/// (a) Φ − (I + AT + A²T²/2) and Γ − (BT + ABT²/2) are O(T³): halving T divides them by ≈ 8.
#[test]
fn zero_order_hold_matches_its_series() -> R {
    let arm = benchmark()?;
    let lin = arm.linearize(0.0)?;
    let (a, b) = (&lin.a, &lin.b);
    let n = a.nrows();
    let residuals = |t: f64| -> Result<(f64, f64), Box<dyn std::error::Error>> {
        let (phi, gamma) = zero_order_hold(a, b, t)?;
        let series_phi = DMatrix::identity(n, n) + a * t + a * a * (t * t / 2.0);
        let series_gamma = b * t + a * b * (t * t / 2.0);
        Ok(((phi - series_phi).norm(), (gamma - series_gamma).norm()))
    };
    // The third-order terms: A³T³/6 and A²BT³/6.
    let t0 = 1e-4;
    let (p0, g0) = residuals(t0)?;
    let p3 = (a * a * a).norm() * t0.powi(3) / 6.0;
    let g3 = (a * a * b).norm() * t0.powi(3) / 6.0;
    eprintln!(
        "T = {t0}: |dPhi| = {p0:.3e} (A^3T^3/6: {p3:.3e}), |dGamma| = {g0:.3e} (A^2BT^3/6: {g3:.3e})"
    );
    assert!((p0 / p3 - 1.0).abs() < 0.05, "{p0} vs {p3}");
    assert!((g0 / g3 - 1.0).abs() < 0.05, "{g0} vs {g3}");
    for t in [1e-4, 5e-5, 2.5e-5] {
        let (p, g) = residuals(t)?;
        let (p2, g2) = residuals(t / 2.0)?;
        eprintln!("T = {t}: ratios {:.4} {:.4}", p / p2, g / g2);
        assert!((p / p2 - 8.0).abs() < 0.4, "Phi: {p} / {p2}");
        assert!((g / g2 - 8.0).abs() < 0.4, "Gamma: {g} / {g2}");
    }
    // And the bad sample times are refused.
    for t in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
        assert!(zero_order_hold(a, b, t).is_err(), "{t}");
    }
    // And a matrix that is not finite, or becomes so times T_s, at once (nalgebra's
    // exponential squared 2^s times for a norm of 2^s and did not return on an infinite one).
    // 1e100: finite, but its eighth power overflows and nalgebra asked for u64::MAX squarings.
    for (entry, t) in [
        (f64::INFINITY, 1e-3),
        (f64::NAN, 1e-3),
        (1e308, 10.0),
        (1e100, 1e-3),
    ] {
        let mut bad = a.clone();
        bad[(0, 0)] = entry;
        assert!(matches!(
            zero_order_hold(&bad, b, t),
            Err(flexarm_analysis::AnalysisError::NonFiniteDiscretization { .. })
        ));
    }
    Ok(())
}

/// The gain by central differences agrees with a second step size, and with the exactly
/// linear PD law.
#[test]
fn gain_does_not_depend_on_the_step() -> R {
    let arm = benchmark()?;
    let mut laws: Vec<(&str, Box<dyn Controller<f64>>)> = vec![
        (
            "pd",
            Box::new(Pd::new(&arm, Gains::de_luca_siciliano_1989())),
        ),
        ("joint", Box::new(joint(&arm)?)),
        ("point 0.9", Box::new(point(&arm, 0.9)?)),
        ("point 3", Box::new(point(&arm, 3.0)?)),
    ];
    for (name, law) in &mut laws {
        let k1 = SampledLoop::with_step(&arm, law.as_mut(), 1e-3, 1e-6)?;
        let k2 = SampledLoop::with_step(&arm, law.as_mut(), 1e-3, 1e-4)?;
        let d = (k1.gain() - k2.gain()).norm() / k1.gain().norm();
        eprintln!("{name}: K = {:.6e}, relative difference {d:.2e}", k1.gain());
        assert!(d < 1e-6, "{name}: {d}");
        assert_eq!(k1.rest_torque(), 0.0, "{name}");
    }
    let b_hat = arm.b11(&[0.0, 0.0]);
    let pd = SampledLoop::new(
        &arm,
        &mut Pd::new(&arm, Gains::de_luca_siciliano_1989()),
        1e-3,
    )?;
    let k = pd.gain();
    assert!((k[0] + 2500.0 * b_hat).abs() < 1e-6 * 2500.0 * b_hat, "{k}");
    assert!((k[3] + 100.0 * b_hat).abs() < 1e-6 * 100.0 * b_hat, "{k}");
    for j in [1, 2, 4, 5] {
        assert!(k[j].abs() < 1e-6, "{k}");
    }
    Ok(())
}

/// The numbers of every law at 0.1, 1 and 5 ms (printed with --nocapture), and the
/// T_s → 0 limit: ln λ(Φ + ΓK)/T_s → λ(A + BK).
#[test]
fn table_and_continuous_limit() -> R {
    let arm = benchmark()?;
    for ts in [1e-4, 1e-3, 5e-3] {
        let mut laws: Vec<(&str, Box<dyn Controller<f64>>)> = vec![
            (
                "pd",
                Box::new(Pd::new(&arm, Gains::de_luca_siciliano_1989())),
            ),
            (
                "pd+ff",
                Box::new(Pd::with_feedforward(&arm, Gains::de_luca_siciliano_1989())),
            ),
            ("joint", Box::new(joint(&arm)?)),
            ("point 0.5", Box::new(point(&arm, 0.5)?)),
            ("point 0.9", Box::new(point(&arm, 0.9)?)),
            ("point 1.5", Box::new(point(&arm, 1.5)?)),
            ("point 3", Box::new(point(&arm, 3.0)?)),
        ];
        for (name, law) in &mut laws {
            let s = SampledLoop::new(&arm, law.as_mut(), ts)?;
            eprintln!(
                "T_s = {ts:e}: {name:>10}: rho = {:.12}, sigma = {:+.6e} 1/s, omega_dom = {:.4} rad/s ({:.4} Hz), max Re(A+BK) = {:+.6e}",
                s.spectral_radius(),
                s.growth_rate(),
                s.dominant_frequency(),
                s.dominant_frequency() / (2.0 * std::f64::consts::PI),
                s.continuous_max_real_part()
            );
        }
    }
    // The limit, for joint inversion: its continuous loop has poles at −50 (double) and on the
    // imaginary axis (the undamped zero dynamics).
    let s = SampledLoop::new(&arm, &mut joint(&arm)?, 1e-6)?;
    let mut from_discrete: Vec<_> = s
        .discrete_eigenvalues()
        .iter()
        .map(|l| l.ln() / 1e-6)
        .collect();
    let mut cont = s.continuous_eigenvalues().to_vec();
    let key = |a: &nalgebra::Complex<f64>, b: &nalgebra::Complex<f64>| {
        a.im.total_cmp(&b.im).then(a.re.total_cmp(&b.re))
    };
    from_discrete.sort_by(key);
    cont.sort_by(key);
    // The double pole at −50 is defective (a Jordan block): the O(T_s²) difference between
    // Φ + ΓK and e^{(A+BK)T_s} splits it by O(T_s) in λ(Φ + ΓK), i.e. by O(1) in ln λ / T_s
    // (−50.25 measured), hence the 1 % tolerance.
    for (d, c) in from_discrete.iter().zip(&cont) {
        assert!((d - c).norm() < 1e-2 * (1.0 + c.norm()), "{d} vs {c}");
    }
    Ok(())
}

/// (c) Joint inversion (η = 0): NOT marginal when sampled. Its continuous loop is marginal
/// (the undamped zero dynamics ±13.457i, ±88.907i and the double pole −50), but the sampled
/// loop has ρ − 1 ≈ 3.8e-7 at 1 ms: a slow growth σ ≈ 3.8e-4 1/s of the zero-dynamics mode
/// 13.457 rad/s, proportional to T_s (σ/T_s ≈ 0.38 1/s²) and three to four orders below point
/// inversion at η = 0.9 ft. This test pins the measured values.
#[test]
fn joint_inversion_grows_slowly_in_proportion_to_the_sample_time() -> R {
    let arm = benchmark()?;
    let zd = arm.zero_dynamics(0.0)?;
    let omega0 = zd
        .eigenvalues
        .iter()
        .map(|l| l.im.abs())
        .fold(f64::INFINITY, f64::min);
    let point_sigma = SampledLoop::new(&arm, &mut point(&arm, 0.9)?, 1e-3)?.growth_rate();
    for ts in [1e-4, 1e-3, 5e-3] {
        let s = SampledLoop::new(&arm, &mut joint(&arm)?, ts)?;
        let sigma = s.growth_rate();
        eprintln!(
            "joint, T_s = {ts}: rho - 1 = {:.4e}, sigma = {sigma:.4e} 1/s, sigma/T_s = {:.4} 1/s^2, omega = {:.4} rad/s, max Re(A+BK) = {:.2e}",
            s.spectral_radius() - 1.0,
            sigma / ts,
            s.dominant_frequency(),
            s.continuous_max_real_part()
        );
        assert!(s.continuous_max_real_part().abs() < 1e-9 * 100.0);
        assert!(s.spectral_radius() > 1.0 + 1e-9, "{}", s.spectral_radius());
        assert!(sigma / ts > 0.3 && sigma / ts < 0.45, "{sigma}");
        assert!((s.dominant_frequency() / omega0 - 1.0).abs() < 1e-3);
        if ts == 1e-3 {
            assert!(sigma < 1e-3 * point_sigma, "{sigma} vs {point_sigma}");
        }
    }
    Ok(())
}

/// The sampled map itself against a simulation of the nonlinear plant: under joint inversion
/// at 1 ms from δ₁(0) = 1e-6, x(t_k) = (Φ + ΓK)^k x(0) to O(|x|²) and the solver's error.
#[test]
fn sampled_map_matches_simulation() -> R {
    let arm = benchmark()?;
    let mut law = joint(&arm)?;
    let s = SampledLoop::new(&arm, &mut law, 1e-3)?;
    let n = 2 * arm.modes() + 2;
    let mut x0 = vec![0.0; n];
    x0[1] = 1e-6;
    let sim = Simulation::builder(&arm, &mut law, &Cycloidal::new(0.0, 0.0, 1.0)?)
        .initial_state(&x0)
        .settings(Settings {
            duration: 50.0,
            sample_time: 1e-3,
            solver: Solver::Dop853 {
                rtol: 1e-12,
                atol: 1e-20,
            },
            ..Settings::default()
        })
        .run()?;
    let m = s.closed_loop_matrix();
    let mut x = nalgebra::DVector::from_vec(x0);
    let mut worst: f64 = 0.0;
    for k in 0..sim.record.len() {
        let xs = nalgebra::DVector::from_column_slice(sim.record.state_at(k).unwrap());
        worst = worst.max((&xs - &x).norm() / x.norm());
        x = &m * x;
    }
    eprintln!("joint, 50 s: worst relative difference map vs simulation {worst:.3e}");
    assert!(worst < 1e-4, "{worst}");
    Ok(())
}

/// (d) Point inversion at η = 0.9 ft: the continuous-time loop is stable (or marginal), the
/// sampled one at 1 ms is not.
#[test]
fn point_inversion_sampled_loop_is_unstable() -> R {
    let arm = benchmark()?;
    let s = SampledLoop::new(&arm, &mut point(&arm, 0.9)?, 1e-3)?;
    let scale = s
        .continuous_eigenvalues()
        .iter()
        .map(|l| l.norm())
        .fold(1.0, f64::max);
    assert!(
        s.continuous_max_real_part() <= 1e-9 * scale,
        "{}",
        s.continuous_max_real_part()
    );
    assert!(s.spectral_radius() > 1.0 + 1e-9, "{}", s.spectral_radius());
    assert!(s.growth_rate() > 0.0);
    Ok(())
}

/// (b) The growth of the dominant mode in a simulation of the nonlinear plant under point
/// inversion at η = 0.9 ft, 1 ms, from a small perturbation, matches σ.
#[test]
fn growth_rate_matches_simulation() -> R {
    let arm = benchmark()?;
    let mut law = point(&arm, 0.9)?;
    let s = SampledLoop::new(&arm, &mut law, 1e-3)?;
    let sigma = s.growth_rate();
    let rest = Cycloidal::new(0.0, 0.0, 1.0)?;
    let n = 2 * arm.modes() + 2;
    let mut x0 = vec![0.0; n];
    // δ₁(0) such that |x| reaches about 1e-6 at 20 s: the plant stays linear to O(1e-6).
    let amp = 1e-6 * (-20.0 * sigma).min(0.0).exp();
    x0[1] = amp;
    let sim = Simulation::builder(&arm, &mut law, &rest)
        .initial_state(&x0)
        .settings(Settings {
            duration: 20.0,
            sample_time: 1e-3,
            solver: Solver::Dop853 {
                rtol: 1e-12,
                atol: 1e-14 * amp / 1e-6,
            },
            ..Settings::default()
        })
        .run()?;
    let rec = &sim.record;
    // The largest |x| over one period of the dominant mode ending at t (|x| of an oscillating
    // mode depends on its phase; the maximum over a period does not).
    let period = 2.0 * std::f64::consts::PI / s.dominant_frequency();
    let norm_at = |t: f64| -> f64 {
        (0..rec.len())
            .filter(|&k| rec.t[k] > t - period - 1e-9 && rec.t[k] <= t + 1e-9)
            .map(|k| {
                rec.state_at(k)
                    .unwrap()
                    .iter()
                    .map(|v| v * v)
                    .sum::<f64>()
                    .sqrt()
            })
            .fold(0.0, f64::max)
    };
    let (n10, n20) = (norm_at(10.0), norm_at(20.0));
    let measured = (n20 / n10).ln() / 10.0;
    eprintln!(
        "sigma = {sigma:.6} 1/s, simulated {measured:.6} 1/s (|x(10)| = {n10:.3e}, |x(20)| = {n20:.3e}), omega = {:.4} rad/s",
        s.dominant_frequency()
    );
    assert!(
        (measured / sigma - 1.0).abs() < 0.05,
        "{measured} vs {sigma}"
    );
    Ok(())
}

/// The rigid arm (m = 0) under PD: the sampled double integrator J θ̈ = u with
/// u = −J(k_p θ + k_v θ̇) held over T has the closed-form matrix
/// [1 − k_pT²/2, T − k_vT²/2; −k_pT, 1 − k_vT], whose characteristic polynomial
/// z² − (2 − k_pT²/2 − k_vT) z + (1 − k_pT²/2)(1 − k_vT) + k_pT(T − k_vT²/2) gives ρ.
#[test]
fn rigid_arm_pd_matches_the_closed_form() -> R {
    let arm = FlexibleArm::new(&Arm::de_luca_siciliano_1989()?.with_modes(0))?;
    let (kp, kv) = (2500.0, 100.0);
    for t in [1e-4, 1e-3, 5e-3] {
        let s = SampledLoop::new(&arm, &mut Pd::new(&arm, Gains::de_luca_siciliano_1989()), t)?;
        let tr = 2.0 - kp * t * t / 2.0 - kv * t;
        let det = (1.0 - kp * t * t / 2.0) * (1.0 - kv * t) + kp * t * (t - kv * t * t / 2.0);
        let disc = tr * tr - 4.0 * det;
        let rho = if disc >= 0.0 {
            (tr.abs() + disc.sqrt()) / 2.0
        } else {
            det.sqrt()
        };
        eprintln!(
            "rigid PD, T = {t}: rho = {:.15} (closed form {rho:.15})",
            s.spectral_radius()
        );
        assert!(
            (s.spectral_radius() - rho).abs() < 1e-9,
            "{} vs {rho}",
            s.spectral_radius()
        );
        assert!((s.continuous_max_real_part() + 50.0).abs() < 1e-3);
    }
    Ok(())
}

/// The finding over η ∈ (0, η*): the continuous loop of point inversion is marginal
/// (max Re λ(A + BK) within 1e-9·max|λ| of 0), the sampled one at 1 ms grows (ρ > 1).
#[test]
fn point_inversion_sampled_loops_grow_below_eta_star() -> R {
    let arm = benchmark()?;
    let eta_star = arm.eta_star()?.ok_or("no eta*")?;
    for eta in [0.05, 0.1, 0.25, 0.5, 0.9, 1.2, 1.5, 1.8] {
        assert!(eta < eta_star);
        let s = SampledLoop::new(&arm, &mut point(&arm, eta)?, 1e-3)?;
        let scale = s
            .continuous_eigenvalues()
            .iter()
            .map(|l| l.norm())
            .fold(1.0, f64::max);
        eprintln!(
            "eta = {eta}: rho - 1 = {:.4e}, sigma = {:.4e} 1/s, omega = {:.3} rad/s, max Re(A+BK) = {:.2e}",
            s.spectral_radius() - 1.0,
            s.growth_rate(),
            s.dominant_frequency(),
            s.continuous_max_real_part()
        );
        assert!(s.continuous_max_real_part() <= 1e-9 * scale, "{eta}");
        assert!(
            s.spectral_radius() > 1.0 + 1e-9,
            "{eta}: {}",
            s.spectral_radius()
        );
    }
    Ok(())
}
