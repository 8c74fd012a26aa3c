//! The built-in functions, constants and options of the language: names, arities and
//! one-line documentation. `resolve` checks calls against this table; `elaborate`
//! implements them; `lmi-dsl/README.md` mirrors it.

/// A built-in function: name, minimum and maximum number of arguments, documentation.
pub struct Builtin {
    pub name: &'static str,
    pub min_args: usize,
    pub max_args: usize,
    pub doc: &'static str,
}

pub const FUNCTIONS: &[Builtin] = &[
    Builtin {
        name: "eye",
        min_args: 1,
        max_args: 1,
        doc: "`eye(n)`: the n x n identity",
    },
    Builtin {
        name: "zeros",
        min_args: 1,
        max_args: 2,
        doc: "`zeros(n, m)`: an n x m zero matrix (`zeros(n)` is n x n)",
    },
    Builtin {
        name: "ones",
        min_args: 1,
        max_args: 2,
        doc: "`ones(n, m)`: an n x m matrix of ones (`ones(n)` is n x n)",
    },
    Builtin {
        name: "diag",
        min_args: 1,
        max_args: 1,
        doc: "`diag(v)`: the diagonal matrix of a vector; of a square matrix, its diagonal as a column",
    },
    Builtin {
        name: "sqrt",
        min_args: 1,
        max_args: 1,
        doc: "`sqrt(C)`: elementwise square root of a constant",
    },
    Builtin {
        name: "exp",
        min_args: 1,
        max_args: 1,
        doc: "`exp(C)`: elementwise exponential of a constant",
    },
    Builtin {
        name: "log",
        min_args: 1,
        max_args: 1,
        doc: "`log(C)`: elementwise natural logarithm of a constant",
    },
    Builtin {
        name: "abs",
        min_args: 1,
        max_args: 1,
        doc: "`abs(C)`: elementwise absolute value of a constant",
    },
    Builtin {
        name: "sin",
        min_args: 1,
        max_args: 1,
        doc: "`sin(C)`: elementwise sine of a constant (radians)",
    },
    Builtin {
        name: "cos",
        min_args: 1,
        max_args: 1,
        doc: "`cos(C)`: elementwise cosine of a constant (radians)",
    },
    Builtin {
        name: "tan",
        min_args: 1,
        max_args: 1,
        doc: "`tan(C)`: elementwise tangent of a constant (radians)",
    },
    Builtin {
        name: "tr",
        min_args: 1,
        max_args: 1,
        doc: "`tr(X)`: the trace of a square matrix (may contain variables)",
    },
    Builtin {
        name: "He",
        min_args: 1,
        max_args: 1,
        doc: "`He(X)`: X + X' (may contain variables)",
    },
    Builtin {
        name: "inv",
        min_args: 1,
        max_args: 1,
        doc: "`inv(C)`: the inverse of a constant square matrix",
    },
    Builtin {
        name: "kron",
        min_args: 2,
        max_args: 2,
        doc: "`kron(A, B)`: the Kronecker product (one factor may contain variables)",
    },
    Builtin {
        name: "blkdiag",
        min_args: 1,
        max_args: 64,
        doc: "`blkdiag(A, B, ...)`: the block-diagonal matrix (may contain variables)",
    },
    Builtin {
        name: "rows",
        min_args: 1,
        max_args: 1,
        doc: "`rows(X)`: the number of rows",
    },
    Builtin {
        name: "cols",
        min_args: 1,
        max_args: 1,
        doc: "`cols(X)`: the number of columns",
    },
];

pub fn function(name: &str) -> Option<&'static Builtin> {
    FUNCTIONS.iter().find(|b| b.name == name)
}

/// Built-in constants (a user definition of the same name takes precedence).
pub const CONSTANTS: &[(&str, &str)] = &[
    ("I", "the identity, its size taken from where it is used"),
    ("pi", "3.14159…"),
];

/// The kind of value an option takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OptionKind {
    /// A number >= 0.
    NonNegative,
    /// A number > 0.
    Positive,
    /// An integer >= 0.
    Count,
    /// One of the listed words.
    Word(&'static [&'static str]),
}

pub struct OptionSpec {
    pub name: &'static str,
    pub kind: OptionKind,
    pub default: &'static str,
    pub doc: &'static str,
}

/// Every option a spec may set with `option NAME = VALUE;`.
pub const OPTIONS: &[OptionSpec] = &[
    OptionSpec {
        name: "margin",
        kind: OptionKind::NonNegative,
        default: "1e-6",
        doc: "relative margin μ of strict inequalities: `M ≻ 0` is imposed as `M ⪰ μ·D`, D the diagonal of M's coefficient magnitudes, or of its entries' sizes at a first design when those misjudge the units (the report says which)",
    },
    OptionSpec {
        name: "tol_gap_abs",
        kind: OptionKind::Positive,
        default: "1e-8",
        doc: "Clarabel's absolute duality-gap tolerance",
    },
    OptionSpec {
        name: "tol_gap_rel",
        kind: OptionKind::Positive,
        default: "1e-8",
        doc: "Clarabel's relative duality-gap tolerance",
    },
    OptionSpec {
        name: "tol_feas",
        kind: OptionKind::Positive,
        default: "1e-8",
        doc: "Clarabel's feasibility tolerance",
    },
    OptionSpec {
        name: "max_iter",
        kind: OptionKind::Count,
        default: "200",
        doc: "maximum interior-point iterations",
    },
    OptionSpec {
        name: "time_limit",
        kind: OptionKind::Positive,
        default: "inf",
        doc: "solver time limit in seconds",
    },
    OptionSpec {
        name: "direct_solver",
        kind: OptionKind::Word(&["faer", "qdldl"]),
        default: "faer",
        doc: "sparse LDL factorisation used by Clarabel",
    },
    OptionSpec {
        name: "threads",
        kind: OptionKind::Count,
        default: "0",
        doc: "threads of the faer LDL (0: all cores)",
    },
    OptionSpec {
        name: "verbose",
        kind: OptionKind::Word(&["true", "false"]),
        default: "false",
        doc: "print Clarabel's iteration log on stderr",
    },
    OptionSpec {
        name: "eq_tol",
        kind: OptionKind::Positive,
        default: "1e-7",
        doc: "relative residual tolerance when verifying equalities",
    },
    OptionSpec {
        name: "scaling",
        kind: OptionKind::Word(&["auto", "none"]),
        default: "auto",
        doc: "rescale the compiled problem before solving (exact change of coordinates)",
    },
    OptionSpec {
        name: "centre",
        kind: OptionKind::NonNegative,
        default: "0",
        doc: "after an optimal solve, re-solve within this relative distance of the optimum maximising the margins (0: off)",
    },
];

pub fn option(name: &str) -> Option<&'static OptionSpec> {
    OPTIONS.iter().find(|o| o.name == name)
}
