//! `metro_ride fleet --record DIR`: one rosbag2 MCAP bag of every sample the control centre
//! took, one topic per car and output.
//!
//! How it fits: the centre's loop ([`centre`](super::centre)) hands each new decoded sample's
//! CDR payload (exactly as received) to [`FleetRecorder::record`]; the bag layer's
//! [`BagWriter`] does the rest (chunking, flushing once a second, `metadata.yaml`, clean close).
//! Topics are `/metro/<line>/<car_id>/ride/<output>` with the output's `ride_msgs` type and
//! schema; log time is the receive time, publish time the attachment's source timestamp.

use std::collections::HashMap;
use std::path::Path;
use std::time::Instant;

use super::keys::OutputKey;
use crate::bag::metadata::Qos;
use crate::bag::read::ChannelInfo;
use crate::bag::record::{BagWriter, RawTopic, RecordSummary};
use crate::bag::BagError;
use crate::msg::lookup;

/// The bag being written.
pub struct FleetRecorder {
    writer: BagWriter,
    topics: HashMap<String, RawTopic>,
    qos_yaml: String,
}

impl FleetRecorder {
    /// Creates the bag directory `dir` (new, or existing and empty).
    pub fn create(dir: &Path) -> Result<FleetRecorder, BagError> {
        let qos_yaml =
            Qos::rmw_default()
                .offered_profiles_yaml()
                .map_err(|e| BagError::MetadataText {
                    path: dir.to_path_buf(),
                    reason: e.to_string(),
                })?;
        Ok(FleetRecorder {
            writer: BagWriter::create(dir)?,
            topics: HashMap::new(),
            qos_yaml,
        })
    }

    /// Records one sample: `cdr` is its payload with the encapsulation header.
    pub fn record(
        &mut self,
        key: &OutputKey,
        received_ns: u64,
        source_ns: u64,
        cdr: &[u8],
    ) -> Result<(), BagError> {
        let topic = self.topic(key)?;
        self.writer.write_raw(topic, received_ns, source_ns, cdr)
    }

    /// Flushes when the bag layer's interval has passed (call at least once a second).
    pub fn flush_if_due(&mut self) -> Result<(), BagError> {
        self.writer.flush_if_due(Instant::now()).map(|_| ())
    }

    /// Messages written so far.
    pub fn message_count(&self) -> u64 {
        self.writer.message_count()
    }

    /// Closes the bag (summary, footer, `metadata.yaml`).
    pub fn finish(self) -> Result<RecordSummary, BagError> {
        self.writer.finish()
    }

    fn topic(&mut self, key: &OutputKey) -> Result<RawTopic, BagError> {
        let name = key.car.bag_topic(key.output);
        if let Some(topic) = self.topics.get(&name) {
            return Ok(*topic);
        }
        let type_name = key.output.type_name();
        let info = lookup(type_name).ok_or_else(|| BagError::Serialize {
            topic: name.clone(),
            reason: format!("{type_name} is not a shipped message type"),
        })?;
        let channel = ChannelInfo {
            id: 0,
            topic: name.clone(),
            message_encoding: "cdr".into(),
            schema_name: type_name.into(),
            schema_encoding: "ros2msg".into(),
            schema_text: info.full_definition.into(),
            metadata: [("offered_qos_profiles".to_string(), self.qos_yaml.clone())].into(),
        };
        let topic = self.writer.add_recorded_topic(&channel)?;
        self.topics.insert(name, topic);
        Ok(topic)
    }
}
