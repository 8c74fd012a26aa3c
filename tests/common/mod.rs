//! Helpers shared by the integration tests.
#![allow(dead_code)]

use lmi::pipeline::{self, Run, RunFailure};
use lmi_dsl::ParamSource;

pub fn root() -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

pub fn read(rel: &str) -> String {
    std::fs::read_to_string(root().join(rel)).unwrap_or_else(|e| panic!("{rel}: {e}"))
}

pub fn data(rel: &str, pointer: Option<&str>) -> ParamSource {
    ParamSource::Data {
        file: rel.to_string(),
        text: read(rel),
        pointer: pointer.map(str::to_string),
    }
}

pub fn set(name: &str, expr: &str) -> ParamSource {
    ParamSource::Set {
        name: name.into(),
        expr: expr.into(),
    }
}

/// Solve a spec file (relative to the repository root) with params and options.
pub fn solve(rel: &str, params: &[ParamSource], options: &[&str]) -> Run {
    let text = read(rel);
    let opts: Vec<String> = options.iter().map(|s| s.to_string()).collect();
    match pipeline::solve_text(rel, &text, params, &opts) {
        Ok(r) => r,
        Err(RunFailure::Input(c)) => panic!("{rel}: input errors: {:?}", c.diagnostics),
        Err(RunFailure::Options(_, m)) => panic!("{rel}: options: {m:?}"),
        Err(RunFailure::Solver(_, m)) => panic!("{rel}: solver: {m}"),
    }
}

pub fn objective(run: &Run) -> f64 {
    run.outcome
        .solution
        .as_ref()
        .and_then(|s| s.objective)
        .expect("an objective value")
}

pub fn rel_err(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

/// The `reference` member of a bench instance.
pub fn instance_reference(rel: &str) -> serde_json::Value {
    let v: serde_json::Value = serde_json::from_str(&read(rel)).unwrap();
    v["reference"].clone()
}

/// Runs the `lmi` binary from the repository root: (exit code, stdout, stderr).
pub fn lmi(args: &[&str]) -> (i32, String, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_lmi"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("run lmi");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}
