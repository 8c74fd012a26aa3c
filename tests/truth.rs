//! Regression tests for the audited false claims (`tests/data/truth/`, copies of the
//! shared truth folder; the truth of each was established outside this project and is
//! re-derived by hand in the comments).

mod common;

use common::solve;

#[test]
fn spr_weighted_is_infeasible_not_verified() {
    // Hand (the spec's header): the two entries of `spr` give Λ·Dh12 = 100p and
    // Λ·Dh12 = −q, so 100p + q = 0, impossible with p, q ≥ 1e-6. With the exact
    // elimination, Dh12 = 100p/Λ and p = −q/100 exactly, leaving q ≥ 1e-6 and
    // −q/100 ≥ 1e-6: an LP with no solution.
    let run = solve("tests/data/truth/spr_weighted.lmi", &[], &[]);
    assert!(
        !run.outcome.verified(),
        "reported verified: it is infeasible"
    );
    assert_eq!(run.exit_code(), 3);
    assert!(
        run.outcome.infeasible_proved(),
        "exit 3 needs an exact certificate"
    );
    // The irreducible conflict, by hand: without `spr` p and q are free to be positive;
    // without `p_pos` (or `q_pos`) p = −q/100 is allowed; `gain` and `p_max` play no
    // part.
    let problem = run.compilation.problem.as_ref().unwrap();
    let c = lmi::explain::conflict(problem, &run.settings);
    assert!(c.confirmed, "{:?}", c.warnings);
    assert_eq!(c.names, ["spr", "p_pos", "q_pos"]);
    // The equality rows were eliminated (never handed to the solver).
    assert!(
        run.outcome
            .compiled
            .notes
            .iter()
            .any(|n| n.contains("eliminated exactly")),
        "{:?}",
        run.outcome.compiled.notes
    );
}
