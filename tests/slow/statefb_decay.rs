//! State feedback with a decay-rate region and an H∞ bound (`specs/statefb_decay_hinf.lmi`)
//! against the independent Riccati references of `tests/data/plants` (`hinf_sf_opt` for
//! α = 0 and `hinf_sf_decay` for α > 0: the one-Riccati state-feedback test of Doyle,
//! Glover, Khargonekar & Francis (1989) on A + αI, bisected by
//! `tests/data/plants/riccati_ref.py`; see its `hinf_sf_method`). Static state feedback
//! is optimal when D11 = 0, so only those plants are compared.
//!
//! The LMI optimum approaches the infimum from above: the strict LMIs carry the relative
//! margin 1e-7 and Clarabel's gap tolerance is 1e-8, so the expected excess is of
//! order 1e-7; many of these infima are high-gain limits that no finite gain attains
//! (`attained: false` in the data), where the solver's point sits on a very flat,
//! ill-conditioned face. The tolerance is 1e-5 relative, the same as issue 8's
//! output-feedback tests; the measured errors are printed.

use crate::common;

use serde_json::Value;

const TOL: f64 = 1e-5;

/// α = 0 cases outside [`TOL`], as measured (|rel| rounded up; `verified` of the run).
/// The same random plants are HARD for output feedback (tests/slow/reuse_designs.rs):
/// ill-conditioned optima (cond of the Lyapunov matrix near 1e12) where Clarabel stops
/// short or the strict LMI ends violated by ~1e-8 relative. The test fails when an entry
/// passes (then remove it) or gets worse.
///
/// n8, n12 and n15 were unverified optima (|rel| 4.6e-5, 6.5e-6, 3.2e-4). Since issue 13
/// their direct solves still do not verify, and the strategy reports a verified design
/// from the margin problem and the bisection on the objective instead
/// (`lmi-solver/src/strategy.rs`, steps 5-6), which stops farther from the optimum
/// (measured 1.53e-4, 9.13e-5, 4.08e-3): a verified design, not shown optimal.
const HARD: &[(&str, f64, bool)] = &[
    ("rand_dgkf_n8", 1.6e-4, true),
    ("rand_dgkf_n10", 2.2e-5, true),
    ("rand_dgkf_n12", 9.2e-5, true),
    ("rand_dgkf_n15", 4.1e-3, true),
];

fn plant(name: &str) -> Value {
    serde_json::from_str(&common::read(&format!("tests/data/plants/{name}.json"))).unwrap()
}

fn data(name: &str, v: &Value) -> lmi_dsl::ParamSource {
    let mut obj = serde_json::Map::new();
    for k in ["A", "B1", "B2", "C1", "D11", "D12"] {
        obj.insert(k.to_string(), v[k].clone());
    }
    lmi_dsl::ParamSource::Data {
        file: format!("tests/data/plants/{name}.json"),
        text: Value::Object(obj).to_string(),
        pointer: None,
    }
}

fn d11_is_zero(v: &Value) -> bool {
    v["D11"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|r| r.as_array().unwrap().iter())
        .all(|x| x.as_f64() == Some(0.0))
}

#[test]
fn state_feedback_optimum_matches_riccati_with_and_without_decay() {
    let index: Value = serde_json::from_str(&common::read("tests/data/plants/index.json")).unwrap();
    let mut lines = Vec::new();
    let mut bad = Vec::new();
    let mut compared = 0;
    for name in index["plants"].as_array().unwrap() {
        let name = name.as_str().unwrap();
        let v = plant(name);
        if !d11_is_zero(&v) {
            continue;
        }
        let r = &v["reference"];
        let sf_opt = r["hinf_sf_opt"].as_f64().unwrap();
        let mut cases = vec![(0.0, sf_opt)];
        for d in r["hinf_sf_decay"].as_array().into_iter().flatten() {
            cases.push((
                d["alpha"].as_f64().unwrap(),
                d["hinf_sf_opt"].as_f64().unwrap(),
            ));
        }
        for (alpha, reference) in cases {
            let run = common::solve(
                "specs/statefb_decay_hinf.lmi",
                &[data(name, &v), common::set("alpha", &format!("{alpha:e}"))],
                &["centre=0"],
            );
            let got = run
                .outcome
                .solution
                .as_ref()
                .and_then(|s| s.objective)
                .unwrap_or(f64::NAN);
            let verified = run.outcome.verified();
            let rel = got / reference - 1.0;
            compared += 1;
            lines.push(format!(
                "{name:<26} alpha {alpha:<4} ref {reference:.9e} lmi {got:.9e} rel {rel:+.2e} verified {verified}"
            ));
            if alpha == 0.0 {
                let ok = verified && rel.abs() <= TOL;
                match HARD.iter().find(|h| h.0 == name) {
                    Some(&(_, worst, v_rec)) => {
                        if ok {
                            bad.push(format!(
                                "{name}: listed in HARD but passes now (rel {rel:+.2e})"
                            ));
                        } else if rel.abs() > worst || verified != v_rec {
                            bad.push(format!(
                                "{name}: HARD records |rel| <= {worst:e}, verified {v_rec}; now {rel:+.2e}, verified {verified}"
                            ));
                        }
                    }
                    None if !ok => bad.push(format!(
                        "{name} alpha 0: rel {rel:+.2e}, verified {verified}"
                    )),
                    None => {}
                }
            } else {
                let within = got >= sf_opt * (1.0 - TOL) && got <= reference * (1.0 + TOL);
                if !(verified && within) {
                    bad.push(format!(
                        "{name} alpha {alpha}: {got} outside [{}, {}] or not verified ({verified})",
                        sf_opt * (1.0 - TOL),
                        reference * (1.0 + TOL)
                    ));
                }
            }
        }
    }
    eprintln!("{}", lines.join("\n"));
    assert!(compared >= 10, "only {compared} cases");
    assert!(bad.is_empty(), "{}\n{}", bad.join("\n"), lines.join("\n"));
}
