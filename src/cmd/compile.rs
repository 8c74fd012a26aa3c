//! `lmi compile FILE --emit ast|ir|conic|sdpa` (and `lmi check`): a stage as text.

use std::process::ExitCode;

use super::{load, settings_for};
use crate::{Emit, SpecArgs};

pub fn cmd_compile(
    spec: &SpecArgs,
    emit: Emit,
    output: Option<&str>,
    options: &[String],
) -> Result<(), ExitCode> {
    super::check_options(options)?;
    if let Some(out) = output {
        lmi::check_output_path(out).map_err(|e| e.report())?;
    }
    let c = load(spec, options)?;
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
    lmi::write_atomic(output.unwrap_or("-"), &text).map_err(|e| e.report())
}
