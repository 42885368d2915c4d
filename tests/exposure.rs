//! The A(8) daily exposure: energy-equivalent accumulation over changing operating points,
//! the ISO 2631-1 caution zone and the EU action and limit values, resets at the shift start.

use metro_ride::engine::convert;
use metro_ride::exposure::{
    eu_level, health_zone, EuLevel, ExposureLimits, ExposureMeter, HealthZone, ShiftExposure,
    ShiftSchedule, EU_ACTION_VALUE_M_PER_S2, EU_LIMIT_VALUE_M_PER_S2, HGCZ_LOWER_8H_M_PER_S2,
    HGCZ_UPPER_8H_M_PER_S2, REFERENCE_DURATION_S,
};
use metro_ride::msg::{Header, RideExposure};
use ros2_client::builtin_interfaces::Time;

const HOUR: f64 = 3600.0;

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * a.abs().max(b.abs()).max(1.0)
}

#[test]
fn constant_operating_point_for_8_h_gives_a_w() {
    for a_w in [0.0, 0.3, 0.626, 1.4] {
        // One 8 h interval, and 28 800 one-second evaluations.
        let mut once = ExposureMeter::default();
        once.add(a_w, REFERENCE_DURATION_S).expect("add");
        let mut steps = ExposureMeter::default();
        for _ in 0..28_800 {
            steps.add(a_w, 1.0).expect("add");
        }
        for m in [&once, &steps] {
            assert!((m.a8() - a_w).abs() < 1e-9, "{} vs {a_w}", m.a8());
            assert!((m.equivalent_rms() - a_w).abs() < 1e-9);
            assert!((m.duration_s() - REFERENCE_DURATION_S).abs() < 1e-6);
        }
    }
}

#[test]
fn two_halves_combine_energy_equivalently() {
    let (a1, a2) = (0.4, 0.9);
    let mut m = ExposureMeter::default();
    m.add(a1, 4.0 * HOUR).expect("add");
    m.add(a2, 4.0 * HOUR).expect("add");
    assert!(close(m.a8(), ((a1 * a1 + a2 * a2) / 2.0).sqrt()));
    // Shorter than 8 h: A(8) = a_w,eq·√(T/8 h).
    let mut short = ExposureMeter::default();
    short.add(0.8, 2.0 * HOUR).expect("add");
    assert!(close(short.a8(), 0.8 * 0.5));
    assert!(close(short.equivalent_rms(), 0.8));
    // The order of the intervals does not matter.
    let mut reversed = ExposureMeter::default();
    reversed.add(a2, 4.0 * HOUR).expect("add");
    reversed.add(a1, 4.0 * HOUR).expect("add");
    assert!(close(reversed.a8(), m.a8()));
}

#[test]
fn zones_use_the_stated_values() {
    assert_eq!(HGCZ_LOWER_8H_M_PER_S2, 0.45);
    assert_eq!(HGCZ_UPPER_8H_M_PER_S2, 0.90);
    assert_eq!(EU_ACTION_VALUE_M_PER_S2, 0.5);
    assert_eq!(EU_LIMIT_VALUE_M_PER_S2, 1.15);
    let l = ExposureLimits::default();
    for (a8, zone, eu) in [
        (0.0, HealthZone::BelowCaution, EuLevel::BelowAction),
        (0.449, HealthZone::BelowCaution, EuLevel::BelowAction),
        (0.45, HealthZone::CautionZone, EuLevel::BelowAction),
        (0.5, HealthZone::CautionZone, EuLevel::ActionValueReached),
        (0.9, HealthZone::CautionZone, EuLevel::ActionValueReached),
        (0.901, HealthZone::AboveCaution, EuLevel::ActionValueReached),
        (1.15, HealthZone::AboveCaution, EuLevel::LimitValueReached),
    ] {
        assert_eq!(health_zone(a8, &l), zone, "{a8}");
        assert_eq!(eu_level(a8, &l), eu, "{a8}");
    }
    // The meter classifies its A(8), not the momentary value: 0.626 m/s² for 1 h is
    // A(8) = 0.221, below the zone.
    let mut m = ExposureMeter::default();
    m.add(0.626, HOUR).expect("add");
    assert_eq!(m.health_zone(), HealthZone::BelowCaution);
    m.add(0.626, 7.0 * HOUR).expect("add");
    assert_eq!(m.health_zone(), HealthZone::CautionZone);
    assert_eq!(m.eu_level(), EuLevel::ActionValueReached);
}

#[test]
fn time_to_the_eu_values() {
    let mut m = ExposureMeter::default();
    // At exactly the action value, the action value is reached after 8 h.
    let t = m.time_to_reach(0.5, 0.5).expect("finite");
    assert!(close(t, REFERENCE_DURATION_S));
    assert_eq!(m.time_to_reach(0.5, 0.0), None);
    m.add(0.5, REFERENCE_DURATION_S).expect("add");
    assert_eq!(m.time_to_reach(0.5, 0.1), Some(0.0));
    let s = m.status(1.0);
    assert_eq!(s.time_to_action_s, Some(0.0));
    // A(8)² = 0.25 → 1.3225 at 1 m/s² takes (1.3225 − 0.25)·8 h.
    assert!(close(
        s.time_to_limit_s.expect("finite"),
        (1.15 * 1.15 - 0.25) * REFERENCE_DURATION_S
    ));
}

#[test]
fn reset_and_bad_input() {
    let mut m = ExposureMeter::default();
    m.add(0.7, HOUR).expect("add");
    m.reset();
    assert_eq!(
        (m.a8(), m.duration_s(), m.equivalent_rms()),
        (0.0, 0.0, 0.0)
    );
    assert!(m.add(f64::NAN, 1.0).is_err());
    assert!(m.add(-0.1, 1.0).is_err());
    assert!(m.add(0.1, -1.0).is_err());
    assert!(m.add(0.1, f64::INFINITY).is_err());
    assert_eq!(m.duration_s(), 0.0);
    assert!(ExposureMeter::new(ExposureLimits {
        caution_lower: 1.0,
        caution_upper: 0.5,
        ..ExposureLimits::default()
    })
    .is_err());
}

#[test]
fn shift_start_resets_the_period() {
    // Shift start 06:00 local, local time UTC−5.
    let schedule = ShiftSchedule::parse("06:00", -5.0 * HOUR).expect("parses");
    assert_eq!(schedule.start_s_of_day, 6.0 * HOUR);
    assert!(ShiftSchedule::parse("25:00", 0.0).is_err());
    assert!(ShiftSchedule::parse("6h", 0.0).is_err());
    // 2024-01-02 11:00 UTC = 06:00 local.
    let start = 1_704_193_200.0;
    assert_eq!(schedule.start_of(schedule.shift_of(start)), start);
    assert_eq!(schedule.shift_of(start - 1.0) + 1, schedule.shift_of(start));
    let mut shift = ShiftExposure::new(ExposureMeter::default(), schedule);
    // Evening of the previous shift: 2 h at 0.6.
    assert!(!shift
        .add_until(start - 10.0 * HOUR, 0.6, 2.0 * HOUR)
        .expect("add"));
    assert!(close(shift.meter.duration_s(), 2.0 * HOUR));
    // An interval straddling the shift start: only the 600 s after 06:00 count.
    assert!(shift.add_until(start + 600.0, 0.5, 1200.0).expect("add"));
    assert!(close(shift.meter.duration_s(), 600.0));
    assert_eq!(shift.period_start_unix_s(), Some(start));
    // Within the shift it accumulates.
    assert!(!shift.add_until(start + 1200.0, 0.5, 600.0).expect("add"));
    assert!(close(shift.meter.duration_s(), 1200.0));
    assert!(close(shift.meter.equivalent_rms(), 0.5));
}

#[test]
fn message_carries_the_status() {
    let mut m = ExposureMeter::default();
    m.add(0.626, 8.0 * HOUR).expect("add");
    let status = m.status(0.626);
    let msg = convert::exposure(Header::default(), Time::new(100, 0), &status, 0.626);
    assert!(close(msg.a8, 0.626));
    assert_eq!(msg.health_zone, RideExposure::IN_CAUTION_ZONE);
    assert_eq!(msg.eu_level, RideExposure::ACTION_VALUE_REACHED);
    assert_eq!(
        (msg.caution_zone_lower, msg.caution_zone_upper),
        (0.45, 0.9)
    );
    assert_eq!((msg.eu_action_value, msg.eu_limit_value), (0.5, 1.15));
    assert_eq!(msg.time_to_action_value, 0.0);
    assert!(msg.time_to_limit_value > 0.0);
    assert_eq!(msg.axes, "z (Wk, k = 1)");
    let idle = ExposureMeter::default().status(0.0);
    let msg = convert::exposure(Header::default(), Time::new(0, 0), &idle, 0.0);
    assert_eq!(msg.time_to_action_value, -1.0);
}
