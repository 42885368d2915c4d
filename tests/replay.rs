//! `bag::replay` and `metro_ride replay`: determinism, `--check` catching an altered value, a
//! truncated bag, a `metro_ride_node --record` bag (node run inside the lo-only namespace
//! through tests/interop/peers/netns.sh) that decodes and passes `replay --check`, and a bag
//! with the floor IMU replayed through the node's meter (its `/ride/measured` windows as
//! `metro_ride measure` measures them, checked against the recorded IMU).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use metro_ride::bag::{read_messages, BagWriter, Qos};
use metro_ride::evaluate::Evaluator;
use metro_ride::exposure::REFERENCE_DURATION_S;
use metro_ride::msg::{
    from_cdr, Clock, DiagnosticArray, Float64, Imu, RideAdvice, RideComfort, RideComfortEn12299,
    RideExposure, RideMeasured, RideModes, RideRms, RideTyres,
};
use metro_ride::node_config::settings::NodeSettings;
use metro_ride::params::Config;
use metro_ride::replay::{
    check, read_inputs, read_inputs_with_imu, replay, write_outputs, Pace, ReplayOutputs,
};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn data(name: &str) -> PathBuf {
    root().join("tests/data").join(name)
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("metro_ride_replay_{}_{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn settings() -> NodeSettings {
    NodeSettings::from_parameters(&BTreeMap::new(), false, |t| t.to_string()).expect("defaults")
}

fn evaluator() -> Evaluator {
    Evaluator::new(Config::mr73()).expect("evaluator")
}

/// (topic, log time, publish time, bytes) of every message.
fn dump(bag: &Path) -> Vec<(String, u64, u64, Vec<u8>)> {
    read_messages(bag)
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
}

#[test]
fn two_replays_are_identical() {
    let s = settings();
    let log = read_inputs(&data("station_stop"), "/train/speed", "/train/load").expect("read");
    let a = replay(&log, &mut evaluator(), &s, Pace::AsFastAsPossible, |_| {}).expect("a");
    let b = replay(&log, &mut evaluator(), &s, Pace::AsFastAsPossible, |_| {}).expect("b");
    assert_eq!(a, b);
    assert!(
        a.comfort.len() > 50 && a.modes.len() >= 3,
        "{}",
        a.comfort.len()
    );
    let (da, db) = (tmp("det_a"), tmp("det_b"));
    write_outputs(&a, &log, &da, &s).expect("write a");
    write_outputs(&b, &log, &db, &s).expect("write b");
    let (ma, mb) = (dump(&da), dump(&db));
    assert_eq!(ma, mb);
    // The committed expected bag holds the same messages: the same schedule (topics, times,
    // sizes) and values that pass the check. Not the same bytes: faer picks its kernels for the
    // CPU at run time, so another machine may differ in the last bits.
    let schedule = |bag: &[(String, u64, u64, Vec<u8>)]| -> Vec<(String, u64, u64, usize)> {
        bag.iter()
            .map(|(topic, log, publish, bytes)| (topic.clone(), *log, *publish, bytes.len()))
            .collect()
    };
    let expected = data("station_stop_expected");
    assert_eq!(schedule(&ma), schedule(&dump(&expected)));
    let r = check(&expected, &mut evaluator(), &s, 1e-9, 5).expect("check expected");
    assert!(r.passed() && r.comfort == a.comfort.len(), "{r:?}");
    let r = check(&da, &mut evaluator(), &s, 1e-9, 5).expect("check");
    assert!(r.passed() && r.comfort == a.comfort.len(), "{r:?}");
    let _ = std::fs::remove_dir_all(da);
    let _ = std::fs::remove_dir_all(db);
}

#[test]
fn check_catches_an_altered_comfort_value() {
    let s = settings();
    let log = read_inputs(&data("line_segment"), "/train/speed", "/train/load").expect("read");
    let mut out =
        replay(&log, &mut evaluator(), &s, Pace::AsFastAsPossible, |_| {}).expect("replay");
    let k = out.comfort.len() / 2;
    out.comfort[k].1.governing_weighted_rms *= 1.0 + 1e-6;
    let dir = tmp("perturbed");
    let mut w = BagWriter::create(&dir).expect("create");
    let c = w
        .add_topic::<RideComfort>("/ride/comfort", Qos::rmw_default())
        .expect("topic");
    let r = w
        .add_topic::<RideRms>("/ride/rms", Qos::rmw_default())
        .expect("topic");
    for ((t, m), (_, rms)) in out.comfort.iter().zip(&out.rms) {
        w.write(c, *t, *t, m).expect("write");
        w.write(r, *t, *t, rms).expect("write");
    }
    w.finish().expect("finish");
    let rep = check(&dir, &mut evaluator(), &s, 1e-9, 3).expect("check");
    assert_eq!(rep.failures, 1, "{rep:?}");
    let worst = &rep.worst[0];
    assert!(
        worst.field == format!("/ride/comfort[{k}].governing_weighted_rms"),
        "{worst:?}"
    );
    assert!((worst.relative - 1e-6).abs() < 1e-8, "{worst:?}");
    // The CLI exits non-zero and prints the field.
    let o = Command::new(env!("CARGO_BIN_EXE_metro_ride"))
        .args(["replay", "--check"])
        .arg(&dir)
        .output()
        .expect("run");
    let text = String::from_utf8_lossy(&o.stdout).to_string() + &String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{text}");
    assert!(
        text.contains("governing_weighted_rms") && text.contains("check failed"),
        "{text}"
    );
    let _ = std::fs::remove_dir_all(dir);
}

/// The replay drives the node's engine: its diagnostics carry the node's counters (one modal
/// decomposition and one advice sweep per model load, as many as `/ride/modes` messages) and
/// the last rejected inputs, but none of the wall-clock durations that would make two replays
/// differ.
#[test]
fn replayed_diagnostics_are_the_node_s_without_wall_clock_durations() {
    let s = settings();
    let log = read_inputs(&data("bad_inputs"), "/train/speed", "/train/load").expect("read");
    let out = replay(&log, &mut evaluator(), &s, Pace::AsFastAsPossible, |_| {}).expect("replay");
    let value = |d: &DiagnosticArray, key: &str| {
        d.status[0]
            .values
            .iter()
            .find(|kv| kv.key == key)
            .map(|kv| kv.value.clone())
    };
    for (_, d) in &out.diagnostics {
        for key in ["last_evaluation_ms", "last_advice_sweep_ms"] {
            assert_eq!(value(d, key), None, "{key} in {d:?}");
        }
    }
    let last = &out.diagnostics.last().expect("diagnostics").1;
    let models = out.modes.len().to_string();
    assert_eq!(value(last, "modal_decompositions"), Some(models.clone()));
    assert_eq!(value(last, "advice_sweeps"), Some(models));
    for key in ["last_rejected_speed", "last_rejected_load"] {
        assert!(value(last, key).is_some(), "{key} missing in {last:?}");
    }
}

#[test]
fn replayed_exposure_is_the_log_time_integral_of_the_previous_rms() {
    let s = settings();
    let log = read_inputs(&data("station_stop"), "/train/speed", "/train/load").expect("read");
    let out = replay(&log, &mut evaluator(), &s, Pace::AsFastAsPossible, |_| {}).expect("replay");
    assert_eq!(out.exposure.len(), out.rms.len());
    assert_eq!(out.advice.len(), out.rms.len());
    // Independently of the dosimeter: Σ a_{k-1}² (t_k - t_{k-1}) over the log times (no shift
    // start: the bag covers one minute of 2023-11-14, 22:13 UTC).
    let mut dose = 0.0;
    for k in 1..out.rms.len() {
        let a = out.rms[k - 1].1.vertical.weighted_total;
        dose += a * a * (out.rms[k].0 - out.rms[k - 1].0) as f64 * 1e-9;
    }
    let last = &out.exposure.last().expect("exposure").1;
    let want = (dose / REFERENCE_DURATION_S).sqrt();
    assert!(want > 1e-3, "{want}");
    assert!(
        (last.a8 - want).abs() <= 1e-12 * want,
        "{} vs {want}",
        last.a8
    );
    let span = (out.rms.last().expect("rms").0 - out.rms[0].0) as f64 * 1e-9;
    assert!(
        (last.exposure_duration - span).abs() < 1e-9,
        "{}",
        last.exposure_duration
    );
    // The load steps (1.0 -> 0.4 -> 0.8) sweep the advice again, speed changes do not.
    let loads: Vec<f64> = out.advice.iter().map(|(_, a)| a.load_fraction).collect();
    let sweeps = 1 + loads.windows(2).filter(|w| w[0] != w[1]).count();
    assert_eq!((sweeps, out.modes.len()), (3, 3));
}

#[test]
fn check_catches_altered_exposure_and_advice_values() {
    let s = settings();
    let log = read_inputs(&data("line_segment"), "/train/speed", "/train/load").expect("read");
    let clean = replay(&log, &mut evaluator(), &s, Pace::AsFastAsPossible, |_| {}).expect("replay");
    let k = clean.exposure.len() / 2;
    type Alter = fn(&mut ReplayOutputs, usize);
    let cases: [(&str, Alter); 3] = [
        ("/ride/exposure[K].a8", |o, k| {
            o.exposure[k].1.a8 *= 1.0 + 1e-6
        }),
        ("/ride/exposure[K].current_weighted_rms", |o, k| {
            o.exposure[k].1.current_weighted_rms *= 1.0 + 1e-6
        }),
        ("/ride/advice[K].band_max_speed", |o, k| {
            o.advice[k].1.band_max_speed += 0.01
        }),
    ];
    for (i, (field, alter)) in cases.into_iter().enumerate() {
        let mut out = clean.clone();
        alter(&mut out, k);
        let dir = tmp(&format!("altered_{i}"));
        write_outputs(&out, &log, &dir, &s).expect("write");
        let rep = check(&dir, &mut evaluator(), &s, 1e-9, 3).expect("check");
        let field = field.replace('K', &k.to_string());
        assert!(rep.failures >= 1, "{field}: {rep:?}");
        assert!(
            rep.worst.iter().any(|d| d.field == field),
            "{field}: {:?}",
            rep.worst
        );
        assert_eq!(
            (rep.exposure, rep.advice),
            (out.exposure.len(), out.advice.len())
        );
        let _ = std::fs::remove_dir_all(dir);
    }
}

#[test]
fn truncated_bag_is_used_up_to_the_damage() {
    let src = data("line_segment_expected/line_segment_expected_0.mcap");
    let bytes = std::fs::read(&src).expect("read");
    let dir = tmp("truncated");
    std::fs::create_dir_all(&dir).expect("mkdir");
    let cut = dir.join("cut.mcap");
    // The input messages sit in the last chunks: cut inside the last quarter.
    std::fs::write(&cut, &bytes[..bytes.len() * 3 / 4]).expect("write");
    let log = read_inputs(&cut, "/train/speed", "/train/load").expect("partial read");
    assert!(log.damage.is_some() && !log.samples.is_empty());
    assert!(log
        .damage_warning()
        .expect("warning")
        .contains("before the damage"));
    let out = replay(
        &log,
        &mut evaluator(),
        &settings(),
        Pace::AsFastAsPossible,
        |_| {},
    );
    assert!(out.expect("replay").comfort.len() > 1);
    let o = Command::new(env!("CARGO_BIN_EXE_metro_ride"))
        .args(["replay", "--check"])
        .arg(&cut)
        .output()
        .expect("run");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("damaged"), "{err}");
    // Cut inside the header: a clear error, no panic.
    std::fs::write(&cut, &bytes[..5]).expect("write");
    let o = Command::new(env!("CARGO_BIN_EXE_metro_ride"))
        .args(["replay"])
        .arg(&cut)
        .output()
        .expect("run");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("cut.mcap") && !err.contains("panicked"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn record_refuses_a_non_empty_path() {
    let dir = tmp("nonempty");
    std::fs::create_dir_all(&dir).expect("mkdir");
    std::fs::write(dir.join("x"), "x").expect("write");
    // Fails before any DDS participant is created; still run it in the namespace.
    let o = Command::new(root().join("tests/interop/peers/netns.sh"))
        .arg(env!("CARGO_BIN_EXE_metro_ride_node"))
        .arg("--record")
        .arg(&dir)
        .output()
        .expect("run");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{err}");
    assert!(
        err.contains("--record") && err.contains(&*dir.to_string_lossy()),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn node_records_a_bag_that_decodes_and_passes_check() {
    let dir = tmp("node_record");
    // Only through netns.sh: private network namespace, lo only, loopback discovery.
    let mut child = Command::new(root().join("tests/interop/peers/netns.sh"))
        .arg(env!("CARGO_BIN_EXE_metro_ride_node"))
        .arg("--demo")
        .arg("--record")
        .arg(&dir)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start the node");
    let t0 = Instant::now();
    // 13 s: the demo IMU's first 10 s window closes, so the check has a measured window.
    while t0.elapsed() < Duration::from_secs(13) {
        if let Some(st) = child.try_wait().expect("wait") {
            panic!("node exited early: {st}");
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    // netns.sh execs (unshare -n execs too), so the pid is the node's.
    let pid = child.id().to_string();
    assert!(Command::new("kill")
        .args(["-TERM", &pid])
        .status()
        .expect("kill")
        .success());
    let out = child.wait_with_output().expect("wait");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    let mut counts: BTreeMap<String, usize> = BTreeMap::new();
    for m in read_messages(&dir) {
        let m = m.unwrap_or_else(|e| panic!("{e}"));
        let ok = match m.topic() {
            "/train/speed" | "/train/load" => from_cdr::<Float64>(&m.data).is_ok(),
            "/ride/comfort" => from_cdr::<RideComfort>(&m.data).is_ok(),
            "/ride/rms" => from_cdr::<RideRms>(&m.data).is_ok(),
            "/ride/advice" => from_cdr::<RideAdvice>(&m.data).is_ok(),
            "/ride/exposure" => from_cdr::<RideExposure>(&m.data).is_ok(),
            "/ride/modes" => from_cdr::<RideModes>(&m.data).is_ok(),
            "/diagnostics" => from_cdr::<DiagnosticArray>(&m.data).is_ok(),
            "/clock" => from_cdr::<Clock>(&m.data).is_ok(),
            "/ride/measured/imu" => from_cdr::<Imu>(&m.data).is_ok(),
            "/ride/measured" => from_cdr::<RideMeasured>(&m.data).is_ok(),
            // The demo IMU is synthetic: x and y absent, flagged so (docs/en12299.md).
            "/ride/en12299" => from_cdr::<RideComfortEn12299>(&m.data)
                .is_ok_and(|c| !c.c_cx_present && !c.c_cy_present && c.c_cz_present),
            // Once 200 revolutions are kept and a minute of stamps passed: the demo may not
            // run that long; the bogie IMUs are not fed by it.
            "/ride/tyres" => from_cdr::<RideTyres>(&m.data).is_ok(),
            other => panic!("unexpected topic {other}"),
        };
        assert!(ok, "{} at {} does not decode", m.topic(), m.log_time_ns);
        *counts.entry(m.topic().to_string()).or_default() += 1;
    }
    for t in [
        "/train/speed",
        "/ride/comfort",
        "/ride/rms",
        "/ride/advice",
        "/ride/exposure",
        "/ride/modes",
        "/diagnostics",
        "/ride/measured/imu",
        "/ride/measured",
        "/ride/en12299",
    ] {
        assert!(
            counts.get(t).copied().unwrap_or(0) > 0,
            "{t} missing: {counts:?}"
        );
    }
    let o = Command::new(env!("CARGO_BIN_EXE_metro_ride"))
        .args(["replay", "--check"])
        .arg(&dir)
        .output()
        .expect("run");
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(text.contains("check passed"), "{text}");
    let windows = counts["/ride/measured"];
    assert!(
        text.contains(&format!(
            "{windows} /ride/measured windows against the recorded IMU"
        )),
        "{text}"
    );
    let readings = counts["/ride/en12299"];
    assert!(
        text.contains(&format!(
            "{readings} /ride/en12299 readings against it through the EN 12299 meter"
        )),
        "{text}"
    );
    let _ = std::fs::remove_dir_all(dir);
}

/// `metro_ride synth` bag: 60 km/h, `duration_s`, seed 7.
fn synth_bag(name: &str, duration_s: &str) -> PathBuf {
    let dir = tmp(name);
    let o = Command::new(env!("CARGO_BIN_EXE_metro_ride"))
        .args(["synth", "--speed-kmh", "60", "--duration", duration_s])
        .args(["--seed", "7", "--out"])
        .arg(&dir)
        .output()
        .expect("run synth");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    dir
}

/// A bag with the floor IMU replays through the node's meter: two replays give the same
/// windows; each window measures exactly what `metro_ride measure` measures on the same bag
/// (the same IMU messages in the same order through the same meter: equal to rounding, 1e-12)
/// and predicts the same (a constant 60 km/h: the same report in force, so the ratio agrees
/// to 1e-9 once the first evaluation is in; the first window also holds the node's initial
/// point until the first speed sample, whose share depends on when each driver evaluates);
/// the replayed bag holds `/ride/measured` and its IMU, passes `--check`, and a check catches
/// one altered MTVV.
#[test]
fn a_bag_with_an_imu_replays_through_the_meter_and_passes_check() {
    let s = settings();
    let bag = synth_bag("synth_imu", "45");
    let log = read_inputs_with_imu(&bag, "/train/speed", "/train/load", "/ride/measured/imu")
        .expect("read");
    assert_eq!(log.imu.len(), 45 * 200, "200 Hz for 45 s");
    let a = replay(&log, &mut evaluator(), &s, Pace::AsFastAsPossible, |_| {}).expect("a");
    let b = replay(&log, &mut evaluator(), &s, Pace::AsFastAsPossible, |_| {}).expect("b");
    // Identical bytes (the messages hold NaN for what a window lacks, so not `==`).
    let (da, db) = (tmp("synth_imu_a"), tmp("synth_imu_b"));
    write_outputs(&a, &log, &da, &s).expect("write a");
    write_outputs(&b, &log, &db, &s).expect("write b");
    assert!(
        dump(&da) == dump(&db),
        "two replays of one bag are identical"
    );
    assert_eq!(a.measured.len(), 4, "10 s windows in 45 s");
    assert!(a.comfort.len() > 40, "comfort published throughout");
    let o = Command::new(env!("CARGO_BIN_EXE_metro_ride"))
        .args(["measure", "--json"])
        .arg(&bag)
        .output()
        .expect("run measure");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // JSON: NaN (what a window lacks) is null.
    let offline: serde_json::Value = serde_json::from_slice(&o.stdout).expect("json");
    let offline = offline.as_array().expect("an array of windows");
    assert_eq!(offline.len(), a.measured.len());
    for (k, ((log_ns, r), m)) in a.measured.iter().zip(offline).enumerate() {
        let num = |path: &[&str]| {
            let v = path.iter().fold(m, |v, key| &v[*key]);
            v.as_f64()
                .unwrap_or_else(|| panic!("window {k}: {path:?} = {v}"))
        };
        let rel = |x: f64, y: f64| (x / y - 1.0).abs();
        let (a_w, ratio) = (
            num(&["vertical", "weighted_rms"]),
            num(&["vertical", "ratio"]),
        );
        eprintln!(
            "window {k} (logged {log_ns}): replay a_w {:.6} ratio {:.6}, measure a_w {a_w:.6} ratio {ratio:.6}",
            r.vertical.weighted_rms, r.vertical.ratio
        );
        let stamp_ns =
            num(&["header", "stamp", "sec"]) * 1e9 + num(&["header", "stamp", "nanosec"]);
        assert_eq!(r.header.stamp.to_nanos(), stamp_ns as i64);
        assert!(rel(r.vertical.weighted_rms, a_w) < 1e-12);
        assert!(rel(r.roll.vdv, num(&["roll", "vdv"])) < 1e-12);
        if k > 0 {
            assert!(rel(r.vertical.ratio, ratio) < 1e-9, "window {k}");
            assert!(
                rel(r.point_ratio, num(&["point_ratio"])) < 1e-9,
                "window {k}"
            );
        }
        // Logged when the IMU message that closed it was.
        let closing = log
            .imu
            .iter()
            .find(|i| i.message.header.stamp == r.header.stamp);
        assert_eq!(closing.map(|i| i.log_time_ns), Some(*log_ns));
    }
    let out = da;
    let _ = std::fs::remove_dir_all(db);
    let topics: Vec<String> = dump(&out).into_iter().map(|m| m.0).collect();
    let count = |t: &str| topics.iter().filter(|x| *x == t).count();
    assert_eq!(count("/ride/measured"), 4);
    assert_eq!(count("/ride/measured/imu"), 45 * 200);
    let r = check(&out, &mut evaluator(), &s, 1e-9, 5).expect("check");
    assert!(r.passed() && r.measured == 4, "{r:?}");
    let o = Command::new(env!("CARGO_BIN_EXE_metro_ride"))
        .args(["replay", "--check"])
        .arg(&out)
        .output()
        .expect("run");
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{text}");
    assert!(
        text.contains("4 /ride/measured windows against the recorded IMU"),
        "{text}"
    );
    // One MTVV off by 1e-6: exactly that field fails.
    let mut altered = a.clone();
    altered.measured[2].1.vertical.mtvv *= 1.0 + 1e-6;
    let dir = tmp("synth_imu_altered");
    write_outputs(&altered, &log, &dir, &s).expect("write");
    let r = check(&dir, &mut evaluator(), &s, 1e-9, 3).expect("check");
    assert_eq!(r.failures, 1, "{r:?}");
    assert_eq!(r.worst[0].field, "/ride/measured[2].vertical.mtvv");
    for d in [bag, out, dir] {
        let _ = std::fs::remove_dir_all(d);
    }
}
