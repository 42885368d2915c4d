//! The control centre at fleet scale: N simulated cars (in-process Zenoh client sessions)
//! publish `RideComfort` at 1 Hz and at 10 Hz into one `metro_ride fleet` process; this
//! measures the centre's CPU share (from `/proc/<pid>/stat`), its resident memory, and the
//! latency from a car's publication (its attachment timestamp) to the first summary that
//! reflects it (p50, p99, max).
//!
//! Run: `cargo bench --bench fleet_scale` (it re-runs itself through
//! `tests/interop/peers/netns.sh`, a lo-only namespace, unless already in one). Environment:
//! `FLEET_BENCH_CARS` (default 400), `FLEET_BENCH_SECONDS` (measured seconds per rate,
//! default 30), `FLEET_BENCH_TLS=1` (a keystore from make_keystore.sh for the cars: the centre
//! with `--keystore`, each car with its own certificate, mutual TLS and the roster's access
//! control). The figures go into docs/fleet.md.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::Arc;
use std::time::{Duration, Instant};

use metro_ride::fleet::attachment::{Attachment, Gid};
use metro_ride::fleet::keys::{Car, Output, SUMMARY};
use metro_ride::fleet::tls::{Identity, Role};
use metro_ride::fleet::view::now_ns;
use metro_ride::msg::{from_cdr, to_cdr, FleetSummary, RideComfort};
use zenoh::Session;

#[path = "../tests/common/lo_only.rs"]
mod lo_only;
use lo_only::only_lo;
#[path = "../tests/common/zenoh_client.rs"]
mod zenoh_client;
use zenoh_client::{client, tls_client};

const INSIDE: &str = "METRO_RIDE_FLEET_BENCH_IN_NETNS";
const WARM_UP: Duration = Duration::from_secs(5);

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn env_or(name: &str, default: u64) -> u64 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn main() {
    if !only_lo() {
        assert!(
            std::env::var_os(INSIDE).is_none(),
            "netns.sh gave a namespace with more than lo"
        );
        let status = Command::new(root().join("tests/interop/peers/netns.sh"))
            .arg(std::env::current_exe().expect("bench binary"))
            .env(INSIDE, "1")
            .status()
            .expect("netns.sh runs");
        std::process::exit(status.code().unwrap_or(1));
    }
    let cars = env_or("FLEET_BENCH_CARS", 400) as usize;
    let seconds = env_or("FLEET_BENCH_SECONDS", 30);
    let keystore = (env_or("FLEET_BENCH_TLS", 0) == 1).then(|| make_keystore(cars));
    let runtime = tokio::runtime::Runtime::new().expect("runtime");
    for rate_hz in [1.0, 10.0] {
        let measured = Duration::from_secs(seconds);
        let figures = runtime.block_on(run(cars, rate_hz, measured, keystore.as_deref()));
        println!("{figures}");
    }
    if let Some(ks) = keystore {
        let _ = std::fs::remove_dir_all(ks);
    }
}

fn bench_car(i: usize) -> Car {
    Car::new("bench", &format!("car{i:03}")).expect("valid names")
}

/// A keystore whose roster is the bench's cars.
fn make_keystore(cars: usize) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("metro_ride_fleet_bench_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let names: Vec<String> = (0..cars).map(|i| bench_car(i).to_string()).collect();
    let status = Command::new("sh")
        .arg(root().join("launch_scripts/make_keystore.sh"))
        .arg(&dir)
        .env("METRO_RIDE_FLEET_CARS", names.join(" "))
        .stdout(Stdio::null())
        .status()
        .expect("make_keystore.sh runs");
    assert!(status.success(), "make_keystore.sh: {status}");
    dir
}

struct Figures {
    cars: usize,
    rate_hz: f64,
    cpu_share: f64,
    rss_kib: u64,
    samples: u64,
    latencies_ms: Vec<f64>,
    tls: bool,
}

impl std::fmt::Display for Figures {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let transport = if self.tls { "mutual TLS + ACL" } else { "TCP" };
        let q = |p: f64| {
            let i = ((self.latencies_ms.len() as f64 - 1.0) * p).round() as usize;
            self.latencies_ms.get(i).copied().unwrap_or(f64::NAN)
        };
        write!(
            f,
            "fleet_scale ({transport}): {} cars at {} Hz: centre CPU {:.1} % of one core, RSS {:.1} MiB, \
             {} samples, publication-to-summary latency p50 {:.1} ms, p99 {:.1} ms, max {:.1} ms ({} measured)",
            self.cars,
            self.rate_hz,
            100.0 * self.cpu_share,
            self.rss_kib as f64 / 1024.0,
            self.samples,
            q(0.5),
            q(0.99),
            self.latencies_ms.last().copied().unwrap_or(f64::NAN),
            self.latencies_ms.len()
        )
    }
}

fn start_centre(port: u16, keystore: Option<&Path>) -> Child {
    let exe = root().join("target/release/metro_ride");
    let mut command = Command::new(exe);
    match keystore {
        None => command.args(["fleet", "--listen", &format!("tcp/127.0.0.1:{port}")]),
        Some(ks) => command
            .args([
                "fleet",
                "--listen",
                &format!("tls/127.0.0.1:{port}"),
                "--keystore",
            ])
            .arg(ks),
    };
    command
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("target/release/metro_ride (build it first: cargo build --release)")
}

/// utime + stime of `pid`, in clock ticks.
fn cpu_ticks(pid: u32) -> u64 {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).expect("/proc/<pid>/stat");
    let after_name = stat.rsplit_once(')').map(|(_, rest)| rest).unwrap_or("");
    let fields: Vec<&str> = after_name.split_whitespace().collect();
    // Fields 14 and 15 of stat(5), counted from the state (field 3) here.
    fields[11].parse::<u64>().unwrap_or(0) + fields[12].parse::<u64>().unwrap_or(0)
}

fn rss_kib(pid: u32) -> u64 {
    let status =
        std::fs::read_to_string(format!("/proc/{pid}/status")).expect("/proc/<pid>/status");
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.split_whitespace().next())
        .and_then(|v| v.parse().ok())
        .unwrap_or(0)
}

/// Linux's USER_HZ on every architecture it runs on.
const TICKS_PER_S: f64 = 100.0;

/// A session as `role` (plain TCP without a keystore).
async fn session(port: u16, keystore: Option<&Path>, role: &Role) -> Session {
    match keystore {
        None => client(port).await,
        Some(ks) => tls_client(port, &Identity::in_keystore(ks, role)).await,
    }
}

async fn run(cars: usize, rate_hz: f64, measured: Duration, keystore: Option<&Path>) -> Figures {
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .expect("port")
        .port();
    let mut centre = start_centre(port, keystore);
    tokio::time::sleep(Duration::from_millis(500)).await;
    let watcher = session(port, keystore, &Role::Console).await;
    let summaries = watcher
        .declare_subscriber(SUMMARY)
        .await
        .expect("summary subscriber");
    let period = Duration::from_secs_f64(1.0 / rate_hz);
    let stop = Arc::new(std::sync::atomic::AtomicBool::new(false));
    let mut tasks = Vec::new();
    for i in 0..cars {
        let car = bench_car(i);
        let session = session(port, keystore, &Role::Car(car.clone())).await;
        let stop = stop.clone();
        // Phases spread over the period, as independent cars would be.
        let phase = period.mul_f64(i as f64 / cars as f64);
        tasks.push(tokio::spawn(async move {
            publish(session, car, period, phase, stop).await
        }));
    }
    let pid = centre.id();
    let started = Instant::now();
    let mut latencies = Vec::new();
    let mut last_seen: Vec<i64> = vec![0; cars];
    let mut window: Option<(Instant, u64)> = None;
    while started.elapsed() < WARM_UP + measured {
        let Ok(Ok(sample)) =
            tokio::time::timeout(Duration::from_secs(2), summaries.recv_async()).await
        else {
            continue;
        };
        let arrived = now_ns();
        if window.is_none() && started.elapsed() >= WARM_UP {
            window = Some((Instant::now(), cpu_ticks(pid)));
        }
        let Ok(summary) = from_cdr::<FleetSummary>(&sample.payload().to_bytes()) else {
            continue;
        };
        for car in &summary.cars {
            let Some(index) = car
                .car_id
                .strip_prefix("car")
                .and_then(|n| n.parse::<usize>().ok())
            else {
                continue;
            };
            let stamp = car.last_source_stamp.to_nanos();
            if index < cars && stamp > last_seen[index] {
                last_seen[index] = stamp;
                if window.is_some() {
                    latencies.push((arrived - stamp) as f64 / 1e6);
                }
            }
        }
    }
    let (window_start, ticks_start) = window.expect("the run outlasted its warm-up");
    let cpu_share =
        (cpu_ticks(pid) - ticks_start) as f64 / TICKS_PER_S / window_start.elapsed().as_secs_f64();
    let rss = rss_kib(pid);
    stop.store(true, std::sync::atomic::Ordering::Relaxed);
    let mut samples = 0;
    for task in tasks {
        samples += task.await.unwrap_or(0);
    }
    let _ = centre.kill();
    let _ = centre.wait();
    latencies.sort_by(f64::total_cmp);
    Figures {
        cars,
        rate_hz,
        cpu_share,
        rss_kib: rss,
        samples,
        latencies_ms: latencies,
        tls: keystore.is_some(),
    }
}

async fn publish(
    session: Session,
    car: Car,
    period: Duration,
    phase: Duration,
    stop: Arc<std::sync::atomic::AtomicBool>,
) -> u64 {
    let _token = session
        .liveliness()
        .declare_token(car.alive_key())
        .await
        .expect("token");
    let publisher = session
        .declare_publisher(car.output_key(Output::Comfort))
        .await
        .expect("publisher");
    let gid = Gid::of_car(&car);
    tokio::time::sleep(phase).await;
    let mut ticks = tokio::time::interval(period);
    let mut sequence = 0;
    while !stop.load(std::sync::atomic::Ordering::Relaxed) {
        ticks.tick().await;
        sequence += 1;
        let comfort = RideComfort {
            governing_weighted_rms: 0.3 + 0.001 * (sequence % 100) as f64,
            comfort_class: 0,
            comfort_label: "not uncomfortable".into(),
            speed: 15.0,
            load_fraction: 0.5,
            ..Default::default()
        };
        let cdr = to_cdr(&comfort).expect("serialises");
        let attachment = Attachment {
            sequence_number: sequence,
            source_timestamp_ns: now_ns(),
            source_gid: gid,
        };
        if publisher
            .put(cdr)
            .attachment(attachment.encode())
            .await
            .is_err()
        {
            break;
        }
    }
    let _ = session.close().await;
    sequence as u64
}
