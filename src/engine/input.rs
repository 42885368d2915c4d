//! The node's input state machine: latest valid speed and load, validation, change thresholds,
//! staleness and when to evaluate. Pure: no DDS, no clock of its own (every call takes `now`),
//! so it is unit-tested directly.
//!
//! How it fits: the node's select loop drains each input subscription on every wake-up and
//! offers every sample ([`InputState::offer_speed`], [`InputState::offer_load`]); only the
//! latest valid value is kept, so a 1 kHz feed never builds a backlog. After the drain it asks
//! [`InputState::due`] whether to evaluate (or only to publish diagnostics), and sleeps until
//! [`InputState::next_wake`].
//!
//! Rules:
//! * A value is checked with [`Evaluator::check`] against the configured limits (speed finite
//!   in `[0, max]`, load finite in `[0, max_fraction]`); a rejected value changes nothing but
//!   the rejection record, so the node keeps evaluating at its last good operating point.
//! * The load used for the model ([`InputState::operating_point`]) changes only when a valid
//!   load differs from it by at least the load threshold, so small load jitter never causes a
//!   modal re-decomposition; then an evaluation is due (and the modes are republished).
//! * A speed differing from the last evaluated one by at least the speed threshold makes an
//!   evaluation due, but not sooner than `min_interval` after the previous one (coalescing).
//! * An evaluation is due at the latest `period` after the previous one, and at start.
//! * The speed is stale when no valid speed arrived for `stale_timeout` (counted from start
//!   before the first one).
//! * A rejection makes a diagnostics-only update due (also at most once per `min_interval`).

use std::time::{Duration, Instant};

use crate::evaluate::{Evaluator, OperatingPoint};

use crate::node_config::settings::{Thresholds, Timing};

/// Which input a value came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InputKind {
    /// Train speed, m/s.
    Speed,
    /// Passenger load fraction.
    Load,
}

impl InputKind {
    /// `speed` or `load`.
    pub fn name(self) -> &'static str {
        match self {
            InputKind::Speed => "speed",
            InputKind::Load => "load",
        }
    }
}

/// A refused input value and why.
#[derive(Debug, Clone, PartialEq)]
pub struct Rejection {
    /// The input.
    pub input: InputKind,
    /// The value received.
    pub value: f64,
    /// Why it was refused (the check's message).
    pub reason: String,
    /// When.
    pub at: Instant,
}

impl std::fmt::Display for Rejection {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "rejected {} {}: {}",
            self.input.name(),
            self.value,
            self.reason
        )
    }
}

/// What an accepted value did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Accepted {
    /// Stored as the latest value.
    Value,
    /// The model load moved from `from` to `to`.
    LoadChanged {
        /// Previous model load.
        from: f64,
        /// New model load.
        to: f64,
    },
}

/// Why an evaluation is due.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reason {
    /// The first evaluation.
    Start,
    /// The model load changed.
    LoadChange,
    /// The speed changed by at least the threshold.
    SpeedChange,
    /// The period elapsed.
    Periodic,
}

/// What the node should do now.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Due {
    /// Nothing until [`InputState::next_wake`].
    Nothing,
    /// Evaluate and publish everything.
    Evaluate(Reason),
    /// Publish diagnostics only (an input was rejected).
    Diagnostics,
}

/// The last evaluation.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Evaluated {
    op: OperatingPoint,
    at: Instant,
}

/// Latest inputs and evaluation bookkeeping.
#[derive(Debug, Clone)]
pub struct InputState {
    timing: Timing,
    thresholds: Thresholds,
    started: Instant,
    speed: f64,
    speed_at: Option<Instant>,
    latest_load: f64,
    model_load: f64,
    load_changed: bool,
    last_eval: Option<Evaluated>,
    last_diagnostics: Option<Instant>,
    rejected_now: [bool; 2],
    rejected_since_diagnostics: [bool; 2],
    last_rejection: [Option<Rejection>; 2],
    rejected_total: u64,
    accepted_total: u64,
    diagnostics_pending: bool,
}

impl InputState {
    /// Starts at `initial` (already checked by the caller) at time `now`.
    pub fn new(
        timing: Timing,
        thresholds: Thresholds,
        initial: OperatingPoint,
        now: Instant,
    ) -> Self {
        InputState {
            timing,
            thresholds,
            started: now,
            speed: initial.speed_m_per_s,
            speed_at: None,
            latest_load: initial.load_fraction,
            model_load: initial.load_fraction,
            load_changed: false,
            last_eval: None,
            last_diagnostics: None,
            rejected_now: [false; 2],
            rejected_since_diagnostics: [false; 2],
            last_rejection: [None, None],
            rejected_total: 0,
            accepted_total: 0,
            diagnostics_pending: false,
        }
    }

    /// New timing and thresholds (parameters set while the node runs), from the next decision
    /// on; the inputs and the last evaluation are kept.
    pub fn set_rules(&mut self, timing: Timing, thresholds: Thresholds) {
        self.timing = timing;
        self.thresholds = thresholds;
    }

    /// Offers a speed sample (m/s) received at `now`.
    pub fn offer_speed(
        &mut self,
        value: f64,
        now: Instant,
        evaluator: &Evaluator,
    ) -> Result<Accepted, Rejection> {
        let v = value + 0.0; // -0.0 → 0.0
        let op = OperatingPoint {
            speed_m_per_s: v,
            load_fraction: self.model_load,
        };
        self.judge(
            InputKind::Speed,
            value,
            now,
            evaluator.check(op).map_err(|e| e.to_string()),
        )?;
        self.speed = v;
        self.speed_at = Some(now);
        Ok(Accepted::Value)
    }

    /// Offers a load sample (fraction of rated) received at `now`.
    pub fn offer_load(
        &mut self,
        value: f64,
        now: Instant,
        evaluator: &Evaluator,
    ) -> Result<Accepted, Rejection> {
        let l = value + 0.0;
        let op = OperatingPoint {
            speed_m_per_s: self.speed,
            load_fraction: l,
        };
        self.judge(
            InputKind::Load,
            value,
            now,
            evaluator.check(op).map_err(|e| e.to_string()),
        )?;
        self.latest_load = l;
        if l == self.model_load || (l - self.model_load).abs() < self.thresholds.load_fraction {
            return Ok(Accepted::Value);
        }
        let from = self.model_load;
        self.model_load = l;
        self.load_changed = true;
        Ok(Accepted::LoadChanged { from, to: l })
    }

    /// Records the outcome of a check.
    fn judge(
        &mut self,
        input: InputKind,
        value: f64,
        now: Instant,
        check: Result<(), String>,
    ) -> Result<(), Rejection> {
        let slot = input as usize;
        match check {
            Ok(()) => {
                self.rejected_now[slot] = false;
                self.accepted_total += 1;
                Ok(())
            }
            Err(reason) => {
                let r = Rejection {
                    input,
                    value,
                    reason,
                    at: now,
                };
                self.rejected_now[slot] = true;
                self.rejected_since_diagnostics[slot] = true;
                self.rejected_total += 1;
                self.diagnostics_pending = true;
                self.last_rejection[slot] = Some(r.clone());
                Err(r)
            }
        }
    }

    /// The point to evaluate: the latest valid speed and the model load.
    pub fn operating_point(&self) -> OperatingPoint {
        OperatingPoint {
            speed_m_per_s: self.speed,
            load_fraction: self.model_load,
        }
    }

    /// The latest valid load (may differ from the model load by less than the threshold).
    pub fn latest_load(&self) -> f64 {
        self.latest_load
    }

    /// Whether the model load changed since the last evaluation.
    pub fn load_changed(&self) -> bool {
        self.load_changed
    }

    /// Time since the last valid speed; `None` if none arrived yet.
    pub fn speed_age(&self, now: Instant) -> Option<Duration> {
        self.speed_at.map(|t| now.saturating_duration_since(t))
    }

    /// Whether no valid speed arrived for the stale timeout (from start if none yet).
    pub fn is_stale(&self, now: Instant) -> bool {
        let since = self.speed_at.unwrap_or(self.started);
        now.saturating_duration_since(since) > self.timing.stale_timeout
    }

    /// Whether the latest value received on `input` was rejected.
    pub fn is_rejecting(&self, input: InputKind) -> bool {
        self.rejected_now[input as usize]
    }

    /// The most recent rejection on `input`.
    pub fn last_rejection(&self, input: InputKind) -> Option<&Rejection> {
        self.last_rejection[input as usize].as_ref()
    }

    /// The rejections to report now, speed first: per input, its most recent one if that input
    /// had a rejection since the last diagnostics or its latest value is still being rejected.
    pub fn current_rejections(&self) -> Vec<&Rejection> {
        [InputKind::Speed, InputKind::Load]
            .into_iter()
            .filter(|&k| {
                self.rejected_since_diagnostics[k as usize] || self.rejected_now[k as usize]
            })
            .filter_map(|k| self.last_rejection(k))
            .collect()
    }

    /// Counts of rejected and accepted values since start.
    pub fn counts(&self) -> (u64, u64) {
        (self.rejected_total, self.accepted_total)
    }

    /// Whether the speed moved from the last evaluated one by at least the threshold.
    fn speed_moved(&self, last: &Evaluated) -> bool {
        let d = (self.speed - last.op.speed_m_per_s).abs();
        d > 0.0 && d >= self.thresholds.speed_m_per_s
    }

    /// What to do at `now`.
    pub fn due(&self, now: Instant) -> Due {
        let Some(last) = self.last_eval else {
            return Due::Evaluate(Reason::Start);
        };
        let since = now.saturating_duration_since(last.at);
        let may_trigger = since >= self.timing.min_interval;
        if since >= self.timing.period {
            Due::Evaluate(Reason::Periodic)
        } else if may_trigger && self.load_changed {
            Due::Evaluate(Reason::LoadChange)
        } else if may_trigger && self.speed_moved(&last) {
            Due::Evaluate(Reason::SpeedChange)
        } else if self.diagnostics_pending && self.diagnostics_allowed(now) {
            Due::Diagnostics
        } else {
            Due::Nothing
        }
    }

    fn diagnostics_allowed(&self, now: Instant) -> bool {
        self.last_diagnostics
            .is_none_or(|t| now.saturating_duration_since(t) >= self.timing.min_interval)
    }

    /// The latest instant to wake up at (earlier if an input arrives).
    pub fn next_wake(&self, now: Instant) -> Instant {
        let Some(last) = self.last_eval else {
            return now;
        };
        let mut wake = last.at + self.timing.period;
        if self.load_changed || self.speed_moved(&last) {
            wake = wake.min(last.at + self.timing.min_interval);
        }
        if self.diagnostics_pending {
            let at = self
                .last_diagnostics
                .map_or(now, |t| t + self.timing.min_interval);
            wake = wake.min(at);
        }
        wake.max(now)
    }

    /// Records an evaluation at `op` (diagnostics are published with it).
    pub fn mark_evaluated(&mut self, op: OperatingPoint, now: Instant) {
        self.last_eval = Some(Evaluated { op, at: now });
        self.load_changed = false;
        self.mark_diagnostics(now);
    }

    /// Records a diagnostics publication.
    pub fn mark_diagnostics(&mut self, now: Instant) {
        self.last_diagnostics = Some(now);
        self.diagnostics_pending = false;
        self.rejected_since_diagnostics = [false; 2];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Config;

    const MS: Duration = Duration::from_millis(1);

    fn evaluator() -> Evaluator {
        Evaluator::new(Config::mr73()).expect("evaluator")
    }

    fn state(t0: Instant) -> InputState {
        let timing = Timing {
            period: 1000 * MS,
            min_interval: 100 * MS,
            stale_timeout: 2000 * MS,
        };
        let thresholds = Thresholds {
            speed_m_per_s: 0.5,
            load_fraction: 0.05,
        };
        let initial = OperatingPoint {
            speed_m_per_s: 0.0,
            load_fraction: 1.0,
        };
        InputState::new(timing, thresholds, initial, t0)
    }

    #[test]
    fn start_then_periodic() {
        let t0 = Instant::now();
        let mut s = state(t0);
        assert_eq!(s.due(t0), Due::Evaluate(Reason::Start));
        assert_eq!(s.next_wake(t0), t0);
        s.mark_evaluated(s.operating_point(), t0);
        assert_eq!(s.due(t0 + 999 * MS), Due::Nothing);
        assert_eq!(s.next_wake(t0 + 10 * MS), t0 + 1000 * MS);
        assert_eq!(s.due(t0 + 1000 * MS), Due::Evaluate(Reason::Periodic));
    }

    #[test]
    fn bad_input_is_rejected_and_never_panics() {
        let e = evaluator();
        let t0 = Instant::now();
        let mut s = state(t0);
        s.mark_evaluated(s.operating_point(), t0);
        let good = s.offer_speed(10.0, t0, &e);
        assert_eq!(good, Ok(Accepted::Value));
        let bad_speeds = [
            f64::NAN,
            -f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            -1.0,
            -1e-300,
            25.000001,
            1e308,
            f64::MAX,
            f64::MIN,
        ];
        for v in bad_speeds {
            let r = s.offer_speed(v, t0, &e).expect_err("rejected");
            assert_eq!(r.input, InputKind::Speed);
            assert!(r.to_string().contains(&v.to_string()), "{r}");
            assert!(s.is_rejecting(InputKind::Speed));
        }
        let bad_loads = [f64::NAN, f64::INFINITY, -0.01, 1.5000001, 1e300];
        for l in bad_loads {
            let r = s.offer_load(l, t0, &e).expect_err("rejected");
            assert_eq!(r.input, InputKind::Load);
            assert!(r.to_string().contains("load"), "{r}");
        }
        // The last good operating point is kept.
        assert_eq!(
            s.operating_point(),
            OperatingPoint {
                speed_m_per_s: 10.0,
                load_fraction: 1.0
            }
        );
        assert_eq!(s.counts(), (15, 1));
        // Edge values are valid; -0.0 is stored as 0.0.
        assert!(s.offer_speed(25.0, t0, &e).is_ok());
        assert!(!s.is_rejecting(InputKind::Speed));
        assert!(s.offer_speed(-0.0, t0, &e).is_ok());
        assert!(s.operating_point().speed_m_per_s.is_sign_positive());
        assert!(s.offer_load(1.5, t0, &e).is_ok());
        assert!(s.offer_load(0.0, t0, &e).is_ok());
        // Every evaluation at any accepted point succeeds.
        let mut e = e;
        assert!(e.evaluate(s.operating_point()).is_ok());
    }

    #[test]
    fn rejection_makes_diagnostics_due_rate_limited() {
        let e = evaluator();
        let t0 = Instant::now();
        let mut s = state(t0);
        s.mark_evaluated(s.operating_point(), t0);
        let _ = s.offer_speed(f64::NAN, t0 + 10 * MS, &e);
        // Within min_interval of the evaluation's diagnostics: wait.
        assert_eq!(s.due(t0 + 10 * MS), Due::Nothing);
        assert_eq!(s.next_wake(t0 + 10 * MS), t0 + 100 * MS);
        assert_eq!(s.due(t0 + 100 * MS), Due::Diagnostics);
        s.mark_diagnostics(t0 + 100 * MS);
        assert_eq!(s.due(t0 + 150 * MS), Due::Nothing);
        assert_eq!(
            s.last_rejection(InputKind::Speed).map(|r| r.value.is_nan()),
            Some(true)
        );
        assert!(s.last_rejection(InputKind::Load).is_none());
        // Still rejecting: still reported. A good value clears it once reported.
        assert_eq!(s.current_rejections().len(), 1);
        assert!(s.offer_speed(1.0, t0 + 160 * MS, &e).is_ok());
        assert!(s.current_rejections().is_empty());
        // A rejection followed at once by a good value is reported by the next diagnostics,
        // and rejections on both inputs are both reported.
        let _ = s.offer_load(-1.0, t0 + 170 * MS, &e);
        assert!(s.offer_load(0.5, t0 + 171 * MS, &e).is_ok());
        let _ = s.offer_speed(99.0, t0 + 172 * MS, &e);
        let inputs: Vec<InputKind> = s.current_rejections().iter().map(|r| r.input).collect();
        assert_eq!(inputs, [InputKind::Speed, InputKind::Load]);
        s.mark_diagnostics(t0 + 200 * MS);
        let inputs: Vec<InputKind> = s.current_rejections().iter().map(|r| r.input).collect();
        assert_eq!(inputs, [InputKind::Speed], "speed is still being rejected");
    }

    #[test]
    fn speed_threshold_and_coalescing() {
        let e = evaluator();
        let t0 = Instant::now();
        let mut s = state(t0);
        s.mark_evaluated(s.operating_point(), t0);
        // Below the threshold: nothing.
        assert!(s.offer_speed(0.4, t0 + 10 * MS, &e).is_ok());
        assert_eq!(s.due(t0 + 200 * MS), Due::Nothing);
        // A burst of 1000 samples: only the latest counts, one evaluation after min_interval.
        for i in 0..1000 {
            let t = t0 + 20 * MS + Duration::from_micros(i * 10);
            assert!(s.offer_speed(5.0 + i as f64 * 1e-3, t, &e).is_ok());
        }
        assert_eq!(s.operating_point().speed_m_per_s, 5.999);
        assert_eq!(s.due(t0 + 50 * MS), Due::Nothing);
        assert_eq!(s.next_wake(t0 + 50 * MS), t0 + 100 * MS);
        assert_eq!(s.due(t0 + 100 * MS), Due::Evaluate(Reason::SpeedChange));
        s.mark_evaluated(s.operating_point(), t0 + 100 * MS);
        assert_eq!(s.due(t0 + 300 * MS), Due::Nothing);
    }

    #[test]
    fn load_threshold_controls_the_model_load() {
        let e = evaluator();
        let t0 = Instant::now();
        let mut s = state(t0);
        s.mark_evaluated(s.operating_point(), t0);
        assert_eq!(s.offer_load(0.97, t0, &e), Ok(Accepted::Value));
        assert_eq!(s.operating_point().load_fraction, 1.0);
        assert_eq!(s.latest_load(), 0.97);
        assert!(!s.load_changed());
        assert_eq!(
            s.offer_load(0.6, t0, &e),
            Ok(Accepted::LoadChanged { from: 1.0, to: 0.6 })
        );
        assert!(s.load_changed());
        assert_eq!(s.operating_point().load_fraction, 0.6);
        assert_eq!(s.due(t0 + 100 * MS), Due::Evaluate(Reason::LoadChange));
        s.mark_evaluated(s.operating_point(), t0 + 100 * MS);
        assert!(!s.load_changed());
        // Drift below the threshold, step by step, accumulates against the model load.
        for l in [0.62, 0.64, 0.66] {
            let _ = s.offer_load(l, t0 + 100 * MS, &e);
        }
        assert!(s.load_changed());
        assert_eq!(s.operating_point().load_fraction, 0.66);
    }

    #[test]
    fn staleness() {
        let e = evaluator();
        let t0 = Instant::now();
        let mut s = state(t0);
        assert!(!s.is_stale(t0 + 2000 * MS));
        assert!(s.is_stale(t0 + 2001 * MS));
        assert_eq!(s.speed_age(t0), None);
        assert!(s.offer_speed(3.0, t0 + 3000 * MS, &e).is_ok());
        assert!(!s.is_stale(t0 + 3000 * MS));
        assert_eq!(s.speed_age(t0 + 3500 * MS), Some(500 * MS));
        // Rejected values do not refresh the speed.
        let _ = s.offer_speed(f64::NAN, t0 + 5000 * MS, &e);
        assert!(s.is_stale(t0 + 5001 * MS));
    }
}
