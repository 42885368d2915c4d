//! Benchmark of bag replay (`metro_ride replay --as-fast-as-possible`): the inputs of the
//! longest test bag, `tests/data/line_segment` (1,320 speed and load messages, 200 computed
//! evaluations), through the node's engine. Criterion reports input messages per second.

use std::collections::BTreeMap;
use std::path::PathBuf;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use metro_ride::evaluate::{Evaluator, OperatingPoint};
use metro_ride::node_config::settings::NodeSettings;
use metro_ride::params::Config;
use metro_ride::replay::{read_inputs, replay, Pace};
use std::hint::black_box;

fn line_segment(c: &mut Criterion) {
    let bag = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/line_segment");
    let log = read_inputs(&bag, "/train/speed", "/train/load").expect("line_segment inputs");
    let settings = NodeSettings::from_parameters(&BTreeMap::new(), false, |t| t.to_string())
        .expect("default settings");
    // The full-load reference decomposition is built once, as the CLI's first evaluation does;
    // each replay then starts from a copy of that evaluator.
    let mut warm = Evaluator::new(Config::mr73()).expect("evaluator");
    warm.evaluate(OperatingPoint {
        speed_m_per_s: settings.initial_speed_m_per_s,
        load_fraction: settings.initial_load_fraction,
    })
    .expect("initial point");
    let mut group = c.benchmark_group("replay");
    group.throughput(Throughput::Elements(log.samples.len() as u64));
    group.bench_function("line_segment inputs", |b| {
        b.iter(|| {
            let mut evaluator = warm.clone();
            black_box(replay(
                &log,
                &mut evaluator,
                &settings,
                Pace::AsFastAsPossible,
                |_| {},
            ))
        })
    });
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30);
    targets = line_segment
}
criterion_main!(benches);
