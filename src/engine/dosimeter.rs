//! The node's daily exposure meter: a [`ShiftExposure`] fed at each evaluation, and the
//! `/ride/exposure` message ([`RideExposure`]) of each evaluation.
//!
//! How it fits: the engine ([`crate::engine::Engine`], in the live node and in bag replay
//! alike) hands every evaluation's report, with the header its messages are
//! stamped with, to [`Dosimeter::update`], so a replay publishes `/ride/exposure` exactly as the
//! node does. [`expected_after`] recomputes a message from the one before it, for
//! `metro_ride replay --check`.
//!
//! **The rule.** The time t of an evaluation is the stamp of its messages: wall clock, `/clock`
//! time with `use_sim_time`, the bag's log time in replay. The health value a_w is the report's
//! Wk-weighted vertical rms at the operator floor point, k = 1 (roll and pitch are not part of
//! ISO 2631-1's health assessment; x and y are not in the model; see [`crate::exposure`]).
//! - At each evaluation, the interval t − t_prev since the previous evaluation is added at the
//!   PREVIOUS report's a_w (the prediction that held during that interval); then the message is
//!   published with the new report's a_w as `current_weighted_rms` (the times to the EU values
//!   are at that a_w).
//! - The first evaluation adds nothing; its stamp starts the period (`period_start`).
//! - A stamp before the previous one (a restarted simulated clock, a wall clock stepped back)
//!   adds nothing; accumulation goes on from the new stamp.
//! - An interval longer than `exposure_max_interval_s` (default 60 s; the node evaluates at
//!   least once per period, so only a `/clock` jump, a stepped wall clock or a gap in a bag
//!   makes one) adds nothing either, and the engine logs a WARN: exposure is never invented
//!   for time nobody saw. A shift start inside such an interval still starts a new period.
//! - Staleness changes nothing: while the speed is stale the node keeps evaluating at its last
//!   good operating point, so the exposure keeps accumulating at that prediction (the train is
//!   assumed to keep running as last seen, the conservative choice for a health dose). A failed
//!   evaluation publishes nothing; the next one adds the whole interval at the last good a_w.
//! - Shift reset: when a daily shift start (`exposure_shift_start`, local time with
//!   `exposure_utc_offset_s`) falls inside the interval, the meter restarts and only the part
//!   after the shift start counts; `period_start` is then that shift start. Moving into another
//!   shift by a clock jump (either way) restarts it likewise.
//! - With `use_sim_time`, nothing is accumulated or published before the first `/clock`
//!   message (the stamps are zero until then; the engine does not call [`Dosimeter::update`]).

use ros2_client::builtin_interfaces::Time;

use crate::evaluate::RideReport;
use crate::exposure::REFERENCE_DURATION_S;
use crate::exposure::{ExposureError, ExposureLimits, ExposureMeter, ShiftExposure};

use crate::engine::convert;
use crate::msg::{Header, RideExposure};
use crate::node_config::settings::ExposureSettings;

/// The health value of a report: Wk-weighted vertical rms at the operator point, m/s² (k = 1 is
/// applied by the meter).
pub fn health_rms(report: &RideReport) -> f64 {
    report.vertical.weighted.total
}

/// Seconds of Unix time of a stamp (division by an exact 1e9 so that whole seconds stay exact).
pub fn unix_s(t: &Time) -> f64 {
    t.to_nanos() as f64 / 1e9
}

fn time_of(unix_s: f64) -> Time {
    Time::from_nanos((unix_s * 1e9).round() as i64)
}

/// The previous evaluation: its stamp and its health value.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Held {
    stamp_ns: i64,
    a_w: f64,
}

/// What an update did to the meter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Interval {
    /// The first evaluation: nothing added.
    First,
    /// `seconds` added at the previous a_w.
    Added {
        /// Length of the interval, s.
        seconds: f64,
    },
    /// A shift start fell inside the interval: the meter restarted, and only the part after
    /// the shift start was added.
    Reset {
        /// Part of the interval counted, s.
        seconds: f64,
        /// A(8) of the period that ended, m/s².
        previous_a8: f64,
    },
    /// The stamp went back by `seconds`: nothing added.
    Backwards {
        /// How far back, s.
        seconds: f64,
    },
    /// The interval, `seconds` long, exceeds the longest that adds exposure: nothing added.
    Gap {
        /// Length of the interval, s.
        seconds: f64,
    },
}

/// One update: the message to publish and what happened to the meter.
#[derive(Debug, Clone, PartialEq)]
pub struct Update {
    /// The `/ride/exposure` message.
    pub message: RideExposure,
    /// What the interval did.
    pub interval: Interval,
}

/// The shift's exposure and the previous evaluation.
#[derive(Debug, Clone, PartialEq)]
pub struct Dosimeter {
    exposure: ShiftExposure,
    last: Option<Held>,
    period_start: Time,
    max_interval_s: f64,
}

impl Dosimeter {
    /// A meter with nothing accumulated.
    pub fn new(settings: &ExposureSettings) -> Result<Dosimeter, ExposureError> {
        let meter = ExposureMeter::new(settings.limits)?;
        Ok(Dosimeter {
            exposure: ShiftExposure::new(meter, settings.schedule),
            last: None,
            period_start: Time::ZERO,
            max_interval_s: settings.max_interval_s,
        })
    }

    /// The same shift's exposure under new settings (parameters set while the node runs): the
    /// dose so far is kept and classified against the new limits; a new shift start applies
    /// from the next evaluation, which starts a new period if the time falls in another shift
    /// of the new schedule.
    pub fn with_settings(&self, settings: &ExposureSettings) -> Result<Dosimeter, ExposureError> {
        let meter = &self.exposure.meter;
        let mut next = self.clone();
        next.exposure.meter =
            ExposureMeter::with_dose(settings.limits, meter.dose(), meter.duration_s())?;
        next.exposure.schedule = settings.schedule;
        next.max_interval_s = settings.max_interval_s;
        Ok(next)
    }

    /// The meter.
    pub fn meter(&self) -> &ExposureMeter {
        &self.exposure.meter
    }

    /// Accumulates up to `header.stamp` (see the module documentation) and returns the message
    /// with `report`'s health value as the current one.
    pub fn update(&mut self, report: &RideReport, header: Header) -> Result<Update, ExposureError> {
        let a_w = health_rms(report);
        // Checked before anything changes, so a bad value never enters the state.
        if !(a_w.is_finite() && a_w >= 0.0) {
            return Err(ExposureError::Acceleration(a_w));
        }
        let t = header.stamp.to_nanos();
        let interval = match self.last {
            None => {
                self.exposure.add_until(unix_s(&header.stamp), a_w, 0.0)?;
                self.period_start = header.stamp;
                Interval::First
            }
            Some(prev) if t < prev.stamp_ns => Interval::Backwards {
                seconds: (prev.stamp_ns - t) as f64 / 1e9,
            },
            Some(prev) => self.add(prev, &header.stamp)?,
        };
        self.last = Some(Held { stamp_ns: t, a_w });
        let status = self.exposure.meter.status(a_w);
        let message = convert::exposure(header, self.period_start, &status, a_w);
        Ok(Update { message, interval })
    }

    /// Adds the interval from `prev` to `t` at `prev`'s a_w (nothing when it is longer than
    /// the longest interval that counts).
    fn add(&mut self, prev: Held, t: &Time) -> Result<Interval, ExposureError> {
        let seconds = (t.to_nanos() - prev.stamp_ns) as f64 / 1e9;
        let gap = seconds > self.max_interval_s;
        let counted = if gap { 0.0 } else { seconds };
        let previous_a8 = self.exposure.meter.a8();
        if !self.exposure.add_until(unix_s(t), prev.a_w, counted)? {
            return Ok(if gap {
                Interval::Gap { seconds }
            } else {
                Interval::Added { seconds }
            });
        }
        let start = self.exposure.period_start_unix_s().unwrap_or(unix_s(t));
        self.period_start = time_of(start);
        Ok(Interval::Reset {
            seconds: self.exposure.meter.duration_s(),
            previous_a8,
        })
    }
}

/// The message that must follow `prev` given `next`'s stamp, period start, current rms and
/// limits (the values that are inputs to the rule, not results of it): the accumulation rule of
/// the module documentation recomputed from the two messages alone, with `max_interval_s` the
/// longest interval that counts. A change of `period_start` is a shift reset; A(8)² · 8 h is
/// the dose carried over otherwise.
pub fn expected_after(
    prev: &RideExposure,
    next: &RideExposure,
    max_interval_s: f64,
) -> Result<RideExposure, ExposureError> {
    let limits = ExposureLimits {
        caution_lower: next.caution_zone_lower,
        caution_upper: next.caution_zone_upper,
        action_value: next.eu_action_value,
        limit_value: next.eu_limit_value,
    };
    let reset = next.period_start != prev.period_start;
    let (t0, t) = (prev.header.stamp.to_nanos(), next.header.stamp.to_nanos());
    let dt = (t - t0) as f64 / 1e9;
    // The same arithmetic as `ShiftExposure::add_until` on the same f64 values.
    let counted = match (reset, t < t0) {
        _ if dt > max_interval_s => 0.0,
        (false, true) => 0.0,
        (false, false) => dt,
        (true, _) => dt
            .max(0.0)
            .min((unix_s(&next.header.stamp) - unix_s(&next.period_start)).max(0.0)),
    };
    let (dose, duration) = if reset {
        (0.0, 0.0)
    } else {
        (
            prev.a8 * prev.a8 * REFERENCE_DURATION_S,
            prev.exposure_duration,
        )
    };
    let mut meter = ExposureMeter::with_dose(limits, dose, duration)?;
    meter.add(prev.current_weighted_rms, counted)?;
    let status = meter.status(next.current_weighted_rms);
    Ok(convert::exposure(
        next.header.clone(),
        next.period_start,
        &status,
        next.current_weighted_rms,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::evaluate::{Evaluator, OperatingPoint};
    use crate::exposure::ShiftSchedule;
    use crate::params::Config;

    const HOUR_NS: i64 = 3_600_000_000_000;
    /// 2026-05-01 02:00 UTC.
    const T0_NS: i64 = 1_777_600_800_000_000_000;

    fn rel(a: f64, b: f64) -> f64 {
        if a == b {
            0.0
        } else {
            (a - b).abs() / a.abs().max(b.abs())
        }
    }

    #[test]
    fn rule_intervals_backwards_reset_and_the_check_agree() {
        let mut ev = Evaluator::new(Config::mr73()).expect("evaluator");
        let mut report = |v: f64| {
            ev.evaluate(OperatingPoint {
                speed_m_per_s: v,
                load_fraction: 1.0,
            })
            .expect("evaluate")
        };
        let (r1, r2) = (report(12.0), report(18.0));
        let (a1, a2) = (health_rms(&r1), health_rms(&r2));
        assert!(a1 > 0.1 && a2 > 0.1 && rel(a1, a2) > 0.1, "{a1} {a2}");
        let settings = ExposureSettings {
            schedule: ShiftSchedule::parse("04:00", 0.0).expect("schedule"),
            limits: ExposureLimits::default(),
            max_interval_s: 86_400.0,
        };
        let mut d = Dosimeter::new(&settings).expect("dosimeter");
        let header = |ns: i64| Header {
            stamp: Time::from_nanos(ns),
            frame_id: "f".into(),
        };
        // (stamp, report, expected interval kind, expected dose after, (m/s²)²·s)
        let h = 3600.0;
        let steps = [
            (T0_NS, &r1, "first", 0.0),
            (T0_NS + HOUR_NS, &r2, "added", a1 * a1 * h),
            (T0_NS + HOUR_NS / 2, &r1, "backwards", a1 * a1 * h),
            (
                T0_NS + HOUR_NS,
                &r1,
                "added",
                a1 * a1 * h + a1 * a1 * h / 2.0,
            ),
            // 03:00 -> 05:00 crosses the 04:00 shift start: only 04:00 -> 05:00 counts.
            (T0_NS + 3 * HOUR_NS, &r2, "reset", a1 * a1 * h),
            (
                T0_NS + 5 * HOUR_NS,
                &r2,
                "added",
                a1 * a1 * h + a2 * a2 * 2.0 * h,
            ),
        ];
        let mut prev: Option<RideExposure> = None;
        for (i, (ns, r, kind, dose)) in steps.into_iter().enumerate() {
            let u = d.update(r, header(ns)).expect("update");
            let got = match u.interval {
                Interval::First => "first",
                Interval::Added { .. } => "added",
                Interval::Backwards { .. } => "backwards",
                Interval::Reset { .. } => "reset",
                Interval::Gap { .. } => "gap",
            };
            assert_eq!(got, kind, "step {i}");
            let m = &u.message;
            assert!(
                rel(d.meter().dose(), dose) < 1e-12,
                "step {i}: {} {dose}",
                d.meter().dose()
            );
            assert!(
                rel(m.a8, (dose / REFERENCE_DURATION_S).sqrt()) < 1e-12,
                "step {i}"
            );
            assert_eq!(m.current_weighted_rms, health_rms(r));
            if let Some(p) = &prev {
                let want = expected_after(p, m, settings.max_interval_s).expect("expected");
                for (name, a, b) in [
                    ("a8", m.a8, want.a8),
                    ("duration", m.exposure_duration, want.exposure_duration),
                    (
                        "equivalent",
                        m.equivalent_weighted_rms,
                        want.equivalent_weighted_rms,
                    ),
                    (
                        "to_action",
                        m.time_to_action_value,
                        want.time_to_action_value,
                    ),
                    ("to_limit", m.time_to_limit_value, want.time_to_limit_value),
                ] {
                    assert!(rel(a, b) < 1e-12, "step {i} {name}: {a} vs {b}");
                }
                assert_eq!(
                    (m.health_zone, m.eu_level),
                    (want.health_zone, want.eu_level)
                );
            }
            prev = Some(u.message);
        }
        let last = prev.expect("messages");
        // The period started at the 04:00 shift start, not at the first stamp.
        assert_eq!(last.period_start, Time::from_nanos(T0_NS + 2 * HOUR_NS));
        assert!(rel(last.exposure_duration, 3.0 * h) < 1e-12);
    }

    #[test]
    fn a_clock_jump_longer_than_the_bound_adds_nothing_and_the_check_agrees() {
        let mut ev = Evaluator::new(Config::mr73()).expect("evaluator");
        let report = ev
            .evaluate(OperatingPoint {
                speed_m_per_s: 15.0,
                load_fraction: 1.0,
            })
            .expect("evaluate");
        let a = health_rms(&report);
        let settings = ExposureSettings {
            schedule: ShiftSchedule::parse("04:00", 0.0).expect("schedule"),
            limits: ExposureLimits::default(),
            max_interval_s: 60.0,
        };
        let mut d = Dosimeter::new(&settings).expect("dosimeter");
        let header = |ns: i64| Header {
            stamp: Time::from_nanos(ns),
            frame_id: "f".into(),
        };
        let s = 1_000_000_000;
        let mut messages = Vec::new();
        // 05:00 + 1 s, then a 5 h jump, then 1 s, then a 2-day jump (a new period), then 1 s.
        let stamps = [
            T0_NS + 3 * HOUR_NS,
            T0_NS + 3 * HOUR_NS + s,
            T0_NS + 8 * HOUR_NS + s,
            T0_NS + 8 * HOUR_NS + 2 * s,
            T0_NS + 56 * HOUR_NS + 2 * s,
            T0_NS + 56 * HOUR_NS + 3 * s,
        ];
        let mut kinds = Vec::new();
        for ns in stamps {
            let u = d.update(&report, header(ns)).expect("update");
            kinds.push(match u.interval {
                Interval::First => "first",
                Interval::Added { .. } => "added",
                Interval::Gap { .. } => "gap",
                Interval::Reset { .. } => "reset",
                Interval::Backwards { .. } => "backwards",
            });
            messages.push(u.message);
        }
        assert_eq!(kinds, ["first", "added", "gap", "added", "reset", "added"]);
        // Only the three 1 s intervals count, the last one in the new period alone.
        let before_reset = &messages[3];
        assert!(rel(before_reset.exposure_duration, 2.0) < 1e-12);
        assert!(rel(before_reset.a8, (a * a * 2.0 / REFERENCE_DURATION_S).sqrt()) < 1e-12);
        let last = messages.last().expect("messages");
        assert!(
            rel(last.exposure_duration, 1.0) < 1e-12,
            "{}",
            last.exposure_duration
        );
        assert!(last.a8 < 0.01, "A(8) {} after seconds of riding", last.a8);
        for pair in messages.windows(2) {
            let want = expected_after(&pair[0], &pair[1], 60.0).expect("expected");
            assert!(rel(pair[1].a8, want.a8) < 1e-12);
            assert!(rel(pair[1].exposure_duration, want.exposure_duration) < 1e-12);
        }
    }
}
