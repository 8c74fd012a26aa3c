//! The elaborated problem: scalar decision variables and affine matrix constraints.
//!
//! Stage: output of `lmi_dsl::elaborate`, input of `lmi-solver`'s `compile`.
//! Every constraint is `M(x) REL 0` with `M(x) = M0 + Σ xᵢ Mᵢ` stored entry by entry
//! as [`LinExpr`]s (a dense grid of sparse linear forms).
//!
//! Invariants (checked by [`LmiProblem::validate`]):
//! - `LinExpr::terms` is sorted by variable id, ids are unique, no coefficient is `0.0`;
//! - `AffineMatrix::entries.len() == rows * cols` (row-major);
//! - an LMI (`Relation::Psd`/`Relation::Nsd`) is square and symmetric entry by entry
//!   (the elaborator rejects asymmetric ones, so the solver may read one triangle);
//! - every `VarId` indexes `LmiProblem::scalars`.

use std::collections::BTreeMap;

/// Index of a scalar decision variable in [`LmiProblem::scalars`].
pub type VarId = usize;

/// A 1-based source position, carried into the IR so that reports can cite it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Loc {
    pub line: u32,
    pub col: u32,
}

impl std::fmt::Display for Loc {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}:{}", self.line, self.col)
    }
}

/// The structure of a declared matrix variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum VarKind {
    Scalar,
    /// Symmetric `n x n`: one unknown per entry of the upper triangle.
    Sym,
    /// General `rows x cols`: one unknown per entry.
    Full,
    /// Diagonal `n x n`: one unknown per diagonal entry.
    Diag,
}

/// A `var` declaration (or one introduced by a `synth` declaration).
#[derive(Clone, Debug, PartialEq)]
pub struct VarDecl {
    pub name: String,
    pub kind: VarKind,
    pub rows: usize,
    pub cols: usize,
    pub loc: Loc,
    /// The scalar unknowns of this declaration are `first .. first + count`.
    pub first: VarId,
    pub count: usize,
}

impl VarDecl {
    /// The variable id of entry `(i, j)` (0-based), or `None` when the entry is
    /// structurally zero (off-diagonal of a `diag`). For `sym`, `(i, j)` and `(j, i)`
    /// give the same id.
    pub fn id_of(&self, i: usize, j: usize) -> Option<VarId> {
        match self.kind {
            VarKind::Scalar => Some(self.first),
            VarKind::Full => Some(self.first + i * self.cols + j),
            VarKind::Diag => (i == j).then_some(self.first + i),
            VarKind::Sym => {
                let (r, c) = if i <= j { (i, j) } else { (j, i) };
                // Upper triangle, column by column: (r, c) with r <= c at c(c+1)/2 + r.
                Some(self.first + c * (c + 1) / 2 + r)
            }
        }
    }
}

/// One scalar unknown: entry `(row, col)` (0-based) of declaration `decl`.
/// For `sym` declarations `row <= col`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ScalarVar {
    pub decl: usize,
    pub row: usize,
    pub col: usize,
}

/// `constant + Σ coef · x[id]`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LinExpr {
    pub constant: f64,
    pub terms: Vec<(VarId, f64)>,
}

impl LinExpr {
    pub fn constant(c: f64) -> Self {
        LinExpr {
            constant: c,
            terms: Vec::new(),
        }
    }

    /// True when the entry is structurally zero: no constant and no term.
    pub fn is_zero(&self) -> bool {
        self.constant == 0.0 && self.terms.is_empty()
    }

    /// Value at the point `x` (indexed by `VarId`).
    pub fn eval(&self, x: &[f64]) -> f64 {
        self.terms
            .iter()
            .fold(self.constant, |acc, &(id, c)| acc + c * x[id])
    }
}

/// A `rows x cols` matrix of affine forms, row-major.
#[derive(Clone, Debug, PartialEq)]
pub struct AffineMatrix {
    pub rows: usize,
    pub cols: usize,
    pub entries: Vec<LinExpr>,
}

impl AffineMatrix {
    pub fn get(&self, i: usize, j: usize) -> &LinExpr {
        &self.entries[i * self.cols + j]
    }

    /// Number of stored coefficients (constants and terms that are nonzero).
    pub fn nnz(&self) -> usize {
        self.entries
            .iter()
            .map(|e| e.terms.len() + usize::from(e.constant != 0.0))
            .sum()
    }

    /// The numeric matrix at the point `x`, row-major.
    pub fn eval(&self, x: &[f64]) -> Vec<f64> {
        self.entries.iter().map(|e| e.eval(x)).collect()
    }
}

/// `M(x) ⪰ 0`, `M(x) ⪯ 0` or `M(x) = 0`, where `M = lhs − rhs` of the source.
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
pub enum Relation {
    /// `>=` (or `>` when strict): positive semidefinite.
    Psd,
    /// `<=` (or `<` when strict): negative semidefinite.
    Nsd,
    /// `==`: every entry zero (any shape).
    Eq,
}

/// Where a block of a block-matrix constraint came from.
#[derive(Clone, Debug, PartialEq)]
pub struct BlockLabel {
    /// Block row and column (0-based).
    pub bi: usize,
    pub bj: usize,
    /// The block's source text, e.g. `A*Q + B*Ch`, `*` or `0`.
    pub text: String,
    pub loc: Loc,
}

/// The block structure of a constraint written as `[ ... ]`.
#[derive(Clone, Debug, PartialEq)]
pub struct BlockPartition {
    /// Heights of the block rows and widths of the block columns.
    pub row_sizes: Vec<usize>,
    pub col_sizes: Vec<usize>,
    /// One label per written block, row-major (mirrored `*` blocks included).
    pub labels: Vec<BlockLabel>,
}

impl BlockPartition {
    /// Which block `(bi, bj)` and which entry inside it holds matrix entry `(i, j)`.
    pub fn locate(&self, i: usize, j: usize) -> ((usize, usize), (usize, usize)) {
        fn find(sizes: &[usize], mut k: usize) -> (usize, usize) {
            for (b, &s) in sizes.iter().enumerate() {
                if k < s {
                    return (b, k);
                }
                k -= s;
            }
            (sizes.len().saturating_sub(1), k)
        }
        let (bi, ii) = find(&self.row_sizes, i);
        let (bj, jj) = find(&self.col_sizes, j);
        ((bi, bj), (ii, jj))
    }

    pub fn label(&self, bi: usize, bj: usize) -> Option<&BlockLabel> {
        self.labels.iter().find(|l| l.bi == bi && l.bj == bj)
    }
}

/// What kind of construct produced a constraint (issue: synthesis constructs).
#[derive(Clone, Debug, PartialEq)]
pub enum ConstraintOrigin {
    /// Written by the user as an `lmi` statement.
    User,
    /// An `lmi` statement whose matrix is a call of a prelude construct, e.g.
    /// `disk(...)` or `hinf(...)`; checked in original coordinates by `lmi-control`.
    Construct(Construct),
}

/// The prelude's constructs whose use is recorded in the IR (one definition: the
/// elaborator records them by this enum, the controller checks match on it
/// exhaustively, and a test checks that the prelude defines exactly these names).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Construct {
    /// `disk(X, PA, c, r)`: poles in the disk |s - c| < r.
    Disk,
    /// `halfplane(X, PA, alpha)`: poles in Re(s) < -alpha.
    HalfPlane,
    /// `sector(X, PA, theta)`: poles in the sector of half-angle theta.
    Sector,
    /// `strip(X, PA, a, b)`: poles in a < Re(s) < b.
    Strip,
    /// `hinf(PA, PB, C, D, g)`: bounded real lemma, ||G||∞ < g.
    Hinf,
    /// `hinf2(PA, PB, C, D, g2)`: bounded real lemma in g², ||G||∞ < sqrt(g2).
    Hinf2,
    /// `kyp(PA, PB, C, D)`: positive realness (KYP lemma).
    Kyp,
    /// `h2_lyap(PA, C)`: the Lyapunov half of the H2 bound.
    H2Lyap,
    /// `h2_gram(X, PB, Z)`: the Gramian half of the H2 bound, tr(Z) bounds ||G||₂².
    H2Gram,
}

impl Construct {
    pub const ALL: [Construct; 9] = [
        Construct::Disk,
        Construct::HalfPlane,
        Construct::Sector,
        Construct::Strip,
        Construct::Hinf,
        Construct::Hinf2,
        Construct::Kyp,
        Construct::H2Lyap,
        Construct::H2Gram,
    ];

    /// The prelude template's name.
    pub fn name(self) -> &'static str {
        match self {
            Construct::Disk => "disk",
            Construct::HalfPlane => "halfplane",
            Construct::Sector => "sector",
            Construct::Strip => "strip",
            Construct::Hinf => "hinf",
            Construct::Hinf2 => "hinf2",
            Construct::Kyp => "kyp",
            Construct::H2Lyap => "h2_lyap",
            Construct::H2Gram => "h2_gram",
        }
    }

    pub fn from_name(name: &str) -> Option<Construct> {
        Construct::ALL.into_iter().find(|c| c.name() == name)
    }
}

/// One named constraint `M(x) REL 0`.
#[derive(Clone, Debug, PartialEq)]
pub struct Constraint {
    pub name: String,
    pub loc: Loc,
    pub relation: Relation,
    /// Written with `>`/`<` (strict): the solver imposes an explicit margin.
    pub strict: bool,
    /// Per-constraint margin override (`lmi name (margin = 1e-4): ...`).
    pub margin: Option<f64>,
    pub matrix: AffineMatrix,
    pub partition: Option<BlockPartition>,
    pub origin: ConstraintOrigin,
}

impl Constraint {
    pub fn is_lmi(&self) -> bool {
        self.relation != Relation::Eq
    }
}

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
pub enum Sense {
    Minimize,
    Maximize,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Objective {
    pub sense: Sense,
    pub expr: LinExpr,
    pub loc: Loc,
}

/// The value of an `option NAME = VALUE;` statement.
#[derive(Clone, Debug, PartialEq)]
pub enum OptionValue {
    Number(f64),
    Word(String),
}

#[derive(Clone, Debug, PartialEq)]
pub struct OptionSetting {
    pub value: OptionValue,
    pub loc: Loc,
}

/// A dense numeric matrix, row-major (parameter values, plant matrices, variables in
/// reports): the toolkit's one matrix type.
pub type DenseMatrix = crate::Matrix;

/// The kind of a `synth` change of variables.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SynthKind {
    /// `outfb(A, B, C)`: full-order output feedback, Eq. (35)-(37); variables
    /// (P, Q, Ah, Bh, Ch, Dh).
    OutputFeedback,
    /// `statefb(A, B)`: state feedback in X-form, K = W Y⁻¹; variables (Y, W).
    StateFeedback,
    /// `pgain(A0, B0)`: a gain on a one-state system with a scalar Lyapunov variable p,
    /// K = w / p; variables (p, w).
    ScalarGain,
}

/// A `synth` declaration: what the controller recovery needs after the solve.
#[derive(Clone, Debug, PartialEq)]
pub struct SynthDecl {
    pub name: String,
    pub kind: SynthKind,
    /// The plant matrices by role: `A`, `B`, `C` (outfb), `A`, `B` (statefb),
    /// `A0`, `B0` (pgain).
    pub plant: BTreeMap<String, DenseMatrix>,
    /// Indices into `LmiProblem::decls` of the introduced variables, in declaration order.
    pub vars: Vec<usize>,
    pub loc: Loc,
}

/// The whole elaborated problem.
#[derive(Clone, Debug, PartialEq)]
pub struct LmiProblem {
    /// The file name used in diagnostics and reports.
    pub file: String,
    pub decls: Vec<VarDecl>,
    pub scalars: Vec<ScalarVar>,
    /// In source order.
    pub constraints: Vec<Constraint>,
    /// `None`: a feasibility problem.
    pub objective: Option<Objective>,
    pub options: BTreeMap<String, OptionSetting>,
    /// The values of all params after `--set`/`--data`, by name.
    pub params: BTreeMap<String, DenseMatrix>,
    /// Changes of variables declared with `synth`, for controller recovery.
    pub synths: Vec<SynthDecl>,
}

impl LmiProblem {
    /// A readable name for a scalar unknown, 1-based: `P[1,2]`, `t`.
    pub fn scalar_name(&self, id: VarId) -> String {
        let s = &self.scalars[id];
        let d = &self.decls[s.decl];
        match d.kind {
            _ if d.rows == 1 && d.cols == 1 => d.name.clone(),
            _ if d.cols == 1 && d.kind == VarKind::Full => format!("{}[{}]", d.name, s.row + 1),
            _ => format!("{}[{},{}]", d.name, s.row + 1, s.col + 1),
        }
    }

    pub fn num_vars(&self) -> usize {
        self.scalars.len()
    }

    /// Checks the invariants listed in the module documentation.
    pub fn validate(&self) -> Result<(), String> {
        let n = self.scalars.len();
        let check_lin = |e: &LinExpr, what: &str| -> Result<(), String> {
            for w in e.terms.windows(2) {
                if w[0].0 >= w[1].0 {
                    return Err(format!("{what}: terms not sorted/unique"));
                }
            }
            for &(id, c) in &e.terms {
                if id >= n {
                    return Err(format!("{what}: variable id {id} out of range"));
                }
                if c == 0.0 || !c.is_finite() {
                    return Err(format!("{what}: coefficient {c} stored"));
                }
            }
            Ok(())
        };
        for c in &self.constraints {
            let m = &c.matrix;
            if m.entries.len() != m.rows * m.cols {
                return Err(format!("`{}`: entry count", c.name));
            }
            for e in &m.entries {
                check_lin(e, &c.name)?;
            }
            if c.is_lmi() {
                if m.rows != m.cols {
                    return Err(format!("`{}`: LMI not square", c.name));
                }
                for i in 0..m.rows {
                    for j in 0..i {
                        if m.get(i, j) != m.get(j, i) {
                            return Err(format!("`{}`: asymmetric at ({i},{j})", c.name));
                        }
                    }
                }
            }
        }
        if let Some(o) = &self.objective {
            check_lin(&o.expr, "objective")?;
        }
        Ok(())
    }
}
