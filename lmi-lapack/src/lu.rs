//! General linear solve symbol `dgesv_`. Input: a square A and right-hand sides B. Output: the
//! LU factors of `P A = L U` over A (unit L below the diagonal, U on and above it), the row
//! interchanges in `ipiv` (1-based, row i was swapped with row `ipiv[i]`, applied in order, as
//! LAPACK's `dgetrf`), and the solution X over B. On an exactly zero pivot `U(i,i)` the first
//! such `i` (1-based) is returned in `info`, the factors are those of the reference `dgetf2`,
//! and B is left unchanged, as the reference does.
use super::{Dense, Sym, int, lapack_call, ld_ok, par_for, scratch, us};
use faer::Mat;
use faer::dyn_stack::MemStack;
use faer::linalg::lu::partial_pivoting::factor::{lu_in_place, lu_in_place_scratch};
use faer::linalg::triangular_solve::{
    solve_unit_lower_triangular_in_place, solve_upper_triangular_in_place,
};
use faer::reborrow::ReborrowMut;
use std::ffi::c_int;

/// Solves `A X = B` by LU with partial pivoting.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dgesv_(
    n: *const c_int,
    nrhs: *const c_int,
    a: *mut f64,
    lda: *const c_int,
    ipiv: *mut c_int,
    b: *mut f64,
    ldb: *const c_int,
    info: *mut c_int,
) {
    unsafe {
        lapack_call("DGESV ", Sym::Dgesv, info, || {
            let (n, nrhs, lda, ldb) = (int(n), int(nrhs), int(lda), int(ldb));
            if n < 0 {
                return -1;
            }
            if nrhs < 0 {
                return -2;
            }
            if !ld_ok(lda, n) {
                return -4;
            }
            if !ld_ok(ldb, n) {
                return -7;
            }
            if n == 0 {
                return 0;
            }
            let (n, nrhs) = (us(n), us(nrhs));
            let ad = Dense::new(a, n, n, us(lda));
            let ipiv = std::slice::from_raw_parts_mut(ipiv, n);

            // Factor a contiguous copy: faer is fastest on it, and A keeps its original values
            // in case the reference algorithm has to take over.
            let mut lu = Mat::<f64>::zeros(n, n);
            for j in 0..n {
                for i in 0..n {
                    lu[(i, j)] = ad.get(i, j);
                }
            }
            let mut perm = vec![0usize; n];
            let mut perm_inv = vec![0usize; n];
            let par = par_for(2 * n * n * n / 3);
            let mut buf = scratch(lu_in_place_scratch::<usize, f64>(
                n,
                n,
                par,
                Default::default(),
            ));
            lu_in_place(
                lu.as_mut(),
                &mut perm,
                &mut perm_inv,
                par,
                MemStack::new(&mut buf),
                Default::default(),
            );
            if (0..n).any(|i| lu[(i, i)] == 0.0) {
                // faer divides by a zero pivot and fills the rest with ∞/NaN; the reference
                // skips the division and reports the pivot. Redo it the reference way.
                return getf2(ad, ipiv);
            }
            transpositions(&perm, ipiv);
            for j in 0..n {
                for i in 0..n {
                    ad.set(i, j, lu[(i, j)]);
                }
            }
            if nrhs > 0 {
                let bd = Dense::new(b, n, nrhs, us(ldb));
                for (i, &p) in ipiv.iter().enumerate() {
                    let p = us(p - 1);
                    if p != i {
                        for j in 0..nrhs {
                            let (x, y) = (bd.get(i, j), bd.get(p, j));
                            bd.set(i, j, y);
                            bd.set(p, j, x);
                        }
                    }
                }
                let mut x = bd.mat_mut();
                let par = par_for(2 * n * n * nrhs);
                solve_unit_lower_triangular_in_place(lu.as_ref(), x.rb_mut(), par);
                solve_upper_triangular_in_place(lu.as_ref(), x.rb_mut(), par);
            }
            0
        });
    }
}

/// Turns faer's row permutation (`perm[i]` = original row now at position i) into LAPACK's
/// sequence of interchanges (step i swaps rows i and `ipiv[i] - 1`, with `ipiv[i] - 1 ≥ i`).
/// Such a sequence is unique for a given permutation.
fn transpositions(perm: &[usize], ipiv: &mut [c_int]) {
    let n = perm.len();
    let mut at: Vec<usize> = (0..n).collect(); // at[p]: original row at position p
    let mut pos: Vec<usize> = (0..n).collect(); // pos[r]: position of original row r
    for i in 0..n {
        let p = pos[perm[i]];
        ipiv[i] = p as c_int + 1;
        at.swap(i, p);
        pos[at[i]] = i;
        pos[at[p]] = p;
    }
}

/// The reference unblocked LU (`dgetf2`) in place on A, for the exactly singular case: a zero
/// pivot column is not scaled, the first such column is returned (1-based), and elimination
/// continues with the remaining columns.
///
/// # Safety
/// A must be a valid writable `n × n` array.
unsafe fn getf2(ad: Dense, ipiv: &mut [c_int]) -> c_int {
    let n = ad.rows;
    let mut info = 0;
    unsafe {
        for (j, piv) in ipiv.iter_mut().enumerate() {
            // idamax: first index of the largest |a|.
            let mut jp = j;
            let mut best = ad.get(j, j).abs();
            for i in j + 1..n {
                let v = ad.get(i, j).abs();
                if v > best {
                    best = v;
                    jp = i;
                }
            }
            *piv = jp as c_int + 1;
            if ad.get(jp, j) != 0.0 {
                if jp != j {
                    for c in 0..n {
                        let (x, y) = (ad.get(j, c), ad.get(jp, c));
                        ad.set(j, c, y);
                        ad.set(jp, c, x);
                    }
                }
                let d = ad.get(j, j);
                for i in j + 1..n {
                    ad.set(i, j, ad.get(i, j) / d);
                }
            } else if info == 0 {
                info = j as c_int + 1;
            }
            for c in j + 1..n {
                let ujc = ad.get(j, c);
                if ujc != 0.0 {
                    for i in j + 1..n {
                        ad.set(i, c, ad.get(i, c) - ad.get(i, j) * ujc);
                    }
                }
            }
        }
    }
    info
}
