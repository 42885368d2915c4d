//! rosbag2-compatible MCAP bags: recording the node's inputs and outputs, and reading bags back
//! for replay and checking.
//!
//! How it fits: the ROS 2 node and `metro_ride replay` write bags through [`record`]
//! ([`record::BagWriter`]: one `.mcap` file with profile `ros2` plus `metadata.yaml`, rosbag2
//! version 9); replay reads its inputs through [`read`] ([`read::read_float64_topics`] for the
//! speed and load topics, [`read::read_messages`] for everything, e.g. `replay --check` comparing
//! recorded outputs decoded with [`crate::msg::from_cdr`]). [`metadata`] holds the rosbag2
//! `metadata.yaml` layout and QoS profiles both sides share. Schemas come from the `.msg` files
//! under `msg/` through [`crate::msg::RosMessage::FULL_DEFINITION`], never retyped.
//!
//! A bag directory looks like this:
//! ```text
//! ride_2026_05_01/
//!   metadata.yaml          rosbag2_bagfile_information, version 9, storage mcap
//!   ride_2026_05_01_0.mcap profile ros2, zstd chunks, summary with Statistics and indexes
//! ```
//!
//! Crash safety (see `docs/bags.md`): the writer ends a chunk and syncs the file at least once a
//! second, so after `kill -9` or a power cut the file holds every message up to the last flush,
//! followed by nothing or by a torn record. [`read`] reads such a file by a linear scan and
//! reports where it stopped as a [`Damage`]; [`recover()`] writes a finished copy for other tools
//! (as `mcap recover`, the Go CLI, would, had we one).

pub mod metadata;
pub mod read;
pub mod record;
pub mod recover;

use std::fmt;
use std::io;
use std::path::PathBuf;

pub use metadata::Qos;
pub use read::{
    read_float64_topics, read_input_topics, read_messages, BagReader, ImuInput, Input, InputBag,
    InputCounts, InputLog, InputSample, InputStream, RawMessage, Undecodable,
};
pub use record::{BagWriter, RawTopic, Topic};
pub use recover::{recover, Recovery};

/// Where a bag stops being readable, and why.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Damage {
    /// Byte offset in the `.mcap` file of the record that could not be used.
    pub offset: u64,
    /// What is wrong there.
    pub reason: String,
}

impl fmt::Display for Damage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "at byte {}: {}", self.offset, self.reason)
    }
}

/// Errors of recording and reading bags. Every variant names the path or topic concerned.
#[derive(Debug, thiserror::Error)]
pub enum BagError {
    /// The bag directory exists and holds files: a recording never overwrites one.
    #[error("bag directory {} already exists and is not empty; choose a new name", path.display())]
    DirNotEmpty {
        /// The directory.
        path: PathBuf,
    },
    /// The bag path exists but is not a directory.
    #[error("bag path {} exists and is not a directory", path.display())]
    NotADirectory {
        /// The path.
        path: PathBuf,
    },
    /// A file-system operation failed (disk full, permission denied, ...).
    #[error("cannot {action} {}: {}", path.display(), describe_io(source))]
    Io {
        /// What was being done, e.g. "write".
        action: &'static str,
        /// The file or directory.
        path: PathBuf,
        /// The OS error.
        #[source]
        source: io::Error,
    },
    /// The MCAP library rejected an operation (not an I/O error).
    #[error("MCAP writer error on {}: {source}", path.display())]
    Mcap {
        /// The `.mcap` file.
        path: PathBuf,
        /// The library error.
        #[source]
        source: mcap::McapError,
    },
    /// An earlier write failed, so the recording cannot go on.
    #[error("recording to {} stopped after an earlier error: {first_error}", path.display())]
    Failed {
        /// The `.mcap` file.
        path: PathBuf,
        /// The error that stopped it.
        first_error: String,
    },
    /// A topic was added twice with different types.
    #[error("topic {topic} is already recorded as {existing}; cannot add it as {requested}")]
    TopicTypeClash {
        /// The topic.
        topic: String,
        /// Its recorded type.
        existing: String,
        /// The type asked for.
        requested: String,
    },
    /// A topic copied from another bag is not a ROS 2 topic.
    #[error("topic {topic} is not a ROS 2 topic (encoding `{encoding}`, schema `{schema_encoding}`; expected cdr / ros2msg)")]
    NotRos2 {
        /// The topic.
        topic: String,
        /// Its message encoding.
        encoding: String,
        /// Its schema encoding.
        schema_encoding: String,
    },
    /// A message could not be serialised to CDR.
    #[error("cannot serialise a message for {topic} to CDR: {reason}")]
    Serialize {
        /// The topic.
        topic: String,
        /// Why.
        reason: String,
    },
    /// Metadata could not be turned into YAML (should not happen).
    #[error("cannot write the bag metadata of {}: {reason}", path.display())]
    MetadataText {
        /// The bag directory.
        path: PathBuf,
        /// Why.
        reason: String,
    },
    /// The file is not an MCAP file at all.
    #[error("{} is not an MCAP file: {reason}", path.display())]
    NotMcap {
        /// The file.
        path: PathBuf,
        /// Why.
        reason: String,
    },
    /// A bag directory whose `metadata.yaml` cannot be used.
    #[error("bag {}: {reason}", path.display())]
    BadBag {
        /// The bag directory or its metadata file.
        path: PathBuf,
        /// Why.
        reason: String,
    },
    /// An input topic has the wrong type or encoding.
    #[error("topic {topic} in the bag has type {found} ({encoding}); expected {expected} (cdr)")]
    WrongType {
        /// The topic.
        topic: String,
        /// The type expected.
        expected: &'static str,
        /// The type found (schema name).
        found: String,
        /// The message encoding found.
        encoding: String,
    },
    /// A message payload does not decode as its type.
    #[error("{topic} message logged at {log_time_ns} ns does not decode as {type_name}: {reason}")]
    Payload {
        /// The topic.
        topic: String,
        /// Its log time.
        log_time_ns: u64,
        /// The type it should decode as.
        type_name: String,
        /// Why.
        reason: String,
    },
    /// The file is damaged (truncated, killed while recording, flipped bytes); every message
    /// before the damage has been delivered.
    #[error("bag file {} is damaged {damage}", path.display())]
    Damaged {
        /// The `.mcap` file.
        path: PathBuf,
        /// Where and why.
        damage: Damage,
    },
}

/// An OS error in words, spelling out the cases a recording operator must act on.
pub fn describe_io(err: &io::Error) -> String {
    match err.kind() {
        io::ErrorKind::StorageFull => format!("disk full (ENOSPC, no space left on device): {err}"),
        io::ErrorKind::PermissionDenied => format!("permission denied: {err}"),
        io::ErrorKind::ReadOnlyFilesystem => format!("read-only file system: {err}"),
        _ => err.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn disk_full_is_spelled_out() {
        let err = BagError::Io {
            action: "write",
            path: PathBuf::from("/data/bag/bag_0.mcap"),
            source: io::Error::from(io::ErrorKind::StorageFull),
        };
        let text = err.to_string();
        assert!(
            text.contains("/data/bag/bag_0.mcap") && text.contains("disk full"),
            "{text}"
        );
    }
}
