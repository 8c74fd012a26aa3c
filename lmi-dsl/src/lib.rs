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

pub mod affine;
pub mod ast;
pub mod builtins;
pub mod check;
pub mod data;
pub mod diagnostics;
pub mod elaborate;
pub mod ir;
pub mod numfmt;
pub mod pretty;
pub mod resolve;
pub mod span;
pub mod syntax;
pub mod synth;

use diagnostics::Diagnostic;
use span::{FileId, SourceSet};

pub use data::ParamSource;

/// The prelude of constructs (regions, H∞, KYP, H2), written in the language itself.
pub const PRELUDE: &str = include_str!("prelude.lmi");

/// Names of the prelude templates whose use is recorded as a construct in the IR.
pub const CONSTRUCTS: &[&str] = &[
    "disk",
    "halfplane",
    "sector",
    "strip",
    "hinf",
    "hinf2",
    "kyp",
    "h2_lyap",
    "h2_gram",
];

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
/// `name` is the file name used in diagnostics.
pub fn compile(name: &str, text: &str, params: &[ParamSource]) -> Compilation {
    compile_at(name, text, params, None)
}

/// [`compile`] with every decision variable fixed at `point` (see
/// [`elaborate::elaborate_at`]); for tests of the elaborator.
pub fn compile_at(
    name: &str,
    text: &str,
    params: &[ParamSource],
    point: Option<&[f64]>,
) -> Compilation {
    let mut sources = SourceSet::new();
    let main = sources.add(name, text);
    let (ast, mut diags) = lmi_to_ast(&sources, main);
    let prelude_file = sources.add("<prelude>", PRELUDE);
    let (prelude, prelude_diags) = lmi_to_ast(&sources, prelude_file);
    debug_assert!(
        prelude_diags.is_empty(),
        "prelude does not parse: {prelude_diags:?}"
    );
    let (overrides, data_diags) = data::overrides(&mut sources, params);
    diags.extend(data_diags);
    let (desugared, origins, synth_diags) = synth::desugar(&ast, &prelude, &mut sources);
    diags.extend(synth_diags);
    let syntax_ok = !diags.iter().any(Diagnostic::is_error);
    let generated: Vec<bool> = origins.iter().map(|o| *o != synth::Origin::User).collect();
    let resolve_diags = resolve::resolve(&desugared, &generated, &overrides);
    let mut problem = None;
    if syntax_ok {
        let e = elaborate::elaborate_at(
            &desugared, &origins, &sources, &overrides, CONSTRUCTS, point,
        );
        // An error already reported by `resolve` at the same place is not repeated.
        let seen: Vec<span::Span> = resolve_diags
            .iter()
            .filter(|d| d.is_error())
            .filter_map(Diagnostic::primary_span)
            .collect();
        diags.extend(resolve_diags.iter().cloned());
        let resolve_failed = resolve_diags.iter().any(Diagnostic::is_error);
        for d in e.diagnostics {
            let overlaps = d.primary_span().is_some_and(|p| {
                seen.iter()
                    .any(|s| s.file == p.file && s.start < p.end && p.start < s.end)
            });
            if d.is_error() && overlaps {
                continue;
            }
            // Warnings about the whole problem are only meaningful without errors.
            if resolve_failed && !d.is_error() {
                continue;
            }
            diags.push(d);
        }
        // A part left out of the problem for an error value must be explained by an
        // error; otherwise it is an internal error, never a smaller problem solved.
        if !diags.iter().any(Diagnostic::is_error) {
            diags.extend(e.dropped.iter().map(elaborate::Dropped::internal_error));
        }
        if !resolve_failed {
            problem = e.problem;
        }
    } else {
        // After a syntax error, "unused" warnings only echo the broken statements.
        diags.extend(resolve_diags.into_iter().filter(Diagnostic::is_error));
    }
    Compilation {
        sources,
        ast,
        problem,
        diagnostics: diags,
    }
}

/// The spec re-elaborated at `x` in `frame`, with the synths' recovered values bound
/// (shared by [`reinterpret`] and [`analysis_problem`]): the desugared spec and the
/// elaboration.
fn reread(
    name: &str,
    text: &str,
    params: &[ParamSource],
    x: &[f64],
    synths: &[SynthValues],
    frame: synth::Frame,
) -> (ast::Spec, elaborate::Elaborated) {
    let mut sources = SourceSet::new();
    let main = sources.add(name, text);
    let (ast, _) = lmi_to_ast(&sources, main);
    let prelude_file = sources.add("<prelude>", PRELUDE);
    let (prelude, _) = lmi_to_ast(&sources, prelude_file);
    let (overrides, _) = data::overrides(&mut sources, params);
    let (desugared, origins, _) = synth::desugar_in(&ast, &prelude, &mut sources, Some(frame));
    let prebound = synths
        .iter()
        .flat_map(|s| {
            s.values
                .iter()
                .map(move |(role, m)| (format!("{}.__{role}", s.name), m.clone()))
        })
        .collect();
    let r = elaborate::Reinterp { prebound };
    let e = elaborate::elaborate_full(
        &desugared,
        &origins,
        &sources,
        &overrides,
        CONSTRUCTS,
        Some(x),
        Some(&r),
    );
    (desugared, e)
}

/// The analysis problem of recovered controllers ([`synth::Frame::Analysis`]): every
/// variable of the spec fixed at `x`, every `synth`'s controller fixed at its recovered
/// value, and a fresh Lyapunov variable per `synth`; the constraints are then LMIs in
/// the fresh variables only (no objective). `None` when the spec cannot be re-read.
/// The second part names the constraints that have no reading there (they use a
/// transformed variable directly) and are left out.
pub fn analysis_problem(
    name: &str,
    text: &str,
    params: &[ParamSource],
    x: &[f64],
    synths: &[SynthValues],
) -> Option<(ir::LmiProblem, Vec<String>)> {
    let (desugared, e) = reread(name, text, params, x, synths, synth::Frame::Analysis);
    let mut problem = e.problem?;
    problem.objective = None;
    let missing = desugared
        .stmts
        .iter()
        .filter_map(|s| match &s.kind {
            ast::StmtKind::Lmi { name, .. } => Some(name.name.clone()),
            _ => None,
        })
        .filter(|n| !problem.constraints.iter().any(|c| &c.name == n))
        .collect();
    Some((problem, missing))
}

/// What a spec means in original coordinates, once controllers have been recovered.
pub struct Reinterpreted {
    /// Each constraint's matrix `lhs − rhs` in original coordinates, by name; `None`
    /// when the constraint uses a transformed variable directly (it has no meaning
    /// there) or cannot be evaluated.
    pub constraints: Vec<(String, Option<affine::Mat>)>,
    /// The numeric arguments of every construct call (in the frame asked for).
    pub constructs: Vec<elaborate::ConstructCall>,
}

/// The recovered values of one `synth` declaration, by role (`Ac`, `Bc`, `Cc`, `Dc`,
/// `Pt` for outfb; `K`, `Y` for statefb; `K`, `p` for pgain), plus `T` for
/// [`synth::Frame::Congruence`].
#[derive(Clone, Debug)]
pub struct SynthValues {
    pub name: String,
    pub values: Vec<(String, affine::Mat)>,
}

/// Re-elaborate a spec at the solution `x` with the `synth` quantities replaced by their
/// meaning in original coordinates (see [`synth::Frame`]). The spec must have compiled.
pub fn reinterpret(
    name: &str,
    text: &str,
    params: &[ParamSource],
    x: &[f64],
    synths: &[SynthValues],
    frame: synth::Frame,
) -> Reinterpreted {
    let (desugared, e) = reread(name, text, params, x, synths, frame);
    let mut constraints: Vec<(String, Option<affine::Mat>)> = Vec::new();
    let names: Vec<String> = desugared
        .stmts
        .iter()
        .filter_map(|s| match &s.kind {
            ast::StmtKind::Lmi { name, .. } => Some(name.name.clone()),
            _ => None,
        })
        .collect();
    let got = e.problem.map(|p| p.constraints).unwrap_or_default();
    for n in names {
        let m = got.iter().find(|c| c.name == n).map(|c| affine::Mat {
            rows: c.matrix.rows,
            cols: c.matrix.cols,
            data: c.matrix.entries.iter().map(|e| e.constant).collect(),
        });
        constraints.push((n, m));
    }
    Reinterpreted {
        constraints,
        constructs: e.construct_calls,
    }
}
