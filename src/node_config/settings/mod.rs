//! The node's settings ([`NodeSettings`]) read from its ROS 2 parameters, with defaults and
//! validation.
//!
//! How it fits: `metro_ride_node` parses its command line with [`crate::node_config::args::RosArgs`]
//! (`-p`, `--params-file`, `-r`, `__ns`, `__node`), then calls [`NodeSettings::from_args`],
//! which takes the parameter values for the node's resolved name, applies the defaults of
//! [`PARAMETERS`], checks every value against its range from [`ranges`](super::ranges) and its
//! own rules (the error names the parameter and the value) and passes every topic name through
//! the remap rules, so the node only ever sees final topic names.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::Duration;

use ros2_client::ParameterValue;

use crate::advice::AdviceSettings;
use crate::exposure::{ExposureLimits, ShiftSchedule};

use crate::node_config::args::RosArgs;
use crate::node_config::names::validate_topic_name;
use crate::node_config::parameters::{show, spec_of, Change, PARAMETERS};

mod fleet;
mod measured;
mod tyres;
pub use fleet::{FleetMode, FleetSettings};
pub use measured::MeasuredSettings;
pub use tyres::TyresSettings;

/// The node's name when no `__node` remap is given (params file key `/metro_ride:`).
pub const DEFAULT_NODE_NAME: &str = "metro_ride";
/// The node's namespace when no `__ns` remap is given.
pub const DEFAULT_NAMESPACE: &str = "/";
/// The simulated-time topic (remappable with `-r /clock:=...`).
pub const CLOCK_TOPIC: &str = "/clock";

/// Errors in the node's parameters; each names the parameter and the value.
#[derive(Debug, thiserror::Error)]
pub enum SettingsError {
    /// A parameter the node does not have.
    #[error("unknown parameter `{name}` (value {value}); known parameters: {known}")]
    Unknown {
        /// The name given.
        name: String,
        /// Its value.
        value: String,
        /// The names the node knows.
        known: String,
    },
    /// A value of the wrong type.
    #[error("parameter `{name}` must be {expected}, got {value}")]
    Type {
        /// The parameter.
        name: String,
        /// The type it needs.
        expected: &'static str,
        /// The value given.
        value: String,
    },
    /// A set, while the node runs, of a parameter read at start-up only.
    #[error("parameter `{name}` is read at start-up only; restart the node with -p {name}:=...")]
    ReadOnly {
        /// The parameter.
        name: String,
    },
    /// A value out of range or malformed.
    #[error("parameter `{name}` = {value}: {reason}")]
    Invalid {
        /// The parameter.
        name: String,
        /// The value given.
        value: String,
        /// Why it is refused.
        reason: String,
    },
}

/// What the node prints on stdout.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StdoutFormat {
    /// Nothing (logs go to stderr and /rosout).
    None,
    /// One readable line per evaluation.
    Text,
    /// One JSON object per published message.
    Json,
}

/// The node's topics, fully resolved and remapped.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Topics {
    /// Input: speed.
    pub speed: String,
    /// Input: load.
    pub load: String,
    /// Input: simulated time (used only with `use_sim_time`).
    pub clock: String,
    /// Output: comfort.
    pub comfort: String,
    /// Output: rms values.
    pub rms: String,
    /// Output: modes.
    pub modes: String,
    /// Output: diagnostics.
    pub diagnostics: String,
    /// Output: speed advice.
    pub advice: String,
    /// Output: daily exposure A(8).
    pub exposure: String,
    /// Input: the floor IMU.
    pub imu: String,
    /// Output: measured against predicted.
    pub measured: String,
    /// Output: EN 12299 comfort.
    pub en12299: String,
    /// Input: the front bogie's IMU.
    pub bogie_front_imu: String,
    /// Input: the rear bogie's IMU.
    pub bogie_rear_imu: String,
    /// Output: which tyre.
    pub tyres: String,
}

impl Topics {
    /// Each topic parameter's name with its resolved topic (all but the clock).
    fn by_parameter(&self) -> [(&'static str, &String); 14] {
        let t = self;
        [
            ("speed_topic", &t.speed),
            ("load_topic", &t.load),
            ("comfort_topic", &t.comfort),
            ("rms_topic", &t.rms),
            ("modes_topic", &t.modes),
            ("diagnostics_topic", &t.diagnostics),
            ("advice_topic", &t.advice),
            ("exposure_topic", &t.exposure),
            ("imu_topic", &t.imu),
            ("measured_topic", &t.measured),
            ("en12299_topic", &t.en12299),
            ("bogie_front_imu_topic", &t.bogie_front_imu),
            ("bogie_rear_imu_topic", &t.bogie_rear_imu),
            ("tyres_topic", &t.tyres),
        ]
    }
}

/// How often the node evaluates and when it calls the speed stale.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Timing {
    /// Longest time between two evaluations.
    pub period: Duration,
    /// Shortest time between two evaluations triggered by input changes.
    pub min_interval: Duration,
    /// Speed age above which the input is stale.
    pub stale_timeout: Duration,
}

/// Input changes that trigger an evaluation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Thresholds {
    /// Speed change since the last evaluation, m/s.
    pub speed_m_per_s: f64,
    /// Load change since the load of the current modal model, fraction of rated.
    pub load_fraction: f64,
}

/// When the daily exposure starts again and what it is classified against.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExposureSettings {
    /// The daily shift start (local time and UTC offset).
    pub schedule: ShiftSchedule,
    /// Caution zone bounds; EU action and limit values.
    pub limits: ExposureLimits,
    /// Longest interval between two evaluations that adds exposure, s.
    pub max_interval_s: f64,
}

/// The `--demo` feed.
#[derive(Debug, Clone, PartialEq)]
pub struct DemoSettings {
    /// Profile CSV; `None`: the bundled one.
    pub profile: Option<PathBuf>,
    /// Wall time to play the whole profile in; `None`: real time.
    pub duration: Option<Duration>,
    /// Speed messages per second.
    pub rate_hz: f64,
    /// Start again at the end.
    pub repeat: bool,
}

/// Everything the node needs from its parameters and name remaps.
#[derive(Debug, Clone, PartialEq)]
pub struct NodeSettings {
    /// Node base name.
    pub node_name: String,
    /// Node namespace.
    pub namespace: String,
    /// Model configuration file; `None`: built-in MR-73.
    pub config_path: Option<PathBuf>,
    /// Resolved topic names.
    pub topics: Topics,
    /// Evaluation timing.
    pub timing: Timing,
    /// Change thresholds.
    pub thresholds: Thresholds,
    /// Speed before the first message, m/s.
    pub initial_speed_m_per_s: f64,
    /// Load before the first message.
    pub initial_load_fraction: f64,
    /// Header frame id.
    pub frame_id: String,
    /// Diagnostic hardware id.
    pub hardware_id: String,
    /// Stamp with `/clock`.
    pub use_sim_time: bool,
    /// Speed advice search and resonance warning.
    pub advice: AdviceSettings,
    /// Daily exposure.
    pub exposure: ExposureSettings,
    /// The meter on the floor IMU and its comparison with the prediction.
    pub measured: MeasuredSettings,
    /// Which tyre (`tyres.*`).
    pub tyres: TyresSettings,
    /// Stdout output.
    pub stdout_format: StdoutFormat,
    /// Demo feed settings (used with `--demo`).
    pub demo: DemoSettings,
    /// The fleet link (`fleet.*`).
    pub fleet: FleetSettings,
    /// The value of every parameter (given or default), for declaring them to ROS.
    pub values: BTreeMap<String, ParameterValue>,
}

/// The parameter values with defaults filled in, read by typed accessors.
struct Values {
    map: BTreeMap<String, ParameterValue>,
}

impl NodeSettings {
    /// Settings from a parsed command line: parameters for the resolved node name, defaults,
    /// checks, remapped topics. `demo` is whether `--demo` was given (it makes `text` the
    /// default `stdout_format`).
    pub fn from_args(args: &RosArgs, demo: bool) -> Result<NodeSettings, SettingsError> {
        let given = args.parameters(DEFAULT_NAMESPACE);
        let namespace = args.namespace(DEFAULT_NAMESPACE);
        let remap = |name: &str| args.remap_topic(name, &namespace);
        let mut settings = Self::from_parameters(&given, demo, remap)?;
        settings.node_name = args.node_name().to_string();
        settings.namespace = namespace;
        Ok(settings)
    }

    /// Settings from parameter values (`given`) and a topic resolver (`remap`: name as given →
    /// final fully qualified name).
    pub fn from_parameters(
        given: &BTreeMap<String, ParameterValue>,
        demo: bool,
        remap: impl Fn(&str) -> String,
    ) -> Result<NodeSettings, SettingsError> {
        let v = Values::new(given, demo)?;
        let config = v.string("config_path")?;
        Ok(NodeSettings {
            node_name: DEFAULT_NODE_NAME.to_string(),
            namespace: DEFAULT_NAMESPACE.to_string(),
            config_path: (!config.is_empty()).then(|| PathBuf::from(config)),
            topics: topics(&v, &remap)?,
            timing: timing(&v)?,
            thresholds: Thresholds {
                speed_m_per_s: v.non_negative("speed_change_threshold_m_per_s")?,
                load_fraction: v.non_negative("load_change_threshold")?,
            },
            initial_speed_m_per_s: v.non_negative("initial_speed_m_per_s")?,
            initial_load_fraction: v.non_negative("initial_load_fraction")?,
            frame_id: v.string("frame_id")?,
            hardware_id: v.string("hardware_id")?,
            use_sim_time: v.boolean("use_sim_time")?,
            advice: advice_settings(&v)?,
            exposure: exposure_settings(&v)?,
            measured: measured::settings(&v)?,
            tyres: tyres::settings(&v)?,
            stdout_format: stdout_format(&v)?,
            demo: demo_settings(&v)?,
            fleet: fleet::settings(&v)?,
            values: v.map,
        })
    }

    /// These settings with `changes` applied while the node runs: every changed parameter must
    /// be a [`Change::Runtime`] one, and the whole set passes the start-up checks (ranges,
    /// types, the rules between parameters) or nothing changes. Names, topics and the other
    /// start-up values are kept as they are.
    pub fn updated(
        &self,
        changes: &[(String, ParameterValue)],
    ) -> Result<NodeSettings, SettingsError> {
        let mut given = self.values.clone();
        for (name, value) in changes {
            let spec = spec_of(name).ok_or_else(|| SettingsError::Unknown {
                name: name.clone(),
                value: show(value),
                known: known_names(),
            })?;
            if spec.change == Change::Startup {
                return Err(SettingsError::ReadOnly { name: name.clone() });
            }
            given.insert(name.clone(), value.clone());
        }
        // `given` holds every parameter, so `demo` (the stdout default) does not matter; the
        // topics cannot change, so each resolves as it did at start-up.
        let resolved = self.resolved_topic_names();
        let remap = |name: &str| {
            resolved
                .get(name)
                .cloned()
                .unwrap_or_else(|| name.to_string())
        };
        let fresh = NodeSettings::from_parameters(&given, false, remap)?;
        Ok(NodeSettings {
            node_name: self.node_name.clone(),
            namespace: self.namespace.clone(),
            ..fresh
        })
    }

    /// Each topic name as given (parameter value, or `/clock`) → as resolved and remapped.
    fn resolved_topic_names(&self) -> BTreeMap<String, String> {
        let t = &self.topics;
        let mut map: BTreeMap<String, String> = t
            .by_parameter()
            .iter()
            .filter_map(|(param, resolved)| match self.values.get(*param) {
                Some(ParameterValue::String(given)) => Some((given.clone(), (*resolved).clone())),
                _ => None,
            })
            .collect();
        map.insert(CLOCK_TOPIC.to_string(), t.clock.clone());
        map
    }

    /// The fully qualified node name, e.g. `/metro_ride`.
    pub fn fully_qualified_name(&self) -> String {
        let ns = self.namespace.trim_end_matches('/');
        format!("{ns}/{}", self.node_name)
    }

    /// Checks the parameters that depend on the model configuration: the advice sweeps speeds
    /// up to `advice_max_speed_m_per_s`, which the model must accept (`max_speed_m_per_s`, its
    /// `operation.max_speed_m_per_s`).
    pub fn check_against_model(&self, max_speed_m_per_s: f64) -> Result<(), SettingsError> {
        let name = "advice_max_speed_m_per_s";
        let v = self.advice.to_m_per_s;
        if v <= max_speed_m_per_s {
            return Ok(());
        }
        Err(invalid(
            name,
            &ParameterValue::Double(v),
            &format!(
                "must be at most the model's operation.max_speed_m_per_s ({max_speed_m_per_s} m/s)"
            ),
        ))
    }
}

/// Topics of ROS itself, which no parameter may name.
const RESERVED_TOPICS: [&str; 2] = ["/rosout", "/parameter_events"];

fn topics(v: &Values, remap: &impl Fn(&str) -> String) -> Result<Topics, SettingsError> {
    let topics = resolved_topics(v, remap)?;
    // Every endpoint has its own topic: one topic with two types (an input on one of the
    // node's outputs, two outputs on one name) is refused before any DDS traffic.
    let t = &topics;
    let named = t.by_parameter();
    for (i, (name, topic)) in named.iter().enumerate() {
        let clash = named[i + 1..]
            .iter()
            .find(|(_, other)| other == topic)
            .map(|(other, _)| format!("is also `{other}`"))
            .or_else(|| (*topic == &t.clock).then(|| format!("is the clock topic {}", t.clock)))
            .or_else(|| {
                RESERVED_TOPICS
                    .contains(&topic.as_str())
                    .then(|| "is a ROS topic of the node itself".to_string())
            });
        if let Some(clash) = clash {
            let reason = format!(
                "resolves to `{topic}`, which {clash}: every input and output needs its own topic"
            );
            return Err(invalid(name, v.get(name), &reason));
        }
    }
    Ok(topics)
}

fn resolved_topics(v: &Values, remap: &impl Fn(&str) -> String) -> Result<Topics, SettingsError> {
    let topic = |name: &str| v.topic(name, remap);
    Ok(Topics {
        speed: topic("speed_topic")?,
        load: topic("load_topic")?,
        clock: remap(CLOCK_TOPIC),
        comfort: topic("comfort_topic")?,
        rms: topic("rms_topic")?,
        modes: topic("modes_topic")?,
        diagnostics: topic("diagnostics_topic")?,
        advice: topic("advice_topic")?,
        exposure: topic("exposure_topic")?,
        imu: topic("imu_topic")?,
        measured: topic("measured_topic")?,
        en12299: topic("en12299_topic")?,
        bogie_front_imu: topic("bogie_front_imu_topic")?,
        bogie_rear_imu: topic("bogie_rear_imu_topic")?,
        tyres: topic("tyres_topic")?,
    })
}

/// Most speeds one advice sweep may hold (each is one evaluation at every load change).
const MAX_ADVICE_SPEEDS: f64 = 1000.0;
/// Largest |local time - UTC| accepted, s (UTC-12 to UTC+14 exist).
const MAX_UTC_OFFSET_S: f64 = 14.0 * 3600.0;

fn advice_settings(v: &Values) -> Result<AdviceSettings, SettingsError> {
    let from = v.positive("advice_min_speed_m_per_s")?;
    let to = v.positive("advice_max_speed_m_per_s")?;
    let to_name = "advice_max_speed_m_per_s";
    if to < from {
        let reason = format!("must be at least advice_min_speed_m_per_s ({from} m/s)");
        return Err(invalid(to_name, v.get(to_name), &reason));
    }
    let step_name = "advice_step_m_per_s";
    let step = v.positive(step_name)?;
    let speeds = (to - from) / step + 1.0;
    if speeds > MAX_ADVICE_SPEEDS {
        let reason = format!(
            "gives {speeds:.0} speeds from {from} to {to} m/s; at most {MAX_ADVICE_SPEEDS} (each is one evaluation at every load change)"
        );
        return Err(invalid(step_name, v.get(step_name), &reason));
    }
    let margin_name = "resonance_margin";
    let margin = v.non_negative(margin_name)?;
    if margin >= 1.0 {
        return Err(invalid(margin_name, v.get(margin_name), "must be below 1"));
    }
    let settings = AdviceSettings {
        from_m_per_s: from,
        to_m_per_s: to,
        step_m_per_s: step,
        band_tolerance: v.non_negative("advice_band_tolerance")?,
        resonance_margin: margin,
        harmonics: harmonics(v)?,
        ..AdviceSettings::default()
    };
    // Everything was checked above, parameter by parameter; this is the library's own check.
    settings
        .validate()
        .map_err(|e| invalid(step_name, v.get(step_name), &e.to_string()))?;
    Ok(settings)
}

fn harmonics(v: &Values) -> Result<usize, SettingsError> {
    let name = "resonance_harmonics";
    let k = v.harmonics(name)?;
    Ok(k as usize)
}

fn exposure_settings(v: &Values) -> Result<ExposureSettings, SettingsError> {
    let offset_name = "exposure_utc_offset_s";
    let offset = v.number(offset_name)?;
    if offset.abs() > MAX_UTC_OFFSET_S {
        let reason = format!("must be within +-{MAX_UTC_OFFSET_S} s (+-14 h)");
        return Err(invalid(offset_name, v.get(offset_name), &reason));
    }
    let start_name = "exposure_shift_start";
    let start = v.string(start_name)?;
    let schedule = ShiftSchedule::parse(&start, offset).map_err(|_| {
        invalid(
            start_name,
            v.get(start_name),
            "expected a local time HH:MM (00:00 to 23:59)",
        )
    })?;
    let lower = v.positive("exposure_caution_lower_m_per_s2")?;
    let upper_name = "exposure_caution_upper_m_per_s2";
    let upper = v.positive(upper_name)?;
    if upper <= lower {
        let reason = format!("must be above exposure_caution_lower_m_per_s2 ({lower} m/s^2)");
        return Err(invalid(upper_name, v.get(upper_name), &reason));
    }
    let limits = ExposureLimits {
        caution_lower: lower,
        caution_upper: upper,
        ..ExposureLimits::default()
    };
    limits
        .validate()
        .map_err(|e| invalid(upper_name, v.get(upper_name), &e.to_string()))?;
    let interval_name = "exposure_max_interval_s";
    let max_interval_s = v.positive(interval_name)?;
    let periods = 2.0 / v.rate("evaluation_rate_hz")?;
    if max_interval_s < periods {
        let reason = format!(
            "must be at least two evaluation periods (2 / evaluation_rate_hz = {periods} s)"
        );
        return Err(invalid(interval_name, v.get(interval_name), &reason));
    }
    Ok(ExposureSettings {
        schedule,
        limits,
        max_interval_s,
    })
}

/// Highest rate accepted for any rate parameter, Hz.
const MAX_RATE_HZ: f64 = 1000.0;

fn timing(v: &Values) -> Result<Timing, SettingsError> {
    let rate = v.rate("evaluation_rate_hz")?;
    let max_rate = v.rate("max_evaluation_rate_hz")?;
    if max_rate < rate {
        return Err(invalid(
            "max_evaluation_rate_hz",
            &ParameterValue::Double(max_rate),
            &format!("must be at least evaluation_rate_hz ({rate})"),
        ));
    }
    Ok(Timing {
        period: Duration::from_secs_f64(1.0 / rate),
        min_interval: Duration::from_secs_f64(1.0 / max_rate),
        stale_timeout: Duration::from_secs_f64(v.positive("stale_timeout_s")?),
    })
}

fn stdout_format(v: &Values) -> Result<StdoutFormat, SettingsError> {
    let name = "stdout_format";
    match v.string(name)?.as_str() {
        "none" => Ok(StdoutFormat::None),
        "text" => Ok(StdoutFormat::Text),
        "json" => Ok(StdoutFormat::Json),
        other => Err(invalid(
            name,
            &ParameterValue::String(other.to_string()),
            "expected none, text or json",
        )),
    }
}

fn demo_settings(v: &Values) -> Result<DemoSettings, SettingsError> {
    let profile = v.string("demo_profile")?;
    let duration_name = "demo_duration_s";
    let duration = v.non_negative(duration_name)?;
    let shortest = crate::node_config::ranges::MIN_DEMO_DURATION_S;
    if duration > 0.0 && duration < shortest {
        let reason = format!("must be 0 (real time) or at least {shortest} s");
        return Err(invalid(duration_name, v.get(duration_name), &reason));
    }
    Ok(DemoSettings {
        profile: (!profile.is_empty()).then(|| PathBuf::from(profile)),
        duration: (duration > 0.0).then(|| Duration::from_secs_f64(duration)),
        rate_hz: v.rate("demo_rate_hz")?,
        repeat: v.boolean("demo_loop")?,
    })
}

/// `value` as parameter `name` holds it: an integer given for a double (`-p rate:=2`) is that
/// double, so the parameter keeps one type for `ros2 param describe` and later sets.
fn as_declared(name: &str, value: &ParameterValue) -> ParameterValue {
    match (spec_of(name).map(|p| p.default), value) {
        (Some(crate::node_config::parameters::Default::F64(_)), ParameterValue::Integer(i)) => {
            ParameterValue::Double(*i as f64)
        }
        _ => value.clone(),
    }
}

fn known_names() -> String {
    PARAMETERS
        .iter()
        .map(|p| p.name)
        .collect::<Vec<_>>()
        .join(", ")
}

fn invalid(name: &str, value: &ParameterValue, reason: &str) -> SettingsError {
    SettingsError::Invalid {
        name: name.to_string(),
        value: show(value),
        reason: reason.to_string(),
    }
}

fn type_error(name: &str, expected: &'static str, value: &ParameterValue) -> SettingsError {
    SettingsError::Type {
        name: name.to_string(),
        expected,
        value: show(value),
    }
}

impl Values {
    fn new(given: &BTreeMap<String, ParameterValue>, demo: bool) -> Result<Values, SettingsError> {
        if let Some((name, value)) = given.iter().find(|(n, _)| spec_of(n).is_none()) {
            return Err(SettingsError::Unknown {
                name: name.clone(),
                value: show(value),
                known: known_names(),
            });
        }
        let mut map: BTreeMap<String, ParameterValue> = PARAMETERS
            .iter()
            .map(|p| (p.name.to_string(), p.default.to_value()))
            .collect();
        if demo {
            map.insert(
                "stdout_format".into(),
                ParameterValue::String("text".into()),
            );
        }
        map.extend(given.iter().map(|(k, v)| (k.clone(), as_declared(k, v))));
        Ok(Values { map })
    }

    fn get(&self, name: &str) -> &ParameterValue {
        self.map.get(name).unwrap_or(&ParameterValue::NotSet)
    }

    /// A string, at most [`crate::limits::MAX_NAME_BYTES`] long for a topic,
    /// [`crate::limits::MAX_PATH_BYTES`] for a file and [`crate::limits::MAX_TEXT_BYTES`]
    /// otherwise.
    fn string(&self, name: &str) -> Result<String, SettingsError> {
        use crate::limits::{MAX_NAME_BYTES, MAX_PATH_BYTES, MAX_TEXT_BYTES};
        let s = match self.get(name) {
            ParameterValue::String(s) => s,
            other => return Err(type_error(name, "a string", other)),
        };
        let max = match name {
            "config_path" | "demo_profile" => MAX_PATH_BYTES,
            n if n.ends_with("_topic") => MAX_NAME_BYTES,
            _ => MAX_TEXT_BYTES,
        };
        crate::limits::check_length(name, s, max).map_err(|e| SettingsError::Invalid {
            name: name.to_string(),
            value: e.value,
            reason: format!("must be {}", e.range),
        })?;
        Ok(s.clone())
    }

    /// A count of wheel harmonics, within [`ranges::HARMONICS`](crate::node_config::ranges::HARMONICS).
    fn harmonics(&self, name: &str) -> Result<u32, SettingsError> {
        let range = crate::node_config::ranges::HARMONICS;
        let k = self.integer(name)?;
        match u32::try_from(k) {
            Ok(n) if range.contains(k) => Ok(n),
            _ => Err(invalid(
                name,
                self.get(name),
                &format!("must be {} to {}", range.min, range.max),
            )),
        }
    }

    /// An integer (a double is refused, as rclcpp does for an integer parameter).
    fn integer(&self, name: &str) -> Result<i64, SettingsError> {
        match self.get(name) {
            ParameterValue::Integer(i) => Ok(*i),
            other => Err(type_error(name, "an integer", other)),
        }
    }

    fn boolean(&self, name: &str) -> Result<bool, SettingsError> {
        match self.get(name) {
            ParameterValue::Boolean(b) => Ok(*b),
            other => Err(type_error(name, "a boolean", other)),
        }
    }

    /// A finite double; an integer is accepted too (`-p rate:=2`).
    fn number(&self, name: &str) -> Result<f64, SettingsError> {
        let value = self.get(name);
        let x = match value {
            ParameterValue::Double(x) => *x,
            ParameterValue::Integer(i) => *i as f64,
            other => return Err(type_error(name, "a number", other)),
        };
        if !x.is_finite() {
            return Err(invalid(name, value, "must be finite"));
        }
        match crate::node_config::ranges::range_of(name) {
            Some(range) if !range.contains(x) => {
                Err(invalid(name, value, &format!("must be within {range}")))
            }
            _ => Ok(x),
        }
    }

    fn non_negative(&self, name: &str) -> Result<f64, SettingsError> {
        let x = self.number(name)?;
        if x >= 0.0 {
            Ok(x + 0.0) // -0.0 → 0.0
        } else {
            Err(invalid(name, self.get(name), "must be zero or positive"))
        }
    }

    fn positive(&self, name: &str) -> Result<f64, SettingsError> {
        let x = self.number(name)?;
        if x > 0.0 {
            Ok(x)
        } else {
            Err(invalid(name, self.get(name), "must be positive"))
        }
    }

    fn rate(&self, name: &str) -> Result<f64, SettingsError> {
        let x = self.positive(name)?;
        if x <= MAX_RATE_HZ {
            Ok(x)
        } else {
            let reason = format!("must be at most {MAX_RATE_HZ} Hz");
            Err(invalid(name, self.get(name), &reason))
        }
    }

    /// A topic name: checked, resolved and remapped, and valid for ros2-client.
    fn topic(&self, name: &str, remap: &impl Fn(&str) -> String) -> Result<String, SettingsError> {
        let given = self.string(name)?;
        let bad = |reason: String| invalid(name, &ParameterValue::String(given.clone()), &reason);
        validate_topic_name(&given).map_err(bad)?;
        let resolved = remap(&given);
        ros2_client::Name::parse(&resolved).map_err(|e| {
            bad(format!(
                "resolves to `{resolved}`, which is not a topic name: {e}"
            ))
        })?;
        Ok(resolved)
    }
}

#[cfg(test)]
mod tests;
