//! The ROS 2 node: setup (model, DDS participant, endpoints, parameters, `/rosout`) and the
//! async select loop.
//!
//! How it fits: [`crate::dds::startup`] turns the command line into [`NodeSettings`] and a
//! [`Discovery`], then awaits [`run`] inside a tokio runtime. `run` builds the
//! [`Evaluator`] (and evaluates the initial point once, so a bad model fails at start-up),
//! creates the participant, the node and its endpoints with the QoS of [`crate::node_config::qos`], and
//! loops: on every wake-up it drains each input subscription completely into the
//! [`Engine`] (every sample is validated; the latest valid value wins, so a 1 kHz feed never
//! queues), then lets the engine evaluate and publish through its [`Fanout`] of [`Outputs`]
//! (DDS, the terminal, and any extra sink such as a recorder). SIGINT/SIGTERM end the loop; the
//! outputs are finished and every DDS entity is dropped before `run` returns.
//!
//! Nothing an input can reach panics: bad values are rejected by the engine's input state,
//! undecodable samples are logged (throttled), and evaluation or publish failures become ERROR
//! diagnostics.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use futures::{pin_mut, Stream, StreamExt};
use ros2_client::builtin_interfaces::Time;
use ros2_client::dds::rustdds::{dds::CreateError, Topic, TopicKind};
use ros2_client::log::Log;
use ros2_client::{
    Context, MessageInfo, Name, Node, NodeName, NodeOptions, Publisher, QosProfile, Subscription,
};
use serde::Serialize;

use crate::evaluate::{EvaluateError, Evaluator, OperatingPoint};
use crate::params::{Config, ConfigError};
use crate::shutdown::{Shutdown, StopSignal};

use crate::dds::demo::{synthetic_imu, DemoError, Player, Profile, DEMO_IMU_RATE_HZ};
use crate::dds::discovery::Discovery;
use crate::dds::parameters::{self, ParameterServices};
use crate::dds::{type_description, type_hash};
use crate::engine::input::InputKind;
use crate::engine::logging::{site, NodeLog};
use crate::engine::outputs::{Fanout, Message, OutputError, Outputs, Record};
use crate::engine::synthetic_imu::imu_message;
use crate::engine::Engine;
use crate::msg::{
    dds_type_name, message_type_name, Clock, DiagnosticArray, Float64, Imu, RideAdvice,
    RideComfort, RideComfortEn12299, RideExposure, RideMeasured, RideModes, RideRms, RideTyres,
    RosMessage,
};
use crate::node_config::qos;
use crate::node_config::security::suspect_files;
use crate::node_config::settings::NodeSettings;
use crate::response::ImuSite;
use crate::synthetic::Record as SynthRecord;

/// Errors that stop the node at start-up.
#[derive(Debug, thiserror::Error)]
pub enum NodeError {
    /// The `--ros-args` part of the command line.
    #[error(transparent)]
    Args(#[from] crate::node_config::args::ArgsError),
    /// The node's own arguments.
    #[error("{0}")]
    Usage(String),
    /// The SROS2 settings or enclave files.
    #[error("{0}")]
    Security(String),
    /// A parameter.
    #[error(transparent)]
    Settings(#[from] crate::node_config::settings::SettingsError),
    /// A discovery environment variable.
    #[error(transparent)]
    Discovery(#[from] crate::dds::discovery::DiscoveryError),
    /// The model configuration file.
    #[error("model configuration: {0}")]
    Config(#[from] ConfigError),
    /// An initial operating point parameter outside the configured limits.
    #[error("parameter `{param}`: {source}")]
    Initial {
        /// The parameter.
        param: &'static str,
        /// The check that failed.
        source: EvaluateError,
    },
    /// The model cannot be evaluated.
    #[error("model: {0}")]
    Evaluate(#[from] EvaluateError),
    /// The demo profile.
    #[error(transparent)]
    Demo(#[from] DemoError),
    /// A part of the engine refused its settings.
    #[error(transparent)]
    Engine(#[from] crate::engine::EngineError),
    /// The exposure limits.
    #[error("exposure: {0}")]
    Exposure(#[from] crate::exposure::ExposureError),
    /// The `--record` bag cannot be created.
    #[error("--record: {0}")]
    Record(crate::bag::BagError),
    /// The fleet link's settings (`fleet.line`, `fleet.car_id`, the Zenoh configuration).
    #[error(transparent)]
    Fleet(#[from] crate::fleet::car::LinkError),
    /// DDS or ros2-client set-up.
    #[error("DDS set-up ({what}): {reason}")]
    Dds {
        /// What was being created.
        what: String,
        /// The library's message.
        reason: String,
    },
    /// Signal handlers or the async runtime.
    #[error("{what}: {source}")]
    Io {
        /// What was being set up.
        what: &'static str,
        /// The error.
        source: std::io::Error,
    },
}

fn dds_error(what: impl Into<String>, e: impl std::fmt::Display) -> NodeError {
    NodeError::Dds {
        what: what.into(),
        reason: e.to_string(),
    }
}

/// Options that are not ROS parameters (the node's own command-line flags, the SROS2 enclave).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct RunOptions {
    /// Feed the bundled (or `demo_profile`) speed/load profile to the input topics.
    pub demo: bool,
    /// The SROS2 enclave directory the participant is secured with (DDS Security), if any.
    pub enclave: Option<PathBuf>,
}

/// Runs the node until SIGINT or SIGTERM. `extra` sinks get every input and output too.
pub async fn run(
    settings: NodeSettings,
    discovery: Discovery,
    options: RunOptions,
    extra: Vec<Box<dyn Outputs>>,
) -> Result<(), NodeError> {
    let mut shutdown = Shutdown::install().map_err(|source| NodeError::Io {
        what: "cannot install the SIGINT/SIGTERM handlers",
        source,
    })?;
    let mut log = NodeLog::new(&settings.node_name);
    // The demo profile is read first: a bad one fails before the model is built.
    let player = options.demo.then(|| demo_player(&settings)).transpose()?;
    let (evaluator, initial) = build_evaluator(&settings, &log)?;
    let imu = player
        .as_ref()
        .map(|p| synthetic_imu(p, evaluator.config()).map_err(|e| e.to_string()));
    let context = context(&discovery, options.enclave.as_deref())?;
    let mut node = create_node(&context, &settings)?;
    log.attach(rosout_publisher(&context, &mut node)?);
    let mut demo = player
        .map(|player| DemoSide::new(&discovery, &settings, player, imu))
        .transpose()?;
    let feed = demo.as_mut().and_then(|d| d.feed.take());
    let io = Io::new(&mut node, &settings, feed)?;
    let outputs = fanout(&context, &mut node, &settings, extra)?;
    let parameters =
        ParameterServices::new(&mut node).map_err(|e| dds_error("parameter services", e))?;
    type_description::spawn(&mut node).map_err(|e| dds_error("~/get_type_description", e))?;
    let demo_text = io.demo.as_ref().map(|d| d.describe(&settings));
    let mut engine = Engine::new(settings, evaluator, initial, log, outputs)?;
    let network = match &options.enclave {
        Some(dir) => format!(
            "{}; DDS Security with {}",
            discovery.describe(),
            dir.display()
        ),
        None => discovery.describe(),
    };
    engine.log_start(&network, demo_text);
    let services = Services {
        node: &node,
        parameters: &parameters,
    };
    let signal = main_loop(&mut engine, io, &services, &mut shutdown).await;
    engine.finish(signal);
    drop(engine);
    drop(parameters);
    drop(node);
    drop(context);
    drop(demo);
    Ok(())
}

/// The `--demo` publisher side: its own participant and node (`<name>_demo`), so the feed
/// crosses the DDS wire like any external publisher (RustDDS does not deliver between the
/// endpoints of one participant).
struct DemoSide {
    feed: Option<DemoFeed>,
    _node: Node,
    _context: Context,
}

impl DemoSide {
    fn new(
        discovery: &Discovery,
        s: &NodeSettings,
        player: Player,
        imu: Option<Result<SynthRecord, String>>,
    ) -> Result<DemoSide, NodeError> {
        let context = context(discovery, None)?;
        let base = format!("{}_demo", s.node_name);
        let name = NodeName::new(&s.namespace, &base)
            .map_err(|e| dds_error(format!("demo node name {base}"), e))?;
        let options = NodeOptions::new()
            .enable_rosout(false)
            .start_parameter_services(false);
        let mut node = context
            .new_node(name, options)
            .map_err(|e| dds_error("demo node", e))?;
        let feed = DemoFeed::new(&mut node, s, player, imu)?;
        Ok(DemoSide {
            feed: Some(feed),
            _node: node,
            _context: context,
        })
    }
}

// ------------------------------------------------------------------------------ set-up

/// The evaluator of the configured model, checked and evaluated once at the initial point.
fn build_evaluator(
    s: &NodeSettings,
    log: &NodeLog,
) -> Result<(Evaluator, OperatingPoint), NodeError> {
    let config = match &s.config_path {
        Some(path) => Config::load(path)?,
        None => Config::mr73(),
    };
    s.check_against_model(config.operation.max_speed_m_per_s)?;
    let mut evaluator = Evaluator::new(config)?;
    let initial = OperatingPoint {
        speed_m_per_s: s.initial_speed_m_per_s,
        load_fraction: s.initial_load_fraction,
    };
    evaluator
        .check(initial)
        .map_err(|source| NodeError::Initial {
            param: match source {
                EvaluateError::Speed { .. } => "initial_speed_m_per_s",
                _ => "initial_load_fraction",
            },
            source,
        })?;
    let t0 = Instant::now();
    evaluator.evaluate(initial)?;
    let model = s
        .config_path
        .as_ref()
        .map_or("built-in MR-73 configuration".to_string(), |p| {
            p.display().to_string()
        });
    log.info(
        site!(),
        Time::now(),
        &format!(
            "model: {model}; modal decomposition at load {:.2} and first evaluation took {:.0} ms",
            initial.load_fraction,
            t0.elapsed().as_secs_f64() * 1e3
        ),
    );
    Ok((evaluator, initial))
}

fn demo_player(s: &NodeSettings) -> Result<Player, NodeError> {
    let profile = match &s.demo.profile {
        Some(path) => Profile::load(path)?,
        None => Profile::bundled()?,
    };
    Ok(Player::new(profile, s.demo.duration, s.demo.repeat))
}

/// How much of a DDS Security refusal the start-up error keeps (RustDDS appends hex dumps).
const SECURITY_REASON_CHARS: usize = 200;

fn context(d: &Discovery, enclave: Option<&Path>) -> Result<Context, NodeError> {
    let participant = d.participant(enclave).map_err(|e| match enclave {
        // DDS Security's messages can span lines; the start-up error is one line.
        Some(dir) => {
            let reason = e
                .to_string()
                .split_whitespace()
                .collect::<Vec<_>>()
                .join(" ");
            NodeError::Security(format!(
                "DDS Security refused the enclave {} (check {}): {}",
                dir.display(),
                suspect_files(&reason),
                reason
                    .chars()
                    .take(SECURITY_REASON_CHARS)
                    .collect::<String>()
            ))
        }
        None => dds_error("domain participant", e),
    })?;
    type_hash::announce_library_endpoints(&participant).map_err(|e| dds_error("type hashes", e))?;
    Context::from_domain_participant(participant).map_err(|e| dds_error("ROS context", e))
}

/// The node, with its parameters declared: ros2-client keeps them for `/parameter_events`,
/// while the node's own services ([`ParameterServices`]) answer and check every request. Its
/// `/rosout` writer is [`rosout_publisher`], not ros2-client's: that one has no resource limit.
/// No spinner runs: its only use here would be a `/clock` reader of the wrong type
/// (`builtin_interfaces/msg/Time`) that it creates whatever `use_sim_time` says; the node's
/// own `/clock` subscription exists only with `use_sim_time`.
fn create_node(context: &Context, s: &NodeSettings) -> Result<Node, NodeError> {
    let name = NodeName::new(&s.namespace, &s.node_name)
        .map_err(|e| dds_error(format!("node name {}", s.fully_qualified_name()), e))?;
    let mut options = NodeOptions::new()
        .enable_rosout(false)
        .start_parameter_services(false);
    for (k, v) in &s.values {
        options = options.declare_parameter(k, v.clone());
    }
    context
        .new_node(name, options)
        .map_err(|e| dds_error("node", e))
}

fn topic<T: RosMessage>(
    node: &mut Node,
    name: &str,
    qos: &QosProfile,
) -> Result<ros2_client::dds::rustdds::Topic, NodeError> {
    let parsed = Name::parse(name).map_err(|e| dds_error(format!("topic {name}"), e))?;
    let t = node
        .create_topic(&parsed, message_type_name::<T>(), qos)
        .map_err(|e| dds_error(format!("topic {name}"), e))?;
    type_hash::with_type_hash(&t, T::TYPE_HASH).map_err(|e| dds_error(format!("topic {name}"), e))
}

fn publisher<T: RosMessage + Serialize>(
    node: &mut Node,
    name: &str,
    qos: QosProfile,
) -> Result<Publisher<T>, NodeError> {
    let t = topic::<T>(node, name, &qos)?;
    node.create_publisher(&t, Some(qos))
        .map_err(|e| dds_error(format!("publisher {name}"), e))
}

/// A transient-local publisher, on a topic whose QoS carries the resource limit that bounds
/// the writer's history ([`qos::durable_topic`]).
fn durable_publisher<T: RosMessage + Serialize>(
    context: &Context,
    node: &mut Node,
    s: &NodeSettings,
    name: &str,
    qos: QosProfile,
) -> Result<Publisher<T>, NodeError> {
    let parsed = Name::parse(name).map_err(|e| dds_error(format!("topic {name}"), e))?;
    let node_name = NodeName::new(&s.namespace, &s.node_name)
        .map_err(|e| dds_error(format!("node name {}", s.fully_qualified_name()), e))?;
    let t = durable_topic(
        context,
        parsed.to_dds_name("rt", &node_name, ""),
        dds_type_name::<T>(),
        &qos,
    )
    .and_then(|t| type_hash::with_type_hash(&t, T::TYPE_HASH))
    .map_err(|e| dds_error(format!("topic {name}"), e))?;
    node.create_publisher(&t, Some(qos))
        .map_err(|e| dds_error(format!("publisher {name}"), e))
}

/// The node's `/rosout` publisher (`rcl_interfaces/msg/Log`).
fn rosout_publisher(context: &Context, node: &mut Node) -> Result<Publisher<Log>, NodeError> {
    let qos = qos::rosout();
    let t = durable_topic(
        context,
        ROSOUT_DDS_TOPIC.to_owned(),
        ROSOUT_DDS_TYPE.to_owned(),
        &qos,
    )
    .and_then(|t| type_hash::with_type_hash(&t, Log::TYPE_HASH))
    .map_err(|e| dds_error("topic /rosout", e))?;
    node.create_publisher(&t, Some(qos))
        .map_err(|e| dds_error("publisher /rosout", e))
}

/// `/rosout` and its type as DDS names.
const ROSOUT_DDS_TOPIC: &str = "rt/rosout";
const ROSOUT_DDS_TYPE: &str = "rcl_interfaces::msg::dds_::Log_";

fn durable_topic(
    context: &Context,
    dds_name: String,
    dds_type: String,
    qos: &QosProfile,
) -> Result<Topic, CreateError> {
    context.domain_participant().create_topic(
        dds_name,
        dds_type,
        &qos::durable_topic(qos),
        TopicKind::NoKey,
    )
}

fn subscription<T: RosMessage + 'static>(
    node: &mut Node,
    name: &str,
    qos: QosProfile,
) -> Result<Subscription<T>, NodeError> {
    let t = topic::<T>(node, name, &qos)?;
    node.create_subscription(&t, Some(qos))
        .map_err(|e| dds_error(format!("subscription {name}"), e))
}

/// The DDS sink, then the terminal, then the extra sinks.
fn fanout(
    context: &Context,
    node: &mut Node,
    s: &NodeSettings,
    extra: Vec<Box<dyn Outputs>>,
) -> Result<Fanout, NodeError> {
    let mut f = Fanout::new();
    f.push(Box::new(DdsOutputs::new(context, node, s)?));
    f.push(Box::new(crate::engine::console::Console::stdout(
        s.stdout_format,
    )));
    for sink in extra {
        f.push(sink);
    }
    Ok(f)
}

// ------------------------------------------------------------------------------ DDS sink

/// Publishes the node's outputs to DDS.
struct DdsOutputs {
    comfort: Publisher<RideComfort>,
    rms: Publisher<RideRms>,
    advice: Publisher<RideAdvice>,
    exposure: Publisher<RideExposure>,
    modes: Publisher<RideModes>,
    diagnostics: Publisher<DiagnosticArray>,
    measured: Publisher<RideMeasured>,
    en12299: Publisher<RideComfortEn12299>,
    tyres: Publisher<RideTyres>,
}

impl DdsOutputs {
    fn new(context: &Context, node: &mut Node, s: &NodeSettings) -> Result<DdsOutputs, NodeError> {
        let t = &s.topics;
        Ok(DdsOutputs {
            comfort: publisher(node, &t.comfort, qos::output())?,
            rms: publisher(node, &t.rms, qos::output())?,
            advice: publisher(node, &t.advice, qos::output())?,
            exposure: publisher(node, &t.exposure, qos::output())?,
            modes: durable_publisher(context, node, s, &t.modes, qos::latched())?,
            diagnostics: publisher(node, &t.diagnostics, qos::output())?,
            measured: publisher(node, &t.measured, qos::output())?,
            en12299: publisher(node, &t.en12299, qos::output())?,
            tyres: publisher(node, &t.tyres, qos::output())?,
        })
    }
}

fn send<M: Serialize + Clone>(p: &Publisher<M>, topic: &str, m: &M) -> Result<(), OutputError> {
    p.publish(m.clone())
        .map_err(|e| OutputError::new("dds", format!("{topic}: {e}")))
}

impl Outputs for DdsOutputs {
    fn name(&self) -> &str {
        "dds"
    }

    fn published(&mut self, r: &Record<'_>) -> Result<(), OutputError> {
        match r.message {
            Message::Comfort(m) => send(&self.comfort, r.topic, m),
            Message::Rms(m) => send(&self.rms, r.topic, m),
            Message::Advice(m) => send(&self.advice, r.topic, m),
            Message::Exposure(m) => send(&self.exposure, r.topic, m),
            Message::Modes(m) => send(&self.modes, r.topic, m),
            Message::Diagnostics(m) => send(&self.diagnostics, r.topic, m),
            Message::Measured(m) => send(&self.measured, r.topic, m),
            Message::En12299(m) => send(&self.en12299, r.topic, m),
            Message::Tyres(m) => send(&self.tyres, r.topic, m),
            Message::Speed(_) | Message::Load(_) | Message::Clock(_) | Message::Imu(_) => Ok(()),
        }
    }
}

// ------------------------------------------------------------------------------ inputs

/// The `--demo` feed: publishers on the node's own input topics.
struct DemoFeed {
    player: Player,
    speed: Publisher<Float64>,
    load: Publisher<Float64>,
    started: Instant,
    last_load: Option<(f64, Instant)>,
    interval: tokio::time::Interval,
    ended: bool,
    /// The synthetic IMU, or why there is none.
    imu: Result<ImuFeed, String>,
}

/// The demo's synthetic IMU publisher: the record's samples as their wall time comes.
struct ImuFeed {
    record: SynthRecord,
    publisher: Publisher<Imu>,
    /// Samples published since the start (loops included).
    sent: u64,
    /// Wall-clock time of sample 0 (ns since the epoch), the stamps' origin.
    start_ns: u64,
    repeat: bool,
}

/// Most IMU samples one wake-up publishes: a stalled loop skips ahead instead of bursting.
const MAX_IMU_BURST: u64 = 1000;

impl ImuFeed {
    /// Publishes every sample due at `elapsed` since the start.
    fn publish_due(&mut self, elapsed: Duration) -> Result<(), String> {
        let total = self.record.len() as u64;
        if total == 0 {
            return Ok(());
        }
        let rate = self.record.rate_hz;
        let mut due = (elapsed.as_secs_f64() * rate).floor() as u64 + 1;
        if !self.repeat {
            due = due.min(total);
        }
        self.sent = self.sent.max(due.saturating_sub(MAX_IMU_BURST));
        while self.sent < due {
            let i = (self.sent % total) as usize;
            let stamp = self.start_ns + (self.sent as f64 * 1e9 / rate).round() as u64;
            self.publisher
                .publish(imu_message(&self.record, i, stamp))
                .map_err(|e| format!("demo imu: {e}"))?;
            self.sent += 1;
        }
        Ok(())
    }
}

/// How often the demo republishes an unchanged load.
const DEMO_LOAD_REPEAT: Duration = Duration::from_secs(1);

impl DemoFeed {
    fn new(
        node: &mut Node,
        s: &NodeSettings,
        player: Player,
        imu: Option<Result<SynthRecord, String>>,
    ) -> Result<DemoFeed, NodeError> {
        let period = Duration::from_secs_f64(1.0 / s.demo.rate_hz);
        let start_ns = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos() as u64);
        let imu = match imu {
            Some(Ok(record)) => Ok(ImuFeed {
                record,
                publisher: publisher(node, &s.topics.imu, qos::imu_feed())?,
                sent: 0,
                start_ns,
                repeat: s.demo.repeat,
            }),
            Some(Err(why)) => Err(why),
            None => Err("not made".to_string()),
        };
        let mut interval = tokio::time::interval(period);
        interval.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);
        Ok(DemoFeed {
            player,
            speed: publisher(node, &s.topics.speed, qos::demo_feed())?,
            load: publisher(node, &s.topics.load, qos::demo_feed())?,
            started: Instant::now(),
            last_load: None,
            interval,
            ended: false,
            imu,
        })
    }

    /// One line for the start-up log.
    fn describe(&self, s: &NodeSettings) -> String {
        let imu = match &self.imu {
            Ok(_) => {
                format!(
                    "; the synthetic measured IMU to {} at {DEMO_IMU_RATE_HZ} Hz",
                    s.topics.imu
                )
            }
            Err(why) => format!("; no synthetic IMU: {why}"),
        };
        format!(
            "demo: feeding a {:.0} s speed/load profile (x{:.2} speed-up{}) to {} and {} at {} Hz{imu}",
            self.player.profile().duration_s(),
            self.player.scale(),
            if s.demo.repeat { ", looping" } else { "" },
            s.topics.speed,
            s.topics.load,
            s.demo.rate_hz
        )
    }

    /// Publishes the profile at `now`; errors are returned as text for the log.
    fn feed(&mut self, now: Instant) -> Result<(), String> {
        let elapsed = now.saturating_duration_since(self.started);
        if let Ok(imu) = &mut self.imu {
            imu.publish_due(elapsed)?;
        }
        let Some((v, l)) = self.player.sample(elapsed) else {
            self.ended = true;
            return Ok(());
        };
        self.speed
            .publish(Float64 { data: v })
            .map_err(|e| format!("demo speed: {e}"))?;
        let due = self.last_load.is_none_or(|(last, at)| {
            !(last == l || (last.is_nan() && l.is_nan()))
                || now.saturating_duration_since(at) >= DEMO_LOAD_REPEAT
        });
        if due {
            self.last_load = Some((l, now));
            self.load
                .publish(Float64 { data: l })
                .map_err(|e| format!("demo load: {e}"))?;
        }
        Ok(())
    }
}

/// The node's subscriptions and the demo feed.
struct Io {
    speed: Subscription<Float64>,
    load: Subscription<Float64>,
    clock: Option<Subscription<Clock>>,
    /// The IMUs in [`ImuSite::ALL`]'s order: the floor's, then the bogies' (optional inputs).
    imus: [Subscription<Imu>; 3],
    demo: Option<DemoFeed>,
}

impl Io {
    fn new(node: &mut Node, s: &NodeSettings, demo: Option<DemoFeed>) -> Result<Io, NodeError> {
        let clock = s
            .use_sim_time
            .then(|| subscription::<Clock>(node, &s.topics.clock, qos::clock()))
            .transpose()?;
        let t = &s.topics;
        let imu = |topic: &String| subscription::<Imu>(node, topic, qos::imu_input());
        let [floor, front, rear] = [&t.imu, &t.bogie_front_imu, &t.bogie_rear_imu].map(imu);
        let imus = [floor?, front?, rear?];
        Ok(Io {
            speed: subscription(node, &t.speed, qos::input())?,
            load: subscription(node, &t.load, qos::input())?,
            clock,
            imus,
            demo,
        })
    }
}

/// The node's services, answered in the loop.
struct Services<'a> {
    node: &'a Node,
    parameters: &'a ParameterServices,
}

/// What woke the loop.
enum Event {
    Stop(StopSignal),
    Input(InputKind, ros2_client::ReadResult<(Float64, MessageInfo)>),
    Clock(ros2_client::ReadResult<(Clock, MessageInfo)>),
    /// Boxed: an Imu is ten times the size of the other events.
    Imu(ImuSite, Box<ros2_client::ReadResult<(Imu, MessageInfo)>>),
    Demo,
    Tick,
    Timer,
    Parameters(parameters::Request),
}

/// Most samples taken from one subscription in one wake-up (more than its queue holds).
const MAX_DRAIN: usize = 10 * qos::INPUT_DEPTH;

async fn next_or_pending<S: Stream + Unpin>(s: &mut Option<S>) -> Option<S::Item> {
    match s {
        Some(s) => s.next().await,
        None => std::future::pending().await,
    }
}

async fn demo_tick(demo: &mut Option<DemoFeed>) {
    match demo {
        Some(d) if !d.ended => {
            d.interval.tick().await;
        }
        _ => std::future::pending().await,
    }
}

/// Takes `first` and everything queued on `sub` (the latest valid value wins).
fn drain(
    engine: &mut Engine,
    kind: InputKind,
    first: ros2_client::ReadResult<(Float64, MessageInfo)>,
    sub: &Subscription<Float64>,
) {
    engine.on_sample(kind, first.map(|(m, _)| m), Instant::now());
    for _ in 0..MAX_DRAIN {
        match sub.take() {
            Ok(Some((m, _))) => engine.on_sample(kind, Ok(m), Instant::now()),
            Ok(None) => break,
            Err(e) => {
                engine.on_sample(kind, Err(e), Instant::now());
                break;
            }
        }
    }
}

/// Takes `first` and everything queued on `site`'s IMU subscription, in order (all count).
fn drain_imu(
    engine: &mut Engine,
    site: ImuSite,
    first: ros2_client::ReadResult<(Imu, MessageInfo)>,
    sub: &Subscription<Imu>,
) {
    engine.on_site_imu(site, first.map(|(m, _)| m), Instant::now());
    for _ in 0..2 * qos::IMU_DEPTH {
        match sub.take() {
            Ok(Some((m, _))) => engine.on_site_imu(site, Ok(m), Instant::now()),
            Ok(None) => break,
            Err(e) => {
                engine.on_site_imu(site, Err(e), Instant::now());
                break;
            }
        }
    }
}

fn feed_demo(engine: &mut Engine, demo: &mut Option<DemoFeed>) {
    let Some(d) = demo else { return };
    if let Err(e) = d.feed(Instant::now()) {
        engine.warn_throttled(site!(), &e);
    }
    if d.ended {
        engine.info(site!(), "demo: the profile ended (demo_loop is false)");
    }
}

async fn main_loop(
    engine: &mut Engine,
    mut io: Io,
    services: &Services<'_>,
    shutdown: &mut Shutdown,
) -> StopSignal {
    let mut parameter_requests = services.parameters.requests();
    let speed = io.speed.async_stream();
    let load = io.load.async_stream();
    let [floor, front, rear] = io.imus.each_ref().map(|s| s.async_stream());
    pin_mut!(speed, load, floor, front, rear);
    let mut clock = io.clock.as_ref().map(|c| Box::pin(c.async_stream()));
    let mut tick = tokio::time::interval(Duration::from_secs(1));
    loop {
        let wake = tokio::time::Instant::from_std(engine.next_wake());
        let event = tokio::select! {
            biased;
            s = shutdown.recv() => Event::Stop(s),
            Some(r) = speed.next() => Event::Input(InputKind::Speed, r),
            Some(r) = load.next() => Event::Input(InputKind::Load, r),
            Some(r) = next_or_pending(&mut clock) => Event::Clock(r),
            Some(r) = floor.next() => Event::Imu(ImuSite::Floor, Box::new(r)),
            Some(r) = front.next() => Event::Imu(ImuSite::BogieFront, Box::new(r)),
            Some(r) = rear.next() => Event::Imu(ImuSite::BogieRear, Box::new(r)),
            Some(r) = parameter_requests.next() => Event::Parameters(r),
            _ = demo_tick(&mut io.demo) => Event::Demo,
            _ = tick.tick() => Event::Tick,
            _ = tokio::time::sleep_until(wake) => Event::Timer,
        };
        match event {
            Event::Stop(s) => return s,
            Event::Input(kind, first) => {
                let sub = match kind {
                    InputKind::Speed => &io.speed,
                    InputKind::Load => &io.load,
                };
                drain(engine, kind, first, sub);
            }
            Event::Clock(r) => engine.on_clock(r.map(|(m, _)| m), Instant::now()),
            // ImuSite's declaration order is ALL's, the order of `imus`.
            Event::Imu(site, first) => drain_imu(engine, site, *first, &io.imus[site as usize]),
            Event::Demo => feed_demo(engine, &mut io.demo),
            Event::Tick => engine.tick_outputs(),
            Event::Timer => {}
            Event::Parameters(r) => services.parameters.answer(r, engine, services.node),
        }
        engine.step(Instant::now());
    }
}
