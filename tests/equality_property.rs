//! Property test of linear equality constraints through the whole pipeline (spec text →
//! parse → compile with exact elimination → Clarabel → verification → certificates),
//! over random small problems whose equality coefficients span 1e-12 … 1e12 (mantissa
//! in [1, 10), decimal exponent uniform in −12..=12, random sign). Deterministic: a
//! splitmix64 generator with fixed seeds; every failure message names the family, the
//! case, its seed and the spec text.
//!
//! Where the truth comes from (never from the solver):
//! - feasible family: a random point `x*` (2–6 scalar unknowns, values 1e-6 … 1e6) and
//!   1–4 rows `a_i·x = fl(a_i·x*)`. The last `m` unknowns ("free") carry no bound and
//!   their `m x m` coefficient block is checked nonsingular in exact rational
//!   arithmetic, so for `x_B = x*_B` (strictly inside the bounds of the other unknowns,
//!   a box or a 2x2 PSD block `[w, x − c; x − c, w] ⪰ 0`) the free unknowns solve the
//!   equalities exactly whatever the rounding of the right-hand sides: the problem is
//!   feasible, and bounded (the free unknowns are affine in the bounded ones). So it is
//!   never proved infeasible, and whenever it is reported verified every equality
//!   residual, recomputed HERE in exact rationals at the reported (rounded `f64`)
//!   point, is at most 1e-9 of the size of its terms `|c₀| + Σ|cₖxₖ|`;
//! - inconsistent family: equalities inconsistent by construction (a row and the same
//!   row times ±2^j — exact in `f64` — with another right-hand side; three rows with
//!   `row₃ = row₁ + row₂` coefficient by coefficient, exact by the choice of short
//!   binary mantissas, and `rhs₃ ≠ rhs₁ + rhs₂`; an overdetermined random system), each
//!   confirmed by an exact rational rank test `rank(A) < rank([A | b])`. Such a problem
//!   is never reported verified (exit code ≠ 0), and exit code 3 comes with a valid
//!   certificate check.
//!
//! Every spec writes its numbers with `{:?}` (shortest round trip), and the test checks
//! that the compiled rows carry exactly the intended coefficients bit for bit.

use lmi::pipeline::{self, Run, RunFailure};
use lmi_dsl::ir::Relation;
use num_rational::BigRational;
use num_traits::{Signed, ToPrimitive, Zero};

// ---- deterministic generator ---------------------------------------------------------

/// splitmix64 (Steele, Lea, Flood 2014).
use lmi_testkit::{Random, SplitMix as Rng};

/// The draws of the equality cases.
trait Draws {
    fn spread(&mut self, lo: i32, hi: i32) -> f64;
    fn coef(&mut self) -> f64;
}

impl Draws for Rng {
    /// `±m·10^e`, mantissa `m` uniform in [1, 10), `e` uniform in `lo..=hi`.
    fn spread(&mut self, lo: i32, hi: i32) -> f64 {
        let m = 1.0 + 9.0 * self.unit();
        let e = self.int(lo as i64, hi as i64) as i32;
        self.sign() * m * 10f64.powi(e)
    }

    /// An equality coefficient: `±[1,10)·10^(−12..=12)`.
    fn coef(&mut self) -> f64 {
        self.spread(-12, 12)
    }
}

/// The seed of case `case` of a family (printed by every failure).
fn case_seed(base: u64, case: usize) -> u64 {
    base ^ (case as u64).wrapping_mul(0xD1B5_4A32_D192_ED03)
}

// ---- exact arithmetic ----------------------------------------------------------------

fn q(x: f64) -> BigRational {
    BigRational::from_float(x).unwrap_or_else(|| panic!("non-finite number {x}"))
}

/// The rank of a matrix of rationals (Gaussian elimination, exact).
fn rank(mut rows: Vec<Vec<BigRational>>) -> usize {
    let cols = rows.first().map_or(0, Vec::len);
    let mut r = 0;
    for c in 0..cols {
        let Some(p) = (r..rows.len()).find(|&i| !rows[i][c].is_zero()) else {
            continue;
        };
        rows.swap(r, p);
        let (top, bottom) = rows.split_at_mut(r + 1);
        let pivot = &top[r];
        for row in bottom {
            if row[c].is_zero() {
                continue;
            }
            let f = &row[c] / &pivot[c];
            for (v, p) in row[c..].iter_mut().zip(&pivot[c..]) {
                *v -= &f * p;
            }
        }
        r += 1;
    }
    r
}

/// One equality row `Σ a_k x_k == b` over unknowns `x0 … x{n-1}` (dense, zeros allowed).
#[derive(Clone, Debug)]
struct Row {
    a: Vec<f64>,
    b: f64,
}

/// `rank(A) < rank([A | b])`, exactly: the rows have no common solution.
fn inconsistent(rows: &[Row]) -> bool {
    let a: Vec<Vec<BigRational>> = rows
        .iter()
        .map(|r| r.a.iter().map(|&v| q(v)).collect())
        .collect();
    let ab: Vec<Vec<BigRational>> = rows
        .iter()
        .map(|r| r.a.iter().chain([&r.b]).map(|&v| q(v)).collect())
        .collect();
    rank(a) < rank(ab)
}

/// The exact residual `Σ a_k x_k − b` and the size of its terms `|b| + Σ|a_k x_k|`.
fn residual(row: &Row, x: &[f64]) -> (BigRational, BigRational) {
    let mut r = -q(row.b);
    let mut size = q(row.b).abs();
    for (&a, &xk) in row.a.iter().zip(x) {
        let t = q(a) * q(xk);
        size += t.abs();
        r += t;
    }
    (r, size)
}

// ---- spec text -------------------------------------------------------------------------

/// `Σ c_k·x_k` (zero coefficients skipped), every number in shortest round-trip form.
fn terms_text(a: &[f64]) -> String {
    let mut s = String::new();
    for (k, &c) in a.iter().enumerate() {
        if c == 0.0 {
            continue;
        }
        if s.is_empty() {
            s = format!("{c:?}*x{k}");
        } else if c < 0.0 {
            s += &format!(" - {:?}*x{k}", -c);
        } else {
            s += &format!(" + {c:?}*x{k}");
        }
    }
    assert!(!s.is_empty(), "a row without terms");
    s
}

/// `x_k ± |c|` (the offset exact: only its sign is moved).
fn shifted(k: usize, c: f64) -> String {
    if c < 0.0 {
        format!("x{k} + {:?}", -c)
    } else {
        format!("x{k} - {c:?}")
    }
}

/// A bound keeping `x_k` within `w` of `c` (strictly inside at `c`): two scalar
/// inequalities, or the 2x2 PSD block `[w, x − c; x − c, w] ⪰ 0` (`|x − c| ≤ w`).
fn bound_text(rng: &mut Rng, k: usize, c: f64, w: f64) -> String {
    if rng.chance(0.5) {
        format!(
            "lmi lo{k}: x{k} >= {:?};\nlmi hi{k}: x{k} <= {:?};\n",
            c - w,
            c + w
        )
    } else {
        let d = shifted(k, c);
        format!("lmi bnd{k}: [{w:?}, {d}; {d}, {w:?}] >= 0;\n")
    }
}

fn header(n: usize) -> String {
    let names: Vec<String> = (0..n).map(|k| format!("x{k}")).collect();
    format!("var {}: scalar;\n", names.join(", "))
}

fn rows_text(rows: &[Row]) -> String {
    rows.iter()
        .enumerate()
        .map(|(i, r)| format!("lmi e{i}: {} == {:?};\n", terms_text(&r.a), r.b))
        .collect()
}

/// A random objective over the unknowns (or none), coefficients `±[1,10)·10^(−2..=2)`.
fn objective_text(rng: &mut Rng, n: usize) -> String {
    if rng.chance(0.5) {
        return String::new();
    }
    let mut c: Vec<f64> = (0..n)
        .map(|_| {
            if rng.chance(0.5) {
                rng.spread(-2, 2)
            } else {
                0.0
            }
        })
        .collect();
    if c.iter().all(|v| *v == 0.0) {
        c[rng.int(0, n as i64 - 1) as usize] = rng.spread(-2, 2);
    }
    let sense = if rng.chance(0.5) {
        "minimize"
    } else {
        "maximize"
    };
    format!("{sense} {};\n", terms_text(&c))
}

// ---- running and checking ------------------------------------------------------------

/// Solves the spec text with the real pipeline; `None` when the solver could not be
/// set up (reported as exit code 4, never as verified). Input errors are test bugs.
fn run(tag: &str, text: &str) -> Option<Run> {
    match pipeline::solve_text("property.lmi", text, &[], &[]) {
        Ok(r) => Some(r),
        Err(RunFailure::Input(c)) => panic!("{tag}: input errors {:?}\n{text}", c.diagnostics),
        Err(RunFailure::Options(_, m)) => panic!("{tag}: options {m:?}\n{text}"),
        Err(RunFailure::Solver(_, _)) => None,
    }
}

/// The compiled equality `e{i}` is `Σ a_k x_k − b` bit for bit (so the truth computed
/// here is about the problem that was solved).
fn check_compiled_rows(tag: &str, text: &str, run: &Run, rows: &[Row]) {
    let p = run.compilation.problem.as_ref().unwrap();
    let id = |k: usize| {
        let name = format!("x{k}");
        p.decls.iter().find(|d| d.name == name).unwrap().first
    };
    for (i, row) in rows.iter().enumerate() {
        let name = format!("e{i}");
        let c = p
            .constraints
            .iter()
            .find(|c| c.name == name)
            .unwrap_or_else(|| panic!("{tag}: no compiled `{name}`\n{text}"));
        assert_eq!(c.relation, Relation::Eq, "{tag}: `{name}`\n{text}");
        let e = c.matrix.get(0, 0);
        let mut want: Vec<(usize, f64)> = (0..row.a.len())
            .filter(|&k| row.a[k] != 0.0)
            .map(|k| (id(k), row.a[k]))
            .collect();
        want.sort_by_key(|t| t.0);
        let mut got = e.terms.clone();
        got.sort_by_key(|t| t.0);
        assert!(
            (e.constant == -row.b || (row.b == 0.0 && e.constant == 0.0))
                && got.len() == want.len()
                && got
                    .iter()
                    .zip(&want)
                    .all(|(g, w)| g.0 == w.0 && g.1.to_bits() == w.1.to_bits()),
            "{tag}: `{name}` compiled as {e:?}, intended {row:?}\n{text}"
        );
    }
}

/// The reported point's value of every unknown `x0 … x{n-1}`.
fn point(run: &Run, n: usize) -> Vec<f64> {
    let sol = run
        .outcome
        .solution
        .as_ref()
        .expect("a verified run has a point");
    (0..n)
        .map(|k| sol.variables[&format!("x{k}")].data[0])
        .collect()
}

/// Every equality holds at the reported point within 1e-9 of the size of its terms,
/// exactly: `10⁹·|r| ≤ |b| + Σ|a_k x_k|` in rationals.
fn check_residuals(tag: &str, text: &str, run: &Run, rows: &[Row]) {
    let x = point(run, rows[0].a.len());
    assert!(
        x.iter().all(|v| v.is_finite()),
        "{tag}: verified point not finite: {x:?}\n{text}"
    );
    let billion = BigRational::from_integer(1_000_000_000.into());
    for (i, row) in rows.iter().enumerate() {
        let (r, size) = residual(row, &x);
        assert!(
            r.abs() * &billion <= size,
            "{tag}: verified point violates e{i}: residual {:e} vs terms {:e} \
             (relative {:e}); point {x:?}\n{text}",
            r.to_f64().unwrap_or(f64::NAN),
            size.to_f64().unwrap_or(f64::NAN),
            (r.abs() / &size).to_f64().unwrap_or(f64::NAN),
        );
    }
}

#[derive(Default, Debug)]
struct Tally {
    cases: usize,
    verified: usize,
    exit3: usize,
    other: usize,
    no_setup: usize,
}

// ---- feasible family -----------------------------------------------------------------

const FEASIBLE_CASES: usize = 150;

/// One feasible case: the spec text and its equality rows.
fn feasible_case(rng: &mut Rng) -> (String, Vec<Row>) {
    let n = rng.int(2, 6) as usize;
    let m = rng.int(1, 4.min(n as i64 - 1)) as usize;
    let free0 = n - m; // x{free0} … x{n-1} are free, the others bounded
    let xs: Vec<f64> = (0..n).map(|_| rng.spread(-6, 6)).collect();
    let rows = loop {
        let rows: Vec<Row> = (0..m)
            .map(|i| {
                let a: Vec<f64> = (0..n)
                    .map(|k| {
                        // Row i always has its own free unknown; others at random.
                        if k == free0 + i || rng.chance(0.7) {
                            rng.coef()
                        } else {
                            0.0
                        }
                    })
                    .collect();
                let b = a.iter().zip(&xs).map(|(a, x)| a * x).sum();
                Row { a, b }
            })
            .collect();
        // The free block nonsingular, exactly: the free unknowns solve the rows for
        // any value of the bounded ones, whatever the rounding of b.
        let block: Vec<Vec<BigRational>> = rows
            .iter()
            .map(|r| r.a[free0..].iter().map(|&v| q(v)).collect())
            .collect();
        if rank(block) == m {
            break rows;
        }
    };
    let mut text = header(n);
    text += &rows_text(&rows);
    for (k, &c) in xs.iter().enumerate().take(free0) {
        let w = c.abs().max(1.0) * (0.5 + 1.5 * rng.unit());
        text += &bound_text(rng, k, c, w);
    }
    text += &objective_text(rng, n);
    (text, rows)
}

#[test]
fn consistent_equalities_verify_with_small_exact_residuals() {
    let mut t = Tally::default();
    for case in 0..FEASIBLE_CASES {
        let seed = case_seed(0x5EED_F0E5_1B1E_0001, case);
        let tag = format!("feasible case {case} (seed {seed:#018x})");
        let (text, rows) = feasible_case(&mut Rng(seed));
        t.cases += 1;
        let Some(r) = run(&tag, &text) else {
            t.no_setup += 1;
            continue;
        };
        check_compiled_rows(&tag, &text, &r, &rows);
        assert!(
            r.exit_code() != 3 && !r.outcome.infeasible_proved(),
            "{tag}: a feasible problem (by construction) proved infeasible\n{text}"
        );
        if r.outcome.verified() {
            t.verified += 1;
            assert_eq!(r.exit_code(), 0, "{tag}: verified with exit code\n{text}");
            check_residuals(&tag, &text, &r, &rows);
        } else {
            t.other += 1;
        }
    }
    eprintln!("feasible family: {t:?}");
    // Not vacuous: most of these small problems are solved and verified.
    assert!(
        2 * t.verified >= t.cases,
        "only {} of {} feasible cases verified",
        t.verified,
        t.cases
    );
}

// ---- inconsistent family ---------------------------------------------------------------

const INCONSISTENT_CASES: usize = 150;

/// A right-hand side other than `b`: relatively off by `10^−u`, `u` in 0..=12, or by
/// one unit in the last place.
fn other_rhs(rng: &mut Rng, b: f64) -> f64 {
    let scale = b.abs().max(f64::MIN_POSITIVE);
    let b2 = if rng.chance(0.2) && b != 0.0 {
        // One unit in the last place away from or towards zero (b is finite, nonzero).
        let bits = b.to_bits();
        f64::from_bits(if rng.chance(0.5) { bits + 1 } else { bits - 1 })
    } else {
        let u = rng.int(0, 12) as i32;
        b + rng.sign() * scale * 10f64.powi(-u) * (1.0 + rng.unit())
    };
    if b2 == b { b + scale } else { b2 }
}

/// A short binary number: `±(24-bit mantissa)` near the wide coefficient distribution.
fn short_coef(rng: &mut Rng) -> f64 {
    (rng.coef() as f32) as f64
}

/// One inconsistent case: the spec text, its rows and which construction.
fn inconsistent_case(rng: &mut Rng) -> (String, Vec<Row>, &'static str) {
    let kind = rng.int(0, 2);
    let (n, mut rows, what) = match kind {
        0 => {
            // A row and ±2^j times it (exact), with another right-hand side.
            let n = rng.int(1, 6) as usize;
            let a: Vec<f64> = (0..n).map(|_| rng.coef()).collect();
            let b = rng.spread(-6, 6);
            let s = rng.sign() * 2f64.powi(rng.int(-30, 30) as i32);
            let a2: Vec<f64> = a.iter().map(|v| s * v).collect();
            let b2 = other_rhs(rng, s * b);
            let mut rows = vec![Row { a, b }, Row { a: a2, b: b2 }];
            // Up to two further random rows.
            for _ in 0..rng.int(0, 2) {
                let a = (0..n).map(|_| rng.coef()).collect();
                rows.push(Row {
                    a,
                    b: rng.spread(-6, 6),
                });
            }
            (n, rows, "scaled duplicate")
        }
        1 => {
            // row₃ = row₁ + row₂ exactly: a₁ has a 24-bit mantissa, a₂ = a₁·t with
            // t = ±m·2^e (m < 2^12), so a₁ + a₂ = a₁(1 + t) needs at most 24 + 21 bits.
            let n = rng.int(2, 6) as usize;
            let a1: Vec<f64> = (0..n).map(|_| short_coef(rng)).collect();
            let a2: Vec<f64> = a1
                .iter()
                .map(|&v| {
                    let t =
                        rng.sign() * rng.int(1, 4095) as f64 * 2f64.powi(rng.int(-20, 8) as i32);
                    v * t
                })
                .collect();
            let a3: Vec<f64> = a1.iter().zip(&a2).map(|(x, y)| x + y).collect();
            for k in 0..n {
                assert!(
                    q(a3[k]) == q(a1[k]) + q(a2[k]),
                    "construction: a₁ + a₂ not exact"
                );
            }
            let b1 = rng.spread(-6, 6);
            let b2 = rng.spread(-6, 6);
            let b3 = other_rhs(rng, b1 + b2);
            let mut rows = vec![
                Row { a: a1, b: b1 },
                Row { a: a2, b: b2 },
                Row { a: a3, b: b3 },
            ];
            // Sometimes the sum row first (the elimination takes fewest terms first).
            if rng.chance(0.5) {
                rows.rotate_right(1);
            }
            (n, rows, "sum row")
        }
        _ => {
            // An overdetermined random system: n + 1 rows in n unknowns.
            let n = rng.int(1, 3) as usize;
            let rows = (0..=n)
                .map(|_| Row {
                    a: (0..n).map(|_| rng.coef()).collect(),
                    b: rng.spread(-6, 6),
                })
                .collect();
            (n, rows, "overdetermined")
        }
    };
    // The truth, exactly; a construction that happens to be consistent (a rounding of
    // `other_rhs` onto the exact sum, a singular random system) gets another rhs.
    while !inconsistent(&rows) {
        let last = rows.len() - 1;
        rows[last].b = other_rhs(rng, rows[last].b);
    }
    let mut text = header(n);
    text += &rows_text(&rows);
    for k in 0..n {
        let c = rng.spread(-6, 6);
        let w = c.abs().max(1.0) * (0.5 + 1.5 * rng.unit());
        text += &bound_text(rng, k, c, w);
    }
    text += &objective_text(rng, n);
    (text, rows, what)
}

#[test]
fn inconsistent_equalities_are_never_verified() {
    let mut t = Tally::default();
    for case in 0..INCONSISTENT_CASES {
        let seed = case_seed(0x5EED_1BAD_E0A1_0002, case);
        let (text, rows, what) = inconsistent_case(&mut Rng(seed));
        let tag = format!("inconsistent case {case} ({what}, seed {seed:#018x})");
        t.cases += 1;
        let Some(r) = run(&tag, &text) else {
            t.no_setup += 1;
            continue;
        };
        check_compiled_rows(&tag, &text, &r, &rows);
        assert!(
            !r.outcome.verified() && r.exit_code() != 0,
            "{tag}: inconsistent equalities reported feasible (exit {}), point {:?}\n{text}",
            r.exit_code(),
            r.outcome.solution.as_ref().map(|s| &s.x),
        );
        if r.exit_code() == 3 {
            t.exit3 += 1;
            let c = r.outcome.certificate_check.as_ref();
            assert!(
                c.is_some_and(|c| c.valid) && r.outcome.infeasible_proved(),
                "{tag}: exit code 3 without a valid certificate check: {c:?}\n{text}"
            );
        } else {
            t.other += 1;
        }
    }
    eprintln!("inconsistent family: {t:?}");
    // Not vacuous: most cases reach the solver and get a verdict to check.
    assert!(
        2 * (t.cases - t.no_setup) >= t.cases,
        "only {} of {} inconsistent cases were solved",
        t.cases - t.no_setup,
        t.cases
    );
}
