//! Trajectories: derivatives against finite differences, boundary conditions, the paper's
//! formula.

use flexarm_control::{Cycloidal, Reference, RestToRest, Trajectory};

fn check_derivatives(traj: &dyn Trajectory<f64>, t_end: f64, ctx: &str) {
    let h = 1e-5;
    for i in 1..200 {
        let t = t_end * i as f64 / 200.0;
        let (a, b, r) = (traj.sample(t - h), traj.sample(t + h), traj.sample(t));
        let vel = (b.y - a.y) / (2.0 * h);
        let acc = (b.y_dot - a.y_dot) / (2.0 * h);
        let scale_v = r.y_dot.abs() + 1e-3;
        let scale_a = r.y_ddot.abs() + 1e-2;
        assert!(
            (vel - r.y_dot).abs() < 1e-6 * scale_v.max(1.0),
            "{ctx} t = {t}: ẏ {} vs fd {vel}",
            r.y_dot
        );
        assert!(
            (acc - r.y_ddot).abs() < 1e-5 * scale_a.max(1.0),
            "{ctx} t = {t}: ÿ {} vs fd {acc}",
            r.y_ddot
        );
    }
}

#[test]
fn cycloidal_matches_the_paper_and_finite_differences() {
    let c = Cycloidal::de_luca_siciliano_1989();
    check_derivatives(&c, 2.0, "cycloidal");
    // ẏ_d = (90/T)(1 − cos(360t/T)) deg/s with the angle in degrees (paper §5).
    for i in 0..=40 {
        let t = 0.05 * i as f64;
        let deg_per_s = (90.0 / 2.0) * (1.0 - (360.0 * t / 2.0f64).to_radians().cos());
        let r: Reference<f64> = c.sample(t);
        assert!((r.y_dot.to_degrees() - deg_per_s).abs() < 1e-12, "t = {t}");
    }
    let end: Reference<f64> = c.sample(2.0);
    assert!((end.y - std::f64::consts::FRAC_PI_2).abs() < 1e-15 && end.y_dot == 0.0);
    let after: Reference<f64> = c.sample(3.0);
    assert_eq!(
        (after.y, after.y_dot, after.y_ddot),
        (std::f64::consts::FRAC_PI_2, 0.0, 0.0)
    );
    let before: Reference<f64> = c.sample(-1.0);
    assert_eq!(before.y, 0.0);
}

#[test]
fn rest_to_rest_polynomials() {
    for k in 1..=5 {
        let p = RestToRest::new(0.2, 1.4, 1.5, k).unwrap();
        check_derivatives(&p, 1.5, &format!("k = {k}"));
        let (s, e): (Reference<f64>, Reference<f64>) = (p.sample(1e-9), p.sample(1.5 - 1e-9));
        assert!((s.y - 0.2).abs() < 1e-8 && (e.y - 1.4).abs() < 1e-8);
        assert!(s.y_dot.abs() < 1e-6 && e.y_dot.abs() < 1e-6, "k = {k}");
        if k >= 2 {
            assert!(s.y_ddot.abs() < 1e-6 && e.y_ddot.abs() < 1e-6, "k = {k}");
        }
        // Symmetric profile: halfway through, halfway there.
        let mid: Reference<f64> = p.sample(0.75);
        assert!((mid.y - 0.8).abs() < 1e-13, "k = {k}: {}", mid.y);
    }
    // k = 2 is the classical quintic 10τ³ − 15τ⁴ + 6τ⁵.
    let q = RestToRest::new(0.0, 1.0, 1.0, 2).unwrap();
    for i in 0..=10 {
        let tau = i as f64 / 10.0;
        let r: Reference<f64> = q.sample(tau);
        assert!(
            (r.y - (10.0 * tau.powi(3) - 15.0 * tau.powi(4) + 6.0 * tau.powi(5))).abs() < 1e-14
        );
    }
}

#[test]
fn closures_are_trajectories() {
    let sine = |t: f64| Reference {
        y: t.sin(),
        y_dot: t.cos(),
        y_ddot: -t.sin(),
    };
    check_derivatives(&sine, 3.0, "closure");
    assert_eq!(Trajectory::<f64>::duration(&sine), None);
}
