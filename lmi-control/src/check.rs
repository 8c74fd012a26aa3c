//! check: the stage "recover and check". After a verified solve, recover the controller of every
//! `synth` declaration (Eq. (36)-(37) for `outfb`, K = W Y⁻¹ for `statefb`, κ = w/p for
//! `pgain`) and check it in original coordinates, independently of the LMIs:
//!
//! - closed-loop eigenvalues of each synth's loop;
//! - every construct call re-read with the Lyapunov matrix set to the identity
//!   ([`Frame::System`]): its arguments are then the closed-loop system itself, so a
//!   region is checked on the eigenvalues, an H∞ bound by a Hamiltonian norm
//!   computation, an H2 bound by a Lyapunov equation (a construct without such a
//!   test, e.g. `kyp`, gets an explicit `unchecked` line);
//! - every constraint re-read with the recovered Lyapunov matrix ([`Frame::Lyapunov`]):
//!   the original, bilinear inequality in the recovered controller (e.g. the paper's
//!   (23) and (28)-(33)), checked by eigenvalues (LMIs) or residuals (equalities).
//!
//! Every constraint of the problem ends up with at least one line: a check, "no
//! original-coordinate form" or "unchecked: <reason>"; none is dropped silently.
//!
//! # The analysis of the recovered controller
//! The readings above evaluate the original inequalities at the recovered Lyapunov
//! matrix, whose recovery error (u·cond(I − PQ)) can exceed every margin of an
//! ill-conditioned design: such a check "cannot be confirmed". But the controller the
//! user gets does not need THAT Lyapunov matrix. The analysis ([`Frame::Analysis`])
//! re-reads the spec with the recovered controller and every other variable fixed at
//! their values and a fresh Lyapunov matrix per synth: every constraint is then an LMI
//! in the fresh variables alone (bilinear terms become linear once the controller is
//! fixed), and it is solved and verified like any spec: its equalities (the KYP
//! condition PB = Cᵀ of an SPR design) are eliminated exactly, its LMIs proved exactly
//! at the exact point. A verified analysis proves that the controller satisfies each
//! analysed constraint with some Lyapunov matrix, so a check on such a constraint that
//! is only "cannot be confirmed" or "marginal" no longer blocks `controller verified`
//! (a check that FAILS still does). Its strict margins are the design's times
//! [`ANALYSIS_MARGIN_FACTOR`] (an optimum's active constraints sit at exactly the
//! design's margin; any positive margin proves strictness). Caveat: the closed-loop
//! constants are formed by the
//! elaborator in `f64` from the recovered matrices (errors of order u relative to their
//! terms, far below the strict margins).
//!
//! # Which constraints have an original-coordinate form
//! For `outfb` the solved LMI and its reading with the recovered Lyapunov matrix are
//! related by the congruence of Eq. (35): X̃ = Π₁ᵀP̃Π₁, 𝒜 = Π₁ᵀP̃ÃΠ₁, ℬ = Π₁ᵀP̃B̃,
//! 𝒞 = C̃Π₁, 𝒟 = D̃. A constraint `F(K.X, K.A, K.B, K.C, K.D, …) ⋈ 0` is equivalent to
//! its original-coordinate reading exactly when F(TᵀP̃T, TᵀP̃ÃT, TᵀP̃B̃, C̃T, D̃) =
//! Sᵀ F(P̃, P̃Ã, P̃B̃, C̃, D̃) S for every invertible T, with S = blkdiag(T or I, …) a fixed
//! pattern of T-blocks and identity rows: then M_LMI = Sᵀ M_orig S at T = Π₁, and a
//! congruence preserves `≺ 0`, `⪰ 0` and `= 0` (Sylvester's law of inertia). That is
//! the case when, block by block, the transformed quantities enter linearly with
//! scalar factors (`-r*K.X`, `K.A - c*K.X`, `K.B - Lambda*K.C'`), constants sit only
//! in rows/columns that T does not touch (`-g*I` in the w/z rows of `hinf`), and the
//! right-hand side is 0. It is not the case for a constant against a T-block
//! (`K.X < 8*I`: Π₁ᵀP̃Π₁ − 8I is not congruent to P̃ − 8I), for a constant matrix
//! multiplying a transformed quantity (`E'*K.X*E`), or for a part of a T-block
//! (`K.X[1:2, 1:2]` is Q, not P̃₁₁). Such a constraint is reported as "no
//! original-coordinate form; checked in the LMI variables only" (its value in the LMI
//! variables is shown; the LMI verification above is what covers it).
//! The test is numerical and structural, independent of the solution: the spec is
//! re-read ([`Frame::Congruence`]) with generic (pseudo-random) controller matrices
//! and P̃, with T = I, T = 2I (which rows scale by 2 gives the pattern S) and a generic
//! T, and the identity is checked to 1e-8 of the size of its terms. `statefb` and
//! `pgain` involve no congruence (their Lyapunov reading is the solved LMI with
//! W = K Y, w = p κ substituted), so every constraint of theirs passes the test.
//!
//! # Tolerance
//! The recovered matrices carry an error relative to their size of about u·κ, κ the
//! amplification of the inversion (cond(I − PQ) for outfb, cond(Y) for statefb, 1 for
//! pgain), or the measured backward error of the recovery when that is larger (the
//! Eq. (37) residual, the asymmetry of R; ‖KY − W‖/‖W‖). Copies of solver variables
//! (Dc = D̂, Y, p) carry none. Its effect on a constraint is measured:
//! the spec is re-read with every recovered matrix perturbed by a pseudo-random
//! relative amount of that size; the 2-norm of the change of the matrix (by Weyl's
//! inequality, how far it moves the eigenvalues) plus the rounding of the evaluation
//! (n·u·max|M|), over max|M|, is the tolerance. An LMI
//! (value = smallest eigenvalue of ±M / max|M|) holds when value > tol, fails when
//! value < −tol, is marginal (holds within the recovery accuracy of the boundary) in
//! between when tol <= [`CAP`] and "cannot be confirmed" when tol > [`CAP`]. An
//! equality is judged per entry against the size of its terms at the point in the LMI
//! variables, |c₀| + Σ|cₖxₖ| (after carrying it back by Sᵀ·S), never against a raw
//! coefficient; its tolerance is the recovery error (capped as above) plus the
//! residual the solved equality itself has at the point (which the verification of
//! the LMIs judges, not this stage). "Cannot be confirmed" makes
//! `controller verified: no`.
//!
//! Input: the IR, the solution and the spec as a [`Reread`] (the driver's parsed
//! `lmi_dsl::Model` at fixed params), plus the analysis as a callback (it solves, so it
//! is the driver's). Output: [`ControllerReport`] (rendered by the driver's report).
//! Module map: [`crate::recover`] (the controllers), [`crate::closed_loop`] (the
//! construct checks), [`crate::congruence`] (which constraints have an
//! original-coordinate form), this module (the Lyapunov checks, verdicts and the
//! report).

use std::collections::HashMap;

use lmi_ir::ir::{self, Construct, LmiProblem, Relation};
use lmi_ir::reading::{ConstructCall, Frame, Reinterpreted, Reread, SynthValues};
use lmi_ir::status::Status;

use crate::closed_loop::construct_checks;
use crate::congruence::{build_s, congruence, congruent2};
use crate::matrix::{Matrix, NumError};
use crate::recover::{RecoveryError, UNIT_ROUNDOFF, recover};
use crate::systems;

pub use crate::recover::Recovered;
pub use crate::verdict::{
    CAP, Check, Verdict, equality_verdict, failed, lmi_verdict, relative_residual,
};

/// The analysis's strict margin relative to the design's (see `analyse`).
pub const ANALYSIS_MARGIN_FACTOR: f64 = 1e-2;

/// How many margins the analysis tries (`μ·f`, `μ·f²`, … with f =
/// [`ANALYSIS_MARGIN_FACTOR`]) before it reports no verified point.
pub const ANALYSIS_TRIES: usize = 3;

/// The relative size of the probing perturbation of the recovered matrices (2⁻²⁰:
/// small enough for the change to be linear, large enough to stand above rounding).
const PROBE: f64 = 1.0 / 1_048_576.0;

#[derive(Clone, Debug)]
pub struct SynthResult {
    pub name: String,
    pub recovered: Result<Recovered, RecoveryError>,
    /// Closed-loop eigenvalues (re, im).
    pub eigenvalues: Vec<(f64, f64)>,
    /// The estimated relative error of the recovered matrices, about u·κ (see the
    /// module docs); NaN when the recovery failed.
    pub recovery_error: f64,
}

#[derive(Clone, Debug, Default)]
pub struct ControllerReport {
    pub synths: Vec<SynthResult>,
    pub checks: Vec<Check>,
    /// Constraints that could not be expressed in original coordinates (they use a
    /// transformed variable directly); each also has an `unchecked` line in `checks`.
    pub not_expressible: Vec<String>,
    /// The analysis of the recovered controller (see the module docs).
    pub analysis: Option<Analysis>,
}

/// The analysis of the recovered controller: the spec re-read with the controller and
/// every other variable fixed at their values and a fresh Lyapunov matrix per synth
/// ([`Frame::Analysis`]), solved and verified like any spec (exact elimination of the
/// KYP-type equalities, exact proofs of the LMIs).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct Analysis {
    /// The analysis problem's point verified: every analysed constraint holds for the
    /// recovered controller with the Lyapunov matrix found.
    pub verified: bool,
    /// The analysis run's status.
    pub status: Status,
    /// The constraints in the analysis problem.
    pub constraints: Vec<String>,
    /// The constraints without a reading in the analysis frame (left out).
    pub missing: Vec<String>,
    /// Solver attempts used (over every margin tried).
    pub attempts: usize,
    /// The relative strict margin of the last analysis run.
    pub margin: f64,
}

impl ControllerReport {
    /// Every recovery succeeded, no check fails, and every check that cannot be
    /// confirmed (or is marginal) by the numerical reading is on a constraint that a
    /// verified analysis proves for the recovered controller.
    pub fn verified(&self) -> bool {
        let covered = |c: &Check| {
            self.analysis
                .as_ref()
                .is_some_and(|a| a.verified && a.constraints.contains(&c.constraint))
        };
        self.synths.iter().all(|s| s.recovered.is_ok())
            && self
                .checks
                .iter()
                .all(|c| c.verdict.acceptable() || (c.verdict != Verdict::Fails && covered(c)))
    }
}

/// A deterministic pseudo-random sequence in [-1, 1) (64-bit LCG, Knuth's constants),
/// for the generic points of the congruence test and the error probes.
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }

    fn matrix(&mut self, rows: usize, cols: usize) -> Matrix {
        Matrix {
            rows,
            cols,
            data: (0..rows * cols).map(|_| self.next()).collect(),
        }
    }
}

/// A generic stand-in for a recovered matrix: same shape, O(1) pseudo-random entries,
/// symmetric for the Lyapunov matrices, positive for a scalar `p`.
fn generic_like(role: &str, m: &Matrix, rng: &mut Lcg) -> Matrix {
    let mut r = rng.matrix(m.rows, m.cols);
    if matches!(role, "Pt" | "Y") && m.rows == m.cols {
        r = r.add(&r.transpose()).unwrap_or(r);
    }
    if role == "p" {
        r.data.iter_mut().for_each(|v| *v = 1.5 + 0.5 * *v);
    }
    r.clone()
}

/// The matrix of a constraint at x and the size of its terms, |c₀| + Σ|cₖxₖ| per entry.
fn at_point(c: &ir::Constraint, x: &[f64]) -> (Matrix, Matrix) {
    let (mut v, mut t) = (Vec::new(), Vec::new());
    for e in &c.matrix.entries {
        let mut val = e.constant;
        let mut size = e.constant.abs();
        for &(id, coef) in &e.terms {
            let term = coef * x.get(id).copied().unwrap_or(f64::NAN);
            val += term;
            size += term.abs();
        }
        v.push(val);
        t.push(size);
    }
    let mk = |data| Matrix {
        rows: c.matrix.rows,
        cols: c.matrix.cols,
        data,
    };
    (mk(v), mk(t))
}

/// The smallest eigenvalue of ±m (the sign of `relation`) over its largest entry.
fn normalised_margin(relation: Relation, m: &Matrix) -> Result<f64, NumError> {
    let sign = if relation == Relation::Psd { 1.0 } else { -1.0 };
    let scale = m.max_abs().max(f64::MIN_POSITIVE);
    systems::min_eig_sym(&m.scale(sign)).map(|e| e / scale)
}

/// Everything the check of one constraint in original coordinates needs.
struct Inputs<'a> {
    c: &'a ir::Constraint,
    /// The matrix with the recovered controller and Lyapunov matrix.
    m: &'a Matrix,
    /// Its estimated change from the recovery error (the measured change under a
    /// perturbation of the recovered matrices of the size of their error).
    err: &'a Matrix,
    /// The congruence (S_r, S_c) at T = Π₁.
    sr: &'a Matrix,
    sc: &'a Matrix,
    /// The solved constraint at x and the size of its terms.
    lmi: &'a Matrix,
    terms: &'a Matrix,
}

/// The original (bilinear) constraint with the recovered Lyapunov matrix.
fn lyapunov_check(i: &Inputs) -> Check {
    let c = i.c;
    let dim = i.m.rows.max(1) as f64;
    match c.relation {
        Relation::Eq => {
            // Carried back to the LMI variables (Sᵀ M S; S = I unless the equality
            // involves a T-block) and judged entry by entry against the terms of the
            // solved entry at the point.
            let (Some(r), Some(dr), Some(round)) = (
                congruent2(i.sr, i.m, i.sc),
                congruent2(
                    &i.sr.map(f64::abs),
                    &i.err.map(f64::abs),
                    &i.sc.map(f64::abs),
                ),
                congruent2(&i.sr.map(f64::abs), &i.m.map(f64::abs), &i.sc.map(f64::abs)),
            ) else {
                return failed(
                    &c.name,
                    "equality in original coordinates",
                    "shape mismatch",
                );
            };
            let value = relative_residual(&r.data, &i.terms.data);
            let recovery: Vec<f64> = dr
                .data
                .iter()
                .zip(&round.data)
                .map(|(d, m)| d.abs() + dim * UNIT_ROUNDOFF * m)
                .collect();
            let recovery = relative_residual(&recovery, &i.terms.data);
            let solved = relative_residual(&i.lmi.data, &i.terms.data);
            let tol = recovery + solved;
            let verdict = equality_verdict(value, solved, recovery);
            Check::new(
                &c.name,
                "equality in original coordinates (largest residual relative to the size of its terms at the point)",
                value,
                tol,
                verdict,
                format!(
                    "entries of the original matrix with the recovered controller and Lyapunov matrix; tolerance = recovery error + the residual of the solved equality (judged by the verification of the LMIs){}",
                    if recovery > CAP {
                        format!(
                            "; the recovery error {} is above the cap {}",
                            lmi_ir::numfmt::fmt_report(recovery),
                            lmi_ir::numfmt::fmt_report(CAP)
                        )
                    } else {
                        String::new()
                    }
                ),
            )
        }
        Relation::Psd | Relation::Nsd => {
            let what = if c.strict {
                "strict inequality in original coordinates (smallest eigenvalue / largest entry)"
            } else {
                "inequality in original coordinates (smallest eigenvalue / largest entry)"
            };
            match normalised_margin(c.relation, i.m) {
                Ok(value) => {
                    // Weyl: the eigenvalues move by at most the 2-norm of the change.
                    let scale = i.m.max_abs().max(f64::MIN_POSITIVE);
                    let moved = systems::singular_values(i.err)
                        .ok()
                        .and_then(|s| s.first().copied())
                        .unwrap_or(f64::INFINITY);
                    let tol = (moved + dim * UNIT_ROUNDOFF * scale) / scale;
                    let verdict = lmi_verdict(value, tol);
                    let note = match verdict {
                        Verdict::Marginal => {
                            ", marginal: within the recovery accuracy of the boundary"
                        }
                        Verdict::CannotConfirm => {
                            ", within its tolerance of the boundary and the tolerance is above the cap"
                        }
                        _ => "",
                    };
                    Check::new(
                        &c.name,
                        format!("{what}{note}"),
                        value,
                        tol,
                        verdict,
                        "eigenvalues of the original matrix with the recovered controller and Lyapunov matrix; bound = tolerance from the measured recovery error",
                    )
                }
                Err(e) => failed(&c.name, what, &e.to_string()),
            }
        }
    }
}

/// A constraint without an original-coordinate form: its value in the LMI variables.
fn lmi_only(c: &ir::Constraint, lmi: &Matrix, terms: &Matrix, why: &str) -> Check {
    let (what, value) = match c.relation {
        Relation::Eq => (
            "no original-coordinate form; checked in the LMI variables only (largest residual relative to its terms at the point)",
            relative_residual(&lmi.data, &terms.data),
        ),
        _ => (
            "no original-coordinate form; checked in the LMI variables only (smallest eigenvalue / largest entry at the point)",
            normalised_margin(c.relation, lmi).unwrap_or(f64::NAN),
        ),
    };
    Check::new(
        &c.name,
        what,
        value,
        f64::NAN,
        Verdict::LmiOnly,
        format!("{why}; its verdict is the verification of the LMIs above"),
    )
}

type Readings = HashMap<String, Option<Matrix>>;

fn readings(r: Reinterpreted) -> Readings {
    r.constraints
        .into_iter()
        .map(|(n, m)| (n, m.clone()))
        .collect()
}
/// Recover every synth's controller at `x` and check everything in original
/// coordinates; `spec` re-reads the spec (at the params and point of `x`), `analyse`
/// runs the analysis of the recovered controllers (their values by role; module docs).
pub fn recover_and_check(
    p: &LmiProblem,
    x: &[f64],
    spec: &dyn Reread,
    analyse: &dyn Fn(&[SynthValues]) -> Option<Analysis>,
) -> ControllerReport {
    let mut report = ControllerReport::default();
    if p.synths.is_empty() {
        return report;
    }
    let mut aux = Vec::new();
    for s in &p.synths {
        match recover(p, s, x) {
            Ok((r, a)) => {
                let eigs = systems::eigenvalues(r.closed_loop()).unwrap_or_default();
                report.synths.push(SynthResult {
                    name: s.name.clone(),
                    recovered: Ok(r),
                    eigenvalues: eigs,
                    recovery_error: a.error,
                });
                aux.push(a);
            }
            Err(e) => report.synths.push(SynthResult {
                name: s.name.clone(),
                recovered: Err(e),
                eigenvalues: Vec::new(),
                recovery_error: f64::NAN,
            }),
        }
    }
    if aux.len() != p.synths.len() {
        return report;
    }
    // Closed-loop stability of every synth's loop.
    for s in &report.synths {
        if let Ok(r) = &s.recovered {
            let abscissa = s
                .eigenvalues
                .iter()
                .map(|e| e.0)
                .fold(f64::NEG_INFINITY, f64::max);
            report.checks.push(Check::pass(
                &format!("synth {}", s.name),
                "closed-loop stability (largest real part of an eigenvalue)",
                abscissa,
                0.0,
                abscissa < 0.0 && s.eigenvalues.len() == r.closed_loop().rows,
                "eigenvalues of the closed-loop state matrix built from the recovered controller",
            ));
        }
    }
    let synth_values = |vals: &dyn Fn(usize, &str, &Matrix) -> Matrix,
                        t: &dyn Fn(usize) -> Option<Matrix>| {
        p.synths
            .iter()
            .zip(&aux)
            .enumerate()
            .map(|(k, (s, a))| {
                let mut values: Vec<(String, Matrix)> = a
                    .values
                    .iter()
                    .map(|(role, m)| (role.clone(), vals(k, role, m)))
                    .collect();
                if let Some(t) = t(k) {
                    values.push(("T".into(), t));
                }
                SynthValues {
                    name: s.name.clone(),
                    values,
                }
            })
            .collect::<Vec<_>>()
    };
    let read = |values: &[SynthValues], frame| spec.reread(values, frame);
    let real = synth_values(&|_, _, m| m.clone(), &|_| None);
    report.analysis = analyse(&real);

    // Closed-loop checks of the constructs.
    let sys = read(&real, Frame::System);
    let grams: Vec<&ConstructCall> = sys
        .constructs
        .iter()
        .filter(|c| c.kind == Construct::H2Gram)
        .collect();
    let mut paired = Vec::new();
    for call in &sys.constructs {
        report
            .checks
            .extend(construct_checks(call, &grams, &mut paired));
    }
    for g in &grams {
        if !paired.contains(&g.constraint) {
            report.checks.push(Check::unchecked(
                &g.constraint,
                "closed-loop H2 norm",
                "unchecked: no `h2_lyap` constraint was paired with this `h2_gram`",
            ));
        }
    }

    // The original constraints with the recovered Lyapunov matrix.
    let lyap = readings(read(&real, Frame::Lyapunov));
    // The same with every recovered matrix perturbed by PROBE times its relative error
    // (weighted to the largest), to measure the effect of the recovery error.
    let weight = |k: usize, role: &str| {
        let e = if aux[k].exact.contains(&role) {
            0.0
        } else {
            aux[k].error
        };
        e + 4.0 * UNIT_ROUNDOFF
    };
    let wmax = (0..aux.len())
        .flat_map(|k| aux[k].values.iter().map(move |(r, _)| (k, r)))
        .map(|(k, r)| weight(k, r))
        .fold(4.0 * UNIT_ROUNDOFF, f64::max);
    let mut rng = Lcg(0x5eed_1357_9bdf_2468);
    let mut perturbed = real.clone();
    for (k, sv) in perturbed.iter_mut().enumerate() {
        for (role, m) in sv.values.iter_mut() {
            let size = m.data.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            let h = PROBE * weight(k, role) / wmax * size;
            let mut d = rng.matrix(m.rows, m.cols);
            // A symmetric matrix stays symmetric (the IR rejects asymmetric LMIs).
            if matches!(role.as_str(), "Pt" | "Y") && m.rows == m.cols {
                d = d.add(&d.transpose()).unwrap_or(d).scale(0.5);
            }
            m.data
                .iter_mut()
                .zip(&d.data)
                .for_each(|(v, r)| *v += h * r);
        }
    }
    let pert = readings(read(&perturbed, Frame::Lyapunov));

    // The congruence test at generic points (see the module docs).
    let mut g = Lcg(0x0123_4567_89ab_cdef);
    let generic: Vec<Vec<(String, Matrix)>> = aux
        .iter()
        .map(|a| {
            a.values
                .iter()
                .map(|(r, m)| (r.clone(), generic_like(r, m, &mut g)))
                .collect()
        })
        .collect();
    let t_size: Vec<Option<usize>> = aux.iter().map(|a| a.pi1.as_ref().map(|t| t.rows)).collect();
    let t_random: Vec<Option<Matrix>> = t_size
        .iter()
        .map(|s| {
            s.map(|n| {
                let r = g.matrix(n, n).scale(0.5);
                Matrix::eye(n).add(&r).unwrap_or(r)
            })
        })
        .collect();
    let with_t = |t: &dyn Fn(usize) -> Option<Matrix>| {
        synth_values(&|k, role, _| generic_at(&generic, k, role), t)
    };
    let eye_t = |k: usize, factor: f64| t_size[k].map(|n| Matrix::eye(n).scale(factor));
    let at_i = readings(read(&with_t(&|k| eye_t(k, 1.0)), Frame::Congruence));
    let doubled: Vec<(usize, usize, Readings)> = (0..aux.len())
        .filter_map(|k| t_size[k].map(|n| (k, n)))
        .map(|(k, n)| {
            let r = read(
                &with_t(&|j| eye_t(j, if j == k { 2.0 } else { 1.0 })),
                Frame::Congruence,
            );
            (k, n, readings(r))
        })
        .collect();
    let at_t = readings(read(
        &with_t(&|k| t_random[k].as_ref().cloned()),
        Frame::Congruence,
    ));
    let pis: Vec<Option<Matrix>> = aux.iter().map(|a| a.pi1.clone()).collect();

    for c in &p.constraints {
        let uses_synth = c.matrix.entries.iter().any(|e| {
            e.terms.iter().any(|t| {
                let d = p.scalars[t.0].decl;
                p.synths.iter().any(|s| s.vars.contains(&d))
            })
        });
        if !uses_synth {
            report.checks.push(Check::unchecked(
                &c.name,
                "constraint without synth quantities",
                "unchecked here: it involves no synth quantity, so it reads the same in both coordinates and is covered by the verification of the LMIs",
            ));
            continue;
        }
        let (lmi, terms) = at_point(c, x);
        let Some(Some(m)) = lyap.get(&c.name) else {
            report.not_expressible.push(c.name.clone());
            report.checks.push(Check::unchecked(
                &c.name,
                "original-coordinate form",
                "unchecked: it uses the transformed variables directly (not through the synth's quantities), so it has no meaning in original coordinates; covered by the verification of the LMIs only",
            ));
            continue;
        };
        // The congruence pattern and its identity at a generic T.
        let equivalent = (|| {
            let m1 = at_i.get(&c.name)?.as_ref()?;
            let probes: Vec<(usize, usize, Matrix)> = doubled
                .iter()
                .map(|(k, n, r)| Some((*k, *n, r.get(&c.name)?.clone()?)))
                .collect::<Option<_>>()?;
            let mt = at_t.get(&c.name)?.as_ref()?;
            congruence(m1, &probes, mt, &t_random, c.relation != Relation::Eq)
        })();
        let Some(pattern) = equivalent else {
            report.checks.push(lmi_only(
                c,
                &lmi,
                &terms,
                "the congruence of Eq. (35) does not carry it (a constant or a constant factor against a transformed block, or a part of one)",
            ));
            continue;
        };
        let (Some(sr), Some(sc)) = (build_s(&pattern.0, &pis), build_s(&pattern.1, &pis)) else {
            report.checks.push(failed(
                &c.name,
                "original-coordinate form",
                "internal error: no Π₁",
            ));
            continue;
        };
        if m.rows != c.matrix.rows
            || m.cols != c.matrix.cols
            || sr.rows != m.rows
            || sc.rows != m.cols
        {
            report.checks.push(failed(
                &c.name,
                "original-coordinate form",
                "internal error: its size differs from the solved LMI's",
            ));
            continue;
        }
        let err = match pert.get(&c.name) {
            Some(Some(mp)) => mp
                .sub(m)
                .map(|d| d.scale(wmax / PROBE))
                .unwrap_or_else(|_| Matrix {
                    rows: m.rows,
                    cols: m.cols,
                    data: vec![f64::INFINITY; m.data.len()],
                }),
            _ => Matrix {
                rows: m.rows,
                cols: m.cols,
                data: vec![f64::INFINITY; m.data.len()],
            },
        };
        report.checks.push(lyapunov_check(&Inputs {
            c,
            m,
            err: &err,
            sr: &sr,
            sc: &sc,
            lmi: &lmi,
            terms: &terms,
        }));
    }
    report
}

fn generic_at(generic: &[Vec<(String, Matrix)>], k: usize, role: &str) -> Matrix {
    generic[k]
        .iter()
        .find(|(r, _)| r == role)
        .map(|(_, m)| m.clone())
        .unwrap_or_else(|| Matrix::scalar(1.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The audit's `spr_weighted.lmi` entry, by hand: the entry is off by 60.5 with
    /// terms of size 39.5 and 100, so its relative residual is 60.5 / 139.5 = 0.43369…
    /// (against the raw coefficient 1e10 it would have looked like 6.05e-9).
    #[test]
    fn equality_residual_is_relative_to_its_terms() {
        let r = relative_residual(&[60.5, 0.0, 1e-20], &[39.5 + 100.0, 0.0, 1.0]);
        assert!((r - 60.5 / 139.5).abs() < 1e-15, "{r}");
        assert_eq!(equality_verdict(r, 0.0, 1e-12), Verdict::Fails);
        // Within the residual of the solved equality plus the recovery error: holds;
        // with a recovery error above the cap: cannot be confirmed.
        assert_eq!(equality_verdict(1e-9, 1e-9, 1e-12), Verdict::Holds);
        assert_eq!(equality_verdict(1e-9, 0.0, 1e-3), Verdict::CannotConfirm);
        // Worse than the solved equality by more than the recovery error: fails.
        assert_eq!(equality_verdict(r, 1e-9, 1e-12), Verdict::Fails);
        // A nonzero residual where the solved entry has no terms at all counts.
        assert_eq!(relative_residual(&[1e-30], &[0.0]), f64::INFINITY);
    }

    /// The old tolerance 1e-7 cond(I - PQ) with cond = 1.67e8 (the audit's xbound
    /// case): value -0.51 was "holds". Now a tolerance above the cap cannot confirm.
    #[test]
    fn an_impossible_tolerance_cannot_confirm() {
        let tol = 1e-7 * 1.667e8;
        assert_eq!(lmi_verdict(-0.51, tol), Verdict::CannotConfirm);
        assert_eq!(lmi_verdict(0.0148, 1e-7), Verdict::Holds);
        assert_eq!(lmi_verdict(1e-16, 1e-7), Verdict::Marginal);
        assert_eq!(lmi_verdict(-1e-3, 1e-7), Verdict::Fails);
        assert_eq!(lmi_verdict(f64::NAN, 1e-7), Verdict::CannotConfirm);
    }

    /// Through `lyapunov_check`: a 2x2 LMI whose normalised margin (1e-9) lies within a
    /// recovery error of 1e-3 per entry (by hand: ‖[1, 1; 1, 1]·1e-3‖₂ = 2e-3, so the
    /// tolerance is 2e-3 + 2u > cap) cannot be confirmed, and the controller is then
    /// not verified.
    #[test]
    fn unconfirmable_check_makes_the_controller_unverified() {
        let c = lmi_dsl::compile("t.lmi", "var x: scalar; lmi c: [x, 0; 0, 1] > 0;", &[]);
        let p = c.problem.expect("compiles");
        let con = &p.constraints[0];
        let m = Matrix::diag(&[1e-9, 1.0]);
        let err = Matrix::new(2, 2, vec![1e-3; 4]).unwrap();
        let id = Matrix::eye(2);
        let (lmi, terms) = at_point(con, &[1e-9]);
        let check = lyapunov_check(&Inputs {
            c: con,
            m: &m,
            err: &err,
            sr: &id,
            sc: &id,
            lmi: &lmi,
            terms: &terms,
        });
        assert_eq!(check.verdict, Verdict::CannotConfirm, "{check:?}");
        assert!(
            (check.bound - 2.0 * (1e-3 + UNIT_ROUNDOFF)).abs() < 1e-15,
            "{check:?}"
        );
        assert!(!check.holds);
        let report = ControllerReport {
            synths: Vec::new(),
            checks: vec![check.clone()],
            not_expressible: Vec::new(),
            analysis: None,
        };
        assert!(!report.verified());
        // A verified analysis of another constraint does not cover it; one of the
        // same constraint does; a failing check is never covered.
        let analysis = |names: &[&str], verified| Analysis {
            verified,
            status: Status::Solved,
            constraints: names.iter().map(|n| n.to_string()).collect(),
            missing: Vec::new(),
            attempts: 1,
            margin: 1e-8,
        };
        let with = |a: Analysis, c: Check| ControllerReport {
            synths: Vec::new(),
            checks: vec![c],
            not_expressible: Vec::new(),
            analysis: Some(a),
        };
        assert!(!with(analysis(&["other"], true), check.clone()).verified());
        assert!(!with(analysis(&[&check.constraint], false), check.clone()).verified());
        assert!(with(analysis(&[&check.constraint], true), check.clone()).verified());
        let mut failing = check.clone();
        failing.verdict = Verdict::Fails;
        assert!(!with(analysis(&[&failing.constraint], true), failing).verified());
    }
}
