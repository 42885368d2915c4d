//! Benchmarks of the evaluation pipeline: a speed-only change (cached modal model) and a load
//! change (model, modal update from the full-load decomposition and stored transfer functions
//! rebuilt).

use criterion::{criterion_group, criterion_main, Criterion};
use metro_ride::evaluate::{Evaluator, OperatingPoint};
use metro_ride::params::Config;
use std::hint::black_box;

fn speed_change(c: &mut Criterion) {
    let mut e = Evaluator::new(Config::mr73()).expect("evaluator");
    let mut v = 10.0;
    c.bench_function("evaluate after a speed-only change", |b| {
        b.iter(|| {
            v = if v > 20.0 { 10.0 } else { v + 0.37 };
            black_box(e.evaluate(OperatingPoint {
                speed_m_per_s: v,
                load_fraction: 1.0,
            }))
        })
    });
}

fn load_change(c: &mut Criterion) {
    let mut e = Evaluator::new(Config::mr73()).expect("evaluator");
    let mut load = 0.5;
    c.bench_function("evaluate after a load change", |b| {
        b.iter(|| {
            load = if load > 1.2 { 0.5 } else { load + 0.01 };
            black_box(e.evaluate(OperatingPoint {
                speed_m_per_s: 16.7,
                load_fraction: load,
            }))
        })
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30);
    targets = speed_change, load_change
}
criterion_main!(benches);
