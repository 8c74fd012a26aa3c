//! The syntax tree of a `.lmi` file: our own types, produced by `syntax`, consumed by
//! `resolve` and `elaborate`. No pest type appears here.
//!
//! Invariant: every node carries the span of the source text it was parsed from.

use crate::span::Span;

#[derive(Clone, Debug, PartialEq)]
pub struct Spec {
    pub stmts: Vec<Stmt>,
    /// Names defined by statements that did not parse: their uses are not reported again.
    pub broken_names: Vec<String>,
}

/// A tree as deep as the language allows (a chain of 100 000 operands) drops
/// recursively: the drop runs with the stack room of the entry points
/// (`crate::stack`), wherever the spec is dropped.
impl Drop for Spec {
    fn drop(&mut self) {
        let stmts = std::mem::take(&mut self.stmts);
        if !stmts.is_empty() {
            crate::stack::deep(move || drop(stmts));
        }
    }
}

/// A name as written, with its span. Qualified names (`K.A`) are one `Ident`.
#[derive(Clone, Debug, PartialEq)]
pub struct Ident {
    pub name: String,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Stmt {
    pub kind: StmtKind,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum ParamType {
    Scalar,
    Vector(Expr),
    Matrix(Expr, Expr),
}

#[derive(Clone, Debug, PartialEq)]
pub enum VarType {
    Scalar,
    Sym(Expr),
    /// `full(n, m)`; `full(n)` is square.
    Full(Expr, Option<Expr>),
    Diag(Expr),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rel {
    Gt,
    Ge,
    Lt,
    Le,
    Eq,
}

impl Rel {
    pub fn symbol(self) -> &'static str {
        match self {
            Rel::Gt => ">",
            Rel::Ge => ">=",
            Rel::Lt => "<",
            Rel::Le => "<=",
            Rel::Eq => "==",
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub enum OptionValueAst {
    Number(f64),
    Word(String),
}

#[derive(Clone, Debug, PartialEq)]
pub enum StmtKind {
    Param {
        name: Ident,
        ty: Option<ParamType>,
        value: Option<Expr>,
    },
    Var {
        names: Vec<Ident>,
        ty: VarType,
    },
    Let {
        name: Ident,
        value: Expr,
    },
    Def {
        name: Ident,
        params: Vec<Ident>,
        body: Expr,
    },
    Lmi {
        name: Ident,
        opts: Vec<(Ident, Expr)>,
        lhs: Expr,
        rel: Rel,
        rel_span: Span,
        rhs: Expr,
    },
    Objective {
        maximize: bool,
        expr: Expr,
    },
    Option {
        name: Ident,
        value: OptionValueAst,
        value_span: Span,
    },
    /// `synth NAME: KIND(args) vars (names);` — a change of variables (Eq. 35-37 for
    /// `outfb`), desugared by `synth.rs` into `var`, `let` and `def` statements.
    Synth {
        name: Ident,
        kind: Ident,
        args: Vec<Expr>,
        vars: Vec<Ident>,
    },
}

#[derive(Clone, Debug, PartialEq)]
pub struct Expr {
    pub kind: ExprKind,
    pub span: Span,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BinOp {
    Add,
    Sub,
    Mul,
    Div,
    Pow,
}

impl BinOp {
    pub fn symbol(self) -> &'static str {
        match self {
            BinOp::Add => "+",
            BinOp::Sub => "-",
            BinOp::Mul => "*",
            BinOp::Div => "/",
            BinOp::Pow => "^",
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub enum IndexArg {
    /// A single 1-based index.
    At(Expr),
    /// `lo:hi` (inclusive, 1-based); missing ends mean the first/last index.
    Range(Option<Expr>, Option<Expr>),
}

#[derive(Clone, Debug, PartialEq)]
pub enum BlockElem {
    /// `*` or `⋆`: the transpose of the mirrored block.
    Star(Span),
    Expr(Expr),
}

impl BlockElem {
    pub fn span(&self) -> Span {
        match self {
            BlockElem::Star(s) => *s,
            BlockElem::Expr(e) => e.span,
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub enum ExprKind {
    Number(f64),
    Name(String),
    Neg(Box<Expr>),
    Binary(BinOp, Box<Expr>, Box<Expr>),
    Transpose(Box<Expr>),
    Index(Box<Expr>, Vec<IndexArg>),
    Call(Ident, Vec<Expr>),
    /// Rows of blocks, `[a, b; c, d]`.
    Block(Vec<Vec<BlockElem>>),
}

impl Expr {
    /// The direct subexpressions, in source order.
    pub fn children(&self) -> Vec<&Expr> {
        match &self.kind {
            ExprKind::Number(_) | ExprKind::Name(_) => Vec::new(),
            ExprKind::Neg(a) | ExprKind::Transpose(a) => vec![a],
            ExprKind::Binary(_, a, b) => vec![a, b],
            ExprKind::Index(a, args) => {
                let mut out: Vec<&Expr> = vec![a];
                for arg in args {
                    match arg {
                        IndexArg::At(x) => out.push(x),
                        IndexArg::Range(lo, hi) => out.extend(lo.iter().chain(hi.iter())),
                    }
                }
                out
            }
            ExprKind::Call(_, args) => args.iter().collect(),
            ExprKind::Block(rows) => rows
                .iter()
                .flatten()
                .filter_map(|b| match b {
                    BlockElem::Expr(e) => Some(e),
                    BlockElem::Star(_) => None,
                })
                .collect(),
        }
    }
}

impl Stmt {
    /// The expressions of the statement, in source order.
    pub fn exprs(&self) -> Vec<&Expr> {
        match &self.kind {
            StmtKind::Param { ty, value, .. } => {
                let mut out = Vec::new();
                match ty {
                    Some(ParamType::Vector(n)) => out.push(n),
                    Some(ParamType::Matrix(r, c)) => out.extend([r, c]),
                    Some(ParamType::Scalar) | None => {}
                }
                out.extend(value.iter());
                out
            }
            StmtKind::Var { ty, .. } => match ty {
                VarType::Scalar => Vec::new(),
                VarType::Sym(n) | VarType::Diag(n) => vec![n],
                VarType::Full(r, c) => std::iter::once(r).chain(c.iter()).collect(),
            },
            StmtKind::Let { value, .. } => vec![value],
            StmtKind::Def { body, .. } => vec![body],
            StmtKind::Lmi { opts, lhs, rhs, .. } => {
                opts.iter().map(|(_, e)| e).chain([lhs, rhs]).collect()
            }
            StmtKind::Objective { expr, .. } => vec![expr],
            StmtKind::Option { .. } => Vec::new(),
            StmtKind::Synth { args, .. } => args.iter().collect(),
        }
    }
}
