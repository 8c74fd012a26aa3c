//! Tests of the BLAS/LAPACK provider against the mathematical definitions of each routine
//! (naive formulas, reconstruction identities, hand-derived values), called through the
//! exported `extern "C"` symbols exactly as Clarabel calls them.
//!
//! Arrays are padded: the rows between the matrix and the leading dimension, and any triangle
//! a routine must not reference, hold a NaN sentinel with a recognizable bit pattern. A routine
//! that reads one of them produces NaN results; one that writes one changes its bits. Both are
//! checked.
#![allow(clippy::needless_range_loop)]

mod blas;
mod chol;
mod clarabel;
mod eig;
mod lu;
mod svd;

use std::ffi::{c_char, c_int};

/// A quiet NaN with a payload no arithmetic produces.
pub(super) const SENTINEL: f64 = f64::from_bits(0x7ff8_dead_beef_0001);

pub(super) fn is_sentinel(x: f64) -> bool {
    x.to_bits() == SENTINEL.to_bits()
}

pub(super) fn ch(c: u8) -> c_char {
    c as c_char
}

pub(super) fn ci(x: usize) -> c_int {
    x as c_int
}

pub(super) use lmi_testkit::Random;
/// SplitMix64 (the shared test generator): small, seeded, good enough for test matrices.
pub(super) use lmi_testkit::SplitMix as Rng;

/// A column-major `rows × cols` matrix stored with leading dimension `ld = rows + pad`; the pad
/// rows (and one extra column's worth at the end) hold [`SENTINEL`].
#[derive(Clone, Debug)]
pub(super) struct Padded {
    pub rows: usize,
    pub cols: usize,
    pub ld: usize,
    pub data: Vec<f64>,
}

impl Padded {
    pub(super) fn filled(rows: usize, cols: usize, pad: usize, v: f64) -> Self {
        let ld = (rows + pad).max(1);
        let mut data = vec![SENTINEL; ld * cols + pad];
        for j in 0..cols {
            for i in 0..rows {
                data[j * ld + i] = v;
            }
        }
        Self {
            rows,
            cols,
            ld,
            data,
        }
    }

    pub(super) fn random(rows: usize, cols: usize, pad: usize, rng: &mut Rng) -> Self {
        let mut m = Self::filled(rows, cols, pad, 0.0);
        for j in 0..cols {
            for i in 0..rows {
                m.set(i, j, rng.uniform());
            }
        }
        m
    }

    pub(super) fn from_rows(rows: &[&[f64]], pad: usize) -> Self {
        let (r, c) = (rows.len(), rows.first().map_or(0, |x| x.len()));
        let mut m = Self::filled(r, c, pad, 0.0);
        for i in 0..r {
            for j in 0..c {
                m.set(i, j, rows[i][j]);
            }
        }
        m
    }

    pub(super) fn get(&self, i: usize, j: usize) -> f64 {
        assert!(i < self.rows && j < self.cols);
        self.data[j * self.ld + i]
    }

    pub(super) fn set(&mut self, i: usize, j: usize, v: f64) {
        assert!(i < self.rows && j < self.cols);
        self.data[j * self.ld + i] = v;
    }

    pub(super) fn ptr(&self) -> *const f64 {
        self.data.as_ptr()
    }

    pub(super) fn ptr_mut(&mut self) -> *mut f64 {
        self.data.as_mut_ptr()
    }

    pub(super) fn ldi(&self) -> c_int {
        self.ld as c_int
    }

    /// Puts the sentinel into the triangle (without diagonal) that a routine reading only the
    /// `upper`/lower triangle must ignore.
    pub(super) fn poison_other_triangle(&mut self, upper: bool) {
        for j in 0..self.cols {
            for i in 0..self.rows {
                if (upper && i > j) || (!upper && i < j) {
                    self.set(i, j, SENTINEL);
                }
            }
        }
    }

    /// True if every position outside the matrix (padding rows, trailing slack) still holds
    /// the sentinel bit pattern.
    pub(super) fn padding_intact(&self) -> bool {
        self.data.iter().enumerate().all(|(p, &v)| {
            let (i, j) = (p % self.ld, p / self.ld);
            (i < self.rows && j < self.cols) || is_sentinel(v)
        })
    }

    /// Dense copy of the matrix as rows of `Vec`.
    pub(super) fn dense(&self) -> Vec<Vec<f64>> {
        (0..self.rows)
            .map(|i| (0..self.cols).map(|j| self.get(i, j)).collect())
            .collect()
    }

    /// The raw storage as bit patterns, to compare arrays holding NaN exactly.
    pub(super) fn bits(&self) -> Vec<u64> {
        self.data.iter().map(|x| x.to_bits()).collect()
    }
}

pub(super) fn matmul(a: &[Vec<f64>], b: &[Vec<f64>]) -> Vec<Vec<f64>> {
    matmul_n(a, b, b.first().map_or(0, |r| r.len()))
}

/// `a · b` for a `b` with `n` columns, stated explicitly so that an inner dimension of zero
/// (no rows in `b`) still gives an `m × n` zero matrix.
pub(super) fn matmul_n(a: &[Vec<f64>], b: &[Vec<f64>], n: usize) -> Vec<Vec<f64>> {
    let (m, k) = (a.len(), b.len());
    (0..m)
        .map(|i| {
            (0..n)
                .map(|j| (0..k).map(|p| a[i][p] * b[p][j]).sum())
                .collect()
        })
        .collect()
}

pub(super) fn transpose(a: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let n = a.first().map_or(0, |r| r.len());
    (0..n).map(|j| a.iter().map(|r| r[j]).collect()).collect()
}

pub(super) fn max_abs(a: &[Vec<f64>]) -> f64 {
    a.iter().flatten().fold(0.0, |m, &x| m.max(x.abs()))
}

pub(super) fn max_diff(a: &[Vec<f64>], b: &[Vec<f64>]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .flat_map(|(x, y)| {
            assert_eq!(x.len(), y.len());
            x.iter().zip(y).map(|(p, q)| (p - q).abs())
        })
        .fold(0.0, f64::max)
}

pub(super) fn identity(n: usize) -> Vec<Vec<f64>> {
    (0..n)
        .map(|i| (0..n).map(|j| if i == j { 1.0 } else { 0.0 }).collect())
        .collect()
}

/// Rounding tolerance for a computation with inner dimension `k` on entries of size `scale`.
pub(super) fn tol(k: usize, scale: f64) -> f64 {
    16.0 * f64::EPSILON * (k as f64 + 1.0) * scale.max(1.0)
}

/// Random symmetric positive definite `n × n` matrix `M Mᵀ + n I`, as full rows.
pub(super) fn spd(n: usize, rng: &mut Rng) -> Vec<Vec<f64>> {
    let m: Vec<Vec<f64>> = (0..n)
        .map(|_| (0..n).map(|_| rng.uniform()).collect())
        .collect();
    let mut a = matmul(&m, &transpose(&m));
    for i in 0..n {
        a[i][i] += n as f64;
    }
    a
}

/// Random symmetric matrix with entries in [-1, 1).
pub(super) fn sym_random(n: usize, rng: &mut Rng) -> Vec<Vec<f64>> {
    let mut a = vec![vec![0.0; n]; n];
    for j in 0..n {
        for i in 0..=j {
            let v = rng.uniform();
            a[i][j] = v;
            a[j][i] = v;
        }
    }
    a
}

/// Padded copy of a dense matrix.
pub(super) fn padded(a: &[Vec<f64>], pad: usize) -> Padded {
    let rows: Vec<&[f64]> = a.iter().map(|r| r.as_slice()).collect();
    let mut p = Padded::from_rows(&rows, pad);
    if a.is_empty() {
        p = Padded::filled(0, 0, pad, 0.0);
    }
    p
}

/// The symmetric `n × n` matrix `Q diag(lambda) Qᵀ` with the Householder reflector
/// `Q = I - (2/n) 1 1ᵀ` (orthogonal and symmetric: `Q² = I` because `1ᵀ1 = n`). Its eigenvalues
/// are exactly `lambda`; for n = 4 or 8 every entry of Q is a dyadic rational, so the matrix
/// is formed without rounding for small integer `lambda`.
pub(super) fn householder_sym(lambda: &[f64]) -> Vec<Vec<f64>> {
    let n = lambda.len();
    let q: Vec<Vec<f64>> = (0..n)
        .map(|i| {
            (0..n)
                .map(|j| if i == j { 1.0 } else { 0.0 } - 2.0 / n as f64)
                .collect()
        })
        .collect();
    let d: Vec<Vec<f64>> = (0..n)
        .map(|i| {
            (0..n)
                .map(|j| if i == j { lambda[i] } else { 0.0 })
                .collect()
        })
        .collect();
    matmul(&matmul(&q, &d), &q)
}

#[test]
fn panic_inside_a_lapack_body_becomes_an_info_code() {
    let mut info: c_int = 0;
    // SAFETY: `info` is a valid, writable c_int.
    unsafe {
        super::lapack_call("TEST", super::Sym::Dgesv, &mut info, || {
            panic!("deliberate test panic")
        })
    };
    assert_eq!(info, super::PANIC_INFO);
}

#[test]
fn panic_inside_a_blas_body_is_a_no_op() {
    let mut touched = false;
    super::blas_call("TEST", super::Sym::Dgemm, || {
        touched = true;
        panic!("deliberate test panic")
    });
    // Reaching this line at all is the property: the panic did not escape.
    assert!(touched);
}
