//! The speed/load history of a synthetic record: constant segments one after the other, given
//! directly or cut from a sampled speed/load series (a bag's inputs, the demo's profile).

use super::{SynthError, DURATION_S, MAX_SAMPLES, RATE_HZ};
use crate::evaluate::OperatingPoint;
use crate::limits::{show_number, Range, RangeError};

/// Lengths accepted for the stretches a series is cut into (s): at least a second, so that
/// each has Fourier lines closer than the car's lowest mode's half-power width allows.
pub const SERIES_SEGMENT_S: Range = Range::closed(1.0, 3600.0, "s");

/// Longest series a record can be cut from: [`MAX_SAMPLES`] at the lowest rate, checked
/// before any segment is made (a bag whose log times span decades must not build 10⁸ of them).
pub const MAX_SERIES_S: f64 = MAX_SAMPLES as f64 / RATE_HZ.min;

/// A stretch at one constant operating point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    pub duration_s: f64,
    pub operating_point: OperatingPoint,
}

/// A speed/load history: constant segments one after the other from t = 0.
#[derive(Debug, Clone, PartialEq)]
pub struct History {
    segments: Vec<Segment>,
}

impl History {
    /// Checks every duration; the operating points are checked against the configuration
    /// when synthesised.
    pub fn new(segments: Vec<Segment>) -> Result<History, SynthError> {
        if segments.is_empty() {
            return Err(SynthError::EmptyHistory);
        }
        for (i, s) in segments.iter().enumerate() {
            DURATION_S.check(&format!("segments[{i}].duration_s"), s.duration_s)?;
        }
        Ok(History { segments })
    }

    /// One segment of `duration_s` at `op`.
    pub fn constant(op: OperatingPoint, duration_s: f64) -> Result<History, SynthError> {
        History::new(vec![Segment {
            duration_s,
            operating_point: op,
        }])
    }

    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }

    /// Total duration (s).
    pub fn duration_s(&self) -> f64 {
        self.segments.iter().map(|s| s.duration_s).sum()
    }

    /// The operating point at time `t_s` (the last segment's beyond the end).
    pub fn operating_point_at(&self, t_s: f64) -> OperatingPoint {
        let mut end = 0.0;
        for s in &self.segments {
            end += s.duration_s;
            if t_s < end {
                return s.operating_point;
            }
        }
        self.segments[self.segments.len() - 1].operating_point
    }
}

/// One sample of a speed/load series: the values hold until the next sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimedPoint {
    pub time_s: f64,
    pub operating_point: OperatingPoint,
}

impl History {
    /// The history of a series, from its first sample to `end_s`, cut into stretches of
    /// `segment_s` (the last one shorter): each at the time-mean speed over it (the series
    /// held between samples) and the load at its start (a load changes at a station, not
    /// gradually, and each distinct load costs a modal rebuild).
    pub fn from_series(
        points: &[TimedPoint],
        end_s: f64,
        segment_s: f64,
    ) -> Result<History, SynthError> {
        SERIES_SEGMENT_S.check("segment_s", segment_s)?;
        let Some(first) = points.first() else {
            return Err(SynthError::EmptyHistory);
        };
        let span_s = end_s - first.time_s;
        if !(span_s <= MAX_SERIES_S) {
            return Err(RangeError::budget(
                "speed/load series duration (s)",
                show_number(span_s),
                format!(
                    "at most {} s ({MAX_SAMPLES} samples at {} Hz)",
                    show_number(MAX_SERIES_S),
                    RATE_HZ.min
                ),
            )
            .into());
        }
        for (i, w) in points.windows(2).enumerate() {
            if !(w[1].time_s >= w[0].time_s) {
                return Err(SynthError::SeriesOrder {
                    index: i + 1,
                    time_s: w[1].time_s,
                });
            }
        }
        let mut segments = Vec::new();
        let mut a = first.time_s;
        while a < end_s {
            let b = (a + segment_s).min(end_s);
            segments.push(Segment {
                duration_s: b - a,
                operating_point: OperatingPoint {
                    speed_m_per_s: mean_speed(points, a, b),
                    load_fraction: held(points, a).load_fraction,
                },
            });
            a = b;
        }
        History::new(segments)
    }
}

/// The series' operating point at `t` (the first sample's before it).
fn held(points: &[TimedPoint], t: f64) -> OperatingPoint {
    let i = points.partition_point(|p| p.time_s <= t);
    points[i.saturating_sub(1)].operating_point
}

/// The time-mean of the held speed over [a, b).
fn mean_speed(points: &[TimedPoint], a: f64, b: f64) -> f64 {
    let mut t = a;
    let mut sum = 0.0;
    let start = points.partition_point(|p| p.time_s <= a);
    for p in &points[start..] {
        if p.time_s >= b {
            break;
        }
        sum += held(points, t).speed_m_per_s * (p.time_s - t);
        t = p.time_s;
    }
    sum += held(points, t).speed_m_per_s * (b - t);
    sum / (b - a)
}
