//! Energy: conserved by the undamped, unforced chain; balanced by the joint power and the
//! modal damping otherwise.

use crate::common::three_links;
use flexarm_chain::{Chain, FlexibleChain, Link};
use nalgebra::DVector;
use ode_solvers::{Dop853, System};

/// The chain under constant joint torques, with the work done by the torques minus the
/// damping's dissipation appended as the last state.
struct Balance<'a> {
    model: &'a FlexibleChain<f64>,
    tau: Vec<f64>,
}

impl System<f64, DVector<f64>> for Balance<'_> {
    fn system(&self, _t: f64, y: &DVector<f64>, dy: &mut DVector<f64>) {
        let ns = self.model.state_dim();
        let (x, dx) = (&y.as_slice()[..ns], &mut dy.as_mut_slice()[..ns]);
        self.model.rhs(x, &self.tau, dx);
        let dof = self.model.dof();
        let n = self.model.links();
        let mut p: f64 = (0..n).map(|i| self.tau[i] * x[dof + i]).sum();
        let c = self.model.chain().links();
        for (i, link) in c.iter().enumerate() {
            let off = self.model.chain().delta_offset(i);
            for (j, k) in self.model.stiffness(i).iter().enumerate() {
                let v = x[dof + off + j];
                p -= link.modal_damping() * k.sqrt() * v * v;
            }
        }
        dy[ns] = p;
    }
}

/// Integrates 10 s from `x0` with Dop853 at rtol = atol = 1e-13 and returns the largest
/// |E(t) − E(0) − W(t)| / max|E| over the accepted steps, W the work term.
fn balance_error(chain: &Chain, x0: &[f64], tau: &[f64]) -> f64 {
    let model = FlexibleChain::<f64>::new(chain).unwrap();
    let mut y0: Vec<f64> = x0.to_vec();
    y0.push(0.0);
    let sys = Balance {
        model: &model,
        tau: tau.to_vec(),
    };
    // dx = 0: the solution at every accepted step (ode_solvers' dense output at the
    // interval's end is not reliable).
    let mut s = Dop853::new(sys, 0.0, 10.0, 0.0, DVector::from_vec(y0), 1e-13, 1e-13);
    s.integrate().expect("integration");
    let e0 = model.energy(x0).unwrap();
    let ns = model.state_dim();
    let mut worst = 0.0f64;
    let mut scale = e0.abs();
    for y in s.y_out() {
        let e = model.energy(&y.as_slice()[..ns]).unwrap();
        scale = scale.max(e.abs());
        worst = worst.max((e - e0 - y[ns]).abs());
    }
    worst / scale
}

/// A state with every coordinate moving: joints turning, every mode deflected.
fn moving_state(model_dof: usize, n: usize) -> Vec<f64> {
    let mut x = vec![0.0; 2 * model_dof];
    for i in 0..n {
        x[i] = 0.3 * (i as f64 + 1.0);
        x[model_dof + i] = 1.0 - 0.4 * i as f64;
    }
    for j in n..model_dof {
        x[j] = 2e-3 / (j - n + 1) as f64;
        x[model_dof + j] = -0.05 / (j - n + 1) as f64;
    }
    x
}

/// ½q̇ᵀBq̇ + ½δᵀKδ + U of the undamped, unforced `chain` from a state with every coordinate
/// moving stays constant to 1e-9 relative over 10 s (a tight solver). One test per chain, so
/// that the test harness runs them in parallel.
fn conserves_energy(chain: Chain) {
    let dof = chain.dof();
    let x0 = moving_state(dof, chain.len());
    let err = balance_error(&chain, &x0, &vec![0.0; chain.len()]);
    assert!(err < 1e-9, "{} links: energy drift {err:e}", chain.len());
}

#[test]
fn the_undamped_unforced_benchmark_chain_conserves_energy_to_1e_9_over_10_s() {
    conserves_energy(Chain::two_link_benchmark().unwrap());
}

#[test]
fn the_undamped_unforced_benchmark_chain_in_gravity_conserves_energy_to_1e_9_over_10_s() {
    conserves_energy(
        Chain::two_link_benchmark()
            .unwrap()
            .with_gravity(9.81)
            .unwrap(),
    );
}

#[test]
fn the_undamped_unforced_three_link_chain_conserves_energy_to_1e_9_over_10_s() {
    conserves_energy(three_links(9.81));
}

/// N = 12, above the sizes the right-hand side runs on stack arrays: its heap path.
#[test]
fn the_undamped_unforced_twelve_coordinate_chain_conserves_energy_to_1e_9_over_10_s() {
    conserves_energy(three_links(9.81).with_modes(3).unwrap());
}

#[test]
fn with_torques_and_damping_the_energy_changes_by_the_work_done() {
    let benchmark = Chain::two_link_benchmark().unwrap();
    let damped = |l: &Link| l.with_modal_damping(0.3);
    let chain = benchmark
        .with_link(0, damped(&benchmark.links()[0]))
        .unwrap()
        .with_link(1, damped(&benchmark.links()[1]))
        .unwrap()
        .with_gravity(9.81)
        .unwrap();
    let x0 = moving_state(chain.dof(), 2);
    let err = balance_error(&chain, &x0, &[0.4, -0.1]);
    assert!(err < 1e-9, "power balance error {err:e}");
}

/// The right-hand side runs on stack arrays of constant size, with the sizes as constants,
/// for chains of up to three links of M modes each and N ≤ 10, and on the model's heap
/// workspace otherwise; `accelerations` always on a fresh heap workspace. Both must give the
/// same q̈ (to rounding) at states with every coordinate moving: one, two and three links
/// with 0 to 4 modes each (N from 1 to 15) and chains whose links have different numbers of
/// modes.
#[test]
fn the_right_hand_side_is_the_same_on_stack_arrays_and_on_the_heap_workspace() {
    let mut sizes = Vec::new();
    let benchmark = Chain::two_link_benchmark().unwrap();
    let one_link = Chain::builder().link(benchmark.links()[0]).build().unwrap();
    let mixed = |c: &Chain, modes: &[usize]| {
        let mut c = c.clone();
        for (i, &m) in modes.iter().enumerate() {
            c = c.with_link(i, c.links()[i].with_modes(m)).unwrap();
        }
        c
    };
    let uneven = [
        mixed(&benchmark, &[2, 1]),
        mixed(&benchmark, &[0, 3]),
        mixed(&three_links(9.81), &[1, 2, 1]),
    ];
    let uniform = [
        (one_link, 0..=4),
        (benchmark.clone(), 0..=4),
        (three_links(9.81), 0..=4),
    ];
    let chains = uniform
        .into_iter()
        .flat_map(|(base, modes)| modes.map(move |m| base.with_modes(m).unwrap()))
        .chain(uneven);
    {
        for chain in chains {
            let model = FlexibleChain::<f64>::new(&chain).unwrap();
            let (dof, n) = (chain.dof(), chain.len());
            let x = moving_state(dof, n);
            let tau: Vec<f64> = (0..n).map(|i| 0.3 - 0.2 * i as f64).collect();
            let mut dx = vec![0.0; 2 * dof];
            model.rhs(&x, &tau, &mut dx);
            let qdd = model.accelerations(&x[..dof], &x[dof..], &tau).unwrap();
            let scale = qdd.amax();
            for (i, (a, b)) in dx[dof..].iter().zip(qdd.iter()).enumerate() {
                assert!(
                    (a - b).abs() <= 1e-12 * scale,
                    "N = {dof}, q̈[{i}]: {a} from rhs, {b} from accelerations"
                );
            }
            assert_eq!(&dx[..dof], &x[dof..], "N = {dof}: q̇");
            sizes.push(dof);
        }
    }
    sizes.sort_unstable();
    assert!(
        sizes.contains(&1) || sizes.iter().any(|&n| n <= 10),
        "{sizes:?}"
    );
    assert!(sizes.iter().any(|&n| n > 10), "a heap-path size: {sizes:?}");
}
