//! `metro_ride replay --check`: a bag's recorded outputs against the model and the node's
//! rules, message by message ([`check`]).
//!
//! How it fits: a live recording cannot be compared message by message with a replay: in the
//! live node, wall-clock jitter decides when evaluations happen (which sample was the latest
//! when the timer fired). So each recorded message is checked against what the node must have
//! published given the message's own inputs; this holds for a live recording and for a
//! replay's output alike, and the physics is deterministic:
//! - `/ride/comfort` and `/ride/rms`: re-evaluated AT THEIR OWN OPERATING POINT (the `speed`
//!   and `load_fraction` fields): every numeric field must agree to a relative tolerance, class
//!   and labels exactly.
//! - `/ride/exposure`: each message must follow from the one before it by the accumulation
//!   rule ([`dosimeter::expected_after`]: A(8)_k² · 8 h = A(8)_{k−1}² · 8 h + a_{k−1}² · (t_k −
//!   t_{k−1}) with t the header stamps and a the previous message's `current_weighted_rms`;
//!   nothing for a stamp going back; a restart when `period_start` changes), in `a8`,
//!   `exposure_duration`, `equivalent_weighted_rms`, the times to the EU values and the zones;
//!   and its `current_weighted_rms` must equal the re-evaluated weighted vertical rms at the
//!   operating point of the `/ride/rms` or `/ride/comfort` message with the same stamp.
//! - `/ride/advice`: each message must equal a new sweep at its `load_fraction`, assessed at its
//!   `current_speed` (the range, band tolerance and resonance margin as recorded in it, the
//!   sweep step and harmonics the node's defaults, see [`advisor::settings_of`]).
//!
//! - `/ride/measured`: the recorded IMU through the node's meter, window by window, and the
//!   predicted fields consistent with the rest of each message (the private `measured`
//!   submodule).
//! - `/ride/en12299`: the recorded IMU through the node's EN 12299 meter, reading by reading,
//!   in every field the IMU alone decides (the private `en12299` submodule).
//!
//! Both pair the recorded messages with the recomputed ones by position (the private `pairs`).
//!
//! Bags without advice, exposure or measured topics (older recordings, bags without an IMU)
//! are checked on what they hold. Sweeps and evaluations are cached per load and operating
//! point.

mod en12299;
mod measured;
mod pairs;

use std::collections::HashMap;
use std::path::Path;

use serde::de::DeserializeOwned;

use super::ReplayError;
use crate::advice::{advise, Advice};
use crate::bag::read::{read_messages, RawMessage};
use crate::bag::BagError;
use crate::engine::advisor;
use crate::engine::convert;
use crate::engine::dosimeter::{self, health_rms};
use crate::evaluate::{EvaluateError, Evaluator, OperatingPoint, RideReport};
use crate::msg::{
    from_cdr, Imu, RideAdvice, RideComfort, RideComfortEn12299, RideExposure, RideMeasured,
    RideRms, RosMessage,
};
use crate::node_config::settings::NodeSettings;

/// One compared field.
#[derive(Debug, Clone, PartialEq)]
pub struct Deviation {
    /// `topic[index].field`.
    pub field: String,
    /// Log time of the recorded message.
    pub log_time_ns: u64,
    /// The recorded value (as text for labels).
    pub recorded: String,
    /// The re-evaluated value.
    pub replayed: String,
    /// Relative deviation (infinite for a label or class mismatch).
    pub relative: f64,
}

/// The result of [`check`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CheckReport {
    /// Recorded comfort messages checked.
    pub comfort: usize,
    /// Recorded rms messages checked.
    pub rms: usize,
    /// Recorded advice messages checked.
    pub advice: usize,
    /// Recorded exposure messages checked.
    pub exposure: usize,
    /// Recorded measured windows checked.
    pub measured: usize,
    /// Recorded EN 12299 readings checked.
    pub en12299: usize,
    /// Fields compared.
    pub fields: usize,
    /// The worst deviations, worst first (at most `keep`).
    pub worst: Vec<Deviation>,
    /// Deviations above the tolerance.
    pub failures: usize,
    /// Where the bag was damaged, if it was (messages before it were checked).
    pub damage: Option<String>,
}

impl CheckReport {
    /// Whether every field is within the tolerance.
    pub fn passed(&self) -> bool {
        self.failures == 0
    }
}

fn relative(a: f64, b: f64) -> f64 {
    if a == b || (a.is_nan() && b.is_nan()) {
        return 0.0;
    }
    let scale = a.abs().max(b.abs());
    if scale == 0.0 {
        0.0
    } else {
        (a - b).abs() / scale
    }
}

/// Records the comparisons of one message into the report.
struct Compare<'a> {
    report: &'a mut CheckReport,
    tolerance: f64,
    keep: usize,
    prefix: String,
    log_time_ns: u64,
}

impl Compare<'_> {
    fn push(&mut self, field: &str, recorded: String, replayed: String, rel: f64) {
        self.report.fields += 1;
        // A NaN deviation is a failure too.
        if rel.is_nan() || rel > self.tolerance {
            self.report.failures += 1;
        }
        let w = &mut self.report.worst;
        if w.len() < self.keep || w.last().is_some_and(|d| rel > d.relative || rel.is_nan()) {
            w.push(Deviation {
                field: format!("{}.{field}", self.prefix),
                log_time_ns: self.log_time_ns,
                recorded,
                replayed,
                relative: rel,
            });
            w.sort_by(|a, b| b.relative.total_cmp(&a.relative));
            w.truncate(self.keep);
        }
    }
    fn num(&mut self, field: &str, a: f64, b: f64) {
        self.push(field, format!("{a:e}"), format!("{b:e}"), relative(a, b));
    }
    fn text(&mut self, field: &str, a: String, b: String) {
        let rel = if a == b { 0.0 } else { f64::INFINITY };
        self.push(field, a, b, rel);
    }
}

/// Checks every `/ride/comfort`, `/ride/rms`, `/ride/advice`, `/ride/exposure` and
/// `/ride/measured` message of `bag` (on `settings`' topics) as the module documentation says.
/// Keeps the `keep` worst deviations.
pub fn check(
    bag: &Path,
    evaluator: &mut Evaluator,
    settings: &NodeSettings,
    tolerance: f64,
    keep: usize,
) -> Result<CheckReport, ReplayError> {
    let t = &settings.topics;
    let mut c = Checker {
        evaluator,
        settings,
        tolerance,
        keep,
        reports: HashMap::new(),
        sweeps: HashMap::new(),
        stamped: HashMap::new(),
        report: CheckReport::default(),
    };
    let mut exposures = Vec::new();
    let mut measured =
        measured::MeasuredCheck::new(settings).map_err(crate::engine::EngineError::from)?;
    let mut en12299 =
        en12299::En12299Check::new(settings).map_err(crate::engine::EngineError::from)?;
    for item in read_messages(bag) {
        let msg = match item {
            Ok(m) => m,
            Err(BagError::Damaged { damage, .. }) => {
                c.report.damage = Some(damage.to_string());
                break;
            }
            Err(e) => return Err(e.into()),
        };
        let topic = msg.topic();
        if topic == t.comfort {
            c.comfort(msg.log_time_ns, decode(&msg)?)?;
        } else if topic == t.rms {
            c.rms(msg.log_time_ns, decode(&msg)?)?;
        } else if topic == t.advice {
            c.advice(msg.log_time_ns, decode(&msg)?)?;
        } else if topic == t.exposure {
            // Checked after the pass: each needs the rms or comfort message of its stamp.
            exposures.push((msg.log_time_ns, decode::<RideExposure>(&msg)?));
        } else if topic == t.imu {
            let imu = decode::<Imu>(&msg)?;
            measured.imu(&imu);
            en12299.imu(&imu);
        } else if topic == t.measured {
            measured.window(msg.log_time_ns, decode::<RideMeasured>(&msg)?);
        } else if topic == t.en12299 {
            en12299.reading(msg.log_time_ns, decode::<RideComfortEn12299>(&msg)?);
        }
    }
    if c.report.comfort + c.report.rms == 0 {
        return Err(ReplayError::Empty(format!(
            "{}: no {} or {} message to check",
            bag.display(),
            t.comfort,
            t.rms
        )));
    }
    c.exposures(&exposures)?;
    measured.finish(&mut c.report, tolerance, keep, &t.measured);
    c.report.measured = measured.recorded();
    en12299.finish(&mut c.report, tolerance, keep, &t.en12299);
    c.report.en12299 = en12299.recorded();
    Ok(c.report)
}

fn decode<T: DeserializeOwned + RosMessage>(msg: &RawMessage) -> Result<T, BagError> {
    from_cdr(&msg.data).map_err(|e| BagError::Payload {
        topic: msg.topic().to_owned(),
        log_time_ns: msg.log_time_ns,
        type_name: T::TYPE_NAME.to_owned(),
        reason: e.to_string(),
    })
}

/// Key of an operating point in the evaluation cache.
fn op_key(op: OperatingPoint) -> (u64, u64) {
    (op.speed_m_per_s.to_bits(), op.load_fraction.to_bits())
}

/// The check's state: caches, the operating point of each stamp, the report so far.
struct Checker<'a> {
    evaluator: &'a mut Evaluator,
    settings: &'a NodeSettings,
    tolerance: f64,
    keep: usize,
    reports: HashMap<(u64, u64), RideReport>,
    sweeps: HashMap<[u64; 5], Advice>,
    /// Operating point of the comfort/rms messages of each header stamp (ns).
    stamped: HashMap<i64, OperatingPoint>,
    report: CheckReport,
}

impl Checker<'_> {
    fn eval(&mut self, op: OperatingPoint) -> Result<RideReport, EvaluateError> {
        if let Some(r) = self.reports.get(&op_key(op)) {
            return Ok(r.clone());
        }
        let r = self.evaluator.evaluate(op)?;
        self.reports.insert(op_key(op), r.clone());
        Ok(r)
    }

    fn compare(&mut self, topic: &str, index: usize, log_time_ns: u64) -> Compare<'_> {
        Compare {
            prefix: format!("{topic}[{index}]"),
            report: &mut self.report,
            tolerance: self.tolerance,
            keep: self.keep,
            log_time_ns,
        }
    }

    fn comfort(&mut self, t: u64, rec: RideComfort) -> Result<(), ReplayError> {
        let op = OperatingPoint {
            speed_m_per_s: rec.speed,
            load_fraction: rec.load_fraction,
        };
        self.stamped.insert(rec.header.stamp.to_nanos(), op);
        let rep = convert::comfort(&self.eval(op)?, rec.header.clone(), rec.stale_input);
        let settings = self.settings;
        let mut c = self.compare(&settings.topics.comfort, self.report.comfort, t);
        c.num(
            "governing_weighted_rms",
            rec.governing_weighted_rms,
            rep.governing_weighted_rms,
        );
        c.num("wheel_frequency", rec.wheel_frequency, rep.wheel_frequency);
        c.text(
            "comfort_class",
            rec.comfort_class.to_string(),
            rep.comfort_class.to_string(),
        );
        c.text("comfort_label", rec.comfort_label, rep.comfort_label);
        c.text(
            "overlapping_labels",
            rec.overlapping_labels.join(","),
            rep.overlapping_labels.join(","),
        );
        c.num(
            "worst_case_governing_weighted_rms",
            rec.worst_case_governing_weighted_rms,
            rep.worst_case_governing_weighted_rms,
        );
        c.text(
            "worst_case_comfort_class",
            rec.worst_case_comfort_class.to_string(),
            rep.worst_case_comfort_class.to_string(),
        );
        c.text(
            "worst_case_comfort_label",
            rec.worst_case_comfort_label,
            rep.worst_case_comfort_label,
        );
        self.report.comfort += 1;
        Ok(())
    }

    fn rms(&mut self, t: u64, rec: RideRms) -> Result<(), ReplayError> {
        let op = OperatingPoint {
            speed_m_per_s: rec.speed,
            load_fraction: rec.load_fraction,
        };
        self.stamped.insert(rec.header.stamp.to_nanos(), op);
        let rep = convert::rms(&self.eval(op)?, rec.header.clone());
        let settings = self.settings;
        let mut c = self.compare(&settings.topics.rms, self.report.rms, t);
        for (name, a, b) in [
            ("vertical", &rec.vertical, &rep.vertical),
            ("roll", &rec.roll, &rep.roll),
            ("pitch", &rec.pitch, &rep.pitch),
        ] {
            for (f, x, y) in [
                ("overall_track", a.overall_track, b.overall_track),
                ("overall_wheel", a.overall_wheel, b.overall_wheel),
                ("overall_total", a.overall_total, b.overall_total),
                ("weighted_track", a.weighted_track, b.weighted_track),
                ("weighted_wheel", a.weighted_wheel, b.weighted_wheel),
                ("weighted_total", a.weighted_total, b.weighted_total),
                ("band_track", a.band_track, b.band_track),
                ("band_wheel", a.band_wheel, b.band_wheel),
                ("band_total", a.band_total, b.band_total),
                (
                    "overall_wheel_worst_case",
                    a.overall_wheel_worst_case,
                    b.overall_wheel_worst_case,
                ),
                (
                    "overall_total_worst_case",
                    a.overall_total_worst_case,
                    b.overall_total_worst_case,
                ),
                (
                    "weighted_wheel_worst_case",
                    a.weighted_wheel_worst_case,
                    b.weighted_wheel_worst_case,
                ),
                (
                    "weighted_total_worst_case",
                    a.weighted_total_worst_case,
                    b.weighted_total_worst_case,
                ),
                (
                    "band_wheel_worst_case",
                    a.band_wheel_worst_case,
                    b.band_wheel_worst_case,
                ),
                (
                    "band_total_worst_case",
                    a.band_total_worst_case,
                    b.band_total_worst_case,
                ),
            ] {
                c.num(&format!("{name}.{f}"), x, y);
            }
        }
        c.num(
            "point_vibration_total_value",
            rec.point_vibration_total_value,
            rep.point_vibration_total_value,
        );
        c.num(
            "point_vibration_total_value_worst_case",
            rec.point_vibration_total_value_worst_case,
            rep.point_vibration_total_value_worst_case,
        );
        c.num("wheel_frequency", rec.wheel_frequency, rep.wheel_frequency);
        self.report.rms += 1;
        Ok(())
    }

    /// The message the node must have published for `rec` (see [`advisor::settings_of`]),
    /// or why none can be made (bad settings in the message).
    fn expected_advice(
        &mut self,
        rec: &RideAdvice,
    ) -> Result<Result<RideAdvice, String>, ReplayError> {
        let s = advisor::settings_of(rec, &self.settings.advice);
        let key = [
            rec.load_fraction.to_bits(),
            s.from_m_per_s.to_bits(),
            s.to_m_per_s.to_bits(),
            s.band_tolerance.to_bits(),
            s.resonance_margin.to_bits(),
        ];
        if !self.sweeps.contains_key(&key) {
            match advise(self.evaluator, rec.load_fraction, &s) {
                Ok(a) => self.sweeps.insert(key, a),
                Err(e) => return Ok(Err(e.to_string())),
            };
        }
        let report = self.eval(OperatingPoint {
            speed_m_per_s: rec.current_speed,
            load_fraction: rec.load_fraction,
        })?;
        let Some(advice) = self.sweeps.get_mut(&key) else {
            return Ok(Err("no sweep".into()));
        };
        Ok(Ok(advisor::message_of(advice, &report, rec.header.clone())))
    }

    fn advice(&mut self, t: u64, rec: RideAdvice) -> Result<(), ReplayError> {
        let want = self.expected_advice(&rec)?;
        let settings = self.settings;
        let mut c = self.compare(&settings.topics.advice, self.report.advice, t);
        match want {
            Ok(want) => compare_advice(&mut c, &rec, &want),
            Err(e) => c.text("sweep", "recorded".into(), e),
        }
        self.report.advice += 1;
        Ok(())
    }

    fn exposures(&mut self, list: &[(u64, RideExposure)]) -> Result<(), ReplayError> {
        let mut prev: Option<&RideExposure> = None;
        for (t, rec) in list {
            let stamp = rec.header.stamp.to_nanos();
            let now = match self.stamped.get(&stamp).copied() {
                Some(op) => Some(health_rms(&self.eval(op)?)),
                None => None,
            };
            let max_interval_s = self.settings.exposure.max_interval_s;
            let want = prev.map(|p| dosimeter::expected_after(p, rec, max_interval_s));
            let topics = &self.settings.topics;
            let missing = format!(
                "no {} or {} message stamped {stamp} ns",
                topics.rms, topics.comfort
            );
            let settings = self.settings;
            let mut c = self.compare(&settings.topics.exposure, self.report.exposure, *t);
            match now {
                Some(a) => c.num("current_weighted_rms", rec.current_weighted_rms, a),
                None => c.text(
                    "current_weighted_rms",
                    format!("{:e}", rec.current_weighted_rms),
                    missing,
                ),
            }
            match want {
                Some(Ok(want)) => compare_exposure(&mut c, rec, &want),
                Some(Err(e)) => c.text("a8", format!("{:e}", rec.a8), e.to_string()),
                None => {}
            }
            self.report.exposure += 1;
            prev = Some(rec);
        }
        Ok(())
    }
}

fn compare_exposure(c: &mut Compare<'_>, rec: &RideExposure, want: &RideExposure) {
    for (f, a, b) in [
        ("a8", rec.a8, want.a8),
        (
            "exposure_duration",
            rec.exposure_duration,
            want.exposure_duration,
        ),
        (
            "equivalent_weighted_rms",
            rec.equivalent_weighted_rms,
            want.equivalent_weighted_rms,
        ),
        (
            "time_to_action_value",
            rec.time_to_action_value,
            want.time_to_action_value,
        ),
        (
            "time_to_limit_value",
            rec.time_to_limit_value,
            want.time_to_limit_value,
        ),
    ] {
        c.num(f, a, b);
    }
    c.text(
        "health_zone",
        rec.health_zone.to_string(),
        want.health_zone.to_string(),
    );
    c.text(
        "eu_level",
        rec.eu_level.to_string(),
        want.eu_level.to_string(),
    );
    c.text("axes", rec.axes.clone(), want.axes.clone());
}

/// The numbers of an advice message that a sweep determines.
fn advice_numbers(m: &RideAdvice) -> [(&'static str, f64); 11] {
    [
        ("band_min_speed", m.band_min_speed),
        ("band_max_speed", m.band_max_speed),
        ("best_speed", m.best_speed),
        ("predicted_weighted_rms_best", m.predicted_weighted_rms_best),
        (
            "predicted_weighted_rms_band_max",
            m.predicted_weighted_rms_band_max,
        ),
        ("predicted_weighted_rms_now", m.predicted_weighted_rms_now),
        ("wheel_frequency", m.wheel_frequency),
        (
            "excited_mode.natural_frequency",
            m.excited_mode.natural_frequency,
        ),
        (
            "excited_mode.damped_frequency",
            m.excited_mode.damped_frequency,
        ),
        ("excited_mode.damping_ratio", m.excited_mode.damping_ratio),
        ("excitation_frequency", m.excitation_frequency),
    ]
}

/// The flags, labels and counts of an advice message, as text.
fn advice_labels(m: &RideAdvice) -> [(&'static str, String); 6] {
    [
        ("band_warning_free", m.band_warning_free.to_string()),
        ("in_band", m.in_band.to_string()),
        ("resonance_warning", m.resonance_warning.to_string()),
        ("excited_mode.label", m.excited_mode.label.clone()),
        ("excited_mode_number", m.excited_mode_number.to_string()),
        ("excited_harmonic", m.excited_harmonic.to_string()),
    ]
}

fn compare_advice(c: &mut Compare<'_>, rec: &RideAdvice, want: &RideAdvice) {
    for ((f, a), (_, b)) in advice_numbers(rec).into_iter().zip(advice_numbers(want)) {
        c.num(f, a, b);
    }
    for ((f, a), (_, b)) in advice_labels(rec).into_iter().zip(advice_labels(want)) {
        c.text(f, a, b);
    }
}
