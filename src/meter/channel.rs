//! One measured axis: its values through the weighting into the window's metrics.
//!
//! The meter owns three: vertical (Wk, plus Wf for the MSDV) on the acceleration, roll and
//! pitch (We) on the rates, weighted as their derivative (s·We, [`Input::Rate`]). A channel
//! takes, per accepted sample, the number of steps since the last one and this axis's value
//! (`None` when absent; NaN, ∞ or beyond [`Quantity::limit`] is invalid). A missing value leaves a hole that the next valid value
//! bridges by linear interpolation (the filters need every step; the bridged steps are not
//! counted in any metric); a hole longer than the gap limit restarts the channel instead. A
//! restart (first value, gap, rate change) seeds the filters at the value's steady state, so
//! gravity's 9.81 m/s² produces no start-up transient; the seed itself is not counted.

use super::filter::{DigitalWeighting, Input};
use super::lines::{LineMeanSquare, LineProbes};
use super::metrics::{AxisMetrics, RunningRms, WindowAccumulator};
use super::MeterError;
use crate::comfort::weighting::Weighting;

/// What a channel measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// m/s², gravity included.
    Acceleration,
    /// rad/s, differentiated to rad/s².
    Rate,
}

/// Values beyond these are sensor faults, dropped like NaN: ≈ 100 g and ≈ 5700 °/s, beyond
/// every accelerometer (±16 g) and gyroscope (±2000 °/s) used on a car floor, and far below
/// where a square or fourth power overflows.
pub const ACCELERATION_LIMIT_M_PER_S2: f64 = 1000.0;
pub const RATE_LIMIT_RAD_PER_S: f64 = 100.0;

impl Quantity {
    /// The largest magnitude taken as a measurement.
    pub fn limit(self) -> f64 {
        match self {
            Quantity::Acceleration => ACCELERATION_LIMIT_M_PER_S2,
            Quantity::Rate => RATE_LIMIT_RAD_PER_S,
        }
    }
}

/// Counters of one axis over a window.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct AxisCounts {
    /// NaN, infinite or out-of-range values dropped.
    pub invalid: u64,
    /// Samples without this axis.
    pub absent: u64,
    /// Steps bridged by interpolation.
    pub bridged: u64,
    /// Restarts of this axis's filters after a hole longer than the gap limit.
    pub restarts: u64,
}

/// One axis's part of a window report.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelWindow {
    /// None when the window counted no sample of this axis.
    pub metrics: Option<AxisMetrics>,
    pub lines: Vec<LineMeanSquare>,
    pub counts: AxisCounts,
}

/// Wf for the MSDV runs on block means of the input at ≤ 100 Hz: its poles (0.06-0.63 Hz) sit
/// so close to z = 1 at a kHz rate that the fitted biquads lose their precision, while at
/// 100 Hz the fit is exact to 1e-10. A block mean of m samples passes ≤ 0.63 Hz with a loss
/// below 1e-4 and nulls the aliases at multiples of the block rate.
const SICKNESS_RATE_HZ: f64 = 100.0;

#[derive(Debug, Clone)]
struct Sickness {
    filter: DigitalWeighting,
    block: u64,
    sum: f64,
    filled: u64,
}

impl Sickness {
    fn new(input: Input, rate_hz: f64) -> Result<Sickness, MeterError> {
        let block = (rate_hz / SICKNESS_RATE_HZ).ceil().max(1.0) as u64;
        Ok(Sickness {
            filter: DigitalWeighting::design(Weighting::Wf, input, rate_hz / block as f64)?,
            block,
            sum: 0.0,
            filled: 0,
        })
    }

    fn settle_at(&mut self, dc: f64) {
        self.filter.settle_at(dc);
        self.sum = 0.0;
        self.filled = 0;
    }

    /// One input sample; the Wf output when a block completes.
    #[inline]
    fn push(&mut self, x: f64) -> Option<f64> {
        self.sum += x;
        self.filled += 1;
        if self.filled < self.block {
            return None;
        }
        let mean = self.sum / self.block as f64;
        self.sum = 0.0;
        self.filled = 0;
        Some(self.filter.process(mean))
    }
}

#[derive(Debug, Clone)]
pub struct Channel {
    quantity: Quantity,
    weighting: DigitalWeighting,
    sickness: Option<Sickness>,
    period_s: f64,
    gap_steps: u64,
    last_value: Option<f64>,
    holes: u64,
    running: RunningRms,
    window: WindowAccumulator,
    lines: LineProbes,
    line_freqs_hz: Vec<f64>,
    counts: AxisCounts,
}

impl Channel {
    /// A channel at `period_s`; `sickness` adds the Wf filter for the MSDV.
    pub fn new(
        quantity: Quantity,
        weighting: Weighting,
        sickness: bool,
        period_s: f64,
        gap_limit_s: f64,
    ) -> Result<Channel, MeterError> {
        let rate = 1.0 / period_s;
        let input = match quantity {
            Quantity::Acceleration => Input::Acceleration,
            Quantity::Rate => Input::Rate,
        };
        let sickness = sickness.then(|| Sickness::new(input, rate)).transpose()?;
        Ok(Channel {
            quantity,
            weighting: DigitalWeighting::design(weighting, input, rate)?,
            sickness,
            period_s,
            gap_steps: (gap_limit_s / period_s).floor() as u64,
            last_value: None,
            holes: 0,
            running: RunningRms::new(period_s),
            window: WindowAccumulator::default(),
            lines: LineProbes::default(),
            line_freqs_hz: Vec::new(),
            counts: AxisCounts::default(),
        })
    }

    /// The same channel at a new period: filters designed anew, the window's sums kept.
    pub fn redesign(&mut self, period_s: f64, gap_limit_s: f64) -> Result<(), MeterError> {
        let rate = 1.0 / period_s;
        self.weighting =
            DigitalWeighting::design(self.weighting.weighting(), self.input_kind(), rate)?;
        if self.sickness.is_some() {
            self.sickness = Some(Sickness::new(self.input_kind(), rate)?);
        }
        self.period_s = period_s;
        self.gap_steps = (gap_limit_s / period_s).floor() as u64;
        self.restart();
        Ok(())
    }

    /// The same run at a refined period: filters designed anew with their state kept (a
    /// retune moves the rate by a fraction of a percent, so the state stays consistent).
    pub fn retune(&mut self, period_s: f64, gap_limit_s: f64) -> Result<(), MeterError> {
        let rate = 1.0 / period_s;
        self.weighting.retune(rate)?;
        if let Some(s) = &mut self.sickness {
            let block = s.block as f64;
            s.filter.retune(rate / block)?;
        }
        self.period_s = period_s;
        self.gap_steps = (gap_limit_s / period_s).floor() as u64;
        self.lines.retune(period_s);
        Ok(())
    }

    /// A new gap limit: holes longer than it restart the filters from the next sample on.
    pub fn set_gap_limit(&mut self, gap_limit_s: f64) {
        self.gap_steps = (gap_limit_s / self.period_s).floor() as u64;
    }

    fn input_kind(&self) -> Input {
        match self.quantity {
            Quantity::Acceleration => Input::Acceleration,
            Quantity::Rate => Input::Rate,
        }
    }

    /// The next value starts a new run.
    pub fn restart(&mut self) {
        self.last_value = None;
        self.holes = 0;
        self.running = RunningRms::new(self.period_s);
    }

    /// Probes at these frequencies from the next window on.
    pub fn set_lines(&mut self, freqs_hz: &[f64], time_s: f64) {
        self.line_freqs_hz = freqs_hz.to_vec();
        self.lines = LineProbes::new(freqs_hz, self.period_s, time_s);
    }

    /// `steps` periods after the previous sample, this axis's raw value (`None`: absent).
    #[inline]
    pub fn step(&mut self, steps: u64, value: Option<f64>, time_s: f64) {
        let value = match value {
            None => {
                self.counts.absent += 1;
                None
            }
            Some(v) if !(v.abs() <= self.quantity.limit()) => {
                self.counts.invalid += 1;
                None
            }
            Some(v) => Some(v),
        };
        let Some(v) = value else {
            self.holes += steps;
            return;
        };
        let missing = self.holes + steps - 1;
        self.holes = 0;
        match self.last_value {
            Some(last) if missing <= self.gap_steps => {
                self.bridge(last, v, missing);
                self.feed(v, true);
            }
            previous => {
                if previous.is_some() {
                    self.counts.restarts += 1;
                }
                self.seed(v, time_s);
            }
        }
    }

    fn seed(&mut self, v: f64, time_s: f64) {
        self.weighting.settle_at(v);
        if let Some(s) = &mut self.sickness {
            s.settle_at(v);
        }
        self.running = RunningRms::new(self.period_s);
        self.lines.reseed(self.period_s, time_s);
        self.lines.skip();
        self.last_value = Some(v);
    }

    fn bridge(&mut self, from: f64, to: f64, missing: u64) {
        for j in 1..=missing {
            let x = from + (to - from) * j as f64 / (missing + 1) as f64;
            self.feed(x, false);
        }
        self.counts.bridged += missing;
    }

    /// One step's value (after the seed).
    #[inline]
    fn feed(&mut self, x: f64, counted: bool) {
        self.last_value = Some(x);
        let a_w = self.weighting.process(x);
        // The MSDV counts every completed block: bridged steps are at most the gap limit.
        if let Some(s) = &mut self.sickness {
            if let Some(a_f) = s.push(x) {
                let block_s = s.block as f64 * self.period_s;
                self.window.push_sickness(a_f, block_s);
            }
        }
        if !counted {
            self.lines.skip();
            return;
        }
        let running = self.running.push(a_w * a_w);
        self.window.push(a_w, self.period_s, running);
        self.lines.push(a_w);
    }

    /// The window's results; the next window starts empty.
    pub fn take_window(&mut self) -> ChannelWindow {
        let metrics = self.window.finish();
        self.window = WindowAccumulator::default();
        ChannelWindow {
            metrics,
            lines: self.lines.take(),
            counts: std::mem::take(&mut self.counts),
        }
    }
}
