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
//! The `mcap` crate's ready-made readers are not safe on damaged files (`docs/bags.md`, "Why
//! the reader frames records itself"), so records are framed here with checked arithmetic
//! (`records`), the footer and CRCs checked before the summary is trusted (`summary`),
//! and each chunk decoded only after its CRC matched (`chunks`).

use std::collections::{BTreeMap, VecDeque};
use std::fs;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use mcap::records::op;

mod chunks;
mod inputs;
mod records;
mod summary;

use super::metadata::BagFileList;
use super::{BagError, Damage};
use chunks::{decode_chunk, time_runs, ChannelTable};
pub use inputs::{read_float64_topics, read_input_topics, ImuInput, InputLog, InputSample};
use records::{damage, frame_at, u32_at, Frame};
use summary::{data_crc_damage, index, NotIndexed};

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
    use super::records::{lengths_fit, parse};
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
