//! Figures of a closed-loop run as PNG and SVG (plotters, no system library).
//!
//! Input: the traces of the three variants of one trajectory. Output: a five-panel figure —
//! position and reference, tracking error (all variants), velocity and its estimate,
//! friction force and its estimate, control force (all variants) — each with its legend
//! in a column right of the data, so that it never covers a trace.
//!
//! - Traces that coincide stay visible: the one drawn first is wide and pale, the ones
//!   drawn over it narrow (and the uncompensated baseline dashed), see [`Style`].
//! - The y-range of a panel is chosen from the 1 % and 99 % quantiles of its data
//!   ([`y_range`]), so that one transient spike (the first milliseconds of the control
//!   force, friction jumps at switches) does not flatten the rest. What goes outside is
//!   clipped at the panel edge ([`clip_band`]), marked there with a triangle, and the
//!   panel says `clipped: max …, min …`.
//! - Ticks are round numbers ([`ticks`]) labelled with the decimals of their step
//!   ([`fmt_tick`]): no `-0.0`, no `0.30000000000000004`.
//! - Thick lines in the PNG are drawn as a square brush of 1-pixel lines: plotters' own
//!   thick polylines put unbounded miter spikes on sharp reversals (every decimated
//!   friction jump). The SVG keeps real stroke widths (its renderer bevels such joins).
//!
//! Text is drawn with `ab_glyph` from a vendored DejaVu Sans (assets/DejaVuSans.ttf, Bitstream
//! Vera license, assets/LICENSE-DejaVu.txt), registered once as "sans-serif", so that the
//! default build needs neither fontconfig nor freetype. Long traces are decimated per pixel
//! column to their minimum and maximum, which keeps spikes visible while bounding the SVG
//! size. Output is deterministic: same traces, same bytes.

use std::path::Path;
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::error::{Error, Result};
use crate::servo::{ServoTrace, Variant};

static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

fn register_font() -> Result<()> {
    let mut ok = true;
    REGISTER.call_once(|| {
        ok = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT).is_ok();
    });
    if ok {
        Ok(())
    } else {
        Err(Error::Plot("the vendored font could not be loaded".into()))
    }
}

fn plot_err<E: std::fmt::Debug>(e: E) -> Error {
    Error::Plot(format!("{e:?}"))
}

/// Figure size in pixels.
pub const SIZE: (u32, u32) = (1100, 1500);

/// Width of the legend column right of each panel's data [px].
const LEGEND_WIDTH: u32 = 230;

/// Where a figure goes: the PNG rasterizer or SVG.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Target {
    Bitmap,
    Svg,
}

/// Renders the figure to `png` and `svg` (each path written directly; callers that need
/// atomicity pass temporary paths and rename them).
pub fn servo_figure(
    png: &Path,
    svg: &Path,
    title: &str,
    traces: &[(Variant, &ServoTrace)],
) -> Result<()> {
    register_font()?;
    {
        let root = BitMapBackend::new(png, SIZE).into_drawing_area();
        draw(&root, title, traces, Target::Bitmap)?;
        root.present().map_err(plot_err)?;
    }
    {
        let root = SVGBackend::new(svg, SIZE).into_drawing_area();
        draw(&root, title, traces, Target::Svg)?;
        root.present().map_err(plot_err)?;
    }
    Ok(())
}

/// How one trace is drawn.
#[derive(Clone, Copy, Debug)]
struct Style {
    color: RGBColor,
    /// Stroke width [px].
    width: u32,
    /// Dash and gap lengths [px]; `None` for a solid line.
    dash: Option<(f64, f64)>,
}

const BLUE: RGBColor = RGBColor(0, 90, 181);
const RED: RGBColor = RGBColor(220, 50, 32);
const PALE_GREEN: RGBColor = RGBColor(120, 205, 140);
const PALE_GREY: RGBColor = RGBColor(185, 185, 185);
const CLIP_NOTE: RGBColor = RGBColor(150, 0, 0);

/// The design under test (observer) thin and solid, the uncompensated baseline dashed,
/// the true-velocity baseline wide and pale underneath: the observer and true-velocity
/// traces coincide to 1e-12, and both stay visible.
fn variant_style(v: Variant) -> Style {
    match v {
        Variant::Observer => Style {
            color: BLUE,
            width: 2,
            dash: None,
        },
        Variant::Uncompensated => Style {
            color: RED,
            width: 2,
            dash: Some((9.0, 5.0)),
        },
        Variant::TrueVelocity => Style {
            color: PALE_GREEN,
            width: 7,
            dash: None,
        },
    }
}

/// Draw order of the variants: wide first, thin on top.
fn variant_order(v: Variant) -> u8 {
    match v {
        Variant::TrueVelocity => 0,
        Variant::Uncompensated => 1,
        Variant::Observer => 2,
    }
}

/// A true quantity under its estimate (or the reference under the position): wide, pale.
const TRUTH: Style = Style {
    color: PALE_GREY,
    width: 7,
    dash: None,
};
/// The estimate (or the position) on top of [`TRUTH`].
const ESTIMATE: Style = Style {
    color: BLUE,
    width: 2,
    dash: None,
};

struct Series {
    label: String,
    style: Style,
    t: Vec<f64>,
    y: Vec<f64>,
}

fn decimate(t: &[f64], y: &[f64], buckets: usize) -> Vec<(f64, f64)> {
    if t.len() <= 2 * buckets {
        return t.iter().copied().zip(y.iter().copied()).collect();
    }
    let (t0, t1) = (t[0], t[t.len() - 1]);
    let width = (t1 - t0).max(f64::MIN_POSITIVE) / buckets as f64;
    let mut out = Vec::with_capacity(2 * buckets + 2);
    let mut k = 0;
    while k < t.len() {
        let b = ((t[k] - t0) / width).floor();
        let (mut imin, mut imax) = (k, k);
        let mut j = k;
        while j < t.len() && ((t[j] - t0) / width).floor() == b {
            if y[j] < y[imin] {
                imin = j;
            }
            if y[j] > y[imax] {
                imax = j;
            }
            j += 1;
        }
        let (a, c) = if imin <= imax {
            (imin, imax)
        } else {
            (imax, imin)
        };
        out.push((t[a], y[a]));
        if c != a {
            out.push((t[c], y[c]));
        }
        k = j;
    }
    out
}

fn series(tr: &ServoTrace, name: &str, label: &str, style: Style, scale: f64) -> Series {
    let t = tr.col("t").unwrap_or(&[]).to_vec();
    let y: Vec<f64> = tr
        .col(name)
        .unwrap_or(&[])
        .iter()
        .map(|v| v * scale)
        .collect();
    let n = t.len().min(y.len());
    Series {
        label: label.to_string(),
        style,
        t: t[..n].to_vec(),
        y: y[..n].to_vec(),
    }
}

/// The y-range of a panel and the extremes of its data.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct YRange {
    /// Lower end of the axis.
    pub lo: f64,
    /// Upper end of the axis.
    pub hi: f64,
    /// Smallest and largest finite value of the data (`None` without any).
    pub data: Option<(f64, f64)>,
}

impl YRange {
    /// The largest value, when it lies above the axis (drawn clipped).
    pub fn clipped_max(&self) -> Option<f64> {
        self.data.map(|d| d.1).filter(|&m| m > self.hi)
    }

    /// The smallest value, when it lies below the axis (drawn clipped).
    pub fn clipped_min(&self) -> Option<f64> {
        self.data.map(|d| d.0).filter(|&m| m < self.lo)
    }
}

/// A robust y-range for `values` (non-finite ones ignored).
///
/// With q₁ and q₉₉ the 1 % and 99 % quantiles (nearest rank) and s = q₉₉ − q₁ their
/// spread, the axis reaches the data's maximum when it is at most q₉₉ + s, and stops at
/// q₉₉ + s otherwise (the excursion beyond is clipped); the same below with q₁ − s. Then
/// 5 % of the width is added at each end. A spread of zero (a constant, perhaps with a
/// spike) counts as a tenth of the magnitude, or 1 at zero.
pub fn y_range(values: &[f64]) -> YRange {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return YRange {
            lo: -1.0,
            hi: 1.0,
            data: None,
        };
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    let (min, max) = (v[0], v[n - 1]);
    let last = (n - 1) as f64;
    let q_lo = v[(0.01 * last).floor() as usize];
    let q_hi = v[((0.99 * last).ceil() as usize).min(n - 1)];
    let magnitude = q_lo.abs().max(q_hi.abs());
    let mut spread = q_hi - q_lo;
    if spread <= 1e-12 * magnitude {
        spread = if magnitude > 0.0 {
            0.1 * magnitude
        } else {
            1.0
        };
    }
    let upper = if max <= q_hi + spread {
        max
    } else {
        q_hi + spread
    };
    let lower = if min >= q_lo - spread {
        min
    } else {
        q_lo - spread
    };
    let (mut lower, mut upper) = (lower, upper);
    if upper - lower <= 1e-12 * magnitude.max(f64::MIN_POSITIVE) {
        let c = 0.5 * (upper + lower);
        (lower, upper) = (c - 0.5 * spread, c + 0.5 * spread);
    }
    let pad = 0.05 * (upper - lower);
    YRange {
        lo: lower - pad,
        hi: upper + pad,
        data: Some((min, max)),
    }
}

/// The pieces of the polyline `pts` inside the band `lo ≤ y ≤ hi`: each segment is cut
/// where it crosses an edge (linear interpolation, the crossing put exactly on the
/// edge), so a clipped excursion leaves the panel at its edge and comes back there. A
/// non-finite point breaks the line. Pieces of a single point are dropped.
pub fn clip_band(pts: &[(f64, f64)], lo: f64, hi: f64) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut run: Vec<(f64, f64)> = Vec::new();
    let flush = |run: &mut Vec<(f64, f64)>, out: &mut Vec<Vec<(f64, f64)>>| {
        if run.len() >= 2 {
            out.push(std::mem::take(run));
        } else {
            run.clear();
        }
    };
    // Whether the current run ends at the end point of the previous segment.
    let mut open = false;
    for w in pts.windows(2) {
        let ((t0, y0), (t1, y1)) = (w[0], w[1]);
        if !(t0.is_finite() && y0.is_finite() && t1.is_finite() && y1.is_finite()) {
            flush(&mut run, &mut out);
            open = false;
            continue;
        }
        let dy = y1 - y0;
        let (u0, u1) = if dy == 0.0 {
            if (lo..=hi).contains(&y0) {
                (0.0, 1.0)
            } else {
                (1.0, 0.0)
            }
        } else {
            let (ua, ub) = ((lo - y0) / dy, (hi - y0) / dy);
            (ua.min(ub).max(0.0), ua.max(ub).min(1.0))
        };
        if u0 > u1 {
            flush(&mut run, &mut out);
            open = false;
            continue;
        }
        let at = |u: f64| {
            if u == 0.0 {
                (t0, y0)
            } else if u == 1.0 {
                (t1, y1)
            } else {
                (t0 + u * (t1 - t0), (y0 + u * dy).clamp(lo, hi))
            }
        };
        if !(open && u0 == 0.0) {
            flush(&mut run, &mut out);
            run.push(at(u0));
        }
        run.push(at(u1));
        open = u1 == 1.0;
    }
    flush(&mut run, &mut out);
    out
}

/// Round tick positions covering `[lo, hi]`: the step 1, 2, 2.5 or 5 × 10ᵏ whose number
/// of intervals is closest to `target`, each tick an integer times the step. Returns the
/// step and the ticks (empty for an empty or non-finite range).
pub fn ticks(lo: f64, hi: f64, target: usize) -> (f64, Vec<f64>) {
    if !(lo.is_finite() && hi.is_finite() && hi > lo) || target == 0 {
        return (1.0, Vec::new());
    }
    let raw = (hi - lo) / target as f64;
    let mag = 10f64.powf((raw.log10() + 1e-9).floor());
    // The candidate whose number of intervals is closest to the target (the first of
    // a tie), so that a panel gets between about target/2 and 2 target ticks.
    let mut step = mag;
    for m in [0.5, 1.0, 2.0, 2.5, 5.0, 10.0] {
        let s = m * mag;
        if ((hi - lo) / s - target as f64).abs() < ((hi - lo) / step - target as f64).abs() {
            step = s;
        }
    }
    let (k0, k1) = ((lo / step).ceil(), (hi / step).floor());
    // A step that underflowed (a subnormal range) or too many ticks: none.
    if !(step.is_finite() && step > 0.0) || (k1 - k0).is_nan() || k1 - k0 >= 1000.0 {
        return (step, Vec::new());
    }
    let ticks = (k0 as i64..=k1 as i64).map(|k| k as f64 * step).collect();
    (step, ticks)
}

/// The decimals needed to write `x` > 0 exactly (up to 15; 2.5 needs 1, 0.25 needs 2).
fn decimals(x: f64) -> usize {
    (0..15)
        .find(|&d| {
            let s = x * 10f64.powi(d as i32);
            (s - s.round()).abs() <= 1e-6 * s
        })
        .unwrap_or(15)
}

/// The label of the tick `v` on an axis with tick step `step`: fixed-point with the
/// decimals of the step (so every label of an axis has the same number of decimals)
/// for steps in [1e-3, 1e6), otherwise scientific with the digits the step resolves.
/// Values within a billionth of a step of zero are zero, written without a sign.
pub fn fmt_tick(v: f64, step: f64) -> String {
    if !v.is_finite() {
        return v.to_string();
    }
    let step = if step.is_finite() && step > 0.0 {
        step
    } else {
        1.0
    };
    let v = if v.abs() <= 1e-9 * step { 0.0 } else { v };
    let s = if (1e-3..1e6).contains(&step) {
        format!("{:.*}", decimals(step), v)
    } else if v == 0.0 {
        "0".to_string()
    } else {
        let e_step = (step.log10() + 1e-9).floor();
        let e_v = (v.abs().log10() + 1e-9).floor();
        let extra = decimals(step / 10f64.powf(e_step));
        let p = (e_v - e_step).max(0.0) as usize + extra;
        format!("{:.*e}", p, v)
    };
    // A value that rounds to zero is written without its sign.
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_string()
    } else {
        s
    }
}

/// `v` with about `digits` significant digits (for the clipped extremes).
pub fn fmt_sig(v: f64, digits: usize) -> String {
    if !v.is_finite() || v == 0.0 {
        return if v == 0.0 { "0".into() } else { v.to_string() };
    }
    let digits = digits.max(1);
    let e = (v.abs().log10() + 1e-12).floor();
    if (-3.0..4.0).contains(&e) {
        let d = (digits as f64 - 1.0 - e).max(0.0) as usize;
        format!("{v:.d$}")
    } else {
        format!("{:.*e}", digits - 1, v)
    }
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    traces: &[(Variant, &ServoTrace)],
    target: Target,
) -> Result<()> {
    root.fill(&WHITE).map_err(plot_err)?;
    let root = root
        .titled(title, ("sans-serif", 26).into_font())
        .map_err(plot_err)?;
    let panels = root.split_evenly((5, 1));
    let Some(&(_, main)) = traces
        .iter()
        .find(|(v, _)| *v == Variant::Observer)
        .or(traces.first())
    else {
        return Err(Error::Plot("nothing to plot".into()));
    };
    let mut ordered: Vec<(Variant, &ServoTrace)> = traces.to_vec();
    ordered.sort_by_key(|(v, _)| variant_order(*v));
    let mm = 1e3;
    let p1 = vec![
        series(main, "xd", "reference x_d", TRUTH, mm),
        series(main, "x", "position x", ESTIMATE, mm),
    ];
    let p2: Vec<Series> = ordered
        .iter()
        .map(|(v, tr)| {
            series(
                tr,
                "ex",
                &format!("e_x {}", v.name()),
                variant_style(*v),
                mm,
            )
        })
        .collect();
    let p3 = vec![
        series(main, "v", "velocity v", TRUTH, 1.0),
        series(main, "vhat", "estimate of v", ESTIMATE, 1.0),
    ];
    let p4 = vec![
        series(main, "Ff", "friction F_f", TRUTH, 1.0),
        series(main, "Ffhat", "estimate of F_f", ESTIMATE, 1.0),
    ];
    let p5: Vec<Series> = ordered
        .iter()
        .map(|(v, tr)| series(tr, "F", &format!("F {}", v.name()), variant_style(*v), 1.0))
        .collect();
    let specs = [
        ("position [mm]", p1),
        ("tracking error e_x [mm]", p2),
        ("velocity [m/s]", p3),
        ("friction force [N]", p4),
        ("control force [N]", p5),
    ];
    let t_end = main
        .col("t")
        .and_then(|t| t.last().copied())
        .filter(|t| t.is_finite() && *t > 0.0)
        .unwrap_or(1.0);
    for (area, (ylabel, ss)) in panels.iter().zip(specs.iter()) {
        panel(area, ylabel, ss, t_end, target)?;
    }
    Ok(())
}

/// Splits a pixel polyline into dashes of `on` pixels separated by `off` pixels.
fn dashes(run: &[(f64, f64)], on: f64, off: f64) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    let mut cur: Vec<(f64, f64)> = Vec::new();
    let (mut drawing, mut left) = (true, on);
    if let Some(&p) = run.first() {
        cur.push(p);
    }
    for w in run.windows(2) {
        let (mut a, b) = (w[0], w[1]);
        let mut len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
        while len > left {
            let f = left / len;
            let p = (a.0 + f * (b.0 - a.0), a.1 + f * (b.1 - a.1));
            if drawing {
                cur.push(p);
                out.push(std::mem::take(&mut cur));
            } else {
                cur = vec![p];
            }
            drawing = !drawing;
            len -= left;
            left = if drawing { on } else { off };
            a = p;
        }
        left -= len;
        if drawing {
            cur.push(b);
        }
    }
    if drawing && cur.len() >= 2 {
        out.push(cur);
    }
    out
}

/// Draws a pixel polyline (coordinates relative to `area`) with `style`.
fn stroke<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pts: &[(f64, f64)],
    style: &Style,
    target: Target,
) -> Result<()> {
    let pieces = match style.dash {
        Some((on, off)) => dashes(pts, on, off),
        None => vec![pts.to_vec()],
    };
    for piece in pieces {
        let px: Vec<(i32, i32)> = piece
            .iter()
            .map(|&(x, y)| (x.round() as i32, y.round() as i32))
            .collect();
        if target == Target::Svg || style.width <= 1 {
            area.draw(&PathElement::new(
                px,
                style.color.stroke_width(style.width.max(1)),
            ))
            .map_err(plot_err)?;
        } else {
            // A square brush of 1-pixel lines (no polygonized joins, no miter spikes).
            let w = style.width as i32;
            for dx in -(w - 1) / 2..=w / 2 {
                for dy in -(w - 1) / 2..=w / 2 {
                    let shifted: Vec<(i32, i32)> =
                        px.iter().map(|&(x, y)| (x + dx, y + dy)).collect();
                    area.draw(&PathElement::new(shifted, style.color.stroke_width(1)))
                        .map_err(plot_err)?;
                }
            }
        }
    }
    Ok(())
}

fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    ylabel: &str,
    ss: &[Series],
    t_end: f64,
    target: Target,
) -> Result<()> {
    let all: Vec<f64> = ss.iter().flat_map(|s| s.y.iter().copied()).collect();
    let yr = y_range(&all);
    let (ystep, yticks) = ticks(yr.lo, yr.hi, 7);
    let (xstep, xticks) = ticks(0.0, t_end, 10);
    let width = area.dim_in_pixel().0;
    let (left, side) = area.split_horizontally(width.saturating_sub(LEGEND_WIDTH));
    let mut chart = ChartBuilder::on(&left)
        .margin(8)
        .x_label_area_size(34)
        .y_label_area_size(80)
        .build_cartesian_2d(0.0..t_end, yr.lo..yr.hi)
        .map_err(plot_err)?;
    // Axes and their descriptions from plotters; the grid and the tick labels are ours
    // (plotters picks its own tick values and formats them with `{}`: "-0.0").
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(0)
        .y_labels(0)
        .x_desc("t [s]")
        .y_desc(ylabel)
        .axis_desc_style(("sans-serif", 16).into_font())
        .draw()
        .map_err(plot_err)?;
    let grid = RGBColor(225, 225, 225);
    for &t in &xticks {
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(t, yr.lo), (t, yr.hi)],
                grid.stroke_width(1),
            )))
            .map_err(plot_err)?;
    }
    for &y in &yticks {
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(0.0, y), (t_end, y)],
                grid.stroke_width(1),
            )))
            .map_err(plot_err)?;
    }
    let base = area.get_base_pixel();
    let to_px = |p: &(f64, f64)| {
        let (x, y) = chart.backend_coord(p);
        (f64::from(x - base.0), f64::from(y - base.1))
    };
    let label_font = ("sans-serif", 15).into_font().color(&BLACK);
    for &t in &xticks {
        let (x, y) = to_px(&(t, yr.lo));
        let text = fmt_tick(t, xstep);
        let (w, _) = area
            .estimate_text_size(&text, &label_font)
            .unwrap_or((0, 0));
        area.draw(&PathElement::new(
            vec![(x as i32, y as i32), (x as i32, y as i32 + 5)],
            BLACK.stroke_width(1),
        ))
        .map_err(plot_err)?;
        area.draw_text(&text, &label_font, (x as i32 - w as i32 / 2, y as i32 + 8))
            .map_err(plot_err)?;
    }
    for &v in &yticks {
        let (x, y) = to_px(&(0.0, v));
        let text = fmt_tick(v, ystep);
        let (w, h) = area
            .estimate_text_size(&text, &label_font)
            .unwrap_or((0, 0));
        area.draw(&PathElement::new(
            vec![(x as i32 - 5, y as i32), (x as i32, y as i32)],
            BLACK.stroke_width(1),
        ))
        .map_err(plot_err)?;
        area.draw_text(
            &text,
            &label_font,
            (x as i32 - 8 - w as i32, y as i32 - h as i32 / 2),
        )
        .map_err(plot_err)?;
    }
    // Markers of clipped excursions: (pixel x, at the top?, colour).
    let mut marks: Vec<(f64, bool, RGBColor)> = Vec::new();
    for s in ss {
        let pts = decimate(&s.t, &s.y, 1500);
        for run in clip_band(&pts, yr.lo, yr.hi) {
            let px: Vec<(f64, f64)> = run.iter().map(to_px).collect();
            stroke(area, &px, &s.style, target)?;
        }
        // One marker per excursion, at the time of its extreme.
        let mut k = 0;
        while k < pts.len() {
            let (t, y) = pts[k];
            let above = y > yr.hi;
            if !(above || y < yr.lo) {
                k += 1;
                continue;
            }
            let (mut tx, mut ext) = (t, y);
            while k < pts.len()
                && (if above {
                    pts[k].1 > yr.hi
                } else {
                    pts[k].1 < yr.lo
                })
            {
                if (above && pts[k].1 > ext) || (!above && pts[k].1 < ext) {
                    (tx, ext) = pts[k];
                }
                k += 1;
            }
            let edge = if above { yr.hi } else { yr.lo };
            marks.push((to_px(&(tx, edge)).0, above, s.style.color));
        }
    }
    let top = to_px(&(0.0, yr.hi)).1;
    let bottom = to_px(&(0.0, yr.lo)).1;
    for (x, above, c) in marks {
        let x = x.round() as i32;
        let tri = if above {
            let y = top.round() as i32;
            vec![(x, y), (x - 5, y + 9), (x + 5, y + 9)]
        } else {
            let y = bottom.round() as i32;
            vec![(x, y), (x - 5, y - 9), (x + 5, y - 9)]
        };
        let fill = if c == PALE_GREEN || c == PALE_GREY {
            RGBColor(90, 90, 90)
        } else {
            c
        };
        area.draw(&Polygon::new(tri, fill.filled()))
            .map_err(plot_err)?;
    }
    // The legend and the clip note, in the column right of the data.
    let font = ("sans-serif", 14).into_font();
    let mut y = 16.0;
    for s in ss {
        stroke(&side, &[(6.0, y), (46.0, y)], &s.style, target)?;
        side.draw_text(&s.label, &font.color(&BLACK), (54, y as i32 - 8))
            .map_err(plot_err)?;
        y += 22.0;
    }
    let mut note = Vec::new();
    if let Some(m) = yr.clipped_max() {
        note.push(format!("max {}", fmt_sig(m, 3)));
    }
    if let Some(m) = yr.clipped_min() {
        note.push(format!("min {}", fmt_sig(m, 3)));
    }
    if !note.is_empty() {
        y += 8.0;
        let red = font.color(&CLIP_NOTE);
        side.draw_text(
            &format!("clipped: {}", note.join(", ")),
            &red,
            (6, y as i32),
        )
        .map_err(plot_err)?;
        side.draw_text("(triangles at the panel edge)", &red, (6, y as i32 + 18))
            .map_err(plot_err)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels_have_no_negative_zero_and_no_float_noise() {
        // -0.0 and a rounding-level negative value are zero, written without a sign,
        // with the decimals of the step 0.1 (one).
        assert_eq!(fmt_tick(-0.0, 0.1), "0.0");
        assert_eq!(fmt_tick(-1e-17, 0.1), "0.0");
        // 3 × 0.1 is 0.30000000000000004 in binary: the label is 0.3.
        assert_eq!(fmt_tick(3.0 * 0.1, 0.1), "0.3");
        assert_eq!(fmt_tick(-3.0 * 0.1, 0.1), "-0.3");
        // Step 0.25 needs two decimals, step 2 none, step 2.5 one.
        assert_eq!(fmt_tick(0.5, 0.25), "0.50");
        assert_eq!(fmt_tick(4.0, 2.0), "4");
        assert_eq!(fmt_tick(-7.5, 2.5), "-7.5");
        // Steps below 1e-3 are scientific with the digits the step resolves.
        assert_eq!(fmt_tick(3e-12, 1e-12), "3e-12");
        assert_eq!(fmt_tick(-2.5e-12, 2.5e-13), "-2.50e-12");
        assert_eq!(fmt_tick(-0.0, 1e-12), "0");
        assert_eq!(fmt_tick(2e6, 1e6), "2e6");
    }

    #[test]
    fn ticks_are_round_multiples_of_the_step() {
        // Range 4.4, target 6: step 0.5 gives 8.8 intervals (2.8 off), 1 gives 4.4
        // (1.6 off), 2 gives 2.2: step 1.
        let (step, t) = ticks(-1.2, 3.2, 6);
        assert_eq!(step, 1.0);
        assert_eq!(t, vec![-1.0, 0.0, 1.0, 2.0, 3.0]);
        // 0..10 s, target 10: step 1 exactly, 11 ticks.
        let (step, t) = ticks(0.0, 10.0, 10);
        assert_eq!(step, 1.0);
        assert_eq!(t.len(), 11);
        // Range 7.03, target 7 (the sine friction panel): step 1 (7.03 intervals), not
        // 2 (3.5).
        assert_eq!(ticks(-3.33, 3.70, 7).0, 1.0);
        // -0.33..0.33, target 6: step 0.1 (6.6 intervals) over 0.2 (3.3). The ticks
        // are k × 0.1 (3 × 0.1 = 0.30000000000000004, -0 × 0.1 = -0.0), the labels
        // clean.
        let (step, t) = ticks(-0.33, 0.33, 6);
        assert_eq!(step, 0.1);
        let labels: Vec<String> = t.iter().map(|v| fmt_tick(*v, step)).collect();
        assert_eq!(labels, ["-0.3", "-0.2", "-0.1", "0.0", "0.1", "0.2", "0.3"]);
        assert!(ticks(1.0, 1.0, 6).1.is_empty());
        assert!(ticks(f64::NAN, 1.0, 6).1.is_empty());
    }

    /// y = -1, 0, 1 repeated over 1000 samples, with one spike of 1000 at sample 500.
    fn spiky(spike: bool) -> Vec<f64> {
        (0..1000)
            .map(|k| {
                if spike && k == 500 {
                    1000.0
                } else {
                    (k % 3) as f64 - 1.0
                }
            })
            .collect()
    }

    #[test]
    fn one_spike_does_not_set_the_range_and_is_reported_clipped() {
        // Sorted: 333 or 334 each of -1, 0, 1, then 1000. The 1 % quantile (rank
        // floor(9.99) = 9) is -1, the 99 % one (rank ceil(989.01) = 990) is 1: spread
        // 2. The maximum 1000 exceeds 1 + 2, so the top stops at 3; the minimum -1 is
        // within -1 - 2, so the bottom is -1. Width 4, 5 % = 0.2 added at each end.
        let r = y_range(&spiky(true));
        assert_eq!((r.lo, r.hi), (-1.2, 3.2));
        assert_eq!(r.clipped_max(), Some(1000.0));
        assert_eq!(r.clipped_min(), None);
        // Without the spike the data fit: -1..1 plus 0.1 each side, nothing clipped.
        let r = y_range(&spiky(false));
        assert_eq!((r.lo, r.hi), (-1.1, 1.1));
        assert_eq!((r.clipped_max(), r.clipped_min()), (None, None));
        // A constant is given a spread of a tenth of its size (or 1 at zero): 2 gets
        // 1.9..2.1, plus 5 % of 0.2 = 0.01 each side; 0 gets -0.5..0.5 plus 0.05.
        let close = |r: YRange, lo: f64, hi: f64| {
            assert!(
                (r.lo - lo).abs() < 1e-12 && (r.hi - hi).abs() < 1e-12,
                "{r:?}"
            )
        };
        close(y_range(&[2.0; 10]), 1.89, 2.11);
        close(y_range(&[0.0, f64::NAN]), -0.55, 0.55);
        assert_eq!(y_range(&[]).data, None);
    }

    #[test]
    fn clipping_cuts_segments_at_the_edge() {
        // A triangle 0 → 4 → 0 over t = 0, 1, 2, clipped at 2: the line goes up to
        // (0.5, 2) and comes back from (1.5, 2), two pieces.
        let pieces = clip_band(&[(0.0, 0.0), (1.0, 4.0), (2.0, 0.0)], -1.0, 2.0);
        assert_eq!(
            pieces,
            vec![vec![(0.0, 0.0), (0.5, 2.0)], vec![(1.5, 2.0), (2.0, 0.0)]]
        );
        // Inside: one piece, unchanged; a NaN breaks it.
        let p = [(0.0, 0.0), (1.0, 1.0), (2.0, 0.5)];
        assert_eq!(clip_band(&p, -1.0, 2.0), vec![p.to_vec()]);
        let q = [(0.0, 0.0), (1.0, f64::NAN), (2.0, 0.5), (3.0, 0.0)];
        assert_eq!(clip_band(&q, -1.0, 2.0), vec![vec![(2.0, 0.5), (3.0, 0.0)]]);
        // Entirely outside: nothing.
        assert!(clip_band(&[(0.0, 5.0), (1.0, 6.0)], -1.0, 2.0).is_empty());
    }

    #[test]
    fn dashes_alternate_on_and_off() {
        // 30 px with dashes of 9 on, 5 off: on 0-9, 14-23, 28-30.
        let d = dashes(&[(0.0, 0.0), (30.0, 0.0)], 9.0, 5.0);
        let spans: Vec<(f64, f64)> = d.iter().map(|p| (p[0].0, p[p.len() - 1].0)).collect();
        assert_eq!(spans, vec![(0.0, 9.0), (14.0, 23.0), (28.0, 30.0)]);
    }

    #[test]
    fn clipped_extremes_have_three_significant_digits() {
        assert_eq!(fmt_sig(80.748755, 3), "80.7");
        assert_eq!(fmt_sig(-3.9960004, 3), "-4.00");
        assert_eq!(fmt_sig(1234.5, 3), "1234");
        assert_eq!(fmt_sig(1.2e5, 3), "1.20e5");
    }
}
