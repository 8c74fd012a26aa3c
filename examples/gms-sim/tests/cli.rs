//! The `friction` and `simulate` entry points: the CLI contract (columns, grid plus switch
//! rows, events file), clear errors on bad input, and no output left by a failed run.
#![allow(clippy::needless_range_loop)]

use std::path::{Path, PathBuf};

use gms_sim::cli::{FrictionArgs, SimulateArgs, TrajectoryChoice, run_friction, run_simulate};

fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("gms-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn params_file(dir: &Path) -> PathBuf {
    // The reference copy, read as a user would pass it (extra keys tolerated).
    let src =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/gms/checkpoints.json");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(src).unwrap()).unwrap();
    let p = dir.join("four.json");
    std::fs::write(&p, v["params"]["four_element"].to_string()).unwrap();
    p
}

fn args(dir: &Path) -> FrictionArgs {
    FrictionArgs {
        params: params_file(dir),
        displacement: None,
        velocity: None,
        force: None,
        spring: None,
        pull_velocity: None,
        duration: 1.0,
        out: dir.join("out.csv"),
        events: Some(dir.join("events.csv")),
        dt: 1e-3,
        rtol: 1e-10,
        max_step: 1e-2,
        quiet: true,
    }
}

#[test]
fn spring_rig_writes_the_contract_columns_and_events() {
    let dir = tmpdir("spring");
    let mut a = args(&dir);
    a.spring = Some(2.0);
    a.pull_velocity = Some(0.1);
    a.duration = 30.0;
    a.dt = 1e-2;
    let r = run_friction(&a).unwrap();
    // The reference stick-slip run has 20 switches (tests/data/gms/e_stickslip_*_events.csv).
    assert_eq!(r.events, 20);
    let out = std::fs::read_to_string(dir.join("out.csv")).unwrap();
    let mut lines = out.lines();
    assert_eq!(
        lines.next().unwrap(),
        "t,x,v,F,z1,z2,z3,z4,mode1,mode2,mode3,mode4,Ff"
    );
    // 3001 grid rows plus one row per switch.
    assert_eq!(out.lines().count(), 1 + 3001 + 20);
    let ev = std::fs::read_to_string(dir.join("events.csv")).unwrap();
    let rows: Vec<&str> = ev.lines().collect();
    assert_eq!(
        rows[0],
        "t,kind,element,x,v,F,Ff_before,Ff_after,z1,z2,z3,z4"
    );
    assert_eq!(rows.len(), 21);
    assert!(rows[1].contains(",stick->slip,1,"));
    assert!(rows[5].contains(",slip->stick,0,"));
    // No temporary file is left behind.
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !n.starts_with('.')), "{names:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn csv_displacement_is_interpolated_linearly() {
    let dir = tmpdir("disp");
    let x = dir.join("x.csv");
    std::fs::write(&x, "# triangle\nt,value\n0,0\n0.1,1e-4\n0.2,0\n").unwrap();
    let mut a = args(&dir);
    a.displacement = Some(x);
    a.duration = 0.2;
    run_friction(&a).unwrap();
    let out = std::fs::read_to_string(dir.join("out.csv")).unwrap();
    let row = out
        .lines()
        .find(|l| l.starts_with("5.0000000000e-2,"))
        .unwrap();
    let f: Vec<f64> = row.split(',').map(|s| s.parse().unwrap()).collect();
    assert!((f[1] - 5e-5).abs() < 1e-15 && (f[2] - 1e-3).abs() < 1e-15 && f[3] == 0.0);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_input_gives_clear_errors_and_no_output() {
    let dir = tmpdir("bad");
    let check = |a: &FrictionArgs, want: &str| {
        let e = run_friction(a).unwrap_err().to_string();
        assert!(e.contains(want), "`{e}` should contain `{want}`");
        assert!(!a.out.exists(), "no output after a failure");
        let left = std::fs::read_dir(&dir)
            .unwrap()
            .filter(|e| {
                e.as_ref()
                    .unwrap()
                    .file_name()
                    .to_string_lossy()
                    .starts_with('.')
            })
            .count();
        assert_eq!(left, 0, "no temporary file after a failure");
    };
    let mut a = args(&dir);
    a.force = Some(dir.join("missing.csv"));
    check(&a, "missing.csv");
    let f = dir.join("f.csv");
    std::fs::write(&f, "t,value\n0,0\n1,x\n").unwrap();
    a.force = Some(f.clone());
    check(&a, "f.csv:3: `x` is not a number");
    std::fs::write(&f, "t,value\n0,0\n1,1\n").unwrap();
    let p = dir.join("p.json");
    std::fs::write(&p, r#"{"N": 2, "gamma": [1e5], "delta": [1, 1], "C": [1e-3, 1e-3], "fc": [1, 1], "fs": [1.5, 1.5], "b": 0.4, "theta_s": 1e6, "delta_s": 2, "m": 1}"#).unwrap();
    a.params = p.clone();
    check(&a, "`gamma` has 1 entries, expected N = 2");
    std::fs::write(&p, r#"{"N": 1, "gamma": [1e5], "delta": [1], "C": [1e-3], "fc": [1], "fs": [1.5], "b": 0.4, "theta_s": 1e6, "delta_s": 2, "m": 0}"#).unwrap();
    check(&a, "`m` must be positive, found 0");
    std::fs::write(&p, "{not json").unwrap();
    check(&a, "invalid JSON");
    // A grid beyond the sample limit is refused before anything is written (it used
    // to run until the disk filled: 145 MB/s of CSV for `--duration 1e300`).
    let mut b = args(&dir);
    b.duration = 1e300;
    check(&b, "more than the limit of 1e7");
    b.duration = 1.0;
    b.dt = 1e-8;
    check(&b, "raise `--dt` or shorten `--duration`");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn simulate_writes_every_file_and_a_summary() {
    let dir = tmpdir("sim");
    let a = SimulateArgs {
        design: Some("pd".into()),
        params: None,
        trajectory: TrajectoryChoice::Quadratic,
        amplitude: 0.1,
        frequency: 0.5,
        duration: Some(2.0),
        dt: 1e-2,
        out_dir: dir.clone(),
        no_plots: false,
        disturbance_offset: 0.0,
        disturbance_amplitude: 0.2,
        disturbance_frequency: 1.0,
        rtol: 1e-10,
        max_step: 1e-2,
        quiet: true,
    };
    let r = run_simulate(&a).unwrap();
    assert_eq!(r.rows.len(), 3);
    for f in [
        "quadratic_observer.csv",
        "quadratic_uncompensated.csv",
        "quadratic_true_velocity.csv",
        "quadratic.png",
        "quadratic.svg",
        "summary.csv",
    ] {
        let p = dir.join(f);
        assert!(p.metadata().map(|m| m.len() > 100).unwrap_or(false), "{f}");
    }
    // A PNG signature, and the table names all three variants.
    let png = std::fs::read(dir.join("quadratic.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let t = r.table();
    assert!(t.contains("observer") && t.contains("uncompensated") && t.contains("true_velocity"));
    // A design file with the wrong shape fails before anything is written.
    let bad = dir.join("d.json");
    std::fs::write(&bad, r#"{"m":1,"ks":5,"kappa":15,"ac":[[0,0],[0,0]],"bc":[[0,0],[0,0]],"cc":[[0,0]],"dc":[[0,0]]}"#).unwrap();
    let mut b = a.clone();
    b.design = Some(bad.to_string_lossy().into_owned());
    b.out_dir = dir.join("sub");
    let e = run_simulate(&b).unwrap_err().to_string();
    assert!(e.contains("`cc` is 1x2, expected 2x2"), "{e}");
    assert!(!dir.join("sub").exists() || std::fs::read_dir(dir.join("sub")).unwrap().count() == 0);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Same input, same bytes: two runs of the same simulation give identical figures (no
/// hash-map order, clock or address reaches them).
#[test]
fn figures_are_deterministic() {
    let run = |name: &str| {
        let dir = tmpdir(name);
        let a = SimulateArgs {
            design: Some("pd".into()),
            params: None,
            trajectory: TrajectoryChoice::Sine,
            amplitude: 0.1,
            frequency: 0.5,
            duration: Some(1.0),
            dt: 1e-2,
            out_dir: dir.clone(),
            no_plots: false,
            disturbance_offset: 0.0,
            disturbance_amplitude: 0.0,
            disturbance_frequency: 0.0,
            rtol: 1e-10,
            max_step: 1e-2,
            quiet: true,
        };
        run_simulate(&a).unwrap();
        let png = std::fs::read(dir.join("sine.png")).unwrap();
        let svg = std::fs::read(dir.join("sine.svg")).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
        (png, svg)
    };
    let (png1, svg1) = run("det1");
    let (png2, svg2) = run("det2");
    assert!(png1 == png2, "the PNGs differ");
    assert!(svg1 == svg2, "the SVGs differ");
}

#[test]
fn an_interrupted_run_leaves_no_temporary_file() {
    // A long friction run (9·10⁶ rows streamed into the temporary CSV), interrupted
    // half a second in: the previous OUT stays, and no temporary file is left.
    let dir = tmpdir("interrupt");
    let params = params_file(&dir);
    let out = dir.join("out.csv");
    std::fs::write(&out, "previous").unwrap();
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_gms-sim"))
        .args(["friction", "--spring", "2", "--pull-velocity", "0.1"])
        .args(["--duration", "9", "--dt", "1e-6", "--quiet", "--params"])
        .arg(&params)
        .arg("--out")
        .arg(&out)
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(500));
    let Ok(killed) = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
    else {
        // No `kill` program on this machine: nothing to test with.
        let _ = child.kill();
        let _ = child.wait();
        return;
    };
    assert!(killed.success());
    let status = child.wait().unwrap();
    if status.code() != Some(0) {
        assert_eq!(status.code(), Some(130), "{status:?}");
        assert_eq!(std::fs::read_to_string(&out).unwrap(), "previous");
    }
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".tmp"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
}
