//! The one dense matrix type of the toolkit: [`Matrix`], row-major `f64`, used for
//! parameter values and recovered quantities in the IR (`ir::DenseMatrix`), for the
//! elaborator's constants (`lmi_dsl::affine::Mat`), in the controller checks
//! (`lmi-control`) and in reports; with the operations every stage needs: shape-checked
//! sums and products ([`ShapeError`]), transposes, blocks, and an inverse by partial
//! pivoting. The numerics of the controller checks (eigenvalues, singular values,
//! norms) are lmi-control's, on faer.

use std::fmt;

/// A dense matrix, row-major: entry (i, j) is `data[i * cols + j]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Matrix {
    pub rows: usize,
    pub cols: usize,
    pub data: Vec<f64>,
}

/// An operand of a matrix operation has the wrong shape.
#[derive(Clone, Debug, PartialEq)]
pub struct ShapeError {
    /// Which operand, e.g. `right factor of a product`.
    pub what: String,
    pub expected: String,
    pub found: String,
}

impl fmt::Display for ShapeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "shape of {}: expected {}, found {}",
            self.what, self.expected, self.found
        )
    }
}

impl std::error::Error for ShapeError {}

/// `rows`x`cols`, the way shapes appear in [`ShapeError`]s.
pub fn shape_str(rows: usize, cols: usize) -> String {
    format!("{rows}x{cols}")
}

impl Matrix {
    /// A matrix from row-major data; the length must be `rows * cols`.
    pub fn new(rows: usize, cols: usize, data: Vec<f64>) -> Result<Matrix, ShapeError> {
        if rows.checked_mul(cols) != Some(data.len()) {
            return Err(ShapeError {
                what: "matrix data".into(),
                expected: format!("{} entries for {}", rows * cols, shape_str(rows, cols)),
                found: format!("{} entries", data.len()),
            });
        }
        Ok(Matrix { rows, cols, data })
    }

    /// A matrix from its rows; all rows must have the same length.
    pub fn from_rows<R: AsRef<[f64]>>(rows: &[R]) -> Result<Matrix, ShapeError> {
        let cols = rows.first().map_or(0, |r| r.as_ref().len());
        let mut data = Vec::with_capacity(rows.len() * cols);
        for (i, r) in rows.iter().enumerate() {
            let r = r.as_ref();
            if r.len() != cols {
                return Err(ShapeError {
                    what: format!("row {i}"),
                    expected: format!("{cols} entries"),
                    found: format!("{} entries", r.len()),
                });
            }
            data.extend_from_slice(r);
        }
        Ok(Matrix {
            rows: rows.len(),
            cols,
            data,
        })
    }

    pub fn zeros(rows: usize, cols: usize) -> Matrix {
        Matrix {
            rows,
            cols,
            data: vec![0.0; rows * cols],
        }
    }

    pub fn eye(n: usize) -> Matrix {
        let mut m = Matrix::zeros(n, n);
        for i in 0..n {
            m.data[i * n + i] = 1.0;
        }
        m
    }

    /// A diagonal matrix with the given diagonal.
    pub fn diag(d: &[f64]) -> Matrix {
        let n = d.len();
        let mut m = Matrix::zeros(n, n);
        for (i, &x) in d.iter().enumerate() {
            m.data[i * n + i] = x;
        }
        m
    }

    /// Entry (i, j).
    ///
    /// # Panics
    /// When `i >= rows` or `j >= cols`.
    pub fn get(&self, i: usize, j: usize) -> f64 {
        assert!(i < self.rows && j < self.cols, "index out of bounds");
        self.data[i * self.cols + j]
    }

    /// Sets entry (i, j).
    ///
    /// # Panics
    /// When `i >= rows` or `j >= cols`.
    pub fn set(&mut self, i: usize, j: usize, v: f64) {
        assert!(i < self.rows && j < self.cols, "index out of bounds");
        self.data[i * self.cols + j] = v;
    }

    pub fn is_square(&self) -> bool {
        self.rows == self.cols
    }

    pub fn is_finite(&self) -> bool {
        self.data.iter().all(|x| x.is_finite())
    }

    pub fn transpose(&self) -> Matrix {
        let mut t = Matrix::zeros(self.cols, self.rows);
        for i in 0..self.rows {
            for j in 0..self.cols {
                t.data[j * self.rows + i] = self.data[i * self.cols + j];
            }
        }
        t
    }

    /// `self * other`; an error when the inner dimensions differ.
    pub fn matmul(&self, other: &Matrix) -> Result<Matrix, ShapeError> {
        if self.cols != other.rows {
            return Err(ShapeError {
                what: "right factor of a product".into(),
                expected: format!("{} rows", self.cols),
                found: shape_str(other.rows, other.cols),
            });
        }
        let mut out = Matrix::zeros(self.rows, other.cols);
        for i in 0..self.rows {
            for k in 0..self.cols {
                let a = self.data[i * self.cols + k];
                if a == 0.0 {
                    continue;
                }
                let row = &other.data[k * other.cols..(k + 1) * other.cols];
                let dst = &mut out.data[i * other.cols..(i + 1) * other.cols];
                for (d, &b) in dst.iter_mut().zip(row) {
                    *d += a * b;
                }
            }
        }
        Ok(out)
    }

    fn same_shape(&self, other: &Matrix, what: &str) -> Result<(), ShapeError> {
        if self.rows != other.rows || self.cols != other.cols {
            return Err(ShapeError {
                what: what.into(),
                expected: shape_str(self.rows, self.cols),
                found: shape_str(other.rows, other.cols),
            });
        }
        Ok(())
    }

    /// `self + other`; an error when the shapes differ.
    pub fn add(&self, other: &Matrix) -> Result<Matrix, ShapeError> {
        self.same_shape(other, "right operand of a sum")?;
        Ok(self.zip(other, |a, b| a + b))
    }

    /// `self - other`; an error when the shapes differ.
    pub fn sub(&self, other: &Matrix) -> Result<Matrix, ShapeError> {
        self.same_shape(other, "right operand of a difference")?;
        Ok(self.zip(other, |a, b| a - b))
    }

    pub fn scale(&self, s: f64) -> Matrix {
        Matrix {
            rows: self.rows,
            cols: self.cols,
            data: self.data.iter().map(|a| s * a).collect(),
        }
    }

    /// Largest absolute entry (0 for an empty matrix).
    pub fn max_abs(&self) -> f64 {
        self.data.iter().fold(0.0, |m, x| m.max(x.abs()))
    }

    /// Frobenius norm.
    pub fn norm_fro(&self) -> f64 {
        self.data.iter().map(|x| x * x).sum::<f64>().sqrt()
    }

    /// `(self + selfᵀ) / 2`; an error when not square.
    pub fn symmetric_part(&self) -> Result<Matrix, ShapeError> {
        if !self.is_square() {
            return Err(ShapeError {
                what: "matrix".into(),
                expected: "a square matrix".into(),
                found: shape_str(self.rows, self.cols),
            });
        }
        let t = self.transpose();
        Ok(self.add(&t)?.scale(0.5))
    }

    /// Largest `|self[i,j] - self[j,i]|`; `f64::INFINITY` for a non-square matrix.
    pub fn asymmetry(&self) -> f64 {
        if !self.is_square() {
            return f64::INFINITY;
        }
        let n = self.rows;
        let mut m: f64 = 0.0;
        for i in 0..n {
            for j in 0..i {
                m = m.max((self.data[i * n + j] - self.data[j * n + i]).abs());
            }
        }
        m
    }

    /// The submatrix of rows `r0..r0 + rows` and columns `c0..c0 + cols`.
    ///
    /// # Panics
    /// When the block exceeds the matrix.
    pub fn block(&self, r0: usize, c0: usize, rows: usize, cols: usize) -> Matrix {
        assert!(
            r0 + rows <= self.rows && c0 + cols <= self.cols,
            "block out of bounds"
        );
        let mut out = Matrix::zeros(rows, cols);
        for i in 0..rows {
            let src = (r0 + i) * self.cols + c0;
            out.data[i * cols..(i + 1) * cols].copy_from_slice(&self.data[src..src + cols]);
        }
        out
    }

    /// Assembles a block matrix from a grid of blocks (row of block rows); block
    /// heights must agree along each block row and widths along each block column.
    pub fn from_blocks(grid: &[&[&Matrix]]) -> Result<Matrix, ShapeError> {
        let Some(first) = grid.first() else {
            return Ok(Matrix::zeros(0, 0));
        };
        let widths: Vec<usize> = first.iter().map(|b| b.cols).collect();
        let heights: Vec<usize> = grid
            .iter()
            .map(|r| r.first().map_or(0, |b| b.rows))
            .collect();
        let rows: usize = heights.iter().sum();
        let cols: usize = widths.iter().sum();
        let mut out = Matrix::zeros(rows, cols);
        let mut r0 = 0;
        for (bi, brow) in grid.iter().enumerate() {
            if brow.len() != widths.len() {
                return Err(ShapeError {
                    what: format!("block row {bi}"),
                    expected: format!("{} blocks", widths.len()),
                    found: format!("{} blocks", brow.len()),
                });
            }
            let mut c0 = 0;
            for (bj, b) in brow.iter().enumerate() {
                if b.rows != heights[bi] || b.cols != widths[bj] {
                    return Err(ShapeError {
                        what: format!("block ({bi}, {bj})"),
                        expected: shape_str(heights[bi], widths[bj]),
                        found: shape_str(b.rows, b.cols),
                    });
                }
                for i in 0..b.rows {
                    let dst = (r0 + i) * cols + c0;
                    out.data[dst..dst + b.cols]
                        .copy_from_slice(&b.data[i * b.cols..(i + 1) * b.cols]);
                }
                c0 += widths[bj];
            }
            r0 += heights[bi];
        }
        Ok(out)
    }

    pub fn scalar(x: f64) -> Self {
        Matrix {
            rows: 1,
            cols: 1,
            data: vec![x],
        }
    }

    pub fn from_fn(rows: usize, cols: usize, f: impl Fn(usize, usize) -> f64) -> Self {
        let mut data = Vec::with_capacity(rows * cols);
        for i in 0..rows {
            for j in 0..cols {
                data.push(f(i, j));
            }
        }
        Matrix { rows, cols, data }
    }

    pub fn is_scalar(&self) -> bool {
        self.rows == 1 && self.cols == 1
    }

    pub fn shape(&self) -> (usize, usize) {
        (self.rows, self.cols)
    }

    pub fn map(&self, f: impl Fn(f64) -> f64) -> Matrix {
        Matrix {
            rows: self.rows,
            cols: self.cols,
            data: self.data.iter().map(|&x| f(x)).collect(),
        }
    }

    pub fn zip(&self, other: &Matrix, f: impl Fn(f64, f64) -> f64) -> Matrix {
        Matrix {
            rows: self.rows,
            cols: self.cols,
            data: self
                .data
                .iter()
                .zip(&other.data)
                .map(|(&a, &b)| f(a, b))
                .collect(),
        }
    }

    pub fn kron(&self, other: &Matrix) -> Matrix {
        let (r, c) = (self.rows * other.rows, self.cols * other.cols);
        Matrix::from_fn(r, c, |i, j| {
            self.get(i / other.rows, j / other.cols) * other.get(i % other.rows, j % other.cols)
        })
    }

    /// Inverse by LU with partial pivoting; `None` when the matrix is singular to
    /// working precision (a pivot below `n·ε·max|A|`).
    pub fn inverse(&self) -> Option<Matrix> {
        let n = self.rows;
        let mut a = self.clone();
        let mut inv = Matrix::eye(n);
        let scale = self.max_abs().max(f64::MIN_POSITIVE);
        for col in 0..n {
            let (piv, pval) = (col..n)
                .map(|r| (r, a.get(r, col).abs()))
                .fold((col, -1.0), |b, x| if x.1 > b.1 { x } else { b });
            if pval <= (n as f64) * f64::EPSILON * scale {
                return None;
            }
            if piv != col {
                for j in 0..n {
                    a.data.swap(piv * n + j, col * n + j);
                    inv.data.swap(piv * n + j, col * n + j);
                }
            }
            let d = a.get(col, col);
            for j in 0..n {
                a.data[col * n + j] /= d;
                inv.data[col * n + j] /= d;
            }
            for r in 0..n {
                if r == col {
                    continue;
                }
                let f = a.get(r, col);
                if f == 0.0 {
                    continue;
                }
                for j in 0..n {
                    a.data[r * n + j] -= f * a.data[col * n + j];
                    inv.data[r * n + j] -= f * inv.data[col * n + j];
                }
            }
        }
        Some(inv)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// By hand: [1, 2; 3, 4]·[0, 1; 1, 0] = [2, 1; 4, 3]; its inverse is
    /// [-2, 1; 1.5, -0.5]; kron with I₁ is itself; the transpose swaps 2 and 3.
    #[test]
    fn products_inverse_and_layout() {
        let a = Matrix::from_fn(2, 2, |i, j| (2 * i + j + 1) as f64);
        assert_eq!(a.data, [1.0, 2.0, 3.0, 4.0]);
        let p = Matrix::from_fn(2, 2, |i, j| if i != j { 1.0 } else { 0.0 });
        assert_eq!(a.matmul(&p).unwrap().data, [2.0, 1.0, 4.0, 3.0]);
        let inv = a.inverse().expect("regular");
        for (x, y) in inv.data.iter().zip([-2.0, 1.0, 1.5, -0.5]) {
            assert!((x - y).abs() < 1e-15, "{inv:?}");
        }
        assert_eq!(a.kron(&Matrix::eye(1)), a);
        assert_eq!(a.transpose().data, [1.0, 3.0, 2.0, 4.0]);
        assert!(Matrix::zeros(2, 2).inverse().is_none());
    }

    fn m(rows: &[&[f64]]) -> Matrix {
        Matrix::from_rows(rows).unwrap()
    }

    #[test]
    fn matrix_helpers() {
        let a = m(&[&[1.0, 2.0], &[3.0, 4.0]]);
        let b = m(&[&[0.0, 1.0], &[1.0, 0.0]]);
        assert_eq!(a.matmul(&b).unwrap(), m(&[&[2.0, 1.0], &[4.0, 3.0]]));
        assert_eq!(a.transpose(), m(&[&[1.0, 3.0], &[2.0, 4.0]]));
        let blk = Matrix::from_blocks(&[&[&a, &b], &[&b, &a]]).unwrap();
        assert_eq!(blk.rows, 4);
        assert_eq!(blk.block(2, 2, 2, 2), a);
        assert_eq!(blk.block(0, 2, 2, 2), b);
        assert!(a.matmul(&Matrix::zeros(3, 1)).is_err());
        assert!(Matrix::new(2, 2, vec![1.0]).is_err());
        assert!(Matrix::from_blocks(&[&[&a, &Matrix::zeros(3, 1)]]).is_err());
        assert_eq!(a.asymmetry(), 1.0);
    }
}
