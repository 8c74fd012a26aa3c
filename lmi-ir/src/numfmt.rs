//! The toolkit's number formats, one definition each, for one purpose each:
//! [`fmt_value`] (10 significant digits) where a number is a value the user may copy
//! back into a spec (IR text, diagnostics, `--set` values, bisection brackets), and
//! [`fmt_report`] (7 significant digits) in solve and controller reports and the
//! `lmi-conic/1` snapshot. (The simulator's CSVs use a fixed digit count of their
//! own, `gms_sim::io::fmt_num`.)

/// The VALUE format (IR text, diagnostics, parameter values, bisection brackets): integers
/// exactly (up to 1e15), other values with 10 significant digits, plain notation for magnitudes
/// in [1e-4, 1e10), scientific otherwise, trailing zeros trimmed, `-0` as `0`.
pub fn fmt_value(x: f64) -> String {
    if x == 0.0 {
        return "0".to_string();
    }
    if !x.is_finite() {
        return if x.is_nan() {
            "NaN".into()
        } else if x > 0.0 {
            "inf".into()
        } else {
            "-inf".into()
        };
    }
    if x.fract() == 0.0 && x.abs() < 1e15 {
        return format!("{}", x as i64);
    }
    let sci = format!("{:.9e}", x);
    let (mant, exp) = sci.split_once('e').expect("scientific format");
    let exp: i32 = exp.parse().expect("exponent");
    if (-4..10).contains(&exp) {
        let digits_after = (9 - exp).max(0) as usize;
        let s = format!("{:.*}", digits_after, x);
        let s = if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        };
        if s == "-0" { "0".to_string() } else { s }
    } else {
        let mant = if mant.contains('.') {
            mant.trim_end_matches('0').trim_end_matches('.')
        } else {
            mant
        };
        format!("{mant}e{exp}")
    }
}

/// The REPORT format (solve reports, controller reports, `lmi-conic/1`): a finite
/// integral value below `1e15` in magnitude prints exactly (`3`, `-12`); any other
/// value prints with 7 significant digits, in fixed notation when its decimal exponent
/// is in `-5..=6` (`0.7071068`, `1.414214`) and in scientific notation otherwise
/// (`1e-6`, `2.5e-11`, `1.234568e10`), trailing zeros trimmed, except that a rounded
/// value never prints like an exact integer (`1.99999999` prints `2.000000`). `-0`
/// prints as `0`; non-finite values as `NaN`, `inf`, `-inf`. Every `lmi-conic/1`
/// snapshot and solve report depends on this rule.
pub fn fmt_report(x: f64) -> String {
    if x.is_nan() {
        return "NaN".into();
    }
    if x.is_infinite() {
        return if x > 0.0 { "inf".into() } else { "-inf".into() };
    }
    if x == 0.0 {
        return "0".into();
    }
    if x.fract() == 0.0 && x.abs() < 1e15 {
        return format!("{x:.0}");
    }
    let sci = format!("{x:.6e}");
    let (mant, exp) = sci.split_once('e').expect("`{:e}` always has an exponent");
    let exp: i32 = exp.parse().expect("exponent is an integer");
    if (-5..=6).contains(&exp) {
        let decimals = (6 - exp) as usize;
        let fixed = format!("{x:.decimals$}");
        let trimmed = trim_zeros(&fixed);
        if trimmed.contains('.') {
            trimmed.to_string()
        } else {
            // Rounding produced an integral-looking value: keep the digits so that it
            // cannot be mistaken for an exact integer.
            if fixed.contains('.') {
                fixed
            } else {
                format!("{fixed}.0")
            }
        }
    } else {
        format!("{}e{exp}", trim_zeros(mant))
    }
}

/// The SUMMARY format (the verdict block of a solve report, a glance at a design):
/// 4 significant digits, fixed notation for decimal exponents in `-3..=3` (`0.7609`,
/// `-1.359`, `1289`), scientific otherwise (`1.289e4`, `2.5e-7`), trailing zeros
/// trimmed; exact integers below 10⁶ print as integers; `-0` prints as `0`. A value
/// rounded here is always also in the full report ([`fmt_report`]) and the JSON.
pub fn fmt_short(x: f64) -> String {
    if !x.is_finite() || x == 0.0 {
        return fmt_report(x);
    }
    if x.fract() == 0.0 && x.abs() < 1e6 {
        return format!("{x:.0}");
    }
    let sci = format!("{x:.3e}");
    let (mant, exp) = sci.split_once('e').expect("`{:e}` always has an exponent");
    let exp: i32 = exp.parse().expect("exponent is an integer");
    if (-3..=3).contains(&exp) {
        let decimals = (3 - exp) as usize;
        let fixed = format!("{x:.decimals$}");
        let t = trim_zeros(&fixed);
        if t == "-0" { "0".into() } else { t.to_string() }
    } else {
        format!("{}e{exp}", trim_zeros(mant))
    }
}

fn trim_zeros(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fmt_num_rules() {
        // Expected strings follow the documented rule, written by hand.
        assert_eq!(fmt_value(0.0), "0");
        assert_eq!(fmt_value(-0.0), "0");
        assert_eq!(fmt_value(3.0), "3");
        assert_eq!(fmt_value(-12.0), "-12");
        assert_eq!(fmt_value(0.5), "0.5");
        assert_eq!(fmt_value(0.1 + 0.2), "0.3");
        assert_eq!(fmt_value(1e-11), "1e-11");
        assert_eq!(fmt_value(1e10), "10000000000");
        assert_eq!(fmt_value(1.5e20), "1.5e20");
        assert_eq!(fmt_value(std::f64::consts::SQRT_2), "1.414213562");
        assert_eq!(fmt_value(316.22776601683796), "316.227766");
        assert_eq!(fmt_value(-2.5e-7), "-2.5e-7");
    }

    #[test]
    fn short_rule() {
        // Expected strings written by hand from `fmt_short`'s documented rule.
        let cases = [
            (0.0, "0"),
            (-0.0, "0"),
            (3.0, "3"),
            (-12.0, "-12"),
            (0.7608871, "0.7609"),
            (-1.359323, "-1.359"),
            (12889.16, "1.289e4"),
            (1288.916, "1289"),
            (-6838681.0, "-6.839e6"),
            (2.5e-7, "2.5e-7"),
            (0.001, "0.001"),
            (0.0009999, "9.999e-4"),
            (1.0e-9, "1e-9"),
            (0.1 + 0.2, "0.3"),
            (-0.00002943311, "-2.943e-5"),
            (f64::INFINITY, "inf"),
        ];
        for (x, want) in cases {
            assert_eq!(fmt_short(x), want, "{x}");
        }
    }

    #[test]
    fn number_rule() {
        // Expected strings written by hand from the rule in the module docs.
        let cases = [
            (0.0, "0"),
            (-0.0, "0"),
            (3.0, "3"),
            (-12.0, "-12"),
            (1e14, "100000000000000"),
            (1e15, "1e15"),
            (0.5, "0.5"),
            (std::f64::consts::SQRT_2, "1.414214"),
            (std::f64::consts::FRAC_1_SQRT_2, "0.7071068"),
            (-2.0 * std::f64::consts::SQRT_2, "-2.828427"),
            (1e-6, "1e-6"),
            (2.5e-11, "2.5e-11"),
            (1.5e-5, "0.000015"),
            (12345678.9, "1.234568e7"),
            (1234567.5, "1234568.0"),
            (1.99999999, "2.000000"),
            (0.1 + 0.2, "0.3"),
            (f64::NAN, "NaN"),
            (f64::NEG_INFINITY, "-inf"),
        ];
        for (x, s) in cases {
            assert_eq!(fmt_report(x), s, "{x:e}");
        }
    }
}
