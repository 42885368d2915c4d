//! `metro_ride_node`: the ROS 2 node. Parses the command line, runs the library's node until
//! SIGINT/SIGTERM, prints one clear line on a start-up error and exits non-zero.

use std::process::ExitCode;

use metro_ride::node_config::args::RosArgs;
use metro_ride::node_config::settings::DEFAULT_NODE_NAME;

fn main() -> ExitCode {
    let result = RosArgs::from_env(DEFAULT_NODE_NAME)
        .map_err(metro_ride::dds::node::NodeError::from)
        .and_then(|args| metro_ride::dds::startup::main(&args));
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("metro_ride_node: error: {e}");
            ExitCode::from(2)
        }
    }
}
