//! Desugaring: the prelude and `synth` declarations → ordinary `var`, `let` and `def`
//! statements.
//!
//! Source: `synth K: outfb(A, B, C) vars (P, Q, Ah, Bh, Ch, Dh);`
//! Target (Eq. (35)-(37) of the paper, with X̃ = Π₁ᵀ P̃ Π₁ and 𝒜 = Π₁ᵀ P̃ Ã Π₁):
//! ```text
//! var P, Q: sym(n);  var Ah: full(n, n);  var Bh: full(n, ny);
//! var Ch: full(nu, n);  var Dh: full(nu, ny);
//! let K.X = [Q, I; I, P];
//! let K.A = [A*Q + B*Ch, A + B*Dh*C; Ah, P*A + Bh*C];
//! def K.B(Bw, Dyw) = [Bw + B*Dh*Dyw; P*Bw + Bh*Dyw];        // Π₁ᵀ P̃ B̃
//! def K.C(Cz, Dzu) = [Cz*Q + Dzu*Ch, Cz + Dzu*Dh*C];         // C̃ Π₁
//! def K.D(Dzw, Dzu, Dyw) = Dzw + Dzu*Dh*Dyw;                // D̃
//! ```
//! `statefb(A, B) vars (Y, W)` gives K.X = Y, K.A = A*Y + B*W, K.C(Cz, Dzu) = Cz*Y + Dzu*W
//! (X-form, K = W Y⁻¹); `pgain(A0, B0) vars (p, w)` gives K.X = p, K.A = p*A0 + B0*w,
//! K.S(M0, M1) = p*M0 + M1*w (a one-state system with a scalar Lyapunov variable, K = w/p).
//! The generated text is a source file of its own (`<synth K>`), so diagnostics inside
//! it show the formulas; the plant arguments are substituted as syntax trees.

use crate::ast::*;
use crate::diagnostics::{Diagnostic, codes, did_you_mean};
use crate::span::SourceSet;

/// One synth kind: its name, plant argument roles, variable roles and generated text.
pub struct SynthTemplate {
    pub kind: &'static str,
    pub args: &'static [&'static str],
    pub vars: &'static [&'static str],
    text: &'static str,
}

pub const TEMPLATES: &[SynthTemplate] = &[
    SynthTemplate {
        kind: "outfb",
        args: &["A", "B", "C"],
        vars: &["P", "Q", "Ah", "Bh", "Ch", "Dh"],
        text: "var {P}: sym(rows(__A));\n\
               var {Q}: sym(rows(__A));\n\
               var {Ah}: full(rows(__A), rows(__A));\n\
               var {Bh}: full(rows(__A), rows(__C));\n\
               var {Ch}: full(cols(__B), rows(__A));\n\
               var {Dh}: full(cols(__B), rows(__C));\n\
               let {K}.X = [{Q}, I; I, {P}];\n\
               let {K}.A = [__A*{Q} + __B*{Ch}, __A + __B*{Dh}*__C; {Ah}, {P}*__A + {Bh}*__C];\n\
               def {K}.B(__bw, __dyw) = [__bw + __B*{Dh}*__dyw; {P}*__bw + {Bh}*__dyw];\n\
               def {K}.C(__cz, __dzu) = [__cz*{Q} + __dzu*{Ch}, __cz + __dzu*{Dh}*__C];\n\
               def {K}.D(__dzw, __dzu, __dyw) = __dzw + __dzu*{Dh}*__dyw;\n",
    },
    SynthTemplate {
        kind: "statefb",
        args: &["A", "B"],
        vars: &["Y", "W"],
        text: "var {Y}: sym(rows(__A));\n\
               var {W}: full(cols(__B), rows(__A));\n\
               let {K}.X = {Y};\n\
               let {K}.A = __A*{Y} + __B*{W};\n\
               def {K}.C(__cz, __dzu) = __cz*{Y} + __dzu*{W};\n",
    },
    SynthTemplate {
        kind: "pgain",
        args: &["A0", "B0"],
        vars: &["p", "w"],
        text: "var {p}: scalar;\n\
               var {w}: full(cols(__B), 1);\n\
               let {K}.X = {p};\n\
               let {K}.A = {p}*__A + __B*{w};\n\
               def {K}.S(__m0, __m1) = {p}*__m0 + __m1*{w};\n",
    },
];

pub fn template(kind: &str) -> Option<&'static SynthTemplate> {
    TEMPLATES.iter().find(|t| t.kind == kind)
}

pub use lmi_ir::reading::Frame;

/// The text of a synth kind in original coordinates. The recovered matrices are the
/// names `K.__Ac`, `K.__Bc`, `K.__Cc`, `K.__Dc`, `K.__Pt` (outfb), `K.__K`, `K.__Y`
/// (statefb) and `K.__K`, `K.__p` (pgain), bound by the caller.
fn original_text(kind: &str, frame: Frame) -> &'static str {
    match (kind, frame) {
        ("outfb", Frame::System) => {
            "let {K}.X = eye(2*rows(__A));\n\
             let {K}.A = [__A + __B*{K}.__Dc*__C, __B*{K}.__Cc; {K}.__Bc*__C, {K}.__Ac];\n\
             def {K}.B(__bw, __dyw) = [__bw + __B*{K}.__Dc*__dyw; {K}.__Bc*__dyw];\n\
             def {K}.C(__cz, __dzu) = [__cz + __dzu*{K}.__Dc*__C, __dzu*{K}.__Cc];\n\
             def {K}.D(__dzw, __dzu, __dyw) = __dzw + __dzu*{K}.__Dc*__dyw;\n"
        }
        ("outfb", Frame::Lyapunov) => {
            "let {K}.X = {K}.__Pt;\n\
             let {K}.A = {K}.__Pt*[__A + __B*{K}.__Dc*__C, __B*{K}.__Cc; {K}.__Bc*__C, {K}.__Ac];\n\
             def {K}.B(__bw, __dyw) = {K}.__Pt*[__bw + __B*{K}.__Dc*__dyw; {K}.__Bc*__dyw];\n\
             def {K}.C(__cz, __dzu) = [__cz + __dzu*{K}.__Dc*__C, __dzu*{K}.__Cc];\n\
             def {K}.D(__dzw, __dzu, __dyw) = __dzw + __dzu*{K}.__Dc*__dyw;\n"
        }
        ("outfb", Frame::Congruence) => {
            "let {K}.X = {K}.__T'*{K}.__Pt*{K}.__T;\n\
             let {K}.A = {K}.__T'*{K}.__Pt*[__A + __B*{K}.__Dc*__C, __B*{K}.__Cc; {K}.__Bc*__C, {K}.__Ac]*{K}.__T;\n\
             def {K}.B(__bw, __dyw) = {K}.__T'*{K}.__Pt*[__bw + __B*{K}.__Dc*__dyw; {K}.__Bc*__dyw];\n\
             def {K}.C(__cz, __dzu) = [__cz + __dzu*{K}.__Dc*__C, __dzu*{K}.__Cc]*{K}.__T;\n\
             def {K}.D(__dzw, __dzu, __dyw) = __dzw + __dzu*{K}.__Dc*__dyw;\n"
        }
        ("outfb", Frame::Analysis) => {
            "var {K}__Pt: sym(2*rows(__A));\n\
             let {K}.X = {K}__Pt;\n\
             let {K}.A = {K}__Pt*[__A + __B*{K}.__Dc*__C, __B*{K}.__Cc; {K}.__Bc*__C, {K}.__Ac];\n\
             def {K}.B(__bw, __dyw) = {K}__Pt*[__bw + __B*{K}.__Dc*__dyw; {K}.__Bc*__dyw];\n\
             def {K}.C(__cz, __dzu) = [__cz + __dzu*{K}.__Dc*__C, __dzu*{K}.__Cc];\n\
             def {K}.D(__dzw, __dzu, __dyw) = __dzw + __dzu*{K}.__Dc*__dyw;\n"
        }
        ("statefb", Frame::Analysis) => {
            "var {K}__Y: sym(rows(__A));\n\
             let {K}.X = {K}__Y;\n\
             let {K}.A = (__A + __B*{K}.__K)*{K}__Y;\n\
             def {K}.C(__cz, __dzu) = (__cz + __dzu*{K}.__K)*{K}__Y;\n"
        }
        (_, Frame::Analysis) => {
            "var {K}__p: scalar;\n\
             let {K}.X = {K}__p;\n\
             let {K}.A = {K}__p*(__A + __B*{K}.__K);\n\
             def {K}.S(__m0, __m1) = {K}__p*(__m0 + __m1*{K}.__K);\n"
        }
        ("statefb", Frame::System) => {
            "let {K}.X = eye(rows(__A));\n\
             let {K}.A = __A + __B*{K}.__K;\n\
             def {K}.C(__cz, __dzu) = __cz + __dzu*{K}.__K;\n"
        }
        ("statefb", Frame::Lyapunov | Frame::Congruence) => {
            "let {K}.X = {K}.__Y;\n\
             let {K}.A = (__A + __B*{K}.__K)*{K}.__Y;\n\
             def {K}.C(__cz, __dzu) = (__cz + __dzu*{K}.__K)*{K}.__Y;\n"
        }
        ("pgain", Frame::System) => {
            "let {K}.X = 1;\n\
             let {K}.A = __A + __B*{K}.__K;\n\
             def {K}.S(__m0, __m1) = __m0 + __m1*{K}.__K;\n"
        }
        (_, Frame::Lyapunov | Frame::Congruence) => {
            "let {K}.X = {K}.__p;\n\
             let {K}.A = {K}.__p*(__A + __B*{K}.__K);\n\
             def {K}.S(__m0, __m1) = {K}.__p*(__m0 + __m1*{K}.__K);\n"
        }
        (_, Frame::System) => "",
    }
}

const PLACEHOLDERS: [&str; 3] = ["__A", "__B", "__C"];

fn substitute(e: &mut Expr, args: &[Expr]) {
    match &mut e.kind {
        ExprKind::Name(n) => {
            if let Some(k) = PLACEHOLDERS.iter().position(|p| p == n)
                && let Some(a) = args.get(k)
            {
                *e = a.clone();
            }
        }
        ExprKind::Number(_) => {}
        ExprKind::Neg(a) | ExprKind::Transpose(a) => substitute(a, args),
        ExprKind::Binary(_, a, b) => {
            substitute(a, args);
            substitute(b, args);
        }
        ExprKind::Index(a, idx) => {
            substitute(a, args);
            for i in idx {
                match i {
                    IndexArg::At(x) => substitute(x, args),
                    IndexArg::Range(lo, hi) => {
                        for x in lo.iter_mut().chain(hi.iter_mut()) {
                            substitute(x, args);
                        }
                    }
                }
            }
        }
        ExprKind::Call(_, xs) => xs.iter_mut().for_each(|x| substitute(x, args)),
        ExprKind::Block(rows) => {
            for r in rows {
                for el in r {
                    if let BlockElem::Expr(x) = el {
                        substitute(x, args);
                    }
                }
            }
        }
    }
}

fn substitute_stmt(s: &mut Stmt, args: &[Expr]) {
    match &mut s.kind {
        StmtKind::Var { ty, .. } => match ty {
            VarType::Scalar => {}
            VarType::Sym(n) | VarType::Diag(n) => substitute(n, args),
            VarType::Full(n, m) => {
                substitute(n, args);
                if let Some(m) = m {
                    substitute(m, args);
                }
            }
        },
        StmtKind::Let { value, .. } => substitute(value, args),
        StmtKind::Def { body, .. } => substitute(body, args),
        _ => {}
    }
}

/// What each statement of the desugared spec is: written by the user, from the prelude,
/// or generated by the `synth` declaration of the given name.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Origin {
    User,
    Prelude,
    Synth(String),
}

/// The prelude's templates (those the user does not define) followed by the user's
/// statements with every `synth` expanded in place (the `synth` statement itself first).
pub fn desugar(
    spec: &Spec,
    prelude: &Spec,
    sources: &mut SourceSet,
) -> (Spec, Vec<Origin>, Vec<Diagnostic>) {
    desugar_in(spec, prelude, sources, None)
}

/// [`desugar`], with the synth quantities in original coordinates when `frame` is
/// given (the variable declarations are kept, so that variable ids do not change).
pub fn desugar_in(
    spec: &Spec,
    prelude: &Spec,
    sources: &mut SourceSet,
    frame: Option<Frame>,
) -> (Spec, Vec<Origin>, Vec<Diagnostic>) {
    let user_names: std::collections::HashSet<&str> = spec
        .stmts
        .iter()
        .filter_map(|s| match &s.kind {
            StmtKind::Def { name, .. }
            | StmtKind::Let { name, .. }
            | StmtKind::Param { name, .. } => Some(name.name.as_str()),
            _ => None,
        })
        .collect();
    let mut stmts = Vec::new();
    let mut origins = Vec::new();
    let mut diags = Vec::new();
    for s in &prelude.stmts {
        if let StmtKind::Def { name, .. } = &s.kind
            && user_names.contains(name.name.as_str())
        {
            continue;
        }
        stmts.push(s.clone());
        origins.push(Origin::Prelude);
    }
    for s in &spec.stmts {
        let StmtKind::Synth {
            name,
            kind,
            args,
            vars,
        } = &s.kind
        else {
            stmts.push(s.clone());
            origins.push(Origin::User);
            continue;
        };
        let Some(t) = template(&kind.name) else {
            let mut d = Diagnostic::error(
                codes::UNKNOWN_FUNCTION,
                format!("unknown change of variables `{}`", kind.name),
            )
            .at(kind.span, "not a synth kind")
            .with_note("the kinds are `outfb(A, B, C)`, `statefb(A, B)` and `pgain(A0, B0)`");
            if let Some(k) = did_you_mean(&kind.name, TEMPLATES.iter().map(|t| t.kind)) {
                d = d.with_help(format!("did you mean `{k}`?"));
            }
            diags.push(d);
            continue;
        };
        let mut bad = false;
        if args.len() != t.args.len() {
            diags.push(
                Diagnostic::error(
                    codes::ARITY,
                    format!(
                        "`{}` takes the plant matrices ({}), found {} argument{}",
                        t.kind,
                        t.args.join(", "),
                        args.len(),
                        if args.len() == 1 { "" } else { "s" }
                    ),
                )
                .at(kind.span.to(args.last().map_or(kind.span, |a| a.span)), ""),
            );
            bad = true;
        }
        if vars.len() != t.vars.len() {
            diags.push(
                Diagnostic::error(
                    codes::ARITY,
                    format!(
                        "`{}` introduces {} variables ({}), found {} name{}",
                        t.kind,
                        t.vars.len(),
                        t.vars.join(", "),
                        vars.len(),
                        if vars.len() == 1 { "" } else { "s" }
                    ),
                )
                .at(
                    vars.first()
                        .map_or(s.span, |v| v.span)
                        .to(vars.last().map_or(s.span, |v| v.span)),
                    "",
                )
                .with_help(format!("name them, e.g. `vars ({})`", t.vars.join(", "))),
            );
            bad = true;
        }
        if bad {
            continue;
        }
        let template_text = match frame {
            None => t.text.to_string(),
            Some(f) => {
                // The declarations of the transformed variables, then the quantities in
                // original coordinates.
                let decls: String = t
                    .text
                    .lines()
                    .filter(|l| l.starts_with("var "))
                    .map(|l| format!("{l}\n"))
                    .collect();
                decls + original_text(t.kind, f)
            }
        };
        let mut text = template_text.replace("{K}", &name.name);
        for (role, v) in t.vars.iter().zip(vars) {
            text = text.replace(&format!("{{{role}}}"), &v.name);
        }
        let file = sources.add(format!("<synth {}: {}>", name.name, t.kind), text.clone());
        let (mut generated, gd) = crate::syntax::parse_spec(&text, file);
        if !gd.is_empty() {
            diags.push(
                Diagnostic::error(
                    codes::INTERNAL,
                    "internal error: a synth template does not parse",
                )
                .at(s.span, ""),
            );
            diags.extend(gd);
            continue;
        }
        stmts.push(s.clone());
        origins.push(Origin::User);
        for mut g in std::mem::take(&mut generated.stmts) {
            // Variables get the user's spans so that reports point at the declaration.
            if let StmtKind::Var { names, .. } = &mut g.kind {
                for n in names.iter_mut() {
                    if let Some(v) = vars.iter().find(|v| v.name == n.name) {
                        n.span = v.span;
                    }
                }
            }
            substitute_stmt(&mut g, args);
            stmts.push(g);
            origins.push(Origin::Synth(name.name.clone()));
        }
    }
    (
        Spec {
            stmts,
            broken_names: spec.broken_names.clone(),
        },
        origins,
        diags,
    )
}
