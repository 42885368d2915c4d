//! The `metro_ride` binary: each command runs, its JSON matches the library, errors are one line.

#[path = "common/bag_fixture.rs"]
mod bag_fixture;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use metro_ride::bag::{BagError, BagReader, RawMessage};

fn metro_ride(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_metro_ride"))
        .args(args)
        .output()
        .expect("run metro_ride")
}

#[test]
fn modes_table_lists_23_modes_with_thesis_values() {
    let out = metro_ride(&["modes"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        text.lines()
            .filter(|l| l
                .trim_start()
                .chars()
                .next()
                .is_some_and(|c| c.is_ascii_digit()))
            .count(),
        23
    );
    assert!(text.contains("car roll"));
}

#[test]
fn modes_json_has_every_mode_matched() {
    let out = metro_ride(&["modes", "--format", "json"]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    let modes = v["modes"].as_array().expect("modes");
    assert_eq!(modes.len(), 23);
    assert!(modes.iter().all(|m| m["difference_percent"]
        .as_f64()
        .is_some_and(|d| d.abs() < 5.0)));
}

#[test]
fn rms_json_equals_the_library() {
    let out = metro_ride(&[
        "rms",
        "--speed-m-per-s",
        "16.5",
        "--load",
        "0.9",
        "--format",
        "json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let cli: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    let mut e = metro_ride::evaluate::Evaluator::new(metro_ride::params::Config::mr73()).unwrap();
    let lib = e
        .evaluate(metro_ride::evaluate::OperatingPoint {
            speed_m_per_s: 16.5,
            load_fraction: 0.9,
        })
        .unwrap();
    assert_eq!(cli, serde_json::to_value(&lib).unwrap());
}

#[test]
fn frf_csv_has_a_column_per_output() {
    let out = metro_ride(&[
        "frf",
        "--dof",
        "z_c,theta_c",
        "--point",
        "5.38,0",
        "--from",
        "1",
        "--to",
        "3",
        "--step",
        "0.5",
    ]);
    let text = String::from_utf8_lossy(&out.stdout);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "freq_hz,z_c,theta_c,floor(5.38,0)");
    assert_eq!(lines.len(), 1 + 5);
}

#[test]
fn plots_are_written() {
    let dir = std::env::temp_dir().join(format!("metro_ride_cli_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let frf = dir.join("frf.svg");
    let psd = dir.join("psd.svg");
    let sweep = dir.join("sweep.svg");
    let csv = dir.join("psd.csv");
    assert!(
        metro_ride(&["frf", "--plot", frf.to_str().unwrap(), "--step", "0.1"])
            .status
            .success()
    );
    assert!(metro_ride(&[
        "psd",
        "--speed-kmh",
        "60",
        "--plot",
        psd.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap()
    ])
    .status
    .success());
    assert!(metro_ride(&[
        "sweep",
        "--speed-kmh",
        "40:80:10",
        "--plot",
        sweep.to_str().unwrap()
    ])
    .status
    .success());
    // Each figure is an SVG with its own x axis: frequency for the FRF and the PSD, speed for
    // the sweep.
    for (f, x_label) in [
        (&frf, "frequency (Hz)"),
        (&psd, "frequency (Hz)"),
        (&sweep, "speed (km/h)"),
    ] {
        let svg = std::fs::read_to_string(f).unwrap();
        assert!(svg.contains("<svg"), "{}: not an SVG", f.display());
        assert!(
            svg.contains(x_label),
            "{}: no x axis {x_label:?}",
            f.display()
        );
    }
    assert!(dir.join("psd_lines.csv").exists());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn errors_are_one_clear_line_and_non_zero() {
    for args in [
        vec!["rms", "--speed-kmh", "200"],
        vec!["modes", "--load", "3"],
        vec!["frf", "--dof", "z_q"],
        vec!["modes", "--config", "/nonexistent.yaml"],
    ] {
        let out = metro_ride(&args);
        assert!(!out.status.success(), "{args:?} succeeded");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(err.starts_with("metro_ride: error: "), "{err}");
    }
}

#[test]
fn help_explains_units() {
    let out = metro_ride(&["rms", "--help"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("km/h") && text.contains("m/s"));
}

#[test]
fn study_writes_its_outputs() {
    let dir = std::env::temp_dir().join(format!("metro_ride_cli_study_{}", std::process::id()));
    let out = metro_ride(&[
        "study",
        "--out",
        dir.to_str().expect("utf-8 path"),
        "--max-evaluations",
        "30",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("discrete optimum") && text.contains("continuous optimum"));
    // No progress bar when stderr is not a terminal.
    assert!(
        out.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for name in ["cases.csv", "study.json", "summary.md", "overview.svg"] {
        assert!(dir.join(name).exists(), "{name}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn advise_json_has_a_band_and_the_warning() {
    let out = metro_ride(&[
        "advise",
        "--load",
        "1.0",
        "--speed-kmh",
        "63.8",
        "--format",
        "json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    let (lo, hi) = (
        v["band_min_m_per_s"].as_f64().expect("lo"),
        v["band_max_m_per_s"].as_f64().expect("hi"),
    );
    assert!(30.0 / 3.6 - 1e-9 <= lo && lo <= hi && hi <= 80.0 / 3.6 + 1e-9);
    assert!(v["now"]["resonance"]["label"]
        .as_str()
        .is_some_and(|l| l.contains("bogie vertical")));
    let table = metro_ride(&["advise", "--load", "1.0", "--speed-kmh", "63.8"]);
    let text = String::from_utf8_lossy(&table.stdout);
    assert!(text.contains("recommended band") && text.contains("RESONANCE WARNING"));
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("metro_ride_cli_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// What identifies a message: topic, type, log and publish time, payload.
type Identity = (String, String, u64, u64, Vec<u8>);

/// The messages of a bag up to its end or its damage.
fn readable_messages(bag: &Path) -> (Vec<Identity>, Option<BagError>) {
    let reader = BagReader::open(bag).expect("open the bag");
    let mut messages = Vec::new();
    for item in reader.into_messages() {
        match item {
            Ok(m) => messages.push(identity(&m)),
            Err(e) => return (messages, Some(e)),
        }
    }
    (messages, None)
}

fn identity(m: &RawMessage) -> Identity {
    (
        m.topic().to_owned(),
        m.schema_name().to_owned(),
        m.log_time_ns,
        m.publish_time_ns,
        m.data.clone(),
    )
}

#[test]
fn bag_recover_saves_the_readable_prefix_of_a_truncated_bag() {
    let dir = scratch("truncated");
    let bag = bag_fixture::record(&dir, &bag_fixture::samples()).expect("record");
    let mcap = bag.finish().expect("finish").mcap_path;
    let bytes = std::fs::read(&mcap).expect("read the bag");
    // Cut mid-file, as a crash mid-recording leaves it: no summary, no footer.
    std::fs::write(&mcap, &bytes[..bytes.len() / 2]).expect("truncate");
    let (prefix, damage) = readable_messages(&dir);
    assert!(!prefix.is_empty(), "the first half holds complete chunks");
    assert!(damage.is_some(), "the cut is seen");

    let fixed = scratch("recovered");
    let out = metro_ride(&[
        "bag",
        "recover",
        dir.to_str().expect("utf-8 path"),
        fixed.to_str().expect("utf-8 path"),
    ]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        BagReader::open(&fixed).expect("open").is_indexed(),
        "finished"
    );
    let (recovered, err) = readable_messages(&fixed);
    assert!(err.is_none(), "{err:?}");
    assert_eq!(recovered, prefix);

    // The output says where the source broke, how many messages were saved, and per topic.
    let first = text.lines().next().unwrap_or_default();
    assert!(
        first.contains(&dir.display().to_string()) && first.contains("damaged at byte"),
        "{text}"
    );
    assert!(
        text.contains(&format!("recovered {} messages into ", prefix.len())),
        "{text}"
    );
    let mut counts: BTreeMap<&str, usize> = BTreeMap::new();
    for m in &prefix {
        *counts.entry(m.0.as_str()).or_default() += 1;
    }
    for (topic, n) in counts {
        assert!(
            text.contains(&format!("  {topic}: {n}\n")),
            "{topic}: {text}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&fixed);
}

#[test]
fn bag_recover_of_a_missing_bag_exits_1_naming_it() {
    let missing = scratch("no_such_bag");
    let fixed = scratch("not_written");
    let out = metro_ride(&[
        "bag",
        "recover",
        missing.to_str().expect("utf-8 path"),
        fixed.to_str().expect("utf-8 path"),
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(
        err.starts_with("metro_ride: error: ") && err.contains(&missing.display().to_string()),
        "{err}"
    );
    assert!(
        !fixed.exists(),
        "nothing written for a bag that cannot be read"
    );
}

/// `meter-csv` on a 30 s, 200 Hz record of a 4 Hz, 1 m/s² vertical sine on gravity (roll and
/// pitch columns empty: absent): the window after 10 s of settling has the Wk-weighted rms
/// |Wk(4 Hz)|/√2 within the filter's 2 % design bound at 200 Hz (docs/meter.md), and the
/// rotational axes are absent.
#[test]
fn meter_csv_reports_the_window_as_json() {
    let dir = scratch("meter_csv");
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("samples.csv");
    let mut text =
        String::from("stamp_s,vertical_m_per_s2,roll_rate_rad_per_s,pitch_rate_rad_per_s\n");
    for i in 0..6000 {
        let t = i as f64 / 200.0;
        let a = 9.81 + (std::f64::consts::TAU * 4.0 * t).sin();
        text += &format!("{t},{a},,\n");
    }
    std::fs::write(&csv, text).unwrap();
    let out = metro_ride(&["meter-csv", csv.to_str().unwrap(), "--settle-s", "10"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    let rms = v["window"]["vertical"]["metrics"]["weighted_rms"]
        .as_f64()
        .unwrap();
    let expected = metro_ride::comfort::Weighting::Wk.magnitude(4.0) / 2f64.sqrt();
    assert!((rms / expected - 1.0).abs() < 0.02, "{rms} vs {expected}");
    assert!(v["window"]["roll"]["metrics"].is_null());
    assert_eq!(v["window"]["roll"]["counts"]["absent"], 4000);
    assert_eq!(v["settling"]["vertical"]["metrics"]["sample_count"], 1999);
}

/// A field that is no number is an error naming the file's line, the column and the text.
#[test]
fn meter_csv_names_the_bad_field() {
    let dir = scratch("meter_csv_bad");
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("bad.csv");
    let text = "stamp_s,vertical_m_per_s2,roll_rate_rad_per_s,pitch_rate_rad_per_s\n0,9.81,0,0\n0.005,9.8x,0,0\n";
    std::fs::write(&csv, text).unwrap();
    let out = metro_ride(&["meter-csv", csv.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("line 3: vertical_m_per_s2 is not a number: \"9.8x\""),
        "{err}"
    );
}

#[test]
fn psd_of_a_body_peaks_at_its_mode_and_refuses_a_missing_dof() {
    let out = metro_ride(&[
        "psd",
        "--speed-kmh",
        "60",
        "--body",
        "front-bogie",
        "--axis",
        "pitch",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.starts_with("PSD of the track response of phi_bF"),
        "{text}"
    );
    // The listed peaks ("  4.60 Hz: 3.8429e-2 (rad/s²)²/Hz, 80.8 dB"), before the wheel lines.
    let peaks: Vec<(f64, f64)> = text
        .lines()
        .take_while(|l| !l.starts_with("wheel lines"))
        .filter_map(|l| {
            let (f, rest) = l.trim().split_once(" Hz: ")?;
            let value = rest.split_whitespace().next()?;
            Some((f.parse().ok()?, value.parse().ok()?))
        })
        .collect();
    let highest = peaks
        .iter()
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map(|p| p.0)
        .expect("a peak");
    // Sec. 4.3: the bogie pitch PSD has its single large peak at the bogie pitch mode; ours
    // within that resonance's half-power half-width.
    let mut e = metro_ride::evaluate::Evaluator::new(metro_ride::params::Config::mr73()).unwrap();
    let modes = e.modes(1.0).unwrap();
    let pitch = modes
        .iter()
        .find(|m| m.family == metro_ride::modal::Family::BogiePitch)
        .expect("a bogie pitch mode");
    assert!(
        (highest - pitch.damped_frequency_hz).abs()
            <= pitch.damping_ratio * pitch.natural_frequency_hz,
        "peak {highest} Hz, mode {} Hz",
        pitch.damped_frequency_hz
    );
    // Without the flags: the operator-point output as before.
    let plain = metro_ride(&["psd", "--speed-kmh", "60"]);
    assert!(String::from_utf8_lossy(&plain.stdout).starts_with("PSD of the track response on "));
    // The car has no lateral DOF, and there is no fifth axle: refused, non-zero.
    let lateral = metro_ride(&[
        "psd",
        "--speed-kmh",
        "60",
        "--body",
        "car",
        "--axis",
        "lateral",
    ]);
    assert!(!lateral.status.success());
    assert!(
        String::from_utf8_lossy(&lateral.stderr).contains("no lateral motion of the car"),
        "{}",
        String::from_utf8_lossy(&lateral.stderr)
    );
    let axle5 = metro_ride(&["psd", "--speed-kmh", "60", "--body", "axle5"]);
    assert!(!axle5.status.success());
}
