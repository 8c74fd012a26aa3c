//! The one table of options: every `option NAME = VALUE;` of a spec and every
//! `--option NAME=VALUE`, with its kind, default and documentation, and the one rule
//! for valid values ([`OptionKind::accepts`]). The language's checker (`lmi-dsl`) and
//! the solver's settings (`lmi_solver::SolverSettings::set`) both read it; their tests
//! check that they accept the same values and that the defaults agree.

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
    /// An integer >= 1 (at most 2⁵³, every such integer exact in f64): a resource limit.
    Size,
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
            OptionKind::Size => "an integer >= 1".into(),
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
            (OptionKind::Size, OptionInput::Number(x)) => {
                x.fract() == 0.0 && (1.0..=9_007_199_254_740_992.0).contains(&x)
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
    OptionSpec {
        name: "max_unknowns",
        kind: OptionKind::Size,
        default: "5000000",
        doc: "resource limit (E0406): the most scalar unknowns a spec may declare in all",
    },
    OptionSpec {
        name: "max_entries",
        kind: OptionKind::Size,
        default: "100000000",
        doc: "resource limit (E0406): the most entries of one matrix, constant or variable",
    },
    OptionSpec {
        name: "max_terms",
        kind: OptionKind::Size,
        default: "1000000000",
        doc: "resource limit (E0406): the most coefficient operations of one product of a constant and an affine matrix",
    },
    OptionSpec {
        name: "max_expansions",
        kind: OptionKind::Size,
        default: "1000000",
        doc: "resource limit (E0212): the most template expansions of one elaboration",
    },
];

/// The resource limits of one elaboration, checked before anything of that size is
/// allocated. Defaults are sized for a 2-core, 24 GiB machine; a spec raises or
/// lowers them with `option max_unknowns = N;` and the command line with
/// `--option max_unknowns=N`, which takes precedence over the spec.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    /// Scalar unknowns of the whole spec (`sym(2000)` has 2 001 000).
    pub max_unknowns: usize,
    /// Entries of one matrix: 10⁸ entries of a dense constant take 800 MB.
    pub max_entries: usize,
    /// Coefficient operations of one product `C·X` or `X·C` of a constant and an
    /// affine matrix (each one a term appended and merged): `A'*P*A` in `sym(n)`
    /// costs about n⁴, so n = 2000 is 1.6·10¹³ and refused, n = 170 is 8·10⁸.
    pub max_terms: usize,
    /// Template expansions: a chain of templates that each call the previous one
    /// twice doubles per level, and must stop with an error instead of running 2³⁰ times.
    pub max_expansions: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_unknowns: 5_000_000,
            max_entries: 100_000_000,
            max_terms: 1_000_000_000,
            max_expansions: 1_000_000,
        }
    }
}

impl Limits {
    /// The names of the limit options.
    pub const NAMES: [&'static str; 4] =
        ["max_unknowns", "max_entries", "max_terms", "max_expansions"];

    /// Sets the limit `name` to `value` when `name` is a limit and `value` a valid
    /// count ([`OptionKind::accepts`]); whether it did.
    pub fn set(&mut self, name: &str, value: OptionInput<'_>) -> bool {
        let ok = option(name).is_some_and(|o| o.kind.accepts(value));
        let OptionInput::Number(x) = value else {
            return false;
        };
        let slot = match name {
            "max_unknowns" => &mut self.max_unknowns,
            "max_entries" => &mut self.max_entries,
            "max_terms" => &mut self.max_terms,
            "max_expansions" => &mut self.max_expansions,
            _ => return false,
        };
        if ok {
            *slot = x as usize;
        }
        ok
    }
}

pub fn option(name: &str) -> Option<&'static OptionSpec> {
    OPTIONS.iter().find(|o| o.name == name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_limit_defaults_are_the_tables() {
        let mut l = Limits::default();
        for name in Limits::NAMES {
            let o = option(name).expect("in the table");
            let x: f64 = o.default.parse().expect("a number");
            assert!(l.set(name, OptionInput::Number(x)), "{name}");
        }
        assert_eq!(l, Limits::default());
        assert!(!l.set("max_terms", OptionInput::Number(-1.0)));
        assert!(!l.set("max_terms", OptionInput::Number(1.5)));
        assert!(!l.set("max_terms", OptionInput::Number(0.0)));
        assert!(l.set("max_terms", OptionInput::Number(8e9)));
        assert_eq!(l.max_terms, 8_000_000_000);
        assert!(!l.set("margin", OptionInput::Number(1.0)));
        assert!(l.set("max_terms", OptionInput::Number(7.0)));
        assert_eq!(l.max_terms, 7);
    }
}
