//! The slow plant suites in one test target, so that `.ci/run` runs them as a step of
//! their own: first `cargo test --workspace -- --skip slow::` (everything else), then
//! `cargo test -p lmi --test slow_plants`. `cargo test --workspace` runs them too.
//! - `slow::reuse_designs`: output-feedback H∞/H2 designs on the plant library against
//!   SLICOT's Riccati optima (tests/data/plants), and the HARD list;
//! - `slow::statefb_decay`: state feedback with and without a decay rate against the
//!   Riccati optimum.

mod common;

mod slow {
    mod reuse_designs;
    mod statefb_decay;
}
