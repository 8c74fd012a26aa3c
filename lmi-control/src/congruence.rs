//! congruence: whether a constraint is carried by the congruence of Eq. (35) (see
//! [`crate::check`]'s docs): from its readings at T = I, T_k = 2I and a generic T,
//! the row and column patterns S_r, S_c (T-blocks and identity rows) with
//! M(T) = S_rᵀ M(I) S_c, or none; and the assembly of S from the patterns.

use std::collections::HashMap;

use crate::matrix::Matrix;

/// One block of the congruence pattern S: an identity row or the T of synth `k`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Blk {
    Id,
    T(usize, usize),
}

pub(crate) fn build_s(pattern: &[Blk], ts: &[Option<Matrix>]) -> Option<Matrix> {
    let n: usize = pattern
        .iter()
        .map(|b| match b {
            Blk::Id => 1,
            Blk::T(_, s) => *s,
        })
        .sum();
    let mut s = Matrix::zeros(n, n);
    let mut at = 0;
    for b in pattern {
        match *b {
            Blk::Id => {
                s.set(at, at, 1.0);
                at += 1;
            }
            Blk::T(k, size) => {
                let t = ts.get(k)?.as_ref()?;
                if t.rows != size || t.cols != size {
                    return None;
                }
                for i in 0..size {
                    for j in 0..size {
                        s.set(at + i, at + j, t.get(i, j));
                    }
                }
                at += size;
            }
        }
    }
    Some(s)
}

/// The factor (1 or 2) by which each row and column of a constraint scales when T_k
/// goes from I to 2I: the candidates consistent with `m2 = diag(a) m1 diag(b)`
/// (`symmetric`: a = b). A connected set of entries that all double leaves open which
/// side carries the T; both choices are returned (at most `limit` in all).
fn scale_factors(
    m1: &Matrix,
    m2: &Matrix,
    symmetric: bool,
    limit: usize,
) -> Vec<(Vec<f64>, Vec<f64>)> {
    let (r, c) = (m1.rows, m1.cols);
    if m2.rows != r || m2.cols != c || (symmetric && r != c) {
        return Vec::new();
    }
    let scale = m1.max_abs().max(m2.max_abs());
    let tiny = 1e-9 * scale;
    // Variables: rows 0..r, columns r..r+c (or the rows again when symmetric).
    let nv = if symmetric { r } else { r + c };
    let col = |j: usize| if symmetric { j } else { r + j };
    let mut edges: Vec<Vec<(usize, f64)>> = vec![Vec::new(); nv];
    for i in 0..r {
        for j in 0..c {
            let (x1, x2) = (m1.get(i, j), m2.get(i, j));
            if x1.abs() <= tiny {
                if x2.abs() > tiny {
                    return Vec::new();
                }
                continue;
            }
            let q = x2 / x1;
            let Some(q) = [1.0, 2.0, 4.0]
                .into_iter()
                .find(|w| (q - w).abs() <= 1e-9 * w)
            else {
                return Vec::new();
            };
            edges[i].push((col(j), q));
            edges[col(j)].push((i, q));
        }
    }
    // Connected components, each with its consistent root choices.
    let mut comp = vec![usize::MAX; nv];
    let mut choices: Vec<Vec<Vec<(usize, f64)>>> = Vec::new();
    for root in 0..nv {
        if comp[root] != usize::MAX {
            continue;
        }
        let id = choices.len();
        let mut members = vec![root];
        comp[root] = id;
        let mut k = 0;
        while k < members.len() {
            for &(w, _) in &edges[members[k]] {
                if comp[w] == usize::MAX {
                    comp[w] = id;
                    members.push(w);
                }
            }
            k += 1;
        }
        let mut ok = Vec::new();
        for start in [1.0, 2.0] {
            let mut val: HashMap<usize, f64> = HashMap::new();
            val.insert(root, start);
            let mut stack = vec![root];
            let mut good = true;
            while let Some(u) = stack.pop() {
                for &(w, q) in &edges[u] {
                    let want = q / val[&u];
                    match val.get(&w) {
                        Some(&have) if have != want => good = false,
                        Some(_) => {}
                        None if want == 1.0 || want == 2.0 => {
                            val.insert(w, want);
                            stack.push(w);
                        }
                        None => good = false,
                    }
                }
            }
            if good {
                ok.push(val.into_iter().collect());
            }
            // An isolated row or column scales like nothing: 1.
            if edges[root].is_empty() {
                break;
            }
        }
        if ok.is_empty() {
            return Vec::new();
        }
        choices.push(ok);
    }
    let mut out: Vec<Vec<f64>> = vec![vec![1.0; nv]];
    for options in &choices {
        let mut next = Vec::new();
        for base in &out {
            for o in options {
                let mut v = base.clone();
                for &(w, x) in o {
                    v[w] = x;
                }
                next.push(v);
            }
        }
        next.truncate(limit);
        out = next;
    }
    out.into_iter()
        .map(|v| {
            let a = v[..r].to_vec();
            let b = if symmetric {
                a.clone()
            } else {
                v[r..].to_vec()
            };
            (a, b)
        })
        .collect()
}

/// Which synth's T each row (or column) belongs to.
type Owners = Vec<Option<usize>>;

/// Rows (or columns) that scale by 2 under T_k: they must come in whole blocks of the
/// size of T_k, and no row may belong to two synths' T.
fn claim(owner: &mut [Option<usize>], factors: &[f64], k: usize, size: usize) -> bool {
    for (o, &f) in owner.iter_mut().zip(factors) {
        if f == 2.0 {
            if o.is_some() {
                return false;
            }
            *o = Some(k);
        }
    }
    let mut i = 0;
    while i < owner.len() {
        if owner[i] == Some(k) {
            if i + size > owner.len() || (i..i + size).any(|r| owner[r] != Some(k)) {
                return false;
            }
            i += size;
        } else {
            i += 1;
        }
    }
    true
}

fn blocks(owner: &[Option<usize>], sizes: &[(usize, usize)]) -> Vec<Blk> {
    let mut pattern = Vec::new();
    let mut i = 0;
    while i < owner.len() {
        match owner[i] {
            Some(k) => {
                let size = sizes.iter().find(|p| p.0 == k).map_or(1, |p| p.1);
                pattern.push(Blk::T(k, size));
                i += size.max(1);
            }
            None => {
                pattern.push(Blk::Id);
                i += 1;
            }
        }
    }
    pattern
}

/// The row and column patterns (S_r, S_c) of the congruence that carries a constraint
/// (module docs): `m1` is its matrix at T = I, `probes` its matrix at T_k = 2I (the
/// other T's = I) with the size of T_k, `mt` its matrix at the generic T's `ts`.
/// `None` when no pattern makes M(T) = S_rᵀ M(I) S_c hold at the generic point.
pub(crate) fn congruence(
    m1: &Matrix,
    probes: &[(usize, usize, Matrix)],
    mt: &Matrix,
    ts: &[Option<Matrix>],
    symmetric: bool,
) -> Option<(Vec<Blk>, Vec<Blk>)> {
    const LIMIT: usize = 64;
    let sizes: Vec<(usize, usize)> = probes.iter().map(|p| (p.0, p.1)).collect();
    // Every combination of the candidates of each synth (at most LIMIT).
    let mut combos: Vec<(Owners, Owners)> = vec![(vec![None; m1.rows], vec![None; m1.cols])];
    for (k, size, m2) in probes {
        let cands = scale_factors(m1, m2, symmetric, LIMIT);
        let mut next = Vec::new();
        for (ro, co) in &combos {
            for (a, b) in &cands {
                let (mut ro, mut co) = (ro.clone(), co.clone());
                if claim(&mut ro, a, *k, *size) && claim(&mut co, b, *k, *size) {
                    next.push((ro, co));
                }
            }
        }
        next.truncate(LIMIT);
        combos = next;
    }
    for (ro, co) in combos {
        let (pr, pc) = (blocks(&ro, &sizes), blocks(&co, &sizes));
        let (Some(sr), Some(sc)) = (build_s(&pr, ts), build_s(&pc, ts)) else {
            continue;
        };
        let (Some(expect), Some(size)) = (
            congruent2(&sr, m1, &sc),
            congruent2(&sr.map(f64::abs), &m1.map(f64::abs), &sc.map(f64::abs)),
        ) else {
            continue;
        };
        let Ok(off) = mt.sub(&expect) else { continue };
        if off.max_abs() <= 1e-8 * size.max_abs().max(f64::MIN_POSITIVE) {
            return Some((pr, pc));
        }
    }
    None
}

/// S_rᵀ M S_c.
pub(crate) fn congruent2(sr: &Matrix, m: &Matrix, sc: &Matrix) -> Option<Matrix> {
    sr.transpose().matmul(m).ok()?.matmul(sc).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The congruence test on hand-made readings of a 2x2 T-block: `K.X` (M(T) = TᵀPT)
    /// is carried; `K.X - 8I` (M(T) = TᵀPT - 8I) is not.
    #[test]
    fn congruence_test_separates_homogeneous_forms() {
        let p = Matrix::from_rows(&[[2.0, 0.5], [0.5, 1.0]]).unwrap();
        let t = Matrix::from_rows(&[[1.2, -0.3], [0.4, 0.9]]).unwrap();
        let two = Matrix::eye(2).scale(2.0);
        let tpt = |t: &Matrix| t.transpose().matmul(&p).unwrap().matmul(t).unwrap();
        let ts = vec![Some(t.clone())];
        let probes = vec![(0, 2, tpt(&two))];
        let found = congruence(&p, &probes, &tpt(&t), &ts, true);
        assert_eq!(found, Some((vec![Blk::T(0, 2)], vec![Blk::T(0, 2)])));
        let eight = Matrix::eye(2).scale(8.0);
        let m1 = p.sub(&eight).unwrap();
        let probes = vec![(0, 2, tpt(&two).sub(&eight).unwrap())];
        let mt = tpt(&t).sub(&eight).unwrap();
        assert_eq!(congruence(&m1, &probes, &mt, &ts, true), None);
    }
}
