//! The demo profile CSV, the measured track profile CSV, and CDR decoding of every input type
//! (speed and load `Float64`, `Clock`), on any bytes.
#![no_main]

use libfuzzer_sys::fuzz_target;
use metro_ride::excitation::track::Profile;
use metro_ride::msg::{from_cdr, Clock, Float64};

fuzz_target!(|data: &[u8]| {
    let _ = from_cdr::<Float64>(data);
    let _ = from_cdr::<Clock>(data);
    let _ = Profile::from_csv_reader(data);
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = metro_ride::dds::demo::Profile::parse(text, "fuzz.csv");
    }
});
