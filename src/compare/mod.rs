//! Measured against predicted: the prediction integrated over the operating points one meter
//! window passed through, the ratio per axis, and the watch for a probable wheel or track
//! defect.
//!
//! How it fits: the engine hands each evaluation's report, with the time it held, to a
//! [`PredictedWindow`]; when the meter closes a window, [`compare`] sets the meter's
//! [`WindowReport`] against [`PredictedWindow::take`], and a [`DefectWatch`] turns the
//! comparisons into an alarm that needs the excess to last. Mean squares are averaged over
//! time, not rms values: what an rms meter reads over a window that spent half its time at
//! 0.2 m/s² and half at 0.4 m/s² is √((0.2² + 0.4²)/2) = 0.32 m/s², not 0.3.
//! [`en12299`] gives the predicted EN 12299 values beside the measured ones.

pub mod en12299;
mod watch;

pub use watch::{DefectWatch, WatchState};

use serde::Serialize;

use crate::comfort::metrics::Parts;
use crate::comfort::point_vibration_total_value;
use crate::evaluate::RideReport;
use crate::meter::lines::LineMeanSquare;
use crate::meter::WindowReport;

/// Time integrals of one axis's predicted mean squares.
#[derive(Debug, Clone, Copy, Default)]
struct AxisIntegral {
    expected: f64,
    worst_case: f64,
    wheel_worst_case: f64,
}

impl AxisIntegral {
    fn add(&mut self, weighted: &Parts, held_s: f64) {
        self.expected += weighted.total * weighted.total * held_s;
        self.worst_case += weighted.total_worst_case * weighted.total_worst_case * held_s;
        self.wheel_worst_case += weighted.wheel_worst_case * weighted.wheel_worst_case * held_s;
    }

    fn mean(&self, duration_s: f64) -> PredictedRms {
        PredictedRms {
            expected: (self.expected / duration_s).sqrt(),
            worst_case: (self.worst_case / duration_s).sqrt(),
            wheel_worst_case: (self.wheel_worst_case / duration_s).sqrt(),
        }
    }
}

/// The predictions of the evaluations made during one window, each weighted by how long it
/// held.
#[derive(Debug, Clone, Default)]
pub struct PredictedWindow {
    duration_s: f64,
    vertical: AxisIntegral,
    roll: AxisIntegral,
    pitch: AxisIntegral,
}

/// A predicted weighted rms over a window: expected (independent wheel angles), the worst case
/// over all wheel angles, and the worst case of the wheel lines alone.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PredictedRms {
    pub expected: f64,
    pub worst_case: f64,
    pub wheel_worst_case: f64,
}

/// The prediction for one window.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Predicted {
    /// Time the predictions cover, s.
    pub duration_s: f64,
    pub vertical: PredictedRms,
    pub roll: PredictedRms,
    pub pitch: PredictedRms,
}

/// A predicted point vibration total value, m/s²: of the axes' expected values, of their worst
/// cases, and of their wheel lines' worst cases (each axis at its own worst set of wheel
/// angles, the same bound the worst case is).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PredictedTotal {
    pub expected: f64,
    pub worst_case: f64,
    pub wheel_worst_case: f64,
}

impl Predicted {
    /// Point vibration total value of the expected values, of the worst cases and of the wheel
    /// lines' worst cases.
    pub fn point_total(&self) -> PredictedTotal {
        PredictedTotal {
            expected: point_vibration_total_value(
                self.vertical.expected,
                self.roll.expected,
                self.pitch.expected,
            ),
            worst_case: point_vibration_total_value(
                self.vertical.worst_case,
                self.roll.worst_case,
                self.pitch.worst_case,
            ),
            wheel_worst_case: point_vibration_total_value(
                self.vertical.wheel_worst_case,
                self.roll.wheel_worst_case,
                self.pitch.wheel_worst_case,
            ),
        }
    }
}

impl PredictedWindow {
    /// `report` held for `held_s` seconds of the window (a non-finite or negative time adds
    /// nothing).
    pub fn add(&mut self, report: &RideReport, held_s: f64) {
        if !(held_s > 0.0 && held_s.is_finite()) {
            return;
        }
        self.duration_s += held_s;
        self.vertical.add(&report.vertical.weighted, held_s);
        self.roll.add(&report.roll.weighted, held_s);
        self.pitch.add(&report.pitch.weighted, held_s);
    }

    /// The window's prediction (None when no evaluation held in it), and a fresh window.
    pub fn take(&mut self) -> Option<Predicted> {
        let w = std::mem::take(self);
        (w.duration_s > 0.0).then(|| Predicted {
            duration_s: w.duration_s,
            vertical: w.vertical.mean(w.duration_s),
            roll: w.roll.mean(w.duration_s),
            pitch: w.pitch.mean(w.duration_s),
        })
    }
}

/// One axis measured against predicted.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AxisComparison {
    /// Measured weighted rms (None: no sample of this axis in the window).
    pub measured: Option<f64>,
    pub predicted: Option<PredictedRms>,
    /// Measured / predicted expected (None when either is missing or the prediction is 0).
    pub ratio: Option<f64>,
    /// Measured above the predicted worst case × (1 + margin) (never when that is 0).
    pub above_bound: bool,
}

fn axis(measured: Option<f64>, predicted: Option<PredictedRms>, margin: f64) -> AxisComparison {
    let ratio = match (measured, predicted) {
        (Some(m), Some(p)) if p.expected > 0.0 => Some(m / p.expected),
        _ => None,
    };
    // A car standing still is predicted no vibration at all: nothing to hold it against.
    let above_bound = match (measured, predicted) {
        (Some(m), Some(p)) if p.worst_case > 0.0 => m > p.worst_case * (1.0 + margin),
        _ => false,
    };
    AxisComparison {
        measured,
        predicted,
        ratio,
        above_bound,
    }
}

/// A window measured against its prediction.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    pub vertical: AxisComparison,
    pub roll: AxisComparison,
    pub pitch: AxisComparison,
    /// Measured point vibration total value and the predicted expected and worst-case ones.
    pub point: AxisComparison,
    /// Harmonics k of the wheel frequency whose measured vertical line alone exceeds the
    /// predicted worst case of all wheel lines together (no set of wheel angles allows that).
    pub excess_harmonics: Vec<u32>,
}

impl Comparison {
    /// Any axis, or the point total, above its bound.
    pub fn above_bound(&self) -> bool {
        [self.vertical, self.roll, self.pitch, self.point]
            .iter()
            .any(|a| a.above_bound)
    }
}

/// `measured` against `predicted`, with `margin` the relative excess over the worst case that
/// counts as above the bound, and `harmonics[i]` the order k of the meter's i-th line frequency.
pub fn compare(
    measured: &WindowReport,
    predicted: Option<&Predicted>,
    margin: f64,
    harmonics: &[u32],
) -> Comparison {
    let rms = |a: &crate::meter::AxisWindow| a.metrics.map(|m| m.weighted_rms);
    let point_predicted = predicted.map(|p| {
        let total = p.point_total();
        PredictedRms {
            expected: total.expected,
            worst_case: total.worst_case,
            wheel_worst_case: total.wheel_worst_case,
        }
    });
    let measured_point = measured.point_total.as_ref().map(|t| t.value_m_per_s2);
    let excess_harmonics = predicted
        .map(|p| {
            excess(
                &measured.vertical.lines,
                harmonics,
                p.vertical.wheel_worst_case,
            )
        })
        .unwrap_or_default();
    Comparison {
        vertical: axis(
            rms(&measured.vertical),
            predicted.map(|p| p.vertical),
            margin,
        ),
        roll: axis(rms(&measured.roll), predicted.map(|p| p.roll), margin),
        pitch: axis(rms(&measured.pitch), predicted.map(|p| p.pitch), margin),
        point: axis(measured_point, point_predicted, margin),
        excess_harmonics,
    }
}

fn excess(lines: &[LineMeanSquare], harmonics: &[u32], wheel_worst_case_rms: f64) -> Vec<u32> {
    let bound = wheel_worst_case_rms * wheel_worst_case_rms;
    lines
        .iter()
        .zip(harmonics)
        .filter(|(line, _)| line.mean_square > bound)
        .map(|(_, &k)| k)
        .collect()
}

#[cfg(test)]
mod tests;
