//! Per-original-constraint dual values and first-order sensitivities, in the
//! coordinates and units of the constraints as the user wrote them.
//!
//! Stage: original `&LmiProblem` + [`Outcome`] → [`constraint_duals`] → one
//! [`ConstraintDualReport`] per constraint of the problem, in order.
//!
//! # Sign convention
//! Every constraint is read in its `⪰ 0` form `F(x)`: `F = M` for `M ⪰ 0` (`>=`,
//! `>`), `F = −M` for `M ⪯ 0` (`<=`, `<`), and `F = M` for an equality `M = 0`, where
//! `M` is the constraint's matrix `lhs − rhs`. The dual `Z` (the constraint's size) is
//! the multiplier of the Lagrangian
//! ```text
//! minimize f(x):  L = f(x) − Σₖ ⟨Zₖ, Fₖ(x)⟩        maximize f(x):  L = f(x) + Σₖ ⟨Zₖ, Fₖ(x)⟩
//! ```
//! so that `Z ⪰ 0` for every inequality, in both senses (the maximisation is the
//! minimisation of `−f`, whose Lagrangian is `−L`). For an equality `Z` is the free
//! multiplier matrix (of the equality's shape; symmetric when the equality is
//! symmetric entry by entry, its off-diagonal rows then split evenly between `(i,j)`
//! and `(j,i)`, so that `⟨Z, M⟩` is the Lagrangian term either way).
//!
//! `Z` is in original units: the solver's multipliers are unscaled by the strategy
//! (`z = E·z̃/σ` of [`crate::scale`]) before retrieval, the equalities eliminated before
//! the solve get their multipliers back from stationarity
//! ([`crate::multipliers::equality_multipliers`], run by [`crate::run`]), and the
//! strict margin `F ⪰ μD` only shifts the constant term, which does not change `Z`.
//!
//! # Sensitivities
//! With `p*` the optimal objective in the user's sense (σ = +1 for minimize, −1 for
//! maximize):
//! - `sensitivity` = `d p*/dt` for the loosening shift `F(x) ⪰ 0 → F(x) + t·I ⪰ 0`
//!   (for an equality `M(x) + t·I = 0`): `−σ·tr Z` (for a minimisation `−tr Z ≤ 0`,
//!   loosening never costs; for a maximisation `+tr Z ≥ 0`);
//! - `rhs_sensitivity` = `d p*/dδ` for adding `δ·I` to the right-hand side as written
//!   (`lhs ⋈ rhs + δ·I`), which for a scalar bound `x ≤ b` or `x ≥ b` is `d p*/db`:
//!   `sign·σ·tr Z` with `sign = +1` for `⪰`/`=` and `−1` for `⪯` (the shift moves `M`
//!   by `−δ·I`, hence `F` by `−sign·δ·I`).
//!
//! Both are first-order: valid where the optimal primal-dual pair is unique and
//! strict complementarity holds (`Z + F(x*) ≻ 0` for an inequality), so that `p*` is
//! differentiable in the shift. At a degenerate optimum they are one element of the
//! subdifferential, not a derivative. Neither exists for a non-square equality.
//!
//! # Active
//! A constraint is `active` (binding) when both hold, with [`ACTIVE_REL`] as the one
//! relative threshold:
//! - its dual is not negligible: its `dual_weight` — `Σ_ab |Z_ab|·t_ab` with `t_ab` the
//!   size of the terms of entry `(a,b)` of `F` at the point (`|c₀| + Σ|cᵢxᵢ|`), as a
//!   share of the objective scale `Σᵢ|fᵢxᵢ| + Σₖ (the same sum of constraint k)` — is
//!   at least `ACTIVE_REL`. Both sides have the units of the objective, so the share
//!   is invariant under scaling a constraint, an unknown or the objective. When every
//!   term of the constraint vanishes at the point (an equality `D = 0` met at
//!   `D = 0`, a homogeneous LMI whose unknowns are all zero) that sum is 0 whatever
//!   `Z`, and the weight is taken from the stationarity equations instead: the
//!   largest share `c_ki / (|fᵢ| + Σⱼ c_ji)` over the constraint's unknowns `i`, with
//!   `c_ki = Σ_ab |Z_ab·M_i,ab|` constraint `k`'s part of the equation of unknown `i`
//!   (`σfᵢ = Σₖ ⟨Zₖ, Fₖ,ᵢ⟩`; invariant under the same scalings). That share is
//!   only as good as the multipliers of the other constraints on those unknowns: if
//!   all of them are the solver's round-off, so is the share;
//! - `F` at the point has a (near-)zero eigenvalue: `λ_min(D^{-1/2}(F − μD_c)D^{-1/2})
//!   ≤ ACTIVE_REL·s`, where `D = diag(t_aa)` (the diagonal's term sizes, so the test
//!   is invariant under diagonal congruence), `μD_c` the strict margin the solver
//!   imposed (0 for a non-strict LMI) and `s` the largest normalised term size
//!   `t_ab/√(t_aa t_bb)`. An equality always has a zero "eigenvalue" (it is binding
//!   by nature; only its multiplier decides).
//!
//! With `option centre`, an adopted centred point keeps the duals of the optimum it
//! came from while the point moved into the interior: `active` is judged at the
//! reported point.
//!
//! # When there is no dual
//! `dual` is `None` and `unavailable` says why: no objective (a feasibility problem's
//! multipliers carry no sensitivity), no verified primal-dual point (infeasible,
//! unbounded, failed), the reported point came from the margin problem or the
//! bisection (their multipliers belong to another problem), the dual point failed
//! the optimality check in original units ([`crate::verify::check_optimality`]), the
//! constraint was dropped at compile time (`0x0`, `0 = 0`), an eliminated equality's
//! multiplier could not be rebuilt (checked here by stationarity in the original
//! unknowns), or the constraint was split by the zero-diagonal reduction
//! ([`crate::reduce`]): the zero block's diagonal multiplier is not determined by the
//! reduced problem's duals (any large enough value completes `Z`, when one exists),
//! so no single `Z` of the original constraint can be claimed.

use std::borrow::Cow;

use lmi_ir::ir::{Constraint, DenseMatrix, LinExpr, LmiProblem, Relation, Sense};
use schemars::JsonSchema;
use serde::Serialize;

use crate::Outcome;
use crate::conic::Cone;
use crate::report::{MatrixValue, Num};
use crate::solve::StatusClass;
use crate::strategy::Pass;

/// The relative threshold of [`DualValues::active`] (see the module docs): a dual
/// weight of at least this share of the objective scale, and a smallest normalised
/// eigenvalue (above the strict margin) of at most this fraction of the constraint's
/// normalised term size. Between the solver's accuracy (gap tolerance 1e-8, relaxed
/// attempts 1e-6) and any share a binding constraint has in practice.
pub const ACTIVE_REL: f64 = 1e-5;

/// How far the rebuilt multipliers of eliminated equalities may miss stationarity
/// in an eliminated unknown, relative to the size of its terms
/// (`|σfᵢ| + Σₖ Σ_ab |Zₖ,ab·Fₖ,ᵢ,ab|`). The rebuild solves that equation exactly in
/// floating point, so only a failed rebuild (multipliers left at zero) comes near it.
pub const STATIONARITY_REL_TOL: f64 = 1e-6;

/// The dual summary of one original constraint.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
pub struct ConstraintDualReport {
    /// Index into the problem's constraints.
    pub index: usize,
    pub name: String,
    pub relation: Relation,
    /// The constraint's shape (that of `Z`).
    pub rows: usize,
    pub cols: usize,
    /// `None` exactly when `unavailable` is set.
    pub dual: Option<DualValues>,
    pub unavailable: Option<Unavailable>,
}

/// The dual matrix of a constraint and what follows from it (module docs: sign
/// convention, thresholds, validity).
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
pub struct DualValues {
    /// `Z`, in the constraint's original coordinates and units (`⪰ 0` for an
    /// inequality).
    #[serde(serialize_with = "ser_matrix")]
    #[schemars(with = "MatrixValue")]
    pub z: DenseMatrix,
    /// `tr Z` (`None` for a non-square equality).
    pub trace: Option<Num>,
    /// The constraint binds: [`DualValues::dual_weight`] and
    /// [`DualValues::min_eig_rel`] both within [`ACTIVE_REL`].
    pub active: bool,
    /// `Z`'s share of the objective scale (module docs, "Active"), in `[0, 1]`.
    pub dual_weight: Num,
    /// `λ_min` of the normalised slack `D^{-1/2}(F − μD_c)D^{-1/2}` at the point,
    /// divided by its normalised term size (`0` for an equality).
    pub min_eig_rel: Num,
    /// `d p*/dt` for `F(x) + t·I ⪰ 0` (`= −σ·tr Z`).
    pub sensitivity: Option<Num>,
    /// `d p*/dδ` for `lhs ⋈ rhs + δ·I`; `d p*/db` of a scalar bound (`= sign·σ·tr Z`).
    pub rhs_sensitivity: Option<Num>,
}

/// Why a constraint has no dual summary.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
pub struct Unavailable {
    pub kind: UnavailableKind,
    /// One readable sentence.
    pub reason: String,
}

/// The kinds of [`Unavailable`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum UnavailableKind {
    /// A feasibility problem.
    NoObjective,
    /// No verified primal-dual point of the problem itself.
    NoDualPoint,
    /// The reported point came from the margin problem or the bisection.
    OtherProblem,
    /// The dual point failed the optimality check in original units.
    NotOptimal,
    /// The constraint was dropped at compile time (`0x0`, `0 = 0`).
    Dropped,
    /// An eliminated equality whose multiplier could not be rebuilt.
    NotRebuilt,
    /// Split by the zero-diagonal reduction ([`crate::reduce`]).
    Reduced,
}

fn ser_matrix<S: serde::Serializer>(m: &DenseMatrix, s: S) -> Result<S::Ok, S::Error> {
    MatrixValue::from_dense(m).serialize(s)
}

fn unavailable(kind: UnavailableKind, reason: impl Into<String>) -> Unavailable {
    Unavailable {
        kind,
        reason: reason.into(),
    }
}

/// Why no constraint of `outcome` has a dual, if so.
fn whole_outcome_unavailable(problem: &LmiProblem, outcome: &Outcome) -> Option<Unavailable> {
    use UnavailableKind as K;
    if problem.objective.is_none() {
        return Some(unavailable(
            K::NoObjective,
            "a feasibility problem: no objective for the multipliers to price",
        ));
    }
    let status = outcome.status();
    if status.class() != StatusClass::Solved || outcome.solution.is_none() {
        return Some(unavailable(
            K::NoDualPoint,
            format!("no optimal primal-dual point (solver status {status:?})"),
        ));
    }
    if !outcome.verified() {
        return Some(unavailable(
            K::NoDualPoint,
            "the point did not verify against the original constraints",
        ));
    }
    let Some(chosen) = outcome.strategy.attempts.get(outcome.strategy.chosen) else {
        return Some(unavailable(
            K::NoDualPoint,
            "no solver attempt was recorded",
        ));
    };
    if matches!(chosen.pass, Pass::Margin | Pass::Bisection) {
        return Some(unavailable(
            K::OtherProblem,
            format!(
                "the point came from the {} pass, whose multipliers belong to another problem",
                chosen.pass.as_str()
            ),
        ));
    }
    if outcome.raw.z.len() != outcome.compiled.conic.n_rows() {
        return Some(unavailable(
            K::NoDualPoint,
            "the solver returned no dual point",
        ));
    }
    if !chosen.optimal() {
        let gap = chosen.optimality.as_ref().map_or(f64::NAN, |o| o.rel_gap);
        return Some(unavailable(
            K::NotOptimal,
            format!(
                "the dual point failed the optimality check in original units (relative gap {})",
                lmi_ir::numfmt::fmt_report(gap)
            ),
        ));
    }
    None
}

/// `|c₀| + Σ|cᵢxᵢ|` (NaN-safe: a missing unknown counts as 0).
fn term_size(e: &LinExpr, x: &[f64]) -> f64 {
    e.terms.iter().fold(e.constant.abs(), |acc, &(id, c)| {
        acc + (c * x.get(id).copied().unwrap_or(0.0)).abs()
    })
}

fn eval(e: &LinExpr, x: &[f64]) -> f64 {
    e.terms.iter().fold(e.constant, |acc, &(id, c)| {
        acc + c * x.get(id).copied().unwrap_or(0.0)
    })
}

/// `+1` for `⪰`/`=`, `−1` for `⪯`.
fn sign_of(r: Relation) -> f64 {
    if r == Relation::Nsd { -1.0 } else { 1.0 }
}

/// The per-constraint dual summary of `outcome` (see the module docs), one entry per
/// constraint of `problem`, in order. Never panics; a constraint without a
/// trustworthy dual gets `dual: None` and the reason.
pub fn constraint_duals(problem: &LmiProblem, outcome: &Outcome) -> Vec<ConstraintDualReport> {
    let blank = |k: usize, c: &Constraint, why: Unavailable| ConstraintDualReport {
        index: k,
        name: c.name.clone(),
        relation: c.relation,
        rows: c.matrix.rows,
        cols: c.matrix.cols,
        dual: None,
        unavailable: Some(why),
    };
    let whole = whole_outcome_unavailable(problem, outcome);
    let (Some(sol), None) = (outcome.solution.as_ref(), whole.as_ref()) else {
        let why = whole.unwrap_or_else(|| unavailable(UnavailableKind::NoDualPoint, "no point"));
        return (problem.constraints.iter().enumerate())
            .map(|(k, c)| blank(k, c, why.clone()))
            .collect();
    };
    let x = &sol.x;
    let sigma = match problem.objective.as_ref().map(|o| o.sense) {
        Some(Sense::Maximize) => -1.0,
        _ => 1.0,
    };
    let rebuilt_ok = eliminated_multipliers_stationary(problem, outcome, sigma);

    // Z of every constraint that has one, or the reason it has none.
    let zs: Vec<Result<DenseMatrix, Unavailable>> = (problem.constraints.iter().enumerate())
        .map(|(k, c)| dual_matrix(k, c, outcome, rebuilt_ok))
        .collect();
    // The Lagrangian terms in absolute value, per constraint: Σ_ab |Z_ab|·t_ab.
    let weights: Vec<f64> = (problem.constraints.iter().zip(&zs))
        .map(|(c, z)| match z {
            Ok(z) => abs_pairing(c, z, x),
            Err(_) => 0.0,
        })
        .collect();
    let objective_terms: f64 = problem.objective.as_ref().map_or(0.0, |o| {
        o.expr
            .terms
            .iter()
            .map(|&(id, f)| (f * x.get(id).copied().unwrap_or(0.0)).abs())
            .sum()
    });
    let scale = objective_terms + weights.iter().filter(|w| w.is_finite()).sum::<f64>();
    // The fallback for constraints whose terms all vanish at the point.
    let pricing = Pricing::new(problem, &zs);

    (problem.constraints.iter().enumerate())
        .zip(zs)
        .map(|((k, c), z)| {
            let z = match z {
                Ok(z) => z,
                Err(why) => return blank(k, c, why),
            };
            let vanishing = c.matrix.entries.iter().all(|e| term_size(e, x) == 0.0);
            let dual_weight = if vanishing {
                pricing.share(k)
            } else if scale > 0.0 {
                weights[k] / scale
            } else {
                0.0
            };
            let min_eig_rel = match c.relation {
                Relation::Eq => 0.0,
                _ => normalised_min_eig(k, c, outcome, x),
            };
            let active = dual_weight >= ACTIVE_REL && min_eig_rel <= ACTIVE_REL;
            let square = z.rows == z.cols;
            let trace = square.then(|| (0..z.rows).map(|i| z.data[i * z.cols + i]).sum::<f64>());
            let sensitivity = trace.map(|t| -sigma * t);
            let rhs_sensitivity = trace.map(|t| sign_of(c.relation) * sigma * t);
            ConstraintDualReport {
                index: k,
                name: c.name.clone(),
                relation: c.relation,
                rows: c.matrix.rows,
                cols: c.matrix.cols,
                dual: Some(DualValues {
                    z,
                    trace: trace.map(Num),
                    active,
                    dual_weight: Num(dual_weight),
                    min_eig_rel: Num(min_eig_rel),
                    sensitivity: sensitivity.map(Num),
                    rhs_sensitivity: rhs_sensitivity.map(Num),
                }),
                unavailable: None,
            }
        })
        .collect()
}

/// How the constraints price the unknowns: `c_ki = Σ_ab |Z_k,ab·M_k,i,ab|` (the size of
/// constraint `k`'s part of the stationarity equation of unknown `i`,
/// `σfᵢ = Σₖ ⟨Zₖ, Fₖ,ᵢ⟩`) and per unknown `|fᵢ| + Σₖ c_ki`.
struct Pricing {
    per_var: Vec<f64>,
    /// `c_ki` per constraint, sparse by unknown.
    parts: Vec<std::collections::BTreeMap<usize, f64>>,
}

impl Pricing {
    fn new(problem: &LmiProblem, zs: &[Result<DenseMatrix, Unavailable>]) -> Self {
        let n = problem.num_vars();
        let mut per_var = vec![0.0; n];
        if let Some(o) = &problem.objective {
            for &(id, f) in &o.expr.terms {
                if let Some(v) = per_var.get_mut(id) {
                    *v += f.abs();
                }
            }
        }
        let mut parts = Vec::with_capacity(zs.len());
        for (c, z) in problem.constraints.iter().zip(zs) {
            let mut part = std::collections::BTreeMap::new();
            let m = &c.matrix;
            if let Ok(z) = z
                && (m.rows, m.cols) == (z.rows, z.cols)
            {
                for i in 0..m.rows {
                    for j in 0..m.cols {
                        let zij = z.data[i * z.cols + j].abs();
                        if zij == 0.0 {
                            continue;
                        }
                        for &(id, coef) in &m.get(i, j).terms {
                            *part.entry(id).or_insert(0.0) += zij * coef.abs();
                        }
                    }
                }
            }
            for (&id, &v) in &part {
                if let Some(t) = per_var.get_mut(id) {
                    *t += v;
                }
            }
            parts.push(part);
        }
        Pricing { per_var, parts }
    }

    /// The largest share `c_ki / (|fᵢ| + Σⱼ c_ji)` of constraint `k` over its unknowns.
    fn share(&self, k: usize) -> f64 {
        let Some(part) = self.parts.get(k) else {
            return 0.0;
        };
        part.iter()
            .filter_map(|(&id, &v)| {
                let d = self.per_var.get(id).copied().unwrap_or(0.0);
                (d > 0.0 && v.is_finite()).then(|| v / d)
            })
            .fold(0.0, f64::max)
    }
}

/// `Σ_ab |Z_ab|·t_ab` with `t_ab` the term size of entry `(a,b)` at `x`.
fn abs_pairing(c: &Constraint, z: &DenseMatrix, x: &[f64]) -> f64 {
    let m = &c.matrix;
    if (m.rows, m.cols) != (z.rows, z.cols) {
        return 0.0;
    }
    let mut s = 0.0;
    for i in 0..m.rows {
        for j in 0..m.cols {
            s += z.data[i * z.cols + j].abs() * term_size(m.get(i, j), x);
        }
    }
    s
}

/// The dual matrix of constraint `k` in original terms, or why it has none.
fn dual_matrix(
    k: usize,
    c: &Constraint,
    outcome: &Outcome,
    rebuilt_ok: bool,
) -> Result<DenseMatrix, Unavailable> {
    use UnavailableKind as K;
    let compiled = &outcome.compiled;
    let Some(sol) = outcome.solution.as_ref() else {
        return Err(unavailable(K::NoDualPoint, "no point"));
    };
    if compiled
        .derived
        .iter()
        .any(|d| d.original == k && d.is_rewritten())
    {
        return Err(unavailable(
            K::Reduced,
            "split by the zero-diagonal reduction: the dual of its zero block is not determined by the reduced problem's multipliers",
        ));
    }
    let mine: Vec<&crate::retrieve::ConstraintDual> =
        sol.duals.iter().filter(|d| d.original == k).collect();
    let eliminated = compiled
        .derived
        .iter()
        .enumerate()
        .any(|(ci, d)| d.original == k && compiled.elimination.removed.contains(&ci));
    let d = match mine.as_slice() {
        [d] => *d,
        [] if eliminated => {
            return Err(unavailable(
                K::NotRebuilt,
                "eliminated before the solve, and its multiplier could not be rebuilt",
            ));
        }
        [] => {
            return Err(unavailable(
                K::Dropped,
                "dropped at compile time (an empty LMI or a structurally zero equality 0 = 0)",
            ));
        }
        _ => {
            return Err(unavailable(
                K::Reduced,
                "compiled into several cones: no single dual in original terms",
            ));
        }
    };
    if eliminated && !rebuilt_ok {
        return Err(unavailable(
            K::NotRebuilt,
            "eliminated before the solve, and its rebuilt multiplier does not satisfy stationarity",
        ));
    }
    let m = &d.matrix;
    let (rows, cols) = (c.matrix.rows, c.matrix.cols);
    if (m.rows, m.cols) != (rows, cols) || m.data.len() != rows * cols {
        return Err(unavailable(
            K::Reduced,
            "its compiled dual does not have the constraint's shape",
        ));
    }
    if m.data.iter().any(|v| !v.is_finite()) {
        return Err(unavailable(K::NoDualPoint, "the multiplier is not finite"));
    }
    let mut z = m.clone();
    if c.relation == Relation::Eq && is_entrywise_symmetric(c) {
        // Only the upper triangle was a row (`eliminate::equality_entries`): its
        // multiplier prices M_ij = M_ji together, so each side gets half.
        for i in 0..rows {
            for j in i + 1..cols {
                let v = 0.5 * (z.data[i * cols + j] + z.data[j * cols + i]);
                z.data[i * cols + j] = v;
                z.data[j * cols + i] = v;
            }
        }
    }
    Ok(z)
}

fn is_entrywise_symmetric(c: &Constraint) -> bool {
    let m = &c.matrix;
    m.rows == m.cols && (0..m.rows).all(|i| (0..i).all(|j| m.get(i, j) == m.get(j, i)))
}

/// `λ_min(D^{-1/2}(F − μD_c)D^{-1/2}) / s` at `x` (module docs, "Active"); NaN when
/// the eigenvalues cannot be computed (then the constraint is not called active).
fn normalised_min_eig(k: usize, c: &Constraint, outcome: &Outcome, x: &[f64]) -> f64 {
    let m = &c.matrix;
    let n = m.rows;
    if n == 0 || m.cols != n {
        return f64::NAN;
    }
    let sign = sign_of(c.relation);
    let margin = outcome
        .compiled
        .provenance
        .cones
        .iter()
        .find(|o| o.original == k && !o.reduced && matches!(o.cone, Cone::Psd(_) | Cone::Nonneg(_)))
        .and_then(|o| o.margin.clone())
        .filter(|mg| mg.d.len() == n);
    let diag: Vec<f64> = (0..n).map(|i| term_size(m.get(i, i), x)).collect();
    let fallback = diag.iter().copied().fold(0.0, f64::max);
    let fallback = if fallback > 0.0 { fallback } else { 1.0 };
    let sd: Vec<f64> = diag
        .iter()
        .map(|&d| if d > 0.0 { d } else { fallback }.sqrt())
        .collect();
    let mut s = faer::Mat::<f64>::zeros(n, n);
    let mut size: f64 = 0.0;
    for j in 0..n {
        for i in 0..=j {
            let e = m.get(i, j);
            let shift = match &margin {
                Some(mg) if i == j => mg.mu * mg.d[i],
                _ => 0.0,
            };
            let v = (sign * eval(e, x) - shift) / (sd[i] * sd[j]);
            size = size.max(term_size(e, x) / (sd[i] * sd[j]));
            s[(i, j)] = v;
            s[(j, i)] = v;
        }
    }
    if !(0..n).all(|j| (0..n).all(|i| s[(i, j)].is_finite())) {
        return f64::NAN;
    }
    let min = if n == 1 {
        s[(0, 0)]
    } else {
        match s.self_adjoint_eigenvalues(faer::Side::Lower) {
            Ok(ev) => ev.iter().copied().fold(f64::INFINITY, f64::min),
            Err(_) => return f64::NAN,
        }
    };
    if size > 0.0 { min / size } else { min }
}

/// Whether the rebuilt multipliers of the eliminated equalities satisfy stationarity
/// in every eliminated unknown within [`STATIONARITY_REL_TOL`] (true when nothing was
/// eliminated). Computed on the constraints the solver's duals belong to (after the
/// reduction rewrite), in the original unknowns:
/// `σfᵢ − Σₖ ⟨Zₖ, signₖ·Mₖ,ᵢ⟩ = 0`, `Mₖ,ᵢ` the coefficient matrix of unknown `i`.
fn eliminated_multipliers_stationary(problem: &LmiProblem, outcome: &Outcome, sigma: f64) -> bool {
    let compiled = &outcome.compiled;
    let elim = &compiled.elimination;
    if elim.pivots.is_empty() {
        return true;
    }
    let Some(sol) = outcome.solution.as_ref() else {
        return false;
    };
    let rewritten: Vec<Cow<'_, Constraint>> = if compiled.reduction_applied {
        let r = crate::reduce::reduce(problem);
        if r.derived != compiled.derived {
            return false;
        }
        r.constraints
    } else {
        problem.constraints.iter().map(Cow::Borrowed).collect()
    };
    if rewritten.len() != compiled.derived.len() {
        return false;
    }
    let n = problem.num_vars();
    let mut resid = vec![0.0; n];
    let mut size = vec![0.0; n];
    if let Some(o) = &problem.objective {
        for &(id, f) in &o.expr.terms {
            if id < n {
                resid[id] += sigma * f;
                size[id] += f.abs();
            }
        }
    }
    for d in &sol.duals {
        let Some(ci) = (0..rewritten.len()).find(|&ci| {
            compiled.derived[ci].original == d.original && rewritten[ci].name == d.name
        }) else {
            return false;
        };
        let c = &rewritten[ci];
        let m = &c.matrix;
        let z = &d.matrix;
        if (m.rows, m.cols) != (z.rows, z.cols) {
            return false;
        }
        let sign = sign_of(c.relation);
        for i in 0..m.rows {
            for j in 0..m.cols {
                let zij = z.data[i * z.cols + j];
                if zij == 0.0 {
                    continue;
                }
                for &(id, coef) in &m.get(i, j).terms {
                    if id < n {
                        resid[id] -= zij * sign * coef;
                        size[id] += (zij * coef).abs();
                    }
                }
            }
        }
    }
    elim.pivots.iter().all(|p| {
        let (r, s) = (
            resid.get(p.var).copied().unwrap_or(f64::NAN),
            size.get(p.var).copied().unwrap_or(0.0),
        );
        r.is_finite() && r.abs() <= STATIONARITY_REL_TOL * s
    })
}
