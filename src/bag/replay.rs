//! Replaying a bag through the node's decision logic: [`replay`], [`write_outputs`] and
//! [`check`] (`metro_ride replay`).
//!
//! How it fits: the inputs come from [`read_float64_topics`] (speed and load, log-time order).
//! Each sample is offered at a synthetic [`Instant`] = origin + (log time − first log time) to
//! the node's own [`InputState`] with the node's timing and thresholds ([`NodeSettings`]), and
//! whatever [`InputState::due`] asks for is evaluated with the same [`Evaluator`] and converted
//! with [`crate::ros::convert`], exactly as the live engine does; `/ride/advice` and
//! `/ride/exposure` come from the node's own [`Advisor`] and [`Dosimeter`] (the exposure
//! accumulates on the bag's log times, the stamps of the replayed messages). Between two
//! samples the replay also fires the timer wake-ups the node would ([`InputState::next_wake`]), so periodic
//! evaluations and staleness follow the bag's clock. Every decision depends only on log times:
//! two replays of one bag give identical messages. Output stamps (header and log time) are the
//! log time at which the decision was taken.
//!
//! `--check` ([`check`], in [`super::check`]) checks a bag's recorded outputs against the
//! model and the node's rules, message by message, for live recordings and replays alike.
//!
//! Diagnostics are as the node's, without the wall-clock `last_evaluation_ms` value.

use std::path::Path;
use std::time::{Duration, Instant};

use ros2_client::builtin_interfaces::Time;

use super::read::{read_float64_topics, InputLog};
use super::record::{BagWriter, RecordSummary};
use super::BagError;
use crate::advice::AdviceError;
use crate::evaluate::{EvaluateError, Evaluator, OperatingPoint, RideReport};
use crate::exposure::ExposureError;
use crate::ros::advisor::Advisor;
use crate::ros::convert::{self, Health, Stale};
use crate::ros::dosimeter::Dosimeter;
use crate::ros::input::{Due, InputState, Reason};
use crate::ros::msgs::{
    DiagnosticArray, DiagnosticStatus, Float64, Header, RideAdvice, RideComfort, RideExposure,
    RideModes, RideRms,
};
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
/// the number done so far.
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
    let mut r = Replayer {
        settings,
        input: InputState::new(settings.timing, settings.thresholds, initial, at(first)),
        evaluator,
        advisor: Advisor::new(settings.advice),
        dosimeter: Dosimeter::new(&settings.exposure)?,
        last_report: None,
        eval_error: None,
        out: ReplayOutputs::default(),
    };
    let mut now = at(first);
    r.step(now, first)?;
    for (i, s) in log.samples.iter().enumerate() {
        let t = at(s.log_time_ns.max(first));
        // The timer wake-ups the node would have before this sample arrives.
        loop {
            let wake = r.input.next_wake(now);
            if wake > t || !r.step_if_due(wake, ns_of(wake))? {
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
        let _ = match s.topic_index {
            0 => r.input.offer_speed(s.value, now, r.evaluator).map(|_| ()),
            _ => r.input.offer_load(s.value, now, r.evaluator).map(|_| ()),
        };
        r.out.inputs += 1;
        r.step(now, ns_of(now))?;
        progress(i + 1);
    }
    Ok(r.out)
}

struct Replayer<'a> {
    settings: &'a NodeSettings,
    input: InputState,
    evaluator: &'a mut Evaluator,
    advisor: Advisor,
    dosimeter: Dosimeter,
    last_report: Option<RideReport>,
    eval_error: Option<String>,
    out: ReplayOutputs,
}

impl Replayer<'_> {
    fn step(&mut self, now: Instant, ns: u64) -> Result<(), ReplayError> {
        self.step_if_due(now, ns).map(|_| ())
    }

    /// Does what is due at `now`; returns whether anything was.
    fn step_if_due(&mut self, now: Instant, ns: u64) -> Result<bool, ReplayError> {
        match self.input.due(now) {
            Due::Evaluate(reason) => self.evaluate(reason, now, ns)?,
            Due::Diagnostics => self.diagnostics(now, ns),
            Due::Nothing => return Ok(false),
        }
        Ok(true)
    }

    fn evaluate(&mut self, reason: Reason, now: Instant, ns: u64) -> Result<(), ReplayError> {
        let op = self.input.operating_point();
        let new_model = reason == Reason::Start || self.input.load_changed();
        let stale = self.input.is_stale(now);
        let header = convert::header(stamp(ns), &self.settings.frame_id);
        let reused = self
            .last_report
            .as_ref()
            .filter(|r| r.operating_point == op)
            .cloned();
        let report = match reused {
            Some(r) => Ok(r),
            None => {
                self.out.computed += 1;
                self.evaluator.evaluate(op)
            }
        };
        match report {
            Ok(report) => {
                self.eval_error = None;
                self.out.evaluations += 1;
                let comfort = convert::comfort(&report, header.clone(), stale);
                self.out.comfort.push((ns, comfort));
                self.out
                    .rms
                    .push((ns, convert::rms(&report, header.clone())));
                self.advice_and_exposure(&report, &header, ns);
                if new_model {
                    match self.evaluator.modes(op.load_fraction) {
                        Ok(m) => {
                            let msg = convert::modes(op.load_fraction, m, header);
                            self.out.modes.push((ns, msg));
                        }
                        Err(e) => {
                            self.eval_error =
                                Some(format!("modes at load {}: {e}", op.load_fraction))
                        }
                    }
                }
                self.last_report = Some(report);
            }
            Err(e) => self.eval_error = Some(format!("evaluation at {op:?} failed: {e}")),
        }
        self.diagnostics(now, ns);
        self.input.mark_evaluated(op, now);
        Ok(())
    }

    /// The node's `/ride/advice` and `/ride/exposure` of `report` (as the engine makes them).
    fn advice_and_exposure(&mut self, report: &RideReport, header: &Header, ns: u64) {
        let load = report.operating_point.load_fraction;
        match self.advisor.message(self.evaluator, report, header.clone()) {
            Ok(m) => self.out.advice.push((ns, m)),
            Err(e) => self.eval_error = Some(format!("speed advice at load {load}: {e}")),
        }
        match self.dosimeter.update(report, header.clone()) {
            Ok(u) => self.out.exposure.push((ns, u.message)),
            Err(e) => self.eval_error = Some(format!("exposure: {e}")),
        }
    }

    fn diagnostics(&mut self, now: Instant, ns: u64) {
        let s = self.settings;
        let stale = self.input.is_stale(now).then(|| Stale {
            topic: &s.topics.speed,
            age: self.input.speed_age(now),
            timeout: s.timing.stale_timeout,
        });
        let health = Health {
            error: self.eval_error.as_deref(),
            stale,
            rejections: self.input.current_rejections(),
        };
        let (level, message) = convert::level_and_message(&health);
        let values = convert::input_values(
            &self.input,
            now,
            s.timing.stale_timeout,
            self.out.computed,
            self.last_report.as_ref(),
        );
        let status = DiagnosticStatus {
            level,
            name: format!("{}: ride comfort", s.node_name),
            message,
            hardware_id: s.hardware_id.clone(),
            values,
        };
        let msg = convert::diagnostics(convert::header(stamp(ns), ""), status);
        self.out.diagnostics.push((ns, msg));
        self.input.mark_diagnostics(now);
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
