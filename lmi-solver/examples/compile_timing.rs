//! Measures compile time on a large LMI: one 100x100 symmetric LMI over 5 000 scalar
//! unknowns with 200 terms per upper-triangle entry (1.01e6 stored coefficients in
//! the upper triangle, 2e6 in the IR's full grid).
//!
//! Run: `cargo run --release -p lmi-solver --example compile_timing`.
//! Prints the median of several runs of `compile` and of building the CSC matrix.

use std::collections::BTreeMap;
use std::time::Instant;

use lmi_ir::ir::{
    AffineMatrix, Constraint, ConstraintOrigin, LinExpr, LmiProblem, Loc, Objective, Relation,
    ScalarVar, Sense, VarDecl, VarKind,
};
use lmi_solver::{SolverSettings, compile};

const N: usize = 100;
const VARS: usize = 5_000;
const TERMS: usize = 200;

fn problem() -> LmiProblem {
    let stride = VARS / TERMS;
    let mut entries = vec![LinExpr::default(); N * N];
    for i in 0..N {
        for j in i..N {
            // Distinct, sorted ids: base + stride·t with base < stride.
            let base = (i * 7 + j * 13) % stride;
            let terms = (0..TERMS)
                .map(|t| (base + stride * t, 1.0 + ((i + j + t) % 17) as f64 / 8.0))
                .collect();
            let e = LinExpr {
                constant: if i == j { 1.0 } else { 0.0 },
                terms,
            };
            entries[j * N + i] = e.clone();
            entries[i * N + j] = e;
        }
    }
    let scalars = (0..VARS)
        .map(|k| ScalarVar {
            decl: 0,
            row: k,
            col: 0,
        })
        .collect();
    LmiProblem {
        file: "timing".into(),
        decls: vec![VarDecl {
            name: "y".into(),
            kind: VarKind::Full,
            rows: VARS,
            cols: 1,
            loc: Loc::default(),
            first: 0,
            count: VARS,
        }],
        scalars,
        constraints: vec![Constraint {
            name: "big".into(),
            loc: Loc::default(),
            relation: Relation::Psd,
            strict: true,
            margin: None,
            matrix: AffineMatrix {
                rows: N,
                cols: N,
                entries,
            },
            partition: None,
            origin: ConstraintOrigin::User,
        }],
        objective: Some(Objective {
            sense: Sense::Minimize,
            expr: LinExpr {
                constant: 0.0,
                terms: vec![(0, 1.0)],
            },
            loc: Loc::default(),
        }),
        options: BTreeMap::new(),
        params: BTreeMap::new(),
        synths: Vec::new(),
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let p = problem();
    let settings = SolverSettings::default();
    let mut compile_s = Vec::new();
    let mut csc_s = Vec::new();
    let mut nnz = 0;
    for _ in 0..7 {
        let t = Instant::now();
        let c = compile(&p, &settings).expect("compiles");
        compile_s.push(t.elapsed().as_secs_f64());
        let t = Instant::now();
        let csc = c.conic.to_csc();
        csc_s.push(t.elapsed().as_secs_f64());
        nnz = csc.nzval.len();
    }
    println!(
        "{N}x{N} LMI, {VARS} unknowns, nnz(A) = {nnz}: compile {:.1} ms, to_csc {:.1} ms (median of 7)",
        median(compile_s) * 1e3,
        median(csc_s) * 1e3
    );
}
