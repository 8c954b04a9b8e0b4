//! Output feedback from scenario files: the readings are the plant's (checked against an
//! independent curvature by finite differences of the deflection), the estimate and the
//! readings reach the record, the CSV and `summary.json`, and the scenario's Kalman filter is
//! consistent with the torque noise its plant is given.

use flexarm_dynamics::ArmKinematics;
use flexarm_sim::Scenario;
use flexarm_sim::io::{summary_json, trajectory_csv};
use nalgebra::{DMatrix, DVector};

/// The columns of a CSV text by name.
fn columns(csv: &str) -> std::collections::HashMap<String, Vec<f64>> {
    let mut lines = csv.lines();
    let names: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let mut cols: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
    for line in lines {
        for (c, v) in cols.iter_mut().zip(line.split(',')) {
            c.push(v.parse().unwrap());
        }
    }
    names.into_iter().zip(cols).collect()
}

#[test]
fn a_scenarios_readings_are_the_plants_and_its_estimates_are_recorded() {
    // The paper's move from a 4096-count encoder and a gauge at 0.3 ft read every second
    // sample, on a plant of three modes (the gauge sees all three).
    let toml = "[plant]\nmodes = 3\n[simulation]\nduration = 0.6\n\
        [[measurement]]\nkind = \"encoder\"\ncounts_per_rev = 4096\n\
        [[measurement]]\nkind = \"strain\"\nposition = 0.3\nnoise_std = 1e-4\nnoise_seed = 3\nevery = 2\n\
        [estimator]\nkind = \"kalman\"\n";
    let s = Scenario::from_toml(toml, "readings").unwrap();
    let sim = s.run().unwrap();
    assert!(sim.termination.is_completed());
    let r = &sim.record;
    assert_eq!((r.layout.measurement_dim, r.layout.estimate_dim), (2, 6));
    let (_, plant) = s.models().unwrap();
    let q = std::f64::consts::TAU / 4096.0;
    // κ(x) = ∂²w/∂x² by central differences of w(x) = Σ φᵢ(x/L) δᵢ.
    let (x, h) = (0.3, 1e-3);
    let rows: Vec<Vec<f64>> = [x - h, x, x + h]
        .iter()
        .map(|&p| plant.deflection_row(p).unwrap().iter().copied().collect())
        .collect();
    let mut noise = Vec::new();
    for k in 0..r.len() {
        let y = r.measurement_at(k).unwrap();
        let state = r.state_at(k).unwrap();
        assert_eq!(
            y[0],
            (state[0] / q).round() * q,
            "sample {k}: the nearest count"
        );
        if k % 2 == 1 {
            assert!(
                y[1].is_nan(),
                "sample {k}: the gauge is read every second sample"
            );
            continue;
        }
        let kappa: f64 = (0..3)
            .map(|i| (rows[0][i] - 2.0 * rows[1][i] + rows[2][i]) / (h * h) * state[1 + i])
            .sum();
        noise.push(y[1] - kappa);
    }
    let n = noise.len() as f64;
    let mean = noise.iter().sum::<f64>() / n;
    let sd = (noise.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / n).sqrt();
    assert!(mean.abs() < 4.0 * 1e-4 / n.sqrt(), "mean {mean:e}");
    assert!((sd / 1e-4 - 1.0).abs() < 0.1, "sd {sd:e}");
    // The CSV carries the readings and the estimate; summary.json's errors are theirs.
    let csv = trajectory_csv(&sim);
    assert!(csv.lines().next().unwrap().ends_with(
        ",y_1,y_2,theta_hat,delta_hat_1,delta_hat_2,theta_dot_hat,delta_dot_hat_1,delta_dot_hat_2"
    ));
    let c = columns(&csv);
    let summary = summary_json(&sim);
    let e = &summary["estimation_error"];
    let names = [
        "theta",
        "delta_1",
        "delta_2",
        "theta_dot",
        "delta_dot_1",
        "delta_dot_2",
    ];
    let hats = [
        "theta_hat",
        "delta_hat_1",
        "delta_hat_2",
        "theta_dot_hat",
        "delta_dot_hat_1",
        "delta_dot_hat_2",
    ];
    for (j, name) in names.iter().enumerate() {
        assert_eq!(e["states"][j], *name);
        let err: Vec<f64> = c[hats[j]]
            .iter()
            .zip(&c[*name])
            .map(|(a, b)| a - b)
            .collect();
        let rms = (err.iter().map(|v| v * v).sum::<f64>() / err.len() as f64).sqrt();
        let max = err.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let (r_json, m_json) = (e["rms"][j].as_f64().unwrap(), e["max"][j].as_f64().unwrap());
        assert!(
            (rms - r_json).abs() <= 1e-12 * rms,
            "{name}: {rms} vs {r_json}"
        );
        assert!(
            (max - m_json).abs() <= 1e-12 * max,
            "{name}: {max} vs {m_json}"
        );
        assert!(rms > 0.0);
    }
    // The gauge's readings are NaN in the CSV between its samples.
    assert!(c["y_2"][1].is_nan() && c["y_2"][2].is_finite());
}

#[test]
fn a_scenarios_kalman_filter_is_consistent_with_its_plants_torque_noise() {
    // The arm held at rest by PD on the Kalman estimate; the plant's torque noise equal to the
    // filter's process noise (0.5 ft·lb), the readings' noise as declared. Over 20 s the
    // variance of each estimation error matches diag((I − K C) P) within 15 %, and the
    // innovations, rebuilt from the recorded readings, estimates and torques, are white.
    let toml = "[trajectory]\nstart_deg = 0.0\nend_deg = 0.0\n[controller]\nkind = \"pd\"\n\
        [plant]\ntorque_noise_std = 0.5\ntorque_noise_seed = 9\n[simulation]\nduration = 20.0\n\
        [[measurement]]\nkind = \"encoder\"\nnoise_std = 1e-6\n\
        [[measurement]]\nkind = \"strain\"\nposition = 0.2\nnoise_std = 1e-6\n\
        [estimator]\nkind = \"kalman\"\nprocess_noise = 0.5\n";
    let (sim, kf, posterior) = run_with_posterior(toml);
    let m = kf.model();
    let n = m.state_dim();
    let r = &sim.record;
    let burn = 5_000;
    let samples = r.len() - burn;
    for j in 0..n {
        let var = (burn..r.len())
            .map(|k| (r.estimate_at(k).unwrap()[j] - r.state_at(k).unwrap()[j]).powi(2))
            .sum::<f64>()
            / samples as f64;
        let ratio = var / posterior[(j, j)];
        assert!(
            (ratio - 1.0).abs() < 0.15,
            "state {j}: {var:e} / {:e} = {ratio}",
            posterior[(j, j)]
        );
    }
    // ν_k = y_k − C (Φ x̂_{k−1} + Γ u_{k−1}) − D u_{k−1}.
    let mut innovations = vec![Vec::new(); m.c.nrows()];
    for k in burn..r.len() {
        let prev = DVector::from_column_slice(r.estimate_at(k - 1).unwrap());
        let u = r.torque[k - 1];
        let prior = &m.phi * prev + &m.gamma * u;
        let y = r.measurement_at(k).unwrap();
        for (i, nu) in innovations.iter_mut().enumerate() {
            nu.push(y[i] - (m.c.row(i) * &prior)[0] - m.d[i] * u);
        }
    }
    crate::common::assert_white(&innovations, samples);
}

/// The error of `text`, which must be refused.
fn refused(text: &str) -> String {
    match Scenario::from_toml(text, "test.toml") {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_output_feedback_tables_name_the_key_and_value() {
    let encoder = "[[measurement]]\nkind = \"encoder\"\ncounts_per_rev = 4096\n";
    let gauge = "[[measurement]]\nkind = \"strain\"\nposition = 0.1\nnoise_std = 1e-4\n";
    let kalman = "[estimator]\nkind = \"kalman\"\n";
    let cases: Vec<(String, &[&str])> = vec![
        (encoder.to_string(), &["`measurement`", "[estimator]"]),
        (kalman.to_string(), &["`estimator`", "[[measurement]]"]),
        (
            format!("[sensor]\ndelay_samples = 1\n{encoder}{kalman}"),
            &["`sensor`", "[[measurement]]"],
        ),
        (
            format!("[[measurement]]\nnoise_std = 0.1\n{kalman}"),
            &["`measurement[0].kind`", "missing"],
        ),
        (
            format!("{encoder}[[measurement]]\nkind = \"gyro\"\n{kalman}"),
            &["`measurement[1].kind`", "gyro"],
        ),
        (
            format!("{encoder}[[measurement]]\nkind = \"strain\"\nnoise_std = 1e-4\n{kalman}"),
            &["`measurement[1].position`", "missing"],
        ),
        (
            format!(
                "{encoder}[[measurement]]\nkind = \"strain\"\nposition = 4.0\nnoise_std = 1e-4\n{kalman}"
            ),
            &["`measurement[1].position` = 4", "[0, 4)"],
        ),
        (
            format!(
                "{encoder}[[measurement]]\nkind = \"tachometer\"\ncounts_per_rev = 8\n{kalman}"
            ),
            &["`measurement[1].counts_per_rev` = 8", "encoder"],
        ),
        (
            format!("{encoder}[[measurement]]\nkind = \"tip-angle\"\n{kalman}"),
            &["`measurement[1].noise_std` = 0", "Kalman"],
        ),
        (
            format!(
                "{encoder}[[measurement]]\nkind = \"tip-angle\"\nnoise_std = 1e-3\nevery = 0\n{kalman}"
            ),
            &["`measurement[1].every` = 0"],
        ),
        (
            format!("{encoder}{gauge}[estimator]\nkind = \"ukf\"\n"),
            &["`estimator.kind`", "ukf"],
        ),
        (
            format!("{encoder}{gauge}{kalman}radius = 0.9\n"),
            &["`estimator.radius`", "luenberger"],
        ),
        (
            format!("{encoder}{gauge}{kalman}process_noise = 0.0\n"),
            &["`estimator.process_noise` = 0"],
        ),
        (
            format!("{encoder}{gauge}[estimator]\nkind = \"luenberger\"\nradius = 1.5\n"),
            &["`estimator.radius` = 1.5", "(0, 1]"],
        ),
        // Values in a list of keys as error messages print them (1e-300 was 300 zeros, cut).
        (
            format!("{encoder}{gauge}[estimator]\nkind = \"luenberger\"\nradius = 1e-300\n"),
            &["= \"luenberger\", 1e-300, "],
        ),
        (
            format!("{gauge}{kalman}"),
            &[
                "`estimator.kind, estimator.process_noise, measurement[0].noise_std`",
                "encoder",
            ],
        ),
        (
            "[controller]\nkind = \"lqr\"\nq = [1.0, 2.0, 3.0]\n".to_string(),
            &["`controller.q`", "3 entries", "6 weights"],
        ),
        (
            "[controller]\nkind = \"lqr\"\nq = [1.0, 1.0, 1.0, 1.0, 1.0, -1.0]\n".to_string(),
            &["`controller.q[5]` = -1"],
        ),
        (
            "[controller]\nkind = \"lqr\"\nr = 0.0\n".to_string(),
            &["`controller.r` = 0"],
        ),
        (
            "[controller]\nkind = \"pd\"\nr = 1.0\n".to_string(),
            &["`controller.r`", "lqr"],
        ),
        // And the other way round: the PD gains of a law without a joint PD.
        (
            "[controller]\nkind = \"lqr\"\nkp = 100.0\n".to_string(),
            &["`controller.kp` = 100", "\"lqr\" has no joint PD"],
        ),
        (
            "[controller]\nkind = \"none\"\nkv = 5.0\n".to_string(),
            &["`controller.kv` = 5", "\"none\" has no joint PD"],
        ),
        (
            "[plant]\ntorque_noise_seed = 3\n".to_string(),
            &["`plant.torque_noise_seed` = 3", "torque_noise_std"],
        ),
        (
            "[plant]\ntorque_noise_std = -0.1\n".to_string(),
            &["`plant.torque_noise_std` = -0.1"],
        ),
    ];
    for (text, needles) in &cases {
        let e = refused(text);
        for n in *needles {
            assert!(e.contains(n), "{text}\n-> {e}\n(missing {n:?})");
        }
    }
}

#[test]
fn the_lqr_law_and_its_design_come_from_the_scenario() {
    // kind = "lqr" without weights takes the documented defaults (for two modes the
    // published DEFAULT_Q); the design the command prints is the law the run uses: a
    // full-state LQR run at rest with an initial deflection returns to rest.
    use flexarm_estimate::LqrLaw;
    let s = Scenario::from_toml(
        "[controller]\nkind = \"lqr\"\n[trajectory]\nend_deg = 0.0\n[initial]\ndelta = [0.01, 0.0]\n",
        "lqr",
    )
    .unwrap();
    assert_eq!(s.lqr.as_ref().unwrap().q, LqrLaw::DEFAULT_Q.to_vec());
    assert_eq!(s.lqr.as_ref().unwrap().r, LqrLaw::DEFAULT_R);
    let (model, lqr) = s.lqr_design().unwrap();
    // The DARE, recomputed here: S = ΦᵀSΦ − ΦᵀSΓ (r + ΓᵀSΓ)⁻¹ ΓᵀSΦ + Q.
    let (phi, g, q) = (&model.phi, &model.gamma, lqr.q());
    let sm = lqr.s();
    let gs = g.transpose() * sm;
    let k = (&gs * phi) / (lqr.r() + (&gs * g)[0]);
    let res = phi.transpose() * sm * phi - sm - phi.transpose() * sm * g * &k + q;
    assert!(
        res.norm() <= 1e-10 * sm.norm(),
        "{:e}",
        res.norm() / sm.norm()
    );
    assert!((&k - lqr.gain()).norm() <= 1e-10 * k.norm());
    let sim = s.run().unwrap();
    let last = sim.record.state_at(sim.record.len() - 1).unwrap();
    assert!(last.iter().all(|v| v.abs() < 1e-4), "{last:?}");
    let first_deflection = sim.record.delta_at(0).unwrap()[0];
    assert_eq!(first_deflection, 0.01);
}

/// The completed run of scenario `toml`, its Kalman design and the predicted a-posteriori
/// covariance (I − K C) P.
fn run_with_posterior(
    toml: &str,
) -> (
    flexarm_sim::Simulation,
    flexarm_estimate::Kalman,
    DMatrix<f64>,
) {
    let s = Scenario::from_toml(toml, "consistency").unwrap();
    let sim = s.run().unwrap();
    assert!(sim.termination.is_completed());
    let kf = s.kalman_design().unwrap();
    let n = kf.model().state_dim();
    let posterior = (DMatrix::identity(n, n) - kf.gain() * &kf.model().c) * kf.prior_covariance();
    (sim, kf, posterior)
}

/// var(x̂_j − x_j) over t ≥ 5 s of a 20 s scenario run against diag((I − K C) P)_j.
fn consistency_ratios(toml: &str) -> Vec<f64> {
    let (sim, kf, posterior) = run_with_posterior(toml);
    let n = kf.model().state_dim();
    let r = &sim.record;
    let ks: Vec<usize> = (0..r.len()).filter(|&k| r.t[k] >= 5.0).collect();
    (0..n)
        .map(|j| {
            ks.iter()
                .map(|&k| (r.estimate_at(k).unwrap()[j] - r.state_at(k).unwrap()[j]).powi(2))
                .sum::<f64>()
                / ks.len() as f64
                / posterior[(j, j)]
        })
        .collect()
}

#[test]
fn on_the_moving_arm_the_filter_is_consistent_with_white_noise_but_not_with_quantization() {
    // The closed-loop joint inversion from the Kalman filter on the paper's move, 20 s, the
    // plant's torque noise equal to the filter's process noise (0.1 ft·lb), a gauge at 0.1 ft.
    // An encoder read with white noise of σ = q/√12 (q = 2π/4096): every error's variance
    // within 15 % of the prediction (measured: within 4 %). The same encoder quantized to 4096
    // counts, which the filter models with the same variance q²/12: θ's error is some 100 times
    // the prediction (measured 126), because the quantization error is not white but a slowly
    // varying function of θ; the deflections, read by the gauge, stay within 15 %.
    let scenario = |encoder: &str| {
        format!(
            "[controller]\nkind = \"joint-inversion\"\n[plant]\ntorque_noise_std = 0.1\n\
             torque_noise_seed = 4\n[simulation]\nduration = 20.0\n\
             [[measurement]]\nkind = \"encoder\"\n{encoder}\n\
             [[measurement]]\nkind = \"strain\"\nposition = 0.1\nnoise_std = 1e-4\n\
             [estimator]\nkind = \"kalman\"\nprocess_noise = 0.1\n"
        )
    };
    let q = std::f64::consts::TAU / 4096.0;
    let white = consistency_ratios(&scenario(&format!("noise_std = {:?}", q / 12f64.sqrt())));
    for (j, r) in white.iter().enumerate() {
        assert!((r - 1.0).abs() < 0.15, "white noise, state {j}: {r}");
    }
    let quantized = consistency_ratios(&scenario("counts_per_rev = 4096"));
    assert!(quantized[0] > 20.0, "quantized, theta: {}", quantized[0]);
    for j in [1, 2, 4, 5] {
        assert!(
            (quantized[j] - 1.0).abs() < 0.15,
            "quantized, state {j}: {}",
            quantized[j]
        );
    }
}

#[test]
fn the_estimated_joint_inversion_loses_the_full_state_laws_robustness_to_the_payload() {
    // From the state the closed-loop joint inversion tracks a plant of twice the payload
    // within 1.3e-4° (the paper's double load); from the Kalman filter on the nominal model
    // (a 4096-count encoder, the gauge at 0.1 ft) the same plant diverges (at 3.3 s), and a
    // quarter more payload already costs a third of a degree (0.31° against 0.044° nominal).
    let run = |scale: f64, estimated: bool| {
        let readings = if estimated {
            "[[measurement]]\nkind = \"encoder\"\ncounts_per_rev = 4096\n\
             [[measurement]]\nkind = \"strain\"\nposition = 0.1\nnoise_std = 1e-4\n\
             [estimator]\nkind = \"kalman\"\n"
        } else {
            ""
        };
        let toml = format!(
            "[plant]\npayload_scale = {scale:?}\n[controller]\nkind = \"joint-inversion\"\n{readings}"
        );
        Scenario::from_toml(&toml, "robustness")
            .unwrap()
            .run()
            .unwrap()
    };
    let full = run(2.0, false);
    assert!(full.termination.is_completed());
    assert!(full.metrics().max_joint_error_deg < 1e-3);
    let estimated = run(2.0, true);
    assert!(
        matches!(
            estimated.termination,
            flexarm_sim::Termination::Diverged { .. }
        ),
        "{:?}",
        estimated.termination
    );
    let (nominal, heavier) = (run(1.0, true), run(1.25, true));
    let (e0, e1) = (
        nominal.metrics().max_joint_error_deg,
        heavier.metrics().max_joint_error_deg,
    );
    assert!(e0 < 0.1 && e1 > 3.0 * e0, "{e0} -> {e1}");
}
