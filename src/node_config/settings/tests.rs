//! Unit tests of the node's settings: defaults, command-line and params-file values, remaps
//! and the refusals.

use super::*;
use crate::node_config::parameters::parameter_help;

fn parse(args: &[&str], demo: bool) -> Result<NodeSettings, SettingsError> {
    let a = RosArgs::parse(args.iter().copied(), DEFAULT_NODE_NAME).expect("args parse");
    NodeSettings::from_args(&a, demo)
}

fn ok(args: &[&str]) -> NodeSettings {
    parse(args, false).unwrap_or_else(|e| panic!("{e}"))
}

struct TempFile(PathBuf);
impl TempFile {
    fn new(tag: &str, text: &str) -> TempFile {
        let path = std::env::temp_dir().join(format!(
            "metro_ride_settings_{tag}_{}.yaml",
            std::process::id()
        ));
        std::fs::write(&path, text).expect("write temp file");
        TempFile(path)
    }
    fn path(&self) -> &str {
        self.0.to_str().expect("utf-8 temp path")
    }
}
impl Drop for TempFile {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

#[test]
fn defaults() {
    let s = ok(&[]);
    assert_eq!(s.fully_qualified_name(), "/metro_ride");
    assert_eq!(s.topics.speed, "/train/speed");
    assert_eq!(s.topics.load, "/train/load");
    assert_eq!(s.topics.clock, "/clock");
    assert_eq!(s.topics.comfort, "/ride/comfort");
    assert_eq!(s.topics.rms, "/ride/rms");
    assert_eq!(s.topics.modes, "/ride/modes");
    assert_eq!(s.topics.diagnostics, "/diagnostics");
    assert_eq!(s.topics.advice, "/ride/advice");
    assert_eq!(s.topics.exposure, "/ride/exposure");
    // The advice defaults are the library's (30-80 km/h every 0.5 km/h, ...).
    assert_eq!(s.advice, AdviceSettings::default());
    assert_eq!(s.exposure.limits, ExposureLimits::default());
    assert_eq!(
        s.exposure.schedule,
        ShiftSchedule::parse("04:00", 0.0).expect("04:00")
    );
    assert_eq!(s.timing.period, Duration::from_secs(1));
    assert_eq!(s.timing.min_interval, Duration::from_millis(100));
    assert_eq!(s.timing.stale_timeout, Duration::from_secs(3));
    assert_eq!(s.config_path, None);
    assert_eq!(s.initial_load_fraction, 1.0);
    assert!(!s.use_sim_time);
    assert_eq!(s.stdout_format, StdoutFormat::None);
    assert_eq!(s.demo.duration, None);
    assert!(s.demo.repeat);
    assert_eq!(s.values.len(), PARAMETERS.len());
    assert_eq!(
        parse(&[], true).map(|s| s.stdout_format).ok(),
        Some(StdoutFormat::Text)
    );
}

#[test]
fn command_line_parameters() {
    let s = ok(&[
        "--ros-args",
        "-p",
        "evaluation_rate_hz:=2.0",
        "-p",
        "max_evaluation_rate_hz:=50",
        "-p",
        "stale_timeout_s:=2",
        "-p",
        "speed_topic:=/sim/speed",
        "-p",
        "use_sim_time:=true",
        "-p",
        "stdout_format:=json",
        "-p",
        "demo_duration_s:=4.5",
    ]);
    assert_eq!(s.timing.period, Duration::from_millis(500));
    assert_eq!(s.timing.min_interval, Duration::from_millis(20));
    assert_eq!(s.timing.stale_timeout, Duration::from_secs(2));
    assert_eq!(s.topics.speed, "/sim/speed");
    assert!(s.use_sim_time);
    assert_eq!(s.stdout_format, StdoutFormat::Json);
    assert_eq!(s.demo.duration, Some(Duration::from_secs_f64(4.5)));
    assert_eq!(
        s.values.get("evaluation_rate_hz"),
        Some(&ParameterValue::Double(2.0))
    );
    // Given as an integer, kept as the double the parameter is.
    assert_eq!(
        s.values.get("stale_timeout_s"),
        Some(&ParameterValue::Double(2.0))
    );
    // An explicit stdout_format beats the --demo default.
    let d = parse(&["--ros-args", "-p", "stdout_format:=none"], true).expect("ok");
    assert_eq!(d.stdout_format, StdoutFormat::None);
}

#[test]
fn params_file_both_layouts() {
    let wildcard = TempFile::new(
        "wild",
        "/**:\n  ros__parameters:\n    load_topic: /car/load\n    evaluation_rate_hz: 4.0\n",
    );
    let s = ok(&["--ros-args", "--params-file", wildcard.path()]);
    assert_eq!(s.topics.load, "/car/load");
    assert_eq!(s.timing.period, Duration::from_millis(250));
    let named = TempFile::new(
        "named",
        "/metro_ride:\n  ros__parameters:\n    comfort_topic: comfort\n    frame_id: cab\n",
    );
    let s = ok(&["--ros-args", "--params-file", named.path()]);
    assert_eq!(s.topics.comfort, "/comfort");
    assert_eq!(s.frame_id, "cab");
    // -p beats the file.
    let s = ok(&[
        "--ros-args",
        "--params-file",
        named.path(),
        "-p",
        "frame_id:=floor",
    ]);
    assert_eq!(s.frame_id, "floor");
    // A file keyed to another node name does not apply to a renamed node.
    let s = ok(&[
        "--ros-args",
        "--params-file",
        named.path(),
        "-r",
        "__node:=other",
    ]);
    assert_eq!(s.frame_id, "operator_floor");
    assert_eq!(s.fully_qualified_name(), "/other");
}

#[test]
fn remaps_reach_the_topics() {
    let s = ok(&[
        "--ros-args",
        "-r",
        "__ns:=/car7",
        "-r",
        "__node:=ride",
        "-r",
        "/train/speed:=/odom/speed",
        "-r",
        "/ride/comfort:=comfort",
        "-r",
        "/clock:=/sim/clock",
        "-p",
        "rms_topic:=~/rms",
        "-p",
        "modes_topic:=modes",
    ]);
    assert_eq!(s.fully_qualified_name(), "/car7/ride");
    assert_eq!(s.topics.speed, "/odom/speed");
    assert_eq!(s.topics.load, "/train/load");
    assert_eq!(s.topics.comfort, "/car7/comfort");
    assert_eq!(s.topics.rms, "/car7/ride/rms");
    assert_eq!(s.topics.modes, "/car7/modes");
    assert_eq!(s.topics.clock, "/sim/clock");
    let s = ok(&[
        "--ros-args",
        "-r",
        "/ride/advice:=/car7/advice",
        "-p",
        "exposure_topic:=exposure",
    ]);
    assert_eq!(s.topics.advice, "/car7/advice");
    assert_eq!(s.topics.exposure, "/exposure");
}

#[test]
fn advice_and_exposure_parameters() {
    let s = ok(&[
        "--ros-args",
        "-p",
        "advice_min_speed_m_per_s:=5",
        "-p",
        "advice_max_speed_m_per_s:=20.0",
        "-p",
        "advice_step_m_per_s:=0.25",
        "-p",
        "resonance_harmonics:=3",
        "-p",
        "resonance_margin:=0.08",
        "-p",
        "exposure_shift_start:=06:30",
        "-p",
        "exposure_utc_offset_s:=-18000",
    ]);
    assert_eq!((s.advice.from_m_per_s, s.advice.to_m_per_s), (5.0, 20.0));
    assert_eq!((s.advice.step_m_per_s, s.advice.harmonics), (0.25, 3));
    assert_eq!(s.advice.resonance_margin, 0.08);
    assert_eq!(s.advice.speeds().len(), 61);
    assert_eq!(s.exposure.schedule.start_s_of_day, 6.5 * 3600.0);
    assert_eq!(s.exposure.schedule.utc_offset_s, -18000.0);
    // The model's speed limit bounds the range.
    assert!(s.check_against_model(25.0).is_ok());
    let e = s.check_against_model(18.0).expect_err("20 > 18");
    let msg = e.to_string();
    assert!(
        msg.contains("`advice_max_speed_m_per_s` = 20.0") && msg.contains("18"),
        "{msg}"
    );
}

#[test]
fn bad_values_name_the_parameter_and_value() {
    let cases: [(&str, &str); 28] = [
        ("evaluation_rate_hz:=0.0", "0.0"),
        ("evaluation_rate_hz:=-1.0", "-1.0"),
        ("evaluation_rate_hz:=.nan", "NaN"),
        ("evaluation_rate_hz:=5000.0", "5000.0"),
        ("evaluation_rate_hz:=fast", "\"fast\""),
        ("max_evaluation_rate_hz:=0.5", "0.5"),
        ("stale_timeout_s:=0", "0"),
        ("speed_change_threshold_m_per_s:=-0.1", "-0.1"),
        ("initial_load_fraction:=-1", "-1"),
        ("use_sim_time:=1", "1"),
        ("stdout_format:=xml", "\"xml\""),
        ("speed_topic:=bad name", "\"bad name\""),
        ("load_topic:=/a//b", "\"/a//b\""),
        ("demo_rate_hz:=0.0", "0.0"),
        ("advice_min_speed_m_per_s:=0.0", "0.0"),
        ("advice_max_speed_m_per_s:=5.0", "5.0"),
        ("advice_step_m_per_s:=-0.5", "-0.5"),
        ("advice_step_m_per_s:=0.001", "0.001"),
        ("advice_band_tolerance:=-0.1", "-0.1"),
        ("resonance_margin:=1.5", "1.5"),
        ("resonance_harmonics:=0", "0"),
        ("resonance_harmonics:=2.0", "2.0"),
        ("exposure_shift_start:=25:00", "\"25:00\""),
        ("exposure_shift_start:=6h", "\"6h\""),
        ("exposure_utc_offset_s:=90000", "90000"),
        ("exposure_caution_lower_m_per_s2:=0", "0"),
        ("exposure_caution_upper_m_per_s2:=0.3", "0.3"),
        ("advice_topic:=bad name", "\"bad name\""),
    ];
    for (arg, value) in cases {
        let name = arg.split(":=").next().unwrap_or_default();
        match parse(&["--ros-args", "-p", arg], false) {
            Err(e @ (SettingsError::Invalid { .. } | SettingsError::Type { .. })) => {
                let msg = e.to_string();
                assert!(msg.contains(&format!("`{name}`")), "{arg}: {msg}");
                assert!(msg.contains(value), "{arg}: {msg}");
            }
            other => panic!("{arg}: {other:?}"),
        }
    }
}

#[test]
fn unknown_parameters_are_refused() {
    match parse(&["--ros-args", "-p", "evaluaton_rate_hz:=2.0"], false) {
        Err(e @ SettingsError::Unknown { .. }) => {
            let msg = e.to_string();
            assert!(msg.contains("`evaluaton_rate_hz`") && msg.contains("evaluation_rate_hz"));
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn config_node_yaml_holds_every_default() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/config/node.yaml");
    let a = RosArgs::parse(["--ros-args", "--params-file", path], DEFAULT_NODE_NAME)
        .unwrap_or_else(|e| panic!("{e}"));
    let given = a.parameters(DEFAULT_NAMESPACE);
    for p in PARAMETERS {
        if p.name == "stdout_format" {
            // Left unset so that --demo defaults to text.
            assert_eq!(given.get(p.name), None);
            continue;
        }
        if p.name == "fleet.connect" {
            // Commented out: an empty list has no parameter type in a params file.
            assert_eq!(given.get(p.name), None);
            continue;
        }
        assert_eq!(given.get(p.name), Some(&p.default.to_value()), "{}", p.name);
    }
    assert_eq!(given.len(), PARAMETERS.len() - 2);
    let demo = NodeSettings::from_args(&a, true).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(demo.stdout_format, StdoutFormat::Text);
}

#[test]
fn help_lists_every_parameter() {
    let help = parameter_help();
    for p in PARAMETERS {
        assert!(help.contains(p.name), "{}", p.name);
    }
}
