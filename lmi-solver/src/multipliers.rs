//! The solver's multipliers between the two compiled forms of one problem, with and
//! without the exact elimination of equalities ([`crate::eliminate`]): the
//! eliminated equalities' multipliers rebuilt from stationarity, for the reported
//! duals ([`crate::run`]) and for infeasibility certificates ([`crate::certificate`]).
//!
//! Stage: after the solve; `RawSolution.z` of the eliminated form → multipliers of
//! the form that keeps every equality row.

use crate::eliminate::Elimination;

/// The multipliers of the eliminated equalities. `kept` is the same problem compiled
/// without elimination (every equality entry a `Zero` row); `z` holds the multipliers
/// of its LMI rows (copied from the solve); the `Zero` rows are filled so that
/// `q + Aᵀz` (`q = 0` for an infeasibility certificate) vanishes on the eliminated
/// unknowns: `Σ_p λ_p A[row_p, var_q] = −(q + A_Lᵀ z_L)[var_q]` for every pivot `q`, a
/// square system
/// that is nonsingular (it is the pivot block the elimination reduced). The remaining
/// columns then vanish as well, up to the solver's accuracy, because `Σ zᵣaᵣ` lies in
/// the row space of the equalities; the exact repair takes it from there. Rows the
/// elimination found dependent keep multiplier 0.
pub fn equality_multipliers(
    kept: &crate::compile::Compiled,
    elim: &Elimination,
    q: Option<&[f64]>,
    z: &mut [f64],
) {
    let conic = &kept.conic;
    let rows: Vec<usize> = elim
        .pivots
        .iter()
        .filter_map(|p| {
            let (ci, entry) = p.from;
            kept.provenance.rows.iter().enumerate().find_map(|(r, ro)| {
                let cone = &kept.provenance.cones[ro.cone];
                (cone.constraint == ci
                    && ro.entry == entry
                    && matches!(cone.cone, crate::conic::Cone::Zero(_)))
                .then_some(r)
            })
        })
        .collect();
    if rows.len() != elim.pivots.len() {
        return;
    }
    let n = rows.len();
    let col: std::collections::BTreeMap<usize, usize> = elim
        .pivots
        .iter()
        .enumerate()
        .map(|(q, p)| (p.var, q))
        .collect();
    for &r in &rows {
        z[r] = 0.0;
    }
    let atz = conic.at_times(z);
    let rhs: Vec<f64> = elim
        .pivots
        .iter()
        .map(|p| -atz[p.var] - q.map_or(0.0, |q| q[p.var]))
        .collect();
    let mut a = vec![0.0; n * n];
    for (k, &r) in rows.iter().enumerate() {
        for (c, v) in conic.row(r) {
            if let Some(&q) = col.get(&c) {
                a[q * n + k] = v;
            }
        }
    }
    if let Some(lambda) = solve_f64(a, rhs, n) {
        for (k, &r) in rows.iter().enumerate() {
            z[r] = lambda[k];
        }
    }
}

/// Maps the multipliers of the solve (rows of `compiled`, with elimination) onto the
/// rows of `kept` (the same problem without it): cone for cone, by rewritten
/// constraint; `Zero` rows at 0. `None` when a cone has no counterpart.
pub fn map_multipliers(
    compiled: &crate::compile::Compiled,
    kept: &crate::compile::Compiled,
    z: &[f64],
) -> Option<Vec<f64>> {
    let mut out = vec![0.0; kept.conic.n_rows()];
    for origin in &compiled.provenance.cones {
        let target = kept
            .provenance
            .cones
            .iter()
            .find(|c| c.constraint == origin.constraint && c.cone == origin.cone)?;
        out[target.rows.clone()].copy_from_slice(&z[origin.rows.clone()]);
    }
    Some(out)
}

/// Solves the dense `n x n` system `a x = b` by Gaussian elimination with partial
/// pivoting; `None` when singular.
pub(crate) fn solve_f64(mut a: Vec<f64>, mut b: Vec<f64>, n: usize) -> Option<Vec<f64>> {
    for k in 0..n {
        let p = (k..n).max_by(|&i, &j| a[i * n + k].abs().total_cmp(&a[j * n + k].abs()))?;
        if a[p * n + k] == 0.0 {
            return None;
        }
        if p != k {
            for j in 0..n {
                a.swap(p * n + j, k * n + j);
            }
            b.swap(p, k);
        }
        for i in k + 1..n {
            let f = a[i * n + k] / a[k * n + k];
            if f != 0.0 {
                for j in k..n {
                    a[i * n + j] -= f * a[k * n + j];
                }
                b[i] -= f * b[k];
            }
        }
    }
    let mut x = vec![0.0; n];
    for i in (0..n).rev() {
        let s: f64 = (i + 1..n).map(|j| a[i * n + j] * x[j]).sum();
        x[i] = (b[i] - s) / a[i * n + i];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}
