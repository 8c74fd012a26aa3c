//! Exact elimination of linear equalities before the solve.
//!
//! Stage: second step of [`crate::compile`], after [`crate::reduce`]. Input: the
//! rewritten constraint list and the objective; output: an [`Elimination`] (the affine
//! map from the solver's unknowns back to the original ones, exact) and the
//! substituted LMIs and objective that the conic problem is built from.
//!
//! Why: an interior-point solver meets an equality only to its feasibility tolerance,
//! in its own (rescaled) units. An equality whose terms differ by ten orders of
//! magnitude (`Λ·Dh = B'P` with `Λ = 1e10`) can then be off by O(1) of its terms at a
//! point the solver calls feasible. Eliminated exactly, an equality cannot be violated:
//! the point handed to verification satisfies it by construction, and its exact
//! residual is zero.
//!
//! Method: every entry of every equality constraint (the upper triangle of a square
//! equality that is symmetric entry by entry, as in [`crate::compile`]) is one row
//! `c₀ + Σ cₖxₖ = 0`. Its coefficients are `f64`s, hence exact binary rationals; the
//! rows are reduced in exact rational arithmetic ([`BigRational`]), sparse
//! Gauss-Jordan:
//! - rows are taken fewest terms first; the pivots found so far are substituted into a
//!   row before it is used, so a row that becomes `0 = 0` is dependent (dropped) and
//!   one that becomes `0 = c ≠ 0` proves the equalities inconsistent (the combination
//!   of original rows that shows it is recorded: a certificate of infeasibility);
//! - in a row, the candidates are the unknowns whose coefficient is at least
//!   [`PIVOT_THRESHOLD`] of the row's largest (threshold pivoting: the coefficients
//!   substituted elsewhere are multiplied by at most `1/τ`, so a weight such as `Λ`
//!   is divided out instead of multiplied in); among them the pivot is the unknown
//!   with the fewest occurrences among the rows not yet used (Markowitz, to keep the
//!   substitution sparse), then the coefficient with the fewest bits (small integers
//!   stay small), then the lowest id (deterministic);
//! - every pivot is kept as an expression in free unknowns only: when a new pivot is
//!   found it is substituted into the earlier ones.
//!
//! The LMIs and the objective are then rewritten in the free unknowns: each entry's
//! constant and coefficients are computed exactly and rounded once to `f64` (an entry
//! that touches no pivot is copied unchanged). Free unknowns that no longer appear
//! anywhere are fixed at `0` (any value is feasible for them). The solver's unknowns
//! are the remaining free ones, in increasing original id ([`Elimination::columns`]).
//!
//! Back: [`Elimination::exact_point`] gives the original point in exact rationals (the
//! solver's values are exact dyadics; the pivots are exact rational functions of
//! them), so the equalities hold exactly there, and [`Elimination::to_original`] its
//! rounding to `f64`. Verification and proofs use the original constraints at that
//! point, never the rewritten ones.

use std::collections::BTreeMap;

use num_bigint::BigInt;
use num_integer::Integer;
use num_rational::BigRational;
use num_traits::{One, Signed, ToPrimitive, Zero};

use lmi_ir::ir::{Constraint, LinExpr, Relation, VarId};

use crate::proof::{Dyadic, ExactPoint};

/// Threshold of the pivot choice: a pivot's coefficient is at least this fraction of
/// the largest one in its row (the usual threshold of sparse LU codes).
pub const PIVOT_THRESHOLD: f64 = 0.1;

/// An exact affine form `constant + Σ coef·x[id]` over original unknown ids.
#[derive(Clone, Debug, Default, PartialEq)]
struct Form {
    constant: BigRational,
    terms: BTreeMap<VarId, BigRational>,
}

/// `f64` → exact rational (`None` when not finite).
pub fn rational(x: f64) -> Option<BigRational> {
    BigRational::from_float(x)
}

fn bits(r: &BigRational) -> u64 {
    r.numer().bits() + r.denom().bits()
}

impl Form {
    fn of(e: &LinExpr) -> Option<Form> {
        let mut terms = BTreeMap::new();
        for &(id, c) in &e.terms {
            terms.insert(id, rational(c)?);
        }
        Some(Form {
            constant: rational(e.constant)?,
            terms,
        })
    }

    /// `self += k·other`.
    fn add_scaled(&mut self, k: &BigRational, other: &Form) {
        self.constant += k * &other.constant;
        for (id, c) in &other.terms {
            let v = self.terms.entry(*id).or_insert_with(BigRational::zero);
            *v += k * c;
            if v.is_zero() {
                self.terms.remove(id);
            }
        }
    }

    /// Replaces the unknown `var` by the form `by` (when it occurs).
    fn substitute(&mut self, var: VarId, by: &Form) {
        if let Some(c) = self.terms.remove(&var) {
            self.add_scaled(&c, by);
        }
    }
}

/// Where an equality row came from: (index into the rewritten list, entry).
pub type RowOrigin = (usize, (usize, usize));

/// One eliminated unknown: `x[var] = constant + Σ coef·x[free]` (free unknowns only).
#[derive(Clone, Debug, PartialEq)]
pub struct Pivot {
    pub var: VarId,
    pub constant: BigRational,
    pub terms: Vec<(VarId, BigRational)>,
    /// The equality constraint (index into the rewritten list) and entry it came from.
    pub from: RowOrigin,
}

/// Equalities that contradict each other: `Σ mₖ·rowₖ` has no unknown left and the
/// nonzero constant `constant` (exact), so no point satisfies them all.
#[derive(Clone, Debug, PartialEq)]
pub struct Inconsistency {
    /// `(constraint index, entry, multiplier)` of the rows combined, in row order.
    pub combination: Vec<(usize, (usize, usize), BigRational)>,
    pub constant: BigRational,
}

/// The result of [`eliminate`]: the exact map from the solver's unknowns back to the
/// original ones.
#[derive(Clone, Debug, PartialEq)]
pub struct Elimination {
    /// Number of original unknowns.
    pub n_original: usize,
    /// Solver unknown `k` is original unknown `columns[k]`.
    pub columns: Vec<VarId>,
    /// The eliminated unknowns, in the order they were found.
    pub pivots: Vec<Pivot>,
    /// Free unknowns that appear nowhere after the substitution (fixed at 0).
    pub unused: Vec<VarId>,
    /// Equality rows reduced, and how many of them were dependent on the others.
    pub rows: usize,
    pub dependent: usize,
    /// Indices (into the rewritten list) of the equality constraints removed.
    pub removed: Vec<usize>,
    pub inconsistency: Option<Inconsistency>,
}

impl Elimination {
    /// No equality: the solver's unknowns are the original ones.
    pub fn identity(n: usize) -> Self {
        Elimination {
            n_original: n,
            columns: (0..n).collect(),
            pivots: Vec::new(),
            unused: Vec::new(),
            rows: 0,
            dependent: 0,
            removed: Vec::new(),
            inconsistency: None,
        }
    }

    pub fn is_identity(&self) -> bool {
        self.pivots.is_empty() && self.unused.is_empty() && self.columns.len() == self.n_original
    }

    /// The solver's column of every original unknown (`None`: eliminated or unused).
    pub fn column_of(&self) -> Vec<Option<usize>> {
        let mut out = vec![None; self.n_original];
        for (k, &v) in self.columns.iter().enumerate() {
            out[v] = Some(k);
        }
        out
    }

    /// The original point, exactly, from the solver's values `y` (one per column).
    /// `None` when a value is not finite.
    pub fn exact_rationals(&self, y: &[f64]) -> Option<Vec<BigRational>> {
        let mut x = vec![BigRational::zero(); self.n_original];
        for (k, &v) in self.columns.iter().enumerate() {
            x[v] = rational(y[k])?;
        }
        for p in &self.pivots {
            let mut v = p.constant.clone();
            for (id, c) in &p.terms {
                v += c * &x[*id];
            }
            x[p.var] = v;
        }
        Some(x)
    }

    /// The original point rounded to `f64` (each coordinate rounded once from its
    /// exact value).
    pub fn to_original(&self, y: &[f64]) -> Vec<f64> {
        if self.pivots.is_empty() {
            let mut x = vec![0.0; self.n_original];
            for (k, &v) in self.columns.iter().enumerate() {
                x[v] = y[k];
            }
            return x;
        }
        match self.exact_rationals(y) {
            Some(x) => x.iter().map(to_f64).collect(),
            None => {
                // A non-finite solver value: propagate NaN to what depends on it.
                let mut x = vec![0.0; self.n_original];
                for (k, &v) in self.columns.iter().enumerate() {
                    x[v] = y[k];
                }
                for p in &self.pivots {
                    let v = p
                        .terms
                        .iter()
                        .fold(to_f64(&p.constant), |a, (id, c)| a + to_f64(c) * x[*id]);
                    x[p.var] = v;
                }
                x
            }
        }
    }

    /// The original point as an [`ExactPoint`] for the proofs (`None` without pivots:
    /// the `f64` point is then exact already, or when a value is not finite).
    pub fn exact_point(&self, y: &[f64]) -> Option<ExactPoint> {
        if self.pivots.is_empty() {
            return None;
        }
        let x = self.exact_rationals(y)?;
        Some(exact_point_of(&x))
    }

    /// Maps a solver-space vector (one value per column) to the original unknowns
    /// with eliminated and unused ones at `0` (for per-unknown data such as groups).
    pub fn expand_columns<T: Clone>(&self, per_column: &[T], fill: T) -> Vec<T> {
        let mut out = vec![fill; self.n_original];
        for (k, &v) in self.columns.iter().enumerate() {
            out[v] = per_column[k].clone();
        }
        out
    }
}

/// `BigRational` → nearest `f64` (`±inf` beyond the range).
pub fn to_f64(r: &BigRational) -> f64 {
    if r.is_zero() {
        return 0.0;
    }
    r.to_f64().unwrap_or_else(|| {
        if r.is_negative() {
            f64::NEG_INFINITY
        } else {
            f64::INFINITY
        }
    })
}

/// The common-denominator form `xₖ = numₖ / den` of a rational point.
pub fn exact_point_of(x: &[BigRational]) -> ExactPoint {
    let den = x.iter().fold(BigInt::one(), |acc, v| acc.lcm(v.denom()));
    let num = x
        .iter()
        .map(|v| Dyadic {
            m: v.numer() * (&den / v.denom()),
            e: 0,
        })
        .collect();
    let approx: Vec<f64> = x.iter().map(to_f64).collect();
    // |x − fl(x)| exactly, rounded and then inflated: an upper bound however the
    // conversion rounds (it is accurate to a few units in the last place).
    let delta = x
        .iter()
        .zip(&approx)
        .map(|(v, a)| match rational(*a) {
            Some(ra) => {
                let d = (v - ra).abs();
                if d.is_zero() {
                    0.0
                } else {
                    to_f64(&d) * (1.0 + 1e-12) + f64::from_bits(1)
                }
            }
            None => f64::INFINITY,
        })
        .collect();
    ExactPoint {
        approx,
        delta,
        num,
        den,
    }
}

/// The entries of an equality that become rows, in row-major order: every entry that
/// is not structurally zero, of a square equality that is symmetric entry by entry
/// only the upper triangle (the lower one repeats it).
pub fn equality_entries(m: &lmi_ir::ir::AffineMatrix) -> Vec<(usize, usize)> {
    let symmetric =
        m.rows == m.cols && (0..m.rows).all(|i| (0..i).all(|j| m.get(i, j) == m.get(j, i)));
    let mut out = Vec::new();
    for i in 0..m.rows {
        let j0 = if symmetric { i } else { 0 };
        for j in j0..m.cols {
            if !m.get(i, j).is_zero() {
                out.push((i, j));
            }
        }
    }
    out
}

/// The equality rows of `constraints` (see the module docs), with their origin.
fn equality_rows(constraints: &[&Constraint]) -> Option<Vec<(Form, RowOrigin)>> {
    let mut rows = Vec::new();
    for (ci, c) in constraints.iter().enumerate() {
        if c.relation != Relation::Eq {
            continue;
        }
        for (i, j) in equality_entries(&c.matrix) {
            rows.push((Form::of(c.matrix.get(i, j))?, (ci, (i, j))));
        }
    }
    Some(rows)
}

/// The outcome of [`eliminate`]: the map, the rewritten non-equality constraints (in
/// the solver's columns, with the index of the constraint they came from) and the
/// objective.
pub struct Eliminated {
    pub elimination: Elimination,
    /// `(index into the input list, constraint in solver columns)`.
    pub constraints: Vec<(usize, Constraint)>,
    pub objective: Option<LinExpr>,
}

/// Why elimination could not run.
#[derive(Clone, Debug, PartialEq)]
pub enum EliminateError {
    /// A number is not finite, or a substituted coefficient overflows `f64`.
    NonFinite { constraint: usize },
}

/// Eliminates every equality of `constraints` (see the module docs). `None` when the
/// list has no equality row (nothing to do: the caller compiles as is).
pub fn eliminate(
    n_vars: usize,
    constraints: &[&Constraint],
    objective: Option<&LinExpr>,
) -> Result<Option<Eliminated>, EliminateError> {
    let rows = equality_rows(constraints).ok_or(EliminateError::NonFinite {
        constraint: constraints
            .iter()
            .position(|c| c.relation == Relation::Eq)
            .unwrap_or(0),
    })?;
    let removed: Vec<usize> = constraints
        .iter()
        .enumerate()
        .filter(|(_, c)| c.relation == Relation::Eq)
        .map(|(i, _)| i)
        .collect();
    if removed.is_empty() {
        return Ok(None);
    }
    let n_rows = rows.len();
    // Occurrences of every unknown among the rows (Markowitz counts, kept up to date
    // approximately: decremented when a row is used).
    let mut count: BTreeMap<VarId, usize> = BTreeMap::new();
    for (f, _) in &rows {
        for id in f.terms.keys() {
            *count.entry(*id).or_default() += 1;
        }
    }
    let mut order: Vec<usize> = (0..n_rows).collect();
    order.sort_by_key(|&r| (rows[r].0.terms.len(), r));

    let mut pivots: Vec<(VarId, Form, RowOrigin)> = Vec::new();
    let mut pivot_index: BTreeMap<VarId, usize> = BTreeMap::new();
    // For the certificate: every pivot's combination of original rows.
    let mut pivot_comb: Vec<BTreeMap<usize, BigRational>> = Vec::new();
    let mut dependent = 0;
    let mut inconsistency = None;
    for &r in &order {
        let (mut f, origin) = rows[r].clone();
        for id in f.terms.keys() {
            if let Some(c) = count.get_mut(id) {
                *c = c.saturating_sub(1);
            }
        }
        // Invariant: the reduced row is Σ comb[r]·row_r as affine forms. For a pivot
        // p, `pivot_comb[p]` holds the combination D_p with x_p − expr_p = Σ D_p·row;
        // substituting x_p = expr_p into a row with coefficient c subtracts
        // c·(x_p − expr_p), so the row's combination loses c·D_p.
        let mut comb: BTreeMap<usize, BigRational> = BTreeMap::new();
        comb.insert(r, BigRational::one());
        let hit: Vec<(VarId, BigRational)> = f
            .terms
            .iter()
            .filter(|(id, _)| pivot_index.contains_key(id))
            .map(|(id, c)| (*id, c.clone()))
            .collect();
        for (id, c) in hit {
            let k = pivot_index[&id];
            f.substitute(id, &pivots[k].1);
            for (row, m) in &pivot_comb[k] {
                let v = comb.entry(*row).or_insert_with(BigRational::zero);
                *v -= &c * m;
            }
        }
        comb.retain(|_, v| !v.is_zero());
        if f.terms.is_empty() {
            if f.constant.is_zero() {
                dependent += 1;
            } else if inconsistency.is_none() {
                inconsistency = Some(Inconsistency {
                    combination: comb
                        .iter()
                        .map(|(row, m)| (rows[*row].1.0, rows[*row].1.1, m.clone()))
                        .collect(),
                    constant: f.constant.clone(),
                });
            }
            continue;
        }
        // Threshold pivoting: only coefficients within PIVOT_THRESHOLD of the row's
        // largest are candidates, so the substituted coefficients |cₖ/c_p| stay ≤ 1/τ.
        let largest = f
            .terms
            .values()
            .map(|c| to_f64(&c.abs()))
            .fold(0.0f64, f64::max);
        let (&var, coef) = f
            .terms
            .iter()
            .filter(|(_, c)| to_f64(&c.abs()) >= PIVOT_THRESHOLD * largest)
            .min_by_key(|(id, c)| (count.get(id).copied().unwrap_or(0), bits(c), **id))
            .expect("the largest coefficient is a candidate");
        let coef = coef.clone();
        // f = coef·x_var + g, so x_var = expr = −g/coef and x_var − expr = f/coef:
        // D = comb/coef.
        let k = -BigRational::one() / &coef;
        f.terms.remove(&var);
        let mut expr = Form::default();
        expr.add_scaled(&k, &f);
        let d: BTreeMap<usize, BigRational> =
            comb.into_iter().map(|(row, m)| (row, m / &coef)).collect();
        // Earlier pivots in free unknowns only: e_q' = e_q − c·(x_var − expr), so
        // x_q − e_q' = (x_q − e_q) + c·(x_var − expr) and D_q gains c·D.
        for (q, (_, e, _)) in pivots.iter_mut().enumerate() {
            if let Some(c) = e.terms.get(&var).cloned() {
                e.substitute(var, &expr);
                for (row, m) in &d {
                    let v = pivot_comb[q].entry(*row).or_insert_with(BigRational::zero);
                    *v += &c * m;
                }
                pivot_comb[q].retain(|_, v| !v.is_zero());
            }
        }
        pivot_index.insert(var, pivots.len());
        pivots.push((var, expr, origin));
        pivot_comb.push(d);
    }

    // The substitution into the LMIs and the objective.
    let is_pivot = |id: VarId| pivot_index.contains_key(&id);
    let subst = |e: &LinExpr| -> Option<Form> {
        let mut f = Form::of(e)?;
        for &(id, _) in &e.terms {
            if let Some(&k) = pivot_index.get(&id) {
                f.substitute(id, &pivots[k].1);
            }
        }
        Some(f)
    };
    let mut used = vec![false; n_vars];
    // First pass: which free unknowns remain in use (exact forms, to see cancellations).
    let mut rewritten: Vec<(usize, Constraint, Vec<Option<Form>>)> = Vec::new();
    for (ci, c) in constraints.iter().enumerate() {
        if c.relation == Relation::Eq {
            continue;
        }
        let mut forms = Vec::with_capacity(c.matrix.entries.len());
        for e in &c.matrix.entries {
            if e.terms.iter().any(|&(id, _)| is_pivot(id)) {
                let f = subst(e).ok_or(EliminateError::NonFinite { constraint: ci })?;
                for id in f.terms.keys() {
                    used[*id] = true;
                }
                forms.push(Some(f));
            } else {
                for &(id, _) in &e.terms {
                    used[id] = true;
                }
                forms.push(None);
            }
        }
        rewritten.push((ci, (*c).clone(), forms));
    }
    let obj_form = match objective {
        Some(o) if o.terms.iter().any(|&(id, _)| is_pivot(id)) => {
            let f = subst(o).ok_or(EliminateError::NonFinite {
                constraint: usize::MAX,
            })?;
            for id in f.terms.keys() {
                used[*id] = true;
            }
            Some(f)
        }
        Some(o) => {
            for &(id, _) in &o.terms {
                used[id] = true;
            }
            None
        }
        None => None,
    };
    let columns: Vec<VarId> = (0..n_vars).filter(|&v| used[v] && !is_pivot(v)).collect();
    let unused: Vec<VarId> = (0..n_vars).filter(|&v| !used[v] && !is_pivot(v)).collect();
    let mut col_of = vec![usize::MAX; n_vars];
    for (k, &v) in columns.iter().enumerate() {
        col_of[v] = k;
    }
    let round = |f: &Form, ci: usize| -> Result<LinExpr, EliminateError> {
        let constant = to_f64(&f.constant);
        let mut terms = Vec::with_capacity(f.terms.len());
        for (id, c) in &f.terms {
            let v = to_f64(c);
            if v != 0.0 {
                terms.push((col_of[*id], v));
            }
        }
        if !constant.is_finite() || terms.iter().any(|t| !t.1.is_finite()) {
            return Err(EliminateError::NonFinite { constraint: ci });
        }
        Ok(LinExpr { constant, terms })
    };
    let remap = |e: &LinExpr| LinExpr {
        constant: e.constant,
        terms: e.terms.iter().map(|&(id, c)| (col_of[id], c)).collect(),
    };
    let mut out_constraints = Vec::with_capacity(rewritten.len());
    for (ci, mut c, forms) in rewritten {
        for (e, f) in c.matrix.entries.iter_mut().zip(&forms) {
            *e = match f {
                Some(f) => round(f, ci)?,
                None => remap(e),
            };
        }
        out_constraints.push((ci, c));
    }
    let out_objective = match (objective, &obj_form) {
        (Some(_), Some(f)) => Some(round(f, usize::MAX)?),
        (Some(o), None) => Some(remap(o)),
        (None, _) => None,
    };
    let pivots = pivots
        .into_iter()
        .map(|(var, f, from)| Pivot {
            var,
            constant: f.constant,
            terms: f.terms.into_iter().collect(),
            from,
        })
        .collect();
    Ok(Some(Eliminated {
        elimination: Elimination {
            n_original: n_vars,
            columns,
            pivots,
            unused,
            rows: n_rows,
            dependent,
            removed,
            inconsistency,
        },
        constraints: out_constraints,
        objective: out_objective,
    }))
}
