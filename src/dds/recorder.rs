//! The `--record PATH` sink: an [`Outputs`] that writes every input the node receives and every
//! message it publishes to a rosbag2 MCAP bag through [`BagWriter`].
//!
//! How it fits: [`crate::dds::startup`] creates a [`Recorder`] before the node starts (so an
//! unwritable or non-empty PATH is a start-up error naming the path) and hands it to
//! [`crate::dds::node::run`] as an extra sink. Log time is the wall time the node received or
//! published the message; publish time is the header stamp (the log time for `Float64` and
//! `/clock`, which have no header). Each topic is registered with its offered QoS from
//! [`qos::endpoints`]. [`Outputs::tick`] (1 Hz) flushes, [`Outputs::finish`] closes the bag
//! (SIGINT/SIGTERM included). A write failure is returned as an [`OutputError`], which the node
//! turns into an ERROR diagnostic; the bag keeps what was flushed before it.

use std::path::Path;
use std::time::Instant;

use ros2_client::builtin_interfaces::Time;

use crate::bag::metadata::Qos;
use crate::bag::{BagError, BagWriter, Topic};

use crate::engine::outputs::{Message, OutputError, Outputs, Record};
use crate::msg::{
    Clock, DiagnosticArray, Float64, Imu, RideAdvice, RideComfort, RideComfortEn12299,
    RideExposure, RideMeasured, RideModes, RideRms, RideTyres,
};
use crate::node_config::qos;
use crate::node_config::settings::Topics;

fn nanos(t: &Time) -> u64 {
    t.to_nanos().max(0) as u64
}

struct Handles {
    speed: Topic<Float64>,
    load: Topic<Float64>,
    clock: Option<Topic<Clock>>,
    comfort: Topic<RideComfort>,
    rms: Topic<RideRms>,
    advice: Topic<RideAdvice>,
    exposure: Topic<RideExposure>,
    modes: Topic<RideModes>,
    diagnostics: Topic<DiagnosticArray>,
    imu: Topic<Imu>,
    measured: Topic<RideMeasured>,
    en12299: Topic<RideComfortEn12299>,
    bogie_front_imu: Topic<Imu>,
    bogie_rear_imu: Topic<Imu>,
    tyres: Topic<RideTyres>,
}

/// Records the node's traffic to a bag.
pub struct Recorder {
    writer: Option<BagWriter>,
    topics: Topics,
    handles: Handles,
    /// Why the recording stopped, once it has.
    stopped: Option<String>,
}

impl Recorder {
    /// Creates the bag `dir` (new or empty) and registers the node's topics with their QoS.
    pub fn create(dir: &Path, topics: &Topics, use_sim_time: bool) -> Result<Recorder, BagError> {
        let mut w = BagWriter::create(dir)?;
        let eps = qos::endpoints(topics, use_sim_time);
        let qos_of = |topic: &str| {
            eps.iter()
                .find(|e| e.topic == topic)
                .map_or(Qos::rmw_default(), |e| qos::bag_qos(&e.qos))
        };
        let handles = Handles {
            speed: w.add_topic(&topics.speed, qos_of(&topics.speed))?,
            load: w.add_topic(&topics.load, qos_of(&topics.load))?,
            clock: if use_sim_time {
                Some(w.add_topic(&topics.clock, qos_of(&topics.clock))?)
            } else {
                None
            },
            comfort: w.add_topic(&topics.comfort, qos_of(&topics.comfort))?,
            rms: w.add_topic(&topics.rms, qos_of(&topics.rms))?,
            advice: w.add_topic(&topics.advice, qos_of(&topics.advice))?,
            exposure: w.add_topic(&topics.exposure, qos_of(&topics.exposure))?,
            modes: w.add_topic(&topics.modes, qos_of(&topics.modes))?,
            diagnostics: w.add_topic(&topics.diagnostics, qos_of(&topics.diagnostics))?,
            imu: w.add_topic(&topics.imu, qos_of(&topics.imu))?,
            measured: w.add_topic(&topics.measured, qos_of(&topics.measured))?,
            en12299: w.add_topic(&topics.en12299, qos_of(&topics.en12299))?,
            bogie_front_imu: w
                .add_topic(&topics.bogie_front_imu, qos_of(&topics.bogie_front_imu))?,
            bogie_rear_imu: w.add_topic(&topics.bogie_rear_imu, qos_of(&topics.bogie_rear_imu))?,
            tyres: w.add_topic(&topics.tyres, qos_of(&topics.tyres))?,
        };
        w.flush()?;
        Ok(Recorder {
            writer: Some(w),
            topics: topics.clone(),
            handles,
            stopped: None,
        })
    }

    fn write(&mut self, r: &Record<'_>) -> Result<(), OutputError> {
        if let Some(e) = self.stopped_error() {
            return Err(e);
        }
        let Some(w) = self.writer.as_mut() else {
            return Err(OutputError::new("record", "the bag is already closed"));
        };
        let log = nanos(&r.wall_time);
        let h = &self.handles;
        let result = match r.message {
            Message::Speed(m) if r.topic == self.topics.speed => w.write(h.speed, log, log, m),
            Message::Load(m) if r.topic == self.topics.load => w.write(h.load, log, log, m),
            Message::Speed(_) | Message::Load(_) => Ok(()),
            Message::Clock(m) => match h.clock {
                Some(t) => w.write(t, log, log, m),
                None => Ok(()),
            },
            Message::Comfort(m) => w.write(h.comfort, log, nanos(&m.header.stamp), m),
            Message::Rms(m) => w.write(h.rms, log, nanos(&m.header.stamp), m),
            Message::Advice(m) => w.write(h.advice, log, nanos(&m.header.stamp), m),
            Message::Exposure(m) => w.write(h.exposure, log, nanos(&m.header.stamp), m),
            Message::Modes(m) => w.write(h.modes, log, nanos(&m.header.stamp), m),
            Message::Diagnostics(m) => w.write(h.diagnostics, log, nanos(&m.header.stamp), m),
            Message::Imu(m) => {
                let topic = match r.topic {
                    t if t == self.topics.bogie_front_imu => h.bogie_front_imu,
                    t if t == self.topics.bogie_rear_imu => h.bogie_rear_imu,
                    _ => h.imu,
                };
                w.write(topic, log, nanos(&m.header.stamp), m)
            }
            Message::Measured(m) => w.write(h.measured, log, nanos(&m.header.stamp), m),
            Message::En12299(m) => w.write(h.en12299, log, nanos(&m.header.stamp), m),
            Message::Tyres(m) => w.write(h.tyres, log, nanos(&m.header.stamp), m),
        };
        result.map_err(|e| self.stop(e))
    }

    /// Stops the recording after its first failure (disk full, file size limit): the writer
    /// is dropped, every later call reports the same error, and the node goes on. The bag holds
    /// everything up to the last flush; the error says how to make a finished copy.
    fn stop(&mut self, e: BagError) -> OutputError {
        let dir = self.writer.take().map(|w| w.dir().to_path_buf());
        let text = match dir {
            Some(dir) => format!(
                "recording stopped: {e}; {} holds every message up to the last flush (our replay reads it as is; for other readers: metro_ride bag recover {} OUT_DIR)",
                dir.display(),
                dir.display()
            ),
            None => e.to_string(),
        };
        self.stopped = Some(text.clone());
        OutputError::new("record", text)
    }

    fn stopped_error(&self) -> Option<OutputError> {
        self.stopped
            .as_ref()
            .map(|t| OutputError::new("record", t.clone()))
    }
}

impl Outputs for Recorder {
    fn name(&self) -> &str {
        "record"
    }

    fn received(&mut self, record: &Record<'_>) -> Result<(), OutputError> {
        self.write(record)
    }

    fn published(&mut self, record: &Record<'_>) -> Result<(), OutputError> {
        self.write(record)
    }

    fn tick(&mut self) -> Result<(), OutputError> {
        if let Some(e) = self.stopped_error() {
            return Err(e);
        }
        let result = match self.writer.as_mut() {
            Some(w) => w.flush_if_due(Instant::now()).map(|_| ()),
            None => Ok(()),
        };
        result.map_err(|e| self.stop(e))
    }

    fn finish(&mut self) -> Result<(), OutputError> {
        if let Some(e) = self.stopped_error() {
            return Err(e);
        }
        match self.writer.take() {
            Some(w) => w
                .finish()
                .map(|_| ())
                .map_err(|e| OutputError::new("record", e)),
            None => Ok(()),
        }
    }
}
