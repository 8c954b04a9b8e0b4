//! Measures the parallel speed-up of a 1000-run sweep (target: ≥ 1.7× on 2 cores).
//!
//! Run with `cargo run --release --example sweep_speedup`.

use flexarm::sim::Sweep;
use std::time::Instant;

const SWEEP: &str = "[plant]\nmodal_damping = 0.2\n[simulation]\nduration = 1.0\nsolver = \"rk4\"\n[sweep]\nparameter = \"payload_scale\"\nfrom = 0.5\nto = 3.0\ncount = 1000\n";

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let sweep = Sweep::from_toml(SWEEP, "speedup.toml")?;
    let cores = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1);
    let time =
        |threads: usize| -> Result<(f64, Vec<flexarm::sim::SweepRow>), Box<dyn std::error::Error>> {
            let mut best = f64::INFINITY;
            let mut rows = Vec::new();
            for _ in 0..3 {
                let start = Instant::now();
                rows = sweep.run(Some(threads), &|| {})?;
                best = best.min(start.elapsed().as_secs_f64());
            }
            Ok((best, rows))
        };
    let (t1, rows1) = time(1)?;
    let (tn, rows_n) = time(cores)?;
    assert_eq!(rows1, rows_n, "results differ between thread counts");
    println!(
        "1000 runs (1 s, RK4, 1 ms sampling): 1 thread {t1:.3} s, {cores} threads {tn:.3} s, speed-up {:.2}x (best of 3)",
        t1 / tn
    );
    Ok(())
}
