//! response: what the pictures of a recovered controller show, computed in original
//! coordinates — the closed loop's pole regions and performance channels, H∞ and H2
//! (from the spec re-read in [`Frame::System`], as the construct checks read it), the
//! system of an analysis-only spec ([`analysis_system`]), the singular
//! values σᵢ(G(jω)) of a channel over a log frequency grid, and step responses by
//! exact discretisation (the matrix exponential, Padé 13 with scaling and squaring,
//! Higham 2005), which stays exact for a stiff loop (one pole 10⁶ times faster than
//! the others) where an explicit integrator would need 10⁶ times more steps.
//!
//! Input: the IR, the solution and the spec as a [`Reread`]; state-space matrices.
//! Output: plain numbers ([`LoopView`], σ curves, [`StepResponse`]); every failure is a
//! [`NumError`], never a panic; the same input gives the same bits.

use faer::Mat;
use faer::linalg::solvers::Solve;
use lmi_ir::ir::{Construct, LmiProblem};
use lmi_ir::reading::{ConstructCall, Frame, Reread, SynthValues};

use crate::closed_loop;
use crate::eigen::Region;
use crate::matrix::{Matrix, NumError, from_faer, require_finite, require_square, to_faer};
use crate::recover::recover;
use crate::systems;

/// Which norm of a [`Channel`] its constraint bounds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Norm {
    /// ‖G‖∞ (`hinf`, `hinf2`).
    Hinf,
    /// ‖G‖₂ (an `h2_lyap` paired with its `h2_gram`; D = 0).
    H2,
}

/// One performance channel of a closed loop: an H∞ constraint's system from w to z
/// (in [`Frame::System`], the closed loop itself) and its bound γ on ‖G‖∞, or an H2
/// pair's system and its bound √tr Z on ‖G‖₂.
#[derive(Clone, Debug, PartialEq)]
pub struct Channel {
    /// The constraint's name; for H2, `lyap+gram` (the name of the H2 norm check).
    pub constraint: String,
    pub a: Matrix,
    pub b: Matrix,
    pub c: Matrix,
    pub d: Matrix,
    /// The bound on the norm (`g` of `hinf`, `sqrt(g2)` of `hinf2`, `sqrt(tr Z)` of
    /// `h2_gram`).
    pub bound: f64,
    pub norm: Norm,
}

/// One pole region of a closed loop, with the constraint that asks for it.
#[derive(Clone, Debug, PartialEq)]
pub struct RegionBound {
    pub constraint: String,
    pub region: Region,
}

/// The regions and the performance channels of one closed loop.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LoopView {
    pub regions: Vec<RegionBound>,
    pub channels: Vec<Channel>,
}

/// The construct calls of the spec re-read in [`Frame::System`] with every synth's
/// recovered controller (the reading that `check::recover_and_check` checks); empty
/// when the spec has no synth or a controller cannot be recovered.
pub fn system_reading(p: &LmiProblem, x: &[f64], spec: &dyn Reread) -> Vec<ConstructCall> {
    let mut values = Vec::new();
    for s in &p.synths {
        match recover(p, s, x) {
            Ok((_, aux)) => values.push(SynthValues {
                name: s.name.clone(),
                values: aux.values,
            }),
            Err(_) => return Vec::new(),
        }
    }
    if values.is_empty() {
        return Vec::new();
    }
    spec.reread(&values, Frame::System).constructs
}

/// The system of an analysis-only spec (no `synth`): its state matrix A, read from
/// the constraints, and the regions and channels of the construct calls on it.
#[derive(Clone, Debug, PartialEq)]
pub struct SystemView {
    pub a: Matrix,
    /// The variable that plays the Lyapunov matrix P.
    pub lyapunov: String,
    /// The constraints A was read from.
    pub from: Vec<String>,
    pub view: LoopView,
}

/// At most this many variable declarations (of a size that fits a construct call) are
/// tried as the Lyapunov matrix of an analysis spec's construct calls (each costs two
/// re-readings of the spec).
pub const MAX_LYAPUNOV_CANDIDATES: usize = 16;

/// What a construct argument is as a function of the Lyapunov matrix P.
#[derive(Clone, Copy, PartialEq)]
enum Role {
    /// `X`: P itself.
    Lyap,
    /// `PA`, `PB`: P times a constant (the system matrix).
    Times,
    /// `C`, `D`, the bounds: independent of P.
    Free,
}

fn roles(kind: Construct) -> Option<&'static [Role]> {
    use Role::*;
    match kind {
        Construct::Disk | Construct::Strip => Some(&[Lyap, Times, Free, Free]),
        Construct::HalfPlane | Construct::Sector => Some(&[Lyap, Times, Free]),
        Construct::Hinf | Construct::Hinf2 => Some(&[Times, Times, Free, Free, Free]),
        Construct::H2Lyap => Some(&[Times, Free]),
        Construct::H2Gram => Some(&[Lyap, Times, Free]),
        Construct::Kyp => None,
    }
}

/// `a` and `b` agree to 1e-9 of `scale` (and of 1).
fn close(a: &Matrix, b: &Matrix, scale: f64) -> bool {
    a.shape() == b.shape()
        && a.sub(b)
            .is_ok_and(|d| d.max_abs() <= 1e-9 * scale.max(a.max_abs()).max(1.0))
}

/// The square symmetric declarations (sym, diag, scalar) that may be a Lyapunov
/// matrix, in declaration order.
fn lyapunov_candidates(p: &LmiProblem) -> impl Iterator<Item = &lmi_ir::ir::VarDecl> {
    use lmi_ir::ir::VarKind;
    p.decls.iter().filter(|d| {
        d.rows == d.cols
            && d.rows > 0
            && matches!(d.kind, VarKind::Sym | VarKind::Diag | VarKind::Scalar)
            && d.first + d.count <= p.num_vars()
    })
}

/// `x` with the declaration `d` set to the symmetric matrix `m` (shape checked by the
/// caller).
fn with_value(x: &[f64], d: &lmi_ir::ir::VarDecl, m: &Matrix) -> Vec<f64> {
    let mut y = x.to_vec();
    for i in 0..d.rows {
        for j in i..d.cols {
            if let Some(id) = d.id_of(i, j).filter(|&id| id < y.len()) {
                y[id] = m.get(i, j);
            }
        }
    }
    y
}

/// The value of the declaration `d` at `x`.
fn value_of(x: &[f64], d: &lmi_ir::ir::VarDecl) -> Matrix {
    let mut m = Matrix::zeros(d.rows, d.cols);
    for i in 0..d.rows {
        for j in 0..d.cols {
            if let Some(&v) = d.id_of(i, j).and_then(|id| x.get(id)) {
                m.set(i, j, v);
            }
        }
    }
    m
}

/// The calls of `at_i` (the spec read with P = I) whose arguments are what the
/// prelude's argument names say as functions of P, checked on three readings: P = I
/// (`at_i`), P = 0 (`at_0`) and P at the solution (`at_x`, value `p`). `X` must read
/// I, 0 and P; `PA` must read M, 0 and P·M; the others must not change. A product in
/// the other order (`A'*P`) fails the third reading unless P and A commute.
fn calls_on_p(
    at_x: &[ConstructCall],
    at_i: &[ConstructCall],
    at_0: &[ConstructCall],
    p: &Matrix,
) -> Vec<ConstructCall> {
    if at_x.len() != at_i.len() || at_x.len() != at_0.len() {
        return Vec::new();
    }
    let pscale = p.max_abs();
    let mut out = Vec::new();
    for ((cx, ci), c0) in at_x.iter().zip(at_i).zip(at_0) {
        let same = |c: &ConstructCall| c.constraint == cx.constraint && c.kind == cx.kind;
        let Some(roles) = roles(cx.kind).filter(|r| {
            same(ci) && same(c0) && [cx, ci, c0].iter().all(|c| c.args.len() == r.len())
        }) else {
            continue;
        };
        let mut uses_p = false;
        let ok = roles.iter().enumerate().all(|(k, role)| {
            let (Some(x), Some(i), Some(z)) = (arg(cx, k), arg(ci, k), arg(c0, k)) else {
                return false;
            };
            match role {
                Role::Free => close(x, i, 0.0) && close(x, z, 0.0),
                Role::Lyap => {
                    close(i, &Matrix::eye(p.rows), 1.0) && z.max_abs() == 0.0 && close(x, p, pscale)
                }
                Role::Times => {
                    uses_p |= i.max_abs() > 0.0;
                    i.rows == p.rows
                        && z.max_abs() == 0.0
                        && p.matmul(i)
                            .is_ok_and(|pm| close(x, &pm, pscale * i.max_abs()))
                }
            }
        });
        if ok && uses_p {
            out.push(ci.clone());
        }
    }
    out
}

/// The state matrix of a call read with P = I (`PA` of a region, `hinf`, `h2_lyap`).
fn state_matrix(call: &ConstructCall) -> Option<&Matrix> {
    match call.kind {
        Construct::Disk | Construct::Strip | Construct::HalfPlane | Construct::Sector => {
            arg(call, 1)
        }
        Construct::Hinf | Construct::Hinf2 | Construct::H2Lyap => arg(call, 0),
        Construct::H2Gram | Construct::Kyp => None,
    }
    .filter(|a| a.is_square() && a.is_finite())
}

/// A if the constraint `c` is affine in the declaration `d` alone and its linear part
/// is the Lyapunov operator P ↦ A'P + PA, written as `A'*P + P*A ≤ …` (for `≥`, of
/// −A; the dual form `A*Y + Y*A'` reads A', with the same poles; a decay term
/// `2*alpha*P` reads A + αI, the matrix the constraint proves stable): the
/// operator is read off its values on the basis matrices of P (row k of A from the
/// image of E_kk: A_kj for j ≠ k, 2·A_kk on the diagonal), then checked on every
/// basis matrix. A multiple of the identity is refused: `P > 0` is P ↦ P, the
/// operator of A = −I/2, and is a sign condition on P, not a system.
fn lyapunov_operator(c: &lmi_ir::ir::Constraint, d: &lmi_ir::ir::VarDecl) -> Option<Matrix> {
    use lmi_ir::ir::{ConstraintOrigin, Relation};
    let n = d.rows;
    let sign = match c.relation {
        Relation::Nsd => 1.0,
        Relation::Psd => -1.0,
        Relation::Eq => return None,
    };
    if c.origin != ConstraintOrigin::User || c.matrix.rows != n || c.matrix.cols != n {
        return None;
    }
    // P alone: a term in another variable (`He(A*Y + B*W)`, W = KY) makes the matrix
    // of P's terms no system of the spec's.
    let own = d.first..d.first + d.count;
    if c.matrix
        .entries
        .iter()
        .any(|e| e.terms.iter().any(|t| !own.contains(&t.0)))
    {
        return None;
    }
    // The image of the basis matrix of the unknown `id`.
    let image = |id: usize| -> Matrix {
        let mut m = Matrix::zeros(n, n);
        for i in 0..n {
            for j in 0..n {
                let e = c.matrix.get(i, j);
                if let Some(&(_, v)) = e.terms.iter().find(|t| t.0 == id) {
                    m.set(i, j, sign * v);
                }
            }
        }
        m
    };
    let mut a = Matrix::zeros(n, n);
    for k in 0..n {
        let l = image(d.id_of(k, k)?);
        for j in 0..n {
            a.set(
                k,
                j,
                if j == k {
                    0.5 * l.get(k, k)
                } else {
                    l.get(k, j)
                },
            );
        }
    }
    let scale = a.max_abs();
    if !(scale > 0.0 && a.is_finite()) || close(&a, &Matrix::eye(n).scale(a.get(0, 0)), 0.0) {
        return None;
    }
    for i in 0..n {
        for j in i..n {
            let Some(id) = d.id_of(i, j) else { continue };
            let mut e = Matrix::zeros(n, n);
            e.set(i, j, 1.0);
            e.set(j, i, 1.0);
            let want = a
                .transpose()
                .matmul(&e)
                .ok()?
                .add(&e.matmul(&a).ok()?)
                .ok()?;
            if !close(&image(id), &want, scale) {
                return None;
            }
        }
    }
    Some(a)
}

/// The system of an analysis-only spec at its solution `x`. `read(y)` is the spec's
/// construct calls re-read at the point `y` ([`Frame::System`], no synth). First the
/// construct calls: a variable P of the spec is the Lyapunov matrix of the calls whose
/// arguments read as the prelude names them (`X` = P, `PA` = P·A, `PB` = P·B, the
/// rest free of P; checked on three readings, P = I, 0 and its value), and the
/// reading with P = I gives A, B, C, D; the variable with the most such calls wins
/// (the first on a tie), and A is the first call's. Else a plain Lyapunov inequality
/// `A'*P + P*A ≤ …` gives A alone (no channel). `None` when neither is there.
pub fn analysis_system(
    p: &LmiProblem,
    x: &[f64],
    read: &dyn Fn(&[f64]) -> Vec<ConstructCall>,
) -> Option<SystemView> {
    if x.len() != p.num_vars() || !x.iter().all(|v| v.is_finite()) {
        return None;
    }
    let at_x = read(x);
    let mut best: Option<(&lmi_ir::ir::VarDecl, Vec<ConstructCall>)> = None;
    // The sizes a Lyapunov matrix can have: the rows of the `X` and `PA` arguments.
    let sizes: Vec<usize> = at_x
        .iter()
        .filter_map(|c| Some((c, roles(c.kind)?)))
        .flat_map(|(c, r)| {
            r.iter()
                .enumerate()
                .filter(|(_, role)| **role != Role::Free)
                .filter_map(|(k, _)| arg(c, k).map(|m| m.rows))
        })
        .collect();
    if !sizes.is_empty() {
        for d in lyapunov_candidates(p)
            .filter(|d| sizes.contains(&d.rows))
            .take(MAX_LYAPUNOV_CANDIDATES)
        {
            let n = d.rows;
            let at_i = read(&with_value(x, d, &Matrix::eye(n)));
            let at_0 = read(&with_value(x, d, &Matrix::zeros(n, n)));
            let on = calls_on_p(&at_x, &at_i, &at_0, &value_of(x, d));
            if on.iter().any(|c| state_matrix(c).is_some())
                && best.as_ref().is_none_or(|b| on.len() > b.1.len())
            {
                best = Some((d, on));
            }
        }
    }
    if let Some((d, calls)) = best
        && let Some(a) = calls.iter().find_map(state_matrix).cloned()
    {
        let view = loop_view(&calls, &a);
        let mut from: Vec<String> = calls
            .iter()
            .filter(|c| state_matrix(c).is_some_and(|m| same_loop(m, &a)))
            .map(|c| c.constraint.clone())
            .collect();
        from.dedup();
        return Some(SystemView {
            a,
            lyapunov: d.name.clone(),
            from,
            view,
        });
    }
    for c in &p.constraints {
        for d in lyapunov_candidates(p) {
            if let Some(a) = lyapunov_operator(c, d) {
                return Some(SystemView {
                    a,
                    lyapunov: d.name.clone(),
                    from: vec![c.name.clone()],
                    view: LoopView::default(),
                });
            }
        }
    }
    None
}

fn arg(call: &ConstructCall, k: usize) -> Option<&Matrix> {
    call.args.get(k).and_then(|a| a.as_ref())
}

fn scalar(call: &ConstructCall, k: usize) -> Option<f64> {
    arg(call, k).filter(|m| m.is_scalar()).map(|m| m.data[0])
}

/// `m` is `closed_loop` up to the rounding of two evaluations of the same formula.
fn same_loop(m: &Matrix, closed_loop: &Matrix) -> bool {
    m.shape() == closed_loop.shape()
        && m.sub(closed_loop)
            .is_ok_and(|d| d.max_abs() <= 1e-6 * closed_loop.max_abs().max(1.0))
}

/// The regions and the H∞ and H2 channels among `calls` (a [`system_reading`]) whose
/// state matrix is `closed_loop` (one synth's loop; a spec with several synths has
/// calls on each). An `h2_lyap` pairs with its `h2_gram` as the H2 norm check pairs
/// them (`closed_loop::h2_gram_for`). Calls with an argument that has no closed-loop
/// meaning, and an `h2_lyap` without a unique partner, are left out.
pub fn loop_view(calls: &[ConstructCall], closed_loop: &Matrix) -> LoopView {
    let mut view = LoopView::default();
    let grams: Vec<&ConstructCall> = calls
        .iter()
        .filter(|c| c.kind == Construct::H2Gram)
        .collect();
    for call in calls {
        let on_loop = |k| arg(call, k).is_some_and(|m| same_loop(m, closed_loop));
        let region = match call.kind {
            Construct::Disk => scalar(call, 2)
                .zip(scalar(call, 3))
                .map(|(center, radius)| Region::Disk { center, radius }),
            Construct::HalfPlane => scalar(call, 2).map(|alpha| Region::HalfPlane { alpha }),
            Construct::Sector => scalar(call, 2).map(|theta| Region::Sector { theta }),
            Construct::Strip => scalar(call, 2)
                .zip(scalar(call, 3))
                .map(|(left, right)| Region::Strip { left, right }),
            _ => None,
        };
        if let Some(region) = region {
            if on_loop(1) {
                view.regions.push(RegionBound {
                    constraint: call.constraint.clone(),
                    region,
                });
            }
            continue;
        }
        if call.kind == Construct::H2Lyap && on_loop(0) {
            if let Some(ch) = h2_channel(call, &grams) {
                view.channels.push(ch);
            }
            continue;
        }
        if !matches!(call.kind, Construct::Hinf | Construct::Hinf2) || !on_loop(0) {
            continue;
        }
        let (Some(a), Some(b), Some(c), Some(d), Some(g)) = (
            arg(call, 0),
            arg(call, 1),
            arg(call, 2),
            arg(call, 3),
            scalar(call, 4),
        ) else {
            continue;
        };
        // A scalar 0 written for a zero D block (as the construct check reads it).
        let d = if d.is_scalar() && (c.rows != 1 || b.cols != 1) && d.data[0] == 0.0 {
            Matrix::zeros(c.rows, b.cols)
        } else {
            d.clone()
        };
        // A scalar C (`hinf(L.A, L.S(..), 1, ..)`) on a 1-state loop is a 1x1 matrix.
        if b.rows != a.rows || c.cols != a.rows || d.shape() != (c.rows, b.cols) {
            continue;
        }
        let bound = if call.kind == Construct::Hinf2 {
            g.max(0.0).sqrt()
        } else {
            g
        };
        view.channels.push(Channel {
            constraint: call.constraint.clone(),
            a: a.clone(),
            b: b.clone(),
            c: c.clone(),
            d,
            bound,
            norm: Norm::Hinf,
        });
    }
    view
}

/// The H2 channel of an `h2_lyap` call and its unique `h2_gram` (D = 0).
fn h2_channel(lyap: &ConstructCall, grams: &[&ConstructCall]) -> Option<Channel> {
    let a = arg(lyap, 0)?;
    let gram = closed_loop::h2_gram_for(a, grams).ok()?;
    let (a, b, c, trz) = closed_loop::h2_system(lyap, gram)?;
    if b.rows != a.rows || c.cols != a.rows || !(a.is_square()) {
        return None;
    }
    let d = Matrix::zeros(c.rows, b.cols);
    Some(Channel {
        constraint: closed_loop::h2_name(lyap, gram),
        a,
        b,
        c,
        d,
        bound: trz.max(0.0).sqrt(),
        norm: Norm::H2,
    })
}

/// Points per decade of [`frequency_grid`].
pub const POINTS_PER_DECADE: usize = 60;

/// A log-spaced frequency grid (rad/s) two decades either side of the poles' moduli
/// (10⁻²..10² for a loop without a nonzero pole), with `extra` frequencies (the peak
/// the H∞ norm found) inserted; sorted, every point finite and positive.
pub fn frequency_grid(eigenvalues: &[(f64, f64)], extra: &[f64]) -> Vec<f64> {
    let moduli: Vec<f64> = eigenvalues
        .iter()
        .map(|&(re, im)| re.hypot(im))
        .filter(|m| m.is_finite() && *m > 0.0)
        .collect();
    let (lo, hi) = if moduli.is_empty() {
        (-2.0, 2.0)
    } else {
        let min = moduli.iter().copied().fold(f64::INFINITY, f64::min);
        let max = moduli.iter().copied().fold(0.0, f64::max);
        (
            (min.log10() - 2.0).floor().max(-300.0),
            (max.log10() + 2.0).ceil().min(300.0),
        )
    };
    let decades = (hi - lo).max(1.0);
    let n = ((decades * POINTS_PER_DECADE as f64) as usize).clamp(2, 4000);
    let mut grid: Vec<f64> = (0..=n)
        .map(|k| 10f64.powf(lo + decades * k as f64 / n as f64))
        .collect();
    let (first, last) = (grid[0], grid[n]);
    grid.extend(
        extra
            .iter()
            .copied()
            .filter(|w| w.is_finite() && *w > first && *w < last),
    );
    grid.sort_by(f64::total_cmp);
    grid.dedup();
    grid
}

/// The singular values of G(jω) = C (jωI − A)⁻¹ B + D at each ω of `omegas`, largest
/// first (min(ny, nu) per point). They are the singular values of the real
/// embedding [Re G, −Im G; Im G, Re G], each of which appears there twice.
pub fn singular_values_response(ch: &Channel, omegas: &[f64]) -> Result<Vec<Vec<f64>>, NumError> {
    omegas
        .iter()
        .map(|&w| {
            let (re, im) = systems::freq_response(&ch.a, &ch.b, &ch.c, &ch.d, w)?;
            let neg = im.scale(-1.0);
            let emb = Matrix::from_blocks(&[&[&re, &neg], &[&im, &re]])?;
            let s = systems::singular_values(&emb)?;
            Ok(s.into_iter().step_by(2).collect())
        })
        .collect()
}

/// Padé 13 coefficients of exp (Higham 2005, Table 2.3 / eq. 2.5).
const PADE13: [f64; 14] = [
    64_764_752_532_480_000.0,
    32_382_376_266_240_000.0,
    7_771_770_303_897_600.0,
    1_187_353_796_428_800.0,
    129_060_195_264_000.0,
    10_559_470_521_600.0,
    670_442_572_800.0,
    33_522_128_640.0,
    1_323_241_920.0,
    40_840_800.0,
    960_960.0,
    16_380.0,
    182.0,
    1.0,
];

/// θ₁₃ of Higham 2005 (Table 2.3): ‖2⁻ˢA‖₁ ≤ θ₁₃ keeps the Padé 13 error below u.
const THETA13: f64 = 5.371_920_351_148_152;

fn norm1(m: &Mat<f64>) -> f64 {
    (0..m.ncols())
        .map(|j| (0..m.nrows()).map(|i| m[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// The matrix exponential e^A: scaling and squaring with the degree-13 Padé
/// approximant (Higham 2005, "The scaling and squaring method for the matrix
/// exponential revisited", Algorithm 2.3 at its top degree).
pub fn expm(a: &Matrix) -> Result<Matrix, NumError> {
    let n = require_square(a, "A")?;
    require_finite(a, "A")?;
    if n == 0 {
        return Ok(Matrix::zeros(0, 0));
    }
    let a = to_faer(a);
    let norm = norm1(&a);
    let s = if norm > THETA13 {
        ((norm / THETA13).log2().ceil() as i32).clamp(0, 2000)
    } else {
        0
    };
    let a = &a * faer::Scale(0.5f64.powi(s));
    let id = Mat::<f64>::identity(n, n);
    let a2 = &a * &a;
    let a4 = &a2 * &a2;
    let a6 = &a4 * &a2;
    let b = &PADE13;
    let u_in = &a6
        * (&a6 * faer::Scale(b[13]) + &a4 * faer::Scale(b[11]) + &a2 * faer::Scale(b[9]))
        + &a6 * faer::Scale(b[7])
        + &a4 * faer::Scale(b[5])
        + &a2 * faer::Scale(b[3])
        + &id * faer::Scale(b[1]);
    let u = &a * &u_in;
    let v = &a6 * (&a6 * faer::Scale(b[12]) + &a4 * faer::Scale(b[10]) + &a2 * faer::Scale(b[8]))
        + &a6 * faer::Scale(b[6])
        + &a4 * faer::Scale(b[4])
        + &a2 * faer::Scale(b[2])
        + &id * faer::Scale(b[0]);
    let p = &v + &u;
    let q = &v - &u;
    let mut r = q.partial_piv_lu().solve(&p);
    for _ in 0..s {
        r = &r * &r;
    }
    let out = from_faer(r.as_ref());
    if !out.is_finite() {
        return Err(NumError::NonFinite {
            what: "the matrix exponential (overflow)".into(),
        });
    }
    Ok(out)
}

/// The step responses of a system: `y[j][k]` is z(t_k) (ny entries) for the unit step
/// on input j, at t_k = k·h, k = 0..=steps (z(0) = D e_j).
#[derive(Clone, Debug, PartialEq)]
pub struct StepResponse {
    pub t: Vec<f64>,
    pub y: Vec<Vec<Vec<f64>>>,
}

/// Default number of time steps of a [`step_response`].
pub const STEPS: usize = 1000;

/// A time span for step responses: 6 time constants of the slowest decaying pole
/// (e⁻⁶ < 0.25 % of its transient left), or 6/|λ| of the slowest pole by modulus when
/// a pole does not decay (Re λ ≥ 0), 10 s for a loop without a nonzero pole; within
/// [10⁻¹², 10¹²] s.
pub fn step_horizon(eigenvalues: &[(f64, f64)]) -> f64 {
    let decays = eigenvalues
        .iter()
        .map(|e| -e.0)
        .filter(|d| d.is_finite() && *d > 0.0)
        .fold(f64::INFINITY, f64::min);
    let stuck = eigenvalues.iter().any(|e| e.0 >= 0.0);
    let slowest_modulus = eigenvalues
        .iter()
        .map(|&(re, im)| re.hypot(im))
        .filter(|m| m.is_finite() && *m > 0.0)
        .fold(f64::INFINITY, f64::min);
    let rate = if stuck { slowest_modulus } else { decays };
    if rate.is_finite() {
        (6.0 / rate).clamp(1e-12, 1e12)
    } else {
        10.0
    }
}

/// Step responses over [0, t_end] in `steps` steps by exact discretisation: with
/// h = t_end/steps, exp([A, B; 0, 0]·h) = [Φ, Γ; 0, I] with Φ = e^{Ah} and
/// Γ = ∫₀ʰ e^{As} ds B (Van Loan 1978), so x_{k+1} = Φ x_k + Γ e_j holds exactly for a
/// held input (a step is one), whatever the stiffness; z_k = C x_k + D e_j.
pub fn step_response(ch: &Channel, t_end: f64, steps: usize) -> Result<StepResponse, NumError> {
    let (a, b, c, d) = (&ch.a, &ch.b, &ch.c, &ch.d);
    let n = require_square(a, "A")?;
    for (m, what, rows, cols) in [
        (b, "B", n, b.cols),
        (c, "C", c.rows, n),
        (d, "D", c.rows, b.cols),
    ] {
        require_finite(m, what)?;
        if m.shape() != (rows, cols) {
            return Err(NumError::Shape {
                what: what.into(),
                expected: lmi_ir::matrix::shape_str(rows, cols),
                found: lmi_ir::matrix::shape_str(m.rows, m.cols),
            });
        }
    }
    if !(t_end.is_finite() && t_end > 0.0) || steps == 0 {
        return Err(NumError::NonFinite {
            what: "the time span of the step response".into(),
        });
    }
    let (nu, ny) = (b.cols, c.rows);
    let h = t_end / steps as f64;
    let aug = Matrix::from_blocks(&[
        &[&a.scale(h), &b.scale(h)],
        &[&Matrix::zeros(nu, n), &Matrix::zeros(nu, nu)],
    ])?;
    let e = expm(&aug)?;
    let phi = e.block(0, 0, n, n);
    let gamma = e.block(0, n, n, nu);
    let t = (0..=steps).map(|k| k as f64 * h).collect();
    let mut y = Vec::with_capacity(nu);
    for j in 0..nu {
        let gj: Vec<f64> = (0..n).map(|i| gamma.get(i, j)).collect();
        let mut x = vec![0.0; n];
        let mut yj = Vec::with_capacity(steps + 1);
        for _ in 0..=steps {
            yj.push(
                (0..ny)
                    .map(|i| d.get(i, j) + (0..n).map(|l| c.get(i, l) * x[l]).sum::<f64>())
                    .collect(),
            );
            x = (0..n)
                .map(|i| gj[i] + (0..n).map(|l| phi.get(i, l) * x[l]).sum::<f64>())
                .collect();
        }
        y.push(yj);
    }
    Ok(StepResponse { t, y })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ch(a: Matrix, b: Matrix, c: Matrix, d: Matrix) -> Channel {
        Channel {
            constraint: "perf".into(),
            a,
            b,
            c,
            d,
            bound: 1.0,
            norm: Norm::Hinf,
        }
    }

    fn m(rows: &[&[f64]]) -> Matrix {
        Matrix::from_rows(rows).unwrap()
    }

    /// G(s) = 1/(s + a): |G(jω)| = 1/|jω + a| = 1/sqrt(ω² + a²) (by hand).
    #[test]
    fn first_order_sigma_is_one_over_the_distance_to_the_pole() {
        let a = 3.0;
        let g = ch(m(&[&[-a]]), m(&[&[1.0]]), m(&[&[1.0]]), m(&[&[0.0]]));
        let w = [0.0, 0.1, 3.0, 100.0, 1e6];
        let s = singular_values_response(&g, &w).unwrap();
        for (wk, sk) in w.iter().zip(&s) {
            let exact = 1.0 / (wk * wk + a * a).sqrt();
            assert_eq!(sk.len(), 1);
            assert!(
                (sk[0] - exact).abs() <= 1e-13 * exact,
                "{wk}: {sk:?} vs {exact}"
            );
        }
    }

    /// G(s) = 1/(s + a) with a unit step: y(t) = ∫₀ᵗ e^{−a(t−τ)} dτ = (1 − e^{−at})/a;
    /// with C = a the response is 1 − e^{−at} (by hand).
    #[test]
    fn first_order_step_is_one_minus_an_exponential() {
        let a = 2.0;
        let g = ch(m(&[&[-a]]), m(&[&[1.0]]), m(&[&[a]]), m(&[&[0.0]]));
        let t_end = step_horizon(&[(-a, 0.0)]);
        assert_eq!(t_end, 3.0); // 6 / a
        let r = step_response(&g, t_end, 300).unwrap();
        assert_eq!(r.t.len(), 301);
        for (t, y) in r.t.iter().zip(&r.y[0]) {
            let exact = 1.0 - (-a * t).exp();
            assert!((y[0] - exact).abs() < 1e-13, "t = {t}: {} vs {exact}", y[0]);
        }
    }

    /// G(s) = ωn²/(s² + 2ζωn s + ωn²): |G(jω)|² = ωn⁴/((ωn² − ω²)² + 4ζ²ωn²ω²). With
    /// u = ω², d/du of the denominator is −2(ωn² − u) + 4ζ²ωn² = 0 at u = ωn²(1 − 2ζ²),
    /// where the denominator is 4ζ⁴ωn⁴ + 4ζ²ωn⁴(1 − 2ζ²) = 4ζ²(1 − ζ²)ωn⁴: the peak is
    /// 1/(2ζ sqrt(1 − ζ²)) at ω = ωn sqrt(1 − 2ζ²) (ζ < 1/√2). The Hamiltonian norm
    /// of `norms` (independent of the grid) and the grid's maximum both agree.
    #[test]
    fn second_order_peak_matches_the_closed_form() {
        let (wn, z) = (5.0f64, 0.1f64);
        let g = ch(
            m(&[&[0.0, 1.0], &[-wn * wn, -2.0 * z * wn]]),
            m(&[&[0.0], &[1.0]]),
            m(&[&[wn * wn, 0.0]]),
            m(&[&[0.0]]),
        );
        let peak = 1.0 / (2.0 * z * (1.0 - z * z).sqrt());
        let w_peak = wn * (1.0 - 2.0 * z * z).sqrt();
        let at = singular_values_response(&g, &[w_peak]).unwrap();
        assert!(
            (at[0][0] - peak).abs() < 1e-12 * peak,
            "{} vs {peak}",
            at[0][0]
        );
        let h = systems::hinf_norm(&g.a, &g.b, &g.c, &g.d).unwrap();
        assert!((h.value - peak).abs() < 1e-8 * peak);
        assert!((h.peak_frequency - w_peak).abs() < 1e-4 * w_peak);
        let eigs = systems::eigenvalues(&g.a).unwrap();
        let grid = frequency_grid(&eigs, &[h.peak_frequency]);
        assert!(grid.windows(2).all(|p| p[0] < p[1]));
        assert!(grid.contains(&h.peak_frequency));
        // |λ| = ωn = 5: two decades either side, rounded out to whole decades.
        assert!((grid[0] - 1e-2).abs() < 1e-15 && (grid[grid.len() - 1] - 1e3).abs() < 1e-9);
        let s = singular_values_response(&g, &grid).unwrap();
        let max = s.iter().map(|v| v[0]).fold(0.0, f64::max);
        assert!((max - peak).abs() < 1e-8 * peak, "{max} vs {peak}");
    }

    /// Two inputs, two outputs: G = diag(1/(s+1), 2/(s+3)) has σ = {1/sqrt(ω²+1),
    /// 2/sqrt(ω²+9)}, sorted (by hand); at ω = 0 that is {1, 2/3}.
    #[test]
    fn every_singular_value_of_a_diagonal_system() {
        let g = ch(
            m(&[&[-1.0, 0.0], &[0.0, -3.0]]),
            Matrix::eye(2),
            m(&[&[1.0, 0.0], &[0.0, 2.0]]),
            Matrix::zeros(2, 2),
        );
        for w in [0.0, 1.0, 10.0] {
            let s = singular_values_response(&g, &[w]).unwrap().remove(0);
            let mut e = [1.0 / (w * w + 1.0f64).sqrt(), 2.0 / (w * w + 9.0f64).sqrt()];
            e.sort_by(|x, y| y.total_cmp(x));
            assert_eq!(s.len(), 2);
            for (x, y) in s.iter().zip(&e) {
                assert!((x - y).abs() < 1e-14, "{w}: {s:?} vs {e:?}");
            }
        }
    }

    /// A stiff pair, poles −a = −1 and −b = −10⁶: G(s) = ab/((s + a)(s + b)), by
    /// partial fractions the step response is y(t) = 1 − (b e^{−at} − a e^{−bt})/(b − a)
    /// (by hand: y(0) = 0, y' (0) = 0, y(∞) = 1). The step h = 6/1000 is 6000 times
    /// the fast time constant (explicit Euler would multiply the fast mode by
    /// |1 − 6000| per step); the exact discretisation stays accurate to 1e-9: the
    /// companion realisation's eigenvector basis has a condition number of about
    /// b = 10⁶, so u·10⁶ ≈ 2e-10 is the accuracy any method gets from these data
    /// (measured: 9e-11).
    #[test]
    fn a_stiff_pair_still_gives_the_exact_step_response() {
        let (a, b) = (1.0, 1e6);
        let g = ch(
            m(&[&[0.0, 1.0], &[-a * b, -(a + b)]]),
            m(&[&[0.0], &[1.0]]),
            m(&[&[a * b, 0.0]]),
            m(&[&[0.0]]),
        );
        let t_end = step_horizon(&systems::eigenvalues(&g.a).unwrap());
        assert!((t_end - 6.0).abs() < 1e-9, "{t_end}");
        let r = step_response(&g, t_end, STEPS).unwrap();
        let mut worst = 0.0f64;
        for (t, y) in r.t.iter().zip(&r.y[0]) {
            let exact = 1.0 - (b * (-a * t).exp() - a * (-b * t).exp()) / (b - a);
            worst = worst.max((y[0] - exact).abs());
        }
        assert!(worst < 1e-9, "largest error {worst:e}");
    }

    /// e^{A} for A = [0, θ; −θ, 0] is the rotation [cos θ, sin θ; −sin θ, cos θ] (by
    /// hand), here with a norm (θ = 40) that needs scaling and squaring.
    #[test]
    fn expm_of_a_rotation_generator() {
        let th = 40.0f64;
        let e = expm(&m(&[&[0.0, th], &[-th, 0.0]])).unwrap();
        let exact = [th.cos(), th.sin(), -th.sin(), th.cos()];
        for (x, y) in e.data.iter().zip(&exact) {
            assert!((x - y).abs() < 1e-12, "{:?} vs {exact:?}", e.data);
        }
        assert!(expm(&m(&[&[f64::NAN]])).is_err());
        assert!(expm(&m(&[&[1.0, 2.0]])).is_err());
    }

    /// D feeds through at once: G = 1/(s+1) + 2 has y(0) = 2, y(∞) = 3 (by hand).
    #[test]
    fn feedthrough_appears_at_time_zero() {
        let g = ch(m(&[&[-1.0]]), m(&[&[1.0]]), m(&[&[1.0]]), m(&[&[2.0]]));
        let r = step_response(&g, 40.0, 100).unwrap();
        assert_eq!(r.y[0][0][0], 2.0);
        assert!((r.y[0][100][0] - 3.0).abs() < 1e-15 + (-40.0f64).exp());
    }

    fn call(constraint: &str, kind: Construct, args: Vec<Option<Matrix>>) -> ConstructCall {
        ConstructCall {
            constraint: constraint.into(),
            kind,
            args,
        }
    }

    /// The argument order of the prelude (`disk(X, PA, c, r)`, `halfplane(X, PA,
    /// alpha)`, `hinf(PA, PB, C, D, g)`, `hinf2(.., g2)`, lmi-dsl/src/prelude.lmi) read
    /// off the closed-loop calls; calls on another loop (a second synth), and calls
    /// with an argument that has no closed-loop meaning, are left out; a scalar 0 D
    /// becomes the zero block; hinf2's bound is sqrt(g2).
    #[test]
    fn loop_views_follow_the_prelude_and_their_loop() {
        let a = m(&[&[-1.0, 1.0], &[0.0, -2.0]]);
        let other = m(&[&[-20.0]]);
        let s = |v: f64| Some(Matrix::scalar(v));
        let (b, c) = (m(&[&[0.0], &[1.0]]), m(&[&[1.0, 0.0], &[0.0, 1.0]]));
        let calls = vec![
            call(
                "d",
                Construct::Disk,
                vec![Some(Matrix::eye(2)), Some(a.clone()), s(-1.0), s(5.0)],
            ),
            call(
                "h",
                Construct::HalfPlane,
                vec![Some(Matrix::eye(2)), Some(a.clone()), s(0.5)],
            ),
            call(
                "o",
                Construct::HalfPlane,
                vec![Some(Matrix::eye(1)), Some(other.clone()), s(3.0)],
            ),
            call(
                "x",
                Construct::Sector,
                vec![Some(Matrix::eye(2)), Some(a.clone()), None],
            ),
            call(
                "p",
                Construct::Hinf,
                vec![
                    Some(a.clone()),
                    Some(b.clone()),
                    Some(c.clone()),
                    s(0.0),
                    s(2.0),
                ],
            ),
            call(
                "q",
                Construct::Hinf2,
                vec![
                    Some(a.clone()),
                    Some(b.clone()),
                    Some(c.clone()),
                    s(0.0),
                    s(9.0),
                ],
            ),
        ];
        let v = loop_view(&calls, &a);
        assert_eq!(
            v.regions,
            vec![
                RegionBound {
                    constraint: "d".into(),
                    region: Region::Disk {
                        center: -1.0,
                        radius: 5.0
                    }
                },
                RegionBound {
                    constraint: "h".into(),
                    region: Region::HalfPlane { alpha: 0.5 }
                },
            ]
        );
        assert_eq!(v.channels.len(), 2);
        assert_eq!(v.channels[0].d, Matrix::zeros(2, 1));
        assert_eq!((v.channels[0].bound, v.channels[1].bound), (2.0, 3.0));
        let w = loop_view(&calls, &other);
        assert_eq!(w.regions.len(), 1);
        assert_eq!(w.regions[0].region, Region::HalfPlane { alpha: 3.0 });
        assert!(w.channels.is_empty());
    }

    /// An `h2_lyap(A, C)` pairs with the one `h2_gram(I, B, Z)` whose B has A's rows,
    /// as the H2 norm check pairs them: the channel is named `lyap+gram`, D = 0 of
    /// shape C.rows × B.cols, bound √tr Z = √(4 + 5) = 3 (by hand). With a second gram
    /// of the same size the pairing is ambiguous and the channel is left out (the
    /// check says `unchecked`).
    #[test]
    fn h2_channels_pair_as_the_h2_check_does() {
        let a = m(&[&[-1.0, 1.0], &[0.0, -2.0]]);
        let (b, c) = (m(&[&[0.0, 1.0], &[1.0, 0.0]]), m(&[&[1.0, 0.0]]));
        let z = m(&[&[4.0, 0.5], &[0.5, 5.0]]);
        let lyap = call(
            "l",
            Construct::H2Lyap,
            vec![Some(a.clone()), Some(c.clone())],
        );
        let gram = |n: &str| {
            call(
                n,
                Construct::H2Gram,
                vec![Some(Matrix::eye(2)), Some(b.clone()), Some(z.clone())],
            )
        };
        let v = loop_view(&[lyap.clone(), gram("g")], &a);
        assert_eq!(
            v.channels,
            vec![Channel {
                constraint: "l+g".into(),
                a: a.clone(),
                b: b.clone(),
                c: c.clone(),
                d: Matrix::zeros(1, 2),
                bound: 3.0,
                norm: Norm::H2,
            }]
        );
        assert!(v.regions.is_empty());
        let w = loop_view(&[lyap, gram("g"), gram("h")], &a);
        assert!(w.channels.is_empty());
    }

    /// The three readings of a construct call in an analysis spec, P = I, P = 0 and P
    /// at its value P₀ = [2, 1; 1, 3]: `hinf(P*A, P*B, C, D, g)` reads PA = A, 0,
    /// P₀A and is kept (with the P = I reading: A itself); `hinf(A'*P, ..)` reads A',
    /// 0, A'P₀ ≠ P₀A' (A, P₀ do not commute) and is refused; so is a call whose
    /// "free" argument changes with P, and a region whose X is not P.
    #[test]
    fn analysis_calls_are_kept_only_when_their_arguments_are_p_times_a_constant() {
        let a = m(&[&[0.0, 1.0], &[-1.0, -0.5]]);
        let (b, c) = (m(&[&[0.0], &[1.0]]), m(&[&[1.0, 0.0]]));
        let p0 = m(&[&[2.0, 1.0], &[1.0, 3.0]]);
        let z2 = Matrix::zeros(2, 2);
        let hinf = |pa: Matrix, pb: Matrix, g: f64| {
            call(
                "brl",
                Construct::Hinf,
                vec![
                    Some(pa),
                    Some(pb),
                    Some(c.clone()),
                    Some(Matrix::scalar(0.0)),
                    Some(Matrix::scalar(g)),
                ],
            )
        };
        let pm = |p: &Matrix, x: &Matrix| p.matmul(x).unwrap();
        let at_x = [hinf(pm(&p0, &a), pm(&p0, &b), 2.0)];
        let at_i = [hinf(a.clone(), b.clone(), 2.0)];
        let at_0 = [hinf(z2.clone(), Matrix::zeros(2, 1), 2.0)];
        let kept = calls_on_p(&at_x, &at_i, &at_0, &p0);
        assert_eq!(kept.len(), 1);
        assert_eq!(state_matrix(&kept[0]), Some(&a));
        let at = a.transpose();
        let wrong = [hinf(pm(&at, &p0), pm(&p0, &b), 2.0)];
        let wrong_i = [hinf(at.clone(), b.clone(), 2.0)];
        assert!(calls_on_p(&wrong, &wrong_i, &at_0, &p0).is_empty());
        let moving = [hinf(a.clone(), b.clone(), 3.0)];
        assert!(calls_on_p(&at_x, &moving, &at_0, &p0).is_empty());
        let region = |x: Matrix, pa: Matrix| {
            call(
                "r",
                Construct::HalfPlane,
                vec![Some(x), Some(pa), Some(Matrix::scalar(0.1))],
            )
        };
        let good = calls_on_p(
            &[region(p0.clone(), pm(&p0, &a))],
            &[region(Matrix::eye(2), a.clone())],
            &[region(z2.clone(), z2.clone())],
            &p0,
        );
        assert_eq!(good.len(), 1);
        let bad = calls_on_p(
            &[region(Matrix::eye(2), pm(&p0, &a))],
            &[region(Matrix::eye(2), a.clone())],
            &[region(Matrix::eye(2), z2.clone())],
            &p0,
        );
        assert!(bad.is_empty());
    }

    /// The horizon: the slowest decaying pole sets it; a pole on the axis falls back to
    /// the slowest modulus; no pole at all gives 10 s (the documented rules).
    #[test]
    fn step_horizons() {
        assert_eq!(
            step_horizon(&[(-1e6, 0.0), (-0.5, 2.0), (-0.5, -2.0)]),
            12.0
        );
        assert_eq!(step_horizon(&[(0.0, 3.0), (0.0, -3.0)]), 2.0);
        assert_eq!(step_horizon(&[]), 10.0);
        assert_eq!(step_horizon(&[(0.0, 0.0)]), 10.0);
    }
}
