//! The `metro_ride_node` DDS node: start-up ([`startup`]), discovery from the environment
//! ([`discovery`], with [`port_guard`] keeping RustDDS on a participant id whose ports are its
//! own), the `--demo` feed ([`demo`]), the `--record` bag sink ([`recorder`]), the type hashes
//! every endpoint announces in discovery ([`type_hash`]), the `~/get_type_description` service
//! ([`type_description`]), the parameter services ([`parameters`]) and the async select loop
//! itself ([`node`]), which hands every sample, tick and parameter request to
//! [`crate::engine`].

pub mod demo;
pub mod discovery;
pub mod node;
pub mod parameters;
pub mod port_guard;
pub mod recorder;
pub mod startup;
pub mod type_description;
pub mod type_hash;
