//! ROS 2 interface: message types ([`msgs`]), their `.msg` definitions and a schema-driven CDR
//! codec ([`msgdef`]), the `--ros-args` command line ([`args`]), and the `metro_ride_node`
//! node: start-up ([`startup`]), settings from parameters ([`settings`]), discovery from the
//! environment ([`discovery`], with [`port_guard`] keeping RustDDS on a participant id whose
//! ports are its own), the input state machine ([`input`]), wall/sim time
//! ([`clock`]), report → message conversion ([`convert`]), the speed advice and the daily
//! exposure of each evaluation ([`advisor`], [`dosimeter`]; shared with bag replay), endpoint
//! QoS ([`qos`]), the output
//! seam ([`outputs`]) with the terminal sink ([`console`]) and the `--record` bag sink ([`recorder`]), the `--demo` feed ([`demo`]), the
//! log ([`logging`]) and the async node itself ([`node`]).

pub mod advisor;
pub mod args;
pub mod clock;
pub mod console;
pub mod convert;
pub mod demo;
pub mod discovery;
pub mod dosimeter;
pub mod engine;
pub mod input;
pub mod logging;
pub mod msgdef;
pub mod msgs;
pub mod node;
pub mod outputs;
pub mod port_guard;
pub mod qos;
pub mod recorder;
pub mod settings;
pub mod startup;
