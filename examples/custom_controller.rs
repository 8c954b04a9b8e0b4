//! A user's own controller in a dozen lines, simulated on the paper's benchmark arm next to the
//! paper's closed-loop joint inversion, with an observer that tracks the peak tip deflection.
//!
//! Run with `cargo run --release --example custom_controller`.

use flexarm::control::{Controller, Cycloidal, Gains, InversionOptions, JointInversion, Reference};
use flexarm::dynamics::{Arm, ArmState, FlexibleArm};
use flexarm::sim::{Flow, Sample, Simulation};

/// Rigid-model PD + feedforward plus tip-rate feedback:
/// u = b̂(θ̈_d + k_v ė + k_p e) + k_w ẇ(L), with ẇ(L) = Φ_eᵀδ̇.
struct TipRatePd {
    b_hat: f64,
    kw: f64,
    tip: Vec<f64>,
}

impl Controller<f64> for TipRatePd {
    fn torque(&mut self, _t: f64, x: &[f64], r: &Reference<f64>) -> f64 {
        let s = ArmState::new(x);
        let tip_rate: f64 = self.tip.iter().zip(s.delta_dot()).map(|(p, d)| p * d).sum();
        let (e, e_dot) = (r.y - s.theta(), r.y_dot - s.theta_dot());
        self.b_hat * (r.y_ddot + 100.0 * e_dot + 2500.0 * e) + self.kw * tip_rate
    }
    fn state_dim(&self) -> Option<usize> {
        Some(2 * self.tip.len() + 2)
    }
}

/// Tip-rate gain (ft·lb·s/ft); negative opposes the tip's elastic velocity.
const KW: f64 = -2.0;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let plant = FlexibleArm::<f64>::new(&Arm::de_luca_siciliano_1989()?)?;
    let trajectory = Cycloidal::de_luca_siciliano_1989();
    let b_hat = plant.b11(&vec![0.0; plant.modes()]);
    let mut mine = TipRatePd {
        b_hat,
        kw: KW,
        tip: plant.tip_values().iter().copied().collect(),
    };
    let mut paper = JointInversion::closed_loop(
        &plant,
        Gains::de_luca_siciliano_1989(),
        InversionOptions::default(),
    )?;
    for (name, law) in [
        ("tip-rate PD", &mut mine as &mut dyn Controller<f64>),
        ("joint inversion", &mut paper),
    ] {
        let mut peak = 0.0f64;
        let mut watch = |s: &Sample<'_, f64>| {
            peak = peak.max(s.arm.map_or(0.0, |a| a.tip_deflection.abs()));
            Flow::Continue
        };
        let m = Simulation::builder(&plant, law, &trajectory)
            .observer(&mut watch)
            .run()?
            .metrics();
        println!(
            "{name:>16}: max joint error {:.4} deg, max tip-x error {:.4} ft, residual tip-x {:.4} ft, peak |w(L)| {peak:.4} ft",
            m.max_joint_error_deg,
            m.max_tip_x_error.unwrap_or(f64::NAN),
            m.max_tip_x_error_after.unwrap_or(f64::NAN)
        );
    }
    Ok(())
}
