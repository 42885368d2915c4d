//! Measured track profiles: CSV loading, uniform resampling and Welch spectral estimation.
//!
//! A measured elevation profile (left and right rails against distance) replaces the power law
//! (DESIGN.md §3, `track.psd: measured`): [`Profile`] → [`Profile::resample`] to the analysis step
//! (the thesis used Δx = 0.13 m) → [`welch_psd`] per rail (NFFT = 1024) → [`MeasuredTrack`], whose
//! two [`TabulatedPsd`]s feed [`super::temporal_psd`] and the 8×8 wheel-input cross-spectra.
//!
//! Resampling is linear interpolation, which is a low-pass filter: resampling data of spacing
//! `Δx₀` to an unrelated step loses about the power fraction `(1 − cos 2πnΔx₀)/3` at spatial
//! frequency `n` (measured at 1 cycle/m: 1.6 % for 0.05 m data, 6 % for 0.1 m, 46 % for the
//! thesis's 0.3 m data). Keep the source spacing fine, or equal to the analysis step, where the
//! high-frequency end matters (the shipped synthetic profile is sampled at 0.13 m for this reason).

use std::io::Read;
use std::path::Path;
use std::sync::Arc;

use rustfft::num_complex::Complex64;
use rustfft::{Fft, FftPlanner};
use serde::{Deserialize, Serialize};

use super::{Result, TabulatedPsd, TrackError};
use crate::params::{WelchOptions, Window};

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

fn check_finite(name: &'static str, values: &[f64]) -> Result<()> {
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

// ---------------------------------------------------------------------------------------------
// Welch

impl Window {
    /// The `len` window coefficients `w[i]`, `i = 0..len` (periodic: `cos(2πi/len)`).
    pub fn coefficients(self, len: usize) -> Vec<f64> {
        let phase = |i: usize| (2.0 * std::f64::consts::PI * i as f64 / len as f64).cos();
        (0..len)
            .map(|i| match self {
                Window::Hann => 0.5 - 0.5 * phase(i),
                Window::Hamming => 0.54 - 0.46 * phase(i),
                Window::Rectangular => 1.0,
            })
            .collect()
    }
}

impl WelchOptions {
    /// Checks `dx_m > 0`, `nfft ≥ 2`, `overlap ∈ [0, 1)`.
    pub fn validate(&self) -> Result<()> {
        let bad = |name: &str, value: f64, requirement| {
            Err(TrackError::InvalidParameter {
                name: name.into(),
                value,
                requirement,
            })
        };
        if !(self.dx_m > 0.0 && self.dx_m.is_finite()) {
            return bad("track.welch.dx_m", self.dx_m, "finite and > 0");
        }
        if self.nfft < 2 {
            return bad("track.welch.nfft", self.nfft as f64, "at least 2");
        }
        if !(0.0..1.0).contains(&self.overlap) {
            return bad("track.welch.overlap", self.overlap, "in [0, 1)");
        }
        Ok(())
    }

    /// Samples between segment starts: `round(nfft·(1 − overlap))`, at least 1.
    pub fn hop(&self) -> usize {
        ((self.nfft as f64 * (1.0 - self.overlap)).round() as usize).max(1)
    }
}

/// Segment bookkeeping and FFT plan of one Welch estimate.
struct WelchPlan {
    nfft: usize,
    hop: usize,
    detrend: bool,
    window: Vec<f64>,
    window_power: f64,
    fft: Arc<dyn Fft<f64>>,
}

impl WelchPlan {
    fn new(opts: &WelchOptions) -> Result<Self> {
        opts.validate()?;
        let window = opts.window.coefficients(opts.nfft);
        let window_power = window.iter().map(|w| w * w).sum();
        let fft = FftPlanner::new().plan_fft_forward(opts.nfft);
        Ok(WelchPlan {
            nfft: opts.nfft,
            hop: opts.hop(),
            detrend: opts.detrend,
            window,
            window_power,
            fft,
        })
    }

    fn segment_starts(&self, len: usize) -> impl Iterator<Item = usize> + '_ {
        (0..len)
            .step_by(self.hop)
            .take_while(move |start| start + self.nfft <= len)
    }

    /// Windowed (and optionally mean-removed) FFT of one segment.
    fn spectrum(&self, segment: &[f64]) -> Vec<Complex64> {
        let mean = if self.detrend {
            segment.iter().sum::<f64>() / segment.len() as f64
        } else {
            0.0
        };
        let mut buffer: Vec<Complex64> = segment
            .iter()
            .zip(&self.window)
            .map(|(x, w)| Complex64::new((x - mean) * w, 0.0))
            .collect();
        self.fft.process(&mut buffer);
        buffer
    }

    /// Positive-frequency bins kept: `k = 1..=nfft/2` (DC dropped).
    fn bins(&self) -> std::ops::RangeInclusive<usize> {
        1..=self.nfft / 2
    }

    /// One-sided density scale `c·Δx/Σw²` (c = 2, or 1 at the Nyquist bin): then `∫ S dn = variance`.
    fn density_scale(&self, k: usize, dx_m: f64) -> f64 {
        let one_sided = if 2 * k == self.nfft { 1.0 } else { 2.0 };
        one_sided * dx_m / self.window_power
    }

    fn frequencies(&self, dx_m: f64) -> Vec<f64> {
        self.bins()
            .map(|k| k as f64 / (self.nfft as f64 * dx_m))
            .collect()
    }

    /// Segment-averaged one-sided cross-spectral density `⟨X_k Y_k*⟩·scale` for the kept bins.
    fn averaged_cross_density(&self, x: &[f64], y: &[f64], dx_m: f64) -> Vec<Complex64> {
        let mut sum = vec![Complex64::new(0.0, 0.0); self.nfft / 2];
        let mut segments = 0usize;
        for start in self.segment_starts(x.len()) {
            let range = start..start + self.nfft;
            let (sx, sy) = (self.spectrum(&x[range.clone()]), self.spectrum(&y[range]));
            for (acc, k) in sum.iter_mut().zip(self.bins()) {
                *acc += sx[k] * sy[k].conj();
            }
            segments += 1;
        }
        let count = segments.max(1) as f64;
        sum.iter()
            .zip(self.bins())
            .map(|(s, k)| s * (self.density_scale(k, dx_m) / count))
            .collect()
    }
}

fn check_welch_input(samples: &[f64], nfft: usize) -> Result<()> {
    check_finite("samples", samples)?;
    if samples.len() < nfft {
        return Err(TrackError::TooShortForWelch {
            samples: samples.len(),
            nfft,
        });
    }
    Ok(())
}

/// One-sided spatial PSD (m³) of uniformly spaced `samples` (spacing `dx_m`) by Welch's method.
///
/// Segments of `opts.nfft` samples, hop `opts.hop()`, mean removed if `opts.detrend`, windowed;
/// `S(n_k) = 2Δx·⟨|X_k|²⟩/Σw²` at `n_k = k/(nfft·Δx)`, `k = 1..=nfft/2` (factor 1 at Nyquist),
/// so that `Σ S Δn` equals the variance. The DC bin is dropped. `opts.dx_m` is not used here
/// (it is the resampling step of [`MeasuredTrack::from_profile`]); `dx_m` is the samples' spacing.
pub fn welch_psd(samples: &[f64], dx_m: f64, opts: &WelchOptions) -> Result<TabulatedPsd> {
    let opts_here = WelchOptions { dx_m, ..*opts };
    let plan = WelchPlan::new(&opts_here)?;
    check_welch_input(samples, plan.nfft)?;
    let density = plan.averaged_cross_density(samples, samples, dx_m);
    let s_m3 = density.iter().map(|c| c.re.max(0.0)).collect();
    TabulatedPsd::new(plan.frequencies(dx_m), s_m3, opts.extrapolation)
}

/// Measured complex coherency `S_lr/√(S_l S_r)` of the two rails (informational: the model uses
/// the configured ρ; its real part is the estimate of ρ).
#[derive(Debug, Clone, PartialEq)]
pub struct Coherency {
    pub n_cyc_per_m: Vec<f64>,
    pub value: Vec<Complex64>,
}

impl Coherency {
    /// Mean real part over the bins in `[n_lo, n_hi]`; `None` if the band holds no bin.
    pub fn mean_real_in_band(&self, n_lo: f64, n_hi: f64) -> Option<f64> {
        let in_band: Vec<f64> = self
            .n_cyc_per_m
            .iter()
            .zip(&self.value)
            .filter(|(n, _)| (n_lo..=n_hi).contains(*n))
            .map(|(_, c)| c.re)
            .collect();
        (!in_band.is_empty()).then(|| in_band.iter().sum::<f64>() / in_band.len() as f64)
    }
}

/// Left and right rail spectra estimated from a measured profile.
#[derive(Debug, Clone, PartialEq)]
pub struct MeasuredTrack {
    pub left: TabulatedPsd,
    pub right: TabulatedPsd,
    /// Left/right coherency per Welch bin (always filled by [`MeasuredTrack::from_profile`]).
    pub coherence: Option<Coherency>,
}

impl MeasuredTrack {
    /// Resamples the profile to `opts.dx_m`, then Welch-estimates each rail and their coherency.
    pub fn from_profile(profile: &Profile, opts: &WelchOptions) -> Result<Self> {
        let plan = WelchPlan::new(opts)?;
        let uniform = profile.resample(opts.dx_m)?;
        check_welch_input(&uniform.left_m, plan.nfft)?;
        let left = welch_psd(&uniform.left_m, opts.dx_m, opts)?;
        let right = welch_psd(&uniform.right_m, opts.dx_m, opts)?;
        let cross = plan.averaged_cross_density(&uniform.left_m, &uniform.right_m, opts.dx_m);
        let coherence = Some(coherency(&left, &right, &cross));
        Ok(MeasuredTrack {
            left,
            right,
            coherence,
        })
    }
}

fn coherency(left: &TabulatedPsd, right: &TabulatedPsd, cross: &[Complex64]) -> Coherency {
    let value = cross
        .iter()
        .zip(left.s_m3().iter().zip(right.s_m3()))
        .map(|(c, (l, r))| {
            let norm = (l * r).sqrt();
            if norm > 0.0 {
                c / norm
            } else {
                Complex64::new(0.0, 0.0)
            }
        })
        .collect();
    Coherency {
        n_cyc_per_m: left.n_cyc_per_m().to_vec(),
        value,
    }
}

#[cfg(test)]
mod tests {
    use super::super::synthetic::SplitMix64;
    use super::*;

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
