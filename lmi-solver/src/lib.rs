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

/// The pure-Rust BLAS/LAPACK provider (the `lmi-lapack` crate).
#[cfg(feature = "pure-rust-lapack")]
pub use lmi_lapack as lapack;

pub mod certificate;
pub mod compile;
pub mod conic;
pub mod duals;
pub mod eliminate;
pub mod export;
pub mod multipliers;
pub mod proof;
pub mod reduce;
pub mod report;
pub mod retrieve;
pub mod scale;
pub mod solve;
pub mod strategy;
pub mod svec;
pub mod text;
pub mod verify;

use std::time::Instant;

use lmi_ir::ir::LmiProblem;

pub use compile::{CompileError, Compiled, compile};
pub use duals::{ConstraintDualReport, DualValues, constraint_duals};
pub use report::{SolveSection, exit_code, report_text};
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
/// ([`multipliers::equality_multipliers`]). Unchanged when nothing was eliminated or the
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
    let Some(mut z) = multipliers::map_multipliers(compiled, &kept, &raw.z) else {
        return;
    };
    multipliers::equality_multipliers(&kept, elim, Some(&kept.conic.q), &mut z);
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

/// The first-order objective gain (relative) of a margin in the design's own units
/// above which [`run`] re-solves with it.
pub const REMARGIN_GAIN: f64 = 1e-4;

/// How far the coefficient-based margin `μ·dᵢ` must exceed the same margin measured
/// in the design's own units (`dᵢ` = the size of the entry's terms at the point) on a
/// near-active strict LMI before [`run`] re-solves with `D` from the point.
pub const REMARGIN_RATIO: f64 = 10.0;

/// compile → solve → retrieve → verify (by [`strategy`]: scaling passes, fallback,
/// centring), with timings per stage summed over the attempts.
///
/// The margin `μ·D` of strict LMIs takes `D` from the coefficients, which misjudge
/// the units of unknowns whose scale is free (a Lyapunov multiplier of size 1e-5
/// under a coefficient of 20 gets a margin of 6 % of its entries). When the margin in
/// the design's own entry sizes would gain objective ([`margin_reference`]), the
/// problem is solved again with `D` from that design's point
/// ([`SolverSettings::margin_point`]), one attempt per scaling that found points of
/// the first run (at most [`REMARGIN_TRIES`], until one is verified and optimal), and
/// the better verified answer is reported (the first on a tie). Both are proved
/// against the strict LMIs themselves; only the robustness margin differs, and the
/// attempt lines say which `D` was used.
pub fn run(problem: &LmiProblem, settings: &SolverSettings) -> Result<Outcome, RunError> {
    let (mut best, scalings) = run_once(problem, settings, None)?;
    let Some(again) = margin_reference(problem, &best, settings) else {
        return Ok(best);
    };
    // The scalings that found points of this problem: the reported answer's first,
    // then the other scaled passes, latest first, then the units of the point that
    // set D; with `scaling = none`, the unscaled problem only.
    let chosen = best.strategy.chosen;
    let at_point = (settings.scaling != solve::ScalingMode::None)
        .then(|| point_scaling(problem, &best))
        .flatten();
    let mut order: Vec<(strategy::Pass, Option<&scale::Scaling>)> = Vec::new();
    if settings.scaling == solve::ScalingMode::None {
        order.push((strategy::Pass::Unscaled, None));
    } else {
        let known = (std::iter::once(chosen).chain((0..scalings.len()).rev()))
            .filter_map(|k| scalings.get(k).and_then(Option::as_ref))
            .map(|(pass, sc)| (*pass, sc))
            .chain(at_point.as_ref().map(|sc| (strategy::Pass::Solution, sc)));
        for (pass, sc) in known {
            if !order.iter().any(|o| o.1 == Some(sc)) {
                order.push((pass, Some(sc)));
            }
        }
    }
    let from = chosen;
    let offset = best.strategy.attempts.len();
    for (pass, sc) in order.into_iter().take(REMARGIN_TRIES) {
        let Ok((second, _)) = run_once(problem, &again, Some((pass, sc))) else {
            continue;
        };
        let done = second.verified() && second.strategy.chosen().optimal();
        let consistent = self_consistent(problem, &again, &second);
        best = merge_remargin(best, second, consistent, offset, from);
        if done {
            break;
        }
    }
    Ok(best)
}

/// The solution pass's scaling in the units of `outcome`'s point.
fn point_scaling(problem: &LmiProblem, outcome: &Outcome) -> Option<scale::Scaling> {
    let x = &outcome.solution.as_ref()?.x;
    let compiled = &outcome.compiled;
    let xr: Vec<f64> = compiled.elimination.columns.iter().map(|&v| x[v]).collect();
    let data = scale::equilibrate(&compiled.conic, true);
    Some(strategy::solution_scaling(problem, compiled, &xr, &data))
}

/// At most this many scalings are tried by [`run`]'s re-solve with `D` from the point.
pub const REMARGIN_TRIES: usize = 4;

/// The settings of the re-solve with `D` from the point of `outcome` (see [`run`]),
/// when the coefficient `D` costs objective there. `None` when the outcome has no
/// point, when centring was asked for, when a verified feasibility answer needs no
/// better objective, or when the margin in the point's units would not gain:
/// - with the solver's multipliers of the problem itself at hand, the first-order
///   gain `zᵀ(b' − b)` of the looser margin must exceed [`REMARGIN_GAIN`] of the
///   objective (`b' − b = μ·(d − d')` on the diagonal rows of strict LMIs);
/// - otherwise (a verified design from the margin problem or the bisection) some
///   near-active strict LMI's coefficient margin must be [`REMARGIN_RATIO`] times its
///   margin in the point's units.
fn margin_reference(
    problem: &LmiProblem,
    outcome: &Outcome,
    settings: &SolverSettings,
) -> Option<SolverSettings> {
    // Centring maximises the margins near the optimum: a re-solve without it would
    // undo what was asked for.
    if settings.margin_point.is_some()
        || settings.centre > 0.0
        || (problem.objective.is_none() && outcome.verified())
    {
        return None;
    }
    let x = &outcome.solution.as_ref()?.x;
    let again = SolverSettings {
        margin_point: Some(std::sync::Arc::new(x.clone())),
        ..settings.clone()
    };
    let raw = &outcome.raw;
    let conic = &outcome.compiled.conic;
    let own_duals = raw.z.len() == conic.n_rows()
        && raw.status.class() == solve::StatusClass::Solved
        && matches!(
            outcome.strategy.chosen().pass,
            strategy::Pass::Data | strategy::Pass::Solution | strategy::Pass::Unscaled
        );
    if own_duals {
        let re = compile(problem, &again).ok()?;
        if re.conic.b.len() != conic.b.len() {
            return None;
        }
        let gain: f64 = re
            .conic
            .b
            .iter()
            .zip(&conic.b)
            .zip(&raw.z)
            .map(|((b1, b0), z)| z * (b1 - b0))
            .sum();
        return (gain > REMARGIN_GAIN * raw.obj_primal.abs().max(f64::MIN_POSITIVE))
            .then_some(again);
    }
    // Without the problem's own multipliers, only a verified design is worth the
    // re-solves (a failed run's point says little about the units of a solution).
    if !outcome.verified() {
        return None;
    }
    let checks = &outcome.verification.as_ref()?.constraints;
    let off = checks.iter().any(|chk| {
        let verify::Evidence::Lmi {
            min_eig,
            margin: Some(mu),
            ..
        } = chk.evidence
        else {
            return false;
        };
        let Some(c) = problem.constraints.get(chk.index) else {
            return false;
        };
        // Near-active: the margin binds (NaN is not near-active).
        mu > 0.0
            && min_eig <= REMARGIN_RATIO * mu
            && (0..c.matrix.rows.min(c.matrix.cols)).any(|i| {
                let e = c.matrix.get(i, i);
                compile::margin_scale(e) >= REMARGIN_RATIO * compile::margin_d(e, &again)
            })
    });
    off.then_some(again)
}

/// Whether the re-solve's design keeps the units that set its `D`: every diagonal
/// entry of a strict LMI is at least `1/`[`REMARGIN_RATIO`] of its `dᵢ` in size (terms
/// at the new point). When the objective pushes an entry towards zero, the new
/// design's entries shrink with the margin (minimise x with 1e10·x > 0: x = μ at
/// coefficient D, μ² at D from that point, and so on): D in the design's units then
/// chases its own scale, and the re-solve is not used.
fn self_consistent(problem: &LmiProblem, again: &SolverSettings, next: &Outcome) -> bool {
    let Some(sol) = &next.solution else {
        return false;
    };
    let at_next = SolverSettings {
        margin_point: Some(std::sync::Arc::new(sol.x.clone())),
        ..again.clone()
    };
    problem
        .constraints
        .iter()
        .filter(|c| c.strict && c.is_lmi())
        .all(|c| {
            (0..c.matrix.rows.min(c.matrix.cols)).all(|i| {
                let e = c.matrix.get(i, i);
                compile::margin_d(e, &at_next) * REMARGIN_RATIO >= compile::margin_d(e, again)
            })
        })
}

/// `acc` with the attempt of a re-solve with `D` from the point ([`run`]) appended;
/// the re-solve's answer is reported when it is [`self_consistent`], verified, and its
/// objective is strictly better (or the answer so far did not verify). `offset`: the first re-solve
/// attempt; `from`: the attempt whose point set `D`.
fn merge_remargin(
    acc: Outcome,
    next: Outcome,
    consistent: bool,
    offset: usize,
    from: usize,
) -> Outcome {
    let better = consistent
        && next.verified()
        && (!acc.verified() || next.raw.obj_primal < acc.raw.obj_primal);
    let timings = Timings {
        compile_s: acc.timings.compile_s + next.timings.compile_s,
        solve_s: acc.timings.solve_s + next.timings.solve_s,
        retrieve_s: acc.timings.retrieve_s + next.timings.retrieve_s,
        verify_s: acc.timings.verify_s + next.timings.verify_s,
    };
    let mut attempts = acc.strategy.attempts.clone();
    attempts.extend(next.strategy.attempts.iter().cloned());
    let (mut out, chosen) = if better {
        let c = acc.strategy.attempts.len() + next.strategy.chosen;
        (next, c)
    } else {
        let c = acc.strategy.chosen;
        (acc, c)
    };
    out.strategy.attempts = attempts;
    out.strategy.chosen = chosen;
    out.strategy.remargin = Some((offset, from));
    out.timings = timings;
    out
}

/// One compile and solve: by the whole strategy, or (`Some((pass, scaling))`) by one
/// attempt in that scaling. Returns the outcome and the pass and scaling of each
/// attempt.
fn run_once(
    problem: &LmiProblem,
    settings: &SolverSettings,
    scaling: Option<(strategy::Pass, Option<&scale::Scaling>)>,
) -> Result<(Outcome, Vec<strategy::PassScaling>), RunError> {
    let t = Instant::now();
    let compiled = compile(problem, settings).map_err(RunError::Compile)?;
    let compile_s = t.elapsed().as_secs_f64();

    let chosen = match scaling {
        Some((pass, sc)) => strategy::solve_in_scaling(problem, &compiled, settings, pass, sc),
        None => strategy::solve_with_strategy(problem, &compiled, settings),
    }
    .map_err(RunError::Solve)?;
    let strategy::Chosen {
        raw,
        solution,
        verification,
        certificate_check,
        strategy,
        scalings,
        times: [solve_s, retrieve_s, mut verify_s],
    } = chosen;
    let t = Instant::now();
    let mut solution = solution;
    if let Some(sol) = solution.as_mut() {
        restore_equality_duals(problem, &compiled, &raw, settings, sol);
    }
    verify_s += t.elapsed().as_secs_f64();

    Ok((
        Outcome {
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
        },
        scalings,
    ))
}
