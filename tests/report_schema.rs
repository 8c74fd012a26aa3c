//! The published JSON Schemas (`docs/schema/`) are the ones generated from the report
//! types, `format` changes whenever a schema does, and real outputs of every shipped
//! spec (and of `lmi bisect`) validate against them.

mod common;
use common::{lmi, read};

/// FNV-1a (64 bit) of a schema text: a fingerprint for the format table below.
fn fingerprint(text: &str) -> u64 {
    text.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// Every schema the formats have had: a change of a report's types changes the
/// fingerprint, and this test then fails until the format is bumped and a line added
/// (old formats stay listed, so a format never names two schemas).
const FORMATS: &[(&str, u64)] = &[
    ("lmi-report/2", 0xa8f4fc50fe3eac02),
    // The strategy section typed (no pre-rendered `lines`), centring status and
    // iterations; Status documented from lmi-ir; `error` of a run without an outcome.
    ("lmi-report/3", 0x3e01813e8f922a86),
    // The verdict first: `summary` (verdict words, reason, next steps); `duals` per
    // constraint; `definite_without_margin` typed. (Earlier drafts of /4 never landed.)
    ("lmi-report/4", 0x1613c1b8ab3b5e5c),
    ("lmi-bisect/1", 0xb56feed48c0f5e92),
];

#[test]
fn published_schemas_are_the_generated_ones() {
    for (file, generated) in [
        ("docs/schema/lmi-report.schema.json", lmi::report::schema()),
        ("docs/schema/lmi-bisect.schema.json", lmi::bisect::schema()),
    ] {
        assert!(
            read(file) == generated,
            "{file} is out of date: regenerate it with `lmi schema {}` (and bump the format)",
            if file.contains("bisect") {
                "bisect"
            } else {
                "report"
            }
        );
    }
}

#[test]
fn a_format_names_one_schema() {
    for (format, schema) in [
        (lmi::report::REPORT_FORMAT, lmi::report::schema()),
        (lmi::bisect::BISECT_FORMAT, lmi::bisect::schema()),
    ] {
        let fp = fingerprint(&schema);
        assert!(
            FORMATS.contains(&(format, fp)),
            "the schema of `{format}` has fingerprint {fp:#x}, which FORMATS does not list \
             for it: bump the format constant and add (new format, {fp:#x})"
        );
        let clashes = FORMATS.iter().filter(|(f, _)| *f == format).count();
        assert_eq!(clashes, 1, "`{format}` is listed with more than one schema");
    }
}

fn validator(file: &str) -> jsonschema::Validator {
    let schema: serde_json::Value = serde_json::from_str(&read(file)).unwrap();
    jsonschema::validator_for(&schema).unwrap_or_else(|e| panic!("{file}: {e}"))
}

fn assert_valid(v: &jsonschema::Validator, what: &str, json: &str) {
    let instance: serde_json::Value =
        serde_json::from_str(json).unwrap_or_else(|e| panic!("{what}: not JSON: {e}"));
    let errors: Vec<String> = v
        .iter_errors(&instance)
        .map(|e| format!("{} at {}", e, e.instance_path()))
        .collect();
    assert!(errors.is_empty(), "{what}: {errors:#?}");
}

/// `lmi solve --json -` of every shipped spec: solved with and without controllers,
/// infeasible with a conflict (`gms_servo`, `lugre_servo`), not verified
/// (`gms_servo_literal`), an infeasible run without the conflict search.
#[test]
fn every_spec_report_validates() {
    let v = validator("docs/schema/lmi-report.schema.json");
    let mut specs: Vec<String> = std::fs::read_dir(common::root().join("specs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "lmi"))
        .map(|p| format!("specs/{}", p.file_name().unwrap().to_str().unwrap()))
        .collect();
    specs.sort();
    assert!(specs.len() >= 9, "{specs:?}");
    let mut runs: Vec<Vec<String>> = specs
        .iter()
        .map(|s| vec!["solve".into(), s.clone(), "--json".into(), "-".into()])
        .collect();
    runs.push(
        [
            "solve",
            "specs/gms_servo.lmi",
            "--no-explain",
            "--json",
            "-",
        ]
        .map(String::from)
        .to_vec(),
    );
    let mut statuses = Vec::new();
    for args in runs {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let (code, stdout, err) = lmi(&args);
        assert!([0, 3, 4].contains(&code), "{args:?}: exit {code}: {err}");
        assert_valid(&v, &args.join(" "), &stdout);
        let json: serde_json::Value = serde_json::from_str(&stdout).unwrap();
        // The report's exit code is the process's, and `verified` is `solved`.
        assert_eq!(json["exit_code"], code, "{args:?}");
        assert_eq!(json["verified"], json["status"] == "solved", "{args:?}");
        statuses.push(json["status"].as_str().unwrap().to_string());
    }
    // The runs cover each kind of verdict the specs have.
    for s in ["solved", "infeasible", "failed"] {
        assert!(statuses.iter().any(|x| x == s), "{s}: {statuses:?}");
    }
}

/// A report that does not follow the schema is rejected (the validation is not
/// vacuous): a missing key, an unknown key, a wrong status word, a wrong format.
#[test]
fn the_schema_rejects_what_the_report_never_writes() {
    let v = validator("docs/schema/lmi-report.schema.json");
    let (_, stdout, _) = lmi(&["solve", "specs/lyapunov_2x2.lmi", "--json", "-"]);
    let good: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert!(v.is_valid(&good));
    let mut missing = good.clone();
    missing.as_object_mut().unwrap().remove("verified");
    let mut unknown = good.clone();
    unknown["verified_maybe"] = true.into();
    let mut word = good.clone();
    word["status"] = "almost_solved".into();
    let mut format = good.clone();
    format["format"] = "lmi-report/1".into();
    let mut nested = good.clone();
    nested["constraints"][0]["verdict"] = "fine".into();
    for (what, bad) in [
        ("missing", missing),
        ("unknown", unknown),
        ("word", word),
        ("format", format),
        ("nested", nested),
    ] {
        assert!(!v.is_valid(&bad), "{what} accepted");
    }
}

/// `lmi bisect --json -`: a bracketed boundary with a conflict at the infeasible end.
#[test]
fn bisect_report_validates() {
    let v = validator("docs/schema/lmi-bisect.schema.json");
    let (code, stdout, err) = lmi(&[
        "bisect",
        "tests/data/decay.lmi",
        "--param",
        "alpha",
        "--range",
        "0..5",
        "--tol",
        "0.05",
        "--json",
        "-",
    ]);
    assert_eq!(code, 0, "{err}");
    assert_valid(&v, "bisect", &stdout);
    let json: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(json["exit_code"], 0);
    // The threshold is alpha = 1 by hand (see the spec).
    let b = &json["bracket"];
    assert!(b["feasible"].as_f64().unwrap() < 1.0 && b["infeasible"].as_f64().unwrap() > 1.0);
}

/// A run whose solver failed or panicked still gives a report on the same schema:
/// status `failed`, exit code 4, the error, and nothing claimed solved.
#[test]
fn a_failed_run_report_validates() {
    let v = validator("docs/schema/lmi-report.schema.json");
    let r = lmi::report::Report::failed(
        "x.lmi",
        "the solver panicked: index out of bounds",
        lmi::pipeline::StageTimes::default(),
    );
    let json = r.to_json();
    assert_valid(&v, "failed report", &json);
    let j: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(j["status"], "failed");
    assert_eq!(j["verified"], false);
    assert_eq!(j["exit_code"], 4);
    assert_eq!(j["error"], "the solver panicked: index out of bounds");
    assert_eq!(j["point_checked"], false);
    assert!(
        r.render_text(true).contains("failed"),
        "{}",
        r.render_text(true)
    );
}
