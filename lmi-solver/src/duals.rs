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
//! maximize) of the problem as solved (strict LMIs with their margins `F ⪰ μD`):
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
//! subdifferential, not a derivative. Neither exists for a non-square equality, nor
//! for an equality whose shift `M(x) + t·I = 0` leaves the equalities without a
//! solution for `t ≠ 0` (`p*(t)` is then infinite off `t = 0`, and the part of its
//! multiplier outside the range of their coefficients is arbitrary, so is `tr Z`);
//! that is decided exactly ([`RANGE_CHECK_MAX_ROWS`] bounds the work).
//!
//! They are as accurate as the solver's multipliers, which an interior-point method
//! delivers less accurately than its objective: on `specs/h2_outfb.lmi` at the
//! default tolerances (gap 3e-9) `tr Z` of `lyap` is off by 1.5e-4 relative against
//! finite differences of `p*`, and by 5e-7 with the tolerances at 1e-11
//! (`tests/duals.rs`).
//!
//! # Active
//! A constraint is `active` (binding) when both hold, with [`ACTIVE_REL`] as the one
//! relative threshold:
//! - its dual is not negligible: its `dual_weight`, the larger of two shares, is at
//!   least `ACTIVE_REL`. At the point: `Σ_ab |Z_ab|·t_ab`, with `t_ab` the size of the
//!   terms of entry `(a,b)` of `F` at the point (`|c₀| + Σ|cᵢxᵢ|`), as a share of the
//!   objective scale `Σᵢ|fᵢxᵢ| + Σₖ (the same sum of constraint k)`. In the
//!   stationarity equations `σfᵢ = Σₖ ⟨Zₖ, Fₖ,ᵢ⟩`: the largest share
//!   `c_ki / (|fᵢ| + Σⱼ c_ji)` over the constraint's unknowns `i`, with
//!   `c_ki = Σ_ab |Z_ab·M_i,ab|` constraint `k`'s part of the equation of unknown `i`.
//!   Both are invariant under scaling a constraint, an unknown or the objective. The
//!   first is blind to a constraint whose terms vanish at the point (`y ≥ 0` at
//!   `y* = 0`, an equality `D = 0` met at `D = 0`), which the larger of the two
//!   covers; the second over-rates an inactive constraint on an unknown that only
//!   inactive constraints price (their multipliers are all the solver's round-off,
//!   whose shares need not be small), which the eigenvalue test then rejects;
//! - `F` at the point has a (near-)zero eigenvalue: `λ_min(D^{-1/2}(F − μD_c)D^{-1/2})
//!   ≤ ACTIVE_REL·s`, where `μD_c` is the strict margin the solver imposed (0 for a
//!   non-strict LMI), `D = diag(size(F_aa))` (so the test is invariant under
//!   diagonal congruence) and `s` the largest normalised size
//!   `size(F_ab)/√(D_aa·D_bb)`. The test passes when it holds for either of two
//!   sizes of an entry: its terms at the point (`|c₀| + Σ|cᵢxᵢ|`, the verification's
//!   measure) or its coefficients (`max(|c₀|, |cᵢ|)`, the strict margin's). The
//!   second is needed because a bound that binds at zero (`y ≥ 0` at `y* = 0`) has no
//!   size at the point (its value is its own size there); it does not see the
//!   unknowns' units, so alone it would call some slack constraints tight, which the
//!   dual weight then rejects.
//!   An equality always has a zero "eigenvalue" (it binds by nature; only its
//!   multiplier decides).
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
//! both the optimality check in original units ([`crate::verify::check_optimality`])
//! and the KKT conditions in the original unknowns (stationarity, complementarity,
//! `Z ⪰ 0`, each relative to the size of its terms), the
//! constraint was dropped at compile time (`0x0`, `0 = 0`), an eliminated equality's
//! multiplier could not be rebuilt (checked here by stationarity in the original
//! unknowns), or the constraint was split by the zero-diagonal reduction
//! ([`crate::reduce`]): the zero block's diagonal multiplier is not determined by the
//! reduced problem's duals (any large enough value completes `Z`, when one exists),
//! so no single `Z` of the original constraint can be claimed; nor is there a
//! sensitivity to claim: `F + t·I` has a negative diagonal entry for every `t < 0`,
//! so `p*(t)` is infinite on one side.

use std::borrow::Cow;

use lmi_ir::ir::{Constraint, DenseMatrix, LinExpr, LmiProblem, Relation, Sense};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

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
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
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
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct DualValues {
    /// `Z`, in the constraint's original coordinates and units (`⪰ 0` for an
    /// inequality).
    #[serde(serialize_with = "ser_matrix", deserialize_with = "de_matrix")]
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
    /// divided by its normalised size, the smaller over the two sizes of the module
    /// docs (at the point, in the coefficients); `0` for an equality.
    pub min_eig_rel: Num,
    /// `d p*/dt` for `F(x) + t·I ⪰ 0` (`= −σ·tr Z`); `None` for an equality that is not
    /// square or whose shift has no solution (module docs).
    pub sensitivity: Option<Num>,
    /// `d p*/dδ` for `lhs ⋈ rhs + δ·I`; `d p*/db` of a scalar bound (`= sign·σ·tr Z`).
    pub rhs_sensitivity: Option<Num>,
}

/// Why a constraint has no dual summary.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Unavailable {
    pub kind: UnavailableKind,
    /// One readable sentence.
    pub reason: String,
}

/// The kinds of [`Unavailable`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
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

/// The inverse of [`ser_matrix`] (a 1x1 is a number; rows must be of one length;
/// `null` entries, written for non-finite numbers, read back as NaN).
fn de_matrix<'de, D: serde::Deserializer<'de>>(d: D) -> Result<DenseMatrix, D::Error> {
    let (rows, cols, data) = match MatrixValue::deserialize(d)? {
        MatrixValue::Scalar(x) => (1, 1, vec![x.0]),
        MatrixValue::Rows(r) => {
            let cols = r.first().map_or(0, Vec::len);
            let n = r.len();
            (n, cols, r.into_iter().flatten().map(|x| x.0).collect())
        }
    };
    DenseMatrix::new(rows, cols, data).map_err(|e| serde::de::Error::custom(format!("{e:?}")))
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
    if let Some(why) = not_optimal(problem, outcome, &zs, x, sigma) {
        return (problem.constraints.iter().enumerate())
            .map(|(k, c)| blank(k, c, why.clone()))
            .collect();
    }
    let objective_terms: f64 = problem.objective.as_ref().map_or(0.0, |o| {
        o.expr
            .terms
            .iter()
            .map(|&(id, f)| (f * x.get(id).copied().unwrap_or(0.0)).abs())
            .sum()
    });
    let scale = objective_terms + weights.iter().filter(|w| w.is_finite()).sum::<f64>();
    // The dual side of the weight: shares of the stationarity equations.
    let pricing = Pricing::new(problem, &zs);

    (problem.constraints.iter().enumerate())
        .zip(zs)
        .map(|((k, c), z)| {
            let z = match z {
                Ok(z) => z,
                Err(why) => return blank(k, c, why),
            };
            let at_point = if scale > 0.0 { weights[k] / scale } else { 0.0 };
            let dual_weight = at_point.max(pricing.share(k));
            let min_eig_rel = match c.relation {
                Relation::Eq => 0.0,
                _ => normalised_min_eig(k, c, outcome, x),
            };
            let active = dual_weight >= ACTIVE_REL && min_eig_rel <= ACTIVE_REL;
            // An equality's trace prices the shift only when the shifted equalities
            // still have solutions (else p*(t) is infinite for t ≠ 0 and the
            // multiplier's part outside their range is arbitrary).
            let priceable = z.rows == z.cols
                && (c.relation != Relation::Eq || shift_in_range(problem, k) == Some(true));
            let trace = (z.rows == z.cols)
                .then(|| (0..z.rows).map(|i| z.data[i * z.cols + i]).sum::<f64>());
            let priced = trace.filter(|_| priceable);
            let sensitivity = priced.map(|t| -sigma * t);
            let rhs_sensitivity = priced.map(|t| sign_of(c.relation) * sigma * t);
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

/// Why the dual point is not shown optimal, if so (`None`: it is, by the strategy's
/// check in the solver's coordinates, [`crate::verify::check_optimality`], or else by
/// the KKT conditions in the original unknowns, [`kkt_residual`], within the same
/// tolerance). The second route covers the optimum whose objective terms all vanish
/// in the solver's unknowns (an eliminated equality moved the objective into its
/// constant), where the first check has no scale to be relative to.
fn not_optimal(
    problem: &LmiProblem,
    outcome: &Outcome,
    zs: &[Result<DenseMatrix, Unavailable>],
    x: &[f64],
    sigma: f64,
) -> Option<Unavailable> {
    let chosen = outcome.strategy.attempts.get(outcome.strategy.chosen)?;
    if chosen.optimal() {
        return None;
    }
    let tol = chosen.optimality_tol();
    let kkt = kkt_residual(problem, outcome, zs, x, sigma);
    if kkt.is_some_and(|r| r <= tol) {
        return None;
    }
    let gap = chosen.optimality.as_ref().map_or(f64::NAN, |o| o.rel_gap);
    Some(unavailable(
        UnavailableKind::NotOptimal,
        format!(
            "the dual point failed the optimality check in original units (relative gap {}; KKT residual in the original unknowns {})",
            lmi_ir::numfmt::fmt_report(gap),
            kkt.map_or_else(|| "not computable".to_string(), lmi_ir::numfmt::fmt_report)
        ),
    ))
}

/// The largest relative violation of the KKT conditions at `x` with the duals `zs`,
/// in the original unknowns and units (`None` when a constraint other than a dropped
/// one has no dual, or there is no scale to be relative to):
/// - stationarity `σfᵢ − Σₖ ⟨Zₖ, Fₖ,ᵢ⟩` of every unknown, relative to the size of its
///   terms `|fᵢ| + Σₖ Σ_ab |Zₖ,ab·Fₖ,ᵢ,ab|` (0 when that is 0);
/// - complementarity `Σₖ |⟨Zₖ, Fₖ(x) − μD_c⟩|`, relative to the objective scale of
///   the module docs (`Σᵢ|fᵢxᵢ| + Σₖ Σ_ab |Zₖ,ab|·t_ab`);
/// - dual feasibility of every inequality: `−λ_min(Zₖ) / max|Zₖ|` (when positive).
fn kkt_residual(
    problem: &LmiProblem,
    outcome: &Outcome,
    zs: &[Result<DenseMatrix, Unavailable>],
    x: &[f64],
    sigma: f64,
) -> Option<f64> {
    let n = problem.num_vars();
    let mut resid = vec![0.0; n];
    let mut size = vec![0.0; n];
    let mut scale = 0.0;
    if let Some(o) = &problem.objective {
        for &(id, f) in &o.expr.terms {
            if id < n {
                resid[id] += sigma * f;
                size[id] += f.abs();
                scale += (f * x.get(id).copied().unwrap_or(0.0)).abs();
            }
        }
    }
    let mut complementarity = 0.0;
    let mut worst: f64 = 0.0;
    for (k, (c, z)) in problem.constraints.iter().zip(zs).enumerate() {
        let z = match z {
            Ok(z) => z,
            Err(u) if u.kind == UnavailableKind::Dropped => continue,
            Err(_) => return None,
        };
        let m = &c.matrix;
        if (m.rows, m.cols) != (z.rows, z.cols) {
            return None;
        }
        let sign = sign_of(c.relation);
        let shift = strict_shift(k, c, outcome);
        let mut pairing = 0.0;
        for i in 0..m.rows {
            for j in 0..m.cols {
                let e = m.get(i, j);
                let zij = z.data[i * z.cols + j];
                scale += zij.abs() * term_size(e, x);
                let margin = if i == j {
                    shift.get(i).copied().unwrap_or(0.0)
                } else {
                    0.0
                };
                pairing += zij * (sign * eval(e, x) - margin);
                if zij == 0.0 {
                    continue;
                }
                for &(id, coef) in &e.terms {
                    if id < n {
                        resid[id] -= zij * sign * coef;
                        size[id] += (zij * coef).abs();
                    }
                }
            }
        }
        complementarity += pairing.abs();
        if c.is_lmi() {
            worst = worst.max(dual_infeasibility(z)?);
        }
    }
    for (r, s) in resid.iter().zip(&size) {
        if !r.is_finite() {
            return None;
        }
        if *s > 0.0 {
            worst = worst.max(r.abs() / s);
        }
    }
    if !(scale > 0.0 && complementarity.is_finite()) {
        return None;
    }
    Some(worst.max(complementarity / scale))
}

/// `max(0, −λ_min(Z)) / max|Z_ab|` of a symmetric `Z` (0 for `Z = 0`); `None` when
/// the eigenvalues cannot be computed.
fn dual_infeasibility(z: &DenseMatrix) -> Option<f64> {
    let n = z.rows;
    let big = z.data.iter().fold(0.0, |a: f64, v| a.max(v.abs()));
    if big == 0.0 {
        return Some(0.0);
    }
    if !big.is_finite() || z.cols != n {
        return None;
    }
    let min = if n == 1 {
        z.data[0]
    } else {
        let a = faer::Mat::<f64>::from_fn(n, n, |i, j| z.data[i * n + j]);
        let ev = a.self_adjoint_eigenvalues(faer::Side::Lower).ok()?;
        ev.iter().copied().fold(f64::INFINITY, f64::min)
    };
    Some((-min).max(0.0) / big)
}

/// The diagonal `μ·d_c` of the strict margin the solver imposed on constraint `k`
/// (empty for a non-strict LMI, an equality or a reduced constraint).
fn strict_shift(k: usize, c: &Constraint, outcome: &Outcome) -> Vec<f64> {
    outcome
        .compiled
        .provenance
        .cones
        .iter()
        .find(|o| o.original == k && !o.reduced && matches!(o.cone, Cone::Psd(_) | Cone::Nonneg(_)))
        .and_then(|o| o.margin.as_ref())
        .filter(|mg| mg.d.len() == c.matrix.rows)
        .map(|mg| mg.d.iter().map(|d| mg.mu * d).collect())
        .unwrap_or_default()
}

/// At most this many equality rows (all equalities together) are checked by
/// [`shift_in_range`]; above it an equality's sensitivities are `None`.
pub const RANGE_CHECK_MAX_ROWS: usize = 400;

/// Whether the equalities of `problem` stay consistent when equality `k` is shifted
/// to `M(x) + t·I = 0` for `t ≠ 0`: the shift's entries (1 on the diagonal, 0 off it,
/// on `k`'s rows; 0 on every other equality's rows) lie in the range of the stacked
/// equality rows' coefficients. Decided exactly (rational Gaussian elimination on the
/// binary data, as [`crate::eliminate`] does); `None` when not checked (more than
/// [`RANGE_CHECK_MAX_ROWS`] rows, a coefficient that is not finite).
fn shift_in_range(problem: &LmiProblem, k: usize) -> Option<bool> {
    use num_rational::BigRational;
    use num_traits::Zero;
    use std::collections::BTreeMap;
    let mut rows: Vec<(BTreeMap<usize, BigRational>, BigRational)> = Vec::new();
    for (ci, c) in problem.constraints.iter().enumerate() {
        if c.relation != Relation::Eq {
            continue;
        }
        let m = &c.matrix;
        let mut entries = crate::eliminate::equality_entries(m);
        if ci == k {
            // A structurally zero diagonal entry becomes 0 + t = 0: a row too.
            for i in 0..m.rows.min(m.cols) {
                if !entries.contains(&(i, i)) {
                    entries.push((i, i));
                }
            }
        }
        for (i, j) in entries {
            let mut row = BTreeMap::new();
            for &(id, v) in &m.get(i, j).terms {
                let r = crate::eliminate::rational(v)?;
                if !r.is_zero() {
                    row.insert(id, r);
                }
            }
            let rhs = if ci == k && i == j {
                BigRational::from_integer(1.into())
            } else {
                BigRational::zero()
            };
            rows.push((row, rhs));
            if rows.len() > RANGE_CHECK_MAX_ROWS {
                return None;
            }
        }
    }
    // Incremental elimination: each pivot row is reduced by the earlier ones and
    // normalised to coefficient 1 on its pivot unknown.
    let mut pivots: Vec<(usize, BTreeMap<usize, BigRational>, BigRational)> = Vec::new();
    for (mut row, mut rhs) in rows {
        for (var, prow, prhs) in &pivots {
            let Some(a) = row.get(var).cloned() else {
                continue;
            };
            for (id, v) in prow {
                let e = row.entry(*id).or_insert_with(BigRational::zero);
                *e -= &a * v;
                if e.is_zero() {
                    row.remove(id);
                }
            }
            rhs -= &a * prhs;
        }
        match row.iter().next().map(|(id, v)| (*id, v.clone())) {
            Some((var, a)) => {
                for v in row.values_mut() {
                    *v /= &a;
                }
                rhs /= &a;
                pivots.push((var, row, rhs));
            }
            // 0 = rhs: consistent only for rhs = 0 (for every t ≠ 0, as the rhs
            // scales with t).
            None if !rhs.is_zero() => return Some(false),
            None => {}
        }
    }
    Some(true)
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
            "split by the zero-diagonal reduction: the dual of its zero block is not determined by the reduced problem's multipliers, and F + tI is infeasible for every t < 0 (a zero diagonal entry), so p* has no two-sided derivative",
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

/// `λ_min(D^{-1/2}(F − μD_c)D^{-1/2}) / s` at `x` (module docs, "Active"), the
/// smaller of the two sizes (at the point, in the coefficients); NaN when the
/// eigenvalues cannot be computed (then the constraint is not called active).
fn normalised_min_eig(k: usize, c: &Constraint, outcome: &Outcome, x: &[f64]) -> f64 {
    let at_point = |e: &LinExpr| term_size(e, x);
    let coefficients = |e: &LinExpr| {
        e.terms
            .iter()
            .fold(e.constant.abs(), |acc, &(_, v)| acc.max(v.abs()))
    };
    let a = min_eig_in_sizes(k, c, outcome, x, &at_point);
    let b = min_eig_in_sizes(k, c, outcome, x, &coefficients);
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.min(b)
    }
}

/// `λ_min(D^{-1/2}(F − μD_c)D^{-1/2}) / s` with `D = diag(size(F_aa))` and `s` the
/// largest `size(F_ab)/√(D_aa D_bb)` (a zero `D_aa` takes the largest `D_bb`, or 1).
fn min_eig_in_sizes(
    k: usize,
    c: &Constraint,
    outcome: &Outcome,
    x: &[f64],
    size_of: &dyn Fn(&LinExpr) -> f64,
) -> f64 {
    let m = &c.matrix;
    let n = m.rows;
    if n == 0 || m.cols != n {
        return f64::NAN;
    }
    let sign = sign_of(c.relation);
    let margin_diag = strict_shift(k, c, outcome);
    let diag: Vec<f64> = (0..n).map(|i| size_of(m.get(i, i))).collect();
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
            let shift = if i == j {
                margin_diag.get(i).copied().unwrap_or(0.0)
            } else {
                0.0
            };
            let v = (sign * eval(e, x) - shift) / (sd[i] * sd[j]);
            size = size.max(size_of(e) / (sd[i] * sd[j]));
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
