//! `metro_ride measure BAG`: the node's meter offline. The bag's floor-IMU messages
//! (`sensor_msgs/msg/Imu`) and its speed and load (`std_msgs/msg/Float64`) go, in log-time
//! order, through the node's own engine ([`crate::engine::Engine`], on instants taken from the
//! log times), so the evaluations follow the node's rules (thresholds, rate cap, refusals) and
//! every window is the node's `RideMeasured`: printed as a table, or as JSON. `--svg` draws
//! the 1 s running rms of each axis over the bag's time against the prediction in force
//! (expected and worst case): the library meter on the same samples, one point a second.

use std::cell::RefCell;
use std::path::Path;
use std::rc::Rc;
use std::time::{Duration, Instant};

use super::{load_config, print, usage, CliError};
use crate::bag::read::{Input, InputBag};
use crate::engine::input::InputKind;
use crate::engine::logging::NodeLog;
use crate::engine::measured::sample_of;
use crate::engine::outputs::{Fanout, Message, OutputError, Outputs, Record};
use crate::engine::Engine;
use crate::evaluate::{Evaluator, OperatingPoint};
use crate::meter::stream::StreamConfig;
use crate::meter::{AxisWindow, Meter, MeterConfig, Pushed};
use crate::msg::{AxisRms, Float64, Imu, RideMeasured, RideRms};
use crate::node_config::settings::NodeSettings;
use crate::plot::{panels_plot, Figure, Panel, Series};

/// What `measure` reads and how it prints.
pub struct MeasureArgs<'a> {
    pub bag: &'a Path,
    pub config: Option<&'a Path>,
    pub imu_topic: &'a str,
    pub speed_topic: &'a str,
    pub load_topic: &'a str,
    pub window_s: Option<f64>,
    pub json: bool,
    /// Draw the running rms against the prediction into this SVG file.
    pub svg: Option<&'a Path>,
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
    let trace_config = MeterConfig {
        stream: StreamConfig {
            gap_limit_s: settings.measured.gap_limit_s,
            ..StreamConfig::default()
        },
        ..MeterConfig::default()
    };
    let mut trace = Trace::new(Meter::new(trace_config)?);
    let seen = Rc::new(RefCell::new(Seen::default()));
    let mut outputs = Fanout::new();
    outputs.push(Box::new(Windows(Rc::clone(&seen))));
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
    let bag = open_checked(args)?;
    let counts = &bag.counts;
    if let Some(w) = counts.damage_warning() {
        eprintln!("measure: warning: {w}");
    }
    if counts.imu == 0 {
        return Err(usage(format!(
            "{}: no message on {} (give the IMU topic with --imu-topic)",
            args.bag.display(),
            args.imu_topic
        )));
    }
    let mut first_ns = None;
    let mut imu_count = 0u64;
    let mut stream = bag.inputs()?;
    for input in stream.by_ref() {
        let first = *first_ns.get_or_insert(input.log_time_ns());
        let since_first = input.log_time_ns().saturating_sub(first);
        let now = origin + Duration::from_nanos(since_first);
        match input {
            Input::Imu(m) => {
                imu_count += 1;
                let t_s = since_first as f64 * 1e-9;
                trace.push(&m.message, t_s, seen.borrow().latest_rms.as_ref());
                engine.on_imu(Ok(m.message), now);
            }
            Input::Float(s) => {
                let kind = match s.topic_index {
                    0 => InputKind::Speed,
                    _ => InputKind::Load,
                };
                engine.on_sample(kind, Ok(Float64 { data: s.value }), now);
            }
        }
        engine.step(now);
    }
    if let Some(dropped) = stream.undecodable().summary() {
        eprintln!("measure: warning: {dropped}");
    }
    let windows = seen.take().windows;
    if let Some(path) = args.svg {
        trace.draw(path)?;
        eprintln!(
            "measure: wrote {}: {} one-second points per series",
            path.display(),
            trace.points.len()
        );
    }
    if args.json {
        print(&(serde_json::to_string_pretty(&windows)? + "\n"));
    } else {
        print(&table(&windows, imu_count));
    }
    Ok(())
}

/// The bag's inputs, their topics distinct and of the right types (an error naming the topic
/// and its type otherwise).
fn open_checked(args: &MeasureArgs<'_>) -> Result<InputBag, CliError> {
    let topics = [args.speed_topic, args.load_topic, args.imu_topic];
    for (i, a) in topics.iter().enumerate() {
        if topics[..i].contains(a) {
            return Err(usage(format!(
                "--speed-topic, --load-topic and --imu-topic must differ; {a} is given twice"
            )));
        }
    }
    let bag = InputBag::open(args.bag, &topics[..2], Some(args.imu_topic))?;
    Ok(bag)
}

/// What the sink keeps: the measured windows and the latest prediction published.
#[derive(Default)]
struct Seen {
    windows: Vec<RideMeasured>,
    latest_rms: Option<RideRms>,
}

/// The sink that keeps the engine's measured windows and its latest `/ride/rms`.
struct Windows(Rc<RefCell<Seen>>);

impl Outputs for Windows {
    fn name(&self) -> &str {
        "measure"
    }

    fn published(&mut self, r: &Record<'_>) -> Result<(), OutputError> {
        match r.message {
            Message::Measured(m) => self.0.borrow_mut().windows.push(m.clone()),
            Message::Rms(m) => self.0.borrow_mut().latest_rms = Some(m.clone()),
            _ => {}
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

/// Running rms over the interval of [`Trace`]'s points.
const TRACE_INTERVAL_S: f64 = 1.0;

/// One axis at one point of the trace: the measured 1 s running rms and the prediction in force.
#[derive(Debug, Clone, Copy)]
struct AxisPoint {
    measured: f64,
    expected: f64,
    worst_case: f64,
}

impl AxisPoint {
    fn of(w: &AxisWindow, predicted: Option<&AxisRms>) -> AxisPoint {
        AxisPoint {
            measured: w.metrics.map_or(f64::NAN, |m| m.running_rms_at_end.linear),
            expected: predicted.map_or(f64::NAN, |p| p.weighted_total),
            worst_case: predicted.map_or(f64::NAN, |p| p.weighted_total_worst_case),
        }
    }
}

/// One point a second: its time (s from the bag's first message, by log time) and the axes.
#[derive(Debug, Clone, Copy)]
struct TracePoint {
    t_s: f64,
    vertical: AxisPoint,
    roll: AxisPoint,
    pitch: AxisPoint,
}

/// The library meter on the bag's IMU samples, closed every [`TRACE_INTERVAL_S`] of IMU stamps
/// to read the linear 1 s running rms at that instant (ISO 2631-1 6.3.1).
struct Trace {
    meter: Meter,
    start_s: Option<f64>,
    points: Vec<TracePoint>,
}

impl Trace {
    fn new(meter: Meter) -> Trace {
        Trace {
            meter,
            start_s: None,
            points: Vec::new(),
        }
    }

    /// One IMU message logged at `t_s`, with the prediction in force.
    fn push(&mut self, imu: &Imu, t_s: f64, predicted: Option<&RideRms>) {
        let sample = sample_of(imu);
        if let Pushed::Dropped { .. } = self.meter.push(sample) {
            return;
        }
        let start = *self.start_s.get_or_insert(sample.stamp_s);
        if sample.stamp_s - start < TRACE_INTERVAL_S {
            return;
        }
        self.start_s = Some(sample.stamp_s);
        let w = self.meter.close_window();
        self.points.push(TracePoint {
            t_s,
            vertical: AxisPoint::of(&w.vertical, predicted.map(|p| &p.vertical)),
            roll: AxisPoint::of(&w.roll, predicted.map(|p| &p.roll)),
            pitch: AxisPoint::of(&w.pitch, predicted.map(|p| &p.pitch)),
        });
    }

    /// One panel per axis: measured, expected and worst case over time.
    fn draw(&self, path: &Path) -> Result<(), CliError> {
        let t: Vec<f64> = self.points.iter().map(|p| p.t_s).collect();
        let columns: Vec<AxisColumns> = AXIS_PANELS
            .iter()
            .map(|panel| AxisColumns::of(&self.points, panel.pick))
            .collect();
        let panels: Vec<Panel<'_>> = AXIS_PANELS
            .iter()
            .zip(&columns)
            .map(|(panel, c)| Panel {
                figure: Figure {
                    title: panel.title,
                    x_label: "time (s)",
                    y_label: panel.unit,
                    log_x: false,
                    log_y: false,
                },
                series: vec![
                    Series {
                        name: "measured running rms (1 s)".into(),
                        x: &t,
                        y: &c.measured,
                    },
                    Series {
                        name: "predicted (expected)".into(),
                        x: &t,
                        y: &c.expected,
                    },
                    Series {
                        name: "predicted worst case".into(),
                        x: &t,
                        y: &c.worst_case,
                    },
                ],
            })
            .collect();
        Ok(panels_plot(path, &panels)?)
    }
}

/// One axis's panel: its title, the unit of its values and where its values are in a point.
struct AxisPanel {
    title: &'static str,
    unit: &'static str,
    pick: fn(&TracePoint) -> AxisPoint,
}

const AXIS_PANELS: [AxisPanel; 3] = [
    AxisPanel {
        title: "vertical (Wk)",
        unit: "a_w (m/s²)",
        pick: |p| p.vertical,
    },
    AxisPanel {
        title: "roll (We)",
        unit: "a_w (rad/s²)",
        pick: |p| p.roll,
    },
    AxisPanel {
        title: "pitch (We)",
        unit: "a_w (rad/s²)",
        pick: |p| p.pitch,
    },
];

/// One axis's three curves over the trace's points.
struct AxisColumns {
    measured: Vec<f64>,
    expected: Vec<f64>,
    worst_case: Vec<f64>,
}

impl AxisColumns {
    fn of(points: &[TracePoint], pick: fn(&TracePoint) -> AxisPoint) -> AxisColumns {
        let axis: Vec<AxisPoint> = points.iter().map(pick).collect();
        AxisColumns {
            measured: axis.iter().map(|a| a.measured).collect(),
            expected: axis.iter().map(|a| a.expected).collect(),
            worst_case: axis.iter().map(|a| a.worst_case).collect(),
        }
    }
}
