//! The reference design's true verdict (issue "Never a false verified").
//!
//! The paper's Section 5 data make the design problem infeasible; the hand derivation
//! is in `docs/gms/infeasibility.md`: with `ψ = Γ/Δ − b/m` and `κ = ι/π`, the SPR
//! equalities (26)-(27), the P- and v̄-rows of (25), the P-rows of the pole disk (45) and
//! the observer disk (42) together require
//! `(ψ − κ/m)(ψ + b/m − r) < r(b + κ)/m` with `κ < m·r_o − b`.
//! These tests evaluate that condition with numbers and check that `lmi` never reports
//! a verified design where it fails, whatever the weight Λ (which multiplies only the
//! u_z rows and so cannot change the feasible set).

mod common;

use common::{set, solve};

/// Section 5 of the paper (N = 1).
const M: f64 = 1.0;
const B: f64 = 0.4;
const GAMMA: f64 = 1e5;
const R_O: f64 = 20.0;

fn psi() -> f64 {
    GAMMA / GAMMA.sqrt() - B / M
}

/// The smallest value of `lhs − rhs` of condition (c) over the admissible κ
/// (κ < m·r_o − b; the left side decreases and the right side increases in κ, so the
/// supremum κ is the most permissive).
fn slack_of_condition(r: f64) -> (f64, f64) {
    let kappa = M * R_O - B;
    let lhs = (psi() - kappa / M) * (psi() + B / M - r);
    let rhs = r * (B + kappa) / M;
    (lhs, rhs)
}

#[test]
fn the_necessary_condition_fails_by_far_at_the_paper_data() {
    // Hand: ψ = √1e5 − 0.4 = 315.828; κ < 19.6; left ≥ 296.228·306.228 = 90 713,
    // right < 10·20 = 200.
    let (lhs, rhs) = slack_of_condition(10.0);
    assert!((psi() - 315.8277660168).abs() < 1e-9);
    assert!(lhs > 90_713.0 && lhs < 90_714.0, "{lhs}");
    assert!(rhs < 200.0 + 1e-9, "{rhs}");
    // Over r it excludes exactly r ≤ ψ − κ_max = 296.23 (m = 1: the condition reduces
    // to (ψ − κ)(ψ + b) ≥ r(ψ + b)).
    let boundary = psi() - (M * R_O - B);
    assert!((boundary - 296.2277660168).abs() < 1e-9);
    for r in [10.0, 100.0, 296.0] {
        let (l, h) = slack_of_condition(r);
        assert!(l >= h, "r = {r}: {l} < {h}");
    }
    let (l, h) = slack_of_condition(297.0);
    assert!(l < h);
}

/// `lmi solve` on the spec with overrides: never a verified design where the
/// condition fails; an infeasibility verdict (exit 3) only with a valid certificate.
fn assert_never_verified(params: &[lmi_dsl::ParamSource], what: &str) {
    let run = solve("specs/gms_servo.lmi", params, &[]);
    assert!(
        !run.outcome.verified(),
        "{what}: reported verified, but the problem is infeasible (docs/gms/infeasibility.md)"
    );
    let code = run.exit_code();
    assert!(code == 3 || code == 4, "{what}: exit code {code}");
    if code == 3 {
        assert!(
            run.outcome
                .certificate_check
                .as_ref()
                .is_some_and(|c| c.valid),
            "{what}: exit 3 without a valid certificate"
        );
    }
}

/// The paper's data, for every weight Λ (which multiplies only the u_z rows, so the
/// verdict must not depend on it): proved infeasible (exit 3) by an exact
/// certificate that does not rest on the margins, with a named conflict that contains
/// the pieces of the hand derivation: (25) `spr25`, (26)-(27) `spr2627`, the pole
/// disk (45) `pos_disk` and the observer disk (42) `obs_disk` (P~ > 0 is implied by
/// the pole disk, so `lyap` may or may not be kept by the deletion filter).
#[test]
fn the_paper_data_is_proved_infeasible_whatever_lambda() {
    let cases: [(&str, Vec<lmi_dsl::ParamSource>); 4] = [
        ("paper data", vec![]),
        ("Lambda = 1", vec![set("Lambda", "1")]),
        ("Lambda = 1e5", vec![set("Lambda", "1e5")]),
        ("Lambda = 1e10", vec![set("Lambda", "1e10")]),
    ];
    for (what, params) in cases {
        assert_never_verified(&params, what);
        let run = solve("specs/gms_servo.lmi", &params, &[]);
        assert_eq!(run.exit_code(), 3, "{what}");
        let c = run
            .outcome
            .certificate_check
            .as_ref()
            .expect("a certificate");
        assert_eq!(
            c.claim,
            lmi_solver::certificate::Claim::Infeasible,
            "{what}: {c:?}"
        );
        assert!(c.valid && !c.needs_margin, "{what}: {c:?}");
        let conflict =
            lmi::explain::conflict(run.compilation.problem.as_ref().unwrap(), &run.settings);
        assert!(conflict.confirmed, "{what}: {conflict:?}");
        for name in ["spr25", "spr2627", "obs_disk", "pos_disk"] {
            assert!(
                conflict.names.iter().any(|n| n == name),
                "{what}: `{name}` missing from {:?}",
                conflict.names
            );
        }
    }
}

#[test]
fn no_verified_design_where_the_condition_excludes_r() {
    for r in ["100", "250", "296"] {
        assert_never_verified(&[set("r", r)], &format!("r = {r}"));
    }
}

#[test]
fn the_spr_equalities_hold_exactly_at_any_reported_point() {
    // Whatever the solver returns for a feasible variant (r = 1000, where (c) excludes
    // nothing), the SPR equality `spr2627` is eliminated exactly: its exact residual at
    // the reported point is zero.
    let run = solve("specs/gms_servo.lmi", &[set("r", "1000")], &[]);
    let v = run.outcome.verification.as_ref().expect("a point");
    let spr = v
        .constraints
        .iter()
        .find(|c| c.name == "spr2627")
        .expect("spr2627 checked");
    assert_eq!(spr.verdict, lmi_solver::Verdict::Proved, "{spr:?}");
}

/// The feasible variant r = 400. The audit (issue 13) brackets the strict problem's
/// optimum with an independent design verified at 60 digits: J* ∈ [7177.169, 7184.263]
/// (κ ≈ 19.593). With the default options the reported design is verified, its
/// controller too, and J is within 0.1 % of the bracket, for Λ = 1e10 (the spec's) and
/// Λ = 1 (Λ multiplies only the u_z rows, so the optimum does not depend on it). A
/// verified J can never be below the bracket's lower end (a point with margins
/// satisfies the strict problem), whatever Λ: at Λ = 1e5 Clarabel stalls on every
/// form and the verified design is far above the bracket, so only that is asserted.
#[test]
fn r400_is_verified_within_the_audit_bracket() {
    let (lo, hi) = (7177.169, 7184.263);
    for lambda in ["1e10", "1", "1e5"] {
        let run = solve(
            "specs/gms_servo.lmi",
            &[set("r", "400"), set("Lambda", lambda)],
            &[],
        );
        assert!(
            run.outcome.verified(),
            "r = 400, Λ = {lambda}: not verified"
        );
        let j = common::objective(&run);
        assert!(
            j >= lo * (1.0 - 1e-9),
            "Λ = {lambda}: J = {j} below the independent lower bound {lo}"
        );
        if lambda != "1e5" {
            assert!(
                j <= hi * (1.0 + 1e-3),
                "Λ = {lambda}: J = {j} not within 0.1 % of [{lo}, {hi}]"
            );
        }
        assert!(
            run.controllers.verified(),
            "the r = 400 controller, Λ = {lambda}"
        );
    }
}
