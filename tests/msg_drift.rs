//! Anti-drift test between the `.msg` files and the Rust message structs.
//!
//! For every shipped `.msg` file there must be a Rust type (and vice versa), and each Rust type
//! must match its file: `RosMessage::fields()` and `constants()` against the parsed definition,
//! and, decisively, the bytes ros2-client's CDR serialiser produces for a sample with distinct
//! values in every field must decode, through `msgdef::decode_cdr` (which knows only the `.msg`
//! text), to exactly the field names, order and values of the sample; re-encoding the decoded
//! value from the definition must give the same bytes. Negative cases show that reordered,
//! missing or retyped fields are caught.

use std::collections::BTreeSet;
use std::fmt::Debug;
use std::path::{Path, PathBuf};

use metro_ride::msg::definition::{self as msgdef, FieldType, Value, SOURCES};
use metro_ride::msg::*;
use ros2_client::builtin_interfaces::Time;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use serde_yaml_ng::Value as Yaml;

/// Checks one Rust type against its `.msg` definition; `Err` describes the first mismatch.
fn check<T>(sample: &T) -> Result<(), String>
where
    T: RosMessage + Serialize + DeserializeOwned + PartialEq + Debug,
{
    let name = T::TYPE_NAME;
    let def = T::definition().map_err(|e| e.to_string())?;
    let package = &def.type_name.package;

    // 1. The declared field list.
    let declared = T::fields();
    if declared.len() != def.fields.len() {
        return Err(format!(
            "{name}: fields() lists {} fields, the .msg has {}",
            declared.len(),
            def.fields.len()
        ));
    }
    for ((ty, fname), f) in declared.iter().zip(&def.fields) {
        let ty = FieldType::parse(ty, package).map_err(|e| format!("{name}.{fname}: {e}"))?;
        if *fname != f.name || ty != f.ty {
            return Err(format!(
                "{name}: fields() has `{ty} {fname}` where the .msg has `{} {}`",
                f.ty, f.name
            ));
        }
    }

    // 2. The constants.
    let consts = T::constants();
    if consts.len() != def.constants.len() {
        return Err(format!(
            "{name}: {} Rust constants, {} in the .msg",
            consts.len(),
            def.constants.len()
        ));
    }
    for ((ty, cname, value), c) in consts.iter().zip(&def.constants) {
        let ty = FieldType::parse(ty, package).map_err(|e| format!("{name}.{cname}: {e}"))?;
        let msg_value: i64 = c
            .value
            .parse()
            .map_err(|_| format!("{name}.{}: value `{}` is not an integer", c.name, c.value))?;
        if *cname != c.name || ty.base != c.ty || *value != msg_value {
            return Err(format!(
                "{name}: Rust constant `{ty} {cname}={value}`, .msg has `{} {}={}`",
                c.ty, c.name, c.value
            ));
        }
    }

    // 3. Serialise with ros2-client's CDR, decode by the .msg definition.
    let bytes = to_cdr(sample).map_err(|e| format!("{name}: serialise: {e}"))?;
    let (decoded, used) = msgdef::decode_cdr(name, &bytes).map_err(|e| e.to_string())?;
    if used != bytes.len() {
        return Err(format!(
            "{name}: the .msg layout covers {used} bytes, the struct wrote {}",
            bytes.len()
        ));
    }
    let expected = serde_yaml_ng::to_value(sample).map_err(|e| format!("{name}: to_value: {e}"))?;
    compare(&decoded, &expected, name)?;

    // 4. Encoding the decoded value by the definition gives the same bytes.
    let reencoded = msgdef::encode_cdr(name, &decoded).map_err(|e| e.to_string())?;
    if reencoded != bytes {
        return Err(format!(
            "{name}: schema-driven encoding differs from ros2-client's"
        ));
    }

    // 5. And ros2-client reads its own bytes back.
    let back: T = from_cdr(&bytes).map_err(|e| format!("{name}: deserialise: {e}"))?;
    if back != *sample {
        return Err(format!("{name}: round trip gave {back:?}"));
    }
    Ok(())
}

/// Compares a value decoded by the definition with the serde view of the Rust sample
/// (field names, order and values).
fn compare(v: &Value, y: &Yaml, path: &str) -> Result<(), String> {
    let mismatch = || {
        Err(format!(
            "{path}: .msg decoding gives {v:?}, the Rust value is {y:?}"
        ))
    };
    match (v, y) {
        (Value::Struct(fields), Yaml::Mapping(map)) => {
            let rust_names: Vec<String> = map
                .keys()
                .map(|k| k.as_str().unwrap_or("<non-string key>").to_string())
                .collect();
            let msg_names: Vec<&String> = fields.iter().map(|(n, _)| n).collect();
            if rust_names.iter().collect::<Vec<_>>() != msg_names {
                return Err(format!(
                    "{path}: Rust fields {rust_names:?}, .msg fields {msg_names:?}"
                ));
            }
            for ((n, fv), (_, fy)) in fields.iter().zip(map) {
                compare(fv, fy, &format!("{path}.{n}"))?;
            }
            Ok(())
        }
        (Value::Array(items), Yaml::Sequence(seq)) => {
            if items.len() != seq.len() {
                return mismatch();
            }
            for (i, (a, b)) in items.iter().zip(seq).enumerate() {
                compare(a, b, &format!("{path}[{i}]"))?;
            }
            Ok(())
        }
        (Value::String(a), Yaml::String(b)) if a == b => Ok(()),
        (Value::Bool(a), Yaml::Bool(b)) if a == b => Ok(()),
        (Value::Float64(a), Yaml::Number(n))
            if n.as_f64().map(f64::to_bits) == Some(a.to_bits()) =>
        {
            Ok(())
        }
        (Value::Float32(a), Yaml::Number(n)) if n.as_f64() == Some(f64::from(*a)) => Ok(()),
        (Value::Byte(a) | Value::Char(a) | Value::UInt8(a), Yaml::Number(n))
            if n.as_u64() == Some(u64::from(*a)) =>
        {
            Ok(())
        }
        (Value::UInt16(a), Yaml::Number(n)) if n.as_u64() == Some(u64::from(*a)) => Ok(()),
        (Value::UInt32(a), Yaml::Number(n)) if n.as_u64() == Some(u64::from(*a)) => Ok(()),
        (Value::UInt64(a), Yaml::Number(n)) if n.as_u64() == Some(*a) => Ok(()),
        (Value::Int8(a), Yaml::Number(n)) if n.as_i64() == Some(i64::from(*a)) => Ok(()),
        (Value::Int16(a), Yaml::Number(n)) if n.as_i64() == Some(i64::from(*a)) => Ok(()),
        (Value::Int32(a), Yaml::Number(n)) if n.as_i64() == Some(i64::from(*a)) => Ok(()),
        (Value::Int64(a), Yaml::Number(n)) if n.as_i64() == Some(*a) => Ok(()),
        _ => mismatch(),
    }
}

fn must(r: Result<(), String>) {
    if let Err(e) = r {
        panic!("{e}");
    }
}

// Samples: distinct values everywhere, strings of varied length (so padding before the next
// 8-byte field varies), arrays with zero, one and several elements.

fn header(sec: i32, nanosec: u32, frame: &str) -> Header {
    Header {
        stamp: Time::new(sec, nanosec),
        frame_id: frame.to_string(),
    }
}

fn axis(base: f64) -> AxisRms {
    AxisRms {
        overall_track: base + 0.01,
        overall_wheel: base + 0.02,
        overall_total: base + 0.03,
        weighted_track: base + 0.04,
        weighted_wheel: base + 0.05,
        weighted_total: base + 0.06,
        band_track: base + 0.07,
        band_wheel: base + 0.08,
        band_total: base + 0.09,
        overall_wheel_worst_case: base + 0.10,
        overall_total_worst_case: base + 0.11,
        weighted_wheel_worst_case: base + 0.12,
        weighted_total_worst_case: base + 0.13,
        band_wheel_worst_case: base + 0.14,
        band_total_worst_case: base + 0.15,
    }
}

fn ride_comfort() -> RideComfort {
    RideComfort {
        header: header(1_700_000_001, 123_456_789, "car_body"),
        governing_weighted_rms: 0.7125,
        comfort_class: RideComfort::FAIRLY_UNCOMFORTABLE,
        comfort_label: "fairly uncomfortable".into(),
        overlapping_labels: vec![
            "a little uncomfortable".into(),
            "fairly uncomfortable".into(),
        ],
        worst_case_governing_weighted_rms: 1.375,
        worst_case_comfort_class: RideComfort::UNCOMFORTABLE,
        worst_case_comfort_label: "uncomfortable".into(),
        speed: 22.5,
        load_fraction: 0.75,
        wheel_frequency: 7.957,
        stale_input: true,
    }
}

fn ride_rms() -> RideRms {
    RideRms {
        header: header(-5, 999_999_999, "x"),
        vertical: axis(1.0),
        roll: axis(2.0),
        pitch: axis(3.0),
        point_vibration_total_value: 4.25,
        point_vibration_total_value_worst_case: 4.75,
        speed: 5.5,
        load_fraction: 6.125,
        wheel_frequency: 7.0625,
    }
}

fn ride_modes() -> RideModes {
    RideModes {
        header: header(3, 4, "odd"),
        load_fraction: 0.5,
        modes: vec![
            Mode {
                label: "car vertical, bounce".into(),
                natural_frequency: 1.1,
                damped_frequency: 1.09,
                damping_ratio: 0.08,
            },
            Mode {
                label: "b".into(),
                natural_frequency: 9.83,
                damped_frequency: 9.8,
                damping_ratio: 0.011,
            },
            Mode {
                label: String::new(),
                natural_frequency: 30.5,
                damped_frequency: 30.25,
                damping_ratio: 0.125,
            },
        ],
    }
}

fn ride_advice() -> RideAdvice {
    RideAdvice {
        header: header(21, 22, "operator_floor"),
        load_fraction: 0.875,
        range_min_speed: 8.25,
        range_max_speed: 22.5,
        band_min_speed: 10.5,
        band_max_speed: 12.75,
        best_speed: 11.125,
        predicted_weighted_rms_best: 0.3125,
        predicted_weighted_rms_band_max: 0.34375,
        band_tolerance: 0.1,
        band_warning_free: true,
        current_speed: 17.75,
        predicted_weighted_rms_now: 0.625,
        in_band: false,
        wheel_frequency: 6.28125,
        resonance_warning: true,
        resonance_margin: 0.05,
        excited_mode: Mode {
            label: "bogie vertical (front/rear in phase)".into(),
            natural_frequency: 6.271,
            damped_frequency: 6.259,
            damping_ratio: 0.0606,
        },
        excited_mode_number: 8,
        excited_harmonic: 1,
        excitation_frequency: 6.28125,
    }
}

fn ride_exposure() -> RideExposure {
    RideExposure {
        header: header(31, 32, "op"),
        period_start: Time::new(1_700_000_000, 5),
        exposure_duration: 14_400.5,
        current_weighted_rms: 0.625,
        equivalent_weighted_rms: 0.5625,
        a8: 0.397_747,
        health_zone: RideExposure::BELOW_CAUTION_ZONE,
        caution_zone_lower: 0.45,
        caution_zone_upper: 0.9,
        eu_level: RideExposure::ACTION_VALUE_REACHED,
        eu_action_value: 0.5,
        eu_limit_value: 1.15,
        time_to_action_value: 7_372.8,
        time_to_limit_value: -1.0,
        axes: RideExposure::AXES.into(),
    }
}

fn diagnostic_array() -> DiagnosticArray {
    DiagnosticArray {
        header: header(11, 12, "diag"),
        status: vec![
            DiagnosticStatus {
                level: DiagnosticStatus::WARN,
                name: "metro_ride: input".into(),
                message: "speed stale".into(),
                hardware_id: "mr73".into(),
                values: vec![
                    KeyValue {
                        key: "age_s".into(),
                        value: "3.5".into(),
                    },
                    KeyValue {
                        key: "k".into(),
                        value: String::new(),
                    },
                ],
            },
            DiagnosticStatus {
                level: DiagnosticStatus::STALE,
                name: "n".into(),
                message: String::new(),
                hardware_id: "hw2".into(),
                values: vec![],
            },
        ],
    }
}

#[test]
fn every_rust_type_matches_its_msg_file() {
    must(check(&Time::new(1_700_000_123, 456_789)));
    must(check(&header(42, 7, "base_link")));
    must(check(&Float64 { data: -3.25 }));
    must(check(&Clock {
        clock: Time::new(100, 200),
    }));
    must(check(&KeyValue {
        key: "key".into(),
        value: "value!".into(),
    }));
    must(check(&diagnostic_array().status[0]));
    must(check(&diagnostic_array()));
    must(check(&axis(0.5)));
    must(check(&ride_comfort()));
    must(check(&ride_rms()));
    must(check(&ride_modes().modes[0]));
    must(check(&ride_modes()));
    must(check(&ride_advice()));
    must(check(&ride_exposure()));
    // A default advice: empty mode label, no warning.
    must(check(&RideAdvice::default()));
    // Empty arrays too.
    let mut empty = ride_comfort();
    empty.overlapping_labels.clear();
    empty.header.frame_id.clear();
    must(check(&empty));
}

/// The Rust types covered by the test above.
fn checked_types() -> BTreeSet<&'static str> {
    [
        <Time as RosMessage>::TYPE_NAME,
        Header::TYPE_NAME,
        Float64::TYPE_NAME,
        Clock::TYPE_NAME,
        KeyValue::TYPE_NAME,
        DiagnosticStatus::TYPE_NAME,
        DiagnosticArray::TYPE_NAME,
        AxisRms::TYPE_NAME,
        RideComfort::TYPE_NAME,
        RideRms::TYPE_NAME,
        Mode::TYPE_NAME,
        RideModes::TYPE_NAME,
        RideAdvice::TYPE_NAME,
        RideExposure::TYPE_NAME,
    ]
    .into_iter()
    .collect()
}

fn msg_files(dir: &Path, package: &str, out: &mut Vec<(String, PathBuf)>) {
    let entries = std::fs::read_dir(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    for entry in entries {
        let path = entry
            .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
            .path();
        if path.extension().is_some_and(|x| x == "msg") {
            let stem = path
                .file_stem()
                .and_then(|s| s.to_str())
                .unwrap_or_else(|| panic!("odd file name {}", path.display()));
            out.push((format!("{package}/msg/{stem}"), path));
        }
    }
}

/// Every `.msg` file on disk, as (`pkg/msg/Type`, path): `msg/msg/*.msg` (ride_msgs) and
/// `msg/deps/<pkg>/msg/*.msg`.
fn all_msg_files() -> Vec<(String, PathBuf)> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("msg");
    let mut out = Vec::new();
    msg_files(&root.join("msg"), "ride_msgs", &mut out);
    let deps = root.join("deps");
    for entry in std::fs::read_dir(&deps).unwrap_or_else(|e| panic!("{}: {e}", deps.display())) {
        let pkg_dir = entry.unwrap_or_else(|e| panic!("{e}")).path();
        let pkg = pkg_dir
            .file_name()
            .and_then(|s| s.to_str())
            .unwrap_or_else(|| panic!("odd dir {}", pkg_dir.display()))
            .to_string();
        msg_files(&pkg_dir.join("msg"), &pkg, &mut out);
    }
    out.sort();
    out
}

#[test]
fn every_msg_file_is_shipped_parsed_and_covered() {
    let files = all_msg_files();
    let on_disk: BTreeSet<String> = files.iter().map(|(t, _)| t.clone()).collect();
    let shipped: BTreeSet<String> = SOURCES
        .iter()
        .map(|(p, n, _)| format!("{p}/msg/{n}"))
        .collect();
    assert_eq!(on_disk, shipped, "msg files on disk vs msgdef::SOURCES");
    let checked: BTreeSet<String> = checked_types().into_iter().map(str::to_string).collect();
    assert_eq!(on_disk, checked, "msg files on disk vs Rust types checked");
    for (type_name, path) in &files {
        let text =
            std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let def = msgdef::lookup(type_name).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(def.text, text, "{type_name}: compiled-in text is stale");
        // Parses on its own too (not only through the registry).
        let (pkg, name) = (&def.type_name.package, &def.type_name.name);
        msgdef::MsgDef::parse(pkg, name, &text).unwrap_or_else(|e| panic!("{e}"));
    }
}

#[test]
fn cmake_and_package_list_every_ride_msg() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("msg");
    let cmake =
        std::fs::read_to_string(root.join("CMakeLists.txt")).unwrap_or_else(|e| panic!("{e}"));
    let listed: BTreeSet<String> = cmake
        .split('"')
        .filter(|s| s.starts_with("msg/") && s.ends_with(".msg"))
        .map(|s| {
            s.trim_start_matches("msg/")
                .trim_end_matches(".msg")
                .to_string()
        })
        .collect();
    let files: BTreeSet<String> = all_msg_files()
        .into_iter()
        .filter_map(|(t, _)| t.strip_prefix("ride_msgs/msg/").map(str::to_string))
        .collect();
    assert_eq!(
        listed, files,
        "rosidl_generate_interfaces list vs msg/msg/*.msg"
    );
    assert!(cmake.contains("DEPENDENCIES std_msgs builtin_interfaces"));
    let package =
        std::fs::read_to_string(root.join("package.xml")).unwrap_or_else(|e| panic!("{e}"));
    for needle in [
        "<package format=\"3\">",
        "<name>ride_msgs</name>",
        "<buildtool_depend>rosidl_default_generators</buildtool_depend>",
        "<depend>std_msgs</depend>",
        "<depend>builtin_interfaces</depend>",
        "<member_of_group>rosidl_interface_packages</member_of_group>",
    ] {
        assert!(package.contains(needle), "package.xml lacks {needle}");
    }
}

#[test]
fn full_definitions_hold_each_dependency_once() {
    let text = RideRms::full_definition().unwrap_or_else(|e| panic!("{e}"));
    let msg_lines: Vec<&str> = text.lines().filter(|l| l.starts_with("MSG: ")).collect();
    assert_eq!(
        msg_lines,
        [
            "MSG: std_msgs/msg/Header",
            "MSG: builtin_interfaces/msg/Time",
            "MSG: ride_msgs/msg/AxisRms"
        ]
    );
    assert!(text.starts_with(
        msgdef::lookup("ride_msgs/msg/RideRms")
            .map(|d| d.text.as_str())
            .unwrap_or("?")
    ));
    for line in text.lines().filter(|l| l.starts_with('=')) {
        assert_eq!(line, "=".repeat(80));
    }
    let modes = RideModes::full_definition().unwrap_or_else(|e| panic!("{e}"));
    assert!(modes.contains("MSG: ride_msgs/msg/Mode\n# One vibration mode"));
    assert_eq!(
        Float64::full_definition().ok().as_deref(),
        Some("float64 data\n")
    );
    // The new messages: Time appears once although RideExposure uses it twice.
    for (text, want) in [
        (
            RideAdvice::full_definition(),
            &[
                "MSG: std_msgs/msg/Header",
                "MSG: builtin_interfaces/msg/Time",
                "MSG: ride_msgs/msg/Mode",
            ][..],
        ),
        (
            RideExposure::full_definition(),
            &[
                "MSG: std_msgs/msg/Header",
                "MSG: builtin_interfaces/msg/Time",
            ][..],
        ),
    ] {
        let text = text.unwrap_or_else(|e| panic!("{e}"));
        let msg_lines: Vec<&str> = text.lines().filter(|l| l.starts_with("MSG: ")).collect();
        assert_eq!(msg_lines, want);
    }
}

// ---- The check has teeth: drifted structs are caught. ----

/// Mode with two fields swapped.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct SwappedMode {
    label: String,
    damped_frequency: f64,
    natural_frequency: f64,
    damping_ratio: f64,
}
impl RosMessage for SwappedMode {
    const TYPE_NAME: &'static str = "ride_msgs/msg/Mode";
    // Claims the right list: only the bytes give it away.
    fn fields() -> &'static [(&'static str, &'static str)] {
        Mode::fields()
    }
}

/// Mode missing its last field.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct ShortMode {
    label: String,
    natural_frequency: f64,
    damped_frequency: f64,
}
impl RosMessage for ShortMode {
    const TYPE_NAME: &'static str = "ride_msgs/msg/Mode";
    fn fields() -> &'static [(&'static str, &'static str)] {
        Mode::fields()
    }
}

/// Float64 sent as f32.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct NarrowFloat {
    data: f32,
}
impl RosMessage for NarrowFloat {
    const TYPE_NAME: &'static str = "std_msgs/msg/Float64";
    fn fields() -> &'static [(&'static str, &'static str)] {
        &[("float64", "data")]
    }
}

/// DiagnosticStatus with a wrong constant.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
struct BadConstStatus(DiagnosticStatus);
impl RosMessage for BadConstStatus {
    const TYPE_NAME: &'static str = "diagnostic_msgs/msg/DiagnosticStatus";
    fn fields() -> &'static [(&'static str, &'static str)] {
        DiagnosticStatus::fields()
    }
    fn constants() -> &'static [(&'static str, &'static str, i64)] {
        &[
            ("byte", "OK", 0),
            ("byte", "WARN", 1),
            ("byte", "ERROR", 3),
            ("byte", "STALE", 2),
        ]
    }
}

/// Right bytes, wrong declared list.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct MislabelledFloat {
    data: f64,
}
impl RosMessage for MislabelledFloat {
    const TYPE_NAME: &'static str = "std_msgs/msg/Float64";
    fn fields() -> &'static [(&'static str, &'static str)] {
        &[("float32", "data")]
    }
}

fn expect_drift(r: Result<(), String>, want: &str) {
    match r {
        Ok(()) => panic!("drift not detected (wanted `{want}`)"),
        Err(e) => assert!(e.contains(want), "wanted `{want}` in: {e}"),
    }
}

#[test]
fn drift_is_detected() {
    expect_drift(
        check(&SwappedMode {
            label: "m".into(),
            damped_frequency: 1.5,
            natural_frequency: 1.6,
            damping_ratio: 0.1,
        }),
        "ride_msgs/msg/Mode",
    );
    expect_drift(
        check(&ShortMode {
            label: "m".into(),
            natural_frequency: 1.6,
            damped_frequency: 1.5,
        }),
        "Mode",
    );
    expect_drift(check(&NarrowFloat { data: 1.5 }), "Float64");
    expect_drift(check(&BadConstStatus::default()), "ERROR");
    expect_drift(
        check(&MislabelledFloat { data: 1.5 }),
        "fields() has `float32 data`",
    );
}
