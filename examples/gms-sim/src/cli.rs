//! Command-line entry points behind `lmi friction` and `lmi simulate`: `clap` argument
//! structs and one `run_*` function each, so that a binary wires them in a few lines.
//!
//! Input: parsed [`FrictionArgs`] / [`SimulateArgs`]. Output: files (written atomically,
//! see [`crate::io`]) and a report whose `Display` is the text to print. Every failure is an
//! [`Error`]; nothing here panics on user input. A progress bar is drawn on stderr only when
//! stderr is a terminal (and `--quiet` is not given).

use std::fmt;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::friction::{Drive, simulate_friction};
use crate::io::{
    AtomicFile, events_csv, friction_header, friction_row, read_signal_csv, servo_csv,
};
use crate::ode::{OutputGrid, SolverSettings, SolverStats};
use crate::params::GmsParams;
use crate::servo::{
    Disturbance, ServoDesign, ServoScenario, ServoSummary, ServoTrace, Variant, servo_trace,
    summarize,
};
use crate::trajectory::{TrajectoryKind, TrajectorySpec};

/// `lmi friction`: the GMS model alone. Negative numbers are values, not flags
/// (`--spring -1` is a spring constant, refused by its range check).
#[derive(clap::Args, Clone, Debug)]
#[command(allow_negative_numbers = true)]
#[command(group(
    clap::ArgGroup::new("drive")
        .required(true)
        .args(["displacement", "velocity", "force", "spring"])
))]
pub struct FrictionArgs {
    /// GMS parameters (JSON: N, gamma, delta, C, fc, fs, b, theta_s, delta_s, m).
    #[arg(long, value_name = "P.json")]
    pub params: PathBuf,
    /// Impose x(t) from a `t,value` CSV (linear between samples).
    #[arg(long, value_name = "X.csv")]
    pub displacement: Option<PathBuf>,
    /// Impose v(t) from a `t,value` CSV (linear between samples), x(0) = 0.
    #[arg(long, value_name = "V.csv")]
    pub velocity: Option<PathBuf>,
    /// Apply F(t) from a `t,value` CSV to the mass, from rest.
    #[arg(long, value_name = "F.csv")]
    pub force: Option<PathBuf>,
    /// Stick-slip rig: spring stiffness K [N/m], m x'' = K (VP t - x) - Ff.
    #[arg(long, value_name = "K", requires = "pull_velocity")]
    pub spring: Option<f64>,
    /// Stick-slip rig: pulling velocity VP [m/s].
    #[arg(long = "pull-velocity", value_name = "VP", requires = "spring")]
    pub pull_velocity: Option<f64>,
    /// Simulated time [s].
    #[arg(long, value_name = "T")]
    pub duration: f64,
    /// Output CSV: t,x,v,F,z1..zN,mode1..modeN,Ff (uniform grid plus a row per switch).
    #[arg(long, value_name = "OUT.csv")]
    pub out: PathBuf,
    /// Switch events CSV: t,kind,element,x,v,F,Ff_before,Ff_after,z1..zN.
    #[arg(long, value_name = "EVENTS.csv")]
    pub events: Option<PathBuf>,
    /// Output grid step [s].
    #[arg(long, value_name = "DT", default_value_t = 1e-5)]
    pub dt: f64,
    /// Relative tolerance of the integrator (dimensionless).
    #[arg(long, value_name = "RTOL", default_value = "1e-10")]
    pub rtol: f64,
    /// Largest integrator step [s].
    #[arg(long, value_name = "H", default_value_t = 1e-2)]
    pub max_step: f64,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// What `lmi friction` did.
#[derive(Clone, Debug)]
pub struct FrictionReport {
    /// Rows written to OUT.csv.
    pub rows: u64,
    /// Recorded switches.
    pub events: usize,
    /// Integrator work.
    pub stats: SolverStats,
    /// Wall-clock time [s].
    pub wall_seconds: f64,
    /// Simulated time [s].
    pub duration: f64,
}

impl fmt::Display for FrictionReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "simulated {} s in {:.3} s: {} rows, {} switches, {} steps ({} rejected)",
            self.duration,
            self.wall_seconds,
            self.rows,
            self.events,
            self.stats.accepted,
            self.stats.rejected
        )
    }
}

fn settings(rtol: f64, max_step: f64) -> Result<SolverSettings> {
    let s = SolverSettings {
        rtol,
        max_step,
        ..SolverSettings::default()
    };
    s.validate()?;
    Ok(s)
}

/// A progress bar on stderr when it is a terminal; a no-op otherwise.
pub struct Progress {
    bar: Option<indicatif::ProgressBar>,
    total: f64,
}

impl Progress {
    /// A bar for `total` simulated seconds, labelled `what`.
    pub fn new(total: f64, what: &str, quiet: bool) -> Self {
        let bar = (!quiet && std::io::stderr().is_terminal()).then(|| {
            let b = indicatif::ProgressBar::with_draw_target(
                Some(1000),
                indicatif::ProgressDrawTarget::stderr(),
            );
            if let Ok(style) = indicatif::ProgressStyle::with_template(
                "{msg} [{bar:40}] {percent:>3}% ({elapsed}, eta {eta})",
            ) {
                b.set_style(style.progress_chars("=> "));
            }
            b.set_message(what.to_string());
            b
        });
        Progress { bar, total }
    }

    /// Reports the current simulated time.
    pub fn update(&self, t: f64) {
        if let Some(b) = &self.bar {
            let frac = if self.total > 0.0 {
                t / self.total
            } else {
                1.0
            };
            b.set_position((frac.clamp(0.0, 1.0) * 1000.0) as u64);
        }
    }

    /// Removes the bar.
    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

/// The most output samples (`duration / dt + 1`) one trajectory may have: 10⁷, about
/// 1 GB of CSV, and what the servo simulation keeps in memory per trace (a few
/// hundred MB). `--duration 1e300` used to run until the disk filled.
pub const MAX_OUTPUT_ROWS: f64 = 1e7;

/// `duration` is finite and >= 0, `dt` finite and > 0, and the output grid has at most
/// [`MAX_OUTPUT_ROWS`] samples.
fn check_grid(duration: f64, dt: f64) -> Result<()> {
    if !(duration >= 0.0 && duration.is_finite()) {
        return Err(Error::param(format!(
            "`--duration` must be non-negative, found {duration}"
        )));
    }
    if !(dt > 0.0 && dt.is_finite()) {
        return Err(Error::param(format!("`--dt` must be positive, found {dt}")));
    }
    let rows = duration / dt + 1.0;
    if rows > MAX_OUTPUT_ROWS {
        return Err(Error::param(format!(
            "`--duration {duration}` at `--dt {dt}` gives {rows:.3e} output samples, more than the limit of {MAX_OUTPUT_ROWS:e}: raise `--dt` or shorten `--duration`"
        )));
    }
    Ok(())
}

/// Runs `lmi friction`.
pub fn run_friction(args: &FrictionArgs) -> Result<FrictionReport> {
    let params = GmsParams::from_json_file(&args.params)?;
    check_grid(args.duration, args.dt)?;
    let drive = if let Some(p) = &args.displacement {
        Drive::Displacement(Box::new(read_signal_csv(p)?))
    } else if let Some(p) = &args.velocity {
        Drive::Velocity(Box::new(read_signal_csv(p)?))
    } else if let Some(p) = &args.force {
        Drive::Force(Box::new(read_signal_csv(p)?))
    } else if let (Some(k), Some(vp)) = (args.spring, args.pull_velocity) {
        Drive::Spring {
            stiffness: k,
            pull_velocity: vp,
        }
    } else {
        return Err(Error::param(
            "give one of --displacement, --velocity, --force, or --spring with --pull-velocity",
        ));
    };
    let settings = settings(args.rtol, args.max_step)?;
    let mut out = AtomicFile::create(&args.out)?;
    out.write_str(&friction_header(params.n))?;
    let mut rows = 0u64;
    let mut write_err: Option<Error> = None;
    let progress = Progress::new(args.duration, "friction", args.quiet);
    let start = std::time::Instant::now();
    let outcome = simulate_friction(
        &params,
        &drive,
        args.duration,
        &OutputGrid::Uniform { dt: args.dt },
        &settings,
        &mut |s| {
            if write_err.is_none() {
                match out.write_str(&friction_row(s)) {
                    Ok(()) => rows += 1,
                    Err(e) => write_err = Some(e),
                }
            }
        },
        &mut |t| progress.update(t),
    );
    progress.finish();
    let outcome = outcome?;
    if let Some(e) = write_err {
        return Err(e);
    }
    let events_file = match &args.events {
        Some(p) => {
            let mut f = AtomicFile::create(p)?;
            f.write_str(&events_csv(&outcome.events, params.n))?;
            Some(f)
        }
        None => None,
    };
    out.commit()?;
    if let Some(f) = events_file {
        f.commit()?;
    }
    Ok(FrictionReport {
        rows,
        events: outcome.events.len(),
        stats: outcome.stats,
        wall_seconds: start.elapsed().as_secs_f64(),
        duration: args.duration,
    })
}

/// Which references `lmi simulate` runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum TrajectoryChoice {
    /// x_d = A sin(2π f t).
    Sine,
    /// 0 → A → 0 each period, acceleration ±16 A f² (peak speed 4 A f).
    Quadratic,
    /// Both (the paper's Figs. 3 and 4).
    Both,
}

/// `lmi simulate`: the closed loop and its two baselines (negative numbers are values,
/// not flags). For each reference: the observer-based design, the uncompensated loop
/// and the loop fed the true velocity, each a CSV; a figure per reference; a summary.
#[derive(clap::Args, Clone, Debug)]
#[command(allow_negative_numbers = true)]
pub struct SimulateArgs {
    /// Standalone `gms-sim simulate` only: the servo design JSON {m, ks, kappa, ac, bc,
    /// cc, dc} (matrices as arrays of rows: 2x2, 2x2, (N+1)x2, (N+1)x2), or `pd` for the
    /// hand-derived PD design of `ServoDesign::hand_pd` (ks = 5, κ = 15, ω = 20).
    /// `lmi simulate SPEC` simulates the controller synthesized from the spec and
    /// refuses this flag (exit 2).
    #[arg(long, value_name = "D.json|pd")]
    pub design: Option<String>,
    /// Plant GMS parameters (JSON: N, gamma, delta, C, fc, fs arrays of N; b, theta_s,
    /// delta_s, m). Default: the paper's Section 5 mono-stage set; with `lmi simulate
    /// SPEC`, that set with the spec's own m, b, gamma and delta (one friction element;
    /// a spec with N > 1 needs this flag).
    #[arg(long, value_name = "P.json")]
    pub params: Option<PathBuf>,
    /// Reference trajectory x_d(t).
    #[arg(long, value_enum, default_value_t = TrajectoryChoice::Both)]
    pub trajectory: TrajectoryChoice,
    /// Amplitude A of the sine, stroke of the quadratic profile [m].
    #[arg(long, value_name = "A", default_value_t = 0.1)]
    pub amplitude: f64,
    /// Reference frequency f [Hz] (one period is 1/f).
    #[arg(long, value_name = "F", default_value_t = 0.5)]
    pub frequency: f64,
    /// Simulated time [s]. Default: five periods, 5/f (10 s at the default 0.5 Hz).
    #[arg(long, value_name = "T")]
    pub duration: Option<f64>,
    /// Step of the output grid of the CSVs and figures [s] (the integrator chooses its
    /// own steps and also stops at every switch); at most 1e7 samples per run.
    #[arg(long, value_name = "DT", default_value_t = 1e-3)]
    pub dt: f64,
    /// Output directory, required (created if missing). It receives
    /// {sine,quadratic}_{observer,uncompensated,true_velocity}.csv, {sine,quadratic}.png
    /// and .svg, and summary.csv; each file is written to a temporary and renamed at the
    /// end, so a failed or interrupted run leaves none.
    #[arg(long, visible_alias = "out", value_name = "DIR")]
    pub out_dir: PathBuf,
    /// Skip the PNG and SVG figures (CSVs and summary only).
    #[arg(long)]
    pub no_plots: bool,
    /// Constant part W0 of the friction disturbance ω_d(t) = W0 + W sin(2π FW t) [N].
    #[arg(long, value_name = "W0", default_value_t = 0.0)]
    pub disturbance_offset: f64,
    /// Amplitude W of the sinusoidal part of ω_d [N].
    #[arg(long, value_name = "W", default_value_t = 0.0)]
    pub disturbance_amplitude: f64,
    /// Frequency FW of the sinusoidal part of ω_d [Hz].
    #[arg(long, value_name = "FW", default_value_t = 0.0)]
    pub disturbance_frequency: f64,
    /// Relative tolerance of the integrator (Dormand-Prince 5(4), dimensionless).
    #[arg(long, value_name = "RTOL", default_value = "1e-10")]
    pub rtol: f64,
    /// Largest integrator step [s].
    #[arg(long, value_name = "H", default_value_t = 1e-2)]
    pub max_step: f64,
    /// No progress bar (one is drawn on stderr only when it is a terminal).
    #[arg(long)]
    pub quiet: bool,
}

/// What `lmi simulate` did: one summary per trajectory and variant.
#[derive(Clone, Debug)]
pub struct SimulateReport {
    /// (trajectory, summary), in run order.
    pub rows: Vec<(TrajectoryKind, ServoSummary)>,
    /// Files written.
    pub files: Vec<PathBuf>,
}

impl SimulateReport {
    /// The summary as an aligned text table.
    pub fn table(&self) -> String {
        let mut s = format!(
            "{:<10} {:<14} {:>12} {:>12} {:>12} {:>10} {:>12} {:>8}\n",
            "trajectory",
            "variant",
            "rms e_x [m]",
            "max e_x [m]",
            "bound [m]",
            "peak F [N]",
            "rms F~f [N]",
            "switches"
        );
        for (k, r) in &self.rows {
            s.push_str(&format!(
                "{:<10} {:<14} {:>12.4e} {:>12.4e} {:>12.4e} {:>10.4} {:>12.4e} {:>8}\n",
                k.name(),
                r.variant.name(),
                r.rms_last_period,
                r.max_last_period,
                r.ultimate_bound,
                r.peak_force,
                r.rms_friction_error,
                r.plant_switches
            ));
        }
        s
    }

    /// The summary as CSV.
    pub fn csv(&self) -> String {
        use crate::io::fmt_num;
        let mut s = String::from(
            "trajectory,variant,rms_ex_last_period,max_ex_last_period,ultimate_bound,peak_force,rms_friction_error,plant_switches\n",
        );
        for (k, r) in &self.rows {
            s.push_str(&format!(
                "{},{},{},{},{},{},{},{}\n",
                k.name(),
                r.variant.name(),
                fmt_num(r.rms_last_period, 6),
                fmt_num(r.max_last_period, 6),
                fmt_num(r.ultimate_bound, 6),
                fmt_num(r.peak_force, 6),
                fmt_num(r.rms_friction_error, 6),
                r.plant_switches
            ));
        }
        s
    }
}

impl fmt::Display for SimulateReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.table())
    }
}

/// Runs `lmi simulate`: for each trajectory, the three variants; then CSVs, figures and the
/// summary, all committed only when everything succeeded.
pub fn run_simulate(args: &SimulateArgs) -> Result<SimulateReport> {
    let params = match &args.params {
        Some(p) => GmsParams::from_json_file(p)?,
        None => GmsParams::paper_mono(),
    };
    let design = match args.design.as_deref() {
        Some("pd") => ServoDesign::hand_pd(params.m, 5.0, 15.0, 20.0, params.n),
        Some(path) => ServoDesign::from_json_file(Path::new(path))?,
        None => {
            return Err(Error::param(
                "no design: give `--design D.json|pd` (or simulate a spec with `lmi simulate SPEC`)",
            ));
        }
    };
    run_simulate_with(args, &design, &params)
}

/// [`run_simulate`] with the design and the plant's GMS parameters given (the design of
/// a solved spec, for `lmi simulate SPEC`); `args.design` and `args.params` are ignored.
pub fn run_simulate_with(
    args: &SimulateArgs,
    design: &ServoDesign,
    params: &GmsParams,
) -> Result<SimulateReport> {
    let design = design.clone();
    let params = params.clone();
    design.validate(params.n)?;
    let kinds: Vec<TrajectoryKind> = match args.trajectory {
        TrajectoryChoice::Sine => vec![TrajectoryKind::Sine],
        TrajectoryChoice::Quadratic => vec![TrajectoryKind::Quadratic],
        TrajectoryChoice::Both => vec![TrajectoryKind::Sine, TrajectoryKind::Quadratic],
    };
    if !(args.dt > 0.0 && args.dt.is_finite()) {
        return Err(Error::param(format!(
            "`--dt` must be positive, found {}",
            args.dt
        )));
    }
    let settings = settings(args.rtol, args.max_step)?;
    let disturbance = (args.disturbance_offset != 0.0 || args.disturbance_amplitude != 0.0)
        .then_some(Disturbance {
            offset: args.disturbance_offset,
            amplitude: args.disturbance_amplitude,
            frequency: args.disturbance_frequency,
        });
    std::fs::create_dir_all(&args.out_dir).map_err(|e| Error::io(&args.out_dir, e))?;
    let mut pending: Vec<AtomicFile> = Vec::new();
    let mut rows = Vec::new();
    for kind in kinds {
        let spec = TrajectorySpec {
            kind,
            amplitude: args.amplitude,
            frequency: args.frequency,
        };
        spec.validate()?;
        let duration = args.duration.unwrap_or(5.0 * spec.period());
        check_grid(duration, args.dt)?;
        let reference = spec.signal();
        let sc = ServoScenario {
            design: &design,
            params: &params,
            reference: reference.as_ref(),
            disturbance,
            duration,
        };
        let mut traces: Vec<(Variant, ServoTrace)> = Vec::new();
        for variant in Variant::ALL {
            let progress = Progress::new(
                duration,
                &format!("{} {}", kind.name(), variant.name()),
                args.quiet,
            );
            let res = servo_trace(
                &sc,
                variant,
                &OutputGrid::Uniform { dt: args.dt },
                &settings,
                &mut |t| progress.update(t),
            );
            progress.finish();
            let (tr, out) = res?;
            rows.push((kind, summarize(&tr, &out, variant, spec.period())));
            let mut f = AtomicFile::create(&args.out_dir.join(format!(
                "{}_{}.csv",
                kind.name(),
                variant.name()
            )))?;
            f.write_str(&servo_csv(&tr))?;
            pending.push(f);
            traces.push((variant, tr));
        }
        if !args.no_plots {
            let png = AtomicFile::reserve(&args.out_dir.join(format!("{}.png", kind.name())))?;
            let svg = AtomicFile::reserve(&args.out_dir.join(format!("{}.svg", kind.name())))?;
            let refs: Vec<(Variant, &ServoTrace)> = traces.iter().map(|(v, t)| (*v, t)).collect();
            let title = format!(
                "{} reference, A = {} m, f = {} Hz",
                kind.name(),
                args.amplitude,
                args.frequency
            );
            crate::plot::servo_figure(png.temp_path(), svg.temp_path(), &title, &refs)?;
            pending.push(png);
            pending.push(svg);
        }
    }
    let mut report = SimulateReport {
        rows,
        files: Vec::new(),
    };
    let summary_path = args.out_dir.join("summary.csv");
    let mut f = AtomicFile::create(&summary_path)?;
    f.write_str(&report.csv())?;
    pending.push(f);
    for f in pending {
        let dest = f.destination().to_path_buf();
        f.commit()?;
        report.files.push(dest);
    }
    Ok(report)
}
