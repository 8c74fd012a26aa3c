//! The deterministic text of a compiled problem, the snapshot `lmi-conic/1`
//! ([`conic_to_text`], `--emit conic`), numbers in the report format. (The IR's own
//! text, which the rewrite tests use, is `lmi_ir::text::problem_to_text`.)
//!
//! Stage: `&LmiProblem` + [`Compiled`] → `String`. Same input, same bytes.
//!
//! Numbers: [`fmt_report`] (7 significant digits, documented in `lmi_ir::numfmt`).
//!
//! Indices: unknowns `x0, x1, …` and solver rows are 0-based (as handed to the
//! solver); matrix entries `(i,j)` and source names `P[1,2]` are 1-based (as the
//! user writes them).

use std::fmt::Write as _;

use lmi_ir::ir::{Constraint, LinExpr, LmiProblem, Relation, Sense, VarKind};
use lmi_ir::numfmt::fmt_report;

use crate::compile::Compiled;
use crate::conic::Cone;

/// Version tag on the first line of [`conic_to_text`].
pub const CONIC_FORMAT: &str = "lmi-conic/1";

/// Appends ` + c*x3`, ` - x4`, … for one term (`first`: no leading operator).
fn push_term(out: &mut String, coef: f64, var: &str, first: bool) {
    let (neg, mag) = if coef < 0.0 {
        (true, -coef)
    } else {
        (false, coef)
    };
    match (first, neg) {
        (true, true) => out.push('-'),
        (true, false) => {}
        (false, true) => out.push_str(" - "),
        (false, false) => out.push_str(" + "),
    }
    if mag != 1.0 {
        out.push_str(&fmt_report(mag));
        out.push('*');
    }
    out.push_str(var);
}

/// `const + coef*x…` with unknowns written `x<id>`; `0` for a structurally zero entry.
pub fn lin_to_text(e: &LinExpr) -> String {
    lin_to_text_as(e, "x")
}

/// [`lin_to_text`] with unknowns written `<prefix><id>`.
fn lin_to_text_as(e: &LinExpr, prefix: &str) -> String {
    let mut out = String::new();
    let mut first = true;
    if e.constant != 0.0 {
        out.push_str(&fmt_report(e.constant));
        first = false;
    }
    for &(id, c) in &e.terms {
        push_term(&mut out, c, &format!("{prefix}{id}"), first);
        first = false;
    }
    if first {
        out.push('0');
    }
    out
}

fn kind_text(k: VarKind) -> &'static str {
    match k {
        VarKind::Scalar => "scalar",
        VarKind::Sym => "sym",
        VarKind::Full => "full",
        VarKind::Diag => "diag",
    }
}

fn relation_text(r: Relation, strict: bool) -> &'static str {
    match (r, strict) {
        (Relation::Psd, false) => "psd (M >= 0)",
        (Relation::Psd, true) => "strict psd (M > 0)",
        (Relation::Nsd, false) => "nsd (M <= 0)",
        (Relation::Nsd, true) => "strict nsd (M < 0)",
        (Relation::Eq, _) => "eq (M == 0)",
    }
}

fn write_variables(out: &mut String, p: &LmiProblem) {
    let _ = writeln!(out, "variables {}", p.num_vars());
    for d in &p.decls {
        let shape = match d.kind {
            VarKind::Scalar => String::new(),
            _ => format!(" {}x{}", d.rows, d.cols),
        };
        let _ = writeln!(
            out,
            "  {}: {}{}, line {}, unknowns {}",
            d.name,
            kind_text(d.kind),
            shape,
            d.loc.line,
            d.count
        );
        for id in d.first..d.first + d.count {
            let _ = writeln!(out, "    x{id} = {}", p.scalar_name(id));
        }
    }
}

/// The exact elimination of equalities: the solver's unknowns (columns) and the
/// eliminated unknowns as affine forms in them (coefficients rounded for reading).
fn write_elimination(out: &mut String, p: &LmiProblem, e: &crate::eliminate::Elimination) {
    if e.is_identity() {
        return;
    }
    let col_of = e.column_of();
    let _ = writeln!(
        out,
        "solver unknowns {} (y: the free unknowns after exact elimination of the equalities)",
        e.columns.len()
    );
    for (k, &v) in e.columns.iter().enumerate() {
        let _ = writeln!(out, "  y{k} = x{v} = {}", p.scalar_name(v));
    }
    if !e.pivots.is_empty() {
        let _ = writeln!(
            out,
            "eliminated unknowns {} (exact rationals, shown rounded)",
            e.pivots.len()
        );
    }
    for piv in &e.pivots {
        let form = LinExpr {
            constant: crate::eliminate::to_f64(&piv.constant),
            terms: piv
                .terms
                .iter()
                .filter_map(|(id, c)| col_of[*id].map(|k| (k, crate::eliminate::to_f64(c))))
                .collect(),
        };
        let text = lin_to_text_as(&form, "y");
        let _ = writeln!(out, "  x{} = {} = {text}", piv.var, p.scalar_name(piv.var));
    }
    for &v in &e.unused {
        let _ = writeln!(
            out,
            "  x{v} = {} = 0 (in no constraint after the elimination)",
            p.scalar_name(v)
        );
    }
}

fn write_objective(out: &mut String, p: &LmiProblem) {
    match &p.objective {
        None => {
            let _ = writeln!(out, "objective none (feasibility problem)");
        }
        Some(o) => {
            let sense = match o.sense {
                Sense::Minimize => "minimize",
                Sense::Maximize => "maximize",
            };
            let _ = writeln!(
                out,
                "objective {sense} {}  (line {})",
                lin_to_text(&o.expr),
                o.loc.line
            );
        }
    }
}

/// The entries of a constraint's matrix as `(i,j)  expr` lines: the upper triangle
/// of an LMI or of a symmetric square equality, every entry otherwise.
fn write_entries(out: &mut String, c: &Constraint, indent: &str) {
    let m = &c.matrix;
    let upper = c.is_lmi()
        || (m.rows == m.cols && (0..m.rows).all(|i| (0..i).all(|j| m.get(i, j) == m.get(j, i))));
    for i in 0..m.rows {
        let j0 = if upper { i } else { 0 };
        for j in j0..m.cols {
            let _ = writeln!(
                out,
                "{indent}({},{})  {}",
                i + 1,
                j + 1,
                lin_to_text(m.get(i, j))
            );
        }
    }
}

fn write_partition(out: &mut String, c: &Constraint, indent: &str) {
    if let Some(p) = &c.partition {
        let sizes = |s: &[usize]| {
            s.iter()
                .map(|v| v.to_string())
                .collect::<Vec<_>>()
                .join("+")
        };
        let _ = writeln!(
            out,
            "{indent}blocks rows {} cols {}",
            sizes(&p.row_sizes),
            sizes(&p.col_sizes)
        );
        for l in &p.labels {
            let _ = writeln!(
                out,
                "{indent}  [{},{}] `{}` line {}",
                l.bi + 1,
                l.bj + 1,
                l.text,
                l.loc.line
            );
        }
    }
}

/// The `lmi-conic/1` text of a compiled problem (see STYLE.md, "Snapshots of
/// compiled problems"). `original` is the problem as written (for names and lines).
pub fn conic_to_text(original: &LmiProblem, compiled: &Compiled) -> String {
    let conic = &compiled.conic;
    let prov = &compiled.provenance;
    let mut out = String::new();
    let _ = writeln!(out, "{CONIC_FORMAT}");
    let _ = writeln!(out, "# file: {}", original.file);
    let _ = writeln!(
        out,
        "# form: minimize q'x subject to A x + s = b, s in K (product of the cones below);"
    );
    let _ = writeln!(out, "#       user objective = obj_sign * q'x + obj_const");
    let _ = writeln!(
        out,
        "# psd(n) rows: svec of the upper triangle, column by column, entry (i,j) (1-based, i<=j)"
    );
    let _ = writeln!(
        out,
        "#       at cone row j(j-1)/2 + i - 1; off-diagonal rows scaled by sqrt(2)"
    );
    let _ = writeln!(
        out,
        "# every cone's slack s = b - A x is svec(M(x)) (psd, ==), svec(-M(x)) (nsd), minus mu*svec(D) if strict"
    );
    let _ = writeln!(
        out,
        "# numbers: integers exact, others 7 significant digits; unknowns and rows 0-based, entries 1-based"
    );
    out.push('\n');
    write_variables(&mut out, original);
    write_elimination(&mut out, original, &compiled.elimination);
    out.push('\n');
    write_objective(&mut out, original);
    // Solver unknowns are `x` without elimination, `y` with it (see above).
    let col = if compiled.elimination.is_identity() {
        "x"
    } else {
        "y"
    };
    let mut q = String::new();
    let mut first = true;
    for (id, &v) in conic.q.iter().enumerate() {
        if v != 0.0 {
            push_term(&mut q, v, &format!("{col}{id}"), first);
            first = false;
        }
    }
    if first {
        q.push('0');
    }
    let _ = writeln!(
        out,
        "  conic: q'x = {q}, obj_sign {}, obj_const {}",
        fmt_report(conic.obj_sign),
        fmt_report(conic.obj_const)
    );
    if compiled.reduction_applied || !compiled.notes.is_empty() {
        out.push('\n');
        for n in &compiled.notes {
            let _ = writeln!(out, "note: {n}");
        }
    }

    // The rewritten constraints are not kept in `compiled` (only their shapes); the
    // reduction is deterministic, so it is re-run here for the text.
    let reduction = compiled
        .reduction_applied
        .then(|| crate::reduce::reduce(original));
    let rewritten: Vec<&Constraint> = match &reduction {
        Some(r) => r.constraints.iter().map(|c| c.as_ref()).collect(),
        None => original.constraints.iter().collect(),
    };
    for origin in &prov.cones {
        let c = rewritten[origin.constraint];
        out.push('\n');
        let _ = writeln!(
            out,
            "constraint `{}`  line {}  {}  rows {}..{}",
            origin.name, origin.loc.line, origin.cone, origin.rows.start, origin.rows.end
        );
        let orig_name = &original.constraints[origin.original].name;
        let _ = writeln!(
            out,
            "  relation {}{}",
            relation_text(origin.relation, origin.strict),
            if origin.sign < 0.0 {
                ", compiled as -M(x) >= 0"
            } else {
                ""
            }
        );
        if origin.reduced {
            let _ = writeln!(out, "  derived from `{orig_name}` by reduction");
        }
        match &origin.margin {
            Some(m) => {
                let (lo, hi) = m.d_range();
                let _ = writeln!(
                    out,
                    "  margin mu {} (relative), D = diag(d), d in [{}, {}]",
                    fmt_report(m.mu),
                    fmt_report(lo),
                    fmt_report(hi)
                );
            }
            None => {
                let _ = writeln!(out, "  margin none");
            }
        }
        write_partition(&mut out, c, "  ");
        let _ = writeln!(out, "  entries of M (unscaled):");
        write_entries(&mut out, c, "    ");
        let _ = writeln!(out, "  rows (row, original entry, b | A):");
        for r in origin.rows.clone() {
            let ro = &prov.rows[r];
            let mut line = format!(
                "    {r:>4}  ({},{})  {} |",
                ro.original_entry.0 + 1,
                ro.original_entry.1 + 1,
                fmt_report(conic.b[r])
            );
            let mut any = false;
            for (c, v) in conic.row(r) {
                if !any {
                    line.push(' ');
                }
                push_term(&mut line, v, &format!("{col}{c}"), !any);
                any = true;
            }
            if !any {
                line.push_str(" 0");
            }
            let _ = writeln!(out, "{line}");
        }
    }

    out.push('\n');
    let count = |f: fn(&Cone) -> bool| conic.cones.iter().filter(|c| f(c)).count();
    let max_psd = conic
        .cones
        .iter()
        .filter_map(|c| match c {
            Cone::Psd(n) => Some(*n),
            _ => None,
        })
        .max()
        .unwrap_or(0);
    let range = |vals: &mut dyn Iterator<Item = f64>| -> String {
        let (lo, hi) = vals
            .filter(|v| *v != 0.0)
            .map(f64::abs)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v), hi.max(v))
            });
        if lo.is_finite() {
            format!("[{}, {}]", fmt_report(lo), fmt_report(hi))
        } else {
            "none".into()
        }
    };
    let _ = writeln!(
        out,
        "stats: vars {}, rows {}, cones {} (zero {}, nonneg {}, psd {}, largest psd {}), nnz(A) {}, |A| {}, |b| {}, |q| {}",
        conic.n_vars,
        conic.n_rows(),
        conic.cones.len(),
        count(|c| matches!(c, Cone::Zero(_))),
        count(|c| matches!(c, Cone::Nonneg(_))),
        count(|c| matches!(c, Cone::Psd(_))),
        max_psd,
        conic.nnz(),
        range(&mut conic.a_val.iter().copied()),
        range(&mut conic.b.iter().copied()),
        range(&mut conic.q.iter().copied()),
    );
    out
}
