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
//! (killed recording, truncated, bytes flipped, or simply written without a summary) is first
//! scanned record by record: every complete, CRC-valid chunk (and every run of loose message
//! records) becomes a span with its time range, up to the first record it cannot use, reported
//! as a [`Damage`] after the messages; the spans are then read like chunk indexes.
//!
//! Memory: the file is read by position ([`source`]), never whole; what is held is the index
//! (a few words per chunk) and the messages of one run of time-overlapping spans, whatever the
//! bag's length. A chunk is decoded up to its declared size, at most `MAX_CHUNK_BYTES`.
//!
//! The `mcap` crate's ready-made readers are not safe on damaged files (`docs/bags.md`, "Why
//! the reader frames records itself"), so records are framed here with checked arithmetic
//! (`records`), the footer and CRCs checked before the summary is trusted (`summary`),
//! and each chunk decoded only after its CRC matched (`chunks`).

use std::collections::{BTreeMap, VecDeque};
use std::fs;
use std::io;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use mcap::records::op;

mod chunks;
mod inputs;
mod records;
mod source;
mod summary;

use super::metadata::BagFileList;
use super::{BagError, Damage};
use chunks::{decode_chunk, time_runs, ChannelTable};
pub use inputs::{
    read_float64_topics, read_input_topics, ImuInput, Input, InputBag, InputCounts, InputLog,
    InputSample, InputStream, Undecodable,
};
use records::{u32_at, u64_at};
use source::Source;
use summary::{data_crc_damage, index, NotIndexed};

/// Largest uncompressed chunk decoded: memory is bounded by each chunk's declared size, never
/// by a ratio (a chunk of one repeated message compresses a thousandfold and is valid).
const MAX_CHUNK_BYTES: usize = 256 << 20;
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
    src: Source,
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
    spans: Vec<ChunkSpan>,
    messages: u64,
    damage: Option<Damage>,
}

/// A stretch of the file holding messages, with their log-time range: a chunk record, or (in
/// a scanned file) a run of consecutive loose message records.
#[derive(Debug, Clone, Copy)]
struct ChunkSpan {
    offset: u64,
    length: u64,
    start: u64,
    end: u64,
    kind: SpanKind,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum SpanKind {
    Chunk,
    LooseMessages,
}

impl BagReader {
    /// Opens a bag directory or a `.mcap` file. Errors if the path cannot be read or is not an
    /// MCAP file; damage inside the file is reported by the message iterator instead.
    pub fn open(path: impl AsRef<Path>) -> Result<BagReader, BagError> {
        let mcap_path = resolve_mcap(path.as_ref())?;
        let io_error = |source: io::Error| BagError::Io {
            action: "read",
            path: mcap_path.clone(),
            source,
        };
        let file = crate::limits::read::open_regular(&mcap_path, u64::MAX).map_err(io_error)?;
        let src = Source::file(file).map_err(io_error)?;
        BagReader::from_source(mcap_path, src)
    }

    /// Reads an MCAP file already in memory; `name` stands for it in messages.
    pub fn from_bytes(name: impl Into<PathBuf>, bytes: Vec<u8>) -> Result<BagReader, BagError> {
        BagReader::from_source(name.into(), Source::Memory(bytes))
    }

    fn from_source(mcap_path: PathBuf, src: Source) -> Result<BagReader, BagError> {
        let magic = src.read_at(0, mcap::MAGIC.len());
        if magic.as_deref().ok() != Some(mcap::MAGIC) {
            return Err(BagError::NotMcap {
                path: mcap_path,
                reason: "it does not start with the MCAP magic bytes".into(),
            });
        }
        let layout = match index(&src) {
            Ok(index) => Layout::Indexed(index),
            Err(why) => Layout::Scanned(scan(&src, why)),
        };
        Ok(BagReader {
            mcap_path,
            src,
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
                ..Messages::empty(path, self.src)
            },
            Layout::Scanned(scan) => Messages {
                runs: time_runs(scan.spans),
                channels: scan.channels,
                expected: Some(scan.messages),
                counted_by: "the scan at open counted",
                after_runs: scan.damage,
                ..Messages::empty(path, self.src)
            },
        }
    }
}

/// Iterator over the messages of a bag, see [`BagReader::into_messages`].
pub struct Messages {
    path: PathBuf,
    src: Source,
    runs: VecDeque<Vec<ChunkSpan>>,
    channels: ChannelTable,
    ready: VecDeque<RawMessage>,
    pending: Option<BagError>,
    /// The scan's damage, told after every message before it.
    after_runs: Option<Damage>,
    expected: Option<u64>,
    /// What counted `expected`: the summary, or the scan at open.
    counted_by: &'static str,
    delivered: u64,
    done: bool,
}

impl Messages {
    fn empty(path: PathBuf, src: Source) -> Messages {
        Messages {
            path,
            src,
            runs: VecDeque::new(),
            channels: ChannelTable::default(),
            ready: VecDeque::new(),
            pending: None,
            after_runs: None,
            expected: None,
            counted_by: "the summary counts",
            delivered: 0,
            done: false,
        }
    }

    /// Decodes the next run of time-overlapping spans, in file order, sorted by log time.
    fn load_next_run(&mut self) -> bool {
        let Some(mut run) = self.runs.pop_front() else {
            return false;
        };
        run.sort_by_key(|c| c.offset);
        let mut messages = Vec::new();
        for span in run {
            match read_span(&self.src, span, &mut self.channels) {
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
        self.after_runs = None;
        self.pending = Some(BagError::Damaged {
            path: self.path.clone(),
            damage,
        });
    }

    /// After the last run: the summary's (or the scan's) message count must match what the
    /// spans held; then the scan's damage, if any.
    fn finish_runs(&mut self) {
        if let Some(expected) = self.expected.take() {
            if expected != self.delivered {
                let offset = self.src.len();
                self.set_damage(Damage {
                    offset,
                    reason: format!(
                        "{} {expected} messages but the chunks held {}",
                        self.counted_by, self.delivered
                    ),
                });
                return;
            }
        }
        if let Some(damage) = self.after_runs.take() {
            self.set_damage(damage);
        }
    }
}

/// The messages of one span: a chunk decoded, or a run of loose message records parsed.
fn read_span(
    src: &Source,
    span: ChunkSpan,
    channels: &mut ChannelTable,
) -> Result<Vec<RawMessage>, Damage> {
    check_record_len(
        span.offset,
        op::CHUNK,
        span.length.saturating_sub(PREFIX as u64),
    )?;
    let bytes = src.read_at(span.offset, span.length as usize)?;
    match span.kind {
        SpanKind::Chunk => decode_chunk(&bytes, span.offset, channels),
        SpanKind::LooseMessages => {
            let mut out = Vec::new();
            let mut pos = 0;
            while pos < bytes.len() {
                let at = span.offset + pos as u64;
                let frame = records::frame_at(&bytes, pos).map_err(|d| Damage {
                    offset: span.offset + d.offset,
                    ..d
                })?;
                let message = channels
                    .message(frame.body)
                    .map_err(|reason| Damage { offset: at, reason })?;
                out.push(message);
                pos = frame.end;
            }
            Ok(out)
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
                self.finish_runs();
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
            ..Messages::empty(path.as_ref().to_path_buf(), Source::Memory(Vec::new()))
        },
    }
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
// The linear scan

/// Largest record body the scan reads (a chunk stored uncompressed is its records plus a
/// header); a longer one is refused as beyond the reader, not read.
const MAX_SCANNED_RECORD: u64 = MAX_CHUNK_BYTES as u64 + 4096;
/// Loose message records joined into one span, at most (bytes of file).
const LOOSE_SPAN_BYTES: u64 = 1 << 20;

/// Reads the data section record by record, noting every complete chunk and every run of
/// loose messages as a span, and stops at the first record it cannot use. Holds no message.
fn scan(src: &Source, not_indexed: NotIndexed) -> Scan {
    let mut scan = Scan {
        channels: ChannelTable::default(),
        spans: Vec::new(),
        messages: 0,
        damage: None,
    };
    let mut pos = mcap::MAGIC.len() as u64;
    scan.damage = loop {
        if pos == src.len() {
            break Some(scan_damage(pos, unfinished_reason(&scan)));
        }
        let header = match record_header(src, pos) {
            Ok(header) => header,
            Err(d) => break Some(d),
        };
        if header.opcode == op::DATA_END {
            break data_end_verdict(src, pos, header, not_indexed);
        }
        if let Err(d) = scan_record(src, pos, header, &mut scan) {
            break Some(d);
        }
        pos = header.end;
    };
    scan
}

/// Opcode and extent of the record at `pos`, checked against the file's length.
#[derive(Clone, Copy)]
struct RecordHeader {
    opcode: u8,
    end: u64,
}

impl RecordHeader {
    fn body_len(self, pos: u64) -> u64 {
        self.end - pos - PREFIX as u64
    }
}

fn scan_damage(offset: u64, reason: impl Into<String>) -> Damage {
    Damage {
        offset,
        reason: reason.into(),
    }
}

fn record_header(src: &Source, pos: u64) -> Result<RecordHeader, Damage> {
    let prefix = src
        .read_at(pos, PREFIX)
        .map_err(|_| scan_damage(pos, "file cut off inside a record header (truncated)"))?;
    let opcode = prefix[0];
    let len = u64_at(&prefix, 1).unwrap_or(u64::MAX);
    let end = (pos + PREFIX as u64)
        .checked_add(len)
        .filter(|&end| end <= src.len());
    let Some(end) = end else {
        let reason = format!(
            "record (opcode 0x{opcode:02x}) of {len} bytes runs past the end of the \
             {}-byte file (truncated, or its length is corrupt)",
            src.len()
        );
        return Err(scan_damage(pos, reason));
    };
    Ok(RecordHeader { opcode, end })
}

/// The record at `offset` of `len` body bytes, if the reader reads records that long.
fn check_record_len(offset: u64, opcode: u8, len: u64) -> Result<(), Damage> {
    if len <= MAX_SCANNED_RECORD {
        return Ok(());
    }
    Err(scan_damage(
        offset,
        format!(
            "record (opcode 0x{opcode:02x}) of {len} bytes is larger than this reader reads \
             ({} MiB)",
            MAX_SCANNED_RECORD >> 20
        ),
    ))
}

/// The body of the record at `pos` (bounded by [`MAX_SCANNED_RECORD`]).
fn record_body(src: &Source, pos: u64, header: RecordHeader) -> Result<Vec<u8>, Damage> {
    let len = header.body_len(pos);
    check_record_len(pos, header.opcode, len)?;
    src.read_at(pos + PREFIX as u64, len as usize)
}

fn scan_record(
    src: &Source,
    pos: u64,
    header: RecordHeader,
    scan: &mut Scan,
) -> Result<(), Damage> {
    let bad = |reason: String| scan_damage(pos, reason);
    match header.opcode {
        op::SCHEMA | op::CHANNEL => {
            let body = record_body(src, pos, header)?;
            scan.channels.add(header.opcode, &body).map_err(bad)
        }
        op::MESSAGE => {
            let body = record_body(src, pos, header)?;
            let message = scan.channels.message(&body).map_err(bad)?;
            scan.add_loose(pos, header.end, message.log_time_ns);
            Ok(())
        }
        op::CHUNK => {
            let length = header.end - pos;
            check_record_len(pos, header.opcode, header.body_len(pos))?;
            let record = src.read_at(pos, length as usize)?;
            let messages = decode_chunk(&record, pos, &mut scan.channels)?;
            scan.add_chunk(pos, length, &messages);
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

impl Scan {
    fn add_chunk(&mut self, offset: u64, length: u64, messages: &[RawMessage]) {
        let times = messages.iter().map(|m| m.log_time_ns);
        let (Some(start), Some(end)) = (times.clone().min(), times.max()) else {
            return;
        };
        self.messages += messages.len() as u64;
        self.spans.push(ChunkSpan {
            offset,
            length,
            start,
            end,
            kind: SpanKind::Chunk,
        });
    }

    /// A loose message record `[offset, end)`: joins the last span when it ends right here.
    fn add_loose(&mut self, offset: u64, end: u64, log_time_ns: u64) {
        self.messages += 1;
        if let Some(last) = self.spans.last_mut() {
            let joins = last.kind == SpanKind::LooseMessages
                && last.offset + last.length == offset
                && last.length < LOOSE_SPAN_BYTES;
            if joins {
                last.length = end - last.offset;
                last.start = last.start.min(log_time_ns);
                last.end = last.end.max(log_time_ns);
                return;
            }
        }
        self.spans.push(ChunkSpan {
            offset,
            length: end - offset,
            start: log_time_ns,
            end: log_time_ns,
            kind: SpanKind::LooseMessages,
        });
    }
}

fn unfinished_reason(scan: &Scan) -> String {
    format!(
        "the file ends after {} messages in complete chunks, with no data-end record, summary \
         or footer: the recording was not finished (killed or crashed)",
        scan.messages
    )
}

/// At the data-end record: a data-section CRC mismatch is damage; otherwise the data is
/// complete and only the reason the summary was not used remains to be told.
fn data_end_verdict(
    src: &Source,
    pos: u64,
    header: RecordHeader,
    not_indexed: NotIndexed,
) -> Option<Damage> {
    let body = match record_body(src, pos, header) {
        Ok(body) => body,
        Err(d) => return Some(d),
    };
    let saved = u32_at(&body, 0).unwrap_or(0);
    if saved != 0 {
        match src.crc(0, pos) {
            Ok(calculated) if calculated != saved => {
                return Some(data_crc_damage(pos, saved, calculated))
            }
            Ok(_) => {}
            Err(d) => return Some(d),
        }
    }
    not_indexed.map(|d| Damage {
        reason: format!("{}; every chunk was still read by a linear scan", d.reason),
        ..d
    })
}

#[cfg(test)]
mod tests {
    use super::records::{frame_at, lengths_fit, parse};
    use super::*;

    fn span(offset: u64, start: u64, end: u64) -> ChunkSpan {
        ChunkSpan {
            offset,
            length: 0,
            start,
            end,
            kind: SpanKind::Chunk,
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
