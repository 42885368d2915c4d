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
//! the diagnostics (built in `diagnostics.rs`), whose level comes from
//! [`convert::level_and_message`]. The start-up log lines are in `start_log.rs`. Bag replay
//! (`metro_ride replay`) drives this engine on the bag's log times, so its messages are the
//! node's. The floor IMU goes through [`measured`] (`RideMeasured` per window) and
//! [`en12299`] (`RideComfortEn12299` per second of its stamps); every IMU (floor and bogies)
//! and every accepted speed go through [`tyres`] (`RideTyres` every `tyres.period_s` of
//! stamps). Failures never stop the engine: they become ERROR diagnostics and one log line per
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
mod diagnostics;
pub mod dosimeter;
pub mod en12299;
pub mod input;
pub mod logging;
pub mod measured;
pub mod outputs;
mod reconfigure;
mod start_log;
pub mod synthetic_imu;
pub mod tyres;

use std::time::{Duration, Instant};

use ros2_client::builtin_interfaces::Time;
use ros2_client::ReadError;

use crate::evaluate::{EvaluateError, Evaluator, OperatingPoint, RideReport};
use crate::exposure::ExposureError;
use crate::shutdown::StopSignal;

use crate::engine::advisor::Advisor;
use crate::engine::clock::TimeSource;
use crate::engine::dosimeter::{Dosimeter, Interval};
use crate::engine::en12299::En12299Side;
use crate::engine::input::{Accepted, Due, InputKind, InputState, Reason, Rejection};
use crate::engine::logging::{site, NodeLog, Site, Throttle};
use crate::engine::measured::MeasuredSide;
use crate::engine::outputs::{Evaluation, Fanout, Message, OutputError, Outputs, Record};
use crate::engine::tyres::{Intake, TyreSide};
use crate::meter::stream::Restart;
use crate::meter::{MeterError, Pushed};
use crate::msg::{Clock, Float64, Header, Imu};
use crate::node_config::settings::NodeSettings;
use crate::response::ImuSite;

/// Everything the loop updates: model, input state, clock, log and outputs.
pub struct Engine {
    settings: NodeSettings,
    evaluator: Evaluator,
    input: InputState,
    advisor: Advisor,
    dosimeter: Dosimeter,
    measured: MeasuredSide,
    en12299: En12299Side,
    tyres: TyreSide,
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
    /// IMU trouble (drop bursts, gaps, unsupported rates): one line per second at most.
    imu_log: Throttle,
    /// Whether the latest measured window was a suspected defect.
    defect_suspected: bool,
    /// The tyres flagged by the latest estimate, as said in the log.
    tyres_flagged: Option<String>,
    /// The latest tyre estimate failure logged.
    logged_tyres_error: Option<String>,
    /// The "rebuilt the modal model" INFO: one per second at most.
    rebuild_log: Throttle,
    /// Whether the diagnostics carry the wall-clock durations (`last_evaluation_ms`,
    /// `last_advice_sweep_ms`); bag replay leaves them out so that its output depends only on
    /// the bag.
    wall_clock_values: bool,
}

/// Why an engine cannot start: settings that the parameter checks let through but a part
/// refuses.
#[derive(Debug, thiserror::Error)]
pub enum EngineError {
    /// The exposure limits.
    #[error(transparent)]
    Exposure(#[from] ExposureError),
    /// The IMU meter's settings.
    #[error("IMU meter: {0}")]
    Meter(#[from] MeterError),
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
    ) -> Result<Engine, EngineError> {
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
    ) -> Result<Engine, EngineError> {
        let input = InputState::new(settings.timing, settings.thresholds, initial, now);
        Ok(Engine {
            advisor: Advisor::new(settings.advice),
            dosimeter: Dosimeter::new(&settings.exposure)?,
            measured: MeasuredSide::new(settings.measured)?,
            en12299: En12299Side::new(settings.measured.gap_limit_s)?,
            tyres: TyreSide::new(settings.tyres, &evaluator, initial.load_fraction),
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
            imu_log: Throttle::new(LOG_THROTTLE),
            defect_suspected: false,
            tyres_flagged: None,
            logged_tyres_error: None,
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

    /// Logs at INFO with the node's time, as written at `site`.
    pub fn info(&self, site: Site, text: &str) {
        self.log.info(site, self.time.now(), text);
    }

    /// Logs at WARN, at most once per second across calls, as written at `site`.
    pub fn warn_throttled(&mut self, site: Site, text: &str) {
        if self.read_error_log.allow(Instant::now()).is_some() {
            self.log.warn(site, self.time.now(), text);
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
        match offered {
            Err(rejection) => self.log_rejection(&rejection, now),
            Ok(Accepted::LoadChanged { to, .. }) => self.tyres.on_load(to, now),
            Ok(Accepted::Value) if kind == InputKind::Speed => {
                let speed = self.input.operating_point().speed_m_per_s;
                self.tyres.on_speed(speed, now);
            }
            Ok(Accepted::Value) => {}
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
            self.log.warn(site!(), self.time.now(), &text);
        }
    }

    fn read_error(&mut self, what: &str, e: &str, now: Instant) {
        if self.read_error_log.allow(now).is_some() {
            self.log.warn(
                site!(),
                self.time.now(),
                &format!("cannot read a {what} sample: {e}"),
            );
        }
    }

    /// One IMU message (or a read error), received at `now`: through the meter, and the
    /// window's `RideMeasured` when it closed one; through the EN 12299 meter, and a
    /// `RideComfortEn12299` per reading it closed.
    pub fn on_imu(&mut self, r: Result<Imu, ReadError>, now: Instant) {
        let msg = match r {
            Ok(msg) => msg,
            Err(e) => return self.read_error("IMU", &e.to_string(), now),
        };
        let record = Record {
            topic: &self.settings.topics.imu,
            wall_time: Time::now(),
            message: Message::Imu(&msg),
        };
        let result = self.outputs.received(&record);
        self.note_output(result);
        let (outcome, window) = self.measured.on_imu(&msg, &self.settings.frame_id);
        self.log_imu(&outcome, now);
        if let Some(measured) = window {
            self.note_defect(&measured.status_text, measured.status);
            self.emit(Message::Measured(&measured));
        }
        for comfort in self.en12299.on_imu(&msg, &self.settings.frame_id) {
            self.emit(Message::En12299(&comfort));
        }
        self.track_tyres(ImuSite::Floor, &msg, now);
    }

    /// One message (or a read error) of the IMU at `site`, received at `now`: the floor's goes
    /// to [`on_imu`](Self::on_imu); a bogie's only to the tyre estimate.
    pub fn on_site_imu(&mut self, site: ImuSite, r: Result<Imu, ReadError>, now: Instant) {
        let topic = match site {
            ImuSite::Floor => return self.on_imu(r, now),
            ImuSite::BogieFront => &self.settings.topics.bogie_front_imu,
            ImuSite::BogieRear => &self.settings.topics.bogie_rear_imu,
        };
        let msg = match r {
            Ok(msg) => msg,
            Err(e) => {
                let what = format!("{} IMU", site.name());
                return self.read_error(&what, &e.to_string(), now);
            }
        };
        let record = Record {
            topic,
            wall_time: Time::now(),
            message: Message::Imu(&msg),
        };
        let result = self.outputs.received(&record);
        self.note_output(result);
        self.track_tyres(site, &msg, now);
    }

    /// The sample into the tyres' tracker, and the estimate when one is due.
    fn track_tyres(&mut self, site: ImuSite, msg: &Imu, now: Instant) {
        let (intake, due) = self.tyres.on_imu(site, msg, now);
        // The floor's drops are said by the meter's log line (the same rule).
        if site != ImuSite::Floor {
            let topic = match site {
                ImuSite::BogieFront => &self.settings.topics.bogie_front_imu,
                _ => &self.settings.topics.bogie_rear_imu,
            };
            let text = match intake {
                Intake::Dropped {
                    reason,
                    first_in_burst: true,
                } => Some(format!(
                    "IMU on {topic}: sample dropped ({reason:?} stamp), counted"
                )),
                Intake::Accepted { bad_values } if bad_values > 0 => Some(format!(
                    "IMU on {topic}: {bad_values} non-finite value(s), taken as absent for that revolution, counted"
                )),
                _ => None,
            };
            if let Some(text) = text {
                if self.imu_log.allow(now).is_some() {
                    self.log.warn(site!(), self.time.now(), &text);
                }
            }
        }
        if !due {
            return;
        }
        let estimate = self
            .tyres
            .estimate(&mut self.evaluator, &self.settings.frame_id);
        match (estimate, self.tyres.error().map(str::to_string)) {
            (Some(msg), _) => {
                self.logged_tyres_error = None;
                self.note_tyres();
                self.emit(Message::Tyres(&msg));
            }
            (None, Some(error)) => {
                if self.logged_tyres_error.as_deref() != Some(error.as_str()) {
                    let text = format!(
                        "{error} (the previous estimate on {} stays the latest)",
                        self.settings.topics.tyres
                    );
                    self.log.warn(site!(), self.time.now(), &text);
                    self.logged_tyres_error = Some(error);
                }
            }
            (None, None) => {}
        }
    }

    /// Logs a change of the flagged tyres.
    fn note_tyres(&mut self) {
        let flagged = self.tyres.flagged_text();
        if flagged == self.tyres_flagged {
            return;
        }
        match &flagged {
            Some(text) => self.log.warn(site!(), self.time.now(), text),
            None => self
                .log
                .info(site!(), self.time.now(), "tyres: no tyre flagged any more"),
        }
        self.tyres_flagged = flagged;
    }

    fn log_imu(&mut self, outcome: &Pushed, now: Instant) {
        let topic = &self.settings.topics.imu;
        let text = match outcome {
            Pushed::Buffered | Pushed::Accepted { .. } => return,
            Pushed::Started { rate_hz } => {
                let text = format!("IMU on {topic} at {rate_hz:.1} Hz: the meter runs");
                return self.log.info(site!(), self.time.now(), &text);
            }
            Pushed::Dropped {
                first_in_burst: false,
                ..
            } => return,
            Pushed::Dropped { reason, .. } => {
                format!("IMU on {topic}: sample dropped ({reason:?} stamp), counted")
            }
            Pushed::Restarted(Restart::Gap { gap_s }) => {
                format!("IMU on {topic}: {gap_s:.3} s without samples; the weighting filters start again")
            }
            Pushed::Restarted(Restart::RateChange { from_hz, to_hz }) => {
                format!("IMU on {topic}: rate changed from {from_hz:.1} to {to_hz:.1} Hz; the filters are designed again")
            }
            Pushed::RateUnsupported { rate_hz } => {
                let why = match crate::meter::filter::check_rate(*rate_hz) {
                    Err(e) => e.to_string(),
                    Ok(()) => format!("the weighting filters cannot hold their stated bound at rate_hz = {rate_hz} Hz"),
                };
                let text = format!("IMU on {topic}: the header stamps give a sample rate the meter refuses: {why}; samples are not measured until the rate changes");
                // Said once per refusal (not per sample), so never lost to the throttle.
                return self.log.warn(site!(), self.time.now(), &text);
            }
            Pushed::RateUnstable { rate_hz } => {
                let text = format!(
                    "IMU on {topic}: the header stamps' rate changed {} times in a row within {} samples each (latest {rate_hz:.3} Hz): the rate is refused as unstable; samples are not measured until {} intervals in a row are regular",
                    crate::meter::MAX_QUICK_RATE_CHANGES,
                    crate::meter::STABLE_SAMPLES,
                    crate::meter::STABLE_SAMPLES
                );
                return self.log.warn(site!(), self.time.now(), &text);
            }
            Pushed::IntervalsAboveGapLimit {
                interval_s,
                gap_limit_s,
            } => {
                let text = format!("IMU on {topic}: the header stamps are {interval_s:.3} s apart, more than gap_limit_s = {gap_limit_s} s, so every sample is a gap and no rate can be learnt; samples are not measured (gap_limit_s must exceed the IMU's period)");
                return self.log.warn(site!(), self.time.now(), &text);
            }
            Pushed::Refused => return,
        };
        if self.imu_log.allow(now).is_some() {
            self.log.warn(site!(), self.time.now(), &text);
        }
    }

    /// Logs the start and the end of a suspected defect.
    fn note_defect(&mut self, text: &str, status: u8) {
        let suspected = status == crate::msg::RideMeasured::STATUS_DEFECT_SUSPECTED;
        if suspected == self.defect_suspected {
            return;
        }
        self.defect_suspected = suspected;
        if suspected {
            self.log.warn(site!(), self.time.now(), text);
        } else {
            let line = format!("measured vibration: {text}");
            self.log.info(site!(), self.time.now(), &line);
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
                        self.log
                            .warn(site!(), self.time.now(), &refused.to_string());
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
                // Computed again only when the point moved (a spectra evaluation's cost).
                if !self.en12299.predicted_at(op) {
                    let predicted = crate::compare::en12299::predict(&mut self.evaluator, op);
                    if let Err(e) = &predicted {
                        problem = problem.or(Some(format!("EN 12299 prediction at {op:?}: {e}")));
                    }
                    self.en12299.on_prediction(op, predicted.ok());
                }
                match problem {
                    None => self.clear_eval_error(),
                    Some(text) => self.set_eval_error(text),
                }
                self.measured.on_report(&report);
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
            site!(),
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
                site!(),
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
                site!(),
                stamp,
                &format!(
                    "time went back {seconds:.3} s (a restarted /clock?): that interval adds no exposure; accumulating from the new time"
                ),
            ),
            Interval::Reset { previous_a8, .. } => self.log.info(
                site!(),
                stamp,
                &format!(
                    "shift start: a new exposure period begins (A(8) of the period that ended: {previous_a8:.4} m/s²)"
                ),
            ),
            Interval::Gap { seconds } => self.log.warn(
                site!(),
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
            Message::Measured(_) => &t.measured,
            Message::En12299(_) => &t.en12299,
            Message::Tyres(_) => &t.tyres,
            Message::Imu(_) => &t.imu,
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
                self.log.error(site!(), self.time.now(), &text);
                self.logged_output_error = Some(text.clone());
            }
            self.output_error = Some(text);
        }
    }

    fn set_eval_error(&mut self, text: String) {
        if self.eval_error.as_deref() != Some(text.as_str()) {
            self.log.error(site!(), self.time.now(), &text);
        }
        self.eval_error = Some(text);
    }

    fn clear_eval_error(&mut self) {
        if self.eval_error.take().is_some() {
            self.log
                .info(site!(), self.time.now(), "evaluation works again");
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
            self.log.warn(site!(), stamp, &text);
        } else {
            self.log.info(site!(), stamp, &text);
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
            site!(),
            self.time.now(),
            &format!("{}: shutting down", signal.name()),
        );
        let result = self.outputs.finish();
        if let Err(e) = result {
            self.log.error(site!(), self.time.now(), &e.to_string());
        }
    }
}

#[cfg(test)]
mod tests;
