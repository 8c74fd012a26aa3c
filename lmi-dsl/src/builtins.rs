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
        name: "asin",
        min_args: 1,
        max_args: 1,
        doc: "`asin(C)`: elementwise inverse sine of a constant in [-1, 1] (radians)",
    },
    Builtin {
        name: "acos",
        min_args: 1,
        max_args: 1,
        doc: "`acos(C)`: elementwise inverse cosine of a constant in [-1, 1] (radians; `sector(X, PA, acos(zeta))` for a damping ratio zeta)",
    },
    Builtin {
        name: "atan",
        min_args: 1,
        max_args: 1,
        doc: "`atan(C)`: elementwise inverse tangent of a constant (radians)",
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

/// The options table lives in the contract crate (`lmi_ir::options`).
pub use lmi_ir::options::{OPTIONS, OptionInput, OptionKind, OptionSpec, option};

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
