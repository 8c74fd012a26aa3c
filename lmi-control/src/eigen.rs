//! eigen: eigenvalues, the spectral abscissa and the smallest eigenvalue of a
//! symmetric part, the LMI pole regions of the prelude with their margins, and
//! damping ratios.

use faer::{Mat, Side};

use crate::matrix::{Matrix, NumError, require_finite, require_square, to_faer};

/// Eigenvalues of a square matrix as `(re, im)`, sorted by real part, then by
/// imaginary part (a conjugate pair appears as `(x, -y)`, `(x, y)`).
pub fn eigenvalues(a: &Matrix) -> Result<Vec<(f64, f64)>, NumError> {
    require_square(a, "A")?;
    require_finite(a, "A")?;
    let mut ev = eig_faer(&to_faer(a), "A")?;
    sort_eigs(&mut ev);
    Ok(ev)
}

pub(crate) fn eig_faer(a: &Mat<f64>, what: &str) -> Result<Vec<(f64, f64)>, NumError> {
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
    let s = to_faer(&m.symmetric_part()?);
    let ev = s
        .self_adjoint_eigenvalues(Side::Lower)
        .map_err(|_| NumError::Decomposition {
            what: "symmetric matrix".into(),
        })?;
    Ok(ev[0])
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
