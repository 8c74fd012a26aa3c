//! Reinterpretation in original coordinates: with a recovered controller bound, the
//! synth quantities take their closed-loop meaning. Expected matrices are computed by
//! hand in the comments.

use lmi_dsl::affine::Mat;
use lmi_dsl::synth::Frame;
use lmi_dsl::{SynthValues, compile, reinterpret};

const SPEC: &str = "
param A = [0, 1; 0, 0];
param B = [0; 1];
synth K: statefb(A, B) vars (Y, W);
var g: scalar;
lmi pos: K.X > 0;
lmi poles: disk(K.X, K.A, -1, 0.5) < 0;
lmi raw: Y > 0;
minimize g;
lmi gpos: g >= 0;
";

fn m(rows: usize, cols: usize, data: &[f64]) -> Mat {
    Mat {
        rows,
        cols,
        data: data.to_vec(),
    }
}

#[test]
fn state_feedback_in_original_coordinates() {
    let c = compile("t.lmi", SPEC, &[]);
    let p = c.problem.expect("compiles");
    let x = vec![0.0; p.num_vars()];
    // K = [-1, -2]: A + B K = [[0, 1], [-1, -2]] (hand product), double pole at -1.
    let synths = [SynthValues {
        name: "K".into(),
        values: vec![
            ("K".into(), m(1, 2, &[-1.0, -2.0])),
            ("Y".into(), m(2, 2, &[2.0, 0.5, 0.5, 1.0])),
        ],
    }];
    let r = reinterpret("t.lmi", SPEC, &[], &x, &synths, Frame::System);
    let disk = r
        .constructs
        .iter()
        .find(|c| c.constraint == "poles")
        .expect("disk call");
    assert_eq!(disk.kind, lmi_dsl::ir::Construct::Disk);
    assert_eq!(disk.args[0].as_ref().unwrap(), &Mat::eye(2));
    assert_eq!(
        disk.args[1].as_ref().unwrap(),
        &m(2, 2, &[0.0, 1.0, -1.0, -2.0])
    );
    assert_eq!(disk.args[2].as_ref().unwrap().data, vec![-1.0]);
    assert_eq!(disk.args[3].as_ref().unwrap().data, vec![0.5]);
    // A constraint on the transformed variable itself has no meaning in the original
    // coordinates.
    let raw = r.constraints.iter().find(|(n, _)| n == "raw").unwrap();
    assert!(raw.1.is_none());
    // `gpos` does not involve the change of variables: g = x[..] = 0 evaluates normally.
    assert!(
        r.constraints
            .iter()
            .find(|(n, _)| n == "gpos")
            .unwrap()
            .1
            .is_some()
    );

    // Lyapunov frame: K.X is the recovered Y, K.A = (A + B K) Y.
    let r = reinterpret("t.lmi", SPEC, &[], &x, &synths, Frame::Lyapunov);
    let pos = r
        .constraints
        .iter()
        .find(|(n, _)| n == "pos")
        .unwrap()
        .1
        .clone()
        .unwrap();
    assert_eq!(pos, m(2, 2, &[2.0, 0.5, 0.5, 1.0]));
    let disk = r
        .constructs
        .iter()
        .find(|c| c.constraint == "poles")
        .unwrap();
    // (A + BK) Y = [[0, 1], [-1, -2]] [[2, 0.5], [0.5, 1]] = [[0.5, 1], [-3, -2.5]].
    assert_eq!(
        disk.args[1].as_ref().unwrap(),
        &m(2, 2, &[0.5, 1.0, -3.0, -2.5])
    );
}
