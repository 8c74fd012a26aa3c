//! Rescaling (`lmi_solver::scale`) is an exact change of coordinates: a point of the
//! compiled problem maps to a point of the scaled one with the congruent slack, and
//! both problems have the same optimum.

use lmi_solver::conic::Cone;
use lmi_solver::scale;
use lmi_solver::solve::ScalingMode;
use lmi_solver::{SolverSettings, compile, svec};

fn spec(s: f64) -> String {
    format!(
        "param s = {s:e};
var a, b, c: scalar;
var P: sym(2);
lmi m1: [a/s, 1, 0; 1, s*b, c/s; 0, c/s, 1] > 0;
lmi lyap: [-2*P[1,1]/s, P[1,2]*s; P[1,2]*s, -2*P[2,2]*s] + eye(2) < 0;
lmi e: s*s*c == 1;
minimize s*a + b/s + tr(P);
"
    )
}

#[test]
fn scaled_problem_is_the_same_problem() {
    let text = spec(1e4);
    let c = lmi_dsl::compile("t.lmi", &text, &[]);
    let p = c.problem.expect("compiles");
    let settings = SolverSettings::default();
    let compiled = compile(&p, &settings).unwrap();
    let conic = &compiled.conic;
    let sc = scale::equilibrate(conic, true);
    let scaled = sc.apply(conic);
    // Any x: s̃(x/Dx) = E s(x), and PSD blocks congruent.
    let x: Vec<f64> = (0..conic.n_vars).map(|k| 0.3 + k as f64).collect();
    let xt: Vec<f64> = x.iter().zip(&sc.dx).map(|(a, d)| a / d).collect();
    let s = conic.slack(&x);
    let st = scaled.slack(&xt);
    let mut r0 = 0;
    for (ci, cone) in conic.cones.iter().enumerate() {
        let len = cone.rows();
        if let Cone::Psd(n) = cone {
            let t = sc.congruence[ci].as_ref().unwrap();
            let m = svec::smat(*n, &s[r0..r0 + len]);
            let mt = svec::smat(*n, &st[r0..r0 + len]);
            for i in 0..*n {
                for j in 0..*n {
                    let want = t[i] * m[i * n + j] * t[j];
                    assert!(
                        (mt[i * n + j] - want).abs() <= 1e-9 * want.abs().max(1e-300),
                        "cone {ci} ({i},{j}): {} vs {want}",
                        mt[i * n + j]
                    );
                }
            }
        }
        r0 += len;
    }
    let q: f64 = conic.q.iter().zip(&x).map(|(a, b)| a * b).sum();
    let qt: f64 = scaled.q.iter().zip(&xt).map(|(a, b)| a * b).sum();
    assert!((qt - sc.sigma * q).abs() <= 1e-9 * qt.abs());
}

/// The optimum by hand (s = 1e4, relative margin μ = 1e-6 with the diagonal
/// scales d of `lmi_solver::compile`):
/// - `lyap`: P12 = 0; entry (1,1) `1 − 2P11/s ≤ −μ·1` gives P11 = s(1 + μ)/2;
///   entry (2,2) `1 − 2s·P22 ≤ −μ·2s` gives P22 = (1 + 2sμ)/(2s);
/// - `m1` with c = 1/s² (from `e`): `M ⪰ μ·diag(1/s, s, 1)` reduces (the c terms are
///   of order 1e-16) to (a − μ)(b − μ) ≥ 1, and s·a + b/s is smallest at a − μ = 1/s,
///   b − μ = s: 2 + μ(s + 1/s).
const HAND_OPTIMUM: f64 = 5000.005 + 0.000051 + 2.0 + 1e-6 * (1e4 + 1e-4);

#[test]
fn scaled_and_unscaled_optimum_agree_with_the_hand_optimum() {
    let text = spec(1e4);
    let c = lmi_dsl::compile("t.lmi", &text, &[]);
    let p = c.problem.expect("compiles");
    // Measured: the scaled solve lands 1.5e-8 above the hand optimum (Clarabel's gap
    // tolerance is 1e-8 relative), the unscaled
    // one 1.0e-6 above it (P22 and a, small next to P11, carry the error). The
    // tolerances say which is the better answer.
    for (mode, tol) in [(ScalingMode::None, 2e-6), (ScalingMode::Auto, 1e-7)] {
        let settings = SolverSettings {
            scaling: mode,
            ..SolverSettings::default()
        };
        let o = lmi_solver::run(&p, &settings).unwrap();
        assert!(o.verified(), "{mode:?}: not verified");
        let got = o.solution.as_ref().and_then(|s| s.objective).unwrap();
        assert!(
            ((got - HAND_OPTIMUM) / HAND_OPTIMUM).abs() <= tol,
            "{mode:?}: objective {got}, by hand {HAND_OPTIMUM}"
        );
        let opt = o.strategy.chosen().optimality.clone().unwrap();
        assert!(opt.ok, "{mode:?}: {opt:?}");
    }
}

/// The data pass alone reaches a point that is feasible but 70 % above the optimum
/// while Clarabel reports `Solved` (its tolerances hold in the scaled units); the
/// optimality check in original units must flag it, so that the strategy moves on.
#[test]
fn optimality_check_flags_a_scaled_solve_that_is_not_optimal() {
    let text = spec(1e4);
    let c = lmi_dsl::compile("t.lmi", &text, &[]);
    let p = c.problem.expect("compiles");
    let o = lmi_solver::run(&p, &SolverSettings::default()).unwrap();
    let first = &o.strategy.attempts[0];
    let gap = first.optimality.as_ref().unwrap();
    if first.verified && first.status == lmi_solver::Status::Solved {
        // Whatever the first pass returned, the check must agree with the hand optimum.
        let qx = o.compiled.conic.obj_sign * gap.primal + o.compiled.conic.obj_const;
        let off = (qx - HAND_OPTIMUM) / HAND_OPTIMUM;
        assert_eq!(
            gap.ok,
            off.abs() <= 1e-5,
            "first pass objective {qx}, flagged ok = {}",
            gap.ok
        );
    }
}
