//! The contract every stage of `lmi` shares, with no dependency on the language, the
//! solver or the controller numerics:
//!
//! - [`ir`]: the elaborated problem (`LmiProblem`), its constraints, the recorded
//!   constructs ([`ir::Construct`]) and `synth` declarations;
//! - [`matrix`]: the one dense matrix type ([`Matrix`]);
//! - [`options`]: the one table of options (name, kind, default, doc) that the
//!   language's checker and the solver's settings both read;
//! - [`numfmt`]: the number formats, each for one purpose;
//! - [`builder`]: a public builder of `LmiProblem` values without the language;
//! - [`text`]: the one readable text of the IR (`lmi-ir/2`);
//! - [`status`]: the verdict of a run in one word and its exit code;
//! - [`reading`]: the spec re-read in original coordinates, as the controller checks
//!   ask the language for it ([`reading::Reread`]).
//!
//! `lmi-dsl` produces these types and re-exports the modules under their old paths
//! (`lmi_dsl::ir`, `lmi_dsl::numfmt`, `lmi_dsl::builtins::OPTIONS`); `lmi-solver`
//! consumes them and depends on this crate alone, not on the language.

pub mod builder;
pub mod ir;
pub mod matrix;
pub mod numfmt;
pub mod options;
pub mod reading;
pub mod status;
pub mod text;

pub use matrix::Matrix;
