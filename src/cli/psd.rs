//! `metro_ride psd`: the acceleration PSDs of the track response at the operator point and of
//! the car body, and the wheel lines; a summary on stdout, optionally the PSDs and lines as CSV
//! and the vertical PSDs as a log-log SVG figure. With `--body`/`--axis`: the same for one DOF
//! of any body (`response::bodies`), 0.1-40 Hz, with its peaks by `response::peaks`'s rule.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::args::{Common, Speed};
use super::{columns_csv, evaluator, operating_point, print, write_file, CliError};
use crate::evaluate::OperatingPoint;
use crate::model::{Body, Dof, Motion};
use crate::plot::{line_plot, Figure, Markers, Series};
use crate::response::bodies::{DofSpectrum, SpectrumGrid};
use crate::response::peaks::{self, PeakRule};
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

/// The DOF `--body`/`--axis` ask for (None when neither is given: the operator-point output);
/// an error when the model has no such DOF.
pub fn body_request(body: Option<Body>, axis: Option<Motion>) -> Option<Result<Dof, CliError>> {
    if body.is_none() && axis.is_none() {
        return None;
    }
    let (body, axis) = (body.unwrap_or(Body::Car), axis.unwrap_or(Motion::Vertical));
    Some(Dof::of(body, axis).ok_or_else(|| {
        CliError::Usage(format!(
            "the model has no {} motion of the {} (none of its 23 DOFs)",
            axis.key(),
            body.key()
        ))
    }))
}

/// Runs `metro_ride psd --body B --axis A`.
pub fn run_body(
    common: &Common,
    speed: &Speed,
    dof: Dof,
    csv: Option<&Path>,
    plot: Option<&Path>,
) -> Result<(), CliError> {
    let mut e = evaluator(common)?;
    let op = operating_point(common, speed)?;
    let grid = SpectrumGrid::THESIS_FIGURES;
    let spectra = e.dof_spectra(op, &[dof], &grid.nodes())?;
    let Some(s) = spectra.first() else {
        return Err(CliError::Usage("no spectrum computed".into()));
    };
    let name = dof.symbol();
    if let Some(path) = csv {
        write_file(
            path,
            &columns_csv(
                "freq_hz",
                &s.grid_hz,
                &[&name],
                std::slice::from_ref(&s.track_psd),
            ),
        )?;
        let mut lines = String::from("output,freq_hz,amplitude,mean_square\n");
        for l in &s.wheel_lines {
            let _ = writeln!(
                lines,
                "{name},{},{},{}",
                l.freq_hz,
                l.amplitude,
                0.5 * l.amplitude * l.amplitude
            );
        }
        write_file(&lines_path(path), &lines)?;
    }
    print(&body_summary(s, op, &grid)?);
    if let Some(path) = plot {
        body_plot(path, s)?;
    }
    Ok(())
}

fn unit(dof: Dof) -> &'static str {
    if dof.is_rotation() {
        "rad/s²"
    } else {
        "m/s²"
    }
}

fn body_summary(
    s: &DofSpectrum,
    op: OperatingPoint,
    grid: &SpectrumGrid,
) -> Result<String, CliError> {
    let rule = PeakRule::THESIS_TEXT;
    let found =
        peaks::find(&s.grid_hz, &s.track_psd, &rule).map_err(|e| CliError::Usage(e.to_string()))?;
    let u = unit(s.dof);
    let mut out = format!(
        "PSD of the track response of {} on {} frequencies ({}-{} Hz), {:.1} km/h, load {:.2}\n\
         peaks (local maxima at least {} dB above their col, merged within {} Hz):\n",
        s.dof.symbol(),
        s.grid_hz.len(),
        grid.from_hz,
        grid.to_hz,
        op.speed_m_per_s * KMH_PER_M_PER_S,
        op.load_fraction,
        rule.min_prominence_db,
        rule.resolution_hz
    );
    for p in &found {
        let _ = writeln!(
            out,
            "  {:.2} Hz: {:.4e} ({u})²/Hz, {:.1} dB",
            p.freq_hz, p.value, p.prominence_db
        );
    }
    out.push_str("wheel lines (peak acceleration):\n");
    for (i, l) in s.wheel_lines.iter().enumerate() {
        let _ = writeln!(
            out,
            "  k={} {:.3} Hz: {:.4e} {u}",
            i + 1,
            l.freq_hz,
            l.amplitude
        );
    }
    Ok(out)
}

fn body_plot(path: &Path, s: &DofSpectrum) -> Result<(), CliError> {
    let u = unit(s.dof);
    let series = vec![Series {
        name: format!("{} (track, PSD)", s.dof.symbol()),
        x: &s.grid_hz,
        y: &s.track_psd,
    }];
    let markers = vec![Markers {
        name: format!("wheel lines (mean square, ({u})²)"),
        points: s
            .wheel_lines
            .iter()
            .map(|l| (l.freq_hz, 0.5 * l.amplitude * l.amplitude))
            .collect(),
    }];
    let title = format!("Acceleration PSD of {}", s.dof.symbol());
    let y_label = format!("PSD (({u})²/Hz); lines: mean square (({u})²)");
    let figure = Figure {
        title: &title,
        x_label: "frequency (Hz)",
        y_label: &y_label,
        log_x: true,
        log_y: true,
    };
    Ok(line_plot(path, &figure, &series, &markers)?)
}
