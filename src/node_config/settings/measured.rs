//! The settings of the node's meter: the measurement window, the defect watch's margin and
//! hold time, the wheel harmonics compared, and the IMU stamps' gap limit.

use super::{SettingsError, Values};

/// The meter on the floor IMU and its comparison with the prediction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeasuredSettings {
    /// Length of a measurement window in the IMU's stamps, s.
    pub window_s: f64,
    /// Measured above (1 + margin) × the predicted worst case is above the bound.
    pub margin: f64,
    /// Above the bound for this long is a probable defect, s.
    pub hold_s: f64,
    /// Harmonics k = 1..harmonics of the wheel frequency whose lines are measured.
    pub harmonics: u32,
    /// A longer hole in the stamps restarts the weighting filters, s.
    pub gap_limit_s: f64,
}

pub(super) fn settings(v: &Values) -> Result<MeasuredSettings, SettingsError> {
    let harmonics = v.harmonics("measured_harmonics")?;
    Ok(MeasuredSettings {
        window_s: v.positive("measured_window_s")?,
        margin: v.non_negative("measured_margin")?,
        hold_s: v.non_negative("measured_hold_s")?,
        harmonics,
        gap_limit_s: v.positive("imu_gap_limit_s")?,
    })
}
