//! Feasibility boundaries: `lmi bisect FILE --param NAME --range LO..HI` finds the value
//! of a scalar param at which the spec switches between feasible and infeasible.
//!
//! Monotonicity is assumed and checked at the ends (they must have different verdicts);
//! the spec is parsed once ([`lmi_dsl::Model`]) and every probe elaborates it with the
//! value as a numeric override ([`ParamSource::Value`]) and solves it. "Feasible"
//! means solved and verified, "infeasible" an infeasibility proved by an exactly checked
//! certificate (`Outcome::infeasible_proved`); any other
//! outcome at a probe stops the bisection with that outcome reported, because guessing a
//! side would make the bracket a lie. On the infeasible side of the final bracket the
//! conflicting constraints are named (see `explain`). Quasi-convex objectives (a
//! maximal decay rate, a minimal γ) are bisected the same way through the param that
//! bounds them.
//!
//! [`Boundary::Verified`] (`--boundary verified`) bisects instead between "verified"
//! and "not verified" (any other outcome, certified or not): the boundary of what the
//! tool can verify, which is what a user needs when the solver returns points that fail
//! verification near the boundary instead of certificates. The report says which kind
//! of boundary it found; conflicts are only named at a certified infeasible end.

use lmi_dsl::affine::Mat;
use lmi_dsl::numfmt::fmt_value;
use lmi_dsl::{Model, ParamSource};
use lmi_solver::solve::StatusClass;

use crate::explain::{self, Conflict};
use crate::pipeline;

/// Which boundary [`bisect`] looks for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Boundary {
    /// Verified feasible against certified infeasible (the default).
    #[default]
    Certified,
    /// Verified feasible against everything else.
    Verified,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    Feasible,
    Infeasible,
}

#[derive(Clone, Debug)]
pub struct Probe {
    pub value: f64,
    /// `None`: neither verified feasible nor certified infeasible.
    pub side: Option<Side>,
    pub status: String,
    /// The solver's infeasibility certificate checked out at this probe.
    pub certified_infeasible: bool,
}

#[derive(Clone, Debug)]
pub struct Bisection {
    pub param: String,
    pub probes: Vec<Probe>,
    /// The final bracket: (feasible value, infeasible value).
    pub bracket: Option<(f64, f64)>,
    /// The conflicting constraints at the infeasible end of the bracket.
    pub conflict: Option<Conflict>,
    /// Why the bisection stopped early, if it did.
    pub stopped: Option<String>,
    pub boundary: Boundary,
}

/// The request's params with `param` set to `value` (after, so it wins).
fn params_at(r: &BisectRequest<'_>, value: f64) -> Vec<ParamSource> {
    let mut ps = r.params.to_vec();
    ps.push(ParamSource::Value {
        name: r.param.to_string(),
        value: Mat::scalar(value),
    });
    ps
}

fn probe(r: &BisectRequest<'_>, value: f64) -> Result<Probe, String> {
    let (param, options, boundary) = (r.param, r.options, r.boundary);
    match pipeline::solve_model(r.model, &params_at(r, value), options) {
        Ok(run) => {
            let class = run.outcome.status().class();
            let certified_infeasible = run.outcome.infeasible_proved();
            let side = match (class, boundary) {
                (StatusClass::Solved, _) if run.exit_code() == 0 => Some(Side::Feasible),
                (StatusClass::Infeasible, Boundary::Certified) if certified_infeasible => {
                    Some(Side::Infeasible)
                }
                (_, Boundary::Verified) => Some(Side::Infeasible),
                _ => None,
            };
            let status = if run.exit_code() != 0 && class == StatusClass::Solved {
                "solved but not verified".to_string()
            } else {
                // "infeasible" only when proved; otherwise what the certificate shows.
                lmi_solver::report::status_word(&run.outcome).to_string()
            };
            Ok(Probe {
                value,
                side,
                status,
                certified_infeasible,
            })
        }
        Err(pipeline::RunFailure::Input(c)) => Err(format!(
            "the spec does not compile with {param} = {}: {}",
            fmt_value(value),
            c.diagnostics
                .iter()
                .filter(|d| d.is_error())
                .map(|d| d.message.clone())
                .collect::<Vec<_>>()
                .join("; ")
        )),
        Err(pipeline::RunFailure::Options(_, m)) => Err(m.join("; ")),
        Err(pipeline::RunFailure::Solver(_, m)) => Err(m),
    }
}

/// What to bisect: `param` of the parsed spec `model` (with `params` and `options` as
/// on the command line) over `[lo, hi]`, until the bracket is below `tol`
/// relative to max(1, |value|); `explain` names a conflict at the infeasible end.
#[derive(Clone, Copy, Debug)]
pub struct BisectRequest<'a> {
    pub model: &'a Model,
    pub params: &'a [ParamSource],
    pub param: &'a str,
    pub lo: f64,
    pub hi: f64,
    pub tol: f64,
    pub options: &'a [String],
    pub explain: bool,
    pub boundary: Boundary,
}

/// Bisects as `r` says (see [`BisectRequest`]).
pub fn bisect(r: &BisectRequest<'_>) -> Result<Bisection, String> {
    let (param, lo, hi, tol, explain, boundary) =
        (r.param, r.lo, r.hi, r.tol, r.explain, r.boundary);
    let mut b = Bisection {
        param: param.to_string(),
        probes: Vec::new(),
        bracket: None,
        conflict: None,
        stopped: None,
        boundary,
    };
    let pl = probe(r, lo)?;
    let ph = probe(r, hi)?;
    b.probes.push(pl.clone());
    b.probes.push(ph.clone());
    let (Some(sl), Some(sh)) = (pl.side, ph.side) else {
        b.stopped = Some(
            "an end of the range is neither verified feasible nor certified infeasible".into(),
        );
        return Ok(b);
    };
    if sl == sh {
        b.stopped = Some(format!(
            "both ends are {}: the range does not contain the boundary (or the feasible set is not monotone in `{param}`)",
            if sl == Side::Feasible {
                "feasible"
            } else {
                "infeasible"
            }
        ));
        return Ok(b);
    }
    let (mut feas, mut infeas) = if sl == Side::Feasible {
        (lo, hi)
    } else {
        (hi, lo)
    };
    for _ in 0..200 {
        if (feas - infeas).abs() <= tol * feas.abs().max(infeas.abs()).max(1.0) {
            break;
        }
        let mid = 0.5 * (feas + infeas);
        let p = probe(r, mid)?;
        b.probes.push(p.clone());
        match p.side {
            Some(Side::Feasible) => feas = mid,
            Some(Side::Infeasible) => infeas = mid,
            None => {
                b.stopped = Some(format!(
                    "at {param} = {} the outcome is {}: stopped with the bracket so far",
                    fmt_value(mid),
                    p.status
                ));
                break;
            }
        }
    }
    b.bracket = Some((feas, infeas));
    let outside_certified = b
        .probes
        .iter()
        .rev()
        .find(|p| p.value == infeas)
        .is_some_and(|p| p.certified_infeasible);
    if explain && (boundary == Boundary::Certified || outside_certified) {
        if let Ok(run) = pipeline::solve_model(r.model, &params_at(r, infeas), r.options) {
            let p = run.compilation.problem.as_ref().expect("solved");
            b.conflict = Some(explain::conflict(p, &run.settings));
        }
    }
    Ok(b)
}

pub fn report_text(b: &Bisection) -> String {
    let mut s = String::new();
    s.push_str(&format!(
        "bisection over `{}` ({} solves):\n",
        b.param,
        b.probes.len()
    ));
    for p in &b.probes {
        s.push_str(&format!(
            "  {} = {:<22} {}\n",
            b.param,
            fmt_value(p.value),
            match p.side {
                Some(Side::Feasible) => "feasible (verified)".to_string(),
                Some(Side::Infeasible) if p.certified_infeasible => {
                    "infeasible (certificate checked)".to_string()
                }
                Some(Side::Infeasible) if b.boundary == Boundary::Verified => {
                    format!("not verified ({})", p.status)
                }
                Some(Side::Infeasible) => "infeasible".to_string(),
                None => p.status.clone(),
            }
        ));
    }
    if let Some((f, i)) = b.bracket {
        match b.boundary {
            Boundary::Certified => s.push_str(&format!(
                "bracket: feasible at {} = {}, infeasible at {} = {}\n",
                b.param,
                fmt_value(f),
                b.param,
                fmt_value(i)
            )),
            Boundary::Verified => s.push_str(&format!(
                "bracket: verified at {} = {}, not verified at {} = {} (the boundary of what lmi verifies, not a certified infeasibility boundary)\n",
                b.param,
                fmt_value(f),
                b.param,
                fmt_value(i)
            )),
        }
    }
    if let Some(r) = &b.stopped {
        s.push_str(&format!("stopped: {r}\n"));
    }
    if let Some(c) = &b.conflict {
        s.push_str(&explain::report_text(c));
    }
    s
}
