//! Post-elaboration checks: symmetry of LMIs (with exact symmetrisation of round-off
//! level asymmetry) and the warnings that need the whole problem (badly scaled
//! constraints, strict inequalities without an explicit margin).
//!
//! Input: constraints in IR form. Output: diagnostics; `symmetrize` also rewrites the
//! matrix so that the IR invariant "LMIs are symmetric entry by entry" holds exactly.

use crate::ast::{Spec, StmtKind};
use crate::diagnostics::{Diagnostic, codes};
use crate::ir::{self, Constraint, LinExpr};
use crate::numfmt::fmt_value;
use crate::span::{SourceSet, Span};

/// Relative asymmetry below which entries are averaged silently (elaboration round-off).
const ROUNDOFF: f64 = 1e-10;
/// Relative asymmetry of constant data below which a warning (not an error) is given.
const NEARLY: f64 = 1e-6;

fn rel_diff(a: f64, b: f64) -> f64 {
    let s = a.abs().max(b.abs());
    if s == 0.0 { 0.0 } else { (a - b).abs() / s }
}

/// The first variable whose coefficients differ between two forms, with both values and
/// their relative difference; `None` for the constant part.
fn worst_difference(a: &LinExpr, b: &LinExpr) -> (Option<usize>, f64, f64, f64) {
    let mut worst = (
        None,
        a.constant,
        b.constant,
        rel_diff(a.constant, b.constant),
    );
    let (mut i, mut j) = (0, 0);
    let mut consider = |id: usize, x: f64, y: f64| {
        let r = rel_diff(x, y);
        if r > worst.3 {
            worst = (Some(id), x, y, r);
        }
    };
    while i < a.terms.len() || j < b.terms.len() {
        let ai = a.terms.get(i).copied();
        let bj = b.terms.get(j).copied();
        match (ai, bj) {
            (Some((va, ca)), Some((vb, cb))) if va == vb => {
                consider(va, ca, cb);
                i += 1;
                j += 1;
            }
            (Some((va, ca)), Some((vb, _))) if va < vb => {
                consider(va, ca, 0.0);
                i += 1;
            }
            (Some((va, ca)), None) => {
                consider(va, ca, 0.0);
                i += 1;
            }
            (_, Some((vb, cb))) => {
                consider(vb, 0.0, cb);
                j += 1;
            }
            (None, None) => break,
        }
    }
    worst
}

fn average(a: &LinExpr, b: &LinExpr) -> LinExpr {
    let s = crate::affine::lin_axpy(a, 1.0, b);
    crate::affine::lin_scale(&s, 0.5)
}

/// Make an LMI exactly symmetric, or explain why it is not symmetric.
/// Returns a warning when constant data was only nearly symmetric.
pub fn symmetrize(
    c: &mut Constraint,
    span: Span,
    scalar_name: &dyn Fn(usize) -> String,
) -> Result<Option<Diagnostic>, Diagnostic> {
    let n = c.matrix.rows;
    let mut warn: Option<(usize, usize, f64)> = None;
    for i in 0..n {
        for j in (i + 1)..n {
            let (a, b) = (c.matrix.get(i, j), c.matrix.get(j, i));
            if a == b {
                continue;
            }
            let (var, x, y, r) = worst_difference(a, b);
            if r > ROUNDOFF && (var.is_some() || r > NEARLY) {
                let what = match var {
                    Some(id) => format!("the coefficient of `{}`", scalar_name(id)),
                    None => "the constant".to_string(),
                };
                let mut d = Diagnostic::error(
                    codes::NOT_SYMMETRIC,
                    format!(
                        "LMI `{}` is not symmetric: at entry ({}, {}) {what} is {}, at entry ({}, {}) it is {}",
                        c.name,
                        i + 1,
                        j + 1,
                        fmt_value(x),
                        j + 1,
                        i + 1,
                        fmt_value(y)
                    ),
                )
                .at(span, "this matrix is not symmetric");
                if let Some(p) = &c.partition {
                    let ((bi, bj), _) = p.locate(i, j);
                    let ((ci, cj), _) = p.locate(j, i);
                    let la = p.label(bi, bj).map(|l| l.text.clone()).unwrap_or_default();
                    let lb = p.label(ci, cj).map(|l| l.text.clone()).unwrap_or_default();
                    d = d.with_note(format!(
                        "entry ({}, {}) lies in block ({}, {}) `{la}`, entry ({}, {}) in block ({}, {}) `{lb}`",
                        i + 1,
                        j + 1,
                        bi + 1,
                        bj + 1,
                        j + 1,
                        i + 1,
                        ci + 1,
                        cj + 1
                    ));
                    if bi != bj {
                        d = d.with_help(format!(
                            "write block ({}, {}) as `*` to mirror block ({}, {})",
                            bi + 1,
                            bj + 1,
                            ci + 1,
                            cj + 1
                        ));
                    }
                } else {
                    d = d.with_help(
                        "an LMI must be symmetric: add the transpose, e.g. `He(X)` for `X + X'`",
                    );
                }
                return Err(d);
            }
            if r > ROUNDOFF && warn.is_none_or(|w| r > w.2) {
                warn = Some((i, j, r));
            }
            let avg = average(a, b);
            c.matrix.entries[i * n + j] = avg.clone();
            c.matrix.entries[j * n + i] = avg;
        }
    }
    Ok(warn.map(|(i, j, r)| {
        Diagnostic::warning(
            codes::NEARLY_SYMMETRIC,
            format!(
                "LMI `{}` has nearly symmetric constant data: entries ({}, {}) and ({}, {}) differ by {} relative; \
                 they were averaged",
                c.name,
                i + 1,
                j + 1,
                j + 1,
                i + 1,
                fmt_value(r)
            ),
        )
        .at(span, "nearly symmetric")
    }))
}

fn stmt_span(spec: &Spec, name: &str) -> Option<Span> {
    spec.stmts.iter().find_map(|s| match &s.kind {
        StmtKind::Lmi { name: n, .. } if n.name == name => Some(n.span),
        _ => None,
    })
}

/// Warnings about the whole problem.
pub fn warnings(problem: &ir::LmiProblem, spec: &Spec, _sources: &SourceSet) -> Vec<Diagnostic> {
    let mut out = Vec::new();
    for c in &problem.constraints {
        let mut lo = f64::INFINITY;
        let mut hi: f64 = 0.0;
        for e in &c.matrix.entries {
            if e.constant != 0.0 {
                lo = lo.min(e.constant.abs());
                hi = hi.max(e.constant.abs());
            }
            // Stored coefficients are nonzero (the `LinExpr` invariant): no test needed,
            // which lets this scan over every coefficient of the problem vectorise.
            for t in &e.terms {
                // Plain comparisons (no NaN handling: coefficients are finite).
                let a = t.1.abs();
                lo = if a < lo { a } else { lo };
                hi = if a > hi { a } else { hi };
            }
        }
        if hi > 0.0 && hi / lo > 1e8 {
            if let Some(span) = stmt_span(spec, &c.name) {
                out.push(
                    Diagnostic::warning(
                        codes::BADLY_SCALED,
                        format!(
                            "constraint `{}` is badly scaled: its coefficients range from {} to {} (ratio {})",
                            c.name,
                            fmt_value(lo),
                            fmt_value(hi),
                            fmt_value(hi / lo)
                        ),
                    )
                    .at(span, "coefficients span more than 8 orders of magnitude")
                    .with_note("the solver rescales the problem (`option scaling = auto`), and every answer is verified in these units"),
                );
            }
        }
    }
    let global_margin = match problem.options.get("margin").map(|o| &o.value) {
        Some(ir::OptionValue::Number(m)) => *m,
        // The documented default (the options table of `builtins`).
        _ => crate::builtins::option("margin")
            .and_then(|o| o.default.parse().ok())
            .unwrap_or(1e-6),
    };
    for c in problem
        .constraints
        .iter()
        .filter(|c| c.strict && c.is_lmi())
    {
        let mu = c.margin.unwrap_or(global_margin);
        let n = c.matrix.rows;
        for i in 0..n {
            let e = c.matrix.get(i, i);
            let d = e
                .terms
                .iter()
                .fold(e.constant.abs(), |a, t| a.max(t.1.abs()));
            let Some(span) = stmt_span(spec, &c.name) else {
                continue;
            };
            if e.terms.is_empty() && e.constant == 0.0 {
                // M ≻ 0 (or ≺ 0) needs every diagonal entry nonzero.
                out.push(
                    Diagnostic::warning(
                        codes::STRICT_ZERO_DIAGONAL,
                        format!(
                            "strict constraint `{}` can never hold: its diagonal entry ({}, {}) is structurally zero",
                            c.name,
                            i + 1,
                            i + 1
                        ),
                    )
                    .at(span, "a definite matrix has no zero diagonal entry")
                    .with_help("write it non-strict (`<=`/`>=`): the solver's reduction then turns the zero block's row and column into equalities"),
                );
                break;
            }
            if !e.terms.is_empty() && e.constant != 0.0 && mu * d > e.constant.abs() {
                out.push(
                    Diagnostic::warning(
                        codes::MARGIN_SWAMPS,
                        format!(
                            "the margin of `{}` swamps its explicit constant {} in diagonal entry ({}, {}): margin·scale = {}",
                            c.name,
                            fmt_value(e.constant),
                            i + 1,
                            i + 1,
                            fmt_value(mu * d)
                        ),
                    )
                    .at(span, "margins are relative to each entry's largest coefficient")
                    .with_note("the constraint is imposed as M >= margin·D (D the diagonal of coefficient magnitudes); a smaller `margin` keeps the small block meaningful"),
                );
                break;
            }
        }
    }
    if !problem.options.contains_key("margin")
        && let Some(first) = problem
            .constraints
            .iter()
            .find(|c| c.strict && c.margin.is_none())
    {
        let n = problem
            .constraints
            .iter()
            .filter(|c| c.strict && c.margin.is_none())
            .count();
        if let Some(span) = stmt_span(spec, &first.name) {
            out.push(
                Diagnostic::warning(
                    codes::STRICT_NO_MARGIN,
                    format!(
                        "{n} strict inequalit{} imposed with the default relative margin 1e-6",
                        if n == 1 { "y is" } else { "ies are" }
                    ),
                )
                .at(span, "strict, with no explicit margin")
                .with_note("strict definiteness has no numerical meaning: `M > 0` is solved as `M >= margin*D`, D the diagonal magnitudes of M")
                .with_help("set `option margin = 1e-6;` (or `lmi name (margin = ...): ...`) to make the choice explicit"),
            );
        }
    }
    out
}
