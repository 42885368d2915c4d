//! The model configuration loader on any text: an error or a configuration, never a panic, and
//! fast (nesting and size are checked before parsing).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = metro_ride::params::Config::from_yaml_str(text);
    }
});
