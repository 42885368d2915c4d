//! The node's EN 12299 output, end to end without DDS: `sensor_msgs/Imu` tones through the
//! engine, its `RideComfortEn12299` messages checked against the analog ISO 8041-1 weightings
//! and against the library's prediction at the engine's operating point.
//!
//! Tolerances are the library's (docs/en12299.md, `cargo test --release --lib en12299`): a
//! C_C reading after the filters' start-up is A/√2·|W(f)| within 2e-5 at 1 kHz; a zone's N_MV
//! within 2e-3 at 200 Hz.

use std::cell::RefCell;
use std::collections::BTreeMap;
use std::f64::consts::{SQRT_2, TAU};
use std::rc::Rc;
use std::time::{Duration, Instant};

use metro_ride::comfort::Weighting;
use metro_ride::compare::en12299::{predict, AxisPrediction};
use metro_ride::engine::input::InputKind;
use metro_ride::engine::logging::NodeLog;
use metro_ride::engine::outputs::{Fanout, Message, OutputError, Outputs, Record};
use metro_ride::engine::synthetic_imu::ABSENT_AXIS_VARIANCE;
use metro_ride::engine::Engine;
use metro_ride::evaluate::{Evaluator, OperatingPoint};
use metro_ride::msg::{Float64, Header, Imu, Quaternion, RideComfortEn12299 as Msg, Vector3};
use metro_ride::node_config::settings::NodeSettings;
use metro_ride::params::Config;
use ros2_client::builtin_interfaces::Time;

const G: f64 = 9.80665;
/// The first IMU stamp, ns (a stamp of today's epoch: the f64 seconds lose ~0.2 µs there).
const T0_NS: i64 = 1_766_000_000_000_000_000;

#[derive(Clone, Copy)]
struct Tone {
    amplitude: f64,
    freq_hz: f64,
}

impl Tone {
    fn at(self, t: f64) -> f64 {
        self.amplitude * (TAU * self.freq_hz * t).sin()
    }

    /// The rms through the analog weighting: A/√2·|W(f)|.
    fn weighted_rms(self, w: Weighting) -> f64 {
        self.amplitude / SQRT_2 * w.magnitude(self.freq_hz)
    }
}

struct Probe(Rc<RefCell<Vec<Msg>>>);

impl Outputs for Probe {
    fn name(&self) -> &str {
        "probe"
    }
    fn published(&mut self, r: &Record<'_>) -> Result<(), OutputError> {
        if let Message::En12299(m) = r.message {
            assert_eq!(r.topic, "/ride/en12299");
            self.0.borrow_mut().push(m.clone());
        }
        Ok(())
    }
}

/// An IMU message at `t` s after [`T0_NS`]; an axis given as None is absent by its variance
/// (the synthetic IMU's rule); the rates are absent (covariance element 0 = −1).
fn imu(t: f64, x: Option<f64>, y: Option<f64>, z: Option<f64>) -> Imu {
    let mut accel_cov = [0.0; 9];
    for (k, v) in [x, y, z].into_iter().enumerate() {
        if v.is_none() {
            accel_cov[4 * k] = ABSENT_AXIS_VARIANCE;
        }
    }
    let mut rates_cov = [0.0; 9];
    rates_cov[0] = -1.0;
    let mut orientation_cov = [0.0; 9];
    orientation_cov[0] = -1.0;
    Imu {
        header: Header {
            stamp: Time::from_nanos(T0_NS + (t * 1e9).round() as i64),
            frame_id: "imu".to_string(),
        },
        orientation: Quaternion {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 1.0,
        },
        orientation_covariance: orientation_cov,
        angular_velocity: Vector3 {
            x: 0.0,
            y: 0.0,
            z: 0.0,
        },
        angular_velocity_covariance: rates_cov,
        linear_acceleration: Vector3 {
            x: x.unwrap_or(0.0),
            y: y.unwrap_or(0.0),
            z: z.unwrap_or(0.0),
        },
        linear_acceleration_covariance: accel_cov,
    }
}

fn op() -> OperatingPoint {
    OperatingPoint {
        speed_m_per_s: 60.0 / 3.6,
        load_fraction: 1.0,
    }
}

/// `seconds` of tones at `rate_hz` (z with gravity) through an engine that gets the speed of
/// [`op`] at 10 Hz; the EN 12299 messages it published.
fn run(rate_hz: f64, seconds: f64, x: Option<Tone>, y: Option<Tone>, z: Option<Tone>) -> Vec<Msg> {
    let settings = NodeSettings::from_parameters(&BTreeMap::new(), false, |n| n.to_string())
        .unwrap_or_else(|e| panic!("{e}"));
    let seen = Rc::new(RefCell::new(Vec::new()));
    let mut outputs = Fanout::new();
    outputs.push(Box::new(Probe(Rc::clone(&seen))));
    let evaluator = Evaluator::new(Config::mr73()).expect("evaluator");
    let t0 = Instant::now();
    let mut engine = Engine::starting_at(
        settings,
        evaluator,
        op(),
        NodeLog::quiet("test"),
        outputs,
        t0,
    )
    .expect("engine");
    let n = (seconds * rate_hz).round() as u64;
    let mut next_speed_s = 0.0;
    for i in 0..n {
        let t = i as f64 / rate_hz;
        let now = t0 + Duration::from_secs_f64(t);
        if t >= next_speed_s {
            let speed = Float64 {
                data: op().speed_m_per_s,
            };
            engine.on_sample(InputKind::Speed, Ok(speed), now);
            engine.step(now);
            next_speed_s += 0.1;
        }
        let v = |tone: Option<Tone>| tone.map(|w| w.at(t));
        let msg = imu(t, v(x), v(y), v(z).map(|a| a + G));
        engine.on_imu(Ok(msg), now);
    }
    let out = seen.borrow().clone();
    out
}

fn stamp_s(t: &Time) -> f64 {
    (t.to_nanos() - T0_NS) as f64 * 1e-9
}

/// A vertical 8 Hz tone alone at 1 kHz for 30 s: a reading every second from the fifth
/// (29 blocks close, 25 readings), each stamped with its block's end; after the filters'
/// start-up (from 20 s, as the library's test) C_Cz is A/√2·|Wb(8 Hz)| within 2e-5; x and y are flagged absent and NaN (never 0);
/// no zone yet; the prediction is the library's at the engine's point, x and y not in the model.
#[test]
fn a_vertical_tone_reads_its_wb_rms_and_x_y_absent() {
    let z = Tone {
        amplitude: 0.8,
        freq_hz: 8.0,
    };
    let msgs = run(1000.0, 30.0, None, None, Some(z));
    assert_eq!(msgs.len(), 25);
    let want = z.weighted_rms(Weighting::Wb);
    // Wd would read otherwise: the check tells the weightings apart.
    assert!((z.weighted_rms(Weighting::Wd) / want - 1.0).abs() > 0.5);
    let mut evaluator = Evaluator::new(Config::mr73()).expect("evaluator");
    let predicted = predict(&mut evaluator, op()).expect("prediction");
    let AxisPrediction::Predicted(pz) = predicted.vertical else {
        panic!("vertical is predicted");
    };
    assert!(pz.rms_m_per_s2 > 0.0, "{pz:?}");
    for (k, m) in msgs.iter().enumerate() {
        let end = stamp_s(&m.header.stamp);
        assert!((end - (k + 5) as f64).abs() < 1e-6, "reading {k} at {end}");
        assert!(!m.c_cx_present && m.c_cx.is_nan(), "{m:?}");
        assert!(!m.c_cy_present && m.c_cy.is_nan(), "{m:?}");
        assert!(m.c_cz_present);
        if end >= 20.0 {
            assert!(
                (m.c_cz / want - 1.0).abs() < 2e-5,
                "C_Cz at {end}: {} vs {want}",
                m.c_cz
            );
        }
        assert_eq!(m.zone_status, Msg::ZONE_NONE_YET);
        assert!(m.n_mv.is_nan() && m.n_mv_lower_bound.is_nan() && !m.a_zp95_present);
        assert_eq!(m.n_mv_scale, Msg::SCALE_NONE);
        assert_eq!(m.predicted_x_status, Msg::PREDICTION_NOT_IN_MODEL);
        assert_eq!(m.predicted_y_status, Msg::PREDICTION_NOT_IN_MODEL);
        assert_eq!(m.predicted_z_status, Msg::PREDICTION_GIVEN);
        assert_eq!(m.predicted_c_cz, pz.rms_m_per_s2);
        assert_eq!(m.predicted_a_zp95, pz.p95_m_per_s2);
    }
}

/// Constant tones on all three axes at 200 Hz for 302 s: the readings up to 299 s say "no zone
/// yet"; from the one at 300 s on they carry the zone [0, 300) whose a_P95 per axis is the
/// axis's weighted rms and N_MV = 6·√(Σ (A/√2·|W|)²) within 2e-3 (the library's tolerance at
/// 200 Hz), with its scale word; x alone absent makes N_MV "not given" with its lower bound.
#[test]
fn a_zone_gives_its_mean_comfort_after_300_s() {
    let x = Tone {
        amplitude: 0.3,
        freq_hz: 1.0,
    };
    let y = Tone {
        amplitude: 0.5,
        freq_hz: 4.0,
    };
    let z = Tone {
        amplitude: 0.8,
        freq_hz: 8.0,
    };
    let rms = [
        x.weighted_rms(Weighting::Wd),
        y.weighted_rms(Weighting::Wd),
        z.weighted_rms(Weighting::Wb),
    ];
    let n_mv = 6.0 * rms.iter().map(|a| a * a).sum::<f64>().sqrt();
    // 2 <= N < 4: "medium" (the scale's bounds are tested in the library).
    assert!((2.0..4.0).contains(&n_mv), "{n_mv}");

    let msgs = run(200.0, 302.0, Some(x), Some(y), Some(z));
    assert_eq!(msgs.len(), 301 - 5 + 1);
    let at = |s: f64| {
        msgs.iter()
            .find(|m| (stamp_s(&m.header.stamp) - s).abs() < 1e-6)
            .unwrap_or_else(|| panic!("no reading at {s} s"))
    };
    assert_eq!(at(299.0).zone_status, Msg::ZONE_NONE_YET);
    for s in [300.0, 301.0] {
        let m = at(s);
        assert_eq!(m.zone_status, Msg::ZONE_N_MV, "at {s}");
        assert!(stamp_s(&m.zone_start).abs() < 1e-6);
        assert!((stamp_s(&m.zone_end) - 300.0).abs() < 1e-6);
        let p95 = [
            (m.a_xp95_present, m.a_xp95),
            (m.a_yp95_present, m.a_yp95),
            (m.a_zp95_present, m.a_zp95),
        ];
        for ((present, got), want) in p95.into_iter().zip(rms) {
            assert!(
                present && (got / want - 1.0).abs() < 2e-3,
                "{got} vs {want}"
            );
        }
        assert!(
            (m.n_mv / n_mv - 1.0).abs() < 2e-3,
            "N_MV {} vs {n_mv}",
            m.n_mv
        );
        assert_eq!(m.n_mv_scale, Msg::SCALE_MEDIUM);
        assert_eq!(m.n_mv_scale_words, "medium");
        assert!(m.n_mv_lower_bound.is_nan());
    }

    let msgs = run(200.0, 301.0, None, Some(y), Some(z));
    let m = msgs.last().expect("readings");
    assert!((stamp_s(&m.header.stamp) - 300.0).abs() < 1e-6);
    assert_eq!(m.zone_status, Msg::ZONE_N_MV_NOT_GIVEN);
    assert!(!m.a_xp95_present && m.a_xp95.is_nan());
    assert!(m.n_mv.is_nan() && m.n_mv_scale == Msg::SCALE_NONE && m.n_mv_scale_words.is_empty());
    let bound = 6.0 * (rms[1] * rms[1] + rms[2] * rms[2]).sqrt();
    assert!(
        (m.n_mv_lower_bound / bound - 1.0).abs() < 2e-3,
        "{} vs {bound}",
        m.n_mv_lower_bound
    );
}
