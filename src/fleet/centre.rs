//! The control centre (`metro_ride fleet`): an embedded Zenoh router that takes every car's
//! ride outputs, keeps the fleet state and publishes `metro/fleet/summary`.
//!
//! How it fits: [`Centre::start`] opens the Zenoh session in router mode (multicast and gossip
//! scouting off; it listens for cars and can join other routers), subscribes `metro/*/*/ride/*` with
//! zenoh-ext's AdvancedSubscriber (history with late-publisher detection, heartbeat recovery,
//! a sample-miss listener) and the liveliness of `metro/*/*/alive` with history, and runs one
//! loop that owns the decoding ([`received`](super::received)), the pure state
//! ([`state`](super::state)), the optional bag ([`super::recording`]) and the
//! summary publisher. The fleet page ([`web`]) reads the shared [`View`].
//!
//! With a keystore the router speaks mutual TLS only ([`super::tls`]) and enforces the
//! roster's access control ([`super::acl`]): each car publishes under its own prefix only,
//! and nothing the centre holds is sent to a car.
//!
//! The summary goes out [`COALESCE`] after the first change since the last one (so a burst of
//! samples makes one summary) and at least every [`HEARTBEAT`], CDR with the 33-byte
//! attachment (the centre's Zenoh id as its GID).

use std::collections::HashMap;
use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use thiserror::Error;
use tokio::sync::{oneshot, watch};
use tokio::time::{sleep_until, Instant};
use zenoh::handlers::{FifoChannel, FifoChannelHandler};
use zenoh::pubsub::Publisher;
use zenoh::sample::{Sample, SampleKind};
use zenoh::session::EntityGlobalId;
use zenoh::Session;
use zenoh_ext::{
    AdvancedSubscriber, AdvancedSubscriberBuilderExt, HistoryConfig, Miss, RecoveryConfig,
};

use super::acl::{centre_rules, Roster, RosterError};
use super::attachment::{Attachment, Gid};
use super::keys::{parse_alive_key, parse_output_key, Car, ALL_ALIVE, ALL_OUTPUTS, SUMMARY};
use super::received::{check_size, decode, Received};
use super::recording::FleetRecorder;
use super::state::{Admission, Arrival, Fleet, MAX_CARS};
use super::tls::{Identity, Role, TlsError, TLS_TRANSPORT};
use super::view::{now_ns, View};
use super::web;
use super::zenoh_error::reason;
use crate::bag::record::RecordSummary;
use crate::bag::BagError;
use crate::msg::{to_cdr, FleetSummary};

/// How long after a change the summary goes out (the contract allows at most 50 ms).
pub const COALESCE: Duration = Duration::from_millis(35);

/// The longest time between two summaries.
pub const HEARTBEAT: Duration = Duration::from_secs(1);

/// Samples queued between Zenoh's receive threads and the loop.
const QUEUE: usize = 8192;

/// Publisher ids remembered for attributing zenoh-ext's sample misses (16 per car).
const MAX_SOURCES: usize = 16 * MAX_CARS;

/// The largest message Zenoh reassembles for the centre: larger ones are dropped by its
/// defragmentation, per link, without closing it, before they reach the loop (every output's
/// payload cap is far below; a joined centre's summary of 1,024 cars is about 0.3 MB).
pub const MAX_MESSAGE_BYTES: usize = 1 << 20;

/// The default endpoint the centre listens on.
pub const DEFAULT_LISTEN: &str = "tcp/0.0.0.0:7447";
/// The default endpoint with a keystore.
pub const DEFAULT_LISTEN_TLS: &str = "tls/0.0.0.0:7447";

/// What to run.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CentreOptions {
    /// Zenoh endpoints to listen on (cars and other routers connect here).
    pub listen: Vec<String>,
    /// Zenoh routers to join.
    pub connect: Vec<String>,
    /// Where to serve the fleet page, if anywhere.
    pub http: Option<SocketAddr>,
    /// The bag directory to record into, if any.
    pub record: Option<PathBuf>,
    /// The keystore (make_keystore.sh's directory): mutual TLS with the centre's certificate
    /// and access control by the roster; none: plain TCP, no access control.
    pub keystore: Option<PathBuf>,
    /// The roster of admitted cars; default `<keystore>/fleet/roster.yaml`.
    pub roster: Option<PathBuf>,
    /// Names the HTTP `Host` header may carry besides IP literals and `localhost`.
    pub http_hosts: Vec<String>,
    /// Serve the page and API (plain HTTP, no authentication) on an address that is not
    /// loopback; refused without it.
    pub http_remote: bool,
    /// Serve them over HTTPS on this address, with the keystore: the centre's certificate, and
    /// client certificates from the fleet CA with the console's common name only.
    pub https: Option<SocketAddr>,
}

impl CentreOptions {
    /// The roster file in use, with a keystore.
    pub fn roster_path(&self) -> Option<PathBuf> {
        let keystore = self.keystore.as_deref()?;
        Some(
            self.roster
                .clone()
                .unwrap_or_else(|| keystore.join("fleet").join("roster.yaml")),
        )
    }
}

/// Why the centre could not start or stopped badly.
#[derive(Debug, Error)]
pub enum CentreError {
    /// A Zenoh endpoint or setting was refused.
    #[error("{field} {value:?}: {reason}")]
    Setting {
        /// The option, e.g. `--listen`.
        field: &'static str,
        /// The value given.
        value: String,
        /// Zenoh's reason.
        reason: String,
    },
    /// Zenoh failed (opening the session, declaring an entity).
    #[error("zenoh: {0}")]
    Zenoh(String),
    /// The HTTP address could not be bound.
    #[error(transparent)]
    Http(#[from] web::WebError),
    /// The bag could not be written.
    #[error(transparent)]
    Bag(#[from] BagError),
    /// The summary could not be serialised.
    #[error("cannot serialise the fleet summary: {0}")]
    Serialize(String),
    /// A file of the keystore is missing or wrong.
    #[error(transparent)]
    Tls(#[from] TlsError),
    /// The roster cannot be used.
    #[error(transparent)]
    Roster(#[from] RosterError),
}

fn zenoh_error(e: impl std::fmt::Display) -> CentreError {
    CentreError::Zenoh(reason(&e))
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CentreReport {
    /// Samples taken into the state (repeats not counted).
    pub samples: u64,
    /// Samples dropped because they did not decode.
    pub bad_samples: u64,
    /// Summaries published.
    pub summaries: u64,
    /// The closed bag, with `--record`.
    pub recording: Option<RecordSummary>,
    /// The error that stopped the recording early, if one did.
    pub recording_error: Option<String>,
}

/// A running control centre.
pub struct Centre {
    stop: oneshot::Sender<()>,
    task: tokio::task::JoinHandle<Result<CentreReport, CentreError>>,
    http_addr: Option<SocketAddr>,
    https_addr: Option<SocketAddr>,
    view: Arc<View>,
    in_force: String,
}

impl Centre {
    /// Opens the router, declares the subscriptions, binds the HTTP address, creates the bag,
    /// and starts the loop. Must be called inside a tokio runtime.
    pub async fn start(options: CentreOptions) -> Result<Centre, CentreError> {
        if let (Some(addr), None) = (options.https, &options.keystore) {
            return Err(CentreError::Setting {
                field: "--https",
                value: addr.to_string(),
                reason: "needs --keystore (the centre's certificate and the console's CA)".into(),
            });
        }
        // The page and API have no authentication: another address only when asked for.
        if let Some(addr) = options.http.filter(|a| !a.ip().is_loopback()) {
            if !options.http_remote {
                return Err(CentreError::Setting {
                    field: "--http",
                    value: addr.to_string(),
                    reason: "not a loopback address: the page and API have no authentication; serve them on 127.0.0.1 (reach them through an SSH tunnel) or add --http-remote".into(),
                });
            }
        }
        let recorder = options
            .record
            .as_deref()
            .map(FleetRecorder::create)
            .transpose()?;
        let config = router_config(&options)?;
        let in_force = in_force(&config);
        // With a roster every car of it has a place (the access control keeps other names out).
        let capacity = match options.roster_path() {
            Some(roster) => MAX_CARS.max(Roster::load(&roster)?.cars.len()),
            None => MAX_CARS,
        };
        let session = zenoh::open(config).await.map_err(zenoh_error)?;
        let links = Links::declare(&session).await?;
        let (summary_tx, summary_rx) = watch::channel(Arc::new(Fleet::new().summary(now_ns())));
        let view = Arc::new(View {
            fleet: Mutex::new(Fleet::with_capacity(capacity)),
            summary: summary_rx,
        });
        let mut http_stop = Vec::new();
        let http_addr = match options.http {
            Some(addr) => {
                let (bound, stop) =
                    web::serve(addr, view.clone(), options.http_hosts.clone(), None).await?;
                http_stop.push(stop);
                Some(bound)
            }
            None => None,
        };
        let https_addr = match (options.https, &options.keystore) {
            (Some(addr), Some(keystore)) => {
                let identity = Identity::in_keystore(keystore, &Role::Centre);
                let hosts = options.http_hosts.clone();
                let (bound, stop) = web::serve(addr, view.clone(), hosts, Some(&identity)).await?;
                http_stop.push(stop);
                Some(bound)
            }
            _ => None,
        };
        let gid = Gid(session.zid().to_le_bytes());
        let looped = Loop {
            view: view.clone(),
            links,
            recorder,
            summary_tx,
            gid,
            report: CentreReport::default(),
        };
        let (stop, stopped) = oneshot::channel();
        let task = tokio::spawn(looped.run(stopped, session, http_stop));
        Ok(Centre {
            stop,
            task,
            http_addr,
            https_addr,
            view,
            in_force,
        })
    }

    /// The bound HTTP address (the port chosen when `--http` gave port 0).
    pub fn http_addr(&self) -> Option<SocketAddr> {
        self.http_addr
    }

    /// The bound HTTPS address, with `--https`.
    pub fn https_addr(&self) -> Option<SocketAddr> {
        self.https_addr
    }

    /// What the router's configuration puts in force ([`in_force`]), for the start-up line.
    pub fn in_force(&self) -> &str {
        &self.in_force
    }

    /// The state and latest summary.
    pub fn view(&self) -> &Arc<View> {
        &self.view
    }

    /// Stops the loop, closes the bag and the session.
    pub async fn stop(self) -> Result<CentreReport, CentreError> {
        let _ = self.stop.send(());
        self.task
            .await
            .map_err(|e| CentreError::Zenoh(format!("the centre's loop failed: {e}")))?
    }
}

/// The centre's Zenoh configuration: router, multicast and gossip scouting off, the given endpoints;
/// with a keystore, mutual TLS and the roster's access control.
pub fn router_config(options: &CentreOptions) -> Result<zenoh::Config, CentreError> {
    let mut config = zenoh::Config::default();
    let set = |config: &mut zenoh::Config, field, key: &str, value: String| {
        config
            .insert_json5(key, &value)
            .map_err(|e| CentreError::Setting {
                field,
                value,
                reason: reason(&e),
            })
    };
    set(&mut config, "mode", "mode", "\"router\"".into())?;
    set(
        &mut config,
        "scouting",
        "scouting/multicast/enabled",
        "false".into(),
    )?;
    // A router gossips the locators of the peers it knows to every peer (Zenoh's default):
    // a `peer` car would learn of, and connect to, any listening peer that reached the centre.
    // The centre tells no one of anyone (issue #30 item 6).
    set(
        &mut config,
        "scouting",
        "scouting/gossip/enabled",
        "false".into(),
    )?;
    // A router stamps unstamped samples with its one clock id; the AdvancedSubscriber then
    // orders every car's plain puts as one source and drops those that arrive while a history
    // query is pending with an older stamp. Cars' samples carry their own sequence numbers.
    set(
        &mut config,
        "timestamping",
        "timestamping/enabled",
        "false".into(),
    )?;
    set(
        &mut config,
        "max message size",
        "transport/link/rx/max_message_size",
        MAX_MESSAGE_BYTES.to_string(),
    )?;
    for (field, key, endpoints) in [
        ("--listen", "listen/endpoints", &options.listen),
        ("--connect", "connect/endpoints", &options.connect),
    ] {
        for endpoint in endpoints {
            check_endpoint(field, endpoint, options.keystore.is_some())?;
        }
        let list =
            serde_json::to_string(endpoints).map_err(|e| CentreError::Serialize(e.to_string()))?;
        set(&mut config, field, key, list)?;
    }
    if let (Some(keystore), Some(roster)) = (&options.keystore, options.roster_path()) {
        secure(&mut config, keystore, &roster)?;
    }
    Ok(config)
}

/// A Zenoh endpoint; with a keystore, a TLS one (a plain endpoint beside it would be open).
fn check_endpoint(field: &'static str, endpoint: &str, tls: bool) -> Result<(), CentreError> {
    let refuse = |why: String| CentreError::Setting {
        field,
        value: endpoint.to_string(),
        reason: why,
    };
    endpoint
        .parse::<zenoh::config::EndPoint>()
        .map_err(|e| refuse(reason(&e)))?;
    if !tls && endpoint.starts_with(TLS_TRANSPORT) {
        return Err(refuse(
            "a tls/ endpoint needs --keystore DIR (the centre's certificate, its key and the fleet CA)"
                .into(),
        ));
    }
    if tls && !endpoint.starts_with(TLS_TRANSPORT) {
        return Err(refuse(
            "with --keystore every endpoint is tls/<host>:<port>".into(),
        ));
    }
    // Zenoh applies an endpoint's `?metadata#configuration` over the session's settings, so
    // `#enable_mtls=false` would open that link to clients without a certificate.
    if let Some(at) = endpoint.find(['?', '#']).filter(|_| tls) {
        return Err(refuse(format!(
            "with --keystore an endpoint is exactly tls/<host>:<port>; the suffix {:?} would override the keystore's TLS settings",
            &endpoint[at..]
        )));
    }
    Ok(())
}

/// What a configuration really puts in force, read back from it (not from the options): the
/// endpoints, whether TLS asks for client certificates, and the access control. The centre's
/// start-up line prints it.
pub fn in_force(config: &zenoh::Config) -> String {
    let get = |key: &str| config.get_json(key).unwrap_or_else(|_| "?".into());
    let listen = get("listen/endpoints");
    let connect = get("connect/endpoints");
    let tls = get("listen/endpoints").contains(TLS_TRANSPORT);
    let transport = match (tls, get("transport/link/tls/enable_mtls").as_str()) {
        (false, _) => "plain TCP (no authentication)".to_string(),
        (true, "true") => "mutual TLS (client certificates required)".to_string(),
        (true, other) => format!("TLS WITHOUT client certificates (enable_mtls = {other})"),
    };
    let access = match get("access_control/enabled").as_str() {
        "true" => {
            let subjects = config
                .get_json("access_control/subjects")
                .ok()
                .and_then(|s| serde_json::from_str::<serde_json::Value>(&s).ok())
                .and_then(|s| s.as_array().map(Vec::len))
                .unwrap_or(0);
            format!(
                "access control on (default {}, {subjects} subjects)",
                get("access_control/default_permission").trim_matches('"')
            )
        }
        _ => "no access control".to_string(),
    };
    format!("listen {listen}, connect {connect}: {transport}, {access}")
}

/// Mutual TLS with the centre's certificate and the roster's rules.
fn secure(config: &mut zenoh::Config, keystore: &Path, roster: &Path) -> Result<(), CentreError> {
    let identity = Identity::in_keystore(keystore, &Role::Centre);
    identity.check()?;
    let rules = centre_rules(&Roster::load(roster)?);
    let entries = identity
        .zenoh_entries()
        .into_iter()
        .chain([("access_control", rules.to_string())]);
    for (key, value) in entries {
        config
            .insert_json5(key, &value)
            .map_err(|e| CentreError::Setting {
                field: "--keystore",
                value: format!("{key} = {value}"),
                reason: reason(&e),
            })?;
    }
    Ok(())
}

/// The centre's Zenoh entities.
struct Links {
    outputs: AdvancedSubscriber<FifoChannelHandler<Sample>>,
    misses: zenoh_ext::SampleMissListener<FifoChannelHandler<Miss>>,
    alive: zenoh::pubsub::Subscriber<FifoChannelHandler<Sample>>,
    summary: Publisher<'static>,
}

impl Links {
    async fn declare(session: &Session) -> Result<Links, CentreError> {
        let outputs = session
            .declare_subscriber(ALL_OUTPUTS)
            .with(FifoChannel::new(QUEUE))
            .history(HistoryConfig::default().detect_late_publishers())
            .recovery(RecoveryConfig::default().heartbeat())
            .subscriber_detection()
            .await
            .map_err(zenoh_error)?;
        let misses = outputs
            .sample_miss_listener()
            .with(FifoChannel::new(QUEUE))
            .await
            .map_err(zenoh_error)?;
        let alive = session
            .liveliness()
            .declare_subscriber(ALL_ALIVE)
            .history(true)
            .with(FifoChannel::new(QUEUE))
            .await
            .map_err(zenoh_error)?;
        let summary = session
            .declare_publisher(SUMMARY)
            .await
            .map_err(zenoh_error)?;
        Ok(Links {
            outputs,
            misses,
            alive,
            summary,
        })
    }
}

/// One event for the loop.
enum Event {
    Sample(Sample),
    Alive(Sample),
    Missed(Miss),
    Publish,
    Stop,
}

struct Loop {
    view: Arc<View>,
    links: Links,
    recorder: Option<FleetRecorder>,
    summary_tx: watch::Sender<Arc<FleetSummary>>,
    gid: Gid,
    report: CentreReport,
}

/// When the next summary is due.
struct Schedule {
    last: Instant,
    dirty_since: Option<Instant>,
}

impl Schedule {
    fn due(&self) -> Instant {
        let heartbeat = self.last + HEARTBEAT;
        self.dirty_since
            .map_or(heartbeat, |t| (t + COALESCE).min(heartbeat))
    }

    fn changed(&mut self) {
        self.dirty_since.get_or_insert_with(Instant::now);
    }
}

impl Loop {
    async fn run(
        mut self,
        mut stopped: oneshot::Receiver<()>,
        session: Session,
        http_stop: Vec<oneshot::Sender<()>>,
    ) -> Result<CentreReport, CentreError> {
        let mut schedule = Schedule {
            last: Instant::now(),
            dirty_since: None,
        };
        let mut sources: HashMap<EntityGlobalId, Car> = HashMap::new();
        let mut sequence = 0;
        loop {
            let event = tokio::select! {
                _ = &mut stopped => Event::Stop,
                s = self.links.outputs.recv_async() => s.map_or(Event::Stop, Event::Sample),
                s = self.links.alive.recv_async() => s.map_or(Event::Stop, Event::Alive),
                m = self.links.misses.recv_async() => m.map_or(Event::Stop, Event::Missed),
                _ = sleep_until(schedule.due()) => Event::Publish,
            };
            match event {
                Event::Stop => break,
                Event::Sample(sample) => {
                    if self.on_sample(&sample, &mut sources)? {
                        schedule.changed();
                    }
                }
                Event::Alive(sample) => {
                    if self.on_alive(&sample) {
                        schedule.changed();
                    }
                }
                Event::Missed(miss) => {
                    if let Some(car) = sources.get(&miss.source()) {
                        self.view.fleet().on_link_missed(car, u64::from(miss.nb()));
                        schedule.changed();
                    }
                }
                Event::Publish => {
                    sequence += 1;
                    self.publish(sequence).await?;
                    schedule = Schedule {
                        last: Instant::now(),
                        dirty_since: None,
                    };
                    self.flush_recording();
                }
            }
        }
        self.finish(session, http_stop).await
    }

    /// Takes one output sample; returns whether the state changed. The cheap checks (the key,
    /// the car's budget, the payload's size) come before the payload is copied or decoded, so a
    /// car sending too much or too large costs the loop next to nothing.
    fn on_sample(
        &mut self,
        sample: &Sample,
        sources: &mut HashMap<EntityGlobalId, Car>,
    ) -> Result<bool, CentreError> {
        let received_ns = now_ns();
        let key = sample.key_expr().as_str();
        let Some(output_key) = parse_output_key(key) else {
            self.report.bad_samples += 1;
            self.view.fleet().on_foreign_sample();
            return Ok(false);
        };
        let admission = self.view.fleet().admit_sample(&output_key.car, received_ns);
        if let Admission::Refused(log) = admission {
            self.refused(log);
            return Ok(true);
        }
        let decoded = check_size(key, sample.payload().len()).and_then(|_| {
            let payload = sample.payload().to_bytes();
            decode(key, &payload, sample.attachment()).map(|received| (received, payload))
        });
        let (received, payload) = match decoded {
            Ok(decoded) => decoded,
            Err(e) => {
                let text = e.to_string();
                let first =
                    self.view
                        .fleet()
                        .on_refused(&output_key.car, &e.kind(), &text, received_ns);
                self.refused(first.then_some(text));
                return Ok(true);
            }
        };
        if let Some(info) = sample.source_info() {
            // Bounded: a car declaring publisher after publisher cannot grow it for ever; once
            // full it is rebuilt from the samples that follow.
            if sources.len() >= MAX_SOURCES {
                sources.clear();
            }
            sources.insert(*info.source_id(), received.key.car.clone());
        }
        let arrival = self.view.fleet().on_sample(&received, received_ns);
        match arrival {
            Arrival::Repeat => return Ok(false),
            Arrival::Refused(log) => {
                self.refused(log);
                return Ok(true);
            }
            Arrival::New => {}
        }
        self.report.samples += 1;
        self.record(&received, received_ns, &payload);
        Ok(true)
    }

    /// Counts a refused sample; logs the first of each kind per car (the rest are counted in
    /// `bad_payloads` and `/api/refused`).
    fn refused(&mut self, log: Option<String>) {
        self.report.bad_samples += 1;
        if let Some(text) = log {
            eprintln!("fleet: refused a sample (first of its kind for this car; all are counted in /api/refused): {text}");
        }
    }

    fn on_alive(&mut self, sample: &Sample) -> bool {
        let Some(car) = parse_alive_key(sample.key_expr().as_str()) else {
            return false;
        };
        let mut fleet = self.view.fleet();
        match sample.kind() {
            SampleKind::Put => {
                let changed = fleet.on_alive(&car, now_ns());
                if let Some(text) = fleet.no_room_log() {
                    eprintln!("fleet: refused car {car}'s token: {text}");
                }
                changed
            }
            SampleKind::Delete => fleet.on_gone(&car),
        }
    }

    fn record(&mut self, received: &Received, received_ns: i64, payload: &[u8]) {
        let Some(recorder) = self.recorder.as_mut() else {
            return;
        };
        let source_ns = received
            .attachment
            .map_or(received_ns, |a| a.source_timestamp_ns);
        let stamp = |ns: i64| u64::try_from(ns).unwrap_or(0);
        if let Err(e) =
            recorder.record(&received.key, stamp(received_ns), stamp(source_ns), payload)
        {
            self.recording_failed(e);
        }
    }

    fn flush_recording(&mut self) {
        if let Some(Err(e)) = self.recorder.as_mut().map(FleetRecorder::flush_if_due) {
            self.recording_failed(e);
        }
    }

    /// The bag layer stops a recording at its first error; say so once, keep the centre up.
    fn recording_failed(&mut self, e: BagError) {
        eprintln!("fleet: recording stopped: {e}");
        self.report.recording_error = Some(e.to_string());
        // What the bag layer can still close (summary, footer) it closes; the first error is
        // the one reported.
        if let Some(recorder) = self.recorder.take() {
            self.report.recording = recorder.finish().ok();
        }
    }

    async fn publish(&mut self, sequence: i64) -> Result<(), CentreError> {
        let now = now_ns();
        let summary = self.view.fleet().summary(now);
        let cdr = to_cdr(&summary).map_err(|e| CentreError::Serialize(e.to_string()))?;
        let attachment = Attachment {
            sequence_number: sequence,
            source_timestamp_ns: now,
            source_gid: self.gid,
        };
        self.links
            .summary
            .put(cdr)
            .attachment(attachment.encode())
            .await
            .map_err(zenoh_error)?;
        self.report.summaries += 1;
        self.summary_tx.send_replace(Arc::new(summary));
        Ok(())
    }

    async fn finish(
        mut self,
        session: Session,
        http_stop: Vec<oneshot::Sender<()>>,
    ) -> Result<CentreReport, CentreError> {
        for stop in http_stop {
            let _ = stop.send(());
        }
        self.report.recording = self
            .recorder
            .take()
            .map(FleetRecorder::finish)
            .transpose()?;
        session.close().await.map_err(zenoh_error)?;
        Ok(self.report)
    }
}
