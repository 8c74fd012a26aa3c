//! `lmi solve FILE`: solve, verify, recover and check controllers, and report
//! ([`lmi::report::Report`], text and `--json`).

use std::process::ExitCode;

use lmi::pipeline::{self, RunFailure};

use super::{input, show_diagnostics};
use crate::SolveArgs;

pub fn cmd_solve(a: &SolveArgs) -> ExitCode {
    if let Err(code) = super::check_options(&a.options) {
        return code;
    }
    let (params, text) = match input(&a.spec) {
        Ok(x) => x,
        Err(code) => return code,
    };
    if let Some(Err(e)) = a.json.as_deref().map(lmi::check_output_path) {
        return e.report();
    }
    #[cfg(feature = "plots")]
    if let Some(Err(e)) = a.plots.as_deref().map(lmi::plots::check_dir) {
        return e.report();
    }
    let options = a.options.clone();
    let activity = lmi::progress::Activity::start("solving", !a.quiet);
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
            // The JSON report still comes, with status `failed` and the error.
            if let Some(out) = &a.json {
                let report = lmi::report::Report::failed(
                    &a.spec.file,
                    &msg,
                    lmi::pipeline::StageTimes::default(),
                );
                if let Err(e) = lmi::write_atomic(out, &report.to_json()) {
                    return e.report();
                }
            }
            return ExitCode::from(4);
        }
    };
    show_diagnostics(&run.compilation, &a.spec);
    let problem = run.compilation.problem.as_ref().expect("solved");
    // Conflicts are searched only for a proved infeasibility.
    let conflict = (run.outcome.infeasible_proved() && !a.no_explain).then(|| {
        lmi::progress::say("infeasible: searching for the conflicting constraints");
        lmi::explain::conflict(problem, &run.settings)
    });
    drop(activity);
    let report = lmi::report::Report::new(&run, conflict);
    // With `--json -` stdout carries the JSON alone; the readable report goes to stderr.
    let json_on_stdout = a.json.as_deref() == Some("-");
    if !a.quiet && json_on_stdout {
        eprint!("{}", report.render_text(a.verbose));
    } else if !a.quiet {
        if let Err(e) = lmi::write_stdout(&report.render_text(a.verbose)) {
            return e.report();
        }
    }
    if let Some(out) = &a.json
        && let Err(e) = lmi::write_atomic(out, &report.to_json())
    {
        return e.report();
    }
    #[cfg(feature = "plots")]
    if let Some(dir) = &a.plots
        && let Err(e) =
            lmi::plots::write_plots(&a.spec.file, &text, &params, &options, &run, dir, a.quiet)
    {
        return e.report();
    }
    ExitCode::from(report.exit_code as u8)
}
