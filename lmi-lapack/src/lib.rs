//! Pure-Rust BLAS/LAPACK provider for Clarabel's SDP cones: exports the Fortran-ABI symbols
//! (`dgemm_`, `dpotrf_`, `dsyevr_`, ...) that Clarabel's `blas`/`lapack` crates declare, and
//! computes them with faer 0.21. Input: raw column-major arrays passed by pointer, exactly as the
//! reference Fortran routines receive them. Output: the same arrays, overwritten as the reference
//! routines document. Invariants: only the parts of the arrays that the reference routine may
//! write are written (the unreferenced triangle, padding rows below a leading dimension and
//! unused outputs stay as they were), and no panic ever crosses the FFI boundary.
//!
//! # Why this exists
//!
//! The workspace enables Clarabel's `sdp` feature with `blas-src`/`lapack-src` but *no* backend,
//! so the symbols must come from somewhere: this crate defines them, and the default build
//! therefore needs no system library. It is a crate of its own, linked only when lmi-solver's
//! default feature `pure-rust-lapack` is on: an embedder who links another BLAS/LAPACK turns
//! default features off and gets no clashing `dgemm_`. The symbols live in this crate's rlib;
//! a binary keeps them only if something references the object file that holds them, which
//! is what [`ensure_linked`] does (the solver calls it before every Clarabel solve).
//!
//! # Using OpenBLAS instead
//!
//! `cargo build -p lmi-solver --features openblas` switches Clarabel to `sdp-openblas`, and the
//! solver no longer calls [`ensure_linked`], so this provider is not linked in. It is never the
//! default, and it needs the system library: `apt-get install libopenblas-dev libgfortran-12-dev`
//! on Debian 12. Caveat: on Linux Clarabel enables `openblas-src` with only its `static`
//! feature, which builds OpenBLAS from a source tarball downloaded at build time; offline that
//! build fails. Adding `openblas-src = { version = "0.10", optional = true,
//! default-features = false, features = ["system"] }` to lmi-solver and `"dep:openblas-src"` to
//! the `openblas` feature makes it link the system library (pkg-config) instead; that is how the
//! OpenBLAS figures quoted in `benches/lapack_kernels.rs` were obtained.
//!
//! # Routines
//!
//! | symbol | supported | notes |
//! | --- | --- | --- |
//! | `dgemm_` | all of `transa`/`transb` in `N`,`T`,`C` | faer matmul |
//! | `dgemv_` | `N`,`T`,`C`; any non-zero `incx`/`incy` (negative ones walk backwards as in the reference) | faer matmul on strided vectors |
//! | `dsymv_` | `U`,`L`; any non-zero increments | hand-written reference loops (O(n²), memory bound) |
//! | `dsyrk_`, `dsyr2k_` | `U`,`L` × `N`,`T`,`C` | faer triangular matmul; only the `uplo` triangle of C is written |
//! | `dpotrf_` | `U`,`L` | reference-style unblocked loops for n ≤ 40 (faer's fixed cost dominates there), faer LLᵀ on a contiguous copy of the referenced triangle above |
//! | `dpotrs_` | `U`,`L` | two faer triangular solves |
//! | `dsyevr_` | `jobz` `N`,`V`; `range` `A`,`V`,`I`; `uplo` `U`,`L` | faer self-adjoint EVD; `abstol` is ignored |
//! | `dgesdd_` | `jobz` `A`,`S`,`O`,`N` | faer SVD |
//! | `dgesvd_` | `jobu`/`jobvt` each in `A`,`S`,`O`,`N` (not both `O`) | faer SVD |
//! | `dgesv_` | any `n`, `nrhs` | faer LU with partial pivoting; reference `dgetf2` on exact singularity |
//!
//! Flags are read case-insensitively, as `LSAME` does. Every other flag value is an argument
//! error.
//!
//! # Errors
//!
//! * LAPACK argument errors set `info = -i` for the i-th argument, with the reference's checks in
//!   the reference's order, and return without touching anything else. Unlike the reference,
//!   nothing is printed and `xerbla` is not called (the reference `xerbla` stops the program).
//! * BLAS routines have no `info`: the reference calls `xerbla`, which prints and stops. Here an
//!   argument error prints the reference message on stderr, is recorded for
//!   [`take_last_blas_error`], and the call returns **without touching any output**.
//! * Numerical failures use the LAPACK codes: `dpotrf_` returns the order of the first leading
//!   minor that is not positive definite; `dgesv_` the 1-based index of the first exactly zero
//!   pivot `U(i,i)`; `dsyevr_`/`dgesvd_` return `info = 1` when the iteration does not converge or
//!   the referenced input holds a NaN/∞; `dgesdd_` returns `info = 1` on non-convergence and
//!   `info = -4` for a NaN (as LAPACK ≥ 3.7 does).
//! * A panic inside the provider (a bug) is caught, reported on stderr and turned into
//!   `info = PANIC_INFO` (-9999) for LAPACK routines, or into a no-op for BLAS routines; an
//!   unwinding panic must not leave an `extern "C"` function because that aborts the process.
//!
//! # Workspace
//!
//! Workspace queries (`lwork = -1`, and `liwork = -1` for `dsyevr_`) return the sizes the
//! reference LAPACK documents, so code written against this provider also runs against a real
//! LAPACK. The caller's `work`/`iwork` arrays are otherwise not used: faer's scratch space is
//! allocated per call, which costs O(n²) against the O(n³) of the factorizations. `dsyevr_`
//! enforces the reference minimum sizes (26n and 10n); the SVDs only require `lwork ≥ 1`, since
//! the reference minimum depends on an internal path choice and a larger value would reject
//! calls the reference accepts.
//!
//! # Parallelism
//!
//! Each kernel runs sequentially (`Par::Seq`) below a flop-count threshold and on rayon's global
//! pool (`Par::rayon(0)`) above it. The threshold ([`DEFAULT_RAYON_THRESHOLD`], set by
//! measurement with `benches/lapack_kernels.rs` on the 2-core development machine) can be changed
//! with [`set_rayon_threshold`]; `usize::MAX` keeps everything sequential. `dgemv_` and `dsymv_`
//! are memory bound and always sequential.
#![allow(clippy::missing_safety_doc, clippy::too_many_arguments)]

mod blas;
mod chol;
mod eig;
mod lu;
mod svd;

#[cfg(test)]
mod tests;

pub use blas::{dgemm_, dgemv_, dsymv_, dsyr2k_, dsyrk_};
pub use chol::{dpotrf_, dpotrs_};
pub use eig::dsyevr_;
pub use lu::dgesv_;
pub use svd::{dgesdd_, dgesvd_};

use faer::Par;
use std::cell::Cell;
use std::ffi::{c_char, c_int};
use std::io::Write;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::ptr::NonNull;
use std::sync::atomic::{AtomicUsize, Ordering};

/// `info` returned by a LAPACK routine when the provider itself panicked (a bug, never a
/// property of the input). It is negative like an argument error but names no argument.
pub const PANIC_INFO: c_int = -9999;

/// Flop count from which kernels run on rayon's pool. Measured with `benches/lapack_kernels.rs`:
/// on 2 cores, `Par::rayon` starts to beat `Par::Seq` for gemm around n = 128 (2·n³ ≈ 4·10⁶), and
/// for the factorizations at similar flop counts; below that the thread hand-off costs more
/// than it saves.
pub const DEFAULT_RAYON_THRESHOLD: usize = 4_000_000;

static RAYON_THRESHOLD: AtomicUsize = AtomicUsize::new(DEFAULT_RAYON_THRESHOLD);

/// Sets the flop count from which kernels use rayon (`usize::MAX`: always sequential, `0`:
/// always parallel). Global, for every thread.
pub fn set_rayon_threshold(flops: usize) {
    RAYON_THRESHOLD.store(flops, Ordering::Relaxed);
}

/// The current flop threshold of [`set_rayon_threshold`].
pub fn rayon_threshold() -> usize {
    RAYON_THRESHOLD.load(Ordering::Relaxed)
}

/// Parallelism for a kernel of about `flops` floating-point operations.
fn par_for(flops: usize) -> Par {
    if flops >= rayon_threshold() {
        let par = Par::rayon(0);
        if par.degree() > 1 {
            return par;
        }
    }
    Par::Seq
}

/// Keeps every exported symbol in the final binary.
///
/// Clarabel references `dgemm_` and friends from its own object files, which the linker sees
/// after lmi-solver's; an object of this rlib is only loaded if something already loaded
/// references it. Calling this function (it does nothing at run time) from the code that
/// starts a Clarabel solve makes sure every symbol is defined.
pub fn ensure_linked() {
    let symbols: [*const (); 11] = [
        dgemm_ as *const (),
        dgemv_ as *const (),
        dsymv_ as *const (),
        dsyrk_ as *const (),
        dsyr2k_ as *const (),
        dpotrf_ as *const (),
        dpotrs_ as *const (),
        dsyevr_ as *const (),
        dgesdd_ as *const (),
        dgesvd_ as *const (),
        dgesv_ as *const (),
    ];
    std::hint::black_box(symbols);
}

/// Symbols in the order of [`ensure_linked`], for the test-only call counters.
#[derive(Clone, Copy)]
enum Sym {
    Dgemm,
    Dgemv,
    Dsymv,
    Dsyrk,
    Dsyr2k,
    Dpotrf,
    Dpotrs,
    Dsyevr,
    Dgesdd,
    Dgesvd,
    Dgesv,
}

/// Per-symbol call counts, so that the end-to-end tests can show that Clarabel really went
/// through this provider. Compiled only into test builds.
#[cfg(test)]
static CALLS: [AtomicUsize; 11] = [const { AtomicUsize::new(0) }; 11];

#[inline]
fn note_call(sym: Sym) {
    #[cfg(test)]
    CALLS[sym as usize].fetch_add(1, Ordering::Relaxed);
    #[cfg(not(test))]
    let _ = sym;
}

thread_local! {
    static LAST_BLAS_ERROR: Cell<Option<(&'static str, c_int)>> = const { Cell::new(None) };
}

/// Returns and clears the last BLAS argument error of this thread: the routine name and the
/// 1-based number of the offending parameter (what the reference `xerbla` would have printed).
pub fn take_last_blas_error() -> Option<(&'static str, c_int)> {
    LAST_BLAS_ERROR.with(|c| c.take())
}

/// Reads a Fortran `CHARACTER*1` flag, upper-cased (LAPACK's `LSAME` ignores case).
///
/// # Safety
/// `p` must point to a readable `c_char`.
#[inline]
unsafe fn flag(p: *const c_char) -> u8 {
    (unsafe { *p } as u8).to_ascii_uppercase()
}

/// Reads a Fortran `INTEGER` argument.
///
/// # Safety
/// `p` must point to a readable `c_int`.
#[inline]
unsafe fn int(p: *const c_int) -> c_int {
    unsafe { *p }
}

/// Reads a Fortran `DOUBLE PRECISION` scalar argument.
///
/// # Safety
/// `p` must point to a readable `f64`.
#[inline]
unsafe fn real(p: *const f64) -> f64 {
    unsafe { *p }
}

/// The reference leading-dimension test `ld >= max(1, rows)`.
#[inline]
fn ld_ok(ld: c_int, rows: c_int) -> bool {
    ld >= rows.max(1)
}

/// Converts a checked, non-negative `INTEGER` to `usize`.
#[inline]
fn us(x: c_int) -> usize {
    usize::try_from(x).unwrap_or(0)
}

/// Runs the body of a BLAS routine. `Err(i)` is an argument error on parameter `i`: it is
/// printed like the reference `xerbla` does and recorded, and the routine returns having
/// touched nothing. A panic becomes a no-op with a message.
fn blas_call(name: &'static str, sym: Sym, body: impl FnOnce() -> Result<(), c_int>) {
    note_call(sym);
    match catch_unwind(AssertUnwindSafe(body)) {
        Ok(Ok(())) => {}
        Ok(Err(param)) => {
            // `eprintln!` panics if stderr is closed; a panic must not leave this function.
            let _ = writeln!(
                std::io::stderr(),
                " ** On entry to {name} parameter number {param} had an illegal value \
                 (lmi-solver BLAS: call ignored, outputs untouched)"
            );
            LAST_BLAS_ERROR.with(|c| c.set(Some((name, param))));
        }
        Err(payload) => report_panic(name, payload.as_ref()),
    }
}

/// Runs the body of a LAPACK routine and stores its return value into `info`; a panic is
/// reported and stored as [`PANIC_INFO`].
///
/// # Safety
/// `info` must be null or point to a writable `c_int`.
unsafe fn lapack_call(
    name: &'static str,
    sym: Sym,
    info: *mut c_int,
    body: impl FnOnce() -> c_int,
) {
    note_call(sym);
    let code = match catch_unwind(AssertUnwindSafe(body)) {
        Ok(code) => code,
        Err(payload) => {
            report_panic(name, payload.as_ref());
            PANIC_INFO
        }
    };
    if !info.is_null() {
        unsafe { *info = code };
    }
}

fn report_panic(name: &str, payload: &(dyn std::any::Any + Send)) {
    let msg = payload
        .downcast_ref::<&str>()
        .copied()
        .or_else(|| payload.downcast_ref::<String>().map(String::as_str))
        .unwrap_or("(non-string panic payload)");
    let _ = writeln!(
        std::io::stderr(),
        "lmi-solver BLAS/LAPACK: internal panic in {name}: {msg}"
    );
}

/// A column-major array as the Fortran routines see it: `ptr` to element (0, 0), `ld` the
/// distance between columns. Shapes and leading dimensions are checked by the caller.
#[derive(Clone, Copy)]
struct Dense {
    ptr: *mut f64,
    rows: usize,
    cols: usize,
    ld: usize,
}

impl Dense {
    /// A view of caller memory. A null pointer is replaced by a dangling one so that empty views
    /// stay valid; a non-empty view of a null pointer is the caller's bug, as in Fortran.
    fn new(ptr: *const f64, rows: usize, cols: usize, ld: usize) -> Self {
        let ptr = if ptr.is_null() {
            NonNull::<f64>::dangling().as_ptr()
        } else {
            ptr.cast_mut()
        };
        Self {
            ptr,
            rows,
            cols,
            ld,
        }
    }

    /// faer view.
    ///
    /// # Safety
    /// The `rows × cols` elements at stride (1, ld) must be readable for `'a`, with no
    /// concurrent writer.
    unsafe fn mat<'a>(self) -> faer::MatRef<'a, f64> {
        unsafe { faer::MatRef::from_raw_parts(self.ptr, self.rows, self.cols, 1, self.ld as isize) }
    }

    /// Mutable faer view.
    ///
    /// # Safety
    /// As [`Dense::mat`], writable and not aliased for `'a`.
    unsafe fn mat_mut<'a>(self) -> faer::MatMut<'a, f64> {
        unsafe {
            faer::MatMut::from_raw_parts_mut(self.ptr, self.rows, self.cols, 1, self.ld as isize)
        }
    }

    /// Rows `r0..r1` of column `j` as a slice.
    ///
    /// # Safety
    /// As [`Dense::mat_mut`], for that part of the column.
    unsafe fn col_mut<'a>(self, j: usize, r0: usize, r1: usize) -> &'a mut [f64] {
        debug_assert!(r0 <= r1 && r1 <= self.rows && j < self.cols);
        unsafe { std::slice::from_raw_parts_mut(self.ptr.add(j * self.ld + r0), r1 - r0) }
    }

    /// Element (i, j).
    ///
    /// # Safety
    /// The element must be readable.
    #[inline]
    unsafe fn get(self, i: usize, j: usize) -> f64 {
        unsafe { *self.ptr.add(j * self.ld + i) }
    }

    /// Writes element (i, j).
    ///
    /// # Safety
    /// The element must be writable.
    #[inline]
    unsafe fn set(self, i: usize, j: usize, v: f64) {
        unsafe { *self.ptr.add(j * self.ld + i) = v }
    }

    /// `C := beta * C` on the whole array; `beta = 0` writes zeros without reading C, so NaN or
    /// ∞ in C do not propagate (BLAS semantics).
    ///
    /// # Safety
    /// As [`Dense::mat_mut`].
    unsafe fn scale(self, beta: f64) {
        for j in 0..self.cols {
            unsafe { scale_slice(self.col_mut(j, 0, self.rows), beta) };
        }
    }

    /// `C := beta * C` on the `upper`/lower triangle (with diagonal) of a square array only.
    ///
    /// # Safety
    /// As [`Dense::mat_mut`], for that triangle.
    unsafe fn scale_triangle(self, upper: bool, beta: f64) {
        for j in 0..self.cols {
            let (r0, r1) = if upper { (0, j + 1) } else { (j, self.rows) };
            unsafe { scale_slice(self.col_mut(j, r0, r1), beta) };
        }
    }
}

fn scale_slice(x: &mut [f64], beta: f64) {
    if beta == 0.0 {
        x.fill(0.0);
    } else if beta != 1.0 {
        x.iter_mut().for_each(|v| *v *= beta);
    }
}

/// Whether every element of the `upper`/lower triangle (`None`: the whole array) is finite.
///
/// # Safety
/// As [`Dense::mat`], for the inspected part.
unsafe fn all_finite(a: Dense, triangle: Option<bool>) -> bool {
    (0..a.cols).all(|j| {
        let (r0, r1) = match triangle {
            None => (0, a.rows),
            Some(true) => (0, (j + 1).min(a.rows)),
            Some(false) => (j.min(a.rows), a.rows),
        };
        (r0..r1).all(|i| unsafe { a.get(i, j) }.is_finite())
    })
}

/// Scratch memory for a faer routine.
fn scratch(req: faer::dyn_stack::StackReq) -> faer::dyn_stack::MemBuffer {
    faer::dyn_stack::MemBuffer::new(req)
}

/// Stores a workspace size into `work[0]` (a `DOUBLE PRECISION` array, as LAPACK does).
///
/// # Safety
/// `work` must be null or point to a writable `f64`.
unsafe fn set_work_size(work: *mut f64, size: usize) {
    if !work.is_null() {
        unsafe { *work = size as f64 };
    }
}
