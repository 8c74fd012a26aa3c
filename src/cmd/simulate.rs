//! `lmi simulate FILE` and `lmi friction`: the GMS servo with its verified controller,
//! and the friction model alone (feature `simulate`).

use std::process::ExitCode;

use lmi::pipeline::{self, RunFailure};

use super::{input, show_diagnostics};
use crate::SimulateCmdArgs;

pub fn cmd_simulate(a: &SimulateCmdArgs) -> ExitCode {
    if let Err(code) = super::check_options(&a.options) {
        return code;
    }
    // The standalone simulator's design file means nothing here: the design is the
    // solved spec's. Refused rather than silently ignored.
    if let Some(d) = &a.sim.design {
        eprintln!(
            "error: `--design {d}` cannot be combined with a spec: `lmi simulate {}` simulates the design it solves (give the spec or the design, not both)",
            a.spec.file
        );
        return ExitCode::from(2);
    }
    let (params, text) = match input(&a.spec) {
        Ok(x) => x,
        Err(code) => return code,
    };
    // The simulation is of the GMS servo only: a spec without its params and synths is
    // refused before the solve, with what is missing (not after it, as a bare
    // "no param `m`" behind an unrelated verification verdict).
    let model = lmi_dsl::Model::parse(&a.spec.file, &text)
        .with_limit_overrides(pipeline::limit_overrides(&a.options));
    let compiled = model.compile(&params);
    if let Some(problem) = compiled.problem.as_ref() {
        let gaps = lmi::simulate::servo_spec_gaps(problem);
        if !gaps.is_empty() {
            eprintln!(
                "error: `{}` is not a GMS servo spec (`lmi simulate` simulates the GMS friction servo only): {}",
                a.spec.file,
                gaps.join("; ")
            );
            eprintln!("  = note: it needs {}", lmi::simulate::SERVO_NEEDS);
            eprintln!(
                "  = help: `lmi solve {}` solves and checks any spec; `lmi simulate` is the GMS friction servo simulation",
                a.spec.file
            );
            return ExitCode::from(2);
        }
    }
    drop(compiled);
    let run = match pipeline::solve_model(&model, &params, &a.options) {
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
            if let Err(e) = lmi::write_stdout(&report.to_string()) {
                return e.report();
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
    }
}

pub fn cmd_friction(a: &gms_sim::cli::FrictionArgs) -> ExitCode {
    match gms_sim::cli::run_friction(a) {
        Ok(report) => {
            eprintln!("{report}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
    }
}
