//! A feasible variant of the reference design `specs/gms_servo.lmi` (r = 2000: the
//! paper's data are infeasible, docs/gms/infeasibility.md) end to end: solve it through
//! `lmi::pipeline::solve_text`, check the recovered controller in original coordinates
//! (independently of the tool's own checks where that is cheap: the closed-loop matrix
//! is rebuilt here from (Ac, Bc, Cc, Dc) and the plant, and its pole region is tested on
//! the characteristic polynomial), then run the nonlinear servo (gms-sim) with that
//! controller for one second and hold the tracking error to bounds taken from the paper.
//!
//! Paper: K. Khayati, "On position control using GMS-model-based friction compensation
//! and velocity reduced-order observer for servo-systems - LMI approach".

mod common;
use common::*;

use gms_sim::servo::{ServoScenario, Variant, servo_trace};
use gms_sim::trajectory::{TrajectoryKind, TrajectorySpec};
use gms_sim::{OutputGrid, SolverSettings};
use lmi::controller::Recovered;
use lmi::pipeline::Run;
use lmi_dsl::affine::Mat;

const SPEC: &str = "specs/gms_servo.lmi";

fn scalar(run: &Run, name: &str) -> f64 {
    let p = run.compilation.problem.as_ref().unwrap();
    let m = &p.params[name];
    assert_eq!(m.data.len(), 1, "param `{name}` is not a scalar");
    m.data[0]
}

fn param(run: &Run, name: &str) -> Mat {
    let p = run.compilation.problem.as_ref().unwrap();
    let m = &p.params[name];
    Mat::from_fn(m.rows, m.cols, |i, j| m.get(i, j))
}

fn mat(m: &lmi_control::systems::Matrix) -> Mat {
    Mat::from_fn(m.rows, m.cols, |i, j| m.get(i, j))
}

/// The characteristic polynomial det(sI - A), ascending powers (monic), by
/// Faddeev-LeVerrier.
fn charpoly(a: &Mat) -> Vec<f64> {
    let n = a.rows;
    let mut c = vec![0.0; n + 1];
    c[n] = 1.0;
    let mut mk = Mat::zeros(n, n);
    for k in 1..=n {
        // M_k = A M_{k-1} + c_{n-k+1} I,  c_{n-k} = -tr(A M_k) / k.
        let am = a.matmul(&mk).unwrap();
        mk = Mat::from_fn(n, n, |i, j| {
            am.get(i, j) + if i == j { c[n - k + 1] } else { 0.0 }
        });
        let amk = a.matmul(&mk).unwrap();
        let tr: f64 = (0..n).map(|i| amk.get(i, i)).sum();
        c[n - k] = -tr / k as f64;
    }
    c
}

/// Schur-Cohn test: every root of the real polynomial `c` (ascending powers) lies in
/// the open unit disk.
fn schur_stable(c: &[f64]) -> bool {
    let mut p = c.to_vec();
    while p.len() > 1 {
        let n = p.len() - 1;
        let (c0, cn) = (p[0], p[n]);
        if c0.abs() >= cn.abs() {
            return false;
        }
        // (c_n p(z) - c_0 p*(z)) / z, p*(z) = z^n p(1/z): degree n - 1.
        p = (1..=n).map(|i| cn * p[i] - c0 * p[n - i]).collect();
    }
    true
}

/// All roots of `det(sI - A)` in the disk |s| < r: the roots of p(r z) in |z| < 1.
fn poles_in_disk(a: &Mat, r: f64) -> bool {
    let c = charpoly(a);
    let scaled: Vec<f64> = c
        .iter()
        .enumerate()
        .map(|(i, ci)| ci * r.powi(i as i32))
        .collect();
    schur_stable(&scaled)
}

/// All roots of `det(sI - A)` with Re(s) < 0: Routh-Hurwitz (first column positive).
fn hurwitz(a: &Mat) -> bool {
    let c = charpoly(a);
    let desc: Vec<f64> = c.iter().rev().copied().collect();
    let n = desc.len();
    let w = n.div_ceil(2);
    let mut rows = vec![
        (0..w)
            .map(|k| desc.get(2 * k).copied().unwrap_or(0.0))
            .collect::<Vec<f64>>(),
        (0..w)
            .map(|k| desc.get(2 * k + 1).copied().unwrap_or(0.0))
            .collect(),
    ];
    while rows.len() < n {
        let (r1, r2) = (&rows[rows.len() - 2], &rows[rows.len() - 1]);
        if r2[0] <= 0.0 {
            return false;
        }
        let next: Vec<f64> = (0..w)
            .map(|k| {
                let a = r1.get(k + 1).copied().unwrap_or(0.0);
                let b = r2.get(k + 1).copied().unwrap_or(0.0);
                (r2[0] * a - r1[0] * b) / r2[0]
            })
            .collect();
        rows.push(next);
    }
    rows.iter().all(|r| r[0] > 0.0)
}

#[test]
fn routh_and_schur_helpers_agree_with_hand_cases() {
    // diag(-1, -2, -9.5): Hurwitz, in |s| < 10, not in |s| < 9.
    let a = Mat::from_fn(
        3,
        3,
        |i, j| if i == j { [-1.0, -2.0, -9.5][i] } else { 0.0 },
    );
    assert!(hurwitz(&a));
    assert!(poles_in_disk(&a, 10.0));
    assert!(!poles_in_disk(&a, 9.0));
    // A pair -1 ± 3j and a pole at +0.5: not Hurwitz, in |s| < 4.
    let b = Mat::from_fn(3, 3, |i, j| match (i, j) {
        (0, 0) | (1, 1) => -1.0,
        (0, 1) => 3.0,
        (1, 0) => -3.0,
        (2, 2) => 0.5,
        _ => 0.0,
    });
    assert!(!hurwitz(&b));
    assert!(poles_in_disk(&b, 4.0));
    assert!(!poles_in_disk(&b, 3.0));
}

/// A feasible variant of the reference design: the paper's data are infeasible
/// (docs/gms/infeasibility.md); the necessary condition there excludes r <= 296.2 and
/// nothing above, and r = 2000 solves and verifies.
const FEASIBLE_R: &str = "2000";

#[test]
fn feasible_variant_is_verified_and_tracks_on_the_nonlinear_plant() {
    let t0 = std::time::Instant::now();
    let run = solve(SPEC, &[set("r", FEASIBLE_R)], &[]);

    // 1. The solve and the controller checks.
    assert!(run.outcome.verified(), "{SPEC}: solution not verified");
    // In original coordinates no check FAILS. The readings with the recovered Lyapunov
    // matrix whose tolerance (the recovery error, cond(I - PQ) ~ 1e9 here) is above the
    // 1e-6 cap "cannot be confirmed" (issue 13: this used to pass with the vacuous
    // tolerance 1e-7 cond(I - PQ)); the analysis (a fresh Lyapunov matrix, controller
    // fixed, solved and proved exactly) covers them, so the controller is verified and
    // the exit code is 0.
    let failing: Vec<&str> = run
        .controllers
        .checks
        .iter()
        .filter(|c| c.verdict == lmi::controller::Verdict::Fails)
        .map(|c| c.constraint.as_str())
        .collect();
    assert!(failing.is_empty(), "{failing:?}");
    assert!(
        run.controllers
            .checks
            .iter()
            .any(|c| c.verdict == lmi::controller::Verdict::CannotConfirm),
        "the recovered Lyapunov matrix is too inaccurate for some readings"
    );
    assert!(
        run.controllers
            .analysis
            .as_ref()
            .is_some_and(|a| a.verified)
    );
    assert!(run.controllers.verified());
    assert_eq!(run.exit_code(), 0);
    assert!(run.controllers.not_expressible.is_empty());

    let (r, r_o, zeta_o) = (
        scalar(&run, "r"),
        scalar(&run, "r_o"),
        scalar(&run, "zeta_o"),
    );
    let (m, b, ks) = (scalar(&run, "m"), scalar(&run, "b"), scalar(&run, "ks"));
    assert_eq!(
        (r, r_o, zeta_o),
        (2000.0, 20.0, 10.0),
        "the spec's Section 5 data with r = 2000"
    );

    let mut outfb = None;
    let mut kappa = None;
    for s in &run.controllers.synths {
        match s.recovered.as_ref().expect("recovered") {
            Recovered::OutputFeedback {
                controller,
                p_tilde,
                closed_loop,
                ..
            } => outfb = Some((controller.clone(), p_tilde.clone(), closed_loop.clone(), s)),
            Recovered::ScalarGain { kappa: k, .. } => kappa = Some((k.data[0], s)),
            Recovered::StateFeedback { .. } => panic!("no statefb synth in {SPEC}"),
        }
    }
    let (k, p_tilde, closed_loop, ksynth) = outfb.expect("the outfb synth K");
    let (kappa, lsynth) = kappa.expect("the pgain synth L");

    // 2. The closed loop (Sigma_LP) rebuilt from (Ac, Bc, Cc, Dc) and the plant (17)-(18):
    //    A~ = [A + B Dc C, B Cc; Bc C, Ac] (Proposition 1).
    let (a, bm, c) = (param(&run, "A"), param(&run, "B"), param(&run, "C"));
    let (ac, bc, cc, dc) = (mat(&k.ac), mat(&k.bc), mat(&k.cc), mat(&k.dc));
    let tl = a.zip(&bm.matmul(&dc).unwrap().matmul(&c).unwrap(), |x, y| x + y);
    let tr = bm.matmul(&cc).unwrap();
    let bl = bc.matmul(&c).unwrap();
    let at = Mat::from_fn(4, 4, |i, j| match (i < 2, j < 2) {
        (true, true) => tl.get(i, j),
        (true, false) => tr.get(i, j - 2),
        (false, true) => bl.get(i - 2, j),
        (false, false) => ac.get(i - 2, j - 2),
    });
    let tool = mat(&closed_loop);
    for i in 0..4 {
        for j in 0..4 {
            let (x, y) = (at.get(i, j), tool.get(i, j));
            assert!(
                (x - y).abs() <= 1e-9 * (1.0 + x.abs()),
                "closed loop ({i},{j}): rebuilt {x} vs the tool's {y}"
            );
        }
    }
    // Poles: stable and inside the disk |s| < r of (32)/(45), by Routh-Hurwitz and
    // Schur-Cohn on det(sI - A~), and by the tool's eigenvalues.
    assert!(hurwitz(&at), "closed loop not Hurwitz");
    assert!(poles_in_disk(&at, r), "closed-loop poles not in |s| < {r}");
    assert_eq!(ksynth.eigenvalues.len(), 4);
    for &(re, im) in &ksynth.eigenvalues {
        assert!(
            re < 0.0 && re.hypot(im) < r,
            "pole {re}{im:+}j outside |s| < {r}"
        );
    }
    // The observer pole A_o = -(b + kappa)/m of (15): Re < -zeta_o (28)/(41) and
    // |s| < r_o (29)/(42).
    let ao = -(b + kappa) / m;
    assert!(ao < -zeta_o && ao.abs() < r_o, "observer pole {ao}");
    assert_eq!(lsynth.eigenvalues.len(), 1);
    assert!((lsynth.eigenvalues[0].0 - ao).abs() < 1e-9 * ao.abs());
    assert_eq!(lsynth.eigenvalues[0].1, 0.0);
    let rows = |name: &str| {
        run.controllers
            .checks
            .iter()
            .filter(|c| c.constraint == name)
            .count()
    };
    for name in [
        "obs_rate", "obs_disk", "pos_disk", "pos_hinf", "spr25", "spr2627",
    ] {
        assert!(rows(name) >= 1, "no original-coordinate check of `{name}`");
    }

    // 3. One second of the nonlinear servo with this controller: sine reference of the
    //    simulator's defaults (A = 0.1 m, f = 0.5 Hz), plant = the paper's Section 5
    //    mono-stage GMS data with the spec's m, b, gamma, delta.
    let design = lmi::simulate::design(&run).expect("design");
    let plant = lmi::simulate::plant(&run, None).expect("plant");
    assert_eq!(design.kappa, kappa);
    assert_eq!(design.ks, ks);
    let spec = TrajectorySpec {
        kind: TrajectoryKind::Sine,
        amplitude: 0.1,
        frequency: 0.5,
    };
    let reference = spec.signal();
    let sc = ServoScenario {
        design: &design,
        params: &plant,
        reference: reference.as_ref(),
        disturbance: None,
        duration: 1.0,
    };
    let grid = OutputGrid::Uniform { dt: 1e-3 };
    let settings = SolverSettings::default();
    let (tr, _) = servo_trace(&sc, Variant::Observer, &grid, &settings, &mut |_| {}).unwrap();
    let (tu, _) = servo_trace(&sc, Variant::Uncompensated, &grid, &settings, &mut |_| {}).unwrap();
    let t = tr.col("t").unwrap();
    let ex = tr.col("ex").unwrap();
    let v = tr.col("v").unwrap();
    let vhat = tr.col("vhat").unwrap();
    assert!((t[t.len() - 1] - 1.0).abs() < 1e-12);
    for name in ["x", "v", "vhat", "ex", "F", "Ff", "Ffhat", "xc1", "xc2"] {
        assert!(
            tr.col(name).unwrap().iter().all(|x| x.is_finite()),
            "`{name}` not finite"
        );
    }

    // (a) Bound from Proposition 2 (Section 4.1): with the recovered controller (23)
    //     holds (checked in original coordinates above), so the Lyapunov function (24),
    //     V = x~' P~ x~ + pi v_bar^2 + z~' Lambda z~, never increases. The simulation
    //     starts with x = v = 0, x_c = 0, z^ = z = 0 and v^ = v = 0, so v_bar(0) = 0,
    //     z~(0) = 0 and x~(0) = (e_x, de_x/dt, x_c) = (0, v_d(0), 0, 0), v_d(0) = A w:
    //     V(0) = P~_22 (A w)^2, and on {x~' P~ x~ <= V(0)} |e_x| <= sqrt(V(0) (P~^-1)_11)
    //     (by (35), (P~^-1)_11 = Q_11).
    let pt = mat(&p_tilde);
    let pti = pt.inverse().expect("P~ invertible");
    let aw = 0.1 * 2.0 * std::f64::consts::PI * 0.5;
    let lyap_bound = (pt.get(1, 1) * aw * aw * pti.get(0, 0)).sqrt();
    let q = &run.outcome.solution.as_ref().unwrap().variables["Q"];
    assert!(
        (pti.get(0, 0) - q.get(0, 0)).abs() < 1e-6 * q.get(0, 0).abs(),
        "(P~^-1)_11 {} vs Q_11 {}",
        pti.get(0, 0),
        q.get(0, 0)
    );
    let peak = ex.iter().fold(0.0f64, |acc, e| acc.max(e.abs()));
    assert!(
        peak <= lyap_bound,
        "max |e_x| = {peak} m above the Lyapunov bound {lyap_bound} m"
    );
    assert!(
        peak > 1e-3,
        "the initial velocity error must excite the loop: {peak}"
    );

    // (b) The observers are exact here (exact model, matched initial states): v~ and
    //     z~ stay at zero, so e_x follows the linear closed loop (Sigma_LP) of
    //     Proposition 1 from x~(0), d x~/dt = A~ x~. Integrated here by RK4, h = 1e-4.
    let vmax = v
        .iter()
        .zip(vhat)
        .fold(0.0f64, |acc, (a, b)| acc.max((a - b).abs()));
    assert!(vmax < 1e-6, "velocity estimation error {vmax} m/s");
    let f = |x: &[f64; 4]| -> [f64; 4] {
        let mut d = [0.0; 4];
        for (i, di) in d.iter_mut().enumerate() {
            *di = (0..4).map(|j| at.get(i, j) * x[j]).sum();
        }
        d
    };
    let mut x = [0.0, aw, 0.0, 0.0];
    let h = 1e-4;
    let mut lin = vec![0.0];
    for step in 1..=10_000 {
        let k1 = f(&x);
        let add = |x: &[f64; 4], k: &[f64; 4], s: f64| std::array::from_fn(|i| x[i] + s * k[i]);
        let k2 = f(&add(&x, &k1, h / 2.0));
        let k3 = f(&add(&x, &k2, h / 2.0));
        let k4 = f(&add(&x, &k3, h));
        x = std::array::from_fn(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
        if step % 10 == 0 {
            lin.push(x[0]);
        }
    }
    let grid_rows: Vec<usize> = (0..t.len())
        .filter(|&i| tr.kind[i] == gms_sim::SampleKind::Grid)
        .collect();
    assert_eq!(grid_rows.len(), lin.len());
    let dev = grid_rows
        .iter()
        .zip(&lin)
        .fold(0.0f64, |acc, (&i, l)| acc.max((ex[i] - l).abs()));
    assert!(
        dev < 1e-6 * peak,
        "nonlinear e_x deviates from the linear closed loop by {dev} m"
    );

    // (c) Section 5: "The tracking errors decrease and are ultimately bounded." Over the
    //     last 0.1 s |e_x| must be below 10% of its peak (the slowest closed-loop pole,
    //     about -4.7, gives a factor exp(-4.7 * 0.76) = 2.8% from the peak at ~0.14 s).
    let late = t
        .iter()
        .zip(ex)
        .filter(|(tt, _)| **tt >= 0.9)
        .fold(0.0f64, |acc, (_, e)| acc.max(e.abs()));
    assert!(late < 0.1 * peak, "|e_x| = {late} m late vs peak {peak} m");

    // (d) Friction compensation pays: the uncompensated baseline's error over the
    //     last half second is more than five times larger (measured: 3.6e-2 m against
    //     4.4e-3 m, the compensated loop's transient at 0.5 s).
    let late_u = tu
        .col("t")
        .unwrap()
        .iter()
        .zip(tu.col("ex").unwrap())
        .filter(|(tt, _)| **tt >= 0.5)
        .fold(0.0f64, |acc, (_, e)| acc.max(e.abs()));
    let late_c = t
        .iter()
        .zip(ex)
        .filter(|(tt, _)| **tt >= 0.5)
        .fold(0.0f64, |acc, (_, e)| acc.max(e.abs()));
    assert!(
        late_u > 5.0 * late_c,
        "uncompensated {late_u} m vs compensated {late_c} m"
    );
    eprintln!(
        "gms_design: peak |e_x| {peak:.4e} m (Lyapunov bound {lyap_bound:.4e} m), \
         |e_x| over [0.9, 1] s {late:.4e} m, uncompensated over [0.5, 1] s {late_u:.4e} m, \
         linear-model deviation {dev:.2e} m, {:.2} s",
        t0.elapsed().as_secs_f64()
    );
}
