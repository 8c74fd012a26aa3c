//! The front end's resource limits (issue 15): every class of input that once crashed
//! or ran away is a located error, and the inputs just inside each limit still work.
//! Expected values are by hand (a sum of n copies of `x` has coefficient n exactly).
//! These run on the test harness's own threads (2 MiB stacks): the entry points find
//! their own stack room (lmi-dsl/src/stack.rs).

use lmi_dsl::diagnostics::Diagnostic;

fn errors(text: &str) -> Vec<Diagnostic> {
    let c = lmi_dsl::compile("t.lmi", text, &[]);
    c.diagnostics.into_iter().filter(|d| d.is_error()).collect()
}

fn one_error(text: &str, code: &str) -> Diagnostic {
    let e = errors(text);
    assert_eq!(e.len(), 1, "{e:#?}");
    assert_eq!(e[0].code, code, "{e:#?}");
    assert!(e[0].primary_span().is_some(), "not located: {e:#?}");
    e.into_iter().next().unwrap()
}

fn nested(open: &str, close: &str, n: usize) -> String {
    format!(
        "var x: scalar;\nlmi c: {}x{} > 0;\n",
        open.repeat(n),
        close.repeat(n)
    )
}

#[test]
fn nesting_is_bounded_with_a_located_error() {
    assert!(errors(&nested("(", ")", 256)).is_empty());
    let d = one_error(&nested("(", ")", 1000), "E0105");
    // The 257th `(` of line 2: `lmi c: ` is 7 characters, so it is at byte 7 + 256.
    let line2 = "var x: scalar;\n".len();
    assert_eq!(d.primary_span().unwrap().start as usize, line2 + 7 + 256);
    one_error(&nested("abs(", ")", 300), "E0105");
    one_error(&nested("-", "", 300), "E0105");
    one_error(&nested("", "'", 300), "E0105");
    one_error(&nested("", "[1]", 300), "E0105");
    let pow = format!(
        "var x: scalar;\nlmi c: x*{} > 0;\n",
        vec!["1"; 300].join("^")
    );
    one_error(&pow, "E0105");
}

#[test]
fn long_flat_sums_work_up_to_the_chain_limit() {
    let n = 100_000;
    let text = format!("var x: scalar;\nlmi c: {} > 0;\n", vec!["x"; n].join(" + "));
    let c = lmi_dsl::compile("t.lmi", &text, &[]);
    let p = c.problem.expect("compiles");
    // By hand: x added n times is n·x, exactly in f64 (integers below 2^53).
    let e = &p.constraints[0].matrix.entries[0];
    assert_eq!(e.terms, vec![(0, n as f64)]);
    let text = format!(
        "var x: scalar;\nlmi c: {} > 0;\n",
        vec!["x"; n + 1].join(" + ")
    );
    one_error(&text, "E0106");
    let text = format!(
        "var x: scalar;\nlmi c: {}*x > 0;\n",
        vec!["1"; 50_000].join("*")
    );
    assert!(errors(&text).is_empty());
}

#[test]
fn sizes_are_checked_before_allocation() {
    one_error("var X: sym(100000);\nlmi c: X > 0;\n", "E0406");
    one_error("var x: scalar;\nlmi c: x*ones(1e5, 1e5) > 0;\n", "E0406");
    one_error(
        "var x: scalar;\nlmi c: kron(ones(1e4, 1e4), ones(1e4, 1)) + x > 0;\n",
        "E0406",
    );
    // 3 variables of 2 001 000 unknowns each: the third goes over 5 000 000.
    let e = errors("var A, B, C: sym(2000);\nlmi c: A > 0;\n");
    assert!(e.iter().any(|d| d.code == "E0406"), "{e:#?}");
}

#[test]
fn template_expansion_stops_at_its_limit_and_first_error() {
    let mut s = String::from("var x: scalar;\ndef f0(y) = y;\n");
    for i in 1..=30 {
        s.push_str(&format!("def f{i}(y) = f{}(y) + f{}(y);\n", i - 1, i - 1));
    }
    s.push_str("lmi c: f30(x) > 0;\n");
    one_error(&s, "E0212");
    // f18 takes 2^19 - 1 expansions, within the limit; f18(x) is 2^18·x.
    let mut s = String::from("var x: scalar;\ndef f0(y) = y;\n");
    for i in 1..=18 {
        s.push_str(&format!("def f{i}(y) = f{}(y) + f{}(y);\n", i - 1, i - 1));
    }
    s.push_str("lmi c: f18(x) > 0;\n");
    let c = lmi_dsl::compile("t.lmi", &s, &[]);
    let p = c.problem.expect("compiles");
    assert_eq!(
        p.constraints[0].matrix.entries[0].terms,
        vec![(0, 262_144.0)]
    );
}

#[test]
fn overflow_and_subnormal_coefficients_are_located() {
    let d = one_error("var x: scalar;\nlmi c: 2*1e308*x > 0;\n", "E0404");
    assert!(d.message.contains("overflows"), "{d:?}");
    let d = one_error("var x: scalar;\nlmi c: [5e-324*x, 0; 0, x] > 0;\n", "E0404");
    assert!(d.message.contains("subnormal"), "{d:?}");
}

#[test]
fn many_diagnostics_render_against_their_own_lines() {
    // 20 000 unused params: every warning is rendered with its own line (the
    // renderer shows a window of the file, numbered as in the file).
    let n = 20_000;
    let mut s = String::from("var x: scalar;\n");
    for i in 0..n {
        s.push_str(&format!("param p{i} = {i};\n"));
    }
    s.push_str("lmi c: x > 0;\n");
    let c = lmi_dsl::compile("t.lmi", &s, &[]);
    let warnings = c.diagnostics.iter().filter(|d| d.code == "W0001").count();
    assert_eq!(warnings, n);
    let text = lmi_dsl::diagnostics::render(
        &c.diagnostics,
        &c.sources,
        lmi_dsl::diagnostics::RenderStyle::Plain,
    );
    // The last param is on line n + 1.
    assert!(
        text.contains(&format!("t.lmi:{}:7", n + 1)),
        "{}",
        &text[text.len() - 400..]
    );
    assert!(text.contains(&format!("{} | param p{} = {};", n + 1, n - 1, n - 1)));
}
