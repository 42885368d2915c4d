//! Replaying a bag through the node's decision logic: [`replay`], [`write_outputs`] and
//! [`check`] (`metro_ride replay`).
//!
//! How it fits: the inputs come from [`read_float64_topics`] (speed and load, log-time order)
//! and drive the node's own [`Engine`], the DDS-free core of `metro_ride_node`: each sample is
//! handed to [`Engine::on_sample`] at a synthetic [`Instant`] = origin + (log time − first log
//! time), and between two samples the replay fires the timer wake-ups the node would
//! ([`Engine::next_wake_after`]), so evaluations, advice, exposure, staleness and diagnostics
//! are the engine's decisions on the bag's clock. The engine runs on simulated time set to the
//! log time of each wake-up, so the stamps (header and log time) of the replayed messages are
//! the log times at which the decisions were taken, and the exposure accumulates on them. A
//! collecting sink keeps what the engine publishes. Every decision depends only on log times:
//! two replays of one bag give identical messages.
//!
//! `--check` ([`check`], in [`super::check`]) checks a bag's recorded outputs against the
//! model and the node's rules, message by message, for live recordings and replays alike.
//!
//! Diagnostics are the node's, without its wall-clock durations (`last_evaluation_ms`,
//! `last_advice_sweep_ms`); the node's log lines are not written.

use std::cell::RefCell;
use std::path::Path;
use std::rc::Rc;
use std::time::{Duration, Instant};

use ros2_client::builtin_interfaces::Time;

use super::read::{read_float64_topics, InputLog};
use super::record::{BagWriter, RecordSummary};
use super::BagError;
use crate::advice::AdviceError;
use crate::evaluate::{EvaluateError, Evaluator, OperatingPoint};
use crate::exposure::ExposureError;
use crate::ros::engine::Engine;
use crate::ros::input::InputKind;
use crate::ros::logging::NodeLog;
use crate::ros::msgs::{
    Clock, DiagnosticArray, Float64, Header, RideAdvice, RideComfort, RideExposure, RideModes,
    RideRms,
};
use crate::ros::outputs::{Fanout, Message, OutputError, Outputs, Record};
use crate::ros::qos;
use crate::ros::recorder::bag_qos;
use crate::ros::settings::NodeSettings;

pub use super::check::{check, CheckReport, Deviation};

/// How fast to replay.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Pace {
    /// No sleeping (default).
    AsFastAsPossible,
    /// Sleep so that log time advances `N` times faster than wall time.
    Speedup(f64),
}

/// The messages a replay produced, each with its log time (= its stamp), in order.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ReplayOutputs {
    /// `/ride/comfort`.
    pub comfort: Vec<(u64, RideComfort)>,
    /// `/ride/rms`.
    pub rms: Vec<(u64, RideRms)>,
    /// `/ride/advice`.
    pub advice: Vec<(u64, RideAdvice)>,
    /// `/ride/exposure`.
    pub exposure: Vec<(u64, RideExposure)>,
    /// `/ride/modes` (at start and after each model load change).
    pub modes: Vec<(u64, RideModes)>,
    /// `/diagnostics`.
    pub diagnostics: Vec<(u64, DiagnosticArray)>,
    /// Input messages offered.
    pub inputs: usize,
    /// Evaluations published (reused reports included).
    pub evaluations: u64,
    /// Model evaluations actually computed.
    pub computed: u64,
}

/// Errors of a replay or check.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    /// Reading or writing a bag.
    #[error(transparent)]
    Bag(#[from] BagError),
    /// The model.
    #[error("model: {0}")]
    Evaluate(#[from] EvaluateError),
    /// The exposure settings.
    #[error("exposure: {0}")]
    Exposure(#[from] ExposureError),
    /// The speed advice (in a check).
    #[error("speed advice: {0}")]
    Advice(#[from] AdviceError),
    /// Nothing to replay or check.
    #[error("{0}")]
    Empty(String),
}

fn stamp(ns: u64) -> Time {
    Time::from_nanos(ns as i64)
}

/// Replays `log` (topic 0 = speed, topic 1 = load) with `settings`' timing, thresholds,
/// initial point, frame and hardware ids. `progress` is called after each input sample with
/// the number done so far. `evaluator` comes back with the caches of the last load replayed.
pub fn replay(
    log: &InputLog,
    evaluator: &mut Evaluator,
    settings: &NodeSettings,
    pace: Pace,
    mut progress: impl FnMut(usize),
) -> Result<ReplayOutputs, ReplayError> {
    let Some(first) = log.samples.first().map(|s| s.log_time_ns) else {
        return Err(ReplayError::Empty(
            "no speed or load message in the bag".into(),
        ));
    };
    let initial = OperatingPoint {
        speed_m_per_s: settings.initial_speed_m_per_s,
        load_fraction: settings.initial_load_fraction,
    };
    evaluator.check(initial)?;
    let origin = Instant::now();
    let wall_start = Instant::now();
    let at = |ns: u64| origin + Duration::from_nanos(ns.saturating_sub(first));
    let ns_of = |i: Instant| first + i.saturating_duration_since(origin).as_nanos() as u64;
    // The stamps follow the bag: simulated time, set to each decision's log time.
    let settings = NodeSettings {
        use_sim_time: true,
        ..settings.clone()
    };
    let collected = Rc::new(RefCell::new(ReplayOutputs::default()));
    let mut outputs = Fanout::new();
    outputs.push(Box::new(Collector(Rc::clone(&collected))));
    let log_name = settings.node_name.clone();
    let mut engine = Engine::starting_at(
        settings,
        evaluator.clone(),
        initial,
        NodeLog::quiet(&log_name),
        outputs,
        at(first),
    )?
    .without_wall_clock_values();
    let step = |engine: &mut Engine, now: Instant| {
        engine.on_clock(
            Ok(Clock {
                clock: stamp(ns_of(now)),
            }),
            now,
        );
        engine.step(now)
    };
    let mut now = at(first);
    step(&mut engine, now);
    for (i, s) in log.samples.iter().enumerate() {
        let t = at(s.log_time_ns.max(first));
        // The timer wake-ups the node would have before this sample arrives.
        loop {
            let wake = engine.next_wake_after(now);
            if wake > t || !step(&mut engine, wake) {
                break;
            }
            now = wake;
        }
        now = now.max(t);
        if let Pace::Speedup(n) = pace {
            let target = Duration::from_secs_f64(
                (s.log_time_ns.saturating_sub(first)) as f64 * 1e-9 / n.max(1e-9),
            );
            if let Some(wait) = target.checked_sub(wall_start.elapsed()) {
                std::thread::sleep(wait);
            }
        }
        let kind = match s.topic_index {
            0 => InputKind::Speed,
            _ => InputKind::Load,
        };
        engine.on_sample(kind, Ok(Float64 { data: s.value }), now);
        step(&mut engine, now);
        progress(i + 1);
    }
    let computed = engine.computed_evaluations();
    *evaluator = engine.into_evaluator();
    let mut out = collected.take();
    out.inputs = log.samples.len();
    out.evaluations = out.comfort.len() as u64;
    out.computed = computed;
    Ok(out)
}

/// The replay's one output sink: keeps every message the engine publishes, with its stamp.
struct Collector(Rc<RefCell<ReplayOutputs>>);

impl Outputs for Collector {
    fn name(&self) -> &str {
        "replay"
    }

    fn published(&mut self, record: &Record<'_>) -> Result<(), OutputError> {
        let ns = |h: &Header| h.stamp.to_nanos().max(0) as u64;
        let mut out = self.0.borrow_mut();
        match record.message {
            Message::Comfort(m) => out.comfort.push((ns(&m.header), m.clone())),
            Message::Rms(m) => out.rms.push((ns(&m.header), m.clone())),
            Message::Advice(m) => out.advice.push((ns(&m.header), m.clone())),
            Message::Exposure(m) => out.exposure.push((ns(&m.header), m.clone())),
            Message::Modes(m) => out.modes.push((ns(&m.header), m.clone())),
            Message::Diagnostics(m) => out.diagnostics.push((ns(&m.header), m.clone())),
            Message::Speed(_) | Message::Load(_) | Message::Clock(_) => {}
        }
        Ok(())
    }
}

/// Writes `out` to a new bag `dir` on `settings`' output topics with the node's offered QoS
/// (log and publish time are the stamps), together with the replayed inputs of `inputs` on
/// their topics (log time kept), so the bag is laid out like a `--record` bag of the node and
/// can itself be replayed and checked.
pub fn write_outputs(
    out: &ReplayOutputs,
    inputs: &InputLog,
    dir: &Path,
    settings: &NodeSettings,
) -> Result<RecordSummary, BagError> {
    let t = &settings.topics;
    let mut w = BagWriter::create(dir)?;
    let mut input_topics = Vec::new();
    for name in &inputs.topics {
        input_topics.push(w.add_topic::<Float64>(name, bag_qos(&qos::input()))?);
    }
    for s in &inputs.samples {
        let msg = Float64 { data: s.value };
        w.write(
            input_topics[s.topic_index],
            s.log_time_ns,
            s.log_time_ns,
            &msg,
        )?;
    }
    let comfort = w.add_topic::<RideComfort>(&t.comfort, bag_qos(&qos::output()))?;
    let rms = w.add_topic::<RideRms>(&t.rms, bag_qos(&qos::output()))?;
    let advice = w.add_topic::<RideAdvice>(&t.advice, bag_qos(&qos::output()))?;
    let exposure = w.add_topic::<RideExposure>(&t.exposure, bag_qos(&qos::output()))?;
    let modes = w.add_topic::<RideModes>(&t.modes, bag_qos(&qos::latched()))?;
    let diag = w.add_topic::<DiagnosticArray>(&t.diagnostics, bag_qos(&qos::output()))?;
    for (tn, kind, i) in publishing_order(out) {
        match kind {
            Kind::Comfort => w.write(comfort, tn, tn, &out.comfort[i].1)?,
            Kind::Rms => w.write(rms, tn, tn, &out.rms[i].1)?,
            Kind::Advice => w.write(advice, tn, tn, &out.advice[i].1)?,
            Kind::Exposure => w.write(exposure, tn, tn, &out.exposure[i].1)?,
            Kind::Modes => w.write(modes, tn, tn, &out.modes[i].1)?,
            Kind::Diagnostics => w.write(diag, tn, tn, &out.diagnostics[i].1)?,
        }
    }
    w.finish()
}

/// The output topics, in the order the node publishes them within one evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Kind {
    Comfort,
    Rms,
    Advice,
    Exposure,
    Modes,
    Diagnostics,
}

/// (stamp, topic, index) of every output message: by stamp, and within one stamp in the
/// node's publishing order (each list is already in stamp order, so this is a merge).
fn publishing_order(out: &ReplayOutputs) -> Vec<(u64, Kind, usize)> {
    fn times<T>(v: &[(u64, T)], kind: Kind) -> impl Iterator<Item = (u64, Kind, usize)> + '_ {
        v.iter().enumerate().map(move |(i, m)| (m.0, kind, i))
    }
    let mut order: Vec<_> = times(&out.comfort, Kind::Comfort)
        .chain(times(&out.rms, Kind::Rms))
        .chain(times(&out.advice, Kind::Advice))
        .chain(times(&out.exposure, Kind::Exposure))
        .chain(times(&out.modes, Kind::Modes))
        .chain(times(&out.diagnostics, Kind::Diagnostics))
        .collect();
    order.sort();
    order
}

/// Reads the inputs of `bag` on `speed_topic` and `load_topic`.
pub fn read_inputs(bag: &Path, speed_topic: &str, load_topic: &str) -> Result<InputLog, BagError> {
    read_float64_topics(bag, &[speed_topic, load_topic])
}
