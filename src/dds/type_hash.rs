//! Type hashes in discovery, as rcl has them: every publisher and subscription of the node
//! announces its type's RIHS01 hash in the USER_DATA QoS of its SEDP announcement, as
//! `typehash=RIHS01_<64 hex digits>;`, the encoding of rmw_dds_common that rmw_fastrtps and
//! rmw_cyclonedds write and rcl reads (`ros2 topic info -v`, rclpy's
//! `get_publishers_info_by_topic`).
//!
//! How it fits: [`crate::dds::node`]'s endpoint helpers pass each Topic through
//! [`with_type_hash`] before creating a publisher or subscription on it. ros2-client's
//! `QosProfile` has no user-data policy, so the hash rides on the Topic's QoS instead: RustDDS
//! (with the USER_DATA part of `patches/rustdds-0.15.1.patch`) gives an endpoint the user data of
//! its Topic when the endpoint's own QoS has none, and serialises it as PID_USER_DATA. The hash
//! itself is [`crate::msg::RosMessage::TYPE_HASH`], computed at build time from the `.msg` files.

use ros2_client::dds::rustdds::dds::CreateError;
use ros2_client::dds::rustdds::policy::UserData;
use ros2_client::dds::rustdds::qos::HasQoSPolicy;
use ros2_client::dds::rustdds::{Topic, TopicDescription};

/// The USER_DATA octets that announce `type_hash` (rmw_dds_common's
/// `encode_type_hash_for_user_data_qos`: no NUL, the `;` included).
pub fn user_data(type_hash: &str) -> Vec<u8> {
    format!("typehash={type_hash};").into_bytes()
}

/// The same Topic (name, type, kind and QoS) with `type_hash` as the user data its endpoints
/// inherit. RustDDS Topics are immutable, so this creates a new one on the Topic's participant.
pub fn with_type_hash(topic: &Topic, type_hash: &str) -> Result<Topic, CreateError> {
    let participant = topic
        .participant()
        .ok_or_else(|| CreateError::ResourceDropped {
            reason: format!("the participant of topic {}", topic.name()),
        })?;
    let qos = topic.qos().with_user_data(UserData {
        value: user_data(type_hash),
    });
    participant.create_topic(
        topic.name(),
        topic.get_type().name().to_string(),
        &qos,
        topic.kind(),
    )
}
