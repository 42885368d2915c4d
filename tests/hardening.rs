//! The examples of issue 23 (an adversarial probe), each a test: numbers that allocate or
//! overflow, unbounded reads, replay gaps, clocks, and the smaller ones. Processes run with a
//! generous timeout that turns a hang into a failure and under a 2 GiB address-space limit;
//! every `metro_ride_node` runs through `tests/interop/peers/netns.sh` (a private network
//! namespace holding only `lo`), and the refusals tested here stop it before any DDS traffic.

use std::collections::BTreeMap;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use metro_ride::bag::{read_messages, BagWriter, Qos};
use metro_ride::engine::input::InputKind;
use metro_ride::engine::logging::NodeLog;
use metro_ride::engine::outputs::{Fanout, Message, OutputError, Outputs, Record};
use metro_ride::engine::Engine;
use metro_ride::evaluate::{Evaluator, OperatingPoint};
use metro_ride::msg::{Clock, DiagnosticArray, Float64, RideComfort, RideExposure};
use metro_ride::node_config::settings::NodeSettings;
use metro_ride::params::{Config, DEFAULT_CONFIG_YAML};
use metro_ride::replay::{read_inputs, replay, replay_to_bag, write_outputs, Pace};
use ros2_client::builtin_interfaces::Time;
use ros2_client::ParameterValue;

/// Longer than any of these runs takes; only a hang reaches it.
const TIMEOUT: Duration = Duration::from_secs(60);

/// The address-space limit every process of these tests runs under (KiB, `ulimit -v`): 2 GiB,
/// the budget issue 23 states for a bad input.
const ADDRESS_SPACE_KIB: u64 = 2 << 20;

/// `program ARGS` under [`ADDRESS_SPACE_KIB`], through the shell's `ulimit -v`.
fn limited(program: impl AsRef<std::ffi::OsStr>) -> Command {
    let mut c = Command::new("sh");
    c.args([
        "-c",
        &format!(r#"ulimit -v {ADDRESS_SPACE_KIB} && exec "$0" "$@""#),
    ])
    .arg(program);
    c
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn tmp(name: &str) -> PathBuf {
    let p = std::env::temp_dir().join(format!(
        "metro_ride_hardening_{}_{name}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&p);
    let _ = std::fs::remove_file(&p);
    p
}

/// Exit code, stdout and stderr of `cmd`, killed (and the test failed) after [`TIMEOUT`].
fn run(mut cmd: Command) -> (Option<i32>, String, String) {
    let mut child = cmd
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn");
    let mut out = child.stdout.take().expect("stdout");
    let mut err = child.stderr.take().expect("stderr");
    let out_reader = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = out.read_to_string(&mut s);
        s
    });
    let err_reader = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = err.read_to_string(&mut s);
        s
    });
    let deadline = Instant::now() + TIMEOUT;
    let status = loop {
        if let Some(status) = child.try_wait().expect("wait") {
            break status;
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{cmd:?} did not end within {TIMEOUT:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let stdout = out_reader.join().unwrap_or_default();
    let stderr = err_reader.join().unwrap_or_default();
    (status.code(), stdout, stderr)
}

fn cli(args: &[&str]) -> (Option<i32>, String, String) {
    let mut c = limited(env!("CARGO_BIN_EXE_metro_ride"));
    c.args(args);
    run(c)
}

/// `metro_ride_node ARGS` inside the lo-only namespace.
fn node(args: &[&str]) -> (Option<i32>, String, String) {
    let mut c = limited(root().join("tests/interop/peers/netns.sh"));
    c.arg(env!("CARGO_BIN_EXE_metro_ride_node")).args(args);
    run(c)
}

/// A clean refusal: exit 2, one line on stderr naming `needle`, no panic.
fn assert_refused((code, _out, err): &(Option<i32>, String, String), needle: &str) {
    assert_eq!(*code, Some(2), "stderr: {err}");
    assert!(!err.contains("panicked"), "{err}");
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "one line expected: {err}");
    assert!(lines[0].contains(needle), "`{needle}` not in: {err}");
    assert!(lines[0].len() < 600, "line of {} bytes", lines[0].len());
}

/// The MR-73 configuration with one line replaced.
fn config_with(from: &str, to: &str) -> String {
    assert!(DEFAULT_CONFIG_YAML.contains(from), "{from}");
    DEFAULT_CONFIG_YAML.replacen(from, to, 1)
}

fn write_config(name: &str, text: &str) -> PathBuf {
    let p = tmp(name).with_extension("yaml");
    std::fs::write(&p, text).expect("write config");
    p
}

fn config_error(from: &str, to: &str) -> String {
    match Config::from_yaml_str(&config_with(from, to)) {
        Ok(_) => panic!("{to} accepted"),
        Err(e) => e.to_string(),
    }
}

// ------------------------------------------------------------ class 3: numbers

#[test]
fn analysis_values_that_would_allocate_are_refused_with_their_range() {
    let e = config_error("band_high_hz: 20.0", "band_high_hz: 1e300");
    assert_eq!(
        e,
        "analysis.band_high_hz = 1e300: must be within [0.01, 200] Hz"
    );
    let e = config_error("max_step_hz: 0.02 ", "max_step_hz: 1e-9 ");
    assert!(
        e.starts_with("analysis.max_step_hz = 1e-9: must be within [0.0001, 1] Hz"),
        "{e}"
    );
    let e = config_error("resolution: 0.25 ", "resolution: 1e-6 ");
    assert!(
        e.starts_with("analysis.resolution = 1e-6: must be within"),
        "{e}"
    );
    // Each value in range, together over the grid budget.
    let text = config_with("band_high_hz: 20.0", "band_high_hz: 200.0").replacen(
        "max_step_hz: 0.02 ",
        "max_step_hz: 0.0001 ",
        1,
    );
    let e = Config::from_yaml_str(&text)
        .expect_err("over budget")
        .to_string();
    assert!(e.contains("grid of at most 200000 points"), "{e}");
    // The CLI says the same, in one line.
    let p = write_config(
        "band",
        &config_with("band_high_hz: 20.0", "band_high_hz: 1e300"),
    );
    let r = cli(&["modes", "--config", p.to_str().expect("utf-8")]);
    assert_refused(
        &r,
        "analysis.band_high_hz = 1e300: must be within [0.01, 200] Hz",
    );
    let _ = std::fs::remove_file(p);
}

#[test]
fn absurd_physics_is_refused_with_a_range() {
    let e = config_error("s0_m3: 1.0e-6", "s0_m3: 1e300");
    assert_eq!(e, "track.s0_m3 = 1e300: must be within (0, 0.1] m^3");
    let e = config_error("mass_kg: 1685.0", "mass_kg: 1e12");
    assert_eq!(
        e,
        "vehicle.axle.mass_kg = 1e12: must be within [10, 20000] kg"
    );
    let e = config_error("  x_m: 5.38 ", "  x_m: 1e308 ");
    assert!(
        e.starts_with("operator_point.x_m = 1e308: must be within [-12, 12] m"),
        "{e}"
    );
}

#[test]
fn the_node_and_the_cli_refuse_the_same_config() {
    let text = config_with("eccentricity_m: [0.000255,", "eccentricity_m: [1e300,");
    let p = write_config("ecc", &text);
    let path = p.to_str().expect("utf-8");
    let needle = "wheels.eccentricity_m[0] = 1e300: must be within [0, 0.05] m";
    assert_refused(
        &cli(&["rms", "--speed-kmh", "60", "--config", path]),
        needle,
    );
    let param = format!("config_path:={path}");
    assert_refused(&node(&["--ros-args", "-p", &param]), needle);
    let _ = std::fs::remove_file(p);
}

#[test]
fn node_time_parameters_that_would_overflow_are_refused() {
    for (arg, needle) in [
        (
            "stale_timeout_s:=1e308",
            "parameter `stale_timeout_s` = 1e308: must be within [0.01, 3600] s",
        ),
        (
            "evaluation_rate_hz:=1e-300",
            "parameter `evaluation_rate_hz` = 1e-300: must be within [0.01, 1000] Hz",
        ),
        (
            "evaluation_rate_hz:=1e-19",
            "parameter `evaluation_rate_hz` = 1e-19: must be within",
        ),
        (
            "demo_duration_s:=1e308",
            "parameter `demo_duration_s` = 1e308: must be within [0, 604800] s",
        ),
        (
            "demo_duration_s:=1e-300",
            "must be 0 (real time) or at least 0.1 s",
        ),
        (
            "demo_rate_hz:=1e-300",
            "parameter `demo_rate_hz` = 1e-300: must be within [0.1, 1000] Hz",
        ),
        (
            "exposure_max_interval_s:=0.5",
            "must be at least two evaluation periods",
        ),
    ] {
        // Without --demo too: every parameter is checked at start-up.
        assert_refused(&node(&["--ros-args", "-p", arg]), needle);
    }
    let r = node(&["--demo", "--ros-args", "-p", "demo_rate_hz:=1e-300"]);
    assert_refused(&r, "demo_rate_hz");
}

#[test]
fn frf_points_off_the_car_floor_are_refused() {
    let r = cli(&["frf", "--point", "1e308,1e308"]);
    assert_refused(&r, "--point X = 1e308: must be within [-12, 12] m");
    let r = cli(&["frf", "--point", "0,NaN"]);
    assert_refused(&r, "--point Y = NaN: must be within [-1.6, 1.6] m");
    let r = cli(&["frf", "--dof", "z_c", "--to", "1e300"]);
    assert_refused(&r, "--to = 1e300: must be within (0, 1000] Hz");
    let (code, out, _) = cli(&[
        "frf", "--point", "5.38,0", "--from", "1", "--to", "2", "--step", "0.5",
    ]);
    assert_eq!(code, Some(0));
    assert!(!out.contains("NaN"), "{out}");
}

#[test]
fn replay_speedup_and_tolerance_have_ranges() {
    let bag = root().join("tests/data/station_stop");
    let bag = bag.to_str().expect("utf-8");
    let r = cli(&["replay", bag, "--speedup", "1e-300"]);
    assert_refused(&r, "--speedup = 1e-300: must be within [0.001, 1000000]");
    let r = cli(&["replay", bag, "--check", "--tolerance", "NaN"]);
    assert_refused(&r, "--tolerance = NaN: must be within [0, 1]");
}

// ------------------------------------------------------------ class 2: reads

#[test]
fn endless_files_devices_and_fifos_are_refused_before_reading() {
    let needle = "is a character device, not a regular file";
    assert_refused(&cli(&["modes", "--config", "/dev/zero"]), needle);
    assert_refused(&cli(&["replay", "/dev/zero"]), needle);
    let measured = config_with("psd: power_law", "psd: measured").replacen(
        "profile_csv: ~",
        "profile_csv: /dev/zero",
        1,
    );
    let p = write_config("measured", &measured);
    let r = cli(&[
        "rms",
        "--speed-kmh",
        "60",
        "--config",
        p.to_str().expect("utf-8"),
    ]);
    assert_refused(&r, needle);
    let _ = std::fs::remove_file(&p);
    assert_refused(&node(&["--ros-args", "--params-file", "/dev/zero"]), needle);
    assert_refused(
        &node(&["--ros-args", "-p", "config_path:=/dev/zero"]),
        needle,
    );
    let r = node(&["--demo", "--ros-args", "-p", "demo_profile:=/dev/zero"]);
    assert_refused(&r, needle);
    // A FIFO named like a bag: `open` would block forever without a writer.
    let fifo = tmp("fifo.mcap");
    let made = Command::new("mkfifo").arg(&fifo).status().expect("mkfifo");
    assert!(made.success());
    let r = cli(&["replay", fifo.to_str().expect("utf-8")]);
    assert_refused(&r, "is a FIFO, not a regular file");
    let _ = std::fs::remove_file(fifo);
}

#[test]
fn deep_and_large_yaml_is_refused_fast() {
    // 100,000 levels in 200 KB: the parser alone would take minutes.
    let deep = format!("{}1{}\n", "[".repeat(100_000), "]".repeat(100_000));
    let p = write_config("deep", &deep);
    let path = p.to_str().expect("utf-8");
    assert_refused(
        &cli(&["modes", "--config", path]),
        "YAML nested deeper than 64 levels",
    );
    let r = node(&["--ros-args", "--params-file", path]);
    assert_refused(&r, "YAML nested deeper than 64 levels");
    let block = format!("{}x\n", "- ".repeat(100_000));
    std::fs::write(&p, block).expect("write");
    assert_refused(
        &cli(&["modes", "--config", path]),
        "YAML nested deeper than 64 levels",
    );
    // 10 MB of flat list: over the 1 MiB cap, refused without being parsed.
    let big = format!("a: [{}]\n", vec!["1"; 5_000_000].join(","));
    std::fs::write(&p, big).expect("write");
    assert_refused(
        &cli(&["modes", "--config", path]),
        "at most 1048576 bytes are read",
    );
    let _ = std::fs::remove_file(p);
}

// ------------------------------------------------------------ class 1: replay

fn settings(params: &[(&str, ParameterValue)]) -> NodeSettings {
    let map: BTreeMap<String, ParameterValue> = params
        .iter()
        .map(|(k, v)| (k.to_string(), v.clone()))
        .collect();
    NodeSettings::from_parameters(&map, false, |t| t.to_string()).expect("settings")
}

fn evaluator() -> Evaluator {
    Evaluator::new(Config::mr73()).expect("evaluator")
}

/// A bag of speed messages at `times` (ns).
fn speed_bag(name: &str, times: &[u64], speed: f64) -> PathBuf {
    let dir = tmp(name);
    let mut w = BagWriter::create(&dir).expect("create");
    let t = w
        .add_topic::<Float64>("/train/speed", Qos::rmw_default())
        .expect("topic");
    for &ns in times {
        w.write(t, ns, ns, &Float64 { data: speed }).expect("write");
    }
    w.finish().expect("finish");
    dir
}

const T0: u64 = 1_700_000_000_000_000_000;

#[test]
fn a_long_gap_in_the_log_evaluates_a_bounded_number_of_times() {
    // Two valid inputs 1e15 ns (11.6 days) apart: once per second would be 10^6 evaluations.
    let bag = speed_bag("gap", &[T0, T0 + 1_000_000_000_000_000], 15.0);
    let s = settings(&[]);
    let log = read_inputs(&bag, "/train/speed", "/train/load").expect("read");
    let (counts, _) = replay_to_bag(
        &log,
        &mut evaluator(),
        &s,
        Pace::AsFastAsPossible,
        |_| {},
        None,
    )
    .expect("replay");
    // stale_timeout_s (3 s) + 2 periods of timer evaluations, then one at the second input.
    assert!(counts.comfort <= 8, "{counts:?}");
    assert!(counts.skipped_ns > 999_990_000_000_000, "{counts:?}");
    // The CLI streams it to a bag and says what it skipped; the exposure adds nothing for the
    // gap (longer than exposure_max_interval_s).
    let out = tmp("gap_out");
    let r = cli(&[
        "replay",
        bag.to_str().expect("utf-8"),
        "--out",
        out.to_str().expect("utf-8"),
    ]);
    assert_eq!(r.0, Some(0), "{}", r.2);
    assert!(r.2.contains("skipped"), "{}", r.2);
    let exposure: Vec<RideExposure> = read_messages(&out)
        .filter_map(|m| m.ok())
        .filter(|m| m.topic() == "/ride/exposure")
        .map(|m| metro_ride::msg::from_cdr(&m.data).expect("decode"))
        .collect();
    let last = exposure.last().expect("exposure");
    assert!(last.exposure_duration < 10.0, "{}", last.exposure_duration);
    let _ = std::fs::remove_dir_all(bag);
    let _ = std::fs::remove_dir_all(out);
}

#[test]
fn streamed_replay_writes_the_same_messages_as_the_collected_one() {
    let s = settings(&[]);
    for name in ["station_stop", "line_segment", "bad_inputs"] {
        let log = read_inputs(
            &root().join("tests/data").join(name),
            "/train/speed",
            "/train/load",
        )
        .expect("read");
        let collected =
            replay(&log, &mut evaluator(), &s, Pace::AsFastAsPossible, |_| {}).expect("replay");
        let (a, b) = (tmp(&format!("{name}_a")), tmp(&format!("{name}_b")));
        let sa = write_outputs(&collected, &log, &a, &s).expect("write");
        let (counts, sb) = replay_to_bag(
            &log,
            &mut evaluator(),
            &s,
            Pace::AsFastAsPossible,
            |_| {},
            Some(&b),
        )
        .expect("stream");
        let sb = sb.expect("summary");
        assert_eq!(counts.comfort, collected.comfort.len());
        assert_eq!(counts.diagnostics, collected.diagnostics.len());
        assert_eq!(counts.skipped_ns, 0, "{name}: no gap in the test bags");
        // Every message, its bytes, times and order (the chunking follows the writer's
        // once-a-second flush, so the files themselves differ between any two writes).
        let dump = |p: &Path| -> Vec<(String, u64, u64, Vec<u8>)> {
            read_messages(p)
                .map(|m| {
                    let m = m.expect("message");
                    (
                        m.topic().to_string(),
                        m.log_time_ns,
                        m.publish_time_ns,
                        m.data,
                    )
                })
                .collect()
        };
        let (da, db) = (dump(&sa.mcap_path), dump(&sb.mcap_path));
        assert_eq!(da.len(), db.len(), "{name}");
        assert!(da == db, "{name}: messages differ");
        let _ = std::fs::remove_dir_all(a);
        let _ = std::fs::remove_dir_all(b);
    }
}

#[test]
fn check_on_a_bag_of_inputs_only_says_so_before_replaying() {
    let bag = root().join("tests/data/station_stop");
    let r = cli(&["replay", bag.to_str().expect("utf-8"), "--check"]);
    assert_refused(&r, "holds no /ride/comfort or /ride/rms message to check");
    assert!(!r.1.contains("replayed"), "{}", r.1);
}

// ------------------------------------------------------------ class 5: clocks

/// What the engine published.
#[derive(Default)]
struct Seen {
    exposure: Vec<RideExposure>,
    diagnostics: Vec<DiagnosticArray>,
    comfort: Vec<RideComfort>,
}

struct Probe(Arc<Mutex<Seen>>);

impl Outputs for Probe {
    fn name(&self) -> &str {
        "probe"
    }
    fn published(&mut self, r: &Record<'_>) -> Result<(), OutputError> {
        let mut s = self.0.lock().expect("lock");
        match r.message {
            Message::Exposure(m) => s.exposure.push(m.clone()),
            Message::Diagnostics(m) => s.diagnostics.push(m.clone()),
            Message::Comfort(m) => s.comfort.push(m.clone()),
            _ => {}
        }
        Ok(())
    }
}

/// The log lines a capturing [`NodeLog`] kept.
type Lines = Arc<Mutex<Vec<String>>>;

fn engine(params: &[(&str, ParameterValue)], t0: Instant) -> (Engine, Arc<Mutex<Seen>>, Lines) {
    let s = settings(params);
    let seen = Arc::new(Mutex::new(Seen::default()));
    let mut outputs = Fanout::new();
    outputs.push(Box::new(Probe(Arc::clone(&seen))));
    let (log, lines) = NodeLog::capturing("metro_ride");
    let initial = OperatingPoint {
        speed_m_per_s: 15.0,
        load_fraction: 1.0,
    };
    let e = Engine::starting_at(s, evaluator(), initial, log, outputs, t0).expect("engine");
    (e, seen, lines)
}

fn clock(e: &mut Engine, ns: i64, at: Instant) {
    e.on_clock(
        Ok(Clock {
            clock: Time::from_nanos(ns),
        }),
        at,
    );
}

const SEC: i64 = 1_000_000_000;
const HOUR: i64 = 3600 * SEC;
/// 2026-05-01 06:00 UTC.
const MORNING_NS: i64 = 1_777_615_200 * SEC;

#[test]
fn a_clock_jump_adds_no_exposure_and_warns() {
    let t0 = Instant::now();
    let sim = [("use_sim_time", ParameterValue::Boolean(true))];
    let (mut e, seen, lines) = engine(&sim, t0);
    let ms = |n: u64| t0 + Duration::from_millis(n);
    // A second of riding, a 5 h jump, a second, a 2-day jump, a second.
    let stamps = [
        0,
        SEC,
        5 * HOUR + SEC,
        5 * HOUR + 2 * SEC,
        53 * HOUR + 2 * SEC,
        53 * HOUR + 3 * SEC,
    ];
    for (i, ns) in stamps.into_iter().enumerate() {
        let at = ms(1000 * i as u64 + 10);
        clock(&mut e, MORNING_NS + ns, at);
        e.on_sample(InputKind::Speed, Ok(Float64 { data: 15.0 }), at);
        e.step(at);
        e.step(ms(1000 * i as u64 + 1000));
    }
    let s = seen.lock().expect("lock");
    let last = s.exposure.last().expect("exposure");
    // Only the seconds ridden count: A(8) stays tiny (the probe found 0.389 and 0.679 m/s²).
    assert!(last.exposure_duration <= 2.5, "{}", last.exposure_duration);
    assert!(last.a8 < 0.02, "A(8) {}", last.a8);
    let text = lines.lock().expect("lock").join("\n");
    assert!(
        text.contains("[WARN]") && text.contains("longer than exposure_max_interval_s (60 s)"),
        "{text}"
    );
}

#[test]
fn zero_and_negative_clock_stamps_are_refused() {
    let t0 = Instant::now();
    let sim = [("use_sim_time", ParameterValue::Boolean(true))];
    let (mut e, seen, lines) = engine(&sim, t0);
    clock(&mut e, 0, t0);
    clock(&mut e, -5 * SEC, t0);
    e.step(t0);
    // Still waiting for a real clock: nothing accumulated, stamps zero.
    assert!(seen.lock().expect("lock").exposure.is_empty());
    let text = lines.lock().expect("lock").join("\n");
    assert!(text.contains("/clock stamp 0 ns refused"), "{text}");
    clock(&mut e, MORNING_NS, t0 + Duration::from_secs(2));
    e.step(t0 + Duration::from_secs(2));
    let s = seen.lock().expect("lock");
    assert_eq!(s.exposure.len(), 1);
    assert_eq!(
        s.comfort.last().expect("comfort").header.stamp.to_nanos(),
        MORNING_NS
    );
}

#[test]
fn a_stalled_clock_shows_on_diagnostics() {
    let t0 = Instant::now();
    let sim = [("use_sim_time", ParameterValue::Boolean(true))];
    let (mut e, seen, _) = engine(&sim, t0);
    let at = |s: u64| t0 + Duration::from_secs(s);
    clock(&mut e, MORNING_NS, t0);
    e.on_sample(InputKind::Speed, Ok(Float64 { data: 15.0 }), t0);
    e.step(t0);
    // Speed keeps coming, the clock stops.
    for s in 1..=5 {
        e.on_sample(InputKind::Speed, Ok(Float64 { data: 15.0 }), at(s));
        e.step(at(s));
    }
    let status = |d: &DiagnosticArray| (d.status[0].level, d.status[0].message.clone());
    let s = seen.lock().expect("lock");
    let first = status(&s.diagnostics[0]);
    assert_eq!(first.0, 0, "{first:?}");
    let (level, message) = status(s.diagnostics.last().expect("diagnostics"));
    assert_eq!(level, 1, "{message}");
    assert!(message.contains("/clock stalled"), "{message}");
}

// ------------------------------------------------------------ class 6: smaller

#[test]
fn a_failed_check_exits_1_as_help_says() {
    let src = root().join("tests/data/station_stop_expected");
    let s = settings(&[]);
    let dir = tmp("tampered");
    let mut w = BagWriter::create(&dir).expect("create");
    let c = w
        .add_topic::<RideComfort>("/ride/comfort", Qos::rmw_default())
        .expect("topic");
    for m in read_messages(&src).filter_map(|m| m.ok()) {
        if m.topic() == "/ride/comfort" {
            let mut msg: RideComfort = metro_ride::msg::from_cdr(&m.data).expect("decode");
            msg.governing_weighted_rms *= 1.5;
            w.write(c, m.log_time_ns, m.publish_time_ns, &msg)
                .expect("write");
        }
    }
    w.finish().expect("finish");
    let r = cli(&["replay", dir.to_str().expect("utf-8"), "--check"]);
    assert_eq!(r.0, Some(1), "{} {}", r.1, r.2);
    assert!(r.2.contains("check failed"), "{}", r.2);
    let help = cli(&["replay", "--help"]);
    assert!(help.1.contains("exit 1"), "{}", help.1);
    drop(s);
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn topics_and_names_the_node_cannot_use_are_refused_before_the_model() {
    let r = node(&["--ros-args", "-p", "speed_topic:=/ride/comfort"]);
    assert_refused(&r, "parameter `speed_topic` = \"/ride/comfort\": resolves to `/ride/comfort`, which is also `comfort_topic`");
    let r = node(&["--ros-args", "-p", "exposure_topic:=/rosout"]);
    assert_refused(&r, "exposure_topic");
    let long = format!("speed_topic:=/{}", "a".repeat(100_000));
    assert_refused(&node(&["--ros-args", "-p", &long]), "at most 250 bytes");
    let long_node = format!("__node:=n{}", "a".repeat(100_000));
    assert_refused(
        &node(&["--ros-args", "-r", &long_node]),
        "at most 250 bytes",
    );
    let r = node(&["--ros-args", "-r", "__node:=1bad"]);
    assert_refused(&r, "a node name may not start with a digit");
}

#[test]
fn a_fast_load_feed_logs_one_rebuild_line_per_second() {
    let t0 = Instant::now();
    let (mut e, _, lines) = engine(&[], t0);
    e.step(t0);
    // 1 kHz for 2 s, alternating between two loads far apart: every message is a change.
    for i in 1..=2000u64 {
        let at = t0 + Duration::from_millis(i);
        let load = if i % 2 == 0 { 0.5 } else { 0.9 };
        e.on_sample(InputKind::Load, Ok(Float64 { data: load }), at);
        e.step(at);
    }
    let lines = lines.lock().expect("lock");
    let rebuilds = lines
        .iter()
        .filter(|l| l.contains("rebuilding the modal model"))
        .count();
    assert!((1..=3).contains(&rebuilds), "{rebuilds} lines: {lines:?}");
    assert!(lines
        .iter()
        .any(|l| l.contains("more rebuilds since the last report")));
}

// ------------------------------------------------------------ class 4: faults

#[test]
fn a_recorder_over_the_file_size_limit_stops_itself_not_the_node() {
    use std::io::BufRead;
    let dir = tmp("xfsz_bag");
    let domain = (std::process::id() % 200 + 1).to_string();
    // 24 KiB: a few seconds of the demo's recording.
    let mut child = Command::new("bash")
        .args(["-c", r#"ulimit -f 24 && exec "$0" "$@""#])
        .arg(root().join("tests/interop/peers/netns.sh"))
        .arg(env!("CARGO_BIN_EXE_metro_ride_node"))
        .arg("--demo")
        .arg("--record")
        .arg(&dir)
        .args([
            "--ros-args",
            "-p",
            "demo_duration_s:=5.0",
            "-p",
            "stdout_format:=none",
        ])
        .env("ROS_DOMAIN_ID", domain)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn");
    let stderr = child.stderr.take().expect("stderr");
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        for line in std::io::BufReader::new(stderr)
            .lines()
            .map_while(Result::ok)
        {
            if tx.send(line).is_err() {
                break;
            }
        }
    });
    let deadline = Instant::now() + TIMEOUT;
    let mut seen = Vec::new();
    while !seen
        .iter()
        .any(|l: &String| l.contains("recording stopped"))
    {
        let left = deadline.saturating_duration_since(Instant::now());
        match rx.recv_timeout(left) {
            Ok(line) => seen.push(line),
            Err(_) => {
                let _ = child.kill();
                panic!(
                    "no 'recording stopped' line; exit {:?}; stderr: {seen:#?}",
                    child.try_wait()
                );
            }
        }
    }
    // The node is still running: the recorder stopped, not the process.
    assert!(child.try_wait().expect("try_wait").is_none(), "{seen:#?}");
    let stop = seen
        .iter()
        .find(|l| l.contains("recording stopped"))
        .expect("line");
    assert!(
        stop.contains("[ERROR]") && stop.contains("metro_ride bag recover"),
        "{stop}"
    );
    let pid = child.id().to_string();
    assert!(Command::new("kill")
        .args(["-TERM", &pid])
        .status()
        .expect("kill")
        .success());
    let status = loop {
        if let Some(s) = child.try_wait().expect("wait") {
            break s;
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            panic!("no exit after SIGTERM");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    assert_eq!(status.code(), Some(0), "{seen:#?}");
    // Our reader reads the bag up to the last flush.
    let ok = read_messages(&dir).filter(|m| m.is_ok()).count();
    assert!(ok > 0, "no message readable");
    let _ = std::fs::remove_dir_all(dir);
}
