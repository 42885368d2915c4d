use super::*;
use crate::evaluate::{Evaluator, OperatingPoint};
use crate::params::Config;

fn report(speed_m_per_s: f64) -> RideReport {
    let mut e = Evaluator::new(Config::mr73()).expect("evaluator");
    e.evaluate(OperatingPoint {
        speed_m_per_s,
        load_fraction: 1.0,
    })
    .expect("report")
}

#[test]
fn the_window_averages_mean_squares_over_time_not_rms_values() {
    let (slow, fast) = (report(11.0), report(19.0));
    let mut w = PredictedWindow::default();
    w.add(&slow, 3.0);
    w.add(&fast, 7.0);
    w.add(&fast, f64::NAN);
    w.add(&fast, -1.0);
    let p = w.take().expect("a prediction");
    assert_eq!(p.duration_s, 10.0);
    let (a, b) = (slow.vertical.weighted, fast.vertical.weighted);
    let expected = ((3.0 * a.total.powi(2) + 7.0 * b.total.powi(2)) / 10.0).sqrt();
    let worst =
        ((3.0 * a.total_worst_case.powi(2) + 7.0 * b.total_worst_case.powi(2)) / 10.0).sqrt();
    assert!((p.vertical.expected - expected).abs() <= 1e-12 * expected);
    assert!((p.vertical.worst_case - worst).abs() <= 1e-12 * worst);
    // The rms of a mixture exceeds the time-mean of the rms values unless they are equal.
    let mean_of_rms = (3.0 * a.total + 7.0 * b.total) / 10.0;
    assert!(a.total != b.total && p.vertical.expected > mean_of_rms);
    // At a single point the window is that point's report, and its total is the report's.
    let mut one = PredictedWindow::default();
    one.add(&slow, 5.0);
    let p = one.take().expect("a prediction");
    let total = p.point_total();
    let rel = |x: f64, y: f64| (x - y).abs() / y;
    let worst = slow.point_vibration_total_value_worst_case_m_per_s2;
    assert!(rel(total.expected, slow.point_vibration_total_value_m_per_s2) < 1e-12);
    assert!(rel(total.worst_case, worst) < 1e-12);
    // The wheel lines' bound of the total is the point rule on the axes' wheel bounds: a finite
    // value within the total worst case (which adds the track part).
    let w = |a: &crate::comfort::metrics::Parts| a.wheel_worst_case;
    let wheel = point_vibration_total_value(
        w(&slow.vertical.weighted),
        w(&slow.roll.weighted),
        w(&slow.pitch.weighted),
    );
    assert!(rel(total.wheel_worst_case, wheel) < 1e-12);
    assert!(total.wheel_worst_case.is_finite() && total.wheel_worst_case <= total.worst_case);
    assert!(one.take().is_none(), "take starts a fresh window");
}

fn rms(expected: f64, worst_case: f64) -> PredictedRms {
    PredictedRms {
        expected,
        worst_case,
        wheel_worst_case: worst_case / 2.0,
    }
}

#[test]
fn an_axis_is_above_its_bound_only_past_the_margin_over_the_worst_case() {
    let p = Some(rms(0.2, 0.3));
    let within = axis(Some(0.44), p, 0.5);
    assert_eq!(within.ratio, Some(0.44 / 0.2));
    assert!(!within.above_bound, "0.44 < 0.3 × 1.5");
    assert!(axis(Some(0.46), p, 0.5).above_bound);
    let absent = axis(None, p, 0.5);
    assert_eq!((absent.ratio, absent.above_bound), (None, false));
    let unpredicted = axis(Some(1.0), None, 0.5);
    assert_eq!((unpredicted.ratio, unpredicted.above_bound), (None, false));
    let standstill = axis(Some(1e-6), Some(rms(0.0, 0.0)), 0.5);
    assert_eq!((standstill.ratio, standstill.above_bound), (None, false));
}

#[test]
fn the_watch_needs_the_excess_to_last_the_hold_time() {
    let mut w = DefectWatch::new(30.0);
    assert_eq!(w.update(0.0, 10.0, false), WatchState::Within);
    assert_eq!(
        w.update(10.0, 20.0, true),
        WatchState::Above { since_s: 10.0 }
    );
    assert_eq!(
        w.update(20.0, 30.0, true),
        WatchState::Above { since_s: 10.0 }
    );
    assert_eq!(
        w.update(30.0, 40.0, true),
        WatchState::Alarm { since_s: 10.0 }
    );
    assert_eq!(w.update(40.0, 50.0, false), WatchState::Within);
    assert_eq!(
        w.update(50.0, 60.0, true),
        WatchState::Above { since_s: 50.0 }
    );
}

#[test]
fn only_a_line_above_the_bound_of_all_wheel_lines_is_named() {
    let lines = [
        LineMeanSquare {
            freq_hz: 2.0,
            mean_square: 0.010,
        },
        LineMeanSquare {
            freq_hz: 4.0,
            mean_square: 0.002,
        },
        LineMeanSquare {
            freq_hz: 6.0,
            mean_square: 0.0041,
        },
    ];
    // Worst case of all wheel lines: 0.064 m/s² rms, 0.004096 (m/s²)².
    assert_eq!(excess(&lines, &[1, 2, 3], 0.064), vec![1, 3]);
    assert!(excess(&lines, &[1, 2, 3], 0.2).is_empty());
}
