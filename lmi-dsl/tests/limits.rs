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

#[test]
fn products_are_bounded_before_they_are_formed() {
    // `A'*P` with A dense n x n and P sym(n): every nonzero A'[i, k] meets the n terms
    // of row k of P, so n·n·n = n³ operations by hand. n = 2000 is 8·10⁹, over the
    // default 10⁹; the error comes before any of it is allocated.
    let text = "param A = ones(2000, 2000);\nvar P: sym(2000);\nlmi c: A'*P*A < 0;\n";
    let d = one_error(text, "E0406");
    assert!(
        d.message.contains("8000000000 coefficient operations"),
        "{d:#?}"
    );
    // The fused sum path (`A'*P + P*A`) checks each product the same way: 20³ = 8000
    // operations each, over a limit of 7999, within a limit of 8000.
    let lyap = |limit: usize| {
        format!(
            "option max_terms = {limit};\nparam A = ones(20, 20);\nvar P: sym(20);\nlmi c: A'*P + P*A < 0;\n"
        )
    };
    let e = errors(&lyap(7999));
    assert_eq!(e.len(), 2, "{e:#?}");
    assert!(e.iter().all(|d| d.code == "E0406"));
    assert!(errors(&lyap(8000)).is_empty());
}

#[test]
fn limits_are_options_and_the_command_line_takes_precedence() {
    let unknowns = |opt: &str| format!("{opt}var x: diag(10);\nlmi c: x > 0;\n");
    // 10 unknowns: a limit of 9 refuses them, 10 admits them.
    one_error(&unknowns("option max_unknowns = 9;\n"), "E0406");
    assert!(errors(&unknowns("option max_unknowns = 10;\n")).is_empty());
    // Raising a default: 3 x sym(2000) is 6 003 000 unknowns, over 5 000 000.
    assert!(
        errors("option max_unknowns = 7e6;\nvar A, B, C: sym(2000);\nlmi c: A > 0;\n").is_empty()
    );
    // The command line's value wins over the spec's, both ways.
    let with = |text: &str, v: f64| {
        let m = lmi_dsl::Model::parse("t.lmi", text)
            .with_limit_overrides([("max_unknowns".to_string(), v)].into_iter().collect());
        m.compile(&[])
            .diagnostics
            .into_iter()
            .filter(|d| d.is_error())
            .count()
    };
    assert_eq!(with(&unknowns("option max_unknowns = 9;\n"), 10.0), 0);
    assert_eq!(with(&unknowns("option max_unknowns = 10;\n"), 9.0), 1);
    // Template expansions: f3 takes 2⁴ − 1 = 15 expansions.
    let mut s = String::from("option max_expansions = 14;\nvar x: scalar;\ndef f0(y) = y;\n");
    for i in 1..=3 {
        s.push_str(&format!("def f{i}(y) = f{}(y) + f{}(y);\n", i - 1, i - 1));
    }
    s.push_str("lmi c: f3(x) > 0;\n");
    one_error(&s, "E0212");
    assert!(errors(&s.replace("= 14;", "= 15;")).is_empty());
    // A limit is an integer >= 1: `0` and `1.5` are option errors of `check`.
    assert!(!errors("option max_terms = 0;\nvar x: scalar;\nlmi c: x > 0;\n").is_empty());
    assert!(!errors("option max_terms = 1.5;\nvar x: scalar;\nlmi c: x > 0;\n").is_empty());
}
