//! The control centre's fleet state, without I/O: the latest of every car's outputs, online or
//! offline, samples missed, alarms, and the [`FleetSummary`] made from them.
//!
//! How it fits: the Zenoh side ([`centre`](super::centre)) decodes each sample
//! ([`received`](super::received)) and calls [`Fleet::on_sample`]; liveliness puts and deletes
//! call [`Fleet::on_alive`] and [`Fleet::on_gone`]; zenoh-ext's miss listener calls
//! [`Fleet::on_link_missed`]. [`Fleet::summary`] is what `metro/fleet/summary` carries and what
//! the fleet page shows. All times are ns since the UNIX epoch, given by the caller.
//!
//! Rules (also in `docs/fleet.md`):
//! * a car is online while its liveliness token is present; samples alone do not make it so;
//! * an offline car keeps its last values in its [`FleetCar`] (flagged `online = false`), but
//!   the summary's worst comfort, highest A(8) and alarms count online cars only;
//! * a car is in alarm when its latest `RideMeasured` says `STATUS_DEFECT_SUSPECTED` (measured
//!   above the predicted worst case for the hold time) or its latest `RideExposure` has reached
//!   the EU limit value;
//! * samples missed are the gaps in each key's attachment sequence numbers; a sequence number
//!   equal to the last one is a repeat (the history cache answering again) and changes nothing;
//!   a lower one is a restarted car and starts the count afresh.

use std::collections::BTreeMap;

use ros2_client::builtin_interfaces::Time;

use super::history::{HistoryPoint, RmsHistory};
use super::keys::{Car, Output};
use super::received::{Received, RideMessage};
use crate::msg::{FleetCar, FleetSummary, RideComfort, RideExposure, RideMeasured, RideRms};

/// What a sample did to the state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Arrival {
    /// A new sample: the state took it.
    New,
    /// The same sequence number as the key's last sample: ignored.
    Repeat,
}

#[derive(Debug, Clone, PartialEq)]
struct Comfort {
    class: u8,
    label: String,
    a_w: f64,
}

#[derive(Debug, Clone, Default)]
struct CarState {
    online: bool,
    comfort: Option<Comfort>,
    speed: Option<f64>,
    load_fraction: Option<f64>,
    a8: Option<f64>,
    measured_status: Option<u8>,
    eu_limit_reached: bool,
    last_source_ns: Option<i64>,
    last_seen_ns: Option<i64>,
    sequences: BTreeMap<Output, i64>,
    samples_missed: u64,
    link_samples_missed: u64,
    bad_payloads: u64,
    history: RmsHistory,
}

const DEFECT_TEXT: &str =
    "defect suspected: measured above the predicted worst case for the hold time";
const EU_LIMIT_TEXT: &str = "A(8) has reached the EU limit value";

impl CarState {
    /// Counts a gap and tells a repeat from a new sample.
    fn track_sequence(&mut self, output: Output, sequence: i64) -> Arrival {
        let last = self.sequences.insert(output, sequence);
        match last {
            Some(last) if sequence == last => Arrival::Repeat,
            Some(last) if sequence > last => {
                self.samples_missed += (sequence - last - 1) as u64;
                Arrival::New
            }
            _ => Arrival::New,
        }
    }

    fn take(&mut self, message: &RideMessage, received_ns: i64) {
        match message {
            RideMessage::Comfort(m) => self.take_comfort(m, received_ns),
            RideMessage::Rms(m) => self.take_rms(m),
            RideMessage::Exposure(m) => self.take_exposure(m),
            RideMessage::Measured(m) => self.measured_status = Some(m.status),
            RideMessage::Advice(_) | RideMessage::Modes(_) => {}
        }
    }

    fn take_comfort(&mut self, m: &RideComfort, received_ns: i64) {
        self.comfort = Some(Comfort {
            class: m.comfort_class,
            label: m.comfort_label.clone(),
            a_w: m.governing_weighted_rms,
        });
        self.speed = Some(m.speed);
        self.load_fraction = Some(m.load_fraction);
        self.history.push(received_ns, m.governing_weighted_rms);
    }

    fn take_rms(&mut self, m: &RideRms) {
        self.speed = Some(m.speed);
        self.load_fraction = Some(m.load_fraction);
    }

    fn take_exposure(&mut self, m: &RideExposure) {
        self.a8 = Some(m.a8);
        self.eu_limit_reached = m.eu_level == RideExposure::LIMIT_VALUE_REACHED;
    }

    fn alarm_text(&self) -> String {
        let defect = self.measured_status == Some(RideMeasured::STATUS_DEFECT_SUSPECTED);
        let reasons: Vec<&str> = [
            (defect, DEFECT_TEXT),
            (self.eu_limit_reached, EU_LIMIT_TEXT),
        ]
        .into_iter()
        .filter_map(|(on, text)| on.then_some(text))
        .collect();
        reasons.join("; ")
    }

    fn to_msg(&self, car: &Car) -> FleetCar {
        let alarm_text = self.alarm_text();
        FleetCar {
            line: car.line.to_string(),
            car_id: car.car_id.to_string(),
            online: self.online,
            comfort_class: self
                .comfort
                .as_ref()
                .map_or(FleetCar::COMFORT_UNKNOWN, |c| c.class),
            comfort_label: self
                .comfort
                .as_ref()
                .map(|c| c.label.clone())
                .unwrap_or_default(),
            a_w: self.comfort.as_ref().map_or(f64::NAN, |c| c.a_w),
            speed: self.speed.unwrap_or(f64::NAN),
            load_fraction: self.load_fraction.unwrap_or(f64::NAN),
            a8: self.a8.unwrap_or(f64::NAN),
            measured_status: self.measured_status.unwrap_or(FleetCar::MEASURED_UNKNOWN),
            in_alarm: !alarm_text.is_empty(),
            alarm_text,
            last_source_stamp: Time::from_nanos(self.last_source_ns.unwrap_or(0)),
            last_seen: Time::from_nanos(self.last_seen_ns.unwrap_or(0)),
            samples_missed: self.samples_missed,
            link_samples_missed: self.link_samples_missed,
            bad_payloads: self.bad_payloads,
        }
    }
}

/// Every car seen, by name.
#[derive(Debug, Clone, Default)]
pub struct Fleet {
    cars: BTreeMap<Car, CarState>,
}

impl Fleet {
    /// An empty fleet.
    pub fn new() -> Fleet {
        Fleet::default()
    }

    /// Takes a decoded sample received at `received_ns`.
    pub fn on_sample(&mut self, sample: &Received, received_ns: i64) -> Arrival {
        let car = self.cars.entry(sample.key.car.clone()).or_default();
        if let Some(attachment) = &sample.attachment {
            if car.track_sequence(sample.key.output, attachment.sequence_number) == Arrival::Repeat
            {
                return Arrival::Repeat;
            }
            car.last_source_ns = Some(attachment.source_timestamp_ns);
        }
        car.last_seen_ns = Some(received_ns);
        car.take(&sample.message, received_ns);
        Arrival::New
    }

    /// Counts a sample of `car` that did not decode; returns whether it is the car's first
    /// (the one to log).
    pub fn on_bad_sample(&mut self, car: &Car) -> bool {
        let state = self.cars.entry(car.clone()).or_default();
        state.bad_payloads += 1;
        state.bad_payloads == 1
    }

    /// `car`'s liveliness token appeared; returns whether that changed anything.
    pub fn on_alive(&mut self, car: &Car) -> bool {
        let state = self.cars.entry(car.clone()).or_default();
        !std::mem::replace(&mut state.online, true)
    }

    /// `car`'s liveliness token went; returns whether that changed anything.
    pub fn on_gone(&mut self, car: &Car) -> bool {
        self.cars
            .get_mut(car)
            .is_some_and(|state| std::mem::replace(&mut state.online, false))
    }

    /// The link lost `count` samples of `car` that recovery could not fetch.
    pub fn on_link_missed(&mut self, car: &Car, count: u64) {
        self.cars
            .entry(car.clone())
            .or_default()
            .link_samples_missed += count;
    }

    /// Cars seen.
    pub fn len(&self) -> usize {
        self.cars.len()
    }

    /// Whether no car has been seen.
    pub fn is_empty(&self) -> bool {
        self.cars.is_empty()
    }

    /// The car's weighted rms over the hour before `now_ns`; `None` for a car never seen.
    pub fn history(&self, car: &Car, now_ns: i64) -> Option<Vec<HistoryPoint>> {
        self.cars.get(car).map(|state| state.history.points(now_ns))
    }

    /// The car's current view; `None` for a car never seen.
    pub fn car(&self, car: &Car) -> Option<FleetCar> {
        self.cars.get(car).map(|state| state.to_msg(car))
    }

    /// The summary, stamped `now_ns`.
    pub fn summary(&self, now_ns: i64) -> FleetSummary {
        let cars: Vec<FleetCar> = self
            .cars
            .iter()
            .map(|(car, state)| state.to_msg(car))
            .collect();
        let online = || cars.iter().filter(|c| c.online);
        let name = |c: &FleetCar| format!("{}/{}", c.line, c.car_id);
        let worst = online()
            .filter(|c| c.comfort_class != FleetCar::COMFORT_UNKNOWN)
            .fold(None::<&FleetCar>, |best, c| match best {
                Some(b) if b.comfort_class >= c.comfort_class => Some(b),
                _ => Some(c),
            });
        let highest = online()
            .filter(|c| c.a8.is_finite())
            .fold(None::<&FleetCar>, |best, c| match best {
                Some(b) if b.a8 >= c.a8 => Some(b),
                _ => Some(c),
            });
        let alarm_cars: Vec<String> = online().filter(|c| c.in_alarm).map(name).collect();
        FleetSummary {
            stamp: Time::from_nanos(now_ns),
            cars_online: online().count() as u32,
            cars_offline: cars.iter().filter(|c| !c.online).count() as u32,
            worst_comfort_class: worst.map_or(FleetCar::COMFORT_UNKNOWN, |c| c.comfort_class),
            worst_comfort_label: worst.map(|c| c.comfort_label.clone()).unwrap_or_default(),
            worst_comfort_car: worst.map(name).unwrap_or_default(),
            highest_a8: highest.map_or(f64::NAN, |c| c.a8),
            highest_a8_car: highest.map(name).unwrap_or_default(),
            cars_in_alarm: alarm_cars.len() as u32,
            alarm_cars,
            cars,
        }
    }
}

#[cfg(test)]
mod tests {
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
            fleet.on_alive(&car(id));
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
        assert!(fleet.on_alive(&car("c1")));
        assert!(!fleet.on_alive(&car("c1")));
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
        fleet.on_alive(&car("c1"));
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
            fleet.on_alive(&car(id));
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
        assert!(fleet.on_bad_sample(&car("c1")));
        assert!(!fleet.on_bad_sample(&car("c1")));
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
}
