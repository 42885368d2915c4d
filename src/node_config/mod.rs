//! The node's configuration, shared by the DDS node, bag replay and the `metro_ride` command
//! line; nothing here talks to DDS.
//!
//! How it fits: [`args`] tokenizes the `--ros-args` command line, reading `-r` rules with
//! [`names`] (rcl name resolution and remapping) and `--params-file` files and `-p` values with
//! [`params_file`]; [`settings`] turns the parameter values for the node's resolved name into
//! [`settings::NodeSettings`], with the defaults of the parameter table in [`parameters`] and
//! the stated ranges of [`ranges`] (and changes them while the node runs:
//! [`settings::NodeSettings::updated`]); [`descriptor`] is what `ros2 param describe` says of
//! each; [`qos`] gives the QoS of every endpoint (and its rosbag2 form); [`security`] reads the SROS2 variables and `--enclave` into the enclave the DDS
//! participant is secured with.

pub mod args;
pub mod descriptor;
pub mod names;
pub mod parameters;
pub mod params_file;
pub mod qos;
pub mod ranges;
pub mod security;
pub mod settings;
