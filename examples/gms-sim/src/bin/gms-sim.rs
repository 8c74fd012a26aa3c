//! Stand-alone command line of the crate: the same `friction` and `simulate` subcommands
//! that the `lmi` binary exposes, for use without the rest of the workspace.

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(name = "gms-sim", about = "GMS friction model and servo simulator")]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Simulate the GMS friction model alone.
    Friction(gms_sim::cli::FrictionArgs),
    /// Simulate the closed-loop servo and its baselines.
    Simulate(gms_sim::cli::SimulateArgs),
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    // Interrupted: no temporary file is left behind (130 = 128 + SIGINT).
    let _ = ctrlc::set_handler(|| {
        gms_sim::io::remove_pending_outputs();
        std::process::exit(130);
    });
    let res = match cli.cmd {
        Cmd::Friction(a) => gms_sim::cli::run_friction(&a).map(|r| eprint!("{r}")),
        Cmd::Simulate(a) => gms_sim::cli::run_simulate(&a).map(|r| print!("{r}")),
    };
    match res {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}
