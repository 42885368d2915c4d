//! The car side of the fleet link end to end on 127.0.0.1: the node's engine with its fleet
//! sink, an in-process Zenoh router, and subscribers on their own sessions (the control
//! centre's part). Run inside the lo-only network namespace like every network test
//! (`launch_scripts/test_all.sh` does; by hand: `tests/interop/peers/netns.sh cargo test
//! --release --test fleet_car`).
//!
//! What must hold, exactly (no tolerance): the six output keys carry the very CDR bytes the
//! engine handed to its other sinks (the DDS side), each key's sequence numbers run 1, 2, 3, ...
//! without a gap, every attachment names the car's GID, the liveliness token is there, and a
//! subscriber that comes late gets each key's latest sample from the publishers' history
//! caches. The source timestamps must lie between the test's own wall-clock readings before
//! the put and after the receipt. With nothing listening at the endpoint, the engine still
//! publishes every message to its other sinks and the fleet sink counts what it dropped.

use std::cell::RefCell;
use std::collections::BTreeMap;
use std::rc::Rc;
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use metro_ride::engine::input::InputKind;
use metro_ride::engine::logging::NodeLog;
use metro_ride::engine::outputs::{Fanout, Message, OutputError, Outputs, Record};
use metro_ride::engine::synthetic_imu::imu_message;
use metro_ride::engine::Engine;
use metro_ride::evaluate::{Evaluator, OperatingPoint};
use metro_ride::fleet::attachment::{Attachment, Gid};
use metro_ride::fleet::car::{CarLink, LinkReport, QUEUE_CAPACITY};
use metro_ride::fleet::keys::{parse_output_key, Car, Output};
use metro_ride::fleet::sink::FleetSink;
use metro_ride::msg::{
    from_cdr, to_cdr, DiagnosticStatus, Float64, RideAdvice, RideComfort, RideExposure,
    RideMeasured, RideModes, RideRms,
};
use metro_ride::node_config::settings::NodeSettings;
use metro_ride::params::Config;
use metro_ride::synthetic::{generate, History, SynthSpec};
use ros2_client::ParameterValue;
use zenoh::sample::Sample;
use zenoh::{Session, Wait};
use zenoh_ext::{AdvancedSubscriberBuilderExt, HistoryConfig};

/// Longest wait for anything to arrive on 127.0.0.1: a bound so that a broken link fails the
/// test instead of hanging it, far above the milliseconds it takes.
const WAIT: Duration = Duration::from_secs(20);

fn free_port() -> u16 {
    let listener = std::net::TcpListener::bind("127.0.0.1:0").expect("a free port");
    listener.local_addr().expect("its address").port()
}

fn zenoh_session(mode: &str, listen: &[String], connect: &[String]) -> Session {
    let mut config = zenoh::Config::default();
    let set = |c: &mut zenoh::Config, k: &str, v: String| {
        c.insert_json5(k, &v)
            .unwrap_or_else(|e| panic!("{k} = {v}: {e}"))
    };
    set(&mut config, "mode", format!("{mode:?}"));
    set(
        &mut config,
        "listen/endpoints",
        serde_json::Value::from(listen.to_vec()).to_string(),
    );
    set(
        &mut config,
        "connect/endpoints",
        serde_json::Value::from(connect.to_vec()).to_string(),
    );
    set(&mut config, "scouting/multicast/enabled", "false".into());
    zenoh::open(config).wait().expect("zenoh session")
}

/// What the engine handed to its sinks, as the DDS sink would put it on the wire.
#[derive(Default)]
struct Published {
    cdr: BTreeMap<Output, Vec<Vec<u8>>>,
    statuses: Vec<DiagnosticStatus>,
}

struct Capture(Rc<RefCell<Published>>);

impl Outputs for Capture {
    fn name(&self) -> &str {
        "capture"
    }
    fn published(&mut self, r: &Record<'_>) -> Result<(), OutputError> {
        let (output, cdr) = match r.message {
            Message::Comfort(m) => (Output::Comfort, to_cdr(m)),
            Message::Rms(m) => (Output::Rms, to_cdr(m)),
            Message::Exposure(m) => (Output::Exposure, to_cdr(m)),
            Message::Advice(m) => (Output::Advice, to_cdr(m)),
            Message::Modes(m) => (Output::Modes, to_cdr(m)),
            Message::Measured(m) => (Output::Measured, to_cdr(m)),
            Message::Diagnostics(d) => {
                let fleet = d.status.iter().filter(|s| s.name.ends_with("fleet link"));
                self.0.borrow_mut().statuses.extend(fleet.cloned());
                return Ok(());
            }
            _ => return Ok(()),
        };
        let cdr = cdr.map_err(|e| OutputError::new("capture", e))?;
        self.0.borrow_mut().cdr.entry(output).or_default().push(cdr);
        Ok(())
    }
}

/// The fleet sink, shared with the test so it can read the link's counts.
struct Shared(Rc<RefCell<FleetSink>>);

impl Outputs for Shared {
    fn name(&self) -> &str {
        "fleet"
    }
    fn published(&mut self, r: &Record<'_>) -> Result<(), OutputError> {
        self.0.borrow_mut().published(r)
    }
    fn finish(&mut self) -> Result<(), OutputError> {
        self.0.borrow_mut().finish()
    }
    fn status(&mut self) -> Option<DiagnosticStatus> {
        self.0.borrow_mut().status()
    }
}

struct Car1 {
    engine: Engine,
    sink: Rc<RefCell<FleetSink>>,
    published: Rc<RefCell<Published>>,
    op: OperatingPoint,
    t0: Instant,
}

fn car_settings(endpoint: &str) -> NodeSettings {
    let given: BTreeMap<String, ParameterValue> = [
        ("fleet.enabled", ParameterValue::Boolean(true)),
        ("fleet.line", ParameterValue::String("green".into())),
        ("fleet.car_id", ParameterValue::String("car01".into())),
        (
            "fleet.connect",
            ParameterValue::StringArray(vec![endpoint.into()]),
        ),
        ("measured_window_s", ParameterValue::Double(2.0)),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v))
    .collect();
    NodeSettings::from_parameters(&given, false, |n| n.to_string())
        .unwrap_or_else(|e| panic!("{e}"))
}

fn start_car(endpoint: &str) -> Car1 {
    let settings = car_settings(endpoint);
    let link = CarLink::start(&settings.fleet).expect("link starts");
    let sink = Rc::new(RefCell::new(FleetSink::new(
        link,
        &settings.fleet,
        "metro_ride",
        "MR-73",
    )));
    let published = Rc::new(RefCell::new(Published::default()));
    let mut outputs = Fanout::new();
    outputs.push(Box::new(Capture(Rc::clone(&published))));
    outputs.push(Box::new(Shared(Rc::clone(&sink))));
    let op = OperatingPoint {
        speed_m_per_s: 15.0,
        load_fraction: 1.0,
    };
    let evaluator = Evaluator::new(Config::mr73()).expect("evaluator");
    let t0 = Instant::now();
    let engine = Engine::starting_at(settings, evaluator, op, NodeLog::quiet("test"), outputs, t0)
        .expect("engine");
    Car1 {
        engine,
        sink,
        published,
        op,
        t0,
    }
}

impl Car1 {
    fn report(&self) -> LinkReport {
        self.sink.borrow().report()
    }

    /// Runs `seconds` of simulated time: the speed at 10 Hz (one evaluation a second), the
    /// IMU at 200 Hz (a measured window every 2 s). `settle` waits, after each step, until
    /// the sender took everything queued, so that nothing is dropped for speed.
    fn drive(&mut self, seconds: f64, settle: bool) {
        let mut evaluator = Evaluator::new(Config::mr73()).expect("evaluator");
        let history = History::constant(self.op, seconds + 1.0).expect("history");
        let record = generate(&mut evaluator, &history, &SynthSpec::default()).expect("IMU record");
        let per_speed = (record.rate_hz / 10.0).round() as usize;
        for i in 0..(seconds * record.rate_hz) as usize {
            let now = self.t0 + Duration::from_secs_f64(record.time_s(i));
            if i % per_speed == 0 {
                let speed = Float64 {
                    data: self.op.speed_m_per_s,
                };
                self.engine.on_sample(InputKind::Speed, Ok(speed), now);
                self.engine.step(now);
                while settle && self.report().queue.len > 0 {
                    std::thread::sleep(Duration::from_millis(1));
                }
            }
            let stamp_ns = 1_000_000_000 + (record.time_s(i) * 1e9).round() as u64;
            self.engine
                .on_imu(Ok(imu_message(&record, i, stamp_ns)), now);
        }
    }

    fn count(&self, output: Output) -> usize {
        self.published.borrow().cdr.get(&output).map_or(0, Vec::len)
    }
}

fn wait_until(what: &str, mut done: impl FnMut() -> bool) {
    let start = Instant::now();
    while !done() {
        assert!(start.elapsed() < WAIT, "{what}: not within {WAIT:?}");
        std::thread::sleep(Duration::from_millis(10));
    }
}

fn wall_ns() -> i64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .expect("clock after 1970")
        .as_nanos() as i64
}

/// Decodes a payload as its output's type and encodes it again: the bytes must survive.
fn round_trip(output: Output, cdr: &[u8]) -> Vec<u8> {
    fn again<T: serde::de::DeserializeOwned + serde::Serialize>(cdr: &[u8]) -> Vec<u8> {
        let message: T = from_cdr(cdr).expect("payload decodes");
        to_cdr(&message).expect("encodes")
    }
    match output {
        Output::Comfort => again::<RideComfort>(cdr),
        Output::Rms => again::<RideRms>(cdr),
        Output::Exposure => again::<RideExposure>(cdr),
        Output::Advice => again::<RideAdvice>(cdr),
        Output::Modes => again::<RideModes>(cdr),
        Output::Measured => again::<RideMeasured>(cdr),
    }
}

#[test]
fn every_output_reaches_the_centre_in_order_and_a_late_subscriber_gets_the_latest() {
    let endpoint = format!("tcp/127.0.0.1:{}", free_port());
    let _router = zenoh_session("router", std::slice::from_ref(&endpoint), &[]);
    let centre = zenoh_session("client", &[], std::slice::from_ref(&endpoint));
    let car = Car::new("green", "car01").expect("valid names");
    let subscriber = centre
        .declare_subscriber(car.all_keys())
        .wait()
        .expect("subscriber");

    let before = wall_ns();
    let mut car1 = start_car(&endpoint);
    wait_until("the car's liveliness token at the centre", || {
        let replies = centre
            .liveliness()
            .get(car.alive_key())
            .wait()
            .expect("liveliness get");
        std::iter::from_fn(|| {
            replies
                .recv_timeout(Duration::from_millis(200))
                .ok()
                .flatten()
        })
        .any(|reply| {
            reply
                .result()
                .is_ok_and(|s| s.key_expr().as_str() == car.alive_key())
        })
    });
    car1.drive(6.0, true);

    let total: usize = Output::ALL.iter().map(|o| car1.count(*o)).sum();
    let mut received: BTreeMap<Output, Vec<(Attachment, Vec<u8>)>> = BTreeMap::new();
    for _ in 0..total {
        let sample: Sample = subscriber
            .recv_timeout(WAIT)
            .expect("channel")
            .expect("a sample in time");
        let key = parse_output_key(sample.key_expr().as_str()).expect("an output key");
        assert_eq!(key.car, car);
        let attachment =
            Attachment::decode(sample.attachment().expect("an attachment")).expect("33 bytes");
        let payload = sample.payload().to_bytes().into_owned();
        received
            .entry(key.output)
            .or_default()
            .push((attachment, payload));
    }
    let after = wall_ns();
    for output in Output::ALL {
        let sent = &car1.published.borrow().cdr[&output];
        let got = &received[&output];
        assert!(!sent.is_empty(), "{output:?} published");
        let numbers: Vec<i64> = got.iter().map(|(a, _)| a.sequence_number).collect();
        assert_eq!(
            numbers,
            (1..=sent.len() as i64).collect::<Vec<_>>(),
            "{output:?} sequence"
        );
        for ((attachment, payload), dds) in got.iter().zip(sent) {
            assert_eq!(
                payload, dds,
                "{output:?} #{}: the DDS bytes",
                attachment.sequence_number
            );
            assert_eq!(
                round_trip(output, payload),
                *payload,
                "{output:?} decodes as its type"
            );
            assert_eq!(attachment.source_gid, Gid::of_car(&car));
            assert!(
                (before..=after).contains(&attachment.source_timestamp_ns),
                "{output:?} stamp"
            );
        }
    }

    // A centre that connects now gets the latest of each key from the history caches.
    let late = zenoh_session("client", &[], std::slice::from_ref(&endpoint));
    let history = late
        .declare_subscriber("metro/green/car01/ride/*")
        .history(HistoryConfig::default().detect_late_publishers())
        .wait()
        .expect("advanced subscriber");
    let mut latest: BTreeMap<Output, (i64, Vec<u8>)> = BTreeMap::new();
    while latest.len() < Output::ALL.len() {
        let sample = history
            .recv_timeout(WAIT)
            .expect("channel")
            .expect("history in time");
        let key = parse_output_key(sample.key_expr().as_str()).expect("an output key");
        let attachment =
            Attachment::decode(sample.attachment().expect("attachment")).expect("33 bytes");
        latest.insert(
            key.output,
            (
                attachment.sequence_number,
                sample.payload().to_bytes().into_owned(),
            ),
        );
    }
    for output in Output::ALL {
        let sent = &car1.published.borrow().cdr[&output];
        let last = sent.last().expect("published").clone();
        assert_eq!(
            latest[&output],
            (sent.len() as i64, last),
            "{output:?}: the latest only"
        );
    }

    let report = car1.report();
    assert_eq!((report.sent, report.queue.dropped), (total as u64, 0));
    assert!(report.connected);
    car1.engine.step(car1.t0 + Duration::from_secs(7));
    let status = car1
        .published
        .borrow()
        .statuses
        .last()
        .cloned()
        .expect("a fleet link status");
    assert_eq!(status.name, "metro_ride: fleet link");
    assert_eq!(
        (status.level, status.message.as_str()),
        (DiagnosticStatus::OK, "OK")
    );
}

#[test]
fn a_dead_endpoint_never_blocks_the_engine_and_the_drops_are_counted() {
    let endpoint = format!("tcp/127.0.0.1:{}", free_port());
    let mut car1 = start_car(&endpoint);
    // 60 simulated seconds: about 250 messages for a queue of 64.
    car1.drive(60.0, false);
    let total: u64 = Output::ALL.iter().map(|o| car1.count(*o) as u64).sum();
    assert!(total > 3 * QUEUE_CAPACITY as u64, "{total} messages");
    let report = car1.report();
    assert_eq!(
        report.queue.pushed, total,
        "every message the other sinks got was queued"
    );
    assert_eq!(report.sent, 0);
    assert!(!report.connected);
    assert_eq!(report.queue.len, QUEUE_CAPACITY);
    assert_eq!(report.queue.dropped, total - QUEUE_CAPACITY as u64);
    let statuses = car1.published.borrow().statuses.clone();
    let last = statuses.last().expect("fleet link statuses");
    assert_eq!(last.level, DiagnosticStatus::WARN, "{}", last.message);
    assert!(
        last.message.contains("no router or peer connected"),
        "{}",
        last.message
    );
    let value = |key: &str| {
        last.values
            .iter()
            .find(|v| v.key == key)
            .map(|v| v.value.clone())
    };
    assert_eq!(value("connected").as_deref(), Some("false"));
    assert!(
        statuses
            .iter()
            .any(|s| s.message.contains("samples dropped")),
        "a WARN for the drops"
    );
    car1.engine
        .finish(metro_ride::shutdown::StopSignal::Terminate);
    assert_eq!(car1.report().queue.len, 0, "discarded at shutdown");
}
