//! fuzzing: the invariants the `cargo fuzz` targets (`fuzz/fuzz_targets/`) check, one
//! function per target, shared with the regression corpus test (`tests/fuzz_corpus.rs`)
//! so that CI replays every committed input without a nightly toolchain.
//!
//! The invariant of every target: no panic, no abort, no hang beyond the documented
//! limits, and every error diagnostic located (a primary span inside its file).
//! A violated invariant panics, which libFuzzer records as a crash.

use lmi_dsl::{Compilation, ParamSource};

/// The largest input a target takes (bytes): the fuzz runs use `-max_len` at most this,
/// and the corpus test skips nothing.
pub const MAX_INPUT: usize = 1 << 16;

fn check_located(c: &Compilation) {
    for d in &c.diagnostics {
        if d.severity != lmi_dsl::diagnostics::Severity::Error {
            continue;
        }
        let span = d
            .primary_span()
            .unwrap_or_else(|| panic!("error without a location: {d:?}"));
        let file = c
            .sources
            .files
            .get(span.file as usize)
            .unwrap_or_else(|| panic!("error in an unknown file: {d:?}"));
        assert!(
            span.start <= span.end && (span.end as usize) <= file.text.len(),
            "error span outside its file: {d:?}"
        );
    }
    // Both renderers on every diagnostic (the renderer once panicked on spans that
    // ended inside a multi-byte character).
    let _ = lmi_dsl::diagnostics::render(
        &c.diagnostics,
        &c.sources,
        lmi_dsl::diagnostics::RenderStyle::Plain,
    );
    let _ = lmi_dsl::diagnostics::render_short(&c.diagnostics, &c.sources);
}

/// Target `front_end`: arbitrary bytes as a spec: parse, check, elaborate, render; then,
/// when it compiles, the conic compile and the verifier at a point.
pub fn front_end(data: &[u8]) {
    if data.len() > MAX_INPUT {
        return;
    }
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let c = lmi_dsl::compile("fuzz.lmi", text, &[]);
    check_located(&c);
    if let Some(p) = &c.problem {
        back_end(p, data);
    }
}

/// The conic compile of a problem that elaborated, and the verifier at a point
/// derived from the input bytes: neither may panic, and a compile error is an `Err`.
fn back_end(p: &lmi_dsl::ir::LmiProblem, seed: &[u8]) {
    p.validate()
        .unwrap_or_else(|e| panic!("elaborated problem fails validation: {e}"));
    let settings = lmi_solver::SolverSettings::default();
    let _ = lmi_solver::compile(p, &settings);
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in seed {
        h = (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
    }
    let x: Vec<f64> = (0..p.num_vars())
        .map(|_| {
            h ^= h << 13;
            h ^= h >> 7;
            h ^= h << 17;
            (h >> 11) as f64 / (1u64 << 53) as f64 * 4.0 - 2.0
        })
        .collect();
    let v = lmi_solver::verify(p, &x, &settings, None);
    assert_eq!(v.constraints.len(), p.constraints.len());
}

/// Target `typed_spec`: a well-typed spec generated from the bytes (sizes, constants,
/// constraint shapes: see [`generate`]) through the whole front end, the conic compile
/// and the verifier.
pub fn typed_spec(data: &[u8]) {
    let text = generate(data);
    let c = lmi_dsl::compile("gen.lmi", &text, &[]);
    check_located(&c);
    if let Some(p) = &c.problem {
        back_end(p, data);
    }
}

/// A spec built from the bytes: a few matrix params with byte-valued entries, `sym`,
/// `full` and `diag` variables, and LMIs that combine them with the prelude's
/// constructs, block matrices, transposes, scalings and sums. Every byte picks one
/// choice, so mutations of the input stay well-typed most of the time (and exercise
/// the shape diagnostics when they do not).
pub fn generate(data: &[u8]) -> String {
    let mut it = data.iter().copied().chain(std::iter::repeat(0));
    let mut next = move || it.next().unwrap_or(0);
    let n = 1 + (next() % 4) as usize;
    let mut s = String::new();
    let num = |b: u8| {
        let v = (b as i32 - 128) as f64 / 16.0;
        format!("{v}")
    };
    let mat = |next: &mut dyn FnMut() -> u8, r: usize, c: usize| {
        let rows: Vec<String> = (0..r)
            .map(|_| (0..c).map(|_| num(next())).collect::<Vec<_>>().join(", "))
            .collect();
        format!("[{}]", rows.join("; "))
    };
    s.push_str(&format!("param A = {};\n", mat(&mut next, n, n)));
    s.push_str(&format!("param B = {};\n", mat(&mut next, n, 1)));
    s.push_str(&format!("param C = {};\n", mat(&mut next, 1, n)));
    s.push_str(&format!(
        "var P: sym({n});\nvar X: full({n}, {n});\nvar D: diag({n});\nvar g: scalar;\nvar W: full(1, {n});\n"
    ));
    let k = 1 + next() % 4;
    for i in 0..k {
        let c = num(next());
        let body = match next() % 9 {
            0 => format!("A'*P + P*A < -{c}*eye({n})", c = c.trim_start_matches('-')),
            1 => "P > 0".to_string(),
            2 => format!("[P, P*B; B'*P, g] > {c}"),
            3 => "[A*P + P*A' + B*W + W'*B', P*C'; C*P, -g] < 0".to_string(),
            4 => format!("disk(P, A*P + B*W, {c}, {}) < 0", 1 + next() % 20),
            5 => "hinf(A*P, B, C*P, 0, g) < 0".to_string(),
            6 => format!("D + {c}*P >= X + X'"),
            7 => format!("P[1:{n}, 1:{n}] == P'"),
            _ => format!("kron(eye(1), P) + {c}*D > 0"),
        };
        s.push_str(&format!("lmi c{i}: {body};\n"));
    }
    match next() % 3 {
        0 => s.push_str("minimize g;\n"),
        1 => s.push_str("minimize trace(P);\n"),
        _ => {}
    }
    s
}

/// Target `data_json`: the bytes as a `--data` JSON file for a spec with matrix, vector
/// and scalar params.
pub fn data_json(data: &[u8]) {
    if data.len() > MAX_INPUT {
        return;
    }
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    const SPEC: &str = "param A: matrix(2, 2);\nparam b: vector(2);\nparam r;\n\
                        var P: sym(2);\nlmi c: A'*P + P*A + r*eye(2) < 0;\nlmi d: P > 0;\n\
                        minimize b'*P*b;\n";
    for pointer in [None, Some("/plant".to_string())] {
        let params = [ParamSource::Data {
            file: "fuzz.json".into(),
            text: text.to_string(),
            pointer,
        }];
        let c = lmi_dsl::compile("spec.lmi", SPEC, &params);
        check_located(&c);
    }
}

/// Target `friction_inputs`: the bytes as the `friction` command's inputs: a signal
/// CSV (`--displacement`/`--velocity`/`--force`) and a GMS params JSON (`--params`).
#[cfg(feature = "simulate")]
pub fn friction_inputs(data: &[u8]) {
    if data.len() > MAX_INPUT {
        return;
    }
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let _ = gms_sim::io::parse_signal_csv(text, std::path::Path::new("fuzz.csv"));
    let _ = gms_sim::GmsParams::from_json_str(text);
}
