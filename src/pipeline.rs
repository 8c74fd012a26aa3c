//! The whole pipeline for one spec: parse → elaborate → compile → solve → retrieve →
//! verify (→ recover and check controllers), with the wall-clock time of each stage.
//! Used by `lmi solve`, `lmi bisect`, `lmi simulate` and the integration tests.

use std::time::Instant;

use lmi_dsl::diagnostics::Diagnostic;
use lmi_dsl::{Compilation, Model, ParamSource};
use lmi_solver::report::Status;
use lmi_solver::{Outcome, SolverSettings};

/// Seconds per stage of a [`solve_text`] run.
#[derive(
    Clone,
    Copy,
    Debug,
    Default,
    PartialEq,
    serde::Serialize,
    serde::Deserialize,
    schemars::JsonSchema,
)]
pub struct StageTimes {
    /// Parse, desugar, resolve and elaborate (the language crate's `compile`).
    pub front_s: f64,
    /// IR to conic form (summed over the solver's attempts, as are the next three).
    pub compile_s: f64,
    pub solve_s: f64,
    pub retrieve_s: f64,
    pub verify_s: f64,
    /// Controller recovery and the checks in original coordinates.
    pub recover_s: f64,
    pub total_s: f64,
}

/// What a run produced.
pub struct Run {
    pub compilation: Compilation,
    pub settings: SolverSettings,
    pub outcome: Outcome,
    /// Controllers recovered from a solution and checked in original coordinates
    /// (empty when the spec has no `synth` or there is no solution).
    pub controllers: crate::controller::ControllerReport,
    pub times: StageTimes,
}

impl Run {
    /// The verdict of the run, decided here and nowhere else: the solve's [`Status`],
    /// turned into `controller_not_verified` when the point verified but a recovered
    /// controller did not. The report ([`crate::report::Report`]) and the exit code
    /// follow from it.
    pub fn status(&self) -> Status {
        match lmi_solver::report::status_of(&self.outcome) {
            Status::Solved if !self.controllers.verified() => Status::ControllerNotVerified,
            s => s,
        }
    }

    /// The exit code of [`Run::status`]: 0 only when the solution is verified and so
    /// are the recovered controllers.
    pub fn exit_code(&self) -> i32 {
        self.status().exit_code()
    }
}

/// Why a run stopped before solving.
pub enum RunFailure {
    /// Errors in the spec or its params (exit code 1).
    Input(Box<Compilation>),
    /// Bad solver options (exit code 1).
    Options(Box<Compilation>, Vec<String>),
    /// The IR could not be compiled or the solver not set up (exit code 4).
    Solver(Box<Compilation>, String),
}

/// Compile and solve a spec text with its params and command-line option overrides.
pub fn solve_text(
    name: &str,
    text: &str,
    params: &[ParamSource],
    options: &[String],
) -> Result<Run, RunFailure> {
    let t0 = Instant::now();
    let model = Model::parse(name, text).with_limit_overrides(limit_overrides(options));
    solve_model_since(&model, params, options, t0)
}

/// The command line's values of the limit options (`--option max_unknowns=N`, …),
/// for [`Model::with_limit_overrides`]. A value that is not a valid count is left out
/// here and reported by the solver settings (exit 2).
pub fn limit_overrides(options: &[String]) -> lmi_dsl::elaborate::LimitOverrides {
    options
        .iter()
        .filter_map(|o| o.split_once('='))
        .filter(|(n, _)| lmi_ir::options::Limits::NAMES.contains(&n.trim()))
        .filter_map(|(n, v)| Some((n.trim().to_string(), v.trim().parse::<f64>().ok()?)))
        .collect()
}

/// [`solve_text`] on a spec parsed once ([`Model`]): what `lmi bisect` runs per probe.
pub fn solve_model(
    model: &Model,
    params: &[ParamSource],
    options: &[String],
) -> Result<Run, RunFailure> {
    solve_model_since(model, params, options, Instant::now())
}

/// [`solve_model`] with the front end's time counted from `t0` (which includes the
/// parse in [`solve_text`]).
fn solve_model_since(
    model: &Model,
    params: &[ParamSource],
    options: &[String],
    t0: Instant,
) -> Result<Run, RunFailure> {
    let compilation = model.compile(params);
    let front_s = t0.elapsed().as_secs_f64();
    let Some(problem) = compilation.problem.as_ref() else {
        return Err(RunFailure::Input(Box::new(compilation)));
    };
    let mut settings = match SolverSettings::from_options(&problem.options) {
        Ok(s) => s,
        Err(errs) => {
            let msgs = errs.iter().map(|e| e.to_string()).collect();
            return Err(RunFailure::Options(Box::new(compilation), msgs));
        }
    };
    if let Err(errs) = settings.apply_overrides(options.iter().map(String::as_str)) {
        let msgs = errs.iter().map(|e| e.to_string()).collect();
        return Err(RunFailure::Options(Box::new(compilation), msgs));
    }
    let outcome = match lmi_solver::run(problem, &settings) {
        Ok(o) => o,
        Err(e) => return Err(RunFailure::Solver(Box::new(compilation), e.to_string())),
    };
    let t = outcome.timings;
    let t1 = Instant::now();
    let controllers = match (&outcome.solution, outcome.status().has_primal_point()) {
        (Some(sol), true) if !problem.synths.is_empty() => {
            crate::progress::say("checking the recovered controllers");
            crate::controller::recover_and_check(model, params, problem, &sol.x, &settings)
        }
        _ => crate::controller::ControllerReport::default(),
    };
    let recover_s = t1.elapsed().as_secs_f64();
    let times = StageTimes {
        front_s,
        compile_s: t.compile_s,
        solve_s: t.solve_s,
        retrieve_s: t.retrieve_s,
        verify_s: t.verify_s,
        recover_s,
        total_s: t0.elapsed().as_secs_f64(),
    };
    Ok(Run {
        compilation,
        settings,
        outcome,
        controllers,
        times,
    })
}

/// The errors of a compilation, for callers that only need to know there were some.
pub fn errors(c: &Compilation) -> Vec<&Diagnostic> {
    c.diagnostics.iter().filter(|d| d.is_error()).collect()
}
