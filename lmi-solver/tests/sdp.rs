//! Solve tests with PSD cones (these need the BLAS/LAPACK provider in
//! `src/lapack`), each followed by the verification of its solution. Reference
//! values are derived by hand in the comments.

use lmi_dsl::ir::{LmiProblem, Relation};
use lmi_ir::builder::{Builder, add, k, lin, lyapunov, scale, v};
use lmi_solver::solve::StatusClass;
use lmi_solver::verify::Evidence;
use lmi_solver::{Outcome, SolverSettings, Status, exit_code, run};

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

fn assert_verified(o: &Outcome) {
    let v = o.verification.as_ref().expect("a primal point");
    assert!(v.verified, "not verified: {v:#?}");
    assert_eq!(exit_code(o), 0);
}

#[test]
fn lyapunov_2x2() {
    // A = diag(−1, −2); minimize tr(P) s.t. AᵀP + PA ⪯ −I, P ⪰ 0.
    // AᵀP + PA + I = [[1 − 2p11, −3p12], [−3p12, 1 − 4p22]] ⪯ 0 needs 2p11 ≥ 1,
    // 4p22 ≥ 1 and (2p11 − 1)(4p22 − 1) ≥ 9p12². The trace is smallest at
    // p11 = 1/2, p22 = 1/4 (then p12 = 0): P = diag(1/2, 1/4), tr(P) = 3/4.
    let mut b = Builder::new("lyap.lmi");
    let p = b.sym("P", 2, 1);
    let m = lyapunov(&b, &[-1.0, 0.0, 0.0, -2.0], p, &[1.0, 0.0, 0.0, 1.0]);
    b.nsd("lyap", 2, m);
    let pm = b.var_matrix(p);
    b.psd("pos", 3, pm);
    b.minimize(lin(0.0, &[(b.id(p, 0, 0), 1.0), (b.id(p, 1, 1), 1.0)]), 4);
    let prob = b.build();
    let o = solve(&prob);
    assert_eq!(o.status(), Status::Solved);
    let sol = o.solution.as_ref().unwrap();
    let pv = &sol.variables["P"];
    assert_close(pv.get(0, 0), 0.5, 1e-6, "P11");
    assert_close(pv.get(0, 1), 0.0, 1e-6, "P12");
    assert_close(pv.get(1, 0), 0.0, 1e-6, "P21");
    assert_close(pv.get(1, 1), 0.25, 1e-6, "P22");
    assert_close(sol.objective.unwrap(), 0.75, 1e-6, "tr P");
    assert_verified(&o);
}

#[test]
fn infeasible_2x2() {
    // [[x, 1], [1, −x]] ⪰ 0 needs x ≥ 0 and −x ≥ 0, so x = 0, and then the
    // determinant −x² − 1 = −1 < 0: infeasible.
    let mut b = Builder::new("inf.lmi");
    let x = b.scalar("x", 1);
    b.psd(
        "m",
        2,
        vec![vec![v(x, 1.0), k(1.0)], vec![k(1.0), v(x, -1.0)]],
    );
    let p = b.build();
    let o = solve(&p);
    assert_eq!(o.status().class(), StatusClass::Infeasible);
    assert_eq!(exit_code(&o), 3);
    // A certificate by hand: Z = [[1, −1], [−1, 1]] ⪰ 0 gives ⟨Z, M(x)⟩ = x − 2 − x = −2
    // for every x, so ⟨Z, M(x)⟩ ≥ 0 is impossible; the solver's must check as valid.
    let chk = o.certificate_check.as_ref().unwrap();
    assert!(chk.valid && !chk.needs_margin, "{chk:?}");
    assert!(chk.exact.as_ref().is_some_and(|e| e.proved), "{chk:?}");
}

#[test]
fn unbounded_sdp() {
    // minimize x s.t. [[−x, 1], [1, −x]] ⪰ 0. The eigenvalues are −x ± 1, so the
    // feasible set is x ≤ −1 and the objective is unbounded below.
    let mut b = Builder::new("unb.lmi");
    let x = b.scalar("x", 1);
    b.psd(
        "m",
        2,
        vec![vec![v(x, -1.0), k(1.0)], vec![k(1.0), v(x, -1.0)]],
    );
    b.minimize(v(x, 1.0), 3);
    let p = b.build();
    let o = solve(&p);
    assert_eq!(o.status().class(), StatusClass::Unbounded);
    assert_eq!(exit_code(&o), 4);
    // The ray d = −1: M(x + t·d) = M(x) + t·I stays PSD for t ≥ 0 (checked within
    // tolerance; not `valid` without a verified feasible point).
    let chk = o.certificate_check.as_ref().unwrap();
    assert_eq!(chk.claim, lmi_solver::certificate::Claim::Ray, "{chk:?}");
    assert!(!chk.valid);
}

#[test]
fn trace_constrained_sdp_and_its_dual() {
    // minimize 2·p12 s.t. P ⪰ 0, p11 + p22 == 1. P ⪰ 0 gives
    // |p12| ≤ √(p11·p22) ≤ (p11 + p22)/2 = 1/2, so 2p12 ≥ −1, attained at
    // P = [[1/2, −1/2], [−1/2, 1/2]]: objective −1.
    // Dual: the rows of `pos` are s = (p11, √2·p12, p22) (A = −1, −√2, −1) and of `tr`
    // s = −1 + p11 + p22; stationarity q + Aᵀz = 0 with q = (0, 2, 0) gives
    // z_pos = (−z_tr, √2, −z_tr), i.e. Z = smat(z_pos) = [[−z_tr, 1], [1, −z_tr]], and
    // complementarity ⟨Z, P⟩ = −z_tr − 1 = 0 gives z_tr = −1: Z = [[1, 1], [1, 1]].
    let mut b = Builder::new("trace.lmi");
    let p = b.sym("P", 2, 1);
    let (p11, p12, p22) = (b.id(p, 0, 0), b.id(p, 0, 1), b.id(p, 1, 1));
    let pm = b.var_matrix(p);
    b.psd("pos", 2, pm);
    b.eq("tr", 3, vec![vec![lin(-1.0, &[(p11, 1.0), (p22, 1.0)])]]);
    b.minimize(v(p12, 2.0), 4);
    let prob = b.build();
    let o = solve(&prob);
    assert_eq!(o.status(), Status::Solved);
    let sol = o.solution.as_ref().unwrap();
    let pv = &sol.variables["P"];
    assert_close(pv.get(0, 0), 0.5, 1e-6, "P11");
    assert_close(pv.get(0, 1), -0.5, 1e-6, "P12");
    assert_close(pv.get(1, 1), 0.5, 1e-6, "P22");
    assert_close(sol.objective.unwrap(), -1.0, 1e-6, "objective");
    let z = &sol.duals[0].matrix;
    assert_eq!(sol.duals[0].name, "pos");
    for (i, j) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
        assert_close(z.get(i, j), 1.0, 1e-5, "Z");
    }
    assert_close(sol.duals[1].matrix.data[0], -1.0, 1e-5, "z_tr");
    assert_verified(&o);
}

#[test]
fn strict_margin_matters_and_is_scale_invariant() {
    // minimize t s.t. c·[[t, 1], [1, t]] ≻ 0 (c = 1 or 100) with margin 0.1.
    // D = diag(c, c), so M ⪰ 0.1·D reads c(t − 1) ≥ 0.1c (eigenvalues c(t ± 1)):
    // t* = 1.1 for both c. Non-strict: t* = 1.
    for (c, strict, want) in [(1.0, true, 1.1), (100.0, true, 1.1), (100.0, false, 1.0)] {
        let mut b = Builder::new("strict.lmi");
        let t = b.scalar("t", 1);
        let ci = b.constraint(
            "m",
            2,
            Relation::Psd,
            strict,
            vec![vec![v(t, c), k(c)], vec![k(c), v(t, c)]],
        );
        b.margin(ci, 0.1);
        b.minimize(v(t, 1.0), 3);
        let p = b.build();
        let o = solve(&p);
        assert_eq!(o.status(), Status::Solved);
        assert_close(o.solution.as_ref().unwrap().x[0], want, 1e-6, "t");
        assert_verified(&o);
        if strict {
            // Scaled matrix [[t, 1], [1, t]]: λ_min = t − 1 = 0.1 = μ.
            match &o.verification.as_ref().unwrap().constraints[0].evidence {
                Evidence::Lmi {
                    min_eig, margin, ..
                } => {
                    assert_close(*min_eig, 0.1, 1e-6, "scaled min eig");
                    assert_eq!(*margin, Some(0.1));
                }
                e => panic!("{e:?}"),
            }
        }
    }
}

#[test]
fn partitioned_reduction_keeps_an_sdp() {
    // minimize tr(P) s.t. blk: [[I − P, c], [cᵀ, 0]] ⪯ 0 (c = (c1, c2), zero block 2).
    // The zero diagonal block forces c = 0, and I − P ⪯ 0 means P ⪰ I, so the
    // smallest trace is tr(I) = 2 at P = I.
    let mut b = Builder::new("blk.lmi");
    let p = b.sym("P", 2, 1);
    let c = b.full("c", 2, 1, 1);
    let pm = b.var_matrix(p);
    let (c1, c2) = (b.id(c, 0, 0), b.id(c, 1, 0));
    let eye = |i: usize, j: usize| if i == j { 1.0 } else { 0.0 };
    let ip = |i: usize, j: usize| add(&k(eye(i, j)), &scale(&pm[i][j], -1.0));
    let blk = b.nsd(
        "blk",
        2,
        vec![
            vec![ip(0, 0), ip(0, 1), v(c1, 1.0)],
            vec![ip(1, 0), ip(1, 1), v(c2, 1.0)],
            vec![v(c1, 1.0), v(c2, 1.0), k(0.0)],
        ],
    );
    b.partition(blk, &[2, 1], &["I - P", "c", "*", "0"]);
    b.minimize(lin(0.0, &[(b.id(p, 0, 0), 1.0), (b.id(p, 1, 1), 1.0)]), 3);
    let prob = b.build();
    let o = solve(&prob);
    assert!(o.compiled.reduction_applied);
    assert_eq!(o.status(), Status::Solved);
    let sol = o.solution.as_ref().unwrap();
    assert_close(sol.objective.unwrap(), 2.0, 1e-6, "tr P");
    assert_close(sol.variables["P"].get(0, 0), 1.0, 1e-5, "P11");
    assert_close(sol.variables["c"].get(0, 0), 0.0, 1e-7, "c1");
    assert_verified(&o);
}
