//! `metro_ride_node` end to end: the built binary runs with `--demo` (its own feed crosses DDS
//! to its own subscriptions), prints what it publishes, follows `--params-file`, `-p` and `-r`,
//! rejects bad input with a WARN diagnostic naming the value, and stops on SIGTERM within 1 s
//! with exit code 0.
//!
//! Network safety: every run is inside a private network namespace holding only `lo`
//! (`unshare -n sh -c 'ip link set lo up; exec ...'`, with `-r` as well when not root) and with
//! `ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`, so no DDS traffic can leave the machine. If the
//! namespace cannot be created the test fails; it never falls back to the host network.
//! Every wait is bounded, and a node still running when a test ends is killed.

use std::io::{BufRead, BufReader, Read};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::mpsc::{channel, Receiver};
use std::sync::{Arc, Mutex};
use std::thread;
use std::time::{Duration, Instant};

use metro_ride::evaluate::{Evaluator, OperatingPoint};
use metro_ride::msg::{DiagnosticArray, RideAdvice, RideComfort, RideExposure, RideRms};
use metro_ride::params::Config;

/// Longest wait for the lines a test needs.
const LINES_TIMEOUT: Duration = Duration::from_secs(40);
/// SIGTERM to exit.
const EXIT_TIMEOUT: Duration = Duration::from_secs(1);

fn is_root() -> bool {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("Uid:"))
                .map(|l| l.split_whitespace().nth(1) == Some("0"))
        })
        .unwrap_or(false)
}

/// A domain id that differs between runs (each run has its own namespace anyway).
fn domain_id() -> String {
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.subsec_nanos())
        .unwrap_or(0);
    ((nanos ^ std::process::id()) % 200 + 1).to_string()
}

fn path_in_repo(rel: &str) -> String {
    format!("{}/{rel}", env!("CARGO_MANIFEST_DIR"))
}

/// The node running in its own lo-only network namespace.
struct NodeProcess {
    child: Child,
    lines: Receiver<String>,
    stderr: Arc<Mutex<String>>,
    stderr_reader: Option<thread::JoinHandle<()>>,
}

impl NodeProcess {
    fn start(args: &[&str]) -> NodeProcess {
        NodeProcess::start_with_env(args, &[])
    }

    /// Starts the node; `env` overrides the discovery variables set by default.
    fn start_with_env(args: &[&str], env: &[(&str, &str)]) -> NodeProcess {
        let ns_flags = if is_root() { "-n" } else { "-rn" };
        let mut child = Command::new("unshare")
            .arg(ns_flags)
            .args(["sh", "-c", r#"ip link set lo up && exec "$0" "$@""#])
            .arg(env!("CARGO_BIN_EXE_metro_ride_node"))
            .args(args)
            .env("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
            .env("ROS_DOMAIN_ID", domain_id())
            .env_remove("ROS_LOCALHOST_ONLY")
            .envs(env.iter().copied())
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("start unshare (util-linux) with the node");
        let (tx, lines) = channel();
        let stdout = child.stdout.take().expect("stdout");
        thread::spawn(move || {
            for line in BufReader::new(stdout).lines().map_while(Result::ok) {
                if tx.send(line).is_err() {
                    break;
                }
            }
        });
        let stderr = Arc::new(Mutex::new(String::new()));
        let sink = Arc::clone(&stderr);
        let mut err = child.stderr.take().expect("stderr");
        let stderr_reader = thread::spawn(move || {
            let mut buf = [0u8; 4096];
            while let Ok(n) = err.read(&mut buf) {
                if n == 0 {
                    break;
                }
                if let Ok(mut s) = sink.lock() {
                    s.push_str(&String::from_utf8_lossy(&buf[..n]));
                }
            }
        });
        NodeProcess {
            child,
            lines,
            stderr,
            stderr_reader: Some(stderr_reader),
        }
    }

    fn stderr(&self) -> String {
        self.stderr.lock().map(|s| s.clone()).unwrap_or_default()
    }

    /// Collects stdout lines until `done` says enough (or fails after [`LINES_TIMEOUT`]).
    fn collect(&mut self, mut done: impl FnMut(&[String]) -> bool) -> Vec<String> {
        let deadline = Instant::now() + LINES_TIMEOUT;
        let mut got = Vec::new();
        while !done(&got) {
            let left = deadline.saturating_duration_since(Instant::now());
            match self.lines.recv_timeout(left) {
                Ok(line) => got.push(line),
                Err(_) => panic!(
                    "timed out after {} lines; exit {:?}; stderr:\n{}",
                    got.len(),
                    self.child.try_wait(),
                    self.stderr()
                ),
            }
        }
        got
    }

    /// Sends SIGTERM and waits at most [`EXIT_TIMEOUT`].
    fn terminate(&mut self) -> (ExitStatus, Duration) {
        let pid = self.child.id().to_string();
        let t0 = Instant::now();
        let sent = Command::new("kill").args(["-TERM", &pid]).status();
        assert!(sent.is_ok_and(|s| s.success()), "kill -TERM {pid}");
        loop {
            if let Ok(Some(status)) = self.child.try_wait() {
                return (status, t0.elapsed());
            }
            assert!(
                t0.elapsed() < EXIT_TIMEOUT,
                "no exit {EXIT_TIMEOUT:?} after SIGTERM; stderr:\n{}",
                self.stderr()
            );
            thread::sleep(Duration::from_millis(5));
        }
    }

    /// Waits for an exit by itself (start-up errors).
    fn wait_exit(&mut self, timeout: Duration) -> ExitStatus {
        let t0 = Instant::now();
        loop {
            if let Ok(Some(status)) = self.child.try_wait() {
                // The exit closed the pipe: read stderr to its end before anyone looks at it
                // (the reader thread may not have run yet).
                if let Some(reader) = self.stderr_reader.take() {
                    let _ = reader.join();
                }
                return status;
            }
            assert!(
                t0.elapsed() < timeout,
                "still running; stderr:\n{}",
                self.stderr()
            );
            thread::sleep(Duration::from_millis(10));
        }
    }

    fn assert_clean_exit(&mut self) {
        let (status, took) = self.terminate();
        assert_eq!(status.code(), Some(0), "stderr:\n{}", self.stderr());
        assert!(took < EXIT_TIMEOUT, "took {took:?}");
        let err = self.stderr();
        assert!(err.contains("SIGTERM: shutting down"), "{err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}

impl Drop for NodeProcess {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Parses a JSON line of `stdout_format: json`.
fn json(line: &str) -> serde_json::Value {
    serde_json::from_str(line).unwrap_or_else(|e| panic!("not JSON ({e}): {line}"))
}

fn is_topic(line: &str, topic: &str) -> bool {
    line.starts_with('{') && json(line)["topic"] == topic
}

#[test]
fn demo_prints_one_line_per_evaluation_and_stops_on_sigterm() {
    let mut node = NodeProcess::start(&[
        "--demo",
        "--ros-args",
        "-p",
        "demo_duration_s:=6.0",
        "-p",
        "evaluation_rate_hz:=2.0",
    ]);
    let moving = |l: &String| l.contains("km/h") && !l.contains("speed   0.0 km/h");
    let lines = node.collect(|got| got.iter().filter(|l| moving(l)).count() >= 5);
    for l in &lines {
        for part in [
            "speed",
            "km/h",
            "load",
            "a_w",
            "m/s²",
            "f_w",
            "Hz",
            "nearest mode",
        ] {
            assert!(l.contains(part), "{part} missing in {l}");
        }
    }
    assert!(lines
        .iter()
        .any(|l| l.contains("nearest mode") && !l.ends_with("mode -")));
    node.assert_clean_exit();
    let err = node.stderr();
    assert!(err.contains("discovery localhost only"), "{err}");
    assert!(err.contains("started as /metro_ride"), "{err}");
}

#[test]
fn published_values_equal_evaluate_and_remaps_apply() {
    let params = path_in_repo("config/node.yaml");
    let mut node = NodeProcess::start(&[
        "--demo",
        "--ros-args",
        "--params-file",
        &params,
        "-p",
        "stdout_format:=json",
        "-p",
        "demo_duration_s:=6.0",
        "-r",
        "__ns:=/car7",
        "-r",
        "/ride/comfort:=comfort",
        "-r",
        "/train/speed:=/car7/speed",
    ]);
    let comfort_moving = |l: &String| {
        is_topic(l, "/car7/comfort") && json(l)["message"]["speed"].as_f64() > Some(1.0)
    };
    let lines = node.collect(|got| got.iter().filter(|l| comfort_moving(l)).count() >= 6);
    node.assert_clean_exit();
    let err = node.stderr();
    assert!(err.contains("started as /car7/metro_ride"), "{err}");
    assert!(err.contains("subscribing to /car7/speed"), "{err}");
    assert!(err.contains("publishing /car7/comfort"), "{err}");
    assert!(err.contains("publishing /ride/rms"), "{err}");

    let mut evaluator = Evaluator::new(Config::mr73()).expect("evaluator");
    let mut checked = 0;
    for line in lines.iter().filter(|l| is_topic(l, "/car7/comfort")) {
        let c: RideComfort =
            serde_json::from_value(json(line)["message"].clone()).expect("comfort");
        let op = OperatingPoint {
            speed_m_per_s: c.speed,
            load_fraction: c.load_fraction,
        };
        let r = evaluator.evaluate(op).expect("evaluate");
        assert_eq!(
            c.governing_weighted_rms,
            r.point_vibration_total_value_m_per_s2
        );
        assert_eq!(c.comfort_class, r.comfort.class.code());
        assert_eq!(c.comfort_label, r.comfort.class.label());
        let labels: Vec<&str> = r.comfort.overlapping.iter().map(|k| k.label()).collect();
        assert_eq!(c.overlapping_labels, labels);
        assert_eq!(c.wheel_frequency, r.wheel_frequency_hz);
        assert_eq!(c.header.frame_id, "operator_floor");
        checked += 1;
    }
    for line in lines.iter().filter(|l| is_topic(l, "/ride/rms")) {
        let m: RideRms = serde_json::from_value(json(line)["message"].clone()).expect("rms");
        let op = OperatingPoint {
            speed_m_per_s: m.speed,
            load_fraction: m.load_fraction,
        };
        let r = evaluator.evaluate(op).expect("evaluate");
        assert_eq!(m.vertical.weighted_total, r.vertical.weighted.total);
        assert_eq!(m.vertical.overall_track, r.vertical.overall.track);
        assert_eq!(m.vertical.band_wheel, r.vertical.band.wheel);
        assert_eq!(m.roll.weighted_total, r.roll.weighted.total);
        assert_eq!(m.pitch.overall_total, r.pitch.overall.total);
        assert_eq!(
            m.point_vibration_total_value,
            r.point_vibration_total_value_m_per_s2
        );
        checked += 1;
    }
    assert!(checked >= 12, "checked {checked}");
    // Speed advice and exposure: one of each per evaluation, on the same stamp as the rms.
    assert!(
        err.contains(
            "publishing /ride/advice [ride_msgs/msg/RideAdvice] (reliable, volatile, keep_last 10)"
        ),
        "{err}"
    );
    assert!(
        err.contains("publishing /ride/exposure [ride_msgs/msg/RideExposure]"),
        "{err}"
    );
    let message = |topic: &str| -> Vec<serde_json::Value> {
        lines
            .iter()
            .filter(|l| is_topic(l, topic))
            .map(|l| json(l)["message"].clone())
            .collect()
    };
    let (rms, advice, exposure) = (
        message("/ride/rms"),
        message("/ride/advice"),
        message("/ride/exposure"),
    );
    assert!(
        advice.len() >= 6 && exposure.len() >= 6,
        "{} {}",
        advice.len(),
        exposure.len()
    );
    for a in &advice {
        let a: RideAdvice = serde_json::from_value(a.clone()).expect("advice");
        let op = OperatingPoint {
            speed_m_per_s: a.current_speed,
            load_fraction: a.load_fraction,
        };
        let r = evaluator.evaluate(op).expect("evaluate");
        assert_eq!(a.predicted_weighted_rms_now, r.vertical.weighted.total);
        assert_eq!(a.wheel_frequency, r.wheel_frequency_hz);
        assert!(a.band_min_speed <= a.best_speed && a.best_speed <= a.band_max_speed);
    }
    let mut last_a8 = 0.0;
    for x in &exposure {
        let x: RideExposure = serde_json::from_value(x.clone()).expect("exposure");
        let same_stamp = rms
            .iter()
            .find(|m| m["header"]["stamp"] == serde_json::to_value(x.header.stamp).expect("stamp"))
            .expect("an rms message with the exposure's stamp");
        assert_eq!(
            Some(x.current_weighted_rms),
            same_stamp["vertical"]["weighted_total"].as_f64()
        );
        assert!(x.a8 >= last_a8, "A(8) fell from {last_a8} to {}", x.a8);
        last_a8 = x.a8;
        assert_eq!(x.axes, "z (Wk, k = 1)");
    }
    assert!(last_a8 > 0.0);
    // Modes were published at start, and the diagnostics are OK once the feed runs.
    assert!(lines.iter().any(|l| is_topic(l, "/ride/modes")));
    assert!(lines
        .iter()
        .filter(|l| is_topic(l, "/diagnostics"))
        .any(|l| json(l)["message"]["status"][0]["level"] == 0));
}

#[test]
fn bad_input_gives_warn_diagnostics_and_never_stops_the_node() {
    let profile = std::env::temp_dir().join(format!("metro_ride_bad_{}.csv", std::process::id()));
    std::fs::write(
        &profile,
        "time_s,speed_m_per_s,load_fraction\n0,12,0.5\n1,12,0.5\n1.01,NaN,0.5\n1.5,NaN,0.5\n\
         1.51,-3,0.5\n2,-3,0.5\n2.01,12,7.5\n2.5,12,7.5\n2.51,40,0.5\n3,40,0.5\n\
         3.01,12,inf\n3.5,12,inf\n3.51,12,0.5\n4.5,12,0.5\n",
    )
    .expect("write profile");
    let profile_param = format!("demo_profile:={}", profile.display());
    let mut node = NodeProcess::start(&[
        "--demo",
        "--ros-args",
        "-p",
        &profile_param,
        "-p",
        "stdout_format:=json",
        "-p",
        "demo_rate_hz:=20.0",
        "-p",
        "stale_timeout_s:=2.0",
    ]);
    let warn_with = |got: &[String], needle: &str| {
        got.iter().filter(|l| is_topic(l, "/diagnostics")).any(|l| {
            let s = &json(l)["message"]["status"][0];
            s["level"] == 1 && s["message"].as_str().is_some_and(|m| m.contains(needle))
        })
    };
    let lines = node.collect(|got| {
        [
            "speed NaN",
            "speed -3:",
            "load 7.5:",
            "speed 40:",
            "load inf:",
        ]
        .iter()
        .all(|n| warn_with(got, n))
    });
    // The node kept publishing from the last good point: every comfort message is valid.
    let comforts: Vec<RideComfort> = lines
        .iter()
        .filter(|l| is_topic(l, "/ride/comfort"))
        .map(|l| serde_json::from_value(json(l)["message"].clone()).expect("comfort"))
        .collect();
    assert!(!comforts.is_empty());
    assert!(comforts.iter().all(|c| c.speed.is_finite()
        && (0.0..=25.0).contains(&c.speed)
        && (0.0..=1.5).contains(&c.load_fraction)
        && c.governing_weighted_rms.is_finite()));
    let diag: DiagnosticArray = lines
        .iter()
        .filter(|l| is_topic(l, "/diagnostics"))
        .map(|l| serde_json::from_value(json(l)["message"].clone()).expect("diagnostics"))
        .next_back()
        .expect("diagnostics");
    let keys: Vec<&str> = diag.status[0]
        .values
        .iter()
        .map(|k| k.key.as_str())
        .collect();
    assert!(
        keys.contains(&"rejected_inputs") && keys.contains(&"last_rejected_load"),
        "{keys:?}"
    );
    node.assert_clean_exit();
    let err = node.stderr();
    assert!(
        err.contains("[WARN]") && err.contains("rejected speed NaN"),
        "{err}"
    );
    let _ = std::fs::remove_file(&profile);
}

#[test]
fn start_up_errors_name_the_culprit_and_exit_non_zero() {
    let none: &[(&str, &str)] = &[];
    type Case<'a> = (&'a [&'a str], &'a [(&'a str, &'a str)], &'a str);
    let cases: [Case; 6] = [
        (
            &["--ros-args", "-p", "evaluation_rate_hz:=0.0"],
            none,
            "`evaluation_rate_hz`",
        ),
        (
            &["--ros-args", "-p", "stale_timout_s:=2.0"],
            none,
            "unknown parameter `stale_timout_s`",
        ),
        (
            &["--ros-args", "-p", "initial_load_fraction:=3.0"],
            none,
            "`initial_load_fraction`",
        ),
        (&["--bogus"], none, "--bogus"),
        (&[], &[("ROS_DOMAIN_ID", "999")], "ROS_DOMAIN_ID=\"999\""),
        (
            &[],
            &[("ROS_AUTOMATIC_DISCOVERY_RANGE", "OFF")],
            "ROS_AUTOMATIC_DISCOVERY_RANGE=\"OFF\"",
        ),
    ];
    for (args, env, want) in cases {
        let mut node = NodeProcess::start_with_env(args, env);
        let status = node.wait_exit(Duration::from_secs(10));
        assert_eq!(status.code(), Some(2), "{args:?}");
        let err = node.stderr();
        assert!(
            err.contains("metro_ride_node: error:") && err.contains(want),
            "{args:?}: {err}"
        );
    }
}

#[test]
fn a_misspelt_ros_security_enable_warns_once() {
    // rcl turns security on only for exactly `true`; `TRUE` runs unsecured, so say so.
    let mut node = NodeProcess::start_with_env(
        &[
            "--demo",
            "--ros-args",
            "-p",
            "demo_duration_s:=3.0",
            "-p",
            "evaluation_rate_hz:=2.0",
        ],
        &[("ROS_SECURITY_ENABLE", "TRUE")],
    );
    node.collect(|got| got.iter().any(|l| l.contains("km/h")));
    node.assert_clean_exit();
    let err = node.stderr();
    let warning =
        "WARN: ROS_SECURITY_ENABLE=\"TRUE\" is not exactly `true`, so DDS security is OFF";
    assert_eq!(err.matches(warning).count(), 1, "{err}");
}
