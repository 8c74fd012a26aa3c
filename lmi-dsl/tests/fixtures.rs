//! Diagnostics fixtures: every file in `specs/errors/` must produce exactly the
//! diagnostics written inline in it, as lines
//! `//~ CODE @LINE:COL message` (in the order of their position). Lines
//! `//@ set NAME=EXPR` and `//@ data JSON` supply params as `--set`/`--data` would.
//! Each expected line was written by hand from the fixture's purpose (its first comment)
//! and reviewed against the rendered message.

use lmi_dsl::diagnostics::{Severity, render};
use lmi_dsl::span::SourceSet;
use lmi_dsl::{ParamSource, compile};

fn actual_lines(diags: &[lmi_dsl::diagnostics::Diagnostic], sources: &SourceSet) -> Vec<String> {
    let mut v: Vec<(u32, u32, u32, String)> = diags
        .iter()
        .map(|d| {
            let span = d.primary_span().unwrap_or_default();
            let loc = sources.loc(span);
            let sev = match d.severity {
                Severity::Error => "",
                Severity::Warning => "",
            };
            let at = if span.file == 0 {
                format!("@{}:{}", loc.line, loc.col)
            } else {
                format!("@{}:{}:{}", sources.file(span.file).name, loc.line, loc.col)
            };
            (
                span.file,
                loc.line,
                loc.col,
                format!("{}{} {at} {}", sev, d.code, d.message),
            )
        })
        .collect();
    v.sort();
    v.into_iter().map(|x| x.3).collect()
}

/// The fixture's `//@` params and `//~` expected lines.
fn directives(text: &str) -> (Vec<ParamSource>, Vec<String>) {
    let mut params = Vec::new();
    let mut expected = Vec::new();
    for line in text.lines() {
        if let Some(rest) = line.strip_prefix("//@ set ") {
            let (name, expr) = lmi_dsl::data::split_set(rest).expect("fixture set");
            params.push(ParamSource::Set { name, expr });
        } else if let Some(rest) = line.strip_prefix("//@ data ") {
            params.push(ParamSource::Data {
                file: "data.json".into(),
                text: rest.to_string(),
                pointer: None,
            });
        } else if let Some(rest) = line.strip_prefix("//~ ") {
            expected.push(rest.to_string());
        }
    }
    (params, expected)
}

pub fn check_fixture(path: &std::path::Path) -> Result<(), String> {
    let text = std::fs::read_to_string(path).map_err(|e| e.to_string())?;
    let (params, expected) = directives(&text);
    let name = format!(
        "specs/errors/{}",
        path.file_name().unwrap().to_string_lossy()
    );
    let c = compile(&name, &text, &params);
    let actual = actual_lines(&c.diagnostics, &c.sources);
    if !c.diagnostics.iter().any(|d| d.is_error())
        && !path
            .file_name()
            .unwrap()
            .to_string_lossy()
            .starts_with("warn_")
    {
        return Err(format!("{name}: expected at least one error"));
    }
    if actual != expected {
        let rendered = render(
            &c.diagnostics,
            &c.sources,
            lmi_dsl::diagnostics::RenderStyle::Plain,
        );
        return Err(format!(
            "{name}:\n--- expected\n{}\n--- actual\n{}\n--- rendered\n{rendered}",
            expected.join("\n"),
            actual.join("\n")
        ));
    }
    Ok(())
}

#[test]
fn every_error_fixture_gives_its_diagnostics() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs/errors");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "lmi"))
        .collect();
    files.sort();
    assert!(
        files.len() >= 30,
        "at least 30 fixtures, found {}",
        files.len()
    );
    let failures: Vec<String> = files
        .iter()
        .filter_map(|f| check_fixture(f).err())
        .collect();
    assert!(
        failures.is_empty(),
        "{} fixture(s) failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

/// Snapshots of the rendered diagnostics (plain style, as on a pipe) of every fixture:
/// the codes, places and messages are checked above against hand-written lines; these
/// show the whole rendering (labels, help, notes, source excerpts), so a change of a
/// message or of the renderer shows in review (`cargo insta review`).
#[test]
fn rendered_diagnostics_of_every_fixture() {
    insta::glob!("../../specs/errors", "*.lmi", |path| {
        let text = std::fs::read_to_string(path).unwrap();
        let (params, _) = directives(&text);
        let name = format!(
            "specs/errors/{}",
            path.file_name().unwrap().to_string_lossy()
        );
        let c = compile(&name, &text, &params);
        insta::assert_snapshot!(render(
            &c.diagnostics,
            &c.sources,
            lmi_dsl::diagnostics::RenderStyle::Plain
        ));
    });
}
