//! The `metro_ride` command line: argument types ([`args`]) and the commands ([`commands`]),
//! each a thin layer over the library's one evaluation pipeline (`evaluate`). The binary
//! `src/bin/metro_ride.rs` only calls [`run`] and prints the error.

pub mod args;
pub mod commands;
pub mod replay;
pub mod validate;

pub use commands::{run, CliError};
