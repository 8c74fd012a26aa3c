//! A compiled-problem snapshot for every top-level spec in `specs/` (issue 3).
//!
//! Each `specs/*.lmi` (not `specs/errors/`, which must fail) is compiled exactly as
//! `lmi compile FILE --emit conic` does it — `lmi::compile_file`, solver settings from
//! the spec's options, `lmi_solver::compile`, `lmi_solver::conic_to_text` — and the
//! readable `lmi-conic/1` text is snapshotted to
//! `tests/snapshots/compiled_snapshots__conic@NAME.lmi.snap`, byte for byte what the
//! CLI prints when run from the workspace root. The file is passed as the relative path
//! `specs/NAME.lmi`, so the `# file:` line does not depend on the checkout location.
//!
//! A changed snapshot is a changed compiler: review it by hand (cone kinds and sizes
//! against the spec's LMIs, unknown counts, margins, equalities as zero rows) before
//! `cargo insta accept`.
//!
//! Size rule: a conic text above [`MAX_CONIC_BYTES`] would not be reviewable; such a
//! spec is snapshotted instead as its IR (`--emit ir`) followed by the conic `stats:`
//! line. No spec in `specs/` is near the limit today (the largest is ~13 KB).

use lmi::dsl::ParamSource;

/// Above this size a conic snapshot is replaced by IR + stats (see the module docs).
const MAX_CONIC_BYTES: usize = 300_000;

/// `--set NAME=EXPR` arguments a spec needs because it declares a `param` without a
/// value. Every top-level spec currently gives all its params values (checked: no
/// `param X: ...` declarations in `specs/*.lmi`), so this is empty; a new spec that
/// needs data goes here, as its header comment says to run it.
const SETS: &[(&str, &[&str])] = &[];

/// Specs that cannot be snapshotted, with the reason. Empty: every top-level spec
/// compiles on its own.
const SKIP: &[(&str, &str)] = &[];

fn params_for(name: &str) -> Vec<ParamSource> {
    SETS.iter()
        .filter(|(n, _)| *n == name)
        .flat_map(|(_, sets)| sets.iter())
        .map(|s| lmi::set_source(s).unwrap_or_else(|e| panic!("{name}: {e}")))
        .collect()
}

/// What `lmi compile specs/NAME.lmi --emit conic` prints (or IR + stats, see above).
fn compiled_text(name: &str) -> String {
    let rel = format!("specs/{name}");
    let c = lmi::compile_file(&rel, &params_for(name)).unwrap_or_else(|e| panic!("{e}"));
    if c.has_errors() {
        let codes: Vec<_> = c
            .diagnostics
            .iter()
            .filter(|d| d.is_error())
            .map(|d| format!("{}: {}", d.code, d.message))
            .collect();
        panic!(
            "`{rel}` has errors (a param without value needs an entry in SETS, \
             or the spec an entry in SKIP): {codes:#?}"
        );
    }
    let p = c.problem.as_ref().expect("no errors, so a problem");
    let settings = lmi::solver::SolverSettings::from_options(&p.options)
        .unwrap_or_else(|e| panic!("`{rel}`: bad options: {e:?}"));
    let compiled = lmi::solver::compile(p, &settings).unwrap_or_else(|e| panic!("`{rel}`: {e}"));
    let conic = lmi::solver::conic_to_text(p, &compiled);
    if conic.len() <= MAX_CONIC_BYTES {
        return conic;
    }
    let stats = conic
        .lines()
        .find(|l| l.starts_with("stats:"))
        .expect("the conic text ends with a stats line");
    format!(
        "# conic text is {} bytes (> {MAX_CONIC_BYTES}): IR and conic stats instead\n{}\n{stats}\n",
        conic.len(),
        lmi::dsl::pretty::problem_to_text(p)
    )
}

#[test]
fn conic() {
    insta::glob!("../specs", "*.lmi", |path| {
        let name = path.file_name().unwrap().to_str().unwrap();
        if let Some((_, why)) = SKIP.iter().find(|(n, _)| *n == name) {
            eprintln!("skipping specs/{name}: {why}");
            return;
        }
        insta::assert_snapshot!(compiled_text(name));
    });
}

/// Same input, same bytes: compiling twice in one process gives identical text (the
/// snapshot comparison checks it against earlier runs).
#[test]
fn compilation_is_deterministic() {
    let mut names: Vec<_> = std::fs::read_dir("specs")
        .expect("run from the workspace root")
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n.ends_with(".lmi") && !SKIP.iter().any(|(s, _)| s == n))
        .collect();
    names.sort();
    assert!(!names.is_empty());
    for name in &names {
        assert_eq!(compiled_text(name), compiled_text(name), "specs/{name}");
    }
}
