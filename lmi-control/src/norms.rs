//! norms: frequency responses and the H∞ norm (Hamiltonian iteration with
//! balancing), Lyapunov equations, the controllability Gramian and the H2 norm of
//! a state-space system in original coordinates.

use faer::linalg::solvers::{DenseSolveCore, Solve};
use faer::{Mat, c64};

use crate::eigen::eig_faer;
use crate::matrix::{
    Matrix, NumError, from_faer, require_finite, require_shape, require_square, shape_str, to_faer,
};

/// Shape checks for a state-space system (A, B, C, D) or (A, B, C) when `d` is
/// `None`; returns (n, nu, ny).
fn check_system(
    a: &Matrix,
    b: &Matrix,
    c: &Matrix,
    d: Option<&Matrix>,
) -> Result<(usize, usize, usize), NumError> {
    let n = require_square(a, "A")?;
    if b.rows != n {
        return Err(NumError::Shape {
            what: "B".into(),
            expected: format!("{n} rows (as A)"),
            found: shape_str(b.rows, b.cols),
        });
    }
    if c.cols != n {
        return Err(NumError::Shape {
            what: "C".into(),
            expected: format!("{n} columns (as A)"),
            found: shape_str(c.rows, c.cols),
        });
    }
    let (nu, ny) = (b.cols, c.rows);
    require_finite(a, "A")?;
    require_finite(b, "B")?;
    require_finite(c, "C")?;
    if let Some(d) = d {
        require_shape(d, ny, nu, "D")?;
        require_finite(d, "D")?;
    }
    Ok((n, nu, ny))
}

fn require_hurwitz(a: &Mat<f64>) -> Result<Vec<(f64, f64)>, NumError> {
    let ev = eig_faer(a, "A")?;
    let abscissa = ev.iter().fold(f64::NEG_INFINITY, |m, e| m.max(e.0));
    // A pole on the axis (or right of it) makes both norms infinite.
    if abscissa >= 0.0 {
        return Err(NumError::NotHurwitz {
            spectral_abscissa: abscissa,
        });
    }
    Ok(ev)
}

/// Frequency response G(jω) = C (jωI − A)⁻¹ B + D of a real system, complex.
fn freq_response_faer(
    a: &Mat<f64>,
    b: &Mat<f64>,
    c: &Mat<f64>,
    d: &Mat<f64>,
    omega: f64,
) -> Result<Mat<c64>, NumError> {
    let n = a.nrows();
    let (ny, nu) = (d.nrows(), d.ncols());
    let dc = Mat::<c64>::from_fn(ny, nu, |i, j| c64::new(d[(i, j)], 0.0));
    if n == 0 {
        return Ok(dc);
    }
    let m = Mat::<c64>::from_fn(n, n, |i, j| {
        c64::new(-a[(i, j)], if i == j { omega } else { 0.0 })
    });
    let bc = Mat::<c64>::from_fn(n, nu, |i, j| c64::new(b[(i, j)], 0.0));
    let cc = Mat::<c64>::from_fn(ny, n, |i, j| c64::new(c[(i, j)], 0.0));
    let x = m.partial_piv_lu().solve(&bc);
    let g = &cc * &x + &dc;
    for j in 0..nu {
        for i in 0..ny {
            let z = g[(i, j)];
            if !(z.re.is_finite() && z.im.is_finite()) {
                return Err(NumError::Singular {
                    what: format!("jωI − A at ω = {omega:e}"),
                    sigma_min: 0.0,
                    sigma_max: f64::NAN,
                });
            }
        }
    }
    Ok(g)
}

fn sigma_max_faer(
    a: &Mat<f64>,
    b: &Mat<f64>,
    c: &Mat<f64>,
    d: &Mat<f64>,
    omega: f64,
) -> Result<f64, NumError> {
    if d.nrows() == 0 || d.ncols() == 0 {
        return Ok(0.0);
    }
    let g = freq_response_faer(a, b, c, d, omega)?;
    let s = g.singular_values().map_err(|_| NumError::Decomposition {
        what: format!("G(jω) at ω = {omega:e}"),
    })?;
    Ok(s[0])
}

/// The frequency response G(jω) = C (jωI − A)⁻¹ B + D as (real part, imaginary
/// part), each ny x nu. A need not be Hurwitz; jωI − A must be invertible.
pub fn freq_response(
    a: &Matrix,
    b: &Matrix,
    c: &Matrix,
    d: &Matrix,
    omega: f64,
) -> Result<(Matrix, Matrix), NumError> {
    check_system(a, b, c, Some(d))?;
    let g = freq_response_faer(&to_faer(a), &to_faer(b), &to_faer(c), &to_faer(d), omega)?;
    let re = Mat::<f64>::from_fn(g.nrows(), g.ncols(), |i, j| g[(i, j)].re);
    let im = Mat::<f64>::from_fn(g.nrows(), g.ncols(), |i, j| g[(i, j)].im);
    Ok((from_faer(re.as_ref()), from_faer(im.as_ref())))
}

/// Largest singular value of G(jω) (0 when G has no inputs or no outputs).
pub fn sigma_max_at(
    a: &Matrix,
    b: &Matrix,
    c: &Matrix,
    d: &Matrix,
    omega: f64,
) -> Result<f64, NumError> {
    check_system(a, b, c, Some(d))?;
    sigma_max_faer(&to_faer(a), &to_faer(b), &to_faer(c), &to_faer(d), omega)
}

/// The result of [`hinf_norm`].
#[derive(Clone, Debug, PartialEq)]
pub struct HinfNorm {
    /// ‖G‖∞: the largest σ_max(G(jω)) found, a value attained at `peak_frequency`,
    /// hence a lower bound, within relative 1e-10 of the norm (see `upper_bound`).
    pub value: f64,
    /// ω (rad/s, ≥ 0) where `value` is attained; `f64::INFINITY` when the supremum
    /// is σ_max(D), approached as ω → ∞.
    pub peak_frequency: f64,
    /// A γ > `value` at which the Hamiltonian H(γ) has no imaginary-axis
    /// eigenvalue, so ‖G‖∞ < γ: `value ≤ ‖G‖∞ < upper_bound`.
    pub upper_bound: f64,
    /// Hamiltonian eigenvalue problems solved in the iteration (the final check
    /// not counted).
    pub iterations: usize,
    pub method: &'static str,
}

/// The relative gap at which the H∞ iteration stops: it tests γ = (1 + HINF_REL_TOL)·γ_lb.
pub const HINF_REL_TOL: f64 = 1e-10;
/// The relative margins of the final Hamiltonian check in [`hinf_norm`], tightest
/// first.
pub const HINF_CHECK_LEVELS: [f64; 3] = [1e-8, 1e-7, 1e-6];
/// An eigenvalue λ of H(γ) counts as imaginary when
/// |Re λ| ≤ IMAG_REL_TOL·|λ| + IMAG_ABS_TOL·‖H‖_F.
pub const IMAG_REL_TOL: f64 = 1e-8;
pub const IMAG_ABS_TOL: f64 = 1e-13;
const HINF_MAX_ITER: usize = 100;

/// The Hamiltonian of Bruinsma & Steinbuch (1990), Eq. (3), for γ > σ_max(D):
///
/// ```text
/// R = DᵀD − γ²I,  S = DDᵀ − γ²I,  F = A − B R⁻¹ Dᵀ C,
/// H(γ) = [ F            −γ B R⁻¹ Bᵀ ]
///        [ γ Cᵀ S⁻¹ C   −Fᵀ         ]
/// ```
///
/// γ is a singular value of G(jω) iff jω is an eigenvalue of H(γ) (Boyd,
/// Balakrishnan & Kabamba 1989, Thm. 1; for D = 0 this is
/// `[A, BBᵀ/γ; −CᵀC/γ, −Aᵀ]`). The off-diagonal blocks are symmetrized so the
/// matrix is exactly Hamiltonian in floating point.
fn hamiltonian(
    a: &Mat<f64>,
    b: &Mat<f64>,
    c: &Mat<f64>,
    d: &Mat<f64>,
    gamma: f64,
) -> Result<Mat<f64>, NumError> {
    let n = a.nrows();
    let (ny, nu) = (d.nrows(), d.ncols());
    let g2 = gamma * gamma;
    let dt = d.transpose().to_owned();
    let mut r = &dt * d;
    for i in 0..nu {
        r[(i, i)] -= g2;
    }
    let mut s = d * &dt;
    for i in 0..ny {
        s[(i, i)] -= g2;
    }
    let lu_r = r.partial_piv_lu();
    let rinv_dtc = lu_r.solve(&dt * c);
    let rinv_bt = lu_r.solve(b.transpose().to_owned());
    let sinv_c = s.partial_piv_lu().solve(c);
    let f = a - b * &rinv_dtc;
    let h12 = b * &rinv_bt;
    let h21 = c.transpose() * &sinv_c;
    let mut h = Mat::<f64>::zeros(2 * n, 2 * n);
    for i in 0..n {
        for j in 0..n {
            h[(i, j)] = f[(i, j)];
            h[(n + i, n + j)] = -f[(j, i)];
            h[(i, n + j)] = -gamma * 0.5 * (h12[(i, j)] + h12[(j, i)]);
            h[(n + i, j)] = gamma * 0.5 * (h21[(i, j)] + h21[(j, i)]);
        }
    }
    for j in 0..2 * n {
        for i in 0..2 * n {
            if !h[(i, j)].is_finite() {
                return Err(NumError::Singular {
                    what: format!("DᵀD − γ²I or DDᵀ − γ²I at γ = {gamma:e}"),
                    sigma_min: 0.0,
                    sigma_max: g2,
                });
            }
        }
    }
    Ok(h)
}

/// Imaginary parts of the eigenvalues of H counted as imaginary-axis eigenvalues,
/// sorted ascending (both signs: the set is symmetric about 0).
fn imaginary_frequencies(h: &Mat<f64>) -> Result<Vec<f64>, NumError> {
    let mut fro = 0.0;
    for j in 0..h.ncols() {
        for i in 0..h.nrows() {
            fro += h[(i, j)] * h[(i, j)];
        }
    }
    let fro = f64::sqrt(fro);
    let ev = eig_faer(h, "the Hamiltonian H(γ)")?;
    let mut w: Vec<f64> = ev
        .iter()
        .filter(|(re, im)| re.abs() <= IMAG_REL_TOL * re.hypot(*im) + IMAG_ABS_TOL * fro)
        .map(|&(_, im)| im)
        .collect();
    w.sort_by(f64::total_cmp);
    Ok(w)
}

/// Diagonal similarity balancing of A (Parlett & Reinsch 1969, as LAPACK's dgebal
/// without permutation): T = diag(2^kᵢ) with T⁻¹AT having rows and columns of similar
/// norms. Applied as (T⁻¹AT, T⁻¹B, CT) it leaves the transfer function unchanged and
/// makes the eigenvalues of stiff closed loops (controller poles at -1e7 beside
/// plant poles at -1) accurate enough for the imaginary-axis test of [`hinf_norm`].
fn balance(a: &Mat<f64>, b: &Mat<f64>, c: &Mat<f64>) -> (Mat<f64>, Mat<f64>, Mat<f64>) {
    let n = a.nrows();
    let mut a = a.clone();
    let mut t = vec![1.0f64; n];
    for _ in 0..100 {
        let mut converged = true;
        for i in 0..n {
            let (mut rn, mut cn) = (0.0f64, 0.0f64);
            for j in 0..n {
                if j != i {
                    cn += a[(j, i)].abs();
                    rn += a[(i, j)].abs();
                }
            }
            if rn == 0.0 || cn == 0.0 {
                continue;
            }
            let mut f = 1.0;
            let (mut cs, mut rs) = (cn, rn);
            while cs < rs / 2.0 {
                cs *= 2.0;
                rs /= 2.0;
                f *= 2.0;
            }
            while cs >= rs * 2.0 {
                cs /= 2.0;
                rs *= 2.0;
                f /= 2.0;
            }
            if (cs + rs) < 0.95 * (cn + rn) {
                converged = false;
                t[i] *= f;
                for j in 0..n {
                    a[(i, j)] /= f;
                    a[(j, i)] *= f;
                }
            }
        }
        if converged {
            break;
        }
    }
    let bb = Mat::<f64>::from_fn(b.nrows(), b.ncols(), |i, j| b[(i, j)] / t[i]);
    let cc = Mat::<f64>::from_fn(c.nrows(), c.ncols(), |i, j| c[(i, j)] * t[j]);
    (a, bb, cc)
}

/// Keeps the detected imaginary-axis frequencies at which γ really is a singular value
/// of G(jω) (to relative 1e-6): jω is an eigenvalue of H(γ) exactly when it is, so a
/// detection without such a singular value is a rounding artefact of the eigenvalue
/// test (seen on stiff closed loops).
fn confirmed_frequencies(
    a: &Mat<f64>,
    b: &Mat<f64>,
    c: &Mat<f64>,
    d: &Mat<f64>,
    gamma: f64,
    w: Vec<f64>,
) -> Result<Vec<f64>, NumError> {
    let mut out = Vec::new();
    for x in w {
        let g = freq_response_faer(a, b, c, d, x.abs())?;
        let s = g.singular_values().map_err(|_| NumError::Decomposition {
            what: format!("G(jω) at ω = {x:e}"),
        })?;
        if s.iter().any(|&si| (si - gamma).abs() <= 1e-6 * gamma) {
            out.push(x);
        }
    }
    Ok(out)
}

/// The H∞ norm ‖G‖∞ = sup_ω σ_max(G(jω)) of G(s) = C (sI − A)⁻¹ B + D, A Hurwitz.
///
/// Method: the two-step iteration of Bruinsma & Steinbuch (1990), "A fast algorithm
/// to compute the H∞-norm of a transfer function matrix" (Systems & Control Letters
/// 14), a quadratically convergent refinement of Boyd, Balakrishnan & Kabamba (1989):
/// 1. Lower bound γ_lb = max of σ_max(D) (ω = ∞), σ_max(G(0)) and σ_max(G(jω)) at
///    ω = |Im λᵢ| and ω = |λᵢ| for every pole λᵢ.
/// 2. γ = (1 + 1e-10)·γ_lb; compute the eigenvalues of the Hamiltonian H(γ) (see the
///    formula below). If none is on the imaginary axis (relative test
///    |Re λ| ≤ 1e-8·|λ| + 1e-13·‖H‖_F), ‖G‖∞ < γ: stop. Otherwise its imaginary
///    eigenvalues jω₁ < … < jω_k bound the frequency intervals where some singular
///    value exceeds γ; set γ_lb to the largest σ_max(G(jω)) over the ωᵢ and the
///    midpoints (ωᵢ + ωᵢ₊₁)/2, and repeat.
/// 3. Confirm: H(γ_lb·(1 + ε)) has no imaginary eigenvalue for ε = 1e-8, else 1e-7,
///    else 1e-6 (else [`NumError::HinfUnconfirmed`]); the certified upper bound
///    γ_lb·(1 + ε) is reported with the norm.
///
/// The system is first balanced by a diagonal similarity (see `balance`), and an
/// eigenvalue detected on the axis at jω counts only when γ is a singular value of
/// G(jω) to relative 1e-6 (see `confirmed_frequencies`): both guard the test against
/// the rounding errors of stiff closed loops.
///
/// ```text
/// R = DᵀD − γ²I,  S = DDᵀ − γ²I,
/// H(γ) = [ A − B R⁻¹ Dᵀ C     −γ B R⁻¹ Bᵀ           ]
///        [ γ Cᵀ S⁻¹ C         −(A − B R⁻¹ Dᵀ C)ᵀ    ]
/// ```
///
/// σ_max(G(jω)) is computed in complex arithmetic (faer `c64`): an LU solve of
/// (jωI − A) X = B, then the singular values of C X + D.
///
/// Errors: shapes, non-finite data, [`NumError::NotHurwitz`] when some pole has
/// Re λ ≥ 0 (the norm is then infinite), failed decompositions, and the final check.
/// Limitation: a pole pair with damping below about 1e-8 cannot be told apart from
/// the imaginary axis by the eigenvalue test. Cost: O(n³) per iteration (a 2n x 2n
/// nonsymmetric eigenvalue problem); typically 3-6 iterations.
pub fn hinf_norm(a: &Matrix, b: &Matrix, c: &Matrix, d: &Matrix) -> Result<HinfNorm, NumError> {
    let (_, nu, ny) = check_system(a, b, c, Some(d))?;
    const METHOD: &str = "Bruinsma-Steinbuch two-step Hamiltonian iteration";
    let (af, bf, cf, df) = (to_faer(a), to_faer(b), to_faer(c), to_faer(d));
    let poles = require_hurwitz(&af)?;
    let (af, bf, cf) = balance(&af, &bf, &cf);
    if nu == 0 || ny == 0 {
        return Ok(HinfNorm {
            value: 0.0,
            peak_frequency: 0.0,
            upper_bound: 0.0,
            iterations: 0,
            method: METHOD,
        });
    }
    let sigma = |w: f64| sigma_max_faer(&af, &bf, &cf, &df, w);

    // Step 1: the lower bound. σ_max(D) is the value at ω = ∞.
    let mut lb = sigma_max_faer(
        &Mat::zeros(0, 0),
        &Mat::zeros(0, nu),
        &Mat::zeros(ny, 0),
        &df,
        0.0,
    )?;
    let mut peak = f64::INFINITY;
    let mut cand: Vec<f64> = vec![0.0];
    for &(re, im) in &poles {
        cand.push(im.abs());
        cand.push(re.hypot(im));
    }
    cand.sort_by(f64::total_cmp);
    cand.dedup();
    for &w in &cand {
        let s = sigma(w)?;
        if s > lb {
            lb = s;
            peak = w;
        }
    }
    if poles.is_empty() {
        // A static gain: every frequency attains σ_max(D).
        peak = 0.0;
    }
    if lb == 0.0 {
        // G vanishes at every sampled frequency: B or C is zero in practice.
        return Ok(HinfNorm {
            value: 0.0,
            peak_frequency: 0.0,
            upper_bound: 0.0,
            iterations: 0,
            method: METHOD,
        });
    }

    // Step 2: the two-step iteration.
    let mut upper = f64::INFINITY;
    let mut iterations = 0;
    loop {
        if iterations >= HINF_MAX_ITER {
            return Err(NumError::NoConvergence {
                what: "the H-infinity iteration".into(),
                iterations,
            });
        }
        iterations += 1;
        let gamma = lb * (1.0 + HINF_REL_TOL);
        let w = imaginary_frequencies(&hamiltonian(&af, &bf, &cf, &df, gamma)?)?;
        let w = confirmed_frequencies(&af, &bf, &cf, &df, gamma, w)?;
        if w.is_empty() {
            upper = gamma;
            break;
        }
        // The endpoints themselves have σ_max ≥ γ in exact arithmetic, so the
        // bound grows by at least the tolerance unless the detection was spurious.
        let mut pts: Vec<f64> = w.iter().map(|x| x.abs()).collect();
        pts.extend(w.windows(2).map(|p| (0.5 * (p[0] + p[1])).abs()));
        pts.sort_by(f64::total_cmp);
        pts.dedup();
        let mut best = f64::NEG_INFINITY;
        let mut best_w = 0.0;
        for &x in &pts {
            let s = sigma(x)?;
            if s > best {
                best = s;
                best_w = x;
            }
        }
        if best > lb {
            lb = best;
            peak = best_w;
        }
        if best < gamma {
            // The eigenvalue test and the frequency evaluation disagree at this
            // precision: the final check decides.
            break;
        }
    }

    // Step 3: the certificate, at γ_lb·(1 + 1e-8), else at the looser levels of
    // HINF_CHECK_LEVELS (on stiff closed loops the Hamiltonian's eigenvalues near the
    // axis carry rounding errors above 1e-8 relative; the upper bound then says how
    // tight the certificate is).
    let mut gamma_c = f64::NAN;
    for rel in HINF_CHECK_LEVELS {
        let g = lb * (1.0 + rel);
        let detected = imaginary_frequencies(&hamiltonian(&af, &bf, &cf, &df, g)?)?;
        if confirmed_frequencies(&af, &bf, &cf, &df, g, detected)?.is_empty() {
            gamma_c = g;
            break;
        }
    }
    if gamma_c.is_nan() {
        return Err(NumError::HinfUnconfirmed {
            value: lb,
            gamma: lb * (1.0 + HINF_CHECK_LEVELS[HINF_CHECK_LEVELS.len() - 1]),
        });
    }
    Ok(HinfNorm {
        value: lb,
        peak_frequency: peak,
        upper_bound: upper.min(gamma_c),
        iterations,
        method: METHOD,
    })
}

/// The largest state dimension for which [`lyapunov`] uses the Kronecker form.
pub const LYAP_KRONECKER_MAX: usize = 40;
const SIGN_MAX_ITER: usize = 100;

/// Solves A X + X Aᵀ + Q = 0 for X (A Hurwitz, Q symmetric); X is symmetrized.
///
/// n ≤ [`LYAP_KRONECKER_MAX`] (40): the Kronecker form (I ⊗ A + A ⊗ I) vec(X) =
/// −vec(Q), an n² x n² dense LU (cost ⅔n⁶ flops, 2.7e9 and 20 MB at n = 40).
/// Larger n: the matrix sign function iteration with determinant scaling (Roberts
/// 1971; Benner & Quintana-Ortí 1999): A₀ = A, Q₀ = Q,
/// A_{k+1} = (c A_k + (c A_k)⁻¹)/2, Q_{k+1} = (c Q_k + A_k⁻¹ Q_k A_k⁻ᵀ / c)/2,
/// c = |det A_k|^{−1/n}; A_k → −I and X = lim Q_k / 2 (O(n³) per step, ~10 steps).
pub fn lyapunov(a: &Matrix, q: &Matrix) -> Result<Matrix, NumError> {
    let n = require_square(a, "A")?;
    require_shape(q, n, n, "Q")?;
    require_finite(a, "A")?;
    require_finite(q, "Q")?;
    require_hurwitz(&to_faer(a))?;
    let x = if n <= LYAP_KRONECKER_MAX {
        lyap_kronecker(a, q)
    } else {
        lyap_sign(a, q)?
    };
    require_finite(&x, "the Lyapunov solution")?;
    Ok(x.symmetric_part()?)
}

pub(crate) fn lyap_kronecker(a: &Matrix, q: &Matrix) -> Matrix {
    let n = a.rows;
    let nn = n * n;
    // Unknown X[i, j] sits at i*n + j; equation (i, j) reads
    // Σ_l A[i,l] X[l,j] + Σ_l X[i,l] A[j,l] = −Q[i,j].
    let mut k = Mat::<f64>::zeros(nn, nn);
    for i in 0..n {
        for j in 0..n {
            let row = i * n + j;
            for l in 0..n {
                k[(row, l * n + j)] += a.get(i, l);
                k[(row, i * n + l)] += a.get(j, l);
            }
        }
    }
    let rhs = Mat::<f64>::from_fn(nn, 1, |r, _| -q.data[r]);
    let x = k.partial_piv_lu().solve(&rhs);
    Matrix::new(n, n, (0..nn).map(|r| x[(r, 0)]).collect()).expect("n*n entries")
}

pub(crate) fn lyap_sign(a: &Matrix, q: &Matrix) -> Result<Matrix, NumError> {
    let n = a.rows;
    let mut ak = to_faer(a);
    let mut qk = to_faer(q);
    let id = Mat::<f64>::identity(n, n);
    let mut scaled = true;
    for _ in 0..SIGN_MAX_ITER {
        let lu = ak.partial_piv_lu();
        let inv = lu.inverse();
        // Scale while far from convergence; unscaled steps near the end keep the
        // quadratic convergence clean.
        let dist = (&ak + &id).norm_l2();
        let c = if scaled && dist > 1e-2 {
            let u = lu.U();
            let logdet: f64 = (0..n).map(|i| u[(i, i)].abs().ln()).sum();
            (-logdet / n as f64).exp()
        } else {
            scaled = false;
            1.0
        };
        let next_a = 0.5 * (c * &ak + (1.0 / c) * &inv);
        let next_q = 0.5 * (c * &qk + (1.0 / c) * (&inv * &qk * inv.transpose()));
        let change = (&next_a - &ak).norm_l2();
        let size = next_a.norm_l2();
        ak = next_a;
        qk = next_q;
        if !size.is_finite() {
            break;
        }
        if change <= 1e-13 * size && !scaled {
            let x = 0.5 * &qk;
            return Ok(from_faer(x.as_ref()));
        }
        if change <= 1e-10 * size {
            scaled = false;
        }
    }
    Err(NumError::NoConvergence {
        what: "the matrix sign function iteration for the Lyapunov equation".into(),
        iterations: SIGN_MAX_ITER,
    })
}

/// The controllability Gramian W of (A, B): A W + W Aᵀ + B Bᵀ = 0 (A Hurwitz).
pub fn controllability_gramian(a: &Matrix, b: &Matrix) -> Result<Matrix, NumError> {
    let n = require_square(a, "A")?;
    if b.rows != n {
        return Err(NumError::Shape {
            what: "B".into(),
            expected: format!("{n} rows (as A)"),
            found: shape_str(b.rows, b.cols),
        });
    }
    require_finite(b, "B")?;
    lyapunov(a, &b.matmul(&b.transpose())?)
}

/// The H2 norm of the strictly proper G(s) = C (sI − A)⁻¹ B, A Hurwitz:
/// ‖G‖₂² = tr(C W Cᵀ) with W the controllability Gramian ([`controllability_gramian`],
/// [`lyapunov`] for the method and its cost). A nonzero feedthrough D would make the
/// norm infinite, which is why this function takes none.
pub fn h2_norm(a: &Matrix, b: &Matrix, c: &Matrix) -> Result<f64, NumError> {
    check_system(a, b, c, None)?;
    let w = controllability_gramian(a, b)?;
    let cwct = c.matmul(&w)?.matmul(&c.transpose())?;
    let tr: f64 = (0..cwct.rows).map(|i| cwct.get(i, i)).sum();
    // The trace of a PSD matrix is ≥ 0; a tiny negative value is rounding.
    Ok(tr.max(0.0).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eigen::spectral_abscissa;

    use lmi_testkit::{Random, XorShift as Rng};

    /// Matrices of uniform [-1, 1) entries from the shared generator.
    trait Draw {
        fn mat(&mut self, r: usize, c: usize) -> Matrix;
    }

    impl Draw for Rng {
        fn mat(&mut self, r: usize, c: usize) -> Matrix {
            Matrix::new(r, c, (0..r * c).map(|_| self.uniform()).collect()).unwrap()
        }
    }

    /// A random Hurwitz matrix: a random matrix shifted left of its spectral abscissa.
    fn stable(rng: &mut Rng, n: usize) -> Matrix {
        let a = rng.mat(n, n);
        let s = spectral_abscissa(&a).unwrap();
        a.sub(&Matrix::eye(n).scale(s + 0.5)).unwrap()
    }

    #[test]
    fn kronecker_and_sign_function_agree() {
        // Two different algorithms for the same Lyapunov equation, and the residual.
        let mut rng = Rng(0x9e3779b97f4a7c15);
        for &n in &[3usize, 12, 30] {
            let a = stable(&mut rng, n);
            let b = rng.mat(n, 2);
            let q = b.matmul(&b.transpose()).unwrap();
            let x1 = lyap_kronecker(&a, &q);
            let x2 = lyap_sign(&a, &q).unwrap();
            let diff = x1.sub(&x2).unwrap().max_abs();
            assert!(diff <= 1e-9 * x1.max_abs(), "n={n} diff={diff}");
            let res = a
                .matmul(&x1)
                .unwrap()
                .add(&x1.matmul(&a.transpose()).unwrap())
                .unwrap()
                .add(&q)
                .unwrap();
            assert!(res.max_abs() <= 1e-10 * q.max_abs().max(1.0), "n={n}");
        }
    }

    #[test]
    fn hamiltonian_scalar_matches_hand_formula() {
        // G = 1/(s + a): H(γ) = [−a, 1/γ; −1/γ, a], eigenvalues ±sqrt(a² − 1/γ²).
        let a = Mat::from_fn(1, 1, |_, _| -2.0);
        let one = Mat::from_fn(1, 1, |_, _| 1.0);
        let zero = Mat::<f64>::zeros(1, 1);
        let h = hamiltonian(&a, &one, &one, &zero, 0.25).unwrap();
        assert!((h[(0, 0)] + 2.0).abs() < 1e-15);
        assert!((h[(0, 1)] - 4.0).abs() < 1e-15);
        assert!((h[(1, 0)] + 4.0).abs() < 1e-15);
        assert!((h[(1, 1)] - 2.0).abs() < 1e-15);
        // γ = 0.25 < 1/a = 0.5: imaginary pair ±j·sqrt(16 − 4).
        let w = imaginary_frequencies(&h).unwrap();
        assert_eq!(w.len(), 2);
        assert!((w[1] - 12f64.sqrt()).abs() < 1e-12);
        let h = hamiltonian(&a, &one, &one, &zero, 0.6).unwrap();
        assert!(imaginary_frequencies(&h).unwrap().is_empty());
    }
}
