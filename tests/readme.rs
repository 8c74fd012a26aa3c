//! Every command the README shows in a `console` block runs as shown: the test runs
//! each `$ lmi …` line (with this build's binary, from the repository root), checks its
//! exit code (`# exit N` at the end of the line; 0 when absent) and that the first
//! lines of its output are the lines printed under it in the README. A README line
//! ending in `…` matches any line with that beginning (for digits a different CPU may
//! round differently). The expected lines are the README's, written for a reader; the
//! verdicts they show are justified where the README shows them (a hand derivation
//! for `specs/first.lmi`, `docs/gms/infeasibility.md` for the servo).

mod common;

struct Shown {
    line: usize,
    args: Vec<String>,
    exit: i32,
    /// Run with stderr joined to stdout (`2>&1` in the README).
    with_stderr: bool,
    expected: Vec<String>,
}

fn shown_commands(readme: &str) -> Vec<Shown> {
    let mut out: Vec<Shown> = Vec::new();
    let mut in_console = false;
    for (i, l) in readme.lines().enumerate() {
        if l.trim_start().starts_with("```") {
            in_console = !in_console && l.trim() == "```console";
            continue;
        }
        if !in_console {
            continue;
        }
        if let Some(cmd) = l.strip_prefix("$ ") {
            let (cmd, exit) = match cmd.split_once("# exit ") {
                Some((c, e)) => (c, e.trim().parse().expect("`# exit N`")),
                None => (cmd, 0),
            };
            let (cmd, with_stderr) = match cmd.trim().strip_suffix("2>&1") {
                Some(c) => (c, true),
                None => (cmd, false),
            };
            let words: Vec<String> = cmd.split_whitespace().map(String::from).collect();
            assert_eq!(words[0], "lmi", "README line {}: not an lmi command", i + 1);
            out.push(Shown {
                line: i + 1,
                args: words[1..].to_vec(),
                exit,
                with_stderr,
                expected: Vec::new(),
            });
        } else if let Some(last) = out.last_mut() {
            last.expected.push(l.to_string());
        }
    }
    out
}

#[test]
fn every_console_command_of_the_readme_runs_as_shown() {
    let readme = common::read("README.md");
    let shown = shown_commands(&readme);
    // The on-ramp, the tour and the reference design at least.
    assert!(shown.len() >= 4, "{} console commands", shown.len());
    for s in shown {
        let args: Vec<&str> = s.args.iter().map(String::as_str).collect();
        let (code, stdout, stderr) = common::lmi(&args);
        let text = if s.with_stderr {
            format!("{stderr}{stdout}")
        } else {
            stdout
        };
        assert_eq!(
            code,
            s.exit,
            "README line {}: `lmi {}` exited {code}, the README says {}\n{text}",
            s.line,
            args.join(" "),
            s.exit
        );
        let got: Vec<&str> = text.lines().collect();
        assert!(
            !s.expected.is_empty(),
            "README line {}: no output shown",
            s.line
        );
        for (k, want) in s.expected.iter().enumerate() {
            let have = got.get(k).copied().unwrap_or("<no line>");
            let ok = match want.strip_suffix('…') {
                Some(prefix) => have.starts_with(prefix),
                None => have == want,
            };
            assert!(
                ok,
                "README line {}: `lmi {}`, output line {}:\n  README: {want}\n  actual: {have}\n{text}",
                s.line,
                args.join(" "),
                k + 1
            );
        }
    }
}

#[test]
fn the_first_spec_gives_the_hand_derived_norm() {
    // |G(jw)|² = 1/((1 - w²)² + 4ζ²w²) is largest at w² = 1 - 2ζ², where
    // (1 - w²)² + 4ζ²w² = 4ζ²(1 - ζ²): ‖G‖∞ = 1/(2ζ√(1 − ζ²)) = 2.0655911 for ζ = 1/4.
    let zeta: f64 = 0.25;
    let exact = 1.0 / (2.0 * zeta * (1.0 - zeta * zeta).sqrt());
    let run = common::solve("specs/first.lmi", &[], &[]);
    assert_eq!(run.exit_code(), 0);
    let g = run.outcome.solution.as_ref().unwrap().variables["g"].data[0];
    // The strict margin 1e-7 costs about that much, relatively.
    assert!((g - exact).abs() <= 1e-5 * exact, "g = {g}, exact {exact}");
}
