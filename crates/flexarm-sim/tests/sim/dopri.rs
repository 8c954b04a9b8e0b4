//! The simulator's own Dormand–Prince 5(4) stepper (kept across the sample periods): accuracy
//! against a tight Dop853 reference on the paper's closed loop, fifth-order convergence and
//! tolerance-proportional accuracy on a held-torque linear oscillator, other scalar types.

use flexarm_control::{Controller, Reference};
use flexarm_dynamics::{Plant, Scalar, cast};
use flexarm_sim::{Settings, Simulation, Solver};

/// The paper's 4 s closed-loop run.
fn paper_run(solver: Solver) -> Simulation {
    crate::common::closed_loop_run(solver, 4.0)
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn dopri5_reproduces_a_tight_dop853_reference_on_the_paper_closed_loop() {
    let reference = paper_run(Solver::Dop853 {
        rtol: 1e-13,
        atol: 1e-15,
    });
    let sim = paper_run(Solver::Dopri5 {
        rtol: 1e-9,
        atol: 1e-12,
    });
    let (r, s) = (&reference.record, &sim.record);
    assert_eq!(s.len(), 4001);
    let theta = max_diff(&r.theta, &s.theta).to_degrees();
    let tip = max_diff(&r.tip_x, &s.tip_x);
    let u = max_diff(&r.torque, &s.torque);
    eprintln!(
        "Dopri5 rtol 1e-9 vs Dop853 1e-13: theta {theta:.2e} deg, tip_x {tip:.2e} ft, u {u:.2e} ft lb; {:?}",
        sim.stats
    );
    // The per-sample ode_solvers Dopri5 reached 1.8e-13 deg, 3.8e-12 ft, 2.1e-10 ft lb: stay
    // within a factor 2 of those.
    assert!(theta < 3.6e-13, "theta {theta:e} deg");
    assert!(tip < 7.6e-12, "tip_x {tip:e} ft");
    assert!(u < 4.2e-10, "torque {u:e} ft lb");
    // The step size is carried over: `hinit` (2 evaluations, its f(0, x0) reused as k1) only
    // at the first period, then per period k1 restarted (u changed) and 6 evaluations per
    // step attempt — the old per-period solver paid 3 + 6 per attempt every period.
    let attempts = sim.stats.solver_steps + sim.stats.rejected_steps;
    assert_eq!(
        sim.stats.rhs_evaluations,
        2 + 3999 + 6 * attempts,
        "{:?}",
        sim.stats
    );
}

/// q̈ = −ω² q + u: a linear oscillator driven by the held torque.
struct Oscillator {
    omega: f64,
}

impl<T: Scalar> Plant<T> for Oscillator {
    fn state_dim(&self) -> usize {
        2
    }
    fn rhs(&self, _t: T, x: &[T], u: T, dx: &mut [T]) {
        dx[0] = x[1];
        dx[1] = -cast::<T>(self.omega * self.omega) * x[0] + u;
    }
}

/// A torque that changes at every sample: u_k = sin(t_k) (so k1 must be restarted).
struct SineTorque;

impl<T: Scalar> Controller<T> for SineTorque {
    fn torque(&mut self, t: T, _x: &[T], _reference: &Reference<T>) -> T {
        t.sin()
    }
}

/// The exact state at the samples of the oscillator from q = 1, q̇ = 0 under u_k = sin(t_k),
/// held over each period of length ts: [q, q̇] at k = 0 … n.
fn exact(omega: f64, ts: f64, n: usize) -> Vec<[f64; 2]> {
    let (c, s) = ((omega * ts).cos(), (omega * ts).sin());
    let mut x = [1.0, 0.0];
    let mut out = vec![x];
    for k in 0..n {
        let u = (k as f64 * ts).sin();
        let qe = u / (omega * omega);
        let (q, v) = (x[0] - qe, x[1]);
        x = [qe + q * c + v / omega * s, -q * omega * s + v * c];
        out.push(x);
    }
    out
}

fn oscillator_run(omega: f64, ts: f64, duration: f64, rtol: f64, atol: f64) -> (f64, Simulation) {
    let plant = Oscillator { omega };
    let mut law = SineTorque;
    let reference = |_t: f64| Reference {
        y: 0.0,
        y_dot: 0.0,
        y_ddot: 0.0,
    };
    let sim = Simulation::builder(&plant, &mut law, &reference)
        .initial_state(&[1.0, 0.0])
        .settings(Settings {
            duration,
            sample_time: ts,
            solver: Solver::Dopri5 { rtol, atol },
            ..Settings::default()
        })
        .run()
        .unwrap();
    let exact = exact(omega, ts, sim.record.len() - 1);
    let mut worst: f64 = 0.0;
    for (k, e) in exact.iter().enumerate() {
        let x = sim.record.state_at(k).unwrap();
        worst = worst
            .max((x[0] - e[0]).abs())
            .max((x[1] - e[1]).abs() / omega);
    }
    (worst, sim)
}

#[test]
fn one_step_per_period_converges_at_fifth_order() {
    // Tolerances so loose that every step is accepted and the step is the period after the
    // start-up: a fixed-step Dormand–Prince method of step T_s, global error O(T_s⁵).
    let errors: Vec<f64> = [4e-3, 2e-3, 1e-3]
        .iter()
        .map(|&ts| {
            let (err, sim) = oscillator_run(50.0, ts, 2.0, 1.0, 1e3);
            let periods = (2.0 / ts).round() as u64;
            assert_eq!(sim.stats.rejected_steps, 0, "{:?}", sim.stats);
            assert!(
                sim.stats.solver_steps <= periods + 3,
                "{periods} periods: {:?}",
                sim.stats
            );
            err
        })
        .collect();
    let ratios = [errors[0] / errors[1], errors[1] / errors[2]];
    eprintln!("errors {errors:?}, ratios {ratios:?}");
    for r in ratios {
        assert!((26.0..40.0).contains(&r), "ratio {r} (errors {errors:?})");
    }
}

#[test]
fn the_error_follows_the_tolerance_on_the_oscillator() {
    let mut last = f64::INFINITY;
    for rtol in [1e-6, 1e-8, 1e-10] {
        let (err, sim) = oscillator_run(200.0, 1e-3, 2.0, rtol, rtol * 1e-3);
        eprintln!("rtol {rtol:e}: max error {err:.3e}, {:?}", sim.stats);
        // Error per unit step control: the global error is about proportional to the
        // tolerance (here within 100 × rtol over 2 s, 64 periods of the oscillation).
        assert!(err < 100.0 * rtol, "rtol {rtol:e}: error {err:e}");
        assert!(err < last);
        last = err;
    }
}

#[test]
fn dopri5_runs_in_f32_and_with_dual_numbers() {
    // f32: at a tolerance the scalar can meet, it follows the f64 run.
    let plant = Oscillator { omega: 50.0 };
    let reference = |_t: f32| Reference {
        y: 0.0f32,
        y_dot: 0.0,
        y_ddot: 0.0,
    };
    let settings = Settings {
        duration: 1.0,
        solver: Solver::Dopri5 {
            rtol: 1e-5,
            atol: 1e-7,
        },
        ..Settings::default()
    };
    let s32 = Simulation::<f32>::builder(&plant, &mut SineTorque, &reference)
        .initial_state(&[1.0, 0.0])
        .settings(settings)
        .run()
        .unwrap();
    let exact = exact(50.0, 1e-3, s32.record.len() - 1);
    let worst = exact
        .iter()
        .enumerate()
        .map(|(k, e)| (f64::from(s32.record.state_at(k).unwrap()[0]) - e[0]).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-4, "f32: {worst:e}");
    // Dual numbers: d q(t) / d q(0) of q̈ = −ω² q + u is cos ωt.
    use num_dual::Dual64;
    let reference = |_t: Dual64| Reference {
        y: Dual64::from(0.0),
        y_dot: Dual64::from(0.0),
        y_ddot: Dual64::from(0.0),
    };
    let sd = Simulation::<Dual64>::builder(&plant, &mut SineTorque, &reference)
        .initial_state(&[Dual64::new(1.0, 1.0), Dual64::from(0.0)])
        .settings(Settings {
            solver: Solver::Dopri5 {
                rtol: 1e-10,
                atol: 1e-12,
            },
            ..settings
        })
        .run()
        .unwrap();
    let worst = (0..sd.record.len())
        .map(|k| {
            let t = k as f64 * 1e-3;
            (sd.record.state_at(k).unwrap()[0].eps - (50.0 * t).cos()).abs()
        })
        .fold(0.0, f64::max);
    assert!(worst < 1e-8, "dual: {worst:e}");
}
