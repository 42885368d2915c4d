//! `metro_ride measure BAG`: the node's meter offline. A bag's floor-IMU messages
//! (`sensor_msgs/msg/Imu`) go through the same measured side the node runs
//! ([`crate::engine::measured`]), with the prediction made from the bag's own speed and load
//! (`std_msgs/msg/Float64`), and every window is printed: a table, or the `RideMeasured`
//! messages as JSON.
//!
//! The prediction follows the bag's inputs as the node's does: a new evaluation when the
//! speed moved by the node's speed threshold or the load by its load threshold (the defaults
//! of `config/node.yaml`), an input the model refuses skipped and counted. Messages are taken
//! in the bag's log-time order.

use std::path::Path;

use super::{load_config, print, usage, CliError};
use crate::bag::read::BagReader;
use crate::bag::BagError;
use crate::engine::measured::MeasuredSide;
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
    let settings = NodeSettings::from_parameters(&params, false, |n| n.to_string())
        .map_err(|e| usage(format!("--window: {e}")))?;
    let mut evaluator = Evaluator::new(load_config(args.config)?)?;
    let mut side = MeasuredSide::new(settings.measured)?;
    let mut inputs = Inputs::new(&settings);
    let mut windows = Vec::new();
    let mut imu_count = 0u64;
    for item in BagReader::open(args.bag)?.into_messages() {
        let msg = item?;
        let topic = msg.topic();
        if topic == args.imu_topic {
            let imu: Imu = decode(&msg.data, topic, msg.log_time_ns)?;
            imu_count += 1;
            if let (_, Some(window)) = side.on_imu(&imu, &settings.frame_id) {
                windows.push(window);
            }
        } else if topic == args.speed_topic || topic == args.load_topic {
            let value: Float64 = decode(&msg.data, topic, msg.log_time_ns)?;
            let is_speed = topic == args.speed_topic;
            if let Some(op) = inputs.offer(is_speed, value.data, &evaluator) {
                side.on_report(&evaluator.evaluate(op)?);
            }
        }
    }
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
        print(&table(&windows, imu_count, inputs.refused));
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

/// The operating point the bag's inputs set, and when it moved enough for a new evaluation.
struct Inputs {
    current: OperatingPoint,
    evaluated: Option<OperatingPoint>,
    speed_threshold: f64,
    load_threshold: f64,
    refused: u64,
}

impl Inputs {
    fn new(s: &NodeSettings) -> Inputs {
        Inputs {
            current: OperatingPoint {
                speed_m_per_s: s.initial_speed_m_per_s,
                load_fraction: s.initial_load_fraction,
            },
            evaluated: None,
            speed_threshold: s.thresholds.speed_m_per_s,
            load_threshold: s.thresholds.load_fraction,
            refused: 0,
        }
    }

    /// A speed (m/s) or load value; the point to evaluate when it moved past a threshold.
    fn offer(&mut self, is_speed: bool, value: f64, e: &Evaluator) -> Option<OperatingPoint> {
        let mut next = self.current;
        if is_speed {
            next.speed_m_per_s = value;
        } else {
            next.load_fraction = value;
        }
        if e.check(next).is_err() {
            self.refused += 1;
            return None;
        }
        self.current = next;
        let moved = match self.evaluated {
            None => true,
            Some(p) => {
                (p.speed_m_per_s - next.speed_m_per_s).abs() >= self.speed_threshold.max(1e-12)
                    || (p.load_fraction - next.load_fraction).abs()
                        >= self.load_threshold.max(1e-12)
            }
        };
        moved.then(|| {
            self.evaluated = Some(next);
            next
        })
    }
}

fn table(windows: &[RideMeasured], imu_count: u64, refused: u64) -> String {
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
        "{} windows from {imu_count} IMU messages; {refused} speed/load values the model refuses skipped\n",
        windows.len()
    ));
    out
}
