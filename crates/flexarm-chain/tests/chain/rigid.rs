//! The rigid limit: a chain without modes is the closed-form rigid two-link manipulator, and a
//! stiff flexible chain approaches it.

use crate::common::{Lcg, rk4_step};
use flexarm_chain::{Chain, FlexibleChain, Link, Payload, natural_frequencies};

/// The textbook two-link arm with uniform links (mass m_i, centre at l_i/2, inertia m_i l_i²/12
/// about it), rotor inertias Jh₁ (turning with θ₁) and Jh₂ (turning with θ₁ + θ₂), the second
/// hub's mass at the elbow and a payload (m_p, J_p) at the tip, in a vertical plane with
/// gravity g along −y: B(θ₂), the Coriolis/centrifugal vector and the gravity torques.
struct Rigid {
    l1: f64,
    m1: f64,
    l2: f64,
    m2: f64,
    jh1: f64,
    jh2: f64,
    mh2: f64,
    mp: f64,
    jp: f64,
    g: f64,
}

impl Rigid {
    fn terms(&self, q: [f64; 2], qd: [f64; 2]) -> ([[f64; 2]; 2], [f64; 2]) {
        let Rigid {
            l1,
            m1,
            l2,
            m2,
            jh1,
            jh2,
            mh2,
            mp,
            jp,
            g,
        } = *self;
        // Link 2's and the payload's inertia about the elbow, and their first moment there.
        let i2 = m2 * l2 * l2 / 3.0 + mp * l2 * l2 + jp + jh2;
        let s2 = m2 * l2 / 2.0 + mp * l2;
        let beyond = mh2 + m2 + mp;
        let c2 = q[1].cos();
        let b11 = jh1 + m1 * l1 * l1 / 3.0 + beyond * l1 * l1 + i2 + 2.0 * s2 * l1 * c2;
        let b12 = i2 + s2 * l1 * c2;
        let b22 = i2;
        let hh = s2 * l1 * q[1].sin();
        let coriolis = [
            -hh * (2.0 * qd[0] * qd[1] + qd[1] * qd[1]),
            hh * qd[0] * qd[0],
        ];
        let (a1, a12) = (q[0].cos(), (q[0] + q[1]).cos());
        let grav = [
            g * ((m1 * l1 / 2.0 + beyond * l1) * a1 + s2 * a12),
            g * s2 * a12,
        ];
        (
            [[b11, b12], [b12, b22]],
            [coriolis[0] + grav[0], coriolis[1] + grav[1]],
        )
    }
}

fn chain(ei: f64, modes: usize, g: f64) -> (Chain, Rigid) {
    let l1 = Link::new(0.5, 0.2, ei)
        .with_modes(modes)
        .with_hub_inertia(0.1);
    let l2 = Link::new(0.4, 0.3, ei)
        .with_modes(modes)
        .with_hub_inertia(0.05)
        .with_hub_mass(1.0);
    let c = Chain::builder()
        .link(l1)
        .link(l2)
        .payload(Payload {
            mass: 0.1,
            inertia: 0.0005,
        })
        .gravity(g)
        .build()
        .unwrap();
    let r = Rigid {
        l1: 0.5,
        m1: 0.1,
        l2: 0.4,
        m2: 0.12,
        jh1: 0.1,
        jh2: 0.05,
        mh2: 1.0,
        mp: 0.1,
        jp: 0.0005,
        g,
    };
    (c, r)
}

#[test]
fn a_chain_without_modes_is_the_closed_form_rigid_two_link_arm() {
    let (c, rigid) = chain(1.0, 0, 9.81);
    let model = FlexibleChain::<f64>::new(&c).unwrap();
    let mut rng = Lcg(3);
    for _ in 0..50 {
        let q = rng.vec(2, 3.0);
        let qd = rng.vec(2, 4.0);
        let t = model.terms(&q, &qd).unwrap();
        let (b, h) = rigid.terms([q[0], q[1]], [qd[0], qd[1]]);
        for i in 0..2 {
            for j in 0..2 {
                assert!(
                    (t.inertia[(i, j)] - b[i][j]).abs() < 1e-14 * b[0][0],
                    "B[{i}][{j}]"
                );
            }
            assert!(
                (t.bias[i] - h[i]).abs() < 1e-12 * (1.0 + h[i].abs()),
                "h[{i}]: {} vs {}",
                t.bias[i],
                h[i]
            );
        }
    }
}

/// θ(t) of a 1 s torque-driven motion of the chain with flexural rigidity `ei` (two modes per
/// link), against the rigid arm's under the same torques; the largest joint-angle difference.
fn joint_difference(ei: f64) -> f64 {
    let (c, rigid) = chain(ei, 2, 9.81);
    let model = FlexibleChain::<f64>::new(&c).unwrap();
    let tau = |t: f64| [2.0 * (3.0 * t).sin(), 0.5 * (2.0 * t).cos()];
    let dof = model.dof();
    let mut x = vec![0.0; 2 * dof + 1];
    let mut xr = [0.0; 5];
    let f = |x: &[f64], dx: &mut [f64]| {
        let t = x[2 * dof];
        model.rhs(&x[..2 * dof], &tau(t), &mut dx[..2 * dof]);
        dx[2 * dof] = 1.0;
    };
    let fr = |x: &[f64], dx: &mut [f64]| {
        let (b, h) = rigid.terms([x[0], x[1]], [x[2], x[3]]);
        let u = tau(x[4]);
        let (r0, r1) = (u[0] - h[0], u[1] - h[1]);
        let det = b[0][0] * b[1][1] - b[0][1] * b[1][0];
        dx[0] = x[2];
        dx[1] = x[3];
        dx[2] = (b[1][1] * r0 - b[0][1] * r1) / det;
        dx[3] = (b[0][0] * r1 - b[1][0] * r0) / det;
        dx[4] = 1.0;
    };
    // The step resolves the fastest mode (ω h = 0.3).
    let fastest = natural_frequencies(&c, &[0.0, 0.0]).unwrap().free_hz[3];
    let h = 0.3 / (2.0 * std::f64::consts::PI * fastest);
    let steps = (1.0 / h).ceil() as usize;
    let h = 1.0 / steps as f64;
    let mut worst = 0.0f64;
    for _ in 0..steps {
        rk4_step(&f, &mut x, h);
        rk4_step(&fr, &mut xr, h);
        worst = worst.max((x[0] - xr[0]).abs()).max((x[1] - xr[1]).abs());
    }
    worst
}

#[test]
fn a_stiff_chain_approaches_the_rigid_arm_as_one_over_the_rigidity() {
    // The static deflection under the joint and gravity loads scales as 1/EI, and with it the
    // joint motion's departure from the rigid arm's.
    let (e2, e4) = (joint_difference(1e2), joint_difference(1e4));
    assert!(
        e2 > 1e-6,
        "the flexible arm departs from the rigid one: {e2:e}"
    );
    let ratio = e2 / e4;
    assert!(
        (30.0..300.0).contains(&ratio),
        "difference {e2:e} at EI = 1e2, {e4:e} at 1e4 (ratio {ratio})"
    );
}
