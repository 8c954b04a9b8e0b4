//! Γ(η) along the link of the paper's benchmark arm, its zeros and η*, for 2 to 6 modes —
//! and the zero-dynamics verdict on both sides of η*.
//!
//! Run with `cargo run -p flexarm-dynamics --example gamma_profile`.

use flexarm_dynamics::{Arm, DynamicsError, FlexibleArm};

fn main() -> Result<(), DynamicsError> {
    let arm = Arm::de_luca_siciliano_1989()?;
    for m in 2..=6 {
        let model = FlexibleArm::<f64>::new(&arm.with_modes(m))?;
        let zeros: Vec<String> = model
            .gamma_zeros()?
            .iter()
            .map(|z| format!("{z:.4}"))
            .collect();
        println!("m = {m}: zeros of Gamma at [{}] ft", zeros.join(", "));
    }
    let model = FlexibleArm::<f64>::new(&arm)?;
    let eta_star = model.eta_star()?.unwrap_or(arm.beam().length());
    println!("\n{:>8} {:>10}", "eta [ft]", "Gamma");
    for k in 0..=16 {
        let eta = 0.25 * k as f64;
        println!("{eta:>8.2} {:>10.5}", model.gamma(eta)?);
    }
    for eta in [0.9 * eta_star, 1.1 * eta_star] {
        let zd = model.zero_dynamics(eta)?;
        println!("eta = {eta:.3} ft: zero dynamics {}", zd.stability.as_str());
    }
    Ok(())
}
