//! Readable, deterministic text for the stages: the AST (`--emit ast`) and the IR
//! (`--emit ir`). Both are versioned (`lmi-ast/1`, `lmi-ir/2`) and used by snapshots.
//!
//! Numbers follow [`crate::numfmt::fmt_value`]; expressions print fully parenthesised
//! where precedence would otherwise be implicit, so the tree is visible in the text.

use crate::ast::*;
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

/// The IR's text (`lmi-ir/2`) lives with the IR, in `lmi-ir`.
pub use lmi_ir::text::{lin_to_string, problem_to_text};
