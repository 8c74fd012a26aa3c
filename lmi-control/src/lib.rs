//! lmi-control: controller recovery (Eq. (35)-(37)) and the numerics of the checks in
//! original coordinates: dense matrices, eigenvalues and pole regions, H∞/H2 norms;
//! depends on faer only.
//!
//! Modules, one job each:
//! - [`matrix`]: [`Matrix`](matrix::Matrix), [`NumError`](matrix::NumError), shape
//!   checks, singular values and condition numbers;
//! - [`eigen`]: eigenvalues, spectral abscissa, smallest symmetric eigenvalue, the
//!   pole [`Region`](eigen::Region)s and their margins, damping ratios;
//! - [`norms`]: frequency responses, the H∞ norm, Lyapunov equations, Gramians, the
//!   H2 norm;
//! - [`synthesis`]: controller recovery from the solved change-of-variables matrices.
//!
//! [`systems`] gathers `matrix`, `eigen` and `norms` under one path
//! (`lmi_control::systems::X`). The conversions from and to the IR's matrices live in
//! the driver (`src/controller.rs`), so this crate knows neither lmi-dsl nor
//! lmi-solver.

pub mod eigen;
pub mod matrix;
pub mod norms;
pub mod synthesis;

/// systems: state-space analysis in original coordinates, independent of the LMIs.
///
/// Stage: after the solve and the controller recovery ([`crate::synthesis`]), the
/// closed loop is checked by classical numerical methods that never look at the LMI
/// certificates: eigenvalues and LMI-region margins, the H∞ norm by the
/// Bruinsma-Steinbuch Hamiltonian iteration, the H2 norm from a Lyapunov equation,
/// the smallest eigenvalue of a symmetric matrix and 2-norm condition numbers.
/// Input: dense row-major [`Matrix`](crate::matrix::Matrix) values (built directly; the driver,
/// `src/controller.rs`, converts the IR's matrices). Output: plain numbers and small
/// result structs; every failure (wrong shape, non-finite entry, non-Hurwitz state
/// matrix, failed decomposition) is a [`NumError`](crate::matrix::NumError), never a panic. Invariant: the same
/// input gives the same output bits (no randomness; results are sorted where an order
/// is not implied).
///
/// faer 0.21 does the dense linear algebra; its types stay inside this crate.
///
/// A facade over [`crate::matrix`], [`crate::eigen`] and [`crate::norms`]: every item
/// of the three modules under one path.
pub mod systems {
    pub use crate::eigen::*;
    pub use crate::matrix::*;
    pub use crate::norms::*;
}
