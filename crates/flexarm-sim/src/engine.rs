//! The sampled-data simulation loop of §5: the controller is evaluated every T_s and its
//! torque held until the next sample, while the plant is integrated in between.

use crate::record::Row;
use crate::{Metrics, Record, Settings, SimError, Solver};
use flexarm_control::{Controller, Trajectory};
use flexarm_dynamics::{FlexibleArm, Plant};
use nalgebra::DVector;
use ode_solvers::{Dop853, Dopri5, System};
use std::cell::{Cell, RefCell};

/// Counters of work done.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stats {
    /// Samples recorded (controller evaluations).
    pub samples: usize,
    /// Plant right-hand-side evaluations.
    pub rhs_evaluations: u64,
    /// Accepted integration steps (substeps for RK4).
    pub solver_steps: u64,
    /// Rejected steps (adaptive solvers).
    pub rejected_steps: u64,
}

/// A completed (or partial) run.
#[derive(Clone, PartialEq)]
pub struct Simulation {
    /// Everything recorded at the sample instants.
    pub record: Record,
    /// Work counters.
    pub stats: Stats,
    /// η of the recorded controlled output (0 = joint angle).
    pub output_eta: f64,
    /// End of the reference trajectory (s), for the "after T" metrics.
    pub trajectory_end: Option<f64>,
    /// (t, u) at every right-hand-side evaluation, if [`Settings::log_rhs`].
    pub rhs_log: Vec<(f64, f64)>,
}

impl std::fmt::Debug for Simulation {
    /// A summary (samples, time span, counters, metrics), not the whole record.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Simulation")
            .field("samples", &self.record.len())
            .field("t_last", &self.record.t.last())
            .field("stats", &self.stats)
            .field("metrics", &self.metrics())
            .finish_non_exhaustive()
    }
}

impl Simulation {
    /// The metrics of the run.
    pub fn metrics(&self) -> Metrics {
        Metrics::of(&self.record, self.trajectory_end)
    }
}

/// The plant with the torque held at `u` (the zero-order hold), as an ode_solvers system.
struct Held<'a> {
    plant: &'a FlexibleArm<f64>,
    u: f64,
    evals: &'a Cell<u64>,
    log: Option<&'a RefCell<Vec<(f64, f64)>>>,
}

impl System<f64, DVector<f64>> for Held<'_> {
    fn system(&self, t: f64, y: &DVector<f64>, dy: &mut DVector<f64>) {
        self.evals.set(self.evals.get() + 1);
        if let Some(log) = self.log {
            log.borrow_mut().push((t, self.u));
        }
        self.plant.rhs(t, y.as_slice(), self.u, dy.as_mut_slice());
    }
}

/// Preallocated buffers of the RK4 stepper.
struct Rk4Work {
    k: [Vec<f64>; 4],
    tmp: Vec<f64>,
}

/// Simulates `plant` under `controller` tracking `trajectory` from state `x0`, recording the
/// controlled output y(`output_eta`) (η = 0: the joint angle).
///
/// At each t_k = k·T_s, k = 0 … N (N = duration/T_s): the controller computes u_k from the
/// measured state x(t_k) and the reference at t_k; the sample is recorded; the plant is
/// integrated over [t_k, t_{k+1}] with u ≡ u_k by the chosen [`Solver`]. A non-finite torque
/// or state, a state norm above [`Settings::max_state_norm`] or a tip deflection beyond
/// [`Settings::max_tip_deflection_ratio`]·L stops the run with [`SimError::Diverged`], which
/// keeps the samples recorded so far — including the offending state itself when it is still
/// finite, as the last sample; a solver failure gives [`SimError::SolverFailed`].
pub fn simulate(
    plant: &FlexibleArm<f64>,
    controller: &mut dyn Controller<f64>,
    trajectory: &dyn Trajectory<f64>,
    x0: &[f64],
    output_eta: f64,
    settings: &Settings,
) -> Result<Simulation, SimError> {
    settings.validate()?;
    let n = plant.state_dim();
    if x0.len() != n {
        return Err(SimError::DimensionMismatch {
            controller: x0.len(),
            plant: n,
        });
    }
    if let Some(dim) = controller.state_dim() {
        if dim != n {
            return Err(SimError::DimensionMismatch {
                controller: dim,
                plant: n,
            });
        }
    }
    let point = plant.link_point(output_eta)?;
    let m = plant.modes();
    let length = plant.arm().beam().length();
    let phi = plant.tip_values().clone();
    controller.reset();
    let periods = settings.periods();
    let ts = settings.sample_time;
    let mut sim = Simulation {
        record: Record::with_capacity(m, periods + 2),
        stats: Stats::default(),
        output_eta,
        trajectory_end: trajectory.duration(),
        rhs_log: Vec::new(),
    };
    let evals = Cell::new(0u64);
    let log = RefCell::new(Vec::new());
    let mut rk4 = Rk4Work {
        k: [vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]],
        tmp: vec![0.0; n],
    };
    let mut x = x0.to_vec();
    let finish = |mut sim: Simulation, evals: &Cell<u64>, log: &RefCell<Vec<(f64, f64)>>| {
        sim.stats.rhs_evaluations = evals.get();
        sim.stats.samples = sim.record.len();
        sim.rhs_log = log.take();
        sim
    };
    for k in 0..=periods {
        let t = k as f64 * ts;
        let r = trajectory.sample(t);
        let u = controller.torque(t, &x, &r);
        record_sample(&mut sim.record, plant, &point, t, &x, r.y, u)?;
        if !u.is_finite() {
            return Err(SimError::Diverged {
                t,
                reason: format!("non-finite torque u = {u}"),
                partial: Box::new(finish(sim, &evals, &log)),
            });
        }
        if k == periods {
            break;
        }
        let t1 = (k + 1) as f64 * ts;
        let held = Held {
            plant,
            u,
            evals: &evals,
            log: settings.log_rhs.then_some(&log),
        };
        let step = match settings.solver {
            Solver::Dopri5 { rtol, atol } => {
                let mut s =
                    Dopri5::new(held, t, t1, ts, DVector::from_column_slice(&x), rtol, atol);
                s.integrate().map(|st| {
                    (
                        st.accepted_steps as u64,
                        st.rejected_steps as u64,
                        s.y_out().last().cloned(),
                    )
                })
            }
            Solver::Dop853 { rtol, atol } => {
                let mut s =
                    Dop853::new(held, t, t1, ts, DVector::from_column_slice(&x), rtol, atol);
                s.integrate().map(|st| {
                    (
                        st.accepted_steps as u64,
                        st.rejected_steps as u64,
                        s.y_out().last().cloned(),
                    )
                })
            }
            Solver::Rk4 { substeps } => {
                rk4_steps(&held, &mut x, t, ts / substeps as f64, substeps, &mut rk4);
                Ok((substeps as u64, 0, None))
            }
        };
        match step {
            Ok((accepted, rejected, y)) => {
                sim.stats.solver_steps += accepted;
                sim.stats.rejected_steps += rejected;
                if let Some(y) = y {
                    x.copy_from_slice(y.as_slice());
                }
            }
            Err(e) => {
                return Err(SimError::SolverFailed {
                    t,
                    reason: e.to_string(),
                    partial: Box::new(finish(sim, &evals, &log)),
                })
            }
        }
        let norm = x.iter().map(|v| v * v).sum::<f64>().sqrt();
        let w: f64 = (0..m).map(|i| phi[i] * x[1 + i]).sum();
        let reason = if !norm.is_finite() {
            Some("non-finite state".to_string())
        } else if norm > settings.max_state_norm {
            Some(format!(
                "state norm {norm:e} exceeds {:e}",
                settings.max_state_norm
            ))
        } else if w.abs() > settings.max_tip_deflection_ratio * length {
            Some(format!(
                "tip deflection {w:e} exceeds {} x L",
                settings.max_tip_deflection_ratio
            ))
        } else {
            None
        };
        if let Some(reason) = reason {
            // Keep the offending state as the last sample when it is still finite, with the
            // torque the controller would apply there.
            if norm.is_finite() {
                let r = trajectory.sample(t1);
                let u1 = controller.torque(t1, &x, &r);
                record_sample(&mut sim.record, plant, &point, t1, &x, r.y, u1)?;
            }
            return Err(SimError::Diverged {
                t: t1,
                reason,
                partial: Box::new(finish(sim, &evals, &log)),
            });
        }
    }
    Ok(finish(sim, &evals, &log))
}

/// Records one sample: the state x at t, its output y(η) and tip x, the reference y_d and the
/// torque u computed there.
fn record_sample(
    record: &mut Record,
    plant: &FlexibleArm<f64>,
    point: &flexarm_dynamics::LinkPoint<f64>,
    t: f64,
    x: &[f64],
    y_ref: f64,
    u: f64,
) -> Result<(), SimError> {
    let (tip_x, _) = plant.tip_position(x)?;
    record.push(Row {
        t,
        x,
        y: plant.output(point, x)?,
        y_ref,
        tip_x,
        tip_x_ref: plant.length() * y_ref.cos(),
        u,
    });
    Ok(())
}

/// `steps` classical RK4 steps of size h on the held-torque plant, in place, no allocation.
fn rk4_steps(sys: &Held<'_>, x: &mut [f64], t0: f64, h: f64, steps: usize, w: &mut Rk4Work) {
    let n = x.len();
    let rhs = |t: f64, y: &[f64], dy: &mut [f64]| {
        sys.evals.set(sys.evals.get() + 1);
        if let Some(log) = sys.log {
            log.borrow_mut().push((t, sys.u));
        }
        sys.plant.rhs(t, y, sys.u, dy);
    };
    for s in 0..steps {
        let t = t0 + s as f64 * h;
        let [k1, k2, k3, k4] = &mut w.k;
        rhs(t, x, k1);
        for i in 0..n {
            w.tmp[i] = x[i] + 0.5 * h * k1[i];
        }
        rhs(t + 0.5 * h, &w.tmp, k2);
        for i in 0..n {
            w.tmp[i] = x[i] + 0.5 * h * k2[i];
        }
        rhs(t + 0.5 * h, &w.tmp, k3);
        for i in 0..n {
            w.tmp[i] = x[i] + h * k3[i];
        }
        rhs(t + h, &w.tmp, k4);
        for i in 0..n {
            x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
}
