//! `flexarm design kalman|lqr SCENARIO --json`: the keys and shapes, and the printed solutions
//! checked against their own equations with plain arithmetic here (no linear-algebra library
//! shared with the solver).

use crate::common::flexarm;

type M = Vec<Vec<f64>>;

fn m(v: &serde_json::Value) -> M {
    serde_json::from_value(v.clone()).unwrap()
}
fn mul(a: &M, b: &M) -> M {
    (0..a.len())
        .map(|i| {
            (0..b[0].len())
                .map(|j| (0..b.len()).map(|k| a[i][k] * b[k][j]).sum())
                .collect()
        })
        .collect()
}
fn t(a: &M) -> M {
    (0..a[0].len())
        .map(|j| (0..a.len()).map(|i| a[i][j]).collect())
        .collect()
}
fn add(a: &M, b: &M, s: f64) -> M {
    a.iter()
        .zip(b)
        .map(|(x, y)| x.iter().zip(y).map(|(u, v)| u + s * v).collect())
        .collect()
}
fn norm(a: &M) -> f64 {
    a.iter().flatten().map(|v| v * v).sum::<f64>().sqrt()
}
/// The inverse by Gauss–Jordan elimination with partial pivoting.
fn inv(a: &M) -> M {
    let n = a.len();
    let mut w: M = a
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let mut r = r.clone();
            r.extend((0..n).map(|j| if i == j { 1.0 } else { 0.0 }));
            r
        })
        .collect();
    for c in 0..n {
        let p = (c..n)
            .max_by(|&i, &j| w[i][c].abs().total_cmp(&w[j][c].abs()))
            .unwrap();
        w.swap(c, p);
        let d = w[c][c];
        for v in &mut w[c] {
            *v /= d;
        }
        for i in 0..n {
            if i != c {
                let f = w[i][c];
                let row = w[c].clone();
                for (v, r) in w[i].iter_mut().zip(&row) {
                    *v -= f * r;
                }
            }
        }
    }
    w.into_iter().map(|r| r[n..].to_vec()).collect()
}
fn trace(a: &M) -> f64 {
    (0..a.len()).map(|i| a[i][i]).sum()
}
fn identity(n: usize) -> M {
    (0..n)
        .map(|i| (0..n).map(|j| if i == j { 1.0 } else { 0.0 }).collect())
        .collect()
}

fn design(kind: &str, scenario: &str) -> serde_json::Value {
    let (code, out, err) = flexarm(&["design", kind, scenario, "--json"]);
    assert_eq!(code, 0, "{err}");
    serde_json::from_str(&out).unwrap()
}

#[test]
fn the_kalman_design_satisfies_its_riccati_equation() {
    let d = design("kalman", "scenarios/joint_inversion_estimated.toml");
    assert_eq!(
        d["state_order"],
        serde_json::json!([
            "theta",
            "delta_1",
            "delta_2",
            "theta_dot",
            "delta_dot_1",
            "delta_dot_2"
        ])
    );
    assert_eq!(d["sample_time"], 1e-3);
    let [phi, gamma, c, dd, q, r, p, k] =
        ["phi", "gamma", "c", "d", "q", "r", "p", "k"].map(|key| m(&d[key]));
    let shape = |a: &M| (a.len(), a[0].len());
    assert_eq!(
        [
            phi.clone(),
            gamma.clone(),
            c.clone(),
            dd.clone(),
            q.clone(),
            r.clone(),
            p.clone(),
            k.clone()
        ]
        .iter()
        .map(shape)
        .collect::<Vec<_>>(),
        [
            (6, 6),
            (6, 1),
            (2, 6),
            (2, 1),
            (6, 6),
            (2, 2),
            (6, 6),
            (6, 2)
        ]
    );
    // Q = σ_w² Γ Γᵀ with σ_w = 0.1; R = diag(q²/12, σ²) for the encoder and the gauge.
    assert!(norm(&add(&q, &mul(&gamma, &t(&gamma)), -0.01)) <= 1e-15 * norm(&q));
    let step = std::f64::consts::TAU / 4096.0;
    assert!((r[0][0] - step * step / 12.0).abs() <= 1e-15 * r[0][0]);
    assert!((r[1][1] - 1e-8).abs() <= 1e-20 && r[0][1] == 0.0);
    // The encoder row reads θ; no reading has a torque feedthrough.
    assert_eq!(c[0], vec![1.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    assert_eq!(dd, vec![vec![0.0], vec![0.0]]);
    // P = Φ P Φᵀ − Φ P Cᵀ (C P Cᵀ + R)⁻¹ C P Φᵀ + Q and K = P Cᵀ (C P Cᵀ + R)⁻¹.
    let s_inv = inv(&add(&mul(&mul(&c, &p), &t(&c)), &r, 1.0));
    let pct = mul(&p, &t(&c));
    let riccati = add(
        &add(
            &mul(&mul(&phi, &p), &t(&phi)),
            &mul(&mul(&mul(&phi, &pct), &s_inv), &mul(&c, &mul(&p, &t(&phi)))),
            -1.0,
        ),
        &q,
        1.0,
    );
    let residual = norm(&add(&riccati, &p, -1.0)) / norm(&p);
    assert!(residual < 1e-10, "{residual:e}");
    let gain = mul(&pct, &s_inv);
    assert!(norm(&add(&gain, &k, -1.0)) <= 1e-9 * norm(&k));
    // The printed eigenvalues are those of (I − K C) Φ: their sum is its trace, all inside
    // the unit circle.
    let closed = mul(&add(&identity(6), &mul(&k, &c), -1.0), &phi);
    let eig: Vec<(f64, f64)> = serde_json::from_value(d["estimator_eigenvalues"].clone()).unwrap();
    assert_eq!(eig.len(), 6);
    let sum: f64 = eig.iter().map(|e| e.0).sum();
    assert!(
        (sum - trace(&closed)).abs() < 1e-10,
        "{sum} vs {}",
        trace(&closed)
    );
    assert!(eig.iter().all(|(re, im)| re.hypot(*im) < 1.0));
}

#[test]
fn the_lqr_design_satisfies_its_riccati_equation() {
    let d = design("lqr", "scenarios/lqg.toml");
    let [phi, gamma, q, s, k] = ["phi", "gamma", "q", "s", "k"].map(|key| m(&d[key]));
    let r = d["r"].as_f64().unwrap();
    assert_eq!(r, 1.0 / 9.0);
    assert_eq!(
        (0..6).map(|i| q[i][i]).collect::<Vec<_>>(),
        vec![1e6, 1.1e5, 1.1e5, 1e4, 1.1e3, 1.1e3]
    );
    // S = ΦᵀSΦ − ΦᵀSΓ (r + ΓᵀSΓ)⁻¹ ΓᵀSΦ + Q and K = (r + ΓᵀSΓ)⁻¹ ΓᵀSΦ.
    let gts = mul(&t(&gamma), &s);
    let denom = r + mul(&gts, &gamma)[0][0];
    let gain: M = vec![mul(&gts, &phi)[0].iter().map(|v| v / denom).collect()];
    assert!(norm(&add(&gain, &k, -1.0)) <= 1e-10 * norm(&k));
    let riccati = add(
        &add(
            &mul(&mul(&t(&phi), &s), &phi),
            &mul(&mul(&mul(&t(&phi), &s), &gamma), &gain),
            -1.0,
        ),
        &q,
        1.0,
    );
    let residual = norm(&add(&riccati, &s, -1.0)) / norm(&s);
    assert!(residual < 1e-10, "{residual:e}");
    let closed = add(&phi, &mul(&gamma, &k), -1.0);
    let eig: Vec<(f64, f64)> =
        serde_json::from_value(d["closed_loop_eigenvalues"].clone()).unwrap();
    let sum: f64 = eig.iter().map(|e| e.0).sum();
    assert!((sum - trace(&closed)).abs() < 1e-10);
    assert!(eig.iter().all(|(re, im)| re.hypot(*im) < 1.0));
}

#[test]
fn design_refuses_a_scenario_without_readings_and_prints_a_summary() {
    let (code, _, err) = flexarm(&["design", "kalman", "scenarios/pd.toml"]);
    assert_eq!(code, 1);
    assert!(
        err.contains("scenarios/pd.toml") && err.contains("[[measurement]]"),
        "{err}"
    );
    let (code, out, err) = flexarm(&["design", "lqr", "scenarios/lqg.toml"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("discrete LQR") && out.contains("K[theta"),
        "{out}"
    );
}
