//! `lmi solve --plots DIR` (issue 16): the files of every recovered controller, valid
//! PNG and SVG, byte-identical over two runs, no temporary left behind; the directory
//! is checked before the solve; an analysis-only spec plots its system; an H2
//! channel gets its singular values.
#![cfg(feature = "plots")]

mod common;

use common::lmi;

fn fresh_dir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("lmi-plots-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// The files a run wrote, by name, with their bytes.
fn files(dir: &std::path::Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect();
    v.sort();
    v
}

const PNG_MAGIC: &[u8] = b"\x89PNG\r\n\x1a\n";

#[test]
fn hinf_outfb_plots_are_valid_and_deterministic() {
    let (d1, d2) = (fresh_dir("a"), fresh_dir("b"));
    let spec = "specs/hinf_outfb.lmi";
    let mut runs = Vec::new();
    for d in [&d1, &d2] {
        let (code, out, err) = lmi(&["solve", spec, "--plots", d.to_str().unwrap(), "--quiet"]);
        assert_eq!(code, 0, "{err}");
        assert!(out.is_empty(), "--quiet prints no report: {out}");
        // --quiet: no line per file.
        assert!(!err.contains("plot:"), "{err}");
        runs.push(files(d));
    }
    let names: Vec<&str> = runs[0].iter().map(|(n, _)| n.as_str()).collect();
    // One synth K, one H-infinity constraint `perf` (the spec's text).
    assert_eq!(
        names,
        [
            "K_poles.png",
            "K_poles.svg",
            "K_sigma_perf.png",
            "K_sigma_perf.svg",
            "K_step.png",
            "K_step.svg"
        ]
    );
    for (name, bytes) in &runs[0] {
        if name.ends_with(".png") {
            assert!(bytes.starts_with(PNG_MAGIC), "{name} is not a PNG");
            // The IHDR chunk follows the magic: 13 bytes, width and height big-endian.
            assert_eq!(&bytes[12..16], b"IHDR", "{name}");
        } else {
            let text = std::str::from_utf8(bytes).unwrap();
            let start = text.trim_start();
            assert!(
                start.starts_with("<svg") || start.starts_with("<?xml"),
                "{name}: {}",
                &start[..start.len().min(60)]
            );
            assert!(text.trim_end().ends_with("</svg>"), "{name} is cut short");
        }
    }
    assert!(runs[0] == runs[1], "two runs gave different bytes");
    // What the figures say: the fast pole (about -6.8e6, the spec's known design) is
    // marked off scale with its value in the zoom panel, and the bound is drawn.
    let svg = |n: &str| {
        String::from_utf8(runs[0].iter().find(|(m, _)| m == n).unwrap().1.clone()).unwrap()
    };
    let poles = svg("K_poles.svg");
    assert!(poles.contains("zoom on the 3 slow poles"), "no zoom panel");
    assert!(poles.contains("-6.8"), "the fast pole's value is not shown");
    assert!(svg("K_sigma_perf.svg").contains("bound γ = 2.613"));
    for d in [&d1, &d2] {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn every_file_is_named_on_stderr_and_no_temporary_is_left() {
    let d = fresh_dir("names");
    let (code, _, err) = lmi(&[
        "solve",
        "specs/mixed_h2hinf_region.lmi",
        "--plots",
        d.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let written = files(&d);
    let names: Vec<&str> = written.iter().map(|(n, _)| n.as_str()).collect();
    // The H2 pair `h2_a` + `h2_b` (named as its check, `h2_a+h2_b`) and the H-infinity
    // constraint `perf` get a sigma plot each.
    assert_eq!(
        names,
        [
            "K_poles.png",
            "K_poles.svg",
            "K_sigma_h2_a_h2_b.png",
            "K_sigma_h2_a_h2_b.svg",
            "K_sigma_perf.png",
            "K_sigma_perf.svg",
            "K_step.png",
            "K_step.svg"
        ]
    );
    for (name, _) in &written {
        assert!(!name.starts_with('.'), "a temporary is left: {name}");
        let path = d.join(name);
        assert!(
            err.contains(&format!("plot: {}", path.display())),
            "{name} not named on stderr: {err}"
        );
    }
    // The pole map draws both regions of the spec with their numbers.
    let poles = String::from_utf8(
        written
            .iter()
            .find(|(n, _)| n == "K_poles.svg")
            .unwrap()
            .1
            .clone(),
    )
    .unwrap();
    assert!(poles.contains("poles_disk: |s| &lt; 20") || poles.contains("poles_disk: |s| < 20"));
    assert!(
        poles.contains("poles_rate: Re s &lt; -0.2") || poles.contains("poles_rate: Re s < -0.2")
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn an_unusable_plots_directory_fails_before_the_solve() {
    let d = fresh_dir("file");
    std::fs::write(&d, "not a directory").unwrap();
    let (code, out, err) = lmi(&[
        "solve",
        "specs/hinf_outfb.lmi",
        "--plots",
        d.to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("is not a directory"), "{err}");
    assert!(out.is_empty(), "the solve ran: {out}");
    let _ = std::fs::remove_file(&d);
}

/// The bytes of `name` among a run's files, as text.
fn svg_text(files: &[(String, Vec<u8>)], name: &str) -> String {
    let (_, bytes) = files
        .iter()
        .find(|(n, _)| n == name)
        .unwrap_or_else(|| panic!("no {name}"));
    String::from_utf8(bytes.clone()).unwrap()
}

/// specs/first.lmi has no synth: it bounds ‖G‖∞ of the given G(s) = 1/(s² + 2ζs + 1),
/// ζ = 0.25, with `hinf(P*A, P*B, C, 0, g)`. By hand: the poles are −0.25 ± 0.968j
/// (s² + 0.5 s + 1 = 0), |G(jω)| peaks at ω = √(1 − 2ζ²) = √0.875 = 0.9354 with
/// 1/(2ζ√(1 − ζ²)) = 2 / √0.9375 = 2.0656 (the legend's 4 digits: 2.066), and the
/// optimal bound g is that value (bound γ = 2.066).
#[test]
fn an_analysis_spec_plots_its_system() {
    let (d1, d2) = (fresh_dir("first-a"), fresh_dir("first-b"));
    let mut runs = Vec::new();
    for d in [&d1, &d2] {
        let (code, _, err) = lmi(&[
            "solve",
            "specs/first.lmi",
            "--plots",
            d.to_str().unwrap(),
            "--quiet",
        ]);
        assert_eq!(code, 0, "{err}");
        assert!(!err.contains("has no `synth`"), "{err}");
        runs.push(files(d));
    }
    let names: Vec<&str> = runs[0].iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(
        names,
        [
            "system_poles.png",
            "system_poles.svg",
            "system_sigma_brl.png",
            "system_sigma_brl.svg",
            "system_step.png",
            "system_step.svg"
        ]
    );
    assert!(runs[0] == runs[1], "two runs gave different bytes");
    for (name, bytes) in &runs[0] {
        if name.ends_with(".png") {
            assert!(bytes.starts_with(PNG_MAGIC), "{name} is not a PNG");
        }
    }
    let sigma = svg_text(&runs[0], "system_sigma_brl.svg");
    assert!(
        sigma.contains("‖G‖∞ = 2.066 (6.301 dB) at ω = 0.9354 rad/s"),
        "the peak by hand is not in the legend"
    );
    // 20·log10(2.0656) = 6.301 dB (by hand); the bound g is drawn.
    assert!(sigma.contains("bound γ = 2.066 (6.301 dB)"), "no bound");
    let poles = svg_text(&runs[0], "system_poles.svg");
    assert!(poles.contains("poles of A (2 in view)"), "no poles");
    assert!(poles.contains("read from `brl` with Lyapunov matrix P"));
    for d in [&d1, &d2] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// specs/lyapunov_2x2.lmi proves A = diag(−1, −2) stable with `A'*P + P*A <= -I`:
/// its system has poles −1 and −2 (by hand: A is diagonal) and no input or output, so
/// only a pole map, said on stderr.
#[test]
fn a_lyapunov_inequality_gives_a_pole_map_only() {
    let d = fresh_dir("lyap");
    let (code, _, err) = lmi(&[
        "solve",
        "specs/lyapunov_2x2.lmi",
        "--plots",
        d.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("pole map only"), "{err}");
    let written = files(&d);
    let names: Vec<&str> = written.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, ["system_poles.png", "system_poles.svg"]);
    let poles = svg_text(&written, "system_poles.svg");
    assert!(poles.contains("read from `lyap`"), "A not read from `lyap`");
    let _ = std::fs::remove_dir_all(&d);
}

/// A spec with no synth and nothing that reads as a system (a bound on a scalar)
/// writes nothing and says why.
#[test]
fn a_spec_without_a_system_writes_nothing_and_says_why() {
    let d = fresh_dir("nosystem");
    let spec = fresh_dir("nosystem-spec");
    std::fs::create_dir_all(&spec).unwrap();
    let file = spec.join("bound.lmi");
    std::fs::write(&file, "var t: scalar;\nminimize t;\nlmi low: t >= 1;\n").unwrap();
    let (code, _, err) = lmi(&[
        "solve",
        file.to_str().unwrap(),
        "--plots",
        d.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("no constraint that reads as a system"),
        "{err}"
    );
    assert!(!d.exists() || files(&d).is_empty());
    let _ = std::fs::remove_dir_all(&d);
    let _ = std::fs::remove_dir_all(&spec);
}

/// specs/h2_outfb.lmi's performance is H2 (`h2_lyap` + `h2_gram`): the channel is
/// named as the report's H2 norm check names it, `lyap+gram` (file
/// `K_sigma_lyap_gram`), and its legend prints the check's value and bound. Both are
/// one computation (the controllability Gramian on the same closed loop), so this
/// checks the wiring; the value itself is by hand the LQG optimum of the double
/// integrator, ‖T‖₂² = tr(B1'XB1) + tr(FYF') = √2 + 5√2 = 6√2 (X = Y = [√2, 1; 1,
/// √2], F = B2'X = [1, √2]): ‖T‖₂ = √(6√2) = 2.912951 (the report: 2.912951).
#[test]
fn an_h2_channel_gets_its_sigma_plot() {
    let d = fresh_dir("h2");
    let json = d.with_extension("json");
    let (code, _, err) = lmi(&[
        "solve",
        "specs/h2_outfb.lmi",
        "--plots",
        d.to_str().unwrap(),
        "--quiet",
        "--json",
        json.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let written = files(&d);
    let names: Vec<&str> = written.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(
        names,
        [
            "K_poles.png",
            "K_poles.svg",
            "K_sigma_lyap_gram.png",
            "K_sigma_lyap_gram.svg",
            "K_step.png",
            "K_step.svg"
        ]
    );
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let check = report["closed_loop"]["checks"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["constraint"] == "lyap+gram")
        .expect("the H2 norm check");
    let (value, bound) = (
        check["value"].as_f64().unwrap(),
        check["bound"].as_f64().unwrap(),
    );
    let hand = (6.0 * 2f64.sqrt()).sqrt();
    assert!((value - hand).abs() < 1e-4, "{value} vs {hand}");
    // The legend's 4 significant digits (2.913 for both).
    let four = |v: f64| format!("{:.3}", v);
    let sigma = svg_text(&written, "K_sigma_lyap_gram.svg");
    let legend = format!("‖G‖₂ = {} (bound √tr Z = {})", four(value), four(bound));
    assert!(sigma.contains(&legend), "no `{legend}` in the legend");
    assert!(!sigma.contains("bound γ"), "an H2 channel has no γ line");
    let step = svg_text(&written, "K_step.svg");
    assert!(step.contains("`lyap+gram`: step on w2 → z2"));
    let _ = std::fs::remove_dir_all(&d);
    let _ = std::fs::remove_file(&json);
}

/// An analysis spec with an H2 pair and a disk on the given G(s) = 1/(s+1) + 1/(s+3)
/// (A = diag(−1, −3), B = [1; 1], C = [1, 1]). By hand: the controllability Gramian
/// is W_ij = b_i b_j / −(λ_i + λ_j) = [1/2, 1/4; 1/4, 1/6], ‖G‖₂² = C W C' = 1/2 +
/// 1/6 + 2/4 = 7/6, ‖G‖₂ = 1.0801 (legend: 1.08); the poles −1, −3 lie in the disk
/// |s + 2| < 1.5 (drawn).
#[test]
fn an_analysis_spec_with_an_h2_pair_and_a_region() {
    let d = fresh_dir("h2-analysis");
    let spec = fresh_dir("h2-analysis-spec");
    std::fs::create_dir_all(&spec).unwrap();
    let file = spec.join("h2.lmi");
    std::fs::write(
        &file,
        "param A = [-1, 0; 0, -3];\nparam B = [1; 1];\nparam C = [1, 1];\nvar P: sym(2);\nvar Z: sym(1);\nminimize tr(Z);\nlmi l: h2_lyap(P*A, C) < 0;\nlmi g: h2_gram(P, P*B, Z) > 0;\nlmi d: disk(P, P*A, -2, 1.5) < 0;\n",
    )
    .unwrap();
    let (code, _, err) = lmi(&[
        "solve",
        file.to_str().unwrap(),
        "--plots",
        d.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(code, 0, "{err}");
    let written = files(&d);
    let names: Vec<&str> = written.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(
        names,
        [
            "system_poles.png",
            "system_poles.svg",
            "system_sigma_l_g.png",
            "system_sigma_l_g.svg",
            "system_step.png",
            "system_step.svg"
        ]
    );
    // The legend's 4 significant digits of the hand value, trailing zeros dropped.
    let hand = format!("{:.3}", (7.0f64 / 6.0).sqrt());
    let legend = format!("‖G‖₂ = {} (bound √tr Z = ", hand.trim_end_matches('0'));
    assert_eq!(legend, "‖G‖₂ = 1.08 (bound √tr Z = ");
    assert!(svg_text(&written, "system_sigma_l_g.svg").contains(&legend));
    let poles = svg_text(&written, "system_poles.svg");
    assert!(poles.contains("d: |s + 2| &lt; 1.5") || poles.contains("d: |s + 2| < 1.5"));
    let _ = std::fs::remove_dir_all(&d);
    let _ = std::fs::remove_dir_all(&spec);
}
