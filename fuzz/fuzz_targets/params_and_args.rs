//! A ROS 2 params file and a `--ros-args` command line: parsed, then turned into the node's
//! settings, on any text (lines are arguments).
#![no_main]

use libfuzzer_sys::fuzz_target;
use metro_ride::node_config::args::RosArgs;
use metro_ride::node_config::params_file::parse_params_yaml;
use metro_ride::node_config::settings::NodeSettings;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let _ = parse_params_yaml(text, std::path::Path::new("fuzz.yaml"));
    let args = std::iter::once("--ros-args").chain(text.lines());
    if let Ok(a) = RosArgs::parse(args, "metro_ride") {
        let _ = NodeSettings::from_args(&a, false);
    }
});
