//! Benchmark of the BLAS/LAPACK kernels Clarabel's SDP cones call, at the sizes that matter
//! (n = 10…300), through the Fortran symbols, so that the same program measures whichever
//! provider the build links: lmi-lapack's faer-based one (default) or OpenBLAS
//! (`--features openblas`). Output: one line per kernel and size with the median time per call.
//!
//! ```text
//! cargo bench -p lmi-solver --bench lapack_kernels                       # faer provider
//! cargo bench -p lmi-solver --bench lapack_kernels -- --par              # + Par::Seq vs rayon
//! apt-get install libopenblas-dev
//! cargo bench -p lmi-solver --bench lapack_kernels --features openblas   # OpenBLAS
//! ```
//!
//! Each sample repeats the call until it has run for at least 2 ms; the median of 9 samples is
//! printed. Calls that overwrite their input (potrf, syevr, gesdd) copy it first, in both
//! providers, so the copy (O(n²)) is part of their time.
#![allow(clippy::too_many_arguments)]

// With `--features openblas` nothing in this program uses Clarabel's code, so it would not be
// linked, and with it neither blas-src/lapack-src nor the OpenBLAS library they pull in:
// `extern crate` forces the link so that the Fortran symbols below resolve to OpenBLAS.
#[cfg(feature = "openblas")]
extern crate clarabel;

use std::ffi::{c_char, c_int};
use std::hint::black_box;
use std::time::{Duration, Instant};

unsafe extern "C" {
    fn dgemm_(
        ta: *const c_char,
        tb: *const c_char,
        m: *const c_int,
        n: *const c_int,
        k: *const c_int,
        alpha: *const f64,
        a: *const f64,
        lda: *const c_int,
        b: *const f64,
        ldb: *const c_int,
        beta: *const f64,
        c: *mut f64,
        ldc: *const c_int,
    );
    fn dsyrk_(
        uplo: *const c_char,
        trans: *const c_char,
        n: *const c_int,
        k: *const c_int,
        alpha: *const f64,
        a: *const f64,
        lda: *const c_int,
        beta: *const f64,
        c: *mut f64,
        ldc: *const c_int,
    );
    fn dsyr2k_(
        uplo: *const c_char,
        trans: *const c_char,
        n: *const c_int,
        k: *const c_int,
        alpha: *const f64,
        a: *const f64,
        lda: *const c_int,
        b: *const f64,
        ldb: *const c_int,
        beta: *const f64,
        c: *mut f64,
        ldc: *const c_int,
    );
    fn dpotrf_(
        uplo: *const c_char,
        n: *const c_int,
        a: *mut f64,
        lda: *const c_int,
        info: *mut c_int,
    );
    fn dsyevr_(
        jobz: *const c_char,
        range: *const c_char,
        uplo: *const c_char,
        n: *const c_int,
        a: *mut f64,
        lda: *const c_int,
        vl: *const f64,
        vu: *const f64,
        il: *const c_int,
        iu: *const c_int,
        abstol: *const f64,
        m: *mut c_int,
        w: *mut f64,
        z: *mut f64,
        ldz: *const c_int,
        isuppz: *mut c_int,
        work: *mut f64,
        lwork: *const c_int,
        iwork: *mut c_int,
        liwork: *const c_int,
        info: *mut c_int,
    );
    fn dgesdd_(
        jobz: *const c_char,
        m: *const c_int,
        n: *const c_int,
        a: *mut f64,
        lda: *const c_int,
        s: *mut f64,
        u: *mut f64,
        ldu: *const c_int,
        vt: *mut f64,
        ldvt: *const c_int,
        work: *mut f64,
        lwork: *const c_int,
        iwork: *mut c_int,
        info: *mut c_int,
    );
}

const SIZES: [usize; 7] = [10, 20, 50, 100, 150, 200, 300];
const SAMPLES: usize = 9;
const MIN_SAMPLE: Duration = Duration::from_millis(2);

/// (median, minimum) seconds per call of `f`. The minimum is printed too because on a shared
/// machine it is the steadier estimate of the uncontended time.
fn median_time(mut f: impl FnMut()) -> (f64, f64) {
    f(); // warm-up: page faults, thread pool start, lazy initialisation
    let mut reps = 1usize;
    loop {
        let t = Instant::now();
        for _ in 0..reps {
            f();
        }
        if t.elapsed() >= MIN_SAMPLE {
            break;
        }
        reps *= 2;
    }
    let mut samples: Vec<f64> = (0..SAMPLES)
        .map(|_| {
            let t = Instant::now();
            for _ in 0..reps {
                f();
            }
            t.elapsed().as_secs_f64() / reps as f64
        })
        .collect();
    samples.sort_by(f64::total_cmp);
    (samples[SAMPLES / 2], samples[0])
}

/// Deterministic pseudo-random entries in [-1, 1) (SplitMix64).
fn random(len: usize, seed: u64) -> Vec<f64> {
    let mut s = seed;
    (0..len)
        .map(|_| {
            s = s.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = s;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        })
        .collect()
}

/// `M Mᵀ + n I`, symmetric positive definite, column-major.
fn spd(n: usize) -> Vec<f64> {
    let m = random(n * n, 7);
    let mut a = vec![0.0; n * n];
    for j in 0..n {
        for i in 0..n {
            a[j * n + i] = (0..n).map(|p| m[p * n + i] * m[p * n + j]).sum::<f64>();
        }
        a[j * n + j] += n as f64;
    }
    a
}

/// A named benchmark body.
type Kernel = (&'static str, Box<dyn FnMut()>);

/// The kernels, each a closure over its prepared arrays.
fn kernels(n: usize) -> Vec<Kernel> {
    let ni = n as c_int;
    let (one, zero) = (1.0f64, 0.0f64);
    let mut out: Vec<Kernel> = Vec::new();

    let (a, b) = (random(n * n, 1), random(n * n, 2));
    let mut c = vec![0.0; n * n];
    out.push((
        "dgemm NN",
        Box::new(move || unsafe {
            dgemm_(
                &(b'N' as c_char),
                &(b'N' as c_char),
                &ni,
                &ni,
                &ni,
                &one,
                a.as_ptr(),
                &ni,
                b.as_ptr(),
                &ni,
                &zero,
                c.as_mut_ptr(),
                &ni,
            );
            black_box(&c);
        }),
    ));

    let a = random(n * n, 3);
    let mut c = vec![0.0; n * n];
    out.push((
        "dsyrk UT",
        Box::new(move || unsafe {
            dsyrk_(
                &(b'U' as c_char),
                &(b'T' as c_char),
                &ni,
                &ni,
                &one,
                a.as_ptr(),
                &ni,
                &zero,
                c.as_mut_ptr(),
                &ni,
            );
            black_box(&c);
        }),
    ));

    let (a, b) = (random(n * n, 4), random(n * n, 5));
    let mut c = vec![0.0; n * n];
    out.push((
        "dsyr2k UN",
        Box::new(move || unsafe {
            dsyr2k_(
                &(b'U' as c_char),
                &(b'N' as c_char),
                &ni,
                &ni,
                &one,
                a.as_ptr(),
                &ni,
                b.as_ptr(),
                &ni,
                &one,
                c.as_mut_ptr(),
                &ni,
            );
            black_box(&c);
        }),
    ));

    let a0 = spd(n);
    let mut a = a0.clone();
    out.push((
        "dpotrf L",
        Box::new(move || unsafe {
            a.copy_from_slice(&a0);
            let mut info = 0;
            dpotrf_(&(b'L' as c_char), &ni, a.as_mut_ptr(), &ni, &mut info);
            assert_eq!(info, 0);
        }),
    ));

    for jobz in [b'N', b'V'] {
        let mut s0 = random(n * n, 6);
        for j in 0..n {
            for i in 0..j {
                s0[i * n + j] = s0[j * n + i];
            }
        }
        let mut a = s0.clone();
        let mut w = vec![0.0; n];
        let mut z = vec![0.0; n * n];
        let mut isuppz = vec![0; 2 * n];
        let (mut work, mut iwork) = (vec![0.0; 1], vec![0; 1]);
        let mut run = move |lwork: c_int, liwork: c_int| -> (f64, c_int) {
            let (mut m, mut info) = (0, 0);
            unsafe {
                dsyevr_(
                    &(jobz as c_char),
                    &(b'A' as c_char),
                    &(b'U' as c_char),
                    &ni,
                    a.as_mut_ptr(),
                    &ni,
                    &0.0,
                    &0.0,
                    &0,
                    &0,
                    &-1.0,
                    &mut m,
                    w.as_mut_ptr(),
                    z.as_mut_ptr(),
                    &ni,
                    isuppz.as_mut_ptr(),
                    work.as_mut_ptr(),
                    &lwork,
                    iwork.as_mut_ptr(),
                    &liwork,
                    &mut info,
                );
            }
            assert_eq!(info, 0);
            if lwork == -1 {
                work = vec![0.0; work[0] as usize];
                iwork = vec![0; iwork[0] as usize];
            } else {
                a.copy_from_slice(&s0);
            }
            (work.len() as f64, iwork.len() as c_int)
        };
        let (lw, liw) = run(-1, -1);
        let name = if jobz == b'N' { "dsyevr N" } else { "dsyevr V" };
        out.push((
            name,
            Box::new(move || {
                black_box(run(lw as c_int, liw));
            }),
        ));
    }

    let a0 = random(n * n, 8);
    let mut a = a0.clone();
    let (mut s, mut u, mut vt) = (vec![0.0; n], vec![0.0; n * n], vec![0.0; n * n]);
    let mut iwork = vec![0; 8 * n];
    let mut work = vec![0.0; 1];
    let mut gesdd = move |lwork: c_int| -> c_int {
        let mut info = 0;
        unsafe {
            dgesdd_(
                &(b'S' as c_char),
                &ni,
                &ni,
                a.as_mut_ptr(),
                &ni,
                s.as_mut_ptr(),
                u.as_mut_ptr(),
                &ni,
                vt.as_mut_ptr(),
                &ni,
                work.as_mut_ptr(),
                &lwork,
                iwork.as_mut_ptr(),
                &mut info,
            );
        }
        assert_eq!(info, 0);
        if lwork == -1 {
            work = vec![0.0; work[0] as usize];
        } else {
            a.copy_from_slice(&a0);
        }
        work.len() as c_int
    };
    let lw = gesdd(-1);
    out.push((
        "dgesdd S",
        Box::new(move || {
            black_box(gesdd(lw));
        }),
    ));
    out
}

#[cfg(all(feature = "pure-rust-lapack", not(feature = "openblas")))]
const PROVIDER: &str = "lmi-solver (faer 0.21)";
#[cfg(feature = "openblas")]
const PROVIDER: &str = "OpenBLAS (system)";

fn main() {
    #[cfg(all(feature = "pure-rust-lapack", not(feature = "openblas")))]
    lmi_solver::lapack::ensure_linked();
    let par = std::env::args().any(|a| a == "--par");
    println!(
        "provider: {PROVIDER}; time per call in microseconds (median and minimum of {SAMPLES})"
    );
    #[cfg(all(feature = "pure-rust-lapack", not(feature = "openblas")))]
    if par {
        println!(
            "extra columns: medians with Par::Seq forced | Par::rayon forced (default threshold {} flops)",
            lmi_solver::lapack::rayon_threshold()
        );
    }
    #[cfg(feature = "openblas")]
    let _ = par;
    println!(
        "{:<10} {:>5} {:>12} {:>12}",
        "kernel", "n", "median_us", "min_us"
    );
    for n in SIZES {
        for (name, mut f) in kernels(n) {
            let (med, min) = median_time(&mut f);
            print!("{name:<10} {n:>5} {:>12.2} {:>12.2}", med * 1e6, min * 1e6);
            #[cfg(all(feature = "pure-rust-lapack", not(feature = "openblas")))]
            if par {
                use lmi_solver::lapack::{rayon_threshold, set_rayon_threshold};
                let default = rayon_threshold();
                set_rayon_threshold(usize::MAX);
                let seq = median_time(&mut f).0 * 1e6;
                set_rayon_threshold(0);
                let ray = median_time(&mut f).0 * 1e6;
                set_rayon_threshold(default);
                print!(" {seq:>12.2} {ray:>12.2}");
            }
            println!();
        }
    }
}
