//! The node's log: every line goes to stderr in rclcpp's console format and to `/rosout`
//! (`rcl_interfaces/msg/Log`, through the node's own `/rosout` publisher, stamped with the
//! node's time), plus [`Throttle`] to keep a flood of bad input from flooding the log.
//!
//! How it fits: the node logs start-up (settings, discovery, topics), load changes, rejected
//! inputs (throttled), staleness changes, failures and shutdown. stdout stays free for the
//! evaluation lines of [`crate::engine::console`].

use std::io::Write;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use ros2_client::builtin_interfaces::Time;
use ros2_client::log::{Log, LogLevel};
use ros2_client::Publisher;

/// Severity of a log line.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Level {
    /// Debug.
    Debug,
    /// Information.
    Info,
    /// Something is off but the node copes.
    Warn,
    /// Something failed.
    Error,
}

impl Level {
    fn tag(self) -> &'static str {
        match self {
            Level::Debug => "DEBUG",
            Level::Info => "INFO",
            Level::Warn => "WARN",
            Level::Error => "ERROR",
        }
    }

    fn ros(self) -> LogLevel {
        match self {
            Level::Debug => LogLevel::Debug,
            Level::Info => LogLevel::Info,
            Level::Warn => LogLevel::Warn,
            Level::Error => LogLevel::Error,
        }
    }
}

/// Writes to stderr and, once the node exists, to `/rosout`.
pub struct NodeLog {
    name: String,
    rosout: Option<Publisher<Log>>,
    stderr: bool,
    /// Every line, kept for a test (see [`NodeLog::capturing`]).
    capture: Option<Arc<Mutex<Vec<String>>>>,
}

impl NodeLog {
    /// A log for the node `name` (its base name, as rclcpp's logger name), stderr only.
    pub fn new(name: &str) -> NodeLog {
        NodeLog {
            name: name.to_string(),
            rosout: None,
            stderr: true,
            capture: None,
        }
    }

    /// A log that keeps its lines (without the stamp) in the returned list instead of writing
    /// them, for tests of what the node logs.
    pub fn capturing(name: &str) -> (NodeLog, Arc<Mutex<Vec<String>>>) {
        let lines = Arc::new(Mutex::new(Vec::new()));
        let log = NodeLog {
            stderr: false,
            capture: Some(Arc::clone(&lines)),
            ..NodeLog::new(name)
        };
        (log, lines)
    }

    /// A log that writes nothing (bag replay: the node's decisions without its log lines).
    pub fn quiet(name: &str) -> NodeLog {
        NodeLog {
            stderr: false,
            ..NodeLog::new(name)
        }
    }

    /// Also publishes to `/rosout` from now on.
    pub fn attach(&mut self, rosout: Publisher<Log>) {
        self.rosout = Some(rosout);
    }

    /// Logs `msg` at `level`, stamped `stamp`.
    pub fn log(&self, level: Level, stamp: Time, msg: &str) {
        if let Some(lines) = &self.capture {
            if let Ok(mut l) = lines.lock() {
                l.push(format!("[{}] {msg}", level.tag()));
            }
        }
        if !self.stderr && self.rosout.is_none() {
            return;
        }
        let secs = stamp.to_nanos() as f64 * 1e-9;
        let line = format!("[{}] [{secs:.9}] [{}]: {msg}\n", level.tag(), self.name);
        if self.stderr {
            let _ = std::io::stderr().write_all(line.as_bytes());
        }
        if let Some(rosout) = &self.rosout {
            // A full send window (a stuck reader) drops the record; stderr has the line.
            let _ = rosout.publish(Log {
                stamp,
                level: level.ros() as u8,
                name: self.name.clone(),
                msg: msg.to_owned(),
                file: file!().to_owned(),
                function: "metro_ride_node".to_owned(),
                line: line!(),
            });
        }
    }

    /// [`Level::Info`].
    pub fn info(&self, stamp: Time, msg: &str) {
        self.log(Level::Info, stamp, msg);
    }

    /// [`Level::Warn`].
    pub fn warn(&self, stamp: Time, msg: &str) {
        self.log(Level::Warn, stamp, msg);
    }

    /// [`Level::Error`].
    pub fn error(&self, stamp: Time, msg: &str) {
        self.log(Level::Error, stamp, msg);
    }
}

/// Lets an event through at most once per interval and counts the ones held back.
#[derive(Debug, Clone)]
pub struct Throttle {
    interval: Duration,
    last: Option<Instant>,
    held: u64,
}

impl Throttle {
    /// At most one event per `interval`.
    pub fn new(interval: Duration) -> Throttle {
        Throttle {
            interval,
            last: None,
            held: 0,
        }
    }

    /// `Some(n)` if the event at `now` may be logged, `n` being how many were held back since
    /// the last one; `None` if it is held back.
    pub fn allow(&mut self, now: Instant) -> Option<u64> {
        let open = self
            .last
            .is_none_or(|t| now.saturating_duration_since(t) >= self.interval);
        if open {
            self.last = Some(now);
            Some(std::mem::take(&mut self.held))
        } else {
            self.held += 1;
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn throttle_counts_what_it_holds_back() {
        let t0 = Instant::now();
        let s = Duration::from_secs(1);
        let mut t = Throttle::new(s);
        assert_eq!(t.allow(t0), Some(0));
        for i in 1..=5 {
            assert_eq!(t.allow(t0 + Duration::from_millis(i * 100)), None);
        }
        assert_eq!(t.allow(t0 + s), Some(5));
        assert_eq!(t.allow(t0 + s), None);
        assert_eq!(t.allow(t0 + 2 * s), Some(1));
    }

    #[test]
    fn log_without_rosout_only_prints() {
        let log = NodeLog::new("metro_ride");
        log.info(Time::from_nanos(1), "hello");
        log.warn(Time::ZERO, "careful");
        log.error(Time::ZERO, "failed");
        log.log(Level::Debug, Time::ZERO, "detail");
    }
}
