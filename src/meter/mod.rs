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
//! [`en12299`] is the second meter on the same links: EN 12299's continuous comfort C_Cx,
//! C_Cy, C_Cz and mean comfort N_MV from the three linear accelerations (Wd, Wd, Wb).
//!
//! [`Meter`] drives them: [`Meter::push`] per sample says what happened to it,
//! [`Meter::close_window`] returns the window's [`WindowReport`] and starts the next.
//! docs/meter.md states the discretisation's error, the sample-time rules and the metrics.

pub mod channel;
pub mod en12299;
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
    #[error(
        "sample rate rate_hz = {rate_hz} Hz is outside the meter's range {}-{} Hz",
        filter::RATE_RANGE_HZ[0],
        filter::RATE_RANGE_HZ[1]
    )]
    RateOutOfRange { rate_hz: f64 },
    #[error("the {weighting:?} filter cannot be fitted within its stated bound at rate_hz = {rate_hz} Hz")]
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
    /// The stamps say a rate the filters cannot serve (outside [`filter::RATE_RANGE_HZ`], or a
    /// design missing its bound): said once, on entering the refusal; nothing is measured
    /// until the stamps change to a rate the meter serves.
    RateUnsupported { rate_hz: f64 },
    /// The rate changed [`MAX_QUICK_RATE_CHANGES`] times, each within [`STABLE_SAMPLES`]
    /// samples of the last: said once; nothing is measured (and no filter designed) until
    /// [`STABLE_SAMPLES`] intervals in a row are one period each, within the jitter tolerance.
    RateUnstable { rate_hz: f64 },
    /// `startup_intervals` intervals in a row, all while learning, were longer than the gap
    /// limit: every sample is a gap, so no rate can be learnt (the IMU's period exceeds
    /// `gap_limit_s`). Said once; the meter learns as soon as two stamps are closer.
    IntervalsAboveGapLimit { interval_s: f64, gap_limit_s: f64 },
    /// Not measured: the stream's rate is refused (said once by `RateUnsupported`,
    /// `RateUnstable` or `IntervalsAboveGapLimit`, and in each window's `refused`).
    Refused,
}

/// Why the meter measures nothing at the stamps' rate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Refusal {
    /// Outside [`filter::RATE_RANGE_HZ`], or its filters miss their stated bound.
    Unsupported { rate_hz: f64 },
    /// The rate wanders (the latest one is `rate_hz`).
    Unstable { rate_hz: f64 },
    /// The stamps are further apart than the gap limit (the latest interval is `interval_s`).
    IntervalsAboveGapLimit { interval_s: f64, gap_limit_s: f64 },
}

/// Regular intervals in a row (one period each, within the jitter tolerance) that settle a
/// stream: a rate change after such a run is a new rate, quicker ones count towards
/// [`MAX_QUICK_RATE_CHANGES`], and an unstable stream is measured again after one (the span
/// the period is re-measured over, [`stream::RETUNE_STEPS`]).
pub const STABLE_SAMPLES: u64 = stream::RETUNE_STEPS;
/// Rate changes in a row without a settled run between them that judge the stream's rate
/// unstable: a sensor that switches its rate once or twice is followed, a garbage clock (a
/// "rate change" every 16 samples) is refused after the start and two followed changes.
pub const MAX_QUICK_RATE_CHANGES: u32 = 3;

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
    /// Refusals of an unsupported rate (one per refusal, not per sample).
    pub unsupported_rates: u64,
    /// Judgements that the rate wanders.
    pub unstable_rates: u64,
    /// Filter designs (each of the three channels' filters, at a start, rate change, retune or
    /// resumption); the cost a stream's clock can cause.
    pub designs: u64,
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
    /// The rate the filters ran at when the window closed (None while still learning or while
    /// the rate is refused).
    pub rate_hz: Option<f64>,
    /// Why nothing is measured, when the window closed refusing the stamps' rate.
    pub refused: Option<Refusal>,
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
    /// Set while the stamps' rate is refused: `channels` (if any) are stale and not fed.
    refused: Option<Refusal>,
    /// Rate changes in a row, none after a settled run.
    quick_changes: u32,
    /// Samples taken since the start, the last rate change or a resumption.
    since_change: u64,
    /// Since then, [`STABLE_SAMPLES`] samples and as many regular intervals in a row: the next
    /// rate change is a new rate, not a wandering one.
    settled: bool,
    /// Gaps in a row while learning the rate.
    learning_gaps: usize,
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
            refused: None,
            quick_changes: 0,
            since_change: 0,
            settled: false,
            learning_gaps: 0,
        })
    }

    /// The filters' rate, once learnt and while it is not refused.
    pub fn rate_hz(&self) -> Option<f64> {
        match (&self.channels, self.refused) {
            (Some(_), None) => self.time.period_s().map(|p| 1.0 / p),
            _ => None,
        }
    }

    /// Why the stamps' rate is refused, if it is.
    pub fn refused(&self) -> Option<Refusal> {
        self.refused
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
                self.learning_gaps = 0;
                self.buffer.push(sample);
                Pushed::Buffered
            }
            Timing::Learned { period_s } => {
                self.buffer.push(sample);
                self.since_change = 0;
                self.settled = false;
                self.start(period_s)
            }
            Timing::Advance { steps } => self.advance(sample, steps),
            Timing::Retune { steps, period_s } => {
                self.retune(period_s);
                self.advance(sample, steps)
            }
            Timing::Restart(restart) => self.restart(sample, restart),
        }
    }

    fn measuring(&self) -> bool {
        self.channels.is_some() && self.refused.is_none()
    }

    /// A sample `steps` periods after the last: measured, or refused, or the one after which a
    /// wandering rate has held long enough to be measured again.
    fn advance(&mut self, sample: Sample, steps: u64) -> Pushed {
        self.since_change += 1;
        let regular = self.time.regular_intervals();
        if self.since_change >= STABLE_SAMPLES && regular >= STABLE_SAMPLES {
            self.settled = true;
        }
        if self.measuring() {
            self.take(sample, steps);
            return Pushed::Accepted { steps };
        }
        match self.refused {
            Some(Refusal::Unstable { .. }) if regular >= STABLE_SAMPLES => self.resume(sample),
            _ => Pushed::Refused,
        }
    }

    /// The stamps have been regular for [`STABLE_SAMPLES`] intervals: filters designed at
    /// their rate, this sample starts a run. A rate change before the run has settled again
    /// judges the stream unstable again, without a design.
    fn resume(&mut self, sample: Sample) -> Pushed {
        let Some(period_s) = self.time.period_s() else {
            return Pushed::Refused;
        };
        self.since_change = 0;
        self.settled = false;
        self.quick_changes = MAX_QUICK_RATE_CHANGES - 1;
        if self.design_at(period_s).is_err() {
            return self.refuse(period_s);
        }
        self.refused = None;
        self.take(sample, 1);
        Pushed::Started {
            rate_hz: 1.0 / period_s,
        }
    }

    /// Filters at `period_s` for the three channels (kept windows, new runs), or new channels.
    fn design_at(&mut self, period_s: f64) -> Result<(), MeterError> {
        filter::check_rate(1.0 / period_s)?;
        self.counts.designs += 1;
        let gap = self.config.stream.gap_limit_s;
        match &mut self.channels {
            Some(ch) => ch
                .all()
                .into_iter()
                .try_for_each(|c| c.redesign(period_s, gap)),
            None => {
                self.channels = Some(self.build(period_s)?);
                Ok(())
            }
        }
    }

    /// Enters (or stays in) the refusal of an unsupported rate; said once, on entering it
    /// (the caller tells the two causes apart by [`filter::check_rate`]).
    fn refuse(&mut self, period_s: f64) -> Pushed {
        let rate_hz = 1.0 / period_s;
        let entering = !matches!(self.refused, Some(Refusal::Unsupported { .. }));
        self.refused = Some(Refusal::Unsupported { rate_hz });
        self.buffer.clear();
        if !entering {
            return Pushed::Refused;
        }
        self.counts.unsupported_rates += 1;
        Pushed::RateUnsupported { rate_hz }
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
        self.learning_gaps = 0;
        if self.design_at(period_s).is_err() {
            return self.refuse(period_s);
        }
        self.refused = None;
        self.time.rewind();
        for sample in std::mem::take(&mut self.buffer) {
            match self.time.check(sample.stamp_s) {
                Timing::Advance { steps } | Timing::Retune { steps, .. } => {
                    self.since_change += 1;
                    self.take(sample, steps)
                }
                _ => {}
            }
        }
        Pushed::Started {
            rate_hz: 1.0 / period_s,
        }
    }

    /// Every interval while learning exceeds the gap limit: refused, said once.
    fn gaps_only(&mut self, interval_s: f64) -> Pushed {
        let gap_limit_s = self.config.stream.gap_limit_s;
        let entering = !matches!(self.refused, Some(Refusal::IntervalsAboveGapLimit { .. }));
        self.refused = Some(Refusal::IntervalsAboveGapLimit {
            interval_s,
            gap_limit_s,
        });
        if !entering {
            return Pushed::Refused;
        }
        self.counts.unsupported_rates += 1;
        Pushed::IntervalsAboveGapLimit {
            interval_s,
            gap_limit_s,
        }
    }

    fn restart(&mut self, sample: Sample, restart: Restart) -> Pushed {
        match restart {
            Restart::Gap { .. } => self.counts.gaps += 1,
            Restart::RateChange { .. } => self.counts.rate_changes += 1,
        }
        if self.channels.is_none() && self.time.period_s().is_none() {
            // A gap while learning: learn from this sample on, unless every interval is one.
            self.buffer.clear();
            self.buffer.push(sample);
            self.learning_gaps += 1;
            return match restart {
                Restart::Gap { gap_s }
                    if self.learning_gaps >= self.config.stream.startup_intervals =>
                {
                    self.gaps_only(gap_s)
                }
                _ => Pushed::Restarted(restart),
            };
        }
        match restart {
            Restart::Gap { .. } if self.measuring() => {
                if let Some(ch) = &mut self.channels {
                    ch.all().into_iter().for_each(Channel::restart);
                }
                self.since_change += 1;
                self.take(sample, 1);
                Pushed::Restarted(restart)
            }
            Restart::Gap { .. } => Pushed::Refused,
            Restart::RateChange { to_hz, .. } => self.rate_change(sample, restart, to_hz),
        }
    }

    /// A new rate: followed (filters designed anew), refused, or the change that shows the
    /// rate wanders.
    fn rate_change(&mut self, sample: Sample, restart: Restart, to_hz: f64) -> Pushed {
        if self.settled {
            self.quick_changes = 0;
        }
        self.quick_changes = self.quick_changes.saturating_add(1);
        self.since_change = 0;
        self.settled = false;
        if self.quick_changes >= MAX_QUICK_RATE_CHANGES {
            let entering = !matches!(self.refused, Some(Refusal::Unstable { .. }));
            self.refused = Some(Refusal::Unstable { rate_hz: to_hz });
            if !entering {
                return Pushed::Refused;
            }
            self.counts.unstable_rates += 1;
            return Pushed::RateUnstable { rate_hz: to_hz };
        }
        if self.design_at(1.0 / to_hz).is_err() {
            return self.refuse(1.0 / to_hz);
        }
        self.refused = None;
        self.since_change += 1;
        self.take(sample, 1);
        Pushed::Restarted(restart)
    }

    /// The run's period re-measured: filters retuned in place (a design failure at a rate a
    /// fraction of a percent from a working one cannot happen; if it did, the old design runs
    /// on and the next measurement tries again). A refused stream designs nothing.
    fn retune(&mut self, period_s: f64) {
        if !self.measuring() {
            return;
        }
        self.counts.retunes += 1;
        self.counts.designs += 1;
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
            refused: self.refused,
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
