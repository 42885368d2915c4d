use super::*;
use crate::evaluate::{Evaluator, OperatingPoint};
use crate::params::Config;
use crate::response::ImuSite;
use num_complex::Complex64;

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

#[test]
fn the_floor_is_bit_identical_with_or_without_the_bogie_imus() {
    let history = History::new(vec![
        Segment {
            duration_s: 12.0,
            operating_point: op(14.0, 0.3),
        },
        Segment {
            duration_s: 8.0,
            operating_point: op(18.0, 0.9),
        },
    ])
    .expect("history");
    let run = |bogie_imus| {
        let mut evaluator = Evaluator::new(Config::mr73()).expect("evaluator");
        let spec = SynthSpec {
            seed: 21,
            bogie_imus,
            ..SynthSpec::default()
        };
        generate(&mut evaluator, &history, &spec).expect("synthesis")
    };
    let (floor_only, with_bogies) = (run(false), run(true));
    assert!(floor_only.bogies.is_none());
    let bogies = with_bogies.bogies.clone().expect("bogie series");
    let same_floor = Record {
        bogies: None,
        ..with_bogies.clone()
    };
    assert_eq!(
        floor_only, same_floor,
        "floor, drift and inputs bit for bit"
    );
    for (site, series) in ImuSite::BOGIES.iter().zip(&bogies) {
        assert_eq!(with_bogies.bogie(*site), Some(series));
        for c in [
            &series.vertical_m_per_s2,
            &series.roll_rate_rad_per_s,
            &series.pitch_rate_rad_per_s,
        ] {
            assert_eq!(c.len(), floor_only.len());
            assert!(c.iter().all(|x| x.is_finite()));
        }
        // Gravity on the bogie's vertical too: the dynamic part has no DC line.
        let mean = series.vertical_m_per_s2.iter().sum::<f64>() / floor_only.len() as f64;
        assert!(
            (mean - STANDARD_GRAVITY_M_PER_S2).abs() < 1e-2,
            "{site:?}: {mean}"
        );
    }
    // The bogies move otherwise than the floor and than each other.
    assert_ne!(bogies[0].vertical_m_per_s2, floor_only.vertical_m_per_s2);
    assert_ne!(bogies[0].roll_rate_rad_per_s, bogies[1].roll_rate_rad_per_s);
    // 20 s at 5 Hz up to the last sample (19.995 s): 100 samples, each the stretch's values.
    assert_eq!(floor_only.inputs.len(), 100);
    let p = floor_only.inputs[60];
    assert_eq!((p.time_s, p.operating_point), (12.0, op(18.0, 0.9)));
    assert_eq!(floor_only.inputs[59].operating_point, op(14.0, 0.3));
}

#[test]
fn a_wheel_line_keeps_the_phase_of_the_distance_run_through_a_ramp() {
    // One tyre out of round, no track, no radius spread: each segment's vertical line k is
    // Re(c_k·e^{ik(Θ_0 + D(t)/r)}), c_k the model's response at the segment's speed, so
    // demodulating by the nominal angle D(t)/r gives c_k·e^{ikΘ_0} in every segment. An angle
    // integrating the stepped speed instead of the sampled one would lag by k·Δv·T_in/(2r)
    // = 0.44·k rad after each 2 m/s step at 5 Hz: 44 % of |c_k| per step.
    let mut config = Config::mr73();
    config.track.enabled = false;
    for j in 1..crate::model::N_WHEEL {
        config.wheels.oor_m[j] = 0.0;
        config.wheels.eccentricity_m[j] = 0.0;
    }
    let speeds = [6.0, 8.0, 10.0, 12.0, 14.0];
    let segment_s = 8.0;
    let history = History::new(
        speeds
            .iter()
            .map(|&v| Segment {
                duration_s: segment_s,
                operating_point: op(v, 0.5),
            })
            .collect(),
    )
    .expect("history");
    let mut evaluator = Evaluator::new(config.clone()).expect("evaluator");
    let spec = SynthSpec {
        seed: 4,
        radius_spread: 0.0,
        bogie_imus: true,
        ..SynthSpec::default()
    };
    let record = generate(&mut evaluator, &history, &spec).expect("synthesis");
    let radius = config.vehicle.tyre.radius_m;
    let trace = record.speed_trace();
    let theta0 = record.drift.start_angle_rad[0];
    let front = record.bogie(ImuSite::BogieFront).expect("front bogie");
    let channels = [
        (ImuSite::Floor.channels()[0], &record.vertical_m_per_s2),
        (ImuSite::BogieFront.channels()[0], &front.vertical_m_per_s2),
    ];
    let dt = 1.0 / record.rate_hz;
    for (s, &v) in speeds.iter().enumerate() {
        // Past the 1 s blend of the line amplitudes, before the next step's speed line.
        let first = ((s as f64 * segment_s + 1.5) * record.rate_hz) as usize;
        let last = (((s + 1) as f64 * segment_s - 0.5) * record.rate_hz) as usize;
        let n = (last - first) as f64;
        let lines = evaluator.wheels().lines(v, record.band_high_hz);
        let response = evaluator.response_model(0.5).expect("response");
        for (channel, samples) in channels {
            let terms = response.wheel_line_terms_of(&lines, &[response.imu_output(channel)]);
            let c: Vec<Complex64> = terms[0].iter().map(|t| t.each_wheel[0]).collect();
            // |mean of e^{imΘ}| over the window at constant speed: 1/(n·|sin(m·ω·dt/2)|).
            let leak = |m: usize| 1.0 / (n * (m as f64 * v / radius * dt / 2.0).sin().abs());
            for k in [1usize, 2] {
                let phasor: Complex64 = (first..last)
                    .map(|i| {
                        let angle = trace.distance_m(i as f64 * dt) / radius;
                        let x = samples[i] - STANDARD_GRAVITY_M_PER_S2;
                        x * Complex64::from_polar(1.0, -(k as f64) * angle)
                    })
                    .sum::<Complex64>()
                    * (2.0 / n);
                let want = c[k - 1] * Complex64::from_polar(1.0, k as f64 * theta0);
                // The other lines and the conjugates leak into the window's mean.
                let bound: f64 = (1..=c.len())
                    .map(|h| {
                        let other = if h == k { 0.0 } else { leak(h.abs_diff(k)) };
                        c[h - 1].norm() * (other + leak(h + k))
                    })
                    .sum();
                let error = (phasor - want).norm();
                assert!(
                    error <= bound + 1e-9 * want.norm() && bound < 0.2 * want.norm(),
                    "{} at {v} m/s, k = {k}: {phasor} against {want} (error {error}, bound {bound})",
                    channel.name()
                );
            }
        }
    }
}

#[test]
fn an_input_rate_above_the_record_rate_is_refused() {
    let mut evaluator = Evaluator::new(Config::mr73()).expect("evaluator");
    let history = History::constant(op(10.0, 0.5), 1.0).expect("history");
    let spec = SynthSpec {
        input_rate_hz: 400.0,
        ..SynthSpec::default()
    };
    let err = generate(&mut evaluator, &history, &spec).expect_err("input rate");
    assert_eq!(
        err.to_string(),
        "input_rate_hz = 400: must be at most rate_hz (200)"
    );
}
