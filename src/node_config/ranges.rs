//! The stated range of every numeric parameter of `metro_ride_node` (and so of `metro_ride
//! replay`, which runs the node's engine on the node's defaults), as [`Range`]s of the
//! ground module [`crate::limits`].
//!
//! How it fits: [`settings`](super::settings) checks each number against [`range_of`] before
//! any other rule; `docs/node.md` ("Ranges and limits") lists them. Time values are bounded so
//! that every `Duration` and `Instant` the node derives from them (periods, timeouts, the
//! demo's time scale) is far from overflow: the longest is a week.

use crate::limits::Range;

/// Rates, Hz: at least one evaluation per 100 s, at most 1000 per second.
pub const RATE_HZ: Range = Range::closed(0.01, 1000.0, "Hz");
/// Demo feed rate, Hz.
pub const DEMO_RATE_HZ: Range = Range::closed(0.1, 1000.0, "Hz");
/// Staleness timeout, s (10 ms to 1 h).
pub const STALE_TIMEOUT_S: Range = Range::closed(0.01, 3600.0, "s");
/// Demo duration, s: 0 (real time), or 0.1 s to a week.
pub const DEMO_DURATION_S: Range = Range::closed(0.0, 604_800.0, "s");
/// Shortest demo duration other than 0 (real time), s.
pub const MIN_DEMO_DURATION_S: f64 = 0.1;
/// Longest interval the daily exposure adds at once, s: a longer one (a `/clock` jump, a gap
/// in a bag) adds nothing and is logged as a WARN. At least two evaluation periods.
pub const EXPOSURE_MAX_INTERVAL_S: Range = Range::closed(0.1, 86_400.0, "s");
/// Speeds, m/s (360 km/h).
pub const SPEED_M_PER_S: Range = Range::closed(0.0, 100.0, "m/s");
/// Positive speeds, m/s.
pub const POSITIVE_SPEED_M_PER_S: Range = Range::above(0.0, 100.0, "m/s");
/// Advice sweep step, m/s.
pub const ADVICE_STEP_M_PER_S: Range = Range::closed(0.001, 100.0, "m/s");
/// Load fractions of the rated passenger load.
pub const LOAD_FRACTION: Range = Range::closed(0.0, 3.0, "");
/// Relative tolerances and margins.
pub const TOLERANCE: Range = Range::closed(0.0, 10.0, "");
/// The resonance margin (relative distance of k·f_w to a mode).
pub const RESONANCE_MARGIN: Range = Range::closed(0.0, 0.99, "");
/// Local time minus UTC, s (UTC-14 h to UTC+14 h).
pub const UTC_OFFSET_S: Range = Range::closed(-50_400.0, 50_400.0, "s");
/// Caution zone bounds, m/s² (ISO 2631-1 Annex B's are 0.45 and 0.90).
pub const CAUTION_M_PER_S2: Range = Range::above(0.0, 10.0, "m/s^2");

/// Measurement window, s (1 s to 1 h).
pub const MEASURED_WINDOW_S: Range = Range::closed(1.0, 3600.0, "s");
/// Hold time of the defect watch, s (0 to a day).
pub const MEASURED_HOLD_S: Range = Range::closed(0.0, 86_400.0, "s");
/// Gap limit of the IMU stamps, s.
pub const IMU_GAP_LIMIT_S: Range = Range::closed(0.001, 10.0, "s");

/// Which tyre: the motion kept, s (a minute to an hour: the revolutions kept, 3 complex values
/// per channel each, and the cost of one estimate grow with it).
pub const TYRES_SPAN_S: Range = Range::closed(60.0, 3600.0, "s");
/// Which tyre: the estimate's period in IMU stamps, s (1 s to 1 h).
pub const TYRES_PERIOD_S: Range = Range::closed(1.0, 3600.0, "s");
/// Which tyre: the flag ratio (above 1: a tyre as configured is never flagged).
pub const TYRES_FLAG_RATIO: Range = Range::above(1.0, 100.0, "");

/// A closed range of integers, `min..=max`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct IntRange {
    /// Lowest value.
    pub min: i64,
    /// Highest value (included).
    pub max: i64,
}

impl IntRange {
    /// Whether `v` is in the range.
    pub fn contains(&self, v: i64) -> bool {
        (self.min..=self.max).contains(&v)
    }
}

/// Wheel harmonics k = 1..N compared or checked (the resonance warning, the measured lines).
pub const HARMONICS: IntRange = IntRange { min: 1, max: 20 };

/// The range of integer parameter `name`; `None` for a parameter that is not an integer.
pub fn integer_range_of(name: &str) -> Option<IntRange> {
    match name {
        "measured_harmonics" | "resonance_harmonics" => Some(HARMONICS),
        _ => None,
    }
}

/// The range of numeric parameter `name`; `None` for a parameter that is not a number.
pub fn range_of(name: &str) -> Option<Range> {
    Some(match name {
        "evaluation_rate_hz" | "max_evaluation_rate_hz" => RATE_HZ,
        "demo_rate_hz" => DEMO_RATE_HZ,
        "stale_timeout_s" => STALE_TIMEOUT_S,
        "demo_duration_s" => DEMO_DURATION_S,
        "exposure_max_interval_s" => EXPOSURE_MAX_INTERVAL_S,
        "speed_change_threshold_m_per_s" | "initial_speed_m_per_s" => SPEED_M_PER_S,
        "advice_min_speed_m_per_s" | "advice_max_speed_m_per_s" => POSITIVE_SPEED_M_PER_S,
        "advice_step_m_per_s" => ADVICE_STEP_M_PER_S,
        "load_change_threshold" | "initial_load_fraction" => LOAD_FRACTION,
        "advice_band_tolerance" | "measured_margin" => TOLERANCE,
        "measured_window_s" => MEASURED_WINDOW_S,
        "measured_hold_s" => MEASURED_HOLD_S,
        "imu_gap_limit_s" => IMU_GAP_LIMIT_S,
        "tyres.min_speed_m_per_s" => POSITIVE_SPEED_M_PER_S,
        "tyres.span_s" => TYRES_SPAN_S,
        "tyres.period_s" => TYRES_PERIOD_S,
        "tyres.flag_ratio" => TYRES_FLAG_RATIO,
        "resonance_margin" => RESONANCE_MARGIN,
        "exposure_utc_offset_s" => UTC_OFFSET_S,
        "exposure_caution_lower_m_per_s2" | "exposure_caution_upper_m_per_s2" => CAUTION_M_PER_S2,
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::node_config::parameters::{Default, PARAMETERS};

    #[test]
    fn every_integer_parameter_has_a_range_holding_its_default() {
        for p in PARAMETERS {
            if let Default::Int(i) = p.default {
                let range =
                    integer_range_of(p.name).unwrap_or_else(|| panic!("{} has no range", p.name));
                assert!(
                    range.contains(i),
                    "{} default {i} outside {range:?}",
                    p.name
                );
            }
        }
    }

    #[test]
    fn every_numeric_parameter_has_a_range_holding_its_default() {
        for p in PARAMETERS {
            if let Default::F64(x) = p.default {
                let range = range_of(p.name).unwrap_or_else(|| panic!("{} has no range", p.name));
                assert!(range.contains(x), "{} default {x} outside {range}", p.name);
            }
        }
    }
}
