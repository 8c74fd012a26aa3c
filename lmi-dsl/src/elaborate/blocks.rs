//! Elaboration of block matrices `[A, *; 0, I]`: the sizes of `0`, `I` and `*` blocks
//! inferred from their block rows and columns, inconsistencies reported by block, the
//! partition recorded for provenance. Part of the `elaborate` stage.

use super::*;

impl<'a> Elab<'a> {
    // ---- block matrices -----------------------------------------------------------------

    // Block grids are indexed by (block row, block column) throughout: index loops read best.
    #[allow(clippy::needless_range_loop)]
    pub(super) fn block(&mut self, rows: &[Vec<BlockElem>], span: Span) -> Value {
        let nb = rows.len();
        let mb = rows.first().map_or(0, Vec::len);
        for (i, row) in rows.iter().enumerate() {
            if row.len() != mb {
                self.push(
                    Diagnostic::error(
                        codes::RAGGED_BLOCKS,
                        format!(
                            "block row {} has {} block{}, but block row 1 has {mb}",
                            i + 1,
                            row.len(),
                            if row.len() == 1 { "" } else { "s" }
                        ),
                    )
                    .at(
                        row.first()
                            .map(|e| e.span())
                            .unwrap_or(span)
                            .to(row.last().map(|e| e.span()).unwrap_or(span)),
                        "",
                    )
                    .with_label(
                        rows[0][0].span().to(rows[0][mb - 1].span()),
                        format!("{mb} blocks"),
                    ),
                );
                return Value::Error;
            }
        }
        // Evaluate the written blocks.
        let mut vals: Vec<Vec<Option<Value>>> = Vec::with_capacity(nb);
        let mut any_error = false;
        for row in rows {
            let mut vr = Vec::with_capacity(mb);
            for el in row {
                match el {
                    BlockElem::Star(_) => vr.push(None),
                    BlockElem::Expr(e) => {
                        let v = self.eval(e);
                        any_error |= matches!(v, Value::Error);
                        vr.push(Some(v));
                    }
                }
            }
            vals.push(vr);
        }
        let has_star = vals.iter().flatten().any(Option::is_none);
        // Stars need a written mirror.
        for (i, row) in rows.iter().enumerate() {
            for (j, el) in row.iter().enumerate() {
                if let BlockElem::Star(s) = el {
                    let mirror = vals.get(j).and_then(|r| r.get(i));
                    match mirror {
                        None => {
                            self.push(
                                Diagnostic::error(
                                    codes::BAD_STAR,
                                    format!(
                                        "`*` at block ({}, {}) has no mirror block ({}, {})",
                                        i + 1,
                                        j + 1,
                                        j + 1,
                                        i + 1
                                    ),
                                )
                                .at(*s, "nothing to mirror")
                                .with_note(format!(
                                    "`*` stands for the transpose of the mirrored block; this block matrix has {nb} block rows and {mb} block columns"
                                )),
                            );
                            return Value::Error;
                        }
                        Some(None) => {
                            let ms = rows[j][i].span();
                            let msg = if i == j {
                                format!(
                                    "`*` on the diagonal at block ({}, {}) mirrors itself",
                                    i + 1,
                                    j + 1
                                )
                            } else {
                                format!("`*` at block ({}, {}) mirrors another `*`", i + 1, j + 1)
                            };
                            let mut d = Diagnostic::error(codes::BAD_STAR, msg).at(*s, "this `*`");
                            if i != j {
                                d = d.with_label(ms, "mirrors this `*`");
                            }
                            self.push(
                                d.with_note("write one of the two mirrored blocks explicitly"),
                            );
                            return Value::Error;
                        }
                        Some(Some(_)) => {}
                    }
                }
            }
        }
        if any_error {
            return Value::Error;
        }
        // Infer block-row heights and block-column widths.
        let mut h: Vec<Option<(usize, (usize, usize))>> = vec![None; nb];
        let mut w: Vec<Option<(usize, (usize, usize))>> = vec![None; mb];
        let text = |this: &Self, i: usize, j: usize| -> String {
            let s = this.sources.slice(rows[i][j].span());
            let s: String = s.split_whitespace().collect::<Vec<_>>().join(" ");
            if s.chars().count() > 40 {
                format!("{}…", s.chars().take(39).collect::<String>())
            } else {
                s
            }
        };
        let fixed = |v: &Value| -> Option<(usize, usize)> {
            match v {
                Value::Const(m) if m.is_scalar() && m.data[0] == 0.0 => None,
                v => v.shape(),
            }
        };
        // Written blocks first, then the `*` blocks (so that a conflict is reported
        // between written blocks where there is one).
        let order: Vec<(usize, usize)> = (0..nb)
            .flat_map(|i| (0..mb).map(move |j| (i, j)))
            .filter(|&(i, j)| vals[i][j].is_some())
            .chain(
                (0..nb)
                    .flat_map(|i| (0..mb).map(move |j| (i, j)))
                    .filter(|&(i, j)| vals[i][j].is_none()),
            )
            .collect();
        for (i, j) in order {
            {
                let shape = match &vals[i][j] {
                    Some(v) => fixed(v),
                    None => vals[j][i].as_ref().and_then(fixed).map(|(r, c)| (c, r)),
                };
                let Some((r, c)) = shape else { continue };
                // A 1x1 scalar in a larger block is reported below; it sets nothing yet.
                if (r, c) == (1, 1)
                    && vals[i][j]
                        .as_ref()
                        .is_some_and(|v| v.scalar_lin().is_some())
                {
                    continue;
                }
                match h[i] {
                    None => h[i] = Some((r, (i, j))),
                    Some((hr, (bi, bj))) if hr != r => {
                        let (ta, tb) = (text(self, bi, bj), text(self, i, j));
                        self.push(
                            Diagnostic::error(
                                codes::BLOCK_ROW_HEIGHT,
                                format!(
                                    "block row {} has inconsistent heights: block ({}, {}) `{ta}` has {hr} row{}, block ({}, {}) `{tb}` has {r}",
                                    i + 1,
                                    bi + 1,
                                    bj + 1,
                                    if hr == 1 { "" } else { "s" },
                                    i + 1,
                                    j + 1
                                ),
                            )
                            .at(rows[i][j].span(), format!("{r} row{}", if r == 1 { "" } else { "s" }))
                            .with_label(rows[bi][bj].span(), format!("{hr} row{}", if hr == 1 { "" } else { "s" })),
                        );
                        return Value::Error;
                    }
                    _ => {}
                }
                match w[j] {
                    None => w[j] = Some((c, (i, j))),
                    Some((wc, (bi, bj))) if wc != c => {
                        let (ta, tb) = (text(self, bi, bj), text(self, i, j));
                        self.push(
                            Diagnostic::error(
                                codes::BLOCK_COL_WIDTH,
                                format!(
                                    "block column {} has inconsistent widths: block ({}, {}) `{ta}` has {wc} column{}, block ({}, {}) `{tb}` has {c}",
                                    j + 1,
                                    bi + 1,
                                    bj + 1,
                                    if wc == 1 { "" } else { "s" },
                                    i + 1,
                                    j + 1
                                ),
                            )
                            .at(rows[i][j].span(), format!("{c} column{}", if c == 1 { "" } else { "s" }))
                            .with_label(rows[bi][bj].span(), format!("{wc} column{}", if wc == 1 { "" } else { "s" })),
                        );
                        return Value::Error;
                    }
                    _ => {}
                }
            }
        }
        // Scalars (1x1 values) fill 1x1 blocks; sizes of rows/columns made only of
        // scalars are 1.
        for i in 0..nb {
            for j in 0..mb {
                if let Some(v) = &vals[i][j]
                    && !v.is_zero_scalar()
                    && v.scalar_lin().is_some()
                {
                    if h[i].is_none() {
                        h[i] = Some((1, (i, j)));
                    }
                    if w[j].is_none() {
                        w[j] = Some((1, (i, j)));
                    }
                }
            }
        }
        // Propagate: identities are square, and a block matrix with `*` is symmetric in
        // its layout (block row k is as high as block column k is wide).
        loop {
            let mut changed = false;
            for i in 0..nb {
                for j in 0..mb {
                    let square = matches!(vals[i][j], Some(Value::Eye(_)))
                        || (vals[i][j].is_none() && matches!(vals[j][i], Some(Value::Eye(_))))
                        || (has_star && i == j);
                    if square {
                        match (h[i], w[j]) {
                            (Some((r, o)), None) => {
                                w[j] = Some((r, o));
                                changed = true;
                            }
                            (None, Some((c, o))) => {
                                h[i] = Some((c, o));
                                changed = true;
                            }
                            _ => {}
                        }
                    }
                }
            }
            if has_star && nb == mb {
                for k in 0..nb {
                    match (h[k], w[k]) {
                        (Some(x), None) => {
                            w[k] = Some(x);
                            changed = true;
                        }
                        (None, Some(x)) => {
                            h[k] = Some(x);
                            changed = true;
                        }
                        _ => {}
                    }
                }
            }
            if !changed {
                // A block row (column) made only of constant scalars, as in a numeric
                // literal `[0, 1; 0, 0]`, is one row high (one column wide).
                let is_scalar =
                    |v: &Option<Value>| matches!(v, Some(Value::Const(m)) if m.is_scalar());
                for i in 0..nb {
                    if h[i].is_none() && (0..mb).all(|j| is_scalar(&vals[i][j])) {
                        h[i] = Some((1, (i, 0)));
                        changed = true;
                    }
                }
                for j in 0..mb {
                    if w[j].is_none() && (0..nb).all(|i| is_scalar(&vals[i][j])) {
                        w[j] = Some((1, (0, j)));
                        changed = true;
                    }
                }
                if !changed {
                    break;
                }
            }
        }
        for i in 0..nb {
            for j in 0..mb {
                if h[i].is_none() || w[j].is_none() {
                    let which = match (h[i].is_none(), w[j].is_none()) {
                        (true, true) => format!("block row {} and block column {}", i + 1, j + 1),
                        (true, false) => format!("block row {}", i + 1),
                        _ => format!("block column {}", j + 1),
                    };
                    self.push(
                        Diagnostic::error(
                            codes::BLOCK_UNINFERABLE,
                            format!(
                                "cannot infer the size of block ({}, {}) `{}`: {which} has no block of known size",
                                i + 1,
                                j + 1,
                                text(self, i, j)
                            ),
                        )
                        .at(rows[i][j].span(), "size unknown")
                        .with_help("write its size explicitly, e.g. `zeros(n, m)` or `eye(n)`"),
                    );
                    return Value::Error;
                }
            }
        }
        let hs: Vec<usize> = h.iter().map(|x| x.expect("inferred").0).collect();
        let ws: Vec<usize> = w.iter().map(|x| x.expect("inferred").0).collect();
        // Materialise each block.
        let mut mats: Vec<Vec<Option<AffMat>>> = vec![vec![None; mb]; nb];
        for i in 0..nb {
            for j in 0..mb {
                let Some(v) = &vals[i][j] else { continue };
                let (r, c) = (hs[i], ws[j]);
                let m = match v {
                    Value::Eye(e) => {
                        if r != c {
                            self.push(
                                Diagnostic::error(
                                    codes::BLOCK_UNINFERABLE,
                                    format!(
                                        "block ({}, {}) `{}` is a multiple of `I` but its place is {}, not square",
                                        i + 1,
                                        j + 1,
                                        text(self, i, j),
                                        shape_str(r, c)
                                    ),
                                )
                                .at(rows[i][j].span(), format!("must be {}", shape_str(r, c))),
                            );
                            return Value::Error;
                        }
                        AffMat {
                            rows: r,
                            cols: c,
                            data: vec![LinExpr::default(); r * c],
                        }
                        .add_eye(e)
                    }
                    v if v.is_zero_scalar() => AffMat {
                        rows: r,
                        cols: c,
                        data: vec![LinExpr::default(); r * c],
                    },
                    v => {
                        let (vr, vc) = v.shape().expect("sized");
                        if (vr, vc) != (r, c) {
                            self.push(
                                Diagnostic::error(
                                    codes::SCALAR_IN_BLOCK,
                                    format!(
                                        "a scalar in block ({}, {}), whose place is {}",
                                        i + 1,
                                        j + 1,
                                        shape_str(r, c)
                                    ),
                                )
                                .at(rows[i][j].span(), format!("must be {}", shape_str(r, c)))
                                .with_help(if r == c {
                                    format!(
                                        "for a multiple of the identity write `{}*I`",
                                        text(self, i, j)
                                    )
                                } else {
                                    format!(
                                        "write `{}*ones({r}, {c})` for a constant block",
                                        text(self, i, j)
                                    )
                                }),
                            );
                            return Value::Error;
                        }
                        v.to_aff().expect("sized")
                    }
                };
                mats[i][j] = Some(m);
            }
        }
        for i in 0..nb {
            for j in 0..mb {
                if mats[i][j].is_none() {
                    let Some(t) = mats[j][i].as_ref().map(AffMat::transpose) else {
                        return Value::Error;
                    };
                    // The mirror of block (j, i) is its transpose, which fits block
                    // (i, j)'s place only when the block sizes are symmetric.
                    if (t.rows, t.cols) != (hs[i], ws[j]) {
                        self.push(
                            Diagnostic::error(
                                codes::BAD_STAR,
                                format!(
                                    "block ({}, {}) `*` mirrors block ({}, {}), so it is {}, but its place is {}",
                                    i + 1,
                                    j + 1,
                                    j + 1,
                                    i + 1,
                                    shape_str(t.rows, t.cols),
                                    shape_str(hs[i], ws[j])
                                ),
                            )
                            .at(rows[i][j].span(), format!("must be {}", shape_str(hs[i], ws[j])))
                            .with_label(
                                rows[j][i].span(),
                                format!("this is {}", shape_str(t.cols, t.rows)),
                            )
                            .with_help(format!(
                                "a `*` block needs a symmetric block structure: block row {} is {} high, block column {} is {} wide",
                                i + 1,
                                hs[i],
                                i + 1,
                                ws[i]
                            )),
                        );
                        return Value::Error;
                    }
                    mats[i][j] = Some(t);
                }
            }
        }
        let total_r: usize = hs.iter().sum();
        let total_c: usize = ws.iter().sum();
        let mut data = vec![LinExpr::default(); total_r * total_c];
        let mut r0 = 0;
        for i in 0..nb {
            let mut c0 = 0;
            for j in 0..mb {
                let m = mats[i][j].as_ref().expect("materialised");
                for a in 0..m.rows {
                    for b in 0..m.cols {
                        data[(r0 + a) * total_c + c0 + b] = m.get(a, b).clone();
                    }
                }
                c0 += ws[j];
            }
            r0 += hs[i];
        }
        let mut labels = Vec::new();
        for i in 0..nb {
            for j in 0..mb {
                labels.push(ir::BlockLabel {
                    bi: i,
                    bj: j,
                    text: text(self, i, j),
                    loc: self.loc(rows[i][j].span()),
                });
            }
        }
        self.partitions.insert(
            span,
            ir::BlockPartition {
                row_sizes: hs,
                col_sizes: ws,
                labels,
            },
        );
        Value::Aff(AffMat {
            rows: total_r,
            cols: total_c,
            data,
        })
        .norm()
    }
}
