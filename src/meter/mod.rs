//! The measured-vibration meter (ISO 2631-1 / ISO 8041-1) on the car's accelerometer samples.
//!
//! Where the rest of the physics predicts, this measures: plain samples in (vertical
//! acceleration with gravity, roll and pitch rates; no ROS types), per evaluation window the
//! ISO 2631-1 metrics of each axis out, with the point vibration total value and the comfort
//! class by the rule the prediction uses ([`crate::comfort::point_vibration_total_value`] and
//! [`crate::comfort::assess`]). The chain:
//! - [`stream`]: the time base of the stamps (rate learnt at start-up, jitter, dropped samples,
//!   gaps, duplicates and out-of-order stamps, rate changes);
//! - [`channel`]: one axis, bad or absent values bridged or restarted, through
//! - [`filter`]: the weightings as digital biquads at the sensor's rate, into
//! - [`metrics`]: weighted rms, running rms, MTVV, VDV, MSDV, crest factor, 6.3.3 checks, and
//! - [`lines`]: mean squares at requested frequencies (the wheel's harmonics).
//!
//! [`Meter`] drives them: [`Meter::push`] per sample says what happened to it,
//! [`Meter::close_window`] returns the window's [`WindowReport`] and starts the next.
//! docs/meter.md states the discretisation's error, the sample-time rules and the metrics.

pub mod channel;
pub mod filter;
pub mod lines;
pub mod metrics;
pub mod stream;

use serde::{Deserialize, Serialize};

use self::channel::{Channel, ChannelWindow, Quantity};
use self::stream::{DropReason, Restart, Sample, StreamConfig, TimeBase, Timing};
use crate::comfort::weighting::Weighting;
use crate::comfort::{assess, point_vibration_total_value, ComfortAssessment};

/// What can be wrong with the meter's settings (samples never make an error: they are dropped
/// and counted).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MeterError {
    #[error("sample rate {rate_hz} Hz is outside the meter's range 1-20000 Hz")]
    RateOutOfRange { rate_hz: f64 },
    #[error("the {weighting:?} filter cannot be fitted at {rate_hz} Hz")]
    Design { weighting: Weighting, rate_hz: f64 },
    #[error("meter setting {field} = {value} is out of range")]
    InvalidConfig { field: &'static str, value: f64 },
    #[error("line frequency {index} is {freq_hz} Hz; need finite and > 0")]
    InvalidLineFrequency { index: usize, freq_hz: f64 },
}

/// The meter's settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MeterConfig {
    pub stream: StreamConfig,
    /// Wk by default (ISO 2631-1 comfort, vertical).
    pub vertical: Weighting,
    /// We by default (ISO 2631-1 rotational).
    pub rotational: Weighting,
}

impl Default for MeterConfig {
    fn default() -> Self {
        MeterConfig {
            stream: StreamConfig::default(),
            vertical: Weighting::Wk,
            rotational: Weighting::We,
        }
    }
}

/// What [`Meter::push`] did with a sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Pushed {
    /// Kept in the start-up buffer while the rate is learnt.
    Buffered,
    /// The rate is known: the filters run, the buffer was replayed into them.
    Started { rate_hz: f64 },
    /// Taken, `steps` periods after the previous one (k − 1 samples missing for k > 1).
    Accepted { steps: u64 },
    /// Taken as the first sample of a new run of the filters.
    Restarted(Restart),
    /// Not taken; warn on `first_in_burst`.
    Dropped {
        reason: DropReason,
        first_in_burst: bool,
    },
    /// The stamps say a rate the filters cannot be designed for; the rate is learnt anew.
    RateUnsupported { rate_hz: f64 },
}

/// The stream's counters over a window.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct StreamCounts {
    pub accepted: u64,
    pub duplicates: u64,
    pub out_of_order: u64,
    pub non_finite_stamps: u64,
    /// Bursts of consecutive dropped samples.
    pub drop_bursts: u64,
    /// Samples missing between accepted ones (bridged).
    pub missing: u64,
    pub gaps: u64,
    pub rate_changes: u64,
    /// Filters retuned to a re-measured period.
    pub retunes: u64,
    pub unsupported_rates: u64,
}

/// The point vibration total value of a window's weighted rms values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PointTotal {
    pub value_m_per_s2: f64,
    /// Annex C class by the prediction's rule.
    pub comfort: ComfortAssessment,
    /// False when roll (pitch) had no sample: the total then leaves it out.
    pub roll_included: bool,
    pub pitch_included: bool,
}

/// One evaluation window.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WindowReport {
    /// The rate the filters ran at when the window closed (None while still learning).
    pub rate_hz: Option<f64>,
    /// First and last accepted stamps, s.
    pub first_stamp_s: Option<f64>,
    pub last_stamp_s: Option<f64>,
    pub vertical: AxisWindow,
    pub roll: AxisWindow,
    pub pitch: AxisWindow,
    /// Present when the vertical axis had samples.
    pub point_total: Option<PointTotal>,
    pub stream: StreamCounts,
}

/// One axis of a window: metrics (None: the axis had no counted sample), line mean squares,
/// counters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AxisWindow {
    pub metrics: Option<metrics::AxisMetrics>,
    pub lines: Vec<lines::LineMeanSquare>,
    pub counts: channel::AxisCounts,
}

impl From<ChannelWindow> for AxisWindow {
    fn from(w: ChannelWindow) -> Self {
        AxisWindow {
            metrics: w.metrics,
            lines: w.lines,
            counts: w.counts,
        }
    }
}

#[derive(Debug, Clone)]
struct Channels {
    vertical: Channel,
    roll: Channel,
    pitch: Channel,
}

impl Channels {
    fn all(&mut self) -> [&mut Channel; 3] {
        [&mut self.vertical, &mut self.roll, &mut self.pitch]
    }
}

/// The meter: samples in, window reports out.
#[derive(Debug, Clone)]
pub struct Meter {
    config: MeterConfig,
    time: TimeBase,
    buffer: Vec<Sample>,
    channels: Option<Channels>,
    line_freqs_hz: Vec<f64>,
    counts: StreamCounts,
    first_stamp_s: Option<f64>,
    last_stamp_s: Option<f64>,
}

impl Meter {
    pub fn new(config: MeterConfig) -> Result<Meter, MeterError> {
        config.stream.validate()?;
        Ok(Meter {
            config,
            time: TimeBase::new(config.stream),
            buffer: Vec::new(),
            channels: None,
            line_freqs_hz: Vec::new(),
            counts: StreamCounts::default(),
            first_stamp_s: None,
            last_stamp_s: None,
        })
    }

    /// The filters' rate, once learnt.
    pub fn rate_hz(&self) -> Option<f64> {
        self.time.period_s().map(|p| 1.0 / p)
    }

    /// A new gap limit (s) from the next sample on: the run, its period and the window go on.
    pub fn set_gap_limit(&mut self, gap_limit_s: f64) -> Result<(), MeterError> {
        let stream = StreamConfig {
            gap_limit_s,
            ..self.config.stream
        };
        stream.validate()?;
        self.config.stream = stream;
        self.time.set_config(stream);
        if let Some(ch) = &mut self.channels {
            for c in ch.all() {
                c.set_gap_limit(gap_limit_s);
            }
        }
        Ok(())
    }

    /// Frequencies whose mean square each window reports per axis (e.g. k·f_w); from the next
    /// sample on.
    pub fn set_line_frequencies(&mut self, freqs_hz: &[f64]) -> Result<(), MeterError> {
        if let Some((index, &freq_hz)) = freqs_hz
            .iter()
            .enumerate()
            .find(|(_, f)| !(f.is_finite() && **f > 0.0))
        {
            return Err(MeterError::InvalidLineFrequency { index, freq_hz });
        }
        self.line_freqs_hz = freqs_hz.to_vec();
        let time = self.last_stamp_s.unwrap_or(0.0);
        if let Some(ch) = &mut self.channels {
            for c in ch.all() {
                c.set_lines(freqs_hz, time);
            }
        }
        Ok(())
    }

    /// Takes one sample.
    pub fn push(&mut self, sample: Sample) -> Pushed {
        match self.time.check(sample.stamp_s) {
            Timing::Drop {
                reason,
                first_in_burst,
            } => {
                self.count_drop(reason, first_in_burst);
                Pushed::Dropped {
                    reason,
                    first_in_burst,
                }
            }
            Timing::Learning => {
                self.buffer.push(sample);
                Pushed::Buffered
            }
            Timing::Learned { period_s } => {
                self.buffer.push(sample);
                self.start(period_s)
            }
            Timing::Advance { steps } => {
                self.take(sample, steps);
                Pushed::Accepted { steps }
            }
            Timing::Retune { steps, period_s } => {
                self.retune(period_s);
                self.take(sample, steps);
                Pushed::Accepted { steps }
            }
            Timing::Restart(restart) => self.restart(sample, restart),
        }
    }

    fn count_drop(&mut self, reason: DropReason, first_in_burst: bool) {
        let c = &mut self.counts;
        match reason {
            DropReason::Duplicate => c.duplicates += 1,
            DropReason::OutOfOrder => c.out_of_order += 1,
            DropReason::NonFiniteStamp => c.non_finite_stamps += 1,
        }
        if first_in_burst {
            c.drop_bursts += 1;
        }
    }

    fn build(&self, period_s: f64) -> Result<Channels, MeterError> {
        let gap = self.config.stream.gap_limit_s;
        let mut ch = Channels {
            vertical: Channel::new(
                Quantity::Acceleration,
                self.config.vertical,
                true,
                period_s,
                gap,
            )?,
            roll: Channel::new(Quantity::Rate, self.config.rotational, false, period_s, gap)?,
            pitch: Channel::new(Quantity::Rate, self.config.rotational, false, period_s, gap)?,
        };
        let time = self.buffer.first().map_or(0.0, |s| s.stamp_s);
        for c in ch.all() {
            c.set_lines(&self.line_freqs_hz, time);
        }
        Ok(ch)
    }

    /// The rate is learnt: filters designed, the buffered samples replayed.
    fn start(&mut self, period_s: f64) -> Pushed {
        match self.build(period_s) {
            Ok(ch) => self.channels = Some(ch),
            Err(_) => return self.unsupported(period_s),
        }
        self.time.rewind();
        for sample in std::mem::take(&mut self.buffer) {
            match self.time.check(sample.stamp_s) {
                Timing::Advance { steps } | Timing::Retune { steps, .. } => {
                    self.take(sample, steps)
                }
                _ => {}
            }
        }
        Pushed::Started {
            rate_hz: 1.0 / period_s,
        }
    }

    fn unsupported(&mut self, period_s: f64) -> Pushed {
        self.counts.unsupported_rates += 1;
        self.channels = None;
        self.buffer.clear();
        self.time = TimeBase::new(self.config.stream);
        Pushed::RateUnsupported {
            rate_hz: 1.0 / period_s,
        }
    }

    fn restart(&mut self, sample: Sample, restart: Restart) -> Pushed {
        match restart {
            Restart::Gap { .. } => self.counts.gaps += 1,
            Restart::RateChange { .. } => self.counts.rate_changes += 1,
        }
        let Some(ch) = &mut self.channels else {
            // A gap while learning: learn from this sample on.
            self.buffer.clear();
            self.buffer.push(sample);
            return Pushed::Restarted(restart);
        };
        let gap = self.config.stream.gap_limit_s;
        let redesigned = match restart {
            Restart::Gap { .. } => {
                ch.all().into_iter().for_each(Channel::restart);
                Ok(())
            }
            Restart::RateChange { to_hz, .. } => ch
                .all()
                .into_iter()
                .try_for_each(|c| c.redesign(1.0 / to_hz, gap)),
        };
        if let (Err(_), Restart::RateChange { to_hz, .. }) = (redesigned, restart) {
            return self.unsupported(1.0 / to_hz);
        }
        self.take(sample, 1);
        Pushed::Restarted(restart)
    }

    /// The run's period re-measured: filters retuned in place (a design failure at a rate a
    /// fraction of a percent from a working one cannot happen; if it did, the old design runs
    /// on and the next measurement tries again).
    fn retune(&mut self, period_s: f64) {
        self.counts.retunes += 1;
        let gap = self.config.stream.gap_limit_s;
        if let Some(ch) = &mut self.channels {
            for c in ch.all() {
                let _ = c.retune(period_s, gap);
            }
        }
    }

    fn take(&mut self, sample: Sample, steps: u64) {
        let Some(ch) = &mut self.channels else {
            return;
        };
        let t = sample.stamp_s;
        ch.vertical.step(steps, sample.vertical_m_per_s2, t);
        ch.roll.step(steps, sample.roll_rate_rad_per_s, t);
        ch.pitch.step(steps, sample.pitch_rate_rad_per_s, t);
        self.counts.accepted += 1;
        self.counts.missing += steps - 1;
        self.first_stamp_s.get_or_insert(t);
        self.last_stamp_s = Some(t);
    }

    /// Closes the evaluation window: its report, and a new window from the next sample on.
    pub fn close_window(&mut self) -> WindowReport {
        let [vertical, roll, pitch] = match &mut self.channels {
            Some(ch) => ch.all().map(|c| AxisWindow::from(c.take_window())),
            None => std::array::from_fn(|_| AxisWindow {
                metrics: None,
                lines: Vec::new(),
                counts: channel::AxisCounts::default(),
            }),
        };
        let point_total = point_total(&vertical, &roll, &pitch);
        let report = WindowReport {
            rate_hz: self.rate_hz(),
            first_stamp_s: self.first_stamp_s.take(),
            last_stamp_s: self.last_stamp_s,
            vertical,
            roll,
            pitch,
            point_total,
            stream: std::mem::take(&mut self.counts),
        };
        self.last_stamp_s = None;
        report
    }
}

/// a_v of ISO 2631-1 eq. 10 with the comfort factors, by the prediction's functions.
fn point_total(vertical: &AxisWindow, roll: &AxisWindow, pitch: &AxisWindow) -> Option<PointTotal> {
    let z = vertical.metrics?.weighted_rms;
    let rms = |w: &AxisWindow| w.metrics.map(|m| m.weighted_rms);
    let (r, p) = (rms(roll), rms(pitch));
    let value = point_vibration_total_value(z, r.unwrap_or(0.0), p.unwrap_or(0.0));
    Some(PointTotal {
        value_m_per_s2: value,
        comfort: assess(value).ok()?,
        roll_included: r.is_some(),
        pitch_included: p.is_some(),
    })
}
