//! Sample intake: the accelerometer's samples and the time base the filters run on.
//!
//! The meter's filters are discretised at one nominal rate, so every sample must map to a
//! whole number of steps of its period T. [`TimeBase`] decides that from the stamps alone:
//! - the rate is learnt at start-up: T = the median of the first `startup_intervals` intervals
//!   (the samples meanwhile are buffered by the meter and replayed once T is known);
//! - an interval dt within ±`rate_tolerance`·T of T is one step: stamp jitter is taken as
//!   transport jitter of a crystal-clocked sensor, so the filters use T, not dt;
//! - dt ≈ k·T (k ≥ 2, up to `gap_limit_s`) is k steps, k − 1 samples dropped by the sensor or
//!   the transport; the meter bridges them by linear interpolation (filters only, never
//!   counted in a metric);
//! - dt > `gap_limit_s` is a gap: the filters restart at the next sample;
//! - dt = 0 (duplicate) and dt < 0 (out of order, against the last accepted stamp) drop the
//!   sample; consecutive drops form a burst, and the first drop of a burst says so, so a caller
//!   can warn once per burst;
//! - `rate_change_intervals` consecutive intervals off T by more than the tolerance are a rate
//!   change: T becomes their median and the filters are designed anew and restarted (unless
//!   the median is within the tolerance of T: that is jitter on both sides, not a new rate);
//! - every [`RETUNE_STEPS`] steps of a run T is re-measured as the stamps' span over the steps
//!   in it (jitter of ±j·T in the two end stamps gives ±2j/RETUNE_STEPS); off by more than
//!   [`RETUNE_THRESHOLD`], the filters are retuned to it with their state kept. The start-up
//!   median of a few jittered intervals is only roughly T; this makes it exact to 1e-4.

use serde::{Deserialize, Serialize};

use super::MeterError;

/// One accelerometer sample: gravity included in `vertical_m_per_s2`; `None` is an absent
/// axis (no sensor, or ROS's covariance −1), NaN/∞ a bad value; either drops that axis only.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    pub stamp_s: f64,
    pub vertical_m_per_s2: Option<f64>,
    pub roll_rate_rad_per_s: Option<f64>,
    pub pitch_rate_rad_per_s: Option<f64>,
}

/// Steps between two measurements of the period in a run.
pub const RETUNE_STEPS: u64 = 2000;
/// Relative change of the measured period that retunes the filters: 0.1 % of rate moves the
/// weighting's gain by at most 0.2 % (its slopes are at most 40 dB/decade).
pub const RETUNE_THRESHOLD: f64 = 1e-3;

/// Upper bound of `startup_intervals` and `rate_change_intervals`.
pub const MAX_INTERVALS: usize = 10_000;

/// How the intake treats the stamps.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StreamConfig {
    /// An interval (or a run of one axis's missing values) longer than this restarts the
    /// filters, s.
    pub gap_limit_s: f64,
    /// Intervals whose median sets the rate at start-up.
    pub startup_intervals: usize,
    /// Relative deviation of an interval from T still counted as one step (jitter).
    pub rate_tolerance: f64,
    /// Consecutive intervals off T by more than the tolerance that make a rate change.
    pub rate_change_intervals: usize,
}

impl Default for StreamConfig {
    fn default() -> Self {
        StreamConfig {
            gap_limit_s: 0.25,
            startup_intervals: 8,
            rate_tolerance: 0.25,
            rate_change_intervals: 16,
        }
    }
}

impl StreamConfig {
    pub fn validate(&self) -> Result<(), MeterError> {
        let bad = |field: &'static str, value: f64| MeterError::InvalidConfig { field, value };
        if !(self.gap_limit_s > 0.0 && self.gap_limit_s.is_finite()) {
            return Err(bad("gap_limit_s", self.gap_limit_s));
        }
        if !(self.rate_tolerance > 0.0 && self.rate_tolerance < 0.5) {
            return Err(bad("rate_tolerance", self.rate_tolerance));
        }
        // Both are buffers' lengths: bounded so that settings cannot make them grow unchecked.
        if !(1..=MAX_INTERVALS).contains(&self.startup_intervals) {
            return Err(bad("startup_intervals", self.startup_intervals as f64));
        }
        if !(2..=MAX_INTERVALS).contains(&self.rate_change_intervals) {
            return Err(bad(
                "rate_change_intervals",
                self.rate_change_intervals as f64,
            ));
        }
        Ok(())
    }
}

/// Why a sample was dropped whole.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DropReason {
    /// The same stamp as the last accepted sample.
    Duplicate,
    /// Earlier than the last accepted sample.
    OutOfOrder,
    /// NaN or infinite stamp.
    NonFiniteStamp,
}

/// Why the filters start a new run at this sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Restart {
    /// The stamp is `gap_s` after the last accepted one, more than the gap limit.
    Gap { gap_s: f64 },
    /// The intervals settled at a new rate.
    RateChange { from_hz: f64, to_hz: f64 },
}

/// What the time base makes of a stamp.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Timing {
    /// The first sample, or one in the start-up buffer: the rate is not known yet.
    Learning,
    /// The start-up intervals are in: the rate is `period_s`; replay the buffer.
    Learned { period_s: f64 },
    /// `steps` periods after the last accepted sample (1 regular, k > 1 with k − 1 missing).
    Advance { steps: u64 },
    /// As `Advance`, and the period re-measured in the run is `period_s`: retune the filters.
    Retune { steps: u64, period_s: f64 },
    /// A new run starts here.
    Restart(Restart),
    /// Not used; `first_in_burst` on the first of consecutive drops.
    Drop {
        reason: DropReason,
        first_in_burst: bool,
    },
}

/// The stamps' state: last accepted stamp, the period, and the start-up and rate-change
/// evidence.
#[derive(Debug, Clone)]
pub struct TimeBase {
    config: StreamConfig,
    period_s: Option<f64>,
    last_stamp_s: Option<f64>,
    intervals: Vec<f64>,
    in_burst: bool,
    /// The stamp the run's period is measured from, and the steps since.
    anchor: Option<Anchor>,
    /// Consecutive intervals within the tolerance of T (one step each), up to now.
    regular: u64,
}

#[derive(Debug, Clone, Copy)]
struct Anchor {
    stamp_s: f64,
    steps: u64,
}

fn median(values: &mut [f64]) -> f64 {
    values.sort_by(f64::total_cmp);
    let n = values.len();
    if n % 2 == 1 {
        values[n / 2]
    } else {
        0.5 * (values[n / 2 - 1] + values[n / 2])
    }
}

impl TimeBase {
    pub fn new(config: StreamConfig) -> TimeBase {
        TimeBase {
            config,
            period_s: None,
            last_stamp_s: None,
            intervals: Vec::new(),
            in_burst: false,
            anchor: None,
            regular: 0,
        }
    }

    /// Consecutive intervals of one step within the tolerance of T, up to the last stamp: how
    /// long the stream has been regular (a drop, an off interval, a gap or a rate change
    /// starts it again).
    pub fn regular_intervals(&self) -> u64 {
        self.regular
    }

    pub fn period_s(&self) -> Option<f64> {
        self.period_s
    }

    /// New stream rules (an already validated config) from the next stamp on; the learnt
    /// period and the last stamp are kept.
    pub fn set_config(&mut self, config: StreamConfig) {
        self.config = config;
    }

    /// Forgets the last stamp, so the next sample starts a run (the start-up buffer's replay).
    pub fn rewind(&mut self) {
        self.last_stamp_s = None;
        self.intervals.clear();
        self.anchor = None;
    }

    /// Classifies a stamp and, unless it is dropped, makes it the last accepted one.
    pub fn check(&mut self, stamp_s: f64) -> Timing {
        let reason = match self.last_stamp_s {
            _ if !stamp_s.is_finite() => Some(DropReason::NonFiniteStamp),
            Some(last) if stamp_s == last => Some(DropReason::Duplicate),
            Some(last) if stamp_s < last => Some(DropReason::OutOfOrder),
            _ => None,
        };
        if let Some(reason) = reason {
            let first_in_burst = !self.in_burst;
            self.in_burst = true;
            return Timing::Drop {
                reason,
                first_in_burst,
            };
        }
        self.in_burst = false;
        let previous = self.last_stamp_s.replace(stamp_s);
        let Some(last) = previous else {
            return match self.period_s {
                Some(_) => {
                    self.anchor = Some(Anchor { stamp_s, steps: 0 });
                    Timing::Advance { steps: 1 }
                }
                None => Timing::Learning,
            };
        };
        let dt = stamp_s - last;
        if dt > self.config.gap_limit_s {
            self.regular = 0;
            self.intervals.clear();
            self.anchor = Some(Anchor { stamp_s, steps: 0 });
            return Timing::Restart(Restart::Gap { gap_s: dt });
        }
        match self.period_s {
            None => self.learn(dt),
            Some(period) => self.advance(dt, period, stamp_s),
        }
    }

    /// Counts `steps` into the run's span; every [`RETUNE_STEPS`] the period measured over it.
    fn measure(&mut self, steps: u64, stamp_s: f64, period: f64) -> Option<f64> {
        let anchor = self.anchor.get_or_insert(Anchor { stamp_s, steps: 0 });
        anchor.steps += steps;
        if anchor.steps < RETUNE_STEPS {
            return None;
        }
        let measured = (stamp_s - anchor.stamp_s) / anchor.steps as f64;
        *anchor = Anchor { stamp_s, steps: 0 };
        let off = (measured / period - 1.0).abs() > RETUNE_THRESHOLD;
        off.then(|| {
            self.period_s = Some(measured);
            measured
        })
    }

    fn learn(&mut self, dt: f64) -> Timing {
        self.intervals.push(dt);
        if self.intervals.len() < self.config.startup_intervals {
            return Timing::Learning;
        }
        let period_s = median(&mut self.intervals);
        self.intervals.clear();
        self.period_s = Some(period_s);
        Timing::Learned { period_s }
    }

    fn advance(&mut self, dt: f64, period: f64, stamp_s: f64) -> Timing {
        let ratio = dt / period;
        let steps = if (ratio - 1.0).abs() <= self.config.rate_tolerance {
            self.intervals.clear();
            self.regular += 1;
            1
        } else {
            self.regular = 0;
            self.intervals.push(dt);
            if self.intervals.len() >= self.config.rate_change_intervals {
                let new_period = median(&mut self.intervals);
                self.intervals.clear();
                // Heavy jitter on both sides of T is off-nominal interval by interval, but its
                // median is T: no rate change (the re-measurement keeps T right).
                if (new_period / period - 1.0).abs() <= self.config.rate_tolerance {
                    return self.measured(ratio.round().max(1.0) as u64, stamp_s, period);
                }
                self.period_s = Some(new_period);
                self.anchor = Some(Anchor { stamp_s, steps: 0 });
                return Timing::Restart(Restart::RateChange {
                    from_hz: 1.0 / period,
                    to_hz: 1.0 / new_period,
                });
            }
            ratio.round().max(1.0) as u64
        };
        self.measured(steps, stamp_s, period)
    }

    fn measured(&mut self, steps: u64, stamp_s: f64, period: f64) -> Timing {
        match self.measure(steps, stamp_s, period) {
            Some(period_s) => Timing::Retune { steps, period_s },
            None => Timing::Advance { steps },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn learnt(period: f64) -> TimeBase {
        let mut tb = TimeBase::new(StreamConfig::default());
        let mut last = Timing::Learning;
        for i in 0..=8 {
            last = tb.check(i as f64 * period);
        }
        let Timing::Learned { period_s } = last else {
            panic!("not learnt: {last:?}");
        };
        // Stamps i·T differ from T by rounding only.
        assert!((period_s - period).abs() < 1e-12, "{period_s}");
        tb
    }

    #[test]
    fn settings_out_of_range_are_errors_naming_the_field() {
        let cases = [
            (
                "gap_limit_s",
                StreamConfig {
                    gap_limit_s: 0.0,
                    ..Default::default()
                },
            ),
            (
                "rate_tolerance",
                StreamConfig {
                    rate_tolerance: 0.5,
                    ..Default::default()
                },
            ),
            (
                "startup_intervals",
                StreamConfig {
                    startup_intervals: 0,
                    ..Default::default()
                },
            ),
            (
                "rate_change_intervals",
                StreamConfig {
                    rate_change_intervals: 20_000,
                    ..Default::default()
                },
            ),
        ];
        for (field, config) in cases {
            let err = config.validate().unwrap_err();
            assert!(err.to_string().contains(field), "{err}");
        }
        assert!(StreamConfig::default().validate().is_ok());
    }

    #[test]
    fn jitter_is_one_step_and_a_double_interval_two() {
        let mut tb = learnt(0.01);
        assert_eq!(tb.check(0.0912), Timing::Advance { steps: 1 });
        assert_eq!(tb.check(0.0995), Timing::Advance { steps: 1 });
        assert_eq!(tb.check(0.1195), Timing::Advance { steps: 2 });
    }

    #[test]
    fn drops_come_in_bursts() {
        let mut tb = learnt(0.01);
        let t = tb.check(0.08);
        assert_eq!(
            t,
            Timing::Drop {
                reason: DropReason::Duplicate,
                first_in_burst: true
            }
        );
        let t = tb.check(0.05);
        assert_eq!(
            t,
            Timing::Drop {
                reason: DropReason::OutOfOrder,
                first_in_burst: false
            }
        );
        assert_eq!(tb.check(0.09), Timing::Advance { steps: 1 });
        assert!(matches!(
            tb.check(f64::NAN),
            Timing::Drop {
                first_in_burst: true,
                ..
            }
        ));
    }

    /// Intervals alternating 0.6·T and 1.4·T are each off by 40 %, but their median is T:
    /// no rate change however long it lasts, and the steps stay one each.
    #[test]
    fn jitter_on_both_sides_is_no_rate_change() {
        let mut tb = learnt(0.01);
        let mut t = 0.08;
        for i in 0..100 {
            t += if i % 2 == 0 { 0.006 } else { 0.014 };
            assert_eq!(tb.check(t), Timing::Advance { steps: 1 }, "interval {i}");
        }
        assert!((tb.period_s().unwrap() - 0.01).abs() < 1e-12);
    }

    #[test]
    fn sixteen_off_intervals_change_the_rate() {
        let mut tb = learnt(0.01);
        let mut t = 0.08;
        for i in 0..16 {
            t += 0.005;
            let got = tb.check(t);
            if i < 15 {
                assert_eq!(got, Timing::Advance { steps: 1 }, "interval {i}");
            } else {
                let Timing::Restart(Restart::RateChange { from_hz, to_hz }) = got else {
                    panic!("no rate change: {got:?}");
                };
                assert!((from_hz - 100.0).abs() < 1e-9 && (to_hz - 200.0).abs() < 1e-6);
            }
        }
    }
}
