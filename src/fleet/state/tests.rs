use super::*;
use crate::fleet::attachment::{Attachment, Gid};
use crate::fleet::keys::OutputKey;

const S: i64 = 1_000_000_000;
const T0: i64 = 1_766_000_000 * S;

fn car(id: &str) -> Car {
    Car::new("green", id).expect("valid names")
}

fn sample(id: &str, message: RideMessage, sequence: i64) -> Received {
    let output = match &message {
        RideMessage::Comfort(_) => Output::Comfort,
        RideMessage::Rms(_) => Output::Rms,
        RideMessage::Exposure(_) => Output::Exposure,
        RideMessage::Advice(_) => Output::Advice,
        RideMessage::Modes(_) => Output::Modes,
        RideMessage::Measured(_) => Output::Measured,
    };
    let car = car(id);
    let attachment = Attachment {
        sequence_number: sequence,
        source_timestamp_ns: T0 + sequence * S,
        source_gid: Gid::of_car(&car),
    };
    Received {
        key: OutputKey { car, output },
        message,
        attachment: Some(attachment),
    }
}

fn comfort(class: u8, a_w: f64, speed: f64) -> RideMessage {
    RideMessage::Comfort(RideComfort {
        comfort_class: class,
        comfort_label: format!("class {class}"),
        governing_weighted_rms: a_w,
        speed,
        load_fraction: 0.5,
        ..Default::default()
    })
}

fn exposure(a8: f64, eu_level: u8) -> RideMessage {
    RideMessage::Exposure(RideExposure {
        a8,
        eu_level,
        ..Default::default()
    })
}

#[test]
fn the_summary_takes_the_worst_of_the_online_cars_only() {
    let mut fleet = Fleet::new();
    for (id, class, a8) in [("c1", 1, 0.30), ("c2", 3, 0.20), ("c3", 4, 0.90)] {
        fleet.on_alive(&car(id), T0);
        fleet.on_sample(
            &sample(id, comfort(class, 0.1 * f64::from(class), 12.5), 1),
            T0,
        );
        fleet.on_sample(
            &sample(id, exposure(a8, RideExposure::BELOW_ACTION_VALUE), 1),
            T0,
        );
    }
    let s = fleet.summary(T0 + S);
    assert_eq!((s.cars_online, s.cars_offline), (3, 0));
    assert_eq!(
        (s.worst_comfort_class, s.worst_comfort_car.as_str()),
        (4, "green/c3")
    );
    assert_eq!(
        (s.highest_a8, s.highest_a8_car.as_str()),
        (0.90, "green/c3")
    );
    assert_eq!(s.stamp.to_nanos(), T0 + S);

    // c3 goes offline: its last values stay in its row, the summary no longer counts them.
    assert!(fleet.on_gone(&car("c3")));
    assert!(
        !fleet.on_gone(&car("c3")),
        "a second delete changes nothing"
    );
    let s = fleet.summary(T0 + 2 * S);
    assert_eq!((s.cars_online, s.cars_offline), (2, 1));
    assert_eq!(
        (s.worst_comfort_class, s.worst_comfort_car.as_str()),
        (3, "green/c2")
    );
    assert_eq!(
        (s.highest_a8, s.highest_a8_car.as_str()),
        (0.30, "green/c1")
    );
    let c3 = s.cars.iter().find(|c| c.car_id == "c3").expect("c3 listed");
    assert!(!c3.online);
    assert_eq!((c3.comfort_class, c3.a8), (4, 0.90));
    assert_eq!(
        s.cars.iter().map(|c| c.car_id.as_str()).collect::<Vec<_>>(),
        ["c1", "c2", "c3"]
    );
}

#[test]
fn a_car_with_nothing_received_has_no_values() {
    let mut fleet = Fleet::new();
    assert!(fleet.on_alive(&car("c1"), T0));
    assert!(!fleet.on_alive(&car("c1"), T0));
    let s = fleet.summary(T0);
    assert_eq!(s.worst_comfort_class, FleetCar::COMFORT_UNKNOWN);
    assert!(s.worst_comfort_car.is_empty() && s.highest_a8_car.is_empty());
    assert!(s.highest_a8.is_nan());
    let c = &s.cars[0];
    assert!(c.online && c.a_w.is_nan() && c.speed.is_nan() && c.a8.is_nan());
    assert_eq!((c.comfort_class, c.measured_status), (255, 255));
    assert_eq!(c.last_seen.to_nanos(), 0);
}

#[test]
fn sequence_gaps_are_samples_missed_and_repeats_change_nothing() {
    let mut fleet = Fleet::new();
    fleet.on_alive(&car("c1"), T0);
    assert_eq!(
        fleet.on_sample(&sample("c1", comfort(1, 0.4, 10.0), 1), T0),
        Arrival::New
    );
    // 2..=30 lost while the link was down; 31 arrives from the history cache, then again.
    assert_eq!(
        fleet.on_sample(&sample("c1", comfort(2, 0.6, 11.0), 31), T0 + 31 * S),
        Arrival::New
    );
    assert_eq!(
        fleet.on_sample(&sample("c1", comfort(5, 9.0, 0.0), 31), T0 + 32 * S),
        Arrival::Repeat
    );
    // Another key of the same car counts on its own; its first sample shows no gap (what
    // came before the centre was there is not missed).
    fleet.on_sample(&sample("c1", exposure(0.2, 0), 4), T0 + 32 * S);
    let c = fleet.car(&car("c1")).expect("seen");
    assert_eq!(c.samples_missed, 29);
    assert_eq!(
        (c.comfort_class, c.speed),
        (2, 11.0),
        "the repeat did not overwrite"
    );
    assert_eq!(c.last_seen.to_nanos(), T0 + 32 * S);
    assert_eq!(c.last_source_stamp.to_nanos(), T0 + 4 * S);
    // A restarted car starts again from 1: no gap, no repeat.
    assert_eq!(
        fleet.on_sample(&sample("c1", comfort(0, 0.2, 5.0), 1), T0 + 40 * S),
        Arrival::New
    );
    assert_eq!(fleet.car(&car("c1")).expect("seen").samples_missed, 29);
    fleet.on_link_missed(&car("c1"), 7);
    assert_eq!(fleet.car(&car("c1")).expect("seen").link_samples_missed, 7);
}

#[test]
fn alarms_come_from_a_suspected_defect_or_the_eu_limit() {
    let mut fleet = Fleet::new();
    for id in ["c1", "c2", "c3"] {
        fleet.on_alive(&car(id), T0);
    }
    let measured = |status| {
        RideMessage::Measured(RideMeasured {
            status,
            ..Default::default()
        })
    };
    fleet.on_sample(
        &sample("c1", measured(RideMeasured::STATUS_DEFECT_SUSPECTED), 1),
        T0,
    );
    fleet.on_sample(
        &sample("c2", measured(RideMeasured::STATUS_ABOVE_BOUND), 1),
        T0,
    );
    fleet.on_sample(
        &sample("c3", exposure(1.2, RideExposure::LIMIT_VALUE_REACHED), 1),
        T0,
    );
    let s = fleet.summary(T0);
    assert_eq!(s.cars_in_alarm, 2);
    assert_eq!(s.alarm_cars, ["green/c1", "green/c3"]);
    assert_eq!(s.cars[0].alarm_text, DEFECT_TEXT);
    assert_eq!(s.cars[1].measured_status, RideMeasured::STATUS_ABOVE_BOUND);
    assert!(
        !s.cars[1].in_alarm,
        "above the bound for less than the hold time is no alarm"
    );
    // The defect clears with the next window.
    fleet.on_sample(&sample("c1", measured(RideMeasured::STATUS_OK), 2), T0 + S);
    fleet.on_gone(&car("c3"));
    assert_eq!(fleet.summary(T0 + S).cars_in_alarm, 0);
}

#[test]
fn bad_samples_are_counted_and_logged_once() {
    let mut fleet = Fleet::new();
    assert!(fleet.on_refused(&car("c1"), "payload does not decode", "short", T0));
    assert!(!fleet.on_refused(&car("c1"), "payload does not decode", "short", T0));
    assert_eq!(fleet.car(&car("c1")).expect("seen").bad_payloads, 2);
    assert!(!fleet.car(&car("c1")).expect("seen").online);
}

#[test]
fn the_history_follows_the_comfort_samples() {
    let mut fleet = Fleet::new();
    for i in 0..30 {
        fleet.on_sample(&sample("c1", comfort(1, 0.5, 10.0), i + 1), T0 + i * S);
    }
    let points = fleet.history(&car("c1"), T0 + 30 * S).expect("seen");
    assert_eq!(points.iter().map(|p| p.samples).sum::<u32>(), 30);
    assert!(points.iter().all(|p| (p.a_w - 0.5).abs() < 1e-12));
    assert!(fleet.history(&car("c9"), T0).is_none());
}

#[test]
fn sequence_numbers_out_of_range_are_refused_and_never_wrap() {
    let mut fleet = Fleet::new();
    fleet.on_sample(&sample("c1", comfort(1, 0.4, 10.0), 5), T0);
    // A jump to i64::MAX, then sequence numbers below 1: refused, nothing counted as missed.
    for bad in [i64::MAX, 0, -1, i64::MIN] {
        let mut s = sample("c1", comfort(5, 9.0, 0.0), 1);
        s.attachment.as_mut().expect("attached").sequence_number = bad;
        assert!(
            matches!(fleet.on_sample(&s, T0 + S), Arrival::Refused(_)),
            "{bad}"
        );
    }
    let c = fleet.car(&car("c1")).expect("seen");
    assert_eq!(
        (c.samples_missed, c.comfort_class, c.bad_payloads),
        (0, 1, 4)
    );
    // The largest real gap still counts.
    let jump = 5 + crate::fleet::checks::MAX_SEQUENCE_JUMP;
    let mut s = sample("c1", comfort(2, 0.6, 10.0), 1);
    s.attachment.as_mut().expect("attached").sequence_number = jump;
    s.attachment.as_mut().expect("attached").source_timestamp_ns = T0;
    assert_eq!(fleet.on_sample(&s, T0 + S), Arrival::New);
    let missed = fleet.car(&car("c1")).expect("seen").samples_missed;
    assert_eq!(missed, crate::fleet::checks::MAX_SEQUENCE_JUMP as u64 - 1);
    let refusals = fleet.refusals();
    assert_eq!(refusals.cars[0].by_kind["attachment sequence_number"], 4);
}

#[test]
fn source_times_out_of_range_are_refused() {
    let mut fleet = Fleet::new();
    for (i, bad) in [i64::MIN, -1, 0, T0 + 2 * 3600 * S, i64::MAX]
        .into_iter()
        .enumerate()
    {
        let mut s = sample("c1", comfort(1, 0.4, 10.0), i as i64 + 1);
        s.attachment.as_mut().expect("attached").source_timestamp_ns = bad;
        match fleet.on_sample(&s, T0) {
            Arrival::Refused(log) => assert_eq!(log.is_some(), i == 0, "logged once"),
            other => panic!("{bad} taken: {other:?}"),
        }
    }
    let c = fleet.car(&car("c1")).expect("counted");
    assert_eq!((c.last_source_stamp.to_nanos(), c.bad_payloads), (0, 5));
    assert_eq!(c.comfort_class, FleetCar::COMFORT_UNKNOWN);
    assert!(fleet.refusals().cars[0]
        .last
        .contains("source_timestamp_ns"));
}

#[test]
fn a_car_over_its_budget_is_refused_and_the_others_are_not() {
    let mut fleet = Fleet::new();
    let (flood, quiet) = (car("flood"), car("quiet"));
    let taken = (0..1000)
        .filter(|_| fleet.admit_sample(&flood, T0) == Admission::Admitted)
        .count();
    assert_eq!(taken, SAMPLE_BURST as usize, "the burst, then nothing");
    assert_eq!(fleet.admit_sample(&quiet, T0), Admission::Admitted);
    // A second refills the rate.
    let later = (0..1000)
        .filter(|_| fleet.admit_sample(&flood, T0 + S) == Admission::Admitted)
        .count();
    assert_eq!(later, SAMPLE_RATE as usize);
    let refusals = fleet.refusals();
    assert_eq!(refusals.cars.len(), 1);
    assert_eq!(refusals.cars[0].car, "green/flood");
    assert_eq!(
        refusals.cars[0].by_kind["over budget"],
        1000 - 200 + 1000 - 100
    );
}

#[test]
fn names_are_bounded_offline_cars_make_room_online_ones_keep_theirs() {
    let mut fleet = Fleet::with_capacity(3);
    fleet.on_alive(&car("on1"), T0);
    fleet.on_alive(&car("on2"), T0);
    fleet.on_sample(&sample("off1", comfort(1, 0.4, 10.0), 1), T0);
    // A fourth name: the offline car goes.
    assert_eq!(
        fleet.admit_sample(&car("new1"), T0 + S),
        Admission::Admitted
    );
    assert!(fleet.car(&car("off1")).is_none());
    assert_eq!(fleet.len(), 3);
    // Every place online: a fifth name is refused (logged the first time), the others stay.
    fleet.on_alive(&car("new1"), T0 + S);
    assert!(matches!(
        fleet.admit_sample(&car("new2"), T0 + S),
        Admission::Refused(Some(_))
    ));
    assert!(!fleet.on_alive(&car("new3"), T0 + S));
    assert_eq!(fleet.len(), 3);
    let r = fleet.refusals();
    assert_eq!(
        (r.new_cars_refused, r.cars_forgotten, r.capacity),
        (2, 1, 3)
    );
    // 100 000 fake names never grow the state.
    let mut big = Fleet::new();
    for i in 0..100_000 {
        big.on_alive(&car(&format!("fake{i}")), T0 + i);
    }
    assert_eq!(big.len(), MAX_CARS);
}
