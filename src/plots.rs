//! `lmi solve --plots DIR`: pictures of every recovered controller, and of the system
//! of an analysis-only spec, PNG and SVG, the same bytes for the same input (no
//! timestamps; plotters' output is deterministic).
//!
//! Per synth whose controller was recovered: `<synth>_poles` (the closed-loop
//! eigenvalues with the spec's pole regions; when one pole is far faster than the
//! rest, a second panel zooms on the slow ones and marks the others at its edge with
//! their value), `<synth>_sigma_<channel>` per H∞ constraint (σᵢ(G(jω)) in dB over a
//! log frequency axis, the bound γ and the peak the Hamiltonian norm found) and per
//! H2 pair, named as its check `<h2_lyap>+<h2_gram>` (σᵢ, with ‖G‖₂ and its bound
//! √tr Z in the legend and no line: ‖G‖₂ is no level of the curve), and
//! `<synth>_step` (the step responses of every channel, exact discretisation). A spec
//! without a synth gets the same figures of its system as `system_*` when its
//! constraints read as one (`lmi_control::response::analysis_system`: constructs on
//! `P*A`, `P*B`, or a Lyapunov inequality `A'*P + P*A`, which gives a pole map only).
//! The numbers come from `lmi_control::response` (regions and channels read from the
//! spec re-read in the closed-loop frame, as the checks read it); this module only
//! draws.
//!
//! Text is drawn with `ab_glyph` and the vendored DejaVu Sans of gms-sim
//! (examples/gms-sim/assets/DejaVuSans.ttf, Bitstream Vera license), so no system
//! font library is needed. Every file is written atomically: the SVG through
//! [`crate::write_atomic`], the PNG into a [`crate::ReservedOutput`] renamed when done.

use std::path::{Path, PathBuf};
use std::sync::Once;

use lmi_control::eigen::Region;
use lmi_control::response::{self, Channel, LoopView, Norm, RegionBound};
use lmi_control::systems;
use lmi_dsl::{Model, ParamSource};
use lmi_ir::reading::Frame;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::OutputError;
use crate::pipeline::Run;

static FONT: &[u8] = include_bytes!("../examples/gms-sim/assets/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

const FONT_NAME: &str = "sans-serif";

fn register_font() -> Result<(), OutputError> {
    let mut ok = true;
    REGISTER.call_once(|| {
        ok = plotters::style::register_font(FONT_NAME, FontStyle::Normal, FONT).is_ok();
    });
    if ok {
        Ok(())
    } else {
        Err(OutputError::Failed(
            "--plots: the vendored font could not be loaded".into(),
        ))
    }
}

/// Checks, before the solve, that `dir` is a directory or can be created as one
/// (it is created here, with its parents).
pub fn check_dir(dir: &str) -> Result<(), OutputError> {
    let p = Path::new(dir);
    if p.is_dir() {
        return Ok(());
    }
    if p.exists() {
        return Err(OutputError::Failed(format!(
            "--plots `{dir}`: it exists and is not a directory"
        )));
    }
    std::fs::create_dir_all(p)
        .map_err(|e| OutputError::Failed(format!("--plots `{dir}`: cannot create it: {e}")))
}

/// Draws the figures of every recovered controller of `run` into `dir`; one stderr
/// line per file written (none with `quiet`), and one line for what cannot be drawn.
/// `name`, `text`, `params` and `options` are the run's spec and arguments (the spec
/// is parsed again to re-read it in the closed-loop frame). Returns the files written.
pub fn write_plots(
    name: &str,
    text: &str,
    params: &[ParamSource],
    options: &[String],
    run: &Run,
    dir: &str,
    quiet: bool,
) -> Result<Vec<PathBuf>, OutputError> {
    let mut written = Vec::new();
    let problem = run.compilation.problem.as_ref();
    let Some(problem) = problem else {
        return Ok(written);
    };
    let Some(x) = run
        .outcome
        .solution
        .as_ref()
        .filter(|_| run.outcome.status().has_primal_point())
        .map(|s| s.x.as_slice())
    else {
        eprintln!(
            "note: --plots: no solution point, so no controller or system to draw; no files written"
        );
        return Ok(written);
    };
    let model =
        Model::parse(name, text).with_limit_overrides(crate::pipeline::limit_overrides(options));
    let dir = Path::new(dir);
    let mut out = |file: String, figure: &Figure| -> Result<(), OutputError> {
        for path in figure.write(dir, &file)? {
            if !quiet {
                eprintln!("plot: {}", path.display());
            }
            written.push(path);
        }
        Ok(())
    };
    if problem.synths.is_empty() {
        let read = |y: &[f64]| model.reinterpret(params, y, &[], Frame::System).constructs;
        let Some(sys) = response::analysis_system(problem, x, &read) else {
            eprintln!(
                "note: --plots: `{name}` has no `synth` and no constraint that reads as a system (a prelude construct on P*A, P*B with a variable P, or A'*P + P*A): no files written"
            );
            return Ok(written);
        };
        register_font()?;
        let eigs = systems::eigenvalues(&sys.a).map_err(|e| {
            OutputError::Failed(format!("--plots: the poles of the system's A: {e}"))
        })?;
        let subject = Subject {
            title: "system".into(),
            note: "the system".into(),
            what: "the system",
            poles: "poles of A",
        };
        let title = format!(
            "system: poles of A ({}, read from `{}` with Lyapunov matrix {}) and the spec's pole regions",
            eigs.len(),
            sys.from.join("`, `"),
            sys.lyapunov
        );
        draw_loop(&mut out, "system", &subject, title, &eigs, &sys.view)?;
        return Ok(written);
    }
    register_font()?;
    let spec = crate::controller::AtPoint {
        model: &model,
        params,
        x,
    };
    let calls = response::system_reading(problem, x, &spec);
    for s in &run.controllers.synths {
        let r = match &s.recovered {
            Ok(r) => r,
            Err(e) => {
                eprintln!(
                    "note: --plots: synth `{}`: no controller recovered ({e}), nothing drawn",
                    s.name
                );
                continue;
            }
        };
        let view = response::loop_view(&calls, r.closed_loop());
        let subject = Subject {
            title: format!("synth {}", s.name),
            note: format!("synth `{}`", s.name),
            what: "the closed loop",
            poles: "closed-loop poles",
        };
        let title = format!(
            "synth {}: closed-loop poles ({}) and the spec's pole regions",
            s.name,
            s.eigenvalues.len()
        );
        draw_loop(
            &mut out,
            &file_stem(&s.name),
            &subject,
            title,
            &s.eigenvalues,
            &view,
        )?;
    }
    Ok(written)
}

/// What a set of figures shows: a synth's closed loop or an analysis spec's system.
struct Subject {
    /// In titles: `synth K`, `system`.
    title: String,
    /// In notes: synth `K`, the system.
    note: String,
    /// `the closed loop`, `the system`.
    what: &'static str,
    /// What the pole map's crosses are: `closed-loop poles`, `poles of A`.
    poles: &'static str,
}

/// The pole map, one σ plot per channel and the step grid of one loop, named
/// `<stem>_poles`, `<stem>_sigma_<channel>`, `<stem>_step`.
fn draw_loop(
    out: &mut dyn FnMut(String, &Figure) -> Result<(), OutputError>,
    stem: &str,
    subject: &Subject,
    title: String,
    eigs: &[(f64, f64)],
    view: &LoopView,
) -> Result<(), OutputError> {
    out(
        format!("{stem}_poles"),
        &Figure::Poles {
            title,
            poles: subject.poles,
            eigs: eigs.to_vec(),
            regions: view.regions.clone(),
        },
    )?;
    for ch in &view.channels {
        match sigma_figure(subject, ch, eigs) {
            Ok(f) => out(format!("{stem}_sigma_{}", file_stem(&ch.constraint)), &f)?,
            Err(e) => eprintln!(
                "note: --plots: {}, `{}`: no singular value plot: {e}",
                subject.note, ch.constraint
            ),
        }
    }
    match step_figure(subject, view, eigs) {
        Ok(Some(f)) => out(format!("{stem}_step"), &f)?,
        Ok(None) => eprintln!(
            "note: --plots: {}: no H-infinity or H2 constraint on it, so no input or output (pole map only, no singular value or step plot)",
            subject.note
        ),
        Err(e) => eprintln!("note: --plots: {}: no step plot: {e}", subject.note),
    }
    Ok(())
}

/// A name as a file name: letters, digits, `_`, `-` and `.` kept, anything else `_`.
fn file_stem(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' || c == '-' || c == '.' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// A number for a label: 4 significant digits, exponent form outside [1e-3, 1e5).
fn short(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    if !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if !(1e-3..1e5).contains(&a) {
        let s = format!("{v:.3e}");
        // 6.800e6 -> 6.8e6
        match s.split_once('e') {
            Some((m, e)) if m.contains('.') => {
                format!("{}e{e}", m.trim_end_matches('0').trim_end_matches('.'))
            }
            _ => s,
        }
    } else {
        let digits = (3 - a.log10().floor() as i32).max(0) as usize;
        let s = format!("{v:.digits$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    }
}

/// A tick label: [`short`], with the round-off of a tick at zero (−2.2e-16 on a
/// window of width 2) shown as 0.
fn tick(v: f64, span: f64) -> String {
    if v.abs() <= 1e-9 * span.abs() {
        "0".into()
    } else {
        short(v)
    }
}

fn complex(re: f64, im: f64) -> String {
    if im == 0.0 {
        short(re)
    } else {
        format!(
            "{}{}{}j",
            short(re),
            if im < 0.0 { "−" } else { "+" },
            short(im.abs())
        )
    }
}

const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 90, 181),
    RGBColor(220, 50, 32),
    RGBColor(0, 150, 70),
    RGBColor(230, 159, 0),
    RGBColor(120, 60, 160),
    RGBColor(86, 180, 233),
    RGBColor(204, 121, 167),
    RGBColor(80, 80, 80),
];

/// Region colours (the poles are black).
const REGION_COLORS: [RGBColor; 5] = [
    RGBColor(0, 150, 70),
    RGBColor(0, 90, 181),
    RGBColor(230, 120, 0),
    RGBColor(150, 60, 170),
    RGBColor(200, 40, 40),
];

/// One figure, drawable on any plotters backend.
enum Figure {
    Poles {
        title: String,
        /// What the crosses are (`closed-loop poles`, `poles of A`).
        poles: &'static str,
        eigs: Vec<(f64, f64)>,
        regions: Vec<RegionBound>,
    },
    Sigma(SigmaData),
    Step(StepData),
}

struct SigmaData {
    title: String,
    omega: Vec<f64>,
    /// σᵢ per frequency, largest first.
    sigma: Vec<Vec<f64>>,
    bound: f64,
    /// (ω, ‖G‖∞) from the Hamiltonian norm computation; ω may be ∞ (H∞ channels).
    peak: Option<(f64, f64)>,
    /// For an H2 channel, ‖G‖₂ by the controllability Gramian (the H2 norm check's
    /// computation), or why it has none; `bound` is then √tr Z.
    h2: Option<Result<f64, String>>,
}

/// z_i(t) for a unit step on w_j of one channel.
struct StepPanel {
    title: String,
    output: usize,
    curve: Vec<f64>,
}

/// A grid of panels: a row per output of each channel, a column per input.
struct StepData {
    title: String,
    t: Vec<f64>,
    cols: usize,
    /// Row-major, `cols` per row (`None`: an empty cell of a narrower channel).
    panels: Vec<Option<StepPanel>>,
}

fn plot_err(path: &Path) -> impl Fn(String) -> OutputError + '_ {
    move |e| OutputError::Failed(format!("cannot draw `{}`: {e}", path.display()))
}

impl Figure {
    fn size(&self) -> (u32, u32) {
        match self {
            Figure::Poles { .. } => (1300, 700),
            Figure::Sigma(_) => (1100, 650),
            Figure::Step(s) => {
                let rows = s.panels.len().div_ceil(s.cols.max(1)).max(1) as u32;
                ((420 * s.cols.max(1) as u32).max(1100), 90 + 260 * rows)
            }
        }
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        match self {
            Figure::Poles {
                title,
                poles,
                eigs,
                regions,
            } => draw_poles(root, title, poles, eigs, regions),
            Figure::Sigma(s) => draw_sigma(root, s),
            Figure::Step(s) => draw_step(root, s),
        }
    }

    /// Writes `<file>.png` and `<file>.svg` in `dir`, each atomically.
    fn write(&self, dir: &Path, file: &str) -> Result<Vec<PathBuf>, OutputError> {
        let size = self.size();
        let png = dir.join(format!("{file}.png"));
        let svg = dir.join(format!("{file}.svg"));
        {
            let reserved = crate::ReservedOutput::new(&png)?;
            {
                let root = BitMapBackend::new(reserved.temp_path(), size).into_drawing_area();
                self.draw(&root).map_err(plot_err(&png))?;
                root.present()
                    .map_err(|e| plot_err(&png)(format!("{e:?}")))?;
            }
            reserved.commit()?;
        }
        let mut text = String::new();
        {
            let root = SVGBackend::with_string(&mut text, size).into_drawing_area();
            self.draw(&root).map_err(plot_err(&svg))?;
            root.present()
                .map_err(|e| plot_err(&svg)(format!("{e:?}")))?;
        }
        let svg_str = svg
            .to_str()
            .ok_or_else(|| OutputError::Failed(format!("`{}`: not a UTF-8 path", svg.display())))?;
        crate::write_atomic(svg_str, &text)?;
        Ok(vec![png, svg])
    }
}

fn e<E: std::fmt::Debug>(x: E) -> String {
    format!("{x:?}")
}

fn font(size: u32) -> TextStyle<'static> {
    (FONT_NAME, size).into_font().into()
}

// ---------------------------------------------------------------- pole map

/// The data window of a pole panel.
#[derive(Clone, Copy, Debug)]
struct View {
    x: (f64, f64),
    y: (f64, f64),
}

impl View {
    fn contains(&self, (re, im): (f64, f64)) -> bool {
        re >= self.x.0 && re <= self.x.1 && im >= self.y.0 && im <= self.y.1
    }
}

/// Splits poles into the slow ones and the rest when a gap of at least 20 in modulus
/// separates them (sorted moduli, the largest ratio between neighbours): the modulus
/// below which a pole is "slow", or `None` when the poles are of one scale.
fn slow_limit(eigs: &[(f64, f64)]) -> Option<f64> {
    let mut m: Vec<f64> = eigs
        .iter()
        .map(|&(re, im)| re.hypot(im))
        .filter(|v| v.is_finite())
        .collect();
    m.sort_by(f64::total_cmp);
    let mut best: Option<(f64, f64)> = None;
    for w in m.windows(2) {
        let ratio = if w[0] > 0.0 {
            w[1] / w[0]
        } else {
            f64::INFINITY
        };
        if w[1] > 0.0 && ratio >= 20.0 && best.is_none_or(|(r, _)| ratio > r) {
            best = Some((ratio, w[0]));
        }
    }
    best.map(|(_, lim)| lim)
}

/// A window showing `poles` (and the region boundaries within `reach` times their
/// extent: 3 for a zoom, ∞ for an overview) with equal units per pixel on both axes
/// for a plotting area of `px` pixels.
fn pole_view(poles: &[(f64, f64)], regions: &[RegionBound], reach: f64, px: (u32, u32)) -> View {
    let mut r = poles
        .iter()
        .map(|&(re, im)| re.abs().max(im.abs()))
        .fold(0.0, f64::max);
    if !(r.is_finite() && r > 0.0) {
        r = 1.0;
    }
    let (mut xl, mut xh) = (-r, 0.0f64);
    let mut yh = poles.iter().map(|p| p.1.abs()).fold(0.0, f64::max);
    let xmax = poles.iter().map(|p| p.0).fold(f64::NEG_INFINITY, f64::max);
    if xmax > 0.0 {
        xh = xmax;
    }
    // Region features near the poles are in view too.
    for rb in regions {
        match rb.region {
            Region::HalfPlane { alpha } if alpha.abs() <= reach * r => {
                xl = xl.min(-alpha);
                xh = xh.max(-alpha);
            }
            Region::Strip { left, right } => {
                for v in [left, right] {
                    if v.abs() <= reach * r {
                        xl = xl.min(v);
                        xh = xh.max(v);
                    }
                }
            }
            Region::Disk { center, radius } if center.abs() + radius <= reach * r => {
                xl = xl.min(center - radius);
                xh = xh.max(center + radius);
                yh = yh.max(radius);
            }
            _ => {}
        }
    }
    let span = (xh - xl).max(2.0 * yh).max(r);
    let pad = 0.12 * span;
    let (mut x0, mut x1) = (xl - pad, xh + pad.max(0.15 * span));
    let (mut y0, mut y1) = (-yh - pad, yh + pad);
    // Equal units per pixel: widen the narrower direction about its centre.
    let (w, h) = (px.0.max(1) as f64, px.1.max(1) as f64);
    let ux = (x1 - x0) / w;
    let uy = (y1 - y0) / h;
    if ux > uy {
        let c = 0.5 * (y0 + y1);
        (y0, y1) = (c - 0.5 * ux * h, c + 0.5 * ux * h);
    } else {
        let c = 0.5 * (x0 + x1);
        (x0, x1) = (c - 0.5 * uy * w, c + 0.5 * uy * w);
    }
    View {
        x: (x0, x1),
        y: (y0, y1),
    }
}

/// Points in data coordinates.
type Polyline = Vec<(f64, f64)>;

/// Sutherland–Hodgman: the polygon clipped to the view rectangle.
fn clip_polygon(poly: &[(f64, f64)], v: &View) -> Vec<(f64, f64)> {
    let edges: [(usize, f64, bool); 4] = [
        (0, v.x.0, true),
        (0, v.x.1, false),
        (1, v.y.0, true),
        (1, v.y.1, false),
    ];
    let mut out = poly.to_vec();
    for (axis, lim, lower) in edges {
        let inside = |p: (f64, f64)| {
            let c = if axis == 0 { p.0 } else { p.1 };
            if lower { c >= lim } else { c <= lim }
        };
        let cross = |a: (f64, f64), b: (f64, f64)| {
            let (ca, cb) = if axis == 0 { (a.0, b.0) } else { (a.1, b.1) };
            let t = (lim - ca) / (cb - ca);
            (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1))
        };
        let input = std::mem::take(&mut out);
        for (k, &cur) in input.iter().enumerate() {
            let prev = input[(k + input.len() - 1) % input.len()];
            match (inside(prev), inside(cur)) {
                (true, true) => out.push(cur),
                (true, false) => out.push(cross(prev, cur)),
                (false, true) => {
                    out.push(cross(prev, cur));
                    out.push(cur);
                }
                (false, false) => {}
            }
        }
        if out.is_empty() {
            break;
        }
    }
    out
}

/// Liang–Barsky: the part of segment a–b inside the view.
fn clip_segment(a: (f64, f64), b: (f64, f64), v: &View) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-dx, a.0 - v.x.0),
        (dx, v.x.1 - a.0),
        (-dy, a.1 - v.y.0),
        (dy, v.y.1 - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    (t0 <= t1).then_some((
        (a.0 + t0 * dx, a.1 + t0 * dy),
        (a.0 + t1 * dx, a.1 + t1 * dy),
    ))
}

/// A region's allowed set as a polygon (large enough to cover the view) and its
/// boundary as polylines, and its legend text.
fn region_shapes(rb: &RegionBound, v: &View) -> (Polyline, Vec<Polyline>, String) {
    let big = 4.0 * ((v.x.1 - v.x.0).abs() + (v.y.1 - v.y.0).abs() + v.x.0.abs() + v.x.1.abs());
    let (ylo, yhi) = (v.y.0 - big, v.y.1 + big);
    let name = &rb.constraint;
    match rb.region {
        Region::HalfPlane { alpha } => {
            let b = -alpha;
            (
                vec![(v.x.0 - big, ylo), (b, ylo), (b, yhi), (v.x.0 - big, yhi)],
                vec![vec![(b, ylo), (b, yhi)]],
                format!("{name}: Re s < {}", short(b)),
            )
        }
        Region::Strip { left, right } => (
            vec![(left, ylo), (right, ylo), (right, yhi), (left, yhi)],
            vec![
                vec![(left, ylo), (left, yhi)],
                vec![(right, ylo), (right, yhi)],
            ],
            format!("{name}: {} < Re s < {}", short(left), short(right)),
        ),
        Region::Disk { center, radius } => {
            let circle: Vec<(f64, f64)> = (0..=360)
                .map(|k| {
                    let t = k as f64 * std::f64::consts::PI / 180.0;
                    (center + radius * t.cos(), radius * t.sin())
                })
                .collect();
            let c = if center == 0.0 {
                "|s| ".to_string()
            } else if center < 0.0 {
                format!("|s + {}| ", short(-center))
            } else {
                format!("|s − {}| ", short(center))
            };
            (
                circle[..360].to_vec(),
                vec![circle],
                format!("{name}: {c}< {}", short(radius)),
            )
        }
        Region::Sector { theta } => {
            let far = (-big * theta.cos(), big * theta.sin());
            (
                vec![(0.0, 0.0), far, (-big, big), (-big, -big), (far.0, -far.1)],
                vec![vec![(0.0, 0.0), far], vec![(0.0, 0.0), (far.0, -far.1)]],
                format!(
                    "{name}: sector, half-angle {} rad (damping > {})",
                    short(theta),
                    short(theta.cos())
                ),
            )
        }
    }
}

fn draw_poles<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    poles: &str,
    eigs: &[(f64, f64)],
    regions: &[RegionBound],
) -> Result<(), String> {
    root.fill(&WHITE).map_err(e)?;
    let root = root.titled(title, font(24)).map_err(e)?;
    let limit = slow_limit(eigs);
    let slow: Vec<(f64, f64)> = match limit {
        Some(lim) => eigs
            .iter()
            .copied()
            .filter(|&(re, im)| re.hypot(im) <= lim)
            .collect(),
        None => eigs.to_vec(),
    };
    // One panel when the poles and the regions are of one scale; else an overview of
    // everything beside a zoom on the (slow) poles.
    let px = panel_pixels(root.dim_in_pixel(), true);
    let all = pole_view(eigs, regions, f64::INFINITY, px);
    let zoom = pole_view(&slow, regions, 3.0, px);
    if all.x.1 - all.x.0 <= 3.0 * (zoom.x.1 - zoom.x.0) {
        return pole_panel(&root, poles, poles, (&slow, 3.0), eigs, regions);
    }
    let (left, right) = root.split_horizontally(root.dim_in_pixel().0 * 45 / 100);
    let overview = "all poles and regions (linear scale)";
    pole_panel(&left, overview, poles, (eigs, f64::INFINITY), eigs, regions)?;
    let caption = match limit {
        Some(lim) => format!(
            "zoom on the {} slow pole{} (|s| ≤ {}); faster ones marked at the edge",
            slow.len(),
            if slow.len() == 1 { "" } else { "s" },
            short(lim)
        ),
        None => "zoom on the poles".to_string(),
    };
    pole_panel(&right, &caption, poles, (&slow, 3.0), eigs, regions)
}

/// The plotting area of a pole panel of `dim` pixels (margins and label areas taken
/// off, and its caption when `captioned`).
fn panel_pixels(dim: (u32, u32), captioned: bool) -> (u32, u32) {
    (
        dim.0.saturating_sub(2 * MARGIN + Y_LABELS),
        dim.1
            .saturating_sub(2 * MARGIN + X_LABELS + if captioned { CAPTION } else { 0 }),
    )
}

const MARGIN: u32 = 12;
const X_LABELS: u32 = 50;
const Y_LABELS: u32 = 80;
/// The height of a panel caption (17 px text and its spacing).
const CAPTION: u32 = 27;

/// One panel: a window fitted to `fit.0` (with the regions within `fit.1` times its
/// extent, see [`pole_view`]), every pole of `all` (those outside the window as a
/// triangle at its edge, labelled with its value), the regions shaded and outlined.
fn pole_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    caption: &str,
    poles: &str,
    fit: (&[(f64, f64)], f64),
    all: &[(f64, f64)],
    regions: &[RegionBound],
) -> Result<(), String> {
    let area = area.titled(caption, font(17)).map_err(e)?;
    let v = pole_view(
        fit.0,
        regions,
        fit.1,
        panel_pixels(area.dim_in_pixel(), false),
    );
    let mut chart = ChartBuilder::on(&area)
        .margin(MARGIN)
        .x_label_area_size(X_LABELS)
        .y_label_area_size(Y_LABELS)
        .build_cartesian_2d(v.x.0..v.x.1, v.y.0..v.y.1)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc("Re s [rad/s]")
        .y_desc("Im s [rad/s]")
        .x_label_formatter(&|x| tick(*x, v.x.1 - v.x.0))
        .y_label_formatter(&|y| tick(*y, v.y.1 - v.y.0))
        .label_style(font(14))
        .axis_desc_style(font(15))
        .light_line_style(RGBColor(238, 238, 238))
        .draw()
        .map_err(e)?;
    // The axes.
    let grey = RGBColor(150, 150, 150);
    for seg in [((0.0, v.y.0), (0.0, v.y.1)), ((v.x.0, 0.0), (v.x.1, 0.0))] {
        if let Some((a, b)) = clip_segment(seg.0, seg.1, &v) {
            chart
                .draw_series(std::iter::once(PathElement::new(vec![a, b], grey)))
                .map_err(e)?;
        }
    }
    for (k, rb) in regions.iter().enumerate() {
        let color = REGION_COLORS[k % REGION_COLORS.len()];
        let (poly, lines, label) = region_shapes(rb, &v);
        let clipped = clip_polygon(&poly, &v);
        if clipped.len() >= 3 {
            chart
                .draw_series(std::iter::once(Polygon::new(
                    clipped,
                    color.mix(0.10).filled(),
                )))
                .map_err(e)?;
        }
        let mut pieces = Vec::new();
        for line in &lines {
            for s in line.windows(2) {
                if let Some((a, b)) = clip_segment(s[0], s[1], &v) {
                    pieces.push(vec![a, b]);
                }
            }
        }
        let style = color.stroke_width(2);
        // The legend entry comes with the first piece (a region out of view still
        // gets its entry, drawn as an empty path).
        let first = pieces.first().cloned().unwrap_or_default();
        chart
            .draw_series(std::iter::once(PathElement::new(first, style)))
            .map_err(e)?
            .label(label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
        chart
            .draw_series(
                pieces
                    .into_iter()
                    .skip(1)
                    .map(|p| PathElement::new(p, style)),
            )
            .map_err(e)?;
    }
    let black = RGBColor(0, 0, 0);
    let inside: Vec<(f64, f64)> = all.iter().copied().filter(|&p| v.contains(p)).collect();
    chart
        .draw_series(
            inside
                .iter()
                .map(|&p| Cross::new(p, 7, black.stroke_width(2))),
        )
        .map_err(e)?
        .label(format!("{poles} ({} in view)", inside.len()))
        .legend(move |(x, y)| Cross::new((x + 10, y), 6, black.stroke_width(2)));
    // Off-scale poles: at the window's edge on the way from its centre, with their value.
    let (cx, cy) = (0.5 * (v.x.0 + v.x.1), 0.5 * (v.y.0 + v.y.1));
    let red = RGBColor(200, 30, 30);
    let mut labels: Vec<((f64, f64), String)> = Vec::new();
    for &p in all.iter().filter(|&&p| !v.contains(p)) {
        let (dx, dy) = (p.0 - cx, p.1 - cy);
        let sx = if dx != 0.0 {
            (0.97 * (if dx > 0.0 { v.x.1 } else { v.x.0 } - cx) / dx).abs()
        } else {
            f64::INFINITY
        };
        let sy = if dy != 0.0 {
            (0.94 * (if dy > 0.0 { v.y.1 } else { v.y.0 } - cy) / dy).abs()
        } else {
            f64::INFINITY
        };
        let s = sx.min(sy).min(1.0);
        let at = (cx + s * dx, cy + s * dy);
        // Several off-scale poles at one spot share a label.
        let text = complex(p.0, p.1);
        match labels.iter_mut().find(|(q, _)| {
            (q.0 - at.0).abs() < 0.03 * (v.x.1 - v.x.0)
                && (q.1 - at.1).abs() < 0.03 * (v.y.1 - v.y.0)
        }) {
            Some((_, t)) => {
                t.push_str(", ");
                t.push_str(&text);
            }
            None => labels.push((at, text)),
        }
    }
    if !labels.is_empty() {
        chart
            .draw_series(
                labels
                    .iter()
                    .map(|(at, _)| TriangleMarker::new(*at, 8, red.filled())),
            )
            .map_err(e)?
            .label("pole off scale (value shown)")
            .legend(move |(x, y)| TriangleMarker::new((x + 10, y), 6, red.filled()));
        for (at, text) in &labels {
            let left = at.0 > cx;
            let style = font(14).color(&red).pos(Pos::new(
                if left { HPos::Right } else { HPos::Left },
                VPos::Bottom,
            ));
            let off = if left { -10 } else { 10 };
            chart
                .draw_series(std::iter::once(
                    EmptyElement::at(*at) + Text::new(text.clone(), (off, -6), style),
                ))
                .map_err(e)?;
        }
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.9))
        .border_style(RGBColor(180, 180, 180))
        .label_font(font(14))
        .draw()
        .map_err(e)?;
    Ok(())
}

// ---------------------------------------------------------------- singular values

fn db(x: f64) -> f64 {
    20.0 * x.log10()
}

fn sigma_figure(
    subject: &Subject,
    ch: &Channel,
    eigs: &[(f64, f64)],
) -> Result<Figure, lmi_control::matrix::NumError> {
    let hinf = systems::hinf_norm(&ch.a, &ch.b, &ch.c, &ch.d)
        .ok()
        .map(|h| (h.peak_frequency, h.value));
    // The peak frequency is a grid point either way; it is marked for H∞ only.
    let extra: Vec<f64> = hinf.iter().map(|p| p.0).collect();
    let omega = response::frequency_grid(eigs, &extra);
    let sigma = response::singular_values_response(ch, &omega)?;
    let (peak, h2) = match ch.norm {
        Norm::Hinf => (hinf, None),
        Norm::H2 => (
            None,
            Some(systems::h2_norm(&ch.a, &ch.b, &ch.c).map_err(|e| e.to_string())),
        ),
    };
    Ok(Figure::Sigma(SigmaData {
        title: format!(
            "{}, `{}`: singular values of {} w → z ({} input{}, {} output{})",
            subject.title,
            ch.constraint,
            subject.what,
            ch.b.cols,
            if ch.b.cols == 1 { "" } else { "s" },
            ch.c.rows,
            if ch.c.rows == 1 { "" } else { "s" },
        ),
        omega,
        sigma,
        bound: ch.bound,
        peak,
        h2,
    }))
}

fn draw_sigma<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    s: &SigmaData,
) -> Result<(), String> {
    root.fill(&WHITE).map_err(e)?;
    let root = root.titled(&s.title, font(20)).map_err(e)?;
    let (w0, w1) = (s.omega[0], s.omega[s.omega.len() - 1]);
    let finite_db = |v: f64| (v > 0.0 && v.is_finite()).then(|| db(v));
    let mut top = s
        .sigma
        .iter()
        .filter_map(|v| v.first().copied().and_then(finite_db))
        .fold(f64::NEG_INFINITY, f64::max);
    if let Some(b) = finite_db(s.bound).filter(|_| s.h2.is_none()) {
        top = top.max(b);
    }
    if !top.is_finite() {
        top = 0.0;
    }
    let low = s
        .sigma
        .iter()
        .flat_map(|v| v.iter().copied().filter_map(finite_db))
        .fold(f64::INFINITY, f64::min);
    let y1 = (top / 10.0).ceil() * 10.0 + 10.0;
    let y0 = if low.is_finite() {
        low.max(y1 - 160.0)
    } else {
        y1 - 60.0
    };
    let y0 = (y0 / 10.0).floor() * 10.0 - 5.0;
    let mut chart = ChartBuilder::on(&root)
        .margin(MARGIN)
        // Room for the last frequency label, centred on the right edge.
        .margin_right(3 * MARGIN)
        .x_label_area_size(X_LABELS)
        .y_label_area_size(Y_LABELS)
        .build_cartesian_2d((w0..w1).log_scale(), y0..y1)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc("ω [rad/s] (log scale)")
        .y_desc("σ(G(jω)) [dB] (20·log10 of the gain)")
        .x_label_formatter(&|x| short(*x))
        .y_label_formatter(&|y| tick(*y, y1 - y0))
        .label_style(font(14))
        .axis_desc_style(font(15))
        .light_line_style(RGBColor(238, 238, 238))
        .draw()
        .map_err(e)?;
    let clip = |v: f64| finite_db(v).unwrap_or(y0).clamp(y0, y1);
    let k = s.sigma.iter().map(Vec::len).max().unwrap_or(0);
    for i in 0..k {
        let color = PALETTE[i % PALETTE.len()];
        let style = color.stroke_width(if i == 0 { 3 } else { 1 });
        // The curve is broken where it falls below the window (a zero gain, -∞ dB).
        let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
        for (&w, v) in s.omega.iter().zip(&s.sigma) {
            match v.get(i).and_then(|&x| finite_db(x)).filter(|&d| d >= y0) {
                Some(d) => runs.last_mut().map_or((), |r| r.push((w, d.min(y1)))),
                None if runs.last().is_some_and(|r| !r.is_empty()) => runs.push(Vec::new()),
                None => {}
            }
        }
        let mut runs = runs.into_iter().filter(|r| !r.is_empty()).peekable();
        let label = format!(
            "{}{}",
            if i == 0 {
                "σ_max".to_string()
            } else {
                format!("σ_{}", i + 1)
            },
            if runs.peek().is_none() {
                " (zero or below the window everywhere)"
            } else {
                ""
            }
        );
        chart
            .draw_series(LineSeries::new(runs.next().unwrap_or_default(), style))
            .map_err(e)?
            .label(label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
        for r in runs {
            chart.draw_series(LineSeries::new(r, style)).map_err(e)?;
        }
    }
    if let Some(h2) = &s.h2 {
        // No line: ‖G‖₂ is an integral over all ω, not a level of the curve.
        let label = match h2 {
            Ok(v) => format!("‖G‖₂ = {} (bound √tr Z = {})", short(*v), short(s.bound)),
            Err(why) => format!(
                "‖G‖₂ not computed ({why}); bound √tr Z = {}",
                short(s.bound)
            ),
        };
        chart
            .draw_series(std::iter::once(PathElement::new(
                Vec::<(f64, f64)>::new(),
                RGBColor(0, 0, 0),
            )))
            .map_err(e)?
            .label(label);
    } else if let Some(b) = finite_db(s.bound) {
        let red = RGBColor(200, 30, 30);
        chart
            .draw_series(DashedLineSeries::new(
                vec![(w0, b), (w1, b)],
                10,
                6,
                red.stroke_width(2),
            ))
            .map_err(e)?
            .label(format!("bound γ = {} ({} dB)", short(s.bound), short(b)))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], red.stroke_width(2)));
    }
    if let Some((wp, v)) = s.peak {
        let black = RGBColor(0, 0, 0);
        if wp.is_finite() && wp >= w0 && wp <= w1 && v > 0.0 {
            chart
                .draw_series(std::iter::once(Circle::new(
                    (wp, clip(v)),
                    6,
                    black.stroke_width(2),
                )))
                .map_err(e)?
                .label(format!(
                    "‖G‖∞ = {} ({} dB) at ω = {} rad/s (Hamiltonian)",
                    short(v),
                    short(db(v)),
                    short(wp)
                ))
                .legend(move |(x, y)| Circle::new((x + 10, y), 5, black.stroke_width(2)));
        } else {
            // The supremum is approached as ω → ∞ (σ_max(D)), or ω = 0 on a log axis.
            chart
                .draw_series(std::iter::once(PathElement::new(
                    Vec::<(f64, f64)>::new(),
                    black,
                )))
                .map_err(e)?
                .label(format!(
                    "‖G‖∞ = {} at ω = {} (Hamiltonian)",
                    short(v),
                    if wp.is_finite() {
                        short(wp)
                    } else {
                        "∞".into()
                    }
                ));
        }
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerLeft)
        .background_style(WHITE.mix(0.9))
        .border_style(RGBColor(180, 180, 180))
        .label_font(font(14))
        .draw()
        .map_err(e)?;
    Ok(())
}

// ---------------------------------------------------------------- step responses

/// The most rows and columns of a step figure (outputs × inputs over the channels);
/// the rest is left out, said on stderr.
const MAX_STEP_ROWS: usize = 8;
const MAX_STEP_COLS: usize = 6;

fn step_figure(
    subject: &Subject,
    view: &LoopView,
    eigs: &[(f64, f64)],
) -> Result<Option<Figure>, lmi_control::matrix::NumError> {
    if view.channels.is_empty() {
        return Ok(None);
    }
    let t_end = response::step_horizon(eigs);
    let cols = view
        .channels
        .iter()
        .map(|c| c.b.cols)
        .max()
        .unwrap_or(1)
        .clamp(1, MAX_STEP_COLS);
    let mut panels = Vec::new();
    let mut t = Vec::new();
    let (mut rows, mut left_out) = (0, 0);
    for ch in &view.channels {
        let r = response::step_response(ch, t_end, response::STEPS)?;
        t = r.t;
        for i in 0..ch.c.rows {
            if rows == MAX_STEP_ROWS {
                left_out += ch.b.cols;
                continue;
            }
            rows += 1;
            for j in 0..cols {
                panels.push(r.y.get(j).map(|yj| {
                    let curve: Vec<f64> = yj.iter().map(|y| y[i]).collect();
                    let zero = curve.iter().all(|&v| v == 0.0);
                    StepPanel {
                        title: format!(
                            "`{}`: step on w{} → z{}{}",
                            ch.constraint,
                            j + 1,
                            i + 1,
                            if zero { " (identically 0)" } else { "" }
                        ),
                        output: i,
                        curve,
                    }
                }));
            }
            left_out += ch.b.cols.saturating_sub(cols);
        }
    }
    if left_out > 0 {
        eprintln!(
            "note: --plots: {}: {left_out} step panels beyond {MAX_STEP_ROWS} rows (outputs) and {MAX_STEP_COLS} columns (inputs) left out",
            subject.note
        );
    }
    Ok(Some(Figure::Step(StepData {
        title: format!(
            "{}: unit step responses of {} (exact discretisation, {} steps of {} s)",
            subject.title,
            subject.what,
            response::STEPS,
            short(t_end / response::STEPS as f64)
        ),
        t,
        cols,
        panels,
    })))
}

fn draw_step<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    s: &StepData,
) -> Result<(), String> {
    root.fill(&WHITE).map_err(e)?;
    let root = root.titled(&s.title, font(20)).map_err(e)?;
    let rows = s.panels.len().div_ceil(s.cols.max(1)).max(1);
    let areas = root.split_evenly((rows, s.cols.max(1)));
    let t_end = s.t.last().copied().unwrap_or(1.0).max(1e-300);
    for (area, p) in areas.iter().zip(&s.panels) {
        let Some(p) = p else { continue };
        let area = area.titled(&p.title, font(15)).map_err(e)?;
        let (mut lo, mut hi) = p
            .curve
            .iter()
            .filter(|y| y.is_finite())
            .fold((0.0f64, 0.0f64), |(l, h), &y| (l.min(y), h.max(y)));
        let size = hi.abs().max(lo.abs());
        if hi - lo <= 1e-12 * size || size == 0.0 {
            // A constant (e.g. identically zero) curve: a window around it.
            let half = if size > 0.0 { 0.5 * size } else { 1.0 };
            (lo, hi) = (lo - half, hi + half);
        }
        let pad = 0.08 * (hi - lo);
        let (y0, y1) = (lo - pad, hi + pad);
        let mut chart = ChartBuilder::on(&area)
            .margin(MARGIN)
            .x_label_area_size(40)
            .y_label_area_size(Y_LABELS)
            .build_cartesian_2d(0.0..t_end, y0..y1)
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_desc("t [s]")
            .y_desc(format!("z{}", p.output + 1))
            .x_label_formatter(&|x| tick(*x, t_end))
            .y_label_formatter(&|y| tick(*y, y1 - y0))
            .label_style(font(13))
            .axis_desc_style(font(14))
            .light_line_style(RGBColor(238, 238, 238))
            .draw()
            .map_err(e)?;
        let color = PALETTE[p.output % PALETTE.len()];
        chart
            .draw_series(LineSeries::new(
                s.t.iter()
                    .copied()
                    .zip(p.curve.iter().map(|y| y.clamp(y0, y1))),
                color.stroke_width(2),
            ))
            .map_err(e)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The system an analysis spec is read as (`response::analysis_system` through
    /// the spec re-read at moved points), or `None`.
    fn system_of(text: &str) -> Option<response::SystemView> {
        let run = crate::pipeline::solve_text("t.lmi", text, &[], &[]).ok()?;
        let problem = run.compilation.problem.as_ref()?;
        let x = &run.outcome.solution.as_ref()?.x;
        let model = Model::parse("t.lmi", text);
        let read = |y: &[f64]| model.reinterpret(&[], y, &[], Frame::System).constructs;
        response::analysis_system(problem, x, &read)
    }

    fn spec(rel: &str) -> String {
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)).unwrap()
    }

    fn near(a: &lmi_ir::matrix::Matrix, rows: &[&[f64]], tol: f64) -> bool {
        let b = lmi_ir::matrix::Matrix::from_rows(rows).unwrap();
        a.shape() == b.shape() && a.sub(&b).unwrap().max_abs() <= tol
    }

    /// specs/first.lmi, `hinf(P*A, P*B, C, 0, g)` with the params A = [0, 1; -1, -0.5],
    /// B = [0; 1], C = [1, 0]: the reading with P = I gives them back, D = 0 (the
    /// scalar 0 as the 1x1 block), the bound is the optimal g = 1/(2ζ√(1 − ζ²)) =
    /// 2.065591 (ζ = 0.25, by hand, up to the solver's tolerance), and the poles are
    /// the roots of s² + 0.5 s + 1: −0.25 ± j√(1 − 0.0625) = −0.25 ± 0.968246j.
    #[test]
    fn first_lmi_is_read_as_its_system() {
        let sys = system_of(&spec("specs/first.lmi")).expect("a system");
        assert_eq!(
            (sys.lyapunov.as_str(), sys.from.clone()),
            ("P", vec!["brl".to_string()])
        );
        assert!(
            near(&sys.a, &[&[0.0, 1.0], &[-1.0, -0.5]], 1e-12),
            "{:?}",
            sys.a
        );
        assert!(sys.view.regions.is_empty());
        let [ch] = sys.view.channels.as_slice() else {
            panic!("{:?}", sys.view.channels)
        };
        assert_eq!((ch.constraint.as_str(), ch.norm), ("brl", Norm::Hinf));
        assert!(near(&ch.b, &[&[0.0], &[1.0]], 1e-12));
        assert!(near(&ch.c, &[&[1.0, 0.0]], 0.0));
        assert!(near(&ch.d, &[&[0.0]], 0.0));
        assert!((ch.bound - 2.065591).abs() < 1e-4, "{}", ch.bound);
        let mut eigs = systems::eigenvalues(&sys.a).unwrap();
        eigs.sort_by(|p, q| p.1.total_cmp(&q.1));
        let w = (1.0f64 - 0.0625).sqrt();
        for (e, want) in eigs.iter().zip([(-0.25, -w), (-0.25, w)]) {
            assert!(
                (e.0 - want.0).abs() < 1e-12 && (e.1 - want.1).abs() < 1e-12,
                "{eigs:?}"
            );
        }
    }

    /// specs/lyapunov_2x2.lmi, `A'*P + P*A <= -I` with A = diag(−1, −2): A is read
    /// off the Lyapunov operator (no construct, no channel); `pos: P >= 0` (P ↦ P,
    /// the operator of −I/2) is not taken for a system. The same spec with `>=` and
    /// the sign flipped reads the same A. With `hinf(A'*P, ..)` (the same LMI, since
    /// He(A'P) = He(PA)) the arguments are not P times a constant (A'P₀ ≠ P₀A'), and
    /// `P > 0` alone is no system: nothing is read; nor from an inequality with a term
    /// in a second variable.
    #[test]
    fn lyapunov_inequalities_and_wrong_orders() {
        let sys = system_of(&spec("specs/lyapunov_2x2.lmi")).expect("a system");
        assert!(
            near(&sys.a, &[&[-1.0, 0.0], &[0.0, -2.0]], 1e-12),
            "{:?}",
            sys.a
        );
        assert_eq!(sys.from, ["lyap"]);
        assert_eq!(sys.view, LoopView::default());
        let flipped = "param A = [-1, 0; 0, -2];\nvar P: sym(2);\nminimize tr(P);\nlmi lyap: -A'*P - P*A >= I;\nlmi pos: P >= 0;\n";
        let sys = system_of(flipped).expect("a system");
        assert!(
            near(&sys.a, &[&[-1.0, 0.0], &[0.0, -2.0]], 1e-12),
            "{:?}",
            sys.a
        );
        let transposed = spec("specs/first.lmi").replace("hinf(P*A,", "hinf(A'*P,");
        assert!(transposed.contains("hinf(A'*P,"));
        assert_eq!(system_of(&transposed), None);
        // specs/tour.lmi: `He(A*Y + B*W) + 2*alpha*Y < 0` has a term in W = KY, so the
        // matrix of its Y terms (A + αI, transposed) is no system: nothing is read.
        assert_eq!(system_of(&spec("specs/tour.lmi")), None);
    }

    #[test]
    fn labels_are_short() {
        assert_eq!(short(-6.8e6), "-6.8e6");
        assert_eq!(short(2.613127), "2.613");
        assert_eq!(short(0.2), "0.2");
        assert_eq!(short(20.0), "20");
        assert_eq!(short(1.5e-5), "1.5e-5");
        assert_eq!(short(0.0), "0");
    }

    /// Poles −1 ± j and −6.8e6: the gap (6.8e6/√2) splits them; one scale, no split.
    #[test]
    fn slow_poles_are_split_off_at_the_largest_gap() {
        let lim = slow_limit(&[(-6.8e6, 0.0), (-1.0, -1.0), (-1.0, 1.0)]).unwrap();
        assert!((lim - 2f64.sqrt()).abs() < 1e-15);
        assert_eq!(slow_limit(&[(-1.0, 0.0), (-3.0, 0.0), (-10.0, 2.0)]), None);
    }

    /// The clipped square [−2, 2]² against [−1, 1]² is the window itself; a segment
    /// through the window is cut at its edges (by hand).
    #[test]
    fn clipping() {
        let v = View {
            x: (-1.0, 1.0),
            y: (-1.0, 1.0),
        };
        let sq = [(-2.0, -2.0), (2.0, -2.0), (2.0, 2.0), (-2.0, 2.0)];
        let mut c = clip_polygon(&sq, &v);
        c.sort_by(|a, b| a.partial_cmp(b).unwrap());
        assert_eq!(c, vec![(-1.0, -1.0), (-1.0, 1.0), (1.0, -1.0), (1.0, 1.0)]);
        assert_eq!(
            clip_segment((-3.0, 0.0), (3.0, 0.0), &v),
            Some(((-1.0, 0.0), (1.0, 0.0)))
        );
        assert_eq!(clip_segment((-3.0, 2.0), (3.0, 2.0), &v), None);
    }

    /// The window has equal units per pixel on both axes and holds every pole.
    #[test]
    fn pole_windows_are_isotropic() {
        let poles = [(-3.0, 4.0), (-3.0, -4.0), (-0.5, 0.0)];
        let v = pole_view(&poles, &[], 3.0, (800, 400));
        let ux = (v.x.1 - v.x.0) / 800.0;
        let uy = (v.y.1 - v.y.0) / 400.0;
        assert!((ux - uy).abs() < 1e-12 * ux);
        assert!(poles.iter().all(|&p| v.contains(p)));
    }
}
