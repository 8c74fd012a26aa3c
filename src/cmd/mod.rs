//! The commands of the `lmi` binary, one module each, and what they share: reading
//! the spec and its params, rendering diagnostics at the edge, solver settings.

pub mod bisect;
pub mod compile;
#[cfg(feature = "simulate")]
pub mod simulate;
pub mod solve;

use std::io::IsTerminal;
use std::process::ExitCode;

use lmi_dsl::diagnostics::{self, RenderStyle};

use crate::{Color, SpecArgs};

pub fn style(c: Color) -> RenderStyle {
    match c {
        Color::Always => RenderStyle::Color,
        Color::Never => RenderStyle::Plain,
        Color::Auto if std::io::stderr().is_terminal() => RenderStyle::Color,
        Color::Auto => RenderStyle::Plain,
    }
}

pub fn params(a: &SpecArgs) -> Result<Vec<lmi_dsl::ParamSource>, ExitCode> {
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

/// The spec's params (`--data`, `--set`) and its text; `Err` is the exit code.
pub fn input(a: &SpecArgs) -> Result<(Vec<lmi_dsl::ParamSource>, String), ExitCode> {
    Ok((params(a)?, read(&a.file)?))
}

pub fn read(path: &str) -> Result<String, ExitCode> {
    lmi::read_input(path, "spec", lmi::MAX_SPEC_BYTES).map_err(|e| {
        eprintln!("error: {e}");
        ExitCode::from(1)
    })
}

pub fn show_diagnostics(c: &lmi_dsl::Compilation, a: &SpecArgs) {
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

/// The command line's `--option`s checked before any work, by the options table's one
/// rule (unknown names, bad values): `Err` (exit 2, a usage error) with every message.
pub fn check_options(options: &[String]) -> Result<(), ExitCode> {
    lmi_solver::SolverSettings::default()
        .apply_overrides(options.iter().map(String::as_str))
        .map_err(|errs| {
            for e in errs {
                eprintln!("error: {e}");
            }
            ExitCode::from(2)
        })
}

/// Compile the spec and print its diagnostics; `Err` (exit 1) when there were errors.
/// `options` are the command line's `--option`s (their limit options apply here).
pub fn load(a: &SpecArgs, options: &[String]) -> Result<lmi_dsl::Compilation, ExitCode> {
    let params = params(a)?;
    let text = read(&a.file)?;
    let c = lmi_dsl::Model::parse(&a.file, &text)
        .with_limit_overrides(lmi::pipeline::limit_overrides(options))
        .compile(&params);
    show_diagnostics(&c, a);
    if c.has_errors() {
        return Err(ExitCode::from(1));
    }
    Ok(c)
}

pub fn settings_for(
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
