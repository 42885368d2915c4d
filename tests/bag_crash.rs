//! Crash safety with a real recording process: `examples/write_test_bag.rs --live` records
//! `/train/speed` (values 0, 1, 2, ...) at 100 Hz; after `kill -9` our reader gets every
//! message up to the last flush the process announced, and after SIGTERM the bag is finished.

use std::io::{BufRead, BufReader};
use std::path::PathBuf;
use std::process::{Child, ChildStdout, Command, Stdio};
use std::time::Duration;

use metro_ride::bag::{read_float64_topics, BagReader};

/// The example executable, next to this test's directory (`cargo test` builds examples); built
/// here if a filtered `cargo test --test bag_crash` did not.
fn example() -> PathBuf {
    let exe = std::env::current_exe().expect("test executable");
    let profile_dir = exe
        .parent()
        .and_then(|deps| deps.parent())
        .expect("target/<profile>");
    let path = profile_dir.join("examples").join("write_test_bag");
    if !path.exists() {
        let release = profile_dir.ends_with("release");
        let mut build = Command::new(env!("CARGO"));
        build.args(["build", "--example", "write_test_bag"]);
        if release {
            build.arg("--release");
        }
        assert!(
            build.status().expect("cargo").success(),
            "building the example failed"
        );
    }
    path
}

struct Live {
    child: Child,
    lines: std::io::Lines<BufReader<ChildStdout>>,
}

impl Live {
    fn start(dir: &std::path::Path) -> Live {
        let mut child = Command::new(example())
            .arg("--live")
            .arg(dir)
            .stdout(Stdio::piped())
            .spawn()
            .expect("start the recorder");
        let stdout = child.stdout.take().expect("stdout");
        let mut live = Live {
            child,
            lines: BufReader::new(stdout).lines(),
        };
        assert_eq!(live.line(), "ready");
        live
    }

    fn line(&mut self) -> String {
        self.lines.next().expect("a line").expect("utf-8")
    }

    /// Waits for `n` flush announcements; returns the last flushed count.
    fn flushes(&mut self, n: usize) -> usize {
        let mut flushed = 0;
        for _ in 0..n {
            let line = self.line();
            let count = line.strip_prefix("flushed ").expect("a flush line");
            flushed = count.parse().expect("a count");
        }
        flushed
    }
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("metro_ride_crash_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

#[test]
fn kill_9_keeps_every_message_up_to_the_last_flush() {
    let dir = scratch("kill9");
    let mut live = Live::start(&dir);
    let flushed = live.flushes(2);
    std::thread::sleep(Duration::from_millis(400));
    live.child.kill().expect("SIGKILL");
    live.child.wait().expect("reaped");

    assert!(!BagReader::open(&dir).expect("opens").is_indexed());
    let log = read_float64_topics(&dir, &["/train/speed"]).expect("readable after kill -9");
    assert!(
        log.samples.len() >= flushed && flushed > 0,
        "{} < {flushed}",
        log.samples.len()
    );
    let values: Vec<f64> = log.samples.iter().map(|s| s.value).collect();
    let want: Vec<f64> = (0..values.len()).map(|i| i as f64).collect();
    assert_eq!(values, want, "a gap-free prefix of what was recorded");
    let warning = log.damage_warning().expect("the cut is reported");
    assert!(warning.contains("not finished"), "{warning}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn sigterm_finishes_the_bag() {
    let dir = scratch("sigterm");
    let mut live = Live::start(&dir);
    live.flushes(1);
    let pid = live.child.id().to_string();
    let sent = Command::new("kill")
        .args(["-TERM", &pid])
        .status()
        .expect("kill");
    assert!(sent.success());
    let last = loop {
        let line = live.line();
        if let Some(n) = line.strip_prefix("finished ") {
            break n.parse::<usize>().expect("count");
        }
    };
    assert!(live.child.wait().expect("exit").success());

    assert!(
        BagReader::open(&dir).expect("opens").is_indexed(),
        "summary and footer written"
    );
    let log = read_float64_topics(&dir, &["/train/speed"]).expect("finished bag");
    assert!(log.damage.is_none());
    assert_eq!(log.samples.len(), last);
    let _ = std::fs::remove_dir_all(&dir);
}

/// A fuzzer-found file (`fuzz/`, target `bag_reader`): an uncompressed chunk with CRC 0 (not
/// checked) whose inner record claims more bytes than the chunk holds. The `mcap` reader would
/// subtract past zero; the bag reader must stop at that chunk with a damage naming why.
#[test]
fn a_record_running_past_its_chunk_is_damage_not_an_overflow() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/fuzz/bag_reader_chunk_record_overrun.mcap");
    let bytes = std::fs::read(&path).expect("fixture");
    let why = match BagReader::from_bytes("overrun.mcap", bytes) {
        Err(e) => e.to_string(),
        Ok(reader) => reader
            .into_messages()
            .find_map(|m| m.err())
            .map(|e| e.to_string())
            .unwrap_or_default(),
    };
    assert!(why.contains("runs past the chunk's end"), "{why:?}");
}
