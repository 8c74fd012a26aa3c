//! The elementwise functions of constants, against their closed forms (by hand:
//! acos(1/2) = π/3, asin(1/2) = π/6, atan(1) = π/4).

fn param_value(text: &str, name: &str) -> Vec<f64> {
    let c = lmi_dsl::compile("t.lmi", text, &[]);
    let errors: Vec<_> = c.diagnostics.iter().filter(|d| d.is_error()).collect();
    assert!(errors.is_empty(), "{errors:#?}");
    c.problem.expect("compiles").params[name].data.clone()
}

#[test]
fn inverse_trigonometric_functions_match_their_closed_forms() {
    let text = "param a = [acos(0.5), asin(0.5), atan(1)];\nvar x: scalar;\nlmi c: x*a*a' > 0;\n";
    let v = param_value(text, "a");
    let pi = std::f64::consts::PI;
    for (got, want) in v.iter().zip([pi / 3.0, pi / 6.0, pi / 4.0]) {
        assert!((got - want).abs() <= 4.0 * f64::EPSILON, "{got} vs {want}");
    }
}
