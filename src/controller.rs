//! Stage "recover and check", the driver's part: lmi-control recovers the controllers
//! and checks them in original coordinates ([`lmi_control::check`], whose docs state
//! the method); this module gives it the spec to re-read (a parsed [`Model`] at the
//! run's params and point, as a [`Reread`]) and the analysis of the recovered
//! controllers, which re-reads the spec in [`Frame::Analysis`] and solves it, so needs
//! both the language and the solver.
//!
//! Input: the parsed model and params, the IR, the solution and the solver settings.
//! Output: [`ControllerReport`].

use lmi_control::check::{ANALYSIS_MARGIN_FACTOR, ANALYSIS_TRIES};
use lmi_dsl::ir::LmiProblem;
use lmi_dsl::synth::Frame;
use lmi_dsl::{Model, ParamSource, Reinterpreted, SynthValues};
use lmi_ir::reading::Reread;

pub use lmi_control::check::{
    Analysis, CAP, Check, ControllerReport, Recovered, SynthResult, Verdict, equality_verdict,
    lmi_verdict, relative_residual,
};

/// The spec re-read at fixed params and point (what the checks ask of the language).
pub(crate) struct AtPoint<'a> {
    pub(crate) model: &'a Model,
    pub(crate) params: &'a [ParamSource],
    pub(crate) x: &'a [f64],
}

impl Reread for AtPoint<'_> {
    fn reread(&self, synths: &[SynthValues], frame: Frame) -> Reinterpreted {
        self.model.reinterpret(self.params, self.x, synths, frame)
    }
}

/// The analysis of the recovered controller ([`Analysis`]); `None` when the spec has
/// no reading in the analysis frame or the solver fails outright.
fn analyse(
    model: &Model,
    params: &[ParamSource],
    x: &[f64],
    synths: &[SynthValues],
    settings: &lmi_solver::SolverSettings,
) -> Option<Analysis> {
    let (problem, missing) = model.analysis_problem(params, x, synths)?;
    if problem.constraints.is_empty() {
        return None;
    }
    // The design's active strict constraints hold with exactly its margin μ at an
    // optimum; the analysis proves strictness with μ/100, which any point at margin μ
    // satisfies with room to spare (a positive margin proves `≻ 0` all the same).
    // A design whose margins were taken in its own units (`lmi_solver::run`) can sit
    // far closer to the boundary than μ·D in coefficient units: when the analysis
    // finds no verified point, it is repeated with the margin divided by
    // ANALYSIS_MARGIN_FACTOR again, down to ANALYSIS_TRIES tries.
    let mut settings = settings.clone();
    settings.centre = 0.0;
    let mut attempts = 0;
    let mut last = None;
    for _ in 0..ANALYSIS_TRIES {
        settings.margin *= ANALYSIS_MARGIN_FACTOR;
        let Ok(outcome) = lmi_solver::run(&problem, &settings) else {
            break;
        };
        attempts += outcome.strategy.attempts.len();
        let verified = outcome.verified();
        last = Some((verified, lmi_solver::report::status_of(&outcome)));
        if verified || outcome.infeasible_proved() {
            break;
        }
    }
    let (verified, status) = last?;
    Some(Analysis {
        verified,
        status,
        constraints: problem.constraints.iter().map(|c| c.name.clone()).collect(),
        missing,
        attempts,
        margin: settings.margin,
    })
}

/// Recover every synth's controller at `x` and check everything in original
/// coordinates, with the analysis of the recovered controllers.
pub fn recover_and_check(
    model: &Model,
    params: &[ParamSource],
    p: &LmiProblem,
    x: &[f64],
    settings: &lmi_solver::SolverSettings,
) -> ControllerReport {
    let spec = AtPoint { model, params, x };
    lmi_control::check::recover_and_check(p, x, &spec, &|synths| {
        analyse(model, params, x, synths, settings)
    })
}
