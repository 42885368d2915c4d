//! `metro_ride measure BAG`: the node's meter offline. The bag's floor-IMU messages
//! (`sensor_msgs/msg/Imu`) and its speed and load (`std_msgs/msg/Float64`) go, in log-time
//! order, through the node's own engine ([`crate::engine::Engine`], on instants taken from the
//! log times), so the evaluations follow the node's rules (thresholds, rate cap, refusals) and
//! every window is the node's `RideMeasured`: printed as a table, or as JSON.

use std::cell::RefCell;
use std::path::Path;
use std::rc::Rc;
use std::time::{Duration, Instant};

use super::{load_config, print, usage, CliError};
use crate::bag::read::BagReader;
use crate::bag::BagError;
use crate::engine::input::InputKind;
use crate::engine::logging::NodeLog;
use crate::engine::outputs::{Fanout, Message, OutputError, Outputs, Record};
use crate::engine::Engine;
use crate::evaluate::{Evaluator, OperatingPoint};
use crate::msg::{from_cdr, Float64, Imu, RideMeasured, RosMessage};
use crate::node_config::settings::NodeSettings;

/// What `measure` reads and how it prints.
pub struct MeasureArgs<'a> {
    pub bag: &'a Path,
    pub config: Option<&'a Path>,
    pub imu_topic: &'a str,
    pub speed_topic: &'a str,
    pub load_topic: &'a str,
    pub window_s: Option<f64>,
    pub json: bool,
}

/// The bag's windows, measured against predicted.
pub fn run(args: &MeasureArgs<'_>) -> Result<(), CliError> {
    let mut params = std::collections::BTreeMap::new();
    if let Some(w) = args.window_s {
        params.insert(
            "measured_window_s".to_string(),
            ros2_client::ParameterValue::Double(w),
        );
    }
    let mut settings = NodeSettings::from_parameters(&params, false, |n| n.to_string())
        .map_err(|e| usage(format!("--window: {e}")))?;
    settings.topics.speed = args.speed_topic.to_string();
    settings.topics.load = args.load_topic.to_string();
    settings.topics.imu = args.imu_topic.to_string();
    let initial = OperatingPoint {
        speed_m_per_s: settings.initial_speed_m_per_s,
        load_fraction: settings.initial_load_fraction,
    };
    let evaluator = Evaluator::new(load_config(args.config)?)?;
    let windows = Rc::new(RefCell::new(Vec::new()));
    let mut outputs = Fanout::new();
    outputs.push(Box::new(Windows(Rc::clone(&windows))));
    let origin = Instant::now();
    let mut engine = Engine::starting_at(
        settings,
        evaluator,
        initial,
        NodeLog::quiet("measure"),
        outputs,
        origin,
    )?
    .without_wall_clock_values();
    let mut first_ns = None;
    let mut imu_count = 0u64;
    for item in BagReader::open(args.bag)?.into_messages() {
        let msg = item?;
        let first = *first_ns.get_or_insert(msg.log_time_ns);
        let now = origin + Duration::from_nanos(msg.log_time_ns.saturating_sub(first));
        let topic = msg.topic();
        if topic == args.imu_topic {
            let imu: Imu = decode(&msg.data, topic, msg.log_time_ns)?;
            imu_count += 1;
            engine.on_imu(Ok(imu), now);
        } else if topic == args.speed_topic || topic == args.load_topic {
            let value: Float64 = decode(&msg.data, topic, msg.log_time_ns)?;
            let kind = if topic == args.speed_topic {
                InputKind::Speed
            } else {
                InputKind::Load
            };
            engine.on_sample(kind, Ok(value), now);
        }
        engine.step(now);
    }
    let windows = windows.take();
    if imu_count == 0 {
        return Err(usage(format!(
            "{}: no message on {} (give the IMU topic with --imu-topic)",
            args.bag.display(),
            args.imu_topic
        )));
    }
    if args.json {
        print(&(serde_json::to_string_pretty(&windows)? + "\n"));
    } else {
        print(&table(&windows, imu_count));
    }
    Ok(())
}

fn decode<T: RosMessage + serde::de::DeserializeOwned>(
    data: &[u8],
    topic: &str,
    log_time_ns: u64,
) -> Result<T, BagError> {
    from_cdr::<T>(data).map_err(|e| BagError::Payload {
        topic: topic.to_owned(),
        log_time_ns,
        type_name: T::TYPE_NAME.into(),
        reason: e.to_string(),
    })
}

/// The sink that keeps the engine's measured windows.
struct Windows(Rc<RefCell<Vec<RideMeasured>>>);

impl Outputs for Windows {
    fn name(&self) -> &str {
        "measure"
    }

    fn published(&mut self, r: &Record<'_>) -> Result<(), OutputError> {
        if let Message::Measured(m) = r.message {
            self.0.borrow_mut().push(m.clone());
        }
        Ok(())
    }
}

fn table(windows: &[RideMeasured], imu_count: u64) -> String {
    let mut out = format!(
        "{:>8}  {:>6}  {:>7}  {:>9}  {:>9}  {:>9}  {:>6}  status\n",
        "end_s", "dur_s", "samples", "a_w m/s²", "pred", "worst", "ratio"
    );
    let t0 = windows.first().map_or(0.0, |w| {
        w.header.stamp.to_nanos() as f64 * 1e-9 - w.window_duration
    });
    for w in windows {
        let end = w.header.stamp.to_nanos() as f64 * 1e-9 - t0;
        out.push_str(&format!(
            "{end:8.1}  {:6.1}  {:7}  {:9.4}  {:9.4}  {:9.4}  {:6.3}  {}\n",
            w.window_duration,
            w.sample_count,
            w.vertical.weighted_rms,
            w.vertical.predicted_weighted_rms,
            w.vertical.predicted_worst_case_weighted_rms,
            w.vertical.ratio,
            w.status_text
        ));
    }
    out.push_str(&format!(
        "{} windows from {imu_count} IMU messages\n",
        windows.len()
    ));
    out
}
