//! Type descriptions as rosidl has them: every shipped type (each message, each service with its
//! request, response and event message) described field by field as
//! `type_description_interfaces/msg/TypeDescription` does, with the types it refers to, its
//! RIHS01 hash and its source text; and the answer of the `~/get_type_description` service
//! (`type_description_interfaces/srv/GetTypeDescription`, ROS 2 Jazzy and later) built from them.
//!
//! How it fits: `build.rs` writes [`TYPE_DESCRIPTIONS`] from the `.msg` and `.srv` files (the
//! same data the hashes are computed from, with the default values rosidl writes, e.g. `1.0`
//! for a `float64` default of `1`, `True` for a `bool` `true`); [`answer`] looks a request up
//! there. The node's service (`dds::type_description`) only moves requests and responses.

use super::{
    Field, FieldType, GetTypeDescriptionRequest, GetTypeDescriptionResponse,
    IndividualTypeDescription, TypeDescription, TypeSource, TYPE_DESCRIPTIONS,
};

/// One field of a [`Described`] type, as `type_description_interfaces/msg/Field` has it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DescribedField {
    /// The field's name.
    pub name: &'static str,
    /// `FieldType::FIELD_TYPE_*`.
    pub type_id: u8,
    /// The size of a fixed array, the bound of a bounded sequence, else 0.
    pub capacity: u64,
    /// The bound of a bounded string (or of its elements), else 0.
    pub string_capacity: u64,
    /// The nested type, `pkg/msg/Type`, or empty.
    pub nested_type_name: &'static str,
    /// The default value as rosidl writes it, or empty.
    pub default_value: &'static str,
}

/// One shipped type: its description, hash, the types it refers to and its source.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Described {
    /// `pkg/msg/Type`, `pkg/srv/Name`, `pkg/srv/Name_Request`, ...
    pub type_name: &'static str,
    /// Its RIHS01 hash.
    pub type_hash: &'static str,
    /// Its fields in order (rosidl's one `uint8` for a type without fields included).
    pub fields: &'static [DescribedField],
    /// Every type it refers to, directly or not, sorted by name.
    pub referenced: &'static [&'static str],
    /// `msg`, `srv`, or `implicit` for a service's request, response and event.
    pub encoding: &'static str,
    /// The `.msg` or `.srv` text (our copy under `msg/`); empty for `implicit`.
    pub source: &'static str,
}

/// The shipped type called `type_name`, if any.
pub fn described(type_name: &str) -> Option<&'static Described> {
    TYPE_DESCRIPTIONS.iter().find(|d| d.type_name == type_name)
}

/// The shipped type whose hash is `type_hash`, if any.
pub fn described_by_hash(type_hash: &str) -> Option<&'static Described> {
    TYPE_DESCRIPTIONS.iter().find(|d| d.type_hash == type_hash)
}

impl Described {
    /// The type alone, as `IndividualTypeDescription`.
    pub fn individual(&self) -> IndividualTypeDescription {
        IndividualTypeDescription {
            type_name: self.type_name.to_string(),
            fields: self
                .fields
                .iter()
                .map(|f| Field {
                    name: f.name.to_string(),
                    r#type: FieldType {
                        type_id: f.type_id,
                        capacity: f.capacity,
                        string_capacity: f.string_capacity,
                        nested_type_name: f.nested_type_name.to_string(),
                    },
                    default_value: f.default_value.to_string(),
                })
                .collect(),
        }
    }

    /// The types it refers to; `build.rs` ships every one of them.
    fn references(&self) -> Vec<&'static Described> {
        self.referenced
            .iter()
            .filter_map(|name| described(name))
            .collect()
    }

    /// The type with every type it refers to, as `TypeDescription`.
    pub fn type_description(&self) -> TypeDescription {
        TypeDescription {
            type_description: self.individual(),
            referenced_type_descriptions: self
                .references()
                .iter()
                .map(|d| d.individual())
                .collect(),
        }
    }

    /// Its source, then those of the types it refers to, in the same order, as rosidl lists
    /// them (`get_type_description_sources`).
    pub fn type_sources(&self) -> Vec<TypeSource> {
        std::iter::once(self)
            .chain(self.references())
            .map(|d: &Described| TypeSource {
                type_name: d.type_name.to_string(),
                encoding: d.encoding.to_string(),
                // rosidl keeps a source without its final newline.
                raw_file_contents: d.source.strip_suffix('\n').unwrap_or(d.source).to_string(),
            })
            .collect()
    }
}

/// Whether `hash` is a RIHS01 hash string: `RIHS01_` and 64 lower-case hex digits.
fn is_rihs01(hash: &str) -> bool {
    hash.strip_prefix("RIHS01_").is_some_and(|hex| {
        hex.len() == 64
            && hex
                .bytes()
                .all(|b| b.is_ascii_digit() || (b'a'..=b'f').contains(&b))
    })
}

/// The `~/get_type_description` answer to `request`, as rcl gives it: the type is found by its
/// hash; a hash that is not RIHS01 (`Failed to parse type hash`) or that no shipped type has
/// (`Type not currently in use by this node`, the node answering for every type it ships) is
/// `successful: false` with that reason, and so is a `type_name` other than the hash's type
/// (rcl does not look at the name). The sources are included when `include_type_sources` is.
pub fn answer(request: &GetTypeDescriptionRequest) -> GetTypeDescriptionResponse {
    let fail = |reason: String| GetTypeDescriptionResponse {
        successful: false,
        failure_reason: reason,
        ..GetTypeDescriptionResponse::default()
    };
    if !is_rihs01(&request.type_hash) {
        return fail("Failed to parse type hash".into());
    }
    let Some(d) = described_by_hash(&request.type_hash) else {
        return fail(match described(&request.type_name) {
            Some(known) => format!(
                "Type hash {} is not that of {} ({})",
                request.type_hash, known.type_name, known.type_hash
            ),
            None => "Type not currently in use by this node".into(),
        });
    };
    if !request.type_name.is_empty() && request.type_name != d.type_name {
        return fail(format!(
            "Type hash {} is that of {}, not of {}",
            request.type_hash, d.type_name, request.type_name
        ));
    }
    GetTypeDescriptionResponse {
        successful: true,
        failure_reason: String::new(),
        type_description: d.type_description(),
        type_sources: if request.include_type_sources {
            d.type_sources()
        } else {
            Vec::new()
        },
        extra_information: Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::msg::{Quaternion, RideComfort, RosMessage};

    fn request(type_name: &str, type_hash: &str, sources: bool) -> GetTypeDescriptionRequest {
        GetTypeDescriptionRequest {
            type_name: type_name.into(),
            type_hash: type_hash.into(),
            include_type_sources: sources,
        }
    }

    #[test]
    fn a_shipped_type_is_described_with_its_references_and_sources() {
        let r = answer(&request(
            RideComfort::TYPE_NAME,
            RideComfort::TYPE_HASH,
            true,
        ));
        assert!(r.successful, "{}", r.failure_reason);
        let td = &r.type_description;
        assert_eq!(td.type_description.type_name, "ride_msgs/msg/RideComfort");
        let names: Vec<&str> = td
            .referenced_type_descriptions
            .iter()
            .map(|t| t.type_name.as_str())
            .collect();
        assert_eq!(
            names,
            ["builtin_interfaces/msg/Time", "std_msgs/msg/Header"]
        );
        let header = &td.type_description.fields[0];
        assert_eq!(
            (header.name.as_str(), header.r#type.type_id),
            ("header", FieldType::FIELD_TYPE_NESTED_TYPE)
        );
        assert_eq!(header.r#type.nested_type_name, "std_msgs/msg/Header");
        let labels = td
            .type_description
            .fields
            .iter()
            .find(|f| f.name == "overlapping_labels")
            .expect("field");
        assert_eq!(
            labels.r#type.type_id,
            FieldType::FIELD_TYPE_STRING_UNBOUNDED_SEQUENCE
        );
        let sources: Vec<(&str, &str)> = r
            .type_sources
            .iter()
            .map(|s| (s.type_name.as_str(), s.encoding.as_str()))
            .collect();
        assert_eq!(
            sources,
            [
                ("ride_msgs/msg/RideComfort", "msg"),
                ("builtin_interfaces/msg/Time", "msg"),
                ("std_msgs/msg/Header", "msg"),
            ]
        );
        assert!(r.type_sources[0]
            .raw_file_contents
            .contains("float64 governing_weighted_rms"));
        let without = answer(&request("", RideComfort::TYPE_HASH, false));
        assert!(without.successful && without.type_sources.is_empty());
        assert_eq!(without.type_description, r.type_description);
    }

    #[test]
    fn defaults_are_written_as_rosidl_writes_them() {
        let q = answer(&request("", Quaternion::TYPE_HASH, false));
        let defaults: Vec<&str> = q
            .type_description
            .type_description
            .fields
            .iter()
            .map(|f| f.default_value.as_str())
            .collect();
        assert_eq!(defaults, ["0.0", "0.0", "0.0", "1.0"]);
        let service = described("type_description_interfaces/srv/GetTypeDescription_Request")
            .expect("shipped");
        let include = service
            .fields
            .iter()
            .find(|f| f.name == "include_type_sources")
            .expect("field");
        assert_eq!(
            (include.type_id, include.default_value),
            (FieldType::FIELD_TYPE_BOOLEAN, "True")
        );
    }

    #[test]
    fn a_wrong_or_unknown_hash_is_refused_with_a_reason() {
        let zeros = format!("RIHS01_{}", "0".repeat(64));
        for (req, reason) in [
            (
                request(RideComfort::TYPE_NAME, "RIHS01_xyz", true),
                "Failed to parse type hash".to_string(),
            ),
            (
                request("ride_msgs/msg/Nope", &zeros, true),
                "Type not currently in use by this node".to_string(),
            ),
            (
                request(RideComfort::TYPE_NAME, &zeros, true),
                format!(
                    "Type hash {zeros} is not that of ride_msgs/msg/RideComfort ({})",
                    RideComfort::TYPE_HASH
                ),
            ),
            (
                request("std_msgs/msg/Header", RideComfort::TYPE_HASH, true),
                format!(
                    "Type hash {} is that of ride_msgs/msg/RideComfort, not of std_msgs/msg/Header",
                    RideComfort::TYPE_HASH
                ),
            ),
        ] {
            let r = answer(&req);
            assert!(!r.successful, "{req:?}");
            assert_eq!(r.failure_reason, reason);
            assert!(r.type_sources.is_empty());
            assert_eq!(r.type_description, TypeDescription::default());
        }
    }

    #[test]
    fn a_service_is_described_with_its_implicit_types() {
        let d = described("type_description_interfaces/srv/GetTypeDescription").expect("shipped");
        let r = answer(&request(d.type_name, d.type_hash, true));
        assert!(r.successful, "{}", r.failure_reason);
        let fields: Vec<(&str, &str)> = r
            .type_description
            .type_description
            .fields
            .iter()
            .map(|f| (f.name.as_str(), f.r#type.nested_type_name.as_str()))
            .collect();
        assert_eq!(
            fields,
            [
                (
                    "request_message",
                    "type_description_interfaces/srv/GetTypeDescription_Request"
                ),
                (
                    "response_message",
                    "type_description_interfaces/srv/GetTypeDescription_Response"
                ),
                (
                    "event_message",
                    "type_description_interfaces/srv/GetTypeDescription_Event"
                ),
            ]
        );
        assert_eq!(r.type_sources.len(), 12);
        assert_eq!(r.type_sources[0].encoding, "srv");
        assert!(r.type_sources[0].raw_file_contents.contains("\n---\n"));
        let implicit: Vec<&str> = r
            .type_sources
            .iter()
            .filter(|s| s.encoding == "implicit")
            .map(|s| s.type_name.as_str())
            .collect();
        assert_eq!(
            implicit,
            [
                "type_description_interfaces/srv/GetTypeDescription_Event",
                "type_description_interfaces/srv/GetTypeDescription_Request",
                "type_description_interfaces/srv/GetTypeDescription_Response",
            ]
        );
        assert!(r
            .type_sources
            .iter()
            .all(|s| (s.encoding == "implicit") == s.raw_file_contents.is_empty()));
    }
}
