//! The paper's arm with hub friction and a torque limit, simulated with Dopri5 under the
//! built-in closed-loop joint inversion, with divergence detection and CSV output.
//!
//! Run with `cargo run --release --example custom_plant`.

use flexarm::control::{Cycloidal, Gains, InversionOptions, JointInversion};
use flexarm::dynamics::wrappers::{HubFriction, TorqueSaturation};
use flexarm::dynamics::{Arm, FlexibleArm};
use flexarm::sim::{Simulation, io};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let model = FlexibleArm::<f64>::new(&Arm::de_luca_siciliano_1989()?)?;
    // b = 0.05 ft·lb·s/rad viscous, 0.02 ft·lb Coulomb (smoothed within 1e-3 rad/s), |u| ≤ 2.5.
    let plant = TorqueSaturation::new(HubFriction::new(model.clone(), 0.05, 0.02, 1e-3)?, 2.5)?;
    let mut law = JointInversion::closed_loop(
        &model,
        Gains::de_luca_siciliano_1989(),
        InversionOptions::default(),
    )?;
    let reference = Cycloidal::de_luca_siciliano_1989();
    let sim = Simulation::builder(&plant, &mut law, &reference).run()?;
    let out = std::env::temp_dir().join("flexarm-custom-plant.csv");
    std::fs::write(&out, io::trajectory_csv(&sim))?;
    let m = sim.metrics();
    println!(
        "{}: max joint error {:.5} deg, max tip-x error {:.4} ft, max |u| {:.3} ft·lb; CSV in {}",
        sim.termination,
        m.max_joint_error_deg,
        m.max_tip_x_error.unwrap_or(f64::NAN),
        m.max_abs_torque,
        out.display()
    );
    Ok(())
}
