//! The node's tyre estimate end to end without DDS: a synthetic record with bogie IMUs and a
//! planted out-of-roundness (the model's own, docs/synthetic.md) fed through the engine's input
//! path as the node gets it (speed and load messages, `sensor_msgs/Imu` of the floor and both
//! bogies), its `RideTyres` messages and `/diagnostics` checked. The library's own tests of the
//! same estimate are `cargo test --release --lib tyres` (docs/tyres.md).

use std::cell::RefCell;
use std::collections::BTreeMap;
use std::rc::Rc;
use std::time::{Duration, Instant};

use metro_ride::engine::input::InputKind;
use metro_ride::engine::logging::NodeLog;
use metro_ride::engine::outputs::{Fanout, Message, OutputError, Outputs, Record};
use metro_ride::engine::synthetic_imu::{bogie_imu_message, imu_message};
use metro_ride::engine::Engine;
use metro_ride::evaluate::{Evaluator, OperatingPoint};
use metro_ride::model::Wheel;
use metro_ride::msg::{DiagnosticArray, DiagnosticStatus, Float64, RideTyres};
use metro_ride::node_config::settings::NodeSettings;
use metro_ride::params::Config;
use metro_ride::response::ImuSite;
use metro_ride::synthetic::{generate, Defect, History, Record as SynthRecord, Segment, SynthSpec};
use metro_ride::tyres::model::nominal_harmonics;
use ros2_client::builtin_interfaces::Time;
use ros2_client::ParameterValue;

const LOAD: f64 = 0.6;
/// The first stamp, ns (today's epoch).
const T0_NS: u64 = 1_766_000_000_000_000_000;
/// The planted defect: axle 4 left at 4× its out-of-roundness (the library test's seed 11).
const WHEEL: usize = 6;
const FACTOR: f64 = 4.0;
const SEED: u64 = 11;
/// An estimate every 199.9 s of stamps: three in the 600 s record, the last over all of it.
const PERIOD_S: f64 = 199.9;

#[derive(Default)]
struct Seen {
    tyres: Vec<RideTyres>,
    diagnostics: Vec<DiagnosticArray>,
}

struct Probe(Rc<RefCell<Seen>>);

impl Outputs for Probe {
    fn name(&self) -> &str {
        "probe"
    }
    fn published(&mut self, r: &Record<'_>) -> Result<(), OutputError> {
        match r.message {
            Message::Tyres(m) => {
                assert_eq!(r.topic, "/ride/tyres");
                self.0.borrow_mut().tyres.push(m.clone());
            }
            Message::Diagnostics(m) => self.0.borrow_mut().diagnostics.push(m.clone()),
            _ => {}
        }
        Ok(())
    }
}

/// Ten minutes between stations at 12, 18 and 15 m/s, the library test's history.
fn record() -> SynthRecord {
    let segment = |duration_s, speed_m_per_s| Segment {
        duration_s,
        operating_point: OperatingPoint {
            speed_m_per_s,
            load_fraction: LOAD,
        },
    };
    let history = History::new(vec![
        segment(150.0, 12.0),
        segment(250.0, 18.0),
        segment(200.0, 15.0),
    ])
    .expect("history");
    let config = Defect {
        wheel: WHEEL,
        oor_factor: FACTOR,
    }
    .apply(&Config::mr73())
    .expect("defect");
    let mut evaluator = Evaluator::new(config).expect("evaluator");
    let spec = SynthSpec {
        seed: SEED,
        radius_spread: 0.005,
        bogie_imus: true,
        ..SynthSpec::default()
    };
    generate(&mut evaluator, &history, &spec).expect("record")
}

/// What to do to the front bogie's messages: the sample indices to send twice (a duplicate
/// stamp), to send again later (out of order) and to send with a NaN vertical.
struct Faults {
    duplicate: usize,
    late: usize,
    nan: usize,
}

/// The record through an engine on the node's defaults (but `tyres.period_s`), configured
/// without the defect (the car as expected): every input at its log time, as a replay gives
/// them; `bogies` false leaves the bogie IMUs out.
fn run(record: &SynthRecord, bogies: bool, faults: Option<Faults>) -> Seen {
    let given = BTreeMap::from([(
        "tyres.period_s".to_string(),
        ParameterValue::Double(PERIOD_S),
    )]);
    let settings =
        NodeSettings::from_parameters(&given, false, |n| n.to_string()).expect("settings");
    let seen = Rc::new(RefCell::new(Seen::default()));
    let mut outputs = Fanout::new();
    outputs.push(Box::new(Probe(Rc::clone(&seen))));
    let evaluator = Evaluator::new(Config::mr73()).expect("evaluator");
    let t0 = Instant::now();
    let initial = OperatingPoint {
        speed_m_per_s: 0.0,
        load_fraction: LOAD,
    };
    let mut engine = Engine::starting_at(
        settings,
        evaluator,
        initial,
        NodeLog::quiet("test"),
        outputs,
        t0,
    )
    .expect("engine");
    let at = |t: f64| t0 + Duration::from_secs_f64(t);
    let ns = |t: f64| T0_NS + (t * 1e9).round() as u64;
    let series = record.bogies.as_ref().expect("bogie series");
    let mut inputs = record.inputs.iter().peekable();
    let mut late = None;
    for i in 0..record.len() {
        let t = record.time_s(i);
        while let Some(p) = inputs.next_if(|p| p.time_s <= t) {
            let now = at(p.time_s);
            let op = p.operating_point;
            let speed = Float64 {
                data: op.speed_m_per_s,
            };
            engine.on_sample(InputKind::Speed, Ok(speed), now);
            let load = Float64 {
                data: op.load_fraction,
            };
            engine.on_sample(InputKind::Load, Ok(load), now);
            engine.step(now);
        }
        let now = at(t);
        engine.on_imu(Ok(imu_message(record, i, ns(t))), now);
        if !bogies {
            continue;
        }
        for (series, site) in series.iter().zip(ImuSite::BOGIES) {
            let mut msg = bogie_imu_message(series, site, i, ns(t));
            if let (Some(f), ImuSite::BogieFront) = (&faults, site) {
                if i == f.nan {
                    msg.linear_acceleration.z = f64::NAN;
                }
                if i == f.late {
                    late = Some(msg.clone());
                }
                if i == f.duplicate {
                    engine.on_site_imu(site, Ok(msg.clone()), now);
                }
                if i == f.late + 10 {
                    let old = late.take().expect("the late message");
                    engine.on_site_imu(site, Ok(old), now);
                }
            }
            engine.on_site_imu(site, Ok(msg), now);
        }
        engine.step(now);
    }
    // One more evaluation period: the diagnostics after the last estimate.
    let end = record.time_s(record.len() - 1) + 1.0;
    engine.step(at(end));
    drop(engine);
    Rc::try_unwrap(seen).ok().expect("one owner").into_inner()
}

fn value<'a>(d: &'a DiagnosticArray, key: &str) -> &'a str {
    let status = &d.status[0];
    status
        .values
        .iter()
        .find(|kv| kv.key == key)
        .map(|kv| kv.value.as_str())
        .unwrap_or_else(|| panic!("no {key} in {status:?}"))
}

fn stamp_s(t: &Time) -> f64 {
    (t.to_nanos() as u64 - T0_NS) as f64 * 1e-9
}

/// With the floor and both bogie IMUs, and a front-bogie IMU sending a duplicate, an
/// out-of-order and a NaN sample: three estimates a period of stamps apart, the last names the
/// planted tyre as the only one flagged (harmonic-2 ratio within 25 % of the planted 4×, as
/// the library test), every tyre seen with a relative radius within ±5 mm (the record's spread
/// is σ = 0.5 % of 0.45 m), and /diagnostics WARNs naming it; the bad messages are counted
/// (two dropped, one NaN value) and the estimates go on.
#[test]
fn a_planted_defect_is_named_on_ride_tyres_and_warned_and_bad_bogie_messages_are_counted() {
    let record = record();
    let faults = Faults {
        duplicate: 10_000,
        late: 20_000,
        nan: 30_000,
    };
    let seen = run(&record, true, Some(faults));
    assert_eq!(seen.tyres.len(), 3, "estimates");
    let stamps: Vec<f64> = seen
        .tyres
        .iter()
        .map(|m| stamp_s(&m.header.stamp))
        .collect();
    for (k, s) in stamps.iter().enumerate() {
        let want = (k + 1) as f64 * PERIOD_S;
        assert!((s - want).abs() < 0.01, "estimate {k} at {s} s");
    }
    let last = seen.tyres.last().expect("an estimate");
    assert_eq!(last.sites, ["floor", "bogie_front", "bogie_rear"]);
    assert_eq!(last.header.frame_id, "operator_floor");
    assert!(last.revolutions > 2000, "{} revolutions", last.revolutions);
    assert!(
        last.resolution > 0.0 && last.resolution < 1e-3,
        "{}",
        last.resolution
    );
    assert!(last.line_count >= 1);
    assert_eq!(last.tyres.len(), 8);
    let nominal = nominal_harmonics(&Evaluator::new(Config::mr73()).expect("evaluator"));
    for (p, (tyre, wheel)) in last.tyres.iter().zip(Wheel::all()).enumerate() {
        assert_eq!(tyre.position, wheel.to_string());
        assert!(tyre.seen, "{tyre:?}");
        assert!(
            tyre.line >= 0 && (tyre.line as u32) < last.line_count,
            "{tyre:?}"
        );
        assert!(tyre.relative_radius.abs() < 5e-3, "{tyre:?}");
        assert!(tyre.relative_radius_sigma > 0.0, "{tyre:?}");
        assert!(tyre.harmonic2_amplitude > 0.0 && tyre.harmonic2_amplitude_sigma > 0.0);
        // The amplitudes are the ratios times the tyre's configured amplitude.
        let [h1, h2] = nominal.map(|h| h[p]);
        assert!((tyre.harmonic1_amplitude / (tyre.harmonic1_ratio * h1) - 1.0).abs() < 1e-12);
        assert!((tyre.harmonic2_amplitude / (tyre.harmonic2_ratio * h2) - 1.0).abs() < 1e-12);
        let sigma = tyre.harmonic2_amplitude_sigma / (tyre.harmonic2_ratio_sigma * h2);
        assert!((sigma - 1.0).abs() < 1e-12, "{tyre:?}");
    }
    assert_eq!(last.worst_tyre, WHEEL as i32, "{last:#?}");
    let flagged: Vec<usize> = (0..8).filter(|&p| last.tyres[p].flagged).collect();
    assert_eq!(flagged, [WHEEL], "{last:#?}");
    let planted = &last.tyres[WHEEL];
    assert_eq!(planted.position, "axle 4 left");
    assert!(
        (planted.harmonic2_ratio / FACTOR - 1.0).abs() < 0.25,
        "{}",
        planted.harmonic2_ratio
    );
    assert!(planted.line_separable, "{planted:?}");

    let diagnostics = seen.diagnostics.last().expect("diagnostics");
    let status = &diagnostics.status[0];
    assert_eq!(status.level, DiagnosticStatus::WARN, "{status:?}");
    assert!(
        status.message.contains(&format!(
            "axle 4 left out of round: {:.1}× its configured out-of-roundness",
            planted.harmonic2_ratio
        )),
        "{}",
        status.message
    );
    assert!(!status.message.contains("axle 1"), "{}", status.message);
    assert_eq!(value(diagnostics, "tyres_estimates"), "3");
    assert_eq!(value(diagnostics, "bogie_front_imu_dropped"), "2");
    assert_eq!(value(diagnostics, "bogie_front_imu_bad_values"), "1");
    assert_eq!(value(diagnostics, "bogie_rear_imu_dropped"), "0");
    let n = record.len().to_string();
    assert_eq!(value(diagnostics, "bogie_rear_imu_accepted"), n);
    assert!(value(diagnostics, "tyres_worst").starts_with("axle 4 left"));
}

/// Without bogie IMUs the estimate runs on the floor alone and says so; the tyres given the
/// strongest line (line 0) are on the planted tyre's bogie and side (all one floor IMU can
/// tell, docs/tyres.md).
#[test]
fn without_bogie_imus_the_floor_alone_is_estimated() {
    let record = record();
    let seen = run(&record, false, None);
    assert_eq!(seen.tyres.len(), 3, "estimates");
    let last = seen.tyres.last().expect("an estimate");
    assert_eq!(last.sites, ["floor"]);
    let all = Wheel::all();
    let strongest: Vec<usize> = (0..8).filter(|&p| last.tyres[p].line == 0).collect();
    assert!(!strongest.is_empty(), "{last:#?}");
    for p in strongest {
        assert_eq!(all[p].axle.bogie(), all[WHEEL].axle.bogie(), "{last:#?}");
        assert_eq!(all[p].side, all[WHEEL].side, "{last:#?}");
    }
    let diagnostics = seen.diagnostics.last().expect("diagnostics");
    assert_eq!(value(diagnostics, "bogie_front_imu_accepted"), "0");
}
