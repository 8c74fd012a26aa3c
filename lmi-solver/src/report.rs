//! Reports of an [`Outcome`]: readable text, versioned JSON, and the exit code.
//!
//! Stage: original `&LmiProblem` + [`Outcome`] → [`report_text`] / [`report_json`]
//! / [`exit_code`].
//!
//! JSON schema `lmi-report/1` (keys always in this order; numbers that are not
//! finite are written as `null`):
//! ```text
//! {
//!   "format": "lmi-report/1",
//!   "file": string,
//!   "status": "solved" | "infeasible" | "unbounded" | "failed"
//!           | "infeasible_with_margin" | "no_point_within" | "infeasible_unproven",
//!                                // "solved" exactly when "verified" (report::status_word);
//!                                // "infeasible" only when an exactly checked
//!                                // certificate proves it; the solver's other
//!                                // "infeasible" answers say what the certificate
//!                                // does show (see status_word, certificate::Claim)
//!   "verified": bool,            // solved and every original constraint holds (at
//!                                // least within tolerance) and the objective agrees
//!   "objective": number | null,  // user sense, incl. constant; null: no objective
//!                                // or no primal point
//!   "optimality_gap": number | null, // relative primal-dual gap incl. the dual
//!                                // residual, in original units (of the optimum
//!                                // before centring); null: no objective/point
//!   "optimal": bool | null,      // optimality_gap <= verify::OPTIMALITY_REL_TOL
//!                                // (x strategy::RELAX_GAP for a relaxed attempt)
//!   "likely_cause": string | null, // when a point did not verify: the violated
//!                                // constraints and a diagnosis (margin, stalled
//!                                // solver, scaling); see report::likely_cause
//!   "variables": { name: number (scalar) | [[number, ...], ...] (rows) },
//!                                // sorted by name; {} when there is no primal point
//!   "constraints": [ {           // the ORIGINAL constraints, in source order
//!       "name": string, "line": int, "relation": "psd" | "nsd" | "eq",
//!       "strict": bool,
//!       "holds": bool | null,    // null: not checked (no primal point)
//!       "verdict": "proved" | "holds" | "holds_within_tol" | "violated" | null,
//!                                // proved: exact/rigorous proof (see "proof");
//!                                // holds: in f64 evaluation; holds_within_tol:
//!                                // within "tol"; verified = none is violated
//!       "min_eig": number,       // LMIs only: scaled, sign-adjusted min eigenvalue
//!       "residual": number,      // equalities only: largest |entry|
//!       "rel_residual": number,  // equalities only
//!       "margin": number | null, // mu of strict LMIs
//!       "tol": number | null,    // the tolerance the verdict used
//!       "proof": string | null   // the rigorous check: method and outcome, e.g.
//!                                // "exact proved positive definite" or
//!                                // "float_bound inconclusive; without the margin: ..."
//!   } ],
//!   "solver": { "iterations": int, "solve_time_s": number, "status_raw": string,
//!               "primal_objective": number | null, "dual_objective": number | null,
//!                                // both in the user's sense (sign and constant applied)
//!               "certificate": null | { "kind": "primal_infeasible" | "dual_infeasible",
//!                                       "value": number,   // b'z resp. q'x as returned
//!                                       "verified": bool,  // infeasibility proved exactly
//!                                       "claim": "infeasible" | "infeasible_with_margin"
//!                                              | "no_point_within" | "unbounded_ray"
//!                                              | "none",   // see certificate::Claim
//!                                       "radius": number | null, // no feasible x with
//!                                                // |x|_inf < radius (rigorous); null
//!                                                // for an exact certificate (infinite)
//!                                       "needs_margin": bool,
//!                                       "support": [string] } },
//!                                // the constraints with a nonzero exact multiplier
//!                                // (empty unless proved): together infeasible
//!   "timings": { "compile_s", "solve_s", "retrieve_s", "verify_s": number },
//!                                // summed over all solver attempts
//!   "strategy": { "scaling": "auto" | "none",
//!                 "attempts": [ { "pass": "data" | "solution" | "unscaled" | "margin",
//!                                 "relaxed": bool,   // gap tolerances x100
//!                                 "status_raw": string, "iterations": int,
//!                                 "solve_time_s": number, "verified": bool,
//!                                 "certificate_valid": bool | null, // the
//!                                     // strategy's f64 screening (radius >= 1e6,
//!                                     // ray within tolerance), not the proof
//!                                 "optimality_gap": number | null, // see
//!                                     // verify::check_optimality (original units)
//!                                 "a_ratio": number } ],  // max|A|/min|A| seen
//!                 "chosen": int,     // index of the reported attempt
//!                 "centring": null | { "tau", "optimum", "objective",
//!                                      "margin_gain": number | null,
//!                                      "adopted": bool, "optimum_verified": bool,
//!                                      "skipped": string | null } },
//!   "notes": [string]
//! }
//! ```
//! Exit codes ([`exit_code`]): `0` solved and verified; `3` infeasible, proved by an
//! exactly checked certificate; `4` everything else: solved but not verified,
//! unbounded, a solver failure, and an "infeasible" from the solver whose certificate
//! only shows a bound (`no_point_within`), infeasibility with the strict margins only
//! (`infeasible_with_margin`: the strict problem the spec states is not decided), or
//! nothing (`1` input errors and `2` usage
//! errors belong to the CLI).

use std::collections::BTreeMap;
use std::fmt::Write as _;

use lmi_dsl::ir::{DenseMatrix, LmiProblem, Relation, Sense};
use serde::Serialize;

use crate::Outcome;
use crate::certificate::Claim;
use crate::solve::{Certificate, StatusClass};
use crate::verify::{ConstraintCheck, Evidence};
use lmi_dsl::numfmt::fmt_report;

/// Version tag of the JSON report.
pub const REPORT_FORMAT: &str = "lmi-report/1";

/// The process exit code for an outcome (see the module docs): `3` only for an
/// infeasibility proved by an exactly checked certificate ([`Outcome::infeasible_proved`]).
pub fn exit_code(outcome: &Outcome) -> i32 {
    match outcome.status().class() {
        _ if outcome.verified() => 0,
        StatusClass::Infeasible if outcome.infeasible_proved() => 3,
        _ => 4,
    }
}

/// The status word of the reports (`status` in JSON, `status:` in text), one per
/// verdict, so that it never contradicts `verified`: `solved` exactly when the point
/// verified (whatever the solver's own status: it may have stopped short of its
/// tolerances, and the optimality evidence says whether the point is shown optimal);
/// `failed` when the solver claims a solution that does not verify, or fails; a
/// solver's "infeasible" is `infeasible` only with an exactly checked certificate,
/// otherwise it says what the certificate does show (`infeasible_with_margin`,
/// `no_point_within`, `infeasible_unproven`; see [`crate::certificate::Claim`]).
pub fn status_word(outcome: &Outcome) -> &'static str {
    if outcome.verified() {
        return "solved";
    }
    match outcome.status().class() {
        StatusClass::Infeasible => match outcome.certificate_check.as_ref().map(|c| c.claim) {
            Some(Claim::Infeasible) => "infeasible",
            Some(Claim::InfeasibleWithMargin) => "infeasible_with_margin",
            Some(Claim::NoPointWithin) => "no_point_within",
            _ => "infeasible_unproven",
        },
        StatusClass::Solved => "failed",
        c => c.as_str(),
    }
}

fn relation_word(r: Relation) -> &'static str {
    match r {
        Relation::Psd => "psd",
        Relation::Nsd => "nsd",
        Relation::Eq => "eq",
    }
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

/// Per-cone size of the certificate `z` (largest |zᵣ| over the cone's rows), for
/// naming the constraints an infeasibility certificate rests on.
fn certificate_weights(outcome: &Outcome) -> Vec<(String, f64)> {
    let z = &outcome.raw.z;
    let mut by_name: BTreeMap<&str, f64> = BTreeMap::new();
    let mut order = Vec::new();
    for c in &outcome.compiled.provenance.cones {
        let w = z[c.rows.clone()].iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let e = by_name.entry(&c.name).or_insert_with(|| {
            order.push(c.name.as_str());
            0.0
        });
        *e = e.max(w);
    }
    let top = by_name.values().copied().fold(0.0, f64::max);
    order
        .into_iter()
        .map(|n| (n.to_string(), by_name[n]))
        .filter(|(_, w)| *w > 1e-6 * top && *w > 0.0)
        .collect()
}

/// A dense matrix as aligned rows (each number by [`fmt_report`], right-aligned).
fn matrix_lines(m: &DenseMatrix) -> Vec<String> {
    let cells: Vec<String> = m.data.iter().map(|&v| fmt_report(v)).collect();
    let width = cells.iter().map(|c| c.len()).max().unwrap_or(1);
    (0..m.rows)
        .map(|i| {
            (0..m.cols)
                .map(|j| format!("{:>width$}", cells[i * m.cols + j]))
                .collect::<Vec<_>>()
                .join("  ")
        })
        .collect()
}

fn evidence_text(c: &ConstraintCheck) -> String {
    let proof = c
        .proof
        .as_ref()
        .map(|p| format!("; proof: {}", p.text()))
        .unwrap_or_default();
    evidence_numbers(c) + &proof
}

fn evidence_numbers(c: &ConstraintCheck) -> String {
    match &c.evidence {
        Evidence::Lmi {
            min_eig,
            margin,
            tol,
            ..
        } => match margin {
            Some(mu) => format!(
                "min eig (scaled) {}, margin {}, tol {}",
                fmt_report(*min_eig),
                fmt_report(*mu),
                fmt_report(*tol)
            ),
            None => format!(
                "min eig (scaled) {}, tol {}",
                fmt_report(*min_eig),
                fmt_report(*tol)
            ),
        },
        Evidence::Equality {
            max_abs,
            max_rel,
            tol,
            ..
        } => format!(
            "residual {}, relative {}, tol {}",
            fmt_report(*max_abs),
            fmt_report(*max_rel),
            fmt_report(*tol)
        ),
    }
}

/// A plain-words diagnosis of an answer that did not verify, from the evidence: the
/// size of the violations against the margins and tolerances, the coefficient range,
/// and what the solver attempts ended with. `None` when the answer verified or there
/// is no point.
pub fn likely_cause(outcome: &Outcome) -> Option<String> {
    let v = outcome.verification.as_ref()?;
    if v.verified {
        return None;
    }
    let violated: Vec<&ConstraintCheck> = v
        .constraints
        .iter()
        .filter(|c| !c.verdict.holds())
        .collect();
    if violated.is_empty() {
        return Some("the objective recomputed at the point disagrees with the solver's: an inaccurate solve".into());
    }
    let names: Vec<&str> = violated.iter().map(|c| c.name.as_str()).collect();
    let near_margin = violated.iter().all(|c| match (&c.evidence, c.verdict) {
        (
            Evidence::Lmi {
                margin: Some(mu),
                min_eig,
                ..
            },
            _,
        ) => *min_eig > -*mu,
        _ => false,
    });
    // The coefficient range of the compiled (unscaled) data, as the strategy recorded it.
    let ratio = outcome.strategy.compiled_ranges.a_ratio();
    let badly_scaled = ratio > 1e8;
    let all_stalled = outcome
        .strategy
        .attempts
        .iter()
        .all(|a| a.status != crate::Status::Solved);
    let mut why = Vec::new();
    if near_margin {
        why.push("every violation is smaller than the strict margin: the problem looks feasible without margin but not with it (near-infeasibility); try a smaller `margin`, or find the boundary with `lmi bisect`".to_string());
    } else if all_stalled {
        why.push("no solver attempt converged to its tolerances (see the solver strategy below): the problem is near-infeasible or numerically hard at this data".to_string());
    }
    if badly_scaled {
        why.push(format!(
            "the compiled coefficients span {ratio:.1e} (rescaling was tried, see the attempts)"
        ));
    }
    if why.is_empty() {
        why.push("the solver's point violates the constraints beyond tolerance although it reported convergence: an inaccurate solve".to_string());
    }
    Some(format!("{} violated; {}", names.join(", "), why.join("; ")))
}

fn ms(s: f64) -> String {
    format!("{:.3} ms", s * 1e3)
}

/// The readable report.
pub fn report_text(problem: &LmiProblem, outcome: &Outcome) -> String {
    let mut out = String::new();
    let raw = &outcome.raw;
    let _ = writeln!(out, "file: {}", problem.file);
    // The margin pass reports the status of the problem it solved (its certificate or
    // point is the reported answer; see strategy::margin_problem).
    let chosen = outcome.strategy.attempts.get(outcome.strategy.chosen);
    let on_margin = chosen.is_some_and(|a| a.pass == crate::strategy::Pass::Margin);
    let _ = writeln!(
        out,
        "status: {} (solver status {}{}, {} iterations, {})",
        status_word(outcome),
        chosen
            .filter(|_| on_margin)
            .map_or(raw.status, |a| a.status)
            .raw_name(),
        if on_margin {
            " on the margin problem"
        } else {
            ""
        },
        raw.iterations,
        ms(raw.solve_time_s)
    );
    let verified = match &outcome.verification {
        Some(v) if v.verified => "yes".to_string(),
        Some(v) => format!(
            "no ({})",
            if v.verdict.holds() {
                "objective inconsistent with the solver's"
            } else {
                "a constraint is violated"
            }
        ),
        None => "no (no primal point to check)".to_string(),
    };
    let _ = writeln!(out, "verified: {verified}");
    if let Some(cause) = likely_cause(outcome) {
        let _ = writeln!(out, "likely cause: {cause}");
    }
    if let (Some(o), Some(sol)) = (&problem.objective, &outcome.solution)
        && let Some(val) = sol.objective
    {
        let sense = match o.sense {
            Sense::Minimize => "minimize",
            Sense::Maximize => "maximize",
        };
        let check = outcome
            .verification
            .as_ref()
            .and_then(|v| v.objective.as_ref())
            .map(|c| {
                format!(
                    " (recomputed {}, solver {}{})",
                    fmt_report(c.recomputed),
                    fmt_report(c.reported),
                    if c.consistent { "" } else { ", INCONSISTENT" }
                )
            })
            .unwrap_or_default();
        let _ = writeln!(out, "objective: {sense} {}{check}", fmt_report(val));
        let chosen = outcome.strategy.chosen();
        if let Some(o) = &chosen.optimality {
            let conic = &outcome.compiled.conic;
            let _ = writeln!(
                out,
                "optimality: relative gap {} in original units (primal {}, projected dual {}; tolerance {}{}): {}",
                fmt_report(o.rel_gap),
                fmt_report(conic.obj_sign * o.primal + conic.obj_const),
                fmt_report(conic.obj_sign * o.dual + conic.obj_const),
                fmt_report(chosen.optimality_tol()),
                if chosen.relaxed {
                    ", relaxed with the gap tolerances"
                } else {
                    ""
                },
                if chosen.optimal() {
                    "optimal to tolerance"
                } else {
                    "NOT shown optimal to tolerance"
                }
            );
        }
    }
    match raw.certificate {
        Some(Certificate::PrimalInfeasible { b_dot_z }) => {
            let _ = writeln!(
                out,
                "certificate: primal infeasibility, b'z = {} (z in the dual cone, A'z ~ 0)",
                fmt_report(b_dot_z)
            );
            if let Some(c) = &outcome.certificate_check {
                let claim = match c.claim {
                    Claim::Infeasible => "valid: infeasibility proved (exact certificate)".to_string(),
                    Claim::InfeasibleWithMargin => "infeasible WITH THE MARGIN only: no point satisfies the strict LMIs with their margins (exact certificate); NOT proved infeasible".to_string(),
                    Claim::NoPointWithin => format!(
                        "NOT valid as a proof of infeasibility: no feasible point with |x|_inf < {} (rigorous bound), a feasible point may exist beyond",
                        fmt_report(c.radius)
                    ),
                    Claim::Nothing | Claim::Ray => "NOT valid: it shows nothing".to_string(),
                };
                let _ = writeln!(
                    out,
                    "  certificate check: {claim} (after projection onto the dual cone, unscaled: b'z = {}, |A'z|_1 = {})",
                    fmt_report(c.value),
                    fmt_report(c.residual),
                );
                if let Some(e) = &c.exact {
                    let _ = writeln!(
                        out,
                        "  exact repair: {} ({} ms)",
                        e.note,
                        fmt_report((e.seconds * 1e3 * 1e3).round() / 1e3)
                    );
                    if e.proved && !e.support.is_empty() {
                        let _ = writeln!(
                            out,
                            "  constraints with a nonzero exact multiplier (together infeasible, by the certificate): {}",
                            e.support
                                .iter()
                                .map(|n| format!("`{n}`"))
                                .collect::<Vec<_>>()
                                .join(", ")
                        );
                    }
                }
                if c.needs_margin {
                    let _ = writeln!(
                        out,
                        "  warning: the certificate relies on the strict margins; with a smaller `margin` the problem may be feasible"
                    );
                }
            }
            let names: Vec<String> = certificate_weights(outcome)
                .into_iter()
                .map(|(n, w)| format!("`{n}` ({})", fmt_report(w)))
                .collect();
            if !names.is_empty() {
                let _ = writeln!(
                    out,
                    "  constraints in the certificate (max |z|): {}",
                    names.join(", ")
                );
            }
        }
        Some(Certificate::DualInfeasible { q_dot_x }) => {
            let _ = writeln!(
                out,
                "certificate: unbounded direction x with q'x = {} (objective decreases along it)",
                fmt_report(q_dot_x)
            );
            if let Some(c) = &outcome.certificate_check {
                let _ = writeln!(
                    out,
                    "  ray check: {} (relative cone violation of -Ax: {}); unboundedness is not certified without a verified feasible point",
                    if c.claim == Claim::Ray {
                        "within tolerance"
                    } else {
                        "NOT within tolerance"
                    },
                    fmt_report(c.residual)
                );
            }
        }
        None => {}
    }

    let _ = writeln!(out, "\nconstraints:");
    let checks = outcome.verification.as_ref().map(|v| &v.constraints);
    for (k, c) in problem.constraints.iter().enumerate() {
        let rel = format!(
            "{}{}",
            if c.strict && c.is_lmi() {
                "strict "
            } else {
                ""
            },
            relation_word(c.relation)
        );
        let size = format!("{}x{}", c.matrix.rows, c.matrix.cols);
        match checks.and_then(|v| v.get(k)) {
            Some(chk) => {
                let _ = writeln!(
                    out,
                    "  {:<16} line {:<4} {:<10} {:<7} {:<16} {}",
                    c.name,
                    c.loc.line,
                    rel,
                    size,
                    chk.verdict.as_str(),
                    evidence_text(chk)
                );
            }
            None => {
                let _ = writeln!(
                    out,
                    "  {:<16} line {:<4} {:<10} {:<7} not checked",
                    c.name, c.loc.line, rel, size
                );
            }
        }
    }

    if let Some(sol) = &outcome.solution {
        let _ = writeln!(out, "\nvariables:");
        for (name, m) in &sol.variables {
            let lines = matrix_lines(m);
            if m.rows == 1 && m.cols == 1 {
                let _ = writeln!(out, "  {name} = {}", lines[0].trim());
            } else {
                let _ = writeln!(out, "  {name} ({}x{}) =", m.rows, m.cols);
                for l in lines {
                    let _ = writeln!(out, "    [ {l} ]");
                }
            }
        }
    }

    let t = &outcome.timings;
    let _ = writeln!(
        out,
        "\ntimings: compile {}, solve {}, retrieve {}, verify {}",
        ms(t.compile_s),
        ms(t.solve_s),
        ms(t.retrieve_s),
        ms(t.verify_s)
    );
    let _ = writeln!(
        out,
        "solver strategy (scaling = {}):",
        outcome.strategy.mode.as_str()
    );
    for l in outcome.strategy.lines() {
        let _ = writeln!(out, "  {l}");
    }
    if !outcome.compiled.notes.is_empty() {
        let _ = writeln!(out, "notes:");
        for n in &outcome.compiled.notes {
            let _ = writeln!(out, "  {n}");
        }
    }
    out
}

#[derive(Serialize)]
struct JsonReport<'a> {
    format: &'static str,
    file: &'a str,
    status: &'static str,
    verified: bool,
    objective: Option<f64>,
    optimality_gap: Option<f64>,
    optimal: Option<bool>,
    likely_cause: Option<String>,
    variables: BTreeMap<&'a str, serde_json::Value>,
    constraints: Vec<JsonConstraint<'a>>,
    solver: JsonSolver,
    timings: JsonTimings,
    strategy: JsonStrategy,
    notes: &'a [String],
}

#[derive(Serialize)]
struct JsonAttempt {
    pass: &'static str,
    relaxed: bool,
    status_raw: &'static str,
    iterations: u32,
    solve_time_s: f64,
    verified: bool,
    certificate_valid: Option<bool>,
    optimality_gap: Option<f64>,
    a_ratio: Option<f64>,
}

#[derive(Serialize)]
struct JsonCentring {
    tau: f64,
    optimum: Option<f64>,
    objective: Option<f64>,
    margin_gain: Option<f64>,
    adopted: bool,
    optimum_verified: bool,
    skipped: Option<&'static str>,
}

#[derive(Serialize)]
struct JsonStrategy {
    scaling: &'static str,
    attempts: Vec<JsonAttempt>,
    chosen: usize,
    centring: Option<JsonCentring>,
    /// Attempts from this index on took the margin's `D` from the entry sizes at the
    /// point of attempt `from` (both 0-based).
    #[serde(skip_serializing_if = "Option::is_none")]
    margin_from_point: Option<JsonRemargin>,
}

#[derive(Serialize)]
struct JsonRemargin {
    first_attempt: usize,
    from: usize,
}

#[derive(Serialize)]
struct JsonConstraint<'a> {
    name: &'a str,
    line: u32,
    relation: &'static str,
    strict: bool,
    holds: Option<bool>,
    verdict: Option<&'static str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    min_eig: Option<Option<f64>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    residual: Option<Option<f64>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    rel_residual: Option<Option<f64>>,
    margin: Option<f64>,
    tol: Option<f64>,
    proof: Option<String>,
}

#[derive(Serialize)]
struct JsonCertificate {
    kind: &'static str,
    value: Option<f64>,
    verified: bool,
    claim: &'static str,
    radius: Option<f64>,
    needs_margin: bool,
    support: Vec<String>,
}

#[derive(Serialize)]
struct JsonSolver {
    iterations: u32,
    solve_time_s: f64,
    status_raw: &'static str,
    primal_objective: Option<f64>,
    dual_objective: Option<f64>,
    certificate: Option<JsonCertificate>,
}

#[derive(Serialize)]
struct JsonTimings {
    compile_s: f64,
    solve_s: f64,
    retrieve_s: f64,
    verify_s: f64,
}

fn matrix_json(m: &DenseMatrix) -> serde_json::Value {
    let num = |v: f64| {
        serde_json::Number::from_f64(v)
            .map(serde_json::Value::Number)
            .unwrap_or(serde_json::Value::Null)
    };
    if m.rows == 1 && m.cols == 1 {
        return num(m.data[0]);
    }
    serde_json::Value::Array(
        (0..m.rows)
            .map(|i| serde_json::Value::Array((0..m.cols).map(|j| num(m.get(i, j))).collect()))
            .collect(),
    )
}

/// The JSON report (schema in the module docs), pretty-printed.
pub fn report_json(problem: &LmiProblem, outcome: &Outcome) -> String {
    let raw = &outcome.raw;
    let conic = &outcome.compiled.conic;
    // Solver objectives are in conic sense (minimise qᵀx); report them in the user's.
    let user = |v: f64| conic.obj_sign * v + conic.obj_const;
    let checks = outcome.verification.as_ref().map(|v| &v.constraints);
    let constraints = problem
        .constraints
        .iter()
        .enumerate()
        .map(|(k, c)| {
            let chk = checks.and_then(|v| v.get(k));
            let mut jc = JsonConstraint {
                name: &c.name,
                line: c.loc.line,
                relation: relation_word(c.relation),
                strict: c.strict && c.is_lmi(),
                holds: chk.map(|x| x.verdict.holds()),
                verdict: chk.map(|x| x.verdict.as_str()),
                min_eig: None,
                residual: None,
                rel_residual: None,
                margin: None,
                tol: None,
                proof: chk.and_then(|x| x.proof.as_ref()).map(|p| p.text()),
            };
            match chk.map(|x| &x.evidence) {
                Some(Evidence::Lmi {
                    min_eig,
                    margin,
                    tol,
                    ..
                }) => {
                    jc.min_eig = Some(finite(*min_eig));
                    jc.margin = *margin;
                    jc.tol = Some(*tol);
                }
                Some(Evidence::Equality {
                    max_abs,
                    max_rel,
                    tol,
                    ..
                }) => {
                    jc.residual = Some(finite(*max_abs));
                    jc.rel_residual = Some(finite(*max_rel));
                    jc.tol = Some(*tol);
                }
                None => {
                    if c.is_lmi() && c.strict {
                        jc.margin = outcome
                            .compiled
                            .provenance
                            .cones
                            .iter()
                            .find(|o| o.original == k)
                            .and_then(|o| o.margin.as_ref().map(|m| m.mu));
                    }
                }
            }
            jc
        })
        .collect();
    let variables = outcome
        .solution
        .as_ref()
        .map(|s| {
            s.variables
                .iter()
                .map(|(n, m)| (n.as_str(), matrix_json(m)))
                .collect()
        })
        .unwrap_or_default();
    let report = JsonReport {
        format: REPORT_FORMAT,
        file: &problem.file,
        status: status_word(outcome),
        verified: outcome.verified(),
        objective: outcome
            .solution
            .as_ref()
            .and_then(|s| s.objective)
            .and_then(finite),
        optimality_gap: outcome
            .strategy
            .chosen()
            .optimality
            .as_ref()
            .and_then(|o| finite(o.rel_gap)),
        optimal: {
            let c = outcome.strategy.chosen();
            c.optimality.as_ref().map(|_| c.optimal())
        },
        likely_cause: likely_cause(outcome),
        variables,
        constraints,
        solver: JsonSolver {
            iterations: raw.iterations,
            solve_time_s: raw.solve_time_s,
            status_raw: raw.status.raw_name(),
            primal_objective: finite(user(raw.obj_primal)),
            dual_objective: finite(user(raw.obj_dual)),
            certificate: raw.certificate.map(|c| {
                let chk = outcome.certificate_check.as_ref();
                let (kind, value) = match c {
                    Certificate::PrimalInfeasible { b_dot_z } => ("primal_infeasible", b_dot_z),
                    Certificate::DualInfeasible { q_dot_x } => ("dual_infeasible", q_dot_x),
                };
                JsonCertificate {
                    kind,
                    value: finite(value),
                    verified: chk.is_some_and(|c| c.valid),
                    claim: chk.map_or(Claim::Nothing, |c| c.claim).as_str(),
                    radius: chk.and_then(|c| finite(c.radius)),
                    needs_margin: chk.is_some_and(|c| c.needs_margin),
                    support: chk
                        .and_then(|c| c.exact.as_ref())
                        .filter(|e| e.proved)
                        .map_or_else(Vec::new, |e| e.support.clone()),
                }
            }),
        },
        timings: JsonTimings {
            compile_s: outcome.timings.compile_s,
            solve_s: outcome.timings.solve_s,
            retrieve_s: outcome.timings.retrieve_s,
            verify_s: outcome.timings.verify_s,
        },
        strategy: {
            let st = &outcome.strategy;
            JsonStrategy {
                scaling: st.mode.as_str(),
                attempts: st
                    .attempts
                    .iter()
                    .map(|a| JsonAttempt {
                        pass: a.pass.as_str(),
                        relaxed: a.relaxed,
                        status_raw: a.status.raw_name(),
                        iterations: a.iterations,
                        solve_time_s: a.solve_time_s,
                        verified: a.verified,
                        certificate_valid: a.certificate_valid,
                        optimality_gap: a.optimality.as_ref().and_then(|o| finite(o.rel_gap)),
                        a_ratio: finite(a.a_ratio),
                    })
                    .collect(),
                chosen: st.chosen,
                centring: st.centring.as_ref().map(|c| JsonCentring {
                    tau: c.tau,
                    optimum: finite(c.optimum),
                    objective: finite(c.objective),
                    margin_gain: finite(c.margin_gain),
                    adopted: c.adopted,
                    optimum_verified: c.optimum_verified,
                    skipped: c.skipped,
                }),
                margin_from_point: st.remargin.map(|(first_attempt, from)| JsonRemargin {
                    first_attempt,
                    from,
                }),
            }
        },
        notes: &outcome.compiled.notes,
    };
    serde_json::to_string_pretty(&report).expect("the report contains only serializable data")
}
