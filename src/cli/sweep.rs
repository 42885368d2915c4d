//! `metro_ride sweep`: the ride metrics against speed (a CSV table on stdout or in a file), the
//! speeds where a wheel harmonic meets a mode, and optionally the weighted rms against speed as
//! an SVG figure. Speeds are km/h here, as typed and as read; each is evaluated in m/s.

use std::fmt::Write as _;
use std::path::Path;

use super::args::Common;
use super::{evaluator, print, usage, write_file, CliError};
use crate::evaluate::{Evaluator, OperatingPoint, RideReport};
use crate::plot::{line_plot, Figure, Markers, Series};
use crate::units::KMH_PER_M_PER_S;

/// One row of the sweep table: the metrics at one speed.
struct SweepRow {
    speed_kmh: f64,
    wheel_frequency_hz: f64,
    vertical_weighted_total_m_per_s2: f64,
    vertical_weighted_track_m_per_s2: f64,
    vertical_weighted_wheel_m_per_s2: f64,
    vertical_overall_total_m_per_s2: f64,
    vertical_band_total_m_per_s2: f64,
    roll_weighted_total_rad_per_s2: f64,
    pitch_weighted_total_rad_per_s2: f64,
    point_vibration_total_value_m_per_s2: f64,
    /// The ISO 2631-1 Annex C class as its code (0 = not uncomfortable).
    comfort_class: u8,
}

impl SweepRow {
    /// The table's header: one column per field, in field order (programs read these names).
    const HEADER: &'static str = "speed_kmh,wheel_frequency_hz,vertical_weighted_total,\
        vertical_weighted_track,vertical_weighted_wheel,vertical_overall_total,\
        vertical_band_total,roll_weighted_total,pitch_weighted_total,\
        point_vibration_total_value,comfort_class";

    fn new(speed_kmh: f64, r: &RideReport) -> SweepRow {
        SweepRow {
            speed_kmh,
            wheel_frequency_hz: r.wheel_frequency_hz,
            vertical_weighted_total_m_per_s2: r.vertical.weighted.total,
            vertical_weighted_track_m_per_s2: r.vertical.weighted.track,
            vertical_weighted_wheel_m_per_s2: r.vertical.weighted.wheel,
            vertical_overall_total_m_per_s2: r.vertical.overall.total,
            vertical_band_total_m_per_s2: r.vertical.band.total,
            roll_weighted_total_rad_per_s2: r.roll.weighted.total,
            pitch_weighted_total_rad_per_s2: r.pitch.weighted.total,
            point_vibration_total_value_m_per_s2: r.point_vibration_total_value_m_per_s2,
            comfort_class: r.comfort.class.code(),
        }
    }

    /// The row as a CSV line, in the order of [`SweepRow::HEADER`].
    fn csv_line(&self) -> String {
        format!(
            "{},{},{},{},{},{},{},{},{},{},{}\n",
            self.speed_kmh,
            self.wheel_frequency_hz,
            self.vertical_weighted_total_m_per_s2,
            self.vertical_weighted_track_m_per_s2,
            self.vertical_weighted_wheel_m_per_s2,
            self.vertical_overall_total_m_per_s2,
            self.vertical_band_total_m_per_s2,
            self.roll_weighted_total_rad_per_s2,
            self.pitch_weighted_total_rad_per_s2,
            self.point_vibration_total_value_m_per_s2,
            self.comfort_class
        )
    }
}

/// A speed where harmonic k of the wheel frequency meets a mode.
struct Crossing {
    speed_kmh: f64,
    harmonic: usize,
    label: String,
    natural_frequency_hz: f64,
}

/// The speeds (km/h) of `--speed-kmh FROM:TO:STEP`.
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

/// The speeds within the swept range at which harmonic k = 1..=3 of the wheel frequency meets
/// a mode in the comfort band, in order of speed.
fn mode_crossings(
    e: &mut Evaluator,
    load: f64,
    speeds_kmh: &[f64],
) -> Result<Vec<Crossing>, CliError> {
    let radius = e.config().vehicle.tyre.radius_m;
    let top = e.config().analysis.band_high_hz;
    let (lo, hi) = (
        speeds_kmh.first().copied().unwrap_or(0.0),
        speeds_kmh.last().copied().unwrap_or(0.0),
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
                out.push(Crossing {
                    speed_kmh: v_kmh,
                    harmonic: k,
                    label: m.label.clone(),
                    natural_frequency_hz: m.natural_frequency_hz,
                });
            }
        }
    }
    out.sort_by(|a, b| a.speed_kmh.total_cmp(&b.speed_kmh));
    Ok(out)
}

/// Runs `metro_ride sweep`.
pub fn run(
    common: &Common,
    range: &str,
    plot: Option<&Path>,
    csv: Option<&Path>,
) -> Result<(), CliError> {
    let speeds_kmh = parse_range(range)?;
    let mut e = evaluator(common)?;
    let rows: Vec<SweepRow> = speeds_kmh
        .iter()
        .map(|&kmh| {
            let report = e.evaluate(OperatingPoint {
                speed_m_per_s: kmh / KMH_PER_M_PER_S,
                load_fraction: common.load,
            })?;
            Ok(SweepRow::new(kmh, &report))
        })
        .collect::<Result<_, CliError>>()?;
    let mut table = format!("{}\n", SweepRow::HEADER);
    for row in &rows {
        table.push_str(&row.csv_line());
    }
    let crossings = mode_crossings(&mut e, common.load, &speeds_kmh)?;
    match csv {
        Some(path) => write_file(path, &table)?,
        None => print(&table),
    }
    let mut text = String::from("# wheel harmonic k·f_w meets a mode at:\n");
    for c in &crossings {
        let _ = writeln!(
            text,
            "#   {:6.1} km/h: k={} at {:.2} Hz, {}",
            c.speed_kmh, c.harmonic, c.natural_frequency_hz, c.label
        );
    }
    print(&text);
    if let Some(path) = plot {
        sweep_plot(path, &rows, &crossings)?;
    }
    Ok(())
}

/// The weighted vertical rms (total, track and wheel parts) and the point vibration total
/// value against speed, with the crossings marked on the total.
fn sweep_plot(path: &Path, rows: &[SweepRow], crossings: &[Crossing]) -> Result<(), CliError> {
    let column = |value: fn(&SweepRow) -> f64| rows.iter().map(value).collect::<Vec<f64>>();
    let speeds = column(|r| r.speed_kmh);
    let weighted_total = column(|r| r.vertical_weighted_total_m_per_s2);
    let weighted_track = column(|r| r.vertical_weighted_track_m_per_s2);
    let weighted_wheel = column(|r| r.vertical_weighted_wheel_m_per_s2);
    let point_vibration = column(|r| r.point_vibration_total_value_m_per_s2);
    let series = vec![
        Series {
            name: "vertical weighted (Wk), total".into(),
            x: &speeds,
            y: &weighted_total,
        },
        Series {
            name: "vertical weighted, track part".into(),
            x: &speeds,
            y: &weighted_track,
        },
        Series {
            name: "vertical weighted, wheel part".into(),
            x: &speeds,
            y: &weighted_wheel,
        },
        Series {
            name: "point vibration total value".into(),
            x: &speeds,
            y: &point_vibration,
        },
    ];
    // The total at a crossing's speed, interpolated between the swept speeds.
    let interp = |v: f64| {
        let i = speeds
            .partition_point(|&s| s < v)
            .clamp(1, speeds.len().max(2) - 1);
        if speeds.len() < 2 {
            return weighted_total.first().copied().unwrap_or(0.0);
        }
        let t = (v - speeds[i - 1]) / (speeds[i] - speeds[i - 1]);
        weighted_total[i - 1] + t * (weighted_total[i] - weighted_total[i - 1])
    };
    let markers = vec![Markers {
        name: "k·f_w meets a mode below 20 Hz".into(),
        points: crossings
            .iter()
            .map(|c| (c.speed_kmh, interp(c.speed_kmh)))
            .collect(),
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
