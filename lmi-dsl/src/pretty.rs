//! Readable, deterministic text for the stages: the AST (`--emit ast`) and the IR
//! (`--emit ir`). Both are versioned (`lmi-ast/1`, `lmi-ir/1`) and used by snapshots.
//!
//! Numbers follow [`crate::numfmt::fmt_value`]; expressions print fully parenthesised
//! where precedence would otherwise be implicit, so the tree is visible in the text.

use crate::ast::*;
use crate::ir::{self, LinExpr, LmiProblem, Relation, VarKind};
use crate::numfmt::fmt_value;
use crate::span::SourceSet;

pub fn expr_to_string(e: &Expr) -> String {
    match &e.kind {
        ExprKind::Number(x) => fmt_value(*x),
        ExprKind::Name(n) => n.clone(),
        ExprKind::Neg(a) => format!("(-{})", expr_to_string(a)),
        ExprKind::Binary(op, a, b) => format!(
            "({} {} {})",
            expr_to_string(a),
            op.symbol(),
            expr_to_string(b)
        ),
        ExprKind::Transpose(a) => format!("{}'", expr_to_string(a)),
        ExprKind::Index(a, args) => {
            let parts: Vec<String> = args
                .iter()
                .map(|x| match x {
                    IndexArg::At(e) => expr_to_string(e),
                    IndexArg::Range(lo, hi) => format!(
                        "{}:{}",
                        lo.as_ref().map(expr_to_string).unwrap_or_default(),
                        hi.as_ref().map(expr_to_string).unwrap_or_default()
                    ),
                })
                .collect();
            format!("{}[{}]", expr_to_string(a), parts.join(", "))
        }
        ExprKind::Call(f, args) => {
            let parts: Vec<String> = args.iter().map(expr_to_string).collect();
            format!("{}({})", f.name, parts.join(", "))
        }
        ExprKind::Block(rows) => {
            let rs: Vec<String> = rows
                .iter()
                .map(|r| {
                    r.iter()
                        .map(|el| match el {
                            BlockElem::Star(_) => "*".to_string(),
                            BlockElem::Expr(e) => expr_to_string(e),
                        })
                        .collect::<Vec<_>>()
                        .join(", ")
                })
                .collect();
            format!("[{}]", rs.join("; "))
        }
    }
}

/// The AST as text: one statement per line, prefixed by its source position.
pub fn spec_to_text(spec: &Spec, sources: &SourceSet) -> String {
    let mut out = String::from("lmi-ast/1\n");
    for s in &spec.stmts {
        let loc = sources.loc(s.span);
        let body = match &s.kind {
            StmtKind::Param { name, ty, value } => {
                let mut t = format!("param {}", name.name);
                if let Some(ty) = ty {
                    t.push_str(": ");
                    t.push_str(&match ty {
                        ParamType::Scalar => "scalar".to_string(),
                        ParamType::Vector(n) => format!("vector({})", expr_to_string(n)),
                        ParamType::Matrix(n, m) => {
                            format!("matrix({}, {})", expr_to_string(n), expr_to_string(m))
                        }
                    });
                }
                if let Some(v) = value {
                    t.push_str(&format!(" = {}", expr_to_string(v)));
                }
                t
            }
            StmtKind::Var { names, ty } => {
                let ns: Vec<&str> = names.iter().map(|n| n.name.as_str()).collect();
                let ty = match ty {
                    VarType::Scalar => "scalar".to_string(),
                    VarType::Sym(n) => format!("sym({})", expr_to_string(n)),
                    VarType::Diag(n) => format!("diag({})", expr_to_string(n)),
                    VarType::Full(n, None) => format!("full({})", expr_to_string(n)),
                    VarType::Full(n, Some(m)) => {
                        format!("full({}, {})", expr_to_string(n), expr_to_string(m))
                    }
                };
                format!("var {}: {ty}", ns.join(", "))
            }
            StmtKind::Let { name, value } => {
                format!("let {} = {}", name.name, expr_to_string(value))
            }
            StmtKind::Def { name, params, body } => {
                let ps: Vec<&str> = params.iter().map(|p| p.name.as_str()).collect();
                format!(
                    "def {}({}) = {}",
                    name.name,
                    ps.join(", "),
                    expr_to_string(body)
                )
            }
            StmtKind::Lmi {
                name,
                opts,
                lhs,
                rel,
                rhs,
                ..
            } => {
                let o = if opts.is_empty() {
                    String::new()
                } else {
                    let os: Vec<String> = opts
                        .iter()
                        .map(|(n, v)| format!("{} = {}", n.name, expr_to_string(v)))
                        .collect();
                    format!(" ({})", os.join(", "))
                };
                format!(
                    "lmi {}{o}: {} {} {}",
                    name.name,
                    expr_to_string(lhs),
                    rel.symbol(),
                    expr_to_string(rhs)
                )
            }
            StmtKind::Objective { maximize, expr } => format!(
                "{} {}",
                if *maximize { "maximize" } else { "minimize" },
                expr_to_string(expr)
            ),
            StmtKind::Option { name, value, .. } => format!(
                "option {} = {}",
                name.name,
                match value {
                    OptionValueAst::Number(x) => fmt_value(*x),
                    OptionValueAst::Word(w) => w.clone(),
                }
            ),
            StmtKind::Synth {
                name,
                kind,
                args,
                vars,
            } => {
                let a: Vec<String> = args.iter().map(expr_to_string).collect();
                let v: Vec<&str> = vars.iter().map(|x| x.name.as_str()).collect();
                format!(
                    "synth {}: {}({}) vars ({})",
                    name.name,
                    kind.name,
                    a.join(", "),
                    v.join(", ")
                )
            }
        };
        out.push_str(&format!("{:>4}:{:<3} {body}\n", loc.line, loc.col));
    }
    out
}

/// `2*P[1,2] - t + 1`: terms by variable id, then the constant.
pub fn lin_to_string(e: &LinExpr, p: &LmiProblem) -> String {
    let mut s = String::new();
    for (k, &(id, c)) in e.terms.iter().enumerate() {
        let name = p.scalar_name(id);
        let (sign, mag) = if c < 0.0 { ("-", -c) } else { ("+", c) };
        if k == 0 {
            if sign == "-" {
                s.push('-');
            }
        } else {
            s.push_str(&format!(" {sign} "));
        }
        if mag == 1.0 {
            s.push_str(&name);
        } else {
            s.push_str(&format!("{}*{name}", fmt_value(mag)));
        }
    }
    if e.constant != 0.0 || e.terms.is_empty() {
        if e.terms.is_empty() {
            s.push_str(&fmt_value(e.constant));
        } else if e.constant < 0.0 {
            s.push_str(&format!(" - {}", fmt_value(-e.constant)));
        } else {
            s.push_str(&format!(" + {}", fmt_value(e.constant)));
        }
    }
    s
}

fn kind_str(d: &ir::VarDecl) -> String {
    match d.kind {
        VarKind::Scalar => "scalar".into(),
        VarKind::Sym => format!("sym({})", d.rows),
        VarKind::Diag => format!("diag({})", d.rows),
        VarKind::Full => format!("full({}, {})", d.rows, d.cols),
    }
}

/// The IR as text: declarations, then each constraint's nonzero entries.
pub fn problem_to_text(p: &LmiProblem) -> String {
    let mut out = String::from("lmi-ir/1\n");
    out.push_str(&format!("file: {}\n", p.file));
    if !p.params.is_empty() {
        out.push_str("params:\n");
        for (n, m) in &p.params {
            let vals: Vec<String> = m.data.iter().map(|x| fmt_value(*x)).collect();
            if m.rows * m.cols == 1 {
                out.push_str(&format!("  {n} = {}\n", vals[0]));
            } else {
                let rows: Vec<String> = (0..m.rows)
                    .map(|i| vals[i * m.cols..(i + 1) * m.cols].join(", "))
                    .collect();
                out.push_str(&format!("  {n} = [{}]\n", rows.join("; ")));
            }
        }
    }
    out.push_str(&format!(
        "variables: {} scalars in {} declarations\n",
        p.scalars.len(),
        p.decls.len()
    ));
    for d in &p.decls {
        out.push_str(&format!(
            "  {}: {} at {}  (x{}..x{})\n",
            d.name,
            kind_str(d),
            d.loc,
            d.first,
            d.first + d.count.saturating_sub(1)
        ));
    }
    for c in &p.constraints {
        let rel = match c.relation {
            Relation::Psd if c.strict => ">",
            Relation::Psd => ">=",
            Relation::Nsd if c.strict => "<",
            Relation::Nsd => "<=",
            Relation::Eq => "==",
        };
        let kind = if c.relation == Relation::Eq {
            "equality"
        } else {
            "lmi"
        };
        let margin = match c.margin {
            Some(m) => format!(", margin {}", fmt_value(m)),
            None => String::new(),
        };
        let origin = match &c.origin {
            ir::ConstraintOrigin::User => String::new(),
            ir::ConstraintOrigin::Construct(c) => format!(", from `{}`", c.name()),
        };
        out.push_str(&format!(
            "{kind} {} at {}: {}x{} {rel} 0{margin}{origin}\n",
            c.name, c.loc, c.matrix.rows, c.matrix.cols
        ));
        if let Some(part) = &c.partition {
            let rs: Vec<String> = part.row_sizes.iter().map(|x| x.to_string()).collect();
            let cs: Vec<String> = part.col_sizes.iter().map(|x| x.to_string()).collect();
            out.push_str(&format!(
                "  blocks: rows [{}], cols [{}]\n",
                rs.join(", "),
                cs.join(", ")
            ));
        }
        let sym = c.relation != Relation::Eq;
        let mut zero = true;
        for i in 0..c.matrix.rows {
            let j0 = if sym { i } else { 0 };
            for j in j0..c.matrix.cols {
                let e = c.matrix.get(i, j);
                if e.is_zero() {
                    continue;
                }
                zero = false;
                out.push_str(&format!(
                    "  ({},{}) {}\n",
                    i + 1,
                    j + 1,
                    lin_to_string(e, p)
                ));
            }
        }
        if zero {
            out.push_str("  (all entries zero)\n");
        }
    }
    match &p.objective {
        Some(o) => out.push_str(&format!(
            "objective: {} {}\n",
            match o.sense {
                ir::Sense::Minimize => "minimize",
                ir::Sense::Maximize => "maximize",
            },
            lin_to_string(&o.expr, p)
        )),
        None => out.push_str("objective: none (feasibility)\n"),
    }
    if !p.options.is_empty() {
        out.push_str("options:\n");
        for (k, v) in &p.options {
            let val = match &v.value {
                ir::OptionValue::Number(x) => fmt_value(*x),
                ir::OptionValue::Word(w) => w.clone(),
            };
            out.push_str(&format!("  {k} = {val}\n"));
        }
    }
    out
}
