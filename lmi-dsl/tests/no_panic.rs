//! User input never causes a panic: random and mutated specs (a few thousand cases)
//! must compile to a problem or to diagnostics, and rendering must work on them.

use lmi_dsl::diagnostics::{RenderStyle, render};
use lmi_dsl::{ParamSource, compile};
use lmi_testkit::{Random, XorShift as Rng};

const TOKENS: &[&str] = &[
    "param", "var", "let", "def", "lmi", "minimize", "maximize", "option", "synth", "vars", "sym(",
    "full(", "diag(", "scalar", "[", "]", "(", ")", ";", ",", ":", "=", "==", ">", "<", ">=", "<=",
    "*", "⋆", "'", "+", "-", "/", "^", "I", "0", "1", "2.5", "1e-3", "1e999", "eye(", "zeros(",
    "kron(", "inv(", "tr(", "He(", "K.A", "K.X", "disk(", "hinf(", "outfb(", "P", "Q", "x", "/*",
    "*/", "//", "\n", " ", "ζ", "é", "\u{0}",
];

fn mutate(rng: &mut Rng, text: &str) -> String {
    let mut chars: Vec<char> = text.chars().collect();
    for _ in 0..1 + rng.below(4) {
        let n = chars.len();
        match rng.below(5) {
            0 if n > 0 => {
                let a = rng.below(n);
                let b = (a + rng.below(12)).min(n);
                chars.drain(a..b);
            }
            1 => {
                let at = rng.below(n + 1);
                let t = TOKENS[rng.below(TOKENS.len())];
                for (k, c) in t.chars().enumerate() {
                    chars.insert(at + k, c);
                }
            }
            2 if n > 1 => {
                let a = rng.below(n);
                let b = rng.below(n);
                chars.swap(a, b);
            }
            3 if n > 0 => {
                let a = rng.below(n);
                let b = (a + rng.below(40)).min(n);
                let piece: Vec<char> = chars[a..b].to_vec();
                let at = rng.below(n + 1);
                for (k, c) in piece.into_iter().enumerate() {
                    chars.insert(at + k, c);
                }
            }
            _ => {
                let at = rng.below(n + 1);
                chars.insert(at, char::from_u32(32 + rng.below(95) as u32).unwrap_or('?'));
            }
        }
    }
    chars.into_iter().collect()
}

fn run(text: &str, params: &[ParamSource]) {
    let r = std::panic::catch_unwind(|| {
        let c = compile("fuzz.lmi", text, params);
        let _ = render(&c.diagnostics, &c.sources, RenderStyle::Plain);
        if let Some(p) = &c.problem {
            let _ = lmi_dsl::pretty::problem_to_text(p);
            p.validate().expect("IR invariants");
        }
        let _ = lmi_dsl::pretty::spec_to_text(&c.ast, &c.sources);
    });
    assert!(r.is_ok(), "panic on input:\n{text}\n---");
}

#[test]
fn mutated_specs_never_panic() {
    let root = env!("CARGO_MANIFEST_DIR");
    let mut seeds: Vec<String> = Vec::new();
    for dir in ["specs", "specs/errors", "bench/specs"] {
        let mut files: Vec<_> = std::fs::read_dir(format!("{root}/../{dir}"))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "lmi"))
            .collect();
        files.sort();
        for f in files {
            seeds.push(std::fs::read_to_string(f).unwrap());
        }
    }
    let mut rng = Rng(0x1234_5678_9abc_def1);
    let cases = 3000;
    for _ in 0..cases {
        let seed = &seeds[rng.below(seeds.len())];
        let text = mutate(&mut rng, seed);
        run(&text, &[]);
    }
}

#[test]
fn random_token_soup_never_panics() {
    let mut rng = Rng(0xfeed_beef_cafe_f00d);
    for _ in 0..1500 {
        let mut s = String::new();
        for _ in 0..rng.below(60) {
            s.push_str(TOKENS[rng.below(TOKENS.len())]);
            if rng.below(3) == 0 {
                s.push(' ');
            }
        }
        run(&s, &[]);
    }
}

#[test]
fn bad_param_sources_never_panic() {
    let spec = "param a = 1; param G: matrix(2, 2); var x: scalar; lmi c: x >= a; minimize x;";
    let mut rng = Rng(42);
    let pieces = [
        "[1, 2; 3, 4]",
        "[",
        "1 +",
        "G",
        "x",
        "1e999",
        "[1; 2]",
        "inv([0])",
        "",
        "((",
        "a'",
        "[*]",
    ];
    let jsons = [
        "{",
        "[]",
        "{\"G\": [[1, 2], [3]]}",
        "{\"G\": \"x\"}",
        "{\"a\": null}",
        "{\"G\": [[1, 2], [3, 4]]}",
        "{\"zz\": 1}",
    ];
    for _ in 0..400 {
        let params = vec![
            ParamSource::Set {
                name: ["a", "G", "b", "x"][rng.below(4)].into(),
                expr: pieces[rng.below(pieces.len())].into(),
            },
            ParamSource::Data {
                file: "d.json".into(),
                text: jsons[rng.below(jsons.len())].into(),
                pointer: if rng.below(3) == 0 {
                    Some("/data".into())
                } else {
                    None
                },
            },
        ];
        run(spec, &params);
    }
}

/// A 20 000-character unknown name beside a declared one of the same length: an
/// error, located, with no suggestion (the edit distance of two such names needed a
/// 20 000 x 20 000 table, 3.2 GB); short typos still get theirs.
#[test]
fn a_huge_unknown_name_gets_no_suggestion() {
    let long_a = "a".repeat(20_000);
    let long_b = format!("{}b", "a".repeat(19_999));
    let text = format!("var {long_a}: scalar;\nlmi c: {long_b} >= 0;\n");
    let c = compile("long.lmi", &text, &[]);
    let errs: Vec<_> = c.diagnostics.iter().filter(|d| d.is_error()).collect();
    assert!(!errs.is_empty());
    assert!(
        errs.iter()
            .all(|d| d.help.is_none() && d.primary_span().is_some()),
        "{errs:?}"
    );
    use lmi_dsl::diagnostics::did_you_mean;
    assert_eq!(did_you_mean("lyapp", ["lyap", "pos"]), Some("lyap"));
    assert_eq!(did_you_mean(&long_b, [long_a.as_str()]), None);
}
