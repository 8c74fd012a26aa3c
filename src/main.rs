//! The `lmi` command line: `check`, `compile`, `solve`, `bisect`, `simulate`, `friction`,
//! `schema`.
//! Exit codes: 0 success (solved and verified), 1 input errors, 2 usage errors,
//! 3 infeasible, 4 solved but not verified or solver failure.

mod cmd;

use std::process::ExitCode;

use clap::{Args, Parser, Subcommand, ValueEnum};

#[derive(Parser)]
#[command(
    name = "lmi",
    version,
    about = "A declarative LMI modelling language: from `.lmi` spec to verified controller"
)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Args, Clone)]
struct SpecArgs {
    /// The `.lmi` spec file.
    file: String,
    /// Supply or override a param: `--set r=400`, `--set 'A=[0,1;-2,-3]'`.
    #[arg(long = "set", value_name = "NAME=EXPR")]
    sets: Vec<String>,
    /// Params from a JSON object (`FILE.json` or `FILE.json#/member`).
    #[arg(long = "data", value_name = "FILE.json")]
    data: Vec<String>,
    /// Colour diagnostics: auto (when stderr is a terminal), always, never.
    #[arg(long, value_enum, default_value_t = Color::Auto)]
    color: Color,
}

#[derive(Args, Clone)]
struct SolveArgs {
    #[command(flatten)]
    spec: SpecArgs,
    /// Override a solver option: `--option tol_gap_rel=1e-9`, `--option direct_solver=qdldl`.
    #[arg(long = "option", value_name = "NAME=VALUE")]
    options: Vec<String>,
    /// Write the machine-readable report (`lmi-report/4`) to OUT (`-` for stdout).
    #[arg(long, value_name = "OUT")]
    json: Option<String>,
    /// Print the full evidence after the verdict: each constraint's check and proof,
    /// the solver's attempts, the controller checks in original coordinates.
    /// (Clarabel's own iteration log: `--option verbose=true`.)
    #[arg(long, short)]
    verbose: bool,
    /// Do not print the text report (with `--json -`, only JSON goes to stdout).
    #[arg(long)]
    quiet: bool,
    /// Do not look for the conflicting constraints of an infeasible problem.
    #[arg(long)]
    no_explain: bool,
    /// Draw every recovered controller into DIR (created if missing): pole map with the
    /// spec's regions, singular values of each H-infinity channel, step responses;
    /// `<synth>_poles`, `<synth>_sigma_<constraint>`, `<synth>_step`, each PNG and SVG.
    #[cfg(feature = "plots")]
    #[arg(long, value_name = "DIR")]
    plots: Option<String>,
}

#[derive(Args, Clone)]
struct BisectArgs {
    #[command(flatten)]
    spec: SpecArgs,
    /// The scalar param to bisect over.
    #[arg(long)]
    param: String,
    /// The range `LO..HI` (its ends must be on different sides of the boundary).
    #[arg(long, value_name = "LO..HI")]
    range: String,
    /// Stop when the bracket is below this, relative to max(1, |value|).
    #[arg(long, default_value_t = 1e-3)]
    tol: f64,
    /// Override a solver option, as for `solve`.
    #[arg(long = "option", value_name = "NAME=VALUE")]
    options: Vec<String>,
    /// Do not name the conflicting constraints on the infeasible side.
    #[arg(long)]
    no_explain: bool,
    /// `certified`: verified feasible against certified infeasible; `verified`:
    /// verified against any other outcome (the boundary of what lmi can verify).
    #[arg(long, value_enum, default_value_t = BoundaryArg::Certified)]
    boundary: BoundaryArg,
    /// Write the machine-readable report (`lmi-bisect/1`) to OUT (`-` for stdout,
    /// the readable report then goes to stderr).
    #[arg(long, value_name = "OUT")]
    json: Option<String>,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug)]
enum BoundaryArg {
    Certified,
    Verified,
}

/// `lmi simulate SPEC --out-dir DIR`: the GMS friction servo only (paper Sections 3
/// and 5; `examples/gms-sim`), not any spec with a `synth`.
#[cfg(feature = "simulate")]
#[derive(Args, Clone)]
#[command(after_long_help = SIMULATE_AFTER_HELP)]
struct SimulateCmdArgs {
    // The `.lmi` spec file, param overrides and colour (as for `solve`). It must be a
    // GMS servo spec like `specs/gms_servo.lmi`; any other is refused with what it
    // lacks (exit 2), before any solve.
    #[command(flatten)]
    spec: SpecArgs,
    /// Override a solver option, as for `solve`.
    #[arg(long = "option", value_name = "NAME=VALUE")]
    options: Vec<String>,
    /// Simulate even when `lmi solve` would not verify the controller (its exit code
    /// is not 0); a warning on stderr says so. Without it such a run stops with that
    /// exit code.
    #[arg(long)]
    unverified: bool,
    #[command(flatten)]
    sim: gms_sim::cli::SimulateArgs,
}

/// The end of `lmi simulate --help`: what the spec must provide and what comes out.
#[cfg(feature = "simulate")]
const SIMULATE_AFTER_HELP: &str = "\
The spec must be a GMS servo spec (as specs/gms_servo.lmi): scalar params `m` [kg] and `ks` [1/s], \
a `synth K: outfb(A, B, C)` with A 2x2, B 2x(N+1), C 2x2 (the compensator), and a scalar \
`synth L: pgain(A0, B0)` (the velocity observer gain kappa). Any other spec is refused (exit 2).

Example: lmi simulate specs/gms_servo.lmi --set r=2000 --trajectory sine --out-dir out/

Writes to DIR: {sine,quadratic}_{observer,uncompensated,true_velocity}.csv, {sine,quadratic}.png and .svg, \
summary.csv; prints the summary table on stdout. Exit codes: 0 done, 1 input error, 2 usage error \
(including a spec that is not a servo spec), 3/4 the spec's `lmi solve` code when its controller is \
not verified (unless --unverified).";

#[derive(Clone, Copy, ValueEnum)]
enum Color {
    Auto,
    Always,
    Never,
}

#[derive(Clone, Copy, ValueEnum)]
enum Emit {
    /// Our syntax tree, one statement per line.
    Ast,
    /// The elaborated affine matrix constraints.
    Ir,
    /// The compiled conic problem as handed to Clarabel (`lmi-conic/1`).
    Conic,
    /// SDPA sparse format (`.dat-s`) for SDPA, CSDP, SDPARA or MOSEK.
    Sdpa,
}

#[derive(Subcommand)]
enum Cmd {
    /// Check a spec: diagnostics on stderr; exit 0 without errors, 1 with errors.
    Check(SpecArgs),
    /// Print a stage of the compilation as readable text.
    Compile {
        #[command(flatten)]
        spec: SpecArgs,
        /// The stage to print.
        #[arg(long, value_enum, default_value_t = Emit::Ir)]
        emit: Emit,
        /// Write to this file (atomically) instead of stdout.
        #[arg(long, short, value_name = "FILE")]
        output: Option<String>,
        /// Override a solver option that affects compilation (e.g. `margin=1e-7`).
        #[arg(long = "option", value_name = "NAME=VALUE")]
        options: Vec<String>,
    },
    /// Solve a spec, verify the answer, recover and check controllers, and report.
    Solve(SolveArgs),
    /// Find the value of a scalar param where the spec switches between feasible and infeasible.
    Bisect(BisectArgs),
    /// Solve a GMS servo spec and simulate the friction servo with its verified controller (needs --out-dir).
    #[cfg(feature = "simulate")]
    Simulate(SimulateCmdArgs),
    /// The GMS friction model alone: imposed motion, applied force or a stick-slip rig.
    #[cfg(feature = "simulate")]
    Friction(gms_sim::cli::FrictionArgs),
    /// Print the JSON Schema of a machine-readable output (as in `docs/schema/`).
    Schema {
        /// `report` (`lmi solve --json`) or `bisect` (`lmi bisect --json`).
        #[arg(value_enum)]
        of: SchemaOf,
    },
}

#[derive(Clone, Copy, ValueEnum)]
enum SchemaOf {
    Report,
    Bisect,
}

/// The stack of the thread that runs a command (1 GiB, reserved, not committed: pages
/// are touched only as deep as a run recurses). The language bounds every recursion
/// (nesting 256, chains of 100 000 operands: E0105, E0106), and this is the room that
/// bound needs, with a wide margin, also in debug builds.
const STACK_BYTES: usize = 1 << 30;

fn main() -> ExitCode {
    let cli = Cli::parse();
    // Interrupted (Ctrl-C, SIGTERM, SIGHUP): no temporary file is left behind, and an
    // existing output is untouched (writes are atomic renames). 130 = 128 + SIGINT.
    let _ = ctrlc::set_handler(|| {
        lmi::remove_pending_outputs();
        #[cfg(feature = "simulate")]
        gms_sim::io::remove_pending_outputs();
        std::process::exit(130);
    });
    let worker = std::thread::Builder::new()
        .name("lmi".into())
        .stack_size(STACK_BYTES)
        .spawn(move || run(cli));
    match worker {
        Ok(handle) => handle.join().unwrap_or(ExitCode::from(101)),
        Err(e) => {
            eprintln!("error: cannot start the worker thread: {e}");
            ExitCode::from(101)
        }
    }
}

fn run(cli: Cli) -> ExitCode {
    match cli.cmd {
        Cmd::Check(a) => match cmd::load(&a, &[]) {
            Ok(c) => {
                let p = c.problem.as_ref().expect("no errors");
                eprintln!(
                    "ok: `{}`: {} scalar unknowns, {} constraints",
                    a.file,
                    p.num_vars(),
                    p.constraints.len()
                );
                ExitCode::SUCCESS
            }
            Err(code) => code,
        },
        Cmd::Compile {
            spec,
            emit,
            output,
            options,
        } => match cmd::compile::cmd_compile(&spec, emit, output.as_deref(), &options) {
            Ok(()) => ExitCode::SUCCESS,
            Err(code) => code,
        },
        Cmd::Solve(a) => cmd::solve::cmd_solve(&a),
        Cmd::Bisect(a) => cmd::bisect::cmd_bisect(&a),
        #[cfg(feature = "simulate")]
        Cmd::Simulate(a) => cmd::simulate::cmd_simulate(&a),
        Cmd::Schema { of } => {
            let schema = match of {
                SchemaOf::Report => lmi::report::schema(),
                SchemaOf::Bisect => lmi::bisect::schema(),
            };
            match lmi::write_stdout(&schema) {
                Ok(()) => ExitCode::SUCCESS,
                Err(e) => e.report(),
            }
        }
        #[cfg(feature = "simulate")]
        Cmd::Friction(a) => cmd::simulate::cmd_friction(&a),
    }
}

#[cfg(test)]
mod tests {
    /// clap's own consistency checks of every subcommand (it runs them only in debug
    /// builds, when a command is used: two flattened argument structs of the same
    /// name once made `lmi simulate` panic there).
    #[test]
    fn the_command_line_is_consistent() {
        use clap::CommandFactory;
        super::Cli::command().debug_assert();
    }
}
