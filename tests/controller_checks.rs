//! The checks in original coordinates after controller recovery (`src/controller.rs`):
//! they check the statement that was solved, with a tolerance from the recovery error
//! (never a vacuous one), and every constraint gets a line.

mod common;

use common::{read, solve};
use lmi::controller::{CAP, Recovered, Verdict};
use lmi::pipeline::{self, RunFailure};

/// `K.X < 8*I` is not carried by the congruence of Eq. (35): the solved LMI is
/// [Q, I; I, P] < 8I, while its reading with the recovered Lyapunov matrix would be
/// P~ < 8I, a different (here false) statement. It must not be reported as holding in
/// original coordinates.
#[test]
fn xbound_is_not_checked_as_a_different_statement() {
    let run = solve("tests/data/truth/hinf_outfb_xbound.lmi", &[], &[]);
    assert!(run.outcome.verified());
    let c = &run.controllers;
    let xbound: Vec<_> = c
        .checks
        .iter()
        .filter(|k| k.constraint == "xbound")
        .collect();
    assert_eq!(xbound.len(), 1, "{xbound:?}");
    assert_eq!(xbound[0].verdict, Verdict::LmiOnly, "{:?}", xbound[0]);
    assert!(!xbound[0].holds);
    assert!(xbound[0].what.starts_with("no original-coordinate form"));
    // The LMI that was solved holds at the point (the independent audit in
    // /work/shared/truth found lambda_max([Q, I; I, P]) = 6.83 < 8) ...
    assert!(xbound[0].value > 0.0, "{:?}", xbound[0]);
    // ... while P~ < 8I, what the old check evaluated, is false (the audit, by exact
    // and 60-digit re-evaluation: lambda_max(P~) = 11.58).
    let Some(Ok(Recovered::OutputFeedback { p_tilde, .. })) =
        c.synths.first().map(|s| s.recovered.as_ref())
    else {
        panic!("no outfb controller")
    };
    let eigs = lmi_solver::systems::eigenvalues(p_tilde).unwrap();
    let lmax = eigs.iter().map(|e| e.0).fold(f64::NEG_INFINITY, f64::max);
    assert!(lmax > 8.0, "lambda_max(P~) = {lmax}");
    // The constraints the congruence does carry are checked, with a tolerance within
    // the cap (or reported unconfirmable).
    for name in ["lyap", "perf"] {
        assert!(
            c.checks.iter().any(|k| k.constraint == name
                && k.what.contains("in original coordinates")
                && (k.bound <= CAP || k.verdict == Verdict::CannotConfirm)),
            "{name}: {:?}",
            c.checks
        );
    }
}

/// No check in original coordinates of the reference H∞ design passes with a
/// tolerance above the cap (the old one was 1e-7 cond(I - PQ) = 16.6).
#[test]
fn hinf_outfb_tolerances_are_capped() {
    let run = solve("specs/hinf_outfb.lmi", &[], &[]);
    for k in &run.controllers.checks {
        if k.what.contains("inequality in original coordinates") && k.holds {
            assert!(k.bound <= CAP, "{k:?}");
        }
    }
    let lyap = run
        .controllers
        .checks
        .iter()
        .find(|k| k.constraint == "lyap")
        .expect("lyap is checked");
    // P~ > 0 with a clear margin (min eig P~ / max |P~| = 0.0148 at the reference
    // point, far above its tolerance).
    assert_eq!(lyap.verdict, Verdict::Holds, "{lyap:?}");
}

/// Every constraint gets a line: a second `h2_gram` makes the pairing with `h2_lyap`
/// ambiguous, which is said, not silently dropped.
#[test]
fn every_constraint_gets_a_line() {
    let rel = "specs/h2_outfb.lmi";
    let text = read(rel) + "\nlmi gram2: h2_gram(K.X, K.B(B1, D21), Z) > 0;\n";
    let run = match pipeline::solve_text(rel, &text, &[], &[]) {
        Ok(r) => r,
        Err(RunFailure::Input(c)) => panic!("{:?}", c.diagnostics),
        Err(_) => panic!("solve failed"),
    };
    let c = &run.controllers;
    for name in ["lyap", "gram", "gram2", "proper"] {
        assert!(
            c.checks.iter().any(|k| k.constraint == name),
            "`{name}` has no line: {:?}",
            c.checks
        );
    }
    let h2 = c
        .checks
        .iter()
        .find(|k| k.what == "closed-loop H2 norm" && k.constraint == "lyap")
        .expect("an H2 line for lyap");
    assert_eq!(h2.verdict, Verdict::Unchecked);
    assert!(h2.method.contains("ambiguous"), "{h2:?}");
}
