//! BLAS symbols against naive loops written from the reference definitions.
use super::*;
use crate::{dgemm_, dgemv_, dsymv_, dsyr2k_, dsyrk_, take_last_blas_error};

/// `op(X)` as dense rows (built from the shape, so that a dimension of zero survives).
fn op(x: &Padded, t: bool) -> Vec<Vec<f64>> {
    let (r, c) = if t {
        (x.cols, x.rows)
    } else {
        (x.rows, x.cols)
    };
    (0..r)
        .map(|i| {
            (0..c)
                .map(|j| if t { x.get(j, i) } else { x.get(i, j) })
                .collect()
        })
        .collect()
}

fn gemm(
    ta: u8,
    tb: u8,
    (m, n, k): (usize, usize, usize),
    alpha: f64,
    a: &Padded,
    b: &Padded,
    beta: f64,
    c: &mut Padded,
) {
    // SAFETY: every pointer refers to a live value or an array of the advertised shape.
    unsafe {
        dgemm_(
            &ch(ta),
            &ch(tb),
            &ci(m),
            &ci(n),
            &ci(k),
            &alpha,
            a.ptr(),
            &a.ldi(),
            b.ptr(),
            &b.ldi(),
            &beta,
            c.ptr_mut(),
            &c.ldi(),
        )
    };
}

#[test]
fn gemm_matches_triple_loop_for_all_transposes_scalings_and_strides() {
    let mut rng = Rng(1);
    let shapes = [
        (1, 1, 1),
        (5, 7, 3),
        (17, 9, 13),
        (33, 40, 70),
        (0, 3, 2),
        (3, 0, 2),
        (4, 3, 0),
    ];
    for &(m, n, k) in &shapes {
        for ta in [b'N', b'T', b'c', b'n'] {
            for tb in [b'N', b't', b'C'] {
                let (at, bt) = (
                    !ta.eq_ignore_ascii_case(&b'N'),
                    !tb.eq_ignore_ascii_case(&b'N'),
                );
                for (alpha, beta) in [
                    (1.0, 0.0),
                    (-0.75, 1.0),
                    (1.5, -0.5),
                    (0.0, 2.0),
                    (0.0, 0.0),
                ] {
                    let pad = (m + n + k) % 3;
                    let a = if at {
                        Padded::random(k, m, pad, &mut rng)
                    } else {
                        Padded::random(m, k, pad, &mut rng)
                    };
                    let b = if bt {
                        Padded::random(n, k, pad + 1, &mut rng)
                    } else {
                        Padded::random(k, n, pad + 1, &mut rng)
                    };
                    let mut c = Padded::random(m, n, 2, &mut rng);
                    let c0 = c.dense();
                    if beta == 0.0 {
                        // beta = 0: C must not be read, so NaN in it must not show up.
                        c = Padded::filled(m, n, 2, f64::NAN);
                    }
                    let ab = matmul_n(&op(&a, at), &op(&b, bt), n);
                    let want: Vec<Vec<f64>> = (0..m)
                        .map(|i| {
                            (0..n)
                                .map(|j| {
                                    let cij = if beta == 0.0 { 0.0 } else { beta * c0[i][j] };
                                    alpha * ab[i][j] + cij
                                })
                                .collect()
                        })
                        .collect();
                    gemm(ta, tb, (m, n, k), alpha, &a, &b, beta, &mut c);
                    let got = c.dense();
                    assert!(
                        max_diff(&got, &want) <= tol(k, 4.0),
                        "gemm {} {} {m}x{n}x{k} alpha {alpha} beta {beta}",
                        ta as char,
                        tb as char
                    );
                    assert!(c.padding_intact());
                }
            }
        }
    }
}

#[test]
fn gemm_large_enough_for_the_parallel_path() {
    // 2·n³ = 1.6·10⁷ flops, above the default rayon threshold.
    let n = 200;
    let mut rng = Rng(2);
    let a = Padded::random(n, n, 1, &mut rng);
    let b = Padded::random(n, n, 0, &mut rng);
    let mut c = Padded::filled(n, n, 3, 0.0);
    gemm(b'T', b'N', (n, n, n), 1.0, &a, &b, 0.0, &mut c);
    let want = matmul(&transpose(&a.dense()), &b.dense());
    assert!(max_diff(&c.dense(), &want) <= tol(n, 1.0));
    assert!(c.padding_intact());
}

#[test]
fn gemm_alpha_zero_reads_neither_a_nor_b_and_quick_returns_leave_c_alone() {
    let a = Padded::filled(3, 2, 0, f64::NAN);
    let b = Padded::filled(2, 4, 0, f64::NAN);
    let mut c = Padded::filled(3, 4, 1, 2.0);
    gemm(b'N', b'N', (3, 4, 2), 0.0, &a, &b, 0.25, &mut c);
    assert!(c.dense().iter().flatten().all(|&x| x == 0.5));
    // k = 0 with beta = 1 is a quick return: C keeps NaN bits exactly.
    let mut c = Padded::filled(3, 4, 1, f64::NAN);
    let before = c.bits();
    gemm(b'N', b'N', (3, 4, 0), 1.0, &a, &b, 1.0, &mut c);
    assert_eq!(c.bits(), before);
}

/// A vector stored at increment `inc` in a buffer whose gaps hold the sentinel.
struct Strided {
    buf: Vec<f64>,
    len: usize,
    inc: i32,
}

impl Strided {
    fn new(v: &[f64], inc: i32) -> Self {
        let len = v.len();
        let step = inc.unsigned_abs() as usize;
        let mut buf = vec![SENTINEL; (len.max(1) - 1) * step + 1 + 2];
        for (i, &x) in v.iter().enumerate() {
            buf[Self::pos(len, inc, i)] = x;
        }
        Self { buf, len, inc }
    }

    /// Reference BLAS addressing: element i at `i·inc` from the start, or from the far end
    /// for a negative increment.
    fn pos(len: usize, inc: i32, i: usize) -> usize {
        let step = inc.unsigned_abs() as usize;
        if inc > 0 {
            i * step
        } else {
            (len - 1 - i) * step
        }
    }

    fn values(&self) -> Vec<f64> {
        (0..self.len)
            .map(|i| self.buf[Self::pos(self.len, self.inc, i)])
            .collect()
    }

    fn gaps_intact(&self) -> bool {
        let used: Vec<usize> = (0..self.len)
            .map(|i| Self::pos(self.len, self.inc, i))
            .collect();
        self.buf
            .iter()
            .enumerate()
            .all(|(p, &v)| used.contains(&p) || is_sentinel(v))
    }
}

#[test]
fn gemv_matches_definition_for_all_increments() {
    let mut rng = Rng(3);
    for (m, n) in [(1, 1), (4, 7), (9, 3), (0, 3), (3, 0), (50, 41)] {
        for t in [b'N', b'T', b'c'] {
            let tr = t != b'N';
            let (lx, ly) = if tr { (m, n) } else { (n, m) };
            for (incx, incy) in [(1, 1), (2, -1), (-3, 2), (-1, -2)] {
                for (alpha, beta) in [(1.0, 0.0), (0.5, -2.0), (0.0, 3.0), (-1.0, 1.0)] {
                    let a = Padded::random(m, n, 2, &mut rng);
                    let xv: Vec<f64> = (0..lx).map(|_| rng.uniform()).collect();
                    let yv: Vec<f64> = (0..ly).map(|_| rng.uniform()).collect();
                    let x = Strided::new(&xv, incx);
                    let mut y = Strided::new(
                        &if beta == 0.0 {
                            vec![f64::NAN; ly]
                        } else {
                            yv.clone()
                        },
                        incy,
                    );
                    let opa = op(&a, tr);
                    let want: Vec<f64> = if m == 0 || n == 0 {
                        // Quick return: y is untouched, whatever beta is.
                        if beta == 0.0 {
                            vec![f64::NAN; ly]
                        } else {
                            yv.clone()
                        }
                    } else {
                        (0..ly)
                            .map(|i| {
                                let ax: f64 = (0..lx).map(|p| opa[i][p] * xv[p]).sum();
                                alpha * ax + if beta == 0.0 { 0.0 } else { beta * yv[i] }
                            })
                            .collect()
                    };
                    // SAFETY: the buffers hold the advertised strided vectors.
                    unsafe {
                        dgemv_(
                            &ch(t),
                            &ci(m),
                            &ci(n),
                            &alpha,
                            a.ptr(),
                            &a.ldi(),
                            x.buf.as_ptr(),
                            &incx,
                            &beta,
                            y.buf.as_mut_ptr(),
                            &incy,
                        )
                    };
                    let got = y.values();
                    for i in 0..ly {
                        let ok = if want[i].is_nan() {
                            got[i].is_nan()
                        } else {
                            (got[i] - want[i]).abs() <= tol(lx, 4.0)
                        };
                        assert!(ok, "gemv {} {m}x{n} inc {incx},{incy}", t as char);
                    }
                    assert!(y.gaps_intact());
                }
            }
        }
    }
}

#[test]
fn symv_reads_only_its_triangle_and_matches_definition() {
    let mut rng = Rng(4);
    for n in [0, 1, 2, 5, 31] {
        for uplo in [b'U', b'L', b'u', b'l'] {
            let upper = uplo.eq_ignore_ascii_case(&b'U');
            for (incx, incy) in [(1, 1), (-2, 3), (2, -1)] {
                for (alpha, beta) in [(1.0, 0.0), (-0.5, 0.75)] {
                    let full = sym_random(n, &mut rng);
                    let mut a = padded(&full, 1);
                    a.poison_other_triangle(upper);
                    let xv: Vec<f64> = (0..n).map(|_| rng.uniform()).collect();
                    let yv: Vec<f64> = (0..n).map(|_| rng.uniform()).collect();
                    let x = Strided::new(&xv, incx);
                    let mut y = Strided::new(
                        &if beta == 0.0 {
                            vec![f64::NAN; n]
                        } else {
                            yv.clone()
                        },
                        incy,
                    );
                    // SAFETY: the buffers hold the advertised arrays.
                    unsafe {
                        dsymv_(
                            &ch(uplo),
                            &ci(n),
                            &alpha,
                            a.ptr(),
                            &a.ldi(),
                            x.buf.as_ptr(),
                            &incx,
                            &beta,
                            y.buf.as_mut_ptr(),
                            &incy,
                        )
                    };
                    let got = y.values();
                    for i in 0..n {
                        let ax: f64 = (0..n).map(|p| full[i][p] * xv[p]).sum();
                        let want = alpha * ax + if beta == 0.0 { 0.0 } else { beta * yv[i] };
                        assert!((got[i] - want).abs() <= tol(n, 2.0), "symv n={n}");
                    }
                    assert!(y.gaps_intact());
                }
            }
        }
    }
}

/// Checks a symmetric rank-k result: the `upper` triangle equals `want`, the other triangle
/// still holds the sentinel, the padding too.
fn check_triangle(c: &Padded, want: &[Vec<f64>], upper: bool, k: usize, what: &str) {
    for j in 0..c.cols {
        for i in 0..c.rows {
            let inside = if upper { i <= j } else { i >= j };
            if inside {
                let d = (c.get(i, j) - want[i][j]).abs();
                assert!(d <= tol(k, 8.0), "{what}: ({i},{j}) off by {d}");
            } else {
                assert!(
                    is_sentinel(c.get(i, j)),
                    "{what}: ({i},{j}) outside triangle written"
                );
            }
        }
    }
    assert!(c.padding_intact(), "{what}: padding written");
}

#[test]
fn syrk_matches_definition_and_leaves_the_other_triangle() {
    let mut rng = Rng(5);
    for (n, k) in [(1, 1), (4, 3), (6, 0), (0, 3), (13, 20), (150, 140)] {
        for uplo in [b'U', b'l'] {
            let upper = uplo == b'U';
            for trans in [b'N', b'T', b'C'] {
                let t = trans != b'N';
                for (alpha, beta) in [(1.0, 0.0), (-0.5, 2.0), (0.0, 0.5), (2.0, 1.0)] {
                    let a = if t {
                        Padded::random(k, n, 2, &mut rng)
                    } else {
                        Padded::random(n, k, 2, &mut rng)
                    };
                    let c0 = sym_random(n, &mut rng);
                    let mut c = padded(&c0, 1);
                    if beta == 0.0 {
                        c = Padded::filled(n, n, 1, f64::NAN);
                    }
                    c.poison_other_triangle(upper);
                    let opa = op(&a, t);
                    let aat = matmul_n(&opa, &op(&a, !t), n);
                    let want: Vec<Vec<f64>> = (0..n)
                        .map(|i| {
                            (0..n)
                                .map(|j| {
                                    let cij = if beta == 0.0 { 0.0 } else { beta * c0[i][j] };
                                    alpha * aat[i][j] + cij
                                })
                                .collect()
                        })
                        .collect();
                    // SAFETY: the arrays have the advertised shapes.
                    unsafe {
                        dsyrk_(
                            &ch(uplo),
                            &ch(trans),
                            &ci(n),
                            &ci(k),
                            &alpha,
                            a.ptr(),
                            &a.ldi(),
                            &beta,
                            c.ptr_mut(),
                            &c.ldi(),
                        )
                    };
                    let what = format!("syrk {} {} n={n} k={k}", uplo as char, trans as char);
                    check_triangle(&c, &want, upper, k, &what);
                }
            }
        }
    }
}

#[test]
fn syr2k_matches_definition_and_leaves_the_other_triangle() {
    let mut rng = Rng(6);
    for (n, k) in [(1, 1), (3, 2), (5, 0), (0, 2), (12, 7), (140, 150)] {
        for uplo in [b'u', b'L'] {
            let upper = uplo == b'u';
            for trans in [b'n', b'T', b'c'] {
                let t = trans != b'n';
                for (alpha, beta) in [(1.0, 0.0), (0.5, -1.0), (0.0, 3.0)] {
                    let shape = if t { (k, n) } else { (n, k) };
                    let a = Padded::random(shape.0, shape.1, 1, &mut rng);
                    let b = Padded::random(shape.0, shape.1, 3, &mut rng);
                    let c0 = sym_random(n, &mut rng);
                    let mut c = padded(&c0, 2);
                    if beta == 0.0 {
                        c = Padded::filled(n, n, 2, f64::NAN);
                    }
                    c.poison_other_triangle(upper);
                    let oa = op(&a, t);
                    let abt = matmul_n(&oa, &op(&b, !t), n);
                    let want: Vec<Vec<f64>> = (0..n)
                        .map(|i| {
                            (0..n)
                                .map(|j| {
                                    let cij = if beta == 0.0 { 0.0 } else { beta * c0[i][j] };
                                    alpha * (abt[i][j] + abt[j][i]) + cij
                                })
                                .collect()
                        })
                        .collect();
                    // SAFETY: the arrays have the advertised shapes.
                    unsafe {
                        dsyr2k_(
                            &ch(uplo),
                            &ch(trans),
                            &ci(n),
                            &ci(k),
                            &alpha,
                            a.ptr(),
                            &a.ldi(),
                            b.ptr(),
                            &b.ldi(),
                            &beta,
                            c.ptr_mut(),
                            &c.ldi(),
                        )
                    };
                    let what = format!("syr2k {} {} n={n} k={k}", uplo as char, trans as char);
                    check_triangle(&c, &want, upper, 2 * k, &what);
                }
            }
        }
    }
}

#[test]
fn clarabel_published_syrk_and_syr2k_examples() {
    // Expected values from clarabel-0.11.1's own unit tests (src/algebra/dense/blas/syrk.rs,
    // syr2k.rs), which were checked there against reference BLAS.
    let a = Padded::from_rows(&[&[1., 2., 3.], &[4., 5., 6.]], 0);
    let mut c = Padded::filled(2, 2, 0, 0.0);
    // SAFETY: shapes as advertised.
    unsafe {
        dsyrk_(
            &ch(b'U'),
            &ch(b'N'),
            &2,
            &3,
            &1.0,
            a.ptr(),
            &2,
            &0.0,
            c.ptr_mut(),
            &2,
        );
    }
    assert_eq!(c.dense(), vec![vec![14., 32.], vec![0., 77.]]);

    let a = Padded::from_rows(&[&[1., -5.], &[-4., 3.], &[2., 6.]], 0);
    let b = Padded::from_rows(&[&[4., 5.], &[2., -2.], &[-3., -2.]], 0);
    let mut c = padded(&identity(3), 0);
    // SAFETY: shapes as advertised.
    unsafe {
        dsyr2k_(
            &ch(b'U'),
            &ch(b'N'),
            &3,
            &2,
            &2.0,
            a.ptr(),
            &3,
            b.ptr(),
            &3,
            &1.0,
            c.ptr_mut(),
            &3,
        );
    }
    let want = vec![
        vec![-83., 22., 90.],
        vec![0., -55., -4.],
        vec![0., 0., -71.],
    ];
    assert_eq!(c.dense(), want);
}

#[test]
fn blas_argument_errors_touch_nothing_and_name_the_parameter() {
    let a = Padded::filled(3, 3, 0, 1.0);
    let b = Padded::filled(3, 3, 0, 1.0);
    let mut c = Padded::filled(3, 3, 0, 7.0);
    let before = c.data.clone();
    let _ = take_last_blas_error();

    gemm(b'X', b'N', (3, 3, 3), 1.0, &a, &b, 0.0, &mut c);
    assert_eq!(take_last_blas_error(), Some(("DGEMM ", 1)));
    gemm(
        b'N',
        b'N',
        (3, 3, 3),
        1.0,
        &Padded::filled(3, 3, 0, 1.0),
        &b,
        0.0,
        &mut c,
    );
    assert_eq!(take_last_blas_error(), None);
    c.data.clone_from(&before);
    // SAFETY: valid pointers; lda = 2 < m = 3 is the deliberate error (parameter 8).
    unsafe {
        dgemm_(
            &ch(b'N'),
            &ch(b'N'),
            &3,
            &3,
            &3,
            &1.0,
            a.ptr(),
            &2,
            b.ptr(),
            &3,
            &0.0,
            c.ptr_mut(),
            &3,
        )
    };
    assert_eq!(take_last_blas_error(), Some(("DGEMM ", 8)));
    assert_eq!(c.data, before);
    // SAFETY: valid pointers; k = -1 is the deliberate error (parameter 5).
    unsafe {
        dgemm_(
            &ch(b'N'),
            &ch(b'N'),
            &3,
            &3,
            &-1,
            &1.0,
            a.ptr(),
            &3,
            b.ptr(),
            &3,
            &0.0,
            c.ptr_mut(),
            &3,
        )
    };
    assert_eq!(take_last_blas_error(), Some(("DGEMM ", 5)));

    let x = [1.0; 3];
    let mut y = [5.0; 3];
    // SAFETY: valid pointers; incx = 0 is the deliberate error (parameter 8).
    unsafe {
        dgemv_(
            &ch(b'N'),
            &3,
            &3,
            &1.0,
            a.ptr(),
            &3,
            x.as_ptr(),
            &0,
            &0.0,
            y.as_mut_ptr(),
            &1,
        )
    };
    assert_eq!(take_last_blas_error(), Some(("DGEMV ", 8)));
    assert_eq!(y, [5.0; 3]);
    // SAFETY: valid pointers; uplo = 'Q' is the deliberate error (parameter 1).
    unsafe {
        dsymv_(
            &ch(b'Q'),
            &3,
            &1.0,
            a.ptr(),
            &3,
            x.as_ptr(),
            &1,
            &0.0,
            y.as_mut_ptr(),
            &1,
        )
    };
    assert_eq!(take_last_blas_error(), Some(("DSYMV ", 1)));
    assert_eq!(y, [5.0; 3]);
    // SAFETY: valid pointers; ldc = 2 < n = 3 is the deliberate error (parameter 10).
    unsafe {
        dsyrk_(
            &ch(b'U'),
            &ch(b'N'),
            &3,
            &3,
            &1.0,
            a.ptr(),
            &3,
            &0.0,
            c.ptr_mut(),
            &2,
        );
    }
    assert_eq!(take_last_blas_error(), Some(("DSYRK ", 10)));
    // SAFETY: valid pointers; trans = 'Z' is the deliberate error (parameter 2).
    unsafe {
        dsyr2k_(
            &ch(b'U'),
            &ch(b'Z'),
            &3,
            &3,
            &1.0,
            a.ptr(),
            &3,
            b.ptr(),
            &3,
            &0.0,
            c.ptr_mut(),
            &3,
        );
    }
    assert_eq!(take_last_blas_error(), Some(("DSYR2K", 2)));
    assert_eq!(c.data, before);
}
