//! Issue 30, item 5: the smaller ones. One undecodable IMU message is dropped and counted, as
//! the node drops it, not a reason to refuse the bag; `measure` checks its topics; each
//! refusal blames the argument that is wrong, with a number as short as it reads.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use metro_ride::bag::{read_messages, BagReader, BagWriter};

const BIN: &str = env!("CARGO_BIN_EXE_metro_ride");

fn scratch(name: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("metro-ride-refusals-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

fn cli(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(BIN).args(args).output().expect("metro_ride");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn synth(out: &Path, seconds: &str) {
    let (code, _, err) = cli(&[
        "synth",
        "--speed-kmh",
        "60",
        "--duration",
        seconds,
        "--rate",
        "200",
        "--out",
        out.to_str().expect("utf-8"),
    ]);
    assert_eq!(code, 0, "synth: {err}");
}

/// The longest run of digits in `text` (a value printed with 300 digits shows here).
fn longest_digit_run(text: &str) -> usize {
    text.split(|c: char| !c.is_ascii_digit())
        .map(str::len)
        .max()
        .unwrap_or(0)
}

/// `bag` copied with the IMU message at position `which` (of that topic) cut to 20 bytes.
fn with_one_truncated_imu(bag: &Path, out: &Path, which: usize) {
    let reader = BagReader::open(bag).expect("open");
    let mut w = BagWriter::create(out).expect("create");
    let mut topics = HashMap::new();
    for channel in reader.channels() {
        topics.insert(channel.id, w.add_recorded_topic(&channel).expect("topic"));
    }
    let mut imu_seen = 0;
    for m in read_messages(bag) {
        let m = m.expect("message");
        let mut data = m.data.clone();
        if m.topic() == "/ride/measured/imu" {
            if imu_seen == which {
                data.truncate(20);
            }
            imu_seen += 1;
        }
        w.write_raw(
            topics[&m.channel.id],
            m.log_time_ns,
            m.publish_time_ns,
            &data,
        )
        .expect("write");
    }
    w.finish().expect("finish");
}

#[test]
fn one_truncated_imu_message_is_dropped_and_counted() {
    let dir = scratch("truncated");
    let (good, bad) = (dir.join("good"), dir.join("bad"));
    synth(&good, "30");
    with_one_truncated_imu(&good, &bad, 1000);
    let bad = bad.to_str().expect("utf-8");
    let (code, out, err) = cli(&["measure", bad]);
    assert_eq!(code, 0, "measure keeps the bag: {err}");
    assert!(
        err.contains("dropped 1 undecodable input messages (/ride/measured/imu 1)"),
        "and says what it dropped: {err}"
    );
    assert!(
        out.contains("from 5999 IMU messages"),
        "the other 5999 measured: {out}"
    );
    let (code, out, err) = cli(&["replay", bad]);
    assert_eq!(code, 0, "replay keeps the bag: {err}");
    assert!(err.contains("dropped 1 undecodable"), "{err}");
    assert!(
        out.contains("replayed 6299 input messages (150 speed, 150 load, 6000 IMU)"),
        "the 6300 counted at open, less the one dropped: {out}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn measure_checks_its_topics() {
    let dir = scratch("topics");
    let bag = dir.join("bag");
    synth(&bag, "5");
    let bag = bag.to_str().expect("utf-8");
    let (code, _, err) = cli(&["measure", bag, "--speed-topic", "/train/load"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("/train/load is given twice"), "{err}");
    let (code, _, err) = cli(&[
        "measure",
        bag,
        "--imu-topic",
        "/train/speed",
        "--speed-topic",
        "/x",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("/train/speed") && err.contains("sensor_msgs/msg/Imu"),
        "the IMU topic's type is checked: {err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn synth_blames_the_argument_that_is_wrong() {
    let dir = scratch("synth");
    let out = dir.join("bag");
    let out = out.to_str().expect("utf-8");
    let (code, _, err) = cli(&[
        "synth",
        "--speed-kmh",
        "60",
        "--duration",
        "10",
        "--rate",
        "0",
        "--out",
        out,
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("--rate = 0") && !err.contains("--input-rate"),
        "{err}"
    );
    let (code, _, err) = cli(&[
        "synth",
        "--speed-kmh",
        "60",
        "--duration",
        "1e-300",
        "--out",
        out,
    ]);
    assert_eq!(code, 2, "an empty record is refused: {err}");
    assert!(err.contains("[2, 10000000] samples"), "{err}");
    assert!(!Path::new(out).exists(), "and no bag is written");
    let (code, _, err) = cli(&[
        "synth",
        "--speed-kmh",
        "60",
        "--duration",
        "10",
        "--input-rate=-1e-300",
        "--out",
        out,
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--input-rate = -1e-300"), "{err}");
    assert!(longest_digit_run(&err) < 20, "numbers print short: {err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn numbers_in_refusals_print_short() {
    let (code, _, err) = cli(&["frf", "--from", "1", "--to", "2", "--step", "1e-300"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("1e-300"), "{err}");
    assert!(longest_digit_run(&err) < 20, "{err}");
}

#[test]
fn meter_csv_without_a_header_is_refused() {
    let dir = scratch("csv");
    let csv = dir.join("samples.csv");
    std::fs::write(&csv, "0,9.81,0,0\n0.005,9.81,0,0\n").expect("write");
    let (code, _, err) = cli(&["meter-csv", csv.to_str().expect("utf-8")]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("line 1 is a sample, not the header"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}
