//! Prints the first three clamped-mass mode shapes of the paper's benchmark beam along the
//! link, and checks them against the clamped-free shapes used as an alternative basis.
//!
//! Run with `cargo run -p flexarm-modes --example mode_shapes`.

use flexarm_modes::{Beam, ModeBasis, ModeShapes, ModesError};

fn main() -> Result<(), ModesError> {
    let beam = Beam::de_luca_siciliano_1989()?;
    let mass = ModeShapes::for_beam(&beam, ModeBasis::ClampedMass, 3)?;
    let free = ModeShapes::for_beam(&beam, ModeBasis::ClampedFree, 3)?;
    println!("beta (clamped-mass): {:?}", mass.betas());
    println!("beta (clamped-free): {:?}", free.betas());
    println!(
        "{:>6} {:>12} {:>12} {:>12} {:>12}",
        "eta", "phi1", "phi2", "phi3", "phi1(free)"
    );
    for k in 0..=8 {
        let xi = k as f64 / 8.0;
        let v: Vec<f64> = mass
            .shapes()
            .iter()
            .map(|s| s.value(xi))
            .collect::<Result<_, _>>()?;
        let f = free.shapes()[0].value(xi)?;
        println!(
            "{:>6.2} {:>12.6} {:>12.6} {:>12.6} {:>12.6}",
            xi * beam.length(),
            v[0],
            v[1],
            v[2],
            f
        );
    }
    Ok(())
}
