//! Compile the IR into Clarabel's conic form, recording where every row came from.
//!
//! Stage: `&LmiProblem` (+ [`SolverSettings`]) → [`compile`] → [`Compiled`]
//! (the rewritten problem, the [`ConicProblem`], its [`Provenance`] and notes).
//!
//! Steps, in order:
//! 1. the reduction rewrite ([`crate::reduce`], unless `reduce = false`);
//! 2. exact elimination of every equality ([`crate::eliminate`], unless
//!    `eliminate = false`): the solver's unknowns become the free unknowns that remain
//!    (`Compiled::elimination` maps them back, exactly), the LMIs and the objective are
//!    rewritten in them, and no equality reaches the solver; equalities that
//!    contradict each other become one `Zero` row `0 = 1` (an exact certificate of
//!    infeasibility is recorded in `elimination.inconsistency`);
//! 3. one cone per constraint, in source order (Clarabel needs no particular cone
//!    order; `solve` merges neighbouring LP cones without touching provenance):
//!    - `M(x) ⪰ 0`, `n ≥ 2`: `Psd(n)` with `b = svec(M₀)` and the column of `xᵢ`
//!      equal to `−svec(Mᵢ)`, so that the slack is `s = b − A x = svec(M(x))`;
//!    - `M(x) ⪯ 0`: the same for `−M(x) ⪰ 0` (both signs flipped);
//!    - `1x1` LMIs: one `Nonneg` row with the same formulas (no scaling);
//!    - `M(x) = 0` (any shape): one `Zero` row per entry, `b = const`, `A = −coef`,
//!      so that again `s = M(x)` entry by entry. Entries that are structurally zero
//!      (`0 = 0`) are not emitted, and of a square equality that is symmetric entry
//!      by entry only the upper triangle is emitted (the lower one repeats it and
//!      would make the equality rows linearly dependent);
//! 4. the objective `minimize qᵀx + c` (`maximize` is compiled as minimising the
//!    negated form; `ConicProblem::obj_sign` records how to undo it).
//!
//! Strictness: strict definiteness has no numerical meaning, so a strict LMI
//! `M ≻ 0` is imposed as `M ⪰ μ·D` with `D = diag(d₁ … dₙ)`, where `dᵢ` is the
//! largest absolute coefficient (constant or variable coefficient) stored in the
//! diagonal entry `(i,i)` of `M`, or `1` if that entry is structurally zero (and
//! `M ≺ 0` as `−M ⪰ μ·D`). `μ` is the constraint's own `margin`, else the `margin`
//! option, else `1e-6`. The margin is relative: `M ⪰ μD ⟺ D^{-1/2} M D^{-1/2} ⪰ μI`,
//! so it is invariant under positive diagonal congruence `M → ΛMΛ` (which scales
//! `D` by `Λ²`). That keeps it meaningful for an LMI whose blocks are of order
//! `1e10` in one place and `1e-11` in another, where any absolute `μ` would be
//! either negligible for the big block or infeasible for the small one.
//!
//! Invariants: structurally zero coefficients are never stored; the work is linear
//! in the number of stored coefficients.

use std::borrow::Cow;

use lmi_ir::ir::{Constraint, LinExpr, LmiProblem, Relation, Sense};

use crate::conic::{BlockPos, Cone, ConeOrigin, ConicProblem, Margin, Provenance, RowOrigin};
use crate::eliminate::{Elimination, eliminate, equality_entries};
use crate::reduce::{Derived, EntryMap, reduce};
use crate::solve::SolverSettings;
use crate::svec;

/// The compiled problem and everything needed to map a solution back.
#[derive(Clone, Debug, PartialEq)]
pub struct Compiled {
    /// The shape of every constraint after rewrites (what `conic` encodes, constraint by
    /// constraint; `provenance.cones[k].constraint` indexes it).
    pub shapes: Vec<(usize, usize)>,
    /// For every constraint of `problem`: its original constraint and entry map.
    pub derived: Vec<Derived>,
    pub conic: ConicProblem,
    pub provenance: Provenance,
    /// True when the reduction rewrite changed at least one LMI.
    pub reduction_applied: bool,
    /// The solver's unknowns in terms of the original ones (identity without
    /// equalities); see [`crate::eliminate`].
    pub elimination: Elimination,
    /// Readable notes for the report.
    pub notes: Vec<String>,
}

/// Why a problem could not be compiled.
#[derive(Clone, Debug, PartialEq)]
pub enum CompileError {
    /// The IR broke its invariants (a defect upstream, reported as internal).
    InvalidIr(String),
    /// A per-constraint margin is negative or not finite.
    BadMargin {
        constraint: String,
        loc: lmi_ir::ir::Loc,
        value: f64,
    },
    /// A constant or coefficient is not finite.
    NonFinite {
        constraint: String,
        loc: lmi_ir::ir::Loc,
    },
}

impl std::fmt::Display for CompileError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CompileError::InvalidIr(m) => write!(f, "internal error: invalid IR: {m}"),
            CompileError::BadMargin {
                constraint,
                loc,
                value,
            } => write!(
                f,
                "{loc}: margin of `{constraint}`: expected a number >= 0, found `{}`",
                lmi_ir::numfmt::fmt_report(*value)
            ),
            CompileError::NonFinite { constraint, loc } => {
                write!(
                    f,
                    "{loc}: `{constraint}` has a coefficient that is not finite"
                )
            }
        }
    }
}

impl std::error::Error for CompileError {}

/// `dᵢ` of the strict margin: the largest absolute coefficient of entry `(i,i)`, or
/// `1` when the entry is structurally zero.
pub fn margin_scale(e: &LinExpr) -> f64 {
    let d = e
        .terms
        .iter()
        .fold(e.constant.abs(), |acc, &(_, c)| acc.max(c.abs()));
    if d > 0.0 { d } else { 1.0 }
}

/// `dᵢ` of the strict margin under `settings`: the size of the entry's terms at
/// [`SolverSettings::margin_point`] when one is set (and nonzero), else
/// [`margin_scale`]. Compile, verification and the proof all take `D` from here.
pub fn margin_d(e: &LinExpr, settings: &SolverSettings) -> f64 {
    if let Some(x) = &settings.margin_point {
        let t = e.terms.iter().fold(e.constant.abs(), |acc, &(id, c)| {
            acc + (c * x.get(id).copied().unwrap_or(0.0)).abs()
        });
        if t.is_finite() && t > 0.0 {
            return t;
        }
    }
    margin_scale(e)
}

/// The margin `μ` of a strict constraint (per-constraint override, else settings).
pub fn margin_of(c: &Constraint, settings: &SolverSettings) -> f64 {
    c.margin.unwrap_or(settings.margin)
}

/// Compiles `problem` (see the module documentation).
pub fn compile(problem: &LmiProblem, settings: &SolverSettings) -> Result<Compiled, CompileError> {
    problem.validate().map_err(CompileError::InvalidIr)?;
    for c in &problem.constraints {
        if let Some(m) = c.margin
            && !(m.is_finite() && m >= 0.0)
        {
            return Err(CompileError::BadMargin {
                constraint: c.name.clone(),
                loc: c.loc,
                value: m,
            });
        }
        if c.matrix.entries.iter().any(|e| !e.constant.is_finite()) {
            return Err(CompileError::NonFinite {
                constraint: c.name.clone(),
                loc: c.loc,
            });
        }
    }
    if let Some(o) = &problem.objective
        && !o.expr.constant.is_finite()
    {
        return Err(CompileError::NonFinite {
            constraint: "objective".into(),
            loc: o.loc,
        });
    }

    let (rewritten, derived, reduction_applied, mut notes) = if settings.reduce {
        let r = reduce(problem);
        (r.constraints, r.derived, r.applied, r.notes)
    } else {
        let derived = (0..problem.constraints.len())
            .map(|i| Derived {
                original: i,
                entries: EntryMap::Identity,
            })
            .collect();
        let borrowed = problem.constraints.iter().map(Cow::Borrowed).collect();
        (borrowed, derived, false, Vec::new())
    };
    let shapes = rewritten
        .iter()
        .map(|c| (c.matrix.rows, c.matrix.cols))
        .collect();

    // Exact elimination of the equalities (step 2).
    let eliminated = if settings.eliminate {
        let refs: Vec<&Constraint> = rewritten.iter().map(|c| c.as_ref()).collect();
        eliminate(
            problem.num_vars(),
            &refs,
            problem.objective.as_ref().map(|o| &o.expr),
        )
        .map_err(
            |crate::eliminate::EliminateError::NonFinite { constraint }| match rewritten
                .get(constraint)
            {
                Some(c) => CompileError::NonFinite {
                    constraint: c.name.clone(),
                    loc: c.loc,
                },
                None => CompileError::NonFinite {
                    constraint: "objective".into(),
                    loc: problem
                        .objective
                        .as_ref()
                        .map(|o| o.loc)
                        .unwrap_or_default(),
                },
            },
        )?
    } else {
        None
    };
    // What the solver sees of each rewritten constraint (None: eliminated).
    let mut substituted: Vec<Option<Constraint>> = vec![None; rewritten.len()];
    let (elimination, objective) = match eliminated {
        Some(e) => {
            for (ci, c) in e.constraints {
                substituted[ci] = Some(c);
            }
            notes.extend(elimination_notes(&e.elimination, &rewritten));
            (e.elimination, e.objective)
        }
        None => (
            Elimination::identity(problem.num_vars()),
            problem.objective.as_ref().map(|o| o.expr.clone()),
        ),
    };
    let view: Vec<Option<&Constraint>> = rewritten
        .iter()
        .zip(&substituted)
        .enumerate()
        .map(|(ci, (c, sub))| {
            if elimination.removed.contains(&ci) {
                None
            } else {
                Some(sub.as_ref().unwrap_or(c.as_ref()))
            }
        })
        .collect();

    let nnz: usize = view.iter().flatten().map(|c| c.matrix.nnz()).sum();
    let mut conic = ConicProblem::new(elimination.columns.len());
    conic.a_col.reserve(nnz);
    conic.a_val.reserve(nnz);
    let mut prov = Provenance::default();

    if let Some(inc) = &elimination.inconsistency {
        // 0 = 1: the exact combination of equality rows in `inc` reduces to a nonzero
        // constant, so no point satisfies them (see `crate::eliminate`).
        let (ci, entry, _) = inc.combination[0].clone();
        let der = &derived[ci];
        let mut names: Vec<&str> = Vec::new();
        for (k, _, _) in &inc.combination {
            let n = rewritten[*k].name.as_str();
            if !names.contains(&n) {
                names.push(n);
            }
        }
        let start = conic.n_rows();
        conic.push_row(1.0, std::iter::empty());
        prov.rows.push(RowOrigin {
            cone: 0,
            entry,
            original_entry: der.entries.original_entry(entry.0, entry.1),
            block: None,
        });
        conic.cones.push(Cone::Zero(1));
        prov.cones.push(ConeOrigin {
            cone: Cone::Zero(1),
            rows: start..conic.n_rows(),
            constraint: ci,
            original: der.original,
            name: names.join(" + "),
            loc: rewritten[ci].loc,
            relation: Relation::Eq,
            strict: false,
            sign: 1.0,
            margin: None,
            reduced: true,
        });
    }
    for (ci, der) in derived.iter().enumerate() {
        let Some(c) = view[ci] else { continue };
        let original = &problem.constraints[der.original];
        let start = conic.n_rows();
        let cone_index = prov.cones.len();
        let push_origin = |prov: &mut Provenance, i: usize, j: usize| {
            let (oi, oj) = der.entries.original_entry(i, j);
            let block = original.partition.as_ref().map(|p| {
                let ((bi, bj), (ii, jj)) = p.locate(oi, oj);
                BlockPos {
                    bi,
                    bj,
                    i: ii,
                    j: jj,
                }
            });
            prov.rows.push(RowOrigin {
                cone: cone_index,
                entry: (i, j),
                original_entry: (oi, oj),
                block,
            });
        };
        let m = &c.matrix;
        let (cone, sign, margin) = match c.relation {
            Relation::Eq => {
                let mut count = 0;
                for (i, j) in equality_entries(m) {
                    let e = m.get(i, j);
                    conic.push_row(e.constant, e.terms.iter().map(|&(id, v)| (id, -v)));
                    push_origin(&mut prov, i, j);
                    count += 1;
                }
                if count == 0 {
                    notes.push(format!(
                        "equality `{}` is structurally zero (0 = 0) and was dropped",
                        c.name
                    ));
                    continue;
                }
                (Cone::Zero(count), 1.0, None)
            }
            Relation::Psd | Relation::Nsd => {
                let n = m.rows;
                if n == 0 {
                    notes.push(format!("LMI `{}` is 0x0 and was dropped", c.name));
                    continue;
                }
                let sign = if c.relation == Relation::Psd {
                    1.0
                } else {
                    -1.0
                };
                // D from the constraint before elimination: the margin is a property
                // of the LMI as written (verification uses the same D).
                let pre = &rewritten[ci].matrix;
                let margin = c.strict.then(|| Margin {
                    mu: margin_of(c, settings),
                    d: (0..n).map(|i| margin_d(pre.get(i, i), settings)).collect(),
                });
                if !c.strict && c.margin.is_some() {
                    notes.push(format!(
                        "margin of non-strict `{}` ignored (margins apply to strict LMIs)",
                        c.name
                    ));
                }
                for (i, j) in svec::order(n) {
                    let e = m.get(i, j);
                    let s = sign * svec::scale(i, j);
                    let shift = match &margin {
                        Some(mg) if i == j => mg.mu * mg.d[i],
                        _ => 0.0,
                    };
                    conic.push_row(
                        s * e.constant - shift,
                        e.terms.iter().map(|&(id, v)| (id, -s * v)),
                    );
                    push_origin(&mut prov, i, j);
                }
                let cone = if n == 1 {
                    Cone::Nonneg(1)
                } else {
                    Cone::Psd(n)
                };
                (cone, sign, margin)
            }
        };
        conic.cones.push(cone);
        prov.cones.push(ConeOrigin {
            cone,
            rows: start..conic.n_rows(),
            constraint: ci,
            original: der.original,
            name: c.name.clone(),
            loc: c.loc,
            relation: c.relation,
            strict: c.strict && c.is_lmi(),
            sign,
            margin,
            reduced: der.is_rewritten(),
        });
    }

    if let (Some(o), Some(expr)) = (&problem.objective, &objective) {
        let sign = match o.sense {
            Sense::Minimize => 1.0,
            Sense::Maximize => -1.0,
        };
        for &(id, v) in &expr.terms {
            conic.q[id] = sign * v;
        }
        conic.obj_sign = sign;
        conic.obj_const = expr.constant;
    }

    Ok(Compiled {
        shapes,
        derived,
        conic,
        provenance: prov,
        reduction_applied,
        elimination,
        notes,
    })
}

/// The report's lines about the elimination.
fn elimination_notes(e: &Elimination, rewritten: &[Cow<'_, Constraint>]) -> Vec<String> {
    let names = |idx: &mut dyn Iterator<Item = usize>| {
        let mut v: Vec<String> = Vec::new();
        for i in idx {
            let n = format!("`{}`", rewritten[i].name);
            if !v.contains(&n) {
                v.push(n);
            }
        }
        v.join(", ")
    };
    let count = |n: usize, what: &str| format!("{n} {what}{}", if n == 1 { "" } else { "s" });
    let mut out = vec![format!(
        "equalities {} eliminated exactly: {} reduced, {} expressed in the others, {} dropped{}",
        names(&mut e.removed.iter().copied()),
        count(e.rows, "row"),
        count(e.pivots.len(), "unknown"),
        count(e.dependent, "dependent row"),
        if e.unused.is_empty() {
            String::new()
        } else {
            format!(
                ", {} in no constraint fixed at 0",
                count(e.unused.len(), "unknown")
            )
        }
    )];
    if let Some(inc) = &e.inconsistency {
        out.push(format!(
            "the equalities {} are inconsistent: an exact combination of {} of their rows reduces to 0 = {} (certified infeasible)",
            names(&mut inc.combination.iter().map(|c| c.0)),
            inc.combination.len(),
            lmi_ir::numfmt::fmt_report(crate::eliminate::to_f64(&inc.constant))
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use lmi_ir::builder::{Builder, k, lin, lyapunov, v};

    /// Deterministic pseudo-random numbers in [−1, 1) (the shared MMIX generator).
    fn lcg(seed: &mut u64) -> f64 {
        use lmi_testkit::Random;
        let mut g = lmi_testkit::Lcg(*seed);
        let x = g.uniform();
        *seed = g.0;
        x
    }

    /// Settings that hand equalities to the solver as `Zero` cones (the encoding these
    /// tests check; the default eliminates them first, see `eliminated_*` below).
    fn keep_equalities() -> SolverSettings {
        SolverSettings {
            eliminate: false,
            ..SolverSettings::default()
        }
    }

    /// A problem with every kind of constraint: a partitioned 3x3 strict LMI, an
    /// NSD 2x2 Lyapunov LMI, a 1x1 LMI, a non-symmetric equality.
    fn mixed() -> lmi_ir::ir::LmiProblem {
        let mut b = Builder::default();
        let p = b.sym("P", 2, 1);
        let t = b.scalar("t", 2);
        let (p11, p12, p22) = (b.id(p, 0, 0), b.id(p, 0, 1), b.id(p, 1, 1));
        let lyap = lyapunov(&b, &[-1.0, 0.0, 0.0, -2.0], p, &[1.0, 0.0, 0.0, 1.0]);
        b.nsd("lyap", 3, lyap);
        let c = b.constraint(
            "blk",
            4,
            Relation::Psd,
            true,
            vec![
                vec![v(p11, 1.0), v(p12, 1.0), lin(2.0, &[(t, 3.0)])],
                vec![v(p12, 1.0), v(p22, 1.0), k(0.0)],
                vec![lin(2.0, &[(t, 3.0)]), k(0.0), lin(0.0, &[(t, -40.0)])],
            ],
        );
        b.partition(c, &[2, 1], &["P", "x", "*", "t"]);
        b.psd("pos", 5, vec![vec![lin(-1.0, &[(t, 2.0)])]]);
        b.eq(
            "fix",
            6,
            vec![vec![lin(1.0, &[(p11, 1.0), (p22, 1.0)]), v(t, 2.0)]],
        );
        b.minimize(lin(0.5, &[(p11, 1.0), (p22, 1.0)]), 7);
        b.build()
    }

    #[test]
    fn slack_is_the_constraint_matrix_at_random_points() {
        // For every cone, s = b − A x must equal svec(sign·M(x)) − μ·svec(D) of the
        // compiled constraint, and its provenance must point at the same entry of the
        // original matrix; checked at random points against direct IR evaluation.
        let p = mixed();
        let s = keep_equalities();
        let c = compile(&p, &s).unwrap();
        c.conic.validate().unwrap();
        assert!(!c.reduction_applied);
        let mut seed = 3;
        for _ in 0..5 {
            let x: Vec<f64> = (0..p.num_vars()).map(|_| lcg(&mut seed)).collect();
            assert_slack_is_the_original_matrix(&p, &c, &x, &x, 1e-13);
        }
    }

    /// For every row, the slack `b − A·y` of the compiled problem equals
    /// `svec(sign·M(x)) − μ·svec(D)` of the ORIGINAL constraint's entry at `x` (the
    /// original point of the solver's `y`), within `tol`.
    fn assert_slack_is_the_original_matrix(
        p: &lmi_ir::ir::LmiProblem,
        c: &Compiled,
        y: &[f64],
        x: &[f64],
        tol: f64,
    ) {
        let slack = c.conic.slack(y);
        for (r, ro) in c.provenance.rows.iter().enumerate() {
            let cone = &c.provenance.cones[ro.cone];
            let orig = &p.constraints[cone.original];
            let (i, j) = ro.original_entry;
            let sc = match cone.cone {
                Cone::Psd(_) => svec::scale(i, j),
                _ => 1.0,
            };
            let shift = match &cone.margin {
                Some(m) if i == j => m.mu * m.d[i],
                _ => 0.0,
            };
            let want = sc * (cone.sign * orig.matrix.get(i, j).eval(x)) - shift;
            assert!(
                (slack[r] - want).abs() < tol,
                "row {r}: {} vs {want}",
                slack[r]
            );
        }
    }

    #[test]
    fn cones_rows_and_margins_by_hand() {
        let p = mixed();
        let c = compile(&p, &keep_equalities()).unwrap();
        let cones: Vec<Cone> = c.conic.cones.clone();
        // lyap 2x2 → psd(2) (3 rows); blk 3x3 → psd(3) (6 rows); pos 1x1 → nonneg(1);
        // fix 1x2, not square → zero(2).
        assert_eq!(
            cones,
            vec![Cone::Psd(2), Cone::Psd(3), Cone::Nonneg(1), Cone::Zero(2)]
        );
        assert_eq!(c.conic.n_rows(), 12);
        let blk = &c.provenance.cones[1];
        assert_eq!(blk.rows, 3..9);
        // d = (max|coef| of P11, of P22, of −40 t) = (1, 1, 40), μ = default 1e-6.
        let m = blk.margin.as_ref().unwrap();
        assert_eq!(m.mu, 1e-6);
        assert_eq!(m.d, vec![1.0, 1.0, 40.0]);
        // Row of entry (1,3) of blk (svec position 3 of psd(3), i.e. row 3 + 3 = 6):
        // 2 + 3t scaled by √2: b = 2√2, A = −3√2 on t (id 3); block [1,2], entry (1,1).
        let r = 6;
        assert_eq!(c.provenance.rows[r].original_entry, (0, 2));
        assert_eq!(
            c.provenance.rows[r].block,
            Some(crate::conic::BlockPos {
                bi: 0,
                bj: 1,
                i: 0,
                j: 0
            })
        );
        assert!((c.conic.b[r] - 2.0 * svec::SQRT_2).abs() < 1e-15);
        let terms: Vec<_> = c.conic.row(r).collect();
        assert_eq!(terms.len(), 1);
        assert_eq!(terms[0].0, 3);
        assert!((terms[0].1 + 3.0 * svec::SQRT_2).abs() < 1e-15);
        // Diagonal row (3,3) of blk: −40 t − μ·40 → b = −4e-5, A = +40 on t.
        let r = 3 + svec::index(2, 2);
        assert_eq!(c.conic.b[r], -1e-6 * 40.0);
        assert_eq!(c.conic.row(r).collect::<Vec<_>>(), vec![(3, 40.0)]);
        // Structural zero (2,3) of blk: a row with b = 0 and no stored coefficient.
        let r = 3 + svec::index(1, 2);
        assert_eq!(c.conic.b[r], 0.0);
        assert_eq!(c.conic.row(r).count(), 0);
        // The NSD Lyapunov entry (1,1) is 1 − 2 p11; compiled as −M: b = −1, A = −2 on p11.
        assert_eq!(c.conic.b[0], -1.0);
        assert_eq!(c.conic.row(0).collect::<Vec<_>>(), vec![(0, -2.0)]);
        // Objective: minimize p11 + p22 + 0.5.
        assert_eq!(c.conic.q, vec![1.0, 0.0, 1.0, 0.0]);
        assert_eq!((c.conic.obj_sign, c.conic.obj_const), (1.0, 0.5));
    }

    #[test]
    fn margin_precedence_and_scale_invariance() {
        let build = |per: Option<f64>, opt: Option<f64>, coef: f64| {
            let mut b = Builder::default();
            let x = b.scalar("x", 1);
            let c = b.constraint("s", 2, Relation::Psd, true, vec![vec![v(x, coef)]]);
            if let Some(m) = per {
                b.margin(c, m);
            }
            if let Some(m) = opt {
                b.option_num("margin", m, 3);
            }
            b.build()
        };
        let rhs = |p: &lmi_ir::ir::LmiProblem| {
            let s = SolverSettings::from_options(&p.options).unwrap();
            compile(p, &s).unwrap().conic.b[0]
        };
        // x > 0 → x ≥ μ·1: b = −μ (s = −μ + x).
        assert_eq!(rhs(&build(None, None, 1.0)), -1e-6);
        assert_eq!(rhs(&build(None, Some(1e-3), 1.0)), -1e-3);
        assert_eq!(rhs(&build(Some(1e-2), Some(1e-3), 1.0)), -1e-2);
        // 1e10 x > 0 → 1e10 x ≥ μ·1e10: the same x ≥ μ after scaling.
        assert_eq!(rhs(&build(None, None, 1e10)), -1e-6 * 1e10);
    }

    #[test]
    fn maximize_and_symmetric_equalities() {
        let mut b = Builder::default();
        let p = b.sym("P", 2, 1);
        let m = b.var_matrix(p);
        b.eq("sym", 2, m);
        let x = b.scalar("x", 3);
        b.eq("zero", 4, vec![vec![k(0.0), k(0.0)]]);
        b.maximize(lin(1.0, &[(x, 2.0)]), 5);
        let prob = b.build();
        let c = compile(&prob, &keep_equalities()).unwrap();
        // P == 0 with P symmetric: rows for (1,1), (1,2), (2,2) only; `zero` dropped.
        assert_eq!(c.conic.cones, vec![Cone::Zero(3)]);
        let entries: Vec<_> = c.provenance.rows.iter().map(|r| r.entry).collect();
        assert_eq!(entries, vec![(0, 0), (0, 1), (1, 1)]);
        assert!(c.notes.iter().any(|n| n.contains("`zero`")));
        // maximize 2x + 1 → minimize −2x, obj_sign −1, constant 1.
        assert_eq!(c.conic.q[x], -2.0);
        assert_eq!((c.conic.obj_sign, c.conic.obj_const), (-1.0, 1.0));
    }

    #[test]
    fn eliminated_equalities_leave_no_zero_cone_and_map_back_exactly() {
        // `mixed` has fix: [1 + p11 + p22, 2t] == 0, i.e. t = 0 and p22 = −1 − p11
        // (hand). With elimination the solver sees no Zero cone, two fewer unknowns,
        // and every point it could return maps back to one where `fix` holds exactly.
        let p = mixed();
        let c = compile(&p, &SolverSettings::default()).unwrap();
        assert!(!c.conic.cones.iter().any(|k| matches!(k, Cone::Zero(_))));
        assert_eq!(c.conic.n_vars, p.num_vars() - 2);
        assert_eq!(c.elimination.pivots.len(), 2);
        let mut seed = 11;
        for _ in 0..5 {
            let y: Vec<f64> = (0..c.conic.n_vars).map(|_| lcg(&mut seed)).collect();
            let x = c.elimination.to_original(&y);
            let fix = &p.constraints[3];
            assert_eq!(fix.name, "fix");
            let exact = c.elimination.exact_point(&y).unwrap();
            let r = crate::proof::exact_residual(&fix.matrix, &x, Some(&exact)).unwrap();
            assert!(r.exact_zero);
            // The slack of every cone is the rewritten LMI at y, which equals the
            // original LMI at x up to the rounding of x (hand: entries are O(1)).
            assert_slack_is_the_original_matrix(&p, &c, &y, &x, 1e-12);
        }
    }

    #[test]
    fn inconsistent_equalities_compile_to_an_infeasible_row() {
        // x + y = 1 and 2x + 2y = 3: twice the first minus the second is 0 = −1 (hand).
        let mut b = Builder::default();
        let x = b.scalar("x", 1);
        let y = b.scalar("y", 2);
        b.eq("a", 3, vec![vec![lin(-1.0, &[(x, 1.0), (y, 1.0)])]]);
        b.eq("b", 4, vec![vec![lin(-3.0, &[(x, 2.0), (y, 2.0)])]]);
        b.psd("pos", 5, vec![vec![v(x, 1.0)]]);
        let p = b.build();
        let c = compile(&p, &SolverSettings::default()).unwrap();
        let inc = c.elimination.inconsistency.as_ref().expect("inconsistent");
        // Re-combine the original rows exactly: no unknown left, a nonzero constant.
        let mut constant = num_rational::BigRational::from_integer(0.into());
        let mut coefs = std::collections::BTreeMap::new();
        for (ci, (i, j), m) in &inc.combination {
            let e = p.constraints[*ci].matrix.get(*i, *j);
            constant += m * crate::eliminate::rational(e.constant).unwrap();
            for &(id, cf) in &e.terms {
                *coefs
                    .entry(id)
                    .or_insert_with(|| num_rational::BigRational::from_integer(0.into())) +=
                    m * crate::eliminate::rational(cf).unwrap();
            }
        }
        assert!(
            coefs
                .values()
                .all(|v| *v == num_rational::BigRational::from_integer(0.into()))
        );
        assert_eq!(constant, inc.constant);
        assert_ne!(constant, num_rational::BigRational::from_integer(0.into()));
        // The solver sees 0 = 1.
        assert_eq!(c.conic.cones[0], Cone::Zero(1));
        assert_eq!(c.conic.b[0], 1.0);
        assert_eq!(c.conic.row(0).count(), 0);
        assert!(c.notes.iter().any(|n| n.contains("inconsistent")));
    }

    /// `10^u · ±1` with `u` uniform in [−12, 12].
    fn wide(seed: &mut u64) -> f64 {
        let e = 12.0 * lcg(seed);
        let s = if lcg(seed) < 0.0 { -1.0 } else { 1.0 };
        s * 10f64.powf(e)
    }

    #[test]
    fn elimination_property_over_wide_coefficients() {
        // Random small systems of equalities with coefficients spanning 1e-12…1e12,
        // beside a 1x1 LMI on every unknown. Consistent systems: at every point the
        // solver could return, the exact residuals are zero and the f64 residuals are
        // within 1e-9 of their terms. Made inconsistent (a combination of the rows
        // with a nonzero constant added): always detected. The residuals are checked
        // with `proof::exact_residual` and `verify::check_constraint` on the ORIGINAL
        // constraints, independently of the elimination's own arithmetic.
        let mut seed = 2024;
        let settings = SolverSettings::default();
        for case in 0..200 {
            let n = 2 + (case % 5);
            let m = 1 + (case % 3).min(n - 1);
            let mut rows: Vec<Vec<(usize, f64)>> = Vec::new();
            let mut consts = Vec::new();
            for _ in 0..m {
                let mut terms: Vec<(usize, f64)> = Vec::new();
                for id in 0..n {
                    if lcg(&mut seed) > -0.2 {
                        terms.push((id, wide(&mut seed)));
                    }
                }
                // An unknown of its own in every row (id n + r) makes the system
                // consistent whatever the other coefficients (hand).
                terms.push((n + rows.len(), wide(&mut seed)));
                rows.push(terms);
                consts.push(wide(&mut seed));
            }
            for inconsistent in [false, true] {
                let mut b = Builder::default();
                let ids: Vec<usize> = (0..n + m).map(|k| b.scalar(&format!("x{k}"), 1)).collect();
                for (r, (terms, c)) in rows.iter().zip(&consts).enumerate() {
                    let t: Vec<(usize, f64)> = terms.iter().map(|&(k, v)| (ids[k], v)).collect();
                    b.eq(&format!("e{r}"), 2, vec![vec![lin(*c, &t)]]);
                }
                if inconsistent {
                    // 2^k·row0 (exact in f64: a power of two) with its constant moved:
                    // the rows then demand c₀·2^k = c₀·2^k + shift.
                    let k = 2f64.powi((case % 61) as i32 - 30);
                    let t: Vec<(usize, f64)> =
                        rows[0].iter().map(|&(j, v)| (ids[j], k * v)).collect();
                    let c = k * consts[0];
                    // A shift that cannot round away.
                    let shift = 1.0 + c.abs();
                    b.eq("bad", 3, vec![vec![lin(c + shift, &t)]]);
                }
                for &id in &ids {
                    b.psd("box", 4, vec![vec![lin(1e3, &[(id, 1.0)])]]);
                }
                let p = b.build();
                let c = compile(&p, &settings).unwrap();
                if inconsistent {
                    assert!(
                        c.elimination.inconsistency.is_some(),
                        "case {case}: inconsistency not detected"
                    );
                    continue;
                }
                assert!(
                    c.elimination.inconsistency.is_none(),
                    "case {case}: consistent system reported inconsistent"
                );
                for _ in 0..3 {
                    let y: Vec<f64> = (0..c.conic.n_vars).map(|_| 1e3 * lcg(&mut seed)).collect();
                    let x = c.elimination.to_original(&y);
                    let exact = c.elimination.exact_point(&y);
                    for (k, con) in p.constraints.iter().enumerate() {
                        if con.relation != Relation::Eq {
                            continue;
                        }
                        let r =
                            crate::proof::exact_residual(&con.matrix, &x, exact.as_ref()).unwrap();
                        assert!(r.exact_zero, "case {case}: `{}` not exactly zero", con.name);
                        let chk = crate::verify::check_constraint(k, con, &x, &settings);
                        match chk.evidence {
                            crate::verify::Evidence::Equality { max_rel, .. } => {
                                assert!(max_rel <= 1e-9, "case {case}: relative residual {max_rel}")
                            }
                            _ => unreachable!(),
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn bad_margins_are_errors() {
        let mut b = Builder::default();
        let x = b.scalar("x", 1);
        let c = b.constraint("s", 7, Relation::Psd, true, vec![vec![v(x, 1.0)]]);
        b.margin(c, -1.0);
        let e = compile(&b.build(), &SolverSettings::default()).unwrap_err();
        assert_eq!(
            e.to_string(),
            "7:1: margin of `s`: expected a number >= 0, found `-1`"
        );
    }
}
