use super::*;
use crate::evaluate::{Evaluator, OperatingPoint};
use crate::params::Config;

fn op(speed_m_per_s: f64, load_fraction: f64) -> OperatingPoint {
    OperatingPoint {
        speed_m_per_s,
        load_fraction,
    }
}

fn synth(history: &History, seed: u64) -> Record {
    let mut evaluator = Evaluator::new(Config::mr73()).expect("evaluator");
    let spec = SynthSpec {
        seed,
        ..SynthSpec::default()
    };
    generate(&mut evaluator, history, &spec).expect("synthesis")
}

#[test]
fn the_same_seed_gives_the_same_samples_and_another_seed_others() {
    let history = History::constant(op(16.0, 0.5), 20.0).expect("history");
    let (a, b, c) = (
        synth(&history, 11),
        synth(&history, 11),
        synth(&history, 12),
    );
    assert_eq!(a, b, "bit-identical records from one seed");
    let differing = a
        .vertical_m_per_s2
        .iter()
        .zip(&c.vertical_m_per_s2)
        .filter(|(x, y)| x != y)
        .count();
    // Two independent draws agree on no sample but by chance (a continuous distribution).
    assert!(
        differing > a.len() - 10,
        "{differing} of {} differ",
        a.len()
    );
}

#[test]
fn a_history_has_its_samples_and_the_operating_point_of_each_stretch() {
    let history = History::new(vec![
        Segment {
            duration_s: 10.0,
            operating_point: op(12.5, 0.2),
        },
        Segment {
            duration_s: 5.5,
            operating_point: op(20.0, 1.0),
        },
    ])
    .expect("history");
    let record = synth(&history, 3);
    // 15.5 s at 200 Hz: the segment ends fall on whole samples.
    assert_eq!(record.len(), 3100);
    assert_eq!(history.operating_point_at(9.99), op(12.5, 0.2));
    assert_eq!(history.operating_point_at(10.0), op(20.0, 1.0));
    assert_eq!(history.operating_point_at(99.0), op(20.0, 1.0));
    assert!((history.duration_s() - 15.5).abs() < 1e-12);
    let finite = [
        &record.vertical_m_per_s2,
        &record.roll_rate_rad_per_s,
        &record.pitch_rate_rad_per_s,
    ]
    .iter()
    .all(|c| c.iter().all(|x| x.is_finite()));
    assert!(finite);
}

#[test]
fn bad_inputs_name_the_field_and_the_value() {
    let mut evaluator = Evaluator::new(Config::mr73()).expect("evaluator");
    let history = History::constant(op(10.0, 0.5), 1.0).expect("history");
    let spec = SynthSpec {
        rate_hz: 1.0,
        ..SynthSpec::default()
    };
    let err = generate(&mut evaluator, &history, &spec).expect_err("rate below range");
    assert_eq!(
        err.to_string(),
        "rate_hz = 1: must be within [10, 10000] Hz"
    );
    let err = History::constant(op(10.0, 0.5), -1.0).expect_err("negative duration");
    assert_eq!(
        err.to_string(),
        "segments[0].duration_s = -1: must be within (0, 86400] s"
    );
    let err = Defect {
        wheel: 8,
        oor_factor: 4.0,
    }
    .apply(&Config::mr73())
    .expect_err("no ninth wheel");
    assert!(err.to_string().contains("defect wheel = 8"), "{err}");
    let too_fast = History::constant(op(1000.0, 0.5), 1.0).expect("history");
    let err = generate(&mut evaluator, &too_fast, &SynthSpec::default()).expect_err("speed");
    assert!(err.to_string().contains("speed"), "{err}");
}

#[test]
fn a_defect_scales_that_wheels_out_of_roundness_only() {
    let config = Config::mr73();
    let worn = Defect {
        wheel: 2,
        oor_factor: 4.0,
    }
    .apply(&config)
    .expect("defect");
    for j in 0..crate::model::N_WHEEL {
        let factor = if j == 2 { 4.0 } else { 1.0 };
        assert_eq!(worn.wheels.oor_m[j], factor * config.wheels.oor_m[j]);
    }
}

#[test]
fn a_series_is_cut_into_stretches_at_the_mean_speed_and_the_starting_load() {
    let point = |time_s, v, l| TimedPoint {
        time_s,
        operating_point: op(v, l),
    };
    let series = [
        point(0.0, 10.0, 0.5),
        point(5.0, 20.0, 0.5),
        point(12.0, 0.0, 1.0),
    ];
    let history = History::from_series(&series, 20.0, 10.0).expect("history");
    // [0, 10): 10 m/s for 5 s, 20 m/s for 5 s; [10, 20): 20 m/s for 2 s, 0 for 8 s, and the
    // load held at t = 10 is still 0.5.
    let want = [(10.0, op(15.0, 0.5)), (10.0, op(4.0, 0.5))];
    assert_eq!(history.segments().len(), 2);
    for (s, (d, p)) in history.segments().iter().zip(want) {
        assert!((s.duration_s - d).abs() < 1e-12);
        assert!((s.operating_point.speed_m_per_s - p.speed_m_per_s).abs() < 1e-12);
        assert_eq!(s.operating_point.load_fraction, p.load_fraction);
    }
    let backwards = [point(3.0, 1.0, 0.5), point(2.0, 1.0, 0.5)];
    let err = History::from_series(&backwards, 10.0, 5.0).expect_err("out of order");
    assert!(err.to_string().contains("sample 1 at 2 s"), "{err}");
}
