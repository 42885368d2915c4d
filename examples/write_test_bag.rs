//! Writes test bags with `metro_ride::bag::BagWriter`, for the Python reader test
//! (`tests/interop/test_bag_readers.py`) and the crash tests (`tests/bag_crash.rs`).
//!
//! * `write_test_bag OUT_DIR [--json PATH]`: records the fixture of `tests/common/bag_fixture.rs`
//!   (every message type the node records, several chunks) into the new bag directory
//!   `OUT_DIR` and writes every message's topic, type, times and field values to the JSON
//!   sidecar `PATH` (default `OUT_DIR.json`).
//! * `write_test_bag --live OUT_DIR`: records `/train/speed` (`Float64`, the values 0, 1, 2, ...)
//!   at 100 Hz until SIGINT or SIGTERM, then finishes the bag. It prints `ready` once the bag
//!   exists, `flushed N` whenever the first N messages are synced to disk, and `finished N`
//!   at the end, so a test can `kill -9` it and know what must survive.
//!
//! Run: `CARGO_TARGET_DIR=/work/main/target cargo run --release --example write_test_bag -- OUT_DIR`.

#[path = "../tests/common/bag_fixture.rs"]
mod bag_fixture;

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use metro_ride::bag::{BagWriter, Qos};
use metro_ride::msg::Float64;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.as_slice() {
        [flag, dir] if flag == "--live" => live(Path::new(dir)),
        [dir] => fixture(Path::new(dir), &PathBuf::from(format!("{dir}.json"))),
        [dir, flag, json] if flag == "--json" => fixture(Path::new(dir), Path::new(json)),
        _ => Err(
            "usage: write_test_bag OUT_DIR [--json PATH] | write_test_bag --live OUT_DIR".into(),
        ),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("write_test_bag: {e}");
            ExitCode::FAILURE
        }
    }
}

fn fixture(dir: &Path, json: &Path) -> Result<(), String> {
    let samples = bag_fixture::samples();
    let bag = bag_fixture::record(dir, &samples).map_err(|e| e.to_string())?;
    let summary = bag.finish().map_err(|e| e.to_string())?;
    let text =
        serde_json::to_string_pretty(&bag_fixture::sidecar(&samples)).map_err(|e| e.to_string())?;
    std::fs::write(json, text).map_err(|e| format!("cannot write {}: {e}", json.display()))?;
    println!(
        "wrote {} messages to {} and {}",
        summary.counts.values().sum::<u64>(),
        summary.mcap_path.display(),
        json.display()
    );
    Ok(())
}

fn live(dir: &Path) -> Result<(), String> {
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .map_err(|e| e.to_string())?;
    runtime.block_on(record_until_signal(dir))
}

async fn record_until_signal(dir: &Path) -> Result<(), String> {
    use tokio::signal::unix::{signal, SignalKind};
    let mut term = signal(SignalKind::terminate()).map_err(|e| e.to_string())?;
    let mut int = signal(SignalKind::interrupt()).map_err(|e| e.to_string())?;
    let mut bag = BagWriter::create(dir).map_err(|e| e.to_string())?;
    let speed = bag
        .add_topic::<Float64>("/train/speed", Qos::rmw_default())
        .map_err(|e| e.to_string())?;
    say("ready");
    let mut tick = tokio::time::interval(Duration::from_millis(10));
    let (mut n, mut reported) = (0u64, 0u64);
    loop {
        tokio::select! {
            _ = term.recv() => break,
            _ = int.recv() => break,
            _ = tick.tick() => {
                let now = now_ns();
                bag.write(speed, now, now, &Float64 { data: n as f64 }).map_err(|e| e.to_string())?;
                n += 1;
                bag.flush_if_due(Instant::now()).map_err(|e| e.to_string())?;
                if bag.flushed_messages() != reported {
                    reported = bag.flushed_messages();
                    say(&format!("flushed {reported}"));
                }
            }
        }
    }
    bag.finish().map_err(|e| e.to_string())?;
    say(&format!("finished {n}"));
    Ok(())
}

fn say(line: &str) {
    let mut out = std::io::stdout().lock();
    let _ = writeln!(out, "{line}");
    let _ = out.flush();
}

fn now_ns() -> u64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos() as u64)
}
