//! Replaying a bag through the node's decision logic (`metro_ride replay`): [`replay`] in
//! memory, [`replay_to_bag`] streamed to a new bag, [`write_outputs`], and the check of
//! recorded outputs ([`check()`]).
//!
//! How it fits: the inputs come from [`InputBag`] (streamed: speed and load, and the floor
//! IMU when the bag has it; log-time order; memory independent of the bag's length) or, for
//! tests, from an [`InputLog`] in memory, and drive the node's own [`Engine`], the DDS-free
//! core of `metro_ride_node`: each sample is handed to [`Engine::on_sample`] (an IMU message
//! to [`Engine::on_imu`]) at a synthetic [`Instant`] = origin + (log time − first log
//! time), and between two inputs the replay fires the timer wake-ups the node would
//! ([`Engine::next_wake_after`]), so evaluations, advice, exposure, staleness and diagnostics
//! are the engine's decisions on the bag's clock. The engine runs on simulated time set to the
//! log time of each wake-up, so the stamps (header and log time) of the replayed messages are
//! the log times at which the decisions were taken, and the exposure accumulates on them. The
//! measured windows (`/ride/measured`) keep the IMU's header stamp, as the node's do; their log
//! time is the log time of the IMU message that closed them. A collecting sink keeps what the
//! engine publishes. Every decision depends only on log times:
//! two replays of one bag give identical messages.
//!
//! `--check` ([`check()`], in the [`check`](mod@check) module) checks a bag's recorded
//! outputs against the model and the node's rules, message by message, for live recordings and replays alike.
//!
//! Diagnostics are the node's, without its wall-clock durations (`last_evaluation_ms`,
//! `last_advice_sweep_ms`); the node's log lines are not written.

pub mod check;

use std::cell::RefCell;
use std::path::Path;
use std::rc::Rc;
use std::time::{Duration, Instant};

use ros2_client::builtin_interfaces::Time;

use crate::advice::AdviceError;
use crate::bag::read::{read_input_topics, Input, InputBag, InputCounts, InputLog};
use crate::bag::record::{BagWriter, RecordSummary, Topic};
use crate::bag::BagError;
use crate::engine::input::InputKind;
use crate::engine::logging::NodeLog;
use crate::engine::outputs::{Fanout, Message, OutputError, Outputs, Record};
use crate::engine::Engine;
use crate::evaluate::{EvaluateError, Evaluator, OperatingPoint};
use crate::exposure::ExposureError;
use crate::msg::{
    Clock, DiagnosticArray, Float64, Header, Imu, RideAdvice, RideComfort, RideComfortEn12299,
    RideExposure, RideMeasured, RideModes, RideRms, RideTyres,
};
use crate::node_config::qos;
use crate::node_config::settings::NodeSettings;

pub use check::{check, CheckReport, Deviation};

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
    /// `/ride/measured` (when the bag holds the IMU).
    pub measured: Vec<(u64, RideMeasured)>,
    /// `/ride/en12299` (when the bag holds the IMU).
    pub en12299: Vec<(u64, RideComfortEn12299)>,
    /// `/ride/tyres` (when the bag holds the IMU and enough revolutions).
    pub tyres: Vec<(u64, RideTyres)>,
    /// Input messages offered (speed, load and IMU).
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
    /// A part of the engine refused its settings.
    #[error(transparent)]
    Engine(#[from] crate::engine::EngineError),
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

/// How much of a gap between two input messages the replay fires the node's timer in: the
/// staleness timeout plus this many evaluation periods (so the speed turns stale and is
/// reported), after which the rest of the gap is skipped.
pub const GAP_PERIODS_AFTER_STALE: u32 = 2;

/// The log time after `sample_ns` up to which the replay fires the node's timer wake-ups in a
/// gap (see [`GAP_PERIODS_AFTER_STALE`]): at most about `stale_timeout_s · evaluation_rate_hz
/// + 3` periodic evaluations per gap, whatever its length.
fn gap_horizon(settings: &NodeSettings) -> Duration {
    settings.timing.stale_timeout + settings.timing.period * GAP_PERIODS_AFTER_STALE
}

/// What a replay published, counted.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ReplayCounts {
    /// `/ride/comfort` messages (= evaluations published, reused reports included).
    pub comfort: usize,
    /// `/ride/rms`.
    pub rms: usize,
    /// `/ride/advice`.
    pub advice: usize,
    /// `/ride/exposure`.
    pub exposure: usize,
    /// `/ride/modes`.
    pub modes: usize,
    /// `/diagnostics`.
    pub diagnostics: usize,
    /// `/ride/measured`.
    pub measured: usize,
    /// `/ride/en12299`.
    pub en12299: usize,
    /// `/ride/tyres`.
    pub tyres: usize,
    /// Input messages offered (speed, load and IMU).
    pub inputs: usize,
    /// Model evaluations actually computed.
    pub computed: u64,
    /// Log time skipped in gaps (beyond `gap_horizon` after an input message), ns.
    pub skipped_ns: u64,
}

impl ReplayCounts {
    fn count(&mut self, kind: Kind) {
        match kind {
            Kind::Comfort => self.comfort += 1,
            Kind::Rms => self.rms += 1,
            Kind::Advice => self.advice += 1,
            Kind::Exposure => self.exposure += 1,
            Kind::Modes => self.modes += 1,
            Kind::Diagnostics => self.diagnostics += 1,
            Kind::Measured => self.measured += 1,
            Kind::En12299 => self.en12299 += 1,
            Kind::Tyres => self.tyres += 1,
        }
    }
}

/// Replays `log` (topic 0 = speed, topic 1 = load, and its IMU messages) with `settings`' timing, thresholds,
/// initial point, frame and hardware ids, keeping every output in memory (for tests and
/// benchmarks; [`replay_to_bag`] streams instead). `progress` is called after each input
/// sample with the number done so far. `evaluator` comes back with the caches of the last
/// load replayed.
pub fn replay(
    log: &InputLog,
    evaluator: &mut Evaluator,
    settings: &NodeSettings,
    pace: Pace,
    progress: impl FnMut(usize),
) -> Result<ReplayOutputs, ReplayError> {
    let collected = Rc::new(RefCell::new(ReplayOutputs::default()));
    let keep = Rc::clone(&collected);
    let sink = Sink::new(move |ns, out| keep.borrow_mut().push(ns, out));
    let counts = drive(
        &log.counts(),
        log.inputs(),
        evaluator,
        settings,
        pace,
        progress,
        Box::new(sink),
        |_| Ok(()),
    )?;
    let mut out = collected.take();
    out.inputs = counts.inputs;
    out.evaluations = out.comfort.len() as u64;
    out.computed = counts.computed;
    Ok(out)
}

/// Replays `log` as [`replay`] does and streams the outputs to a new bag `out` (the same
/// messages in the same order as [`write_outputs`] writes), or only counts them when `out` is
/// `None`. See [`replay_stream_to_bag`] for a bag streamed from its file.
pub fn replay_to_bag(
    log: &InputLog,
    evaluator: &mut Evaluator,
    settings: &NodeSettings,
    pace: Pace,
    progress: impl FnMut(usize),
    out: Option<&Path>,
) -> Result<(ReplayCounts, Option<RecordSummary>), ReplayError> {
    let counts = log.counts();
    replay_stream_to_bag(
        &counts,
        log.inputs(),
        evaluator,
        settings,
        pace,
        progress,
        out,
    )
}

/// [`replay_to_bag`] on inputs that arrive one at a time (an [`InputBag`]'s stream, whose
/// `counts` were taken at open): each input is written to `out` as it is replayed and the
/// outputs as they come, so memory is bounded by the messages of one stamp, not by the
/// replay's length.
pub fn replay_stream_to_bag(
    counts: &InputCounts,
    inputs: impl Iterator<Item = Input>,
    evaluator: &mut Evaluator,
    settings: &NodeSettings,
    pace: Pace,
    progress: impl FnMut(usize),
    out: Option<&Path>,
) -> Result<(ReplayCounts, Option<RecordSummary>), ReplayError> {
    let bag = out
        .map(|dir| OutputBag::create(dir, counts, settings))
        .transpose()?;
    let state = Rc::new(RefCell::new(Streamer {
        bag,
        pending: Vec::new(),
        counts: ReplayCounts::default(),
        error: None,
    }));
    let stream = Rc::clone(&state);
    let sink = Sink::new(move |ns, out| stream.borrow_mut().accept(ns, out));
    let failed = || match state.borrow_mut().error.take() {
        Some(e) => Err(ReplayError::Bag(e)),
        None => Ok(()),
    };
    let record_input = |input: &Input| -> Result<(), ReplayError> {
        match &mut state.borrow_mut().bag {
            Some(bag) => Ok(bag.write_input(input)?),
            None => Ok(()),
        }
    };
    let run = drive(
        counts,
        inputs,
        evaluator,
        settings,
        pace,
        progress,
        Box::new(sink),
        |input| {
            failed()?;
            record_input(input)
        },
    )?;
    failed()?;
    let mut streamer = state.take();
    streamer.flush()?;
    let mut counts = streamer.counts;
    counts.inputs = run.inputs;
    counts.computed = run.computed;
    counts.skipped_ns = run.skipped_ns;
    let summary = streamer.bag.map(OutputBag::finish).transpose()?;
    Ok((counts, summary))
}

/// The replay loop: the engine on the bag's clock, publishing into `sink`; `before_input` is
/// called with each input before the engine takes it (the streamed replay writes it to the
/// new bag there, and stops on the error of an earlier write).
#[allow(
    clippy::too_many_arguments,
    reason = "the replay's whole context, each used once"
)]
fn drive(
    counts: &InputCounts,
    inputs: impl Iterator<Item = Input>,
    evaluator: &mut Evaluator,
    settings: &NodeSettings,
    pace: Pace,
    mut progress: impl FnMut(usize),
    sink: Box<dyn Outputs>,
    mut before_input: impl FnMut(&Input) -> Result<(), ReplayError>,
) -> Result<ReplayCounts, ReplayError> {
    if counts.float_samples() == 0 {
        return Err(ReplayError::Empty(
            "no speed or load message in the bag".into(),
        ));
    }
    let mut inputs = inputs.peekable();
    let first = inputs.peek().map_or(0, Input::log_time_ns);
    let initial = OperatingPoint {
        speed_m_per_s: settings.initial_speed_m_per_s,
        load_fraction: settings.initial_load_fraction,
    };
    evaluator.check(initial)?;
    let horizon = gap_horizon(settings);
    let origin = Instant::now();
    let wall_start = Instant::now();
    // Skipped gap time is taken out of the engine's timeline: instants stay near `origin`
    // whatever the log times (no `Instant` overflow), and pacing sleeps only for replayed time.
    let mut skipped_ns: u64 = 0;
    let at = |ns: u64, skipped: u64| {
        origin + Duration::from_nanos(ns.saturating_sub(first).saturating_sub(skipped))
    };
    let ns_of = |i: Instant, skipped: u64| {
        let since = u64::try_from(i.saturating_duration_since(origin).as_nanos());
        first
            .saturating_add(since.unwrap_or(u64::MAX))
            .saturating_add(skipped)
    };
    // The stamps follow the bag: simulated time, set to each decision's log time.
    let settings = NodeSettings {
        use_sim_time: true,
        ..settings.clone()
    };
    let mut outputs = Fanout::new();
    outputs.push(sink);
    let log_name = settings.node_name.clone();
    let mut engine = Engine::starting_at(
        settings,
        evaluator.clone(),
        initial,
        NodeLog::quiet(&log_name),
        outputs,
        at(first, 0),
    )?
    .without_wall_clock_values();
    let clock = |engine: &mut Engine, now: Instant, skipped: u64| {
        engine.on_clock(
            Ok(Clock {
                clock: stamp(ns_of(now, skipped)),
            }),
            now,
        );
    };
    let step = |engine: &mut Engine, now: Instant, skipped: u64| {
        clock(engine, now, skipped);
        engine.step(now)
    };
    let mut now = at(first, 0);
    let mut previous_ns = first;
    step(&mut engine, now, 0);
    let mut replayed = 0;
    for input in inputs {
        before_input(&input)?;
        let log_ns = input.log_time_ns().max(first);
        // A gap longer than the horizon: the timer runs up to the horizon, the rest is skipped.
        let gap = log_ns.saturating_sub(previous_ns);
        let horizon_ns = u64::try_from(horizon.as_nanos()).unwrap_or(u64::MAX);
        let skip = gap.saturating_sub(horizon_ns);
        let t_before_skip = at(log_ns, skipped_ns + skip);
        // The timer wake-ups the node would have before this input arrives.
        loop {
            let wake = engine.next_wake_after(now);
            if wake > t_before_skip || !step(&mut engine, wake, skipped_ns) {
                break;
            }
            now = wake;
        }
        skipped_ns += skip;
        let t = at(log_ns, skipped_ns);
        now = now.max(t);
        previous_ns = log_ns;
        if let Pace::Speedup(n) = pace {
            let replayed_s = log_ns.saturating_sub(first).saturating_sub(skipped_ns) as f64 * 1e-9;
            let target = Duration::try_from_secs_f64(replayed_s / n).unwrap_or(Duration::MAX);
            if let Some(wait) = target.checked_sub(wall_start.elapsed()) {
                std::thread::sleep(wait);
            }
        }
        match input {
            Input::Float(s) => {
                let kind = match s.topic_index {
                    0 => InputKind::Speed,
                    _ => InputKind::Load,
                };
                engine.on_sample(kind, Ok(Float64 { data: s.value }), now);
            }
            Input::Imu(m) => {
                // The clock first: a window it closes is published at this log time.
                clock(&mut engine, now, skipped_ns);
                engine.on_imu(Ok(m.message), now);
            }
        }
        step(&mut engine, now, skipped_ns);
        replayed += 1;
        progress(replayed);
    }
    let computed = engine.computed_evaluations();
    *evaluator = engine.into_evaluator();
    Ok(ReplayCounts {
        inputs: replayed,
        computed,
        skipped_ns,
        ..ReplayCounts::default()
    })
}

/// The sink of a replay: hands every output message the engine publishes, with its log time
/// (ns), to `F` ([`replay`] collects them, [`replay_to_bag`] streams them); inputs are left
/// out, but the latest `/clock` is kept: it is the log time of a measured window.
struct Sink<F> {
    take: F,
    clock_ns: u64,
}

impl<F: FnMut(u64, Out)> Sink<F> {
    fn new(take: F) -> Sink<F> {
        Sink { take, clock_ns: 0 }
    }
}

impl<F: FnMut(u64, Out)> Outputs for Sink<F> {
    fn name(&self) -> &str {
        "replay"
    }

    fn received(&mut self, record: &Record<'_>) -> Result<(), OutputError> {
        if let Message::Clock(c) = record.message {
            self.clock_ns = c.clock.to_nanos().max(0) as u64;
        }
        Ok(())
    }

    fn published(&mut self, record: &Record<'_>) -> Result<(), OutputError> {
        if let Some((ns, out)) = Out::of(&record.message, self.clock_ns) {
            (self.take)(ns, out);
        }
        Ok(())
    }
}

impl ReplayOutputs {
    fn push(&mut self, ns: u64, out: Out) {
        match out {
            Out::Comfort(m) => self.comfort.push((ns, m)),
            Out::Rms(m) => self.rms.push((ns, m)),
            Out::Advice(m) => self.advice.push((ns, m)),
            Out::Exposure(m) => self.exposure.push((ns, m)),
            Out::Modes(m) => self.modes.push((ns, m)),
            Out::Diagnostics(m) => self.diagnostics.push((ns, m)),
            Out::Measured(m) => self.measured.push((ns, m)),
            Out::En12299(m) => self.en12299.push((ns, m)),
            Out::Tyres(m) => self.tyres.push((ns, m)),
        }
    }
}

/// One output message, owned.
#[derive(Debug, Clone)]
#[allow(
    clippy::large_enum_variant,
    reason = "one message in flight at a time: boxing would allocate per message"
)]
enum Out {
    Comfort(RideComfort),
    Rms(RideRms),
    Advice(RideAdvice),
    Exposure(RideExposure),
    Modes(RideModes),
    Diagnostics(DiagnosticArray),
    Measured(RideMeasured),
    En12299(RideComfortEn12299),
    Tyres(RideTyres),
}

impl Out {
    /// The log time (ns) and a copy of an output message; `None` for an input. The log time is
    /// the stamp, but for a measured window, an EN 12299 reading and a tyre estimate (stamped
    /// by the IMU) `clock_ns`, the decision's.
    fn of(message: &Message<'_>, clock_ns: u64) -> Option<(u64, Out)> {
        let ns = |h: &Header| h.stamp.to_nanos().max(0) as u64;
        Some(match message {
            Message::Comfort(m) => (ns(&m.header), Out::Comfort((*m).clone())),
            Message::Rms(m) => (ns(&m.header), Out::Rms((*m).clone())),
            Message::Advice(m) => (ns(&m.header), Out::Advice((*m).clone())),
            Message::Exposure(m) => (ns(&m.header), Out::Exposure((*m).clone())),
            Message::Modes(m) => (ns(&m.header), Out::Modes((*m).clone())),
            Message::Diagnostics(m) => (ns(&m.header), Out::Diagnostics((*m).clone())),
            Message::Measured(m) => (clock_ns, Out::Measured((*m).clone())),
            Message::En12299(m) => (clock_ns, Out::En12299((*m).clone())),
            Message::Tyres(m) => (clock_ns, Out::Tyres((*m).clone())),
            Message::Speed(_) | Message::Load(_) | Message::Clock(_) | Message::Imu(_) => {
                return None
            }
        })
    }

    fn kind(&self) -> Kind {
        match self {
            Out::Comfort(_) => Kind::Comfort,
            Out::Rms(_) => Kind::Rms,
            Out::Advice(_) => Kind::Advice,
            Out::Exposure(_) => Kind::Exposure,
            Out::Modes(_) => Kind::Modes,
            Out::Diagnostics(_) => Kind::Diagnostics,
            Out::Measured(_) => Kind::Measured,
            Out::En12299(_) => Kind::En12299,
            Out::Tyres(_) => Kind::Tyres,
        }
    }
}

/// The streaming state of [`replay_to_bag`]: the messages of the current stamp wait in
/// `pending` and are written in the node's publishing order when the stamp moves on (the
/// order [`write_outputs`] sorts into).
#[derive(Default)]
struct Streamer {
    bag: Option<OutputBag>,
    pending: Vec<(u64, Out)>,
    counts: ReplayCounts,
    error: Option<BagError>,
}

impl Streamer {
    /// Takes one message; after a write failure only the first error is kept (the replay
    /// stops on it after the current sample).
    fn accept(&mut self, ns: u64, out: Out) {
        if self.error.is_none() {
            if let Err(e) = self.take(ns, out) {
                self.error = Some(e);
            }
        }
    }

    fn take(&mut self, ns: u64, out: Out) -> Result<(), BagError> {
        if self.pending.first().is_some_and(|(t, _)| *t != ns) {
            self.flush()?;
        }
        self.counts.count(out.kind());
        if self.bag.is_some() {
            self.pending.push((ns, out));
        }
        Ok(())
    }

    fn flush(&mut self) -> Result<(), BagError> {
        // A stable sort: within one topic, the order of publication.
        self.pending.sort_by_key(|(t, out)| (*t, out.kind()));
        if let Some(bag) = &mut self.bag {
            for (ns, out) in &self.pending {
                bag.write(*ns, out)?;
            }
        }
        self.pending.clear();
        Ok(())
    }
}

/// A bag of replayed outputs: the inputs first (log time kept), then the output topics with
/// the node's offered QoS, written as they come.
struct OutputBag {
    w: BagWriter,
    input_topics: Vec<Topic<Float64>>,
    imu: Option<Topic<Imu>>,
    comfort: Topic<RideComfort>,
    rms: Topic<RideRms>,
    advice: Topic<RideAdvice>,
    exposure: Topic<RideExposure>,
    modes: Topic<RideModes>,
    diag: Topic<DiagnosticArray>,
    /// Only when the inputs hold the IMU (no topic that can never carry a message).
    measured: Option<Topic<RideMeasured>>,
    en12299: Option<Topic<RideComfortEn12299>>,
    tyres: Option<Topic<RideTyres>>,
}

impl OutputBag {
    fn create(
        dir: &Path,
        inputs: &InputCounts,
        settings: &NodeSettings,
    ) -> Result<OutputBag, BagError> {
        let t = &settings.topics;
        let mut w = BagWriter::create(dir)?;
        let mut input_topics = Vec::new();
        for name in &inputs.topics {
            input_topics.push(w.add_topic::<Float64>(name, qos::bag_qos(&qos::input()))?);
        }
        let (mut imu, mut measured, mut en12299, mut tyres) = (None, None, None, None);
        if let (Some(name), true) = (&inputs.imu_topic, inputs.imu > 0) {
            imu = Some(w.add_topic::<Imu>(name, qos::bag_qos(&qos::imu_feed()))?);
            measured = Some(w.add_topic(&t.measured, qos::bag_qos(&qos::output()))?);
            en12299 = Some(w.add_topic(&t.en12299, qos::bag_qos(&qos::output()))?);
            tyres = Some(w.add_topic(&t.tyres, qos::bag_qos(&qos::output()))?);
        }
        Ok(OutputBag {
            input_topics,
            imu,
            measured,
            en12299,
            tyres,
            comfort: w.add_topic(&t.comfort, qos::bag_qos(&qos::output()))?,
            rms: w.add_topic(&t.rms, qos::bag_qos(&qos::output()))?,
            advice: w.add_topic(&t.advice, qos::bag_qos(&qos::output()))?,
            exposure: w.add_topic(&t.exposure, qos::bag_qos(&qos::output()))?,
            modes: w.add_topic(&t.modes, qos::bag_qos(&qos::latched()))?,
            diag: w.add_topic(&t.diagnostics, qos::bag_qos(&qos::output()))?,
            w,
        })
    }

    /// An input message, with its log time.
    fn write_input(&mut self, input: &Input) -> Result<(), BagError> {
        match input {
            Input::Float(s) => match self.input_topics.get(s.topic_index) {
                Some(&topic) => {
                    let msg = Float64 { data: s.value };
                    self.w.write(topic, s.log_time_ns, s.log_time_ns, &msg)
                }
                None => Ok(()),
            },
            Input::Imu(m) => match self.imu {
                Some(topic) => self
                    .w
                    .write(topic, m.log_time_ns, m.log_time_ns, &m.message),
                None => Ok(()),
            },
        }
    }

    fn write(&mut self, tn: u64, out: &Out) -> Result<(), BagError> {
        let w = &mut self.w;
        match out {
            Out::Comfort(m) => w.write(self.comfort, tn, tn, m),
            Out::Rms(m) => w.write(self.rms, tn, tn, m),
            Out::Advice(m) => w.write(self.advice, tn, tn, m),
            Out::Exposure(m) => w.write(self.exposure, tn, tn, m),
            Out::Modes(m) => w.write(self.modes, tn, tn, m),
            Out::Diagnostics(m) => w.write(self.diag, tn, tn, m),
            Out::Measured(m) => match self.measured {
                Some(topic) => w.write(topic, tn, tn, m),
                None => Ok(()),
            },
            Out::En12299(m) => match self.en12299 {
                Some(topic) => w.write(topic, tn, tn, m),
                None => Ok(()),
            },
            Out::Tyres(m) => match self.tyres {
                Some(topic) => w.write(topic, tn, tn, m),
                None => Ok(()),
            },
        }
    }

    fn finish(self) -> Result<RecordSummary, BagError> {
        self.w.finish()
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
    let mut bag = OutputBag::create(dir, &inputs.counts(), settings)?;
    for input in inputs.inputs() {
        bag.write_input(&input)?;
    }
    for (tn, kind, i) in publishing_order(out) {
        let msg = match kind {
            Kind::Comfort => Out::Comfort(out.comfort[i].1.clone()),
            Kind::Rms => Out::Rms(out.rms[i].1.clone()),
            Kind::Advice => Out::Advice(out.advice[i].1.clone()),
            Kind::Exposure => Out::Exposure(out.exposure[i].1.clone()),
            Kind::Modes => Out::Modes(out.modes[i].1.clone()),
            Kind::Diagnostics => Out::Diagnostics(out.diagnostics[i].1.clone()),
            Kind::Measured => Out::Measured(out.measured[i].1.clone()),
            Kind::En12299 => Out::En12299(out.en12299[i].1.clone()),
            Kind::Tyres => Out::Tyres(out.tyres[i].1.clone()),
        };
        bag.write(tn, &msg)?;
    }
    bag.finish()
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
    Measured,
    En12299,
    Tyres,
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
        .chain(times(&out.measured, Kind::Measured))
        .chain(times(&out.en12299, Kind::En12299))
        .chain(times(&out.tyres, Kind::Tyres))
        .collect();
    order.sort();
    order
}

/// Opens `bag` for a streamed replay of `speed_topic`, `load_topic` and `imu_topic` (see
/// [`InputBag`]): counts and type-checks them, holding none.
pub fn open_inputs(
    bag: &Path,
    speed_topic: &str,
    load_topic: &str,
    imu_topic: &str,
) -> Result<InputBag, BagError> {
    InputBag::open(bag, &[speed_topic, load_topic], Some(imu_topic))
}

/// Reads the inputs of `bag` on `speed_topic` and `load_topic`.
pub fn read_inputs(bag: &Path, speed_topic: &str, load_topic: &str) -> Result<InputLog, BagError> {
    read_input_topics(bag, &[speed_topic, load_topic], None)
}

/// [`read_inputs`], and the floor IMU's messages on `imu_topic` (none when the bag has no such
/// topic).
pub fn read_inputs_with_imu(
    bag: &Path,
    speed_topic: &str,
    load_topic: &str,
    imu_topic: &str,
) -> Result<InputLog, BagError> {
    read_input_topics(bag, &[speed_topic, load_topic], Some(imu_topic))
}
