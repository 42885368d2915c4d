//! A sample from the fleet link, decoded: which car, which output, the message, its attachment.
//!
//! How it fits: the control centre's Zenoh side hands every sample's key, payload and
//! attachment to [`decode`]; a sample that decodes feeds [`state`](super::state), one that
//! does not is counted against its car (when the key names one) and logged, never a crash.

use thiserror::Error;

use super::attachment::{Attachment, AttachmentError};
use super::checks::{check_message, check_payload_size, Invalid};
use super::keys::{parse_output_key, Car, OutputKey};
pub use super::message::RideMessage;
use crate::msg::FromCdrError;

/// A decoded sample.
#[derive(Debug, Clone, PartialEq)]
pub struct Received {
    /// Its car and output.
    pub key: OutputKey,
    /// The message.
    pub message: RideMessage,
    /// Its attachment; `None` when the sample had none (then no gap can be seen).
    pub attachment: Option<Attachment>,
}

/// Why a sample was dropped.
#[derive(Debug, Error)]
pub enum ReceiveError {
    /// The key is not `metro/<line>/<car_id>/ride/<output>` with valid names.
    #[error("key {key:?} is not metro/<line>/<car_id>/ride/<output>")]
    Key {
        /// The key received.
        key: String,
    },
    /// The payload is not the output's CDR.
    #[error("{car} {output}: payload of {len} bytes does not decode: {source}")]
    Payload {
        /// The car.
        car: Car,
        /// Its output.
        output: &'static str,
        /// Payload length.
        len: usize,
        /// The decoder's reason.
        source: FromCdrError,
    },
    /// The attachment is not rmw_zenoh's.
    #[error("{car} {output}: {source}")]
    Attachment {
        /// The car.
        car: Car,
        /// Its output.
        output: &'static str,
        /// The reason.
        source: AttachmentError,
    },
    /// The payload is too large or a field is out of its bounds ([`super::checks`]).
    #[error("{car} {output}: {source}")]
    Invalid {
        /// The car.
        car: Car,
        /// Its output.
        output: &'static str,
        /// The field and its rule.
        source: Invalid,
    },
}

impl ReceiveError {
    /// The car the sample came from, when its key names one.
    pub fn car(&self) -> Option<&Car> {
        match self {
            ReceiveError::Key { .. } => None,
            ReceiveError::Payload { car, .. }
            | ReceiveError::Attachment { car, .. }
            | ReceiveError::Invalid { car, .. } => Some(car),
        }
    }

    /// What kind of refusal, for counting per car: the field that failed a check, or the
    /// decoding step (a small, fixed set).
    pub fn kind(&self) -> String {
        match self {
            ReceiveError::Key { .. } => "key".into(),
            ReceiveError::Payload { .. } => "payload does not decode".into(),
            ReceiveError::Attachment { .. } => "attachment layout".into(),
            ReceiveError::Invalid { source, .. } => source.field.clone(),
        }
    }
}

/// The output key of `key`, refusing a payload of `len` bytes larger than the output's cap:
/// called with the sample's length before its payload is copied or decoded.
pub fn check_size(key: &str, len: usize) -> Result<OutputKey, ReceiveError> {
    let key = parse_output_key(key).ok_or_else(|| ReceiveError::Key {
        key: crate::limits::shorten(key),
    })?;
    check_payload_size(key.output, len).map_err(|source| ReceiveError::Invalid {
        car: key.car.clone(),
        output: key.output.name(),
        source,
    })?;
    Ok(key)
}

/// Decodes one sample: its key, its CDR payload (at most its output's cap) and its optional
/// attachment; the message's fields are checked ([`check_message`]).
pub fn decode(
    key: &str,
    payload: &[u8],
    attachment: Option<&zenoh::bytes::ZBytes>,
) -> Result<Received, ReceiveError> {
    let key = check_size(key, payload.len())?;
    let output = key.output.name();
    let message =
        RideMessage::from_cdr(key.output, payload).map_err(|source| ReceiveError::Payload {
            car: key.car.clone(),
            output,
            len: payload.len(),
            source,
        })?;
    check_message(&message).map_err(|source| ReceiveError::Invalid {
        car: key.car.clone(),
        output,
        source,
    })?;
    let attachment = attachment
        .map(Attachment::decode)
        .transpose()
        .map_err(|source| ReceiveError::Attachment {
            car: key.car.clone(),
            output,
            source,
        })?;
    Ok(Received {
        key,
        message,
        attachment,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::msg::{to_cdr, RideComfort};

    #[test]
    fn a_comfort_sample_decodes_and_a_bad_one_names_its_car() {
        let comfort = RideComfort {
            governing_weighted_rms: 0.42,
            comfort_class: 1,
            ..Default::default()
        };
        let cdr = to_cdr(&comfort).expect("serialises");
        let got = decode("metro/green/car01/ride/comfort", &cdr, None).expect("decodes");
        assert_eq!(got.message, RideMessage::Comfort(comfort));
        assert_eq!(got.key.car.to_string(), "green/car01");

        let bad = decode("metro/green/car01/ride/comfort", &cdr[..6], None).expect_err("short");
        assert_eq!(
            bad.car().map(ToString::to_string).as_deref(),
            Some("green/car01")
        );
        assert!(bad.to_string().contains("payload of 6 bytes"), "{bad}");
        assert!(decode("metro/green/car01/ride/speed", &cdr, None)
            .expect_err("key")
            .car()
            .is_none());
        let big = to_cdr(&RideComfort {
            comfort_label: "z".repeat(5000),
            ..Default::default()
        })
        .expect("serialises");
        let e = decode("metro/green/car01/ride/comfort", &big, None).expect_err("too large");
        assert_eq!(e.kind(), "ride_msgs/msg/RideComfort payload", "{e}");
        let class = to_cdr(&RideComfort {
            comfort_class: 254,
            ..Default::default()
        })
        .expect("serialises");
        let e = decode("metro/green/car01/ride/comfort", &class, None).expect_err("class");
        assert_eq!(e.kind(), "RideComfort.comfort_class", "{e}");
        assert!(e.to_string().contains("= 254: 0 to 5"), "{e}");
        let short = zenoh::bytes::ZBytes::from(vec![0u8; 5]);
        assert!(matches!(
            decode("metro/green/car01/ride/comfort", &cdr, Some(&short)),
            Err(ReceiveError::Attachment { .. })
        ));
    }
}
