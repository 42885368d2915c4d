//! `metro_ride psd`: the acceleration PSDs of the track response at the operator point and of
//! the car body, and the wheel lines; a summary on stdout, optionally the PSDs and lines as CSV
//! and the vertical PSDs as a log-log SVG figure.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::args::{Common, Speed};
use super::{columns_csv, evaluator, operating_point, print, write_file, CliError};
use crate::plot::{line_plot, Figure, Markers, Series};
use crate::response::{Output, Spectra};
use crate::units::KMH_PER_M_PER_S;

/// Runs `metro_ride psd`.
pub fn run(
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

fn psd_plot(path: &Path, spectra: &Spectra) -> Result<(), CliError> {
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
