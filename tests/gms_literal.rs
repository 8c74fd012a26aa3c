//! Literal against construct: `specs/gms_servo_literal.lmi` transcribes the printed LMIs
//! (39)-(46) of the paper with the corrections C1-C7 of its header;
//! `specs/gms_servo.lmi` derives the same design with the constructs (`synth outfb`,
//! `synth pgain`, `disk`, `halfplane`, `hinf`) from (23), (28)-(33). These tests compare
//! the elaborated IR of the two, constraint by constraint and entry by entry (affine forms
//! over the same variables, matched by name), and show for each correction what the
//! uncorrected printed form gives.
//!
//! Paper: K. Khayati, "On position control using GMS-model-based friction compensation
//! and velocity reduced-order observer for servo-systems - LMI approach".

mod common;
use common::*;

use std::collections::BTreeMap;

use lmi_dsl::ParamSource;
use lmi_dsl::ir::{Constraint, LmiProblem, Relation};

const LITERAL: &str = "specs/gms_servo_literal.lmi";
const CONSTRUCT: &str = "specs/gms_servo.lmi";

/// An affine form with its variables named `DECL[i,j]` (0-based; `i <= j` for `sym`),
/// so that forms of two problems with different declaration orders compare.
#[derive(Clone, Debug, Default, PartialEq)]
struct Form {
    constant: f64,
    terms: BTreeMap<String, f64>,
}

impl Form {
    fn sub(&self, o: &Form) -> Form {
        let mut terms = self.terms.clone();
        for (k, v) in &o.terms {
            *terms.entry(k.clone()).or_insert(0.0) -= v;
        }
        terms.retain(|_, v| *v != 0.0);
        Form {
            constant: self.constant - o.constant,
            terms,
        }
    }

    fn neg(&self) -> Form {
        Form {
            constant: -self.constant,
            terms: self.terms.iter().map(|(k, v)| (k.clone(), -v)).collect(),
        }
    }

    /// Equal up to round-off: |a - b| <= 1e-12 max(1, |a|, |b|) for every coefficient.
    fn approx_eq(&self, o: &Form) -> bool {
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * a.abs().max(b.abs()).max(1.0);
        if !close(self.constant, o.constant) {
            return false;
        }
        let keys: std::collections::BTreeSet<&String> =
            self.terms.keys().chain(o.terms.keys()).collect();
        keys.into_iter().all(|k| {
            close(
                self.terms.get(k).copied().unwrap_or(0.0),
                o.terms.get(k).copied().unwrap_or(0.0),
            )
        })
    }

    /// Up to round-off, this is `coef * var` alone.
    fn is_term(&self, var: &str, coef: f64) -> bool {
        let mut t = BTreeMap::new();
        t.insert(var.to_string(), coef);
        self.approx_eq(&Form {
            constant: 0.0,
            terms: t,
        })
    }

    fn is_zero(&self) -> bool {
        self.approx_eq(&Form::default())
    }
}

/// A constraint as a grid of named forms, in "≤ 0" form: a `Psd` constraint `M ⪰ 0` is
/// stored as `-M ⪯ 0`, so that `[r_o pi, *; .., r_o pi] > 0` (42) and
/// `disk(..) < 0` (29) compare directly. Equalities are kept as written.
#[derive(Debug)]
struct Grid {
    rows: usize,
    cols: usize,
    strict: bool,
    relation: Relation,
    entries: Vec<Form>,
}

impl Grid {
    fn get(&self, i: usize, j: usize) -> &Form {
        &self.entries[i * self.cols + j]
    }
}

fn var_key(p: &LmiProblem, id: usize) -> String {
    let s = &p.scalars[id];
    format!("{}[{},{}]", p.decls[s.decl].name, s.row, s.col)
}

fn grid(p: &LmiProblem, c: &Constraint) -> Grid {
    let flip = c.relation == Relation::Psd;
    let entries = c
        .matrix
        .entries
        .iter()
        .map(|e| {
            let f = Form {
                constant: e.constant,
                terms: e.terms.iter().map(|&(id, v)| (var_key(p, id), v)).collect(),
            };
            if flip { f.neg() } else { f }
        })
        .collect();
    Grid {
        rows: c.matrix.rows,
        cols: c.matrix.cols,
        strict: c.strict,
        relation: if flip { Relation::Nsd } else { c.relation },
        entries,
    }
}

fn compile_text(name: &str, text: &str, params: &[ParamSource]) -> LmiProblem {
    let c = lmi_dsl::compile(name, text, params);
    let errors: Vec<String> = c
        .diagnostics
        .iter()
        .filter(|d| d.is_error())
        .map(|d| d.message.clone())
        .collect();
    assert!(errors.is_empty(), "{name}: {errors:?}");
    c.problem.expect("a problem")
}

fn compile(rel: &str, params: &[ParamSource]) -> LmiProblem {
    compile_text(rel, &read(rel), params)
}

/// The error messages of a spec text that must not compile.
fn compile_errors(name: &str, text: &str, params: &[ParamSource]) -> Vec<String> {
    let c = lmi_dsl::compile(name, text, params);
    c.diagnostics
        .iter()
        .filter(|d| d.is_error())
        .map(|d| d.message.clone())
        .collect()
}

fn constraint<'a>(p: &'a LmiProblem, name: &str) -> &'a Constraint {
    p.constraints
        .iter()
        .find(|c| c.name == name)
        .unwrap_or_else(|| panic!("`{}` has no constraint `{name}`", p.file))
}

fn g(p: &LmiProblem, name: &str) -> Grid {
    grid(p, constraint(p, name))
}

/// Entry-by-entry comparison of two grids; `skip(i, j)` entries are left out.
fn assert_same(lit: &Grid, der: &Grid, what: &str, skip: &dyn Fn(usize, usize) -> bool) {
    assert_eq!((lit.rows, lit.cols), (der.rows, der.cols), "{what}: shape");
    for i in 0..lit.rows {
        for j in 0..lit.cols {
            if skip(i, j) {
                continue;
            }
            assert!(
                lit.get(i, j).approx_eq(der.get(i, j)),
                "{what} ({i},{j}): literal {:?} vs derived {:?}",
                lit.get(i, j),
                der.get(i, j)
            );
        }
    }
}

/// The literal constraint ↔ the construct-derived one(s), with the same relation.
const PAIRS: &[(&str, &str)] = &[
    ("lmi39", "lyap"),
    ("pi_pos", "pi_pos"),
    ("lmi41", "obs_rate"),
    ("lmi42", "obs_disk"),
    ("lmi43", "obs_hinf_z"),
    ("lmi44", "obs_hinf_d"),
    ("lmi45", "pos_disk"),
    ("lmi46", "pos_hinf"),
];

fn n_param(n: usize) -> Vec<ParamSource> {
    vec![set("N", &n.to_string())]
}

fn check_literal_equals_construct(n: usize) {
    let ps = n_param(n);
    let lit = compile(LITERAL, &ps);
    let der = compile(CONSTRUCT, &ps);

    // Variables: the same declarations by name and shape (order may differ).
    let shapes = |p: &LmiProblem| -> BTreeMap<String, (usize, usize)> {
        p.decls
            .iter()
            .map(|d| (d.name.clone(), (d.rows.max(1), d.cols.max(1))))
            .collect()
    };
    assert_eq!(shapes(&lit), shapes(&der), "N = {n}: variables");
    let keys = |p: &LmiProblem| -> Vec<String> {
        let mut k: Vec<String> = (0..p.num_vars()).map(|i| var_key(p, i)).collect();
        k.sort();
        k
    };
    assert_eq!(keys(&lit), keys(&der), "N = {n}: scalar unknowns");

    // Objective (38).
    let obj = |p: &LmiProblem| {
        let o = p.objective.as_ref().expect("objective");
        Form {
            constant: o.expr.constant,
            terms: o
                .expr
                .terms
                .iter()
                .map(|&(id, v)| (var_key(p, id), v))
                .collect(),
        }
    };
    assert!(obj(&lit).approx_eq(&obj(&der)), "N = {n}: objective");

    // Constraint by constraint.
    for (l, d) in PAIRS {
        let (gl, gd) = (g(&lit, l), g(&der, d));
        assert_eq!(gl.relation, gd.relation, "N = {n}: {l} vs {d}: relation");
        assert_eq!(gl.strict, gd.strict, "N = {n}: {l} vs {d}: strictness");
        assert_eq!(
            constraint(&lit, l).margin,
            constraint(&der, d).margin,
            "N = {n}: {l} vs {d}: margin"
        );
        assert_same(&gl, &gd, &format!("N = {n}: {l} vs {d}"), &|_, _| false);
    }

    // (40) against (23) = (25)-(27): the leading 5x5 block of lmi40 is spr25 (25),
    // its last N rows (first 5 columns) are spr2627 (26)-(27), and the trailing NxN block
    // is -eps*I_N where (23) has 0_N (correction C7, the only difference).
    let l40 = g(&lit, "lmi40");
    let s25 = g(&der, "spr25");
    let s27 = g(&der, "spr2627");
    assert_eq!((l40.rows, l40.cols), (5 + n, 5 + n));
    assert_eq!((s25.rows, s25.cols), (5, 5));
    assert_eq!((s27.rows, s27.cols), (n, 5));
    assert_eq!(s27.relation, Relation::Eq);
    assert!(l40.strict && s25.strict);
    for i in 0..5 {
        for j in 0..5 {
            assert!(
                l40.get(i, j).approx_eq(s25.get(i, j)),
                "N = {n}: lmi40 ({i},{j}) vs spr25"
            );
        }
    }
    for i in 0..n {
        for j in 0..5 {
            assert!(
                l40.get(5 + i, j).approx_eq(s27.get(i, j)),
                "N = {n}: lmi40 ({},{j}) vs spr2627 ({i},{j}): {:?} vs {:?}",
                5 + i,
                l40.get(5 + i, j),
                s27.get(i, j)
            );
        }
    }
    let eps = lit.params["eps"].data[0];
    assert_eq!(eps, 1e-11, "the paper's eps");
    for i in 0..n {
        for j in 0..n {
            let want = if i == j { -eps } else { 0.0 };
            let e = l40.get(5 + i, 5 + j);
            assert!(
                e.terms.is_empty() && e.constant == want,
                "N = {n}: lmi40 trailing block ({i},{j}) = {e:?}, expected {want}"
            );
        }
    }
    // Nothing else in either problem.
    let mut lit_names: Vec<&str> = PAIRS.iter().map(|p| p.0).collect();
    lit_names.push("lmi40");
    let mut der_names: Vec<&str> = PAIRS.iter().map(|p| p.1).collect();
    der_names.extend(["spr25", "spr2627"]);
    let mut have_l: Vec<&str> = lit.constraints.iter().map(|c| c.name.as_str()).collect();
    let mut have_d: Vec<&str> = der.constraints.iter().map(|c| c.name.as_str()).collect();
    for v in [&mut lit_names, &mut der_names, &mut have_l, &mut have_d] {
        v.sort();
    }
    assert_eq!(have_l, lit_names);
    assert_eq!(have_d, der_names);
}

#[test]
fn literal_equals_construct_for_one_element() {
    check_literal_equals_construct(1);
}

#[test]
fn literal_equals_construct_for_two_and_three_elements() {
    check_literal_equals_construct(2);
    check_literal_equals_construct(3);
}

/// The literal spec with `from` replaced by `to` (which must occur exactly once).
fn edit(from: &str, to: &str) -> String {
    let text = read(LITERAL);
    assert_eq!(text.matches(from).count(), 1, "`{from}` must occur once");
    text.replace(from, to)
}

/// C1: `B_omega = B_z + B_d` (printed under (46)). For N = 1 the sum conforms but has one
/// column, so (46) with its printed `-rho3 I_{N+1}` block no longer fits together; for
/// N = 2 the sum itself does not conform (2x2 + 2x1).
#[test]
fn c1_printed_b_omega_sum_does_not_fit() {
    let printed = edit("param Bw = [Bz, Bd];", "param Bw = Bz + Bd;");
    let e1 = compile_errors("printed_c1.lmi", &printed, &[]);
    assert!(
        e1.len() == 1 && e1[0].contains("inconsistent heights") && e1[0].contains("Bw'"),
        "N = 1: the printed (46) must not compile: {e1:?}"
    );
    let e2 = compile_errors("printed_c1.lmi", &printed, &n_param(2));
    assert!(
        e2.len() == 1 && e2[0].contains("shape mismatch in `+`"),
        "N = 2: `Bz + Bd` must not compile: {e2:?}"
    );
    // The adopted concatenation is the input matrix of omega_inf = ((-z~)', omega_d)':
    // N + 1 columns, the derivation's `K.B([Bz, Bd], ..)` (the literal-construct tests
    // compare the rest).
    let p = compile(LITERAL, &n_param(2));
    let bw = &p.params["Bw"];
    assert_eq!((bw.rows, bw.cols), (2, 3));
}

/// C2: (42) printed `(b/m) pi + (2/m) iota`; (29) with A_o = -(b + kappa)/m and
/// iota = pi kappa gives `(b/m) pi + (1/m) iota`. The printed form differs from the
/// derivation exactly by an extra `(1/m) iota` in the off-diagonal entries (checked with
/// m = 2 so that 1/m is not 1).
#[test]
fn c2_printed_observer_disk_has_an_extra_iota_over_m() {
    let printed = edit(
        "(b/m)*pi + (1/m)*iota, r_o*pi] > 0",
        "(b/m)*pi + (2/m)*iota, r_o*pi] > 0",
    );
    for m in [1.0, 2.0] {
        let ps = vec![set("m", &m.to_string())];
        let lit = compile_text("printed_c2.lmi", &printed, &ps);
        let der = compile(CONSTRUCT, &ps);
        let (gl, gd) = (g(&lit, "lmi42"), g(&der, "obs_disk"));
        // Diagonal entries agree; off-diagonal: printed - derived = -(1/m) iota in the
        // "<= 0" form, i.e. +(1/m) iota in the printed "> 0" form.
        assert_same(&gl, &gd, "C2 diagonal", &|i, j| i != j);
        for (i, j) in [(0, 1), (1, 0)] {
            let diff = gl.get(i, j).sub(gd.get(i, j));
            assert!(
                diff.is_term("iota[0,0]", -1.0 / m),
                "m = {m}: ({i},{j}) differs by {diff:?}"
            );
        }
        // The corrected literal has no difference at all.
        let fixed = compile(LITERAL, &ps);
        assert_same(&g(&fixed, "lmi42"), &gd, "C2 corrected", &|_, _| false);
    }
}

/// C3/C4: (43) and (44) printed `+rho1 I_N` / `+rho2` in their (2,2) blocks, where (30)
/// and (31) (bounded real lemma) have `-rho`. The printed matrices differ from the
/// derivation exactly there, by `2 rho I`; and with `+rho` in (2,2) and `-rho` in (3,3)
/// two diagonal entries sum to zero, so the matrix cannot be negative definite: a solve
/// of the printed LMI alone is certified infeasible.
#[test]
fn c3_c4_printed_plus_rho_blocks_are_infeasible() {
    let cases = [
        (
            "lmi43",
            "obs_hinf_z",
            "aN1, -rho1*eye(N), *;",
            "aN1, rho1*eye(N), *;",
            "rho1",
        ),
        (
            "lmi44",
            "obs_hinf_d",
            "-(1/m)*pi, -rho2, *;",
            "-(1/m)*pi, rho2, *;",
            "rho2",
        ),
    ];
    for n in [1usize, 2] {
        for (lname, dname, from, to, rho) in cases {
            let printed = edit(from, to);
            let ps = n_param(n);
            let lit = compile_text("printed_c34.lmi", &printed, &ps);
            let der = compile(CONSTRUCT, &ps);
            let (gl, gd) = (g(&lit, lname), g(&der, dname));
            let in_block = |i: usize| (1..1 + if rho == "rho1" { n } else { 1 }).contains(&i);
            assert_same(&gl, &gd, lname, &|i, j| in_block(i) && in_block(j));
            let key = format!("{rho}[0,0]");
            for i in 0..gl.rows {
                for j in 0..gl.cols {
                    if !(in_block(i) && in_block(j)) {
                        continue;
                    }
                    let diff = gl.get(i, j).sub(gd.get(i, j));
                    let ok = if i == j {
                        diff.is_term(&key, 2.0)
                    } else {
                        diff.is_zero()
                    };
                    assert!(ok, "N = {n}: {lname} ({i},{j}) differs by {diff:?}");
                }
            }
            // (2,2) + (last, last) = rho - rho = 0.
            let last = gl.rows - 1;
            let sum = gl.get(1, 1).sub(&gl.get(last, last).neg());
            assert!(sum.is_zero(), "{lname}: {sum:?}");
        }
    }
    // The printed (43) and (44), each alone with its variables: infeasible, certified.
    let head = "param N = 1; param m = 1; param b = 0.4; param gamma = 1e5; \
                param delta = sqrt(1e5);\n\
                var pi, iota, rho: scalar;\n\
                let aN1 = (gamma/m - (b/m^2)*delta)*pi - (1/m^2)*delta*iota;\n";
    let lmis = [
        (
            "printed43",
            "lmi printed43: [-2*(b/m)*pi - (2/m)*iota, *, *; aN1, rho*eye(N), *; \
             1, (1/m)*delta', -rho] < 0;\nminimize rho;\n",
        ),
        (
            "printed44",
            "lmi printed44: [-2*(b/m)*pi - (2/m)*iota, *, *; -(1/m)*pi, rho, *; \
             1, 0, -rho] < 0;\nminimize rho;\n",
        ),
    ];
    for (name, lmi) in lmis {
        let spec = format!("{head}{lmi}");
        let run = match lmi::pipeline::solve_text(name, &spec, &[], &[]) {
            Ok(r) => r,
            Err(_) => panic!("{name} does not compile"),
        };
        assert_eq!(
            run.outcome.status().class(),
            lmi_solver::solve::StatusClass::Infeasible,
            "the {name} alone must be infeasible"
        );
    }
}

/// C5: (40) printed `a_N1 - Lambda E D D_v` in the (4,3) block. The paper defines no `D`
/// (the plant (17)-(18) has none); (23) has `pi B~_oz' - Lambda C~_uv` with
/// C~_uv = E D_c D_v (Proposition 1) and D_c = D^ by (37). The printed symbol does not
/// compile, and the derived entry is exactly pi B~_oz' - Lambda E D^ D_v, coefficient by
/// coefficient from the Section 5 data.
#[test]
fn c5_printed_d_is_undefined_and_the_derived_entry_is_e_dh_dv() {
    let printed = edit("aN1 - Lam*E*Dh*Dv", "aN1 - Lam*E*D*Dv");
    let errs = compile_errors("printed_c5.lmi", &printed, &[]);
    assert!(
        errs.len() == 1 && errs[0].contains("unknown name `D`"),
        "the printed `D` must be an unknown name: {errs:?}"
    );
    for n in [1usize, 2] {
        let der = compile(CONSTRUCT, &n_param(n));
        let s27 = g(&der, "spr2627");
        let (m, b, lambda) = (1.0, 0.4, 1e10);
        let (gamma, delta) = (1e5, 1e5f64.sqrt());
        for i in 0..n {
            // Row i, column 5 (the v_bar column): pi (gamma/m - b delta/m^2)
            // - iota delta/m^2 - Lambda (E Dh Dv)_i, with (E Dh Dv)_i = Dh[i+1, 1]
            // (0-based: the u_z rows of Dh, the e_v column).
            let mut terms = BTreeMap::new();
            terms.insert("pi[0,0]".to_string(), gamma / m - b * delta / (m * m));
            terms.insert("iota[0,0]".to_string(), -delta / (m * m));
            terms.insert(format!("Dh[{},1]", i + 1), -lambda);
            let want = Form {
                constant: 0.0,
                terms,
            };
            assert!(
                s27.get(i, 4).approx_eq(&want),
                "N = {n}: spr2627 ({i},4) = {:?}",
                s27.get(i, 4)
            );
        }
    }
}

/// C6: (46) printed `0_2` in the (4,3) block, which maps omega_inf (N + 1 inputs) to
/// y (2 outputs). For N = 1, 0_2 = 0_{2,N+1} and the printed form is the corrected one;
/// for N >= 2 it does not fit the block structure.
#[test]
fn c6_printed_zero_block_only_fits_one_element() {
    let printed = edit(
        "C*Q, C, zeros(2, N + 1), -rho3*eye(2)",
        "C*Q, C, zeros(2), -rho3*eye(2)",
    );
    let lit = compile_text("printed_c6.lmi", &printed, &[]);
    let fixed = compile(LITERAL, &[]);
    assert_same(
        &g(&lit, "lmi46"),
        &g(&fixed, "lmi46"),
        "C6 at N = 1",
        &|_, _| false,
    );
    for n in [2usize, 3] {
        let errs = compile_errors("printed_c6.lmi", &printed, &n_param(n));
        assert!(
            errs.len() == 1
                && errs[0].contains("inconsistent widths")
                && errs[0].contains("zeros(2)"),
            "N = {n}: the printed 0_2 must not fit: {errs:?}"
        );
    }
}

/// C7: the printed (40) (strict, `-eps I_N`) against (23) (non-strict, `0_N`): the
/// literal-construct test shows `-eps I_N` is the only difference to (25)-(27). Here:
/// with `eps = 0` and `<= 0` the literal (40) is (23) as printed, which the solver's
/// exact reduction of a structurally zero diagonal block turns into (25)-(27). At the
/// paper's data both forms are infeasible (docs/gms/infeasibility.md): neither may be
/// reported verified. At the feasible variant r = 2000 the construct spec verifies;
/// when the literal (23) form verifies too, its optimum must agree.
#[test]
fn c7_non_strict_zero_block_form_matches_the_construct_spec() {
    let text = edit("-eps*eye(N)] < 0;", "-eps*eye(N)] <= 0;");
    let p = compile_text("literal_23.lmi", &text, &[set("eps", "0")]);
    let l40 = g(&p, "lmi40");
    assert!(!l40.strict);
    assert!(l40.get(5, 5).approx_eq(&Form::default()), "0_N block");
    let run = |params: &[lmi_dsl::ParamSource]| match lmi::pipeline::solve_text(
        "literal_23.lmi",
        &text,
        params,
        &[],
    ) {
        Ok(r) => r,
        Err(_) => panic!("literal_23 does not compile"),
    };
    let lit = run(&[set("eps", "0")]);
    let der = solve(CONSTRUCT, &[], &[]);
    assert!(
        !der.outcome.verified(),
        "construct spec verified at infeasible data"
    );
    assert!(
        !lit.outcome.verified(),
        "(23) form verified at infeasible data"
    );

    let lit = run(&[set("eps", "0"), set("r", "2000")]);
    let der = solve(CONSTRUCT, &[set("r", "2000")], &[]);
    assert!(
        der.outcome.verified(),
        "construct spec not verified at r = 2000"
    );
    if lit.outcome.verified() {
        let (a, b) = (objective(&lit), objective(&der));
        assert!(rel_err(a, b) < 1e-3, "optimum {a} vs construct {b}");
        eprintln!("C7 at r = 2000: (23) form optimum {a}, construct {b}");
    } else {
        eprintln!("C7 at r = 2000: the (23) form did not verify (reported, not asserted)");
    }
}
