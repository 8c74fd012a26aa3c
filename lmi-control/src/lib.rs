//! lmi-control: controller recovery (Eq. (35)-(37)) and every check in original
//! coordinates, with their numerics (eigenvalues and pole regions, H∞/H2 norms);
//! depends on the IR (lmi-ir) and faer only, not on the language or the solver.
//!
//! Modules, one job each:
//! - [`matrix`]: [`Matrix`](matrix::Matrix), [`NumError`](matrix::NumError), shape
//!   checks, singular values and condition numbers;
//! - [`eigen`]: eigenvalues, spectral abscissa, smallest symmetric eigenvalue, the
//!   pole [`Region`](eigen::Region)s and their margins, damping ratios;
//! - [`norms`]: frequency responses, the H∞ norm, Lyapunov equations, Gramians, the
//!   H2 norm;
//! - [`response`]: what the plots of a recovered controller show: its pole regions and
//!   H∞ channels, singular values over frequency, step responses (matrix exponential);
//! - [`synthesis`]: controller recovery from the solved change-of-variables matrices;
//! - [`recover`]: the controller of one `synth` declaration of the IR, typed errors
//!   ([`recover::RecoveryError`]);
//! - [`check`]: the stage entry, [`check::recover_and_check`]: every constraint checked
//!   in original coordinates, the verdicts and the [`check::ControllerReport`];
//! - [`closed_loop`]: the closed-loop test of each construct (exhaustive on
//!   `lmi_ir::ir::Construct`);
//! - [`congruence`]: which constraints the congruence of Eq. (35) carries;
//! - [`verdict`]: one check's outcome and the rules that judge it.
//!
//! [`systems`] gathers `matrix`, `eigen` and `norms` under one path
//! (`lmi_control::systems::X`). The matrix type is the IR's ([`matrix::Matrix`] is
//! `lmi_ir::Matrix`). The spec is re-read through `lmi_ir::reading::Reread`, which
//! the driver implements with a parsed model, so this crate knows neither lmi-dsl nor
//! lmi-solver.

pub mod check;
mod closed_loop;
mod congruence;
pub mod eigen;
pub mod matrix;
pub mod norms;
pub mod recover;
pub mod response;
pub mod synthesis;
pub mod verdict;

/// systems: state-space analysis in original coordinates, independent of the LMIs.
///
/// Stage: after the solve and the controller recovery ([`crate::synthesis`]), the
/// closed loop is checked by classical numerical methods that never look at the LMI
/// certificates: eigenvalues and LMI-region margins, the H∞ norm by the
/// Bruinsma-Steinbuch Hamiltonian iteration, the H2 norm from a Lyapunov equation,
/// the smallest eigenvalue of a symmetric matrix and 2-norm condition numbers.
/// Input: dense row-major [`Matrix`](crate::matrix::Matrix) values (the IR's matrix type). Output: plain numbers and small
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
