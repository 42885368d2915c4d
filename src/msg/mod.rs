//! The ROS 2 message types the node publishes, subscribes to and records: serde structs that
//! ros2-client 0.12 serialises to ROS-compatible CDR, generated at build time from the `.msg`
//! (and `.srv`) files under `msg/` (our `ride_msgs` package in `msg/msg/`, our copies of the
//! public ROS 2 definitions in `msg/deps/`), so the files are the one source of the wire format.
//!
//! How it fits: this is the lowest layer on the ROS side and imports nothing else from the
//! crate. The node's DDS runtime (`dds`) creates its publishers and subscriptions with these
//! types (`impl ros2_client::Message`); the bag layer (`bag`) records them to MCAP with
//! [`RosMessage::FULL_DEFINITION`] as the `ros2msg` schema (`docs/bags.md`) and [`to_cdr`] as
//! the payload; the engine (`engine::convert`) fills them from the library's results.
//!
//! `build.rs` (with `build/msgdef.rs` and `build/rustgen.rs`) writes, for every `.msg` file, a
//! struct whose fields are the `.msg` fields in order (serde serialises fields in declaration
//! order and CDR has no field names, so order *is* the format), the `.msg` constants as
//! associated `const`s, and `impl RosMessage` with the type name, the schema text and the
//! RIHS01 type hash that ROS 2 Jazzy computes (REP-2016). `tests/msg_types.rs` checks the hashes
//! against published ones and the schema text against rosbag2's concatenation rule. A `.srv`
//! gives the structs of its request and response (`GetTypeDescriptionRequest`, ...), and every
//! type, services included, is described in [`description`] for `~/get_type_description`.
//! `builtin_interfaces/Time` and `rcl_interfaces/Log` are ros2-client's own types
//! ([`Time`], [`ros2_client::log::Log`]), which get only the `RosMessage` implementation.
//!
//! CDR as ros2-client writes it: structs are their fields in order with no framing; `Vec<T>` is
//! a `uint32` count then the elements; `String` is a `uint32` count including the NUL, the
//! bytes, the NUL; `bool` and `u8` take one byte; ROS `byte`, `char` and `uint8` are all `u8`.
//! `builtin_interfaces/Time` is [`ros2_client::builtin_interfaces::Time`], which serialises
//! (through a private `{sec: i32, nanosec: u32}` wire struct) as `int32 sec, uint32 nanosec`; in
//! memory it holds `i64` nanoseconds, saturating `sec` to the `i32` range on serialisation and
//! folding a `nanosec` of 10^9 or more into `sec` on deserialisation. It has no `Default`, so
//! the structs holding one implement `Default` with [`Time::ZERO`].
//!
//! To publish: `node.create_topic(&name, message_type_name::<RideComfort>(), &qos)` and
//! `node.create_publisher::<RideComfort>(&topic, None)`.

use ros2_client::builtin_interfaces::Time;
use serde::Serialize;

pub mod description;

include!(concat!(env!("OUT_DIR"), "/messages.rs"));

/// Ties a Rust message type to its `.msg` definition; generated for every shipped type.
pub trait RosMessage {
    /// The ROS type name, `pkg/msg/Type`, e.g. `ride_msgs/msg/RideComfort`.
    const TYPE_NAME: &'static str;

    /// The rosbag2/MCAP `ros2msg` schema text: the type's `.msg` text, then for each nested type
    /// (depth-first, each once) a line of 80 `=`, a line `MSG: pkg/msg/Type` and its text.
    const FULL_DEFINITION: &'static str;

    /// The RIHS01 type hash of REP-2016 (`RIHS01_` and 64 hex digits), as rosidl computes it
    /// from the field names and types of the type and of every type it uses.
    const TYPE_HASH: &'static str;
}

/// The names, schema and hash of one shipped message type (an entry of [`MESSAGES`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MessageInfo {
    /// [`RosMessage::TYPE_NAME`].
    pub type_name: &'static str,
    /// [`RosMessage::FULL_DEFINITION`].
    pub full_definition: &'static str,
    /// [`RosMessage::TYPE_HASH`].
    pub type_hash: &'static str,
}

impl MessageInfo {
    /// The entry of `T`.
    pub const fn of<T: RosMessage>() -> MessageInfo {
        MessageInfo {
            type_name: T::TYPE_NAME,
            full_definition: T::FULL_DEFINITION,
            type_hash: T::TYPE_HASH,
        }
    }
}

/// The shipped message type called `type_name` (`pkg/msg/Type`), if any.
pub fn lookup(type_name: &str) -> Option<&'static MessageInfo> {
    MESSAGES.iter().find(|m| m.type_name == type_name)
}

/// The ros2-client type name of `T`, for `Node::create_topic`.
pub fn message_type_name<T: RosMessage>() -> ros2_client::MessageTypeName {
    let mut parts = T::TYPE_NAME.split('/');
    let package = parts.next().unwrap_or_default();
    let name = parts.next_back().unwrap_or_default();
    ros2_client::MessageTypeName::new(package, name)
}

/// The DDS type name of `T` on the wire, `pkg::msg::dds_::Type_`.
pub fn dds_type_name<T: RosMessage>() -> String {
    message_type_name::<T>().dds_msg_type()
}

/// Serialises `msg` as a little-endian CDR payload with its `00 01 00 00` encapsulation header,
/// exactly as ros2-client puts it on the wire (what rosbag2 stores in a bag).
pub fn to_cdr<T: Serialize>(
    msg: &T,
) -> Result<Vec<u8>, ros2_client::dds::rustdds::cdr_encoding::Error> {
    let body = ros2_client::dds::rustdds::cdr_encoding::to_vec::<T, byteorder::LittleEndian>(msg)?;
    let mut out = Vec::with_capacity(body.len() + 4);
    out.extend_from_slice(&[0, 1, 0, 0]);
    out.extend_from_slice(&body);
    Ok(out)
}

/// Errors from [`from_cdr`].
#[derive(Debug, thiserror::Error)]
pub enum FromCdrError {
    /// The payload is shorter than the 4-byte encapsulation header.
    #[error("CDR payload of {0} bytes is shorter than its 4-byte header")]
    Short(usize),
    /// The encapsulation header is not plain CDR.
    #[error("CDR encapsulation {0:02x} {1:02x} is neither CDR_BE (00 00) nor CDR_LE (00 01)")]
    Encapsulation(u8, u8),
    /// The body does not decode as the type.
    #[error(transparent)]
    Cdr(#[from] ros2_client::dds::rustdds::cdr_encoding::Error),
}

/// Deserialises a CDR payload that starts with its encapsulation header (either byte order).
pub fn from_cdr<T: serde::de::DeserializeOwned>(bytes: &[u8]) -> Result<T, FromCdrError> {
    use ros2_client::dds::rustdds::cdr_encoding::from_bytes;
    if bytes.len() < 4 {
        return Err(FromCdrError::Short(bytes.len()));
    }
    let body = &bytes[4..];
    let (msg, _used) = match (bytes[0], bytes[1]) {
        (0, 1) => from_bytes::<T, byteorder::LittleEndian>(body)?,
        (0, 0) => from_bytes::<T, byteorder::BigEndian>(body)?,
        (a, b) => return Err(FromCdrError::Encapsulation(a, b)),
    };
    Ok(msg)
}

/// Splits a [`Time`] into its wire fields `(sec, nanosec)`, as its serialisation does
/// (floor division, `nanosec` in `[0, 10^9)`, `sec` saturated to the `i32` range).
pub fn time_parts(t: &Time) -> (i32, u32) {
    let nanos = t.to_nanos();
    let sec = nanos.div_euclid(1_000_000_000);
    let nanosec = nanos.rem_euclid(1_000_000_000) as u32;
    match i32::try_from(sec) {
        Ok(s) => (s, nanosec),
        Err(_) if sec > 0 => (i32::MAX, nanosec),
        Err(_) => (i32::MIN, nanosec),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn type_names() {
        let t = message_type_name::<RideComfort>();
        assert_eq!(
            (t.package_name(), t.type_name()),
            ("ride_msgs", "RideComfort")
        );
        assert_eq!(
            dds_type_name::<RideComfort>(),
            "ride_msgs::msg::dds_::RideComfort_"
        );
        assert_eq!(dds_type_name::<Header>(), "std_msgs::msg::dds_::Header_");
    }

    #[test]
    fn time_serialises_as_sec_nanosec() {
        // -1.5 s is {sec: -2, nanosec: 5e8} on the wire.
        let t = Time::from_nanos(-1_500_000_000);
        assert_eq!(time_parts(&t), (-2, 500_000_000));
        let bytes = to_cdr(&Clock { clock: t }).expect("serialises");
        let mut want = vec![0u8, 1, 0, 0];
        want.extend_from_slice(&(-2i32).to_le_bytes());
        want.extend_from_slice(&500_000_000u32.to_le_bytes());
        assert_eq!(bytes, want);
        let back: Clock = from_cdr(&bytes).expect("deserialises");
        assert_eq!(back.clock, t);
        // Beyond 2038 the seconds saturate.
        let far = Time::from_nanos(i64::MAX);
        assert_eq!(time_parts(&far).0, i32::MAX);
        let bytes = to_cdr(&far).expect("serialises");
        assert_eq!(bytes[4..8], i32::MAX.to_le_bytes());
    }

    #[test]
    fn from_cdr_checks_the_header() {
        assert!(matches!(
            from_cdr::<Float64>(&[0, 1]),
            Err(FromCdrError::Short(2))
        ));
        assert!(matches!(
            from_cdr::<Float64>(&[0, 3, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]),
            Err(FromCdrError::Encapsulation(0, 3))
        ));
        let be = [0u8, 0, 0, 0, 0x3f, 0xf0, 0, 0, 0, 0, 0, 0];
        assert_eq!(from_cdr::<Float64>(&be).expect("BE").data, 1.0);
        assert!(from_cdr::<Float64>(&[0, 1, 0, 0, 1, 2]).is_err());
    }
}
