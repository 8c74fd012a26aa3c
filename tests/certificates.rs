//! Infeasibility is claimed only from an exactly checked certificate (issue 13):
//! feasible problems that the solver calls infeasible are never reported as proved
//! (exit code 3, conflicts, bisection ends), genuinely infeasible ones are. The specs
//! live in `tests/data/certificates/`, each with its hand derivation.

mod common;
use common::*;

use lmi_solver::certificate::Claim;
use lmi_solver::solve::StatusClass;

const DIR: &str = "tests/data/certificates";

fn spec(name: &str) -> String {
    format!("{DIR}/{name}")
}

fn claim(run: &lmi::pipeline::Run) -> Option<Claim> {
    run.outcome.certificate_check.as_ref().map(|c| c.claim)
}

fn json(run: &lmi::pipeline::Run) -> serde_json::Value {
    serde_json::to_value(lmi::report::Report::new(run, None)).unwrap()
}

/// The strict oscillator spec is feasible (Lyapunov): solved, or at worst not proved
/// infeasible, under every scaling and margin tried.
#[test]
fn damped_oscillator_is_never_infeasible() {
    for opts in [
        &[][..],
        &["scaling=none"][..],
        &["margin=1e-3"][..],
        &["margin=1e-9"][..],
    ] {
        let run = solve(&spec("oscillator_lyapunov.lmi"), &[], opts);
        assert_ne!(run.exit_code(), 3, "{opts:?}");
        assert!(!run.outcome.infeasible_proved(), "{opts:?}");
        assert_ne!(json(&run)["status"], "infeasible", "{opts:?}");
    }
}

/// The normalised oscillator spec: the solver says infeasible, and its certificate
/// shows only a radius, which must be a true bound (≤ 5e8, see the spec).
#[test]
fn normalised_oscillator_gets_a_radius_not_a_proof() {
    for opts in [&[][..], &["scaling=none"][..]] {
        let run = solve(&spec("oscillator_lyapunov_normalised.lmi"), &[], opts);
        assert_eq!(run.exit_code(), 4, "{opts:?}");
        if run.outcome.status().class() == StatusClass::Infeasible {
            let c = run.outcome.certificate_check.as_ref().unwrap();
            assert_eq!(c.claim, Claim::NoPointWithin, "{c:?}");
            assert!(!c.valid);
            assert!(c.radius > 0.0 && c.radius <= 5e8, "radius {}", c.radius);
            let v = json(&run);
            assert_eq!(v["status"], "no_point_within");
            assert_eq!(v["solver"]["certificate"]["claim"], "no_point_within");
            assert_eq!(v["solver"]["certificate"]["verified"], false);
        } else {
            assert!(run.outcome.verified(), "{opts:?}");
        }
    }
    // No conflict is named and the bisection does not use the end as infeasible.
    let run = solve(&spec("oscillator_lyapunov_normalised.lmi"), &[], &[]);
    let c = lmi::explain::conflict(run.compilation.problem.as_ref().unwrap(), &run.settings);
    assert!(!c.confirmed && c.names.is_empty(), "{c:?}");
    let text = read(&spec("oscillator_lyapunov_normalised.lmi"));
    let b = lmi::bisect::bisect(&lmi::bisect::BisectRequest {
        model: &lmi_dsl::Model::parse("osc.lmi", &text),
        params: &[],
        param: "zeta",
        lo: 1e-9,
        hi: 0.5,
        tol: 1e-3,
        options: &[],
        explain: true,
        boundary: Default::default(),
    })
    .unwrap();
    assert!(
        b.bracket.is_none() && b.conflict.is_none(),
        "{:?}",
        b.bracket
    );
    assert!(b.stopped.is_some());
    let (code, stdout, _) = lmi(&["solve", &spec("oscillator_lyapunov_normalised.lmi")]);
    assert_eq!(code, 4, "{stdout}");
    assert!(!stdout.contains("conflicting constraints"), "{stdout}");
}

/// 1e-110·x ≥ 1 (feasible at x = 1e110): the certificate z = 1 excludes only
/// |x| < 1e110, which is what is reported, with exit code 4.
#[test]
fn tiny_coefficient_is_not_infeasible() {
    let run = solve(&spec("tiny_coefficient.lmi"), &[], &[]);
    assert_ne!(run.exit_code(), 3);
    if run.outcome.status().class() == StatusClass::Infeasible {
        let c = run.outcome.certificate_check.as_ref().unwrap();
        assert_eq!(c.claim, Claim::NoPointWithin, "{c:?}");
        // A true bound: x = 1e110 is feasible.
        assert!(c.radius <= 1e110 && c.radius > 1e100, "radius {}", c.radius);
        assert_eq!(json(&run)["status"], "no_point_within");
        let (code, stdout, _) = lmi(&["solve", &spec("tiny_coefficient.lmi"), "--verbose"]);
        assert_eq!(code, 4);
        assert!(stdout.contains(": not verified\n"), "{stdout}");
        assert!(stdout.contains("status: no_point_within"), "{stdout}");
        assert!(
            stdout.contains("no feasible point with |x|_inf < 1e110"),
            "{stdout}"
        );
        assert!(!stdout.contains("conflicting constraints"), "{stdout}");
    }
}

/// x ≥ 1, x ≤ 0 (see the spec): an exact certificate, exit code 3, the conflict.
#[test]
fn infeasible_lp_is_proved() {
    let run = solve(&spec("infeasible_lp.lmi"), &[], &[]);
    assert_eq!(claim(&run), Some(Claim::Infeasible));
    assert_eq!(run.exit_code(), 3);
    let c = run.outcome.certificate_check.as_ref().unwrap();
    assert!(c.valid && !c.needs_margin && c.exact.as_ref().unwrap().proved);
    let v = json(&run);
    assert_eq!(v["status"], "infeasible");
    assert_eq!(v["solver"]["certificate"]["claim"], "infeasible");
    assert_eq!(v["solver"]["certificate"]["verified"], true);
    let c = lmi::explain::conflict(run.compilation.problem.as_ref().unwrap(), &run.settings);
    assert_eq!(c.names, vec!["lo", "hi"]);
}

/// [x, 1; 1, −x] ⪰ 0 (see the spec): an exact certificate, exit code 3.
#[test]
fn infeasible_2x2_lmi_is_proved() {
    let run = solve(&spec("infeasible_2x2.lmi"), &[], &[]);
    assert_eq!(claim(&run), Some(Claim::Infeasible));
    assert_eq!(run.exit_code(), 3);
    let (code, stdout, _) = lmi(&["solve", &spec("infeasible_2x2.lmi"), "--verbose"]);
    assert_eq!(code, 3);
    assert!(stdout.contains(": infeasible — certified\n"), "{stdout}");
    assert!(stdout.contains("status: infeasible"), "{stdout}");
    assert!(
        stdout.contains("infeasibility proved (exact certificate)"),
        "{stdout}"
    );
}

/// A'P + PA < 0, P > 0 with an unstable A (see the spec): every certificate is
/// singular and the constants are zero, so the proof needs the face of the dual cone
/// and the strict alternative (b'w = 0 with a nonzero strict block). Exit code 3, for
/// every margin: the conclusion does not rest on the margin terms.
#[test]
fn singular_homogeneous_certificate_is_proved() {
    for opts in [&[][..], &["margin=1e-9"][..], &["scaling=none"][..]] {
        let run = solve(&spec("unstable_lyapunov.lmi"), &[], opts);
        assert_eq!(claim(&run), Some(Claim::Infeasible), "{opts:?}");
        assert_eq!(run.exit_code(), 3, "{opts:?}");
        let c = run.outcome.certificate_check.as_ref().unwrap();
        assert!(c.valid && !c.needs_margin, "{c:?}");
        let note = &c.exact.as_ref().unwrap().note;
        assert!(note.contains("face of the dual cone"), "{note}");
    }
    let run = solve(&spec("unstable_lyapunov.lmi"), &[], &[]);
    let c = lmi::explain::conflict(run.compilation.problem.as_ref().unwrap(), &run.settings);
    assert_eq!(c.names, vec!["lyap", "pos"], "{c:?}");
}
