//! Times the largest bases: `cargo run --release -p flexarm-modes --example limits_timing`.

use flexarm_modes::{Beam, ModalQuantities, ModeBasis, ModesError};
use std::time::Instant;

fn main() -> Result<(), ModesError> {
    let beam = Beam::de_luca_siciliano_1989()?;
    for n in [100_000, flexarm_modes::MAX_MODES] {
        let t = Instant::now();
        let q = ModalQuantities::for_beam(&beam, ModeBasis::ClampedMass, n)?;
        println!(
            "{n} clamped-mass modes: {:.2} s (beta_n = {:.3})",
            t.elapsed().as_secs_f64(),
            q.beta[n - 1]
        );
    }
    Ok(())
}
