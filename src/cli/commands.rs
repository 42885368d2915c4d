//! The commands of `metro_ride`: modes, frf, rms, psd, sweep, study, advise (replay and validate
//! have their own files). Each parses
//! nothing itself (clap did), calls the library, and formats: tables for people, JSON/CSV for
//! programs.

use super::args::{
    Cli, Command, Common, DataFormat, ModelChoice, ObjectiveArg, ReportFormat, Speed, TableFormat,
};
use crate::advice::{advise, AdviceError, AdviceSettings};
use crate::evaluate::{EvaluateError, Evaluator, OperatingPoint, RideReport};
use crate::model::{car_floor_point, dof_output, Dof, DofVector, Side, Wheel, N_WHEEL};
use crate::params::{Config, ConfigError};
use crate::plot::{line_plot, Figure, Markers, PlotError, Series};
use crate::response::Output;
use crate::study_report::ReportError;
use crate::study::{Objective, StudyError, StudySettings};
use num_complex::Complex64;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// km/h per m/s: speeds cross the human edge only here.
const KMH_PER_M_PER_S: f64 = 3.6;

#[derive(Debug, thiserror::Error)]
pub enum CliError {
    #[error(transparent)]
    Config(#[from] ConfigError),
    #[error(transparent)]
    Evaluate(#[from] EvaluateError),
    #[error(transparent)]
    Plot(#[from] PlotError),
    #[error("{0}")]
    Usage(String),
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot format output: {0}")]
    Json(#[from] serde_json::Error),
    #[error(transparent)]
    Study(#[from] StudyError),
    #[error(transparent)]
    Report(#[from] ReportError),
    #[error(transparent)]
    Advice(#[from] AdviceError),
    #[error(transparent)]
    Validate(#[from] Box<crate::validate::ValidateError>),
    #[error(transparent)]
    Replay(#[from] crate::replay::ReplayError),
    #[error(transparent)]
    Bag(#[from] crate::bag::BagError),
    /// `replay --check` found deviations (already printed).
    #[error("{0}")]
    CheckFailed(String),
}

impl CliError {
    /// The exit status `metro_ride` ends with: 1 when `replay --check` found deviations (as
    /// `--help` says), 2 for every other error (bad arguments, files, models).
    pub fn exit_code(&self) -> u8 {
        match self {
            CliError::CheckFailed(_) => 1,
            _ => 2,
        }
    }
}

fn usage(message: impl Into<String>) -> CliError {
    CliError::Usage(message.into())
}

/// Runs one parsed command line.
pub fn run(cli: Cli) -> Result<(), CliError> {
    match cli.command {
        Command::Modes { common, format } => modes(&common, format),
        Command::Replay {
            bag,
            config,
            out,
            check,
            tolerance,
            speedup,
            as_fast_as_possible: _,
            speed_topic,
            load_topic,
            model,
        } => super::replay::run(super::replay::ReplayArgs {
            bag,
            config,
            out,
            check,
            tolerance,
            speedup,
            speed_topic,
            load_topic,
            model,
        }),
        Command::Frf {
            common,
            dof,
            point,
            input,
            from,
            to,
            step,
            format,
            plot,
        } => {
            let outputs = frf_outputs(&dof, &point)?;
            let request = FrfRequest {
                from,
                to,
                step,
                input: parse_input(&input)?,
            };
            frf(&common, &outputs, &request, format, plot.as_deref())
        }
        Command::Rms {
            common,
            speed,
            format,
        } => rms(&common, &speed, format),
        Command::Psd {
            common,
            speed,
            csv,
            plot,
        } => psd(&common, &speed, csv.as_deref(), plot.as_deref()),
        Command::Sweep {
            common,
            speed_kmh,
            plot,
            csv,
        } => sweep(&common, &speed_kmh, plot.as_deref(), csv.as_deref()),
        Command::Study {
            config,
            out,
            objective,
            max_evaluations,
            model,
        } => study(config.as_deref(), model, &out, objective, max_evaluations),
        Command::Validate { config, out } => super::validate::run(config.as_deref(), &out),
        Command::Advise {
            common,
            from_kmh,
            to_kmh,
            step_kmh,
            speed_kmh,
            margin,
            harmonics,
            tolerance,
            format,
        } => {
            let settings = AdviceSettings {
                from_m_per_s: from_kmh / KMH_PER_M_PER_S,
                to_m_per_s: to_kmh / KMH_PER_M_PER_S,
                step_m_per_s: step_kmh / KMH_PER_M_PER_S,
                band_tolerance: tolerance,
                resonance_margin: margin,
                harmonics,
                ..AdviceSettings::default()
            };
            advise_command(&common, &settings, speed_kmh, format)
        }
    }
}

/// The configuration named by `--config`, or the built-in MR-73 one.
pub fn load_config(path: Option<&Path>) -> Result<Config, CliError> {
    Ok(match path {
        Some(p) => Config::load(p)?,
        None => Config::mr73(),
    })
}

fn evaluator(common: &Common) -> Result<Evaluator, CliError> {
    let config = common.model.apply(load_config(common.config.as_deref())?);
    Ok(Evaluator::new(config)?)
}

fn speed_m_per_s(speed: &Speed) -> Result<f64, CliError> {
    match (speed.speed_kmh, speed.speed_m_per_s) {
        (Some(kmh), None) => Ok(kmh / KMH_PER_M_PER_S),
        (None, Some(v)) => Ok(v),
        _ => Err(usage("give the speed with --speed-kmh or --speed-m-per-s")),
    }
}

fn write_file(path: &Path, text: &str) -> Result<(), CliError> {
    std::fs::write(path, text).map_err(|source| CliError::Io {
        path: path.to_path_buf(),
        source,
    })
}

fn print(text: &str) {
    // A closed pipe (e.g. `| head`) is not an error worth a message.
    let _ = std::io::stdout().write_all(text.as_bytes());
}

// ---------------------------------------------------------------- modes

fn modes(common: &Common, format: TableFormat) -> Result<(), CliError> {
    let mut e = evaluator(common)?;
    let response = e.response_model(common.load)?;
    let modal = &response.modal;
    let thesis = modal.thesis_matches();
    let rows: Vec<serde_json::Value> = modal
        .modes
        .iter()
        .zip(&thesis)
        .enumerate()
        .map(|(i, (m, t))| {
            serde_json::json!({
                "mode": i + 1,
                "natural_frequency_hz": m.natural_frequency_hz,
                "damped_frequency_hz": m.damped_frequency_hz,
                "damping_ratio": m.damping_ratio,
                "family": m.family,
                "label": m.label,
                "thesis": t,
                "difference_percent": t.map(|t| 100.0 * (m.natural_frequency_hz / t.natural_frequency_hz - 1.0)),
            })
        })
        .collect();
    let text = match format {
        TableFormat::Json => {
            serde_json::to_string_pretty(&serde_json::json!({
            "load_fraction": common.load, "modes": rows }))?
                + "\n"
        }
        TableFormat::Csv => modes_csv(modal, &thesis),
        TableFormat::Table => modes_table(modal, &thesis, common.load),
    };
    print(&text);
    Ok(())
}

fn modes_table(
    modal: &crate::modal::ModalModel,
    thesis: &[Option<crate::modal::ThesisMode>],
    load: f64,
) -> String {
    let mut out = format!(
        "Modes of the MR-73 model at load {load:.2} (frequencies in Hz; thesis = Table 4.3)\n\
         {:>3} {:>8} {:>8} {:>7}  {:<62} {:>8} {:>7} {:>7}\n",
        "#", "f_n", "f_d", "zeta", "mode", "thesis", "diff%", "zeta_th"
    );
    for (i, (m, t)) in modal.modes.iter().zip(thesis).enumerate() {
        let (tf, diff, tz) = match t {
            Some(t) => (
                format!("{:.2}", t.natural_frequency_hz),
                format!(
                    "{:+.1}",
                    100.0 * (m.natural_frequency_hz / t.natural_frequency_hz - 1.0)
                ),
                format!("{:.2}", t.damping_ratio),
            ),
            None => ("-".into(), "-".into(), "-".into()),
        };
        let _ = writeln!(
            out,
            "{:>3} {:>8.3} {:>8.3} {:>7.4}  {:<62} {:>8} {:>7} {:>7}",
            i + 1,
            m.natural_frequency_hz,
            m.damped_frequency_hz,
            m.damping_ratio,
            m.label,
            tf,
            diff,
            tz
        );
    }
    out
}

fn modes_csv(
    modal: &crate::modal::ModalModel,
    thesis: &[Option<crate::modal::ThesisMode>],
) -> String {
    let mut out = String::from(
        "mode,natural_frequency_hz,damped_frequency_hz,damping_ratio,label,thesis_natural_frequency_hz,difference_percent\n",
    );
    for (i, (m, t)) in modal.modes.iter().zip(thesis).enumerate() {
        let (tf, diff) = t.map_or((String::new(), String::new()), |t| {
            (
                t.natural_frequency_hz.to_string(),
                (100.0 * (m.natural_frequency_hz / t.natural_frequency_hz - 1.0)).to_string(),
            )
        });
        let _ = writeln!(
            out,
            "{},{},{},{},\"{}\",{},{}",
            i + 1,
            m.natural_frequency_hz,
            m.damped_frequency_hz,
            m.damping_ratio,
            m.label,
            tf,
            diff
        );
    }
    out
}

// ---------------------------------------------------------------- frf

/// A named displacement output.
struct NamedOutput {
    name: String,
    vector: DofVector,
}

fn frf_outputs(dofs: &[String], points: &[String]) -> Result<Vec<NamedOutput>, CliError> {
    let mut out = Vec::new();
    for name in dofs.iter().filter(|s| !s.trim().is_empty()) {
        let dof = Dof::from_symbol(name).ok_or_else(|| {
            usage(format!(
                "--dof: unknown DOF `{name}` (known: {})",
                Dof::all().map(|d| d.symbol()).join(", ")
            ))
        })?;
        out.push(NamedOutput {
            name: dof.symbol(),
            vector: dof_output(dof),
        });
    }
    for p in points {
        let xy: Vec<f64> = p
            .split(',')
            .map(|v| v.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| usage(format!("--point: `{p}` is not X,Y in metres")))?;
        match xy[..] {
            [x, y] => {
                let on_floor = |field: &str, v: f64, range: crate::limits::Range| {
                    range.check(field, v).map_err(|e| usage(e.to_string()))
                };
                on_floor("--point X", x, crate::limits::FLOOR_X_M)?;
                on_floor("--point Y", y, crate::limits::FLOOR_Y_M)?;
                out.push(NamedOutput {
                    name: format!("floor({x},{y})"),
                    vector: car_floor_point(x, y),
                })
            }
            _ => return Err(usage(format!("--point: `{p}` is not X,Y in metres"))),
        }
    }
    if out.is_empty() {
        return Err(usage("--dof / --point: nothing to compute"));
    }
    Ok(out)
}

struct FrfRequest {
    from: f64,
    to: f64,
    step: f64,
    input: [f64; N_WHEEL],
}

/// The road input vector: identical, roll, or one wheel.
fn parse_input(text: &str) -> Result<[f64; N_WHEEL], CliError> {
    let mut u = [0.0; N_WHEEL];
    match text {
        "identical" => u = [1.0; N_WHEEL],
        "roll" => {
            for w in Wheel::all() {
                u[w.index()] = if w.side == Side::Left { 1.0 } else { -1.0 };
            }
        }
        other => {
            let w = Wheel::all()
                .into_iter()
                .find(|w| {
                    w.to_string()
                        .replace(' ', "")
                        .eq_ignore_ascii_case(&other.replace('_', ""))
                })
                .ok_or_else(|| {
                    usage(format!(
                        "--input: `{other}` is not identical, roll or a wheel like axle1_left"
                    ))
                })?;
            u[w.index()] = 1.0;
        }
    }
    Ok(u)
}

fn frequencies(from: f64, to: f64, step: f64) -> Result<Vec<f64>, CliError> {
    if !(from > 0.0 && to > from && step > 0.0 && from.is_finite() && to.is_finite()) {
        return Err(usage(format!(
            "--from/--to/--step: need 0 < from < to and step > 0, got {from}, {to}, {step}"
        )));
    }
    let range = crate::limits::FRF_FREQUENCY_HZ;
    for (field, v) in [("--from", from), ("--to", to)] {
        range.check(field, v).map_err(|e| usage(e.to_string()))?;
    }
    let points = (to - from) / step + 1.0;
    let max = crate::limits::MAX_FRF_POINTS;
    if points > max as f64 {
        return Err(usage(format!(
            "--step {step}: {points:.0} frequencies from {from} to {to} Hz; at most {max}"
        )));
    }
    let n = ((to - from) / step).round() as usize + 1;
    Ok((0..n)
        .map(|i| from + i as f64 * step)
        .filter(|f| *f <= to + 1e-9)
        .collect())
}

fn frf(
    common: &Common,
    outputs: &[NamedOutput],
    request: &FrfRequest,
    format: DataFormat,
    plot: Option<&Path>,
) -> Result<(), CliError> {
    let freqs = frequencies(request.from, request.to, request.step)?;
    let mut e = evaluator(common)?;
    let modal = &e.response_model(common.load)?.modal;
    let magnitudes: Vec<Vec<f64>> = outputs
        .iter()
        .map(|o| {
            let out = modal.output(&o.vector);
            freqs
                .iter()
                .map(|&f| {
                    let h = modal.road_frf(&out, f);
                    (0..N_WHEEL)
                        .map(|j| h[j] * request.input[j])
                        .sum::<Complex64>()
                        .norm()
                })
                .collect()
        })
        .collect();
    let names: Vec<&str> = outputs.iter().map(|o| o.name.as_str()).collect();
    print(&match format {
        DataFormat::Csv => columns_csv("freq_hz", &freqs, &names, &magnitudes),
        DataFormat::Json => {
            serde_json::to_string(&serde_json::json!({
                "load_fraction": common.load,
                "unit": "m/m for displacements, rad/m for angles",
                "freq_hz": freqs,
                "magnitude": names.iter().zip(&magnitudes).map(|(n, m)| (n.to_string(), m)).collect::<std::collections::BTreeMap<_, _>>(),
            }))? + "\n"
        }
    });
    if let Some(path) = plot {
        let series: Vec<Series<'_>> = names
            .iter()
            .zip(&magnitudes)
            .map(|(n, m)| Series {
                name: format!("|{n}/z_o|"),
                x: &freqs,
                y: m,
            })
            .collect();
        let figure = Figure {
            title: "Transmissibility to road input (MR-73 model)",
            x_label: "frequency (Hz)",
            y_label: "|H| (m/m; rad/m for angles)",
            log_x: true,
            log_y: true,
        };
        line_plot(path, &figure, &series, &[])?;
    }
    Ok(())
}

fn columns_csv(x_name: &str, x: &[f64], names: &[&str], columns: &[Vec<f64>]) -> String {
    let mut out = format!("{x_name},{}\n", names.join(","));
    for (i, xi) in x.iter().enumerate() {
        out.push_str(&xi.to_string());
        for c in columns {
            out.push(',');
            out.push_str(&c[i].to_string());
        }
        out.push('\n');
    }
    out
}

// ---------------------------------------------------------------- rms

fn operating_point(common: &Common, speed: &Speed) -> Result<OperatingPoint, CliError> {
    Ok(OperatingPoint {
        speed_m_per_s: speed_m_per_s(speed)?,
        load_fraction: common.load,
    })
}

fn rms(common: &Common, speed: &Speed, format: ReportFormat) -> Result<(), CliError> {
    let mut e = evaluator(common)?;
    let report = e.evaluate(operating_point(common, speed)?)?;
    print(&match format {
        ReportFormat::Json => serde_json::to_string_pretty(&report)? + "\n",
        ReportFormat::Table => report_table(&report),
    });
    Ok(())
}

/// The report as a table for people.
pub fn report_table(r: &RideReport) -> String {
    let op = r.operating_point;
    let mut out = format!(
        "Operating point: {:.1} km/h ({:.3} m/s), load {:.2}, wheel frequency {:.2} Hz\n",
        op.speed_m_per_s * KMH_PER_M_PER_S,
        op.speed_m_per_s,
        op.load_fraction,
        r.wheel_frequency_hz
    );
    let _ = writeln!(
        out,
        "{:<28} {:>10} {:>10} {:>10} {:>12}",
        "rms (0.5-20 Hz; band 4-8 Hz)", "track", "wheel", "total", "worst case"
    );
    for (axis, unit, m) in [
        ("vertical", "m/s²", &r.vertical),
        ("roll", "rad/s²", &r.roll),
        ("pitch", "rad/s²", &r.pitch),
    ] {
        for (kind, p) in [
            ("overall", &m.overall),
            ("weighted", &m.weighted),
            ("band", &m.band),
        ] {
            let _ = writeln!(
                out,
                "{:<28} {:>10.4} {:>10.4} {:>10.4} {:>12.4}",
                format!("{axis} {kind} ({unit})"),
                p.track,
                p.wheel,
                p.total,
                p.total_worst_case
            );
        }
    }
    let _ = writeln!(
        out,
        "point vibration total value: {:.4} m/s²",
        r.point_vibration_total_value_m_per_s2
    );
    let labels: Vec<&str> = r.comfort.overlapping.iter().map(|c| c.label()).collect();
    let _ = writeln!(
        out,
        "comfort (ISO 2631-1 Annex C): {} (ranges: {})",
        r.comfort.class.label(),
        labels.join(", ")
    );
    let _ = writeln!(
        out,
        "worst case over all wheel angles: {:.4} m/s², {}",
        r.point_vibration_total_value_worst_case_m_per_s2,
        r.worst_case_comfort.class.label()
    );
    if let Some(m) = &r.nearest_mode {
        let _ = writeln!(
            out,
            "nearest mode to f_w: {} at {:.2} Hz (ζ {:.3})",
            m.label, m.natural_frequency_hz, m.damping_ratio
        );
    }
    out
}

// ---------------------------------------------------------------- psd

fn psd(
    common: &Common,
    speed: &Speed,
    csv: Option<&Path>,
    plot: Option<&Path>,
) -> Result<(), CliError> {
    let mut e = evaluator(common)?;
    let op = operating_point(common, speed)?;
    let spectra = e.spectra(op)?;
    let names: Vec<&str> = Output::ALL.iter().map(|o| o.name()).collect();
    if let Some(path) = csv {
        write_file(
            path,
            &columns_csv("freq_hz", &spectra.grid_hz, &names, &spectra.track_psd),
        )?;
        let mut lines = String::from("output,freq_hz,amplitude,mean_square\n");
        for o in Output::ALL {
            for l in &spectra.wheel_lines[o.index()] {
                let _ = writeln!(
                    lines,
                    "{},{},{},{}",
                    o.name(),
                    l.freq_hz,
                    l.amplitude,
                    0.5 * l.amplitude * l.amplitude
                );
            }
        }
        write_file(&lines_path(path), &lines)?;
    }
    let mut summary = format!(
        "PSD of the track response on {} frequencies, {:.1} km/h, load {:.2}\nwheel lines (peak acceleration):\n",
        spectra.grid_hz.len(), op.speed_m_per_s * KMH_PER_M_PER_S, op.load_fraction
    );
    for (i, l) in spectra.wheel_lines[Output::OperatorVertical.index()]
        .iter()
        .enumerate()
    {
        let _ = writeln!(
            summary,
            "  k={} {:.3} Hz: operator vertical {:.4} m/s²",
            i + 1,
            l.freq_hz,
            l.amplitude
        );
    }
    print(&summary);
    if let Some(path) = plot {
        psd_plot(path, &spectra)?;
    }
    Ok(())
}

fn lines_path(csv: &Path) -> PathBuf {
    let stem = csv
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    csv.with_file_name(format!("{stem}_lines.csv"))
}

fn psd_plot(path: &Path, spectra: &crate::response::Spectra) -> Result<(), CliError> {
    let vertical = [Output::OperatorVertical, Output::CarVertical];
    let series: Vec<Series<'_>> = vertical
        .iter()
        .map(|o| Series {
            name: format!("{} (track, PSD)", o.name()),
            x: &spectra.grid_hz,
            y: &spectra.track_psd[o.index()],
        })
        .collect();
    let markers = vec![Markers {
        name: "operator wheel lines (mean square, (m/s²)²)".into(),
        points: spectra.wheel_lines[Output::OperatorVertical.index()]
            .iter()
            .map(|l| (l.freq_hz, 0.5 * l.amplitude * l.amplitude))
            .collect(),
    }];
    let figure = Figure {
        title: "Vertical acceleration at the operator point",
        x_label: "frequency (Hz)",
        y_label: "PSD ((m/s²)²/Hz); lines: mean square ((m/s²)²)",
        log_x: true,
        log_y: true,
    };
    Ok(line_plot(path, &figure, &series, &markers)?)
}

// ---------------------------------------------------------------- sweep

fn parse_range(text: &str) -> Result<Vec<f64>, CliError> {
    let parts: Vec<f64> = text
        .split(':')
        .map(|p| p.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| usage(format!("--speed-kmh: `{text}` is not FROM:TO:STEP in km/h")))?;
    match parts[..] {
        [from, to, step]
            if from >= 0.0 && to >= from && step > 0.0 && (to - from) / step <= 100_000.0 =>
        {
            let n = ((to - from) / step + 1e-9).floor() as usize + 1;
            Ok((0..n).map(|i| from + i as f64 * step).collect())
        }
        _ => Err(usage(format!(
            "--speed-kmh: `{text}` needs 0 <= FROM <= TO and STEP > 0"
        ))),
    }
}

/// Speeds (km/h) at which harmonic k of the wheel frequency meets a mode below 20 Hz.
fn mode_crossings(
    e: &mut Evaluator,
    load: f64,
    speeds: &[f64],
) -> Result<Vec<(f64, usize, String, f64)>, CliError> {
    let radius = e.config().vehicle.tyre.radius_m;
    let top = e.config().analysis.band_high_hz;
    let (lo, hi) = (
        speeds.first().copied().unwrap_or(0.0),
        speeds.last().copied().unwrap_or(0.0),
    );
    let mut out = Vec::new();
    for m in e
        .modes(load)?
        .iter()
        .filter(|m| m.natural_frequency_hz <= top)
    {
        for k in 1..=3usize {
            let v_kmh = 2.0 * std::f64::consts::PI * radius * m.natural_frequency_hz / k as f64
                * KMH_PER_M_PER_S;
            if (lo..=hi).contains(&v_kmh) {
                out.push((v_kmh, k, m.label.clone(), m.natural_frequency_hz));
            }
        }
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(out)
}

/// A column of the sweep table: its name and the value it takes from a report.
type SweepColumn = (&'static str, fn(&RideReport) -> f64);

fn sweep(
    common: &Common,
    range: &str,
    plot: Option<&Path>,
    csv: Option<&Path>,
) -> Result<(), CliError> {
    let speeds = parse_range(range)?;
    let mut e = evaluator(common)?;
    let reports: Vec<RideReport> = speeds
        .iter()
        .map(|kmh| {
            e.evaluate(OperatingPoint {
                speed_m_per_s: kmh / KMH_PER_M_PER_S,
                load_fraction: common.load,
            })
        })
        .collect::<Result<_, _>>()?;
    let columns: [SweepColumn; 10] = [
        ("wheel_frequency_hz", |r| r.wheel_frequency_hz),
        ("vertical_weighted_total", |r| r.vertical.weighted.total),
        ("vertical_weighted_track", |r| r.vertical.weighted.track),
        ("vertical_weighted_wheel", |r| r.vertical.weighted.wheel),
        ("vertical_overall_total", |r| r.vertical.overall.total),
        ("vertical_band_total", |r| r.vertical.band.total),
        ("roll_weighted_total", |r| r.roll.weighted.total),
        ("pitch_weighted_total", |r| r.pitch.weighted.total),
        ("point_vibration_total_value", |r| {
            r.point_vibration_total_value_m_per_s2
        }),
        ("comfort_class", |r| f64::from(r.comfort.class.code())),
    ];
    let names: Vec<&str> = columns.iter().map(|c| c.0).collect();
    let values: Vec<Vec<f64>> = columns
        .iter()
        .map(|c| reports.iter().map(c.1).collect())
        .collect();
    let table = columns_csv("speed_kmh", &speeds, &names, &values);
    let crossings = mode_crossings(&mut e, common.load, &speeds)?;
    match csv {
        Some(path) => write_file(path, &table)?,
        None => print(&table),
    }
    let mut text = String::from("# wheel harmonic k·f_w meets a mode at:\n");
    for (v, k, label, f) in &crossings {
        let _ = writeln!(text, "#   {v:6.1} km/h: k={k} at {f:.2} Hz, {label}");
    }
    print(&text);
    if let Some(path) = plot {
        sweep_plot(path, &speeds, &values, &crossings)?;
    }
    Ok(())
}

fn sweep_plot(
    path: &Path,
    speeds: &[f64],
    values: &[Vec<f64>],
    crossings: &[(f64, usize, String, f64)],
) -> Result<(), CliError> {
    let series = vec![
        Series {
            name: "vertical weighted (Wk), total".into(),
            x: speeds,
            y: &values[1],
        },
        Series {
            name: "vertical weighted, track part".into(),
            x: speeds,
            y: &values[2],
        },
        Series {
            name: "vertical weighted, wheel part".into(),
            x: speeds,
            y: &values[3],
        },
        Series {
            name: "point vibration total value".into(),
            x: speeds,
            y: &values[8],
        },
    ];
    let interp = |v: f64| {
        let i = speeds
            .partition_point(|&s| s < v)
            .clamp(1, speeds.len().max(2) - 1);
        if speeds.len() < 2 {
            return values[1].first().copied().unwrap_or(0.0);
        }
        let t = (v - speeds[i - 1]) / (speeds[i] - speeds[i - 1]);
        values[1][i - 1] + t * (values[1][i] - values[1][i - 1])
    };
    let markers = vec![Markers {
        name: "k·f_w meets a mode below 20 Hz".into(),
        points: crossings.iter().map(|c| (c.0, interp(c.0))).collect(),
    }];
    let figure = Figure {
        title: "Weighted rms at the operator point against speed",
        x_label: "speed (km/h)",
        y_label: "weighted rms acceleration (m/s²)",
        log_x: false,
        log_y: false,
    };
    Ok(line_plot(path, &figure, &series, &markers)?)
}

// ---------------------------------------------------------------- study

fn study(
    config: Option<&Path>,
    model: ModelChoice,
    out: &Path,
    objective: ObjectiveArg,
    max_evaluations: usize,
) -> Result<(), CliError> {
    use std::io::IsTerminal;
    crate::limits::STUDY_EVALUATIONS
        .check("--max-evaluations", max_evaluations as f64)
        .map_err(|e| usage(e.to_string()))?;
    let nominal = model.apply(load_config(config)?);
    let mut settings = StudySettings {
        objective: match objective {
            ObjectiveArg::WeightedSum => Objective::WeightedSum,
            ObjectiveArg::PointVibrationTotalValue => Objective::PointVibrationTotalValue,
            ObjectiveArg::WeightedVertical => Objective::WeightedVertical,
        },
        ..StudySettings::default()
    };
    settings.optimiser.max_evaluations = max_evaluations;
    let bar = if std::io::stderr().is_terminal() {
        let bar = indicatif::ProgressBar::new(0);
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "{msg:<18} [{bar:30}] {pos}/{len} evaluations ({elapsed})",
        ) {
            bar.set_style(style.progress_chars("=> "));
        }
        bar
    } else {
        indicatif::ProgressBar::hidden()
    };
    let start = std::time::Instant::now();
    let result = crate::study::run(&nominal, &settings, &bar)?;
    bar.finish_and_clear();
    let files = crate::study_report::write_all(&result, out)?;
    let total = start.elapsed().as_secs_f64();
    let mut text = format!(
        "Parametric study: {} cases, {} evaluations, {:.2} s computing, {:.2} s with the outputs ({} threads)\n",
        result.cases.len(),
        result.timing.evaluations,
        result.timing.total_s,
        total,
        result.timing.threads
    );
    let _ = writeln!(text, "objective: {}", result.objective_description);
    for (name, o) in [
        ("nominal", None),
        ("discrete optimum", Some(&result.discrete)),
        ("continuous optimum", Some(&result.continuous)),
    ] {
        let (j, red, stable) = match o {
            None => (result.nominal_objective, 0.0, true),
            Some(o) => (o.objective, o.objective_reduction_percent, o.stable),
        };
        let _ = writeln!(
            text,
            "  {name:<20} J = {j:.4} m/s² ({red:+.1} % below nominal){}",
            if stable { "" } else { "  UNSTABLE" }
        );
    }
    let _ = writeln!(text, "wrote {} files into {}", files.len(), out.display());
    print(&text);
    Ok(())
}

// ---------------------------------------------------------------- advise

fn advise_command(
    common: &Common,
    settings: &AdviceSettings,
    speed_kmh: Option<f64>,
    format: ReportFormat,
) -> Result<(), CliError> {
    let mut e = evaluator(common)?;
    let mut advice = advise(&mut e, common.load, settings)?;
    if let Some(kmh) = speed_kmh {
        advice.now = Some(advice.at_speed(&mut e, kmh / KMH_PER_M_PER_S)?);
    }
    if format == ReportFormat::Json {
        print(&(serde_json::to_string_pretty(&advice)? + "\n"));
        return Ok(());
    }
    let k = KMH_PER_M_PER_S;
    let s = &advice.settings;
    let mut out = format!(
        "Speed advice at load {:.2} (range {:.1}-{:.1} km/h, step {:.2} km/h)\n",
        advice.load_fraction,
        s.from_m_per_s * k,
        s.to_m_per_s * k,
        s.step_m_per_s * k
    );
    let _ = writeln!(
        out,
        "recommended band: {:.1}-{:.1} km/h{}",
        advice.band_min_m_per_s * k,
        advice.band_max_m_per_s * k,
        if advice.warning_free {
            ""
        } else {
            " (every speed in the range warns: lowest rms shown)"
        }
    );
    let _ = writeln!(
        out,
        "  predicted weighted vertical rms: {:.3} m/s² at {:.1} km/h, at most {:.3} m/s² in the band (within {:.0} % of the lowest)",
        advice.best.weighted_vertical_rms,
        advice.best.speed_m_per_s * k,
        advice.band_max_rms,
        100.0 * s.band_tolerance
    );
    if let Some(now) = &advice.now {
        let _ = writeln!(
            out,
            "now: {:.1} km/h, f_w {:.2} Hz: {:.3} m/s² ({} the band)",
            now.speed_m_per_s * k,
            now.wheel_frequency_hz,
            now.weighted_vertical_rms,
            if now.in_band { "inside" } else { "outside" }
        );
        match &now.resonance {
            Some(r) => {
                let _ = writeln!(
                    out,
                    "  RESONANCE WARNING: {}·f_w = {:.2} Hz is {:+.1} % from mode {} ({}) at {:.2} Hz, ζ {:.3}",
                    r.harmonic,
                    r.excitation_hz,
                    100.0 * r.detuning,
                    r.mode,
                    r.label,
                    r.natural_frequency_hz,
                    r.damping_ratio
                );
            }
            None => out.push_str("  no resonance warning\n"),
        }
    }
    let _ = writeln!(
        out,
        "speeds where k·f_w meets a lightly damped mode (ζ ≤ {}, f_n ≤ {} Hz; warning within ±{:.0} %):",
        s.max_damping_ratio,
        s.max_mode_hz,
        100.0 * s.resonance_margin
    );
    if advice.resonance_speeds.is_empty() {
        out.push_str("  none in the range\n");
    }
    for r in &advice.resonance_speeds {
        let _ = writeln!(
            out,
            "  {:6.1} km/h  k={}  mode {:>2} {} at {:.2} Hz (ζ {:.3})",
            r.speed_m_per_s * k,
            r.harmonic,
            r.mode,
            r.label,
            r.natural_frequency_hz,
            r.damping_ratio
        );
    }
    print(&out);
    Ok(())
}
