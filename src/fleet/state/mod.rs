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
//!
//! Bounds (docs/fleet.md, "What the centre accepts"): at most [`Fleet::capacity`] cars (a new
//! name takes the place of the offline car seen longest ago; with every car online it is
//! refused and counted); each car [`SAMPLE_RATE`] samples a second with bursts of
//! [`SAMPLE_BURST`]; a sequence number or source time out of range
//! ([`super::checks`]) refuses the sample. Every refusal is counted against the car
//! (`bad_payloads`, and by kind in [`Fleet::refusals`]) and reported once per car and kind.

use std::collections::BTreeMap;

use ros2_client::builtin_interfaces::Time;
use serde::Serialize;

use super::checks::{check_sequence, check_source_time};
use super::history::{HistoryPoint, RmsHistory};
use super::keys::{Car, Output};
use super::received::{Received, RideMessage};
use crate::msg::{FleetCar, FleetSummary, RideComfort, RideExposure, RideMeasured, RideRms};

/// The most cars the state holds without a roster (with one: at least the roster's size). The
/// summary every console reads carries them all (about 0.3 kB each).
pub const MAX_CARS: usize = 1024;
/// A car's sustained sample budget, samples per second: the node sends six outputs at most at
/// its 10 Hz evaluation cap, 60 a second.
pub const SAMPLE_RATE: f64 = 100.0;
/// The burst a car may send above its rate (a reconnect's history replies, a queue flush).
pub const SAMPLE_BURST: f64 = 200.0;
/// Kinds of refusal counted per car; past it they count under "other" (the kinds are field
/// names, a fixed set, so this is never reached by the centre's own checks).
const MAX_REFUSAL_KINDS: usize = 64;

const NS_PER_S: f64 = 1e9;

/// What a sample did to the state.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Arrival {
    /// A new sample: the state took it.
    New,
    /// The same sequence number as the key's last sample: ignored.
    Repeat,
    /// Refused and counted; the text to log when it is the car's first of its kind.
    Refused(Option<String>),
}

/// Whether a car may send one more sample now.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Admission {
    /// Within the car's budget.
    Admitted,
    /// Refused and counted (over budget, or no room for a new car); the text to log when it is
    /// the first of its kind.
    Refused(Option<String>),
}

/// A car's sample budget: a token bucket refilled at [`SAMPLE_RATE`] up to [`SAMPLE_BURST`].
#[derive(Debug, Clone)]
struct Budget {
    tokens: f64,
    at_ns: Option<i64>,
}

impl Default for Budget {
    fn default() -> Budget {
        Budget {
            tokens: SAMPLE_BURST,
            at_ns: None,
        }
    }
}

impl Budget {
    fn take(&mut self, now_ns: i64) -> bool {
        if let Some(at) = self.at_ns {
            // A clock step back refills nothing.
            let elapsed = now_ns.saturating_sub(at).max(0) as f64 / NS_PER_S;
            self.tokens = (self.tokens + elapsed * SAMPLE_RATE).min(SAMPLE_BURST);
        }
        self.at_ns = Some(self.at_ns.map_or(now_ns, |at| at.max(now_ns)));
        if self.tokens < 1.0 {
            return false;
        }
        self.tokens -= 1.0;
        true
    }
}

/// One car's refused samples, as `/api/refused` shows them.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CarRefusals {
    /// `<line>/<car_id>`.
    pub car: String,
    /// Samples refused in all.
    pub refused: u64,
    /// By kind: the field that failed its check, `over budget`, `payload does not decode`, ...
    pub by_kind: BTreeMap<String, u64>,
    /// The latest refusal, in words.
    pub last: String,
    /// When it came (centre's clock), ns since the epoch.
    pub last_ns: i64,
}

/// What the centre refused, as `/api/refused` shows it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Refusals {
    /// Cars that may be held.
    pub capacity: usize,
    /// Events (samples, tokens) of a new car refused because every place was taken by an
    /// online car.
    pub new_cars_refused: u64,
    /// Offline cars forgotten to make room for a new one.
    pub cars_forgotten: u64,
    /// Samples whose key names no car (counted here, no car to count them against).
    pub foreign_samples: u64,
    /// Every car with a refused sample, in name order.
    pub cars: Vec<CarRefusals>,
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
    budget: Budget,
    refusals: BTreeMap<String, u64>,
    last_refusal: Option<(String, i64)>,
    /// The latest event of any kind (sample, token, refusal), for choosing whom to forget.
    last_active_ns: i64,
}

const DEFECT_TEXT: &str =
    "defect suspected: measured above the predicted worst case for the hold time";
const EU_LIMIT_TEXT: &str = "A(8) has reached the EU limit value";

impl CarState {
    /// Counts a gap and tells a repeat from a new sample; `sequence` passed
    /// [`check_sequence`], so it is at least 1 and at most [`super::checks::MAX_SEQUENCE_JUMP`]
    /// past the last.
    fn track_sequence(&mut self, output: Output, sequence: i64) -> Arrival {
        let last = self.sequences.insert(output, sequence);
        match last {
            Some(last) if sequence == last => Arrival::Repeat,
            Some(last) if sequence > last => {
                let gap = u64::try_from(sequence - last - 1).unwrap_or(0);
                self.samples_missed = self.samples_missed.saturating_add(gap);
                Arrival::New
            }
            _ => Arrival::New,
        }
    }

    /// Counts a refusal; returns whether it is the car's first of its kind.
    fn refuse(&mut self, kind: &str, text: &str, now_ns: i64) -> bool {
        self.bad_payloads = self.bad_payloads.saturating_add(1);
        self.last_refusal = Some((text.to_string(), now_ns));
        let kind = if self.refusals.len() < MAX_REFUSAL_KINDS || self.refusals.contains_key(kind) {
            kind
        } else {
            "other"
        };
        let count = self.refusals.entry(kind.to_string()).or_insert(0);
        *count = count.saturating_add(1);
        *count == 1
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
#[derive(Debug, Clone)]
pub struct Fleet {
    cars: BTreeMap<Car, CarState>,
    capacity: usize,
    new_cars_refused: u64,
    /// 1 + the power of ten of `new_cars_refused` last logged (0: none logged).
    no_room_logged: u32,
    cars_forgotten: u64,
    foreign_samples: u64,
}

impl Default for Fleet {
    fn default() -> Fleet {
        Fleet::with_capacity(MAX_CARS)
    }
}

impl Fleet {
    /// An empty fleet of at most [`MAX_CARS`] cars.
    pub fn new() -> Fleet {
        Fleet::default()
    }

    /// An empty fleet of at most `capacity` cars (at least one).
    pub fn with_capacity(capacity: usize) -> Fleet {
        Fleet {
            cars: BTreeMap::new(),
            capacity: capacity.max(1),
            new_cars_refused: 0,
            no_room_logged: 0,
            cars_forgotten: 0,
            foreign_samples: 0,
        }
    }

    /// The most cars held.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// `car`'s state, making room for it when it is new: a full fleet forgets the offline car
    /// seen longest ago; with every car online, `None` (counted).
    fn admit(&mut self, car: &Car, now_ns: i64) -> Option<&mut CarState> {
        if !self.cars.contains_key(car) && self.cars.len() >= self.capacity {
            let oldest = self
                .cars
                .iter()
                .filter(|(_, state)| !state.online)
                .min_by_key(|(_, state)| state.last_active_ns)
                .map(|(name, _)| name.clone());
            match oldest {
                Some(name) => {
                    self.cars.remove(&name);
                    self.cars_forgotten = self.cars_forgotten.saturating_add(1);
                }
                None => {
                    self.new_cars_refused = self.new_cars_refused.saturating_add(1);
                    return None;
                }
            }
        }
        let state = self.cars.entry(car.clone()).or_default();
        state.last_active_ns = state.last_active_ns.max(now_ns);
        Some(state)
    }

    /// The log line for the first new car refused, then once each power of ten of them is
    /// passed (a flood of names logs a handful of lines).
    pub fn no_room_log(&mut self) -> Option<String> {
        let n = self.new_cars_refused;
        if n == 0 || n.ilog10() < self.no_room_logged {
            return None;
        }
        self.no_room_logged = n.ilog10() + 1;
        Some(format!(
            "no room for a new car: all {} places hold online cars ({n} events of new cars refused so far; see /api/refused)",
            self.capacity
        ))
    }

    /// Whether `car` may send one more sample at `now_ns` (its budget; room for a new car).
    /// Called before the sample is copied or decoded.
    pub fn admit_sample(&mut self, car: &Car, now_ns: i64) -> Admission {
        let Some(state) = self.admit(car, now_ns) else {
            return Admission::Refused(self.no_room_log());
        };
        if state.budget.take(now_ns) {
            return Admission::Admitted;
        }
        let text = format!(
            "{car}: over its budget of {SAMPLE_RATE} samples a second (bursts of {SAMPLE_BURST})"
        );
        let first = state.refuse("over budget", &text, now_ns);
        Admission::Refused(first.then_some(text))
    }

    /// Takes a decoded sample received at `received_ns`, refusing a sequence number or source
    /// time out of range ([`super::checks`]).
    pub fn on_sample(&mut self, sample: &Received, received_ns: i64) -> Arrival {
        let car_name = &sample.key.car;
        let Some(car) = self.admit(car_name, received_ns) else {
            return Arrival::Refused(self.no_room_log());
        };
        if let Some(attachment) = &sample.attachment {
            let output = sample.key.output;
            let last = car.sequences.get(&output).copied();
            let checked = check_sequence(attachment.sequence_number, last)
                .and_then(|()| check_source_time(attachment.source_timestamp_ns, received_ns));
            if let Err(invalid) = checked {
                let text = format!("{car_name} {}: {invalid}", output.name());
                let first = car.refuse(&invalid.field, &text, received_ns);
                return Arrival::Refused(first.then_some(text));
            }
            if car.track_sequence(output, attachment.sequence_number) == Arrival::Repeat {
                return Arrival::Repeat;
            }
            car.last_source_ns = Some(attachment.source_timestamp_ns);
        }
        car.last_seen_ns = Some(received_ns);
        car.take(&sample.message, received_ns);
        Arrival::New
    }

    /// Counts a refused sample of `car` (`kind`: what failed, `text`: the reason in words);
    /// returns whether it is the car's first of that kind (the one to log).
    pub fn on_refused(&mut self, car: &Car, kind: &str, text: &str, now_ns: i64) -> bool {
        self.admit(car, now_ns)
            .is_some_and(|state| state.refuse(kind, text, now_ns))
    }

    /// Counts a sample whose key names no car.
    pub fn on_foreign_sample(&mut self) {
        self.foreign_samples = self.foreign_samples.saturating_add(1);
    }

    /// What was refused, per car.
    pub fn refusals(&self) -> Refusals {
        Refusals {
            capacity: self.capacity,
            new_cars_refused: self.new_cars_refused,
            cars_forgotten: self.cars_forgotten,
            foreign_samples: self.foreign_samples,
            cars: self
                .cars
                .iter()
                .filter(|(_, state)| state.bad_payloads > 0)
                .map(|(car, state)| {
                    let (last, last_ns) = state.last_refusal.clone().unwrap_or_default();
                    CarRefusals {
                        car: car.to_string(),
                        refused: state.bad_payloads,
                        by_kind: state.refusals.clone(),
                        last,
                        last_ns,
                    }
                })
                .collect(),
        }
    }

    /// `car`'s liveliness token appeared; returns whether that changed anything.
    pub fn on_alive(&mut self, car: &Car, now_ns: i64) -> bool {
        self.admit(car, now_ns)
            .is_some_and(|state| !std::mem::replace(&mut state.online, true))
    }

    /// `car`'s liveliness token went; returns whether that changed anything.
    pub fn on_gone(&mut self, car: &Car) -> bool {
        self.cars
            .get_mut(car)
            .is_some_and(|state| std::mem::replace(&mut state.online, false))
    }

    /// The link lost `count` samples of `car` that recovery could not fetch.
    pub fn on_link_missed(&mut self, car: &Car, count: u64) {
        if let Some(state) = self.cars.get_mut(car) {
            state.link_samples_missed = state.link_samples_missed.saturating_add(count);
        }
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
