//! The solve section of a report, typed: built once from the original problem and an
//! [`Outcome`] ([`SolveSection::new`]), rendered as text ([`SolveSection::render_text`])
//! and serialised by serde, flattened into the driver's one report (`lmi::report`,
//! schema `docs/schema/lmi-report.schema.json`, generated from these types). Also the
//! status words ([`Status`]) and the exit code of each ([`Status::exit_code`]).
//!
//! Stage: original `&LmiProblem` + [`Outcome`] → [`SolveSection`] → text / JSON.
//! Numbers that are not finite are written as JSON `null` ([`Num`]).

use std::collections::BTreeMap;
use std::fmt::Write as _;

use lmi_ir::ir::{DenseMatrix, LmiProblem, Relation, Sense};
use lmi_ir::numfmt::fmt_report;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::Outcome;
use crate::certificate::Claim;
use crate::solve::{Certificate, ScalingMode, StatusClass};
use crate::strategy::Pass;
use crate::verify::{ConstraintCheck, Evidence};

/// A number of a report: JSON `null` when it is not finite (JSON has no `inf`/`NaN`),
/// read back as NaN.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Num(pub f64);

impl Serialize for Num {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        if self.0.is_finite() {
            s.serialize_f64(self.0)
        } else {
            s.serialize_none()
        }
    }
}

impl<'de> Deserialize<'de> for Num {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        Ok(Num(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN)))
    }
}

impl JsonSchema for Num {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "Num".into()
    }
    fn json_schema(_: &mut schemars::SchemaGenerator) -> schemars::Schema {
        schemars::json_schema!({
            "description": "A number; null when it is not finite (inf, NaN).",
            "type": ["number", "null"]
        })
    }
}

/// A matrix of a report: a number for 1x1, else its rows.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(untagged)]
pub enum MatrixValue {
    Scalar(Num),
    Rows(Vec<Vec<Num>>),
}

impl MatrixValue {
    pub fn from_dense(m: &DenseMatrix) -> MatrixValue {
        MatrixValue::from_row_major(m.rows, m.cols, &m.data)
    }

    pub fn from_row_major(rows: usize, cols: usize, data: &[f64]) -> MatrixValue {
        if rows == 1 && cols == 1 {
            return MatrixValue::Scalar(Num(data[0]));
        }
        MatrixValue::Rows(
            (0..rows)
                .map(|i| (0..cols).map(|j| Num(data[i * cols + j])).collect())
                .collect(),
        )
    }

    /// `(rows, cols)`.
    pub fn shape(&self) -> (usize, usize) {
        match self {
            MatrixValue::Scalar(_) => (1, 1),
            MatrixValue::Rows(r) => (r.len(), r.first().map_or(0, Vec::len)),
        }
    }

    /// The matrix as right-aligned rows of [`fmt_report`] numbers, two spaces apart.
    pub fn lines(&self) -> Vec<String> {
        let rows: Vec<Vec<f64>> = match self {
            MatrixValue::Scalar(x) => vec![vec![x.0]],
            MatrixValue::Rows(r) => r.iter().map(|r| r.iter().map(|x| x.0).collect()).collect(),
        };
        let cells: Vec<Vec<String>> = rows
            .iter()
            .map(|r| r.iter().map(|&v| fmt_report(v)).collect())
            .collect();
        let width = cells.iter().flatten().map(String::len).max().unwrap_or(1);
        cells
            .iter()
            .map(|r| {
                r.iter()
                    .map(|c| format!("{c:>width$}"))
                    .collect::<Vec<_>>()
                    .join("  ")
            })
            .collect()
    }
}

pub use lmi_ir::status::Status;

/// The status of a solve alone ([`Status::ControllerNotVerified`] is the driver's).
pub fn status_of(outcome: &Outcome) -> Status {
    if outcome.verified() {
        return Status::Solved;
    }
    match outcome.status().class() {
        StatusClass::Infeasible => match outcome.certificate_check.as_ref().map(|c| c.claim) {
            Some(Claim::Infeasible) => Status::Infeasible,
            Some(Claim::InfeasibleWithMargin) => Status::InfeasibleWithMargin,
            Some(Claim::NoPointWithin) => Status::NoPointWithin,
            _ => Status::InfeasibleUnproven,
        },
        StatusClass::Solved | StatusClass::Failed => Status::Failed,
        StatusClass::Unbounded => Status::Unbounded,
    }
}

/// The exit code of a solve alone ([`status_of`], [`Status::exit_code`]).
pub fn exit_code(outcome: &Outcome) -> i32 {
    status_of(outcome).exit_code()
}

/// The verdict word of one original constraint.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ConstraintVerdict {
    /// An exact/rigorous proof (see `proof`).
    Proved,
    /// In f64 evaluation.
    Holds,
    /// Within `tol`.
    HoldsWithinTol,
    Violated,
}

impl ConstraintVerdict {
    fn of(v: &crate::Verdict) -> ConstraintVerdict {
        use crate::Verdict as V;
        match v {
            V::Proved => ConstraintVerdict::Proved,
            V::Holds => ConstraintVerdict::Holds,
            V::HoldsWithinTol => ConstraintVerdict::HoldsWithinTol,
            _ => ConstraintVerdict::Violated,
        }
    }

    pub fn as_str(self) -> &'static str {
        match self {
            ConstraintVerdict::Proved => "proved",
            ConstraintVerdict::Holds => "holds",
            ConstraintVerdict::HoldsWithinTol => "holds_within_tol",
            ConstraintVerdict::Violated => "violated",
        }
    }
}

/// One ORIGINAL constraint (before reduction), in source order.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ConstraintReport {
    pub name: String,
    pub line: u32,
    pub relation: Relation,
    /// A strict LMI (`>`/`<`): checked with its margin.
    pub strict: bool,
    pub rows: usize,
    pub cols: usize,
    /// `null`: not checked (no primal point).
    pub holds: Option<bool>,
    /// `null`: not checked. Verified = none is violated.
    pub verdict: Option<ConstraintVerdict>,
    /// LMIs only: the scaled, sign-adjusted smallest eigenvalue.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_eig: Option<Num>,
    /// Equalities only: the largest |entry|.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub residual: Option<Num>,
    /// Equalities only: the largest entry relative to its terms.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rel_residual: Option<Num>,
    /// μ of a strict LMI.
    pub margin: Option<f64>,
    /// The tolerance the verdict used.
    pub tol: Option<f64>,
    /// The rigorous check: method and outcome, e.g. "exact proved positive definite".
    pub proof: Option<String>,
    /// A strict LMI whose margin was not proved, but which is proved positive
    /// definite exactly without it (the strict inequality as written holds).
    pub definite_without_margin: bool,
}

/// The recomputation of the objective at the point.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ObjectiveReport {
    pub sense: Sense,
    /// User sense, constant included.
    pub value: Num,
    /// Recomputed from the IR at the point (`null`: no point checked).
    pub recomputed: Option<Num>,
    /// The solver's, in the user's sense.
    pub solver: Option<Num>,
    pub consistent: Option<bool>,
}

/// The optimality evidence of the reported attempt, in original units (of the optimum
/// before centring): primal against the projected dual point.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct OptimalityReport {
    /// Relative primal-dual gap, the dual residual included.
    pub rel_gap: Num,
    /// User sense.
    pub primal: Num,
    /// User sense (the projected dual point).
    pub dual: Num,
    /// The tolerance applied (x100 for an attempt with relaxed gap tolerances).
    pub tol: f64,
    pub relaxed: bool,
    pub optimal: bool,
}

/// A constraint's weight in an infeasibility certificate (largest |z| over its rows).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct CertificateWeight {
    pub constraint: String,
    pub weight: Num,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum CertificateKind {
    /// `z` in the dual cone with `A'z ~ 0`, `b'z < 0`.
    PrimalInfeasible,
    /// A ray `x` with `q'x < 0`.
    DualInfeasible,
}

/// The solver's infeasibility or unboundedness certificate and its check.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct CertificateReport {
    pub kind: CertificateKind,
    /// `b'z` resp. `q'x` as returned.
    pub value: Num,
    /// Infeasibility proved exactly.
    pub verified: bool,
    /// What the certificate shows (`none` when not checked).
    pub claim: Claim,
    /// No feasible x with |x|_inf < radius (rigorous); `null` for an exact certificate.
    pub radius: Option<Num>,
    /// The certificate relies on the strict margins.
    pub needs_margin: bool,
    /// The constraints with a nonzero exact multiplier (empty unless proved):
    /// together infeasible.
    pub support: Vec<String>,
    /// After projection onto the dual cone, unscaled: `b'z` (`null`: not checked).
    pub checked_value: Option<Num>,
    /// `|A'z|_1` after projection, or the relative cone violation of `-Ax` for a ray.
    pub residual: Option<Num>,
    /// The exact repair's account of itself, when it ran.
    pub exact_note: Option<String>,
    /// Wall-clock milliseconds of the exact repair.
    pub exact_ms: Option<f64>,
    /// Primal certificates: the constraints it involves, by weight.
    pub weights: Vec<CertificateWeight>,
}

/// What the solver returned for the reported attempt.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct SolverReport {
    pub iterations: u32,
    pub solve_time_s: f64,
    /// Clarabel's status name of the reported attempt's solve.
    pub status_raw: String,
    /// The reported answer is the margin problem's (see the strategy).
    pub on_margin_problem: bool,
    /// User sense (sign and constant applied).
    pub primal_objective: Num,
    pub dual_objective: Num,
    pub certificate: Option<CertificateReport>,
}

/// One solve of the strategy.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct AttemptReport {
    pub pass: Pass,
    /// Gap tolerances x100.
    pub relaxed: bool,
    pub status_raw: String,
    pub iterations: u32,
    pub solve_time_s: f64,
    pub verified: bool,
    /// The strategy's f64 screening of a certificate (not the proof).
    pub certificate_valid: Option<bool>,
    /// Original units (see verify::check_optimality).
    pub optimality_gap: Option<Num>,
    /// max|A|/min|A| of the data the solver saw.
    pub a_ratio: Num,
    /// Optimal to the attempt's own tolerance (relaxed attempts: x`RELAX_GAP`); true
    /// without optimality evidence.
    pub optimal: bool,
    /// Smallest and largest variable factor of a scaled pass (`null`: identity).
    pub variable_factors: Option<[Num; 2]>,
    /// Smallest and largest congruence factor of a scaled pass (`null`: identity).
    pub congruence_factors: Option<[Num; 2]>,
    /// The margin pass: the largest extra margin `t` found.
    pub margin_gain: Option<Num>,
    /// The bisection pass on the objective.
    pub bisection: Option<BisectionPass>,
    /// Why the point did not verify: the weakest constraint (`null`: verified, a
    /// certificate, or no point).
    pub weakest: Option<Weakest>,
}

/// The bisection pass on the objective: its number of objective-bounded margin
/// problems, none verified with the objective bounded by `bound` (a search bound, not
/// a proved lower bound; user sense).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct BisectionPass {
    pub problems: usize,
    pub bound: Num,
}

/// The weakest constraint of a point that did not verify.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Weakest {
    /// Violated by `by` (relative; see the verification).
    Violated { by: Num },
    /// The constraints hold, the recomputed objective does not match the solver's.
    ObjectiveInconsistent,
}

/// The centring re-solve (see `strategy`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct CentringReport {
    pub tau: f64,
    pub optimum: Num,
    pub objective: Num,
    pub margin_gain: Num,
    pub adopted: bool,
    pub optimum_verified: bool,
    pub skipped: Option<String>,
    /// The centring solve's raw Clarabel status and iterations.
    pub status_raw: String,
    pub iterations: u32,
}

/// Attempts from `first_attempt` on took the margin's `D` from the entry sizes at the
/// point of attempt `from` (both 0-based).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
pub struct RemarginReport {
    pub first_attempt: usize,
    pub from: usize,
}

/// The scaling passes, fallbacks and centring that produced the answer.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct StrategyReport {
    pub scaling: ScalingMode,
    pub attempts: Vec<AttemptReport>,
    /// Index of the reported attempt.
    pub chosen: usize,
    pub centring: Option<CentringReport>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub margin_from_point: Option<RemarginReport>,
}

impl StrategyReport {
    /// One readable line per attempt and for centring (the text report's strategy
    /// section), rendered from the typed fields.
    pub fn lines(&self) -> Vec<String> {
        use lmi_ir::numfmt::fmt_report;
        let mut out = Vec::new();
        let range = |r: Option<[Num; 2]>| {
            r.map_or("1".to_string(), |[lo, hi]| {
                format!("{} … {}", fmt_report(lo.0), fmt_report(hi.0))
            })
        };
        for (k, a) in self.attempts.iter().enumerate() {
            let what = match a.pass {
                Pass::Unscaled => "unscaled".to_string(),
                Pass::Bisection => format!(
                    "bisection on the objective ({} objective-bounded margin problems{})",
                    a.bisection.as_ref().map_or(0, |b| b.problems),
                    a.bisection.as_ref().map_or(String::new(), |b| format!(
                        "; none verified with the objective bounded by {} (a search bound, \
                         not a proved lower bound)",
                        fmt_report(b.bound.0)
                    ))
                ),
                Pass::Margin => format!(
                    "margin problem (objective dropped, strict margin maximised{})",
                    a.margin_gain.map_or(String::new(), |t| format!(
                        ": extra margin t = {}",
                        fmt_report(t.0)
                    ))
                ),
                p => format!(
                    "scaled ({} pass: variable factors {}, congruence factors {})",
                    p.as_str(),
                    range(a.variable_factors),
                    range(a.congruence_factors)
                ),
            };
            let verdict = if a.verified {
                match a.optimality_gap {
                    Some(gap) => format!(
                        "verified, optimality gap in original units {}{}",
                        fmt_report(gap.0),
                        if a.optimal {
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
                match &a.weakest {
                    Some(Weakest::Violated { by }) => {
                        format!("not verified (violated by {})", fmt_report(by.0))
                    }
                    Some(Weakest::ObjectiveInconsistent) => {
                        "not verified (objective inconsistent)".to_string()
                    }
                    None => "no point".to_string(),
                }
            };
            let what = match self.margin_from_point {
                Some(RemarginReport {
                    first_attempt,
                    from,
                }) if k >= first_attempt => format!(
                    "{what}, margin D from the entry sizes at solve {}'s point",
                    from + 1
                ),
                _ => what,
            };
            out.push(format!(
                "solve {}: {what}{}, |A| range {:.1e}: {} in {} iterations, {verdict}{}",
                k + 1,
                if a.relaxed {
                    format!(", gap tolerances relaxed x{}", crate::strategy::RELAX_GAP)
                } else {
                    String::new()
                },
                a.a_ratio.0,
                a.status_raw,
                a.iterations,
                if k == self.chosen { " [reported]" } else { "" }
            ));
        }
        if let Some(c) = &self.centring {
            out.push(match &c.skipped {
                Some(why) => format!("centring (tau {}): skipped, {why}", fmt_report(c.tau)),
                None => format!(
                    "centring (tau {}): optimum {}, centred objective {}, margin gain {}, {} in {} iterations, {}",
                    fmt_report(c.tau),
                    fmt_report(c.optimum.0),
                    fmt_report(c.objective.0),
                    fmt_report(c.margin_gain.0),
                    c.status_raw,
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

/// The solve section (see the module docs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct SolveSection {
    /// User sense, constant included; `null`: no objective or no primal point.
    pub objective: Option<Num>,
    /// The relative primal-dual gap in original units; `null`: no objective/point.
    pub optimality_gap: Option<Num>,
    /// `optimality_gap` within its tolerance; `null`: no objective/point.
    pub optimal: Option<bool>,
    /// When a point did not verify: the violated constraints and a diagnosis.
    pub likely_cause: Option<String>,
    /// A primal point was checked against the original constraints.
    pub point_checked: bool,
    /// Every original constraint holds at the point (at least within tolerance).
    pub constraints_hold: Option<bool>,
    pub objective_check: Option<ObjectiveReport>,
    pub optimality: Option<OptimalityReport>,
    /// Every declared variable at the point, by name; `{}` without a primal point.
    pub variables: BTreeMap<String, MatrixValue>,
    pub constraints: Vec<ConstraintReport>,
    pub solver: SolverReport,
    pub strategy: StrategyReport,
    pub notes: Vec<String>,
}

/// Per-cone size of the certificate `z` (largest |zᵣ| over the cone's rows), for
/// naming the constraints an infeasibility certificate rests on.
fn certificate_weights(outcome: &Outcome) -> Vec<CertificateWeight> {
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
        .map(|n| (n, by_name[n]))
        .filter(|(_, w)| *w > 1e-6 * top && *w > 0.0)
        .map(|(n, w)| CertificateWeight {
            constraint: n.to_string(),
            weight: Num(w),
        })
        .collect()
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
        why.push("no solver attempt converged to its tolerances (see the solver's attempts): the problem is near-infeasible or numerically hard at this data".to_string());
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

fn constraint_report(
    outcome: &Outcome,
    k: usize,
    c: &lmi_ir::ir::Constraint,
    chk: Option<&ConstraintCheck>,
) -> ConstraintReport {
    let mut r = ConstraintReport {
        name: c.name.clone(),
        line: c.loc.line,
        relation: c.relation,
        strict: c.strict && c.is_lmi(),
        rows: c.matrix.rows,
        cols: c.matrix.cols,
        holds: chk.map(|x| x.verdict.holds()),
        verdict: chk.map(|x| ConstraintVerdict::of(&x.verdict)),
        min_eig: None,
        residual: None,
        rel_residual: None,
        margin: None,
        tol: None,
        proof: chk.and_then(|x| x.proof.as_ref()).map(|p| p.text()),
        definite_without_margin: chk.and_then(|x| x.proof.as_ref()).is_some_and(|p| {
            matches!(
                p,
                crate::verify::Proof::Lmi {
                    definite: Some(d),
                    ..
                } if d.method == crate::proof::ProofMethod::Exact
                    && d.outcome == crate::proof::ProofOutcome::Proved { definite: true }
            )
        }),
    };
    match chk.map(|x| &x.evidence) {
        Some(Evidence::Lmi {
            min_eig,
            margin,
            tol,
            ..
        }) => {
            r.min_eig = Some(Num(*min_eig));
            r.margin = *margin;
            r.tol = Some(*tol);
        }
        Some(Evidence::Equality {
            max_abs,
            max_rel,
            tol,
            ..
        }) => {
            r.residual = Some(Num(*max_abs));
            r.rel_residual = Some(Num(*max_rel));
            r.tol = Some(*tol);
        }
        None if c.is_lmi() && c.strict => {
            r.margin = outcome
                .compiled
                .provenance
                .cones
                .iter()
                .find(|o| o.original == k)
                .and_then(|o| o.margin.as_ref().map(|m| m.mu));
        }
        None => {}
    }
    r
}

fn certificate_report(outcome: &Outcome, c: Certificate) -> CertificateReport {
    let chk = outcome.certificate_check.as_ref();
    let (kind, value) = match c {
        Certificate::PrimalInfeasible { b_dot_z } => (CertificateKind::PrimalInfeasible, b_dot_z),
        Certificate::DualInfeasible { q_dot_x } => (CertificateKind::DualInfeasible, q_dot_x),
    };
    let exact = chk.and_then(|c| c.exact.as_ref());
    CertificateReport {
        kind,
        value: Num(value),
        verified: chk.is_some_and(|c| c.valid),
        claim: chk.map_or(Claim::Nothing, |c| c.claim),
        radius: chk.and_then(|c| c.radius.is_finite().then_some(Num(c.radius))),
        needs_margin: chk.is_some_and(|c| c.needs_margin),
        support: exact
            .filter(|e| e.proved)
            .map_or_else(Vec::new, |e| e.support.clone()),
        checked_value: chk.map(|c| Num(c.value)),
        residual: chk.map(|c| Num(c.residual)),
        exact_note: exact.map(|e| e.note.clone()),
        exact_ms: exact.map(|e| (e.seconds * 1e3 * 1e3).round() / 1e3),
        weights: match kind {
            CertificateKind::PrimalInfeasible => certificate_weights(outcome),
            CertificateKind::DualInfeasible => Vec::new(),
        },
    }
}

fn strategy_report(outcome: &Outcome) -> StrategyReport {
    let st = &outcome.strategy;
    StrategyReport {
        scaling: st.mode,
        attempts: st
            .attempts
            .iter()
            .map(|a| AttemptReport {
                pass: a.pass,
                relaxed: a.relaxed,
                status_raw: a.status.raw_name().to_string(),
                iterations: a.iterations,
                solve_time_s: a.solve_time_s,
                verified: a.verified,
                certificate_valid: a.certificate_valid,
                optimality_gap: a.optimality.as_ref().map(|o| Num(o.rel_gap)),
                a_ratio: Num(a.a_ratio),
                optimal: a.optimal(),
                variable_factors: a.dx_range.map(|(lo, hi)| [Num(lo), Num(hi)]),
                congruence_factors: a.t_range.map(|(lo, hi)| [Num(lo), Num(hi)]),
                margin_gain: a.margin_gain.map(Num),
                bisection: a.bisection.map(|(problems, bound)| BisectionPass {
                    problems,
                    bound: Num(bound),
                }),
                weakest: match a.weakest {
                    _ if a.verified => None,
                    Some(crate::Verdict::Violated { by }) => {
                        Some(Weakest::Violated { by: Num(by) })
                    }
                    Some(_) => Some(Weakest::ObjectiveInconsistent),
                    None => None,
                },
            })
            .collect(),
        chosen: st.chosen,
        centring: st.centring.as_ref().map(|c| CentringReport {
            tau: c.tau,
            optimum: Num(c.optimum),
            objective: Num(c.objective),
            margin_gain: Num(c.margin_gain),
            adopted: c.adopted,
            optimum_verified: c.optimum_verified,
            skipped: c.skipped.map(str::to_string),
            status_raw: c.status.raw_name().to_string(),
            iterations: c.iterations,
        }),
        margin_from_point: st.remargin.map(|(first_attempt, from)| RemarginReport {
            first_attempt,
            from,
        }),
    }
}

impl SolveSection {
    /// The section of a run that produced no outcome at all (the solver failed or
    /// panicked before any attempt finished): no point, no solve, `error` as the
    /// likely cause and the one note. Nothing in it claims a solve took place.
    pub fn failed(error: &str) -> SolveSection {
        SolveSection {
            objective: None,
            optimality_gap: None,
            optimal: None,
            likely_cause: Some(error.to_string()),
            point_checked: false,
            constraints_hold: None,
            objective_check: None,
            optimality: None,
            variables: BTreeMap::new(),
            constraints: Vec::new(),
            solver: SolverReport {
                iterations: 0,
                solve_time_s: 0.0,
                status_raw: "none".into(),
                on_margin_problem: false,
                primal_objective: Num(f64::NAN),
                dual_objective: Num(f64::NAN),
                certificate: None,
            },
            strategy: StrategyReport {
                scaling: crate::solve::ScalingMode::Auto,
                attempts: Vec::new(),
                chosen: 0,
                centring: None,
                margin_from_point: None,
            },
            notes: vec![format!("the solver failed: {error}")],
        }
    }

    /// The section of `outcome`, a run of `problem` (the ORIGINAL problem).
    pub fn new(problem: &LmiProblem, outcome: &Outcome) -> SolveSection {
        let raw = &outcome.raw;
        let conic = &outcome.compiled.conic;
        // Solver objectives are in conic sense (minimise qᵀx); report them in the user's.
        let user = |v: f64| conic.obj_sign * v + conic.obj_const;
        let checks = outcome.verification.as_ref().map(|v| &v.constraints);
        let chosen = outcome.strategy.chosen();
        let on_margin = chosen.pass == Pass::Margin;
        let objective = outcome.solution.as_ref().and_then(|s| s.objective);
        let objective_check = problem.objective.as_ref().zip(objective).map(|(o, value)| {
            let c = outcome
                .verification
                .as_ref()
                .and_then(|v| v.objective.as_ref());
            ObjectiveReport {
                sense: o.sense,
                value: Num(value),
                recomputed: c.map(|c| Num(c.recomputed)),
                solver: c.map(|c| Num(c.reported)),
                consistent: c.map(|c| c.consistent),
            }
        });
        let optimality = objective_check
            .as_ref()
            .and(chosen.optimality.as_ref())
            .map(|o| OptimalityReport {
                rel_gap: Num(o.rel_gap),
                primal: Num(user(o.primal)),
                dual: Num(user(o.dual)),
                tol: chosen.optimality_tol(),
                relaxed: chosen.relaxed,
                optimal: chosen.optimal(),
            });
        SolveSection {
            objective: objective.map(Num),
            optimality_gap: chosen.optimality.as_ref().map(|o| Num(o.rel_gap)),
            optimal: chosen.optimality.as_ref().map(|_| chosen.optimal()),
            likely_cause: likely_cause(outcome),
            point_checked: outcome.verification.is_some(),
            constraints_hold: outcome.verification.as_ref().map(|v| v.verdict.holds()),
            objective_check,
            optimality,
            variables: outcome
                .solution
                .as_ref()
                .map(|s| {
                    s.variables
                        .iter()
                        .map(|(n, m)| (n.clone(), MatrixValue::from_dense(m)))
                        .collect()
                })
                .unwrap_or_default(),
            constraints: problem
                .constraints
                .iter()
                .enumerate()
                .map(|(k, c)| constraint_report(outcome, k, c, checks.and_then(|v| v.get(k))))
                .collect(),
            solver: SolverReport {
                iterations: raw.iterations,
                solve_time_s: raw.solve_time_s,
                status_raw: if on_margin { chosen.status } else { raw.status }
                    .raw_name()
                    .to_string(),
                on_margin_problem: on_margin,
                primal_objective: Num(user(raw.obj_primal)),
                dual_objective: Num(user(raw.obj_dual)),
                certificate: raw.certificate.map(|c| certificate_report(outcome, c)),
            },
            strategy: strategy_report(outcome),
            notes: outcome.compiled.notes.clone(),
        }
    }

    /// The `verified:` line's words for a run with this `status`.
    fn verified_words(&self, status: Status) -> String {
        match status {
            Status::Solved => "yes".into(),
            Status::ControllerNotVerified => {
                "no (the point verified, but a recovered controller did not: see the checks in original coordinates)".into()
            }
            _ if !self.point_checked => "no (no primal point to check)".into(),
            _ if self.constraints_hold == Some(false) => "no (a constraint is violated)".into(),
            _ => "no (objective inconsistent with the solver's)".into(),
        }
    }

    /// The readable report of the solve: `file`, the run's `status` (decided by the
    /// caller, see [`Status`]) and the solver's stage times.
    pub fn render_text(&self, file: &str, status: Status, t: &crate::Timings) -> String {
        let mut out = String::new();
        let s = &self.solver;
        let _ = writeln!(out, "file: {file}");
        let _ = writeln!(
            out,
            "status: {} (solver status {}{}, {} iterations, {})",
            status.as_str(),
            s.status_raw,
            if s.on_margin_problem {
                " on the margin problem"
            } else {
                ""
            },
            s.iterations,
            ms(s.solve_time_s)
        );
        let _ = writeln!(out, "verified: {}", self.verified_words(status));
        if let Some(cause) = &self.likely_cause {
            let _ = writeln!(out, "likely cause: {cause}");
        }
        if let Some(o) = &self.objective_check {
            let sense = match o.sense {
                Sense::Minimize => "minimize",
                Sense::Maximize => "maximize",
            };
            let check = match (o.recomputed, o.solver, o.consistent) {
                (Some(r), Some(sv), Some(ok)) => format!(
                    " (recomputed {}, solver {}{})",
                    fmt_report(r.0),
                    fmt_report(sv.0),
                    if ok { "" } else { ", INCONSISTENT" }
                ),
                _ => String::new(),
            };
            let _ = writeln!(out, "objective: {sense} {}{check}", fmt_report(o.value.0));
        }
        if let Some(o) = &self.optimality {
            let _ = writeln!(
                out,
                "optimality: relative gap {} in original units (primal {}, projected dual {}; tolerance {}{}): {}",
                fmt_report(o.rel_gap.0),
                fmt_report(o.primal.0),
                fmt_report(o.dual.0),
                fmt_report(o.tol),
                if o.relaxed {
                    ", relaxed with the gap tolerances"
                } else {
                    ""
                },
                if o.optimal {
                    "optimal to tolerance"
                } else {
                    "NOT shown optimal to tolerance"
                }
            );
        }
        if let Some(c) = &s.certificate {
            certificate_text(&mut out, c);
        }
        let _ = writeln!(out, "\nconstraints:");
        for c in &self.constraints {
            constraint_text(&mut out, c);
        }
        if !self.variables.is_empty() || self.point_checked {
            let _ = writeln!(out, "\nvariables:");
            for (name, m) in &self.variables {
                let lines = m.lines();
                let (r, c) = m.shape();
                if (r, c) == (1, 1) {
                    let _ = writeln!(out, "  {name} = {}", lines[0].trim());
                } else {
                    let _ = writeln!(out, "  {name} ({r}x{c}) =");
                    for l in lines {
                        let _ = writeln!(out, "    [ {l} ]");
                    }
                }
            }
        }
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
            self.strategy.scaling.as_str()
        );
        for l in self.strategy.lines() {
            let _ = writeln!(out, "  {l}");
        }
        if !self.notes.is_empty() {
            let _ = writeln!(out, "notes:");
            for n in &self.notes {
                let _ = writeln!(out, "  {n}");
            }
        }
        out
    }
}

fn ms(s: f64) -> String {
    format!("{:.3} ms", s * 1e3)
}

fn relation_word(r: Relation) -> &'static str {
    match r {
        Relation::Psd => "psd",
        Relation::Nsd => "nsd",
        Relation::Eq => "eq",
    }
}

fn constraint_text(out: &mut String, c: &ConstraintReport) {
    let rel = format!(
        "{}{}",
        if c.strict { "strict " } else { "" },
        relation_word(c.relation)
    );
    let size = format!("{}x{}", c.rows, c.cols);
    let Some(verdict) = c.verdict else {
        let _ = writeln!(
            out,
            "  {:<16} line {:<4} {:<10} {:<7} not checked",
            c.name, c.line, rel, size
        );
        return;
    };
    let f = |x: Option<Num>| fmt_report(x.map_or(f64::NAN, |n| n.0));
    let tol = fmt_report(c.tol.unwrap_or(f64::NAN));
    let numbers = match (c.min_eig, c.margin) {
        (Some(e), Some(mu)) => format!(
            "min eig (scaled) {}, margin {}, tol {tol}",
            f(Some(e)),
            fmt_report(mu)
        ),
        (Some(e), None) => format!("min eig (scaled) {}, tol {tol}", f(Some(e))),
        (None, _) => format!(
            "residual {}, relative {}, tol {tol}",
            f(c.residual),
            f(c.rel_residual)
        ),
    };
    let proof = c
        .proof
        .as_ref()
        .map(|p| format!("; proof: {p}"))
        .unwrap_or_default();
    let _ = writeln!(
        out,
        "  {:<16} line {:<4} {:<10} {:<7} {:<16} {numbers}{proof}",
        c.name,
        c.line,
        rel,
        size,
        verdict.as_str(),
    );
}

fn certificate_text(out: &mut String, c: &CertificateReport) {
    let f = |x: Option<Num>| fmt_report(x.map_or(f64::NAN, |n| n.0));
    match c.kind {
        CertificateKind::PrimalInfeasible => {
            let _ = writeln!(
                out,
                "certificate: primal infeasibility, b'z = {} (z in the dual cone, A'z ~ 0)",
                fmt_report(c.value.0)
            );
            if c.checked_value.is_some() {
                let claim = match c.claim {
                    Claim::Infeasible => "valid: infeasibility proved (exact certificate)".to_string(),
                    Claim::InfeasibleWithMargin => "infeasible WITH THE MARGIN only: no point satisfies the strict LMIs with their margins (exact certificate); NOT proved infeasible".to_string(),
                    Claim::NoPointWithin => format!(
                        "NOT valid as a proof of infeasibility: no feasible point with |x|_inf < {} (rigorous bound), a feasible point may exist beyond",
                        f(c.radius)
                    ),
                    Claim::Nothing | Claim::Ray => "NOT valid: it shows nothing".to_string(),
                };
                let _ = writeln!(
                    out,
                    "  certificate check: {claim} (after projection onto the dual cone, unscaled: b'z = {}, |A'z|_1 = {})",
                    f(c.checked_value),
                    f(c.residual),
                );
                if let Some(note) = &c.exact_note {
                    let _ = writeln!(
                        out,
                        "  exact repair: {note} ({} ms)",
                        fmt_report(c.exact_ms.unwrap_or(f64::NAN))
                    );
                    if !c.support.is_empty() {
                        let _ = writeln!(
                            out,
                            "  constraints with a nonzero exact multiplier (together infeasible, by the certificate): {}",
                            c.support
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
            let names: Vec<String> = c
                .weights
                .iter()
                .map(|w| format!("`{}` ({})", w.constraint, fmt_report(w.weight.0)))
                .collect();
            if !names.is_empty() {
                let _ = writeln!(
                    out,
                    "  constraints in the certificate (max |z|): {}",
                    names.join(", ")
                );
            }
        }
        CertificateKind::DualInfeasible => {
            let _ = writeln!(
                out,
                "certificate: unbounded direction x with q'x = {} (objective decreases along it)",
                fmt_report(c.value.0)
            );
            if c.residual.is_some() {
                let _ = writeln!(
                    out,
                    "  ray check: {} (relative cone violation of -Ax: {}); unboundedness is not certified without a verified feasible point",
                    if c.claim == Claim::Ray {
                        "within tolerance"
                    } else {
                        "NOT within tolerance"
                    },
                    f(c.residual)
                );
            }
        }
    }
}

/// The readable report of a solve alone (for embedders of this crate; the `lmi`
/// driver renders its one report, which adds controllers and conflicts).
pub fn report_text(problem: &LmiProblem, outcome: &Outcome) -> String {
    SolveSection::new(problem, outcome).render_text(
        &problem.file,
        status_of(outcome),
        &outcome.timings,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The serialised words are the `as_str` words (one vocabulary).
    #[test]
    fn serialised_words_are_the_report_words() {
        let word = |v: serde_json::Value| v.as_str().unwrap().to_string();
        for s in [
            Status::Solved,
            Status::Infeasible,
            Status::Unbounded,
            Status::Failed,
            Status::InfeasibleWithMargin,
            Status::NoPointWithin,
            Status::InfeasibleUnproven,
            Status::ControllerNotVerified,
        ] {
            assert_eq!(word(serde_json::to_value(s).unwrap()), s.as_str());
        }
        for c in [
            Claim::Nothing,
            Claim::Ray,
            Claim::NoPointWithin,
            Claim::InfeasibleWithMargin,
            Claim::Infeasible,
        ] {
            assert_eq!(word(serde_json::to_value(c).unwrap()), c.as_str());
        }
        for p in [
            Pass::Data,
            Pass::Solution,
            Pass::Unscaled,
            Pass::Margin,
            Pass::Bisection,
        ] {
            assert_eq!(word(serde_json::to_value(p).unwrap()), p.as_str());
        }
        for m in [ScalingMode::Auto, ScalingMode::None] {
            assert_eq!(word(serde_json::to_value(m).unwrap()), m.as_str());
        }
        for r in [Relation::Psd, Relation::Nsd, Relation::Eq] {
            assert_eq!(word(serde_json::to_value(r).unwrap()), relation_word(r));
        }
    }

    /// Non-finite numbers are `null` and read back as NaN; finite ones round-trip.
    #[test]
    fn num_writes_non_finite_as_null() {
        assert_eq!(serde_json::to_string(&Num(f64::INFINITY)).unwrap(), "null");
        assert_eq!(serde_json::to_string(&Num(1.5)).unwrap(), "1.5");
        let back: Num = serde_json::from_str("null").unwrap();
        assert!(back.0.is_nan());
        let m = MatrixValue::from_row_major(2, 2, &[1.0, f64::NAN, 3.0, 4.0]);
        assert_eq!(serde_json::to_string(&m).unwrap(), "[[1.0,null],[3.0,4.0]]");
        assert_eq!(m.shape(), (2, 2));
    }
}
