//! Values of the elaborator: dense constant matrices ([`Mat`]) and matrices of affine
//! forms ([`AffMat`]), with the operations the language needs.
//!
//! Cost model: every operation is linear in the number of stored terms of its
//! operands, except products, which cost (rows of the constant factor) x (terms of the
//! affine factor) through a sparse accumulator ([`Spa`]). This keeps elaboration of a
//! 100x100 LMI in 5 000 unknowns well under a second.
//! Invariant: terms of every `LinExpr` are sorted by variable id, unique and nonzero.

use crate::ir::{LinExpr, VarId};

/// A dense constant matrix, row-major: the toolkit's one matrix type.
pub use lmi_ir::Matrix as Mat;

/// A constant as a matrix of affine forms.
pub trait ToAff {
    fn to_aff(&self) -> AffMat;
}

impl ToAff for Mat {
    fn to_aff(&self) -> AffMat {
        AffMat {
            rows: self.rows,
            cols: self.cols,
            data: self.data.iter().map(|&c| LinExpr::constant(c)).collect(),
        }
    }
}

/// A matrix of affine forms, row-major.
#[derive(Clone, Debug, PartialEq)]
pub struct AffMat {
    pub rows: usize,
    pub cols: usize,
    pub data: Vec<LinExpr>,
}

/// `a + s·b` on sorted term lists.
pub fn lin_axpy(a: &LinExpr, s: f64, b: &LinExpr) -> LinExpr {
    let mut terms = Vec::with_capacity(a.terms.len() + b.terms.len());
    let (mut i, mut j) = (0, 0);
    while i < a.terms.len() || j < b.terms.len() {
        let take_a = j >= b.terms.len() || (i < a.terms.len() && a.terms[i].0 < b.terms[j].0);
        let take_b = i >= a.terms.len() || (j < b.terms.len() && b.terms[j].0 < a.terms[i].0);
        if take_a {
            terms.push(a.terms[i]);
            i += 1;
        } else if take_b {
            let c = s * b.terms[j].1;
            if c != 0.0 {
                terms.push((b.terms[j].0, c));
            }
            j += 1;
        } else {
            let c = a.terms[i].1 + s * b.terms[j].1;
            if c != 0.0 {
                terms.push((a.terms[i].0, c));
            }
            i += 1;
            j += 1;
        }
    }
    LinExpr {
        constant: a.constant + s * b.constant,
        terms,
    }
}

pub fn lin_scale(a: &LinExpr, s: f64) -> LinExpr {
    if s == 0.0 {
        return LinExpr::default();
    }
    LinExpr {
        constant: a.constant * s,
        terms: a.terms.iter().map(|&(v, c)| (v, c * s)).collect(),
    }
}

/// A sparse accumulator: a dense scratch array over variable ids plus the list of ids
/// touched, so that a sum of many sparse forms costs the number of terms added.
/// The value and the "touched" mark of an id share one slot (one cache line per term).
#[derive(Default)]
pub struct Spa {
    slots: Vec<(f64, bool)>,
    touched: Vec<VarId>,
    constant: f64,
}

impl Spa {
    pub fn new(num_vars: usize) -> Self {
        Spa {
            slots: vec![(0.0, false); num_vars],
            touched: Vec::new(),
            constant: 0.0,
        }
    }

    pub fn add(&mut self, e: &LinExpr, s: f64) {
        self.constant += s * e.constant;
        if let Some(&(last, _)) = e.terms.last()
            && last >= self.slots.len()
        {
            // Terms are sorted by id: the last one is the largest.
            self.slots.resize(last + 1, (0.0, false));
        }
        for &(v, c) in &e.terms {
            let slot = &mut self.slots[v];
            if !slot.1 {
                slot.1 = true;
                self.touched.push(v);
            }
            slot.0 += s * c;
        }
    }

    pub fn add_constant(&mut self, c: f64) {
        self.constant += c;
    }

    /// The accumulated form (sorted, zeros dropped); resets the accumulator.
    pub fn take(&mut self) -> LinExpr {
        // Stable sort: the ids usually arrive as a few increasing runs (one per operand
        // row or column), which it merges instead of sorting from scratch.
        self.touched.sort();
        let mut terms = Vec::with_capacity(self.touched.len());
        for &v in &self.touched {
            let slot = &mut self.slots[v];
            if slot.0 != 0.0 {
                terms.push((v, slot.0));
            }
            *slot = (0.0, false);
        }
        self.touched.clear();
        let constant = std::mem::take(&mut self.constant);
        LinExpr { constant, terms }
    }
}

impl AffMat {
    pub fn shape(&self) -> (usize, usize) {
        (self.rows, self.cols)
    }

    pub fn get(&self, i: usize, j: usize) -> &LinExpr {
        &self.data[i * self.cols + j]
    }

    pub fn has_vars(&self) -> bool {
        self.data.iter().any(|e| !e.terms.is_empty())
    }

    /// The constant part, when there are no variables at all.
    pub fn as_const(&self) -> Option<Mat> {
        if self.has_vars() {
            return None;
        }
        Some(Mat {
            rows: self.rows,
            cols: self.cols,
            data: self.data.iter().map(|e| e.constant).collect(),
        })
    }

    /// The first variable id appearing in the matrix.
    pub fn first_var(&self) -> Option<VarId> {
        self.data.iter().find_map(|e| e.terms.first().map(|t| t.0))
    }

    pub fn transpose(&self) -> AffMat {
        let mut data = Vec::with_capacity(self.data.len());
        for j in 0..self.cols {
            for i in 0..self.rows {
                data.push(self.get(i, j).clone());
            }
        }
        AffMat {
            rows: self.cols,
            cols: self.rows,
            data,
        }
    }

    pub fn axpy(&self, s: f64, other: &AffMat) -> AffMat {
        AffMat {
            rows: self.rows,
            cols: self.cols,
            data: self
                .data
                .iter()
                .zip(&other.data)
                .map(|(a, b)| lin_axpy(a, s, b))
                .collect(),
        }
    }

    pub fn scale(&self, s: f64) -> AffMat {
        AffMat {
            rows: self.rows,
            cols: self.cols,
            data: self.data.iter().map(|e| lin_scale(e, s)).collect(),
        }
    }

    pub fn scale_in_place(&mut self, s: f64) {
        if s == 1.0 {
            return;
        }
        for e in &mut self.data {
            if s == 0.0 {
                *e = LinExpr::default();
                continue;
            }
            e.constant *= s;
            for t in &mut e.terms {
                t.1 *= s;
            }
        }
    }

    /// `self + s·C` for a constant `C` of the same shape (only constants change).
    pub fn add_const(mut self, s: f64, c: &Mat) -> AffMat {
        for (e, &x) in self.data.iter_mut().zip(&c.data) {
            e.constant += s * x;
        }
        self
    }

    pub fn add_eye_in_place(&mut self, e: &LinExpr) {
        for i in 0..self.rows.min(self.cols) {
            let k = i * self.cols + i;
            self.data[k] = lin_axpy(&self.data[k], 1.0, e);
        }
    }

    /// `self + e·I` for a square matrix.
    pub fn add_eye(&self, e: &LinExpr) -> AffMat {
        let mut out = self.clone();
        for i in 0..self.rows.min(self.cols) {
            let k = i * self.cols + i;
            out.data[k] = lin_axpy(&out.data[k], 1.0, e);
        }
        out
    }

    /// Adds `s · (C · self)(i, j)` to the accumulator (one entry of a left product).
    pub fn accumulate_left(&self, c: &Mat, i: usize, j: usize, s: f64, spa: &mut Spa) {
        for k in 0..c.cols {
            let a = c.data[i * c.cols + k];
            if a != 0.0 {
                spa.add(self.get(k, j), s * a);
            }
        }
    }

    /// Adds `s · (self · C)(i, j)` to the accumulator (one entry of a right product).
    pub fn accumulate_right(&self, c: &Mat, i: usize, j: usize, s: f64, spa: &mut Spa) {
        for k in 0..self.cols {
            let a = c.data[k * c.cols + j];
            if a != 0.0 {
                spa.add(self.get(i, k), s * a);
            }
        }
    }

    /// The coefficient operations of `C · self` (`left`) or `self · C`: for each
    /// nonzero `C[i, k]`, the terms of row `k` (column `k`) of `self`. An upper bound
    /// of the product's stored terms, computed in O(size of both factors) before the
    /// product is formed (saturating).
    pub fn product_work(&self, c: &Mat, left: bool) -> usize {
        // Terms per row (left) or column (right) of `self`.
        let lines = if left { self.rows } else { self.cols };
        let mut terms = vec![0usize; lines];
        for i in 0..self.rows {
            for j in 0..self.cols {
                let k = if left { i } else { j };
                terms[k] = terms[k].saturating_add(self.get(i, j).terms.len());
            }
        }
        let mut work = 0usize;
        for i in 0..c.rows {
            for j in 0..c.cols {
                if c.data[i * c.cols + j] != 0.0 {
                    // Left: C[i, j] meets row j of self; right: C[i, j] meets column i.
                    let k = if left { j } else { i };
                    work = work.saturating_add(terms[k]);
                }
            }
        }
        work
    }

    /// `C · self` for a constant `C`.
    pub fn left_mul(&self, c: &Mat, spa: &mut Spa) -> AffMat {
        let mut data = Vec::with_capacity(c.rows * self.cols);
        for i in 0..c.rows {
            for j in 0..self.cols {
                self.accumulate_left(c, i, j, 1.0, spa);
                data.push(spa.take());
            }
        }
        AffMat {
            rows: c.rows,
            cols: self.cols,
            data,
        }
    }

    /// `self · C` for a constant `C`.
    pub fn right_mul(&self, c: &Mat, spa: &mut Spa) -> AffMat {
        let mut data = Vec::with_capacity(self.rows * c.cols);
        for i in 0..self.rows {
            for j in 0..c.cols {
                self.accumulate_right(c, i, j, 1.0, spa);
                data.push(spa.take());
            }
        }
        AffMat {
            rows: self.rows,
            cols: c.cols,
            data,
        }
    }

    /// `e · C` for an affine scalar `e` and a constant matrix `C`.
    pub fn scalar_times_const(e: &LinExpr, c: &Mat) -> AffMat {
        AffMat {
            rows: c.rows,
            cols: c.cols,
            data: c.data.iter().map(|&x| lin_scale(e, x)).collect(),
        }
    }

    /// `C ⊗ self` (`left = true`) or `self ⊗ C`.
    pub fn kron_const(&self, c: &Mat, left: bool) -> AffMat {
        if left {
            let (r, k) = (c.rows * self.rows, c.cols * self.cols);
            let mut data = Vec::with_capacity(r * k);
            for i in 0..r {
                for j in 0..k {
                    let s = c.get(i / self.rows, j / self.cols);
                    data.push(lin_scale(self.get(i % self.rows, j % self.cols), s));
                }
            }
            AffMat {
                rows: r,
                cols: k,
                data,
            }
        } else {
            let (r, k) = (self.rows * c.rows, self.cols * c.cols);
            let mut data = Vec::with_capacity(r * k);
            for i in 0..r {
                for j in 0..k {
                    let s = c.get(i % c.rows, j % c.cols);
                    data.push(lin_scale(self.get(i / c.rows, j / c.cols), s));
                }
            }
            AffMat {
                rows: r,
                cols: k,
                data,
            }
        }
    }

    pub fn trace(&self, spa: &mut Spa) -> LinExpr {
        for i in 0..self.rows.min(self.cols) {
            spa.add(self.get(i, i), 1.0);
        }
        spa.take()
    }

    pub fn nnz(&self) -> usize {
        self.data
            .iter()
            .map(|e| e.terms.len() + usize::from(e.constant != 0.0))
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverse_of_known_matrix() {
        // [[4, 7], [2, 6]]^-1 = 1/10 [[6, -7], [-2, 4]] (hand computation, det = 10).
        let a = Mat {
            rows: 2,
            cols: 2,
            data: vec![4.0, 7.0, 2.0, 6.0],
        };
        let inv = a.inverse().unwrap();
        let expect = [0.6, -0.7, -0.2, 0.4];
        for (x, e) in inv.data.iter().zip(expect) {
            assert!((x - e).abs() < 1e-15);
        }
        let singular = Mat {
            rows: 2,
            cols: 2,
            data: vec![1.0, 2.0, 2.0, 4.0],
        };
        assert!(singular.inverse().is_none());
    }

    #[test]
    fn spa_sums_and_drops_cancellations() {
        let a = LinExpr {
            constant: 1.0,
            terms: vec![(0, 1.0), (3, 2.0)],
        };
        let b = LinExpr {
            constant: 2.0,
            terms: vec![(3, -2.0), (5, 1.0)],
        };
        let mut spa = Spa::new(2);
        spa.add(&a, 1.0);
        spa.add(&b, 1.0);
        let s = spa.take();
        assert_eq!(s.constant, 3.0);
        assert_eq!(s.terms, vec![(0, 1.0), (5, 1.0)]);
        assert_eq!(lin_axpy(&a, 1.0, &b), s);
    }
}
