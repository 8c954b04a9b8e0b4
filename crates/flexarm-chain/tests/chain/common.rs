//! Helpers of the chain tests.

use flexarm_chain::{Chain, Link, Payload};

/// One classical RK4 step of ẋ = f(x) with step h.
pub fn rk4_step(f: &dyn Fn(&[f64], &mut [f64]), x: &mut [f64], h: f64) {
    let n = x.len();
    let (mut k1, mut k2, mut k3, mut k4) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut y = vec![0.0; n];
    f(x, &mut k1);
    for i in 0..n {
        y[i] = x[i] + 0.5 * h * k1[i];
    }
    f(&y, &mut k2);
    for i in 0..n {
        y[i] = x[i] + 0.5 * h * k2[i];
    }
    f(&y, &mut k3);
    for i in 0..n {
        y[i] = x[i] + h * k3[i];
    }
    f(&y, &mut k4);
    for i in 0..n {
        x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
}

/// A three-link chain with every kind of body (hub masses and inertias, damping, unequal
/// links and modes, a payload) for tests that must exercise every term.
pub fn three_links(gravity: f64) -> Chain {
    Chain::builder()
        .link(
            Link::new(0.6, 0.3, 2.0)
                .with_modes(2)
                .with_hub_inertia(0.05),
        )
        .link(
            Link::new(0.4, 0.2, 1.2)
                .with_modes(3)
                .with_hub_inertia(0.02)
                .with_hub_mass(0.5),
        )
        .link(
            Link::new(0.3, 0.1, 0.8)
                .with_modes(1)
                .with_hub_inertia(0.01)
                .with_hub_mass(0.3),
        )
        .payload(Payload {
            mass: 0.2,
            inertia: 0.001,
        })
        .gravity(gravity)
        .build()
        .expect("valid chain")
}

/// A deterministic pseudo-random sequence in [−1, 1) (a linear congruential generator; the
/// tests need spread, not statistics).
pub struct Lcg(pub u64);

impl Lcg {
    pub fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
    pub fn vec(&mut self, n: usize, scale: f64) -> Vec<f64> {
        (0..n).map(|_| scale * self.next()).collect()
    }
}
