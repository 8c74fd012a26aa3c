//! Check a candidate point against the ORIGINAL constraints, independently of the
//! solver's own residuals.
//!
//! Stage: original `&LmiProblem` + point `x` (+ settings, + the solver's reported
//! objective) → [`verify`] → [`Verification`].
//!
//! Nothing here reads the conic problem: each constraint's matrix is rebuilt from
//! the IR at `x` in `f64`, so a mistake in compile, reduce or retrieve shows up as a
//! violated constraint instead of being hidden by a consistent-but-wrong pipeline.
//!
//! LMIs (`M ⪰ 0`, or `−M ⪰ 0` for `⪯`): with `D = diag(d)` as in
//! [`crate::compile`] (`dᵢ` = largest absolute coefficient of entry `(i,i)`, `1`
//! when structurally zero), the evidence is `λ = λ_min(D^{-1/2} S D^{-1/2})` of the
//! sign-adjusted matrix `S`, computed with faer's self-adjoint eigenvalue solver.
//! `scale` is the largest scaled entry magnitude `max_ij m_ij / √(dᵢdⱼ)`, where
//! `m_ij = |c₀| + Σ|cₖxₖ|` is the size of the terms of entry `(i,j)` AT THE POINT
//! (never a raw coefficient: a weight of 1e10 on an unknown of size 1e-11 is a term
//! of size 0.1, and a tolerance built from the raw 1e10 would be vacuous).
//! - strict, margin `μ`: `Holds` if `λ ≥ μ` and `λ > 0`; `HoldsWithinTol` if `λ > 0`
//!   and `λ ≥ μ − tol` with `tol = min(psd_tol·scale, μ)` (never more than the
//!   margin, so a strict LMI with `μ = 0` needs `λ > 0`); otherwise `Violated`;
//! - non-strict: `Holds` if `λ ≥ 0`; `HoldsWithinTol` if `λ ≥ −psd_tol·scale`;
//!   otherwise `Violated { by: −λ }`.
//!
//! Equalities: for every entry the residual `r = M(x)_ij` and the relative residual
//! `|r| / m_ij` with `m_ij` as above (`0` when `r = 0`). `Holds` if every residual is
//! exactly `0`, `HoldsWithinTol` if the largest relative residual is `≤ eq_tol`
//! (default `1e-7`), otherwise `Violated { by: largest relative residual }`. After the
//! exact elimination of [`crate::eliminate`] the solver never sees an equality, and
//! the proof shows the exact residual zero at the exact point.
//!
//! Objective: recomputed from the IR at `x` and compared with the solver's reported
//! value; consistent if they differ by at most [`OBJECTIVE_REL_TOL`] relative to the
//! magnitude of the objective's terms.
//!
//! The overall verdict is the weakest constraint verdict; `verified` additionally
//! requires a consistent objective.
//!
//! Rigorous checks ([`prove`], run by the strategy on the reported answer only), at
//! the exact point (the rationals that `x` rounds when equalities were eliminated):
//! each LMI's `sign·M(x) − μD` is tested for positive semidefiniteness by
//! [`crate::proof`] (exact LDLᵀ up to [`crate::proof::EXACT_MAX_N`], a rigorous
//! floating-point bound above). The proof moves the verdict both ways:
//! - proved (for a strict LMI with `μ = 0`: proved positive DEFINITE) → `Proved`;
//! - strict, margin not proved: `M ≻ 0` is tested without the margin; proved definite
//!   → at most `HoldsWithinTol`; singular or refuted → `Violated`;
//! - non-strict, refuted: `S + tol·D ⪰ 0` is tested (the statement within its
//!   tolerance); proved → at most `HoldsWithinTol`; refuted → `Violated`.
//!
//! Equalities are proved when their exact residual is zero; a nonzero exact residual
//! caps the verdict at `HoldsWithinTol`. [`check_optimality`] adds evidence about the
//! objective (not a proof).

use lmi_ir::ir::{Constraint, LinExpr, LmiProblem, Loc, Relation};

use crate::compile::{margin_d, margin_of};
use crate::proof::{self as rigorous, ExactPoint, LmiAtPoint, ProofOutcome, PsdProof};
use crate::solve::SolverSettings;

/// Relative tolerance of the objective consistency check.
pub const OBJECTIVE_REL_TOL: f64 = 1e-6;

/// How well a constraint holds, weakest first. New, stronger levels (an exact
/// `Proved`) can be added at the end; compare with [`Verdict::rank`].
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum Verdict {
    /// Does not hold; `by` is the amount of violation in the evidence's units.
    Violated { by: f64 },
    /// Holds up to the documented tolerance.
    HoldsWithinTol,
    /// Holds exactly in `f64` evaluation (for strict LMIs: with the full margin).
    Holds,
    /// Proved for the exact binary values of the data and the point (see
    /// [`crate::proof`]): `M(x) − μD ⪰ 0` for LMIs (with the margin actually used),
    /// an exactly zero residual for equalities.
    Proved,
}

impl Verdict {
    /// Strength of the verdict: `0` violated, `1` within tolerance, `2` holds, `3` proved.
    pub fn rank(&self) -> u8 {
        match self {
            Verdict::Violated { .. } => 0,
            Verdict::HoldsWithinTol => 1,
            Verdict::Holds => 2,
            Verdict::Proved => 3,
        }
    }

    pub fn holds(&self) -> bool {
        self.rank() >= 1
    }

    /// Stable name for reports: `violated`, `holds_within_tol`, `holds`, `proved`.
    pub fn as_str(&self) -> &'static str {
        match self {
            Verdict::Violated { .. } => "violated",
            Verdict::HoldsWithinTol => "holds_within_tol",
            Verdict::Holds => "holds",
            Verdict::Proved => "proved",
        }
    }

    fn weakest(self, other: Verdict) -> Verdict {
        if other.rank() < self.rank() {
            other
        } else {
            self
        }
    }
}

/// The numbers a verdict rests on.
#[derive(Clone, Debug, PartialEq)]
pub enum Evidence {
    Lmi {
        /// `λ_min(D^{-1/2} S D^{-1/2})` (must be `≥ 0`, or `≥ μ` when strict).
        min_eig: f64,
        /// `μ` for strict LMIs.
        margin: Option<f64>,
        /// The tolerance used: `psd_tol·scale`.
        tol: f64,
        scale: f64,
        /// Smallest and largest `dᵢ`.
        d_range: (f64, f64),
    },
    Equality {
        /// Largest `|M(x)_ij|`.
        max_abs: f64,
        /// Largest relative residual.
        max_rel: f64,
        /// The entry (0-based) with the largest relative residual.
        worst: Option<(usize, usize)>,
        tol: f64,
    },
}

/// The check of one original constraint.
#[derive(Clone, Debug, PartialEq)]
pub struct ConstraintCheck {
    /// Index into the original problem's constraints.
    pub index: usize,
    pub name: String,
    pub loc: Loc,
    pub verdict: Verdict,
    pub evidence: Evidence,
    /// The rigorous check, when [`prove`] ran.
    pub proof: Option<Proof>,
}

/// The rigorous check of one constraint ([`prove`]).
#[derive(Clone, Debug, PartialEq)]
pub enum Proof {
    /// `sign·M(x) − μD ⪰ 0` (μ = 0 for non-strict LMIs) by [`crate::proof::prove_psd`];
    /// for a strict LMI whose margin could not be proved, `definite` is the result of
    /// a second attempt at `M(x) ≻ 0` itself (the strict inequality without margin).
    Lmi {
        at_margin: PsdProof,
        definite: Option<PsdProof>,
        /// A non-strict LMI whose exact test failed: `S + tol·D ⪰ 0`, i.e. whether it
        /// holds within its tolerance.
        within_tol: Option<PsdProof>,
    },
    /// The exact residuals of an equality: `exact_zero`, else the largest one
    /// (rounded once to `f64`).
    Equality { exact_zero: bool, max_abs: f64 },
    /// A number was not finite.
    NotFinite,
}

impl Proof {
    /// One readable phrase.
    pub fn text(&self) -> String {
        use crate::proof::ProofOutcome as O;
        let outcome = |p: &PsdProof| match p.outcome {
            O::Proved { definite: true } => "proved positive definite",
            O::Proved { definite: false } => "proved positive semidefinite",
            O::Disproved => "disproved",
            O::Inconclusive => "inconclusive",
        };
        match self {
            Proof::Lmi {
                at_margin,
                definite,
                within_tol,
            } => {
                let mut t = format!("{} {}", at_margin.method.as_str(), outcome(at_margin));
                if let Some(d) = definite {
                    t += &format!("; without the margin: {} {}", d.method.as_str(), outcome(d));
                }
                if let Some(w) = within_tol {
                    t += &format!(
                        "; within the tolerance: {} {}",
                        w.method.as_str(),
                        outcome(w)
                    );
                }
                t
            }
            Proof::Equality {
                exact_zero: true, ..
            } => "exact residual 0".to_string(),
            Proof::Equality { max_abs, .. } => {
                format!("exact residual {}", lmi_ir::numfmt::fmt_report(*max_abs))
            }
            Proof::NotFinite => "not finite".to_string(),
        }
    }
}

/// The objective recomputed from `x` against the solver's value.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjectiveCheck {
    pub recomputed: f64,
    pub reported: f64,
    pub abs_diff: f64,
    pub consistent: bool,
}

/// The result of [`verify`].
#[derive(Clone, Debug, PartialEq)]
pub struct Verification {
    pub constraints: Vec<ConstraintCheck>,
    pub objective: Option<ObjectiveCheck>,
    /// The weakest constraint verdict (`Proved` when there are no constraints).
    pub verdict: Verdict,
    /// Every constraint holds (at least within tolerance) and the objective is consistent.
    pub verified: bool,
}

/// `m_ij` of the module docs: the magnitude of an entry's terms at `x`,
/// `|c₀| + Σ|cₖxₖ|` (never a raw coefficient: a coefficient of 1e10 on an unknown of
/// size 1e-11 is a term of size 0.1).
fn term_scale(e: &LinExpr, x: &[f64]) -> f64 {
    e.terms
        .iter()
        .fold(e.constant.abs(), |acc, &(id, c)| acc + (c * x[id]).abs())
}

/// Checks one constraint at `x`.
///
/// # Panics
/// When `x` is shorter than the number of scalar unknowns.
pub fn check_constraint(
    index: usize,
    c: &Constraint,
    x: &[f64],
    settings: &SolverSettings,
) -> ConstraintCheck {
    let m = &c.matrix;
    let (verdict, evidence) = match c.relation {
        Relation::Eq => {
            let mut max_abs: f64 = 0.0;
            let mut max_rel: f64 = 0.0;
            let mut worst = None;
            let mut nan = false;
            for i in 0..m.rows {
                for j in 0..m.cols {
                    let e = m.get(i, j);
                    let r = e.eval(x);
                    nan |= r.is_nan();
                    // |r| ≤ its terms' size, so a zero size means r = 0.
                    let size = term_scale(e, x);
                    let rel = if r == 0.0 { 0.0 } else { r.abs() / size };
                    max_abs = max_abs.max(r.abs());
                    if rel > max_rel || (worst.is_none() && r != 0.0) {
                        max_rel = rel;
                        worst = Some((i, j));
                    }
                }
            }
            let tol = settings.eq_tol;
            let verdict = if nan {
                Verdict::Violated { by: f64::NAN }
            } else if max_abs == 0.0 {
                Verdict::Holds
            } else if max_rel <= tol {
                Verdict::HoldsWithinTol
            } else {
                Verdict::Violated { by: max_rel }
            };
            (
                verdict,
                Evidence::Equality {
                    max_abs,
                    max_rel,
                    worst,
                    tol,
                },
            )
        }
        Relation::Psd | Relation::Nsd => {
            let n = m.rows;
            let sign = if c.relation == Relation::Psd {
                1.0
            } else {
                -1.0
            };
            let d: Vec<f64> = (0..n).map(|i| margin_d(m.get(i, i), settings)).collect();
            let sd: Vec<f64> = d.iter().map(|v| v.sqrt()).collect();
            let mut scale: f64 = 0.0;
            let mut s = faer::Mat::<f64>::zeros(n, n);
            for j in 0..n {
                for i in 0..=j {
                    let e = m.get(i, j);
                    let v = sign * e.eval(x) / (sd[i] * sd[j]);
                    scale = scale.max(term_scale(e, x) / (sd[i] * sd[j]));
                    s[(i, j)] = v;
                    s[(j, i)] = v;
                }
            }
            let min_eig = if n == 0 {
                f64::INFINITY
            } else if n == 1 {
                s[(0, 0)]
            } else if (0..n).any(|j| (0..n).any(|i| !s[(i, j)].is_finite())) {
                f64::NAN
            } else {
                match s.self_adjoint_eigenvalues(faer::Side::Lower) {
                    Ok(ev) => ev.iter().copied().fold(f64::INFINITY, f64::min),
                    Err(_) => f64::NAN,
                }
            };
            let margin = (c.strict).then(|| margin_of(c, settings));
            // Never more than the margin (strict) and a small fraction of the size of
            // the entries at the point (non-strict).
            let tol = match margin {
                Some(mu) => (settings.psd_tol * scale).min(mu),
                None => settings.psd_tol * scale,
            };
            let verdict = match margin {
                Some(mu) => {
                    if min_eig >= mu && min_eig > 0.0 {
                        Verdict::Holds
                    } else if min_eig > 0.0 && min_eig >= mu - tol {
                        Verdict::HoldsWithinTol
                    } else {
                        Verdict::Violated { by: mu - min_eig }
                    }
                }
                None => {
                    if min_eig >= 0.0 {
                        Verdict::Holds
                    } else if min_eig >= -tol {
                        Verdict::HoldsWithinTol
                    } else {
                        Verdict::Violated { by: -min_eig }
                    }
                }
            };
            let d_range = d
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
                    (lo.min(v), hi.max(v))
                });
            (
                verdict,
                Evidence::Lmi {
                    min_eig,
                    margin,
                    tol,
                    scale,
                    d_range,
                },
            )
        }
    };
    ConstraintCheck {
        index,
        name: c.name.clone(),
        loc: c.loc,
        verdict,
        evidence,
        proof: None,
    }
}

/// The rigorous check of one constraint at `x`, or at the exact point that `x`
/// rounds (see [`crate::proof`]). `tol` is the constraint's verification tolerance
/// in the scaled units of [`Evidence::Lmi`] (used for the within-tolerance attempt
/// of a non-strict LMI whose exact test fails).
pub fn prove_constraint(
    c: &Constraint,
    x: &[f64],
    exact: Option<&ExactPoint>,
    tol: f64,
    settings: &SolverSettings,
) -> Proof {
    let m = &c.matrix;
    match c.relation {
        Relation::Eq => match rigorous::exact_residual(m, x, exact) {
            Some(r) => Proof::Equality {
                exact_zero: r.exact_zero,
                max_abs: r.residuals.iter().fold(0.0f64, |a, v| a.max(v.abs())),
            },
            None => Proof::NotFinite,
        },
        Relation::Psd | Relation::Nsd => {
            let sign = if c.relation == Relation::Psd {
                1.0
            } else {
                -1.0
            };
            let d: Vec<f64> = (0..m.rows)
                .map(|i| margin_d(m.get(i, i), settings))
                .collect();
            let mu = c.strict.then(|| margin_of(c, settings));
            let at = |shift: Option<(f64, &[f64])>| {
                rigorous::prove_psd(&LmiAtPoint {
                    matrix: m,
                    sign,
                    x,
                    exact,
                    shift,
                })
            };
            let at_margin = at(mu.map(|mu| (mu, d.as_slice())));
            // Strict with margin 0: only a proof of definiteness shows M ≻ 0.
            let shown =
                at_margin.proved() && (mu.is_none_or(|mu| mu > 0.0) || at_margin.definite());
            let definite = (c.strict && !shown).then(|| at(None));
            let within_tol =
                (!c.strict && at_margin.outcome == ProofOutcome::Disproved && tol > 0.0)
                    .then(|| at(Some((-tol, d.as_slice()))));
            Proof::Lmi {
                at_margin,
                definite,
                within_tol,
            }
        }
    }
}

/// The verdict that a proof leaves: raised to [`Verdict::Proved`] when the statement
/// is proved, lowered when an exact test refutes what the floating-point check said.
fn verdict_after_proof(
    c: &Constraint,
    chk: &ConstraintCheck,
    p: &Proof,
    settings: &SolverSettings,
) -> Verdict {
    let v = chk.verdict;
    let cap = |v: Verdict, at_most: Verdict| {
        if v.rank() > at_most.rank() {
            at_most
        } else {
            v
        }
    };
    let violated = || match chk.evidence {
        Evidence::Lmi {
            min_eig,
            margin,
            tol,
            ..
        } => Verdict::Violated {
            by: (margin.unwrap_or(0.0) - min_eig).max(tol).max(0.0),
        },
        Evidence::Equality { max_rel, .. } => Verdict::Violated { by: max_rel },
    };
    match p {
        Proof::NotFinite => cap(v, Verdict::Violated { by: f64::NAN }),
        Proof::Equality {
            exact_zero: true, ..
        } => Verdict::Proved,
        Proof::Equality { .. } => cap(v, Verdict::HoldsWithinTol),
        Proof::Lmi {
            at_margin,
            definite,
            within_tol,
        } => {
            let mu = c.strict.then(|| margin_of(c, settings));
            let shown =
                at_margin.proved() && (mu.is_none_or(|mu| mu > 0.0) || at_margin.definite());
            if shown {
                return Verdict::Proved;
            }
            if c.strict {
                match definite.map(|d| d.outcome) {
                    // M ≻ 0 itself is proved; the margin is not (or not shown).
                    Some(ProofOutcome::Proved { definite: true }) => {
                        cap(v, Verdict::HoldsWithinTol)
                    }
                    // Singular or indefinite: the strict inequality is false.
                    Some(ProofOutcome::Proved { definite: false })
                    | Some(ProofOutcome::Disproved) => violated(),
                    _ if at_margin.outcome == ProofOutcome::Disproved => {
                        cap(v, Verdict::HoldsWithinTol)
                    }
                    _ => v,
                }
            } else {
                match (at_margin.outcome, within_tol.map(|w| w.outcome)) {
                    (ProofOutcome::Disproved, Some(ProofOutcome::Proved { .. })) => {
                        cap(v, Verdict::HoldsWithinTol)
                    }
                    (ProofOutcome::Disproved, Some(ProofOutcome::Disproved)) => violated(),
                    (ProofOutcome::Disproved, _) => cap(v, Verdict::HoldsWithinTol),
                    _ => v,
                }
            }
        }
    }
}

/// Adds the rigorous check to every constraint of `v` at `x` (or at the exact point
/// `x` rounds) and adjusts the verdicts: a proof raises a verdict to
/// [`Verdict::Proved`], an exact refutation lowers it (to within tolerance when the
/// tolerance-shifted statement is proved, else to violated). The overall verdict is
/// recomputed.
pub fn prove(
    problem: &LmiProblem,
    x: &[f64],
    exact: Option<&ExactPoint>,
    settings: &SolverSettings,
    v: &mut Verification,
) {
    for chk in &mut v.constraints {
        let c = &problem.constraints[chk.index];
        let tol = match chk.evidence {
            Evidence::Lmi { tol, .. } => tol,
            Evidence::Equality { .. } => 0.0,
        };
        let p = prove_constraint(c, x, exact, tol, settings);
        chk.verdict = verdict_after_proof(c, chk, &p, settings);
        chk.proof = Some(p);
    }
    v.verdict = v
        .constraints
        .iter()
        .fold(Verdict::Proved, |acc, c| acc.weakest(c.verdict));
    v.verified = v.verdict.holds() && v.objective.as_ref().is_none_or(|o| o.consistent);
}

/// Verifies `x` against every constraint of the original `problem`, and the
/// solver's `reported_objective` (user sense) against the objective at `x`.
///
/// # Panics
/// When `x` is shorter than the number of scalar unknowns.
pub fn verify(
    problem: &LmiProblem,
    x: &[f64],
    settings: &SolverSettings,
    reported_objective: Option<f64>,
) -> Verification {
    let constraints: Vec<ConstraintCheck> = problem
        .constraints
        .iter()
        .enumerate()
        .map(|(k, c)| check_constraint(k, c, x, settings))
        .collect();
    let verdict = constraints
        .iter()
        .fold(Verdict::Proved, |acc, c| acc.weakest(c.verdict));
    let objective = match (&problem.objective, reported_objective) {
        (Some(o), Some(reported)) => {
            let recomputed = o.expr.eval(x);
            let abs_diff = (recomputed - reported).abs();
            let size = term_scale(&o.expr, x).max(f64::MIN_POSITIVE);
            Some(ObjectiveCheck {
                recomputed,
                reported,
                abs_diff,
                consistent: abs_diff <= OBJECTIVE_REL_TOL * size,
            })
        }
        _ => None,
    };
    let verified = verdict.holds() && objective.as_ref().is_none_or(|o| o.consistent);
    Verification {
        constraints,
        objective,
        verdict,
        verified,
    }
}

// The certificate checks live in `crate::certificate`; re-exported for callers.
use crate::certificate::project_psd;
pub use crate::certificate::{CertificateCheck, RAY_TOL};

/// Relative tolerance of [`check_optimality`].
pub const OPTIMALITY_REL_TOL: f64 = 1e-5;

/// The optimality evidence of a primal point: the solver's dual point, projected onto
/// the dual cone, checked in the ORIGINAL (unscaled) coordinates.
///
/// For any `x` and any `z ∈ K*`, `qᵀx − (−bᵀz) = zᵀs + rᵀx` with `s = b − Ax` and
/// the dual residual `r = Aᵀz + q`. With `z` dual feasible (`r = 0`), `−bᵀz` is a
/// lower bound on the optimum; the solver's `z` is only nearly so, and
/// `gap = |qᵀx + bᵀz| + Σ|rₖxₖ|` measures how far the pair is from certifying that
/// `x` is optimal, in the units of `x`. `rel_gap` divides it by the size of the
/// objective's terms `Σ|qₖxₖ| + Σ|bᵣzᵣ|`. This is what a solver's own tolerances
/// cannot show after rescaling: they are met in the scaled units, where a variable
/// with a small scale factor has its dual residual shrunk by that factor.
/// Not a proof (a bound on `rᵀx'` over all feasible `x'` is not available); it is
/// reported as evidence, and the strategy prefers answers that pass it.
#[derive(Clone, Debug, PartialEq)]
pub struct OptimalityCheck {
    pub primal: f64,
    /// `−bᵀz` of the projected dual point (conic sense).
    pub dual: f64,
    /// `Σ|rₖxₖ|`.
    pub residual_term: f64,
    pub rel_gap: f64,
    pub ok: bool,
}

/// See [`OptimalityCheck`]; `None` without an objective (all `q = 0`).
pub fn check_optimality(
    conic: &crate::conic::ConicProblem,
    raw: &crate::solve::RawSolution,
) -> Option<OptimalityCheck> {
    use crate::conic::Cone;
    if conic.q.iter().all(|&q| q == 0.0) || raw.z.len() != conic.n_rows() {
        return None;
    }
    let mut z = raw.z.clone();
    let mut finite = z.iter().chain(&raw.x).all(|v| v.is_finite());
    if finite {
        for (cone, rows) in conic.cones.iter().zip(conic.cone_ranges()) {
            match *cone {
                Cone::Zero(_) => {}
                Cone::Nonneg(_) => z[rows].iter_mut().for_each(|v| *v = v.max(0.0)),
                Cone::Psd(n) => finite &= project_psd(n, &mut z[rows]),
            }
        }
    }
    let x = &raw.x;
    let primal: f64 = conic.q.iter().zip(x).map(|(q, x)| q * x).sum();
    let dual: f64 = -z.iter().zip(&conic.b).map(|(z, b)| z * b).sum::<f64>();
    let atz = conic.at_times(&z);
    let residual_term: f64 = atz
        .iter()
        .zip(&conic.q)
        .zip(x)
        .map(|((a, q), x)| ((a + q) * x).abs())
        .sum();
    let size: f64 = conic
        .q
        .iter()
        .zip(x)
        .map(|(q, x)| (q * x).abs())
        .sum::<f64>()
        + z.iter()
            .zip(&conic.b)
            .map(|(z, b)| (z * b).abs())
            .sum::<f64>();
    let rel_gap = ((primal - dual).abs() + residual_term) / size.max(f64::MIN_POSITIVE);
    let rel_gap = if finite { rel_gap } else { f64::NAN };
    Some(OptimalityCheck {
        primal,
        dual,
        residual_term,
        rel_gap,
        ok: rel_gap <= OPTIMALITY_REL_TOL,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use lmi_ir::builder::{Builder, lin};

    #[test]
    fn equalities_are_judged_against_their_terms_not_raw_coefficients() {
        // Λ·d − 100p = 0 with Λ = 1e10 at d = 1e-11, p = 0.5 (hand): residual
        // 0.1 − 50 = −49.9 against terms 0.1 + 50 = 50.1, relative 0.996: violated.
        // Against the raw coefficient 1e10 it would be 5e-9 and "hold within 1e-7".
        let mut b = Builder::default();
        let d = b.scalar("d", 1);
        let p = b.scalar("p", 1);
        b.eq("spr", 2, vec![vec![lin(0.0, &[(d, 1e10), (p, -100.0)])]]);
        let prob = b.build();
        let chk = check_constraint(
            0,
            &prob.constraints[0],
            &[1e-11, 0.5],
            &SolverSettings::default(),
        );
        match chk.evidence {
            Evidence::Equality { max_rel, .. } => {
                assert!((max_rel - 49.9 / 50.1).abs() < 1e-12, "{max_rel}")
            }
            _ => unreachable!(),
        }
        assert!(matches!(chk.verdict, Verdict::Violated { .. }));
    }

    #[test]
    fn a_bound_just_below_is_violated() {
        // p − 1e-6 ≥ 0 at p = 9.7e-7 (hand): −3e-8 against terms 1.97e-6; the
        // tolerance is 1e-7 of the terms (2e-13), so it is violated.
        let mut b = Builder::default();
        let p = b.scalar("p", 1);
        b.psd("p_pos", 2, vec![vec![lin(-1e-6, &[(p, 1.0)])]]);
        let prob = b.build();
        let chk = check_constraint(
            0,
            &prob.constraints[0],
            &[9.7e-7],
            &SolverSettings::default(),
        );
        assert!(matches!(chk.verdict, Verdict::Violated { .. }), "{chk:?}");
    }

    #[test]
    fn strict_with_margin_zero_needs_definiteness() {
        // B'PB > 0 with two identical actuator columns B = [b, b], b = (1, 0): the
        // matrix is p11·[1 1; 1 1], singular at every point (hand). With margin 0 a
        // floating-point eigenvalue of 0 (or a rounding above it) must not pass, and
        // the exact proof (positive SEMIdefinite only) must refute the strict claim.
        let mut b = Builder::default();
        let p11 = b.scalar("p11", 1);
        let e = || lin(0.0, &[(p11, 1.0)]);
        b.constraint(
            "sing",
            2,
            Relation::Psd,
            true,
            vec![vec![e(), e()], vec![e(), e()]],
        );
        b.option_num("margin", 0.0, 3);
        let prob = b.build();
        let settings = SolverSettings::from_options(&prob.options).unwrap();
        let x = [1.0];
        let mut v = verify(&prob, &x, &settings, None);
        assert!(!v.constraints[0].verdict.holds(), "{:?}", v.constraints[0]);
        prove(&prob, &x, None, &settings, &mut v);
        assert!(matches!(v.constraints[0].verdict, Verdict::Violated { .. }));
        assert!(!v.verified);
    }
}
