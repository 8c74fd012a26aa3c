//! Stage "recover and check": after a verified solve, recover the controller of every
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
//! Input: the spec text and params (it is re-elaborated), the IR and the solution.
//! Output: [`ControllerReport`] (text and JSON in `report_*`).

use std::collections::HashMap;

use lmi_control::synthesis::{self, OutfbVariables, Plant};
use lmi_control::systems::{self, Matrix, Region};
use lmi_dsl::affine::Mat;
use lmi_dsl::ir::{self, Construct, LmiProblem, Relation, SynthKind, VarKind};
use lmi_dsl::synth::Frame;
use lmi_dsl::{Model, ParamSource, SynthValues};

/// The largest relative tolerance a check in original coordinates may use: a check
/// that would need more "cannot be confirmed".
pub const CAP: f64 = 1e-6;

/// The analysis's strict margin relative to the design's (see `analyse`).
pub const ANALYSIS_MARGIN_FACTOR: f64 = 1e-2;

/// How many margins the analysis tries (`μ·f`, `μ·f²`, … with f =
/// [`ANALYSIS_MARGIN_FACTOR`]) before it reports no verified point.
pub const ANALYSIS_TRIES: usize = 3;

/// Unit roundoff of f64.
const UNIT_ROUNDOFF: f64 = f64::EPSILON / 2.0;

/// The relative size of the probing perturbation of the recovered matrices (2⁻²⁰:
/// small enough for the change to be linear, large enough to stand above rounding).
const PROBE: f64 = 1.0 / 1_048_576.0;

/// One recovered controller.
#[derive(Clone, Debug)]
pub enum Recovered {
    OutputFeedback {
        controller: synthesis::Controller,
        p_tilde: Matrix,
        p_tilde_min_eig: f64,
        cond_i_minus_pq: f64,
        cond_m: f64,
        cond_n: f64,
        residual: f64,
        closed_loop: Matrix,
    },
    StateFeedback {
        k: Matrix,
        y: Matrix,
        cond_y: f64,
        closed_loop: Matrix,
    },
    ScalarGain {
        kappa: Matrix,
        p: f64,
        closed_loop: Matrix,
    },
}

impl Recovered {
    fn closed_loop(&self) -> &Matrix {
        match self {
            Recovered::OutputFeedback { closed_loop, .. }
            | Recovered::StateFeedback { closed_loop, .. }
            | Recovered::ScalarGain { closed_loop, .. } => closed_loop,
        }
    }
}

#[derive(Clone, Debug)]
pub struct SynthResult {
    pub name: String,
    pub recovered: Result<Recovered, String>,
    /// Closed-loop eigenvalues (re, im).
    pub eigenvalues: Vec<(f64, f64)>,
    /// The estimated relative error of the recovered matrices, about u·κ (see the
    /// module docs); NaN when the recovery failed.
    pub recovery_error: f64,
}

/// The outcome of one check in original coordinates (`verdict` of the report's
/// checks, in snake case; [`Verdict::as_str`] is the text report's word).
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// Holds with a margin larger than its tolerance.
    Holds,
    /// Within the recovery accuracy (at most [`CAP`]) of the boundary: holds up to that
    /// accuracy.
    Marginal,
    /// Violated by more than its tolerance.
    Fails,
    /// Within its tolerance of the boundary, and the tolerance exceeds [`CAP`]: the
    /// recovery is too inaccurate to tell.
    CannotConfirm,
    /// The constraint has no original-coordinate form (see the module docs): only its
    /// value in the LMI variables is shown.
    LmiOnly,
    /// Not checked here; `method` says why.
    Unchecked,
}

impl Verdict {
    /// True for the verdicts that let `controller verified` be yes.
    pub fn acceptable(self) -> bool {
        !matches!(self, Verdict::Fails | Verdict::CannotConfirm)
    }

    pub fn as_str(self) -> &'static str {
        match self {
            Verdict::Holds => "holds",
            Verdict::Marginal => "marginal",
            Verdict::Fails => "FAILS",
            Verdict::CannotConfirm => "cannot be confirmed",
            Verdict::LmiOnly => "LMI only",
            Verdict::Unchecked => "unchecked",
        }
    }
}

/// One check in original coordinates.
#[derive(Clone, Debug)]
pub struct Check {
    /// The constraint it comes from.
    pub constraint: String,
    /// What was checked, e.g. `poles in disk |s - 0| < 10`, `H-infinity norm`.
    pub what: String,
    /// The computed value and the bound it is compared with (`value` must be below
    /// `bound` for norms; for margins `value` must be above `bound`; for the
    /// original-coordinate LMIs the bound is the tolerance, see the module docs).
    pub value: f64,
    pub bound: f64,
    /// `verdict` is [`Verdict::Holds`] or [`Verdict::Marginal`].
    pub holds: bool,
    pub verdict: Verdict,
    /// How it was computed.
    pub method: String,
}

impl Check {
    fn new(
        constraint: &str,
        what: impl Into<String>,
        value: f64,
        bound: f64,
        verdict: Verdict,
        method: impl Into<String>,
    ) -> Check {
        Check {
            constraint: constraint.to_string(),
            what: what.into(),
            value,
            bound,
            holds: matches!(verdict, Verdict::Holds | Verdict::Marginal),
            verdict,
            method: method.into(),
        }
    }

    /// A comparison that holds when `ok`.
    fn pass(
        constraint: &str,
        what: impl Into<String>,
        value: f64,
        bound: f64,
        ok: bool,
        method: impl Into<String>,
    ) -> Check {
        let v = if ok { Verdict::Holds } else { Verdict::Fails };
        Check::new(constraint, what, value, bound, v, method)
    }

    fn unchecked(constraint: &str, what: impl Into<String>, why: impl Into<String>) -> Check {
        Check::new(
            constraint,
            what,
            f64::NAN,
            f64::NAN,
            Verdict::Unchecked,
            why,
        )
    }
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
#[derive(Clone, Debug)]
pub struct Analysis {
    /// The analysis problem's point verified: every analysed constraint holds for the
    /// recovered controller with the Lyapunov matrix found.
    pub verified: bool,
    /// The analysis run's status.
    pub status: lmi_solver::report::Status,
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

/// The verdict on an LMI check: `value` (normalised smallest eigenvalue, which must be
/// positive) against its tolerance `tol`.
pub fn lmi_verdict(value: f64, tol: f64) -> Verdict {
    if value.is_nan() || tol.is_nan() {
        return Verdict::CannotConfirm;
    }
    if value > tol {
        Verdict::Holds
    } else if value < -tol {
        Verdict::Fails
    } else if tol > CAP {
        Verdict::CannotConfirm
    } else {
        Verdict::Marginal
    }
}

/// The verdict on an equality: its largest relative residual in original coordinates
/// against `solved` (the residual of the solved equality at the point, which the
/// verification of the LMIs judges) plus `recovery` (the effect of the recovery
/// error), all relative to the terms. Only `recovery` is capped: above [`CAP`] a
/// residual within the tolerance cannot be confirmed.
pub fn equality_verdict(residual: f64, solved: f64, recovery: f64) -> Verdict {
    if residual.is_nan() || solved.is_nan() || recovery.is_nan() {
        Verdict::CannotConfirm
    } else if residual > solved + recovery {
        Verdict::Fails
    } else if recovery > CAP {
        Verdict::CannotConfirm
    } else {
        Verdict::Holds
    }
}

/// The largest relative residual of an equality, max over entries of |r_ij| / t_ij with
/// t_ij = |c₀| + Σ|cₖxₖ| the size of the entry's terms at the point (an entry whose
/// terms are all zero counts only if its residual is nonzero, then as infinite).
pub fn relative_residual(residual: &[f64], terms: &[f64]) -> f64 {
    residual
        .iter()
        .zip(terms)
        .map(|(&r, &t)| {
            if r == 0.0 {
                0.0
            } else if t > 0.0 {
                r.abs() / t
            } else {
                f64::INFINITY
            }
        })
        .fold(0.0, f64::max)
}

/// The conversions between the language's matrices (`ir::DenseMatrix`,
/// `affine::Mat`) and lmi-control's [`Matrix`], which knows no IR: all row-major, the
/// data is copied as it is.
fn to_matrix(m: &ir::DenseMatrix) -> Matrix {
    Matrix {
        rows: m.rows,
        cols: m.cols,
        data: m.data.clone(),
    }
}

fn from_mat(m: &Mat) -> Matrix {
    Matrix {
        rows: m.rows,
        cols: m.cols,
        data: m.data.clone(),
    }
}

fn to_mat(m: &Matrix) -> Mat {
    Mat {
        rows: m.rows,
        cols: m.cols,
        data: m.data.clone(),
    }
}

fn abs(m: &Matrix) -> Matrix {
    Matrix {
        rows: m.rows,
        cols: m.cols,
        data: m.data.iter().map(|v| v.abs()).collect(),
    }
}

/// The value of a declared variable at `x`, as a dense matrix.
fn var_value(p: &LmiProblem, decl: usize, x: &[f64]) -> Matrix {
    let d = &p.decls[decl];
    let mut data = vec![0.0; d.rows * d.cols];
    for i in 0..d.rows {
        for j in 0..d.cols {
            if let Some(id) = d.id_of(i, j) {
                data[i * d.cols + j] = x[id];
            }
        }
    }
    if d.kind == VarKind::Scalar {
        return Matrix {
            rows: 1,
            cols: 1,
            data: vec![x[d.first]],
        };
    }
    Matrix {
        rows: d.rows,
        cols: d.cols,
        data,
    }
}

/// What the checks need of one recovered synth besides the report entry.
struct Aux {
    /// The recovered matrices by role (see [`SynthValues`]).
    values: Vec<(String, Mat)>,
    /// Roles that are copies of solver variables (no recovery error): `Dc`, `Y`, `p`.
    exact: &'static [&'static str],
    /// The estimated relative error of the recovered matrices (module docs).
    error: f64,
    /// Π₁ = [Q, I; Nᵀ, 0] (outfb only).
    pi1: Option<Matrix>,
}

fn recover(p: &LmiProblem, s: &ir::SynthDecl, x: &[f64]) -> Result<(Recovered, Aux), String> {
    let v = |k: usize| -> Result<Matrix, String> {
        s.vars
            .get(k)
            .map(|&d| var_value(p, d, x))
            .ok_or_else(|| format!("internal error: synth `{}` lacks variable {k}", s.name))
    };
    let plant = |role: &str| -> Result<Matrix, String> {
        s.plant.get(role).map(to_matrix).ok_or_else(|| {
            format!(
                "internal error: synth `{}` lacks plant matrix {role}",
                s.name
            )
        })
    };
    let e = |r: Result<Matrix, systems::NumError>| r.map_err(|e| e.to_string());
    match s.kind {
        SynthKind::OutputFeedback => {
            let pl = Plant {
                a: plant("A")?,
                b: plant("B")?,
                c: plant("C")?,
            };
            let vars = OutfbVariables {
                p: v(0)?,
                q: v(1)?,
                ah: v(2)?,
                bh: v(3)?,
                ch: v(4)?,
                dh: v(5)?,
            };
            let of = synthesis::recover_output_feedback(&pl, &vars).map_err(|e| e.to_string())?;
            let cl = e(synthesis::closed_loop_a(&pl, &of.controller))?;
            let k = &of.controller;
            let values = vec![
                ("Ac".into(), to_mat(&k.ac)),
                ("Bc".into(), to_mat(&k.bc)),
                ("Cc".into(), to_mat(&k.cc)),
                ("Dc".into(), to_mat(&k.dc)),
                ("Pt".into(), to_mat(&of.p_tilde)),
            ];
            let n = pl.a.rows;
            let q = e(vars.q.symmetric_part())?;
            let pi1 = e(Matrix::from_blocks(&[
                &[&q, &Matrix::identity(n)],
                &[&of.n.transpose(), &Matrix::zeros(n, n)],
            ]))?;
            // The forward error of the two inversions by the balanced factors, u·κ, or
            // the measured backward error of the recovery when that is larger.
            let error = (UNIT_ROUNDOFF * of.report.cond_i_minus_pq.max(1.0))
                .max(of.residual)
                .max(of.r_asymmetry);
            Ok((
                Recovered::OutputFeedback {
                    controller: of.controller.clone(),
                    p_tilde: of.p_tilde.clone(),
                    p_tilde_min_eig: of.p_tilde_min_eig,
                    cond_i_minus_pq: of.report.cond_i_minus_pq,
                    cond_m: of.report.cond_m,
                    cond_n: of.report.cond_n,
                    residual: of.residual,
                    closed_loop: cl,
                },
                Aux {
                    values,
                    exact: &["Dc"],
                    error,
                    pi1: Some(pi1),
                },
            ))
        }
        SynthKind::StateFeedback => {
            let (a, b) = (plant("A")?, plant("B")?);
            let y = v(0)?;
            let w = v(1)?;
            let sf = synthesis::recover_state_feedback(&y, &w).map_err(|e| e.to_string())?;
            let cl = e(a.add(&e(b.matmul(&sf.k))?))?;
            // The backward error of K = W Y⁻¹: ‖K Y − W‖ / ‖W‖.
            let ky = e(sf.k.matmul(&e(y.symmetric_part())?))?;
            let wmax = w.max_abs();
            let back = e(ky.sub(&w))?.max_abs();
            let back = if wmax > 0.0 { back / wmax } else { back };
            let error = (UNIT_ROUNDOFF * sf.cond_y.max(1.0)).max(back);
            let values = vec![("K".into(), to_mat(&sf.k)), ("Y".into(), to_mat(&y))];
            Ok((
                Recovered::StateFeedback {
                    k: sf.k,
                    y,
                    cond_y: sf.cond_y,
                    closed_loop: cl,
                },
                Aux {
                    values,
                    exact: &["Y"],
                    error,
                    pi1: None,
                },
            ))
        }
        SynthKind::ScalarGain => {
            let (a0, b0) = (plant("A0")?, plant("B0")?);
            let pv = v(0)?.data[0];
            let w = v(1)?;
            let mut kappa = w.clone();
            for (kv, wv) in kappa.data.iter_mut().zip(&w.data) {
                *kv = synthesis::recover_scalar_gain(pv, *wv).map_err(|e| e.to_string())?;
            }
            let cl = e(a0.add(&e(b0.matmul(&kappa))?))?;
            let values = vec![("K".into(), to_mat(&kappa)), ("p".into(), Mat::scalar(pv))];
            Ok((
                Recovered::ScalarGain {
                    kappa,
                    p: pv,
                    closed_loop: cl,
                },
                Aux {
                    values,
                    exact: &["p"],
                    error: UNIT_ROUNDOFF,
                    pi1: None,
                },
            ))
        }
    }
}
fn arg(args: &[Option<Mat>], k: usize) -> Option<Matrix> {
    args.get(k).and_then(|a| a.as_ref()).map(from_mat)
}

fn scalar(args: &[Option<Mat>], k: usize) -> Option<f64> {
    args.get(k)
        .and_then(|a| a.as_ref())
        .filter(|m| m.rows == 1 && m.cols == 1)
        .map(|m| m.data[0])
}

const NO_ARGS: &str = "unchecked: an argument has no meaning on the closed-loop system (it uses a transformed variable directly, or a non-scalar where a number is expected)";

/// The closed-loop check that a construct call stands for ([`Frame::System`]); an
/// `unchecked` line for a construct that has none. `grams` are the `h2_gram` calls an
/// `h2_lyap` may pair with (only one may match its dimensions).
fn construct_checks(
    call: &lmi_dsl::elaborate::ConstructCall,
    grams: &[&lmi_dsl::elaborate::ConstructCall],
    paired: &mut Vec<String>,
) -> Vec<Check> {
    use lmi_dsl::numfmt::fmt_report;
    let name = call.constraint.as_str();
    let region = |pa: Option<Matrix>, region: Option<Region>, what: String| -> Check {
        let (Some(pa), Some(region)) = (pa, region) else {
            return Check::unchecked(name, what, NO_ARGS);
        };
        match systems::eigenvalues(&pa) {
            Ok(eigs) => {
                let m = region.min_margin(&eigs);
                Check::pass(
                    name,
                    what,
                    m,
                    0.0,
                    m > 0.0,
                    "closed-loop eigenvalues (faer), smallest signed distance inside the region",
                )
            }
            Err(e) => failed(name, &what, &e.to_string()),
        }
    };
    let s2 = |k| scalar(&call.args, k);
    let a1 = || arg(&call.args, 1);
    let show = |v: Option<f64>| v.map_or("?".to_string(), fmt_report);
    let check = match call.kind {
        Construct::Disk => region(
            a1(),
            s2(2).zip(s2(3)).map(|(c, r)| Region::Disk {
                center: c,
                radius: r,
            }),
            format!("poles in the disk |s - {}| < {}", show(s2(2)), show(s2(3))),
        ),
        Construct::HalfPlane => region(
            a1(),
            s2(2).map(|a| Region::HalfPlane { alpha: a }),
            format!("poles in Re(s) < -{}", show(s2(2))),
        ),
        Construct::Sector => region(
            a1(),
            s2(2).map(|t| Region::Sector { theta: t }),
            format!("poles in the sector of half-angle {} rad", show(s2(2))),
        ),
        Construct::Strip => region(
            a1(),
            s2(2)
                .zip(s2(3))
                .map(|(a, b)| Region::Strip { left: a, right: b }),
            format!("poles in {} < Re(s) < {}", show(s2(2)), show(s2(3))),
        ),
        Construct::Hinf | Construct::Hinf2 => {
            let what = "closed-loop H-infinity norm";
            let (Some(a), Some(b), Some(c), Some(d), Some(g)) = (
                arg(&call.args, 0),
                arg(&call.args, 1),
                arg(&call.args, 2),
                arg(&call.args, 3),
                scalar(&call.args, 4),
            ) else {
                return vec![Check::unchecked(name, what, NO_ARGS)];
            };
            let bound = if call.kind == Construct::Hinf2 {
                g.max(0.0).sqrt()
            } else {
                g
            };
            let d =
                if d.rows == 1 && d.cols == 1 && (c.rows != 1 || b.cols != 1) && d.data[0] == 0.0 {
                    Matrix::zeros(c.rows, b.cols)
                } else {
                    d
                };
            match systems::hinf_norm(&a, &b, &c, &d) {
                Ok(h) => Check::pass(
                    name,
                    what,
                    h.upper_bound,
                    bound,
                    h.upper_bound < bound,
                    format!(
                        "{} (norm {} at {} rad/s; certified upper bound shown)",
                        h.method,
                        fmt_report(h.value),
                        fmt_report(h.peak_frequency)
                    ),
                ),
                Err(e) => failed(name, what, &e.to_string()),
            }
        }
        Construct::H2Lyap => {
            let what = "closed-loop H2 norm";
            let (Some(a), Some(c)) = (arg(&call.args, 0), arg(&call.args, 1)) else {
                return vec![Check::unchecked(name, what, NO_ARGS)];
            };
            // The gram that bounds this output: the one whose B has A's rows.
            let fits: Vec<_> = grams
                .iter()
                .filter(|g| arg(&g.args, 1).is_some_and(|b| b.rows == a.rows))
                .collect();
            let g = match fits.as_slice() {
                [g] => *g,
                [] => {
                    return vec![Check::unchecked(
                        name,
                        what,
                        "unchecked: no `h2_gram` constraint of matching size to pair with",
                    )];
                }
                _ => {
                    let names: Vec<&str> = fits.iter().map(|g| g.constraint.as_str()).collect();
                    return vec![Check::unchecked(
                        name,
                        what,
                        format!(
                            "unchecked: {} `h2_gram` constraints could pair with it ({}); which one bounds this output is ambiguous",
                            fits.len(),
                            names.join(", ")
                        ),
                    )];
                }
            };
            paired.push(g.constraint.clone());
            let both = format!("{}+{}", name, g.constraint);
            let (Some(b), Some(z)) = (arg(&g.args, 1), arg(&g.args, 2)) else {
                return vec![Check::unchecked(&both, what, NO_ARGS)];
            };
            let trz: f64 = (0..z.rows.min(z.cols)).map(|i| z.get(i, i)).sum();
            match systems::h2_norm(&a, &b, &c) {
                Ok(h2) => Check::pass(
                    &both,
                    what,
                    h2,
                    trz.max(0.0).sqrt(),
                    h2 < trz.max(0.0).sqrt(),
                    "controllability Gramian from a Lyapunov equation, ||G||_2 = sqrt(tr(C W C'))",
                ),
                Err(e) => failed(&both, what, &e.to_string()),
            }
        }
        // Paired with an `h2_lyap` (or reported unpaired) by the caller.
        Construct::H2Gram => return vec![],
        Construct::Kyp => Check::unchecked(
            name,
            "closed-loop positive realness",
            "unchecked: no frequency-domain test of positive realness is implemented; the KYP inequality itself is checked with the recovered Lyapunov matrix",
        ),
    };
    vec![check]
}

fn failed(name: &str, what: &str, why: &str) -> Check {
    Check::new(
        name,
        what,
        f64::NAN,
        f64::NAN,
        Verdict::Fails,
        format!("could not be computed: {why}"),
    )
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
fn generic_like(role: &str, m: &Mat, rng: &mut Lcg) -> Mat {
    let mut r = rng.matrix(m.rows, m.cols);
    if matches!(role, "Pt" | "Y") && m.rows == m.cols {
        r = r.add(&r.transpose()).unwrap_or(r);
    }
    if role == "p" {
        r.data.iter_mut().for_each(|v| *v = 1.5 + 0.5 * *v);
    }
    to_mat(&r)
}

/// One block of the congruence pattern S: an identity row or the T of synth `k`.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Blk {
    Id,
    T(usize, usize),
}

fn build_s(pattern: &[Blk], ts: &[Option<Matrix>]) -> Option<Matrix> {
    let n: usize = pattern
        .iter()
        .map(|b| match b {
            Blk::Id => 1,
            Blk::T(_, s) => *s,
        })
        .sum();
    let mut s = Matrix::zeros(n, n);
    let mut at = 0;
    for b in pattern {
        match *b {
            Blk::Id => {
                s.set(at, at, 1.0);
                at += 1;
            }
            Blk::T(k, size) => {
                let t = ts.get(k)?.as_ref()?;
                if t.rows != size || t.cols != size {
                    return None;
                }
                for i in 0..size {
                    for j in 0..size {
                        s.set(at + i, at + j, t.get(i, j));
                    }
                }
                at += size;
            }
        }
    }
    Some(s)
}

/// The factor (1 or 2) by which each row and column of a constraint scales when T_k
/// goes from I to 2I: the candidates consistent with `m2 = diag(a) m1 diag(b)`
/// (`symmetric`: a = b). A connected set of entries that all double leaves open which
/// side carries the T; both choices are returned (at most `limit` in all).
fn scale_factors(
    m1: &Matrix,
    m2: &Matrix,
    symmetric: bool,
    limit: usize,
) -> Vec<(Vec<f64>, Vec<f64>)> {
    let (r, c) = (m1.rows, m1.cols);
    if m2.rows != r || m2.cols != c || (symmetric && r != c) {
        return Vec::new();
    }
    let scale = m1.max_abs().max(m2.max_abs());
    let tiny = 1e-9 * scale;
    // Variables: rows 0..r, columns r..r+c (or the rows again when symmetric).
    let nv = if symmetric { r } else { r + c };
    let col = |j: usize| if symmetric { j } else { r + j };
    let mut edges: Vec<Vec<(usize, f64)>> = vec![Vec::new(); nv];
    for i in 0..r {
        for j in 0..c {
            let (x1, x2) = (m1.get(i, j), m2.get(i, j));
            if x1.abs() <= tiny {
                if x2.abs() > tiny {
                    return Vec::new();
                }
                continue;
            }
            let q = x2 / x1;
            let Some(q) = [1.0, 2.0, 4.0]
                .into_iter()
                .find(|w| (q - w).abs() <= 1e-9 * w)
            else {
                return Vec::new();
            };
            edges[i].push((col(j), q));
            edges[col(j)].push((i, q));
        }
    }
    // Connected components, each with its consistent root choices.
    let mut comp = vec![usize::MAX; nv];
    let mut choices: Vec<Vec<Vec<(usize, f64)>>> = Vec::new();
    for root in 0..nv {
        if comp[root] != usize::MAX {
            continue;
        }
        let id = choices.len();
        let mut members = vec![root];
        comp[root] = id;
        let mut k = 0;
        while k < members.len() {
            for &(w, _) in &edges[members[k]] {
                if comp[w] == usize::MAX {
                    comp[w] = id;
                    members.push(w);
                }
            }
            k += 1;
        }
        let mut ok = Vec::new();
        for start in [1.0, 2.0] {
            let mut val: HashMap<usize, f64> = HashMap::new();
            val.insert(root, start);
            let mut stack = vec![root];
            let mut good = true;
            while let Some(u) = stack.pop() {
                for &(w, q) in &edges[u] {
                    let want = q / val[&u];
                    match val.get(&w) {
                        Some(&have) if have != want => good = false,
                        Some(_) => {}
                        None if want == 1.0 || want == 2.0 => {
                            val.insert(w, want);
                            stack.push(w);
                        }
                        None => good = false,
                    }
                }
            }
            if good {
                ok.push(val.into_iter().collect());
            }
            // An isolated row or column scales like nothing: 1.
            if edges[root].is_empty() {
                break;
            }
        }
        if ok.is_empty() {
            return Vec::new();
        }
        choices.push(ok);
    }
    let mut out: Vec<Vec<f64>> = vec![vec![1.0; nv]];
    for options in &choices {
        let mut next = Vec::new();
        for base in &out {
            for o in options {
                let mut v = base.clone();
                for &(w, x) in o {
                    v[w] = x;
                }
                next.push(v);
            }
        }
        next.truncate(limit);
        out = next;
    }
    out.into_iter()
        .map(|v| {
            let a = v[..r].to_vec();
            let b = if symmetric {
                a.clone()
            } else {
                v[r..].to_vec()
            };
            (a, b)
        })
        .collect()
}

/// Which synth's T each row (or column) belongs to.
type Owners = Vec<Option<usize>>;

/// Rows (or columns) that scale by 2 under T_k: they must come in whole blocks of the
/// size of T_k, and no row may belong to two synths' T.
fn claim(owner: &mut [Option<usize>], factors: &[f64], k: usize, size: usize) -> bool {
    for (o, &f) in owner.iter_mut().zip(factors) {
        if f == 2.0 {
            if o.is_some() {
                return false;
            }
            *o = Some(k);
        }
    }
    let mut i = 0;
    while i < owner.len() {
        if owner[i] == Some(k) {
            if i + size > owner.len() || (i..i + size).any(|r| owner[r] != Some(k)) {
                return false;
            }
            i += size;
        } else {
            i += 1;
        }
    }
    true
}

fn blocks(owner: &[Option<usize>], sizes: &[(usize, usize)]) -> Vec<Blk> {
    let mut pattern = Vec::new();
    let mut i = 0;
    while i < owner.len() {
        match owner[i] {
            Some(k) => {
                let size = sizes.iter().find(|p| p.0 == k).map_or(1, |p| p.1);
                pattern.push(Blk::T(k, size));
                i += size.max(1);
            }
            None => {
                pattern.push(Blk::Id);
                i += 1;
            }
        }
    }
    pattern
}

/// The row and column patterns (S_r, S_c) of the congruence that carries a constraint
/// (module docs): `m1` is its matrix at T = I, `probes` its matrix at T_k = 2I (the
/// other T's = I) with the size of T_k, `mt` its matrix at the generic T's `ts`.
/// `None` when no pattern makes M(T) = S_rᵀ M(I) S_c hold at the generic point.
fn congruence(
    m1: &Matrix,
    probes: &[(usize, usize, Matrix)],
    mt: &Matrix,
    ts: &[Option<Matrix>],
    symmetric: bool,
) -> Option<(Vec<Blk>, Vec<Blk>)> {
    const LIMIT: usize = 64;
    let sizes: Vec<(usize, usize)> = probes.iter().map(|p| (p.0, p.1)).collect();
    // Every combination of the candidates of each synth (at most LIMIT).
    let mut combos: Vec<(Owners, Owners)> = vec![(vec![None; m1.rows], vec![None; m1.cols])];
    for (k, size, m2) in probes {
        let cands = scale_factors(m1, m2, symmetric, LIMIT);
        let mut next = Vec::new();
        for (ro, co) in &combos {
            for (a, b) in &cands {
                let (mut ro, mut co) = (ro.clone(), co.clone());
                if claim(&mut ro, a, *k, *size) && claim(&mut co, b, *k, *size) {
                    next.push((ro, co));
                }
            }
        }
        next.truncate(LIMIT);
        combos = next;
    }
    for (ro, co) in combos {
        let (pr, pc) = (blocks(&ro, &sizes), blocks(&co, &sizes));
        let (Some(sr), Some(sc)) = (build_s(&pr, ts), build_s(&pc, ts)) else {
            continue;
        };
        let (Some(expect), Some(size)) = (
            congruent2(&sr, m1, &sc),
            congruent2(&abs(&sr), &abs(m1), &abs(&sc)),
        ) else {
            continue;
        };
        let Ok(off) = mt.sub(&expect) else { continue };
        if off.max_abs() <= 1e-8 * size.max_abs().max(f64::MIN_POSITIVE) {
            return Some((pr, pc));
        }
    }
    None
}

/// S_rᵀ M S_c.
fn congruent2(sr: &Matrix, m: &Matrix, sc: &Matrix) -> Option<Matrix> {
    sr.transpose().matmul(m).ok()?.matmul(sc).ok()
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
fn normalised_margin(relation: Relation, m: &Matrix) -> Result<f64, String> {
    let sign = if relation == Relation::Psd { 1.0 } else { -1.0 };
    let scale = m.max_abs().max(f64::MIN_POSITIVE);
    systems::min_eig_sym(&m.scale(sign))
        .map(|e| e / scale)
        .map_err(|e| e.to_string())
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
                congruent2(&abs(i.sr), &abs(i.err), &abs(i.sc)),
                congruent2(&abs(i.sr), &abs(i.m), &abs(i.sc)),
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
                            lmi_dsl::numfmt::fmt_report(recovery),
                            lmi_dsl::numfmt::fmt_report(CAP)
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
                Err(e) => failed(&c.name, what, &e),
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

fn readings(r: lmi_dsl::Reinterpreted) -> Readings {
    r.constraints
        .into_iter()
        .map(|(n, m)| (n, m.as_ref().map(from_mat)))
        .collect()
}
/// The analysis of the recovered controller ([`Analysis`]); `None` when the spec has
/// no reading in the analysis frame or the solver fails outright.
fn analyse(
    model: &Model,
    params: &[ParamSource],
    x: &[f64],
    synths: &[SynthValues],
    settings: &lmi_solver::SolverSettings,
) -> Option<Analysis> {
    let (problem, missing) = model.analysis_problem(params, x, synths)?;
    if problem.constraints.is_empty() {
        return None;
    }
    // The design's active strict constraints hold with exactly its margin μ at an
    // optimum; the analysis proves strictness with μ/100, which any point at margin μ
    // satisfies with room to spare (a positive margin proves `≻ 0` all the same).
    // A design whose margins were taken in its own units (`lmi_solver::run`) can sit
    // far closer to the boundary than μ·D in coefficient units: when the analysis
    // finds no verified point, it is repeated with the margin divided by
    // ANALYSIS_MARGIN_FACTOR again, down to ANALYSIS_TRIES tries.
    let mut settings = settings.clone();
    settings.centre = 0.0;
    let mut attempts = 0;
    let mut last = None;
    for _ in 0..ANALYSIS_TRIES {
        settings.margin *= ANALYSIS_MARGIN_FACTOR;
        let Ok(outcome) = lmi_solver::run(&problem, &settings) else {
            break;
        };
        attempts += outcome.strategy.attempts.len();
        let verified = outcome.verified();
        last = Some((verified, lmi_solver::report::Status::of(&outcome)));
        if verified || outcome.infeasible_proved() {
            break;
        }
    }
    let (verified, status) = last?;
    Some(Analysis {
        verified,
        status,
        constraints: problem.constraints.iter().map(|c| c.name.clone()).collect(),
        missing,
        attempts,
        margin: settings.margin,
    })
}

/// Recover every synth's controller at `x` and check everything in original coordinates.
pub fn recover_and_check(
    model: &Model,
    params: &[ParamSource],
    p: &LmiProblem,
    x: &[f64],
    settings: &lmi_solver::SolverSettings,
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
    let synth_values = |vals: &dyn Fn(usize, &str, &Mat) -> Mat,
                        t: &dyn Fn(usize) -> Option<Mat>| {
        p.synths
            .iter()
            .zip(&aux)
            .enumerate()
            .map(|(k, (s, a))| {
                let mut values: Vec<(String, Mat)> = a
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
    let read = |values: &[SynthValues], frame| model.reinterpret(params, x, values, frame);
    let real = synth_values(&|_, _, m| m.clone(), &|_| None);
    report.analysis = analyse(model, params, x, &real, settings);

    // Closed-loop checks of the constructs.
    let sys = read(&real, Frame::System);
    let grams: Vec<&lmi_dsl::elaborate::ConstructCall> = sys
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
    let generic: Vec<Vec<(String, Mat)>> = aux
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
                Matrix::identity(n).add(&r).unwrap_or(r)
            })
        })
        .collect();
    let with_t = |t: &dyn Fn(usize) -> Option<Mat>| {
        synth_values(&|k, role, _| generic_at(&generic, k, role), t)
    };
    let eye_t =
        |k: usize, factor: f64| t_size[k].map(|n| to_mat(&Matrix::identity(n).scale(factor)));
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
        &with_t(&|k| t_random[k].as_ref().map(to_mat)),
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

fn generic_at(generic: &[Vec<(String, Mat)>], k: usize, role: &str) -> Mat {
    generic[k]
        .iter()
        .find(|(r, _)| r == role)
        .map(|(_, m)| m.clone())
        .unwrap_or_else(|| Mat::scalar(1.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The driver's conversions between the IR's matrices and lmi-control's `Matrix`
    /// keep the row-major layout both ways: [1, 2, 3; 4, 5, 6], entries by hand.
    #[test]
    fn matrix_conversions_keep_the_row_major_layout() {
        let d = ir::DenseMatrix {
            rows: 2,
            cols: 3,
            data: vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0],
        };
        let x = to_matrix(&d);
        assert_eq!((x.rows, x.cols), (2, 3));
        assert_eq!(x.get(0, 1), 2.0);
        assert_eq!(x.get(0, 2), 3.0);
        assert_eq!(x.get(1, 0), 4.0);
        assert_eq!(x.get(1, 2), 6.0);
        assert_eq!(x.data, [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        // Back to the language's matrix type, and from it again.
        let back = to_mat(&x);
        assert_eq!((back.rows, back.cols), (2, 3));
        assert_eq!(back.get(0, 2), 3.0);
        assert_eq!(back.get(1, 0), 4.0);
        assert_eq!(back.data, [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        let again = from_mat(&back);
        assert_eq!((again.rows, again.cols), (2, 3));
        assert_eq!(again.get(1, 1), 5.0);
        assert_eq!(again, x);
    }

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
        let id = Matrix::identity(2);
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
            status: lmi_solver::report::Status::Solved,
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

    /// The congruence test on hand-made readings of a 2x2 T-block: `K.X` (M(T) = TᵀPT)
    /// is carried; `K.X - 8I` (M(T) = TᵀPT - 8I) is not.
    #[test]
    fn congruence_test_separates_homogeneous_forms() {
        let p = Matrix::from_rows(&[[2.0, 0.5], [0.5, 1.0]]).unwrap();
        let t = Matrix::from_rows(&[[1.2, -0.3], [0.4, 0.9]]).unwrap();
        let two = Matrix::identity(2).scale(2.0);
        let tpt = |t: &Matrix| t.transpose().matmul(&p).unwrap().matmul(t).unwrap();
        let ts = vec![Some(t.clone())];
        let probes = vec![(0, 2, tpt(&two))];
        let found = congruence(&p, &probes, &tpt(&t), &ts, true);
        assert_eq!(found, Some((vec![Blk::T(0, 2)], vec![Blk::T(0, 2)])));
        let eight = Matrix::identity(2).scale(8.0);
        let m1 = p.sub(&eight).unwrap();
        let probes = vec![(0, 2, tpt(&two).sub(&eight).unwrap())];
        let mt = tpt(&t).sub(&eight).unwrap();
        assert_eq!(congruence(&m1, &probes, &mt, &ts, true), None);
    }
}
