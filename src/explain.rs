//! Naming the conflict: for an infeasible problem, an irreducible infeasible subset of
//! its named constraints, by a deletion filter (Chinneck & Dravnieks 1991): drop one
//! constraint at a time and keep it dropped when the rest stay infeasible. Every
//! constraint of the result is necessary: removing any one of them makes the rest
//! feasible (as far as the solver's verdicts go; they are checked, see below).
//!
//! Input: the IR and solver settings. Output: [`Conflict`]. Each test is a feasibility
//! problem (no objective) on a subset; "feasible" is trusted only when the solution
//! verifies, "infeasible" only when infeasibility is proved by an exactly checked
//! certificate (`Outcome::infeasible_proved`; a certificate that only bounds a radius
//! or holds only with the strict margins is "unknown"), and a subset reported feasible
//! whose point fails verification is recorded
//! as an inconsistency of the solver's verdicts.

use lmi_dsl::ir::LmiProblem;
use lmi_solver::SolverSettings;
use lmi_solver::solve::StatusClass;

/// The verdict of one subset.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Verdict {
    Infeasible,
    Feasible,
    /// Solved but the point does not verify, or the solver failed.
    Unknown,
}

/// The conflict of a proved infeasibility (the report's `conflict`).
#[derive(
    Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema,
)]
pub struct Conflict {
    /// The irreducible infeasible subset, in source order (names).
    pub names: Vec<String>,
    /// Their source lines.
    pub lines: Vec<u32>,
    /// Number of solves used.
    pub solves: usize,
    /// Subsets on which the solver's verdict could not be trusted.
    pub warnings: Vec<String>,
    /// False when the full problem did not come out infeasible again (the filter then
    /// has nothing to explain).
    pub confirmed: bool,
}

fn subset(p: &LmiProblem, keep: &[bool]) -> LmiProblem {
    let mut q = p.clone();
    q.objective = None;
    q.constraints = p
        .constraints
        .iter()
        .zip(keep)
        .filter(|(_, k)| **k)
        .map(|(c, _)| c.clone())
        .collect();
    q
}

fn test(p: &LmiProblem, keep: &[bool], settings: &SolverSettings, solves: &mut usize) -> Verdict {
    *solves += 1;
    let q = subset(p, keep);
    match lmi_solver::run(&q, settings) {
        Ok(o) => match o.status().class() {
            // "Infeasible" is trusted only when proved (see
            // `lmi_solver::certificate::certify`).
            StatusClass::Infeasible if o.infeasible_proved() => Verdict::Infeasible,
            StatusClass::Solved if o.verified() => Verdict::Feasible,
            _ => Verdict::Unknown,
        },
        Err(_) => Verdict::Unknown,
    }
}

/// The deletion filter.
pub fn conflict(p: &LmiProblem, settings: &SolverSettings) -> Conflict {
    let n = p.constraints.len();
    let mut keep = vec![true; n];
    let mut out = Conflict::default();
    if test(p, &keep, settings, &mut out.solves) != Verdict::Infeasible {
        out.warnings.push(
            "the problem without its objective is not reported infeasible: nothing to explain"
                .into(),
        );
        return out;
    }
    out.confirmed = true;
    for i in 0..n {
        keep[i] = false;
        match test(p, &keep, settings, &mut out.solves) {
            Verdict::Infeasible => {}
            Verdict::Feasible => keep[i] = true,
            Verdict::Unknown => {
                keep[i] = true;
                out.warnings.push(format!(
                    "without `{}` the solver's verdict could not be verified; `{}` was kept",
                    p.constraints[i].name, p.constraints[i].name
                ));
            }
        }
    }
    for (c, k) in p.constraints.iter().zip(&keep) {
        if *k {
            out.names.push(c.name.clone());
            out.lines.push(c.loc.line);
        }
    }
    out
}

pub fn report_text(c: &Conflict) -> String {
    let mut s = String::new();
    if c.confirmed {
        s.push_str(&format!(
            "\nconflicting constraints (an irreducible infeasible subset, {} solves):\n",
            c.solves
        ));
        for (n, l) in c.names.iter().zip(&c.lines) {
            s.push_str(&format!("  {n:<18} line {l}\n"));
        }
        if c.warnings.is_empty() {
            s.push_str("  removing any one of these makes the rest feasible\n");
        } else {
            s.push_str("  removing any one of these makes the rest feasible, except where a warning below says a verdict could not be verified\n");
        }
    }
    for w in &c.warnings {
        s.push_str(&format!("  warning: {w}\n"));
    }
    s
}
