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
mod tests;
