//! Stage 2, resolve: name checks on the [`ast::Spec`], before any value is known.
//!
//! Input: the spec (after `synth` desugaring). Output: diagnostics only — unknown names
//! (with did-you-mean), names used before their definition, duplicates, unknown
//! functions and wrong arities, variables where a constant is required (`param`
//! values, sizes, indices, margins), unknown options and bad option values, and unused
//! names (warnings). Shape and value errors are the elaborator's.
//!
//! Param overrides (`--set NAME=EXPR`) are resolved here too, as if written in place of
//! the param's value: an override may use constants and the params declared before the
//! param it sets, nothing else. The elaborator evaluates an unknown name to
//! `Value::Error` without a diagnostic of its own, so every expression it evaluates
//! must pass through this stage.

use std::collections::HashMap;

use crate::ast::*;
use crate::builtins;
use crate::diagnostics::{Diagnostic, codes, did_you_mean};
use crate::elaborate::{OverrideValue, Overrides};
use crate::span::Span;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    Param,
    Var,
    Let,
    Def,
}

impl Kind {
    fn word(self) -> &'static str {
        match self {
            Kind::Param => "param",
            Kind::Var => "variable",
            Kind::Let => "name",
            Kind::Def => "template",
        }
    }
}

struct Symbol {
    kind: Kind,
    span: Span,
    /// For lets and defs: the body mentions a decision variable.
    has_var: bool,
    arity: usize,
    used: bool,
    /// Introduced by a `synth` declaration: never reported unused.
    generated: bool,
}

struct Resolver<'a> {
    symbols: HashMap<String, Symbol>,
    /// Every top-level name with the statement index that defines it, its span, and
    /// whether it is a decision variable.
    all_defs: &'a HashMap<String, (usize, Span, bool)>,
    diags: Vec<Diagnostic>,
    /// Names whose definitions did not parse.
    broken: &'a [String],
    /// Template parameter scope while resolving a `def` body.
    locals: Vec<String>,
    current: usize,
    /// While resolving the `--set` value of a param: that param's name.
    in_override: Option<String>,
}

/// Resolve the names of `spec` and of the `--set` values in `overrides` (each in the
/// scope of the param it sets). `generated[i]` marks the statements a `synth`
/// declaration introduced (never reported unused).
pub fn resolve(spec: &Spec, generated: &[bool], overrides: &Overrides) -> Vec<Diagnostic> {
    let mut all_defs: HashMap<String, (usize, Span, bool)> = HashMap::new();
    for (i, s) in spec.stmts.iter().enumerate() {
        let is_var = matches!(s.kind, StmtKind::Var { .. });
        for name in defined_names(s) {
            all_defs
                .entry(name.name.clone())
                .or_insert((i, name.span, is_var));
        }
    }
    let mut r = Resolver {
        symbols: HashMap::new(),
        all_defs: &all_defs,
        broken: &spec.broken_names,
        diags: Vec::new(),
        locals: Vec::new(),
        current: 0,
        in_override: None,
    };
    for (i, s) in spec.stmts.iter().enumerate() {
        r.current = i;
        r.stmt(s, generated.get(i).copied().unwrap_or(false), overrides);
    }
    let mut unused: Vec<(&String, &Symbol)> = r
        .symbols
        .iter()
        .filter(|(_, s)| !s.used && !s.generated)
        .collect();
    unused.sort_by_key(|(_, s)| s.span);
    for (name, s) in unused {
        r.diags.push(
            Diagnostic::warning(
                codes::UNUSED,
                format!("{} `{name}` is never used", s.kind.word()),
            )
            .at(s.span, "defined here"),
        );
    }
    r.diags
}

fn defined_names(s: &Stmt) -> Vec<&Ident> {
    match &s.kind {
        StmtKind::Param { name, .. } | StmtKind::Let { name, .. } | StmtKind::Def { name, .. } => {
            vec![name]
        }
        StmtKind::Var { names, .. } => names.iter().collect(),
        _ => Vec::new(),
    }
}

impl Resolver<'_> {
    fn define(&mut self, name: &Ident, kind: Kind, has_var: bool, arity: usize, generated: bool) {
        if let Some(prev) = self.symbols.get(&name.name) {
            self.diags.push(
                Diagnostic::error(
                    codes::DUPLICATE_NAME,
                    format!("`{}` is defined twice", name.name),
                )
                .at(name.span, "defined again here")
                .with_label(prev.span, "first defined here"),
            );
            return;
        }
        self.symbols.insert(
            name.name.clone(),
            Symbol {
                kind,
                span: name.span,
                has_var,
                arity,
                used: false,
                generated,
            },
        );
    }

    fn stmt(&mut self, s: &Stmt, generated: bool, overrides: &Overrides) {
        match &s.kind {
            StmtKind::Param { name, ty, value } => {
                if let Some(ty) = ty {
                    match ty {
                        ParamType::Scalar => {}
                        ParamType::Vector(n) => self.constant(n, "a size"),
                        ParamType::Matrix(n, m) => {
                            self.constant(n, "a size");
                            self.constant(m, "a size");
                        }
                    }
                }
                if let Some(v) = value {
                    self.constant(v, "a `param` value");
                }
                if let Some(o) = overrides.get(&name.name)
                    && let OverrideValue::Expr(e) = &o.value
                {
                    // Before `define`: the value is evaluated where the param is declared.
                    self.in_override = Some(name.name.clone());
                    self.constant(e, "a `--set` value");
                    self.in_override = None;
                }
                self.define(name, Kind::Param, false, 0, generated);
            }
            StmtKind::Var { names, ty } => {
                match ty {
                    VarType::Scalar => {}
                    VarType::Sym(n) | VarType::Diag(n) => self.constant(n, "a size"),
                    VarType::Full(n, m) => {
                        self.constant(n, "a size");
                        if let Some(m) = m {
                            self.constant(m, "a size");
                        }
                    }
                }
                for n in names {
                    self.define(n, Kind::Var, true, 0, generated);
                }
            }
            StmtKind::Let { name, value } => {
                let has_var = self.expr(value);
                self.define(name, Kind::Let, has_var, 0, generated);
            }
            StmtKind::Def { name, params, body } => {
                self.locals = params.iter().map(|p| p.name.clone()).collect();
                for (i, p) in params.iter().enumerate() {
                    if let Some(q) = params[..i].iter().find(|q| q.name == p.name) {
                        self.diags.push(
                            Diagnostic::error(
                                codes::DUPLICATE_NAME,
                                format!("template parameter `{}` is listed twice", p.name),
                            )
                            .at(p.span, "listed again here")
                            .with_label(q.span, "first listed here"),
                        );
                    }
                }
                let has_var = self.expr(body);
                self.locals.clear();
                self.define(name, Kind::Def, has_var, params.len(), generated);
            }
            StmtKind::Lmi { opts, lhs, rhs, .. } => {
                for (on, ov) in opts {
                    if on.name != "margin" {
                        let mut d = Diagnostic::error(
                            codes::UNKNOWN_OPTION,
                            format!("unknown constraint option `{}`", on.name),
                        )
                        .at(on.span, "not a constraint option");
                        d = d.with_note("the constraint options are: `margin`");
                        self.diags.push(d);
                    }
                    self.constant(ov, "a margin");
                }
                self.expr(lhs);
                self.expr(rhs);
            }
            StmtKind::Objective { expr, .. } => {
                self.expr(expr);
            }
            StmtKind::Option {
                name,
                value,
                value_span,
            } => self.option(name, value, *value_span),
            StmtKind::Synth { args, .. } => {
                for a in args {
                    self.constant(a, "a plant matrix");
                }
            }
        }
    }

    fn option(&mut self, name: &Ident, value: &OptionValueAst, value_span: Span) {
        let Some(spec) = builtins::option(&name.name) else {
            let mut d = Diagnostic::error(
                codes::UNKNOWN_OPTION,
                format!("unknown option `{}`", name.name),
            )
            .at(name.span, "not an option");
            if let Some(s) = did_you_mean(&name.name, builtins::OPTIONS.iter().map(|o| o.name)) {
                d = d.with_help(format!("did you mean `{s}`?"));
            }
            self.diags.push(d);
            return;
        };
        let bad = |expected: String| {
            Diagnostic::error(
                codes::BAD_OPTION_VALUE,
                format!("bad value for option `{}`: expected {expected}", name.name),
            )
            .at(value_span, "")
        };
        let input = match value {
            OptionValueAst::Number(x) => builtins::OptionInput::Number(*x),
            OptionValueAst::Word(w) => builtins::OptionInput::Word(w),
        };
        if !spec.kind.accepts(input) {
            self.diags.push(bad(spec.kind.expected()));
        }
    }

    /// Resolve an expression that must be constant; `what` names the context.
    fn constant(&mut self, e: &Expr, what: &str) {
        let mut found: Option<(String, Span)> = None;
        self.walk(e, &mut found);
        if let Some((name, span)) = found {
            self.diags.push(
                Diagnostic::error(
                    codes::VARIABLE_IN_CONSTANT,
                    format!("{what} must be constant, but `{name}` depends on a decision variable"),
                )
                .at(span, "depends on a decision variable"),
            );
        }
    }

    /// Resolve an expression; returns whether it mentions a decision variable.
    fn expr(&mut self, e: &Expr) -> bool {
        let mut found = None;
        self.walk(e, &mut found);
        found.is_some()
    }

    fn lookup(&mut self, name: &str, span: Span) -> Option<bool> {
        if self.locals.iter().any(|l| l == name) {
            // A template parameter: its constness is only known at the call.
            return Some(false);
        }
        if let Some(s) = self.symbols.get_mut(name) {
            s.used = true;
            let (kind, has_var, def_span) = (s.kind, s.has_var, s.span);
            if has_var
                && kind != Kind::Def
                && let Some(p) = self.in_override.clone()
            {
                let found = match kind {
                    Kind::Var => format!("the variable `{name}`"),
                    _ => format!("`{name}`, which depends on a decision variable"),
                };
                self.diags.push(
                    Diagnostic::error(
                        codes::VARIABLE_IN_CONSTANT,
                        format!("expected a constant expression, found {found}"),
                    )
                    .at(span, "not a constant")
                    .with_label(def_span, "declared here")
                    .with_note(override_note(&p)),
                );
                return None;
            }
            if kind == Kind::Def {
                self.diags.push(
                    Diagnostic::error(
                        codes::ARITY,
                        format!("`{name}` is a template: call it with arguments"),
                    )
                    .at(span, "")
                    .with_help(format!("write `{name}(...)`")),
                );
                return None;
            }
            return Some(has_var);
        }
        if builtins::CONSTANTS.iter().any(|(c, _)| *c == name) {
            return Some(false);
        }
        if self.broken.iter().any(|b| b == name) {
            return None;
        }
        if let Some(&(idx, def_span, is_var)) = self.all_defs.get(name)
            && idx >= self.current
        {
            if let Some(p) = self.in_override.clone() {
                let d = if is_var {
                    Diagnostic::error(
                        codes::VARIABLE_IN_CONSTANT,
                        format!("expected a constant expression, found the variable `{name}`"),
                    )
                    .at(span, "not a constant")
                    .with_label(def_span, "declared here")
                } else if name == p {
                    Diagnostic::error(
                        codes::USE_BEFORE_DEFINITION,
                        format!("the value of `--set {p}` uses `{p}` itself"),
                    )
                    .at(span, "used here")
                } else {
                    Diagnostic::error(
                        codes::USE_BEFORE_DEFINITION,
                        format!("`{name}` is declared after `{p}`, so `--set {p}` cannot use it"),
                    )
                    .at(span, "used here")
                    .with_label(def_span, format!("declared here, after `{p}`"))
                };
                self.diags.push(d.with_note(override_note(&p)));
                return None;
            }
            self.diags.push(
                Diagnostic::error(
                    codes::USE_BEFORE_DEFINITION,
                    format!("`{name}` is used before its definition"),
                )
                .at(span, "used here")
                .with_label(def_span, "defined here, later"),
            );
            return None;
        }
        // In an override only constants make sense, so variables are no suggestion.
        let in_override = self.in_override.is_some();
        let candidates: Vec<&str> = self
            .symbols
            .iter()
            .filter(|(_, s)| !(in_override && s.has_var))
            .map(|(n, _)| n.as_str())
            .chain(self.locals.iter().map(String::as_str))
            .chain(builtins::CONSTANTS.iter().map(|(c, _)| *c))
            .collect();
        let message = if in_override {
            format!("expected a constant expression, found unknown name `{name}`")
        } else {
            format!("unknown name `{name}`")
        };
        let mut d = Diagnostic::error(codes::UNKNOWN_NAME, message).at(span, "not defined");
        if let Some(number) = exponent_without_mantissa(name) {
            d = d.with_help(format!(
                "a number needs a digit before its exponent: did you mean `{number}`?"
            ));
        } else if is_non_finite_word(name) {
            d = d.with_note(format!(
                "`{name}` is not a number in this language: every value must be finite"
            ));
        } else if let Some(s) = did_you_mean(name, candidates) {
            d = d.with_help(format!("did you mean `{s}`?"));
        } else if builtins::function(name).is_some() {
            d = d.with_help(format!("`{name}` is a function: call it as `{name}(...)`"));
        }
        if let Some(p) = &self.in_override {
            d = d.with_note(override_note(p));
        }
        self.diags.push(d);
        None
    }

    fn walk(&mut self, e: &Expr, found: &mut Option<(String, Span)>) {
        match &e.kind {
            ExprKind::Number(_) => {}
            ExprKind::Name(n) => {
                if self.lookup(n, e.span) == Some(true) && found.is_none() {
                    *found = Some((n.clone(), e.span));
                }
            }
            ExprKind::Neg(a) | ExprKind::Transpose(a) => self.walk(a, found),
            ExprKind::Binary(_, a, b) => {
                self.walk(a, found);
                self.walk(b, found);
            }
            ExprKind::Index(a, args) => {
                self.walk(a, found);
                for arg in args {
                    match arg {
                        IndexArg::At(x) => self.constant(x, "an index"),
                        IndexArg::Range(lo, hi) => {
                            for x in lo.iter().chain(hi.iter()) {
                                self.constant(x, "an index");
                            }
                        }
                    }
                }
            }
            ExprKind::Call(f, args) => {
                self.call(f, args.len());
                let user_def = self
                    .symbols
                    .get(&f.name)
                    .map(|s| s.kind == Kind::Def && s.has_var);
                if user_def == Some(true) && found.is_none() {
                    *found = Some((f.name.clone(), f.span));
                }
                for a in args {
                    self.walk(a, found);
                }
            }
            ExprKind::Block(rows) => {
                for row in rows {
                    for el in row {
                        if let BlockElem::Expr(x) = el {
                            self.walk(x, found);
                        }
                    }
                }
            }
        }
    }

    fn call(&mut self, f: &Ident, nargs: usize) {
        if self.broken.iter().any(|b| b == &f.name) {
            return;
        }
        if let Some(s) = self.symbols.get_mut(&f.name) {
            s.used = true;
            if s.kind != Kind::Def {
                self.diags.push(
                    Diagnostic::error(
                        codes::UNKNOWN_FUNCTION,
                        format!("`{}` is a {}, not a function", f.name, s.kind.word()),
                    )
                    .at(f.span, "called here")
                    .with_label(s.span, "defined here")
                    .with_note("indexing is written with brackets: `X[i, j]`"),
                );
            } else if s.arity != nargs {
                let arity = s.arity;
                self.diags.push(
                    Diagnostic::error(
                        codes::ARITY,
                        format!(
                            "template `{}` takes {arity} argument{}, found {nargs}",
                            f.name,
                            plural(arity)
                        ),
                    )
                    .at(f.span, "")
                    .with_label(s.span, "defined here"),
                );
            }
            return;
        }
        if let Some(b) = builtins::function(&f.name) {
            if nargs < b.min_args || nargs > b.max_args {
                let expected = if b.min_args == b.max_args {
                    format!("{}", b.min_args)
                } else if b.max_args >= 64 {
                    format!("at least {}", b.min_args)
                } else {
                    format!("{} or {}", b.min_args, b.max_args)
                };
                self.diags.push(
                    Diagnostic::error(
                        codes::ARITY,
                        format!(
                            "`{}` takes {expected} argument{}, found {nargs}",
                            f.name,
                            plural(b.max_args)
                        ),
                    )
                    .at(f.span, "")
                    .with_note(b.doc),
                );
            }
            return;
        }
        if let Some(&(idx, def_span, _)) = self.all_defs.get(&f.name)
            && idx >= self.current
        {
            self.diags.push(
                Diagnostic::error(
                    codes::USE_BEFORE_DEFINITION,
                    format!("`{}` is used before its definition", f.name),
                )
                .at(f.span, "used here")
                .with_label(def_span, "defined here, later"),
            );
            return;
        }
        let candidates: Vec<&str> = self
            .symbols
            .iter()
            .filter(|(_, s)| s.kind == Kind::Def)
            .map(|(n, _)| n.as_str())
            .chain(builtins::FUNCTIONS.iter().map(|b| b.name))
            .collect();
        let mut d = Diagnostic::error(
            codes::UNKNOWN_FUNCTION,
            format!("unknown function `{}`", f.name),
        )
        .at(f.span, "not a function");
        // Names other tools use for the same functions.
        const ALIASES: &[(&str, &str)] = &[
            ("trace", "tr"),
            ("identity", "eye"),
            ("blockdiag", "blkdiag"),
            ("inverse", "inv"),
            ("kronecker", "kron"),
            ("herm", "He"),
        ];
        if let Some((_, to)) = ALIASES.iter().find(|(from, _)| *from == f.name) {
            d = d.with_help(format!("did you mean `{to}`?"));
        } else if f.name == "transpose" {
            d = d.with_help("write the transpose as a postfix `'`, e.g. `A'`");
        } else if let Some(s) = did_you_mean(&f.name, candidates) {
            d = d.with_help(format!("did you mean `{s}`?"));
        }
        self.diags.push(d);
    }
}

/// What a `--set` value may use, for the notes of its diagnostics.
fn override_note(param: &str) -> String {
    format!(
        "`--set {param}=EXPR` takes a constant expression: numbers, matrices, constants \
         and the params declared before `{param}`"
    )
}

/// `e3`, `E-5`: a number written without the digit before its exponent (`-e3` for
/// `-1e3`); the number meant.
fn exponent_without_mantissa(name: &str) -> Option<String> {
    let rest = name.strip_prefix(['e', 'E'])?;
    (!rest.is_empty() && rest.chars().all(|c| c.is_ascii_digit())).then(|| format!("1e{rest}"))
}

/// Words other tools read as non-finite numbers.
fn is_non_finite_word(name: &str) -> bool {
    matches!(
        name.to_ascii_lowercase().as_str(),
        "inf" | "infinity" | "nan"
    )
}

fn plural(n: usize) -> &'static str {
    if n == 1 { "" } else { "s" }
}
