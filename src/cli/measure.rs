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
use crate::compare::en12299::{predict, AxisPrediction, PredictedEn12299};
use crate::engine::input::InputKind;
use crate::engine::logging::NodeLog;
use crate::engine::measured::{linear_sample_of, sample_of};
use crate::engine::outputs::{Fanout, Message, OutputError, Outputs, Record};
use crate::engine::Engine;
use crate::evaluate::{Evaluator, OperatingPoint};
use crate::meter::en12299::{Axis, ContinuousComfort, En12299Counts, En12299Meter, PerAxis, Zone};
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
    /// EN 12299 comfort instead of the RideMeasured windows.
    pub en12299: bool,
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
    if args.en12299 {
        return run_en12299(args, &settings);
    }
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

/// `measure --en12299`'s JSON: the measured EN 12299 values, each zone with its prediction.
#[derive(Debug, serde::Serialize)]
struct En12299Output {
    rate_hz: Option<f64>,
    refused_rate_hz: Option<f64>,
    counts: En12299Counts,
    continuous: Vec<ContinuousComfort>,
    zones: Vec<ZoneOutput>,
    incomplete_zone_values: usize,
}

/// One zone, the operating points it held and the prediction at their mean.
#[derive(Debug, serde::Serialize)]
struct ZoneOutput {
    #[serde(flatten)]
    measured: Zone,
    operating_point: ZoneOperatingPoint,
    /// None with `prediction_error` when the model refuses the operating point.
    predicted: Option<PredictedEn12299>,
    prediction_error: Option<String>,
}

/// The speed and load samples logged during a zone (the last ones before it if none).
#[derive(Debug, Clone, Copy, serde::Serialize)]
struct ZoneOperatingPoint {
    mean_speed_m_per_s: f64,
    min_speed_m_per_s: f64,
    max_speed_m_per_s: f64,
    mean_load_fraction: f64,
}

/// Speed and load samples since the last zone closed.
struct OperatingPoints {
    latest: OperatingPoint,
    speed_sum: f64,
    speed_count: u64,
    min_speed: f64,
    max_speed: f64,
    load_sum: f64,
    load_count: u64,
}

impl OperatingPoints {
    fn new(latest: OperatingPoint) -> OperatingPoints {
        OperatingPoints {
            latest,
            speed_sum: 0.0,
            speed_count: 0,
            min_speed: f64::INFINITY,
            max_speed: f64::NEG_INFINITY,
            load_sum: 0.0,
            load_count: 0,
        }
    }

    fn speed(&mut self, v: f64) {
        self.latest.speed_m_per_s = v;
        self.speed_sum += v;
        self.speed_count += 1;
        self.min_speed = self.min_speed.min(v);
        self.max_speed = self.max_speed.max(v);
    }

    fn load(&mut self, l: f64) {
        self.latest.load_fraction = l;
        self.load_sum += l;
        self.load_count += 1;
    }

    /// The zone's operating point; the next zone starts from the latest values.
    fn close(&mut self) -> ZoneOperatingPoint {
        let v = self.latest.speed_m_per_s;
        let zone = ZoneOperatingPoint {
            mean_speed_m_per_s: mean_or(self.speed_sum, self.speed_count, v),
            min_speed_m_per_s: if self.speed_count > 0 {
                self.min_speed
            } else {
                v
            },
            max_speed_m_per_s: if self.speed_count > 0 {
                self.max_speed
            } else {
                v
            },
            mean_load_fraction: mean_or(self.load_sum, self.load_count, self.latest.load_fraction),
        };
        *self = OperatingPoints::new(self.latest);
        zone
    }
}

fn mean_or(sum: f64, count: u64, otherwise: f64) -> f64 {
    if count > 0 {
        sum / count as f64
    } else {
        otherwise
    }
}

/// EN 12299 on the bag's IMU, each zone against the prediction at its mean operating point.
fn run_en12299(args: &MeasureArgs<'_>, settings: &NodeSettings) -> Result<(), CliError> {
    if args.svg.is_some() || args.window_s.is_some() {
        return Err(usage(
            "--en12299 takes neither --svg nor --window (its intervals are EN 12299's 5 s and 5 min)",
        ));
    }
    let mut evaluator = Evaluator::new(load_config(args.config)?)?;
    let mut meter = En12299Meter::new(StreamConfig {
        gap_limit_s: settings.measured.gap_limit_s,
        ..StreamConfig::default()
    })?;
    let bag = open_checked(args)?;
    if let Some(w) = bag.counts.damage_warning() {
        eprintln!("measure: warning: {w}");
    }
    if bag.counts.imu == 0 {
        return Err(usage(format!(
            "{}: no message on {} (give the IMU topic with --imu-topic)",
            args.bag.display(),
            args.imu_topic
        )));
    }
    let mut points = OperatingPoints::new(OperatingPoint {
        speed_m_per_s: settings.initial_speed_m_per_s,
        load_fraction: settings.initial_load_fraction,
    });
    let mut zone_points = Vec::new();
    let mut stream = bag.inputs()?;
    for input in stream.by_ref() {
        match input {
            Input::Imu(m) => {
                meter.push(linear_sample_of(&m.message));
                while (zone_points.len() as u64) < meter.zones_closed() {
                    zone_points.push(points.close());
                }
            }
            Input::Float(s) if s.topic_index == 0 => points.speed(s.value),
            Input::Float(s) => points.load(s.value),
        }
    }
    if let Some(dropped) = stream.undecodable().summary() {
        eprintln!("measure: warning: {dropped}");
    }
    let report = meter.take_report();
    let zones = report
        .zones
        .into_iter()
        .zip(zone_points)
        .map(|(measured, op)| {
            let at = OperatingPoint {
                speed_m_per_s: op.mean_speed_m_per_s,
                load_fraction: op.mean_load_fraction,
            };
            let (predicted, prediction_error) = match predict(&mut evaluator, at) {
                Ok(p) => (Some(p), None),
                Err(e) => (None, Some(e.to_string())),
            };
            ZoneOutput {
                measured,
                operating_point: op,
                predicted,
                prediction_error,
            }
        })
        .collect();
    let out = En12299Output {
        rate_hz: report.rate_hz,
        refused_rate_hz: report.refused_rate_hz,
        counts: report.counts,
        continuous: report.continuous,
        zones,
        incomplete_zone_values: report.incomplete_zone_values,
    };
    if args.json {
        print(&(serde_json::to_string_pretty(&out)? + "\n"));
    } else {
        print(&en12299_table(&out));
    }
    Ok(())
}

/// A value to 4 decimals, or "absent".
fn or_absent(v: Option<f64>) -> String {
    v.map_or_else(|| "absent".to_string(), |x| format!("{x:.4}"))
}

fn en12299_table(out: &En12299Output) -> String {
    let mut s = match (out.rate_hz, out.refused_rate_hz) {
        (Some(r), _) => format!("EN 12299 at {r:.1} Hz (docs/en12299.md)\n"),
        (None, Some(r)) => format!("EN 12299: the IMU's rate {r:.3} Hz is refused\n"),
        (None, None) => "EN 12299: no rate learnt\n".to_string(),
    };
    s.push_str(&format!(
        "continuous comfort (5 s rms, a reading every 1 s): {} readings, m/s²\n",
        out.continuous.len()
    ));
    s.push_str(&format!(
        "{:<13} {:<9} {:>9} {:>9}\n",
        "axis", "weighting", "mean C_C", "max C_C"
    ));
    for axis in Axis::ALL {
        let values: Option<Vec<f64>> = out
            .continuous
            .iter()
            .map(|c| c.c_c_m_per_s2.get(axis))
            .collect();
        let (mean, max) = match values.filter(|v| !v.is_empty()) {
            Some(v) => (
                Some(v.iter().sum::<f64>() / v.len() as f64),
                v.iter().copied().reduce(f64::max),
            ),
            None => (None, None),
        };
        s.push_str(&format!(
            "{:<13} {:<9} {:>9} {:>9}\n",
            axis_name(axis),
            format!("{:?}", axis.weighting()),
            or_absent(mean),
            or_absent(max)
        ));
    }
    s.push_str(&format!(
        "mean comfort N_MV (standard method), {} zone(s) of 5 min; a_P95 in m/s²:\n",
        out.zones.len()
    ));
    s.push_str(&format!(
        "{:>4}  {:>8}  {:>8}  {:>8}  {:>8}  {:>8}  {:>10}  N_MV\n",
        "zone", "end_s", "a_XP95", "a_YP95", "a_ZP95", "pred_Z95", "speed_km/h"
    ));
    let t0 = out
        .zones
        .first()
        .map_or(0.0, |z: &ZoneOutput| z.measured.start_stamp_s);
    for (i, z) in out.zones.iter().enumerate() {
        let p = z.measured.p95_m_per_s2;
        let predicted = match z.predicted.as_ref().map(|p| &p.vertical) {
            Some(AxisPrediction::Predicted(v)) => format!("{:.4}", v.p95_m_per_s2),
            _ => "-".to_string(),
        };
        let n = match (&z.measured.mean_comfort, z.measured.n_mv_lower_bound) {
            (Some(m), _) => format!("{:.2} ({})", m.n_mv, m.scale.words()),
            (None, Some(b)) => format!("not given: {}; >= {b:.2}", absent_axes(&p)),
            (None, None) => "not given: no axis".to_string(),
        };
        s.push_str(&format!(
            "{:>4}  {:>8.1}  {:>8}  {:>8}  {:>8}  {:>8}  {:>10.1}  {n}\n",
            i + 1,
            z.measured.end_stamp_s - t0,
            or_absent(p.longitudinal),
            or_absent(p.lateral),
            or_absent(p.vertical),
            predicted,
            z.operating_point.mean_speed_m_per_s * crate::units::KMH_PER_M_PER_S,
        ));
    }
    s.push_str(&format!(
        "{} 5 s value(s) in incomplete zones, not reported\n",
        out.incomplete_zone_values
    ));
    s.push_str("predicted: vertical only; longitudinal and lateral are not in the model (its car body has vertical, roll and pitch only)\n");
    s
}

fn axis_name(axis: Axis) -> &'static str {
    match axis {
        Axis::Longitudinal => "longitudinal",
        Axis::Lateral => "lateral",
        Axis::Vertical => "vertical",
    }
}

/// "x, y absent" for the axes without a P95.
fn absent_axes(p: &PerAxis) -> String {
    let names: Vec<&str> = Axis::ALL
        .iter()
        .filter(|&&a| p.get(a).is_none())
        .map(|&a| match a {
            Axis::Longitudinal => "x",
            Axis::Lateral => "y",
            Axis::Vertical => "z",
        })
        .collect();
    format!("{} absent", names.join(", "))
}
