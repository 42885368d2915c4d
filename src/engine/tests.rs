//! Unit tests of the engine: a probe sink sees every input it records and every message it
//! publishes, on instants and `/clock` stamps the test drives.

use super::*;
use crate::advice::AdviceSettings;
use crate::msg::{
    DiagnosticArray, DiagnosticStatus, RideAdvice, RideComfort, RideExposure, RideModes, RideRms,
};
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
    let e =
        Engine::new(settings, evaluator, initial, NodeLog::new("test"), outputs).expect("engine");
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
    assert_eq!(*last, convert::advice(last.header.clone(), &want));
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
