//! Fused elaboration of sums of products: `±C₁·X₁ ± X₂·C₂ ± … ± c·I` (constant `Cₖ`,
//! affine `Xₖ`) evaluated entry by entry through one sparse accumulator, instead of
//! materialising every product and merging the term lists pairwise.
//! Part of the `elaborate` stage. Invariant: the fused path is taken only when every
//! operand is valid and the shapes agree exactly, i.e. when the pairwise evaluation
//! would report nothing; otherwise the sum is replayed with `add`/`negate`/`mul` in the
//! tree's own order, so diagnostics are those of the plain evaluation.
//!
//! Why: `A'*P + P*A` in n² unknowns has 2n³ stored terms. Pairwise, each product is
//! built (n³ terms allocated and sorted each), then merged into a third list and
//! negated in place; fused, the final list is the only one allocated. On the 50x50
//! Lyapunov spec this is most of the front end's time (allocation and page faults).

use super::*;

/// An evaluated operand of a sum, before any product is formed.
enum Leaf {
    Val(Value),
    /// `c · x` (`left`) or `x · c`, with matching inner dimensions; the factors' spans
    /// for the replay.
    Prod {
        c: Mat,
        x: AffMat,
        left: bool,
        spans: (Span, Span),
    },
}

impl Leaf {
    fn shape(&self) -> Option<(usize, usize)> {
        match self {
            Leaf::Val(v) => v.shape(),
            Leaf::Prod {
                c, x, left: true, ..
            } => Some((c.rows, x.cols)),
            Leaf::Prod { c, x, .. } => Some((x.rows, c.cols)),
        }
    }
}

/// The sum's expression tree with its operands evaluated (spans kept for the replay).
enum Node {
    Leaf(Leaf),
    Neg(Box<Node>),
    Bin {
        s: f64,
        a: Box<Node>,
        b: Box<Node>,
        sa: Span,
        sb: Span,
        op: Span,
    },
}

impl<'a> Elab<'a> {
    /// Evaluate an `Add`/`Sub` expression (see the module comment).
    pub(super) fn eval_sum(&mut self, e: &Expr) -> Value {
        let tree = self.sum_tree(e);
        let mut flat = Vec::new();
        flatten(&tree, 1.0, &mut flat);
        if let Some(v) = self.fused(&flat) {
            return v;
        }
        drop(flat);
        self.replay(tree)
    }

    fn sum_tree(&mut self, e: &Expr) -> Node {
        match &e.kind {
            ExprKind::Binary(op @ (BinOp::Add | BinOp::Sub), a, b) => {
                let na = self.sum_tree(a);
                let nb = self.sum_tree(b);
                Node::Bin {
                    s: if *op == BinOp::Add { 1.0 } else { -1.0 },
                    a: Box::new(na),
                    b: Box::new(nb),
                    sa: a.span,
                    sb: b.span,
                    op: e.span,
                }
            }
            ExprKind::Neg(a) => Node::Neg(Box::new(self.sum_tree(a))),
            ExprKind::Binary(BinOp::Mul, a, b) => {
                let va = self.eval(a);
                let vb = self.eval(b);
                // Matrix products only: a scalar factor is a scaling, which `mul` handles.
                let matrices = |c: &Mat, x: &AffMat| !c.is_scalar() && (x.rows, x.cols) != (1, 1);
                let spans = (a.span, b.span);
                let leaf = match (va, vb) {
                    (Value::Const(c), Value::Aff(x)) if matrices(&c, &x) && c.cols == x.rows => {
                        self.product_leaf(c, x, true, spans)
                    }
                    (Value::Aff(x), Value::Const(c)) if matrices(&c, &x) && x.cols == c.rows => {
                        self.product_leaf(c, x, false, spans)
                    }
                    (va, vb) => Leaf::Val(self.mul(va, vb, a.span, b.span)),
                };
                Node::Leaf(leaf)
            }
            _ => Node::Leaf(Leaf::Val(self.eval(e))),
        }
    }

    /// A product operand, or an error value when it is over the `max_terms` limit.
    fn product_leaf(&mut self, c: Mat, x: AffMat, left: bool, spans: (Span, Span)) -> Leaf {
        if !self.product_within_limits(x.product_work(&c, left), spans.0.to(spans.1)) {
            return Leaf::Val(Value::Error);
        }
        Leaf::Prod { c, x, left, spans }
    }

    /// One pass per output entry, or `None` when the pairwise rules have to decide.
    fn fused(&mut self, flat: &[(f64, &Leaf)]) -> Option<Value> {
        if !flat.iter().any(|(_, l)| matches!(l, Leaf::Prod { .. })) {
            return None;
        }
        let mut shape = None;
        let mut has_eye = false;
        for (_, l) in flat {
            match l {
                Leaf::Val(Value::Error) => return None,
                Leaf::Val(Value::Eye(_)) => has_eye = true,
                l => {
                    let sh = l.shape()?;
                    if shape.is_some_and(|s| s != sh) {
                        return None;
                    }
                    shape = Some(sh);
                }
            }
        }
        let (rows, cols) = shape?;
        if has_eye && rows != cols {
            return None;
        }
        // Large sums are split by rows over the available cores (each thread with its
        // own accumulator); every entry is computed by the same sequence of operations
        // either way, so the result does not depend on the split.
        let work: usize = flat
            .iter()
            .map(|(_, l)| match l {
                Leaf::Prod { c, x, left, .. } => {
                    // The inner dimension times the terms per entry of the affine factor.
                    let inner = if *left { c.cols } else { c.rows };
                    inner * x.data.first().map_or(1, |e| e.terms.len().max(1))
                }
                _ => 1,
            })
            .sum::<usize>()
            * rows
            * cols;
        let threads = if work >= PARALLEL_WORK {
            std::thread::available_parallelism()
                .map_or(1, |n| n.get())
                .min(MAX_THREADS)
                .min(rows)
        } else {
            1
        };
        let data = if threads <= 1 {
            entries(flat, 0..rows, cols, &mut self.spa)
        } else {
            let num_vars = self.scalars.len();
            let chunk = rows.div_ceil(threads);
            let parts: Vec<Vec<LinExpr>> = std::thread::scope(|scope| {
                let handles: Vec<_> = (0..threads)
                    .map(|t| {
                        let range = (t * chunk).min(rows)..((t + 1) * chunk).min(rows);
                        scope.spawn(move || entries(flat, range, cols, &mut Spa::new(num_vars)))
                    })
                    .collect();
                handles
                    .into_iter()
                    .map(|h| h.join().expect("an elaboration thread panicked"))
                    .collect()
            });
            let mut data = Vec::with_capacity(rows * cols);
            for p in parts {
                data.extend(p);
            }
            data
        };
        Some(Value::Aff(AffMat { rows, cols, data }).norm())
    }

    /// The pairwise evaluation, in the tree's order.
    fn replay(&mut self, n: Node) -> Value {
        match n {
            Node::Leaf(Leaf::Val(v)) => v,
            Node::Leaf(Leaf::Prod {
                c,
                x,
                left,
                spans: (sa, sb),
            }) => {
                if left {
                    self.mul(Value::Const(c), Value::Aff(x), sa, sb)
                } else {
                    self.mul(Value::Aff(x), Value::Const(c), sa, sb)
                }
            }
            Node::Neg(a) => {
                let v = self.replay(*a);
                self.negate(v)
            }
            Node::Bin {
                s,
                a,
                b,
                sa,
                sb,
                op,
            } => {
                let va = self.replay(*a);
                let vb = self.replay(*b);
                self.add(va, vb, s, sa, sb, op, false)
            }
        }
    }
}

/// Fused sums with at least this many accumulator updates use several threads. Measured
/// (benches/front_end.rs, 2 cores): the 100x100 Lyapunov LMI (2·10⁶ updates) 52 → 41 ms,
/// the n = 80 bounded-real block (1.02·10⁶) ~60 → ~45 ms; at 2.5·10⁵ updates (lyap n = 50)
/// the threads' fresh allocator arenas cost what they save.
const PARALLEL_WORK: usize = 1 << 19;
const MAX_THREADS: usize = 4;

/// The entries of `rows` (all `cols` columns) of a fused sum, row-major.
fn entries(
    flat: &[(f64, &Leaf)],
    rows: std::ops::Range<usize>,
    cols: usize,
    spa: &mut Spa,
) -> Vec<LinExpr> {
    let mut data = Vec::with_capacity(rows.len() * cols);
    for i in rows {
        for j in 0..cols {
            for &(s, l) in flat {
                match l {
                    Leaf::Prod {
                        c, x, left: true, ..
                    } => x.accumulate_left(c, i, j, s, spa),
                    Leaf::Prod { c, x, .. } => x.accumulate_right(c, i, j, s, spa),
                    Leaf::Val(Value::Aff(x)) => spa.add(x.get(i, j), s),
                    Leaf::Val(Value::Const(m)) => spa.add_constant(s * m.get(i, j)),
                    Leaf::Val(Value::Eye(e)) if i == j => spa.add(e, s),
                    Leaf::Val(_) => {}
                }
            }
            data.push(spa.take());
        }
    }
    data
}

/// The signed operands of a sum tree, left to right.
fn flatten<'n>(n: &'n Node, s: f64, out: &mut Vec<(f64, &'n Leaf)>) {
    match n {
        Node::Leaf(l) => out.push((s, l)),
        Node::Neg(a) => flatten(a, -s, out),
        Node::Bin { s: t, a, b, .. } => {
            flatten(a, s, out);
            flatten(b, s * t, out);
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::{ParamSource, compile};

    fn lmi_matrix(body: &str) -> crate::ir::AffineMatrix {
        let text = format!(
            "param A = [1, 2, 0; -3, 0.1, 4; 0.7, -5, 0.3];\nvar P: sym(3);\n{body}\nminimize tr(P);\n"
        );
        let c = compile("t.lmi", &text, &[] as &[ParamSource]);
        let p = c.problem.unwrap_or_else(|| panic!("{:?}", c.diagnostics));
        p.constraints[0].matrix.clone()
    }

    #[test]
    fn fused_lyapunov_form_is_exactly_symmetric_and_matches_pairwise() {
        // Fused: one accumulator per entry. `He(P*A)` = P*A + (P*A)' goes through the
        // pairwise path (a call, not a product inside a sum): an independent evaluation.
        let fused = lmi_matrix("lmi l: -(A'*P + P*A) - I >= 0;");
        let pairwise = lmi_matrix("lmi l: -He(P*A) - I >= 0;");
        for i in 0..3 {
            for j in 0..3 {
                // Exactly symmetric: each coefficient is the same two products added
                // in the same order (argument in the module comment).
                assert_eq!(fused.get(i, j), fused.get(j, i), "({i},{j})");
                let (a, b) = (fused.get(i, j), pairwise.get(i, j));
                assert_eq!(a.constant, b.constant);
                assert_eq!(a.terms.len(), b.terms.len(), "({i},{j})");
                for (x, y) in a.terms.iter().zip(&b.terms) {
                    assert_eq!(x.0, y.0);
                    assert!((x.1 - y.1).abs() <= 1e-15 * x.1.abs().max(1.0));
                }
            }
        }
        // Hand value: entry (1,1) of -(A'P + PA) - I is -2·(A11·P11 + A21·P12 + A31·P13) - 1.
        let e = fused.get(0, 0);
        assert_eq!(e.constant, -1.0);
        let coefs: Vec<f64> = e.terms.iter().map(|t| t.1).collect();
        assert_eq!(coefs, [-2.0, 6.0, -1.4]);
    }

    #[test]
    fn a_shape_error_in_a_sum_is_reported_as_before() {
        let text = "param A = [1, 2; 3, 4];\nparam B = [1, 2, 3];\nvar P: sym(2);\nlmi l: A'*P + P*A + B >= 0;\n";
        let c = compile("t.lmi", text, &[] as &[ParamSource]);
        assert!(c.problem.is_none());
        let codes: Vec<&str> = c.diagnostics.iter().map(|d| d.code).collect();
        assert_eq!(codes, ["E0300"], "{:?}", c.diagnostics);
    }
}
