//! The control centre end to end on 127.0.0.1: the centre in-process, three fake cars as
//! Zenoh client sessions (the contract's keys, CDR payloads, attachments, liveliness tokens),
//! a summary subscriber, the JSON API and the `--record` bag read back.
//!
//! Network: the test re-runs itself through `tests/interop/peers/netns.sh` (a private
//! namespace with only `lo`) unless it already runs in one, so no socket ever opens on the
//! host network; Zenoh's multicast scouting is off on every session.

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::path::Path;
use std::time::{Duration, Instant};

use metro_ride::bag::read_messages;
use metro_ride::fleet::attachment::{Attachment, Gid};
use metro_ride::fleet::centre::{Centre, CentreOptions};
use metro_ride::fleet::keys::{Car, Output, SUMMARY};
use metro_ride::fleet::view::now_ns;
use metro_ride::msg::{
    from_cdr, to_cdr, FleetCar, FleetSummary, RideComfort, RideExposure, RideMeasured,
};
use zenoh::Session;

#[path = "common/lo_only.rs"]
mod lo_only;
use lo_only::in_lo_only_namespace;
#[path = "common/zenoh_client.rs"]
mod zenoh_client;
use zenoh_client::client;

const INSIDE: &str = "METRO_RIDE_FLEET_TEST_IN_NETNS";

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .expect("a free port")
        .port()
}

/// A fake car: one session, a liveliness token, puts with the contract's attachment.
struct FakeCar {
    car: Car,
    session: Session,
    token: Option<zenoh::liveliness::LivelinessToken>,
}

impl FakeCar {
    async fn start(port: u16, line: &str, id: &str) -> FakeCar {
        let car = Car::new(line, id).expect("valid names");
        let session = client(port).await;
        let token = session
            .liveliness()
            .declare_token(car.alive_key())
            .await
            .expect("token");
        FakeCar {
            car,
            session,
            token: Some(token),
        }
    }

    /// Waits until the car's session knows the centre's subscription to `output`: a client
    /// drops a put for which it knows no subscriber (Zenoh's write-side filtering), and the
    /// first puts of a session can race the router's declaration. A real car's
    /// AdvancedPublisher covers that race with its cache; these plain puts have none.
    async fn until_matched(&self, output: Output) {
        let publisher = self
            .session
            .declare_publisher(self.car.output_key(output))
            .await
            .expect("publisher");
        let deadline = Instant::now() + Duration::from_secs(5);
        while !publisher
            .matching_status()
            .await
            .expect("matching status")
            .matching()
        {
            assert!(
                Instant::now() < deadline,
                "{} never matched the centre",
                self.car
            );
            tokio::time::sleep(Duration::from_millis(10)).await;
        }
    }

    async fn put(&self, output: Output, cdr: Vec<u8>, sequence: i64) -> i64 {
        let stamp = now_ns();
        self.put_stamped(output, cdr, sequence, stamp).await;
        stamp
    }

    async fn put_stamped(&self, output: Output, cdr: Vec<u8>, sequence: i64, stamp: i64) {
        let attachment = Attachment {
            sequence_number: sequence,
            source_timestamp_ns: stamp,
            source_gid: Gid::of_car(&self.car),
        };
        self.session
            .put(self.car.output_key(output), cdr)
            .attachment(attachment.encode())
            .await
            .expect("put");
    }
}

fn comfort(class: u8, label: &str, a_w: f64, speed: f64) -> Vec<u8> {
    let m = RideComfort {
        governing_weighted_rms: a_w,
        comfort_class: class,
        comfort_label: label.into(),
        speed,
        load_fraction: 0.6,
        ..Default::default()
    };
    to_cdr(&m).expect("serialises")
}

fn exposure(a8: f64) -> Vec<u8> {
    to_cdr(&RideExposure {
        a8,
        ..Default::default()
    })
    .expect("serialises")
}

/// Waits (up to `limit`) for a summary that satisfies `done`; returns it and when it arrived.
async fn summary_where(
    sub: &zenoh::pubsub::Subscriber<zenoh::handlers::FifoChannelHandler<zenoh::sample::Sample>>,
    limit: Duration,
    done: impl Fn(&FleetSummary) -> bool,
) -> (FleetSummary, i64) {
    let deadline = Instant::now() + limit;
    let mut last = None;
    loop {
        let left = deadline.saturating_duration_since(Instant::now());
        let sample = tokio::time::timeout(left, sub.recv_async())
            .await
            .unwrap_or_else(|_| {
                panic!("no summary within {limit:?} satisfied the check; the last: {last:#?}")
            })
            .expect("subscriber open");
        let arrived = now_ns();
        assert_eq!(sample.key_expr().as_str(), SUMMARY);
        let attachment =
            Attachment::decode(sample.attachment().expect("summary attachment")).expect("33 bytes");
        assert!(attachment.sequence_number >= 1);
        let summary: FleetSummary =
            from_cdr(&sample.payload().to_bytes()).expect("FleetSummary CDR");
        if done(&summary) {
            return (summary, arrived);
        }
        last = Some(summary);
    }
}

fn car_of<'a>(s: &'a FleetSummary, id: &str) -> Option<&'a FleetCar> {
    s.cars.iter().find(|c| c.car_id == id)
}

fn http_get(addr: SocketAddr, path: &str) -> (u16, String) {
    let mut stream = TcpStream::connect(addr).expect("HTTP connect");
    write!(
        stream,
        "GET {path} HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n\r\n"
    )
    .expect("request");
    let mut text = String::new();
    stream.read_to_string(&mut text).expect("response");
    let status = text
        .split_whitespace()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .expect("status line");
    let body = text
        .split_once("\r\n\r\n")
        .map(|(_, b)| b.to_string())
        .unwrap_or_default();
    (status, body)
}

#[test]
fn centre_summarises_cars_serves_json_marks_offline_and_records() {
    in_lo_only_namespace(
        "centre_summarises_cars_serves_json_marks_offline_and_records",
        INSIDE,
        || {
            let runtime = tokio::runtime::Runtime::new().expect("runtime");
            runtime.block_on(scenario());
        },
    );
}

async fn scenario() {
    let port = free_port();
    let bag = std::env::temp_dir().join(format!("metro_ride_fleet_centre_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&bag);
    let centre = Centre::start(CentreOptions {
        listen: vec![format!("tcp/127.0.0.1:{port}")],
        connect: vec![],
        http: Some("127.0.0.1:0".parse().expect("addr")),
        record: Some(bag.clone()),
        keystore: None,
        roster: None,
        http_hosts: vec![],
        http_remote: false,
        https: None,
    })
    .await
    .expect("centre starts");
    let http = centre.http_addr().expect("HTTP bound");
    let watcher = client(port).await;
    let summaries = watcher
        .declare_subscriber(SUMMARY)
        .await
        .expect("summary subscriber");

    let cars = [
        FakeCar::start(port, "green", "car01").await,
        FakeCar::start(port, "green", "car02").await,
        FakeCar::start(port, "orange", "car07").await,
    ];
    // Every car appears (the contract: within 5 s).
    summary_where(&summaries, Duration::from_secs(5), |s| s.cars_online == 3).await;
    for car in &cars {
        for output in [Output::Comfort, Output::Exposure, Output::Measured] {
            car.until_matched(output).await;
        }
    }

    let mut published = Vec::new();
    for (car, (class, label, a_w, a8)) in cars.iter().zip([
        (1, "a little uncomfortable", 0.40, 0.30),
        (2, "fairly uncomfortable", 0.70, 0.55),
        (4, "very uncomfortable", 1.50, 0.20),
    ]) {
        published.push(
            car.put(Output::Comfort, comfort(class, label, a_w, 15.0), 1)
                .await,
        );
        car.put(Output::Exposure, exposure(a8), 1).await;
    }
    // A suspected defect on car02 and a sequence gap on car01 (2, 3, 4 never sent).
    let defect = RideMeasured {
        status: RideMeasured::STATUS_DEFECT_SUSPECTED,
        ..Default::default()
    };
    cars[1]
        .put(Output::Measured, to_cdr(&defect).expect("serialises"), 1)
        .await;
    cars[0]
        .put(
            Output::Comfort,
            comfort(1, "a little uncomfortable", 0.45, 16.0),
            5,
        )
        .await;
    // A payload that is not RideComfort's CDR: counted, the centre carries on.
    cars[2].put(Output::Comfort, vec![0, 1, 0, 0, 7], 2).await;

    let (s, arrived) = summary_where(&summaries, Duration::from_secs(5), |s| {
        s.cars_in_alarm == 1
            && car_of(s, "car01").is_some_and(|c| c.samples_missed == 3)
            && car_of(s, "car07").is_some_and(|c| c.bad_payloads == 1 && c.a8 == 0.20)
            && car_of(s, "car02").is_some_and(|c| c.a8 == 0.55)
    })
    .await;
    // Within the contract's 1 s of the comfort samples' publication (a loose bound here: the
    // check also waits for the later samples; the latency figures are the bench's).
    let first = published.iter().min().copied().unwrap_or(arrived);
    assert!(
        arrived - first < 1_000_000_000,
        "{} ms",
        (arrived - first) / 1_000_000
    );
    assert_eq!((s.cars_online, s.cars_offline), (3, 0));
    assert_eq!(
        (s.worst_comfort_class, s.worst_comfort_car.as_str()),
        (4, "orange/car07")
    );
    assert_eq!(s.worst_comfort_label, "very uncomfortable");
    assert_eq!(
        (s.highest_a8, s.highest_a8_car.as_str()),
        (0.55, "green/car02")
    );
    assert_eq!(s.alarm_cars, ["green/car02"]);
    let car01 = car_of(&s, "car01").expect("car01");
    assert_eq!(
        (car01.a_w, car01.speed, car01.load_fraction),
        (0.45, 16.0, 0.6)
    );
    assert!(car01.last_seen.to_nanos() >= first && car01.last_source_stamp.to_nanos() >= first);
    assert_eq!(
        car_of(&s, "car07").expect("car07").comfort_class,
        4,
        "the bad sample changed nothing"
    );

    // The JSON API says the same (field names as in the messages).
    let (status, body) = http_get(http, "/api/summary");
    assert_eq!(status, 200, "{body}");
    let json: serde_json::Value = serde_json::from_str(&body).expect("summary JSON");
    assert_eq!(json["cars_online"], 3);
    assert_eq!(json["highest_a8_car"], "green/car02");
    let (status, body) = http_get(http, "/api/cars");
    assert_eq!(status, 200);
    let list: Vec<serde_json::Value> = serde_json::from_str(&body).expect("cars JSON");
    assert_eq!(list.len(), 3);
    assert_eq!(list[0]["car_id"], "car01");
    assert_eq!(list[0]["samples_missed"], 3);
    let (status, body) = http_get(http, "/api/cars/green/car01/history");
    assert_eq!(status, 200);
    let points: Vec<serde_json::Value> = serde_json::from_str(&body).expect("history JSON");
    let pooled: u64 = points
        .iter()
        .map(|p| p["samples"].as_u64().expect("samples"))
        .sum();
    assert_eq!(pooled, 2, "{body}");
    assert_eq!(http_get(http, "/api/cars/green/car99/history").0, 404);
    assert_eq!(http_get(http, "/api/cars/green/car%2A/history").0, 400);
    let (status, page) = http_get(http, "/");
    assert_eq!(status, 200);
    assert!(page.contains("EventSource(\"/events\")") && page.contains("KMH_PER_M_PER_S = 3.6"));

    // car07's token goes: offline, and out of the worst comfort.
    let [car01, car02, mut car07] = cars;
    drop(car07.token.take());
    let (s, _) = summary_where(&summaries, Duration::from_secs(5), |s| s.cars_offline == 1).await;
    let gone = car_of(&s, "car07").expect("still listed");
    assert!(!gone.online);
    assert_eq!(gone.comfort_class, 4, "its last values stay in its row");
    assert_eq!(
        (s.worst_comfort_class, s.worst_comfort_car.as_str()),
        (2, "green/car02")
    );
    let (_, body) = http_get(http, "/api/cars");
    assert!(
        body.contains("\"car_id\":\"car07\",\"online\":false"),
        "{body}"
    );

    let report = centre.stop().await.expect("clean stop");
    assert_eq!(report.bad_samples, 1);
    assert_eq!(
        report.samples, 8,
        "3 comfort + 3 exposure + 1 measured + 1 more comfort"
    );
    check_bag(&bag, &report.recording.expect("recorded").mcap_path);
    drop((car01, car02, car07, watcher));
    let _ = std::fs::remove_dir_all(&bag);
}

fn check_bag(dir: &Path, mcap: &Path) {
    assert!(mcap.starts_with(dir));
    let messages: Vec<_> = read_messages(mcap).map(|m| m.expect("readable")).collect();
    assert_eq!(messages.len(), 8);
    let car01: Vec<_> = messages
        .iter()
        .filter(|m| m.topic() == "/metro/green/car01/ride/comfort")
        .collect();
    assert_eq!(car01.len(), 2);
    assert_eq!(car01[0].schema_name(), "ride_msgs/msg/RideComfort");
    let back: RideComfort = from_cdr(&car01[1].data).expect("RideComfort");
    assert_eq!((back.governing_weighted_rms, back.speed), (0.45, 16.0));
    assert!(car01[0].log_time_ns <= car01[1].log_time_ns);
    let exposure: Vec<_> = messages
        .iter()
        .filter(|m| m.topic().ends_with("/ride/exposure"))
        .collect();
    assert_eq!(exposure.len(), 3);
    assert_eq!(exposure[0].schema_name(), "ride_msgs/msg/RideExposure");
    assert!(std::fs::read_to_string(dir.join("metadata.yaml"))
        .expect("metadata.yaml")
        .contains("message_count: 8"));
}

#[test]
fn a_hostile_car_is_refused_counted_and_reported_and_the_others_flow() {
    in_lo_only_namespace(
        "a_hostile_car_is_refused_counted_and_reported_and_the_others_flow",
        INSIDE,
        || {
            let runtime = tokio::runtime::Runtime::new().expect("runtime");
            runtime.block_on(hostile());
        },
    );
}

/// Waits (up to 20 s) until the summary shows `id`'s speed at `speed`: the good car's sample
/// arrived after everything the hostile car sent before it.
async fn until_speed(
    summaries: &zenoh::pubsub::Subscriber<
        zenoh::handlers::FifoChannelHandler<zenoh::sample::Sample>,
    >,
    id: &str,
    speed: f64,
) -> FleetSummary {
    summary_where(summaries, Duration::from_secs(20), |s| {
        car_of(s, id).is_some_and(|c| c.speed == speed)
    })
    .await
    .0
}

async fn hostile() {
    let port = free_port();
    let centre = Centre::start(CentreOptions {
        listen: vec![format!("tcp/127.0.0.1:{port}")],
        connect: vec![],
        http: Some("127.0.0.1:0".parse().expect("addr")),
        record: None,
        keystore: None,
        roster: None,
        http_hosts: vec![],
        http_remote: false,
        https: None,
    })
    .await
    .expect("centre starts");
    let http = centre.http_addr().expect("HTTP bound");
    let watcher = client(port).await;
    let summaries = watcher
        .declare_subscriber(SUMMARY)
        .await
        .expect("summary subscriber");
    let good = FakeCar::start(port, "green", "good").await;
    let bad = FakeCar::start(port, "green", "bad").await;
    summary_where(&summaries, Duration::from_secs(5), |s| s.cars_online == 2).await;
    for car in [&good, &bad] {
        car.until_matched(Output::Comfort).await;
    }
    let mut seq = 0;
    let mut good_put = |speed: f64| {
        seq += 1;
        good.put(
            Output::Comfort,
            comfort(1, "a little uncomfortable", 0.4, speed),
            seq,
        )
    };
    good_put(10.0).await;
    bad.put(Output::Comfort, comfort(1, "fine", 0.3, 5.0), 5)
        .await;
    until_speed(&summaries, "bad", 5.0).await;

    // Each refused, counted by kind; none changes the state.
    let now = now_ns();
    let sent: [(&str, Vec<u8>, i64, i64); 7] = [
        (
            "RideComfort.comfort_class",
            comfort(254, "worst", 9.0, 6.0),
            6,
            now,
        ),
        (
            "RideComfort.comfort_label",
            comfort(2, &"L".repeat(65), 0.5, 6.0),
            7,
            now,
        ),
        (
            "ride_msgs/msg/RideComfort payload",
            comfort(2, &"L".repeat(10_000), 0.5, 6.0),
            8,
            now,
        ),
        (
            "attachment sequence_number",
            comfort(2, "x", 0.5, 6.0),
            i64::MAX,
            now,
        ),
        (
            "attachment sequence_number",
            comfort(2, "x", 0.5, 6.0),
            -1,
            now,
        ),
        (
            "attachment source_timestamp_ns",
            comfort(2, "x", 0.5, 6.0),
            9,
            i64::MIN,
        ),
        (
            "RideComfort.speed",
            comfort(2, "x", 0.5, f64::INFINITY),
            10,
            now,
        ),
    ];
    for (_, cdr, sequence, stamp) in &sent {
        bad.put_stamped(Output::Comfort, cdr.clone(), *sequence, *stamp)
            .await;
    }
    // 64 MiB: Zenoh drops it in its defragmentation (MAX_MESSAGE_BYTES), before the loop.
    let huge = comfort(2, &"H".repeat(64 << 20), 0.5, 6.0);
    bad.put(Output::Comfort, huge, 11).await;
    good_put(11.0).await;
    let s = until_speed(&summaries, "good", 11.0).await;
    let b = car_of(&s, "bad").expect("bad listed");
    assert_eq!(
        (
            b.comfort_class,
            b.speed,
            b.samples_missed,
            b.last_source_stamp.to_nanos() > 0
        ),
        (1, 5.0, 0, true),
        "nothing refused was taken: {b:?}"
    );
    assert_eq!(s.worst_comfort_car, "green/bad", "class 1 of the two");
    assert_eq!(s.worst_comfort_class, 1);
    assert_eq!(b.bad_payloads, sent.len() as u64);

    let (status, body) = http_get(http, "/api/summary");
    assert_eq!(status, 200);
    assert!(body.len() < 4096, "/api/summary is {} bytes", body.len());
    let (status, body) = http_get(http, "/api/refused");
    assert_eq!(status, 200, "{body}");
    let refused: serde_json::Value = serde_json::from_str(&body).expect("refused JSON");
    let cars = refused["cars"].as_array().expect("cars");
    assert_eq!(cars.len(), 1, "{body}");
    assert_eq!(cars[0]["car"], "green/bad");
    for (kind, ..) in &sent {
        assert!(
            cars[0]["by_kind"][kind].as_u64() >= Some(1),
            "{kind}: {body}"
        );
    }

    // A flood far over the budget: refused past it, the good car's next sample still arrives.
    for i in 0..2_000 {
        bad.put(Output::Comfort, comfort(1, "fine", 0.3, 7.0), 12 + i)
            .await;
    }
    good_put(12.0).await;
    until_speed(&summaries, "good", 12.0).await;
    let (_, body) = http_get(http, "/api/refused");
    let refused: serde_json::Value = serde_json::from_str(&body).expect("refused JSON");
    let over = refused["cars"][0]["by_kind"]["over budget"]
        .as_u64()
        .unwrap_or(0);
    assert!(over > 0, "{body}");
    assert!(
        refused["cars"].as_array().is_some_and(|c| c.len() == 1),
        "{body}"
    );
    let report = centre.stop().await.expect("clean stop");
    assert!(report.bad_samples >= sent.len() as u64 + over, "{report:?}");
    drop((good, bad, watcher));
}

#[test]
fn http_refuses_foreign_hosts_caps_connections_and_drops_stalled_clients() {
    in_lo_only_namespace(
        "http_refuses_foreign_hosts_caps_connections_and_drops_stalled_clients",
        INSIDE,
        || {
            let runtime = tokio::runtime::Runtime::new().expect("runtime");
            runtime.block_on(http_bounds());
        },
    );
}

/// A raw GET with the given `Host`: the status.
fn get_with_host(addr: SocketAddr, path: &str, host: &str) -> u16 {
    let mut stream = TcpStream::connect(addr).expect("HTTP connect");
    write!(
        stream,
        "GET {path} HTTP/1.1\r\nHost: {host}\r\nConnection: close\r\n\r\n"
    )
    .expect("request");
    let mut text = String::new();
    stream.read_to_string(&mut text).expect("response");
    text.split_whitespace()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .expect("status line")
}

async fn http_bounds() {
    use metro_ride::fleet::web::{HEADER_READ_TIMEOUT, MAX_CONNECTIONS, WRITE_STALL};
    use tokio::io::AsyncWriteExt;

    let options = |http: &str, remote: bool| CentreOptions {
        listen: vec![format!("tcp/127.0.0.1:{}", free_port())],
        connect: vec![],
        http: Some(http.parse().expect("addr")),
        record: None,
        keystore: None,
        roster: None,
        http_hosts: vec!["fleet.example".into()],
        http_remote: remote,
        https: None,
    };
    // Not loopback: refused unless asked for.
    let refused = Centre::start(options("0.0.0.0:0", false)).await;
    let e = refused
        .err()
        .expect("0.0.0.0 refused without --http-remote")
        .to_string();
    assert!(
        e.starts_with("--http \"0.0.0.0:0\"") && e.contains("--http-remote"),
        "{e}"
    );

    let base = options("127.0.0.1:0", false);
    let port = base.listen[0]
        .rsplit(':')
        .next()
        .and_then(|p| p.parse::<u16>().ok())
        .expect("port");
    let centre = Centre::start(base).await.expect("centre starts");
    let http = centre.http_addr().expect("HTTP bound");
    let p = http.port();

    // Host: IP literals, localhost and the names given, with this port or none.
    for (host, status) in [
        (format!("127.0.0.1:{p}"), 200),
        (format!("localhost:{p}"), 200),
        ("localhost".to_string(), 200),
        (format!("[::1]:{p}"), 200),
        (format!("FLEET.example:{p}"), 200),
        (format!("evil.example:{p}"), 421),
        (format!("127.0.0.1:{}", p.wrapping_add(1)), 421),
        ("".to_string(), 421),
    ] {
        assert_eq!(
            get_with_host(http, "/api/summary", &host),
            status,
            "Host {host:?}"
        );
    }

    // A console that never reads its event stream, while the summary is large and changes
    // fast (100 cars): dropped after WRITE_STALL, having held a bounded amount.
    let flood = client(port).await;
    let cars: Vec<Car> = (0..100)
        .map(|i| Car::new("load", &format!("c{i:03}")).expect("valid"))
        .collect();
    let publisher = flood
        .declare_publisher(cars[0].output_key(Output::Comfort))
        .await
        .expect("publisher");
    let deadline = Instant::now() + Duration::from_secs(5);
    while !publisher
        .matching_status()
        .await
        .expect("status")
        .matching()
    {
        assert!(Instant::now() < deadline, "never matched");
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
    let socket = tokio::net::TcpSocket::new_v4().expect("socket");
    socket.set_recv_buffer_size(16 << 10).expect("rcvbuf");
    let mut sse = socket.connect(http).await.expect("SSE connect");
    sse.write_all(format!("GET /events HTTP/1.1\r\nHost: 127.0.0.1:{p}\r\n\r\n").as_bytes())
        .await
        .expect("request");
    let started = Instant::now();
    let mut seq = 0;
    while started.elapsed() < WRITE_STALL + Duration::from_secs(5) {
        seq += 1;
        for car in &cars {
            let attachment = Attachment {
                sequence_number: seq,
                source_timestamp_ns: now_ns(),
                source_gid: Gid::of_car(car),
            };
            let cdr = comfort(1, "a little uncomfortable", 0.4, seq as f64 % 100.0);
            flood
                .put(car.output_key(Output::Comfort), cdr)
                .attachment(attachment.encode())
                .await
                .expect("put");
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    // Now read: what was buffered, then the end the server gave it.
    let mut total = 0usize;
    let mut buf = vec![0u8; 64 << 10];
    let read_all = async {
        loop {
            match tokio::io::AsyncReadExt::read(&mut sse, &mut buf).await {
                Ok(0) | Err(_) => break,
                Ok(n) => total += n,
            }
        }
    };
    tokio::time::timeout(Duration::from_secs(20), read_all)
        .await
        .expect("the server never dropped the console that did not read");
    eprintln!("the console that did not read: {total} bytes in all before the server closed it");
    assert!(
        total < 2 << 20,
        "the stalled console was sent {total} bytes"
    );
    drop(flood);

    // Never-finished requests past the cap: the oldest are closed for new ones, the API answers
    // and a new car connects over Zenoh while they are open.
    let mut waiting: Vec<TcpStream> = (0..MAX_CONNECTIONS + 44)
        .map(|_| {
            let mut s = TcpStream::connect(http).expect("connect");
            s.write_all(b"GET /api/summary HTTP/1.1\r\nHost: 127.0.0.1\r\n")
                .expect("partial header");
            s
        })
        .collect();
    let watcher = client(port).await;
    let summaries = watcher
        .declare_subscriber(SUMMARY)
        .await
        .expect("subscriber");
    let car = FakeCar::start(port, "green", "late").await;
    summary_where(&summaries, Duration::from_secs(10), |s| {
        car_of(s, "late").is_some_and(|c| c.online)
    })
    .await;
    let (status, _) = http_get(http, "/api/summary");
    assert_eq!(status, 200);
    // Each is closed: made room for, or after the header-read timeout.
    let first = Instant::now();
    for s in &mut waiting {
        s.set_read_timeout(Some(HEADER_READ_TIMEOUT * 2))
            .expect("timeout");
        let mut rest = Vec::new();
        // A reset is closed too; only a read that times out means it is still open.
        let closed = s.read_to_end(&mut rest).map_or_else(
            |e| {
                !matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                )
            },
            |_| true,
        );
        assert!(
            closed,
            "a never-finished request was still open after {:?}",
            first.elapsed()
        );
    }
    eprintln!(
        "{} never-finished requests: all closed {:?} after the API answered",
        waiting.len(),
        first.elapsed()
    );
    assert!(first.elapsed() < HEADER_READ_TIMEOUT * 2 + Duration::from_secs(5));
    drop((car, watcher));
    centre.stop().await.expect("clean stop");
}
