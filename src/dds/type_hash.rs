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
//!
//! The endpoints ros2-client creates by itself (`/parameter_events`, and the request and reply
//! topics of the node's services) take no QoS from the node: [`announce_library_endpoints`]
//! gives the participant their hashes by DDS type name instead (the participant part of the
//! patch), as rmw announces them: a service's hash on both of its topics.

use ros2_client::dds::rustdds::dds::CreateError;
use ros2_client::dds::rustdds::policy::UserData;
use ros2_client::dds::rustdds::qos::HasQoSPolicy;
use ros2_client::dds::rustdds::{DomainParticipant, Topic, TopicDescription};

use crate::msg::description::described;

/// The types of the endpoints ros2-client creates for the node: `/parameter_events`, the
/// parameter services of [`crate::dds::parameters`] and `~/get_type_description`.
const LIBRARY_TYPES: [&str; 8] = [
    "rcl_interfaces/msg/ParameterEvent",
    "rcl_interfaces/srv/ListParameters",
    "rcl_interfaces/srv/GetParameters",
    "rcl_interfaces/srv/GetParameterTypes",
    "rcl_interfaces/srv/DescribeParameters",
    "rcl_interfaces/srv/SetParameters",
    "rcl_interfaces/srv/SetParametersAtomically",
    "type_description_interfaces/srv/GetTypeDescription",
];

/// The DDS type names of ROS type `pkg/msg/T` (`pkg::msg::dds_::T_`) or `pkg/srv/S` (its
/// request and response, `pkg::srv::dds_::S_Request_` and `..._Response_`).
fn dds_type_names(ros_type: &str) -> Vec<String> {
    let mut parts = ros_type.splitn(3, '/');
    let (Some(pkg), Some(kind), Some(name)) = (parts.next(), parts.next(), parts.next()) else {
        return Vec::new();
    };
    let base = format!("{pkg}::{kind}::dds_::{name}");
    match kind {
        "srv" => vec![format!("{base}_Request_"), format!("{base}_Response_")],
        _ => vec![format!("{base}_")],
    }
}

/// Gives `participant` the type hash of every endpoint ros2-client creates by itself, before
/// the node creates them.
pub fn announce_library_endpoints(participant: &DomainParticipant) -> Result<(), String> {
    for ros_type in LIBRARY_TYPES {
        let hash = described(ros_type)
            .ok_or_else(|| format!("no type description of {ros_type} was built"))?
            .type_hash;
        for dds_type in dds_type_names(ros_type) {
            participant.set_type_user_data(&dds_type, user_data(hash));
        }
    }
    Ok(())
}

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn library_types_are_described_and_named_as_ros2_client_names_them() {
        for t in LIBRARY_TYPES {
            assert!(described(t).is_some(), "{t}");
        }
        assert_eq!(
            dds_type_names("rcl_interfaces/srv/GetParameters"),
            vec![
                "rcl_interfaces::srv::dds_::GetParameters_Request_".to_string(),
                "rcl_interfaces::srv::dds_::GetParameters_Response_".to_string()
            ]
        );
        assert_eq!(
            dds_type_names("rcl_interfaces/msg/ParameterEvent"),
            vec!["rcl_interfaces::msg::dds_::ParameterEvent_".to_string()]
        );
    }
}
