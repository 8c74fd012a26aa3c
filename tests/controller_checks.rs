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
    let eigs = lmi_control::systems::eigenvalues(p_tilde).unwrap();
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

/// The analysis of a fixed controller (`lmi_dsl::analysis_problem`, solved like a
/// spec) proves what holds and never what does not. By hand, for the double
/// integrator A = [0, 1; 0, 0], B = [0; 1] and u = K x:
/// - K = [−1, −2]: A + BK = [0, 1; −1, −2] has the double eigenvalue −1, so a Y > 0
///   with (A + BK)Y + Y(A + BK)' < 0 exists (Lyapunov): verified;
/// - K = [1, 0]: A + BK = [0, 1; 1, 0] has the eigenvalue +1 (eigenvector [1; 1]), so
///   no such Y exists: never verified, and proved infeasible.
#[test]
fn the_analysis_proves_a_stabilising_controller_and_rejects_a_destabilising_one() {
    let text = "param A = [0, 1; 0, 0];\nparam B = [0; 1];\n\
                synth K: statefb(A, B) vars (Y, W);\n\
                lmi pos: K.X > 0;\nlmi stab: K.A + K.A' < 0;\n";
    let analyse = |k: [f64; 2]| {
        let values = vec![lmi_dsl::SynthValues {
            name: "K".into(),
            values: vec![
                (
                    "K".into(),
                    lmi_dsl::affine::Mat {
                        rows: 1,
                        cols: 2,
                        data: k.to_vec(),
                    },
                ),
                (
                    "Y".into(),
                    lmi_dsl::affine::Mat {
                        rows: 2,
                        cols: 2,
                        data: vec![1.0, 0.0, 0.0, 1.0],
                    },
                ),
            ],
        }];
        // Y (3 scalars) and W (2): their values do not enter the analysis.
        let x = [0.0; 5];
        let (p, missing) =
            lmi_dsl::analysis_problem("an.lmi", text, &[], &x, &values).expect("a reading");
        assert!(missing.is_empty(), "{missing:?}");
        assert_eq!(p.constraints.len(), 2);
        lmi_solver::run(&p, &lmi_solver::SolverSettings::default()).expect("a run")
    };
    let good = analyse([-1.0, -2.0]);
    assert!(
        good.verified(),
        "K = [-1, -2] stabilises the double integrator"
    );
    let bad = analyse([1.0, 0.0]);
    assert!(!bad.verified(), "K = [1, 0] is destabilising");
    assert_eq!(lmi_solver::exit_code(&bad), 3, "proved infeasible");
}

/// The reference design's feasible variant r = 2000: the readings with the recovered
/// Lyapunov matrix cannot be confirmed (cond(I − PQ) ≈ 1e9), but the analysis proves
/// every constraint for the recovered controller with a fresh Lyapunov matrix, the
/// SPR equality (26)-(27) exactly (eliminated), so the controller is verified.
/// (Independently: the positive-real property of its loop Σ_L on a frequency grid is
/// checked in numpy from the JSON report, see the issue 13 note.)
#[test]
fn the_gms_variant_controller_is_verified_by_the_analysis() {
    let run = solve("specs/gms_servo.lmi", &[common::set("r", "2000")], &[]);
    assert!(run.outcome.verified());
    let a = run.controllers.analysis.as_ref().expect("an analysis");
    assert!(a.verified, "{a:?}");
    assert!(a.missing.is_empty(), "{a:?}");
    for name in ["spr25", "spr2627", "pos_disk", "pos_hinf", "obs_disk"] {
        assert!(a.constraints.iter().any(|c| c == name), "{name}: {a:?}");
    }
    assert!(run.controllers.verified());
    assert!(
        !run.controllers
            .checks
            .iter()
            .any(|c| c.verdict == Verdict::Fails),
        "no check fails"
    );
}
