//! Reuse for other output-feedback designs (issue 8), checked against an independent
//! route: the optimal H∞ and H2 norms of full-order output feedback computed by Riccati
//! methods (SLICOT through slycot, with γ* bisected on the exact two-Riccati test, not
//! from the LMIs), stored beside each plant in tests/data/plants/*.json (see its README
//! for the method and the script that produced them).
//!
//! For each plant and each of `specs/hinf_outfb.lmi` and `specs/h2_outfb.lmi`, one
//! solve with `centre = TAU` (default `scaling = auto`) gives two things:
//! - the optimum (`strategy.centring.optimum`, the objective before centring). It must
//!   be verified and within [`TOL`] relative of the Riccati optimum, on both sides;
//! - the reported design (the centred one when centring was adopted, otherwise the
//!   optimum). Its objective must be within the centring allowance of the optimum, and
//!   the controller recovered from it must pass every check in original coordinates:
//!   recovery (Eq. (37)), closed-loop stability from its eigenvalues, and the closed-loop
//!   norm computed independently of the LMIs (Bruinsma–Steinbuch Hamiltonian iteration
//!   for H∞, a Lyapunov equation for H2) below the design's bound.
//!
//! Plants that fail any of this are listed in [`HARD`] with the figure measured, the
//! criteria that fail and the cause. The test fails when a HARD entry starts passing,
//! fails differently, or gets worse than its recorded figure, so the list stays
//! truthful. The tolerance itself is never loosened per plant.

use crate::common::*;

use lmi::controller::{ControllerReport, Recovered};
use serde_json::Value;

const MATRICES: [&str; 8] = ["A", "B1", "B2", "C1", "C2", "D11", "D12", "D21"];

/// Relative tolerance on the optimum, both sides. Why 1e-5: the Riccati values are good
/// to 1e-9 (README of tests/data/plants), so the LMI side decides. An LMI optimum is
/// approached from above: strict inequalities carry a relative margin of 1e-7 and the
/// interior-point method stops at a relative gap of 1e-8. That puts γ at
/// γ*(1 + O(1e-7)) for well-conditioned plants; most plants measure 1e-7 to 9e-6. Near
/// the optimum the LMI solution is nearly singular (cond(I − PQ) up to 1e12), so a
/// margin's cost and the solver's accuracy grow; 1e-5 leaves room for that, and no
/// more. For H2 the figure is relative in the norm, i.e. sqrt(tr Z).
const TOL: f64 = 1e-5;

/// The centring allowance: the centred objective is at most opt + TAU·max(1, |opt|)
/// (the solver's definition, see `lmi_solver::strategy`). Why 1e-5: it keeps the
/// reported design within 1e-5 of the optimum for |opt| ≥ 1 while still giving the
/// strict margins room to grow (margin gains of 5e-7 to 8e-6 measured). With 1e-4 the
/// Hamiltonian check of two centred designs (servo_mass_paper, cart_pendulum_upright)
/// ends in "not confirmed" although the norm found is below the bound; with 1e-6 the
/// centring of rand_general_d11zero_n3 is not adopted and the check of its optimum ends
/// the same way. Note the allowance is absolute below |opt| = 1: for servo_mass_paper
/// (γ* = 0.124) the centred γ is 8.0e-5 relative above the optimum.
const TAU: f64 = 1e-5;

fn plants() -> Vec<(String, Value)> {
    let index: Value = serde_json::from_str(&read("tests/data/plants/index.json")).unwrap();
    index["plants"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| {
            let name = n.as_str().unwrap().to_string();
            let v: Value =
                serde_json::from_str(&read(&format!("tests/data/plants/{name}.json"))).unwrap();
            (name, v)
        })
        .collect()
}

/// The plant's matrices as a `--data` source (the plant files carry other members too).
fn plant_data(name: &str, v: &Value) -> lmi_dsl::ParamSource {
    let mut obj = serde_json::Map::new();
    for k in MATRICES {
        obj.insert(k.to_string(), v[k].clone());
    }
    lmi_dsl::ParamSource::Data {
        file: format!("tests/data/plants/{name}.json"),
        text: Value::Object(obj).to_string(),
        pointer: None,
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Design {
    Hinf,
    H2,
}

impl Design {
    fn spec(self) -> &'static str {
        match self {
            Design::Hinf => "specs/hinf_outfb.lmi",
            Design::H2 => "specs/h2_outfb.lmi",
        }
    }
    fn reference_key(self) -> &'static str {
        match self {
            Design::Hinf => "hinf_opt",
            Design::H2 => "h2_opt",
        }
    }
    /// The report's check that bounds the closed-loop norm.
    fn norm_check(self) -> &'static str {
        match self {
            Design::Hinf => "closed-loop H-infinity norm",
            Design::H2 => "closed-loop H2 norm",
        }
    }
    /// The norm that an objective value stands for: γ, or sqrt(tr Z) >= ||T||_2.
    fn norm_of(self, objective: f64) -> f64 {
        match self {
            Design::Hinf => objective,
            Design::H2 => objective.max(0.0).sqrt(),
        }
    }
}

/// A criterion that a plant fails.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Fail {
    /// The optimum is more than [`TOL`] away from the Riccati optimum.
    Optimum,
    /// The reported point does not verify against the original constraints: neither the
    /// optimum nor its centred re-solve (centring also runs from an unverified optimum
    /// and is adopted when its point verifies).
    Unverified,
    /// The controller could not be recovered (Eq. (37): I − PQ singular to working
    /// precision).
    Recovery,
    /// The recovered closed loop is not stable.
    Unstable,
    /// The independent closed-loop norm is above the bound or could not be computed.
    Norm,
    /// Another check in original coordinates fails or cannot be confirmed (the original
    /// bilinear inequalities with the recovered Lyapunov matrix; issue 13).
    OtherCheck,
    /// The centred objective is outside the centring allowance.
    Centred,
}

/// A plant that does not pass, as measured: `rel` is |optimum/reference − 1| (rounded
/// up to two digits; the test fails if it gets larger), `fails` the criteria that fail
/// (exactly; the test fails on any change).
struct Hard {
    plant: &'static str,
    design: Design,
    rel: f64,
    fails: &'static [Fail],
    cause: &'static str,
}

use Design::{H2, Hinf};
use Fail::{Norm, Optimum, OtherCheck};

// The causes cite figures from the solve reports. "Residual term" is Σ|rₖxₖ| of the
// optimality check in original units (`lmi_solver::verify::check_optimality`), i.e. by
// how much the solver's dual point fails to bound the optimum. "λ" is the smallest
// eigenvalue of the scaled strict LMI, which must be ≥ margin 1e-7 (> 0 at the least).
// The margin and tolerance variations quoted were measured with `lmi solve --option`.
// Every unverified case was tried in all strategy passes (data, solution, unscaled, and
// with relaxed gap tolerances when they stalled), and centring was tried from the
// unverified point (its re-solve did not verify either where `Unverified` is listed).
const HARD: &[Hard] = &[
    // H∞: the optimum verifies and the controller checks pass, but γ is high.
    Hard {
        plant: "slicot_sb10fd_example",
        design: Hinf,
        rel: 1.9e-5,
        fails: &[Optimum, OtherCheck],
        cause: "verified (unscaled pass; the data and solution passes end Solved but do not \
                verify), but Clarabel stops 1.89e-5 above γ* with cond(I-PQ) 2.5e10, |x| <= 1.2e3 \
                and residual term 9.8e-4 (9.6e-5 of γ). A better point exists: SB10AD's controller \
                reaches 10.184261 (README). Other margins (1e-5 to 1e-12) give 3.6e-7 to 2.0e-5 \
                with no trend, so the margin is not the cause. Centring is not adopted (its solve \
                ends with t = -4.2e-5 < 0). Since issue 13 the BMI in original coordinates (with the recovered P~) also \
                cannot be confirmed: its margin is at rounding level and its tolerance, from \
                u cond(I-PQ), is above the 1e-6 cap.",
    },
    Hard {
        plant: "rand_dgkf_n10",
        design: Hinf,
        rel: 4.5e-5,
        fails: &[Optimum, OtherCheck],
        cause: "verified (solution pass), but 4.46e-5 above γ*: cond(I-PQ) 1.8e12, |x| <= 3.7e3, \
                residual term 1.0e-3 (4.2e-5 of γ), so the solver's dual point does not pin γ \
                closer. SB10AD's controller reaches 23.781919 (README). Margins 1e-5 to 1e-12 give \
                2.5e-5 to 1.3e-4, gap tolerances 1e-10 the same 4.45e-5. Centring is not adopted \
                (t = -8.3e-5). Since issue 13 the BMI in original coordinates (with the recovered P~) also \
                cannot be confirmed: its margin is at rounding level and its tolerance, from \
                u cond(I-PQ), is above the 1e-6 cap.",
    },
    Hard {
        plant: "rand_general_d11_n4",
        design: Hinf,
        rel: 3.6e-5,
        fails: &[Optimum, OtherCheck],
        cause: "verified (data pass, optimality evidence 8.7e-6 relative, below its 1e-5 \
                tolerance), yet 3.57e-5 above γ*: cond(I-PQ) 1.2e12, |x| <= 3.6e3. SB10AD's \
                controller reaches 11.779141 (README), 1.3e-7 above γ*. Margins 1e-5 to 1e-10 give \
                1.9e-5 to 5.9e-5, gap tolerances 1e-10 give 2.0e-5. Centring is not adopted \
                (AlmostSolved, t = -4.8e-6). Since issue 13 the BMI in original coordinates (with the recovered P~) also \
                cannot be confirmed: its margin is at rounding level and its tolerance, from \
                u cond(I-PQ), is above the 1e-6 cap.",
    },
    // H∞: no attempt verifies (the strict LMI is slightly violated at the point).
    Hard {
        plant: "skogestad_mixsens_ex2_17",
        design: Hinf,
        rel: 3.4e-4,
        fails: &[Optimum, OtherCheck],
        cause: "since issue 13 the margin problem and the bisection on the objective give a VERIFIED design where no direct pass verifies or centring does not adopt, farther from the optimum: measured 3.34e-4 (before: [Optimum, Unverified, OtherCheck] at 3.8e-5, unverified or centred from an unverified optimum). Earlier record: γ* is where X∞ blows up (README: λmax(X∞) 8.7e6 at γ*(1+1e-6)), so the LMI \
                variables reach |x| = 1.0e9 and the scaled `perf` entries 1.4e11. The data and \
                solution passes stall (AlmostSolved), relaxed the solution pass and unscaled the \
                plain one end Solved; none verifies. At the best point `perf` has λ = -9.1e-8 \
                against margin 1e-7. γ is 3.76e-5 high, residual term 3.8e-4. The recovered \
                controller still checks (closed loop 0.859802 < 0.859810). Since issue 13 the BMI in original coordinates (with the recovered P~) also \
                cannot be confirmed: its margin is at rounding level and its tolerance, from \
                u cond(I-PQ), is above the 1e-6 cap.",
    },
    Hard {
        plant: "rand_dgkf_n4",
        design: Hinf,
        rel: 3.1e-2,
        fails: &[Optimum, Norm, OtherCheck],
        cause: "since issue 13 the margin problem and the bisection on the objective give a VERIFIED design where no direct pass verifies or centring does not adopt, farther from the optimum: measured 3.02e-2 (before: [Unverified, Norm, OtherCheck] at 3.1e-6, unverified or centred from an unverified optimum). Earlier record: γ is within 3.1e-6, but no pass verifies: `perf` λ = -1.35e-7 against margin 1e-7 \
                (entries 1.5e4, |x| <= 1.7e4, cond(I-PQ) 3.6e12). Consistently, the recovered \
                closed loop's norm 1654.4687 exceeds γ = 1654.4673 by 8.2e-7. The plant has γ* = \
                1654 from strongly unstable, weakly controllable modes (README). Since issue 13 the BMI in original coordinates (with the recovered P~) also \
                cannot be confirmed: its margin is at rounding level and its tolerance, from \
                u cond(I-PQ), is above the 1e-6 cap.",
    },
    Hard {
        plant: "rand_dgkf_n8",
        design: Hinf,
        rel: 4.9e-4,
        fails: &[Optimum, OtherCheck],
        cause: "since issue 13 the margin problem and the bisection on the objective give a VERIFIED design where no direct pass verifies or centring does not adopt, farther from the optimum: measured 4.81e-4 (before: [Optimum, Unverified, Recovery] at 1.3e-5, unverified or centred from an unverified optimum). Earlier record: the data, solution and unscaled passes stall (AlmostSolved); with relaxed gap \
                tolerances the solution and data passes end Solved, but none verifies (best `perf` \
                λ = -8.2e-7, entries 3.1e4). At that point I - PQ is singular to working precision \
                (singular values 1.5e-7 to 2.3e7), so Eq. (37) gives no controller. γ is 1.22e-5 \
                high. Large γ* (76), unstable modes that are weakly reachable from u (README).",
    },
    Hard {
        plant: "rand_dgkf_n15",
        design: Hinf,
        rel: 7.5e-3,
        fails: &[Optimum, OtherCheck],
        cause: "since issue 13 the margin problem and the bisection on the objective give a VERIFIED design where no direct pass verifies or centring does not adopt, farther from the optimum: measured 7.41e-3 (before: [Optimum, Unverified, Unstable, Norm, OtherCheck] at 9.0e-4, unverified or centred from an unverified optimum). Earlier record: every pass stalls (AlmostSolved; only the relaxed unscaled pass ends Solved): \
                `lyap` λ = -5.8e-7 (the coupling [Q, I; I, P] > 0 is lost), residual term 9.0e-2, \
                γ 8.9e-4 high. The recovered closed loop is unstable (abscissa 1.2e5). γ* = 150 \
                from weakly reachable unstable modes (README: the LQR bound alone is large). Since issue 13 the BMI in original coordinates (with the recovered P~) also \
                cannot be confirmed: its margin is at rounding level and its tolerance, from \
                u cond(I-PQ), is above the 1e-6 cap.",
    },
    Hard {
        plant: "rand_dgkf_n20",
        design: Hinf,
        rel: 2.3e-4,
        fails: &[Optimum, OtherCheck],
        cause: "since issue 13 the margin problem and the bisection on the objective give a VERIFIED design where no direct pass verifies or centring does not adopt, farther from the optimum: measured 2.23e-4 (before: [Optimum, Unverified, OtherCheck] at 6.4e-5, unverified or centred from an unverified optimum). Earlier record: n = 20: the data and solution passes end Solved, the unscaled one AlmostSolved; \
                none verifies (`perf` λ = -5.2e-7 against margin 1e-7, entries 2.5e3, cond(I-PQ) \
                5.2e11). γ is 6.32e-5 high, residual term 3.6e-4. The recovered controller checks \
                (closed loop 7.692219 < 7.692539). Since issue 13 the BMI in original coordinates (with the recovered P~) also \
                cannot be confirmed: its margin is at rounding level and its tolerance, from \
                u cond(I-PQ), is above the 1e-6 cap.",
    },
    // H2: failures of the solve.
    Hard {
        plant: "rand_dgkf_n4",
        design: H2,
        rel: 8.7e-6,
        fails: &[OtherCheck],
        cause: "since the exact elimination of the `proper` equality (issue 13) the solution \
                pass ends Solved and verifies, H2 within 8.7e-6 of H2* = 2454.15 (the data pass \
                stops InsufficientProgress; before: every pass failed at a point far from \
                feasible). The recovered controller's closed-loop H2 norm 2454.154 is below its \
                bound, but cond(I-PQ) 4.8e7 puts the tolerance of the BMI with the recovered P~ \
                above the 1e-6 cap: it cannot be confirmed.",
    },
    Hard {
        plant: "rand_dgkf_n8",
        design: H2,
        rel: 1.1e-2,
        fails: &[Optimum, OtherCheck],
        cause: "every pass ends NumericalError (also relaxed); at the best point `lyap` λ = \
                -3.6e-6 and `gram` λ = -2.2e-6, residual term 1.2e3, sqrt(tr Z) 1.06e-2 above H2*. \
                Centring from that unverified point returns a verified design (cond(I-PQ) 2.6e5) \
                whose controller is stable with H2 norm 135.392, 4.3e-4 above H2*, below its \
                bound 136.767: the design is good, the optimum is not pinned. Since issue 13 the BMI in original coordinates (with the recovered P~) also \
                cannot be confirmed: its margin is at rounding level and its tolerance, from \
                u cond(I-PQ), is above the 1e-6 cap.",
    },
    Hard {
        plant: "rand_dgkf_n15",
        design: H2,
        rel: 5.2e-1,
        fails: &[Optimum, OtherCheck],
        cause: "since issue 13 the margin problem gives a VERIFIED design where every direct pass ends NumericalError, far from the optimum: measured 5.18e-1 (before: [Optimum, Unverified, Unstable, Norm, OtherCheck] at 5.0e-1, unverified). Earlier record: every pass ends NumericalError (also relaxed). The point is infeasible (`lyap` λ = \
                -3.3e-3, `gram` λ = -3.9e-3, |x| up to 6.9e4) with sqrt(tr Z) half of H2*. The \
                closed loop is unstable (abscissa 3.1). Since issue 13 the BMI in original coordinates (with the recovered P~) also \
                cannot be confirmed: its margin is at rounding level and its tolerance, from \
                u cond(I-PQ), is above the 1e-6 cap.",
    },
    // H2: γ within tolerance and the controller checks, but the optimum does not verify.
    Hard {
        plant: "rand_dgkf_n10",
        design: H2,
        rel: 5.1e-6,
        fails: &[OtherCheck],
        cause: "since issue 13 the relaxed data pass's point verifies (sqrt(tr Z) 5.06e-6 above \
                H2*, within the 1e-5 target; the data, solution and unscaled passes stall). The \
                recovered controller's closed-loop H2 norm 15.8253954 is below its bound, but \
                cond(I-PQ) 7.1e7 puts the tolerance of the BMI with the recovered P~ above the \
                1e-6 cap: it cannot be confirmed.",
    },
    Hard {
        plant: "rand_dgkf_n6",
        design: H2,
        rel: 1.3e-4,
        fails: &[Optimum],
        cause: "since issue 13 the margin problem and the bisection on the objective give a VERIFIED design where no direct pass verifies or centring does not adopt, farther from the optimum: measured 1.20e-4 (before: [Optimum, Unverified] at 5.8e-5, unverified or centred from an unverified optimum). Earlier record: since issue 13 (honest tolerances: relative to the terms at the point) no pass \
                verifies: data, solution and unscaled passes end Solved with `gram` λ = -2.9e-9 \
                against margin 1e-7 (entries 6.5e2), and sqrt(tr Z) stops 5.7e-5 above H2*; the \
                centred re-solve does not verify (t = -2.6e-5). The controller from that point \
                is stable with closed-loop H2 norm 1.3355722 <= its bound 1.3356401.",
    },
    Hard {
        plant: "rand_dgkf_n12",
        design: H2,
        rel: 1.0e-4,
        fails: &[Optimum],
        cause: "since issue 13 the margin problem and the bisection on the objective give a VERIFIED design where no direct pass verifies or centring does not adopt, farther from the optimum: measured 9.86e-5 (before: [Unverified] at 1.4e-6, unverified or centred from an unverified optimum). Earlier record: all passes end Solved, none verifies: `gram` λ = -6.7e-7 against margin 1e-7 \
                (entries 9.4e3, |x| <= 9.4e3); the centred re-solve does not verify either. sqrt(tr Z) is 1.31e-6 high \
                and the controller checks.",
    },
    Hard {
        plant: "rand_dgkf_n20",
        design: H2,
        rel: 8.4e-5,
        fails: &[Optimum, OtherCheck],
        cause: "since issue 13 the margin problem and the bisection on the objective give a VERIFIED design where no direct pass verifies or centring does not adopt, farther from the optimum: measured 8.29e-5 (before: [Unverified, OtherCheck] at 9.4e-6, unverified or centred from an unverified optimum). Earlier record: n = 20: the data and solution passes end Solved, the unscaled one AlmostSolved; \
                none verifies (`gram` λ = -1.7e-7 against margin 1e-7, entries 1.2e3); the centred re-solve does not verify either. sqrt(tr Z) is 9.31e-6 high and the controller checks (7.210429 <= \
                7.210492). Since issue 13 the BMI in original coordinates (with the recovered P~) also \
                cannot be confirmed: its margin is at rounding level and its tolerance, from \
                u cond(I-PQ), is above the 1e-6 cap.",
    },
    // H∞: the optimum verifies and the closed-loop checks (stability, the certified
    // H∞ norm) pass, but the bounded real lemma with the recovered P~ cannot be confirmed
    // in original coordinates (issue 13): at the optimum its margin there is at rounding
    // level, and cond(I-PQ) makes the recovery tolerance exceed the 1e-6 cap.
    Hard {
        plant: "wie_bernstein_two_mass",
        design: Hinf,
        rel: 4.8e-7,
        fails: &[OtherCheck],
        cause: "verified, optimum within 1e-5 and the certified closed-loop H-infinity norm \
                below g, but cond(I-PQ) 1.5e8: the recovered controller may have lost that many \
                digits, so the BMI `perf` with the recovered P~ (margin ~1e-13 relative) cannot \
                be confirmed: its tolerance from u cond(I-PQ) is above the 1e-6 cap.",
    },
    Hard {
        plant: "dc_motor_position",
        design: Hinf,
        rel: 1.9e-6,
        fails: &[OtherCheck],
        cause: "verified, optimum within 1e-5 and the certified closed-loop H-infinity norm \
                below g, but cond(I-PQ) 1.0e10: the recovered controller may have lost that many \
                digits, so the BMI `perf` with the recovered P~ (margin ~1e-13 relative) cannot \
                be confirmed: its tolerance from u cond(I-PQ) is above the 1e-6 cap.",
    },
    Hard {
        plant: "cart_pendulum_upright",
        design: Hinf,
        rel: 1.7e-6,
        fails: &[OtherCheck],
        cause: "verified, optimum within 1e-5 and the certified closed-loop H-infinity norm \
                below g, but cond(I-PQ) 1.2e10: the recovered controller may have lost that many \
                digits, so the BMI `perf` with the recovered P~ (margin ~1e-13 relative) cannot \
                be confirmed: its tolerance from u cond(I-PQ) is above the 1e-6 cap.",
    },
    Hard {
        plant: "rand_dgkf_n5",
        design: Hinf,
        rel: 4.1e-7,
        fails: &[OtherCheck],
        cause: "verified, optimum within 1e-5 and the certified closed-loop H-infinity norm \
                below g, but cond(I-PQ) 1.1e9: the recovered controller may have lost that many \
                digits, so the BMI `perf` with the recovered P~ (margin ~1e-13 relative) cannot \
                be confirmed: its tolerance from u cond(I-PQ) is above the 1e-6 cap.",
    },
    Hard {
        plant: "rand_dgkf_n6",
        design: Hinf,
        rel: 4.9e-7,
        fails: &[OtherCheck],
        cause: "verified, optimum within 1e-5 and the certified closed-loop H-infinity norm \
                below g, but cond(I-PQ) 4.9e10: the recovered controller may have lost that many \
                digits, so the BMI `perf` with the recovered P~ (margin ~1e-13 relative) cannot \
                be confirmed: its tolerance from u cond(I-PQ) is above the 1e-6 cap.",
    },
    Hard {
        plant: "rand_general_d11zero_n3",
        design: Hinf,
        rel: 1.1e-6,
        fails: &[OtherCheck],
        cause: "verified, optimum within 1e-5 and the certified closed-loop H-infinity norm \
                below g, but cond(I-PQ) 4.9e9: the recovered controller may have lost that many \
                digits, so the BMI `perf` with the recovered P~ (margin ~1e-13 relative) cannot \
                be confirmed: its tolerance from u cond(I-PQ) is above the 1e-6 cap.",
    },
    Hard {
        plant: "rand_general_d11zero_n5",
        design: Hinf,
        rel: 9.1e-7,
        fails: &[OtherCheck],
        cause: "verified, optimum within 1e-5 and the certified closed-loop H-infinity norm \
                below g, but cond(I-PQ) 1.4e10: the recovered controller may have lost that many \
                digits, so the BMI `perf` with the recovered P~ (margin ~1e-13 relative) cannot \
                be confirmed: its tolerance from u cond(I-PQ) is above the 1e-6 cap.",
    },
];

/// What one solve showed.
struct Measured {
    optimum: f64,
    rel: f64,
    objective: f64,
    adopted: bool,
    norm: f64,
    bound: f64,
    cond: f64,
    fails: Vec<Fail>,
    attempts: String,
    evidence: String,
}

/// `x <= bound`, false when either is NaN.
fn at_most(x: f64, bound: f64) -> bool {
    x <= bound
}

fn check_value(c: &ControllerReport, what: &str) -> Option<(f64, f64, bool)> {
    c.checks
        .iter()
        .find(|k| k.what == what)
        .map(|k| (k.value, k.bound, k.holds))
}

fn measure(design: Design, name: &str, v: &Value, reference: f64) -> Measured {
    let tau = format!("centre={TAU:e}");
    let run = solve(design.spec(), &[plant_data(name, v)], &[tau.as_str()]);
    let objective = run
        .outcome
        .solution
        .as_ref()
        .and_then(|s| s.objective)
        .unwrap_or(f64::NAN);
    let strategy = &run.outcome.strategy;
    let centring = strategy
        .centring
        .as_ref()
        .expect("centre > 0: centring is reported");
    // The optimum the design stands on: the pre-centring optimum, or, when neither it
    // nor its centred point verified and the strategy fell back to the margin problem
    // or the objective bisection, the reported design's own objective.
    let fallback = matches!(
        strategy.chosen().pass,
        lmi_solver::strategy::Pass::Margin | lmi_solver::strategy::Pass::Bisection
    );
    let optimum = if fallback {
        objective
    } else {
        centring.optimum
    };
    let rel = design.norm_of(optimum) / reference - 1.0;
    let mut fails = Vec::new();
    if !at_most(rel.abs(), TOL) {
        fails.push(Fail::Optimum);
    }
    if !run.outcome.verified() {
        fails.push(Fail::Unverified);
    }
    // The allowance is a row of the centring problem, which the solver satisfies to its
    // feasibility tolerance (tol_feas = 1e-8, relative).
    let allowance = TAU * optimum.abs().max(1.0);
    if centring.adopted
        && !at_most(
            objective,
            optimum + allowance + 1e-8 * optimum.abs().max(1.0),
        )
    {
        fails.push(Fail::Centred);
    }
    let c = &run.controllers;
    let mut cond = f64::NAN;
    for s in &c.synths {
        match &s.recovered {
            Ok(Recovered::OutputFeedback {
                cond_i_minus_pq, ..
            }) => cond = *cond_i_minus_pq,
            Ok(_) => panic!("{name}: not an output-feedback controller"),
            Err(_) => fails.push(Fail::Recovery),
        }
    }
    let (norm, bound) = if fails.contains(&Fail::Recovery) {
        (f64::NAN, f64::NAN)
    } else {
        let stable = c
            .checks
            .iter()
            .any(|k| k.what.starts_with("closed-loop stability") && k.holds);
        if !stable {
            fails.push(Fail::Unstable);
        }
        let (norm, bound, holds) =
            check_value(c, design.norm_check()).unwrap_or((f64::NAN, f64::NAN, false));
        // `holds` is the report's strict comparison; the values are the certified upper
        // bound of the norm and the bound of the design.
        if !(holds && norm < bound) {
            fails.push(Fail::Norm);
        }
        let other = c.checks.iter().any(|k| {
            !k.verdict.acceptable()
                && !k.what.starts_with("closed-loop stability")
                && k.what != design.norm_check()
        });
        if other {
            fails.push(Fail::OtherCheck);
        }
        (norm, bound)
    };
    fails.sort();
    fails.dedup();
    let attempts: Vec<String> = strategy
        .attempts
        .iter()
        .map(|a| {
            format!(
                "{}{}:{}{}",
                a.pass.as_str(),
                if a.relaxed { "(relaxed)" } else { "" },
                a.status.raw_name(),
                if a.verified { "+" } else { "" }
            )
        })
        .collect();
    // Evidence for the causes in HARD: the violated constraints (λ of the scaled LMI
    // against its margin), the largest unknown and the optimality residual term.
    let mut evidence = Vec::new();
    if let Some(v) = &run.outcome.verification {
        for k in &v.constraints {
            if let lmi_solver::Verdict::Violated { .. } = k.verdict {
                evidence.push(match &k.evidence {
                    lmi_solver::verify::Evidence::Lmi { min_eig, scale, .. } => {
                        format!("{} λ {min_eig:.2e} (entries {scale:.1e})", k.name)
                    }
                    lmi_solver::verify::Evidence::Equality { max_rel, .. } => {
                        format!("{} residual {max_rel:.1e}", k.name)
                    }
                });
            }
        }
    }
    let xmax = run
        .outcome
        .solution
        .as_ref()
        .map_or(f64::NAN, |s| s.x.iter().fold(0.0f64, |m, x| m.max(x.abs())));
    let residual = strategy
        .chosen()
        .optimality
        .as_ref()
        .map_or(f64::NAN, |o| o.residual_term);
    evidence.push(format!("|x| <= {xmax:.1e}, residual term {residual:.1e}"));
    if let Some(e) = c
        .checks
        .iter()
        .find(|k| k.what.starts_with("closed-loop stability"))
    {
        if !e.holds {
            evidence.push(format!("abscissa {:.2e}", e.value));
        }
    }
    for s in &c.synths {
        if let Err(e) = &s.recovered {
            evidence.push(e.to_string());
        }
    }
    if centring.skipped.is_none() && !centring.adopted {
        evidence.push(format!(
            "centring not adopted ({}, t {:.1e})",
            centring.status.raw_name(),
            centring.margin_gain
        ));
    }
    Measured {
        evidence: evidence.join("; "),
        optimum,
        rel,
        objective,
        adopted: centring.adopted,
        norm,
        bound,
        cond,
        fails,
        attempts: attempts.join(" "),
    }
}

/// Solves every plant with a reference for `design`, compares with [`HARD`], and
/// returns the table and the discrepancies.
fn run_design(design: Design, only: impl Fn(&str) -> bool) -> (String, Vec<String>) {
    let mut table = String::new();
    let mut problems = Vec::new();
    for (name, v) in plants() {
        if !only(&name) {
            continue;
        }
        let Some(reference) = v["reference"][design.reference_key()].as_f64() else {
            continue;
        };
        let t0 = std::time::Instant::now();
        let m = measure(design, &name, &v, reference);
        let secs = t0.elapsed().as_secs_f64();
        table.push_str(&format!(
            "{:?} {name:<26} ref {reference:<14.8e} opt {:<14.8e} rel {:+.2e} | design obj {:.8e} (centred {}) closed loop {:.8e} <= {:.8e} cond(I-PQ) {:.1e} | {:.1}s {} | fails {:?} | {}\n",
            design,
            design.norm_of(m.optimum),
            m.rel,
            m.objective,
            m.adopted,
            m.norm,
            m.bound,
            m.cond,
            secs,
            m.attempts,
            m.fails,
            m.evidence,
        ));
        let hard = HARD.iter().find(|h| h.plant == name && h.design == design);
        match hard {
            None if !m.fails.is_empty() => problems.push(format!(
                "{design:?} {name}: fails {:?} (rel {:+.2e}) and is not listed in HARD",
                m.fails, m.rel
            )),
            None => {}
            Some(h) if m.fails.is_empty() => problems.push(format!(
                "{design:?} {name}: listed in HARD ({}) but passes now (rel {:+.2e}): remove it from HARD",
                h.cause, m.rel
            )),
            Some(h) => {
                if m.fails != h.fails {
                    problems.push(format!(
                        "{design:?} {name}: HARD records {:?}, now fails {:?}",
                        h.fails, m.fails
                    ));
                }
                if !at_most(m.rel.abs(), h.rel) {
                    problems.push(format!(
                        "{design:?} {name}: worse than recorded: |rel| {:.2e} > {:.2e}",
                        m.rel.abs(),
                        h.rel
                    ));
                }
            }
        }
    }
    (table, problems)
}

fn report(design: Design, only: impl Fn(&str) -> bool) {
    let (table, problems) = run_design(design, only);
    eprintln!("{table}");
    assert!(problems.is_empty(), "{}\n{table}", problems.join("\n"));
}

/// The largest plants are solved in tests of their own, so that the harness runs them
/// in parallel with the rest (rand_dgkf_n20 takes 20-40 s per design).
const BIG: [&str; 2] = ["rand_dgkf_n15", "rand_dgkf_n20"];

#[test]
fn hinf_output_feedback_matches_riccati_optimum() {
    report(Design::Hinf, |n| !BIG.contains(&n));
}

#[test]
fn h2_output_feedback_matches_riccati_optimum() {
    report(Design::H2, |n| !BIG.contains(&n));
}

#[test]
fn output_feedback_matches_riccati_optimum_n15() {
    report(Design::Hinf, |n| n == "rand_dgkf_n15");
    report(Design::H2, |n| n == "rand_dgkf_n15");
}

#[test]
fn hinf_output_feedback_matches_riccati_optimum_n20() {
    report(Design::Hinf, |n| n == "rand_dgkf_n20");
}

#[test]
fn h2_output_feedback_matches_riccati_optimum_n20() {
    report(Design::H2, |n| n == "rand_dgkf_n20");
}

#[test]
fn hard_list_is_well_formed() {
    for (k, h) in HARD.iter().enumerate() {
        assert!(
            !h.fails.is_empty(),
            "{}: a HARD entry must fail something",
            h.plant
        );
        assert!(
            h.rel.is_finite() && h.rel > 0.0,
            "{}: recorded figure",
            h.plant
        );
        assert!(!h.cause.is_empty(), "{}: cause", h.plant);
        assert!(
            HARD[..k]
                .iter()
                .all(|o| o.plant != h.plant || o.design != h.design),
            "{}: listed twice",
            h.plant
        );
        assert!(
            plants().iter().any(|(n, _)| n == h.plant),
            "{}: not a stored plant",
            h.plant
        );
    }
}

const MIXED: &str = "specs/mixed_h2hinf_region.lmi";
/// The `perf` line of the mixed spec: the bounded real lemma scaled to imply the H2
/// Lyapunov inequality with the shared matrix (see the spec's header).
const MIXED_PERF: &str = "lmi perf: hinf(K.A, K.B(B1, D21) / sqrt(g_inf), sqrt(g_inf) * K.C(C1, D12), K.D(D11, D12, D21), g_inf) < 0;";
/// The symmetric scaling that the spec used before.
const MIXED_PERF_SYMMETRIC: &str =
    "lmi perf: hinf(K.A, K.B(B1, D21), K.C(C1, D12), K.D(D11, D12, D21), g_inf) < 0;";

fn solve_text(name: &str, text: &str, params: &[lmi_dsl::ParamSource]) -> lmi::pipeline::Run {
    match lmi::pipeline::solve_text(name, text, params, &[]) {
        Ok(r) => r,
        Err(_) => panic!("{name}: the variant did not compile"),
    }
}

/// `specs/mixed_h2hinf_region.lmi` with its own data (double integrator, g_inf = 5,
/// poles in |s| < 20 and Re s < −0.2). The header's expected result: feasible and
/// verified, tr(Z) an upper bound on the H2 cost, at least the unconstrained H2 optimum
/// 6√2 of this plant (derived by hand from the Riccati equations in the header).
#[test]
fn mixed_h2_hinf_region_is_feasible_and_verified() {
    let spec = read(MIXED);
    assert!(spec.contains(MIXED_PERF), "the spec's perf line changed");
    let run = solve(MIXED, &[], &[]);
    assert!(run.outcome.verified(), "mixed spec does not verify");
    assert!(run.controllers.verified(), "mixed controller checks fail");
    let trz = objective(&run);
    let h2_star_sq = 6.0 * 2f64.sqrt();
    let c = &run.controllers;
    let (h2, h2_bound, _) = check_value(c, "closed-loop H2 norm").expect("H2 check");
    let (hinf, hinf_bound, _) = check_value(c, "closed-loop H-infinity norm").expect("H∞ check");
    eprintln!(
        "mixed: tr(Z) {trz} (>= {h2_star_sq}), H2 {h2} <= {h2_bound}, Hinf {hinf} <= {hinf_bound}"
    );
    assert!(
        trz >= h2_star_sq,
        "tr(Z) {trz} below the H2 optimum {h2_star_sq}"
    );
    assert!(h2 >= h2_star_sq.sqrt() * (1.0 - 1e-9) && h2 < h2_bound);
    assert!((h2_bound - trz.sqrt()).abs() <= 1e-12 * trz);
    assert!(hinf < 5.0 && hinf_bound == 5.0);
    for what in ["poles in the disk |s - 0| < 20", "poles in Re(s) < -0.2"] {
        assert!(
            c.checks.iter().any(|k| k.what == what && k.holds),
            "region check `{what}`"
        );
    }
    // The figures quoted in the header (to the digits given there).
    assert!((trz - 13.34).abs() < 0.005, "tr(Z) {trz}");
    assert!((h2 - 2.976).abs() < 0.0005, "H2 {h2}");
    assert!((hinf - 4.03).abs() < 0.005, "Hinf {hinf}");

    // Feasible for every g_inf above the H∞-and-regions optimum (2.688): just above it.
    let near = solve(MIXED, &[set("g_inf", "2.7")], &[]);
    assert!(near.outcome.verified() && near.controllers.verified());

    // The H∞-and-regions LMIs alone (H2 removed, γ minimised): optimum 2.688.
    let hinf_only = spec
        .replace("var Z: sym(cols(B1));", "var g: scalar;")
        .replace("minimize tr(Z);", "minimize g;")
        .replace(
            "lmi h2_a: h2_lyap(K.A, K.C(C1, D12)) < 0;",
            "// h2_a removed",
        )
        .replace(
            "lmi h2_b: h2_gram(K.X, K.B(B1, D21), Z) > 0;",
            "// h2_b removed",
        )
        .replace(
            MIXED_PERF,
            "lmi perf: hinf(K.A, K.B(B1, D21), K.C(C1, D12), K.D(D11, D12, D21), g) < 0;",
        );
    let r = solve_text("mixed_hinf_only.lmi", &hinf_only, &[]);
    assert!(r.outcome.verified() && r.controllers.verified());
    let g = objective(&r);
    assert!((g - 2.688).abs() < 0.0005, "H∞ and regions optimum {g}");
}

/// The symmetric scaling (what the spec used before, and why it was reported
/// infeasible): infeasible by the solver at g_inf = 5 (its certificate excludes every
/// point with |x|_inf < R, R > 1e6; not proved exactly), feasible at 6.52 (the threshold is
/// between 6.46 and 6.52 by `lmi bisect`).
#[test]
fn mixed_with_symmetric_hinf_scaling_is_more_conservative() {
    let text = read(MIXED).replace(MIXED_PERF, MIXED_PERF_SYMMETRIC);
    assert!(text.contains(MIXED_PERF_SYMMETRIC));
    let at5 = solve_text("mixed_symmetric.lmi", &text, &[]);
    assert_eq!(
        at5.outcome.status().class(),
        lmi_solver::solve::StatusClass::Infeasible
    );
    // The solver's certificate is not repaired exactly (its dual blocks are singular,
    // see the limitation in `lmi_solver::certificate`): what is reported is the
    // rigorous bound "no feasible point with |x|_inf < R" (exit code 4), or a proof.
    let c = at5.outcome.certificate_check.as_ref().unwrap();
    assert!(
        c.valid || (c.claim == lmi_solver::certificate::Claim::NoPointWithin && c.radius > 1e6),
        "the infeasibility certificate shows nothing: {c:?}"
    );
    let below = solve_text("mixed_symmetric.lmi", &text, &[set("g_inf", "6.46")]);
    assert_eq!(
        below.outcome.status().class(),
        lmi_solver::solve::StatusClass::Infeasible
    );
    let above = solve_text("mixed_symmetric.lmi", &text, &[set("g_inf", "6.52")]);
    assert!(above.outcome.verified() && above.controllers.verified());
}
