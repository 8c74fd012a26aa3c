//! The `lmi` command as a user runs it: exit codes, diagnostics on stderr (plain when
//! stderr is not a terminal), the JSON report, and atomic outputs.

mod common;
use common::lmi;

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("lmi-cli-test-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

#[test]
fn check_reports_errors_with_location_and_exit_1() {
    let (code, _, err) = lmi(&["check", "specs/errors/shape_add.lmi"]);
    assert_eq!(code, 1);
    assert!(
        err.contains("error[E0300]: shape mismatch in `+`: left is 2x2, right is 3x3"),
        "{err}"
    );
    assert!(err.contains("specs/errors/shape_add.lmi:4:8"), "{err}");
    assert!(err.contains("this is 3x3"), "{err}");
    // Not a terminal: no colour codes.
    assert!(!err.contains('\u{1b}'), "{err}");
}

#[test]
fn check_accepts_the_specs() {
    for spec in [
        "specs/tour.lmi",
        "specs/gms_servo.lmi",
        "specs/gms_servo_literal.lmi",
    ] {
        let (code, _, err) = lmi(&["check", spec]);
        assert_eq!(code, 0, "{spec}: {err}");
    }
}

#[test]
fn usage_errors_exit_2() {
    assert_eq!(lmi(&["solve"]).0, 2);
    assert_eq!(lmi(&["frobnicate"]).0, 2);
    let (code, _, err) = lmi(&[
        "bisect",
        "specs/tour.lmi",
        "--param",
        "alpha",
        "--range",
        "3",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("expected LO..HI"));
}

#[test]
fn solve_writes_the_json_report() {
    let out = tmp("lyap.json");
    let (code, stdout, err) = lmi(&[
        "solve",
        "specs/lyapunov_2x2.lmi",
        "--json",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    // The verdict first, in the words the JSON carries.
    assert!(
        stdout.starts_with("specs/lyapunov_2x2.lmi: verified optimal\n"),
        "{stdout}"
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(v["format"], "lmi-report/4");
    assert_eq!(v["summary"]["verdict"], "verified optimal");
    assert_eq!(v["status"], "solved");
    assert_eq!(v["verified"], true);
    assert_eq!(v["exit_code"], 0);
    // Hand solution of specs/lyapunov_2x2.lmi: P = diag(1/2, 1/4), tr P = 3/4.
    assert!((v["objective"].as_f64().unwrap() - 0.75).abs() < 1e-7);
    let p = &v["variables"]["P"];
    assert!((p[0][0].as_f64().unwrap() - 0.5).abs() < 1e-6);
    assert!((p[1][1].as_f64().unwrap() - 0.25).abs() < 1e-6);
    let names: Vec<&str> = v["constraints"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, vec!["lyap", "pos"]);
    assert!(v["solver"]["iterations"].as_u64().unwrap() > 0);
    assert!(v["timings"]["total_s"].as_f64().unwrap() > 0.0);
}

#[test]
fn a_failed_run_leaves_no_file() {
    let out = tmp("never.json");
    let _ = std::fs::remove_file(&out);
    let (code, _, _) = lmi(&[
        "solve",
        "specs/errors/shape_add.lmi",
        "--json",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 1);
    assert!(!out.exists());
    // An unwritable destination is an error, not a partial file.
    let bad = tmp("no/such/dir/out.json");
    let (code, _, err) = lmi(&[
        "solve",
        "specs/lyapunov_2x2.lmi",
        "--json",
        bad.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("cannot write"));
}

#[test]
fn infeasible_exits_3_and_names_the_conflict() {
    let spec = tmp("pair.lmi");
    std::fs::write(
        &spec,
        "var x: scalar;\nlmi lo: x >= 1;\nlmi hi: x <= 0;\nlmi wide: x <= 10;\n",
    )
    .unwrap();
    let out = tmp("pair.json");
    let (code, stdout, _) = lmi(&[
        "solve",
        spec.to_str().unwrap(),
        "--json",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 3);
    // By hand: x >= 1 and x <= 0 contradict; x <= 10 is redundant.
    assert!(
        stdout.starts_with(&format!(
            "{}: infeasible — certified\n  an exactly checked certificate proves that `lo` and `hi` cannot hold together\n",
            spec.display()
        )),
        "{stdout}"
    );
    assert!(
        stdout.contains("next step: relax one of `lo` and `hi`"),
        "{stdout}"
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(v["status"], "infeasible");
    assert_eq!(v["conflict"]["names"], serde_json::json!(["lo", "hi"]));
    assert_eq!(v["conflict"]["confirmed"], true);
    assert_eq!(v["exit_code"], 3);
}

#[test]
fn param_sources_are_checked() {
    let (code, _, err) = lmi(&["check", "specs/tour.lmi", "--set", "alpah=3"]);
    assert_eq!(code, 1);
    assert!(
        err.contains("error[E0207]: `alpah` is not a param of this spec"),
        "{err}"
    );
    assert!(err.contains("did you mean `alpha`?"), "{err}");
    let (code, _, err) = lmi(&["check", "specs/tour.lmi", "--data", "no/such.json"]);
    assert_eq!(code, 1);
    assert!(err.contains("cannot read data file"), "{err}");
    let data = tmp("d.json");
    std::fs::write(&data, "{\"alpha\": [1, 2]}").unwrap();
    let (code, _, err) = lmi(&[
        "check",
        "specs/tour.lmi",
        "--data",
        data.to_str().unwrap(),
        "--set",
        "alpha=1",
    ]);
    // `--set` wins over `--data` (it comes later), so this is fine.
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = lmi(&["check", "specs/tour.lmi", "--set", "A=[0, 1; 0, 0; 1, 1]"]);
    assert_eq!(code, 1);
    assert!(err.contains("shape mismatch"), "{err}");
}

#[test]
fn compile_emits_every_stage() {
    for emit in ["ast", "ir", "conic", "sdpa"] {
        let (code, out, err) = lmi(&["compile", "specs/tour.lmi", "--emit", emit]);
        assert_eq!(code, 0, "{emit}: {err}");
        assert!(!out.is_empty());
    }
    let (_, conic, _) = lmi(&["compile", "specs/tour.lmi", "--emit", "conic"]);
    assert!(conic.starts_with("lmi-conic/1"), "{conic}");
    // The SDPA file reads back.
    let f = tmp("tour.dat-s");
    let (code, _, _) = lmi(&[
        "compile",
        "specs/tour.lmi",
        "--emit",
        "sdpa",
        "-o",
        f.to_str().unwrap(),
    ]);
    assert_eq!(code, 0);
    let text = std::fs::read_to_string(&f).unwrap();
    lmi_solver::export::parse_sdpa(&text).expect("valid SDPA");
}

/// Issue 13: a bad `--set` value is a located error (exit 1) in `check` and `solve`, with
/// the rendered diagnostic pinned; it used to drop every constraint using the param and
/// "verify" the smaller problem.
#[test]
fn bad_overrides_are_located_errors() {
    let spec = "tests/data/damped_plant.lmi";
    for (snapshot, set) in [
        ("set_exponent_typo", "a=-e3"),
        ("set_not_finite", "a=inf"),
        ("set_variable", "a=P"),
    ] {
        let (code, out, err) = lmi(&["check", spec, "--set", set]);
        assert_eq!(code, 1, "check --set {set}: {err}");
        assert!(out.is_empty(), "{out}");
        insta::assert_snapshot!(snapshot, err);
        let (code, out, err) = lmi(&["solve", spec, "--set", set]);
        assert_eq!(code, 1, "solve --set {set}: {err}");
        assert!(!out.contains("verified"), "{out}");
    }
    let (code, _, err) = lmi(&["check", "specs/tour.lmi", "--set", "alpha=[1;1;x]"]);
    assert_eq!(code, 1, "{err}");
    insta::assert_snapshot!("set_unknown_in_matrix", err);
}

/// The same spec with good values: `a = -1e3` destabilises the plant (an eigenvalue near
/// +1000), so no Lyapunov matrix exists and infeasibility is certified (exit 3); `a = 3`
/// gives A = [0, 1; -2, -3] with eigenvalues -1 and -2, Hurwitz, so P exists (exit 0).
#[test]
fn good_overrides_solve_the_whole_problem() {
    let spec = "tests/data/damped_plant.lmi";
    let (code, _, err) = lmi(&["check", spec, "--set", "a=-1e3"]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("2 constraints"), "{err}");
    let (code, out, err) = lmi(&["solve", spec, "--set", "a=-1e3", "--no-explain"]);
    assert_eq!(code, 3, "{out}{err}");
    assert!(out.contains("infeasible"), "{out}");
    let (code, out, err) = lmi(&["solve", spec, "--set", "a=3", "--verbose"]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains(": verified feasible\n"), "{out}");
    assert!(out.contains("lyap") && out.contains("pos"), "{out}");
}

/// An empty, comment-only or params-only spec has nothing to solve: exit 1 with a
/// located error and a hint, never "solved, verified".
#[test]
fn a_spec_with_nothing_to_solve_is_an_error() {
    for (snapshot, text) in [
        ("nothing_empty", ""),
        ("nothing_comments", "// just a comment\n/* and a block */\n"),
        (
            "nothing_params",
            "param a = 3;\nparam A = [0, 1; -2, -a];\n",
        ),
    ] {
        let spec = tmp(&format!("{snapshot}.lmi"));
        std::fs::write(&spec, text).unwrap();
        let path = spec.to_str().unwrap();
        let (code, _, err) = lmi(&["check", path]);
        assert_eq!(code, 1, "{snapshot}: {err}");
        // The temporary directory differs between runs: pin the file's name only.
        let err = err.replace(path, &format!("{snapshot}.lmi"));
        insta::assert_snapshot!(snapshot, err);
        let (code, out, err) = lmi(&["solve", path]);
        assert_eq!(code, 1, "{snapshot}: {out}{err}");
        assert!(!out.contains("verified"), "{out}");
    }
}

#[test]
fn json_status_agrees_with_verified_and_the_controller() {
    // specs/gms_servo.lmi at r = 2000: the LMI point verifies; the readings with the
    // recovered Lyapunov matrix cannot be confirmed (cond(I - PQ) ~ 1e9, see
    // tests/gms_design.rs) but the analysis of the controller proves every constraint,
    // so the controller is verified: status `solved`, exit 0, and the JSON carries the
    // analysis (issue 13, class 7: `status` always agrees with `verified`).
    let (code, stdout, err) = lmi(&[
        "solve",
        "specs/gms_servo.lmi",
        "--set",
        "r=2000",
        "--no-explain",
        "--json",
        "-",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&stdout).expect("JSON on stdout");
    assert_eq!(v["verified"], true);
    assert_eq!(v["controller_verified"], true);
    assert_eq!(v["status"], "solved");
    assert_eq!(v["closed_loop"]["analysis"]["verified"], true);
}

/// A reader that stops early (`lmi compile … | head`) closes the pipe: the output
/// ends quietly with 141 (128 + SIGPIPE, as a process stopped by the signal), never a
/// panic (it was exit 101,
/// "failed printing to stdout: Broken pipe"). The IR of a 200x200 LMI is far more than
/// a pipe buffer, so the writes after the close do fail.
#[test]
fn a_closed_stdout_pipe_is_not_a_panic() {
    use std::io::Read;
    use std::process::{Command, Stdio};
    let spec = tmp("big.lmi");
    std::fs::write(
        &spec,
        "param n = 200;\nvar P: sym(n);\nlmi pos: P >= eye(n);\n",
    )
    .unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_lmi"))
        .args(["compile", spec.to_str().unwrap(), "--emit", "ir"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = [0u8; 8];
    child.stdout.take().unwrap().read_exact(&mut first).unwrap();
    assert_eq!(&first, b"lmi-ir/2");
    // The read end is dropped here, with most of the output not yet written.
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(out.status.code(), Some(141), "{err}");
    assert!(err.trim().is_empty(), "a closed pipe prints nothing: {err}");
}

/// `--range 1...3` is ambiguous (it split as 1 and .3 and bisected over 1..0.3): a
/// usage error naming the expected form, before any solve.
#[test]
fn a_range_with_three_dots_is_a_usage_error() {
    for range in ["1...3", "1. ..3", "1.. .3"] {
        let (code, stdout, err) = lmi(&[
            "bisect",
            "tests/data/decay.lmi",
            "--param",
            "alpha",
            "--range",
            range,
        ]);
        assert_eq!(code, 2, "{range}: {err}");
        assert!(err.contains("expected LO..HI"), "{err}");
        assert!(stdout.is_empty(), "{stdout}");
    }
    let (code, _, err) = lmi(&[
        "bisect",
        "tests/data/decay.lmi",
        "--param",
        "alpha",
        "--range",
        "0.5..1.5",
        "--tol",
        "0.1",
    ]);
    assert_eq!(code, 0, "{err}");
}

/// A `--json` (or `-o`) into a missing directory fails at once, naming the directory,
/// before the solve (it used to fail only after the whole solve), and writes nothing.
#[test]
fn an_output_into_a_missing_directory_fails_before_the_work() {
    let missing = tmp("no-such-dir").join("out.json");
    let m = missing.to_str().unwrap();
    for args in [
        vec!["solve", "specs/gms_servo.lmi", "--json", m],
        vec!["compile", "specs/tour.lmi", "--emit", "ir", "-o", m],
        vec![
            "bisect",
            "tests/data/decay.lmi",
            "--param",
            "alpha",
            "--range",
            "0..5",
            "--json",
            m,
        ],
    ] {
        let (code, stdout, err) = lmi(&args);
        assert_eq!(code, 1, "{args:?}: {err}");
        assert!(err.contains("does not exist"), "{err}");
        // No report was printed: the run stopped before solving.
        assert!(
            !stdout.contains("status:") && !stdout.contains("bisection"),
            "{stdout}"
        );
        assert!(!missing.exists());
    }
}

/// Issue 15's command-line classes: deep nesting and long sums through the binary
/// (its worker thread), a non-UTF-8 spec located at its bad byte, negative numbers as
/// values, and a `--design` that `lmi simulate SPEC` would have ignored.
#[test]
fn hostile_inputs_get_located_errors() {
    let deep = tmp("deep.lmi");
    std::fs::write(
        &deep,
        format!(
            "var x: scalar;\nlmi c: {}x{} > 0;\n",
            "(".repeat(5000),
            ")".repeat(5000)
        ),
    )
    .unwrap();
    let (code, _, err) = lmi(&["check", deep.to_str().unwrap()]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("error[E0105]"), "{err}");
    // `lmi c: ` is 7 characters: the 257th `(` is at column 7 + 257.
    assert!(err.contains("deep.lmi:2:264"), "{err}");

    let long = tmp("long.lmi");
    std::fs::write(
        &long,
        format!(
            "var x: scalar;\nlmi c: {} > 0;\n",
            vec!["x"; 100_000].join("+")
        ),
    )
    .unwrap();
    let (code, _, err) = lmi(&["check", long.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");

    let bad = tmp("latin1.lmi");
    std::fs::write(&bad, b"var x: scalar;\nlmi c: x\xff > 0;\n").unwrap();
    let (code, _, err) = lmi(&["check", bad.to_str().unwrap()]);
    assert_eq!(code, 1, "{err}");
    // Line 2, after `lmi c: x` (8 characters).
    assert!(
        err.contains("latin1.lmi:2:9: spec is not valid UTF-8 (byte 0xff)"),
        "{err}"
    );
}

#[test]
fn a_limit_option_on_the_command_line_reaches_the_elaboration() {
    // `A'*P + P*A` in sym(20) with A dense: 20³ = 8000 operations per product (by
    // hand), over the spec's limit of 100 until the command line raises it.
    let spec = tmp("limited.lmi");
    std::fs::write(
        &spec,
        "option max_terms = 100;\nparam A = ones(20, 20);\nvar P: sym(20);\nlmi c: A'*P + P*A < 0;\n",
    )
    .unwrap();
    let s = spec.to_str().unwrap();
    let (code, _, err) = lmi(&["compile", s, "--emit", "ir"]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("error[E0406]: too large: 8000 coefficient operations"),
        "{err}"
    );
    assert!(err.contains("limited.lmi:4:8"), "{err}");
    let (code, out, err) = lmi(&["compile", s, "--emit", "ir", "--option", "max_terms=8000"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.starts_with("lmi-ir/"), "{out}");
    // A bad value is a usage error before any work, for every command with `--option`.
    for cmd in ["compile", "solve"] {
        let (code, _, err) = lmi(&[cmd, s, "--option", "max_terms=0"]);
        assert_eq!(code, 2, "{cmd}: {err}");
        assert!(
            err.contains("option `max_terms`: expected an integer >= 1, found `0`"),
            "{err}"
        );
    }
}

#[cfg(feature = "simulate")]
#[test]
fn negative_numbers_are_values_and_a_design_file_is_not_ignored() {
    let out = tmp("stick.csv");
    let (code, _, err) = lmi(&[
        "friction",
        "--spring",
        "-1",
        "--pull-velocity",
        "0.1",
        "--duration",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    // A value, refused by its own range check (not "unexpected argument '-1'").
    assert_ne!(code, 0, "{err}");
    assert!(!err.contains("unexpected argument"), "{err}");
    assert!(err.contains("spring"), "{err}");
    let (code, _, err) = lmi(&[
        "simulate",
        "specs/gms_servo.lmi",
        "--design",
        "missing.json",
        "--out-dir",
        tmp("sim").to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--design missing.json"), "{err}");
}

/// An existing OUT: a symlink stays a link (its target gets the report) and the
/// target keeps its mode; a read-only OUT is refused before the solve and survives.
#[cfg(unix)]
#[test]
fn outputs_respect_links_modes_and_read_only_files() {
    use std::os::unix::fs::PermissionsExt;
    let target = tmp("target.json");
    let link = tmp("link.json");
    std::fs::write(&target, "old").unwrap();
    std::fs::set_permissions(&target, std::fs::Permissions::from_mode(0o640)).unwrap();
    let _ = std::fs::remove_file(&link);
    std::os::unix::fs::symlink(&target, &link).unwrap();
    let (code, _, err) = lmi(&[
        "solve",
        "specs/lyapunov_2x2.lmi",
        "--quiet",
        "--json",
        link.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert!(
        std::fs::read_to_string(&target)
            .unwrap()
            .contains("lmi-report/")
    );
    let mode = std::fs::metadata(&target).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode, 0o640);

    let ro = tmp("ro.json");
    let _ = std::fs::remove_file(&ro);
    std::fs::write(&ro, "keep").unwrap();
    std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o444)).unwrap();
    let (code, _, err) = lmi(&[
        "solve",
        "specs/lyapunov_2x2.lmi",
        "--json",
        ro.to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("read-only"), "{err}");
    assert_eq!(std::fs::read_to_string(&ro).unwrap(), "keep");
}

/// Interrupted during a solve: exit 130, the existing OUT untouched, no temporary
/// file left beside it.
#[cfg(unix)]
#[test]
fn an_interrupted_run_leaves_its_output_alone() {
    let dir = tmp("interrupt");
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("report.json");
    std::fs::write(&out, "previous").unwrap();
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_lmi"))
        .args([
            "solve",
            "specs/gms_servo.lmi",
            "--set",
            "r=400",
            "--quiet",
            "--json",
        ])
        .arg(&out)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(300));
    let Ok(killed) = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
    else {
        // No `kill` program on this machine: nothing to test with.
        let _ = child.kill();
        let _ = child.wait();
        return;
    };
    assert!(killed.success());
    let status = child.wait().unwrap();
    // The run may have finished before the signal on a fast machine.
    if status.code() != Some(0) {
        assert_eq!(status.code(), Some(130), "{status:?}");
        assert_eq!(std::fs::read_to_string(&out).unwrap(), "previous");
    }
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".tmp"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
}
