//! Snapshots of the `lmi-conic/1` text of small compiled problems (reviewed by
//! hand against the derivations in the comments), and the SDPA round trip of the
//! same problems.

use lmi_dsl::ir::{LmiProblem, Relation};
use lmi_ir::builder::{Builder, k, lin, lyapunov, v};
use lmi_solver::export::{expand_equalities, parse_sdpa, to_sdpa};
use lmi_solver::{SolverSettings, compile, conic_to_text};

/// The 2x2 Lyapunov problem of the solve tests: A = diag(−1, −2),
/// minimize tr(P) s.t. AᵀP + PA + I ⪯ 0, P ⪰ 0.
/// Entries: (1,1) 1 − 2·x0, (1,2) −3·x1, (2,2) 1 − 4·x2 (x0 = P11, x1 = P12, x2 = P22).
/// Compiled as −M ⪰ 0: rows b = (−1, 0, −1), A = (−2·x0, −3√2·x1 = −4.242641·x1, −4·x2).
fn lyap() -> LmiProblem {
    let mut b = Builder::new("lyap.lmi");
    let p = b.sym("P", 2, 1);
    let m = lyapunov(&b, &[-1.0, 0.0, 0.0, -2.0], p, &[1.0, 0.0, 0.0, 1.0]);
    b.nsd("lyap", 2, m);
    let pm = b.var_matrix(p);
    b.psd("pos", 3, pm);
    b.minimize(lin(0.0, &[(b.id(p, 0, 0), 1.0), (b.id(p, 1, 1), 1.0)]), 4);
    b.build()
}

/// A strict partitioned LMI, a 1x1 LMI and an equality, with maximize:
/// - `m`: [[t, 1, 0], [1, 2t, x], [0, x, 3]] ≻ 0, blocks 1+2, margin option 1e-4:
///   d = (1, 2, 3); diagonal rows get −1e-4·d: b(1,1) = −1e-4, b(2,2) = −2e-4,
///   b(3,3) = 3 − 3e-4 = 2.9997; off-diagonal (1,2) b = √2, (2,3) A = −√2·x;
/// - `lo`: x − 1 ≥ 0 → nonneg row b = −1, A = −x;
/// - `fix`: t − 2x == 0 (1x1) → zero row b = 0, A = −t + 2x;
/// - maximize t + 5 → minimize −t, obj_sign −1, obj_const 5.
fn mixed() -> LmiProblem {
    let mut b = Builder::new("mixed.lmi");
    let t = b.scalar("t", 1);
    let x = b.scalar("x", 2);
    let c = b.constraint(
        "m",
        3,
        Relation::Psd,
        true,
        vec![
            vec![v(t, 1.0), k(1.0), k(0.0)],
            vec![k(1.0), v(t, 2.0), v(x, 1.0)],
            vec![k(0.0), v(x, 1.0), k(3.0)],
        ],
    );
    b.partition(c, &[1, 2], &["t", "[1, 0]", "*", "[2t, x; x, 3]"]);
    b.psd("lo", 4, vec![vec![lin(-1.0, &[(x, 1.0)])]]);
    b.eq("fix", 5, vec![vec![lin(0.0, &[(t, 1.0), (x, -2.0)])]]);
    b.option_num("margin", 1e-4, 6);
    b.maximize(lin(5.0, &[(t, 1.0)]), 7);
    b.build()
}

/// The SPR reduction: [[−a, b], [b, 0]] ⪯ 0 becomes −a ⪯ 0 (nonneg row s = a,
/// b = 0, A = −a) and `spr.zero_diag[2]`: b == 0 (zero row, A = −b).
fn spr() -> LmiProblem {
    let mut bl = Builder::new("spr.lmi");
    let a = bl.scalar("a", 1);
    let b = bl.scalar("b", 1);
    bl.nsd(
        "spr",
        2,
        vec![vec![v(a, -1.0), v(b, 1.0)], vec![v(b, 1.0), k(0.0)]],
    );
    bl.minimize(v(a, 1.0), 3);
    bl.build()
}

fn text(p: &LmiProblem) -> String {
    let s = SolverSettings::from_options(&p.options).unwrap();
    conic_to_text(p, &compile(p, &s).unwrap())
}

#[test]
fn snapshot_lyapunov() {
    insta::assert_snapshot!(text(&lyap()));
}

#[test]
fn snapshot_mixed() {
    insta::assert_snapshot!(text(&mixed()));
}

#[test]
fn snapshot_spr_reduction() {
    insta::assert_snapshot!(text(&spr()));
}

#[test]
fn text_is_deterministic() {
    assert_eq!(text(&mixed()), text(&mixed()));
}

#[test]
fn sdpa_round_trip_of_compiled_problems() {
    for p in [lyap(), mixed(), spr()] {
        let s = SolverSettings::from_options(&p.options).unwrap();
        let compiled = compile(&p, &s).unwrap();
        let file = to_sdpa(&compiled.conic, &p.file);
        let back = parse_sdpa(&file).unwrap().to_conic();
        let want = expand_equalities(&compiled.conic);
        assert_eq!(back.cones, want.cones, "{}", p.file);
        assert_eq!(back.q, want.q);
        assert_eq!(
            (back.obj_sign, back.obj_const),
            (want.obj_sign, want.obj_const)
        );
        assert_eq!(back.n_rows(), want.n_rows());
        // Values agree up to the √2 division on export and multiplication on import.
        let close = |x: f64, y: f64| (x - y).abs() <= 4.0 * f64::EPSILON * x.abs().max(y.abs());
        for r in 0..want.n_rows() {
            assert!(close(back.b[r], want.b[r]), "{}: b[{r}]", p.file);
            let a: Vec<_> = back.row(r).collect();
            let w: Vec<_> = want.row(r).collect();
            assert_eq!(a.len(), w.len(), "{}: row {r}", p.file);
            for ((ca, va), (cw, vw)) in a.into_iter().zip(w) {
                assert_eq!(ca, cw);
                assert!(close(va, vw), "{}: row {r}: {va} vs {vw}", p.file);
            }
        }
    }
}
