//! `lmi bisect FILE --param NAME --range LO..HI`: the feasibility boundary of a
//! param, the spec parsed once ([`lmi_dsl::Model`]).

use std::process::ExitCode;

use super::{input, show_diagnostics};
use crate::{BisectArgs, BoundaryArg};

pub fn cmd_bisect(a: &BisectArgs) -> ExitCode {
    if let Err(code) = super::check_options(&a.options) {
        return code;
    }
    let (params, text) = match input(&a.spec) {
        Ok(x) => x,
        Err(code) => return code,
    };
    // `1...3` splits as `1` and `.3`: a third dot makes the range ambiguous, an error
    // rather than a silent 1..0.3.
    if let Some(Err(e)) = a.json.as_deref().map(lmi::check_output_path) {
        return e.report();
    }
    let range = a
        .range
        .split_once("..")
        .filter(|(l, h)| !h.trim_start().starts_with('.') && !l.trim_end().ends_with('.'))
        .and_then(|(l, h)| Some((l.trim().parse::<f64>().ok()?, h.trim().parse::<f64>().ok()?)));
    let Some((lo, hi)) = range.filter(|(l, h)| l.is_finite() && h.is_finite() && l != h) else {
        eprintln!(
            "error: `--range {}`: expected LO..HI with two different numbers, e.g. `--range 1..400`",
            a.range
        );
        return ExitCode::from(2);
    };
    // Parse once; check the spec (and that the param exists) once, with diagnostics.
    let model = lmi_dsl::Model::parse(&a.spec.file, &text)
        .with_limit_overrides(lmi::pipeline::limit_overrides(&a.options));
    let c = model.compile(&params);
    show_diagnostics(&c, &a.spec);
    if c.has_errors() {
        return ExitCode::from(1);
    }
    let Some(value) = c.problem.as_ref().and_then(|p| p.params.get(&a.param)) else {
        eprintln!("error: `{}` is not a param of `{}`", a.param, a.spec.file);
        return ExitCode::from(1);
    };
    if value.rows * value.cols != 1 {
        eprintln!(
            "error: `{}` is {}x{}: only a scalar param can be bisected",
            a.param, value.rows, value.cols
        );
        return ExitCode::from(1);
    }
    let activity = lmi::progress::Activity::start("bisecting", true);
    let result = lmi::bisect::bisect(&lmi::bisect::BisectRequest {
        model: &model,
        params: &params,
        param: &a.param,
        lo,
        hi,
        tol: a.tol,
        options: &a.options,
        explain: !a.no_explain,
        boundary: match a.boundary {
            BoundaryArg::Certified => lmi::bisect::Boundary::Certified,
            BoundaryArg::Verified => lmi::bisect::Boundary::Verified,
        },
    });
    drop(activity);
    match result {
        Ok(b) => {
            let report = lmi::bisect::BisectReport::new(&a.spec.file, &b);
            if a.json.as_deref() == Some("-") {
                eprint!("{}", lmi::bisect::report_text(&b));
            } else {
                if let Err(e) = lmi::write_stdout(&lmi::bisect::report_text(&b)) {
                    return e.report();
                }
            }
            if let Some(out) = &a.json
                && let Err(e) = lmi::write_atomic(out, &report.to_json())
            {
                return e.report();
            }
            ExitCode::from(report.exit_code as u8)
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
    }
}
