//! Per-constraint duals and sensitivities (`lmi_solver::duals`), against values
//! derived by hand from the KKT conditions (each derivation in a comment), and one
//! cross-check by finite differences of the optimal objective on a real spec.

use lmi_dsl::ir::LmiProblem;
use lmi_solver::duals::{ConstraintDualReport, DualValues, UnavailableKind, constraint_duals};
use lmi_solver::{Outcome, SolverSettings, run};

fn problem(text: &str) -> LmiProblem {
    let c = lmi_dsl::compile("t.lmi", text, &[]);
    c.problem
        .unwrap_or_else(|| panic!("does not compile: {:?}", c.diagnostics))
}

fn solve(p: &LmiProblem) -> Outcome {
    let s = SolverSettings::from_options(&p.options).unwrap();
    run(p, &s).unwrap()
}

fn duals_of(text: &str) -> (LmiProblem, Outcome, Vec<ConstraintDualReport>) {
    let p = problem(text);
    let o = solve(&p);
    assert!(o.verified(), "not verified:\n{text}");
    let d = constraint_duals(&p, &o);
    assert_eq!(d.len(), p.constraints.len());
    (p, o, d)
}

fn get<'a>(d: &'a [ConstraintDualReport], name: &str) -> &'a DualValues {
    let r = d.iter().find(|r| r.name == name).expect(name);
    r.dual
        .as_ref()
        .unwrap_or_else(|| panic!("`{name}` has no dual: {:?}", r.unavailable))
}

/// `|got − want| ≤ rel·max(|want|, scale)`.
fn close(got: f64, want: f64, rel: f64, scale: f64, what: &str) {
    assert!(
        (got - want).abs() <= rel * want.abs().max(scale),
        "{what}: got {got}, want {want}"
    );
}

fn z(v: &DualValues, i: usize, j: usize) -> f64 {
    v.z.data[i * v.z.cols + j]
}

#[test]
fn lp_bound_and_slack_bound() {
    // minimize x s.t. x ≥ 2, x ≤ 10 (hand): x* = 2, p* = 2.
    // KKT with L = x − z_lo·(x − 2) − z_hi·(10 − x): 1 − z_lo + z_hi = 0, and
    // complementarity z_hi·(10 − 2) = 0 ⇒ z_hi = 0, z_lo = 1.
    // p*(b) = b for the bound x ≥ b: dp*/db = 1; the loosening shift x − 2 + t ≥ 0
    // gives p* = 2 − t: dp*/dt = −1. The upper bound is slack: both derivatives 0.
    let (_, _, d) = duals_of("var x: scalar;\nminimize x;\nlmi lo: x >= 2;\nlmi hi: x <= 10;\n");
    let lo = get(&d, "lo");
    close(z(lo, 0, 0), 1.0, 1e-6, 1.0, "Z lo");
    close(lo.trace.unwrap().0, 1.0, 1e-6, 1.0, "tr Z lo");
    close(lo.rhs_sensitivity.unwrap().0, 1.0, 1e-6, 1.0, "dp*/db lo");
    close(lo.sensitivity.unwrap().0, -1.0, 1e-6, 1.0, "dp*/dt lo");
    assert!(lo.active, "{lo:?}");
    let hi = get(&d, "hi");
    close(z(hi, 0, 0), 0.0, 1e-6, 1.0, "Z hi");
    close(hi.rhs_sensitivity.unwrap().0, 0.0, 1e-6, 1.0, "dp*/db hi");
    assert!(!hi.active, "{hi:?}");
    assert!(z(hi, 0, 0) >= -1e-12, "an inequality's dual is ⪰ 0");
}

#[test]
fn two_by_two_lmi_trace_bound() {
    // minimize tr(P) s.t. P ⪰ M = [2, 1; 1, 2] (hand): P = M + S with S ⪰ 0, so
    // p* = tr M = 4 at P = M. Stationarity of L = tr P − ⟨Z, P − M⟩ in P: I − Z = 0,
    // Z = I, tr Z = 2 (Z + F(P*) = I ≻ 0: strictly complementary). P ⪰ M − tI gives
    // p*(t) = 4 − 2t: dp*/dt = −2; P ⪰ M + δI gives dp*/dδ = +2. F(P*) = 0: active.
    let (_, _, d) = duals_of("var P: sym(2);\nminimize tr(P);\nlmi lo: P >= [2, 1; 1, 2];\n");
    let lo = get(&d, "lo");
    for (i, j, want) in [(0, 0, 1.0), (0, 1, 0.0), (1, 0, 0.0), (1, 1, 1.0)] {
        close(z(lo, i, j), want, 1e-6, 1.0, &format!("Z[{i},{j}]"));
    }
    close(lo.trace.unwrap().0, 2.0, 1e-6, 1.0, "tr Z");
    close(lo.sensitivity.unwrap().0, -2.0, 1e-6, 1.0, "dp*/dt");
    close(lo.rhs_sensitivity.unwrap().0, 2.0, 1e-6, 1.0, "dp*/dδ");
    assert!(lo.active);
}

#[test]
fn lyapunov_2x2_on_paper() {
    // specs/lyapunov_2x2.lmi: A = diag(−1, −2), minimize tr P s.t. A'P + PA ⪯ −I,
    // P ⪰ 0; P* = diag(1/2, 1/4) (the spec's comment). F_lyap = −(A'P + PA) − I.
    // Stationarity of L = tr P − ⟨Z, −A'P − PA − I⟩ − ⟨Z_pos, P⟩ in P (symmetric):
    // I + AZ + ZA' − Z_pos = 0; P* ≻ 0 ⇒ Z_pos = 0, so AZ + ZA' = −I:
    // −2z₁₁ = −1, −3z₁₂ = 0, −4z₂₂ = −1 ⇒ Z = diag(1/2, 1/4), tr Z = 3/4.
    // Shift: −(A'P + PA) ⪰ (1 − t)I ⇒ P = (1 − t)P*, p*(t) = 3/4·(1 − t): dp*/dt = −3/4;
    // the right-hand side −I + δI is the same shift with δ = t: dp*/dδ = −3/4.
    // F_lyap(P*) = diag(1, 1) − I = 0: active; pos is slack.
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../specs/lyapunov_2x2.lmi"
    ))
    .unwrap();
    let (_, _, d) = duals_of(&text);
    let lyap = get(&d, "lyap");
    for (i, j, want) in [(0, 0, 0.5), (0, 1, 0.0), (1, 1, 0.25)] {
        close(z(lyap, i, j), want, 1e-6, 1.0, &format!("Z[{i},{j}]"));
    }
    close(lyap.sensitivity.unwrap().0, -0.75, 1e-6, 1.0, "dp*/dt");
    close(lyap.rhs_sensitivity.unwrap().0, -0.75, 1e-6, 1.0, "dp*/dδ");
    assert!(lyap.active);
    let pos = get(&d, "pos");
    close(pos.trace.unwrap().0, 0.0, 1e-6, 1.0, "tr Z pos");
    assert!(!pos.active, "{pos:?}");
}

#[test]
fn maximisation() {
    // maximize x s.t. x ≤ 3, x ≥ −5 (hand): x* = 3, p* = 3. With the convention
    // L = x + z_up·(3 − x) + z_lo·(x + 5): 1 − z_up + z_lo = 0, z_lo = 0 (slack)
    // ⇒ z_up = 1 ⪰ 0. p*(b) = b for x ≤ b: dp*/db = +1; the loosening 3 − x + t ≥ 0
    // gives p* = 3 + t: dp*/dt = +1 (= −σ·tr Z with σ = −1).
    let (_, _, d) = duals_of("var x: scalar;\nmaximize x;\nlmi up: x <= 3;\nlmi lo: x >= -5;\n");
    let up = get(&d, "up");
    close(z(up, 0, 0), 1.0, 1e-6, 1.0, "Z up");
    close(up.sensitivity.unwrap().0, 1.0, 1e-6, 1.0, "dp*/dt up");
    close(up.rhs_sensitivity.unwrap().0, 1.0, 1e-6, 1.0, "dp*/db up");
    assert!(up.active);
    let lo = get(&d, "lo");
    close(z(lo, 0, 0), 0.0, 1e-6, 1.0, "Z lo");
    assert!(!lo.active);
}

#[test]
fn scalar_equality_multiplier() {
    // minimize x + 2y s.t. x + y = 4, x ≥ 0, y ≥ 1 (hand): x* = 3, y* = 1, p* = 5.
    // L = x + 2y − λ(x + y − 4) − z_x·x − z_y·(y − 1): ∂x: 1 − λ − z_x = 0,
    // ∂y: 2 − λ − z_y = 0; x* > 0 ⇒ z_x = 0, λ = 1, z_y = 1. p*(b) = b + 1 for
    // x + y = b (dp*/db = λ = 1); y ≥ b gives x = 4 − b, p* = 4 + b (dp*/db = 1).
    // The equality is eliminated before the solve: λ comes from the rebuilt
    // multipliers.
    let (_, o, d) = duals_of(
        "var x: scalar;\nvar y: scalar;\nminimize x + 2*y;\nlmi e: x + y == 4;\nlmi px: x >= 0;\nlmi py: y >= 1;\n",
    );
    assert!(!o.compiled.elimination.pivots.is_empty(), "eliminated");
    let e = get(&d, "e");
    close(z(e, 0, 0), 1.0, 1e-6, 1.0, "λ");
    close(e.rhs_sensitivity.unwrap().0, 1.0, 1e-6, 1.0, "dp*/db e");
    close(e.sensitivity.unwrap().0, -1.0, 1e-6, 1.0, "dp*/dt e");
    let py = get(&d, "py");
    close(z(py, 0, 0), 1.0, 1e-6, 1.0, "Z py");
    close(py.rhs_sensitivity.unwrap().0, 1.0, 1e-6, 1.0, "dp*/db py");
    assert!(py.active);
    let px = get(&d, "px");
    close(z(px, 0, 0), 0.0, 1e-6, 1.0, "Z px");
    assert!(!px.active);
}

#[test]
fn equality_met_at_zero_is_priced_by_stationarity() {
    // minimize y s.t. x = 0, y − x ≥ 1 (hand): x* = 0, y* = 1, p* = 1. L = y − λx −
    // z(y − x − 1): ∂y: 1 − z = 0, ∂x: −λ + z = 0 ⇒ z = 1, λ = 1. x = b gives y = 1 + b:
    // dp*/db = 1. Every term of `e` vanishes at x* = 0, so its weight comes from the
    // stationarity equation of x, which λ and z share equally (module docs): 1/2.
    let (_, _, d) = duals_of(
        "var x: scalar;\nvar y: scalar;\nminimize y;\nlmi e: x == 0;\nlmi c: y - x >= 1;\n",
    );
    let e = get(&d, "e");
    close(z(e, 0, 0), 1.0, 1e-6, 1.0, "λ");
    close(e.rhs_sensitivity.unwrap().0, 1.0, 1e-6, 1.0, "dp*/db e");
    close(e.dual_weight.0, 0.5, 1e-6, 1.0, "weight e");
    assert!(e.active);
    assert!(get(&d, "c").active);
}

#[test]
fn equality_with_the_objective_in_the_eliminated_constant() {
    // minimize x + 2y s.t. x + y = 4, x ≥ 0, y ≥ 0 (hand): x* = 4, y* = 0, p* = 4;
    // as above λ = 1, z_y = 1, z_x = 0 (∂x: 1 − λ − z_x = 0 with x* > 0, ∂y: 2 − λ −
    // z_y = 0); y ≥ b gives p* = 4 + b. After eliminating x = 4 − y the solver's
    // objective is y + 4 with y* = 0: its own terms vanish, so the optimality check in
    // its coordinates has no scale and the duals rest on the KKT check in the
    // original unknowns.
    let (_, _, d) = duals_of(
        "var x: scalar;\nvar y: scalar;\nminimize x + 2*y;\nlmi e: x + y == 4;\nlmi px: x >= 0;\nlmi py: y >= 0;\n",
    );
    close(z(get(&d, "e"), 0, 0), 1.0, 1e-6, 1.0, "λ");
    let py = get(&d, "py");
    close(z(py, 0, 0), 1.0, 1e-6, 1.0, "Z py");
    close(py.rhs_sensitivity.unwrap().0, 1.0, 1e-6, 1.0, "dp*/db py");
    assert!(py.active, "{py:?}");
    let px = get(&d, "px");
    close(z(px, 0, 0), 0.0, 1e-6, 1.0, "Z px");
    assert!(!px.active);
}

#[test]
fn an_equality_that_cannot_be_shifted_has_no_sensitivity() {
    // minimize x + y s.t. diag(x, 2x) = diag(1, 2), y ≥ 1 (hand): x* = 1, p* = 2.
    // Stationarity in x: 1 = Λ11 + 2Λ22 — one equation for two multipliers (the rows
    // x = 1 and 2x = 2 are dependent), so Λ is not unique and neither is tr Λ. The
    // shift diag(x, 2x) + tI = diag(1, 2) asks x = 1 − t and x = 1 − t/2: no solution
    // for t ≠ 0, so no sensitivity is reported (the multiplier still is).
    let (_, _, d) = duals_of(
        "var x: scalar;\nvar y: scalar;\nminimize x + y;\nlmi e: [x, 0; 0, 2*x] == [1, 0; 0, 2];\nlmi yb: y >= 1;\n",
    );
    let e = get(&d, "e");
    close(z(e, 0, 0) + 2.0 * z(e, 1, 1), 1.0, 1e-6, 1.0, "Λ11 + 2Λ22");
    assert!(
        e.sensitivity.is_none() && e.rhs_sensitivity.is_none(),
        "{e:?}"
    );
    assert!(e.trace.is_some());
    close(
        get(&d, "yb").rhs_sensitivity.unwrap().0,
        1.0,
        1e-6,
        1.0,
        "dp*/db yb",
    );
}

#[test]
fn symmetric_matrix_equality_multiplier() {
    // minimize tr(P) + 2·P12 + t s.t. P = C = [2, 1; 1, 3], t ≥ 1 (hand): p* = 5 + 2 + 1.
    // L = tr P + 2P12 + t − ⟨Λ, P − C⟩ − z(t − 1) with Λ symmetric: ∂P11: 1 − Λ11 = 0,
    // ∂P22: 1 − Λ22 = 0, ∂P12: 2 − 2Λ12 = 0 ⇒ Λ = [1, 1; 1, 1], tr Λ = 2; z = 1.
    // P = C + δI: p* = 8 + 2δ, dp*/dδ = 2 = tr Λ.
    let (_, _, d) = duals_of(
        "var P: sym(2);\nvar t: scalar;\nminimize tr(P) + 2*P[1,2] + t;\nlmi e: P == [2, 1; 1, 3];\nlmi tb: t >= 1;\n",
    );
    let e = get(&d, "e");
    for (i, j) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
        close(z(e, i, j), 1.0, 1e-6, 1.0, &format!("Λ[{i},{j}]"));
    }
    close(e.rhs_sensitivity.unwrap().0, 2.0, 1e-6, 1.0, "dp*/dδ");
    close(z(get(&d, "tb"), 0, 0), 1.0, 1e-6, 1.0, "z tb");
}

#[test]
fn scaled_spec_gives_duals_in_original_units() {
    // minimize x s.t. 1e6·x ≥ 2e6, 1e-5·x ≤ 1e-4 (hand): x* = 2, p* = b/1e6 for
    // 1e6·x ≥ b, so dp*/db = 1e-6; stationarity 1 − 1e6·z_lo = 0 gives z_lo = 1e-6.
    // The second bound (x ≤ 10) is slack. The coefficients span 11 decades, so the
    // strategy solves a rescaled problem (checked below): the duals must still be in
    // the units written.
    let (_, o, d) =
        duals_of("var x: scalar;\nminimize x;\nlmi lo: 1e6*x >= 2e6;\nlmi hi: 1e-5*x <= 1e-4;\n");
    let chosen = o.strategy.chosen();
    assert!(
        chosen.dx_range.is_some() || chosen.t_range.is_some(),
        "not rescaled: {chosen:?}"
    );
    let lo = get(&d, "lo");
    close(z(lo, 0, 0), 1e-6, 1e-6, 1e-6, "Z lo");
    close(lo.rhs_sensitivity.unwrap().0, 1e-6, 1e-6, 1e-6, "dp*/db lo");
    assert!(lo.active);
    let hi = get(&d, "hi");
    assert!(!hi.active, "{hi:?}");
    // hi: z_hi·(1e-4 − 1e-5·x*) = 0 ⇒ z_hi = 0; in its own units (x ≤ 10 ⇔ 1e-5·x ≤
    // 1e-4, so 1 unit of the constraint is 1e5 units of x): |z_hi| ≪ 1e5.
    close(z(hi, 0, 0), 0.0, 1e-6, 1e5, "Z hi");
}

#[test]
fn scaled_sdp_gives_duals_in_original_units() {
    // minimize 1e-3·tr(P) s.t. P ⪰ 1e6·[2, 1; 1, 2] (hand): as in the 2x2 test,
    // Z = 1e-3·I (stationarity 1e-3·I − Z = 0), dp*/dδ = 2e-3 for P ⪰ M + δI.
    let (_, _, d) =
        duals_of("var P: sym(2);\nminimize 1e-3*tr(P);\nlmi lo: P >= [2e6, 1e6; 1e6, 2e6];\n");
    let lo = get(&d, "lo");
    for (i, j, want) in [(0, 0, 1e-3), (0, 1, 0.0), (1, 1, 1e-3)] {
        close(z(lo, i, j), want, 1e-6, 1e-3, &format!("Z[{i},{j}]"));
    }
    close(lo.rhs_sensitivity.unwrap().0, 2e-3, 1e-6, 1e-3, "dp*/dδ");
    assert!(lo.active);
}

#[test]
fn no_duals_without_objective_point_or_single_cone() {
    // Feasibility problem: no objective.
    let p = problem("var x: scalar;\nlmi lo: x >= 2;\n");
    let o = solve(&p);
    let d = constraint_duals(&p, &o);
    assert!(d[0].dual.is_none());
    assert_eq!(
        d[0].unavailable.as_ref().unwrap().kind,
        UnavailableKind::NoObjective
    );
    // Infeasible: x ≥ 2 and x ≤ 1.
    let p = problem("var x: scalar;\nminimize x;\nlmi lo: x >= 2;\nlmi hi: x <= 1;\n");
    let o = solve(&p);
    let d = constraint_duals(&p, &o);
    for r in &d {
        assert!(r.dual.is_none());
        assert_eq!(
            r.unavailable.as_ref().unwrap().kind,
            UnavailableKind::NoDualPoint
        );
    }
    // A zero diagonal entry: the reduction splits `r` into P11 ⪰ 0 and P12 = 0, whose
    // zero block's dual is not determined (module docs): no Z claimed.
    let p = problem(
        "var P: sym(2);\nminimize P[2,2] - P[1,1];\nlmi r: [P[1,1], P[1,2]; P[1,2], 0] >= 0;\nlmi q: P[2,2] >= 1;\nlmi u: P[1,1] <= 1;\n",
    );
    let o = solve(&p);
    assert!(o.verified());
    assert!(o.compiled.reduction_applied);
    let d = constraint_duals(&p, &o);
    assert_eq!(
        d[0].unavailable.as_ref().unwrap().kind,
        UnavailableKind::Reduced
    );
    // The other constraints are untouched (hand): P22 ≥ 1 with objective coefficient 1
    // gives z_q = 1; P11 ≤ 1 with coefficient −1 gives z_u = 1 (P11* = 1 > 0, so the
    // reduced part P11 ≥ 0 of `r` is slack).
    close(z(get(&d, "q"), 0, 0), 1.0, 1e-6, 1.0, "z q");
    close(z(get(&d, "u"), 0, 0), 1.0, 1e-6, 1.0, "z u");
}

#[test]
fn json_is_deterministic_and_null_free_where_available() {
    let text = "var x: scalar;\nminimize x;\nlmi lo: x >= 2;\nlmi hi: x <= 10;\n";
    let a = serde_json::to_string(&duals_of(text).2).unwrap();
    let b = serde_json::to_string(&duals_of(text).2).unwrap();
    assert_eq!(a, b);
    let v: serde_json::Value = serde_json::from_str(&a).unwrap();
    assert_eq!(v[0]["name"], "lo");
    assert_eq!(v[0]["relation"], "psd");
    assert_eq!(v[0]["dual"]["active"], true);
    assert!(v[0]["unavailable"].is_null());
    let schema = schemars::schema_for!(Vec<ConstraintDualReport>);
    assert!(
        serde_json::to_string(&schema)
            .unwrap()
            .contains("rhs_sensitivity")
    );
}

/// The optimal objective of `text` (verified).
fn optimum(text: &str) -> f64 {
    let p = problem(text);
    let o = solve(&p);
    assert!(o.verified(), "not verified:\n{text}");
    o.solution.unwrap().objective.unwrap()
}

#[test]
fn tour_sensitivities_match_finite_differences() {
    // Independent route: re-solve specs/tour.lmi with a constraint's right-hand side
    // shifted by ±h·I and compare the central difference (p*(h) − p*(−h))/(2h) with
    // the reported rhs_sensitivity (dp*/dδ for lhs ⋈ rhs + δI). The strict margins'
    // D comes from coefficient magnitudes (≥ 0.5 on these diagonals), which a shift
    // of 1e-3 does not change.
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../specs/tour.lmi")).unwrap();
    let (_, _, d) = duals_of(&text);
    let h = 1e-3;
    let cases = [
        (
            "decay",
            "lmi decay: He(AY) + 2*alpha*Y < 0;",
            "lmi decay: He(AY) + 2*alpha*Y < (#D#)*eye(2);",
        ),
        (
            "pos",
            "lmi pos: [Y, *; eye(2), t*I] > 0;",
            "lmi pos: [Y, *; eye(2), t*I] > (#D#)*eye(4);",
        ),
        (
            "bound",
            "lmi bound: t <= 10;",
            "lmi bound: t <= 10 + (#D#);",
        ),
    ];
    for (name, from, to) in cases {
        assert!(text.contains(from), "{from}");
        let shifted = |delta: f64| text.replace(from, &to.replace("#D#", &format!("{delta:e}")));
        let fd = (optimum(&shifted(h)) - optimum(&shifted(-h))) / (2.0 * h);
        let v = get(&d, name);
        let s = v.rhs_sensitivity.unwrap().0;
        eprintln!(
            "{name}: reported dp*/dδ = {s:.9}, central difference = {fd:.9}, tr Z = {:.9}, active = {}",
            v.trace.unwrap().0,
            v.active
        );
        // Observed agreement ~1e-7 relative (O(h²) and the solver's accuracy / h).
        close(s, fd, 1e-5, 1.0, name); // the derivatives are O(1) here
    }
}

#[test]
fn a_lost_equality_multiplier_or_another_problems_dual_is_not_reported() {
    // The equality spec of `scalar_equality_multiplier` (λ = 1 by hand), with the
    // rebuilt multiplier of `e` zeroed as a failed rebuild would leave it: the
    // stationarity of the eliminated unknown (∂x: 1 − λ − z_x = 0 ⇒ residual 1 of
    // size 1) fails, so `e` has no dual, while the LMIs keep theirs.
    let p = problem(
        "var x: scalar;\nvar y: scalar;\nminimize x + 2*y;\nlmi e: x + y == 4;\nlmi px: x >= 0;\nlmi py: y >= 1;\n",
    );
    let mut o = solve(&p);
    assert!(o.verified());
    let sol = o.solution.as_mut().unwrap();
    let k = sol
        .duals
        .iter()
        .position(|d| d.name == "e")
        .expect("rebuilt");
    sol.duals[k].matrix.data.iter_mut().for_each(|v| *v = 0.0);
    let d = constraint_duals(&p, &o);
    assert_eq!(
        d[0].unavailable.as_ref().unwrap().kind,
        UnavailableKind::NotRebuilt
    );
    close(z(get(&d, "py"), 0, 0), 1.0, 1e-6, 1.0, "Z py");
    // The same outcome presented as the margin problem's: its multipliers are not
    // this problem's, so no constraint gets one.
    let mut o = solve(&p);
    let chosen = o.strategy.chosen;
    o.strategy.attempts[chosen].pass = lmi_solver::strategy::Pass::Margin;
    for r in constraint_duals(&p, &o) {
        assert_eq!(
            r.unavailable.as_ref().unwrap().kind,
            UnavailableKind::OtherProblem
        );
    }
}

#[test]
fn h2_outfb_sensitivities_match_finite_differences() {
    // As for the tour, on specs/h2_outfb.lmi (6x6 strict LMIs, the equality `proper`
    // eliminated before the solve). `proper: K.D(D11, D12, D21) == 0` cannot be
    // shifted to `== δ·I`: the equality has no solution for δ ≠ 0 (checked by solving
    // it: no verified point), so its trace prices nothing and no sensitivity is
    // reported for it, though its multiplier is.
    //
    // Accuracy: at the default tolerances (gap 2.8e-9 relative) the reported tr Z of
    // `lyap` is 20.50913 while the central differences converge to 20.50611 (h = 1e-2
    // … 3e-4): 1.5e-4 relative, the accuracy of the solver's dual, not of the
    // formula; with the tolerances at 1e-11 the reported value is 20.50612. Both are
    // checked, each at its own accuracy.
    let base = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../specs/h2_outfb.lmi"
    ))
    .unwrap();
    let tight = format!(
        "{base}\noption tol_gap_abs = 1e-11;\noption tol_gap_rel = 1e-11;\noption tol_feas = 1e-11;\n"
    );
    for (text, h, rel) in [(&base, 1e-3, 1e-3), (&tight, 3e-4, 1e-5)] {
        let (_, o, d) = duals_of(text);
        assert!(!o.compiled.elimination.pivots.is_empty(), "eliminated");
        let with = |from: &str, to: &str, delta: f64| {
            assert!(text.contains(from), "{from}");
            text.replace(from, &to.replace("#D#", &format!("{delta:e}")))
        };
        let proper = get(&d, "proper");
        assert!(proper.rhs_sensitivity.is_none() && proper.sensitivity.is_none());
        assert!(proper.trace.is_some());
        let shifted = with(
            "lmi proper: K.D(D11, D12, D21) == 0;",
            "lmi proper: K.D(D11, D12, D21) == (#D#)*eye(2);",
            h,
        );
        assert!(
            !solve(&problem(&shifted)).verified(),
            "the shifted equality has a solution"
        );
        let cases = [
            (
                "lyap",
                "lmi lyap: h2_lyap(K.A, K.C(C1, D12)) < 0;",
                "lmi lyap: h2_lyap(K.A, K.C(C1, D12)) < (#D#)*eye(6);",
            ),
            (
                "gram",
                "lmi gram: h2_gram(K.X, K.B(B1, D21), Z) > 0;",
                "lmi gram: h2_gram(K.X, K.B(B1, D21), Z) > (#D#)*eye(6);",
            ),
        ];
        for (name, from, to) in cases {
            let fd = (optimum(&with(from, to, h)) - optimum(&with(from, to, -h))) / (2.0 * h);
            let s = get(&d, name).rhs_sensitivity.unwrap().0;
            eprintln!("{name} (h = {h}): reported dp*/dδ = {s:.9}, central difference = {fd:.9}");
            close(s, fd, rel, 1.0, name);
        }
    }
}
