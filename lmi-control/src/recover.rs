//! recover: the controller of one `synth` declaration from the solved variables
//! (Eq. (36)-(37) for `outfb`, K = W Y⁻¹ for `statefb`, κ = w/p for `pgain`; the
//! numerics are [`crate::synthesis`]'s), with its closed loop, the recovered matrices
//! by role for the re-readings of the spec, and the estimated relative error of the
//! recovery (u·κ, or the measured backward error when larger). Errors are
//! [`RecoveryError`]s.

use std::fmt;

use lmi_ir::ir::{self, LmiProblem, SynthKind, VarKind};

use crate::matrix::{Matrix, NumError};
use crate::synthesis::{self, OutfbVariables, Plant};

/// Unit roundoff of f64.
pub(crate) const UNIT_ROUNDOFF: f64 = f64::EPSILON / 2.0;

/// Why a synth's controller could not be recovered.
#[derive(Clone, Debug, PartialEq)]
pub enum RecoveryError {
    /// The IR's synth declaration lacks one of its variables (an IR defect).
    MissingVariable { synth: String, index: usize },
    /// The IR's synth declaration lacks a plant matrix (an IR defect).
    MissingPlant { synth: String, role: &'static str },
    /// The recovery's numerics failed (a singular I − PQ, a Y that is not positive
    /// definite, a shape mismatch, ...).
    Numerical(NumError),
}

impl fmt::Display for RecoveryError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RecoveryError::MissingVariable { synth, index } => {
                write!(f, "internal error: synth `{synth}` lacks variable {index}")
            }
            RecoveryError::MissingPlant { synth, role } => {
                write!(
                    f,
                    "internal error: synth `{synth}` lacks plant matrix {role}"
                )
            }
            RecoveryError::Numerical(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for RecoveryError {}

impl From<NumError> for RecoveryError {
    fn from(e: NumError) -> RecoveryError {
        RecoveryError::Numerical(e)
    }
}

impl From<lmi_ir::matrix::ShapeError> for RecoveryError {
    fn from(e: lmi_ir::matrix::ShapeError) -> RecoveryError {
        RecoveryError::Numerical(e.into())
    }
}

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
    /// The closed-loop state matrix.
    pub fn closed_loop(&self) -> &Matrix {
        match self {
            Recovered::OutputFeedback { closed_loop, .. }
            | Recovered::StateFeedback { closed_loop, .. }
            | Recovered::ScalarGain { closed_loop, .. } => closed_loop,
        }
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
pub(crate) struct Aux {
    /// The recovered matrices by role (see [`SynthValues`]).
    pub(crate) values: Vec<(String, Matrix)>,
    /// Roles that are copies of solver variables (no recovery error): `Dc`, `Y`, `p`.
    pub(crate) exact: &'static [&'static str],
    /// The estimated relative error of the recovered matrices (module docs).
    pub(crate) error: f64,
    /// Π₁ = [Q, I; Nᵀ, 0] (outfb only).
    pub(crate) pi1: Option<Matrix>,
}

/// The controller of synth `s` at the point `x` of problem `p`.
pub(crate) fn recover(
    p: &LmiProblem,
    s: &ir::SynthDecl,
    x: &[f64],
) -> Result<(Recovered, Aux), RecoveryError> {
    let v = |k: usize| -> Result<Matrix, RecoveryError> {
        s.vars
            .get(k)
            .map(|&d| var_value(p, d, x))
            .ok_or_else(|| RecoveryError::MissingVariable {
                synth: s.name.clone(),
                index: k,
            })
    };
    let plant = |role: &'static str| -> Result<Matrix, RecoveryError> {
        s.plant
            .get(role)
            .cloned()
            .ok_or_else(|| RecoveryError::MissingPlant {
                synth: s.name.clone(),
                role,
            })
    };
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
            let of = synthesis::recover_output_feedback(&pl, &vars)?;
            let cl = synthesis::closed_loop_a(&pl, &of.controller)?;
            let k = &of.controller;
            let values = vec![
                ("Ac".into(), k.ac.clone()),
                ("Bc".into(), k.bc.clone()),
                ("Cc".into(), k.cc.clone()),
                ("Dc".into(), k.dc.clone()),
                ("Pt".into(), of.p_tilde.clone()),
            ];
            let n = pl.a.rows;
            let q = vars.q.symmetric_part()?;
            let pi1 = Matrix::from_blocks(&[
                &[&q, &Matrix::eye(n)],
                &[&of.n.transpose(), &Matrix::zeros(n, n)],
            ])?;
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
            let sf = synthesis::recover_state_feedback(&y, &w)?;
            let cl = a.add(&b.matmul(&sf.k)?)?;
            // The backward error of K = W Y⁻¹: ‖K Y − W‖ / ‖W‖.
            let ky = sf.k.matmul(&y.symmetric_part()?)?;
            let wmax = w.max_abs();
            let back = ky.sub(&w)?.max_abs();
            let back = if wmax > 0.0 { back / wmax } else { back };
            let error = (UNIT_ROUNDOFF * sf.cond_y.max(1.0)).max(back);
            let values = vec![("K".into(), sf.k.clone()), ("Y".into(), y.clone())];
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
                *kv = synthesis::recover_scalar_gain(pv, *wv)?;
            }
            let cl = a0.add(&b0.matmul(&kappa)?)?;
            let values = vec![
                ("K".into(), kappa.clone()),
                ("p".into(), Matrix::scalar(pv)),
            ];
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
