//! The pipeline's physics at the default operating points, its input validation and its cache.

use metro_ride::evaluate::{EvaluateError, Evaluator, OperatingPoint, RideReport};
use metro_ride::params::Config;
use metro_ride::thesis::ThesisResults;

fn at(config: Config, kmh: f64, load: f64) -> RideReport {
    Evaluator::new(config)
        .expect("evaluator")
        .evaluate(OperatingPoint {
            speed_m_per_s: kmh / 3.6,
            load_fraction: load,
        })
        .expect("evaluate")
}

/// The thesis gives 0.38-0.63 m/s² over its speeds and loads on its measured track (sec. 6.3
/// bullet 3, printed to 0.01 m/s²). Ours at its design point, on the assumed power-law track,
/// lies below that range, as docs/validation.md reports: this pins the figure the README's
/// `metro_ride rms --speed-kmh 60` prints (0.3365 m/s², to its last digit) and the deviation
/// from the thesis, so that a change of either has to update the documents that state them.
#[test]
fn weighted_vertical_rms_at_60_kmh_is_below_the_thesis_range() {
    let r = at(Config::mr73(), 60.0, 1.0);
    let a = r.vertical.weighted.total;
    assert!((a - 0.3365).abs() <= 0.00005, "weighted vertical rms {a}");
    let thesis = ThesisResults::embedded()
        .conclusion("magnitude")
        .expect("sec. 6.3 bullet 3");
    let ([low, _], Some(printed)) = (
        thesis.range_m_per_s2.expect("range"),
        thesis.range_precision_m_per_s2,
    ) else {
        panic!("bullet 3 states its range and precision");
    };
    // Below the thesis's lowest value by more than the thesis's own precision: 11 % low.
    assert!(a < low - printed, "{a} against the thesis's {low}");
    println!(
        "60 km/h: {a:.4} m/s², {:+.1} % against the thesis's lowest {low}",
        100.0 * (a / low - 1.0)
    );
    let parts = r.vertical.weighted;
    assert!((parts.total.powi(2) - parts.track.powi(2) - parts.wheel.powi(2)).abs() < 1e-12);
}

#[test]
fn switching_the_wheel_defects_off_lowers_the_response() {
    let with = at(Config::mr73(), 60.0, 1.0);
    let mut c = Config::mr73();
    c.wheels.enabled = false;
    let without = at(c, 60.0, 1.0);
    assert_eq!(without.vertical.weighted.wheel, 0.0);
    assert!(without.vertical.weighted.total < with.vertical.weighted.total);
    assert_eq!(
        without.vertical.weighted.track,
        with.vertical.weighted.track
    );
}

#[test]
fn with_the_track_off_only_lines_at_wheel_harmonics_remain() {
    let mut c = Config::mr73();
    c.track.enabled = false;
    let mut e = Evaluator::new(c).expect("evaluator");
    let op = OperatingPoint {
        speed_m_per_s: 60.0 / 3.6,
        load_fraction: 1.0,
    };
    let spectra = e.spectra(op).expect("spectra");
    assert!(spectra.track_psd.iter().flatten().all(|&s| s == 0.0));
    let r = e.evaluate(op).expect("evaluate");
    assert_eq!(r.vertical.weighted.track, 0.0);
    assert!(r.vertical.weighted.wheel > 0.0);
    let f_w = r.wheel_frequency_hz;
    for lines in &spectra.wheel_lines {
        assert!(!lines.is_empty());
        for (k, l) in lines.iter().enumerate() {
            assert!((l.freq_hz - (k + 1) as f64 * f_w).abs() < 1e-12 * l.freq_hz);
        }
    }
}

#[test]
fn standing_car_has_zero_rms() {
    let r = at(Config::mr73(), 0.0, 1.0);
    for axis in [r.vertical, r.roll, r.pitch] {
        for p in [axis.overall, axis.weighted, axis.band] {
            assert_eq!((p.track, p.wheel, p.total), (0.0, 0.0, 0.0));
        }
    }
    assert_eq!(r.wheel_frequency_hz, 0.0);
    assert!(r.nearest_mode.is_none());
}

#[test]
fn bad_operating_points_are_errors_naming_the_value() {
    let mut e = Evaluator::new(Config::mr73()).expect("evaluator");
    for (v, load, needle) in [
        (-1.0, 1.0, "got -1"),
        (f64::NAN, 1.0, "got NaN"),
        (f64::INFINITY, 1.0, "got inf"),
        (30.0, 1.0, "got 30"),
        (10.0, -0.2, "got -0.2"),
        (10.0, f64::NAN, "got NaN"),
        (10.0, 9.0, "got 9"),
    ] {
        let err = e
            .evaluate(OperatingPoint {
                speed_m_per_s: v,
                load_fraction: load,
            })
            .unwrap_err();
        assert!(err.to_string().contains(needle), "{err}");
        assert!(matches!(
            err,
            EvaluateError::Speed { .. } | EvaluateError::Load(_)
        ));
    }
}

#[test]
fn speed_changes_reuse_the_modal_model_and_load_changes_rebuild_it() {
    let mut e = Evaluator::new(Config::mr73()).expect("evaluator");
    for kmh in [20.0, 40.0, 60.0] {
        e.evaluate(OperatingPoint {
            speed_m_per_s: kmh / 3.6,
            load_fraction: 1.0,
        })
        .expect("eval");
    }
    assert_eq!(e.decompositions(), 1);
    e.evaluate(OperatingPoint {
        speed_m_per_s: 10.0,
        load_fraction: 0.5,
    })
    .expect("eval");
    assert_eq!(e.decompositions(), 2);
    // A rejected point changes nothing.
    let _ = e.evaluate(OperatingPoint {
        speed_m_per_s: 10.0,
        load_fraction: 5.0,
    });
    e.evaluate(OperatingPoint {
        speed_m_per_s: 12.0,
        load_fraction: 0.5,
    })
    .expect("eval");
    assert_eq!(e.decompositions(), 2);
}

#[test]
fn evaluation_is_deterministic() {
    let a = at(Config::mr73(), 47.0, 0.8);
    let b = at(Config::mr73(), 47.0, 0.8);
    assert_eq!(a, b);
}

/// A load's modes are updated from one fixed reference decomposition, so the report at a
/// load is the same, bit for bit, whichever loads were evaluated before it.
#[test]
fn a_report_does_not_depend_on_the_loads_before_it() {
    let point = |load_fraction| OperatingPoint {
        speed_m_per_s: 47.0 / 3.6,
        load_fraction,
    };
    let fresh = at(Config::mr73(), 47.0, 0.8);
    let mut e = Evaluator::new(Config::mr73()).expect("evaluator");
    for load in [0.0, 1.2, 0.3] {
        e.evaluate(point(load)).expect("eval");
    }
    assert_eq!(e.evaluate(point(0.8)).expect("eval"), fresh);
}

#[test]
fn eq_2_23_eccentricities_are_3_5_to_4_8_times_smaller_than_table_4_4() {
    // model-notes "Excitation": both sources are supported; this pins the factor between them.
    let table = Config::mr73();
    let mut poly = Config::mr73();
    poly.wheels.eccentricity_source = metro_ride::params::EccentricitySource::OorPolynomial;
    let e_table = metro_ride::excitation::wheel::WheelExcitation::from_config(&table);
    let e_poly = metro_ride::excitation::wheel::WheelExcitation::from_config(&poly);
    for (t, p) in e_table.eccentricity_m().iter().zip(e_poly.eccentricity_m()) {
        let ratio = t / p;
        assert!((3.4..=5.0).contains(&ratio), "table/polynomial = {ratio}");
    }
    // The unbalance (and only it) changes the wheel part.
    let a = at(table, 60.0, 1.0);
    let b = at(poly, 60.0, 1.0);
    assert_ne!(a.vertical.weighted.wheel, b.vertical.weighted.wheel);
    assert_eq!(a.vertical.weighted.track, b.vertical.weighted.track);
}
