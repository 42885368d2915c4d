//! Benchmarks of the measured-vibration meter: one axis's weighting + metrics (the target of
//! issue 19 is ≥ 2 million samples/s per axis on one core), and the whole `Meter::push` of a
//! three-axis sample (time base, three channels, no line probes and with six; at 1 kHz and at
//! 10 kHz), the same on a clock whose rate hops every 20 samples (issue 30: the meter must not
//! redesign per sample), and the cost of one filter design.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use metro_ride::comfort::weighting::Weighting;
use metro_ride::meter::channel::{Channel, Quantity};
use metro_ride::meter::stream::Sample;
use metro_ride::meter::{Meter, MeterConfig};
use std::f64::consts::TAU;
use std::hint::black_box;

const RATE_HZ: f64 = 1000.0;
const SAMPLES: usize = 100_000;

/// A broadband-ish test signal: three sinusoids, no two commensurate.
fn signal(i: usize) -> f64 {
    let t = i as f64 / RATE_HZ;
    (TAU * 1.3 * t).sin() + 0.5 * (TAU * 7.1 * t).sin() + 0.2 * (TAU * 31.7 * t).sin()
}

fn one_axis(c: &mut Criterion) {
    let values: Vec<f64> = (0..SAMPLES).map(signal).collect();
    let mut group = c.benchmark_group("meter axis (weighting + metrics)");
    group.throughput(Throughput::Elements(SAMPLES as u64));
    let cases = [
        (
            "vertical Wk + Wf",
            Quantity::Acceleration,
            Weighting::Wk,
            true,
        ),
        (
            "roll We on rates (s·We)",
            Quantity::Rate,
            Weighting::We,
            false,
        ),
    ];
    for (name, quantity, weighting, sickness) in cases {
        group.bench_function(name, |b| {
            let mut ch = Channel::new(quantity, weighting, sickness, 1.0 / RATE_HZ, 0.25)
                .expect("channel at 1 kHz");
            b.iter(|| {
                for (i, &v) in values.iter().enumerate() {
                    ch.step(1, Some(9.81 + v), i as f64 / RATE_HZ);
                }
                black_box(ch.take_window())
            })
        });
    }
    group.finish();
}

fn whole_meter(c: &mut Criterion) {
    let mut group = c.benchmark_group("meter push (3 axes)");
    group.throughput(Throughput::Elements(SAMPLES as u64));
    for (rate_hz, lines) in [(RATE_HZ, 0usize), (RATE_HZ, 6), (10_000.0, 0)] {
        let samples: Vec<Sample> = (0..SAMPLES)
            .map(|i| Sample {
                stamp_s: i as f64 / rate_hz,
                vertical_m_per_s2: Some(9.81 + signal(i)),
                roll_rate_rad_per_s: Some(0.1 * signal(i + 7)),
                pitch_rate_rad_per_s: Some(0.05 * signal(i + 13)),
            })
            .collect();
        let name = format!("{lines} line probes at {rate_hz} Hz");
        group.bench_function(name, |b| {
            let mut m = Meter::new(MeterConfig::default()).expect("default meter");
            let freqs: Vec<f64> = (1..=lines).map(|k| 4.2 * k as f64).collect();
            m.set_line_frequencies(&freqs).expect("valid frequencies");
            let mut offset = 0.0;
            b.iter(|| {
                for s in &samples {
                    let mut s = *s;
                    s.stamp_s += offset;
                    black_box(m.push(s));
                }
                offset += SAMPLES as f64 / rate_hz;
                black_box(m.close_window())
            })
        });
    }
    group.finish();
}

/// A garbage clock: a new rate, log-uniform in 50 Hz-5 kHz, every 20 samples (on main each
/// of the ~5000 "rate changes" per 100 000 samples designed the filters anew).
fn wandering_clock(c: &mut Criterion) {
    let mut x: u64 = 0x9E3779B97F4A7C15;
    let mut t = 0.0;
    let mut period = 1e-3;
    let stamps: Vec<f64> = (0..SAMPLES)
        .map(|i| {
            if i % 20 == 0 {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                let u = (x >> 11) as f64 / (1u64 << 53) as f64;
                period = 1.0 / (50.0 * 100f64.powf(u));
            }
            t += period;
            t
        })
        .collect();
    let span = t;
    let mut group = c.benchmark_group("meter push (3 axes)");
    group.throughput(Throughput::Elements(SAMPLES as u64));
    group.bench_function("rate hopping every 20 samples", |b| {
        let mut m = Meter::new(MeterConfig::default()).expect("default meter");
        let mut offset = 0.0;
        b.iter(|| {
            for (i, &t) in stamps.iter().enumerate() {
                black_box(m.push(Sample {
                    stamp_s: t + offset,
                    vertical_m_per_s2: Some(9.81 + signal(i)),
                    roll_rate_rad_per_s: Some(0.1 * signal(i + 7)),
                    pitch_rate_rad_per_s: Some(0.05 * signal(i + 13)),
                }));
            }
            offset += span + 1.0;
            black_box(m.close_window())
        })
    });
    group.finish();
}

/// What a start, a rate change or a retune costs per filter.
fn design(c: &mut Criterion) {
    use metro_ride::meter::filter::{DigitalWeighting, Input};
    c.bench_function("design Wk at 1 kHz", |b| {
        b.iter(|| DigitalWeighting::design(Weighting::Wk, Input::Acceleration, black_box(RATE_HZ)))
    });
    c.bench_function("design We on rates at 10 kHz", |b| {
        b.iter(|| DigitalWeighting::design(Weighting::We, Input::Rate, black_box(10_000.0)))
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = one_axis, whole_meter, wandering_clock, design
}
criterion_main!(benches);
