//! The node as a comfort meter, end to end without DDS: synthetic IMU records made from the
//! model (sensor_msgs/Imu, as `--demo` and `metro_ride synth` send them) through the engine's
//! meter, against the engine's own prediction for the same window.
//!
//! Tolerances. A healthy record's measured weighted mean square must be the predicted expected
//! value within 3σ of its sampling spread (docs/synthetic.md "Tolerance", the same statistics
//! `synthetic_signals.rs` checks the record's FFT with) plus the meter's gain error: its
//! digital Wk is within 0.7 % of |W(f)| over the record's 0.5-20 Hz band at 200 Hz
//! (docs/meter.md), 1.4 % on a mean square. A wheel with four times its out-of-roundness must
//! raise the WARN after the hold time and name the harmonic it put the excess on. What real
//! sensors do (issue 19 point 1: jitter, drops, a gap, duplicate and out-of-order stamps, a
//! rate change, NaN, absent axes) goes through the engine too, each with the node still
//! publishing comfort and its measured windows.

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
use metro_ride::msg::{DiagnosticArray, DiagnosticStatus, Float64, Imu, RideMeasured};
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
    /// For each `/ride/comfort` message, how many measured windows had closed before it.
    comfort_after: Vec<usize>,
}

impl Seen {
    /// The node published comfort during every measured window and after the last one.
    fn comfort_throughout(&self) -> bool {
        (0..=self.measured.len()).all(|w| self.comfort_after.contains(&w))
    }
}

struct Probe(Rc<RefCell<Seen>>);

impl Outputs for Probe {
    fn name(&self) -> &str {
        "probe"
    }
    fn published(&mut self, r: &Record<'_>) -> Result<(), OutputError> {
        let mut seen = self.0.borrow_mut();
        match r.message {
            Message::Measured(m) => seen.measured.push(m.clone()),
            Message::Diagnostics(m) => seen.diagnostics.push(m.clone()),
            Message::Comfort(_) => {
                let windows = seen.measured.len();
                seen.comfort_after.push(windows);
            }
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

/// One IMU message and the time (s from the start) the engine receives it.
struct Timed {
    at_s: f64,
    imu: Imu,
}

/// The messages of `record`, stamped 1 s + `offset_s` + their sample time, received at the
/// same time (no transport delay).
fn timed(record: &metro_ride::synthetic::Record, offset_s: f64) -> Vec<Timed> {
    (0..record.len())
        .map(|i| {
            let t = offset_s + record.time_s(i);
            let stamp_ns = 1_000_000_000 + (t * 1e9).round() as u64;
            Timed {
                at_s: t,
                imu: imu_message(record, i, stamp_ns),
            }
        })
        .collect()
}

/// Feeds `messages` to an engine with the given parameters and log: the speed `op` at 10 Hz
/// (by receive time), each IMU message at its receive time.
fn run_messages(
    config: &Config,
    op: OperatingPoint,
    messages: &[Timed],
    params: &[(&str, f64)],
    log: NodeLog,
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
        Engine::starting_at(settings, evaluator, op, log, outputs, t0).expect("engine");
    let mut next_speed_s = 0.0;
    for m in messages {
        let now = t0 + Duration::from_secs_f64(m.at_s);
        if m.at_s >= next_speed_s {
            let speed = Float64 {
                data: op.speed_m_per_s,
            };
            engine.on_sample(InputKind::Speed, Ok(speed), now);
            engine.step(now);
            next_speed_s += 0.1;
        }
        engine.on_imu(Ok(m.imu.clone()), now);
    }
    seen
}

/// Feeds `record` (made at `op`) to an engine with the given parameters.
fn run(
    config: &Config,
    op: OperatingPoint,
    record: &metro_ride::synthetic::Record,
    params: &[(&str, f64)],
) -> Rc<RefCell<Seen>> {
    run_messages(
        config,
        op,
        &timed(record, 0.0),
        params,
        NodeLog::new("test"),
    )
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

/// `metro_ride synth`'s fastest rates through the node: a healthy record at 5 kHz and at
/// 10 kHz measures the predicted weighted mean square, vertical and roll, within 3σ of its
/// sampling spread plus the meter's gain error (the 200 Hz figure, an upper bound), status OK,
/// the rate reported; and the same record (seed, history) sampled at 1 kHz gives the same
/// weighted rms within 2e-5, the two meters' design bounds of 1e-5 each (measured: 1.6e-6
/// vertical, 4.1e-7 roll). On main the 5 kHz roll was weighted about +110 % (ABOVE_BOUND, a
/// false defect after the hold time), and at 10 kHz the rate was refused and re-learnt every
/// nine samples: "no valid vertical IMU sample in the window".
#[test]
fn a_healthy_record_at_5_and_10_khz_measures_vertical_and_roll_right() {
    let config = Config::mr73();
    let duration_s = 120.0;
    let op = op(60.0);
    let window = |rate_hz: f64| {
        let mut evaluator = Evaluator::new(config.clone()).expect("evaluator");
        let history = History::constant(op, duration_s + 1.0).expect("history");
        let spec = SynthSpec {
            seed: 160,
            rate_hz,
            ..SynthSpec::default()
        };
        let record = generate(&mut evaluator, &history, &spec).expect("record");
        let seen = run(&config, op, &record, &[("measured_window_s", duration_s)]);
        let w = seen
            .borrow()
            .measured
            .first()
            .expect("a measured window")
            .clone();
        (record, w)
    };
    let (_, reference) = window(1000.0);
    for rate_hz in [5000.0, 10_000.0] {
        let (record, w) = window(rate_hz);
        assert_eq!(
            w.status,
            RideMeasured::STATUS_OK,
            "{rate_hz} Hz: {}",
            w.status_text
        );
        assert!(
            (w.sample_rate / rate_hz - 1.0).abs() < 1e-6,
            "{}",
            w.sample_rate
        );
        let axes = [
            (0, &w.vertical, &reference.vertical),
            (1, &w.roll, &reference.roll),
        ];
        for (c, axis, at_1_khz) in axes {
            let e = synthetic_stats::expected(&config, op, &record, c, duration_s);
            let deviation = (axis.weighted_rms.powi(2) - e.mean_square) / e.mean_square;
            let bound = 3.0 * e.sigma / e.mean_square + METER_MS_ERROR;
            let against_1_khz = axis.weighted_rms / at_1_khz.weighted_rms - 1.0;
            eprintln!(
                "{rate_hz} Hz channel {c}: mean square {deviation:+.4} (bound {bound:.4}), rms against 1 kHz {against_1_khz:+.2e}"
            );
            assert!(
                deviation.abs() <= bound,
                "{rate_hz} Hz channel {c}: {deviation:+.4} > {bound:.4}"
            );
            assert!(
                !axis.above_bound,
                "{rate_hz} Hz channel {c} above the bound"
            );
            // The same continuous record sampled at 1 kHz: each meter within 1e-5 of |W|.
            assert!(
                against_1_khz.abs() <= 2e-5,
                "{rate_hz} Hz channel {c}: {against_1_khz:+.2e} against 1 kHz"
            );
        }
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
    let history = History::constant(op, 32.0).expect("history");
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
    assert_eq!(seen.measured.len(), 3, "three 10 s windows in 32 s");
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
    assert!(
        seen.comfort_throughout(),
        "comfort published in every window: {:?}",
        seen.comfort_after
    );
    assert!(c.roll.present && c.vertical.present);
    for m in [a, b, c] {
        assert_eq!(m.status, RideMeasured::STATUS_OK, "{}", m.status_text);
    }
}

/// A deterministic pseudo-random number in [−1, 1) for sample `i` (splitmix64's finaliser).
fn jitter_unit(i: usize) -> f64 {
    let mut z = (i as u64).wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE5_E9B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

/// Stamps jittered by up to ±10 % of the period (received when stamped): the node accepts every
/// sample, learns the rate and publishes throughout, and every window after the first (which
/// holds the start-up: the rate learnt from 8 jittered intervals, re-measured after 2000
/// steps) measures what the same record with exact stamps measures within the meter's jitter
/// tolerance (tests/meter.rs `jitter_changes_nothing`: 1e-3) plus the gain shift of the period
/// the filters run at, at most 2 × its relative error (Wk's slopes are within 40 dB/decade).
/// The window length is 60 s + T/2 so that both runs close their windows on the same samples
/// (a stamp moves by < T/5 relative to another). Against the prediction, each window is within
/// 3σ of its sampling spread plus the meter's gain error, as the healthy records above.
#[test]
fn jittered_stamps_measure_what_exact_stamps_do() {
    let config = Config::mr73();
    let op = op(60.0);
    let mut evaluator = Evaluator::new(config.clone()).expect("evaluator");
    let history = History::constant(op, 200.0).expect("history");
    let spec = SynthSpec {
        seed: 31,
        ..SynthSpec::default()
    };
    let record = generate(&mut evaluator, &history, &spec).expect("record");
    let period_s = 1.0 / record.rate_hz;
    let window_s = 60.0 + period_s / 2.0;
    let params = [("measured_window_s", window_s)];
    let exact = timed(&record, 0.0);
    let jittered: Vec<Timed> = exact
        .iter()
        .enumerate()
        .map(|(i, m)| {
            let dt = 0.1 * period_s * jitter_unit(i);
            let mut imu = m.imu.clone();
            let ns = imu.header.stamp.to_nanos() + (dt * 1e9).round() as i64;
            imu.header.stamp = ros2_client::builtin_interfaces::Time::from_nanos(ns);
            Timed {
                at_s: m.at_s + dt,
                imu,
            }
        })
        .collect();
    let clean = run_messages(&config, op, &exact, &params, NodeLog::quiet("test"));
    let shaky = run_messages(&config, op, &jittered, &params, NodeLog::quiet("test"));
    let (clean, shaky) = (clean.borrow(), shaky.borrow());
    assert_eq!(shaky.measured.len(), 3, "three 60 s windows in 200 s");
    assert_eq!(clean.measured.len(), 3);
    assert!(
        shaky.comfort_throughout(),
        "comfort published in every window"
    );
    let e = synthetic_stats::expected(&config, op, &record, 0, 60.0);
    for (k, (c, j)) in clean.measured.iter().zip(&shaky.measured).enumerate() {
        assert_eq!(j.status, RideMeasured::STATUS_OK, "{}", j.status_text);
        let counts = (j.dropped_count, j.gap_count, j.rate_change_count);
        assert_eq!(
            counts,
            (0, 0, 0),
            "window {k}: jitter is no drop, gap or rate change"
        );
        assert_eq!(
            j.vertical.sample_count, c.vertical.sample_count,
            "window {k}"
        );
        let rate_error = (j.sample_rate * period_s - 1.0).abs();
        // Retuned when off by more than 0.1 %, to within ±2·0.1 T / 2000 steps.
        assert!(
            rate_error <= 1e-3 + 1e-4,
            "window {k}: rate {}",
            j.sample_rate
        );
        let rel = j.vertical.weighted_rms / c.vertical.weighted_rms - 1.0;
        let bound = 1e-3 + 2.0 * rate_error;
        let deviation = (j.vertical.weighted_rms.powi(2) - e.mean_square) / e.mean_square;
        let stat_bound = 3.0 * e.sigma / e.mean_square + METER_MS_ERROR;
        eprintln!(
            "jitter window {k}: {} samples at {:.4} Hz, a_w {:.5} (exact stamps {:.5}, {rel:+.2e}, bound {bound:.1e}), ratio {:.4}, mean square vs predicted {deviation:+.4} (bound {stat_bound:.4})",
            j.vertical.sample_count, j.sample_rate, j.vertical.weighted_rms,
            c.vertical.weighted_rms, j.vertical.ratio
        );
        if k > 0 {
            assert!(rel.abs() <= bound, "window {k}: {rel:+.2e} > {bound:.1e}");
        }
        assert!(deviation.abs() <= stat_bound, "window {k}: {deviation:+.4}");
        let p = j.vertical.predicted_weighted_rms / c.vertical.predicted_weighted_rms - 1.0;
        assert!(p.abs() < 1e-9, "the same prediction at one operating point");
    }
}

/// The worst |H_digital(f)|/|W(f)| − 1 of the meter's Wk at `rate_hz` over the record's band
/// (0.5-20 Hz, the prediction's band), doubled for a mean square.
fn wk_mean_square_error(rate_hz: f64) -> f64 {
    use metro_ride::comfort::weighting::Weighting;
    use metro_ride::meter::filter::{DigitalWeighting, Input};
    let wk = DigitalWeighting::design(Weighting::Wk, Input::Acceleration, rate_hz).expect("Wk");
    let worst = (0..=400)
        .map(|i| 0.5 * 40f64.powf(f64::from(i) / 400.0))
        .map(|f| wk.relative_error(f).abs())
        .fold(0.0, f64::max);
    2.0 * worst + worst * worst
}

/// 200 Hz for 120 s, then the sensor switches to 500 Hz: the node counts one rate change in
/// the window that holds it, logs it, designs the filters for 500 Hz and keeps publishing. The
/// windows after the change measure what the meter started on the 500 Hz record alone measures
/// (within 1e-9: the restart's state is forgotten), and the window holding the change within
/// 5 % of it (tests/meter.rs's bound for one restart in a 19 s window; a 60 s window has less).
/// Against the prediction, each 500 Hz window is within 3σ of its sampling spread plus the
/// 500 Hz Wk's gain error on a mean square (from the designed filter over 0.5-20 Hz), plus
/// those 5 % in the window of the change.
#[test]
fn a_rate_change_from_200_to_500_hz_redesigns_the_filters_and_measures_right() {
    let config = Config::mr73();
    let op = op(60.0);
    let mut evaluator = Evaluator::new(config.clone()).expect("evaluator");
    let history = History::constant(op, 120.0).expect("history");
    let slow = SynthSpec {
        seed: 41,
        ..SynthSpec::default()
    };
    let fast = SynthSpec {
        seed: 42,
        rate_hz: 500.0,
        ..SynthSpec::default()
    };
    let before = generate(&mut evaluator, &history, &slow).expect("200 Hz record");
    let history = History::constant(op, 181.0).expect("history");
    let after = generate(&mut evaluator, &history, &fast).expect("500 Hz record");
    let switch_s = before.len() as f64 / before.rate_hz;
    let mut messages = timed(&before, 0.0);
    messages.extend(timed(&after, switch_s));
    let (log, lines) = NodeLog::capturing("test");
    let seen = run_messages(&config, op, &messages, &[("measured_window_s", 60.0)], log);
    let seen = seen.borrow();
    assert_eq!(seen.measured.len(), 5, "60 s windows in 301 s");
    assert!(
        seen.comfort_throughout(),
        "comfort published in every window"
    );
    let rates: Vec<f64> = seen.measured.iter().map(|m| m.sample_rate).collect();
    let changes: Vec<u32> = seen.measured.iter().map(|m| m.rate_change_count).collect();
    eprintln!("rate change: rates {rates:?}, changes {changes:?}");
    assert_eq!(changes, [0, 0, 1, 0, 0]);
    assert!((rates[0] - 200.0).abs() < 1e-6 && (rates[1] - 200.0).abs() < 1e-6);
    let logged = lines.lock().expect("log lines").clone();
    assert!(
        logged
            .iter()
            .any(|l| l.contains("rate changed from 200.0 to 500.0 Hz")),
        "{logged:?}"
    );
    // The same 500 Hz record alone, the meter started on it: what the node must measure once
    // the change is behind it.
    let alone = run_messages(
        &config,
        op,
        &timed(&after, switch_s),
        &[("measured_window_s", 60.0)],
        NodeLog::quiet("test"),
    );
    let alone = alone.borrow();
    assert_eq!(alone.measured.len(), 3);
    let e = synthetic_stats::expected(&config, op, &after, 0, 60.0);
    let ms_error = wk_mean_square_error(500.0);
    for (k, m) in seen.measured.iter().enumerate().skip(2) {
        assert_eq!(m.status, RideMeasured::STATUS_OK, "{}", m.status_text);
        assert!(
            (m.sample_rate - 500.0).abs() < 1e-6,
            "window {k}: {}",
            m.sample_rate
        );
        let deviation = (m.vertical.weighted_rms.powi(2) - e.mean_square) / e.mean_square;
        let restart = if k == 2 { 0.05 } else { 0.0 };
        let bound = 3.0 * e.sigma / e.mean_square + ms_error + restart;
        let clean = &alone.measured[k - 2];
        let rel = m.vertical.weighted_rms / clean.vertical.weighted_rms - 1.0;
        eprintln!(
            "500 Hz window {k}: {} samples, rate changes {}, a_w {:.5} (500 Hz alone {:.5}, {rel:+.2e}), predicted {:.5}, ratio {:.4}, mean square {deviation:+.4} (bound {bound:.4}; Wk mean-square error {ms_error:.1e})",
            m.vertical.sample_count, m.rate_change_count, m.vertical.weighted_rms,
            clean.vertical.weighted_rms, m.vertical.predicted_weighted_rms, m.vertical.ratio
        );
        assert!(
            deviation.abs() <= bound,
            "window {k}: {deviation:+.4} > {bound:.4}"
        );
        let ratio = m.vertical.weighted_rms / m.vertical.predicted_weighted_rms;
        assert!((m.vertical.ratio / ratio - 1.0).abs() < 1e-12);
        if k == 2 {
            // 16 samples taken at the old period and the restart's seed transient.
            assert!(rel.abs() <= restart, "window {k}: {rel:+.2e}");
        } else {
            // Wk's slowest poles (0.4 Hz, Q = 1/√2) forget the restart's state as
            // e^(−1.78 t): 58 s on it is gone; the designs agree (the same 2 ms intervals).
            assert!(rel.abs() <= 1e-9, "window {k}: {rel:+.2e}");
            assert_eq!(m.rate_change_count, 0);
            assert_eq!(m.vertical.sample_count, clean.vertical.sample_count);
            assert!(m.vertical.sample_count.abs_diff(30_000) <= 1, "window {k}");
        }
    }
}
