//! Tests of `lmi_control::synthesis`. The reference data is built in the forward
//! direction: a chosen controller and a chosen P̃ > 0 give (P, Q, Â, B̂, Ĉ, D̂) by
//! Eq. (37), written out again in this file. The recovery must return a controller
//! with the same transfer function and the same closed-loop poles (its state-space
//! realization differs by a similarity transform), and the recovered quantities must
//! satisfy the identities that define the change of variables,
//! Π₁ᵀ P̃ Π₁ = [Q, I; I, P] and Π₁ᵀ P̃ Ã Π₁ = [AQ + BĈ, A + BD̂C; Â, PA + B̂C].

use lmi_control::synthesis::{
    Controller, OutfbVariables, Plant, change_of_variables, closed_loop_a, closed_loop_b,
    closed_loop_c, closed_loop_d, recover_output_feedback, recover_scalar_gain,
    recover_state_feedback,
};
use lmi_control::systems::{
    Matrix, NumError, cond, eigenvalues, freq_response, lyapunov, min_eig_sym,
};
use lmi_testkit::{Random, XorShift as Rng};

fn m(rows: &[&[f64]]) -> Matrix {
    Matrix::from_rows(rows).unwrap()
}

/// A deterministic xorshift generator, uniform in [-1, 1).
/// Matrices of uniform [-1, 1) entries from the shared generator.
trait Draw {
    fn mat(&mut self, r: usize, c: usize) -> Matrix;
    fn spd(&mut self, n: usize, shift: f64) -> Matrix;
}

impl Draw for Rng {
    fn mat(&mut self, r: usize, c: usize) -> Matrix {
        Matrix::new(r, c, (0..r * c).map(|_| self.uniform()).collect()).unwrap()
    }
    /// G Gᵀ + shift·I, symmetric positive definite.
    fn spd(&mut self, n: usize, shift: f64) -> Matrix {
        let g = self.mat(n, n);
        g.matmul(&g.transpose())
            .unwrap()
            .add(&Matrix::eye(n).scale(shift))
            .unwrap()
    }
}

/// Gauss-Jordan inverse with partial pivoting (test-only, independent of faer).
fn inverse(a: &Matrix) -> Matrix {
    let n = a.rows;
    let mut w = Matrix::from_blocks(&[&[a, &Matrix::eye(n)]]).unwrap();
    let c = 2 * n;
    for k in 0..n {
        let p = (k..n)
            .max_by(|&i, &j| w.get(i, k).abs().total_cmp(&w.get(j, k).abs()))
            .unwrap();
        for j in 0..c {
            let t = w.get(k, j);
            w.set(k, j, w.get(p, j));
            w.set(p, j, t);
        }
        let piv = w.get(k, k);
        for j in 0..c {
            w.set(k, j, w.get(k, j) / piv);
        }
        for i in 0..n {
            if i != k {
                let f = w.get(i, k);
                for j in 0..c {
                    w.set(i, j, w.get(i, j) - f * w.get(k, j));
                }
            }
        }
    }
    w.block(0, n, n, n)
}

fn mm(a: &Matrix, b: &Matrix) -> Matrix {
    a.matmul(b).unwrap()
}

fn add(a: &Matrix, b: &Matrix) -> Matrix {
    a.add(b).unwrap()
}

fn max_dev(a: &Matrix, b: &Matrix) -> f64 {
    a.sub(b).unwrap().max_abs()
}

/// Every eigenvalue of `x` has a partner in `y` within `tol` (greedy matching).
fn same_spectrum(x: &[(f64, f64)], y: &[(f64, f64)], tol: f64) -> bool {
    if x.len() != y.len() {
        return false;
    }
    let mut used = vec![false; y.len()];
    x.iter().all(|&(xr, xi)| {
        let best = (0..y.len())
            .filter(|&j| !used[j])
            .min_by(|&i, &j| {
                let di = (y[i].0 - xr).hypot(y[i].1 - xi);
                let dj = (y[j].0 - xr).hypot(y[j].1 - xi);
                di.total_cmp(&dj)
            })
            .unwrap();
        used[best] = true;
        (y[best].0 - xr).hypot(y[best].1 - xi) <= tol
    })
}

struct Case {
    plant: Plant,
    k: Controller,
    vars: OutfbVariables,
}

/// The forward construction: P, M from P̃; Q, N from P̃⁻¹; Eq. (37) written out.
fn forward(plant: Plant, k: Controller, p_tilde: Matrix) -> Case {
    let n = plant.a.rows;
    let inv = inverse(&p_tilde);
    let p = p_tilde.block(0, 0, n, n);
    let mmat = p_tilde.block(0, n, n, n);
    let q = inv.block(0, 0, n, n);
    let nmat = inv.block(0, n, n, n);
    let nt = nmat.transpose();
    let (a, b, c) = (&plant.a, &plant.b, &plant.c);
    // Â = M Ac Nᵀ + M Bc C Q + P B Cc Nᵀ + P A Q + P B Dc C Q
    let ah = add(
        &add(
            &add(
                &mm(&mm(&mmat, &k.ac), &nt),
                &mm(&mm(&mm(&mmat, &k.bc), c), &q),
            ),
            &mm(&mm(&mm(&p, b), &k.cc), &nt),
        ),
        &add(&mm(&mm(&p, a), &q), &mm(&mm(&mm(&mm(&p, b), &k.dc), c), &q)),
    );
    // B̂ = M Bc + P B Dc, Ĉ = Cc Nᵀ + Dc C Q, D̂ = Dc
    let bh = add(&mm(&mmat, &k.bc), &mm(&mm(&p, b), &k.dc));
    let ch = add(&mm(&k.cc, &nt), &mm(&mm(&k.dc, c), &q));
    let vars = OutfbVariables {
        p,
        q,
        ah,
        bh,
        ch,
        dh: k.dc.clone(),
    };
    // The library's forward map agrees with the one written here.
    let lib = change_of_variables(&plant, &k, &vars.p, &vars.q, &mmat, &nmat).unwrap();
    let scale = vars.ah.max_abs();
    assert!(max_dev(&lib.ah, &vars.ah) <= 1e-12 * scale);
    assert!(max_dev(&lib.bh, &vars.bh) <= 1e-12 * vars.bh.max_abs());
    assert!(max_dev(&lib.ch, &vars.ch) <= 1e-12 * vars.ch.max_abs());
    Case { plant, k, vars }
}

/// Ã built by hand for the reference controller.
fn a_tilde(plant: &Plant, k: &Controller) -> Matrix {
    let (a, b, c) = (&plant.a, &plant.b, &plant.c);
    let a11 = add(a, &mm(&mm(b, &k.dc), c));
    Matrix::from_blocks(&[&[&a11, &mm(b, &k.cc)], &[&mm(&k.bc, c), &k.ac]]).unwrap()
}

/// All checks of a recovery against its forward-constructed case.
fn check_recovery(case: &Case, tol: f64) {
    let (plant, v) = (&case.plant, &case.vars);
    let n = plant.a.rows;
    let out = recover_output_feedback(plant, v).unwrap();
    let k2 = &out.controller;

    // Dc is D̂ itself.
    assert_eq!(k2.dc, case.k.dc);
    // Same controller transfer function Cc (jωI − Ac)⁻¹ Bc + Dc.
    for &w in &[0.0, 0.3, 1.0, 7.0, 50.0] {
        let (r1, i1) = freq_response(&case.k.ac, &case.k.bc, &case.k.cc, &case.k.dc, w).unwrap();
        let (r2, i2) = freq_response(&k2.ac, &k2.bc, &k2.cc, &k2.dc, w).unwrap();
        let s = r1.max_abs().max(i1.max_abs()).max(1.0);
        assert!(max_dev(&r1, &r2) <= tol * s, "w={w}: {r1:?} vs {r2:?}");
        assert!(max_dev(&i1, &i2) <= tol * s, "w={w}");
    }
    // Same closed-loop poles and the same controller poles.
    let e1 = eigenvalues(&a_tilde(plant, &case.k)).unwrap();
    let at2 = closed_loop_a(plant, k2).unwrap();
    let e2 = eigenvalues(&at2).unwrap();
    let es = e1.iter().fold(1.0f64, |s, e| s.max(e.0.hypot(e.1)));
    assert!(same_spectrum(&e1, &e2, tol * es), "{e1:?} vs {e2:?}");
    let c1 = eigenvalues(&case.k.ac).unwrap();
    let c2 = eigenvalues(&k2.ac).unwrap();
    let cs = c1.iter().fold(1.0f64, |s, e| s.max(e.0.hypot(e.1)));
    assert!(same_spectrum(&c1, &c2, tol * cs), "{c1:?} vs {c2:?}");

    // Eq. (36) and the balanced conditioning.
    let (p, q) = (&v.p, &v.q);
    let i_pq = Matrix::eye(n).sub(&mm(p, q)).unwrap();
    let mnt = mm(&out.m, &out.n.transpose());
    assert!(max_dev(&mnt, &i_pq) <= 1e-12 * i_pq.max_abs().max(1.0));
    let k_e = cond(&i_pq).unwrap();
    assert!((out.report.cond_i_minus_pq / k_e - 1.0).abs() < 1e-6);
    assert!((out.report.cond_m / k_e.sqrt() - 1.0).abs() < 1e-6);
    assert!((out.report.cond_n / k_e.sqrt() - 1.0).abs() < 1e-6);

    // The identities that define the change of variables, on the recovered P̃, N, Ã.
    let pt = &out.p_tilde;
    let pi1 = Matrix::from_blocks(&[
        &[q, &Matrix::eye(n)],
        &[&out.n.transpose(), &Matrix::zeros(n, n)],
    ])
    .unwrap();
    let lhs1 = mm(&mm(&pi1.transpose(), pt), &pi1);
    let rhs1 = Matrix::from_blocks(&[&[q, &Matrix::eye(n)], &[&Matrix::eye(n), p]]).unwrap();
    assert!(max_dev(&lhs1, &rhs1) <= tol * rhs1.max_abs(), "{lhs1:?}");
    let (a, b, c) = (&plant.a, &plant.b, &plant.c);
    let lhs2 = mm(&mm(&mm(&pi1.transpose(), pt), &at2), &pi1);
    let r11 = add(&mm(a, q), &mm(b, &v.ch));
    let r12 = add(a, &mm(&mm(b, &v.dh), c));
    let r22 = add(&mm(p, a), &mm(&v.bh, c));
    let rhs2 = Matrix::from_blocks(&[&[&r11, &r12], &[&v.ah, &r22]]).unwrap();
    assert!(
        max_dev(&lhs2, &rhs2) <= tol * rhs2.max_abs(),
        "{lhs2:?} vs {rhs2:?}"
    );

    // P̃ P̃⁻¹ = I for the recovered blocks: P̃ [Q; Nᵀ] = [I; 0].
    let col = Matrix::from_blocks(&[&[q], &[&out.n.transpose()]]).unwrap();
    let e = Matrix::from_blocks(&[&[&Matrix::eye(n)], &[&Matrix::zeros(n, n)]]).unwrap();
    assert!(max_dev(&mm(pt, &col), &e) <= tol);
    assert!(out.p_tilde_min_eig > 0.0);
    assert!((out.p_tilde_min_eig / min_eig_sym(pt).unwrap() - 1.0).abs() < 1e-12);
    assert!(out.r_asymmetry <= tol);
    assert!(out.residual <= tol, "residual {}", out.residual);
    assert!(!out.report.ill_conditioned());
}

#[test]
fn recovery_of_random_controllers() {
    let mut rng = Rng(0x853c49e6748fea9b);
    for &(n, nu, ny) in &[(3usize, 2usize, 2usize), (4, 1, 3), (2, 3, 1), (5, 2, 2)] {
        let plant = Plant {
            a: rng.mat(n, n),
            b: rng.mat(n, nu),
            c: rng.mat(ny, n),
        };
        let k = Controller {
            ac: rng.mat(n, n),
            bc: rng.mat(n, ny),
            cc: rng.mat(nu, n),
            dc: rng.mat(nu, ny),
        };
        let p_tilde = rng.spd(2 * n, 0.5);
        let case = forward(plant, k, p_tilde);
        check_recovery(&case, 1e-8);
    }
}

#[test]
fn recovery_for_the_servo_plant_keeps_the_lyapunov_certificate() {
    // The paper's positioning plant (17)-(18) with m = 1, k_s = 0.5 and one control
    // input: A = [0 1; 0 0], B = [0; −1/m], C = [1 0; k_s 1]. The static part
    // Dc = [1 1] gives A + B Dc C = [0 1; −1.5 −1] (stable); P̃ solves the
    // closed-loop Lyapunov equation Ãᵀ P̃ + P̃ Ã = −I, as an LMI solver would certify.
    let plant = Plant {
        a: m(&[&[0.0, 1.0], &[0.0, 0.0]]),
        b: m(&[&[0.0], &[-1.0]]),
        c: m(&[&[1.0, 0.0], &[0.5, 1.0]]),
    };
    let k = Controller {
        ac: m(&[&[-2.0, 0.3], &[-0.1, -3.0]]),
        bc: m(&[&[0.2, -0.1], &[0.05, 0.3]]),
        cc: m(&[&[0.1, -0.2]]),
        dc: m(&[&[1.0, 1.0]]),
    };
    let at = a_tilde(&plant, &k);
    assert!(eigenvalues(&at).unwrap().iter().all(|e| e.0 < 0.0));
    let p_tilde = lyapunov(&at.transpose(), &Matrix::eye(4)).unwrap();
    let case = forward(plant, k, p_tilde);
    check_recovery(&case, 1e-8);
    // The certificate holds in original coordinates for the recovered controller.
    let out = recover_output_feedback(&case.plant, &case.vars).unwrap();
    let at2 = closed_loop_a(&case.plant, &out.controller).unwrap();
    let lyap = add(&mm(&at2.transpose(), &out.p_tilde), &mm(&out.p_tilde, &at2));
    assert!(min_eig_sym(&lyap.scale(-1.0)).unwrap() > 0.0);
}

#[test]
fn nearly_singular_i_minus_pq_is_reported() {
    // P = Q⁻¹ + E with E > 0 tiny in one direction: X̃ = [Q I; I P] > 0 but
    // I − PQ = −E Q is nearly singular, cond ≈ 1e10.
    let mut rng = Rng(0xda942042e4dd58b5);
    let n = 3;
    let q = rng.spd(n, 0.5);
    let w = rng.mat(n, n);
    let mut e = Matrix::zeros(n, n);
    for (j, s) in [1.0, 1e-10, 0.5].into_iter().enumerate() {
        let col = w.block(0, j, n, 1);
        e = add(&e, &mm(&col, &col.transpose()).scale(s));
    }
    let p = add(&inverse(&q), &e).symmetric_part().unwrap();
    let plant = Plant {
        a: rng.mat(n, n),
        b: rng.mat(n, 1),
        c: rng.mat(1, n),
    };
    let vars = OutfbVariables {
        p,
        q: q.clone(),
        ah: rng.mat(n, n),
        bh: rng.mat(n, 1),
        ch: rng.mat(1, n),
        dh: rng.mat(1, 1),
    };
    let out = recover_output_feedback(&plant, &vars).unwrap();
    assert!(out.report.ill_conditioned(), "{}", out.report);
    assert!(out.report.cond_i_minus_pq > 1e8, "{}", out.report);
    assert!(out.report.sigma_min < 1e-8, "{}", out.report);
    assert!((out.report.cond_m / out.report.cond_i_minus_pq.sqrt() - 1.0).abs() < 1e-3);
    let text = out.report.to_string();
    assert!(text.contains("ill-conditioned"), "{text}");

    // P = Q⁻¹ exactly: I − PQ vanishes to rounding, X̃ is singular.
    let mut vars = vars;
    vars.p = inverse(&q).symmetric_part().unwrap();
    match recover_output_feedback(&plant, &vars) {
        Err(NumError::Singular { sigma_min, .. }) => assert!(sigma_min < 1e-12),
        other => panic!("expected a singular I - PQ, got {other:?}"),
    }
}

#[test]
fn recovery_rejects_bad_shapes() {
    let plant = Plant {
        a: Matrix::eye(2),
        b: Matrix::zeros(2, 1),
        c: Matrix::zeros(1, 2),
    };
    let vars = OutfbVariables {
        p: Matrix::eye(2),
        q: Matrix::eye(2).scale(2.0),
        ah: Matrix::zeros(2, 2),
        bh: Matrix::zeros(2, 2), // should be 2 x 1
        ch: Matrix::zeros(1, 2),
        dh: Matrix::zeros(1, 1),
    };
    assert!(matches!(
        recover_output_feedback(&plant, &vars),
        Err(NumError::Shape { .. })
    ));
}

#[test]
fn closed_loop_channel_matrices_by_hand() {
    // Scalars: a = 1, b = 2, c = 3; Ac = 4, Bc = 5, Cc = 6, Dc = 7.
    let s = |x: f64| m(&[&[x]]);
    let plant = Plant {
        a: s(1.0),
        b: s(2.0),
        c: s(3.0),
    };
    let k = Controller {
        ac: s(4.0),
        bc: s(5.0),
        cc: s(6.0),
        dc: s(7.0),
    };
    // Ã = [1 + 2·7·3, 2·6; 5·3, 4]
    assert_eq!(
        closed_loop_a(&plant, &k).unwrap(),
        m(&[&[43.0, 12.0], &[15.0, 4.0]])
    );
    // B̃ = [0.5 + 2·7·0.25; 5·0.25]
    assert_eq!(
        closed_loop_b(&plant, &k, &s(0.5), &s(0.25)).unwrap(),
        m(&[&[4.0], &[1.25]])
    );
    // C̃ = [1.5 + 2.5·7·3, 2.5·6]
    assert_eq!(
        closed_loop_c(&plant, &k, &s(1.5), &s(2.5)).unwrap(),
        m(&[&[54.0, 15.0]])
    );
    // D̃ = 0.1 + 2.5·7·0.25
    let d = closed_loop_d(&k, &s(0.1), &s(2.5), &s(0.25)).unwrap();
    assert!((d.get(0, 0) - 4.475).abs() < 1e-15);
    assert!(closed_loop_b(&plant, &k, &s(0.5), &Matrix::zeros(2, 1)).is_err());
}

#[test]
fn state_feedback_and_scalar_gain_by_hand() {
    // Y = [2 0.5; 0.5 1], W = [1 2]: K = W Y⁻¹ = [0 2] (check: K Y = [1 2]);
    // eigenvalues of Y are (3 ± √2)/2, so cond(Y) = (3 + √2)/(3 − √2).
    let y = m(&[&[2.0, 0.5], &[0.5, 1.0]]);
    let sf = recover_state_feedback(&y, &m(&[&[1.0, 2.0]])).unwrap();
    assert!(sf.k.get(0, 0).abs() < 1e-15 && (sf.k.get(0, 1) - 2.0).abs() < 1e-15);
    let r2 = 2f64.sqrt();
    assert!((sf.cond_y - (3.0 + r2) / (3.0 - r2)).abs() < 1e-13);
    assert!(matches!(
        recover_state_feedback(&m(&[&[1.0, 2.0], &[2.0, 1.0]]), &m(&[&[1.0, 2.0]])),
        Err(NumError::NotPositiveDefinite { .. })
    ));
    assert!(recover_state_feedback(&y, &m(&[&[1.0, 2.0, 3.0]])).is_err());

    assert_eq!(recover_scalar_gain(2.0, 3.0).unwrap(), 1.5);
    assert!(matches!(
        recover_scalar_gain(0.0, 3.0),
        Err(NumError::NotPositiveDefinite { .. })
    ));
    assert!(recover_scalar_gain(-1.0, 3.0).is_err());
    assert!(recover_scalar_gain(f64::NAN, 3.0).is_err());
}
