//! The `.lmi` language: grammar, checker, elaborator and diagnostics.
//!
//! Pipeline (one public function per arrow, one data type between each):
//!
//! ```text
//! &str ──lmi_to_ast──▶ ast::Spec ──desugar (synth)──▶ ast::Spec ──resolve──▶ (diagnostics)
//!      ──elaborate (+ params)──▶ ir::LmiProblem
//! ```
//!
//! This crate has no solver dependency and does no file access: it takes texts plus
//! the names to use in diagnostics. Diagnostics are collected, never thrown; rendering
//! happens at the edge ([`diagnostics::render`]).

// The public surface: what an embedder needs (the model and its compilations, the
// values, diagnostics and their sources, param sources, the text forms, the synth
// frames, the builtins table). The checker, the resolver and the parser (pest stays
// behind this wall) are private stages reached through `Model`.
pub mod affine;
pub mod ast;
pub mod builtins;
mod check;
pub mod data;
pub mod diagnostics;
pub mod elaborate;
mod model;
pub mod pretty;
mod resolve;
pub mod span;
mod stack;
mod syntax;
pub mod synth;

use diagnostics::Diagnostic;
use span::{FileId, SourceSet};

pub use data::ParamSource;
/// The IR and the number formats live in the contract crate `lmi-ir`; re-exported
/// under their old paths.
pub use lmi_ir::{ir, numfmt};
pub use model::Model;

/// The prelude of constructs (regions, H∞, KYP, H2), written in the language itself.
pub const PRELUDE: &str = include_str!("prelude.lmi");

/// Stage 1: parse file `file` of `sources`.
pub fn lmi_to_ast(sources: &SourceSet, file: FileId) -> (ast::Spec, Vec<Diagnostic>) {
    syntax::parse_spec(&sources.file(file).text, file)
}

/// Everything a compilation produced, for the CLI and for tests.
pub struct Compilation {
    pub sources: SourceSet,
    /// The spec as written (before desugaring).
    pub ast: ast::Spec,
    /// `None` when there are errors.
    pub problem: Option<ir::LmiProblem>,
    /// Errors and warnings, in stage order.
    pub diagnostics: Vec<Diagnostic>,
}

impl Compilation {
    pub fn has_errors(&self) -> bool {
        self.diagnostics.iter().any(Diagnostic::is_error)
    }
}

/// Stages 1-3: parse, desugar, resolve and elaborate a spec with its param values.
/// `name` is the file name used in diagnostics. (One-shot form of
/// [`Model::parse`] + [`Model::compile`].)
pub fn compile(name: &str, text: &str, params: &[ParamSource]) -> Compilation {
    Model::parse(name, text).compile(params)
}

/// [`compile`] with every decision variable fixed at `point` (see
/// [`elaborate::elaborate_at`]); for tests of the elaborator.
pub fn compile_at(
    name: &str,
    text: &str,
    params: &[ParamSource],
    point: Option<&[f64]>,
) -> Compilation {
    Model::parse(name, text).compile_at(params, point)
}

/// One-shot form of [`Model::analysis_problem`].
pub fn analysis_problem(
    name: &str,
    text: &str,
    params: &[ParamSource],
    x: &[f64],
    synths: &[SynthValues],
) -> Option<(ir::LmiProblem, Vec<String>)> {
    Model::parse(name, text).analysis_problem(params, x, synths)
}

pub use lmi_ir::reading::{Reinterpreted, SynthValues};

/// One-shot form of [`Model::reinterpret`].
pub fn reinterpret(
    name: &str,
    text: &str,
    params: &[ParamSource],
    x: &[f64],
    synths: &[SynthValues],
    frame: synth::Frame,
) -> Reinterpreted {
    Model::parse(name, text).reinterpret(params, x, synths, frame)
}
