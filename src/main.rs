//! The `lmi` command line: `check`, `compile`, `solve`, `bisect`, `simulate`, `friction`,
//! `schema`.
//! Exit codes: 0 success (solved and verified), 1 input errors, 2 usage errors,
//! 3 infeasible, 4 solved but not verified or solver failure.

use std::io::IsTerminal;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand, ValueEnum};
use lmi::pipeline::{self, RunFailure};
use lmi_dsl::diagnostics::{self, RenderStyle};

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
    /// Write the machine-readable report (`lmi-report/1`) to OUT (`-` for stdout).
    #[arg(long, value_name = "OUT")]
    json: Option<String>,
    /// Print Clarabel's iteration log on stderr (as `option verbose = true`).
    #[arg(long)]
    verbose: bool,
    /// Do not print the text report (with `--json -`, only JSON goes to stdout).
    #[arg(long)]
    quiet: bool,
    /// Do not look for the conflicting constraints of an infeasible problem.
    #[arg(long)]
    no_explain: bool,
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

#[derive(Args, Clone)]
struct SimulateArgs {
    #[command(flatten)]
    spec: SpecArgs,
    /// Override a solver option, as for `solve`.
    #[arg(long = "option", value_name = "NAME=VALUE")]
    options: Vec<String>,
    /// Simulate even when the controller is not verified (the report says so).
    #[arg(long)]
    unverified: bool,
    #[command(flatten)]
    sim: gms_sim::cli::SimulateArgs,
}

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
    /// Solve a GMS servo spec and simulate the nonlinear servo with its verified controller.
    Simulate(SimulateArgs),
    /// The GMS friction model alone: imposed motion, applied force or a stick-slip rig.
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

fn style(c: Color) -> RenderStyle {
    match c {
        Color::Always => RenderStyle::Color,
        Color::Never => RenderStyle::Plain,
        Color::Auto if std::io::stderr().is_terminal() => RenderStyle::Color,
        Color::Auto => RenderStyle::Plain,
    }
}

fn params(a: &SpecArgs) -> Result<Vec<lmi_dsl::ParamSource>, ExitCode> {
    let mut out = Vec::new();
    for d in &a.data {
        out.push(lmi::data_source(d).map_err(|e| {
            eprintln!("error: {e}");
            ExitCode::from(1)
        })?);
    }
    for s in &a.sets {
        out.push(lmi::set_source(s).map_err(|e| {
            eprintln!("error: {e}");
            ExitCode::from(2)
        })?);
    }
    Ok(out)
}

fn read(path: &str) -> Result<String, ExitCode> {
    std::fs::read_to_string(path).map_err(|e| {
        eprintln!("error: cannot read `{path}`: {e}");
        ExitCode::from(1)
    })
}

fn show_diagnostics(c: &lmi_dsl::Compilation, a: &SpecArgs) {
    if !c.diagnostics.is_empty() {
        eprint!(
            "{}",
            diagnostics::render(&c.diagnostics, &c.sources, style(a.color))
        );
    }
    if c.has_errors() {
        let n = c.diagnostics.iter().filter(|d| d.is_error()).count();
        eprintln!(
            "error: `{}` has {n} error{}",
            a.file,
            if n == 1 { "" } else { "s" }
        );
    }
}

/// Compile the spec and print its diagnostics; `Err` (exit 1) when there were errors.
fn load(a: &SpecArgs) -> Result<lmi_dsl::Compilation, ExitCode> {
    let params = params(a)?;
    let text = read(&a.file)?;
    let c = lmi_dsl::compile(&a.file, &text, &params);
    show_diagnostics(&c, a);
    if c.has_errors() {
        return Err(ExitCode::from(1));
    }
    Ok(c)
}

fn settings_for(
    p: &lmi_dsl::ir::LmiProblem,
    options: &[String],
) -> Result<lmi_solver::SolverSettings, ExitCode> {
    let mut s = lmi_solver::SolverSettings::from_options(&p.options).map_err(|errs| {
        for e in errs {
            eprintln!("error: {e}");
        }
        ExitCode::from(1)
    })?;
    s.apply_overrides(options.iter().map(String::as_str))
        .map_err(|errs| {
            for e in errs {
                eprintln!("error: {e}");
            }
            ExitCode::from(2)
        })?;
    Ok(s)
}

fn cmd_compile(
    spec: &SpecArgs,
    emit: Emit,
    output: Option<&str>,
    options: &[String],
) -> Result<(), ExitCode> {
    let c = load(spec)?;
    let p = c.problem.as_ref().expect("no errors");
    let text = match emit {
        Emit::Ast => lmi_dsl::pretty::spec_to_text(&c.ast, &c.sources),
        Emit::Ir => lmi_dsl::pretty::problem_to_text(p),
        Emit::Conic | Emit::Sdpa => {
            let settings = settings_for(p, options)?;
            let compiled = lmi_solver::compile(p, &settings).map_err(|e| {
                eprintln!("error: {e}");
                ExitCode::from(4)
            })?;
            if matches!(emit, Emit::Conic) {
                lmi_solver::conic_to_text(p, &compiled)
            } else {
                let comment = format!("{} compiled by lmi {}", p.file, env!("CARGO_PKG_VERSION"));
                lmi_solver::export::to_sdpa(&compiled.conic, &comment)
            }
        }
    };
    lmi::write_atomic(output.unwrap_or("-"), &text).map_err(|e| {
        eprintln!("error: {e}");
        ExitCode::from(1)
    })
}

fn cmd_solve(a: &SolveArgs) -> ExitCode {
    let params = match params(&a.spec) {
        Ok(p) => p,
        Err(code) => return code,
    };
    let text = match read(&a.spec.file) {
        Ok(t) => t,
        Err(code) => return code,
    };
    let mut options = a.options.clone();
    if a.verbose {
        options.push("verbose=true".into());
    }
    let run = match pipeline::solve_text(&a.spec.file, &text, &params, &options) {
        Ok(r) => r,
        Err(RunFailure::Input(c)) => {
            show_diagnostics(&c, &a.spec);
            return ExitCode::from(1);
        }
        Err(RunFailure::Options(c, msgs)) => {
            show_diagnostics(&c, &a.spec);
            for m in msgs {
                eprintln!("error: {m}");
            }
            return ExitCode::from(1);
        }
        Err(RunFailure::Solver(c, msg)) => {
            show_diagnostics(&c, &a.spec);
            eprintln!("error: {msg}");
            return ExitCode::from(4);
        }
    };
    show_diagnostics(&run.compilation, &a.spec);
    let problem = run.compilation.problem.as_ref().expect("solved");
    // Conflicts are searched only for a proved infeasibility.
    let conflict = (run.outcome.infeasible_proved() && !a.no_explain)
        .then(|| lmi::explain::conflict(problem, &run.settings));
    let report = lmi::report::Report::new(&run, conflict);
    // With `--json -` stdout carries the JSON alone; the readable report goes to stderr.
    let json_on_stdout = a.json.as_deref() == Some("-");
    if !a.quiet && json_on_stdout {
        eprint!("{}", report.render_text());
    } else if !a.quiet {
        print!("{}", report.render_text());
    }
    if let Some(out) = &a.json
        && let Err(e) = lmi::write_atomic(out, &report.to_json())
    {
        eprintln!("error: {e}");
        return ExitCode::from(1);
    }
    ExitCode::from(report.exit_code as u8)
}

fn cmd_bisect(a: &BisectArgs) -> ExitCode {
    let params = match params(&a.spec) {
        Ok(p) => p,
        Err(code) => return code,
    };
    let text = match read(&a.spec.file) {
        Ok(t) => t,
        Err(code) => return code,
    };
    let range = a
        .range
        .split_once("..")
        .and_then(|(l, h)| Some((l.trim().parse::<f64>().ok()?, h.trim().parse::<f64>().ok()?)));
    let Some((lo, hi)) = range.filter(|(l, h)| l.is_finite() && h.is_finite() && l != h) else {
        eprintln!(
            "error: `--range {}`: expected LO..HI with two different numbers, e.g. `--range 1..400`",
            a.range
        );
        return ExitCode::from(2);
    };
    // Parse once; check the spec (and that the param exists) once, with diagnostics.
    let model = lmi_dsl::Model::parse(&a.spec.file, &text);
    let c = model.compile(&params);
    show_diagnostics(&c, &a.spec);
    if c.has_errors() {
        return ExitCode::from(1);
    }
    let Some(value) = c.problem.as_ref().and_then(|p| p.params.get(&a.param)) else {
        eprintln!("error: `{}` is not a param of `{}`", a.param, a.spec.file);
        return ExitCode::from(1);
    };
    if value.rows * value.cols != 1 {
        eprintln!(
            "error: `{}` is {}x{}: only a scalar param can be bisected",
            a.param, value.rows, value.cols
        );
        return ExitCode::from(1);
    }
    match lmi::bisect::bisect(&lmi::bisect::BisectRequest {
        model: &model,
        params: &params,
        param: &a.param,
        lo,
        hi,
        tol: a.tol,
        options: &a.options,
        explain: !a.no_explain,
        boundary: match a.boundary {
            BoundaryArg::Certified => lmi::bisect::Boundary::Certified,
            BoundaryArg::Verified => lmi::bisect::Boundary::Verified,
        },
    }) {
        Ok(b) => {
            let report = lmi::bisect::BisectReport::new(&a.spec.file, &b);
            if a.json.as_deref() == Some("-") {
                eprint!("{}", lmi::bisect::report_text(&b));
            } else {
                print!("{}", lmi::bisect::report_text(&b));
            }
            if let Some(out) = &a.json
                && let Err(e) = lmi::write_atomic(out, &report.to_json())
            {
                eprintln!("error: {e}");
                return ExitCode::from(1);
            }
            ExitCode::from(report.exit_code as u8)
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
    }
}

fn cmd_simulate(a: &SimulateArgs) -> ExitCode {
    let params = match params(&a.spec) {
        Ok(p) => p,
        Err(code) => return code,
    };
    let text = match read(&a.spec.file) {
        Ok(t) => t,
        Err(code) => return code,
    };
    let run = match pipeline::solve_text(&a.spec.file, &text, &params, &a.options) {
        Ok(r) => r,
        Err(RunFailure::Input(c)) | Err(RunFailure::Options(c, _)) => {
            show_diagnostics(&c, &a.spec);
            return ExitCode::from(1);
        }
        Err(RunFailure::Solver(c, m)) => {
            show_diagnostics(&c, &a.spec);
            eprintln!("error: {m}");
            return ExitCode::from(4);
        }
    };
    let code = run.exit_code();
    if code != 0 && !a.unverified {
        eprintln!(
            "error: `{}` did not give a verified controller (exit code {code} of `lmi solve`); \
             run `lmi solve` for the report, or pass `--unverified` to simulate anyway",
            a.spec.file
        );
        return ExitCode::from(code as u8);
    }
    if code != 0 {
        eprintln!("warning: simulating a controller that is NOT verified");
    }
    let given = match &a.sim.params {
        Some(p) => match gms_sim::GmsParams::from_json_file(p) {
            Ok(g) => Some(g),
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::from(1);
            }
        },
        None => None,
    };
    let (design, plant) = match (
        lmi::simulate::design(&run),
        lmi::simulate::plant(&run, given),
    ) {
        (Ok(d), Ok(p)) => (d, p),
        (Err(e), _) | (_, Err(e)) => {
            eprintln!("error: {e}");
            return ExitCode::from(1);
        }
    };
    eprintln!(
        "controller from `{}`: kappa = {}, Dc = {:?}",
        a.spec.file,
        lmi_dsl::numfmt::fmt_value(design.kappa),
        design.dc.as_slice()
    );
    match gms_sim::cli::run_simulate_with(&a.sim, &design, &plant) {
        Ok(report) => {
            print!("{report}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.cmd {
        Cmd::Check(a) => match load(&a) {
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
        } => match cmd_compile(&spec, emit, output.as_deref(), &options) {
            Ok(()) => ExitCode::SUCCESS,
            Err(code) => code,
        },
        Cmd::Solve(a) => cmd_solve(&a),
        Cmd::Bisect(a) => cmd_bisect(&a),
        Cmd::Simulate(a) => cmd_simulate(&a),
        Cmd::Schema { of } => {
            print!(
                "{}",
                match of {
                    SchemaOf::Report => lmi::report::schema(),
                    SchemaOf::Bisect => lmi::bisect::schema(),
                }
            );
            ExitCode::SUCCESS
        }
        Cmd::Friction(a) => match gms_sim::cli::run_friction(&a) {
            Ok(report) => {
                eprintln!("{report}");
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::from(1)
            }
        },
    }
}
