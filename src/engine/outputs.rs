//! The node's output seam: an [`Outputs`] sink sees every input the node receives, every
//! message it publishes and every evaluation.
//!
//! How it fits: the node never calls a DDS publisher directly; it hands each message to its
//! [`Fanout`] of sinks. The DDS node adds the sink that publishes to DDS, one prints to the
//! terminal ([`console`](crate::engine::console), for `--demo` and `stdout_format`), and the
//! bag recorder (`--record PATH`, wrapping `bag::record::BagWriter`) plugs in as one more sink:
//! it implements [`Outputs::received`] and [`Outputs::published`] to write both directions,
//! [`Outputs::tick`] to flush once a second and [`Outputs::finish`] to close the bag on
//! shutdown (SIGINT/SIGTERM included). [`crate::node_config::qos::endpoints`] gives it each topic's
//! type and offered QoS.
//!
//! Status: a sink with a state of its own worth watching (a network link) reports it with
//! [`Outputs::status`]; the engine adds every such status to its `/diagnostics` after its own.
//!
//! Errors: a sink returns [`OutputError`]; the fan-out still delivers to the other sinks, and
//! the node reports the failure as an ERROR diagnostic and a log line (once per distinct
//! error), then keeps running.

use std::time::Duration;

use ros2_client::builtin_interfaces::Time;

use crate::evaluate::RideReport;

use crate::engine::input::Reason;
use crate::msg::{
    Clock, DiagnosticArray, DiagnosticStatus, Float64, Imu, RideAdvice, RideComfort,
    RideComfortEn12299, RideExposure, RideMeasured, RideModes, RideRms, RideTyres,
};

/// One message of the node, borrowed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Message<'a> {
    /// Received on the speed topic.
    Speed(&'a Float64),
    /// Received on the load topic.
    Load(&'a Float64),
    /// Received on `/clock`.
    Clock(&'a Clock),
    /// Received from an IMU: the floor's, or a bogie's (the record's topic says which).
    Imu(&'a Imu),
    /// Published comfort rating.
    Comfort(&'a RideComfort),
    /// Published rms values.
    Rms(&'a RideRms),
    /// Published speed advice.
    Advice(&'a RideAdvice),
    /// Published daily exposure.
    Exposure(&'a RideExposure),
    /// Published modes.
    Modes(&'a RideModes),
    /// Published diagnostics.
    Diagnostics(&'a DiagnosticArray),
    /// Published measured-against-predicted window.
    Measured(&'a RideMeasured),
    /// Published EN 12299 comfort (a continuous-comfort reading, every second of IMU stamps).
    En12299(&'a RideComfortEn12299),
    /// Published tyre estimate (every `tyres.period_s` of IMU stamps).
    Tyres(&'a RideTyres),
}

/// A message with its topic and the wall-clock time the node received or published it (the
/// rosbag2 log time; the message's own stamp, if any, is inside it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Record<'a> {
    /// Resolved topic name.
    pub topic: &'a str,
    /// Wall-clock receive or publish time.
    pub wall_time: Time,
    /// The message.
    pub message: Message<'a>,
}

/// One evaluation, after its messages were published.
#[derive(Debug, Clone, Copy)]
pub struct Evaluation<'a> {
    /// The library's result.
    pub report: &'a RideReport,
    /// The published comfort message.
    pub comfort: &'a RideComfort,
    /// The published rms message.
    pub rms: &'a RideRms,
    /// Why it ran.
    pub reason: Reason,
    /// Time since the node started.
    pub since_start: Duration,
}

/// A failure of one sink.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("output {sink}: {message}")]
pub struct OutputError {
    /// The sink's name.
    pub sink: String,
    /// What failed.
    pub message: String,
}

impl OutputError {
    /// An error of `sink`.
    pub fn new(sink: &str, message: impl std::fmt::Display) -> OutputError {
        OutputError {
            sink: sink.to_string(),
            message: message.to_string(),
        }
    }
}

/// A destination for the node's traffic. Every method but `name` and `published` has a
/// do-nothing default.
pub trait Outputs {
    /// Short name for errors and logs.
    fn name(&self) -> &str;

    /// An input message the node received (before validation).
    fn received(&mut self, _record: &Record<'_>) -> Result<(), OutputError> {
        Ok(())
    }

    /// A message the node emits.
    fn published(&mut self, record: &Record<'_>) -> Result<(), OutputError>;

    /// An evaluation whose comfort and rms messages were just emitted.
    fn evaluated(&mut self, _evaluation: &Evaluation<'_>) -> Result<(), OutputError> {
        Ok(())
    }

    /// Called at least once a second (e.g. to flush a recording).
    fn tick(&mut self) -> Result<(), OutputError> {
        Ok(())
    }

    /// Called once at shutdown.
    fn finish(&mut self) -> Result<(), OutputError> {
        Ok(())
    }

    /// The sink's own diagnostic status, if it has one; asked once per `/diagnostics`.
    fn status(&mut self) -> Option<DiagnosticStatus> {
        None
    }
}

/// Several sinks in order.
#[derive(Default)]
pub struct Fanout {
    sinks: Vec<Box<dyn Outputs>>,
}

impl Fanout {
    /// No sinks.
    pub fn new() -> Fanout {
        Fanout::default()
    }

    /// Adds a sink at the end.
    pub fn push(&mut self, sink: Box<dyn Outputs>) {
        self.sinks.push(sink);
    }

    /// Number of sinks.
    pub fn len(&self) -> usize {
        self.sinks.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.sinks.is_empty()
    }

    /// The statuses of the sinks that report one, in sink order.
    pub fn statuses(&mut self) -> Vec<DiagnosticStatus> {
        self.sinks.iter_mut().filter_map(|s| s.status()).collect()
    }

    /// Calls `f` on every sink; the first error is returned after all were called.
    fn each(
        &mut self,
        mut f: impl FnMut(&mut dyn Outputs) -> Result<(), OutputError>,
    ) -> Result<(), OutputError> {
        let mut first = None;
        for sink in &mut self.sinks {
            if let Err(e) = f(sink.as_mut()) {
                first.get_or_insert(e);
            }
        }
        first.map_or(Ok(()), Err)
    }
}

impl Outputs for Fanout {
    fn name(&self) -> &str {
        "fanout"
    }
    fn received(&mut self, record: &Record<'_>) -> Result<(), OutputError> {
        self.each(|s| s.received(record))
    }
    fn published(&mut self, record: &Record<'_>) -> Result<(), OutputError> {
        self.each(|s| s.published(record))
    }
    fn evaluated(&mut self, evaluation: &Evaluation<'_>) -> Result<(), OutputError> {
        self.each(|s| s.evaluated(evaluation))
    }
    fn tick(&mut self) -> Result<(), OutputError> {
        self.each(|s| s.tick())
    }
    fn finish(&mut self) -> Result<(), OutputError> {
        self.each(|s| s.finish())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::cell::RefCell;
    use std::rc::Rc;

    struct Probe {
        name: &'static str,
        fail: bool,
        log: Rc<RefCell<Vec<String>>>,
    }

    impl Outputs for Probe {
        fn name(&self) -> &str {
            self.name
        }
        fn received(&mut self, r: &Record<'_>) -> Result<(), OutputError> {
            self.log
                .borrow_mut()
                .push(format!("{} in {}", self.name, r.topic));
            Ok(())
        }
        fn published(&mut self, r: &Record<'_>) -> Result<(), OutputError> {
            self.log
                .borrow_mut()
                .push(format!("{} out {}", self.name, r.topic));
            if self.fail {
                Err(OutputError::new(self.name, "disk full"))
            } else {
                Ok(())
            }
        }
    }

    #[test]
    fn fanout_reaches_every_sink_and_reports_the_first_error() {
        let log = Rc::new(RefCell::new(Vec::new()));
        let mut f = Fanout::new();
        for (name, fail) in [("a", true), ("b", true), ("c", false)] {
            f.push(Box::new(Probe {
                name,
                fail,
                log: Rc::clone(&log),
            }));
        }
        assert_eq!(f.len(), 3);
        let speed = Float64 { data: 1.0 };
        let rec = Record {
            topic: "/train/speed",
            wall_time: Time::ZERO,
            message: Message::Speed(&speed),
        };
        assert_eq!(f.received(&rec), Ok(()));
        let e = f.published(&rec).expect_err("a fails");
        assert_eq!(e.to_string(), "output a: disk full");
        assert_eq!(
            *log.borrow(),
            [
                "a in /train/speed",
                "b in /train/speed",
                "c in /train/speed",
                "a out /train/speed",
                "b out /train/speed",
                "c out /train/speed"
            ]
        );
        assert_eq!(f.tick(), Ok(()));
        assert_eq!(f.finish(), Ok(()));
    }
}
