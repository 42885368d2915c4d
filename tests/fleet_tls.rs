//! The fleet link's security end to end on 127.0.0.1, with a keystore from
//! `launch_scripts/make_keystore.sh`: the control centre in-process with mutual TLS and the
//! roster's access control, the node's own car link, and hand-made sessions playing a car
//! whose certificate another CA issued, a car that forges another car's keys, and a console.
//!
//! What must hold:
//! - an admitted car's comfort reaches the centre, and a console reads it in the summary;
//! - a car whose certificate the fleet CA did not issue never connects, and the centre never
//!   lists it; a plain TCP client cannot reach the TLS port either;
//! - a car that puts (and declares a token) under another car's prefix is denied by the
//!   centre: that car never appears, while the forger's puts under its own prefix arrive;
//! - nothing the centre holds reaches a car: a car session subscribed to every key gets no
//!   summary and no other car's sample (watched only after the same sample was seen to reach
//!   the centre), and a put by a router with the centre's configuration on a car's key reaches
//!   a joined centre's session but not the car; the car's own rules refuse it too;
//! - the rules still let the centre ask a car: a centre started after a car's last sample gets
//!   it from the car's history cache (a query out, a reply in).
//!
//! Network: the test re-runs itself through `tests/interop/peers/netns.sh` (a private
//! namespace with only `lo`); Zenoh's multicast scouting is off on every session.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use metro_ride::fleet::car::CarLink;
use metro_ride::fleet::centre::{router_config, Centre, CentreOptions};
use metro_ride::fleet::keys::{Car, Output, SUMMARY};
use metro_ride::fleet::session::car_config;
use metro_ride::fleet::tls::{Identity, Role};
use metro_ride::msg::{from_cdr, to_cdr, FleetSummary, RideComfort};
use metro_ride::node_config::settings::{FleetMode, FleetSettings};
use zenoh::handlers::FifoChannelHandler;
use zenoh::pubsub::Subscriber;
use zenoh::sample::Sample;
use zenoh::Session;

#[path = "common/lo_only.rs"]
mod lo_only;
use lo_only::in_lo_only_namespace;
#[path = "common/zenoh_client.rs"]
mod zenoh_client;
use zenoh_client::tls_client;

const INSIDE: &str = "METRO_RIDE_FLEET_TLS_TEST_IN_NETNS";
/// Longest wait for what must arrive; far above the milliseconds it takes on lo.
const WAIT: Duration = Duration::from_secs(20);
/// How long what must not arrive is watched for: several summary heartbeats (1 s) and car
/// heartbeats, and some of Zenoh's connection retries (1, 2, 4 s).
const QUIET: Duration = Duration::from_secs(3);

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .expect("a free port")
        .port()
}

fn keystore() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("metro_ride_fleet_tls_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("launch_scripts/make_keystore.sh");
    let status = Command::new("sh")
        .arg(script)
        .arg(&dir)
        .env("METRO_RIDE_FLEET_CARS", "green/car01 green/car02")
        .status()
        .expect("make_keystore.sh runs");
    assert!(status.success(), "make_keystore.sh: {status}");
    dir
}

fn car(id: &str) -> Car {
    Car::new("green", id).expect("valid names")
}

fn tls_endpoint(port: u16) -> String {
    format!("tls/127.0.0.1:{port}")
}

/// The centre on `tls/127.0.0.1:<port>` with the keystore's certificate and roster.
fn centre_options(ks: &Path, port: u16) -> CentreOptions {
    CentreOptions {
        listen: vec![tls_endpoint(port)],
        connect: vec![],
        http: None,
        record: None,
        keystore: Some(ks.to_path_buf()),
        roster: None,
        http_hosts: vec![],
        http_remote: false,
        https: None,
    }
}

fn car_settings(keystore: &Path, id: &str, port: u16) -> FleetSettings {
    FleetSettings {
        enabled: true,
        line: "green".into(),
        car_id: id.into(),
        connect: vec![tls_endpoint(port)],
        mode: FleetMode::Client,
        keystore: Some(keystore.to_path_buf()),
    }
}

/// A client session with `role`'s certificate from `keystore` and no access-control rules of
/// its own (what a tampered car or a console would run).
async fn bare_client(keystore: &Path, role: &Role, port: u16) -> Session {
    tls_client(port, &Identity::in_keystore(keystore, role)).await
}

fn comfort(label: &str, a_w: f64) -> Vec<u8> {
    to_cdr(&RideComfort {
        governing_weighted_rms: a_w,
        comfort_class: 1,
        comfort_label: label.into(),
        speed: 16.7,
        load_fraction: 0.5,
        ..Default::default()
    })
    .expect("serialises")
}

fn listed(centre: &Centre, id: &str) -> bool {
    let summary = centre.view().summary.borrow().clone();
    summary.cars.iter().any(|c| c.car_id == id)
}

async fn until(what: &str, mut done: impl FnMut() -> bool) {
    let deadline = Instant::now() + WAIT;
    while !done() {
        assert!(Instant::now() < deadline, "{what}: not within {WAIT:?}");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

/// Everything `sub` received within `QUIET`.
async fn received_within_quiet(sub: &Subscriber<FifoChannelHandler<Sample>>) -> Vec<String> {
    tokio::time::sleep(QUIET).await;
    drain(sub)
}

/// The keys of what `sub` holds now.
fn drain(sub: &Subscriber<FifoChannelHandler<Sample>>) -> Vec<String> {
    let mut keys = Vec::new();
    while let Ok(Some(sample)) = sub.try_recv() {
        keys.push(sample.key_expr().to_string());
    }
    keys
}

#[test]
fn the_fleet_link_admits_only_its_cars_each_on_its_own_keys_and_sends_cars_nothing() {
    in_lo_only_namespace(
        "the_fleet_link_admits_only_its_cars_each_on_its_own_keys_and_sends_cars_nothing",
        INSIDE,
        || {
            let runtime = tokio::runtime::Runtime::new().expect("runtime");
            runtime.block_on(scenario());
        },
    );
}

async fn scenario() {
    let ks = keystore();
    let port = free_port();
    endpoint_suffixes_are_refused(&ks, port).await;
    tls_without_a_keystore_is_refused(port);
    let centre = Centre::start(centre_options(&ks, port))
        .await
        .expect("centre starts");
    assert!(
        centre
            .in_force()
            .contains("mutual TLS (client certificates required)")
            && centre
                .in_force()
                .contains("access control on (default deny"),
        "{}",
        centre.in_force()
    );

    // A console reads the summary.
    let console = bare_client(&ks, &Role::Console, port).await;
    let summaries = console
        .declare_subscriber(SUMMARY)
        .await
        .expect("console subscriber");

    foreign_car_is_refused(&ks, port, &centre).await;
    plain_tcp_is_refused(port).await;
    admitted_car_reaches_the_centre(&ks, port, &centre, &summaries).await;
    forged_keys_are_denied(&ks, port, &centre).await;
    nothing_reaches_a_car(&ks, port, &centre).await;
    centre.stop().await.expect("centre stops");
    a_new_centre_gets_the_cars_history(&ks).await;
    let _ = std::fs::remove_dir_all(&ks);
}

/// A `?metadata` or `#configuration` suffix beside a keystore would override its TLS settings
/// (`#enable_mtls=false` admits clients without a certificate): refused, naming the option and
/// the value, on both --listen and --connect.
async fn endpoint_suffixes_are_refused(ks: &Path, port: u16) {
    for suffix in ["#enable_mtls=false", "?iface=lo", "?x=1#enable_mtls=false"] {
        let endpoint = format!("{}{suffix}", tls_endpoint(port));
        let mut listen = centre_options(ks, port);
        listen.listen = vec![endpoint.clone()];
        let mut connect = centre_options(ks, port);
        connect.connect = vec![endpoint.clone()];
        for (field, options) in [("--listen", listen), ("--connect", connect)] {
            let error = match Centre::start(options).await {
                Ok(centre) => {
                    let in_force = centre.in_force().to_string();
                    centre.stop().await.expect("centre stops");
                    panic!("{field} {endpoint} was accepted; in force: {in_force}");
                }
                Err(e) => e.to_string(),
            };
            assert!(
                error.starts_with(&format!("{field} {endpoint:?}")) && error.contains(suffix),
                "{error}"
            );
        }
    }
}

/// A `tls/` endpoint without --keystore is refused before Zenoh sees it, naming the option, the
/// value and what is missing (Zenoh itself said "Missing TLS private key" with its source path).
fn tls_without_a_keystore_is_refused(port: u16) {
    let endpoint = tls_endpoint(port);
    for field in ["--listen", "--connect"] {
        let mut options = CentreOptions {
            listen: vec![],
            connect: vec![],
            keystore: None,
            ..centre_options(Path::new("/nonexistent"), port)
        };
        match field {
            "--listen" => options.listen = vec![endpoint.clone()],
            _ => options.connect = vec![endpoint.clone()],
        }
        let error = match router_config(&options) {
            Ok(_) => panic!("{field} {endpoint} without a keystore was accepted"),
            Err(e) => e.to_string(),
        };
        assert!(
            error.starts_with(&format!("{field} {endpoint:?}"))
                && error.contains("needs --keystore")
                && !error.contains(".rs:"),
            "{error}"
        );
    }
}

async fn foreign_car_is_refused(ks: &Path, port: u16, centre: &Centre) {
    let foreign = ks.join("foreign_fleet");
    let link = CarLink::start(&car_settings(&foreign, "car01", port)).expect("link starts");
    for _ in 0..40 {
        link.send(Output::Comfort, comfort("foreign", 9.0));
        tokio::time::sleep(QUIET / 40).await;
    }
    let report = link.report();
    assert!(!report.connected, "{report:?}");
    assert!(!listed(centre, "car01"), "the foreign car01 was listed");
    link.close(Duration::from_millis(300));
}

async fn plain_tcp_is_refused(port: u16) {
    let mut config = zenoh::Config::default();
    for (key, value) in [
        ("mode", "\"client\"".to_string()),
        ("scouting/multicast/enabled", "false".to_string()),
        ("connect/endpoints", format!("[\"tcp/127.0.0.1:{port}\"]")),
        ("connect/timeout_ms", "2000".to_string()),
    ] {
        config.insert_json5(key, &value).expect(key);
    }
    assert!(
        zenoh::open(config).await.is_err(),
        "a plain TCP client opened a session with the TLS port"
    );
}

async fn admitted_car_reaches_the_centre(
    ks: &Path,
    port: u16,
    centre: &Centre,
    summaries: &Subscriber<FifoChannelHandler<Sample>>,
) {
    let link = CarLink::start(&car_settings(ks, "car01", port)).expect("link starts");
    until("car01 connected", || link.report().connected).await;
    // The first puts may race the router's subscriber declaration; the car's history cache
    // answers the centre's query for them, and later ones go straight through.
    let deadline = Instant::now() + WAIT;
    let summary = loop {
        link.send(Output::Comfort, comfort("admitted", 0.21));
        let sample = tokio::time::timeout(Duration::from_millis(500), summaries.recv_async()).await;
        if let Ok(Ok(sample)) = sample {
            let s: FleetSummary = from_cdr(&sample.payload().to_bytes()).expect("summary CDR");
            if s.cars.iter().any(|c| c.car_id == "car01" && c.online) {
                break s;
            }
        }
        assert!(
            Instant::now() < deadline,
            "car01 never in the console's summary"
        );
    };
    let car01 = summary
        .cars
        .iter()
        .find(|c| c.car_id == "car01")
        .expect("listed");
    assert_eq!(car01.comfort_label, "admitted");
    assert_eq!(car01.a_w, 0.21);
    assert!(listed(centre, "car01"));
    link.close(Duration::from_millis(300));
}

async fn forged_keys_are_denied(ks: &Path, port: u16, centre: &Centre) {
    let forger = bare_client(ks, &Role::Car(car("car01")), port).await;
    let car02 = car("car02");
    let forged = forger
        .declare_publisher(car02.output_key(Output::Comfort))
        .await
        .expect("publisher");
    // The router declares its subscription to car01 as to any car, so the forged puts do
    // leave car01's session: only the centre's rules can stop them.
    until("the forged key matched the centre's subscription", || {
        matched(&forged)
    })
    .await;
    let _token = forger
        .liveliness()
        .declare_token(car02.alive_key())
        .await
        .expect("token");
    for _ in 0..20 {
        forged.put(comfort("forged", 5.0)).await.expect("put");
        forger
            .put(
                car("car01").output_key(Output::Comfort),
                comfort("own", 0.3),
            )
            .await
            .expect("put");
        tokio::time::sleep(QUIET / 20).await;
    }
    let summary = centre.view().summary.borrow().clone();
    let own = summary.cars.iter().find(|c| c.car_id == "car01");
    assert_eq!(
        own.map(|c| c.comfort_label.as_str()),
        Some("own"),
        "{summary:?}"
    );
    assert!(
        !listed(centre, "car02"),
        "car01 published as car02: {summary:?}"
    );
    forger.close().await.expect("close");
}

/// The car's comfort label at `centre`, if it lists the car.
fn label(centre: &Centre, id: &str) -> Option<String> {
    let summary = centre.view().summary.borrow().clone();
    let car = summary.cars.iter().find(|c| c.car_id == id)?;
    Some(car.comfort_label.clone())
}

async fn a_new_centre_gets_the_cars_history(ks: &Path) {
    let port = free_port();
    let first = Centre::start(centre_options(ks, port))
        .await
        .expect("centre starts");
    let link = CarLink::start(&car_settings(ks, "car02", port)).expect("link starts");
    until("car02 connected", || link.report().connected).await;
    link.send(Output::Comfort, comfort("cached", 0.5));
    until("car02's comfort at the first centre", || {
        label(&first, "car02").as_deref() == Some("cached")
    })
    .await;
    first.stop().await.expect("centre stops");
    // The car sends nothing more: only its cache can answer the new centre.
    let second = Centre::start(centre_options(ks, port))
        .await
        .expect("centre starts again");
    until("car02's cached comfort at the new centre", || {
        label(&second, "car02").as_deref() == Some("cached")
    })
    .await;
    assert_eq!(link.report().queue.pushed, 1);
    link.close(Duration::from_millis(300));
    second.stop().await.expect("centre stops");
}

fn matched(publisher: &zenoh::pubsub::Publisher<'_>) -> bool {
    use zenoh::Wait;
    publisher
        .matching_status()
        .wait()
        .map(|s| s.matching())
        .unwrap_or(false)
}

async fn nothing_reaches_a_car(ks: &Path, centre_port: u16, centre: &Centre) {
    // The centre's own summaries and car01's data never reach car02's session.
    let car02 = bare_client(ks, &Role::Car(car("car02")), centre_port).await;
    let everything = car02.declare_subscriber("**").await.expect("subscriber");
    let summaries = car02.declare_subscriber(SUMMARY).await.expect("subscriber");
    let car01 = CarLink::start(&car_settings(ks, "car01", centre_port)).expect("link starts");
    // The positive twin first: car01's sample does reach the centre (so there was something
    // car02 could have been sent), and summaries listing it go out.
    until("car01 connected", || car01.report().connected).await;
    let deadline = Instant::now() + WAIT;
    while label(centre, "car01").as_deref() != Some("to-car02?") {
        car01.send(Output::Comfort, comfort("to-car02?", 0.4));
        assert!(
            Instant::now() < deadline,
            "car01's sample never reached the centre"
        );
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    let got = received_within_quiet(&everything).await;
    assert!(got.is_empty(), "car02 received {got:?}");
    let got = drain(&summaries);
    assert!(got.is_empty(), "car02 received summaries {got:?}");
    car01.close(Duration::from_millis(300));
    car02.close().await.expect("close");

    // A router with the centre's configuration puts on a car's key: a joined centre's session
    // gets it, the car does not (the router's rules), nor would a car with its own rules.
    let port = free_port();
    let router = zenoh::open(router_config(&centre_options(ks, port)).expect("centre config"))
        .await
        .expect("router");
    let car02 = bare_client(ks, &Role::Car(car("car02")), port).await;
    let (observer_got, car_got) = command_to_car02(&router, &car02, ks, port).await;
    assert!(
        !observer_got.is_empty(),
        "the joined centre got none of the router's puts"
    );
    assert!(
        car_got.is_empty(),
        "the router published to car02: {car_got:?}"
    );
    car02.close().await.expect("close");
    router.close().await.expect("close");
    car_rules_refuse_samples(ks).await;
}

/// The car's own rules: a TLS router with no access control puts on the car's key; a session
/// with the car's configuration (its rules) receives nothing, a joined centre's session does.
async fn car_rules_refuse_samples(ks: &Path) {
    let port = free_port();
    let mut config = router_config(&centre_options(ks, port)).expect("config");
    config
        .insert_json5("access_control/enabled", "false")
        .expect("ACL off");
    let open_router = zenoh::open(config).await.expect("router");
    let car02 = car("car02");
    let car_session =
        zenoh::open(car_config(&car_settings(ks, "car02", port), &car02).expect("car config"))
            .await
            .expect("car session");
    let (observer_got, car_got) = command_to_car02(&open_router, &car_session, ks, port).await;
    assert!(
        !observer_got.is_empty(),
        "the joined centre got none of the router's puts"
    );
    assert!(car_got.is_empty(), "the car's rules let {car_got:?} in");
    car_session.close().await.expect("close");
    open_router.close().await.expect("close");
}

/// `router` puts on `metro/green/car02/command` ten times: what a session with the centre's
/// certificate (a joined centre, trusted with every key; a console may read only the summary)
/// and `car_session` (both connected to the router's `port`) received.
async fn command_to_car02(
    router: &Session,
    car_session: &Session,
    ks: &Path,
    port: u16,
) -> (Vec<String>, Vec<String>) {
    let key = "metro/green/car02/**";
    let observer = bare_client(ks, &Role::Centre, port).await;
    let to_observer = observer.declare_subscriber(key).await.expect("subscriber");
    let to_car = car_session
        .declare_subscriber(key)
        .await
        .expect("subscriber");
    let command = router
        .declare_publisher("metro/green/car02/command")
        .await
        .expect("publisher");
    until("the joined centre's subscription", || matched(&command)).await;
    for _ in 0..10 {
        command.put("slow down").await.expect("put");
        tokio::time::sleep(QUIET / 10).await;
    }
    let got = (received_within_quiet(&to_observer).await, drain(&to_car));
    observer.close().await.expect("close");
    got
}
