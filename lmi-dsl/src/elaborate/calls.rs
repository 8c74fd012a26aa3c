//! Elaboration of calls: the built-in functions (`eye`, `tr`, `kron`, …) and the
//! expansion of templates (`def`). Part of the `elaborate` stage.

use super::*;

impl<'a> Elab<'a> {
    pub(super) fn call(&mut self, f: &Ident, args: &[Expr], span: Span) -> Value {
        if let Some(Binding::Def(idx)) = self.lookup(&f.name) {
            let idx = *idx;
            return self.expand(idx, f, args, span);
        }
        if self.lookup(&f.name).is_some() || builtins::function(&f.name).is_none() {
            return Value::Error; // reported by resolve
        }
        let b = builtins::function(&f.name).expect("builtin");
        if args.len() < b.min_args || args.len() > b.max_args {
            return Value::Error; // reported by resolve
        }
        let vals: Vec<Value> = args.iter().map(|a| self.eval(a)).collect();
        if vals.iter().any(|v| matches!(v, Value::Error)) {
            return Value::Error;
        }
        let name = f.name.as_str();
        match name {
            "eye" | "zeros" | "ones" => {
                let n = self.size(&args[0]);
                let m = match args.get(1) {
                    Some(a) => self.size(a),
                    None => n,
                };
                let (Some(n), Some(m)) = (n, m) else {
                    return Value::Error;
                };
                if !self.within_limits(n, m, 0, span) {
                    return Value::Error;
                }
                if name == "eye" {
                    Value::Const(Mat::eye(n))
                } else {
                    let fill = if name == "ones" { 1.0 } else { 0.0 };
                    Value::Const(Mat::from_fn(n, m, |_, _| fill))
                }
            }
            "sqrt" | "exp" | "log" | "abs" | "sin" | "cos" | "tan" | "asin" | "acos" | "atan" => {
                let Some(m) =
                    self.want_const(&vals[0], args[0].span, &format!("the argument of `{name}`"))
                else {
                    return Value::Error;
                };
                let g: fn(f64) -> f64 = match name {
                    "sqrt" => f64::sqrt,
                    "exp" => f64::exp,
                    "log" => f64::ln,
                    "abs" => f64::abs,
                    "sin" => f64::sin,
                    "cos" => f64::cos,
                    "asin" => f64::asin,
                    "acos" => f64::acos,
                    "atan" => f64::atan,
                    _ => f64::tan,
                };
                let r = m.map(g);
                if let Some(bad) = r.data.iter().position(|x| !x.is_finite()) {
                    self.push(
                        Diagnostic::error(
                            codes::NUMERIC,
                            format!(
                                "`{name}` of {} is not a finite number",
                                crate::numfmt::fmt_value(m.data[bad])
                            ),
                        )
                        .at(args[0].span, ""),
                    );
                    return Value::Error;
                }
                Value::Const(r)
            }
            "rows" | "cols" => match vals[0].shape() {
                Some((r, c)) => {
                    Value::Const(Mat::scalar(if name == "rows" { r } else { c } as f64))
                }
                None => {
                    self.push(
                        Diagnostic::error(
                            codes::BLOCK_UNINFERABLE,
                            format!("`{name}` of `I`: its size is unknown"),
                        )
                        .at(args[0].span, ""),
                    );
                    Value::Error
                }
            },
            "tr" | "He" => {
                let v = &vals[0];
                let Some((r, c)) = v.shape() else {
                    if let Value::Eye(e) = v
                        && name == "He"
                    {
                        return Value::Eye(lin_scale(e, 2.0));
                    }
                    self.push(
                        Diagnostic::error(
                            codes::BLOCK_UNINFERABLE,
                            format!("`{name}` of `I`: its size is unknown"),
                        )
                        .at(args[0].span, ""),
                    );
                    return Value::Error;
                };
                if r != c {
                    self.push(
                        Diagnostic::error(
                            codes::ARG_SHAPE,
                            format!("`{name}` needs a square matrix, found {}", shape_str(r, c)),
                        )
                        .at(args[0].span, format!("this is {}", shape_str(r, c))),
                    );
                    return Value::Error;
                }
                let a = v.to_aff().expect("sized");
                if name == "tr" {
                    let t = a.trace(&mut self.spa);
                    Value::Aff(AffMat {
                        rows: 1,
                        cols: 1,
                        data: vec![t],
                    })
                    .norm()
                } else {
                    Value::Aff(a.axpy(1.0, &a.transpose())).norm()
                }
            }
            "inv" => {
                let Some(m) = self.want_const(&vals[0], args[0].span, "the argument of `inv`")
                else {
                    return Value::Error;
                };
                if m.rows != m.cols {
                    self.push(
                        Diagnostic::error(
                            codes::ARG_SHAPE,
                            format!(
                                "`inv` needs a square matrix, found {}",
                                shape_str(m.rows, m.cols)
                            ),
                        )
                        .at(
                            args[0].span,
                            format!("this is {}", shape_str(m.rows, m.cols)),
                        ),
                    );
                    return Value::Error;
                }
                match m.inverse() {
                    Some(inv) => Value::Const(inv),
                    None => {
                        self.push(
                            Diagnostic::error(codes::NUMERIC, "`inv` of a singular matrix")
                                .at(args[0].span, "singular to working precision"),
                        );
                        Value::Error
                    }
                }
            }
            "diag" => match &vals[0] {
                Value::Eye(_) => {
                    self.push(
                        Diagnostic::error(
                            codes::BLOCK_UNINFERABLE,
                            "`diag` of `I`: its size is unknown",
                        )
                        .at(args[0].span, ""),
                    );
                    Value::Error
                }
                v => {
                    let (r, c) = v.shape().expect("sized");
                    let a = v.to_aff().expect("sized");
                    if r == 1 || c == 1 {
                        let n = r.max(c);
                        let mut data = vec![LinExpr::default(); n * n];
                        for k in 0..n {
                            data[k * n + k] = a.data[k].clone();
                        }
                        Value::Aff(AffMat {
                            rows: n,
                            cols: n,
                            data,
                        })
                        .norm()
                    } else if r == c {
                        let data = (0..r).map(|k| a.get(k, k).clone()).collect();
                        Value::Aff(AffMat {
                            rows: r,
                            cols: 1,
                            data,
                        })
                        .norm()
                    } else {
                        self.push(
                            Diagnostic::error(
                                codes::ARG_SHAPE,
                                format!(
                                    "`diag` needs a vector or a square matrix, found {}",
                                    shape_str(r, c)
                                ),
                            )
                            .at(args[0].span, format!("this is {}", shape_str(r, c))),
                        );
                        Value::Error
                    }
                }
            },
            "kron" => {
                let (a, b) = (&vals[0], &vals[1]);
                if matches!(a, Value::Eye(_)) || matches!(b, Value::Eye(_)) {
                    self.push(
                        Diagnostic::error(
                            codes::BLOCK_UNINFERABLE,
                            "`kron` of `I`: its size is unknown",
                        )
                        .at(span, "")
                        .with_help("write `eye(n)` instead of `I`"),
                    );
                    return Value::Error;
                }
                let (Some((ra, ca)), Some((rb, cb))) = (a.shape(), b.shape()) else {
                    return Value::Error;
                };
                if !self.within_limits(ra.saturating_mul(rb), ca.saturating_mul(cb), 0, span) {
                    return Value::Error;
                }
                match (a, b) {
                    (Value::Const(x), Value::Const(y)) => Value::Const(x.kron(y)),
                    (Value::Const(x), Value::Aff(y)) => Value::Aff(y.kron_const(x, true)).norm(),
                    (Value::Aff(x), Value::Const(y)) => Value::Aff(x.kron_const(y, false)).norm(),
                    (Value::Aff(x), Value::Aff(y)) => {
                        let (x, y) = (x.clone(), y.clone());
                        self.bilinear(&x, &y, args[0].span, args[1].span);
                        Value::Error
                    }
                    _ => Value::Error,
                }
            }
            "blkdiag" => {
                let mut parts = Vec::new();
                for (v, a) in vals.iter().zip(args) {
                    match v.to_aff() {
                        Some(m) => parts.push(m),
                        None => {
                            self.push(
                                Diagnostic::error(
                                    codes::BLOCK_UNINFERABLE,
                                    "`blkdiag` of `I`: its size is unknown",
                                )
                                .at(a.span, "")
                                .with_help("write `eye(n)` instead of `I`"),
                            );
                            return Value::Error;
                        }
                    }
                }
                let rows: usize = parts.iter().map(|p| p.rows).sum();
                let cols: usize = parts.iter().map(|p| p.cols).sum();
                let mut data = vec![LinExpr::default(); rows * cols];
                let (mut r0, mut c0) = (0, 0);
                for p in &parts {
                    for i in 0..p.rows {
                        for j in 0..p.cols {
                            data[(r0 + i) * cols + c0 + j] = p.get(i, j).clone();
                        }
                    }
                    r0 += p.rows;
                    c0 += p.cols;
                }
                Value::Aff(AffMat { rows, cols, data }).norm()
            }
            _ => {
                self.push(
                    Diagnostic::error(
                        codes::INTERNAL,
                        format!("internal error: builtin `{name}` is not implemented"),
                    )
                    .at(f.span, ""),
                );
                Value::Error
            }
        }
    }

    /// Expand a template: bind its parameters to the argument values and evaluate its body.
    pub(super) fn expand(&mut self, idx: usize, f: &Ident, args: &[Expr], span: Span) -> Value {
        let StmtKind::Def { params, body, .. } = &self.spec.stmts[idx].kind else {
            return Value::Error;
        };
        if params.len() != args.len() {
            return Value::Error; // reported by resolve
        }
        if self.expansion_stopped {
            return Value::Error;
        }
        self.expansions += 1;
        if self.expansions > self.limits.max_expansions {
            self.expansion_stopped = true;
            let limit = self.limits.max_expansions;
            self.push(
                Diagnostic::error(
                    codes::EXPANSION_LIMIT,
                    format!("template expansion exceeds {limit} calls"),
                )
                .at(span, "expanding this call went over the limit")
                .with_note("a template that calls another several times multiplies the expansions at every level")
                .with_help("compute the repeated value once with `let` and pass the name (or raise `option max_expansions`)"),
            );
            return Value::Error;
        }
        if self.calls.len() >= MAX_TEMPLATE_DEPTH {
            self.expansion_stopped = true;
            self.push(
                Diagnostic::error(
                    codes::TEMPLATE_RECURSION,
                    format!(
                        "template `{}` expands more than {MAX_TEMPLATE_DEPTH} levels deep",
                        f.name
                    ),
                )
                .at(span, "")
                .with_note("templates cannot be recursive"),
            );
            return Value::Error;
        }
        let mut frame = HashMap::new();
        for (p, a) in params.iter().zip(args) {
            let v = self.eval(a);
            frame.insert(p.name.clone(), v);
        }
        self.calls.push((f.name.clone(), span));
        self.frames.push(frame);
        let v = self.eval(body);
        self.frames.pop();
        self.calls.pop();
        // A template whose body is a block matrix gives its call that block structure.
        if let Some(p) = self.partitions.get(&body.span).cloned() {
            self.partitions.insert(span, p);
        }
        v
    }
}
