//! The readable, deterministic text of an IR problem (`lmi-ir/2`, `lmi compile --emit
//! ir`): declarations, the objective, and each constraint with its block partition
//! (sizes and where each block was written) and its entries. (`lmi-ir/1` had no block
//! labels.) The one
//! printer of the IR: the IR snapshots and the solver's text-in/text-out rewrite tests
//! both use it. Numbers follow [`crate::numfmt::fmt_value`].

use crate::ir::{self, LinExpr, LmiProblem, Relation, VarKind};
use crate::numfmt::fmt_value;

/// `2*P[1,2] - t + 1`: terms by variable id, then the constant.
pub fn lin_to_string(e: &LinExpr, p: &LmiProblem) -> String {
    let mut s = String::new();
    for (k, &(id, c)) in e.terms.iter().enumerate() {
        let name = p.scalar_name(id);
        let (sign, mag) = if c < 0.0 { ("-", -c) } else { ("+", c) };
        if k == 0 {
            if sign == "-" {
                s.push('-');
            }
        } else {
            s.push_str(&format!(" {sign} "));
        }
        if mag == 1.0 {
            s.push_str(&name);
        } else {
            s.push_str(&format!("{}*{name}", fmt_value(mag)));
        }
    }
    if e.constant != 0.0 || e.terms.is_empty() {
        if e.terms.is_empty() {
            s.push_str(&fmt_value(e.constant));
        } else if e.constant < 0.0 {
            s.push_str(&format!(" - {}", fmt_value(-e.constant)));
        } else {
            s.push_str(&format!(" + {}", fmt_value(e.constant)));
        }
    }
    s
}

fn kind_str(d: &ir::VarDecl) -> String {
    match d.kind {
        VarKind::Scalar => "scalar".into(),
        VarKind::Sym => format!("sym({})", d.rows),
        VarKind::Diag => format!("diag({})", d.rows),
        VarKind::Full => format!("full({}, {})", d.rows, d.cols),
    }
}

/// The IR as text: declarations, then each constraint's nonzero entries.
pub fn problem_to_text(p: &LmiProblem) -> String {
    let mut out = String::from("lmi-ir/2\n");
    out.push_str(&format!("file: {}\n", p.file));
    if !p.params.is_empty() {
        out.push_str("params:\n");
        for (n, m) in &p.params {
            let vals: Vec<String> = m.data.iter().map(|x| fmt_value(*x)).collect();
            if m.rows * m.cols == 1 {
                out.push_str(&format!("  {n} = {}\n", vals[0]));
            } else {
                let rows: Vec<String> = (0..m.rows)
                    .map(|i| vals[i * m.cols..(i + 1) * m.cols].join(", "))
                    .collect();
                out.push_str(&format!("  {n} = [{}]\n", rows.join("; ")));
            }
        }
    }
    out.push_str(&format!(
        "variables: {} scalars in {} declarations\n",
        p.scalars.len(),
        p.decls.len()
    ));
    for d in &p.decls {
        out.push_str(&format!(
            "  {}: {} at {}  (x{}..x{})\n",
            d.name,
            kind_str(d),
            d.loc,
            d.first,
            d.first + d.count.saturating_sub(1)
        ));
    }
    for c in &p.constraints {
        let rel = match c.relation {
            Relation::Psd if c.strict => ">",
            Relation::Psd => ">=",
            Relation::Nsd if c.strict => "<",
            Relation::Nsd => "<=",
            Relation::Eq => "==",
        };
        let kind = if c.relation == Relation::Eq {
            "equality"
        } else {
            "lmi"
        };
        let margin = match c.margin {
            Some(m) => format!(", margin {}", fmt_value(m)),
            None => String::new(),
        };
        let origin = match &c.origin {
            ir::ConstraintOrigin::User => String::new(),
            ir::ConstraintOrigin::Construct(c) => format!(", from `{}`", c.name()),
        };
        out.push_str(&format!(
            "{kind} {} at {}: {}x{} {rel} 0{margin}{origin}\n",
            c.name, c.loc, c.matrix.rows, c.matrix.cols
        ));
        if let Some(part) = &c.partition {
            let rs: Vec<String> = part.row_sizes.iter().map(|x| x.to_string()).collect();
            let cs: Vec<String> = part.col_sizes.iter().map(|x| x.to_string()).collect();
            out.push_str(&format!(
                "  blocks: rows [{}], cols [{}]\n",
                rs.join(", "),
                cs.join(", ")
            ));
            // Where each block was written (blocks of an elaborated `[A, B; *, C]`).
            for l in &part.labels {
                out.push_str(&format!(
                    "    [{},{}] `{}` at {}:{}\n",
                    l.bi + 1,
                    l.bj + 1,
                    l.text,
                    l.loc.line,
                    l.loc.col
                ));
            }
        }
        let sym = c.relation != Relation::Eq;
        let mut zero = true;
        for i in 0..c.matrix.rows {
            let j0 = if sym { i } else { 0 };
            for j in j0..c.matrix.cols {
                let e = c.matrix.get(i, j);
                if e.is_zero() {
                    continue;
                }
                zero = false;
                out.push_str(&format!(
                    "  ({},{}) {}\n",
                    i + 1,
                    j + 1,
                    lin_to_string(e, p)
                ));
            }
        }
        if zero {
            out.push_str("  (all entries zero)\n");
        }
    }
    match &p.objective {
        Some(o) => out.push_str(&format!(
            "objective: {} {}\n",
            match o.sense {
                ir::Sense::Minimize => "minimize",
                ir::Sense::Maximize => "maximize",
            },
            lin_to_string(&o.expr, p)
        )),
        None => out.push_str("objective: none (feasibility)\n"),
    }
    if !p.options.is_empty() {
        out.push_str("options:\n");
        for (k, v) in &p.options {
            let val = match &v.value {
                ir::OptionValue::Number(x) => fmt_value(*x),
                ir::OptionValue::Word(w) => w.clone(),
            };
            out.push_str(&format!("  {k} = {val}\n"));
        }
    }
    out
}
