//! What the control centre accepts from a car: the size of a sample, every field of its
//! message, its sequence number and its source time, each checked before the state or the bag
//! takes it.
//!
//! How it fits: nothing on the link is trusted. [`super::received`] refuses a payload larger
//! than [`max_payload`] before copying it and runs [`check_message`] after decoding;
//! [`super::state`] runs [`check_sequence`] and [`check_source_time`] (they need the key's last
//! sequence number and the receive clock). A refused sample is dropped and counted against its
//! car, never truncated or clamped: a value the car did not send is not shown as its. The caps
//! (docs/fleet.md, "What the centre accepts") are far above what the node sends and small
//! enough that one car cannot make the summary every console reads large.

use thiserror::Error;

use super::keys::Output;
use super::message::RideMessage;
use crate::limits::shorten;
use crate::msg::{
    FleetCar, Header, RideAdvice, RideComfort, RideExposure, RideMeasured, RideModes, RideRms,
};

/// Largest payload of a `RideModes` sample (the node's 23 modes take about 4 kB).
pub const MAX_MODES_PAYLOAD_BYTES: usize = 64 << 10;
/// Largest payload of any other output (a `RideComfort` is about 200 bytes).
pub const MAX_PAYLOAD_BYTES: usize = 4 << 10;
/// Longest comfort label (ISO 2631-1 Annex C's longest, "extremely uncomfortable", has 23).
pub const MAX_LABEL_BYTES: usize = 64;
/// Longest mode label (the node's read "bogie vertical, in phase").
pub const MAX_MODE_LABEL_BYTES: usize = 128;
/// Longest `frame_id` and `axes` (the node's own cap on free-text parameters).
pub const MAX_TEXT_BYTES: usize = crate::limits::MAX_TEXT_BYTES;
/// Longest `RideMeasured.status_text`.
pub const MAX_STATUS_TEXT_BYTES: usize = 1024;
/// Most `overlapping_labels` (there are six classes).
pub const MAX_OVERLAPPING_LABELS: usize = 6;
/// Most modes in a `RideModes`.
pub const MAX_MODES: usize = 256;
/// Most `excess_harmonics` in a `RideMeasured`.
pub const MAX_HARMONICS: usize = 64;
/// Highest acceleration value taken (weighted rms, A(8)), m/s²: about 10 g, far above any ride.
pub const MAX_ACCELERATION: f64 = 100.0;
/// Highest speed taken, m/s (540 km/h).
pub const MAX_SPEED: f64 = 150.0;
/// Highest load fraction taken (the node accepts up to 1.5).
pub const MAX_LOAD_FRACTION: f64 = 1.5;
/// Largest jump of a key's sequence number: 2³² samples is over 13 years at 10 Hz, so a larger
/// one is no real gap.
pub const MAX_SEQUENCE_JUMP: i64 = 1 << 32;
/// Earliest source time taken: 2000-01-01T00:00:00Z, ns since the epoch.
pub const MIN_SOURCE_NS: i64 = 946_684_800 * NS_PER_S;
/// Latest source time taken: `builtin_interfaces/Time`'s i32 seconds end in 2038.
pub const MAX_SOURCE_NS: i64 = i32::MAX as i64 * NS_PER_S;
/// How far ahead of the centre's clock a car's may be, ns (an hour).
pub const MAX_CLOCK_AHEAD_NS: i64 = 3600 * NS_PER_S;

const NS_PER_S: i64 = 1_000_000_000;

/// Why a sample was refused: the field, what it held, the rule.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("{field} = {value}: {rule}")]
pub struct Invalid {
    /// The field, e.g. `RideComfort.comfort_label`.
    pub field: String,
    /// What it held (shortened).
    pub value: String,
    /// What it must be.
    pub rule: String,
}

fn invalid(field: impl Into<String>, value: impl Into<String>, rule: impl Into<String>) -> Invalid {
    Invalid {
        field: field.into(),
        value: value.into(),
        rule: rule.into(),
    }
}

/// The largest payload taken for `output`.
pub fn max_payload(output: Output) -> usize {
    match output {
        Output::Modes => MAX_MODES_PAYLOAD_BYTES,
        _ => MAX_PAYLOAD_BYTES,
    }
}

/// Refuses a payload of `len` bytes larger than `output`'s cap.
pub fn check_payload_size(output: Output, len: usize) -> Result<(), Invalid> {
    let max = max_payload(output);
    if len <= max {
        return Ok(());
    }
    Err(invalid(
        format!("{} payload", output.type_name()),
        format!("{len} bytes"),
        format!("at most {max} bytes"),
    ))
}

/// Checks every field of a decoded message: strings and sequences within their caps, enums
/// within their constants, the values the summary shows within physical ranges (or NaN).
pub fn check_message(message: &RideMessage) -> Result<(), Invalid> {
    match message {
        RideMessage::Comfort(m) => comfort(m),
        RideMessage::Rms(m) => rms(m),
        RideMessage::Exposure(m) => exposure(m),
        RideMessage::Advice(m) => advice(m),
        RideMessage::Modes(m) => modes(m),
        RideMessage::Measured(m) => measured(m),
    }
}

/// Checks a key's sequence number against its last one (`None`: the key's first sample).
pub fn check_sequence(sequence: i64, last: Option<i64>) -> Result<(), Invalid> {
    let field = "attachment sequence_number";
    if sequence < 1 {
        return Err(invalid(field, sequence.to_string(), "counts from 1"));
    }
    // Both are at least 1, so the difference cannot overflow.
    match last {
        Some(last) if sequence - last > MAX_SEQUENCE_JUMP => Err(invalid(
            field,
            sequence.to_string(),
            format!("at most {MAX_SEQUENCE_JUMP} past the key's last ({last})"),
        )),
        _ => Ok(()),
    }
}

/// Checks a source time against the receive time.
pub fn check_source_time(source_ns: i64, received_ns: i64) -> Result<(), Invalid> {
    let latest = received_ns
        .saturating_add(MAX_CLOCK_AHEAD_NS)
        .min(MAX_SOURCE_NS);
    if (MIN_SOURCE_NS..=latest).contains(&source_ns) {
        return Ok(());
    }
    Err(invalid(
        "attachment source_timestamp_ns",
        source_ns.to_string(),
        format!(
            "between 2000-01-01 and an hour past the centre's clock ({MIN_SOURCE_NS}..={latest} ns)"
        ),
    ))
}

fn text(field: &str, value: &str, max: usize) -> Result<(), Invalid> {
    if value.len() <= max {
        return Ok(());
    }
    Err(invalid(
        field,
        format!("{:?}", shorten(value)),
        format!("at most {max} bytes"),
    ))
}

fn count(field: &str, len: usize, max: usize) -> Result<(), Invalid> {
    if len <= max {
        return Ok(());
    }
    Err(invalid(
        field,
        format!("{len} items"),
        format!("at most {max}"),
    ))
}

fn class(field: &str, value: u8, highest: u8) -> Result<(), Invalid> {
    if value <= highest {
        return Ok(());
    }
    Err(invalid(field, value.to_string(), format!("0 to {highest}")))
}

/// NaN (no value) or within `0..=max`.
fn value(field: &str, v: f64, max: f64) -> Result<(), Invalid> {
    if v.is_nan() || (0.0..=max).contains(&v) {
        return Ok(());
    }
    Err(invalid(field, v.to_string(), format!("NaN or 0 to {max}")))
}

fn header(ty: &str, h: &Header) -> Result<(), Invalid> {
    text(
        &format!("{ty}.header.frame_id"),
        &h.frame_id,
        MAX_TEXT_BYTES,
    )
}

const COMFORT: &str = "RideComfort";
const HIGHEST_CLASS: u8 = RideComfort::EXTREMELY_UNCOMFORTABLE;

fn comfort(m: &RideComfort) -> Result<(), Invalid> {
    header(COMFORT, &m.header)?;
    class("RideComfort.comfort_class", m.comfort_class, HIGHEST_CLASS)?;
    class(
        "RideComfort.worst_case_comfort_class",
        m.worst_case_comfort_class,
        HIGHEST_CLASS,
    )?;
    text(
        "RideComfort.comfort_label",
        &m.comfort_label,
        MAX_LABEL_BYTES,
    )?;
    text(
        "RideComfort.worst_case_comfort_label",
        &m.worst_case_comfort_label,
        MAX_LABEL_BYTES,
    )?;
    count(
        "RideComfort.overlapping_labels",
        m.overlapping_labels.len(),
        MAX_OVERLAPPING_LABELS,
    )?;
    for label in &m.overlapping_labels {
        text("RideComfort.overlapping_labels[]", label, MAX_LABEL_BYTES)?;
    }
    value(
        "RideComfort.governing_weighted_rms",
        m.governing_weighted_rms,
        MAX_ACCELERATION,
    )?;
    value(
        "RideComfort.worst_case_governing_weighted_rms",
        m.worst_case_governing_weighted_rms,
        MAX_ACCELERATION,
    )?;
    value("RideComfort.speed", m.speed, MAX_SPEED)?;
    value(
        "RideComfort.load_fraction",
        m.load_fraction,
        MAX_LOAD_FRACTION,
    )
}

fn rms(m: &RideRms) -> Result<(), Invalid> {
    header("RideRms", &m.header)?;
    value("RideRms.speed", m.speed, MAX_SPEED)?;
    value("RideRms.load_fraction", m.load_fraction, MAX_LOAD_FRACTION)
}

fn exposure(m: &RideExposure) -> Result<(), Invalid> {
    header("RideExposure", &m.header)?;
    text("RideExposure.axes", &m.axes, MAX_TEXT_BYTES)?;
    class(
        "RideExposure.eu_level",
        m.eu_level,
        RideExposure::LIMIT_VALUE_REACHED,
    )?;
    class(
        "RideExposure.health_zone",
        m.health_zone,
        RideExposure::ABOVE_CAUTION_ZONE,
    )?;
    value("RideExposure.a8", m.a8, MAX_ACCELERATION)
}

fn advice(m: &RideAdvice) -> Result<(), Invalid> {
    header("RideAdvice", &m.header)?;
    text(
        "RideAdvice.excited_mode.label",
        &m.excited_mode.label,
        MAX_MODE_LABEL_BYTES,
    )
}

fn modes(m: &RideModes) -> Result<(), Invalid> {
    header("RideModes", &m.header)?;
    count("RideModes.modes", m.modes.len(), MAX_MODES)?;
    for mode in &m.modes {
        text("RideModes.modes[].label", &mode.label, MAX_MODE_LABEL_BYTES)?;
    }
    Ok(())
}

fn measured(m: &RideMeasured) -> Result<(), Invalid> {
    header("RideMeasured", &m.header)?;
    class(
        "RideMeasured.status",
        m.status,
        RideMeasured::STATUS_DEFECT_SUSPECTED,
    )?;
    text(
        "RideMeasured.status_text",
        &m.status_text,
        MAX_STATUS_TEXT_BYTES,
    )?;
    class("RideMeasured.comfort_class", m.comfort_class, HIGHEST_CLASS)?;
    text(
        "RideMeasured.comfort_label",
        &m.comfort_label,
        MAX_LABEL_BYTES,
    )?;
    count(
        "RideMeasured.excess_harmonics",
        m.excess_harmonics.len(),
        MAX_HARMONICS,
    )
}

// The summary's "unknown" markers must stay outside what a car may claim.
const _: () = assert!(HIGHEST_CLASS < FleetCar::COMFORT_UNKNOWN);
const _: () = assert!(RideMeasured::STATUS_DEFECT_SUSPECTED < FleetCar::MEASURED_UNKNOWN);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::msg::Mode;

    fn good_comfort() -> RideComfort {
        RideComfort {
            comfort_class: 2,
            comfort_label: "fairly uncomfortable".into(),
            overlapping_labels: vec!["fairly uncomfortable".into(), "uncomfortable".into()],
            governing_weighted_rms: 0.9,
            worst_case_governing_weighted_rms: 1.1,
            worst_case_comfort_class: 3,
            speed: 16.0,
            load_fraction: 0.5,
            ..Default::default()
        }
    }

    fn refusal(m: RideMessage) -> String {
        check_message(&m).expect_err("refused").field
    }

    #[test]
    fn what_the_node_sends_is_taken() {
        assert_eq!(check_message(&RideMessage::Comfort(good_comfort())), Ok(()));
        let nan = RideComfort {
            speed: f64::NAN,
            governing_weighted_rms: f64::NAN,
            ..good_comfort()
        };
        assert_eq!(check_message(&RideMessage::Comfort(nan)), Ok(()));
        for m in [
            RideMessage::Rms(RideRms::default()),
            RideMessage::Exposure(RideExposure::default()),
            RideMessage::Advice(RideAdvice::default()),
            RideMessage::Modes(RideModes::default()),
            RideMessage::Measured(RideMeasured::default()),
        ] {
            assert_eq!(check_message(&m), Ok(()), "{m:?}");
        }
    }

    #[test]
    fn each_string_sequence_class_and_value_has_its_bound() {
        let c = |f: fn(&mut RideComfort)| {
            let mut m = good_comfort();
            f(&mut m);
            refusal(RideMessage::Comfort(m))
        };
        assert_eq!(
            c(|m| m.comfort_label = "x".repeat(65)),
            "RideComfort.comfort_label"
        );
        assert_eq!(c(|m| m.comfort_class = 6), "RideComfort.comfort_class");
        assert_eq!(
            c(|m| m.worst_case_comfort_class = 254),
            "RideComfort.worst_case_comfort_class"
        );
        assert_eq!(
            c(|m| m.overlapping_labels = vec![String::new(); 7]),
            "RideComfort.overlapping_labels"
        );
        assert_eq!(
            c(|m| m.header.frame_id = "f".repeat(MAX_TEXT_BYTES + 1)),
            "RideComfort.header.frame_id"
        );
        assert_eq!(
            c(|m| m.governing_weighted_rms = -0.1),
            "RideComfort.governing_weighted_rms"
        );
        assert_eq!(c(|m| m.speed = f64::INFINITY), "RideComfort.speed");
        assert_eq!(c(|m| m.load_fraction = 1.6), "RideComfort.load_fraction");
        let long = check_message(&RideMessage::Comfort(RideComfort {
            comfort_label: "y".repeat(10 << 20),
            ..good_comfort()
        }))
        .expect_err("long label");
        assert!(long.value.len() < 100, "the error shortens: {}", long.value);
        assert!(long.to_string().contains("at most 64 bytes"), "{long}");

        let modes = RideModes {
            modes: vec![Mode::default(); MAX_MODES + 1],
            ..Default::default()
        };
        assert_eq!(refusal(RideMessage::Modes(modes)), "RideModes.modes");
        let measured = RideMeasured {
            status: 5,
            ..Default::default()
        };
        assert_eq!(
            refusal(RideMessage::Measured(measured)),
            "RideMeasured.status"
        );
        let exposure = RideExposure {
            eu_level: 3,
            ..Default::default()
        };
        assert_eq!(
            refusal(RideMessage::Exposure(exposure)),
            "RideExposure.eu_level"
        );
    }

    #[test]
    fn sizes_sequences_and_times_have_their_bounds() {
        assert!(check_payload_size(Output::Comfort, MAX_PAYLOAD_BYTES).is_ok());
        assert!(check_payload_size(Output::Comfort, MAX_PAYLOAD_BYTES + 1).is_err());
        assert!(check_payload_size(Output::Modes, MAX_MODES_PAYLOAD_BYTES).is_ok());

        assert!(check_sequence(1, None).is_ok());
        assert!(check_sequence(i64::MAX, None).is_ok());
        for bad in [0, -5, i64::MIN] {
            assert!(check_sequence(bad, Some(3)).is_err(), "{bad}");
        }
        assert!(check_sequence(1 + MAX_SEQUENCE_JUMP, Some(1)).is_ok());
        assert!(check_sequence(2 + MAX_SEQUENCE_JUMP, Some(1)).is_err());
        assert!(check_sequence(i64::MAX, Some(1)).is_err());
        assert!(check_sequence(1, Some(i64::MAX)).is_ok(), "a restart");

        let now = 1_766_000_000 * NS_PER_S;
        assert!(check_source_time(now, now).is_ok());
        assert!(check_source_time(now + MAX_CLOCK_AHEAD_NS, now).is_ok());
        for bad in [
            i64::MIN,
            -1,
            0,
            MIN_SOURCE_NS - 1,
            now + MAX_CLOCK_AHEAD_NS + 1,
            i64::MAX,
        ] {
            assert!(check_source_time(bad, now).is_err(), "{bad}");
        }
    }
}
