//! The defect watch: measured above the predicted worst case for long enough to be a probable
//! wheel or track defect rather than a rough stretch of track.

use serde::Serialize;

/// Where the watch stands after a window.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum WatchState {
    /// Within the bound (or nothing to compare).
    Within,
    /// Above the bound since `since_s`, for less than the hold time.
    Above { since_s: f64 },
    /// Above the bound since `since_s`, for at least the hold time.
    Alarm { since_s: f64 },
}

/// Counts how long consecutive windows stay above their bound.
#[derive(Debug, Clone)]
pub struct DefectWatch {
    hold_s: f64,
    above_since_s: Option<f64>,
}

impl DefectWatch {
    /// An alarm needs `hold_s` seconds of windows above the bound.
    pub fn new(hold_s: f64) -> DefectWatch {
        DefectWatch {
            hold_s,
            above_since_s: None,
        }
    }

    /// A new hold time, from the next window on (the run above the bound so far still counts).
    pub fn set_hold(&mut self, hold_s: f64) {
        self.hold_s = hold_s;
    }

    /// A window from `start_s` to `end_s` that was (`above`) or was not above its bound. A
    /// window without a comparison (no samples or no prediction) resets the watch: an alarm
    /// stands only on evidence.
    pub fn update(&mut self, start_s: f64, end_s: f64, above: bool) -> WatchState {
        if !above {
            self.above_since_s = None;
            return WatchState::Within;
        }
        let since_s = *self.above_since_s.get_or_insert(start_s);
        if end_s - since_s >= self.hold_s {
            WatchState::Alarm { since_s }
        } else {
            WatchState::Above { since_s }
        }
    }
}
