//! Param overrides (`--set NAME=EXPR`) are resolved like spec text, a part of the
//! problem never disappears silently, and a spec with nothing to solve is an error
//! (issue 13: `--set a=-e3` used to drop every constraint using `a` without a word).

use lmi_dsl::diagnostics::{Diagnostic, codes};
use lmi_dsl::{ParamSource, compile};

const DAMPED_PLANT: &str = include_str!("../../tests/data/damped_plant.lmi");

fn set(name: &str, expr: &str) -> ParamSource {
    ParamSource::Set {
        name: name.into(),
        expr: expr.into(),
    }
}

fn errors(c: &lmi_dsl::Compilation) -> Vec<&Diagnostic> {
    c.diagnostics.iter().filter(|d| d.is_error()).collect()
}

#[test]
fn a_bad_override_is_an_error_located_in_the_override() {
    // Each is wrong in the override itself: an unknown name (typos, non-finite words,
    // names inside matrices and calls), a decision variable, a later param, itself, or
    // an unknown function.
    for expr in [
        "-e3",
        "e3",
        "-E5",
        "inf",
        "-inf",
        "nan",
        "Inf",
        "P",
        "2*P",
        "[1;1;x]",
        "[1, e; 3, 4]",
        "tr(P)",
        "eye(P)",
        "A",
        "a",
        "a + 1",
        "foo(1)",
        "sqrt(q)",
        "1e3 + e3",
    ] {
        let c = compile("damped_plant.lmi", DAMPED_PLANT, &[set("a", expr)]);
        let errs = errors(&c);
        assert!(!errs.is_empty(), "`--set a={expr}` gave no error");
        assert!(c.problem.is_none(), "`--set a={expr}` gave a problem");
        let in_override = errs.iter().any(|d| {
            d.primary_span()
                .is_some_and(|s| c.sources.file(s.file).name == "--set a")
        });
        assert!(
            in_override,
            "`--set a={expr}`: no error points into the override: {errs:?}"
        );
        assert!(
            errs.iter().all(|d| d.code != codes::INTERNAL),
            "`--set a={expr}`: {errs:?}"
        );
    }
}

#[test]
fn a_good_override_keeps_every_constraint() {
    for expr in ["3", "-1e3", "-1E3", "2*pi", "-(1e3)", "[3]", "tr(eye(3))"] {
        let c = compile("damped_plant.lmi", DAMPED_PLANT, &[set("a", expr)]);
        assert!(
            errors(&c).is_empty(),
            "`--set a={expr}`: {:?}",
            c.diagnostics
        );
        let p = c.problem.expect("a problem");
        let names: Vec<&str> = p.constraints.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(names, ["pos", "lyap"], "`--set a={expr}`");
    }
}

#[test]
fn the_exponent_typo_suggests_the_number() {
    let c = compile("damped_plant.lmi", DAMPED_PLANT, &[set("a", "-e3")]);
    let errs = errors(&c);
    assert_eq!(errs.len(), 1, "{errs:?}");
    assert_eq!(
        errs[0].message,
        "expected a constant expression, found unknown name `e3`"
    );
    assert_eq!(
        errs[0].help.as_deref(),
        Some("a number needs a digit before its exponent: did you mean `1e3`?")
    );
}

#[test]
fn an_override_can_use_the_params_declared_before_it() {
    let text = "param k = 2;\nparam a = 1;\nvar x: scalar;\nlmi c: x >= a;\n";
    let c = compile("t.lmi", text, &[set("a", "k*pi")]);
    assert!(errors(&c).is_empty(), "{:?}", c.diagnostics);
    let p = c.problem.expect("a problem");
    assert_eq!(p.params["a"].data, vec![2.0 * std::f64::consts::PI]);
}

#[test]
fn a_spec_with_nothing_to_solve_is_an_error() {
    for text in [
        "",
        "\n  \n",
        "// a comment\n",
        "/* block */",
        "param a = 1;",
    ] {
        let c = compile("t.lmi", text, &[]);
        let errs = errors(&c);
        assert_eq!(errs.len(), 1, "{text:?}: {errs:?}");
        assert_eq!(errs[0].code, codes::NOTHING_TO_SOLVE, "{text:?}");
        let span = errs[0].primary_span().expect("located");
        assert_eq!(span.file, 0, "{text:?}");
        assert_eq!(c.sources.loc(span).line, 1, "{text:?}");
        assert!(errs[0].help.is_some(), "{text:?}");
        assert!(c.problem.is_none(), "{text:?}");
    }
    // An objective alone is something to solve (an unconstrained problem).
    let c = compile("t.lmi", "var x: scalar;\nminimize x;\n", &[]);
    assert!(errors(&c).is_empty(), "{:?}", c.diagnostics);
}

/// The safety net, exercised by skipping the stage that reports unknown names: the
/// elaborator then evaluates `nope` to an error value with no diagnostic, and the
/// constraint, the objective, the param and the margin that need it are reported as
/// dropped instead of silently left out.
#[test]
fn a_silent_drop_is_reported_as_an_internal_error() {
    use lmi_dsl::elaborate::{Overrides, elaborate};
    use lmi_dsl::span::SourceSet;
    let text = "param q = nope;\nvar x: scalar;\nlmi keep: x >= 0;\n\
                lmi c: x >= nope;\nlmi m (margin = nope): x > 1;\nminimize nope * x;\n";
    let mut sources = SourceSet::new();
    let main = sources.add("t.lmi", text);
    let (ast, diags) = lmi_dsl::lmi_to_ast(&sources, main);
    assert!(diags.is_empty(), "{diags:?}");
    let origins = vec![lmi_dsl::synth::Origin::User; ast.stmts.len()];
    let e = elaborate(&ast, &origins, &sources, &Overrides::new(), &[]);
    assert!(
        !e.diagnostics.iter().any(Diagnostic::is_error),
        "{:?}",
        e.diagnostics
    );
    assert!(e.problem.is_none(), "a problem with silently missing parts");
    let what: Vec<&str> = e.dropped.iter().map(|d| d.what.as_str()).collect();
    assert_eq!(
        what,
        [
            "param `q`",
            "constraint `c`",
            "the margin of constraint `m`",
            "the objective"
        ]
    );
    let d = e.dropped[1].internal_error();
    assert_eq!(d.code, codes::INTERNAL);
    assert_eq!(
        d.message,
        "internal error: constraint `c` evaluated to an error value, but no error was reported"
    );
    assert_eq!(sources.loc(d.primary_span().unwrap()).line, 4);
    // Through the whole front end the unknown name is reported, which explains the
    // drops: no internal error then.
    let c = compile("t.lmi", text, &[]);
    let errs = errors(&c);
    assert!(!errs.is_empty());
    assert!(
        errs.iter().all(|d| d.code == codes::UNKNOWN_NAME),
        "{errs:?}"
    );
}

/// A `Model` parsed once and elaborated per value gives the problem that a fresh
/// compile with the same value as `--set` text gives (the reference is the one-shot
/// path, which parses everything again), and a numeric override of the wrong shape
/// gives the errors (codes and places) that the same value as `--set` text gives.
#[test]
fn a_model_elaborated_many_times_agrees_with_fresh_compiles() {
    use lmi_dsl::affine::Mat;
    let model = lmi_dsl::Model::parse("damped_plant.lmi", DAMPED_PLANT);
    for a in [0.5, 2.0, 3.25, 1e-3] {
        let fresh = compile(
            "damped_plant.lmi",
            DAMPED_PLANT,
            &[set("a", &format!("{a:e}"))],
        );
        let value = ParamSource::Value {
            name: "a".into(),
            value: Mat::scalar(a),
        };
        let reused = model.compile(&[value]);
        assert!(errors(&fresh).is_empty() && errors(&reused).is_empty());
        assert_eq!(reused.problem, fresh.problem, "a = {a}");
        assert_eq!(reused.problem.as_ref().unwrap().params["a"].data, vec![a]);
    }
    let wrong = ParamSource::Value {
        name: "a".into(),
        value: Mat {
            rows: 2,
            cols: 1,
            data: vec![1.0, 2.0],
        },
    };
    let c = model.compile(&[wrong]);
    let as_text = compile("damped_plant.lmi", DAMPED_PLANT, &[set("a", "[1; 2]")]);
    assert!(c.problem.is_none() && !errors(&c).is_empty());
    let key = |c: &lmi_dsl::Compilation| -> Vec<(String, Option<u32>)> {
        errors(c)
            .iter()
            .map(|d| (d.code.to_string(), d.primary_span().map(|s| s.start)))
            .collect()
    };
    assert_eq!(key(&c), key(&as_text));
}

/// A `--data` file whose JSON error sits at a multi-byte character (a byte-order
/// mark, `é`) is an error pointing at that character, rendered without a panic (the
/// span used to end inside the character and the renderer panicked); a BOM gets a
/// hint.
#[test]
fn a_json_error_at_a_multibyte_character_renders() {
    use lmi_dsl::diagnostics::{RenderStyle, render};
    for (text, at) in [("\u{feff}{\"a\": 2}", 0), ("{\"a\": é}", 6)] {
        let data = ParamSource::Data {
            file: "d.json".into(),
            text: text.into(),
            pointer: None,
        };
        let c = compile("damped_plant.lmi", DAMPED_PLANT, &[data]);
        let errs = errors(&c);
        assert_eq!(errs.len(), 1, "{errs:?}");
        assert_eq!(errs[0].code, codes::BAD_DATA);
        let span = errs[0].primary_span().unwrap();
        assert_eq!(span.start as usize, at, "{errs:?}");
        assert!(text.is_char_boundary(span.end as usize));
        let shown = render(&c.diagnostics, &c.sources, RenderStyle::Plain);
        assert!(shown.contains("d.json:1:"), "{shown}");
        assert_eq!(shown.contains("byte-order mark"), at == 0, "{shown}");
    }
}
