//! Issue 30, items 1, 3 and 5: bags that are large, highly compressible or partly undecodable
//! but legitimate are read whole, in memory that does not grow with their length.
//!
//! Memory is the peak resident set (`VmHWM`) of the `metro_ride` process, read from
//! `/proc/PID/status` while it runs: a replay or measure of a bag eight times longer must not
//! need more than a fixed margin above the short one's peak. Before the fix both held every IMU
//! message decoded (about 8× the file) and the file itself.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use metro_ride::bag::{read_messages, recover, BagReader, BagWriter, Qos};
use metro_ride::msg::{DiagnosticArray, DiagnosticStatus, Header};
use ros2_client::builtin_interfaces::Time;

const BIN: &str = env!("CARGO_BIN_EXE_metro_ride");

/// Only a hang reaches this.
const TIMEOUT: Duration = Duration::from_secs(120);

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("metro-ride-large-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

/// Runs `args`, returning (exit code, stdout, stderr, peak RSS in KiB). The outputs go to
/// files, not pipes: `measure --json` prints more than a pipe holds.
fn run_measured(args: &[&str]) -> (i32, String, String, u64) {
    let out_dir = scratch(&format!("out-{}", args.first().copied().unwrap_or("cmd")));
    let (out_path, err_path) = (out_dir.join("stdout"), out_dir.join("stderr"));
    let file = |p: &Path| std::fs::File::create(p).expect("output file");
    let mut child = Command::new(BIN)
        .args(args)
        .stdout(Stdio::from(file(&out_path)))
        .stderr(Stdio::from(file(&err_path)))
        .spawn()
        .expect("metro_ride");
    let status_path = format!("/proc/{}/status", child.id());
    let start = Instant::now();
    let mut peak = 0u64;
    let status = loop {
        if let Ok(text) = std::fs::read_to_string(&status_path) {
            if let Some(kib) = vm_hwm_kib(&text) {
                peak = peak.max(kib);
            }
        }
        if let Some(status) = child.try_wait().expect("wait") {
            break status;
        }
        if start.elapsed() > TIMEOUT {
            let _ = child.kill();
            panic!("metro_ride {args:?} hung");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let read = |p: &Path| std::fs::read_to_string(p).unwrap_or_default();
    let result = (
        status.code().unwrap_or(-1),
        read(&out_path),
        read(&err_path),
        peak,
    );
    let _ = std::fs::remove_dir_all(&out_dir);
    result
}

fn vm_hwm_kib(status: &str) -> Option<u64> {
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

fn synth(out: &Path, seconds: u32, rate_hz: u32) {
    let (seconds, rate) = (seconds.to_string(), rate_hz.to_string());
    let (code, _, err, _) = run_measured(&[
        "synth",
        "--speed-kmh",
        "60",
        "--duration",
        &seconds,
        "--rate",
        &rate,
        "--out",
        out.to_str().expect("utf-8 path"),
    ]);
    assert_eq!(code, 0, "synth failed: {err}");
}

/// The bag's `.mcap` file.
fn mcap_of(bag: &Path) -> PathBuf {
    std::fs::read_dir(bag)
        .expect("bag dir")
        .map(|e| e.expect("entry").path())
        .find(|p| p.extension().is_some_and(|x| x == "mcap"))
        .expect("an .mcap file")
}

/// A copy of `bag`'s file without its summary and footer, as a killed recording leaves it.
fn unfinished_copy(bag: &Path, to: &Path) -> PathBuf {
    let bytes = std::fs::read(mcap_of(bag)).expect("mcap");
    let cut = bytes.len() * 99 / 100;
    let path = to.join("unfinished.mcap");
    std::fs::write(&path, &bytes[..cut]).expect("write copy");
    path
}

/// Peak RSS of `replay` and `measure` on a short and an eight times longer bag (and on an
/// unfinished copy of the long one): the long ones stay within a fixed margin of the short.
#[test]
fn replay_and_measure_stream_a_long_bag() {
    let dir = scratch("stream");
    let (short, long) = (dir.join("short"), dir.join("long"));
    // 2 kHz: 0.2 M and 1.6 M IMU samples (about 10 and 80 MB of bag).
    synth(&short, 100, 2000);
    synth(&long, 800, 2000);
    let long_unfinished = unfinished_copy(&long, &dir);
    let path = |p: &Path| p.to_str().expect("utf-8 path").to_string();
    let replay = |bag: &str| run_measured(&["replay", bag]);
    let measure = |bag: &str| run_measured(&["measure", bag, "--json"]);

    let (c0, _, e0, replay_short) = replay(&path(&short));
    let (c1, out1, e1, replay_long) = replay(&path(&long));
    assert_eq!((c0, c1), (0, 0), "replay failed: {e0}{e1}");
    assert!(
        out1.contains("1600000 IMU"),
        "every IMU message replayed: {out1}"
    );
    let (c2, _, e2, measure_short) = measure(&path(&short));
    let (c3, _, e3, measure_long) = measure(&path(&long));
    let (c4, _, e4, measure_unfinished) = measure(&path(&long_unfinished));
    assert_eq!((c2, c3, c4), (0, 0, 0), "measure failed: {e2}{e3}{e4}");
    assert!(
        e4.contains("damaged"),
        "the unfinished copy is said to be: {e4}"
    );

    // The long bag's decoded IMU messages alone would be ~1.4 M × 300 B = 420 MB more.
    let margin_kib = 64 << 10;
    for (what, short, long) in [
        ("replay", replay_short, replay_long),
        ("measure", measure_short, measure_long),
        ("measure (unfinished)", measure_short, measure_unfinished),
    ] {
        assert!(short > 0 && long > 0, "{what}: no VmHWM read");
        assert!(
            long < short + margin_kib,
            "{what}: peak RSS {long} KiB for 8× the bag against {short} KiB"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

fn diagnostics_with_text(bytes: usize) -> DiagnosticArray {
    DiagnosticArray {
        header: Header {
            stamp: Time::from_nanos(0),
            frame_id: String::new(),
        },
        status: vec![DiagnosticStatus {
            level: DiagnosticStatus::OK,
            name: "large".into(),
            message: "x".repeat(bytes),
            hardware_id: String::new(),
            values: Vec::new(),
        }],
    }
}

/// A bag of small, one 16 MiB highly compressible (zstd: tens of thousands to one), and small
/// messages again.
fn compressible_bag(dir: &Path) -> PathBuf {
    let bag = dir.join("compressible");
    let mut w = BagWriter::create(&bag).expect("create");
    let topic = w
        .add_topic::<DiagnosticArray>("/diagnostics", Qos::rmw_default())
        .expect("topic");
    for (i, size) in [10usize, 16 << 20, 10, 10].iter().enumerate() {
        let t = (i as u64 + 1) * 1_000_000_000;
        w.write(topic, t, t, &diagnostics_with_text(*size))
            .expect("write");
        w.flush().expect("flush");
    }
    w.finish().expect("finish").mcap_path
}

#[test]
fn a_highly_compressed_chunk_is_read_whole() {
    let dir = scratch("compressible");
    let mcap = compressible_bag(&dir);
    let file_len = std::fs::metadata(&mcap).expect("mcap").len();
    assert!(
        file_len < 1 << 20,
        "the 16 MiB message compresses: {file_len} bytes"
    );
    let sizes: Vec<usize> = read_messages(&mcap)
        .map(|m| m.expect("every message, no damage").data.len())
        .collect();
    assert_eq!(sizes.len(), 4, "{sizes:?}");
    assert!(sizes[1] > 16 << 20, "{sizes:?}");

    // The same file cut before its summary (a killed recording) is scanned: still all four,
    // and `bag recover` keeps all four.
    let bytes = std::fs::read(&mcap).expect("read");
    let reader = BagReader::from_bytes("cut", bytes[..bytes.len() - 200].to_vec()).expect("open");
    let ok = reader.into_messages().filter(Result::is_ok).count();
    assert_eq!(ok, 4, "the scan reads every complete chunk");
    let cut = dir.join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() - 200]).expect("write cut");
    let recovered = dir.join("recovered");
    let r = recover(&cut, &recovered).expect("recover");
    assert_eq!(r.messages, 4, "recover keeps everything: {r:?}");
    let _ = std::fs::remove_dir_all(&dir);
}
