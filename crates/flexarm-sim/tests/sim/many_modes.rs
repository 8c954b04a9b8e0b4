//! Many modes: the paper's PD loop on the benchmark arm stays stable with m = 2 … 64 assumed
//! modes under every solver, and the solvers agree.
//!
//! Regression test for the adaptive solvers blowing up from m = 10 on (see END_STATE in
//! src/stepper.rs): the end state of a sample period was taken from ode_solvers' Dense output,
//! which extrapolates the end point from the dense polynomial of an early step once a period
//! takes several steps, an unstable map on the fast modes. With m = 10 Dopri5 and Dop853 both
//! stopped as diverged at t ≈ 19 ms; 0.3 s covers that with a wide margin.

use flexarm_control::{Cycloidal, Gains, Pd};
use flexarm_dynamics::modes::ModalQuantities;
use flexarm_dynamics::{Arm, FlexibleArm};
use flexarm_sim::{Settings, Simulation, Solver};
use std::time::Instant;

const MODES: [usize; 9] = [2, 4, 8, 9, 10, 12, 16, 32, 64];
const DURATION: f64 = 0.3;
/// The default tolerances of [`Solver::default`], for both adaptive solvers.
const RTOL: f64 = 1e-9;
const ATOL: f64 = 1e-12;
/// Largest relative difference allowed between the max joint error of Dop853 or RK4 and that
/// of Dopri5. Measured (0.3 s, m = 2 … 64): Dop853 within 1.4e-12, RK4 with h·ω_max ≤ 2 within
/// 3.8e-10 (m = 2, one 1 ms step per period).
const AGREE: f64 = 1e-8;
/// Largest difference allowed between the final states of Dop853 or RK4 and of Dopri5 (the
/// fast modes included), relative to the largest |component| of Dopri5's final state.
/// Measured: Dop853 within 3.2e-8, RK4 within 1.1e-7 (m = 4, one 1 ms step per period).
const AGREE_STATE: f64 = 1e-6;

/// RK4 substeps for stability on the highest mode: h·ω_max ≤ 2, inside RK4's interval
/// |hω| < 2√2 on the imaginary axis.
fn rk4_substeps(arm: &Arm, sample_time: f64) -> usize {
    let q = ModalQuantities::for_beam(arm.beam(), arm.basis(), arm.modes()).unwrap();
    let w_max = q.angular_frequency.iter().cloned().fold(0.0, f64::max);
    ((sample_time * w_max / 2.0).ceil() as usize).max(1)
}

/// Max joint error (deg) of the PD run with m modes under `solver`, its wall time (s) and its
/// final state.
fn pd_run(m: usize, solver: Solver) -> (f64, f64, Vec<f64>) {
    let arm = Arm::de_luca_siciliano_1989().unwrap().with_modes(m);
    let model = FlexibleArm::<f64>::new(&arm).unwrap();
    let mut law = Pd::new(&model, Gains::de_luca_siciliano_1989());
    let reference = Cycloidal::de_luca_siciliano_1989();
    let start = Instant::now();
    let sim = Simulation::builder(&model, &mut law, &reference)
        .settings(Settings {
            duration: DURATION,
            solver,
            ..Settings::default()
        })
        .run()
        .unwrap_or_else(|e| panic!("m = {m}, {solver:?}: {e}"));
    let wall = start.elapsed().as_secs_f64();
    let periods = (DURATION / Settings::default().sample_time).round() as usize;
    assert_eq!(sim.stats.samples, periods + 1, "m = {m}, {solver:?}");
    assert!(sim.termination.is_completed(), "m = {m}, {solver:?}");
    let last = sim.record.state_at(sim.record.len() - 1).unwrap();
    assert!(last.iter().all(|v| v.is_finite()), "m = {m}, {solver:?}");
    (sim.metrics().max_joint_error_deg, wall, last.to_vec())
}

#[test]
fn pd_loop_is_stable_and_solvers_agree_for_2_to_64_modes() {
    let sample_time = Settings::default().sample_time;
    let mut first: Option<f64> = None;
    for m in MODES {
        let arm = Arm::de_luca_siciliano_1989().unwrap().with_modes(m);
        let substeps = rk4_substeps(&arm, sample_time);
        let solvers = [
            Solver::Dopri5 {
                rtol: RTOL,
                atol: ATOL,
            },
            Solver::Dop853 {
                rtol: RTOL,
                atol: ATOL,
            },
            Solver::Rk4 { substeps },
            Solver::DEFAULT_EXPONENTIAL,
        ];
        let runs: Vec<(f64, f64, Vec<f64>)> = solvers.iter().map(|&s| pd_run(m, s)).collect();
        let e0 = runs[0].0;
        let rel = |e: f64| (e - e0).abs() / e0;
        let x0 = &runs[0].2;
        let scale = x0.iter().fold(0.0, |a: f64, v| a.max(v.abs()));
        let state_rel = |x: &[f64]| {
            x.iter()
                .zip(x0)
                .fold(0.0, |a: f64, (u, v)| a.max((u - v).abs()))
                / scale
        };
        eprintln!(
            "m = {m:2}: max joint error {e0:.12} deg (Dopri5, {:.3} s); Dop853 rel. diff {:.1e}, \
             state {:.1e} ({:.3} s); RK4 x{substeps} rel. diff {:.1e}, state {:.1e} ({:.3} s); \
             exponential rel. diff {:.1e}, state {:.1e} ({:.3} s)",
            runs[0].1,
            rel(runs[1].0),
            state_rel(&runs[1].2),
            runs[1].1,
            rel(runs[2].0),
            state_rel(&runs[2].2),
            runs[2].1,
            rel(runs[3].0),
            state_rel(&runs[3].2),
            runs[3].1
        );
        assert!(e0.is_finite() && e0 > 0.0, "m = {m}: {e0}");
        for (solver, (e, _, x)) in solvers.iter().zip(&runs) {
            assert!(
                rel(*e) <= AGREE,
                "m = {m}: {solver:?} max joint error {e} vs Dopri5 {e0} (rel. {:e})",
                rel(*e)
            );
            assert!(
                state_rel(x) <= AGREE_STATE,
                "m = {m}: {solver:?} final state differs from Dopri5's by {:e} (rel.)",
                state_rel(x)
            );
        }
        // The joint error hardly depends on the number of modes (the loop is dominated by
        // the first ones): a blow-up, even a bounded one, would show here.
        let e2 = *first.get_or_insert(e0);
        assert!(
            (e0 - e2).abs() <= 1e-5 * e2,
            "m = {m}: max joint error {e0} deg vs {e2} deg at m = 2"
        );
    }
}
