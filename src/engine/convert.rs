//! Library results → ROS messages: [`RideReport`] → [`RideComfort`] and [`RideRms`], modes →
//! [`RideModes`], an [`Advice`] → [`RideAdvice`], an exposure snapshot → [`RideExposure`], and
//! the node's health → a `/diagnostics` [`DiagnosticArray`].
//!
//! How it fits: the node evaluates with [`crate::evaluate::Evaluator`] and converts here, so
//! every published number is the library's number, unchanged (tests compare field by field).
//! The comfort class follows the library's rule (`crate::comfort::assess`): the governing
//! value is the ISO 2631-1 point vibration total value at the operator floor point.

use std::time::Duration;

use ros2_client::builtin_interfaces::Time;

use crate::advice::Advice;
use crate::evaluate::{AxisMetrics, RideReport};
use crate::exposure::ExposureStatus;
use crate::modal::Mode as ModalMode;

use crate::engine::input::{InputState, Rejection};
use crate::msg::{
    AxisRms, DiagnosticArray, DiagnosticStatus, Header, KeyValue, Mode, RideAdvice, RideComfort,
    RideExposure, RideModes, RideRms,
};

/// A header with `stamp` and `frame_id`.
pub fn header(stamp: Time, frame_id: &str) -> Header {
    Header {
        stamp,
        frame_id: frame_id.to_string(),
    }
}

/// The comfort rating of `report`; `stale` marks an operating point whose speed is stale.
pub fn comfort(report: &RideReport, header: Header, stale: bool) -> RideComfort {
    let c = &report.comfort;
    RideComfort {
        header,
        governing_weighted_rms: report.point_vibration_total_value_m_per_s2,
        comfort_class: c.class.code(),
        comfort_label: c.class.label().to_string(),
        overlapping_labels: c
            .overlapping
            .iter()
            .map(|k| k.label().to_string())
            .collect(),
        worst_case_governing_weighted_rms: report.point_vibration_total_value_worst_case_m_per_s2,
        worst_case_comfort_class: report.worst_case_comfort.class.code(),
        worst_case_comfort_label: report.worst_case_comfort.class.label().to_string(),
        speed: report.operating_point.speed_m_per_s,
        load_fraction: report.operating_point.load_fraction,
        wheel_frequency: report.wheel_frequency_hz,
        stale_input: stale,
    }
}

/// The nine rms values of one axis.
pub fn axis(m: &AxisMetrics) -> AxisRms {
    AxisRms {
        overall_track: m.overall.track,
        overall_wheel: m.overall.wheel,
        overall_total: m.overall.total,
        weighted_track: m.weighted.track,
        weighted_wheel: m.weighted.wheel,
        weighted_total: m.weighted.total,
        band_track: m.band.track,
        band_wheel: m.band.wheel,
        band_total: m.band.total,
        overall_wheel_worst_case: m.overall.wheel_worst_case,
        overall_total_worst_case: m.overall.total_worst_case,
        weighted_wheel_worst_case: m.weighted.wheel_worst_case,
        weighted_total_worst_case: m.weighted.total_worst_case,
        band_wheel_worst_case: m.band.wheel_worst_case,
        band_total_worst_case: m.band.total_worst_case,
    }
}

/// The rms values of `report`.
pub fn rms(report: &RideReport, header: Header) -> RideRms {
    RideRms {
        header,
        vertical: axis(&report.vertical),
        roll: axis(&report.roll),
        pitch: axis(&report.pitch),
        point_vibration_total_value: report.point_vibration_total_value_m_per_s2,
        point_vibration_total_value_worst_case: report
            .point_vibration_total_value_worst_case_m_per_s2,
        speed: report.operating_point.speed_m_per_s,
        load_fraction: report.operating_point.load_fraction,
        wheel_frequency: report.wheel_frequency_hz,
    }
}

/// The modes of the model at `load_fraction`.
pub fn modes(load_fraction: f64, modes: &[ModalMode], header: Header) -> RideModes {
    RideModes {
        header,
        load_fraction,
        modes: modes
            .iter()
            .map(|m| Mode {
                label: m.label.clone(),
                natural_frequency: m.natural_frequency_hz,
                damped_frequency: m.damped_frequency_hz,
                damping_ratio: m.damping_ratio,
            })
            .collect(),
    }
}

/// Why the speed is stale.
#[derive(Debug, Clone, PartialEq)]
pub struct Stale<'a> {
    /// The speed topic.
    pub topic: &'a str,
    /// Age of the last valid speed; `None` if none arrived.
    pub age: Option<Duration>,
    /// The stale timeout.
    pub timeout: Duration,
}

/// What the node knows about its own health.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Health<'a> {
    /// The last evaluation or an output failed.
    pub error: Option<&'a str>,
    /// The speed is stale.
    pub stale: Option<Stale<'a>>,
    /// Rejected input values to report (at most one per input).
    pub rejections: Vec<&'a Rejection>,
}

/// Level and message: ERROR if something failed, else STALE if the speed is stale, else WARN
/// if an input is being rejected, else OK. The message mentions every condition present.
pub fn level_and_message(h: &Health<'_>) -> (u8, String) {
    let mut parts = Vec::new();
    if let Some(e) = h.error {
        parts.push(format!("error: {e}"));
    }
    if let Some(s) = &h.stale {
        parts.push(stale_text(s));
    }
    parts.extend(h.rejections.iter().map(|r| r.to_string()));
    let level = if h.error.is_some() {
        DiagnosticStatus::ERROR
    } else if h.stale.is_some() {
        DiagnosticStatus::STALE
    } else if !h.rejections.is_empty() {
        DiagnosticStatus::WARN
    } else {
        DiagnosticStatus::OK
    };
    let message = if parts.is_empty() {
        "OK".to_string()
    } else {
        parts.join("; ")
    };
    (level, message)
}

fn stale_text(s: &Stale<'_>) -> String {
    let timeout = s.timeout.as_secs_f64();
    match s.age {
        Some(age) => format!(
            "no speed on {} for {:.1} s (timeout {timeout} s)",
            s.topic,
            age.as_secs_f64()
        ),
        None => format!("no speed received on {} yet (timeout {timeout} s)", s.topic),
    }
}

/// The diagnostic values the node and bag replay share: operating point, input counts and
/// staleness, evaluations, and the latest result.
pub fn input_values(
    input: &InputState,
    now: std::time::Instant,
    stale_timeout: Duration,
    evaluations: u64,
    last_report: Option<&RideReport>,
) -> Vec<KeyValue> {
    let op = input.operating_point();
    let (rejected, accepted) = input.counts();
    let age = input
        .speed_age(now)
        .map_or("never".to_string(), |a| format!("{:.3}", a.as_secs_f64()));
    let mut v = vec![
        key_value("speed_m_per_s", op.speed_m_per_s),
        key_value("load_fraction", op.load_fraction),
        key_value("latest_load_fraction", input.latest_load()),
        key_value("speed_age_s", age),
        key_value("stale_timeout_s", stale_timeout.as_secs_f64()),
        key_value("accepted_inputs", accepted),
        key_value("rejected_inputs", rejected),
        key_value("evaluations", evaluations),
    ];
    if let Some(r) = last_report {
        v.push(key_value(
            "governing_weighted_rms_m_per_s2",
            r.point_vibration_total_value_m_per_s2,
        ));
        v.push(key_value("comfort_class", r.comfort.class.label()));
    }
    v
}

/// A key/value pair.
pub fn key_value(key: &str, value: impl ToString) -> KeyValue {
    KeyValue {
        key: key.to_string(),
        value: value.to_string(),
    }
}

/// The `/ride/advice` message of `advice` (its `now` part fills the current-speed fields;
/// without it they are zero and no warning is raised).
pub fn advice(header: Header, advice: &Advice) -> RideAdvice {
    let s = &advice.settings;
    let mut msg = RideAdvice {
        header,
        load_fraction: advice.load_fraction,
        range_min_speed: s.from_m_per_s,
        range_max_speed: s.to_m_per_s,
        band_min_speed: advice.band_min_m_per_s,
        band_max_speed: advice.band_max_m_per_s,
        best_speed: advice.best.speed_m_per_s,
        predicted_weighted_rms_best: advice.best.weighted_vertical_rms,
        predicted_weighted_rms_band_max: advice.band_max_rms,
        band_tolerance: s.band_tolerance,
        band_warning_free: advice.warning_free,
        resonance_margin: s.resonance_margin,
        ..RideAdvice::default()
    };
    if let Some(now) = &advice.now {
        msg.current_speed = now.speed_m_per_s;
        msg.predicted_weighted_rms_now = now.weighted_vertical_rms;
        msg.in_band = now.in_band;
        msg.wheel_frequency = now.wheel_frequency_hz;
        if let Some(r) = &now.resonance {
            msg.resonance_warning = true;
            msg.excited_mode = Mode {
                label: r.label.clone(),
                natural_frequency: r.natural_frequency_hz,
                damped_frequency: r.natural_frequency_hz
                    * (1.0 - r.damping_ratio * r.damping_ratio).max(0.0).sqrt(),
                damping_ratio: r.damping_ratio,
            };
            msg.excited_mode_number = u32::try_from(r.mode).unwrap_or(u32::MAX);
            msg.excited_harmonic = u32::try_from(r.harmonic).unwrap_or(u32::MAX);
            msg.excitation_frequency = r.excitation_hz;
        }
    }
    msg
}

/// The axes the health value of `/ride/exposure` includes (its `axes` field).
pub const EXPOSURE_AXES: &str = "z (Wk, k = 1)";

/// The `/ride/exposure` message of an exposure snapshot taken at the current rms
/// `current_weighted_rms`.
pub fn exposure(
    header: Header,
    period_start: Time,
    status: &ExposureStatus,
    current_weighted_rms: f64,
) -> RideExposure {
    RideExposure {
        header,
        period_start,
        exposure_duration: status.duration_s,
        current_weighted_rms,
        equivalent_weighted_rms: status.equivalent_rms,
        a8: status.a8,
        health_zone: status.health_zone.code(),
        caution_zone_lower: status.limits.caution_lower,
        caution_zone_upper: status.limits.caution_upper,
        eu_level: status.eu_level.code(),
        eu_action_value: status.limits.action_value,
        eu_limit_value: status.limits.limit_value,
        time_to_action_value: status.time_to_action_s.unwrap_or(-1.0),
        time_to_limit_value: status.time_to_limit_s.unwrap_or(-1.0),
        axes: EXPOSURE_AXES.to_string(),
    }
}

/// A `/diagnostics` array holding one status.
pub fn diagnostics(header: Header, status: DiagnosticStatus) -> DiagnosticArray {
    DiagnosticArray {
        header,
        status: vec![status],
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::evaluate::{Evaluator, OperatingPoint};
    use crate::params::Config;
    use std::time::Instant;

    fn report(speed: f64, load: f64) -> RideReport {
        let mut e = Evaluator::new(Config::mr73()).expect("evaluator");
        e.evaluate(OperatingPoint {
            speed_m_per_s: speed,
            load_fraction: load,
        })
        .expect("evaluate")
    }

    #[test]
    fn comfort_and_rms_carry_the_report_values() {
        let r = report(19.444, 0.6);
        let h = header(Time::from_nanos(7), "floor");
        let c = comfort(&r, h.clone(), true);
        assert_eq!(c.header, h);
        assert_eq!(
            c.governing_weighted_rms,
            r.point_vibration_total_value_m_per_s2
        );
        assert_eq!(c.governing_weighted_rms, r.comfort.governing_rms_m_per_s2);
        assert_eq!(c.comfort_class, r.comfort.class.code());
        assert_eq!(c.comfort_label, r.comfort.class.label());
        assert!(c.overlapping_labels.contains(&c.comfort_label));
        assert_eq!(c.overlapping_labels.len(), r.comfort.overlapping.len());
        assert_eq!((c.speed, c.load_fraction), (19.444, 0.6));
        assert_eq!(c.wheel_frequency, r.wheel_frequency_hz);
        assert!(c.stale_input);
        let m = rms(&r, h);
        assert_eq!(m.vertical.weighted_total, r.vertical.weighted.total);
        assert_eq!(m.vertical.overall_track, r.vertical.overall.track);
        assert_eq!(m.vertical.band_wheel, r.vertical.band.wheel);
        assert_eq!(m.roll.weighted_wheel, r.roll.weighted.wheel);
        assert_eq!(m.pitch.band_total, r.pitch.band.total);
        assert_eq!(
            m.point_vibration_total_value,
            r.point_vibration_total_value_m_per_s2
        );
        assert_eq!(m.wheel_frequency, r.wheel_frequency_hz);
        assert_eq!((m.speed, m.load_fraction), (19.444, 0.6));
    }

    #[test]
    fn modes_keep_order_and_values() {
        let mut e = Evaluator::new(Config::mr73()).expect("evaluator");
        let ms = e.modes(0.5).expect("modes").to_vec();
        let msg = modes(0.5, &ms, header(Time::ZERO, ""));
        assert_eq!(msg.load_fraction, 0.5);
        assert_eq!(msg.modes.len(), ms.len());
        for (a, b) in msg.modes.iter().zip(&ms) {
            assert_eq!(a.label, b.label);
            assert_eq!(a.natural_frequency, b.natural_frequency_hz);
            assert_eq!(a.damped_frequency, b.damped_frequency_hz);
            assert_eq!(a.damping_ratio, b.damping_ratio);
        }
    }

    #[test]
    fn health_levels() {
        let ok = Health::default();
        assert_eq!(level_and_message(&ok), (DiagnosticStatus::OK, "OK".into()));
        let r = Rejection {
            input: crate::engine::input::InputKind::Speed,
            value: f64::NAN,
            reason: "speed must be finite".into(),
            at: Instant::now(),
        };
        let warn = Health {
            rejections: vec![&r],
            ..Health::default()
        };
        let (level, msg) = level_and_message(&warn);
        assert_eq!(level, DiagnosticStatus::WARN);
        assert!(msg.contains("NaN") && msg.contains("speed"), "{msg}");
        let stale = Health {
            stale: Some(Stale {
                topic: "/train/speed",
                age: Some(Duration::from_millis(3500)),
                timeout: Duration::from_secs(2),
            }),
            ..warn.clone()
        };
        let (level, msg) = level_and_message(&stale);
        assert_eq!(level, DiagnosticStatus::STALE);
        assert!(
            msg.contains("/train/speed for 3.5 s") && msg.contains("NaN"),
            "{msg}"
        );
        let never = Stale {
            topic: "/s",
            age: None,
            timeout: Duration::from_secs(2),
        };
        assert!(stale_text(&never).contains("no speed received on /s yet"));
        let error = Health {
            error: Some("modal: failed"),
            ..stale
        };
        let (level, msg) = level_and_message(&error);
        assert_eq!(level, DiagnosticStatus::ERROR);
        assert!(msg.starts_with("error: modal: failed"), "{msg}");
    }

    #[test]
    fn diagnostics_array() {
        let status = DiagnosticStatus {
            level: DiagnosticStatus::WARN,
            name: "metro_ride: ride comfort".into(),
            message: "m".into(),
            hardware_id: "MR-73".into(),
            values: vec![key_value("speed_m_per_s", 12.5)],
        };
        let a = diagnostics(header(Time::from_nanos(1), "f"), status.clone());
        assert_eq!(a.status, vec![status]);
        assert_eq!(a.status[0].values[0].value, "12.5");
    }
}
