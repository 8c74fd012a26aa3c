//! The one report of a run, typed: [`Report::new`] builds it once from a
//! [`pipeline::Run`] (and the conflict, when one was searched), with `status`,
//! `verified` and the exit code from the run's one verdict
//! ([`pipeline::Run::status`]); text ([`Report::render_text`]) and JSON
//! ([`Report::to_json`]) are both rendered from that value. The JSON Schema is
//! generated from these types ([`schema`]) and published at
//! `docs/schema/lmi-report.schema.json`; `tests/report_schema.rs` checks that the file
//! is current, that `format` changes whenever the schema does, and that the reports of
//! every shipped spec validate against it.
//!
//! Stage: `Run` (+ `Conflict`) → [`Report`] → text / JSON.

use std::collections::BTreeMap;

use lmi_solver::report::{MatrixValue, Num, SolveSection, Status};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::controller::{self, ControllerReport, Recovered};
use crate::explain::Conflict;
use crate::pipeline::{self, StageTimes};
use crate::summary::Summary;

/// Version tag of the JSON report; bumped whenever its schema changes (a test holds
/// the schema's fingerprint for each format).
pub const REPORT_FORMAT: &str = "lmi-report/4";

/// The report of one `lmi solve --json`: the verdict, the solve and its verification,
/// the recovered controllers and their checks, and the conflict of an infeasible
/// problem. Numbers that are not finite are `null`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[schemars(title = "lmi-report")]
pub struct Report {
    /// `lmi-report/4`.
    pub format: String,
    pub file: String,
    /// The verdict in plain words, its reason and the next steps: the opening block
    /// of the text report ([`Summary`]).
    pub summary: Summary,
    /// The verdict of the whole run (solve, verification and controllers).
    pub status: Status,
    /// `status` is `solved`: the point holds every original constraint (at least
    /// within tolerance), the objective agrees, and every recovered controller is
    /// verified in original coordinates.
    pub verified: bool,
    /// The process exit code of `lmi solve` for this report (0, 3 or 4).
    pub exit_code: i32,
    #[serde(flatten)]
    pub solve: SolveSection,
    /// Seconds per stage; the solver's stages are summed over its attempts.
    pub timings: StageTimes,
    /// The recovered controller of each `synth`, by name (`{}` without `synth`).
    pub controller: BTreeMap<String, ControllerEntry>,
    /// The checks of the recovered controllers in original coordinates (`null`
    /// without `synth` or without a point).
    pub closed_loop: Option<ClosedLoopReport>,
    /// Every recovered controller verified (`null` without `synth` or a point).
    pub controller_verified: Option<bool>,
    /// For a proved infeasibility: an irreducible infeasible subset of the constraints
    /// (`null` when not searched).
    pub conflict: Option<Conflict>,
    /// Per constraint, in order: its dual matrix in original units, whether it is
    /// active, and the first-order sensitivity of the optimum to its constant term
    /// (`lmi_solver::duals`; sign conventions there), or why none is available.
    pub duals: Vec<lmi_solver::ConstraintDualReport>,
    /// Why the run produced no outcome (status `failed`): the solver failed or
    /// panicked; absent otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

/// One recovered controller.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ControllerEntry {
    /// Full-order output feedback, Eq. (36)-(37).
    Outfb {
        #[serde(rename = "Ac")]
        ac: MatrixValue,
        #[serde(rename = "Bc")]
        bc: MatrixValue,
        #[serde(rename = "Cc")]
        cc: MatrixValue,
        #[serde(rename = "Dc")]
        dc: MatrixValue,
        #[serde(rename = "P_tilde")]
        p_tilde: MatrixValue,
        #[serde(rename = "P_tilde_min_eig")]
        p_tilde_min_eig: Num,
        #[serde(rename = "cond_I_minus_PQ")]
        cond_i_minus_pq: Num,
        #[serde(rename = "cond_M")]
        cond_m: Num,
        #[serde(rename = "cond_N")]
        cond_n: Num,
        eq37_residual: Num,
        recovery_error: Num,
        /// Closed-loop eigenvalues as `[re, im]`.
        eigenvalues: Vec<[Num; 2]>,
    },
    /// State feedback K = W inv(Y).
    Statefb {
        #[serde(rename = "K")]
        k: MatrixValue,
        #[serde(rename = "cond_Y")]
        cond_y: Num,
        recovery_error: Num,
        eigenvalues: Vec<[Num; 2]>,
    },
    /// A gain on a one-state system, K = w / p.
    Pgain {
        #[serde(rename = "K")]
        k: MatrixValue,
        p: Num,
        recovery_error: Num,
        eigenvalues: Vec<[Num; 2]>,
    },
    /// The recovery failed.
    Failed { error: String },
}

/// One check in original coordinates.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct CheckReport {
    pub constraint: String,
    pub what: String,
    pub value: Num,
    pub bound: Num,
    pub holds: bool,
    pub verdict: controller::Verdict,
    pub method: String,
}

/// The checks of the recovered controllers.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ClosedLoopReport {
    pub checks: Vec<CheckReport>,
    /// Constraints that have no form in original coordinates.
    pub not_expressible: Vec<String>,
    pub analysis: Option<controller::Analysis>,
}

fn eigenvalues(e: &[(f64, f64)]) -> Vec<[Num; 2]> {
    e.iter().map(|&(re, im)| [Num(re), Num(im)]).collect()
}

/// A controller matrix, always as rows (also 1x1: `Dc[0][0]` reads the same whatever
/// the plant's size).
fn matrix(m: &lmi_control::systems::Matrix) -> MatrixValue {
    MatrixValue::Rows(
        (0..m.rows)
            .map(|i| (0..m.cols).map(|j| Num(m.get(i, j))).collect())
            .collect(),
    )
}

fn controller_entries(r: &ControllerReport) -> BTreeMap<String, ControllerEntry> {
    r.synths
        .iter()
        .map(|s| {
            let (err, eigs) = (Num(s.recovery_error), eigenvalues(&s.eigenvalues));
            let entry = match &s.recovered {
                Ok(Recovered::OutputFeedback {
                    controller: k,
                    p_tilde,
                    p_tilde_min_eig,
                    cond_i_minus_pq,
                    cond_m,
                    cond_n,
                    residual,
                    ..
                }) => ControllerEntry::Outfb {
                    ac: matrix(&k.ac),
                    bc: matrix(&k.bc),
                    cc: matrix(&k.cc),
                    dc: matrix(&k.dc),
                    p_tilde: matrix(p_tilde),
                    p_tilde_min_eig: Num(*p_tilde_min_eig),
                    cond_i_minus_pq: Num(*cond_i_minus_pq),
                    cond_m: Num(*cond_m),
                    cond_n: Num(*cond_n),
                    eq37_residual: Num(*residual),
                    recovery_error: err,
                    eigenvalues: eigs,
                },
                Ok(Recovered::StateFeedback { k, cond_y, .. }) => ControllerEntry::Statefb {
                    k: matrix(k),
                    cond_y: Num(*cond_y),
                    recovery_error: err,
                    eigenvalues: eigs,
                },
                Ok(Recovered::ScalarGain { kappa, p, .. }) => ControllerEntry::Pgain {
                    k: matrix(kappa),
                    p: Num(*p),
                    recovery_error: err,
                    eigenvalues: eigs,
                },
                Err(e) => ControllerEntry::Failed {
                    error: e.to_string(),
                },
            };
            (s.name.clone(), entry)
        })
        .collect()
}

fn closed_loop(r: &ControllerReport) -> ClosedLoopReport {
    ClosedLoopReport {
        checks: r
            .checks
            .iter()
            .map(|c| CheckReport {
                constraint: c.constraint.clone(),
                what: c.what.clone(),
                value: Num(c.value),
                bound: Num(c.bound),
                holds: c.holds,
                verdict: c.verdict,
                method: c.method.clone(),
            })
            .collect(),
        not_expressible: r.not_expressible.clone(),
        analysis: r.analysis.clone(),
    }
}

impl Report {
    /// The report of `run`, with the `conflict` found for it (if searched); its status
    /// is the run's verdict ([`pipeline::Run::status`], decided there only), and
    /// `verified` and the exit code follow from it.
    pub fn new(run: &pipeline::Run, conflict: Option<Conflict>) -> Report {
        let problem = run
            .compilation
            .problem
            .as_ref()
            .expect("a run has a problem");
        let has_controllers = !run.controllers.synths.is_empty();
        let controller_verified = has_controllers.then(|| run.controllers.verified());
        let status = run.status();
        Report {
            format: REPORT_FORMAT.to_string(),
            file: problem.file.clone(),
            summary: Summary::placeholder(),
            status,
            verified: status == Status::Solved,
            exit_code: status.exit_code(),
            solve: SolveSection::new(problem, &run.outcome),
            timings: run.times,
            controller: controller_entries(&run.controllers),
            closed_loop: has_controllers.then(|| closed_loop(&run.controllers)),
            controller_verified,
            conflict,
            duals: lmi_solver::constraint_duals(problem, &run.outcome),
            error: None,
        }
        .summarised()
    }

    /// The report with its [`Summary`] computed from the rest.
    fn summarised(mut self) -> Report {
        self.summary = Summary::of(&self);
        debug_assert_eq!(self.summary.verdict.exit_code(), self.exit_code);
        self
    }

    /// The report of a run of `file` that produced no outcome: the solver failed or
    /// panicked (`error`). Status `failed`, exit code 4, nothing solved or verified.
    pub fn failed(file: &str, error: &str, times: StageTimes) -> Report {
        let status = Status::Failed;
        Report {
            format: REPORT_FORMAT.to_string(),
            file: file.to_string(),
            summary: Summary::placeholder(),
            status,
            verified: false,
            exit_code: status.exit_code(),
            solve: SolveSection::failed(error),
            timings: times,
            controller: BTreeMap::new(),
            closed_loop: None,
            controller_verified: None,
            conflict: None,
            duals: Vec::new(),
            error: Some(error.to_string()),
        }
        .summarised()
    }

    /// The JSON text, pretty-printed, with a final newline.
    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).expect("a report serialises");
        s.push('\n');
        s
    }

    /// The readable report: the verdict block ([`Summary::render`]); with `verbose`,
    /// then the evidence: the solve, the controllers and their checks, the conflict.
    pub fn render_text(&self, verbose: bool) -> String {
        let summary = self.summary.render(self, verbose);
        if !verbose {
            return summary;
        }
        format!("{summary}\n{}", self.evidence_text())
    }

    /// The full evidence of `--verbose`.
    fn evidence_text(&self) -> String {
        let t = &self.timings;
        let times = lmi_solver::Timings {
            compile_s: t.compile_s,
            solve_s: t.solve_s,
            retrieve_s: t.retrieve_s,
            verify_s: t.verify_s,
        };
        let mut s = self.solve.render_text(&self.file, self.status, &times);
        s.push_str(&self.duals_text());
        s.push_str(&self.controllers_text());
        if let Some(c) = &self.conflict {
            s.push_str(&crate::explain::report_text(c));
        }
        s
    }

    /// The duals section of `--verbose`: per constraint, tr Z, active or slack, and
    /// the sensitivity of the optimum to shifting it (`F + t·I`).
    fn duals_text(&self) -> String {
        use lmi_dsl::numfmt::fmt_report;
        if self.duals.is_empty() {
            return String::new();
        }
        let mut s = String::from(
            "\nduals (dual matrix Z of each constraint read as F(x) >= 0; d objective / dt for F + t*I, first order):\n",
        );
        for d in &self.duals {
            let line = match (&d.dual, &d.unavailable) {
                (Some(v), _) => format!(
                    "{:<16} {:<7} tr Z = {:<14} d objective / dt = {}",
                    d.name,
                    if v.active { "active" } else { "slack" },
                    v.trace.map_or("-".into(), |t| fmt_report(t.0)),
                    v.sensitivity.map_or("-".into(), |t| fmt_report(t.0))
                ),
                (None, Some(u)) => format!("{:<16} unavailable: {}", d.name, u.reason),
                (None, None) => format!("{:<16} unavailable", d.name),
            };
            s.push_str("  ");
            s.push_str(line.trim_end());
            s.push('\n');
        }
        s
    }

    fn controllers_text(&self) -> String {
        use lmi_dsl::numfmt::fmt_report;
        let mut s = String::new();
        if self.controller.is_empty() {
            return s;
        }
        let f = |n: &Num| fmt_report(n.0);
        s.push_str("\ncontrollers (recovered from the solution):\n");
        for (name, c) in &self.controller {
            let eigs = match c {
                ControllerEntry::Outfb {
                    ac,
                    bc,
                    cc,
                    dc,
                    p_tilde_min_eig,
                    cond_i_minus_pq,
                    cond_m,
                    cond_n,
                    eq37_residual,
                    eigenvalues,
                    ..
                } => {
                    s.push_str(&format!(
                        "  {name}: full-order output feedback, Eq. (36)-(37); I - PQ = M N' by a balanced SVD\n"
                    ));
                    s.push_str(&format!(
                        "    cond(I - PQ) = {}, cond(M) = cond(N) = {} / {}, Eq. (37) residual {}, min eig P~ = {}\n",
                        f(cond_i_minus_pq),
                        f(cond_m),
                        f(cond_n),
                        f(eq37_residual),
                        f(p_tilde_min_eig)
                    ));
                    for (n, m) in [("Ac", ac), ("Bc", bc), ("Cc", cc), ("Dc", dc)] {
                        s.push_str(&format!("    {n} =\n{}", matrix_text(m)));
                    }
                    eigenvalues.as_slice()
                }
                ControllerEntry::Statefb {
                    k,
                    cond_y,
                    eigenvalues,
                    ..
                } => {
                    s.push_str(&format!(
                        "  {name}: state feedback K = W inv(Y), cond(Y) = {}\n",
                        f(cond_y)
                    ));
                    s.push_str(&format!("    K =\n{}", matrix_text(k)));
                    eigenvalues.as_slice()
                }
                ControllerEntry::Pgain {
                    k, p, eigenvalues, ..
                } => {
                    s.push_str(&format!(
                        "  {name}: scalar-Lyapunov gain K = w / p, p = {}\n",
                        f(p)
                    ));
                    s.push_str(&format!("    K =\n{}", matrix_text(k)));
                    eigenvalues.as_slice()
                }
                ControllerEntry::Failed { error } => {
                    s.push_str(&format!("  {name}: recovery failed: {error}\n"));
                    &[]
                }
            };
            if !eigs.is_empty() {
                let e: Vec<String> = eigs
                    .iter()
                    .map(|[re, im]| {
                        if im.0 == 0.0 {
                            f(re)
                        } else {
                            format!(
                                "{} {} {}j",
                                f(re),
                                if im.0 < 0.0 { "-" } else { "+" },
                                fmt_report(im.0.abs())
                            )
                        }
                    })
                    .collect();
                s.push_str(&format!("    closed-loop eigenvalues: {}\n", e.join(", ")));
            }
        }
        if let Some(cl) = &self.closed_loop {
            s.push_str("\nchecks in original coordinates (independent of the LMIs):\n");
            for c in &cl.checks {
                let numbers = match c.verdict {
                    controller::Verdict::Unchecked => String::new(),
                    controller::Verdict::LmiOnly => format!(": {}", f(&c.value)),
                    _ if c.bound.0.is_nan() => format!(": {}", f(&c.value)),
                    _ => format!(": {} (bound {})", f(&c.value), f(&c.bound)),
                };
                s.push_str(&format!(
                    "  {:<18} {:<6} {}{}\n      {}\n",
                    c.constraint,
                    c.verdict.as_str(),
                    c.what,
                    numbers,
                    c.method
                ));
            }
            if let Some(a) = &cl.analysis {
                s.push_str(&format!(
                    "analysis of the recovered controller (a fresh Lyapunov matrix, the controller and the other variables fixed; solved and proved like a spec): {}, {} (margin {}, {} attempt{})\n",
                    if a.verified { "verified" } else { "NOT verified" },
                    a.status.as_str(),
                    fmt_report(a.margin),
                    a.attempts,
                    if a.attempts == 1 { "" } else { "s" }
                ));
                s.push_str(&format!(
                    "  constraints analysed: {}\n",
                    a.constraints.join(", ")
                ));
                if !a.missing.is_empty() {
                    s.push_str(&format!(
                        "  not in the analysis (no reading with the controller fixed): {}\n",
                        a.missing.join(", ")
                    ));
                }
            }
        }
        s.push_str(&format!(
            "controller verified in original coordinates: {}\n",
            if self.controller_verified == Some(true) {
                "yes"
            } else {
                "no"
            }
        ));
        s
    }
}

/// A matrix as rows `[ a  b ]`, indented under its name.
fn matrix_text(m: &MatrixValue) -> String {
    m.lines()
        .iter()
        .map(|l| format!("      [ {l} ]\n"))
        .collect()
}

/// The JSON Schema of [`Report`] (the text of `docs/schema/lmi-report.schema.json`).
pub fn schema() -> String {
    schema_text(schemars::schema_for!(Report), REPORT_FORMAT)
}

/// Keys written only where they apply (`skip_serializing_if`); every other key of
/// every object is always written (`null` when it has no value).
const OPTIONAL_KEYS: &[&str] = &[
    "min_eig",
    "residual",
    "rel_residual",
    "margin_from_point",
    "error",
];

/// A generated schema made as strict as the output: every key required except
/// [`OPTIONAL_KEYS`], no key that the schema does not name, and `format` fixed to
/// `format`.
pub fn schema_text(schema: schemars::Schema, format: &str) -> String {
    fn tighten(v: &mut serde_json::Value) {
        match v {
            serde_json::Value::Object(o) => {
                if let Some(serde_json::Value::Object(props)) = o.get("properties") {
                    let required: Vec<serde_json::Value> = props
                        .keys()
                        .filter(|k| !OPTIONAL_KEYS.contains(&k.as_str()))
                        .map(|k| serde_json::Value::from(k.as_str()))
                        .collect();
                    o.insert("required".into(), required.into());
                    o.insert("additionalProperties".into(), false.into());
                }
                o.values_mut().for_each(tighten);
            }
            serde_json::Value::Array(a) => a.iter_mut().for_each(tighten),
            _ => {}
        }
    }
    let mut v = schema.to_value();
    tighten(&mut v);
    v["properties"]["format"] = serde_json::json!({ "const": format });
    let mut s = serde_json::to_string_pretty(&v).expect("a schema serialises");
    s.push('\n');
    s
}
