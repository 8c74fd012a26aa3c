//! Symmetric eigensolver symbol `dsyevr_`. Input: the `uplo` triangle of a symmetric matrix and
//! a selection (`range` all / value interval `(vl, vu]` / index interval `il..=iu`). Output: the
//! selected eigenvalues in ascending order in `w[0..m]` and, for `jobz = V`, orthonormal
//! eigenvectors in the first `m` columns of Z, with `isuppz` filled with each column's first and
//! last non-zero row. A itself is left unchanged (the reference destroys its triangle; not doing
//! so is allowed).
use super::{
    Dense, Sym, all_finite, flag, int, lapack_call, ld_ok, par_for, real, scratch, set_work_size,
    us,
};
use faer::dyn_stack::MemStack;
use faer::linalg::evd::{ComputeEigenvectors, self_adjoint_evd, self_adjoint_evd_scratch};
use faer::{Col, Mat};
use std::ffi::{c_char, c_int};

/// Block size the reference reports through `ILAENV` for `DSYTRD`/`DORMTR`, used only for the
/// optimal-workspace answer `(nb + 1) n` so that the query matches a reference LAPACK's.
const NB: usize = 32;

#[derive(Clone, Copy, PartialEq)]
enum Range {
    All,
    Value,
    Index,
}

/// Eigenvalues (and optionally eigenvectors) of a symmetric matrix.
///
/// `abstol` is accepted and ignored: faer's solver always converges to full working accuracy,
/// which is what the reference's default (`abstol ≤ 0`) requests.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dsyevr_(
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
) {
    let _ = abstol;
    unsafe {
        lapack_call("DSYEVR", Sym::Dsyevr, info, || {
            let wantz = match flag(jobz) {
                b'V' => true,
                b'N' => false,
                _ => return -1,
            };
            let range = match flag(range) {
                b'A' => Range::All,
                b'V' => Range::Value,
                b'I' => Range::Index,
                _ => return -2,
            };
            let upper = match flag(uplo) {
                b'U' => true,
                b'L' => false,
                _ => return -3,
            };
            let (n, lda, ldz) = (int(n), int(lda), int(ldz));
            let (lwork, liwork) = (int(lwork), int(liwork));
            let lquery = lwork == -1 || liwork == -1;
            let (lwmin, liwmin) = if n <= 1 { (1, 1) } else { (26 * n, 10 * n) };
            if n < 0 {
                return -4;
            }
            if !ld_ok(lda, n) {
                return -6;
            }
            let (mut vl_, mut vu_, mut il_, mut iu_) = (0.0, 0.0, 0, 0);
            match range {
                Range::Value => {
                    vl_ = real(vl);
                    vu_ = real(vu);
                    if n > 0 && vu_ <= vl_ {
                        return -8;
                    }
                }
                Range::Index => {
                    il_ = int(il);
                    iu_ = int(iu);
                    if il_ < 1 || il_ > n.max(1) {
                        return -9;
                    }
                    if iu_ < n.min(il_) || iu_ > n {
                        return -10;
                    }
                }
                Range::All => {}
            }
            if ldz < 1 || (wantz && ldz < n) {
                return -15;
            }
            if lwork < lwmin && !lquery {
                return -18;
            }
            if liwork < liwmin && !lquery {
                return -20;
            }
            let lwopt = ((NB + 1) * us(n)).max(us(lwmin));
            set_work_size(work, lwopt);
            if !iwork.is_null() {
                *iwork = liwmin;
            }
            if lquery {
                return 0;
            }
            *m = 0;
            if n == 0 {
                set_work_size(work, 1);
                return 0;
            }
            let n = us(n);
            let ad = Dense::new(a, n, n, us(lda));
            if !all_finite(ad, Some(upper)) {
                return 1;
            }
            // faer reads the lower triangle; the lower triangle of Aᵀ is the upper one of A.
            let view = if upper {
                ad.mat().transpose()
            } else {
                ad.mat()
            };
            let compute = if wantz {
                ComputeEigenvectors::Yes
            } else {
                ComputeEigenvectors::No
            };
            let par = par_for(if wantz {
                9 * n * n * n
            } else {
                4 * n * n * n / 3
            });
            let mut buf = scratch(self_adjoint_evd_scratch::<f64>(
                n,
                compute,
                par,
                Default::default(),
            ));
            let mut s = Col::<f64>::zeros(n);
            let mut u = if wantz {
                Some(Mat::<f64>::zeros(n, n))
            } else {
                None
            };
            if self_adjoint_evd(
                view,
                s.as_mut().as_diagonal_mut(),
                u.as_mut().map(|u| u.as_mut()),
                par,
                MemStack::new(&mut buf),
                Default::default(),
            )
            .is_err()
            {
                return 1;
            }
            // faer documents nondecreasing order; sort defensively (stable, so ties keep
            // faer's order) rather than trust it across versions.
            let mut order: Vec<usize> = (0..n).collect();
            if (1..n).any(|i| s[i - 1] > s[i]) {
                order.sort_by(|&i, &j| s[i].total_cmp(&s[j]));
            }
            let selected: Vec<usize> = match range {
                Range::All => order,
                Range::Index => order[us(il_) - 1..us(iu_)].to_vec(),
                Range::Value => order
                    .into_iter()
                    .filter(|&i| vl_ < s[i] && s[i] <= vu_)
                    .collect(),
            };
            *m = selected.len() as c_int;
            for (k, &i) in selected.iter().enumerate() {
                *w.add(k) = s[i];
            }
            if let Some(u) = &u {
                let zd = Dense::new(z, n, selected.len(), us(ldz));
                for (k, &i) in selected.iter().enumerate() {
                    let col = zd.col_mut(k, 0, n);
                    for (r, v) in col.iter_mut().enumerate() {
                        *v = u[(r, i)];
                    }
                    if !isuppz.is_null() {
                        let first = col.iter().position(|&v| v != 0.0).unwrap_or(0);
                        let last = col.iter().rposition(|&v| v != 0.0).unwrap_or(0);
                        *isuppz.add(2 * k) = first as c_int + 1;
                        *isuppz.add(2 * k + 1) = last as c_int + 1;
                    }
                }
            }
            0
        });
    }
}
