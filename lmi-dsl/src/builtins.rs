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
    /// A finite number >= 0.
    NonNegative,
    /// A finite number > 0.
    Positive,
    /// A number > 0 or the word `inf`.
    PositiveOrInf,
    /// An integer >= 0 (at most 2³² − 1).
    Count,
    /// `true`, `false`, `1` or `0`.
    Bool,
    /// One of the listed words.
    Word(&'static [&'static str]),
}

impl OptionKind {
    /// What a value of this kind looks like, for messages ("a number > 0").
    pub fn expected(self) -> String {
        match self {
            OptionKind::NonNegative => "a number >= 0".into(),
            OptionKind::Positive => "a number > 0".into(),
            OptionKind::PositiveOrInf => "a number > 0 or `inf`".into(),
            OptionKind::Count => "an integer >= 0".into(),
            OptionKind::Bool => "`true`, `false`, `1` or `0`".into(),
            OptionKind::Word(words) => {
                let list: Vec<String> = words.iter().map(|w| format!("`{w}`")).collect();
                format!("one of {}", list.join(", "))
            }
        }
    }

    /// Whether `value` is a value of this kind: the one rule that both the
    /// language's checker and the solver's settings apply.
    pub fn accepts(self, value: OptionInput<'_>) -> bool {
        match (self, value) {
            (OptionKind::NonNegative, OptionInput::Number(x)) => x.is_finite() && x >= 0.0,
            (OptionKind::Positive, OptionInput::Number(x)) => x.is_finite() && x > 0.0,
            (OptionKind::PositiveOrInf, OptionInput::Number(x)) => x > 0.0,
            (OptionKind::PositiveOrInf, OptionInput::Word(w)) => w == "inf",
            (OptionKind::Count, OptionInput::Number(x)) => {
                x.fract() == 0.0 && x >= 0.0 && x <= f64::from(u32::MAX)
            }
            (OptionKind::Bool, OptionInput::Number(x)) => x == 0.0 || x == 1.0,
            (OptionKind::Bool, OptionInput::Word(w)) => w == "true" || w == "false",
            (OptionKind::Word(words), OptionInput::Word(w)) => words.contains(&w),
            _ => false,
        }
    }
}

/// An option value as written (spec text or command line), before it is typed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum OptionInput<'a> {
    Number(f64),
    Word(&'a str),
}

pub struct OptionSpec {
    pub name: &'static str,
    pub kind: OptionKind,
    pub default: &'static str,
    pub doc: &'static str,
}

/// Every option, for `option NAME = VALUE;` in a spec and `--option NAME=VALUE` on the
/// command line alike: the one table. The solver's settings
/// (`lmi_solver::SolverSettings::set`) give each name its typed field.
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
        doc: "Clarabel's primal and dual feasibility tolerance",
    },
    OptionSpec {
        name: "max_iter",
        kind: OptionKind::Count,
        default: "200",
        doc: "maximum interior-point iterations per solver attempt",
    },
    OptionSpec {
        name: "time_limit",
        kind: OptionKind::PositiveOrInf,
        default: "inf",
        doc: "solver time limit per attempt, in seconds",
    },
    OptionSpec {
        name: "direct_solver",
        kind: OptionKind::Word(&["faer", "qdldl", "auto"]),
        default: "faer",
        doc: "sparse LDL factorisation of Clarabel's KKT systems (`auto`: Clarabel's choice)",
    },
    OptionSpec {
        name: "threads",
        kind: OptionKind::Count,
        default: "0",
        doc: "threads of the faer LDL (0: let the solver choose)",
    },
    OptionSpec {
        name: "verbose",
        kind: OptionKind::Bool,
        default: "false",
        doc: "print Clarabel's iteration log on stderr",
    },
    OptionSpec {
        name: "eq_tol",
        kind: OptionKind::Positive,
        default: "1e-7",
        doc: "relative residual tolerance when verifying equalities (relative to their terms at the point)",
    },
    OptionSpec {
        name: "psd_tol",
        kind: OptionKind::Positive,
        default: "1e-7",
        doc: "relative eigenvalue tolerance when verifying non-strict LMIs (relative to their entries at the point)",
    },
    OptionSpec {
        name: "reduce",
        kind: OptionKind::Bool,
        default: "true",
        doc: "split off structurally zero diagonal blocks of non-strict LMIs as equalities",
    },
    OptionSpec {
        name: "eliminate",
        kind: OptionKind::Bool,
        default: "true",
        doc: "eliminate equalities exactly (rational arithmetic) before the solve",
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_language_reference_lists_every_option() {
        let readme = include_str!("../README.md");
        let section = readme
            .split("## Options")
            .nth(1)
            .and_then(|s| s.split("\n## ").next())
            .expect("an Options section");
        for o in OPTIONS {
            assert!(
                section.contains(&format!("`{}`", o.name)),
                "lmi-dsl/README.md's Options table lacks `{}`",
                o.name
            );
        }
    }
}
