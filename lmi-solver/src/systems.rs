//! systems: state-space analysis in original coordinates, independent of the LMIs.
//!
//! Stage: after the solve and the controller recovery ([`crate::synthesis`]), the
//! closed loop is checked by classical numerical methods that never look at the LMI
//! certificates: eigenvalues and LMI-region margins, the H∞ norm by the
//! Bruinsma-Steinbuch Hamiltonian iteration, the H2 norm from a Lyapunov equation,
//! the smallest eigenvalue of a symmetric matrix and 2-norm condition numbers.
//! Input: dense row-major [`Matrix`] values (from `lmi_dsl::ir::DenseMatrix` or
//! built directly). Output: plain numbers and small result structs; every failure
//! (wrong shape, non-finite entry, non-Hurwitz state matrix, failed decomposition)
//! is a [`NumError`], never a panic. Invariant: the same input gives the same output
//! bits (no randomness; results are sorted where an order is not implied).
//!
//! faer 0.21 does the dense linear algebra; its types stay inside this crate.

use std::fmt;

use faer::linalg::solvers::{DenseSolveCore, Solve};
use faer::{Mat, MatRef, Side, c64};

/// A dense real matrix, row-major: entry (i, j) is `data[i * cols + j]` (the layout
/// of `lmi_dsl::ir::DenseMatrix`).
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
    /// The final Hamiltonian test of [`hinf_norm`] found imaginary-axis eigenvalues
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

fn shape_str(rows: usize, cols: usize) -> String {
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

impl TryFrom<&lmi_dsl::ir::DenseMatrix> for Matrix {
    type Error = NumError;

    fn try_from(m: &lmi_dsl::ir::DenseMatrix) -> Result<Matrix, NumError> {
        Matrix::new(m.rows, m.cols, m.data.clone())
    }
}

impl From<&Matrix> for lmi_dsl::ir::DenseMatrix {
    fn from(m: &Matrix) -> lmi_dsl::ir::DenseMatrix {
        lmi_dsl::ir::DenseMatrix {
            rows: m.rows,
            cols: m.cols,
            data: m.data.clone(),
        }
    }
}

impl From<Matrix> for lmi_dsl::ir::DenseMatrix {
    fn from(m: Matrix) -> lmi_dsl::ir::DenseMatrix {
        lmi_dsl::ir::DenseMatrix {
            rows: m.rows,
            cols: m.cols,
            data: m.data,
        }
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

/// Eigenvalues of a square matrix as `(re, im)`, sorted by real part, then by
/// imaginary part (a conjugate pair appears as `(x, -y)`, `(x, y)`).
pub fn eigenvalues(a: &Matrix) -> Result<Vec<(f64, f64)>, NumError> {
    require_square(a, "A")?;
    require_finite(a, "A")?;
    let mut ev = eig_faer(&a.to_faer(), "A")?;
    sort_eigs(&mut ev);
    Ok(ev)
}

fn eig_faer(a: &Mat<f64>, what: &str) -> Result<Vec<(f64, f64)>, NumError> {
    if a.nrows() == 0 {
        return Ok(Vec::new());
    }
    let ev = a
        .as_ref()
        .eigenvalues_from_real()
        .map_err(|_| NumError::Decomposition { what: what.into() })?;
    Ok(ev.iter().map(|z| (z.re, z.im)).collect())
}

fn sort_eigs(ev: &mut [(f64, f64)]) {
    ev.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.total_cmp(&y.1)));
}

/// Largest real part of an eigenvalue of `a` (−∞ for a 0x0 matrix).
pub fn spectral_abscissa(a: &Matrix) -> Result<f64, NumError> {
    Ok(eigenvalues(a)?
        .iter()
        .fold(f64::NEG_INFINITY, |m, e| m.max(e.0)))
}

/// Smallest eigenvalue of the symmetric part `(M + Mᵀ)/2` of a square matrix (faer's
/// self-adjoint eigenvalue solver); `+∞` for a 0x0 matrix.
pub fn min_eig_sym(m: &Matrix) -> Result<f64, NumError> {
    require_square(m, "M")?;
    require_finite(m, "M")?;
    if m.rows == 0 {
        return Ok(f64::INFINITY);
    }
    let s = m.symmetric_part()?.to_faer();
    let ev = s
        .self_adjoint_eigenvalues(Side::Lower)
        .map_err(|_| NumError::Decomposition {
            what: "symmetric matrix".into(),
        })?;
    Ok(ev[0])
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

/// Shape checks for a state-space system (A, B, C, D) or (A, B, C) when `d` is
/// `None`; returns (n, nu, ny).
fn check_system(
    a: &Matrix,
    b: &Matrix,
    c: &Matrix,
    d: Option<&Matrix>,
) -> Result<(usize, usize, usize), NumError> {
    let n = require_square(a, "A")?;
    if b.rows != n {
        return Err(NumError::Shape {
            what: "B".into(),
            expected: format!("{n} rows (as A)"),
            found: shape_str(b.rows, b.cols),
        });
    }
    if c.cols != n {
        return Err(NumError::Shape {
            what: "C".into(),
            expected: format!("{n} columns (as A)"),
            found: shape_str(c.rows, c.cols),
        });
    }
    let (nu, ny) = (b.cols, c.rows);
    require_finite(a, "A")?;
    require_finite(b, "B")?;
    require_finite(c, "C")?;
    if let Some(d) = d {
        require_shape(d, ny, nu, "D")?;
        require_finite(d, "D")?;
    }
    Ok((n, nu, ny))
}

fn require_hurwitz(a: &Mat<f64>) -> Result<Vec<(f64, f64)>, NumError> {
    let ev = eig_faer(a, "A")?;
    let abscissa = ev.iter().fold(f64::NEG_INFINITY, |m, e| m.max(e.0));
    // A pole on the axis (or right of it) makes both norms infinite.
    if abscissa >= 0.0 {
        return Err(NumError::NotHurwitz {
            spectral_abscissa: abscissa,
        });
    }
    Ok(ev)
}

/// Frequency response G(jω) = C (jωI − A)⁻¹ B + D of a real system, complex.
fn freq_response_faer(
    a: &Mat<f64>,
    b: &Mat<f64>,
    c: &Mat<f64>,
    d: &Mat<f64>,
    omega: f64,
) -> Result<Mat<c64>, NumError> {
    let n = a.nrows();
    let (ny, nu) = (d.nrows(), d.ncols());
    let dc = Mat::<c64>::from_fn(ny, nu, |i, j| c64::new(d[(i, j)], 0.0));
    if n == 0 {
        return Ok(dc);
    }
    let m = Mat::<c64>::from_fn(n, n, |i, j| {
        c64::new(-a[(i, j)], if i == j { omega } else { 0.0 })
    });
    let bc = Mat::<c64>::from_fn(n, nu, |i, j| c64::new(b[(i, j)], 0.0));
    let cc = Mat::<c64>::from_fn(ny, n, |i, j| c64::new(c[(i, j)], 0.0));
    let x = m.partial_piv_lu().solve(&bc);
    let g = &cc * &x + &dc;
    for j in 0..nu {
        for i in 0..ny {
            let z = g[(i, j)];
            if !(z.re.is_finite() && z.im.is_finite()) {
                return Err(NumError::Singular {
                    what: format!("jωI − A at ω = {omega:e}"),
                    sigma_min: 0.0,
                    sigma_max: f64::NAN,
                });
            }
        }
    }
    Ok(g)
}

fn sigma_max_faer(
    a: &Mat<f64>,
    b: &Mat<f64>,
    c: &Mat<f64>,
    d: &Mat<f64>,
    omega: f64,
) -> Result<f64, NumError> {
    if d.nrows() == 0 || d.ncols() == 0 {
        return Ok(0.0);
    }
    let g = freq_response_faer(a, b, c, d, omega)?;
    let s = g.singular_values().map_err(|_| NumError::Decomposition {
        what: format!("G(jω) at ω = {omega:e}"),
    })?;
    Ok(s[0])
}

/// The frequency response G(jω) = C (jωI − A)⁻¹ B + D as (real part, imaginary
/// part), each ny x nu. A need not be Hurwitz; jωI − A must be invertible.
pub fn freq_response(
    a: &Matrix,
    b: &Matrix,
    c: &Matrix,
    d: &Matrix,
    omega: f64,
) -> Result<(Matrix, Matrix), NumError> {
    check_system(a, b, c, Some(d))?;
    let g = freq_response_faer(
        &a.to_faer(),
        &b.to_faer(),
        &c.to_faer(),
        &d.to_faer(),
        omega,
    )?;
    let re = Mat::<f64>::from_fn(g.nrows(), g.ncols(), |i, j| g[(i, j)].re);
    let im = Mat::<f64>::from_fn(g.nrows(), g.ncols(), |i, j| g[(i, j)].im);
    Ok((
        Matrix::from_faer(re.as_ref()),
        Matrix::from_faer(im.as_ref()),
    ))
}

/// Largest singular value of G(jω) (0 when G has no inputs or no outputs).
pub fn sigma_max_at(
    a: &Matrix,
    b: &Matrix,
    c: &Matrix,
    d: &Matrix,
    omega: f64,
) -> Result<f64, NumError> {
    check_system(a, b, c, Some(d))?;
    sigma_max_faer(
        &a.to_faer(),
        &b.to_faer(),
        &c.to_faer(),
        &d.to_faer(),
        omega,
    )
}

/// The result of [`hinf_norm`].
#[derive(Clone, Debug, PartialEq)]
pub struct HinfNorm {
    /// ‖G‖∞: the largest σ_max(G(jω)) found, a value attained at `peak_frequency`,
    /// hence a lower bound, within relative 1e-10 of the norm (see `upper_bound`).
    pub value: f64,
    /// ω (rad/s, ≥ 0) where `value` is attained; `f64::INFINITY` when the supremum
    /// is σ_max(D), approached as ω → ∞.
    pub peak_frequency: f64,
    /// A γ > `value` at which the Hamiltonian H(γ) has no imaginary-axis
    /// eigenvalue, so ‖G‖∞ < γ: `value ≤ ‖G‖∞ < upper_bound`.
    pub upper_bound: f64,
    /// Hamiltonian eigenvalue problems solved in the iteration (the final check
    /// not counted).
    pub iterations: usize,
    pub method: &'static str,
}

/// The relative gap at which the H∞ iteration stops: it tests γ = (1 + HINF_REL_TOL)·γ_lb.
pub const HINF_REL_TOL: f64 = 1e-10;
/// The relative margins of the final Hamiltonian check in [`hinf_norm`], tightest
/// first.
pub const HINF_CHECK_LEVELS: [f64; 3] = [1e-8, 1e-7, 1e-6];
/// An eigenvalue λ of H(γ) counts as imaginary when
/// |Re λ| ≤ IMAG_REL_TOL·|λ| + IMAG_ABS_TOL·‖H‖_F.
pub const IMAG_REL_TOL: f64 = 1e-8;
pub const IMAG_ABS_TOL: f64 = 1e-13;
const HINF_MAX_ITER: usize = 100;

/// The Hamiltonian of Bruinsma & Steinbuch (1990), Eq. (3), for γ > σ_max(D):
///
/// ```text
/// R = DᵀD − γ²I,  S = DDᵀ − γ²I,  F = A − B R⁻¹ Dᵀ C,
/// H(γ) = [ F            −γ B R⁻¹ Bᵀ ]
///        [ γ Cᵀ S⁻¹ C   −Fᵀ         ]
/// ```
///
/// γ is a singular value of G(jω) iff jω is an eigenvalue of H(γ) (Boyd,
/// Balakrishnan & Kabamba 1989, Thm. 1; for D = 0 this is
/// `[A, BBᵀ/γ; −CᵀC/γ, −Aᵀ]`). The off-diagonal blocks are symmetrized so the
/// matrix is exactly Hamiltonian in floating point.
fn hamiltonian(
    a: &Mat<f64>,
    b: &Mat<f64>,
    c: &Mat<f64>,
    d: &Mat<f64>,
    gamma: f64,
) -> Result<Mat<f64>, NumError> {
    let n = a.nrows();
    let (ny, nu) = (d.nrows(), d.ncols());
    let g2 = gamma * gamma;
    let dt = d.transpose().to_owned();
    let mut r = &dt * d;
    for i in 0..nu {
        r[(i, i)] -= g2;
    }
    let mut s = d * &dt;
    for i in 0..ny {
        s[(i, i)] -= g2;
    }
    let lu_r = r.partial_piv_lu();
    let rinv_dtc = lu_r.solve(&dt * c);
    let rinv_bt = lu_r.solve(b.transpose().to_owned());
    let sinv_c = s.partial_piv_lu().solve(c);
    let f = a - b * &rinv_dtc;
    let h12 = b * &rinv_bt;
    let h21 = c.transpose() * &sinv_c;
    let mut h = Mat::<f64>::zeros(2 * n, 2 * n);
    for i in 0..n {
        for j in 0..n {
            h[(i, j)] = f[(i, j)];
            h[(n + i, n + j)] = -f[(j, i)];
            h[(i, n + j)] = -gamma * 0.5 * (h12[(i, j)] + h12[(j, i)]);
            h[(n + i, j)] = gamma * 0.5 * (h21[(i, j)] + h21[(j, i)]);
        }
    }
    for j in 0..2 * n {
        for i in 0..2 * n {
            if !h[(i, j)].is_finite() {
                return Err(NumError::Singular {
                    what: format!("DᵀD − γ²I or DDᵀ − γ²I at γ = {gamma:e}"),
                    sigma_min: 0.0,
                    sigma_max: g2,
                });
            }
        }
    }
    Ok(h)
}

/// Imaginary parts of the eigenvalues of H counted as imaginary-axis eigenvalues,
/// sorted ascending (both signs: the set is symmetric about 0).
fn imaginary_frequencies(h: &Mat<f64>) -> Result<Vec<f64>, NumError> {
    let mut fro = 0.0;
    for j in 0..h.ncols() {
        for i in 0..h.nrows() {
            fro += h[(i, j)] * h[(i, j)];
        }
    }
    let fro = f64::sqrt(fro);
    let ev = eig_faer(h, "the Hamiltonian H(γ)")?;
    let mut w: Vec<f64> = ev
        .iter()
        .filter(|(re, im)| re.abs() <= IMAG_REL_TOL * re.hypot(*im) + IMAG_ABS_TOL * fro)
        .map(|&(_, im)| im)
        .collect();
    w.sort_by(f64::total_cmp);
    Ok(w)
}

/// Diagonal similarity balancing of A (Parlett & Reinsch 1969, as LAPACK's dgebal
/// without permutation): T = diag(2^kᵢ) with T⁻¹AT having rows and columns of similar
/// norms. Applied as (T⁻¹AT, T⁻¹B, CT) it leaves the transfer function unchanged and
/// makes the eigenvalues of stiff closed loops (controller poles at -1e7 beside
/// plant poles at -1) accurate enough for the imaginary-axis test of [`hinf_norm`].
fn balance(a: &Mat<f64>, b: &Mat<f64>, c: &Mat<f64>) -> (Mat<f64>, Mat<f64>, Mat<f64>) {
    let n = a.nrows();
    let mut a = a.clone();
    let mut t = vec![1.0f64; n];
    for _ in 0..100 {
        let mut converged = true;
        for i in 0..n {
            let (mut rn, mut cn) = (0.0f64, 0.0f64);
            for j in 0..n {
                if j != i {
                    cn += a[(j, i)].abs();
                    rn += a[(i, j)].abs();
                }
            }
            if rn == 0.0 || cn == 0.0 {
                continue;
            }
            let mut f = 1.0;
            let (mut cs, mut rs) = (cn, rn);
            while cs < rs / 2.0 {
                cs *= 2.0;
                rs /= 2.0;
                f *= 2.0;
            }
            while cs >= rs * 2.0 {
                cs /= 2.0;
                rs *= 2.0;
                f /= 2.0;
            }
            if (cs + rs) < 0.95 * (cn + rn) {
                converged = false;
                t[i] *= f;
                for j in 0..n {
                    a[(i, j)] /= f;
                    a[(j, i)] *= f;
                }
            }
        }
        if converged {
            break;
        }
    }
    let bb = Mat::<f64>::from_fn(b.nrows(), b.ncols(), |i, j| b[(i, j)] / t[i]);
    let cc = Mat::<f64>::from_fn(c.nrows(), c.ncols(), |i, j| c[(i, j)] * t[j]);
    (a, bb, cc)
}

/// Keeps the detected imaginary-axis frequencies at which γ really is a singular value
/// of G(jω) (to relative 1e-6): jω is an eigenvalue of H(γ) exactly when it is, so a
/// detection without such a singular value is a rounding artefact of the eigenvalue
/// test (seen on stiff closed loops).
fn confirmed_frequencies(
    a: &Mat<f64>,
    b: &Mat<f64>,
    c: &Mat<f64>,
    d: &Mat<f64>,
    gamma: f64,
    w: Vec<f64>,
) -> Result<Vec<f64>, NumError> {
    let mut out = Vec::new();
    for x in w {
        let g = freq_response_faer(a, b, c, d, x.abs())?;
        let s = g.singular_values().map_err(|_| NumError::Decomposition {
            what: format!("G(jω) at ω = {x:e}"),
        })?;
        if s.iter().any(|&si| (si - gamma).abs() <= 1e-6 * gamma) {
            out.push(x);
        }
    }
    Ok(out)
}

/// The H∞ norm ‖G‖∞ = sup_ω σ_max(G(jω)) of G(s) = C (sI − A)⁻¹ B + D, A Hurwitz.
///
/// Method: the two-step iteration of Bruinsma & Steinbuch (1990), "A fast algorithm
/// to compute the H∞-norm of a transfer function matrix" (Systems & Control Letters
/// 14), a quadratically convergent refinement of Boyd, Balakrishnan & Kabamba (1989):
/// 1. Lower bound γ_lb = max of σ_max(D) (ω = ∞), σ_max(G(0)) and σ_max(G(jω)) at
///    ω = |Im λᵢ| and ω = |λᵢ| for every pole λᵢ.
/// 2. γ = (1 + 1e-10)·γ_lb; compute the eigenvalues of the Hamiltonian H(γ) (see the
///    formula below). If none is on the imaginary axis (relative test
///    |Re λ| ≤ 1e-8·|λ| + 1e-13·‖H‖_F), ‖G‖∞ < γ: stop. Otherwise its imaginary
///    eigenvalues jω₁ < … < jω_k bound the frequency intervals where some singular
///    value exceeds γ; set γ_lb to the largest σ_max(G(jω)) over the ωᵢ and the
///    midpoints (ωᵢ + ωᵢ₊₁)/2, and repeat.
/// 3. Confirm: H(γ_lb·(1 + ε)) has no imaginary eigenvalue for ε = 1e-8, else 1e-7,
///    else 1e-6 (else [`NumError::HinfUnconfirmed`]); the certified upper bound
///    γ_lb·(1 + ε) is reported with the norm.
///
/// The system is first balanced by a diagonal similarity (see `balance`), and an
/// eigenvalue detected on the axis at jω counts only when γ is a singular value of
/// G(jω) to relative 1e-6 (see `confirmed_frequencies`): both guard the test against
/// the rounding errors of stiff closed loops.
///
/// ```text
/// R = DᵀD − γ²I,  S = DDᵀ − γ²I,
/// H(γ) = [ A − B R⁻¹ Dᵀ C     −γ B R⁻¹ Bᵀ           ]
///        [ γ Cᵀ S⁻¹ C         −(A − B R⁻¹ Dᵀ C)ᵀ    ]
/// ```
///
/// σ_max(G(jω)) is computed in complex arithmetic (faer `c64`): an LU solve of
/// (jωI − A) X = B, then the singular values of C X + D.
///
/// Errors: shapes, non-finite data, [`NumError::NotHurwitz`] when some pole has
/// Re λ ≥ 0 (the norm is then infinite), failed decompositions, and the final check.
/// Limitation: a pole pair with damping below about 1e-8 cannot be told apart from
/// the imaginary axis by the eigenvalue test. Cost: O(n³) per iteration (a 2n x 2n
/// nonsymmetric eigenvalue problem); typically 3-6 iterations.
pub fn hinf_norm(a: &Matrix, b: &Matrix, c: &Matrix, d: &Matrix) -> Result<HinfNorm, NumError> {
    let (_, nu, ny) = check_system(a, b, c, Some(d))?;
    const METHOD: &str = "Bruinsma-Steinbuch two-step Hamiltonian iteration";
    let (af, bf, cf, df) = (a.to_faer(), b.to_faer(), c.to_faer(), d.to_faer());
    let poles = require_hurwitz(&af)?;
    let (af, bf, cf) = balance(&af, &bf, &cf);
    if nu == 0 || ny == 0 {
        return Ok(HinfNorm {
            value: 0.0,
            peak_frequency: 0.0,
            upper_bound: 0.0,
            iterations: 0,
            method: METHOD,
        });
    }
    let sigma = |w: f64| sigma_max_faer(&af, &bf, &cf, &df, w);

    // Step 1: the lower bound. σ_max(D) is the value at ω = ∞.
    let mut lb = sigma_max_faer(
        &Mat::zeros(0, 0),
        &Mat::zeros(0, nu),
        &Mat::zeros(ny, 0),
        &df,
        0.0,
    )?;
    let mut peak = f64::INFINITY;
    let mut cand: Vec<f64> = vec![0.0];
    for &(re, im) in &poles {
        cand.push(im.abs());
        cand.push(re.hypot(im));
    }
    cand.sort_by(f64::total_cmp);
    cand.dedup();
    for &w in &cand {
        let s = sigma(w)?;
        if s > lb {
            lb = s;
            peak = w;
        }
    }
    if poles.is_empty() {
        // A static gain: every frequency attains σ_max(D).
        peak = 0.0;
    }
    if lb == 0.0 {
        // G vanishes at every sampled frequency: B or C is zero in practice.
        return Ok(HinfNorm {
            value: 0.0,
            peak_frequency: 0.0,
            upper_bound: 0.0,
            iterations: 0,
            method: METHOD,
        });
    }

    // Step 2: the two-step iteration.
    let mut upper = f64::INFINITY;
    let mut iterations = 0;
    loop {
        if iterations >= HINF_MAX_ITER {
            return Err(NumError::NoConvergence {
                what: "the H-infinity iteration".into(),
                iterations,
            });
        }
        iterations += 1;
        let gamma = lb * (1.0 + HINF_REL_TOL);
        let w = imaginary_frequencies(&hamiltonian(&af, &bf, &cf, &df, gamma)?)?;
        let w = confirmed_frequencies(&af, &bf, &cf, &df, gamma, w)?;
        if w.is_empty() {
            upper = gamma;
            break;
        }
        // The endpoints themselves have σ_max ≥ γ in exact arithmetic, so the
        // bound grows by at least the tolerance unless the detection was spurious.
        let mut pts: Vec<f64> = w.iter().map(|x| x.abs()).collect();
        pts.extend(w.windows(2).map(|p| (0.5 * (p[0] + p[1])).abs()));
        pts.sort_by(f64::total_cmp);
        pts.dedup();
        let mut best = f64::NEG_INFINITY;
        let mut best_w = 0.0;
        for &x in &pts {
            let s = sigma(x)?;
            if s > best {
                best = s;
                best_w = x;
            }
        }
        if best > lb {
            lb = best;
            peak = best_w;
        }
        if best < gamma {
            // The eigenvalue test and the frequency evaluation disagree at this
            // precision: the final check decides.
            break;
        }
    }

    // Step 3: the certificate, at γ_lb·(1 + 1e-8), else at the looser levels of
    // HINF_CHECK_LEVELS (on stiff closed loops the Hamiltonian's eigenvalues near the
    // axis carry rounding errors above 1e-8 relative; the upper bound then says how
    // tight the certificate is).
    let mut gamma_c = f64::NAN;
    for rel in HINF_CHECK_LEVELS {
        let g = lb * (1.0 + rel);
        let detected = imaginary_frequencies(&hamiltonian(&af, &bf, &cf, &df, g)?)?;
        if confirmed_frequencies(&af, &bf, &cf, &df, g, detected)?.is_empty() {
            gamma_c = g;
            break;
        }
    }
    if gamma_c.is_nan() {
        return Err(NumError::HinfUnconfirmed {
            value: lb,
            gamma: lb * (1.0 + HINF_CHECK_LEVELS[HINF_CHECK_LEVELS.len() - 1]),
        });
    }
    Ok(HinfNorm {
        value: lb,
        peak_frequency: peak,
        upper_bound: upper.min(gamma_c),
        iterations,
        method: METHOD,
    })
}

/// The largest state dimension for which [`lyapunov`] uses the Kronecker form.
pub const LYAP_KRONECKER_MAX: usize = 40;
const SIGN_MAX_ITER: usize = 100;

/// Solves A X + X Aᵀ + Q = 0 for X (A Hurwitz, Q symmetric); X is symmetrized.
///
/// n ≤ [`LYAP_KRONECKER_MAX`] (40): the Kronecker form (I ⊗ A + A ⊗ I) vec(X) =
/// −vec(Q), an n² x n² dense LU (cost ⅔n⁶ flops, 2.7e9 and 20 MB at n = 40).
/// Larger n: the matrix sign function iteration with determinant scaling (Roberts
/// 1971; Benner & Quintana-Ortí 1999): A₀ = A, Q₀ = Q,
/// A_{k+1} = (c A_k + (c A_k)⁻¹)/2, Q_{k+1} = (c Q_k + A_k⁻¹ Q_k A_k⁻ᵀ / c)/2,
/// c = |det A_k|^{−1/n}; A_k → −I and X = lim Q_k / 2 (O(n³) per step, ~10 steps).
pub fn lyapunov(a: &Matrix, q: &Matrix) -> Result<Matrix, NumError> {
    let n = require_square(a, "A")?;
    require_shape(q, n, n, "Q")?;
    require_finite(a, "A")?;
    require_finite(q, "Q")?;
    require_hurwitz(&a.to_faer())?;
    let x = if n <= LYAP_KRONECKER_MAX {
        lyap_kronecker(a, q)
    } else {
        lyap_sign(a, q)?
    };
    require_finite(&x, "the Lyapunov solution")?;
    x.symmetric_part()
}

pub(crate) fn lyap_kronecker(a: &Matrix, q: &Matrix) -> Matrix {
    let n = a.rows;
    let nn = n * n;
    // Unknown X[i, j] sits at i*n + j; equation (i, j) reads
    // Σ_l A[i,l] X[l,j] + Σ_l X[i,l] A[j,l] = −Q[i,j].
    let mut k = Mat::<f64>::zeros(nn, nn);
    for i in 0..n {
        for j in 0..n {
            let row = i * n + j;
            for l in 0..n {
                k[(row, l * n + j)] += a.get(i, l);
                k[(row, i * n + l)] += a.get(j, l);
            }
        }
    }
    let rhs = Mat::<f64>::from_fn(nn, 1, |r, _| -q.data[r]);
    let x = k.partial_piv_lu().solve(&rhs);
    Matrix::new(n, n, (0..nn).map(|r| x[(r, 0)]).collect()).expect("n*n entries")
}

pub(crate) fn lyap_sign(a: &Matrix, q: &Matrix) -> Result<Matrix, NumError> {
    let n = a.rows;
    let mut ak = a.to_faer();
    let mut qk = q.to_faer();
    let id = Mat::<f64>::identity(n, n);
    let mut scaled = true;
    for _ in 0..SIGN_MAX_ITER {
        let lu = ak.partial_piv_lu();
        let inv = lu.inverse();
        // Scale while far from convergence; unscaled steps near the end keep the
        // quadratic convergence clean.
        let dist = (&ak + &id).norm_l2();
        let c = if scaled && dist > 1e-2 {
            let u = lu.U();
            let logdet: f64 = (0..n).map(|i| u[(i, i)].abs().ln()).sum();
            (-logdet / n as f64).exp()
        } else {
            scaled = false;
            1.0
        };
        let next_a = 0.5 * (c * &ak + (1.0 / c) * &inv);
        let next_q = 0.5 * (c * &qk + (1.0 / c) * (&inv * &qk * inv.transpose()));
        let change = (&next_a - &ak).norm_l2();
        let size = next_a.norm_l2();
        ak = next_a;
        qk = next_q;
        if !size.is_finite() {
            break;
        }
        if change <= 1e-13 * size && !scaled {
            let x = 0.5 * &qk;
            return Ok(Matrix::from_faer(x.as_ref()));
        }
        if change <= 1e-10 * size {
            scaled = false;
        }
    }
    Err(NumError::NoConvergence {
        what: "the matrix sign function iteration for the Lyapunov equation".into(),
        iterations: SIGN_MAX_ITER,
    })
}

/// The controllability Gramian W of (A, B): A W + W Aᵀ + B Bᵀ = 0 (A Hurwitz).
pub fn controllability_gramian(a: &Matrix, b: &Matrix) -> Result<Matrix, NumError> {
    let n = require_square(a, "A")?;
    if b.rows != n {
        return Err(NumError::Shape {
            what: "B".into(),
            expected: format!("{n} rows (as A)"),
            found: shape_str(b.rows, b.cols),
        });
    }
    require_finite(b, "B")?;
    lyapunov(a, &b.matmul(&b.transpose())?)
}

/// The H2 norm of the strictly proper G(s) = C (sI − A)⁻¹ B, A Hurwitz:
/// ‖G‖₂² = tr(C W Cᵀ) with W the controllability Gramian ([`controllability_gramian`],
/// [`lyapunov`] for the method and its cost). A nonzero feedthrough D would make the
/// norm infinite, which is why this function takes none.
pub fn h2_norm(a: &Matrix, b: &Matrix, c: &Matrix) -> Result<f64, NumError> {
    check_system(a, b, c, None)?;
    let w = controllability_gramian(a, b)?;
    let cwct = c.matmul(&w)?.matmul(&c.transpose())?;
    let tr: f64 = (0..cwct.rows).map(|i| cwct.get(i, i)).sum();
    // The trace of a PSD matrix is ≥ 0; a tiny negative value is rounding.
    Ok(tr.max(0.0).sqrt())
}

/// An eigenvalue region of the toolkit's prelude (`disk`, `halfplane`, `sector`,
/// `strip`), with the parameters of the prelude templates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Region {
    /// |λ − center| < radius (center on the real axis).
    Disk { center: f64, radius: f64 },
    /// Re λ < −alpha.
    HalfPlane { alpha: f64 },
    /// |Im λ| < −Re λ · tan θ: the sector of half-angle θ ∈ (0, π/2) around the
    /// negative real axis (damping ratio > cos θ).
    Sector { theta: f64 },
    /// left < Re λ < right.
    Strip { left: f64, right: f64 },
}

impl Region {
    /// Signed margin of λ = re + j·im: positive inside, negative outside, zero on
    /// the boundary (see the free functions for each region's definition).
    pub fn margin(&self, re: f64, im: f64) -> f64 {
        match *self {
            Region::Disk { center, radius } => disk_margin(re, im, center, radius),
            Region::HalfPlane { alpha } => halfplane_margin(re, im, alpha),
            Region::Sector { theta } => sector_margin(re, im, theta),
            Region::Strip { left, right } => strip_margin(re, im, left, right),
        }
    }

    /// The smallest margin over a set of eigenvalues (`+∞` for an empty set).
    pub fn min_margin(&self, eigs: &[(f64, f64)]) -> f64 {
        eigs.iter()
            .map(|&(re, im)| self.margin(re, im))
            .fold(f64::INFINITY, f64::min)
    }
}

/// r − |λ − c|: the distance from λ to the circle, positive inside the disk.
pub fn disk_margin(re: f64, im: f64, center: f64, radius: f64) -> f64 {
    radius - (re - center).hypot(im)
}

/// −α − Re λ: the distance from λ to the line Re s = −α, positive left of it.
pub fn halfplane_margin(re: f64, _im: f64, alpha: f64) -> f64 {
    -alpha - re
}

/// −Re λ · sin θ − |Im λ| · cos θ: the signed distance from λ to the nearer
/// boundary line of the sector |Im s| < −Re s · tan θ. Inside the sector it is the
/// Euclidean distance to the boundary; outside it is negative (its size is the
/// distance to the line, not to the sector).
pub fn sector_margin(re: f64, im: f64, theta: f64) -> f64 {
    -re * theta.sin() - im.abs() * theta.cos()
}

/// min(Re λ − a, b − Re λ): the distance to the nearer edge of the strip, positive
/// inside.
pub fn strip_margin(re: f64, _im: f64, left: f64, right: f64) -> f64 {
    (re - left).min(right - re)
}

/// The damping ratio −Re λ / |λ| of an eigenvalue (1 for λ = 0 by convention).
pub fn damping_ratio(re: f64, im: f64) -> f64 {
    let m = re.hypot(im);
    if m == 0.0 { 1.0 } else { -re / m }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn m(rows: &[&[f64]]) -> Matrix {
        Matrix::from_rows(rows).unwrap()
    }

    /// A deterministic xorshift generator (no dev-dependency needed).
    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> f64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        }
        fn mat(&mut self, r: usize, c: usize) -> Matrix {
            Matrix::new(r, c, (0..r * c).map(|_| self.next()).collect()).unwrap()
        }
    }

    /// A random Hurwitz matrix: a random matrix shifted left of its spectral abscissa.
    fn stable(rng: &mut Rng, n: usize) -> Matrix {
        let a = rng.mat(n, n);
        let s = spectral_abscissa(&a).unwrap();
        a.sub(&Matrix::identity(n).scale(s + 0.5)).unwrap()
    }

    #[test]
    fn kronecker_and_sign_function_agree() {
        // Two different algorithms for the same Lyapunov equation, and the residual.
        let mut rng = Rng(0x9e3779b97f4a7c15);
        for &n in &[3usize, 12, 30] {
            let a = stable(&mut rng, n);
            let b = rng.mat(n, 2);
            let q = b.matmul(&b.transpose()).unwrap();
            let x1 = lyap_kronecker(&a, &q);
            let x2 = lyap_sign(&a, &q).unwrap();
            let diff = x1.sub(&x2).unwrap().max_abs();
            assert!(diff <= 1e-9 * x1.max_abs(), "n={n} diff={diff}");
            let res = a
                .matmul(&x1)
                .unwrap()
                .add(&x1.matmul(&a.transpose()).unwrap())
                .unwrap()
                .add(&q)
                .unwrap();
            assert!(res.max_abs() <= 1e-10 * q.max_abs().max(1.0), "n={n}");
        }
    }

    #[test]
    fn hamiltonian_scalar_matches_hand_formula() {
        // G = 1/(s + a): H(γ) = [−a, 1/γ; −1/γ, a], eigenvalues ±sqrt(a² − 1/γ²).
        let a = Mat::from_fn(1, 1, |_, _| -2.0);
        let one = Mat::from_fn(1, 1, |_, _| 1.0);
        let zero = Mat::<f64>::zeros(1, 1);
        let h = hamiltonian(&a, &one, &one, &zero, 0.25).unwrap();
        assert!((h[(0, 0)] + 2.0).abs() < 1e-15);
        assert!((h[(0, 1)] - 4.0).abs() < 1e-15);
        assert!((h[(1, 0)] + 4.0).abs() < 1e-15);
        assert!((h[(1, 1)] - 2.0).abs() < 1e-15);
        // γ = 0.25 < 1/a = 0.5: imaginary pair ±j·sqrt(16 − 4).
        let w = imaginary_frequencies(&h).unwrap();
        assert_eq!(w.len(), 2);
        assert!((w[1] - 12f64.sqrt()).abs() < 1e-12);
        let h = hamiltonian(&a, &one, &one, &zero, 0.6).unwrap();
        assert!(imaginary_frequencies(&h).unwrap().is_empty());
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
