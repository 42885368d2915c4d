//! `metro_ride meter-csv` (hidden): the measured-vibration meter ([`crate::meter`]) on a CSV of
//! accelerometer samples, the windows' reports as JSON. The Python oracle test
//! (tests/interop/test_meter_oracle.py) runs it; docs/meter.md describes it.
//!
//! Thin by design: the CSV becomes [`Sample`]s, the meter does the rest. The first `settle_s`
//! seconds form their own window (`settling`), so the filters' start-up can be left out of
//! the compared `window`.

use std::path::Path;

use serde::Serialize;

use super::{print, usage, CliError};
use crate::limits::read::{open_regular, MAX_SAMPLES_CSV_BYTES};
use crate::meter::en12299::{En12299Meter, LinearSample};
use crate::meter::stream::{Sample, StreamConfig};
use crate::meter::{Meter, MeterConfig, WindowReport};

/// The command's JSON.
#[derive(Debug, Serialize)]
struct Output {
    settling: Option<WindowReport>,
    window: WindowReport,
}

/// Runs `metro_ride meter-csv`.
pub fn run(path: &Path, settle_s: f64, lines_hz: &[f64]) -> Result<(), CliError> {
    if !(settle_s >= 0.0 && settle_s.is_finite()) {
        return Err(usage(format!(
            "--settle-s must be finite and >= 0, got {}",
            crate::limits::show_number(settle_s)
        )));
    }
    let io = |source| CliError::Io {
        path: path.to_path_buf(),
        source,
    };
    let file = open_regular(path, MAX_SAMPLES_CSV_BYTES).map_err(io)?;
    let mut meter = Meter::new(MeterConfig::default())?;
    meter.set_line_frequencies(lines_hz)?;
    let mut reader = csv::Reader::from_reader(file);
    check_header(&mut reader, path)?;
    let mut settling = None;
    let mut start = None;
    for (index, record) in reader.records().enumerate() {
        let line = index + 2;
        let record = record.map_err(|e| usage(format!("{}: line {line}: {e}", path.display())))?;
        let sample = parse(&record, line, path)?;
        let t0 = *start.get_or_insert(sample.stamp_s);
        if settle_s > 0.0 && settling.is_none() && sample.stamp_s - t0 >= settle_s {
            settling = Some(meter.close_window());
        }
        meter.push(sample);
    }
    let output = Output {
        settling,
        window: meter.close_window(),
    };
    print(&(serde_json::to_string_pretty(&output)? + "\n"));
    Ok(())
}

/// The columns, in order, that the first line must name.
const HEADER: [&str; 4] = [
    "stamp_s",
    "vertical_m_per_s2",
    "roll_rate_rad_per_s",
    "pitch_rate_rad_per_s",
];

/// The first line must be the header: a file whose first line is data would otherwise lose
/// that sample without a word.
fn check_header(reader: &mut csv::Reader<std::fs::File>, path: &Path) -> Result<(), CliError> {
    let found = reader
        .headers()
        .map_err(|e| usage(format!("{}: line 1: {e}", path.display())))?;
    let names: Vec<&str> = found.iter().map(str::trim).collect();
    if names == HEADER {
        return Ok(());
    }
    let is_data = names.first().is_some_and(|f| f.parse::<f64>().is_ok());
    let what = if is_data {
        "is a sample, not the header".to_string()
    } else {
        format!("names the columns {names:?}")
    };
    Err(usage(format!(
        "{}: line 1 {what}; the first line must be the header {}",
        path.display(),
        HEADER.join(",")
    )))
}

/// One row: the stamp must parse; an empty axis field is absent, text that is no number an
/// error naming the line and column (NaN and inf parse, and the meter drops them).
fn parse(record: &csv::StringRecord, line: usize, path: &Path) -> Result<Sample, CliError> {
    let field = |i: usize, name: &str| -> Result<Option<f64>, CliError> {
        let text = record.get(i).unwrap_or("").trim();
        if text.is_empty() {
            return Ok(None);
        }
        text.parse::<f64>().map(Some).map_err(|_| {
            usage(format!(
                "{}: line {line}: {name} is not a number: {text:?}",
                path.display()
            ))
        })
    };
    let stamp_s = field(0, "stamp_s")?
        .ok_or_else(|| usage(format!("{}: line {line}: stamp_s is empty", path.display())))?;
    Ok(Sample {
        stamp_s,
        vertical_m_per_s2: field(1, "vertical_m_per_s2")?,
        roll_rate_rad_per_s: field(2, "roll_rate_rad_per_s")?,
        pitch_rate_rad_per_s: field(3, "pitch_rate_rad_per_s")?,
    })
}

/// The header of `--en12299`'s CSV.
const EN12299_HEADER: [&str; 4] = [
    "stamp_s",
    "longitudinal_m_per_s2",
    "lateral_m_per_s2",
    "vertical_m_per_s2",
];

/// Runs `metro_ride meter-csv --en12299`: the EN 12299 meter on x, y, z accelerations, its
/// report (continuous comfort, zones) as JSON.
pub fn run_en12299(path: &Path) -> Result<(), CliError> {
    let io = |source| CliError::Io {
        path: path.to_path_buf(),
        source,
    };
    let file = open_regular(path, MAX_SAMPLES_CSV_BYTES).map_err(io)?;
    let mut reader = csv::Reader::from_reader(file);
    let found = reader
        .headers()
        .map_err(|e| usage(format!("{}: line 1: {e}", path.display())))?;
    let names: Vec<&str> = found.iter().map(str::trim).collect();
    if names != EN12299_HEADER {
        return Err(usage(format!(
            "{}: line 1 names the columns {names:?}; the first line must be the header {}",
            path.display(),
            EN12299_HEADER.join(",")
        )));
    }
    let mut meter = En12299Meter::new(StreamConfig::default())?;
    for (index, record) in reader.records().enumerate() {
        let line = index + 2;
        let record = record.map_err(|e| usage(format!("{}: line {line}: {e}", path.display())))?;
        let field = |i: usize| -> Result<Option<f64>, CliError> {
            let text = record.get(i).unwrap_or("").trim();
            if text.is_empty() {
                return Ok(None);
            }
            text.parse::<f64>().map(Some).map_err(|_| {
                usage(format!(
                    "{}: line {line}: {} is not a number: {text:?}",
                    path.display(),
                    EN12299_HEADER[i]
                ))
            })
        };
        let stamp_s = field(0)?
            .ok_or_else(|| usage(format!("{}: line {line}: stamp_s is empty", path.display())))?;
        meter.push(LinearSample {
            stamp_s,
            longitudinal_m_per_s2: field(1)?,
            lateral_m_per_s2: field(2)?,
            vertical_m_per_s2: field(3)?,
        });
    }
    print(&(serde_json::to_string_pretty(&meter.take_report())? + "\n"));
    Ok(())
}
