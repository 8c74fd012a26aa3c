//! Cholesky symbols `dpotrf_` (factor) and `dpotrs_` (solve with the factor). Input: the `uplo`
//! triangle of a symmetric matrix; output: L (`A = L Lᵀ`, `uplo = L`) or U (`A = Uᵀ U`,
//! `uplo = U`) in that triangle. The other triangle is never read or written.
use super::{Dense, Sym, flag, int, lapack_call, ld_ok, par_for, scratch, us};
use faer::Mat;
use faer::dyn_stack::MemStack;
use faer::linalg::cholesky::llt::factor::{
    LltError, LltRegularization, cholesky_in_place, cholesky_in_place_scratch,
};
use faer::linalg::triangular_solve::{
    solve_lower_triangular_in_place, solve_upper_triangular_in_place,
};
use faer::reborrow::ReborrowMut;
use std::ffi::{c_char, c_int};

fn uplo_flag(u: u8) -> Option<bool> {
    match u {
        b'U' => Some(true),
        b'L' => Some(false),
        _ => None,
    }
}

/// Cholesky factorization of the `uplo` triangle of A.
///
/// faer factors in place but its blocked kernel uses the strictly upper part of the diagonal
/// blocks as scratch, so the referenced triangle is copied (transposed for `U`) into a
/// contiguous lower-triangular buffer, factored there, and copied back. On failure
/// (`info = i > 0`) the leading `(i-1) × (i-1)` part of the factor, which is complete, is copied
/// back and the rest of A is left as on entry.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dpotrf_(
    uplo: *const c_char,
    n: *const c_int,
    a: *mut f64,
    lda: *const c_int,
    info: *mut c_int,
) {
    unsafe {
        lapack_call("DPOTRF", Sym::Dpotrf, info, || {
            let Some(upper) = uplo_flag(flag(uplo)) else {
                return -1;
            };
            let (n, lda) = (int(n), int(lda));
            if n < 0 {
                return -2;
            }
            if !ld_ok(lda, n) {
                return -4;
            }
            if n == 0 {
                return 0;
            }
            let n = us(n);
            let ad = Dense::new(a, n, n, us(lda));
            if n <= SMALL {
                return potf2(ad, upper);
            }
            let mut l = Mat::<f64>::zeros(n, n);
            for j in 0..n {
                for i in j..n {
                    l[(i, j)] = if upper { ad.get(j, i) } else { ad.get(i, j) };
                }
            }
            let par = par_for(n * n * n / 3);
            let mut buf = scratch(cholesky_in_place_scratch::<f64>(n, par, Default::default()));
            let result = cholesky_in_place(
                l.as_mut(),
                LltRegularization::default(),
                par,
                MemStack::new(&mut buf),
                Default::default(),
            );
            let (done, code) = match result {
                Ok(_) => (n, 0),
                Err(LltError::NonPositivePivot { index }) => (index, index as c_int + 1),
            };
            for j in 0..done {
                for i in j..done {
                    if upper {
                        ad.set(j, i, l[(i, j)]);
                    } else {
                        ad.set(i, j, l[(i, j)]);
                    }
                }
            }
            code
        });
    }
}

/// Order up to which `dpotrf_` uses the unblocked loops of [`potf2`]: below it faer's fixed
/// cost (about 3 µs even at n = 4: copy, scratch buffer, dispatch) exceeds the O(n³/3) work.
/// Measured on the development machine: n = 4: 0.16 µs unblocked vs 3.1 µs faer; n = 16: 1.4 vs
/// 7.7; n = 32: 13 vs 18; n = 48: 49 vs 41.
const SMALL: usize = 40;

/// Unblocked row-by-row Cholesky (Cholesky–Banachiewicz) in place, touching only the `upper`
/// triangle (`A = UᵀU`) or the lower one (`A = LLᵀ`). Row i of L is computed into a buffer and
/// written only once its diagonal is known to be positive, so on failure the leading
/// `(info-1) × (info-1)` factor is complete and the rest of A is as on entry, as in the blocked
/// path.
///
/// # Safety
/// `ad` must be a valid writable `n × n` array, `n <= SMALL`.
unsafe fn potf2(ad: Dense, upper: bool) -> c_int {
    let n = ad.rows;
    // U(k, i) = L(i, k): one accessor serves both layouts.
    let at = |i: usize, j: usize| if upper { (j, i) } else { (i, j) };
    let get = |i: usize, j: usize| {
        let (r, c) = at(i, j);
        unsafe { ad.get(r, c) }
    };
    let mut row = [0.0f64; SMALL];
    for i in 0..n {
        for j in 0..i {
            let mut v = get(i, j);
            for (k, &r) in row[..j].iter().enumerate() {
                v -= r * get(j, k);
            }
            row[j] = v / get(j, j);
        }
        let mut d = get(i, i);
        for &v in &row[..i] {
            d -= v * v;
        }
        // Not positive, or NaN.
        if d.is_nan() || d <= 0.0 {
            return i as c_int + 1;
        }
        for (j, &v) in row[..i].iter().enumerate() {
            let (r, c) = at(i, j);
            unsafe { ad.set(r, c, v) };
        }
        let (r, c) = at(i, i);
        unsafe { ad.set(r, c, d.sqrt()) };
    }
    0
}

/// Solves `A X = B` with the factor from `dpotrf_` (same `uplo`); B (`n × nrhs`) is
/// overwritten with X.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dpotrs_(
    uplo: *const c_char,
    n: *const c_int,
    nrhs: *const c_int,
    a: *const f64,
    lda: *const c_int,
    b: *mut f64,
    ldb: *const c_int,
    info: *mut c_int,
) {
    unsafe {
        lapack_call("DPOTRS", Sym::Dpotrs, info, || {
            let Some(upper) = uplo_flag(flag(uplo)) else {
                return -1;
            };
            let (n, nrhs, lda, ldb) = (int(n), int(nrhs), int(lda), int(ldb));
            if n < 0 {
                return -2;
            }
            if nrhs < 0 {
                return -3;
            }
            if !ld_ok(lda, n) {
                return -5;
            }
            if !ld_ok(ldb, n) {
                return -7;
            }
            if n == 0 || nrhs == 0 {
                return 0;
            }
            let (n, nrhs) = (us(n), us(nrhs));
            let f = Dense::new(a, n, n, us(lda)).mat();
            let mut x = Dense::new(b, n, nrhs, us(ldb)).mat_mut();
            let par = par_for(2 * n * n * nrhs);
            if upper {
                // A = Uᵀ U: solve Uᵀ Y = B, then U X = Y.
                solve_lower_triangular_in_place(f.transpose(), x.rb_mut(), par);
                solve_upper_triangular_in_place(f, x.rb_mut(), par);
            } else {
                // A = L Lᵀ: solve L Y = B, then Lᵀ X = Y.
                solve_lower_triangular_in_place(f, x.rb_mut(), par);
                solve_upper_triangular_in_place(f.transpose(), x.rb_mut(), par);
            }
            0
        });
    }
}
