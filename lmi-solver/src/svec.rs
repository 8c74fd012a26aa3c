//! The single home of Clarabel's PSD triangle convention (`svec`/`smat`).
//!
//! Stage: shared by `compile` (matrix → cone rows), `retrieve` (dual rows → matrix),
//! `export` (cone rows → SDPA matrices) and `text` (row labels).
//! Input/output: dense symmetric matrices (row-major `&[f64]`, `n*n` entries) and
//! vectors of length `n(n+1)/2`.
//!
//! The convention, verified against the Clarabel 0.11.1 source:
//! - `clarabel-0.11.1/src/algebra/dense/matrix_math.rs`, `svec_to_mat` and
//!   `mat_to_svec`: the vector walks the **upper** triangle **column by column**
//!   (`for col in 0..n { for row in 0..=col { .. } }`); diagonal entries are stored
//!   as they are, an off-diagonal entry `(row, col)` is stored as
//!   `(M[row,col] + M[col,row]) / √2`, i.e. `√2 · M[row,col]` for a symmetric matrix,
//!   and `svec_to_mat` multiplies it back by `1/√2` into both triangles;
//! - `clarabel-0.11.1/src/algebra/scalarmath.rs`, `coord_to_upper_triangular_index`:
//!   entry `(i, j)` with `i <= j` sits at position `j(j+1)/2 + i` (0-based), and
//!   `triangular_index(k) = k(k+3)/2` is the position of diagonal entry `(k, k)`
//!   (used by `PSDTriangleCone::scaled_unit_shift` in
//!   `src/solver/core/cones/psdtrianglecone.rs` to add `αI`).
//!
//! With this scaling the map is an isometry: `⟨svec(X), svec(Y)⟩ = tr(XY)` for
//! symmetric `X`, `Y`, which is why the PSD cone is self-dual in these coordinates.
//!
//! Invariant: no other module computes a triangle position or multiplies by √2.

/// `√2`, the off-diagonal scale factor.
pub const SQRT_2: f64 = std::f64::consts::SQRT_2;

/// Length of the svec of an `n x n` matrix: `n(n+1)/2`.
pub fn tri_len(n: usize) -> usize {
    n * (n + 1) / 2
}

/// Position of entry `(i, j)` in the svec (0-based); `(j, i)` gives the same position.
pub fn index(i: usize, j: usize) -> usize {
    let (r, c) = if i <= j { (i, j) } else { (j, i) };
    c * (c + 1) / 2 + r
}

/// The entry `(i, j)` with `i <= j` stored at svec position `k` (inverse of [`index`]).
pub fn coord(k: usize) -> (usize, usize) {
    // Find the column c with c(c+1)/2 <= k < (c+1)(c+2)/2. A float square root gives
    // a first guess; the two loops correct any rounding for very large k.
    let mut c = (((8 * k + 1) as f64).sqrt() as usize).saturating_sub(1) / 2;
    while tri_len(c + 1) <= k {
        c += 1;
    }
    while tri_len(c) > k {
        c -= 1;
    }
    (k - tri_len(c), c)
}

/// The factor applied to entry `(i, j)` when it goes into the svec: `1` on the
/// diagonal, `√2` off it.
pub fn scale(i: usize, j: usize) -> f64 {
    if i == j { 1.0 } else { SQRT_2 }
}

/// The upper-triangle entries `(i, j)`, `i <= j`, in svec order.
pub fn order(n: usize) -> impl Iterator<Item = (usize, usize)> {
    (0..n).flat_map(|j| (0..=j).map(move |i| (i, j)))
}

/// `svec(M)` of an `n x n` row-major matrix. Like Clarabel's `mat_to_svec`, an
/// off-diagonal position receives `(M[i,j] + M[j,i]) / √2`, which is `√2·M[i,j]`
/// when `M` is symmetric.
///
/// # Panics
/// When `m.len() != n * n`.
pub fn svec(n: usize, m: &[f64]) -> Vec<f64> {
    assert_eq!(m.len(), n * n, "svec: expected {n}x{n} entries");
    order(n)
        .map(|(i, j)| {
            if i == j {
                m[i * n + i]
            } else {
                (m[i * n + j] + m[j * n + i]) * std::f64::consts::FRAC_1_SQRT_2
            }
        })
        .collect()
}

/// `smat(v)`: the symmetric `n x n` row-major matrix whose svec is `v`.
///
/// # Panics
/// When `v.len() != n(n+1)/2`.
pub fn smat(n: usize, v: &[f64]) -> Vec<f64> {
    assert_eq!(v.len(), tri_len(n), "smat: expected {} entries", tri_len(n));
    let mut m = vec![0.0; n * n];
    for (k, (i, j)) in order(n).enumerate() {
        let x = v[k] / scale(i, j);
        m[i * n + j] = x;
        m[j * n + i] = x;
    }
    m
}

/// The matrix dimension `n` with `n(n+1)/2 == len`, if there is one.
pub fn side_of_len(len: usize) -> Option<usize> {
    let (i, j) = coord(len.checked_sub(1)?);
    (i == j).then_some(j + 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    use lmi_testkit::{Lcg, Random};

    /// Random symmetric matrices from the shared generator.
    trait Sym {
        fn sym(&mut self, n: usize) -> Vec<f64>;
    }

    impl Sym for Lcg {
        fn sym(&mut self, n: usize) -> Vec<f64> {
            let mut m = vec![0.0; n * n];
            for i in 0..n {
                for j in i..n {
                    let x = self.uniform();
                    m[i * n + j] = x;
                    m[j * n + i] = x;
                }
            }
            m
        }
    }

    #[test]
    fn index_matches_clarabel_table() {
        // The table in clarabel-0.11.1/src/algebra/scalarmath.rs,
        // `test_triangular_index_and_coord`.
        let coords = [
            (0, 0),
            (0, 1),
            (1, 1),
            (0, 2),
            (1, 2),
            (2, 2),
            (0, 3),
            (1, 3),
            (2, 3),
            (3, 3),
        ];
        for (k, &(i, j)) in coords.iter().enumerate() {
            assert_eq!(index(i, j), k);
            assert_eq!(index(j, i), k);
            assert_eq!(coord(k), (i, j));
        }
        // Diagonal positions k(k+3)/2 (Clarabel's `triangular_index`): 0, 2, 5, 9, 14.
        for (k, &p) in [0usize, 2, 5, 9, 14].iter().enumerate() {
            assert_eq!(index(k, k), p);
        }
    }

    #[test]
    fn coord_inverts_index_for_large_sizes() {
        for j in [0usize, 1, 99, 1000, 123_456] {
            for i in [0, j / 2, j] {
                assert_eq!(coord(index(i, j)), (i, j));
            }
        }
        assert_eq!(side_of_len(6), Some(3));
        assert_eq!(side_of_len(7), None);
        assert_eq!(side_of_len(0), None);
        assert_eq!(side_of_len(5050), Some(100));
    }

    #[test]
    fn hand_worked_3x3() {
        // X = [[1, 2, 3],
        //      [2, 4, 5],
        //      [3, 5, 6]]
        // Upper triangle column by column: (1,1)=1; (1,2)=2, (2,2)=4; (1,3)=3, (2,3)=5,
        // (3,3)=6 (1-based), off-diagonals times √2:
        // svec(X) = [1, 2√2, 4, 3√2, 5√2, 6].
        let x = [1.0, 2.0, 3.0, 2.0, 4.0, 5.0, 3.0, 5.0, 6.0];
        let r2 = 2f64.sqrt();
        let expected = [1.0, 2.0 * r2, 4.0, 3.0 * r2, 5.0 * r2, 6.0];
        let v = svec(3, &x);
        for (a, b) in v.iter().zip(expected) {
            assert!((a - b).abs() < 1e-15, "{v:?}");
        }
        // tr(X·X) = Σ X_ij² = 1 + 16 + 36 + 2(4 + 9 + 25) = 129, and
        // |svec(X)|² = 1 + 8 + 16 + 18 + 50 + 36 = 129.
        let dot: f64 = v.iter().map(|a| a * a).sum();
        assert!((dot - 129.0).abs() < 1e-12);
        assert_eq!(smat(3, &v).iter().map(|a| a.round()).collect::<Vec<_>>(), x);
    }

    #[test]
    fn round_trips() {
        let mut g = Lcg(7);
        for n in 1..8 {
            let m = g.sym(n);
            let back = smat(n, &svec(n, &m));
            for (a, b) in m.iter().zip(&back) {
                assert!((a - b).abs() <= 4.0 * f64::EPSILON, "n={n}");
            }
            let v: Vec<f64> = (0..tri_len(n)).map(|_| g.uniform()).collect();
            let again = svec(n, &smat(n, &v));
            for (a, b) in v.iter().zip(&again) {
                assert!((a - b).abs() <= 4.0 * f64::EPSILON, "n={n}");
            }
        }
    }

    #[test]
    fn inner_product_is_trace() {
        let mut g = Lcg(11);
        for n in 1..9 {
            let x = g.sym(n);
            let y = g.sym(n);
            let dot: f64 = svec(n, &x)
                .iter()
                .zip(svec(n, &y))
                .map(|(a, b)| a * b)
                .sum();
            // tr(XY) = Σ_i Σ_k X_ik Y_ki, computed directly.
            let mut tr = 0.0;
            for i in 0..n {
                for k in 0..n {
                    tr += x[i * n + k] * y[k * n + i];
                }
            }
            assert!((dot - tr).abs() <= 1e-13 * (n * n) as f64, "n={n}");
        }
    }

    #[test]
    fn nonsymmetric_input_is_symmetrised_like_clarabel() {
        // mat_to_svec stores (M[0,1] + M[1,0]) / √2 = (1 + 3)/√2 = 2√2.
        let v = svec(2, &[0.0, 1.0, 3.0, 0.0]);
        assert!((v[1] - 2.0 * 2f64.sqrt()).abs() < 1e-15);
    }
}
