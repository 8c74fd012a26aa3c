//! matrix: the error type [`NumError`] of the crate's numerics, the shape and
//! finiteness checks shared by every routine, the conversions to and from faer,
//! singular values and 2-norm condition numbers. The matrix type itself is the IR's
//! one dense [`Matrix`] (lmi-ir), re-exported here.

use std::fmt;

use faer::{Mat, MatRef};
pub use lmi_ir::matrix::{Matrix, ShapeError, shape_str};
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

impl From<ShapeError> for NumError {
    fn from(e: ShapeError) -> NumError {
        NumError::Shape {
            what: e.what,
            expected: e.expected,
            found: e.found,
        }
    }
}

/// The matrix as a faer matrix (copied).
pub(crate) fn to_faer(m: &Matrix) -> Mat<f64> {
    Mat::from_fn(m.rows, m.cols, |i, j| m.data[i * m.cols + j])
}

/// A faer matrix as a [`Matrix`] (copied).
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
    to_faer(m)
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
