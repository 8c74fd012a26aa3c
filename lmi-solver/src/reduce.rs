//! The reduction rewrite: zero diagonal entries of a non-strict LMI force equalities.
//!
//! Stage: first step of [`crate::compile`]; input `&LmiProblem`, output [`Reduction`]
//! (the rewritten constraint list, borrowing every constraint that did not change, plus,
//! for every new constraint, the map back to the original constraint and entries).
//!
//! Source: a non-strict LMI `M(x) ⪰ 0` (or `⪯ 0`) and the set `Z` of indices `k` whose
//! diagonal entry `M(k,k)` is structurally zero: no constant, and every term's
//! variable is already known to be zero (see below). With a block partition this
//! covers in particular every diagonal block written as `0`.
//!
//! Target: the LMI restricted to the indices outside `Z` (rows and columns of `Z`
//! removed; dropped altogether when nothing is left), followed by the equality
//! constraints `M(k,j)(x) = 0` for every `k ∈ Z` and every `j ≠ k` whose entry is
//! not structurally zero. The equalities are grouped into one constraint per
//! diagonal block that is entirely in `Z`, named `NAME.zero_block[b]`, or otherwise
//! one per index, named `NAME.zero_diag[k]` (both 1-based).
//!
//! Why this is exact: if `M ⪰ 0` and `M(k,k) = 0`, every 2x2 principal minor
//! `M(k,k)·M(j,j) − M(k,j)² ≥ 0` forces `M(k,j) = 0`; conversely, when those entries
//! vanish, `M` is a permutation of `diag(M_rest, 0)`, so `M ⪰ 0 ⟺ M_rest ⪰ 0`.
//! The rewrite matters numerically: an LMI with a zero diagonal has no strictly
//! feasible point, which interior-point solvers handle badly.
//!
//! Iteration: an emitted equality with a single term and no constant (`c·xᵢ = 0`)
//! proves `xᵢ = 0`. Such variables count as zero in later passes, which may expose
//! further zero diagonals; the terms of known-zero variables are dropped from the
//! constraints this rewrite rebuilds (the equalities keep the variables pinned).
//! Passes repeat until nothing changes. Strict LMIs are never reduced: a strict LMI
//! with a zero diagonal entry cannot hold, which is reported as a note.

use std::borrow::Cow;

use lmi_ir::ir::{
    AffineMatrix, BlockLabel, BlockPartition, Constraint, LinExpr, LmiProblem, Relation,
};

/// How the entries of a rewritten constraint map to the original constraint's entries.
#[derive(Clone, Debug, PartialEq)]
pub enum EntryMap {
    /// Unchanged: entry `(i, j)` is original entry `(i, j)`.
    Identity,
    /// A principal submatrix: entry `(i, j)` is original `(kept[i], kept[j])`.
    Principal(Vec<usize>),
    /// A `1 x k` equality: entry `(0, t)` is original entry `entries[t]`.
    List(Vec<(usize, usize)>),
}

impl EntryMap {
    /// The original entry of entry `(i, j)` of the rewritten constraint.
    pub fn original_entry(&self, i: usize, j: usize) -> (usize, usize) {
        match self {
            EntryMap::Identity => (i, j),
            EntryMap::Principal(kept) => (kept[i], kept[j]),
            EntryMap::List(entries) => entries[j],
        }
    }
}

/// Where one constraint of the rewritten problem came from.
#[derive(Clone, Debug, PartialEq)]
pub struct Derived {
    /// Index into the original problem's constraints.
    pub original: usize,
    pub entries: EntryMap,
}

impl Derived {
    /// True when the constraint is not the original one unchanged.
    pub fn is_rewritten(&self) -> bool {
        self.entries != EntryMap::Identity
    }
}

/// The result of [`reduce`]. Unchanged constraints are borrowed from the input: an
/// LMI's matrix holds every stored coefficient, and copying them all cost the compile
/// stage about a quarter of its time on the 50x50 Lyapunov spec.
#[derive(Clone, Debug, PartialEq)]
pub struct Reduction<'a> {
    pub constraints: Vec<Cow<'a, Constraint>>,
    /// One per entry of `constraints`.
    pub derived: Vec<Derived>,
    /// True when at least one LMI was reduced.
    pub applied: bool,
    /// Readable notes for the report (one per reduced or suspicious constraint).
    pub notes: Vec<String>,
}

impl Reduction<'_> {
    /// The rewritten problem as a whole (declarations and objective of `original`).
    pub fn to_problem(&self, original: &LmiProblem) -> LmiProblem {
        LmiProblem {
            constraints: self
                .constraints
                .iter()
                .map(|c| c.as_ref().clone())
                .collect(),
            ..original.clone()
        }
    }
}

/// An emitted equality: its name and its entries with their original positions.
type Equality = (String, Vec<(LinExpr, (usize, usize))>);

/// Per-original-constraint state while the passes run.
struct Work {
    /// Current matrix (rows/cols = `kept.len()`), known-zero terms dropped.
    matrix: AffineMatrix,
    kept: Vec<usize>,
    /// Equalities emitted so far: (name, entries with their original positions).
    equalities: Vec<Equality>,
}

/// Applies the reduction rewrite until nothing changes (see the module docs).
pub fn reduce(problem: &LmiProblem) -> Reduction<'_> {
    let mut known_zero = vec![false; problem.num_vars()];
    let mut work: Vec<Option<Work>> = problem.constraints.iter().map(|_| None).collect();
    let mut notes = Vec::new();

    for c in &problem.constraints {
        if c.is_lmi() && c.strict {
            let zeros: Vec<String> = (0..c.matrix.rows)
                .filter(|&k| c.matrix.get(k, k).is_zero())
                .map(|k| format!("({},{})", k + 1, k + 1))
                .collect();
            if !zeros.is_empty() {
                notes.push(format!(
                    "strict LMI `{}` has structurally zero diagonal entries {}: it cannot hold",
                    c.name,
                    zeros.join(", ")
                ));
            }
        }
    }

    loop {
        let mut changed = false;
        for (ci, c) in problem.constraints.iter().enumerate() {
            if !c.is_lmi() || c.strict {
                continue;
            }
            let (matrix, kept) = match &work[ci] {
                Some(w) => (&w.matrix, w.kept.clone()),
                None => (&c.matrix, (0..c.matrix.rows).collect::<Vec<_>>()),
            };
            let n = kept.len();
            let is_zero =
                |e: &LinExpr| e.constant == 0.0 && e.terms.iter().all(|&(id, _)| known_zero[id]);
            let in_z: Vec<bool> = (0..n).map(|p| is_zero(matrix.get(p, p))).collect();
            if !in_z.iter().any(|&z| z) {
                continue;
            }
            changed = true;

            // Group the removed positions for naming: a whole diagonal block of the
            // original partition, or a single index.
            let mut pos_of = vec![None; c.matrix.rows];
            for (p, &k) in kept.iter().enumerate() {
                pos_of[k] = Some(p);
            }
            let mut groups: Vec<(String, Vec<usize>)> = Vec::new();
            for p in (0..n).filter(|&p| in_z[p]) {
                let orig = kept[p];
                let name = match &c.partition {
                    Some(part) => {
                        let ((b, _), _) = part.locate(orig, orig);
                        let start: usize = part.row_sizes[..b].iter().sum();
                        let whole = (start..start + part.row_sizes[b])
                            .all(|o| pos_of[o].is_some_and(|q: usize| in_z[q]));
                        if whole {
                            format!("{}.zero_block[{}]", c.name, b + 1)
                        } else {
                            format!("{}.zero_diag[{}]", c.name, orig + 1)
                        }
                    }
                    None => format!("{}.zero_diag[{}]", c.name, orig + 1),
                };
                match groups.last_mut() {
                    Some((g, members)) if *g == name => members.push(p),
                    _ => groups.push((name, vec![p])),
                }
            }

            let mut new_eqs = Vec::new();
            for (name, members) in groups {
                let mut entries = Vec::new();
                for &p in &members {
                    for q in 0..n {
                        // Each unordered pair once: pairs inside Z only from the smaller index.
                        if q == p || (in_z[q] && q < p) {
                            continue;
                        }
                        let e = matrix.get(p.min(q), p.max(q));
                        if is_zero(e) {
                            continue;
                        }
                        let (oi, oj) = (kept[p.min(q)], kept[p.max(q)]);
                        entries.push((drop_known(e, &known_zero), (oi, oj)));
                    }
                }
                // Keep a deterministic entry order: by original position.
                entries.sort_by_key(|&(_, pos)| pos);
                if !entries.is_empty() {
                    new_eqs.push((name, entries));
                }
            }
            for (_, entries) in &new_eqs {
                for (e, _) in entries {
                    if e.constant == 0.0 && e.terms.len() == 1 {
                        known_zero[e.terms[0].0] = true;
                    }
                }
            }

            let rest: Vec<usize> = (0..n).filter(|&p| !in_z[p]).collect();
            let m = rest.len();
            let mut entries = Vec::with_capacity(m * m);
            for &p in &rest {
                for &q in &rest {
                    entries.push(drop_known(matrix.get(p, q), &known_zero));
                }
            }
            let new_kept: Vec<usize> = rest.iter().map(|&p| kept[p]).collect();
            let removed: Vec<String> = (0..n)
                .filter(|&p| in_z[p])
                .map(|p| (kept[p] + 1).to_string())
                .collect();
            let forced: usize = new_eqs.iter().map(|(_, e)| e.len()).sum();
            notes.push(format!(
                "reduction applied to `{}`: zero diagonal at {} {}, {n}x{n} -> {m}x{m}, {forced} entr{} forced to zero",
                c.name,
                if removed.len() == 1 { "index" } else { "indices" },
                removed.join(", "),
                if forced == 1 { "y" } else { "ies" },
            ));
            let w = work[ci].get_or_insert_with(|| Work {
                matrix: c.matrix.clone(),
                kept: Vec::new(),
                equalities: Vec::new(),
            });
            w.matrix = AffineMatrix {
                rows: m,
                cols: m,
                entries,
            };
            w.kept = new_kept;
            w.equalities.extend(new_eqs);
        }
        if !changed {
            break;
        }
    }

    let applied = work.iter().any(Option::is_some);
    let mut out: Vec<Cow<'_, Constraint>> = Vec::with_capacity(problem.constraints.len());
    let mut derived = Vec::with_capacity(problem.constraints.len());
    for (ci, (c, w)) in problem.constraints.iter().zip(work).enumerate() {
        let Some(w) = w else {
            out.push(Cow::Borrowed(c));
            derived.push(Derived {
                original: ci,
                entries: EntryMap::Identity,
            });
            continue;
        };
        let (loc, origin) = (c.loc, c.origin.clone());
        if !w.kept.is_empty() {
            let partition = c.partition.as_ref().map(|p| reduce_partition(p, &w.kept));
            out.push(Cow::Owned(Constraint {
                name: c.name.clone(),
                loc: c.loc,
                relation: c.relation,
                strict: c.strict,
                margin: c.margin,
                matrix: w.matrix,
                partition,
                origin: c.origin.clone(),
            }));
            derived.push(Derived {
                original: ci,
                entries: EntryMap::Principal(w.kept),
            });
        } else {
            notes.push(format!(
                "`{}` reduced to an empty matrix and dropped",
                c.name
            ));
        }
        for (name, entries) in w.equalities {
            let (exprs, positions): (Vec<LinExpr>, Vec<(usize, usize)>) =
                entries.into_iter().unzip();
            out.push(Cow::Owned(Constraint {
                name,
                loc,
                relation: Relation::Eq,
                strict: false,
                margin: None,
                matrix: AffineMatrix {
                    rows: 1,
                    cols: exprs.len(),
                    entries: exprs,
                },
                partition: None,
                origin: origin.clone(),
            }));
            derived.push(Derived {
                original: ci,
                entries: EntryMap::List(positions),
            });
        }
    }
    Reduction {
        constraints: out,
        derived,
        applied,
        notes,
    }
}

/// `e` without the terms of variables known to be zero.
fn drop_known(e: &LinExpr, known_zero: &[bool]) -> LinExpr {
    LinExpr {
        constant: e.constant,
        terms: e
            .terms
            .iter()
            .copied()
            .filter(|&(id, _)| !known_zero[id])
            .collect(),
    }
}

/// The partition of the principal submatrix on `kept` (sorted original indices):
/// block sizes shrink, empty blocks disappear and labels are renumbered.
fn reduce_partition(p: &BlockPartition, kept: &[usize]) -> BlockPartition {
    let count = |sizes: &[usize]| -> Vec<usize> {
        let mut out = vec![0; sizes.len()];
        let mut start = 0;
        for (b, &s) in sizes.iter().enumerate() {
            out[b] = kept
                .iter()
                .filter(|&&k| k >= start && k < start + s)
                .count();
            start += s;
        }
        out
    };
    let rows = count(&p.row_sizes);
    let cols = count(&p.col_sizes);
    let renumber = |sizes: &[usize]| -> Vec<Option<usize>> {
        let mut next = 0;
        sizes
            .iter()
            .map(|&s| {
                (s > 0).then(|| {
                    next += 1;
                    next - 1
                })
            })
            .collect()
    };
    let new_bi = renumber(&rows);
    let new_bj = renumber(&cols);
    BlockPartition {
        row_sizes: rows.iter().copied().filter(|&s| s > 0).collect(),
        col_sizes: cols.iter().copied().filter(|&s| s > 0).collect(),
        labels: p
            .labels
            .iter()
            .filter_map(|l| {
                Some(BlockLabel {
                    bi: new_bi.get(l.bi).copied().flatten()?,
                    bj: new_bj.get(l.bj).copied().flatten()?,
                    ..l.clone()
                })
            })
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use lmi_ir::builder::{Builder, k, scale, v};
    use lmi_ir::text::problem_to_text;

    /// Three LMIs that the rewrite must reduce, written so that the expected result
    /// can be derived by hand (variables a, b, P = [[p11, p12], [p12, p22]], c = (c1, c2)):
    /// - `chain`: [[a, b, 0], [b, 0, 0], [0, 0, b]] ⪰ 0. Pass 1 removes index 2 and
    ///   emits b = 0 (`chain.zero_diag[2]`), so b is known to be zero; pass 2 finds
    ///   entry (3,3) = b zero, removes it with nothing left to emit, and a ⪰ 0 remains.
    /// - `spr`: [[−a, b], [b, 0]] ⪯ 0. Entry (2,2) is zero; the forced entry b is
    ///   already known to be zero, so nothing is emitted and −a ⪯ 0 remains.
    /// - `blk`: [[−P, c], [cᵀ, 0]] ⪯ 0 with a zero 1x1 diagonal block 2: c1 = c2 = 0
    ///   (one constraint `blk.zero_block[2]`), and −P ⪯ 0 remains with its partition
    ///   reduced to one block.
    fn sample() -> LmiProblem {
        let mut bld = Builder::new("reduce.lmi");
        let a = bld.scalar("a", 1);
        let b = bld.scalar("b", 1);
        let p = bld.sym("P", 2, 2);
        let c = bld.full("c", 2, 1, 2);
        bld.psd(
            "chain",
            3,
            vec![
                vec![v(a, 1.0), v(b, 1.0), k(0.0)],
                vec![v(b, 1.0), k(0.0), k(0.0)],
                vec![k(0.0), k(0.0), v(b, 1.0)],
            ],
        );
        bld.nsd(
            "spr",
            4,
            vec![vec![v(a, -1.0), v(b, 1.0)], vec![v(b, 1.0), k(0.0)]],
        );
        let pm = bld.var_matrix(p);
        let (c1, c2) = (bld.id(c, 0, 0), bld.id(c, 1, 0));
        let blk = bld.nsd(
            "blk",
            5,
            vec![
                vec![scale(&pm[0][0], -1.0), scale(&pm[0][1], -1.0), v(c1, 1.0)],
                vec![scale(&pm[1][0], -1.0), scale(&pm[1][1], -1.0), v(c2, 1.0)],
                vec![v(c1, 1.0), v(c2, 1.0), k(0.0)],
            ],
        );
        bld.partition(blk, &[2, 1], &["-P", "c", "*", "0"]);
        bld.minimize(v(a, 1.0), 6);
        bld.build()
    }

    #[test]
    fn text_in_text_out() {
        let input = sample();
        let r = reduce(&input);
        let rp = r.to_problem(&input);
        rp.validate().unwrap();
        assert!(r.applied);
        let mut text = String::from("== input\n");
        text.push_str(&problem_to_text(&input));
        text.push_str("== output\n");
        text.push_str(&problem_to_text(&rp));
        text.push_str("== derived\n");
        for (c, d) in rp.constraints.iter().zip(&r.derived) {
            text.push_str(&format!(
                "`{}` <- `{}` {:?}\n",
                c.name, input.constraints[d.original].name, d.entries
            ));
        }
        text.push_str("== notes\n");
        for n in &r.notes {
            text.push_str(n);
            text.push('\n');
        }
        insta::assert_snapshot!(text);
    }

    #[test]
    fn hand_derived_structure() {
        let input = sample();
        let r = reduce(&input);
        let names: Vec<&str> = r.constraints.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "chain",
                "chain.zero_diag[2]",
                "spr",
                "blk",
                "blk.zero_block[2]"
            ]
        );
        let cs = &r.constraints;
        // chain → [a] (original index 1); chain.zero_diag[2]: the entry b (id 1) at (1,2).
        assert_eq!(r.derived[0].entries, EntryMap::Principal(vec![0]));
        assert_eq!(cs[0].matrix.entries[0].terms, vec![(0, 1.0)]);
        assert_eq!(r.derived[1].entries, EntryMap::List(vec![(0, 1)]));
        assert_eq!(cs[1].matrix.entries[0].terms, vec![(1, 1.0)]);
        // spr → [−a], nothing emitted.
        assert_eq!(r.derived[2].entries, EntryMap::Principal(vec![0]));
        assert_eq!(cs[2].matrix.entries[0].terms, vec![(0, -1.0)]);
        // blk → −P (2x2) and c1 = c2 = 0 (ids 5, 6) at original (1,3), (2,3).
        assert_eq!(cs[3].matrix.rows, 2);
        assert_eq!(r.derived[3].entries, EntryMap::Principal(vec![0, 1]));
        assert_eq!(cs[3].partition.as_ref().unwrap().row_sizes, vec![2]);
        assert_eq!(r.derived[4].entries, EntryMap::List(vec![(0, 2), (1, 2)]));
        let ids: Vec<_> = cs[4]
            .matrix
            .entries
            .iter()
            .map(|e| e.terms.clone())
            .collect();
        assert_eq!(ids, vec![vec![(5, 1.0)], vec![(6, 1.0)]]);
        // Four reductions: chain, spr, blk in pass 1, chain again in pass 2.
        assert_eq!(r.notes.len(), 4);
        assert!(
            r.notes[3]
                .starts_with("reduction applied to `chain`: zero diagonal at index 3, 2x2 -> 1x1")
        );
    }

    #[test]
    fn strict_and_clean_lmis_are_left_alone() {
        let mut bld = Builder::default();
        let a = bld.scalar("a", 1);
        let b = bld.scalar("b", 1);
        bld.constraint(
            "strict",
            2,
            Relation::Psd,
            true,
            vec![vec![v(a, 1.0), v(b, 1.0)], vec![v(b, 1.0), k(0.0)]],
        );
        bld.psd(
            "clean",
            3,
            vec![vec![v(a, 1.0), k(1.0)], vec![k(1.0), v(b, 1.0)]],
        );
        let p = bld.build();
        let r = reduce(&p);
        assert!(!r.applied);
        assert_eq!(r.to_problem(&p), p);
        assert!(r.constraints.iter().all(|c| matches!(c, Cow::Borrowed(_))));
        assert_eq!(
            r.notes,
            vec![
                "strict LMI `strict` has structurally zero diagonal entries (2,2): it cannot hold"
                    .to_string()
            ]
        );
    }
}
