//! The Cartesian tip line of two links: its joint references put the rigid chain's tip on the
//! line, their rates and accelerations are the exact time derivatives of the angles (dual
//! numbers through the inverse kinematics), and lines outside the workspace are refused.

use flexarm_control::{Cycloidal, Elbow, JointReference, JointTrajectory, TipLine, Trajectory};
use num_dual::Dual64;

const L: [f64; 2] = [0.5, 0.4];

fn tip(th: &[f64]) -> [f64; 2] {
    let (a, b) = (th[0], th[0] + th[1]);
    [
        L[0] * a.cos() + L[1] * b.cos(),
        L[0] * a.sin() + L[1] * b.sin(),
    ]
}

#[test]
fn the_references_put_the_rigid_tip_on_the_line_continuously() {
    // The second line crosses the negative x-axis, where atan2 jumps: θ₁ must not.
    for (start, end, elbow) in [
        ([0.6, 0.2], [0.2, 0.7], Elbow::Left),
        ([-0.5, 0.3], [-0.4, -0.35], Elbow::Right),
    ] {
        let line = TipLine::new(L, start, end, 2.0, elbow).unwrap();
        let profile = Cycloidal::new(0.0, 1.0, 2.0).unwrap();
        let mut r = JointReference::<f64>::zeros(2);
        let mut previous: Option<[f64; 2]> = None;
        for k in 0..=400 {
            let t = k as f64 * 0.005;
            line.sample_joints(t, &mut r);
            let s = profile.sample(t).y;
            let want = [
                start[0] + s * (end[0] - start[0]),
                start[1] + s * (end[1] - start[1]),
            ];
            let got = tip(&r.theta);
            assert!(
                (got[0] - want[0]).hypot(got[1] - want[1]) < 1e-12,
                "t = {t}: {got:?} vs {want:?}"
            );
            assert_eq!(r.theta[1] > 0.0, elbow == Elbow::Left);
            if let Some(p) = previous {
                assert!(
                    (r.theta[0] - p[0]).abs() < 0.05 && (r.theta[1] - p[1]).abs() < 0.05,
                    "jump at t = {t}"
                );
            }
            previous = Some([r.theta[0], r.theta[1]]);
        }
    }
}

#[test]
fn rates_and_accelerations_are_the_derivatives_of_the_angles() {
    let line = TipLine::new(L, [0.6, 0.2], [-0.3, 0.6], 2.0, Elbow::Left).unwrap();
    let mut r = JointReference::<Dual64>::zeros(2);
    let mut rr = JointReference::<f64>::zeros(2);
    for t in [0.2, 0.7, 1.0, 1.55, 1.9] {
        // t + ε: the ε part of θ is dθ/dt, that of θ̇ is dθ̇/dt.
        line.sample_joints(Dual64::new(t, 1.0), &mut r);
        line.sample_joints(t, &mut rr);
        for i in 0..2 {
            assert!((r.theta[i].eps - rr.theta_dot[i]).abs() < 1e-12, "θ̇ at {t}");
            assert!(
                (r.theta_dot[i].eps - rr.theta_ddot[i]).abs() < 1e-11,
                "θ̈ at {t}"
            );
        }
    }
}

#[test]
fn lines_outside_the_workspace_are_refused() {
    // The distance the message names is the one that breaks the bound: the far end's |p| =
    // 0.95, the foot of the perpendicular from the base at |p| = 0.05.
    for (start, end, said) in [
        (
            [0.6, 0.2],
            [0.95, 0.0],
            "`farthest distance of the line from the base` = 0.95",
        ), // beyond l₁ + l₂ = 0.9
        (
            [0.5, 0.05],
            [-0.5, 0.05],
            "`nearest distance of the line from the base` = 0.05",
        ), // through |p| < |l₁ − l₂| = 0.1 near the base
    ] {
        let e = TipLine::new(L, start, end, 2.0, Elbow::Left).unwrap_err();
        assert!(e.to_string().contains(said), "{e}");
    }
    assert!(TipLine::new([0.5, -1.0], [0.6, 0.2], [0.2, 0.7], 2.0, Elbow::Left).is_err());
    assert!(TipLine::new(L, [0.6, 0.2], [0.2, 0.7], 0.0, Elbow::Left).is_err());
}
