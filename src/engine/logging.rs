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

/// Where a log line was written, as rcl's `Log` record names it: the source file, the
/// enclosing function and the line. Made by [`site!`](crate::engine::logging::site) at the call.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Site {
    /// Source file, relative to the crate (`src/engine/mod.rs`).
    pub file: &'static str,
    /// The enclosing function's name (`evaluate`).
    pub function: &'static str,
    /// Line in `file`.
    pub line: u32,
}

impl Site {
    /// The site of a marker function `marker_fn` (`…::f`) declared at `file:line`.
    pub fn new(file: &'static str, line: u32, marker_fn: &'static str) -> Site {
        let path = marker_fn.strip_suffix("::f").unwrap_or(marker_fn);
        // A closure adds `::{{closure}}`; rcl's function is the named one, without its path
        // (as `__func__` in rclcpp).
        let path = path.trim_end_matches("::{{closure}}");
        let function = path.rsplit("::").next().unwrap_or(path);
        Site {
            file,
            function,
            line,
        }
    }
}

/// The [`Site`] of the call: the file and line of the macro's use, and the function it is in
/// (from the type name of a marker function declared there).
macro_rules! site {
    () => {{
        fn f() {}
        $crate::engine::logging::Site::new(file!(), line!(), std::any::type_name_of_val(&f))
    }};
}
pub(crate) use site;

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

/// Writes to stderr and, once the node exists, to `/rosout`; the lines written before it
/// exists (the model's start-up) are kept and published when `/rosout` is attached.
pub struct NodeLog {
    name: String,
    rosout: Option<Publisher<Log>>,
    /// Records logged before [`NodeLog::attach`], at most [`MAX_PENDING`].
    pending: Mutex<Vec<Log>>,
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
            pending: Mutex::new(Vec::new()),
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

    /// Also publishes to `/rosout` from now on, starting with the records logged so far.
    pub fn attach(&mut self, rosout: Publisher<Log>) {
        let pending = self
            .pending
            .get_mut()
            .map(std::mem::take)
            .unwrap_or_default();
        for record in pending {
            // As in `log`: a full send window drops the record; stderr had the line.
            let _ = rosout.publish(record);
        }
        self.rosout = Some(rosout);
    }

    /// Logs `msg` at `level`, stamped `stamp`, written at `site`.
    pub fn log(&self, site: Site, level: Level, stamp: Time, msg: &str) {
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
        let record = Log {
            stamp,
            level: level.ros() as u8,
            name: self.name.clone(),
            msg: msg.to_owned(),
            file: site.file.to_owned(),
            function: site.function.to_owned(),
            line: site.line,
        };
        match &self.rosout {
            // A full send window (a stuck reader) drops the record; stderr has the line.
            Some(rosout) => {
                let _ = rosout.publish(record);
            }
            None if self.stderr => {
                if let Ok(mut pending) = self.pending.lock() {
                    if pending.len() < MAX_PENDING {
                        pending.push(record);
                    }
                }
            }
            None => {}
        }
    }

    /// [`Level::Info`].
    pub fn info(&self, site: Site, stamp: Time, msg: &str) {
        self.log(site, Level::Info, stamp, msg);
    }

    /// [`Level::Warn`].
    pub fn warn(&self, site: Site, stamp: Time, msg: &str) {
        self.log(site, Level::Warn, stamp, msg);
    }

    /// [`Level::Error`].
    pub fn error(&self, site: Site, stamp: Time, msg: &str) {
        self.log(site, Level::Error, stamp, msg);
    }
}

/// Most records kept for `/rosout` before it exists (the start-up lines are a handful).
pub const MAX_PENDING: usize = 64;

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
        log.info(site!(), Time::from_nanos(1), "hello");
        log.warn(site!(), Time::ZERO, "careful");
        log.error(site!(), Time::ZERO, "failed");
        log.log(site!(), Level::Debug, Time::ZERO, "detail");
    }

    #[test]
    fn a_site_names_the_file_function_and_line_of_the_call() {
        let here = site!();
        assert_eq!(here.file, "src/engine/logging.rs");
        assert_eq!(
            here.function,
            "a_site_names_the_file_function_and_line_of_the_call"
        );
        assert_eq!(here.line, line!() - 6);
        let in_closure = (|| site!())();
        assert_eq!(in_closure.function, here.function);
    }
}
