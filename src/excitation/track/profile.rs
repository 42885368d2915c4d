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
mod tests {
    use super::super::synthetic::SplitMix64;
    use super::super::{welch_psd, TabulatedPsd};
    use super::*;
    use crate::params::{WelchOptions, Window};

    fn csv_error_text(text: &str) -> String {
        match Profile::from_csv_reader(text.as_bytes()) {
            Ok(p) => panic!("expected an error, got {} rows", p.len()),
            Err(e) => e.to_string(),
        }
    }

    #[test]
    fn reads_csv_with_any_spacing_column_order_and_comments() {
        let text = "# measured 2024\nleft_m, x_m ,right_m,extra\n0.001,0.0,0.002,a\n0.003,0.25,0.004,b\n\n-0.001,1.0,0.0,c\n";
        let p = Profile::from_csv_reader(text.as_bytes()).unwrap();
        assert_eq!(p.x_m, vec![0.0, 0.25, 1.0]);
        assert_eq!(p.left_m, vec![0.001, 0.003, -0.001]);
        assert_eq!(p.right_m, vec![0.002, 0.004, 0.0]);
    }

    #[test]
    fn non_monotone_x_names_line_and_values() {
        let err = csv_error_text("x_m,left_m,right_m\n0,0,0\n1,0,0\n0.5,0,0\n");
        assert!(
            err.contains("line 4") && err.contains("x_m = 0.5") && err.contains("previous x_m = 1"),
            "{err}"
        );
        let err = csv_error_text("x_m,left_m,right_m\n0,0,0\n0,0,0\n");
        assert!(err.contains("line 3") && err.contains("x_m = 0 "), "{err}");
    }

    #[test]
    fn line_numbers_count_comments_and_crlf() {
        let err =
            csv_error_text("# survey 2024\r\nx_m,left_m,right_m\r\n0,0,0\r\n1,0,0\r\n2,1\r\n");
        assert!(err.contains("line 5") && err.contains("`2,1`"), "{err}");
        let err = csv_error_text("# a\n# b\nx_m,left_m,right_m\n0,0,0\n# c\n1,0,0\n0.5,0,0\n");
        assert!(err.contains("line 7") && err.contains("x_m = 0.5"), "{err}");
        let err = csv_error_text("# a\nx_m,right_m\n0,0\n");
        assert!(
            err.contains("line 2: header `x_m,right_m` has no column `left_m`"),
            "{err}"
        );
    }

    #[test]
    fn nan_and_text_values_name_line_column_and_value() {
        let err = csv_error_text("x_m,left_m,right_m\n0,0,0\n1,NaN,0\n");
        assert!(
            err.contains("line 3") && err.contains("`left_m` = `NaN`"),
            "{err}"
        );
        let err = csv_error_text("x_m,left_m,right_m\n0,0,0\n1,0,0.0o2\n");
        assert!(
            err.contains("line 3") && err.contains("`right_m` = `0.0o2`"),
            "{err}"
        );
        let err = csv_error_text("x_m,left_m,right_m\n0,0,0\n1,0,inf\n");
        assert!(err.contains("`right_m` = `inf`"), "{err}");
    }

    #[test]
    fn missing_column_or_field_is_named() {
        let err = csv_error_text("x_m,left_m\n0,0\n1,0\n");
        assert!(
            err.contains("line 1") && err.contains("`right_m`") && err.contains("`x_m,left_m`"),
            "{err}"
        );
        let err = csv_error_text("x_m,left_m,right_m\n0,0,0\n1,0\n");
        assert!(
            err.contains("line 3") && err.contains("`right_m`") && err.contains("`1,0`"),
            "{err}"
        );
    }

    #[test]
    fn empty_or_header_only_files_are_rejected() {
        let err = csv_error_text("");
        assert!(err.contains("<reader>: empty file"), "{err}");
        let err = csv_error_text("x_m,left_m,right_m\n");
        assert!(err.contains("0 data row(s)"), "{err}");
        let err = csv_error_text("x_m,left_m,right_m\n0,0,0\n");
        assert!(err.contains("1 data row(s)"), "{err}");
    }

    #[test]
    fn missing_file_names_the_path() {
        let err = Profile::from_csv_path("/nonexistent/dir/profile.csv")
            .unwrap_err()
            .to_string();
        assert!(err.contains("/nonexistent/dir/profile.csv"), "{err}");
    }

    #[test]
    fn resampling_a_linear_profile_is_exact() {
        let x = vec![0.0, 0.07, 0.31, 0.32, 1.5, 2.9, 3.0];
        let left = x.iter().map(|v| 0.002 * v - 0.001).collect();
        let right = x.iter().map(|v| -0.003 * v + 0.0005).collect();
        let p = Profile::new(x, left, right).unwrap();
        let r = p.resample(0.13).unwrap();
        assert_eq!(r.len(), 24); // 0, 0.13, …, 2.99
        for i in 0..r.len() {
            let xi = i as f64 * 0.13;
            assert!((r.x_m[i] - xi).abs() < 1e-12);
            assert!((r.left_m[i] - (0.002 * xi - 0.001)).abs() < 1e-15);
            assert!((r.right_m[i] - (-0.003 * xi + 0.0005)).abs() < 1e-15);
        }
    }

    #[test]
    fn resample_rejects_bad_step_and_bad_fields() {
        let p = Profile::new(vec![0.0, 1.0], vec![0.0; 2], vec![0.0; 2]).unwrap();
        for dx in [0.0, -0.1, f64::NAN, 1e-12] {
            let err = p.resample(dx).unwrap_err().to_string();
            assert!(err.starts_with("dx_m = "), "{err}");
        }
        let bad = Profile {
            x_m: vec![0.0, 1.0, 1.0],
            left_m: vec![0.0; 3],
            right_m: vec![0.0; 3],
        };
        assert!(bad
            .resample(0.1)
            .unwrap_err()
            .to_string()
            .contains("x_m[2] = 1"));
        let bad = Profile {
            x_m: vec![0.0, 1.0],
            left_m: vec![0.0; 3],
            right_m: vec![0.0; 2],
        };
        assert!(bad
            .resample(0.1)
            .unwrap_err()
            .to_string()
            .contains("left_m has 3 values"));
    }

    #[test]
    fn linear_resampling_attenuates_as_documented() {
        // a unit cosine at 1 cycle/m sampled every 0.1 m, resampled to 0.13 m
        let (dx0, n_tone) = (0.1, 1.0);
        let x: Vec<f64> = (0..40_000).map(|i| i as f64 * dx0).collect();
        let z: Vec<f64> = x
            .iter()
            .map(|x| (2.0 * std::f64::consts::PI * n_tone * x + 0.4).cos())
            .collect();
        let uniform = Profile::new(x, z.clone(), z)
            .unwrap()
            .resample(0.13)
            .unwrap();
        let psd = welch_psd(&uniform.left_m, 0.13, &WelchOptions::default()).unwrap();
        let retained = integral(&psd) / 0.5;
        let theta = 2.0 * std::f64::consts::PI * n_tone * dx0;
        let predicted = 1.0 - (1.0 - theta.cos()) / 3.0; // 0.936
        assert!(
            (retained - predicted).abs() < 0.005,
            "retained {retained}, predicted {predicted}"
        );
    }

    fn white_noise(count: usize, sigma: f64, seed: u64) -> Vec<f64> {
        let mut rng = SplitMix64::new(seed);
        (0..count).map(|_| sigma * rng.next_gaussian()).collect()
    }

    fn integral(psd: &TabulatedPsd) -> f64 {
        let n = psd.n_cyc_per_m();
        let dn = n[1] - n[0];
        psd.s_m3().iter().sum::<f64>() * dn
    }

    #[test]
    fn sinusoid_power_is_its_mean_square_for_every_window() {
        let dx = 0.13;
        let nfft = 256;
        let amplitude = 2e-3;
        let n_tone = 20.0 / (nfft as f64 * dx); // on bin 20
        let samples: Vec<f64> = (0..4096)
            .map(|i| amplitude * (2.0 * std::f64::consts::PI * n_tone * i as f64 * dx + 0.3).cos())
            .collect();
        for window in [Window::Hann, Window::Hamming, Window::Rectangular] {
            let opts = WelchOptions {
                nfft,
                window,
                ..WelchOptions::default()
            };
            let psd = welch_psd(&samples, dx, &opts).unwrap();
            let power = integral(&psd);
            assert!(
                (power / (amplitude * amplitude / 2.0) - 1.0).abs() < 1e-3,
                "{window:?}: {power}"
            );
        }
    }

    #[test]
    fn white_noise_level_is_two_sigma_squared_dx() {
        let (dx, sigma) = (0.13, 1e-3);
        let samples = white_noise(1 << 16, sigma, 7);
        let psd = welch_psd(&samples, dx, &WelchOptions::default()).unwrap();
        let level = psd.s_m3().iter().sum::<f64>() / psd.s_m3().len() as f64;
        // 512 bins × ~120 segments: relative scatter of the mean ≈ 1/√(512·120/2) ≈ 0.6 %
        assert!(
            (level / (2.0 * sigma * sigma * dx) - 1.0).abs() < 0.03,
            "level {level}"
        );
        let variance = samples.iter().map(|v| v * v).sum::<f64>() / samples.len() as f64;
        assert!((integral(&psd) / variance - 1.0).abs() < 0.03);
    }

    #[test]
    fn welch_rejects_bad_options_and_short_or_nan_input() {
        let samples = vec![0.0; 100];
        let opts = WelchOptions {
            nfft: 128,
            ..WelchOptions::default()
        };
        let err = welch_psd(&samples, 0.13, &opts).unwrap_err().to_string();
        assert!(
            err.contains("100 samples") && err.contains("nfft = 128"),
            "{err}"
        );
        let opts = WelchOptions {
            overlap: 1.0,
            nfft: 16,
            ..WelchOptions::default()
        };
        assert!(welch_psd(&samples, 0.13, &opts)
            .unwrap_err()
            .to_string()
            .contains("track.welch.overlap = 1"));
        let opts = WelchOptions {
            nfft: 16,
            ..WelchOptions::default()
        };
        assert!(welch_psd(&samples, -1.0, &opts)
            .unwrap_err()
            .to_string()
            .contains("dx_m = -1"));
        let mut with_nan = samples.clone();
        with_nan[42] = f64::NAN;
        assert!(welch_psd(&with_nan, 0.13, &opts)
            .unwrap_err()
            .to_string()
            .contains("samples[42] = NaN"));
    }

    #[test]
    fn hop_follows_overlap() {
        let opts = WelchOptions::default();
        assert_eq!(opts.hop(), 512);
        assert_eq!(
            WelchOptions {
                overlap: 0.75,
                ..opts
            }
            .hop(),
            256
        );
        assert_eq!(
            WelchOptions {
                overlap: 0.0,
                ..opts
            }
            .hop(),
            1024
        );
    }
}
