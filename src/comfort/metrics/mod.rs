//! Band-limited, optionally ISO-weighted, mean squares and rms values.
//!
//! Middle link of `weighting` → `metrics` → `class`. The response module
//! upstream hands over, per output (vertical, roll, pitch at the operator
//! point), a continuous one-sided PSD from the track roughness ([`Spectrum`])
//! and deterministic wheel lines ([`Line`]). This module integrates
//! |W|²·S over a [`Band`] and adds |W(f_k)|²·A_k²/2 for the lines; the
//! evaluate pipeline downstream combines them into [`Parts`], forms the
//! [`point_vibration_total_value`] and passes the governing value to
//! [`crate::comfort::class::assess`].
//!
//! Weighting enters as |W|² (a PSD is a squared quantity); the thesis's
//! eqs. 5.4-5.6, which multiply S by W, are wrong and not followed.

use super::weighting::{Sections, Weighting};
use super::ComfortError;
use serde::{Deserialize, Serialize};

/// A continuous one-sided acceleration PSD on a frequency grid.
///
/// Units (m/s²)²/Hz or (rad/s²)²/Hz. The grid may be non-uniform but must be
/// strictly increasing, finite, with at least two points and PSD ≥ 0; every
/// function here checks that and returns a [`ComfortError`] otherwise.
#[derive(Debug, Clone, Copy)]
pub struct Spectrum<'a> {
    pub freq_hz: &'a [f64],
    pub psd: &'a [f64],
}

/// A deterministic sinusoid: `amplitude` is the peak value, so its mean
/// square is amplitude²/2.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Line {
    pub freq_hz: f64,
    pub amplitude: f64,
}

/// A closed frequency band [lo, hi] in Hz.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Band {
    pub lo_hz: f64,
    pub hi_hz: f64,
}

/// rms values of the two excitation sources and their total.
///
/// Track (random) and wheel (deterministic lines) are uncorrelated, so their
/// mean squares add: total = √(track² + wheel²).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Parts {
    pub track: f64,
    pub wheel: f64,
    pub total: f64,
    /// The wheel part's bound over all wheel angles, and the total with it.
    pub wheel_worst_case: f64,
    pub total_worst_case: f64,
}

/// Rotational comfort factor for roll (rotation about x), m/rad.
///
/// ISO 2631-1:1997, 8.2 (comfort): multiplying factor k for rotational
/// vibration on the seat of a seated person, used with weighting We.
pub const ROLL_COMFORT_FACTOR_M_PER_RAD: f64 = 0.63;

/// Rotational comfort factor for pitch (rotation about y), m/rad.
///
/// ISO 2631-1:1997, 8.2 (comfort), as [`ROLL_COMFORT_FACTOR_M_PER_RAD`].
pub const PITCH_COMFORT_FACTOR_M_PER_RAD: f64 = 0.40;

impl Band {
    /// 0.5-20 Hz: the overall and weighted rms band (thesis eqs. 5.1-5.6).
    pub const OVERALL: Band = Band {
        lo_hz: 0.5,
        hi_hz: 20.0,
    };
    /// 4-8 Hz: the band rms, where vertical sensitivity peaks (thesis 5.2.3).
    pub const BAND_4_8: Band = Band {
        lo_hz: 4.0,
        hi_hz: 8.0,
    };

    /// Whether `f_hz` lies in the band, edges included.
    pub fn contains(&self, f_hz: f64) -> bool {
        self.lo_hz <= f_hz && f_hz <= self.hi_hz
    }

    pub(crate) fn validate(&self) -> Result<(), ComfortError> {
        let ok = self.lo_hz.is_finite()
            && self.hi_hz.is_finite()
            && self.lo_hz >= 0.0
            && self.lo_hz < self.hi_hz;
        if ok {
            Ok(())
        } else {
            Err(ComfortError::InvalidBand {
                lo_hz: self.lo_hz,
                hi_hz: self.hi_hz,
            })
        }
    }
}

impl<'a> Spectrum<'a> {
    /// A spectrum that has passed [`Spectrum::validate`].
    pub fn new(freq_hz: &'a [f64], psd: &'a [f64]) -> Result<Self, ComfortError> {
        let spectrum = Spectrum { freq_hz, psd };
        spectrum.validate()?;
        Ok(spectrum)
    }

    /// Checks pairing, finiteness, strict ordering, ≥ 2 points and PSD ≥ 0.
    pub fn validate(&self) -> Result<(), ComfortError> {
        let (n, m) = (self.freq_hz.len(), self.psd.len());
        if n != m {
            return Err(ComfortError::LengthMismatch { freq: n, psd: m });
        }
        if n < 2 {
            return Err(ComfortError::TooFewPoints { len: n });
        }
        self.validate_values()?;
        self.validate_order()
    }

    fn validate_values(&self) -> Result<(), ComfortError> {
        let pairs = self.freq_hz.iter().zip(self.psd).enumerate();
        for (index, (&f, &s)) in pairs {
            if !f.is_finite() {
                return Err(ComfortError::NonFinite {
                    what: "frequency",
                    index,
                    value: f,
                });
            }
            if !s.is_finite() {
                return Err(ComfortError::NonFinite {
                    what: "PSD",
                    index,
                    value: s,
                });
            }
            if s < 0.0 {
                return Err(ComfortError::NegativePsd { index, value: s });
            }
        }
        Ok(())
    }

    fn validate_order(&self) -> Result<(), ComfortError> {
        for (i, pair) in self.freq_hz.windows(2).enumerate() {
            if pair[1] <= pair[0] {
                let (prev, next) = (pair[0], pair[1]);
                return Err(ComfortError::GridNotIncreasing {
                    index: i + 1,
                    prev,
                    next,
                });
            }
        }
        Ok(())
    }

    /// Integrating outside the grid would need a PSD nobody computed.
    fn check_covers(&self, band: Band) -> Result<(), ComfortError> {
        let (Some(&grid_lo_hz), Some(&grid_hi_hz)) = (self.freq_hz.first(), self.freq_hz.last())
        else {
            return Err(ComfortError::TooFewPoints {
                len: self.freq_hz.len(),
            });
        };
        if grid_lo_hz <= band.lo_hz && band.hi_hz <= grid_hi_hz {
            return Ok(());
        }
        Err(ComfortError::BandNotCovered {
            lo_hz: band.lo_hz,
            hi_hz: band.hi_hz,
            grid_lo_hz,
            grid_hi_hz,
        })
    }

    /// S(f) by linear interpolation between the neighbouring grid points.
    ///
    /// Only called for f inside a validated grid (≥ 2 points), so the clamped
    /// indices are in range.
    fn psd_at(&self, f_hz: f64) -> f64 {
        let n = self.freq_hz.len();
        let i = self.freq_hz.partition_point(|&x| x < f_hz).clamp(1, n - 1);
        let (f0, f1) = (self.freq_hz[i - 1], self.freq_hz[i]);
        let (s0, s1) = (self.psd[i - 1], self.psd[i]);
        s0 + (s1 - s0) * (f_hz - f0) / (f1 - f0)
    }

    /// Integration nodes (f, S) for `band`: the two band edges, with S
    /// interpolated there, and every grid point strictly inside.
    fn band_nodes(&self, band: Band) -> impl Iterator<Item = (f64, f64)> + '_ {
        let start = self.freq_hz.partition_point(|&x| x <= band.lo_hz);
        let end = self.freq_hz.partition_point(|&x| x < band.hi_hz).max(start);
        let inner = self.freq_hz[start..end]
            .iter()
            .copied()
            .zip(self.psd[start..end].iter().copied());
        std::iter::once((band.lo_hz, self.psd_at(band.lo_hz)))
            .chain(inner)
            .chain(std::iter::once((band.hi_hz, self.psd_at(band.hi_hz))))
    }
}

/// |W(f)|² of a weighting's sections, or 1 for the unweighted (overall / band) rms.
fn weight_squared(sections: Option<&Sections>, f_hz: f64) -> f64 {
    sections.map_or(1.0, |s| s.squared(f_hz))
}

/// Mean square ∫ |W(f)|² S(f) df over `band` (unweighted when `weighting` is
/// `None`).
///
/// Rule: trapezoid on the grid points strictly inside the band plus the two
/// band edges; at an edge that falls between grid points, S is interpolated
/// linearly between its neighbours and |W|² is evaluated exactly at the edge.
/// The grid must cover the band (first ≤ lo, hi ≤ last), else
/// [`ComfortError::BandNotCovered`]: extrapolating a PSD is not our call.
pub fn mean_square(
    spectrum: Spectrum<'_>,
    band: Band,
    weighting: Option<Weighting>,
) -> Result<f64, ComfortError> {
    spectrum.validate()?;
    band.validate()?;
    spectrum.check_covers(band)?;
    let sections = weighting.map(Weighting::sections);
    let integrand = spectrum
        .band_nodes(band)
        .map(|(f, s)| (f, weight_squared(sections.as_ref(), f) * s));
    Ok(trapezoid(integrand))
}

/// Trapezoid rule over (x, y) nodes in increasing x.
fn trapezoid(nodes: impl Iterator<Item = (f64, f64)>) -> f64 {
    let mut previous: Option<(f64, f64)> = None;
    let mut sum = 0.0;
    for (x, y) in nodes {
        if let Some((x0, y0)) = previous {
            sum += 0.5 * (y0 + y) * (x - x0);
        }
        previous = Some((x, y));
    }
    sum
}

/// Mean square Σ |W(f_k)|² A_k²/2 of the lines with f_k in [lo, hi].
///
/// Lines are deterministic sinusoids at distinct frequencies, so their mean
/// squares add; one outside the band contributes nothing.
pub fn line_mean_square(
    lines: &[Line],
    band: Band,
    weighting: Option<Weighting>,
) -> Result<f64, ComfortError> {
    band.validate()?;
    validate_lines(lines)?;
    let sections = weighting.map(Weighting::sections);
    let sum = lines
        .iter()
        .filter(|line| band.contains(line.freq_hz))
        .map(|line| {
            weight_squared(sections.as_ref(), line.freq_hz) * 0.5 * line.amplitude * line.amplitude
        })
        .sum();
    Ok(sum)
}

fn validate_lines(lines: &[Line]) -> Result<(), ComfortError> {
    let bad = lines
        .iter()
        .position(|l| !(l.freq_hz.is_finite() && l.amplitude.is_finite()));
    match bad {
        None => Ok(()),
        Some(index) => Err(ComfortError::InvalidLine {
            index,
            freq_hz: lines[index].freq_hz,
            amplitude: lines[index].amplitude,
        }),
    }
}

impl Parts {
    /// rms values from the track (random) and wheel (line) mean squares, and the wheel
    /// lines' worst case over all wheel angles.
    pub fn from_mean_squares(
        track_ms: f64,
        wheel_ms: f64,
        wheel_worst_case_ms: f64,
    ) -> Result<Parts, ComfortError> {
        let track_ms = checked_mean_square("track", track_ms)?;
        let wheel_ms = checked_mean_square("wheel", wheel_ms)?;
        let worst_ms = checked_mean_square("wheel worst-case", wheel_worst_case_ms)?;
        Ok(Parts {
            track: track_ms.sqrt(),
            wheel: wheel_ms.sqrt(),
            total: (track_ms + wheel_ms).sqrt(),
            wheel_worst_case: worst_ms.sqrt(),
            total_worst_case: (track_ms + worst_ms).sqrt(),
        })
    }
}

fn checked_mean_square(what: &'static str, value: f64) -> Result<f64, ComfortError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(ComfortError::InvalidMeanSquare { what, value })
    }
}

/// Point vibration total value a_v = √(a_z² + (k_roll·a_roll)² + (k_pitch·a_pitch)²), m/s².
///
/// `vertical_weighted` is the Wk-weighted rms in m/s²; `roll_weighted` and
/// `pitch_weighted` are the We-weighted rotational rms in rad/s², turned into
/// m/s² by the ISO 2631-1 comfort factors (m/rad). NaN in gives NaN out, which
/// [`crate::comfort::class::assess`] rejects.
pub fn point_vibration_total_value(
    vertical_weighted: f64,
    roll_weighted: f64,
    pitch_weighted: f64,
) -> f64 {
    let roll = ROLL_COMFORT_FACTOR_M_PER_RAD * roll_weighted;
    let pitch = PITCH_COMFORT_FACTOR_M_PER_RAD * pitch_weighted;
    (vertical_weighted * vertical_weighted + roll * roll + pitch * pitch).sqrt()
}

#[cfg(test)]
mod tests;
