//! The time the node stamps its outputs with: wall time, or simulated time from `/clock`
//! (`rosgraph_msgs/msg/Clock`) when `use_sim_time` is true, so the stamps follow a replayed
//! bag (`ros2 bag play --clock`).
//!
//! How it fits: the node feeds every `/clock` message to [`TimeSource::on_clock`] and stamps
//! headers, diagnostics and `/rosout` entries with [`TimeSource::now`]. As in rclcpp, simulated
//! time is zero until the first `/clock` message and then follows the `/clock` messages
//! exactly, including a jump back (a bag played again). Scheduling (evaluation rate, staleness)
//! stays on the monotonic clock: it is about the process, not the data.
//!
//! Honest clocks: a `/clock` stamp of zero or before the Unix epoch is refused (the latest good
//! one is kept, and the engine logs a throttled WARN), and a simulated clock that has not
//! advanced for `stale_timeout_s` of monotonic time (or never arrived) is reported by
//! [`TimeSource::stalled`], which the engine turns into a WARN on `/diagnostics`.

use std::time::{Duration, Instant};

use ros2_client::builtin_interfaces::Time;

/// Wall or simulated time.
#[derive(Debug, Clone, PartialEq)]
pub enum TimeSource {
    /// The system clock.
    Wall,
    /// The latest `/clock` time (`None` before the first one).
    Sim {
        /// Latest clock value received.
        latest: Option<Time>,
        /// When (monotonic) the clock last moved forward, or the source was created.
        advanced_at: Instant,
    },
}

/// A `/clock` stamp that is not a time (zero, or before 1970).
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error(
    "/clock stamp {ns} ns refused: must be after the Unix epoch (> 0); keeping the last good time"
)]
pub struct ClockRefused {
    /// The stamp, ns.
    pub ns: i64,
}

impl TimeSource {
    /// Simulated if `use_sim_time`, else wall; `now` starts the stall watch.
    pub fn new(use_sim_time: bool, now: Instant) -> TimeSource {
        if use_sim_time {
            TimeSource::Sim {
                latest: None,
                advanced_at: now,
            }
        } else {
            TimeSource::Wall
        }
    }

    /// Whether `/clock` is used.
    pub fn is_simulated(&self) -> bool {
        matches!(self, TimeSource::Sim { .. })
    }

    /// Takes a `/clock` value received at `now` (ignored in wall mode). A stamp at or before
    /// the Unix epoch is refused and changes nothing.
    pub fn on_clock(&mut self, t: Time, now: Instant) -> Result<(), ClockRefused> {
        if let TimeSource::Sim {
            latest,
            advanced_at,
        } = self
        {
            let ns = t.to_nanos();
            if ns <= 0 {
                return Err(ClockRefused { ns });
            }
            if latest.is_none_or(|l| l.to_nanos() != ns) {
                *advanced_at = now;
            }
            *latest = Some(t);
        }
        Ok(())
    }

    /// The current time for stamps.
    pub fn now(&self) -> Time {
        match self {
            TimeSource::Wall => Time::now(),
            TimeSource::Sim { latest, .. } => latest.unwrap_or(Time::ZERO),
        }
    }

    /// Whether simulated time is in use but no `/clock` arrived yet.
    pub fn waiting_for_clock(&self) -> bool {
        matches!(self, TimeSource::Sim { latest: None, .. })
    }

    /// With simulated time, a description of the stall when the clock has not moved (or not
    /// arrived) for longer than `timeout` at `now`; `None` otherwise.
    pub fn stalled(&self, now: Instant, timeout: Duration) -> Option<String> {
        let TimeSource::Sim {
            latest,
            advanced_at,
        } = self
        else {
            return None;
        };
        let age = now.saturating_duration_since(*advanced_at);
        if age <= timeout {
            return None;
        }
        let age = age.as_secs_f64();
        Some(match latest {
            None => format!("no /clock received for {age:.1} s (use_sim_time)"),
            Some(t) => format!(
                "/clock stalled: stuck at {:.3} s for {age:.1} s (use_sim_time)",
                seconds(t)
            ),
        })
    }
}

/// A [`Time`] as seconds, for logs and the terminal.
pub fn seconds(t: &Time) -> f64 {
    t.to_nanos() as f64 * 1e-9
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wall_time_is_now() {
        let c = TimeSource::new(false, Instant::now());
        assert!(!c.is_simulated());
        let before = Time::now().to_nanos();
        let t = c.now().to_nanos();
        assert!(t >= before && t - before < 1_000_000_000);
        let mut c = c;
        assert_eq!(c.on_clock(Time::from_nanos(5), Instant::now()), Ok(()));
        assert!(c.now().to_nanos() >= before);
        assert_eq!(c.stalled(Instant::now(), Duration::ZERO), None);
    }

    #[test]
    fn sim_time_follows_clock() {
        let t0 = Instant::now();
        let mut c = TimeSource::new(true, t0);
        assert!(c.is_simulated() && c.waiting_for_clock());
        assert_eq!(c.now(), Time::ZERO);
        let _ = c.on_clock(Time::from_nanos(1_700_000_000_500_000_000), t0);
        assert!(!c.waiting_for_clock());
        assert_eq!(c.now().to_nanos(), 1_700_000_000_500_000_000);
        let _ = c.on_clock(Time::from_nanos(42), t0); // a bag restarted
        assert_eq!(c.now().to_nanos(), 42);
        assert_eq!(seconds(&Time::from_nanos(1_500_000_000)), 1.5);
    }

    #[test]
    fn zero_and_negative_stamps_are_refused_and_the_last_good_time_kept() {
        let t0 = Instant::now();
        let mut c = TimeSource::new(true, t0);
        for ns in [0, -1, -1_700_000_000_000_000_000] {
            let e = c.on_clock(Time::from_nanos(ns), t0).expect_err("refused");
            assert_eq!(e.ns, ns);
            assert!(c.waiting_for_clock());
        }
        let _ = c.on_clock(Time::from_nanos(7_000_000_000), t0);
        assert!(c.on_clock(Time::ZERO, t0).is_err());
        assert_eq!(c.now().to_nanos(), 7_000_000_000);
    }

    #[test]
    fn a_clock_that_stops_or_never_comes_is_stalled() {
        let t0 = Instant::now();
        let timeout = Duration::from_secs(3);
        let mut c = TimeSource::new(true, t0);
        assert_eq!(c.stalled(t0 + Duration::from_secs(2), timeout), None);
        let never = c
            .stalled(t0 + Duration::from_secs(4), timeout)
            .expect("stalled");
        assert!(never.contains("no /clock received for 4.0 s"), "{never}");
        let _ = c.on_clock(
            Time::from_nanos(10_000_000_000),
            t0 + Duration::from_secs(5),
        );
        // The same stamp again is not progress.
        let _ = c.on_clock(
            Time::from_nanos(10_000_000_000),
            t0 + Duration::from_secs(7),
        );
        assert_eq!(c.stalled(t0 + Duration::from_secs(8), timeout), None);
        let stuck = c
            .stalled(t0 + Duration::from_secs(9), timeout)
            .expect("stalled");
        assert!(stuck.contains("stuck at 10.000 s for 4.0 s"), "{stuck}");
        let _ = c.on_clock(
            Time::from_nanos(11_000_000_000),
            t0 + Duration::from_secs(9),
        );
        assert_eq!(c.stalled(t0 + Duration::from_secs(9), timeout), None);
    }
}
