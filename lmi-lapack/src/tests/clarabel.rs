//! End to end: small SDPs with hand-derived optima solved by Clarabel's `DefaultSolver` with
//! `PSDTriangleConeT`, so that Clarabel's own calls go through this provider.
use super::householder_sym;
use crate::{CALLS, Sym, ensure_linked};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
    SupportedConeT::PSDTriangleConeT,
};
use std::sync::atomic::Ordering;

/// Position of (i, j), i ≤ j, in Clarabel's svec: upper triangle, column by column.
fn svec_index(i: usize, j: usize) -> usize {
    j * (j + 1) / 2 + i
}

/// svec of a symmetric matrix: off-diagonal entries scaled by √2 (Clarabel's convention,
/// `mat_to_svec` in clarabel-0.11.1/src/algebra/dense/matrix_math.rs).
fn svec(c: &[Vec<f64>]) -> Vec<f64> {
    let n = c.len();
    let mut v = vec![0.0; n * (n + 1) / 2];
    for j in 0..n {
        for i in 0..=j {
            v[svec_index(i, j)] = if i == j {
                c[i][j]
            } else {
                std::f64::consts::SQRT_2 * c[i][j]
            };
        }
    }
    v
}

/// Solves `min qᵀx s.t. A x + s = b, s ∈ cones` and returns (status, objective, x).
fn solve(
    q: Vec<f64>,
    a: &CscMatrix<f64>,
    b: &[f64],
    cones: &[SupportedConeT<f64>],
) -> (SolverStatus, f64, Vec<f64>) {
    ensure_linked();
    let n = q.len();
    let p = CscMatrix::<f64>::zeros((n, n));
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .build()
        .expect("valid settings");
    let mut solver = DefaultSolver::new(&p, &q, a, b, cones, settings).expect("valid problem");
    solver.solve();
    let sol = &solver.solution;
    (sol.status, sol.obj_val, sol.x.clone())
}

fn calls(sym: Sym) -> usize {
    CALLS[sym as usize].load(Ordering::Relaxed)
}

#[test]
fn two_by_two_lmi_has_optimum_one() {
    // min x s.t. [[x, 1], [1, x]] ⪰ 0. The eigenvalues are x ± 1, so the constraint is
    // x ≥ 1 and the optimum is x = 1 (hand derivation).
    // s = b - A x = svec([[x, 1], [1, x]]) = (x, √2, x).
    let a = CscMatrix::new(3, 1, vec![0, 2], vec![0, 2], vec![-1.0, -1.0]);
    let b = [0.0, std::f64::consts::SQRT_2, 0.0];
    let before = calls(Sym::Dgemm);
    let (status, obj, x) = solve(vec![1.0], &a, &b, &[PSDTriangleConeT(2)]);
    assert_eq!(status, SolverStatus::Solved);
    assert!(
        (x[0] - 1.0).abs() < 1e-6 && (obj - 1.0).abs() < 1e-6,
        "x = {}",
        x[0]
    );
    assert!(calls(Sym::Dgemm) > before, "Clarabel did not call dgemm_");
}

#[test]
fn largest_eigenvalue_by_sdp() {
    // min t s.t. t I - C ⪰ 0 has optimum λ_max(C). C = Q diag(3, 1, -2, -5) Q with the
    // reflector Q = I - ½·11ᵀ has λ_max = 3 exactly (hand derivation, see householder_sym).
    let c = householder_sym(&[3.0, 1.0, -2.0, -5.0]);
    let n = 4;
    let dim = n * (n + 1) / 2;
    // s = b - A t = t·svec(I) - svec(C): A = -svec(I), b = -svec(C).
    let diag: Vec<usize> = (0..n).map(|i| svec_index(i, i)).collect();
    let a = CscMatrix::new(dim, 1, vec![0, n], diag, vec![-1.0; n]);
    let b: Vec<f64> = svec(&c).iter().map(|v| -v).collect();
    let before = calls(Sym::Dsyevr);
    let (status, obj, _) = solve(vec![1.0], &a, &b, &[PSDTriangleConeT(n)]);
    assert_eq!(status, SolverStatus::Solved);
    assert!((obj - 3.0).abs() < 1e-6, "objective {obj}");
    // n = 4 is above Clarabel's closed-form 3×3 special cases: the eigensolver is ours.
    assert!(calls(Sym::Dsyevr) > before, "Clarabel did not call dsyevr_");
}

/// min tr X s.t. X ⪰ 0 and X ⪰ C. Optimum: the sum of the positive eigenvalues of C.
///
/// Hand derivation: with P the projector on C's positive eigenspace, X ⪰ C gives
/// P X P ⪰ P C P = C₊ and X ⪰ 0 gives (I-P) X (I-P) ⪰ 0, so tr X = tr PXP + tr (I-P)X(I-P)
/// ≥ tr C₊; X = C₊ is feasible and attains it.
fn trace_above(lambda: &[f64]) -> f64 {
    let c = householder_sym(lambda);
    let n = lambda.len();
    let dim = n * (n + 1) / 2;
    // Variables x = svec(X). Cone 1: s = x (A = -I, b = 0). Cone 2: s = x - svec(C).
    let colptr: Vec<usize> = (0..=dim).map(|j| 2 * j).collect();
    let rowval: Vec<usize> = (0..dim).flat_map(|j| [j, dim + j]).collect();
    let a = CscMatrix::new(2 * dim, dim, colptr, rowval, vec![-1.0; 2 * dim]);
    let mut b = vec![0.0; dim];
    b.extend(svec(&c).iter().map(|v| -v));
    let mut q = vec![0.0; dim];
    for i in 0..n {
        q[svec_index(i, i)] = 1.0;
    }
    let (status, obj, _) = solve(q, &a, &b, &[PSDTriangleConeT(n), PSDTriangleConeT(n)]);
    assert_eq!(status, SolverStatus::Solved);
    obj
}

#[test]
fn trace_minimisation_above_a_matrix_4x4() {
    let obj = trace_above(&[3.0, -5.0, 1.0, -2.0]);
    assert!((obj - 4.0).abs() < 1e-6, "objective {obj}");
}

#[test]
fn trace_minimisation_above_a_matrix_8x8() {
    // Q = I - ¼·11ᵀ for n = 8; positive eigenvalues 4 + 2.5 + 1 + 0.5 = 8.
    let obj = trace_above(&[4.0, -1.0, 2.5, -2.0, 1.0, -3.0, 0.5, -6.0]);
    assert!((obj - 8.0).abs() < 1e-6, "objective {obj}");
}
