//! Level-2/3 BLAS symbols (`dgemm_`, `dgemv_`, `dsymv_`, `dsyrk_`, `dsyr2k_`) with the reference
//! semantics: argument checks in the reference order, the quick returns, `beta = 0` meaning "do
//! not read the output", `alpha = 0` meaning "do not read the inputs", and only the `uplo`
//! triangle of a symmetric output written.
use super::{Dense, Sym, blas_call, flag, int, ld_ok, par_for, real, us};
use faer::linalg::matmul::matmul;
use faer::linalg::matmul::triangular::{self, BlockStructure};
use faer::reborrow::ReborrowMut;
use faer::{Accum, ColMut, ColRef, MatRef};
use std::ffi::{c_char, c_int};

/// `N` → false, `T`/`C` → true (real arithmetic: conjugate transpose is transpose).
fn trans_flag(t: u8) -> Option<bool> {
    match t {
        b'N' => Some(false),
        b'T' | b'C' => Some(true),
        _ => None,
    }
}

/// `U` → true, `L` → false.
fn uplo_flag(u: u8) -> Option<bool> {
    match u {
        b'U' => Some(true),
        b'L' => Some(false),
        _ => None,
    }
}

/// `op(A)` for a stored `rows × cols` array: the array itself or its transpose.
///
/// # Safety
/// As [`Dense::mat`].
unsafe fn op<'a>(a: *const f64, rows: usize, cols: usize, ld: usize, t: bool) -> MatRef<'a, f64> {
    let m = unsafe { Dense::new(a, rows, cols, ld).mat() };
    if t { m.transpose() } else { m }
}

/// Strided vector of `len` elements as the reference BLAS addresses it: for `inc < 0` the
/// first element sits at `x[(len - 1) * |inc|]` and the vector runs backwards.
fn vec_base(x: *const f64, len: usize, inc: c_int) -> (*const f64, isize) {
    let inc = inc as isize;
    if inc >= 0 || len == 0 {
        (x, inc)
    } else {
        (x.wrapping_offset((len as isize - 1) * -inc), inc)
    }
}

/// # Safety
/// `x` must hold `len` elements at increment `inc`.
unsafe fn col_ref<'a>(x: *const f64, len: usize, inc: c_int) -> ColRef<'a, f64> {
    let (p, s) = vec_base(x, len, inc);
    unsafe { ColRef::from_raw_parts(p, len, s) }
}

/// # Safety
/// `y` must hold `len` writable elements at increment `inc`.
unsafe fn col_mut<'a>(y: *mut f64, len: usize, inc: c_int) -> ColMut<'a, f64> {
    let (p, s) = vec_base(y, len, inc);
    unsafe { ColMut::from_raw_parts_mut(p.cast_mut(), len, s) }
}

/// `y := beta * y`, with `beta = 0` not reading y.
fn scale_col(mut y: ColMut<'_, f64>, beta: f64) {
    if beta == 0.0 {
        y.fill(0.0);
    } else if beta != 1.0 {
        for i in 0..y.nrows() {
            y[i] *= beta;
        }
    }
}

/// `C := alpha * op(A) * op(B) + beta * C`, C `m × n`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dgemm_(
    transa: *const c_char,
    transb: *const c_char,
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
) {
    blas_call("DGEMM ", Sym::Dgemm, || unsafe {
        let ta = trans_flag(flag(transa)).ok_or(1)?;
        let tb = trans_flag(flag(transb)).ok_or(2)?;
        let (m, n, k) = (int(m), int(n), int(k));
        let (lda, ldb, ldc) = (int(lda), int(ldb), int(ldc));
        let nrowa = if ta { k } else { m };
        let nrowb = if tb { n } else { k };
        if m < 0 {
            return Err(3);
        }
        if n < 0 {
            return Err(4);
        }
        if k < 0 {
            return Err(5);
        }
        if !ld_ok(lda, nrowa) {
            return Err(8);
        }
        if !ld_ok(ldb, nrowb) {
            return Err(10);
        }
        if !ld_ok(ldc, m) {
            return Err(13);
        }
        let (alpha, beta) = (real(alpha), real(beta));
        if m == 0 || n == 0 || ((alpha == 0.0 || k == 0) && beta == 1.0) {
            return Ok(());
        }
        let (m, n, k) = (us(m), us(n), us(k));
        let cd = Dense::new(c, m, n, us(ldc));
        if alpha == 0.0 || k == 0 {
            cd.scale(beta);
            return Ok(());
        }
        let (ar, ac) = if ta { (k, m) } else { (m, k) };
        let (br, bc) = if tb { (n, k) } else { (k, n) };
        let opa = op(a, ar, ac, us(lda), ta);
        let opb = op(b, br, bc, us(ldb), tb);
        let accum = if beta == 0.0 {
            Accum::Replace
        } else {
            cd.scale(beta);
            Accum::Add
        };
        matmul(cd.mat_mut(), accum, opa, opb, alpha, par_for(2 * m * n * k));
        Ok(())
    });
}

/// `y := alpha * op(A) * x + beta * y`, A `m × n`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dgemv_(
    trans: *const c_char,
    m: *const c_int,
    n: *const c_int,
    alpha: *const f64,
    a: *const f64,
    lda: *const c_int,
    x: *const f64,
    incx: *const c_int,
    beta: *const f64,
    y: *mut f64,
    incy: *const c_int,
) {
    blas_call("DGEMV ", Sym::Dgemv, || unsafe {
        let t = trans_flag(flag(trans)).ok_or(1)?;
        let (m, n, lda) = (int(m), int(n), int(lda));
        let (incx, incy) = (int(incx), int(incy));
        if m < 0 {
            return Err(2);
        }
        if n < 0 {
            return Err(3);
        }
        if !ld_ok(lda, m) {
            return Err(6);
        }
        if incx == 0 {
            return Err(8);
        }
        if incy == 0 {
            return Err(11);
        }
        let (alpha, beta) = (real(alpha), real(beta));
        if m == 0 || n == 0 || (alpha == 0.0 && beta == 1.0) {
            return Ok(());
        }
        let (m, n) = (us(m), us(n));
        let (lenx, leny) = if t { (m, n) } else { (n, m) };
        let mut yv = col_mut(y, leny, incy);
        if alpha == 0.0 {
            scale_col(yv, beta);
            return Ok(());
        }
        let opa = op(a, m, n, us(lda), t);
        let xv = col_ref(x, lenx, incx);
        let accum = if beta == 0.0 {
            Accum::Replace
        } else {
            scale_col(yv.rb_mut(), beta);
            Accum::Add
        };
        matmul(
            yv.as_mat_mut(),
            accum,
            opa,
            xv.as_mat(),
            alpha,
            faer::Par::Seq,
        );
        Ok(())
    });
}

/// `y := alpha * A * x + beta * y`, A symmetric `n × n`, only its `uplo` triangle read.
///
/// Written as the reference loops rather than through faer: it is O(n²) and memory bound, and
/// the loops read exactly the referenced triangle by construction.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dsymv_(
    uplo: *const c_char,
    n: *const c_int,
    alpha: *const f64,
    a: *const f64,
    lda: *const c_int,
    x: *const f64,
    incx: *const c_int,
    beta: *const f64,
    y: *mut f64,
    incy: *const c_int,
) {
    blas_call("DSYMV ", Sym::Dsymv, || unsafe {
        let upper = uplo_flag(flag(uplo)).ok_or(1)?;
        let (n, lda) = (int(n), int(lda));
        let (incx, incy) = (int(incx), int(incy));
        if n < 0 {
            return Err(2);
        }
        if !ld_ok(lda, n) {
            return Err(5);
        }
        if incx == 0 {
            return Err(7);
        }
        if incy == 0 {
            return Err(10);
        }
        let (alpha, beta) = (real(alpha), real(beta));
        if n == 0 || (alpha == 0.0 && beta == 1.0) {
            return Ok(());
        }
        let n = us(n);
        let mut yv = col_mut(y, n, incy);
        scale_col(yv.rb_mut(), beta);
        if alpha == 0.0 {
            return Ok(());
        }
        let xv = col_ref(x, n, incx);
        let ad = Dense::new(a, n, n, us(lda));
        if upper {
            for j in 0..n {
                let t1 = alpha * xv[j];
                let mut t2 = 0.0;
                for i in 0..j {
                    let aij = ad.get(i, j);
                    yv[i] += t1 * aij;
                    t2 += aij * xv[i];
                }
                yv[j] += t1 * ad.get(j, j) + alpha * t2;
            }
        } else {
            for j in 0..n {
                let t1 = alpha * xv[j];
                let mut t2 = 0.0;
                yv[j] += t1 * ad.get(j, j);
                for i in j + 1..n {
                    let aij = ad.get(i, j);
                    yv[i] += t1 * aij;
                    t2 += aij * xv[i];
                }
                yv[j] += alpha * t2;
            }
        }
        Ok(())
    });
}

fn structure(upper: bool) -> BlockStructure {
    if upper {
        BlockStructure::TriangularUpper
    } else {
        BlockStructure::TriangularLower
    }
}

/// `C := alpha * A * Aᵀ + beta * C` (`N`) or `alpha * Aᵀ * A + beta * C` (`T`/`C`), only the
/// `uplo` triangle of C referenced.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dsyrk_(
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
) {
    blas_call("DSYRK ", Sym::Dsyrk, || unsafe {
        let upper = uplo_flag(flag(uplo)).ok_or(1)?;
        let t = trans_flag(flag(trans)).ok_or(2)?;
        let (n, k, lda, ldc) = (int(n), int(k), int(lda), int(ldc));
        if n < 0 {
            return Err(3);
        }
        if k < 0 {
            return Err(4);
        }
        if !ld_ok(lda, if t { k } else { n }) {
            return Err(7);
        }
        if !ld_ok(ldc, n) {
            return Err(10);
        }
        let (alpha, beta) = (real(alpha), real(beta));
        if n == 0 || ((alpha == 0.0 || k == 0) && beta == 1.0) {
            return Ok(());
        }
        let (n, k) = (us(n), us(k));
        let cd = Dense::new(c, n, n, us(ldc));
        if alpha == 0.0 || k == 0 {
            cd.scale_triangle(upper, beta);
            return Ok(());
        }
        // op(A) is n × k in both cases: the product is op(A) · op(A)ᵀ.
        let (ar, ac) = if t { (k, n) } else { (n, k) };
        let opa = op(a, ar, ac, us(lda), t);
        let accum = if beta == 0.0 {
            Accum::Replace
        } else {
            cd.scale_triangle(upper, beta);
            Accum::Add
        };
        triangular::matmul(
            cd.mat_mut(),
            structure(upper),
            accum,
            opa,
            BlockStructure::Rectangular,
            opa.transpose(),
            BlockStructure::Rectangular,
            alpha,
            par_for(n * n * k),
        );
        Ok(())
    });
}

/// `C := alpha * (A Bᵀ + B Aᵀ) + beta * C` (`N`) or `alpha * (Aᵀ B + Bᵀ A) + beta * C`
/// (`T`/`C`), only the `uplo` triangle of C referenced.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dsyr2k_(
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
) {
    blas_call("DSYR2K", Sym::Dsyr2k, || unsafe {
        let upper = uplo_flag(flag(uplo)).ok_or(1)?;
        let t = trans_flag(flag(trans)).ok_or(2)?;
        let (n, k, lda, ldb, ldc) = (int(n), int(k), int(lda), int(ldb), int(ldc));
        let nrowa = if t { k } else { n };
        if n < 0 {
            return Err(3);
        }
        if k < 0 {
            return Err(4);
        }
        if !ld_ok(lda, nrowa) {
            return Err(7);
        }
        if !ld_ok(ldb, nrowa) {
            return Err(9);
        }
        if !ld_ok(ldc, n) {
            return Err(12);
        }
        let (alpha, beta) = (real(alpha), real(beta));
        if n == 0 || ((alpha == 0.0 || k == 0) && beta == 1.0) {
            return Ok(());
        }
        let (n, k) = (us(n), us(k));
        let cd = Dense::new(c, n, n, us(ldc));
        if alpha == 0.0 || k == 0 {
            cd.scale_triangle(upper, beta);
            return Ok(());
        }
        let (r, cc) = if t { (k, n) } else { (n, k) };
        let opa = op(a, r, cc, us(lda), t);
        let opb = op(b, r, cc, us(ldb), t);
        let accum = if beta == 0.0 {
            Accum::Replace
        } else {
            cd.scale_triangle(upper, beta);
            Accum::Add
        };
        let par = par_for(2 * n * n * k);
        let st = structure(upper);
        let rect = BlockStructure::Rectangular;
        triangular::matmul(
            cd.mat_mut(),
            st,
            accum,
            opa,
            rect,
            opb.transpose(),
            rect,
            alpha,
            par,
        );
        triangular::matmul(
            cd.mat_mut(),
            st,
            Accum::Add,
            opb,
            rect,
            opa.transpose(),
            rect,
            alpha,
            par,
        );
        Ok(())
    });
}
