//! Map the raw solver output back to named matrices.
//!
//! Stage: [`RawSolution`] (+ the original `LmiProblem` and the [`Compiled`] problem)
//! → [`retrieve`] → [`Solution`].
//!
//! - Unknowns: the solver's values mapped back through the exact elimination of
//!   equalities ([`crate::eliminate`]; the identity without equalities).
//! - Variables: every declaration is rebuilt as a dense matrix from its scalar
//!   unknowns: `sym` from its upper-triangle unknowns (mirrored), `diag` with zero
//!   off-diagonal entries, scalars as `1x1`.
//! - Objective: in the user's sense, `obj_sign·qᵀx + obj_const`, i.e. including the
//!   objective's constant and undoing the negation of `maximize`.
//! - Duals, one per compiled cone: for a `Psd` cone the dual matrix `smat(z)`
//!   (off-diagonal entries divided by √2, see [`crate::svec`]); for a `Nonneg` row a
//!   `1x1` matrix; for a `Zero` cone a matrix of the constraint's shape with the
//!   multiplier of each emitted entry in its place and `0` for entries that were not
//!   handed to the solver (structurally zero ones, and the lower triangle of a
//!   symmetric equality). The dual of `M ⪯ 0` is the multiplier of `−M ⪰ 0`, so it is
//!   positive semidefinite as well.

use std::collections::BTreeMap;

use lmi_ir::ir::{DenseMatrix, LmiProblem, VarKind};

use crate::compile::Compiled;
use crate::conic::Cone;
use crate::solve::RawSolution;
use crate::svec;

/// The dual matrix of one compiled constraint.
#[derive(Clone, Debug, PartialEq)]
pub struct ConstraintDual {
    /// Name of the compiled constraint (e.g. `lyap` or `spr.zero_block[2]`).
    pub name: String,
    /// Index of the original constraint it belongs to.
    pub original: usize,
    pub matrix: DenseMatrix,
}

/// A solution in the user's terms.
#[derive(Clone, Debug, PartialEq)]
pub struct Solution {
    /// Every declared variable by name.
    pub variables: BTreeMap<String, DenseMatrix>,
    /// The scalar unknowns, indexed by `VarId` (rounded from `exact` when given).
    pub x: Vec<f64>,
    /// The exact point when equalities were eliminated ([`crate::eliminate`]): the
    /// eliminated unknowns are rationals that `x` only rounds. `None`: `x` is exact.
    pub exact: Option<crate::proof::ExactPoint>,
    /// `None` for a feasibility problem.
    pub objective: Option<f64>,
    /// One per compiled cone, in order.
    pub duals: Vec<ConstraintDual>,
}

/// Rebuilds every declared variable of `problem` from the scalar unknowns `x`.
///
/// # Panics
/// When `x` is shorter than the number of scalar unknowns.
pub fn variables_from_x(problem: &LmiProblem, x: &[f64]) -> BTreeMap<String, DenseMatrix> {
    let mut out = BTreeMap::new();
    for d in &problem.decls {
        let (rows, cols) = match d.kind {
            VarKind::Scalar => (1, 1),
            _ => (d.rows, d.cols),
        };
        let mut data = vec![0.0; rows * cols];
        for i in 0..rows {
            for j in 0..cols {
                if let Some(id) = d.id_of(i, j) {
                    data[i * cols + j] = x[id];
                }
            }
        }
        out.insert(d.name.clone(), DenseMatrix { rows, cols, data });
    }
    out
}

/// Maps `raw` back to named variables, the objective and dual matrices.
///
/// `original` is the problem as the user wrote it (the compiled problem has the same
/// declarations and objective; only constraints differ, see `compiled.shapes`).
pub fn retrieve(original: &LmiProblem, compiled: &Compiled, raw: &RawSolution) -> Solution {
    let conic = &compiled.conic;
    let elim = &compiled.elimination;
    let (x, exact) = if elim.pivots.is_empty() {
        (elim.to_original(&raw.x), None)
    } else {
        match elim.exact_rationals(&raw.x) {
            Some(r) => (
                r.iter().map(crate::eliminate::to_f64).collect(),
                Some(crate::eliminate::exact_point_of(&r)),
            ),
            None => (elim.to_original(&raw.x), None),
        }
    };
    let objective = original.objective.as_ref().map(|_| {
        let qx: f64 = conic.q.iter().zip(&raw.x).map(|(q, x)| q * x).sum();
        conic.obj_sign * qx + conic.obj_const
    });
    let mut duals = Vec::with_capacity(compiled.provenance.cones.len());
    for origin in &compiled.provenance.cones {
        let z = &raw.z[origin.rows.clone()];
        let matrix = match origin.cone {
            Cone::Psd(n) => DenseMatrix {
                rows: n,
                cols: n,
                data: svec::smat(n, z),
            },
            Cone::Nonneg(_) => DenseMatrix {
                rows: 1,
                cols: 1,
                data: vec![z[0]],
            },
            Cone::Zero(_) => {
                let (rows, cols) = compiled.shapes[origin.constraint];
                let mut data = vec![0.0; rows * cols];
                for (k, r) in origin.rows.clone().enumerate() {
                    let (i, j) = compiled.provenance.rows[r].entry;
                    data[i * cols + j] = z[k];
                }
                DenseMatrix { rows, cols, data }
            }
        };
        duals.push(ConstraintDual {
            name: origin.name.clone(),
            original: origin.original,
            matrix,
        });
    }
    Solution {
        variables: variables_from_x(original, &x),
        x,
        exact,
        objective,
        duals,
    }
}
