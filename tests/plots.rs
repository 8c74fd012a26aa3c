//! `lmi solve --plots DIR` (issue 16): the files of every recovered controller, valid
//! PNG and SVG, byte-identical over two runs, no temporary left behind; the directory
//! is checked before the solve; an analysis-only spec writes nothing and says so.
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
    assert_eq!(written.len(), 6, "{written:?}");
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

#[test]
fn an_analysis_only_spec_writes_nothing_and_says_why() {
    let d = fresh_dir("analysis");
    let (code, _, err) = lmi(&[
        "solve",
        "specs/lyapunov_2x2.lmi",
        "--plots",
        d.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("has no `synth`"), "{err}");
    assert!(files(&d).is_empty());
    let _ = std::fs::remove_dir_all(&d);
}
