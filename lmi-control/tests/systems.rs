//! Tests of `lmi_control::systems` against independently known answers: hand
//! formulas for first- and second-order systems, a hand-solved Lyapunov equation,
//! a companion matrix with chosen roots, frequency-domain quadrature for H2, and the
//! vendored H∞ reference values of bench/instances (computed outside this project).

use lmi_control::systems::{
    HinfNorm, Matrix, NumError, Region, cond, controllability_gramian, damping_ratio, eigenvalues,
    freq_response, h2_norm, hinf_norm, min_eig_sym, sigma_max_at,
};
use lmi_testkit::{Random, XorShift as Rng};

fn m(rows: &[&[f64]]) -> Matrix {
    Matrix::from_rows(rows).unwrap()
}

fn rel(x: f64, y: f64) -> f64 {
    (x - y).abs() / y.abs()
}

fn hinf(a: &Matrix, b: &Matrix, c: &Matrix, d: &Matrix) -> HinfNorm {
    let h = hinf_norm(a, b, c, d).unwrap();
    // The certificate: value ≤ ‖G‖∞ < upper_bound ≤ value·(1 + 1e-8).
    assert!(h.upper_bound > h.value);
    assert!(h.upper_bound <= h.value * (1.0 + 1.0001e-8), "{h:?}");
    h
}

/// A deterministic xorshift generator, uniform in [-1, 1).
/// Matrices of uniform [-1, 1) entries from the shared generator.
trait Draw {
    fn mat(&mut self, r: usize, c: usize) -> Matrix;
}

impl Draw for Rng {
    fn mat(&mut self, r: usize, c: usize) -> Matrix {
        Matrix::new(r, c, (0..r * c).map(|_| self.uniform()).collect()).unwrap()
    }
}

fn second_order(wn: f64, zeta: f64, gain: f64) -> (Matrix, Matrix, Matrix) {
    // Controllable canonical form of gain·ωₙ²/(s² + 2ζωₙ s + ωₙ²).
    (
        m(&[&[0.0, 1.0], &[-wn * wn, -2.0 * zeta * wn]]),
        m(&[&[0.0], &[1.0]]),
        m(&[&[gain * wn * wn, 0.0]]),
    )
}

#[test]
fn hinf_first_order_is_one_over_a_at_dc() {
    // |1/(jω + a)| = 1/sqrt(ω² + a²) is largest at ω = 0: ‖G‖∞ = 1/a (hand).
    for &a in &[2.0, 0.1, 50.0, 1e-3] {
        let h = hinf(&m(&[&[-a]]), &m(&[&[1.0]]), &m(&[&[1.0]]), &m(&[&[0.0]]));
        assert!(rel(h.value, 1.0 / a) < 1e-12, "a={a}: {h:?}");
        assert!(h.peak_frequency.abs() <= 1e-6 * a, "a={a}: {h:?}");
    }
}

#[test]
fn hinf_second_order_resonance_peak() {
    // For ζ < 1/√2 the peak of |ωₙ²/(s² + 2ζωₙs + ωₙ²)| is 1/(2ζ√(1−ζ²)) at
    // ω = ωₙ√(1−2ζ²) (hand: minimize |1 − u² + 2jζu|² over u = ω/ωₙ).
    for &(wn, zeta) in &[
        (3.0, 0.1),
        (1.0, 0.05),
        (10.0, 0.3),
        (0.5, 0.01),
        (2.0, 0.6),
    ] {
        let (a, b, c) = second_order(wn, zeta, 1.0);
        let h = hinf(&a, &b, &c, &m(&[&[0.0]]));
        let peak = 1.0 / (2.0 * zeta * (1.0 - zeta * zeta).sqrt());
        let w = wn * (1.0 - 2.0 * zeta * zeta).sqrt();
        assert!(rel(h.value, peak) < 1e-10, "wn={wn} zeta={zeta}: {h:?}");
        assert!(
            rel(h.peak_frequency, w) < 1e-4,
            "wn={wn} zeta={zeta}: {h:?}"
        );
    }
    // ζ ≥ 1/√2: no resonance, the maximum is the DC gain 1.
    let (a, b, c) = second_order(4.0, 0.9, 1.0);
    let h = hinf(&a, &b, &c, &m(&[&[0.0]]));
    assert!(rel(h.value, 1.0) < 1e-12, "{h:?}");
}

#[test]
fn hinf_mimo_diagonal_is_max_of_channels() {
    // diag(1/(s + 1), 2·ωₙ²/(s² + 2ζωₙ s + ωₙ²)) with ζ = 0.2: the singular values
    // of a diagonal G(jω) are the channel magnitudes, so ‖G‖∞ = max(1, 2/(2ζ√(1−ζ²))).
    let (a2, b2, c2) = second_order(5.0, 0.2, 2.0);
    let a = m(&[
        &[-1.0, 0.0, 0.0],
        &[0.0, a2.get(0, 0), a2.get(0, 1)],
        &[0.0, a2.get(1, 0), a2.get(1, 1)],
    ]);
    let b = m(&[&[1.0, 0.0], &[0.0, b2.get(0, 0)], &[0.0, b2.get(1, 0)]]);
    let c = m(&[&[1.0, 0.0, 0.0], &[0.0, c2.get(0, 0), c2.get(0, 1)]]);
    let d = Matrix::zeros(2, 2);
    let h = hinf(&a, &b, &c, &d);
    let expect = 2.0 / (2.0 * 0.2 * (1.0f64 - 0.04).sqrt());
    assert!(rel(h.value, expect) < 1e-10, "{h:?}");
    assert!(rel(h.peak_frequency, 5.0 * (1.0f64 - 0.08).sqrt()) < 1e-4);
    // Swapping which channel dominates: scale channel 1 up to 10.
    let c_big = m(&[&[10.0, 0.0, 0.0], &[0.0, c2.get(0, 0), c2.get(0, 1)]]);
    let h = hinf(&a, &b, &c_big, &d);
    assert!(rel(h.value, 10.0) < 1e-12, "{h:?}");
}

#[test]
fn hinf_with_feedthrough() {
    // G = d + 1/(s + a): |G(jω)|² = ((da + 1)² + d²ω²)/(a² + ω²) is monotonic in ω²,
    // so ‖G‖∞ = max(|d + 1/a|, |d|) (hand), at ω = 0 or approached as ω → ∞.
    let one = m(&[&[1.0]]);
    let a = m(&[&[-1.0]]);
    let h = hinf(&a, &one, &one, &m(&[&[-0.2]]));
    assert!(rel(h.value, 0.8) < 1e-12, "{h:?}");
    assert!(h.peak_frequency.abs() < 1e-6);
    let h = hinf(&a, &one, &one, &m(&[&[-3.0]]));
    assert!(rel(h.value, 3.0) < 1e-12, "{h:?}");
    assert_eq!(h.peak_frequency, f64::INFINITY);
    // G = [1/(s + 1), 0.5] (1 x 2, DᵀD − γ²I has a γ²-only direction):
    // σ_max = sqrt(1/(ω² + 1) + 0.25), largest at ω = 0: sqrt(1.25).
    let b = m(&[&[1.0, 0.0]]);
    let h = hinf(&a, &b, &one, &m(&[&[0.0, 0.5]]));
    assert!(rel(h.value, 1.25f64.sqrt()) < 1e-12, "{h:?}");
    // A resonance on top of a feedthrough: G = 0.5 + ωₙ²/(s² + 2ζωₙ s + ωₙ²)
    // with ζ = 0.05, ωₙ = 1. |G|² = |0.5 + 1/(1 − u² + 0.1ju)|²; its maximum is
    // found by a dense scan refined by golden section (a second, independent method).
    let (a2, b2, c2) = second_order(1.0, 0.05, 1.0);
    let d2 = m(&[&[0.5]]);
    let h = hinf(&a2, &b2, &c2, &d2);
    let g = |u: f64| {
        let (re, im) = (1.0 - u * u, 0.1 * u);
        let den = re * re + im * im;
        let (gr, gi) = (0.5 + re / den, -im / den);
        (gr * gr + gi * gi).sqrt()
    };
    let mut best = (0.0, 0.0);
    for k in 0..200_000 {
        let u = k as f64 * 1e-5;
        if g(u) > best.1 {
            best = (u, g(u));
        }
    }
    let (mut lo, mut hi) = (best.0 - 1e-5, best.0 + 1e-5);
    for _ in 0..200 {
        let m1 = lo + (hi - lo) * 0.381_966_011_250_105;
        let m2 = hi - (hi - lo) * 0.381_966_011_250_105;
        if g(m1) < g(m2) {
            lo = m1;
        } else {
            hi = m2;
        }
    }
    let scan = g(0.5 * (lo + hi));
    assert!(rel(h.value, scan) < 1e-10, "{h:?} vs scan {scan}");
    assert!((h.peak_frequency - 0.5 * (lo + hi)).abs() < 1e-4);
}

fn json_matrix(v: &serde_json::Value) -> Matrix {
    let rows: Vec<Vec<f64>> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            r.as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect()
        })
        .collect();
    Matrix::from_rows(&rows).unwrap()
}

#[test]
fn hinf_matches_vendored_references() {
    // bench/instances/hinf_n*.json: `reference.hinf_norm` was computed outside this
    // project by an independent Hamiltonian method plus a frequency sweep.
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../bench/instances");
    for name in [
        "hinf_n005",
        "hinf_n010",
        "hinf_n020",
        "hinf_n040",
        "hinf_n080",
    ] {
        let text = std::fs::read_to_string(dir.join(format!("{name}.json"))).unwrap();
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        let data = &v["data"];
        let (a, b, c, d) = (
            json_matrix(&data["A"]),
            json_matrix(&data["B"]),
            json_matrix(&data["C"]),
            json_matrix(&data["D"]),
        );
        let reference = v["reference"]["hinf_norm"].as_f64().unwrap();
        let h = hinf(&a, &b, &c, &d);
        assert!(
            rel(h.value, reference) < 1e-8,
            "{name}: {} vs reference {reference} ({h:?})",
            h.value
        );
        // The reported peak frequency really attains the value.
        if h.peak_frequency.is_finite() {
            let s = sigma_max_at(&a, &b, &c, &d, h.peak_frequency).unwrap();
            assert_eq!(s, h.value, "{name}");
        }
    }
}

#[test]
fn hinf_rejects_unstable_and_bad_input() {
    let one = m(&[&[1.0]]);
    let zero = m(&[&[0.0]]);
    assert!(matches!(
        hinf_norm(&m(&[&[0.5]]), &one, &one, &zero),
        Err(NumError::NotHurwitz { .. })
    ));
    // An integrator: a pole on the imaginary axis, infinite norm.
    assert!(matches!(
        hinf_norm(&m(&[&[0.0]]), &one, &one, &zero),
        Err(NumError::NotHurwitz { .. })
    ));
    // An undamped oscillator.
    let (a, b, c) = second_order(2.0, 0.0, 1.0);
    assert!(matches!(
        hinf_norm(&a, &b, &c, &zero),
        Err(NumError::NotHurwitz { .. })
    ));
    assert!(matches!(
        hinf_norm(&m(&[&[-1.0]]), &m(&[&[1.0], &[1.0]]), &one, &zero),
        Err(NumError::Shape { .. })
    ));
    assert!(matches!(
        hinf_norm(&m(&[&[-1.0]]), &one, &one, &Matrix::zeros(2, 1)),
        Err(NumError::Shape { .. })
    ));
    assert!(matches!(
        hinf_norm(&m(&[&[f64::NAN]]), &one, &one, &zero),
        Err(NumError::NonFinite { .. })
    ));
    // No outputs: the norm of an empty transfer matrix is 0.
    let h = hinf_norm(
        &m(&[&[-1.0]]),
        &one,
        &Matrix::zeros(0, 1),
        &Matrix::zeros(0, 1),
    )
    .unwrap();
    assert_eq!(h.value, 0.0);
}

#[test]
fn freq_response_first_order() {
    // 1/(a + jω) = (a − jω)/(a² + ω²) (hand).
    let (a, w) = (2.0, 3.0);
    let (re, im) =
        freq_response(&m(&[&[-a]]), &m(&[&[1.0]]), &m(&[&[1.0]]), &m(&[&[0.0]]), w).unwrap();
    assert!((re.get(0, 0) - a / 13.0).abs() < 1e-15);
    assert!((im.get(0, 0) + w / 13.0).abs() < 1e-15);
}

#[test]
fn h2_first_order_and_hand_lyapunov() {
    // ‖1/(s + a)‖₂² = ∫₀^∞ e^{−2at} dt = 1/(2a) (hand).
    for &a in &[0.5, 2.0, 100.0] {
        let h2 = h2_norm(&m(&[&[-a]]), &m(&[&[1.0]]), &m(&[&[1.0]])).unwrap();
        assert!(rel(h2, 1.0 / (2.0 * a).sqrt()) < 1e-14, "a={a}");
    }
    // A = [0 1; −2 −3], B = [0; 1]: A W + W Aᵀ + B Bᵀ = 0 solved by hand gives
    // w12 = 0, w22 = 1/6, w11 = w22/2 = 1/12; with C = [1 0], ‖G‖₂² = w11 = 1/12
    // (also 1/(2 a0 a1) for 1/(s² + a1 s + a0)).
    let a = m(&[&[0.0, 1.0], &[-2.0, -3.0]]);
    let b = m(&[&[0.0], &[1.0]]);
    let w = controllability_gramian(&a, &b).unwrap();
    let expect = [1.0 / 12.0, 0.0, 0.0, 1.0 / 6.0];
    for (x, e) in w.data.iter().zip(expect) {
        assert!((x - e).abs() < 1e-15, "{w:?}");
    }
    let h2 = h2_norm(&a, &b, &m(&[&[1.0, 0.0]])).unwrap();
    assert!(rel(h2, (1.0f64 / 12.0).sqrt()) < 1e-14);
    assert!(matches!(
        h2_norm(&m(&[&[1.0]]), &m(&[&[1.0]]), &m(&[&[1.0]])),
        Err(NumError::NotHurwitz { .. })
    ));
}

/// ‖G‖₂² = (1/π) ∫₀^∞ ‖G(jω)‖_F² dω by composite Simpson after ω = s·tan θ.
fn h2_by_quadrature(a: &Matrix, b: &Matrix, c: &Matrix, s: f64) -> f64 {
    let d = Matrix::zeros(c.rows, b.cols);
    let cb = c.matmul(b).unwrap();
    let f = |theta: f64| -> f64 {
        if theta >= std::f64::consts::FRAC_PI_2 {
            // ω²‖G(jω)‖_F² → ‖CB‖_F² and dω = s·sec²θ dθ = (s² + ω²)/s dθ.
            return cb.norm_fro().powi(2) / s;
        }
        let w = s * theta.tan();
        let (re, im) = freq_response(a, b, c, &d, w).unwrap();
        (re.norm_fro().powi(2) + im.norm_fro().powi(2)) * (s * s + w * w) / s
    };
    let n = 8_000;
    let h = std::f64::consts::FRAC_PI_2 / n as f64;
    let mut sum = f(0.0) + f(std::f64::consts::FRAC_PI_2);
    for k in 1..n {
        sum += if k % 2 == 1 { 4.0 } else { 2.0 } * f(k as f64 * h);
    }
    (sum * h / 3.0 / std::f64::consts::PI).sqrt()
}

#[test]
fn h2_matches_frequency_domain_quadrature() {
    // Random stable systems, n = 8 (Kronecker path) and n = 45 (sign-function path).
    let mut rng = Rng(0x2545f4914f6cdd1d);
    for &n in &[8usize, 45] {
        let a0 = rng.mat(n, n);
        let shift = eigenvalues(&a0)
            .unwrap()
            .iter()
            .fold(f64::NEG_INFINITY, |x, e| x.max(e.0));
        let a = a0.sub(&Matrix::eye(n).scale(shift + 1.0)).unwrap();
        let b = rng.mat(n, 2);
        let c = rng.mat(3, n);
        let h2 = h2_norm(&a, &b, &c).unwrap();
        let q = h2_by_quadrature(&a, &b, &c, 2.0);
        assert!(rel(h2, q) < 1e-7, "n={n}: {h2} vs quadrature {q}");
    }
}

#[test]
fn eigenvalues_of_companion_matrix() {
    // Roots −3, −2, −1, 1 ± 2j: coefficients of Π (s − rᵢ) by polynomial
    // multiplication, companion matrix in the last-row form.
    let mut poly = vec![1.0]; // highest degree first
    let mul = |p: &[f64], q: &[f64]| {
        let mut out = vec![0.0; p.len() + q.len() - 1];
        for (i, x) in p.iter().enumerate() {
            for (j, y) in q.iter().enumerate() {
                out[i + j] += x * y;
            }
        }
        out
    };
    for f in [
        vec![1.0, 3.0],
        vec![1.0, 2.0],
        vec![1.0, 1.0],
        vec![1.0, -2.0, 5.0],
    ] {
        poly = mul(&poly, &f);
    }
    let n = poly.len() - 1;
    let mut a = Matrix::zeros(n, n);
    for i in 0..n - 1 {
        a.set(i, i + 1, 1.0);
    }
    for j in 0..n {
        a.set(n - 1, j, -poly[n - j]);
    }
    let ev = eigenvalues(&a).unwrap();
    let expect = [
        (-3.0, 0.0),
        (-2.0, 0.0),
        (-1.0, 0.0),
        (1.0, -2.0),
        (1.0, 2.0),
    ];
    assert_eq!(ev.len(), 5);
    for (x, e) in ev.iter().zip(expect) {
        assert!(
            (x.0 - e.0).abs() < 1e-10 && (x.1 - e.1).abs() < 1e-10,
            "{ev:?}"
        );
    }
}

#[test]
fn region_margins_by_hand() {
    let disk = Region::Disk {
        center: -1.0,
        radius: 2.0,
    };
    assert!((disk.margin(-1.0, 1.0) - 1.0).abs() < 1e-15);
    assert!((disk.margin(2.0, 0.0) + 1.0).abs() < 1e-15);
    let hp = Region::HalfPlane { alpha: 0.5 };
    assert_eq!(hp.margin(-2.0, 7.0), 1.5);
    assert_eq!(hp.margin(0.0, 0.0), -0.5);
    let sec = Region::Sector {
        theta: std::f64::consts::FRAC_PI_4,
    };
    // Distance from −1 to the line x + y = 0 is 1/√2; −1 + j lies on the boundary.
    assert!((sec.margin(-1.0, 0.0) - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-15);
    assert!(sec.margin(-1.0, 1.0).abs() < 1e-15);
    assert!(sec.margin(-1.0, -1.5) < 0.0);
    assert!(sec.margin(1.0, 0.0) < 0.0);
    let strip = Region::Strip {
        left: -3.0,
        right: -1.0,
    };
    assert_eq!(strip.margin(-2.0, 5.0), 1.0);
    assert_eq!(strip.margin(0.0, 0.0), -1.0);
    assert_eq!(strip.margin(-3.5, 0.0), -0.5);
    assert_eq!(strip.min_margin(&[(-2.0, 0.0), (-1.25, 3.0)]), 0.25);
    // The sector and the damping ratio agree: damping cos θ is the boundary.
    let z = damping_ratio(-1.0, 1.0);
    assert!((z - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-15);
}

#[test]
fn min_eig_and_cond_by_hand() {
    // [[2, 1], [1, 2]] has eigenvalues 1 and 3.
    assert!((min_eig_sym(&m(&[&[2.0, 1.0], &[1.0, 2.0]])).unwrap() - 1.0).abs() < 1e-15);
    assert!((min_eig_sym(&m(&[&[0.0, 1.0], &[1.0, 0.0]])).unwrap() + 1.0).abs() < 1e-15);
    assert!((cond(&m(&[&[1.0, 0.0], &[0.0, 1e-3]])).unwrap() - 1e3).abs() < 1e-9);
    // [[1, 1], [0, 1]]: σ² = (3 ± √5)/2, cond = (3 + √5)/2.
    let k = cond(&m(&[&[1.0, 1.0], &[0.0, 1.0]])).unwrap();
    assert!((k - (3.0 + 5f64.sqrt()) / 2.0).abs() < 1e-13);
    assert_eq!(
        cond(&m(&[&[1.0, 2.0], &[2.0, 4.0]])).unwrap(),
        f64::INFINITY
    );
    assert!(min_eig_sym(&Matrix::zeros(2, 3)).is_err());
}
