//! Stage 3, elaborate: [`ast::Spec`] + parameter values → [`ir::LmiProblem`].
//!
//! Evaluates params (applying `--set`/`--data` overrides), declares the scalar unknowns,
//! evaluates every expression to a constant matrix, a matrix of affine forms or a
//! flexible multiple of the identity (`I`, whose size comes from where it is used),
//! assembles block matrices (inferring the sizes of `0`, `I` and `*` blocks), and
//! reports shape, linearity and numeric errors with the spans of both operands. An
//! erroneous subexpression evaluates to `Value::Error`, which silences follow-up errors,
//! so that all independent errors of a file are reported at once.
//! Cost: linear in the number of stored coefficients (see `affine.rs`).

mod blocks;
mod calls;
mod ops;
mod sums;

use std::collections::{BTreeMap, HashMap};

use crate::affine::{AffMat, Mat, Spa, ToAff, lin_axpy, lin_scale};
use crate::ast::*;
use crate::builtins;
use crate::check;
use crate::diagnostics::{Diagnostic, codes};
use crate::ir::{self, LinExpr, Loc, VarKind};
use crate::span::{SourceSet, Span};
use crate::synth::Origin;

/// A value supplied from outside the spec for a param.
#[derive(Clone, Debug)]
pub enum OverrideValue {
    /// `--set NAME=EXPR`: evaluated where the param is declared (it may use earlier params).
    Expr(Expr),
    /// `--data FILE.json`: a number, vector or matrix.
    Matrix(Mat),
}

#[derive(Clone, Debug)]
pub struct Override {
    pub value: OverrideValue,
    /// Where the value was written (in the `--set` text or the data file).
    pub span: Span,
}

/// Param overrides by name. Later sources win over earlier ones (`--set` over `--data`).
pub type Overrides = BTreeMap<String, Override>;

/// The value of an expression during elaboration.
#[derive(Clone, Debug)]
pub enum Value {
    Const(Mat),
    Aff(AffMat),
    /// `c·I` with the size taken from the context.
    Eye(LinExpr),
    /// An error was already reported for this value.
    Error,
}

fn shape_str(r: usize, c: usize) -> String {
    format!("{r}x{c}")
}

impl Value {
    fn shape(&self) -> Option<(usize, usize)> {
        match self {
            Value::Const(m) => Some(m.shape()),
            Value::Aff(a) => Some(a.shape()),
            _ => None,
        }
    }

    fn describe(&self) -> String {
        match self {
            Value::Const(m) if m.is_scalar() => "a scalar".into(),
            Value::Const(m) => shape_str(m.rows, m.cols),
            Value::Aff(a) => shape_str(a.rows, a.cols),
            Value::Eye(_) => "a multiple of `I`".into(),
            Value::Error => "an error".into(),
        }
    }

    fn is_zero_scalar(&self) -> bool {
        matches!(self, Value::Const(m) if m.is_scalar() && m.data[0] == 0.0)
    }

    fn to_aff(&self) -> Option<AffMat> {
        match self {
            Value::Const(m) => Some(m.to_aff()),
            Value::Aff(a) => Some(a.clone()),
            _ => None,
        }
    }

    fn into_aff(self) -> Option<AffMat> {
        match self {
            Value::Const(m) => Some(m.to_aff()),
            Value::Aff(a) => Some(a),
            _ => None,
        }
    }

    /// Demote an affine value without variables to a constant.
    fn norm(self) -> Value {
        match self {
            Value::Aff(a) => match a.as_const() {
                Some(m) => Value::Const(m),
                None => Value::Aff(a),
            },
            v => v,
        }
    }

    fn scalar_lin(&self) -> Option<LinExpr> {
        match self {
            Value::Const(m) if m.is_scalar() => Some(LinExpr::constant(m.data[0])),
            Value::Aff(a) if a.rows == 1 && a.cols == 1 => Some(a.data[0].clone()),
            _ => None,
        }
    }
}

enum Binding {
    Value(Value),
    /// A template: the index of its `def` statement.
    Def(usize),
}

/// Everything the elaborator produces besides the problem: used by `--emit` and tests.
pub struct Elaborated {
    /// `None` when there are errors, or when something was dropped (see `dropped`).
    pub problem: Option<ir::LmiProblem>,
    pub diagnostics: Vec<Diagnostic>,
    /// Statements left out of the problem because a value they need is
    /// `Value::Error`. That is only right when an error explains it: when no stage
    /// reported one, the caller must report these as internal errors (see
    /// [`Dropped::internal_error`]), never solve the smaller problem.
    pub dropped: Vec<Dropped>,
    /// In reinterpretation mode: the numeric arguments of every construct call.
    pub construct_calls: Vec<ConstructCall>,
}

/// A statement (or part of one) that elaboration left out because a value it needs is
/// `Value::Error`.
#[derive(Clone, Debug)]
pub struct Dropped {
    /// What was left out, e.g. "constraint `lyap`".
    pub what: String,
    pub span: Span,
}

impl Dropped {
    /// The diagnostic for a drop that no error explains: an internal error, so that a
    /// constraint never disappears silently from the problem that is solved.
    pub fn internal_error(&self) -> Diagnostic {
        Diagnostic::error(
            codes::INTERNAL,
            format!(
                "internal error: {} evaluated to an error value, but no error was reported",
                self.what
            ),
        )
        .at(self.span, "left out of the problem")
        .with_note("lmi does not solve a problem with a silently missing part; please report this")
    }
}

pub use lmi_ir::reading::ConstructCall;

/// Options of the reinterpretation mode: names bound before elaboration (the recovered
/// controller matrices), and the variables of `synth` declarations made unusable.
#[derive(Clone, Debug, Default)]
pub struct Reinterp {
    pub prebound: Vec<(String, Mat)>,
}

struct Elab<'a> {
    spec: &'a Spec,
    sources: &'a SourceSet,
    overrides: &'a Overrides,
    diags: Vec<Diagnostic>,
    env: HashMap<String, Binding>,
    frames: Vec<HashMap<String, Value>>,
    /// Call sites of the templates being expanded (outermost first).
    calls: Vec<(String, Span)>,
    /// The resource limits in force (defaults, the spec's options, the command line).
    limits: Limits,
    /// Template expansions so far (bounded by `limits.max_expansions`).
    expansions: usize,
    /// A template error was reported: no further template is expanded (a recursive or
    /// runaway template must not keep expanding after its error).
    expansion_stopped: bool,
    decls: Vec<ir::VarDecl>,
    scalars: Vec<ir::ScalarVar>,
    spa: Spa,
    constraints: Vec<ir::Constraint>,
    objective: Option<ir::Objective>,
    options: BTreeMap<String, ir::OptionSetting>,
    option_spans: BTreeMap<String, Span>,
    params: BTreeMap<String, ir::DenseMatrix>,
    /// The partition of the most recently assembled block matrix, keyed by its span.
    partitions: HashMap<Span, ir::BlockPartition>,
    synths: Vec<ir::SynthDecl>,
    synth_var_names: Vec<Vec<String>>,
    failed_synths: Vec<String>,
    /// Numeric mode (for testing): variables evaluate to these values, so every
    /// expression is computed by the constant code path.
    point: Option<&'a [f64]>,
    reinterp: bool,
    construct_calls: Vec<ConstructCall>,
    dropped: Vec<Dropped>,
}

const MAX_TEMPLATE_DEPTH: usize = 32;

pub use lmi_ir::options::Limits;

/// Command-line values of the limit options (`--option max_unknowns=N`), which take
/// precedence over the spec's `option` statements.
pub type LimitOverrides = BTreeMap<String, f64>;

/// Elaborate a resolved spec. `constructs` lists the constructs whose calls are
/// recorded as [`ir::ConstraintOrigin::Construct`] (the prelude's constructs).
pub fn elaborate(
    spec: &Spec,
    origins: &[Origin],
    sources: &SourceSet,
    overrides: &Overrides,
    constructs: &[ir::Construct],
) -> Elaborated {
    elaborate_at(spec, origins, sources, overrides, constructs, None)
}

/// [`elaborate`], optionally with every variable fixed at the values `point` (indexed by
/// `VarId`): then all constraints come out constant, computed without the affine code
/// path. The elaboration property test compares the two.
pub fn elaborate_at<'a>(
    spec: &'a Spec,
    origins: &[Origin],
    sources: &'a SourceSet,
    overrides: &'a Overrides,
    constructs: &[ir::Construct],
    point: Option<&'a [f64]>,
) -> Elaborated {
    let mode = Mode {
        point,
        ..Mode::default()
    };
    elaborate_full(spec, origins, sources, overrides, constructs, mode)
}

/// The limits of one elaboration: the defaults, then the spec's valid `option`
/// statements for them (an invalid one is reported as an option error), then the
/// command line's.
pub fn limits_of(spec: &Spec, cli: &LimitOverrides) -> Limits {
    let mut l = Limits::default();
    for s in &spec.stmts {
        if let StmtKind::Option {
            name,
            value: OptionValueAst::Number(x),
            ..
        } = &s.kind
        {
            l.set(&name.name, builtins::OptionInput::Number(*x));
        }
    }
    for (name, x) in cli {
        l.set(name, builtins::OptionInput::Number(*x));
    }
    l
}

/// How one elaboration runs, beyond its inputs (see [`elaborate_full`]).
#[derive(Clone, Copy, Debug, Default)]
pub struct Mode<'a> {
    /// Every variable fixed at these values ([`elaborate_at`]).
    pub point: Option<&'a [f64]>,
    /// Reinterpretation mode (see [`elaborate_full`]).
    pub reinterp: Option<&'a Reinterp>,
    /// The command line's limit options ([`limits_of`]); `None`: none.
    pub limit_overrides: Option<&'a LimitOverrides>,
}

/// [`elaborate_at`] in reinterpretation mode when `mode.reinterp` is given: the
/// prebound names are defined, the variables introduced by `synth` declarations
/// evaluate to errors (a constraint that uses them directly has no meaning in original
/// coordinates), diagnostics are not produced, and construct arguments are recorded.
pub fn elaborate_full<'a>(
    spec: &'a Spec,
    origins: &[Origin],
    sources: &'a SourceSet,
    overrides: &'a Overrides,
    constructs: &[ir::Construct],
    mode: Mode<'a>,
) -> Elaborated {
    let Mode {
        point,
        reinterp,
        limit_overrides,
    } = mode;
    let no_overrides = LimitOverrides::new();
    let mut e = Elab {
        spec,
        sources,
        overrides,
        limits: limits_of(spec, limit_overrides.unwrap_or(&no_overrides)),
        diags: Vec::new(),
        env: HashMap::new(),
        frames: Vec::new(),
        calls: Vec::new(),
        expansions: 0,
        expansion_stopped: false,
        decls: Vec::new(),
        scalars: Vec::new(),
        spa: Spa::new(0),
        constraints: Vec::new(),
        objective: None,
        options: BTreeMap::new(),
        option_spans: BTreeMap::new(),
        params: BTreeMap::new(),
        partitions: HashMap::new(),
        synths: Vec::new(),
        synth_var_names: Vec::new(),
        failed_synths: Vec::new(),
        point,
        reinterp: reinterp.is_some(),
        construct_calls: Vec::new(),
        dropped: Vec::new(),
    };
    if let Some(r) = reinterp {
        for (name, m) in &r.prebound {
            e.env
                .insert(name.clone(), Binding::Value(Value::Const(m.clone())));
        }
    }
    for (name, o) in overrides {
        let is_param = spec
            .stmts
            .iter()
            .any(|s| matches!(&s.kind, StmtKind::Param { name: n, .. } if &n.name == name));
        if !is_param {
            let params: Vec<&str> = spec
                .stmts
                .iter()
                .filter_map(|s| match &s.kind {
                    StmtKind::Param { name, .. } => Some(name.name.as_str()),
                    _ => None,
                })
                .collect();
            let mut d = Diagnostic::error(
                codes::NOT_A_PARAM,
                format!("`{name}` is not a param of this spec"),
            )
            .at(o.span, "supplied here");
            if let Some(s) = crate::diagnostics::did_you_mean(name, params.iter().copied()) {
                d = d.with_help(format!("did you mean `{s}`?"));
            } else if params.is_empty() {
                d = d.with_note("this spec declares no params");
            } else {
                d = d.with_note(format!("its params are: {}", params.join(", ")));
            }
            e.diags.push(d);
        }
    }
    for (i, s) in spec.stmts.iter().enumerate() {
        if let Some(Origin::Synth(k)) = origins.get(i)
            && e.failed_synths.contains(k)
        {
            continue;
        }
        e.stmt(i, s, constructs);
        if e.reinterp
            && matches!(origins.get(i), Some(Origin::Synth(_)))
            && let StmtKind::Var { names, .. } = &s.kind
        {
            // The analysis frame's fresh Lyapunov variables (`<synth>__Pt`, `__Y`,
            // `__p`, see `synth::Frame::Analysis`) stay usable.
            let synth = match origins.get(i) {
                Some(Origin::Synth(k)) => k.as_str(),
                _ => "",
            };
            for n in names {
                let fresh = ["Pt", "Y", "p"]
                    .iter()
                    .any(|r| n.name == format!("{synth}__{r}"));
                if !fresh {
                    e.env.insert(n.name.clone(), Binding::Value(Value::Error));
                }
            }
        }
    }
    // Link each synth declaration to the variables it introduced.
    let mut synths = std::mem::take(&mut e.synths);
    for (sd, names) in synths.iter_mut().zip(&e.synth_var_names) {
        sd.vars = names
            .iter()
            .filter_map(|n| e.decls.iter().position(|d| &d.name == n))
            .collect();
    }
    let has_error = e.diags.iter().any(|d| d.is_error());
    let problem = ir::LmiProblem {
        file: sources
            .files
            .first()
            .map(|f| f.name.clone())
            .unwrap_or_default(),
        decls: e.decls,
        scalars: e.scalars,
        constraints: e.constraints,
        objective: e.objective,
        options: e.options,
        params: e.params,
        synths,
    };
    let mut diags = e.diags;
    let dropped = e.dropped;
    let mut empty = false;
    if !has_error && dropped.is_empty() {
        diags.extend(check::warnings(&problem, spec, sources));
        if problem.constraints.is_empty() && problem.objective.is_none() {
            diags.push(nothing_to_solve(spec, sources));
            empty = true;
        }
    }
    if e.reinterp {
        diags.clear();
    }
    let ok = !has_error && dropped.is_empty() && !empty;
    Elaborated {
        problem: (ok || e.reinterp).then_some(problem),
        diagnostics: diags,
        dropped,
        construct_calls: e.construct_calls,
    }
}

/// The error for a spec without any constraint or objective (an empty file, only
/// comments, only params): solving it would "verify" nothing, so it is an input error.
fn nothing_to_solve(spec: &Spec, sources: &SourceSet) -> Diagnostic {
    // The main file is the first of the source set; point at its first statement.
    let first = spec.stmts.iter().map(|s| s.span).find(|s| s.file == 0);
    let empty = sources
        .files
        .first()
        .is_none_or(|f| f.text.trim().is_empty());
    let (span, label) = match first {
        Some(s) => (s, "no `lmi` constraint or objective follows"),
        None if empty => (Span::new(0, 0, 0), "this file is empty"),
        None => (Span::new(0, 0, 0), "this file has only comments"),
    };
    Diagnostic::error(
        codes::NOTHING_TO_SOLVE,
        "expected at least one constraint or an objective, found none",
    )
    .at(span, label)
    .with_help("add a constraint such as `lmi pos: P >= eye(2);` or an objective such as `minimize tr(P);`")
}

impl<'a> Elab<'a> {
    /// Record that `what` was left out because a value it needs is `Value::Error`.
    fn dropped(&mut self, what: String, span: Span) {
        self.dropped.push(Dropped { what, span });
    }

    fn push(&mut self, mut d: Diagnostic) {
        if let Some((name, span)) = self.calls.first() {
            d = d.with_label(*span, format!("in this use of the template `{name}`"));
        }
        self.diags.push(d);
    }

    fn loc(&self, span: Span) -> Loc {
        self.sources.loc(span)
    }

    fn var_name(&self, id: usize) -> String {
        let s = &self.scalars[id];
        self.decls[s.decl].name.clone()
    }

    // ---- statements --------------------------------------------------------------

    fn stmt(&mut self, idx: usize, s: &'a Stmt, constructs: &[ir::Construct]) {
        match &s.kind {
            StmtKind::Param { name, ty, value } => self.param(name, ty.as_ref(), value.as_ref()),
            StmtKind::Var { names, ty } => {
                let shape = self.var_shape(ty);
                for n in names {
                    match shape {
                        Some((kind, r, c)) => {
                            let unknowns = match kind {
                                VarKind::Scalar => 1,
                                VarKind::Full => r.saturating_mul(c),
                                VarKind::Diag => r,
                                VarKind::Sym => r.saturating_mul(r + 1) / 2,
                            };
                            let v = if self.within_limits(r, c, unknowns, n.span) {
                                self.declare(n, kind, r, c)
                            } else {
                                Value::Error
                            };
                            self.env.insert(n.name.clone(), Binding::Value(v));
                        }
                        None => {
                            self.dropped(format!("variable `{}`", n.name), n.span);
                            self.env
                                .insert(n.name.clone(), Binding::Value(Value::Error));
                        }
                    }
                }
            }
            StmtKind::Let { name, value } => {
                let v = self.eval(value);
                self.env.insert(name.name.clone(), Binding::Value(v));
            }
            StmtKind::Def { name, .. } => {
                self.env.insert(name.name.clone(), Binding::Def(idx));
            }
            StmtKind::Lmi {
                name,
                opts,
                lhs,
                rel,
                rel_span,
                rhs,
            } => self.lmi(s, name, opts, lhs, *rel, *rel_span, rhs, constructs),
            StmtKind::Objective { maximize, expr } => {
                let v = self.eval(expr);
                let lin = match &v {
                    Value::Error => {
                        self.dropped("the objective".into(), s.span);
                        return;
                    }
                    Value::Eye(_) => None,
                    v => v.scalar_lin(),
                };
                let Some(lin) = lin else {
                    self.push(
                        Diagnostic::error(
                            codes::OBJECTIVE_SHAPE,
                            format!("the objective must be a scalar, found {}", v.describe()),
                        )
                        .at(expr.span, format!("this is {}", v.describe()))
                        .with_help("use `tr(X)` for the trace or index an entry with `X[i, j]`"),
                    );
                    return;
                };
                if lin.terms.is_empty() {
                    self.push(
                        Diagnostic::warning(
                            codes::CONSTANT_OBJECTIVE,
                            "the objective does not depend on any variable",
                        )
                        .at(expr.span, "constant"),
                    );
                }
                self.objective = Some(ir::Objective {
                    sense: if *maximize {
                        ir::Sense::Maximize
                    } else {
                        ir::Sense::Minimize
                    },
                    expr: lin,
                    loc: self.loc(s.span),
                });
            }
            StmtKind::Option { name, value, .. } => {
                if builtins::option(&name.name).is_none() {
                    return;
                }
                if let Some(prev) = self.option_spans.get(&name.name) {
                    let prev = *prev;
                    self.push(
                        Diagnostic::error(
                            codes::DUPLICATE_NAME,
                            format!("option `{}` is set twice", name.name),
                        )
                        .at(name.span, "set again here")
                        .with_label(prev, "first set here"),
                    );
                    return;
                }
                self.option_spans.insert(name.name.clone(), name.span);
                let value = match value {
                    OptionValueAst::Number(x) => ir::OptionValue::Number(*x),
                    OptionValueAst::Word(w) => ir::OptionValue::Word(w.clone()),
                };
                self.options.insert(
                    name.name.clone(),
                    ir::OptionSetting {
                        value,
                        loc: self.loc(s.span),
                    },
                );
            }
            StmtKind::Synth {
                name,
                kind,
                args,
                vars,
            } => self.synth(s, name, kind, args, vars),
        }
    }

    fn param(&mut self, name: &Ident, ty: Option<&ParamType>, value: Option<&Expr>) {
        let expected = match ty {
            None => None,
            Some(ParamType::Scalar) => Some((1, 1)),
            Some(ParamType::Vector(n)) => self.size(n).map(|n| (n, 1)),
            Some(ParamType::Matrix(n, m)) => match (self.size(n), self.size(m)) {
                (Some(a), Some(b)) => Some((a, b)),
                _ => None,
            },
        };
        let (v, vspan, supplied) = match self.overrides.get(&name.name) {
            Some(o) => {
                let v = match &o.value {
                    OverrideValue::Expr(e) => self.eval(e),
                    OverrideValue::Matrix(m) => Value::Const(m.clone()),
                };
                (v, o.span, true)
            }
            None => match value {
                Some(e) => (self.eval(e), e.span, false),
                None => {
                    self.push(
                        Diagnostic::error(
                            codes::PARAM_NOT_SUPPLIED,
                            format!("param `{}` has no value", name.name),
                        )
                        .at(name.span, "declared without a value")
                        .with_help(format!(
                            "supply it with `--set {}=...` or in a `--data` JSON file",
                            name.name
                        )),
                    );
                    self.env
                        .insert(name.name.clone(), Binding::Value(Value::Error));
                    return;
                }
            },
        };
        let m = match self.want_const(&v, vspan, "a `param` value") {
            Some(m) => m,
            None => {
                self.dropped(format!("param `{}`", name.name), name.span);
                self.env
                    .insert(name.name.clone(), Binding::Value(Value::Error));
                return;
            }
        };
        if let Some(bad) = m.data.iter().find(|x| !x.is_finite()) {
            self.push(
                Diagnostic::error(
                    codes::NUMERIC,
                    format!("param `{}` is not finite (contains {bad})", name.name),
                )
                .at(vspan, ""),
            );
            // Reported once here, not again at every use.
            self.env
                .insert(name.name.clone(), Binding::Value(Value::Error));
            return;
        }
        if let Some((r, c)) = expected
            && (m.rows, m.cols) != (r, c)
        {
            let what = if supplied {
                "the supplied value"
            } else {
                "its value"
            };
            self.push(
                Diagnostic::error(
                    codes::PARAM_SHAPE,
                    format!(
                        "param `{}` is declared {}, but {what} is {}",
                        name.name,
                        shape_str(r, c),
                        shape_str(m.rows, m.cols)
                    ),
                )
                .at(vspan, format!("this is {}", shape_str(m.rows, m.cols)))
                .with_label(name.span, format!("declared {}", shape_str(r, c))),
            );
            self.env
                .insert(name.name.clone(), Binding::Value(Value::Error));
            return;
        }
        self.params.insert(
            name.name.clone(),
            ir::DenseMatrix {
                rows: m.rows,
                cols: m.cols,
                data: m.data.clone(),
            },
        );
        self.env
            .insert(name.name.clone(), Binding::Value(Value::Const(m)));
    }

    fn var_shape(&mut self, ty: &VarType) -> Option<(VarKind, usize, usize)> {
        match ty {
            VarType::Scalar => Some((VarKind::Scalar, 1, 1)),
            VarType::Sym(n) => self.size(n).map(|n| (VarKind::Sym, n, n)),
            VarType::Diag(n) => self.size(n).map(|n| (VarKind::Diag, n, n)),
            VarType::Full(n, m) => {
                let r = self.size(n)?;
                let c = match m {
                    Some(m) => self.size(m)?,
                    None => r,
                };
                Some((VarKind::Full, r, c))
            }
        }
    }

    fn declare(&mut self, n: &Ident, kind: VarKind, rows: usize, cols: usize) -> Value {
        let count = match kind {
            VarKind::Scalar => 1,
            VarKind::Full => rows * cols,
            VarKind::Diag => rows,
            VarKind::Sym => rows * (rows + 1) / 2,
        };
        let first = self.scalars.len();
        let decl_idx = self.decls.len();
        let decl = ir::VarDecl {
            name: n.name.clone(),
            kind,
            rows,
            cols,
            loc: self.loc(n.span),
            first,
            count,
        };
        // Scalars in the order of `VarDecl::id_of`.
        match kind {
            VarKind::Scalar => self.scalars.push(ir::ScalarVar {
                decl: decl_idx,
                row: 0,
                col: 0,
            }),
            VarKind::Full => {
                for i in 0..rows {
                    for j in 0..cols {
                        self.scalars.push(ir::ScalarVar {
                            decl: decl_idx,
                            row: i,
                            col: j,
                        });
                    }
                }
            }
            VarKind::Diag => {
                for i in 0..rows {
                    self.scalars.push(ir::ScalarVar {
                        decl: decl_idx,
                        row: i,
                        col: i,
                    });
                }
            }
            VarKind::Sym => {
                for j in 0..rows {
                    for i in 0..=j {
                        self.scalars.push(ir::ScalarVar {
                            decl: decl_idx,
                            row: i,
                            col: j,
                        });
                    }
                }
            }
        }
        let mut data = Vec::with_capacity(rows * cols);
        for i in 0..rows {
            for j in 0..cols {
                data.push(match decl.id_of(i, j) {
                    Some(id) => LinExpr {
                        constant: 0.0,
                        terms: vec![(id, 1.0)],
                    },
                    None => LinExpr::default(),
                });
            }
        }
        // Numeric mode covers the variables of the point; a variable declared beyond it
        // (the analysis frame's fresh Lyapunov matrix) stays affine.
        if let Some(x) = self.point
            && data
                .iter()
                .all(|e| e.terms.iter().all(|&(id, _)| id < x.len()))
        {
            let m = Mat {
                rows,
                cols,
                data: data.iter().map(|e| e.eval(x)).collect(),
            };
            self.decls.push(decl);
            return Value::Const(m);
        }
        self.decls.push(decl);
        Value::Aff(AffMat { rows, cols, data })
    }

    #[allow(clippy::too_many_arguments)]
    fn lmi(
        &mut self,
        s: &Stmt,
        name: &Ident,
        opts: &[(Ident, Expr)],
        lhs: &Expr,
        rel: Rel,
        rel_span: Span,
        rhs: &Expr,
        constructs: &[ir::Construct],
    ) {
        let mut margin = None;
        for (on, ov) in opts {
            if on.name == "margin" {
                let v = self.eval(ov);
                if matches!(v, Value::Error) {
                    self.dropped(format!("the margin of constraint `{}`", name.name), ov.span);
                }
                if let Some(m) = self.want_const(&v, ov.span, "a margin") {
                    if !m.is_scalar() || m.data[0] < 0.0 || !m.data[0].is_finite() {
                        self.push(
                            Diagnostic::error(
                                codes::BAD_OPTION_VALUE,
                                "a margin must be a number >= 0",
                            )
                            .at(ov.span, format!("this is {}", Value::Const(m).describe())),
                        );
                    } else {
                        margin = Some(m.data[0]);
                    }
                }
            }
        }
        if let Some(prev) = self.constraints.iter().find(|c| c.name == name.name) {
            let prev_loc = prev.loc;
            self.push(
                Diagnostic::error(
                    codes::DUPLICATE_NAME,
                    format!("constraint `{}` is defined twice", name.name),
                )
                .at(name.span, "defined again here")
                .with_note(format!("first defined at line {}", prev_loc.line)),
            );
        }
        let l = self.eval(lhs);
        let r = self.eval(rhs);
        // Matched by reference for the guards, then moved into `add` (an LMI's matrix
        // holds every stored coefficient: cloning it doubled the front end's memory).
        let what = format!("constraint `{}`", name.name);
        let m = match (&l, &r) {
            (Value::Error, _) | (_, Value::Error) => {
                self.dropped(what, s.span);
                return;
            }
            (Value::Eye(_), Value::Eye(_)) => {
                self.push(
                    Diagnostic::error(
                        codes::BLOCK_UNINFERABLE,
                        "cannot infer the size of `I` in this constraint",
                    )
                    .at(lhs.span.to(rhs.span), "no side has a known size")
                    .with_help("write `eye(n)` instead of `I`"),
                );
                return;
            }
            _ if l.is_zero_scalar() && r.is_zero_scalar() => {
                self.push(
                    Diagnostic::warning(
                        codes::CONSTANT_CONSTRAINT,
                        format!("constraint `{}` compares constants", name.name),
                    )
                    .at(lhs.span.to(rhs.span), ""),
                );
                Value::Const(Mat::scalar(0.0))
            }
            _ => match self.add(l, r, -1.0, lhs.span, rhs.span, rel_span, true) {
                Value::Error => {
                    self.dropped(what, s.span);
                    return;
                }
                v => v,
            },
        };
        let Some(matrix) = m.into_aff() else {
            self.dropped(what, s.span);
            return;
        };
        let (relation, strict) = match rel {
            Rel::Gt => (ir::Relation::Psd, true),
            Rel::Ge => (ir::Relation::Psd, false),
            Rel::Lt => (ir::Relation::Nsd, true),
            Rel::Le => (ir::Relation::Nsd, false),
            Rel::Eq => (ir::Relation::Eq, false),
        };
        let is_lmi = relation != ir::Relation::Eq;
        if is_lmi && matrix.rows != matrix.cols {
            self.push(
                Diagnostic::error(
                    codes::NOT_SQUARE,
                    format!(
                        "LMI `{}` is not square: its matrix is {}",
                        name.name,
                        shape_str(matrix.rows, matrix.cols)
                    ),
                )
                .at(
                    lhs.span.to(rhs.span),
                    format!("this is {}", shape_str(matrix.rows, matrix.cols)),
                )
                .with_note(
                    "`>`, `>=`, `<` and `<=` need a square symmetric matrix; `==` takes any shape",
                ),
            );
            return;
        }
        if matrix.as_const().is_some() {
            self.push(
                Diagnostic::warning(
                    codes::CONSTANT_CONSTRAINT,
                    format!("constraint `{}` does not depend on any variable", name.name),
                )
                .at(lhs.span.to(rhs.span), "constant"),
            );
        }
        let partition = [lhs, rhs]
            .iter()
            .find_map(|e| self.partitions.get(&e.span).cloned())
            .filter(|p| {
                p.row_sizes.iter().sum::<usize>() == matrix.rows
                    && p.col_sizes.iter().sum::<usize>() == matrix.cols
            });
        let construct = match &lhs.kind {
            ExprKind::Call(f, _) => {
                ir::Construct::from_name(&f.name).filter(|c| constructs.contains(c))
            }
            _ => None,
        };
        if self.reinterp
            && let (ExprKind::Call(_, args), Some(kind)) = (&lhs.kind, construct)
        {
            let args = args
                .iter()
                .map(|a| match self.eval(a) {
                    Value::Const(m) => Some(m),
                    Value::Eye(e) if e.terms.is_empty() => Some(Mat::scalar(e.constant)),
                    _ => None,
                })
                .collect();
            self.construct_calls.push(ConstructCall {
                constraint: name.name.clone(),
                kind,
                args,
            });
        }
        let origin = construct.map_or(ir::ConstraintOrigin::User, ir::ConstraintOrigin::Construct);
        let mut c = ir::Constraint {
            name: name.name.clone(),
            loc: self.loc(s.span),
            relation,
            strict,
            margin,
            matrix: ir::AffineMatrix {
                rows: matrix.rows,
                cols: matrix.cols,
                entries: matrix.data,
            },
            partition,
            origin,
        };
        if is_lmi {
            let decls = &self.decls;
            let scalars = &self.scalars;
            let name_of = |id: usize| {
                let s = &scalars[id];
                let d = &decls[s.decl];
                match d.kind {
                    VarKind::Scalar => d.name.clone(),
                    _ => format!("{}[{},{}]", d.name, s.row + 1, s.col + 1),
                }
            };
            match check::symmetrize(&mut c, lhs.span.to(rhs.span), &name_of) {
                Err(d) => {
                    self.push(d);
                    return;
                }
                Ok(Some(w)) => self.push(w),
                Ok(None) => {}
            }
        }
        self.constraints.push(c);
    }

    /// Check the plant of a `synth` declaration (its statements follow, desugared) and
    /// record it for controller recovery.
    fn synth(&mut self, s: &Stmt, name: &Ident, kind: &Ident, args: &[Expr], vars: &[Ident]) {
        let Some(t) = crate::synth::template(&kind.name) else {
            return;
        };
        let mut mats = Vec::new();
        for a in args {
            let v = self.eval(a);
            match self.want_const(&v, a.span, "a plant matrix") {
                Some(m) => mats.push(m),
                None => {
                    self.dropped(format!("synth `{}`", name.name), s.span);
                    self.failed_synths.push(name.name.clone());
                    return;
                }
            }
        }
        let shape = |m: &Mat| shape_str(m.rows, m.cols);
        let fail = |this: &mut Self, msg: String, at: usize, label: String| {
            this.push(
                Diagnostic::error(codes::ARG_SHAPE, msg)
                    .at(args[at].span, label)
                    .with_note(format!(
                        "`{}` takes {}",
                        t.kind,
                        match t.kind {
                            "outfb" =>
                                "A (n x n), B (n x nu) and C (ny x n): x' = A x + B u, y = C x",
                            "statefb" => "A (n x n) and B (n x nu): x' = A x + B u",
                            _ => "A0 (1 x 1) and B0 (1 x nu): a one-state system x' = A0 x + B0 u",
                        }
                    )),
            );
            this.failed_synths.push(name.name.clone());
        };
        let a = &mats[0];
        if t.kind == "pgain" && a.shape() != (1, 1) {
            fail(
                self,
                format!("`pgain` needs a 1x1 `A0`, found {}", shape(a)),
                0,
                format!("this is {}", shape(a)),
            );
            return;
        }
        if a.rows != a.cols {
            fail(
                self,
                format!("the plant matrix `A` must be square, found {}", shape(a)),
                0,
                format!("this is {}", shape(a)),
            );
            return;
        }
        let b = &mats[1];
        if b.rows != a.rows {
            fail(
                self,
                format!(
                    "the plant matrix `B` must have {} rows (as `A`), found {}",
                    a.rows,
                    shape(b)
                ),
                1,
                format!("this is {}", shape(b)),
            );
            return;
        }
        if let Some(c) = mats.get(2)
            && c.cols != a.rows
        {
            fail(
                self,
                format!(
                    "the plant matrix `C` must have {} columns (as `A`), found {}",
                    a.rows,
                    shape(c)
                ),
                2,
                format!("this is {}", shape(c)),
            );
            return;
        }
        let kind_ir = match t.kind {
            "outfb" => ir::SynthKind::OutputFeedback,
            "statefb" => ir::SynthKind::StateFeedback,
            _ => ir::SynthKind::ScalarGain,
        };
        let plant = t
            .args
            .iter()
            .zip(&mats)
            .map(|(role, m)| {
                (
                    role.to_string(),
                    ir::DenseMatrix {
                        rows: m.rows,
                        cols: m.cols,
                        data: m.data.clone(),
                    },
                )
            })
            .collect();
        self.synths.push(ir::SynthDecl {
            name: name.name.clone(),
            kind: kind_ir,
            plant,
            vars: Vec::new(),
            loc: self.loc(s.span),
        });
        self.synth_var_names
            .push(vars.iter().map(|v| v.name.clone()).collect());
    }

    // ---- constant helpers ---------------------------------------------------------

    fn want_const(&mut self, v: &Value, span: Span, what: &str) -> Option<Mat> {
        match v {
            Value::Const(m) => Some(m.clone()),
            Value::Aff(a) => {
                let var = a
                    .first_var()
                    .map(|id| self.var_name(id))
                    .unwrap_or_default();
                self.push(
                    Diagnostic::error(
                        codes::NONCONSTANT_REQUIRED,
                        format!(
                            "{what} must be constant, but this depends on the variable `{var}`"
                        ),
                    )
                    .at(span, "not constant"),
                );
                None
            }
            Value::Eye(_) => {
                self.push(
                    Diagnostic::error(
                        codes::BLOCK_UNINFERABLE,
                        format!("cannot infer the size of `I` in {what}"),
                    )
                    .at(span, "")
                    .with_help("write `eye(n)` instead of `I`"),
                );
                None
            }
            Value::Error => None,
        }
    }

    fn want_scalar(&mut self, v: &Value, span: Span, what: &str) -> Option<f64> {
        let m = self.want_const(v, span, what)?;
        if !m.is_scalar() {
            self.push(
                Diagnostic::error(
                    codes::ARG_SHAPE,
                    format!(
                        "{what} must be a scalar, found {}",
                        shape_str(m.rows, m.cols)
                    ),
                )
                .at(span, format!("this is {}", shape_str(m.rows, m.cols))),
            );
            return None;
        }
        Some(m.data[0])
    }

    /// Whether a `rows` x `cols` matrix is within `max_entries` (and, for a variable
    /// of `unknowns` scalars, the spec's unknowns within `max_unknowns`); an E0406
    /// error at `span` otherwise. Checked before anything of that size is allocated.
    fn within_limits(&mut self, rows: usize, cols: usize, unknowns: usize, span: Span) -> bool {
        let entries = rows.saturating_mul(cols);
        let total = self.scalars.len().saturating_add(unknowns);
        let (what, option, limit, found) = if entries > self.limits.max_entries {
            (
                "entries in one matrix",
                "max_entries",
                self.limits.max_entries,
                entries,
            )
        } else if total > self.limits.max_unknowns {
            (
                "scalar unknowns in the spec",
                "max_unknowns",
                self.limits.max_unknowns,
                total,
            )
        } else {
            return true;
        };
        self.size_limit(
            span,
            format!("this is {}", shape_str(rows, cols)),
            what,
            option,
            limit,
            found,
        );
        false
    }

    /// Whether a product of a constant and an affine matrix, of `work` coefficient
    /// operations ([`AffMat::product_work`]), is within `max_terms`; an E0406 error at
    /// `span` otherwise. Checked before the product is formed.
    pub(super) fn product_within_limits(&mut self, work: usize, span: Span) -> bool {
        if work <= self.limits.max_terms {
            return true;
        }
        let limit = self.limits.max_terms;
        self.size_limit(
            span,
            "this product".to_string(),
            "coefficient operations in one product",
            "max_terms",
            limit,
            work,
        );
        false
    }

    fn size_limit(
        &mut self,
        span: Span,
        label: String,
        what: &str,
        option: &str,
        limit: usize,
        found: usize,
    ) {
        self.push(
            Diagnostic::error(
                codes::SIZE_LIMIT,
                format!("too large: {found} {what}, the limit is {limit}"),
            )
            .at(span, label)
            .with_note("lmi checks sizes before it allocates; a problem this large is beyond the solver on one machine")
            .with_help(format!("to raise the limit anyway: `option {option} = {};` in the spec, or `--option {option}=...`", found)),
        );
    }

    /// A size: a positive integer constant.
    fn size(&mut self, e: &Expr) -> Option<usize> {
        let v = self.eval(e);
        let x = self.want_scalar(&v, e.span, "a size")?;
        if x.fract() != 0.0 || !(1.0..=1e7).contains(&x) {
            self.push(
                Diagnostic::error(
                    codes::BAD_SIZE,
                    format!(
                        "a size must be a positive integer, found {}",
                        crate::numfmt::fmt_value(x)
                    ),
                )
                .at(e.span, ""),
            );
            return None;
        }
        Some(x as usize)
    }
}
