//! `metro_ride synth`: a synthetic measured record ([`crate::synthetic`]) written to a rosbag2
//! MCAP bag with the crate's [`BagWriter`], as the car's floor IMU and the train's inputs would
//! be recorded: `/ride/measured/imu` (`sensor_msgs/msg/Imu`) at `--rate`, `/train/speed` (m/s)
//! and `/train/load` (`std_msgs/msg/Float64`) at `--input-rate`, every message's log time its
//! sample time. km/h only in the arguments. The history is `--speed-kmh`/`--duration` and the
//! `--then` stretches, or a bag's recorded inputs (`--inputs-from`); the inputs written are the
//! history's (for a bag: each stretch's mean speed), what the record was made from: the
//! record's own speed/load samples ([`crate::synthetic::Record::inputs`]), which its wheel
//! angles follow. With `--bogie-imus` each bogie's IMU is written too
//! (`/ride/measured/bogie_front/imu`, `/ride/measured/bogie_rear/imu`), with the floor IMU's
//! stamps and QoS.
//!
//! The IMU messages are [`crate::engine::synthetic_imu`]'s (absent axes and orientation
//! flagged there).

use std::path::Path;

use super::args::SynthArgs;
use super::{load_config, print, speed_m_per_s, usage, CliError};
use crate::bag::record::{BagWriter, Topic};
use crate::engine::synthetic_imu::{bogie_imu_message, imu_message, imu_topic, IMU_TOPIC};
use crate::evaluate::{Evaluator, OperatingPoint};
use crate::limits::show_number;
use crate::msg::{Float64, Imu};
use crate::node_config::qos;
use crate::response::ImuSite;
use crate::synthetic::{generate, Defect, History, Record, Segment, SynthSpec, TimedPoint};
use crate::units::KMH_PER_M_PER_S;

/// The input topics written (the node's defaults).
pub const SPEED_TOPIC: &str = "/train/speed";
pub const LOAD_TOPIC: &str = "/train/load";

/// Runs `metro_ride synth`.
pub fn run(args: &SynthArgs) -> Result<(), CliError> {
    let config = args
        .common
        .model
        .apply(load_config(args.common.config.as_deref())?);
    let config = match args.defect_wheel {
        Some(w) if (1..=8).contains(&w) => Defect {
            wheel: w - 1,
            oor_factor: args.defect_factor,
        }
        .apply(&config)?,
        Some(w) => return Err(usage(format!("--defect-wheel = {w}: must be 1-8"))),
        None => config,
    };
    let (history, start_ns) = match &args.inputs_from {
        Some(bag) => bag_history(bag, args)?,
        None => (history(args)?, start_time_ns(args.start_time)?),
    };
    let spec = SynthSpec {
        rate_hz: args.rate,
        seed: args.seed,
        radius_spread: args.radius_spread,
        input_rate_hz: args.input_rate,
        bogie_imus: args.bogie_imus,
        ..SynthSpec::default()
    };
    // --rate first: a bad --rate must not be blamed on --input-rate, which is checked
    // against it.
    crate::synthetic::RATE_HZ
        .check("--rate", args.rate)
        .map_err(|e| usage(e.to_string()))?;
    if !(args.input_rate > 0.0 && args.input_rate <= args.rate) {
        return Err(usage(format!(
            "--input-rate = {}: must be above 0 and at most --rate ({})",
            show_number(args.input_rate),
            show_number(args.rate)
        )));
    }
    let mut evaluator = Evaluator::new(config)?;
    let record = generate(&mut evaluator, &history, &spec)?;
    let counts = write_bag(&args.out, &record, start_ns)?;
    let imus = if record.bogies.is_some() {
        " on each of 3 IMUs (floor, front and rear bogie)"
    } else {
        ""
    };
    print(&format!(
        "wrote {} IMU samples{imus} ({:.1} s at {} Hz, {} segment(s), seed {}) and {} speed/load pairs to {}\n",
        counts.imu,
        history.duration_s(),
        args.rate,
        history.segments().len(),
        args.seed,
        counts.inputs,
        args.out.display()
    ));
    Ok(())
}

/// The first stretch from --speed-kmh/--duration/--load, then each --then KMH:SECONDS.
fn history(args: &SynthArgs) -> Result<History, CliError> {
    let load_fraction = args.common.load;
    let mut segments = vec![Segment {
        duration_s: args.duration,
        operating_point: OperatingPoint {
            speed_m_per_s: speed_m_per_s(&args.speed)?,
            load_fraction,
        },
    }];
    for text in &args.then {
        let bad = || usage(format!("--then {text}: expected KMH:SECONDS, e.g. 45:120"));
        let (kmh, seconds) = text.split_once(':').ok_or_else(bad)?;
        let kmh: f64 = kmh.trim().parse().map_err(|_| bad())?;
        let seconds: f64 = seconds.trim().parse().map_err(|_| bad())?;
        segments.push(Segment {
            duration_s: seconds,
            operating_point: OperatingPoint {
                speed_m_per_s: kmh / KMH_PER_M_PER_S,
                load_fraction,
            },
        });
    }
    Ok(History::new(segments)?)
}

/// The history of a bag's speed and load inputs (both held from the time both are known),
/// and the log time of its first input (ns).
fn bag_history(bag: &Path, args: &SynthArgs) -> Result<(History, u64), CliError> {
    let topics = [args.speed_topic.as_str(), args.load_topic.as_str()];
    let log = crate::bag::read_float64_topics(bag, &topics)?;
    let (mut speed, mut load) = (None, None);
    let mut series = Vec::new();
    let mut origin_ns = None;
    for s in &log.samples {
        match s.topic_index {
            0 => speed = Some(s.value),
            _ => load = Some(s.value),
        }
        if let (Some(speed_m_per_s), Some(load_fraction)) = (speed, load) {
            let origin = *origin_ns.get_or_insert(s.log_time_ns);
            series.push(TimedPoint {
                time_s: (s.log_time_ns - origin) as f64 * 1e-9,
                operating_point: OperatingPoint {
                    speed_m_per_s,
                    load_fraction,
                },
            });
        }
    }
    let end_s = series.last().map_or(0.0, |p| p.time_s);
    if !(end_s > 0.0) {
        return Err(usage(format!(
            "{}: no stretch with both {} and {} (need two or more samples after both are known)",
            bag.display(),
            topics[0],
            topics[1]
        )));
    }
    let history = History::from_series(&series, end_s, args.segment)?;
    Ok((history, origin_ns.unwrap_or(0)))
}

/// --start-time in ns; within what a ROS Time's int32 seconds hold.
fn start_time_ns(start_s: f64) -> Result<u64, CliError> {
    if !(start_s.is_finite() && (0.0..=2.0e9).contains(&start_s)) {
        return Err(usage(format!(
            "--start-time = {}: must be within [0, 2e9] s",
            show_number(start_s)
        )));
    }
    Ok((start_s * 1e9).round() as u64)
}

struct Written {
    imu: u64,
    inputs: u64,
}

/// The topics and their writers.
struct Topics {
    imu: Topic<Imu>,
    /// Front and rear bogie IMUs, when the record has them.
    bogies: Option<[Topic<Imu>; 2]>,
    speed: Topic<Float64>,
    load: Topic<Float64>,
}

fn write_bag(out: &Path, record: &Record, start_ns: u64) -> Result<Written, CliError> {
    let mut w = BagWriter::create(out)?;
    let input_qos = qos::bag_qos(&qos::input());
    let imu_qos = qos::bag_qos(&qos::imu_feed());
    let imu = w.add_topic(IMU_TOPIC, imu_qos)?;
    let speed = w.add_topic(SPEED_TOPIC, input_qos)?;
    let load = w.add_topic(LOAD_TOPIC, input_qos)?;
    // After the floor's and the inputs', so a bag without them is as before.
    let bogies = match record.bogies {
        Some(_) => {
            let [front, rear] = ImuSite::BOGIES;
            Some([
                w.add_topic(imu_topic(front), imu_qos)?,
                w.add_topic(imu_topic(rear), imu_qos)?,
            ])
        }
        None => None,
    };
    let topics = Topics {
        imu,
        bogies,
        speed,
        load,
    };
    let mut written = Written { imu: 0, inputs: 0 };
    let mut inputs = record.inputs.iter().peekable();
    for i in 0..record.len() {
        let t = record.time_s(i);
        while let Some(input) = inputs.next_if(|p| p.time_s <= t) {
            let at = start_ns + (input.time_s * 1e9).round() as u64;
            let op = input.operating_point;
            w.write(
                topics.speed,
                at,
                at,
                &Float64 {
                    data: op.speed_m_per_s,
                },
            )?;
            w.write(
                topics.load,
                at,
                at,
                &Float64 {
                    data: op.load_fraction,
                },
            )?;
            written.inputs += 1;
        }
        let at = start_ns + (t * 1e9).round() as u64;
        w.write(topics.imu, at, at, &imu_message(record, i, at))?;
        if let (Some(topics), Some(series)) = (&topics.bogies, &record.bogies) {
            for ((topic, series), site) in topics.iter().zip(series).zip(ImuSite::BOGIES) {
                w.write(*topic, at, at, &bogie_imu_message(series, site, i, at))?;
            }
        }
        written.imu += 1;
    }
    w.finish()?;
    Ok(written)
}
