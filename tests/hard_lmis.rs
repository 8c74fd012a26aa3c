//! Telling the truth about hard LMIs (issue 4): a badly scaled spec that only the
//! rescaled solve verifies, rigorous proofs on the reported answer, and centring.

mod common;

use common::solve;
use lmi_solver::Verdict;
use lmi_solver::strategy::Pass;

/// `specs/gms_servo.lmi` mixes stiffness 1e5, Λ = 1e10 and the SPR equalities
/// (26)-(27), whose terms span ten orders of magnitude. At the feasible variant r = 2000
/// (the paper's data are infeasible: docs/gms/infeasibility.md) the default pipeline,
/// which eliminates the equalities exactly and rescales, returns a point where every
/// LMI is proved for its exact numbers and the equalities hold exactly; handing the
/// equalities to the solver (`eliminate=false`) leaves them off by ~4e-5 of their terms,
/// and the unscaled solve stops short: neither verifies.
#[test]
fn gms_servo_verifies_only_with_exact_elimination_and_rescaling() {
    let r = [common::set("r", "2000")];
    // No direct solve of the problem verifies; a verified point, if any, comes only
    // from the margin problem or the objective bisection, which claim no optimality.
    let direct_verified = |run: &lmi::pipeline::Run| {
        run.outcome
            .strategy
            .attempts
            .iter()
            .filter(|a| !matches!(a.pass, Pass::Margin | Pass::Bisection))
            .any(|a| a.verified)
    };
    let kept = solve("specs/gms_servo.lmi", &r, &["eliminate=false"]);
    assert!(
        !direct_verified(&kept),
        "the solve with equalities was expected to fail"
    );
    if kept.outcome.verified() {
        let chosen = kept.outcome.strategy.chosen();
        assert!(matches!(chosen.pass, Pass::Margin | Pass::Bisection) && !chosen.optimal());
    }
    let ratio = kept.outcome.strategy.compiled_ranges.a_ratio();
    assert!(ratio > 1e10, "coefficient range {ratio:e}");
    let unscaled = solve("specs/gms_servo.lmi", &r, &["scaling=none"]);
    assert!(
        !direct_verified(&unscaled),
        "the unscaled solve was expected to fail"
    );
    // Elimination removes the 1e10 weights from the solver's data.
    assert!(unscaled.outcome.strategy.compiled_ranges.a_ratio() < 1e9);

    let scaled = solve("specs/gms_servo.lmi", &r, &[]);
    assert!(scaled.outcome.verified());
    let v = scaled.outcome.verification.as_ref().unwrap();
    for c in &v.constraints {
        // Proved with the margin, or (within tolerance of the margin) the strict
        // inequality itself proved positive definite without it.
        let definite_without_margin = matches!(
            &c.proof,
            Some(lmi_solver::verify::Proof::Lmi { definite: Some(d), .. }) if d.definite()
        );
        assert!(
            c.verdict == Verdict::Proved
                || (c.verdict == Verdict::HoldsWithinTol && definite_without_margin),
            "{}: {:?} {:?}",
            c.name,
            c.verdict,
            c.proof
        );
    }
    assert_eq!(
        v.constraints
            .iter()
            .find(|c| c.name == "spr2627")
            .unwrap()
            .verdict,
        Verdict::Proved,
        "the SPR equalities hold exactly"
    );
    // The attempt that is reported solved the rescaled problem.
    let chosen = scaled.outcome.strategy.chosen();
    assert_ne!(chosen.pass, Pass::Unscaled);
}

/// `specs/statefb_decay_hinf.lmi` (double integrator, w₁ enters with u, z = (x₁, u)).
/// By hand: for any stabilising static K, at DC x₁' = x₂ = 0 and x₂' = w₁ + u = 0,
/// so u = −w₁ and the DC gain from w₁ to z₂ = u is 1: ‖T‖∞ ≥ 1. With K = −k[1, 2√k]
/// … the norm tends to 1 as k → ∞ (x is driven to zero, u → −w₁), so γ = 1 is an
/// infimum that no finite gain attains: the plain optimum recovers |K| ~ 1e6.
/// Centring within 1 % returns a design whose controller verifies in original
/// coordinates (independent H∞ norm below its bound, poles left of −α).
#[test]
fn centring_returns_a_well_conditioned_design() {
    let plain = solve("specs/statefb_decay_hinf.lmi", &[], &["centre=0"]);
    let opt = common::objective(&plain);
    assert!((opt - 1.0).abs() < 1e-5, "optimum {opt}");

    let run = solve("specs/statefb_decay_hinf.lmi", &[], &["centre=1e-2"]);
    let c = run.outcome.strategy.centring.clone().expect("centring ran");
    assert!(c.adopted, "{c:?}");
    assert!((c.optimum - opt).abs() < 1e-6);
    assert!(c.objective <= c.optimum * (1.0 + 1e-2) + 1e-9);
    assert!(c.margin_gain > 0.0);
    assert!(run.controllers.verified(), "controller checks failed");
    assert_eq!(run.exit_code(), 0);
}

/// `specs/h2_statefb.lmi`: H2 state feedback in X-form. By hand (the spec's header):
/// the Riccati equation −2X − X² + 1 = 0 gives X = √2 − 1, the optimal gain
/// K = −B2ᵀX = 1 − √2 and ‖G‖₂² = B1ᵀXB1 = √2 − 1, the least tr(Z).
#[test]
fn h2_state_feedback_in_x_form_reaches_the_riccati_optimum() {
    let run = solve("specs/h2_statefb.lmi", &[], &[]);
    assert_eq!(run.exit_code(), 0);
    let exact = std::f64::consts::SQRT_2 - 1.0;
    let opt = common::objective(&run);
    assert!(
        (opt - exact).abs() <= 1e-6 * exact,
        "tr Z = {opt}, exact {exact}"
    );
    let k = match &run.controllers.synths[0].recovered {
        Ok(lmi::controller::Recovered::StateFeedback { k, .. }) => k.get(0, 0),
        other => panic!("{other:?}"),
    };
    assert!(
        (k + exact).abs() <= 1e-3 * exact,
        "K = {k}, exact {}",
        -exact
    );
}
