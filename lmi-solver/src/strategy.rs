//! The solve strategy around [`crate::solve`]: which scaling the solver sees, what
//! happens when an answer does not verify, and the optional centring re-solve.
//!
//! Stage: original `&LmiProblem` + [`Compiled`] + settings → [`solve_with_strategy`]
//! → [`Chosen`] (a [`RawSolution`] in the coordinates of `compiled.conic`, its
//! retrieved [`Solution`] and [`Verification`], and a [`Strategy`] report).
//!
//! `scaling = auto` (the default):
//! 1. **data pass**: solve the problem scaled by [`scale::equilibrate`] (skipped
//!    when the data are already balanced: the scaling is the identity);
//! 2. when the answer has a primal point that does not verify: **solution pass**,
//!    the same problem in the units of that point ([`scale::from_solution`]);
//! 3. when every attempt so far stalled (`AlmostSolved`, `InsufficientProgress`,
//!    `NumericalError`, `MaxIterations`): the same scaled forms again, the solution
//!    pass first, with the duality-gap tolerances relaxed by [`RELAX_GAP`];
//! 4. when none is accepted: the **unscaled** problem (and, if it stalls, relaxed);
//! 5. when none is accepted and the problem has strict constraints: the **margin
//!    problem** ([`margin_problem`]: the objective dropped, the strict margin
//!    maximised, bounded by `t ≤ 1`). It is well posed where the original stalls near
//!    infeasibility: its point, when it verifies, is a feasible design (no optimality
//!    evidence for the user's objective); when it does not, its dual is checked
//!    exactly as a certificate of infeasibility (this is how the paper's GMS data,
//!    on which Clarabel stalls for `Λ = 1`, is proved infeasible);
//!    A verified margin point is then used once more (`scaling = auto` only): the
//!    original problem is solved
//!    in the units of that feasible interior point (a solution pass from it). At the
//!    GMS variant r = 400 this is the attempt that reaches a verified optimum, where
//!    every pass from the stalled iterates fails;
//! 6. when the best verified point is still not shown optimal: **bisection on the
//!    objective** ([`bisect_objective`]) over objective-bounded margin problems; the
//!    best verified probe is reported with the lowest bound that gave none, which is a
//!    search bound, not a proved lower bound (so no optimality is claimed).
//!
//! With centring requested (below), a verified margin point is only a fallback:
//! centring from the best attempt comes first (it stays within its allowance of the
//! best optimum found), and only when it yields no verified design are the margin
//! point and the bisection from it reported.
//!
//! Relaxed attempts: interior-point methods on badly conditioned LMIs often stall in
//! the last digits of the gap while the point is already feasible. The verification
//! is unchanged; the optimality check is held to the same relaxation (its tolerance
//! times [`RELAX_GAP`]), and the report shows the gap reached, so the optimality
//! actually obtained is visible.
//!
//! The first attempt that verifies and passes the optimality check in original units
//! ([`verify::check_optimality`]; a scaled solve meets its tolerances in scaled
//! units, which can hide a poor dual in the original ones), or that ends with a
//! valid infeasibility or unboundedness certificate, is taken; otherwise the best one by
//! [`Attempt::rank`]. Every attempt is verified against the ORIGINAL constraints,
//! never against the scaled data. `scaling = none` makes one unscaled attempt (and a
//! relaxed one if it stalls).
//!
//! Centring (`centre = τ > 0`, for a problem with an objective and strict
//! constraints whose solve returned a point, verified or not): the problem gets one more unknown
//! `t`, every strict cone becomes `M − (μ + t)·D ⪰ 0`, the objective is bounded by
//! `qᵀx ≤ f* + τ·max(1, |f*|)` (f* the user-sense optimum) and `t ≤ 1`, and `t` is
//! maximised. The centred point replaces a verified optimum when it verifies with
//! `t > 0`, an unverified one whenever it verifies; both objectives are reported.

use lmi_ir::ir::LmiProblem;

use crate::compile::Compiled;
use crate::conic::{Cone, ConicProblem};
use crate::retrieve::{Solution, retrieve};
use crate::scale::{self, Ranges, Scaling};
use crate::solve::{
    RawSolution, ScalingMode, SolveError, SolverSettings, Status, StatusClass, solve,
};
use crate::svec;
use crate::verify::{self, CertificateCheck, OptimalityCheck, Verdict, Verification};

/// Which form of the problem an attempt handed to the solver.
#[derive(
    Clone,
    Copy,
    Debug,
    PartialEq,
    Eq,
    Hash,
    serde::Serialize,
    serde::Deserialize,
    schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum Pass {
    /// Scaled by the data pass.
    Data,
    /// Scaled in the units of a first solution.
    Solution,
    /// As compiled.
    Unscaled,
    /// The margin problem (no objective, the strict margin maximised; see
    /// [`margin_problem`]), when no other attempt was accepted.
    Margin,
    /// Bisection on the objective over objective-bounded margin problems
    /// ([`centring_problem`]), when the best verified point is not shown optimal.
    Bisection,
}

impl Pass {
    /// Stable name for reports: `data`, `solution`, `unscaled`.
    pub fn as_str(self) -> &'static str {
        match self {
            Pass::Data => "data",
            Pass::Solution => "solution",
            Pass::Unscaled => "unscaled",
            Pass::Margin => "margin",
            Pass::Bisection => "bisection",
        }
    }
}

/// Factor by which a relaxed attempt loosens `tol_gap_abs` and `tol_gap_rel`.
pub const RELAX_GAP: f64 = 100.0;

/// One solve of the strategy and how its answer fared.
#[derive(Clone, Debug, PartialEq)]
pub struct Attempt {
    pub pass: Pass,
    /// Solved with the duality-gap tolerances relaxed by [`RELAX_GAP`].
    pub relaxed: bool,
    pub status: Status,
    pub iterations: u32,
    pub solve_time_s: f64,
    /// The answer verified against the original constraints.
    pub verified: bool,
    /// The weakest constraint verdict (`None`: no primal point).
    pub weakest: Option<Verdict>,
    /// The certificate check, for infeasible/unbounded answers.
    pub certificate_valid: Option<bool>,
    /// The optimality evidence in original units ([`verify::check_optimality`];
    /// `None`: no objective or no primal point).
    pub optimality: Option<OptimalityCheck>,
    /// `max|A|/min|A|` of the data the solver saw.
    pub a_ratio: f64,
    /// Smallest and largest variable factor and congruence factor (`None`: identity).
    pub dx_range: Option<(f64, f64)>,
    pub t_range: Option<(f64, f64)>,
    /// The margin pass: the largest extra margin `t` found (`M ⪰ (μ + t)·D`).
    pub margin_gain: Option<f64>,
    /// The bisection: `(probes, lowest bound without a verified point, user sense)`.
    pub bisection: Option<(usize, f64)>,
}

impl Attempt {
    /// The optimality evidence passed (or there is no objective), at the check's
    /// tolerance, times [`RELAX_GAP`] for relaxed attempts.
    pub fn optimal(&self) -> bool {
        let tol = self.optimality_tol();
        self.optimality.as_ref().is_none_or(|o| o.rel_gap <= tol)
    }

    /// The tolerance [`Attempt::optimal`] applies.
    pub fn optimality_tol(&self) -> f64 {
        verify::OPTIMALITY_REL_TOL * if self.relaxed { RELAX_GAP } else { 1.0 }
    }

    /// Ordering of attempts, best last: verified, then optimality evidence, then
    /// (among verified points) the lower objective, then a valid certificate, then the
    /// solver's class (solved before failed), then the smallest violation.
    pub fn rank(&self) -> (u8, u8, f64, u8, u8, f64) {
        // The margin problem's own status says nothing about the user's problem unless
        // its point verified or its dual proved infeasibility.
        let undecided_margin =
            self.pass == Pass::Margin && !self.verified && self.certificate_valid != Some(true);
        let class = match self.status.class() {
            _ if undecided_margin => 0,
            StatusClass::Solved => 2,
            StatusClass::Infeasible | StatusClass::Unbounded => 1,
            StatusClass::Failed => 0,
        };
        let by = match self.weakest {
            Some(Verdict::Violated { by }) if by.is_finite() => -by,
            Some(Verdict::Violated { .. }) => f64::NEG_INFINITY,
            Some(_) => 0.0,
            None => f64::NEG_INFINITY,
        };
        let lower = match &self.optimality {
            Some(o) if self.verified && o.primal.is_finite() => -o.primal,
            _ => 0.0,
        };
        (
            u8::from(self.verified),
            u8::from(self.verified && self.optimal()),
            lower,
            u8::from(self.certificate_valid == Some(true)),
            class,
            by,
        )
    }

    fn accept(&self) -> bool {
        (self.verified && self.optimal()) || self.certificate_valid == Some(true)
    }
}

/// The centring re-solve (see the module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct Centring {
    pub tau: f64,
    /// The optimum (user sense) before centring.
    pub optimum: f64,
    /// The centred design's objective (user sense).
    pub objective: f64,
    /// The relative margin gained by every strict constraint (`t`).
    pub margin_gain: f64,
    pub status: Status,
    pub iterations: u32,
    /// The centred point verified and replaced the optimum.
    pub adopted: bool,
    /// The optimum itself verified (when it did not, a verified centred point is
    /// adopted whatever its margin gain).
    pub optimum_verified: bool,
    /// Why centring was not applied, when it was not.
    pub skipped: Option<&'static str>,
}

/// What the strategy did, for the report.
#[derive(Clone, Debug, PartialEq)]
pub struct Strategy {
    pub mode: ScalingMode,
    /// Coefficient range of the compiled (unscaled) data.
    pub compiled_ranges: Ranges,
    pub attempts: Vec<Attempt>,
    /// Index into `attempts` of the answer that is reported.
    pub chosen: usize,
    pub centring: Option<Centring>,
    /// The re-solve with the margin's `D` from a first design's entry sizes
    /// ([`crate::run`]): `(index of its first attempt, the attempt whose point set D)`.
    pub remargin: Option<(usize, usize)>,
}

impl Strategy {
    pub fn chosen(&self) -> &Attempt {
        &self.attempts[self.chosen]
    }
}

/// The pass and scaling of an attempt of the problem itself (`None`: unscaled, or a
/// margin or bisection problem).
pub type PassScaling = Option<(Pass, Scaling)>;

/// The answer the strategy reports.
pub struct Chosen {
    pub raw: RawSolution,
    pub solution: Option<Solution>,
    pub verification: Option<Verification>,
    pub certificate_check: Option<CertificateCheck>,
    pub strategy: Strategy,
    /// The pass and scaling of each attempt, in the order of `strategy.attempts`
    /// (`None`: unscaled or not a scaling of the problem itself).
    pub scalings: Vec<PassScaling>,
    /// Wall-clock seconds over all attempts: scaling and solver calls, retrieval,
    /// verification (including certificate checks).
    pub times: [f64; 3],
}

struct Evaluated {
    raw: RawSolution,
    solution: Option<Solution>,
    verification: Option<Verification>,
    certificate_check: Option<CertificateCheck>,
    attempt: Attempt,
    times: [f64; 3],
    scaling: Option<Scaling>,
}

fn evaluate(
    problem: &LmiProblem,
    compiled: &Compiled,
    settings: &SolverSettings,
    pass: Pass,
    scaling: Option<&Scaling>,
    relaxed: bool,
) -> Result<Evaluated, SolveError> {
    let conic = &compiled.conic;
    let relaxed_settings;
    let solver_settings = if relaxed {
        let mut s = settings.clone();
        s.tol_gap_abs *= RELAX_GAP;
        s.tol_gap_rel *= RELAX_GAP;
        relaxed_settings = s;
        &relaxed_settings
    } else {
        settings
    };
    let t0 = std::time::Instant::now();
    let (raw, a_ratio) = match scaling {
        Some(sc) => {
            let scaled = sc.apply(conic);
            let a_ratio = Ranges::of(&scaled).a_ratio();
            (
                sc.unscale(conic, &solve(&scaled, solver_settings)?),
                a_ratio,
            )
        }
        None => (solve(conic, solver_settings)?, Ranges::of(conic).a_ratio()),
    };
    let solve_s = t0.elapsed().as_secs_f64();
    let t0 = std::time::Instant::now();
    let solution = raw
        .status
        .has_primal_point()
        .then(|| retrieve(problem, compiled, &raw));
    let retrieve_s = t0.elapsed().as_secs_f64();
    let t0 = std::time::Instant::now();
    let verification = solution.as_ref().map(|s| {
        let reported = problem
            .objective
            .as_ref()
            .map(|_| conic.obj_sign * raw.obj_primal + conic.obj_const);
        verify::verify(problem, &s.x, settings, reported)
    });
    // The exact check (not the floating-point screening): an attempt is accepted on a
    // certificate only when it proves infeasibility, so the attempt lines and the
    // final claim always agree.
    let certificate_check = crate::certificate::certify_compiled(problem, compiled, &raw, settings);
    let optimality = raw
        .status
        .has_primal_point()
        .then(|| verify::check_optimality(conic, &raw))
        .flatten();
    let verify_s = t0.elapsed().as_secs_f64();
    let (dx_range, t_range) = scaling.map_or((None, None), |s| s.factor_ranges());
    let attempt = Attempt {
        pass,
        relaxed,
        status: raw.status,
        iterations: raw.iterations,
        solve_time_s: raw.solve_time_s,
        verified: verification.as_ref().is_some_and(|v| v.verified),
        weakest: verification.as_ref().map(|v| v.verdict),
        certificate_valid: (!raw.status.has_primal_point())
            .then(|| certificate_check.as_ref().is_some_and(|c| c.valid)),
        optimality,
        a_ratio,
        dx_range,
        t_range,
        margin_gain: None,
        bisection: None,
    };
    Ok(Evaluated {
        raw,
        solution,
        verification,
        certificate_check,
        attempt,
        times: [solve_s, retrieve_s, verify_s],
        scaling: scaling.cloned(),
    })
}

/// When no attempt so far is accepted and every one stalled, re-runs the forms tried
/// so far that have no relaxed attempt yet (latest first) with relaxed gap tolerances,
/// until one is accepted (feasibility tolerance unchanged; the verification is the same).
fn relaxed_round(
    problem: &LmiProblem,
    compiled: &Compiled,
    settings: &SolverSettings,
    tried: &mut Vec<Evaluated>,
) -> Result<(), SolveError> {
    if tried.iter().any(|e| e.attempt.accept()) || !tried.iter().all(|e| stalled(e.raw.status)) {
        return Ok(());
    }
    let done: Vec<Pass> = tried
        .iter()
        .filter(|e| e.attempt.relaxed)
        .map(|e| e.attempt.pass)
        .collect();
    let forms: Vec<(Pass, Option<Scaling>)> = tried
        .iter()
        .rev()
        .filter(|e| !e.attempt.relaxed && !done.contains(&e.attempt.pass))
        .map(|e| (e.attempt.pass, e.scaling.clone()))
        .collect();
    for (pass, sc) in forms {
        tried.push(evaluate(
            problem,
            compiled,
            settings,
            pass,
            sc.as_ref(),
            true,
        )?);
        if tried.last().is_some_and(|e| e.attempt.accept()) {
            break;
        }
    }
    Ok(())
}

/// The solver stopped short of its tolerances without a verdict on feasibility.
fn stalled(s: Status) -> bool {
    matches!(
        s,
        Status::AlmostSolved
            | Status::InsufficientProgress
            | Status::NumericalError
            | Status::MaxIterations
    )
}

/// The solution pass's scaling of `compiled` in the units of `x` (a point in the
/// solver's columns), unknowns of one declaration sharing the floor
/// ([`scale::from_solution`]), `data` for unknowns that are zero.
pub fn solution_scaling(
    problem: &LmiProblem,
    compiled: &Compiled,
    x: &[f64],
    data: &Scaling,
) -> Scaling {
    let groups: Vec<usize> = compiled
        .elimination
        .columns
        .iter()
        .map(|&v| problem.scalars[v].decl)
        .collect();
    scale::from_solution(&compiled.conic, x, &groups, data)
}

/// Solves `compiled` by the strategy of the module docs.
pub fn solve_with_strategy(
    problem: &LmiProblem,
    compiled: &Compiled,
    settings: &SolverSettings,
) -> Result<Chosen, SolveError> {
    let conic = &compiled.conic;
    let mut tried: Vec<Evaluated> = Vec::new();
    let accepted = |tried: &[Evaluated]| tried.iter().any(|e| e.attempt.accept());
    if settings.scaling == ScalingMode::Auto {
        let data = scale::equilibrate(conic, true);
        if !data.is_identity() {
            tried.push(evaluate(
                problem,
                compiled,
                settings,
                Pass::Data,
                Some(&data),
                false,
            )?);
            let first = tried.last().expect("just pushed");
            let from = (!first.attempt.accept() && first.raw.status.has_primal_point())
                .then(|| first.raw.x.clone());
            if let Some(x) = from {
                let sol = solution_scaling(problem, compiled, &x, &data);
                if !sol.is_identity() && sol != data {
                    tried.push(evaluate(
                        problem,
                        compiled,
                        settings,
                        Pass::Solution,
                        Some(&sol),
                        false,
                    )?);
                }
            }
        }
    }
    // Every scaled form stalled short of its gap tolerance: the same forms again with
    // the gap tolerances relaxed, the later (solution) pass first.
    relaxed_round(problem, compiled, settings, &mut tried)?;
    if !accepted(&tried) {
        tried.push(evaluate(
            problem,
            compiled,
            settings,
            Pass::Unscaled,
            None,
            false,
        )?);
        relaxed_round(problem, compiled, settings, &mut tried)?;
    }
    // With centring requested, a verified margin point is only the fallback: centring
    // from the best (unverified) optimum comes first, and stays within its allowance
    // of that optimum, which the margin point's objective is not.
    let mut fallback = None;
    if !accepted(&tried) && compiled.provenance.cones.iter().any(|o| o.margin.is_some()) {
        let e = margin_pass(problem, compiled, settings)?;
        let centring_first = settings.centre > 0.0
            && e.attempt.certificate_valid != Some(true)
            && tried.iter().any(|t| t.raw.status.has_primal_point());
        if centring_first {
            fallback = Some(e);
        } else {
            tried.push(e);
        }
    }
    // The best verified point is not shown optimal: bisection on the objective (not
    // with centring, which has its own allowance).
    // A verified margin point: the original problem again in ITS units (a solution
    // pass from a feasible interior point rather than from a stalled iterate).
    if !accepted(&tried)
        && settings.scaling == ScalingMode::Auto
        && let Some(x) = tried
            .iter()
            .rev()
            .find(|e| e.attempt.pass == Pass::Margin && e.attempt.verified)
            .map(|e| e.raw.x.clone())
    {
        let sol = solution_scaling(problem, compiled, &x, &scale::equilibrate(conic, true));
        tried.push(evaluate(
            problem,
            compiled,
            settings,
            Pass::Solution,
            Some(&sol),
            false,
        )?);
    }
    let lo = tried
        .iter()
        .filter(|e| e.raw.status.has_primal_point() && e.raw.obj_primal.is_finite())
        .map(|e| e.raw.obj_primal)
        .fold(f64::INFINITY, f64::min);
    if problem.objective.is_some() && settings.centre == 0.0 && !accepted(&tried) {
        let best = tried
            .iter()
            .filter(|e| e.attempt.verified)
            .map(|e| e.raw.obj_primal)
            .fold(f64::INFINITY, f64::min);
        if best.is_finite() && lo < best {
            if let Some(e) = bisect_objective(problem, compiled, settings, lo, best)? {
                tried.push(e);
            }
        }
    }
    let chosen = match tried.iter().position(|e| e.attempt.accept()) {
        Some(k) => k,
        None => (0..tried.len())
            .max_by(|&a, &b| {
                tried[a]
                    .attempt
                    .rank()
                    .partial_cmp(&tried[b].attempt.rank())
                    .unwrap_or(std::cmp::Ordering::Equal)
            })
            .expect("at least one attempt"),
    };
    let attempts: Vec<Attempt> = tried.iter().map(|e| e.attempt.clone()).collect();
    let mut scalings: Vec<PassScaling> = tried
        .iter()
        .map(|e| match (e.attempt.pass, &e.scaling) {
            (p @ (Pass::Data | Pass::Solution), Some(sc)) => Some((p, sc.clone())),
            _ => None,
        })
        .collect();
    let mut times = [0.0; 3];
    for e in &tried {
        for (acc, t) in times.iter_mut().zip(e.times) {
            *acc += t;
        }
    }
    let best = tried.swap_remove(chosen);
    let chosen_scaling = best.scaling.clone();
    let mut out = Chosen {
        raw: best.raw,
        solution: best.solution,
        verification: best.verification,
        certificate_check: best.certificate_check,
        strategy: Strategy {
            mode: settings.scaling,
            compiled_ranges: Ranges::of(conic),
            attempts,
            chosen,
            centring: None,
            remargin: None,
        },
        scalings: Vec::new(),
        times,
    };
    if settings.centre > 0.0 {
        let relaxed = out.strategy.chosen().relaxed;
        centre(
            problem,
            compiled,
            settings,
            chosen_scaling,
            relaxed,
            &mut out,
        )?;
    }
    if let Some(e) = fallback {
        let adopt = !out.verification.as_ref().is_some_and(|v| v.verified) && e.attempt.verified;
        let mut chosen = vec![e];
        // Centring gave no verified design: the margin point, improved by the
        // bisection on the objective when it finds a better verified point.
        if adopt && problem.objective.is_some() && lo < chosen[0].raw.obj_primal {
            let hi = chosen[0].raw.obj_primal;
            if let Some(b) = bisect_objective(problem, compiled, settings, lo, hi)? {
                chosen.push(b);
            }
        }
        for e in chosen {
            out.strategy.attempts.push(e.attempt.clone());
            scalings.push(None);
            for (acc, t) in out.times.iter_mut().zip(e.times) {
                *acc += t;
            }
            if adopt {
                out.strategy.chosen = out.strategy.attempts.len() - 1;
                out.raw = e.raw;
                out.solution = e.solution;
                out.verification = e.verification;
                out.certificate_check = e.certificate_check;
            }
        }
    }
    out.scalings = scalings;
    let t0 = std::time::Instant::now();
    if let (Some(sol), Some(v)) = (&out.solution, &mut out.verification) {
        verify::prove(problem, &sol.x, sol.exact.as_ref(), settings, v);
    }
    out.times[2] += t0.elapsed().as_secs_f64();
    Ok(out)
}

/// One attempt of the same problem (under other margins) in the scaling `sc` of an
/// earlier answer, proved like the answer of [`solve_with_strategy`].
pub fn solve_in_scaling(
    problem: &LmiProblem,
    compiled: &Compiled,
    settings: &SolverSettings,
    pass: Pass,
    sc: Option<&Scaling>,
) -> Result<Chosen, SolveError> {
    let conic = &compiled.conic;
    let e = evaluate(problem, compiled, settings, pass, sc, false)?;
    let mut out = Chosen {
        strategy: Strategy {
            mode: settings.scaling,
            compiled_ranges: Ranges::of(conic),
            attempts: vec![e.attempt.clone()],
            chosen: 0,
            centring: None,
            remargin: None,
        },
        scalings: vec![e.scaling.map(|sc| (pass, sc))],
        times: e.times,
        raw: e.raw,
        solution: e.solution,
        verification: e.verification,
        certificate_check: e.certificate_check,
    };
    let t0 = std::time::Instant::now();
    if let (Some(sol), Some(v)) = (&out.solution, &mut out.verification) {
        verify::prove(problem, &sol.x, sol.exact.as_ref(), settings, v);
    }
    out.times[2] += t0.elapsed().as_secs_f64();
    Ok(out)
}

/// The centring problem of the module docs: unknowns `(x, t)`, objective `−t`.
pub fn centring_problem(conic: &ConicProblem, compiled: &Compiled, bound: f64) -> ConicProblem {
    margin_form(conic, compiled, Some(bound))
}

/// The margin problem: unknowns `(x, t)`, every strict cone `M − (μ + t)·D ⪰ 0`,
/// `t ≤ 1`, objective `−t` (the user's objective dropped). Always feasible when the
/// non-strict constraints are (`t → −∞`) and bounded (`t ≤ 1`), so an interior-point
/// method solves it where the original problem stalls. Its optimum `t* ≥ 0` gives a
/// point with the required margin; its dual at `t* < 0` cancels every `x` column and
/// puts weight `Σ dᵣzᵣ = 1` on the strict cones, which is a certificate of
/// infeasibility (checked exactly like any other, [`crate::certificate`]).
pub fn margin_problem(conic: &ConicProblem, compiled: &Compiled) -> ConicProblem {
    margin_form(conic, compiled, None)
}

fn margin_form(conic: &ConicProblem, compiled: &Compiled, bound: Option<f64>) -> ConicProblem {
    let n = conic.n_vars;
    let t = n;
    // The extra coefficient of `t` on every diagonal row of a strict cone: `+dᵢ`
    // (the slack is `b − A·(x, t)`, so the row's slack loses `t·dᵢ`).
    let mut extra: Vec<Option<f64>> = vec![None; conic.n_rows()];
    for origin in &compiled.provenance.cones {
        let Some(m) = &origin.margin else { continue };
        match origin.cone {
            Cone::Psd(_) => {
                for (k, r) in origin.rows.clone().enumerate() {
                    let (i, j) = svec::coord(k);
                    if i == j {
                        extra[r] = Some(m.d[i]);
                    }
                }
            }
            Cone::Nonneg(_) => {
                for (k, r) in origin.rows.clone().enumerate() {
                    extra[r] = Some(m.d[k.min(m.d.len() - 1)]);
                }
            }
            Cone::Zero(_) => {}
        }
    }
    let mut out = ConicProblem::new(n + 1);
    for (r, d) in extra.iter().enumerate() {
        let terms: Vec<(usize, f64)> = conic.row(r).chain(d.map(|d| (t, d))).collect();
        out.push_row(conic.b[r], terms);
    }
    // qᵀx ≤ bound and t ≤ 1.
    if let Some(bound) = bound {
        out.push_row(
            bound,
            conic
                .q
                .iter()
                .enumerate()
                .filter(|(_, q)| **q != 0.0)
                .map(|(k, &q)| (k, q)),
        );
    }
    out.push_row(1.0, [(t, 1.0)]);
    out.cones = conic.cones.clone();
    out.cones
        .push(Cone::Nonneg(1 + usize::from(bound.is_some())));
    out.q = vec![0.0; n + 1];
    out.q[t] = -1.0;
    out
}

/// The margin pass ([`margin_problem`]), as an attempt of the original problem: its
/// point (the first `n` unknowns) verified against the original constraints, or, when
/// it does not verify, its dual checked as a certificate of infeasibility. The point
/// carries no optimality evidence for the user's objective.
fn margin_pass(
    problem: &LmiProblem,
    compiled: &Compiled,
    settings: &SolverSettings,
) -> Result<Evaluated, SolveError> {
    let conic = &compiled.conic;
    let cp = margin_problem(conic, compiled);
    // Two scalings: the data pass's factors of the original problem with `t` sized to
    // its column (the margin scales dᵢ of different constraints can span many orders
    // of magnitude, which a fresh equilibration of the margin problem then spreads
    // over the other columns), and the equilibration of the margin problem itself.
    let mut first = None;
    for sc in [
        extended_for_margin(&scale::equilibrate(conic, true), &cp),
        scale::equilibrate(&cp, true),
    ] {
        let e = margin_attempt(problem, compiled, settings, &cp, &sc)?;
        if e.attempt.verified || e.attempt.certificate_valid == Some(true) {
            return Ok(e);
        }
        first.get_or_insert(e);
    }
    Ok(first.expect("two scalings tried"))
}

/// The data-pass scaling `sc` of the original problem extended to a margin problem
/// `cp` ([`margin_form`]: the original rows, then the bound row `qᵀx ≤ b` when there is
/// one, then `t ≤ 1`): `t` gets the power of two that brings its largest scaled
/// coefficient to 1, the bound row the power of two that brings `q` to 1, the row
/// `t ≤ 1` the inverse of `t`'s factor, and the objective `−t` is normalised.
fn extended_for_margin(sc: &Scaling, cp: &ConicProblem) -> Scaling {
    let mut sc = sc.clone();
    let (n, m) = (sc.dx.len(), sc.e.len());
    let tmax = (0..m)
        .flat_map(|r| cp.row(r).filter(|(c, _)| *c == n).map(move |(_, a)| (r, a)))
        .fold(0.0f64, |acc, (r, a)| acc.max((a * sc.e[r]).abs()));
    let dt = scale::pow2(1.0 / tmax.max(f64::MIN_POSITIVE));
    if cp.n_rows() == m + 2 {
        let qmax = cp
            .row(m)
            .fold(0.0f64, |acc, (c, a)| acc.max((a * sc.dx[c]).abs()));
        sc.e.push(scale::pow2(1.0 / qmax.max(f64::MIN_POSITIVE)));
    }
    sc.dx.push(dt);
    sc.e.push(1.0 / dt);
    sc.sigma = 1.0 / dt;
    sc.congruence.push(None);
    sc
}

/// One solve of the margin problem `cp` in the scaling `sc`, as an attempt.
fn margin_attempt(
    problem: &LmiProblem,
    compiled: &Compiled,
    settings: &SolverSettings,
    cp: &ConicProblem,
    sc: &Scaling,
) -> Result<Evaluated, SolveError> {
    let conic = &compiled.conic;
    let (n, m) = (conic.n_vars, conic.n_rows());
    let t0 = std::time::Instant::now();
    let scaled = sc.apply(cp);
    let a_ratio = Ranges::of(&scaled).a_ratio();
    let raw_c = sc.unscale(cp, &solve(&scaled, settings)?);
    let solve_s = t0.elapsed().as_secs_f64();
    let t0 = std::time::Instant::now();
    let point = raw_c.status.has_primal_point() && raw_c.x.len() == n + 1;
    let mut raw = restrict(conic, &raw_c);
    if !point {
        raw.x = Vec::new();
        raw.obj_primal = 0.0;
    }
    let margin_gain = point.then(|| raw_c.x[n]);
    let solution = point.then(|| retrieve(problem, compiled, &raw));
    let retrieve_s = t0.elapsed().as_secs_f64();
    let t0 = std::time::Instant::now();
    let reported = |raw: &RawSolution| {
        problem
            .objective
            .as_ref()
            .map(|_| conic.obj_sign * raw.obj_primal + conic.obj_const)
    };
    let mut verification = solution
        .as_ref()
        .map(|s| verify::verify(problem, &s.x, settings, reported(&raw)));
    let mut solution = solution;
    let mut certificate_check = None;
    if !verification.as_ref().is_some_and(|v| v.verified) && raw.z.len() == m {
        // The dual as a certificate of infeasibility of the original rows.
        let b_dot_z: f64 = conic.b.iter().zip(&raw.z).map(|(b, z)| b * z).sum();
        let mut cand = raw.clone();
        cand.certificate = Some(crate::solve::Certificate::PrimalInfeasible { b_dot_z });
        let chk = crate::certificate::certify_compiled(problem, compiled, &cand, settings);
        if chk.as_ref().is_some_and(|c| c.valid) {
            cand.status = Status::Infeasible;
            cand.x = Vec::new();
            cand.s = Vec::new();
            raw = cand;
            solution = None;
            verification = None;
            certificate_check = chk;
        }
    }
    let optimality = problem.objective.as_ref().map(|_| OptimalityCheck {
        primal: raw.obj_primal,
        dual: f64::NAN,
        residual_term: f64::NAN,
        rel_gap: f64::INFINITY,
        ok: false,
    });
    let verify_s = t0.elapsed().as_secs_f64();
    let (dx_range, t_range) = sc.factor_ranges();
    let attempt = Attempt {
        pass: Pass::Margin,
        relaxed: false,
        status: raw_c.status,
        iterations: raw_c.iterations,
        solve_time_s: raw_c.solve_time_s,
        verified: verification.as_ref().is_some_and(|v| v.verified),
        weakest: verification.as_ref().map(|v| v.verdict),
        certificate_valid: certificate_check.as_ref().map(|c| c.valid),
        optimality: solution.as_ref().and(optimality),
        a_ratio,
        dx_range,
        t_range,
        margin_gain,
        bisection: None,
    };
    Ok(Evaluated {
        raw,
        solution,
        verification,
        certificate_check,
        attempt,
        times: [solve_s, retrieve_s, verify_s],
        scaling: None,
    })
}

/// A margin problem's answer as an answer of the original problem: its first `n`
/// unknowns and `m` rows, the original objective at that point, no dual objective and
/// no certificate (the caller checks one when it wants it).
fn restrict(conic: &ConicProblem, raw_c: &RawSolution) -> RawSolution {
    let (n, m) = (conic.n_vars, conic.n_rows());
    let mut raw = raw_c.clone();
    raw.x = raw_c.x.get(..n).map_or_else(Vec::new, <[f64]>::to_vec);
    raw.s = raw_c.s.get(..m).map_or_else(Vec::new, <[f64]>::to_vec);
    raw.z = raw_c.z.get(..m).map_or_else(Vec::new, <[f64]>::to_vec);
    raw.obj_primal = conic.q.iter().zip(&raw.x).map(|(q, x)| q * x).sum();
    raw.obj_dual = f64::NAN;
    raw.certificate = None;
    raw
}

/// Most objective-bounded margin problems solved by [`bisect_objective`].
pub const BISECTION_PROBES: usize = 16;

/// Relative width at which [`bisect_objective`] stops.
pub const BISECTION_TOL: f64 = 1e-5;

/// Bisection on the conic objective between `lo` (the lowest objective of any
/// attempt's point, verified or not: a search bound) and `hi` (a verified point's):
/// each probe solves the margin problem with `qᵀx ≤ bound` ([`centring_problem`]),
/// which is strictly feasible above the optimum and so well posed where the original
/// problem stalls; a probe whose point verifies lowers `hi` to that point's
/// objective, one without raises `lo` to its bound. Geometric steps while `hi/lo > 4`
/// (both positive). Returns the best verified probe as an attempt, with no optimality
/// evidence (`lo` is not a proved lower bound), or `None` when no probe verified.
fn bisect_objective(
    problem: &LmiProblem,
    compiled: &Compiled,
    settings: &SolverSettings,
    mut lo: f64,
    mut hi: f64,
) -> Result<Option<Evaluated>, SolveError> {
    let conic = &compiled.conic;
    let n = conic.n_vars;
    let user = |v: f64| conic.obj_sign * v + conic.obj_const;
    let data = scale::equilibrate(conic, true);
    let mut best: Option<(RawSolution, Solution, Verification, Attempt)> = None;
    let mut probes = 0;
    let mut times = [0.0; 3];
    while probes < BISECTION_PROBES && hi - lo > BISECTION_TOL * hi.abs().max(1.0) {
        let bound = if lo > 0.0 && hi > 4.0 * lo {
            (lo * hi).sqrt()
        } else {
            0.5 * (lo + hi)
        };
        probes += 1;
        let cp = centring_problem(conic, compiled, bound);
        let sc = extended_for_margin(&data, &cp);
        let t0 = std::time::Instant::now();
        let scaled = sc.apply(&cp);
        let a_ratio = Ranges::of(&scaled).a_ratio();
        let raw_c = sc.unscale(&cp, &solve(&scaled, settings)?);
        times[0] += t0.elapsed().as_secs_f64();
        let t0 = std::time::Instant::now();
        let ok = raw_c.status.has_primal_point() && raw_c.x.len() == n + 1;
        let mut verified = None;
        if ok {
            let raw = restrict(conic, &raw_c);
            let solution = retrieve(problem, compiled, &raw);
            let v = verify::verify(problem, &solution.x, settings, Some(user(raw.obj_primal)));
            if v.verified && raw.obj_primal < hi {
                let (dx_range, t_range) = sc.factor_ranges();
                let attempt = Attempt {
                    pass: Pass::Bisection,
                    relaxed: false,
                    status: raw_c.status,
                    iterations: raw_c.iterations,
                    solve_time_s: raw_c.solve_time_s,
                    verified: true,
                    weakest: Some(v.verdict),
                    certificate_valid: None,
                    optimality: None,
                    a_ratio,
                    dx_range,
                    t_range,
                    margin_gain: Some(raw_c.x[n]),
                    bisection: None,
                };
                verified = Some((raw, solution, v, attempt));
            }
        }
        times[2] += t0.elapsed().as_secs_f64();
        match verified {
            Some(b) => {
                hi = b.0.obj_primal;
                best = Some(b);
            }
            None => lo = bound.min(hi),
        }
    }
    Ok(best.map(|(raw, solution, verification, mut attempt)| {
        attempt.bisection = Some((probes, user(lo)));
        attempt.optimality = Some(OptimalityCheck {
            primal: raw.obj_primal,
            dual: f64::NAN,
            residual_term: f64::NAN,
            rel_gap: f64::INFINITY,
            ok: false,
        });
        Evaluated {
            raw,
            solution: Some(solution),
            verification: Some(verification),
            certificate_check: None,
            attempt,
            times,
            scaling: None,
        }
    }))
}

fn centre(
    problem: &LmiProblem,
    compiled: &Compiled,
    settings: &SolverSettings,
    scaling: Option<Scaling>,
    relaxed: bool,
    out: &mut Chosen,
) -> Result<(), SolveError> {
    let conic = &compiled.conic;
    let tau = settings.centre;
    let user = |v: f64| conic.obj_sign * v + conic.obj_const;
    let fstar = out.raw.obj_primal;
    let mut c = Centring {
        tau,
        optimum: user(fstar),
        objective: user(fstar),
        margin_gain: 0.0,
        status: out.raw.status,
        iterations: 0,
        adopted: false,
        optimum_verified: false,
        skipped: None,
    };
    let has_strict = compiled.provenance.cones.iter().any(|o| o.margin.is_some());
    c.skipped = if problem.objective.is_none() {
        Some("the problem has no objective")
    } else if !has_strict {
        Some("the problem has no strict constraint whose margin could grow")
    } else if out.solution.is_none() || !out.raw.status.has_primal_point() {
        Some("the solve returned no point to centre")
    } else {
        None
    };
    c.optimum_verified = out.verification.as_ref().is_some_and(|v| v.verified);
    if c.skipped.is_some() {
        out.strategy.centring = Some(c);
        return Ok(());
    }
    // The allowance in the user's units (the conic objective differs by sign and
    // constant only).
    let bound = fstar + tau * user(fstar).abs().max(1.0);
    let cp = centring_problem(conic, compiled, bound);
    // The centring problem in the units that produced the optimum: the same
    // factors, `t` unscaled, the objective row normalised.
    let sc = match scaling {
        Some(mut sc) => {
            sc.dx.push(1.0);
            let qmax = conic
                .q
                .iter()
                .zip(&sc.dx)
                .fold(0.0f64, |m, (q, d)| m.max((q * d).abs()));
            sc.e.push(scale::pow2(1.0 / qmax.max(f64::MIN_POSITIVE)));
            sc.e.push(1.0);
            sc.sigma = 1.0;
            sc.congruence.push(None);
            sc
        }
        None => Scaling::identity(&cp),
    };
    let mut csettings = settings.clone();
    if relaxed {
        csettings.tol_gap_abs *= RELAX_GAP;
        csettings.tol_gap_rel *= RELAX_GAP;
    }
    let t0 = std::time::Instant::now();
    let raw_c = sc.unscale(&cp, &solve(&sc.apply(&cp), &csettings)?);
    out.times[0] += t0.elapsed().as_secs_f64();
    let t0 = std::time::Instant::now();
    c.status = raw_c.status;
    c.iterations = raw_c.iterations;
    if raw_c.status.has_primal_point() {
        let n = conic.n_vars;
        let x: Vec<f64> = raw_c.x[..n].to_vec();
        let qx: f64 = conic.q.iter().zip(&x).map(|(q, x)| q * x).sum();
        c.objective = user(qx);
        c.margin_gain = raw_c.x[n];
        // Duals and the dual bound stay those of the optimal solve.
        let mut raw = out.raw.clone();
        raw.x = x;
        raw.s = raw_c.s[..conic.n_rows()].to_vec();
        raw.obj_primal = qx;
        raw.iterations += raw_c.iterations;
        raw.solve_time_s += raw_c.solve_time_s;
        let solution = retrieve(problem, compiled, &raw);
        let verification = verify::verify(
            problem,
            &solution.x,
            settings,
            problem.objective.as_ref().map(|_| user(qx)),
        );
        // A verified optimum is replaced only by a point with more margin; an optimum
        // that did not verify by any centred point that does.
        if verification.verified && (c.margin_gain > 0.0 || !c.optimum_verified) {
            c.adopted = true;
            raw.status = raw_c.status;
            out.raw = raw;
            out.solution = Some(solution);
            out.verification = Some(verification);
        }
    }
    out.times[2] += t0.elapsed().as_secs_f64();
    out.strategy.centring = Some(c);
    Ok(())
}
