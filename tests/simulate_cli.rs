//! `lmi simulate` is the GMS servo simulation only (issue 16): a spec that is not a
//! servo spec is refused before any solve, with exit code 2 and what it lacks, and
//! nothing is written; `--help` says what the command needs.
#![cfg(feature = "simulate")]

mod common;
use common::lmi;

use std::path::PathBuf;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("lmi-simulate-test-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

/// Simulates `spec` into a fresh directory: (exit code, stderr, whether the directory
/// was created).
fn simulate(spec: &str, out: &str) -> (i32, String, bool) {
    let dir = tmp(out);
    let _ = std::fs::remove_dir_all(&dir);
    let (code, stdout, err) = lmi(&[
        "simulate",
        spec,
        "--quiet",
        "--out-dir",
        dir.to_str().unwrap(),
    ]);
    assert!(stdout.is_empty(), "{stdout}");
    (code, err, dir.exists())
}

#[test]
fn a_spec_that_is_not_the_servo_is_refused_with_what_it_lacks() {
    // specs/tour.lmi has `param m = 1` but no `ks` and no synth at all.
    let (code, err, written) = simulate("specs/tour.lmi", "tour");
    assert_eq!(code, 2, "{err}");
    assert!(!written);
    assert!(
        err.contains(
            "error: `specs/tour.lmi` is not a GMS servo spec (`lmi simulate` simulates the GMS friction servo only): \
             no param `ks`; no `outfb` synth (the servo compensator); no `pgain` synth (the velocity observer gain kappa)\n"
        ),
        "{err}"
    );
    assert!(err.contains("as in specs/gms_servo.lmi"), "{err}");
    assert!(!err.contains("panicked"), "{err}");

    // specs/hinf_outfb.lmi has neither `m` nor `ks`, its `synth K: outfb(A, B2, C2)`
    // has B2 = [0; 1] (2x1) and C2 = [1, 0] (1x2), and there is no pgain.
    let (code, err, written) = simulate("specs/hinf_outfb.lmi", "hinf");
    assert_eq!(code, 2, "{err}");
    assert!(!written);
    assert!(
        err.contains(
            "no param `m`; no param `ks`; the plant of `outfb` synth `K` has A 2x2, B 2x1, C 1x2; \
             the servo's is A 2x2, B 2x(N+1) with N >= 1, C 2x2; no `pgain` synth"
        ),
        "{err}"
    );
}

#[test]
fn a_servo_param_of_the_wrong_shape_is_named() {
    // `m` is a 1x2 matrix, `ks` a scalar, and there is no synth.
    let spec = tmp("shape.lmi");
    std::fs::write(
        &spec,
        "param m = [1, 2];\nparam ks = 5;\nvar x: scalar;\nlmi c: x > 0;\n",
    )
    .unwrap();
    let (code, err, written) = simulate(spec.to_str().unwrap(), "shape");
    assert_eq!(code, 2, "{err}");
    assert!(!written);
    assert!(
        err.contains(": param `m` is 1x2, a scalar is needed; no `outfb` synth"),
        "{err}"
    );
    // The spec's own errors still come first, as diagnostics (exit 1).
    std::fs::write(&spec, "lmi c: y > 0;\n").unwrap();
    let (code, err, _) = simulate(spec.to_str().unwrap(), "broken");
    assert_eq!(code, 1, "{err}");
    assert!(!err.contains("not a GMS servo spec"), "{err}");
}

#[test]
fn the_help_names_the_output_directory_and_the_servo_spec() {
    let (code, out, err) = lmi(&["simulate", "--help"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("Usage: lmi simulate [OPTIONS] --out-dir <DIR> <FILE>"),
        "{out}"
    );
    assert!(out.contains("The spec must be a GMS servo spec"), "{out}");
    // Units and defaults of the simulation's numbers.
    for s in [
        "Amplitude A of the sine, stroke of the quadratic profile [m]",
        "[default: 1e-10]",
        "Largest integrator step [s]",
    ] {
        assert!(out.contains(s), "{s}: {out}");
    }
    let (_, out, _) = lmi(&["--help"]);
    assert!(out.contains("(needs --out-dir)"), "{out}");
}

#[test]
fn the_servo_specs_have_no_gaps() {
    let gaps = |file: &str| {
        let text = std::fs::read_to_string(file).unwrap();
        let c = lmi_dsl::Model::parse(file, &text).compile(&[]);
        lmi::simulate::servo_spec_gaps(c.problem.as_ref().expect("compiles"))
    };
    // The reference design and its LuGre variant: m, ks, `synth K: outfb(A, B, C)` with
    // A 2x2, B 2x(N+1), C 2x2, `synth L: pgain(-b/m, -1/m)`.
    assert_eq!(gaps("specs/gms_servo.lmi"), Vec::<String>::new());
    assert_eq!(gaps("specs/lugre_servo.lmi"), Vec::<String>::new());
    // The literal transcription writes the paper's variables by hand: no synth to
    // recover a controller from.
    assert_eq!(
        gaps("specs/gms_servo_literal.lmi"),
        [
            "no `outfb` synth (the servo compensator)",
            "no `pgain` synth (the velocity observer gain kappa)"
        ]
    );
}
