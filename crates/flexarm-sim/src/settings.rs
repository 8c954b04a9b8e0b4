//! Simulation settings.

use crate::SimError;

/// The integrator used between two samples (the torque is held constant there).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Solver {
    /// ode_solvers' Dormand–Prince 5(4), adaptive.
    Dopri5 {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance.
        atol: f64,
    },
    /// ode_solvers' Dormand–Prince 8(5,3), adaptive.
    Dop853 {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance.
        atol: f64,
    },
    /// Classical fourth-order Runge–Kutta with a fixed number of equal substeps per sample
    /// (written here to run without allocation).
    Rk4 {
        /// Substeps per sample period (≥ 1).
        substeps: usize,
    },
}

impl Default for Solver {
    fn default() -> Self {
        Solver::Dopri5 {
            rtol: 1e-9,
            atol: 1e-12,
        }
    }
}

/// How to run a simulation. Defaults are the paper's (§5): 4 s, 1 ms sampling.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// Final time (s).
    pub duration: f64,
    /// Sample period T_s of the controller (s).
    pub sample_time: f64,
    /// The integrator.
    pub solver: Solver,
    /// Stop as diverged when the Euclidean norm of the state exceeds this.
    pub max_state_norm: f64,
    /// Stop as diverged when |w(L)| exceeds this multiple of L.
    pub max_tip_deflection_ratio: f64,
    /// Record every right-hand-side evaluation as (t, u) in [`crate::Simulation::rhs_log`]
    /// (for checking the zero-order hold; off by default).
    pub log_rhs: bool,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            duration: 4.0,
            sample_time: 1e-3,
            solver: Solver::default(),
            max_state_norm: 1e6,
            max_tip_deflection_ratio: 1.0,
            log_rhs: false,
        }
    }
}

fn positive(name: &'static str, value: f64) -> Result<(), SimError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(SimError::InvalidSetting {
            name,
            value,
            reason: "must be finite and > 0",
        })
    }
}

impl Settings {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), SimError> {
        positive("duration", self.duration)?;
        positive("sample_time", self.sample_time)?;
        if self.sample_time > self.duration {
            return Err(SimError::InvalidSetting {
                name: "sample_time",
                value: self.sample_time,
                reason: "must not exceed the duration",
            });
        }
        positive("max_state_norm", self.max_state_norm)?;
        positive("max_tip_deflection_ratio", self.max_tip_deflection_ratio)?;
        match self.solver {
            Solver::Dopri5 { rtol, atol } | Solver::Dop853 { rtol, atol } => {
                positive("rtol", rtol)?;
                positive("atol", atol)?;
            }
            Solver::Rk4 { substeps } => {
                if substeps == 0 {
                    return Err(SimError::InvalidSetting {
                        name: "substeps",
                        value: 0.0,
                        reason: "must be at least 1",
                    });
                }
            }
        }
        Ok(())
    }

    /// Number of sample periods, round(duration / sample_time).
    pub fn periods(&self) -> usize {
        (self.duration / self.sample_time).round().max(1.0) as usize
    }
}
