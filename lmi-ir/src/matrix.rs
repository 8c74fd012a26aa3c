//! The one dense matrix type of the toolkit: [`Matrix`], row-major `f64`, used for
//! parameter values and recovered quantities in the IR (`ir::DenseMatrix`), for the
//! elaborator's constants (`lmi_dsl::affine::Mat`) and in reports; with the few
//! operations every stage needs (products, transposes, inverse by partial pivoting).
//! The numerics of the controller checks (eigenvalues, norms) are lmi-control's, on
//! faer.

/// A dense matrix, row-major: entry (i, j) is `data[i * cols + j]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Matrix {
    pub rows: usize,
    pub cols: usize,
    pub data: Vec<f64>,
}

impl Matrix {
    pub fn zeros(rows: usize, cols: usize) -> Self {
        Matrix {
            rows,
            cols,
            data: vec![0.0; rows * cols],
        }
    }

    pub fn scalar(x: f64) -> Self {
        Matrix {
            rows: 1,
            cols: 1,
            data: vec![x],
        }
    }

    pub fn eye(n: usize) -> Self {
        let mut m = Matrix::zeros(n, n);
        for i in 0..n {
            m.data[i * n + i] = 1.0;
        }
        m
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

    pub fn get(&self, i: usize, j: usize) -> f64 {
        self.data[i * self.cols + j]
    }

    pub fn is_scalar(&self) -> bool {
        self.rows == 1 && self.cols == 1
    }

    pub fn shape(&self) -> (usize, usize) {
        (self.rows, self.cols)
    }

    pub fn transpose(&self) -> Matrix {
        Matrix::from_fn(self.cols, self.rows, |i, j| self.get(j, i))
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

    pub fn matmul(&self, other: &Matrix) -> Matrix {
        let mut out = Matrix::zeros(self.rows, other.cols);
        for i in 0..self.rows {
            for k in 0..self.cols {
                let a = self.get(i, k);
                if a == 0.0 {
                    continue;
                }
                for j in 0..other.cols {
                    out.data[i * other.cols + j] += a * other.get(k, j);
                }
            }
        }
        out
    }

    pub fn kron(&self, other: &Matrix) -> Matrix {
        let (r, c) = (self.rows * other.rows, self.cols * other.cols);
        Matrix::from_fn(r, c, |i, j| {
            self.get(i / other.rows, j / other.cols) * other.get(i % other.rows, j % other.cols)
        })
    }

    pub fn max_abs(&self) -> f64 {
        self.data.iter().fold(0.0, |m, x| m.max(x.abs()))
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
        assert_eq!(a.matmul(&p).data, [2.0, 1.0, 4.0, 3.0]);
        let inv = a.inverse().expect("regular");
        for (x, y) in inv.data.iter().zip([-2.0, 1.0, 1.5, -0.5]) {
            assert!((x - y).abs() < 1e-15, "{inv:?}");
        }
        assert_eq!(a.kron(&Matrix::eye(1)), a);
        assert_eq!(a.transpose().data, [1.0, 3.0, 2.0, 4.0]);
        assert!(Matrix::zeros(2, 2).inverse().is_none());
    }
}
