//! synthesis: controller recovery from the solved change-of-variables matrices.
//!
//! Stage: after `retrieve`, for each `synth` declaration. Input: the plant matrices
//! and the solved variables as dense row-major [`Matrix`] values: (P, Q, Â, B̂, Ĉ, D̂)
//! for full-order output feedback (Scherer, Gahinet & Chilali 1997; the paper's Eq.
//! (35)-(37)), (Y, W) for state feedback in X-form, (p, w) for a scalar gain.
//! Output: the controller in original coordinates, the Lyapunov matrix P̃, the
//! closed-loop matrices of a channel, and a conditioning report that says how much
//! accuracy the inversion may have cost. Invariants: inverses are applied through
//! the factors of an SVD or a Cholesky factorization, never formed explicitly; a
//! singular factor (I − PQ, Y) is an error, never a panic.

use std::fmt;

use faer::Side;
use faer::linalg::solvers::Solve;

use crate::eigen::min_eig_sym;
use crate::matrix::{
    Matrix, NumError, cond, cond_from_sv, from_faer, require_finite, require_shape, require_square,
    singular_values, to_faer,
};

/// The plant of an output-feedback design, ẋ = A x + B u + …, y = C x + …
/// (A n x n, B n x nu, C ny x n).
#[derive(Clone, Debug, PartialEq)]
pub struct Plant {
    pub a: Matrix,
    pub b: Matrix,
    pub c: Matrix,
}

/// The variables of the linearizing change of variables, Eq. (35)-(37):
/// P, Q (n x n symmetric), Â = `ah` (n x n), B̂ = `bh` (n x ny), Ĉ = `ch` (nu x n),
/// D̂ = `dh` (nu x ny).
#[derive(Clone, Debug, PartialEq)]
pub struct OutfbVariables {
    pub p: Matrix,
    pub q: Matrix,
    pub ah: Matrix,
    pub bh: Matrix,
    pub ch: Matrix,
    pub dh: Matrix,
}

/// A full-order LTI controller, Eq. (19): ẋc = Ac xc + Bc y, u = Cc xc + Dc y.
#[derive(Clone, Debug, PartialEq)]
pub struct Controller {
    pub ac: Matrix,
    pub bc: Matrix,
    pub cc: Matrix,
    pub dc: Matrix,
}

/// cond(I − PQ) above this is reported as ill-conditioned by [`FactorReport`].
pub const ILL_CONDITIONED: f64 = 1e8;

/// How well conditioned the factorization I − PQ = M Nᵀ of Eq. (36) was.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FactorReport {
    /// The largest and smallest singular values of I − PQ.
    pub sigma_max: f64,
    pub sigma_min: f64,
    /// 2-norm condition numbers; with the balanced factors cond(M) = cond(N) =
    /// cond(I − PQ)^½ in exact arithmetic.
    pub cond_i_minus_pq: f64,
    pub cond_m: f64,
    pub cond_n: f64,
}

impl FactorReport {
    /// True when cond(I − PQ) > [`ILL_CONDITIONED`]: the controller matrices may
    /// carry few correct digits (P is close to Q⁻¹ in some direction).
    pub fn ill_conditioned(&self) -> bool {
        // A NaN condition number counts as ill-conditioned.
        self.cond_i_minus_pq > ILL_CONDITIONED || self.cond_i_minus_pq.is_nan()
    }
}

impl fmt::Display for FactorReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "I - PQ = M N': sigma_min = {:.3e}, sigma_max = {:.3e}, cond(I - PQ) = {:.3e}, cond(M) = {:.3e}, cond(N) = {:.3e}",
            self.sigma_min, self.sigma_max, self.cond_i_minus_pq, self.cond_m, self.cond_n
        )?;
        if self.ill_conditioned() {
            write!(
                f,
                "; ill-conditioned: P is close to inv(Q), the controller may have lost about {:.0} digits",
                self.cond_i_minus_pq.log10()
            )?;
        }
        Ok(())
    }
}

/// The result of [`recover_output_feedback`].
#[derive(Clone, Debug, PartialEq)]
pub struct OutputFeedback {
    pub controller: Controller,
    /// The balanced factors of I − PQ = M Nᵀ.
    pub m: Matrix,
    pub n: Matrix,
    /// R = −Mᵀ Q N⁻ᵀ, the (2,2) block of P̃ (symmetrized; see `r_asymmetry`).
    pub r: Matrix,
    /// P̃ = [P, M; Mᵀ, R], Eq. (35), whose inverse is [Q, N; Nᵀ, S].
    pub p_tilde: Matrix,
    /// The smallest eigenvalue of P̃ (> 0 iff [Q, I; I, P] > 0).
    pub p_tilde_min_eig: f64,
    /// max |R − Rᵀ| before symmetrization, relative to max |R| (rounding only: R is
    /// symmetric in exact arithmetic because Q(I − PQ) = (I − QP)Q).
    pub r_asymmetry: f64,
    /// The largest relative deviation of Eq. (37) evaluated at the recovered
    /// controller from the given (Â, B̂, Ĉ, D̂), each relative to its own max entry.
    pub residual: f64,
    pub report: FactorReport,
}

fn mul(a: &Matrix, b: &Matrix) -> Result<Matrix, NumError> {
    Ok(a.matmul(b)?)
}

fn mul3(a: &Matrix, b: &Matrix, c: &Matrix) -> Result<Matrix, NumError> {
    Ok(a.matmul(b)?.matmul(c)?)
}

/// Scales row i of `m` by `s[i]`.
fn scale_rows(m: &Matrix, s: &[f64]) -> Matrix {
    let mut out = m.clone();
    if m.cols > 0 {
        for (row, &si) in out.data.chunks_mut(m.cols).zip(s) {
            row.iter_mut().for_each(|x| *x *= si);
        }
    }
    out
}

/// Scales column j of `m` by `s[j]`.
fn scale_cols(m: &Matrix, s: &[f64]) -> Matrix {
    let mut out = m.clone();
    if m.cols > 0 {
        for row in out.data.chunks_mut(m.cols) {
            row.iter_mut().zip(s).for_each(|(x, &sj)| *x *= sj);
        }
    }
    out
}

fn check_outfb(plant: &Plant, v: &OutfbVariables) -> Result<(usize, usize, usize), NumError> {
    let n = require_square(&plant.a, "A")?;
    let nu = plant.b.cols;
    let ny = plant.c.rows;
    require_shape(&plant.b, n, nu, "B")?;
    require_shape(&plant.c, ny, n, "C")?;
    require_shape(&v.p, n, n, "P")?;
    require_shape(&v.q, n, n, "Q")?;
    require_shape(&v.ah, n, n, "Ah")?;
    require_shape(&v.bh, n, ny, "Bh")?;
    require_shape(&v.ch, nu, n, "Ch")?;
    require_shape(&v.dh, nu, ny, "Dh")?;
    for (m, what) in [
        (&plant.a, "A"),
        (&plant.b, "B"),
        (&plant.c, "C"),
        (&v.p, "P"),
        (&v.q, "Q"),
        (&v.ah, "Ah"),
        (&v.bh, "Bh"),
        (&v.ch, "Ch"),
        (&v.dh, "Dh"),
    ] {
        require_finite(m, what)?;
    }
    Ok((n, nu, ny))
}

/// The forward change of variables, Eq. (37), for a given controller and P̃
/// partition (P, M from P̃; Q, N from P̃⁻¹):
///
/// ```text
/// Â = M Ac Nᵀ + M Bc C Q + P B Cc Nᵀ + P (A + B Dc C) Q
/// B̂ = M Bc + P B Dc
/// Ĉ = Cc Nᵀ + Dc C Q
/// D̂ = Dc
/// ```
pub fn change_of_variables(
    plant: &Plant,
    k: &Controller,
    p: &Matrix,
    q: &Matrix,
    m: &Matrix,
    n: &Matrix,
) -> Result<OutfbVariables, NumError> {
    let (a, b, c) = (&plant.a, &plant.b, &plant.c);
    let nt = n.transpose();
    let a_cl = a.add(&mul3(b, &k.dc, c)?)?;
    let ah = mul3(m, &k.ac, &nt)?
        .add(&mul3(&mul(m, &k.bc)?, c, q)?)?
        .add(&mul3(&mul(p, b)?, &k.cc, &nt)?)?
        .add(&mul3(p, &a_cl, q)?)?;
    let bh = mul(m, &k.bc)?.add(&mul3(p, b, &k.dc)?)?;
    let ch = mul(&k.cc, &nt)?.add(&mul3(&k.dc, c, q)?)?;
    Ok(OutfbVariables {
        p: p.clone(),
        q: q.clone(),
        ah,
        bh,
        ch,
        dh: k.dc.clone(),
    })
}

fn rel_dev(x: &Matrix, reference: &Matrix) -> f64 {
    let d = x.sub(reference).map_or(f64::INFINITY, |d| d.max_abs());
    let s = reference.max_abs();
    if s > 0.0 { d / s } else { d }
}

/// Recovers the full-order output-feedback controller from the solved variables of
/// Eq. (35)-(37).
///
/// 1. Factor I − PQ = M Nᵀ, Eq. (36), by the SVD I − PQ = U Σ Vᵀ with the balanced
///    choice M = U Σ^½, N = V Σ^½: of all factorizations this gives
///    cond(M) = cond(N) = cond(I − PQ)^½, the least loss of accuracy in the
///    inversions below, and M⁻¹ = Σ^-½ Uᵀ, N⁻ᵀ = V Σ^-½ are applied exactly.
///    I − PQ singular (σ_min ≤ 10·n·ε·(1 + ‖P‖_F ‖Q‖_F), the rounding level of the
///    product) means X̃ = [Q, I; I, P] is singular: [`NumError::Singular`].
/// 2. Invert Eq. (37),
///    Â = M Ac Nᵀ + M Bc C Q + P B Cc Nᵀ + P (A + B Dc C) Q, B̂ = M Bc + P B Dc,
///    Ĉ = Cc Nᵀ + Dc C Q, D̂ = Dc, in the order
///    ```text
///    Dc = D̂
///    Cc = (Ĉ − Dc C Q) N⁻ᵀ
///    Bc = M⁻¹ (B̂ − P B Dc)
///    Ac = M⁻¹ (Â − P A Q − P B Dc C Q − M Bc C Q − P B Cc Nᵀ) N⁻ᵀ
///    ```
/// 3. R = −Mᵀ Q N⁻ᵀ from P̃ P̃⁻¹ = I ((2,1) block: Mᵀ Q + R Nᵀ = 0), and
///    P̃ = [P, M; Mᵀ, R].
///
/// P and Q are used through their symmetric parts.
pub fn recover_output_feedback(
    plant: &Plant,
    vars: &OutfbVariables,
) -> Result<OutputFeedback, NumError> {
    let (n, _, _) = check_outfb(plant, vars)?;
    let (a, b, c) = (&plant.a, &plant.b, &plant.c);
    let p = vars.p.symmetric_part()?;
    let q = vars.q.symmetric_part()?;

    // Step 1: the balanced factorization of I − PQ.
    let e = Matrix::eye(n).sub(&mul(&p, &q)?)?;
    let svd = to_faer(&e).svd().map_err(|_| NumError::Decomposition {
        what: "I - PQ".into(),
    })?;
    let u = from_faer(svd.U());
    let v = from_faer(svd.V());
    let sig: Vec<f64> = (0..n).map(|i| svd.S()[i]).collect();
    let (sigma_max, sigma_min) = match (sig.first(), sig.last()) {
        (Some(&hi), Some(&lo)) => (hi, lo),
        _ => (0.0, 0.0),
    };
    let tol = 10.0 * n as f64 * f64::EPSILON * (1.0 + p.norm_fro() * q.norm_fro());
    if n > 0 && sigma_min <= tol {
        return Err(NumError::Singular {
            what: "I - PQ (so [Q, I; I, P] is singular)".into(),
            sigma_min,
            sigma_max,
        });
    }
    let sqrt_s: Vec<f64> = sig.iter().map(|s| s.sqrt()).collect();
    let inv_sqrt_s: Vec<f64> = sqrt_s.iter().map(|s| 1.0 / s).collect();
    let m = scale_cols(&u, &sqrt_s);
    let nf = scale_cols(&v, &sqrt_s);
    let nt = nf.transpose();
    // M⁻¹ X = Σ^-½ Uᵀ X and X N⁻ᵀ = X V Σ^-½.
    let ut = u.transpose();
    let m_inv =
        |x: &Matrix| -> Result<Matrix, NumError> { Ok(scale_rows(&mul(&ut, x)?, &inv_sqrt_s)) };
    let n_inv_t =
        |x: &Matrix| -> Result<Matrix, NumError> { Ok(scale_cols(&mul(x, &v)?, &inv_sqrt_s)) };

    // Step 2: invert Eq. (37).
    let dc = vars.dh.clone();
    let cq = mul(c, &q)?;
    let pb = mul(&p, b)?;
    let cc = n_inv_t(&vars.ch.sub(&mul(&dc, &cq)?)?)?;
    let bc = m_inv(&vars.bh.sub(&mul(&pb, &dc)?)?)?;
    let t = vars
        .ah
        .sub(&mul3(&p, a, &q)?)?
        .sub(&mul3(&pb, &dc, &cq)?)?
        .sub(&mul3(&m, &bc, &cq)?)?
        .sub(&mul3(&pb, &cc, &nt)?)?;
    let ac = n_inv_t(&m_inv(&t)?)?;
    let controller = Controller { ac, bc, cc, dc };

    // Step 3: P̃.
    let r_raw = n_inv_t(&mul(&m.transpose(), &q)?)?.scale(-1.0);
    let r_scale = r_raw.max_abs();
    let r_asymmetry = if r_scale > 0.0 {
        r_raw.asymmetry() / r_scale
    } else {
        0.0
    };
    let r = r_raw.symmetric_part()?;
    let mt = m.transpose();
    let p_tilde = Matrix::from_blocks(&[&[&p, &m], &[&mt, &r]])?;
    let p_tilde_min_eig = min_eig_sym(&p_tilde)?;

    let fwd = change_of_variables(plant, &controller, &p, &q, &m, &nf)?;
    let residual = [
        rel_dev(&fwd.ah, &vars.ah),
        rel_dev(&fwd.bh, &vars.bh),
        rel_dev(&fwd.ch, &vars.ch),
        rel_dev(&fwd.dh, &vars.dh),
    ]
    .into_iter()
    .fold(0.0, f64::max);

    let report = FactorReport {
        sigma_max,
        sigma_min,
        cond_i_minus_pq: if n == 0 { 1.0 } else { sigma_max / sigma_min },
        cond_m: cond(&m)?,
        cond_n: cond(&nf)?,
    };
    Ok(OutputFeedback {
        controller,
        m,
        n: nf,
        r,
        p_tilde,
        p_tilde_min_eig,
        r_asymmetry,
        residual,
        report,
    })
}

fn check_controller(
    plant: &Plant,
    k: &Controller,
) -> Result<(usize, usize, usize, usize), NumError> {
    let n = require_square(&plant.a, "A")?;
    let (nu, ny) = (plant.b.cols, plant.c.rows);
    require_shape(&plant.b, n, nu, "B")?;
    require_shape(&plant.c, ny, n, "C")?;
    let nc = require_square(&k.ac, "Ac")?;
    require_shape(&k.bc, nc, ny, "Bc")?;
    require_shape(&k.cc, nu, nc, "Cc")?;
    require_shape(&k.dc, nu, ny, "Dc")?;
    Ok((n, nu, ny, nc))
}

/// Ã = [A + B Dc C, B Cc; Bc C, Ac], the closed-loop state matrix of Proposition 1.
pub fn closed_loop_a(plant: &Plant, k: &Controller) -> Result<Matrix, NumError> {
    check_controller(plant, k)?;
    let (a, b, c) = (&plant.a, &plant.b, &plant.c);
    let a11 = a.add(&mul3(b, &k.dc, c)?)?;
    let a12 = mul(b, &k.cc)?;
    let a21 = mul(&k.bc, c)?;
    Ok(Matrix::from_blocks(&[&[&a11, &a12], &[&a21, &k.ac]])?)
}

/// B̃ = [Bw + B Dc Dyw; Bc Dyw] for an input w entering as ẋ = … + Bw w,
/// y = C x + Dyw w (e.g. B̃_v of Proposition 1 with Bw = B_v, Dyw = D_v).
pub fn closed_loop_b(
    plant: &Plant,
    k: &Controller,
    bw: &Matrix,
    dyw: &Matrix,
) -> Result<Matrix, NumError> {
    let (n, _, ny, _) = check_controller(plant, k)?;
    require_shape(bw, n, bw.cols, "Bw")?;
    require_shape(dyw, ny, bw.cols, "Dyw")?;
    let top = bw.add(&mul3(&plant.b, &k.dc, dyw)?)?;
    let bottom = mul(&k.bc, dyw)?;
    Ok(Matrix::from_blocks(&[&[&top], &[&bottom]])?)
}

/// C̃ = [Cz + Dzu Dc C, Dzu Cc] for an output z = Cz x + Dzu u + …
pub fn closed_loop_c(
    plant: &Plant,
    k: &Controller,
    cz: &Matrix,
    dzu: &Matrix,
) -> Result<Matrix, NumError> {
    let (n, nu, _, _) = check_controller(plant, k)?;
    require_shape(cz, cz.rows, n, "Cz")?;
    require_shape(dzu, cz.rows, nu, "Dzu")?;
    let left = cz.add(&mul3(dzu, &k.dc, &plant.c)?)?;
    let right = mul(dzu, &k.cc)?;
    Ok(Matrix::from_blocks(&[&[&left, &right]])?)
}

/// D̃ = Dzw + Dzu Dc Dyw.
pub fn closed_loop_d(
    k: &Controller,
    dzw: &Matrix,
    dzu: &Matrix,
    dyw: &Matrix,
) -> Result<Matrix, NumError> {
    require_shape(dzu, dzw.rows, k.dc.rows, "Dzu")?;
    require_shape(dyw, k.dc.cols, dzw.cols, "Dyw")?;
    Ok(dzw.add(&mul3(dzu, &k.dc, dyw)?)?)
}

/// The result of [`recover_state_feedback`].
#[derive(Clone, Debug, PartialEq)]
pub struct StateFeedback {
    /// u = K x.
    pub k: Matrix,
    /// 2-norm condition number of Y.
    pub cond_y: f64,
}

/// K = W Y⁻¹ for the X-form state-feedback change of variables (Y n x n symmetric
/// positive definite, W nu x n), computed by a Cholesky solve Y Kᵀ = Wᵀ on the
/// symmetric part of Y. Y not positive definite: [`NumError::NotPositiveDefinite`].
pub fn recover_state_feedback(y: &Matrix, w: &Matrix) -> Result<StateFeedback, NumError> {
    let n = require_square(y, "Y")?;
    require_shape(w, w.rows, n, "W")?;
    require_finite(y, "Y")?;
    require_finite(w, "W")?;
    let ys = y.symmetric_part()?;
    let llt = to_faer(&ys)
        .llt(Side::Lower)
        .map_err(|_| NumError::NotPositiveDefinite {
            what: "Y".into(),
            min_eig: min_eig_sym(&ys).unwrap_or(f64::NAN),
        })?;
    let kt = llt.solve(to_faer(&w.transpose()));
    let k = from_faer(kt.as_ref()).transpose();
    require_finite(&k, "K = W inv(Y)")?;
    let s = singular_values(&ys)?;
    Ok(StateFeedback {
        k,
        cond_y: cond_from_sv(&s),
    })
}

/// κ = w / p for the scalar gain change of variables (p > 0 required).
pub fn recover_scalar_gain(p: f64, w: f64) -> Result<f64, NumError> {
    if !(p.is_finite() && w.is_finite()) {
        return Err(NumError::NonFinite {
            what: "p or w".into(),
        });
    }
    if p <= 0.0 {
        return Err(NumError::NotPositiveDefinite {
            what: "p".into(),
            min_eig: p,
        });
    }
    Ok(w / p)
}
