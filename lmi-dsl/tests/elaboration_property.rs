//! Property test of elaboration: at random points x, the IR evaluated at x,
//! M0 + Σ xᵢ Mᵢ, equals the spec evaluated numerically at x. The numeric evaluation
//! fixes every variable to its value before evaluating (`compile_at`), so it runs the
//! constant code path (dense products, sums, Kronecker products, indexing) and not the
//! affine one: two independent computations of the same matrices.

use lmi_dsl::{ParamSource, compile, compile_at};
use lmi_testkit::{Random, SplitMix};

fn data(path: &str) -> ParamSource {
    let root = env!("CARGO_MANIFEST_DIR");
    let file = format!("{root}/../{path}");
    ParamSource::Data {
        text: std::fs::read_to_string(&file).unwrap(),
        file,
        pointer: Some("/data".into()),
    }
}

fn check(spec: &str, params: &[ParamSource], points: usize) {
    let root = env!("CARGO_MANIFEST_DIR");
    let text = std::fs::read_to_string(format!("{root}/../{spec}")).unwrap();
    let c = compile(spec, &text, params);
    let p = c
        .problem
        .unwrap_or_else(|| panic!("{spec} does not compile: {:?}", c.diagnostics));
    let mut rng = SplitMix(0x5EED ^ p.num_vars() as u64);
    for _ in 0..points {
        let x: Vec<f64> = (0..p.num_vars()).map(|_| rng.unit() * 4.0 - 2.0).collect();
        let n = compile_at(spec, &text, params, Some(&x));
        let q = n
            .problem
            .unwrap_or_else(|| panic!("{spec} at a point: {:?}", n.diagnostics));
        assert_eq!(q.constraints.len(), p.constraints.len(), "{spec}");
        for (a, b) in p.constraints.iter().zip(&q.constraints) {
            assert_eq!(
                (a.matrix.rows, a.matrix.cols),
                (b.matrix.rows, b.matrix.cols),
                "{spec}: `{}`",
                a.name
            );
            assert!(
                b.matrix.entries.iter().all(|e| e.terms.is_empty()),
                "numeric mode left a variable"
            );
            let scale = b
                .matrix
                .entries
                .iter()
                .fold(1.0f64, |m, e| m.max(e.constant.abs()));
            for (k, (ea, eb)) in a.matrix.entries.iter().zip(&b.matrix.entries).enumerate() {
                let (va, vb) = (ea.eval(&x), eb.constant);
                assert!(
                    (va - vb).abs() <= 1e-12 * scale,
                    "{spec}: `{}` entry {k}: IR gives {va}, numeric evaluation {vb}",
                    a.name
                );
            }
        }
        if let (Some(oa), Some(ob)) = (&p.objective, &q.objective) {
            let (va, vb) = (oa.expr.eval(&x), ob.expr.constant);
            assert!(
                (va - vb).abs() <= 1e-12 * vb.abs().max(1.0),
                "{spec}: objective {va} vs {vb}"
            );
        }
    }
}

#[test]
fn gms_specs() {
    check("specs/gms_servo.lmi", &[], 20);
    check("specs/gms_servo_literal.lmi", &[], 20);
    let n3 = [ParamSource::Set {
        name: "N".into(),
        expr: "3".into(),
    }];
    check("specs/gms_servo.lmi", &n3, 5);
    check("specs/gms_servo_literal.lmi", &n3, 5);
}

#[test]
fn bench_families() {
    check(
        "bench/specs/lyap.lmi",
        &[data("bench/instances/lyap_n005.json")],
        10,
    );
    check(
        "bench/specs/hinf.lmi",
        &[data("bench/instances/hinf_n005.json")],
        10,
    );
    check(
        "bench/specs/disk_hinf.lmi",
        &[data("bench/instances/disk_hinf_n004.json")],
        10,
    );
    // n = 100: 2·10⁶ accumulator updates, above the elaborator's threshold for splitting a
    // fused sum over threads (elaborate/sums.rs), so this checks the threaded path.
    check(
        "bench/specs/lyap.lmi",
        &[data("bench/instances/lyap_n100.json")],
        1,
    );
}

#[test]
fn every_spec_in_specs() {
    let root = env!("CARGO_MANIFEST_DIR");
    let mut files: Vec<_> = std::fs::read_dir(format!("{root}/../specs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "lmi"))
        .collect();
    files.sort();
    for f in files {
        let rel = format!("specs/{}", f.file_name().unwrap().to_string_lossy());
        check(&rel, &[], 3);
    }
}
