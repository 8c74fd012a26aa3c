//! Solver settings and the call into Clarabel.
//!
//! Stage: [`ConicProblem`] → [`solve`] → [`RawSolution`]. Settings come from the
//! problem's `option` statements ([`SolverSettings::from_options`]) and then from
//! command-line overrides ([`SolverSettings::apply_override`]).
//!
//! This is the only module that names Clarabel types. Consecutive `Zero` (and
//! consecutive `Nonneg`) cones are merged into one Clarabel cone here: that changes
//! nothing mathematically, keeps Clarabel's cone count small, and leaves the
//! per-constraint provenance (which lives in [`crate::conic::Provenance`]) intact.
//!
//! Clarabel prints its iteration log to **stdout** by default
//! (`clarabel-0.11.1/src/io/mod.rs`, `PrintTarget::default`); with `verbose` on we
//! redirect it to stderr (`ConfigurablePrintTarget::print_to_stream`) so that the
//! standard output stays reserved for reports and emitted files.
//!
//! Infeasible and unbounded problems are outcomes ([`Status`]), not errors; only a
//! failure to set the solver up at all is a [`SolveError`].

use std::collections::BTreeMap;

use lmi_ir::ir::{Loc, OptionSetting, OptionValue};
use lmi_ir::options;

use crate::conic::{Cone, ConicProblem};

/// The sparse direct solver used for Clarabel's KKT systems.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum DirectSolver {
    /// faer's supernodal LDLᵀ (`direct_solve_method = "faer"`), multithreaded.
    Faer,
    /// Clarabel's built-in QDLDL (`"qdldl"`), single-threaded.
    Qdldl,
    /// Let Clarabel choose (`"auto"`).
    Auto,
}

impl DirectSolver {
    /// The value of Clarabel's `direct_solve_method` setting.
    pub fn clarabel_name(self) -> &'static str {
        match self {
            DirectSolver::Faer => "faer",
            DirectSolver::Qdldl => "qdldl",
            DirectSolver::Auto => "auto",
        }
    }
}

/// How the problem is rescaled before the solve (see [`crate::scale`]).
#[derive(
    Clone,
    Copy,
    Debug,
    PartialEq,
    Eq,
    Hash,
    serde::Serialize,
    serde::Deserialize,
    schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum ScalingMode {
    /// Data equilibration, then a second pass from the first solution when the
    /// first answer does not verify.
    Auto,
    /// Hand the compiled problem to the solver as it is.
    None,
}

impl ScalingMode {
    pub fn as_str(self) -> &'static str {
        match self {
            ScalingMode::Auto => "auto",
            ScalingMode::None => "none",
        }
    }
}

/// Typed settings for compile, solve and verify. `Default` gives the documented
/// defaults (Clarabel's own, except `direct_solver`, `verbose`).
#[derive(Clone, Debug, PartialEq)]
pub struct SolverSettings {
    /// Absolute duality gap tolerance (Clarabel `tol_gap_abs`, default `1e-8`).
    pub tol_gap_abs: f64,
    /// Relative duality gap tolerance (Clarabel `tol_gap_rel`, default `1e-8`).
    pub tol_gap_rel: f64,
    /// Primal/dual feasibility tolerance (Clarabel `tol_feas`, default `1e-8`).
    pub tol_feas: f64,
    /// Iteration limit (Clarabel `max_iter`, default `200`).
    pub max_iter: u32,
    /// Time limit in seconds (Clarabel `time_limit`, default `inf`).
    pub time_limit: f64,
    /// KKT solver (Clarabel `direct_solve_method`, default `faer`).
    pub direct_solver: DirectSolver,
    /// Threads for the faer KKT solver, `0` = let faer/rayon choose (Clarabel
    /// `max_threads`, default `0`).
    pub threads: u32,
    /// Print Clarabel's iteration log (to stderr). Default `false`.
    pub verbose: bool,
    /// Relative margin `μ` of strict LMIs, `M ≻ 0` becomes `M ⪰ μ·D`
    /// (see [`crate::compile`]). Default `1e-6`.
    pub margin: f64,
    /// Relative tolerance of equality constraints in verification. Default `1e-7`.
    pub eq_tol: f64,
    /// Relative tolerance of non-strict LMIs in verification. Default `1e-7`.
    pub psd_tol: f64,
    /// Apply the reduction rewrite ([`crate::reduce`]). Default `true`.
    pub reduce: bool,
    /// Eliminate equalities exactly before the solve ([`crate::eliminate`]).
    /// Default `true`.
    pub eliminate: bool,
    /// Rescaling before the solve ([`crate::scale`]). Default `auto`.
    pub scaling: ScalingMode,
    /// Centring tolerance `τ` (`0` = off): after an optimal solve, re-solve with the
    /// objective within `τ·max(1, |opt|)` of the optimum maximising the strict
    /// margins ([`crate::centre`]). Default `0`.
    pub centre: f64,
    /// Not an option: when set, the margin's `dᵢ` is the size of diagonal entry `i`'s
    /// terms at this point (`|c₀| + Σ|cₖxₖ|`, indexed by `VarId`) instead of its
    /// largest coefficient ([`crate::compile::margin_d`]). Set by [`crate::run`] when
    /// the coefficients misjudge the units of the unknowns. Default `None`.
    pub margin_point: Option<std::sync::Arc<Vec<f64>>>,
    /// The elaboration's resource limits ([`options::Limits`]), as set by the spec
    /// and `--option`. The elaborator applies them before the solver exists (the
    /// driver hands the command line's to `lmi_dsl::Model::with_limit_overrides`);
    /// they are kept here so that one table serves both. Default: the table's.
    pub limits: options::Limits,
}

impl Default for SolverSettings {
    fn default() -> Self {
        SolverSettings {
            tol_gap_abs: 1e-8,
            tol_gap_rel: 1e-8,
            tol_feas: 1e-8,
            max_iter: 200,
            time_limit: f64::INFINITY,
            direct_solver: DirectSolver::Faer,
            threads: 0,
            verbose: false,
            margin: 1e-6,
            eq_tol: 1e-7,
            psd_tol: 1e-7,
            reduce: true,
            eliminate: true,
            scaling: ScalingMode::Auto,
            centre: 0.0,
            margin_point: None,
            limits: options::Limits::default(),
        }
    }
}

/// A rejected option value, with the location of the `option` statement (`None`
/// for a command-line override).
#[derive(Clone, Debug, PartialEq)]
pub struct OptionError {
    pub name: String,
    pub loc: Option<Loc>,
    pub message: String,
}

impl std::fmt::Display for OptionError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.loc {
            Some(loc) => write!(f, "{loc}: option `{}`: {}", self.name, self.message),
            None => write!(f, "option `{}`: {}", self.name, self.message),
        }
    }
}

impl std::error::Error for OptionError {}

fn show(v: &OptionValue) -> String {
    match v {
        OptionValue::Number(x) => format!("`{}`", lmi_ir::numfmt::fmt_report(*x)),
        OptionValue::Word(w) => format!("`{w}`"),
    }
}

impl SolverSettings {
    /// Settings from the problem's `option` statements, starting from the defaults.
    /// Names this crate does not know are ignored (the DSL checker owns unknown
    /// names, and other stages may read their own options). All bad values are
    /// reported, not only the first.
    pub fn from_options(
        options: &BTreeMap<String, OptionSetting>,
    ) -> Result<Self, Vec<OptionError>> {
        let mut s = SolverSettings::default();
        let mut errors = Vec::new();
        for (name, setting) in options {
            if options::option(name).is_some()
                && let Err(e) = s.set(name, &setting.value, Some(setting.loc))
            {
                errors.push(e);
            }
        }
        if errors.is_empty() {
            Ok(s)
        } else {
            Err(errors)
        }
    }

    /// Applies a command-line override `name=value` (value text as typed: a number
    /// or a word). Unknown names are an error here, because nobody else checks them.
    pub fn apply_override(&mut self, name: &str, value: &str) -> Result<(), OptionError> {
        if options::option(name).is_none() {
            return Err(OptionError {
                name: name.to_string(),
                loc: None,
                message: format!(
                    "unknown option, expected one of {}",
                    options::OPTIONS
                        .iter()
                        .map(|o| format!("`{}`", o.name))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            });
        }
        let v = value.trim();
        let parsed = match v.parse::<f64>() {
            Ok(x) => OptionValue::Number(x),
            Err(_) => OptionValue::Word(v.to_string()),
        };
        self.set(name, &parsed, None)
    }

    /// Applies `name=value` strings in order, collecting every error.
    pub fn apply_overrides<'a>(
        &mut self,
        pairs: impl IntoIterator<Item = &'a str>,
    ) -> Result<(), Vec<OptionError>> {
        let mut errors = Vec::new();
        for pair in pairs {
            let r = match pair.split_once('=') {
                Some((n, v)) => self.apply_override(n.trim(), v),
                None => Err(OptionError {
                    name: pair.to_string(),
                    loc: None,
                    message: format!("expected `name=value`, found `{pair}`"),
                }),
            };
            if let Err(e) = r {
                errors.push(e);
            }
        }
        if errors.is_empty() {
            Ok(())
        } else {
            Err(errors)
        }
    }

    /// Sets one option of [`lmi_ir::options::OPTIONS`] from a typed value: the
    /// value is checked by the table's rule ([`options::OptionKind::accepts`], the
    /// same as the language's), then converted.
    pub fn set(
        &mut self,
        name: &str,
        value: &OptionValue,
        loc: Option<Loc>,
    ) -> Result<(), OptionError> {
        let err = |message: String| OptionError {
            name: name.to_string(),
            loc,
            message,
        };
        let Some(spec) = options::option(name) else {
            return Err(err("unknown option".to_string()));
        };
        let input = match value {
            OptionValue::Number(x) => options::OptionInput::Number(*x),
            OptionValue::Word(w) => options::OptionInput::Word(w),
        };
        if !spec.kind.accepts(input) {
            return Err(err(format!(
                "expected {}, found {}",
                spec.kind.expected(),
                show(value)
            )));
        }
        let number = || match input {
            options::OptionInput::Number(x) => x,
            options::OptionInput::Word(_) => f64::INFINITY, // `inf`, the only word number
        };
        let word = || match input {
            options::OptionInput::Word(w) => w,
            options::OptionInput::Number(_) => "",
        };
        let boolean = || word() == "true" || number() == 1.0;
        match name {
            "tol_gap_abs" => self.tol_gap_abs = number(),
            "tol_gap_rel" => self.tol_gap_rel = number(),
            "tol_feas" => self.tol_feas = number(),
            "eq_tol" => self.eq_tol = number(),
            "psd_tol" => self.psd_tol = number(),
            "max_iter" => self.max_iter = number() as u32,
            "threads" => self.threads = number() as u32,
            "time_limit" => self.time_limit = number(),
            "margin" => self.margin = number(),
            "centre" => self.centre = number(),
            "direct_solver" => {
                self.direct_solver = match word() {
                    "qdldl" => DirectSolver::Qdldl,
                    "auto" => DirectSolver::Auto,
                    _ => DirectSolver::Faer,
                }
            }
            "scaling" => {
                self.scaling = if word() == "none" {
                    ScalingMode::None
                } else {
                    ScalingMode::Auto
                }
            }
            "verbose" => self.verbose = boolean(),
            "reduce" => self.reduce = boolean(),
            "eliminate" => self.eliminate = boolean(),
            n if options::Limits::NAMES.contains(&n) => {
                self.limits.set(n, input);
            }
            // A name in the table without a field here is a bug of this function,
            // caught by `every_option_of_the_table_is_settable`.
            _ => return Err(err("option not handled by the solver settings".to_string())),
        }
        Ok(())
    }
}

/// The solver's verdict, as data. `Unbounded` is Clarabel's `DualInfeasible`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Status {
    Solved,
    AlmostSolved,
    Infeasible,
    AlmostInfeasible,
    Unbounded,
    AlmostUnbounded,
    MaxIterations,
    MaxTime,
    NumericalError,
    InsufficientProgress,
    CallbackTerminated,
    Unsolved,
}

/// The four classes of the report schema.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum StatusClass {
    Solved,
    Infeasible,
    Unbounded,
    Failed,
}

impl StatusClass {
    pub fn as_str(self) -> &'static str {
        match self {
            StatusClass::Solved => "solved",
            StatusClass::Infeasible => "infeasible",
            StatusClass::Unbounded => "unbounded",
            StatusClass::Failed => "failed",
        }
    }
}

impl Status {
    /// Clarabel's name of the status (`SolverStatus` variant).
    pub fn raw_name(self) -> &'static str {
        match self {
            Status::Solved => "Solved",
            Status::AlmostSolved => "AlmostSolved",
            Status::Infeasible => "PrimalInfeasible",
            Status::AlmostInfeasible => "AlmostPrimalInfeasible",
            Status::Unbounded => "DualInfeasible",
            Status::AlmostUnbounded => "AlmostDualInfeasible",
            Status::MaxIterations => "MaxIterations",
            Status::MaxTime => "MaxTime",
            Status::NumericalError => "NumericalError",
            Status::InsufficientProgress => "InsufficientProgress",
            Status::CallbackTerminated => "CallbackTerminated",
            Status::Unsolved => "Unsolved",
        }
    }

    pub fn class(self) -> StatusClass {
        match self {
            Status::Solved | Status::AlmostSolved => StatusClass::Solved,
            Status::Infeasible | Status::AlmostInfeasible => StatusClass::Infeasible,
            Status::Unbounded | Status::AlmostUnbounded => StatusClass::Unbounded,
            _ => StatusClass::Failed,
        }
    }

    /// True when `x` is a (possibly inaccurate) primal point worth retrieving and
    /// verifying rather than an infeasibility certificate.
    pub fn has_primal_point(self) -> bool {
        !matches!(
            self.class(),
            StatusClass::Infeasible | StatusClass::Unbounded
        ) && self != Status::Unsolved
    }

    fn from_clarabel(s: clarabel::solver::SolverStatus) -> Status {
        use clarabel::solver::SolverStatus as S;
        match s {
            S::Solved => Status::Solved,
            S::AlmostSolved => Status::AlmostSolved,
            S::PrimalInfeasible => Status::Infeasible,
            S::AlmostPrimalInfeasible => Status::AlmostInfeasible,
            S::DualInfeasible => Status::Unbounded,
            S::AlmostDualInfeasible => Status::AlmostUnbounded,
            S::MaxIterations => Status::MaxIterations,
            S::MaxTime => Status::MaxTime,
            S::NumericalError => Status::NumericalError,
            S::InsufficientProgress => Status::InsufficientProgress,
            S::CallbackTerminated => Status::CallbackTerminated,
            S::Unsolved => Status::Unsolved,
        }
    }
}

impl std::fmt::Display for Status {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.raw_name())
    }
}

/// Which certificate the solver returned for an infeasible or unbounded problem.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Certificate {
    /// `z ∈ K*` with `Aᵀz = 0` and `bᵀz < 0`: no `x` satisfies the constraints.
    /// `b_dot_z` is `bᵀz` as returned.
    PrimalInfeasible { b_dot_z: f64 },
    /// `x` with `−A x ∈ K` and `qᵀx < 0`: a ray along which the objective decreases
    /// without bound. `q_dot_x` is `qᵀx` as returned.
    DualInfeasible { q_dot_x: f64 },
}

/// What Clarabel returned, in conic coordinates.
#[derive(Clone, Debug, PartialEq)]
pub struct RawSolution {
    pub status: Status,
    /// Primal point (or the unboundedness ray).
    pub x: Vec<f64>,
    /// Slack `s = b − A x` as reported by the solver.
    pub s: Vec<f64>,
    /// Dual variable (or the infeasibility certificate), one entry per row.
    pub z: Vec<f64>,
    pub iterations: u32,
    /// Clarabel's own solve timer, seconds.
    pub solve_time_s: f64,
    /// `qᵀx` (conic sense); NaN when infeasible.
    pub obj_primal: f64,
    pub obj_dual: f64,
    pub r_prim: f64,
    pub r_dual: f64,
    pub certificate: Option<Certificate>,
}

/// The solver could not be set up (a defect of this crate, not of the input).
#[derive(Clone, Debug, PartialEq)]
pub enum SolveError {
    /// The conic problem broke its invariants.
    InvalidProblem(String),
    /// Clarabel rejected the data or the settings.
    Setup(String),
    /// Clarabel panicked during the solve.
    Panicked(String),
}

impl std::fmt::Display for SolveError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SolveError::InvalidProblem(m) => {
                write!(f, "internal error: invalid conic problem: {m}")
            }
            SolveError::Setup(m) => write!(f, "internal error: solver setup failed: {m}"),
            SolveError::Panicked(m) => write!(f, "internal error: solver panicked: {m}"),
        }
    }
}

impl std::error::Error for SolveError {}

/// Solves the conic problem with Clarabel.
pub fn solve(conic: &ConicProblem, settings: &SolverSettings) -> Result<RawSolution, SolveError> {
    use clarabel::algebra::CscMatrix;
    use clarabel::io::ConfigurablePrintTarget;
    use clarabel::solver::{
        DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, PSDTriangleConeT,
        SupportedConeT, ZeroConeT,
    };

    conic.validate().map_err(SolveError::InvalidProblem)?;

    // The pure-Rust BLAS/LAPACK provider must be linked in before Clarabel's PSD
    // cone calls into it (see `lapack::ensure_linked`).
    #[cfg(all(feature = "pure-rust-lapack", not(feature = "openblas")))]
    crate::lapack::ensure_linked();

    let mut cones: Vec<SupportedConeT<f64>> = Vec::with_capacity(conic.cones.len());
    for c in &conic.cones {
        match (*c, cones.last_mut()) {
            (Cone::Zero(m), Some(ZeroConeT(k))) => *k += m,
            (Cone::Nonneg(m), Some(NonnegativeConeT(k))) => *k += m,
            (Cone::Zero(m), _) => cones.push(ZeroConeT(m)),
            (Cone::Nonneg(m), _) => cones.push(NonnegativeConeT(m)),
            (Cone::Psd(n), _) => cones.push(PSDTriangleConeT(n)),
        }
    }
    let csc = conic.to_csc();
    let a = CscMatrix::new(csc.m, csc.n, csc.colptr, csc.rowval, csc.nzval);
    let p = CscMatrix::zeros((conic.n_vars, conic.n_vars));

    let clarabel_settings = DefaultSettingsBuilder::default()
        .verbose(settings.verbose)
        .tol_gap_abs(settings.tol_gap_abs)
        .tol_gap_rel(settings.tol_gap_rel)
        .tol_feas(settings.tol_feas)
        .max_iter(settings.max_iter)
        .time_limit(settings.time_limit)
        .direct_solve_method(settings.direct_solver.clarabel_name().to_string())
        .max_threads(settings.threads)
        .build()
        .map_err(|e| SolveError::Setup(e.to_string()))?;

    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        let mut solver = DefaultSolver::new(&p, &conic.q, &a, &conic.b, &cones, clarabel_settings)
            .map_err(|e| SolveError::Setup(e.to_string()))?;
        if settings.verbose {
            solver.print_to_stream(Box::new(std::io::stderr()));
        }
        solver.solve();
        let sol = &solver.solution;
        Ok::<_, SolveError>(RawSolution {
            status: Status::from_clarabel(sol.status),
            x: sol.x.clone(),
            s: sol.s.clone(),
            z: sol.z.clone(),
            iterations: sol.iterations,
            solve_time_s: sol.solve_time,
            obj_primal: sol.obj_val,
            obj_dual: sol.obj_val_dual,
            r_prim: sol.r_prim,
            r_dual: sol.r_dual,
            certificate: None,
        })
    }));
    let mut raw = match result {
        Ok(r) => r?,
        Err(panic) => {
            let msg = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".to_string());
            return Err(SolveError::Panicked(msg));
        }
    };
    raw.certificate = match raw.status.class() {
        crate::solve::StatusClass::Infeasible => Some(Certificate::PrimalInfeasible {
            b_dot_z: raw.z.iter().zip(&conic.b).map(|(z, b)| z * b).sum(),
        }),
        crate::solve::StatusClass::Unbounded => Some(Certificate::DualInfeasible {
            q_dot_x: raw.x.iter().zip(&conic.q).map(|(x, q)| x * q).sum(),
        }),
        _ => None,
    };
    Ok(raw)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn opt(v: OptionValue, line: u32) -> OptionSetting {
        OptionSetting {
            value: v,
            loc: Loc { line, col: 1 },
        }
    }

    #[test]
    fn defaults_match_clarabel() {
        // Clarabel's own defaults (clarabel-0.11.1/src/solver/implementations/default/settings.rs).
        let c = clarabel::solver::DefaultSettings::<f64>::default();
        let s = SolverSettings::default();
        assert_eq!(s.tol_gap_abs, c.tol_gap_abs);
        assert_eq!(s.tol_gap_rel, c.tol_gap_rel);
        assert_eq!(s.tol_feas, c.tol_feas);
        assert_eq!(s.max_iter, c.max_iter);
        assert_eq!(s.time_limit, c.time_limit);
        assert_eq!(s.threads, c.max_threads);
    }

    #[test]
    fn options_are_typed_and_located() {
        let mut o = BTreeMap::new();
        o.insert("max_iter".to_string(), opt(OptionValue::Number(50.0), 3));
        o.insert(
            "verbose".to_string(),
            opt(OptionValue::Word("true".into()), 4),
        );
        o.insert(
            "direct_solver".to_string(),
            opt(OptionValue::Word("qdldl".into()), 5),
        );
        o.insert("margin".to_string(), opt(OptionValue::Number(1e-3), 6));
        o.insert(
            "somebody_elses".to_string(),
            opt(OptionValue::Number(1.0), 7),
        );
        let s = SolverSettings::from_options(&o).unwrap();
        assert_eq!(s.max_iter, 50);
        assert!(s.verbose);
        assert_eq!(s.direct_solver, DirectSolver::Qdldl);
        assert_eq!(s.margin, 1e-3);

        let mut bad = BTreeMap::new();
        bad.insert("max_iter".to_string(), opt(OptionValue::Number(2.5), 3));
        bad.insert("tol_feas".to_string(), opt(OptionValue::Number(-1.0), 9));
        let errs = SolverSettings::from_options(&bad).unwrap_err();
        assert_eq!(errs.len(), 2);
        assert_eq!(
            errs[0].to_string(),
            "3:1: option `max_iter`: expected an integer >= 0, found `2.5`"
        );
        assert_eq!(errs[1].loc, Some(Loc { line: 9, col: 1 }));
        assert_eq!(errs[1].message, "expected a number > 0, found `-1`");
    }

    #[test]
    fn overrides() {
        let mut s = SolverSettings::default();
        s.apply_overrides([
            "threads=2",
            "verbose=0",
            "time_limit=inf",
            "tol_gap_rel = 1e-6",
        ])
        .unwrap();
        assert_eq!(s.threads, 2);
        assert!(!s.verbose);
        assert_eq!(s.time_limit, f64::INFINITY);
        assert_eq!(s.tol_gap_rel, 1e-6);
        let errs = s
            .apply_overrides(["bogus=1", "direct_solver=mkl", "margin"])
            .unwrap_err();
        assert_eq!(errs.len(), 3);
        assert!(
            errs[0]
                .message
                .starts_with("unknown option, expected one of `margin`, `tol_gap_abs`")
        );
        assert_eq!(
            errs[1].to_string(),
            "option `direct_solver`: expected one of `faer`, `qdldl`, `auto`, found `mkl`"
        );
        assert_eq!(errs[2].message, "expected `name=value`, found `margin`");
    }

    #[test]
    fn every_option_of_the_table_is_settable_with_its_default() {
        // The table's documented default, set explicitly, gives exactly
        // `SolverSettings::default()`: the table and the settings agree.
        for o in options::OPTIONS {
            assert!(!o.doc.is_empty(), "{}", o.name);
            let mut s = SolverSettings::default();
            s.apply_override(o.name, o.default)
                .unwrap_or_else(|e| panic!("{}: {e}", o.name));
            assert_eq!(s, SolverSettings::default(), "{} = {}", o.name, o.default);
        }
    }

    #[test]
    fn the_language_and_the_settings_accept_the_same_values() {
        // Every option with a spread of values: the language's checker (an `option`
        // statement in a spec) and the solver's settings (`--option`) agree on each.
        let values = [
            "0",
            "1",
            "-1",
            "0.5",
            "2.5",
            "1e-6",
            "1e300",
            "4294967296",
            "inf",
            "true",
            "false",
            "faer",
            "qdldl",
            "auto",
            "none",
            "mkl",
        ];
        for o in options::OPTIONS {
            for v in values {
                let text = format!(
                    "option {} = {v};\nvar x: scalar;\nminimize x;\nlmi c: x >= 0;\n",
                    o.name
                );
                let c = lmi_dsl::compile("t.lmi", &text, &[]);
                let language = !c.diagnostics.iter().any(|d| d.is_error());
                let solver = SolverSettings::default().apply_override(o.name, v).is_ok();
                assert_eq!(
                    language, solver,
                    "option {} = {v}: language {language}, solver {solver}",
                    o.name
                );
            }
        }
    }
}
