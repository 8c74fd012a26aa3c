//! Elaboration of expressions: names, arithmetic with the shape rules (`I` and scalar
//! zeros are flexible), linearity checks (no product of two variables), indexing.
//! Part of the `elaborate` stage; see `elaborate.rs` for the stage's contract.

use super::*;

impl<'a> Elab<'a> {
    // ---- expressions -----------------------------------------------------------------

    pub(super) fn lookup(&self, name: &str) -> Option<&Binding> {
        self.env.get(name)
    }

    /// `v`, or an E0404 error at `span` when arithmetic on finite operands overflowed
    /// to ±inf or NaN (`2*1e308*x`): located here, where it happens, not later as an
    /// invalid problem. The value becomes `Error`, so the overflow is reported once.
    ///
    /// A coefficient of a variable that is subnormal (nonzero, below 2.2e-308 in
    /// magnitude) is an error too: it has lost precision already, and the solver's
    /// exact power-of-two scaling could not represent it.
    fn finite(&mut self, v: Value, span: Span) -> Value {
        let coef = |c: f64| c.is_finite() && (c == 0.0 || c.abs() >= f64::MIN_POSITIVE);
        let ok = |l: &LinExpr| l.constant.is_finite() && l.terms.iter().all(|t| coef(t.1));
        let bad = match &v {
            Value::Const(m) => m.data.iter().find(|x| !x.is_finite()).copied(),
            Value::Aff(m) => m.data.iter().find(|l| !ok(l)).map(|l| {
                if l.constant.is_finite() {
                    l.terms
                        .iter()
                        .map(|t| t.1)
                        .find(|&c| !coef(c))
                        .unwrap_or(f64::NAN)
                } else {
                    l.constant
                }
            }),
            Value::Eye(l) => (!ok(l)).then_some(f64::NAN),
            Value::Error => None,
        };
        let Some(bad) = bad else {
            return v;
        };
        let d = if bad.is_finite() {
            Diagnostic::error(
                codes::NUMERIC,
                format!("this expression underflows: a coefficient is subnormal ({bad:e})"),
            )
            .at(span, "has a coefficient below 2.2e-308 in magnitude")
            .with_note("f64 represents magnitudes from about 2.2e-308 to 1.8e308 at full precision")
        } else {
            Diagnostic::error(
                codes::NUMERIC,
                "this expression overflows: a value or coefficient is infinite or NaN",
            )
            .at(span, "evaluates to a non-finite number")
            .with_note("f64 holds magnitudes up to about 1.8e308")
        };
        self.push(d.with_help("rescale the data (e.g. change units) so that values stay in range"));
        Value::Error
    }

    pub(super) fn eval(&mut self, e: &Expr) -> Value {
        match &e.kind {
            ExprKind::Number(x) => Value::Const(Mat::scalar(*x)),
            ExprKind::Name(n) => {
                if let Some(frame) = self.frames.last()
                    && let Some(v) = frame.get(n)
                {
                    return v.clone();
                }
                match self.lookup(n) {
                    Some(Binding::Value(v)) => v.clone(),
                    Some(Binding::Def(_)) => Value::Error,
                    None => match n.as_str() {
                        "I" => Value::Eye(LinExpr::constant(1.0)),
                        "pi" => Value::Const(Mat::scalar(std::f64::consts::PI)),
                        _ => Value::Error,
                    },
                }
            }
            ExprKind::Neg(a) => {
                let v = self.eval(a);
                self.negate(v)
            }
            ExprKind::Transpose(a) => match self.eval(a) {
                Value::Const(m) => Value::Const(m.transpose()),
                Value::Aff(m) => Value::Aff(m.transpose()),
                v => v,
            },
            ExprKind::Binary(BinOp::Add | BinOp::Sub, _, _) => {
                let v = self.eval_sum(e);
                self.finite(v, e.span)
            }
            ExprKind::Binary(op, a, b) => {
                let va = self.eval(a);
                let vb = self.eval(b);
                let v = match op {
                    BinOp::Add | BinOp::Sub => unreachable!("sums are elaborated by eval_sum"),
                    BinOp::Mul => self.mul(va, vb, a.span, b.span),
                    BinOp::Div => self.div(va, vb, a.span, b.span),
                    BinOp::Pow => self.pow(va, vb, a.span, b.span),
                };
                self.finite(v, e.span)
            }
            ExprKind::Index(a, args) => {
                let v = self.eval(a);
                self.index(v, a.span, args, e.span)
            }
            ExprKind::Call(f, args) => {
                let v = self.call(f, args, e.span);
                self.finite(v, e.span)
            }
            ExprKind::Block(rows) => self.block(rows, e.span),
        }
    }

    pub(super) fn negate(&mut self, v: Value) -> Value {
        match v {
            Value::Const(m) => Value::Const(m.map(|x| -x)),
            Value::Aff(mut a) => {
                a.scale_in_place(-1.0);
                Value::Aff(a)
            }
            Value::Eye(c) => Value::Eye(lin_scale(&c, -1.0)),
            Value::Error => Value::Error,
        }
    }

    /// `a + s·b` (`s` = ±1). In a relation (`relation = true`) the message says so.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn add(
        &mut self,
        a: Value,
        b: Value,
        s: f64,
        sa: Span,
        sb: Span,
        op_span: Span,
        relation: bool,
    ) -> Value {
        match (a, b) {
            (Value::Error, _) | (_, Value::Error) => Value::Error,
            (Value::Eye(c), Value::Eye(d)) => Value::Eye(lin_axpy(&c, s, &d)),
            (Value::Eye(c), m) => {
                // c·I + s·m
                let (r, k) = m.shape().expect("sized");
                if r != k {
                    self.eye_mismatch(&m, sb, sa, op_span, relation);
                    return Value::Error;
                }
                let mut am = m.into_aff().expect("sized");
                am.scale_in_place(s);
                am.add_eye_in_place(&c);
                Value::Aff(am).norm()
            }
            (m, Value::Eye(c)) => {
                let (r, k) = m.shape().expect("sized");
                if r != k {
                    self.eye_mismatch(&m, sa, sb, op_span, relation);
                    return Value::Error;
                }
                let mut am = m.into_aff().expect("sized");
                am.add_eye_in_place(&lin_scale(&c, s));
                Value::Aff(am).norm()
            }
            (a, b) => {
                let (sa_shape, sb_shape) = (a.shape().expect("sized"), b.shape().expect("sized"));
                if sa_shape == sb_shape {
                    return match (a, b) {
                        (Value::Const(x), Value::Const(y)) => {
                            Value::Const(x.zip(&y, |p, q| p + s * q))
                        }
                        (Value::Aff(x), Value::Const(y)) => Value::Aff(x.add_const(s, &y)).norm(),
                        (Value::Const(x), Value::Aff(mut y)) => {
                            y.scale_in_place(s);
                            Value::Aff(y.add_const(1.0, &x)).norm()
                        }
                        (a, b) => {
                            let x = a.into_aff().expect("sized");
                            let y = b.into_aff().expect("sized");
                            Value::Aff(x.axpy(s, &y)).norm()
                        }
                    };
                }
                // A scalar zero is a zero of any shape.
                if b.is_zero_scalar() {
                    return a;
                }
                if a.is_zero_scalar() {
                    return if s == 1.0 { b } else { self.negate(b) };
                }
                let (code, what) = if relation {
                    (
                        codes::SHAPE_RELATION,
                        "the two sides of this constraint have different shapes".to_string(),
                    )
                } else {
                    (
                        codes::SHAPE_ADD,
                        format!("shape mismatch in `{}`", if s > 0.0 { "+" } else { "-" }),
                    )
                };
                let mut d = Diagnostic::error(
                    code,
                    format!(
                        "{what}: left is {}, right is {}",
                        shape_str(sa_shape.0, sa_shape.1),
                        shape_str(sb_shape.0, sb_shape.1)
                    ),
                )
                .at(sa, format!("this is {}", shape_str(sa_shape.0, sa_shape.1)))
                .with_label(sb, format!("this is {}", shape_str(sb_shape.0, sb_shape.1)));
                if sa_shape == (1, 1) || sb_shape == (1, 1) {
                    d = d.with_help("to add a multiple of the identity, write `c*I`");
                } else if sa_shape == (sb_shape.1, sb_shape.0) {
                    d = d.with_help(
                        "the shapes are transposes of each other: did you forget a `'`?",
                    );
                }
                self.push(d);
                Value::Error
            }
        }
    }

    pub(super) fn eye_mismatch(
        &mut self,
        m: &Value,
        sm: Span,
        seye: Span,
        _op: Span,
        relation: bool,
    ) {
        let (r, c) = m.shape().expect("sized");
        let code = if relation {
            codes::SHAPE_RELATION
        } else {
            codes::SHAPE_ADD
        };
        self.push(
            Diagnostic::error(
                code,
                format!(
                    "cannot add a multiple of `I` to a {} matrix",
                    shape_str(r, c)
                ),
            )
            .at(sm, format!("this is {}, not square", shape_str(r, c)))
            .with_label(seye, "a multiple of the identity"),
        );
    }

    pub(super) fn bilinear(&mut self, a: &AffMat, b: &AffMat, sa: Span, sb: Span) {
        let va = a.first_var().map(|i| self.var_name(i)).unwrap_or_default();
        let vb = b.first_var().map(|i| self.var_name(i)).unwrap_or_default();
        let msg = if va == vb {
            format!("quadratic in `{va}`: this is not an LMI")
        } else {
            format!("bilinear in `{va}` and `{vb}`: this is a BMI, not an LMI")
        };
        self.push(
            Diagnostic::error(codes::BILINEAR, msg)
                .at(sa, format!("depends on `{va}`"))
                .with_label(sb, format!("depends on `{vb}`"))
                .with_help(
                    "a product of two variables is not linear; a change of variables such as Eq. (37) \
                     (`synth K: outfb(A, B, C) vars (...)`) makes it linear",
                ),
        );
    }

    pub(super) fn mul(&mut self, a: Value, b: Value, sa: Span, sb: Span) -> Value {
        match (a, b) {
            (Value::Error, _) | (_, Value::Error) => Value::Error,
            (Value::Eye(c), Value::Eye(d)) => {
                if !c.terms.is_empty() && !d.terms.is_empty() {
                    let (x, y) = (
                        AffMat {
                            rows: 1,
                            cols: 1,
                            data: vec![c],
                        },
                        AffMat {
                            rows: 1,
                            cols: 1,
                            data: vec![d],
                        },
                    );
                    self.bilinear(&x, &y, sa, sb);
                    return Value::Error;
                }
                let (k, e) = if c.terms.is_empty() {
                    (c.constant, d)
                } else {
                    (d.constant, c)
                };
                Value::Eye(lin_scale(&e, k))
            }
            // A scalar times `I` is still a multiple of `I` of unknown size.
            (Value::Eye(c), m) | (m, Value::Eye(c)) if m.scalar_lin().is_some() => {
                let k = m.scalar_lin().expect("scalar");
                self.scale_by(k, Value::Eye(c), sa, sb)
            }
            (Value::Eye(c), m) => self.scale_by(c, m, sa, sb),
            (m, Value::Eye(c)) => self.scale_by(c, m, sb, sa),
            (a, b) => {
                let (ra, ca) = a.shape().expect("sized");
                let (rb, cb) = b.shape().expect("sized");
                if ca != rb {
                    if (ra, ca) == (1, 1) {
                        let c = a.scalar_lin().expect("scalar");
                        return self.scale_by(c, b, sa, sb);
                    }
                    if (rb, cb) == (1, 1) {
                        let c = b.scalar_lin().expect("scalar");
                        return self.scale_by(c, a, sb, sa);
                    }
                    let mut d = Diagnostic::error(
                        codes::SHAPE_MUL,
                        format!(
                            "shape mismatch in `*`: left is {}, right is {}",
                            shape_str(ra, ca),
                            shape_str(rb, cb)
                        ),
                    )
                    .at(sa, format!("this is {}", shape_str(ra, ca)))
                    .with_label(sb, format!("this is {}", shape_str(rb, cb)))
                    .with_note(format!(
                        "the left factor has {ca} column{}, the right factor {rb} row{}",
                        if ca == 1 { "" } else { "s" },
                        if rb == 1 { "" } else { "s" }
                    ));
                    if ca == cb && ra != rb {
                        d = d.with_help("did you mean to transpose the right factor (`'`)?");
                    } else if ra == rb && ca != cb {
                        d = d.with_help("did you mean to transpose the left factor (`'`)?");
                    }
                    self.push(d);
                    return Value::Error;
                }
                match (a, b) {
                    // The shapes were checked above: a mismatch cannot reach here.
                    (Value::Const(x), Value::Const(y)) => {
                        x.matmul(&y).map_or(Value::Error, Value::Const)
                    }
                    (Value::Const(x), Value::Aff(y)) => {
                        if !self.product_within_limits(y.product_work(&x, true), sa.to(sb)) {
                            return Value::Error;
                        }
                        Value::Aff(y.left_mul(&x, &mut self.spa)).norm()
                    }
                    (Value::Aff(x), Value::Const(y)) => {
                        if !self.product_within_limits(x.product_work(&y, false), sa.to(sb)) {
                            return Value::Error;
                        }
                        Value::Aff(x.right_mul(&y, &mut self.spa)).norm()
                    }
                    (Value::Aff(x), Value::Aff(y)) => {
                        self.bilinear(&x, &y, sa, sb);
                        Value::Error
                    }
                    _ => Value::Error,
                }
            }
        }
    }

    /// `c · m` for an affine scalar `c` (the span `sc`) and any value `m`.
    pub(super) fn scale_by(&mut self, c: LinExpr, m: Value, sc: Span, sm: Span) -> Value {
        if c.terms.is_empty() {
            let k = c.constant;
            return match m {
                Value::Const(x) => Value::Const(x.map(|v| v * k)),
                Value::Aff(x) => Value::Aff(x.scale(k)).norm(),
                Value::Eye(e) => Value::Eye(lin_scale(&e, k)),
                Value::Error => Value::Error,
            };
        }
        match m {
            Value::Const(x) => Value::Aff(AffMat::scalar_times_const(&c, &x)).norm(),
            Value::Eye(e) if e.terms.is_empty() => Value::Eye(lin_scale(&c, e.constant)),
            Value::Eye(e) => {
                let (x, y) = (
                    AffMat {
                        rows: 1,
                        cols: 1,
                        data: vec![c],
                    },
                    AffMat {
                        rows: 1,
                        cols: 1,
                        data: vec![e],
                    },
                );
                self.bilinear(&x, &y, sc, sm);
                Value::Error
            }
            Value::Aff(x) => {
                if !x.has_vars() {
                    let k = x.as_const().expect("constant");
                    return Value::Aff(AffMat::scalar_times_const(&c, &k)).norm();
                }
                let cm = AffMat {
                    rows: 1,
                    cols: 1,
                    data: vec![c],
                };
                self.bilinear(&cm, &x, sc, sm);
                Value::Error
            }
            Value::Error => Value::Error,
        }
    }

    pub(super) fn div(&mut self, a: Value, b: Value, sa: Span, sb: Span) -> Value {
        if matches!(a, Value::Error) || matches!(b, Value::Error) {
            return Value::Error;
        }
        let k = match &b {
            Value::Const(m) if m.is_scalar() => m.data[0],
            Value::Const(m) => {
                self.push(
                    Diagnostic::error(
                        codes::NONCONSTANT_OPERAND,
                        format!("division by a {} matrix", shape_str(m.rows, m.cols)),
                    )
                    .at(sb, "not a scalar")
                    .with_help("multiply by `inv(C)` instead"),
                );
                return Value::Error;
            }
            Value::Aff(x) => {
                let var = x.first_var().map(|i| self.var_name(i)).unwrap_or_default();
                self.push(
                    Diagnostic::error(
                        codes::NONCONSTANT_OPERAND,
                        format!("division by a non-constant: the divisor depends on the variable `{var}`"),
                    )
                    .at(sb, "not constant")
                    .with_label(sa, "dividend"),
                );
                return Value::Error;
            }
            _ => {
                self.push(
                    Diagnostic::error(
                        codes::NONCONSTANT_OPERAND,
                        "division by a matrix of unknown size",
                    )
                    .at(sb, ""),
                );
                return Value::Error;
            }
        };
        if k == 0.0 {
            self.push(Diagnostic::error(codes::NUMERIC, "division by zero").at(sb, "this is 0"));
            return Value::Error;
        }
        let c = LinExpr::constant(1.0 / k);
        self.scale_by(c, a, sb, sa)
    }

    pub(super) fn pow(&mut self, a: Value, b: Value, sa: Span, sb: Span) -> Value {
        if matches!(a, Value::Error) || matches!(b, Value::Error) {
            return Value::Error;
        }
        let k = match &b {
            Value::Const(m) if m.is_scalar() => m.data[0],
            _ => {
                self.push(
                    Diagnostic::error(
                        codes::NONCONSTANT_OPERAND,
                        "an exponent must be a constant scalar",
                    )
                    .at(sb, format!("this is {}", b.describe())),
                );
                return Value::Error;
            }
        };
        match a {
            Value::Const(m) if m.is_scalar() => {
                let r = m.data[0].powf(k);
                if !r.is_finite() {
                    self.push(
                        Diagnostic::error(
                            codes::NUMERIC,
                            format!("`^` gives a non-finite value ({r})"),
                        )
                        .at(sa.to(sb), ""),
                    );
                    return Value::Error;
                }
                Value::Const(Mat::scalar(r))
            }
            Value::Const(m)
                if m.rows == m.cols && k.fract() == 0.0 && (0.0..=64.0).contains(&k) =>
            {
                let mut acc = Mat::eye(m.rows);
                for _ in 0..(k as usize) {
                    acc = match acc.matmul(&m) {
                        Ok(p) => p,
                        // Square, checked by the guard.
                        Err(_) => return Value::Error,
                    };
                }
                Value::Const(acc)
            }
            Value::Const(m) => {
                self.push(
                    Diagnostic::error(
                        codes::ARG_SHAPE,
                        format!(
                            "`^` of a {} matrix needs a square matrix and a small non-negative integer exponent",
                            shape_str(m.rows, m.cols)
                        ),
                    )
                    .at(sa.to(sb), ""),
                );
                Value::Error
            }
            v if k == 1.0 => v,
            Value::Aff(x) => {
                let var = x.first_var().map(|i| self.var_name(i)).unwrap_or_default();
                self.push(
                    Diagnostic::error(
                        codes::NONCONSTANT_OPERAND,
                        format!(
                            "power of a non-constant: the base depends on the variable `{var}`"
                        ),
                    )
                    .at(sa, "not constant")
                    .with_note("only constants can be raised to a power in an LMI"),
                );
                Value::Error
            }
            _ => {
                self.push(
                    Diagnostic::error(codes::NONCONSTANT_OPERAND, "power of a multiple of `I`")
                        .at(sa, ""),
                );
                Value::Error
            }
        }
    }

    pub(super) fn index(&mut self, v: Value, sv: Span, args: &[IndexArg], span: Span) -> Value {
        let (rows, cols) = match &v {
            Value::Error => return Value::Error,
            Value::Eye(_) => {
                self.push(
                    Diagnostic::error(
                        codes::BLOCK_UNINFERABLE,
                        "cannot index `I`: its size is unknown",
                    )
                    .at(sv, "")
                    .with_help("write `eye(n)` instead of `I`"),
                );
                return Value::Error;
            }
            v => v.shape().expect("sized"),
        };
        let sel = |this: &mut Self, arg: &IndexArg, dim: usize, what: &str| -> Option<Vec<usize>> {
            match arg {
                IndexArg::At(e) => {
                    let x = this.eval(e);
                    let k = this.want_scalar(&x, e.span, "an index")?;
                    if k.fract() != 0.0 || k < 1.0 || k > dim as f64 {
                        this.push(
                            Diagnostic::error(
                                codes::INDEX_RANGE,
                                format!(
                                    "index {} is out of range: the matrix has {dim} {what}{}",
                                    crate::numfmt::fmt_value(k),
                                    if dim == 1 { "" } else { "s" }
                                ),
                            )
                            .at(e.span, format!("valid indices are 1 to {dim}"))
                            .with_label(sv, format!("this is {}", shape_str(rows, cols))),
                        );
                        return None;
                    }
                    Some(vec![k as usize - 1])
                }
                IndexArg::Range(lo, hi) => {
                    let mut ends = [1usize, dim];
                    for (slot, e) in [(0, lo), (1, hi)] {
                        if let Some(e) = e {
                            let x = this.eval(e);
                            let k = this.want_scalar(&x, e.span, "an index")?;
                            if k.fract() != 0.0 || k < 1.0 || k > dim as f64 {
                                this.push(
                                    Diagnostic::error(
                                        codes::INDEX_RANGE,
                                        format!(
                                            "index {} is out of range: the matrix has {dim} {what}{}",
                                            crate::numfmt::fmt_value(k),
                                            if dim == 1 { "" } else { "s" }
                                        ),
                                    )
                                    .at(e.span, format!("valid indices are 1 to {dim}"))
                                    .with_label(sv, format!("this is {}", shape_str(rows, cols))),
                                );
                                return None;
                            }
                            ends[slot] = k as usize;
                        }
                    }
                    if ends[0] > ends[1] {
                        this.push(
                            Diagnostic::error(
                                codes::INDEX_RANGE,
                                format!("empty range {}:{}", ends[0], ends[1]),
                            )
                            .at(span, "the range must not be empty"),
                        );
                        return None;
                    }
                    Some((ends[0] - 1..ends[1]).collect())
                }
            }
        };
        let (ri, ci) = match args.len() {
            1 => {
                if rows == 1 {
                    (Some(vec![0]), sel(self, &args[0], cols, "column"))
                } else if cols == 1 {
                    (sel(self, &args[0], rows, "row"), Some(vec![0]))
                } else {
                    self.push(
                        Diagnostic::error(
                            codes::INDEX_RANGE,
                            format!("a {} matrix needs two indices", shape_str(rows, cols)),
                        )
                        .at(span, "one index given")
                        .with_help("write `X[i, j]` (or `X[i, :]` for a row)"),
                    );
                    return Value::Error;
                }
            }
            2 => (
                sel(self, &args[0], rows, "row"),
                sel(self, &args[1], cols, "column"),
            ),
            n => {
                self.push(
                    Diagnostic::error(
                        codes::INDEX_RANGE,
                        format!("a matrix takes one or two indices, found {n}"),
                    )
                    .at(span, ""),
                );
                return Value::Error;
            }
        };
        let (Some(ri), Some(ci)) = (ri, ci) else {
            return Value::Error;
        };
        match v {
            Value::Const(m) => {
                Value::Const(Mat::from_fn(ri.len(), ci.len(), |i, j| m.get(ri[i], ci[j])))
            }
            Value::Aff(a) => {
                let mut data = Vec::with_capacity(ri.len() * ci.len());
                for &i in &ri {
                    for &j in &ci {
                        data.push(a.get(i, j).clone());
                    }
                }
                Value::Aff(AffMat {
                    rows: ri.len(),
                    cols: ci.len(),
                    data,
                })
                .norm()
            }
            _ => Value::Error,
        }
    }
}
