//! The node's parameter table ([`PARAMETERS`]): every parameter's name, default, unit and
//! meaning, in one list.
//!
//! How it fits: the node declares these parameters (so `ros2 param list/get` sees them),
//! [`settings`](super::settings) fills in the defaults and refuses any other name,
//! [`ranges`](super::ranges) states the range of each number, `--help` prints
//! [`parameter_help`] and `docs/node.md` documents the same list.

use ros2_client::ParameterValue;

use crate::exposure::{HGCZ_LOWER_8H_M_PER_S2, HGCZ_UPPER_8H_M_PER_S2};
use crate::units::KMH_PER_M_PER_S;

/// A parameter default.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Default {
    /// A string (also paths and topic names).
    Str(&'static str),
    /// A double.
    F64(f64),
    /// A boolean.
    Bool(bool),
    /// An integer.
    Int(i64),
    /// A list of strings.
    StrArray(&'static [&'static str]),
}

impl Default {
    /// As a ROS parameter value.
    pub fn to_value(self) -> ParameterValue {
        match self {
            Default::Str(s) => ParameterValue::String(s.to_string()),
            Default::F64(x) => ParameterValue::Double(x),
            Default::Bool(b) => ParameterValue::Boolean(b),
            Default::Int(i) => ParameterValue::Integer(i),
            Default::StrArray(list) => {
                ParameterValue::StringArray(list.iter().map(|s| s.to_string()).collect())
            }
        }
    }
}

/// When a parameter's value may change.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Change {
    /// Read once at start-up (topics, QoS, names, files, the fleet link, security): its
    /// descriptor says `read_only`, and a set is refused.
    Startup,
    /// Takes effect as soon as a set is accepted, with the start-up checks.
    Runtime,
}

/// One node parameter: name, default, unit, meaning and when it may change.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParamSpec {
    /// Parameter name.
    pub name: &'static str,
    /// Value when not given.
    pub default: Default,
    /// Unit (empty when none).
    pub unit: &'static str,
    /// What it does.
    pub doc: &'static str,
    /// Whether it may be set while the node runs.
    pub change: Change,
}

/// A parameter read at start-up only.
const fn spec(
    name: &'static str,
    default: Default,
    unit: &'static str,
    doc: &'static str,
) -> ParamSpec {
    ParamSpec {
        name,
        default,
        unit,
        doc,
        change: Change::Startup,
    }
}

/// A parameter that may be set while the node runs.
const fn live(
    name: &'static str,
    default: Default,
    unit: &'static str,
    doc: &'static str,
) -> ParamSpec {
    ParamSpec {
        change: Change::Runtime,
        ..spec(name, default, unit, doc)
    }
}

/// The default floor-IMU topic (also what `metro_ride synth` records it on).
pub const DEFAULT_IMU_TOPIC: &str = "/ride/measured/imu";
/// The bogie IMUs' default topics (the node's `bogie_front_imu_topic` and `bogie_rear_imu_topic`;
/// `metro_ride synth --bogie-imus` records them).
pub const BOGIE_FRONT_IMU_TOPIC: &str = "/ride/measured/bogie_front/imu";
pub const BOGIE_REAR_IMU_TOPIC: &str = "/ride/measured/bogie_rear/imu";

/// The topic of each IMU site.
pub fn imu_topic(site: crate::response::ImuSite) -> &'static str {
    use crate::response::ImuSite;
    match site {
        ImuSite::Floor => DEFAULT_IMU_TOPIC,
        ImuSite::BogieFront => BOGIE_FRONT_IMU_TOPIC,
        ImuSite::BogieRear => BOGIE_REAR_IMU_TOPIC,
    }
}

/// Every parameter the node accepts; any other name is a start-up error.
pub const PARAMETERS: &[ParamSpec] = &[
    spec("config_path", Default::Str(""), "", "model configuration YAML; empty: the built-in MR-73 config/mr73.yaml"),
    spec("speed_topic", Default::Str("/train/speed"), "", "input std_msgs/msg/Float64, train speed in m/s"),
    spec("load_topic", Default::Str("/train/load"), "", "input std_msgs/msg/Float64, passenger load as a fraction of rated"),
    spec("comfort_topic", Default::Str("/ride/comfort"), "", "output ride_msgs/msg/RideComfort"),
    spec("rms_topic", Default::Str("/ride/rms"), "", "output ride_msgs/msg/RideRms"),
    spec("modes_topic", Default::Str("/ride/modes"), "", "output ride_msgs/msg/RideModes (transient local)"),
    spec("diagnostics_topic", Default::Str("/diagnostics"), "", "output diagnostic_msgs/msg/DiagnosticArray"),
    spec("advice_topic", Default::Str("/ride/advice"), "", "output ride_msgs/msg/RideAdvice (speed advice, every evaluation)"),
    spec("exposure_topic", Default::Str("/ride/exposure"), "", "output ride_msgs/msg/RideExposure (daily exposure A(8), every evaluation)"),
    spec("imu_topic", Default::Str(DEFAULT_IMU_TOPIC), "", "input sensor_msgs/msg/Imu, the car's floor accelerometer behind the operator (best effort)"),
    spec("measured_topic", Default::Str("/ride/measured"), "", "output ride_msgs/msg/RideMeasured, measured against predicted, once per measurement window"),
    spec("en12299_topic", Default::Str("/ride/en12299"), "", "output ride_msgs/msg/RideComfortEn12299, EN 12299 comfort C_C every second of IMU stamps, with the latest 5-minute zone's N_MV"),
    spec("bogie_front_imu_topic", Default::Str(BOGIE_FRONT_IMU_TOPIC), "", "input sensor_msgs/msg/Imu, the front bogie's IMU (optional; best effort, the floor IMU's rules)"),
    spec("bogie_rear_imu_topic", Default::Str(BOGIE_REAR_IMU_TOPIC), "", "input sensor_msgs/msg/Imu, the rear bogie's IMU (optional; best effort, the floor IMU's rules)"),
    spec("tyres_topic", Default::Str("/ride/tyres"), "", "output ride_msgs/msg/RideTyres, which tyre: each tyre's out-of-roundness and rolling radius, every tyres.period_s of IMU stamps"),
    spec("tyres.min_speed_m_per_s", Default::F64(5.0), "m/s", "which tyre: slowest mean speed over a wheel revolution that is tracked"),
    spec("tyres.span_s", Default::F64(600.0), "s", "which tyre: the estimate uses the last this-long of tracked motion (60 s to 1 h)"),
    spec("tyres.period_s", Default::F64(60.0), "s", "which tyre: an estimate every this-long of IMU stamps, once 200 revolutions are kept"),
    spec("tyres.flag_ratio", Default::F64(1.5), "", "which tyre: a tyre whose harmonic-2 out-of-roundness is at least this x the configured one is flagged (WARN)"),
    spec("measured_window_s", Default::F64(10.0), "s", "measurement window of the IMU metrics (ISO 2631-1 a_w, MTVV, VDV, ...), in the IMU's stamps"),
    live("measured_margin", Default::F64(0.25), "fraction", "measured above (1 + this) x the predicted worst case counts as above the bound"),
    live("measured_hold_s", Default::F64(30.0), "s", "above the bound for this long: WARN, probable wheel or track defect"),
    live("measured_harmonics", Default::Int(4), "", "wheel harmonics k = 1..N whose measured line is compared with the bound (1..20)"),
    live("imu_gap_limit_s", Default::F64(0.25), "s", "a longer hole in the IMU stamps restarts the weighting filters (counted)"),
    live("evaluation_rate_hz", Default::F64(1.0), "Hz", "periodic evaluation rate (at least one evaluation per period)"),
    live("max_evaluation_rate_hz", Default::F64(10.0), "Hz", "cap on evaluations triggered by input changes (bursts are coalesced)"),
    live("speed_change_threshold_m_per_s", Default::F64(0.25), "m/s", "speed change since the last evaluation that triggers a new one (0: any change)"),
    live("load_change_threshold", Default::F64(0.02), "fraction", "load change that rebuilds the modal model and triggers an evaluation (0: any change)"),
    live("stale_timeout_s", Default::F64(3.0), "s", "speed input is STALE after this long without a valid speed"),
    spec("initial_speed_m_per_s", Default::F64(0.0), "m/s", "speed used until the first speed message"),
    spec("initial_load_fraction", Default::F64(1.0), "fraction", "load used until the first load message"),
    spec("frame_id", Default::Str("operator_floor"), "", "header frame_id of the outputs"),
    spec("hardware_id", Default::Str("MR-73"), "", "diagnostic hardware_id"),
    spec("use_sim_time", Default::Bool(false), "", "stamp outputs with /clock (rosgraph_msgs/msg/Clock) time"),
    live("advice_min_speed_m_per_s", Default::F64(30.0 / KMH_PER_M_PER_S), "m/s", "speed advice: lowest speed of the range searched (default 30 km/h)"),
    live("advice_max_speed_m_per_s", Default::F64(80.0 / KMH_PER_M_PER_S), "m/s", "speed advice: highest speed of the range searched (default 80 km/h; at most the model's operation.max_speed_m_per_s)"),
    live("advice_step_m_per_s", Default::F64(0.5 / KMH_PER_M_PER_S), "m/s", "speed advice: sweep step (default 0.5 km/h; at most 1000 speeds, each one evaluation at every load change)"),
    live("advice_band_tolerance", Default::F64(0.1), "fraction", "speed advice: the band keeps speeds whose predicted rms is at most (1 + this) x the lowest"),
    live("resonance_margin", Default::F64(0.05), "fraction", "resonance warning when k*f_w is within this relative margin of a lightly damped mode (0 <= margin < 1)"),
    live("resonance_harmonics", Default::Int(2), "", "wheel harmonics k = 1..N checked by the resonance warning (1..20)"),
    live("exposure_shift_start", Default::Str("04:00"), "", "local time HH:MM at which the daily exposure A(8) starts again (a new shift)"),
    live("exposure_utc_offset_s", Default::F64(0.0), "s", "local time minus UTC for exposure_shift_start (e.g. -18000 for UTC-5; within +-14 h)"),
    live("exposure_max_interval_s", Default::F64(60.0), "s", "longest interval between two evaluations the daily exposure adds; a longer one (a /clock jump, a gap) adds nothing and WARNs (at least 2 evaluation periods)"),
    live("exposure_caution_lower_m_per_s2", Default::F64(HGCZ_LOWER_8H_M_PER_S2), "m/s^2", "ISO 2631-1 Annex B health guidance caution zone (8 h), lower bound"),
    live("exposure_caution_upper_m_per_s2", Default::F64(HGCZ_UPPER_8H_M_PER_S2), "m/s^2", "ISO 2631-1 Annex B health guidance caution zone (8 h), upper bound"),
    spec("stdout_format", Default::Str("none"), "", "per-evaluation output on stdout: none, text (one readable line) or json (every published message); --demo defaults to text"),
    spec("demo_profile", Default::Str(""), "", "--demo: speed/load profile CSV (time_s, speed_m_per_s, load_fraction); empty: config/demo_profile.csv"),
    spec("demo_duration_s", Default::F64(0.0), "s", "--demo: play the profile in this long (time-scaled); 0: in real time"),
    spec("demo_rate_hz", Default::F64(10.0), "Hz", "--demo: rate of the speed messages the node feeds itself"),
    spec("demo_loop", Default::Bool(true), "", "--demo: start the profile again when it ends"),
    spec("fleet.enabled", Default::Bool(false), "", "also publish the outputs to a control centre over Zenoh (metro/<line>/<car_id>/ride/..., docs/fleet.md)"),
    spec("fleet.line", Default::Str(""), "", "fleet: the car's line, 1-64 of A-Z a-z 0-9 _ -"),
    spec("fleet.car_id", Default::Str(""), "", "fleet: the car's id on its line, 1-64 of A-Z a-z 0-9 _ -"),
    spec("fleet.connect", Default::StrArray(&[]), "", "fleet: Zenoh endpoints to connect to, e.g. ['tcp/10.77.0.1:7447'], tls/ with fleet.keystore (required in client mode)"),
    spec("fleet.keystore", Default::Str(""), "", "fleet: keystore directory with the car's certificate (fleet/cars/<line>/<car_id>/): mutual TLS and access control; empty: plain TCP"),
    spec("fleet.mode", Default::Str("client"), "", "fleet: client (through a router) or peer"),
];

/// A parameter value as a user would write it.
pub fn show(value: &ParameterValue) -> String {
    match value {
        ParameterValue::NotSet => "(not set)".into(),
        ParameterValue::Boolean(b) => b.to_string(),
        ParameterValue::Integer(i) => i.to_string(),
        ParameterValue::Double(x) => format!("{x:?}"),
        ParameterValue::String(s) => format!("{s:?}"),
        ParameterValue::StringArray(list) => format!("{list:?}"),
        other => format!("{other:?}"),
    }
}

/// The entry of parameter `name`, if the node has one.
pub fn spec_of(name: &str) -> Option<&'static ParamSpec> {
    PARAMETERS.iter().find(|p| p.name == name)
}

/// The parameter table as text, for `--help`.
pub fn parameter_help() -> String {
    let mut out = String::new();
    for p in PARAMETERS {
        let default = match p.default {
            Default::Str(s) => format!("{s:?}"),
            Default::F64(x) => format!("{x}"),
            Default::Bool(b) => b.to_string(),
            Default::Int(i) => i.to_string(),
            Default::StrArray(list) => format!("{list:?}"),
        };
        let unit = if p.unit.is_empty() {
            String::new()
        } else {
            format!(" [{}]", p.unit)
        };
        out.push_str(&format!(
            "  {} (default {default}{unit})\n      {}\n",
            p.name, p.doc
        ));
    }
    out
}
