//! Measured track profiles: CSV loading and uniform resampling.
//!
//! A measured elevation profile (left and right rails against distance) replaces the power law
//! (`track.psd: measured`, docs/model-notes.md): [`Profile`] → [`Profile::resample`] to the
//! analysis step (the thesis used Δx = 0.13 m) → Welch per rail (`welch`, NFFT = 1024) →
//! `MeasuredTrack`, whose two [`TabulatedPsd`]s feed [`super::temporal_psd`] and the 8×8
//! wheel-input cross-spectra.
//!
//! Resampling is linear interpolation, which is a low-pass filter: resampling data of spacing
//! `Δx₀` to an unrelated step loses about the power fraction `(1 − cos 2πnΔx₀)/3` at spatial
//! frequency `n` (measured at 1 cycle/m: 1.6 % for 0.05 m data, 6 % for 0.1 m, 46 % for the
//! thesis's 0.3 m data). Keep the source spacing fine, or equal to the analysis step, where the
//! high-frequency end matters (the shipped synthetic profile is sampled at 0.13 m for this reason).

use serde::{Deserialize, Serialize};
use std::io::Read;
use std::path::Path;

use super::{Result, TrackError};

/// Required CSV header columns, in the order of the [`Profile`] fields.
const COLUMNS: [&str; 3] = ["x_m", "left_m", "right_m"];
/// Resampling refuses grids larger than this (a guard against a tiny `dx_m`).
const MAX_RESAMPLED_POINTS: f64 = 1e8;

/// Rail elevation profile: distance `x_m` (strictly increasing, any spacing) and the left and
/// right rail elevations (m).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Profile {
    pub x_m: Vec<f64>,
    pub left_m: Vec<f64>,
    pub right_m: Vec<f64>,
}

impl Profile {
    /// Validating constructor (equal lengths, ≥ 2 points, finite values, strictly increasing x).
    pub fn new(x_m: Vec<f64>, left_m: Vec<f64>, right_m: Vec<f64>) -> Result<Self> {
        let profile = Profile {
            x_m,
            left_m,
            right_m,
        };
        profile.validate()?;
        Ok(profile)
    }

    /// Checks the invariants of a profile built field by field.
    pub fn validate(&self) -> Result<()> {
        for (name, rail) in [("left_m", &self.left_m), ("right_m", &self.right_m)] {
            check_same_length(name, rail.len(), self.x_m.len())?;
        }
        if self.x_m.len() < 2 {
            return Err(TrackError::TooFewRows {
                file: "profile".into(),
                rows: self.x_m.len(),
            });
        }
        for (name, values) in [
            ("x_m", &self.x_m),
            ("left_m", &self.left_m),
            ("right_m", &self.right_m),
        ] {
            check_finite(name, values)?;
        }
        check_strictly_increasing(&self.x_m)
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.x_m.len()
    }

    /// True if the profile has no points.
    pub fn is_empty(&self) -> bool {
        self.x_m.is_empty()
    }

    /// Reads a CSV file with the header `x_m,left_m,right_m` (columns in any order, extra columns
    /// ignored, `#` comment lines skipped); errors name the file, line and offending value.
    pub fn from_csv_path(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let file = path.display().to_string();
        let max = crate::limits::read::MAX_PROFILE_CSV_BYTES;
        let bytes =
            crate::limits::read::read_bytes(path, max).map_err(|source| TrackError::Io {
                file: file.clone(),
                source,
            })?;
        parse_csv(bytes.as_slice(), &file)
    }

    /// As [`Profile::from_csv_path`], from any reader (errors name the source `<reader>`).
    pub fn from_csv_reader<R: Read>(reader: R) -> Result<Self> {
        parse_csv(reader, "<reader>")
    }

    /// Linear interpolation to the uniform grid `x₀, x₀ + Δx, …` up to the last distance.
    pub fn resample(&self, dx_m: f64) -> Result<Profile> {
        self.validate()?;
        let x0 = self.x_m[0];
        let x_last = self.x_m[self.x_m.len() - 1];
        let count = uniform_point_count(x_last - x0, dx_m)?;
        let grid: Vec<f64> = (0..count)
            .map(|i| (x0 + i as f64 * dx_m).min(x_last))
            .collect();
        let left_m = interpolate_linear(&self.x_m, &self.left_m, &grid);
        let right_m = interpolate_linear(&self.x_m, &self.right_m, &grid);
        Ok(Profile {
            x_m: grid,
            left_m,
            right_m,
        })
    }
}

fn check_same_length(name: &'static str, len: usize, expected: usize) -> Result<()> {
    if len == expected {
        return Ok(());
    }
    Err(TrackError::LengthMismatch {
        name,
        len,
        reference: "x_m",
        expected,
    })
}

pub(super) fn check_finite(name: &'static str, values: &[f64]) -> Result<()> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(TrackError::BadSample {
            name,
            index,
            value: values[index],
            problem: "not a finite number",
        }),
        None => Ok(()),
    }
}

fn check_strictly_increasing(x_m: &[f64]) -> Result<()> {
    match (1..x_m.len()).find(|&i| x_m[i] <= x_m[i - 1]) {
        Some(index) => Err(TrackError::BadSample {
            name: "x_m",
            index,
            value: x_m[index],
            problem: "distances must increase strictly",
        }),
        None => Ok(()),
    }
}

/// Number of uniform points `x₀ + iΔx ≤ x₀ + span` (a rounding tolerance of 1e-9 Δx).
fn uniform_point_count(span_m: f64, dx_m: f64) -> Result<usize> {
    let steps = span_m / dx_m;
    let valid = dx_m > 0.0 && dx_m.is_finite() && steps < MAX_RESAMPLED_POINTS;
    if !valid {
        return Err(TrackError::InvalidParameter {
            name: "dx_m".into(),
            value: dx_m,
            requirement: "finite, > 0 and giving at most 1e8 resampled points",
        });
    }
    Ok((steps + 1e-9).floor() as usize + 1)
}

/// Linear interpolation of `(x, y)` at increasing `grid` points inside `[x₀, x_last]`.
fn interpolate_linear(x: &[f64], y: &[f64], grid: &[f64]) -> Vec<f64> {
    let mut j = 0;
    grid.iter()
        .map(|&g| {
            while j + 2 < x.len() && x[j + 1] < g {
                j += 1;
            }
            let t = (g - x[j]) / (x[j + 1] - x[j]);
            y[j] + t * (y[j + 1] - y[j])
        })
        .collect()
}

// ---------------------------------------------------------------------------------------------
// CSV

fn parse_csv<R: Read>(mut reader: R, file: &str) -> Result<Profile> {
    let mut bytes = Vec::new();
    reader
        .read_to_end(&mut bytes)
        .map_err(|source| TrackError::Io {
            file: file.into(),
            source,
        })?;
    let lines = LineIndex::new(&bytes);
    let mut csv = csv::ReaderBuilder::new()
        .has_headers(true)
        .flexible(true)
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_reader(bytes.as_slice());
    let columns = header_columns(&mut csv, file, &lines)?;
    let mut profile = Profile {
        x_m: Vec::new(),
        left_m: Vec::new(),
        right_m: Vec::new(),
    };
    for record in csv.records() {
        let record = record.map_err(|e| csv_error(e, file, &lines))?;
        let line = record.position().map_or(0, |p| lines.line_of(p.byte()));
        let [x, left, right] = parse_row(&record, &columns, file, line)?;
        check_row_increasing(&profile.x_m, x, file, line)?;
        profile.x_m.push(x);
        profile.left_m.push(left);
        profile.right_m.push(right);
    }
    if profile.len() < 2 {
        return Err(TrackError::TooFewRows {
            file: file.into(),
            rows: profile.len(),
        });
    }
    Ok(profile)
}

/// Byte offset → 1-based line number. The csv crate's line count (and, for CRLF files, the record
/// start byte, which points at the previous line's `\n`) is off for CRLF input (rust-csv issue
/// #395), so lines are counted here from the `\n` bytes, after skipping line ends and `#` comment lines.
struct LineIndex<'a> {
    bytes: &'a [u8],
    newlines: Vec<usize>,
}

impl<'a> LineIndex<'a> {
    fn new(bytes: &'a [u8]) -> Self {
        let newlines = bytes
            .iter()
            .enumerate()
            .filter(|(_, &b)| b == b'\n')
            .map(|(i, _)| i)
            .collect();
        LineIndex { bytes, newlines }
    }

    fn line_of(&self, byte: u64) -> u64 {
        let mut start = usize::try_from(byte)
            .unwrap_or(usize::MAX)
            .min(self.bytes.len());
        while start < self.bytes.len() {
            match self.bytes[start] {
                b'\r' | b'\n' => start += 1,
                b'#' => start = self.next_line_start(start),
                _ => break,
            }
        }
        self.newlines.partition_point(|&nl| nl < start) as u64 + 1
    }

    /// Offset just after the `\n` ending the line that holds `byte` (or the end of the input).
    fn next_line_start(&self, byte: usize) -> usize {
        let next = self.newlines.partition_point(|&nl| nl < byte);
        self.newlines
            .get(next)
            .map_or(self.bytes.len(), |&nl| nl + 1)
    }
}

/// Positions of `x_m, left_m, right_m` in the header line.
fn header_columns<R: Read>(
    csv: &mut csv::Reader<R>,
    file: &str,
    lines: &LineIndex<'_>,
) -> Result<[usize; 3]> {
    let header = csv
        .headers()
        .map_err(|e| csv_error(e, file, lines))?
        .clone();
    let header_line = csv
        .headers()
        .ok()
        .and_then(|h| h.position())
        .map_or(1, |p| lines.line_of(p.byte()));
    if header.iter().all(str::is_empty) {
        return Err(TrackError::EmptyFile { file: file.into() });
    }
    let mut positions = [0; 3];
    for (slot, column) in positions.iter_mut().zip(COLUMNS) {
        *slot =
            header
                .iter()
                .position(|h| h == column)
                .ok_or_else(|| TrackError::MissingColumn {
                    file: file.into(),
                    line: header_line,
                    column,
                    header: header.iter().collect::<Vec<_>>().join(","),
                })?;
    }
    Ok(positions)
}

fn parse_row(
    record: &csv::StringRecord,
    columns: &[usize; 3],
    file: &str,
    line: u64,
) -> Result<[f64; 3]> {
    let mut values = [0.0; 3];
    for ((value, &index), column) in values.iter_mut().zip(columns).zip(COLUMNS) {
        let text = record.get(index).ok_or_else(|| TrackError::MissingField {
            file: file.into(),
            line,
            column,
            row: record.iter().collect::<Vec<_>>().join(","),
        })?;
        *value = parse_finite(text).ok_or_else(|| TrackError::BadNumber {
            file: file.into(),
            line,
            column,
            value: text.into(),
        })?;
    }
    Ok(values)
}

fn parse_finite(text: &str) -> Option<f64> {
    text.parse::<f64>().ok().filter(|v| v.is_finite())
}

fn check_row_increasing(previous: &[f64], x_m: f64, file: &str, line: u64) -> Result<()> {
    match previous.last() {
        Some(&previous_m) if x_m <= previous_m => Err(TrackError::NonMonotoneX {
            file: file.into(),
            line,
            x_m,
            previous_m,
        }),
        _ => Ok(()),
    }
}

fn csv_error(error: csv::Error, file: &str, lines: &LineIndex<'_>) -> TrackError {
    let line = error.position().map_or(0, |p| lines.line_of(p.byte()));
    TrackError::CsvSyntax {
        file: file.into(),
        line,
        detail: error.to_string(),
    }
}

#[cfg(test)]
mod tests;
