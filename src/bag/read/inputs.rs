//! The replay inputs of a bag: every `std_msgs/msg/Float64` sample of the speed and load
//! topics, in log-time order ([`read_float64_topics`]), and optionally the floor IMU's
//! `sensor_msgs/msg/Imu` messages ([`read_input_topics`]).

use std::collections::BTreeMap;
use std::path::Path;

use super::{BagReader, ChannelInfo, RawMessage};
use crate::bag::{BagError, Damage};
use crate::msg::{from_cdr, Float64, Imu, RosMessage};

/// One input value: the message's topic (index into [`InputLog::topics`]), log time, value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InputSample {
    /// Index of the topic in [`InputLog::topics`].
    pub topic_index: usize,
    /// Log (receive) time, ns.
    pub log_time_ns: u64,
    /// The `std_msgs/msg/Float64` value, unchecked (NaN, negative, spikes pass through).
    pub value: f64,
}

/// One IMU message and its log (receive) time, ns.
#[derive(Debug, Clone, PartialEq)]
pub struct ImuInput {
    pub log_time_ns: u64,
    pub message: Imu,
}

/// The input messages of a bag, ready for a deterministic replay.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct InputLog {
    /// The input topics asked for, in the order given.
    pub topics: Vec<String>,
    /// The samples in log-time order, ties in file order.
    pub samples: Vec<InputSample>,
    /// The IMU topic asked for, if any.
    pub imu_topic: Option<String>,
    /// Its messages in log-time order, ties in file order.
    pub imu: Vec<ImuInput>,
    /// Messages on other topics, skipped, counted per topic.
    pub skipped: BTreeMap<String, u64>,
    /// Where the bag was damaged, if it was; the samples are those read before it.
    pub damage: Option<Damage>,
}

impl InputLog {
    pub(super) fn new(topics: &[&str]) -> InputLog {
        InputLog {
            topics: topics.iter().map(|t| (*t).to_owned()).collect(),
            ..InputLog::default()
        }
    }

    /// Number of samples read for topic `topic_index`.
    pub fn count(&self, topic_index: usize) -> usize {
        self.samples
            .iter()
            .filter(|s| s.topic_index == topic_index)
            .count()
    }

    /// One line on the skipped topics, e.g. `skipped 80 messages on 2 other topics:
    /// /diagnostics (40), /ride/comfort (40)`.
    pub fn skipped_summary(&self) -> Option<String> {
        if self.skipped.is_empty() {
            return None;
        }
        let total: u64 = self.skipped.values().sum();
        let list: Vec<String> = self
            .skipped
            .iter()
            .map(|(topic, n)| format!("{topic} ({n})"))
            .collect();
        Some(format!(
            "skipped {total} messages on {} other topics: {}",
            self.skipped.len(),
            list.join(", ")
        ))
    }

    /// One line on the damage, if any, saying what is still used.
    pub fn damage_warning(&self) -> Option<String> {
        self.damage.as_ref().map(|d| {
            format!(
                "bag damaged {d}; using the {} input messages read before the damage",
                self.samples.len()
            )
        })
    }

    pub(super) fn take(&mut self, msg: RawMessage) -> Result<(), BagError> {
        if self.imu_topic.as_deref() == Some(msg.topic()) {
            return self.take_imu(msg);
        }
        let Some(topic_index) = self.topics.iter().position(|t| t == msg.topic()) else {
            *self.skipped.entry(msg.topic().to_owned()).or_default() += 1;
            return Ok(());
        };
        check_float64_channel(&msg.channel)?;
        let value = from_cdr::<Float64>(&msg.data).map_err(|e| BagError::Payload {
            topic: msg.topic().to_owned(),
            log_time_ns: msg.log_time_ns,
            type_name: Float64::TYPE_NAME.into(),
            reason: e.to_string(),
        })?;
        self.samples.push(InputSample {
            topic_index,
            log_time_ns: msg.log_time_ns,
            value: value.data,
        });
        Ok(())
    }

    fn take_imu(&mut self, msg: RawMessage) -> Result<(), BagError> {
        if msg.channel.schema_name != Imu::TYPE_NAME || msg.channel.message_encoding != "cdr" {
            return Err(BagError::WrongType {
                topic: msg.topic().to_owned(),
                expected: Imu::TYPE_NAME,
                found: msg.channel.schema_name.clone(),
                encoding: msg.channel.message_encoding.clone(),
            });
        }
        let message = from_cdr::<Imu>(&msg.data).map_err(|e| BagError::Payload {
            topic: msg.topic().to_owned(),
            log_time_ns: msg.log_time_ns,
            type_name: Imu::TYPE_NAME.into(),
            reason: e.to_string(),
        })?;
        self.imu.push(ImuInput {
            log_time_ns: msg.log_time_ns,
            message,
        });
        Ok(())
    }
}

/// Reads the `std_msgs/msg/Float64` messages of `topics` from the bag at `path`, in log-time
/// order. Other topics are counted in [`InputLog::skipped`]; an input topic of another type is
/// an error naming it; damage ends the log early and is kept in [`InputLog::damage`].
pub fn read_float64_topics(path: impl AsRef<Path>, topics: &[&str]) -> Result<InputLog, BagError> {
    read_input_topics(path, topics, None)
}

/// [`read_float64_topics`], and the `sensor_msgs/msg/Imu` messages of `imu_topic` into
/// [`InputLog::imu`] (a message of another type on it is an error naming it).
pub fn read_input_topics(
    path: impl AsRef<Path>,
    topics: &[&str],
    imu_topic: Option<&str>,
) -> Result<InputLog, BagError> {
    let reader = BagReader::open(path)?;
    for channel in reader.channels() {
        if topics.contains(&channel.topic.as_str()) {
            check_float64_channel(&channel)?;
        }
    }
    let mut log = InputLog::new(topics);
    log.imu_topic = imu_topic.map(str::to_owned);
    for item in reader.into_messages() {
        match item {
            Ok(msg) => log.take(msg)?,
            Err(BagError::Damaged { damage, .. }) => log.damage = Some(damage),
            Err(err) => return Err(err),
        }
    }
    Ok(log)
}

pub(super) fn check_float64_channel(channel: &ChannelInfo) -> Result<(), BagError> {
    if channel.schema_name == Float64::TYPE_NAME && channel.message_encoding == "cdr" {
        return Ok(());
    }
    Err(BagError::WrongType {
        topic: channel.topic.clone(),
        expected: Float64::TYPE_NAME,
        found: channel.schema_name.clone(),
        encoding: channel.message_encoding.clone(),
    })
}
