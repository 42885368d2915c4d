//! A known set of messages of every type the node records (Float64 speed and load,
//! RideComfort, RideRms, RideModes, DiagnosticArray, Clock), the code that records them with
//! `BagWriter`, and their JSON form for the Python reader test.
//!
//! Shared by `examples/write_test_bag.rs` (which the Python test `tests/interop/test_bag_readers.py`
//! runs) and the Rust bag tests, through `#[path]` includes. The set has several chunks (a flush
//! every [`FLUSH_EVERY`] messages), ties in log time across topics, and one late message whose
//! log time is earlier than the chunk before it, so log-time ordering is exercised.

#![allow(dead_code)]

use std::path::Path;

use metro_ride::bag::{BagError, BagWriter, Qos};
use metro_ride::msg::{
    AxisRms, Clock, DiagnosticArray, DiagnosticStatus, Float64, Header, KeyValue, Mode,
    RideComfort, RideModes, RideRms, RosMessage,
};
use ros2_client::builtin_interfaces::Time;
use serde_json::{json, Value};

/// Log time of the first message: 2023-11-14T22:13:20Z.
pub const T0: u64 = 1_700_000_000_000_000_000;
/// Messages between explicit flushes (chunk boundaries).
pub const FLUSH_EVERY: usize = 25;

/// One message of the set, with its topic and times.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    pub topic: &'static str,
    pub log_time_ns: u64,
    pub publish_time_ns: u64,
    pub msg: Msg,
}

/// The message itself.
#[derive(Debug, Clone, PartialEq)]
#[allow(
    clippy::large_enum_variant,
    reason = "a test fixture of a few hundred messages: boxing would only obscure the match arms"
)]
pub enum Msg {
    Float64(Float64),
    Comfort(RideComfort),
    Rms(RideRms),
    Modes(RideModes),
    Diagnostics(DiagnosticArray),
    Clock(Clock),
}

impl Msg {
    pub fn type_name(&self) -> &'static str {
        match self {
            Msg::Float64(_) => Float64::TYPE_NAME,
            Msg::Comfort(_) => RideComfort::TYPE_NAME,
            Msg::Rms(_) => RideRms::TYPE_NAME,
            Msg::Modes(_) => RideModes::TYPE_NAME,
            Msg::Diagnostics(_) => DiagnosticArray::TYPE_NAME,
            Msg::Clock(_) => Clock::TYPE_NAME,
        }
    }

    /// Decodes `data` as the same type as `self`.
    pub fn decode_like(&self, data: &[u8]) -> Msg {
        match self {
            Msg::Float64(_) => Msg::Float64(decode(data)),
            Msg::Comfort(_) => Msg::Comfort(decode(data)),
            Msg::Rms(_) => Msg::Rms(decode(data)),
            Msg::Modes(_) => Msg::Modes(decode(data)),
            Msg::Diagnostics(_) => Msg::Diagnostics(decode(data)),
            Msg::Clock(_) => Msg::Clock(decode(data)),
        }
    }
}

fn decode<T: serde::de::DeserializeOwned + RosMessage>(data: &[u8]) -> T {
    metro_ride::msg::from_cdr(data)
        .unwrap_or_else(|e| panic!("{} does not decode: {e}", T::TYPE_NAME))
}

fn stamp(ns: u64) -> Time {
    Time::from_nanos(ns as i64)
}

fn header(ns: u64) -> Header {
    Header {
        stamp: stamp(ns),
        frame_id: "car_body".into(),
    }
}

fn axis(scale: f64) -> AxisRms {
    AxisRms {
        overall_track: 0.11 * scale,
        overall_wheel: 0.05 * scale,
        overall_total: 0.121 * scale,
        weighted_track: 0.09 * scale,
        weighted_wheel: 0.04 * scale,
        weighted_total: 0.098 * scale,
        band_track: 0.07 * scale,
        band_wheel: 0.045 * scale,
        band_total: 0.083 * scale,
        overall_wheel_worst_case: 0.14 * scale,
        overall_total_worst_case: 0.178 * scale,
        weighted_wheel_worst_case: 0.11 * scale,
        weighted_total_worst_case: 0.142 * scale,
        band_wheel_worst_case: 0.12 * scale,
        band_total_worst_case: 0.139 * scale,
    }
}

fn comfort(ns: u64, speed: f64, k: usize) -> RideComfort {
    RideComfort {
        header: header(ns - 2_000_000),
        governing_weighted_rms: 0.3 + 0.01 * k as f64,
        comfort_class: if k % 2 == 0 { 0 } else { 1 },
        comfort_label: "not uncomfortable".into(),
        overlapping_labels: vec!["not uncomfortable".into(), "a little uncomfortable".into()],
        worst_case_governing_weighted_rms: 0.5 + 0.01 * k as f64,
        worst_case_comfort_class: 1,
        worst_case_comfort_label: "a little uncomfortable".into(),
        speed,
        load_fraction: 0.8,
        wheel_frequency: speed / (2.0 * std::f64::consts::PI * 0.45),
        stale_input: k == 3,
    }
}

fn rms(ns: u64, speed: f64, k: usize) -> RideRms {
    RideRms {
        header: header(ns - 2_000_000),
        vertical: axis(1.0 + k as f64 * 0.01),
        roll: axis(0.2),
        pitch: axis(0.1),
        point_vibration_total_value: 0.13 + 1e-3 * k as f64,
        point_vibration_total_value_worst_case: 0.21 + 1e-3 * k as f64,
        speed,
        load_fraction: 0.8,
        wheel_frequency: speed / (2.0 * std::f64::consts::PI * 0.45),
    }
}

fn modes(ns: u64, load: f64) -> RideModes {
    let mode = |label: &str, f: f64, zeta: f64| Mode {
        label: label.into(),
        natural_frequency: f,
        damped_frequency: f * (1.0 - zeta * zeta).sqrt(),
        damping_ratio: zeta,
    };
    RideModes {
        header: header(ns),
        load_fraction: load,
        modes: vec![
            mode("car body bounce", 1.02, 0.12),
            mode("car body pitch", 1.31, 0.10),
            mode("bogie vertical, in phase — ±", 6.27, 0.21),
        ],
    }
}

fn diagnostics(ns: u64, level: u8) -> DiagnosticArray {
    DiagnosticArray {
        header: header(ns),
        status: vec![DiagnosticStatus {
            level,
            name: "metro_ride: inputs".into(),
            message: if level == 0 {
                "ok".into()
            } else {
                "speed stale".into()
            },
            hardware_id: "mr73-car-1".into(),
            values: vec![
                KeyValue {
                    key: "speed_age_s".into(),
                    value: "0.10".into(),
                },
                KeyValue {
                    key: "evaluations".into(),
                    value: "42".into(),
                },
            ],
        }],
    }
}

/// The message set: 2 s at 10 Hz, in the order it is written.
pub fn samples() -> Vec<Sample> {
    let mut out = Vec::new();
    let at = |topic, log: u64, publish: u64, msg| Sample {
        topic,
        log_time_ns: log,
        publish_time_ns: publish,
        msg,
    };
    out.push(at("/ride/modes", T0, T0, Msg::Modes(modes(T0, 0.8))));
    for k in 0..20usize {
        let t = T0 + k as u64 * 100_000_000;
        let speed = 17.0 + 0.07 * k as f64;
        out.push(at("/clock", t, t, Msg::Clock(Clock { clock: stamp(t) })));
        out.push(at(
            "/train/speed",
            t,
            t,
            Msg::Float64(Float64 { data: speed }),
        ));
        if k % 10 == 0 {
            let load = 0.8 - 0.1 * (k / 10) as f64;
            out.push(at(
                "/train/load",
                t,
                t,
                Msg::Float64(Float64 { data: load }),
            ));
            out.push(at(
                "/diagnostics",
                t + 1,
                t + 1,
                Msg::Diagnostics(diagnostics(t + 1, (k / 10) as u8)),
            ));
        }
        let tp = t + 3_000_000;
        out.push(at(
            "/ride/comfort",
            tp,
            tp - 2_000_000,
            Msg::Comfort(comfort(tp, speed, k)),
        ));
        out.push(at(
            "/ride/rms",
            tp,
            tp - 2_000_000,
            Msg::Rms(rms(tp, speed, k)),
        ));
    }
    // A late diagnostics message: logged after the others were written, with an earlier time.
    let late = T0 + 1_234_567_890;
    out.push(at(
        "/diagnostics",
        late,
        late,
        Msg::Diagnostics(diagnostics(late, 1)),
    ));
    out.push(at(
        "/ride/modes",
        T0 + 1_950_000_000,
        T0 + 1_950_000_000,
        Msg::Modes(modes(T0 + 1_950_000_000, 0.7)),
    ));
    out
}

/// The set in the order a reader must return it: stable-sorted by log time.
pub fn samples_in_log_order() -> Vec<Sample> {
    let mut s = samples();
    s.sort_by_key(|m| m.log_time_ns);
    s
}

/// The QoS each topic is recorded with.
pub fn qos_of(topic: &str) -> Qos {
    match topic {
        "/ride/modes" => Qos::transient_local(1),
        "/clock" => Qos::sensor_data(),
        _ => Qos::rmw_default(),
    }
}

/// The topics of the set with their types, in first-appearance order.
pub fn topics() -> Vec<(&'static str, &'static str)> {
    let mut out: Vec<(&'static str, &'static str)> = Vec::new();
    for s in samples() {
        if !out.iter().any(|(t, _)| *t == s.topic) {
            out.push((s.topic, s.msg.type_name()));
        }
    }
    out
}

/// Records `samples` into a new bag at `dir`, flushing every [`FLUSH_EVERY`] messages, and
/// returns the writer unfinished (so a test can finish it, or drop it to simulate a kill).
pub fn record(dir: &Path, samples: &[Sample]) -> Result<BagWriter, BagError> {
    let mut bag = BagWriter::create(dir)?;
    for (i, s) in samples.iter().enumerate() {
        write_one(&mut bag, s)?;
        if (i + 1) % FLUSH_EVERY == 0 {
            bag.flush()?;
        }
    }
    Ok(bag)
}

/// Registers the topic of `s` (once) and writes it.
pub fn write_one(bag: &mut BagWriter, s: &Sample) -> Result<(), BagError> {
    let qos = qos_of(s.topic);
    let (log, publish) = (s.log_time_ns, s.publish_time_ns);
    match &s.msg {
        Msg::Float64(m) => {
            let topic = bag.add_topic::<Float64>(s.topic, qos)?;
            bag.write(topic, log, publish, m)
        }
        Msg::Comfort(m) => {
            let topic = bag.add_topic::<RideComfort>(s.topic, qos)?;
            bag.write(topic, log, publish, m)
        }
        Msg::Rms(m) => {
            let topic = bag.add_topic::<RideRms>(s.topic, qos)?;
            bag.write(topic, log, publish, m)
        }
        Msg::Modes(m) => {
            let topic = bag.add_topic::<RideModes>(s.topic, qos)?;
            bag.write(topic, log, publish, m)
        }
        Msg::Diagnostics(m) => {
            let topic = bag.add_topic::<DiagnosticArray>(s.topic, qos)?;
            bag.write(topic, log, publish, m)
        }
        Msg::Clock(m) => {
            let topic = bag.add_topic::<Clock>(s.topic, qos)?;
            bag.write(topic, log, publish, m)
        }
    }
}

fn time_json(t: &Time) -> Value {
    let (sec, nanosec) = metro_ride::msg::time_parts(t);
    json!({"sec": sec, "nanosec": nanosec})
}

fn header_json(h: &Header) -> Value {
    json!({"stamp": time_json(&h.stamp), "frame_id": h.frame_id})
}

/// The message as a JSON object with the `.msg` field names (times as `{sec, nanosec}`).
pub fn msg_json(msg: &Msg) -> Value {
    match msg {
        Msg::Float64(m) => json!({"data": m.data}),
        Msg::Clock(m) => json!({"clock": time_json(&m.clock)}),
        Msg::Comfort(m) => with_header(to_value(m), &m.header),
        Msg::Rms(m) => with_header(to_value(m), &m.header),
        Msg::Modes(m) => with_header(to_value(m), &m.header),
        Msg::Diagnostics(m) => with_header(to_value(m), &m.header),
    }
}

fn to_value<T: serde::Serialize>(m: &T) -> Value {
    serde_json::to_value(m).unwrap_or(Value::Null)
}

/// Replaces the serde form of `header` (whose `Time` is ros2-client's) by the `.msg` form.
fn with_header(mut value: Value, header: &Header) -> Value {
    value["header"] = header_json(header);
    value
}

/// The JSON sidecar: every sample in write order.
pub fn sidecar(samples: &[Sample]) -> Value {
    let list: Vec<Value> = samples
        .iter()
        .map(|s| {
            json!({
                "topic": s.topic,
                "type": s.msg.type_name(),
                "log_time_ns": s.log_time_ns,
                "publish_time_ns": s.publish_time_ns,
                "qos_durability": match qos_of(s.topic).durability {
                    metro_ride::bag::metadata::Durability::Volatile => "volatile",
                    metro_ride::bag::metadata::Durability::TransientLocal => "transient_local",
                },
                "message": msg_json(&s.msg),
            })
        })
        .collect();
    json!({ "messages": list })
}
