//! The conic problem handed to the solver, and where each of its rows came from.
//!
//! Stage: output of [`crate::compile`], input of [`crate::solve`], [`crate::export`]
//! and [`crate::text`].
//!
//! Form (Clarabel's, with `P = 0`):
//! ```text
//! minimize  qᵀx   subject to  A x + s = b,  s ∈ K = K₁ × … × K_p
//! user objective = obj_sign · qᵀx + obj_const
//! ```
//! Each `Kₖ` is one [`Cone`]: `Zero(m)` (`s = 0`), `Nonneg(m)` (`s ≥ 0`) or `Psd(n)`
//! (`smat(s) ⪰ 0`, `n(n+1)/2` rows in [`crate::svec`] order, off-diagonals scaled by √2).
//!
//! Invariants (checked by [`ConicProblem::validate`]):
//! - `A` is stored row by row (`a_ptr`, `a_col`, `a_val`, like CSR); within a row the
//!   columns are strictly increasing and no stored value is `0.0`;
//! - the cone sizes add up to the number of rows, which is `b.len()`;
//! - `q.len() == n_vars` and every column index is `< n_vars`.
//!
//! The CSC matrix Clarabel wants is built at the very end by [`ConicProblem::to_csc`];
//! Clarabel types themselves appear only in `solve.rs`.

use std::ops::Range;

use lmi_ir::ir::{Loc, Relation};

/// One cone of the product `K`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Cone {
    /// `m` rows with `s = 0` (equalities).
    Zero(usize),
    /// `m` rows with `s ≥ 0`.
    Nonneg(usize),
    /// An `n x n` positive semidefinite matrix in svec form (`n(n+1)/2` rows).
    Psd(usize),
}

impl Cone {
    /// Number of rows (slack entries) of the cone.
    pub fn rows(&self) -> usize {
        match *self {
            Cone::Zero(m) | Cone::Nonneg(m) => m,
            Cone::Psd(n) => crate::svec::tri_len(n),
        }
    }
}

impl std::fmt::Display for Cone {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Cone::Zero(m) => write!(f, "zero({m})"),
            Cone::Nonneg(m) => write!(f, "nonneg({m})"),
            Cone::Psd(n) => write!(f, "psd({n})"),
        }
    }
}

/// A sparse column-compressed matrix (0-based, sorted row indices within a column).
#[derive(Clone, Debug, PartialEq)]
pub struct Csc {
    pub m: usize,
    pub n: usize,
    pub colptr: Vec<usize>,
    pub rowval: Vec<usize>,
    pub nzval: Vec<f64>,
}

/// `minimize qᵀx s.t. Ax + s = b, s ∈ K` (see the module documentation).
#[derive(Clone, Debug, PartialEq)]
pub struct ConicProblem {
    pub n_vars: usize,
    /// Linear objective to minimise (already negated for `maximize`).
    pub q: Vec<f64>,
    /// `+1` for minimize, `−1` for maximize: user objective = `obj_sign·qᵀx + obj_const`.
    pub obj_sign: f64,
    pub obj_const: f64,
    /// Row pointers into `a_col`/`a_val`, `b.len() + 1` entries.
    pub a_ptr: Vec<usize>,
    pub a_col: Vec<usize>,
    pub a_val: Vec<f64>,
    pub b: Vec<f64>,
    pub cones: Vec<Cone>,
}

impl ConicProblem {
    /// An empty problem over `n_vars` unknowns (no rows, zero objective).
    pub fn new(n_vars: usize) -> Self {
        ConicProblem {
            n_vars,
            q: vec![0.0; n_vars],
            obj_sign: 1.0,
            obj_const: 0.0,
            a_ptr: vec![0],
            a_col: Vec::new(),
            a_val: Vec::new(),
            b: Vec::new(),
            cones: Vec::new(),
        }
    }

    pub fn n_rows(&self) -> usize {
        self.b.len()
    }

    pub fn nnz(&self) -> usize {
        self.a_val.len()
    }

    /// Appends one row `Σ a_k x_k + s = b`. Terms must be sorted by column and
    /// nonzero; exact zeros are skipped so that the invariant holds.
    pub fn push_row(&mut self, b: f64, terms: impl IntoIterator<Item = (usize, f64)>) {
        for (col, val) in terms {
            if val != 0.0 {
                self.a_col.push(col);
                self.a_val.push(val);
            }
        }
        self.a_ptr.push(self.a_col.len());
        // `-0.0` carries no information and would print as `-0`.
        self.b.push(if b == 0.0 { 0.0 } else { b });
    }

    /// The stored terms `(column, value)` of row `r`.
    pub fn row(&self, r: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        let range = self.a_ptr[r]..self.a_ptr[r + 1];
        self.a_col[range.clone()]
            .iter()
            .copied()
            .zip(self.a_val[range].iter().copied())
    }

    /// Row ranges of the cones, in order.
    pub fn cone_ranges(&self) -> Vec<Range<usize>> {
        let mut start = 0;
        self.cones
            .iter()
            .map(|c| {
                let r = start..start + c.rows();
                start = r.end;
                r
            })
            .collect()
    }

    /// The slack `s = b − A x` at a point `x`.
    ///
    /// # Panics
    /// When `x.len() != n_vars`.
    pub fn slack(&self, x: &[f64]) -> Vec<f64> {
        assert_eq!(x.len(), self.n_vars, "slack: wrong length of x");
        (0..self.n_rows())
            .map(|r| self.b[r] - self.row(r).map(|(c, v)| v * x[c]).sum::<f64>())
            .collect()
    }

    /// `Aᵀ y` for a vector `y` over the rows.
    ///
    /// # Panics
    /// When `y.len() != n_rows()`.
    pub fn at_times(&self, y: &[f64]) -> Vec<f64> {
        assert_eq!(y.len(), self.n_rows(), "at_times: wrong length of y");
        let mut out = vec![0.0; self.n_vars];
        for (r, &yr) in y.iter().enumerate() {
            for (c, v) in self.row(r) {
                out[c] += v * yr;
            }
        }
        out
    }

    /// The CSC form of `A`, built by a counting sort over the columns (linear in nnz).
    /// Row indices within a column come out sorted because rows are visited in order.
    pub fn to_csc(&self) -> Csc {
        let n = self.n_vars;
        let mut colptr = vec![0usize; n + 1];
        for &c in &self.a_col {
            colptr[c + 1] += 1;
        }
        for k in 0..n {
            colptr[k + 1] += colptr[k];
        }
        let mut next = colptr.clone();
        let mut rowval = vec![0usize; self.nnz()];
        let mut nzval = vec![0.0; self.nnz()];
        for r in 0..self.n_rows() {
            for (c, v) in self.row(r) {
                let p = next[c];
                rowval[p] = r;
                nzval[p] = v;
                next[c] += 1;
            }
        }
        Csc {
            m: self.n_rows(),
            n,
            colptr,
            rowval,
            nzval,
        }
    }

    /// Checks the invariants listed in the module documentation.
    pub fn validate(&self) -> Result<(), String> {
        if self.q.len() != self.n_vars {
            return Err(format!(
                "q has {} entries, expected {}",
                self.q.len(),
                self.n_vars
            ));
        }
        if self.a_ptr.len() != self.b.len() + 1 {
            return Err("row pointer count does not match b".into());
        }
        let cone_rows: usize = self.cones.iter().map(Cone::rows).sum();
        if cone_rows != self.b.len() {
            return Err(format!(
                "cones cover {cone_rows} rows, b has {}",
                self.b.len()
            ));
        }
        for r in 0..self.n_rows() {
            let mut prev = None;
            for (c, v) in self.row(r) {
                if c >= self.n_vars {
                    return Err(format!("row {r}: column {c} out of range"));
                }
                if prev.is_some_and(|p| p >= c) {
                    return Err(format!("row {r}: columns not increasing"));
                }
                if v == 0.0 || !v.is_finite() {
                    return Err(format!("row {r}: coefficient {v} stored"));
                }
                prev = Some(c);
            }
        }
        Ok(())
    }
}

/// How the strict margin of one constraint was imposed: `M ⪰ μ·D`, `D = diag(d)`.
#[derive(Clone, Debug, PartialEq)]
pub struct Margin {
    pub mu: f64,
    pub d: Vec<f64>,
}

impl Margin {
    /// Smallest and largest `dᵢ`.
    pub fn d_range(&self) -> (f64, f64) {
        self.d
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| {
                (lo.min(x), hi.max(x))
            })
    }
}

/// Where one cone came from.
#[derive(Clone, Debug, PartialEq)]
pub struct ConeOrigin {
    pub cone: Cone,
    pub rows: Range<usize>,
    /// Index into `Compiled::problem.constraints` (the rewritten problem).
    pub constraint: usize,
    /// Index into the original problem's constraints.
    pub original: usize,
    pub name: String,
    pub loc: Loc,
    pub relation: Relation,
    pub strict: bool,
    /// `+1`: the slack is `M(x)` (`⪰`, `==`); `−1`: the slack is `−M(x)` (`⪯`).
    pub sign: f64,
    /// Present for strict LMIs.
    pub margin: Option<Margin>,
    /// The constraint was produced or changed by the reduction rewrite.
    pub reduced: bool,
}

/// A position inside a block partition: block `(bi, bj)`, entry `(i, j)` inside it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BlockPos {
    pub bi: usize,
    pub bj: usize,
    pub i: usize,
    pub j: usize,
}

/// Where one row came from (all indices 0-based).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RowOrigin {
    /// Index into [`Provenance::cones`].
    pub cone: usize,
    /// Entry of the compiled constraint's matrix.
    pub entry: (usize, usize),
    /// The same entry in the original constraint's full matrix.
    pub original_entry: (usize, usize),
    /// The block of the original constraint's partition holding `original_entry`.
    pub block: Option<BlockPos>,
}

/// Row and cone provenance of a compiled problem.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Provenance {
    pub cones: Vec<ConeOrigin>,
    pub rows: Vec<RowOrigin>,
}

impl Provenance {
    /// The cone origin of row `r`.
    pub fn cone_of_row(&self, r: usize) -> &ConeOrigin {
        &self.cones[self.rows[r].cone]
    }

    /// The constraint name of row `r`.
    pub fn name_of_row(&self, r: usize) -> &str {
        &self.cone_of_row(r).name
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csc_of_small_matrix() {
        // A = [[1, 0, 2],
        //      [0, 3, 0],
        //      [4, 0, 5]]  → CSC by hand: colptr [0, 2, 3, 5], rows [0, 2, 1, 0, 2],
        //                     values [1, 4, 3, 2, 5].
        let mut p = ConicProblem::new(3);
        p.push_row(0.0, [(0, 1.0), (2, 2.0)]);
        p.push_row(0.0, [(1, 3.0)]);
        p.push_row(-0.0, [(0, 4.0), (1, 0.0), (2, 5.0)]);
        p.cones.push(Cone::Nonneg(3));
        p.validate().unwrap();
        let c = p.to_csc();
        assert_eq!(c.colptr, vec![0, 2, 3, 5]);
        assert_eq!(c.rowval, vec![0, 2, 1, 0, 2]);
        assert_eq!(c.nzval, vec![1.0, 4.0, 3.0, 2.0, 5.0]);
        assert!(p.b[2].is_sign_positive());
        // s = b − A·(1,1,1) = (−3, −3, −9); Aᵀ(1,1,1) = column sums (5, 3, 7).
        assert_eq!(p.slack(&[1.0, 1.0, 1.0]), vec![-3.0, -3.0, -9.0]);
        assert_eq!(p.at_times(&[1.0, 1.0, 1.0]), vec![5.0, 3.0, 7.0]);
    }

    #[test]
    fn validate_rejects_broken_problems() {
        let mut p = ConicProblem::new(2);
        p.push_row(1.0, [(1, 1.0), (0, 1.0)]);
        p.cones.push(Cone::Nonneg(1));
        assert!(p.validate().unwrap_err().contains("not increasing"));
        let mut p = ConicProblem::new(2);
        p.push_row(1.0, [(0, 1.0)]);
        p.cones.push(Cone::Psd(2));
        assert!(p.validate().unwrap_err().contains("cones cover 3 rows"));
    }
}
