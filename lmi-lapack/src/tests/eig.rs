//! `dsyevr_`: A V = V diag(w), Vᵀ V = I, ascending order, the selections, workspace queries
//! and info codes.
use super::*;
use crate::dsyevr_;

struct Eig {
    info: c_int,
    m: usize,
    w: Vec<f64>,
    z: Padded,
    isuppz: Vec<c_int>,
}

/// Calls `dsyevr_` with exactly the workspace a query reports, as Clarabel does.
fn syevr(
    jobz: u8,
    range: u8,
    uplo: u8,
    a: &mut Padded,
    (vl, vu): (f64, f64),
    (il, iu): (c_int, c_int),
) -> Eig {
    let n = a.rows;
    let wantz = jobz.eq_ignore_ascii_case(&b'V');
    let mut z = if wantz {
        Padded::filled(n, n, 2, SENTINEL)
    } else {
        Padded::filled(1, 1, 0, SENTINEL)
    };
    let ldz = if wantz { z.ldi() } else { ci(n.max(1)) };
    let mut w = vec![SENTINEL; n.max(1)];
    let mut isuppz = vec![0; 2 * n.max(1)];
    let (mut m, mut info) = (-1, -77);
    let mut work = vec![0.0; 1];
    let mut iwork = vec![0; 1];
    for query in [true, false] {
        let (lwork, liwork) = if query {
            (-1, -1)
        } else {
            (work.len() as c_int, iwork.len() as c_int)
        };
        // SAFETY: every array has the size the arguments advertise.
        unsafe {
            dsyevr_(
                &ch(jobz),
                &ch(range),
                &ch(uplo),
                &ci(n),
                a.ptr_mut(),
                &a.ldi(),
                &vl,
                &vu,
                &il,
                &iu,
                &-1.0,
                &mut m,
                w.as_mut_ptr(),
                z.ptr_mut(),
                &ldz,
                isuppz.as_mut_ptr(),
                work.as_mut_ptr(),
                &lwork,
                iwork.as_mut_ptr(),
                &liwork,
                &mut info,
            )
        };
        if query {
            assert_eq!(info, 0);
            // The reference minimum sizes: 26n and 10n (1 for n <= 1).
            let (lw, liw) = if n <= 1 { (1, 1) } else { (26 * n, 10 * n) };
            assert!(work[0] >= lw as f64 && iwork[0] >= ci(liw));
            work = vec![0.0; work[0] as usize];
            iwork = vec![0; iwork[0] as usize];
        }
    }
    Eig {
        info,
        m: m.max(0) as usize,
        w,
        z,
        isuppz,
    }
}

/// Checks A V = V diag(w) and Vᵀ V = I on the first `m` pairs.
fn check_pairs(full: &[Vec<f64>], e: &Eig) {
    let n = full.len();
    let v: Vec<Vec<f64>> = (0..n)
        .map(|i| (0..e.m).map(|j| e.z.get(i, j)).collect())
        .collect();
    let av = matmul(full, &v);
    let vd: Vec<Vec<f64>> = (0..n)
        .map(|i| (0..e.m).map(|j| v[i][j] * e.w[j]).collect())
        .collect();
    let scale = max_abs(full).max(1.0);
    assert!(
        max_diff(&av, &vd) <= 4.0 * tol(n, scale),
        "A V != V diag(w)"
    );
    let vtv = matmul(&transpose(&v), &v);
    assert!(
        max_diff(&vtv, &identity(e.m)) <= 4.0 * tol(n, 1.0),
        "V not orthonormal"
    );
}

#[test]
fn syevr_all_pairs_satisfy_the_definition() {
    let mut rng = Rng(20);
    for n in [1, 2, 4, 10, 50, 130] {
        for uplo in [b'U', b'L', b'l'] {
            let upper = uplo == b'U';
            let full = sym_random(n, &mut rng);
            let mut a = padded(&full, 2);
            a.poison_other_triangle(upper);
            let before = a.bits();
            let e = syevr(b'V', b'A', uplo, &mut a, (0.0, 0.0), (0, 0));
            assert_eq!(e.info, 0);
            assert_eq!(e.m, n);
            assert!(e.w[..n].windows(2).all(|p| p[0] <= p[1]), "not ascending");
            check_pairs(&full, &e);
            // Independent invariants: Σλ = tr A and Σλ² = ‖A‖_F².
            let tr: f64 = (0..n).map(|i| full[i][i]).sum();
            let fro: f64 = full.iter().flatten().map(|x| x * x).sum();
            let sw: f64 = e.w[..n].iter().sum();
            let sw2: f64 = e.w[..n].iter().map(|x| x * x).sum();
            assert!((sw - tr).abs() <= tol(n, n as f64));
            assert!((sw2 - fro).abs() <= tol(n, fro));
            // A, its other triangle and its padding are as on entry.
            assert_eq!(a.bits(), before);
            assert!(e.z.padding_intact());
            for k in 0..n {
                let (lo, hi) = (e.isuppz[2 * k], e.isuppz[2 * k + 1]);
                assert!(1 <= lo && lo <= hi && hi <= ci(n));
            }
            // jobz = N: same eigenvalues, Z (a single element, as Clarabel passes it) untouched.
            let mut a2 = padded(&full, 0);
            let e2 = syevr(b'n', b'a', uplo, &mut a2, (0.0, 0.0), (0, 0));
            assert_eq!((e2.info, e2.m), (0, n));
            assert!(is_sentinel(e2.z.data[0]));
            for k in 0..n {
                assert!((e2.w[k] - e.w[k]).abs() <= tol(n, 1.0));
            }
        }
    }
}

#[test]
fn syevr_hand_known_spectrum_and_selections() {
    // Q diag(λ) Qᵀ with Q = I - ½·11ᵀ: eigenvalues exactly -5, -2, 1, 3.
    let lambda = [3.0, -5.0, 1.0, -2.0];
    let full = householder_sym(&lambda);
    let sorted = [-5.0, -2.0, 1.0, 3.0];
    for uplo in [b'U', b'L'] {
        let mut a = padded(&full, 1);
        let e = syevr(b'V', b'A', uplo, &mut a, (0.0, 0.0), (0, 0));
        assert_eq!((e.info, e.m), (0, 4));
        for k in 0..4 {
            assert!((e.w[k] - sorted[k]).abs() <= 1e-13);
        }
        check_pairs(&full, &e);

        // range = I: the 2nd..3rd smallest.
        let e = syevr(b'V', b'I', uplo, &mut a, (0.0, 0.0), (2, 3));
        assert_eq!((e.info, e.m), (0, 2));
        assert!((e.w[0] + 2.0).abs() <= 1e-13 && (e.w[1] - 1.0).abs() <= 1e-13);
        check_pairs(&full, &e);
        assert!(
            is_sentinel(e.w[2]) && is_sentinel(e.z.get(0, 2)),
            "beyond m untouched"
        );

        // range = V: the half-open interval (-2.5, 3.5] holds -2, 1, 3.
        let e = syevr(b'V', b'V', uplo, &mut a, (-2.5, 3.5), (0, 0));
        assert_eq!((e.info, e.m), (0, 3));
        assert!((e.w[0] + 2.0).abs() <= 1e-13 && (e.w[2] - 3.0).abs() <= 1e-13);
        check_pairs(&full, &e);
        let e = syevr(b'N', b'V', uplo, &mut a, (3.5, 10.0), (0, 0));
        assert_eq!((e.info, e.m), (0, 0));
    }
    // n = 1, where the interval's half-openness is exact: (2, 3] excludes 2, (1, 2] includes it.
    let mut a = Padded::from_rows(&[&[2.0]], 0);
    let e = syevr(b'V', b'V', b'U', &mut a, (2.0, 3.0), (0, 0));
    assert_eq!((e.info, e.m), (0, 0));
    let e = syevr(b'V', b'V', b'U', &mut a, (1.0, 2.0), (0, 0));
    assert_eq!((e.info, e.m, e.w[0], e.z.get(0, 0)), (0, 1, 2.0, 1.0));
}

#[test]
fn syevr_empty_and_info_codes() {
    let mut a = Padded::filled(0, 0, 0, 0.0);
    let e = syevr(b'V', b'A', b'U', &mut a, (0.0, 0.0), (0, 0));
    assert_eq!((e.info, e.m), (0, 0));

    let n = 3;
    let mut a = padded(&identity(n), 0);
    let mut w = [0.0; 3];
    let mut z = [0.0; 9];
    let mut isuppz = [0; 6];
    let mut work = [0.0; 78];
    let mut iwork = [0; 30];
    let mut call = |a: &mut Padded,
                    jobz: u8,
                    range: u8,
                    uplo: u8,
                    nn: c_int,
                    lda: c_int,
                    vlu: (f64, f64),
                    ilu: (c_int, c_int),
                    ldz: c_int,
                    lwork: c_int,
                    liwork: c_int| {
        let (mut m, mut info) = (0, 0);
        // SAFETY: all arrays are large enough for n = 3.
        unsafe {
            dsyevr_(
                &ch(jobz),
                &ch(range),
                &ch(uplo),
                &nn,
                a.ptr_mut(),
                &lda,
                &vlu.0,
                &vlu.1,
                &ilu.0,
                &ilu.1,
                &0.0,
                &mut m,
                w.as_mut_ptr(),
                z.as_mut_ptr(),
                &ldz,
                isuppz.as_mut_ptr(),
                work.as_mut_ptr(),
                &lwork,
                iwork.as_mut_ptr(),
                &liwork,
                &mut info,
            )
        };
        info
    };
    assert_eq!(
        call(
            &mut a,
            b'V',
            b'A',
            b'U',
            3,
            3,
            (0.0, 1.0),
            (1, 3),
            3,
            78,
            30
        ),
        0
    );
    assert_eq!(
        call(
            &mut a,
            b'X',
            b'A',
            b'U',
            3,
            3,
            (0.0, 1.0),
            (1, 3),
            3,
            78,
            30
        ),
        -1
    );
    assert_eq!(
        call(
            &mut a,
            b'V',
            b'X',
            b'U',
            3,
            3,
            (0.0, 1.0),
            (1, 3),
            3,
            78,
            30
        ),
        -2
    );
    assert_eq!(
        call(
            &mut a,
            b'V',
            b'A',
            b'X',
            3,
            3,
            (0.0, 1.0),
            (1, 3),
            3,
            78,
            30
        ),
        -3
    );
    assert_eq!(
        call(
            &mut a,
            b'V',
            b'A',
            b'U',
            -1,
            3,
            (0.0, 1.0),
            (1, 3),
            3,
            78,
            30
        ),
        -4
    );
    assert_eq!(
        call(
            &mut a,
            b'V',
            b'A',
            b'U',
            3,
            2,
            (0.0, 1.0),
            (1, 3),
            3,
            78,
            30
        ),
        -6
    );
    assert_eq!(
        call(
            &mut a,
            b'V',
            b'V',
            b'U',
            3,
            3,
            (1.0, 1.0),
            (1, 3),
            3,
            78,
            30
        ),
        -8
    );
    assert_eq!(
        call(
            &mut a,
            b'V',
            b'I',
            b'U',
            3,
            3,
            (0.0, 1.0),
            (0, 3),
            3,
            78,
            30
        ),
        -9
    );
    assert_eq!(
        call(
            &mut a,
            b'V',
            b'I',
            b'U',
            3,
            3,
            (0.0, 1.0),
            (2, 1),
            3,
            78,
            30
        ),
        -10
    );
    assert_eq!(
        call(
            &mut a,
            b'V',
            b'I',
            b'U',
            3,
            3,
            (0.0, 1.0),
            (1, 4),
            3,
            78,
            30
        ),
        -10
    );
    assert_eq!(
        call(
            &mut a,
            b'V',
            b'A',
            b'U',
            3,
            3,
            (0.0, 1.0),
            (1, 3),
            2,
            78,
            30
        ),
        -15
    );
    assert_eq!(
        call(
            &mut a,
            b'N',
            b'A',
            b'U',
            3,
            3,
            (0.0, 1.0),
            (1, 3),
            1,
            78,
            30
        ),
        0
    );
    assert_eq!(
        call(
            &mut a,
            b'V',
            b'A',
            b'U',
            3,
            3,
            (0.0, 1.0),
            (1, 3),
            3,
            77,
            30
        ),
        -18
    );
    assert_eq!(
        call(
            &mut a,
            b'V',
            b'A',
            b'U',
            3,
            3,
            (0.0, 1.0),
            (1, 3),
            3,
            78,
            29
        ),
        -20
    );
    // Non-finite input is reported, not turned into NaN eigenvalues.
    a.set(0, 2, f64::INFINITY);
    assert_eq!(
        call(
            &mut a,
            b'V',
            b'A',
            b'U',
            3,
            3,
            (0.0, 1.0),
            (1, 3),
            3,
            78,
            30
        ),
        1
    );
    // ... but only if it is in the referenced triangle.
    assert_eq!(
        call(
            &mut a,
            b'V',
            b'A',
            b'L',
            3,
            3,
            (0.0, 1.0),
            (1, 3),
            3,
            78,
            30
        ),
        0
    );
}
