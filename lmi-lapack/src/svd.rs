//! Singular value decomposition symbols `dgesdd_` and `dgesvd_`. Input: a general `m × n`
//! matrix A and the job flags. Output: the singular values in descending order in `s`, and the
//! requested left vectors U and right vectors Vᵀ in U/VT or (for the `O` jobs) over A. Both
//! symbols compute the same faer SVD; they differ only in their argument conventions. A is
//! overwritten only where an `O` job says so (the reference destroys it in every case).
use super::{
    Dense, Sym, all_finite, flag, int, lapack_call, ld_ok, par_for, scratch, set_work_size, us,
};
use faer::dyn_stack::MemStack;
use faer::linalg::svd::{ComputeSvdVectors, svd, svd_scratch};
use faer::{Col, Mat};
use std::ffi::{c_char, c_int};

/// Where a set of singular vectors goes.
#[derive(Clone, Copy, PartialEq, Debug)]
enum Job {
    /// All m columns of U (all n rows of Vᵀ) into U (VT).
    All,
    /// The first min(m, n) into U (VT).
    Some,
    /// The first min(m, n) over A.
    Overwrite,
    /// Not computed.
    None,
}

impl Job {
    fn parse(c: u8) -> Option<Self> {
        match c {
            b'A' => Some(Self::All),
            b'S' => Some(Self::Some),
            b'O' => Some(Self::Overwrite),
            b'N' => Some(Self::None),
            _ => None,
        }
    }

    fn faer(self) -> ComputeSvdVectors {
        match self {
            Self::All => ComputeSvdVectors::Full,
            Self::Some | Self::Overwrite => ComputeSvdVectors::Thin,
            Self::None => ComputeSvdVectors::No,
        }
    }
}

/// Failure of the shared computation.
enum SvdFail {
    NoConvergence,
}

/// Computes the SVD of A (`m × n`, both > 0) and stores the parts the jobs ask for.
///
/// # Safety
/// All pointers must be valid for the shapes implied by the (already checked) arguments.
unsafe fn compute(
    ju: Job,
    jv: Job,
    ad: Dense,
    s: *mut f64,
    u: *mut f64,
    ldu: usize,
    vt: *mut f64,
    ldvt: usize,
) -> Result<(), SvdFail> {
    let (m, n) = (ad.rows, ad.cols);
    let k = m.min(n);
    let ucols = match ju {
        Job::All => m,
        Job::None => 0,
        _ => k,
    };
    let vcols = match jv {
        Job::All => n,
        Job::None => 0,
        _ => k,
    };
    let par = par_for(4 * m * n * k + 8 * k * k * k);
    let req = svd_scratch::<f64>(m, n, ju.faer(), jv.faer(), par, Default::default());
    let mut buf = scratch(req);
    let mut sv = Col::<f64>::zeros(k);
    let mut um = Mat::<f64>::zeros(m, ucols);
    let mut vm = Mat::<f64>::zeros(n, vcols);
    unsafe {
        svd(
            ad.mat(),
            sv.as_mut().as_diagonal_mut(),
            (ju != Job::None).then(|| um.as_mut()),
            (jv != Job::None).then(|| vm.as_mut()),
            par,
            MemStack::new(&mut buf),
            Default::default(),
        )
        .map_err(|_| SvdFail::NoConvergence)?;
        for i in 0..k {
            *s.add(i) = sv[i];
        }
        if ju != Job::None {
            let dst = if ju == Job::Overwrite {
                Dense::new(ad.ptr, m, ucols, ad.ld)
            } else {
                Dense::new(u, m, ucols, ldu)
            };
            for j in 0..ucols {
                for i in 0..m {
                    dst.set(i, j, um[(i, j)]);
                }
            }
        }
        if jv != Job::None {
            // Vᵀ has `vcols` rows: row i of Vᵀ is column i of V.
            let dst = if jv == Job::Overwrite {
                Dense::new(ad.ptr, vcols, n, ad.ld)
            } else {
                Dense::new(vt, vcols, n, ldvt)
            };
            for j in 0..n {
                for i in 0..vcols {
                    dst.set(i, j, vm[(j, i)]);
                }
            }
        }
    }
    Ok(())
}

/// SVD, divide-and-conquer interface (`jobz` in `A`, `S`, `O`, `N`).
///
/// `iwork` (8 min(m, n) integers in the reference) is not used.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dgesdd_(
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
) {
    let _ = iwork;
    unsafe {
        lapack_call("DGESDD", Sym::Dgesdd, info, || {
            let Some(job) = Job::parse(flag(jobz)) else {
                return -1;
            };
            let (m, n, lda, ldu, ldvt) = (int(m), int(n), int(lda), int(ldu), int(ldvt));
            let lwork = int(lwork);
            if m < 0 {
                return -2;
            }
            if n < 0 {
                return -3;
            }
            if !ld_ok(lda, m) {
                return -5;
            }
            let mn = m.min(n);
            let all_or_some = matches!(job, Job::All | Job::Some);
            if ldu < 1 || (all_or_some && ldu < m) || (job == Job::Overwrite && m < n && ldu < m) {
                return -8;
            }
            if ldvt < 1
                || (job == Job::All && ldvt < n)
                || (job == Job::Some && ldvt < mn)
                || (job == Job::Overwrite && m >= n && ldvt < n)
            {
                return -10;
            }
            // The reference's documented minimum for each job (always enough for it).
            let (mn_, mx_) = (us(mn), us(m.max(n)));
            let lw = if mn == 0 {
                1
            } else {
                match job {
                    Job::None => 3 * mn_ + mx_.max(7 * mn_),
                    Job::Overwrite => 3 * mn_ + mx_.max(5 * mn_ * mn_ + 4 * mn_),
                    Job::Some => 4 * mn_ * mn_ + 7 * mn_,
                    Job::All => 4 * mn_ * mn_ + 6 * mn_ + mx_,
                }
            };
            let lquery = lwork == -1;
            if lwork < 1 && !lquery {
                return -12;
            }
            set_work_size(work, lw);
            if lquery || mn == 0 {
                return 0;
            }
            let (m, n) = (us(m), us(n));
            let ad = Dense::new(a, m, n, us(lda));
            if !all_finite(ad, None) {
                return -4;
            }
            // jobz = O puts U over A when m ≥ n, and Vᵀ over A when m < n.
            let (ju, jv) = match job {
                Job::Overwrite if m >= n => (Job::Overwrite, Job::All),
                Job::Overwrite => (Job::All, Job::Overwrite),
                j => (j, j),
            };
            match compute(ju, jv, ad, s, u, us(ldu), vt, us(ldvt)) {
                Ok(()) => 0,
                Err(SvdFail::NoConvergence) => 1,
            }
        });
    }
}

/// SVD, QR-iteration interface (`jobu`, `jobvt` each in `A`, `S`, `O`, `N`, not both `O`).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dgesvd_(
    jobu: *const c_char,
    jobvt: *const c_char,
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
    info: *mut c_int,
) {
    unsafe {
        lapack_call("DGESVD", Sym::Dgesvd, info, || {
            let Some(ju) = Job::parse(flag(jobu)) else {
                return -1;
            };
            let jv = match Job::parse(flag(jobvt)) {
                Some(Job::Overwrite) if ju == Job::Overwrite => return -2,
                Some(j) => j,
                None => return -2,
            };
            let (m, n, lda, ldu, ldvt) = (int(m), int(n), int(lda), int(ldu), int(ldvt));
            let lwork = int(lwork);
            if m < 0 {
                return -3;
            }
            if n < 0 {
                return -4;
            }
            if !ld_ok(lda, m) {
                return -6;
            }
            let mn = m.min(n);
            if ldu < 1 || (matches!(ju, Job::All | Job::Some) && ldu < m) {
                return -9;
            }
            if ldvt < 1 || (jv == Job::All && ldvt < n) || (jv == Job::Some && ldvt < mn) {
                return -11;
            }
            let (mn_, mx_) = (us(mn), us(m.max(n)));
            let lw = if mn == 0 {
                1
            } else {
                (3 * mn_ + mx_).max(5 * mn_)
            };
            let lquery = lwork == -1;
            if lwork < 1 && !lquery {
                return -13;
            }
            set_work_size(work, lw);
            if lquery || mn == 0 {
                return 0;
            }
            let (m, n) = (us(m), us(n));
            let ad = Dense::new(a, m, n, us(lda));
            if !all_finite(ad, None) {
                return 1;
            }
            match compute(ju, jv, ad, s, u, us(ldu), vt, us(ldvt)) {
                Ok(()) => 0,
                Err(SvdFail::NoConvergence) => 1,
            }
        });
    }
}
