//! reading: the spec re-read in original coordinates once controllers have been
//! recovered, as the controller checks (lmi-control) ask the language (lmi-dsl) for
//! it: the [`Frame`] of the reading, the recovered values ([`SynthValues`]), the
//! result ([`Reinterpreted`], with the [`ConstructCall`]s), and the [`Reread`] trait
//! the driver implements with a parsed `lmi_dsl::Model`. The checks thereby know no
//! language and no solver.

use crate::matrix::Matrix;

/// How a spec is re-read in original coordinates once a controller has been recovered
/// (`lmi_dsl::Model::reinterpret`): the transformed quantities `K.X`, `K.A`, `K.B(.)`, …
/// are replaced by their meaning in the original coordinates.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Frame {
    /// The Lyapunov matrix becomes the identity: `K.X` is `I`, `K.A` the closed-loop
    /// matrix Ã, `K.B(.)`/`K.C(.)`/`K.D(.)` the closed-loop B̃, C̃, D̃ of a channel. A
    /// construct `hinf(K.A, K.B(..), K.C(..), K.D(..), g)` then names the closed-loop
    /// system whose H∞ norm must be below g.
    System,
    /// The Lyapunov matrix is the recovered one: `K.X` is P̃, `K.A` is P̃Ã, `K.B(.)` is
    /// P̃B̃ — every constraint becomes the original (bilinear) matrix inequality in the
    /// recovered controller, e.g. (23) and (28)-(33) of the paper.
    Lyapunov,
    /// The Lyapunov frame seen through a congruence T (the name `K.__T`, bound by the
    /// caller; outfb only, the other kinds read as in [`Frame::Lyapunov`]): `K.X` is
    /// TᵀP̃T, `K.A` is TᵀP̃ÃT, `K.B(.)` is TᵀP̃B̃, `K.C(.)` is C̃T, `K.D(.)` is D̃. T = Π₁
    /// gives the transformed quantities of Eq. (35) back and T = I the Lyapunov frame;
    /// comparing the two tells whether a constraint is carried by the congruence.
    Congruence,
    /// The analysis of the recovered controller: as [`Frame::Lyapunov`], but the
    /// Lyapunov matrix is a fresh variable (`K__Pt`, `K__Y`, `K__p`) instead of the
    /// recovered one. With the controller fixed, every constraint is then an LMI in that
    /// variable, and solving it asks whether the controller the user gets satisfies
    /// the constraints with SOME Lyapunov matrix.
    Analysis,
}

/// The arguments of a construct (`disk(X, PA, c, r)`, `hinf(...)`, …) at the top of an
/// `lmi` statement, evaluated in original coordinates (`lmi_dsl::Model::reinterpret`);
/// `None` for an argument that cannot be expressed there.
#[derive(Clone, Debug)]
pub struct ConstructCall {
    pub constraint: String,
    pub kind: crate::ir::Construct,
    pub args: Vec<Option<Matrix>>,
}

/// What a spec means in original coordinates, once controllers have been recovered.
pub struct Reinterpreted {
    /// Each constraint's matrix `lhs − rhs` in original coordinates, by name; `None`
    /// when the constraint uses a transformed variable directly (it has no meaning
    /// there) or cannot be evaluated.
    pub constraints: Vec<(String, Option<Matrix>)>,
    /// The numeric arguments of every construct call (in the frame asked for).
    pub constructs: Vec<ConstructCall>,
}

/// The recovered values of one `synth` declaration, by role (`Ac`, `Bc`, `Cc`, `Dc`,
/// `Pt` for outfb; `K`, `Y` for statefb; `K`, `p` for pgain), plus `T` for
/// [`Frame::Congruence`].
#[derive(Clone, Debug)]
pub struct SynthValues {
    pub name: String,
    pub values: Vec<(String, Matrix)>,
}

/// The spec, re-read at the solution with the recovered values of every synth
/// (`lmi_dsl::Model::reinterpret` at fixed params and point).
pub trait Reread {
    fn reread(&self, synths: &[SynthValues], frame: Frame) -> Reinterpreted;
}
