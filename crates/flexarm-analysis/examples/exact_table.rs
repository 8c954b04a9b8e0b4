//! Prints the exact poles and zeros of the benchmark arm (the table of the crate docs):
//! `cargo run -p flexarm-analysis --example exact_table`.

use flexarm_analysis::{ExactArm, Output};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let arm = ExactArm::de_luca_siciliano_1989()?;
    let b = arm.beam();
    println!(
        "beam: L = {} ft, rhoA = {:.6} slug/ft, EI = {:.6} lbf ft^2, M_L = {:.6} slug, J_L = {:.6e} slug ft^2; I_0 = {}",
        b.length(),
        b.mass_per_length(),
        b.flexural_rigidity(),
        b.payload_mass(),
        b.payload_inertia(),
        arm.hub_inertia()
    );
    let poles = arm.poles(2000.0)?;
    println!("| pole | omega (rad/s) | f (Hz) |");
    println!("|---|---|---|");
    for (i, w) in poles.iter().take(5).enumerate() {
        println!(
            "| {} | {w:.6} | {:.6} |",
            i + 1,
            w / (2.0 * std::f64::consts::PI)
        );
    }
    let c = (b.flexural_rigidity() / b.mass_per_length()).sqrt();
    let asym = 2.0 * std::f64::consts::PI.powi(2) * c;
    println!();
    println!(
        "| eta (ft) | smallest real zero sigma (1/s) | sigma eta^2 / (2 pi^2 sqrt(EI/rhoA)) | smallest imaginary zero omega (rad/s) |"
    );
    println!("|---|---|---|---|");
    for eta in [0.5, 0.9, 1.885, 3.64, 4.0] {
        let z = arm.zeros(Output::Point(eta), 3.0 * asym / (eta * eta))?;
        let re = z.real_axis.first().copied();
        let im = z.imaginary_axis.first().copied();
        let fmt = |v: Option<f64>| v.map_or("none found".to_string(), |v| format!("{v:.6}"));
        println!(
            "| {eta} | {} | {} | {} |",
            fmt(re),
            re.map_or("-".into(), |s| format!("{:.6}", s * eta * eta / asym)),
            fmt(im)
        );
    }
    Ok(())
}
