//! Recording a rosbag2 MCAP bag: [`BagWriter`].
//!
//! How it fits: the node (and `metro_ride replay` when it writes its outputs) creates one
//! [`BagWriter`] per recording, registers each topic once with [`BagWriter::add_topic`] (one
//! `ros2msg` schema per type, taken from the `.msg` files via
//! [`crate::msg::RosMessage::FULL_DEFINITION`], and one `cdr` channel per topic with
//! rosbag2's `offered_qos_profiles` / `topic_type_hash` metadata, the hash being the type's
//! RIHS01 [`crate::msg::RosMessage::TYPE_HASH`], also `metadata.yaml`'s
//! `type_description_hash`), then calls
//! [`BagWriter::write`] for every message it receives (log time = receive time) or publishes
//! (publish time = the header stamp), [`BagWriter::flush_if_due`] from a timer, and
//! [`BagWriter::finish`] on shutdown, including SIGINT/SIGTERM.
//!
//! Crash safety, from how the `mcap` 0.26 writer works:
//! * chunks are built in memory (`disable_seeking(true)` selects the crate's buffered chunk
//!   mode), so the file only ever receives whole chunk records; without it the writer puts a
//!   placeholder chunk header in the file and back-patches it, leaving a chunk of length
//!   `u64::MAX` behind after a kill;
//! * `mcap::Writer::flush` ends the open chunk (writing it and its message indexes) and flushes
//!   the `BufWriter`; the writer then calls `File::sync_data` on a cloned handle of the same
//!   file. [`BagWriter::flush_if_due`] does both at most (and, when called often enough, at
//!   least) once per [`FLUSH_INTERVAL`];
//! * `metadata.yaml` is written at creation (no topics yet) and rewritten atomically at each
//!   flush and at [`BagWriter::finish`], so a killed recording's directory is still a rosbag2
//!   layout whose counts match what was flushed.
//!
//! Errors name the file and the OS error; a full disk reads "disk full". The first failed write
//! stops the recording: later calls return [`BagError::Failed`] with that first error, never a
//! silent loss.

use std::collections::{BTreeMap, HashMap};
use std::fs::{self, File, OpenOptions};
use std::io::BufWriter;
use std::marker::PhantomData;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use mcap::records::{MessageHeader, Metadata};
use mcap::{Compression, McapError, WriteOptions};
use serde::Serialize;

use super::metadata::{
    BagInfo, Qos, TopicMetadata, TopicWithCount, MCAP_METADATA_KEY, MCAP_METADATA_NAME,
};
use super::read::ChannelInfo;
use super::BagError;
use crate::msg::{to_cdr, RosMessage};

/// Longest time recorded messages stay in memory before they are on disk.
pub const FLUSH_INTERVAL: Duration = Duration::from_secs(1);

/// Uncompressed size at which a chunk is ended even before the flush interval.
pub const CHUNK_SIZE: u64 = 1024 * 1024;

type McapFile = mcap::Writer<BufWriter<File>>;

/// A topic registered with a [`BagWriter`]; it only accepts messages of type `T`.
#[derive(Debug)]
pub struct Topic<T> {
    index: usize,
    _type: PhantomData<fn(&T)>,
}

impl<T> Clone for Topic<T> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<T> Copy for Topic<T> {}

/// A topic copied from another bag ([`BagWriter::add_recorded_topic`]); takes raw CDR bytes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RawTopic {
    index: usize,
}

struct TopicRecord {
    name: String,
    type_name: String,
    /// The RIHS01 type hash (empty for a copied topic whose bag had none).
    type_hash: String,
    qos: Vec<Qos>,
    channel_id: u16,
    count: u64,
}

/// Totals of a finished recording.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordSummary {
    /// The `.mcap` file.
    pub mcap_path: PathBuf,
    /// Messages per topic.
    pub counts: BTreeMap<String, u64>,
    /// First and last log time, if any message was written.
    pub time_span: Option<(u64, u64)>,
}

/// Writes one rosbag2 bag directory: `metadata.yaml` and `<name>_0.mcap`.
pub struct BagWriter {
    dir: PathBuf,
    file_name: String,
    mcap_path: PathBuf,
    mcap: Option<McapFile>,
    sync_handle: File,
    schemas: HashMap<String, u16>,
    topics: Vec<TopicRecord>,
    time_span: Option<(u64, u64)>,
    last_flush: Instant,
    unflushed: bool,
    flushed: u64,
    failure: Option<String>,
}

impl BagWriter {
    /// Creates the bag directory `dir` (or uses it if it exists and is empty), the `.mcap` file
    /// and an initial `metadata.yaml`, and syncs both, so an unwritable path or a full disk is
    /// an error here rather than later.
    pub fn create(dir: impl AsRef<Path>) -> Result<BagWriter, BagError> {
        let dir = dir.as_ref().to_path_buf();
        prepare_dir(&dir)?;
        let file_name = format!("{}_0.mcap", bag_name(&dir));
        let mcap_path = dir.join(&file_name);
        let file = OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&mcap_path)
            .map_err(|e| io_error("create", &mcap_path, e))?;
        Self::start(dir, file_name, mcap_path, file)
    }

    fn start(
        dir: PathBuf,
        file_name: String,
        mcap_path: PathBuf,
        file: File,
    ) -> Result<BagWriter, BagError> {
        let sync_handle = file
            .try_clone()
            .map_err(|e| io_error("open", &mcap_path, e))?;
        let mcap = write_options()
            .create(BufWriter::new(file))
            .map_err(|e| mcap_error(&mcap_path, e))?;
        let mut writer = BagWriter {
            dir,
            file_name,
            mcap_path,
            mcap: Some(mcap),
            sync_handle,
            schemas: HashMap::new(),
            topics: Vec::new(),
            time_span: None,
            last_flush: Instant::now(),
            unflushed: true,
            flushed: 0,
            failure: None,
        };
        writer.flush()?;
        Ok(writer)
    }

    /// The `.mcap` file being written.
    pub fn mcap_path(&self) -> &Path {
        &self.mcap_path
    }

    /// The bag directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Registers `topic` for messages of type `T`, offered with `qos`. The schema of `T` is
    /// written once per type, the channel once per topic; adding the same topic again with the
    /// same type returns the same handle.
    pub fn add_topic<T: RosMessage>(
        &mut self,
        topic: &str,
        qos: Qos,
    ) -> Result<Topic<T>, BagError> {
        let qos_yaml = qos
            .offered_profiles_yaml()
            .map_err(|e| self.metadata_text_error(e))?;
        let schema = || Ok(T::FULL_DEFINITION.to_string());
        let index = self.register(
            topic,
            (T::TYPE_NAME, T::TYPE_HASH),
            schema,
            vec![qos],
            qos_yaml,
        )?;
        Ok(Topic {
            index,
            _type: PhantomData,
        })
    }

    /// Registers a topic of another bag as it was recorded there (type, schema text,
    /// `offered_qos_profiles` and `topic_type_hash` kept verbatim), for copying its raw messages with
    /// [`Self::write_raw`], e.g. when recovering a damaged bag.
    pub fn add_recorded_topic(&mut self, channel: &ChannelInfo) -> Result<RawTopic, BagError> {
        if channel.message_encoding != "cdr" || channel.schema_encoding != "ros2msg" {
            return Err(BagError::NotRos2 {
                topic: channel.topic.clone(),
                encoding: channel.message_encoding.clone(),
                schema_encoding: channel.schema_encoding.clone(),
            });
        }
        let qos_yaml = channel
            .metadata
            .get("offered_qos_profiles")
            .cloned()
            .unwrap_or_default();
        let qos: Vec<Qos> = serde_yaml_ng::from_str(&qos_yaml).unwrap_or_default();
        let type_hash = channel
            .metadata
            .get("topic_type_hash")
            .map_or("", String::as_str);
        let schema = || Ok(channel.schema_text.clone());
        let index = self.register(
            &channel.topic,
            (&channel.schema_name, type_hash),
            schema,
            qos,
            qos_yaml,
        )?;
        Ok(RawTopic { index })
    }

    /// The index of `topic`, registering its schema (once per type) and channel if new;
    /// `(type_name, type_hash)` is its type.
    fn register(
        &mut self,
        topic: &str,
        (type_name, type_hash): (&str, &str),
        schema_text: impl FnOnce() -> Result<String, BagError>,
        qos: Vec<Qos>,
        qos_yaml: String,
    ) -> Result<usize, BagError> {
        if let Some(index) = self.topics.iter().position(|t| t.name == topic) {
            return self.existing_topic(index, type_name);
        }
        let schema_id = match self.schemas.get(type_name) {
            Some(&id) => id,
            None => {
                let text = schema_text()?;
                let id = self.with_mcap(|m| m.add_schema(type_name, "ros2msg", text.as_bytes()))?;
                self.schemas.insert(type_name.to_owned(), id);
                id
            }
        };
        let channel_id = self.add_channel(schema_id, topic, qos_yaml, type_hash)?;
        self.topics.push(TopicRecord {
            name: topic.to_owned(),
            type_name: type_name.to_owned(),
            type_hash: type_hash.to_owned(),
            qos,
            channel_id,
            count: 0,
        });
        self.unflushed = true;
        Ok(self.topics.len() - 1)
    }

    fn existing_topic(&self, index: usize, type_name: &str) -> Result<usize, BagError> {
        let record = &self.topics[index];
        if record.type_name != type_name {
            return Err(BagError::TopicTypeClash {
                topic: record.name.clone(),
                existing: record.type_name.clone(),
                requested: type_name.into(),
            });
        }
        Ok(index)
    }

    fn add_channel(
        &mut self,
        schema_id: u16,
        topic: &str,
        qos_yaml: String,
        type_hash: &str,
    ) -> Result<u16, BagError> {
        let metadata = BTreeMap::from([
            ("offered_qos_profiles".to_string(), qos_yaml),
            ("topic_type_hash".to_string(), type_hash.to_owned()),
        ]);
        self.with_mcap(|m| m.add_channel(schema_id, topic, "cdr", &metadata))
    }

    /// Records `msg` on `topic`: `log_time_ns` is when it was received (or published, for the
    /// node's own outputs), `publish_time_ns` its header stamp (the log time for messages
    /// without a header). Also flushes when [`FLUSH_INTERVAL`] has passed.
    pub fn write<T: Serialize>(
        &mut self,
        topic: Topic<T>,
        log_time_ns: u64,
        publish_time_ns: u64,
        msg: &T,
    ) -> Result<(), BagError> {
        let bytes = to_cdr(msg).map_err(|e| BagError::Serialize {
            topic: self.topics[topic.index].name.clone(),
            reason: e.to_string(),
        })?;
        self.write_bytes(topic.index, log_time_ns, publish_time_ns, &bytes)
    }

    /// Records an already serialised message (CDR with its encapsulation header) on a topic
    /// copied from another bag.
    pub fn write_raw(
        &mut self,
        topic: RawTopic,
        log_time_ns: u64,
        publish_time_ns: u64,
        cdr: &[u8],
    ) -> Result<(), BagError> {
        self.write_bytes(topic.index, log_time_ns, publish_time_ns, cdr)
    }

    fn write_bytes(
        &mut self,
        index: usize,
        log_time_ns: u64,
        publish_time_ns: u64,
        bytes: &[u8],
    ) -> Result<(), BagError> {
        let record = &self.topics[index];
        let header = MessageHeader {
            channel_id: record.channel_id,
            sequence: record.count as u32,
            log_time: log_time_ns,
            publish_time: publish_time_ns,
        };
        self.with_mcap(|m| m.write_to_known_channel(&header, bytes))?;
        self.topics[index].count += 1;
        self.time_span = Some(match self.time_span {
            None => (log_time_ns, log_time_ns),
            Some((a, b)) => (a.min(log_time_ns), b.max(log_time_ns)),
        });
        self.unflushed = true;
        self.flush_if_due(Instant::now()).map(|_| ())
    }

    /// Flushes (see [`Self::flush`]) if at least [`FLUSH_INTERVAL`] has passed since the last
    /// flush and something was written since; returns whether it did. Call it from a timer at
    /// 1 Hz or faster so the last messages reach the disk even when no new ones come.
    pub fn flush_if_due(&mut self, now: Instant) -> Result<bool, BagError> {
        if !self.unflushed || now.saturating_duration_since(self.last_flush) < FLUSH_INTERVAL {
            return Ok(false);
        }
        self.flush()?;
        Ok(true)
    }

    /// Ends the current chunk, writes it out, syncs the file to disk and rewrites
    /// `metadata.yaml` with the counts flushed so far.
    pub fn flush(&mut self) -> Result<(), BagError> {
        self.with_mcap(|m| m.flush())?;
        self.sync_handle
            .sync_data()
            .map_err(|e| self.fail(io_error("sync", &self.mcap_path, e)))?;
        self.write_metadata_yaml()?;
        self.last_flush = Instant::now();
        self.unflushed = false;
        self.flushed = self.message_count();
        Ok(())
    }

    /// Messages written so far.
    pub fn message_count(&self) -> u64 {
        self.topics.iter().map(|t| t.count).sum()
    }

    /// Messages that were on disk (written and synced) at the last flush: what a reader finds
    /// if the process is killed now.
    pub fn flushed_messages(&self) -> u64 {
        self.flushed
    }

    /// Finishes the bag: the `rosbag2` metadata record, the summary (schemas, channels,
    /// Statistics, chunk and metadata indexes) and footer, a final sync, and the final
    /// `metadata.yaml`.
    pub fn finish(mut self) -> Result<RecordSummary, BagError> {
        self.finish_in_place()
    }

    fn finish_in_place(&mut self) -> Result<RecordSummary, BagError> {
        let info = self.bag_info();
        let text = info
            .to_serialized_metadata()
            .map_err(|e| self.metadata_text_error(e))?;
        let record = Metadata {
            name: MCAP_METADATA_NAME.into(),
            metadata: BTreeMap::from([(MCAP_METADATA_KEY.to_string(), text)]),
        };
        self.with_mcap(|m| m.write_metadata(&record))?;
        self.with_mcap(|m| m.finish().map(|_| ()))?;
        self.close_file()?;
        self.write_metadata_yaml()?;
        Ok(self.summary())
    }

    fn close_file(&mut self) -> Result<(), BagError> {
        let Some(mcap) = self.mcap.take() else {
            return Ok(());
        };
        let file = mcap
            .into_inner()
            .into_inner()
            .map_err(|e| io_error("write", &self.mcap_path, e.into_error()))?;
        file.sync_all()
            .map_err(|e| io_error("sync", &self.mcap_path, e))
    }

    fn summary(&self) -> RecordSummary {
        RecordSummary {
            mcap_path: self.mcap_path.clone(),
            counts: self
                .topics
                .iter()
                .map(|t| (t.name.clone(), t.count))
                .collect(),
            time_span: self.time_span,
        }
    }

    fn bag_info(&self) -> BagInfo {
        let topics = self
            .topics
            .iter()
            .map(|t| TopicWithCount {
                topic_metadata: TopicMetadata {
                    name: t.name.clone(),
                    type_name: t.type_name.clone(),
                    serialization_format: "cdr".into(),
                    offered_qos_profiles: t.qos.clone(),
                    type_description_hash: t.type_hash.clone(),
                },
                message_count: t.count,
            })
            .collect();
        BagInfo::new(&self.file_name, topics, self.time_span)
    }

    fn write_metadata_yaml(&mut self) -> Result<(), BagError> {
        let text = self
            .bag_info()
            .to_metadata_yaml()
            .map_err(|e| self.metadata_text_error(e))?;
        write_atomically(&self.dir.join("metadata.yaml"), text.as_bytes()).map_err(|e| self.fail(e))
    }

    /// Runs an operation on the MCAP writer, turning its errors into [`BagError`]s and
    /// stopping the recording on the first one.
    fn with_mcap<R>(
        &mut self,
        op: impl FnOnce(&mut McapFile) -> Result<R, McapError>,
    ) -> Result<R, BagError> {
        if let Some(first_error) = &self.failure {
            return Err(BagError::Failed {
                path: self.mcap_path.clone(),
                first_error: first_error.clone(),
            });
        }
        let Some(mcap) = self.mcap.as_mut() else {
            return Err(BagError::Failed {
                path: self.mcap_path.clone(),
                first_error: "the bag was already finished".into(),
            });
        };
        op(mcap).map_err(|e| {
            let err = mcap_error(&self.mcap_path, e);
            self.fail(err)
        })
    }

    fn fail(&mut self, err: BagError) -> BagError {
        self.failure.get_or_insert_with(|| err.to_string());
        err
    }

    fn metadata_text_error(&self, e: serde_yaml_ng::Error) -> BagError {
        BagError::MetadataText {
            path: self.dir.clone(),
            reason: e.to_string(),
        }
    }
}

impl Drop for BagWriter {
    /// A writer dropped without [`BagWriter::finish`] (an early return, a panic) still finishes
    /// the file; errors can only be reported on stderr here. After a failed write the file is
    /// left as it is (readable up to its last complete chunk) rather than letting the MCAP
    /// writer try to append a summary to it.
    fn drop(&mut self) {
        if self.failure.is_some() {
            if let Some(mcap) = self.mcap.take() {
                drop(mcap.into_inner());
            }
        } else if self.mcap.is_some() {
            if let Err(e) = self.finish_in_place() {
                eprintln!(
                    "metro_ride: could not finish bag {}: {e}",
                    self.dir.display()
                );
            }
        }
    }
}

fn write_options() -> WriteOptions {
    WriteOptions::new()
        .profile("ros2")
        .library(concat!(
            "metro_ride/",
            env!("CARGO_PKG_VERSION"),
            " mcap-rust/0.26"
        ))
        .compression(Some(Compression::Zstd))
        .compression_threads(0)
        .chunk_size(Some(CHUNK_SIZE))
        .disable_seeking(true)
}

/// Creates `dir` or checks that it is an empty directory.
fn prepare_dir(dir: &Path) -> Result<(), BagError> {
    match fs::metadata(dir) {
        Ok(meta) if !meta.is_dir() => Err(BagError::NotADirectory {
            path: dir.to_path_buf(),
        }),
        Ok(_) => {
            let mut entries = fs::read_dir(dir).map_err(|e| io_error("list", dir, e))?;
            match entries.next() {
                None => Ok(()),
                Some(_) => Err(BagError::DirNotEmpty {
                    path: dir.to_path_buf(),
                }),
            }
        }
        Err(_) => fs::create_dir_all(dir).map_err(|e| io_error("create directory", dir, e)),
    }
}

/// The bag's name: the last component of its directory, as rosbag2 names its files.
fn bag_name(dir: &Path) -> String {
    dir.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .filter(|n| !n.is_empty())
        .unwrap_or_else(|| "bag".into())
}

/// Writes `path` through a synced temporary file renamed over it ([`crate::limits::write`]).
fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), BagError> {
    crate::limits::write::replace(path, bytes).map_err(|e| io_error("write", path, e))
}

fn io_error(action: &'static str, path: &Path, source: std::io::Error) -> BagError {
    BagError::Io {
        action,
        path: path.to_path_buf(),
        source,
    }
}

fn mcap_error(path: &Path, err: McapError) -> BagError {
    match err {
        McapError::Io(source) => io_error("write", path, source),
        source => BagError::Mcap {
            path: path.to_path_buf(),
            source,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::msg::Float64;

    fn scratch(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("metro_ride_rec_{name}_{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        dir
    }

    #[test]
    fn refuses_a_non_empty_directory_and_names_it() {
        let dir = scratch("nonempty");
        fs::create_dir_all(&dir).expect("mkdir");
        fs::write(dir.join("x"), b"x").expect("file");
        let err = BagWriter::create(&dir).err().expect("must refuse");
        assert!(matches!(err, BagError::DirNotEmpty { .. }));
        assert!(err.to_string().contains(&dir.display().to_string()));
        let _ = fs::remove_dir_all(&dir);
    }

    #[test]
    fn full_disk_is_an_error_at_start() {
        let dev_full = Path::new("/dev/full");
        let Ok(file) = OpenOptions::new().write(true).open(dev_full) else {
            eprintln!("no /dev/full here; skipped");
            return;
        };
        let dir = scratch("full");
        fs::create_dir_all(&dir).expect("mkdir");
        let err = BagWriter::start(dir.clone(), "full_0.mcap".into(), dev_full.into(), file)
            .err()
            .expect("writing to /dev/full must fail");
        let text = err.to_string();
        assert!(
            text.contains("disk full") && text.contains("/dev/full"),
            "{text}"
        );
        let _ = fs::remove_dir_all(&dir);
    }

    #[test]
    fn topic_types_cannot_clash() {
        let dir = scratch("clash");
        let mut bag = BagWriter::create(&dir).expect("create");
        let speed: Topic<Float64> = bag
            .add_topic("/train/speed", Qos::rmw_default())
            .expect("add");
        let again: Topic<Float64> = bag
            .add_topic("/train/speed", Qos::rmw_default())
            .expect("same");
        assert_eq!(speed.index, again.index);
        let clash = bag.add_topic::<crate::msg::Clock>("/train/speed", Qos::rmw_default());
        assert!(matches!(clash, Err(BagError::TopicTypeClash { .. })));
        bag.finish().expect("finish");
        let _ = fs::remove_dir_all(&dir);
    }
}
