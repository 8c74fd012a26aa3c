//! The verdict first: a [`Summary`] of a [`Report`] (the verdict in plain words, its
//! one-line reason, and the next steps where one applies) and the short text block
//! that opens every solve report ([`Summary::render`]). Built from the typed report
//! alone, so the text and the JSON (`summary`) carry the same words.
//!
//! Stage: [`Report`] → [`Summary`] → the opening ~15 lines of `lmi solve`.

use std::fmt::Write;

use lmi_dsl::numfmt::{fmt_report, fmt_short};

use lmi_solver::report::{ConstraintVerdict, MatrixValue, Num, Status};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::report::{ControllerEntry, Report};

/// The verdict of a run in the words of the text report, the JSON and the README;
/// each has one exit code ([`VerdictWord::exit_code`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
pub enum VerdictWord {
    /// Every constraint holds at the answer, every recovered controller checks out in
    /// original coordinates, and the duality gap is within its tolerance. Exit 0.
    #[serde(rename = "verified optimal")]
    VerifiedOptimal,
    /// As `verified optimal`, for a spec without an objective. Exit 0.
    #[serde(rename = "verified feasible")]
    VerifiedFeasible,
    /// Every constraint holds and the controllers check out, but the gap to the dual
    /// bound is above its tolerance: a usable design, not shown optimal. Exit 0.
    #[serde(rename = "verified, not shown optimal")]
    VerifiedNotShownOptimal,
    /// No point satisfies the constraints, proved by a certificate checked in exact
    /// arithmetic. Exit 3.
    #[serde(rename = "infeasible — certified")]
    InfeasibleCertified,
    /// Anything else: no verified point and no exact proof of infeasibility (the
    /// reason says which). Exit 4.
    #[serde(rename = "not verified")]
    NotVerified,
}

impl VerdictWord {
    pub fn as_str(self) -> &'static str {
        match self {
            VerdictWord::VerifiedOptimal => "verified optimal",
            VerdictWord::VerifiedFeasible => "verified feasible",
            VerdictWord::VerifiedNotShownOptimal => "verified, not shown optimal",
            VerdictWord::InfeasibleCertified => "infeasible — certified",
            VerdictWord::NotVerified => "not verified",
        }
    }

    /// The process exit code of `lmi solve` with this verdict.
    pub fn exit_code(self) -> i32 {
        match self {
            VerdictWord::VerifiedOptimal
            | VerdictWord::VerifiedFeasible
            | VerdictWord::VerifiedNotShownOptimal => 0,
            VerdictWord::InfeasibleCertified => 3,
            VerdictWord::NotVerified => 4,
        }
    }

    /// Every verdict, for the documentation's tests.
    pub const ALL: [VerdictWord; 5] = [
        VerdictWord::VerifiedOptimal,
        VerdictWord::VerifiedFeasible,
        VerdictWord::VerifiedNotShownOptimal,
        VerdictWord::InfeasibleCertified,
        VerdictWord::NotVerified,
    ];
}

/// The verdict, its reason and the next steps (see the module docs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Summary {
    pub verdict: VerdictWord,
    /// Why, in one sentence.
    pub reason: String,
    /// What to do next, when something applies (ill-conditioned controller, a gap,
    /// a conflict); `[]` otherwise.
    pub next_steps: Vec<String>,
}

/// `cond(I − PQ)` (output feedback) or `cond(Y)` (state feedback) above this makes
/// the recovered controller sensitive to the last digits of the LMI solution: the
/// next step suggests centring. 10⁶ leaves 10 of f64's 16 digits.
const ILL_CONDITIONED: f64 = 1e6;

/// A closed loop whose fastest pole is this many times the slowest is stiff: its
/// fast pole is an artefact of a boundary optimum more often than a design intent.
const STIFF_SPREAD: f64 = 1e4;

/// The relative centring distance the next step suggests (5 % of the objective).
const SUGGESTED_CENTRE: &str = "0.05";

impl Summary {
    /// A value replaced at once by [`Summary::of`] (a report is built, then summarised).
    pub(crate) fn placeholder() -> Summary {
        Summary {
            verdict: VerdictWord::NotVerified,
            reason: String::new(),
            next_steps: Vec::new(),
        }
    }

    /// The summary of `r` (its status, constraints, optimality, controllers, conflict).
    pub fn of(r: &Report) -> Summary {
        let s = &r.solve;
        let holds = constraint_counts(r);
        let mut next_steps = Vec::new();
        let (verdict, reason) = match r.status {
            Status::Solved => {
                let controllers = if r.controller.is_empty() {
                    String::new()
                } else {
                    let names: Vec<&str> = r.controller.keys().map(String::as_str).collect();
                    format!(
                        "; the recovered controller{} {} {} in original coordinates",
                        if names.len() == 1 { "" } else { "s" },
                        code_list(&names),
                        if names.len() == 1 {
                            "checks out"
                        } else {
                            "check out"
                        }
                    )
                };
                let gap = s.optimality.as_ref().map(|o| {
                    format!(
                        "duality gap {} (tolerance {})",
                        fmt_short(o.rel_gap.0),
                        fmt_short(o.tol)
                    )
                });
                match (s.optimal, gap) {
                    (Some(true), Some(gap)) => (
                        VerdictWord::VerifiedOptimal,
                        format!("{holds}; {gap}{controllers}"),
                    ),
                    (Some(false), gap) => {
                        let o = s.optimality.as_ref();
                        if let Some(o) = o {
                            next_steps.push(format!(
                                "the design is verified and usable; its objective {} is within a relative {} of the optimum (the duality gap with the dual residual included), above the tolerance {}; tighter solver tolerances (`--option tol_gap_rel=1e-10 --option tol_feas=1e-10`) may close it",
                                fmt_report(o.primal.0),
                                fmt_short(o.rel_gap.0),
                                fmt_short(o.tol)
                            ));
                        }
                        (
                            VerdictWord::VerifiedNotShownOptimal,
                            format!(
                                "{holds}{controllers}; but {}",
                                gap.unwrap_or_else(|| "the optimality check did not pass".into())
                            ),
                        )
                    }
                    _ => (
                        VerdictWord::VerifiedFeasible,
                        format!("{holds}{controllers}"),
                    ),
                }
            }
            Status::Infeasible => {
                let reason = match &r.conflict {
                    Some(c) if c.confirmed && !c.names.is_empty() => {
                        let names: Vec<&str> = c.names.iter().map(String::as_str).collect();
                        next_steps.push(format!(
                            "relax one of {}: removing any one of them makes the rest feasible; `lmi bisect {} --param NAME --range LO..HI` finds where a param makes the spec feasible",
                            code_list(&names),
                            r.file
                        ));
                        format!(
                            "an exactly checked certificate proves that {} cannot hold together",
                            code_list(&names)
                        )
                    }
                    _ => {
                        next_steps.push(format!(
                            "`lmi bisect {} --param NAME --range LO..HI` finds where a param makes the spec feasible",
                            r.file
                        ));
                        "an exactly checked certificate proves that no point satisfies the constraints".to_string()
                    }
                };
                (VerdictWord::InfeasibleCertified, reason)
            }
            other => (VerdictWord::NotVerified, not_verified_reason(r, other)),
        };
        next_steps.extend(conditioning_steps(r));
        Summary {
            verdict,
            reason,
            next_steps,
        }
    }

    /// The opening block of the text report: verdict, reason, objective, variables,
    /// controllers, next steps, and where the evidence is.
    pub fn render(&self, r: &Report, verbose: bool) -> String {
        let mut out = String::new();
        let _ = writeln!(out, "{}: {}", r.file, self.verdict.as_str());
        let _ = writeln!(out, "  {}", self.reason);
        // The values of a point that did not verify are shown as such.
        let at = if self.verdict == VerdictWord::NotVerified {
            " (at the unverified point)"
        } else {
            ""
        };
        if let Some(o) = &r.solve.objective_check {
            let sense = match o.sense {
                lmi_dsl::ir::Sense::Minimize => "minimize",
                lmi_dsl::ir::Sense::Maximize => "maximize",
            };
            let _ = writeln!(out, "objective{at}: {sense} {}", fmt_short(o.value.0));
        }
        let vars = &r.solve.variables;
        if !vars.is_empty() {
            let _ = writeln!(out, "variables{at}:");
            const SHOWN: usize = 8;
            for (name, m) in vars.iter().take(SHOWN) {
                let _ = writeln!(out, "  {}", glance(name, m));
            }
            if vars.len() > SHOWN {
                let _ = writeln!(
                    out,
                    "  … and {} more ({})",
                    vars.len() - SHOWN,
                    if verbose { "below" } else { "--verbose" }
                );
            }
        }
        let active: Vec<&str> = r
            .duals
            .iter()
            .filter(|d| d.dual.as_ref().is_some_and(|v| v.active))
            .map(|d| d.name.as_str())
            .collect();
        let centred = r
            .solve
            .strategy
            .centring
            .as_ref()
            .is_some_and(|c| c.adopted);
        if centred {
            let _ = writeln!(
                out,
                "centred design: the point was moved into the interior, within the `centre` tolerance of the optimum, so no constraint binds at it (duals of the optimum: --verbose, --json)"
            );
        } else if r.duals.iter().any(|d| d.dual.is_some()) {
            let _ = writeln!(
                out,
                "active at the optimum: {} (duals and sensitivities: --verbose, --json)",
                if active.is_empty() {
                    "none".to_string()
                } else {
                    code_list(&active)
                }
            );
        }
        for (name, c) in &r.controller {
            controller_glance(&mut out, name, c);
        }
        for step in &self.next_steps {
            let _ = writeln!(out, "next step: {step}");
        }
        if !verbose {
            let _ = writeln!(
                out,
                "(evidence: --verbose for each constraint's proof, the solver's attempts and the checks in original coordinates; --json for everything)"
            );
        }
        out
    }
}

/// "every constraint holds at the answer (2 proved exactly, 1 within tolerance: `pos`)".
fn constraint_counts(r: &Report) -> String {
    let (mut proved, mut holds, mut within) = (0, 0, Vec::new());
    for c in &r.solve.constraints {
        match c.verdict {
            Some(ConstraintVerdict::Proved) => proved += 1,
            Some(ConstraintVerdict::Holds) => holds += 1,
            Some(ConstraintVerdict::HoldsWithinTol) => {
                // A strict LMI whose margin holds within tolerance but which is proved
                // definite without the margin is a proved strict inequality.
                if c.definite_without_margin {
                    proved += 1;
                } else {
                    within.push(c.name.as_str());
                }
            }
            _ => {}
        }
    }
    let mut parts = Vec::new();
    if proved > 0 {
        parts.push(format!("{proved} proved exactly"));
    }
    if holds > 0 {
        parts.push(format!("{holds} in floating point"));
    }
    if !within.is_empty() {
        parts.push(format!(
            "{} within tolerance: {}",
            within.len(),
            code_list(&within)
        ));
    }
    let n = r.solve.constraints.len();
    format!(
        "{} at the answer ({})",
        match n {
            1 => "the constraint holds".to_string(),
            2 => "both constraints hold".to_string(),
            n => format!("all {n} constraints hold"),
        },
        parts.join(", ")
    )
}

fn not_verified_reason(r: &Report, status: Status) -> String {
    let s = &r.solve;
    match status {
        Status::ControllerNotVerified => {
            let failing = r.closed_loop.as_ref().and_then(|cl| {
                cl.checks.iter().find(|c| !c.verdict.acceptable()).map(|c| {
                    format!(
                        ": `{}` fails {} ({} against the bound {})",
                        c.constraint,
                        c.what,
                        fmt_short(c.value.0),
                        fmt_short(c.bound.0)
                    )
                })
            });
            format!(
                "the LMI point verifies, but a recovered controller does not check out in original coordinates{}",
                failing.unwrap_or_default()
            )
        }
        Status::NoPointWithin => "the solver reports infeasible, but its certificate could only be checked as a bound: no feasible point within a radius (see --verbose), not a proof of infeasibility".into(),
        Status::InfeasibleWithMargin => "infeasible with the strict margins as imposed; the strict problem as written is not decided (a smaller `option margin` may decide it)".into(),
        Status::InfeasibleUnproven => "the solver reports infeasible, but no certificate could be checked exactly".into(),
        Status::Unbounded => "the solver reports the objective unbounded".into(),
        _ => match (&r.error, &s.likely_cause) {
            (Some(e), _) => format!("the solver failed: {e}"),
            (None, Some(cause)) => format!("no answer checks out: {cause}"),
            (None, None) => "no answer checks out against the original constraints".into(),
        },
    }
}

/// The centring suggestion for ill-conditioned controllers (when centring was off).
fn conditioning_steps(r: &Report) -> Vec<String> {
    let centring_on = r.solve.strategy.centring.is_some();
    let mut out = Vec::new();
    if centring_on {
        return out;
    }
    for (name, c) in &r.controller {
        let (what, cond, eigs) = match c {
            ControllerEntry::Outfb {
                cond_i_minus_pq,
                eigenvalues,
                ..
            } => ("cond(I − PQ)", cond_i_minus_pq.0, eigenvalues),
            ControllerEntry::Statefb {
                cond_y,
                eigenvalues,
                ..
            } => ("cond(Y)", cond_y.0, eigenvalues),
            _ => continue,
        };
        let moduli: Vec<f64> = eigs
            .iter()
            .map(|[re, im]| re.0.hypot(im.0))
            .filter(|m| m.is_finite() && *m > 0.0)
            .collect();
        let fastest = moduli.iter().copied().fold(0.0, f64::max);
        let slowest = moduli.iter().copied().fold(f64::INFINITY, f64::min);
        let stiff = slowest.is_finite() && fastest / slowest > STIFF_SPREAD;
        if cond > ILL_CONDITIONED || stiff {
            let mut why = Vec::new();
            if cond > ILL_CONDITIONED {
                why.push(format!("{what} = {}", fmt_short(cond)));
            }
            if stiff {
                why.push(format!(
                    "closed-loop poles from {} to {} in modulus",
                    fmt_short(slowest),
                    fmt_short(fastest)
                ));
            }
            out.push(format!(
                "controller `{name}` is ill-conditioned ({}): try `option centre = {SUGGESTED_CENTRE};` in the spec, which re-solves within 5 % of the optimum maximising the margins (the report then says whether the centred design was verified and adopted)",
                why.join(", ")
            ));
        }
    }
    out
}

/// `a`, `a` and `b`, `a`, `b` and `c` (names in backquotes).
fn code_list(names: &[&str]) -> String {
    let q: Vec<String> = names.iter().map(|n| format!("`{n}`")).collect();
    match q.len() {
        0 => String::new(),
        1 => q[0].clone(),
        n => format!("{} and {}", q[..n - 1].join(", "), q[n - 1]),
    }
}

/// The width a line of matrices may take before each goes on its own line.
const LINE: usize = 96;

/// Entries at most this many are printed inline; larger matrices by size and norm.
const INLINE_ENTRIES: usize = 9;

/// `Y = [0.7609, -0.3804; -0.3804, 1.141]`, or `P (8x8): |entries| ≤ 3.552, ‖P‖_F = 6.1`.
fn glance(name: &str, m: &MatrixValue) -> String {
    match m {
        MatrixValue::Scalar(x) => format!("{name} = {}", fmt_short(x.0)),
        MatrixValue::Rows(rows) if rows.len() == 1 && rows[0].len() == 1 => {
            format!("{name} = {}", fmt_short(rows[0][0].0))
        }
        MatrixValue::Rows(rows) => {
            let (r, c) = (rows.len(), rows.first().map_or(0, Vec::len));
            if r * c <= INLINE_ENTRIES {
                let body: Vec<String> = rows
                    .iter()
                    .map(|row| {
                        row.iter()
                            .map(|x| fmt_short(x.0))
                            .collect::<Vec<_>>()
                            .join(", ")
                    })
                    .collect();
                format!("{name} = [{}]", body.join("; "))
            } else {
                let all = rows.iter().flatten().map(|x: &Num| x.0);
                let max = all.clone().fold(0.0, |a: f64, x| a.max(x.abs()));
                let fro = all.map(|x| x * x).sum::<f64>().sqrt();
                format!(
                    "{name} ({r}x{c}): largest |entry| {}, Frobenius norm {}",
                    fmt_short(max),
                    fmt_short(fro)
                )
            }
        }
    }
}

/// Poles as `-0.8071 ± 0.9064j`, conjugate pairs once, sorted by real part.
fn poles(eigs: &[[Num; 2]]) -> String {
    let mut v: Vec<(f64, f64)> = eigs
        .iter()
        .map(|[re, im]| (re.0, im.0))
        .filter(|(_, im)| *im >= 0.0)
        .collect();
    v.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    v.iter()
        .map(|&(re, im)| {
            if im == 0.0 {
                fmt_short(re)
            } else {
                format!("{} ± {}j", fmt_short(re), fmt_short(im))
            }
        })
        .collect::<Vec<_>>()
        .join(", ")
}

fn controller_glance(out: &mut String, name: &str, c: &ControllerEntry) {
    match c {
        ControllerEntry::Outfb {
            ac,
            bc,
            cc,
            dc,
            eigenvalues,
            ..
        } => {
            let order = match ac {
                MatrixValue::Scalar(_) => 1,
                MatrixValue::Rows(r) => r.len(),
            };
            let _ = writeln!(
                out,
                "controller {name}: output feedback of order {order}; closed-loop poles {}",
                poles(eigenvalues)
            );
            let parts: Vec<String> = [("Ac", ac), ("Bc", bc), ("Cc", cc), ("Dc", dc)]
                .iter()
                .map(|(n, m)| glance(n, m))
                .collect();
            let one_line = parts.join("  ");
            if one_line.chars().count() <= LINE {
                let _ = writeln!(out, "  {one_line}");
            } else {
                for p in parts {
                    let _ = writeln!(out, "  {p}");
                }
            }
        }
        ControllerEntry::Statefb { k, eigenvalues, .. } => {
            let _ = writeln!(
                out,
                "controller {name}: state feedback u = K x; closed-loop poles {}",
                poles(eigenvalues)
            );
            let _ = writeln!(out, "  {}", glance("K", k));
        }
        ControllerEntry::Pgain { k, eigenvalues, .. } => {
            let _ = writeln!(
                out,
                "controller {name}: scalar-Lyapunov gain; closed-loop poles {}",
                poles(eigenvalues)
            );
            let _ = writeln!(out, "  {}", glance("K", k));
        }
        ControllerEntry::Failed { error } => {
            let _ = writeln!(out, "controller {name}: not recovered: {error}");
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_verdict_has_one_exit_code_and_its_words_serialise_as_printed() {
        for v in VerdictWord::ALL {
            let json = serde_json::to_string(&v).unwrap();
            assert_eq!(json, format!("\"{}\"", v.as_str()));
        }
        // The exit codes of the README's table, by hand.
        let codes: Vec<i32> = VerdictWord::ALL.iter().map(|v| v.exit_code()).collect();
        assert_eq!(codes, vec![0, 0, 0, 3, 4]);
    }

    #[test]
    fn glances_are_compact() {
        let m = MatrixValue::Rows(vec![
            vec![Num(0.7608871), Num(-0.3804445)],
            vec![Num(-0.3804445), Num(1.141332)],
        ]);
        assert_eq!(glance("Y", &m), "Y = [0.7609, -0.3804; -0.3804, 1.141]");
        // 4x4 of ones: largest |entry| 1, Frobenius norm sqrt(16) = 4.
        let big = MatrixValue::Rows(vec![vec![Num(1.0); 4]; 4]);
        assert_eq!(
            glance("P", &big),
            "P (4x4): largest |entry| 1, Frobenius norm 4"
        );
        let e = [
            [Num(-0.7), Num(0.0)],
            [Num(-0.8), Num(-0.9)],
            [Num(-0.8), Num(0.9)],
            [Num(-6.8e6), Num(0.0)],
        ];
        assert_eq!(poles(&e), "-6.8e6, -0.8 ± 0.9j, -0.7");
        assert_eq!(code_list(&["a", "b", "c"]), "`a`, `b` and `c`");
    }
}
