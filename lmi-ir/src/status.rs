//! status: the verdict of a whole run in one word ([`Status`]) and the process exit
//! code it gives, shared by the solver (which decides it for a solve), the controller
//! checks (the analysis's status) and the driver (which adds
//! `controller_not_verified`).

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// The verdict of a whole run, one word each, so that it never contradicts
/// `verified`: `solved` exactly when verified; `infeasible` only with an exactly
/// checked certificate, otherwise what the certificate does show
/// (`infeasible_with_margin`, `no_point_within`, `infeasible_unproven`; see
/// `lmi_solver::certificate::Claim`); `failed` when the solver claims a solution that does
/// not verify, or fails; `controller_not_verified` (set by the driver) when the point
/// verified but a recovered controller did not.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    Solved,
    Infeasible,
    Unbounded,
    Failed,
    InfeasibleWithMargin,
    NoPointWithin,
    InfeasibleUnproven,
    ControllerNotVerified,
}

impl Status {
    /// The process exit code: `0` solved and verified; `3` infeasible, proved by an
    /// exactly checked certificate; `4` everything else: not verified, unbounded, a
    /// solver failure, an "infeasible" whose certificate only shows a bound
    /// (`no_point_within`) or holds with the strict margins only
    /// (`infeasible_with_margin`: the strict problem the spec states is not decided).
    /// (`1` input errors and `2` usage errors belong to the CLI.)
    pub fn exit_code(self) -> i32 {
        match self {
            Status::Solved => 0,
            Status::Infeasible => 3,
            _ => 4,
        }
    }

    /// The word of the reports (`status` in JSON, `status:` in text).
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Solved => "solved",
            Status::Infeasible => "infeasible",
            Status::Unbounded => "unbounded",
            Status::Failed => "failed",
            Status::InfeasibleWithMargin => "infeasible_with_margin",
            Status::NoPointWithin => "no_point_within",
            Status::InfeasibleUnproven => "infeasible_unproven",
            Status::ControllerNotVerified => "controller_not_verified",
        }
    }
}
