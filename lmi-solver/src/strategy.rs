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
//! 4. when none is accepted: the **unscaled** problem (and, if it stalls, relaxed).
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

use lmi_dsl::ir::LmiProblem;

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
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Pass {
    /// Scaled by the data pass.
    Data,
    /// Scaled in the units of a first solution.
    Solution,
    /// As compiled.
    Unscaled,
}

impl Pass {
    /// Stable name for reports: `data`, `solution`, `unscaled`.
    pub fn as_str(self) -> &'static str {
        match self {
            Pass::Data => "data",
            Pass::Solution => "solution",
            Pass::Unscaled => "unscaled",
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

    /// Ordering of attempts, best last: verified, then optimality evidence, then a
    /// valid certificate, then the solver's class (solved before failed), then the
    /// smallest violation.
    pub fn rank(&self) -> (u8, u8, u8, u8, f64) {
        let class = match self.status.class() {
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
        (
            u8::from(self.verified),
            u8::from(self.verified && self.optimal()),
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
}

impl Strategy {
    pub fn chosen(&self) -> &Attempt {
        &self.attempts[self.chosen]
    }

    /// One readable line per attempt and for centring, for the report's notes.
    pub fn lines(&self) -> Vec<String> {
        let mut out = Vec::new();
        let range = |r: Option<(f64, f64)>| {
            r.map_or("1".to_string(), |(lo, hi)| {
                format!(
                    "{} … {}",
                    crate::text::fmt_num(lo),
                    crate::text::fmt_num(hi)
                )
            })
        };
        for (k, a) in self.attempts.iter().enumerate() {
            let what = match a.pass {
                Pass::Unscaled => "unscaled".to_string(),
                p => format!(
                    "scaled ({} pass: variable factors {}, congruence factors {})",
                    p.as_str(),
                    range(a.dx_range),
                    range(a.t_range)
                ),
            };
            let verdict = if a.verified {
                match &a.optimality {
                    // The attempt's own tolerance (relaxed attempts: x RELAX_GAP), as
                    // in the choice of the answer.
                    Some(o) => format!(
                        "verified, optimality gap in original units {}{}",
                        crate::text::fmt_num(o.rel_gap),
                        if a.optimal() {
                            ""
                        } else {
                            " (NOT optimal to tolerance)"
                        }
                    ),
                    None => "verified".to_string(),
                }
            } else if let Some(v) = a.certificate_valid {
                format!("certificate {}", if v { "valid" } else { "NOT valid" })
            } else {
                match a.weakest {
                    Some(Verdict::Violated { by }) => {
                        format!("not verified (violated by {})", crate::text::fmt_num(by))
                    }
                    Some(_) => "not verified (objective inconsistent)".to_string(),
                    None => "no point".to_string(),
                }
            };
            out.push(format!(
                "solve {}: {what}{}, |A| range {:.1e}: {} in {} iterations, {verdict}{}",
                k + 1,
                if a.relaxed {
                    format!(", gap tolerances relaxed x{RELAX_GAP}")
                } else {
                    String::new()
                },
                a.a_ratio,
                a.status.raw_name(),
                a.iterations,
                if k == self.chosen { " [reported]" } else { "" }
            ));
        }
        if let Some(c) = &self.centring {
            out.push(match c.skipped {
                Some(why) => format!("centring (tau {}): skipped, {why}", crate::text::fmt_num(c.tau)),
                None => format!(
                    "centring (tau {}): optimum {}, centred objective {}, margin gain {}, {} in {} iterations, {}",
                    crate::text::fmt_num(c.tau),
                    crate::text::fmt_num(c.optimum),
                    crate::text::fmt_num(c.objective),
                    crate::text::fmt_num(c.margin_gain),
                    c.status.raw_name(),
                    c.iterations,
                    match (c.adopted, c.optimum_verified) {
                        (true, true) => "the centred design is reported",
                        (true, false) => {
                            "the optimum did not verify; the centred design, which does, is reported"
                        }
                        (false, _) => {
                            "the centred point did not verify or gained no margin; the optimum is reported"
                        }
                    }
                ),
            });
        }
        out
    }
}

/// The answer the strategy reports.
pub struct Chosen {
    pub raw: RawSolution,
    pub solution: Option<Solution>,
    pub verification: Option<Verification>,
    pub certificate_check: Option<CertificateCheck>,
    pub strategy: Strategy,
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
                let groups: Vec<usize> = compiled
                    .elimination
                    .columns
                    .iter()
                    .map(|&v| problem.scalars[v].decl)
                    .collect();
                let sol = scale::from_solution(conic, &x, &groups, &data);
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
        },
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
    let t0 = std::time::Instant::now();
    if let (Some(sol), Some(v)) = (&out.solution, &mut out.verification) {
        verify::prove(problem, &sol.x, sol.exact.as_ref(), settings, v);
    }
    out.times[2] += t0.elapsed().as_secs_f64();
    Ok(out)
}

/// The centring problem of the module docs: unknowns `(x, t)`, objective `−t`.
pub fn centring_problem(conic: &ConicProblem, compiled: &Compiled, bound: f64) -> ConicProblem {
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
    out.push_row(
        bound,
        conic
            .q
            .iter()
            .enumerate()
            .filter(|(_, q)| **q != 0.0)
            .map(|(k, &q)| (k, q)),
    );
    out.push_row(1.0, [(t, 1.0)]);
    out.cones = conic.cones.clone();
    out.cones.push(Cone::Nonneg(2));
    out.q = vec![0.0; n + 1];
    out.q[t] = -1.0;
    out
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
