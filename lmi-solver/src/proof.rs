//! Rigorous checks of a floating-point point: proofs that an LMI holds and exact
//! residuals of equalities.
//!
//! Stage: part of [`crate::verify`]. Input: one constraint of the ORIGINAL IR (its
//! affine matrix `M(x) = M₀ + Σ xₖMₖ`), the point `x` and, for strict LMIs, the
//! margin shift `μ·D`. Output: a [`PsdProof`] or an [`ExactResidual`].
//!
//! The numbers of the point and of the data are `f64`, hence exact binary
//! rationals (dyadics `m·2^e`). The matrix that must be positive semidefinite is
//! `S = sign·M(x) − μ·D` (`μ = 0` for non-strict LMIs), a matrix of dyadics whose
//! entries we can form exactly. Two methods, both valid proofs:
//!
//! 1. **Exact** ([`ProofMethod::Exact`]): every entry of `S` is formed exactly as
//!    an integer times a common power of two, after an exact congruence by powers
//!    of two `W = diag(2^wᵢ)` that balances the diagonal (`W S W ⪰ 0 ⟺ S ⪰ 0`).
//!    Then fraction-free symmetric Gaussian elimination (Bareiss, with diagonal
//!    pivoting on a positive pivot) decides `S ⪰ 0` exactly: after a positive
//!    pivot `a`, `[a bᵀ; b C] ⪰ 0 ⟺ C − bbᵀ/a ⪰ 0`; when no diagonal entry of the
//!    remaining Schur complement is positive, `S ⪰ 0` iff that complement is zero.
//!    Bareiss's recurrence `a'ᵢⱼ = (aₚₚaᵢⱼ − aᵢₚaₚⱼ)/a_prev` divides exactly
//!    (Sylvester's identity), and the signs of the Schur complement's diagonal are
//!    those of `a'ᵢᵢ` because every earlier pivot (a leading principal minor of
//!    the permuted matrix) is positive. This also proves singular PSD matrices
//!    (an exact zero eigenvalue), and it proves `S ⋡ 0` when that is the truth.
//!    Used when `n ≤ EXACT_MAX_N` (see its documentation for the measured cost).
//! 2. **Floating-point bound** ([`ProofMethod::FloatBound`]), for larger `n` (and
//!    as a second attempt): the approach of Rump ("Verification of positive
//!    definiteness", BIT 46 (2006) 433–452) in its residual form: with the same
//!    `W`, compute `Ŝ ≈ WSW` in `f64`, an estimate `λ̂` of its smallest eigenvalue,
//!    `ε = λ̂/2`, and a floating-point Cholesky factor `L` of `Ŝ − εI`. For the
//!    exact `WSW` write `WSW = LLᵀ + εI + R`; since `LLᵀ ⪰ 0` exactly (for any real
//!    `L`), Weyl's inequality gives `λ_min(WSW) ≥ ε − ‖R‖₂ ≥ ε − ‖R‖_F`. `R` is
//!    bounded entrywise from its computed value `R̂ = fl(Ŝ − εI − LLᵀ)` with the
//!    standard a-priori bounds of Higham, *Accuracy and Stability of Numerical
//!    Algorithms* (2nd ed., 2002), §3.1, eq. (3.4)–(3.5): a floating-point inner
//!    product or sum of `k` terms errs by at most `γₖ = ku/(1 − ku)` times the sum
//!    of the absolute values of its terms (`u = 2⁻⁵³`), with an absolute term for
//!    underflow in products (`≤ 2⁻¹⁰⁷⁴` each; additions are exact on underflow).
//!    The same bound covers the rounding in forming `Ŝ` from the data. Every
//!    quantity entering the final comparison is a sum of non-negative terms, so
//!    its computed value is inflated by the factor [`SAFETY`], which exceeds the
//!    combined `(1 − γ)⁻¹` and `(1 + u)` factors of all the roundings involved as
//!    long as `(n² + p + 40)·u ≤ 1e-9` (`p` the number of terms of an entry); this
//!    is checked, and otherwise the method declines. The proof is `ρ < ε` for the
//!    inflated Frobenius bound `ρ`, and it shows `S ≻ 0` (positive definite).
//!    Overflow or a non-finite number makes the method decline.
//!
//! Equalities: each entry's residual `c₀ + Σ cₖxₖ` is formed exactly (a dyadic);
//! it proves the equality when every residual is exactly zero, and otherwise its
//! exact value (rounded once to `f64`) is the evidence.
//!
//! Invariants: no floating-point rounding enters an exact result; every method
//! either proves its statement or says it could not (never a false "proved").

use num_bigint::{BigInt, Sign};
use num_traits::{Signed, ToPrimitive, Zero};

use lmi_ir::ir::{AffineMatrix, LinExpr};

/// Largest LMI size handled by the exact method. Measured with
/// `cargo run --release -p lmi-solver --example proof_timing` (2-core machine, data
/// of the `gms_servo` kind with entries spanning `1e-11 … 1e10`): the exact
/// elimination takes about 0.3 ms at n = 10, 9 ms at n = 20, 0.1 s at n = 40 and
/// 0.45 s at n = 60; its cost grows like `n⁴·bits` and would dominate the solve
/// above that. Larger LMIs get the floating-point bound.
pub const EXACT_MAX_N: usize = 40;

/// The inflation factor applied to the computed residual bound (see the module docs).
pub const SAFETY: f64 = 1.0 + 1e-8;

/// Unit roundoff of `f64`.
const U: f64 = f64::EPSILON / 2.0;

/// How a proof was obtained.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ProofMethod {
    /// Exact fraction-free LDLᵀ on the exact dyadic matrix.
    Exact,
    /// Floating-point Cholesky with a rigorous residual bound.
    FloatBound,
}

impl ProofMethod {
    /// Stable name for reports: `exact`, `float_bound`.
    pub fn as_str(self) -> &'static str {
        match self {
            ProofMethod::Exact => "exact",
            ProofMethod::FloatBound => "float_bound",
        }
    }
}

/// The result of one proof attempt on `S = sign·M(x) − μ·D`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ProofOutcome {
    /// `S ⪰ 0` is proved; `definite`: `S ≻ 0` was shown as well.
    Proved { definite: bool },
    /// `S ⪰ 0` is false in exact arithmetic (exact method only).
    Disproved,
    /// The method could not decide (float bound too weak, size limit, non-finite).
    Inconclusive,
}

/// A proof attempt and how it went.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PsdProof {
    pub method: ProofMethod,
    pub outcome: ProofOutcome,
    /// Float bound: the `ε` of the decomposition and the bound `ρ ≥ ‖R‖_F`
    /// (both in the balanced coordinates `WSW`); `NaN` for the exact method.
    pub eps: f64,
    pub rho: f64,
}

impl PsdProof {
    pub fn proved(&self) -> bool {
        matches!(self.outcome, ProofOutcome::Proved { .. })
    }

    /// Proved positive definite (not only semidefinite).
    pub fn definite(&self) -> bool {
        matches!(self.outcome, ProofOutcome::Proved { definite: true })
    }
}

// ---------------------------------------------------------------------------
// Dyadic numbers m·2^e.

/// An exact binary rational `m·2^e`.
#[derive(Clone, Debug, PartialEq)]
pub struct Dyadic {
    pub m: BigInt,
    pub e: i64,
}

/// `x = m·2^e` with `|m| < 2^53`; `None` when `x` is not finite.
pub(crate) fn decode(x: f64) -> Option<(i64, i64)> {
    if !x.is_finite() {
        return None;
    }
    if x == 0.0 {
        return Some((0, 0));
    }
    let bits = x.to_bits();
    let sign = if bits >> 63 == 1 { -1 } else { 1 };
    let exp = ((bits >> 52) & 0x7ff) as i64;
    let frac = (bits & ((1u64 << 52) - 1)) as i64;
    let (m, e) = if exp == 0 {
        (frac, -1074)
    } else {
        (frac | (1i64 << 52), exp - 1075)
    };
    Some((sign * m, e))
}

impl Dyadic {
    pub fn zero() -> Self {
        Dyadic {
            m: BigInt::zero(),
            e: 0,
        }
    }

    pub fn is_zero(&self) -> bool {
        self.m.is_zero()
    }

    /// The nearest `f64` below or at `2^1024` (`±inf` beyond), rounded once from
    /// the top 64 bits (enough for reporting; never used inside a proof).
    pub fn to_f64(&self) -> f64 {
        if self.m.is_zero() {
            return 0.0;
        }
        let bits = self.m.bits() as i64;
        let shift = (bits - 64).max(0);
        let top = (&self.m >> (shift as usize)).to_f64().unwrap_or(f64::NAN);
        ldexp(top, self.e + shift)
    }
}

/// `x·2^k` without intermediate overflow or underflow of the power.
fn ldexp(mut x: f64, mut k: i64) -> f64 {
    while k > 1000 {
        x *= 2f64.powi(1000);
        k -= 1000;
        if x.is_infinite() {
            return x;
        }
    }
    while k < -1000 {
        x *= 2f64.powi(-1000);
        k += 1000;
        if x == 0.0 {
            return x;
        }
    }
    x * 2f64.powi(k as i32)
}

/// Accumulates exact sums of products of `f64`s.
struct ExactSum {
    terms: Vec<(i128, i64)>,
    big: Vec<(BigInt, i64)>,
}

impl ExactSum {
    fn new() -> Self {
        ExactSum {
            terms: Vec::new(),
            big: Vec::new(),
        }
    }

    /// Adds `a·m·2^e` exactly for an integer `m`; `false` when `a` is not finite.
    fn add_big_product(&mut self, a: f64, m: &BigInt, e: i64) -> bool {
        let Some((ma, ea)) = decode(a) else {
            return false;
        };
        if ma != 0 && !m.is_zero() {
            self.big.push((BigInt::from(ma) * m, ea + e));
        }
        true
    }

    /// Adds `a·b` exactly; `false` when a factor is not finite.
    fn add_product(&mut self, a: f64, b: f64) -> bool {
        let (Some((ma, ea)), Some((mb, eb))) = (decode(a), decode(b)) else {
            return false;
        };
        let m = i128::from(ma) * i128::from(mb);
        if m != 0 {
            self.terms.push((m, ea + eb));
        }
        true
    }

    fn add(&mut self, a: f64) -> bool {
        self.add_product(a, 1.0)
    }

    fn finish(self) -> Dyadic {
        let Some(emin) = self
            .terms
            .iter()
            .map(|t| t.1)
            .chain(self.big.iter().map(|t| t.1))
            .min()
        else {
            return Dyadic::zero();
        };
        let mut m = BigInt::zero();
        for (tm, te) in self.terms {
            m += BigInt::from(tm) << ((te - emin) as usize);
        }
        for (tm, te) in self.big {
            m += tm << ((te - emin) as usize);
        }
        Dyadic { m, e: emin }
    }
}

/// A point with exact rational coordinates `xₖ = numₖ / den` (`den > 0`), for points
/// that are not `f64`s: the original point after exact elimination of equalities
/// ([`crate::eliminate`]). Every statement about `den·M(x)` is one about `M(x)`.
#[derive(Clone, Debug, PartialEq)]
pub struct ExactPoint {
    /// The nearest `f64` of every coordinate.
    pub approx: Vec<f64>,
    /// Rigorous upper bounds of `|xₖ − approxₖ|`.
    pub delta: Vec<f64>,
    pub num: Vec<Dyadic>,
    pub den: BigInt,
}

impl ExactPoint {
    /// `true` when every coordinate is exactly its `f64` (then the `f64` point is exact).
    pub fn is_float(&self) -> bool {
        self.delta.iter().all(|d| *d == 0.0)
    }
}

/// `d / den` rounded (for reports only).
fn over(d: &Dyadic, den: &BigInt) -> f64 {
    if den == &BigInt::from(1) {
        return d.to_f64();
    }
    let q = num_rational::BigRational::new(d.m.clone(), den.clone());
    let v = q.to_f64().unwrap_or(f64::NAN);
    ldexp(v, d.e)
}

/// `sign·e(x)` exactly, minus `shift_a·shift_b` exactly when given; `None` when a
/// number is not finite. With an exact point, `den·(…)` (the same sign and zero
/// pattern).
fn exact_entry(
    e: &LinExpr,
    x: &[f64],
    exact: Option<&ExactPoint>,
    sign: f64,
    shift: Option<(f64, f64)>,
) -> Option<Dyadic> {
    let mut s = ExactSum::new();
    let ok = match exact {
        None => {
            let mut ok = s.add(sign * e.constant);
            for &(id, c) in &e.terms {
                ok &= s.add_product(sign * c, x[id]);
            }
            if let Some((a, b)) = shift {
                ok &= s.add_product(-a, b);
            }
            ok
        }
        Some(p) => {
            let mut ok = s.add_big_product(sign * e.constant, &p.den, 0);
            for &(id, c) in &e.terms {
                ok &= s.add_big_product(sign * c, &p.num[id].m, p.num[id].e);
            }
            if let Some((a, b)) = shift {
                ok &= match decode(b) {
                    Some((mb, eb)) => s.add_big_product(-a, &(BigInt::from(mb) * &p.den), eb),
                    None => false,
                };
            }
            ok
        }
    };
    ok.then(|| s.finish())
}

/// The exact residual of one equality constraint at `x`.
#[derive(Clone, Debug, PartialEq)]
pub struct ExactResidual {
    /// Every entry's residual is exactly zero.
    pub exact_zero: bool,
    /// The residuals rounded once to `f64`, row-major.
    pub residuals: Vec<f64>,
}

/// The exact residuals `M(x)ᵢⱼ` of an equality, at `x` or at the exact point when
/// given; `None` when a number is not finite.
pub fn exact_residual(
    m: &AffineMatrix,
    x: &[f64],
    exact: Option<&ExactPoint>,
) -> Option<ExactResidual> {
    let mut exact_zero = true;
    let mut residuals = Vec::with_capacity(m.entries.len());
    for e in &m.entries {
        let d = exact_entry(e, x, exact, 1.0, None)?;
        exact_zero &= d.is_zero();
        residuals.push(match exact {
            Some(p) => over(&d, &p.den),
            None => d.to_f64(),
        });
    }
    Some(ExactResidual {
        exact_zero,
        residuals,
    })
}

// ---------------------------------------------------------------------------
// The PSD test.

/// The input of a proof: `S = sign·M(x) − μ·diag(d)` of an `n x n` LMI.
pub struct LmiAtPoint<'a> {
    pub matrix: &'a AffineMatrix,
    pub sign: f64,
    /// The point (with an exact point: its rounding, used for estimates only).
    pub x: &'a [f64],
    /// The exact point when `x` is only its rounding.
    pub exact: Option<&'a ExactPoint>,
    /// `(μ, d)` for strict LMIs.
    pub shift: Option<(f64, &'a [f64])>,
}

impl LmiAtPoint<'_> {
    fn n(&self) -> usize {
        self.matrix.rows
    }

    fn shift_of(&self, i: usize, j: usize) -> Option<(f64, f64)> {
        match self.shift {
            Some((mu, d)) if i == j => Some((mu, d[i])),
            _ => None,
        }
    }

    /// The entry in `f64` (for choosing the balancing exponents only).
    fn approx(&self, i: usize, j: usize) -> f64 {
        let v = self.sign * self.matrix.get(i, j).eval(self.x);
        v - self.shift_of(i, j).map_or(0.0, |(a, b)| a * b)
    }

    /// Balancing exponents `wᵢ` with `2^wᵢ ≈ 1/√|Sᵢᵢ|` (from the row's largest
    /// entry when the diagonal is zero), so that `WSW` has diagonal entries near 1.
    fn balance(&self) -> Vec<i64> {
        let n = self.n();
        (0..n)
            .map(|i| {
                let mut d = self.approx(i, i).abs();
                if !(d > 0.0 && d.is_finite()) {
                    d = (0..n)
                        .map(|j| self.approx(i, j).abs())
                        .filter(|v| v.is_finite())
                        .fold(0.0, f64::max);
                }
                if d > 0.0 && d.is_finite() {
                    -((d.log2() / 2.0).round() as i64)
                } else {
                    0
                }
            })
            .collect()
    }
}

/// Proves (or disproves) `S ⪰ 0` with the exact method; `Inconclusive` only when
/// a number is not finite.
pub fn prove_exact(lmi: &LmiAtPoint<'_>) -> PsdProof {
    let n = lmi.n();
    let result = |outcome| PsdProof {
        method: ProofMethod::Exact,
        outcome,
        eps: f64::NAN,
        rho: f64::NAN,
    };
    if n == 0 {
        return result(ProofOutcome::Proved { definite: true });
    }
    let w = lmi.balance();
    // Upper triangle as dyadics, balanced by the exponents (exact).
    let mut entries: Vec<Dyadic> = Vec::with_capacity(n * (n + 1) / 2);
    for j in 0..n {
        for i in 0..=j {
            let Some(mut d) = exact_entry(
                lmi.matrix.get(i, j),
                lmi.x,
                lmi.exact,
                lmi.sign,
                lmi.shift_of(i, j),
            ) else {
                return result(ProofOutcome::Inconclusive);
            };
            d.e += w[i] + w[j];
            entries.push(d);
        }
    }
    let emin = entries
        .iter()
        .filter(|d| !d.is_zero())
        .map(|d| d.e)
        .min()
        .unwrap_or(0);
    let mut a = vec![BigInt::zero(); n * n];
    let mut k = 0;
    for j in 0..n {
        for i in 0..=j {
            let d = &entries[k];
            k += 1;
            if !d.is_zero() {
                let v = &d.m << ((d.e - emin) as usize);
                a[i * n + j] = v.clone();
                a[j * n + i] = v;
            }
        }
    }
    let (psd, rank) = bareiss_psd(n, a);
    result(if psd {
        ProofOutcome::Proved {
            definite: rank == n,
        }
    } else {
        ProofOutcome::Disproved
    })
}

/// Symmetric fraction-free elimination with positive diagonal pivots on the full
/// symmetric integer matrix `a` (row-major). Returns (PSD, number of pivots).
fn bareiss_psd(n: usize, mut a: Vec<BigInt>) -> (bool, usize) {
    let mut active: Vec<usize> = (0..n).collect();
    let mut prev = BigInt::from(1);
    let mut rank = 0;
    while !active.is_empty() {
        // The positive diagonal entry of largest magnitude keeps the numbers small.
        let pivot = active
            .iter()
            .copied()
            .filter(|&i| a[i * n + i].sign() == Sign::Plus)
            .max_by_key(|&i| a[i * n + i].bits());
        let Some(p) = pivot else {
            // No positive pivot left: PSD iff the remaining Schur complement is zero
            // (a negative diagonal or a nonzero entry with zero diagonals refutes it).
            let zero = active
                .iter()
                .all(|&i| active.iter().all(|&j| a[i * n + j].is_zero()));
            return (zero, rank);
        };
        active.retain(|&i| i != p);
        let app = a[p * n + p].clone();
        for (ii, &i) in active.iter().enumerate() {
            let aip = a[i * n + p].clone();
            for &j in &active[ii..] {
                let v = (&app * &a[i * n + j] - &aip * &a[p * n + j]) / &prev;
                a[j * n + i] = v.clone();
                a[i * n + j] = v;
            }
        }
        prev = app;
        rank += 1;
    }
    (true, rank)
}

/// `γₖ` rounded up generously (`ku ≤ 1e-9` is checked by the caller).
fn gamma(k: usize) -> f64 {
    k as f64 * U * 1.01
}

/// Proves `S ≻ 0` with the floating-point bound, or declines (`Inconclusive`).
pub fn prove_float(lmi: &LmiAtPoint<'_>) -> PsdProof {
    let n = lmi.n();
    let mut out = PsdProof {
        method: ProofMethod::FloatBound,
        outcome: ProofOutcome::Inconclusive,
        eps: f64::NAN,
        rho: f64::NAN,
    };
    if n == 0 {
        out.outcome = ProofOutcome::Proved { definite: true };
        return out;
    }
    let w = lmi.balance();
    let p_max = (0..n)
        .flat_map(|i| (0..n).map(move |j| (i, j)))
        .map(|(i, j)| lmi.matrix.get(i, j).terms.len() + 2)
        .max()
        .unwrap_or(2);
    if ((n * n + p_max + 40) as f64) * U > 1e-9 {
        return out;
    }
    // Ŝ = fl(W S W) and E1 ≥ |Ŝ − WSW| entrywise. The powers of two are applied to
    // the coefficients (exact while they stay normal numbers, which is checked).
    let tiny = f64::MIN_POSITIVE;
    let mut s_hat = faer::Mat::<f64>::zeros(n, n);
    let mut e1 = vec![0.0f64; n * n];
    for j in 0..n {
        for i in 0..=j {
            let e = lmi.matrix.get(i, j);
            let scale = ldexp(1.0, w[i] + w[j]);
            let mut coefs: Vec<(f64, f64)> = Vec::with_capacity(e.terms.len() + 2);
            coefs.push((lmi.sign * e.constant * scale, 1.0));
            for &(id, c) in &e.terms {
                coefs.push((lmi.sign * c * scale, lmi.x[id]));
            }
            if let Some((mu, d)) = lmi.shift_of(i, j) {
                coefs.push((-(mu * scale), d));
            }
            // With an exact point, x is its rounding: |Σ cₖ(x*ₖ − xₖ)| ≤ Σ|cₖ|·δₖ
            // (the sum's own rounding is covered by γ and SAFETY below).
            let pert = lmi.exact.map_or(0.0, |p| {
                e.terms
                    .iter()
                    .map(|&(id, c)| (c * scale).abs() * p.delta[id])
                    .sum::<f64>()
            });
            let mut sum = 0.0f64;
            let mut abs = 0.0f64;
            let mut products = 0usize;
            for &(c, v) in &coefs {
                // An exact power-of-two scaling needs the result to be normal (or 0).
                if !c.is_finite() || (c != 0.0 && c.abs() < tiny) {
                    return out;
                }
                let t = c * v;
                sum += t;
                abs += t.abs();
                products += 1;
            }
            // The shift's μ·scale is itself a product; the other scalings are exact.
            let k = coefs.len() + 1;
            let underflow = (products as f64 + 2.0) * ldexp(1.0, -1074);
            let bound = gamma(k) * abs * SAFETY
                + pert * (1.0 + gamma(e.terms.len() + 2)) * SAFETY
                + underflow;
            if !sum.is_finite() || !bound.is_finite() {
                return out;
            }
            s_hat[(i, j)] = sum;
            s_hat[(j, i)] = sum;
            e1[i * n + j] = bound;
            e1[j * n + i] = bound;
        }
    }
    let Ok(ev) = s_hat.self_adjoint_eigenvalues(faer::Side::Lower) else {
        return out;
    };
    let lam = ev.iter().copied().fold(f64::INFINITY, f64::min);
    if !(lam > 0.0 && lam.is_finite()) {
        return out;
    }
    // Two attempts: ε = λ̂/2, then ε = λ̂/8 (a smaller shift helps when the
    // Cholesky factor of a nearly singular matrix is inaccurate).
    for frac in [0.5, 0.125] {
        let eps = lam * frac;
        let mut shifted = s_hat.clone();
        for i in 0..n {
            shifted[(i, i)] -= eps;
        }
        let Ok(llt) = shifted.llt(faer::Side::Lower) else {
            continue;
        };
        let l = llt.L();
        let g = gamma(n + 2);
        let mut f = 0.0f64;
        for j in 0..n {
            for i in 0..n {
                let q = i.min(j) + 1;
                let mut r = s_hat[(i, j)] - if i == j { eps } else { 0.0 };
                let mut gsum = 0.0f64;
                for k in 0..q {
                    let t = l[(i, k)] * l[(j, k)];
                    r -= t;
                    gsum += t.abs();
                }
                let absdata = s_hat[(i, j)].abs() + if i == j { eps } else { 0.0 };
                let underflow = (q as f64 + 2.0) * ldexp(1.0, -1074);
                let b =
                    r.abs() + g * (absdata + gsum * SAFETY) * SAFETY + e1[i * n + j] + underflow;
                f += b * b;
            }
        }
        let rho = f.sqrt() * SAFETY;
        out.eps = eps;
        out.rho = rho;
        if rho.is_finite() && rho < eps {
            out.outcome = ProofOutcome::Proved { definite: true };
            return out;
        }
    }
    out
}

/// The proof strategy of [`crate::verify`]: the exact method for `n ≤`
/// [`EXACT_MAX_N`], the floating-point bound above.
pub fn prove_psd(lmi: &LmiAtPoint<'_>) -> PsdProof {
    if lmi.n() <= EXACT_MAX_N {
        prove_exact(lmi)
    } else {
        prove_float(lmi)
    }
}

/// Convenience for tests and callers with a numeric matrix: `A ⪰ 0` for a dense
/// symmetric row-major `n x n` matrix of `f64`s, by the given method.
pub fn prove_dense(n: usize, a: &[f64], method: ProofMethod) -> PsdProof {
    let matrix = AffineMatrix {
        rows: n,
        cols: n,
        entries: a.iter().map(|&v| LinExpr::constant(v)).collect(),
    };
    let lmi = LmiAtPoint {
        matrix: &matrix,
        sign: 1.0,
        x: &[],
        exact: None,
        shift: None,
    };
    match method {
        ProofMethod::Exact => prove_exact(&lmi),
        ProofMethod::FloatBound => prove_float(&lmi),
    }
}

/// True when `d` is negative (for callers that compare exact values).
pub fn is_negative(d: &Dyadic) -> bool {
    d.m.is_negative()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dyadic_decoding_is_exact() {
        for x in [1.0, -0.75, 1e-11, 1e10, f64::MIN_POSITIVE / 8.0, 3.0e300] {
            let (m, e) = decode(x).unwrap();
            assert_eq!(ldexp(m as f64, e), x);
        }
        // 0.1 + 0.2 is not 0.3 in binary: the exact sum of the two doubles minus the
        // double 0.3 is 2^-54 + 2^-56 ... (nonzero), while 0.5 + 0.25 − 0.75 is 0.
        let mut s = ExactSum::new();
        s.add(0.1);
        s.add(0.2);
        s.add(-0.3);
        assert!(!s.finish().is_zero());
        let mut s = ExactSum::new();
        s.add(0.5);
        s.add(0.25);
        s.add(-0.75);
        assert!(s.finish().is_zero());
    }

    #[test]
    fn exact_products_do_not_round() {
        // (1 + 2^-52)² = 1 + 2^-51 + 2^-104 exactly; in f64 the 2^-104 is lost.
        let a = 1.0 + f64::EPSILON;
        let mut s = ExactSum::new();
        s.add_product(a, a);
        s.add(-(a * a));
        let d = s.finish();
        assert_eq!(d.to_f64(), ldexp(1.0, -104));
    }

    // Expected outcomes below are hand facts about the exact binary numbers, not
    // program output: determinants and leading minors computed on paper.

    fn proved(p: &PsdProof) -> Option<bool> {
        match p.outcome {
            ProofOutcome::Proved { definite } => Some(definite),
            _ => None,
        }
    }

    #[test]
    fn hilbert_matrix_is_proved_definite_by_both_methods() {
        // The rounded Hilbert matrix of order 8 is positive definite: its smallest
        // eigenvalue (1.1e-10) is far above the rounding of its entries (1e-17).
        let n = 8;
        let h: Vec<f64> = (0..n * n)
            .map(|k| 1.0 / ((k / n + k % n + 1) as f64))
            .collect();
        assert_eq!(proved(&prove_dense(n, &h, ProofMethod::Exact)), Some(true));
        assert_eq!(
            proved(&prove_dense(n, &h, ProofMethod::FloatBound)),
            Some(true)
        );
    }

    #[test]
    fn singular_and_indefinite_matrices() {
        // [1 1; 1 1]: PSD with an exact zero eigenvalue; only the exact method can say so.
        let a = [1.0, 1.0, 1.0, 1.0];
        assert_eq!(proved(&prove_dense(2, &a, ProofMethod::Exact)), Some(false));
        assert_eq!(
            prove_dense(2, &a, ProofMethod::FloatBound).outcome,
            ProofOutcome::Inconclusive
        );
        // [1 2; 2 1]: eigenvalues 3 and −1.
        let b = [1.0, 2.0, 2.0, 1.0];
        assert_eq!(
            prove_dense(2, &b, ProofMethod::Exact).outcome,
            ProofOutcome::Disproved
        );
        assert!(!prove_dense(2, &b, ProofMethod::FloatBound).proved());
    }

    #[test]
    fn decides_at_the_last_bit() {
        // det [1 1; 1 1+2^-52] = 2^-52 > 0: definite. det [1 1; 1 1-2^-53] = -2^-53 < 0.
        let e = f64::EPSILON;
        let up = [1.0, 1.0, 1.0, 1.0 + e];
        assert_eq!(proved(&prove_dense(2, &up, ProofMethod::Exact)), Some(true));
        let down = [1.0, 1.0, 1.0, 1.0 - e / 2.0];
        assert_eq!(
            prove_dense(2, &down, ProofMethod::Exact).outcome,
            ProofOutcome::Disproved
        );
    }

    #[test]
    fn affine_matrix_with_margin_shift() {
        // M(x) = [x0, 1; 1, x1] at x = (1, 1) is singular PSD; with the margin
        // shift μ·D, μ = 2^-30, D = I it is M − μI with determinant −2μ + μ² < 0.
        let matrix = AffineMatrix {
            rows: 2,
            cols: 2,
            entries: vec![
                LinExpr {
                    constant: 0.0,
                    terms: vec![(0, 1.0)],
                },
                LinExpr::constant(1.0),
                LinExpr::constant(1.0),
                LinExpr {
                    constant: 0.0,
                    terms: vec![(1, 1.0)],
                },
            ],
        };
        let x = [1.0, 1.0];
        let d = [1.0, 1.0];
        let lmi = |shift| LmiAtPoint {
            matrix: &matrix,
            sign: 1.0,
            x: &x,
            exact: None,
            shift,
        };
        assert_eq!(proved(&prove_exact(&lmi(None))), Some(false));
        let mu = 2f64.powi(-30);
        assert_eq!(
            prove_exact(&lmi(Some((mu, &d)))).outcome,
            ProofOutcome::Disproved
        );
        // Negated (sign −1): −M ⪰ 0 is false.
        let neg = LmiAtPoint {
            matrix: &matrix,
            sign: -1.0,
            x: &x,
            exact: None,
            shift: None,
        };
        assert_eq!(prove_exact(&neg).outcome, ProofOutcome::Disproved);
        // The exact residual of M(x) − M(x) is zero; 0.1 + 0.2 − 0.3 is not.
        let eq = AffineMatrix {
            rows: 1,
            cols: 1,
            entries: vec![LinExpr {
                constant: -0.3,
                terms: vec![(0, 0.1), (1, 0.2)],
            }],
        };
        let r = exact_residual(&eq, &x, None).unwrap();
        assert!(!r.exact_zero);
        // By hand: the doubles are 0.1 + 2^-54·0.4, 0.2 + 2^-53·0.4, 0.3 − 2^-54·0.4
        // (to the printed digits); their exact sum is 2^-55, while f64 evaluation
        // gives twice that (0.1 + 0.2 rounds up to 0.30000000000000004).
        assert_eq!(r.residuals[0], 2f64.powi(-55));
        assert_eq!(0.1 + 0.2 - 0.3, 2f64.powi(-54));
    }
}
