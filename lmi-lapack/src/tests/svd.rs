//! `dgesdd_`/`dgesvd_`: U Σ Vᵀ = A, orthonormal U and V, descending σ, every job, the
//! workspace query and the info codes.
use super::*;
use crate::{dgesdd_, dgesvd_};

#[derive(Clone, Copy, PartialEq, Debug)]
enum Which {
    Sdd,
    Svd,
}

struct Out {
    info: c_int,
    a: Padded,
    s: Vec<f64>,
    u: Padded,
    vt: Padded,
}

/// Runs one SVD call after a workspace query, with sentinel-filled, padded outputs sized for
/// the job (U: m × m for `A`, m × min for `S`; VT: n × n for `A`, min × n for `S`).
fn run(which: Which, ju: u8, jv: u8, a0: &Padded) -> Out {
    let (m, n) = (a0.rows, a0.cols);
    let k = m.min(n);
    let ucols = if ju.eq_ignore_ascii_case(&b'A') { m } else { k };
    let vrows = if jv.eq_ignore_ascii_case(&b'A') { n } else { k };
    let mut a = a0.clone();
    let mut s = vec![SENTINEL; k + 1];
    let mut u = Padded::filled(m, ucols, 1, SENTINEL);
    let mut vt = Padded::filled(vrows.max(1), n, 2, SENTINEL);
    if vrows == 0 {
        vt = Padded::filled(0, n, 2, SENTINEL);
    }
    let ldvt = vt.ldi().max(1);
    let mut work = vec![0.0; 1];
    let mut iwork = vec![0; 8 * k.max(1)];
    let mut info = -77;
    for query in [true, false] {
        let lwork = if query { -1 } else { work.len() as c_int };
        // SAFETY: every array has the size the arguments advertise.
        unsafe {
            match which {
                Which::Sdd => dgesdd_(
                    &ch(ju),
                    &ci(m),
                    &ci(n),
                    a.ptr_mut(),
                    &a.ldi(),
                    s.as_mut_ptr(),
                    u.ptr_mut(),
                    &u.ldi(),
                    vt.ptr_mut(),
                    &ldvt,
                    work.as_mut_ptr(),
                    &lwork,
                    iwork.as_mut_ptr(),
                    &mut info,
                ),
                Which::Svd => dgesvd_(
                    &ch(ju),
                    &ch(jv),
                    &ci(m),
                    &ci(n),
                    a.ptr_mut(),
                    &a.ldi(),
                    s.as_mut_ptr(),
                    u.ptr_mut(),
                    &u.ldi(),
                    vt.ptr_mut(),
                    &ldvt,
                    work.as_mut_ptr(),
                    &lwork,
                    &mut info,
                ),
            }
        };
        if query {
            assert_eq!(info, 0);
            assert!(work[0] >= 1.0);
            work = vec![0.0; work[0] as usize];
        }
    }
    Out { info, a, s, u, vt }
}

/// Columns `0..c` of a padded matrix as full rows.
fn cols(p: &Padded, c: usize) -> Vec<Vec<f64>> {
    (0..p.rows)
        .map(|i| (0..c).map(|j| p.get(i, j)).collect())
        .collect()
}

/// Rows `0..r` of a padded matrix as full rows.
fn rows(p: &Padded, r: usize) -> Vec<Vec<f64>> {
    (0..r)
        .map(|i| (0..p.cols).map(|j| p.get(i, j)).collect())
        .collect()
}

/// Checks the SVD identities for U (`m × uc`), σ and Vᵀ (`vr × n`).
fn check(
    a: &[Vec<f64>],
    s: &[f64],
    u: Option<Vec<Vec<f64>>>,
    vt: Option<Vec<Vec<f64>>>,
    what: &str,
) {
    let m = a.len();
    let n = a.first().map_or(0, |r| r.len());
    let k = m.min(n);
    let scale = max_abs(a).max(1.0);
    let t = 4.0 * tol(m.max(n), scale);
    assert!(
        s[..k].windows(2).all(|p| p[0] >= p[1]),
        "{what}: not descending"
    );
    assert!(s[..k].iter().all(|&x| x >= 0.0), "{what}: negative σ");
    let fro: f64 = a.iter().flatten().map(|x| x * x).sum();
    let s2: f64 = s[..k].iter().map(|x| x * x).sum();
    assert!(
        (fro - s2).abs() <= t * scale * k as f64,
        "{what}: Σσ² ≠ ‖A‖²"
    );
    if let Some(u) = &u {
        let utu = matmul(&transpose(u), u);
        assert!(
            max_diff(&utu, &identity(u[0].len())) <= t,
            "{what}: UᵀU ≠ I"
        );
    }
    if let Some(vt) = &vt {
        let vvt = matmul(vt, &transpose(vt));
        assert!(max_diff(&vvt, &identity(vt.len())) <= t, "{what}: V Vᵀ ≠ I");
    }
    if let (Some(u), Some(vt)) = (&u, &vt) {
        // U[:, :k] Σ Vᵀ[:k, :] = A.
        let us: Vec<Vec<f64>> = (0..m)
            .map(|i| (0..k).map(|j| u[i][j] * s[j]).collect())
            .collect();
        let vk: Vec<Vec<f64>> = vt[..k].to_vec();
        assert!(max_diff(&matmul(&us, &vk), a) <= t, "{what}: U Σ Vᵀ ≠ A");
    }
}

const SHAPES: [(usize, usize); 8] = [
    (1, 1),
    (2, 2),
    (5, 5),
    (7, 3),
    (3, 7),
    (40, 25),
    (25, 40),
    (120, 6),
];

#[test]
fn gesdd_every_job_reconstructs_a() {
    let mut rng = Rng(30);
    for &(m, n) in &SHAPES {
        let a0 = Padded::random(m, n, 2, &mut rng);
        let a = a0.dense();
        let k = m.min(n);
        for job in [b'A', b'S', b'O', b'N', b's', b'a'] {
            let what = format!("gesdd {} {m}x{n}", job as char);
            let jz = job.to_ascii_uppercase();
            let o = run(Which::Sdd, job, job, &a0);
            assert_eq!(o.info, 0, "{what}");
            assert!(is_sentinel(o.s[k]), "{what}: wrote past s");
            assert!(o.u.padding_intact() && o.vt.padding_intact() && o.a.padding_intact());
            match jz {
                b'A' => check(&a, &o.s, Some(cols(&o.u, m)), Some(rows(&o.vt, n)), &what),
                b'S' => check(&a, &o.s, Some(cols(&o.u, k)), Some(rows(&o.vt, k)), &what),
                b'O' if m >= n => {
                    // U over A (first n columns), all of Vᵀ into VT.
                    check(&a, &o.s, Some(cols(&o.a, n)), Some(rows(&o.vt, n)), &what)
                }
                b'O' => check(&a, &o.s, Some(cols(&o.u, m)), Some(rows(&o.a, m)), &what),
                _ => {
                    check(&a, &o.s, None, None, &what);
                    assert_eq!(o.a.bits(), a0.bits(), "{what}: A changed");
                    assert!(
                        o.u.data.iter().all(|&x| is_sentinel(x)),
                        "{what}: U written"
                    );
                }
            }
        }
    }
}

#[test]
fn gesvd_job_combinations_reconstruct_a() {
    let mut rng = Rng(31);
    let jobs = [
        (b'A', b'A'),
        (b'S', b'S'),
        (b'O', b'S'),
        (b'S', b'O'),
        (b'A', b'N'),
        (b'N', b'A'),
        (b'N', b'N'),
        (b'o', b'n'),
    ];
    for &(m, n) in &SHAPES {
        let a0 = Padded::random(m, n, 1, &mut rng);
        let a = a0.dense();
        let k = m.min(n);
        for &(ju, jv) in &jobs {
            let what = format!("gesvd {}{} {m}x{n}", ju as char, jv as char);
            let o = run(Which::Svd, ju, jv, &a0);
            assert_eq!(o.info, 0, "{what}");
            let u = match ju.to_ascii_uppercase() {
                b'A' => Some(cols(&o.u, m)),
                b'S' => Some(cols(&o.u, k)),
                b'O' => Some(cols(&o.a, k)),
                _ => None,
            };
            let vt = match jv.to_ascii_uppercase() {
                b'A' => Some(rows(&o.vt, n)),
                b'S' => Some(rows(&o.vt, k)),
                b'O' => Some(rows(&o.a, k)),
                _ => None,
            };
            check(&a, &o.s, u, vt, &what);
            assert!(o.u.padding_intact() && o.vt.padding_intact() && o.a.padding_intact());
        }
    }
}

#[test]
fn svd_hand_known_values_agree_between_interfaces() {
    // A permuted, sign-flipped diagonal: singular values are exactly 3, 2, 1 (|entries|).
    let a0 = Padded::from_rows(&[&[0., 0., -1.], &[3., 0., 0.], &[0., 2., 0.]], 1);
    for which in [Which::Sdd, Which::Svd] {
        let o = run(which, b'S', b'S', &a0);
        assert_eq!(o.info, 0);
        for (got, want) in o.s.iter().zip([3.0, 2.0, 1.0]) {
            assert!((got - want).abs() <= 1e-14, "{which:?}: {got} vs {want}");
        }
    }
}

#[test]
fn svd_empty_queries_and_info_codes() {
    // m = 0 or n = 0: quick return with info = 0.
    for (m, n) in [(0, 3), (3, 0), (0, 0)] {
        let a0 = Padded::filled(m, n, 1, 0.0);
        assert_eq!(run(Which::Sdd, b'S', b'S', &a0).info, 0);
        assert_eq!(run(Which::Svd, b'A', b'A', &a0).info, 0);
    }
    let mut a = Padded::filled(3, 3, 0, 1.0);
    assert_eq!(sdd(&mut a, b'S', 3, 3, 3, 3, 3, 200).0, 0);
    assert_eq!(sdd(&mut a, b'X', 3, 3, 3, 3, 3, 200).0, -1);
    assert_eq!(sdd(&mut a, b'S', -1, 3, 3, 3, 3, 200).0, -2);
    assert_eq!(sdd(&mut a, b'S', 3, -1, 3, 3, 3, 200).0, -3);
    assert_eq!(sdd(&mut a, b'S', 3, 3, 2, 3, 3, 200).0, -5);
    assert_eq!(sdd(&mut a, b'S', 3, 3, 3, 2, 3, 200).0, -8);
    assert_eq!(sdd(&mut a, b'N', 3, 3, 3, 1, 1, 200).0, 0);
    assert_eq!(sdd(&mut a, b'A', 3, 3, 3, 3, 2, 200).0, -10);
    assert_eq!(sdd(&mut a, b'S', 3, 3, 3, 3, 3, 0).0, -12);
    // Query: the reference minimum for jobz = S, 4·3² + 7·3.
    assert_eq!(sdd(&mut a, b'S', 3, 3, 3, 3, 3, -1), (0, 57.0));

    assert_eq!(svd(&mut a, b'X', b'S', 3, 3, 3, 3, 200).0, -1);
    assert_eq!(svd(&mut a, b'O', b'O', 3, 3, 3, 3, 200).0, -2);
    assert_eq!(svd(&mut a, b'S', b'X', 3, 3, 3, 3, 200).0, -2);
    assert_eq!(svd(&mut a, b'S', b'S', -2, 3, 3, 3, 200).0, -3);
    assert_eq!(svd(&mut a, b'S', b'S', 3, 2, 3, 3, 200).0, -6);
    assert_eq!(svd(&mut a, b'A', b'S', 3, 3, 2, 3, 200).0, -9);
    assert_eq!(svd(&mut a, b'S', b'S', 3, 3, 3, 2, 200).0, -11);
    assert_eq!(svd(&mut a, b'S', b'S', 3, 3, 3, 3, 0).0, -13);
    // Query: the reference minimum max(3·3 + 3, 5·3).
    assert_eq!(svd(&mut a, b'S', b'S', 3, 3, 3, 3, -1), (0, 15.0));

    // NaN: dgesdd reports argument 4 like LAPACK >= 3.7, dgesvd a failure.
    a.set(1, 1, f64::NAN);
    assert_eq!(sdd(&mut a, b'S', 3, 3, 3, 3, 3, 200).0, -4);
    assert_eq!(svd(&mut a, b'S', b'S', 3, 3, 3, 3, 200).0, 1);
}

/// One `dgesdd_` call on a 3 × 3 `a` with arrays large enough for it: (info, work[0]).
fn sdd(
    a: &mut Padded,
    job: u8,
    m: c_int,
    n: c_int,
    lda: c_int,
    ldu: c_int,
    ldvt: c_int,
    lwork: c_int,
) -> (c_int, f64) {
    let (mut s, mut u, mut vt) = ([0.0; 3], [0.0; 9], [0.0; 9]);
    let (mut work, mut iwork) = ([0.0; 200], [0; 24]);
    let mut info = 0;
    // SAFETY: all arrays are large enough for 3 × 3.
    unsafe {
        dgesdd_(
            &ch(job),
            &m,
            &n,
            a.ptr_mut(),
            &lda,
            s.as_mut_ptr(),
            u.as_mut_ptr(),
            &ldu,
            vt.as_mut_ptr(),
            &ldvt,
            work.as_mut_ptr(),
            &lwork,
            iwork.as_mut_ptr(),
            &mut info,
        )
    };
    (info, work[0])
}

/// One `dgesvd_` call on a `m × 3` `a` with arrays large enough for 3 × 3: (info, work[0]).
fn svd(
    a: &mut Padded,
    ju: u8,
    jv: u8,
    m: c_int,
    lda: c_int,
    ldu: c_int,
    ldvt: c_int,
    lwork: c_int,
) -> (c_int, f64) {
    let (mut s, mut u, mut vt) = ([0.0; 3], [0.0; 9], [0.0; 9]);
    let mut work = [0.0; 200];
    let mut info = 0;
    // SAFETY: all arrays are large enough for 3 × 3.
    unsafe {
        dgesvd_(
            &ch(ju),
            &ch(jv),
            &m,
            &3,
            a.ptr_mut(),
            &lda,
            s.as_mut_ptr(),
            u.as_mut_ptr(),
            &ldu,
            vt.as_mut_ptr(),
            &ldvt,
            work.as_mut_ptr(),
            &lwork,
            &mut info,
        )
    };
    (info, work[0])
}
