//! `metro_ride tyres` end to end on bags `metro_ride synth` writes: the planted tyre named and
//! sized from the floor and bogie IMUs, the table's flag, and the refusals that name the
//! argument or topic at fault.

use std::path::PathBuf;
use std::process::{Command, Output};

fn bag(name: &str, extra: &[&str]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("metro_ride_tyres_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = Command::new(env!("CARGO_BIN_EXE_metro_ride"))
        .args([
            "synth",
            "--speed-kmh",
            "45",
            "--duration",
            "120",
            "--then",
            "65:200",
        ])
        .args([
            "--then",
            "54:100",
            "--load",
            "0.6",
            "--rate",
            "200",
            "--radius-spread",
            "0.005",
        ])
        .args(["--seed", "41", "--out"])
        .arg(&dir)
        .args(extra)
        .output()
        .expect("run metro_ride synth");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    dir
}

fn tyres(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_metro_ride"))
        .arg("tyres")
        .args(args)
        .output()
        .expect("run metro_ride tyres")
}

#[test]
fn a_planted_tyre_is_named_and_sized_and_the_table_flags_it_alone() {
    // Tyre 6 of the CLI's 1-8 numbering: axle 3 right, 3× its out-of-roundness.
    let dir = bag(
        "planted",
        &[
            "--defect-wheel",
            "6",
            "--defect-factor",
            "3",
            "--bogie-imus",
        ],
    );
    let path = dir.to_str().expect("path");
    let out = tyres(&[path, "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    assert_eq!(
        json["sites"],
        serde_json::json!(["floor", "bogie_front", "bogie_rear"])
    );
    assert_eq!(json["worst_tyre"], 5, "{json:#}");
    let tyres = json["tyres"].as_array().expect("tyres");
    assert_eq!(tyres[5]["position"], "axle 3 right");
    let ratio = tyres[5]["ratio"][1].as_f64().expect("harmonic-2 ratio");
    assert!((ratio / 3.0 - 1.0).abs() < 0.25, "{ratio}");
    let flagged: Vec<usize> = (0..8).filter(|&p| tyres[p]["flagged"] == true).collect();
    assert_eq!(flagged, vec![5]);
    let reference = json["radius_reference"].as_array().expect("reference");
    assert!(reference.len() >= 4, "{json:#}");
    // The radii scatter as synth drew them: 8 offsets Δr/r ~ N(0, 0.005²) (--radius-spread)
    // have a sample standard deviation within [0.37, 1.71] σ with 99 % probability (χ² with 7
    // degrees of freedom, its 0.5 % and 99.5 % quantiles 0.99 and 20.3).
    let radii: Vec<f64> = tyres
        .iter()
        .filter_map(|t| t["relative_radius_m"].as_f64())
        .collect();
    assert_eq!(radii.len(), 8, "{json:#}");
    let mean = radii.iter().sum::<f64>() / 8.0;
    let sd = (radii.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / 7.0).sqrt();
    let sigma = 0.005 * 0.45;
    assert!((0.37..=1.71).contains(&(sd / sigma)), "{radii:?}: sd {sd}");
    let table = tyres_table(path);
    let flagged_rows: Vec<&str> = table
        .lines()
        .filter(|l| l.ends_with("OUT OF ROUND"))
        .collect();
    assert_eq!(flagged_rows.len(), 1, "{table}");
    assert!(flagged_rows[0].starts_with("axle 3 right"), "{table}");
    assert!(table.contains("most out of round: axle 3 right"), "{table}");
    let _ = std::fs::remove_dir_all(&dir);
}

fn tyres_table(path: &str) -> String {
    let out = tyres(&[path]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("utf-8")
}

#[test]
fn refusals_name_the_argument_or_topic() {
    let dir = bag("refusals", &[]);
    let path = dir.to_str().expect("path");
    for (args, needle) in [
        (
            vec![path, "--imu-topics", "/train/speed"],
            "--imu-topics /train/speed: not an IMU site",
        ),
        (
            vec![path, "--imu-topics", "/ride/measured/bogie_rear/imu"],
            "no topic /ride/measured/bogie_rear/imu",
        ),
        (
            vec![path, "--speed-topic", "/ride/measured/imu"],
            "/ride/measured/imu: is sensor_msgs/msg/Imu, not std_msgs/msg/Float64",
        ),
        (vec![path, "--span=-1"], "--span -1"),
        (vec![path, "--min-speed-kmh", "nan"], "--min-speed-kmh NaN"),
    ] {
        let out = tyres(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
