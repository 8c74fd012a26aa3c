//! Stage 1, parse: `&str` → [`ast::Spec`] plus syntax diagnostics.
//!
//! The pest grammar (`grammar.pest`) is used here and only here: pest types never leave
//! this module. Parsing never fails as a whole: the file is split at top-level `;` into
//! statements, each statement is parsed on its own, and a statement that does not parse
//! becomes one diagnostic (expected tokens in words, never rule names) while the others
//! still make it into the tree.

use pest::Parser;
use pest::iterators::Pair;

use crate::ast::*;
use crate::diagnostics::{Diagnostic, codes};
use crate::span::{FileId, Span};

#[derive(pest_derive::Parser)]
#[grammar = "grammar.pest"]
struct LmiParser;

/// The deepest nesting of brackets, calls, unary operators, transposes, indexings and
/// powers an expression may have (E0105). Every walk of the syntax tree recurses at
/// most this deep plus the length of a chain (below).
pub const MAX_NESTING: usize = 256;

/// The most operands one chain of sums or products (`a + b - c + …`, `a * b * …`) may
/// have (E0106): long flat sums work up to this length, and the walks' recursion along
/// a chain stays bounded.
pub const MAX_CHAIN: usize = 100_000;

/// The first bracket of `piece` (at offset `base` of the file) that opens more than
/// [`MAX_NESTING`] levels, as an E0105 diagnostic: checked before pest parses the
/// statement, whose own recursion follows the brackets.
fn brackets_too_deep(piece: &str, base: usize, file: FileId) -> Option<Diagnostic> {
    let bytes = piece.as_bytes();
    let (mut depth, mut i) = (0usize, 0usize);
    while i < bytes.len() {
        match bytes[i] {
            b'/' if matches!(bytes.get(i + 1), Some(b'/' | b'*')) => {
                i = comment_end(piece, i).unwrap_or(bytes.len());
                continue;
            }
            b'(' | b'[' => {
                depth += 1;
                if depth > MAX_NESTING {
                    return Some(nesting_error(Span::new(file, base + i, base + i + 1)));
                }
            }
            b')' | b']' => depth = depth.saturating_sub(1),
            _ => {}
        }
        i += 1;
    }
    None
}

fn nesting_error(at: Span) -> Diagnostic {
    Diagnostic::error(
        codes::TOO_DEEP,
        format!("expression nested deeper than {MAX_NESTING} levels"),
    )
    .at(at, "this is too deep")
    .with_help("name an intermediate result with `let` and use the name")
}

/// The first subexpression of `e` nested deeper than [`MAX_NESTING`] levels (E0105) or
/// in a chain of more than [`MAX_CHAIN`] operands (E0106), by an iterative walk (the
/// check itself cannot overflow). A chain link is the left operand of a sum (product)
/// that is itself a sum (product): `a + b + c` is `(a + b) + c`.
fn too_deep(e: &Expr) -> Option<Diagnostic> {
    let class = |e: &Expr| match &e.kind {
        ExprKind::Binary(BinOp::Add | BinOp::Sub, _, _) => 1,
        ExprKind::Binary(BinOp::Mul | BinOp::Div, _, _) => 2,
        _ => 0,
    };
    // (node, nesting, operands of the chain it continues)
    let mut stack: Vec<(&Expr, usize, usize)> = vec![(e, 0, 1)];
    while let Some((n, nest, chain)) = stack.pop() {
        if nest > MAX_NESTING {
            return Some(nesting_error(n.span));
        }
        // `chain` counts the operators of the chain so far: one operand more.
        if chain >= MAX_CHAIN {
            return Some(
                Diagnostic::error(
                    codes::TOO_LONG,
                    format!("a chain of more than {MAX_CHAIN} operands"),
                )
                .at(n.span, "this sum or product is too long")
                .with_help("split it into named parts with `let` and add those"),
            );
        }
        let k = class(n);
        for (idx, c) in n.children().into_iter().enumerate() {
            if idx == 0 && k != 0 && class(c) == k {
                stack.push((c, nest, chain + 1));
            } else {
                stack.push((c, nest + 1, 1));
            }
        }
    }
    None
}

/// Parse a whole `.lmi` text (file `file` of the source set).
pub fn parse_spec(text: &str, file: FileId) -> (Spec, Vec<Diagnostic>) {
    let mut diags = Vec::new();
    let mut stmts = Vec::new();
    let mut broken_names = Vec::new();
    for chunk in split_statements(text, file, &mut diags) {
        let piece = &text[chunk.clone()];
        if is_blank(piece) {
            continue;
        }
        if let Some(d) = brackets_too_deep(piece, chunk.start, file) {
            diags.push(d);
            broken_names.extend(defined_by_broken(piece));
            continue;
        }
        match LmiParser::parse(Rule::stmt_eoi, piece) {
            Ok(mut pairs) => {
                let top = pairs.next().expect("stmt_eoi");
                let ctx = Ctx {
                    file,
                    base: chunk.start,
                };
                for p in top.into_inner() {
                    if p.as_rule() == Rule::EOI {
                        continue;
                    }
                    match ctx.stmt(p) {
                        Ok(s) => match s.exprs().into_iter().find_map(too_deep) {
                            Some(d) => {
                                diags.push(d);
                                broken_names.extend(defined_by_broken(piece));
                            }
                            None => stmts.push(s),
                        },
                        Err(d) => {
                            diags.push(d);
                            broken_names.extend(defined_by_broken(piece));
                        }
                    }
                }
            }
            Err(e) => {
                diags.push(syntax_error(&e, piece, chunk.start, file));
                broken_names.extend(defined_by_broken(piece));
            }
        }
    }
    (
        Spec {
            stmts,
            broken_names,
        },
        diags,
    )
}

/// Parse a stand-alone expression (the right-hand side of `--set NAME=EXPR`).
pub fn parse_expr(text: &str, file: FileId) -> Result<Expr, Diagnostic> {
    if let Some(d) = brackets_too_deep(text, 0, file) {
        return Err(d);
    }
    match LmiParser::parse(Rule::expr_eoi, text) {
        Ok(mut pairs) => {
            let top = pairs.next().expect("expr_eoi");
            let ctx = Ctx { file, base: 0 };
            let e = top.into_inner().next().expect("expr");
            let e = ctx.expr(e)?;
            match too_deep(&e) {
                Some(d) => Err(d),
                None => Ok(e),
            }
        }
        Err(e) => Err(syntax_error(&e, text, 0, file)),
    }
}

fn is_blank(piece: &str) -> bool {
    // Only whitespace and comments (the splitter guarantees block comments are closed).
    let mut rest = piece.trim_start();
    loop {
        if rest.is_empty() {
            return true;
        }
        if let Some(r) = rest.strip_prefix("//") {
            rest = r.find('\n').map_or("", |i| &r[i..]).trim_start();
        } else if let Some(r) = rest.strip_prefix("/*") {
            rest = r.find("*/").map_or("", |i| &r[i + 2..]).trim_start();
        } else {
            return false;
        }
    }
}

/// The end of the comment that starts at byte `i` of `text` (`//` to the end of the
/// line, `/* … */` past its `*/`); `None` for a block comment that is never closed.
fn comment_end(text: &str, i: usize) -> Option<usize> {
    if text[i..].starts_with("//") {
        Some(text[i..].find('\n').map_or(text.len(), |k| i + k))
    } else {
        text[i + 2..].find("*/").map(|k| i + 2 + k + 2)
    }
}

/// Byte ranges of the statements: each ends at a `;` outside brackets and comments.
fn split_statements(
    text: &str,
    file: FileId,
    diags: &mut Vec<Diagnostic>,
) -> Vec<std::ops::Range<usize>> {
    let bytes = text.as_bytes();
    let mut out = Vec::new();
    let mut start = 0;
    let mut depth: i32 = 0;
    let mut i = 0;
    while i < bytes.len() {
        match bytes[i] {
            b'/' if matches!(bytes.get(i + 1), Some(b'/' | b'*')) => match comment_end(text, i) {
                Some(end) => {
                    i = end;
                    continue;
                }
                None => {
                    diags.push(
                        Diagnostic::error(
                            codes::UNTERMINATED_COMMENT,
                            "unterminated block comment",
                        )
                        .at(Span::new(file, i, i + 2), "this comment is never closed")
                        .with_help("close it with `*/`"),
                    );
                    if start < i {
                        out.push(start..i);
                    }
                    return out;
                }
            },
            b'[' => depth += 1,
            b']' => depth = (depth - 1).max(0),
            // `;` separates statements outside brackets (inside them it separates
            // rows); a `;` followed by a statement keyword ends a statement anyway, so
            // that an unclosed bracket does not swallow the rest of the file.
            b';' if depth == 0 || starts_with_keyword(&text[i + 1..]) => {
                out.push(start..i + 1);
                start = i + 1;
                depth = 0;
            }
            _ => {}
        }
        i += 1;
    }
    if start < text.len() {
        out.push(start..text.len());
    }
    out
}

const KEYWORDS: [&str; 9] = [
    "param", "var", "let", "def", "lmi", "minimize", "maximize", "option", "synth",
];

fn starts_with_keyword(rest: &str) -> bool {
    let t = rest.trim_start();
    KEYWORDS.iter().any(|k| {
        t.strip_prefix(k)
            .is_some_and(|r| !r.starts_with(|c: char| c.is_alphanumeric() || c == '_'))
    })
}

/// Names that a statement which failed to parse would have defined, so that their uses
/// are not reported again as unknown.
fn defined_by_broken(piece: &str) -> Vec<String> {
    let words: Vec<&str> = piece
        .split(|c: char| !(c.is_alphanumeric() || c == '_' || c == '.'))
        .filter(|w| !w.is_empty())
        .collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < words.len() {
        match words[i] {
            "param" | "let" | "def" | "synth" => {
                if let Some(n) = words.get(i + 1) {
                    out.push(n.to_string());
                }
            }
            "var" | "vars" => {
                // `var a, b: ...` / `vars (P, Q, ...)`: every following word up to the type.
                let mut k = i + 1;
                while let Some(w) = words.get(k) {
                    if ["sym", "full", "diag", "scalar"].contains(w) || KEYWORDS.contains(w) {
                        break;
                    }
                    out.push(w.to_string());
                    k += 1;
                }
            }
            _ => {}
        }
        i += 1;
    }
    out
}

/// Words for the grammar rules a syntax error can list as expected.
fn describe_rule(rule: Rule) -> &'static str {
    use Rule::*;
    match rule {
        kw_param | kw_var | kw_let | kw_def | kw_lmi | kw_minimize | kw_maximize | kw_option
        | kw_synth | stmt_eoi => {
            "a statement (`param`, `var`, `let`, `def`, `lmi`, `minimize`, `maximize`, `option`, `synth`)"
        }
        ident | qualified => "a name",
        expr | term | factor | power | postfix | primary | number | call | block | paren | neg
        | block_elem | index_arg | expr_eoi | signed_number => "an expression",
        add_op | mul_op | pow_op | transpose | index => "an operator",
        semi => "`;`",
        colon => "`:`",
        comma => "`,`",
        assign => "`=`",
        lparen => "`(`",
        rparen => "`)`",
        lbrack => "`[`",
        rbrack => "`]`",
        relation => "a relation (`>`, `>=`, `<`, `<=`, `==`)",
        param_type | ty_scalar | ty_matrix | ty_vector => {
            "a param type (`scalar`, `vector(n)`, `matrix(n, m)`)"
        }
        var_type | ty_sym | ty_full | ty_diag => {
            "a variable type (`sym(n)`, `full(n, m)`, `diag(n)`, `scalar`)"
        }
        option_value | word => "an option value (a number or a word)",
        star => "`*`",
        kw_vars => "`vars`",
        lmi_opts | lmi_opt => "`(`",
        EOI => "the end of the statement",
        _ => "more input",
    }
}

fn found_token(piece: &str, pos: usize) -> String {
    let rest = &piece[pos.min(piece.len())..];
    let mut chars = rest.chars();
    match chars.next() {
        None => "the end of the file".to_string(),
        Some(c) if c.is_alphanumeric() || c == '_' || c == '.' => {
            let w: String = rest
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_' || *c == '.')
                .collect();
            format!("`{w}`")
        }
        Some(c) => {
            let two: String = rest.chars().take(2).collect();
            if ["==", ">=", "<=", "**", ".*"].contains(&two.as_str()) {
                format!("`{two}`")
            } else {
                format!("`{c}`")
            }
        }
    }
}

fn join_words(items: &[&str]) -> String {
    match items.len() {
        0 => String::from("more input"),
        1 => items[0].to_string(),
        _ => format!(
            "{} or {}",
            items[..items.len() - 1].join(", "),
            items[items.len() - 1]
        ),
    }
}

fn syntax_error(
    e: &pest::error::Error<Rule>,
    piece: &str,
    base: usize,
    file: FileId,
) -> Diagnostic {
    use pest::error::{ErrorVariant, InputLocation};
    let pos = match e.location {
        InputLocation::Pos(p) => p,
        InputLocation::Span((s, _)) => s,
    };
    let mut expected: Vec<&str> = Vec::new();
    if let ErrorVariant::ParsingError { positives, .. } = &e.variant {
        for r in positives {
            let w = describe_rule(*r);
            if !expected.contains(&w) {
                expected.push(w);
            }
        }
    }
    // Keep the listing short and ordered: punctuation first, then categories.
    expected.sort_by_key(|w| (!w.starts_with('`'), *w));
    let found = found_token(piece, pos);
    let at_end = pos >= piece.trim_end().len();
    let end = if at_end {
        pos.min(piece.len())
    } else {
        let tok_len = piece[pos..]
            .chars()
            .next()
            .map(|c| {
                if c.is_alphanumeric() || c == '_' {
                    piece[pos..]
                        .chars()
                        .take_while(|c| c.is_alphanumeric() || *c == '_' || *c == '.')
                        .map(char::len_utf8)
                        .sum()
                } else {
                    c.len_utf8()
                }
            })
            .unwrap_or(0);
        pos + tok_len
    };
    let msg = format!("expected {}, found {}", join_words(&expected), found);
    let mut d = Diagnostic::error(codes::SYNTAX, msg).at(
        Span::new(file, base + pos, base + end),
        if at_end {
            "statement ends here"
        } else {
            "unexpected here"
        },
    );
    let next_word: String = piece[pos.min(piece.len())..]
        .chars()
        .take_while(|c| c.is_alphanumeric() || *c == '_')
        .collect();
    let keywords = [
        "param", "var", "let", "def", "lmi", "minimize", "maximize", "option", "synth",
    ];
    if expected.contains(&"`;`") && keywords.contains(&next_word.as_str()) {
        d = d.with_help(format!(
            "add `;` at the end of the previous statement, before `{next_word}`"
        ));
    } else if expected.contains(&"a relation (`>`, `>=`, `<`, `<=`, `==`)") && found == "`=`" {
        d = d.with_help("write `==` for an equality constraint");
    } else if expected.contains(&"`,`")
        && expected.contains(&"`]`")
        && (found.starts_with("`") && found[1..].starts_with(|c: char| c.is_alphanumeric()))
    {
        d = d.with_help("separate the entries of a matrix with `,` (and its rows with `;`)");
    } else if at_end && expected.contains(&"`;`") {
        d = d.with_help("end the statement with `;`");
    } else if found == "`**`" {
        d = d.with_help("write powers as `^`");
    } else if let Some(h) = matlab_habit(&piece[pos.min(piece.len())..]) {
        d = d.with_help(h);
    } else if piece.trim_start().starts_with("lmi")
        && expected.contains(&"`:`")
        && !at_end
        && lmi_without_name(piece)
    {
        d = d.with_help("an LMI needs a name before its `:`: `lmi NAME: LHS > RHS;` (the name is what reports and conflicts show)");
    }
    d
}

/// A hint for MATLAB notation at the start of `rest` (where the parse stopped).
fn matlab_habit(rest: &str) -> Option<&'static str> {
    if rest.starts_with(".'") {
        Some(
            "`.'` is MATLAB's transpose without conjugation; every matrix here is real, so write `'`",
        )
    } else if rest.starts_with(".*") || rest.starts_with("./") || rest.starts_with(".^") {
        Some(
            "there are no elementwise operators: `*` is the matrix product, and a scalar times a matrix is `c*M`",
        )
    } else if rest.starts_with('%') {
        Some("comments are `// …` or `/* … */` (`%` is MATLAB's)")
    } else {
        None
    }
}

/// `lmi` followed by something that is not `NAME` then `:` or `(`: e.g. `lmi P > 0;`,
/// where `P` was taken for the name.
fn lmi_without_name(piece: &str) -> bool {
    let after = piece.trim_start().trim_start_matches("lmi").trim_start();
    let name_len = after
        .chars()
        .take_while(|c| c.is_alphanumeric() || *c == '_')
        .map(char::len_utf8)
        .sum::<usize>();
    let next = after[name_len..].trim_start();
    !(next.starts_with(':') || next.starts_with('('))
}

struct Ctx {
    file: FileId,
    base: usize,
}

type PResult<T> = Result<T, Diagnostic>;

impl Ctx {
    fn span(&self, p: &Pair<'_, Rule>) -> Span {
        let s = p.as_span();
        Span::new(self.file, self.base + s.start(), self.base + s.end())
    }

    fn ident(&self, p: Pair<'_, Rule>) -> Ident {
        Ident {
            name: p.as_str().to_string(),
            span: self.span(&p),
        }
    }

    /// The inner pairs that carry meaning (punctuation skipped).
    fn meaningful<'i>(p: Pair<'i, Rule>) -> impl Iterator<Item = Pair<'i, Rule>> {
        p.into_inner().filter(|q| {
            !matches!(
                q.as_rule(),
                Rule::semi
                    | Rule::colon
                    | Rule::comma
                    | Rule::assign
                    | Rule::lparen
                    | Rule::rparen
                    | Rule::lbrack
                    | Rule::rbrack
                    | Rule::kw_param
                    | Rule::kw_var
                    | Rule::kw_let
                    | Rule::kw_def
                    | Rule::kw_lmi
                    | Rule::kw_option
                    | Rule::kw_synth
                    | Rule::kw_vars
            )
        })
    }

    fn stmt(&self, p: Pair<'_, Rule>) -> PResult<Stmt> {
        let span = self.span(&p);
        let rule = p.as_rule();
        let mut it = Self::meaningful(p);
        let kind = match rule {
            Rule::param_stmt => {
                let name = self.ident(it.next().expect("name"));
                let mut ty = None;
                let mut value = None;
                for q in it {
                    match q.as_rule() {
                        Rule::param_type => ty = Some(self.param_type(q)?),
                        Rule::expr => value = Some(self.expr(q)?),
                        _ => {}
                    }
                }
                StmtKind::Param { name, ty, value }
            }
            Rule::var_stmt => {
                let mut names = Vec::new();
                let mut ty = None;
                for q in it {
                    match q.as_rule() {
                        Rule::ident => names.push(self.ident(q)),
                        Rule::var_type => ty = Some(self.var_type(q)?),
                        _ => {}
                    }
                }
                StmtKind::Var {
                    names,
                    ty: ty.expect("var type"),
                }
            }
            Rule::let_stmt => {
                let name = self.ident(it.next().expect("name"));
                let value = self.expr(it.next().expect("value"))?;
                StmtKind::Let { name, value }
            }
            Rule::def_stmt => {
                let name = self.ident(it.next().expect("name"));
                let mut params = Vec::new();
                let mut body = None;
                for q in it {
                    match q.as_rule() {
                        Rule::def_params => params = self.ident_list(q),
                        Rule::expr => body = Some(self.expr(q)?),
                        _ => {}
                    }
                }
                StmtKind::Def {
                    name,
                    params,
                    body: body.expect("def body"),
                }
            }
            Rule::lmi_stmt => {
                let name = self.ident(it.next().expect("name"));
                let mut opts = Vec::new();
                let mut exprs = Vec::new();
                let mut rel = None;
                for q in it {
                    match q.as_rule() {
                        Rule::lmi_opts => {
                            for o in Self::meaningful(q) {
                                let mut oi = Self::meaningful(o);
                                let on = self.ident(oi.next().expect("opt name"));
                                let ov = self.expr(oi.next().expect("opt value"))?;
                                opts.push((on, ov));
                            }
                        }
                        Rule::expr => exprs.push(self.expr(q)?),
                        Rule::relation => {
                            let r = match q.as_str() {
                                ">" | "≻" => Rel::Gt,
                                ">=" | "⪰" => Rel::Ge,
                                "<" | "≺" => Rel::Lt,
                                "<=" | "⪯" => Rel::Le,
                                _ => Rel::Eq,
                            };
                            rel = Some((r, self.span(&q)));
                        }
                        _ => {}
                    }
                }
                let (rel, rel_span) = rel.expect("relation");
                let rhs = exprs.pop().expect("rhs");
                let lhs = exprs.pop().expect("lhs");
                StmtKind::Lmi {
                    name,
                    opts,
                    lhs,
                    rel,
                    rel_span,
                    rhs,
                }
            }
            Rule::objective_stmt => {
                let kw = it.next().expect("keyword");
                let maximize = kw.as_rule() == Rule::kw_maximize;
                let expr = self.expr(it.next().expect("objective"))?;
                StmtKind::Objective { maximize, expr }
            }
            Rule::option_stmt => {
                let name = self.ident(it.next().expect("name"));
                let v = it.next().expect("value");
                let value_span = self.span(&v);
                let inner = v.into_inner().next().expect("option value");
                let value = match inner.as_rule() {
                    Rule::signed_number => match inner.as_str().parse::<f64>() {
                        Ok(x) if x.is_finite() => OptionValueAst::Number(x),
                        _ => {
                            return Err(Diagnostic::error(
                                codes::BAD_NUMBER,
                                format!("number `{}` is out of range", inner.as_str()),
                            )
                            .at(value_span, ""));
                        }
                    },
                    _ => OptionValueAst::Word(inner.as_str().to_string()),
                };
                StmtKind::Option {
                    name,
                    value,
                    value_span,
                }
            }
            Rule::synth_stmt => {
                let name = self.ident(it.next().expect("name"));
                let kind = self.ident(it.next().expect("kind"));
                let mut args = Vec::new();
                let mut vars = Vec::new();
                for q in it {
                    match q.as_rule() {
                        Rule::call_args => args = self.call_args(q)?,
                        Rule::def_params => vars = self.ident_list(q),
                        _ => {}
                    }
                }
                StmtKind::Synth {
                    name,
                    kind,
                    args,
                    vars,
                }
            }
            other => {
                return Err(Diagnostic::error(
                    codes::INTERNAL,
                    format!("internal error: unexpected rule {other:?}"),
                )
                .at(span, ""));
            }
        };
        Ok(Stmt { kind, span })
    }

    fn ident_list(&self, p: Pair<'_, Rule>) -> Vec<Ident> {
        Self::meaningful(p).map(|q| self.ident(q)).collect()
    }

    fn call_args(&self, p: Pair<'_, Rule>) -> PResult<Vec<Expr>> {
        Self::meaningful(p).map(|q| self.expr(q)).collect()
    }

    fn param_type(&self, p: Pair<'_, Rule>) -> PResult<ParamType> {
        let t = p.into_inner().next().expect("type");
        let rule = t.as_rule();
        let mut args = Self::meaningful(t).filter(|q| q.as_rule() == Rule::expr);
        Ok(match rule {
            Rule::ty_scalar => ParamType::Scalar,
            Rule::ty_vector => ParamType::Vector(self.expr(args.next().expect("n"))?),
            _ => {
                let a = self.expr(args.next().expect("n"))?;
                let b = self.expr(args.next().expect("m"))?;
                ParamType::Matrix(a, b)
            }
        })
    }

    fn var_type(&self, p: Pair<'_, Rule>) -> PResult<VarType> {
        let t = p.into_inner().next().expect("type");
        let rule = t.as_rule();
        let mut args = Self::meaningful(t).filter(|q| q.as_rule() == Rule::expr);
        Ok(match rule {
            Rule::ty_scalar => VarType::Scalar,
            Rule::ty_sym => VarType::Sym(self.expr(args.next().expect("n"))?),
            Rule::ty_diag => VarType::Diag(self.expr(args.next().expect("n"))?),
            _ => {
                let a = self.expr(args.next().expect("n"))?;
                let b = args.next().map(|q| self.expr(q)).transpose()?;
                VarType::Full(a, b)
            }
        })
    }

    fn expr(&self, p: Pair<'_, Rule>) -> PResult<Expr> {
        let span = self.span(&p);
        match p.as_rule() {
            Rule::expr | Rule::term => {
                let mut it = p.into_inner();
                let mut acc = self.expr(it.next().expect("operand"))?;
                while let Some(op) = it.next() {
                    let rhs = self.expr(it.next().expect("operand"))?;
                    let bop = match op.as_str() {
                        "+" => BinOp::Add,
                        "-" => BinOp::Sub,
                        "*" => BinOp::Mul,
                        _ => BinOp::Div,
                    };
                    let s = acc.span.to(rhs.span);
                    acc = Expr {
                        kind: ExprKind::Binary(bop, Box::new(acc), Box::new(rhs)),
                        span: s,
                    };
                }
                Ok(acc)
            }
            Rule::factor => {
                let mut negs = Vec::new();
                let mut inner = None;
                for q in p.into_inner() {
                    if q.as_rule() == Rule::neg {
                        negs.push(self.span(&q));
                    } else {
                        inner = Some(self.expr(q)?);
                    }
                }
                let mut e = inner.expect("factor operand");
                for ns in negs.into_iter().rev() {
                    let s = ns.to(e.span);
                    e = Expr {
                        kind: ExprKind::Neg(Box::new(e)),
                        span: s,
                    };
                }
                Ok(e)
            }
            Rule::power => {
                let mut it = p.into_inner();
                let base = self.expr(it.next().expect("base"))?;
                match (it.next(), it.next()) {
                    (Some(_op), Some(exp)) => {
                        let exp = self.expr(exp)?;
                        Ok(Expr {
                            kind: ExprKind::Binary(BinOp::Pow, Box::new(base), Box::new(exp)),
                            span,
                        })
                    }
                    _ => Ok(base),
                }
            }
            Rule::postfix => {
                let mut it = p.into_inner();
                let mut e = self.expr(it.next().expect("primary"))?;
                for op in it {
                    let end = self.span(&op);
                    let s = e.span.to(end);
                    e = match op.as_rule() {
                        Rule::transpose => Expr {
                            kind: ExprKind::Transpose(Box::new(e)),
                            span: s,
                        },
                        _ => {
                            let mut args = Vec::new();
                            for a in Self::meaningful(op) {
                                args.push(self.index_arg(a)?);
                            }
                            Expr {
                                kind: ExprKind::Index(Box::new(e), args),
                                span: s,
                            }
                        }
                    };
                }
                Ok(e)
            }
            Rule::primary => self.expr(p.into_inner().next().expect("primary")),
            Rule::paren => {
                let inner = Self::meaningful(p).next().expect("paren expr");
                let mut e = self.expr(inner)?;
                e.span = span;
                Ok(e)
            }
            Rule::number => match p.as_str().parse::<f64>() {
                Ok(x) if x.is_finite() => Ok(Expr {
                    kind: ExprKind::Number(x),
                    span,
                }),
                _ => Err(Diagnostic::error(
                    codes::BAD_NUMBER,
                    format!("number `{}` is out of range", p.as_str()),
                )
                .at(span, "not a finite double-precision number")),
            },
            Rule::qualified => Ok(Expr {
                kind: ExprKind::Name(p.as_str().to_string()),
                span,
            }),
            Rule::call => {
                let mut it = Self::meaningful(p);
                let name = self.ident(it.next().expect("callee"));
                let args = match it.next() {
                    Some(a) => self.call_args(a)?,
                    None => Vec::new(),
                };
                Ok(Expr {
                    kind: ExprKind::Call(name, args),
                    span,
                })
            }
            Rule::block => {
                let mut rows = Vec::new();
                for r in Self::meaningful(p) {
                    let mut row = Vec::new();
                    for el in Self::meaningful(r) {
                        let inner = el.into_inner().next().expect("block element");
                        if inner.as_rule() == Rule::star {
                            row.push(BlockElem::Star(self.span(&inner)));
                        } else {
                            row.push(BlockElem::Expr(self.expr(inner)?));
                        }
                    }
                    rows.push(row);
                }
                Ok(Expr {
                    kind: ExprKind::Block(rows),
                    span,
                })
            }
            other => Err(Diagnostic::error(
                codes::INTERNAL,
                format!("internal error: unexpected rule {other:?}"),
            )
            .at(span, "")),
        }
    }

    fn index_arg(&self, p: Pair<'_, Rule>) -> PResult<IndexArg> {
        // `expr`, `expr :`, `expr : expr`, `:`, `: expr` (see the grammar).
        let span = self.span(&p);
        let mut lo = None;
        let mut hi = None;
        let mut seen_colon = false;
        for q in p.into_inner() {
            match q.as_rule() {
                Rule::colon => seen_colon = true,
                _ if !seen_colon => lo = Some(self.expr(q)?),
                _ => hi = Some(self.expr(q)?),
            }
        }
        if seen_colon {
            return Ok(IndexArg::Range(lo, hi));
        }
        lo.map(IndexArg::At).ok_or_else(|| {
            Diagnostic::error(
                codes::INTERNAL,
                "internal error: an empty index".to_string(),
            )
            .at(span, "")
        })
    }
}
