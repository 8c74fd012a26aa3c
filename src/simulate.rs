//! `lmi simulate SPEC`: solve a GMS servo spec, take the verified controller it yields
//! (the output-feedback compensator of its `outfb` synth and the observer gain κ of its
//! `pgain` synth), and simulate the nonlinear servo with GMS friction on it
//! (`examples/gms-sim`), with the baselines.
//!
//! It is the GMS servo only, not any spec with a `synth`: [`servo_spec_gaps`] lists what
//! a compiled spec lacks of the servo's shape, and the command refuses it before solving.
//!
//! Input: a solved [`crate::pipeline::Run`]. Output: the simulator's design and plant
//! parameters; the plant's GMS parameters come from `--params P.json` or, for a
//! one-element spec, from the paper's Section 5 friction data with the spec's own `m`,
//! `b`, `gamma` and `delta`.

use gms_sim::GmsParams;
use gms_sim::servo::ServoDesign;
use lmi_dsl::ir::{LmiProblem, SynthKind};

use crate::controller::Recovered;
use crate::pipeline::Run;

fn scalar_param(p: &LmiProblem, name: &str) -> Result<f64, String> {
    match p.params.get(name) {
        Some(m) if m.rows * m.cols == 1 => Ok(m.data[0]),
        Some(_) => Err(format!("param `{name}` of the spec must be a scalar")),
        None => Err(format!(
            "the spec has no param `{name}` (the servo mass `m` and filter gain `ks` are needed)"
        )),
    }
}

fn vector_param(p: &LmiProblem, name: &str) -> Option<Vec<f64>> {
    p.params.get(name).map(|m| m.data.clone())
}

/// What the servo simulation needs from a spec, for the error that lists what is missing.
pub const SERVO_NEEDS: &str = "params `m` (the moving mass [kg]) and `ks` (the filter gain of v_f = v_d + ks e_x [1/s]) as scalars; \
a `synth K: outfb(A, B, C)` whose plant is the servo error model (A 2x2, B 2x(N+1), C 2x2: states and measurements (e_x, e_v), inputs (u_e, u_z1..u_zN)); \
and a `synth L: pgain(A0, B0)` with scalar A0 and B0 (its gain is the velocity observer gain kappa), as in specs/gms_servo.lmi";

/// Checks, before any solve, that the compiled spec has the shape of the GMS servo that
/// `lmi simulate` simulates: the scalar params `m` and `ks`, an `outfb` synth with a
/// 2-state, 2-measurement plant and N + 1 >= 2 inputs, and a scalar `pgain` synth.
/// Returns every missing piece, one per entry (empty for a servo spec).
pub fn servo_spec_gaps(p: &LmiProblem) -> Vec<String> {
    let mut gaps = Vec::new();
    for name in ["m", "ks"] {
        match p.params.get(name) {
            Some(v) if v.rows * v.cols == 1 => {}
            Some(v) => gaps.push(format!(
                "param `{name}` is {}x{}, a scalar is needed",
                v.rows, v.cols
            )),
            None => gaps.push(format!("no param `{name}`")),
        }
    }
    let dims = |s: &lmi_dsl::ir::SynthDecl, role: &str| {
        s.plant
            .get(role)
            .map(|m| (m.rows, m.cols))
            .unwrap_or((0, 0))
    };
    let outfb: Vec<_> = p
        .synths
        .iter()
        .filter(|s| s.kind == SynthKind::OutputFeedback)
        .collect();
    match outfb.as_slice() {
        [] => gaps.push("no `outfb` synth (the servo compensator)".into()),
        [k] => {
            let (a, b, c) = (dims(k, "A"), dims(k, "B"), dims(k, "C"));
            if a != (2, 2) || c != (2, 2) || b.0 != 2 || b.1 < 2 {
                gaps.push(format!(
                    "the plant of `outfb` synth `{}` has A {}x{}, B {}x{}, C {}x{}; the servo's is A 2x2, B 2x(N+1) with N >= 1, C 2x2",
                    k.name, a.0, a.1, b.0, b.1, c.0, c.1
                ));
            }
        }
        _ => gaps.push(format!(
            "{} `outfb` synths (one servo compensator is simulated)",
            outfb.len()
        )),
    }
    let pgain: Vec<_> = p
        .synths
        .iter()
        .filter(|s| s.kind == SynthKind::ScalarGain)
        .collect();
    match pgain.as_slice() {
        [] => gaps.push("no `pgain` synth (the velocity observer gain kappa)".into()),
        [l] => {
            let (a, b) = (dims(l, "A0"), dims(l, "B0"));
            if a != (1, 1) || b != (1, 1) {
                gaps.push(format!(
                    "`pgain` synth `{}` has A0 {}x{}, B0 {}x{}; the observer gain kappa needs both scalar",
                    l.name, a.0, a.1, b.0, b.1
                ));
            }
        }
        _ => gaps.push(format!(
            "{} `pgain` synths (one observer gain is simulated)",
            pgain.len()
        )),
    }
    gaps
}

/// The simulator design from a run whose controllers were recovered.
pub fn design(run: &Run) -> Result<ServoDesign, String> {
    let p = run
        .compilation
        .problem
        .as_ref()
        .ok_or("the spec did not compile")?;
    let m = scalar_param(p, "m")?;
    let ks = scalar_param(p, "ks")?;
    let mut controller = None;
    let mut kappa = None;
    for s in &run.controllers.synths {
        match &s.recovered {
            Ok(Recovered::OutputFeedback { controller: k, .. }) => controller = Some(k.clone()),
            Ok(Recovered::ScalarGain { kappa: k, .. }) if k.data.len() == 1 => {
                kappa = Some(k.data[0])
            }
            Ok(_) => {}
            Err(e) => {
                return Err(format!(
                    "the controller of `{}` could not be recovered: {e}",
                    s.name
                ));
            }
        }
    }
    let k = controller.ok_or("the spec has no `outfb` synth: nothing to simulate")?;
    let kappa =
        kappa.ok_or("the spec has no scalar `pgain` synth giving the observer gain kappa")?;
    let n = k.cc.rows.saturating_sub(1);
    ServoDesign::from_row_major(
        m, ks, kappa, &k.ac.data, &k.bc.data, &k.cc.data, &k.dc.data, n,
    )
    .map_err(|e| e.to_string())
}

/// The plant's GMS parameters: given, or the paper's data with the spec's values.
pub fn plant(run: &Run, given: Option<GmsParams>) -> Result<GmsParams, String> {
    if let Some(g) = given {
        return Ok(g);
    }
    let p = run
        .compilation
        .problem
        .as_ref()
        .ok_or("the spec did not compile")?;
    let mut g = GmsParams::paper_mono();
    let gamma = vector_param(p, "gamma").unwrap_or(g.gamma.clone());
    if gamma.len() != 1 {
        return Err(format!(
            "the spec has N = {} friction elements: give their GMS parameters with `--params P.json`",
            gamma.len()
        ));
    }
    g.gamma = gamma;
    g.delta = vector_param(p, "delta").unwrap_or(g.delta.clone());
    g.m = scalar_param(p, "m")?;
    if let Some(b) = vector_param(p, "b") {
        g.b = b[0];
    }
    g.validate().map_err(|e| e.to_string())?;
    Ok(g)
}
