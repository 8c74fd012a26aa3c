//! Rescaling: an exact change of coordinates of the conic problem, chosen from the
//! data and, in a second pass, from a first solution.
//!
//! Stage: inside [`crate::strategy`], between [`crate::compile`] and
//! [`crate::solve`]. Input: a [`ConicProblem`]; output: a [`Scaling`], which maps
//! the problem to a scaled one ([`Scaling::apply`]) and the solver's answer back
//! ([`Scaling::unscale`]).
//!
//! The transformation, with positive diagonal `Dx` (variables), `E` (rows) and a
//! positive scalar `σ` (objective):
//! ```text
//! x = Dx·x̃,   Ã = E·A·Dx,   b̃ = E·b,   q̃ = σ·Dx·q,   s̃ = E·s,   z̃ = σ·E⁻¹·z
//! ```
//! `Zero` and `Nonneg` rows may be scaled independently. A `Psd(n)` cone may only
//! be scaled by a congruence `S ↦ T S T` with `T = diag(t)` positive, which keeps
//! the cone: its svec row of entry `(i,j)` is multiplied by `tᵢtⱼ` (the √2 of the
//! off-diagonal rows, see [`crate::svec`], is untouched because congruence by a
//! diagonal acts entry by entry). This is what Clarabel's own equilibration cannot
//! do: it rectifies the scaling of a PSD cone to one scalar (the mean of its row
//! scalings, `clarabel-0.11.1/src/solver/core/cones/psdtrianglecone.rs`,
//! `rectify_equilibration`) and bounds every factor to `[1e-4, 1e4]`
//! (`equilibrate_min_scaling`/`equilibrate_max_scaling`), so an LMI that mixes
//! `1e10` and `1e-11` blocks reaches the interior-point method almost unscaled.
//!
//! Every factor is rounded to a power of two, so `Ã`, `b̃`, `q̃` are the exact
//! images of the data (no rounding) and `x = Dx·x̃` is exact: the scaled problem is
//! the same problem in other units, and the answer is mapped back without loss.
//! Verification never looks at the scaled problem.
//!
//! Choice of the factors:
//! - **data pass** ([`equilibrate`]): a Ruiz iteration (Ruiz, "A scaling algorithm
//!   to equilibrate both rows and columns norms in matrices", RAL-TR-2001-034) on
//!   the augmented matrix `[A b]`: alternately divide each column (variable) by the
//!   square root of its largest entry and each row by the square root of its
//!   largest entry, where for a PSD cone the "row" of index `i` is the set of svec
//!   rows `(i,j)` for all `j` (entries read as matrix entries, i.e. without the √2)
//!   and the factor goes into `tᵢ`. `b` takes part as one more column whose factor
//!   is folded into `E` and `Dx` at the end (scaling `b` by `β` is the same as
//!   `E ↦ βE`, `Dx ↦ Dx/β`), so constants and coefficients in a row are balanced
//!   together. The objective is scaled so that `max |q̃| = 1`;
//! - **solution pass** ([`from_solution`]): variables in the units of a first
//!   solution, `dxₖ ≈ max(|xₖ|, 1e-3·max_{k' ∈ decl(k)} |xₖ'|)` (the floor keeps a
//!   variable that is zero at the solution in the units of its declaration), then
//!   the rows re-equilibrated (the row part of the Ruiz iteration, with `Dx`
//!   fixed).
//!
//! Strict margins are part of `b` (`−μ·dᵢ` on the diagonal rows), so the scaled
//! problem imposes `T(M − μD)T ⪰ 0`, the same relative margin in scaled units: the
//! margin stays defined in the original units and is transformed with the cone.

use std::ops::Range;

use crate::conic::{Cone, ConicProblem};
use crate::solve::{Certificate, RawSolution};
use crate::svec;

/// Ruiz iterations of the data pass.
pub const RUIZ_ITERATIONS: usize = 30;

/// Relative floor of the solution pass (see the module docs).
pub const SOLUTION_FLOOR: f64 = 1e-3;

/// A positive diagonal change of coordinates (all factors powers of two).
#[derive(Clone, Debug, PartialEq)]
pub struct Scaling {
    /// `Dx`, one per unknown.
    pub dx: Vec<f64>,
    /// `E`, one per row (for a PSD cone `tᵢtⱼ` on the row of entry `(i,j)`).
    pub e: Vec<f64>,
    /// `σ`.
    pub sigma: f64,
    /// The congruence `t` of every PSD cone (`None` for other cones), by cone.
    pub congruence: Vec<Option<Vec<f64>>>,
}

/// Smallest and largest nonzero magnitude of a sequence (`None` when all are zero).
pub fn magnitude_range(vals: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = vals
        .filter(|v| *v != 0.0 && v.is_finite())
        .map(f64::abs)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    lo.is_finite().then_some((lo, hi))
}

/// Smallest and largest magnitude.
pub type Span = (f64, f64);

/// The coefficient ranges of a conic problem, for the report.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ranges {
    /// `|A|` over stored coefficients.
    pub a: Option<(f64, f64)>,
    /// `|b|` over nonzero entries.
    pub b: Option<(f64, f64)>,
}

impl Ranges {
    pub fn of(conic: &ConicProblem) -> Self {
        Ranges {
            a: magnitude_range(conic.a_val.iter().copied()),
            b: magnitude_range(conic.b.iter().copied()),
        }
    }

    /// `max|A| / min|A|` (1 when A is empty).
    pub fn a_ratio(&self) -> f64 {
        self.a.map_or(1.0, |(lo, hi)| hi / lo)
    }
}

/// The nearest power of two of a positive finite number (1 otherwise), clamped to
/// `[2⁻³⁰⁰, 2³⁰⁰]` so that the scaled data stay far from overflow and underflow.
pub fn pow2(v: f64) -> f64 {
    if !(v > 0.0 && v.is_finite()) {
        return 1.0;
    }
    let k = v.log2().round().clamp(-300.0, 300.0) as i32;
    2f64.powi(k)
}

/// The cone structure of a problem: for every row, its cone and (for PSD cones)
/// its matrix entry.
struct Layout {
    /// Per row: `Some((cone, i, j))` for PSD rows, `None` for LP rows.
    psd: Vec<Option<(usize, usize, usize)>>,
    /// Per cone: its rows and, for PSD cones, `n`.
    cones: Vec<(Range<usize>, Option<usize>)>,
}

impl Layout {
    fn of(conic: &ConicProblem) -> Self {
        let mut psd = vec![None; conic.n_rows()];
        let mut cones = Vec::with_capacity(conic.cones.len());
        for (c, (cone, rows)) in conic.cones.iter().zip(conic.cone_ranges()).enumerate() {
            match *cone {
                Cone::Psd(n) => {
                    for (k, r) in rows.clone().enumerate() {
                        let (i, j) = svec::coord(k);
                        psd[r] = Some((c, i, j));
                    }
                    cones.push((rows, Some(n)));
                }
                _ => cones.push((rows, None)),
            }
        }
        Layout { psd, cones }
    }

    /// The factor that turns a stored row value into a matrix entry (1/√2 off the
    /// diagonal of a PSD cone, 1 otherwise).
    fn entry_factor(&self, r: usize) -> f64 {
        match self.psd[r] {
            Some((_, i, j)) => 1.0 / svec::scale(i, j),
            None => 1.0,
        }
    }
}

impl Scaling {
    /// No scaling at all.
    pub fn identity(conic: &ConicProblem) -> Self {
        Scaling {
            dx: vec![1.0; conic.n_vars],
            e: vec![1.0; conic.n_rows()],
            sigma: 1.0,
            congruence: conic
                .cones
                .iter()
                .map(|c| match c {
                    Cone::Psd(n) => Some(vec![1.0; *n]),
                    _ => None,
                })
                .collect(),
        }
    }

    pub fn is_identity(&self) -> bool {
        self.sigma == 1.0 && self.dx.iter().chain(&self.e).all(|&v| v == 1.0)
    }

    /// The scaled problem (exact: every factor is a power of two). `obj_sign` and
    /// `obj_const` are copied; the user objective of a scaled point is
    /// `obj_sign·q̃ᵀx̃/σ + obj_const`.
    pub fn apply(&self, conic: &ConicProblem) -> ConicProblem {
        let mut out = conic.clone();
        for r in 0..conic.n_rows() {
            for p in conic.a_ptr[r]..conic.a_ptr[r + 1] {
                out.a_val[p] = conic.a_val[p] * self.e[r] * self.dx[conic.a_col[p]];
            }
            out.b[r] = conic.b[r] * self.e[r];
        }
        for (k, q) in out.q.iter_mut().enumerate() {
            *q *= self.sigma * self.dx[k];
        }
        out
    }

    /// The solver's answer on the scaled problem, mapped back to the coordinates
    /// of `conic` (the unscaled problem): `x = Dx·x̃`, `s = E⁻¹s̃`, `z = E·z̃/σ`,
    /// objectives divided by `σ`; certificates recomputed on the unscaled data.
    /// The residuals `r_prim`, `r_dual` stay the solver's (scaled) ones.
    pub fn unscale(&self, conic: &ConicProblem, raw: &RawSolution) -> RawSolution {
        let mut out = raw.clone();
        out.x = raw.x.iter().zip(&self.dx).map(|(x, d)| x * d).collect();
        out.s = raw.s.iter().zip(&self.e).map(|(s, e)| s / e).collect();
        out.z = raw
            .z
            .iter()
            .zip(&self.e)
            .map(|(z, e)| z * e / self.sigma)
            .collect();
        out.obj_primal = raw.obj_primal / self.sigma;
        out.obj_dual = raw.obj_dual / self.sigma;
        out.certificate = raw.certificate.map(|c| match c {
            Certificate::PrimalInfeasible { .. } => Certificate::PrimalInfeasible {
                b_dot_z: out.z.iter().zip(&conic.b).map(|(z, b)| z * b).sum(),
            },
            Certificate::DualInfeasible { .. } => Certificate::DualInfeasible {
                q_dot_x: out.x.iter().zip(&conic.q).map(|(x, q)| x * q).sum(),
            },
        });
        out
    }

    /// Composition: first `self`, then `then` on the problem scaled by `self`.
    pub fn compose(&self, then: &Scaling) -> Scaling {
        Scaling {
            dx: self.dx.iter().zip(&then.dx).map(|(a, b)| a * b).collect(),
            e: self.e.iter().zip(&then.e).map(|(a, b)| a * b).collect(),
            sigma: self.sigma * then.sigma,
            congruence: self
                .congruence
                .iter()
                .zip(&then.congruence)
                .map(|(a, b)| match (a, b) {
                    (Some(a), Some(b)) => Some(a.iter().zip(b).map(|(x, y)| x * y).collect()),
                    _ => None,
                })
                .collect(),
        }
    }

    /// Smallest and largest factor of `Dx` and of the congruences, for the report.
    pub fn factor_ranges(&self) -> (Option<Span>, Option<Span>) {
        let t = self
            .congruence
            .iter()
            .flatten()
            .flat_map(|t| t.iter().copied());
        (magnitude_range(self.dx.iter().copied()), magnitude_range(t))
    }
}

/// Working state of a Ruiz iteration: the current factors (not yet powers of 2).
struct Ruiz<'a> {
    conic: &'a ConicProblem,
    layout: Layout,
    dx: Vec<f64>,
    /// LP rows: the row factor; PSD rows: unused (derived from `t`).
    row: Vec<f64>,
    /// Per cone, the congruence (PSD cones only).
    t: Vec<Vec<f64>>,
    /// The factor of the `b` column.
    beta: f64,
    include_b: bool,
}

impl<'a> Ruiz<'a> {
    fn new(conic: &'a ConicProblem, dx: Vec<f64>, include_b: bool) -> Self {
        let layout = Layout::of(conic);
        let t = layout
            .cones
            .iter()
            .map(|(_, n)| vec![1.0; n.unwrap_or(0)])
            .collect();
        Ruiz {
            conic,
            layout,
            dx,
            row: vec![1.0; conic.n_rows()],
            t,
            beta: 1.0,
            include_b,
        }
    }

    fn e(&self, r: usize) -> f64 {
        match self.layout.psd[r] {
            Some((c, i, j)) => self.t[c][i] * self.t[c][j],
            None => self.row[r],
        }
    }

    /// One column step: every variable (and `b`) divided by √(largest entry).
    fn column_step(&mut self) {
        let conic = self.conic;
        let mut norm = vec![0.0f64; conic.n_vars];
        let mut bnorm = 0.0f64;
        for r in 0..conic.n_rows() {
            let f = self.e(r) * self.layout.entry_factor(r);
            for (c, v) in conic.row(r) {
                norm[c] = norm[c].max((v * f * self.dx[c]).abs());
            }
            bnorm = bnorm.max((conic.b[r] * f * self.beta).abs());
        }
        for (d, n) in self.dx.iter_mut().zip(&norm) {
            if *n > 0.0 && n.is_finite() {
                *d /= n.sqrt();
            }
        }
        if self.include_b && bnorm > 0.0 && bnorm.is_finite() {
            self.beta /= bnorm.sqrt();
        }
    }

    /// One row step: every LP row and every PSD index divided by √(largest entry).
    fn row_step(&mut self) {
        let conic = self.conic;
        let mut rnorm = vec![0.0f64; conic.n_rows()];
        for (r, rn) in rnorm.iter_mut().enumerate() {
            let f = self.e(r) * self.layout.entry_factor(r);
            let mut m = conic
                .row(r)
                .fold(0.0f64, |a, (c, v)| a.max((v * self.dx[c]).abs()));
            if self.include_b {
                m = m.max((conic.b[r] * self.beta).abs());
            }
            *rn = m * f;
        }
        for ((row, &rn), psd) in self.row.iter_mut().zip(&rnorm).zip(&self.layout.psd) {
            if psd.is_none() && rn > 0.0 && rn.is_finite() {
                *row /= rn.sqrt();
            }
        }
        for (c, (rows, n)) in self.layout.cones.iter().enumerate() {
            let Some(n) = *n else { continue };
            let mut inorm = vec![0.0f64; n];
            for r in rows.clone() {
                let (_, i, j) = self.layout.psd[r].expect("a PSD row");
                inorm[i] = inorm[i].max(rnorm[r]);
                inorm[j] = inorm[j].max(rnorm[r]);
            }
            for (t, m) in self.t[c].iter_mut().zip(&inorm) {
                if *m > 0.0 && m.is_finite() {
                    *t /= m.sqrt();
                }
            }
        }
    }

    /// The factors rounded to powers of two, `β` folded in, the objective scaled.
    fn finish(self) -> Scaling {
        let conic = self.conic;
        let beta = pow2(self.beta);
        let t: Vec<Vec<f64>> = self
            .t
            .iter()
            .map(|t| t.iter().map(|&v| pow2(v)).collect())
            .collect();
        let row: Vec<f64> = self.row.iter().map(|&v| pow2(v)).collect();
        let dx: Vec<f64> = self.dx.iter().map(|&d| pow2(d) / beta).collect();
        // Folding β: every row factor is multiplied by β (for a PSD cone that is
        // the congruence √β·T, and tᵢtⱼβ is still a power of two).
        let e: Vec<f64> = (0..conic.n_rows())
            .map(|r| {
                let base = match self.layout.psd[r] {
                    Some((c, i, j)) => t[c][i] * t[c][j],
                    None => row[r],
                };
                base * beta
            })
            .collect();
        let qmax = conic
            .q
            .iter()
            .zip(&dx)
            .fold(0.0f64, |a, (q, d)| a.max((q * d).abs()));
        let sigma = if qmax > 0.0 { pow2(1.0 / qmax) } else { 1.0 };
        let sqrt_beta = beta.sqrt();
        let congruence = self
            .layout
            .cones
            .iter()
            .zip(&t)
            .map(|((_, n), t)| n.map(|_| t.iter().map(|v| v * sqrt_beta).collect()))
            .collect();
        Scaling {
            dx,
            e,
            sigma,
            congruence,
        }
    }
}

/// The data pass (see the module docs): Ruiz on `[A b]` (`include_b`) or on `A`.
pub fn equilibrate(conic: &ConicProblem, include_b: bool) -> Scaling {
    let mut ruiz = Ruiz::new(conic, vec![1.0; conic.n_vars], include_b);
    for _ in 0..RUIZ_ITERATIONS {
        ruiz.column_step();
        ruiz.row_step();
    }
    ruiz.finish()
}

/// The solution pass (see the module docs). `x` is a point of `conic` (in its
/// unscaled coordinates) and `groups[k]` the declaration of unknown `k` (unknowns
/// of one declaration share the floor). Falls back to `fallback[k]` for an unknown
/// whose whole declaration is zero at `x`.
pub fn from_solution(
    conic: &ConicProblem,
    x: &[f64],
    groups: &[usize],
    fallback: &Scaling,
) -> Scaling {
    let ngroups = groups.iter().copied().max().map_or(0, |g| g + 1);
    let mut gmax = vec![0.0f64; ngroups];
    for (k, &g) in groups.iter().enumerate() {
        if x[k].is_finite() {
            gmax[g] = gmax[g].max(x[k].abs());
        }
    }
    let dx: Vec<f64> = (0..conic.n_vars)
        .map(|k| {
            let g = gmax[groups[k]];
            if g > 0.0 && x[k].is_finite() {
                x[k].abs().max(SOLUTION_FLOOR * g)
            } else {
                fallback.dx[k]
            }
        })
        .collect();
    let mut ruiz = Ruiz::new(conic, dx, true);
    // Only the rows (and b) move; the variables stay in the solution's units.
    for _ in 0..RUIZ_ITERATIONS {
        ruiz.row_step();
        let saved = ruiz.dx.clone();
        ruiz.column_step();
        ruiz.dx = saved;
    }
    ruiz.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 2x2 PSD cone over two unknowns with very different coefficients plus one
    /// nonneg row: s = svec([[1e10 x0, 1], [1, 1e-10 x1]]) and s = 3 − x0.
    fn small() -> ConicProblem {
        let mut p = ConicProblem::new(2);
        // (1,1): s = 0 − (−1e10) x0
        p.push_row(0.0, [(0, -1e10)]);
        // (1,2): s = √2·1
        p.push_row(svec::SQRT_2, []);
        // (2,2): s = 0 − (−1e-10) x1
        p.push_row(0.0, [(1, -1e-10)]);
        p.push_row(3.0, [(0, 1.0)]);
        p.cones = vec![Cone::Psd(2), Cone::Nonneg(1)];
        p.q = vec![1.0, 1e-6];
        p
    }

    #[test]
    fn scaled_slack_is_the_congruence_of_the_slack() {
        // For any x, s̃(x̃) = E s(x) with x = Dx x̃, and on the PSD cone
        // smat(s̃) = T smat(s) T: checked at a point by direct computation.
        let p = small();
        for include_b in [false, true] {
            let sc = equilibrate(&p, include_b);
            let ps = sc.apply(&p);
            ps.validate().unwrap();
            let xt = [0.7, -1.3];
            let x: Vec<f64> = xt.iter().zip(&sc.dx).map(|(a, d)| a * d).collect();
            let s = p.slack(&x);
            let st = ps.slack(&xt);
            let t = sc.congruence[0].as_ref().unwrap();
            let m = svec::smat(2, &s[0..3]);
            let mt = svec::smat(2, &st[0..3]);
            for i in 0..2 {
                for j in 0..2 {
                    let want = t[i] * m[i * 2 + j] * t[j];
                    assert!((mt[i * 2 + j] - want).abs() <= 1e-12 * want.abs().max(1e-300));
                }
            }
            assert!((st[3] - sc.e[3] * s[3]).abs() <= 1e-12 * s[3].abs());
            // Every factor is a power of two.
            for v in sc.dx.iter().chain(&sc.e).chain([&sc.sigma]) {
                assert_eq!(v.log2().fract(), 0.0, "{v}");
            }
        }
    }

    #[test]
    fn equilibration_balances_the_psd_cone() {
        // The congruence must bring 1e10 and 1e-10 on the diagonal of the cone to
        // within a factor 4 of each other (powers of two round by at most √2 per
        // factor), which a scalar scaling of the cone cannot do.
        let p = small();
        let ps = equilibrate(&p, false).apply(&p);
        let (lo, hi) = magnitude_range(ps.a_val.iter().copied()).unwrap();
        assert!(hi / lo <= 4.0, "range {lo}..{hi}");
    }

    #[test]
    fn unscale_inverts_apply() {
        let p = small();
        let sc = equilibrate(&p, true);
        let raw = RawSolution {
            status: crate::solve::Status::Solved,
            x: vec![2.0, 4.0],
            s: vec![1.0, 2.0, 3.0, 4.0],
            z: vec![0.5, 0.25, 1.0, 2.0],
            iterations: 1,
            solve_time_s: 0.0,
            obj_primal: 3.0,
            obj_dual: 3.0,
            r_prim: 0.0,
            r_dual: 0.0,
            certificate: None,
        };
        let back = sc.unscale(&p, &raw);
        for k in 0..2 {
            assert_eq!(back.x[k], raw.x[k] * sc.dx[k]);
        }
        // zᵀs is invariant up to σ: z̃ᵀs̃ = σ zᵀs.
        let zs: f64 = back.z.iter().zip(&back.s).map(|(a, b)| a * b).sum();
        let zts: f64 = raw.z.iter().zip(&raw.s).map(|(a, b)| a * b).sum();
        assert!((zts - sc.sigma * zs).abs() <= 1e-12 * zts.abs());
    }
}
