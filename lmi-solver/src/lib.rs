//! lmi-solver: the back half of the toolkit. Compiles lmi-dsl's IR to Clarabel's
//! conic form, solves, maps the solution back, verifies it independently and
//! reports.
//!
//! Pipeline, one public function per arrow:
//! ```text
//! LmiProblem ─compile─▶ Compiled ─solve─▶ RawSolution ─retrieve─▶ Solution
//!            (reduce)   (ConicProblem +                            │
//!                        Provenance)                  verify ◀─────┘
//!                                                       │
//!                                   Verification ─report─▶ text / JSON, exit code
//! ```
//! [`run`] chains them with timings per stage. See `README.md` for the module
//! map, the conventions and the report schema.

#[cfg(not(feature = "openblas"))]
pub mod lapack;

pub mod certificate;
pub mod compile;
pub mod conic;
pub mod eliminate;
pub mod export;
pub mod proof;
pub mod reduce;
pub mod report;
pub mod retrieve;
pub mod scale;
pub mod solve;
pub mod strategy;
pub mod svec;
pub mod synthesis;
pub mod systems;
pub mod text;
pub mod verify;

#[cfg(test)]
mod builder;

use std::time::Instant;

use lmi_dsl::ir::LmiProblem;

pub use compile::{CompileError, Compiled, compile};
pub use report::{exit_code, report_json, report_text};
pub use retrieve::{Solution, retrieve};
pub use solve::{RawSolution, SolveError, SolverSettings, Status, solve};
pub use text::conic_to_text;
pub use verify::{Verdict, Verification, verify};

/// Wall-clock seconds spent in each stage of [`run`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Timings {
    pub compile_s: f64,
    pub solve_s: f64,
    pub retrieve_s: f64,
    pub verify_s: f64,
}

/// Everything [`run`] produced.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    pub compiled: Compiled,
    pub raw: RawSolution,
    /// Present when the solver returned a primal point (not for infeasible or
    /// unbounded problems, whose `raw` holds a certificate instead).
    pub solution: Option<Solution>,
    /// The check of `solution` against the original constraints.
    pub verification: Option<Verification>,
    /// The check of the solver's infeasibility/unboundedness certificate, if any: the
    /// exact one of [`certificate::certify`] (the strategy's screening is replaced).
    pub certificate_check: Option<certificate::CertificateCheck>,
    /// The scaling passes, fallbacks and centring that produced `raw`.
    pub strategy: strategy::Strategy,
    pub timings: Timings,
}

impl Outcome {
    pub fn status(&self) -> Status {
        self.raw.status
    }

    /// True when the solver says solved and the verification agrees.
    pub fn verified(&self) -> bool {
        self.verification.as_ref().is_some_and(|v| v.verified)
    }

    /// True when infeasibility is proved: the solver says infeasible and its certificate
    /// was checked exactly ([`certificate::Claim::Infeasible`]). The only outcome that
    /// may be trusted as "infeasible" (exit code 3, conflicts, bisection ends).
    pub fn infeasible_proved(&self) -> bool {
        self.status().class() == solve::StatusClass::Infeasible
            && self.certificate_check.as_ref().is_some_and(|c| c.valid)
    }
}

/// The duals of equalities that were eliminated before the solve: the solution's duals
/// are rebuilt on the problem compiled without elimination, the equality multipliers
/// solved from stationarity on the elimination's pivot block
/// ([`eliminate::equality_multipliers`]). Unchanged when nothing was eliminated or the
/// map does not apply.
fn restore_equality_duals(
    problem: &LmiProblem,
    compiled: &Compiled,
    raw: &RawSolution,
    settings: &SolverSettings,
    sol: &mut Solution,
) {
    let elim = &compiled.elimination;
    if elim.is_identity() || elim.inconsistency.is_some() || raw.z.len() != compiled.conic.n_rows()
    {
        return;
    }
    let kept_settings = SolverSettings {
        eliminate: false,
        ..settings.clone()
    };
    let Ok(kept) = compile(problem, &kept_settings) else {
        return;
    };
    let Some(mut z) = eliminate::map_multipliers(compiled, &kept, &raw.z) else {
        return;
    };
    eliminate::equality_multipliers(&kept, elim, Some(&kept.conic.q), &mut z);
    let mut kept_raw = raw.clone();
    kept_raw.x = sol.x.clone();
    kept_raw.z = z;
    sol.duals = retrieve(problem, &kept, &kept_raw).duals;
}

/// Why [`run`] produced no outcome at all (never because the problem is infeasible).
#[derive(Clone, Debug, PartialEq)]
pub enum RunError {
    Compile(CompileError),
    Solve(SolveError),
}

impl std::fmt::Display for RunError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RunError::Compile(e) => e.fmt(f),
            RunError::Solve(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for RunError {}

/// compile → solve → retrieve → verify (by [`strategy`]: scaling passes, fallback,
/// centring), with timings per stage summed over the attempts.
pub fn run(problem: &LmiProblem, settings: &SolverSettings) -> Result<Outcome, RunError> {
    let t = Instant::now();
    let compiled = compile(problem, settings).map_err(RunError::Compile)?;
    let compile_s = t.elapsed().as_secs_f64();

    let chosen =
        strategy::solve_with_strategy(problem, &compiled, settings).map_err(RunError::Solve)?;
    let strategy::Chosen {
        raw,
        solution,
        verification,
        certificate_check,
        strategy,
        times: [solve_s, retrieve_s, mut verify_s],
    } = chosen;
    let t = Instant::now();
    let mut solution = solution;
    if let Some(sol) = solution.as_mut() {
        restore_equality_duals(problem, &compiled, &raw, settings, sol);
    }
    verify_s += t.elapsed().as_secs_f64();

    Ok(Outcome {
        compiled,
        raw,
        solution,
        verification,
        certificate_check,
        strategy,
        timings: Timings {
            compile_s,
            solve_s,
            retrieve_s,
            verify_s,
        },
    })
}
