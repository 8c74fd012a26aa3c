//! Telling the truth about hard LMIs (issue 4): a badly scaled spec that only the
//! rescaled solve verifies, rigorous proofs on the reported answer, and centring.

mod common;

use common::solve;
use lmi_solver::Verdict;

/// `specs/gms_servo.lmi` mixes stiffness 1e5, Λ = 1e10 and ε-sized blocks: its
/// compiled coefficients span 11 orders of magnitude (the `|A| range` of the
/// unscaled attempt). Handed to Clarabel as compiled, every attempt stops short
/// (AlmostSolved) at a point that violates constraints; the rescaled strategy returns
/// a point that verifies, and every LMI of it is proved for its exact numbers.
#[test]
fn gms_servo_verifies_only_when_rescaled() {
    let unscaled = solve("specs/gms_servo.lmi", &[], &["scaling=none"]);
    assert!(
        !unscaled.outcome.verified(),
        "the unscaled solve was expected to fail"
    );
    let ratio = unscaled.outcome.strategy.attempts[0].a_ratio;
    assert!(ratio > 1e10, "coefficient range {ratio:e}");

    let scaled = solve("specs/gms_servo.lmi", &[], &[]);
    assert!(scaled.outcome.verified());
    // The controller recovered from it is not confirmed in original coordinates: the
    // SPR equality (26)-(27) is off by O(1) of its terms at this point (the spec is
    // infeasible: /work/shared/truth/README.md) and the recovery error is above the
    // 1e-6 cap, so `controller verified: no` and exit code 4 (issue 13; this used to
    // pass with the vacuous tolerance 1e-7 cond(I - PQ)).
    assert!(!scaled.controllers.verified());
    assert_eq!(scaled.exit_code(), 4);
    let v = scaled.outcome.verification.as_ref().unwrap();
    for c in &v.constraints {
        let lmi = !matches!(c.evidence, lmi_solver::verify::Evidence::Equality { .. });
        if lmi {
            assert_eq!(c.verdict, Verdict::Proved, "{}: {:?}", c.name, c.proof);
        } else {
            // The SPR equalities (26)-(27): relative residual within eq_tol, not zero.
            assert!(c.verdict.holds(), "{}", c.name);
        }
    }
    // The attempt that is reported solved the rescaled problem.
    let chosen = scaled.outcome.strategy.chosen();
    assert_ne!(chosen.pass, lmi_solver::strategy::Pass::Unscaled);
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
