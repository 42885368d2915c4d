//! The message types generated from `msg/` by `build.rs`: their RIHS01 type hashes against
//! hashes published for ROS 2 Jazzy, their bag schema text against rosbag2's concatenation rule
//! rebuilt here from the files, CDR round trips of sample values, and the `.msg` parser itself.
//!
//! Where the published hashes come from (GitHub repositories, path, commit):
//! * [J] `copper-project/copper-rs`, `components/payloads/cu_ros_payloads/all_rihs.md`
//!   (09fc8632bf2f767131bd40333d21a33a542fb20f): every RIHS01 of a ROS 2 Jazzy install;
//! * [P] `ros2/rclpy`, `rclpy/test/test_type_hash.py` (ba72a017a9a1f8d2a92e615cafed318d99f7576f):
//!   `std_msgs/msg/String`;
//! * [R] `ternaris/rosbags`, `tests/rosbags/typesys/test_hashing.py` and
//!   `tests/rosbags/rosbag2/test_storage_sqlite.py` (b7415a224910c813170d2b17a151f1971eba4fd0);
//! * [B] `ros2/rosbag2` (25304dd36e51cc0fbccf148fded2dd4ba5ccba35): the `topic_type_hash` of
//!   `/rosout` in `rosbag2_cpp/test/rosbag2_cpp/bags/only_topics.mcap`, and
//!   `type_description_hash` of `test_msgs/msg/Strings` in
//!   `rosbag2_tests/resources/mcap/bag_with_topics_and_service_events/metadata.yaml`;
//! * [H] computed with the `rosbags` package (0.11.9, tests/interop/requirements.txt) from its
//!   own ROS 2 Jazzy definitions: `get_typestore(Stores.ROS2_JAZZY).hash_rihs01(name)`;
//! * [W] the `type_hashes` of the `share/<package>/{msg,srv}/*.json` files rosidl installs, in the
//!   PyPI wheels `ros-type-description-interfaces`, `ros-service-msgs` and `ros-rcl-interfaces`
//!   2.3.0 (ROS 2 Kilted builds; these types are unchanged since Jazzy, whose GetTypeDescription
//!   hash [J] lists too).

#[path = "../build/msgdef.rs"]
#[allow(dead_code)]
mod msgdef;

use std::collections::BTreeSet;
use std::fmt::Debug;
use std::path::{Path, PathBuf};

use metro_ride::msg::*;
use ros2_client::builtin_interfaces::Time;
use serde::de::DeserializeOwned;
use serde::Serialize;

/// Public ROS 2 types, their fields as in their `.msg` files (comments left out: they do not
/// enter the hash), and the published hash.
const PUBLIC: &[(&str, &str, &str, &str)] = &[
    (
        "std_msgs/msg/String",
        "string data\n",
        "RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18",
        "[P], [J]",
    ),
    (
        "std_msgs/msg/Empty",
        "",
        "RIHS01_20b625256f32d5dbc0d04fee44f43c41e51c70d3502f84b4a08e7a9c26a96312",
        "[R], [J]",
    ),
    (
        "std_msgs/msg/Bool",
        "bool data\n",
        "RIHS01_feb91e995ff9ebd09c0cb3d2aed18b11077585839fb5db80193b62d74528f6c9",
        "[J]",
    ),
    (
        "std_msgs/msg/Byte",
        "byte data\n",
        "RIHS01_41e1a3345f73fe93ede006da826a6ee274af23dd4653976ff249b0f44e3e798f",
        "[R], [J]",
    ),
    (
        "std_msgs/msg/Char",
        "char data\n",
        "RIHS01_3ad2d04dd29ba19d04b16659afa3ccaedd691914b02a64e82e252f2fa6a586a9",
        "[J]",
    ),
    (
        "std_msgs/msg/MultiArrayDimension",
        "string label\nuint32 size\nuint32 stride\n",
        "RIHS01_5e773a60a4c7fc8a54985f307c7837aa2994252a126c301957a24e31282c9cbe",
        "[J]",
    ),
    (
        "std_msgs/msg/MultiArrayLayout",
        "MultiArrayDimension[] dim\nuint32 data_offset\n",
        "RIHS01_4c66e6f78e740ac103a94cf63259f968e48c617e7699e829b63c21a5cb50dac6",
        "[J]",
    ),
    (
        "std_msgs/msg/ByteMultiArray",
        "MultiArrayLayout layout\nbyte[] data\n",
        "RIHS01_972fec7f50ab3c1d06783c228e79e8a9a509021708c511c059926261ada901d4",
        "[R], [J]",
    ),
    (
        "geometry_msgs/msg/Accel",
        "Vector3 linear\nVector3 angular\n",
        "RIHS01_dc448243ded9b1fcbcca24aba0c22f013dae06c354ba2d849571c0a2a3f57ca0",
        "[R], [J]",
    ),
    (
        "rcl_interfaces/msg/Log",
        "uint8 DEBUG=10\nuint8 INFO=20\nuint8 WARN=30\nuint8 ERROR=40\nuint8 FATAL=50\n\
         builtin_interfaces/Time stamp\nuint8 level\nstring name\nstring msg\nstring file\n\
         string function\nuint32 line\n",
        "RIHS01_e28ce254ca8abc06abf92773b74602cdbf116ed34fbaf294fb9f81da9f318eac",
        "[B], [J]",
    ),
    (
        "test_msgs/msg/Strings",
        "string string_value\n\
         string string_value_default1 \"Hello world!\"\n\
         string string_value_default2 \"Hello'world!\"\n\
         string string_value_default3 'Hello\"world!'\n\
         string string_value_default4 'Hello\\'world!'\n\
         string string_value_default5 \"Hello\\\"world!\"\n\
         string STRING_CONST=\"Hello world!\"\n\
         string<=22 bounded_string_value\n\
         string<=22 bounded_string_value_default1 \"Hello world!\"\n\
         string<=22 bounded_string_value_default2 \"Hello'world!\"\n\
         string<=22 bounded_string_value_default3 'Hello\"world!'\n\
         string<=22 bounded_string_value_default4 'Hello\\'world!'\n\
         string<=22 bounded_string_value_default5 \"Hello\\\"world!\"\n",
        "RIHS01_eee55533636293ac7c94c62432eedb5777eb849847d2a17b4dcead8c4a20ab32",
        "[B]",
    ),
];

#[test]
fn rihs01_of_public_types_matches_the_published_hashes() {
    // Types the checked ones use, without a hash of their own here.
    let mut sources = vec![
        ("builtin_interfaces", "Time", "int32 sec\nuint32 nanosec\n"),
        (
            "geometry_msgs",
            "Vector3",
            "float64 x\nfloat64 y\nfloat64 z\n",
        ),
    ];
    for (name, text, _, _) in PUBLIC {
        let mut parts = name.split('/');
        let package = parts.next().unwrap_or_default();
        let ty = parts.next_back().unwrap_or_default();
        sources.push((package, ty, text));
    }
    let reg = msgdef::Registry::from_sources(sources).expect("definitions parse");
    let mut wrong = Vec::new();
    for (name, _, published, source) in PUBLIC {
        let ours = reg.type_hash(name).expect("known type");
        if ours != *published {
            wrong.push(format!(
                "{name}: ours {ours}, published {published} ({source})"
            ));
        }
    }
    assert!(wrong.is_empty(), "{wrong:#?}");
}

#[test]
fn shipped_ros2_types_have_their_published_jazzy_hashes() {
    // From [J], except where marked.
    let published = [
        (
            <Time as RosMessage>::TYPE_HASH,
            "RIHS01_b106235e25a4c5ed35098aa0a61a3ee9c9b18d197f398b0e4206cea9acf9c197",
        ),
        (
            Header::TYPE_HASH,
            "RIHS01_f49fb3ae2cf070f793645ff749683ac6b06203e41c891e17701b1cb597ce6a01",
        ),
        (
            Float64::TYPE_HASH,
            "RIHS01_705ba9c3d1a09df43737eb67095534de36fd426c0587779bda2bc51fe790182a",
        ),
        (
            Clock::TYPE_HASH,
            "RIHS01_692f7a66e93a3c83e71765d033b60349ba68023a8c689a79e48078bcb5c58564",
        ),
        (
            KeyValue::TYPE_HASH,
            "RIHS01_d68081eaa540288c5440753baecef0c4e16e81a5f78ad68902ded5100413bb42",
        ),
        (
            DiagnosticStatus::TYPE_HASH,
            "RIHS01_b0e3e692ea2d54a8af2f4ef1930e81556a2db55216b771f8a7d2724ed47bf0e4",
        ),
        (
            DiagnosticArray::TYPE_HASH,
            "RIHS01_5a8a36efb05fb25070fa0fb3810290c0e6cd4862b54a8fb975a1ee8dc55a333e",
        ),
        // [H]: the IMU input and what it nests.
        (
            Imu::TYPE_HASH,
            "RIHS01_7d9a00ff131080897a5ec7e26e315954b8eae3353c3f995c55faf71574000b5b",
        ),
        (
            Quaternion::TYPE_HASH,
            "RIHS01_8a765f66778c8ff7c8ab94afcc590a2ed5325a1d9a076ffff38fbce36f458684",
        ),
        (
            Vector3::TYPE_HASH,
            "RIHS01_cc12fe83e4c02719f1ce8070bfd14aecd40f75a96696a67a2a1f37f7dbb0765d",
        ),
        // [B], [J], [W]: `/rosout`.
        (
            <ros2_client::log::Log as RosMessage>::TYPE_HASH,
            "RIHS01_e28ce254ca8abc06abf92773b74602cdbf116ed34fbaf294fb9f81da9f318eac",
        ),
    ];
    for (ours, want) in published {
        assert_eq!(ours, want);
    }
    for m in MESSAGES {
        let hex = m.type_hash.strip_prefix("RIHS01_").expect("RIHS01 prefix");
        assert!(
            hex.len() == 64
                && hex
                    .bytes()
                    .all(|b| b.is_ascii_digit() || (b'a'..=b'f').contains(&b)),
            "{}: {}",
            m.type_name,
            m.type_hash
        );
    }
}

/// `(type name, .msg text)` of every file under `msg/`.
fn msg_files() -> Vec<(String, String)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("msg");
    let mut dirs: Vec<(String, PathBuf)> = vec![("ride_msgs".into(), root.join("msg"))];
    for entry in std::fs::read_dir(root.join("deps")).expect("msg/deps") {
        let entry = entry.expect("entry");
        dirs.push((
            entry.file_name().to_string_lossy().into(),
            entry.path().join("msg"),
        ));
    }
    let mut out = Vec::new();
    for (package, dir) in dirs {
        for entry in std::fs::read_dir(&dir).expect("msg dir") {
            let path = entry.expect("entry").path();
            if path.extension().is_some_and(|e| e == "msg") {
                let name = path
                    .file_stem()
                    .expect("stem")
                    .to_string_lossy()
                    .into_owned();
                let text = std::fs::read_to_string(&path).expect("readable");
                out.push((format!("{package}/msg/{name}"), text));
            }
        }
    }
    out
}

/// The nested types of a `.msg` text in field order, as `pkg/msg/Type`.
fn nested_types(package: &str, text: &str) -> Vec<String> {
    const PRIMITIVE: [&str; 15] = [
        "bool", "byte", "char", "int8", "uint8", "int16", "uint16", "int32", "uint32", "int64",
        "uint64", "float32", "float64", "string", "wstring",
    ];
    text.lines()
        .map(|l| l.split('#').next().unwrap_or("").trim())
        // A constant is `TYPE NAME=VALUE`; `=` in the type is a bound (`Range[<=1]`).
        .filter(|l| !l.is_empty() && !l.split_whitespace().nth(1).is_some_and(|n| n.contains('=')))
        .filter_map(|l| l.split_whitespace().next())
        .map(|t| t.split(['[', '<']).next().unwrap_or(t))
        .filter(|t| !PRIMITIVE.contains(t))
        .map(|t| match t.split('/').collect::<Vec<_>>().as_slice() {
            [name] => format!("{package}/msg/{name}"),
            [pkg, .., name] => format!("{pkg}/msg/{name}"),
            _ => unreachable!(),
        })
        .collect()
}

#[test]
fn schema_text_is_rosbag2s_concatenation_of_the_msg_files() {
    let files = msg_files();
    let text_of = |name: &str| -> &str {
        &files
            .iter()
            .find(|(n, _)| n == name)
            .unwrap_or_else(|| panic!("{name}"))
            .1
    };
    assert_eq!(
        MESSAGES.len(),
        files.len(),
        "one generated type per .msg file"
    );
    for m in MESSAGES {
        // The root text, then every nested type depth-first, each once, after a line of 80 `=`
        // and `MSG: pkg/msg/Type`.
        let mut want = String::new();
        let mut seen = BTreeSet::from([m.type_name.to_string()]);
        let mut stack = vec![m.type_name.to_string()];
        let mut first = true;
        fn push(out: &mut String, text: &str) {
            out.push_str(text);
            if !text.ends_with('\n') {
                out.push('\n');
            }
        }
        // Depth-first in field order: visit a type, then its nested types in order.
        while let Some(name) = stack.pop() {
            if !first {
                want.push_str(&format!("{}\nMSG: {name}\n", "=".repeat(80)));
            }
            first = false;
            let text = text_of(&name);
            push(&mut want, text);
            let package = name.split('/').next().unwrap_or_default();
            let fresh: Vec<String> = nested_types(package, text)
                .into_iter()
                .filter(|t| seen.insert(t.clone()))
                .collect();
            stack.extend(fresh.into_iter().rev());
        }
        assert_eq!(m.full_definition, want, "{}", m.type_name);
        assert_eq!(lookup(m.type_name), Some(m));
    }
    assert_eq!(Float64::FULL_DEFINITION, "float64 data\n");
    assert!(lookup("ride_msgs/msg/Nope").is_none());
}

fn round_trip<T>(sample: T)
where
    T: RosMessage + Serialize + DeserializeOwned + PartialEq + Debug + Default,
{
    let bytes = to_cdr(&sample).expect("serialises");
    let back: T = from_cdr(&bytes).expect("deserialises");
    assert_eq!(back, sample, "{}", T::TYPE_NAME);
    assert_ne!(
        sample,
        T::default(),
        "{}: the sample has values",
        T::TYPE_NAME
    );
}

fn header(n: i64) -> Header {
    Header {
        stamp: Time::from_nanos(1_700_000_000_123_456_789 + n),
        frame_id: format!("frame{n}"),
    }
}

fn axis(k: f64) -> AxisRms {
    AxisRms {
        overall_track: k + 0.01,
        overall_wheel: k + 0.02,
        overall_total: k + 0.03,
        weighted_track: k + 0.04,
        weighted_wheel: k + 0.05,
        weighted_total: k + 0.06,
        band_track: k + 0.07,
        band_wheel: k + 0.08,
        band_total: k + 0.09,
        overall_wheel_worst_case: k + 0.10,
        overall_total_worst_case: k + 0.11,
        weighted_wheel_worst_case: k + 0.12,
        weighted_total_worst_case: k + 0.13,
        band_wheel_worst_case: k + 0.14,
        band_total_worst_case: k + 0.15,
    }
}

fn mode(k: f64) -> Mode {
    Mode {
        label: format!("mode {k}"),
        natural_frequency: k,
        damped_frequency: k * 0.99,
        damping_ratio: 0.05 + k / 100.0,
    }
}

#[test]
fn sample_values_round_trip_through_cdr() {
    round_trip(header(1));
    round_trip(Float64 { data: -16.7 });
    round_trip(Clock {
        clock: Time::from_nanos(-1_500_000_000),
    });
    let kv = KeyValue {
        key: "speed".into(),
        value: "16.7 m/s é".into(),
    };
    round_trip(kv.clone());
    let status = DiagnosticStatus {
        level: DiagnosticStatus::WARN,
        name: "metro_ride".into(),
        message: "rejected input".into(),
        hardware_id: "mr73".into(),
        values: vec![kv.clone(), KeyValue::default()],
    };
    round_trip(status.clone());
    round_trip(DiagnosticArray {
        header: header(2),
        status: vec![status, DiagnosticStatus::default()],
    });
    round_trip(axis(1.0));
    round_trip(mode(2.3));
    round_trip(RideComfort {
        header: header(3),
        governing_weighted_rms: 0.7,
        comfort_class: RideComfort::FAIRLY_UNCOMFORTABLE,
        comfort_label: "fairly uncomfortable".into(),
        overlapping_labels: vec![
            "a little uncomfortable".into(),
            "fairly uncomfortable".into(),
        ],
        worst_case_governing_weighted_rms: 1.1,
        worst_case_comfort_class: RideComfort::UNCOMFORTABLE,
        worst_case_comfort_label: "uncomfortable".into(),
        speed: 16.7,
        load_fraction: 0.8,
        wheel_frequency: 10.4,
        stale_input: true,
    });
    round_trip(RideRms {
        header: header(4),
        vertical: axis(1.0),
        roll: axis(2.0),
        pitch: axis(3.0),
        point_vibration_total_value: 0.9,
        point_vibration_total_value_worst_case: 1.2,
        speed: 12.0,
        load_fraction: 1.0,
        wheel_frequency: 7.5,
    });
    round_trip(RideModes {
        header: header(5),
        load_fraction: 0.5,
        modes: vec![mode(1.0), mode(2.33), mode(4.6)],
    });
    round_trip(RideAdvice {
        header: header(6),
        load_fraction: 0.4,
        range_min_speed: 2.0,
        range_max_speed: 22.0,
        band_min_speed: 10.0,
        band_max_speed: 14.0,
        best_speed: 12.5,
        predicted_weighted_rms_best: 0.31,
        predicted_weighted_rms_band_max: 0.34,
        band_tolerance: 0.1,
        band_warning_free: true,
        current_speed: 13.0,
        predicted_weighted_rms_now: 0.32,
        in_band: true,
        wheel_frequency: 8.1,
        resonance_warning: true,
        resonance_margin: 0.05,
        excited_mode: mode(8.0),
        excited_mode_number: 7,
        excited_harmonic: 2,
        excitation_frequency: 16.2,
    });
    round_trip(RideExposure {
        header: header(7),
        period_start: Time::new(100, 5),
        exposure_duration: 3600.0,
        current_weighted_rms: 0.6,
        equivalent_weighted_rms: 0.55,
        a8: 0.39,
        health_zone: RideExposure::BELOW_CAUTION_ZONE,
        caution_zone_lower: 0.45,
        caution_zone_upper: 0.9,
        eu_level: RideExposure::BELOW_ACTION_VALUE,
        eu_action_value: 0.5,
        eu_limit_value: 1.15,
        time_to_action_value: 2000.0,
        time_to_limit_value: -1.0,
        axes: "z (Wk, k = 1)".into(),
    });
}

#[test]
fn cdr_layout_follows_the_msg_field_order() {
    // DiagnosticStatus: byte level, then four strings... (each a u32 count with the NUL, the
    // bytes, the NUL, aligned to 4 from the end of the encapsulation header), then KeyValue[].
    let status = DiagnosticStatus {
        level: DiagnosticStatus::STALE,
        name: "ab".into(),
        message: String::new(),
        hardware_id: "h".into(),
        values: vec![KeyValue {
            key: "k".into(),
            value: "v".into(),
        }],
    };
    let mut want = vec![0u8, 1, 0, 0];
    want.extend([3, 0, 0, 0]); // level, padding
    want.extend([3, 0, 0, 0, b'a', b'b', 0, 0]); // name, padding
    want.extend([1, 0, 0, 0, 0, 0, 0, 0]); // message "", padding
    want.extend([2, 0, 0, 0, b'h', 0, 0, 0]); // hardware_id, padding
    want.extend([1, 0, 0, 0]); // one KeyValue
    want.extend([2, 0, 0, 0, b'k', 0, 0, 0, 2, 0, 0, 0, b'v', 0]);
    assert_eq!(to_cdr(&status).expect("serialises"), want);
}

#[test]
fn constants_are_associated_consts_with_the_msg_values() {
    assert_eq!(
        [
            DiagnosticStatus::OK,
            DiagnosticStatus::WARN,
            DiagnosticStatus::ERROR,
            DiagnosticStatus::STALE
        ],
        [0u8, 1, 2, 3]
    );
    assert_eq!(RideComfort::NOT_UNCOMFORTABLE, 0u8);
    assert_eq!(RideComfort::EXTREMELY_UNCOMFORTABLE, 5u8);
    assert_eq!(RideExposure::ABOVE_CAUTION_ZONE, 2u8);
    assert_eq!(RideExposure::LIMIT_VALUE_REACHED, 2u8);
}

#[test]
fn the_parser_places_comments_and_rejects_bad_lines() {
    let text = "# The message.\n\
                \n\
                # Two fields.\n\
                float64 a\n\
                float64 b  # own\n\
                \n\
                uint8 K=3   # trailing\n\
                string S=has # inside\n\
                int32[<=4] bounded\n\
                string<=8 short_name 'x # y'\n";
    let def = msgdef::MsgDef::parse("p", "T", text).expect("parses");
    assert_eq!(def.doc, ["The message."]);
    let docs: Vec<(&str, Vec<String>)> = def
        .items
        .iter()
        .map(|i| (i.name.as_str(), i.doc.clone()))
        .collect();
    assert_eq!(docs[0], ("a", vec!["Two fields.".to_string()]));
    assert_eq!(docs[1], ("b", vec!["own".to_string()]));
    assert_eq!(docs[2], ("K", vec!["trailing".to_string()]));
    assert_eq!(def.items[3].constant.as_deref(), Some("has # inside"));
    assert_eq!(def.fields().count(), 4);

    for (bad, why) in [
        ("float64\n", "expected a name"),
        ("float64 X\n", "lower case"),
        ("uint8 lower=1\n", "upper case"),
        ("Foo/Bar/Baz q\n", "not of the form"),
        ("float64[ x\n", "closing"),
        ("float64 x\nint32 x\n", "twice"),
        ("float64[] A=1\n", "primitive scalar"),
        ("uint8 A=\n", "no value"),
        ("notatype x\n", "not a primitive"),
        ("int32[0] x\n", "bad size"),
    ] {
        let e = msgdef::MsgDef::parse("p", "T", bad).expect_err(bad);
        assert!(
            e.contains(why) && e.contains("p/msg/T.msg line"),
            "{bad:?}: {e}"
        );
    }
    let missing = msgdef::Registry::from_sources([("a", "A", "b/B x\n")]).expect_err("missing");
    assert!(missing.contains("b/msg/B"), "{missing}");
}

#[test]
fn msg_default_values_are_the_rust_defaults() {
    // geometry_msgs/Quaternion: `float64 x 0 … float64 w 1`, the identity, as ROS initialises it.
    let q = Quaternion::default();
    assert_eq!((q.x, q.y, q.z, q.w), (0.0, 0.0, 0.0, 1.0));
    assert_eq!(Imu::default().orientation, q);
    let v = Vector3::default();
    assert_eq!((v.x, v.y, v.z), (0.0, 0.0, 0.0));
}

#[test]
fn type_description_interfaces_and_its_service_have_the_hashes_of_the_package_json_files() {
    use metro_ride::msg::description::described;
    // [W]: every type_hashes entry of GetTypeDescription.json (which lists the service, its
    // three implicit types and everything they refer to).
    let published = [
        (
            "type_description_interfaces/srv/GetTypeDescription",
            "RIHS01_69b9c19c1021405984cc60dbbb1edceb147a6538b411d812ba6afabeed962cd5",
        ),
        (
            "builtin_interfaces/msg/Time",
            "RIHS01_b106235e25a4c5ed35098aa0a61a3ee9c9b18d197f398b0e4206cea9acf9c197",
        ),
        (
            "service_msgs/msg/ServiceEventInfo",
            "RIHS01_41bcbbe07a75c9b52bc96bfd5c24d7f0fc0a08c0cb7921b3373c5732345a6f45",
        ),
        (
            "type_description_interfaces/msg/Field",
            "RIHS01_c0b01379cd4226281285ccaf6be46653968f855f7c5e41614ff5d7a854efef7c",
        ),
        (
            "type_description_interfaces/msg/FieldType",
            "RIHS01_a70b6dd919645a03a3586f7f821defbc886ea3e531a1d95cc0f380a3973ccaa6",
        ),
        (
            "type_description_interfaces/msg/IndividualTypeDescription",
            "RIHS01_55c827d86c3c141bdd318fe6c22e11190e4d3b37c8f4f9751a084aa05ce96560",
        ),
        (
            "type_description_interfaces/msg/KeyValue",
            "RIHS01_274fe56bf14f33c7512e34c646a37579ee36779f745f049a9760763e817f0c42",
        ),
        (
            "type_description_interfaces/msg/TypeDescription",
            "RIHS01_739f2508c9fa3a6f330913ff5b9d25fb74159a077da71e1087f51a60c12a080b",
        ),
        (
            "type_description_interfaces/msg/TypeSource",
            "RIHS01_faeaec7596c04ecf5b6e99ad225e4c7cbb997ad5435f793526fb3984d011aae5",
        ),
        (
            "type_description_interfaces/srv/GetTypeDescription_Event",
            "RIHS01_491e3350e7a0b11918fb16a523cf01a22d76fdaa53c43b52164fea14aabb5612",
        ),
        (
            "type_description_interfaces/srv/GetTypeDescription_Request",
            "RIHS01_470f56ccbcf13d55c78c8b735fb12da03e639e5acded994426c89d94778d9e28",
        ),
        (
            "type_description_interfaces/srv/GetTypeDescription_Response",
            "RIHS01_648c49d976240861a482f961c5621ddd0d2135d8cce6f297a76d4f6376d93b75",
        ),
    ];
    let mut wrong = Vec::new();
    for (name, hash) in published {
        match described(name) {
            Some(d) if d.type_hash == hash => {}
            Some(d) => wrong.push(format!("{name}: ours {}, published {hash}", d.type_hash)),
            None => wrong.push(format!("{name}: not shipped")),
        }
    }
    assert!(wrong.is_empty(), "{wrong:#?}");
    // The service refers to the other eleven, as rosidl's description lists them.
    let service = described(published[0].0).expect("shipped");
    let mut others: Vec<&str> = published[1..].iter().map(|(n, _)| *n).collect();
    others.sort();
    assert_eq!(service.referenced, others.as_slice());
}

#[test]
fn description_defaults_are_pythons_str_of_the_parsed_value() {
    let text = "float64 a 1\nfloat64 b 1e16\nfloat32 c 0.00001\nfloat64 d -2.5\n\
                float64 e 123456.789\nbool f true\nbool g 0\nint32 h -7\nuint8 i 0\nfloat64 j\n";
    let reg = msgdef::Registry::from_sources([("p", "D", text)]).expect("parses");
    let fields = msgdef::field_descriptions(&reg.defs["p/msg/D"]).expect("described");
    let defaults: Vec<&str> = fields.iter().map(|f| f.default_value.as_str()).collect();
    assert_eq!(
        defaults,
        [
            "1.0",
            "1e+16",
            "1e-05",
            "-2.5",
            "123456.789",
            "True",
            "False",
            "-7",
            "0",
            ""
        ]
    );
    // A type without fields is described as rosidl generates it.
    let empty = msgdef::Registry::from_sources([("p", "E", "# nothing\n")]).expect("parses");
    let fields = msgdef::field_descriptions(&empty.defs["p/msg/E"]).expect("described");
    assert_eq!(fields.len(), 1);
    assert_eq!(
        (fields[0].name.as_str(), fields[0].type_id),
        ("structure_needs_at_least_one_member", 3)
    );
}

#[test]
fn a_srv_is_split_at_its_one_separator_line() {
    let reg = msgdef::Registry::from_files(
        [
            ("builtin_interfaces", "Time", "int32 sec\nuint32 nanosec\n"),
            (
                "service_msgs",
                "ServiceEventInfo",
                "uint8 event_type\nbuiltin_interfaces/Time stamp\nchar[16] client_gid\n\
                 int64 sequence_number\n",
            ),
        ],
        [("p", "S", "int32 a\n---\nstring b\n")],
    )
    .expect("parses");
    let names: Vec<&str> = reg.defs.keys().map(String::as_str).collect();
    assert_eq!(
        names,
        [
            "builtin_interfaces/msg/Time",
            "p/srv/S",
            "p/srv/S_Event",
            "p/srv/S_Request",
            "p/srv/S_Response",
            "service_msgs/msg/ServiceEventInfo"
        ]
    );
    assert_eq!(reg.defs["p/srv/S_Response"].fields().count(), 1);
    for (bad, why) in [
        ("int32 a\n", "has 0"),
        ("int32 a\n---\n---\n", "has 2"),
        ("int32 a\n---\nstring B\n", "p/srv/S.srv line 3"),
    ] {
        let e = msgdef::Registry::from_files([], [("p", "S", bad)]).expect_err(bad);
        assert!(e.contains(why), "{bad:?}: {e}");
    }
}
