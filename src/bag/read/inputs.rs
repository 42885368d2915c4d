//! The replay inputs of a bag: every `std_msgs/msg/Float64` sample of the speed and load
//! topics and optionally the floor IMU's `sensor_msgs/msg/Imu` messages, in log-time order.
//!
//! Two ways to have them: streamed ([`InputBag`]: a first pass counts the inputs and checks
//! their types, then [`InputBag::inputs`] reads them again one at a time, so memory does not
//! grow with the bag), or collected ([`read_input_topics`] into an [`InputLog`], for tests and
//! short bags). Both drop a message whose payload cannot be decoded and count it per topic,
//! as the node does with a sample it cannot read.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::{BagReader, ChannelInfo, Messages, RawMessage};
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
    /// Input messages whose payload could not be decoded, dropped, counted per topic.
    pub undecodable: Undecodable,
    /// Where the bag was damaged, if it was; the samples are those read before it.
    pub damage: Option<Damage>,
}

/// Input messages dropped because their payload could not be decoded: how many per topic, and
/// the first one's reason.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Undecodable {
    pub per_topic: BTreeMap<String, u64>,
    pub first: Option<String>,
}

impl Undecodable {
    fn note(&mut self, err: &BagError, topic: &str) {
        *self.per_topic.entry(topic.to_owned()).or_default() += 1;
        self.first.get_or_insert_with(|| err.to_string());
    }

    /// One line, e.g. `dropped 1 undecodable input message (/ride/measured/imu 1); the first:
    /// ...`, or `None` when every message decoded.
    pub fn summary(&self) -> Option<String> {
        let total: u64 = self.per_topic.values().sum();
        let first = self.first.as_deref()?;
        let list: Vec<String> = self
            .per_topic
            .iter()
            .map(|(topic, n)| format!("{topic} {n}"))
            .collect();
        Some(format!(
            "dropped {total} undecodable input messages ({}), as the node drops them; the first: {first}",
            list.join(", ")
        ))
    }
}

/// One replay input.
#[derive(Debug, Clone, PartialEq)]
pub enum Input {
    /// A speed or load sample.
    Float(InputSample),
    /// A floor IMU message.
    Imu(ImuInput),
}

impl Input {
    /// Its log (receive) time, ns.
    pub fn log_time_ns(&self) -> u64 {
        match self {
            Input::Float(s) => s.log_time_ns,
            Input::Imu(m) => m.log_time_ns,
        }
    }
}

/// What is known of a bag's inputs before they are replayed: the topics, how many messages
/// each holds, the other topics and the damage.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct InputCounts {
    /// The input topics asked for, in the order given.
    pub topics: Vec<String>,
    /// Messages on each of `topics`.
    pub samples: Vec<u64>,
    /// The IMU topic asked for, if any.
    pub imu_topic: Option<String>,
    /// Messages on it.
    pub imu: u64,
    /// Messages on other topics, counted per topic.
    pub skipped: BTreeMap<String, u64>,
    /// Where the bag was damaged, if it was (the counts are those before it).
    pub damage: Option<Damage>,
}

impl InputCounts {
    /// Speed and load messages together.
    pub fn float_samples(&self) -> u64 {
        self.samples.iter().sum()
    }

    /// Every input message (speed, load and IMU).
    pub fn total(&self) -> u64 {
        self.float_samples() + self.imu
    }

    /// See [`InputLog::skipped_summary`].
    pub fn skipped_summary(&self) -> Option<String> {
        skipped_summary(&self.skipped)
    }

    /// One line on the damage, if any, saying what is still used.
    pub fn damage_warning(&self) -> Option<String> {
        self.damage.as_ref().map(|d| {
            format!(
                "bag damaged {d}; using the {} input messages read before the damage",
                self.total()
            )
        })
    }
}

/// A bag's inputs, counted and type-checked, ready to be streamed ([`InputBag::inputs`]).
#[derive(Debug, Clone)]
pub struct InputBag {
    path: PathBuf,
    /// What the first pass found.
    pub counts: InputCounts,
}

impl InputBag {
    /// Reads the bag once: checks that `topics` carry `std_msgs/msg/Float64` and `imu_topic`
    /// `sensor_msgs/msg/Imu` (an error naming the topic otherwise) and counts the messages,
    /// holding none of them.
    pub fn open(
        path: impl AsRef<Path>,
        topics: &[&str],
        imu_topic: Option<&str>,
    ) -> Result<InputBag, BagError> {
        let path = path.as_ref().to_path_buf();
        let reader = BagReader::open(&path)?;
        let mut counts = InputCounts {
            topics: topics.iter().map(|t| (*t).to_owned()).collect(),
            samples: vec![0; topics.len()],
            imu_topic: imu_topic.map(str::to_owned),
            ..InputCounts::default()
        };
        for channel in reader.channels() {
            check_input_channel(&counts, &channel)?;
        }
        for item in reader.into_messages() {
            match item {
                Ok(msg) => {
                    check_input_channel(&counts, &msg.channel)?;
                    counts.count(msg.topic());
                }
                Err(BagError::Damaged { damage, .. }) => counts.damage = Some(damage),
                Err(err) => return Err(err),
            }
        }
        Ok(InputBag { path, counts })
    }

    /// The inputs in log-time order (at equal log times the speed and load first), read
    /// again from the file one run of chunks at a time.
    pub fn inputs(&self) -> Result<InputStream, BagError> {
        Ok(InputStream {
            messages: BagReader::open(&self.path)?.into_messages(),
            counts: self.counts.clone(),
            held: std::collections::VecDeque::new(),
            next: None,
            undecodable: Undecodable::default(),
        })
    }
}

impl InputCounts {
    fn count(&mut self, topic: &str) {
        if self.imu_topic.as_deref() == Some(topic) {
            self.imu += 1;
        } else if let Some(i) = self.topics.iter().position(|t| t == topic) {
            self.samples[i] += 1;
        } else {
            *self.skipped.entry(topic.to_owned()).or_default() += 1;
        }
    }
}

fn check_input_channel(counts: &InputCounts, channel: &ChannelInfo) -> Result<(), BagError> {
    if counts.imu_topic.as_deref() == Some(channel.topic.as_str()) {
        return check_imu_channel(channel);
    }
    if counts.topics.contains(&channel.topic) {
        return check_float64_channel(channel);
    }
    Ok(())
}

/// The inputs of an [`InputBag`], one at a time; undecodable messages are dropped and counted
/// ([`InputStream::undecodable`]), damage ends the stream (it was counted at open).
pub struct InputStream {
    messages: Messages,
    counts: InputCounts,
    /// Inputs of the current log time, speed and load first.
    held: std::collections::VecDeque<Input>,
    /// The first message past the current log time.
    next: Option<RawMessage>,
    undecodable: Undecodable,
}

impl InputStream {
    /// The messages dropped so far because they could not be decoded.
    pub fn undecodable(&self) -> &Undecodable {
        &self.undecodable
    }

    fn next_message(&mut self) -> Option<RawMessage> {
        if let Some(m) = self.next.take() {
            return Some(m);
        }
        // Damage was counted at open; the stream ends where it is.
        self.messages.by_ref().find_map(Result::ok)
    }

    /// Reads every input of the next log time into `held`, speed and load first.
    fn fill(&mut self) {
        let mut imu = Vec::new();
        let mut time = None;
        while let Some(msg) = self.next_message() {
            if time.is_some_and(|t| t != msg.log_time_ns) {
                self.next = Some(msg);
                break;
            }
            let input = decode_input(&self.counts, &msg);
            match input {
                Some(Ok(Input::Imu(m))) => imu.push(Input::Imu(m)),
                Some(Ok(float)) => self.held.push_back(float),
                Some(Err(e)) => self.undecodable.note(&e, msg.topic()),
                None => continue,
            }
            time = Some(msg.log_time_ns);
        }
        self.held.extend(imu);
    }
}

impl Iterator for InputStream {
    type Item = Input;

    fn next(&mut self) -> Option<Input> {
        if self.held.is_empty() {
            self.fill();
        }
        self.held.pop_front()
    }
}

/// `msg` as an input: `None` for another topic, an error for a payload that does not decode.
fn decode_input(counts: &InputCounts, msg: &RawMessage) -> Option<Result<Input, BagError>> {
    let payload_error = |type_name: &str, reason: String| BagError::Payload {
        topic: msg.topic().to_owned(),
        log_time_ns: msg.log_time_ns,
        type_name: type_name.into(),
        reason,
    };
    if counts.imu_topic.as_deref() == Some(msg.topic()) {
        return Some(
            from_cdr::<Imu>(&msg.data)
                .map(|message| {
                    Input::Imu(ImuInput {
                        log_time_ns: msg.log_time_ns,
                        message,
                    })
                })
                .map_err(|e| payload_error(Imu::TYPE_NAME, e.to_string())),
        );
    }
    let topic_index = counts.topics.iter().position(|t| t == msg.topic())?;
    Some(
        from_cdr::<Float64>(&msg.data)
            .map(|value| {
                Input::Float(InputSample {
                    topic_index,
                    log_time_ns: msg.log_time_ns,
                    value: value.data,
                })
            })
            .map_err(|e| payload_error(Float64::TYPE_NAME, e.to_string())),
    )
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
        skipped_summary(&self.skipped)
    }

    /// See [`InputCounts::damage_warning`].
    pub fn damage_warning(&self) -> Option<String> {
        self.counts().damage_warning()
    }

    /// What is known before a replay (the counts of [`InputBag::counts`]).
    pub fn counts(&self) -> InputCounts {
        InputCounts {
            topics: self.topics.clone(),
            samples: (0..self.topics.len())
                .map(|i| self.count(i) as u64)
                .collect(),
            imu_topic: self.imu_topic.clone(),
            imu: self.imu.len() as u64,
            skipped: self.skipped.clone(),
            damage: self.damage.clone(),
        }
    }

    /// The samples and IMU messages merged in log-time order (at equal log times the speed
    /// and load first), as [`InputBag::inputs`] streams them.
    pub fn inputs(&self) -> impl Iterator<Item = Input> + '_ {
        let mut floats = self.samples.iter().peekable();
        let mut imu = self.imu.iter().peekable();
        std::iter::from_fn(move || {
            let take_float = match (floats.peek(), imu.peek()) {
                (Some(f), Some(m)) => f.log_time_ns <= m.log_time_ns,
                (Some(_), None) => true,
                (None, Some(_)) => false,
                (None, None) => return None,
            };
            if take_float {
                floats.next().map(|s| Input::Float(*s))
            } else {
                imu.next().map(|m| Input::Imu(m.clone()))
            }
        })
    }
}

fn skipped_summary(skipped: &BTreeMap<String, u64>) -> Option<String> {
    if skipped.is_empty() {
        return None;
    }
    let total: u64 = skipped.values().sum();
    let list: Vec<String> = skipped
        .iter()
        .map(|(topic, n)| format!("{topic} ({n})"))
        .collect();
    Some(format!(
        "skipped {total} messages on {} other topics: {}",
        skipped.len(),
        list.join(", ")
    ))
}

/// Reads the `std_msgs/msg/Float64` messages of `topics` from the bag at `path`, in log-time
/// order. Other topics are counted in [`InputLog::skipped`]; an input topic of another type is
/// an error naming it; damage ends the log early and is kept in [`InputLog::damage`].
pub fn read_float64_topics(path: impl AsRef<Path>, topics: &[&str]) -> Result<InputLog, BagError> {
    read_input_topics(path, topics, None)
}

/// [`read_float64_topics`], and the `sensor_msgs/msg/Imu` messages of `imu_topic` into
/// [`InputLog::imu`] (a message of another type on it is an error naming it). Holds them all:
/// stream a long bag with [`InputBag`] instead.
pub fn read_input_topics(
    path: impl AsRef<Path>,
    topics: &[&str],
    imu_topic: Option<&str>,
) -> Result<InputLog, BagError> {
    let bag = InputBag::open(path, topics, imu_topic)?;
    let mut log = InputLog::new(topics);
    log.imu_topic = imu_topic.map(str::to_owned);
    log.skipped = bag.counts.skipped.clone();
    log.damage = bag.counts.damage.clone();
    let mut stream = bag.inputs()?;
    for input in stream.by_ref() {
        match input {
            Input::Float(s) => log.samples.push(s),
            Input::Imu(m) => log.imu.push(m),
        }
    }
    log.undecodable = stream.undecodable.clone();
    Ok(log)
}

fn check_imu_channel(channel: &ChannelInfo) -> Result<(), BagError> {
    if channel.schema_name == Imu::TYPE_NAME && channel.message_encoding == "cdr" {
        return Ok(());
    }
    Err(BagError::WrongType {
        topic: channel.topic.clone(),
        expected: Imu::TYPE_NAME,
        found: channel.schema_name.clone(),
        encoding: channel.message_encoding.clone(),
    })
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
