//! `dpotrf_`/`dpotrs_`: the factor reconstructs A, the other triangle is untouched, the solve
//! satisfies A X = B, and the info codes.
use super::*;
use crate::{dpotrf_, dpotrs_};

fn potrf(uplo: u8, a: &mut Padded) -> c_int {
    let mut info = 0;
    // SAFETY: `a` holds an n × n array with its leading dimension.
    unsafe { dpotrf_(&ch(uplo), &ci(a.rows), a.ptr_mut(), &a.ldi(), &mut info) };
    info
}

/// The triangular factor as full rows (zeros outside its triangle), read from the `upper`/lower
/// triangle of `a`: for `U` returns U, for `L` returns L.
fn factor(a: &Padded, upper: bool, n: usize) -> Vec<Vec<f64>> {
    (0..n)
        .map(|i| {
            (0..n)
                .map(|j| {
                    if (upper && i <= j) || (!upper && i >= j) {
                        a.get(i, j)
                    } else {
                        0.0
                    }
                })
                .collect()
        })
        .collect()
}

fn reconstruct(f: &[Vec<f64>], upper: bool) -> Vec<Vec<f64>> {
    if upper {
        matmul(&transpose(f), f)
    } else {
        matmul(f, &transpose(f))
    }
}

#[test]
fn potrf_reconstructs_a_and_leaves_the_other_triangle() {
    let mut rng = Rng(10);
    for n in [1, 2, 3, 5, 16, 40, 129, 250] {
        for uplo in [b'U', b'L', b'u', b'l'] {
            let upper = uplo.eq_ignore_ascii_case(&b'U');
            let full = spd(n, &mut rng);
            let mut a = padded(&full, 3);
            a.poison_other_triangle(upper);
            assert_eq!(potrf(uplo, &mut a), 0);
            let f = factor(&a, upper, n);
            for i in 0..n {
                assert!(f[i][i] > 0.0);
            }
            let err = max_diff(&reconstruct(&f, upper), &full);
            assert!(
                err <= tol(n, max_abs(&full)),
                "potrf n={n} {}: {err}",
                uplo as char
            );
            for j in 0..n {
                for i in 0..n {
                    if (upper && i > j) || (!upper && i < j) {
                        assert!(is_sentinel(a.get(i, j)), "potrf wrote outside its triangle");
                    }
                }
            }
            assert!(a.padding_intact());
        }
    }
}

#[test]
fn potrf_hand_example() {
    // [[4, 2], [2, 5]] = L Lᵀ with L = [[2, 0], [1, 2]] (by hand: 2² = 4, 2·1 = 2, 1 + 2² = 5).
    let mut a = Padded::from_rows(&[&[4., 2.], &[2., 5.]], 1);
    assert_eq!(potrf(b'L', &mut a), 0);
    assert_eq!((a.get(0, 0), a.get(1, 0), a.get(1, 1)), (2.0, 1.0, 2.0));
    assert_eq!(a.get(0, 1), 2.0, "upper triangle untouched");
}

#[test]
fn potrf_reports_the_first_bad_leading_minor() {
    // Orders 1..=lead form a random SPD block M; row/column `lead` is zero except
    // A[lead][lead] = -1, so the minor of order lead + 1 is det(M)·(-1) < 0: info = lead + 1.
    // The rows after it are arbitrary. (4, 7) runs the unblocked path, (45, 60) faer's.
    let mut rng = Rng(11);
    for (lead, n) in [(4, 7), (45, 60)] {
        let m = spd(lead, &mut rng);
        let mut full = sym_random(n, &mut rng);
        for i in 0..lead {
            for j in 0..lead {
                full[i][j] = m[i][j];
            }
            full[i][lead] = 0.0;
            full[lead][i] = 0.0;
        }
        full[lead][lead] = -1.0;
        for uplo in [b'L', b'U'] {
            let upper = uplo == b'U';
            let mut a = padded(&full, 2);
            a.poison_other_triangle(upper);
            assert_eq!(potrf(uplo, &mut a), ci(lead + 1));
            // The completed leading factor is there and reconstructs M.
            let f = factor(&a, upper, lead);
            assert!(max_diff(&reconstruct(&f, upper), &m) <= tol(lead, max_abs(&m)));
            // Entries of the failed part are as on entry.
            for j in 0..n {
                for i in 0..n {
                    let in_tri = if upper { i <= j } else { i >= j };
                    if in_tri && i.max(j) >= lead {
                        assert_eq!(a.get(i, j), full[i][j]);
                    } else if !in_tri {
                        assert!(is_sentinel(a.get(i, j)));
                    }
                }
            }
            assert!(a.padding_intact());
        }
    }
    // Hand example: [[1, 2], [2, 1]] has determinant -3: the minor of order 2 fails.
    let mut a = Padded::from_rows(&[&[1., 2.], &[2., 1.]], 0);
    assert_eq!(potrf(b'U', &mut a), 2);
    // A NaN pivot is not positive.
    let mut a = Padded::from_rows(&[&[f64::NAN]], 0);
    assert_eq!(potrf(b'L', &mut a), 1);
    let mut a = Padded::from_rows(&[&[0.0]], 0);
    assert_eq!(potrf(b'L', &mut a), 1);
}

#[test]
fn potrf_argument_errors_and_empty() {
    let mut a = Padded::filled(3, 3, 0, 1.0);
    let mut info = 0;
    // SAFETY: valid pointers; each call has one deliberate argument error.
    unsafe {
        dpotrf_(&ch(b'X'), &3, a.ptr_mut(), &3, &mut info);
        assert_eq!(info, -1);
        dpotrf_(&ch(b'L'), &-1, a.ptr_mut(), &3, &mut info);
        assert_eq!(info, -2);
        dpotrf_(&ch(b'L'), &3, a.ptr_mut(), &2, &mut info);
        assert_eq!(info, -4);
        info = 99;
        dpotrf_(&ch(b'L'), &0, std::ptr::null_mut(), &1, &mut info);
        assert_eq!(info, 0);
    }
    assert!(a.data.iter().all(|&x| x == 1.0));
}

#[test]
fn potrs_solves_with_the_factor() {
    let mut rng = Rng(12);
    for n in [1, 4, 20, 130] {
        for nrhs in [1, 3] {
            for uplo in [b'L', b'U'] {
                let upper = uplo == b'U';
                let full = spd(n, &mut rng);
                let mut a = padded(&full, 1);
                // potrs must not read the other triangle either.
                a.poison_other_triangle(upper);
                assert_eq!(potrf(uplo, &mut a), 0);
                let b0 = Padded::random(n, nrhs, 2, &mut rng);
                let mut b = b0.clone();
                let mut info = -5;
                // SAFETY: arrays of the advertised shapes.
                unsafe {
                    dpotrs_(
                        &ch(uplo),
                        &ci(n),
                        &ci(nrhs),
                        a.ptr(),
                        &a.ldi(),
                        b.ptr_mut(),
                        &b.ldi(),
                        &mut info,
                    )
                };
                assert_eq!(info, 0);
                let x = b.dense();
                let ax = matmul(&full, &x);
                let scale = max_abs(&full) * max_abs(&x);
                assert!(max_diff(&ax, &b0.dense()) <= tol(n, scale), "potrs n={n}");
                assert!(b.padding_intact());
            }
        }
    }
    // Argument errors.
    let a = Padded::filled(2, 2, 0, 1.0);
    let mut b = Padded::filled(2, 1, 0, 1.0);
    let mut info = 0;
    // SAFETY: valid pointers; each call has one deliberate argument error.
    unsafe {
        dpotrs_(&ch(b'L'), &2, &-1, a.ptr(), &2, b.ptr_mut(), &2, &mut info);
        assert_eq!(info, -3);
        dpotrs_(&ch(b'L'), &2, &1, a.ptr(), &2, b.ptr_mut(), &1, &mut info);
        assert_eq!(info, -7);
        dpotrs_(&ch(b'L'), &2, &1, a.ptr(), &1, b.ptr_mut(), &2, &mut info);
        assert_eq!(info, -5);
    }
    assert!(b.data.iter().all(|&x| x == 1.0));
}
