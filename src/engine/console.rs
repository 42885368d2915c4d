//! The terminal sink: one readable line per evaluation (`stdout_format: text`, the `--demo`
//! default) or one JSON object per published message (`stdout_format: json`, for scripts and
//! tests).
//!
//! How it fits: an [`Outputs`] sink in the node's fan-out, beside the DDS publishers. The
//! text line shows speed, load, the governing weighted rms with its comfort class, the wheel
//! frequency and the mode nearest to it, and, once the floor IMU has filled a window, the
//! measured weighted rms beside it (its ratio to the prediction, and a suspected defect). A
//! JSON line is
//! `{"topic", "type", "wall_time": {"sec", "nanosec"}, "message": {...}}` with the message
//! exactly as published. Writing to the terminal is best effort: a closed stdout (e.g. `| head`)
//! is ignored, never an error or a panic.

use std::io::Write;

use serde::Serialize;

use crate::engine::outputs::{Evaluation, Message, OutputError, Outputs, Record};
use crate::msg::{RideMeasured, RosMessage};
use crate::node_config::settings::StdoutFormat;
use crate::units::KMH_PER_M_PER_S;

/// Prints evaluations or messages to a writer (stdout in the node).
pub struct Console {
    format: StdoutFormat,
    out: Box<dyn Write>,
    /// The latest measured window, shown in the text line.
    measured: Option<RideMeasured>,
}

impl Console {
    /// A console printing to stdout.
    pub fn stdout(format: StdoutFormat) -> Console {
        Console::new(format, Box::new(std::io::stdout()))
    }

    /// A console printing to `out`.
    pub fn new(format: StdoutFormat, out: Box<dyn Write>) -> Console {
        Console {
            format,
            out,
            measured: None,
        }
    }

    fn line(&mut self, text: &str) {
        let _ = writeln!(self.out, "{text}");
        let _ = self.out.flush();
    }
}

/// The readable line of one evaluation.
pub fn text_line(e: &Evaluation<'_>) -> String {
    let c = e.comfort;
    let mode = match &e.report.nearest_mode {
        Some(m) => format!("{:.2} Hz {}", m.natural_frequency_hz, m.label),
        None => "-".to_string(),
    };
    let stale = if c.stale_input { "  [speed stale]" } else { "" };
    format!(
        "[{:7.1} s] speed {:5.1} km/h  load {:.2}  a_w {:.3} m/s² {}  f_w {:5.2} Hz  nearest mode {mode}{stale}",
        e.since_start.as_secs_f64(),
        c.speed * KMH_PER_M_PER_S,
        c.load_fraction,
        c.governing_weighted_rms,
        c.comfort_label,
        c.wheel_frequency,
    )
}

/// The measured part of the text line: the latest window's vertical weighted rms and its ratio
/// to the prediction for that window.
pub fn measured_part(m: &RideMeasured) -> String {
    if !m.vertical.present {
        return format!("  | measured: {}", m.status_text);
    }
    let alarm = if m.status == RideMeasured::STATUS_DEFECT_SUSPECTED {
        "  [defect suspected]"
    } else {
        ""
    };
    format!(
        "  | measured a_w {:.3} m/s² (x{:.2} predicted, {:.0} s window){alarm}",
        m.vertical.weighted_rms, m.vertical.ratio, m.window_duration
    )
}

#[derive(Serialize)]
struct WallTime {
    sec: i32,
    nanosec: u32,
}

#[derive(Serialize)]
struct JsonLine<'a, T: Serialize> {
    topic: &'a str,
    #[serde(rename = "type")]
    type_name: &'static str,
    wall_time: WallTime,
    message: &'a T,
}

fn json<T: Serialize + RosMessage>(r: &Record<'_>, message: &T) -> String {
    let (sec, nanosec) = crate::msg::time_parts(&r.wall_time);
    let line = JsonLine {
        topic: r.topic,
        type_name: T::TYPE_NAME,
        wall_time: WallTime { sec, nanosec },
        message,
    };
    serde_json::to_string(&line).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
}

/// The JSON line of one record.
pub fn json_line(r: &Record<'_>) -> String {
    match r.message {
        Message::Speed(m) | Message::Load(m) => json(r, m),
        Message::Clock(m) => json(r, m),
        Message::Comfort(m) => json(r, m),
        Message::Rms(m) => json(r, m),
        Message::Advice(m) => json(r, m),
        Message::Exposure(m) => json(r, m),
        Message::Modes(m) => json(r, m),
        Message::Diagnostics(m) => json(r, m),
        Message::Measured(m) => json(r, m),
        Message::En12299(m) => json(r, m),
        Message::Tyres(m) => json(r, m),
        Message::Imu(m) => json(r, m),
    }
}

impl Outputs for Console {
    fn name(&self) -> &str {
        "stdout"
    }

    fn published(&mut self, record: &Record<'_>) -> Result<(), OutputError> {
        if self.format == StdoutFormat::Json {
            let text = json_line(record);
            self.line(&text);
        }
        if let Message::Measured(m) = record.message {
            self.measured = Some(m.clone());
        }
        Ok(())
    }

    fn evaluated(&mut self, evaluation: &Evaluation<'_>) -> Result<(), OutputError> {
        if self.format == StdoutFormat::Text {
            let mut text = text_line(evaluation);
            if let Some(m) = &self.measured {
                text.push_str(&measured_part(m));
            }
            self.line(&text);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::convert;
    use crate::engine::input::Reason;
    use crate::evaluate::{Evaluator, OperatingPoint};
    use crate::params::Config;
    use ros2_client::builtin_interfaces::Time;
    use std::sync::{Arc, Mutex};
    use std::time::Duration;

    #[derive(Clone, Default)]
    struct Shared(Arc<Mutex<Vec<u8>>>);
    impl Write for Shared {
        fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
            self.0
                .lock()
                .map_err(|_| std::io::ErrorKind::Other)?
                .extend_from_slice(buf);
            Ok(buf.len())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }
    impl Shared {
        fn text(&self) -> String {
            String::from_utf8(self.0.lock().expect("lock").clone()).expect("utf-8")
        }
    }

    #[test]
    fn text_and_json() {
        let mut ev = Evaluator::new(Config::mr73()).expect("evaluator");
        let op = OperatingPoint {
            speed_m_per_s: 12.5,
            load_fraction: 0.6,
        };
        let report = ev.evaluate(op).expect("evaluate");
        let h = convert::header(Time::from_nanos(1_500_000_000), "f");
        let comfort = convert::comfort(&report, h.clone(), false);
        let rms = convert::rms(&report, h);
        let e = Evaluation {
            report: &report,
            comfort: &comfort,
            rms: &rms,
            reason: Reason::Periodic,
            since_start: Duration::from_millis(2500),
        };
        let line = text_line(&e);
        assert!(line.contains("speed  45.0 km/h"), "{line}");
        assert!(line.contains("load 0.60"), "{line}");
        assert!(line.contains(&comfort.comfort_label), "{line}");
        assert!(line.contains("nearest mode"), "{line}");
        assert!(line.starts_with("[    2.5 s]"), "{line}");

        let buf = Shared::default();
        let mut text = Console::new(StdoutFormat::Text, Box::new(buf.clone()));
        let mut js = Console::new(StdoutFormat::Json, Box::new(buf.clone()));
        let rec = Record {
            topic: "/ride/comfort",
            wall_time: Time::from_nanos(2_000_000_001),
            message: Message::Comfort(&comfort),
        };
        assert_eq!(text.published(&rec), Ok(()));
        assert_eq!(buf.text(), "");
        assert_eq!(text.evaluated(&e), Ok(()));
        assert_eq!(buf.text(), format!("{line}\n"));
        assert_eq!(js.evaluated(&e), Ok(()));
        assert_eq!(js.published(&rec), Ok(()));
        let json_text = buf.text();
        let last = json_text.lines().last().expect("a line");
        let v: serde_json::Value = serde_json::from_str(last).expect("json");
        assert_eq!(v["topic"], "/ride/comfort");
        assert_eq!(v["type"], "ride_msgs/msg/RideComfort");
        assert_eq!(v["wall_time"], serde_json::json!({"sec": 2, "nanosec": 1}));
        let back: crate::msg::RideComfort =
            serde_json::from_value(v["message"].clone()).expect("message");
        assert_eq!(back, comfort);
    }
}
