//! The car's end of the fleet link: its Zenoh session, one advanced publisher per output key,
//! its liveliness token, and the sender thread that puts the queued samples.
//!
//! How it fits: [`CarLink::start`] checks the car's names (the [`keys`](super::keys) rules),
//! builds the configuration ([`super::session`]) and starts the sender on its own thread, so
//! the node's start-up never waits for the centre: Zenoh keeps retrying in the background and
//! the queue ([`super::queue`]) holds the newest samples meanwhile. Each key's publisher keeps
//! its latest sample in a history cache (a centre that connects or reconnects gets it), sends
//! heartbeats for sample-miss detection, and is detectable by advanced subscribers. Every put
//! uses congestion control Drop (history replies too): a slow or dead link loses samples, it
//! never blocks the sender, and the engine never waits for the sender.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use thiserror::Error;
use zenoh::bytes::Encoding;
use zenoh::liveliness::LivelinessToken;
use zenoh::qos::CongestionControl;
use zenoh::{Session, Wait};
use zenoh_ext::{
    AdvancedPublisher, AdvancedPublisherBuilderExt, CacheConfig, MissDetectionConfig, RepliesConfig,
};

use crate::fleet::attachment::{Attachment, Gid};
use crate::fleet::keys::{Car, KeyError, Output};
use crate::fleet::queue::{Popped, QueueCounts, SampleQueue};
use crate::fleet::session::{car_config, ConfigError};
use crate::fleet::tls::{Identity, Role, TlsError};
use crate::fleet::zenoh_error::reason;
use crate::node_config::settings::FleetSettings;

/// Samples the queue holds: 4 messages per evaluation at the 10 Hz evaluation cap are 40 a
/// second, so about 2 s of outputs.
pub const QUEUE_CAPACITY: usize = 64;
/// Heartbeat period of the sample-miss detection: a centre learns of a missed last sample
/// within it.
pub const HEARTBEAT: Duration = Duration::from_secs(1);
/// How often the sender asks Zenoh whether a router or peer is connected.
const CONNECTED_CHECK: Duration = Duration::from_secs(1);
/// How long the sender waits for a sample before it looks at the link again.
const POLL: Duration = Duration::from_millis(250);
/// Shutdown budget: the node stops within a second, this is the link's share.
pub const CLOSE_BUDGET: Duration = Duration::from_millis(300);

/// Why the link cannot start.
#[derive(Debug, Error)]
pub enum LinkError {
    /// `fleet.line` or `fleet.car_id`.
    #[error(transparent)]
    Name(#[from] KeyError),
    /// A configuration Zenoh refused.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// A file of the keystore (`fleet.keystore`) is missing or wrong.
    #[error(transparent)]
    Tls(#[from] TlsError),
    /// The sender thread.
    #[error("fleet link: cannot start its thread: {0}")]
    Thread(std::io::Error),
}

/// What the sender reports, read by the sink for `/diagnostics`.
#[derive(Debug, Default)]
pub struct LinkState {
    sent: AtomicU64,
    put_errors: AtomicU64,
    session_open: AtomicBool,
    connected: AtomicBool,
    failure: Mutex<Option<String>>,
}

/// A snapshot of the link for `/diagnostics`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LinkReport {
    /// The queue's counts.
    pub queue: QueueCounts,
    /// Samples handed to Zenoh.
    pub sent: u64,
    /// Puts Zenoh refused.
    pub put_errors: u64,
    /// Whether the session is open (it opens once a router or peer answered).
    pub session_open: bool,
    /// Whether a router or peer is connected now.
    pub connected: bool,
    /// Why the session could not open or declare its publishers, if it could not.
    pub failure: Option<String>,
}

/// The running link: the queue the sink fills and the sender that empties it.
pub struct CarLink {
    car: Car,
    queue: Arc<SampleQueue>,
    state: Arc<LinkState>,
    stopped: Receiver<()>,
}

impl CarLink {
    /// Starts the link of the car `settings` names; returns at once.
    pub fn start(settings: &FleetSettings) -> Result<CarLink, LinkError> {
        let car = Car::new(&settings.line, &settings.car_id)?;
        if let Some(keystore) = &settings.keystore {
            Identity::in_keystore(keystore, &Role::Car(car.clone())).check()?;
        }
        let config = car_config(settings, &car)?;
        let queue = Arc::new(SampleQueue::new(QUEUE_CAPACITY));
        let state = Arc::new(LinkState::default());
        let (done, stopped) = mpsc::channel();
        let sender = Sender {
            car: car.clone(),
            gid: Gid::of_car(&car),
            queue: Arc::clone(&queue),
            state: Arc::clone(&state),
        };
        std::thread::Builder::new()
            .name("fleet-link".into())
            .spawn(move || {
                sender.run(config);
                let _ = done.send(());
            })
            .map_err(LinkError::Thread)?;
        Ok(CarLink {
            car,
            queue,
            state,
            stopped,
        })
    }

    /// The car.
    pub fn car(&self) -> &Car {
        &self.car
    }

    /// Queues one output's CDR; never waits. Returns its sequence number.
    pub fn send(&self, output: Output, payload: Vec<u8>) -> i64 {
        self.queue.push(output, payload)
    }

    /// The link's counts and state now.
    pub fn report(&self) -> LinkReport {
        let s = &self.state;
        LinkReport {
            queue: self.queue.counts(),
            sent: s.sent.load(Ordering::Relaxed),
            put_errors: s.put_errors.load(Ordering::Relaxed),
            session_open: s.session_open.load(Ordering::Relaxed),
            connected: s.connected.load(Ordering::Relaxed),
            failure: s.failure.lock().map_or(None, |f| f.clone()),
        }
    }

    /// Lets the sender put what is queued, undeclare and close the session, waiting at most
    /// `budget`. Returns whether it finished; a sender still waiting for its first router is
    /// left behind (its queue is discarded) and ends with the process.
    pub fn close(&self, budget: Duration) -> bool {
        self.queue.close();
        match self.stopped.recv_timeout(budget) {
            Ok(()) | Err(RecvTimeoutError::Disconnected) => true,
            Err(RecvTimeoutError::Timeout) => {
                self.queue.discard();
                false
            }
        }
    }
}

/// The declared entities; dropping them undeclares them.
struct Declared {
    publishers: Vec<(Output, AdvancedPublisher<'static>)>,
    _alive: LivelinessToken,
}

struct Sender {
    car: Car,
    gid: Gid,
    queue: Arc<SampleQueue>,
    state: Arc<LinkState>,
}

impl Sender {
    fn run(self, config: zenoh::Config) {
        // In client mode this returns once a router answered; Zenoh retries until then.
        let session = match zenoh::open(config).wait() {
            Ok(session) => session,
            Err(e) => return self.fail(format!("cannot open the Zenoh session: {}", reason(&e))),
        };
        self.state.session_open.store(true, Ordering::Relaxed);
        match self.declare(&session) {
            Ok(declared) => {
                self.send_until_closed(&session, &declared);
                drop(declared);
            }
            Err(e) => self.fail(format!("cannot declare the car's keys: {}", reason(&e))),
        }
        let _ = session.close().timeout(CLOSE_BUDGET).wait();
    }

    /// Records the failure and discards samples until the node closes the queue.
    fn fail(&self, why: String) {
        if let Ok(mut failure) = self.state.failure.lock() {
            *failure = Some(why);
        }
        loop {
            match self.queue.pop(POLL) {
                Popped::Closed => return,
                Popped::Empty => {}
                Popped::Sample(_) => self.queue.note_dropped(),
            }
        }
    }

    fn declare(&self, session: &Session) -> zenoh::Result<Declared> {
        let mut publishers = Vec::with_capacity(Output::ALL.len());
        for output in Output::ALL {
            let cache = CacheConfig::default().max_samples(1).replies_config(
                RepliesConfig::default().congestion_control(CongestionControl::Drop),
            );
            let publisher = session
                .declare_publisher(self.car.output_key(output))
                .encoding(Encoding::APPLICATION_CDR)
                .congestion_control(CongestionControl::Drop)
                .cache(cache)
                .sample_miss_detection(MissDetectionConfig::default().heartbeat(HEARTBEAT))
                .publisher_detection()
                .wait()?;
            publishers.push((output, publisher));
        }
        let alive = session
            .liveliness()
            .declare_token(self.car.alive_key())
            .wait()?;
        Ok(Declared {
            publishers,
            _alive: alive,
        })
    }

    fn send_until_closed(&self, session: &Session, declared: &Declared) {
        let mut checked = Instant::now();
        self.check_connected(session);
        loop {
            match self.queue.pop(POLL) {
                Popped::Closed => return,
                Popped::Empty => {}
                Popped::Sample(sample) => {
                    let Some((_, publisher)) = declared
                        .publishers
                        .iter()
                        .find(|(o, _)| *o == sample.output)
                    else {
                        continue;
                    };
                    let attachment = Attachment {
                        sequence_number: sample.sequence_number,
                        source_timestamp_ns: wall_clock_ns(),
                        source_gid: self.gid,
                    };
                    let put = publisher
                        .put(sample.payload)
                        .attachment(attachment.encode())
                        .wait();
                    let counter = if put.is_ok() {
                        &self.state.sent
                    } else {
                        &self.state.put_errors
                    };
                    counter.fetch_add(1, Ordering::Relaxed);
                }
            }
            if checked.elapsed() >= CONNECTED_CHECK {
                checked = Instant::now();
                self.check_connected(session);
            }
        }
    }

    fn check_connected(&self, session: &Session) {
        let info = session.info();
        let connected =
            info.routers_zid().wait().next().is_some() || info.peers_zid().wait().next().is_some();
        self.state.connected.store(connected, Ordering::Relaxed);
    }
}

/// Nanoseconds since the UNIX epoch (0 for a clock set before it).
fn wall_clock_ns() -> i64 {
    let since = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .unwrap_or_default();
    i64::try_from(since.as_nanos()).unwrap_or(i64::MAX)
}
