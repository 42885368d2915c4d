//! The settings of the node's tyre estimate (`tyres.*`): which revolutions are tracked, how
//! much motion is kept, how often an estimate is made and when a tyre is flagged.

use super::{SettingsError, Values};

/// Which tyre: the order tracker's and the estimator's node settings (docs/tyres.md).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TyresSettings {
    /// Slowest mean speed over a revolution that is tracked, m/s.
    pub min_speed_m_per_s: f64,
    /// The last this-long of tracked motion is kept and estimated from, s.
    pub span_s: f64,
    /// An estimate every this-long of IMU stamps, s.
    pub period_s: f64,
    /// Harmonic-2 ratio (estimated over configured) from which a tyre is flagged.
    pub flag_ratio: f64,
}

pub(super) fn settings(v: &Values) -> Result<TyresSettings, SettingsError> {
    Ok(TyresSettings {
        min_speed_m_per_s: v.positive("tyres.min_speed_m_per_s")?,
        span_s: v.positive("tyres.span_s")?,
        period_s: v.positive("tyres.period_s")?,
        flag_ratio: v.positive("tyres.flag_ratio")?,
    })
}
