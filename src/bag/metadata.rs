//! The rosbag2 side of a bag: the `metadata.yaml` file (format version 9, as ROS 2 Jazzy's
//! rosbag2 writes it) and the QoS profiles recorded per topic.
//!
//! How it fits: [`crate::bag::record`] fills a [`BagInfo`] as it writes, stores it in the
//! directory as `metadata.yaml` (wrapped in `rosbag2_bagfile_information:`) and in the MCAP file
//! as the `rosbag2` metadata record (unwrapped, key `serialized_metadata`), exactly the two places
//! rosbag2's MCAP plugin uses. The same [`Qos`] is written, as a one-element YAML list, into each
//! MCAP channel's `offered_qos_profiles`. [`crate::bag::read`] uses the lenient
//! [`BagFileList`] to find the `.mcap` file of any rosbag2 directory.
//!
//! Field names and value spellings follow rosbag2's `yaml.hpp` / `qos.cpp` for version 9:
//! durations are `{nanoseconds: N}`, start times `{nanoseconds_since_epoch: T}`, QoS enums are
//! lower-case words (`keep_last`, `reliable`, `transient_local`, `automatic`), and QoS durations
//! are `{sec, nsec}` with "infinite" written as rmw's `{sec: 9223372036, nsec: 854775807}`.

use std::collections::BTreeMap;
use std::time::Duration;

use serde::{Deserialize, Serialize};

/// The rosbag2 metadata format version written (Jazzy).
pub const ROSBAG2_VERSION: u32 = 9;

/// The ROS distribution named in the metadata.
pub const ROS_DISTRO: &str = "jazzy";

/// Name of the MCAP metadata record holding the bag metadata, as rosbag2 writes it.
pub const MCAP_METADATA_NAME: &str = "rosbag2";

/// Key of the YAML text inside the [`MCAP_METADATA_NAME`] record.
pub const MCAP_METADATA_KEY: &str = "serialized_metadata";

/// QoS history kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum History {
    /// Keep the last `depth` samples.
    KeepLast,
    /// Keep every sample.
    KeepAll,
}

/// QoS reliability kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Reliability {
    /// Retransmit until acknowledged.
    Reliable,
    /// Send once.
    BestEffort,
}

/// QoS durability kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Durability {
    /// Only live samples.
    Volatile,
    /// Late joiners get the last `depth` samples.
    TransientLocal,
}

/// QoS liveliness kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Liveliness {
    /// Asserted by the middleware.
    Automatic,
    /// Asserted by publishing on the topic.
    ManualByTopic,
}

/// A QoS duration as rosbag2 writes it: seconds and nanoseconds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct RmwTime {
    /// Whole seconds.
    pub sec: u64,
    /// Nanoseconds.
    pub nsec: u64,
}

impl RmwTime {
    /// rmw's `RMW_DURATION_INFINITE`, what a publisher without the policy reports.
    pub const INFINITE: RmwTime = RmwTime {
        sec: 9_223_372_036,
        nsec: 854_775_807,
    };

    /// `Some(d)` as seconds + nanoseconds, `None` as [`Self::INFINITE`].
    pub fn from_duration(d: Option<Duration>) -> RmwTime {
        match d {
            Some(d) => RmwTime {
                sec: d.as_secs(),
                nsec: u64::from(d.subsec_nanos()),
            },
            None => RmwTime::INFINITE,
        }
    }
}

/// The QoS profile a topic was offered with, in rosbag2's version-9 layout (field order as
/// rosbag2 writes it).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Qos {
    /// History kind.
    pub history: History,
    /// History depth (ignored for keep-all).
    pub depth: u32,
    /// Reliability.
    pub reliability: Reliability,
    /// Durability.
    pub durability: Durability,
    /// Deadline.
    pub deadline: RmwTime,
    /// Lifespan.
    pub lifespan: RmwTime,
    /// Liveliness.
    pub liveliness: Liveliness,
    /// Liveliness lease duration.
    pub liveliness_lease_duration: RmwTime,
    /// Whether the topic name bypasses the `rt/` prefix.
    pub avoid_ros_namespace_conventions: bool,
}

impl Qos {
    /// ROS 2's rmw default: reliable, volatile, keep last 10 (what `ros2 topic pub` offers).
    pub fn rmw_default() -> Qos {
        Qos {
            history: History::KeepLast,
            depth: 10,
            reliability: Reliability::Reliable,
            durability: Durability::Volatile,
            deadline: RmwTime::INFINITE,
            lifespan: RmwTime::INFINITE,
            liveliness: Liveliness::Automatic,
            liveliness_lease_duration: RmwTime::INFINITE,
            avoid_ros_namespace_conventions: false,
        }
    }

    /// Reliable, transient-local, keep last `depth` (latched topics such as `/ride/modes`).
    pub fn transient_local(depth: u32) -> Qos {
        Qos {
            depth,
            durability: Durability::TransientLocal,
            ..Qos::rmw_default()
        }
    }

    /// Best-effort, volatile, keep last 5 (rclcpp's `sensor_data`).
    pub fn sensor_data() -> Qos {
        Qos {
            depth: 5,
            reliability: Reliability::BestEffort,
            ..Qos::rmw_default()
        }
    }

    /// The channel metadata value `offered_qos_profiles`: a YAML list holding this profile.
    pub fn offered_profiles_yaml(&self) -> Result<String, serde_yaml_ng::Error> {
        serde_yaml_ng::to_string(&[self])
    }
}

/// `{nanoseconds: N}`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Nanoseconds {
    /// The duration in nanoseconds.
    pub nanoseconds: u64,
}

/// `{nanoseconds_since_epoch: T}`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct SinceEpoch {
    /// Nanoseconds since the Unix epoch (or since the clock's origin for simulated time).
    pub nanoseconds_since_epoch: u64,
}

/// One topic as listed in the metadata.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TopicMetadata {
    /// Topic name, e.g. `/ride/comfort`.
    pub name: String,
    /// ROS type, `pkg/msg/Type`.
    #[serde(rename = "type")]
    pub type_name: String,
    /// Always `cdr`.
    pub serialization_format: String,
    /// The profiles the topic was offered with.
    pub offered_qos_profiles: Vec<Qos>,
    /// The type's RIHS01 hash (`RIHS01_` and 64 hex digits); empty in bags that lack it.
    pub type_description_hash: String,
}

/// A topic and how many of its messages the bag holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TopicWithCount {
    /// The topic.
    pub topic_metadata: TopicMetadata,
    /// Messages recorded on it.
    pub message_count: u64,
}

/// One storage file of the bag.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FileInfo {
    /// File name relative to the bag directory.
    pub path: String,
    /// Log time of the first message.
    pub starting_time: SinceEpoch,
    /// Last minus first log time.
    pub duration: Nanoseconds,
    /// Messages in the file.
    pub message_count: u64,
}

/// The body of `metadata.yaml` (rosbag2 `BagMetadata`, version 9).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BagInfo {
    /// Format version, [`ROSBAG2_VERSION`].
    pub version: u32,
    /// Storage plugin, `mcap`.
    pub storage_identifier: String,
    /// Last minus first log time.
    pub duration: Nanoseconds,
    /// Log time of the first message.
    pub starting_time: SinceEpoch,
    /// Messages in the bag.
    pub message_count: u64,
    /// Every topic with its message count.
    pub topics_with_message_count: Vec<TopicWithCount>,
    /// Empty: no file or message compression (the MCAP chunks are compressed inside).
    pub compression_format: String,
    /// Empty.
    pub compression_mode: String,
    /// The storage files, relative to the directory.
    pub relative_file_paths: Vec<String>,
    /// Per-file details.
    pub files: Vec<FileInfo>,
    /// Free-form key/values; none written.
    pub custom_data: Option<BTreeMap<String, String>>,
    /// [`ROS_DISTRO`].
    pub ros_distro: String,
}

impl BagInfo {
    /// Metadata of a bag holding `topics` in the single file `file_name`, with messages logged
    /// between `time_span` (first, last) if any.
    pub fn new(
        file_name: &str,
        topics: Vec<TopicWithCount>,
        time_span: Option<(u64, u64)>,
    ) -> Self {
        let (first, last) = time_span.unwrap_or((0, 0));
        let starting_time = SinceEpoch {
            nanoseconds_since_epoch: first,
        };
        let duration = Nanoseconds {
            nanoseconds: last.saturating_sub(first),
        };
        let message_count = topics.iter().map(|t| t.message_count).sum();
        BagInfo {
            version: ROSBAG2_VERSION,
            storage_identifier: "mcap".into(),
            duration,
            starting_time,
            message_count,
            topics_with_message_count: topics,
            compression_format: String::new(),
            compression_mode: String::new(),
            relative_file_paths: vec![file_name.to_owned()],
            files: vec![FileInfo {
                path: file_name.to_owned(),
                starting_time,
                duration,
                message_count,
            }],
            custom_data: None,
            ros_distro: ROS_DISTRO.into(),
        }
    }

    /// The `metadata.yaml` text: this body under `rosbag2_bagfile_information:`.
    pub fn to_metadata_yaml(&self) -> Result<String, serde_yaml_ng::Error> {
        serde_yaml_ng::to_string(&MetadataFile {
            rosbag2_bagfile_information: self.clone(),
        })
    }

    /// The text of the MCAP `rosbag2` metadata record: this body, unwrapped.
    pub fn to_serialized_metadata(&self) -> Result<String, serde_yaml_ng::Error> {
        serde_yaml_ng::to_string(self)
    }

    /// Parses a `metadata.yaml` text written by [`Self::to_metadata_yaml`].
    pub fn from_metadata_yaml(text: &str) -> Result<BagInfo, serde_yaml_ng::Error> {
        serde_yaml_ng::from_str::<MetadataFile>(text).map(|m| m.rosbag2_bagfile_information)
    }
}

#[derive(Serialize, Deserialize)]
struct MetadataFile {
    rosbag2_bagfile_information: BagInfo,
}

/// The part of any rosbag2 `metadata.yaml` the reader needs, parsed leniently (any version).
#[derive(Debug, Clone, Default, Deserialize)]
pub struct BagFileList {
    /// Storage plugin, e.g. `mcap` or `sqlite3`.
    #[serde(default)]
    pub storage_identifier: String,
    /// The storage files, relative to the directory.
    #[serde(default)]
    pub relative_file_paths: Vec<String>,
}

impl BagFileList {
    /// Parses the `rosbag2_bagfile_information` of a `metadata.yaml` text.
    pub fn from_metadata_yaml(text: &str) -> Result<BagFileList, serde_yaml_ng::Error> {
        #[derive(Deserialize)]
        struct Wrapper {
            rosbag2_bagfile_information: BagFileList,
        }
        serde_yaml_ng::from_str::<Wrapper>(text).map(|w| w.rosbag2_bagfile_information)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn qos_yaml_is_rosbag2_v9() {
        let yaml = Qos::rmw_default().offered_profiles_yaml().expect("yaml");
        let want = "- history: keep_last\n  depth: 10\n  reliability: reliable\n  \
                    durability: volatile\n  deadline:\n    sec: 9223372036\n    nsec: 854775807\n  \
                    lifespan:\n    sec: 9223372036\n    nsec: 854775807\n  liveliness: automatic\n  \
                    liveliness_lease_duration:\n    sec: 9223372036\n    nsec: 854775807\n  \
                    avoid_ros_namespace_conventions: false\n";
        assert_eq!(yaml, want);
        let tl = Qos::transient_local(1)
            .offered_profiles_yaml()
            .expect("yaml");
        assert!(tl.contains("durability: transient_local") && tl.contains("depth: 1"));
        assert!(Qos::sensor_data()
            .offered_profiles_yaml()
            .expect("yaml")
            .contains("reliability: best_effort"));
    }

    #[test]
    fn metadata_round_trips_and_lists_files() {
        let topic = TopicWithCount {
            topic_metadata: TopicMetadata {
                name: "/train/speed".into(),
                type_name: "std_msgs/msg/Float64".into(),
                serialization_format: "cdr".into(),
                offered_qos_profiles: vec![Qos::rmw_default()],
                type_description_hash: String::new(),
            },
            message_count: 3,
        };
        let info = BagInfo::new("b_0.mcap", vec![topic], Some((10, 25)));
        let text = info.to_metadata_yaml().expect("yaml");
        assert!(text.starts_with("rosbag2_bagfile_information:\n  version: 9\n"));
        assert!(text.contains("type: std_msgs/msg/Float64"));
        assert_eq!(BagInfo::from_metadata_yaml(&text).expect("parse"), info);
        assert_eq!(info.duration.nanoseconds, 15);
        let files = BagFileList::from_metadata_yaml(&text).expect("lenient");
        assert_eq!(files.relative_file_paths, vec!["b_0.mcap".to_string()]);
        assert_eq!(files.storage_identifier, "mcap");
    }
}
