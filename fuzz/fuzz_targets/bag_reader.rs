//! The bag reader on any bytes as a `.mcap` file: every message it yields or an error, never a
//! panic or an abort (chunk sizes and counts are bounded), and the `metadata.yaml` parser on
//! the same bytes as text.
#![no_main]

use libfuzzer_sys::fuzz_target;
use metro_ride::bag::BagReader;

fuzz_target!(|data: &[u8]| {
    if let Ok(reader) = BagReader::from_bytes("fuzz.mcap", data.to_vec()) {
        for message in reader.into_messages().take(100_000) {
            if let Ok(m) = message {
                let _ = metro_ride::msg::from_cdr::<metro_ride::msg::Float64>(&m.data);
            }
        }
    }
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = metro_ride::bag::metadata::BagFileList::from_metadata_yaml(text);
    }
});
