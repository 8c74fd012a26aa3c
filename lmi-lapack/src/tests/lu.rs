//! `dgesv_`: A X = B, P A = L U with LAPACK's pivot convention, hand-derived pivots and
//! singular cases, info codes.
use super::*;
use crate::dgesv_;

fn gesv(a: &mut Padded, b: &mut Padded, ipiv: &mut [c_int]) -> c_int {
    let mut info = -77;
    // SAFETY: `a` is n × n, `b` n × nrhs, `ipiv` holds n integers.
    unsafe {
        dgesv_(
            &ci(a.rows),
            &ci(b.cols),
            a.ptr_mut(),
            &a.ldi(),
            ipiv.as_mut_ptr(),
            b.ptr_mut(),
            &b.ldi(),
            &mut info,
        )
    };
    info
}

/// Applies LAPACK's interchanges (row i ↔ row ipiv[i]-1, in order) to a dense matrix.
fn permute(a: &mut [Vec<f64>], ipiv: &[c_int]) {
    for (i, &p) in ipiv.iter().enumerate() {
        a.swap(i, (p - 1) as usize);
    }
}

#[test]
fn gesv_solves_and_its_factors_reconstruct_pa() {
    let mut rng = Rng(40);
    for n in [1, 2, 5, 30, 130, 200] {
        for nrhs in [0, 1, 4] {
            let a0 = Padded::random(n, n, 2, &mut rng);
            let b0 = Padded::random(n, nrhs, 1, &mut rng);
            let (mut a, mut b) = (a0.clone(), b0.clone());
            let mut ipiv = vec![0; n];
            assert_eq!(gesv(&mut a, &mut b, &mut ipiv), 0);
            for (i, &p) in ipiv.iter().enumerate() {
                assert!(ci(i) < p && p <= ci(n), "ipiv[{i}] = {p} out of range");
            }
            // P A = L U.
            let f = a.dense();
            let l: Vec<Vec<f64>> = (0..n)
                .map(|i| {
                    (0..n)
                        .map(|j| {
                            if i == j {
                                1.0
                            } else if i > j {
                                f[i][j]
                            } else {
                                0.0
                            }
                        })
                        .collect()
                })
                .collect();
            let u: Vec<Vec<f64>> = (0..n)
                .map(|i| (0..n).map(|j| if i <= j { f[i][j] } else { 0.0 }).collect())
                .collect();
            // Partial pivoting keeps every multiplier at most 1 in magnitude.
            assert!(l.iter().flatten().all(|x| x.abs() <= 1.0));
            let mut pa = a0.dense();
            permute(&mut pa, &ipiv);
            assert!(
                max_diff(&matmul(&l, &u), &pa) <= tol(n, n as f64),
                "P A != L U, n={n}"
            );
            // A X = B, judged by the residual relative to ‖A‖‖X‖.
            let x = b.dense();
            let scale = max_abs(&a0.dense()) * max_abs(&x).max(1.0) * n as f64;
            assert!(max_diff(&matmul(&a0.dense(), &x), &b0.dense()) <= tol(n, scale));
            assert!(a.padding_intact() && b.padding_intact());
        }
    }
}

#[test]
fn gesv_hand_examples() {
    // Clarabel's own LU test data (src/algebra/dense/blas/lu.rs); X checked by hand:
    // A·[1, 0, -2]ᵀ = [3 - 8, 2 - 4, 4 - 6] = [-5, -2, -2].
    let mut a = Padded::from_rows(&[&[3., 2., 4.], &[2., 0., 2.], &[4., 2., 3.]], 1);
    let mut b = Padded::from_rows(&[&[-5., 13.], &[-2., 4.], &[-2., 9.]], 1);
    let mut ipiv = [0; 3];
    assert_eq!(gesv(&mut a, &mut b, &mut ipiv), 0);
    let want = [[1., -1.], [0., 2.], [-2., 3.]];
    for i in 0..3 {
        for j in 0..2 {
            assert!((b.get(i, j) - want[i][j]).abs() <= 1e-14);
        }
    }
    // Pivots by hand: column 1's largest |a| is 4 in row 3; after the swap and elimination
    // column 2 below the diagonal is [-1, 0.5], largest in row 2; the last step is trivial.
    assert_eq!(ipiv, [3, 2, 3]);

    // A permutation matrix: X is B with its rows swapped, ipiv = [2, 2].
    let mut a = Padded::from_rows(&[&[0., 1.], &[1., 0.]], 0);
    let mut b = Padded::from_rows(&[&[5.], &[7.]], 0);
    let mut ipiv = [0; 2];
    assert_eq!(gesv(&mut a, &mut b, &mut ipiv), 0);
    assert_eq!(ipiv, [2, 2]);
    assert_eq!(b.dense(), vec![vec![7.], vec![5.]]);
}

#[test]
fn gesv_reports_exact_singularity_like_the_reference() {
    // Step 1 pivots on 4 (row 2): rows become [4,2,2], [2,1,1], [0,0,1]; elimination with
    // multipliers 0.5 and 0 zeroes the middle row, so U(2,2) = 0 exactly: info = 2. The
    // reference continues: column 2's candidates are [0, 0] (ipiv 2, no scaling), column 3
    // pivots on 1. B is not touched.
    let mut a = Padded::from_rows(&[&[2., 1., 1.], &[4., 2., 2.], &[0., 0., 1.]], 1);
    let b0 = Padded::from_rows(&[&[1.], &[2.], &[3.]], 1);
    let mut b = b0.clone();
    let mut ipiv = [0; 3];
    assert_eq!(gesv(&mut a, &mut b, &mut ipiv), 2);
    assert_eq!(ipiv, [2, 2, 3]);
    assert_eq!(
        a.dense(),
        vec![vec![4., 2., 2.], vec![0.5, 0., 0.], vec![0., 0., 1.]]
    );
    assert_eq!(b.bits(), b0.bits());

    // Rank one: [[1, 2], [2, 4]] pivots on 2, then 2 - 0.5·4 = 0: info = 2.
    let mut a = Padded::from_rows(&[&[1., 2.], &[2., 4.]], 0);
    let mut b = Padded::from_rows(&[&[1.], &[1.]], 0);
    let mut ipiv = [0; 2];
    assert_eq!(gesv(&mut a, &mut b, &mut ipiv), 2);
    assert_eq!(ipiv, [2, 2]);
    // A zero first column: info = 1.
    let mut a = Padded::from_rows(&[&[0., 1.], &[0., 3.]], 0);
    assert_eq!(gesv(&mut a, &mut b, &mut ipiv), 1);
    assert_eq!(ipiv[0], 1);
}

#[test]
fn gesv_argument_errors_and_empty() {
    let mut a = Padded::filled(2, 2, 0, 1.0);
    let mut b = Padded::filled(2, 1, 0, 1.0);
    let mut ipiv = [0; 2];
    let mut info = 0;
    // SAFETY: valid pointers; each call has one deliberate argument error.
    unsafe {
        dgesv_(
            &-1,
            &1,
            a.ptr_mut(),
            &2,
            ipiv.as_mut_ptr(),
            b.ptr_mut(),
            &2,
            &mut info,
        );
        assert_eq!(info, -1);
        dgesv_(
            &2,
            &-1,
            a.ptr_mut(),
            &2,
            ipiv.as_mut_ptr(),
            b.ptr_mut(),
            &2,
            &mut info,
        );
        assert_eq!(info, -2);
        dgesv_(
            &2,
            &1,
            a.ptr_mut(),
            &1,
            ipiv.as_mut_ptr(),
            b.ptr_mut(),
            &2,
            &mut info,
        );
        assert_eq!(info, -4);
        dgesv_(
            &2,
            &1,
            a.ptr_mut(),
            &2,
            ipiv.as_mut_ptr(),
            b.ptr_mut(),
            &1,
            &mut info,
        );
        assert_eq!(info, -7);
        info = 5;
        dgesv_(
            &0,
            &1,
            a.ptr_mut(),
            &1,
            ipiv.as_mut_ptr(),
            b.ptr_mut(),
            &1,
            &mut info,
        );
        assert_eq!(info, 0);
    }
    assert!(a.data.iter().chain(&b.data).all(|&x| x == 1.0));
    assert_eq!(ipiv, [0, 0]);
}
