//! `metro_ride synth` end to end: the bag reads back with the crate's reader, every IMU sample
//! is the library's record for the same seed (bit for bit: CDR carries f64 unchanged), the
//! stamps are the sample times, and the inputs follow the speed/load history.

use std::path::PathBuf;
use std::process::Command;

use metro_ride::bag::read_messages;
use metro_ride::evaluate::{Evaluator, OperatingPoint};
use metro_ride::msg::{from_cdr, Float64, Imu, RosMessage};
use metro_ride::params::Config;
use metro_ride::synthetic::{generate, History, Segment, SynthSpec};
use metro_ride::units::KMH_PER_M_PER_S;

const START_NS: u64 = 1_767_225_600_000_000_000;

fn out_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("metro_ride_synth_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn synth(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_metro_ride"))
        .arg("synth")
        .args(args)
        .output()
        .expect("run metro_ride")
}

struct Read {
    imu: Vec<(u64, Imu)>,
    /// Front and rear bogie IMUs.
    bogies: [Vec<(u64, Imu)>; 2],
    /// Each IMU topic's offered QoS (channel metadata), floor first.
    imu_qos: Vec<String>,
    speed: Vec<(u64, f64)>,
    load: Vec<(u64, f64)>,
}

fn read(dir: &PathBuf) -> Read {
    let mut out = Read {
        imu: Vec::new(),
        bogies: [Vec::new(), Vec::new()],
        imu_qos: Vec::new(),
        speed: Vec::new(),
        load: Vec::new(),
    };
    for m in read_messages(dir) {
        let m = m.unwrap_or_else(|e| panic!("{e}"));
        match m.topic() {
            topic @ ("/ride/measured/imu"
            | "/ride/measured/bogie_front/imu"
            | "/ride/measured/bogie_rear/imu") => {
                assert_eq!(m.schema_name(), Imu::TYPE_NAME);
                assert_eq!(m.channel.schema_text, Imu::FULL_DEFINITION);
                let imu: Imu = from_cdr(&m.data).expect("Imu CDR");
                assert_eq!(m.publish_time_ns, m.log_time_ns);
                let qos = m.channel.metadata.get("offered_qos_profiles").cloned();
                let qos = qos.expect("offered QoS");
                if !out.imu_qos.contains(&qos) {
                    out.imu_qos.push(qos);
                }
                match topic {
                    "/ride/measured/imu" => out.imu.push((m.log_time_ns, imu)),
                    "/ride/measured/bogie_front/imu" => out.bogies[0].push((m.log_time_ns, imu)),
                    _ => out.bogies[1].push((m.log_time_ns, imu)),
                }
            }
            "/train/speed" => out.speed.push((
                m.log_time_ns,
                from_cdr::<Float64>(&m.data).expect("cdr").data,
            )),
            "/train/load" => out.load.push((
                m.log_time_ns,
                from_cdr::<Float64>(&m.data).expect("cdr").data,
            )),
            other => panic!("unexpected topic {other}"),
        }
    }
    out
}

#[test]
fn the_bag_holds_the_librarys_record_with_its_stamps_and_inputs() {
    let dir = out_dir("constant");
    let dir_text = dir.to_string_lossy().to_string();
    let run = synth(&[
        "--speed-kmh",
        "60",
        "--duration",
        "20",
        "--rate",
        "200",
        "--load",
        "0.5",
        "--seed",
        "5",
        "--then",
        "45:10",
        "--out",
        &dir_text,
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let bag = read(&dir);
    let v1 = 60.0 / KMH_PER_M_PER_S;
    let v2 = 45.0 / KMH_PER_M_PER_S;
    let history = History::new(vec![
        Segment {
            duration_s: 20.0,
            operating_point: OperatingPoint {
                speed_m_per_s: v1,
                load_fraction: 0.5,
            },
        },
        Segment {
            duration_s: 10.0,
            operating_point: OperatingPoint {
                speed_m_per_s: v2,
                load_fraction: 0.5,
            },
        },
    ])
    .expect("history");
    let spec = SynthSpec {
        seed: 5,
        ..SynthSpec::default()
    };
    let mut evaluator = Evaluator::new(Config::mr73()).expect("evaluator");
    let record = generate(&mut evaluator, &history, &spec).expect("record");
    assert_eq!(bag.imu.len(), 6000);
    // No bogie IMUs unless asked.
    assert!(bag.bogies.iter().all(|b| b.is_empty()));
    assert_eq!(record.len(), 6000);
    for (i, (t, imu)) in bag.imu.iter().enumerate() {
        // 200 Hz: every sample time is a whole 5 ms.
        assert_eq!(*t, START_NS + 5_000_000 * i as u64);
        assert_eq!(imu.linear_acceleration.z, record.vertical_m_per_s2[i]);
        assert_eq!(imu.angular_velocity.x, record.roll_rate_rad_per_s[i]);
        // Right-handed about +y (y left) is nose-down; the record's pitch is nose-up.
        assert_eq!(imu.angular_velocity.y, -record.pitch_rate_rad_per_s[i]);
        assert_eq!(imu.orientation_covariance[0], -1.0);
        assert!(imu.linear_acceleration_covariance[0] > 0.0);
        assert_eq!(imu.header.frame_id, "operator_floor");
    }
    // 5 Hz for 30 s; each input at its time carries the stretch it falls in.
    assert_eq!(bag.speed.len(), 150);
    assert_eq!(bag.load.len(), 150);
    for (t, v) in &bag.speed {
        let s = (t - START_NS) as f64 * 1e-9;
        assert_eq!(*v, if s < 20.0 { v1 } else { v2 }, "speed at {s} s");
    }
    assert!(bag.load.iter().all(|(_, l)| *l == 0.5));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bogie_imus_are_written_beside_the_floor_imu_with_its_stamps() {
    let dir = out_dir("bogies");
    let run = synth(&[
        "--speed-kmh",
        "40",
        "--duration",
        "12",
        "--rate",
        "100",
        "--input-rate",
        "2",
        "--seed",
        "9",
        "--bogie-imus",
        "--out",
        &dir.to_string_lossy(),
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let bag = read(&dir);
    let history = History::constant(
        OperatingPoint {
            speed_m_per_s: 40.0 / KMH_PER_M_PER_S,
            load_fraction: 1.0,
        },
        12.0,
    )
    .expect("history");
    let spec = SynthSpec {
        rate_hz: 100.0,
        seed: 9,
        input_rate_hz: 2.0,
        bogie_imus: true,
        ..SynthSpec::default()
    };
    let mut evaluator = Evaluator::new(Config::mr73()).expect("evaluator");
    let record = generate(&mut evaluator, &history, &spec).expect("record");
    let bogies = record.bogies.as_ref().expect("bogie series");
    assert_eq!(bag.imu.len(), 1200);
    // The same QoS on all three IMU topics.
    assert_eq!(bag.imu_qos.len(), 1, "{:?}", bag.imu_qos);
    for ((messages, series), frame) in bag
        .bogies
        .iter()
        .zip(bogies)
        .zip(["front_bogie", "rear_bogie"])
    {
        assert_eq!(messages.len(), 1200, "{frame}");
        for (i, ((t, imu), (t_floor, _))) in messages.iter().zip(&bag.imu).enumerate() {
            assert_eq!(t, t_floor);
            assert_eq!(imu.header.stamp, bag.imu[i].1.header.stamp);
            assert_eq!(imu.header.frame_id, frame);
            assert_eq!(imu.linear_acceleration.z, series.vertical_m_per_s2[i]);
            assert_eq!(imu.angular_velocity.x, series.roll_rate_rad_per_s[i]);
            assert_eq!(imu.angular_velocity.y, -series.pitch_rate_rad_per_s[i]);
        }
    }
    // The floor is the library's too, and the inputs are the record's own samples at 2 Hz
    // (0 to 11.99 s: 24), the ones its wheel angles follow.
    assert!(bag
        .imu
        .iter()
        .enumerate()
        .all(|(i, (_, m))| m.linear_acceleration.z == record.vertical_m_per_s2[i]));
    assert_eq!(bag.speed.len(), 24);
    assert_eq!(record.inputs.len(), 24);
    for ((t, v), p) in bag.speed.iter().zip(&record.inputs) {
        assert_eq!(*t, START_NS + (p.time_s * 1e9).round() as u64);
        assert_eq!(*v, p.operating_point.speed_m_per_s);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_arguments_are_refused_with_the_value() {
    let dir = out_dir("bad");
    let dir_text = dir.to_string_lossy().to_string();
    for (args, says) in [
        (
            vec!["--speed-kmh", "60", "--defect-wheel", "0"],
            "--defect-wheel = 0",
        ),
        (vec!["--speed-kmh", "60", "--rate", "5"], "--rate = 5"),
        (vec!["--speed-kmh", "60", "--then", "45"], "--then 45"),
        (
            vec!["--speed-kmh", "60", "--duration=-3"],
            "duration_s = -3",
        ),
    ] {
        let mut all = args.clone();
        all.extend(["--out", &dir_text]);
        let run = synth(&all);
        assert_eq!(run.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&run.stderr);
        assert!(err.contains(says), "{args:?}: {err}");
    }
}

#[test]
fn a_bags_inputs_give_the_history_on_their_own_timeline() {
    let source = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/station_stop");
    let inputs = metro_ride::bag::read_float64_topics(&source, &["/train/speed", "/train/load"])
        .expect("inputs");
    let first_load = inputs
        .samples
        .iter()
        .find(|s| s.topic_index == 1)
        .expect("a load sample");
    let first_speed = inputs
        .samples
        .iter()
        .find(|s| s.topic_index == 0)
        .expect("a speed sample");
    // The history starts when both inputs are known, and ends at the last input.
    let origin = first_load.log_time_ns.max(first_speed.log_time_ns);
    let last = inputs.samples.last().expect("samples").log_time_ns;
    let dir = out_dir("from_bag");
    let run = synth(&[
        "--inputs-from",
        &source.to_string_lossy(),
        "--segment",
        "5",
        "--out",
        &dir.to_string_lossy(),
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let bag = read(&dir);
    let expected = ((last - origin) as f64 * 1e-9 * 200.0).round() as usize;
    assert_eq!(bag.imu.len(), expected);
    assert_eq!(bag.imu[0].0, origin);
    let loads: Vec<f64> = inputs
        .samples
        .iter()
        .filter(|s| s.topic_index == 1)
        .map(|s| s.value)
        .collect();
    assert!(bag.load.iter().all(|(_, l)| loads.contains(l)));
    let speeds: Vec<f64> = bag.speed.iter().map(|(_, v)| *v).collect();
    // station_stop brakes from 15 m/s, stands, and accelerates back: the stretches' means
    // cover that range and include the stop (to the round-off of a 50-term time mean, 1e-12).
    let eps = 1e-12;
    assert!(speeds.iter().any(|&v| v.abs() < eps), "{speeds:?}");
    assert!(
        speeds.iter().all(|&v| (-eps..=15.0 + eps).contains(&v)),
        "{speeds:?}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
