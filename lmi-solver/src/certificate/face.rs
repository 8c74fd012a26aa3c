//! Certificates on a face of the dual cone: the reduced problem in which each `Psd`
//! block's multiplier is `W = V S Vᵀ` (`V` fixed and exact, `S` the new unknown),
//! and the exact map back to the original rows.
//!
//! Why: when every certificate of an infeasible problem is singular (the conflict
//! lives on a principal submatrix, or a variable that appears in one diagonal entry
//! forces a zero row of `W`), the inward projection of the main steps makes `W`
//! definite and no correction can then stay in the cone. On the face the same steps
//! work with a definite `S`: the solver's `W` fixes which rows are used (the diagonal
//! entries above `θ·max`) and the range inside them (the eigenvectors above
//! `θ·λ_max`; when all are kept, `V` selects coordinates and the reduced rows are exact
//! copies). `Nonneg` rows below `θ·max` are fixed at zero.
//!
//! Soundness does not depend on the choice of `V`: the reduced rows are
//! `Yₚq = Σᵢⱼ Vᵢₚ Xᵢⱼ Vⱼq`, formed exactly in dyadic arithmetic, so
//! `⟨V S Vᵀ, X⟩ = ⟨S, Y⟩` holds exactly; a PSD `S` gives a PSD `W`; and the expanded
//! multipliers are checked again on the original rows
//! ([`super::check_expanded`]).

use std::collections::BTreeMap;
use std::ops::Range;

use super::{Data, Dy, ExData, ExRow, Row, block_matrix};
use crate::conic::Cone;
use crate::svec;

/// The thresholds `θ` tried in turn.
pub(super) const THRESHOLDS: [f64; 5] = [1e-8, 1e-6, 1e-10, 1e-4, 1e-12];

/// How one reduced cone maps back onto the original rows.
enum Part {
    /// Reduced row `to` is original row `from` (`Zero` rows, kept `Nonneg` rows).
    Copy { from: usize, to: usize },
    /// A `Psd` block of side `n` at original rows `orig`: `W = V S Vᵀ`, `V` is
    /// `n x k` row-major, `S` at reduced rows `reduced`.
    Psd {
        orig: Range<usize>,
        n: usize,
        v: Vec<f64>,
        k: usize,
        reduced: Range<usize>,
    },
}

/// The reduced problem: `data` (rounded to `f64`, for the floating-point steps),
/// `exact` (the same rows exactly), and the starting multipliers `w`.
pub(super) struct Face {
    pub data: Data,
    pub exact: ExData,
    pub w: Vec<f64>,
    parts: Vec<Part>,
    n_rows: usize,
}

fn approx(d: &Dy) -> f64 {
    d.approx_scaled(0)
}

/// The `f64` row of an exact one (the margin term as `(1, m)`).
fn rounded(ex: &ExRow) -> Row {
    let m = approx(&ex.m);
    Row {
        b: approx(&ex.b),
        margin: (m != 0.0).then_some((1.0, m)),
        terms: ex.terms.iter().map(|(c, a)| (*c, approx(a))).collect(),
        scale: 1.0,
    }
}

impl Face {
    /// The face of the projected multipliers `w` at threshold `theta`; `None` when it
    /// keeps nothing or an eigensolver fails.
    pub(super) fn build(data: &Data, ex: &ExData, w: &[f64], theta: f64) -> Option<Face> {
        let mut rows: Vec<ExRow> = Vec::new();
        let mut cones = Vec::new();
        let mut start = Vec::new();
        let mut parts = Vec::new();
        let mut strict = Vec::new();
        for ((cone, range), &is_strict) in data.cones.iter().zip(&data.strict) {
            let first = rows.len();
            match *cone {
                Cone::Zero(_) => {
                    for r in range.clone() {
                        parts.push(Part::Copy {
                            from: r,
                            to: rows.len(),
                        });
                        start.push(w[r]);
                        rows.push(ex.rows[r].clone());
                    }
                    cones.push((Cone::Zero(range.len()), first..rows.len()));
                    strict.push(is_strict);
                }
                Cone::Nonneg(_) => {
                    let big = w[range.clone()].iter().fold(0.0f64, |a, &v| a.max(v));
                    for r in range.clone() {
                        if big > 0.0 && w[r] > theta * big {
                            parts.push(Part::Copy {
                                from: r,
                                to: rows.len(),
                            });
                            start.push(w[r]);
                            rows.push(ex.rows[r].clone());
                            cones.push((Cone::Nonneg(1), rows.len() - 1..rows.len()));
                            strict.push(is_strict);
                        }
                    }
                }
                Cone::Psd(n) => {
                    let Some((v, k, s0)) = basis(n, &w[range.clone()], theta)? else {
                        continue;
                    };
                    let orig = range.clone();
                    for (p, q) in svec::order(k) {
                        rows.push(reduced_row(ex, &orig, n, &v, k, p, q)?);
                    }
                    start.extend(s0);
                    cones.push((Cone::Psd(k), first..rows.len()));
                    strict.push(is_strict);
                    parts.push(Part::Psd {
                        orig,
                        n,
                        v,
                        k,
                        reduced: first..rows.len(),
                    });
                }
            }
        }
        if rows.is_empty() {
            return None;
        }
        Some(Face {
            data: Data {
                n_vars: data.n_vars,
                rows: rows.iter().map(rounded).collect(),
                cones,
                strict,
            },
            exact: ExData { rows },
            w: start,
            parts,
            n_rows: data.rows.len(),
        })
    }

    /// The exact multipliers of the original rows from the face's numerators `num`
    /// (`w'ₚₚ = Sₚₚ`, `w'ₚq = 2Sₚq`): `w = V S Vᵀ` in the same convention, zero on
    /// the rows the face fixed at zero.
    pub(super) fn expand(&self, num: &[Dy]) -> Vec<Dy> {
        let mut out = vec![Dy::zero(); self.n_rows];
        for part in &self.parts {
            match part {
                Part::Copy { from, to } => out[*from] = num[*to].clone(),
                Part::Psd {
                    orig,
                    n,
                    v,
                    k,
                    reduced,
                } => {
                    let vd: Vec<Dy> = v.iter().map(|&x| Dy::of(x).unwrap_or(Dy::zero())).collect();
                    let s = &num[reduced.clone()];
                    for (t, (i, j)) in svec::order(*n).enumerate() {
                        let mut acc = Dy::zero();
                        for (u, (p, q)) in svec::order(*k).enumerate() {
                            if s[u].is_zero() {
                                continue;
                            }
                            // w_ij = Σ_p (2 if i≠j else 1)·V_ip V_jp N_pp
                            //      + Σ_{p<q} (V_ip V_jq + V_iq V_jp)·N_pq (halved when i=j).
                            let c = if p == q {
                                let c = vd[i * k + p].mul(&vd[j * k + p]);
                                if i == j { c } else { c.scaled(1) }
                            } else {
                                let c = vd[i * k + p]
                                    .mul(&vd[j * k + q])
                                    .add(&vd[i * k + q].mul(&vd[j * k + p]));
                                if i == j { c.scaled(-1) } else { c }
                            };
                            acc = acc.add(&c.mul(&s[u]));
                        }
                        out[orig.start + t] = acc;
                    }
                }
            }
        }
        out
    }

    /// [`Face::expand`] of `f64` multipliers, rounded (for the report's figures).
    pub(super) fn expand_f64(&self, w: &[f64]) -> Vec<f64> {
        let num: Vec<Dy> = w.iter().map(|&x| Dy::of(x).unwrap_or(Dy::zero())).collect();
        self.expand(&num).iter().map(approx).collect()
    }
}

/// The basis `V` (`n x k`, row-major) of a block's face, its `k`, and the starting
/// `S` in the `w` convention; `Some(None)` when the block is dropped (`W ≈ 0`), `None`
/// when the eigensolver fails.
#[allow(clippy::type_complexity)]
fn basis(n: usize, w: &[f64], theta: f64) -> Option<Option<(Vec<f64>, usize, Vec<f64>)>> {
    let m = block_matrix(n, w);
    let dmax = (0..n).map(|i| m[i * n + i]).fold(0.0f64, f64::max);
    if dmax <= 0.0 || !dmax.is_finite() {
        return Some(None);
    }
    let idx: Vec<usize> = (0..n).filter(|&i| m[i * n + i] > theta * dmax).collect();
    let kk = idx.len();
    let sub = faer::Mat::<f64>::from_fn(kk, kk, |a, b| m[idx[a] * n + idx[b]]);
    let eig = sub.self_adjoint_eigen(faer::Side::Lower).ok()?;
    let u = eig.U();
    let s = eig.S().column_vector();
    let lmax = (0..kk).map(|a| s[a]).fold(0.0f64, f64::max);
    let keep: Vec<usize> = (0..kk).filter(|&a| s[a] > theta * lmax).collect();
    if keep.is_empty() {
        return Some(None);
    }
    if keep.len() == kk {
        // Coordinates: V selects the rows idx, S starts at W's principal submatrix.
        let mut v = vec![0.0; n * kk];
        for (p, &i) in idx.iter().enumerate() {
            v[i * kk + p] = 1.0;
        }
        let s0 = svec::order(kk)
            .map(|(p, q)| {
                let x = m[idx[p] * n + idx[q]];
                if p == q { x } else { 2.0 * x }
            })
            .collect();
        return Some(Some((v, kk, s0)));
    }
    // Each eigenvector scaled to largest entry exactly 1 and rounded to multiples of
    // 2^-30: entries equal up to rounding become equal, tiny ones zero, so a face
    // whose exact certificate has structured rows (e.g. the rank-one [1, 1; 1, 1])
    // contains it exactly. Soundness does not depend on this (module docs).
    let k = keep.len();
    let grid = 2f64.powi(30);
    let mut v = vec![0.0; n * k];
    let mut s0 = Vec::with_capacity(svec::tri_len(k));
    let mut scale = vec![1.0; k];
    for (p, &e) in keep.iter().enumerate() {
        let big = (0..kk)
            .map(|a| u[(a, e)])
            .fold(0.0f64, |m, x| if x.abs() > m.abs() { x } else { m });
        if big == 0.0 || !big.is_finite() {
            return Some(None);
        }
        scale[p] = big;
        for (a, &i) in idx.iter().enumerate() {
            v[i * k + p] = (u[(a, e)] / big * grid).round() / grid;
        }
    }
    for (p, q) in svec::order(k) {
        s0.push(if p == q {
            s[keep[p]] * scale[p] * scale[p]
        } else {
            0.0
        });
    }
    Some(Some((v, k, s0)))
}

/// Reduced row `(p, q)` of a block: `Yₚq = Σᵢ VᵢₚVᵢq Xᵢᵢ + Σᵢ<ⱼ (VᵢₚVⱼq + VⱼₚVᵢq) Xᵢⱼ`
/// applied to `b`, the margin term and every variable's coefficient, exactly.
fn reduced_row(
    ex: &ExData,
    orig: &Range<usize>,
    n: usize,
    v: &[f64],
    k: usize,
    p: usize,
    q: usize,
) -> Option<ExRow> {
    let mut b = Dy::zero();
    let mut m = Dy::zero();
    let mut terms: BTreeMap<usize, Dy> = BTreeMap::new();
    for (t, (i, j)) in svec::order(n).enumerate() {
        // The products are formed as dyadics, not in f64.
        let coef = if i == j {
            Dy::of(v[i * k + p])?.mul(&Dy::of(v[i * k + q])?)
        } else {
            Dy::of(v[i * k + p])?
                .mul(&Dy::of(v[j * k + q])?)
                .add(&Dy::of(v[j * k + p])?.mul(&Dy::of(v[i * k + q])?))
        };
        if coef.is_zero() {
            continue;
        }
        let row = &ex.rows[orig.start + t];
        b = b.add(&row.b.mul(&coef));
        m = m.add(&row.m.mul(&coef));
        for (col, a) in &row.terms {
            let e = terms.entry(*col).or_insert_with(Dy::zero);
            *e = e.add(&a.mul(&coef));
        }
    }
    Some(ExRow {
        b,
        m,
        terms: terms.into_iter().filter(|(_, a)| !a.is_zero()).collect(),
    })
}
