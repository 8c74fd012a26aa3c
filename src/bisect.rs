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
#[derive(
    Clone,
    Copy,
    Debug,
    PartialEq,
    Eq,
    Default,
    serde::Serialize,
    serde::Deserialize,
    schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum Boundary {
    /// Verified feasible against certified infeasible (the default).
    #[default]
    Certified,
    /// Verified feasible against everything else.
    Verified,
}

/// The side of the boundary a probe fell on.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    Feasible,
    Infeasible,
}

/// One solve of the bisection.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct Probe {
    pub value: f64,
    /// `None`: neither verified feasible nor certified infeasible.
    pub side: Option<Side>,
    /// The run's status word, or `solved but not verified`.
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
    crate::progress::say(format!(
        "bisecting `{}`: solving at {}",
        r.param,
        lmi_dsl::numfmt::fmt_value(value)
    ));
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
                lmi_solver::report::status_of(&run.outcome)
                    .as_str()
                    .to_string()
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
        // Halves first: `0.5 * (a + b)` overflows to inf for ends above ~9e307.
        let mid = 0.5 * feas + 0.5 * infeas;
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

/// Version tag of `lmi bisect --json`; bumped whenever its schema changes.
pub const BISECT_FORMAT: &str = "lmi-bisect/1";

/// The final bracket of a bisection.
#[derive(
    Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema,
)]
pub struct Bracket {
    /// The value verified feasible.
    pub feasible: f64,
    /// The value certified infeasible (`boundary = certified`) or not verified
    /// (`boundary = verified`).
    pub infeasible: f64,
}

/// The report of one `lmi bisect` (`--json`), one typed value like `lmi::report::Report`;
/// schema at `docs/schema/lmi-bisect.schema.json`.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
#[schemars(title = "lmi-bisect")]
pub struct BisectReport {
    /// `lmi-bisect/1`.
    pub format: String,
    pub file: String,
    pub param: String,
    pub boundary: Boundary,
    /// Every solve, in order (the two ends first).
    pub probes: Vec<Probe>,
    /// `null` when the bisection could not bracket the boundary.
    pub bracket: Option<Bracket>,
    /// The conflicting constraints at the infeasible end (certified only).
    pub conflict: Option<Conflict>,
    /// Why the bisection stopped early, if it did.
    pub stopped: Option<String>,
    /// 0 with a bracket and no early stop, else 4.
    pub exit_code: i32,
}

impl BisectReport {
    pub fn new(file: &str, b: &Bisection) -> BisectReport {
        BisectReport {
            format: BISECT_FORMAT.to_string(),
            file: file.to_string(),
            param: b.param.clone(),
            boundary: b.boundary,
            probes: b.probes.clone(),
            bracket: b.bracket.map(|(feasible, infeasible)| Bracket {
                feasible,
                infeasible,
            }),
            conflict: b.conflict.clone(),
            stopped: b.stopped.clone(),
            exit_code: if b.bracket.is_some() && b.stopped.is_none() {
                0
            } else {
                4
            },
        }
    }

    /// The JSON text, pretty-printed, with a final newline.
    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).expect("a report serialises");
        s.push('\n');
        s
    }
}

/// The JSON Schema of [`BisectReport`] (`docs/schema/lmi-bisect.schema.json`).
pub fn schema() -> String {
    crate::report::schema_text(schemars::schema_for!(BisectReport), BISECT_FORMAT)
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
