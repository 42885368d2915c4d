//! The metadata every fleet sample carries: rmw_zenoh's attachment.
//!
//! rmw_zenoh attaches to each sample its sequence number, source timestamp and source GID,
//! written with zenoh-ext's serializer: two little-endian `i64`s, then the 16 GID bytes as a
//! length-prefixed sequence, 33 bytes in all. The fleet link uses the same layout, so the
//! control centre sees gaps (sequence numbers) and link latency (timestamps) per key, and
//! ROS 2 tools that read rmw_zenoh attachments read ours.

use sha2::{Digest, Sha256};
use thiserror::Error;
use zenoh::bytes::ZBytes;
use zenoh_ext::{ZDeserializer, ZSerializer};

use crate::fleet::keys::Car;

/// The encoded length: 8 + 8 + 1 (length prefix) + 16 bytes.
pub const ENCODED_LEN: usize = 33;

/// A malformed attachment.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum AttachmentError {
    /// Not the rmw_zenoh layout.
    #[error(
        "attachment of {len} bytes is not rmw_zenoh's (i64 sequence, i64 timestamp, 16-byte GID)"
    )]
    Layout {
        /// Its length in bytes.
        len: usize,
    },
}

/// A source GID: the same for every key of one car.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Gid(pub [u8; 16]);

impl Gid {
    /// The car's GID: the first 16 bytes of a SHA-256 of its line and id, so it survives
    /// restarts and differs between cars.
    pub fn of_car(car: &Car) -> Gid {
        let digest = Sha256::new()
            .chain_update(b"metro_ride fleet car\0")
            .chain_update(car.line.as_str())
            .chain_update(b"\0")
            .chain_update(car.car_id.as_str())
            .finalize();
        let mut gid = [0; 16];
        gid.copy_from_slice(&digest[..16]);
        Gid(gid)
    }
}

/// One sample's metadata.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Attachment {
    /// Per key, from 1, one more for each sample the car put (dropped ones included, so a gap
    /// shows at the receiver).
    pub sequence_number: i64,
    /// Wall clock at publication, ns since the UNIX epoch.
    pub source_timestamp_ns: i64,
    /// The publishing car.
    pub source_gid: Gid,
}

impl Attachment {
    /// The 33-byte encoding.
    pub fn encode(&self) -> ZBytes {
        let mut serializer = ZSerializer::new();
        serializer.serialize(self.sequence_number);
        serializer.serialize(self.source_timestamp_ns);
        serializer.serialize(self.source_gid.0);
        serializer.finish()
    }

    /// Reads an attachment, refusing any other layout.
    pub fn decode(bytes: &ZBytes) -> Result<Attachment, AttachmentError> {
        let layout = || AttachmentError::Layout { len: bytes.len() };
        let mut deserializer = ZDeserializer::new(bytes);
        let sequence_number = deserializer.deserialize::<i64>().map_err(|_| layout())?;
        let source_timestamp_ns = deserializer.deserialize::<i64>().map_err(|_| layout())?;
        let gid = deserializer
            .deserialize::<[u8; 16]>()
            .map_err(|_| layout())?;
        if !deserializer.done() {
            return Err(layout());
        }
        Ok(Attachment {
            sequence_number,
            source_timestamp_ns,
            source_gid: Gid(gid),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Attachment {
        let car = Car::new("green", "c7").expect("valid names");
        Attachment {
            sequence_number: 0x0102_0304_0506_0708,
            source_timestamp_ns: 1_766_000_000_123_456_789,
            source_gid: Gid::of_car(&car),
        }
    }

    #[test]
    fn layout_is_rmw_zenohs() {
        let attachment = sample();
        let bytes = attachment.encode().to_bytes().into_owned();
        assert_eq!(bytes.len(), ENCODED_LEN);
        assert_eq!(bytes[..8], 0x0102_0304_0506_0708_i64.to_le_bytes());
        assert_eq!(bytes[8..16], 1_766_000_000_123_456_789_i64.to_le_bytes());
        assert_eq!(bytes[16], 16, "the GID's length prefix");
        assert_eq!(bytes[17..], attachment.source_gid.0);
        assert_eq!(Attachment::decode(&ZBytes::from(bytes)), Ok(attachment));
    }

    #[test]
    fn other_layouts_are_refused() {
        let good = sample().encode().to_bytes().into_owned();
        for bad in [&good[..32], &[good.as_slice(), &[0]].concat()[..], &[][..]] {
            assert!(
                Attachment::decode(&ZBytes::from(bad.to_vec())).is_err(),
                "{} bytes",
                bad.len()
            );
        }
    }

    #[test]
    fn gids_tell_cars_apart_and_survive_restarts() {
        let a = Car::new("green", "c1").expect("valid");
        let b = Car::new("green", "c2").expect("valid");
        let split = Car::new("green-c", "1").expect("valid");
        assert_eq!(Gid::of_car(&a), Gid::of_car(&a.clone()));
        assert_ne!(Gid::of_car(&a), Gid::of_car(&b));
        assert_ne!(
            Gid::of_car(&Car::new("greenc", "1").expect("valid")),
            Gid::of_car(&split)
        );
    }
}
