//! Reading rosbag2 MCAP bags: [`BagReader`], [`read_messages`] and, for replay,
//! [`read_float64_topics`].
//!
//! How it fits: `metro_ride replay` reads its speed and load inputs with
//! [`read_float64_topics`] (any rosbag2 MCAP bag with `std_msgs/msg/Float64` on the configured
//! topics, ours or not) and `replay --check` reads recorded outputs with [`read_messages`],
//! decoding them with [`crate::msg::from_cdr`]. Both accept a bag directory (the file
//! named by `metadata.yaml`'s `relative_file_paths`) or a bare `.mcap` file.
//!
//! Order: messages come in log-time order, ties in file order, i.e. a stable sort of the file
//! by log time, so a replay is deterministic. A well-formed file (end magic, footer, summary
//! and data-section CRCs good) is read through its summary: channels from the summary, chunks
//! from the chunk indexes, decoded a run of time-overlapping chunks at a time. Any other file
//! (killed recording, truncated, bytes flipped, or simply written without a summary) is read
//! by a linear scan that keeps every message of every complete, CRC-valid chunk and stops at
//! the first record it cannot use, reported as a [`Damage`] after the messages.
//!
//! Robustness, from reading the `mcap` 0.26 sources and flipping bytes of a test bag: its
//! ready-made readers are not safe on damaged files. `MessageStream`, `Summary::stream_chunk`
//! and `io::MessageReader` (without a record-length limit) trust a chunk's uncompressed size and
//! abort the whole process (an allocation of ~10^18 bytes, which `catch_unwind` cannot catch)
//! when one byte of it is flipped; with a limit, `io::MessageReader` no longer aborts but
//! silently accepts two thirds of all single-byte flips, since it checks neither chunk nor
//! data-section CRCs by default; `Summary::read` does not check the summary CRC; and the slice
//! helpers slice unchecked (`stream_chunk`, `parse_record` on an attachment) or `assert_eq!` on
//! the opcode an index points at (the indexed reader). So this module frames records itself
//! with checked arithmetic, checks the footer, the summary CRC and the data-section CRC itself,
//! checks that every length-prefixed string of a schema, channel or chunk index fits its record
//! before handing it to `mcap::parse_record`, and decodes each chunk with the crate's sans-io
//! `LinearReader` with a record-length limit and `prevalidate_chunk_crcs`, so no record of a
//! chunk is parsed before the chunk's CRC matched.
//! No `catch_unwind` is needed; `tests/bag_roundtrip.rs` flips bytes at every offset and cuts
//! the file at every length to hold this.

use std::collections::{BTreeMap, HashMap, VecDeque};
use std::fs;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use mcap::records::{op, ChunkIndex, Record, Statistics};
use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};

use super::metadata::BagFileList;
use super::{BagError, Damage};
use crate::msg::{from_cdr, Float64, RosMessage};

/// Largest uncompressed chunk accepted (a corrupt size must not allocate more).
const MAX_CHUNK_BYTES: usize = 256 << 20;
/// Largest uncompressed/compressed ratio accepted for a chunk (above the 1 MiB floor).
const MAX_CHUNK_RATIO: usize = 1024;
/// Opcode and length prefix of every record.
const PREFIX: usize = 9;
/// Footer record and end magic.
const FOOTER_AND_MAGIC: usize = PREFIX + 20 + 8;
/// Data-end record.
const DATA_END_RECORD: usize = PREFIX + 4;

/// A channel (topic) of a bag, with its schema.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ChannelInfo {
    /// MCAP channel id.
    pub id: u16,
    /// Topic name.
    pub topic: String,
    /// Message encoding, `cdr` for ROS 2.
    pub message_encoding: String,
    /// Schema name, the ROS type (`pkg/msg/Type`); empty without a schema.
    pub schema_name: String,
    /// Schema encoding, `ros2msg` for ROS 2.
    pub schema_encoding: String,
    /// Schema text (the full `.msg` definition with its dependencies).
    pub schema_text: String,
    /// Channel metadata (`offered_qos_profiles`, `topic_type_hash`).
    pub metadata: BTreeMap<String, String>,
}

/// One recorded message.
#[derive(Debug, Clone, PartialEq)]
pub struct RawMessage {
    /// Its channel.
    pub channel: Arc<ChannelInfo>,
    /// Sequence number as recorded.
    pub sequence: u32,
    /// Log (receive) time, ns.
    pub log_time_ns: u64,
    /// Publish time (header stamp), ns.
    pub publish_time_ns: u64,
    /// The serialised message (CDR with its 4-byte encapsulation header).
    pub data: Vec<u8>,
}

impl RawMessage {
    /// The topic name.
    pub fn topic(&self) -> &str {
        &self.channel.topic
    }

    /// The schema name (ROS type).
    pub fn schema_name(&self) -> &str {
        &self.channel.schema_name
    }
}

/// A bag opened for reading.
pub struct BagReader {
    mcap_path: PathBuf,
    bytes: Vec<u8>,
    layout: Layout,
}

enum Layout {
    /// A well-formed file, read through its summary.
    Indexed(Index),
    /// Read by a linear scan at open.
    Scanned(Scan),
}

struct Index {
    channels: ChannelTable,
    chunks: Vec<ChunkSpan>,
    message_count: Option<u64>,
}

struct Scan {
    channels: ChannelTable,
    messages: Vec<RawMessage>,
    damage: Option<Damage>,
}

#[derive(Debug, Clone, Copy)]
struct ChunkSpan {
    offset: u64,
    length: u64,
    start: u64,
    end: u64,
}

impl BagReader {
    /// Opens a bag directory or a `.mcap` file. Errors if the path cannot be read or is not an
    /// MCAP file; damage inside the file is reported by the message iterator instead.
    pub fn open(path: impl AsRef<Path>) -> Result<BagReader, BagError> {
        let mcap_path = resolve_mcap(path.as_ref())?;
        let max = crate::limits::read::MAX_BAG_BYTES;
        let bytes =
            crate::limits::read::read_bytes(&mcap_path, max).map_err(|source| BagError::Io {
                action: "read",
                path: mcap_path.clone(),
                source,
            })?;
        BagReader::from_bytes(mcap_path, bytes)
    }

    /// Reads an MCAP file already in memory; `name` stands for it in messages.
    pub fn from_bytes(name: impl Into<PathBuf>, bytes: Vec<u8>) -> Result<BagReader, BagError> {
        let mcap_path = name.into();
        if !bytes.starts_with(mcap::MAGIC) {
            return Err(BagError::NotMcap {
                path: mcap_path,
                reason: "it does not start with the MCAP magic bytes".into(),
            });
        }
        let layout = match index(&bytes) {
            Ok(index) => Layout::Indexed(index),
            Err(why) => Layout::Scanned(scan(&bytes, why)),
        };
        Ok(BagReader {
            mcap_path,
            bytes,
            layout,
        })
    }

    /// The `.mcap` file read.
    pub fn mcap_path(&self) -> &Path {
        &self.mcap_path
    }

    /// True when the file was well formed and is read through its summary and indexes.
    pub fn is_indexed(&self) -> bool {
        matches!(self.layout, Layout::Indexed(_))
    }

    /// The channels known, sorted by id (for a scanned file: those in its complete chunks).
    pub fn channels(&self) -> Vec<Arc<ChannelInfo>> {
        let table = match &self.layout {
            Layout::Indexed(index) => &index.channels,
            Layout::Scanned(scan) => &scan.channels,
        };
        let mut out: Vec<_> = table.channels.values().cloned().collect();
        out.sort_by_key(|c| c.id);
        out
    }

    /// Every message in log-time order (ties in file order); a damaged file ends with one
    /// [`BagError::Damaged`] after the messages read before the damage.
    pub fn into_messages(self) -> Messages {
        let path = self.mcap_path;
        match self.layout {
            Layout::Indexed(index) => Messages {
                runs: time_runs(index.chunks),
                channels: index.channels,
                expected: index.message_count,
                ..Messages::empty(path, self.bytes)
            },
            Layout::Scanned(scan) => Messages {
                ready: scan.messages.into(),
                pending: scan.damage.map(|damage| BagError::Damaged {
                    path: path.clone(),
                    damage,
                }),
                ..Messages::empty(path, Vec::new())
            },
        }
    }
}

/// Iterator over the messages of a bag, see [`BagReader::into_messages`].
pub struct Messages {
    path: PathBuf,
    bytes: Vec<u8>,
    runs: VecDeque<Vec<ChunkSpan>>,
    channels: ChannelTable,
    ready: VecDeque<RawMessage>,
    pending: Option<BagError>,
    expected: Option<u64>,
    delivered: u64,
    done: bool,
}

impl Messages {
    fn empty(path: PathBuf, bytes: Vec<u8>) -> Messages {
        Messages {
            path,
            bytes,
            runs: VecDeque::new(),
            channels: ChannelTable::default(),
            ready: VecDeque::new(),
            pending: None,
            expected: None,
            delivered: 0,
            done: false,
        }
    }

    /// Decodes the next run of time-overlapping chunks, in file order, sorted by log time.
    fn load_next_run(&mut self) -> bool {
        let Some(mut run) = self.runs.pop_front() else {
            return false;
        };
        run.sort_by_key(|c| c.offset);
        let mut messages = Vec::new();
        for span in run {
            match decode_chunk(&self.bytes, span.offset, span.length, &mut self.channels) {
                Ok(mut m) => messages.append(&mut m),
                Err(damage) => {
                    self.set_damage(damage);
                    break;
                }
            }
        }
        messages.sort_by_key(|m| m.log_time_ns);
        self.ready.extend(messages);
        true
    }

    fn set_damage(&mut self, damage: Damage) {
        self.runs.clear();
        self.expected = None;
        self.pending = Some(BagError::Damaged {
            path: self.path.clone(),
            damage,
        });
    }

    /// After the last run: the summary's message count must match what the chunks held.
    fn check_count(&mut self) {
        if let Some(expected) = self.expected.take() {
            if expected != self.delivered {
                let offset = self.bytes.len() as u64;
                self.set_damage(Damage {
                    offset,
                    reason: format!(
                        "the summary counts {expected} messages but the chunks held {}",
                        self.delivered
                    ),
                });
            }
        }
    }
}

impl Iterator for Messages {
    type Item = Result<RawMessage, BagError>;

    fn next(&mut self) -> Option<Self::Item> {
        while !self.done {
            if let Some(message) = self.ready.pop_front() {
                self.delivered += 1;
                return Some(Ok(message));
            }
            if let Some(err) = self.pending.take() {
                self.done = true;
                return Some(Err(err));
            }
            if !self.load_next_run() {
                self.check_count();
                self.done = self.pending.is_none();
            }
        }
        None
    }
}

/// Every message of the bag at `path` in log-time order (see [`BagReader::into_messages`]);
/// an error opening it is the single item.
pub fn read_messages(path: impl AsRef<Path>) -> Messages {
    match BagReader::open(path.as_ref()) {
        Ok(reader) => reader.into_messages(),
        Err(err) => Messages {
            pending: Some(err),
            ..Messages::empty(path.as_ref().to_path_buf(), Vec::new())
        },
    }
}

// ---------------------------------------------------------------------------------------------
// Replay inputs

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

/// The input messages of a bag, ready for a deterministic replay.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct InputLog {
    /// The input topics asked for, in the order given.
    pub topics: Vec<String>,
    /// The samples in log-time order, ties in file order.
    pub samples: Vec<InputSample>,
    /// Messages on other topics, skipped, counted per topic.
    pub skipped: BTreeMap<String, u64>,
    /// Where the bag was damaged, if it was; the samples are those read before it.
    pub damage: Option<Damage>,
}

impl InputLog {
    fn new(topics: &[&str]) -> InputLog {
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

    fn take(&mut self, msg: RawMessage) -> Result<(), BagError> {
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
}

/// Reads the `std_msgs/msg/Float64` messages of `topics` from the bag at `path`, in log-time
/// order. Other topics are counted in [`InputLog::skipped`]; an input topic of another type is
/// an error naming it; damage ends the log early and is kept in [`InputLog::damage`].
pub fn read_float64_topics(path: impl AsRef<Path>, topics: &[&str]) -> Result<InputLog, BagError> {
    let reader = BagReader::open(path)?;
    for channel in reader.channels() {
        if topics.contains(&channel.topic.as_str()) {
            check_float64_channel(&channel)?;
        }
    }
    let mut log = InputLog::new(topics);
    for item in reader.into_messages() {
        match item {
            Ok(msg) => log.take(msg)?,
            Err(BagError::Damaged { damage, .. }) => log.damage = Some(damage),
            Err(err) => return Err(err),
        }
    }
    Ok(log)
}

fn check_float64_channel(channel: &ChannelInfo) -> Result<(), BagError> {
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

// ---------------------------------------------------------------------------------------------
// Finding the file

fn resolve_mcap(path: &Path) -> Result<PathBuf, BagError> {
    if !path.is_dir() {
        return Ok(path.to_path_buf());
    }
    let meta = path.join("metadata.yaml");
    if meta.exists() {
        return file_from_metadata(path, &meta);
    }
    let mut found = mcap_files_in(path)?;
    match found.len() {
        1 => Ok(found.remove(0)),
        n => Err(BagError::BadBag {
            path: path.to_path_buf(),
            reason: format!("no metadata.yaml, and {n} .mcap files instead of one"),
        }),
    }
}

fn file_from_metadata(dir: &Path, meta: &Path) -> Result<PathBuf, BagError> {
    let bad = |reason: String| BagError::BadBag {
        path: meta.to_path_buf(),
        reason,
    };
    let max = crate::limits::read::MAX_BAG_METADATA_BYTES;
    let text = crate::limits::read::read_text(meta, max).map_err(|source| BagError::Io {
        action: "read",
        path: meta.to_path_buf(),
        source,
    })?;
    crate::limits::read::check_yaml_depth(&text, crate::limits::read::MAX_YAML_DEPTH)
        .map_err(|e| bad(e.to_string()))?;
    let list = BagFileList::from_metadata_yaml(&text).map_err(|e| bad(e.to_string()))?;
    if !list.storage_identifier.is_empty() && list.storage_identifier != "mcap" {
        return Err(bad(format!(
            "storage `{}` is not supported; only mcap bags can be read",
            list.storage_identifier
        )));
    }
    match list.relative_file_paths.as_slice() {
        [one] => Path::new(one)
            .file_name()
            .map(|name| dir.join(name))
            .ok_or_else(|| bad(format!("relative_file_paths entry `{one}` names no file"))),
        files => Err(bad(format!(
            "{} storage files listed; only single-file bags are supported",
            files.len()
        ))),
    }
}

fn mcap_files_in(dir: &Path) -> Result<Vec<PathBuf>, BagError> {
    let entries = fs::read_dir(dir).map_err(|source| BagError::Io {
        action: "list",
        path: dir.to_path_buf(),
        source,
    })?;
    let mut out: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "mcap"))
        .collect();
    out.sort();
    Ok(out)
}

// ---------------------------------------------------------------------------------------------
// Records

/// One record of the file: opcode, body, and where it starts and ends.
struct Frame<'a> {
    opcode: u8,
    body: &'a [u8],
    end: usize,
}

fn damage(offset: usize, reason: impl Into<String>) -> Damage {
    Damage {
        offset: offset as u64,
        reason: reason.into(),
    }
}

fn u64_at(bytes: &[u8], at: usize) -> Option<u64> {
    let b = bytes.get(at..at.checked_add(8)?)?;
    b.try_into().ok().map(u64::from_le_bytes)
}

fn u32_at(bytes: &[u8], at: usize) -> Option<u32> {
    let b = bytes.get(at..at.checked_add(4)?)?;
    b.try_into().ok().map(u32::from_le_bytes)
}

/// The record starting at `pos`, or the damage that stops reading there.
fn frame_at(bytes: &[u8], pos: usize) -> Result<Frame<'_>, Damage> {
    let (Some(&opcode), Some(len)) = (bytes.get(pos), u64_at(bytes, pos + 1)) else {
        return Err(damage(
            pos,
            "file cut off inside a record header (truncated)",
        ));
    };
    let end = usize::try_from(len)
        .ok()
        .and_then(|len| (pos + PREFIX).checked_add(len))
        .filter(|&end| end <= bytes.len());
    let Some(end) = end else {
        let reason = format!(
            "record (opcode 0x{opcode:02x}) of {len} bytes runs past the end of the \
             {}-byte file (truncated, or its length is corrupt)",
            bytes.len()
        );
        return Err(damage(pos, reason));
    };
    Ok(Frame {
        opcode,
        body: &bytes[pos + PREFIX..end],
        end,
    })
}

/// Takes a `u32`-length-prefixed field off the front of `b`.
fn take_prefixed<'a>(b: &mut &'a [u8]) -> Option<&'a [u8]> {
    let (len, rest) = b.split_first_chunk::<4>()?;
    let n = usize::try_from(u32::from_le_bytes(*len)).ok()?;
    let field = rest.get(..n)?;
    *b = rest.get(n..)?;
    Some(field)
}

fn skip(b: &mut &[u8], n: usize) -> Option<()> {
    *b = b.get(n..)?;
    Some(())
}

/// Whether every length-prefixed field of a schema, channel or chunk-index record lies inside
/// the record, so that parsing it cannot allocate for a corrupt length.
fn lengths_fit(opcode: u8, mut b: &[u8]) -> bool {
    let b = &mut b;
    let fits = match opcode {
        op::SCHEMA => skip(b, 2).and_then(|()| {
            take_prefixed(b)?;
            take_prefixed(b)?;
            take_prefixed(b).map(|_| ())
        }),
        op::CHANNEL => skip(b, 4).and_then(|()| {
            take_prefixed(b)?;
            take_prefixed(b)?;
            let mut map = take_prefixed(b)?;
            while !map.is_empty() {
                take_prefixed(&mut map)?;
                take_prefixed(&mut map)?;
            }
            Some(())
        }),
        op::CHUNK_INDEX => skip(b, 32).and_then(|()| {
            take_prefixed(b)?;
            skip(b, 8)?;
            take_prefixed(b)?;
            skip(b, 16)
        }),
        _ => Some(()),
    };
    fits.is_some()
}

fn parse(opcode: u8, body: &[u8]) -> Result<Record<'_>, String> {
    if !lengths_fit(opcode, body) {
        return Err(format!(
            "record (opcode 0x{opcode:02x}) has a field longer than itself"
        ));
    }
    mcap::parse_record(opcode, body).map_err(|e| e.to_string())
}

// ---------------------------------------------------------------------------------------------
// Schemas and channels

#[derive(Debug)]
struct SchemaInfo {
    name: String,
    encoding: String,
    text: String,
}

#[derive(Debug, Default)]
struct ChannelTable {
    schemas: HashMap<u16, Arc<SchemaInfo>>,
    channels: HashMap<u16, Arc<ChannelInfo>>,
}

impl ChannelTable {
    /// Takes a schema or channel record; the first definition of an id wins.
    fn add(&mut self, opcode: u8, body: &[u8]) -> Result<(), String> {
        match parse(opcode, body)? {
            Record::Schema { header, data } => {
                self.schemas.entry(header.id).or_insert_with(|| {
                    Arc::new(SchemaInfo {
                        name: header.name,
                        encoding: header.encoding,
                        text: String::from_utf8_lossy(&data).into_owned(),
                    })
                });
                Ok(())
            }
            Record::Channel(channel) => self.add_channel(channel),
            _ => Ok(()),
        }
    }

    fn add_channel(&mut self, c: mcap::records::Channel) -> Result<(), String> {
        if self.channels.contains_key(&c.id) {
            return Ok(());
        }
        let schema = match c.schema_id {
            0 => None,
            id => Some(self.schemas.get(&id).cloned().ok_or_else(|| {
                format!(
                    "channel {} ({}) refers to unknown schema {id}",
                    c.id, c.topic
                )
            })?),
        };
        let info = ChannelInfo {
            id: c.id,
            topic: c.topic,
            message_encoding: c.message_encoding,
            schema_name: schema.as_ref().map(|s| s.name.clone()).unwrap_or_default(),
            schema_encoding: schema
                .as_ref()
                .map(|s| s.encoding.clone())
                .unwrap_or_default(),
            schema_text: schema.as_ref().map(|s| s.text.clone()).unwrap_or_default(),
            metadata: c.metadata,
        };
        self.channels.insert(info.id, Arc::new(info));
        Ok(())
    }

    fn message(&self, body: &[u8]) -> Result<RawMessage, String> {
        let Record::Message { header, data } = parse(op::MESSAGE, body)? else {
            return Err("not a message record".into());
        };
        let channel = self
            .channels
            .get(&header.channel_id)
            .cloned()
            .ok_or_else(|| format!("message refers to unknown channel {}", header.channel_id))?;
        Ok(RawMessage {
            channel,
            sequence: header.sequence,
            log_time_ns: header.log_time,
            publish_time_ns: header.publish_time,
            data: data.into_owned(),
        })
    }
}

// ---------------------------------------------------------------------------------------------
// Chunks

/// The messages of the chunk record at `offset`, after its CRC matched; schema and channel
/// records inside it go into `channels`.
fn decode_chunk(
    bytes: &[u8],
    offset: u64,
    length: u64,
    channels: &mut ChannelTable,
) -> Result<Vec<RawMessage>, Damage> {
    let start = usize::try_from(offset).unwrap_or(usize::MAX);
    let record = usize::try_from(length)
        .ok()
        .and_then(|len| start.checked_add(len))
        .and_then(|end| bytes.get(start..end));
    let Some(mut rest) = record.filter(|r| r.first() == Some(&op::CHUNK)) else {
        return Err(damage(
            start,
            "no chunk record where the chunk index points",
        ));
    };
    let mut reader = LinearReader::new_with_options(
        LinearReaderOptions::default()
            .with_skip_start_magic(true)
            .with_skip_end_magic(true)
            .with_prevalidate_chunk_crcs(true)
            .with_record_length_limit(chunk_limit(rest.len())),
    );
    let mut out = Vec::new();
    let chunk_damage = |reason: String| damage(start, format!("chunk unusable: {reason}"));
    while let Some(event) = reader.next_event() {
        match event.map_err(|e| chunk_damage(e.to_string()))? {
            LinearReadEvent::ReadRequest(need) => {
                let n = need.min(rest.len());
                reader.insert(n).copy_from_slice(&rest[..n]);
                reader.notify_read(n);
                rest = &rest[n..];
            }
            LinearReadEvent::Record { opcode, data } => match opcode {
                op::SCHEMA | op::CHANNEL => channels.add(opcode, data).map_err(chunk_damage)?,
                op::MESSAGE => out.push(channels.message(data).map_err(chunk_damage)?),
                _ => {}
            },
        }
    }
    Ok(out)
}

/// The most bytes a chunk of `record_len` bytes may decompress to.
fn chunk_limit(record_len: usize) -> usize {
    record_len
        .saturating_mul(MAX_CHUNK_RATIO)
        .clamp(1 << 20, MAX_CHUNK_BYTES)
}

/// Groups chunks into runs whose log-time ranges overlap, in time order, so that sorting each
/// run on its own gives the order of sorting the whole file.
fn time_runs(mut chunks: Vec<ChunkSpan>) -> VecDeque<Vec<ChunkSpan>> {
    chunks.sort_by_key(|c| (c.start, c.offset));
    let mut runs: VecDeque<Vec<ChunkSpan>> = VecDeque::new();
    let mut run_end = 0u64;
    for chunk in chunks {
        match runs.back_mut() {
            Some(run) if chunk.start <= run_end => {
                run.push(chunk);
                run_end = run_end.max(chunk.end);
            }
            _ => {
                runs.push_back(vec![chunk]);
                run_end = chunk.end;
            }
        }
    }
    runs
}

// ---------------------------------------------------------------------------------------------
// The well-formed path: footer, CRCs, summary

/// Why a file is not read through its summary: `Some` damage, or `None` when it simply has
/// no usable summary (written without one, or without chunks).
type NotIndexed = Option<Damage>;

fn index(bytes: &[u8]) -> Result<Index, NotIndexed> {
    let footer_pos = check_footer(bytes)?;
    let summary_start = summary_start(bytes, footer_pos)?;
    check_summary_crc(bytes, summary_start, footer_pos)?;
    let data_end = check_data_end(bytes, summary_start)?;
    let index = read_summary(bytes, summary_start, footer_pos)?;
    if index.chunks.is_empty() {
        return Err(None);
    }
    for c in &index.chunks {
        let inside = c.offset >= 8
            && c.offset
                .checked_add(c.length)
                .is_some_and(|e| e <= data_end);
        if !inside {
            return Err(Some(damage(
                footer_pos,
                "a chunk index points outside the data section",
            )));
        }
    }
    Ok(index)
}

/// Position of the footer record, after checking the end magic.
fn check_footer(bytes: &[u8]) -> Result<usize, NotIndexed> {
    let len = bytes.len();
    let unfinished = "no footer and end magic: the recording was not finished (killed?) \
                      or the file is truncated";
    if len < 8 + FOOTER_AND_MAGIC || !bytes.ends_with(mcap::MAGIC) {
        return Err(Some(damage(len, unfinished)));
    }
    let pos = len - FOOTER_AND_MAGIC;
    if bytes[pos] != op::FOOTER || u64_at(bytes, pos + 1) != Some(20) {
        return Err(Some(damage(pos, "no footer record before the end magic")));
    }
    Ok(pos)
}

fn summary_start(bytes: &[u8], footer_pos: usize) -> Result<usize, NotIndexed> {
    let start = u64_at(bytes, footer_pos + PREFIX).unwrap_or(0);
    if start == 0 {
        return Err(None);
    }
    usize::try_from(start)
        .ok()
        .filter(|&s| s >= 8 + DATA_END_RECORD && s <= footer_pos)
        .ok_or_else(|| {
            Some(damage(
                footer_pos,
                "the footer's summary offset is out of range",
            ))
        })
}

fn check_summary_crc(bytes: &[u8], start: usize, footer_pos: usize) -> Result<(), NotIndexed> {
    let saved = u32_at(bytes, footer_pos + PREFIX + 16).unwrap_or(0);
    let calculated = crc32fast::hash(&bytes[start..footer_pos + PREFIX + 16]);
    if saved != 0 && saved != calculated {
        let reason =
            format!("summary section CRC mismatch (saved {saved:08x}, found {calculated:08x})");
        return Err(Some(damage(start, reason)));
    }
    Ok(())
}

/// Checks the data-end record just before the summary and the data-section CRC; returns the
/// data-end record's position.
fn check_data_end(bytes: &[u8], summary_start: usize) -> Result<u64, NotIndexed> {
    let pos = summary_start - DATA_END_RECORD;
    if bytes[pos] != op::DATA_END || u64_at(bytes, pos + 1) != Some(4) {
        return Err(Some(damage(pos, "no data-end record before the summary")));
    }
    let saved = u32_at(bytes, pos + PREFIX).unwrap_or(0);
    let calculated = crc32fast::hash(&bytes[..pos]);
    if saved != 0 && saved != calculated {
        return Err(Some(data_crc_damage(pos, saved, calculated)));
    }
    Ok(pos as u64)
}

fn data_crc_damage(pos: usize, saved: u32, calculated: u32) -> Damage {
    let reason = format!(
        "data section CRC mismatch (saved {saved:08x}, found {calculated:08x}): bytes outside \
         the chunks are damaged"
    );
    damage(pos, reason)
}

fn read_summary(bytes: &[u8], start: usize, footer_pos: usize) -> Result<Index, NotIndexed> {
    let mut index = Index {
        channels: ChannelTable::default(),
        chunks: Vec::new(),
        message_count: None,
    };
    let mut pos = start;
    while pos < footer_pos {
        let frame = frame_at(bytes, pos).map_err(Some)?;
        let fail = |reason: String| Some(damage(pos, format!("summary record unusable: {reason}")));
        match frame.opcode {
            op::SCHEMA | op::CHANNEL => {
                index.channels.add(frame.opcode, frame.body).map_err(fail)?
            }
            op::CHUNK_INDEX => index.chunks.push(chunk_span(frame.body).map_err(fail)?),
            op::STATISTICS => index.message_count = Some(statistics(frame.body).map_err(fail)?),
            op::METADATA_INDEX | op::ATTACHMENT_INDEX | op::SUMMARY_OFFSET => {}
            other => {
                return Err(fail(format!(
                    "unexpected opcode 0x{other:02x} in the summary"
                )))
            }
        }
        pos = frame.end;
    }
    if pos != footer_pos {
        return Err(Some(damage(pos, "the summary overlaps the footer")));
    }
    Ok(index)
}

fn chunk_span(body: &[u8]) -> Result<ChunkSpan, String> {
    let Record::ChunkIndex(ChunkIndex {
        message_start_time,
        message_end_time,
        chunk_start_offset,
        chunk_length,
        ..
    }) = parse(op::CHUNK_INDEX, body)?
    else {
        return Err("not a chunk index".into());
    };
    Ok(ChunkSpan {
        offset: chunk_start_offset,
        length: chunk_length,
        start: message_start_time,
        end: message_end_time,
    })
}

fn statistics(body: &[u8]) -> Result<u64, String> {
    match parse(op::STATISTICS, body)? {
        Record::Statistics(Statistics { message_count, .. }) => Ok(message_count),
        _ => Err("not a statistics record".into()),
    }
}

// ---------------------------------------------------------------------------------------------
// The linear scan

/// Reads the data section record by record, keeping every message of every complete chunk,
/// and stops at the first record it cannot use.
fn scan(bytes: &[u8], not_indexed: NotIndexed) -> Scan {
    let mut scan = Scan {
        channels: ChannelTable::default(),
        messages: Vec::new(),
        damage: None,
    };
    let mut pos = mcap::MAGIC.len();
    scan.damage = loop {
        if pos == bytes.len() {
            break Some(damage(pos, unfinished_reason(&scan)));
        }
        let frame = match frame_at(bytes, pos) {
            Ok(frame) => frame,
            Err(d) => break Some(d),
        };
        if frame.opcode == op::DATA_END {
            break data_end_verdict(bytes, pos, frame.body, not_indexed);
        }
        if let Err(d) = scan_record(bytes, pos, &frame, &mut scan) {
            break Some(d);
        }
        pos = frame.end;
    };
    scan.messages.sort_by_key(|m| m.log_time_ns);
    scan
}

fn scan_record(bytes: &[u8], pos: usize, frame: &Frame<'_>, scan: &mut Scan) -> Result<(), Damage> {
    let bad = |reason: String| damage(pos, reason);
    match frame.opcode {
        op::SCHEMA | op::CHANNEL => scan.channels.add(frame.opcode, frame.body).map_err(bad),
        op::MESSAGE => {
            let message = scan.channels.message(frame.body).map_err(bad)?;
            scan.messages.push(message);
            Ok(())
        }
        op::CHUNK => {
            let length = (frame.end - pos) as u64;
            let mut messages = decode_chunk(bytes, pos as u64, length, &mut scan.channels)?;
            scan.messages.append(&mut messages);
            Ok(())
        }
        op::FOOTER => Err(bad("footer record before the data-end record".into())),
        op::HEADER
        | op::MESSAGE_INDEX
        | op::CHUNK_INDEX
        | op::ATTACHMENT
        | op::ATTACHMENT_INDEX
        | op::STATISTICS
        | op::METADATA
        | op::METADATA_INDEX
        | op::SUMMARY_OFFSET => Ok(()),
        private if private >= 0x80 => Ok(()),
        unknown => Err(bad(format!(
            "unknown record opcode 0x{unknown:02x} (corrupt byte?)"
        ))),
    }
}

fn unfinished_reason(scan: &Scan) -> String {
    format!(
        "the file ends after {} messages in complete chunks, with no data-end record, summary \
         or footer: the recording was not finished (killed or crashed)",
        scan.messages.len()
    )
}

/// At the data-end record: a data-section CRC mismatch is damage; otherwise the data is
/// complete and only the reason the summary was not used remains to be told.
fn data_end_verdict(
    bytes: &[u8],
    pos: usize,
    body: &[u8],
    not_indexed: NotIndexed,
) -> Option<Damage> {
    let saved = u32_at(body, 0).unwrap_or(0);
    let calculated = crc32fast::hash(&bytes[..pos]);
    if saved != 0 && saved != calculated {
        return Some(data_crc_damage(pos, saved, calculated));
    }
    not_indexed.map(|d| Damage {
        reason: format!("{}; every chunk was still read by a linear scan", d.reason),
        ..d
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn span(offset: u64, start: u64, end: u64) -> ChunkSpan {
        ChunkSpan {
            offset,
            length: 0,
            start,
            end,
        }
    }

    #[test]
    fn runs_join_overlapping_chunks_only() {
        let runs = time_runs(vec![
            span(300, 20, 30),
            span(100, 0, 10),
            span(200, 5, 15),
            span(400, 31, 40),
        ]);
        let offsets: Vec<Vec<u64>> = runs
            .iter()
            .map(|r| r.iter().map(|c| c.offset).collect())
            .collect();
        assert_eq!(offsets, vec![vec![100, 200], vec![300], vec![400]]);
    }

    #[test]
    fn corrupt_lengths_are_refused_before_parsing() {
        let mut schema = vec![1u8, 0];
        schema.extend_from_slice(&u32::MAX.to_le_bytes());
        assert!(!lengths_fit(op::SCHEMA, &schema));
        assert!(parse(op::SCHEMA, &schema).is_err());
        let mut ok = vec![1u8, 0];
        for field in [&b"std_msgs/msg/Float64"[..], b"ros2msg", b"float64 data\n"] {
            ok.extend_from_slice(&(field.len() as u32).to_le_bytes());
            ok.extend_from_slice(field);
        }
        assert!(lengths_fit(op::SCHEMA, &ok));
    }

    #[test]
    fn frames_are_checked() {
        let mut bytes = mcap::MAGIC.to_vec();
        bytes.push(op::MESSAGE);
        bytes.extend_from_slice(&u64::MAX.to_le_bytes());
        assert!(frame_at(&bytes, 8).is_err());
        assert!(frame_at(&bytes, 12).is_err());
    }
}
