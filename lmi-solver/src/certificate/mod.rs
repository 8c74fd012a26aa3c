//! Certificates of infeasible and unbounded outcomes: an exact proof of infeasibility
//! (or a rigorous weaker bound), for every attempt of the strategy and the report.
//!
//! Stage: original `&LmiProblem` + [`Compiled`] + the solver's [`RawSolution`] →
//! [`certify_compiled`] / [`certify`] → [`CertificateCheck`] (what the strategy, the
//! report and the exit code trust).
//!
//! # What is proved
//! Primal infeasibility is claimed ([`Claim::Infeasible`], exit code 3) only from a
//! multiplier vector `w` that is checked **exactly** (rational arithmetic on the exact
//! binary values of the data) to satisfy
//! - `w ∈ K*`: free on `Zero` rows, `≥ 0` on `Nonneg` rows, `W ⪰ 0` for every `Psd`
//!   block, where `W` is the block's symmetric matrix (see "the √2" below);
//! - `Σᵣ wᵣ ãᵣ = 0` (every variable's column of the constraint data);
//! - `Σᵣ wᵣ b̃ᵣ < 0` without the margin terms, or `Σᵣ wᵣ b̃ᵣ = 0` with a nonzero
//!   block on a strict cone (the alternative for strict LMIs).
//!
//! Then every `x` fails: for a feasible `x` every row's slack `s̃ᵣ(x) = b̃ᵣ − ãᵣᵀx` is
//! an entry of a constraint matrix that holds, so `0 ≤ Σ wᵣs̃ᵣ(x) = Σ wᵣb̃ᵣ`, and the
//! inequality is strict when a strict cone's `W ⪰ 0` is nonzero (`⟨W, S⟩ > 0` for
//! `S ≻ 0`). The second form is what a homogeneous conflict needs (all constants
//! zero, as in `A'P + PA < 0, P > 0` with an unstable `A`, or the paper's GMS design):
//! its `Σ wᵣb̃ᵣ` is zero for every `w`.
//! With the margin terms `μ·dᵢ` of strict LMIs only (`Σ wᵣ(b̃ᵣ − μdᵣ) < 0`), no `x`
//! satisfies `sign·M(x) ⪰ μD`, but a smaller margin may be feasible:
//! [`Claim::InfeasibleWithMargin`] (not exit code 3: the strict problem the user wrote
//! is not decided). When no exact certificate is found, the projected solver
//! certificate still gives a rigorous bound: no feasible point has `‖x‖∞ < R`,
//! `R = −Σwᵣb̃ᵣ / ‖Σwᵣãᵣ‖₁` ([`Claim::NoPointWithin`], exit code 4). A
//! lightly damped oscillator's Lyapunov LMI is the example: its solutions have norm
//! `5e8`, the solver reports infeasible, and the bound `R` is exactly what remains.
//!
//! # The data
//! The check runs on the exact IR coefficients, not on the compiled `f64` rows: an
//! off-diagonal row of a `Psd` cone carries `fl(√2·c)`, which is not `√2·c`. Every
//! compiled row is matched, through the provenance, with its entry of the original
//! constraint (`b̃ = sign·c₀`, `ã = −sign·cₖ`, plus `μ·dᵢ` on strict diagonals); the
//! match is checked bit for bit against the compiled row (`compile`'s own formula), and
//! a term absent from the compiled row is accepted only for a variable pinned to zero
//! by a compiled equality row `c·xₖ = 0` (what the reduction rewrite drops). The
//! compiled cones are the rewritten constraints, which the original problem implies
//! (principal submatrices of LMIs, whose index maps are checked; the equalities of the
//! reduction rewrite hold by its lemma, see [`crate::reduce`]). When anything does not
//! match, no claim is made beyond the screening.
//!
//! # The √2
//! In svec coordinates `zᵣ = √2·Zᵢⱼ` off the diagonal and the compiled data carry `√2`
//! as well; in unscaled coordinates `⟨Z, S⟩ = Σᵢ ZᵢᵢSᵢᵢ + 2Σᵢ<ⱼ ZᵢⱼSᵢⱼ`. The
//! certificate is therefore kept as `w` with `wᵢᵢ = Zᵢᵢ` and `wᵢⱼ = 2Zᵢⱼ` (so
//! `⟨Z, S⟩ = Σ wᵣs̃ᵣ` on the unscaled entries) and the PSD test is on `W` with
//! `Wᵢᵢ = wᵢᵢ`, `Wᵢⱼ = wᵢⱼ/2`: no irrational number appears anywhere.
//!
//! # How the exact certificate is found
//! 1. `w = scale·z` from the solver, normalised to `Σwᵣb̃ᵣ = −1`, projected onto `K*`
//!    slightly inward: the eigenvalues of each block are raised to at least `τ·λ_max`
//!    (`τ` from [`FLOORS`], tried in turn).
//! 2. A floating-point correction cancels `Σwᵣãᵣ`: a weighted least-squares step
//!    (minimum `Σ(δᵣ/roomᵣ)²`) on the rows where `w` is comfortably inside its cone
//!    (`Zero` rows; `Nonneg` rows with `wᵣ > 0`; every row of a block that is positive
//!    definite, `room` = its smallest eigenvalue), alternated with the projection until
//!    a correction stays inside the cone.
//!
//!    A certificate that must be singular (a block on a proper face of the cone:
//!    the rank-one dual of a Lyapunov LMI with one unstable mode, or a conflict on a
//!    principal submatrix) cannot be repaired this way: the inward floor makes it
//!    definite, and no correction then stays in the cone. When every floor fails,
//!    steps 2–4 run again on the face of the cone that the solver's `W` spans
//!    ([`face`]): `W = V S Vᵀ` with `V` fixed and exact, `S` the unknown, the reduced
//!    rows formed exactly; the result is expanded to the original rows and checked
//!    there again.
//! 3. The residual `r = Σwᵣãᵣ` of the rounded `w` is formed exactly and cancelled
//!    exactly on a set of basic rows (chosen by complete pivoting in floating point):
//!    the square system is solved by fraction-free (Bareiss) elimination, giving
//!    `w + X/D` with integers `X` and one common denominator `D > 0`.
//! 4. Every condition above is checked exactly on `N = D·w + X` (dyadic numbers with
//!    big integer mantissas). A block is shown PSD by rounding `N`'s entries to `f64`
//!    and moving each rounding error `εᵢⱼ` onto the diagonal (`[|ε|, ε; ε, |ε|] ⪰ 0`,
//!    so `W ⪰ W̃ − diag(Σⱼ|εᵢⱼ|)` entrywise rounded down) and proving the `f64` matrix
//!    PSD with [`crate::proof::prove_dense`] (exact up to `EXACT_MAX_N`, the rigorous
//!    float bound above).
//!
//! Steps 2–4 need dense work in the number of variables: they run when the problem has
//! at most [`EXACT_MAX_VARS`] variables and [`EXACT_MAX_ROWS`] rows (see there for the
//! measured cost); above, only the bound `R` is computed.
//!
//! # The bound `R`
//! Computed in `f64` with a-priori rounding bounds (Higham §3.1: a sum of `k` products
//! errs by at most `γ_{k+1}` times the sum of their magnitudes), inflated by
//! [`crate::proof::SAFETY`], on a `w` whose blocks are proved PSD as in step 4. `R`
//! uses the margin terms; `needs_margin` says that without them `Σwᵣb̃ᵣ < 0` is not
//! shown.
//!
//! # Unboundedness
//! A ray `x` with `−Ax ∈ K` and `qᵀx < 0` proves unboundedness only together with a
//! feasible point, which an unbounded outcome does not carry: the ray is checked
//! within [`RAY_TOL`] ([`Claim::Ray`]) and never called valid.

use std::ops::Range;
use std::time::Instant;

use lmi_ir::ir::{LinExpr, LmiProblem};
use num_bigint::{BigInt, Sign};
use num_traits::{Signed, ToPrimitive, Zero};

use crate::compile::Compiled;
use crate::conic::{Cone, ConicProblem};
use crate::proof::{self, ProofMethod};
use crate::solve::{Certificate, RawSolution};
use crate::svec;

mod face;

/// Relative cone violation allowed in an unboundedness ray.
pub const RAY_TOL: f64 = 1e-6;

/// Largest number of variables for the exact repair (steps 2–4 of the module docs).
/// Measured with `LMI_CERT_SIZES=2,5,8,10,12,15 cargo test -p lmi-solver --lib
/// certificate::tests::exact_cost -- --nocapture` (2-core machine, test profile
/// optimised): infeasible decay-rate LMIs with `n(n+1)/2` variables take 0.16 ms for 3
/// variables, 5 ms for 15, 33 ms for 36, 84 ms for 55, 130 ms for 78 and 0.68 s for 120
/// (the Bareiss elimination, `ρ³` products of numbers growing to `ρ·100` bits,
/// dominates; data with a wider exponent range cost more). Above, only the bound `R`
/// is computed.
pub const EXACT_MAX_VARS: usize = 120;

/// Largest number of compiled rows for the exact repair (the dense least-squares
/// matrix is `variables x rows`).
pub const EXACT_MAX_ROWS: usize = 20_000;

/// The inward floors `τ` of step 1, tried in turn.
pub const FLOORS: [f64; 3] = [1e-12, 1e-9, 1e-6];

/// Rounds of correction and projection in step 2.
const ROUNDS: usize = 40;

/// Unit roundoff of `f64`.
const U: f64 = f64::EPSILON / 2.0;

/// What a certificate shows, weakest first.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum Claim {
    /// Nothing (not a dual-cone element, `bᵀz ≥ 0`, or not checked).
    #[serde(rename = "none")]
    Nothing,
    /// An unboundedness ray, checked within [`RAY_TOL`] (not a proof: no feasible point).
    #[serde(rename = "unbounded_ray")]
    Ray,
    /// Rigorous, but not infeasibility: no feasible point with `‖x‖∞ < radius`.
    NoPointWithin,
    /// Exact, with the margin terms only: no `x` satisfies the strict LMIs with their
    /// margins `μ·D`; the strict problem may be feasible with a smaller margin.
    InfeasibleWithMargin,
    /// Exact: no `x` satisfies the constraints (strict ones even without margin).
    Infeasible,
}

impl Claim {
    /// Stable name for reports: `none`, `unbounded_ray`, `no_point_within`,
    /// `infeasible_with_margin`, `infeasible`.
    pub fn as_str(self) -> &'static str {
        match self {
            Claim::Nothing => "none",
            Claim::Ray => "unbounded_ray",
            Claim::NoPointWithin => "no_point_within",
            Claim::InfeasibleWithMargin => "infeasible_with_margin",
            Claim::Infeasible => "infeasible",
        }
    }
}

/// How the exact repair went (steps 2–4 of the module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct ExactRepair {
    /// The exact conditions were all shown.
    pub proved: bool,
    /// Inward floors tried.
    pub tries: usize,
    /// Size of the exactly solved square system (basic rows).
    pub basic_rows: usize,
    /// Why it did not prove infeasibility, or what it proved.
    pub note: String,
    /// When proved: the constraints (source order) whose exact multipliers are
    /// nonzero. The certificate involves only these, so they alone are infeasible.
    pub support: Vec<String>,
    /// Wall-clock seconds of the whole [`certify`] call.
    pub seconds: f64,
}

/// The check of an infeasibility or unboundedness certificate.
///
/// From [`certify`] (the reported check): `valid` exactly when `claim` is
/// [`Claim::Infeasible`]; `radius` the rigorous bound `R` (`+∞` for an exact
/// certificate, `0` when nothing is shown); `value` and `residual` are `Σwᵣb̃ᵣ` and
/// `‖Σwᵣãᵣ‖₁` of the projected solver certificate in `f64` (the dual: the relative
/// cone violation of the ray); `needs_margin` is set when the claim holds only with the
/// margin terms.
#[derive(Clone, Debug, PartialEq)]
pub struct CertificateCheck {
    pub primal: bool,
    pub valid: bool,
    pub claim: Claim,
    pub radius: f64,
    pub value: f64,
    pub residual: f64,
    pub needs_margin: bool,
    /// The exact repair, when it was attempted ([`certify`] only).
    pub exact: Option<ExactRepair>,
}

/// Projects the svec `v` of an `n x n` matrix onto the PSD cone (eigenvalues
/// clipped at 0), in place. Returns false when the eigensolver fails.
pub(crate) fn project_psd(n: usize, v: &mut [f64]) -> bool {
    let m = crate::svec::smat(n, v);
    let a = faer::Mat::<f64>::from_fn(n, n, |i, j| m[i * n + j]);
    let Ok(eig) = a.self_adjoint_eigen(faer::Side::Lower) else {
        return false;
    };
    let u = eig.U();
    let s = eig.S().column_vector();
    let mut p = vec![0.0; n * n];
    for k in 0..n {
        let lam = s[k].max(0.0);
        if lam == 0.0 {
            continue;
        }
        for i in 0..n {
            for j in 0..n {
                p[i * n + j] += lam * u[(i, k)] * u[(j, k)];
            }
        }
    }
    v.copy_from_slice(&crate::svec::svec(n, &p));
    true
}

/// The ray `x` scaled to `qᵀx = −1`: is `−Ax` in `K` within [`RAY_TOL`] relative to the
/// size of its terms? Returns (within tolerance, relative violation).
fn check_ray(conic: &ConicProblem, x: &[f64], q_dot_x: f64) -> (bool, f64) {
    let x: Vec<f64> = x.iter().map(|v| v / -q_dot_x).collect();
    if !(q_dot_x < 0.0 && x.iter().all(|v| v.is_finite())) {
        return (false, f64::NAN);
    }
    // s = −A x and the size of its terms, row by row.
    let s: Vec<f64> = (0..conic.n_rows())
        .map(|r| -conic.row(r).map(|(c, v)| v * x[c]).sum::<f64>())
        .collect();
    let size = (0..conic.n_rows())
        .map(|r| conic.row(r).map(|(c, v)| (v * x[c]).abs()).sum::<f64>())
        .fold(f64::MIN_POSITIVE, f64::max);
    let mut violation: f64 = 0.0;
    for (cone, rows) in conic.cones.iter().zip(conic.cone_ranges()) {
        let part = &s[rows];
        let v = match *cone {
            Cone::Zero(_) => part.iter().fold(0.0f64, |a, v| a.max(v.abs())),
            Cone::Nonneg(_) => part.iter().fold(0.0f64, |a, v| a.max(-v)),
            Cone::Psd(n) => {
                let m = crate::svec::smat(n, part);
                let a = faer::Mat::<f64>::from_fn(n, n, |i, j| m[i * n + j]);
                match a.self_adjoint_eigenvalues(faer::Side::Lower) {
                    Ok(ev) => (-ev.iter().copied().fold(f64::INFINITY, f64::min)).max(0.0),
                    Err(_) => return (false, f64::NAN),
                }
            }
        };
        violation = violation.max(v / size);
    }
    (violation <= RAY_TOL, violation)
}

/// The reported check of the certificate of an infeasible or unbounded outcome (see
/// the module docs); `None` when the status carries no certificate.
pub fn certify(
    problem: &LmiProblem,
    compiled: &Compiled,
    raw: &RawSolution,
) -> Option<CertificateCheck> {
    match raw.certificate? {
        Certificate::DualInfeasible { q_dot_x } => {
            let (ray, violation) = check_ray(&compiled.conic, &raw.x, q_dot_x);
            Some(CertificateCheck {
                primal: false,
                valid: false,
                claim: if ray { Claim::Ray } else { Claim::Nothing },
                radius: f64::NAN,
                value: -1.0,
                residual: violation,
                needs_margin: false,
                exact: None,
            })
        }
        Certificate::PrimalInfeasible { .. } => Some(certify_primal(problem, compiled, &raw.z)),
    }
}

/// [`certify`] for a problem compiled with the exact elimination of its equalities
/// ([`crate::eliminate`]). The exact check needs the compiled rows to match the IR
/// entry by entry, which the rewritten rows (rational coefficients, rounded) do not; so
/// the certificate is checked against the same problem compiled WITHOUT elimination,
/// where every equality entry is a `Zero` row whose multiplier is free:
/// - the solver's multipliers of the LMI rows are copied (the cones are the same
///   rewritten constraints in the same order, with the same row formulas), the `Zero`
///   rows start at `0`, and the exact repair cancels `Σwᵣãᵣ` on them first. This is
///   sound: in the solver's unknowns `y` (with `x = x₀ + N y`) the certificate gives
///   `Nᵀ Σ zᵣaᵣ ≈ 0`, i.e. `Σ zᵣaᵣ` lies in the row space of the equalities, which is
///   what their free multipliers supply;
/// - equalities that contradict each other were proved so during the elimination; the
///   recorded combination is re-checked here exactly on the original rows.
pub fn certify_compiled(
    problem: &LmiProblem,
    compiled: &Compiled,
    raw: &RawSolution,
    settings: &crate::solve::SolverSettings,
) -> Option<CertificateCheck> {
    let elim = &compiled.elimination;
    if elim.is_identity() {
        return certify(problem, compiled, raw);
    }
    if let Some(inc) = &elim.inconsistency {
        raw.certificate?;
        return Some(check_inconsistency(problem, compiled, inc));
    }
    let Certificate::PrimalInfeasible { .. } = raw.certificate? else {
        return certify(problem, compiled, raw);
    };
    let kept_settings = crate::solve::SolverSettings {
        eliminate: false,
        ..settings.clone()
    };
    let Ok(kept) = crate::compile::compile(problem, &kept_settings) else {
        return certify(problem, compiled, raw);
    };
    let Some(mut z) = crate::multipliers::map_multipliers(compiled, &kept, &raw.z) else {
        return certify(problem, compiled, raw);
    };
    crate::multipliers::equality_multipliers(&kept, elim, None, &mut z);
    Some(certify_primal(problem, &kept, &z))
}

/// The exact check of equalities that the elimination found inconsistent: the recorded
/// combination of the ORIGINAL constraints' entries must have no unknown left and a
/// nonzero constant (recomputed here in rational arithmetic from the IR).
fn check_inconsistency(
    problem: &LmiProblem,
    compiled: &Compiled,
    inc: &crate::eliminate::Inconsistency,
) -> CertificateCheck {
    use num_rational::BigRational;
    use num_traits::Zero as _;
    let rat = crate::eliminate::rational;
    let mut constant = BigRational::zero();
    let mut coefs: std::collections::BTreeMap<usize, BigRational> = Default::default();
    let mut ok = true;
    for (ci, (i, j), m) in &inc.combination {
        let der = &compiled.derived[*ci];
        let (oi, oj) = der.entries.original_entry(*i, *j);
        let Some(c) = problem.constraints.get(der.original) else {
            ok = false;
            break;
        };
        // Entries of a reduction equality are entries of the original LMI (a zero
        // diagonal's row), which must vanish: the same linear form.
        let e = c.matrix.get(oi, oj);
        match rat(e.constant) {
            Some(v) => constant += m * v,
            None => ok = false,
        }
        for &(id, cf) in &e.terms {
            match rat(cf) {
                Some(v) => *coefs.entry(id).or_insert_with(BigRational::zero) += m * v,
                None => ok = false,
            }
        }
    }
    // Terms of unknowns that the reduction pins to zero are dropped in its rows; they
    // may remain here: only exact zeros count.
    let valid = ok && coefs.values().all(|v| v.is_zero()) && !constant.is_zero();
    CertificateCheck {
        primal: true,
        valid,
        claim: if valid {
            Claim::Infeasible
        } else {
            Claim::Nothing
        },
        radius: f64::INFINITY,
        value: -1.0,
        residual: 0.0,
        needs_margin: false,
        exact: None,
    }
}

// ---------------------------------------------------------------------------
// The exact data of the compiled rows.

/// One compiled row in unscaled coordinates: the slack is
/// `s̃(x) = b − μ·d − Σ aₖxₖ`, exactly an entry of `sign·M(x) − μD`.
#[derive(Clone, Debug, PartialEq)]
struct Row {
    b: f64,
    /// `(μ, dᵢ)` on the diagonal rows of strict LMIs.
    margin: Option<(f64, f64)>,
    terms: Vec<(usize, f64)>,
    /// The compiled row is `scale ×` this row (`√2` off the diagonal of `Psd` cones).
    scale: f64,
}

/// The compiled problem in unscaled exact coordinates.
#[derive(Clone, Debug, PartialEq)]
struct Data {
    n_vars: usize,
    rows: Vec<Row>,
    cones: Vec<(Cone, Range<usize>)>,
    /// Per cone: compiled from a strict LMI (its rows carry the margin terms).
    strict: Vec<bool>,
}

fn coefficient(e: &LinExpr, col: usize) -> Option<f64> {
    e.terms
        .binary_search_by_key(&col, |t| t.0)
        .ok()
        .map(|k| e.terms[k].1)
}

impl Data {
    /// Matches every compiled row with its entry of the original constraint (see the
    /// module docs, "the data"); `Err` says what did not match.
    fn build(problem: &LmiProblem, compiled: &Compiled) -> Result<Data, String> {
        let conic = &compiled.conic;
        let prov = &compiled.provenance;
        if conic.n_vars != problem.num_vars() || prov.rows.len() != conic.n_rows() {
            return Err("the compiled problem's variables or rows do not match the IR".into());
        }
        let ranges = conic.cone_ranges();
        if prov.cones.len() != conic.cones.len() {
            return Err("the compiled cones do not match their provenance".into());
        }
        // Variables pinned to zero by a compiled equality row c·xₖ = 0.
        let mut pinned = vec![false; conic.n_vars];
        for (cone, rows) in conic.cones.iter().zip(&ranges) {
            if let Cone::Zero(_) = cone {
                for r in rows.clone() {
                    let mut terms = conic.row(r);
                    if let (Some((c, _)), None) = (terms.next(), terms.next())
                        && conic.b[r] == 0.0
                    {
                        pinned[c] = true;
                    }
                }
            }
        }
        let mut rows = Vec::with_capacity(conic.n_rows());
        for (k, (cone, range)) in conic.cones.iter().zip(&ranges).enumerate() {
            let origin = &prov.cones[k];
            if origin.rows != *range || origin.cone != *cone {
                return Err(format!("cone {k}: provenance does not match"));
            }
            let original = problem
                .constraints
                .get(origin.original)
                .ok_or("provenance names a missing constraint")?;
            let is_psd = matches!(cone, Cone::Psd(_));
            if let Cone::Psd(n) = *cone {
                // A principal submatrix: entry (i, j) is original (kept[i], kept[j]).
                let kept: Vec<usize> = (0..n)
                    .map(|i| prov.rows[range.start + svec::index(i, i)].original_entry.0)
                    .collect();
                for (t, (i, j)) in svec::order(n).enumerate() {
                    let ro = &prov.rows[range.start + t];
                    let (a, b) = ro.original_entry;
                    if ro.entry != (i, j)
                        || !((a, b) == (kept[i], kept[j]) || (b, a) == (kept[i], kept[j]))
                    {
                        return Err(format!("`{}`: not a principal submatrix", origin.name));
                    }
                }
            }
            for r in range.clone() {
                let ro = &prov.rows[r];
                let (oi, oj) = ro.original_entry;
                if oi >= original.matrix.rows || oj >= original.matrix.cols {
                    return Err(format!("`{}`: entry out of range", origin.name));
                }
                let e = original.matrix.get(oi, oj);
                let (i, j) = ro.entry;
                let scale = if is_psd { svec::scale(i, j) } else { 1.0 };
                let margin = match &origin.margin {
                    Some(m) if i == j && !matches!(cone, Cone::Zero(_)) => {
                        Some((m.mu, *m.d.get(i).ok_or("margin without its entry")?))
                    }
                    _ => None,
                };
                // Equalities: the multiplier is free, so either sign describes the row.
                let signs: &[f64] = if matches!(cone, Cone::Zero(_)) {
                    &[1.0, -1.0]
                } else {
                    std::slice::from_ref(&origin.sign)
                };
                let mut found = None;
                'sign: for &sign in signs {
                    // compile's own formulas: b = s·c₀ − μ·dᵢ, A = −s·cₖ, s = sign·scale.
                    let s = sign * scale;
                    let shift = margin.map_or(0.0, |(mu, d)| mu * d);
                    let b = s * e.constant - shift;
                    if conic.b[r] != if b == 0.0 { 0.0 } else { b } {
                        continue;
                    }
                    let mut terms = Vec::new();
                    for (c, a) in conic.row(r) {
                        match coefficient(e, c) {
                            Some(v) if a == -s * v => terms.push((c, -sign * v)),
                            _ => continue 'sign,
                        }
                    }
                    // Terms of the IR entry absent from the row: pinned variables only.
                    let mut kept = terms.iter().map(|t| t.0).peekable();
                    for &(c, _) in &e.terms {
                        if kept.peek() == Some(&c) {
                            kept.next();
                        } else if !pinned[c] {
                            continue 'sign;
                        }
                    }
                    found = Some(Row {
                        b: sign * e.constant,
                        margin,
                        terms,
                        scale,
                    });
                    break;
                }
                rows.push(found.ok_or_else(|| {
                    format!(
                        "row {r} (`{}` entry ({}, {})) does not match the IR",
                        origin.name,
                        oi + 1,
                        oj + 1
                    )
                })?);
            }
        }
        Ok(Data {
            n_vars: conic.n_vars,
            rows,
            cones: conic.cones.iter().copied().zip(ranges).collect(),
            strict: prov.cones.iter().map(|c| c.margin.is_some()).collect(),
        })
    }

    /// What exact multipliers `N` (cone membership shown separately, every column
    /// cancelled) prove: `Some(false)` infeasible, `Some(true)` infeasible with the
    /// margin terms only, `None` nothing. With `v₀ = Σ Nᵣb̃ᵣ`, a feasible `x` gives
    /// `v₀ = Σ Nᵣs̃ᵣ(x) = Σ_cones ⟨W, S(x)⟩ ≥ 0`, and `> 0` when a strict cone's `W ⪰ 0`
    /// is nonzero (its `S(x) ≻ 0`). So `v₀ < 0`, or `v₀ = 0` with a nonzero strict
    /// block (the alternative for strict LMIs, which a homogeneous conflict needs:
    /// its `b̃` is zero), excludes every `x`; with the margin terms, `Σ Nᵣ(b̃ᵣ − μdᵣ) < 0`
    /// excludes the points that satisfy the strict LMIs with their margins.
    fn verdict(&self, ex: &ExData, num: &[Dy]) -> Option<bool> {
        let (value0, value) = ex.values(num);
        let strict_nonzero = self
            .cones
            .iter()
            .zip(&self.strict)
            .any(|((_, rows), &strict)| strict && num[rows.clone()].iter().any(|v| !v.is_zero()));
        match value0.sign() {
            Sign::Minus => Some(false),
            Sign::NoSign if strict_nonzero => Some(false),
            _ if value.sign() == Sign::Minus => Some(true),
            _ => None,
        }
    }

    fn b_mu(&self, r: usize) -> f64 {
        let row = &self.rows[r];
        row.b - row.margin.map_or(0.0, |(mu, d)| mu * d)
    }

    /// `Σ wᵣ ãᵣ` in `f64`.
    fn residual(&self, w: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; self.n_vars];
        for (row, &wr) in self.rows.iter().zip(w) {
            for &(c, a) in &row.terms {
                out[c] += a * wr;
            }
        }
        out
    }
}

// ---------------------------------------------------------------------------
// Floating-point steps 1 and 2.

/// The symmetric `n x n` matrix `W` of a block's `w` (`Wᵢⱼ = wᵢⱼ/2` off the diagonal).
fn block_matrix(n: usize, w: &[f64]) -> Vec<f64> {
    let mut m = vec![0.0; n * n];
    for (t, (i, j)) in svec::order(n).enumerate() {
        let v = if i == j { w[t] } else { w[t] / 2.0 };
        m[i * n + j] = v;
        m[j * n + i] = v;
    }
    m
}

/// Projects a block's `w` onto the PSD cone with the eigenvalues raised to at least
/// `floor·λ_max` (the zero block when `λ_max ≤ 0`); returns the smallest eigenvalue
/// after projection (`None` when the eigensolver fails).
fn project_block(n: usize, w: &mut [f64], floor: f64) -> Option<f64> {
    let m = block_matrix(n, w);
    let a = faer::Mat::<f64>::from_fn(n, n, |i, j| m[i * n + j]);
    let eig = a.self_adjoint_eigen(faer::Side::Lower).ok()?;
    let u = eig.U();
    let s = eig.S().column_vector();
    let lmax = (0..n).map(|k| s[k]).fold(0.0f64, f64::max);
    let lo = floor * lmax;
    let mut p = vec![0.0; n * n];
    let mut lmin = f64::INFINITY;
    for k in 0..n {
        let lam = if lmax > 0.0 { s[k].max(lo) } else { 0.0 };
        lmin = lmin.min(lam);
        if lam == 0.0 {
            continue;
        }
        for i in 0..n {
            for j in 0..n {
                p[i * n + j] += lam * u[(i, k)] * u[(j, k)];
            }
        }
    }
    for (t, (i, j)) in svec::order(n).enumerate() {
        let v = 0.5 * (p[i * n + j] + p[j * n + i]);
        w[t] = if i == j { v } else { 2.0 * v };
    }
    Some(lmin)
}

/// The smallest eigenvalue of a block's `W` (`None` when the eigensolver fails).
fn block_lmin(n: usize, w: &[f64]) -> Option<f64> {
    let m = block_matrix(n, w);
    let a = faer::Mat::<f64>::from_fn(n, n, |i, j| m[i * n + j]);
    let ev = a.self_adjoint_eigenvalues(faer::Side::Lower).ok()?;
    Some(ev.iter().copied().fold(f64::INFINITY, f64::min))
}

/// Projects the whole `w` (step 1); `None` when an eigensolver fails.
fn project(data: &Data, w: &mut [f64], floor: f64) -> Option<()> {
    for (cone, rows) in &data.cones {
        match *cone {
            Cone::Zero(_) => {}
            Cone::Nonneg(_) => w[rows.clone()].iter_mut().for_each(|v| *v = v.max(0.0)),
            Cone::Psd(n) => {
                project_block(n, &mut w[rows.clone()], floor)?;
            }
        }
    }
    Some(())
}

/// The rows where `w` is comfortably inside its cone, with their room (see the module
/// docs, step 2); `None` when an eigensolver fails.
fn support(data: &Data, w: &[f64]) -> Option<Vec<(usize, f64)>> {
    let big = w
        .iter()
        .fold(0.0f64, |a, v| a.max(v.abs()))
        .max(f64::MIN_POSITIVE);
    let mut out = Vec::new();
    for (cone, rows) in &data.cones {
        match *cone {
            Cone::Zero(_) => out.extend(rows.clone().map(|r| (r, big))),
            Cone::Nonneg(_) => out.extend(rows.clone().filter(|&r| w[r] > 0.0).map(|r| (r, w[r]))),
            Cone::Psd(n) => {
                let lmin = block_lmin(n, &w[rows.clone()])?;
                if lmin > 0.0 {
                    out.extend(rows.clone().map(|r| (r, lmin)));
                }
            }
        }
    }
    Some(out)
}

/// Complete pivoting on the dense `n x m` matrix `h` (row-major, destroyed), each row
/// scaled to largest entry 1: the pivot positions `(variable, support index)` in order,
/// down to `1e-11`.
fn pivots(mut h: Vec<f64>, n: usize, m: usize) -> Vec<(usize, usize)> {
    // Each variable's row normalised to largest entry 1: a variable that only rows
    // with little room can cancel still gets a pivot (the threshold is per variable).
    for k in 0..n {
        let row = &mut h[k * m..(k + 1) * m];
        let big = row.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        if big > 0.0 && big.is_finite() {
            row.iter_mut().for_each(|v| *v /= big);
        }
    }
    let max0 = h.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let mut rows: Vec<usize> = (0..n).collect();
    let mut cols: Vec<usize> = (0..m).collect();
    let mut out = Vec::new();
    if max0 == 0.0 || !max0.is_finite() {
        return out;
    }
    while !rows.is_empty() && !cols.is_empty() {
        let mut best = (0.0, 0, 0);
        for (ri, &k) in rows.iter().enumerate() {
            for (ci, &s) in cols.iter().enumerate() {
                let v = h[k * m + s].abs();
                if v > best.0 {
                    best = (v, ri, ci);
                }
            }
        }
        if best.0 <= 1e-11 * max0 {
            break;
        }
        let (k, s) = (rows.swap_remove(best.1), cols.swap_remove(best.2));
        let p = h[k * m + s];
        for &k2 in &rows {
            let f = h[k2 * m + s] / p;
            if f != 0.0 {
                for &s2 in &cols {
                    h[k2 * m + s2] -= f * h[k * m + s2];
                }
            }
        }
        out.push((k, s));
    }
    out
}

/// The dense matrix `h[k][s] = room_s · ã_{s,k}` over the support.
fn scaled_matrix(data: &Data, sup: &[(usize, f64)]) -> Vec<f64> {
    let (n, m) = (data.n_vars, sup.len());
    let mut h = vec![0.0; n * m];
    for (s, &(r, room)) in sup.iter().enumerate() {
        for &(c, a) in &data.rows[r].terms {
            h[c * m + s] = a * room;
        }
    }
    h
}

/// Step 2, once: the weighted least-squares correction of `Σwᵣãᵣ` on the support.
/// Returns false when there is nothing to correct with.
fn correct(data: &Data, w: &mut [f64], sup: &[(usize, f64)]) -> bool {
    let (n, m) = (data.n_vars, sup.len());
    let r = data.residual(w);
    let h = scaled_matrix(data, sup);
    let piv = pivots(h.clone(), n, m);
    let rho = piv.len();
    if rho == 0 {
        return r.iter().all(|&v| v == 0.0);
    }
    let vars: Vec<usize> = piv.iter().map(|p| p.0).collect();
    // min ‖y‖ s.t. H_C y = −r_C, δ = room ∘ y: y = H_Cᵀ (H_C H_Cᵀ)⁻¹ (−r_C).
    let mut g = vec![0.0; rho * rho];
    for a in 0..rho {
        for b in a..rho {
            let (ka, kb) = (vars[a], vars[b]);
            let v: f64 = (0..m).map(|s| h[ka * m + s] * h[kb * m + s]).sum();
            g[a * rho + b] = v;
            g[b * rho + a] = v;
        }
    }
    let rhs: Vec<f64> = vars.iter().map(|&k| -r[k]).collect();
    let Some(t) = crate::multipliers::solve_f64(g, rhs, rho) else {
        return false;
    };
    for (s, &(row, room)) in sup.iter().enumerate() {
        let y: f64 = (0..rho).map(|a| h[vars[a] * m + s] * t[a]).sum();
        w[row] += room * y;
    }
    true
}

// ---------------------------------------------------------------------------
// Exact numbers: dyadics m·2^e with big mantissas.

#[derive(Clone, Debug, PartialEq)]
struct Dy {
    m: BigInt,
    e: i64,
}

impl Dy {
    fn zero() -> Dy {
        Dy {
            m: BigInt::zero(),
            e: 0,
        }
    }

    /// `x` exactly; `None` when not finite.
    fn of(x: f64) -> Option<Dy> {
        let (m, e) = proof::decode(x)?;
        Some(Dy {
            m: BigInt::from(m),
            e,
        })
    }

    fn is_zero(&self) -> bool {
        self.m.is_zero()
    }

    fn sign(&self) -> Sign {
        self.m.sign()
    }

    fn mul(&self, o: &Dy) -> Dy {
        Dy {
            m: &self.m * &o.m,
            e: self.e + o.e,
        }
    }

    fn mul_int(&self, k: &BigInt) -> Dy {
        Dy {
            m: &self.m * k,
            e: self.e,
        }
    }

    fn add(&self, o: &Dy) -> Dy {
        if self.is_zero() {
            return o.clone();
        }
        if o.is_zero() {
            return self.clone();
        }
        let e = self.e.min(o.e);
        Dy {
            m: (&self.m << ((self.e - e) as usize)) + (&o.m << ((o.e - e) as usize)),
            e,
        }
    }

    fn neg(&self) -> Dy {
        Dy {
            m: -&self.m,
            e: self.e,
        }
    }

    fn sub(&self, o: &Dy) -> Dy {
        self.add(&o.neg())
    }

    fn abs(&self) -> Dy {
        Dy {
            m: self.m.abs(),
            e: self.e,
        }
    }

    /// `2^e` of the leading bit (`i64::MIN` for zero).
    fn top(&self) -> i64 {
        if self.is_zero() {
            i64::MIN
        } else {
            self.e + self.m.bits() as i64
        }
    }

    /// An `f64` near `self·2^k` (not necessarily the nearest; the caller forms the
    /// difference exactly). Values below the normal range come out as 0.
    fn approx_scaled(&self, k: i64) -> f64 {
        if self.is_zero() {
            return 0.0;
        }
        let bits = self.m.bits() as i64;
        let shift = (bits - 60).max(0);
        let top = (&self.m >> (shift as usize)).to_f64().unwrap_or(f64::NAN);
        let p = self.e + shift + k;
        if p < -1000 {
            return 0.0;
        }
        top * 2f64.powi(p as i32)
    }

    fn scaled(&self, k: i64) -> Dy {
        Dy {
            m: self.m.clone(),
            e: self.e + k,
        }
    }
}

/// The largest `f64` below a finite `t` (`f64::next_down`, newer than the MSRV).
fn next_down(t: f64) -> f64 {
    if t == 0.0 {
        -f64::from_bits(1)
    } else if t > 0.0 {
        f64::from_bits(t.to_bits() - 1)
    } else {
        f64::from_bits(t.to_bits() + 1)
    }
}

/// An `f64` `t` with `t ≤ v·2^k` exactly (`None` when out of range).
fn floor_scaled(v: &Dy, k: i64) -> Option<f64> {
    let target = v.scaled(k);
    let mut t = v.approx_scaled(k);
    for _ in 0..8 {
        if !t.is_finite() {
            return None;
        }
        if Dy::of(t)?.sub(&target).sign() != Sign::Plus {
            return Some(t);
        }
        t = next_down(t);
    }
    None
}

/// Exact integers of a row of dyadics: `(mantissas at a common exponent)`.
fn integers(row: &[Dy]) -> Vec<BigInt> {
    let emin = row
        .iter()
        .filter(|d| !d.is_zero())
        .map(|d| d.e)
        .min()
        .unwrap_or(0);
    row.iter()
        .map(|d| {
            if d.is_zero() {
                BigInt::zero()
            } else {
                &d.m << ((d.e - emin) as usize)
            }
        })
        .collect()
}

/// Solves the square integer system `a x = b` (`a` is `n x n` row-major, `b` the
/// extra column) by Bareiss's fraction-free elimination: `(X, D)` with `x = X/D`,
/// `D > 0`. `None` when singular.
fn bareiss_solve(n: usize, mut a: Vec<Vec<BigInt>>) -> Option<(Vec<BigInt>, BigInt)> {
    let mut prev = BigInt::from(1);
    for k in 0..n {
        let p = (k..n).find(|&i| !a[i][k].is_zero())?;
        a.swap(p, k);
        for i in k + 1..n {
            for j in k + 1..=n {
                let v = (&a[k][k] * &a[i][j] - &a[i][k] * &a[k][j]) / &prev;
                a[i][j] = v;
            }
            a[i][k] = BigInt::zero();
        }
        prev = a[k][k].clone();
    }
    let d = prev;
    let mut x = vec![BigInt::zero(); n];
    for i in (0..n).rev() {
        let mut s = &d * &a[i][n];
        for j in i + 1..n {
            s -= &a[i][j] * &x[j];
        }
        // Exact: D·xᵢ is an integer (Cramer's rule).
        x[i] = s / &a[i][i];
    }
    if d.is_negative() {
        Some((x.into_iter().map(|v| -v).collect(), -d))
    } else {
        Some((x, d))
    }
}

// ---------------------------------------------------------------------------
// Steps 3 and 4.

/// The exact outcome of one attempt.
enum Exact {
    /// `(needs_margin, basic rows, the exact numerators N)`.
    Proved(bool, usize, Vec<Dy>),
    Failed(String, usize),
}

/// Proves `W ⪰ 0` for a block given exactly as `N/D` (`D > 0` dropped: a positive
/// factor does not change definiteness), by rounding to `f64` and moving the rounding
/// errors onto the diagonal (see the module docs, step 4).
fn prove_block(n: usize, num: &[Dy]) -> Result<(), String> {
    // Entries of D·W: Nᵢᵢ on the diagonal, Nᵢⱼ/2 off it.
    let entry = |t: usize, i: usize, j: usize| {
        if i == j {
            num[t].clone()
        } else {
            num[t].scaled(-1)
        }
    };
    let top = num.iter().map(Dy::top).max().unwrap_or(i64::MIN);
    if top == i64::MIN {
        return Ok(()); // the zero block
    }
    let k = -top; // largest entry near 1
    let mut m = vec![0.0; n * n];
    let mut slack = vec![Dy::zero(); n];
    let mut diag = vec![Dy::zero(); n];
    for (t, (i, j)) in svec::order(n).enumerate() {
        let v = entry(t, i, j);
        if i == j {
            diag[i] = v;
            continue;
        }
        let f = v.approx_scaled(k);
        let fd = Dy::of(f).ok_or("rounding")?;
        let eps = v.scaled(k).sub(&fd).abs();
        slack[i] = slack[i].add(&eps);
        slack[j] = slack[j].add(&eps);
        m[i * n + j] = f;
        m[j * n + i] = f;
    }
    for i in 0..n {
        // Wᵢᵢ·2^k − Σⱼ|εᵢⱼ|, rounded down.
        let v = diag[i].scaled(k).sub(&slack[i]);
        m[i * n + i] = floor_scaled(&v, 0).ok_or("a diagonal entry is out of range")?;
    }
    let method = if n <= proof::EXACT_MAX_N {
        ProofMethod::Exact
    } else {
        ProofMethod::FloatBound
    };
    if proof::prove_dense(n, &m, method).proved() {
        Ok(())
    } else {
        Err("a block is not shown positive semidefinite".into())
    }
}

/// The rows of a [`Data`] in exact dyadic numbers: `b`, the margin term `μ·dᵢ` (zero
/// when absent) and the terms. The face reduction ([`face`]) builds these directly;
/// [`ExData::of`] reads them off the `f64` data exactly.
#[derive(Clone, Debug)]
struct ExRow {
    b: Dy,
    m: Dy,
    terms: Vec<(usize, Dy)>,
}

#[derive(Clone, Debug)]
struct ExData {
    rows: Vec<ExRow>,
}

impl ExData {
    /// `None` when a number is not finite.
    fn of(data: &Data) -> Option<ExData> {
        let mut rows = Vec::with_capacity(data.rows.len());
        for row in &data.rows {
            let m = match row.margin {
                Some((mu, d)) => Dy::of(mu)?.mul(&Dy::of(d)?),
                None => Dy::zero(),
            };
            let terms = row
                .terms
                .iter()
                .map(|&(c, a)| Some((c, Dy::of(a)?)))
                .collect::<Option<Vec<_>>>()?;
            rows.push(ExRow {
                b: Dy::of(row.b)?,
                m,
                terms,
            });
        }
        Some(ExData { rows })
    }

    /// `Σ Nᵣ ãᵣ` for every variable.
    fn columns(&self, n_vars: usize, num: &[Dy]) -> Vec<Dy> {
        let mut col = vec![Dy::zero(); n_vars];
        for (row, nr) in self.rows.iter().zip(num) {
            for (c, a) in &row.terms {
                col[*c] = col[*c].add(&a.mul(nr));
            }
        }
        col
    }

    /// `(Σ Nᵣ b̃ᵣ, Σ Nᵣ (b̃ᵣ − μdᵣ))`.
    fn values(&self, num: &[Dy]) -> (Dy, Dy) {
        let mut value0 = Dy::zero();
        let mut value = Dy::zero();
        for (row, nr) in self.rows.iter().zip(num) {
            let t = row.b.mul(nr);
            value0 = value0.add(&t);
            value = value.add(&t).sub(&row.m.mul(nr));
        }
        (value0, value)
    }
}

/// Steps 3 and 4 on the rounded `w`: `data` (the `f64` rows, for the pivots) and `ex`
/// (the same rows exactly). `Proved` carries the exact numerators `N = D·w_exact`.
fn exact_repair(data: &Data, ex: &ExData, w: &[f64], sup: &[(usize, f64)]) -> Exact {
    let fail = |why: &str, rho| Exact::Failed(why.to_string(), rho);
    let Some(wd) = w.iter().map(|&v| Dy::of(v)).collect::<Option<Vec<_>>>() else {
        return fail("not finite", 0);
    };
    let n = data.n_vars;
    // r = Σ wᵣ ãᵣ exactly.
    let r = ex.columns(n, &wd);
    let a_dy: Vec<&Vec<(usize, Dy)>> = ex.rows.iter().map(|row| &row.terms).collect();
    // Basic rows by complete pivoting on the room-scaled data.
    let piv = pivots(scaled_matrix(data, sup), n, sup.len());
    let rho = piv.len();
    let basic: Vec<usize> = piv.iter().map(|p| sup[p.1].0).collect();
    let (x, d) = if rho == 0 {
        (Vec::new(), BigInt::from(1))
    } else {
        // Equation for variable k: Σ_{s basic} ã_{s,k} δ_s = −r_k.
        let mut pos = vec![usize::MAX; data.rows.len()];
        for (t, &row) in basic.iter().enumerate() {
            pos[row] = t;
        }
        let mut eqs = Vec::with_capacity(rho);
        for &(k, _) in &piv {
            let mut coeffs = vec![Dy::zero(); rho + 1];
            coeffs[rho] = r[k].neg();
            eqs.push((k, coeffs));
        }
        let mut eq_of = vec![usize::MAX; n];
        for (t, (k, _)) in eqs.iter().enumerate() {
            eq_of[*k] = t;
        }
        for &row in &basic {
            for (c, a) in a_dy[row] {
                if eq_of[*c] != usize::MAX {
                    eqs[eq_of[*c]].1[pos[row]] = a.clone();
                }
            }
        }
        let mat: Vec<Vec<BigInt>> = eqs.iter().map(|(_, c)| integers(c)).collect();
        match bareiss_solve(rho, mat) {
            Some(v) => v,
            None => return fail("the basic system is singular", rho),
        }
    };
    // N = D·w + X on the basic rows, D·w elsewhere; w_exact = N/D.
    let mut num: Vec<Dy> = wd.iter().map(|v| v.mul_int(&d)).collect();
    for (t, &row) in basic.iter().enumerate() {
        num[row] = num[row].add(&Dy {
            m: x[t].clone(),
            e: 0,
        });
    }
    // Σ Nᵣ ãᵣ = 0 for every variable.
    if ex.columns(n, &num).iter().any(|v| !v.is_zero()) {
        return fail("the repaired certificate does not cancel every column", rho);
    }
    let Some(needs_margin) = data.verdict(ex, &num) else {
        return fail("b'w is not negative after the repair", rho);
    };
    // The cone.
    for (cone, rows) in &data.cones {
        match *cone {
            Cone::Zero(_) => {}
            Cone::Nonneg(_) => {
                if num[rows.clone()].iter().any(|v| v.sign() == Sign::Minus) {
                    return fail("a nonnegative multiplier is negative", rho);
                }
            }
            Cone::Psd(nb) => {
                if let Err(e) = prove_block(nb, &num[rows.clone()]) {
                    return fail(&e, rho);
                }
            }
        }
    }
    Exact::Proved(needs_margin, rho, num)
}

// ---------------------------------------------------------------------------
// The rigorous bound R (step e).

/// `(R, shown without margins)` for an `f64` `w` whose cone membership is proved here;
/// `R = 0` when nothing is shown.
fn radius(data: &Data, w: &[f64]) -> (f64, bool) {
    for (cone, rows) in &data.cones {
        match *cone {
            Cone::Zero(_) => {}
            Cone::Nonneg(_) => {
                if w[rows.clone()].iter().any(|&v| v.is_nan() || v < 0.0) {
                    return (0.0, false);
                }
            }
            Cone::Psd(n) => {
                let Some(num) = w[rows.clone()]
                    .iter()
                    .map(|&v| Dy::of(v))
                    .collect::<Option<Vec<_>>>()
                else {
                    return (0.0, false);
                };
                if prove_block(n, &num).is_err() {
                    return (0.0, false);
                }
            }
        }
    }
    let m = data.rows.len();
    let gamma = |k: usize| (k as f64 + 3.0) * U * 1.01 * proof::SAFETY;
    let tiny = 4.0 * f64::from_bits(1); // underflow of one product, generously
    // Σ wᵣ(b̃ᵣ − μdᵣ) and Σ wᵣb̃ᵣ with the magnitudes of their terms.
    let (mut v, mut v0, mut mag, mut mag0) = (0.0, 0.0, 0.0, 0.0);
    for (r, &wr) in w.iter().enumerate() {
        let t0 = data.rows[r].b * wr;
        let t = data.b_mu(r) * wr;
        v0 += t0;
        v += t;
        mag0 += t0.abs();
        mag += t.abs()
            + data.rows[r]
                .margin
                .map_or(0.0, |(mu, d)| (mu * d * wr).abs());
    }
    let up = v + gamma(2 * m) * mag + 3.0 * m as f64 * tiny;
    let up0 = v0 + gamma(m) * mag0 + m as f64 * tiny;
    if up.is_nan() || up >= 0.0 || (m as f64 + 3.0) * U > 1e-9 {
        return (0.0, false);
    }
    // ‖Σ wᵣãᵣ‖₁ bounded above.
    let mut res = vec![0.0; data.n_vars];
    let mut amag = vec![0.0; data.n_vars];
    let mut cnt = vec![0usize; data.n_vars];
    for (row, &wr) in data.rows.iter().zip(w) {
        for &(c, a) in &row.terms {
            res[c] += a * wr;
            amag[c] += (a * wr).abs();
            cnt[c] += 1;
        }
    }
    let mut norm = 0.0;
    for c in 0..data.n_vars {
        norm += res[c].abs() + gamma(cnt[c]) * amag[c] + cnt[c] as f64 * tiny;
    }
    norm *= 1.0 + gamma(data.n_vars);
    if !norm.is_finite() {
        return (0.0, false);
    }
    let r = -up / norm * (1.0 - 4.0 * U);
    (if r.is_nan() { 0.0 } else { r }, up0 < 0.0)
}

/// Step 2: alternates the correction with the (inward) projection until a correction
/// keeps every supported row inside its cone (at most [`ROUNDS`] rounds); the support
/// when it did.
fn float_correction(data: &Data, w: &mut Vec<f64>, floor: f64) -> Option<Vec<(usize, f64)>> {
    for _ in 0..ROUNDS {
        let sup = support(data, w)?;
        let before = w.clone();
        if !correct(data, w, &sup) {
            return None;
        }
        match support(data, w) {
            Some(after) if after.len() == sup.len() => return Some(after),
            Some(_) => {}
            None => return None,
        }
        // Pushed out of the cone: project again (inward) and retry.
        if project(data, w, floor).is_none() {
            *w = before;
            return None;
        }
    }
    None
}

/// The exact conditions on multipliers rebuilt from a face ([`face::Face::expand`]),
/// on the original rows: every column cancels, `Σ Nᵣ(b̃ᵣ − μdᵣ) < 0`, nonnegative rows
/// are `≥ 0`. The `Psd` blocks are `V S Vᵀ` with `S` proved PSD on the face, so they
/// are PSD by construction. `Ok(needs_margin)`.
fn check_expanded(data: &Data, ex: &ExData, num: &[Dy]) -> Result<bool, String> {
    if ex.columns(data.n_vars, num).iter().any(|v| !v.is_zero()) {
        return Err("the expanded certificate does not cancel every column".into());
    }
    for (cone, rows) in &data.cones {
        if let Cone::Nonneg(_) = cone
            && num[rows.clone()].iter().any(|v| v.sign() == Sign::Minus)
        {
            return Err("a nonnegative multiplier is negative".into());
        }
    }
    data.verdict(ex, num)
        .ok_or_else(|| "b'w is not negative".into())
}

/// The names of the original constraints with a nonzero exact multiplier, in source
/// order, each once.
fn support_names(
    problem: &LmiProblem,
    compiled: &Compiled,
    data: &Data,
    num: &[Dy],
) -> Vec<String> {
    let mut used: Vec<usize> = data
        .cones
        .iter()
        .enumerate()
        .filter(|(_, (_, rows))| num[rows.clone()].iter().any(|v| !v.is_zero()))
        .map(|(k, _)| compiled.provenance.cones[k].original)
        .collect();
    used.sort_unstable();
    used.dedup();
    used.iter()
        .filter_map(|&i| problem.constraints.get(i).map(|c| c.name.clone()))
        .collect()
}

// ---------------------------------------------------------------------------

fn certify_primal(problem: &LmiProblem, compiled: &Compiled, z: &[f64]) -> CertificateCheck {
    let t0 = Instant::now();
    let mut check = CertificateCheck {
        primal: true,
        valid: false,
        claim: Claim::Nothing,
        radius: 0.0,
        value: f64::NAN,
        residual: f64::NAN,
        needs_margin: false,
        exact: None,
    };
    let mut repair = ExactRepair {
        proved: false,
        tries: 0,
        basic_rows: 0,
        note: String::new(),
        support: Vec::new(),
        seconds: 0.0,
    };
    let finish = |mut check: CertificateCheck, mut repair: ExactRepair| {
        repair.seconds = t0.elapsed().as_secs_f64();
        check.exact = Some(repair);
        check
    };
    let data = match Data::build(problem, compiled) {
        Ok(d) => d,
        Err(e) => {
            repair.note = format!("not attempted: {e}");
            return finish(check, repair);
        }
    };
    if z.len() != data.rows.len() {
        repair.note = "not attempted: the certificate has the wrong length".into();
        return finish(check, repair);
    }
    // Step 1: unscaled coordinates, normalised to Σ wᵣ(b̃ᵣ − μdᵣ) = −1.
    let mut w0: Vec<f64> = z.iter().zip(&data.rows).map(|(z, r)| z * r.scale).collect();
    let beta: f64 = (0..w0.len()).map(|r| data.b_mu(r) * w0[r]).sum();
    if !(beta < 0.0 && w0.iter().all(|v| v.is_finite())) {
        repair.note = "not attempted: b'z is not negative".into();
        return finish(check, repair);
    }
    w0.iter_mut().for_each(|v| *v /= -beta);
    let small = data.n_vars <= EXACT_MAX_VARS && data.rows.len() <= EXACT_MAX_ROWS;
    if !small {
        repair.note = format!(
            "not attempted: {} variables, {} rows (limits {EXACT_MAX_VARS}, {EXACT_MAX_ROWS})",
            data.n_vars,
            data.rows.len()
        );
    }
    let mut best_radius = (0.0, false);
    let mut reported: Option<Vec<f64>> = None;
    let exact = ExData::of(&data);
    let proved = |check: &mut CertificateCheck, needs_margin: bool| {
        check.claim = if needs_margin {
            Claim::InfeasibleWithMargin
        } else {
            Claim::Infeasible
        };
        check.valid = !needs_margin;
        check.needs_margin = needs_margin;
        check.radius = f64::INFINITY;
    };
    for (t, &floor) in FLOORS.iter().enumerate() {
        let mut w = w0.clone();
        if project(&data, &mut w, floor).is_none() {
            repair.note = "the eigensolver failed".into();
            break;
        }
        if t == 0 {
            let rad = radius(&data, &w);
            if rad.0 > best_radius.0 {
                best_radius = rad;
            }
            reported = Some(w.clone());
        }
        let Some(ex) = exact.as_ref().filter(|_| small) else {
            break;
        };
        repair.tries = t + 1;
        let Some(sup) = float_correction(&data, &mut w, floor) else {
            repair.note = "the floating-point correction did not stay in the dual cone".into();
            continue;
        };
        let rad = radius(&data, &w);
        if rad.0 > best_radius.0 {
            best_radius = rad;
        }
        // Steps 3 and 4.
        match exact_repair(&data, ex, &w, &sup) {
            Exact::Proved(needs_margin, rho, num) => {
                repair.proved = true;
                repair.support = support_names(problem, compiled, &data, &num);
                repair.basic_rows = rho;
                repair.note = format!(
                    "exact certificate (inward floor {floor:e}, {rho} basic rows){}",
                    if needs_margin {
                        "; b'w < 0 only with the margin terms"
                    } else {
                        ""
                    }
                );
                proved(&mut check, needs_margin);
                reported = Some(w);
                break;
            }
            Exact::Failed(why, rho) => {
                repair.basic_rows = rho;
                repair.note = why;
            }
        }
    }
    // A certificate that must be singular: the same steps on a face of the cone.
    if let (false, true, Some(ex)) = (repair.proved, small, exact.as_ref()) {
        let mut w = w0.clone();
        if project(&data, &mut w, 0.0).is_some() {
            'faces: for &theta in face::THRESHOLDS.iter() {
                let Some(f) = face::Face::build(&data, ex, &w, theta) else {
                    continue;
                };
                for &floor in FLOORS.iter() {
                    repair.tries += 1;
                    let mut s = f.w.clone();
                    if project(&f.data, &mut s, floor).is_none() {
                        continue;
                    }
                    let Some(sup) = float_correction(&f.data, &mut s, floor) else {
                        continue;
                    };
                    let Exact::Proved(_, rho, num) = exact_repair(&f.data, &f.exact, &s, &sup)
                    else {
                        continue;
                    };
                    // The face's certificate in the original rows, checked there again.
                    let full = f.expand(&num);
                    let Ok(needs_margin) = check_expanded(&data, ex, &full) else {
                        continue;
                    };
                    repair.proved = true;
                    repair.support = support_names(problem, compiled, &data, &full);
                    repair.basic_rows = rho;
                    repair.note = format!(
                        "exact certificate on a face of the dual cone ({} of {} multipliers \
                         free, threshold {theta:e}, inward floor {floor:e}, {rho} basic rows){}",
                        f.data.rows.len(),
                        data.rows.len(),
                        if needs_margin {
                            "; b'w < 0 only with the margin terms"
                        } else {
                            ""
                        }
                    );
                    proved(&mut check, needs_margin);
                    reported = Some(f.expand_f64(&s));
                    break 'faces;
                }
            }
        }
    }
    if let Some(w) = &reported {
        check.value = (0..w.len()).map(|r| data.b_mu(r) * w[r]).sum();
        check.residual = data.residual(w).iter().map(|v| v.abs()).sum();
    }
    if !repair.proved && best_radius.0 > 0.0 {
        check.claim = Claim::NoPointWithin;
        check.radius = best_radius.0;
        check.needs_margin = !best_radius.1;
    }
    finish(check, repair)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solve::SolverSettings;
    use lmi_ir::builder::{Builder, k, lin, v};
    use lmi_ir::ir::Relation;

    fn compiled(p: &LmiProblem) -> Compiled {
        crate::compile(p, &SolverSettings::default()).unwrap()
    }

    fn raw_with(z: Vec<f64>) -> RawSolution {
        RawSolution {
            status: crate::Status::Infeasible,
            x: Vec::new(),
            s: Vec::new(),
            z,
            iterations: 0,
            solve_time_s: 0.0,
            obj_primal: f64::NAN,
            obj_dual: f64::NAN,
            r_prim: 0.0,
            r_dual: 0.0,
            certificate: Some(Certificate::PrimalInfeasible { b_dot_z: -1.0 }),
        }
    }

    /// [[x, 1], [1, −x]] ⪰ 0 (hand derivation: x ≥ 0 and −x ≥ 0 force x = 0, and then
    /// the determinant is −1). Z = [[1, −1/2], [−1/2, 1]] ⪰ 0 gives
    /// ⟨Z, M(x)⟩ = x − 1 − x = −1 for every x; in svec coordinates z = (1, −√2/2, 1).
    fn infeasible_2x2() -> LmiProblem {
        let mut b = Builder::new("inf.lmi");
        let x = b.scalar("x", 1);
        b.psd(
            "m",
            2,
            vec![vec![v(x, 1.0), k(1.0)], vec![k(1.0), v(x, -1.0)]],
        );
        b.build()
    }

    #[test]
    fn exact_repair_of_a_perturbed_certificate() {
        let p = infeasible_2x2();
        let c = compiled(&p);
        // The hand certificate perturbed by 1e-9 in every entry: Aᵀz ≠ 0 in floating
        // point and in exact arithmetic; the repair must restore it exactly.
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let z = vec![1.0 + 1e-9, -h - 1e-9, 1.0 - 1e-9];
        let chk = certify(&p, &c, &raw_with(z)).unwrap();
        assert_eq!(chk.claim, Claim::Infeasible, "{chk:?}");
        assert!(chk.valid && !chk.needs_margin);
        let ex = chk.exact.unwrap();
        assert!(ex.proved && ex.basic_rows == 1, "{ex:?}");
    }

    #[test]
    fn a_feasible_problem_gets_at_most_a_radius() {
        // 1e-110·x ≥ 1 holds for x = 1e110 (hand derivation). The "certificate" z = 1
        // has bᵀz = −1 and Aᵀz = −1e-110: it excludes only ‖x‖∞ < 1e110.
        let mut b = Builder::new("tiny.lmi");
        let x = b.scalar("x", 1);
        b.psd("c", 2, vec![vec![lin(-1.0, &[(x, 1e-110)])]]);
        let p = b.build();
        let c = compiled(&p);
        let chk = certify(&p, &c, &raw_with(vec![1.0])).unwrap();
        assert_eq!(chk.claim, Claim::NoPointWithin, "{chk:?}");
        assert!(!chk.valid);
        assert!(
            chk.radius > 0.99e110 && chk.radius <= 1e110,
            "{}",
            chk.radius
        );
    }

    #[test]
    fn margins_are_told_apart() {
        // x > 0 and x ≤ 0: compiled x ≥ μ, −x ≥ 0; w = (1, 1) cancels x and gives
        // Σwb̃ = 0 with the strict row's multiplier nonzero: infeasible for every
        // margin (hand derivation: x > 0 and x ≤ 0 contradict each other).
        let mut b = Builder::new("strict.lmi");
        let x = b.scalar("x", 1);
        b.constraint("pos", 2, Relation::Psd, true, vec![vec![v(x, 1.0)]]);
        b.nsd("neg", 3, vec![vec![v(x, 1.0)]]);
        let p = b.build();
        let c = compiled(&p);
        let chk = certify(&p, &c, &raw_with(vec![1.0, 1.0])).unwrap();
        assert_eq!(chk.claim, Claim::Infeasible, "{chk:?}");
        assert!(chk.valid && !chk.needs_margin);

        // x > 0 and x ≤ 1e-12: x = 5e-13 satisfies both (hand derivation), but not
        // x ≥ μ = 1e-6: w = (1, 1) gives Σwb̃ = 1e-12 > 0 and Σw(b̃ − μd) < 0.
        let mut b = Builder::new("strict.lmi");
        let x = b.scalar("x", 1);
        b.constraint("pos", 2, Relation::Psd, true, vec![vec![v(x, 1.0)]]);
        b.psd("le", 3, vec![vec![lin(1e-12, &[(x, -1.0)])]]);
        let p = b.build();
        let c = compiled(&p);
        let chk = certify(&p, &c, &raw_with(vec![1.0, 1.0])).unwrap();
        assert_eq!(chk.claim, Claim::InfeasibleWithMargin, "{chk:?}");
        assert!(!chk.valid && chk.needs_margin);
    }

    #[test]
    fn wrong_cone_is_never_proved() {
        // z = (1, −√2, 1) is the rank-one [[1, −1], [−1, 1]]: a valid certificate as
        // well (⟨Z, M⟩ = −2); z = (1, −2√2, 1) is [[1, −2], [−2, 1]], not PSD, but the
        // projection repairs it; z with bᵀz > 0 shows nothing.
        let p = infeasible_2x2();
        let c = compiled(&p);
        let s = std::f64::consts::SQRT_2;
        for z in [vec![1.0, -s, 1.0], vec![1.0, -2.0 * s, 1.0]] {
            let chk = certify(&p, &c, &raw_with(z.clone())).unwrap();
            assert_eq!(chk.claim, Claim::Infeasible, "{z:?}: {chk:?}");
        }
        let mut r = raw_with(vec![1.0, s, 1.0]);
        r.certificate = Some(Certificate::PrimalInfeasible { b_dot_z: 2.0 });
        let chk = certify(&p, &c, &r).unwrap();
        assert_eq!(chk.claim, Claim::Nothing, "{chk:?}");
    }

    #[test]
    fn bareiss_solves_exactly() {
        // [[2, 1], [1, 3]] x = [1, 2] → x = (1/5, 3/5) (hand derivation): X/D with
        // D = det = 5, X = (1, 3).
        let i = |v: i64| BigInt::from(v);
        let (x, d) =
            bareiss_solve(2, vec![vec![i(2), i(1), i(1)], vec![i(1), i(3), i(2)]]).unwrap();
        assert_eq!((x, d), (vec![i(1), i(3)], i(5)));
        assert!(bareiss_solve(2, vec![vec![i(1), i(2), i(1)], vec![i(2), i(4), i(2)]]).is_none());
    }

    /// The cost of the exact repair on infeasible decay-rate LMIs
    /// `AᵀP + PA + 2αP ⪯ 0, P ⪰ I` with `A = −I + 0.5·(upper shift)` (eigenvalues all
    /// −1, so feasible iff `α < 1`) at `α = 2` (run with `--nocapture` for the
    /// timings quoted at [`EXACT_MAX_VARS`]; `LMI_CERT_SIZES=2,5,10,15` for others).
    #[test]
    fn exact_cost() {
        let sizes: Vec<usize> = std::env::var("LMI_CERT_SIZES")
            .ok()
            .map(|s| s.split(',').filter_map(|t| t.parse().ok()).collect())
            .unwrap_or_else(|| vec![2, 5]);
        for n in sizes {
            let mut b = Builder::new("decay.lmi");
            let p = b.sym("P", n, 1);
            // A + αI with α = 2.
            let mut a = vec![0.0; n * n];
            for i in 0..n {
                a[i * n + i] = -1.0 + 2.0;
                if i + 1 < n {
                    a[i * n + i + 1] = 0.5;
                }
            }
            let shifted: Vec<Vec<LinExpr>> = b
                .var_matrix(p)
                .into_iter()
                .enumerate()
                .map(|(i, row)| {
                    row.into_iter()
                        .enumerate()
                        .map(|(j, e)| {
                            if i == j {
                                lmi_ir::builder::add(&e, &k(-1.0))
                            } else {
                                e
                            }
                        })
                        .collect()
                })
                .collect();
            b.psd("pos", 2, shifted);
            let lyap = lmi_ir::builder::lyapunov(&b, &a, p, &vec![0.0; n * n]);
            b.nsd("decay", 3, lyap);
            let prob = b.build();
            let o = crate::run(&prob, &SolverSettings::default()).unwrap();
            let chk = o.certificate_check.as_ref().unwrap();
            let ex = chk.exact.as_ref().unwrap();
            eprintln!(
                "exact_cost: {} variables: {} ({}), {:.3} ms",
                prob.num_vars(),
                chk.claim.as_str(),
                ex.note,
                ex.seconds * 1e3
            );
            if prob.num_vars() <= EXACT_MAX_VARS {
                assert_eq!(chk.claim, Claim::Infeasible, "{chk:?}");
            }
        }
    }
}
