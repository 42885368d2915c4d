//! The node's engine: inputs → [`InputState`] → evaluation → messages → [`Outputs`], with
//! diagnostics, staleness and logging. No DDS here: the DDS node's select loop hands
//! it samples and ticks, and the DDS publishers are one of its output sinks.
//!
//! How it fits: per sample, [`Engine::on_sample`] records the input to the sinks, validates
//! it and logs rejections (throttled per input) and load changes; after every wake-up
//! [`Engine::step`] evaluates when [`InputState::due`] says so. An evaluation reuses the last
//! report when the operating point did not move, publishes `RideComfort` and `RideRms`, then
//! `RideAdvice` ([`Advisor`]: the sweep is re-run only when the model load changed) and
//! `RideExposure` ([`Dosimeter`]: the interval since the previous evaluation at the previous
//! a_w), all four with one stamp, plus `RideModes` at start and after a load change, and then
//! the diagnostics, whose level comes from [`convert::level_and_message`]. Bag replay
//! (`metro_ride replay`) drives this engine on the bag's log times, so its messages are the
//! node's. Failures never stop the engine: they become ERROR diagnostics and one log line per
//! distinct error.
//!
//! Time: the stamp of an evaluation's messages is [`TimeSource::now`] (wall clock, or the
//! latest `/clock` with `use_sim_time`, fed through [`Engine::on_clock`]); scheduling uses the
//! `Instant` the loop passes in. A test drives both: `/clock` messages for the stamps (and so
//! the exposure), `Instant`s for when evaluations are due.

pub mod advisor;
pub mod clock;
pub mod console;
pub mod convert;
pub mod dosimeter;
pub mod input;
pub mod logging;
pub mod outputs;

use std::time::{Duration, Instant};

use ros2_client::builtin_interfaces::Time;
use ros2_client::ReadError;

use crate::evaluate::{EvaluateError, Evaluator, OperatingPoint, RideReport};
use crate::exposure::ExposureError;
use crate::shutdown::StopSignal;

use crate::engine::advisor::Advisor;
use crate::engine::clock::TimeSource;
use crate::engine::convert::{Health, Stale};
use crate::engine::dosimeter::{Dosimeter, Interval};
use crate::engine::input::{Due, InputKind, InputState, Reason, Rejection};
use crate::engine::logging::{NodeLog, Throttle};
use crate::engine::outputs::{Evaluation, Fanout, Message, OutputError, Outputs, Record};
use crate::msg::{Clock, DiagnosticStatus, Float64, Header, KeyValue};
use crate::node_config::qos;
use crate::node_config::settings::NodeSettings;

/// Everything the loop updates: model, input state, clock, log and outputs.
pub struct Engine {
    settings: NodeSettings,
    evaluator: Evaluator,
    input: InputState,
    advisor: Advisor,
    dosimeter: Dosimeter,
    time: TimeSource,
    log: NodeLog,
    outputs: Fanout,
    started: Instant,
    last_report: Option<RideReport>,
    eval_error: Option<String>,
    output_error: Option<String>,
    logged_output_error: Option<String>,
    was_stale: bool,
    evaluations: u64,
    last_eval_ms: f64,
    reject_log: [Throttle; 2],
    read_error_log: Throttle,
    /// The "rebuilt the modal model" INFO: one per second at most.
    rebuild_log: Throttle,
    /// Whether the diagnostics carry the wall-clock durations (`last_evaluation_ms`,
    /// `last_advice_sweep_ms`); bag replay leaves them out so that its output depends only on
    /// the bag.
    wall_clock_values: bool,
}

/// At most one log line per second for rejected inputs and unreadable samples.
const LOG_THROTTLE: Duration = Duration::from_secs(1);

impl Engine {
    /// An engine starting at `initial` now. Fails only on exposure limits the settings did
    /// not check.
    pub fn new(
        settings: NodeSettings,
        evaluator: Evaluator,
        initial: OperatingPoint,
        log: NodeLog,
        outputs: Fanout,
    ) -> Result<Engine, ExposureError> {
        Engine::starting_at(settings, evaluator, initial, log, outputs, Instant::now())
    }

    /// [`new`](Self::new) with the schedule starting at `now` (bag replay runs on instants
    /// derived from log times).
    pub fn starting_at(
        settings: NodeSettings,
        evaluator: Evaluator,
        initial: OperatingPoint,
        log: NodeLog,
        outputs: Fanout,
        now: Instant,
    ) -> Result<Engine, ExposureError> {
        let input = InputState::new(settings.timing, settings.thresholds, initial, now);
        Ok(Engine {
            advisor: Advisor::new(settings.advice),
            dosimeter: Dosimeter::new(&settings.exposure)?,
            time: TimeSource::new(settings.use_sim_time, now),
            settings,
            evaluator,
            input,
            log,
            outputs,
            started: now,
            last_report: None,
            eval_error: None,
            output_error: None,
            logged_output_error: None,
            was_stale: false,
            evaluations: 0,
            last_eval_ms: 0.0,
            reject_log: [Throttle::new(LOG_THROTTLE), Throttle::new(LOG_THROTTLE)],
            read_error_log: Throttle::new(LOG_THROTTLE),
            rebuild_log: Throttle::new(LOG_THROTTLE),
            wall_clock_values: true,
        })
    }

    /// Leaves the wall-clock durations out of the diagnostics.
    pub fn without_wall_clock_values(mut self) -> Engine {
        self.wall_clock_values = false;
        self
    }

    /// Model evaluations computed so far (reused reports not counted).
    pub fn computed_evaluations(&self) -> u64 {
        self.evaluations
    }

    /// The evaluator back, with its caches.
    pub fn into_evaluator(self) -> Evaluator {
        self.evaluator
    }

    /// Logs the node's name, how it discovers peers (`discovery`, one line from the DDS
    /// side), its endpoints, timing and (if any) the demo feed.
    pub fn log_start(&self, discovery: &str, demo: Option<String>) {
        let s = &self.settings;
        self.info(&format!(
            "metro_ride_node {} started as {}; {}",
            env!("CARGO_PKG_VERSION"),
            s.fully_qualified_name(),
            discovery
        ));
        for e in qos::endpoints(&s.topics, s.use_sim_time) {
            let role = match e.role {
                qos::Role::Subscription => "subscribing to",
                qos::Role::Publisher => "publishing",
            };
            let q = qos::describe(&e.qos);
            self.info(&format!("{role} {} [{}] ({q})", e.topic, e.type_name));
        }
        self.info(&self.timing_text());
        self.info(&self.advice_exposure_text());
        if let Some(text) = demo {
            self.info(&text);
        }
    }

    fn timing_text(&self) -> String {
        let s = &self.settings;
        format!(
            "evaluating every {:.3} s and on change (speed >= {} m/s, load >= {}), at most every {:.3} s; speed stale after {} s{}",
            s.timing.period.as_secs_f64(),
            s.thresholds.speed_m_per_s,
            s.thresholds.load_fraction,
            s.timing.min_interval.as_secs_f64(),
            s.timing.stale_timeout.as_secs_f64(),
            if s.use_sim_time { "; stamps follow /clock (use_sim_time)" } else { "" },
        )
    }

    fn advice_exposure_text(&self) -> String {
        let a = &self.settings.advice;
        let e = &self.settings.exposure;
        let start = e.schedule.start_s_of_day as u64;
        format!(
            "speed advice over {:.3}-{:.3} m/s every {:.3} m/s (band tolerance {}, resonance margin {}, harmonics 1-{}), swept again on each load change; exposure A(8) of the Wk-weighted vertical rms (k = 1), restarting daily at {:02}:{:02} local time (UTC{:+} s), caution zone {}-{} m/s²",
            a.from_m_per_s,
            a.to_m_per_s,
            a.step_m_per_s,
            a.band_tolerance,
            a.resonance_margin,
            a.harmonics,
            start / 3600,
            start % 3600 / 60,
            e.schedule.utc_offset_s,
            e.limits.caution_lower,
            e.limits.caution_upper,
        )
    }

    /// Logs at INFO with the node's time.
    pub fn info(&self, text: &str) {
        self.log.info(self.time.now(), text);
    }

    /// Logs at WARN, at most once per second across calls.
    pub fn warn_throttled(&mut self, text: &str) {
        if self.read_error_log.allow(Instant::now()).is_some() {
            self.log.warn(self.time.now(), text);
        }
    }

    /// When the loop must wake up at the latest.
    pub fn next_wake(&self) -> Instant {
        self.next_wake_after(Instant::now())
    }

    /// When the loop must wake up at the latest, seen at `now`.
    pub fn next_wake_after(&self, now: Instant) -> Instant {
        self.input.next_wake(now)
    }

    // -------------------------------------------------------------- inputs

    /// One input sample (or a read error), received at `now`.
    pub fn on_sample(&mut self, kind: InputKind, r: Result<Float64, ReadError>, now: Instant) {
        let msg = match r {
            Ok(msg) => msg,
            Err(e) => return self.read_error(kind.name(), &e.to_string(), now),
        };
        let (topic, message) = match kind {
            InputKind::Speed => (&self.settings.topics.speed, Message::Speed(&msg)),
            InputKind::Load => (&self.settings.topics.load, Message::Load(&msg)),
        };
        let record = Record {
            topic,
            wall_time: Time::now(),
            message,
        };
        let result = self.outputs.received(&record);
        self.note_output(result);
        let offered = match kind {
            InputKind::Speed => self.input.offer_speed(msg.data, now, &self.evaluator),
            InputKind::Load => self.input.offer_load(msg.data, now, &self.evaluator),
        };
        // A load change is logged where the model is rebuilt (`evaluate`), not per message.
        if let Err(rejection) = offered {
            self.log_rejection(&rejection, now);
        }
    }

    fn log_rejection(&mut self, r: &Rejection, now: Instant) {
        if let Some(held) = self.reject_log[r.input as usize].allow(now) {
            let more = if held > 0 {
                format!(" ({held} more rejected since the last report)")
            } else {
                String::new()
            };
            let topic = match r.input {
                InputKind::Speed => &self.settings.topics.speed,
                InputKind::Load => &self.settings.topics.load,
            };
            let text = format!("{r} (on {topic}; keeping the last good value){more}");
            self.log.warn(self.time.now(), &text);
        }
    }

    fn read_error(&mut self, what: &str, e: &str, now: Instant) {
        if self.read_error_log.allow(now).is_some() {
            self.log.warn(
                self.time.now(),
                &format!("cannot read a {what} sample: {e}"),
            );
        }
    }

    /// One `/clock` sample (or a read error), received at `now`. A stamp at or before the
    /// Unix epoch is recorded but refused as time (throttled WARN; the last good time stays).
    pub fn on_clock(&mut self, r: Result<Clock, ReadError>, now: Instant) {
        match r {
            Ok(msg) => {
                let record = Record {
                    topic: &self.settings.topics.clock,
                    wall_time: Time::now(),
                    message: Message::Clock(&msg),
                };
                let result = self.outputs.received(&record);
                self.note_output(result);
                if let Err(refused) = self.time.on_clock(msg.clock, now) {
                    if self.read_error_log.allow(now).is_some() {
                        self.log.warn(self.time.now(), &refused.to_string());
                    }
                }
            }
            Err(e) => self.read_error("clock", &e.to_string(), now),
        }
    }

    // -------------------------------------------------------------- evaluation

    /// Evaluates, or publishes diagnostics, if due at `now`; returns whether anything was.
    pub fn step(&mut self, now: Instant) -> bool {
        match self.input.due(now) {
            Due::Evaluate(reason) => self.evaluate(reason, now),
            Due::Diagnostics => self.publish_diagnostics(now),
            Due::Nothing => return false,
        }
        true
    }

    fn evaluate(&mut self, reason: Reason, now: Instant) {
        let op = self.input.operating_point();
        let new_model = reason == Reason::Start || self.input.load_changed();
        if new_model && reason != Reason::Start {
            self.log_rebuild(op.load_fraction, now);
        }
        let stale = self.input.is_stale(now);
        self.note_staleness(stale, now);
        match self.report_at(op) {
            Ok(report) => {
                let mut problem = self.publish_report(&report, reason, stale);
                if new_model {
                    let failed = self.publish_modes(op.load_fraction);
                    problem = problem.or(failed);
                }
                match problem {
                    None => self.clear_eval_error(),
                    Some(text) => self.set_eval_error(text),
                }
                self.last_report = Some(report);
            }
            Err(e) => self.set_eval_error(format!("evaluation at {op:?} failed: {e}")),
        }
        self.publish_diagnostics(now);
        self.input.mark_evaluated(op, now);
    }

    /// Logs a model rebuild for a load change, at most once a second (with the count held
    /// back), so a fast load feed cannot flood `/rosout`.
    fn log_rebuild(&mut self, to: f64, now: Instant) {
        let Some(held) = self.rebuild_log.allow(now) else {
            return;
        };
        let from = self
            .last_report
            .as_ref()
            .map_or(f64::NAN, |r| r.operating_point.load_fraction);
        let more = if held > 0 {
            format!(" ({held} more rebuilds since the last report)")
        } else {
            String::new()
        };
        self.log.info(
            self.time.now(),
            &format!("load changed {from:.3} -> {to:.3}: rebuilding the modal model{more}"),
        );
    }

    /// The report at `op`: the last one if the point did not move, else a new evaluation.
    fn report_at(&mut self, op: OperatingPoint) -> Result<RideReport, EvaluateError> {
        if let Some(r) = self
            .last_report
            .as_ref()
            .filter(|r| r.operating_point == op)
        {
            return Ok(r.clone());
        }
        let t0 = Instant::now();
        let report = self.evaluator.evaluate(op)?;
        self.last_eval_ms = t0.elapsed().as_secs_f64() * 1e3;
        self.evaluations += 1;
        Ok(report)
    }

    /// Publishes comfort, rms, advice and exposure with one stamp; returns what failed.
    fn publish_report(
        &mut self,
        report: &RideReport,
        reason: Reason,
        stale: bool,
    ) -> Option<String> {
        let header = convert::header(self.time.now(), &self.settings.frame_id);
        let comfort = convert::comfort(report, header.clone(), stale);
        let rms = convert::rms(report, header.clone());
        self.emit(Message::Comfort(&comfort));
        self.emit(Message::Rms(&rms));
        let mut problem = self.publish_advice(report, header.clone());
        // With use_sim_time the stamps are zero until the first /clock: no exposure before it.
        if !self.time.waiting_for_clock() {
            let failed = self.publish_exposure(report, header);
            problem = problem.or(failed);
        }
        let evaluation = Evaluation {
            report,
            comfort: &comfort,
            rms: &rms,
            reason,
            since_start: self.started.elapsed(),
        };
        let result = self.outputs.evaluated(&evaluation);
        self.note_output(result);
        problem
    }

    fn publish_advice(&mut self, report: &RideReport, header: Header) -> Option<String> {
        let runs = self.advisor.runs();
        let load = report.operating_point.load_fraction;
        let msg = match self.advisor.message(&mut self.evaluator, report, header) {
            Ok(msg) => msg,
            Err(e) => return Some(format!("speed advice at load {load}: {e}")),
        };
        if self.advisor.runs() != runs {
            let ms = self.advisor.last_sweep().unwrap_or_default().as_secs_f64() * 1e3;
            self.log.info(
                self.time.now(),
                &format!(
                    "speed advice for load {load:.3}: band {:.2}-{:.2} m/s, lowest {:.3} m/s² at {:.2} m/s{} ({} speeds swept in {ms:.0} ms)",
                    msg.band_min_speed,
                    msg.band_max_speed,
                    msg.predicted_weighted_rms_best,
                    msg.best_speed,
                    if msg.band_warning_free { "" } else { "; every speed warns of a resonance" },
                    self.advisor.settings().speeds().len(),
                ),
            );
        }
        self.emit(Message::Advice(&msg));
        None
    }

    fn publish_exposure(&mut self, report: &RideReport, header: Header) -> Option<String> {
        let update = match self.dosimeter.update(report, header) {
            Ok(u) => u,
            Err(e) => return Some(format!("exposure: {e}")),
        };
        let stamp = self.time.now();
        match update.interval {
            Interval::Backwards { seconds } => self.log.warn(
                stamp,
                &format!(
                    "time went back {seconds:.3} s (a restarted /clock?): that interval adds no exposure; accumulating from the new time"
                ),
            ),
            Interval::Reset { previous_a8, .. } => self.log.info(
                stamp,
                &format!(
                    "shift start: a new exposure period begins (A(8) of the period that ended: {previous_a8:.4} m/s²)"
                ),
            ),
            Interval::Gap { seconds } => self.log.warn(
                stamp,
                &format!(
                    "{seconds:.3} s since the previous evaluation, longer than exposure_max_interval_s ({} s): that interval adds no exposure (a /clock jump or a gap in the data?)",
                    self.settings.exposure.max_interval_s
                ),
            ),
            Interval::First | Interval::Added { .. } => {}
        }
        self.emit(Message::Exposure(&update.message));
        None
    }

    fn publish_modes(&mut self, load: f64) -> Option<String> {
        let header = convert::header(self.time.now(), &self.settings.frame_id);
        let msg = match self.evaluator.modes(load) {
            Ok(modes) => convert::modes(load, modes, header),
            Err(e) => return Some(format!("modes at load {load}: {e}")),
        };
        self.emit(Message::Modes(&msg));
        None
    }

    /// Publishes the diagnostics; output failures since the previous ones are reported in them.
    fn publish_diagnostics(&mut self, now: Instant) {
        let header = convert::header(self.time.now(), "");
        let msg = convert::diagnostics(header, self.diagnostic_status(now));
        let failed = self.output_error.take().is_some();
        if !failed && self.logged_output_error.take().is_some() {
            self.log.info(self.time.now(), "outputs work again");
        }
        self.emit(Message::Diagnostics(&msg));
        self.input.mark_diagnostics(now);
    }

    fn diagnostic_status(&self, now: Instant) -> DiagnosticStatus {
        let s = &self.settings;
        let stale = self.input.is_stale(now).then(|| Stale {
            topic: &s.topics.speed,
            age: self.input.speed_age(now),
            timeout: s.timing.stale_timeout,
        });
        let health = Health {
            error: self.eval_error.as_deref().or(self.output_error.as_deref()),
            stale,
            rejections: self.input.current_rejections(),
        };
        let (mut level, mut message) = convert::level_and_message(&health);
        // A simulated clock that stopped (or never came) is a WARN, listed with the rest.
        if let Some(stall) = self.time.stalled(now, s.timing.stale_timeout) {
            level = level.max(DiagnosticStatus::WARN);
            message = if level == DiagnosticStatus::WARN && message == "OK" {
                stall
            } else {
                format!("{message}; {stall}")
            };
        }
        DiagnosticStatus {
            level,
            name: format!("{}: ride comfort", s.node_name),
            message,
            hardware_id: s.hardware_id.clone(),
            values: self.diagnostic_values(now),
        }
    }

    fn diagnostic_values(&self, now: Instant) -> Vec<KeyValue> {
        use convert::key_value as kv;
        let mut v = convert::input_values(
            &self.input,
            now,
            self.settings.timing.stale_timeout,
            self.evaluations,
            self.last_report.as_ref(),
        );
        v.push(kv("modal_decompositions", self.evaluator.decompositions()));
        if self.wall_clock_values {
            v.push(kv(
                "last_evaluation_ms",
                format!("{:.3}", self.last_eval_ms),
            ));
        }
        v.push(kv("advice_sweeps", self.advisor.runs()));
        if let Some(d) = self.advisor.last_sweep().filter(|_| self.wall_clock_values) {
            let ms = d.as_secs_f64() * 1e3;
            v.push(kv("last_advice_sweep_ms", format!("{ms:.3}")));
        }
        for kind in [InputKind::Speed, InputKind::Load] {
            if let Some(r) = self.input.last_rejection(kind) {
                let ago = now.saturating_duration_since(r.at).as_secs_f64();
                let text = format!("{} ({ago:.3} s ago): {}", r.value, r.reason);
                v.push(kv(&format!("last_rejected_{}", kind.name()), text));
            }
        }
        v
    }

    // -------------------------------------------------------------- outputs

    fn emit(&mut self, message: Message<'_>) {
        let t = &self.settings.topics;
        let topic = match message {
            Message::Comfort(_) => &t.comfort,
            Message::Rms(_) => &t.rms,
            Message::Advice(_) => &t.advice,
            Message::Exposure(_) => &t.exposure,
            Message::Modes(_) => &t.modes,
            Message::Diagnostics(_) => &t.diagnostics,
            Message::Speed(_) => &t.speed,
            Message::Load(_) => &t.load,
            Message::Clock(_) => &t.clock,
        };
        let record = Record {
            topic,
            wall_time: Time::now(),
            message,
        };
        let result = self.outputs.published(&record);
        self.note_output(result);
    }

    /// Keeps the latest output failure (for diagnostics), logging each new one once.
    fn note_output(&mut self, result: Result<(), OutputError>) {
        if let Err(e) = result {
            let text = e.to_string();
            if self.logged_output_error.as_deref() != Some(text.as_str()) {
                self.log.error(self.time.now(), &text);
                self.logged_output_error = Some(text.clone());
            }
            self.output_error = Some(text);
        }
    }

    fn set_eval_error(&mut self, text: String) {
        if self.eval_error.as_deref() != Some(text.as_str()) {
            self.log.error(self.time.now(), &text);
        }
        self.eval_error = Some(text);
    }

    fn clear_eval_error(&mut self) {
        if self.eval_error.take().is_some() {
            self.log.info(self.time.now(), "evaluation works again");
        }
    }

    fn note_staleness(&mut self, stale: bool, now: Instant) {
        if stale == self.was_stale {
            return;
        }
        self.was_stale = stale;
        let topic = &self.settings.topics.speed;
        let text = match self.input.speed_age(now) {
            _ if !stale => format!("speed input on {topic} is live again"),
            Some(age) => format!(
                "speed input on {topic} is stale: last valid speed {:.1} s ago",
                age.as_secs_f64()
            ),
            None => format!("speed input on {topic} is stale: no valid speed received yet"),
        };
        let stamp = self.time.now();
        if stale {
            self.log.warn(stamp, &text);
        } else {
            self.log.info(stamp, &text);
        }
    }

    /// The outputs' once-a-second tick.
    pub fn tick_outputs(&mut self) {
        let result = self.outputs.tick();
        self.note_output(result);
    }

    /// Logs the shutdown and finishes the outputs.
    pub fn finish(&mut self, signal: StopSignal) {
        self.log.info(
            self.time.now(),
            &format!("{}: shutting down", signal.name()),
        );
        let result = self.outputs.finish();
        if let Err(e) = result {
            self.log.error(self.time.now(), &e.to_string());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::advice::AdviceSettings;
    use crate::msg::{DiagnosticArray, RideAdvice, RideComfort, RideExposure, RideModes, RideRms};
    use crate::params::Config;
    use ros2_client::ParameterValue;
    use std::cell::RefCell;
    use std::collections::BTreeMap;
    use std::rc::Rc;

    /// What a probe sink saw.
    #[derive(Default)]
    struct Seen {
        inputs: Vec<(String, f64)>,
        comfort: Vec<RideComfort>,
        rms: Vec<RideRms>,
        advice: Vec<RideAdvice>,
        exposure: Vec<RideExposure>,
        modes: Vec<RideModes>,
        diagnostics: Vec<DiagnosticArray>,
        evaluations: usize,
        finished: bool,
    }

    struct Probe {
        seen: Rc<RefCell<Seen>>,
        fail: bool,
    }

    impl Outputs for Probe {
        fn name(&self) -> &str {
            "probe"
        }
        fn received(&mut self, r: &Record<'_>) -> Result<(), OutputError> {
            if let Message::Speed(m) | Message::Load(m) = r.message {
                self.seen
                    .borrow_mut()
                    .inputs
                    .push((r.topic.to_string(), m.data));
            }
            Ok(())
        }
        fn published(&mut self, r: &Record<'_>) -> Result<(), OutputError> {
            let mut seen = self.seen.borrow_mut();
            match r.message {
                Message::Comfort(m) => seen.comfort.push(m.clone()),
                Message::Rms(m) => seen.rms.push(m.clone()),
                Message::Advice(m) => seen.advice.push(m.clone()),
                Message::Exposure(m) => seen.exposure.push(m.clone()),
                Message::Modes(m) => seen.modes.push(m.clone()),
                Message::Diagnostics(m) => seen.diagnostics.push(m.clone()),
                _ => {}
            }
            if self.fail {
                Err(OutputError::new("probe", "disk full"))
            } else {
                Ok(())
            }
        }
        fn evaluated(&mut self, _e: &Evaluation<'_>) -> Result<(), OutputError> {
            self.seen.borrow_mut().evaluations += 1;
            Ok(())
        }
        fn finish(&mut self) -> Result<(), OutputError> {
            self.seen.borrow_mut().finished = true;
            Ok(())
        }
    }

    fn engine(params: &[(&str, ParameterValue)], fail: bool) -> (Engine, Rc<RefCell<Seen>>) {
        let given: BTreeMap<String, ParameterValue> = params
            .iter()
            .map(|(k, v)| (k.to_string(), v.clone()))
            .collect();
        let settings = NodeSettings::from_parameters(&given, false, |n| n.to_string())
            .unwrap_or_else(|e| panic!("{e}"));
        let evaluator = Evaluator::new(Config::mr73()).expect("evaluator");
        let initial = OperatingPoint {
            speed_m_per_s: 0.0,
            load_fraction: 1.0,
        };
        let seen = Rc::new(RefCell::new(Seen::default()));
        let mut outputs = Fanout::new();
        outputs.push(Box::new(Probe {
            seen: Rc::clone(&seen),
            fail,
        }));
        let e = Engine::new(settings, evaluator, initial, NodeLog::new("test"), outputs)
            .expect("engine");
        (e, seen)
    }

    fn ms(n: u64) -> Duration {
        Duration::from_millis(n)
    }

    fn level(d: &DiagnosticArray) -> u8 {
        d.status[0].level
    }

    fn speed(v: f64) -> Result<Float64, ReadError> {
        Ok(Float64 { data: v })
    }

    #[test]
    fn start_publishes_everything_and_values_equal_evaluate() {
        let (mut e, seen) = engine(&[], false);
        let t0 = Instant::now();
        e.step(t0);
        {
            let s = seen.borrow();
            assert_eq!((s.comfort.len(), s.rms.len(), s.modes.len()), (1, 1, 1));
            assert_eq!(s.modes[0].modes.len(), 23);
            assert_eq!(s.modes[0].load_fraction, 1.0);
            assert_eq!(level(&s.diagnostics[0]), DiagnosticStatus::OK);
        }
        e.on_sample(InputKind::Speed, speed(15.0), t0 + ms(10));
        e.on_sample(InputKind::Load, Ok(Float64 { data: 0.4 }), t0 + ms(20));
        e.step(t0 + ms(150));
        let s = seen.borrow();
        assert_eq!(
            s.inputs,
            [("/train/speed".into(), 15.0), ("/train/load".into(), 0.4)]
        );
        let c = s.comfort.last().expect("comfort");
        let r = s.rms.last().expect("rms");
        let mut ev = Evaluator::new(Config::mr73()).expect("evaluator");
        let report = ev
            .evaluate(OperatingPoint {
                speed_m_per_s: 15.0,
                load_fraction: 0.4,
            })
            .expect("evaluate");
        assert_eq!(
            c.governing_weighted_rms,
            report.point_vibration_total_value_m_per_s2
        );
        assert_eq!(c.comfort_class, report.comfort.class.code());
        assert_eq!(r.vertical.weighted_total, report.vertical.weighted.total);
        assert_eq!(r.pitch.band_total, report.pitch.band.total);
        assert!(!c.stale_input);
        // The load change republished the modes at the new load.
        assert_eq!(s.modes.len(), 2);
        assert_eq!(s.modes[1].load_fraction, 0.4);
        assert_eq!(s.evaluations, 2);
    }

    #[test]
    fn bad_input_warns_naming_the_value_and_keeps_the_last_good_point() {
        let (mut e, seen) = engine(&[], false);
        let t0 = Instant::now();
        e.step(t0);
        e.on_sample(InputKind::Speed, speed(10.0), t0 + ms(10));
        for bad in [f64::NAN, -2.0, 26.0, f64::INFINITY] {
            e.on_sample(InputKind::Speed, speed(bad), t0 + ms(20));
        }
        e.on_sample(InputKind::Load, Ok(Float64 { data: 9.0 }), t0 + ms(30));
        let unreadable = Err(ReadError::Deserialization {
            reason: "short".into(),
        });
        e.on_sample(InputKind::Speed, unreadable, t0 + ms(40));
        e.step(t0 + ms(150));
        let s = seen.borrow();
        let d = s.diagnostics.last().expect("diagnostics");
        assert_eq!(level(d), DiagnosticStatus::WARN);
        let msg = &d.status[0].message;
        assert!(
            msg.contains("rejected speed inf") && msg.contains("rejected load 9"),
            "{msg}"
        );
        let c = s.comfort.last().expect("comfort");
        assert_eq!((c.speed, c.load_fraction), (10.0, 1.0));
        let value = |k: &str| {
            d.status[0]
                .values
                .iter()
                .find(|kv| kv.key == k)
                .map(|kv| kv.value.clone())
        };
        assert_eq!(value("rejected_inputs").as_deref(), Some("5"));
        assert!(value("last_rejected_load").is_some_and(|v| v.starts_with("9 (")));
    }

    #[test]
    fn stale_speed_is_flagged_and_clears() {
        let stale = ("stale_timeout_s", ParameterValue::Double(2.0));
        let (mut e, seen) = engine(&[stale], false);
        let t0 = Instant::now();
        e.step(t0);
        e.step(t0 + ms(2500));
        {
            let s = seen.borrow();
            let d = s.diagnostics.last().expect("diagnostics");
            assert_eq!(level(d), DiagnosticStatus::STALE);
            assert!(d.status[0]
                .message
                .contains("no speed received on /train/speed yet"));
            assert!(s.comfort.last().is_some_and(|c| c.stale_input));
        }
        e.on_sample(InputKind::Speed, speed(5.0), t0 + ms(2600));
        e.step(t0 + ms(2700));
        let s = seen.borrow();
        assert_eq!(
            level(s.diagnostics.last().expect("d")),
            DiagnosticStatus::OK
        );
        assert!(s
            .comfort
            .last()
            .is_some_and(|c| !c.stale_input && c.speed == 5.0));
    }

    #[test]
    fn an_output_failure_is_an_error_diagnostic_not_a_stop() {
        let (mut e, seen) = engine(&[], true);
        let t0 = Instant::now();
        e.step(t0);
        e.step(t0 + Duration::from_secs(1));
        e.finish(StopSignal::Terminate);
        let s = seen.borrow();
        let d = s.diagnostics.last().expect("diagnostics");
        assert_eq!(level(d), DiagnosticStatus::ERROR);
        assert!(d.status[0].message.contains("disk full"));
        assert_eq!(s.comfort.len(), 2);
        assert!(s.finished);
    }

    #[test]
    fn unchanged_point_reuses_the_report() {
        let (mut e, seen) = engine(&[], false);
        let t0 = Instant::now();
        for i in 0..5 {
            e.step(t0 + Duration::from_secs(i));
        }
        assert_eq!(seen.borrow().comfort.len(), 5);
        assert_eq!(e.evaluations, 1);
    }

    // ---------------------------------------------------------- advice and exposure

    const HOUR_NS: i64 = 3_600_000_000_000;
    /// 2026-05-01 00:00 UTC, ns.
    const DAY_NS: i64 = 1_777_593_600_000_000_000;

    fn rel(a: f64, b: f64) -> f64 {
        if a == b {
            0.0
        } else {
            (a - b).abs() / a.abs().max(b.abs())
        }
    }

    fn clock(e: &mut Engine, ns: i64, at: Instant) {
        e.on_clock(
            Ok(Clock {
                clock: Time::from_nanos(ns),
            }),
            at,
        );
    }

    fn sim(extra: &[(&str, ParameterValue)]) -> (Engine, Rc<RefCell<Seen>>) {
        let mut params = vec![("use_sim_time", ParameterValue::Boolean(true))];
        params.extend(extra.iter().cloned());
        engine(&params, false)
    }

    #[test]
    fn advice_and_exposure_follow_every_evaluation_with_its_stamp() {
        let (mut e, seen) = engine(&[], false);
        let t0 = Instant::now();
        e.step(t0);
        e.on_sample(InputKind::Speed, speed(15.0), t0 + ms(10));
        e.step(t0 + ms(150));
        e.step(t0 + ms(1200));
        let s = seen.borrow();
        assert_eq!(
            (s.comfort.len(), s.advice.len(), s.exposure.len()),
            (3, 3, 3)
        );
        for ((c, a), x) in s.comfort.iter().zip(&s.advice).zip(&s.exposure) {
            assert_eq!(a.header, c.header);
            assert_eq!(x.header, c.header);
            assert_eq!(
                (a.current_speed, a.load_fraction),
                (c.speed, c.load_fraction)
            );
        }
        for (r, x) in s.rms.iter().zip(&s.exposure) {
            assert_eq!(x.current_weighted_rms, r.vertical.weighted_total);
        }
        // The first evaluation starts the period and adds nothing.
        assert_eq!(
            (s.exposure[0].a8, s.exposure[0].exposure_duration),
            (0.0, 0.0)
        );
        assert_eq!(s.exposure[0].period_start, s.comfort[0].header.stamp);
        // The advice "now" part is the evaluation's own report.
        assert_eq!(
            s.advice[1].predicted_weighted_rms_now,
            s.rms[1].vertical.weighted_total
        );
        assert_eq!(s.advice[1].wheel_frequency, s.rms[1].wheel_frequency);
        let values = &s.diagnostics.last().expect("diagnostics").status[0].values;
        assert!(values
            .iter()
            .any(|kv| kv.key == "advice_sweeps" && kv.value == "1"));
    }

    #[test]
    fn advice_excludes_the_resonance_speed_and_is_swept_only_on_load_change() {
        let (mut e, seen) = engine(&[], false);
        let t0 = Instant::now();
        e.step(t0);
        assert_eq!(e.advisor.runs(), 1);
        let radius = Config::mr73().vehicle.tyre.radius_m;
        let circumference = 2.0 * std::f64::consts::PI * radius;
        let (advice, modes) = {
            let s = seen.borrow();
            (s.advice[0].clone(), s.modes[0].clone())
        };
        let settings = AdviceSettings::default();
        // v* = 2πr·f_n/k of every lightly damped mode below 20 Hz inside the range.
        let mut resonances = Vec::new();
        for (i, m) in modes.modes.iter().enumerate() {
            if m.damping_ratio > settings.max_damping_ratio || m.natural_frequency > 20.0 {
                continue;
            }
            for k in 1..=settings.harmonics {
                let v = circumference * m.natural_frequency / k as f64;
                if (advice.range_min_speed..=advice.range_max_speed).contains(&v) {
                    resonances.push((v, i + 1, k, m.label.clone()));
                }
            }
        }
        assert!(resonances.len() >= 3, "{resonances:?}");
        for (v, ..) in &resonances {
            assert!(
                !(advice.band_min_speed..=advice.band_max_speed).contains(v),
                "band {}-{} m/s holds the resonance speed {v}",
                advice.band_min_speed,
                advice.band_max_speed
            );
        }
        // At the bogie vertical resonance speed (k = 1) the warning names that mode.
        let (v_star, number, _, label) = resonances
            .iter()
            .find(|r| r.2 == 1 && r.3.contains("bogie vertical") && r.0 < 25.0)
            .cloned()
            .expect("a bogie vertical resonance in range");
        for (i, v) in [v_star, 12.0, 13.0].into_iter().enumerate() {
            let at = t0 + ms(200 * (i as u64 + 1));
            e.on_sample(InputKind::Speed, speed(v), at);
            e.step(at + ms(150));
        }
        {
            let s = seen.borrow();
            let warned = &s.advice[1];
            assert_eq!(warned.current_speed, v_star);
            assert!(warned.resonance_warning && !warned.in_band);
            assert_eq!(warned.excited_mode.label, label);
            assert_eq!(
                (warned.excited_mode_number, warned.excited_harmonic),
                (number as u32, 1)
            );
            assert!(
                rel(
                    warned.excitation_frequency,
                    warned.excited_mode.natural_frequency
                ) < 1e-9
            );
        }
        // Speed changes never sweep again; a model load change does, small jitter does not.
        assert_eq!(e.advisor.runs(), 1);
        let at = t0 + ms(1000);
        e.on_sample(InputKind::Load, Ok(Float64 { data: 0.4 }), at);
        e.step(at + ms(150));
        e.on_sample(InputKind::Load, Ok(Float64 { data: 0.41 }), at + ms(300));
        e.step(at + ms(450));
        e.step(at + ms(1600));
        assert_eq!(e.advisor.runs(), 2);
        // The sweeps reuse the modal model the evaluation built: one per model load.
        assert_eq!(e.evaluator.decompositions(), 2);
        let s = seen.borrow();
        let last = s.advice.last().expect("advice");
        assert_eq!(last.load_fraction, 0.4);
        let mut fresh = Evaluator::new(Config::mr73()).expect("evaluator");
        let op = OperatingPoint {
            speed_m_per_s: 13.0,
            load_fraction: 0.4,
        };
        let want = crate::advice::advise_at(&mut fresh, op, &settings).expect("advise");
        assert_eq!(*last, RideAdvice::from_advice(last.header.clone(), &want));
    }

    /// Runs `steps` of (sim time after DAY_NS, speed) at 1.2 s intervals of process time; the
    /// exposure messages and the health rms of each step.
    fn exposure_run(
        extra: &[(&str, ParameterValue)],
        steps: &[(i64, f64)],
    ) -> (Engine, Vec<RideExposure>, Vec<f64>) {
        // These runs jump the clock by hours on purpose: allow up to a day per interval.
        let mut params = vec![("exposure_max_interval_s", ParameterValue::Double(86_400.0))];
        params.extend(extra.iter().cloned());
        let (mut e, seen) = sim(&params);
        let t0 = Instant::now();
        e.step(t0); // before the first /clock: stamps are zero, no exposure
        assert!(seen.borrow().exposure.is_empty());
        for (i, &(t_ns, v)) in steps.iter().enumerate() {
            let at = t0 + ms(1200 * (i as u64 + 1));
            clock(&mut e, DAY_NS + t_ns, at);
            e.on_sample(InputKind::Speed, speed(v), at);
            e.step(at);
        }
        let s = seen.borrow();
        assert_eq!(s.exposure.len(), steps.len());
        let a: Vec<f64> = s.rms[1..]
            .iter()
            .map(|r| r.vertical.weighted_total)
            .collect();
        (e, s.exposure.clone(), a)
    }

    #[test]
    fn constant_point_for_8_hours_gives_a8_equal_to_a_w() {
        let steps = [(5 * HOUR_NS, 15.0), (13 * HOUR_NS, 15.0)];
        let (_, x, a) = exposure_run(&[], &steps);
        assert!(a[0] > 0.1, "{a:?}");
        assert!(
            rel(x[1].a8, a[0]) < 1e-9,
            "A(8) {} vs a_w {}",
            x[1].a8,
            a[0]
        );
        assert!(rel(x[1].equivalent_weighted_rms, a[0]) < 1e-9);
        assert_eq!(x[1].exposure_duration, 8.0 * 3600.0);
        assert_eq!(x[1].period_start, Time::from_nanos(DAY_NS + 5 * HOUR_NS));
    }

    #[test]
    fn two_halves_give_the_energy_mean() {
        let steps = [(5 * HOUR_NS, 10.0), (9 * HOUR_NS, 5.0), (13 * HOUR_NS, 5.0)];
        let (_, x, a) = exposure_run(&[], &steps);
        let (a1, a2) = (a[0], a[1]);
        assert!(rel(a1, a2) > 0.2, "{a1} {a2}");
        let want = ((a1 * a1 + a2 * a2) / 2.0).sqrt();
        assert!(rel(x[2].a8, want) < 1e-9, "{} vs {want}", x[2].a8);
        // Halfway, only the first 4 h at a1 count (the interval before a step is at the old a_w).
        assert!(rel(x[1].a8, a1 / 2f64.sqrt()) < 1e-9);
        assert_eq!(x[1].current_weighted_rms, a2);
    }

    #[test]
    fn a_shift_start_inside_the_run_resets_the_exposure() {
        // Shift at 04:00 local, UTC-5: 09:00 UTC. 08:00 -> 11:00 UTC keeps 09:00 -> 11:00.
        let extra = [
            (
                "exposure_shift_start",
                ParameterValue::String("04:00".into()),
            ),
            ("exposure_utc_offset_s", ParameterValue::Double(-18000.0)),
        ];
        let steps = [
            (7 * HOUR_NS, 15.0),
            (8 * HOUR_NS, 15.0),
            (11 * HOUR_NS, 15.0),
        ];
        let (_, x, a) = exposure_run(&extra, &steps);
        assert!(rel(x[1].a8, a[0] * (1.0f64 / 8.0).sqrt()) < 1e-9);
        assert_eq!(x[1].period_start, x[0].period_start);
        assert_eq!(x[2].period_start, Time::from_nanos(DAY_NS + 9 * HOUR_NS));
        assert!(
            rel(x[2].a8, a[0] * (2.0f64 / 8.0).sqrt()) < 1e-9,
            "{}",
            x[2].a8
        );
        assert_eq!(x[2].exposure_duration, 2.0 * 3600.0);
    }

    #[test]
    fn time_going_back_adds_nothing_and_accumulation_goes_on() {
        let steps = [
            (5 * HOUR_NS, 15.0),
            (6 * HOUR_NS, 15.0),
            (5 * HOUR_NS + HOUR_NS / 2, 15.0), // the clock restarted 30 min earlier
            (6 * HOUR_NS + HOUR_NS / 2, 15.0),
        ];
        let (_, x, a) = exposure_run(&[], &steps);
        assert_eq!(x[2].a8, x[1].a8);
        assert_eq!(x[2].exposure_duration, 3600.0);
        assert!(rel(x[3].a8, a[0] * (2.0f64 / 8.0).sqrt()) < 1e-9);
        assert_eq!(x[3].exposure_duration, 7200.0);
    }
}
