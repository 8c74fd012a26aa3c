//! Solve tests whose compiled problems have only Zero/Nonneg cones (linear programs),
//! each followed by the verification of its solution. Reference values are derived
//! by hand in the comments.

use lmi_dsl::ir::{LmiProblem, Relation};
use lmi_ir::builder::{Builder, k, lin, v};
use lmi_solver::report::SolveSection;
use lmi_solver::solve::{Certificate, StatusClass};
use lmi_solver::verify::Evidence;
use lmi_solver::{Outcome, SolverSettings, Status, exit_code, report_text, run};

/// The solve section as JSON, with the status and `verified` of the solve alone (the
/// driver's report flattens the same section under its own verdict).
fn report_json(p: &lmi_dsl::ir::LmiProblem, o: &Outcome) -> serde_json::Value {
    let mut v = serde_json::to_value(SolveSection::new(p, o)).unwrap();
    v["status"] = serde_json::to_value(lmi_solver::report::status_of(o)).unwrap();
    v["verified"] = o.verified().into();
    v
}

fn solve(p: &LmiProblem) -> Outcome {
    let s = SolverSettings::from_options(&p.options).unwrap();
    run(p, &s).unwrap()
}

fn assert_close(got: f64, want: f64, tol: f64, what: &str) {
    assert!(
        (got - want).abs() <= tol * (1.0 + want.abs()),
        "{what}: got {got}, want {want}"
    );
}

#[test]
fn infeasible_pair_of_scalar_lmis() {
    // x ≥ 1 and x ≤ 0 (as 1x1 LMIs) cannot both hold.
    let mut b = Builder::new("pair.lmi");
    let x = b.scalar("x", 1);
    b.psd("low", 2, vec![vec![lin(-1.0, &[(x, 1.0)])]]);
    b.nsd("high", 3, vec![vec![v(x, 1.0)]]);
    b.minimize(v(x, 1.0), 4);
    let p = b.build();
    let o = solve(&p);
    assert_eq!(o.status(), Status::Infeasible);
    assert!(o.solution.is_none() && o.verification.is_none());
    assert_eq!(exit_code(&o), 3);
    // A Farkas certificate: bᵀz < 0.
    match o.raw.certificate {
        Some(Certificate::PrimalInfeasible { b_dot_z }) => assert!(b_dot_z < 0.0),
        other => panic!("expected a primal infeasibility certificate, got {other:?}"),
    }
    // The certificate needs both constraints: rows low s = −1 + x, high s = −x, so
    // z = (1, 1) gives Aᵀz = −1 + 1 = 0 and bᵀz = −1: valid, no margin involved.
    let chk = o.certificate_check.as_ref().unwrap();
    assert!(chk.valid && chk.primal && !chk.needs_margin, "{chk:?}");
    assert!(chk.radius >= 1e6);
    let text = report_text(&p, &o);
    assert!(text.contains("status: infeasible"), "{text}");
    assert!(text.contains("`low`") && text.contains("`high`"), "{text}");
    let json: serde_json::Value = report_json(&p, &o);
    assert_eq!(json["status"], "infeasible");
    assert_eq!(json["verified"], false);
    assert_eq!(json["objective"], serde_json::Value::Null);
    assert_eq!(json["constraints"][0]["holds"], serde_json::Value::Null);
    assert_eq!(json["solver"]["certificate"]["kind"], "primal_infeasible");
    assert_eq!(json["solver"]["certificate"]["verified"], true);
}

#[test]
fn infeasibility_that_rests_on_the_margin_is_flagged() {
    // x > 0 and x ≤ 1e-12: compiled as x ≥ μ = 1e-6 and x ≤ 1e-12, infeasible; the
    // strict problem is feasible (x = 5e-13, by hand), so the certificate z = (1, 1)
    // (bᵀz = 1e-12 − μ < 0) rests on the margin: exit code 4, not 3.
    let mut b = Builder::new("strictpair.lmi");
    let x = b.scalar("x", 1);
    b.constraint("pos", 2, Relation::Psd, true, vec![vec![v(x, 1.0)]]);
    b.psd("le", 3, vec![vec![lin(1e-12, &[(x, -1.0)])]]);
    let p = b.build();
    let o = solve(&p);
    assert_eq!(o.status().class(), StatusClass::Infeasible);
    let chk = o.certificate_check.as_ref().unwrap();
    assert_eq!(
        chk.claim,
        lmi_solver::certificate::Claim::InfeasibleWithMargin,
        "{chk:?}"
    );
    assert!(!chk.valid && chk.needs_margin, "{chk:?}");
    assert_eq!(exit_code(&o), 4);
    let text = report_text(&p, &o);
    assert!(text.contains("relies on the strict margins"), "{text}");
    assert!(text.contains("status: infeasible_with_margin"), "{text}");
}

#[test]
fn a_strict_conflict_with_zero_constants_is_proved() {
    // x > 0 and x ≤ 0 contradict each other for every margin (by hand). The only
    // certificate, z = (1, 1), has bᵀz = 0 without the margin term and a nonzero
    // multiplier on the strict row: the strict alternative, exit code 3.
    let mut b = Builder::new("strictpair.lmi");
    let x = b.scalar("x", 1);
    b.constraint("pos", 2, Relation::Psd, true, vec![vec![v(x, 1.0)]]);
    b.nsd("neg", 3, vec![vec![v(x, 1.0)]]);
    let p = b.build();
    let o = solve(&p);
    let chk = o.certificate_check.as_ref().unwrap();
    assert_eq!(
        chk.claim,
        lmi_solver::certificate::Claim::Infeasible,
        "{chk:?}"
    );
    assert!(chk.valid && !chk.needs_margin, "{chk:?}");
    assert_eq!(exit_code(&o), 3);
}

#[test]
fn equality_constrained_lp() {
    // minimize x + y s.t. x + 2y == 4, x ≥ 0, y ≥ 0. On the line, x = 4 − 2y and the
    // objective is 4 − y, smallest for the largest feasible y = 2 (x = 0):
    // (x, y) = (0, 2), objective 2.
    let mut b = Builder::new("eq.lmi");
    let x = b.scalar("x", 1);
    let y = b.scalar("y", 1);
    b.eq("line", 2, vec![vec![lin(-4.0, &[(x, 1.0), (y, 2.0)])]]);
    b.psd("xpos", 3, vec![vec![v(x, 1.0)]]);
    b.psd("ypos", 4, vec![vec![v(y, 1.0)]]);
    b.minimize(lin(0.0, &[(x, 1.0), (y, 1.0)]), 5);
    let p = b.build();
    let o = solve(&p);
    assert_eq!(o.status(), Status::Solved);
    let sol = o.solution.as_ref().unwrap();
    assert_close(sol.variables["x"].data[0], 0.0, 1e-7, "x");
    assert_close(sol.variables["y"].data[0], 2.0, 1e-7, "y");
    assert_close(sol.objective.unwrap(), 2.0, 1e-7, "objective");
    let ver = o.verification.as_ref().unwrap();
    assert!(ver.verified, "{ver:?}");
    match &ver.constraints[0].evidence {
        Evidence::Equality { max_rel, .. } => assert!(*max_rel <= 1e-7),
        e => panic!("{e:?}"),
    }
    assert_eq!(exit_code(&o), 0);
    // The equality's multiplier. Rows: line s = −4 + x + 2y (b = −4, A = (−1, −2)),
    // xpos s = x, ypos s = y; stationarity q + Aᵀz = 0 reads 1 − z − z_x = 0 and
    // 1 − 2z − z_y = 0; y = 2 > 0 makes z_y = 0, so z = 1/2 (and z_x = 1/2 ≥ 0).
    assert_close(sol.duals[0].matrix.data[0], 0.5, 1e-6, "dual of line");
    assert_close(sol.duals[1].matrix.data[0], 0.5, 1e-6, "dual of xpos");
    let json: serde_json::Value = report_json(&p, &o);
    assert_eq!(json["status"], "solved");
    assert_eq!(json["verified"], true);
    assert_eq!(json["constraints"][0]["name"], "line");
    assert_eq!(json["constraints"][0]["line"], 2);
    assert!(json["constraints"][0]["residual"].is_number());
    assert!(json["constraints"][0].get("min_eig").is_none());
    assert!(json["constraints"][1]["min_eig"].is_number());
    let y_json = json["variables"]["y"].as_f64().unwrap();
    assert_close(y_json, 2.0, 1e-7, "json y");
}

#[test]
fn unbounded_lp() {
    // minimize x s.t. x ≤ 0: x → −∞.
    let mut b = Builder::new("unb.lmi");
    let x = b.scalar("x", 1);
    b.nsd("neg", 2, vec![vec![v(x, 1.0)]]);
    b.minimize(v(x, 1.0), 3);
    let p = b.build();
    let o = solve(&p);
    assert_eq!(o.status(), Status::Unbounded);
    assert_eq!(o.status().class(), StatusClass::Unbounded);
    match o.raw.certificate {
        Some(Certificate::DualInfeasible { q_dot_x }) => assert!(q_dot_x < 0.0),
        other => panic!("{other:?}"),
    }
    // The ray x = −1 (qᵀx = −1): the row of `neg` is s = −x (A = 1), and
    // −A·(−1) = 1 ≥ 0, so the ray stays in the cone. Without a verified feasible
    // point it is not a certificate of unboundedness: never `valid`.
    let chk = o.certificate_check.as_ref().unwrap();
    assert_eq!(chk.claim, lmi_solver::certificate::Claim::Ray, "{chk:?}");
    assert!(!chk.valid);
    assert_eq!(exit_code(&o), 4);
    let json: serde_json::Value = report_json(&p, &o);
    assert_eq!(json["status"], "unbounded");
}

#[test]
fn strict_scalar_margin_is_relative() {
    // minimize x s.t. 1e10·x > 0 with margin 1e-3. With D = (1e10) the constraint is
    // 1e10·x ≥ 1e-3·1e10, i.e. x ≥ 1e-3, so x* = 1e-3 (an absolute margin would give
    // 1e-13). Without strictness x* = 0.
    let build = |strict: bool| {
        let mut b = Builder::new("strict.lmi");
        let x = b.scalar("x", 1);
        b.constraint("pos", 2, Relation::Psd, strict, vec![vec![v(x, 1e10)]]);
        b.option_num("margin", 1e-3, 3);
        b.minimize(v(x, 1.0), 4);
        b.build()
    };
    let p = build(true);
    let o = solve(&p);
    assert_eq!(o.status(), Status::Solved);
    let x = o.solution.as_ref().unwrap().x[0];
    assert_close(x, 1e-3, 1e-7, "x with margin");
    let ver = o.verification.as_ref().unwrap();
    assert!(ver.verified, "{ver:?}");
    match &ver.constraints[0].evidence {
        Evidence::Lmi {
            min_eig, margin, ..
        } => {
            // Scaled eigenvalue 1e10·x / 1e10 = x.
            assert_close(*min_eig, 1e-3, 1e-7, "scaled min eig");
            assert_eq!(*margin, Some(1e-3));
        }
        e => panic!("{e:?}"),
    }
    // The margin in the design's units (d = 1e10·1e-3 = 1e7) would give x = 1e-6, whose
    // own entry (1e4) is a thousandth of that d: D would chase its own scale, so the
    // re-solve is tried and not used (`lmi_solver::run`).
    let (first, _) = o.strategy.remargin.expect("a re-solve was tried");
    assert!(o.strategy.chosen < first, "{:?}", o.strategy);
    let p = build(false);
    let o = solve(&p);
    assert!(o.solution.as_ref().unwrap().x[0].abs() < 1e-8);
}

#[test]
fn reduction_turns_spr_into_an_lp() {
    // minimize a s.t. spr: [[−a, b], [b, 0]] ⪯ 0 and a + b ≥ 1.
    // spr forces b = 0 (zero diagonal entry) and a ≥ 0, so a ≥ 1 − b = 1:
    // (a, b) = (1, 0), objective 1. After reduction no PSD cone is left.
    let mut bl = Builder::new("spr.lmi");
    let a = bl.scalar("a", 1);
    let b = bl.scalar("b", 1);
    bl.nsd(
        "spr",
        2,
        vec![vec![v(a, -1.0), v(b, 1.0)], vec![v(b, 1.0), k(0.0)]],
    );
    bl.psd("sum", 3, vec![vec![lin(-1.0, &[(a, 1.0), (b, 1.0)])]]);
    bl.minimize(v(a, 1.0), 4);
    let p = bl.build();
    let o = solve(&p);
    assert!(o.compiled.reduction_applied);
    assert!(
        o.compiled
            .conic
            .cones
            .iter()
            .all(|c| !matches!(c, lmi_solver::conic::Cone::Psd(_)))
    );
    assert_eq!(o.status(), Status::Solved);
    let sol = o.solution.as_ref().unwrap();
    assert_close(sol.variables["a"].data[0], 1.0, 1e-7, "a");
    assert_close(sol.variables["b"].data[0], 0.0, 1e-7, "b");
    // Verification runs on the ORIGINAL 2x2 spr: −M = [[1, −b], [−b, 0]] has
    // λ_min ≈ −b² ≥ −tol.
    let ver = o.verification.as_ref().unwrap();
    assert!(ver.verified, "{ver:?}");
    assert_eq!(ver.constraints[0].name, "spr");
    let text = report_text(&p, &o);
    assert!(text.contains("reduction applied to `spr`"), "{text}");
}

#[test]
fn wrong_point_is_caught_by_verification() {
    // The verifier is independent of the solver: feed it a point that violates the
    // equality x + 2y = 4 by 1 at (1, 1): residual 1 + 2 − 4 = −1, term scale
    // |−4| + 1 + 2 = 7, relative 1/7.
    let mut b = Builder::new("eq.lmi");
    let x = b.scalar("x", 1);
    let y = b.scalar("y", 1);
    b.eq("line", 2, vec![vec![lin(-4.0, &[(x, 1.0), (y, 2.0)])]]);
    b.psd("xpos", 3, vec![vec![v(x, 1.0)]]);
    let p = b.build();
    let ver = lmi_solver::verify(&p, &[1.0, 1.0], &SolverSettings::default(), None);
    assert!(!ver.verified);
    match ver.constraints[0].verdict {
        lmi_solver::Verdict::Violated { by } => assert_close(by, 1.0 / 7.0, 1e-12, "by"),
        other => panic!("{other:?}"),
    }
    assert_eq!(ver.constraints[1].verdict, lmi_solver::Verdict::Holds);
}

#[test]
fn text_report_and_exit_codes() {
    // The equality LP of `equality_constrained_lp`: (x, y) = (0, 2), objective 2.
    let mut b = Builder::new("eq.lmi");
    let x = b.scalar("x", 1);
    let y = b.scalar("y", 1);
    b.eq("line", 2, vec![vec![lin(-4.0, &[(x, 1.0), (y, 2.0)])]]);
    b.psd("xpos", 3, vec![vec![v(x, 1.0)]]);
    b.psd("ypos", 4, vec![vec![v(y, 1.0)]]);
    b.minimize(lin(0.0, &[(x, 1.0), (y, 1.0)]), 5);
    let p = b.build();
    let mut o = solve(&p);
    let text = report_text(&p, &o);
    assert!(
        text.starts_with("file: eq.lmi\nstatus: solved (solver status Solved"),
        "{text}"
    );
    assert!(text.contains("\nverified: yes\n"), "{text}");
    assert!(text.contains("objective: minimize 2"), "{text}");
    for name in ["line", "xpos", "ypos"] {
        assert!(text.contains(&format!("  {name:<16} line ")), "{text}");
    }
    assert!(text.contains("\nvariables:\n  x = "), "{text}");
    assert_eq!(exit_code(&o), 0);
    // Solved but not verified (a tampered point) must map to exit code 4.
    let bad = vec![1.0, 1.0];
    o.verification = Some(lmi_solver::verify(
        &p,
        &bad,
        &SolverSettings::default(),
        Some(2.0),
    ));
    assert_eq!(exit_code(&o), 4);
    assert!(report_text(&p, &o).contains("verified: no (a constraint is violated)"));
}

#[test]
fn degenerate_problems_do_not_fail() {
    // No constraints and no objective: any x is a solution (the solver returns 0).
    let mut b = Builder::new("empty.lmi");
    b.scalar("x", 1);
    let p = b.build();
    let o = solve(&p);
    assert_eq!(o.status().class(), StatusClass::Solved);
    assert!(o.verified());
    // An equality that is structurally 0 = 0 is dropped; the problem stays feasible.
    let mut b = Builder::new("zero.lmi");
    let x = b.scalar("x", 1);
    b.eq("nothing", 2, vec![vec![k(0.0)]]);
    b.psd("pos", 3, vec![vec![v(x, 1.0)]]);
    b.minimize(v(x, 1.0), 4);
    let p = b.build();
    let o = solve(&p);
    assert_eq!(o.status(), Status::Solved);
    assert!(o.verified());
    assert!(o.compiled.notes.iter().any(|n| n.contains("`nothing`")));
}

/// The margin's D in the design's units (`lmi_solver::run`): maximise x subject to the
/// strict `20p − x > 0` and `p ≤ 1e-5`. With D from the coefficients (d = 20, μ = 1e-6)
/// the margin is 2e-5, a tenth of the entry: x* = 20·1e-5 − 2e-5 = 1.8e-4. At that
/// design the entry's terms are |20p| + |x| = 2e-4 + 1.8e-4 = 3.8e-4, so the re-solve
/// imposes 20p − x ≥ 1e-6·3.8e-4 and x* = 2e-4 − 3.8e-10 = 1.9999962e-4 (by hand).
/// The multiplier of the strict row is 1, so the first-order gain is
/// 1e-6·(20 − 3.8e-4) ≈ 2e-5, a tenth of the objective: far above REMARGIN_GAIN.
#[test]
fn margin_from_the_design_units() {
    // maximise x s.t. 20p − x > 0 (strict) and p ≤ cap; returns the problem and x's id.
    let build = |cap: f64| {
        let mut b = Builder::new("units.lmi");
        let p = b.scalar("p", 1);
        let x = b.scalar("x", 2);
        b.constraint(
            "strict",
            3,
            Relation::Psd,
            true,
            vec![vec![lin(0.0, &[(p, 20.0), (x, -1.0)])]],
        );
        b.nsd("cap", 4, vec![vec![lin(-cap, &[(p, 1.0)])]]);
        b.maximize(v(x, 1.0), 5);
        (b.build(), x)
    };
    let (prob, x) = build(1e-5);
    let o = solve(&prob);
    assert!(o.verified(), "{}", report_text(&prob, &o));
    let got = o.solution.as_ref().unwrap().x[x];
    assert!(
        (got - 1.9999962e-4).abs() <= 1e-11,
        "x = {got}, want 1.9999962e-4 (coefficient margin alone: 1.8e-4)"
    );
    let (first, from) = o
        .strategy
        .remargin
        .expect("a re-solve with D from the point");
    assert!(
        o.strategy.chosen >= first && from < first,
        "{:?}",
        o.strategy
    );
    let text = report_text(&prob, &o);
    assert!(
        text.contains("margin D from the entry sizes at solve"),
        "{text}"
    );
    let json: serde_json::Value = report_json(&prob, &o);
    assert_eq!(
        json["strategy"]["margin_from_point"]["first_attempt"],
        first
    );
    // Without a gain there is no re-solve: with the cap at 1 the coefficient margin
    // 2e-5 is 1e-6 of the optimum 20 − 2e-5.
    let (prob, _) = build(1.0);
    let o = solve(&prob);
    assert!(
        o.verified() && o.strategy.remargin.is_none(),
        "{:?}",
        o.strategy
    );
}
