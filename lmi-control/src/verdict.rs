//! verdict: the outcome of one check in original coordinates ([`Check`], [`Verdict`])
//! and the rules that judge a value against its tolerance ([`lmi_verdict`],
//! [`equality_verdict`], [`relative_residual`], the cap [`CAP`]), shared by the
//! construct checks ([`crate::closed_loop`]) and the Lyapunov checks ([`crate::check`]).

/// The largest relative tolerance a check in original coordinates may use: a check
/// that would need more "cannot be confirmed".
pub const CAP: f64 = 1e-6;

/// The outcome of one check in original coordinates (`verdict` of the report's
/// checks, in snake case; [`Verdict::as_str`] is the text report's word).
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// Holds with a margin larger than its tolerance.
    Holds,
    /// Within the recovery accuracy (at most [`CAP`]) of the boundary: holds up to that
    /// accuracy.
    Marginal,
    /// Violated by more than its tolerance.
    Fails,
    /// Within its tolerance of the boundary, and the tolerance exceeds [`CAP`]: the
    /// recovery is too inaccurate to tell.
    CannotConfirm,
    /// The constraint has no original-coordinate form (see the module docs): only its
    /// value in the LMI variables is shown.
    LmiOnly,
    /// Not checked here; `method` says why.
    Unchecked,
}

impl Verdict {
    /// True for the verdicts that let `controller verified` be yes.
    pub fn acceptable(self) -> bool {
        !matches!(self, Verdict::Fails | Verdict::CannotConfirm)
    }

    pub fn as_str(self) -> &'static str {
        match self {
            Verdict::Holds => "holds",
            Verdict::Marginal => "marginal",
            Verdict::Fails => "FAILS",
            Verdict::CannotConfirm => "cannot be confirmed",
            Verdict::LmiOnly => "LMI only",
            Verdict::Unchecked => "unchecked",
        }
    }
}

/// One check in original coordinates.
#[derive(Clone, Debug)]
pub struct Check {
    /// The constraint it comes from.
    pub constraint: String,
    /// What was checked, e.g. `poles in disk |s - 0| < 10`, `H-infinity norm`.
    pub what: String,
    /// The computed value and the bound it is compared with (`value` must be below
    /// `bound` for norms; for margins `value` must be above `bound`; for the
    /// original-coordinate LMIs the bound is the tolerance, see the module docs).
    pub value: f64,
    pub bound: f64,
    /// `verdict` is [`Verdict::Holds`] or [`Verdict::Marginal`].
    pub holds: bool,
    pub verdict: Verdict,
    /// How it was computed.
    pub method: String,
}

impl Check {
    pub(crate) fn new(
        constraint: &str,
        what: impl Into<String>,
        value: f64,
        bound: f64,
        verdict: Verdict,
        method: impl Into<String>,
    ) -> Check {
        Check {
            constraint: constraint.to_string(),
            what: what.into(),
            value,
            bound,
            holds: matches!(verdict, Verdict::Holds | Verdict::Marginal),
            verdict,
            method: method.into(),
        }
    }

    /// A comparison that holds when `ok`.
    pub(crate) fn pass(
        constraint: &str,
        what: impl Into<String>,
        value: f64,
        bound: f64,
        ok: bool,
        method: impl Into<String>,
    ) -> Check {
        let v = if ok { Verdict::Holds } else { Verdict::Fails };
        Check::new(constraint, what, value, bound, v, method)
    }

    pub(crate) fn unchecked(
        constraint: &str,
        what: impl Into<String>,
        why: impl Into<String>,
    ) -> Check {
        Check::new(
            constraint,
            what,
            f64::NAN,
            f64::NAN,
            Verdict::Unchecked,
            why,
        )
    }
}

/// The verdict on an LMI check: `value` (normalised smallest eigenvalue, which must be
/// positive) against its tolerance `tol`.
pub fn lmi_verdict(value: f64, tol: f64) -> Verdict {
    if value.is_nan() || tol.is_nan() {
        return Verdict::CannotConfirm;
    }
    if value > tol {
        Verdict::Holds
    } else if value < -tol {
        Verdict::Fails
    } else if tol > CAP {
        Verdict::CannotConfirm
    } else {
        Verdict::Marginal
    }
}

/// The verdict on an equality: its largest relative residual in original coordinates
/// against `solved` (the residual of the solved equality at the point, which the
/// verification of the LMIs judges) plus `recovery` (the effect of the recovery
/// error), all relative to the terms. Only `recovery` is capped: above [`CAP`] a
/// residual within the tolerance cannot be confirmed.
pub fn equality_verdict(residual: f64, solved: f64, recovery: f64) -> Verdict {
    if residual.is_nan() || solved.is_nan() || recovery.is_nan() {
        Verdict::CannotConfirm
    } else if residual > solved + recovery {
        Verdict::Fails
    } else if recovery > CAP {
        Verdict::CannotConfirm
    } else {
        Verdict::Holds
    }
}

/// The largest relative residual of an equality, max over entries of |r_ij| / t_ij with
/// t_ij = |c₀| + Σ|cₖxₖ| the size of the entry's terms at the point (an entry whose
/// terms are all zero counts only if its residual is nonzero, then as infinite).
pub fn relative_residual(residual: &[f64], terms: &[f64]) -> f64 {
    residual
        .iter()
        .zip(terms)
        .map(|(&r, &t)| {
            if r == 0.0 {
                0.0
            } else if t > 0.0 {
                r.abs() / t
            } else {
                f64::INFINITY
            }
        })
        .fold(0.0, f64::max)
}

/// A check whose value could not be computed (it fails).
pub fn failed(name: &str, what: &str, why: &str) -> Check {
    Check::new(
        name,
        what,
        f64::NAN,
        f64::NAN,
        Verdict::Fails,
        format!("could not be computed: {why}"),
    )
}
