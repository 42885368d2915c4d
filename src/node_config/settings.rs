//! The node's settings ([`NodeSettings`]) read from its ROS 2 parameters, with defaults and
//! validation.
//!
//! How it fits: `metro_ride_node` parses its command line with [`crate::node_config::args::RosArgs`]
//! (`-p`, `--params-file`, `-r`, `__ns`, `__node`), then calls [`NodeSettings::from_args`],
//! which takes the parameter values for the node's resolved name, applies the defaults of
//! [`PARAMETERS`], checks every value (the error names the parameter and the value) and passes
//! every topic name through the remap rules, so the node only ever sees final topic names.
//! [`PARAMETERS`] is the one list of parameter names, defaults and units: the node declares
//! them (so `ros2 param list/get` sees them), `--help` prints them and `docs/node.md`
//! documents them.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::Duration;

use ros2_client::ParameterValue;

use crate::advice::AdviceSettings;
use crate::exposure::{
    ExposureLimits, ShiftSchedule, HGCZ_LOWER_8H_M_PER_S2, HGCZ_UPPER_8H_M_PER_S2,
};

use crate::node_config::args::{validate_topic_name, RosArgs};

/// The node's name when no `__node` remap is given (params file key `/metro_ride:`).
pub const DEFAULT_NODE_NAME: &str = "metro_ride";
/// The node's namespace when no `__ns` remap is given.
pub const DEFAULT_NAMESPACE: &str = "/";
/// The simulated-time topic (remappable with `-r /clock:=...`).
pub const CLOCK_TOPIC: &str = "/clock";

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
}

impl Default {
    /// As a ROS parameter value.
    pub fn to_value(self) -> ParameterValue {
        match self {
            Default::Str(s) => ParameterValue::String(s.to_string()),
            Default::F64(x) => ParameterValue::Double(x),
            Default::Bool(b) => ParameterValue::Boolean(b),
            Default::Int(i) => ParameterValue::Integer(i),
        }
    }
}

/// One node parameter: name, default, unit and meaning.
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
}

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
    }
}

/// km/h per m/s (the advice defaults are round km/h values).
const KMH_PER_M_PER_S: f64 = 3.6;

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
    spec("evaluation_rate_hz", Default::F64(1.0), "Hz", "periodic evaluation rate (at least one evaluation per period)"),
    spec("max_evaluation_rate_hz", Default::F64(10.0), "Hz", "cap on evaluations triggered by input changes (bursts are coalesced)"),
    spec("speed_change_threshold_m_per_s", Default::F64(0.25), "m/s", "speed change since the last evaluation that triggers a new one (0: any change)"),
    spec("load_change_threshold", Default::F64(0.02), "fraction", "load change that rebuilds the modal model and triggers an evaluation (0: any change)"),
    spec("stale_timeout_s", Default::F64(3.0), "s", "speed input is STALE after this long without a valid speed"),
    spec("initial_speed_m_per_s", Default::F64(0.0), "m/s", "speed used until the first speed message"),
    spec("initial_load_fraction", Default::F64(1.0), "fraction", "load used until the first load message"),
    spec("frame_id", Default::Str("operator_floor"), "", "header frame_id of the outputs"),
    spec("hardware_id", Default::Str("MR-73"), "", "diagnostic hardware_id"),
    spec("use_sim_time", Default::Bool(false), "", "stamp outputs with /clock (rosgraph_msgs/msg/Clock) time"),
    spec("advice_min_speed_m_per_s", Default::F64(30.0 / KMH_PER_M_PER_S), "m/s", "speed advice: lowest speed of the range searched (default 30 km/h)"),
    spec("advice_max_speed_m_per_s", Default::F64(80.0 / KMH_PER_M_PER_S), "m/s", "speed advice: highest speed of the range searched (default 80 km/h; at most the model's operation.max_speed_m_per_s)"),
    spec("advice_step_m_per_s", Default::F64(0.5 / KMH_PER_M_PER_S), "m/s", "speed advice: sweep step (default 0.5 km/h; at most 1000 speeds, each one evaluation at every load change)"),
    spec("advice_band_tolerance", Default::F64(0.1), "fraction", "speed advice: the band keeps speeds whose predicted rms is at most (1 + this) x the lowest"),
    spec("resonance_margin", Default::F64(0.05), "fraction", "resonance warning when k*f_w is within this relative margin of a lightly damped mode (0 <= margin < 1)"),
    spec("resonance_harmonics", Default::Int(2), "", "wheel harmonics k = 1..N checked by the resonance warning (1..20)"),
    spec("exposure_shift_start", Default::Str("04:00"), "", "local time HH:MM at which the daily exposure A(8) starts again (a new shift)"),
    spec("exposure_utc_offset_s", Default::F64(0.0), "s", "local time minus UTC for exposure_shift_start (e.g. -18000 for UTC-5; within +-14 h)"),
    spec("exposure_max_interval_s", Default::F64(60.0), "s", "longest interval between two evaluations the daily exposure adds; a longer one (a /clock jump, a gap) adds nothing and WARNs (at least 2 evaluation periods)"),
    spec("exposure_caution_lower_m_per_s2", Default::F64(HGCZ_LOWER_8H_M_PER_S2), "m/s^2", "ISO 2631-1 Annex B health guidance caution zone (8 h), lower bound"),
    spec("exposure_caution_upper_m_per_s2", Default::F64(HGCZ_UPPER_8H_M_PER_S2), "m/s^2", "ISO 2631-1 Annex B health guidance caution zone (8 h), upper bound"),
    spec("stdout_format", Default::Str("none"), "", "per-evaluation output on stdout: none, text (one readable line) or json (every published message); --demo defaults to text"),
    spec("demo_profile", Default::Str(""), "", "--demo: speed/load profile CSV (time_s, speed_m_per_s, load_fraction); empty: config/demo_profile.csv"),
    spec("demo_duration_s", Default::F64(0.0), "s", "--demo: play the profile in this long (time-scaled); 0: in real time"),
    spec("demo_rate_hz", Default::F64(10.0), "Hz", "--demo: rate of the speed messages the node feeds itself"),
    spec("demo_loop", Default::Bool(true), "", "--demo: start the profile again when it ends"),
];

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
    /// Stdout output.
    pub stdout_format: StdoutFormat,
    /// Demo feed settings (used with `--demo`).
    pub demo: DemoSettings,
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
            stdout_format: stdout_format(&v)?,
            demo: demo_settings(&v)?,
            values: v.map,
        })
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
    let named = [
        ("speed_topic", &t.speed),
        ("load_topic", &t.load),
        ("comfort_topic", &t.comfort),
        ("rms_topic", &t.rms),
        ("modes_topic", &t.modes),
        ("diagnostics_topic", &t.diagnostics),
        ("advice_topic", &t.advice),
        ("exposure_topic", &t.exposure),
    ];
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
    })
}

/// Most speeds one advice sweep may hold (each is one evaluation at every load change).
const MAX_ADVICE_SPEEDS: f64 = 1000.0;
/// Highest wheel harmonic the resonance warning may check.
const MAX_HARMONICS: i64 = 20;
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
    let k = v.integer(name)?;
    match usize::try_from(k) {
        Ok(n) if (1..=MAX_HARMONICS).contains(&k) => Ok(n),
        _ => Err(invalid(
            name,
            v.get(name),
            &format!("must be 1 to {MAX_HARMONICS}"),
        )),
    }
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

/// A parameter value as a user would write it.
pub fn show(value: &ParameterValue) -> String {
    match value {
        ParameterValue::NotSet => "(not set)".into(),
        ParameterValue::Boolean(b) => b.to_string(),
        ParameterValue::Integer(i) => i.to_string(),
        ParameterValue::Double(x) => format!("{x:?}"),
        ParameterValue::String(s) => format!("{s:?}"),
        other => format!("{other:?}"),
    }
}

impl Values {
    fn new(given: &BTreeMap<String, ParameterValue>, demo: bool) -> Result<Values, SettingsError> {
        if let Some((name, value)) = given.iter().find(|(n, _)| spec_of(n).is_none()) {
            return Err(SettingsError::Unknown {
                name: name.clone(),
                value: show(value),
                known: PARAMETERS
                    .iter()
                    .map(|p| p.name)
                    .collect::<Vec<_>>()
                    .join(", "),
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
        map.extend(given.iter().map(|(k, v)| (k.clone(), v.clone())));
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

fn spec_of(name: &str) -> Option<&'static ParamSpec> {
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

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(args: &[&str], demo: bool) -> Result<NodeSettings, SettingsError> {
        let a = RosArgs::parse(args.iter().copied(), DEFAULT_NODE_NAME).expect("args parse");
        NodeSettings::from_args(&a, demo)
    }

    fn ok(args: &[&str]) -> NodeSettings {
        parse(args, false).unwrap_or_else(|e| panic!("{e}"))
    }

    struct TempFile(PathBuf);
    impl TempFile {
        fn new(tag: &str, text: &str) -> TempFile {
            let path = std::env::temp_dir().join(format!(
                "metro_ride_settings_{tag}_{}.yaml",
                std::process::id()
            ));
            std::fs::write(&path, text).expect("write temp file");
            TempFile(path)
        }
        fn path(&self) -> &str {
            self.0.to_str().expect("utf-8 temp path")
        }
    }
    impl Drop for TempFile {
        fn drop(&mut self) {
            let _ = std::fs::remove_file(&self.0);
        }
    }

    #[test]
    fn defaults() {
        let s = ok(&[]);
        assert_eq!(s.fully_qualified_name(), "/metro_ride");
        assert_eq!(s.topics.speed, "/train/speed");
        assert_eq!(s.topics.load, "/train/load");
        assert_eq!(s.topics.clock, "/clock");
        assert_eq!(s.topics.comfort, "/ride/comfort");
        assert_eq!(s.topics.rms, "/ride/rms");
        assert_eq!(s.topics.modes, "/ride/modes");
        assert_eq!(s.topics.diagnostics, "/diagnostics");
        assert_eq!(s.topics.advice, "/ride/advice");
        assert_eq!(s.topics.exposure, "/ride/exposure");
        // The advice defaults are the library's (30-80 km/h every 0.5 km/h, ...).
        assert_eq!(s.advice, AdviceSettings::default());
        assert_eq!(s.exposure.limits, ExposureLimits::default());
        assert_eq!(
            s.exposure.schedule,
            ShiftSchedule::parse("04:00", 0.0).expect("04:00")
        );
        assert_eq!(s.timing.period, Duration::from_secs(1));
        assert_eq!(s.timing.min_interval, Duration::from_millis(100));
        assert_eq!(s.timing.stale_timeout, Duration::from_secs(3));
        assert_eq!(s.config_path, None);
        assert_eq!(s.initial_load_fraction, 1.0);
        assert!(!s.use_sim_time);
        assert_eq!(s.stdout_format, StdoutFormat::None);
        assert_eq!(s.demo.duration, None);
        assert!(s.demo.repeat);
        assert_eq!(s.values.len(), PARAMETERS.len());
        assert_eq!(
            parse(&[], true).map(|s| s.stdout_format).ok(),
            Some(StdoutFormat::Text)
        );
    }

    #[test]
    fn command_line_parameters() {
        let s = ok(&[
            "--ros-args",
            "-p",
            "evaluation_rate_hz:=2.0",
            "-p",
            "max_evaluation_rate_hz:=50",
            "-p",
            "stale_timeout_s:=2",
            "-p",
            "speed_topic:=/sim/speed",
            "-p",
            "use_sim_time:=true",
            "-p",
            "stdout_format:=json",
            "-p",
            "demo_duration_s:=4.5",
        ]);
        assert_eq!(s.timing.period, Duration::from_millis(500));
        assert_eq!(s.timing.min_interval, Duration::from_millis(20));
        assert_eq!(s.timing.stale_timeout, Duration::from_secs(2));
        assert_eq!(s.topics.speed, "/sim/speed");
        assert!(s.use_sim_time);
        assert_eq!(s.stdout_format, StdoutFormat::Json);
        assert_eq!(s.demo.duration, Some(Duration::from_secs_f64(4.5)));
        assert_eq!(
            s.values.get("evaluation_rate_hz"),
            Some(&ParameterValue::Double(2.0))
        );
        // An explicit stdout_format beats the --demo default.
        let d = parse(&["--ros-args", "-p", "stdout_format:=none"], true).expect("ok");
        assert_eq!(d.stdout_format, StdoutFormat::None);
    }

    #[test]
    fn params_file_both_layouts() {
        let wildcard = TempFile::new(
            "wild",
            "/**:\n  ros__parameters:\n    load_topic: /car/load\n    evaluation_rate_hz: 4.0\n",
        );
        let s = ok(&["--ros-args", "--params-file", wildcard.path()]);
        assert_eq!(s.topics.load, "/car/load");
        assert_eq!(s.timing.period, Duration::from_millis(250));
        let named = TempFile::new(
            "named",
            "/metro_ride:\n  ros__parameters:\n    comfort_topic: comfort\n    frame_id: cab\n",
        );
        let s = ok(&["--ros-args", "--params-file", named.path()]);
        assert_eq!(s.topics.comfort, "/comfort");
        assert_eq!(s.frame_id, "cab");
        // -p beats the file.
        let s = ok(&[
            "--ros-args",
            "--params-file",
            named.path(),
            "-p",
            "frame_id:=floor",
        ]);
        assert_eq!(s.frame_id, "floor");
        // A file keyed to another node name does not apply to a renamed node.
        let s = ok(&[
            "--ros-args",
            "--params-file",
            named.path(),
            "-r",
            "__node:=other",
        ]);
        assert_eq!(s.frame_id, "operator_floor");
        assert_eq!(s.fully_qualified_name(), "/other");
    }

    #[test]
    fn remaps_reach_the_topics() {
        let s = ok(&[
            "--ros-args",
            "-r",
            "__ns:=/car7",
            "-r",
            "__node:=ride",
            "-r",
            "/train/speed:=/odom/speed",
            "-r",
            "/ride/comfort:=comfort",
            "-r",
            "/clock:=/sim/clock",
            "-p",
            "rms_topic:=~/rms",
            "-p",
            "modes_topic:=modes",
        ]);
        assert_eq!(s.fully_qualified_name(), "/car7/ride");
        assert_eq!(s.topics.speed, "/odom/speed");
        assert_eq!(s.topics.load, "/train/load");
        assert_eq!(s.topics.comfort, "/car7/comfort");
        assert_eq!(s.topics.rms, "/car7/ride/rms");
        assert_eq!(s.topics.modes, "/car7/modes");
        assert_eq!(s.topics.clock, "/sim/clock");
        let s = ok(&[
            "--ros-args",
            "-r",
            "/ride/advice:=/car7/advice",
            "-p",
            "exposure_topic:=exposure",
        ]);
        assert_eq!(s.topics.advice, "/car7/advice");
        assert_eq!(s.topics.exposure, "/exposure");
    }

    #[test]
    fn advice_and_exposure_parameters() {
        let s = ok(&[
            "--ros-args",
            "-p",
            "advice_min_speed_m_per_s:=5",
            "-p",
            "advice_max_speed_m_per_s:=20.0",
            "-p",
            "advice_step_m_per_s:=0.25",
            "-p",
            "resonance_harmonics:=3",
            "-p",
            "resonance_margin:=0.08",
            "-p",
            "exposure_shift_start:=06:30",
            "-p",
            "exposure_utc_offset_s:=-18000",
        ]);
        assert_eq!((s.advice.from_m_per_s, s.advice.to_m_per_s), (5.0, 20.0));
        assert_eq!((s.advice.step_m_per_s, s.advice.harmonics), (0.25, 3));
        assert_eq!(s.advice.resonance_margin, 0.08);
        assert_eq!(s.advice.speeds().len(), 61);
        assert_eq!(s.exposure.schedule.start_s_of_day, 6.5 * 3600.0);
        assert_eq!(s.exposure.schedule.utc_offset_s, -18000.0);
        // The model's speed limit bounds the range.
        assert!(s.check_against_model(25.0).is_ok());
        let e = s.check_against_model(18.0).expect_err("20 > 18");
        let msg = e.to_string();
        assert!(
            msg.contains("`advice_max_speed_m_per_s` = 20.0") && msg.contains("18"),
            "{msg}"
        );
    }

    #[test]
    fn bad_values_name_the_parameter_and_value() {
        let cases: [(&str, &str); 28] = [
            ("evaluation_rate_hz:=0.0", "0.0"),
            ("evaluation_rate_hz:=-1.0", "-1.0"),
            ("evaluation_rate_hz:=.nan", "NaN"),
            ("evaluation_rate_hz:=5000.0", "5000.0"),
            ("evaluation_rate_hz:=fast", "\"fast\""),
            ("max_evaluation_rate_hz:=0.5", "0.5"),
            ("stale_timeout_s:=0", "0"),
            ("speed_change_threshold_m_per_s:=-0.1", "-0.1"),
            ("initial_load_fraction:=-1", "-1"),
            ("use_sim_time:=1", "1"),
            ("stdout_format:=xml", "\"xml\""),
            ("speed_topic:=bad name", "\"bad name\""),
            ("load_topic:=/a//b", "\"/a//b\""),
            ("demo_rate_hz:=0.0", "0.0"),
            ("advice_min_speed_m_per_s:=0.0", "0.0"),
            ("advice_max_speed_m_per_s:=5.0", "5.0"),
            ("advice_step_m_per_s:=-0.5", "-0.5"),
            ("advice_step_m_per_s:=0.001", "0.001"),
            ("advice_band_tolerance:=-0.1", "-0.1"),
            ("resonance_margin:=1.5", "1.5"),
            ("resonance_harmonics:=0", "0"),
            ("resonance_harmonics:=2.0", "2.0"),
            ("exposure_shift_start:=25:00", "\"25:00\""),
            ("exposure_shift_start:=6h", "\"6h\""),
            ("exposure_utc_offset_s:=90000", "90000"),
            ("exposure_caution_lower_m_per_s2:=0", "0"),
            ("exposure_caution_upper_m_per_s2:=0.3", "0.3"),
            ("advice_topic:=bad name", "\"bad name\""),
        ];
        for (arg, value) in cases {
            let name = arg.split(":=").next().unwrap_or_default();
            match parse(&["--ros-args", "-p", arg], false) {
                Err(e @ (SettingsError::Invalid { .. } | SettingsError::Type { .. })) => {
                    let msg = e.to_string();
                    assert!(msg.contains(&format!("`{name}`")), "{arg}: {msg}");
                    assert!(msg.contains(value), "{arg}: {msg}");
                }
                other => panic!("{arg}: {other:?}"),
            }
        }
    }

    #[test]
    fn unknown_parameters_are_refused() {
        match parse(&["--ros-args", "-p", "evaluaton_rate_hz:=2.0"], false) {
            Err(e @ SettingsError::Unknown { .. }) => {
                let msg = e.to_string();
                assert!(msg.contains("`evaluaton_rate_hz`") && msg.contains("evaluation_rate_hz"));
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn config_node_yaml_holds_every_default() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/config/node.yaml");
        let a = RosArgs::parse(["--ros-args", "--params-file", path], DEFAULT_NODE_NAME)
            .unwrap_or_else(|e| panic!("{e}"));
        let given = a.parameters(DEFAULT_NAMESPACE);
        for p in PARAMETERS {
            if p.name == "stdout_format" {
                // Left unset so that --demo defaults to text.
                assert_eq!(given.get(p.name), None);
                continue;
            }
            assert_eq!(given.get(p.name), Some(&p.default.to_value()), "{}", p.name);
        }
        assert_eq!(given.len(), PARAMETERS.len() - 1);
        let demo = NodeSettings::from_args(&a, true).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(demo.stdout_format, StdoutFormat::Text);
    }

    #[test]
    fn help_lists_every_parameter() {
        let help = parameter_help();
        for p in PARAMETERS {
            assert!(help.contains(p.name), "{}", p.name);
        }
    }
}
