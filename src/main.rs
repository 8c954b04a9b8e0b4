//! The `flexarm` command: analyses of one-link flexible arms (De Luca & Siciliano 1989).

use clap::{Parser, Subcommand};
use flexarm::arm_file::{read_arm, ArmSpec};
use flexarm::modes::{Identification, ModalQuantities, ModeBasis};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "flexarm",
    version,
    about = "One-link flexible arms after De Luca & Siciliano (1989)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Eigenfrequencies, stiffnesses and modal integrals of the arm's assumed modes.
    Modes {
        /// Arm file with an `[arm]` table; without it, the paper's benchmark arm.
        #[arg(long)]
        arm: Option<PathBuf>,
        /// Number of modes (default: the arm's `modes` key; 2 for the benchmark arm).
        #[arg(long)]
        modes: Option<usize>,
        /// Print one JSON object instead of a table.
        #[arg(long)]
        json: bool,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli) -> Result<(), Box<dyn std::error::Error>> {
    match cli.command {
        Command::Modes { arm, modes, json } => run_modes(arm, modes, json),
    }
}

/// The benchmark arm of §5 of the paper, identified from its stated figures, with
/// I_0 = 1 slug·ft² (not given by the paper; see DESIGN §4).
fn benchmark_arm() -> Result<(ArmSpec, Option<Identification>), Box<dyn std::error::Error>> {
    let id = Identification::de_luca_siciliano_1989()?;
    let spec = ArmSpec {
        beam: id.beam,
        hub_inertia: 1.0,
        modes: 2,
        basis: ModeBasis::ClampedMass,
        modal_damping: 0.0,
    };
    Ok((spec, Some(id)))
}

fn run_modes(
    arm: Option<PathBuf>,
    modes: Option<usize>,
    json: bool,
) -> Result<(), Box<dyn std::error::Error>> {
    let (spec, id) = match &arm {
        Some(path) => (read_arm(path)?, None),
        None => benchmark_arm()?,
    };
    let n = modes.unwrap_or(spec.modes);
    let q = ModalQuantities::for_beam(&spec.beam, spec.basis, n)?;
    if json {
        let value = serde_json::json!({
            "basis": spec.basis.as_str(),
            "beta": q.beta,
            "frequency_hz": q.frequency_hz,
            "stiffness": q.stiffness,
            "sigma": q.sigma,
            "tip_value": q.tip_value,
            "tip_slope": q.tip_slope,
        });
        println!("{}", serde_json::to_string_pretty(&value)?);
        return Ok(());
    }
    let p = spec.beam.parameters();
    match &id {
        Some(id) => {
            println!("Benchmark arm of De Luca & Siciliano (1989), §5, identified from L = 4 ft,");
            println!(
                "f = (2.12, 14.3) Hz, k = (5.54, 198.56) lbf/ft (clamped-mass modes, J_L >= 0):"
            );
            println!(
                "  residuals: f {:+.3}% {:+.3}%, k {:+.3}% {:+.3}%",
                100.0 * id.frequency_residuals[0],
                100.0 * id.frequency_residuals[1],
                100.0 * id.stiffness_residuals[0],
                100.0 * id.stiffness_residuals[1]
            );
        }
        None => println!(
            "Arm from {}",
            arm.as_ref()
                .map(|p| p.display().to_string())
                .unwrap_or_default()
        ),
    }
    println!(
        "  L = {}, rhoA = {:.6e}, EI = {:.6e}, M_L = {:.6e}, J_L = {:.6e}, I_0 = {}",
        p.length,
        p.mass_per_length,
        p.flexural_rigidity,
        p.payload_mass,
        p.payload_inertia,
        spec.hub_inertia
    );
    println!(
        "  M = M_L/(rhoA L) = {:.6}, J = J_L/(rhoA L^3) = {:.6}",
        spec.beam.mass_ratio(),
        spec.beam.inertia_ratio()
    );
    println!("{} basis, {} modes:", spec.basis, n);
    println!(
        "{:>4} {:>16} {:>14} {:>16} {:>16} {:>14} {:>14}",
        "i", "beta_i", "f_i [Hz]", "k_i", "sigma_i", "phi_ie", "phi'_ie"
    );
    for i in 0..n {
        println!(
            "{:>4} {:>16.10} {:>14.6} {:>16.8e} {:>16.8e} {:>14.8} {:>14.8}",
            i + 1,
            q.beta[i],
            q.frequency_hz[i],
            q.stiffness[i],
            q.sigma[i],
            q.tip_value[i],
            q.tip_slope[i]
        );
    }
    Ok(())
}
