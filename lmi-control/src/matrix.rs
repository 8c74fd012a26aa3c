//! matrix: the dense row-major [`Matrix`] of the crate, its error type [`NumError`],
//! the shape and finiteness checks shared by every routine, singular values and
//! 2-norm condition numbers.

use std::fmt;

use faer::{Mat, MatRef};
/// A dense real matrix, row-major: entry (i, j) is `data[i * cols + j]` (the layout
/// of the IR's `DenseMatrix`; the conversions live in the driver, `src/controller.rs`).
#[derive(Clone, Debug, PartialEq)]
pub struct Matrix {
    pub rows: usize,
    pub cols: usize,
    pub data: Vec<f64>,
}

/// Why a numerical routine of [`crate::systems`] or [`crate::synthesis`] produced
/// no result.
#[derive(Clone, Debug, PartialEq)]
pub enum NumError {
    /// An operand has the wrong shape.
    Shape {
        what: String,
        expected: String,
        found: String,
    },
    /// An operand has a NaN or infinite entry.
    NonFinite { what: String },
    /// A state matrix that must be Hurwitz has an eigenvalue with real part >= 0.
    NotHurwitz { spectral_abscissa: f64 },
    /// A matrix that must be invertible is singular to working precision.
    Singular {
        what: String,
        sigma_min: f64,
        sigma_max: f64,
    },
    /// A matrix (or scalar) that must be positive definite is not.
    NotPositiveDefinite { what: String, min_eig: f64 },
    /// faer's eigenvalue or singular value decomposition did not converge.
    Decomposition { what: String },
    /// An iteration stopped without meeting its tolerance.
    NoConvergence { what: String, iterations: usize },
    /// The final Hamiltonian test of [`hinf_norm`](crate::norms::hinf_norm) found imaginary-axis eigenvalues
    /// at `gamma` > `value`: the lower bound `value` is not certified.
    HinfUnconfirmed { value: f64, gamma: f64 },
}

impl fmt::Display for NumError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            NumError::Shape {
                what,
                expected,
                found,
            } => write!(f, "shape of {what}: expected {expected}, found {found}"),
            NumError::NonFinite { what } => write!(f, "{what} has a NaN or infinite entry"),
            NumError::NotHurwitz { spectral_abscissa } => write!(
                f,
                "state matrix is not Hurwitz: largest real part of an eigenvalue is {spectral_abscissa:e}"
            ),
            NumError::Singular {
                what,
                sigma_min,
                sigma_max,
            } => write!(
                f,
                "{what} is singular to working precision: smallest singular value {sigma_min:e}, largest {sigma_max:e}"
            ),
            NumError::NotPositiveDefinite { what, min_eig } => write!(
                f,
                "{what} is not positive definite: smallest eigenvalue {min_eig:e}"
            ),
            NumError::Decomposition { what } => {
                write!(f, "the decomposition of {what} did not converge")
            }
            NumError::NoConvergence { what, iterations } => {
                write!(f, "{what} did not converge in {iterations} iterations")
            }
            NumError::HinfUnconfirmed { value, gamma } => write!(
                f,
                "H-infinity norm {value:e} not confirmed: the Hamiltonian at gamma = {gamma:e} still has imaginary eigenvalues"
            ),
        }
    }
}

impl std::error::Error for NumError {}

pub(crate) fn shape_str(rows: usize, cols: usize) -> String {
    format!("{rows}x{cols}")
}

impl Matrix {
    /// A matrix from row-major data; the length must be `rows * cols`.
    pub fn new(rows: usize, cols: usize, data: Vec<f64>) -> Result<Matrix, NumError> {
        if rows.checked_mul(cols) != Some(data.len()) {
            return Err(NumError::Shape {
                what: "matrix data".into(),
                expected: format!("{} entries for {}", rows * cols, shape_str(rows, cols)),
                found: format!("{} entries", data.len()),
            });
        }
        Ok(Matrix { rows, cols, data })
    }

    /// A matrix from its rows; all rows must have the same length.
    pub fn from_rows<R: AsRef<[f64]>>(rows: &[R]) -> Result<Matrix, NumError> {
        let cols = rows.first().map_or(0, |r| r.as_ref().len());
        let mut data = Vec::with_capacity(rows.len() * cols);
        for (i, r) in rows.iter().enumerate() {
            let r = r.as_ref();
            if r.len() != cols {
                return Err(NumError::Shape {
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

    pub fn identity(n: usize) -> Matrix {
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
    pub fn matmul(&self, other: &Matrix) -> Result<Matrix, NumError> {
        if self.cols != other.rows {
            return Err(NumError::Shape {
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

    fn same_shape(&self, other: &Matrix, what: &str) -> Result<(), NumError> {
        if self.rows != other.rows || self.cols != other.cols {
            return Err(NumError::Shape {
                what: what.into(),
                expected: shape_str(self.rows, self.cols),
                found: shape_str(other.rows, other.cols),
            });
        }
        Ok(())
    }

    /// `self + other`; an error when the shapes differ.
    pub fn add(&self, other: &Matrix) -> Result<Matrix, NumError> {
        self.same_shape(other, "right operand of a sum")?;
        Ok(Matrix {
            rows: self.rows,
            cols: self.cols,
            data: self
                .data
                .iter()
                .zip(&other.data)
                .map(|(a, b)| a + b)
                .collect(),
        })
    }

    /// `self - other`; an error when the shapes differ.
    pub fn sub(&self, other: &Matrix) -> Result<Matrix, NumError> {
        self.same_shape(other, "right operand of a difference")?;
        Ok(Matrix {
            rows: self.rows,
            cols: self.cols,
            data: self
                .data
                .iter()
                .zip(&other.data)
                .map(|(a, b)| a - b)
                .collect(),
        })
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
    pub fn symmetric_part(&self) -> Result<Matrix, NumError> {
        require_square(self, "matrix")?;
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
    pub fn from_blocks(grid: &[&[&Matrix]]) -> Result<Matrix, NumError> {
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
                return Err(NumError::Shape {
                    what: format!("block row {bi}"),
                    expected: format!("{} blocks", widths.len()),
                    found: format!("{} blocks", brow.len()),
                });
            }
            let mut c0 = 0;
            for (bj, b) in brow.iter().enumerate() {
                if b.rows != heights[bi] || b.cols != widths[bj] {
                    return Err(NumError::Shape {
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

    pub(crate) fn to_faer(&self) -> Mat<f64> {
        Mat::from_fn(self.rows, self.cols, |i, j| self.data[i * self.cols + j])
    }

    pub(crate) fn from_faer(m: MatRef<'_, f64>) -> Matrix {
        let (rows, cols) = (m.nrows(), m.ncols());
        let mut data = Vec::with_capacity(rows * cols);
        for i in 0..rows {
            for j in 0..cols {
                data.push(m[(i, j)]);
            }
        }
        Matrix { rows, cols, data }
    }
}

pub(crate) fn require_square(m: &Matrix, what: &str) -> Result<usize, NumError> {
    if !m.is_square() {
        return Err(NumError::Shape {
            what: what.into(),
            expected: "a square matrix".into(),
            found: shape_str(m.rows, m.cols),
        });
    }
    Ok(m.rows)
}

pub(crate) fn require_shape(
    m: &Matrix,
    rows: usize,
    cols: usize,
    what: &str,
) -> Result<(), NumError> {
    if m.rows != rows || m.cols != cols {
        return Err(NumError::Shape {
            what: what.into(),
            expected: shape_str(rows, cols),
            found: shape_str(m.rows, m.cols),
        });
    }
    Ok(())
}

pub(crate) fn require_finite(m: &Matrix, what: &str) -> Result<(), NumError> {
    if !m.is_finite() {
        return Err(NumError::NonFinite { what: what.into() });
    }
    Ok(())
}

/// Singular values, largest first.
pub fn singular_values(m: &Matrix) -> Result<Vec<f64>, NumError> {
    require_finite(m, "M")?;
    if m.rows == 0 || m.cols == 0 {
        return Ok(Vec::new());
    }
    m.to_faer()
        .singular_values()
        .map_err(|_| NumError::Decomposition { what: "M".into() })
}

/// 2-norm condition number σ_max / σ_min (σ_min is the min(rows, cols)-th singular
/// value); `+∞` when σ_min = 0 and 1 for an empty matrix.
pub fn cond(m: &Matrix) -> Result<f64, NumError> {
    let s = singular_values(m)?;
    Ok(cond_from_sv(&s))
}

pub(crate) fn cond_from_sv(s: &[f64]) -> f64 {
    match (s.first(), s.last()) {
        (Some(&hi), Some(&lo)) if lo > 0.0 => hi / lo,
        (Some(_), Some(_)) => f64::INFINITY,
        _ => 1.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
