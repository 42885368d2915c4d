//! `metro_ride measure BAG` on bags written by `metro_ride synth`: the node's meter offline.
//! A healthy record stays within the predicted worst case in every window; one wheel with four
//! times its out-of-roundness is a suspected defect after the hold time, with the harmonic that
//! carries it named (the same physics tests/measured.rs checks through the engine).

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

fn metro_ride(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_metro_ride"))
        .args(args)
        .output()
        .expect("run metro_ride")
}

fn synth_bag(name: &str, extra: &[&str]) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("metro_ride_measure_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = dir.to_str().expect("utf-8 path");
    let mut args = vec![
        "synth",
        "--speed-kmh",
        "60",
        "--duration",
        "80",
        "--seed",
        "7",
        "--out",
        out,
    ];
    args.extend_from_slice(extra);
    let o = metro_ride(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    dir
}

fn windows(bag: &Path) -> Vec<Value> {
    let o = metro_ride(&["measure", bag.to_str().expect("utf-8"), "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: Value = serde_json::from_slice(&o.stdout).expect("json");
    v.as_array().expect("an array").clone()
}

const OK: u64 = 0;
const DEFECT_SUSPECTED: u64 = 4;

#[test]
fn a_healthy_bag_stays_within_the_worst_case_and_a_worn_wheel_is_found() {
    let healthy = synth_bag("healthy", &[]);
    let w = windows(&healthy);
    assert!(w.len() >= 7, "{} windows", w.len());
    for m in &w {
        assert_eq!(m["status"], OK, "{}", m["status_text"]);
        let samples = m["sample_count"].as_u64().expect("count");
        assert!(
            (2000..=2001).contains(&samples),
            "{samples} samples in a 10 s window at 200 Hz"
        );
    }
    let table = metro_ride(&["measure", healthy.to_str().expect("utf-8")]);
    let text = String::from_utf8_lossy(&table.stdout);
    assert!(
        text.contains(&format!("{} windows from", w.len())),
        "{text}"
    );

    let worn = synth_bag("worn", &["--defect-wheel", "1", "--defect-factor", "4"]);
    let w = windows(&worn);
    let alarm = w
        .iter()
        .find(|m| m["status"] == DEFECT_SUSPECTED)
        .unwrap_or_else(|| {
            panic!(
                "no suspected defect: {:?}",
                w.iter().map(|m| &m["status_text"]).collect::<Vec<_>>()
            )
        });
    let ks: Vec<u64> = alarm["excess_harmonics"]
        .as_array()
        .expect("harmonics")
        .iter()
        .filter_map(Value::as_u64)
        .collect();
    assert!(ks.contains(&1) || ks.contains(&2), "{ks:?}");
    let _ = std::fs::remove_dir_all(&healthy);
    let _ = std::fs::remove_dir_all(&worn);
}

#[test]
fn a_bag_without_the_imu_topic_is_a_one_line_error() {
    let bag = synth_bag("no_imu", &[]);
    let o = metro_ride(&[
        "measure",
        bag.to_str().expect("utf-8"),
        "--imu-topic",
        "/nothing/here",
    ]);
    assert_eq!(o.status.code(), Some(2), "a refused input is exit 2");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("no message on /nothing/here"), "{err}");
    let _ = std::fs::remove_dir_all(&bag);
}

/// The polylines of an SVG (each one's number of points) and its text, parsed as XML.
fn svg_parts(path: &Path) -> (Vec<usize>, Vec<String>) {
    use quick_xml::events::Event;
    let text = std::fs::read_to_string(path).expect("the SVG");
    let mut reader = quick_xml::Reader::from_str(&text);
    let (mut polylines, mut texts) = (Vec::new(), Vec::new());
    loop {
        match reader
            .read_event()
            .unwrap_or_else(|e| panic!("not XML: {e}"))
        {
            Event::Empty(e) | Event::Start(e) if e.name().as_ref() == "polyline" => {
                let points = e
                    .try_get_attribute("points")
                    .expect("attribute")
                    .expect("a points attribute");
                let points = points.value.to_string();
                polylines.push(points.split_whitespace().count());
            }
            Event::Text(t) => texts.push(t.into_inner().trim().to_string()),
            Event::Eof => break,
            _ => {}
        }
    }
    (polylines, texts)
}

/// `--svg`: one panel per axis, each with the measured 1 s running rms and the predicted
/// expected and worst-case values, one point a second: an 80 s record at 200 Hz (stamps 0 to
/// 79.995 s) closes a second at 1, 2, ..., 79 s, so 9 series of 79 points (the legend's
/// samples are 2-point lines).
#[test]
fn the_svg_holds_each_axis_measured_against_predicted_over_time() {
    let bag = synth_bag("svg", &[]);
    let svg = bag.join("running_rms.svg");
    let o = metro_ride(&[
        "measure",
        bag.to_str().expect("utf-8"),
        "--svg",
        svg.to_str().expect("utf-8"),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (polylines, texts) = svg_parts(&svg);
    let series: Vec<usize> = polylines.iter().copied().filter(|&n| n > 2).collect();
    assert_eq!(series, vec![79; 9], "polylines {polylines:?}");
    for title in ["vertical (Wk)", "roll (We)", "pitch (We)"] {
        assert!(texts.iter().any(|t| t == title), "{title}: {texts:?}");
    }
    for legend in [
        "measured running rms (1 s)",
        "predicted (expected)",
        "predicted worst case",
    ] {
        assert_eq!(texts.iter().filter(|t| *t == legend).count(), 3, "{legend}");
    }
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("79 one-second points per series"), "{err}");
    let _ = std::fs::remove_dir_all(&bag);
}

/// `--en12299` on a 320 s record at 60 km/h, 200 Hz (stamps 0 to 319.995 s from the record's
/// start): 1 s blocks close at 1, ..., 319 s, so 315 continuous readings (5 to 319 s), 63
/// whole 5 s values, one zone of 60 and 3 left over. The synthetic IMU has no x or y
/// (docs/synthetic.md): C_Cx, C_Cy and N_MV are absent, never zero, with the lower bound
/// 6·a_ZP95; the prediction says x and y are not in the model. a_ZP95 is recomputed here from
/// the zone's readings at 5, 10, ..., 300 s by linear interpolation at (60 − 1)·0.95.
#[test]
fn en12299_on_a_synthetic_bag() {
    let bag =
        std::env::temp_dir().join(format!("metro_ride_measure_en12299_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&bag);
    let o = metro_ride(&[
        "synth",
        "--speed-kmh",
        "60",
        "--duration",
        "320",
        "--seed",
        "7",
        "--out",
        bag.to_str().expect("utf-8"),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = metro_ride(&[
        "measure",
        bag.to_str().expect("utf-8"),
        "--en12299",
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: Value = serde_json::from_slice(&o.stdout).expect("json");
    let readings = v["continuous"].as_array().expect("readings");
    assert_eq!(readings.len(), 315);
    let zones = v["zones"].as_array().expect("zones");
    assert_eq!(zones.len(), 1);
    assert_eq!(v["incomplete_zone_values"], 3);
    let zone = &zones[0];
    let start = zone["start_stamp_s"].as_f64().expect("start");
    assert_eq!(zone["end_stamp_s"].as_f64().expect("end") - start, 300.0);
    for r in readings {
        let c = &r["c_c_m_per_s2"];
        assert!(c["longitudinal"].is_null() && c["lateral"].is_null(), "{c}");
        assert!(c["vertical"].as_f64().expect("C_Cz") > 0.0);
    }
    let mut values: Vec<f64> = readings
        .iter()
        .filter(|r| {
            let t = r["end_stamp_s"].as_f64().expect("stamp") - start;
            t <= 300.0 && t % 5.0 == 0.0
        })
        .map(|r| r["c_c_m_per_s2"]["vertical"].as_f64().expect("C_Cz"))
        .collect();
    assert_eq!(values.len(), 60);
    values.sort_by(f64::total_cmp);
    let want = values[56] + 0.05 * (values[57] - values[56]);
    let p95 = zone["p95_m_per_s2"]["vertical"].as_f64().expect("a_ZP95");
    assert!((p95 / want - 1.0).abs() < 1e-12, "{p95} vs {want}");
    assert!(zone["mean_comfort"].is_null(), "no N_MV without x and y");
    let bound = zone["n_mv_lower_bound"].as_f64().expect("lower bound");
    assert!((bound / (6.0 * p95) - 1.0).abs() < 1e-12, "{bound}");
    let predicted = &zone["predicted"];
    assert_eq!(predicted["lateral"]["status"], "not_in_model");
    assert_eq!(predicted["longitudinal"]["status"], "not_in_model");
    let pz = &predicted["vertical"];
    assert_eq!(pz["status"], "predicted");
    let measured_ms = readings
        .iter()
        .map(|r| {
            r["c_c_m_per_s2"]["vertical"]
                .as_f64()
                .expect("C_Cz")
                .powi(2)
        })
        .sum::<f64>()
        / readings.len() as f64;
    eprintln!(
        "C_Cz rms over the record {:.4} m/s², predicted {:.4}; a_ZP95 {p95:.4}, predicted {:.4} (ν_eff {:.2})",
        measured_ms.sqrt(),
        pz["rms_m_per_s2"],
        pz["p95_m_per_s2"],
        pz["degrees_of_freedom"]
    );
    let table = metro_ride(&["measure", bag.to_str().expect("utf-8"), "--en12299"]);
    let text = String::from_utf8_lossy(&table.stdout);
    assert!(text.contains("315 readings"), "{text}");
    assert!(text.contains("not given: x, y absent"), "{text}");
    let _ = std::fs::remove_dir_all(&bag);
}
