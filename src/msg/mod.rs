//! The ROS 2 message types the metro_ride node publishes and subscribes to, as serde structs
//! that ros2-client 0.12 serialises to ROS-compatible CDR.
//!
//! How it fits: `crate::dds::node` creates its publishers and subscriptions with these types
//! (`impl ros2_client::Message`), and `crate::bag` records them to MCAP. The wire format is
//! defined by the `.msg` files under `msg/` (our `ride_msgs` package in `msg/msg/`, copies of
//! the public ROS 2 definitions in `msg/deps/`), which [`crate::msg::definition`] parses. Each struct
//! here lists its fields in exactly the `.msg` order (serde serialises fields in declaration
//! order, and CDR has no field names, so order *is* the format) and implements [`RosMessage`],
//! whose `fields()` repeats the `.msg` field list. `tests/msg_drift.rs` checks every struct
//! against its `.msg` file: the field list, the constants, and a CDR round trip decoded by the
//! schema-driven reader.
//!
//! CDR notes for ros2-client: structs serialise as their fields in order with no framing;
//! `Vec<T>` is a `uint32` count then the elements; `String` is a `uint32` count including the
//! NUL, the bytes, the NUL; `bool` and `u8` take one byte. ROS `byte` and `uint8` are both `u8`.
//! `builtin_interfaces/Time` is [`ros2_client::builtin_interfaces::Time`], which serialises
//! (through a private `{sec: i32, nanosec: u32}` wire struct) as `int32 sec, uint32 nanosec`; in
//! memory it holds `i64` nanoseconds, saturating `sec` to the `i32` range on serialisation and
//! folding a `nanosec` of 10^9 or more into `sec` on deserialisation.
//!
//! To publish: `node.create_topic(&name, message_type_name::<RideComfort>(), &qos)` and
//! `node.create_publisher::<RideComfort>(&topic, None)`. To record:
//! `RideComfort::full_definition()` is the MCAP `ros2msg` schema and
//! [`to_cdr`] the payload.

pub mod definition;

use ros2_client::builtin_interfaces::Time;
use serde::{Deserialize, Serialize};

use crate::msg::definition::{MsgDef, MsgDefError};

/// Ties a Rust message type to its `.msg` definition.
///
/// Implemented next to each struct; `tests/msg_drift.rs` checks the implementation against the
/// parsed `.msg` file.
pub trait RosMessage {
    /// The ROS type name, `pkg/msg/Type`, e.g. `ride_msgs/msg/RideComfort`.
    const TYPE_NAME: &'static str;

    /// The fields as `(ros type as written in the .msg, field name)`, in wire order.
    fn fields() -> &'static [(&'static str, &'static str)];

    /// The integer constants as `(ros type, name, value)`; the associated `const`s of the struct
    /// hold the same values.
    fn constants() -> &'static [(&'static str, &'static str, i64)] {
        &[]
    }

    /// The parsed `.msg` definition shipped with the crate.
    fn definition() -> Result<&'static MsgDef, MsgDefError> {
        definition::lookup(Self::TYPE_NAME)
    }

    /// The rosbag2/MCAP `ros2msg` schema text (root definition and its dependencies).
    fn full_definition() -> Result<String, MsgDefError> {
        definition::full_definition(Self::TYPE_NAME)
    }
}

/// The ros2-client type name of `T`, for `Node::create_topic`.
pub fn message_type_name<T: RosMessage>() -> ros2_client::MessageTypeName {
    let mut parts = T::TYPE_NAME.split('/');
    let package = parts.next().unwrap_or_default();
    let name = parts.next_back().unwrap_or_default();
    ros2_client::MessageTypeName::new(package, name)
}

/// The DDS type name of `T` on the wire, `pkg::msg::dds_::Type_`.
pub fn dds_type_name<T: RosMessage>() -> String {
    message_type_name::<T>().dds_msg_type()
}

/// Serialises `msg` as a little-endian CDR payload with its `00 01 00 00` encapsulation header,
/// exactly as ros2-client puts it on the wire (what rosbag2 stores in a bag).
pub fn to_cdr<T: Serialize>(
    msg: &T,
) -> Result<Vec<u8>, ros2_client::dds::rustdds::cdr_encoding::Error> {
    let body = ros2_client::dds::rustdds::cdr_encoding::to_vec::<T, byteorder::LittleEndian>(msg)?;
    let mut out = Vec::with_capacity(body.len() + 4);
    out.extend_from_slice(&[0, 1, 0, 0]);
    out.extend_from_slice(&body);
    Ok(out)
}

/// Errors from [`from_cdr`].
#[derive(Debug, thiserror::Error)]
pub enum FromCdrError {
    /// The payload is shorter than the 4-byte encapsulation header.
    #[error("CDR payload of {0} bytes is shorter than its 4-byte header")]
    Short(usize),
    /// The encapsulation header is not plain CDR.
    #[error("CDR encapsulation {0:02x} {1:02x} is neither CDR_BE (00 00) nor CDR_LE (00 01)")]
    Encapsulation(u8, u8),
    /// The body does not decode as the type.
    #[error(transparent)]
    Cdr(#[from] ros2_client::dds::rustdds::cdr_encoding::Error),
}

/// Deserialises a CDR payload that starts with its encapsulation header (either byte order).
pub fn from_cdr<T: serde::de::DeserializeOwned>(bytes: &[u8]) -> Result<T, FromCdrError> {
    use ros2_client::dds::rustdds::cdr_encoding::from_bytes;
    if bytes.len() < 4 {
        return Err(FromCdrError::Short(bytes.len()));
    }
    let body = &bytes[4..];
    let (msg, _used) = match (bytes[0], bytes[1]) {
        (0, 1) => from_bytes::<T, byteorder::LittleEndian>(body)?,
        (0, 0) => from_bytes::<T, byteorder::BigEndian>(body)?,
        (a, b) => return Err(FromCdrError::Encapsulation(a, b)),
    };
    Ok(msg)
}

/// Splits a [`Time`] into its wire fields `(sec, nanosec)`, as its serialisation does
/// (floor division, `nanosec` in `[0, 10^9)`, `sec` saturated to the `i32` range).
pub fn time_parts(t: &Time) -> (i32, u32) {
    let nanos = t.to_nanos();
    let sec = nanos.div_euclid(1_000_000_000);
    let nanosec = nanos.rem_euclid(1_000_000_000) as u32;
    match i32::try_from(sec) {
        Ok(s) => (s, nanosec),
        Err(_) if sec > 0 => (i32::MAX, nanosec),
        Err(_) => (i32::MIN, nanosec),
    }
}

// ---------------------------------------------------------------------------------------------
// builtin_interfaces

impl RosMessage for Time {
    const TYPE_NAME: &'static str = "builtin_interfaces/msg/Time";
    fn fields() -> &'static [(&'static str, &'static str)] {
        &[("int32", "sec"), ("uint32", "nanosec")]
    }
}

// ---------------------------------------------------------------------------------------------
// std_msgs

/// `std_msgs/msg/Header`: timestamp and coordinate frame of stamped data.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// Time the data refers to.
    pub stamp: Time,
    /// Frame the data is expressed in.
    pub frame_id: String,
}
impl ros2_client::Message for Header {}
impl RosMessage for Header {
    const TYPE_NAME: &'static str = "std_msgs/msg/Header";
    fn fields() -> &'static [(&'static str, &'static str)] {
        &[("builtin_interfaces/Time", "stamp"), ("string", "frame_id")]
    }
}
impl Default for Header {
    fn default() -> Self {
        Header {
            stamp: Time::ZERO,
            frame_id: String::new(),
        }
    }
}

/// `std_msgs/msg/Float64` (the speed and load inputs).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Float64 {
    /// The value.
    pub data: f64,
}
impl ros2_client::Message for Float64 {}
impl RosMessage for Float64 {
    const TYPE_NAME: &'static str = "std_msgs/msg/Float64";
    fn fields() -> &'static [(&'static str, &'static str)] {
        &[("float64", "data")]
    }
}

// ---------------------------------------------------------------------------------------------
// rosgraph_msgs

/// `rosgraph_msgs/msg/Clock` on `/clock` (simulated time, e.g. `ros2 bag play --clock`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Clock {
    /// The current time.
    pub clock: Time,
}
impl ros2_client::Message for Clock {}
impl RosMessage for Clock {
    const TYPE_NAME: &'static str = "rosgraph_msgs/msg/Clock";
    fn fields() -> &'static [(&'static str, &'static str)] {
        &[("builtin_interfaces/Time", "clock")]
    }
}

// ---------------------------------------------------------------------------------------------
// diagnostic_msgs

/// `diagnostic_msgs/msg/KeyValue`: one named value of a diagnostic status.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct KeyValue {
    /// Label of the value.
    pub key: String,
    /// The value, as text.
    pub value: String,
}
impl ros2_client::Message for KeyValue {}
impl RosMessage for KeyValue {
    const TYPE_NAME: &'static str = "diagnostic_msgs/msg/KeyValue";
    fn fields() -> &'static [(&'static str, &'static str)] {
        &[("string", "key"), ("string", "value")]
    }
}

/// `diagnostic_msgs/msg/DiagnosticStatus`: the state of one component.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct DiagnosticStatus {
    /// One of [`Self::OK`], [`Self::WARN`], [`Self::ERROR`], [`Self::STALE`].
    pub level: u8,
    /// Component name.
    pub name: String,
    /// Human-readable status.
    pub message: String,
    /// Hardware identifier.
    pub hardware_id: String,
    /// Values associated with the status.
    pub values: Vec<KeyValue>,
}
impl DiagnosticStatus {
    /// Level: operating normally.
    pub const OK: u8 = 0;
    /// Level: warning.
    pub const WARN: u8 = 1;
    /// Level: error.
    pub const ERROR: u8 = 2;
    /// Level: no recent data.
    pub const STALE: u8 = 3;
}
impl ros2_client::Message for DiagnosticStatus {}
impl RosMessage for DiagnosticStatus {
    const TYPE_NAME: &'static str = "diagnostic_msgs/msg/DiagnosticStatus";
    fn fields() -> &'static [(&'static str, &'static str)] {
        &[
            ("byte", "level"),
            ("string", "name"),
            ("string", "message"),
            ("string", "hardware_id"),
            ("KeyValue[]", "values"),
        ]
    }
    fn constants() -> &'static [(&'static str, &'static str, i64)] {
        &[
            ("byte", "OK", Self::OK as i64),
            ("byte", "WARN", Self::WARN as i64),
            ("byte", "ERROR", Self::ERROR as i64),
            ("byte", "STALE", Self::STALE as i64),
        ]
    }
}

/// `diagnostic_msgs/msg/DiagnosticArray` on `/diagnostics`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct DiagnosticArray {
    /// Timestamp of the report.
    pub header: Header,
    /// One entry per component reported on.
    pub status: Vec<DiagnosticStatus>,
}
impl ros2_client::Message for DiagnosticArray {}
impl RosMessage for DiagnosticArray {
    const TYPE_NAME: &'static str = "diagnostic_msgs/msg/DiagnosticArray";
    fn fields() -> &'static [(&'static str, &'static str)] {
        &[
            ("std_msgs/Header", "header"),
            ("DiagnosticStatus[]", "status"),
        ]
    }
}

// ---------------------------------------------------------------------------------------------
// ride_msgs

/// `ride_msgs/msg/RideComfort`: the ISO 2631-1 Annex C comfort rating at the operator point.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct RideComfort {
    /// Stamp and frame.
    pub header: Header,
    /// Governing frequency-weighted r.m.s. acceleration the class is taken from, m/s².
    pub governing_weighted_rms: f64,
    /// One of the class constants ([`Self::NOT_UNCOMFORTABLE`] ..
    /// [`Self::EXTREMELY_UNCOMFORTABLE`]).
    pub comfort_class: u8,
    /// Annex C wording of `comfort_class`.
    pub comfort_label: String,
    /// Wording of every Annex C range containing the governing value.
    pub overlapping_labels: Vec<String>,
    /// The governing value no set of wheel angles can exceed, m/s².
    pub worst_case_governing_weighted_rms: f64,
    /// Class of the worst-case value (one of the class constants).
    pub worst_case_comfort_class: u8,
    /// Annex C wording of `worst_case_comfort_class`.
    pub worst_case_comfort_label: String,
    /// Train speed, m/s.
    pub speed: f64,
    /// Passenger load as a fraction of the rated passenger mass.
    pub load_fraction: f64,
    /// Wheel rotation frequency, Hz.
    pub wheel_frequency: f64,
    /// True when the speed or load input is stale.
    pub stale_input: bool,
}
impl RideComfort {
    /// Governing value below 0.315 m/s².
    pub const NOT_UNCOMFORTABLE: u8 = 0;
    /// 0.315 to 0.63 m/s².
    pub const A_LITTLE_UNCOMFORTABLE: u8 = 1;
    /// 0.5 to 1 m/s².
    pub const FAIRLY_UNCOMFORTABLE: u8 = 2;
    /// 0.8 to 1.6 m/s².
    pub const UNCOMFORTABLE: u8 = 3;
    /// 1.25 to 2.5 m/s².
    pub const VERY_UNCOMFORTABLE: u8 = 4;
    /// Above 2 m/s².
    pub const EXTREMELY_UNCOMFORTABLE: u8 = 5;
}
impl ros2_client::Message for RideComfort {}
impl RosMessage for RideComfort {
    const TYPE_NAME: &'static str = "ride_msgs/msg/RideComfort";
    fn fields() -> &'static [(&'static str, &'static str)] {
        &[
            ("std_msgs/Header", "header"),
            ("float64", "governing_weighted_rms"),
            ("uint8", "comfort_class"),
            ("string", "comfort_label"),
            ("string[]", "overlapping_labels"),
            ("float64", "worst_case_governing_weighted_rms"),
            ("uint8", "worst_case_comfort_class"),
            ("string", "worst_case_comfort_label"),
            ("float64", "speed"),
            ("float64", "load_fraction"),
            ("float64", "wheel_frequency"),
            ("bool", "stale_input"),
        ]
    }
    fn constants() -> &'static [(&'static str, &'static str, i64)] {
        &[
            ("uint8", "NOT_UNCOMFORTABLE", Self::NOT_UNCOMFORTABLE as i64),
            (
                "uint8",
                "A_LITTLE_UNCOMFORTABLE",
                Self::A_LITTLE_UNCOMFORTABLE as i64,
            ),
            (
                "uint8",
                "FAIRLY_UNCOMFORTABLE",
                Self::FAIRLY_UNCOMFORTABLE as i64,
            ),
            ("uint8", "UNCOMFORTABLE", Self::UNCOMFORTABLE as i64),
            (
                "uint8",
                "VERY_UNCOMFORTABLE",
                Self::VERY_UNCOMFORTABLE as i64,
            ),
            (
                "uint8",
                "EXTREMELY_UNCOMFORTABLE",
                Self::EXTREMELY_UNCOMFORTABLE as i64,
            ),
        ]
    }
}

/// `ride_msgs/msg/AxisRms`: r.m.s. values of one axis (m/s² vertical, rad/s² roll and pitch).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct AxisRms {
    /// Unweighted 0.5-20 Hz, track irregularity part.
    pub overall_track: f64,
    /// Unweighted 0.5-20 Hz, wheel-line part.
    pub overall_wheel: f64,
    /// Unweighted 0.5-20 Hz, total.
    pub overall_total: f64,
    /// Weighted (Wk vertical, We roll/pitch) 0.5-20 Hz, track part.
    pub weighted_track: f64,
    /// Weighted 0.5-20 Hz, wheel part.
    pub weighted_wheel: f64,
    /// Weighted 0.5-20 Hz, total.
    pub weighted_total: f64,
    /// Unweighted 4-8 Hz band, track part.
    pub band_track: f64,
    /// Unweighted 4-8 Hz band, wheel part.
    pub band_wheel: f64,
    /// Unweighted 4-8 Hz band, total.
    pub band_total: f64,
    /// Worst case over all wheel angles: the wheel part's bound and the total with it.
    pub overall_wheel_worst_case: f64,
    pub overall_total_worst_case: f64,
    pub weighted_wheel_worst_case: f64,
    pub weighted_total_worst_case: f64,
    pub band_wheel_worst_case: f64,
    pub band_total_worst_case: f64,
}
impl ros2_client::Message for AxisRms {}
impl RosMessage for AxisRms {
    const TYPE_NAME: &'static str = "ride_msgs/msg/AxisRms";
    fn fields() -> &'static [(&'static str, &'static str)] {
        &[
            ("float64", "overall_track"),
            ("float64", "overall_wheel"),
            ("float64", "overall_total"),
            ("float64", "weighted_track"),
            ("float64", "weighted_wheel"),
            ("float64", "weighted_total"),
            ("float64", "band_track"),
            ("float64", "band_wheel"),
            ("float64", "band_total"),
            ("float64", "overall_wheel_worst_case"),
            ("float64", "overall_total_worst_case"),
            ("float64", "weighted_wheel_worst_case"),
            ("float64", "weighted_total_worst_case"),
            ("float64", "band_wheel_worst_case"),
            ("float64", "band_total_worst_case"),
        ]
    }
}

/// `ride_msgs/msg/RideRms`: r.m.s. accelerations of the car body at the operator point.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct RideRms {
    /// Stamp and frame.
    pub header: Header,
    /// Vertical acceleration, m/s².
    pub vertical: AxisRms,
    /// Roll angular acceleration, rad/s².
    pub roll: AxisRms,
    /// Pitch angular acceleration, rad/s².
    pub pitch: AxisRms,
    /// ISO 2631-1 point vibration total value, m/s².
    pub point_vibration_total_value: f64,
    /// The point vibration total value from the worst-case weighted totals, m/s².
    pub point_vibration_total_value_worst_case: f64,
    /// Train speed, m/s.
    pub speed: f64,
    /// Passenger load fraction.
    pub load_fraction: f64,
    /// Wheel rotation frequency, Hz.
    pub wheel_frequency: f64,
}
impl ros2_client::Message for RideRms {}
impl RosMessage for RideRms {
    const TYPE_NAME: &'static str = "ride_msgs/msg/RideRms";
    fn fields() -> &'static [(&'static str, &'static str)] {
        &[
            ("std_msgs/Header", "header"),
            ("AxisRms", "vertical"),
            ("AxisRms", "roll"),
            ("AxisRms", "pitch"),
            ("float64", "point_vibration_total_value"),
            ("float64", "point_vibration_total_value_worst_case"),
            ("float64", "speed"),
            ("float64", "load_fraction"),
            ("float64", "wheel_frequency"),
        ]
    }
}

/// `ride_msgs/msg/Mode`: one vibration mode of the car model.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Mode {
    /// Name by kinetic-energy share, e.g. "bogie vertical, in phase".
    pub label: String,
    /// Undamped natural frequency, Hz.
    pub natural_frequency: f64,
    /// Damped natural frequency, Hz.
    pub damped_frequency: f64,
    /// Modal damping ratio.
    pub damping_ratio: f64,
}
impl ros2_client::Message for Mode {}
impl RosMessage for Mode {
    const TYPE_NAME: &'static str = "ride_msgs/msg/Mode";
    fn fields() -> &'static [(&'static str, &'static str)] {
        &[
            ("string", "label"),
            ("float64", "natural_frequency"),
            ("float64", "damped_frequency"),
            ("float64", "damping_ratio"),
        ]
    }
}

/// `ride_msgs/msg/RideModes`: the modes of the model at one load.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct RideModes {
    /// Stamp and frame.
    pub header: Header,
    /// Passenger load fraction.
    pub load_fraction: f64,
    /// The modes.
    pub modes: Vec<Mode>,
}
impl ros2_client::Message for RideModes {}
impl RosMessage for RideModes {
    const TYPE_NAME: &'static str = "ride_msgs/msg/RideModes";
    fn fields() -> &'static [(&'static str, &'static str)] {
        &[
            ("std_msgs/Header", "header"),
            ("float64", "load_fraction"),
            ("Mode[]", "modes"),
        ]
    }
}

/// `ride_msgs/msg/RideAdvice` on `/ride/advice`: the speed band that minimises the predicted
/// weighted vertical rms at the current load, and the resonance warning at the current speed
/// (built from [`crate::advice::Advice`] by [`RideAdvice::from_advice`]).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct RideAdvice {
    /// Stamp and frame.
    pub header: Header,
    /// Passenger load fraction the advice is for.
    pub load_fraction: f64,
    /// Lowest speed of the operating range, m/s.
    pub range_min_speed: f64,
    /// Highest speed of the operating range, m/s.
    pub range_max_speed: f64,
    /// Lower edge of the recommended band, m/s.
    pub band_min_speed: f64,
    /// Upper edge of the recommended band, m/s.
    pub band_max_speed: f64,
    /// Speed of the lowest predicted rms in the band, m/s.
    pub best_speed: f64,
    /// Predicted Wk-weighted vertical rms at `best_speed`, m/s².
    pub predicted_weighted_rms_best: f64,
    /// Highest predicted rms inside the band, m/s².
    pub predicted_weighted_rms_band_max: f64,
    /// Fraction above the lowest rms that the band admits.
    pub band_tolerance: f64,
    /// False when every speed of the range warns.
    pub band_warning_free: bool,
    /// Current speed, m/s.
    pub current_speed: f64,
    /// Predicted Wk-weighted vertical rms now, m/s².
    pub predicted_weighted_rms_now: f64,
    /// The current speed is inside the band.
    pub in_band: bool,
    /// Wheel rotation frequency now, Hz.
    pub wheel_frequency: f64,
    /// A wheel harmonic is within the margin of a lightly damped mode.
    pub resonance_warning: bool,
    /// Relative margin of the warning.
    pub resonance_margin: f64,
    /// The mode being excited (default when none).
    pub excited_mode: Mode,
    /// 1-based mode number; 0 when none.
    pub excited_mode_number: u32,
    /// Harmonic k; 0 when none.
    pub excited_harmonic: u32,
    /// k·f_w, Hz; 0 when none.
    pub excitation_frequency: f64,
}
impl ros2_client::Message for RideAdvice {}
impl RosMessage for RideAdvice {
    const TYPE_NAME: &'static str = "ride_msgs/msg/RideAdvice";
    fn fields() -> &'static [(&'static str, &'static str)] {
        &[
            ("std_msgs/Header", "header"),
            ("float64", "load_fraction"),
            ("float64", "range_min_speed"),
            ("float64", "range_max_speed"),
            ("float64", "band_min_speed"),
            ("float64", "band_max_speed"),
            ("float64", "best_speed"),
            ("float64", "predicted_weighted_rms_best"),
            ("float64", "predicted_weighted_rms_band_max"),
            ("float64", "band_tolerance"),
            ("bool", "band_warning_free"),
            ("float64", "current_speed"),
            ("float64", "predicted_weighted_rms_now"),
            ("bool", "in_band"),
            ("float64", "wheel_frequency"),
            ("bool", "resonance_warning"),
            ("float64", "resonance_margin"),
            ("Mode", "excited_mode"),
            ("uint32", "excited_mode_number"),
            ("uint32", "excited_harmonic"),
            ("float64", "excitation_frequency"),
        ]
    }
}
impl RideAdvice {
    /// The message of `advice` (its `now` part fills the current-speed fields; without it
    /// they are zero and no warning is raised).
    pub fn from_advice(header: Header, advice: &crate::advice::Advice) -> RideAdvice {
        let s = &advice.settings;
        let mut msg = RideAdvice {
            header,
            load_fraction: advice.load_fraction,
            range_min_speed: s.from_m_per_s,
            range_max_speed: s.to_m_per_s,
            band_min_speed: advice.band_min_m_per_s,
            band_max_speed: advice.band_max_m_per_s,
            best_speed: advice.best.speed_m_per_s,
            predicted_weighted_rms_best: advice.best.weighted_vertical_rms,
            predicted_weighted_rms_band_max: advice.band_max_rms,
            band_tolerance: s.band_tolerance,
            band_warning_free: advice.warning_free,
            resonance_margin: s.resonance_margin,
            ..RideAdvice::default()
        };
        if let Some(now) = &advice.now {
            msg.current_speed = now.speed_m_per_s;
            msg.predicted_weighted_rms_now = now.weighted_vertical_rms;
            msg.in_band = now.in_band;
            msg.wheel_frequency = now.wheel_frequency_hz;
            if let Some(r) = &now.resonance {
                msg.resonance_warning = true;
                msg.excited_mode = Mode {
                    label: r.label.clone(),
                    natural_frequency: r.natural_frequency_hz,
                    damped_frequency: r.natural_frequency_hz
                        * (1.0 - r.damping_ratio * r.damping_ratio).max(0.0).sqrt(),
                    damping_ratio: r.damping_ratio,
                };
                msg.excited_mode_number = u32::try_from(r.mode).unwrap_or(u32::MAX);
                msg.excited_harmonic = u32::try_from(r.harmonic).unwrap_or(u32::MAX);
                msg.excitation_frequency = r.excitation_hz;
            }
        }
        msg
    }
}

/// `ride_msgs/msg/RideExposure` on `/ride/exposure`: the operator's running daily exposure
/// A(8) for health (vertical, Wk, k = 1), built by [`RideExposure::from_status`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RideExposure {
    /// Stamp and frame.
    pub header: Header,
    /// Start of the exposure period.
    pub period_start: Time,
    /// Accumulated exposure time, s.
    pub exposure_duration: f64,
    /// Health-weighted rms now, m/s².
    pub current_weighted_rms: f64,
    /// Energy-equivalent weighted rms over the period, m/s².
    pub equivalent_weighted_rms: f64,
    /// A(8), m/s².
    pub a8: f64,
    /// One of [`Self::BELOW_CAUTION_ZONE`], [`Self::IN_CAUTION_ZONE`],
    /// [`Self::ABOVE_CAUTION_ZONE`].
    pub health_zone: u8,
    /// Caution zone lower bound (8 h), m/s².
    pub caution_zone_lower: f64,
    /// Caution zone upper bound (8 h), m/s².
    pub caution_zone_upper: f64,
    /// One of [`Self::BELOW_ACTION_VALUE`], [`Self::ACTION_VALUE_REACHED`],
    /// [`Self::LIMIT_VALUE_REACHED`].
    pub eu_level: u8,
    /// EU action value, m/s².
    pub eu_action_value: f64,
    /// EU limit value, m/s².
    pub eu_limit_value: f64,
    /// Time to the action value at the current rms, s (0 reached, −1 never).
    pub time_to_action_value: f64,
    /// Time to the limit value at the current rms, s (0 reached, −1 never).
    pub time_to_limit_value: f64,
    /// Axes included, e.g. "z (Wk, k = 1)".
    pub axes: String,
}
impl RideExposure {
    /// A(8) below the ISO 2631-1 caution zone.
    pub const BELOW_CAUTION_ZONE: u8 = 0;
    /// A(8) in the caution zone.
    pub const IN_CAUTION_ZONE: u8 = 1;
    /// A(8) above the caution zone.
    pub const ABOVE_CAUTION_ZONE: u8 = 2;
    /// A(8) below the EU action value.
    pub const BELOW_ACTION_VALUE: u8 = 0;
    /// A(8) at or above the EU action value.
    pub const ACTION_VALUE_REACHED: u8 = 1;
    /// A(8) at or above the EU limit value.
    pub const LIMIT_VALUE_REACHED: u8 = 2;

    /// The axes the health value includes.
    pub const AXES: &'static str = "z (Wk, k = 1)";

    /// The message of an exposure snapshot taken at the current rms `current_weighted_rms`.
    pub fn from_status(
        header: Header,
        period_start: Time,
        status: &crate::exposure::ExposureStatus,
        current_weighted_rms: f64,
    ) -> RideExposure {
        RideExposure {
            header,
            period_start,
            exposure_duration: status.duration_s,
            current_weighted_rms,
            equivalent_weighted_rms: status.equivalent_rms,
            a8: status.a8,
            health_zone: status.health_zone.code(),
            caution_zone_lower: status.limits.caution_lower,
            caution_zone_upper: status.limits.caution_upper,
            eu_level: status.eu_level.code(),
            eu_action_value: status.limits.action_value,
            eu_limit_value: status.limits.limit_value,
            time_to_action_value: status.time_to_action_s.unwrap_or(-1.0),
            time_to_limit_value: status.time_to_limit_s.unwrap_or(-1.0),
            axes: Self::AXES.to_string(),
        }
    }
}
impl ros2_client::Message for RideExposure {}
impl RosMessage for RideExposure {
    const TYPE_NAME: &'static str = "ride_msgs/msg/RideExposure";
    fn fields() -> &'static [(&'static str, &'static str)] {
        &[
            ("std_msgs/Header", "header"),
            ("builtin_interfaces/Time", "period_start"),
            ("float64", "exposure_duration"),
            ("float64", "current_weighted_rms"),
            ("float64", "equivalent_weighted_rms"),
            ("float64", "a8"),
            ("uint8", "health_zone"),
            ("float64", "caution_zone_lower"),
            ("float64", "caution_zone_upper"),
            ("uint8", "eu_level"),
            ("float64", "eu_action_value"),
            ("float64", "eu_limit_value"),
            ("float64", "time_to_action_value"),
            ("float64", "time_to_limit_value"),
            ("string", "axes"),
        ]
    }
    fn constants() -> &'static [(&'static str, &'static str, i64)] {
        &[
            (
                "uint8",
                "BELOW_CAUTION_ZONE",
                Self::BELOW_CAUTION_ZONE as i64,
            ),
            ("uint8", "IN_CAUTION_ZONE", Self::IN_CAUTION_ZONE as i64),
            (
                "uint8",
                "ABOVE_CAUTION_ZONE",
                Self::ABOVE_CAUTION_ZONE as i64,
            ),
            (
                "uint8",
                "BELOW_ACTION_VALUE",
                Self::BELOW_ACTION_VALUE as i64,
            ),
            (
                "uint8",
                "ACTION_VALUE_REACHED",
                Self::ACTION_VALUE_REACHED as i64,
            ),
            (
                "uint8",
                "LIMIT_VALUE_REACHED",
                Self::LIMIT_VALUE_REACHED as i64,
            ),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn type_names() {
        let t = message_type_name::<RideComfort>();
        assert_eq!(
            (t.package_name(), t.type_name()),
            ("ride_msgs", "RideComfort")
        );
        assert_eq!(
            dds_type_name::<RideComfort>(),
            "ride_msgs::msg::dds_::RideComfort_"
        );
        assert_eq!(dds_type_name::<Header>(), "std_msgs::msg::dds_::Header_");
    }

    #[test]
    fn time_serialises_as_sec_nanosec() {
        // -1.5 s is {sec: -2, nanosec: 5e8} on the wire.
        let t = Time::from_nanos(-1_500_000_000);
        assert_eq!(time_parts(&t), (-2, 500_000_000));
        let bytes = to_cdr(&Clock { clock: t }).expect("serialises");
        let mut want = vec![0u8, 1, 0, 0];
        want.extend_from_slice(&(-2i32).to_le_bytes());
        want.extend_from_slice(&500_000_000u32.to_le_bytes());
        assert_eq!(bytes, want);
        let back: Clock = from_cdr(&bytes).expect("deserialises");
        assert_eq!(back.clock, t);
        // Beyond 2038 the seconds saturate.
        let far = Time::from_nanos(i64::MAX);
        assert_eq!(time_parts(&far).0, i32::MAX);
        let bytes = to_cdr(&far).expect("serialises");
        assert_eq!(bytes[4..8], i32::MAX.to_le_bytes());
    }

    #[test]
    fn from_cdr_checks_the_header() {
        assert!(matches!(
            from_cdr::<Float64>(&[0, 1]),
            Err(FromCdrError::Short(2))
        ));
        assert!(matches!(
            from_cdr::<Float64>(&[0, 3, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]),
            Err(FromCdrError::Encapsulation(0, 3))
        ));
        let be = [0u8, 0, 0, 0, 0x3f, 0xf0, 0, 0, 0, 0, 0, 0];
        assert_eq!(from_cdr::<Float64>(&be).expect("BE").data, 1.0);
        assert!(from_cdr::<Float64>(&[0, 1, 0, 0, 1, 2]).is_err());
    }
}
