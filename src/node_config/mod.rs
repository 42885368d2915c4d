//! The node's configuration: the `--ros-args` command line ([`args`]), the settings built from
//! parameters and remappings ([`settings`], each number within its stated range from
//! [`ranges`]) and the QoS of every endpoint ([`qos`]). Shared by
//! the DDS node, bag replay and the `metro_ride` command line; nothing here talks to DDS.

pub mod args;
pub mod names;
pub mod parameters;
pub mod params_file;
pub mod qos;
pub mod ranges;
pub mod settings;
