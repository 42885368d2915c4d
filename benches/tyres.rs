//! Cost of tyre identification on the car (issue 32: order tracking and estimates under 5 %
//! of one core at 1 kHz IMU rates, state independent of run length):
//! - the order tracker fed one minute of three IMUs (floor and both bogies, 9 channels) at
//!   1 kHz and a 10 Hz speed feed: the time per minute over 60 s is the share of a core;
//! - one estimate over the default span (10 minutes at 54-65 km/h, three IMUs), which the node
//!   makes once a period: its time over the period is its share.

use criterion::{criterion_group, criterion_main, Criterion};
use metro_ride::evaluate::{Evaluator, OperatingPoint};
use metro_ride::orders::{OrderTracker, SpeedSample};
use metro_ride::params::Config;
use metro_ride::response::ImuSite;
use metro_ride::synthetic::{generate, History, Segment, SynthSpec};
use metro_ride::tyres::{estimate, track_record, TyreSettings, DEFAULT_MIN_SPEED_M_PER_S};
use std::f64::consts::TAU;
use std::hint::black_box;

const IMU_HZ: f64 = 1000.0;
const SPEED_HZ: f64 = 10.0;
const MINUTE_S: f64 = 60.0;

fn tracker_minute(c: &mut Criterion) {
    let evaluator = Evaluator::new(Config::mr73()).expect("evaluator");
    let settings = TyreSettings::for_model(&evaluator);
    let config = settings.tracker(600.0, DEFAULT_MIN_SPEED_M_PER_S);
    let speed = 16.0;
    let samples = (MINUTE_S * IMU_HZ) as usize;
    let per_speed = (IMU_HZ / SPEED_HZ) as usize;
    let rev_hz = speed / (TAU * settings.radius_m);
    c.bench_function("order tracker: one minute of 3 IMUs at 1 kHz", |b| {
        b.iter(|| {
            let mut tracker = OrderTracker::new(config, 3);
            for n in 0..samples {
                let t = n as f64 / IMU_HZ;
                if n % per_speed == 0 {
                    tracker.push_speed(SpeedSample {
                        time_s: t,
                        speed_m_per_s: speed,
                    });
                }
                let x = (TAU * 1.003 * rev_hz * t).sin();
                for site in 0..3 {
                    tracker.push_imu(site, t, [9.8 + x, 0.1 * x, 0.05 * x]);
                }
            }
            black_box(tracker.revolutions(0).count())
        })
    });
}

fn estimate_span(c: &mut Criterion) {
    let segment = |duration_s, kmh: f64| Segment {
        duration_s,
        operating_point: OperatingPoint {
            speed_m_per_s: kmh / 3.6,
            load_fraction: 0.6,
        },
    };
    let history = History::new(vec![segment(200.0, 54.0), segment(400.0, 65.0)]).expect("history");
    let mut evaluator = Evaluator::new(Config::mr73()).expect("evaluator");
    let spec = SynthSpec {
        bogie_imus: true,
        radius_spread: 0.005,
        ..SynthSpec::default()
    };
    let record = generate(&mut evaluator, &history, &spec).expect("record");
    let settings = TyreSettings::for_model(&evaluator);
    let sites = track_record(
        &record,
        &ImuSite::ALL,
        settings.tracker(600.0, DEFAULT_MIN_SPEED_M_PER_S),
    );
    let mut group = c.benchmark_group("tyre estimate");
    group.sample_size(10);
    group.bench_function("10 minutes, 3 IMUs", |b| {
        b.iter(|| {
            black_box(estimate(&sites, &|_| 0.6, &mut evaluator, &settings).expect("estimate"))
        })
    });
    group.finish();
}

criterion_group!(benches, tracker_minute, estimate_span);
criterion_main!(benches);
