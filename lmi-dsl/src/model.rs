//! [`Model`]: a spec parsed once, elaborated many times with different param values.
//!
//! Stage: `&str` ──[`Model::parse`]──▶ `Model` ──[`Model::compile`] (+ params)──▶
//! [`Compilation`]; also the re-readings of the controller checks
//! ([`Model::reinterpret`], [`Model::analysis_problem`]). `lmi bisect`, the controller
//! recovery and sweeps parse the spec and the prelude once and elaborate per point;
//! a numeric override is a [`ParamSource::Value`], never a formatted `--set` text.

use crate::diagnostics::Diagnostic;
use crate::span::{self, FileId, SourceSet};
use crate::{
    Compilation, PRELUDE, ParamSource, Reinterpreted, SynthValues, affine, ast, data, elaborate,
    ir, lmi_to_ast, resolve, synth,
};

/// A parsed spec and the parsed prelude (see the module docs).
#[derive(Clone, Debug)]
pub struct Model {
    /// The spec's and the prelude's texts; each elaboration works on a copy, to which
    /// it adds its param sources and the generated `synth` text.
    sources: SourceSet,
    ast: ast::Spec,
    prelude: ast::Spec,
    parse_diagnostics: Vec<Diagnostic>,
    /// Command-line values of the limit options (see [`Model::with_limit_overrides`]).
    limit_overrides: elaborate::LimitOverrides,
}

impl Model {
    /// Parse the spec `text` (named `name` in diagnostics) and the prelude. Syntax
    /// errors are kept and reported by every [`Model::compile`].
    pub fn parse(name: &str, text: &str) -> Model {
        crate::stack::deep(|| Model::parse_here(name, text))
    }

    fn parse_here(name: &str, text: &str) -> Model {
        let mut sources = SourceSet::new();
        let main = sources.add(name, text);
        let (ast, parse_diagnostics) = lmi_to_ast(&sources, main);
        let prelude_file: FileId = sources.add("<prelude>", PRELUDE);
        let (prelude, prelude_diags) = lmi_to_ast(&sources, prelude_file);
        debug_assert!(
            prelude_diags.is_empty(),
            "prelude does not parse: {prelude_diags:?}"
        );
        Model {
            sources,
            ast,
            prelude,
            parse_diagnostics,
            limit_overrides: elaborate::LimitOverrides::new(),
        }
    }

    /// The model with these command-line values of the limit options
    /// (`max_unknowns`, …; see [`elaborate::Limits`]), which take precedence over the
    /// spec's `option` statements in every elaboration.
    pub fn with_limit_overrides(mut self, limits: elaborate::LimitOverrides) -> Model {
        self.limit_overrides = limits;
        self
    }

    /// The spec as written (before desugaring).
    pub fn ast(&self) -> &ast::Spec {
        &self.ast
    }

    /// Whether the spec has syntax errors (every compilation then fails).
    pub fn has_syntax_errors(&self) -> bool {
        self.parse_diagnostics.iter().any(Diagnostic::is_error)
    }

    /// Stages 2-3: desugar, resolve and elaborate with these param values.
    pub fn compile(&self, params: &[ParamSource]) -> Compilation {
        self.compile_at(params, None)
    }

    /// [`Model::compile`] with every decision variable fixed at `point` (see
    /// [`elaborate::elaborate_at`]); for tests of the elaborator.
    pub fn compile_at(&self, params: &[ParamSource], point: Option<&[f64]>) -> Compilation {
        crate::stack::deep(|| self.compile_here(params, point))
    }

    fn compile_here(&self, params: &[ParamSource], point: Option<&[f64]>) -> Compilation {
        let mut sources = self.sources.clone();
        let mut diags = self.parse_diagnostics.clone();
        let (overrides, data_diags) = data::overrides(&mut sources, params);
        diags.extend(data_diags);
        let (desugared, origins, synth_diags) =
            synth::desugar(&self.ast, &self.prelude, &mut sources);
        diags.extend(synth_diags);
        let syntax_ok = !diags.iter().any(Diagnostic::is_error);
        let generated: Vec<bool> = origins.iter().map(|o| *o != synth::Origin::User).collect();
        let resolve_diags = resolve::resolve(&desugared, &generated, &overrides);
        let mut problem = None;
        if syntax_ok {
            let e = elaborate::elaborate_full(
                &desugared,
                &origins,
                &sources,
                &overrides,
                &ir::Construct::ALL,
                elaborate::Mode {
                    point,
                    reinterp: None,
                    limit_overrides: Some(&self.limit_overrides),
                },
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
            ast: self.ast.clone(),
            problem,
            diagnostics: diags,
        }
    }

    /// The spec re-elaborated at `x` in `frame`, with the synths' recovered values
    /// bound (shared by [`Model::reinterpret`] and [`Model::analysis_problem`]): the
    /// desugared spec and the elaboration.
    fn reread(
        &self,
        params: &[ParamSource],
        x: &[f64],
        synths: &[SynthValues],
        frame: synth::Frame,
    ) -> (ast::Spec, elaborate::Elaborated) {
        let mut sources = self.sources.clone();
        let (overrides, _) = data::overrides(&mut sources, params);
        let (desugared, origins, _) =
            synth::desugar_in(&self.ast, &self.prelude, &mut sources, Some(frame));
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
            &ir::Construct::ALL,
            elaborate::Mode {
                point: Some(x),
                reinterp: Some(&r),
                limit_overrides: Some(&self.limit_overrides),
            },
        );
        (desugared, e)
    }

    /// The analysis problem of recovered controllers ([`synth::Frame::Analysis`]): every
    /// variable of the spec fixed at `x`, every `synth`'s controller fixed at its
    /// recovered value, and a fresh Lyapunov variable per `synth`; the constraints are
    /// then LMIs in the fresh variables only (no objective). `None` when the spec cannot
    /// be re-read. The second part names the constraints that have no reading there
    /// (they use a transformed variable directly) and are left out.
    pub fn analysis_problem(
        &self,
        params: &[ParamSource],
        x: &[f64],
        synths: &[SynthValues],
    ) -> Option<(ir::LmiProblem, Vec<String>)> {
        crate::stack::deep(|| self.analysis_problem_here(params, x, synths))
    }

    fn analysis_problem_here(
        &self,
        params: &[ParamSource],
        x: &[f64],
        synths: &[SynthValues],
    ) -> Option<(ir::LmiProblem, Vec<String>)> {
        let (desugared, e) = self.reread(params, x, synths, synth::Frame::Analysis);
        let mut problem = e.problem?;
        problem.objective = None;
        let missing = lmi_names(&desugared)
            .filter(|n| !problem.constraints.iter().any(|c| &c.name == n))
            .collect();
        Some((problem, missing))
    }

    /// Re-elaborate the spec at the solution `x` with the `synth` quantities replaced by
    /// their meaning in original coordinates (see [`synth::Frame`]). The spec must have
    /// compiled.
    pub fn reinterpret(
        &self,
        params: &[ParamSource],
        x: &[f64],
        synths: &[SynthValues],
        frame: synth::Frame,
    ) -> Reinterpreted {
        crate::stack::deep(|| self.reinterpret_here(params, x, synths, frame))
    }

    fn reinterpret_here(
        &self,
        params: &[ParamSource],
        x: &[f64],
        synths: &[SynthValues],
        frame: synth::Frame,
    ) -> Reinterpreted {
        let (desugared, e) = self.reread(params, x, synths, frame);
        let got = e.problem.map(|p| p.constraints).unwrap_or_default();
        let constraints = lmi_names(&desugared)
            .map(|n| {
                let m = got.iter().find(|c| c.name == n).map(|c| affine::Mat {
                    rows: c.matrix.rows,
                    cols: c.matrix.cols,
                    data: c.matrix.entries.iter().map(|e| e.constant).collect(),
                });
                (n, m)
            })
            .collect();
        Reinterpreted {
            constraints,
            constructs: e.construct_calls,
        }
    }
}

/// The names of the `lmi` statements of a (desugared) spec, in source order.
fn lmi_names(spec: &ast::Spec) -> impl Iterator<Item = String> + '_ {
    spec.stmts.iter().filter_map(|s| match &s.kind {
        ast::StmtKind::Lmi { name, .. } => Some(name.name.clone()),
        _ => None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The prelude defines exactly the recorded constructs: a construct added to one
    /// and not the other fails here (the controller checks match on `ir::Construct`).
    #[test]
    fn the_prelude_defines_exactly_the_constructs() {
        let model = Model::parse("empty.lmi", "");
        let mut defs: Vec<&str> = model
            .prelude
            .stmts
            .iter()
            .filter_map(|s| match &s.kind {
                ast::StmtKind::Def { name, .. } => Some(name.name.as_str()),
                _ => None,
            })
            .collect();
        defs.sort_unstable();
        let mut names: Vec<&str> = ir::Construct::ALL.iter().map(|c| c.name()).collect();
        names.sort_unstable();
        assert_eq!(defs, names);
        for c in ir::Construct::ALL {
            assert_eq!(ir::Construct::from_name(c.name()), Some(c));
        }
    }
}
