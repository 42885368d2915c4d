//! The node as a comfort meter, end to end without DDS: synthetic IMU records made from the
//! model (sensor_msgs/Imu, as `--demo` and `metro_ride synth` send them) through the engine's
//! meter, against the engine's own prediction for the same window.
//!
//! Tolerances. A healthy record's measured weighted mean square must be the predicted expected
//! value within 3σ of its sampling spread (docs/synthetic.md "Tolerance", the same statistics
//! `synthetic_signals.rs` checks the record's FFT with) plus the meter's gain error: its
//! digital Wk is within 0.7 % of |W(f)| over the record's 0.5-20 Hz band at 200 Hz
//! (docs/meter.md), 1.4 % on a mean square. A wheel with four times its out-of-roundness must
//! raise the WARN after the hold time and name the harmonic it put the excess on.

#[path = "common/synthetic_stats.rs"]
mod synthetic_stats;

use std::cell::RefCell;
use std::collections::BTreeMap;
use std::rc::Rc;
use std::time::{Duration, Instant};

use metro_ride::engine::input::InputKind;
use metro_ride::engine::logging::NodeLog;
use metro_ride::engine::outputs::{Fanout, Message, OutputError, Outputs, Record};
use metro_ride::engine::synthetic_imu::imu_message;
use metro_ride::engine::Engine;
use metro_ride::evaluate::{Evaluator, OperatingPoint};
use metro_ride::msg::{DiagnosticArray, DiagnosticStatus, Float64, RideMeasured};
use metro_ride::node_config::settings::NodeSettings;
use metro_ride::params::Config;
use metro_ride::synthetic::{generate, Defect, History, SynthSpec};
use metro_ride::units::KMH_PER_M_PER_S;
use ros2_client::ParameterValue;

/// The meter's gain error on a mean square over the record's band at 200 Hz (see the top).
const METER_MS_ERROR: f64 = 0.014;

#[derive(Default)]
struct Seen {
    measured: Vec<RideMeasured>,
    diagnostics: Vec<DiagnosticArray>,
}

struct Probe(Rc<RefCell<Seen>>);

impl Outputs for Probe {
    fn name(&self) -> &str {
        "probe"
    }
    fn published(&mut self, r: &Record<'_>) -> Result<(), OutputError> {
        match r.message {
            Message::Measured(m) => self.0.borrow_mut().measured.push(m.clone()),
            Message::Diagnostics(m) => self.0.borrow_mut().diagnostics.push(m.clone()),
            _ => {}
        }
        Ok(())
    }
}

fn op(speed_kmh: f64) -> OperatingPoint {
    OperatingPoint {
        speed_m_per_s: speed_kmh / KMH_PER_M_PER_S,
        load_fraction: 1.0,
    }
}

/// Feeds `record` (made at `op`) to an engine with the given parameters: the speed at 10 Hz,
/// the IMU at its rate, on instants that follow the IMU's stamps.
fn run(
    config: &Config,
    op: OperatingPoint,
    record: &metro_ride::synthetic::Record,
    params: &[(&str, f64)],
) -> Rc<RefCell<Seen>> {
    let given: BTreeMap<String, ParameterValue> = params
        .iter()
        .map(|(k, v)| (k.to_string(), ParameterValue::Double(*v)))
        .collect();
    let settings = NodeSettings::from_parameters(&given, false, |n| n.to_string())
        .unwrap_or_else(|e| panic!("{e}"));
    let seen = Rc::new(RefCell::new(Seen::default()));
    let mut outputs = Fanout::new();
    outputs.push(Box::new(Probe(Rc::clone(&seen))));
    let evaluator = Evaluator::new(config.clone()).expect("evaluator");
    let t0 = Instant::now();
    let mut engine =
        Engine::starting_at(settings, evaluator, op, NodeLog::new("test"), outputs, t0)
            .expect("engine");
    let per_speed = (record.rate_hz / 10.0).round() as usize;
    for i in 0..record.len() {
        let now = t0 + Duration::from_secs_f64(record.time_s(i));
        if i % per_speed == 0 {
            let speed = Float64 {
                data: op.speed_m_per_s,
            };
            engine.on_sample(InputKind::Speed, Ok(speed), now);
            engine.step(now);
        }
        let stamp_ns = 1_000_000_000 + (record.time_s(i) * 1e9).round() as u64;
        engine.on_imu(Ok(imu_message(record, i, stamp_ns)), now);
    }
    seen
}

#[test]
fn a_healthy_record_measures_the_predicted_weighted_rms_at_45_60_75_kmh() {
    let config = Config::mr73();
    let duration_s = 600.0;
    for (speed_kmh, seed) in [(45.0, 145), (60.0, 160), (75.0, 175)] {
        let op = op(speed_kmh);
        let mut evaluator = Evaluator::new(config.clone()).expect("evaluator");
        let history = History::constant(op, duration_s + 1.0).expect("history");
        let spec = SynthSpec {
            seed,
            ..SynthSpec::default()
        };
        let record = generate(&mut evaluator, &history, &spec).expect("record");
        // One window over the whole record (the filters settle within its first seconds).
        let seen = run(&config, op, &record, &[("measured_window_s", duration_s)]);
        let seen = seen.borrow();
        let w = seen.measured.first().expect("a measured window");
        assert_eq!(w.status, RideMeasured::STATUS_OK, "{}", w.status_text);
        let e = synthetic_stats::expected(&config, op, &record, 0, duration_s);
        let measured_ms = w.vertical.weighted_rms.powi(2);
        let predicted_ms = w.vertical.predicted_weighted_rms.powi(2);
        assert!(
            (predicted_ms - e.mean_square).abs() <= 1e-9 * e.mean_square,
            "the window's prediction is the report's at a constant point"
        );
        let deviation = (measured_ms - e.mean_square) / e.mean_square;
        let bound = 3.0 * e.sigma / e.mean_square + METER_MS_ERROR;
        eprintln!(
            "{speed_kmh} km/h: measured {:.5} m/s², predicted {:.5} m/s², ratio {:.4}, mean square {deviation:+.4} (bound {bound:.4})",
            w.vertical.weighted_rms, w.vertical.predicted_weighted_rms, w.vertical.ratio
        );
        assert!(
            deviation.abs() <= bound,
            "{speed_kmh} km/h: {deviation:+.4} > {bound:.4}"
        );
        assert!(!w.vertical.above_bound && w.excess_harmonics.is_empty());
        let rate = w.sample_rate;
        assert!((rate - 200.0).abs() < 1e-6, "sample rate {rate}");
        assert_eq!(w.dropped_count, 0);
    }
}

#[test]
fn four_times_one_wheels_out_of_roundness_raises_the_warn_and_names_its_harmonic() {
    let config = Config::mr73();
    let op = op(60.0);
    let defect = Defect {
        wheel: 0,
        oor_factor: 4.0,
    };
    let worn = defect.apply(&config).expect("defect");
    let mut evaluator = Evaluator::new(worn).expect("evaluator");
    let history = History::constant(op, 80.0).expect("history");
    let spec = SynthSpec {
        seed: 7,
        ..SynthSpec::default()
    };
    let record = generate(&mut evaluator, &history, &spec).expect("record");
    // The node predicts with the healthy configuration, with its default window (10 s),
    // margin (0.25) and hold time (30 s).
    let seen = run(&config, op, &record, &[]);
    let seen = seen.borrow();
    let statuses: Vec<u8> = seen.measured.iter().map(|m| m.status).collect();
    assert!(statuses.len() >= 7, "{statuses:?}");
    let alarm = seen
        .measured
        .iter()
        .find(|m| m.status == RideMeasured::STATUS_DEFECT_SUSPECTED)
        .unwrap_or_else(|| panic!("no suspected defect: statuses {statuses:?}"));
    assert!(
        alarm.vertical.weighted_rms > 1.25 * alarm.vertical.predicted_worst_case_weighted_rms,
        "{}",
        alarm.status_text
    );
    assert!(
        alarm.excess_harmonics.iter().any(|k| *k == 1 || *k == 2),
        "harmonics {:?}",
        alarm.excess_harmonics
    );
    let warn = seen
        .diagnostics
        .iter()
        .filter_map(|d| d.status.first())
        .find(|s| {
            s.level == DiagnosticStatus::WARN
                && s.message.contains("probable wheel or track defect")
        })
        .expect("a WARN diagnostic");
    assert!(warn.message.contains("k = "), "{}", warn.message);
}

#[test]
fn a_healthy_record_with_the_default_windows_raises_no_alarm() {
    let config = Config::mr73();
    for (speed_kmh, seed) in [(45.0, 245), (60.0, 7), (75.0, 275)] {
        let op = op(speed_kmh);
        let mut evaluator = Evaluator::new(config.clone()).expect("evaluator");
        let history = History::constant(op, 120.0).expect("history");
        let spec = SynthSpec {
            seed,
            ..SynthSpec::default()
        };
        let record = generate(&mut evaluator, &history, &spec).expect("record");
        let seen = run(&config, op, &record, &[]);
        let seen = seen.borrow();
        assert!(seen.measured.len() >= 11);
        for m in &seen.measured {
            assert!(
                m.status == RideMeasured::STATUS_OK || m.status == RideMeasured::STATUS_ABOVE_BOUND,
                "{speed_kmh} km/h: {}",
                m.status_text
            );
        }
        let above = seen
            .measured
            .iter()
            .filter(|m| m.vertical.above_bound)
            .count();
        eprintln!(
            "{speed_kmh} km/h healthy: {above} of {} windows above the bound",
            seen.measured.len()
        );
    }
}

#[test]
fn bad_imu_samples_are_counted_and_an_absent_axis_is_reported_absent() {
    let config = Config::mr73();
    let op = op(60.0);
    let mut evaluator = Evaluator::new(config.clone()).expect("evaluator");
    let history = History::constant(op, 31.0).expect("history");
    let record = generate(&mut evaluator, &history, &SynthSpec::default()).expect("record");
    let given = BTreeMap::new();
    let settings = NodeSettings::from_parameters(&given, false, |n| n.to_string())
        .unwrap_or_else(|e| panic!("{e}"));
    let seen = Rc::new(RefCell::new(Seen::default()));
    let mut outputs = Fanout::new();
    outputs.push(Box::new(Probe(Rc::clone(&seen))));
    let t0 = Instant::now();
    let mut engine =
        Engine::starting_at(settings, evaluator, op, NodeLog::new("test"), outputs, t0)
            .expect("engine");
    let base_ns = 1_000_000_000u64;
    let mut previous = None;
    for i in 0..record.len() {
        let t = record.time_s(i);
        let now = t0 + Duration::from_secs_f64(t);
        if i % 20 == 0 {
            let speed = Float64 {
                data: op.speed_m_per_s,
            };
            engine.on_sample(InputKind::Speed, Ok(speed), now);
            engine.step(now);
        }
        let mut m = imu_message(&record, i, base_ns + (t * 1e9).round() as u64);
        // 10-20 s: the rate gyro reports "no data" (covariance[0] = -1).
        if (10.0..20.0).contains(&t) {
            m.angular_velocity_covariance[0] = -1.0;
        }
        // Every 50th sample a NaN vertical; 25.0-25.5 s a gap; at 27 s a duplicate and an
        // out-of-order stamp.
        if i % 50 == 7 {
            m.linear_acceleration.z = f64::NAN;
        }
        if (25.0..25.5).contains(&t) {
            continue;
        }
        engine.on_imu(Ok(m.clone()), now);
        if i == 5400 {
            engine.on_imu(Ok(m.clone()), now);
            if let Some(p) = &previous {
                engine.on_imu(Ok(Clone::clone(p)), now);
            }
        }
        previous = Some(m);
    }
    let seen = seen.borrow();
    assert_eq!(seen.measured.len(), 3, "three 10 s windows in 31 s");
    let [a, b, c] = [&seen.measured[0], &seen.measured[1], &seen.measured[2]];
    assert!(a.roll.present && a.pitch.present);
    // The second window had no rate at all: roll and pitch absent, not the first window's.
    assert!(!b.roll.present && !b.pitch.present && b.roll.weighted_rms.is_nan());
    assert!(b.vertical.present, "the vertical still counts");
    // Every 50th vertical was NaN: dropped from the vertical, the window goes on.
    let per_window = 2000u32;
    assert!(a.vertical.sample_count >= per_window - per_window / 50 - 2);
    assert!(a.vertical.sample_count <= per_window - per_window / 50 + 2);
    assert_eq!((c.gap_count, c.dropped_count), (1, 2), "{}", c.status_text);
    assert!(c.roll.present && c.vertical.present);
    for m in [a, b, c] {
        assert_eq!(m.status, RideMeasured::STATUS_OK, "{}", m.status_text);
    }
}
