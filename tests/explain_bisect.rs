//! Naming conflicts and bisecting feasibility boundaries, against hand-derived answers.

mod common;
use common::*;

/// G(s) = 1/(s + 1) has ‖G‖∞ = 1 (at ω = 0). The bounded-real LMI with γ fixed at 0.5
/// cannot hold: for p > 0 it would imply ‖G‖∞ < 0.5, and for p <= 0 its (1,1) entry
/// -2p is not negative. So `brl` alone is infeasible and the unrelated `t_*` and `pos`
/// constraints are not part of the irreducible subset.
#[test]
fn conflict_is_the_bounded_real_lmi() {
    let text = "param g = 0.5; var p, t: scalar; option margin = 1e-7;
        lmi pos: p > 0;
        lmi brl: hinf(-p, p, 1, 0, g) < 0;
        lmi t_lo: t >= 1;
        lmi t_hi: t <= 5;
        minimize t;";
    let run = lmi::pipeline::solve_text("iis.lmi", text, &[], &[])
        .ok()
        .unwrap();
    assert_eq!(run.exit_code(), 3);
    let c = lmi::explain::conflict(run.compilation.problem.as_ref().unwrap(), &run.settings);
    assert!(c.confirmed && c.warnings.is_empty(), "{c:?}");
    assert_eq!(c.names, vec!["brl"]);
    // With γ = 1.5 > 1 the same spec is feasible.
    let run = lmi::pipeline::solve_text("iis.lmi", text, &[set("g", "1.5")], &[])
        .ok()
        .unwrap();
    assert_eq!(run.exit_code(), 0);
}

/// The LMI A'P + PA + 2αP ≺ 0, P ≻ 0 is feasible iff α < -max Re λ(A). For
/// A = [-1, 2; 0, -3] (triangular: eigenvalues -1 and -3) the threshold is α = 1.
#[test]
fn bisection_finds_the_decay_rate() {
    let text = "param A = [-1, 2; 0, -3]; param alpha = 0.5; var P: sym(2); option margin = 1e-7;
        lmi pos: P > eye(2);
        lmi decay: A'*P + P*A + 2*alpha*P < 0;";
    let b = lmi::bisect::bisect(&lmi::bisect::BisectRequest {
        model: &lmi_dsl::Model::parse("decay.lmi", text),
        params: &[],
        param: "alpha",
        lo: 0.0,
        hi: 5.0,
        tol: 1e-5,
        options: &[],
        explain: true,
        boundary: Default::default(),
    })
    .unwrap();
    let (feas, infeas) = b.bracket.expect("a bracket");
    // Every infeasible end is proved by an exact certificate (issue 13). Close to the
    // threshold the solver's certificates are too inaccurate to be repaired exactly
    // (they show only a radius), and the bisection stops there with the bracket so
    // far: it must still contain the threshold, with a proved infeasible end.
    assert!(feas < 1.0 && infeas > 1.0, "bracket {feas}..{infeas}");
    match &b.stopped {
        None => assert!((infeas - feas).abs() <= 1e-5 * 1.0 + 1e-12),
        Some(why) => assert!(why.contains("no_point_within"), "{why}"),
    }
    assert!(
        b.probes
            .iter()
            .any(|p| p.value == infeas && p.certified_infeasible)
    );
    let c = b.conflict.expect("a conflict at the infeasible end");
    assert_eq!(c.names, vec!["pos", "decay"]);
}

/// Both ends on the same side: the bisection says so instead of inventing a boundary.
#[test]
fn bisection_checks_the_ends() {
    let text = "param A = [-1, 2; 0, -3]; param alpha = 0.5; var P: sym(2); option margin = 1e-7;
        lmi pos: P > eye(2);
        lmi decay: A'*P + P*A + 2*alpha*P < 0;";
    let b = lmi::bisect::bisect(&lmi::bisect::BisectRequest {
        model: &lmi_dsl::Model::parse("decay.lmi", text),
        params: &[],
        param: "alpha",
        lo: 0.0,
        hi: 0.5,
        tol: 1e-3,
        options: &[],
        explain: false,
        boundary: Default::default(),
    })
    .unwrap();
    assert!(b.bracket.is_none());
    assert!(b.stopped.unwrap().contains("both ends are feasible"));
}

/// `--boundary verified` on the GMS reference spec over the observer decay rate ζ_o.
/// By hand: the observer pole s = −(b + κ)/m is real and must satisfy both Re s < −ζ_o
/// (`obs_rate`) and |s| < r_o = 20 (`obs_disk`), so no design exists for ζ_o ≥ 20.
/// The solver returns unverifiable points there rather than certificates, so the
/// certified bisection cannot bracket; the verified one must, and it must never call
/// a value at or above 20 verified. (The bracket itself, about 15.57, is lower: the
/// common Lyapunov variable π couples the observer to the SPR and H∞ conditions.)
#[test]
fn verified_boundary_of_the_observer_decay_rate() {
    let text = common::read("specs/gms_servo.lmi");
    let b = lmi::bisect::bisect(&lmi::bisect::BisectRequest {
        model: &lmi_dsl::Model::parse("specs/gms_servo.lmi", &text),
        params: &[],
        param: "zeta_o",
        lo: 10.0,
        hi: 40.0,
        tol: 1e-2,
        options: &[],
        explain: false,
        boundary: lmi::bisect::Boundary::Verified,
    })
    .unwrap();
    // No value is verified any more: the controller's SPR equality (26)-(27) cannot be
    // confirmed in original coordinates (the spec is infeasible,
    // /work/shared/truth/README.md; it used to pass with the vacuous tolerance
    // 1e-7 cond(I - PQ), issue 13), so there is no bracket. What must still hold: no
    // value at or above 20 is called verified.
    if let Some((f, i)) = b.bracket {
        assert!(f < i && f < 20.0, "bracket {f}..{i}");
        assert!((i - f) <= 1e-2 * i.max(1.0) * 1.01);
    }
    for p in &b.probes {
        if p.value >= 20.0 {
            assert_ne!(
                p.side,
                Some(lmi::bisect::Side::Feasible),
                "verified at {}",
                p.value
            );
        }
    }
    let report = lmi::bisect::report_text(&b);
    if b.bracket.is_some() {
        assert!(
            report.contains("not a certified infeasibility boundary"),
            "{report}"
        );
    } else {
        assert!(
            b.probes
                .iter()
                .all(|p| p.side != Some(lmi::bisect::Side::Feasible)),
            "{report}"
        );
    }
}
