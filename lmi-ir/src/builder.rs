//! A builder of `LmiProblem` values without the language: for embedders that generate
//! problems in code, and for the solver's tests, which need no parser.
//!
//! Output: a validated `LmiProblem`. Invariant: every built problem passes
//! `LmiProblem::validate`.

use std::collections::BTreeMap;

use crate::ir::{
    AffineMatrix, BlockLabel, BlockPartition, Constraint, ConstraintOrigin, LinExpr, LmiProblem,
    Loc, Objective, OptionSetting, OptionValue, Relation, ScalarVar, Sense, VarDecl, VarId,
    VarKind,
};

/// `c0 + Σ c·x`, with terms sorted, merged and zero coefficients dropped.
pub fn lin(c0: f64, terms: &[(VarId, f64)]) -> LinExpr {
    let mut t: Vec<(VarId, f64)> = terms.to_vec();
    t.sort_by_key(|p| p.0);
    let mut merged: Vec<(VarId, f64)> = Vec::new();
    for (id, c) in t {
        match merged.last_mut() {
            Some(last) if last.0 == id => last.1 += c,
            _ => merged.push((id, c)),
        }
    }
    merged.retain(|p| p.1 != 0.0);
    LinExpr {
        constant: c0,
        terms: merged,
    }
}

/// A constant entry.
pub fn k(c: f64) -> LinExpr {
    LinExpr::constant(c)
}

/// `c·x`.
pub fn v(id: VarId, c: f64) -> LinExpr {
    lin(0.0, &[(id, c)])
}

/// `a + b` of two affine forms.
pub fn add(a: &LinExpr, b: &LinExpr) -> LinExpr {
    let mut t = a.terms.clone();
    t.extend_from_slice(&b.terms);
    lin(a.constant + b.constant, &t)
}

/// `s·a`.
pub fn scale(a: &LinExpr, s: f64) -> LinExpr {
    let t: Vec<_> = a.terms.iter().map(|&(id, c)| (id, c * s)).collect();
    lin(a.constant * s, &t)
}

pub struct Builder {
    p: LmiProblem,
}

impl Default for Builder {
    fn default() -> Self {
        Self::new("test.lmi")
    }
}

impl Builder {
    pub fn new(file: &str) -> Self {
        Builder {
            p: LmiProblem {
                file: file.into(),
                decls: Vec::new(),
                scalars: Vec::new(),
                constraints: Vec::new(),
                objective: None,
                options: BTreeMap::new(),
                params: BTreeMap::new(),
                synths: Vec::new(),
            },
        }
    }

    fn decl(&mut self, name: &str, kind: VarKind, rows: usize, cols: usize, line: u32) -> usize {
        let first = self.p.scalars.len();
        let d = self.p.decls.len();
        let mut cells = Vec::new();
        match kind {
            VarKind::Scalar => cells.push((0, 0)),
            VarKind::Full => {
                for i in 0..rows {
                    for j in 0..cols {
                        cells.push((i, j));
                    }
                }
            }
            VarKind::Diag => cells.extend((0..rows).map(|i| (i, i))),
            VarKind::Sym => {
                // Upper triangle, column by column, as VarDecl::id_of expects.
                for j in 0..cols {
                    for i in 0..=j {
                        cells.push((i, j));
                    }
                }
            }
        }
        for &(row, col) in &cells {
            self.p.scalars.push(ScalarVar { decl: d, row, col });
        }
        self.p.decls.push(VarDecl {
            name: name.into(),
            kind,
            rows,
            cols,
            loc: Loc { line, col: 1 },
            first,
            count: cells.len(),
        });
        d
    }

    /// A scalar unknown; returns its id.
    pub fn scalar(&mut self, name: &str, line: u32) -> VarId {
        let d = self.decl(name, VarKind::Scalar, 1, 1, line);
        self.p.decls[d].first
    }

    /// A symmetric `n x n` unknown; returns the declaration (use [`Builder::id`]).
    pub fn sym(&mut self, name: &str, n: usize, line: u32) -> usize {
        self.decl(name, VarKind::Sym, n, n, line)
    }

    pub fn diag(&mut self, name: &str, n: usize, line: u32) -> usize {
        self.decl(name, VarKind::Diag, n, n, line)
    }

    pub fn full(&mut self, name: &str, rows: usize, cols: usize, line: u32) -> usize {
        self.decl(name, VarKind::Full, rows, cols, line)
    }

    /// The id of entry `(i, j)` (0-based) of declaration `d`.
    pub fn id(&self, d: usize, i: usize, j: usize) -> VarId {
        self.p.decls[d]
            .id_of(i, j)
            .expect("structurally zero entry")
    }

    /// The matrix of declaration `d` as affine entries (row-major).
    pub fn var_matrix(&self, d: usize) -> Vec<Vec<LinExpr>> {
        let decl = &self.p.decls[d];
        (0..decl.rows)
            .map(|i| {
                (0..decl.cols)
                    .map(|j| match decl.id_of(i, j) {
                        Some(id) => v(id, 1.0),
                        None => LinExpr::default(),
                    })
                    .collect()
            })
            .collect()
    }

    /// Adds `M REL 0` with `M` given row by row.
    pub fn constraint(
        &mut self,
        name: &str,
        line: u32,
        relation: Relation,
        strict: bool,
        rows: Vec<Vec<LinExpr>>,
    ) -> usize {
        let r = rows.len();
        let c = rows.first().map_or(0, Vec::len);
        assert!(rows.iter().all(|row| row.len() == c), "ragged matrix");
        self.p.constraints.push(Constraint {
            name: name.into(),
            loc: Loc { line, col: 1 },
            relation,
            strict,
            margin: None,
            matrix: AffineMatrix {
                rows: r,
                cols: c,
                entries: rows.into_iter().flatten().collect(),
            },
            partition: None,
            origin: ConstraintOrigin::User,
        });
        self.p.constraints.len() - 1
    }

    pub fn psd(&mut self, name: &str, line: u32, rows: Vec<Vec<LinExpr>>) -> usize {
        self.constraint(name, line, Relation::Psd, false, rows)
    }

    pub fn nsd(&mut self, name: &str, line: u32, rows: Vec<Vec<LinExpr>>) -> usize {
        self.constraint(name, line, Relation::Nsd, false, rows)
    }

    pub fn eq(&mut self, name: &str, line: u32, rows: Vec<Vec<LinExpr>>) -> usize {
        self.constraint(name, line, Relation::Eq, false, rows)
    }

    /// Sets a per-constraint margin.
    pub fn margin(&mut self, c: usize, m: f64) {
        self.p.constraints[c].margin = Some(m);
    }

    /// Sets a block partition (square, same sizes for rows and columns) with a
    /// label per block given row-major.
    pub fn partition(&mut self, c: usize, sizes: &[usize], labels: &[&str]) {
        let nb = sizes.len();
        assert_eq!(labels.len(), nb * nb);
        let line = self.p.constraints[c].loc.line;
        self.p.constraints[c].partition = Some(BlockPartition {
            row_sizes: sizes.to_vec(),
            col_sizes: sizes.to_vec(),
            labels: labels
                .iter()
                .enumerate()
                .map(|(k, t)| BlockLabel {
                    bi: k / nb,
                    bj: k % nb,
                    text: t.to_string(),
                    loc: Loc {
                        line,
                        col: 1 + k as u32,
                    },
                })
                .collect(),
        });
    }

    pub fn minimize(&mut self, e: LinExpr, line: u32) {
        self.p.objective = Some(Objective {
            sense: Sense::Minimize,
            expr: e,
            loc: Loc { line, col: 1 },
        });
    }

    pub fn maximize(&mut self, e: LinExpr, line: u32) {
        self.p.objective = Some(Objective {
            sense: Sense::Maximize,
            expr: e,
            loc: Loc { line, col: 1 },
        });
    }

    pub fn option_num(&mut self, name: &str, x: f64, line: u32) {
        self.p.options.insert(
            name.into(),
            OptionSetting {
                value: OptionValue::Number(x),
                loc: Loc { line, col: 1 },
            },
        );
    }

    pub fn build(self) -> LmiProblem {
        self.p
            .validate()
            .expect("builder produced an invalid problem");
        self.p
    }
}

/// `AᵀP + PA + Q` for a numeric `n x n` matrix `A` (row-major), a symmetric
/// variable `P` (declaration `p` of builder `b`) and a numeric `Q`.
pub fn lyapunov(b: &Builder, a: &[f64], p: usize, q: &[f64]) -> Vec<Vec<LinExpr>> {
    let n = b.p.decls[p].rows;
    (0..n)
        .map(|i| {
            (0..n)
                .map(|j| {
                    // (AᵀP)_ij = Σ_k A_ki P_kj ; (PA)_ij = Σ_k P_ik A_kj.
                    let mut terms = Vec::new();
                    for kk in 0..n {
                        terms.push((b.id(p, kk, j), a[kk * n + i]));
                        terms.push((b.id(p, i, kk), a[kk * n + j]));
                    }
                    lin(q[i * n + j], &terms)
                })
                .collect()
        })
        .collect()
}
