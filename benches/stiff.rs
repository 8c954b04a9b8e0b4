//! The stiff-solver comparison: diffsol's BDF (variable-order NDF) and SDIRK
//! (ESDIRK34, TR-BDF2) methods against the project's own solvers on the same sampled-data runs,
//! and the numerical damping each adds to an undamped high mode. Results in BENCHMARKS.md
//! ("Stiff solver comparison (feature `stiff-comparison`)").
//!
//! Run with
//! `cargo bench --bench stiff --features stiff-comparison -- --warm-up-time 1 --measurement-time 3`:
//! first the tables (best-of-N wall times, work counters and errors against a Dop853
//! rtol 1e-12 run of the project's simulator), then criterion timings of the m = 2 runs.
//! `STIFF_MODES` (default `2,50,200`) chooses the plants of the closed-loop table and
//! `STIFF_PARTS` (default `loop,oscillator,criterion`) the parts that run.
//!
//! Every solver runs through the project's simulator, `Simulation::builder`: the project's own
//! with `run`, diffsol's with `run_with` and an adapter of the simulator's `Integrator` trait
//! ([`Stiff`]), so that the sampled-data loop (sensor, controller, zero-order hold, record) is
//! the simulator's for all of them. The diffsol solver is kept across the hold intervals; at
//! every sample instant (`Integrator::restart`) the held torque is set and the state's
//! derivative recomputed from it through `state_mut`, which makes BDF restart at order 1; then
//! (`Integrator::advance`) it is stepped to the stop time t_k + T_s. The Jacobian is the dense
//! one diffsol assembles column by column from a Jacobian-vector product, here a forward
//! difference of the plant's `rhs` (one extra evaluation per column, f(x) itself cached).

// criterion's macros are not used, but the bench has no docs of its own for its items.
#![allow(missing_docs)]

use std::cell::{Cell, RefCell};
use std::marker::PhantomData;
use std::time::Instant;

use criterion::Criterion;
use diffsol::{
    DiffsolError, NalgebraLU, NalgebraMat, NalgebraVec, OdeBuilder, OdeEquations, OdeSolverMethod,
    OdeSolverStopReason, Op, Vector, VectorCommon,
};
use flexarm::control::{Cycloidal, Gains, InversionOptions, JointInversion, Reference};
use flexarm::dynamics::{Arm, FlexibleArm, Plant};
use flexarm::modes::ModeShapes;
use flexarm::sim::{Held, Integrator, Segment, Settings, SimError, Simulation, Solver, Stats};

/// Sample period (s) and run length (s): the paper's.
const TS: f64 = 1e-3;
const DURATION: f64 = 4.0;
/// Budget of plant evaluations for the project's simulator (its default is scaled for safety;
/// the explicit reference at m = 200 needs more).
const BUDGET: u64 = 100_000_000_000;

// ---------------------------------------------------------------------------------------------
// The models.

/// The paper's closed loop on a plant of `plant_modes` modes under the 2-mode controller.
struct Case {
    model: FlexibleArm<f64>,
    plant: FlexibleArm<f64>,
    trajectory: Cycloidal,
}

impl Case {
    /// The benchmark arm (the controller's 2 clamped-mass modes); the plant is the same arm in
    /// the same basis extended to `plant_modes` modes, as `[plant] modes` of a scenario builds it.
    fn new(plant_modes: usize) -> Self {
        let arm = Arm::de_luca_siciliano_1989().unwrap();
        let model = FlexibleArm::<f64>::new(&arm).unwrap();
        let plant = if plant_modes == model.modes() {
            model.clone()
        } else {
            let shapes = ModeShapes::for_beam(arm.beam(), arm.basis(), plant_modes).unwrap();
            FlexibleArm::<f64>::with_shapes(&arm.with_modes(plant_modes), shapes).unwrap()
        };
        Self {
            model,
            plant,
            trajectory: Cycloidal::de_luca_siciliano_1989(),
        }
    }

    fn law(&self) -> JointInversion<f64> {
        JointInversion::closed_loop(
            &self.model,
            Gains::de_luca_siciliano_1989(),
            InversionOptions::default(),
        )
        .unwrap()
    }
}

/// ω_i ≈ √(k_i / b22_ii) of an arm model (the clamped-mass basis is nearly B₂₂-diagonal).
fn modal_frequencies(model: &FlexibleArm<f64>) -> Vec<f64> {
    let k = model.stiffness();
    let b22 = model.b22();
    (0..model.modes())
        .map(|i| (k[i] / b22[(i, i)]).sqrt())
        .collect()
}

/// y'' = −ω² y as a plant (state (y, ẏ), no input).
struct Oscillator {
    omega: f64,
}

impl Plant<f64> for Oscillator {
    fn state_dim(&self) -> usize {
        2
    }
    fn rhs(&self, _t: f64, x: &[f64], _u: f64, dx: &mut [f64]) {
        dx[0] = x[1];
        dx[1] = -self.omega * self.omega * x[0];
    }
}

impl Oscillator {
    fn energy(&self, x: &[f64]) -> f64 {
        0.5 * (x[1] * x[1] + self.omega * self.omega * x[0] * x[0])
    }
}

// ---------------------------------------------------------------------------------------------
// diffsol in the sampled-data loop.

/// A stiff method of diffsol.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Method {
    Bdf,
    /// BDF kept going across the samples as if the held torque were continuous: its history
    /// is not reset at the torque's jumps (not a correct restart, for comparison only).
    BdfNoRestart,
    Esdirk34,
    TrBdf2,
}

impl Method {
    fn name(self) -> &'static str {
        match self {
            Method::Bdf => "diffsol BDF",
            Method::BdfNoRestart => "diffsol BDF, no restart",
            Method::Esdirk34 => "diffsol ESDIRK34",
            Method::TrBdf2 => "diffsol TR-BDF2",
        }
    }
}

/// A solver of the comparison: one of the project's or one of diffsol's, with its tolerance.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Contender {
    Project(Solver),
    Stiff(Method, f64),
}

impl Contender {
    fn label(&self) -> String {
        match *self {
            Contender::Project(Solver::Dopri5 { rtol, .. }) => format!("Dopri5 rtol {rtol:e}"),
            Contender::Project(Solver::Dop853 { rtol, .. }) => format!("Dop853 rtol {rtol:e}"),
            Contender::Project(Solver::Rk4 { substeps }) => format!("RK4 {substeps} substep"),
            Contender::Project(s) => s.name().to_string(),
            Contender::Stiff(m, rtol) => format!("{} rtol {rtol:e}", m.name()),
        }
    }
}

/// The absolute tolerance paired with a relative one (the project's defaults pair 1e-9 with
/// 1e-12).
fn atol_for(rtol: f64) -> f64 {
    rtol * 1e-3
}

/// A forward-difference Jacobian-vector product J(x)·v ≈ (f(x + εv) − f(x))/ε, with f(x)
/// cached for the columns of one Jacobian (the key is x, t and the held input).
struct ForwardDifference {
    cache: RefCell<FdCache>,
}

struct FdCache {
    key: Option<(f64, f64)>,
    x: Vec<f64>,
    f0: Vec<f64>,
    xp: Vec<f64>,
}

impl ForwardDifference {
    fn new(n: usize) -> Self {
        Self {
            cache: RefCell::new(FdCache {
                key: None,
                x: vec![0.0; n],
                f0: vec![0.0; n],
                xp: vec![0.0; n],
            }),
        }
    }

    fn jvp(&self, f: &RhsFn<'_>, u: f64, t: f64, x: &[f64], v: &[f64], y: &mut [f64]) {
        let v_norm = v.iter().map(|a| a * a).sum::<f64>().sqrt();
        if v_norm == 0.0 {
            y.fill(0.0);
            return;
        }
        let c = &mut *self.cache.borrow_mut();
        if c.key != Some((t, u)) || c.x != x {
            c.x.copy_from_slice(x);
            f(t, x, &mut c.f0);
            c.key = Some((t, u));
        }
        let x_norm = x.iter().map(|a| a * a).sum::<f64>().sqrt();
        let eps = f64::EPSILON.sqrt() * (1.0 + x_norm) / v_norm;
        for ((p, xi), vi) in c.xp.iter_mut().zip(x).zip(v) {
            *p = xi + eps * vi;
        }
        f(t, &c.xp, y);
        for (yi, f0) in y.iter_mut().zip(&c.f0) {
            *yi = (*yi - f0) / eps;
        }
    }
}

/// The plant's right-hand side with the held input: f(t, x) into dx.
type RhsFn<'a> = dyn Fn(f64, &[f64], &mut [f64]) + 'a;

/// Work counters of a run.
#[derive(Debug, Clone, Copy, Default)]
struct Work {
    rhs: u64,
    jacobians: usize,
    factorizations: usize,
    steps: usize,
}

/// diffsol's `solver` as the simulator's [`Integrator`]: its right-hand side `f` reads the held
/// torque from `u` and counts its plant evaluations in `calls` (the closures diffsol keeps live
/// as long as the solver, longer than one interval's [`Held`], so they hold the plant
/// themselves and the evaluations are reported to [`Held::count_evaluations`]).
struct Stiff<'a, 'f, Eqn, S> {
    solver: S,
    /// Whether to restart at every sample instant (false: [`Method::BdfNoRestart`]).
    restart: bool,
    u: &'f Cell<f64>,
    calls: &'f Cell<u64>,
    f: &'f RhsFn<'f>,
    /// diffsol's step count already reported.
    steps: usize,
    _eqn: PhantomData<&'a Eqn>,
}

impl<'a, 'f, Eqn, S> Stiff<'a, 'f, Eqn, S>
where
    Eqn: OdeEquations<T = f64, V = NalgebraVec<f64>> + 'a,
    S: OdeSolverMethod<'a, Eqn>,
{
    fn new(
        solver: S,
        restart: bool,
        u: &'f Cell<f64>,
        calls: &'f Cell<u64>,
        f: &'f RhsFn<'f>,
    ) -> Self {
        Self {
            solver,
            restart,
            u,
            calls,
            f,
            steps: 0,
            _eqn: PhantomData,
        }
    }
}

impl<'a, Eqn, S> Integrator<f64> for Stiff<'a, '_, Eqn, S>
where
    Eqn: OdeEquations<T = f64, V = NalgebraVec<f64>> + 'a,
    S: OdeSolverMethod<'a, Eqn>,
{
    fn advance(
        &mut self,
        held: &Held<'_, f64>,
        x: &mut [f64],
        segment: Segment,
        stats: &mut Stats,
    ) -> Result<(), String> {
        let before = self.calls.get();
        let result = (|| -> Result<(), DiffsolError> {
            self.solver.set_stop_time(segment.end)?;
            while !matches!(self.solver.step()?, OdeSolverStopReason::TstopReached) {}
            Ok(())
        })();
        held.count_evaluations(self.calls.get() - before);
        let steps = self.solver.get_statistics().number_of_steps;
        stats.solver_steps += (steps - self.steps) as u64;
        self.steps = steps;
        result.map_err(|e| e.to_string())?;
        x.copy_from_slice(self.solver.state().y.inner().as_slice());
        Ok(())
    }

    /// The new held torque; with `restart`, the state's derivative recomputed from it.
    fn restart(&mut self, held: &Held<'_, f64>, t: f64, _x: &[f64]) -> Result<(), String> {
        self.u.set(held.input());
        if self.restart {
            let before = self.calls.get();
            let s = self.solver.state_mut();
            (self.f)(t, s.y.inner().as_slice(), s.dy.inner_mut().as_mut_slice());
            held.count_evaluations(self.calls.get() - before);
        }
        Ok(())
    }
}

/// A run of the simulator with a given integrator.
type RunWith<'r> = dyn FnMut(&mut dyn Integrator<f64>) -> Result<Simulation, SimError> + 'r;

/// Runs `simulate` with diffsol's `solver` plugged in; the simulation and the solver's number
/// of linear-solver set-ups (LU factorizations).
fn drive<'a, Eqn, S>(
    solver: S,
    restart: bool,
    u: &Cell<f64>,
    calls: &Cell<u64>,
    f: &RhsFn<'_>,
    simulate: &mut RunWith<'_>,
) -> Result<(Simulation, usize), String>
where
    Eqn: OdeEquations<T = f64, V = NalgebraVec<f64>> + 'a,
    S: OdeSolverMethod<'a, Eqn>,
{
    let mut stiff = Stiff::new(solver, restart, u, calls, f);
    let sim = simulate(&mut stiff).map_err(|e| e.to_string())?;
    Ok((
        sim,
        stiff.solver.get_statistics().number_of_linear_solver_setups,
    ))
}

/// Runs `simulate` (the simulator on `plant` from `x0`) with diffsol's `method` at `rtol`; the
/// simulation (which must complete) and diffsol's work.
fn run_stiff(
    plant: &dyn Plant<f64>,
    x0: &[f64],
    method: Method,
    rtol: f64,
    simulate: &mut RunWith<'_>,
) -> Result<(Simulation, Work), String> {
    let n = plant.state_dim();
    let u = Cell::new(0.0);
    let calls = Cell::new(0u64);
    let f = |t: f64, x: &[f64], dx: &mut [f64]| {
        calls.set(calls.get() + 1);
        plant.rhs(t, x, u.get(), dx);
    };
    let fd = ForwardDifference::new(n);
    let diffsol = |e: DiffsolError| e.to_string();
    let mut problem = OdeBuilder::<NalgebraMat<f64>>::new()
        .rtol(rtol)
        .atol([atol_for(rtol)])
        .rhs_implicit(
            |x: &[f64], _p: &[f64], t: f64, dx: &mut [f64]| f(t, x, dx),
            |x: &[f64], _p: &[f64], t: f64, v: &[f64], y: &mut [f64]| {
                fd.jvp(&f, u.get(), t, x, v, y)
            },
        )
        .init(
            |_p: &[f64], _t: f64, y: &mut [f64]| y.copy_from_slice(x0),
            n,
        )
        .build()
        .map_err(diffsol)?;
    problem.ode_options.max_number_timesteps = usize::MAX;
    let (sim, factorizations) = match method {
        Method::Bdf | Method::BdfNoRestart => drive(
            problem.bdf::<NalgebraLU<f64>>().map_err(diffsol)?,
            method == Method::Bdf,
            &u,
            &calls,
            &f,
            simulate,
        )?,
        Method::Esdirk34 => drive(
            problem.esdirk34::<NalgebraLU<f64>>().map_err(diffsol)?,
            true,
            &u,
            &calls,
            &f,
            simulate,
        )?,
        Method::TrBdf2 => drive(
            problem.tr_bdf2::<NalgebraLU<f64>>().map_err(diffsol)?,
            true,
            &u,
            &calls,
            &f,
            simulate,
        )?,
    };
    completed(&sim)?;
    let jacobians = problem.eqn.rhs().statistics().number_of_matrix_evals;
    // All of diffsol's plant evaluations, those of its set-up included.
    let work = Work {
        rhs: calls.get(),
        jacobians,
        factorizations,
        steps: sim.stats.solver_steps as usize,
    };
    Ok((sim, work))
}

/// A run that ended otherwise than completed is a failure of its solver here.
fn completed(sim: &Simulation) -> Result<(), String> {
    if sim.termination.is_completed() {
        Ok(())
    } else {
        Err(sim.termination.to_string())
    }
}

// ---------------------------------------------------------------------------------------------
// The closed-loop runs.

/// The sampled θ and tip x of a closed-loop run and its work.
struct Trace {
    theta: Vec<f64>,
    tip_x: Vec<f64>,
    work: Work,
}

fn closed_loop(case: &Case, contender: Contender) -> Result<Trace, String> {
    let x0 = vec![0.0; case.plant.state_dim()];
    let settings = |solver| Settings {
        duration: DURATION,
        sample_time: TS,
        solver,
        max_rhs_evaluations: Some(BUDGET),
        ..Settings::default()
    };
    let (sim, work) = match contender {
        Contender::Project(solver) => {
            let mut law = case.law();
            let sim = Simulation::builder(&case.plant, &mut law, &case.trajectory)
                .initial_state(&x0)
                .output_eta(0.0)
                .settings(settings(solver))
                .run()
                .map_err(|e| e.to_string())?;
            completed(&sim)?;
            let work = Work {
                rhs: sim.stats.rhs_evaluations,
                steps: sim.stats.solver_steps as usize,
                ..Work::default()
            };
            (sim, work)
        }
        Contender::Stiff(method, rtol) => {
            let mut simulate = |integrator: &mut dyn Integrator<f64>| {
                let mut law = case.law();
                Simulation::builder(&case.plant, &mut law, &case.trajectory)
                    .initial_state(&x0)
                    .output_eta(0.0)
                    .settings(settings(Solver::Auto))
                    .run_with(integrator)
            };
            run_stiff(&case.plant, &x0, method, rtol, &mut simulate)?
        }
    };
    Ok(Trace {
        theta: sim.record.theta,
        tip_x: sim.record.tip_x,
        work,
    })
}

/// Max |a − b| over the samples.
fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// Best-of-`n` wall time (s) of `f`, and its last result.
fn best_of<R>(n: usize, mut f: impl FnMut() -> R) -> (f64, R) {
    let mut best = f64::INFINITY;
    let mut last = None;
    for _ in 0..n {
        let t0 = Instant::now();
        let r = f();
        best = best.min(t0.elapsed().as_secs_f64());
        last = Some(r);
    }
    (best, last.unwrap())
}

fn fmt_time(s: f64) -> String {
    if s < 1.0 {
        format!("{:.1} ms", s * 1e3)
    } else {
        format!("{s:.2} s")
    }
}

fn loop_table(modes: &[usize]) {
    println!("\n## Closed-loop joint inversion, 4 s, 1 ms hold, 2-mode controller");
    println!(
        "| plant m | solver | wall (best of N) | RHS evals | Jacobians | LU | steps | max θ err (rad) | max tip-x err (ft) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    for &m in modes {
        let case = Case::new(m);
        // The reference: Dop853 at rtol 1e-12; where ode_solvers' Dop853 gives up (its
        // stiffness test), the project's own Dopri5 at rtol 1e-12.
        let mut reference = None;
        for solver in [
            Solver::Dop853 {
                rtol: 1e-12,
                atol: 1e-14,
            },
            Solver::Dopri5 {
                rtol: 1e-12,
                atol: 1e-14,
            },
        ] {
            let label = Contender::Project(solver).label();
            let (t_ref, r) = best_of(1, || closed_loop(&case, Contender::Project(solver)));
            eprintln!("m = {m}: reference {label} in {}", fmt_time(t_ref));
            match r {
                Ok(r) => {
                    println!(
                        "| {m} | {label} (reference) | {} (N = 1) | {} | – | – | {} | – | – |",
                        fmt_time(t_ref),
                        r.work.rhs,
                        r.work.steps
                    );
                    reference = Some(r);
                    break;
                }
                Err(e) => println!(
                    "| {m} | {label} (reference) | failed after {}: {e} | | | | | | |",
                    fmt_time(t_ref)
                ),
            }
        }
        let Some(reference) = reference else {
            println!("| {m} | no reference | | | | | | | |");
            continue;
        };
        // Beyond 50 modes only the cheaper settings (the explicit solvers are stability-bound,
        // so their tolerance hardly matters; the stiff ones at 1e-9 would take many minutes).
        let heavy = m > 50;
        let mut contenders = vec![Contender::Project(Solver::Dopri5 {
            rtol: 1e-9,
            atol: 1e-12,
        })];
        if !heavy {
            contenders.push(Contender::Project(Solver::Dopri5 {
                rtol: 1e-6,
                atol: 1e-9,
            }));
            contenders.push(Contender::Project(Solver::Dop853 {
                rtol: 1e-9,
                atol: 1e-12,
            }));
        }
        if m == 2 {
            contenders.push(Contender::Project(Solver::Rk4 { substeps: 1 }));
        }
        let tolerances: &[f64] = if heavy { &[1e-6] } else { &[1e-6, 1e-9] };
        for method in [Method::Bdf, Method::Esdirk34, Method::TrBdf2] {
            for &rtol in tolerances {
                contenders.push(Contender::Stiff(method, rtol));
            }
        }
        if !heavy {
            contenders.push(Contender::Stiff(Method::BdfNoRestart, 1e-6));
        }
        for c in contenders {
            // A first run tells how slow it is; fast ones are repeated.
            let (t1, trace) = best_of(1, || closed_loop(&case, c));
            let trace = match trace {
                Ok(t) => t,
                Err(e) => {
                    eprintln!("m = {m}: {} failed after {}", c.label(), fmt_time(t1));
                    println!(
                        "| {m} | {} | failed after {}: {e} | | | | | | |",
                        c.label(),
                        fmt_time(t1)
                    );
                    continue;
                }
            };
            let n = if t1 < 0.5 {
                5
            } else if t1 < 5.0 {
                2
            } else {
                1
            };
            let (t, trace) = if n > 1 {
                let (t, tr) = best_of(n - 1, || closed_loop(&case, c).unwrap());
                (t.min(t1), tr)
            } else {
                (t1, trace)
            };
            let (jac, lu) = match c {
                Contender::Stiff(..) => (
                    trace.work.jacobians.to_string(),
                    trace.work.factorizations.to_string(),
                ),
                Contender::Project(_) => ("–".into(), "–".into()),
            };
            eprintln!("m = {m}: {} in {}", c.label(), fmt_time(t));
            println!(
                "| {m} | {} | {} (N = {n}) | {} | {jac} | {lu} | {} | {:.2e} | {:.2e} |",
                c.label(),
                fmt_time(t),
                trace.work.rhs,
                trace.work.steps,
                max_diff(&trace.theta, &reference.theta),
                max_diff(&trace.tip_x, &reference.tip_x),
            );
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Numerical damping of an undamped mode.

/// E(T)/E(0) of y'' = −ω² y from (1, 0) over 4 s in 1 ms periods, and the work.
fn oscillator_run(omega: f64, contender: Contender) -> Result<(f64, Work), String> {
    let osc = Oscillator { omega };
    let x0 = [1.0, 0.0];
    let e0 = osc.energy(&x0);
    let zero = |_t: f64| Reference {
        y: 0.0,
        y_dot: 0.0,
        y_ddot: 0.0,
    };
    let settings = |solver| Settings {
        duration: DURATION,
        sample_time: TS,
        solver,
        max_state_norm: 1e300,
        max_rhs_evaluations: Some(BUDGET),
        ..Settings::default()
    };
    let (sim, work) = match contender {
        Contender::Project(solver) => {
            let mut law = ();
            let sim: Simulation = Simulation::builder(&osc, &mut law, &zero)
                .initial_state(&x0)
                .settings(settings(solver))
                .run()
                .map_err(|e| e.to_string())?;
            completed(&sim)?;
            let work = Work {
                rhs: sim.stats.rhs_evaluations,
                steps: sim.stats.solver_steps as usize,
                ..Work::default()
            };
            (sim, work)
        }
        Contender::Stiff(method, rtol) => {
            let mut simulate = |integrator: &mut dyn Integrator<f64>| {
                Simulation::builder(&osc, &mut (), &zero)
                    .initial_state(&x0)
                    .settings(settings(Solver::Auto))
                    .run_with(integrator)
            };
            run_stiff(&osc, &x0, method, rtol, &mut simulate)?
        }
    };
    let x = sim.record.state_at(sim.record.len() - 1).unwrap();
    Ok((osc.energy(x) / e0, work))
}

fn oscillator_table() {
    let omega_50 = modal_frequencies(&Case::new(50).plant)
        .into_iter()
        .fold(0.0, f64::max);
    println!("\n## Numerical damping of y'' = -ω² y, y(0) = 1, 4 s in 1 ms periods");
    println!(
        "| ω (rad/s) | solver | wall | RHS evals | Jacobians | LU | steps | E(4 s)/E(0) − 1 | ζ_num |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    for (omega, what) in [(omega_50, "ω_50"), (1e4, "1e4")] {
        let mut contenders = vec![Contender::Project(Solver::Dopri5 {
            rtol: 1e-9,
            atol: 1e-12,
        })];
        for method in [Method::Bdf, Method::Esdirk34, Method::TrBdf2] {
            for rtol in [1e-6, 1e-9] {
                contenders.push(Contender::Stiff(method, rtol));
            }
        }
        for c in contenders {
            let (t, r) = best_of(1, || oscillator_run(omega, c));
            eprintln!("ω = {omega:.4e}: {} in {}", c.label(), fmt_time(t));
            match r {
                Ok((ratio, work)) => {
                    let zeta = -ratio.ln() / (2.0 * omega * DURATION);
                    let (jac, lu) = match c {
                        Contender::Stiff(..) => {
                            (work.jacobians.to_string(), work.factorizations.to_string())
                        }
                        Contender::Project(_) => ("–".into(), "–".into()),
                    };
                    println!(
                        "| {omega:.4e} ({what}) | {} | {} | {} | {jac} | {lu} | {} | {:+.2e} | {:+.2e} |",
                        c.label(),
                        fmt_time(t),
                        work.rhs,
                        work.steps,
                        ratio - 1.0,
                        zeta
                    );
                }
                Err(e) => println!(
                    "| {omega:.4e} ({what}) | {} | failed: {e} | | | | | | |",
                    c.label()
                ),
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// criterion timings of the m = 2 runs.

fn criterion_m2(c: &mut Criterion) {
    let case = Case::new(2);
    let mut g = c.benchmark_group("stiff_comparison_m2");
    g.sample_size(10);
    for contender in [
        Contender::Project(Solver::Dopri5 {
            rtol: 1e-9,
            atol: 1e-12,
        }),
        Contender::Project(Solver::Rk4 { substeps: 1 }),
        Contender::Stiff(Method::Bdf, 1e-6),
        Contender::Stiff(Method::Bdf, 1e-9),
        Contender::Stiff(Method::Esdirk34, 1e-6),
        Contender::Stiff(Method::Esdirk34, 1e-9),
        Contender::Stiff(Method::TrBdf2, 1e-6),
    ] {
        g.bench_function(contender.label().replace(' ', "_"), |b| {
            b.iter(|| closed_loop(&case, contender).unwrap().work.rhs)
        });
    }
    g.finish();
}

fn main() {
    let parts = std::env::var("STIFF_PARTS").unwrap_or_else(|_| "loop,oscillator,criterion".into());
    let modes: Vec<usize> = std::env::var("STIFF_MODES")
        .unwrap_or_else(|_| "2,50,200".into())
        .split(',')
        .map(|s| {
            s.trim()
                .parse()
                .expect("STIFF_MODES: comma-separated mode counts")
        })
        .collect();
    for &m in &modes {
        let w = modal_frequencies(&Case::new(m).plant);
        eprintln!(
            "m = {m} benchmark arm: ω_1 = {:.4e}, ω_{m} = {:.4e} rad/s (√(k_i/b22_ii))",
            w[0],
            w[w.len() - 1]
        );
    }
    if parts.contains("loop") {
        loop_table(&modes);
    }
    if parts.contains("oscillator") {
        oscillator_table();
    }
    if parts.contains("criterion") {
        let mut c = Criterion::default().configure_from_args();
        criterion_m2(&mut c);
        c.final_summary();
    }
}
